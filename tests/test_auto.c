/* test_auto.c -- the stiffness-switching method MRC_METHOD_AUTO through the generic integrator: on
 * a problem with a stiff phase of known closed form it switches to the implicit method when the
 * phase starts and back when it ends, meets the tolerance against the closed form at every step
 * end and on the dense output (across the switches), and costs a small fraction of Dormand-Prince's
 * right-hand side calls; a non-stiff problem never switches; a restart inside the last step keeps
 * the phase and a fresh start does not. */
#include "mrc_test.h"

#include <stdlib.h>
#include <string.h>

/* y' = -lambda(t) (y - cos t) - sin t with lambda(t) = 1 + L exp(-((t - TC)/W)^2): 1 away from TC,
 * L = 1e5 at TC, above 1e3 for |t - TC| < 1.07 (the stiff phase, in which Dormand-Prince is held to
 * h <= 3.3/lambda: about 27,000 steps). With y(0) = 2 the solution is y = cos t + exp(-Lambda(t)),
 * Lambda(t) = t + L W (sqrt(pi)/2) (erf((t - TC)/W) - erf(-TC/W)), the integral of lambda: the
 * transient has died before the phase, in which the stiff mode keeps y on cos t, and after it a
 * non-stiff method suffices again. (With a jump of lambda, or a ramp much shorter than the steps,
 * any Rosenbrock method errs on the way out of the phase: its step from before the drop to after
 * it uses the Jacobian of the stiff side, whose stage solves hide the slow mode from the error
 * estimate; RODAS alone leaves a global error of 1e5 tolerances there. The smooth phase tests the
 * switching, not that limitation.) */
#define PR_L 1e5
#define PR_TC 2.0
#define PR_W 0.5
#define PR_TEND 6.0

static double pr_lambda(double t) {
  const double s = (t - PR_TC) / PR_W;
  return 1.0 + PR_L * exp(-s * s);
}
static double pr_exact(double t) {
  const double big = t + PR_L * PR_W * 0.5 * sqrt(3.14159265358979323846) * (erf((t - PR_TC) / PR_W) - erf(-PR_TC / PR_W));
  return cos(t) + exp(-big);
}

typedef struct pr_counts {
  long rhs, jac;
} pr_counts;

static int pr_rhs(double t, const double *y, double *dydt, void *user) {
  pr_counts *c = (pr_counts *)user;
  c->rhs++;
  dydt[0] = -pr_lambda(t) * (y[0] - cos(t)) - sin(t);
  return 0;
}

static int pr_jac(double t, const double *y, const double *f, double *dfdy, double *dfdt, void *user) {
  pr_counts *c = (pr_counts *)user;
  const double s = (t - PR_TC) / PR_W;
  const double dlam = -2.0 * s / PR_W * PR_L * exp(-s * s);
  (void)f;
  c->jac++;
  dfdy[0] = -pr_lambda(t);
  dfdt[0] = -dlam * (y[0] - cos(t)) - pr_lambda(t) * sin(t) - cos(t);
  return 0;
}

typedef struct pr_outcome {
  int64_t stat[MRC_STAT_COUNT];
  double worst_end, worst_dense; /* largest error / (atol + rtol |y|) at step ends, at midpoints */
  double t_stiff, t_nonstiff;    /* first switch to the implicit method, first back */
} pr_outcome;

static pr_outcome pr_run(int method, int with_jac, double rtol) {
  mrc_ode_options o;
  mrc_ode *ode = NULL;
  pr_counts c = {0, 0};
  pr_outcome out;
  double y0 = 2.0, t = 0.0;
  int64_t switches = 0;
  int k;
  memset(&out, 0, sizeof out);
  out.t_stiff = out.t_nonstiff = -1.0;
  assert_ok(mrc_ode_options_init(&o, sizeof o));
  o.method = method;
  o.rtol = rtol;
  o.atol = rtol * 1e-3;
  assert_ok(mrc_ode_create(&ode, 1, &o, NULL));
  if (with_jac) assert_ok(mrc_ode_set_jacobian(ode, pr_jac, &c));
  assert_ok(mrc_ode_init(ode, pr_rhs, &c, 0.0, &y0));
  while (t < PR_TEND) {
    double y, tp, ym, sw;
    assert_ok(mrc_ode_step(ode, PR_TEND));
    assert_ok(mrc_ode_time(ode, &t));
    assert_ok(mrc_ode_state(ode, &y));
    assert_ok(mrc_ode_last_step(ode, &tp, NULL, NULL));
    sw = fabs(y - pr_exact(t)) / (o.atol + o.rtol * fabs(y));
    if (sw > out.worst_end) out.worst_end = sw;
    assert_ok(mrc_ode_dense(ode, 0.5 * (tp + t), &ym));
    sw = fabs(ym - pr_exact(0.5 * (tp + t))) / (o.atol + o.rtol * fabs(ym));
    if (sw > out.worst_dense) out.worst_dense = sw;
    {
      int64_t s = 0;
      assert_ok(mrc_ode_stat(ode, MRC_STAT_METHOD_SWITCHES, &s));
      if (s > switches && switches == 0) out.t_stiff = t;
      if (s > switches && switches == 1) out.t_nonstiff = t;
      switches = s;
    }
  }
  for (k = 0; k < MRC_STAT_COUNT; ++k) assert_ok(mrc_ode_stat(ode, k, &out.stat[k]));
  assert_int_equal(out.stat[MRC_STAT_RHS_CALLS], c.rhs);
  assert_int_equal(out.stat[MRC_STAT_JACOBIANS] > 0 && with_jac, c.jac > 0);
  mrc_ode_free(ode);
  return out;
}

static void pr_report(const char *name, const pr_outcome *r) {
  print_message("%-18s %7lld steps (%5lld rejected) %8lld RHS calls %6lld Jacobians %2lld switches "
                "(to stiff at t = %.4f, back at t = %.4f); worst error %.2f tol at step ends, %.2f at midpoints\n",
                name, (long long)r->stat[MRC_STAT_STEPS], (long long)r->stat[MRC_STAT_REJECTED],
                (long long)r->stat[MRC_STAT_RHS_CALLS], (long long)r->stat[MRC_STAT_JACOBIANS],
                (long long)r->stat[MRC_STAT_METHOD_SWITCHES], r->t_stiff, r->t_nonstiff, r->worst_end,
                r->worst_dense);
}

/* The switch happens inside the stiff phase (after it has started, before it ends), back after
 * it ends; the error stays at the tolerance's level (the local error is controlled, the global
 * one a small multiple of it here: the problem contracts), and the cost is a fraction of RK45's,
 * which is held to h*L <= 3.3 for two seconds. */
static void test_switches_on_stiff_phase(void **state) {
  const double rtol = 1e-6;
  pr_outcome a = pr_run(MRC_METHOD_AUTO, 0, rtol), aj = pr_run(MRC_METHOD_AUTO, 1, rtol);
  pr_outcome e = pr_run(MRC_METHOD_RK45, 0, rtol), r = pr_run(MRC_METHOD_RODAS, 0, rtol);
  (void)state;
  pr_report("AUTO", &a);
  pr_report("AUTO, Jacobian", &aj);
  pr_report("RK45", &e);
  pr_report("RODAS", &r);
  assert_ge((double)(a.stat[MRC_STAT_METHOD_SWITCHES]), (double)(2));
  assert_int_equal(a.stat[MRC_STAT_METHOD_SWITCHES] % 2, 0); /* ends explicit */
  assert_gt(a.t_stiff, PR_TC - 1.5);
  assert_lt(a.t_stiff, PR_TC);
  assert_gt(a.t_nonstiff, PR_TC);
  assert_lt(a.t_nonstiff, PR_TC + 2.0);
  assert_le(a.worst_end, 5.0);
  assert_le(a.worst_dense, 5.0);
  assert_le(aj.worst_end, 5.0);
  assert_le(aj.worst_dense, 5.0);
  assert_ge((double)(aj.stat[MRC_STAT_METHOD_SWITCHES]), (double)(2));
  /* RK45 needs about 27,000 steps in the stiff phase */
  assert_lt((double)(10 * a.stat[MRC_STAT_RHS_CALLS]), (double)(e.stat[MRC_STAT_RHS_CALLS]));
  assert_lt((double)(aj.stat[MRC_STAT_RHS_CALLS]), (double)(a.stat[MRC_STAT_RHS_CALLS]));
  /* the explicit phases are cheaper than RODAS all the way */
  assert_lt((double)(a.stat[MRC_STAT_LU]), (double)(r.stat[MRC_STAT_LU]));
  assert_int_equal(e.stat[MRC_STAT_METHOD_SWITCHES], 0);
  assert_int_equal(r.stat[MRC_STAT_METHOD_SWITCHES], 0);
}

/* A harmonic oscillator is never stiff: AUTO is Dormand-Prince step for step. */
static int osc_rhs(double t, const double *y, double *dydt, void *user) {
  (void)t;
  (void)user;
  dydt[0] = y[1];
  dydt[1] = -y[0];
  return 0;
}

static void test_nonstiff_is_dormand_prince(void **state) {
  int64_t sa[MRC_STAT_COUNT], se[MRC_STAT_COUNT];
  double ya[2], ye[2];
  int m, k;
  (void)state;
  for (m = 0; m < 2; ++m) {
    mrc_ode_options o;
    mrc_ode *ode = NULL;
    double y0[2] = {1.0, 0.0};
    assert_ok(mrc_ode_options_init(&o, sizeof o));
    o.method = m == 0 ? MRC_METHOD_AUTO : MRC_METHOD_RK45;
    o.rtol = 1e-8;
    o.atol = 1e-11;
    assert_ok(mrc_ode_create(&ode, 2, &o, NULL));
    assert_ok(mrc_ode_init(ode, osc_rhs, NULL, 0.0, y0));
    assert_ok(mrc_ode_evolve(ode, 20.0, m == 0 ? ya : ye));
    for (k = 0; k < MRC_STAT_COUNT; ++k) assert_ok(mrc_ode_stat(ode, k, m == 0 ? &sa[k] : &se[k]));
    mrc_ode_free(ode);
  }
  assert_int_equal(sa[MRC_STAT_METHOD_SWITCHES], 0);
  assert_int_equal(sa[MRC_STAT_STEPS], se[MRC_STAT_STEPS]);
  assert_int_equal(sa[MRC_STAT_RHS_CALLS], se[MRC_STAT_RHS_CALLS]);
  assert_close(ya[0], ye[0], 0.0, 0.0);
  assert_close(ya[1], ye[1], 0.0, 0.0);
  assert_close(ya[0], cos(20.0), 1e-6, 1e-7);
}

/* In the stiff phase, a restart at a time inside the last step (what a crash run does at an
 * event) continues with the implicit method: its next step needs a Jacobian. A start at an
 * earlier time begins explicit again. */
static void test_restart_keeps_phase(void **state) {
  mrc_ode_options o;
  mrc_ode *ode = NULL;
  pr_counts c = {0, 0};
  double y0 = 2.0, t = 0.0, tp, y;
  int64_t jac0, jac1, sw;
  (void)state;
  assert_ok(mrc_ode_options_init(&o, sizeof o));
  o.method = MRC_METHOD_AUTO;
  assert_ok(mrc_ode_create(&ode, 1, &o, NULL));
  assert_ok(mrc_ode_init(ode, pr_rhs, &c, 0.0, &y0));
  while (t < 2.0) {
    assert_ok(mrc_ode_step(ode, 2.0));
    assert_ok(mrc_ode_time(ode, &t));
  }
  assert_ok(mrc_ode_stat(ode, MRC_STAT_METHOD_SWITCHES, &sw));
  assert_int_equal(sw, 1);
  assert_ok(mrc_ode_last_step(ode, &tp, &t, NULL));
  assert_ok(mrc_ode_dense(ode, 0.5 * (tp + t), &y));
  assert_ok(mrc_ode_init(ode, pr_rhs, &c, 0.5 * (tp + t), &y));
  assert_ok(mrc_ode_stat(ode, MRC_STAT_JACOBIANS, &jac0));
  assert_ok(mrc_ode_step(ode, 2.5));
  assert_ok(mrc_ode_stat(ode, MRC_STAT_JACOBIANS, &jac1));
  assert_int_equal(jac1 - jac0, 1);
  y = 2.0;
  assert_ok(mrc_ode_init(ode, pr_rhs, &c, 0.0, &y));
  assert_ok(mrc_ode_step(ode, 0.5));
  assert_ok(mrc_ode_stat(ode, MRC_STAT_JACOBIANS, &jac1));
  assert_int_equal(jac1, 0);
  mrc_ode_free(ode);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_switches_on_stiff_phase),
      cmocka_unit_test(test_nonstiff_is_dormand_prince),
      cmocka_unit_test(test_restart_keeps_phase),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
