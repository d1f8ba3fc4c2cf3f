/* test_ode.c -- the generic integrators against independent truth: closed-form solutions of
 * y' = lambda y, the harmonic oscillator and the logistic equation; RK4's exact amplification
 * polynomial and its fourth-order convergence of both the solution and the Hermite dense output;
 * RK45's global error tracking its tolerance and its continuous extension between steps; RODAS on
 * stiff problems (Prothero-Robinson in closed form, Robertson against Dormand-Prince, van der Pol
 * at mu = 1000 against a tight reference), its L-stability, its convergence orders (solution,
 * local step, continuous extension, and the extension's lower order in the stiff limit), its
 * difference Jacobian against the analytic one and on a nearly rigid link in closed form,
 * singular stage matrices and the Jacobian callback's return codes; the right-hand side call
 * pattern of each method; the statistics; every failure path with its status code, the time it
 * reports and the state it leaves, a persistent failure ending at once at the step floor; a
 * finite positive first step when the norms overflow; calls from inside the callbacks refused;
 * option validation and versioning; exact landing on output times; no allocation after creation;
 * and the private dense save/eval functions used by the crash-run layer. */
#include "mrc_test.h"

#include "ode_impl.h"

#include <float.h>
#include <stdlib.h>
#include <string.h>

static const double PI = 3.14159265358979323846;

/* ---- right-hand sides ---------------------------------------------------------------------- */
/* y_i' = lambda_i y_i: y_i(t) = y_i(0) exp(lambda_i t); the lambda list ends with a 0 */
typedef struct {
  const double *lambda;
  long calls;
} linear_ctx;

static int rhs_linear(double t, const double *y, double *dydt, void *user) {
  linear_ctx *c = (linear_ctx *)user;
  size_t i;
  (void)t;
  c->calls++;
  for (i = 0; c->lambda[i] != 0.0; ++i) dydt[i] = c->lambda[i] * y[i];
  return 0;
}

/* x'' = -w^2 x as (x, v): x = cos(w t), v = -w sin(w t) from (1, 0) */
static int rhs_oscillator(double t, const double *y, double *dydt, void *user) {
  const double w = *(const double *)user;
  (void)t;
  dydt[0] = y[1];
  dydt[1] = -w * w * y[0];
  return 0;
}

/* four uncoupled copies of the oscillator */
static int rhs_oscillators4(double t, const double *y, double *dydt, void *user) {
  int i;
  for (i = 0; i < 4; ++i) rhs_oscillator(t, y + 2 * i, dydt + 2 * i, user);
  return 0;
}

static void oscillator_exact(double w, double t, double *y) {
  y[0] = cos(w * t);
  y[1] = -w * sin(w * t);
}

/* y' = y (1 - y): y = 1 / (1 + (1/y0 - 1) exp(-t)) */
static int rhs_logistic(double t, const double *y, double *dydt, void *user) {
  (void)t;
  (void)user;
  dydt[0] = y[0] * (1.0 - y[0]);
  return 0;
}

static double logistic_exact(double y0, double t) { return 1.0 / (1.0 + (1.0 / y0 - 1.0) * exp(-t)); }

/* y' = -y with a right-hand side that misbehaves on demand: from stage time `after` on it
 * returns `code` (> 0 reject, < 0 abort) or, with code 0, a NaN derivative; with `guard_negative`
 * it does so whenever the stage state is negative instead (a physical constraint). */
typedef struct {
  double after;
  int code;
  int guard_negative;
} faulty_ctx;

static int rhs_faulty(double t, const double *y, double *dydt, void *user) {
  const faulty_ctx *c = (const faulty_ctx *)user;
  const int bad = c->guard_negative ? y[0] < 0.0 : t > c->after;
  if (bad) {
    if (c->code != 0) return c->code;
    dydt[0] = NAN;
    return 0;
  }
  dydt[0] = -y[0];
  return 0;
}

/* A derivative so large that the RK4 combination overflows: the new state is not finite. */
static int rhs_huge(double t, const double *y, double *dydt, void *user) {
  (void)t;
  (void)y;
  (void)user;
  dydt[0] = 1e308;
  return 0;
}

/* ---- helpers ------------------------------------------------------------------------------- */
/* The methods mrc_ode runs, in id order: RK4, RK45, RODAS (RK45_HYST, 3, needs a network). */
static int next_method(int method) { return method == MRC_METHOD_RK45 ? MRC_METHOD_RODAS : method + 1; }

static mrc_ode *make(int method, double rtol, double atol, double h, size_t n) {
  mrc_ode_options o;
  mrc_ode *ode = NULL;
  assert_ok(mrc_ode_options_init(&o, sizeof o));
  o.method = method;
  o.rtol = rtol;
  o.atol = atol;
  o.h = h;
  assert_ok(mrc_ode_create(&ode, n, &o, NULL));
  assert_non_null(ode);
  return ode;
}

static int64_t stat_of(const mrc_ode *ode, int key) {
  int64_t v = -1;
  assert_ok(mrc_ode_stat(ode, key, &v));
  return v;
}

static double time_of(const mrc_ode *ode) {
  double t = NAN;
  assert_ok(mrc_ode_time(ode, &t));
  return t;
}

/* The failure message must name the current time, formatted as the library does. */
static void assert_message_has_time(const mrc_ode *ode, const char *what) {
  char needle[64];
  const char *msg = mrc_ode_errmsg(ode);
  snprintf(needle, sizeof needle, "t = %.12g", time_of(ode));
  if (strstr(msg, needle) == NULL || strstr(msg, what) == NULL) {
    print_error("errmsg \"%s\" lacks \"%s\" or \"%s\"\n", msg, needle, what);
    fail();
  }
}

/* Global error of the oscillator integrated to t_end. */
static double oscillator_error(int method, double tol, double h, double t_end) {
  double w = 1.0, y[2] = {1.0, 0.0}, ex[2];
  mrc_ode *ode = make(method, tol, tol, h, 2);
  assert_ok(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y));
  assert_ok(mrc_ode_evolve(ode, t_end, y));
  oscillator_exact(w, t_end, ex);
  mrc_ode_free(ode);
  return fmax(fabs(y[0] - ex[0]), fabs(y[1] - ex[1]));
}

/* ---- options ------------------------------------------------------------------------------- */
static void test_options_defaults_and_versioning(void **state) {
  mrc_ode_options o;
  struct {
    mrc_ode_options o;
    double future[3];
  } longer;
  mrc_ode *ode = NULL;
  (void)state;
  assert_ok(mrc_ode_options_init(&o, sizeof o));
  assert_int_equal(o.size, sizeof o);
  assert_int_equal(o.method, MRC_METHOD_RK45);
  assert_close(o.rtol, 1e-6, 0.0, 0.0);
  assert_close(o.atol, 1e-9, 0.0, 0.0);
  assert_close(o.h, 0.0, 0.0, 0.0);
  assert_close(o.hmin, 0.0, 0.0, 0.0);
  assert_close(o.hmax, 0.0, 0.0, 0.0);
  assert_true(o.max_steps == 10000000);
  assert_status(mrc_ode_options_init(NULL, sizeof o), MRC_ERR_NULL);
  assert_status(mrc_ode_options_init(&o, 0), MRC_ERR_SIZE);
  assert_status(mrc_ode_options_init(&o, sizeof o - sizeof(int64_t)), MRC_ERR_SIZE);

  /* a caller built against a later, longer layout: accepted, only the known prefix is read */
  assert_ok(mrc_ode_options_init(&longer.o, sizeof longer));
  assert_int_equal(longer.o.size, sizeof longer);
  assert_close(longer.future[0], 0.0, 0.0, 0.0);
  assert_close(longer.future[2], 0.0, 0.0, 0.0);
  longer.future[0] = NAN;
  assert_ok(mrc_ode_create(&ode, 3, &longer.o, NULL));
  mrc_ode_free(ode);

  /* size too small or zero */
  o.size = 0;
  assert_status(mrc_ode_create(&ode, 1, &o, NULL), MRC_ERR_SIZE);
  assert_null(ode);
  o.size = offsetof(mrc_ode_options, hmax);
  assert_status(mrc_ode_create(&ode, 1, &o, NULL), MRC_ERR_SIZE);
  {
    char err[MRC_ERRMSG_CAP];
    assert_status(mrc__ode_check_options(&o, err), MRC_ERR_SIZE);
    assert_non_null(strstr(err, "size"));
  }
  /* NULL options: the defaults */
  assert_ok(mrc_ode_create(&ode, 2, NULL, NULL));
  mrc_ode_free(ode);
  mrc_ode_free(NULL);
}

static void test_create_rejects_bad_options(void **state) {
  struct {
    const char *what;
    int method;
    double rtol, atol, h, hmin, hmax;
    int64_t max_steps;
    int code;
  } cases[] = {
      {"unknown method 0", 0, 1e-6, 1e-9, 0, 0, 0, 10, MRC_ERR_METHOD},
      {"RK45_HYST, a crash-run method only", MRC_METHOD_RK45_HYST, 1e-6, 1e-9, 0, 0, 0, 10, MRC_ERR_METHOD},
      {"unknown method 6", 6, 1e-6, 1e-9, 0, 0, 0, 10, MRC_ERR_METHOD},
      {"rtol < 0", MRC_METHOD_RK45, -1e-6, 1e-9, 0, 0, 0, 10, MRC_ERR_VALUE},
      {"atol < 0", MRC_METHOD_RK45, 1e-6, -1e-9, 0, 0, 0, 10, MRC_ERR_VALUE},
      {"both tolerances 0", MRC_METHOD_RK45, 0, 0, 0, 0, 0, 10, MRC_ERR_VALUE},
      {"RODAS, both tolerances 0", MRC_METHOD_RODAS, 0, 0, 0, 0, 0, 10, MRC_ERR_VALUE},
      {"rtol NaN", MRC_METHOD_RK45, NAN, 1e-9, 0, 0, 0, 10, MRC_ERR_VALUE},
      {"atol inf", MRC_METHOD_RK45, 1e-6, INFINITY, 0, 0, 0, 10, MRC_ERR_VALUE},
      {"RK4 without h", MRC_METHOD_RK4, 1e-6, 1e-9, 0, 0, 0, 10, MRC_ERR_VALUE},
      {"h < 0", MRC_METHOD_RK45, 1e-6, 1e-9, -1e-3, 0, 0, 10, MRC_ERR_VALUE},
      {"h NaN", MRC_METHOD_RK4, 1e-6, 1e-9, NAN, 0, 0, 10, MRC_ERR_VALUE},
      {"hmin > hmax", MRC_METHOD_RK45, 1e-6, 1e-9, 0, 1e-2, 1e-3, 10, MRC_ERR_VALUE},
      {"hmin < 0", MRC_METHOD_RK45, 1e-6, 1e-9, 0, -1e-3, 0, 10, MRC_ERR_VALUE},
      {"hmax inf", MRC_METHOD_RK45, 1e-6, 1e-9, 0, 0, INFINITY, 10, MRC_ERR_VALUE},
      {"h > hmax", MRC_METHOD_RK45, 1e-6, 1e-9, 1.0, 0, 0.5, 10, MRC_ERR_VALUE},
      {"h < hmin", MRC_METHOD_RK4, 1e-6, 1e-9, 1e-3, 1e-2, 0, 10, MRC_ERR_VALUE},
      {"max_steps 0", MRC_METHOD_RK45, 1e-6, 1e-9, 0, 0, 0, 0, MRC_ERR_VALUE},
  };
  size_t i;
  mrc_ode *ode = NULL;
  mrc_ode_options o;
  (void)state;
  for (i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
    char err[MRC_ERRMSG_CAP];
    assert_ok(mrc_ode_options_init(&o, sizeof o));
    o.method = cases[i].method;
    o.rtol = cases[i].rtol;
    o.atol = cases[i].atol;
    o.h = cases[i].h;
    o.hmin = cases[i].hmin;
    o.hmax = cases[i].hmax;
    o.max_steps = cases[i].max_steps;
    ode = (mrc_ode *)&o; /* must be reset to NULL on failure */
    if (mrc_ode_create(&ode, 2, &o, NULL) != cases[i].code) {
      print_error("case \"%s\" did not give %s\n", cases[i].what, mrc_status_name(cases[i].code));
      fail();
    }
    assert_null(ode);
    assert_status(mrc__ode_check_options(&o, err), cases[i].code);
    assert_true(strlen(err) > 0);
  }
  /* RK4 ignores the tolerances' joint condition; RK45 accepts a pure relative tolerance */
  assert_ok(mrc_ode_options_init(&o, sizeof o));
  o.method = MRC_METHOD_RK4;
  o.h = 0.1;
  o.rtol = 0.0;
  o.atol = 0.0;
  assert_ok(mrc_ode_create(&ode, 1, &o, NULL));
  mrc_ode_free(ode);
  o.method = MRC_METHOD_RK45;
  o.rtol = 1e-6;
  assert_ok(mrc_ode_create(&ode, 1, &o, NULL));
  mrc_ode_free(ode);
  assert_status(mrc_ode_create(NULL, 1, &o, NULL), MRC_ERR_NULL);
  assert_status(mrc_ode_create(&ode, 0, &o, NULL), MRC_ERR_ARG);
  assert_null(ode);
  assert_status(mrc__ode_check_options(NULL, NULL), MRC_ERR_NULL);
}

/* ---- accuracy against closed forms --------------------------------------------------------- */
static void test_rk45_exponential(void **state) {
  /* a growing and two decaying modes; atol small, so the error is relative */
  const double lambda[4] = {1.0, -2.0, -0.3, 0.0};
  linear_ctx c = {lambda, 0};
  double y[3] = {1.0, 2.0, -0.5}, y0[3];
  const double t_end = 3.0, tol = 1e-8;
  size_t i;
  mrc_ode *ode = make(MRC_METHOD_RK45, tol, 1e-14, 0.0, 3);
  (void)state;
  memcpy(y0, y, sizeof y);
  assert_ok(mrc_ode_init(ode, rhs_linear, &c, 0.0, y));
  assert_ok(mrc_ode_evolve(ode, t_end, y));
  for (i = 0; i < 3; ++i) {
    const double ex = y0[i] * exp(lambda[i] * t_end);
    assert_close(y[i], ex, 100.0 * tol, 0.0);
  }
  assert_int_equal(c.calls, stat_of(ode, MRC_STAT_RHS_CALLS));
  mrc_ode_free(ode);
}

static void test_rk45_oscillator(void **state) {
  /* ten periods of a 3 rad/s oscillator: phase error would accumulate if the method drifted */
  double w = 3.0, y[2] = {1.0, 0.0}, ex[2];
  const double t_end = 10.0 * 2.0 * PI / 3.0, tol = 1e-9;
  mrc_ode *ode = make(MRC_METHOD_RK45, tol, tol, 0.0, 2);
  (void)state;
  assert_ok(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y));
  assert_ok(mrc_ode_evolve(ode, t_end, y));
  oscillator_exact(w, t_end, ex);
  assert_close(y[0], ex[0], 0.0, 100.0 * tol);
  assert_close(y[1], ex[1], 0.0, 100.0 * w * tol);
  /* energy x^2 + v^2/w^2 = 1 */
  assert_close(y[0] * y[0] + y[1] * y[1] / (w * w), 1.0, 0.0, 100.0 * tol);
  mrc_ode_free(ode);
}

/* RK45's global error follows its tolerance and stays within 100x of it. The step is chosen from
 * the 4th-order estimate, h ~ tol^(1/5), and the 5th-order solution is propagated, so the global
 * error goes like h^5 ~ tol: a 1000x tighter tolerance should give about 1000x less error. The
 * window [10, 10000] around that admits the usual imperfect proportionality, and fails for a
 * controller that ignores the tolerance or a method of the wrong order. */
static void test_rk45_error_tracks_tolerance(void **state) {
  const double tols[2] = {1e-5, 1e-8};
  double err_osc[2], err_log[2];
  int j;
  (void)state;
  for (j = 0; j < 2; ++j) {
    double y = 0.1;
    mrc_ode *ode = make(MRC_METHOD_RK45, tols[j], tols[j], 0.0, 1);
    err_osc[j] = oscillator_error(MRC_METHOD_RK45, tols[j], 0.0, 20.0);
    assert_ok(mrc_ode_init(ode, rhs_logistic, NULL, 0.0, &y));
    assert_ok(mrc_ode_evolve(ode, 8.0, &y));
    err_log[j] = fabs(y - logistic_exact(0.1, 8.0));
    mrc_ode_free(ode);
    assert_lt(err_osc[j], 100.0 * tols[j]);
    assert_lt(err_log[j], 100.0 * tols[j]);
  }
  print_message("oscillator errors %.3g %.3g, logistic errors %.3g %.3g\n", err_osc[0], err_osc[1], err_log[0],
                err_log[1]);
  assert_gt(err_osc[0] / err_osc[1], 10.0);
  assert_lt(err_osc[0] / err_osc[1], 10000.0);
  assert_gt(err_log[0] / err_log[1], 10.0);
  assert_lt(err_log[0] / err_log[1], 10000.0);
}

/* The continuous extension between steps is as accurate as the steps themselves. */
static void test_rk45_dense_between_steps(void **state) {
  double w = 2.0, y[2] = {1.0, 0.0}, yd[2], ex[2], t_prev, t, worst_dense = 0.0, worst_ends = 0.0;
  const double tol = 1e-7;
  int steps = 0, j;
  mrc_ode *ode = make(MRC_METHOD_RK45, tol, tol, 0.0, 2);
  (void)state;
  assert_ok(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y));
  assert_status(mrc_ode_dense(ode, 0.0, yd), MRC_ERR_STATE);
  while (time_of(ode) < 6.0) {
    assert_ok(mrc_ode_step(ode, 6.0));
    assert_ok(mrc_ode_last_step(ode, &t_prev, &t, NULL));
    assert_ok(mrc_ode_state(ode, y));
    oscillator_exact(w, t, ex);
    worst_ends = fmax(worst_ends, fmax(fabs(y[0] - ex[0]), fabs(y[1] - ex[1]) / w));
    for (j = 1; j < 8; ++j) {
      const double tj = t_prev + (t - t_prev) * j / 8.0;
      assert_ok(mrc_ode_dense(ode, tj, yd));
      oscillator_exact(w, tj, ex);
      worst_dense = fmax(worst_dense, fmax(fabs(yd[0] - ex[0]), fabs(yd[1] - ex[1]) / w));
    }
    /* the ends of the interpolant are the step's own end points */
    assert_ok(mrc_ode_dense(ode, t, yd));
    assert_close(yd[0], y[0], 1e-14, 1e-15);
    assert_close(yd[1], y[1], 1e-14, 1e-15);
    steps++;
  }
  print_message("%d steps, worst error at steps %.3g, between steps %.3g\n", steps, worst_ends, worst_dense);
  assert_true(steps > 20);
  assert_lt(worst_dense, 100.0 * tol);
  /* interpolation adds no more than a few times the step error */
  assert_lt(worst_dense, 5.0 * worst_ends);
  mrc_ode_free(ode);
}

/* One RK4 step on y' = lambda y multiplies by R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, z = h lambda. */
static void test_rk4_amplification_polynomial(void **state) {
  const double lambda[2] = {-1.7, 0.0};
  linear_ctx c = {lambda, 0};
  const double h = 0.05;
  const double z = h * lambda[0];
  const double R = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
  double y = 1.0;
  mrc_ode *ode = make(MRC_METHOD_RK4, 0, 0, h, 1);
  (void)state;
  assert_ok(mrc_ode_init(ode, rhs_linear, &c, 0.0, &y));
  assert_ok(mrc_ode_evolve(ode, 20 * h, &y));
  assert_int_equal(stat_of(ode, MRC_STAT_ACCEPTED), 20);
  assert_close(y, pow(R, 20.0), 1e-13, 0.0);
  /* and it approximates the true solution to O(h^4) */
  assert_close(y, exp(lambda[0] * 20 * h), 1e-6, 0.0);
  mrc_ode_free(ode);
}

/* Halving h divides RK4's global error by about 2^4 = 16. */
static void test_rk4_fourth_order(void **state) {
  const double e1 = oscillator_error(MRC_METHOD_RK4, 0, 0.1, 5.0);
  const double e2 = oscillator_error(MRC_METHOD_RK4, 0, 0.05, 5.0);
  const double e3 = oscillator_error(MRC_METHOD_RK4, 0, 0.025, 5.0);
  (void)state;
  print_message("RK4 errors %.4g %.4g %.4g, ratios %.3f %.3f\n", e1, e2, e3, e1 / e2, e2 / e3);
  assert_gt(e1 / e2, 14.0);
  assert_lt(e1 / e2, 18.0);
  assert_gt(e2 / e3, 14.0);
  assert_lt(e2 / e3, 18.0);
}

/* Largest error of RK4's cubic Hermite dense output at interior points of every step. */
static double rk4_dense_error(double h) {
  double w = 1.0, y[2] = {1.0, 0.0}, yd[2], ex[2], t_prev, t, worst = 0.0;
  int j;
  mrc_ode *ode = make(MRC_METHOD_RK4, 0, 0, h, 2);
  assert_ok(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y));
  while (time_of(ode) < 4.0) {
    assert_ok(mrc_ode_step(ode, 4.0));
    assert_ok(mrc_ode_last_step(ode, &t_prev, &t, NULL));
    for (j = 1; j < 10; ++j) {
      const double tj = t_prev + (t - t_prev) * j / 10.0;
      assert_ok(mrc_ode_dense(ode, tj, yd));
      oscillator_exact(w, tj, ex);
      worst = fmax(worst, fmax(fabs(yd[0] - ex[0]), fabs(yd[1] - ex[1])));
    }
  }
  mrc_ode_free(ode);
  return worst;
}

static void test_rk4_dense_fourth_order(void **state) {
  const double e1 = rk4_dense_error(0.1), e2 = rk4_dense_error(0.05), e3 = rk4_dense_error(0.025);
  (void)state;
  print_message("RK4 dense errors %.4g %.4g %.4g, ratios %.3f %.3f\n", e1, e2, e3, e1 / e2, e2 / e3);
  assert_gt(e1 / e2, 14.0);
  assert_lt(e1 / e2, 18.0);
  assert_gt(e2 / e3, 14.0);
  assert_lt(e2 / e3, 18.0);
}

/* ---- call pattern and statistics ----------------------------------------------------------- */
static void test_rhs_call_pattern(void **state) {
  const double lambda[2] = {-0.5, 0.0};
  linear_ctx c = {lambda, 0};
  double y = 1.0;
  int64_t steps;
  mrc_ode *ode;
  (void)state;
  /* RK45 with a given first step: f(t0) at init, then 6 new stages per attempt (FSAL) */
  ode = make(MRC_METHOD_RK45, 1e-6, 1e-9, 1e-3, 1);
  assert_ok(mrc_ode_init(ode, rhs_linear, &c, 0.0, &y));
  assert_int_equal(stat_of(ode, MRC_STAT_RHS_CALLS), 1);
  assert_ok(mrc_ode_evolve(ode, 10.0, &y));
  steps = stat_of(ode, MRC_STAT_STEPS);
  assert_true(steps > 5);
  assert_int_equal(stat_of(ode, MRC_STAT_RHS_CALLS), 6 * steps + 1);
  assert_int_equal(c.calls, 6 * steps + 1);
  /* automatic first step: one more call at init */
  mrc_ode_free(ode);
  ode = make(MRC_METHOD_RK45, 1e-6, 1e-9, 0.0, 1);
  y = 1.0;
  assert_ok(mrc_ode_init(ode, rhs_linear, &c, 0.0, &y));
  assert_int_equal(stat_of(ode, MRC_STAT_RHS_CALLS), 2);
  assert_ok(mrc_ode_evolve(ode, 10.0, &y));
  assert_int_equal(stat_of(ode, MRC_STAT_RHS_CALLS), 6 * stat_of(ode, MRC_STAT_STEPS) + 2);
  mrc_ode_free(ode);
  /* RK4: the end derivative is the next first stage, so 4 calls per step */
  ode = make(MRC_METHOD_RK4, 0, 0, 0.01, 1);
  y = 1.0;
  assert_ok(mrc_ode_init(ode, rhs_linear, &c, 0.0, &y));
  assert_ok(mrc_ode_evolve(ode, 1.0, &y));
  assert_int_equal(stat_of(ode, MRC_STAT_STEPS), 100);
  assert_int_equal(stat_of(ode, MRC_STAT_RHS_CALLS), 4 * 100 + 1);
  assert_int_equal(stat_of(ode, MRC_STAT_REJECTED), 0);
  mrc_ode_free(ode);
}

/* A far too large first step on a fast decay forces rejections; the counts must add up, every
 * accepted step is one successful mrc_ode_step call, and the controller's limits hold. */
static void test_statistics_and_controller(void **state) {
  const double lambda[2] = {-50.0, 0.0};
  linear_ctx c = {lambda, 0};
  double y = 1.0, t_prev, t, h_next;
  int64_t calls = 0, rejected_before;
  mrc_ode *ode = make(MRC_METHOD_RK45, 1e-6, 1e-10, 1.0, 1);
  int64_t dummy;
  (void)state;
  assert_ok(mrc_ode_init(ode, rhs_linear, &c, 0.0, &y));
  while (time_of(ode) < 2.0) {
    double width;
    rejected_before = stat_of(ode, MRC_STAT_REJECTED);
    assert_ok(mrc_ode_step(ode, 2.0));
    calls++;
    assert_ok(mrc_ode_last_step(ode, &t_prev, &t, &h_next));
    width = t - t_prev;
    if (t < 2.0) {
      assert_le(h_next, 10.0 * width * (1.0 + 1e-12));
      assert_ge(h_next, 0.2 * width * (1.0 - 1e-12));
      /* no growth right after a rejection */
      if (stat_of(ode, MRC_STAT_REJECTED) > rejected_before) assert_le(h_next, width * (1.0 + 1e-12));
    }
  }
  assert_true(stat_of(ode, MRC_STAT_REJECTED) > 0);
  assert_int_equal(stat_of(ode, MRC_STAT_ACCEPTED), calls);
  assert_int_equal(stat_of(ode, MRC_STAT_ACCEPTED) + stat_of(ode, MRC_STAT_REJECTED), stat_of(ode, MRC_STAT_STEPS));
  assert_int_equal(stat_of(ode, MRC_STAT_RHS_CALLS), 6 * stat_of(ode, MRC_STAT_STEPS) + 1);
  assert_ok(mrc_ode_state(ode, &y));
  assert_close(y, exp(-100.0), 1e-3, 1e-9);
  assert_status(mrc_ode_stat(ode, -1, &dummy), MRC_ERR_KEY);
  assert_status(mrc_ode_stat(ode, MRC_STAT_COUNT, &dummy), MRC_ERR_KEY);
  assert_status(mrc_ode_stat(ode, MRC_STAT_STEPS, NULL), MRC_ERR_NULL);
  /* re-initialising zeroes the statistics and restarts the clock */
  y = 1.0;
  assert_ok(mrc_ode_init(ode, rhs_linear, &c, 5.0, &y));
  assert_close(time_of(ode), 5.0, 0.0, 0.0);
  assert_int_equal(stat_of(ode, MRC_STAT_STEPS), 0);
  assert_int_equal(stat_of(ode, MRC_STAT_ACCEPTED), 0);
  assert_int_equal(stat_of(ode, MRC_STAT_REJECTED), 0);
  assert_int_equal(stat_of(ode, MRC_STAT_RHS_CALLS), 1);
  assert_status(mrc_ode_dense(ode, 5.0, &y), MRC_ERR_STATE);
  mrc_ode_free(ode);
}

static void test_hmax_respected(void **state) {
  double w = 1.0, y[2] = {1.0, 0.0}, t_prev, t;
  mrc_ode_options o;
  mrc_ode *ode;
  (void)state;
  assert_ok(mrc_ode_options_init(&o, sizeof o));
  o.hmax = 0.01;
  o.rtol = 1e-3;
  o.atol = 1e-3;
  assert_ok(mrc_ode_create(&ode, 2, &o, NULL));
  assert_ok(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y));
  while (time_of(ode) < 1.0) {
    assert_ok(mrc_ode_step(ode, 1.0));
    assert_ok(mrc_ode_last_step(ode, &t_prev, &t, NULL));
    assert_le(t - t_prev, 0.01 * (1.0 + 1e-12));
  }
  assert_true(stat_of(ode, MRC_STAT_ACCEPTED) >= 100);
  mrc_ode_free(ode);
  /* steps of exactly hmax from a first step of hmax; at 0.99 the remainder 0.01005 would be a
   * 0.5% stretch, which hmax forbids: it is split in two instead */
  o.h = 0.01;
  assert_ok(mrc_ode_create(&ode, 2, &o, NULL));
  y[0] = 1.0;
  y[1] = 0.0;
  assert_ok(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y));
  assert_ok(mrc_ode_evolve(ode, 1.00005, y));
  assert_ok(mrc_ode_last_step(ode, &t_prev, &t, NULL));
  assert_close(t - t_prev, 0.005025, 1e-9, 0.0);
  assert_int_equal(stat_of(ode, MRC_STAT_ACCEPTED), 101);
  mrc_ode_free(ode);
}

/* y' = 1 is integrated exactly and its error estimate vanishes: every step grows by the largest
 * factor, 10. */
static int rhs_unit_slope(double t, const double *y, double *dydt, void *user) {
  (void)t;
  (void)y;
  (void)user;
  dydt[0] = 1.0;
  return 0;
}

static void test_growth_limit(void **state) {
  double y = 0.0, t_prev, t, h_next;
  mrc_ode *ode = make(MRC_METHOD_RK45, 1e-6, 1e-9, 1e-3, 1);
  int s;
  (void)state;
  assert_ok(mrc_ode_init(ode, rhs_unit_slope, NULL, 0.0, &y));
  for (s = 0; s < 4; ++s) {
    assert_ok(mrc_ode_step(ode, 1e6));
    assert_ok(mrc_ode_last_step(ode, &t_prev, &t, &h_next));
    assert_close(t - t_prev, 1e-3 * pow(10.0, s), 1e-12, 0.0);
    assert_close(h_next, 10.0 * (t - t_prev), 1e-12, 0.0);
  }
  assert_ok(mrc_ode_state(ode, &y));
  assert_close(y, 1.111, 1e-12, 0.0);
  assert_int_equal(stat_of(ode, MRC_STAT_REJECTED), 0);
  mrc_ode_free(ode);
}

/* A non-finite stage gives no error estimate: the step shrinks by the largest factor, 1/5. */
static void test_nonfinite_shrink_factor(void **state) {
  faulty_ctx c = {0.5, 0, 0};
  double y = 1.0, t_prev, t, h_next;
  mrc_ode *ode = make(MRC_METHOD_RK45, 1e-2, 1e-2, 1.0, 1);
  (void)state;
  assert_ok(mrc_ode_init(ode, rhs_faulty, &c, 0.0, &y));
  assert_ok(mrc_ode_step(ode, 10.0)); /* h = 1 reaches stage time 0.8: NaN; then h = 0.2 */
  assert_int_equal(stat_of(ode, MRC_STAT_REJECTED), 1);
  assert_ok(mrc_ode_last_step(ode, &t_prev, &t, &h_next));
  assert_close(t - t_prev, 0.2, 1e-15, 0.0);
  /* that step's error is far below the tolerance, but right after a rejection h must not grow */
  assert_close(h_next, t - t_prev, 0.0, 0.0);
  mrc_ode_free(ode);
}

/* The error test uses the RMS norm over components: a system made of identical copies takes the
 * very same steps as one copy. */
static void test_rms_norm_independent_of_copies(void **state) {
  double w = 1.5, y1[2] = {1.0, 0.0}, y4[8];
  mrc_ode *one = make(MRC_METHOD_RK45, 1e-7, 1e-9, 0.0, 2), *four = make(MRC_METHOD_RK45, 1e-7, 1e-9, 0.0, 8);
  int i;
  (void)state;
  for (i = 0; i < 4; ++i) {
    y4[2 * i] = 1.0;
    y4[2 * i + 1] = 0.0;
  }
  assert_ok(mrc_ode_init(one, rhs_oscillator, &w, 0.0, y1));
  assert_ok(mrc_ode_init(four, rhs_oscillators4, &w, 0.0, y4));
  assert_ok(mrc_ode_evolve(one, 7.0, y1));
  assert_ok(mrc_ode_evolve(four, 7.0, y4));
  assert_int_equal(stat_of(one, MRC_STAT_STEPS), stat_of(four, MRC_STAT_STEPS));
  for (i = 0; i < 4; ++i) {
    assert_close(y4[2 * i], y1[0], 0.0, 0.0);
    assert_close(y4[2 * i + 1], y1[1], 0.0, 0.0);
  }
  mrc_ode_free(one);
  mrc_ode_free(four);
}

/* Hairer's starting step for y' = lambda y (y0 = 1, one component, atol = rtol = tol), in closed
 * form: sc = 2 tol, h0 = 0.01/|lambda|, the Euler trial gives ||y''|| = lambda^2/sc, and
 * h = min(100 h0, (0.01/max(|lambda|, lambda^2)/sc)^(1/5)). It is also a step the error test
 * accepts at once, on the oscillator too. */
static void test_initial_step(void **state) {
  const double lambdas[3] = {-0.3, -4.0, 25.0};
  const double tol = 1e-6, sc = 2.0 * tol;
  double y, h_next, w = 2.0, yo[2] = {1.0, 0.0};
  int j;
  mrc_ode *ode = make(MRC_METHOD_RK45, tol, tol, 0.0, 1), *osc = make(MRC_METHOD_RK45, tol, tol, 0.0, 2);
  (void)state;
  for (j = 0; j < 3; ++j) {
    double lambda[2];
    linear_ctx c = {lambda, 0};
    const double L = fabs(lambdas[j]);
    const double h0 = 0.01 / L, h1 = pow(0.01 / (fmax(L, L * L) / sc), 0.2);
    lambda[0] = lambdas[j];
    lambda[1] = 0.0;
    y = 1.0;
    assert_ok(mrc_ode_init(ode, rhs_linear, &c, 0.0, &y));
    assert_ok(mrc_ode_last_step(ode, NULL, NULL, &h_next));
    assert_close(h_next, fmin(100.0 * h0, h1), 1e-12, 0.0);
    assert_ok(mrc_ode_step(ode, 100.0));
    assert_int_equal(stat_of(ode, MRC_STAT_REJECTED), 0);
  }
  assert_ok(mrc_ode_init(osc, rhs_oscillator, &w, 0.0, yo));
  assert_ok(mrc_ode_step(osc, 100.0));
  assert_int_equal(stat_of(osc, MRC_STAT_REJECTED), 0);
  mrc_ode_free(ode);
  mrc_ode_free(osc);
}

/* Landing on a close output time shortens one step; it must not cost the step size. */
static void test_landing_keeps_step_size(void **state) {
  double w = 1.0, y[2] = {1.0, 0.0}, h_before, h_after;
  mrc_ode *ode = make(MRC_METHOD_RK45, 1e-6, 1e-9, 0.0, 2);
  (void)state;
  assert_ok(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y));
  assert_ok(mrc_ode_evolve(ode, 1.0, y));
  assert_ok(mrc_ode_last_step(ode, NULL, NULL, &h_before));
  assert_ok(mrc_ode_evolve(ode, 1.0 + 1e-9, y));
  assert_ok(mrc_ode_last_step(ode, NULL, NULL, &h_after));
  assert_ge(h_after, h_before);
  mrc_ode_free(ode);
}

/* ---- recoverable trouble ------------------------------------------------------------------- */
/* y' = -y from a first step of 3: the explicit stages overshoot below 0, where the right-hand side
 * refuses (returns 1) or yields NaN; RK45 must retry smaller and still reach the right answer. */
static void recover_from(int code) {
  faulty_ctx c = {0.0, code, 1};
  double y = 1.0;
  const double tol = 1e-8;
  mrc_ode *ode = make(MRC_METHOD_RK45, tol, 1e-12, 3.0, 1);
  double t_prev, t, h_next;
  assert_ok(mrc_ode_init(ode, rhs_faulty, &c, 0.0, &y));
  /* the first call is rejected until the stages stay positive; the accepted step then has a
   * small error, yet the next step must not grow right after those rejections */
  assert_ok(mrc_ode_step(ode, 5.0));
  assert_true(stat_of(ode, MRC_STAT_REJECTED) > 0);
  assert_ok(mrc_ode_last_step(ode, &t_prev, &t, &h_next));
  assert_le(h_next, (t - t_prev) * (1.0 + 1e-12));
  assert_ok(mrc_ode_evolve(ode, 5.0, &y));
  assert_close(y, exp(-5.0), 100.0 * tol, 0.0);
  mrc_ode_free(ode);
}

/* The non-finite screen of every evaluation (on the exponent bits): +inf, -inf and NaN of either
 * sign are caught at any position of a 9-component derivative (inside the vector lanes and in the
 * remainder), with the first such component named, while the largest finite values, the
 * smallest subnormals and -0 pass. The initial derivative of mrc_ode_init is screened so. */
typedef struct {
  size_t where;
  double value;
} screen_ctx;

static int rhs_screen(double t, const double *y, double *dydt, void *user) {
  const screen_ctx *c = (const screen_ctx *)user;
  static const double finite[9] = {DBL_MAX, -DBL_MAX, 4.9e-324, -0.0, 1.0, -1e308, 2.2e-308, 0.0, -4.9e-324};
  (void)t;
  (void)y;
  memcpy(dydt, finite, sizeof finite);
  if (c->where < 9) {
    dydt[c->where] = c->value;
    if (c->where + 2 < 9) dydt[c->where + 2] = c->value; /* a later one is not named */
  }
  return 0;
}

static void test_nonfinite_screen(void **state) {
  const double bad[4] = {INFINITY, -INFINITY, NAN, -NAN};
  double y[9] = {0.0};
  size_t where;
  int b;
  (void)state;
  for (where = 0; where <= 9; where++)
    for (b = 0; b < (where == 9 ? 1 : 4); b++) {
      screen_ctx c;
      char needle[32];
      mrc_ode *ode = make(MRC_METHOD_RK4, 0.0, 0.0, 1e-3, 9);
      c.where = where;
      c.value = bad[b];
      if (where == 9) {
        assert_ok(mrc_ode_init(ode, rhs_screen, &c, 0.0, y)); /* every value finite */
      } else {
        assert_status(mrc_ode_init(ode, rhs_screen, &c, 0.0, y), MRC_ERR_NONFINITE);
        snprintf(needle, sizeof needle, "dydt[%zu] is not finite", where);
        if (strstr(mrc_ode_errmsg(ode), needle) == NULL)
          fail_msg("message \"%s\" lacks \"%s\"", mrc_ode_errmsg(ode), needle);
      }
      mrc_ode_free(ode);
    }
}

static void test_rk45_callback_reject_retries(void **state) {
  (void)state;
  recover_from(1);
}

static void test_rk45_nonfinite_retries(void **state) {
  (void)state;
  recover_from(0);
}

/* y' = -y, with a non-finite entry `where` of the derivative at call number `bad` (call 0 is
 * mrc_ode_init's); records the time of every call. */
typedef struct stage_screen_ctx {
  int calls, bad;
  size_t where;
  double value;
  double t_of[32];
} stage_screen_ctx;

static int rhs_stage_screen(double t, const double *y, double *dydt, void *user) {
  stage_screen_ctx *c = (stage_screen_ctx *)user;
  size_t i;
  if (c->calls < 32) c->t_of[c->calls] = t;
  for (i = 0; i < 3; i++) dydt[i] = -y[i];
  if (c->calls == c->bad) dydt[c->where] = c->value;
  c->calls++;
  return 0;
}

/* RK45 screens each stage's derivative before the next evaluation: a non-finite entry in stage
 * 2 ... 7 of an attempt ends that attempt at once (b calls made for a bad b-th call), the retry
 * starts from t = 0 with a shorter step (its first call at c2 h = 0.2 h), and the step then
 * accepted is the exact solution's to the tolerance. */
static void test_rk45_screens_each_stage(void **state) {
  const double bad[2] = {NAN, -INFINITY};
  int b, v;
  size_t where;
  (void)state;
  for (b = 1; b <= 6; b++)
    for (where = 0; where < 3; where++)
      for (v = 0; v < 2; v++) {
        stage_screen_ctx c;
        double y[3] = {1.0, 2.0, 3.0}, t_prev, t;
        size_t i;
        mrc_ode *ode = make(MRC_METHOD_RK45, 1e-8, 1e-12, 0.01, 3);
        memset(&c, 0, sizeof c);
        c.bad = b;
        c.where = where;
        c.value = bad[v];
        assert_ok(mrc_ode_init(ode, rhs_stage_screen, &c, 0.0, y));
        assert_ok(mrc_ode_step(ode, 1.0));
        assert_int_equal(stat_of(ode, MRC_STAT_REJECTED), 1);
        assert_int_equal(stat_of(ode, MRC_STAT_ACCEPTED), 1);
        assert_int_equal(stat_of(ode, MRC_STAT_RHS_CALLS), 1 + b + 6);
        assert_int_equal(c.calls, 1 + b + 6);
        assert_ok(mrc_ode_last_step(ode, &t_prev, &t, NULL));
        assert_close(t_prev, 0.0, 0.0, 0.0);
        assert_true(t < 0.01);
        assert_close(c.t_of[b + 1], 0.2 * t, 0.0, 0.0);
        assert_ok(mrc_ode_state(ode, y));
        for (i = 0; i < 3; i++) assert_close(y[i], (double)(i + 1) * exp(-t), 1e-8, 0.0);
        mrc_ode_free(ode);
      }
}

/* ---- failures ------------------------------------------------------------------------------ */
/* RK45 approaching a time beyond which the right-hand side always fails: the steps shrink until the
 * round-off level of t, then the step fails with `code`, at a time just below the wall, and the
 * state and dense output of the last accepted step are intact. */
static void fail_at_wall(int method, int rhs_code, int expected, const char *what) {
  const double wall = 0.3;
  faulty_ctx c = {wall, rhs_code, 0};
  double y = 1.0, t, yd, t_prev;
  mrc_ode *ode = make(method, 1e-8, 1e-12, 0.0, 1);
  assert_ok(mrc_ode_init(ode, rhs_faulty, &c, 0.0, &y));
  assert_status(mrc_ode_evolve(ode, 1.0, &y), expected);
  t = time_of(ode);
  assert_le(t, wall);
  assert_gt(t, wall - 1e-9);
  assert_message_has_time(ode, what);
  assert_ok(mrc_ode_state(ode, &y));
  assert_close(y, exp(-t), 1e-6, 0.0);
  assert_int_equal(stat_of(ode, MRC_STAT_ACCEPTED) + stat_of(ode, MRC_STAT_REJECTED), stat_of(ode, MRC_STAT_STEPS));
  assert_ok(mrc_ode_last_step(ode, &t_prev, &t, NULL));
  assert_ok(mrc_ode_dense(ode, t, &yd));
  assert_close(yd, y, 1e-14, 0.0);
  assert_ok(mrc_ode_dense(ode, t_prev, &yd));
  assert_close(yd, exp(-t_prev), 1e-6, 0.0);
  mrc_ode_free(ode);
}

static void test_rk45_nonfinite_fails_at_hmin(void **state) {
  (void)state;
  fail_at_wall(MRC_METHOD_RK45, 0, MRC_ERR_NONFINITE, "not finite");
  fail_at_wall(MRC_METHOD_RODAS, 0, MRC_ERR_NONFINITE, "not finite");
}

static void test_rk45_persistent_reject_underflows(void **state) {
  (void)state;
  fail_at_wall(MRC_METHOD_RK45, 1, MRC_ERR_STEP_UNDERFLOW, "rejected");
  fail_at_wall(MRC_METHOD_RODAS, 1, MRC_ERR_STEP_UNDERFLOW, "rejected");
}

static void test_rk45_underflow_at_hmin(void **state) {
  /* tolerance 1e-12 needs steps of ~1e-3 on y' = -y, but hmin is 0.1 */
  const double lambda[2] = {-1.0, 0.0};
  linear_ctx c = {lambda, 0};
  double y = 1.0;
  mrc_ode_options o;
  mrc_ode *ode;
  (void)state;
  assert_ok(mrc_ode_options_init(&o, sizeof o));
  o.rtol = 1e-12;
  o.atol = 1e-12;
  o.hmin = 0.1;
  assert_ok(mrc_ode_create(&ode, 1, &o, NULL));
  assert_ok(mrc_ode_init(ode, rhs_linear, &c, 0.25, &y));
  assert_status(mrc_ode_step(ode, 10.0), MRC_ERR_STEP_UNDERFLOW);
  assert_close(time_of(ode), 0.25, 0.0, 0.0);
  assert_message_has_time(ode, "error norm");
  assert_ok(mrc_ode_state(ode, &y));
  assert_close(y, 1.0, 0.0, 0.0);
  assert_int_equal(stat_of(ode, MRC_STAT_ACCEPTED), 0);
  mrc_ode_free(ode);
}

/* y' = -1 up to a time beyond which the right-hand side always fails: from `after` on it returns
 * `code` (> 0 reject) or, with code 0, a NaN derivative. Counts its calls. */
typedef struct {
  double after;
  int code;
  long calls;
} wall_ctx;

static int rhs_slope_wall(double t, const double *y, double *dydt, void *user) {
  wall_ctx *c = (wall_ctx *)user;
  (void)y;
  c->calls++;
  if (t > c->after) {
    if (c->code != 0) return c->code;
    dydt[0] = NAN;
    return 0;
  }
  dydt[0] = -1.0;
  return 0;
}

/* A persistent failure ends at once with its own status, at the wall, after a small number of
 * attempts: the steps shrink by at most 5x per rejection from about 1e-2 to the round-off floor
 * 1e-14 t (fewer than 20 reductions), with accepted steps in between as the wall is approached.
 * The walls at 0.5 and 0.02 are where a step planned at the floor rounds to slightly more than the
 * floor (t + h - t > h), which used to repeat that same attempt until max_steps (10 million at
 * t = 0.49999999999999684). max_steps is 100,000 here only so that such a spin fails quickly. */
static void test_persistent_failure_ends_at_once(void **state) {
  const double walls[2] = {0.5, 0.02};
  const int methods[2] = {MRC_METHOD_RK45, MRC_METHOD_RODAS};
  int m, w, kind;
  (void)state;
  for (m = 0; m < 2; ++m)
    for (w = 0; w < 2; ++w)
      for (kind = 0; kind < 2; ++kind) {
        wall_ctx c = {walls[w], kind == 0 ? 0 : 1, 0};
        const int expected = kind == 0 ? MRC_ERR_NONFINITE : MRC_ERR_STEP_UNDERFLOW;
        mrc_ode_options o;
        mrc_ode *ode;
        double y = 1.0, t;
        assert_ok(mrc_ode_options_init(&o, sizeof o));
        o.method = methods[m];
        o.max_steps = 100000;
        assert_ok(mrc_ode_create(&ode, 1, &o, NULL));
        assert_ok(mrc_ode_init(ode, rhs_slope_wall, &c, 0.0, &y));
        assert_status(mrc_ode_evolve(ode, 1.0, &y), expected);
        t = time_of(ode);
        assert_le(t, walls[w]);
        assert_gt(t, walls[w] - 1e-12);
        assert_message_has_time(ode, kind == 0 ? "not finite" : "rejected");
        assert_in_range(stat_of(ode, MRC_STAT_STEPS), 1, 300);
        assert_in_range(c.calls, 1, 3000);
        assert_ok(mrc_ode_state(ode, &y));
        assert_close(y, 1.0 - t, 1e-12, 0.0);
        mrc_ode_free(ode);
      }
}

/* y' = 1e150 from y = 0 at t0 = 0: |f|/atol = 1e159 overflows the squared norm of the starting-step
 * estimate, which used to give a first step of 0 and then zero-length steps "accepted" until
 * max_steps. The first step must be finite and positive, every accepted step must advance the
 * time, and the solution y = 1e150 t is integrated (exactly, up to rounding) in a few dozen steps:
 * the estimate h = (0.01/||f||)^(1/p) is about 1e-32 (RK45) and the controller grows it 10x a step. */
static int rhs_huge_slope(double t, const double *y, double *dydt, void *user) {
  (void)t;
  (void)y;
  (void)user;
  dydt[0] = 1e150;
  return 0;
}

static void test_first_step_when_the_norm_overflows(void **state) {
  const int methods[2] = {MRC_METHOD_RK45, MRC_METHOD_RODAS};
  int m;
  (void)state;
  for (m = 0; m < 2; ++m) {
    mrc_ode_options o;
    mrc_ode *ode;
    double y = 0.0, t_prev, t, h_next;
    assert_ok(mrc_ode_options_init(&o, sizeof o));
    o.method = methods[m];
    o.max_steps = 100000;
    assert_ok(mrc_ode_create(&ode, 1, &o, NULL));
    assert_ok(mrc_ode_init(ode, rhs_huge_slope, NULL, 0.0, &y));
    assert_ok(mrc_ode_last_step(ode, NULL, NULL, &h_next));
    assert_gt(h_next, 0.0);
    assert_lt(h_next, 1e-20);
    do {
      assert_ok(mrc_ode_step(ode, 1.0));
      assert_ok(mrc_ode_last_step(ode, &t_prev, &t, &h_next));
      assert_gt(t, t_prev);
      assert_gt(h_next, 0.0);
    } while (t < 1.0 && stat_of(ode, MRC_STAT_STEPS) < 1000);
    assert_close(t, 1.0, 0.0, 0.0);
    assert_in_range(stat_of(ode, MRC_STAT_STEPS), 1, 200);
    assert_ok(mrc_ode_state(ode, &y));
    assert_close(y, 1e150, 1e-12, 0.0);
    mrc_ode_free(ode);
  }
}

/* Calls on an integrator from inside its own right-hand side (or Jacobian) callback: stepping,
 * evolving, restarting and setting the Jacobian are refused with MRC_ERR_STATE and a message, free
 * does nothing, and the outer integration goes on exactly as if nothing had been called: the same
 * state to the last bit and the same counters as a clean run. */
typedef struct {
  mrc_ode *ode; /* the integrator whose callback this is (NULL: behave) */
  int rc[4];    /* the nested calls' statuses, last seen */
  int nested;   /* nested calls made */
} nested_ctx;

static void nested_calls(nested_ctx *c) {
  double y = 2.0;
  c->rc[0] = mrc_ode_step(c->ode, 10.0);
  c->rc[1] = mrc_ode_evolve(c->ode, 10.0, &y);
  c->rc[2] = mrc_ode_init(c->ode, rhs_unit_slope, NULL, 5.0, &y);
  c->rc[3] = mrc_ode_set_jacobian(c->ode, NULL, NULL);
  mrc_ode_free(c->ode);
  c->nested++;
}

static int rhs_nested(double t, const double *y, double *dydt, void *user) {
  nested_ctx *c = (nested_ctx *)user;
  (void)t;
  if (c->ode != NULL) nested_calls(c);
  dydt[0] = -y[0];
  return 0;
}

static int jac_nested(double t, const double *y, const double *f, double *dfdy, double *dfdt, void *user) {
  nested_ctx *c = (nested_ctx *)user;
  (void)t;
  (void)y;
  (void)f;
  (void)dfdt;
  if (c->ode != NULL) nested_calls(c);
  dfdy[0] = -1.0;
  return 0;
}

static void test_nested_calls_refused(void **state) {
  int method, pass, k;
  (void)state;
  for (method = MRC_METHOD_RK4; method <= MRC_METHOD_RODAS; method = next_method(method)) {
    double y[2];
    int64_t steps[2], calls[2];
    for (pass = 0; pass < 2; ++pass) {
      nested_ctx c = {NULL, {0, 0, 0, 0}, 0};
      mrc_ode *ode = make(method, 1e-8, 1e-10, method == MRC_METHOD_RK4 ? 0.05 : 0.0, 1);
      if (pass == 1) c.ode = ode;
      if (method == MRC_METHOD_RODAS) assert_ok(mrc_ode_set_jacobian(ode, jac_nested, &c));
      y[pass] = 1.0;
      assert_ok(mrc_ode_init(ode, rhs_nested, &c, 0.0, &y[pass]));
      assert_ok(mrc_ode_evolve(ode, 2.0, &y[pass]));
      steps[pass] = stat_of(ode, MRC_STAT_STEPS);
      calls[pass] = stat_of(ode, MRC_STAT_RHS_CALLS);
      if (pass == 1) {
        assert_true(c.nested > 0);
        for (k = 0; k < 4; ++k) assert_int_equal(c.rc[k], MRC_ERR_STATE);
        if (strstr(mrc_ode_errmsg(ode), "in use") == NULL) {
          print_error("errmsg \"%s\" does not say the integrator is in use\n", mrc_ode_errmsg(ode));
          fail();
        }
        /* outside the callbacks the integrator is usable again */
        assert_ok(mrc_ode_step(ode, 3.0));
      }
      mrc_ode_free(ode);
    }
    assert_close(y[1], y[0], 0.0, 0.0);
    assert_close(y[0], exp(-2.0), 1e-6, 0.0);
    assert_int_equal(steps[1], steps[0]);
    assert_int_equal(calls[1], calls[0]);
  }
}

static void test_callback_abort(void **state) {
  int method;
  (void)state;
  for (method = MRC_METHOD_RK4; method <= MRC_METHOD_RODAS; method = next_method(method)) {
    faulty_ctx c = {0.5, -7, 0};
    double y = 1.0;
    mrc_ode *ode = make(method, 1e-6, 1e-9, method == MRC_METHOD_RK4 ? 0.1 : 0.0, 1);
    assert_ok(mrc_ode_init(ode, rhs_faulty, &c, 0.0, &y));
    assert_status(mrc_ode_evolve(ode, 1.0, &y), MRC_ERR_CALLBACK);
    assert_le(time_of(ode), 0.5);
    assert_message_has_time(ode, "returned -7");
    assert_int_equal(stat_of(ode, MRC_STAT_ACCEPTED) + stat_of(ode, MRC_STAT_REJECTED), stat_of(ode, MRC_STAT_STEPS));
    mrc_ode_free(ode);
  }
}

static void test_rk4_failures(void **state) {
  faulty_ctx nan_after = {0.5, 0, 0}, reject_after = {0.5, 1, 0};
  double y = 1.0, y_ref, t_prev, t, yd;
  mrc_ode *ode = make(MRC_METHOD_RK4, 0, 0, 0.1, 1), *ref = make(MRC_METHOD_RK4, 0, 0, 0.1, 1);
  (void)state;
  /* reference: the same integration stopped at 0.5 */
  assert_ok(mrc_ode_init(ref, rhs_faulty, &nan_after, 0.0, &y));
  assert_ok(mrc_ode_evolve(ref, 0.5, &y_ref));
  /* a NaN derivative in the step from 0.5: no step control, so the step fails at once */
  y = 1.0;
  assert_ok(mrc_ode_init(ode, rhs_faulty, &nan_after, 0.0, &y));
  assert_status(mrc_ode_evolve(ode, 1.0, &y), MRC_ERR_NONFINITE);
  assert_close(time_of(ode), 0.5, 0.0, 0.0);
  assert_message_has_time(ode, "dydt[0] is not finite");
  assert_ok(mrc_ode_state(ode, &y));
  assert_close(y, y_ref, 0.0, 0.0);
  assert_ok(mrc_ode_last_step(ode, &t_prev, &t, NULL));
  assert_ok(mrc_ode_dense(ode, t, &yd));
  assert_close(yd, y, 1e-14, 0.0);
  assert_int_equal(stat_of(ode, MRC_STAT_ACCEPTED), 5);
  assert_int_equal(stat_of(ode, MRC_STAT_REJECTED), 1);
  /* a request for a smaller step cannot be honoured at a fixed step */
  y = 1.0;
  assert_ok(mrc_ode_init(ode, rhs_faulty, &reject_after, 0.0, &y));
  assert_status(mrc_ode_evolve(ode, 1.0, &y), MRC_ERR_CALLBACK);
  assert_close(time_of(ode), 0.5, 0.0, 0.0);
  assert_message_has_time(ode, "fixed-step");
  /* a new state that overflows */
  y = 0.0;
  assert_ok(mrc_ode_init(ode, rhs_huge, NULL, 0.0, &y));
  assert_status(mrc_ode_step(ode, 10.0), MRC_ERR_NONFINITE);
  assert_message_has_time(ode, "state component 0 is not finite");
  assert_close(time_of(ode), 0.0, 0.0, 0.0);
  mrc_ode_free(ode);
  mrc_ode_free(ref);
}

static void test_max_steps(void **state) {
  double w = 1.0, y[2] = {1.0, 0.0};
  mrc_ode_options o;
  mrc_ode *ode;
  int method;
  (void)state;
  for (method = MRC_METHOD_RK4; method <= MRC_METHOD_RODAS; method = next_method(method)) {
    assert_ok(mrc_ode_options_init(&o, sizeof o));
    o.method = method;
    o.h = 0.01;
    o.hmax = 0.01;
    o.max_steps = 10;
    assert_ok(mrc_ode_create(&ode, 2, &o, NULL));
    y[0] = 1.0;
    y[1] = 0.0;
    assert_ok(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y));
    assert_status(mrc_ode_evolve(ode, 100.0, y), MRC_ERR_MAX_STEPS);
    assert_int_equal(stat_of(ode, MRC_STAT_STEPS), 10);
    assert_close(time_of(ode), 0.1, 1e-12, 0.0);
    assert_message_has_time(ode, "max_steps");
    /* the budget is per run: the next step fails too, a new run starts afresh */
    assert_status(mrc_ode_step(ode, 100.0), MRC_ERR_MAX_STEPS);
    y[0] = 1.0;
    y[1] = 0.0;
    assert_ok(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y));
    assert_ok(mrc_ode_evolve(ode, 0.05, y));
    mrc_ode_free(ode);
  }
}

static int rhs_init_abort(double t, const double *y, double *dydt, void *user) {
  (void)t;
  (void)y;
  (void)dydt;
  (void)user;
  return -3;
}

static int rhs_init_nan(double t, const double *y, double *dydt, void *user) {
  (void)t;
  (void)y;
  (void)user;
  dydt[0] = NAN;
  return 0;
}

static void test_argument_and_state_errors(void **state) {
  double w = 1.0, y[2] = {1.0, 0.0}, t_prev, t, h;
  mrc_ode *ode = make(MRC_METHOD_RK45, 1e-6, 1e-9, 0.0, 2);
  (void)state;
  /* before init */
  assert_status(mrc_ode_step(ode, 1.0), MRC_ERR_STATE);
  assert_status(mrc_ode_evolve(ode, 1.0, y), MRC_ERR_STATE);
  assert_status(mrc_ode_time(ode, &t), MRC_ERR_STATE);
  assert_status(mrc_ode_state(ode, y), MRC_ERR_STATE);
  assert_status(mrc_ode_last_step(ode, &t_prev, &t, &h), MRC_ERR_STATE);
  assert_status(mrc_ode_dense(ode, 0.0, y), MRC_ERR_STATE);
  assert_null(mrc__ode_current_deriv(ode));
  /* bad init */
  assert_status(mrc_ode_init(ode, NULL, NULL, 0.0, y), MRC_ERR_NULL);
  assert_status(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, NULL), MRC_ERR_NULL);
  assert_status(mrc_ode_init(ode, rhs_oscillator, &w, INFINITY, y), MRC_ERR_VALUE);
  y[1] = NAN;
  assert_status(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y), MRC_ERR_VALUE);
  assert_non_null(strstr(mrc_ode_errmsg(ode), "component 1"));
  y[1] = 0.0;
  assert_status(mrc_ode_init(ode, rhs_init_abort, NULL, 0.125, y), MRC_ERR_CALLBACK);
  assert_non_null(strstr(mrc_ode_errmsg(ode), "t = 0.125"));
  assert_status(mrc_ode_init(ode, rhs_init_nan, NULL, 0.125, y), MRC_ERR_NONFINITE);
  assert_non_null(strstr(mrc_ode_errmsg(ode), "t = 0.125"));
  assert_status(mrc_ode_step(ode, 1.0), MRC_ERR_STATE);
  /* after a good init */
  assert_ok(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y));
  assert_true(strlen(mrc_ode_errmsg(ode)) == 0);
  assert_ok(mrc_ode_last_step(ode, &t_prev, &t, &h));
  assert_close(t_prev, 0.0, 0.0, 0.0);
  assert_close(t, 0.0, 0.0, 0.0);
  assert_gt(h, 0.0);
  assert_ok(mrc_ode_last_step(ode, NULL, NULL, NULL));
  assert_status(mrc_ode_step(ode, 0.0), MRC_ERR_ARG);
  assert_message_has_time(ode, "t_stop");
  assert_status(mrc_ode_step(ode, -1.0), MRC_ERR_ARG);
  assert_status(mrc_ode_step(ode, NAN), MRC_ERR_ARG);
  assert_status(mrc_ode_evolve(ode, INFINITY, y), MRC_ERR_ARG);
  assert_ok(mrc_ode_evolve(ode, 0.0, y)); /* already there */
  assert_ok(mrc_ode_step(ode, INFINITY)); /* no limit */
  assert_ok(mrc_ode_last_step(ode, &t_prev, &t, &h));
  assert_status(mrc_ode_evolve(ode, t_prev, y), MRC_ERR_ARG);
  assert_status(mrc_ode_dense(ode, t * 1.5, y), MRC_ERR_RANGE);
  assert_status(mrc_ode_dense(ode, t_prev - 1e-3 * (t - t_prev), y), MRC_ERR_RANGE);
  {
    /* an end missed by round-off is clamped onto it */
    double ya[2], yb[2];
    assert_ok(mrc_ode_dense(ode, t, ya));
    assert_ok(mrc_ode_dense(ode, nextafter(t, 2.0 * t), yb));
    assert_close(ya[0], yb[0], 0.0, 0.0);
    assert_close(ya[1], yb[1], 0.0, 0.0);
  }
  assert_status(mrc_ode_dense(ode, NAN, y), MRC_ERR_RANGE);
  assert_status(mrc_ode_dense(ode, t, NULL), MRC_ERR_NULL);
  /* NULL handles */
  assert_status(mrc_ode_init(NULL, rhs_oscillator, &w, 0.0, y), MRC_ERR_NULL);
  assert_status(mrc_ode_step(NULL, 1.0), MRC_ERR_NULL);
  assert_status(mrc_ode_evolve(NULL, 1.0, y), MRC_ERR_NULL);
  assert_status(mrc_ode_dense(NULL, 0.0, y), MRC_ERR_NULL);
  assert_status(mrc_ode_time(NULL, &t), MRC_ERR_NULL);
  assert_status(mrc_ode_time(ode, NULL), MRC_ERR_NULL);
  assert_status(mrc_ode_state(NULL, y), MRC_ERR_NULL);
  assert_status(mrc_ode_last_step(NULL, &t_prev, &t, &h), MRC_ERR_NULL);
  assert_string_equal(mrc_ode_errmsg(NULL), "");
  assert_null(mrc__ode_current_deriv(NULL));
  assert_int_equal(mrc__ode_dense_size(NULL), 0);
  mrc_ode_free(ode);
}

/* ---- landing on output times --------------------------------------------------------------- */
static void test_evolve_lands_exactly(void **state) {
  const double outs[] = {0.1, 0.3, 1.0 / 3.0, 0.7, 0.7 + 1e-9, 2.0 * PI};
  double w = 5.0, y[2] = {1.0, 0.0}, ex[2], t_prev, t;
  size_t i;
  int method;
  (void)state;
  for (method = MRC_METHOD_RK4; method <= MRC_METHOD_RODAS; method = next_method(method)) {
    mrc_ode *ode = make(method, 1e-9, 1e-9, method == MRC_METHOD_RK4 ? 1e-3 : 0.0, 2);
    y[0] = 1.0;
    y[1] = 0.0;
    assert_ok(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y));
    for (i = 0; i < sizeof outs / sizeof outs[0]; ++i) {
      assert_ok(mrc_ode_evolve(ode, outs[i], y));
      assert_close(time_of(ode), outs[i], 0.0, 0.0);
      assert_ok(mrc_ode_last_step(ode, &t_prev, &t, NULL));
      assert_close(t, outs[i], 0.0, 0.0);
      assert_lt(t_prev, t);
      oscillator_exact(w, outs[i], ex);
      assert_close(y[0], ex[0], 0.0, 1e-7);
      assert_close(y[1], ex[1], 0.0, 1e-7 * w);
    }
    mrc_ode_free(ode);
  }
}

/* RK4 keeps its fixed step: a grid reached by summation ends on the output time without a sliver
 * step, a remainder a little above h is split into two equal steps, a larger one is h then the
 * rest. */
static void test_rk4_grid(void **state) {
  double w = 1.0, y[2] = {1.0, 0.0}, t_prev, t, h;
  mrc_ode *ode = make(MRC_METHOD_RK4, 0, 0, 0.1, 2);
  (void)state;
  assert_ok(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y));
  assert_ok(mrc_ode_evolve(ode, 1.0, y));
  assert_int_equal(stat_of(ode, MRC_STAT_STEPS), 10);
  assert_ok(mrc_ode_last_step(ode, &t_prev, &t, &h));
  assert_close(t - t_prev, 0.1, 1e-12, 0.0);
  assert_close(h, 0.1, 0.0, 0.0);
  /* remainder 0.1005 < 1.01 h: two steps of 0.05025 */
  assert_ok(mrc_ode_evolve(ode, 1.1005, y));
  assert_int_equal(stat_of(ode, MRC_STAT_STEPS), 12);
  assert_ok(mrc_ode_last_step(ode, &t_prev, &t, NULL));
  assert_close(t - t_prev, 0.05025, 1e-9, 0.0);
  /* remainder 0.15: 0.1 then 0.05 */
  assert_ok(mrc_ode_evolve(ode, 1.2505, y));
  assert_int_equal(stat_of(ode, MRC_STAT_STEPS), 14);
  assert_ok(mrc_ode_last_step(ode, &t_prev, &t, NULL));
  assert_close(t - t_prev, 0.05, 1e-9, 0.0);
  assert_close(t, 1.2505, 0.0, 0.0);
  mrc_ode_free(ode);
}

/* ---- RODAS ----------------------------------------------------------------------------------- */
#include "ode_core_impl.h" /* white-box: the Jacobian the method used, for the difference tests */

/* Prothero-Robinson: y' = lambda (y - cos t) - sin t, y(0) = 1 gives y = cos t for every lambda;
 * lambda << 0 makes it as stiff as one likes while the solution stays smooth. */
static int rhs_pr(double t, const double *y, double *dydt, void *user) {
  const double lambda = *(const double *)user;
  dydt[0] = lambda * (y[0] - cos(t)) - sin(t);
  return 0;
}

static int jac_pr(double t, const double *y, const double *f, double *dfdy, double *dfdt, void *user) {
  const double lambda = *(const double *)user;
  (void)y;
  (void)f;
  dfdy[0] = lambda;
  dfdt[0] = lambda * sin(t) - cos(t);
  return 0;
}

/* y' = -2 t y^2, y(0) = 1: y = 1/(1 + t^2); nonlinear and non-autonomous */
static int rhs_quad(double t, const double *y, double *dydt, void *user) {
  (void)user;
  dydt[0] = -2.0 * t * y[0] * y[0];
  return 0;
}

static int jac_quad(double t, const double *y, const double *f, double *dfdy, double *dfdt, void *user) {
  (void)f;
  (void)user;
  dfdy[0] = -4.0 * t * y[0];
  dfdt[0] = -2.0 * y[0] * y[0];
  return 0;
}

/* y' = lambda y with its exact Jacobian (lambda from the linear_ctx). */
static int jac_linear(double t, const double *y, const double *f, double *dfdy, double *dfdt, void *user) {
  const linear_ctx *c = (const linear_ctx *)user;
  size_t i, n = 0;
  (void)t;
  (void)y;
  (void)f;
  (void)dfdt;
  while (c->lambda[n] != 0.0) ++n;
  for (i = 0; i < n; ++i) dfdy[i * n + i] = c->lambda[i];
  return 0;
}

/* Robertson's chemical kinetics (Hairer & Wanner II, IV.10): stiff, and y1 + y2 + y3 = 1. */
static int rhs_robertson(double t, const double *y, double *dydt, void *user) {
  (void)t;
  (void)user;
  dydt[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
  dydt[2] = 3e7 * y[1] * y[1];
  dydt[1] = -dydt[0] - dydt[2];
  return 0;
}

static int jac_robertson(double t, const double *y, const double *f, double *dfdy, double *dfdt, void *user) {
  (void)t;
  (void)f;
  (void)dfdt;
  (void)user;
  dfdy[0] = -0.04;
  dfdy[1] = 1e4 * y[2];
  dfdy[2] = 1e4 * y[1];
  dfdy[3] = 0.04;
  dfdy[4] = -1e4 * y[2] - 6e7 * y[1];
  dfdy[5] = -1e4 * y[1];
  dfdy[7] = 6e7 * y[1];
  return 0;
}

/* Van der Pol, x'' = mu (1 - x^2) x' - x + a sin(t), as (x, x'); a = 0 for the classic problem. */
typedef struct {
  double mu, a;
} vdp_ctx;

static int rhs_vdp(double t, const double *y, double *dydt, void *user) {
  const vdp_ctx *c = (const vdp_ctx *)user;
  dydt[0] = y[1];
  dydt[1] = c->mu * (1.0 - y[0] * y[0]) * y[1] - y[0] + c->a * sin(t);
  return 0;
}

static int jac_vdp(double t, const double *y, const double *f, double *dfdy, double *dfdt, void *user) {
  const vdp_ctx *c = (const vdp_ctx *)user;
  (void)f;
  dfdy[1] = 1.0;
  dfdy[2] = -2.0 * c->mu * y[0] * y[1] - 1.0;
  dfdy[3] = c->mu * (1.0 - y[0] * y[0]);
  dfdt[1] = c->a * cos(t);
  return 0;
}

/* RODAS at a fixed step h: the error test is made unfailable (atol = 1e300) and hmax = h. */
static mrc_ode *make_rodas_fixed(double h, size_t n) {
  mrc_ode_options o;
  mrc_ode *ode = NULL;
  assert_ok(mrc_ode_options_init(&o, sizeof o));
  o.method = MRC_METHOD_RODAS;
  o.rtol = 0.0;
  o.atol = 1e300;
  o.h = h;
  o.hmax = h;
  assert_ok(mrc_ode_create(&ode, n, &o, NULL));
  return ode;
}

/* A stiff problem with a closed form, at lambda = -1e3 and -1e6: the error at every step stays
 * within 10x the tolerance (the Prothero-Robinson problem is where Rosenbrock methods lose order
 * and their error estimate runs a little short: measured 5x where cos t passes 0 and only atol
 * holds), the steps are far beyond the explicit stability limit (|h lambda| <= 3.3 for
 * Dormand-Prince) and rejections are few. The continuous extension is not error-controlled and in
 * the stiff regime its order drops (test_rodas_dense_stiff_order): with the step limited to
 * hmax = 0.02 it is within the tolerance between steps too. */
static void test_rodas_stiff_closed_form(void **state) {
  const double lambdas[2] = {-1e3, -1e6}, tol = 1e-6;
  int j, limited;
  (void)state;
  for (j = 0; j < 2; ++j) {
    for (limited = 0; limited < 2; ++limited) {
      double lambda = lambdas[j], y = 1.0, t_prev, t, max_err = 0.0, max_dense = 0.0, max_h = 0.0;
      mrc_ode_options o;
      mrc_ode *ode;
      int64_t acc, rej;
      assert_ok(mrc_ode_options_init(&o, sizeof o));
      o.method = MRC_METHOD_RODAS;
      o.rtol = tol;
      o.atol = tol;
      o.hmax = limited ? 0.02 : 0.0;
      assert_ok(mrc_ode_create(&ode, 1, &o, NULL));
      assert_ok(mrc_ode_set_jacobian(ode, jac_pr, &lambda));
      assert_ok(mrc_ode_init(ode, rhs_pr, &lambda, 0.0, &y));
      while (time_of(ode) < 10.0) {
        int k;
        assert_ok(mrc_ode_step(ode, 10.0));
        assert_ok(mrc_ode_last_step(ode, &t_prev, &t, NULL));
        assert_ok(mrc_ode_state(ode, &y));
        max_err = fmax(max_err, fabs(y - cos(t)));
        max_h = fmax(max_h, t - t_prev);
        for (k = 1; k < 8; ++k) {
          const double tk = t_prev + (t - t_prev) * k / 8.0;
          double yd;
          assert_ok(mrc_ode_dense(ode, tk, &yd));
          max_dense = fmax(max_dense, fabs(yd - cos(tk)));
        }
      }
      acc = stat_of(ode, MRC_STAT_ACCEPTED);
      rej = stat_of(ode, MRC_STAT_REJECTED);
      print_message("RODAS, lambda %g, hmax %g: %lld accepted, %lld rejected, largest h*|lambda| %.3g, error %.2e at "
                    "steps, %.2e between\n",
                    lambda, o.hmax, (long long)acc, (long long)rej, max_h * fabs(lambda), max_err, max_dense);
      assert_lt(max_err, 10.0 * tol);
      assert_gt(max_h * fabs(lambda), 3.3 * (limited ? 5.0 : 50.0));
      assert_true(10 * rej < acc);
      if (limited) {
        assert_lt(max_dense, tol);
        assert_true(acc < 600); /* 500 steps of hmax */
      } else {
        assert_true(acc < 500);
      }
      mrc_ode_free(ode);
    }
  }
}

/* The order of the continuous extension, one step of the Prothero-Robinson problem from exact
 * data: non-stiff (lambda = -1) its error at theta = 1/4 falls by 16 per halving of h (order 3);
 * in the stiff limit (lambda = -1e9) by 8 (order 2), independently of lambda, while the step's own
 * error is damped by the stiffness (stiff accuracy) to over a thousand times below the continuous
 * extension's (measured: 1e5 to 1e7 times). */
static void test_rodas_dense_stiff_order(void **state) {
  const double lambdas[2] = {-1.0, -1e9}, t0 = 2.0;
  int j, k;
  (void)state;
  for (j = 0; j < 2; ++j) {
    double lambda = lambdas[j], quarter[3], end[3];
    for (k = 0; k < 3; ++k) {
      const double h = 0.1 / (double)(1 << k);
      double y = cos(t0), yd;
      mrc_ode *ode = make_rodas_fixed(h, 1);
      assert_ok(mrc_ode_set_jacobian(ode, jac_pr, &lambda));
      assert_ok(mrc_ode_init(ode, rhs_pr, &lambda, t0, &y));
      assert_ok(mrc_ode_step(ode, 10.0));
      assert_ok(mrc_ode_state(ode, &y));
      end[k] = fabs(y - cos(t0 + h));
      assert_ok(mrc_ode_dense(ode, t0 + 0.25 * h, &yd));
      quarter[k] = fabs(yd - cos(t0 + 0.25 * h));
      mrc_ode_free(ode);
    }
    print_message("Prothero-Robinson lambda %g: dense at 1/4 %.3e %.3e %.3e (ratios %.2f %.2f), step end %.3e %.3e "
                  "%.3e\n",
                  lambda, quarter[0], quarter[1], quarter[2], quarter[0] / quarter[1], quarter[1] / quarter[2], end[0],
                  end[1], end[2]);
    for (k = 0; k < 2; ++k) {
      const double r = quarter[k] / quarter[k + 1];
      if (j == 0) {
        assert_gt(r, 13.0);
        assert_lt(r, 19.0);
      } else {
        assert_gt(r, 7.0);
        assert_lt(r, 9.0);
      }
    }
    if (j == 1)
      for (k = 0; k < 3; ++k) assert_lt(end[k], 1e-3 * quarter[k]);
  }
}

/* L-stability: on y' = lambda y one step of any size multiplies y by R(h lambda), and R -> 0 as
 * h lambda -> -inf (stiffly accurate: R(z) ~ c/z). A-stability on the imaginary axis: one step of
 * the rotation x' = -w y, y' = w x never increases the norm. Fixed steps, exact Jacobian. */
static void test_rodas_l_stability(void **state) {
  const double zs[4] = {-1e3, -1e6, -1e9, -1e12};
  int j;
  (void)state;
  for (j = 0; j < 4; ++j) {
    double lambda[2] = {zs[j], 0.0}, y = 1.0, prev = 1.0;
    linear_ctx c = {lambda, 0};
    mrc_ode *ode = make_rodas_fixed(1.0, 1);
    int s;
    assert_ok(mrc_ode_set_jacobian(ode, jac_linear, &c));
    assert_ok(mrc_ode_init(ode, rhs_linear, &c, 0.0, &y));
    for (s = 1; s <= 3; ++s) {
      assert_ok(mrc_ode_step(ode, (double)s));
      assert_ok(mrc_ode_state(ode, &y));
      /* |R(z)| < 10/|z|, the same factor every step */
      assert_lt(fabs(y), 10.0 / fabs(zs[j]) * fabs(prev));
      prev = y;
    }
    assert_int_equal(stat_of(ode, MRC_STAT_REJECTED), 0);
    mrc_ode_free(ode);
  }
  {
    const double hw[3] = {1.0, 10.0, 1000.0};
    for (j = 0; j < 3; ++j) {
      double w = hw[j], y[2] = {1.0, 0.0};
      mrc_ode *ode = make_rodas_fixed(1.0, 2);
      assert_ok(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y));
      assert_ok(mrc_ode_step(ode, 1.0));
      assert_ok(mrc_ode_state(ode, y));
      /* the oscillator in (x, v) with v = w * (rotation coordinate): compare in rotated units */
      assert_le(y[0] * y[0] + (y[1] / w) * (y[1] / w), 1.0 + 1e-12);
      mrc_ode_free(ode);
    }
  }
}

/* Convergence order at fixed steps on y' = -2 t y^2 (exact Jacobian and df/dt): the global error
 * at t = 2 falls by 2^4 = 16 per halving of h (order 4). From exact data at t = 0.5, the local
 * error of one step falls by 2^5 = 32 (order 4), the continuous extension's at mid-step by 2^4 = 16
 * (order 3). */
static void test_rodas_order(void **state) {
  double glob[3], loc[3], mid[3];
  int j;
  (void)state;
  for (j = 0; j < 3; ++j) {
    const double h = 0.025 / (double)(1 << j), t0 = 0.5;
    double y = 1.0, yd;
    mrc_ode *ode = make_rodas_fixed(h, 1);
    assert_ok(mrc_ode_set_jacobian(ode, jac_quad, NULL));
    assert_ok(mrc_ode_init(ode, rhs_quad, NULL, 0.0, &y));
    assert_ok(mrc_ode_evolve(ode, 2.0, &y));
    assert_int_equal(stat_of(ode, MRC_STAT_REJECTED), 0);
    glob[j] = fabs(y - 1.0 / (1.0 + 4.0));
    /* one step of 2h from exact data, so that the local errors stand well above rounding */
    mrc_ode_free(ode);
    ode = make_rodas_fixed(2.0 * h, 1);
    assert_ok(mrc_ode_set_jacobian(ode, jac_quad, NULL));
    y = 1.0 / (1.0 + t0 * t0);
    assert_ok(mrc_ode_init(ode, rhs_quad, NULL, t0, &y));
    assert_ok(mrc_ode_step(ode, 10.0));
    assert_ok(mrc_ode_state(ode, &y));
    loc[j] = fabs(y - 1.0 / (1.0 + (t0 + 2.0 * h) * (t0 + 2.0 * h)));
    assert_ok(mrc_ode_dense(ode, t0 + h, &yd));
    mid[j] = fabs(yd - 1.0 / (1.0 + (t0 + h) * (t0 + h)));
    mrc_ode_free(ode);
  }
  print_message("RODAS global errors %.3e %.3e %.3e, ratios %.2f %.2f\n", glob[0], glob[1], glob[2], glob[0] / glob[1],
                glob[1] / glob[2]);
  print_message("RODAS local errors %.3e %.3e %.3e, ratios %.2f %.2f; dense at mid-step %.3e %.3e %.3e, ratios "
                "%.2f %.2f\n",
                loc[0], loc[1], loc[2], loc[0] / loc[1], loc[1] / loc[2], mid[0], mid[1], mid[2], mid[0] / mid[1],
                mid[1] / mid[2]);
  for (j = 0; j < 2; ++j) {
    assert_gt(glob[j] / glob[j + 1], 14.0);
    assert_lt(glob[j] / glob[j + 1], 18.5);
    assert_gt(loc[j] / loc[j + 1], 26.0);
    assert_lt(loc[j] / loc[j + 1], 38.0);
    assert_gt(mid[j] / mid[j + 1], 13.0);
    assert_lt(mid[j] / mid[j + 1], 19.5);
  }
}

/* Robertson over [0, 40] against Dormand-Prince at a tight tolerance (an independent method,
 * which this mildly stiff range still allows): agreement to the tolerance, and the linear
 * invariant y1 + y2 + y3 = 1 kept to rounding, which a Rosenbrock method does exactly when the
 * Jacobian's columns sum to zero (the analytic one; the differences up to rounding). */
static void test_rodas_robertson(void **state) {
  const double y0[3] = {1.0, 0.0, 0.0}, atol = 1e-14, rtol = 1e-8;
  double ref[3], y[3];
  int use_jac, i;
  mrc_ode *ode = make(MRC_METHOD_RK45, 1e-12, 1e-18, 0.0, 3);
  (void)state;
  memcpy(ref, y0, sizeof ref);
  assert_ok(mrc_ode_init(ode, rhs_robertson, NULL, 0.0, ref));
  assert_ok(mrc_ode_evolve(ode, 40.0, ref));
  mrc_ode_free(ode);
  for (use_jac = 0; use_jac < 2; ++use_jac) {
    ode = make(MRC_METHOD_RODAS, rtol, atol, 0.0, 3);
    if (use_jac) assert_ok(mrc_ode_set_jacobian(ode, jac_robertson, NULL));
    memcpy(y, y0, sizeof y);
    assert_ok(mrc_ode_init(ode, rhs_robertson, NULL, 0.0, y));
    while (time_of(ode) < 40.0) {
      assert_ok(mrc_ode_step(ode, 40.0));
      assert_ok(mrc_ode_state(ode, y));
      assert_close(y[0] + y[1] + y[2], 1.0, 1e-14, 0.0);
    }
    print_message("Robertson, %s Jacobian: %lld steps, y = %.12g %.12g %.12g, RK45 reference %.12g %.12g %.12g\n",
                  use_jac ? "analytic" : "difference", (long long)stat_of(ode, MRC_STAT_STEPS), y[0], y[1], y[2],
                  ref[0], ref[1], ref[2]);
    for (i = 0; i < 3; ++i) assert_close(y[i], ref[i], 10.0 * rtol, 10.0 * atol);
    assert_true(stat_of(ode, MRC_STAT_ACCEPTED) < 1000);
    mrc_ode_free(ode);
  }
}

/* Van der Pol at mu = 1000 over [0, 3000], which holds two relaxation jumps: RODAS with the
 * difference Jacobian and with the analytic one against RODAS at a tolerance 10^4 times tighter
 * with the analytic Jacobian (the stiffness rules out an explicit reference here: Dormand-Prince
 * would need millions of steps). Both agree with the reference to the tolerance, with each other
 * closely, and take the same number of steps within a few percent. */
static void test_rodas_van_der_pol(void **state) {
  vdp_ctx c = {1000.0, 0.0};
  const double tol = 1e-7, t_end = 3000.0;
  double ref[2] = {2.0, 0.0}, y[2][2];
  int64_t steps[2];
  int use_jac;
  mrc_ode *ode = make(MRC_METHOD_RODAS, 1e-11, 1e-11, 0.0, 2);
  (void)state;
  assert_ok(mrc_ode_set_jacobian(ode, jac_vdp, &c));
  assert_ok(mrc_ode_init(ode, rhs_vdp, &c, 0.0, ref));
  assert_ok(mrc_ode_evolve(ode, t_end, ref));
  mrc_ode_free(ode);
  for (use_jac = 0; use_jac < 2; ++use_jac) {
    ode = make(MRC_METHOD_RODAS, tol, tol, 0.0, 2);
    if (use_jac) assert_ok(mrc_ode_set_jacobian(ode, jac_vdp, &c));
    y[use_jac][0] = 2.0;
    y[use_jac][1] = 0.0;
    assert_ok(mrc_ode_init(ode, rhs_vdp, &c, 0.0, y[use_jac]));
    assert_ok(mrc_ode_evolve(ode, t_end, y[use_jac]));
    steps[use_jac] = stat_of(ode, MRC_STAT_STEPS);
    /* the Jacobian is reused across the rejections at one point */
    assert_int_equal(stat_of(ode, MRC_STAT_JACOBIANS), stat_of(ode, MRC_STAT_ACCEPTED));
    assert_int_equal(stat_of(ode, MRC_STAT_LU), steps[use_jac]);
    mrc_ode_free(ode);
    print_message("van der Pol mu 1000, %s Jacobian: %lld steps, x(3000) = %.10g, reference %.10g\n",
                  use_jac ? "analytic" : "difference", (long long)steps[use_jac], y[use_jac][0], ref[0]);
    assert_close(y[use_jac][0], ref[0], 100.0 * tol, 0.0);
    assert_close(y[use_jac][1], ref[1], 100.0 * tol, 100.0 * tol);
  }
  assert_close(y[0][0], y[1][0], 10.0 * tol, 0.0);
  assert_true(llabs(steps[0] - steps[1]) * 20 < steps[1]);
}

/* The difference Jacobian against the analytic one at a generic point of a forced van der Pol
 * oscillator (non-autonomous, so df/dt is differenced too): central differences with relative
 * increments of about 5e-7 agree to about 1e-10 of the largest entry (truncation of order 1e-13,
 * rounding of order eps/5e-7). */
static void test_rodas_difference_jacobian(void **state) {
  vdp_ctx c = {50.0, 3.0};
  const double t0 = 0.7;
  double y[2] = {1.3, -0.4}, J[4] = {0, 0, 0, 0}, ft[2] = {0, 0}, f[2], jmax = 0.0;
  mrc_ode *ode = make(MRC_METHOD_RODAS, 1e-6, 1e-9, 0.0, 2);
  int i;
  (void)state;
  assert_ok(mrc_ode_init(ode, rhs_vdp, &c, t0, y));
  assert_ok(mrc_ode_step(ode, 10.0)); /* the first attempt differences the Jacobian at (t0, y) */
  assert_int_equal(stat_of(ode, MRC_STAT_JACOBIANS), 1);
  rhs_vdp(t0, y, f, &c);
  jac_vdp(t0, y, f, J, ft, &c);
  for (i = 0; i < 4; ++i) jmax = fmax(jmax, fabs(J[i]));
  for (i = 0; i < 4; ++i) assert_close(ode->jac_m[i], J[i], 0.0, 1e-10 * jmax);
  assert_close(ode->dfdt[0], 0.0, 0.0, 1e-12);
  assert_close(ode->dfdt[1], ft[1], 1e-9, 0.0);
  /* 1 (init) + 1 (start step) + 2 (n + 1) (Jacobian) + 5 stages + 1 end derivative per accepted
   * step */
  assert_int_equal(stat_of(ode, MRC_STAT_RHS_CALLS),
                   2 + 6 * stat_of(ode, MRC_STAT_JACOBIANS) + 5 * stat_of(ode, MRC_STAT_STEPS) +
                       stat_of(ode, MRC_STAT_ACCEPTED));
  mrc_ode_free(ode);
}

/* A state at a physical bound: the right-hand side refuses y > 1, and the integration starts at
 * y = 1. The forward difference is refused, the backward one is used instead; no step is lost. */
static int rhs_bounded_decay(double t, const double *y, double *dydt, void *user) {
  (void)t;
  (void)user;
  if (y[0] > 1.0) return 1;
  dydt[0] = -y[0];
  return 0;
}

static void test_rodas_difference_at_bound(void **state) {
  double y = 1.0;
  mrc_ode *ode = make(MRC_METHOD_RODAS, 1e-8, 1e-12, 0.0, 1);
  (void)state;
  assert_ok(mrc_ode_init(ode, rhs_bounded_decay, NULL, 0.0, &y));
  assert_ok(mrc_ode_step(ode, 2.0));
  assert_close(ode->jac_m[0], -1.0, 1e-6, 0.0);
  assert_ok(mrc_ode_evolve(ode, 2.0, &y));
  assert_int_equal(stat_of(ode, MRC_STAT_REJECTED), 0);
  assert_close(y, exp(-2.0), 1e-6, 0.0);
  mrc_ode_free(ode);
}

/* Call pattern and statistics: with a user Jacobian, f(t0) at init, 5 stage calls per attempt and
 * one at the new state per accepted step; one Jacobian per accepted step (reused across
 * rejections), one factorisation per attempt. A far too large first step forces rejections. */
static void test_rodas_call_pattern(void **state) {
  double lambda[2] = {-50.0, 0.0}, y = 1.0;
  linear_ctx c = {lambda, 0};
  mrc_ode *ode = make(MRC_METHOD_RODAS, 1e-8, 1e-12, 1.0, 1);
  int64_t steps, acc;
  (void)state;
  assert_ok(mrc_ode_set_jacobian(ode, jac_linear, &c));
  assert_ok(mrc_ode_init(ode, rhs_linear, &c, 0.0, &y));
  assert_int_equal(stat_of(ode, MRC_STAT_RHS_CALLS), 1);
  assert_int_equal(stat_of(ode, MRC_STAT_JACOBIANS), 0);
  assert_ok(mrc_ode_evolve(ode, 2.0, &y));
  steps = stat_of(ode, MRC_STAT_STEPS);
  acc = stat_of(ode, MRC_STAT_ACCEPTED);
  assert_true(stat_of(ode, MRC_STAT_REJECTED) > 0);
  assert_int_equal(acc + stat_of(ode, MRC_STAT_REJECTED), steps);
  assert_int_equal(stat_of(ode, MRC_STAT_RHS_CALLS), 1 + 5 * steps + acc);
  assert_int_equal(c.calls, 1 + 5 * steps + acc);
  assert_int_equal(stat_of(ode, MRC_STAT_JACOBIANS), acc);
  assert_int_equal(stat_of(ode, MRC_STAT_LU), steps);
  assert_close(y, exp(-100.0), 1e-6, 1e-12);
  /* back to differences: 2 (n + 1) more calls per Jacobian */
  assert_ok(mrc_ode_set_jacobian(ode, NULL, NULL));
  y = 1.0;
  c.calls = 0;
  assert_ok(mrc_ode_init(ode, rhs_linear, &c, 0.0, &y));
  assert_ok(mrc_ode_evolve(ode, 2.0, &y));
  steps = stat_of(ode, MRC_STAT_STEPS);
  acc = stat_of(ode, MRC_STAT_ACCEPTED);
  assert_int_equal(stat_of(ode, MRC_STAT_JACOBIANS), acc);
  assert_int_equal(stat_of(ode, MRC_STAT_RHS_CALLS), 1 + 5 * steps + acc + 4 * acc);
  assert_close(y, exp(-100.0), 1e-6, 1e-12);
  /* the explicit methods count neither */
  mrc_ode_free(ode);
  ode = make(MRC_METHOD_RK45, 1e-8, 1e-12, 0.0, 1);
  assert_ok(mrc_ode_set_jacobian(ode, jac_linear, &c));
  y = 1.0;
  assert_ok(mrc_ode_init(ode, rhs_linear, &c, 0.0, &y));
  assert_ok(mrc_ode_evolve(ode, 1.0, &y));
  assert_int_equal(stat_of(ode, MRC_STAT_JACOBIANS), 0);
  assert_int_equal(stat_of(ode, MRC_STAT_LU), 0);
  mrc_ode_free(ode);
  assert_status(mrc_ode_set_jacobian(NULL, jac_linear, &c), MRC_ERR_NULL);
}

/* A singular stage matrix: y' = 8 y from h = 0.5 makes I/(h gamma) - J = 8 - 8 = 0 exactly. The
 * attempt is rejected and retried smaller (the Jacobian reused); when the step may not shrink
 * (hmin = h) the step fails with MRC_ERR_SINGULAR, the state untouched. */
static void test_rodas_singular(void **state) {
  double lambda[2] = {8.0, 0.0}, y = 1.0;
  linear_ctx c = {lambda, 0};
  mrc_ode_options o;
  mrc_ode *ode = make(MRC_METHOD_RODAS, 1e-6, 1e-9, 0.5, 1);
  (void)state;
  assert_ok(mrc_ode_set_jacobian(ode, jac_linear, &c));
  assert_ok(mrc_ode_init(ode, rhs_linear, &c, 0.0, &y));
  assert_ok(mrc_ode_step(ode, 10.0));
  assert_true(stat_of(ode, MRC_STAT_REJECTED) >= 1);
  assert_int_equal(stat_of(ode, MRC_STAT_LU), stat_of(ode, MRC_STAT_STEPS));
  assert_int_equal(stat_of(ode, MRC_STAT_JACOBIANS), 1);
  assert_ok(mrc_ode_evolve(ode, 1.0, &y));
  assert_close(y, exp(8.0), 1e-5, 0.0);
  mrc_ode_free(ode);
  assert_ok(mrc_ode_options_init(&o, sizeof o));
  o.method = MRC_METHOD_RODAS;
  o.h = 0.5;
  o.hmin = 0.5;
  assert_ok(mrc_ode_create(&ode, 1, &o, NULL));
  assert_ok(mrc_ode_set_jacobian(ode, jac_linear, &c));
  y = 1.0;
  assert_ok(mrc_ode_init(ode, rhs_linear, &c, 0.25, &y));
  assert_status(mrc_ode_step(ode, 10.0), MRC_ERR_SINGULAR);
  assert_message_has_time(ode, "singular");
  assert_close(time_of(ode), 0.25, 0.0, 0.0);
  assert_ok(mrc_ode_state(ode, &y));
  assert_close(y, 1.0, 0.0, 0.0);
  assert_int_equal(stat_of(ode, MRC_STAT_ACCEPTED), 0);
  mrc_ode_free(ode);
}

/* The Jacobian callback's return convention: > 0 rejects the attempt (retried smaller, here once;
 * persistently it ends in MRC_ERR_STEP_UNDERFLOW), < 0 aborts, a non-finite entry is treated like a
 * non-finite derivative. */
typedef struct {
  int code;        /* what to return */
  int times;       /* how many calls misbehave (-1: all) */
  int nan_entry;   /* write a NaN instead of returning code */
  int calls;
} jac_fault;

static int jac_faulty(double t, const double *y, const double *f, double *dfdy, double *dfdt, void *user) {
  jac_fault *c = (jac_fault *)user;
  (void)t;
  (void)y;
  (void)f;
  (void)dfdt;
  c->calls++;
  dfdy[0] = -1.0;
  if (c->times < 0 || c->calls <= c->times) {
    if (c->nan_entry) {
      dfdy[0] = NAN;
      return 0;
    }
    return c->code;
  }
  return 0;
}

static void test_rodas_jacobian_callback(void **state) {
  const double lambda[2] = {-1.0, 0.0};
  linear_ctx lc = {lambda, 0};
  struct {
    jac_fault f;
    int status;
    const char *what;
  } cases[] = {
      {{1, 1, 0, 0}, MRC_OK, NULL},
      {{1, -1, 0, 0}, MRC_ERR_STEP_UNDERFLOW, "Jacobian callback rejected"},
      {{-2, -1, 0, 0}, MRC_ERR_CALLBACK, "Jacobian callback returned -2"},
      {{0, -1, 1, 0}, MRC_ERR_NONFINITE, "non-finite entry in column 0"},
  };
  size_t i;
  (void)state;
  for (i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
    double y = 1.0;
    mrc_ode *ode = make(MRC_METHOD_RODAS, 1e-8, 1e-12, 0.0, 1);
    assert_ok(mrc_ode_set_jacobian(ode, jac_faulty, &cases[i].f));
    assert_ok(mrc_ode_init(ode, rhs_linear, &lc, 0.5, &y));
    if (cases[i].status == MRC_OK) {
      assert_ok(mrc_ode_evolve(ode, 1.5, &y));
      assert_int_equal(stat_of(ode, MRC_STAT_REJECTED), 1);
      assert_close(y, exp(-1.0), 1e-6, 0.0);
    } else {
      assert_status(mrc_ode_evolve(ode, 1.5, &y), cases[i].status);
      assert_close(time_of(ode), 0.5, 0.0, 0.0);
      assert_message_has_time(ode, cases[i].what);
      assert_int_equal(stat_of(ode, MRC_STAT_ACCEPTED) + stat_of(ode, MRC_STAT_REJECTED), stat_of(ode, MRC_STAT_STEPS));
    }
    mrc_ode_free(ode);
  }
}

/* RODAS against the closed forms of the explicit methods' tests, non-stiff: the global error
 * tracks the tolerance, and the continuous extension between steps is about as accurate as the
 * steps. */
/* A nearly rigid link, as a crash network has it with a spring of 1e12 N/m at a massless node: the
 * node s is pulled by a spring k toward the point V t and held back by a dashpot c to the ground,
 * k (s - V t) + c s' = 0, with the energy the dashpot absorbs as a quadrature, E' = c s'^2. With
 * b = k/c and a = V/b, from s = 0:
 *   s = V t - a (1 - e^{-b t}),  E = c V^2 (t - 2 (1 - e^{-b t})/b + (1 - e^{-2 b t})/(2 b)).
 * The mode b = 1e8 /s decays at once; after it the solution is a straight line and a parabola, so
 * an L-stable method takes steps set by the tolerance: 73 with the exact Jacobian at rtol 1e-6,
 * about 150 with differences (the rounding of s - V t, amplified by b, is noise in the difference
 * quotients that the analytic Jacobian does not have). The energy row
 * is quadratic in s with the second derivative 2 c b^2 = 2e20: a forward-difference Jacobian
 * (increment about 5e-6 at s = 10 m) put an error of order 1e14 into it, seen by the error
 * estimate as a local error growing like h^2, and cut every step to about 1e-8 s (to 1e-10 s in
 * the crash network with such a spring) until max_steps. Central differences are exact on
 * quadratic terms, and df/dt with its larger increment is accurate enough not to cut the steps.
 * max_steps is 100,000 here so that the old behaviour fails quickly. (The
 * spring's own energy k u u' is left out: u' = -b u - V is a difference of two numbers near V
 * that cancel, so its rounding noise alone would exceed the tolerance.) */
typedef struct {
  double k, c, V;
} link_ctx;

static int rhs_stiff_link(double t, const double *y, double *dydt, void *user) {
  const link_ctx *L = (const link_ctx *)user;
  const double sdot = -(L->k / L->c) * (y[0] - L->V * t);
  dydt[0] = sdot;
  dydt[1] = L->c * sdot * sdot;
  return 0;
}

static void test_rodas_stiff_link_difference_jacobian(void **state) {
  const link_ctx L = {1e12, 1e4, 10.0};
  const double b = L.k / L.c, a = L.V / b, t_end = 1.0;
  const double s_end = L.V * t_end - a * (1.0 - exp(-b * t_end));
  const double e_end =
      L.c * L.V * L.V * (t_end - 2.0 * (1.0 - exp(-b * t_end)) / b + (1.0 - exp(-2.0 * b * t_end)) / (2.0 * b));
  double y[2] = {0.0, 0.0};
  mrc_ode_options o;
  mrc_ode *ode;
  (void)state;
  assert_ok(mrc_ode_options_init(&o, sizeof o));
  o.method = MRC_METHOD_RODAS;
  o.max_steps = 100000; /* rtol 1e-6, atol 1e-9 */
  assert_ok(mrc_ode_create(&ode, 2, &o, NULL));
  assert_ok(mrc_ode_init(ode, rhs_stiff_link, (void *)&L, 0.0, y));
  assert_ok(mrc_ode_evolve(ode, t_end, y));
  print_message("stiff link (k = 1e12, c = 1e4): %lld steps, %lld rejected\n", (long long)stat_of(ode, MRC_STAT_STEPS),
                (long long)stat_of(ode, MRC_STAT_REJECTED));
  assert_in_range(stat_of(ode, MRC_STAT_STEPS), 1, 400);
  assert_close(y[0], s_end, 1e-12, 0.0);
  assert_close(y[1], e_end, 1e-5, 0.0);
  mrc_ode_free(ode);
}

static void test_rodas_nonstiff_and_dense(void **state) {
  const double tols[2] = {1e-6, 1e-9};
  double err[2];
  int j;
  (void)state;
  for (j = 0; j < 2; ++j) {
    double w = 1.0, y[2] = {1.0, 0.0}, ex[2], t_prev, t, at_steps = 0.0, between = 0.0;
    mrc_ode *ode = make(MRC_METHOD_RODAS, tols[j], tols[j], 0.0, 2);
    assert_ok(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y));
    while (time_of(ode) < 20.0) {
      int k;
      assert_ok(mrc_ode_step(ode, 20.0));
      assert_ok(mrc_ode_last_step(ode, &t_prev, &t, NULL));
      assert_ok(mrc_ode_state(ode, y));
      oscillator_exact(w, t, ex);
      at_steps = fmax(at_steps, fmax(fabs(y[0] - ex[0]), fabs(y[1] - ex[1])));
      for (k = 1; k < 8; ++k) {
        const double tk = t_prev + (t - t_prev) * k / 8.0;
        double yd[2];
        assert_ok(mrc_ode_dense(ode, tk, yd));
        oscillator_exact(w, tk, ex);
        between = fmax(between, fmax(fabs(yd[0] - ex[0]), fabs(yd[1] - ex[1])));
      }
    }
    print_message("RODAS oscillator tol %g: %lld steps, error %.2e at steps, %.2e between\n", tols[j],
                  (long long)stat_of(ode, MRC_STAT_STEPS), at_steps, between);
    assert_lt(at_steps, 100.0 * tols[j]);
    assert_lt(between, 2.0 * at_steps + 10.0 * tols[j]);
    err[j] = at_steps;
    mrc_ode_free(ode);
  }
  /* h ~ tol^(1/4) for an order-4 method with an order-3 estimate: 1000x tighter is far more
   * accurate */
  assert_gt(err[0] / err[1], 100.0);
}

/* ---- the private interface of the crash-run layer ------------------------------------------ */
static void check_private_dense(int method) {
  double w = 2.0, y[2] = {1.0, 0.0}, yd[2], ye[2], t_prev, t;
  double saved[2 + 5 * 2], kept[7][2], kept_t[7];
  const double *f;
  mrc_ode *ode = make(method, 1e-6, 1e-9, method == MRC_METHOD_RK4 ? 0.05 : 0.0, 2);
  int s, j;
  assert_int_equal(mrc__ode_dense_size(ode), method == MRC_METHOD_RK45 ? 2 + 5 * 2 : 2 + 4 * 2);
  assert_ok(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y));
  /* the derivative at t0 is there right after init */
  f = mrc__ode_current_deriv(ode);
  assert_non_null(f);
  assert_close(f[0], 0.0, 0.0, 0.0);
  assert_close(f[1], -w * w, 0.0, 0.0);
  /* before any step the saved buffer is the degenerate step holding the state */
  mrc__ode_dense_save(ode, saved);
  mrc__ode_dense_eval(method, 2, saved, 0.0, yd);
  assert_close(yd[0], 1.0, 0.0, 0.0);
  assert_close(yd[1], 0.0, 0.0, 0.0);
  for (s = 0; s < 5; ++s) {
    assert_ok(mrc_ode_step(ode, 10.0));
    assert_ok(mrc_ode_last_step(ode, &t_prev, &t, NULL));
    mrc__ode_dense_save(ode, saved);
    assert_close(saved[0], t_prev, 0.0, 0.0);
    assert_close(saved[1], t, 0.0, 0.0);
    for (j = 0; j <= 6; ++j) {
      const double tj = t_prev + (t - t_prev) * j / 6.0;
      assert_ok(mrc_ode_dense(ode, tj, yd));
      mrc__ode_dense_eval(method, 2, saved, tj, ye);
      assert_close(ye[0], yd[0], 1e-15, 1e-300);
      assert_close(ye[1], yd[1], 1e-15, 1e-300);
      kept[j][0] = ye[0];
      kept[j][1] = ye[1];
      kept_t[j] = tj;
    }
    /* the current derivative is f(t, y) at the state reached */
    assert_ok(mrc_ode_state(ode, y));
    f = mrc__ode_current_deriv(ode);
    assert_close(f[0], y[1], 0.0, 0.0);
    assert_close(f[1], -w * w * y[0], 0.0, 0.0);
  }
  /* a saved step stays valid after the integrator has moved on */
  assert_ok(mrc_ode_step(ode, 10.0));
  for (j = 0; j <= 6; ++j) {
    mrc__ode_dense_eval(method, 2, saved, kept_t[j], ye);
    assert_close(ye[0], kept[j][0], 0.0, 0.0);
    assert_close(ye[1], kept[j][1], 0.0, 0.0);
  }
  mrc_ode_free(ode);
}

static void test_private_dense_save_eval(void **state) {
  (void)state;
  check_private_dense(MRC_METHOD_RK4);
  check_private_dense(MRC_METHOD_RK45);
  check_private_dense(MRC_METHOD_RODAS);
}

/* ---- memory -------------------------------------------------------------------------------- */
typedef struct {
  int allocs, frees;
} counting;

static void *count_alloc(void *ctx, size_t size) {
  ((counting *)ctx)->allocs++;
  return malloc(size);
}

static void count_free(void *ctx, void *p) {
  if (p != NULL) ((counting *)ctx)->frees++;
  free(p);
}

/* Everything is sized at creation, for any n: nothing allocates while integrating, with either
 * adaptive method (RODAS with its difference Jacobian and factorisations, at a smaller n because
 * its work grows as n^3). */
static void test_no_allocation_after_create(void **state) {
  enum { N = 400 };
  static double lambda[N + 1], y[N], yd[N];
  const int methods[2] = {MRC_METHOD_RK45, MRC_METHOD_RODAS};
  const size_t sizes[2] = {N, 60};
  int j;
  (void)state;
  for (j = 0; j < 2; ++j) {
    const size_t n = sizes[j];
    counting cnt = {0, 0};
    mrc_allocator a = {count_alloc, count_free, NULL};
    linear_ctx c = {lambda, 0};
    mrc_ode *ode = NULL;
    mrc_ode_options o;
    double t_prev, t;
    size_t i;
    a.ctx = &cnt;
    for (i = 0; i < n; ++i) {
      lambda[i] = -0.01 * (double)(i + 1);
      y[i] = 1.0;
    }
    lambda[n] = 0.0;
    assert_ok(mrc_ode_options_init(&o, sizeof o));
    o.method = methods[j];
    o.rtol = 1e-8;
    o.atol = 1e-12;
    assert_ok(mrc_ode_create(&ode, n, &o, &a));
    assert_int_equal(cnt.allocs, 1);
    assert_ok(mrc_ode_init(ode, rhs_linear, &c, 0.0, y));
    assert_ok(mrc_ode_evolve(ode, 2.0, y));
    assert_ok(mrc_ode_last_step(ode, &t_prev, &t, NULL));
    assert_ok(mrc_ode_dense(ode, 0.5 * (t_prev + t), yd));
    if (methods[j] == MRC_METHOD_RODAS) {
      assert_ok(mrc_ode_set_jacobian(ode, jac_linear, &c));
      assert_ok(mrc_ode_evolve(ode, 3.0, y));
      for (i = 0; i < n; ++i) assert_close(y[i], exp(lambda[i] * 3.0), 1e-6, 0.0);
    } else {
      for (i = 0; i < n; ++i) assert_close(y[i], exp(lambda[i] * 2.0), 1e-6, 0.0);
    }
    assert_int_equal(cnt.allocs, 1);
    mrc_ode_free(ode);
    assert_int_equal(cnt.frees, 1);
  }
}

/* ---- defects found by fuzzing (tests/fuzz/regress/ode) ------------------------------------ */
static int rhs_decay_huge(double t, const double *y, double *dy, void *user) {
  (void)t;
  (void)user;
  dy[0] = -DBL_MAX * y[0];
  return 0;
}

/* y' = -DBL_MAX y from y(0) = 1 cannot be integrated by an explicit method (its stable step is
 * 1.8e-308 s). Near t = 0 the round-off floor 1e-14 |t| is none, so RK45 used to accept steps of
 * 1e-309 s (subnormal), with a NaN dense output, until max_steps. The floor now has a part of
 * 1e-14 of the span to t_stop: the step fails at once at t = 0 with the floor in the message. */
static void test_step_floor_near_t0_zero(void **state) {
  mrc_ode_options o;
  mrc_ode *ode;
  double y0 = 1.0, t = -1.0, y = 0.0;
  int64_t steps;
  (void)state;
  assert_ok(mrc_ode_options_init(&o, sizeof o));
  assert_ok(mrc_ode_create(&ode, 1, &o, NULL));
  assert_ok(mrc_ode_init(ode, rhs_decay_huge, NULL, 0.0, &y0));
  assert_status(mrc_ode_step(ode, 1e-6), MRC_ERR_NONFINITE);
  assert_non_null(strstr(mrc_ode_errmsg(ode), "minimum 1e-20"));
  assert_ok(mrc_ode_stat(ode, MRC_STAT_STEPS, &steps));
  assert_le((double)steps, 100.0);
  assert_ok(mrc_ode_time(ode, &t));
  assert_close(t, 0.0, 0.0, 0.0);
  assert_ok(mrc_ode_state(ode, &y));
  assert_close(y, 1.0, 0.0, 0.0);
  mrc_ode_free(ode);
}

static int rhs_diag_decay(double t, const double *y, double *dy, void *user) {
  (void)t;
  (void)user;
  dy[0] = -y[0];
  dy[1] = -1000.0 * y[1];
  return 0;
}

/* A state at DBL_MAX (the fuzzer's input, exact values): the step is accepted with a finite state,
 * and the dense output must be too. d_j k_j of Hairer's extension overflowed (|d_1| k_1 > DBL_MAX)
 * and its 0 * inf made the end value NaN. At both ends it equals the states there; inside it stays
 * finite and between them (the solution decays monotonically). */
static void test_dense_finite_near_dbl_max(void **state) {
  mrc_ode_options o;
  mrc_ode *ode;
  const double y0[2] = {DBL_MAX, 0.42185091935606911};
  double tp, t, y[2], yd[2];
  int k;
  (void)state;
  assert_ok(mrc_ode_options_init(&o, sizeof o));
  o.max_steps = 370;
  assert_ok(mrc_ode_create(&ode, 2, &o, NULL));
  assert_ok(mrc_ode_init(ode, rhs_diag_decay, NULL, -0.96096742198825058, y0));
  assert_ok(mrc_ode_step(ode, -0.83743441393403073));
  assert_ok(mrc_ode_last_step(ode, &tp, &t, NULL));
  assert_ok(mrc_ode_state(ode, y));
  assert_ok(mrc_ode_dense(ode, t, yd));
  assert_close(yd[0], y[0], 4.0 * DBL_EPSILON, 0.0);
  assert_close(yd[1], y[1], 4.0 * DBL_EPSILON, 0.0);
  assert_ok(mrc_ode_dense(ode, tp, yd));
  assert_close(yd[0], y0[0], 4.0 * DBL_EPSILON, 0.0);
  for (k = 1; k < 8; ++k) {
    assert_ok(mrc_ode_dense(ode, tp + (t - tp) * k / 8.0, yd));
    assert_le(yd[0], DBL_MAX);
    assert_ge(yd[0], y[0] * (1.0 - 1e-12));
  }
  mrc_ode_free(ode);
}

/* A relative tolerance of 1 or more lets the error equal the solution (no digit correct), and is
 * most often a percentage given for a fraction: refused at creation, as are negative ones. */
static void test_rtol_at_least_one_refused(void **state) {
  static const double bad[] = {1.0, 1e4, DBL_MAX, -1e-6};
  mrc_ode_options o;
  mrc_ode *ode = NULL;
  size_t i;
  (void)state;
  for (i = 0; i < sizeof bad / sizeof *bad; ++i) {
    assert_ok(mrc_ode_options_init(&o, sizeof o));
    o.rtol = bad[i];
    assert_status(mrc_ode_create(&ode, 1, &o, NULL), MRC_ERR_VALUE);
    assert_null(ode);
  }
  assert_ok(mrc_ode_options_init(&o, sizeof o));
  o.rtol = 0.5;
  assert_ok(mrc_ode_create(&ode, 1, &o, NULL));
  mrc_ode_free(ode);
}

/* ---- private contracts for the crash-run layer (ode_impl.h) ---------------------------------- */
/* An oscillator that remembers where it was last evaluated. */
typedef struct {
  double t, y[2];
  long calls;
} last_ctx;

static int rhs_oscillator_last(double t, const double *y, double *dydt, void *user) {
  last_ctx *c = (last_ctx *)user;
  c->t = t;
  c->y[0] = y[0];
  c->y[1] = y[1];
  c->calls++;
  dydt[0] = y[1];
  dydt[1] = -4.0 * y[0];
  return 0;
}

static mrc_ode *make_ode(int method, size_t n, double rtol, double h) {
  mrc_ode_options o;
  mrc_ode *ode = NULL;
  assert_ok(mrc_ode_options_init(&o, sizeof o));
  o.method = method;
  o.rtol = rtol;
  o.atol = rtol * 1e-3;
  o.h = h;
  assert_ok(mrc_ode_create(&ode, n, &o, NULL));
  return ode;
}

/* The crash run reads the network's outputs at a step end from the integrator's own last
 * evaluation: after every accepted step of every method that evaluation was f(t, y) at the new
 * time and state, bit for bit. */
static void test_last_evaluation_at_step_end(void **state) {
  static const int methods[3] = {MRC_METHOD_RK4, MRC_METHOD_RK45, MRC_METHOD_RODAS};
  int k;
  (void)state;
  for (k = 0; k < 3; k++) {
    const double y0[2] = {1.0, 0.0};
    last_ctx c;
    mrc_ode *ode = make_ode(methods[k], 2, 1e-6, methods[k] == MRC_METHOD_RK4 ? 0.01 : 0.0);
    int steps = 0;
    double t = 0.0, y[2];
    memset(&c, 0, sizeof c);
    assert_ok(mrc_ode_init(ode, rhs_oscillator_last, &c, 0.0, y0));
    while (t < 2.0) {
      assert_ok(mrc_ode_step(ode, 2.0));
      assert_ok(mrc_ode_time(ode, &t));
      assert_ok(mrc_ode_state(ode, y));
      assert_close(c.t, t, 0.0, 0.0);
      assert_close(c.y[0], y[0], 0.0, 0.0);
      assert_close(c.y[1], y[1], 0.0, 0.0);
      steps++;
    }
    assert_gt(steps, 5);
    mrc_ode_free(ode);
  }
}

/* A resume continues with the controller's state: the proposed step is kept (not a fresh
 * starting-step estimate) but no longer than the last accepted step (the growth the controller
 * proposed was for a smooth continuation, which an event ends; here RODAS had proposed a longer
 * one, and it is cut back), the statistics go on, and it costs one
 * evaluation. Resuming at the current state changes nothing in the solution: x = cos 2t still
 * holds to the tolerance. RK4 keeps its fixed step, its grid restarting at the resume time. */
static void test_resume_keeps_controller(void **state) {
  static const int methods[3] = {MRC_METHOD_RK4, MRC_METHOD_RK45, MRC_METHOD_RODAS};
  int k, cut = 0;
  (void)state;
  for (k = 0; k < 3; k++) {
    const double y0[2] = {1.0, 0.0};
    last_ctx c;
    mrc_ode *ode = make_ode(methods[k], 2, 1e-8, methods[k] == MRC_METHOD_RK4 ? 1e-3 : 0.0);
    double t, y[2], h_before, h_after, t_prev, t0, t1;
    int64_t steps_before, steps_after;
    long calls;
    int i;
    memset(&c, 0, sizeof c);
    assert_ok(mrc_ode_init(ode, rhs_oscillator_last, &c, 0.0, y0));
    for (i = 0; i < 20; i++) assert_ok(mrc_ode_step(ode, 3.0));
    assert_ok(mrc_ode_time(ode, &t));
    assert_ok(mrc_ode_state(ode, y));
    assert_ok(mrc_ode_last_step(ode, &t0, &t1, &h_before));
    assert_ok(mrc_ode_stat(ode, MRC_STAT_STEPS, &steps_before));
    calls = c.calls;
    assert_ok(mrc__ode_resume(ode, t, y));
    assert_int_equal(c.calls - calls, 1);
    assert_ok(mrc_ode_last_step(ode, &t_prev, NULL, &h_after));
    print_message("%d: proposed %.17g, last step %.17g, after the resume %.17g\n", methods[k], h_before, t1 - t0,
                  h_after);
    if (methods[k] == MRC_METHOD_RK4) {
      assert_close(h_after, h_before, 0.0, 0.0);
    } else {
      assert_close(h_after, h_before < t1 - t0 ? h_before : t1 - t0, 0.0, 0.0);
      cut += h_before > t1 - t0;
    }
    assert_close(t_prev, t, 0.0, 0.0);
    assert_ok(mrc_ode_stat(ode, MRC_STAT_STEPS, &steps_after));
    assert_int_equal(steps_after, steps_before);
    assert_status(mrc_ode_dense(ode, t, y), MRC_ERR_STATE); /* no step since the resume */
    assert_ok(mrc_ode_evolve(ode, 3.0, y));
    assert_close(y[0], cos(6.0), 0.0, 1e-6);
    assert_close(y[1], -2.0 * sin(6.0), 0.0, 2e-6);
    assert_status(mrc__ode_resume(ode, NAN, y), MRC_ERR_VALUE);
    assert_status(mrc__ode_resume(ode, 3.0, NULL), MRC_ERR_NULL);
    mrc_ode_free(ode);
  }
  assert_int_equal(cut, 1); /* RODAS had proposed a longer step than its last: cut back */
}

/* y' = -lam (y - cos t) - sin t, whose solution through y(t0) = cos t0 is y = cos t for any lam:
 * smooth, with a relaxation mode of rate lam that an explicit method must keep stable. */
static int rhs_relax_to_cos(double t, const double *y, double *dydt, void *user) {
  const double lam = *(const double *)user;
  dydt[0] = -lam * (y[0] - cos(t)) - sin(t);
  return 0;
}

/* One resume into a stiffer phase: lam jumps from 1 to 2000 1/s at t = 1. The controller's step,
 * made for lam = 1, is outside Dormand-Prince's stability region (h lam >> 3.3): without the
 * limit the first attempts are rejected; with mrc__ode_limit_stiff the next step is exactly
 * 0.4 * 3.3066 / lam, passes at once, and the solution stays cos t to the tolerance. RODAS (no
 * stability boundary) and RK4 (fixed step) keep their steps; lam <= 0 or inf changes nothing. */
static void test_limit_stiff_after_resume(void **state) {
  static const int methods[4] = {MRC_METHOD_RK45, MRC_METHOD_AUTO, MRC_METHOD_RODAS, MRC_METHOD_RK4};
  int k, limited;
  (void)state;
  for (k = 0; k < 4; k++)
    for (limited = 0; limited < 2; limited++) {
      double lam = 1.0, y = 1.0, t, h_before, h_after, t0, t1;
      int64_t rej_before;
      mrc_ode *ode = make(methods[k], 1e-7, 1e-10, methods[k] == MRC_METHOD_RK4 ? 1e-4 : 0.0, 1);
      assert_ok(mrc_ode_init(ode, rhs_relax_to_cos, &lam, 0.0, &y));
      assert_ok(mrc_ode_evolve(ode, 1.0, &y));
      assert_ok(mrc_ode_time(ode, &t));
      lam = 2000.0;
      assert_ok(mrc__ode_resume(ode, t, &y));
      assert_ok(mrc_ode_last_step(ode, NULL, NULL, &h_before));
      if (limited) {
        mrc__ode_limit_stiff(ode, 0.0);
        mrc__ode_limit_stiff(ode, -1.0);
        mrc__ode_limit_stiff(ode, HUGE_VAL);
        mrc__ode_limit_stiff(ode, NAN);
        assert_ok(mrc_ode_last_step(ode, NULL, NULL, &h_after));
        assert_close(h_after, h_before, 0.0, 0.0);
        mrc__ode_limit_stiff(ode, lam);
      }
      assert_ok(mrc_ode_last_step(ode, NULL, NULL, &h_after));
      rej_before = stat_of(ode, MRC_STAT_REJECTED);
      assert_ok(mrc_ode_step(ode, 2.0));
      assert_ok(mrc_ode_last_step(ode, &t0, &t1, NULL));
      print_message("method %d, limited %d: proposed %.6g, next %.6g, step taken %.6g, rejected %lld\n", methods[k],
                    limited, h_before, h_after, t1 - t0, (long long)(stat_of(ode, MRC_STAT_REJECTED) - rej_before));
      if (methods[k] == MRC_METHOD_RK45 || methods[k] == MRC_METHOD_AUTO) {
        assert_gt(h_before * lam, 3.3066); /* the problem needs the limit */
        if (limited) {
          assert_close(h_after, 0.4 * 3.3066 / lam, 1e-15, 0.0);
          assert_close(t1 - t0, h_after, 1e-12, 0.0);
          assert_int_equal(stat_of(ode, MRC_STAT_REJECTED), rej_before);
        } else {
          assert_true(stat_of(ode, MRC_STAT_REJECTED) > rej_before);
        }
      } else {
        assert_close(h_after, h_before, 0.0, 0.0);
      }
      assert_ok(mrc_ode_evolve(ode, 2.0, &y));
      assert_close(y, cos(2.0), 0.0, 1e-5);
      mrc_ode_free(ode);
    }
}

/* mrc__dopri5_solution, the step a crash run takes again to a maximum it located inside a step:
 * at the step's own size it is that step's end state bit for bit (RK45 and AUTO, whose first step
 * is Dormand-Prince's; the first step of 2^-7 s from t = 0 is accepted, so t_prev + h is exact);
 * one step's error on the logistic equation against its closed form falls as h^6 (the local error
 * of a fifth-order method; the continuous extension's would fall as h^5); a right-hand side's nonzero status is
 * returned as it is. */
static void test_dopri5_solution(void **state) {
  static const int methods[2] = {MRC_METHOD_RK45, MRC_METHOD_AUTO};
  double w = 3.0, work[6 * 2], y[2], e[4];
  int k;
  (void)state;
  for (k = 0; k < 2; k++) {
    const double y0[2] = {1.0, 0.0}, h = 0.0078125;
    double t0, t1, yend[2];
    mrc_ode *ode = make(methods[k], 1e-3, 1e-6, h, 2);
    assert_ok(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y0));
    assert_ok(mrc_ode_step(ode, 1.0));
    assert_ok(mrc_ode_last_step(ode, &t0, &t1, NULL));
    assert_close(t1, h, 0.0, 0.0); /* the first attempt passed */
    assert_int_equal(mrc__ode_last_step_dopri5(ode), 1);
    assert_ok(mrc_ode_state(ode, yend));
    assert_int_equal(mrc__dopri5_solution(rhs_oscillator, &w, 2, t0, y0, t1 - t0, work, y), 0);
    assert_close(y[0], yend[0], 0.0, 0.0);
    assert_close(y[1], yend[1], 0.0, 0.0);
    mrc_ode_free(ode);
  }
  {
    mrc_ode *ode = make(MRC_METHOD_RODAS, 1e-3, 1e-6, 0.0, 2);
    const double y0[2] = {1.0, 0.0};
    assert_ok(mrc_ode_init(ode, rhs_oscillator, &w, 0.0, y0));
    assert_ok(mrc_ode_step(ode, 1.0));
    assert_int_equal(mrc__ode_last_step_dopri5(ode), 0);
    mrc_ode_free(ode);
  }
  for (k = 0; k < 4; k++) {
    const double h = 0.2 / (double)(1 << k), y0 = 0.2;
    assert_int_equal(mrc__dopri5_solution(rhs_logistic, NULL, 1, 0.0, &y0, h, work, y), 0);
    e[k] = fabs(y[0] - logistic_exact(y0, h));
    if (k > 0) {
      const double order = log2(e[k - 1] / e[k]);
      print_message("h = %g: one step's error %.3e, observed order of the local error %.2f\n", h, e[k], order);
      assert_true(order > 5.9 && order < 6.4); /* 6.27, 6.16, 6.07 measured; 5 for a fourth-order state */
    }
  }
  {
    faulty_ctx fc;
    const double y0 = 1.0;
    fc.after = 0.05;
    fc.guard_negative = 0;
    fc.code = 3;
    assert_int_equal(mrc__dopri5_solution(rhs_faulty, &fc, 1, 0.0, &y0, 0.1, work, y), 3);
    fc.code = -2;
    assert_int_equal(mrc__dopri5_solution(rhs_faulty, &fc, 1, 0.0, &y0, 0.1, work, y), -2);
    fc.after = 1.0;
    assert_int_equal(mrc__dopri5_solution(rhs_faulty, &fc, 1, 0.0, &y0, 0.1, work, y), 0);
    assert_close(y[0], exp(-0.1), 1e-8, 0.0);
  }
}

/* y0' = -y0 (controlled), y1' = y0^2 (a quadrature of it, y1 = (1 - exp(-2t))/2). With y1 out
 * of the norm the steps follow y0 alone, y1 still meets the tolerance, a mask of nothing is
 * refused and NULL gives back today's steps exactly. */
static int rhs_decay_quadrature(double t, const double *y, double *dydt, void *user) {
  (void)t;
  (void)user;
  dydt[0] = -y[0];
  dydt[1] = y[0] * y[0];
  return 0;
}

static int64_t run_decay(mrc_ode *ode, double *y) {
  const double y0[2] = {1.0, 0.0};
  int64_t steps;
  assert_ok(mrc_ode_init(ode, rhs_decay_quadrature, NULL, 0.0, y0));
  assert_ok(mrc_ode_evolve(ode, 5.0, y));
  assert_ok(mrc_ode_stat(ode, MRC_STAT_ACCEPTED, &steps));
  return steps;
}

static void test_error_mask(void **state) {
  static const int methods[2] = {MRC_METHOD_RK45, MRC_METHOD_RODAS};
  const unsigned char only_y0[2] = {1, 0}, none[2] = {0, 0};
  int k;
  (void)state;
  for (k = 0; k < 2; k++) {
    mrc_ode *ode = make_ode(methods[k], 2, 1e-7, 0.0);
    double y[2];
    const int64_t all = run_decay(ode, y);
    int64_t masked, again;
    assert_status(mrc__ode_set_error_mask(ode, none), MRC_ERR_VALUE);
    assert_ok(mrc__ode_set_error_mask(ode, only_y0));
    masked = run_decay(ode, y);
    assert_close(y[0], exp(-5.0), 1e-6, 0.0);
    assert_close(y[1], 0.5 * (1.0 - exp(-10.0)), 1e-6, 0.0);
    assert_true(masked != all);
    assert_ok(mrc__ode_set_error_mask(ode, NULL));
    again = run_decay(ode, y);
    assert_int_equal(again, all);
    mrc_ode_free(ode);
  }
}

/* A stiff system with two outputs no derivative depends on: y0' = -1000 (y0 - cos t) - sin t,
 * y1' = y0 (y1 = sin t), y2' = y0^2 (y2 = t/2 + sin 2t / 4), y3' = y0 - y3 (y3 = (cos t + sin t)/2),
 * y(0) = (1, 0, 0, 1/2). The callback counts its calls and, once, tries to set the outputs from
 * inside (refused: busy). */
typedef struct outputs_ctx {
  mrc_ode *ode;
  long calls;
  int nested_rc;
} outputs_ctx;

static int rhs_with_outputs(double t, const double *y, double *dydt, void *user) {
  outputs_ctx *c = (outputs_ctx *)user;
  if (c->calls++ == 3) c->nested_rc = mrc__ode_set_outputs(c->ode, NULL);
  dydt[0] = -1000.0 * (y[0] - cos(t)) - sin(t);
  dydt[1] = y[0];
  dydt[2] = y[0] * y[0];
  dydt[3] = y[0] - y[3];
  return 0;
}

static void run_with_outputs(mrc_ode *ode, outputs_ctx *c, double *y, int64_t *jacobians) {
  const double y0[4] = {1.0, 0.0, 0.0, 0.5};
  memset(c, 0, sizeof *c);
  c->ode = ode;
  c->nested_rc = MRC_OK;
  assert_ok(mrc_ode_init(ode, rhs_with_outputs, c, 0.0, y0));
  assert_ok(mrc_ode_evolve(ode, 2.0, y));
  assert_ok(mrc_ode_stat(ode, MRC_STAT_JACOBIANS, jacobians));
  assert_int_equal(c->nested_rc, MRC_ERR_STATE);
}

/* RODAS with outputs (mrc__ode_set_outputs): the difference Jacobian leaves their two columns out
 * (4 calls fewer per Jacobian: each column is a central difference), the stage matrix is factored
 * on the two dynamic components and the outputs follow by substitution; the solution is the one
 * without outputs to rounding and meets the closed forms. NULL gives back the full solve bit for
 * bit; RK45, without a stage matrix, is unaffected. */
static void test_outputs_substituted(void **state) {
  const unsigned char outs[4] = {0, 1, 1, 0};
  const double t = 2.0, exact[4] = {cos(t), sin(t), 0.5 * t + 0.25 * sin(2.0 * t), 0.5 * (cos(t) + sin(t))};
  outputs_ctx c;
  double full[4], sub[4], again[4];
  int64_t jf, js, ja;
  long calls_full, calls_sub;
  size_t i;
  mrc_ode *ode = make_ode(MRC_METHOD_RODAS, 4, 1e-8, 0.0);
  (void)state;
  run_with_outputs(ode, &c, full, &jf);
  calls_full = c.calls;
  assert_ok(mrc__ode_set_outputs(ode, outs));
  run_with_outputs(ode, &c, sub, &js);
  calls_sub = c.calls;
  print_message("RHS calls %ld (full), %ld (outputs); Jacobians %lld, %lld\n", calls_full, calls_sub, (long long)jf,
                (long long)js);
  for (i = 0; i < 4; i++) {
    assert_close(sub[i], full[i], 1e-11, 1e-14);
    assert_close(sub[i], exact[i], 1e-6, 1e-9);
  }
  assert_int_equal(js, jf);
  assert_int_equal(calls_full - calls_sub, 4 * jf);
  assert_ok(mrc__ode_set_outputs(ode, NULL));
  run_with_outputs(ode, &c, again, &ja);
  for (i = 0; i < 4; i++) assert_memory_equal(&again[i], &full[i], sizeof(double));
  mrc_ode_free(ode);
  {
    mrc_ode *rk = make_ode(MRC_METHOD_RK45, 4, 1e-8, 0.0);
    double a[4], b[4];
    run_with_outputs(rk, &c, a, &ja);
    assert_ok(mrc__ode_set_outputs(rk, outs));
    run_with_outputs(rk, &c, b, &ja);
    for (i = 0; i < 4; i++) assert_memory_equal(&a[i], &b[i], sizeof(double));
    mrc_ode_free(rk);
  }
}

/* The rate of a linear quantity on a saved step's dense output (MRA reversals are located on it):
 * for x = cos 2t, v = -2 sin 2t, the rate of x - v/2 is v + 2x. At RK4's and RK45's step ends it
 * is f there to rounding; inside it is the derivative of the interpolant, within the method's
 * dense accuracy (one order below the interpolant's) of the true rate. */
static void test_dense_rate(void **state) {
  static const int methods[2] = {MRC_METHOD_RK4, MRC_METHOD_RK45};
  const size_t idx[2] = {0, 1};
  const double coef[2] = {1.0, -0.5};
  int k;
  (void)state;
  for (k = 0; k < 2; k++) {
    const double y0[2] = {1.0, 0.0};
    last_ctx c;
    mrc_ode *ode = make_ode(methods[k], 2, 1e-8, methods[k] == MRC_METHOD_RK4 ? 0.01 : 0.0);
    double *buf = (double *)malloc(mrc__ode_dense_size(ode) * sizeof(double));
    int i;
    assert_non_null(buf);
    memset(&c, 0, sizeof c);
    assert_ok(mrc_ode_init(ode, rhs_oscillator_last, &c, 0.0, y0));
    for (i = 0; i < 10; i++) {
      const double *f;
      double t0, t1, y[2], worst = 0.0;
      int q;
      assert_ok(mrc_ode_step(ode, 3.0));
      mrc__ode_dense_save(ode, buf);
      assert_ok(mrc_ode_last_step(ode, &t0, &t1, NULL));
      assert_ok(mrc_ode_state(ode, y));
      f = mrc__ode_current_deriv(ode);
      assert_close(mrc__ode_dense_rate(methods[k], 2, buf, t1, idx, coef, 2), f[0] - 0.5 * f[1], 1e-12, 1e-12);
      for (q = 0; q <= 8; q++) {
        const double t = t0 + (t1 - t0) * q / 8.0;
        const double exact = -2.0 * sin(2.0 * t) + 2.0 * cos(2.0 * t);
        const double e = fabs(mrc__ode_dense_rate(methods[k], 2, buf, t, idx, coef, 2) - exact);
        if (e > worst) worst = e;
      }
      assert_le(worst, 1e-5);
    }
    free(buf);
    mrc_ode_free(ode);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_options_defaults_and_versioning),
      cmocka_unit_test(test_create_rejects_bad_options),
      cmocka_unit_test(test_rk45_exponential),
      cmocka_unit_test(test_rk45_oscillator),
      cmocka_unit_test(test_rk45_error_tracks_tolerance),
      cmocka_unit_test(test_rk45_dense_between_steps),
      cmocka_unit_test(test_rk4_amplification_polynomial),
      cmocka_unit_test(test_rk4_fourth_order),
      cmocka_unit_test(test_rk4_dense_fourth_order),
      cmocka_unit_test(test_rhs_call_pattern),
      cmocka_unit_test(test_statistics_and_controller),
      cmocka_unit_test(test_hmax_respected),
      cmocka_unit_test(test_growth_limit),
      cmocka_unit_test(test_nonfinite_shrink_factor),
      cmocka_unit_test(test_rms_norm_independent_of_copies),
      cmocka_unit_test(test_initial_step),
      cmocka_unit_test(test_landing_keeps_step_size),
      cmocka_unit_test(test_rk45_callback_reject_retries),
      cmocka_unit_test(test_rk45_nonfinite_retries),
      cmocka_unit_test(test_rk45_screens_each_stage),
      cmocka_unit_test(test_rk45_nonfinite_fails_at_hmin),
      cmocka_unit_test(test_rk45_persistent_reject_underflows),
      cmocka_unit_test(test_rk45_underflow_at_hmin),
      cmocka_unit_test(test_persistent_failure_ends_at_once),
      cmocka_unit_test(test_first_step_when_the_norm_overflows),
      cmocka_unit_test(test_nested_calls_refused),
      cmocka_unit_test(test_callback_abort),
      cmocka_unit_test(test_rk4_failures),
      cmocka_unit_test(test_max_steps),
      cmocka_unit_test(test_argument_and_state_errors),
      cmocka_unit_test(test_evolve_lands_exactly),
      cmocka_unit_test(test_rk4_grid),
      cmocka_unit_test(test_rodas_stiff_closed_form),
      cmocka_unit_test(test_rodas_dense_stiff_order),
      cmocka_unit_test(test_rodas_l_stability),
      cmocka_unit_test(test_rodas_order),
      cmocka_unit_test(test_rodas_robertson),
      cmocka_unit_test(test_rodas_van_der_pol),
      cmocka_unit_test(test_rodas_difference_jacobian),
      cmocka_unit_test(test_rodas_difference_at_bound),
      cmocka_unit_test(test_rodas_call_pattern),
      cmocka_unit_test(test_rodas_singular),
      cmocka_unit_test(test_rodas_jacobian_callback),
      cmocka_unit_test(test_rodas_stiff_link_difference_jacobian),
      cmocka_unit_test(test_rodas_nonstiff_and_dense),
      cmocka_unit_test(test_private_dense_save_eval),
      cmocka_unit_test(test_no_allocation_after_create),
      cmocka_unit_test(test_step_floor_near_t0_zero),
      cmocka_unit_test(test_dense_finite_near_dbl_max),
      cmocka_unit_test(test_rtol_at_least_one_refused),
      cmocka_unit_test(test_last_evaluation_at_step_end),
      cmocka_unit_test(test_resume_keeps_controller),
      cmocka_unit_test(test_limit_stiff_after_resume),
      cmocka_unit_test(test_dopri5_solution),
      cmocka_unit_test(test_outputs_substituted),
      cmocka_unit_test(test_error_mask),
      cmocka_unit_test(test_dense_rate),
      cmocka_unit_test(test_nonfinite_screen),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
