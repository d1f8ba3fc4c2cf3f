"""Contact and crush elements from Python against their closed forms: an undamped contact lasts
pi*sqrt(m/k) and returns the impact speed, a damped one separates where k*delta + c*ddot = 0, a flat
crush curve F0 stops the mass in m*v/F0 after m*v^2/(2*F0) and returns it at F0/sqrt(m*k_u), and
bad curves raise with the element named."""

import math
import unittest

import mrcrash
from mrcrash import ElementEvent, MrcrashError, Network, Status

from support import Case

M, V, K, XF = 1000.0, 10.0, 5e5, 0.01


def single(add):
    net = Network()
    m = net.add_mass(M, -XF, V)
    w = net.add_fixed(0.0)
    e = add(net, m, w)
    net.finalize()
    return net, m, e


class Contact(Case):
    def test_undamped_contact_time_and_restitution(self):
        net, m, e = single(lambda n, a, b: n.add_contact(a, b, K))
        with net:
            r = mrcrash.run(net, t_end=0.3, rtol=1e-11, atol=1e-14)
            with r:
                ev = r.element_events(e)
                self.assertEqual(ev.kinds, [ElementEvent.CONTACT_CLOSE, ElementEvent.CONTACT_OPEN])
                self.assertAlmostEqual((ev.times[1] - ev.times[0]) / (math.pi * math.sqrt(M / K)),
                                       1.0, delta=1e-8)
                self.assertAlmostEqual(-ev.rates[1] / V, 1.0, delta=1e-8)
                self.assertLess(r.work_energy.residual_max, 1e-8 * r.work_energy.ke0)

    def test_damped_contact_separates_where_the_force_vanishes(self):
        zeta = 0.2
        w = math.sqrt(K / M)
        wd = w * math.sqrt(1 - zeta * zeta)
        s = (math.pi - math.atan2(2 * zeta * math.sqrt(1 - zeta * zeta), 1 - 2 * zeta * zeta)) / wd
        ddot = V * math.exp(-zeta * w * s) * (math.cos(wd * s) - zeta * w / wd * math.sin(wd * s))
        net, m, e = single(lambda n, a, b: n.add_contact(a, b, K, 2 * zeta * math.sqrt(K * M)))
        with net:
            with mrcrash.run(net, t_end=0.3, rtol=1e-11, atol=1e-14) as r:
                ev = r.element_events(e)
                self.assertAlmostEqual((ev.times[1] - XF / V) / s, 1.0, delta=1e-8)
                self.assertAlmostEqual(ev.rates[1] / ddot, 1.0, delta=1e-8)

    def test_bad_gap_names_the_element(self):
        with Network() as net:
            m = net.add_mass(M, 0.0, V)
            w = net.add_fixed(0.0)
            with self.assertRaises(MrcrashError) as cm:
                net.add_contact(m, w, K, 0.0, float("nan"))
            self.assertEqual(cm.exception.status, Status.ERR_VALUE)
            self.assertIn("contact element 0: gap", str(cm.exception))


class Crush(Case):
    def test_flat_curve(self):
        f0, ku = 2e5, 5e6
        net, m, e = single(lambda n, a, b: n.add_crush(a, b, [0.0, 1.0], [f0, f0], ku))
        with net:
            with mrcrash.run(net, t_end=0.3, rtol=1e-11, atol=1e-14) as r:
                ev = r.element_events(e)
                self.assertEqual(ev.kinds, [ElementEvent.CRUSH_TOUCH, ElementEvent.CRUSH_UNLOAD,
                                            ElementEvent.CRUSH_FREE])
                self.assertAlmostEqual((ev.times[1] - XF / V) / (M * V / f0), 1.0, delta=1e-8)
                self.assertAlmostEqual(-ev.rates[2] / (f0 / math.sqrt(M * ku)), 1.0, delta=1e-8)
                hmax, diss, stored = r.crush_state(e)
                self.assertAlmostEqual(hmax[-1] / (M * V * V / (2 * f0)), 1.0, delta=1e-8)
                self.assertAlmostEqual(diss[-1] + stored[-1], r.energy(e)[-1],
                                       delta=1e-8 * r.energy(e)[-1])

    def test_unsorted_curve_names_the_element(self):
        with Network() as net:
            m = net.add_mass(M, 0.0, V)
            w = net.add_fixed(0.0)
            with self.assertRaises(MrcrashError) as cm:
                net.add_crush(m, w, [0.0, 0.4, 0.1], [0.0, 2e5, 2.6e5], 5e6)
            self.assertEqual(cm.exception.status, Status.ERR_VALUE)
            self.assertIn("crush element 0", str(cm.exception))
            with self.assertRaises(MrcrashError) as cm:
                net.add_crush(m, w, [0.0, 0.1], [0.0, 2e5], 1e6)
            self.assertEqual(cm.exception.status, Status.ERR_COEF)


class ModelOptions(Case):
    def test_barrier_contact_and_belted_occupant(self):
        with mrcrash.build_model("2dof_integrated_m1", occupant=1, barrier_contact=1) as model:
            self.assertEqual(model.belted, 3)
            self.assertEqual(model.belt, 5)
            self.assertEqual(model.element_kind(0), mrcrash.ElementKind.CONTACT)
            with mrcrash.run(model, t_end=0.3, rtol=1e-10, atol=1e-13) as r:
                self.assertEqual(r.element_events(0).kinds[0], ElementEvent.CONTACT_CLOSE)
                self.assertGreater(len(r.element_events(model.belt).times), 0)
                self.assertLess(r.work_energy.residual_max, 1e-8 * r.work_energy.ke0)
        with mrcrash.build_model("2dof_integrated_m1") as model:
            self.assertIsNone(model.belted)


if __name__ == "__main__":
    unittest.main()
