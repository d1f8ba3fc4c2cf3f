/* test_pulse_record.c -- the pulse a run records (severity_impl.h: knots of t, a, W and S that
 * mrc__pulse_set_recorded turns into a pulse whose S is piecewise quintic), on records a run can
 * produce but a test of the public interface cannot reach on purpose: segments a few ulps long,
 * as a step cut by an event next to the previous step end leaves. The pulse's integrals then
 * keep their closed forms, and making the pulse terminates. */
#include "mrc_test.h"

#include "severity_impl.h"

#include <float.h>
#include <math.h>

/* A record of constant deceleration a0 from v0 at the knots t[0..n-1]: a = a0, W = a0 t,
 * S = a0 t^2 / 2 (exact for the quintic). */
static mrc_pulse *constant_record(const double *t, size_t n, double a0, double v0) {
  mrc_pulse *p = NULL;
  size_t k;
  assert_ok(mrc_pulse_create(&p, NULL));
  assert_ok(mrc__pulse_reserve(p, n, 0));
  for (k = 0; k < n; k++) {
    p->t[k] = t[k];
    p->a[MRC_AXIS_X][k] = a0;
    p->w[MRC_AXIS_X][k] = a0 * t[k];
    p->s[k] = 0.5 * a0 * t[k] * t[k];
  }
  p->v0 = v0;
  assert_ok(mrc__pulse_set_recorded(p, n));
  return p;
}

/* Segments of 1, 2 and 15 ulps of t (shorter than the sub-pieces the integral of |a| is searched
 * on) among ordinary ones, on a constant deceleration of 15 m/s^2 from 10 m/s over 0.5 s:
 * int |a| = 15 t at every knot and in between, and every metric terminates with its closed form:
 * max deceleration and PHD 15/g, ASI 15/(12 g), HIC over windows T of 15/g: T (15/g)^2.5,
 * delta-v 7.5 m/s, THIV 15 t* with 7.5 t*^2 = 0.6 m, no rebound. Before the fix, making such a
 * pulse never returned. */
static void test_ulp_segments_terminate(void **state) {
  const double a0 = -15.0, v0 = 10.0, decel = 15.0 / MRC_G;
  const double t_thiv = sqrt(0.6 / 7.5);
  double t[8], value, t1, t2;
  size_t k;
  mrc_pulse *p;
  (void)state;
  t[0] = 0.0;
  t[1] = 0.1;
  t[2] = 0.29759357;
  t[3] = nextafter(t[2], 1.0);
  t[4] = nextafter(nextafter(t[3], 1.0), 1.0);
  t[5] = t[4] + 15.0 * (nextafter(t[4], 1.0) - t[4]);
  t[6] = 0.4;
  t[7] = 0.5;
  p = constant_record(t, 8, a0, v0);
  for (k = 0; k < 8; k++) assert_close(mrc__pulse_abs_integral(p, t[k]), fabs(a0) * t[k], 1e-14, 1e-15);
  assert_close(mrc__pulse_abs_integral(p, 0.5 * (t[3] + t[4])), fabs(a0) * 0.5 * (t[3] + t[4]), 1e-14, 1e-15);
  assert_ok(mrc_pulse_delta_v(p, &value, &t1));
  assert_close(value, 7.5, 1e-12, 0.0);
  assert_ok(mrc_pulse_max_decel(p, &value, &t1));
  assert_close(value, decel, 1e-12, 0.0);
  assert_ok(mrc_pulse_asi(p, &value, &t1));
  assert_close(value, decel / 12.0, 1e-12, 0.0);
  assert_ok(mrc_pulse_hic(p, 0.036, &value, &t1, &t2));
  assert_close(value, 0.036 * pow(decel, 2.5), 1e-9, 0.0);
  assert_ok(mrc_pulse_hic(p, 0.015, &value, &t1, &t2));
  assert_close(value, 0.015 * pow(decel, 2.5), 1e-9, 0.0);
  assert_ok(mrc_pulse_thiv(p, &value, &t1));
  assert_close(t1, t_thiv, 1e-9, 0.0);
  assert_close(value, 3.6 * 15.0 * t_thiv, 1e-9, 0.0);
  assert_ok(mrc_pulse_phd(p, &value, &t1));
  assert_close(value, decel, 1e-12, 0.0);
  assert_ok(mrc_pulse_rebound(p, &value, &t1));
  assert_close(value, 0.0, 0.0, 0.0);
  mrc_pulse_free(p);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_ulp_segments_terminate),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
