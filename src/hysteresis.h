/* hysteresis.h -- the Bouc-Wen law of eq 3 integrated in closed form along the stroke. It is
 * rate-independent: with w = x - y the relative stroke, s = sign(wdot) and p = s*z, along a
 * motion of constant direction p obeys the autonomous scalar equation dp/dxi = g(p) in the arc
 * length xi = s*(w - w_r):
 *     g(p) = A - gamma*p*|p|^(n-1) - beta*|p|^n,
 * i.e. for n = 2, g = A - (gamma+beta)*p^2 for p >= 0 and g = A + (gamma-beta)*p^2 for p < 0.
 * The phase theta(p) = integral_0^p dp/g is continuous and increasing across p = 0 (g(0) = A on
 * both sides), so the flow is exact: p(xi) = theta^-1(theta(p_r) + xi). For n = 2 both branches
 * are tanh, tan or linear functions. Used by the network when a run selects the hysteresis
 * formulation (net_form.c), removing the only stiff variable of the MRA from the integration. */
#ifndef MRC_HYSTERESIS_H
#define MRC_HYSTERESIS_H

#include "internal.h"

typedef struct mrc__bw {
  double A;
  int pos;      /* positive branch: 0 linear (gamma + beta = 0), 1 tanh */
  double q, k;  /* tanh branch: p = q tanh(k theta), q = sqrt(A/a), k = sqrt(A a), a = gamma + beta */
  int neg;      /* negative branch: 0 linear (gamma = beta), 1 tan (gamma > beta), 2 tanh (gamma < beta) */
  double r, m;  /* p = r tan(m theta) or r tanh(m theta), r = sqrt(A/|b|), m = sqrt(A |b|), b = gamma - beta */
} mrc__bw;

/* Sets up the closed form for MRA parameters p. MRC_OK, or MRC_ERR_METHOD with a message in err
 * when the law has no closed form here (n != 2, A <= 0, gamma + beta < 0). */
int mrc__bw_init(mrc__bw *bw, const double *p, char *err);
/* Whether p lies where the flow is defined and bounded: -r < p < q (bounds only where they exist);
 * a Bouc-Wen state started inside stays inside. */
int mrc__bw_inside(const mrc__bw *bw, double p);
/* theta(p) for p inside. */
double mrc__bw_phase(const mrc__bw *bw, double p);
/* p(theta), the inverse of mrc__bw_phase: inline, as it is on the path of every evaluation of
 * the hysteresis formulation. */
static inline double mrc__bw_value(const mrc__bw *bw, double theta) {
  if (theta >= 0.0) {
    if (!bw->pos) return bw->A * theta;
    return bw->q * tanh(bw->k * theta);
  }
  switch (bw->neg) {
  case 0:
    return bw->A * theta;
  case 1: {
    /* the tan branch reaches -infinity at m theta = -pi/2: the law's own blow-up backwards */
    const double arg = bw->m * theta;
    return arg > -1.5707963267948966 ? bw->r * tan(arg) : -HUGE_VAL;
  }
  default:
    return bw->r * tanh(bw->m * theta);
  }
}

#endif /* MRC_HYSTERESIS_H */
