/* severity.c -- the standard severity metrics of a vehicle pulse (ASI, THIV and PHD of EN 1317-1,
 * the OLC of Euro NCAP, HIC, delta-v, peak deceleration, dynamic crush, rebound). Every metric is a
 * property of the pulse as one continuous function of time (pulse.c: the piecewise-linear
 * interpolant of samples, or the quintic Hermite of a crash run's knots), read through its exact
 * velocity change W(t) = int a and displacement change S(t) = int W: moving averages are
 * differences of W, and extrema and crossings are located on that function itself rather than
 * read off the samples. So the metrics of a sampled signal converge to the signal's own at the
 * interpolation's rate, O(h^2), and a pulse that is piecewise linear (a constant deceleration, a
 * square pulse) gives the closed forms to rounding. Nothing here depends on where the pulse came
 * from: a run's pulse is recorded by severity_run.c, the CFC filter of SAE J211-1 that measured
 * pulses need first is in cfc.c. */
#include "severity_impl.h"

/* A metric's value that overflowed (a finite pulse whose mean acceleration^2.5 exceeds the range). */
static int check_result(mrc_pulse *p, double value, const char *what) {
  if (!mrc__finite(value)) return mrc__fail(p->err, MRC_ERR_NONFINITE, "%s overflows (%g)", what, value);
  return MRC_OK;
}

/* ---- displacement-based metrics: THIV, PHD, OLC, crush --------------------------------------- */

/* Relative displacement of a free body that keeps v0, minus a target: -S(t) - target. */
static double free_travel(const mrc_pulse *p, double t, const void *ctx) {
  double s;
  mrc__pulse_eval(p, MRC_AXIS_X, t, NULL, NULL, &s);
  return -s - *(const double *)ctx;
}

/* First time the free body has travelled `target` (m) relative to the vehicle; MRC_ERR_NOT_ATTAINED
 * with the distance it does travel otherwise. */
static int first_travel(mrc_pulse *p, double target, const char *what, double *time) {
  size_t k;
  if (-p->s[0] >= target) {
    *time = p->t[0];
    return MRC_OK;
  }
  for (k = 1; k < p->n; k++)
    if (-p->s[k] >= target)
      return mrc__root(free_travel, p, &target, p->t[k - 1], p->t[k], -p->s[k - 1] - target, time);
  {
    double most = -p->s[0];
    for (k = 1; k < p->n; k++) most = -p->s[k] > most ? -p->s[k] : most;
    return mrc__fail(p->err, MRC_ERR_NOT_ATTAINED,
                     "%s: a free body travels at most %.6g m relative to the vehicle by t = %.6g s, not %.6g m", what,
                     most, p->t[p->n - 1], target);
  }
}

#define MRC__THIV_TRAVEL 0.6  /* m, EN 1317-1 (longitudinal head box) */
#define MRC__OLC_FREE 0.065   /* m, Euro NCAP OLC free flight */
#define MRC__OLC_TOTAL 0.300  /* m, Euro NCAP OLC end of the restrained phase */
#define MRC__ASI_WINDOW 0.050 /* s, EN 1317-1 */
#define MRC__PHD_WINDOW 0.010 /* s, EN 1317-1 */

/* The largest moving average of a window (below with ASI; PHD uses it too). */
static void window_max(const mrc_pulse *p, double T, double lo, int asi, double *best, double *tbest);

int mrc_pulse_thiv(mrc_pulse *p, double *thiv_kmh, double *time) {
  double ts, w;
  int rc;
  if (p == NULL) return MRC_ERR_NULL;
  if ((rc = mrc__pulse_ready(p)) != MRC_OK) return rc;
  if ((rc = first_travel(p, MRC__THIV_TRAVEL, "THIV", &ts)) != MRC_OK) return rc;
  mrc__pulse_eval(p, MRC_AXIS_X, ts, NULL, &w, NULL);
  if (thiv_kmh != NULL) *thiv_kmh = -w * 3.6;
  if (time != NULL) *time = ts;
  return mrc__fail(p->err, MRC_OK, NULL);
}

int mrc_pulse_phd(mrc_pulse *p, double *phd_g, double *time) {
  double ts, best, tbest;
  int rc;
  if (p == NULL) return MRC_ERR_NULL;
  if ((rc = mrc__pulse_ready(p)) != MRC_OK) return rc;
  if ((rc = first_travel(p, MRC__THIV_TRAVEL, "PHD (head impact for THIV)", &ts)) != MRC_OK) return rc;
  if (p->t[p->n - 1] - ts < MRC__PHD_WINDOW)
    return mrc__fail(p->err, MRC_ERR_RANGE, "PHD: the record ends %.6g s after the head impact at %.6g s, the 10 ms "
                     "window does not fit", p->t[p->n - 1] - ts, ts);
  window_max(p, MRC__PHD_WINDOW, ts, 0, &best, &tbest);
  if ((rc = check_result(p, best, "PHD")) != MRC_OK) return rc;
  if (phd_g != NULL) *phd_g = sqrt(best) / MRC_G;
  if (time != NULL) *time = tbest;
  return mrc__fail(p->err, MRC_OK, NULL);
}

/* The OLC condition at t2 given t1: the relative displacement gained after t1, at t2, by an
 * occupant slowing uniformly from v0 at t1 to v(t2) at t2, minus the 235 mm it must gain; the v0
 * terms cancel, leaving W(t2) (t2 - t1)/2 - (S(t2) - S(t1)) - 0.235 m. It is -0.235 m at t1 and
 * rises while the vehicle slows. */
typedef struct olc_ctx {
  double t1, s1;
} olc_ctx;

static double olc_condition(const mrc_pulse *p, double t2, const void *ctx) {
  const olc_ctx *o = (const olc_ctx *)ctx;
  double w, s;
  mrc__pulse_eval(p, MRC_AXIS_X, t2, NULL, &w, &s);
  return 0.5 * w * (t2 - o->t1) - (s - o->s1) - (MRC__OLC_TOTAL - MRC__OLC_FREE);
}

int mrc_pulse_olc(mrc_pulse *p, double *olc_g, double *t1, double *t2) {
  olc_ctx o;
  double lo, tb, w;
  size_t k;
  int rc;
  if (p == NULL) return MRC_ERR_NULL;
  if ((rc = mrc__pulse_ready(p)) != MRC_OK) return rc;
  if ((rc = first_travel(p, MRC__OLC_FREE, "OLC (65 mm free flight)", &o.t1)) != MRC_OK) return rc;
  mrc__pulse_eval(p, MRC_AXIS_X, o.t1, NULL, NULL, &o.s1);
  for (k = mrc__pulse_segment(p, o.t1) + 1; k < p->n; k++)
    if (olc_condition(p, p->t[k], &o) >= 0.0) break;
  if (k == p->n)
    return mrc__fail(p->err, MRC_ERR_NOT_ATTAINED, "OLC: after the free flight ends at t1 = %.6g s, no uniform "
                     "deceleration brings the occupant to the vehicle's speed at 300 mm within the record (t <= %.6g s)",
                     o.t1, p->t[p->n - 1]);
  lo = p->t[k - 1] > o.t1 ? p->t[k - 1] : o.t1;
  mrc__root(olc_condition, p, &o, lo, p->t[k], olc_condition(p, lo, &o), &tb);
  mrc__pulse_eval(p, MRC_AXIS_X, tb, NULL, &w, NULL);
  if (olc_g != NULL) *olc_g = -w / (tb - o.t1) / MRC_G;
  if (t1 != NULL) *t1 = o.t1;
  if (t2 != NULL) *t2 = tb;
  return mrc__fail(p->err, MRC_OK, NULL);
}

/* ---- moving-average metrics: ASI, PHD ------------------------------------------------------- */

/* f(s) = sum over channels of weight_c * (mean of a_c over [s, s + T])^2 and its derivative in s;
 * with asi = 0 the longitudinal channel alone with weight 1. */
typedef struct window_ctx {
  const mrc_pulse *p;
  double T, weight[3];
} window_ctx;

static void window_value(const window_ctx *c, double s, double *f, double *df) {
  int ch;
  *f = 0.0;
  *df = 0.0;
  for (ch = 0; ch < 3; ch++) {
    double a0, w0, a1, w1, m;
    if (c->weight[ch] == 0.0) continue;
    mrc__pulse_eval(c->p, ch, s, &a0, &w0, NULL);
    mrc__pulse_eval(c->p, ch, s + c->T, &a1, &w1, NULL);
    m = (w1 - w0) / c->T;
    *f += c->weight[ch] * m * m;
    *df += 2.0 * c->weight[ch] * m * (a1 - a0) / c->T;
  }
}

static int window_scalar(double s, double *value, void *user) {
  double df;
  window_value((const window_ctx *)user, s, value, &df);
  return 0;
}

/* The next breakpoint of f after s: a sample time at s or s + T, whichever comes first, capped. */
static double window_next(const mrc_pulse *p, double T, double s, double hi) {
  size_t k0 = mrc__pulse_segment(p, s), k1 = mrc__pulse_segment(p, s + T);
  double n0 = p->t[k0 + 1], n1 = p->t[k1 + 1] - T, nx;
  if (!(n0 > s)) n0 = hi;
  if (!(n1 > s)) n1 = k1 + 2 < p->n ? p->t[k1 + 2] - T : hi;
  nx = n0 < n1 ? n0 : n1;
  return nx < hi ? nx : hi;
}

/* Max over s in [lo, t_end - T] of the squared T-window mean of a_x (asi = 0), or of the ASI's
 * weighted sum of squares over the channels set (asi = 1); *tbest = the window's start. */
static void window_max(const mrc_pulse *p, double T, double lo, int asi, double *best, double *tbest) {
  window_ctx c;
  const double hi = p->t[p->n - 1] - T;
  double s = lo, f, df;
  c.p = p;
  c.T = T;
  c.weight[MRC_AXIS_X] = asi ? 1.0 / (12.0 * MRC_G * 12.0 * MRC_G) : 1.0;
  c.weight[MRC_AXIS_Y] = asi && p->has[MRC_AXIS_Y] ? 1.0 / (9.0 * MRC_G * 9.0 * MRC_G) : 0.0;
  c.weight[MRC_AXIS_Z] = asi && p->has[MRC_AXIS_Z] ? 1.0 / (10.0 * MRC_G * 10.0 * MRC_G) : 0.0;
  window_value(&c, s, &f, &df);
  *best = f;
  *tbest = s;
  /* f is a polynomial between breakpoints: its maximum is at a breakpoint, or inside a piece whose
   * slope goes from rising to falling, where Brent's method finds it to rounding. */
  while (s < hi) {
    const double e = window_next(p, T, s, hi);
    double fe, dfe;
    if (!(e > s)) break; /* the grid below rounding: nothing left to resolve */
    window_value(&c, e, &fe, &dfe);
    if (df > 0.0 && dfe < 0.0) {
      double tm, fm;
      if (mrc_maximize(window_scalar, &c, s, e, 0.5 * (s + e), 1e-9 * (e - s), &tm, &fm) == MRC_OK && fm > *best) {
        *best = fm;
        *tbest = tm;
      }
    }
    if (fe > *best) {
      *best = fe;
      *tbest = e;
    }
    s = e;
    df = dfe;
  }
}

int mrc_pulse_asi(mrc_pulse *p, double *asi, double *time) {
  double best, tbest;
  int rc;
  if (p == NULL) return MRC_ERR_NULL;
  if ((rc = mrc__pulse_ready(p)) != MRC_OK) return rc;
  if (p->t[p->n - 1] - p->t[0] < MRC__ASI_WINDOW)
    return mrc__fail(p->err, MRC_ERR_RANGE, "ASI: the record is %.6g s long, shorter than the 50 ms window",
                     p->t[p->n - 1] - p->t[0]);
  window_max(p, MRC__ASI_WINDOW, p->t[0], 1, &best, &tbest);
  if ((rc = check_result(p, best, "ASI")) != MRC_OK) return rc;
  if (asi != NULL) *asi = sqrt(best);
  if (time != NULL) *time = tbest;
  return mrc__fail(p->err, MRC_OK, NULL);
}

/* ---- HIC ------------------------------------------------------------------------------------ */

static double hic_of(double dt, double di) {
  const double mean = di / dt / MRC_G;
  return dt > 0.0 && mean > 0.0 ? dt * mean * mean * sqrt(mean) : 0.0;
}

typedef struct hic_best {
  double value, t1, t2;
} hic_best;

static void hic_try(hic_best *b, double t1, double t2, double di) {
  const double h = hic_of(t2 - t1, di);
  if (h > b->value) {
    b->value = h;
    b->t1 = t1;
    b->t2 = t2;
  }
}

/* Every window of sample i: those between samples that start at it, then the full-length windows
 * that start or end at it (the other end interpolated). */
static void hic_sample(const mrc_pulse *p, size_t i, double window, hic_best *b) {
  const double *t = p->t, *I = p->abs_int;
  const size_t n = p->n;
  size_t j;
  for (j = i + 1; j < n && t[j] - t[i] <= window; j++) hic_try(b, t[i], t[j], I[j] - I[i]);
  if (t[i] + window <= t[n - 1]) hic_try(b, t[i], t[i] + window, mrc__pulse_abs_integral(p, t[i] + window) - I[i]);
  if (t[i] - window >= t[0]) hic_try(b, t[i] - window, t[i], I[i] - mrc__pulse_abs_integral(p, t[i] - window));
}

/* Maxima of |a| over consecutive chunks of the record `window` long, into work[]; the number of
 * chunks, or 0 when pruning cannot be used (a sample step longer than the window, or more chunks
 * than samples). Every window of sample i then lies in chunks c(i) - 2 ... c(i) + 2, so
 * window * (max of those / g)^2.5 bounds its HIC. */
static size_t hic_chunks(const mrc_pulse *p, double window, double *work) {
  const double *t = p->t, *a = p->a[MRC_AXIS_X];
  const double span = t[p->n - 1] - t[0];
  size_t i, nc;
  if (span / window >= (double)p->n) return 0;
  nc = (size_t)(span / window) + 1;
  for (i = 0; i < nc; i++) work[i] = 0.0;
  for (i = 0; i < p->n; i++) {
    const size_t c = (size_t)((t[i] - t[0]) / window);
    if (i > 0 && t[i] - t[i - 1] >= window) return 0;
    if (c < nc && fabs(a[i]) > work[c]) work[c] = fabs(a[i]);
  }
  return nc;
}

int mrc_pulse_hic(mrc_pulse *p, double window, double *hic, double *t1, double *t2) {
  hic_best b;
  size_t i, nc, peak = 0;
  int rc;
  if (p == NULL) return MRC_ERR_NULL;
  if ((rc = mrc__pulse_ready(p)) != MRC_OK) return rc;
  if (!mrc__finite(window) || !(window > 0.0))
    return mrc__fail(p->err, MRC_ERR_VALUE, "HIC window = %g s must be finite and > 0", window);
  b.value = 0.0;
  b.t1 = p->t[0];
  b.t2 = p->t[1];
  nc = hic_chunks(p, window, p->work);
  /* The windows around the peak |a| first, so that the bound prunes the rest of the record:
   * a crash pulse's HIC is then the work of a few windows' length, not of the whole record. */
  for (i = 1; i < p->n; i++)
    if (fabs(p->a[MRC_AXIS_X][i]) > fabs(p->a[MRC_AXIS_X][peak])) peak = i;
  for (i = peak; i < p->n && p->t[i] - p->t[peak] <= window; i++) hic_sample(p, i, window, &b);
  for (i = peak; i-- > 0 && p->t[peak] - p->t[i] <= window;) hic_sample(p, i, window, &b);
  for (i = 0; i < p->n; i++) {
    if (nc > 0) {
      const size_t c0 = (size_t)((p->t[i] - p->t[0]) / window), c = c0 < nc ? c0 : nc - 1;
      const size_t lo = c >= 2 ? c - 2 : 0, hi = c + 2 < nc ? c + 2 : nc - 1;
      double m = 0.0, bound;
      size_t k;
      for (k = lo; k <= hi; k++) m = p->work[k] > m ? p->work[k] : m;
      bound = hic_of(window, window * m);
      if (bound <= b.value) continue;
    }
    hic_sample(p, i, window, &b);
  }
  if ((rc = check_result(p, b.value, "HIC")) != MRC_OK) return rc;
  if (hic != NULL) *hic = b.value;
  if (t1 != NULL) *t1 = b.t1;
  if (t2 != NULL) *t2 = b.t2;
  return mrc__fail(p->err, MRC_OK, NULL);
}

/* ---- velocity metrics: delta-v, peak deceleration, crush, rebound ---------------------------- */

/* The minimum of v = v0 + W over the record, located on the pulse (pulse.c). */
static void velocity_min(const mrc_pulse *p, double *vmin, double *tmin) {
  double wmin;
  mrc__pulse_w_min(p, &wmin, tmin);
  *vmin = p->v0 + wmin;
}

int mrc_pulse_delta_v(mrc_pulse *p, double *delta_v, double *time) {
  double vmin, tmin;
  int rc;
  if (p == NULL) return MRC_ERR_NULL;
  if ((rc = mrc__pulse_ready(p)) != MRC_OK) return rc;
  velocity_min(p, &vmin, &tmin);
  if (delta_v != NULL) *delta_v = p->v0 - vmin;
  if (time != NULL) *time = tmin;
  return mrc__fail(p->err, MRC_OK, NULL);
}

int mrc_pulse_rebound(mrc_pulse *p, double *rebound, double *time) {
  double vmin, tmin;
  int rc;
  if (p == NULL) return MRC_ERR_NULL;
  if ((rc = mrc__pulse_ready(p)) != MRC_OK) return rc;
  velocity_min(p, &vmin, &tmin);
  if (rebound != NULL) *rebound = vmin < 0.0 ? -vmin : 0.0;
  if (time != NULL) *time = tmin;
  return mrc__fail(p->err, MRC_OK, NULL);
}

int mrc_pulse_max_decel(mrc_pulse *p, double *decel_g, double *time) {
  double amin, tmin;
  int rc;
  if (p == NULL) return MRC_ERR_NULL;
  if ((rc = mrc__pulse_ready(p)) != MRC_OK) return rc;
  mrc__pulse_a_min(p, &amin, &tmin);
  if (decel_g != NULL) *decel_g = -amin / MRC_G;
  if (time != NULL) *time = tmin;
  return mrc__fail(p->err, MRC_OK, NULL);
}

/* v(t) - eps: the vehicle counts as stopped within eps = 1e-9 v0 of rest, the rounding of W summed
 * over a long record, so that a pulse that ends exactly at rest is recognised as having stopped. */
static double velocity_above(const mrc_pulse *p, double t, const void *ctx) {
  double w;
  mrc__pulse_eval(p, MRC_AXIS_X, t, NULL, &w, NULL);
  return -(p->v0 + w - *(const double *)ctx); /* rising through 0 as v falls through eps */
}

int mrc_pulse_crush(mrc_pulse *p, double *crush, double *time) {
  const double *t, *w;
  double eps, best = -HUGE_VAL, tb = 0.0;
  size_t k;
  int rc, moving;
  if (p == NULL) return MRC_ERR_NULL;
  if ((rc = mrc__pulse_ready(p)) != MRC_OK) return rc;
  t = p->t;
  w = p->w[MRC_AXIS_X];
  eps = 1e-9 * p->v0;
  /* x is largest where v falls through rest (each such time is a candidate) or at the record's end */
  moving = p->v0 + w[0] > eps;
  for (k = 1; k < p->n; k++) {
    const int now = p->v0 + w[k] > eps;
    if (moving && !now) {
      double tz, s;
      mrc__root(velocity_above, p, &eps, t[k - 1], t[k], velocity_above(p, t[k - 1], &eps), &tz);
      mrc__pulse_eval(p, MRC_AXIS_X, tz, NULL, NULL, &s);
      if (p->v0 * (tz - t[0]) + s > best * (1.0 + 1e-12) + 1e-15) {
        best = p->v0 * (tz - t[0]) + s;
        tb = tz;
      }
    }
    moving = now;
  }
  {
    const double xe = p->v0 * (t[p->n - 1] - t[0]) + p->s[p->n - 1];
    if (moving && xe > best)
      return mrc__fail(p->err, MRC_ERR_NOT_ATTAINED, "crush: the vehicle still moves at v = %.6g m/s at the end of "
                       "the record (t = %.6g s, x = %.6g m)", p->v0 + w[p->n - 1], t[p->n - 1], xe);
    if (best == -HUGE_VAL) { /* at rest from the start */
      best = 0.0;
      tb = t[0];
    }
  }
  if (crush != NULL) *crush = best;
  if (time != NULL) *time = tb;
  return mrc__fail(p->err, MRC_OK, NULL);
}
