/* maximize.c -- the maximum of a scalar function on an interval by Brent's method (golden
 * section with parabolic steps, R. P. Brent, "Algorithms for Minimization without Derivatives",
 * 1973, ch. 5), with the interval's ends as candidates too. Crash runs use it to refine extrema on
 * an integrator's dense output; it is public so that hosts can do the same on their own data. */
#include "internal.h"

#include <math.h>

int mrc_maximize(mrc_scalar_fn g, void *user, double a, double b, double x0, double tol, double *t_max,
                 double *g_max) {
  const double cgold = 0.3819660112501051;
  const double lo = a, hi = b;
  double x = x0, w, v, fx, fw, fv, d = 0.0, e = 0.0, value;
  int it;
  if (g == NULL) return MRC_ERR_NULL;
  if (!(mrc__finite(a) && mrc__finite(b) && mrc__finite(x0) && mrc__finite(tol)) || a > b || x0 < a || x0 > b ||
      !(tol > 0.0))
    return MRC_ERR_VALUE;
  if (g(x0, &value, user) != 0) return MRC_ERR_CALLBACK;
  fx = fw = fv = -value;
  w = v = x0;
  for (it = 0; it < 200; it++) {
    const double xm = 0.5 * (a + b), tol2 = 2.0 * tol;
    double u, fu;
    if (fabs(x - xm) <= tol2 - 0.5 * (b - a)) break;
    if (fabs(e) > tol) {
      double r = (x - w) * (fx - fv), q = (x - v) * (fx - fw), p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = fabs(q);
      r = e;
      e = d;
      if (fabs(p) >= fabs(0.5 * q * r) || p <= q * (a - x) || p >= q * (b - x)) {
        e = (x >= xm) ? a - x : b - x;
        d = cgold * e;
      } else {
        d = p / q;
        u = x + d;
        if (u - a < tol2 || b - u < tol2) d = (xm >= x) ? tol : -tol;
      }
    } else {
      e = (x >= xm) ? a - x : b - x;
      d = cgold * e;
    }
    u = fabs(d) >= tol ? x + d : x + (d > 0.0 ? tol : -tol);
    if (g(u, &value, user) != 0) return MRC_ERR_CALLBACK;
    fu = -value;
    if (fu <= fx) {
      if (u >= x)
        a = x;
      else
        b = x;
      v = w;
      fv = fw;
      w = x;
      fw = fx;
      x = u;
      fx = fu;
    } else {
      if (u < x)
        a = u;
      else
        b = u;
      if (fu <= fw || w == x) {
        v = w;
        fv = fw;
        w = u;
        fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u;
        fv = fu;
      }
    }
  }
  /* a maximum may sit on the boundary: the ends are candidates too */
  if (x0 != lo) {
    if (g(lo, &value, user) != 0) return MRC_ERR_CALLBACK;
    if (-value < fx) {
      fx = -value;
      x = lo;
    }
  }
  if (x0 != hi) {
    if (g(hi, &value, user) != 0) return MRC_ERR_CALLBACK;
    if (-value < fx) {
      fx = -value;
      x = hi;
    }
  }
  if (t_max != NULL) *t_max = x;
  if (g_max != NULL) *g_max = -fx;
  return MRC_OK;
}
