"""Crash runs from Python against independent truth: user monitors on the Kelvin-Voigt crash (the
maximum of x equals the built-in peak crush, v's zero crossings fall where the closed-form velocity
vanishes), the hysteresis formulation chosen apart from the method, the kinetic-energy series and
the work-energy residual, and the monitor's failures (an exception is raised again after the run,
a nested run inside the monitor is refused)."""

import math
import unittest

import mrcrash
from mrcrash import CallbackError, MrcrashError, Network, Status
from mrcrash import PeakValue as PeakValueOf

from support import Case, header_enum_values

M, K, C, V0 = 873.0, 344150.0, 2427.0, 35.0 / 3.6
S = C / (2.0 * M)
WD = math.sqrt(K / M - S * S)
T_STAR = math.atan(WD / S) / WD  # first zero of the closed-form velocity


def x_closed(t):
    return V0 / WD * math.exp(-S * t) * math.sin(WD * t)


def kelvin_voigt():
    net = Network()
    m = net.add_mass(M, 0.0, V0)
    w = net.add_fixed(0.0)
    net.add_spring(m, w, K)
    net.add_dashpot(m, w, C)
    net.finalize()
    return net, m


def one_dof_mra():
    net = Network()
    m = net.add_mass(M, 0.0, V0)
    w = net.add_fixed(0.0)
    net.add_spring(m, w, K)
    net.add_dashpot(m, w, C)
    device = mrcrash.MRA(voltage=2.25, state=(0.0, 0.0, 0.0))
    net.add_mra(m, w, device, 2)
    net.finalize()
    return net, m


class Monitors(Case):
    def test_extrema_and_crossings_of_the_kelvin_voigt_crash(self):
        net, m = kelvin_voigt()
        r = net.run(t_end=0.5, rtol=1e-10, atol=1e-13,
                    monitor=lambda t, y, x, v, a, d, ddot, f: (x[m], v[m]), n_monitors=2)
        self.assertEqual(r.monitor_count, 2)
        peak = r.max_x(m)
        mx = r.monitor(0, "max")
        self.assertAlmostEqual(mx.value, peak.value, delta=1e-12 * peak.value)
        self.assertAlmostEqual(mx.time, peak.time, delta=1e-12)
        period = math.pi / WD
        mn = r.monitor(0, mrcrash.MonitorExtremum.MIN)
        self.assertAlmostEqual(mn.time, T_STAR + period, delta=1e-6)
        self.assertAlmostEqual(mn.value, x_closed(T_STAR + period), delta=1e-9 * peak.value)
        cross = r.crossings(1)
        self.assertEqual(cross.directions, [-1, 1, -1])
        for k, t in enumerate(cross.times):
            self.assertAlmostEqual(t, T_STAR + k * period, delta=1e-9)
        x_cross = r.crossings(0)  # x returns through 0 half a period after each velocity zero
        self.assertEqual(x_cross.directions, [-1, 1, -1])
        for k, t in enumerate(x_cross.times):
            self.assertAlmostEqual(t, (k + 1) * period, delta=1e-9)
        with self.assertRaises(MrcrashError) as cm:
            r.monitor(2)
        self.assertEqual(cm.exception.code, Status.ERR_RANGE)

    def test_exception_in_the_monitor_is_raised_after_the_run(self):
        net, m = kelvin_voigt()

        def monitor(t, y, x, v, a, d, ddot, f):
            if t > 0.01:
                raise KeyError("stop here")
            return [x[m]]

        with self.assertRaises(CallbackError) as cm:
            net.run(t_end=0.1, monitor=monitor, n_monitors=1)
        self.assertIsInstance(cm.exception.__cause__, KeyError)
        self.assertIn("monitor", cm.exception.message)
        # a wrong number of values is an error of the same kind, and the network still runs
        with self.assertRaises(CallbackError) as cm:
            net.run(t_end=0.1, monitor=lambda *args: [1.0, 2.0], n_monitors=1)
        self.assertIsInstance(cm.exception.__cause__, ValueError)
        self.assertGreater(net.run(t_end=0.1).max_x(m).value, 0.0)
        with self.assertRaises(ValueError):
            net.run(t_end=0.1, n_monitors=1)  # no monitor
        # n_monitors left out: counted from one call at the initial state
        r = net.run(t_end=0.1, monitor=lambda t, y, x, v, a, d, ddot, f: (v[m], f[0], f[1]))
        self.assertEqual(r.monitor_count, 3)
        self.assertEqual(r.monitor(0, "max"), PeakValueOf(V0, 0.0))

    def test_a_run_inside_the_monitor_is_refused(self):
        net, m = kelvin_voigt()
        seen = []

        def monitor(t, y, x, v, a, d, ddot, f):
            if not seen:
                try:
                    net.run(t_end=0.01)
                except MrcrashError as exc:
                    seen.append(exc.code)
            return [x[m]]

        r = net.run(t_end=0.2, rtol=1e-10, atol=1e-13, monitor=monitor, n_monitors=1)
        self.assertEqual(seen, [Status.ERR_STATE])
        self.assertAlmostEqual(r.max_x(m).value, x_closed(T_STAR), delta=1e-8)


class Formulations(Case):
    def test_enums_follow_the_header(self):
        for py_enum, prefix in ((mrcrash.Formulation, "FORMULATION_"),
                                (mrcrash.MonitorExtremum, "MONITOR_")):
            self.assertEqual({e.name: int(e) for e in py_enum}, header_enum_values(prefix))
        self.assertEqual(int(mrcrash.Series.KINETIC_ENERGY), 12)

    def test_hysteresis_with_every_method(self):
        net, m = one_dof_mra()
        ref = net.run(t_end=0.3, rtol=1e-11, atol=1e-14, sample_dt=0.0).max_x(m).value
        for method, extra in (("rk45", dict(rtol=1e-9)), ("rodas", dict(rtol=1e-8)),
                              ("rk4", dict(h=2e-5))):
            r = net.run(t_end=0.3, method=method, formulation="hysteresis", sample_dt=0.0, **extra)
            self.assertAlmostEqual(r.max_x(m).value, ref, delta=1e-6 * ref, msg=method)
        alias = net.run(t_end=0.3, method="rk45_hyst", sample_dt=0.0)
        both = net.run(t_end=0.3, formulation="hysteresis", sample_dt=0.0)
        self.assertEqual(alias.max_x(m), both.max_x(m))
        with self.assertRaises(ValueError):
            net.run(formulation="exact")


class Energies(Case):
    def test_kinetic_energy_and_work_energy_residual(self):
        net, m = one_dof_mra()
        r = net.run(t_end=0.3, rtol=1e-9, atol=1e-12, formulation="hysteresis")
        ke = r.kinetic_energy
        v = r.v(m)
        for j in range(len(ke)):
            self.assertAlmostEqual(ke[j], 0.5 * M * v[j] ** 2, delta=1e-9 * ke[0])
        we = r.work_energy
        self.assertAlmostEqual(we.ke0, 0.5 * M * V0 ** 2, delta=1e-12 * we.ke0)
        self.assertLess(we.residual_max, 1e-6 * we.ke0)
        self.assertLessEqual(abs(we.residual_end), we.residual_max)
        # the same balance from the series with the MRA's energy left out does not hold
        absorbed = [r.energy(0), r.energy(1)]
        worst = max(abs(we.ke0 - ke[j] - absorbed[0][j] - absorbed[1][j]) for j in range(len(ke)))
        self.assertGreater(worst, 1e-3 * we.ke0)


if __name__ == "__main__":
    unittest.main()
