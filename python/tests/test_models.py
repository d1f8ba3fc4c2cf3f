"""The paper's models through the binding: names, defaults (Tables 4 and 5, 35 km/h, 2.25 V, two
MRAs), each model's topology against the paper's Table 6 read through the network queries, the
base models against independent solutions of eqs 8-9, options reaching the network, refusals, and
the numbers of the C table7 program recomputed through the binding."""

import csv
import io
import math
import subprocess
import unittest

import mrcrash
from mrcrash import ElementKind as E
from mrcrash import MrcrashError, NodeKind, Status, build_model

from support import Case, example_program
from test_network import kelvin_voigt

# Table 6 (and the two base models) as (element kind, role of node a, role of node b).
O, F, B, S = "occupant", "front", "barrier", "series"
TOPOLOGY = {
    "1dof_base": [(E.SPRING, F, B), (E.DASHPOT, F, B)],
    "1dof_integrated": [(E.SPRING, F, B), (E.DASHPOT, F, B), (E.MRA, F, B)],
    "1dof_extended": [(E.MRA, F, S), (E.SPRING, S, B), (E.DASHPOT, S, B)],
    "2dof_base": [(E.SPRING, O, F), (E.DASHPOT, O, F), (E.SPRING, F, B), (E.DASHPOT, F, B)],
    "2dof_integrated_m1": [(E.SPRING, O, F), (E.DASHPOT, O, F), (E.SPRING, F, B),
                           (E.DASHPOT, F, B), (E.MRA, F, B)],
    "2dof_extended_m1": [(E.SPRING, O, F), (E.DASHPOT, O, F), (E.MRA, F, S), (E.SPRING, S, B),
                         (E.DASHPOT, S, B)],
    "2dof_integrated_m2": [(E.SPRING, O, F), (E.DASHPOT, O, F), (E.MRA, O, F), (E.SPRING, F, B),
                           (E.DASHPOT, F, B)],
    "2dof_extended_m2": [(E.MRA, O, S), (E.SPRING, S, F), (E.DASHPOT, S, F), (E.SPRING, F, B),
                         (E.DASHPOT, F, B)],
}


class Catalogue(Case):
    def test_names_and_ids(self):
        self.assertEqual(set(mrcrash.MODEL_NAMES), set(TOPOLOGY))
        for i, name in enumerate(mrcrash.MODEL_NAMES):
            self.assertEqual(mrcrash.model_id(name), i)
            self.assertEqual(mrcrash.model_name(i), name)
        self.assertEqual(mrcrash.model_id("2DOF_BASE"), 3)
        with self.assertRaises(ValueError):
            mrcrash.model_id("3dof_dream")

    def test_defaults_are_the_paper_values(self):
        d = mrcrash.model_defaults()
        self.assertClose(d["speed"], 35 / 3.6, 1e-4)
        self.assertEqual((d["voltage"], d["mra_count"], d["u0"], d["x0"]), (2.25, 2, 0.0, 0.143))
        self.assertEqual((d["m"], d["k2"], d["c2"]), (873.0, 344150.0, 2427.0))  # Table 4
        self.assertEqual((d["m1"], d["m2"], d["k3"], d["c3"], d["k4"], d["c4"]),
                         (582.0, 291.0, 74681.0, 18176.0, 45821.0, 11196.0))  # Table 5
        self.assertEqual(mrcrash.kmh(36.0), 10.0)


class Topology(Case):
    def test_every_model_is_its_table_6_network(self):
        for name, expected in TOPOLOGY.items():
            with build_model(name) as net:
                self.assertIsInstance(net, mrcrash.Model)
                self.assertTrue(net.finalized)
                self.assertEqual(net.name, name)
                role_of = {net.barrier: B, net.front: F}
                role_of[net.occupant] = O if name.startswith("2dof") else F
                if net.series is not None:
                    role_of[net.series] = S
                self.assertEqual(net.node_count, len(role_of), name)
                self.assertEqual(net.node_kind(net.barrier), NodeKind.FIXED)
                self.assertEqual(net.node_kind(net.front), NodeKind.MASS)
                self.assertEqual(net.node_kind(net.occupant), NodeKind.MASS)
                self.assertEqual(net.series is not None, "extended" in name, name)
                if net.series is not None:
                    self.assertEqual(net.node_kind(net.series), NodeKind.MASSLESS)
                got = sorted((net.element_kind(e), role_of[net.element_nodes(e)[0]],
                              role_of[net.element_nodes(e)[1]]) for e in range(net.element_count))
                self.assertEqual(got, sorted(expected), name)
                if "base" in name:
                    self.assertIsNone(net.mra)
                else:
                    self.assertEqual(net.element_kind(net.mra), E.MRA)
                    self.assertEqual(net.mra_count(net.mra), 2)
                self.assertEqual(net.mra, mrcrash.role_id(name, "mra"))
                self.assertIn(name, repr(net))


def two_dof_base_reference(times, v0):
    """Eq 9 with Table 5, integrated independently (RK45 on a Python right-hand side)."""
    m1, m2, k3, c3, k4, c4 = 582.0, 291.0, 74681.0, 18176.0, 45821.0, 11196.0

    def rhs(t, s):
        x1, v1, x2, v2 = s
        f3 = k3 * x1 + c3 * v1  # barrier - M1
        f4 = k4 * (x2 - x1) + c4 * (v2 - v1)  # M1 - M2
        return [v1, (f4 - f3) / m1, v2, -f4 / m2]

    with mrcrash.Ode(rhs, [0.0, v0, 0.0, v0], rtol=1e-12, atol=1e-14) as ode:
        return [[0.0, v0, 0.0, v0]] + [list(ode.evolve(t)) for t in times[1:]]


class BaseModels(Case):
    def test_1dof_base_is_the_free_vibration(self):
        v0 = mrcrash.kmh(45)
        with build_model("1dof_base", speed=v0) as net:
            with net.run(t_end=0.25, sample_dt=5e-3, rtol=1e-10, atol=1e-12) as res:
                t, x = res.time, res.x(net.front)
                peak = res.max_x(net.front).value
        self.assertAllClose(x, [kelvin_voigt(ti, v0=v0)[0] for ti in t], 0, 1e-8)
        self.assertClose(peak, 0.5666, 2e-4)  # the paper's Table 7, 45 km/h

    def test_2dof_base_is_eq_9(self):
        v0 = mrcrash.kmh(35)
        with build_model("2dof_base") as net:
            with net.run(t_end=0.2, sample_dt=5e-3, rtol=1e-10, atol=1e-12) as res:
                t = res.time
                x1, x2 = res.x(net.front), res.x(net.occupant)
                peak2 = res.max_x(net.occupant).value
                peak1 = res.max_x(net.front).value
        ref = two_dof_base_reference(list(t), v0)
        self.assertAllClose(x1, [r[0] for r in ref], 0, 1e-8, "x1")
        self.assertAllClose(x2, [r[2] for r in ref], 0, 1e-8, "x2")
        self.assertClose(peak2, 0.5334, 2e-4)  # the paper's Table 9, base, 35 km/h
        self.assertClose(peak1, 0.342, 2e-3)  # the paper's text: front mass 0.342 m


class Options(Case):
    def test_options_reach_the_network(self):
        names = mrcrash.PARAM_NAMES
        with mrcrash.MRA(**{names[0]: 3000.0}) as device:
            with build_model("2dof_integrated_m1", speed=12.0, voltage=1.5, mra_count=1, u0=0.5,
                             x0=0.05, mra=device) as net:
                self.assertEqual(net.mra_count(net.mra), 1)
                self.assertEqual(net.get_mra_param(net.mra, names[0]), 3000.0)
                self.assertEqual(net.get_mra_param(net.mra, names[8]), 0.05)
                y0 = net.initial_state()
                for node in (net.front, net.occupant):
                    self.assertEqual(y0[net.state_index("node_v", node)], 12.0)
                self.assertEqual(y0[net.state_index("mra_u", net.mra)], 0.5)
                self.assertEqual(net.options["voltage"], 1.5)
                with net.run(t_end=0.01, sample_dt=5e-3) as res:
                    self.assertAllClose(res.voltage(net.mra), [1.5] * 3, 0, 0)

    def test_hysteresis_exact_method(self):
        # The closed-form Bouc-Wen method follows the same trajectory with far fewer steps.
        out = {}
        for method in ("rk45", mrcrash.Method.RK45_HYST):
            with build_model("1dof_integrated") as net:
                with net.run(t_end=0.3, sample_dt=0.01, method=method, rtol=1e-9,
                             atol=1e-12) as res:
                    out[method] = (res.x(net.front), res.max_x(net.front), res.stats["steps"])
        plain, hyst = out["rk45"], out[mrcrash.Method.RK45_HYST]
        self.assertAllClose(hyst[0], plain[0], 0, 1e-7)
        self.assertClose(hyst[1].value, plain[1].value, 1e-9)
        self.assertLess(10 * hyst[2], plain[2])
        with self.assertRaises(MrcrashError) as ctx:
            mrcrash.Ode(lambda t, y: [0.0], [1.0], method="rk45_hyst")  # crash runs only
        self.assertStatus(ctx, Status.ERR_METHOD)

    def test_refusals(self):
        for kw in ({"speed": -1.0}, {"speed": math.nan}, {"voltage": -0.5}, {"mra_count": 0},
                   {"m": 0.0}, {"k3": -1.0}):
            with self.assertRaises(MrcrashError, msg=str(kw)) as ctx:
                build_model("2dof_integrated_m1", **kw)
            self.assertStatus(ctx, Status.ERR_VALUE)
            field = next(iter(kw))
            self.assertIn("mrc_model_options.%s = " % field, ctx.exception.message)
            why = mrcrash.check_model("2dof_integrated_m1", **kw)
            self.assertEqual((why.code, why.message), (ctx.exception.code, ctx.exception.message))
        self.assertIsNone(mrcrash.check_model("2dof_extended_m2"))
        # a series node whose only damping would be an MRA with c0a = 0 floats, and says why
        with mrcrash.MRA(c0a=0.0) as device:
            with self.assertRaises(MrcrashError) as ctx:
                build_model("1dof_extended", mra=device, c2=0.0)
        self.assertStatus(ctx, Status.ERR_FLOATING)
        self.assertIn("massless node 2", ctx.exception.message)
        self.assertIn("MRA 2 has c0a = 0", ctx.exception.message)
        with self.assertRaises(MrcrashError) as ctx:
            build_model(42)
        self.assertStatus(ctx, Status.ERR_MODEL)
        with self.assertRaises(MrcrashError) as ctx:
            mrcrash.role_id(42, "front")
        self.assertStatus(ctx, Status.ERR_MODEL)
        with self.assertRaises(TypeError):
            build_model("1dof_base", spead=10.0)
        with self.assertRaises(TypeError):
            build_model("1dof_base", mra="device")


def consistent_peak(model, kmh, volts, quantity):
    """A quantity of the C table programs' `consistent` setting, recomputed through the binding:
    u(0) = 0, the paper's other options, Dormand-Prince at rtol 1e-9, atol 1e-12, maxima over
    1 s."""
    with build_model(model, speed=kmh / 3.6, voltage=volts, u0=0.0) as net:
        with net.run(t_end=1.0, sample_dt=0.0, method="rk45", rtol=1e-9, atol=1e-12) as res:
            if quantity == "max_displacement":
                return res.max_x(net.occupant).value
            if quantity == "max_deceleration":
                return res.max_abs_a(net.occupant).value / mrcrash.G
            if quantity == "front_max_displacement":
                return res.max_x(net.front).value
            if quantity == "mra_force_max":
                return res.max_abs_force(net.mra).value / net.mra_count(net.mra)
    raise KeyError(quantity)


class ExamplePrograms(Case):
    """The table programs' numbers (their --csv output) equal the binding's for the same runs."""

    def compare(self, program, args, quantities, min_rows):
        path = example_program(program)
        if path is None:
            self.skipTest("%s not built or not given (MRCRASH_%s)" % (program, program.upper()))
        out = subprocess.run([path, "--csv"] + args, capture_output=True, text=True, timeout=300,
                             check=True).stdout
        rows = [r for r in csv.DictReader(io.StringIO(out))
                if r["setting"] == "consistent" and r["quantity"] in quantities]
        self.assertGreaterEqual(len(rows), min_rows)
        for r in rows:
            got = consistent_peak(r["model"], float(r["velocity_kmh"]), float(r["voltage_V"]),
                                  r["quantity"])
            # the CSV prints ten significant digits of the same computation
            self.assertClose(got, float(r["computed"]), 2e-9, 0,
                             "%s %s %s km/h" % (r["model"], r["quantity"], r["velocity_kmh"]))

    def test_table7(self):
        self.compare("table7", ["--speeds", "35"], ("max_displacement", "max_deceleration"), 6)


if __name__ == "__main__":
    unittest.main()
