"""mrcrash.sweep against independent truth: each row of a grid equals mrcrash.run on a model built
with that row's parameters (bit for bit), the threaded table equals the single-thread one, KE(0)
follows the row's speed and mass in closed form, a Latin hypercube puts one sample in every
stratum of every parameter, a case the library refuses keeps its status and NaN outputs while the
others are computed, and bad names, widths and values raise errors naming the row and column."""

import math
import sys
import unittest

import mrcrash
from mrcrash import Status, severity

from support import Case, header_enum_values

MODEL = "2dof_integrated_m1"
RUN = dict(t_end=0.3, sample_dt=0.0, rtol=1e-6, formulation="hysteresis",
           peaks=["node_max_abs_a", "node_max_x"])


def reference(speed, voltage, size):
    net = mrcrash.build_model(MODEL, speed=speed, voltage=voltage)
    for p in ("c0a", "c0b", "alpha_a", "alpha_b"):
        net.set_mra_param(net.mra, p, size * net.get_mra_param(net.mra, p))
    r = net.run(**RUN)
    return r.peak("node_max_abs_a", net.occupant).value, r.peak("node_max_x", net.front).value


def _relative_motion(t, y, x, v, a, d, ddot, f):
    """Monitor (module level, so a Dask worker could unpickle it): the occupant's travel relative
    to the front (node 2 minus node 1, m) and the front's velocity (m/s)."""
    return (x[2] - x[1], v[1])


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

    def test_monitor_outputs_equal_standalone_runs(self):
        grid = {"speed_kmh": [40.0, 70.0], "voltage": [0.0, 2.25]}
        outputs = ["monitor:0", "monitor_time:0", "monitor_min:1", "monitor_min_time:1", "crush"]
        rows = mrcrash.sweep(MODEL, grid=grid, outputs=outputs, monitor=_relative_motion,
                             workers=2, chunk=1, table="dicts")
        for r in rows:
            self.assertEqual(r["status"], 0)
            net = mrcrash.build_model(MODEL, speed=r["speed_kmh"] / 3.6, voltage=r["voltage"])
            res = net.run(monitor=_relative_motion, n_monitors=2, **dict(RUN, peaks=["node_max_x"]))
            want = (res.monitor(0, "max").value, res.monitor(0, "max").time,
                    res.monitor(1, "min").value, res.monitor(1, "min").time,
                    res.peak("node_max_x", net.front).value)
            self.assertEqual(tuple(r[k] for k in outputs), want, r)
        # the occupant overtakes the front: their gap closes, then opens again
        self.assertGreater(rows[0]["monitor:0"], 0.0)
        with self.assertRaisesRegex(ValueError, "n_monitors = 2 without a monitor"):
            mrcrash.sweep(MODEL, grid=grid, n_monitors=2)

    def test_metric_outputs_equal_pulse_runs(self):
        # 2 km/h: neither OLC's 65 mm of free flight nor THIV's 0.6 m is reached within the crash
        kmh = [2.0, 56.0, 80.0]
        outputs = ["metric:olc:occupant", "metric_time:olc:occupant", "metric:thiv:front",
                   "metric:max_decel:occupant", "metric:asi:front", "crush"]
        rows = mrcrash.sweep(MODEL, grid={"speed_kmh": kmh}, outputs=outputs, table="dicts")
        sim = dict(t_end=0.3, sample_dt=0.0, rtol=1e-6, formulation="hysteresis")
        for r in rows:
            net = mrcrash.build_model(MODEL, speed=r["speed_kmh"] / 3.6)
            occ, res = severity.run_pulse(net, net.occupant, **sim)
            front, _ = severity.run_pulse(net, net.front, **sim)
            want, codes = [], []
            for fn, pick in ((occ.olc, lambda m: [m.value, m.t2]),
                             (front.thiv, lambda m: [m.value]),
                             (occ.max_decel, lambda m: [m.value]),
                             (front.asi, lambda m: [m.value])):
                try:
                    want.extend(pick(fn()))
                except mrcrash.MrcrashError as e:  # the batch's NaN and status
                    want.extend([math.nan] * (2 if fn == occ.olc else 1))
                    codes.append(e.code)
            want.append(res.peak("node_max_x", net.front).value)
            got = [r[k] for k in outputs]
            self.assertEqual([repr(x) for x in got], [repr(x) for x in want], r)
            self.assertEqual(r["status"], codes[0] if codes else 0, r)
        self.assertEqual(rows[0]["status"], Status.ERR_NOT_ATTAINED)
        self.assertEqual([r["status"] for r in rows[1:]], [0, 0])
        self.assertGreater(rows[0]["crush"], 0.0)
        self.assertGreater(rows[2]["metric:olc:occupant"], rows[1]["metric:olc:occupant"])
        with self.assertRaisesRegex(ValueError, r"unknown metric 'olx'"):
            mrcrash.sweep(MODEL, grid={"speed": [1.0]}, outputs=["metric:olx:occupant"])

    def test_metric_names_follow_the_header(self):
        keys = {k: v for k, v in header_enum_values("BATCH_METRIC_").items() if k != "COUNT"}
        self.assertEqual({n.upper(): i for i, n in enumerate(sys.modules["mrcrash.sweep"].METRICS)},
                         keys)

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
