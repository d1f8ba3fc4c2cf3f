/* test_stiff.c -- crash runs with the Rosenbrock method (MRC_METHOD_RODAS) on the paper's MRA
 * networks, where the Bouc-Wen law makes the system stiff: against Dormand-Prince at a tight
 * tolerance (rtol 1e-11, the reference), the peaks the paper reports (crush, deceleration, MRA
 * force), the sampled force (which comes from the continuous extension) and their times agree to
 * the tolerance asked of RODAS, the work-energy balance holds, and RODAS needs a small fraction of
 * Dormand-Prince's steps at the same tolerance. The same holds for a Bouc-Wen exponent n = 1.5,
 * which has no closed form (the hysteresis-exact method refuses it), and for the extended model
 * with its massless series node. The integrator's counters are checked against the method's call
 * pattern (central-difference Jacobian: 2 (n + 1) right-hand side calls per step). A nearly rigid
 * structure (k2 = 1e12 N/m at the massless node) agrees with the MRA alone and takes steps set by
 * accuracy, not by the link's 1e8 /s mode. */
#include "mrc_test.h"

#include <stdlib.h>
#include <string.h>

#define MASS 873.0
#define SPEED (35.0 / 3.6)
#define T_END 0.3

typedef struct crash {
  mrc_net *net;
  int model, mass, mra; /* the model, its occupant mass node and its MRA element */
  double n_exp;         /* the Bouc-Wen exponent */
} crash;

/* The model with its 1-DoF structure (k2, c2); negative values keep the defaults. */
static crash build_structure(int model, double n_exp, double k2, double c2) {
  crash c;
  mrc_model_options mo;
  assert_ok(mrc_model_options_init(&mo, sizeof mo));
  mo.m = MASS;
  mo.speed = SPEED;
  if (k2 >= 0.0) mo.k2 = k2;
  if (c2 >= 0.0) mo.c2 = c2;
  c.model = model;
  c.n_exp = n_exp;
  assert_ok(mrc_model_build(model, &mo, NULL, &c.net));
  assert_ok(mrc_model_role_id(model, MRC_ROLE_OCCUPANT, &c.mass));
  assert_ok(mrc_model_role_id(model, MRC_ROLE_MRA, &c.mra));
  if (n_exp != 2.0) assert_ok(mrc_net_set_mra_param(c.net, c.mra, MRC_MRA_N, n_exp));
  return c;
}

static crash build(int model, double n_exp) { return build_structure(model, n_exp, -1.0, -1.0); }

/* A controller commanding a constant voltage: the same crash as the constant voltage, but the
 * network's dependence on it is the user's, so a run's Rosenbrock steps use central differences
 * (the run passes its analytic Jacobian only when every voltage is a constant or a schedule). */
static int constant_volts(double t, size_t n_nodes, const double *x, const double *v, double *volts, void *user) {
  (void)t;
  (void)n_nodes;
  (void)x;
  (void)v;
  *volts = *(const double *)user;
  return 0;
}

static mrc_result *run_with(const crash *c, int method, double rtol, double sample_dt, double t_end, int differences) {
  mrc_sim_options o;
  mrc_result *r = NULL;
  double volts = 0.0;
  if (differences) {
    assert_ok(mrc_net_get_voltage(c->net, c->mra, &volts));
    assert_ok(mrc_net_set_voltage_controller(c->net, c->mra, constant_volts, &volts));
  }
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.method = method;
  o.ode.rtol = rtol;
  o.ode.atol = rtol * 1e-3;
  o.t_end = t_end;
  o.sample_dt = sample_dt;
  assert_ok(mrc_sim_run(c->net, &o, &r));
  assert_non_null(r);
  if (differences) assert_ok(mrc_net_set_voltage(c->net, c->mra, volts));
  return r;
}

static mrc_result *run(const crash *c, int method, double rtol, double sample_dt) {
  mrc_sim_options o;
  mrc_result *r = NULL;
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.method = method;
  o.ode.rtol = rtol;
  o.ode.atol = rtol * 1e-3;
  o.t_end = T_END;
  o.sample_dt = sample_dt;
  assert_ok(mrc_sim_run(c->net, &o, &r));
  assert_non_null(r);
  return r;
}

static int64_t stat_of(const mrc_result *r, int key) {
  int64_t v = -1;
  assert_ok(mrc_result_stat(r, key, &v));
  return v;
}

/* Relative defect of the work-energy balance at t_end: the initial kinetic energy against the
 * final kinetic energy plus every element's absorbed energy (one mass node). */
static double balance(const crash *c, const mrc_result *r) {
  size_t n, iv, ie;
  int ne, i;
  double *y, ke0 = 0.5 * MASS * SPEED * SPEED, sum;
  assert_ok(mrc_net_state_size(c->net, &n));
  y = (double *)malloc(n * sizeof(double));
  assert_non_null(y);
  assert_ok(mrc_result_final_state(r, y, n));
  assert_ok(mrc_net_state_index(c->net, MRC_VAR_NODE_V, c->mass, &iv));
  sum = 0.5 * MASS * y[iv] * y[iv];
  assert_ok(mrc_net_element_count(c->net, &ne));
  for (i = 0; i < ne; i++) {
    assert_ok(mrc_net_state_index(c->net, MRC_VAR_ENERGY, i, &ie));
    sum += y[ie];
  }
  free(y);
  return fabs(sum - ke0) / ke0;
}

/* Peaks of crush, deceleration and MRA force of r against the reference, to rtol relative; their
 * times to 1e-6 s. */
static void compare_peaks(const crash *c, const mrc_result *r, const mrc_result *ref, double rtol) {
  static const int peaks[3] = {MRC_PEAK_NODE_MAX_X, MRC_PEAK_NODE_MAX_ABS_A, MRC_PEAK_ELEM_MAX_ABS_F};
  static const char *names[3] = {"crush", "deceleration", "MRA force"};
  int q;
  for (q = 0; q < 3; q++) {
    const int item = q < 2 ? c->mass : c->mra;
    double v_ref, t_ref, v, t;
    assert_ok(mrc_result_peak(ref, peaks[q], item, &v_ref, &t_ref));
    assert_ok(mrc_result_peak(r, peaks[q], item, &v, &t));
    print_message("  peak %-12s %.12g at %.9f s, reference %.12g at %.9f s: relative difference %.2e\n", names[q], v,
                  t, v_ref, t_ref, fabs(v - v_ref) / fabs(v_ref));
    assert_close(v, v_ref, rtol, 0.0);
    assert_close(t, t_ref, 0.0, 1e-6);
  }
}

/* The sampled MRA force (from the continuous extension between steps) against the reference's. */
static double force_series_error(const crash *c, const mrc_result *r, const mrc_result *ref) {
  size_t n, m, j;
  double *f, *fr, peak = 0.0, worst = 0.0;
  assert_ok(mrc_result_sample_count(r, &n));
  assert_ok(mrc_result_sample_count(ref, &m));
  assert_int_equal(n, m);
  assert_in_range(n, 101, SIZE_MAX);
  f = (double *)malloc(n * sizeof(double));
  fr = (double *)malloc(n * sizeof(double));
  assert_non_null(f);
  assert_non_null(fr);
  assert_ok(mrc_result_series(r, MRC_SERIES_ELEM_FORCE, c->mra, f, n));
  assert_ok(mrc_result_series(ref, MRC_SERIES_ELEM_FORCE, c->mra, fr, n));
  for (j = 0; j < n; j++) {
    peak = fmax(peak, fabs(fr[j]));
    worst = fmax(worst, fabs(f[j] - fr[j]));
  }
  free(f);
  free(fr);
  return worst / peak;
}

/* RODAS's counters follow its call pattern: f(t0) and the starting-step trial at init, then per
 * attempt 5 stage calls, per accepted step one call at the new state and one Jacobian, reused
 * across rejections: the network's analytic one (no right-hand side calls), or central
 * differences (2 (n_d + 1) calls, n_d the states some derivative depends on: every state but the
 * elements' absorbed energies, the run's outputs, whose columns are 0 and not evaluated); one
 * factorisation per attempt. */
static void check_counters(const crash *c, const mrc_result *r, int differences) {
  size_t n;
  int ne;
  const int64_t steps = stat_of(r, MRC_STAT_STEPS), acc = stat_of(r, MRC_STAT_ACCEPTED);
  assert_ok(mrc_net_state_size(c->net, &n));
  assert_ok(mrc_net_element_count(c->net, &ne));
  assert_int_equal(acc + stat_of(r, MRC_STAT_REJECTED), steps);
  assert_int_equal(stat_of(r, MRC_STAT_JACOBIANS), acc);
  assert_int_equal(stat_of(r, MRC_STAT_LU), steps);
  assert_int_equal(stat_of(r, MRC_STAT_RHS_CALLS),
                   2 + 5 * steps + acc + (differences ? 2 * ((int64_t)n - ne + 1) * acc : 0));
}

/* The run with the analytic Jacobian against the same run with central differences: the same
 * solution to the tolerance, and far fewer right-hand side calls. */
static void analytic_against_differences(const crash *c, double rtol) {
  mrc_result *a = run_with(c, MRC_METHOD_RODAS, rtol, 0.0, T_END, 0);
  mrc_result *d = run_with(c, MRC_METHOD_RODAS, rtol, 0.0, T_END, 1);
  print_message(" RODAS rtol %g, analytic Jacobian: %lld steps, %lld RHS calls; central differences: %lld steps, "
                "%lld RHS calls\n",
                rtol, (long long)stat_of(a, MRC_STAT_ACCEPTED), (long long)stat_of(a, MRC_STAT_RHS_CALLS),
                (long long)stat_of(d, MRC_STAT_ACCEPTED), (long long)stat_of(d, MRC_STAT_RHS_CALLS));
  compare_peaks(c, a, d, 10.0 * rtol);
  check_counters(c, a, 0);
  check_counters(c, d, 1);
  assert_lt((double)(2 * stat_of(a, MRC_STAT_RHS_CALLS)), (double)stat_of(d, MRC_STAT_RHS_CALLS));
  mrc_result_free(a);
  mrc_result_free(d);
}

/* RODAS on one network against RK45 at rtol 1e-11, at rtol 1e-6 and 1e-8; RK45 at rtol 1e-8 for
 * the step count at equal tolerance. */
static void rodas_against_rk45(const crash *c) {
  static const double tols[2] = {1e-6, 1e-8};
  mrc_result *ref = run(c, MRC_METHOD_RK45, 1e-11, 1e-3);
  mrc_result *rk45 = run(c, MRC_METHOD_RK45, 1e-8, 0.0);
  int j;
  print_message("%s, n = %g: RK45 %lld steps at rtol 1e-11, %lld at 1e-8\n", mrc_model_name(c->model), c->n_exp,
                (long long)stat_of(ref, MRC_STAT_ACCEPTED), (long long)stat_of(rk45, MRC_STAT_ACCEPTED));
  for (j = 0; j < 2; j++) {
    mrc_result *r = run(c, MRC_METHOD_RODAS, tols[j], 1e-3);
    const double df = force_series_error(c, r, ref), bal = balance(c, r);
    print_message(" RODAS rtol %g: %lld steps (%lld rejected), %lld RHS calls; sampled force within %.2e of its peak, "
                  "energy balance %.2e\n",
                  tols[j], (long long)stat_of(r, MRC_STAT_ACCEPTED), (long long)stat_of(r, MRC_STAT_REJECTED),
                  (long long)stat_of(r, MRC_STAT_RHS_CALLS), df, bal);
    /* the global error of a run at rtol is about rtol: the peaks within 10 rtol, the sampled force
     * within 100 rtol of its peak (interpolated, the continuous extension being of order 3) */
    compare_peaks(c, r, ref, 10.0 * tols[j]);
    assert_lt(df, 100.0 * tols[j]);
    assert_lt(bal, 10.0 * tols[j]);
    check_counters(c, r, 0);
    if (j == 1) assert_in_range(20 * stat_of(r, MRC_STAT_ACCEPTED), 0, stat_of(rk45, MRC_STAT_ACCEPTED) - 1);
    mrc_result_free(r);
  }
  mrc_result_free(rk45);
  mrc_result_free(ref);
}

static void test_integrated_crash(void **state) {
  crash c = build(MRC_MODEL_1DOF_INTEGRATED, 2.0);
  (void)state;
  rodas_against_rk45(&c);
  analytic_against_differences(&c, 1e-6);
  mrc_net_free(c.net);
}

/* n = 1.5: no closed form of the hysteresis, so the hysteresis-exact method refuses the network,
 * while RODAS runs it as any other. */
static void test_integrated_crash_n15(void **state) {
  crash c = build(MRC_MODEL_1DOF_INTEGRATED, 1.5);
  mrc_sim_options o;
  mrc_result *r = NULL;
  (void)state;
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.method = MRC_METHOD_RK45_HYST;
  o.t_end = T_END;
  assert_status(mrc_sim_run(c.net, &o, &r), MRC_ERR_METHOD);
  assert_null(r);
  rodas_against_rk45(&c);
  mrc_net_free(c.net);
}

/* The extended model: the MRA in series with the structure through a massless node, whose
 * velocity comes from a linear solve inside the right-hand side. */
static void test_extended_crash(void **state) {
  crash c = build(MRC_MODEL_1DOF_EXTENDED, 2.0);
  (void)state;
  rodas_against_rk45(&c);
  analytic_against_differences(&c, 1e-6);
  mrc_net_free(c.net);
}

/* A nearly rigid structure: the extended model with k2 = 1e12 N/m behind its massless series node
 * is, to within the structure's compliance (force / k2, about 1e-7 m against a crush of 1.1 m),
 * the MRA alone between the mass and the barrier, which the integrated model with k2 = c2 = 0 is
 * exactly: that run by the hysteresis-exact method at rtol 1e-10 is the reference. The link's mode
 * (k2 / c, about 1e8 /s) is what RODAS, being L-stable, may step over; a forward-difference
 * Jacobian of the energy rows (quadratic in the node's position, second derivative about
 * k2^2 / c) cut the steps to 1e-10 s instead, and the run ended at max_steps (here 100,000; by
 * default 10 million steps, 51 s of CPU). */
static void test_extended_rigid_structure(void **state) {
  crash c = build_structure(MRC_MODEL_1DOF_EXTENDED, 2.0, 1e12, -1.0);
  crash bare = build_structure(MRC_MODEL_1DOF_INTEGRATED, 2.0, 0.0, 0.0);
  mrc_result *ref = run(&bare, MRC_METHOD_RK45_HYST, 1e-10, 0.0), *r = NULL;
  mrc_sim_options o;
  (void)state;
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.method = MRC_METHOD_RODAS;
  o.ode.rtol = 1e-6;
  o.ode.atol = 1e-9;
  o.ode.max_steps = 100000;
  o.t_end = T_END;
  o.sample_dt = 0.0;
  assert_ok(mrc_sim_run(c.net, &o, &r));
  print_message("1dof_extended, k2 = 1e12: RODAS rtol 1e-6: %lld steps (%lld rejected), energy balance %.2e\n",
                (long long)stat_of(r, MRC_STAT_ACCEPTED), (long long)stat_of(r, MRC_STAT_REJECTED), balance(&c, r));
  compare_peaks(&c, r, ref, 1e-5);
  assert_lt(balance(&c, r), 1e-5);
  assert_in_range(stat_of(r, MRC_STAT_STEPS), 1, 10000);
  check_counters(&c, r, 0);
  mrc_result_free(r);
  mrc_result_free(ref);
  mrc_net_free(c.net);
  mrc_net_free(bare.net);
}

/* Stiffness switching on the paper's crash to 1.0 s in the hysteresis-exact formulation: from
 * about 0.75 s the vehicle is nearly at rest and a relaxation mode of the MRA's internal coordinate
 * (about -1,500 /s on the unloading branch) holds Dormand-Prince at h = 2.1 ms; AUTO detects that
 * and finishes with RODAS (analytic Jacobian), at the accuracy of the tight reference on both
 * peaks (1e-6) and with fewer right-hand side calls than RK45 at the same tolerance (asserted at
 * 35 and 45 km/h; at 65 and 85 km/h the tail is shorter and the run may end before the test has
 * seen 15 stability-bound steps). The table printed compares every method at rtol 1e-5, in both
 * formulations, with RODAS's Jacobian analytic and by differences. */
typedef struct tail_case {
  const char *name;
  int method, formulation, differences;
} tail_case;

static void test_auto_switches_in_the_tail(void **state) {
  static const double speeds[4] = {35.0, 45.0, 65.0, 85.0};
  static const tail_case cases[7] = {
      {"RK45, hysteresis-exact", MRC_METHOD_RK45, MRC_FORMULATION_HYSTERESIS, 0},
      {"AUTO, hysteresis-exact", MRC_METHOD_AUTO, MRC_FORMULATION_HYSTERESIS, 0},
      {"RODAS, hysteresis-exact", MRC_METHOD_RODAS, MRC_FORMULATION_HYSTERESIS, 0},
      {"RODAS (differences), hyst.", MRC_METHOD_RODAS, MRC_FORMULATION_HYSTERESIS, 1},
      {"AUTO, plain", MRC_METHOD_AUTO, MRC_FORMULATION_PLAIN, 0},
      {"RODAS, plain", MRC_METHOD_RODAS, MRC_FORMULATION_PLAIN, 0},
      {"RODAS (differences), plain", MRC_METHOD_RODAS, MRC_FORMULATION_PLAIN, 1},
  };
  int k;
  (void)state;
  for (k = 0; k < 4; ++k) {
    mrc_model_options mo;
    crash c;
    mrc_sim_options o;
    mrc_result *ref = NULL;
    int64_t rhs[7];
    double v_ref[2];
    int q, m;
    assert_ok(mrc_model_options_init(&mo, sizeof mo));
    mo.speed = speeds[k] / 3.6;
    assert_ok(mrc_model_build(MRC_MODEL_1DOF_INTEGRATED, &mo, NULL, &c.net));
    assert_ok(mrc_model_role_id(MRC_MODEL_1DOF_INTEGRATED, MRC_ROLE_OCCUPANT, &c.mass));
    assert_ok(mrc_model_role_id(MRC_MODEL_1DOF_INTEGRATED, MRC_ROLE_MRA, &c.mra));
    assert_ok(mrc_sim_options_init(&o, sizeof o));
    o.formulation = MRC_FORMULATION_HYSTERESIS;
    o.ode.rtol = 1e-12;
    o.ode.atol = 1e-15;
    o.t_end = 1.0;
    o.sample_dt = 0.0;
    o.peaks = ((int64_t)1 << MRC_PEAK_NODE_MAX_X) | ((int64_t)1 << MRC_PEAK_NODE_MAX_ABS_A);
    assert_ok(mrc_sim_run(c.net, &o, &ref));
    assert_ok(mrc_result_peak(ref, MRC_PEAK_NODE_MAX_X, c.mass, &v_ref[0], NULL));
    assert_ok(mrc_result_peak(ref, MRC_PEAK_NODE_MAX_ABS_A, c.mass, &v_ref[1], NULL));
    print_message("1dof_integrated, %g km/h, 0 to 1.0 s, rtol 1e-5 (atol 1e-8); peaks against RK45 at rtol 1e-12\n",
                  speeds[k]);
    for (m = 0; m < 7; ++m) {
      mrc_result *r;
      double err[2];
      double volts = 0.0;
      if (cases[m].differences) {
        assert_ok(mrc_net_get_voltage(c.net, c.mra, &volts));
        assert_ok(mrc_net_set_voltage_controller(c.net, c.mra, constant_volts, &volts));
      }
      o.formulation = cases[m].formulation;
      o.ode.method = cases[m].method;
      o.ode.rtol = 1e-5;
      o.ode.atol = 1e-8;
      assert_ok(mrc_sim_run(c.net, &o, &r));
      if (cases[m].differences) assert_ok(mrc_net_set_voltage(c.net, c.mra, volts));
      for (q = 0; q < 2; ++q) {
        double v;
        assert_ok(mrc_result_peak(r, q == 0 ? MRC_PEAK_NODE_MAX_X : MRC_PEAK_NODE_MAX_ABS_A, c.mass, &v, NULL));
        err[q] = fabs(v - v_ref[q]) / v_ref[q];
        assert_le(err[q], 1e-6);
      }
      rhs[m] = stat_of(r, MRC_STAT_RHS_CALLS);
      print_message("  %-28s %6lld steps (%4lld rejected) %7lld RHS calls %5lld Jacobians %2lld switches; "
                    "peak crush %.1e, deceleration %.1e\n",
                    cases[m].name, (long long)stat_of(r, MRC_STAT_STEPS), (long long)stat_of(r, MRC_STAT_REJECTED),
                    (long long)rhs[m], (long long)stat_of(r, MRC_STAT_JACOBIANS),
                    (long long)stat_of(r, MRC_STAT_METHOD_SWITCHES), err[0], err[1]);
      if (m == 1 && k < 2) {
        assert_ge((double)stat_of(r, MRC_STAT_METHOD_SWITCHES), 1.0);
        assert_gt((double)stat_of(r, MRC_STAT_JACOBIANS), 0.0);
      }
      mrc_result_free(r);
    }
    /* AUTO never costs more than RK45, and fewer where it switched; in the plain formulation,
     * stiff at every reversal, it stays within twice RODAS's calls (a stiff phase judged not to
     * pay must not keep the explicit method at a stability-bound step that has since shrunk);
     * the analytic Jacobian takes under half the calls of the differences */
    assert_le((double)rhs[4], 2.0 * (double)rhs[5]);
    assert_le((double)rhs[1], (double)rhs[0]);
    if (k < 2) assert_lt((double)rhs[1], (double)rhs[0]);
    assert_lt((double)(2 * rhs[2]), (double)rhs[3]);
    assert_lt((double)(2 * rhs[5]), (double)rhs[6]);
    mrc_result_free(ref);
    mrc_net_free(c.net);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_integrated_crash),
      cmocka_unit_test(test_integrated_crash_n15),
      cmocka_unit_test(test_extended_crash),
      cmocka_unit_test(test_extended_rigid_structure),
      cmocka_unit_test(test_auto_switches_in_the_tail),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
