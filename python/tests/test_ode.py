"""The generic integrators from Python: accuracy against closed forms, the fourth order of RK4,
dense output, statistics, a network's C right-hand side, and the callback contract (exceptions
chained, RejectStep, a wrong-sized answer, non-finite values), with every refusal's status."""

import gc
import math
import unittest

import mrcrash
from mrcrash import MrcrashError, Ode, Status

from support import Case
from test_network import one_dof


def oscillator(t, y):
    return [y[1], -y[0]]


class Accuracy(Case):
    def test_decay(self):
        with Ode(lambda t, y: [-y[0]], [1.0], rtol=1e-10, atol=1e-14) as ode:
            self.assertEqual(ode.n, 1)
            self.assertEqual(ode.method, mrcrash.Method.RK45)
            for t in (0.5, 1.0, 3.0):
                self.assertClose(ode.evolve(t)[0], math.exp(-t), 1e-9)
                self.assertEqual(ode.t, t)
            self.assertClose(ode.y[0], math.exp(-3.0), 1e-9)

    def test_rk4_is_fourth_order(self):
        errors = []
        for h in (0.1, 0.05, 0.025):
            with Ode(oscillator, [0.0, 1.0], method="rk4", h=h) as ode:
                y = ode.evolve(2.0)
                errors.append(math.hypot(y[0] - math.sin(2.0), y[1] - math.cos(2.0)))
                # four per step, and one at the start (mrc_ode_init evaluates f(t0, y0))
                self.assertEqual(ode.stats["rhs_calls"], 4 * round(2.0 / h) + 1)
        for coarse, fine in zip(errors, errors[1:]):
            self.assertClose(coarse / fine, 16.0, 0.1)

    def test_dense_output_and_steps(self):
        with Ode(oscillator, [0.0, 1.0], rtol=1e-9, atol=1e-12) as ode:
            with self.assertRaises(MrcrashError) as ctx:
                ode.dense(0.0)
            self.assertStatus(ctx, Status.ERR_STATE)
            t = ode.step(10.0)
            t_prev, t_now, h_next = ode.last_step
            self.assertEqual((t_prev, t_now), (0.0, t))
            self.assertGreater(h_next, 0.0)
            while ode.t < 1.0:
                ode.step(10.0)
            t_prev, t_now, _ = ode.last_step
            for s in (0.0, 0.3, 0.7, 1.0):
                tm = t_prev + s * (t_now - t_prev)
                self.assertAllClose(ode.dense(tm), (math.sin(tm), math.cos(tm)), 0, 1e-7)
            with self.assertRaises(MrcrashError) as ctx:
                ode.dense(t_now + 1.0)
            self.assertStatus(ctx, Status.ERR_RANGE)
            stats = ode.stats
            self.assertEqual(stats["steps"], stats["accepted"] + stats["rejected"])
            self.assertEqual(ode.stat("accepted"), stats["accepted"])

    def test_step_stops_at_t_stop(self):
        with Ode(oscillator, [0.0, 1.0]) as ode:
            while ode.t < 0.25:
                ode.step(0.25)
            self.assertEqual(ode.t, 0.25)

    def test_solve_and_reinit(self):
        with Ode(oscillator, [0.0, 1.0], rtol=1e-10, atol=1e-13) as ode:
            times = [0.5, 1.0, 1.5]
            ys = ode.solve(times)
            self.assertEqual(len(ys), 3)
            for t, y in zip(times, ys):
                self.assertAllClose(y, (math.sin(t), math.cos(t)), 0, 1e-8)
            ode.reinit(1.0, [1.0, 0.0])
            self.assertEqual(ode.t, 1.0)
            self.assertEqual(ode.stats["steps"], 0)
            y = ode.evolve(1.0 + math.pi / 2)
            self.assertAllClose(y, (0.0, -1.0), 0, 1e-8)
            with self.assertRaises(ValueError):
                ode.reinit(0.0, [1.0])

    def test_network_as_right_hand_side(self):
        net, barrier, mass, spring, dashpot = one_dof()
        with net:
            with net.run(t_end=0.1, sample_dt=0.0, rtol=1e-10, atol=1e-12) as res:
                want = res.final_state()
            with Ode(net, net.initial_state(), rtol=1e-10, atol=1e-12) as ode:
                got = ode.evolve(0.1)
                self.assertAllClose(got, want, 1e-8, 1e-10)
            with self.assertRaises(ValueError):
                Ode(net, [0.0, 1.0])
            ode = Ode(net, net.initial_state())
        with self.assertRaises(mrcrash.ClosedError):
            ode.evolve(0.1)  # the network is closed: never call into freed memory
        ode.close()

    def test_network_rhs_inside_a_python_rhs(self):
        net, barrier, mass, spring, dashpot = one_dof()
        with net, net.run(t_end=0.05, sample_dt=0.0, rtol=1e-10, atol=1e-12) as res:
            with Ode(net.rhs, net.initial_state(), rtol=1e-10, atol=1e-12) as ode:
                self.assertAllClose(ode.evolve(0.05), res.final_state(), 1e-8, 1e-10)


def prothero_robinson(lam):
    """y' = lam (y - cos t) - sin t, y(0) = 1: y = cos t however stiff; and its Jacobian."""
    def rhs(t, y):
        return [lam * (y[0] - math.cos(t)) - math.sin(t)]

    def jac(t, y, f):
        return [[lam]], [lam * math.sin(t) - math.cos(t)]

    return rhs, jac


class Rosenbrock(Case):
    def test_stiff_problem_with_and_without_a_jacobian(self):
        rhs, jac = prothero_robinson(-1e6)
        for use_jac in (False, True):
            with Ode(rhs, [1.0], method="rodas", rtol=1e-6, atol=1e-6,
                     jacobian=jac if use_jac else None) as ode:
                self.assertEqual(ode.method, mrcrash.Method.RODAS)
                self.assertClose(ode.evolve(2.0)[0], math.cos(2.0), 0, 1e-5)
                s = ode.stats
                # far fewer steps than the explicit limit |h lambda| <= 3.3 would allow
                self.assertLess(s["accepted"], 200)
                self.assertEqual(s["jacobians"], s["accepted"])
                self.assertEqual(s["lu"], s["steps"])
                # f(t0) and the starting-step trial, 5 stages per attempt, the new state per
                # accepted step; central differences add 2 (n + 1) = 4 calls per Jacobian
                self.assertEqual(s["rhs_calls"], 2 + 5 * s["steps"] + s["accepted"]
                                 + (0 if use_jac else 4 * s["jacobians"]))

    def test_flat_jacobian_and_back_to_differences(self):
        rhs, _ = prothero_robinson(-1e3)
        with Ode(rhs, [1.0], method="rodas", rtol=1e-8, atol=1e-8) as ode:
            ode.set_jacobian(lambda t, y, f: [-1e3])  # flat, dfdt left 0: still converges
            ode.evolve(0.5)
            ode.set_jacobian(None)
            self.assertClose(ode.evolve(1.0)[0], math.cos(1.0), 0, 1e-6)
            with self.assertRaises(TypeError):
                ode.set_jacobian(42)

    def test_jacobian_callback_contract(self):
        rhs, jac = prothero_robinson(-1.0)
        refused = []

        def refuse_once(t, y, f):
            if not refused:
                refused.append(t)
                raise mrcrash.RejectStep()
            return jac(t, y, f)

        with Ode(rhs, [1.0], method="rodas", jacobian=refuse_once) as ode:
            self.assertClose(ode.evolve(1.0)[0], math.cos(1.0), 0, 1e-5)
            self.assertEqual(ode.stats["rejected"], 1)

        def broken(t, y, f):
            raise KeyError("no Jacobian today")

        with Ode(rhs, [1.0], method="rodas", jacobian=broken) as ode:
            with self.assertRaises(mrcrash.CallbackError) as ctx:
                ode.evolve(1.0)
            self.assertIsInstance(ctx.exception.__cause__, KeyError)
            self.assertEqual(ode.t, 0.0)

        with Ode(rhs, [1.0], method="rodas", jacobian=lambda t, y, f: [[1.0, 2.0]]) as ode:
            with self.assertRaises(mrcrash.CallbackError) as ctx:
                ode.evolve(1.0)
            self.assertIsInstance(ctx.exception.__cause__, ValueError)


class Callbacks(Case):
    def test_exception_is_chained(self):
        def rhs(t, y):
            if t > 0.5:
                raise KeyError("no such thing")
            return [-y[0]]

        with Ode(rhs, [1.0]) as ode:
            with self.assertRaises(mrcrash.CallbackError) as ctx:
                ode.evolve(1.0)
            self.assertEqual(ctx.exception.code, Status.ERR_CALLBACK)
            self.assertIsInstance(ctx.exception.__cause__, KeyError)
            self.assertLess(ode.t, 1.0)  # stays at the last accepted step
            self.assertGreaterEqual(ode.t, 0.0)

    def test_reject_step(self):
        seen = []

        def rhs(t, y):
            if t > 0.2 and len(seen) < 2:
                seen.append(t)
                raise mrcrash.RejectStep()
            return [-y[0]]

        with Ode(rhs, [1.0], rtol=1e-10, atol=1e-14) as ode:
            self.assertClose(ode.evolve(1.0)[0], math.exp(-1.0), 1e-9)
            self.assertGreaterEqual(ode.stats["rejected"], 2)
        # a fixed-step method cannot retry: it fails, and no Python error is pending
        def refuse_later(t, y):
            if t > 0.25:
                raise mrcrash.RejectStep(3)
            return [-y[0]]

        with Ode(refuse_later, [1.0], method="rk4", h=0.1) as ode:
            with self.assertRaises(MrcrashError) as ctx:
                ode.evolve(1.0)
            self.assertNotIsInstance(ctx.exception, mrcrash.CallbackError)
            self.assertStatus(ctx, Status.ERR_CALLBACK)
            self.assertClose(ode.t, 0.2, 1e-12)  # the last accepted step
        with self.assertRaises(ValueError):
            mrcrash.RejectStep(0)

    def test_wrong_size_answer(self):
        # mrc_ode_init evaluates the right-hand side once: the error shows at construction
        with self.assertRaises(mrcrash.CallbackError) as ctx:
            Ode(lambda t, y: [1.0, 2.0, 3.0], [1.0, 2.0])
        self.assertIsInstance(ctx.exception.__cause__, ValueError)
        self.assertIn("initial", ctx.exception.message)

    def test_non_finite_state(self):
        with Ode(lambda t, y: [math.nan if t > 0.35 else -y[0]], [1.0], method="rk4",
                 h=0.1) as ode:
            with self.assertRaises(MrcrashError) as ctx:
                ode.evolve(1.0)
            self.assertStatus(ctx, Status.ERR_NONFINITE)
            self.assertEqual(ctx.exception.message, ode.errmsg)
            self.assertClose(ode.t, 0.3, 1e-12)

    def test_keyboard_interrupt_passes_through(self):
        def rhs(t, y):
            if t > 0.1:
                raise KeyboardInterrupt
            return [-y[0]]

        with Ode(rhs, [1.0]) as ode:
            with self.assertRaises(KeyboardInterrupt):
                ode.evolve(1.0)


class Maximize(Case):
    def test_peak_of_the_kelvin_voigt_shape(self):
        # exp(-s t) sin(w t) peaks where tan(w t) = w / s
        s, w = 1.39, 19.81
        t, g = mrcrash.maximize(lambda t: math.exp(-s * t) * math.sin(w * t), 0.05, 0.1, tol=1e-12)
        self.assertAlmostEqual(t, math.atan(w / s) / w, delta=1e-10)
        self.assertAlmostEqual(g, math.exp(-s * t) * math.sin(w * t), delta=1e-15)

    def test_boundary_and_errors(self):
        self.assertEqual(mrcrash.maximize(lambda t: t, 0.0, 2.0), (2.0, 2.0))
        with self.assertRaises(MrcrashError) as ctx:
            mrcrash.maximize(lambda t: t, 1.0, 0.0)
        self.assertEqual(ctx.exception.code, Status.ERR_VALUE)
        with self.assertRaises(mrcrash.CallbackError) as ctx:
            mrcrash.maximize(lambda t: 1.0 / 0.0, 0.0, 1.0)
        self.assertIsInstance(ctx.exception.__cause__, ZeroDivisionError)

    def test_non_finite_values_and_the_interval(self):
        # NaN on [0, 0.5) from x0 = a, an infinity at either end: ERR_NONFINITE, and g is never
        # called outside [0, 1]
        cases = ((lambda t: math.nan if t < 0.5 else 1.0, 0.0),
                 (lambda t: math.inf if t == 1.0 else 1.0, 0.5),
                 (lambda t: -math.inf if t == 0.0 else 1.0, 0.5))
        for g, x0 in cases:
            seen = []
            with self.assertRaises(MrcrashError) as ctx:
                mrcrash.maximize(lambda t: seen.append(t) or g(t), 0.0, 1.0, x0=x0, tol=1e-6)
            self.assertEqual(ctx.exception.code, Status.ERR_NONFINITE)
            self.assertGreaterEqual(min(seen), 0.0)
            self.assertLessEqual(max(seen), 1.0)


class KeptAlive(Case):
    def test_right_hand_side_outlives_its_references(self):
        def make():
            rate = [-2.0]
            return Ode(lambda t, y: [rate[0] * y[0]], [1.0], rtol=1e-10, atol=1e-14)

        ode = make()  # only the Ode holds the callable and its C wrapper now
        gc.collect()
        with ode:
            self.assertClose(ode.evolve(1.0)[0], math.exp(-2.0), 1e-9)


class Refusals(Case):
    def test_options(self):
        for kw, status in (({"method": "rk4"}, Status.ERR_VALUE),
                           ({"method": 99}, Status.ERR_METHOD),
                           ({"rtol": -1.0}, Status.ERR_VALUE),
                           ({"atol": math.nan}, Status.ERR_VALUE)):
            with self.assertRaises(MrcrashError) as ctx:
                Ode(oscillator, [0.0, 1.0], **kw)
            self.assertStatus(ctx, status)
        with self.assertRaises(ValueError):
            Ode(oscillator, [])
        with self.assertRaises(TypeError):
            Ode("not callable", [1.0])

    def test_max_steps(self):
        with Ode(oscillator, [0.0, 1.0], method="rk4", h=0.01, max_steps=10) as ode:
            with self.assertRaises(MrcrashError) as ctx:
                ode.evolve(1.0)
            self.assertStatus(ctx, Status.ERR_MAX_STEPS)

    def test_close_inside_own_callback_raises(self):
        box = {}

        def rhs(t, y):
            if "ode" in box:
                box["ode"].close()
            return [-y[0]]

        ode = Ode(rhs, [1.0])
        box["ode"] = ode
        with self.assertRaises(mrcrash.CallbackError) as ctx:
            ode.evolve(1.0)
        self.assertIsInstance(ctx.exception.__cause__, MrcrashError)
        self.assertEqual(ctx.exception.__cause__.code, Status.ERR_STATE)
        self.assertFalse(ode.closed)
        box.clear()
        self.assertClose(ode.evolve(1.0)[0], math.exp(-1.0), 1e-5, 0)
        ode.close()
        self.assertTrue(ode.closed)

    def test_use_after_close(self):
        ode = Ode(oscillator, [0.0, 1.0])
        ode.close()
        for use in (lambda: ode.evolve(1.0), lambda: ode.t, lambda: ode.step(1.0),
                    lambda: ode.stats):
            with self.assertRaises(mrcrash.ClosedError):
                use()


if __name__ == "__main__":
    unittest.main()
