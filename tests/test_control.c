/* test_control.c -- voltage control of an MRA element in crash runs (MRC_METHOD_RK45_HYST) on the
 * 2-DoF integrated-M1 model: a controller returning a constant reproduces the constant-voltage run;
 * a controller implementing a schedule's voltage step reproduces the scheduled run; the closed-loop
 * law of examples/control_law.h keeps the front crush within its budget where 0 V does not; the
 * work-energy balance holds under that controller; a negative return aborts with MRC_ERR_CALLBACK
 * and a message naming the element; a positive return rejects the step, which is then retried. */
#include "mrc_test.h"

#include <string.h>

#include "control_law.h"

#define MODEL MRC_MODEL_2DOF_INTEGRATED_M1

typedef struct peaks {
  double occupant_x, occupant_a, front_x, mra_f;
} peaks;

static mrc_net *build(double kmh, double volts, mrc_model_options *o) {
  mrc_net *net = NULL;
  assert_ok(mrc_model_options_init(o, sizeof *o));
  o->speed = kmh / 3.6;
  o->voltage = volts;
  assert_ok(mrc_model_build(MODEL, o, NULL, &net));
  return net;
}

static int mra_id(void) {
  int id;
  assert_ok(mrc_model_role_id(MODEL, MRC_ROLE_MRA, &id));
  return id;
}

static void sim_options(mrc_sim_options *so, double rtol) {
  assert_ok(mrc_sim_options_init(so, sizeof *so));
  so->ode.method = MRC_METHOD_RK45_HYST;
  so->ode.rtol = rtol;
  so->t_end = 1.0;
  so->sample_dt = 0.0;
}

static mrc_result *run(mrc_net *net, double rtol, peaks *p) {
  mrc_sim_options so;
  mrc_result *r = NULL;
  int occupant, front;
  sim_options(&so, rtol);
  assert_ok(mrc_sim_run(net, &so, &r));
  assert_ok(mrc_model_role_id(MODEL, MRC_ROLE_OCCUPANT, &occupant));
  assert_ok(mrc_model_role_id(MODEL, MRC_ROLE_FRONT, &front));
  assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, occupant, &p->occupant_x, NULL));
  assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_A, occupant, &p->occupant_a, NULL));
  assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, front, &p->front_x, NULL));
  assert_ok(mrc_result_peak(r, MRC_PEAK_ELEM_MAX_ABS_F, mra_id(), &p->mra_f, NULL));
  return r;
}

static void assert_peaks_close(const peaks *a, const peaks *b, double rtol) {
  assert_close(a->occupant_x, b->occupant_x, rtol, 0.0);
  assert_close(a->occupant_a, b->occupant_a, rtol, 0.0);
  assert_close(a->front_x, b->front_x, rtol, 0.0);
  assert_close(a->mra_f, b->mra_f, rtol, 0.0);
}

static int constant_controller(double t, size_t n, const double *x, const double *v, double *volts, void *user) {
  (void)t, (void)n, (void)x, (void)v;
  *volts = *(const double *)user;
  return 0;
}

/* A controller returning a constant is the constant-voltage run: the same right-hand side at every
 * evaluation, so the same steps and peaks. */
static void test_constant_controller_matches_constant_voltage(void **state) {
  double volts = 1.7;
  mrc_model_options o;
  peaks pc, pk;
  mrc_net *net = build(65.0, volts, &o);
  mrc_result_free(run(net, 1e-8, &pc));
  mrc_net_free(net);
  net = build(65.0, 0.0, &o);
  assert_ok(mrc_net_set_voltage_controller(net, mra_id(), constant_controller, &volts));
  mrc_result_free(run(net, 1e-8, &pk));
  mrc_net_free(net);
  assert_peaks_close(&pk, &pc, 1e-9);
  (void)state;
}

/* The step of the schedule below, as a function of time: 0 V, then a ramp to 2.25 V over
 * 0.5 ms from t = 20 ms (a schedule is piecewise linear, so a step is a steep ramp). */
static const double step_t[2] = {0.020, 0.0205};
static const double step_v[2] = {0.0, 2.25};

static int step_controller(double t, size_t n, const double *x, const double *v, double *volts, void *user) {
  (void)n, (void)x, (void)v, (void)user;
  if (t <= step_t[0])
    *volts = step_v[0];
  else if (t >= step_t[1])
    *volts = step_v[1];
  else
    *volts = step_v[0] + (step_v[1] - step_v[0]) * (t - step_t[0]) / (step_t[1] - step_t[0]);
  return 0;
}

/* The scheduled step and the controller implementing it are the same command v(t); the filtered
 * voltage u of eq 7 is continuous across the step, so the integrator resolves it either way and the
 * runs agree to the accuracy of the integration (rtol 1e-11 here, compared at 1e-8). The step must
 * also matter: the peaks differ from the 0 V run by far more than that. */
static void test_schedule_step_matches_controller_step(void **state) {
  mrc_model_options o;
  peaks ps, pk, p0;
  mrc_net *net = build(65.0, 0.0, &o);
  mrc_result_free(run(net, 1e-11, &p0));
  assert_ok(mrc_net_set_voltage_schedule(net, mra_id(), step_t, step_v, 2));
  mrc_result_free(run(net, 1e-11, &ps));
  mrc_net_free(net);
  net = build(65.0, 0.0, &o);
  assert_ok(mrc_net_set_voltage_controller(net, mra_id(), step_controller, NULL));
  mrc_result_free(run(net, 1e-11, &pk));
  mrc_net_free(net);
  assert_peaks_close(&pk, &ps, 1e-8);
  assert_gt(fabs(ps.front_x - p0.front_x), 1e-3 * p0.front_x);
  (void)state;
}

/* At 65 km/h with a 0.53 m budget, constant 0 V overruns it (front crush 0.542 m) and the law of
 * control_law.h, starting from 0 V, stays within it. */
static void test_closed_loop_law_keeps_budget(void **state) {
  const double budget = 0.53;
  mrc_model_options o;
  front_budget_law law;
  peaks p0, pk;
  mrc_net *net = build(65.0, 0.0, &o);
  mrc_result_free(run(net, 1e-8, &p0));
  assert_ok(front_budget_law_init(&law, net, &o, budget, 0.0, 2.25, 0.1));
  assert_ok(mrc_net_set_voltage_controller(net, mra_id(), front_budget_controller, &law));
  mrc_result_free(run(net, 1e-8, &pk));
  mrc_net_free(net);
  assert_gt(p0.front_x, budget);
  assert_le(pk.front_x, budget);
  (void)state;
}

/* Work-energy balance at t_end under the closed-loop law: the kinetic energy at impact equals the
 * kinetic energy left plus every element's absorbed energy (each integrated as a state, int f ddot
 * dt, which for springs includes what they store). */
static void test_energy_balance_under_controller(void **state) {
  mrc_model_options o;
  front_budget_law law;
  peaks p;
  size_t n, iv, ie, k;
  int nodes, elems, i, kind;
  double y[64], ke0, ke = 0.0, absorbed = 0.0;
  mrc_net *net = build(85.0, 0.0, &o);
  mrc_result *r;
  assert_ok(front_budget_law_init(&law, net, &o, 0.60, 0.0, 2.25, 0.1));
  assert_ok(mrc_net_set_voltage_controller(net, mra_id(), front_budget_controller, &law));
  r = run(net, 1e-8, &p);
  assert_ok(mrc_net_state_size(net, &n));
  assert_true(n <= sizeof y / sizeof y[0]);
  assert_ok(mrc_result_final_state(r, y, n));
  assert_ok(mrc_net_node_count(net, &nodes));
  assert_ok(mrc_net_element_count(net, &elems));
  ke0 = 0.5 * (o.m1 + o.m2) * o.speed * o.speed;
  for (i = 0; i < nodes; i++) {
    assert_ok(mrc_net_node_kind(net, i, &kind));
    if (kind != MRC_NODE_MASS) continue;
    assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_V, i, &iv));
    ke += 0.5 * (i == law.front ? o.m1 : o.m2) * y[iv] * y[iv];
  }
  for (k = 0; k < (size_t)elems; k++) {
    assert_ok(mrc_net_state_index(net, MRC_VAR_ENERGY, (int)k, &ie));
    absorbed += y[ie];
  }
  assert_gt(absorbed, 0.5 * ke0); /* the crash is over: most of it is absorbed */
  assert_close(ke + absorbed, ke0, 1e-8, 0.0);
  mrc_result_free(r);
  mrc_net_free(net);
  (void)state;
}

typedef struct failing {
  int calls_left; /* calls before it fails */
  int code;       /* what it then returns */
  int failures;   /* how many times it failed */
  int calls;
} failing;

static int failing_controller(double t, size_t n, const double *x, const double *v, double *volts, void *user) {
  failing *f = (failing *)user;
  (void)t, (void)n, (void)x, (void)v;
  f->calls++;
  if (f->calls_left-- == 0) {
    /* a command the library must not use: were it taken, the crash would change beyond recognition */
    *volts = 1e6;
    f->failures++;
    return f->code;
  }
  *volts = 2.25;
  return 0;
}

static void test_negative_return_aborts(void **state) {
  mrc_model_options o;
  mrc_sim_options so;
  mrc_result *r = NULL;
  failing f = {50, -3, 0, 0};
  char expected[64];
  mrc_net *net = build(65.0, 0.0, &o);
  assert_ok(mrc_net_set_voltage_controller(net, mra_id(), failing_controller, &f));
  sim_options(&so, 1e-8);
  assert_status(mrc_sim_run(net, &so, &r), MRC_ERR_CALLBACK);
  assert_null(r);
  assert_int_equal(f.failures, 1);
  snprintf(expected, sizeof expected, "MRA element %d", mra_id());
  assert_non_null(strstr(mrc_net_errmsg(net), expected));
  assert_non_null(strstr(mrc_net_errmsg(net), "returned -3"));
  mrc_net_free(net);
  (void)state;
}

/* A positive return once, in the middle of the run, rejects that step (the voltage written with it
 * is not used); the retry with a smaller step succeeds, and the run ends with the peaks of the same
 * run without the refusal to the accuracy of the integration (its steps differ after the refusal,
 * so the rejected-step counts are not comparable). */
static void test_positive_return_retries(void **state) {
  mrc_model_options o;
  failing f = {50, 1, 0, 0}, never = {-1, 1, 0, 0};
  peaks pf, pn;
  int64_t rej_f;
  mrc_result *r;
  mrc_net *net = build(65.0, 0.0, &o);
  assert_ok(mrc_net_set_voltage_controller(net, mra_id(), failing_controller, &never));
  mrc_result_free(run(net, 1e-8, &pn));
  assert_ok(mrc_net_set_voltage_controller(net, mra_id(), failing_controller, &f));
  r = run(net, 1e-8, &pf);
  assert_ok(mrc_result_stat(r, MRC_STAT_REJECTED, &rej_f));
  mrc_result_free(r);
  mrc_net_free(net);
  assert_int_equal(never.failures, 0);
  assert_int_equal(f.failures, 1);
  assert_true(f.calls > 51);
  assert_true(rej_f >= 1);
  assert_peaks_close(&pf, &pn, 1e-6);
  (void)state;
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_constant_controller_matches_constant_voltage),
      cmocka_unit_test(test_schedule_step_matches_controller_step),
      cmocka_unit_test(test_closed_loop_law_keeps_budget),
      cmocka_unit_test(test_energy_balance_under_controller),
      cmocka_unit_test(test_negative_return_aborts),
      cmocka_unit_test(test_positive_return_retries),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
