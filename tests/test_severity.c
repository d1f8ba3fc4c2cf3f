/* test_severity.c -- pulse metrics and the CFC filter against independent truth. Pulses that are
 * piecewise linear (a constant deceleration until rest, a square pulse) have closed forms worked
 * out in the comments and are met to rounding, because the library computes on the samples'
 * piecewise-linear interpolant exactly; a half-sine, which the samples only approximate, is
 * checked against its own closed-form integrals, solved and maximised here by bisection and
 * golden section to 1e-13, within the O(h^2) error of 10 kHz sampling. The filter is checked for
 * gain 1 at DC, -3 dB at 5/3 CFC for every class, strong attenuation above, no phase lag, and its
 * refusals. Every bad input gets its code and the pulse stays usable. */
#include "mrc_test.h"

#include <stdlib.h>
#include <string.h>

#define G MRC_G
#define PI 3.14159265358979323846

/* ---- sampled test pulses ------------------------------------------------------------------- */

typedef struct sampled {
  double *t, *a;
  size_t n;
} sampled;

static void sampled_free(sampled *s) {
  free(s->t);
  free(s->a);
}

/* -A on [t_on, t_off], 0 elsewhere, on [0, t_end] at step h, with samples at each edge and 1e-9 s
 * past it (so the interpolant's ramps are 1e-9 s long and the pulse is nearly exactly a step). */
static sampled square_pulse(double A, double t_on, double t_off, double t_end, double h) {
  sampled s;
  const size_t cap = (size_t)(t_end / h) + 8;
  const double edge = 1e-9;
  size_t i, n = 0;
  int on_done = t_on <= 0.0, off_done = 0;
  s.t = (double *)malloc(cap * sizeof(double));
  s.a = (double *)malloc(cap * sizeof(double));
  for (i = 0; (double)i * h <= t_end + 1e-12; i++) {
    const double t = (double)i * h;
    if (!on_done && t >= t_on - 2 * edge) {
      s.t[n] = t_on;
      s.a[n++] = 0.0;
      s.t[n] = t_on + edge;
      s.a[n++] = -A;
      on_done = 1;
    }
    if (!off_done && t >= t_off - 2 * edge) {
      s.t[n] = t_off;
      s.a[n++] = -A;
      s.t[n] = t_off + edge;
      s.a[n++] = 0.0;
      off_done = 1;
    }
    if (n > 0 && t <= s.t[n - 1] + 2 * edge) continue;
    s.t[n] = t;
    s.a[n++] = (t > t_on && t < t_off) || (t_on <= 0.0 && t == 0.0) ? -A : 0.0;
  }
  s.n = n;
  return s;
}

/* -A sin(pi t / D) on [0, D], 0 after, at step h up to t_end. */
static sampled half_sine(double A, double D, double t_end, double h) {
  sampled s;
  size_t i;
  s.n = (size_t)(t_end / h + 0.5) + 1;
  s.t = (double *)malloc(s.n * sizeof(double));
  s.a = (double *)malloc(s.n * sizeof(double));
  for (i = 0; i < s.n; i++) {
    s.t[i] = (double)i * h;
    s.a[i] = s.t[i] <= D ? -A * sin(PI * s.t[i] / D) : 0.0;
  }
  return s;
}

static mrc_pulse *pulse_of(const sampled *s, double v0) {
  mrc_pulse *p = NULL;
  assert_ok(mrc_pulse_create(&p, NULL));
  assert_ok(mrc_pulse_set(p, s->t, s->a, s->n, v0));
  return p;
}

/* ---- constant deceleration until rest --------------------------------------------------------- */

/* Vehicle at v0 slowing at A from t = 0 until rest at ts = v0/A: W = -A t, relative displacement of
 * a free body -S = A t^2/2, x = v0 t - A t^2/2 until ts.
 *   ASI   = A/(12 g) (any 50 ms window inside [0, ts]).
 *   THIV  : A t*^2/2 = 0.6 -> t* = sqrt(1.2/A), THIV = A t* (if t* < ts).
 *   PHD   = A/g (a 10 ms window after t* inside the pulse).
 *   OLC   : t1 = sqrt(0.13/A); the condition W(t2) tau/2 - (S(t2) - S(t1)) = 0.235 with
 *           tau = t2 - t1 reads A tau t1/2 = 0.235, so tau = 0.47/(A t1) and
 *           OLC = A t2/tau = A (1 + t1/tau) = A (1 + 0.13/0.47) = A 60/47 (if t2 < ts).
 *   crush = v0^2/(2A) at ts; delta-v = v0; max decel = A/g. */
static void test_constant_deceleration_moving(void **state) {
  const double A = 100.0, v0 = 20.0, ts = v0 / A;
  sampled s = square_pulse(A, 0.0, ts, 0.3, 1e-4);
  mrc_pulse *p = pulse_of(&s, v0);
  const double tstar = sqrt(1.2 / A), t1 = sqrt(0.13 / A), tau = 0.47 / (A * t1);
  double v, t, ta, tb;
  (void)state;
  assert_lt(t1 + tau, ts); /* the closed forms' condition */
  assert_ok(mrc_pulse_asi(p, &v, &t));
  assert_close(v, A / (12.0 * G), 1e-12, 0.0);
  assert_le(t + 0.05, ts + 1e-9);
  assert_ok(mrc_pulse_thiv(p, &v, &t));
  assert_close(t, tstar, 1e-10, 0.0);
  assert_close(v, A * tstar * 3.6, 1e-10, 0.0);
  assert_ok(mrc_pulse_phd(p, &v, &t));
  assert_close(v, A / G, 1e-12, 0.0);
  assert_ge(t, tstar - 1e-12);
  assert_ok(mrc_pulse_olc(p, &v, &ta, &tb));
  assert_close(ta, t1, 1e-10, 0.0);
  assert_close(tb, t1 + tau, 1e-10, 0.0);
  assert_close(v, A * 60.0 / 47.0 / G, 1e-10, 0.0);
  assert_ok(mrc_pulse_crush(p, &v, &t));
  assert_close(v, v0 * v0 / (2.0 * A), 1e-9, 0.0);
  assert_close(t, ts, 1e-8, 0.0);
  assert_ok(mrc_pulse_delta_v(p, &v, &t));
  assert_close(v, v0, 0.0, 1e-7); /* v0 and the overshoot of the edge ramp, A 1e-9 / 2 */
  assert_ok(mrc_pulse_max_decel(p, &v, &t));
  assert_close(v, A / G, 1e-15, 0.0);
  assert_ok(mrc_pulse_rebound(p, &v, &t));
  assert_le(v, 1e-7); /* the 1e-9 s edge ramp overshoots rest by A 1e-9 / 2 */
  mrc_pulse_free(p);
  sampled_free(&s);
}

/* The same law with the vehicle at rest before the head or the occupant arrives (v0 = 10 m/s,
 * ts = 0.1 s, x_s = v0^2/(2A) = 0.5 m):
 *   THIV  : after ts the free body gains v0 t - x_s, so t* = (0.6 + x_s)/v0 = 0.11 s, THIV = v0.
 *   OLC   : with v(t2) = 0 and x(t2) = x_s the condition is v0 tau/2 = x_s - x(t1) + 0.235, where
 *           x(t1) = v0 t1 - 0.065, and OLC = v0/tau. */
static void test_constant_deceleration_stopped(void **state) {
  const double A = 100.0, v0 = 10.0, ts = v0 / A, xs = v0 * v0 / (2.0 * A);
  sampled s = square_pulse(A, 0.0, ts, 0.3, 1e-4);
  mrc_pulse *p = pulse_of(&s, v0);
  const double t1 = sqrt(0.13 / A), x1 = v0 * t1 - 0.065, tau = 2.0 * (xs - x1 + 0.235) / v0;
  double v, t, ta, tb;
  (void)state;
  assert_gt(t1 + tau, ts);
  assert_ok(mrc_pulse_thiv(p, &v, &t));
  assert_close(t, (0.6 + xs) / v0, 1e-8, 0.0);
  assert_close(v, v0 * 3.6, 1e-8, 0.0);
  assert_ok(mrc_pulse_olc(p, &v, &ta, &tb));
  assert_close(ta, t1, 1e-10, 0.0);
  assert_close(tb, t1 + tau, 1e-8, 0.0);
  assert_close(v, v0 / tau / G, 1e-8, 0.0);
  /* PHD after t* = 0.11 s: the vehicle is at rest, so its deceleration is 0 */
  assert_ok(mrc_pulse_phd(p, &v, &t));
  assert_close(v, 0.0, 0.0, 1e-6);
  mrc_pulse_free(p);
  sampled_free(&s);
}

/* ---- HIC of square pulses ------------------------------------------------------------------ */

/* |a| = A on a pulse of length D: inside it every window's mean is A, outside windows only dilute
 * it (w (A D/w)^2.5 falls with w), so HIC_W = min(D, W) (A/g)^2.5, on a window of length min(D, W). */
static void check_square_hic(double A, double D, double W) {
  sampled s = square_pulse(A, 0.01, 0.01 + D, 0.1, 1e-4);
  mrc_pulse *p = pulse_of(&s, 30.0);
  const double L = D < W ? D : W;
  double hic, t1, t2;
  assert_ok(mrc_pulse_hic(p, W, &hic, &t1, &t2));
  assert_close(hic, L * pow(A / G, 2.5), 1e-6, 0.0);
  assert_close(t2 - t1, L, 1e-6, 0.0);
  assert_ge(t1, 0.01 - 1e-12);
  assert_le(t2, 0.01 + D + 2e-9);
  mrc_pulse_free(p);
  sampled_free(&s);
}

static void test_hic_square(void **state) {
  (void)state;
  check_square_hic(600.0, 0.010, 0.015);
  check_square_hic(600.0, 0.020, 0.015);
  check_square_hic(600.0, 0.020, 0.036);
  check_square_hic(400.0, 0.050, 0.036);
}

/* HIC searches its windows from the peak |a| outwards and skips the samples whose windows cannot
 * beat the best so far; on a pulse whose peak is a short spike and whose HIC36 is a long lower
 * bump it must still equal an exhaustive search over every pair of samples (the window, 360
 * steps, ends on samples, so the exhaustive pairs are all the windows the library considers). */
static void test_hic_pruning_exact(void **state) {
  const double h = 1e-4;
  const size_t n = 3001;
  double *t = (double *)malloc(n * sizeof(double)), *a = (double *)malloc(n * sizeof(double));
  double *I = (double *)malloc(n * sizeof(double)), best = 0.0, v;
  mrc_pulse *p = NULL;
  size_t i, j;
  (void)state;
  for (i = 0; i < n; i++) {
    const double ti = (double)i * h, u1 = (ti - 0.02) / 0.004, u2 = (ti - 0.1) / 0.05;
    t[i] = ti;
    a[i] = -(u1 > 0 && u1 < 1 ? 600.0 * sin(PI * u1) : 0.0) - (u2 > 0 && u2 < 1 ? 400.0 * sin(PI * u2) : 0.0) +
           20.0 * sin(2000.0 * ti); /* and a wiggle that changes the sign of a */
  }
  /* int |a| of the interpolant, segment by segment, split at a sign change */
  I[0] = 0.0;
  for (i = 1; i < n; i++) {
    const double x0 = a[i - 1], x1 = a[i];
    double seg;
    if (x0 * x1 >= 0.0)
      seg = 0.5 * fabs(x0 + x1) * h;
    else {
      const double z = h * fabs(x0) / (fabs(x0) + fabs(x1));
      seg = 0.5 * (fabs(x0) * z + fabs(x1) * (h - z));
    }
    I[i] = I[i - 1] + seg;
  }
  for (i = 0; i < n; i++)
    for (j = i + 1; j < n && j - i <= 360; j++) {
      const double w = t[j] - t[i], m = (I[j] - I[i]) / w / G, hv = w * m * m * sqrt(m);
      best = hv > best ? hv : best;
    }
  assert_ok(mrc_pulse_create(&p, NULL));
  assert_ok(mrc_pulse_set(p, t, a, n, 20.0));
  assert_ok(mrc_pulse_hic(p, 0.036, &v, NULL, NULL));
  assert_close(v, best, 1e-9, 0.0);
  assert_gt(v, 200.0); /* the long bump's, not the spike's (about 40) */
  mrc_pulse_free(p);
  free(t);
  free(a);
  free(I);
}

/* ---- the half-sine, against its closed-form integrals -------------------------------------- */

/* a = -A sin(pi t/D) on [0, D]: W(t) = -(A D/pi)(1 - cos(pi t/D)),
 * S(t) = -(A D/pi) (t - (D/pi) sin(pi t/D)); after D, a = 0 and W, S continue linearly. */
typedef struct hs {
  double A, D;
} hs;

static double hs_w(const hs *h, double t) {
  const double k = h->A * h->D / PI;
  return t <= h->D ? -k * (1.0 - cos(PI * t / h->D)) : -2.0 * k;
}

static double hs_s(const hs *h, double t) {
  const double k = h->A * h->D / PI;
  if (t <= h->D) return -k * (t - h->D / PI * sin(PI * t / h->D));
  return -k * h->D - 2.0 * k * (t - h->D);
}

static double hs_abs_int(const hs *h, double t1, double t2) { return -(hs_w(h, t2) - hs_w(h, t1)); }

/* Bisection of a function increasing through 0 on [lo, hi], to 1e-15 s. */
static double bisect(double (*f)(const hs *, double, double), const hs *h, double c, double lo, double hi) {
  while (hi - lo > 1e-15) {
    const double m = 0.5 * (lo + hi);
    if (f(h, m, c) >= 0.0)
      hi = m;
    else
      lo = m;
  }
  return 0.5 * (lo + hi);
}

static double travel_minus(const hs *h, double t, double target) { return -hs_s(h, t) - target; }

static double olc_f(const hs *h, double t2, double t1) {
  return 0.5 * hs_w(h, t2) * (t2 - t1) - (hs_s(h, t2) - hs_s(h, t1)) - 0.235;
}

/* Golden-section maximum of a unimodal g on [lo, hi]. */
static double golden(double (*g)(const hs *, double, double), const hs *h, double c, double lo, double hi,
                     double *arg) {
  const double r = 0.6180339887498949;
  double a = lo, b = hi, x1 = b - r * (b - a), x2 = a + r * (b - a), f1 = g(h, x1, c), f2 = g(h, x2, c);
  while (b - a > 1e-13) {
    if (f1 < f2) {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + r * (b - a);
      f2 = g(h, x2, c);
    } else {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - r * (b - a);
      f1 = g(h, x1, c);
    }
  }
  *arg = 0.5 * (a + b);
  return g(h, *arg, c);
}

static double window_mean(const hs *h, double s, double T) { return -(hs_w(h, s + T) - hs_w(h, s)) / T; }

/* the symmetric window of length w around D/2 is the best of its length (the pulse is symmetric
 * and unimodal), so HIC reduces to a maximum over w */
static double hic_of_length(const hs *h, double w, double unused) {
  const double m = hs_abs_int(h, 0.5 * (h->D - w), 0.5 * (h->D + w)) / w / G;
  (void)unused;
  return w * pow(m, 2.5);
}

static void test_half_sine(void **state) {
  const hs h = {400.0, 0.08};
  const double v0 = 25.0;
  sampled s = half_sine(h.A, h.D, 0.25, 1e-4);
  mrc_pulse *p = pulse_of(&s, v0);
  const double rtol = 2e-5; /* O(h^2) of the 10 kHz interpolant: (pi h/D)^2/8 ~ 2e-6 per quantity */
  double v, t, ta, tb, ref, targ, tstar;
  (void)state;
  /* ASI: the 50 ms mean is largest on the window centred on the pulse */
  assert_ok(mrc_pulse_asi(p, &v, &t));
  ref = window_mean(&h, 0.5 * (h.D - 0.05), 0.05) / (12.0 * G);
  assert_close(v, ref, rtol, 0.0);
  assert_close(t, 0.5 * (h.D - 0.05), 0.0, 1e-4);
  /* THIV */
  tstar = bisect(travel_minus, &h, 0.6, 0.0, 0.25);
  assert_ok(mrc_pulse_thiv(p, &v, &t));
  assert_close(t, tstar, rtol, 0.0);
  assert_close(v, -hs_w(&h, tstar) * 3.6, rtol, 0.0);
  /* PHD: the 10 ms mean is unimodal in its start s with its peak at (D - 0.01)/2, so after t* it
   * is largest at s = max(t*, (D - 0.01)/2) */
  ref = window_mean(&h, tstar > 0.5 * (h.D - 0.01) ? tstar : 0.5 * (h.D - 0.01), 0.01) / G;
  assert_ok(mrc_pulse_phd(p, &v, &t));
  assert_close(v, ref, rtol, 0.0);
  /* OLC */
  ta = bisect(travel_minus, &h, 0.065, 0.0, 0.25);
  targ = bisect(olc_f, &h, ta, ta, 0.25);
  ref = -hs_w(&h, targ) / (targ - ta) / G;
  assert_ok(mrc_pulse_olc(p, &v, &t, &tb));
  assert_close(t, ta, rtol, 0.0);
  assert_close(tb, targ, rtol, 0.0);
  assert_close(v, ref, rtol, 0.0);
  /* HIC15 and HIC36: the discrete window search adds O(h^2) too */
  {
    double wbest, t1, t2;
    ref = golden(hic_of_length, &h, 0.0, 1e-6, 0.015, &wbest);
    assert_ok(mrc_pulse_hic(p, 0.015, &v, &t1, &t2));
    assert_close(v, ref, 1e-4, 0.0);
    assert_close(t2 - t1, wbest, 0.0, 2e-4);
    ref = golden(hic_of_length, &h, 0.0, 1e-6, 0.036, &wbest);
    assert_ok(mrc_pulse_hic(p, 0.036, &v, &t1, &t2));
    assert_close(v, ref, 1e-4, 0.0);
  }
  /* delta-v 2 A D/pi at the end of the pulse; peak deceleration A at D/2 */
  assert_ok(mrc_pulse_delta_v(p, &v, &t));
  assert_close(v, 2.0 * h.A * h.D / PI, rtol, 0.0);
  assert_close(t, h.D, 0.0, 1e-9);
  assert_ok(mrc_pulse_max_decel(p, &v, &t));
  assert_close(v, h.A / G, 1e-12, 0.0);
  assert_close(t, 0.5 * h.D, 0.0, 1e-12);
  /* v0 = 25 m/s > delta-v: the vehicle never stops, so the crush is not attained */
  assert_status(mrc_pulse_crush(p, &v, &t), MRC_ERR_NOT_ATTAINED);
  assert_non_null(strstr(mrc_pulse_errmsg(p), "still moves"));
  mrc_pulse_free(p);
  sampled_free(&s);
}

/* A rebounding vehicle: v0 = 5 m/s and a half-sine of delta-v 2 A D/pi = 10.19 m/s leaves it at
 * -5.19 m/s; crush where v = 0: W(t) = -v0 in closed form, t = (D/pi) acos(1 - pi v0/(A D)). */
static void test_rebound_and_crush(void **state) {
  const hs h = {400.0, 0.08};
  const double v0 = 5.0, dv = 2.0 * h.A * h.D / PI;
  sampled s = half_sine(h.A, h.D, 0.2, 1e-4);
  mrc_pulse *p = pulse_of(&s, v0);
  const double tz = h.D / PI * acos(1.0 - PI * v0 / (h.A * h.D));
  double v, t;
  (void)state;
  assert_ok(mrc_pulse_rebound(p, &v, &t));
  assert_close(v, dv - v0, 2e-5, 0.0);
  assert_ok(mrc_pulse_crush(p, &v, &t));
  assert_close(t, tz, 2e-5, 0.0);
  assert_close(v, v0 * tz + hs_s(&h, tz), 2e-5, 0.0);
  mrc_pulse_free(p);
  sampled_free(&s);
}

/* ASI with a lateral and a vertical channel, all constant over the first 100 ms: every window there
 * gives sqrt((A/12g)^2 + (B/9g)^2 + (C/10g)^2). Removing a channel removes its term. */
static void test_asi_axes(void **state) {
  const double A = 50.0, B = 30.0, C = 20.0;
  sampled s = square_pulse(A, 0.0, 0.1, 0.2, 1e-4);
  mrc_pulse *p = pulse_of(&s, 20.0);
  double *ay = (double *)malloc(s.n * sizeof(double)), *az = (double *)malloc(s.n * sizeof(double)), v;
  size_t i;
  (void)state;
  for (i = 0; i < s.n; i++) {
    ay[i] = s.a[i] * (B / A);
    az[i] = -s.a[i] * (C / A);
  }
  assert_ok(mrc_pulse_set_axis(p, MRC_AXIS_Y, ay, s.n));
  assert_ok(mrc_pulse_set_axis(p, MRC_AXIS_Z, az, s.n));
  assert_ok(mrc_pulse_asi(p, &v, NULL));
  assert_close(v, sqrt(pow(A / (12 * G), 2) + pow(B / (9 * G), 2) + pow(C / (10 * G), 2)), 1e-12, 0.0);
  assert_ok(mrc_pulse_set_axis(p, MRC_AXIS_Z, NULL, 0));
  assert_ok(mrc_pulse_asi(p, &v, NULL));
  assert_close(v, sqrt(pow(A / (12 * G), 2) + pow(B / (9 * G), 2)), 1e-12, 0.0);
  assert_status(mrc_pulse_set_axis(p, 3, ay, s.n), MRC_ERR_KEY);
  assert_status(mrc_pulse_set_axis(p, MRC_AXIS_Y, ay, s.n - 1), MRC_ERR_RANGE);
  ay[3] = NAN;
  assert_status(mrc_pulse_set_axis(p, MRC_AXIS_Y, ay, s.n), MRC_ERR_VALUE);
  assert_non_null(strstr(mrc_pulse_errmsg(p), "a_y[3]"));
  free(ay);
  free(az);
  mrc_pulse_free(p);
  sampled_free(&s);
}

/* ---- bad input and conditions not met ------------------------------------------------------- */

static void test_pulse_errors(void **state) {
  const double t[4] = {0.0, 0.01, 0.01, 0.03}, a[4] = {0.0, -10.0, -10.0, 0.0};
  mrc_pulse *p = NULL;
  double v = 42.0, tt = 42.0;
  (void)state;
  assert_status(mrc_pulse_create(NULL, NULL), MRC_ERR_NULL);
  assert_ok(mrc_pulse_create(&p, NULL));
  assert_status(mrc_pulse_asi(p, &v, &tt), MRC_ERR_STATE);
  assert_status(mrc_pulse_asi(NULL, &v, &tt), MRC_ERR_NULL);
  assert_status(mrc_pulse_set(p, t, a, 4, 10.0), MRC_ERR_VALUE);
  assert_non_null(strstr(mrc_pulse_errmsg(p), "t[2]"));
  assert_status(mrc_pulse_set(p, t, a, 1, 10.0), MRC_ERR_RANGE);
  assert_status(mrc_pulse_set(p, t, a, 2, 0.0), MRC_ERR_VALUE);
  assert_status(mrc_pulse_set(p, t, a, 2, NAN), MRC_ERR_VALUE);
  assert_status(mrc_pulse_set(p, NULL, a, 2, 1.0), MRC_ERR_NULL);
  assert_status(mrc_pulse_thiv(p, &v, &tt), MRC_ERR_STATE); /* a failed set leaves no pulse */
  /* a weak, short pulse: 2 samples over 30 ms */
  assert_ok(mrc_pulse_set(p, t, a, 2, 10.0));
  assert_status(mrc_pulse_asi(p, &v, &tt), MRC_ERR_RANGE);
  assert_non_null(strstr(mrc_pulse_errmsg(p), "50 ms"));
  assert_status(mrc_pulse_thiv(p, &v, &tt), MRC_ERR_NOT_ATTAINED);
  assert_non_null(strstr(mrc_pulse_errmsg(p), "0.6 m"));
  assert_status(mrc_pulse_olc(p, &v, &tt, NULL), MRC_ERR_NOT_ATTAINED);
  assert_status(mrc_pulse_hic(p, 0.0, &v, NULL, NULL), MRC_ERR_VALUE);
  assert_status(mrc_pulse_hic(p, NAN, &v, NULL, NULL), MRC_ERR_VALUE);
  assert_close(v, 42.0, 0.0, 0.0); /* outputs untouched on failure */
  assert_close(tt, 42.0, 0.0, 0.0);
  /* still usable: a good pulse gives its values */
  {
    sampled s = square_pulse(100.0, 0.0, 0.2, 0.3, 1e-4);
    assert_ok(mrc_pulse_set(p, s.t, s.a, s.n, 20.0));
    assert_ok(mrc_pulse_asi(p, &v, NULL));
    assert_close(v, 100.0 / (12 * G), 1e-12, 0.0);
    assert_string_equal(mrc_pulse_errmsg(p), "");
    sampled_free(&s);
  }
  mrc_pulse_free(p);
  mrc_pulse_free(NULL);
}

/* Finite input whose integrals or metrics overflow is refused, never OK with inf or NaN (before
 * these checks: delta-v and HIC returned OK with inf, the filter OK with NaN). */
static void test_overflow(void **state) {
  const double t[3] = {0.0, 1.0, 2.0}, big[3] = {-1e308, -1e308, -1e308}, large[3] = {-1e200, -1e200, -1e200};
  const double wide[3] = {-1e308, 0.0, 1e308}, zero[3] = {0.0, 0.0, 0.0}, one[3] = {-1.0, -1.0, -1.0};
  const double tf[3] = {0.0, 1e-4, 2e-4}, xf[3] = {1e308, -1e308, 1e308};
  mrc_pulse *p = NULL;
  double v = 42.0, y[3] = {5.0, 5.0, 5.0};
  (void)state;
  assert_ok(mrc_pulse_create(&p, NULL));
  assert_status(mrc_pulse_set(p, t, big, 3, 1.0), MRC_ERR_VALUE); /* W = -2e308 */
  assert_non_null(strstr(mrc_pulse_errmsg(p), "overflows"));
  assert_status(mrc_pulse_delta_v(p, &v, NULL), MRC_ERR_STATE);
  assert_status(mrc_pulse_set(p, wide, zero, 3, 1.0), MRC_ERR_VALUE); /* a span of 2e308 s */
  assert_status(mrc_pulse_set(p, t, one, 3, 1e308), MRC_ERR_VALUE);   /* x = 2e308 m */
  assert_ok(mrc_pulse_set(p, t, large, 3, 1.0));                      /* integrals finite ... */
  assert_status(mrc_pulse_hic(p, 0.015, &v, NULL, NULL), MRC_ERR_NONFINITE); /* ... HIC is not */
  assert_status(mrc_pulse_asi(p, &v, NULL), MRC_ERR_NONFINITE);
  assert_close(v, 42.0, 0.0, 0.0);
  assert_ok(mrc_pulse_max_decel(p, &v, NULL));
  assert_close(v, 1e200 / G, 1e-15, 0.0);
  assert_status(mrc_cfc_filter(tf, xf, 3, 60.0, y), MRC_ERR_VALUE);
  assert_close(y[1], 5.0, 0.0, 0.0);
  mrc_pulse_free(p);
}

/* ---- CFC filter ---------------------------------------------------------------------------- */

/* Amplitude of the steady response to sin(2 pi f t) over the middle half of the record, by
 * projection on sin and cos over whole periods. */
static double filtered_amplitude(double cfc, double f, double fs) {
  const size_t n = (size_t)(fs * 1.0);
  double *t = (double *)malloc(n * sizeof(double)), *x = (double *)malloc(n * sizeof(double));
  double ss = 0.0, sc = 0.0;
  size_t i, i0 = n / 4, m;
  for (i = 0; i < n; i++) {
    t[i] = (double)i / fs;
    x[i] = sin(2.0 * PI * f * t[i]);
  }
  assert_ok(mrc_cfc_filter(t, x, n, cfc, x));
  m = (size_t)(floor((double)(n / 2) * f / fs) * fs / f + 0.5); /* whole periods */
  for (i = i0; i < i0 + m; i++) {
    ss += x[i] * sin(2.0 * PI * f * t[i]);
    sc += x[i] * cos(2.0 * PI * f * t[i]);
  }
  free(t);
  free(x);
  return 2.0 * sqrt(ss * ss + sc * sc) / (double)m;
}

static void test_cfc_gain(void **state) {
  const double classes[4] = {60.0, 180.0, 600.0, 1000.0};
  int k;
  (void)state;
  for (k = 0; k < 4; k++) {
    const double cfc = classes[k], fs = 200.0 * cfc;
    assert_close(filtered_amplitude(cfc, cfc * 5.0 / 3.0, fs), sqrt(0.5), 0.01, 0.0);
    assert_close(filtered_amplitude(cfc, cfc * 0.1, fs), 1.0, 1e-3, 0.0);
    assert_lt(filtered_amplitude(cfc, cfc * 10.0, fs), 0.01);
  }
  /* any other class, at the minimum rate */
  assert_close(filtered_amplitude(100.0, 100.0 * 5.0 / 3.0, 2000.0), sqrt(0.5), 0.1, 0.0);
}

static void test_cfc_dc_and_phase(void **state) {
  enum { N = 2001 };
  static double t[N], x[N], y[N];
  size_t i, ix = 0, iy = 0;
  (void)state;
  for (i = 0; i < N; i++) {
    t[i] = (double)i * 1e-4;
    x[i] = 3.7;
  }
  assert_ok(mrc_cfc_filter(t, x, N, 60.0, y));
  for (i = 0; i < N; i++) assert_close(y[i], 3.7, 1e-12, 0.0);
  /* a 30 ms half-sine centred at 100 ms: forward-backward leaves its peak where it was (a single
   * forward pass of CFC 60 would delay it by about 2 ms) */
  for (i = 0; i < N; i++) {
    const double u = (t[i] - 0.085) / 0.03;
    x[i] = u > 0.0 && u < 1.0 ? -sin(PI * u) : 0.0;
  }
  assert_ok(mrc_cfc_filter(t, x, N, 60.0, y));
  for (i = 1; i < N; i++) {
    if (x[i] < x[ix]) ix = i;
    if (y[i] < y[iy]) iy = i;
  }
  assert_int_equal(iy, ix);
  assert_gt(y[iy], x[ix]); /* and the peak is smoothed */
}

static void test_cfc_errors(void **state) {
  double t[100], x[100], y[100];
  size_t i;
  mrc_pulse *p = NULL;
  (void)state;
  for (i = 0; i < 100; i++) {
    t[i] = (double)i * 1e-4;
    x[i] = (double)i;
    y[i] = -1.0;
  }
  assert_status(mrc_cfc_filter(NULL, x, 100, 60.0, y), MRC_ERR_NULL);
  assert_status(mrc_cfc_filter(t, x, 1, 60.0, y), MRC_ERR_RANGE);
  assert_status(mrc_cfc_filter(t, x, 100, 0.0, y), MRC_ERR_VALUE);
  assert_status(mrc_cfc_filter(t, x, 100, INFINITY, y), MRC_ERR_VALUE);
  assert_status(mrc_cfc_filter(t, x, 100, 1001.0, y), MRC_ERR_SAMPLING); /* 10 kHz < 10 x 1001 */
  assert_ok(mrc_cfc_filter(t, x, 100, 1000.0, y));
  y[0] = -1.0;
  t[40] += 0.02e-4; /* 2 % of the step off its grid point */
  assert_status(mrc_cfc_filter(t, x, 100, 60.0, y), MRC_ERR_SAMPLING);
  assert_close(y[0], -1.0, 0.0, 0.0);
  t[40] = 40e-4 + 0.005e-4; /* 0.5 %: the rounding of printed times, accepted */
  assert_ok(mrc_cfc_filter(t, x, 100, 60.0, y));
  t[40] = t[39];
  assert_status(mrc_cfc_filter(t, x, 100, 60.0, y), MRC_ERR_VALUE);
  t[40] = 40e-4;
  x[7] = NAN;
  assert_status(mrc_cfc_filter(t, x, 100, 60.0, y), MRC_ERR_VALUE);
  x[7] = 7.0;
  /* on a pulse: a message naming the sample, and the pulse unchanged */
  assert_ok(mrc_pulse_create(&p, NULL));
  assert_status(mrc_pulse_filter(p, 60.0), MRC_ERR_STATE);
  t[60] += 0.1e-4;
  assert_ok(mrc_pulse_set(p, t, x, 100, 10.0));
  assert_status(mrc_pulse_filter(p, 60.0), MRC_ERR_SAMPLING);
  assert_non_null(strstr(mrc_pulse_errmsg(p), "t[60]"));
  {
    double dmax, tm;
    assert_ok(mrc_pulse_max_decel(p, &dmax, &tm));
    assert_close(dmax, 0.0, 0.0, 0.0); /* x[0] = 0 is the smallest a: untouched */
  }
  mrc_pulse_free(p);
}

/* The pulse's filter is the array filter applied to its channel. */
static void test_pulse_filter(void **state) {
  sampled s = half_sine(300.0, 0.05, 0.2, 1e-4);
  double *y = (double *)malloc(s.n * sizeof(double)), d, td, ref = 0.0;
  mrc_pulse *p = pulse_of(&s, 15.0);
  size_t i;
  (void)state;
  assert_ok(mrc_cfc_filter(s.t, s.a, s.n, 60.0, y));
  for (i = 0; i < s.n; i++) ref = y[i] < ref ? y[i] : ref;
  assert_ok(mrc_pulse_filter(p, 60.0));
  assert_ok(mrc_pulse_max_decel(p, &d, &td));
  assert_close(d, -ref / G, 1e-15, 0.0);
  free(y);
  mrc_pulse_free(p);
  sampled_free(&s);
}

/* ---- on a crash run ------------------------------------------------------------------------ */

/* The 2-DoF integrated-M1 model at 35 km/h and 2.25 V, occupant M2: the metrics of the pulse
 * recorded from the run (quintic Hermite through the exact states) against those of its stored
 * samples at 10 kHz and 100 kHz. The samples' error is O(h^2) of the linear interpolant, so the
 * 100 kHz values must lie about 100 times closer to the run's than the 10 kHz ones, and the peak
 * deceleration must equal the run's own located peak to the run's accuracy. */
static void sampled_metrics(mrc_net *net, const mrc_sim_options *o, int node, double v0, double *m) {
  mrc_result *r = NULL;
  mrc_pulse *p = NULL;
  size_t n;
  double *t, *a, tt;
  assert_ok(mrc_sim_run(net, o, &r));
  assert_ok(mrc_result_sample_count(r, &n));
  t = (double *)malloc(n * sizeof(double));
  a = (double *)malloc(n * sizeof(double));
  assert_ok(mrc_result_series(r, MRC_SERIES_TIME, 0, t, n));
  assert_ok(mrc_result_series(r, MRC_SERIES_NODE_A, node, a, n));
  assert_ok(mrc_pulse_create(&p, NULL));
  assert_ok(mrc_pulse_set(p, t, a, n, v0));
  assert_ok(mrc_pulse_asi(p, &m[0], &tt));
  assert_ok(mrc_pulse_olc(p, &m[1], NULL, &tt));
  assert_ok(mrc_pulse_thiv(p, &m[2], &tt));
  assert_ok(mrc_pulse_max_decel(p, &m[3], &tt));
  assert_ok(mrc_pulse_delta_v(p, &m[4], &tt));
  mrc_pulse_free(p);
  mrc_result_free(r);
  free(t);
  free(a);
}

/* The 2-DoF integrated-M1 model at 35 km/h and 2.25 V, and its occupant node. */
static void occupant_model(mrc_model_options *mo, mrc_net **net, int *node) {
  const int model = MRC_MODEL_2DOF_INTEGRATED_M1;
  assert_ok(mrc_model_options_init(mo, sizeof *mo));
  mo->speed = 35.0 / 3.6;
  mo->voltage = 2.25;
  assert_ok(mrc_model_build(model, mo, NULL, net));
  assert_ok(mrc_model_role_id(model, MRC_ROLE_OCCUPANT, node));
}

static void test_pulse_of_a_run(void **state) {
  mrc_model_options mo;
  mrc_sim_options so;
  mrc_net *net = NULL;
  mrc_pulse *p = NULL;
  mrc_result *r = NULL;
  int node, k;
  double dense[5], s10[5], s100[5], peak, tt;
  (void)state;
  occupant_model(&mo, &net, &node);
  assert_ok(mrc_sim_options_init(&so, sizeof so));
  so.formulation = MRC_FORMULATION_HYSTERESIS;
  so.ode.rtol = 1e-10;
  so.ode.atol = 1e-12;
  so.t_end = 0.2;
  so.sample_dt = 0.0; /* the recorded pulse needs no samples */
  assert_ok(mrc_pulse_create(&p, NULL));
  assert_ok(mrc_pulse_run(p, net, &so, node, &r));
  assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_A, node, &peak, NULL));
  assert_ok(mrc_pulse_asi(p, &dense[0], &tt));
  assert_ok(mrc_pulse_olc(p, &dense[1], NULL, &tt));
  assert_ok(mrc_pulse_thiv(p, &dense[2], &tt));
  assert_ok(mrc_pulse_max_decel(p, &dense[3], &tt));
  assert_ok(mrc_pulse_delta_v(p, &dense[4], &tt));
  assert_close(dense[3], peak / G, 1e-8, 0.0);
  so.sample_dt = 1e-4;
  sampled_metrics(net, &so, node, mo.speed, s10);
  so.sample_dt = 1e-5;
  sampled_metrics(net, &so, node, mo.speed, s100);
  for (k = 0; k < 5; k++) {
    const double e10 = fabs(s10[k] - dense[k]), e100 = fabs(s100[k] - dense[k]);
    print_message("metric %d: run %.12g, 10 kHz %.12g (%.2g), 100 kHz %.12g (%.2g)\n", k, dense[k], s10[k],
                  e10 / dense[k], s100[k], e100 / dense[k]);
    assert_close(s10[k], dense[k], 1e-5, 0.0);
    assert_le(e100, 0.05 * e10 + 1e-9 * dense[k]);
  }
  assert_status(mrc_pulse_filter(p, 60.0), MRC_ERR_STATE);
  assert_status(mrc_pulse_run(p, net, &so, 0, NULL), MRC_ERR_NODE); /* the barrier */
  assert_status(mrc_pulse_asi(p, &tt, NULL), MRC_ERR_STATE);
  mrc_result_free(r);
  mrc_pulse_free(p);
  mrc_net_free(net);
}

/* The pulse recorded from a run with 10 kHz samples (a step may end a few nanoseconds after a
 * sample, and the plain formulation takes steps of a few ns at its events): its peak deceleration
 * equals the run's located peak to the run's accuracy (10 rtol) or the quintic's own error between
 * step ends (O(h^4) in a, a few 1e-9 here), at every tolerance and in both formulations. Before,
 * samples were knots with the dense output's values and every segment was a quintic: the peak was
 * off by 8e-4 at rtol 1e-12 (hysteresis) and came out as 1177 g instead of 13.6 g at rtol 1e-9
 * (plain, a segment of 1.2e-10 s). */
static void test_pulse_of_a_run_with_samples(void **state) {
  static const double rtols[4] = {1e-7, 1e-9, 1e-10, 1e-12};
  mrc_model_options mo;
  mrc_net *net = NULL;
  int node, f, k;
  (void)state;
  occupant_model(&mo, &net, &node);
  for (f = 0; f < 2; f++)
    for (k = 0; k < 4; k++) {
      mrc_sim_options so;
      mrc_pulse *p = NULL;
      mrc_result *r = NULL;
      double peak, decel, tt;
      assert_ok(mrc_sim_options_init(&so, sizeof so));
      so.formulation = f == 0 ? MRC_FORMULATION_HYSTERESIS : MRC_FORMULATION_PLAIN;
      so.ode.rtol = rtols[k];
      so.ode.atol = 1e-2 * rtols[k];
      so.t_end = 0.2;
      so.sample_dt = 1e-4;
      assert_ok(mrc_pulse_create(&p, NULL));
      assert_ok(mrc_pulse_run(p, net, &so, node, &r));
      assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_A, node, &peak, NULL));
      assert_ok(mrc_pulse_max_decel(p, &decel, &tt));
      print_message("%s rtol %g: pulse peak %.12g g, located peak %.12g g (%.2g)\n", f == 0 ? "hysteresis" : "plain",
                    rtols[k], decel, peak / G, fabs(decel - peak / G) / decel);
      assert_close(decel, peak / G, 10.0 * rtols[k] + 5e-9, 0.0);
      mrc_result_free(r);
      mrc_pulse_free(p);
    }
  mrc_net_free(net);
}

/* The pulse of a run whose events cut steps to an ulp: the 1-DoF extended model at 35 km/h to
 * 1.0 s at rtol 3e-5, where reversals of the device's relative rate near the largest crush come
 * in pairs a few ulps of t apart. Recording its pulse terminates (it spun: the integral of |a| on
 * a segment shorter than its sub-pieces never advanced), and the pulse's peak deceleration is the
 * run's located peak to 10 rtol. */
static void test_pulse_of_a_run_with_ulp_steps(void **state) {
  mrc_model_options mo;
  mrc_sim_options so;
  mrc_net *net = NULL;
  mrc_pulse *p = NULL;
  mrc_result *r = NULL;
  double peak, decel, tt;
  int node;
  (void)state;
  assert_ok(mrc_model_options_init(&mo, sizeof mo));
  mo.speed = 35.0 / 3.6;
  assert_ok(mrc_model_build(MRC_MODEL_1DOF_EXTENDED, &mo, NULL, &net));
  assert_ok(mrc_model_role_id(MRC_MODEL_1DOF_EXTENDED, MRC_ROLE_OCCUPANT, &node));
  assert_ok(mrc_sim_options_init(&so, sizeof so));
  so.ode.method = MRC_METHOD_RK45_HYST;
  so.ode.rtol = 3e-5;
  so.ode.atol = 3e-8;
  so.t_end = 1.0;
  so.sample_dt = 0.0;
  assert_ok(mrc_pulse_create(&p, NULL));
  assert_ok(mrc_pulse_run(p, net, &so, node, &r));
  assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_A, node, &peak, NULL));
  assert_ok(mrc_pulse_max_decel(p, &decel, &tt));
  print_message("pulse peak %.12g g, located peak %.12g g\n", decel, peak / G);
  assert_close(decel, peak / G, 10.0 * so.ode.rtol, 0.0);
  mrc_result_free(r);
  mrc_pulse_free(p);
  mrc_net_free(net);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_constant_deceleration_moving),
      cmocka_unit_test(test_pulse_of_a_run_with_ulp_steps),
      cmocka_unit_test(test_constant_deceleration_stopped),
      cmocka_unit_test(test_hic_square),
      cmocka_unit_test(test_hic_pruning_exact),
      cmocka_unit_test(test_half_sine),
      cmocka_unit_test(test_rebound_and_crush),
      cmocka_unit_test(test_asi_axes),
      cmocka_unit_test(test_pulse_errors),
      cmocka_unit_test(test_overflow),
      cmocka_unit_test(test_cfc_gain),
      cmocka_unit_test(test_cfc_dc_and_phase),
      cmocka_unit_test(test_cfc_errors),
      cmocka_unit_test(test_pulse_filter),
      cmocka_unit_test(test_pulse_of_a_run),
      cmocka_unit_test(test_pulse_of_a_run_with_samples),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
