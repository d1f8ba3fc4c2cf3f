"""The MRA wrapper: parameters as attributes and keywords (Table 2 defaults, bounds, refusals),
voltage and state, model exchange against the closed forms of the paper's eqs 1-7 written out
here, co-simulation against an independent tight-tolerance integration of the same equations
(through the library's generic integrator and a Python right-hand side), and the handle's life
cycle."""

import copy
import gc
import math
import sys
import unittest

import mrcrash
from mrcrash import MRA, MrcrashError, Status

from support import Case

# The paper's Table 2 by parameter key (SI units).
TABLE2 = [2100.0, 350.0, 28300.0, 295.0, 14000.0, 69500.0, 4690.0, 500.0, 0.143, 3.63e6, 3.63e6,
          301.0, 2.0, 190.0]


def spencer(p, s, d, ddot, v):
    """Eqs 1-7 written out: (F, ydot, zdot, udot, f0, c) at stroke d, rate ddot, voltage v."""
    c0a, c0b, c1a, c1b, aa, ab, k0, k1, x0, gamma, beta, A, n, eta = p
    y, z, u = s
    alpha, c0, c1 = aa + ab * u, c0a + c0b * u, c1a + c1b * u
    ydot = (alpha * z + c0 * ddot + k0 * (d - y)) / (c0 + c1)
    F = c1 * ydot + k1 * (d - x0)
    r = ddot - ydot
    zdot = -gamma * abs(r) * z * abs(z) ** (n - 1) - beta * r * abs(z) ** n + A * r
    udot = -eta * (u - v)
    f0 = c1 / (c0 + c1) * (alpha * z + k0 * (d - y)) + k1 * (d - x0)
    c = c0 * c1 / (c0 + c1)
    return F, ydot, zdot, udot, f0, c


class Parameters(Case):
    def test_defaults_are_table_2(self):
        with MRA() as m:
            self.assertEqual([m.get(k) for k in range(len(TABLE2))], TABLE2)
            self.assertEqual(list(m.params().values()), TABLE2)
            self.assertEqual(list(m.params()), list(mrcrash.PARAM_NAMES))
        self.assertEqual([mrcrash.param_default(k) for k in range(len(TABLE2))], TABLE2)

    def test_attributes_and_keywords(self):
        names = mrcrash.PARAM_NAMES
        with MRA(**{names[0]: 2500.0, names[8]: 0.0}, voltage=1.5) as m:
            self.assertEqual(getattr(m, names[0]), 2500.0)
            self.assertEqual(getattr(m, names[8]), 0.0)
            setattr(m, names[4], 15000.0)
            self.assertEqual(m.get(names[4]), 15000.0)
            self.assertEqual(m.get(4), 15000.0)
            m.set(names[13], 100.0)
            self.assertEqual(getattr(m, names[13]), 100.0)
            self.assertEqual(m.voltage, 1.5)
            # created at 1.5 V: the filter starts at the commanded voltage
            self.assertEqual(m.state, (0.0, 0.0, 1.5))

    def test_unknown_keyword(self):
        with self.assertRaises(TypeError):
            MRA(no_such_parameter=1.0)

    def test_bounds(self):
        for key, name in enumerate(mrcrash.PARAM_NAMES):
            lo, hi = mrcrash.param_bounds(name)
            self.assertLessEqual(lo, TABLE2[key], name)
            self.assertGreaterEqual(hi, TABLE2[key], name)
        self.assertEqual(mrcrash.param_bounds(0), (0.0, math.inf))
        self.assertEqual(mrcrash.param_bounds(8)[0], -math.inf)  # x0: any finite
        self.assertEqual(mrcrash.param_bounds(12)[0], 1.0)  # n >= 1

    def test_bad_value_is_refused_and_leaves_the_device(self):
        with MRA() as m:
            name = mrcrash.PARAM_NAMES[0]
            with self.assertRaises(MrcrashError) as ctx:
                setattr(m, name, -1.0)
            self.assertStatus(ctx, Status.ERR_VALUE)
            self.assertEqual(ctx.exception.status, Status.ERR_VALUE)
            self.assertIn("MRC_ERR_VALUE", str(ctx.exception))
            self.assertEqual(m.errmsg, ctx.exception.message)
            self.assertEqual(getattr(m, name), TABLE2[0])
            for bad in (math.nan, math.inf):
                with self.assertRaises(MrcrashError) as ctx:
                    m.set(12, bad)
                self.assertStatus(ctx, Status.ERR_VALUE)
            with self.assertRaises(MrcrashError) as ctx:
                m.set(12, 0.5)  # n >= 1
            self.assertStatus(ctx, Status.ERR_VALUE)
            with self.assertRaises(MrcrashError) as ctx:
                m.set(13, 0.0)  # eta > 0
            self.assertStatus(ctx, Status.ERR_VALUE)

    def test_bad_key(self):
        with MRA() as m:
            with self.assertRaises(MrcrashError) as ctx:
                m.set(99, 1.0)
            self.assertStatus(ctx, Status.ERR_KEY)
            with self.assertRaises(MrcrashError) as ctx:
                m.get(-1)
            self.assertStatus(ctx, Status.ERR_KEY)
            with self.assertRaises(ValueError):
                m.set("no_such_parameter", 1.0)
        with self.assertRaises(MrcrashError) as ctx:
            mrcrash.param_default(14)
        self.assertStatus(ctx, Status.ERR_KEY)


class VoltageAndState(Case):
    def test_voltage(self):
        with MRA() as m:
            self.assertEqual(m.voltage, 0.0)
            m.voltage = 2.25
            self.assertEqual(m.voltage, 2.25)
            self.assertEqual(m.state[2], 0.0)  # u is a state: it only follows through eq 7
            m.reset()
            self.assertEqual(m.state, (0.0, 0.0, 2.25))
            with self.assertRaises(MrcrashError) as ctx:
                m.voltage = -0.1
            self.assertStatus(ctx, Status.ERR_VALUE)
            self.assertEqual(m.voltage, 2.25)

    def test_state(self):
        with MRA() as m:
            m.state = (0.01, -0.002, 1.0)
            self.assertEqual(m.state, (0.01, -0.002, 1.0))
            with self.assertRaises(MrcrashError) as ctx:
                m.state = (0.0, math.nan, 0.0)
            self.assertStatus(ctx, Status.ERR_VALUE)
            self.assertEqual(m.state, (0.01, -0.002, 1.0))
            with self.assertRaises(ValueError):
                m.state = (0.0, 0.0)

    def test_clone_is_independent(self):
        with MRA(voltage=1.5) as m:
            m.state = (0.001, 0.002, 0.5)
            m.interp = "linear"
            twin = m.clone()
            self.assertEqual(twin.params(), m.params())
            self.assertEqual(twin.state, m.state)
            self.assertEqual(twin.voltage, 1.5)
            self.assertEqual(twin.interp, mrcrash.Interp.LINEAR)
            twin.set(0, 1.0)
            twin.state = (0.0, 0.0, 0.0)
            self.assertEqual(m.get(0), TABLE2[0])
            self.assertEqual(m.state, (0.001, 0.002, 0.5))
            deep = copy.deepcopy(m)
            self.assertEqual(deep.state, m.state)
            twin.close()
            deep.close()


class ModelExchange(Case):
    POINTS = [(0.0, 0.0, (0.0, 0.0, 0.0), 0.0), (0.012, 0.3, (0.002, 0.004, 1.2), 2.25),
              (-0.03, -1.7, (-0.01, -0.006, 0.4), 0.75), (0.2, 9.7, (0.15, 0.0058, 2.0), 2.25)]

    def test_against_the_closed_forms(self):
        with MRA() as m:
            for d, ddot, s, v in self.POINTS:
                m.voltage = v
                F, ydot, zdot, udot, f0, c = spencer(TABLE2, s, d, ddot, v)
                f0_lib, c_lib = m.affine(d, state=s)
                self.assertClose(f0_lib, f0, 1e-13, 1e-9)
                self.assertClose(c_lib, c, 1e-14)
                self.assertClose(m.force(d, ddot, state=s), F, 1e-13, 1e-9)
                self.assertAllClose(m.derivs(d, ddot, state=s), (ydot, zdot, udot), 1e-12, 1e-12)
                # the affine contract
                self.assertClose(m.force(d, ddot, state=s), f0_lib + c_lib * ddot, 1e-13, 1e-9)

    def test_own_state_when_none(self):
        with MRA(voltage=0.75) as m:
            m.state = (0.003, 0.001, 0.6)
            self.assertEqual(m.force(0.01, 0.2), m.force(0.01, 0.2, state=m.state))
            self.assertEqual(m.derivs(0.01, 0.2), m.derivs(0.01, 0.2, state=m.state))
            self.assertEqual(m.affine(0.01), m.affine(0.01, state=m.state))

    def test_non_finite_input(self):
        with MRA() as m:
            with self.assertRaises(MrcrashError) as ctx:
                m.derivs(math.nan, 0.0)
            self.assertStatus(ctx, Status.ERR_VALUE)

    def test_overflow_is_an_error(self):
        # finite parameters whose product overflows: an error, never inf or NaN
        with MRA(c0a=sys.float_info.max) as m:
            with self.assertRaises(MrcrashError) as ctx:
                m.force(0.1, 1.0)
            self.assertStatus(ctx, Status.ERR_VALUE)
            self.assertIn("overflow", ctx.exception.message)

    def test_advanced_state_can_be_set_again(self):
        # this host step left u = -4e-16 < 0 behind, which set_state then refused
        with MRA() as m:
            m.advance(0.004389, 12.8 * 0.004389, 12.8)
            self.assertGreaterEqual(m.state[2], 0.0)
            m.state = m.state


def sinusoid(amplitude, hz):
    w = 2 * math.pi * hz
    return (lambda t: amplitude * math.sin(w * t)), (lambda t: amplitude * w * math.cos(w * t))


class CoSimulation(Case):
    def test_matches_an_independent_integration(self):
        # Fig. 4's excitation: 1.5 cm at 2.5 Hz, one period, here at 1.5 V.
        d, ddot = sinusoid(0.015, 2.5)
        volts, dt, steps = 1.5, 1e-3, 400
        with MRA(voltage=volts) as m:
            times = [i * dt for i in range(steps + 1)]
            forces = m.drive(times, [d(t) for t in times], [ddot(t) for t in times])
            self.assertClose(m.time, times[-1], 1e-12)
            self.assertAllClose(m.stroke, (d(times[-1]), ddot(times[-1])), 1e-9, 1e-12)
            energy = m.energy

            # Reference: (y, z, u, E) with E' = F*ddot, integrated to tight tolerances.
            def rhs(t, s):
                F, ydot, zdot, udot, _, _ = spencer(TABLE2, s[:3], d(t), ddot(t), volts)
                return [ydot, zdot, udot, F * ddot(t)]

            with mrcrash.Ode(rhs, [0.0, 0.0, volts, 0.0], rtol=1e-11, atol=1e-13) as ode:
                ref = [spencer(TABLE2, [0.0, 0.0, volts], d(0), ddot(0), volts)[0]]
                for t in times[1:]:
                    s = ode.evolve(t)
                    ref.append(spencer(TABLE2, s[:3], d(t), ddot(t), volts)[0])
                ref_energy = ode.y[3]
        peak = max(abs(f) for f in ref)
        self.assertGreater(peak, 500.0)  # a real load, not a resting device
        self.assertAllClose(forces, ref, 0.0, 1e-5 * peak, "force")
        self.assertClose(energy, ref_energy, 1e-5)
        self.assertGreater(energy, 0.0)  # a damper absorbs over a closed cycle

    def test_force_grows_with_voltage(self):
        # Fig. 4a: the damping force increases with the applied voltage.
        d, ddot = sinusoid(0.015, 2.5)
        times = [i * 1e-3 for i in range(801)]
        peaks = []
        for v in (0.0, 0.75, 1.5, 2.25):
            with MRA(voltage=v) as m:
                f = m.drive(times, [d(t) for t in times], [ddot(t) for t in times])
                peaks.append(max(abs(x) for x in f[400:]))
        self.assertEqual(peaks, sorted(peaks))
        self.assertGreater(peaks[-1], 2.0 * peaks[0])

    def test_interpolations_agree_on_a_linear_stroke(self):
        # Constant rate: Hermite and linear interpolation describe the same path.
        rate, dt = 0.05, 2e-3
        out = []
        for how in (mrcrash.Interp.HERMITE, "linear"):
            with MRA(voltage=1.0, interp=how) as m:
                m.set_stroke(0.0, rate)
                out.append([m.advance(dt, rate * dt * (i + 1), rate) for i in range(50)])
        self.assertAllClose(out[0], out[1], 1e-9, 1e-9)

    def test_advance_errors_leave_the_device(self):
        with MRA() as m:
            m.set_stroke(0.0, 0.1)
            m.advance(1e-3, 1e-4, 0.1)
            before = (m.time, m.state, m.stroke, m.energy)
            for dt in (0.0, -1e-3, math.inf, 1e-300):  # 1e-300: below the 1e-15 s floor
                with self.assertRaises(MrcrashError) as ctx:
                    m.advance(dt, 2e-4, 0.1)
                self.assertStatus(ctx, Status.ERR_ARG)
            with self.assertRaises(MrcrashError) as ctx:
                m.advance(1e-3, math.nan, 0.1)
            self.assertStatus(ctx, Status.ERR_VALUE)
            self.assertEqual((m.time, m.state, m.stroke, m.energy), before)
            with self.assertRaises(MrcrashError) as ctx:
                m.set_stroke(math.inf, 0.0)
            self.assertStatus(ctx, Status.ERR_VALUE)

    def test_integrator_counters(self):
        with MRA(voltage=1.0) as m:
            self.assertEqual(m.stats, {"steps": 0, "accepted": 0, "rejected": 0, "rhs_calls": 0,
                                       "jacobians": 0, "lu": 0, "method_switches": 0})
            m.set_stroke(0.0, 0.2)
            m.advance(0.01, 0.002, 0.2)
            stats = m.stats
            self.assertGreater(stats["accepted"], 0)
            self.assertEqual(stats["steps"], stats["accepted"] + stats["rejected"])
            self.assertGreater(stats["rhs_calls"], 0)
            self.assertEqual(m.stat(mrcrash.Stat.ACCEPTED), stats["accepted"])
            with self.assertRaises(MrcrashError) as ctx:
                m.stat(9)
            self.assertStatus(ctx, Status.ERR_KEY)

    def test_interpolation_keys(self):
        with MRA() as m:
            self.assertEqual(m.interp, mrcrash.Interp.HERMITE)
            m.interp = mrcrash.Interp.LINEAR
            self.assertEqual(m.interp, mrcrash.Interp.LINEAR)
            with self.assertRaises(MrcrashError) as ctx:
                m.interp = 7
            self.assertStatus(ctx, Status.ERR_KEY)
            self.assertEqual(m.interp, mrcrash.Interp.LINEAR)
            with self.assertRaises(ValueError):
                m.interp = "cubic"
            self.assertIn("voltage=0 V", repr(m))

    def test_reset_clears_the_history(self):
        with MRA(voltage=2.0) as m:
            m.set_stroke(0.0, 0.2)
            m.advance(0.01, 0.002, 0.2)
            m.reset()
            self.assertEqual((m.time, m.stroke, m.energy), (0.0, (0.0, 0.0), 0.0))
            self.assertEqual(m.state, (0.0, 0.0, 2.0))


class LifeCycle(Case):
    def test_use_after_close(self):
        m = MRA()
        m.close()
        self.assertTrue(m.closed)
        for use in (lambda: m.voltage, lambda: m.force(0.0, 0.0), lambda: m.set(0, 1.0),
                    lambda: getattr(m, mrcrash.PARAM_NAMES[0]), lambda: m.clone(),
                    lambda: m.advance(1e-3, 0.0, 0.0)):
            with self.assertRaises(mrcrash.ClosedError) as ctx:
                use()
            self.assertIn("closed", str(ctx.exception))
        m.close()  # twice is harmless
        self.assertIn("closed", repr(m))

    def test_context_manager_closes(self):
        with MRA() as m:
            self.assertFalse(m.closed)
        self.assertTrue(m.closed)
        with self.assertRaises(mrcrash.ClosedError):
            with m:
                pass

    def test_garbage_collector_frees_once(self):
        freed = []
        m = MRA(voltage=1.0)
        real_free = m._free
        m._free = lambda ptr: (freed.append(1), real_free(ptr))
        m.force(0.01, 0.1)
        del m
        gc.collect()
        self.assertEqual(freed, [1])

    def test_close_frees_once(self):
        freed = []
        m = MRA()
        real_free = m._free
        m._free = lambda ptr: (freed.append(1), real_free(ptr))
        m.close()
        m.close()
        del m
        gc.collect()
        self.assertEqual(freed, [1])


if __name__ == "__main__":
    unittest.main()
