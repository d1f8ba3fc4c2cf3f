/* test_maximize.c -- mrc_maximize, the Brent search that crash runs use on dense output: interior
 * maxima of closed-form functions to the tolerance, maxima on either end of the interval, a
 * callback that stops the search, every bad argument with its code, a non-finite g (NaN inside,
 * infinity at an end) reported as MRC_ERR_NONFINITE, and every point g is called at inside [a, b]
 * wherever the search starts and whatever the tolerance. */
#include "mrc_test.h"

#include <float.h>
#include <math.h>

static int parabola(double t, double *value, void *user) {
  const double c = *(const double *)user;
  *value = 2.0 - (t - c) * (t - c);
  return 0;
}

static int decaying_sine(double t, double *value, void *user) {
  (void)user;
  *value = exp(-1.39 * t) * sin(19.81 * t); /* the Kelvin-Voigt crush shape */
  return 0;
}

static int rising(double t, double *value, void *user) {
  (void)user;
  *value = t * t;
  return 0;
}

static int calls;
static int stop_after_three(double t, double *value, void *user) {
  (void)user;
  *value = -t * t;
  return ++calls > 3;
}

static void test_interior(void **state) {
  double c = 0.3, t, g;
  (void)state;
  assert_ok(mrc_maximize(parabola, &c, 0.0, 1.0, 0.9, 1e-10, &t, &g));
  assert_close(t, 0.3, 0, 1e-9);
  assert_close(g, 2.0, 1e-15, 0);
  /* the peak of exp(-s t) sin(w t) is where tan(w t) = w / s */
  assert_ok(mrc_maximize(decaying_sine, NULL, 0.05, 0.1, 0.06, 1e-12, &t, &g));
  assert_close(t, atan(19.81 / 1.39) / 19.81, 0, 1e-10);
}

static void test_ends(void **state) {
  double t, g;
  (void)state;
  assert_ok(mrc_maximize(rising, NULL, -0.5, 2.0, 0.0, 1e-9, &t, &g));
  assert_close(t, 2.0, 0, 0);
  assert_close(g, 4.0, 0, 0);
  assert_ok(mrc_maximize(rising, NULL, -3.0, 1.0, 0.5, 1e-9, &t, &g));
  assert_close(t, -3.0, 0, 0);
  assert_ok(mrc_maximize(rising, NULL, 1.0, 1.0, 1.0, 1e-9, &t, &g)); /* a single point */
  assert_close(g, 1.0, 0, 0);
}

static void test_errors(void **state) {
  double c = 0.3, t = -1.0;
  (void)state;
  assert_status(mrc_maximize(NULL, &c, 0.0, 1.0, 0.5, 1e-9, &t, NULL), MRC_ERR_NULL);
  assert_status(mrc_maximize(parabola, &c, 1.0, 0.0, 0.5, 1e-9, &t, NULL), MRC_ERR_VALUE);
  assert_status(mrc_maximize(parabola, &c, 0.0, 1.0, 1.5, 1e-9, &t, NULL), MRC_ERR_VALUE);
  assert_status(mrc_maximize(parabola, &c, 0.0, 1.0, 0.5, 0.0, &t, NULL), MRC_ERR_VALUE);
  assert_status(mrc_maximize(parabola, &c, 0.0, NAN, 0.5, 1e-9, &t, NULL), MRC_ERR_VALUE);
  calls = 0;
  assert_status(mrc_maximize(stop_after_three, NULL, -1.0, 1.0, 0.9, 1e-12, &t, NULL), MRC_ERR_CALLBACK);
  assert_int_equal(calls, 4);
  assert_close(t, -1.0, 0, 0); /* outputs untouched on failure */
}

/* ---- where g is evaluated, and what a non-finite g gives ---------------------------------- */

/* A g that records every t it is called at. kind: 0 the step, NaN for t < 0.5 and 1
 * after; 1 g = 1 with +inf at the end b = 1; 2 g = 1 with -inf at the end a = 0; 3 a parabola
 * of height 1e308 (its differences overflow: the parabolic step must not turn into NaN); 4 the
 * decreasing line g = -t (the maximum on the end a, where the search starts when x0 = a). */
typedef struct recorder {
  int kind;
  int n;
  double t[1024];
} recorder;

static int recorded(double t, double *value, void *user) {
  recorder *r = (recorder *)user;
  if (r->n < 1024) r->t[r->n] = t;
  r->n++;
  switch (r->kind) {
  case 0: *value = t < 0.5 ? NAN : 1.0; break;
  case 1: *value = t == 1.0 ? INFINITY : 1.0; break;
  case 2: *value = t == 0.0 ? -INFINITY : 1.0; break;
  case 3: *value = 1e308 * (1.0 - 4.0 * (t - 0.3) * (t - 0.3)); break;
  default: *value = -t; break;
  }
  return 0;
}

/* Every point g was called at lies in [a, b]; the count is below the search's bound. */
static void assert_inside(const recorder *r, double a, double b) {
  int i;
  assert_in_range(r->n, 1, 203); /* x0, at most 200 steps, two ends */
  for (i = 0; i < r->n; i++) {
    assert_ge(r->t[i], a);
    assert_le(r->t[i], b);
  }
}

/* The case: g NaN on [0, 0.5), starting at x0 = a = 0. The first value is NaN, so the
 * search stops there, with MRC_ERR_NONFINITE and the outputs untouched (before, g was called 26
 * times at t = -1e-6 and the result was OK with g_max = NaN). */
static void test_nan_is_an_error(void **state) {
  const double x0s[3] = {0.0, 0.6, 1.0};
  int k;
  (void)state;
  for (k = 0; k < 3; k++) {
    recorder r;
    double t = -7.0, g = -7.0;
    int rc;
    r.kind = 0;
    r.n = 0;
    rc = mrc_maximize(recorded, &r, 0.0, 1.0, x0s[k], 1e-6, &t, &g);
    assert_inside(&r, 0.0, 1.0);
    assert_status(rc, MRC_ERR_NONFINITE);
    assert_close(t, -7.0, 0, 0);
    assert_close(g, -7.0, 0, 0);
    assert_lt(r.t[r.n - 1], 0.5); /* it stopped at the first NaN */
    if (x0s[k] == 0.0) assert_int_equal(r.n, 1);
  }
}

/* An infinite value at either end, where the ends are tried as candidates after the search. */
static void test_infinite_end_is_an_error(void **state) {
  int kind;
  (void)state;
  for (kind = 1; kind <= 2; kind++) {
    recorder r;
    double t = -7.0;
    r.kind = kind;
    r.n = 0;
    assert_status(mrc_maximize(recorded, &r, 0.0, 1.0, 0.5, 1e-6, &t, NULL), MRC_ERR_NONFINITE);
    assert_inside(&r, 0.0, 1.0);
    assert_close(r.t[r.n - 1], kind == 1 ? 1.0 : 0.0, 0, 0);
    assert_close(t, -7.0, 0, 0);
  }
}

/* Finite functions started anywhere, the ends included, at tolerances from loose to below the
 * spacing of doubles near 1: never a point outside [a, b], and the maximum found: the parabola
 * of kind 3 peaks at t = 0.3 with g = 1e308, the line of kind 4 at a = 0 with g = 0. */
static void test_never_outside(void **state) {
  const double x0s[5] = {0.0, 1e-12, 0.3, 1.0 - 1e-12, 1.0}, tols[3] = {1e-3, 1e-9, 1e-17};
  int kind, j, k;
  (void)state;
  for (kind = 3; kind <= 4; kind++) {
    for (j = 0; j < 5; j++) {
      for (k = 0; k < 3; k++) {
        recorder r;
        double t, g;
        r.kind = kind;
        r.n = 0;
        assert_ok(mrc_maximize(recorded, &r, 0.0, 1.0, x0s[j], tols[k], &t, &g));
        assert_inside(&r, 0.0, 1.0);
        if (kind == 4) {
          assert_close(t, 0.0, 0, 0);
          assert_close(g, 0.0, 0, 0);
        } else {
          /* a flat top: t to tol plus the sqrt(eps) that rounding of g leaves */
          assert_close(t, 0.3, 0, 3.0 * tols[k] + 1e-7);
          assert_close(g, 1e308, 4.0 * (3.0 * tols[k] + 1e-7) * (3.0 * tols[k] + 1e-7) + 1e-15, 0);
        }
      }
    }
  }
}

/* A peak |t/DBL_MAX - c| away from the top of an interval near DBL_MAX: the midpoint 0.5 (a + b)
 * overflowed there (and 0.5 (b - a) on [-DBL_MAX, DBL_MAX]), so the stopping test never held and
 * the search ran all 200 iterations. Now it stops as on [0.5, 1] (about 40 calls) at the peak. */
typedef struct peak_at {
  double c;
  int calls;
} peak_at;

static int tent_near_dbl_max(double t, double *value, void *user) {
  peak_at *p = (peak_at *)user;
  p->calls++;
  *value = -fabs(t / DBL_MAX - p->c);
  return 0;
}

static void test_interval_near_dbl_max(void **state) {
  static const double ab[2][2] = {{0.5 * DBL_MAX, DBL_MAX}, {-DBL_MAX, DBL_MAX}};
  static const double c[2] = {0.75, 0.25};
  int k;
  (void)state;
  for (k = 0; k < 2; ++k) {
    peak_at p;
    double t = 0.0, g = 1.0;
    const double tol = 1e-6 * DBL_MAX;
    p.c = c[k];
    p.calls = 0;
    assert_ok(mrc_maximize(tent_near_dbl_max, &p, ab[k][0], ab[k][1], ab[k][0], tol, &t, &g));
    assert_close(t / DBL_MAX, c[k], 0.0, 3e-6);
    assert_le((double)p.calls, 100.0);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_interior),
      cmocka_unit_test(test_ends),
      cmocka_unit_test(test_errors),
      cmocka_unit_test(test_nan_is_an_error),
      cmocka_unit_test(test_infinite_end_is_an_error),
      cmocka_unit_test(test_never_outside),
      cmocka_unit_test(test_interval_near_dbl_max),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
