/* maximize.c -- the maximum of a scalar function on an interval by Brent's method (golden
 * section with parabolic steps, R. P. Brent, "Algorithms for Minimization without Derivatives",
 * 1973, ch. 5), with the interval's ends as candidates too. Crash runs use it to refine extrema on
 * an integrator's dense output; it is public so that hosts can do the same on their own data.
 * Every point evaluated lies in [a, b] (a step is clamped to the current bracket), and a
 * non-finite value ends the search: the comparisons Brent's method rests on mean nothing for NaN,
 * and a maximum of +inf is no answer. */
#include "internal.h"

#include <float.h>
#include <math.h>

/* The search, as a minimisation of f = -g: the bracket [a, b], the best point x, the second best
 * w, the previous w as v, their values, and the last two steps d and e. */
typedef struct brent {
  double a, b, x, w, v, fx, fw, fv, d, e;
} brent;

/* g(t) into *f as -g: MRC_ERR_CALLBACK when g stops the search, MRC_ERR_NONFINITE for a value
 * that is not finite. */
static int maximize_eval(mrc_scalar_fn g, void *user, double t, double *f) {
  double value = 0.0;
  if (g(t, &value, user) != 0) return MRC_ERR_CALLBACK;
  if (!mrc__finite(value)) return MRC_ERR_NONFINITE;
  *f = -value;
  return MRC_OK;
}

/* The midpoint and the half-width of [a, b], as halves first: 0.5 (a + b) overflows near DBL_MAX
 * and 0.5 (b - a) on [-DBL_MAX, DBL_MAX], which kept the stopping test from ever holding. */
static double brent_mid(const brent *s) { return 0.5 * s->a + 0.5 * s->b; }
static double brent_half(const brent *s) { return 0.5 * s->b - 0.5 * s->a; }

/* The next point to try: a parabola through x, w, v when it is trustworthy (finite, inside the
 * bracket, shorter than half the step before last), a golden-section step into the larger part
 * of the bracket otherwise; never closer than tol to x, never outside [a, b]. */
static double brent_next(brent *s, double tol) {
  const double cgold = 0.3819660112501051;
  const double xm = brent_mid(s), tol2 = 2.0 * tol;
  double u;
  int parabolic = 0;
  if (fabs(s->e) > tol) {
    double r = (s->x - s->w) * (s->fx - s->fv), q = (s->x - s->v) * (s->fx - s->fw);
    double p = (s->x - s->v) * q - (s->x - s->w) * r;
    q = 2.0 * (q - r);
    if (q > 0.0) p = -p;
    q = fabs(q);
    r = s->e;
    s->e = s->d;
    /* written as the condition to accept, so that an overflow (inf or NaN) rejects the parabola */
    if (fabs(p) < fabs(0.5 * q * r) && p > q * (s->a - s->x) && p < q * (s->b - s->x)) {
      parabolic = 1;
      s->d = p / q;
      u = s->x + s->d;
      if (u - s->a < tol2 || s->b - u < tol2) s->d = (xm >= s->x) ? tol : -tol;
    }
  }
  if (!parabolic) {
    /* the distance to the far end, in halves: b - a may exceed DBL_MAX */
    const double half = (s->x >= xm) ? 0.5 * s->a - 0.5 * s->x : 0.5 * s->b - 0.5 * s->x;
    s->d = (2.0 * cgold) * half;
    s->e = mrc__finite(2.0 * half) ? 2.0 * half : (half > 0.0 ? DBL_MAX : -DBL_MAX);
  }
  u = fabs(s->d) >= tol ? s->x + s->d : s->x + (s->d > 0.0 ? tol : -tol);
  if (!(u >= s->a)) u = s->a;
  if (!(u <= s->b)) u = s->b;
  return u;
}

/* Brent's bookkeeping after evaluating f(u) = fu: shrink the bracket, rank x, w, v. */
static void brent_update(brent *s, double u, double fu) {
  if (fu <= s->fx) {
    if (u >= s->x)
      s->a = s->x;
    else
      s->b = s->x;
    s->v = s->w;
    s->fv = s->fw;
    s->w = s->x;
    s->fw = s->fx;
    s->x = u;
    s->fx = fu;
  } else {
    if (u < s->x)
      s->a = u;
    else
      s->b = u;
    if (fu <= s->fw || s->w == s->x) {
      s->v = s->w;
      s->fv = s->fw;
      s->w = u;
      s->fw = fu;
    } else if (fu <= s->fv || s->v == s->x || s->v == s->w) {
      s->v = u;
      s->fv = fu;
    }
  }
}

/* An end of the interval replaces the search's best point when it is higher. */
static int maximize_end(mrc_scalar_fn g, void *user, double t, brent *s) {
  double f;
  const int rc = maximize_eval(g, user, t, &f);
  if (rc != MRC_OK) return rc;
  if (f < s->fx) {
    s->fx = f;
    s->x = t;
  }
  return MRC_OK;
}

int mrc_maximize(mrc_scalar_fn g, void *user, double a, double b, double x0, double tol, double *t_max,
                 double *g_max) {
  brent s;
  int it, rc;
  if (g == NULL) return MRC_ERR_NULL;
  if (!(mrc__finite(a) && mrc__finite(b) && mrc__finite(x0) && mrc__finite(tol)) || a > b || x0 < a || x0 > b ||
      !(tol > 0.0))
    return MRC_ERR_VALUE;
  rc = maximize_eval(g, user, x0, &s.fx);
  if (rc != MRC_OK) return rc;
  s.a = a;
  s.b = b;
  s.x = s.w = s.v = x0;
  s.fw = s.fv = s.fx;
  s.d = s.e = 0.0;
  for (it = 0; it < 200; it++) {
    double u, fu;
    if (fabs(s.x - brent_mid(&s)) <= 2.0 * tol - brent_half(&s)) break;
    u = brent_next(&s, tol);
    rc = maximize_eval(g, user, u, &fu);
    if (rc != MRC_OK) return rc;
    brent_update(&s, u, fu);
  }
  /* a maximum may sit on the boundary: the ends are candidates too */
  if (x0 != a && (rc = maximize_end(g, user, a, &s)) != MRC_OK) return rc;
  if (x0 != b && (rc = maximize_end(g, user, b, &s)) != MRC_OK) return rc;
  if (t_max != NULL) *t_max = s.x;
  if (g_max != NULL) *g_max = -s.fx;
  return MRC_OK;
}
