/* pulse.c -- the pulse handle: one vehicle's acceleration as a continuous function of time, its
 * storage, and that function's exact integrals and extrema, which is all the metrics in severity.c
 * need of it. Two representations share the layout of severity_impl.h. A pulse set from samples is
 * the piecewise-linear interpolant a(t) of them; its velocity change W(t) = int a (piecewise
 * quadratic) and displacement change S(t) = int W (piecewise cubic) are exact at the samples and in
 * closed form between them. A pulse recorded from a crash run (severity_run.c writes its knots) is
 * the quintic Hermite through S, W and a at each pair of knots, a cubic in a; its sign changes and
 * extrema are looked for on MRC__DENSE_SUB sub-pieces of each segment and located there. Bracketed
 * roots on either representation are found here as well. */
#include "severity_impl.h"

#include <string.h>

/* Sub-pieces per segment of a recorded pulse on which sign changes and extrema of a are looked for. */
#define MRC__DENSE_SUB 8

/* ---- the pulse handle ---------------------------------------------------------------------- */

int mrc_pulse_create(mrc_pulse **out, const mrc_allocator *alloc) {
  mrc_allocator a;
  mrc_pulse *p;
  if (out == NULL) return MRC_ERR_NULL;
  *out = NULL;
  if (mrc__allocator_init(&a, alloc) != MRC_OK) return MRC_ERR_ARG;
  p = (mrc_pulse *)mrc__calloc(&a, 1, sizeof *p);
  if (p == NULL) return MRC_ERR_NOMEM;
  p->alloc = a;
  *out = p;
  return MRC_OK;
}

void mrc_pulse_free(mrc_pulse *p) {
  mrc_allocator a;
  if (p == NULL) return;
  a = p->alloc;
  mrc__free(&a, p->block);
  mrc__free(&a, p);
}

const char *mrc_pulse_errmsg(const mrc_pulse *p) { return p != NULL ? p->err : "pulse handle is NULL"; }

/* Storage for n samples: t, three channels, their three W, then S, I and a scratch array; the
 * first `keep` values of every array are kept. */
int mrc__pulse_reserve(mrc_pulse *p, size_t n, size_t keep) {
  double *block;
  int c, k;
  if (n <= p->cap) return MRC_OK;
  if (n > (size_t)-1 / sizeof(double) / MRC__PULSE_ARRAYS) return MRC_ERR_NOMEM;
  block = (double *)mrc__alloc(&p->alloc, MRC__PULSE_ARRAYS * n * sizeof(double));
  if (block == NULL) return MRC_ERR_NOMEM;
  if (keep > 0)
    for (k = 0; k < MRC__PULSE_ARRAYS; k++) memcpy(block + (size_t)k * n, p->block + (size_t)k * p->cap, keep * sizeof(double));
  mrc__free(&p->alloc, p->block);
  p->block = block;
  p->cap = n;
  p->t = block;
  for (c = 0; c < 3; c++) {
    p->a[c] = block + (size_t)(1 + c) * n;
    p->w[c] = block + (size_t)(4 + c) * n;
  }
  p->s = block + 7 * n;
  p->abs_int = block + 8 * n;
  p->work = block + 9 * n;
  return MRC_OK;
}

/* ---- a pulse from samples: the piecewise-linear interpolant -------------------------------- */

/* The exact integral over [0, u] of |a| for a linear between a0 (at 0) and a1 (at u). */
static double abs_linear_integral(double a0, double a1, double u) {
  if ((a0 >= 0.0 && a1 >= 0.0) || (a0 <= 0.0 && a1 <= 0.0)) return 0.5 * fabs(a0 + a1) * u;
  {
    const double uz = u * a0 / (a0 - a1); /* the zero of the linear */
    return 0.5 * (fabs(a0) * uz + fabs(a1) * (u - uz));
  }
}

/* W of one channel at the samples: the trapezoidal rule is exact on the interpolant. */
static void pulse_integrate_channel(mrc_pulse *p, int c) {
  const double *t = p->t, *a = p->a[c];
  double *w = p->w[c];
  size_t i;
  w[0] = 0.0;
  for (i = 1; i < p->n; i++) w[i] = w[i - 1] + 0.5 * (a[i - 1] + a[i]) * (t[i] - t[i - 1]);
}

/* S and I of the longitudinal channel at the samples, exact on the interpolant. */
static void pulse_integrate_x(mrc_pulse *p) {
  const double *t = p->t, *a = p->a[MRC_AXIS_X], *w = p->w[MRC_AXIS_X];
  size_t i;
  p->s[0] = 0.0;
  p->abs_int[0] = 0.0;
  for (i = 1; i < p->n; i++) {
    const double h = t[i] - t[i - 1];
    p->s[i] = p->s[i - 1] + w[i - 1] * h + h * h * (a[i - 1] / 3.0 + a[i] / 6.0);
    p->abs_int[i] = p->abs_int[i - 1] + abs_linear_integral(a[i - 1], a[i], h);
  }
}

/* Finite data can still overflow once integrated (a = 1e308 over a second, a span of 2e308 s, a
 * v0 that covers more than 1e308 m): refused here, so that no metric returns OK with inf. */
static int check_integrals(mrc_pulse *p, int c) {
  const size_t last = p->n - 1;
  size_t i;
  if (!mrc__finite(p->t[last] - p->t[0]) || !mrc__finite(p->v0 * (p->t[last] - p->t[0])))
    return mrc__fail(p->err, MRC_ERR_VALUE, "the record's span %g s (times %g to %g, v0 = %g m/s) overflows",
                     p->t[last] - p->t[0], p->t[0], p->t[last], p->v0);
  for (i = 0; i <= last; i++)
    if (!mrc__finite(p->w[c][i]) || (c == MRC_AXIS_X && (!mrc__finite(p->s[i]) || !mrc__finite(p->abs_int[i]))))
      return mrc__fail(p->err, MRC_ERR_VALUE, "channel %d: the integrated pulse overflows at t[%zu] = %g s", c, i,
                       p->t[i]);
  return MRC_OK;
}


static int check_channel(mrc_pulse *p, const double *a, size_t n, const char *what) {
  size_t i;
  for (i = 0; i < n; i++)
    if (!mrc__finite(a[i]))
      return mrc__fail(p->err, MRC_ERR_VALUE, "%s[%zu] = %g is not finite", what, i, a[i]);
  return MRC_OK;
}

int mrc_pulse_set(mrc_pulse *p, const double *t, const double *a, size_t n, double v0) {
  size_t i;
  int rc;
  if (p == NULL) return MRC_ERR_NULL;
  p->n = 0;
  if (t == NULL || a == NULL) return mrc__fail(p->err, MRC_ERR_NULL, "t and a are required");
  if (n < 2) return mrc__fail(p->err, MRC_ERR_RANGE, "a pulse needs at least 2 samples, got %zu", n);
  if (!mrc__finite(v0) || !(v0 > 0.0))
    return mrc__fail(p->err, MRC_ERR_VALUE, "v0 = %g m/s must be finite and > 0", v0);
  for (i = 0; i < n; i++) {
    if (!mrc__finite(t[i])) return mrc__fail(p->err, MRC_ERR_VALUE, "t[%zu] = %g is not finite", i, t[i]);
    if (i > 0 && !(t[i] > t[i - 1]))
      return mrc__fail(p->err, MRC_ERR_VALUE, "t[%zu] = %.17g is not after t[%zu] = %.17g (times must increase)",
                       i, t[i], i - 1, t[i - 1]);
  }
  if ((rc = check_channel(p, a, n, "a")) != MRC_OK) return rc;
  if ((rc = mrc__pulse_reserve(p, n, 0)) != MRC_OK) return mrc__fail(p->err, rc, "%zu samples", n);
  memcpy(p->t, t, n * sizeof(double));
  memcpy(p->a[MRC_AXIS_X], a, n * sizeof(double));
  p->n = n;
  p->v0 = v0;
  p->dense = 0;
  p->has[MRC_AXIS_X] = 1;
  p->has[MRC_AXIS_Y] = p->has[MRC_AXIS_Z] = 0;
  pulse_integrate_channel(p, MRC_AXIS_X);
  pulse_integrate_x(p);
  if ((rc = check_integrals(p, MRC_AXIS_X)) != MRC_OK) {
    p->n = 0;
    return rc;
  }
  return mrc__fail(p->err, MRC_OK, NULL);
}

int mrc__pulse_ready(mrc_pulse *p) {
  if (p->n < 2) return mrc__fail(p->err, MRC_ERR_STATE, "no pulse set (call mrc_pulse_set first)");
  return MRC_OK;
}

int mrc_pulse_set_axis(mrc_pulse *p, int axis, const double *a, size_t n) {
  int rc;
  if (p == NULL) return MRC_ERR_NULL;
  if ((rc = mrc__pulse_ready(p)) != MRC_OK) return rc;
  if (p->dense) return mrc__fail(p->err, MRC_ERR_STATE, "a pulse recorded from a crash run has one channel");
  if (axis != MRC_AXIS_Y && axis != MRC_AXIS_Z)
    return mrc__fail(p->err, MRC_ERR_KEY, "axis %d: only MRC_AXIS_Y (1) and MRC_AXIS_Z (2) are set here", axis);
  if (a == NULL) {
    p->has[axis] = 0;
    return mrc__fail(p->err, MRC_OK, NULL);
  }
  if (n != p->n) return mrc__fail(p->err, MRC_ERR_RANGE, "%zu values for a pulse of %zu samples", n, p->n);
  if ((rc = check_channel(p, a, n, axis == MRC_AXIS_Y ? "a_y" : "a_z")) != MRC_OK) return rc;
  memcpy(p->a[axis], a, n * sizeof(double));
  pulse_integrate_channel(p, axis);
  if ((rc = check_integrals(p, axis)) != MRC_OK) return rc; /* the channel stays unset */
  p->has[axis] = 1;
  return mrc__fail(p->err, MRC_OK, NULL);
}

int mrc_pulse_size(const mrc_pulse *p, size_t *n) {
  if (p == NULL || n == NULL) return MRC_ERR_NULL;
  *n = p->n;
  return MRC_OK;
}

int mrc_pulse_channel(mrc_pulse *p, int axis, double *a, size_t n) {
  int rc;
  if (p == NULL) return MRC_ERR_NULL;
  if ((rc = mrc__pulse_ready(p)) != MRC_OK) return rc;
  if (axis < MRC_AXIS_X || axis > MRC_AXIS_Z) return mrc__fail(p->err, MRC_ERR_KEY, "axis %d is not an mrc_axis", axis);
  if (!p->has[axis]) return mrc__fail(p->err, MRC_ERR_STATE, "channel %d is not set", axis);
  if (n != p->n) return mrc__fail(p->err, MRC_ERR_RANGE, "room for %zu values, the pulse has %zu", n, p->n);
  if (a == NULL) return mrc__fail(p->err, MRC_ERR_NULL, "a is NULL");
  memcpy(a, p->a[axis], n * sizeof(double));
  return mrc__fail(p->err, MRC_OK, NULL);
}

int mrc_pulse_filter(mrc_pulse *p, double cfc) {
  int rc, c;
  if (p == NULL) return MRC_ERR_NULL;
  if ((rc = mrc__pulse_ready(p)) != MRC_OK) return rc;
  if (p->dense) return mrc__fail(p->err, MRC_ERR_STATE, "a pulse recorded from a crash run is not filtered");
  if ((rc = mrc__cfc_check(p->t, p->n, cfc, p->err)) != MRC_OK) return rc;
  for (c = 0; c < 3; c++) {
    size_t i;
    for (i = 0; p->has[c] && i < p->n; i++)
      if (fabs(p->a[c][i]) > MRC__CFC_MAX_VALUE)
        return mrc__fail(p->err, MRC_ERR_VALUE, "channel %d: |a[%zu]| = %g is too large to filter (limit %g)", c,
                         i, fabs(p->a[c][i]), MRC__CFC_MAX_VALUE);
  }
  for (c = 0; c < 3; c++) {
    if (!p->has[c]) continue;
    mrc__cfc_apply(p->t, p->a[c], p->n, cfc, p->a[c]);
    pulse_integrate_channel(p, c);
  }
  pulse_integrate_x(p);
  return mrc__fail(p->err, MRC_OK, NULL);
}

/* ---- roots --------------------------------------------------------------------------------- */

int mrc__root(double (*f)(const mrc_pulse *, double, const void *), const mrc_pulse *p, const void *ctx,
              double lo, double hi, double flo, double *root) {
  /* Illinois regula falsi, bracketed: f(lo) < 0 <= f(hi) (flo given); converges superlinearly
   * on the smooth pieces it is used on and never leaves the bracket. */
  double fhi = f(p, hi, ctx);
  int side = 0, it;
  for (it = 0; it < 200 && hi - lo > 4.0 * DBL_EPSILON * fabs(hi); it++) {
    double m = (flo * hi - fhi * lo) / (flo - fhi), fm;
    if (!(m > lo && m < hi)) m = 0.5 * (lo + hi);
    fm = f(p, m, ctx);
    if (fm >= 0.0) {
      hi = m;
      fhi = fm;
      if (side == -1) flo *= 0.5;
      side = -1;
    } else {
      lo = m;
      flo = fm;
      if (side == 1) fhi *= 0.5;
      side = 1;
    }
    if (fm == 0.0) break;
  }
  *root = hi;
  return MRC_OK;
}

/* ---- segments of a pulse recorded from a run: the quintic Hermite of its knots ------------- */

void mrc__pulse_quintic(double h, double s0, double w0, double a0, double s1, double w1, double a1, double *c) {
  const double D = s1 - (s0 + w0 * h + 0.5 * a0 * h * h), D1 = (w1 - (w0 + a0 * h)) * h, D2 = (a1 - a0) * h * h;
  const double h3 = h * h * h;
  c[0] = s0;
  c[1] = w0;
  c[2] = 0.5 * a0;
  c[3] = (10.0 * D - 4.0 * D1 + 0.5 * D2) / h3;
  c[4] = (-15.0 * D + 7.0 * D1 - D2) / (h3 * h);
  c[5] = (6.0 * D - 3.0 * D1 + 0.5 * D2) / (h3 * h * h);
}

/* Coefficients of S(t_k + u) = sum c[i] u^i on segment k from (S, W, a) at both ends: the quintic
 * Hermite where its rounding is small, else a better conditioned one. The quintic's a carries the
 * rounding of S (eps |S|, about 1e-18 m in a crash) times about 120/h^2, which over a segment of a
 * few ns is larger than a itself; the cubic Hermite of W through (W, a) carries that of W times
 * about 6/h; a linear a carries none. The quintic is kept where its rounding stays below 1e-9 of
 * the pulse's largest |a| or below the cubic's own error, the cubic where its rounding stays below
 * 1e-9 of the largest |a|, and a linear a on the rest (segments of nanoseconds, where its error
 * h^2 |a''|/8 is negligible). */
static void pulse_dense_coefs(const mrc_pulse *p, size_t k, double *c) {
  const double h = p->t[k + 1] - p->t[k], eps = DBL_EPSILON, lim = 1e-9 * p->ascale;
  const double s0 = p->s[k], w0 = p->w[MRC_AXIS_X][k], a0 = p->a[MRC_AXIS_X][k];
  const double s1 = p->s[k + 1], w1 = p->w[MRC_AXIS_X][k + 1], a1 = p->a[MRC_AXIS_X][k + 1];
  mrc__pulse_quintic(h, s0, w0, a0, s1, w1, a1, c);
  {
    /* the quintic where its rounding is below 1e-9 of the largest |a| or below the error the
     * cubic would make instead (about h^3 |a'''| / 72, a''' = 120 c5 from the quintic itself) */
    const double cubic_err = (5.0 / 3.0) * fabs(c[5]) * h * h * h;
    if (120.0 * eps * (fabs(s0) + fabs(s1)) <= (lim > cubic_err ? lim : cubic_err) * h * h) return;
  }
  c[0] = s0;
  c[1] = w0;
  c[2] = 0.5 * a0;
  c[5] = 0.0;
  if (6.0 * eps * (fabs(w0) + fabs(w1)) <= lim * h) {
    /* W(u) = w0 + a0 u + q2 u^2 + q3 u^3 through W and a at both ends; S its integral from s0 */
    const double D = w1 - (w0 + a0 * h), Da = (a1 - a0) * h;
    c[3] = (3.0 * D - Da) / (3.0 * h * h);
    c[4] = (Da - 2.0 * D) / (4.0 * h * h * h);
    return;
  }
  c[3] = (a1 - a0) / (6.0 * h); /* a linear between the knots */
  c[4] = 0.0;
}

void mrc__pulse_quintic_eval(const double *c, double u, double *a, double *w, double *s) {
  if (s != NULL) *s = c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))));
  if (w != NULL) *w = c[1] + u * (2.0 * c[2] + u * (3.0 * c[3] + u * (4.0 * c[4] + u * 5.0 * c[5])));
  if (a != NULL) *a = 2.0 * c[2] + u * (6.0 * c[3] + u * (12.0 * c[4] + u * 20.0 * c[5]));
}

static void pulse_dense_eval(const mrc_pulse *p, size_t k, double t, double *a, double *w, double *s) {
  double c[6];
  pulse_dense_coefs(p, k, c);
  mrc__pulse_quintic_eval(c, t - p->t[k], a, w, s);
}

static double pulse_dense_a(const mrc_pulse *p, double t, const void *ctx) {
  double a;
  const size_t k = *(const size_t *)ctx;
  pulse_dense_eval(p, k, t, &a, NULL, NULL);
  return a;
}

static double pulse_dense_a_neg(const mrc_pulse *p, double t, const void *ctx) { return -pulse_dense_a(p, t, ctx); }

/* The zero of a inside (lo, hi) of segment k, where a changes sign between them. */
static double pulse_dense_a_zero(const mrc_pulse *p, size_t k, double lo, double hi, double alo) {
  double z;
  if (alo < 0.0)
    mrc__root(pulse_dense_a, p, &k, lo, hi, alo, &z);
  else
    mrc__root(pulse_dense_a_neg, p, &k, lo, hi, -alo, &z);
  return z;
}

/* int |a| over [ta, tb] within segment k: |W(b) - W(a)| between the sign changes of a, which are
 * looked for on MRC__DENSE_SUB sub-pieces of the segment. */
static double pulse_dense_abs_integral(const mrc_pulse *p, size_t k, double ta, double tb) {
  const double h = (p->t[k + 1] - p->t[k]) / MRC__DENSE_SUB;
  double total = 0.0, l = ta, al, wl;
  if (!(tb > ta)) return 0.0;
  pulse_dense_eval(p, k, l, &al, &wl, NULL);
  while (l < tb) {
    double r = p->t[k] + h * (floor((l - p->t[k]) / h) + 1.0), ar, wr;
    if (!(r > l)) r = l + h;
    if (!(r > l) || r > tb) r = tb; /* sub-pieces below the resolution of t: the rest at once */
    pulse_dense_eval(p, k, r, &ar, &wr, NULL);
    if ((al < 0.0 && ar > 0.0) || (al > 0.0 && ar < 0.0)) {
      double wz;
      const double z = pulse_dense_a_zero(p, k, l, r, al);
      pulse_dense_eval(p, k, z, NULL, &wz, NULL);
      total += fabs(wz - wl) + fabs(wr - wz);
    } else {
      total += fabs(wr - wl);
    }
    l = r;
    al = ar;
    wl = wr;
  }
  return total;
}

/* The minimum of W: at a knot, or where a rises through 0 inside a sub-piece. */
static void pulse_dense_w_min(const mrc_pulse *p, double *wmin, double *tmin) {
  size_t k;
  int j;
  double best = p->w[MRC_AXIS_X][0], tb = p->t[0];
  for (k = 0; k + 1 < p->n; k++) {
    const double h = (p->t[k + 1] - p->t[k]) / MRC__DENSE_SUB;
    double l = p->t[k], al = p->a[MRC_AXIS_X][k];
    for (j = 1; j <= MRC__DENSE_SUB; j++) {
      const double r = j == MRC__DENSE_SUB ? p->t[k + 1] : p->t[k] + j * h;
      double ar, wz;
      pulse_dense_eval(p, k, r, &ar, NULL, NULL);
      if (al < 0.0 && ar > 0.0) {
        const double z = pulse_dense_a_zero(p, k, l, r, al);
        pulse_dense_eval(p, k, z, NULL, &wz, NULL);
        if (wz < best) {
          best = wz;
          tb = z;
        }
      }
      l = r;
      al = ar;
    }
    if (p->w[MRC_AXIS_X][k + 1] < best) {
      best = p->w[MRC_AXIS_X][k + 1];
      tb = p->t[k + 1];
    }
  }
  *wmin = best;
  *tmin = tb;
}

typedef struct pulse_amin_ctx {
  const mrc_pulse *p;
  size_t k;
} pulse_amin_ctx;

static int pulse_neg_a_scalar(double t, double *value, void *user) {
  const pulse_amin_ctx *c = (const pulse_amin_ctx *)user;
  double a;
  pulse_dense_eval(c->p, c->k, t, &a, NULL, NULL);
  *value = -a;
  return 0;
}

/* The minimum of a: the smallest value on the sub-piece grid, refined by Brent's method on the two
 * sub-pieces around it. */
static void pulse_dense_a_min(const mrc_pulse *p, double *amin, double *tmin) {
  size_t k, kb = 0;
  int j, jb = 0;
  double best = p->a[MRC_AXIS_X][0];
  for (k = 0; k + 1 < p->n; k++)
    for (j = 1; j <= MRC__DENSE_SUB; j++) {
      const double h = (p->t[k + 1] - p->t[k]) / MRC__DENSE_SUB;
      double a;
      pulse_dense_eval(p, k, j == MRC__DENSE_SUB ? p->t[k + 1] : p->t[k] + j * h, &a, NULL, NULL);
      if (a < best) {
        best = a;
        kb = k;
        jb = j;
      }
    }
  *amin = best;
  *tmin = jb == 0 ? p->t[0] : p->t[kb] + jb * (p->t[kb + 1] - p->t[kb]) / MRC__DENSE_SUB;
  if (jb == MRC__DENSE_SUB) *tmin = p->t[kb + 1];
  if (p->n >= 2) {
    /* the bracket: one sub-piece either side, kept inside the segment (a is smooth only there) */
    const double h = (p->t[kb + 1] - p->t[kb]) / MRC__DENSE_SUB;
    const double lo = *tmin - h > p->t[kb] ? *tmin - h : p->t[kb];
    const double hi = *tmin + h < p->t[kb + 1] ? *tmin + h : p->t[kb + 1];
    pulse_amin_ctx c;
    double tm, gm;
    c.p = p;
    c.k = kb;
    if (hi > lo && mrc_maximize(pulse_neg_a_scalar, &c, lo, hi, *tmin, 1e-9 * (hi - lo), &tm, &gm) == MRC_OK &&
        -gm < *amin) {
      *amin = -gm;
      *tmin = tm;
    }
  }
}

/* ---- evaluation, either representation ----------------------------------------------------- */

size_t mrc__pulse_segment(const mrc_pulse *p, double t) {
  size_t lo = 0, hi = p->n - 1; /* t[lo] <= t < t[hi] after the search, clamped at the ends */
  if (t <= p->t[0]) return 0;
  if (t >= p->t[p->n - 1]) return p->n - 2;
  while (hi - lo > 1) {
    const size_t mid = lo + (hi - lo) / 2;
    if (p->t[mid] <= t)
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

void mrc__pulse_eval(const mrc_pulse *p, int c, double t, double *a, double *w, double *s) {
  const size_t k = mrc__pulse_segment(p, t);
  if (p->dense) {
    pulse_dense_eval(p, k, t, a, w, s);
    return;
  }
  {
  const double h = p->t[k + 1] - p->t[k], u = t - p->t[k];
  const double a0 = p->a[c][k], da = p->a[c][k + 1] - a0, w0 = p->w[c][k];
  if (a != NULL) *a = a0 + da * (u / h);
  if (w != NULL) *w = w0 + u * (a0 + 0.5 * da * (u / h));
  if (s != NULL) *s = p->s[k] + u * (w0 + u * (0.5 * a0 + da * (u / h) / 6.0));
  }
}

double mrc__pulse_abs_integral(const mrc_pulse *p, double t) {
  const size_t k = mrc__pulse_segment(p, t);
  if (p->dense) return p->abs_int[k] + pulse_dense_abs_integral(p, k, p->t[k], t);
  {
  const double h = p->t[k + 1] - p->t[k], u = t - p->t[k];
  const double a0 = p->a[MRC_AXIS_X][k], au = a0 + (p->a[MRC_AXIS_X][k + 1] - a0) * (u / h);
  return p->abs_int[k] + abs_linear_integral(a0, au, u);
  }
}

/* ---- extrema over the record --------------------------------------------------------------- */

/* The minimum of W: at a sample, or inside a segment where a changes sign from negative to
 * positive (W is quadratic there, its vertex in closed form); on a recorded pulse, at a knot or
 * where a rises through 0 inside a sub-piece. */
void mrc__pulse_w_min(const mrc_pulse *p, double *wmin, double *tmin) {
  const double *t = p->t, *a = p->a[MRC_AXIS_X], *w = p->w[MRC_AXIS_X];
  size_t k;
  double best = w[0], tb = t[0];
  if (p->dense) {
    pulse_dense_w_min(p, wmin, tmin);
    return;
  }
  for (k = 0; k + 1 < p->n; k++) {
    if (w[k + 1] < best) {
      best = w[k + 1];
      tb = t[k + 1];
    }
    if (a[k] < 0.0 && a[k + 1] > 0.0) {
      const double h = t[k + 1] - t[k], u = h * a[k] / (a[k] - a[k + 1]);
      const double wv = w[k] + 0.5 * a[k] * u;
      if (wv < best) {
        best = wv;
        tb = t[k] + u;
      }
    }
  }
  *wmin = best;
  *tmin = tb;
}

/* The minimum of a_x: at a sample (the interpolant's extrema are there), or on a recorded pulse
 * located inside the segment that holds it. */
void mrc__pulse_a_min(const mrc_pulse *p, double *amin, double *tmin) {
  const double *a = p->a[MRC_AXIS_X];
  size_t k, kb = 0;
  if (p->dense) {
    pulse_dense_a_min(p, amin, tmin);
    return;
  }
  for (k = 1; k < p->n; k++)
    if (a[k] < a[kb]) kb = k;
  *amin = a[kb];
  *tmin = p->t[kb];
}

/* ---- a recorded pulse ---------------------------------------------------------------------- */

int mrc__pulse_set_recorded(mrc_pulse *p, size_t n) {
  size_t k;
  if (n < 2) {
    p->n = 0;
    return mrc__fail(p->err, MRC_ERR_RANGE, "the run gave %zu knots, a pulse needs 2", n);
  }
  p->n = n;
  p->dense = 1;
  p->ascale = 0.0;
  for (k = 0; k < n; k++)
    if (fabs(p->a[MRC_AXIS_X][k]) > p->ascale) p->ascale = fabs(p->a[MRC_AXIS_X][k]);
  p->has[MRC_AXIS_X] = 1;
  p->has[MRC_AXIS_Y] = p->has[MRC_AXIS_Z] = 0;
  p->abs_int[0] = 0.0;
  for (k = 0; k + 1 < p->n; k++)
    p->abs_int[k + 1] = p->abs_int[k] + pulse_dense_abs_integral(p, k, p->t[k], p->t[k + 1]);
  return mrc__fail(p->err, MRC_OK, NULL);
}
