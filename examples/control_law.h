/* control_law.h -- the closed-loop semi-active law of examples/semi_active.c, shared with
 * tests/test_control.c so that the program and its test run the same law: a voltage controller
 * (an mrc_voltage_fn) for the front MRA of the 2-DoF integrated-M1 model that commands full voltage
 * while the front structure at low voltage could not absorb the vehicle's energy within the front
 * mass's remaining crush budget, and low voltage otherwise.
 *
 * The law. With M1 at crush x1 moving toward the barrier at v1 > 0, M2 at (x2, v2) and the budget
 * B (the crush M1 may reach), the remaining budget is s = B - x1. Everything the vehicle still
 * carries must go into the barrier through the front elements (k3, c3 and the MRA) over at most
 * s: the kinetic energy of both masses and the energy stored in the M1-M2 spring, which it gives
 * back,
 *     E = m1 v1^2 / 2 + m2 v2^2 / 2 + k4 (x2 - x1)^2 / 2.
 * What the front elements at low voltage can absorb over s is estimated as
 *     W_low = k3 (B^2 - x1^2) / 2 + (c3 + N c_low) v1 s / 2:
 * the spring's work exactly, and the dampers' work as if the speed fell linearly with distance to
 * zero at the budget (exact for a purely viscous stop, m dv/dx = -c). c_low = c0 c1 / (c0 + c1) at
 * u = v_low is one device's stroke-rate coefficient (the MRA force is affine in the stroke rate, see
 * mrcrash.h) and N the devices in the element. The rate-independent part of the MRA force
 * (alpha z + k0 (x - y) + k1 (x - x0), a few hundred N for Table 2 parameters against structural
 * forces of 10^5 N) is left out, so the law needs only what a controller receives (every node's x
 * and v), not the device's internal state. While E > W_low low voltage would overrun the budget and
 * the command is v_high; otherwise v_low suffices. A bang-bang switch on E = W_low would slide
 * along that surface and make an adaptive integrator crawl through a discontinuous right-hand
 * side, so the command is blended linearly over a band of relative width w:
 *     v = v_low + (v_high - v_low) * clamp((E / W_low - 1) / w, 0, 1),
 * with v = v_high once the budget is used up (s <= 0) and v = v_low while M1 moves away from the
 * barrier (v1 <= 0: nothing left to stop). The command enters the device through the filter of
 * eq 7: the MRA's u follows it with the lag 1/eta (5.3 ms for Table 2). */
#ifndef MRC_EXAMPLE_CONTROL_LAW_H
#define MRC_EXAMPLE_CONTROL_LAW_H

#include <stddef.h>

#include "mrcrash.h"

typedef struct front_budget_law {
  int front, cabin;  /* node ids of M1 and M2 */
  double m1, m2;     /* front and cabin masses, kg */
  double k3, c3;     /* barrier-M1 structure, N/m and N s/m */
  double k4;         /* M1-M2 spring, N/m */
  double c_low;      /* N s/m: stroke-rate coefficient of the whole MRA element at v_low */
  double budget;     /* B, m: the crush M1 may reach */
  double v_low;      /* V, the command when the budget suffices */
  double v_high;     /* V, the command when it does not */
  double band;       /* w, relative width of the blend in E / W_low (> 0) */
} front_budget_law;

/* Fills the law for a 2-DoF integrated-M1 network built by mrc_model_build from options *o: node
 * ids from the model's roles, structure from *o, the MRA coefficients from the network. */
static inline int front_budget_law_init(front_budget_law *law, const mrc_net *net, const mrc_model_options *o,
                                        double budget, double v_low, double v_high, double band) {
  const int model = MRC_MODEL_2DOF_INTEGRATED_M1;
  double c0a, c0b, c1a, c1b, c0, c1;
  int mra, count, rc;
  if ((rc = mrc_model_role_id(model, MRC_ROLE_FRONT, &law->front)) != MRC_OK) return rc;
  if ((rc = mrc_model_role_id(model, MRC_ROLE_OCCUPANT, &law->cabin)) != MRC_OK) return rc;
  if ((rc = mrc_model_role_id(model, MRC_ROLE_MRA, &mra)) != MRC_OK) return rc;
  if ((rc = mrc_net_mra_count(net, mra, &count)) != MRC_OK) return rc;
  if ((rc = mrc_net_get_mra_param(net, mra, MRC_MRA_C0A, &c0a)) != MRC_OK) return rc;
  if ((rc = mrc_net_get_mra_param(net, mra, MRC_MRA_C0B, &c0b)) != MRC_OK) return rc;
  if ((rc = mrc_net_get_mra_param(net, mra, MRC_MRA_C1A, &c1a)) != MRC_OK) return rc;
  if ((rc = mrc_net_get_mra_param(net, mra, MRC_MRA_C1B, &c1b)) != MRC_OK) return rc;
  if (!(budget > 0.0 && v_low >= 0.0 && v_high >= v_low && band > 0.0)) return MRC_ERR_VALUE;
  c0 = c0a + c0b * v_low;
  c1 = c1a + c1b * v_low;
  law->m1 = o->m1;
  law->m2 = o->m2;
  law->k3 = o->k3;
  law->c3 = o->c3;
  law->k4 = o->k4;
  law->c_low = c0 + c1 > 0.0 ? (double)count * c0 * c1 / (c0 + c1) : 0.0;
  law->budget = budget;
  law->v_low = v_low;
  law->v_high = v_high;
  law->band = band;
  return MRC_OK;
}

/* The law as an mrc_voltage_fn (user = a front_budget_law): E and W_low above from x and v. Returns
 * -1 (abort the run) when the node ids do not fit the network it is called on. */
static inline int front_budget_controller(double t, size_t n_nodes, const double *x, const double *v,
                                          double *volts, void *user) {
  const front_budget_law *law = (const front_budget_law *)user;
  double x1, v1, x2, v2, s, energy, capacity, blend;
  (void)t;
  if (law->front < 0 || law->cabin < 0 || (size_t)law->front >= n_nodes || (size_t)law->cabin >= n_nodes) return -1;
  x1 = x[law->front];
  v1 = v[law->front];
  x2 = x[law->cabin];
  v2 = v[law->cabin];
  if (v1 <= 0.0) {
    *volts = law->v_low;
    return 0;
  }
  s = law->budget - x1;
  if (s <= 0.0) {
    *volts = law->v_high;
    return 0;
  }
  energy = 0.5 * (law->m1 * v1 * v1 + law->m2 * v2 * v2 + law->k4 * (x2 - x1) * (x2 - x1));
  capacity = 0.5 * law->k3 * (law->budget * law->budget - x1 * x1) + 0.5 * (law->c3 + law->c_low) * v1 * s;
  blend = (energy / capacity - 1.0) / law->band;
  blend = blend < 0.0 ? 0.0 : (blend > 1.0 ? 1.0 : blend);
  *volts = law->v_low + (law->v_high - law->v_low) * blend;
  return 0;
}

#endif /* MRC_EXAMPLE_CONTROL_LAW_H */
