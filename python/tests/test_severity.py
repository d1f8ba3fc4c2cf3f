"""Crash severity from Python: the metrics of a constant deceleration against their closed forms
(derived in tests/test_severity.c), the CFC filter's gain at DC and at 5/3 CFC, conditions never
met, bad input, and the pulse of a crash run's node against the run's exact peak deceleration."""

import math
import unittest

import mrcrash
from mrcrash import MrcrashError, Status
from mrcrash import severity
from mrcrash.severity import G, Pulse

from support import Case, tolist


def square(A, t_off, t_end, h=1e-4, edge=1e-9):
    """-A from 0 to t_off, then 0, with a sample 1e-9 s past the edge."""
    t, a = [], []
    i = 0
    while i * h <= t_end + 1e-12:
        ti = i * h
        if t and t[-1] < t_off and ti >= t_off - 2 * edge:
            t += [t_off, t_off + edge]
            a += [-A, 0.0]
        if not t or ti > t[-1] + 2 * edge:
            t.append(ti)
            a.append(-A if ti < t_off else 0.0)
        i += 1
    return t, a


class ConstantDeceleration(Case):
    A, V0 = 100.0, 20.0

    def setUp(self):
        self.t, self.a = square(self.A, self.V0 / self.A, 0.3)
        self.p = Pulse(self.t, self.a, self.V0)

    def tearDown(self):
        self.p.close()

    def test_closed_forms(self):
        A = self.A
        self.assertClose(self.p.asi().value, A / (12 * G), 1e-12)
        tstar = math.sqrt(1.2 / A)
        thiv = self.p.thiv()
        self.assertClose(thiv.time, tstar, 1e-10)
        self.assertClose(thiv.value, A * tstar * 3.6, 1e-10)
        self.assertClose(self.p.phd().value, A / G, 1e-12)
        olc = self.p.olc()
        t1 = math.sqrt(0.13 / A)
        self.assertClose(olc.t1, t1, 1e-10)
        self.assertClose(olc.t2, t1 + 0.47 / (A * t1), 1e-10)
        self.assertClose(olc.value, A * 60 / 47 / G, 1e-10)
        self.assertClose(self.p.crush().value, self.V0 ** 2 / (2 * A), 1e-9)
        self.assertClose(self.p.max_decel().value, A / G, 1e-15)
        # HIC of the 0.2 s square pulse: every window of the full length, (A/g)^2.5 * window
        self.assertClose(self.p.hic(0.015).value, 0.015 * (A / G) ** 2.5, 1e-9)
        self.assertClose(self.p.hic(0.036).value, 0.036 * (A / G) ** 2.5, 1e-9)

    def test_metrics_table(self):
        m = severity.metrics(self.t, self.a, self.V0)
        self.assertEqual([n for n, _ in severity.METRICS], list(m))
        self.assertClose(m["olc"].value, self.A * 60 / 47 / G, 1e-10)
        self.assertClose(m["olc"].time, self.p.olc().t2, 0.0)

    def test_channels(self):
        ay = [0.6 * x for x in self.a]
        self.p.set_axis("y", ay)
        self.assertClose(self.p.asi().value,
                         math.hypot(self.A / (12 * G), 0.6 * self.A / (9 * G)), 1e-12)
        self.assertAllClose(self.p.channel("y"), ay, 0.0)
        self.p.set_axis("y", None)
        self.assertClose(self.p.asi().value, self.A / (12 * G), 1e-12)
        with self.assertRaises(ValueError):
            self.p.set_axis("w", ay)


class Filter(Case):
    def test_dc_and_cutoff(self):
        fs, cfc = 10000.0, 60.0
        t = [i / fs for i in range(10000)]
        self.assertAllClose(severity.cfc_filter(t, [2.5] * len(t), cfc), [2.5] * len(t), 1e-12)
        f = cfc * 5 / 3
        y = tolist(severity.cfc_filter(t, [math.sin(2 * math.pi * f * x) for x in t], cfc))
        # amplitude over whole periods in the middle of the record, by projection
        i0, m = 2500, int(round(50 * fs / f))
        s = sum(y[i] * math.sin(2 * math.pi * f * t[i]) for i in range(i0, i0 + m))
        c = sum(y[i] * math.cos(2 * math.pi * f * t[i]) for i in range(i0, i0 + m))
        self.assertClose(2 * math.hypot(s, c) / m, math.sqrt(0.5), 0.01)

    def test_refusals(self):
        t = [i * 1e-4 for i in range(100)]
        t[50] += 0.3e-4
        with self.assertRaises(MrcrashError) as ctx:
            severity.cfc_filter(t, [0.0] * 100, 60)
        self.assertStatus(ctx, Status.ERR_SAMPLING)
        with Pulse(t, [0.0] * 100, 10.0) as p, self.assertRaises(MrcrashError) as ctx:
            p.filter(60)
        self.assertStatus(ctx, Status.ERR_SAMPLING)
        self.assertIn("t[50]", ctx.exception.message)
        with self.assertRaises(MrcrashError) as ctx:
            severity.cfc_filter([i * 1e-3 for i in range(10)], [0.0] * 10, 1000)
        self.assertStatus(ctx, Status.ERR_SAMPLING)


class Conditions(Case):
    def test_not_attained_and_bad_input(self):
        t, a = [0.0, 0.1], [-5.0, -5.0]  # a gentle 0.1 s pulse: the head travels 0.025 m
        with Pulse(t, a, 10.0) as p:
            with self.assertRaises(MrcrashError) as ctx:
                p.thiv()
            self.assertStatus(ctx, Status.ERR_NOT_ATTAINED)
            self.assertIn("0.6 m", ctx.exception.message)
            m = p.metrics()
            self.assertIsNone(m["thiv"])
            self.assertIsNone(m["olc"])
            self.assertClose(m["max_decel"].value, 5.0 / G, 1e-15)
        with self.assertRaises(MrcrashError) as ctx:
            Pulse([0.0, 0.0], [1.0, 1.0], 10.0)
        self.assertStatus(ctx, Status.ERR_VALUE)
        with self.assertRaises(ValueError):
            Pulse([0.0, 1.0], [1.0], 10.0)
        with self.assertRaises(MrcrashError) as ctx:
            Pulse([0.0, 1.0], [1.0, 1.0], -1.0)
        self.assertStatus(ctx, Status.ERR_VALUE)


class OnAResult(Case):
    def test_occupant_pulse_of_a_run(self):
        """The samples' peak deceleration at 10 kHz agrees with the run's exact peak to the
        sampling error (the peak is smooth: O(h^2) of its curvature)."""
        model = mrcrash.build_model("2dof_integrated_m1", speed=mrcrash.kmh(35), voltage=2.25)
        try:
            res = mrcrash.run(model, t_end=0.3,
                              sample_dt=1e-4, method="rk45_hyst", rtol=1e-9, atol=1e-12)
            node = model.occupant
            with severity.result_pulse(res, node, mrcrash.kmh(35)) as p:
                exact = res.max_abs_a(node)
                self.assertClose(p.max_decel().value, exact.value / G, 1e-5)
                self.assertGreater(p.olc().value, 0.0)
        finally:
            model.close()


class RunPulse(Case):
    def test_pulse_of_a_run_against_samples(self):
        """The pulse recorded from the run is the limit of its samples: 10 kHz samples are within
        their O(h^2) error of it, and its peak deceleration is the run's located peak."""
        model = mrcrash.build_model("2dof_integrated_m1", speed=mrcrash.kmh(35), voltage=2.25)
        try:
            p, res = severity.run_pulse(model, model.occupant, t_end=0.2, sample_dt=1e-4,
                                        formulation="hysteresis", rtol=1e-10, atol=1e-12)
            with p, res:
                self.assertGreater(len(p), res.sample_count)  # samples and step ends
                self.assertClose(p.max_decel().value, res.max_abs_a(model.occupant).value / G, 1e-8)
                with severity.result_pulse(res, model.occupant, mrcrash.kmh(35)) as s:
                    for name in ("asi", "olc", "thiv", "delta_v"):
                        self.assertClose(getattr(s, name)()[0], getattr(p, name)()[0], 1e-5, 0.0, name)
        finally:
            model.close()


if __name__ == "__main__":
    unittest.main()
