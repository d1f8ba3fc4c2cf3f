"""mrcrash.sweep against independent truth: each row of a grid equals mrcrash.run on a model built
with that row's parameters (bit for bit), the threaded table equals the single-thread one, KE(0)
follows the row's speed and mass in closed form, a Latin hypercube puts one sample in every
stratum of every parameter, a case the library refuses keeps its status and NaN outputs while the
others are computed, and bad names, widths and values raise errors naming the row and column."""

import math
import unittest

import mrcrash
from mrcrash import Status

from support import Case

MODEL = "2dof_integrated_m1"
RUN = dict(t_end=0.3, sample_dt=0.0, rtol=1e-6, formulation="hysteresis",
           peaks=["node_max_abs_a", "node_max_x"])


def reference(speed, voltage, size):
    net = mrcrash.build_model(MODEL, speed=speed, voltage=voltage)
    for p in ("c0a", "c0b", "alpha_a", "alpha_b"):
        net.set_mra_param(net.mra, p, size * net.get_mra_param(net.mra, p))
    r = net.run(**RUN)
    return r.peak("node_max_abs_a", net.occupant).value, r.peak("node_max_x", net.front).value


class Sweep(Case):
    def test_grid_rows_equal_standalone_runs(self):
        grid = {"speed": [8.0, 15.0], "voltage": [0.0, 2.25], "size": [0.5, 2.0]}
        rows = mrcrash.sweep(MODEL, grid=grid, table="dicts", workers=2, chunk=3)
        self.assertEqual(len(rows), 8)
        # the last name varies fastest
        self.assertEqual([(r["speed"], r["voltage"], r["size"]) for r in rows[:3]],
                         [(8.0, 0.0, 0.5), (8.0, 0.0, 2.0), (8.0, 2.25, 0.5)])
        for r in rows:
            self.assertEqual(r["status"], 0)
            decel, crush = reference(r["speed"], r["voltage"], r["size"])
            self.assertEqual((r["decel"], r["crush"]), (decel, crush), r)
        serial = mrcrash.sweep(MODEL, grid=grid, table="dicts", workers=1)
        self.assertEqual(serial, rows)

    def test_inputs_take_effect(self):
        rows = mrcrash.sweep(MODEL, rows=[[10.0, 300.0], [36.0, 291.0]],
                             params=["speed_kmh", "mass:occupant"], outputs=["ke0", "residual_max"],
                             table="dicts")
        for (kmh, m2), r in zip([(10.0, 300.0), (36.0, 291.0)], rows):
            v = kmh / 3.6
            self.assertClose(r["ke0"], 0.5 * (582.0 + m2) * v * v, rtol=1e-14)
            self.assertLess(r["residual_max"], 1e-4 * r["ke0"])

    def test_latin_hypercube_strata(self):
        n = 10
        rows = mrcrash.sweep(MODEL, samples=n, bounds={"speed": (5.0, 15.0), "voltage": (0, 2.25)},
                             table="dicts", seed=3)
        for name, (lo, hi) in (("speed", (5.0, 15.0)), ("voltage", (0.0, 2.25))):
            strata = sorted(int((r[name] - lo) / (hi - lo) * n) for r in rows)
            self.assertEqual(strata, list(range(n)), name)
        again = mrcrash.sweep(MODEL, samples=n, bounds={"speed": (5.0, 15.0), "voltage": (0, 2.25)},
                              table="dicts", seed=3)
        self.assertEqual(rows, again)

    def test_failing_case_keeps_its_status(self):
        rows = mrcrash.sweep(MODEL, rows=[{"mass:front": 500.0}, {"mass:front": -1.0},
                                          {"mass:front": 600.0}], table="dicts")
        self.assertEqual([r["status"] for r in rows], [0, Status.ERR_MASS, 0])
        self.assertTrue(math.isnan(rows[1]["decel"]) and math.isnan(rows[1]["crush"]))
        self.assertGreater(rows[2]["crush"], 0.1)

    def test_bad_input(self):
        with self.assertRaisesRegex(ValueError, r"parameter 'spede' \(column 1\)"):
            mrcrash.sweep(MODEL, grid={"voltage": [1.0], "spede": [1.0]})
        with self.assertRaisesRegex(ValueError, r"output 'peak:node_max_q:front' \(column 0\)"):
            mrcrash.sweep(MODEL, grid={"speed": [1.0]}, outputs=["peak:node_max_q:front"])
        with self.assertRaisesRegex(ValueError, "row 1 has 1 values, expected 2"):
            mrcrash.sweep(MODEL, rows=[[1.0, 2.0], [1.0]], params=["speed", "voltage"])
        with self.assertRaisesRegex(ValueError, r"row 0, column 1 \(voltage\): nan is not finite"):
            mrcrash.sweep(MODEL, rows=[[1.0, float("nan")]], params=["speed", "voltage"])
        with self.assertRaisesRegex(ValueError, "exactly one of"):
            mrcrash.sweep(MODEL, grid={"speed": [1.0]}, samples=3)
        with self.assertRaisesRegex(ValueError, r"bounds of 'speed' \(column 0\)"):
            mrcrash.sweep(MODEL, samples=3, bounds={"speed": (2.0, 1.0)})
        with self.assertRaisesRegex(ValueError, "no 'series'"):
            mrcrash.sweep(MODEL, grid={"mass:series": [1.0]})

    @unittest.skipUnless(mrcrash.HAVE_NUMPY, "numpy is not available")
    def test_numpy_table(self):
        t = mrcrash.sweep(MODEL, grid={"speed": [8.0, 9.0]}, outputs=["crush", "stat:steps"])
        self.assertEqual(t.dtype.names, ("speed", "crush", "stat:steps", "status"))
        self.assertEqual(list(t["status"]), [0, 0])
        self.assertLess(t["crush"][0], t["crush"][1])

    def test_pandas_table(self):
        try:
            import pandas  # noqa: F401
        except ImportError:
            pandas = None
        if pandas is None or not mrcrash.HAVE_NUMPY:
            with self.assertRaises(ImportError):
                mrcrash.sweep(MODEL, grid={"speed": [8.0]}, table="pandas")
            return
        df = mrcrash.sweep(MODEL, grid={"speed": [8.0]}, table="pandas")
        self.assertEqual(list(df.columns), ["speed", "decel", "crush", "status"])


if __name__ == "__main__":
    unittest.main()
