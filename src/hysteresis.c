/* hysteresis.c -- closed-form flow of the Bouc-Wen hysteretic variable along a monotone stroke
 * (see hysteresis.h for the derivation): the set-up of the closed form for n = 2 and the phase
 * function theta(p), on the tanh branch of loading and the linear, tan or tanh branch of
 * unloading (its inverse, on the path of every evaluation, is inline in hysteresis.h). */
#include "hysteresis.h"

#include <math.h>

int mrc__bw_init(mrc__bw *bw, const double *p, char *err) {
  const double A = p[MRC_MRA_A], gamma = p[MRC_MRA_GAMMA], beta = p[MRC_MRA_BETA];
  const double a = gamma + beta, b = gamma - beta;
  if (p[MRC_MRA_N] != 2.0)
    return mrc__fail(err, MRC_ERR_METHOD, "the hysteresis-exact method needs n = 2 (this MRA has n = %g)",
                     p[MRC_MRA_N]);
  if (!(A > 0.0))
    return mrc__fail(err, MRC_ERR_METHOD, "the hysteresis-exact method needs A > 0 (this MRA has A = %g)", A);
  if (a < 0.0)
    return mrc__fail(err, MRC_ERR_METHOD, "the hysteresis-exact method needs gamma + beta >= 0 (here %g)", a);
  bw->A = A;
  bw->pos = a > 0.0;
  bw->q = a > 0.0 ? sqrt(A / a) : HUGE_VAL;
  bw->k = sqrt(A * a);
  bw->neg = b == 0.0 ? 0 : (b > 0.0 ? 1 : 2);
  bw->r = b != 0.0 ? sqrt(A / fabs(b)) : HUGE_VAL;
  bw->m = sqrt(A * fabs(b));
  return MRC_OK;
}

int mrc__bw_inside(const mrc__bw *bw, double p) {
  if (!mrc__finite(p)) return 0;
  if (bw->pos && p >= bw->q) return p == bw->q; /* exactly saturated is a fixed point */
  if (bw->neg == 2 && p <= -bw->r) return 0;
  return 1;
}

double mrc__bw_phase(const mrc__bw *bw, double p) {
  if (p >= 0.0) {
    if (!bw->pos) return p / bw->A;
    if (p >= bw->q) return HUGE_VAL;
    return atanh(p / bw->q) / bw->k;
  }
  switch (bw->neg) {
  case 0:
    return p / bw->A;
  case 1:
    return atan(p / bw->r) / bw->m;
  default:
    return atanh(p / bw->r) / bw->m;
  }
}
