"""The design examples against known truth: examples/python/optimize_overhang.py finds a design
within the crush budget where the lightest damper would exceed it, and refuses bounds outside the
physical ranges; examples/python/identify_mra.py, given a record it
generated with known parameters (c0a, c0b, alpha_a, alpha_b off Table 2 by +30 %, -20 %, +20 %,
-10 %) and 1 % noise, recovers them from Table 2 to within 2 % and 4 standard errors, its RMS force
error is the noise level, and its --csv output has the promised lines. Skipped without numpy and
scipy (Debian's /usr/bin/python3 has them: python/install_deps.sh)."""

import contextlib
import importlib.util
import io
import os
import tempfile
import unittest

from support import Case, REPO

try:
    import numpy  # noqa: F401
    import scipy  # noqa: F401
    HAVE_SCIPY = True
except ImportError:
    HAVE_SCIPY = False


def example(name):
    path = os.path.join(REPO, "examples", "python", name + ".py")
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


TRUE = {"c0a": 2730.0, "c0b": 280.0, "alpha_a": 16800.0, "alpha_b": 62550.0}


@unittest.skipUnless(HAVE_SCIPY, "numpy and scipy are not importable (python/install_deps.sh)")
class Identify(Case):
    def test_recovers_known_parameters(self):
        ident = example("identify_mra")
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "record.csv")
            ident.main(["--generate", path, "--noise", "0.01", "--seed", "1",
                        "--true", ",".join("%s=%r" % kv for kv in TRUE.items())])
            rec = ident.read_record(path)
            p, err, rms = ident.identify(rec, list(TRUE))
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                ident.main(["--data", path, "--params", ",".join(TRUE), "--csv"])
        force_rms = (sum(f * f for f in rec["force_N"]) / len(rec["force_N"])) ** 0.5
        for name, value in TRUE.items():
            self.assertClose(p[name], value, rtol=0.02, msg=name)
            self.assertLess(abs(p[name] - value), 4.0 * err[name], name)
            self.assertGreater(err[name], 0.0, name)
        # the residual is the 1 % noise, nothing of a misfit
        self.assertClose(rms, 0.01 * force_rms, rtol=0.15)
        lines = out.getvalue().strip().splitlines()
        self.assertEqual(lines[0], "parameter,value,std_error")
        self.assertEqual([ln.split(",")[0] for ln in lines[1:5]], list(TRUE))
        self.assertTrue(lines[5].startswith("rms_force_error_N,"))


@unittest.skipUnless(HAVE_SCIPY, "numpy and scipy are not importable (python/install_deps.sh)")
class Optimize(Case):
    def test_optimum_meets_the_budget(self):
        opt = example("optimize_overhang")
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            self.assertEqual(opt.main(["--counts", "1", "--grid", "4", "--budget", "0.8",
                                       "--no-plot"]), 0)
        last = out.getvalue().strip().splitlines()[-1]
        self.assertTrue(last.startswith("optimum: 1 device(s)"), last)
        crush = float(last.split("front crush ")[1].split(" m")[0])
        self.assertLessEqual(crush, 0.8)
        # the budget binds: the same device count without it reaches further
        (decel, worst), = opt.evaluate(1, [(0.0, 0.25)])
        self.assertGreater(worst, 0.8)

    def test_bounds_outside_the_physical_range(self):
        opt = example("optimize_overhang")
        for args, text in ((["--voltage-range", "0,3"], "outside the physical range [0, 2.25]"),
                           (["--size-range=-1,2"], "outside the physical range"),
                           (["--counts", "0,5"], "must lie in 1..4"),
                           (["--budget", "nan"], "--budget nan m must be finite")):
            with self.assertRaises(SystemExit) as ctx:
                opt.main(args + ["--no-plot"])
            self.assertIn(text, str(ctx.exception))


if __name__ == "__main__":
    unittest.main()
