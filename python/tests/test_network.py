"""Networks and runs: the 1-DoF Kelvin-Voigt crash against its closed-form free vibration
(positions, exact peaks, work-energy balance), the right-hand side and evaluation at a known
state, an MRA element against an independent integration of eqs 1-7, voltage schedules and Python
controllers (equal to the constant-voltage run, exceptions chained, step rejection, kept alive),
every refusal with its status code, and use after close."""

import gc
import math
import unittest

import mrcrash
from mrcrash import MRA, MrcrashError, Network, Status

from support import Case, header_enum_values
from test_mra import TABLE2, spencer

M, K, C = 873.0, 344150.0, 2427.0  # the paper's 1-DoF structure (Table 4)
V0 = 35 / 3.6


def kelvin_voigt(t, m=M, k=K, c=C, v0=V0):
    """Closed form of m x'' + c x' + k x = 0, x(0) = 0, x'(0) = v0: (x, v, a)."""
    wn = math.sqrt(k / m)
    zeta = c / (2 * math.sqrt(k * m))
    wd = wn * math.sqrt(1 - zeta * zeta)
    s = zeta * wn
    e = math.exp(-s * t)
    x = v0 / wd * e * math.sin(wd * t)
    v = v0 * e * (math.cos(wd * t) - s / wd * math.sin(wd * t))
    a = -(k * x + c * v) / m
    return x, v, a


def golden_max(f, lo, hi, tol=1e-13):
    """Maximum of a unimodal f on [lo, hi]: (argmax, max)."""
    g = (math.sqrt(5) - 1) / 2
    a, b = lo, hi
    while b - a > tol:
        c, d = b - g * (b - a), a + g * (b - a)
        if f(c) > f(d):
            b = d
        else:
            a = c
    t = (a + b) / 2
    return t, f(t)


def one_dof(v0=V0):
    net = Network()
    barrier = net.add_fixed(0.0)
    mass = net.add_mass(M, 0.0, v0)
    spring = net.add_spring(mass, barrier, K)
    dashpot = net.add_dashpot(mass, barrier, C)
    net.finalize()
    return net, barrier, mass, spring, dashpot


class KelvinVoigt(Case):
    @classmethod
    def setUpClass(cls):
        cls.net, cls.barrier, cls.mass, cls.spring, cls.dashpot = one_dof()
        cls.res = cls.net.run(t_end=0.25, sample_dt=1e-3, rtol=1e-10, atol=1e-12)

    @classmethod
    def tearDownClass(cls):
        cls.res.close()
        cls.net.close()

    def test_structure(self):
        net = self.net
        self.assertEqual((net.node_count, net.element_count), (2, 2))
        self.assertEqual(net.node_kind(self.barrier), mrcrash.NodeKind.FIXED)
        self.assertEqual(net.node_kind(self.mass), mrcrash.NodeKind.MASS)
        self.assertEqual(net.element_kind(self.spring), mrcrash.ElementKind.SPRING)
        self.assertEqual(net.element_kind(self.dashpot), mrcrash.ElementKind.DASHPOT)
        self.assertEqual(net.element_nodes(self.spring), (self.mass, self.barrier))
        self.assertTrue(net.finalized)
        self.assertIn("2 nodes", repr(net))

    def test_series_follow_the_closed_form(self):
        res = self.res
        t = res.time
        self.assertEqual(len(res), 251)
        self.assertEqual(res.sample_count, 251)
        self.assertEqual((res.node_count, res.element_count), (2, 2))
        self.assertEqual(t[0], 0.0)
        self.assertClose(t[-1], 0.25, 1e-14)
        ref = [kelvin_voigt(ti) for ti in t]
        self.assertAllClose(res.x(self.mass), [r[0] for r in ref], 0, 1e-8, "x")
        self.assertAllClose(res.v(self.mass), [r[1] for r in ref], 0, 1e-7, "v")
        self.assertAllClose(res.a(self.mass), [r[2] for r in ref], 0, 1e-5, "a")
        self.assertAllClose(res.x(self.barrier), [0.0] * len(t), 0, 0, "barrier")
        self.assertAllClose(res.d(self.spring), res.x(self.mass), 1e-14, 0, "d")
        self.assertAllClose(res.ddot(self.dashpot), res.v(self.mass), 1e-14, 0, "ddot")
        self.assertAllClose(res.force(self.spring), [K * r[0] for r in ref], 0, 1e-2, "spring f")

    def test_exact_peaks(self):
        wn = math.sqrt(K / M)
        zeta = C / (2 * math.sqrt(K * M))
        wd = wn * math.sqrt(1 - zeta ** 2)
        tp = math.atan2(wd, zeta * wn) / wd  # x' = 0
        peak = self.res.max_x(self.mass)
        self.assertIsInstance(peak, mrcrash.PeakValue)
        self.assertClose(peak.value, kelvin_voigt(tp)[0], 1e-8)
        self.assertClose(peak.time, tp, 1e-5)
        self.assertClose(peak.value, 0.4407, 1e-3)  # the paper's Table 7, base, 35 km/h
        ta, amax = golden_max(lambda t: abs(kelvin_voigt(t)[2]), 0.5 * tp, 1.5 * tp)
        pa = self.res.max_abs_a(self.mass)
        self.assertClose(pa.value, amax, 1e-7)
        self.assertClose(pa.time, ta, 1e-4)
        self.assertClose(self.res.max_abs_v(self.mass).value, V0, 1e-12)
        self.assertClose(self.res.max_stroke(self.spring).value, peak.value, 1e-12)
        self.assertClose(self.res.max_abs_force(self.spring).value, K * peak.value, 1e-8)
        self.assertEqual(self.res.peak("node_max_x", self.mass), peak)

    def test_work_energy_balance(self):
        res = self.res
        ke0 = 0.5 * M * V0 ** 2
        ke = [0.5 * M * v * v for v in res.v(self.mass)]
        es, ed = res.energy(self.spring), res.energy(self.dashpot)
        for i in range(len(ke)):
            self.assertClose(ke[i] + es[i] + ed[i], ke0, 1e-9)
        # The spring's share is its stored energy. Its integral carries an error on the scale of
        # the energy exchanged (ke0), not of its current value, which passes through zero.
        self.assertAllClose(es, [0.5 * K * x * x for x in res.x(self.mass)], 0, 1e-9 * ke0)
        self.assertClose(res.max_energy(self.dashpot).value, max(ed), 1e-6)
        fd = res.max_fd(self.spring)
        self.assertClose(fd.value, K * res.max_x(self.mass).value ** 2, 1e-8)

    def test_final_state_and_stats(self):
        y = self.res.final_state()
        self.assertEqual(len(y), self.net.state_size)
        ix = self.net.state_index(mrcrash.StateVar.NODE_X, self.mass)
        iv = self.net.state_index("node_v", self.mass)
        x, v, _ = kelvin_voigt(0.25)
        self.assertClose(y[ix], x, 0, 1e-8)
        self.assertClose(y[iv], v, 0, 1e-7)
        stats = self.res.stats
        self.assertEqual(set(stats),
                         {"steps", "accepted", "rejected", "rhs_calls", "jacobians", "lu", "method_switches"})
        self.assertGreater(stats["accepted"], 10)
        self.assertEqual(stats["steps"], stats["accepted"] + stats["rejected"])
        self.assertEqual(self.res.stat(mrcrash.Stat.ACCEPTED), stats["accepted"])

    def test_rhs_and_eval_at_the_initial_state(self):
        net = self.net
        y0 = net.initial_state()
        self.assertEqual(len(y0), net.state_size)
        ix, iv = net.state_index("node_x", self.mass), net.state_index("node_v", self.mass)
        es = net.state_index("energy", self.spring)
        ed = net.state_index("energy", self.dashpot)
        self.assertEqual(sorted((ix, iv, es, ed)), list(range(4)))
        self.assertEqual((y0[ix], y0[iv], y0[es], y0[ed]), (0.0, V0, 0.0, 0.0))
        y = list(y0)
        y[ix], y[iv] = 0.1, 4.0
        dy = net.rhs(0.0, y)
        self.assertClose(dy[ix], 4.0)
        self.assertClose(dy[iv], -(K * 0.1 + C * 4.0) / M)
        self.assertClose(dy[es], K * 0.1 * 4.0)
        self.assertClose(dy[ed], C * 4.0 * 4.0)
        ev = net.eval(0.0, y)
        self.assertIsInstance(ev, mrcrash.NetEval)
        self.assertEqual(tuple(ev.x), (0.0, 0.1))
        self.assertEqual(tuple(ev.v), (0.0, 4.0))
        self.assertClose(ev.a[self.mass], dy[iv])
        self.assertEqual(tuple(ev.d), (0.1, 0.1))
        self.assertEqual(tuple(ev.ddot), (4.0, 4.0))
        self.assertAllClose(ev.f, (K * 0.1, C * 4.0))
        with self.assertRaises(ValueError):
            net.rhs(0.0, y[:-1])

    def test_changing_values_after_finalisation(self):
        net, barrier, mass, spring, dashpot = one_dof()
        with net:
            net.set_mass(mass, 2 * M)
            net.set_coef(spring, 2 * K)
            net.set_coef(dashpot, 2 * C)
            net.set_initial(mass, 0.0, 5.0)
            with net.run(t_end=0.1, sample_dt=0.01, rtol=1e-10, atol=1e-12) as res:
                x = res.x(mass)
                t = res.time
            # 2m, 2k, 2c: the same natural frequency and damping ratio
            self.assertAllClose(x, [kelvin_voigt(ti, v0=5.0)[0] for ti in t], 0, 1e-8)

    def test_peaks_only(self):
        with self.net.run(t_end=0.25, sample_dt=0.0, rtol=1e-10, atol=1e-12) as res:
            self.assertEqual(res.sample_count, 0)
            self.assertEqual(len(res.time), 0)
            self.assertClose(res.max_x(self.mass).value, self.res.max_x(self.mass).value, 1e-9)

    def test_rk4(self):
        with self.net.run(t_end=0.25, sample_dt=1e-3, method="rk4", h=1e-4) as res:
            self.assertAllClose(res.x(self.mass), self.res.x(self.mass), 0, 1e-7)


def mra_bench(v0=0.5, volts=1.5, count=2, m=50.0, k=2000.0):
    net = Network()
    barrier = net.add_fixed()
    mass = net.add_mass(m, 0.0, v0)
    net.add_spring(mass, barrier, k)
    with MRA(voltage=volts) as device:
        elem = net.add_mra(mass, barrier, device, count)
    net.finalize()
    return net, mass, elem


class MraElement(Case):
    def test_against_model_exchange(self):
        # mass m on spring k and two MRAs against the barrier, at 0.5 m/s, reference by eqs 1-7
        m, k, count, volts, v0 = 50.0, 2000.0, 2, 1.5, 0.5
        net, mass, elem = mra_bench(v0, volts, count, m, k)
        with net, net.run(t_end=0.08, sample_dt=4e-3, rtol=1e-10, atol=1e-13) as res:
            self.assertEqual(net.mra_count(elem), count)
            self.assertEqual(net.element_kind(elem), mrcrash.ElementKind.MRA)
            self.assertEqual(net.get_mra_param(elem, 0), TABLE2[0])
            t, x, f = res.time, res.x(mass), res.force(elem)
            y, z, u = res.mra_state(elem)
            self.assertAllClose(res.voltage(elem), [volts] * len(t), 0, 0)

            def rhs(_, s):
                xm, vm = s[0], s[1]
                F, ydot, zdot, udot, _, _ = spencer(TABLE2, s[2:5], xm, vm, volts)
                return [vm, -(k * xm + count * F) / m, ydot, zdot, udot]

            with mrcrash.Ode(rhs, [0.0, v0, 0.0, 0.0, volts], rtol=1e-11, atol=1e-14) as ode:
                ref = [[0.0, v0, 0.0, 0.0, volts]] + [list(ode.evolve(ti)) for ti in t[1:]]
        self.assertAllClose(x, [r[0] for r in ref], 0, 1e-9, "x")
        self.assertAllClose(z, [r[3] for r in ref], 0, 1e-9, "z")
        self.assertAllClose(y, [r[2] for r in ref], 0, 1e-9, "y")
        ref_f = [count * spencer(TABLE2, r[2:5], r[0], r[1], volts)[0] for r in ref]
        self.assertAllClose(f, ref_f, 0, 1e-5 * max(abs(v) for v in ref_f), "force")

    def test_element_parameters_and_state(self):
        net, mass, elem = mra_bench()
        with net:
            net.set_mra_param(elem, mrcrash.PARAM_NAMES[0], 3000.0)
            self.assertEqual(net.get_mra_param(elem, mrcrash.PARAM_NAMES[0]), 3000.0)
            with self.assertRaises(MrcrashError) as ctx:
                net.set_mra_param(elem, 0, -5.0)
            self.assertStatus(ctx, Status.ERR_VALUE)
            net.set_mra_state(elem, (0.0, 0.001, 0.5))
            iz = net.state_index("mra_z", elem)
            iu = net.state_index(mrcrash.StateVar.MRA_U, elem)
            y0 = net.initial_state()
            self.assertEqual((y0[iz], y0[iu]), (0.001, 0.5))


class Voltage(Case):
    def run_x(self, net, mass, **kw):
        with net.run(t_end=0.05, sample_dt=2.5e-3, rtol=1e-9, atol=1e-12, **kw) as res:
            return list(res.x(mass)), res.stats

    def test_schedule_and_controller_agree_with_constant(self):
        net, mass, elem = mra_bench(volts=0.0)
        with net:
            net.set_voltage(elem, 1.5)
            constant, _ = self.run_x(net, mass)
            net.set_voltage_schedule(elem, [0.0], [1.5])
            scheduled, _ = self.run_x(net, mass)
            net.set_voltage_controller(elem, lambda t, x, v: 1.5)
            controlled, _ = self.run_x(net, mass)
            net.set_voltage(elem, 0.0)
            off, _ = self.run_x(net, mass)
        self.assertAllClose(scheduled, constant, 1e-12, 1e-15)
        self.assertAllClose(controlled, constant, 1e-12, 1e-15)
        self.assertGreater(max(off), max(constant))  # a stiffer damper crushes less

    def test_ramp_schedule_equals_ramp_controller(self):
        net, mass, elem = mra_bench(volts=0.0)
        with net:
            net.set_voltage_schedule(elem, [0.0, 0.02, 0.04], [0.0, 2.0, 1.0])
            scheduled, _ = self.run_x(net, mass)

            def ramp(t, x, v):
                if t <= 0.02:
                    return 100.0 * t
                return 2.0 - 50.0 * (t - 0.02) if t <= 0.04 else 1.0

            net.set_voltage_controller(elem, ramp)
            controlled, _ = self.run_x(net, mass)
        self.assertAllClose(controlled, scheduled, 1e-9, 1e-12)

    def test_controller_sees_every_node(self):
        net, mass, elem = mra_bench(volts=0.0)
        seen = []

        def record(t, x, v):
            seen.append((t, list(x), list(v)))
            return 1.0

        with net:
            net.set_voltage_controller(elem, record)
            self.run_x(net, mass)
        self.assertGreater(len(seen), 10)
        t0, x0, v0 = seen[0]
        self.assertEqual((t0, x0, v0), (0.0, [0.0, 0.0], [0.0, 0.5]))
        for t, x, v in seen:
            self.assertEqual(len(x), 2)
            self.assertEqual((x[0], v[0]), (0.0, 0.0))  # the barrier

    def test_exception_in_controller_stops_the_run(self):
        net, mass, elem = mra_bench(volts=0.0)

        def failing(t, x, v):
            if t > 0.01:
                raise ZeroDivisionError("controller failed at t = %g" % t)
            return 1.0

        with net:
            net.set_voltage_controller(elem, failing)
            with self.assertRaises(mrcrash.CallbackError) as ctx:
                net.run(t_end=0.05)
            exc = ctx.exception
            self.assertIsInstance(exc, MrcrashError)
            self.assertEqual(exc.code, Status.ERR_CALLBACK)
            self.assertIsInstance(exc.__cause__, ZeroDivisionError)
            self.assertIn("controller failed", str(exc.__cause__))
            self.assertTrue(exc.message)
            # the network stays usable
            net.set_voltage_controller(elem, lambda t, x, v: 1.0)
            x, _ = self.run_x(net, mass)
            self.assertGreater(max(x), 0.0)
            # the same through the right-hand side
            net.set_voltage_controller(elem, lambda t, x, v: 1.0 / 0.0)
            with self.assertRaises(mrcrash.CallbackError) as ctx:
                net.rhs(0.0, net.initial_state())
            self.assertIsInstance(ctx.exception.__cause__, ZeroDivisionError)

    def test_bad_controller_value(self):
        net, mass, elem = mra_bench(volts=0.0)
        with net:
            net.set_voltage_controller(elem, lambda t, x, v: "high")
            with self.assertRaises(mrcrash.CallbackError) as ctx:
                net.run(t_end=0.01)
            self.assertIsInstance(ctx.exception.__cause__, ValueError)
            net.set_voltage_controller(elem, lambda t, x, v: -1.0)
            with self.assertRaises(MrcrashError) as ctx:
                net.run(t_end=0.01)
            self.assertStatus(ctx, Status.ERR_CALLBACK)
            with self.assertRaises(MrcrashError) as ctx:
                net.rhs(0.0, net.initial_state())
            self.assertStatus(ctx, Status.ERR_CALLBACK)
            self.assertIn("-1 V", ctx.exception.message)
            self.assertNotIsInstance(ctx.exception, mrcrash.CallbackError)  # no Python error

    def test_controller_may_reject_steps(self):
        net, mass, elem = mra_bench(volts=0.0)
        refusals = []

        def picky(t, x, v):
            if t > 0.01 and len(refusals) < 3:
                refusals.append(t)
                raise mrcrash.RejectStep()
            return 1.0

        with net:
            net.set_voltage_controller(elem, picky)
            x, stats = self.run_x(net, mass)
            net.set_voltage(elem, 1.0)
            x_const, stats_const = self.run_x(net, mass)
        self.assertEqual(len(refusals), 3)
        self.assertGreater(stats["rejected"], stats_const["rejected"])
        self.assertAllClose(x, x_const, 1e-7, 1e-10)

    def test_controller_kept_alive(self):
        calls = []
        net, mass, elem = mra_bench(volts=0.0)

        def install():
            state = {"n": 0}

            def controller(t, x, v):
                state["n"] += 1
                calls.append(1)
                return 1.0

            net.set_voltage_controller(elem, controller)

        with net:
            install()  # nothing but the network refers to the controller now
            gc.collect()
            self.run_x(net, mass)
        self.assertGreater(len(calls), 10)

    def test_refusals(self):
        net, mass, elem = mra_bench()
        with net:
            with self.assertRaises(MrcrashError) as ctx:
                net.set_voltage(elem, -1.0)
            self.assertStatus(ctx, Status.ERR_VALUE)
            with self.assertRaises(MrcrashError) as ctx:
                net.set_voltage_schedule(elem, [0.0, 0.0], [1.0, 2.0])
            self.assertStatus(ctx, Status.ERR_VALUE)
            with self.assertRaises(MrcrashError) as ctx:
                net.set_voltage_schedule(elem, [0.0, 1.0], [1.0, -2.0])
            self.assertStatus(ctx, Status.ERR_VALUE)
            with self.assertRaises(ValueError):
                net.set_voltage_schedule(elem, [0.0, 1.0], [1.0])
            with self.assertRaises(MrcrashError) as ctx:
                net.set_voltage(0, 1.0)  # element 0 is the spring
            self.assertStatus(ctx, Status.ERR_ELEMENT)
            with self.assertRaises(TypeError):
                net.set_voltage_controller(elem, 1.5)


class Refusals(Case):
    def test_building(self):
        with Network() as net:
            fixed = net.add_fixed()
            mass = net.add_mass(10.0)
            for args, status in (((0.0,), Status.ERR_MASS), ((-1.0,), Status.ERR_MASS),
                                 ((math.nan,), Status.ERR_MASS),
                                 ((1.0, math.nan), Status.ERR_VALUE)):
                with self.assertRaises(MrcrashError) as ctx:
                    net.add_mass(*args)
                self.assertStatus(ctx, status)
            with self.assertRaises(MrcrashError) as ctx:
                net.add_spring(mass, mass, 1.0)
            self.assertStatus(ctx, Status.ERR_SELF_LOOP)
            self.assertIn("MRC_ERR_SELF_LOOP", str(ctx.exception))
            self.assertEqual(net.errmsg, ctx.exception.message)
            with self.assertRaises(MrcrashError) as ctx:
                net.add_dashpot(mass, 7, 1.0)
            self.assertStatus(ctx, Status.ERR_NODE)
            with self.assertRaises(MrcrashError) as ctx:
                net.add_spring(mass, fixed, -1.0)
            self.assertStatus(ctx, Status.ERR_COEF)
            with self.assertRaises(MrcrashError) as ctx:
                net.add_mra(mass, fixed, None, 0)
            self.assertStatus(ctx, Status.ERR_VALUE)
            with self.assertRaises(TypeError):
                net.add_mra(mass, fixed, "device")
            with self.assertRaises(MrcrashError) as ctx:
                net.node_kind(9)
            self.assertStatus(ctx, Status.ERR_NODE)
            with self.assertRaises(MrcrashError) as ctx:
                net.element_kind(9)
            self.assertStatus(ctx, Status.ERR_ELEMENT)
            with self.assertRaises(MrcrashError) as ctx:
                net.run(t_end=0.1)  # not finalised
            self.assertStatus(ctx, Status.ERR_STATE)
            with self.assertRaises(MrcrashError) as ctx:
                net.state_size
            self.assertStatus(ctx, Status.ERR_STATE)

    def test_finalising(self):
        with Network() as net:
            net.add_fixed()
            with self.assertRaises(MrcrashError) as ctx:
                net.finalize()
            self.assertStatus(ctx, Status.ERR_NO_MASS)
        with Network() as net:
            b = net.add_fixed()
            m = net.add_mass(1.0)
            s = net.add_massless()
            net.add_spring(m, s, 1.0)
            net.add_spring(s, b, 1.0)
            with self.assertRaises(MrcrashError) as ctx:
                net.finalize()
            self.assertStatus(ctx, Status.ERR_FLOATING)
            self.assertFalse(net.finalized)
        net, *_ = one_dof()
        with net:
            with self.assertRaises(MrcrashError) as ctx:
                net.finalize()
            self.assertStatus(ctx, Status.ERR_STATE)
            with self.assertRaises(MrcrashError) as ctx:
                net.add_mass(1.0)
            self.assertStatus(ctx, Status.ERR_STATE)

    def test_running(self):
        net, barrier, mass, spring, dashpot = one_dof()
        with net:
            for kw in ({"t_end": -1.0}, {"t_end": math.nan}, {"rtol": -1.0},
                       {"method": "rk4"}):  # rk4 needs its step h
                with self.assertRaises(MrcrashError) as ctx:
                    net.run(**kw)
                self.assertStatus(ctx, Status.ERR_VALUE)
            with self.assertRaises(MrcrashError) as ctx:
                net.run(method=99)
            self.assertStatus(ctx, Status.ERR_METHOD)
            with self.assertRaises(ValueError):
                net.run(method="euler")
            with self.assertRaises(MrcrashError) as ctx:
                net.run(t_end=0.25, max_steps=5)
            self.assertStatus(ctx, Status.ERR_MAX_STEPS)
            self.assertIn("MRC_ERR_MAX_STEPS", str(ctx.exception))
            with net.run(t_end=0.01) as res:
                with self.assertRaises(MrcrashError) as ctx:
                    res.x(5)
                self.assertStatus(ctx, Status.ERR_NODE)
                with self.assertRaises(MrcrashError) as ctx:
                    res.force(5)
                self.assertStatus(ctx, Status.ERR_ELEMENT)
                with self.assertRaises(MrcrashError) as ctx:
                    res.series(99)
                self.assertStatus(ctx, Status.ERR_KEY)
                with self.assertRaises(MrcrashError) as ctx:
                    res.peak(99, 0)
                self.assertStatus(ctx, Status.ERR_KEY)


class Getters(Case):
    def test_round_trip_before_and_after_finalisation(self):
        net = Network()
        with net, MRA(voltage=1.25) as device:
            mass = net.add_mass(12.5, 0.1, 3.0)
            series = net.add_massless(-0.2)
            wall = net.add_fixed(0.3)
            spring = net.add_spring(mass, series, 1e4, 0.02)
            dashpot = net.add_dashpot(series, wall, 50.0)
            elem = net.add_mra(mass, wall, device, 2)
            self.assertEqual(net.get_mass(mass), 12.5)
            self.assertEqual(net.get_initial(mass), (0.1, 3.0))
            self.assertEqual(net.get_initial(series), (-0.2, 0.0))
            self.assertEqual(net.get_initial(wall), (0.3, 0.0))
            self.assertEqual(net.get_coef(spring), 1e4)
            self.assertEqual(net.get_coef(dashpot), 50.0)
            self.assertEqual(net.get_d0(spring), 0.02)
            self.assertEqual(net.voltage_mode(elem), mrcrash.VoltageMode.CONSTANT)
            self.assertEqual(net.get_voltage(elem), 1.25)
            self.assertEqual(net.get_mra_state(elem), device.state)  # copied from the device
            net.finalize()
            net.set_mass(mass, 20.0)
            net.set_initial(mass, -0.05, 4.5)
            net.set_coef(spring, 2e4)
            net.set_d0(spring, -0.01)
            net.set_mra_state(elem, (0.01, -0.002, 0.7))
            self.assertEqual(net.get_mass(mass), 20.0)
            self.assertEqual(net.get_initial(mass), (-0.05, 4.5))
            self.assertEqual(net.get_coef(spring), 2e4)
            self.assertEqual(net.get_d0(spring), -0.01)
            self.assertEqual(net.get_mra_state(elem), (0.01, -0.002, 0.7))
            # the right-hand side uses the new d0: f = k (d - d0)
            f = net.eval(0.0, net.initial_state()).f
            self.assertClose(f[spring], 2e4 * ((-0.05 + 0.2) + 0.01), 1e-15)
            net.set_voltage_schedule(elem, [0.0, 0.01, 0.03], [0.5, 2.0, 1.0])
            self.assertEqual(net.voltage_mode(elem), mrcrash.VoltageMode.SCHEDULE)
            t, v = net.get_voltage_schedule(elem)
            self.assertEqual((list(t), list(v)), ([0.0, 0.01, 0.03], [0.5, 2.0, 1.0]))
            with self.assertRaises(MrcrashError) as ctx:
                net.get_voltage(elem)
            self.assertStatus(ctx, Status.ERR_STATE)
            self.assertIn("schedule", ctx.exception.message)
            net.set_voltage_controller(elem, lambda t, x, v: 1.0)
            self.assertEqual(net.voltage_mode(elem), mrcrash.VoltageMode.CONTROLLER)
            with self.assertRaises(MrcrashError) as ctx:
                net.get_voltage_schedule(elem)
            self.assertStatus(ctx, Status.ERR_STATE)
            net.set_voltage(elem, 0.75)
            self.assertEqual(net.get_voltage(elem), 0.75)

    def test_wrong_ids_and_kinds(self):
        net, barrier, mass, spring, dashpot = one_dof()
        with net:
            for call, code in ((lambda: net.get_mass(barrier), Status.ERR_NODE),
                               (lambda: net.get_mass(9), Status.ERR_NODE),
                               (lambda: net.get_initial(-1), Status.ERR_NODE),
                               (lambda: net.get_coef(7), Status.ERR_ELEMENT),
                               (lambda: net.get_d0(dashpot), Status.ERR_ELEMENT),
                               (lambda: net.set_d0(dashpot, 0.0), Status.ERR_ELEMENT),
                               (lambda: net.set_d0(spring, math.nan), Status.ERR_COEF),
                               (lambda: net.voltage_mode(spring), Status.ERR_ELEMENT),
                               (lambda: net.get_voltage(dashpot), Status.ERR_ELEMENT),
                               (lambda: net.get_voltage_schedule(spring), Status.ERR_ELEMENT),
                               (lambda: net.get_mra_state(spring), Status.ERR_ELEMENT)):
                with self.assertRaises(MrcrashError) as ctx:
                    call()
                self.assertStatus(ctx, code)
                self.assertTrue(ctx.exception.message)
            self.assertEqual(net.get_d0(spring), 0.0)  # unchanged by the refusal

    def test_voltage_mode_follows_the_header(self):
        values = header_enum_values("VOLTAGE_")
        self.assertEqual({m.name: int(m) for m in mrcrash.VoltageMode}, values)


class LifeCycle(Case):
    def test_use_after_close(self):
        net, barrier, mass, spring, dashpot = one_dof()
        res = net.run(t_end=0.01)
        net.close()
        with self.assertRaises(mrcrash.ClosedError):
            net.run(t_end=0.01)
        with self.assertRaises(mrcrash.ClosedError):
            net.add_mass(1.0)
        with self.assertRaises(mrcrash.ClosedError):
            net.node_count
        # the result owns its data: it outlives the network
        self.assertEqual(len(res.x(mass)), res.sample_count)
        res.close()
        with self.assertRaises(mrcrash.ClosedError):
            res.time
        with self.assertRaises(mrcrash.ClosedError):
            res.max_x(mass)
        self.assertIn("closed", repr(res))
        self.assertIn("closed", repr(net))

    def test_close_inside_own_controller_is_refused(self):
        # Closing the network from its own controller used to free the handle under the running
        # mrc_sim_run (a use after free). It raises now, the run goes on unharmed, and the network
        # closes normally afterwards.
        def crush(meddle):
            net, mass, elem = mra_bench(volts=0.0)
            caught = []

            def controller(t, x, v):
                if meddle:
                    for call in (net.close, lambda: net.rhs(t, net.initial_state()),
                                 lambda: net.set_coef(0, 1.0)):
                        try:
                            call()
                        except MrcrashError as exc:
                            caught.append(exc)
                return 0.5 * abs(v[1])

            net.set_voltage_controller(elem, controller)
            with net.run(t_end=0.05, sample_dt=0) as res:
                peak = res.max_x(mass)
            self.assertFalse(net.closed)
            net.close()
            self.assertTrue(net.closed)
            return peak, caught

        plain, _ = crush(False)
        meddled, caught = crush(True)
        self.assertGreater(len(caught), 30)
        self.assertEqual({exc.code for exc in caught}, {Status.ERR_STATE})
        self.assertIn("close() called from inside a callback", caught[0].message)
        self.assertIn("mrc_net_rhs called from inside a callback", caught[1].message)
        self.assertEqual(meddled, plain)
        # through the right-hand side too
        net, mass, elem = mra_bench(volts=0.0)
        refused = []

        def closer(t, x, v):
            try:
                net.close()
            except MrcrashError as exc:
                refused.append(exc.code)
            return 1.0

        net.set_voltage_controller(elem, closer)
        net.rhs(0.0, net.initial_state())
        self.assertEqual(refused, [Status.ERR_STATE])
        net.close()

    def test_module_level_run(self):
        net, barrier, mass, spring, dashpot = one_dof()
        with net, mrcrash.run(net, t_end=0.01, sample_dt=1e-3) as res:
            self.assertEqual(res.sample_count, 11)


if __name__ == "__main__":
    unittest.main()
