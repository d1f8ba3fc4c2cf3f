/* test_maximize.c -- mrc_maximize, the Brent search that crash runs use on dense output: interior
 * maxima of closed-form functions to the tolerance, maxima on either end of the interval, a
 * callback that stops the search, and every bad argument with its code. */
#include "mrc_test.h"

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

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_interior),
      cmocka_unit_test(test_ends),
      cmocka_unit_test(test_errors),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
