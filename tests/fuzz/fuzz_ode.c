/* fuzz_ode.c -- libFuzzer harness of the generic integrators (mrc_ode_*): the input chooses a
 * small system (linear y' = A y + b, decoupled decay with a closed form, a nonlinear coupled one,
 * Van der Pol), a fault it may show from some time on (NaN, infinity, a rejected or aborted step, a
 * rejection window), the method id (valid and not), tolerances and step limits, then a sequence of
 * steps, evolves, restarts, Jacobian switches and dense-output probes inside, at the ends of and
 * outside the last step. Oracles: every status is documented; a failed step leaves time, state and
 * last step as they were and says why; an accepted step moves time forward, never past t_stop, with
 * a finite state; dense output at the step's ends equals the states there (to rounding), is finite
 * inside, and outside the step answers MRC_ERR_RANGE; evolve ends exactly at t_out; the statistics
 * add up (attempted = accepted + rejected <= max_steps); decay matches its closed form within a
 * tolerance tied to rtol and atol. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fuzz_common.h"

#define N_MAX 4

typedef struct sys {
  int family; /* 0 linear, 1 decay, 2 nonlinear, 3 Van der Pol */
  size_t n;
  double A[N_MAX][N_MAX], b[N_MAX], mu;
  int fault; /* 0 none, 1 NaN, 2 +inf, 3 reject (1), 4 abort (-1), 5 reject inside [tf, tf + w] */
  double tf, w;
  int jac_fault; /* the Jacobian callback returns 1 after tf */
} sys;

static int rhs(double t, const double *y, double *dy, void *user) {
  const sys *s = (const sys *)user;
  size_t i, j;
  if (s->fault == 3 && t > s->tf) return 1;
  if (s->fault == 4 && t > s->tf) return -1;
  if (s->fault == 5 && t > s->tf && t < s->tf + s->w) return 1;
  switch (s->family) {
  case 0:
    for (i = 0; i < s->n; i++) {
      dy[i] = s->b[i];
      for (j = 0; j < s->n; j++) dy[i] += s->A[i][j] * y[j];
    }
    break;
  case 1:
    for (i = 0; i < s->n; i++) dy[i] = s->A[i][i] * y[i];
    break;
  case 2:
    for (i = 0; i < s->n; i++) {
      const double yn = y[(i + 1) % s->n];
      dy[i] = s->A[i][i] * y[i] + s->A[i][(i + 1) % s->n] * yn * yn + s->b[i] * sin(y[i]);
    }
    break;
  default:
    dy[0] = y[1];
    dy[1] = s->mu * (1.0 - y[0] * y[0]) * y[1] - y[0];
    break;
  }
  if ((s->fault == 1 || s->fault == 2) && t > s->tf) dy[0] = s->fault == 1 ? NAN : INFINITY;
  return 0;
}

static int jac(double t, const double *y, const double *f, double *J, double *dfdt, void *user) {
  const sys *s = (const sys *)user;
  const size_t n = s->n;
  size_t i, j;
  (void)f;
  (void)dfdt;
  if (s->jac_fault && t > s->tf) return 1;
  switch (s->family) {
  case 0:
    for (i = 0; i < n; i++)
      for (j = 0; j < n; j++) J[i * n + j] = s->A[i][j];
    break;
  case 1:
    for (i = 0; i < n; i++) J[i * n + i] = s->A[i][i];
    break;
  case 2:
    for (i = 0; i < n; i++) {
      const size_t k = (i + 1) % n;
      J[i * n + i] += s->A[i][i] + s->b[i] * cos(y[i]);
      J[i * n + k] += 2.0 * s->A[i][k] * y[k];
    }
    break;
  default:
    J[1] = 1.0;
    J[2] = -2.0 * s->mu * y[0] * y[1] - 1.0;
    J[3] = s->mu * (1.0 - y[0] * y[0]);
    break;
  }
  return 0;
}

static void decode_sys(fz_in *in, sys *s) {
  size_t i, j;
  memset(s, 0, sizeof *s);
  s->family = (int)fz_pick(in, 4);
  s->n = s->family == 3 ? 2 : 1 + fz_pick(in, N_MAX);
  for (i = 0; i < s->n; i++) {
    for (j = 0; j < s->n; j++) s->A[i][j] = fz_real(in, -50.0, 50.0);
    s->b[i] = fz_real(in, -5.0, 5.0);
    if (s->family == 1) s->A[i][i] = -fz_real_log(in, 1e-2, 1e5);
  }
  s->mu = fz_real_log(in, 0.1, 1e3);
  s->fault = (int)fz_pick(in, 10);
  if (s->fault > 5) s->fault = 0;
  s->tf = fz_real(in, 0.0, 2.0);
  s->w = fz_real_log(in, 1e-6, 0.5);
  s->jac_fault = (fz_u8(in) & 7u) == 0;
  fz_def("/* system: family %d (0 y' = A y + b, 1 y_i' = A_ii y_i, 2 y_i' = A_ii y_i + A_i,i+1 y_{i+1}^2 + b_i sin y_i,"
         " 3 Van der Pol mu %s), n %zu; fault %d from t = %s (1 NaN, 2 inf, 3 reject, 4 abort, 5 reject for %s s);"
         " Jacobian fails after it: %d */",
         s->family, fz_d(s->mu), s->n, s->fault, fz_d(s->tf), fz_d(s->w), s->jac_fault);
  for (i = 0; i < s->n; i++)
    fz_def("/* A[%zu] = {%s, %s, %s, %s}, b[%zu] = %s */", i, fz_d(s->A[i][0]), fz_d(s->A[i][1]), fz_d(s->A[i][2]),
           fz_d(s->A[i][3]), i, fz_d(s->b[i]));
  fz_def("static int rhs(double t, const double *y, double *dy, void *user); /* as described above */");
}

/* The state at the start of the last accepted step, when the harness saw it. */
static double last_start[N_MAX];
static int have_start;

typedef struct view {
  double t, t_prev, h_next, y[N_MAX];
} view;

static void get_view(const mrc_ode *ode, view *v) {
  memset(v, 0, sizeof *v);
  (void)mrc_ode_time(ode, &v->t);
  (void)mrc_ode_state(ode, v->y);
  (void)mrc_ode_last_step(ode, &v->t_prev, NULL, &v->h_next);
}

/* States this large overflow in the dense output's coefficients: reported under their own id. */
static int huge(double x) { return !(fabs(x) < 1e100); }

static int close_to(double a, double b, double scale) { return fabs(a - b) <= 8.0 * DBL_EPSILON * scale + 1e-300; }

/* Dense output at and between the ends of the last step, and outside it. */
static void probe_dense(const mrc_ode *ode, const sys *s, const double *y_prev, int have_prev, fz_in *in) {
  view v;
  double yd[N_MAX];
  size_t i;
  int rc;
  get_view(ode, &v);
  rc = mrc_ode_dense(ode, v.t, yd);
  fz_call("mrc_ode_dense(ode, %s, yd); /* -> %s (the step's end) */", fz_d(v.t), fz_rc(rc));
  fz_check_status(rc, "mrc_ode_dense");
  if (rc == MRC_ERR_STATE) return;
  if (rc != MRC_OK) fz_fail("dense_end", "dense output at the step's end t = %s -> %s", fz_d(v.t), fz_rc(rc));
  for (i = 0; i < s->n; i++)
    if (!close_to(yd[i], v.y[i], fabs(v.y[i]) + (have_prev ? fabs(y_prev[i]) : 0.0)))
      fz_fail(huge(v.y[i]) || (have_prev && huge(y_prev[i])) ? "dense_overflow" : "dense_end", "dense output at the step's end t = %s: y[%zu] = %s, the state is %s", fz_d(v.t), i,
              fz_d(yd[i]), fz_d(v.y[i]));
  if (have_prev) {
    rc = mrc_ode_dense(ode, v.t_prev, yd);
    fz_call("mrc_ode_dense(ode, %s, yd); /* -> %s (the step's start) */", fz_d(v.t_prev), fz_rc(rc));
    if (rc != MRC_OK) fz_fail("dense_end", "dense output at the step's start -> %s", fz_rc(rc));
    for (i = 0; i < s->n; i++)
      if (!close_to(yd[i], y_prev[i], fabs(y_prev[i]) + fabs(v.y[i])))
        fz_fail(huge(v.y[i]) || huge(y_prev[i]) ? "dense_overflow" : "dense_end", "dense output at the step's start t = %s: y[%zu] = %s, the state there was %s",
                fz_d(v.t_prev), i, fz_d(yd[i]), fz_d(y_prev[i]));
  }
  {
    const double span = v.t - v.t_prev, th = fz_lin(in, -1.0, 2.0);
    const double t = v.t_prev + th * span;
    rc = mrc_ode_dense(ode, t, yd);
    fz_call("mrc_ode_dense(ode, %s, yd); /* -> %s (theta %s) */", fz_d(t), fz_rc(rc), fz_d(th));
    fz_check_status(rc, "mrc_ode_dense");
    if (th >= 0.0 && th <= 1.0 && span > 0.0) {
      if (rc != MRC_OK) fz_fail("dense_inside", "dense output inside the last step at theta %s -> %s", fz_d(th), fz_rc(rc));
      {
        int big = 0;
        for (i = 0; i < s->n; i++) big |= huge(v.y[i]) || (have_prev && huge(y_prev[i]));
        fz_check_finite(yd, s->n, big ? "dense_overflow" : "ode_finite", "dense output inside the last step");
      }
    }
    /* outside by more than the few ulps the header lets the dense output clamp */
    const double sl = 16.0 * DBL_EPSILON * fmax(fabs(v.t_prev), fabs(v.t));
    if ((t < v.t_prev - sl || t > v.t + sl) && rc != MRC_ERR_RANGE)
      fz_fail("dense_outside", "dense output at theta %s outside [%s, %s] -> %s, expected MRC_ERR_RANGE", fz_d(th),
              fz_d(v.t_prev), fz_d(v.t), fz_rc(rc));
  }
}

static void check_stats(const mrc_ode *ode, int64_t max_steps) {
  int64_t st = 0, acc = 0, rej = 0;
  (void)mrc_ode_stat(ode, MRC_STAT_STEPS, &st);
  (void)mrc_ode_stat(ode, MRC_STAT_ACCEPTED, &acc);
  (void)mrc_ode_stat(ode, MRC_STAT_REJECTED, &rej);
  if (st != acc + rej || st > max_steps || acc < 0 || rej < 0)
    fz_fail("stats", "%lld attempted, %lld accepted, %lld rejected, max_steps %lld", (long long)st, (long long)acc,
            (long long)rej, (long long)max_steps);
}

static void after_step(const mrc_ode *ode, const sys *s, int rc, const view *before, double t_stop, const char *call,
                       fz_in *in, int64_t max_steps) {
  view after;
  get_view(ode, &after);
  fz_check_status(rc, call);
  check_stats(ode, max_steps);
  if (rc != MRC_OK) {
    if (after.t != before->t || after.t_prev != before->t_prev || memcmp(after.y, before->y, sizeof after.y) != 0)
      fz_fail("unchanged_on_failure", "%s failed with %s and moved the integrator from t = %s to %s", call, fz_rc(rc),
              fz_d(before->t), fz_d(after.t));
    if (mrc_ode_errmsg(ode)[0] == '\0') fz_fail("errmsg", "%s failed with %s and left no message", call, fz_rc(rc));
    return;
  }
  if (!(after.t > before->t && after.t <= t_stop))
    fz_fail("step_time", "%s from t = %s to t = %s (t_stop %s)", call, fz_d(before->t), fz_d(after.t), fz_d(t_stop));
  fz_check_finite(after.y, s->n, "ode_finite", "state after an accepted step");
  if (!(after.h_next > 0.0) || !fz_finite(after.h_next))
    fz_fail("step_time", "next step size %s after an accepted step", fz_d(after.h_next));
  have_start = after.t_prev == before->t;
  memcpy(last_start, before->y, sizeof last_start);
  probe_dense(ode, s, last_start, have_start, in);
}

static void check_decay(const mrc_ode *ode, const sys *s, const double *y0, double t0, const view *v, double rtol,
                        double atol) {
  size_t i;
  int64_t steps = 0;
  (void)mrc_ode_stat(ode, MRC_STAT_STEPS, &steps);
  for (i = 0; i < s->n; i++) {
    const double exact = y0[i] * exp(s->A[i][i] * (v->t - t0));
    if (!(s->A[i][i] <= 0.0 && s->A[i][i] >= -1e6)) continue; /* the decoded range; not awkward values */
    /* the tolerance asked for, and the rounding of the steps taken, which no tolerance removes:
     * relative, and absolute at the spacing of the subnormal numbers (DBL_MIN * DBL_EPSILON), which
     * every step adds again (a subnormal state's increments are a few hundred spacings, each stage
     * rounding them to one: about 1,900 spacings after 300 RODAS steps at 1e-315) */
    const double tol = 1e3 * ((rtol + DBL_EPSILON) * fabs(y0[i]) + atol + DBL_MIN * DBL_EPSILON) +
                       64.0 * (double)steps * DBL_MIN * DBL_EPSILON;
    if (!(fabs(v->y[i] - exact) <= tol))
      fz_fail("decay_exact", "y[%zu](%s) = %s, closed form %s (lambda %s, tolerance %s)", i, fz_d(v->t), fz_d(v->y[i]),
              fz_d(exact), fz_d(s->A[i][i]), fz_d(tol));
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static const int methods[6] = {MRC_METHOD_RK4, MRC_METHOD_RK45, MRC_METHOD_RODAS, MRC_METHOD_AUTO, MRC_METHOD_RK45_HYST, 0};
  fz_in in;
  sys s;
  mrc_ode_options o;
  mrc_ode *ode = NULL;
  double y0[N_MAX], t0;
  int rc, ops = 0, ready = 0, use_jac = 0;
  size_t i;
  fz_in_init(&in, data, size);
  fz_trace_reset("fuzz_ode");
  have_start = 0;
  decode_sys(&in, &s);
  (void)mrc_ode_options_init(&o, sizeof o);
  o.method = methods[fz_pick(&in, 6)];
  if (o.method == 0) o.method = (int)fz_u8(&in) - 100;
  o.rtol = fz_real_log(&in, 1e-10, 1e-2);
  o.atol = fz_real_log(&in, 1e-12, 1e-3);
  o.h = fz_real_log(&in, 1e-5, 0.1);
  {
    const unsigned sel = fz_u8(&in);
    if (o.method != MRC_METHOD_RK4 && (sel & 1u)) o.h = 0.0;
    o.hmin = (sel & 2u) ? fz_real_log(&in, 1e-12, 1e-4) : 0.0;
    o.hmax = (sel & 4u) ? fz_real_log(&in, 1e-4, 1.0) : 0.0;
  }
  o.max_steps = 1 + (int64_t)(fz_u16(&in) % 3000u);
  fz_call("mrc_ode *ode = NULL; mrc_ode_options o; double y0[%d], y[%d], yd[%d];", N_MAX, N_MAX, N_MAX);
  fz_call("mrc_ode_options_init(&o, sizeof o); o.method = %d; o.rtol = %s; o.atol = %s; o.h = %s; o.hmin = %s; "
          "o.hmax = %s; o.max_steps = %lld;",
          o.method, fz_d(o.rtol), fz_d(o.atol), fz_d(o.h), fz_d(o.hmin), fz_d(o.hmax), (long long)o.max_steps);
  rc = mrc_ode_create(&ode, s.n, &o, NULL);
  fz_call("mrc_ode_create(&ode, %zu, &o, NULL); /* -> %s */", s.n, fz_rc(rc));
  fz_check_status(rc, "mrc_ode_create");
  if (rc != MRC_OK) {
    if (ode != NULL) fz_fail("out_null", "mrc_ode_create failed and left *out non-NULL");
    fz_trace_done();
    return 0;
  }
  t0 = 0.0;
  for (i = 0; i < N_MAX; i++) y0[i] = 0.0;
  while (fz_more(&in) && ops++ < 24) {
    const unsigned op = ready ? fz_pick(&in, 8) : 5;
    view before;
    get_view(ode, &before);
    switch (op) {
    case 0: case 1: case 2: {
      const unsigned sel = fz_u8(&in);
      const double t_stop = sel < 16 ? INFINITY : sel < 24 ? before.t - fz_lin(&in, 0.0, 1.0)
                                                           : before.t + fz_real_log(&in, 1e-6, 1.0);
      const double c0 = fz_cpu();
      rc = mrc_ode_step(ode, t_stop);
      fz_call("mrc_ode_step(ode, %s); /* -> %s */", fz_d(t_stop), fz_rc(rc));
      fz_check_time(c0, "mrc_ode_step");
      after_step(ode, &s, rc, &before, t_stop, "mrc_ode_step", &in, o.max_steps);
      break;
    }
    case 3: {
      const double t_out = before.t + fz_real(&in, 0.0, 0.5);
      double y[N_MAX];
      view v;
      const double c0 = fz_cpu();
      rc = mrc_ode_evolve(ode, t_out, y);
      fz_call("mrc_ode_evolve(ode, %s, y); /* -> %s */", fz_d(t_out), fz_rc(rc));
      fz_check_time(c0, "mrc_ode_evolve");
      have_start = 0; /* evolve may take many steps: the harness has not seen the last one start */
      fz_check_status(rc, "mrc_ode_evolve");
      check_stats(ode, o.max_steps);
      get_view(ode, &v);
      if (rc == MRC_OK) {
        if (v.t != t_out || memcmp(y, v.y, s.n * sizeof(double)) != 0)
          fz_fail("evolve_end", "mrc_ode_evolve to %s ended at %s (or y differs from the state)", fz_d(t_out), fz_d(v.t));
        fz_check_finite(v.y, s.n, "ode_finite", "state after mrc_ode_evolve");
        /* within the decoded tolerances only: rtol of 1e4 promises nothing */
        if (s.family == 1 && s.fault == 0 && o.method != MRC_METHOD_RK4 && o.rtol <= 1e-2 && o.atol <= 1e-3)
          check_decay(ode, &s, y0, t0, &v, o.rtol, o.atol);
      } else if (v.t < before.t) {
        fz_fail("unchanged_on_failure", "mrc_ode_evolve failed and moved time back from %s to %s", fz_d(before.t), fz_d(v.t));
      }
      break;
    }
    case 4:
      probe_dense(ode, &s, last_start, have_start, &in);
      break;
    case 5: {
      t0 = fz_real(&in, -1.0, 1.0);
      for (i = 0; i < s.n; i++) y0[i] = fz_real(&in, -2.0, 2.0);
      fz_call("y0[0] = %s; y0[1] = %s; y0[2] = %s; y0[3] = %s;", fz_d(y0[0]), fz_d(y0[1]), fz_d(y0[2]), fz_d(y0[3]));
      rc = mrc_ode_init(ode, rhs, &s, t0, y0);
      fz_call("mrc_ode_init(ode, rhs, &sys, %s, y0); /* -> %s */", fz_d(t0), fz_rc(rc));
      fz_check_status(rc, "mrc_ode_init");
      ready = rc == MRC_OK;
      have_start = 0;
      if (!ready) {
        rc = mrc_ode_step(ode, INFINITY);
        if (rc != MRC_ERR_STATE)
          fz_fail("state_after_failed_init", "mrc_ode_step after a failed mrc_ode_init -> %s, expected MRC_ERR_STATE",
                  fz_rc(rc));
      } else {
        view v;
        get_view(ode, &v);
        if (v.t != t0 || v.t_prev != t0 || memcmp(v.y, y0, s.n * sizeof(double)) != 0)
          fz_fail("init_state", "after mrc_ode_init(t0 = %s) time %s, t_prev %s", fz_d(t0), fz_d(v.t), fz_d(v.t_prev));
      }
      break;
    }
    case 6: {
      use_jac = !use_jac;
      rc = mrc_ode_set_jacobian(ode, use_jac ? jac : NULL, &s);
      fz_call("mrc_ode_set_jacobian(ode, %s, &sys); /* -> %s */", use_jac ? "jac" : "NULL", fz_rc(rc));
      fz_check_status(rc, "mrc_ode_set_jacobian");
      break;
    }
    default: {
      const int key = (int)fz_pick(&in, MRC_STAT_COUNT + 2) - 1;
      int64_t v = -1;
      rc = mrc_ode_stat(ode, key, &v);
      fz_call("mrc_ode_stat(ode, %d, &n); /* -> %s */", key, fz_rc(rc));
      fz_check_status(rc, "mrc_ode_stat");
      if ((rc == MRC_OK) != (key >= 0 && key < MRC_STAT_COUNT)) fz_fail("key", "mrc_ode_stat(%d) -> %s", key, fz_rc(rc));
      break;
    }
    }
  }
  mrc_ode_free(ode);
  fz_call("mrc_ode_free(ode);");
  fz_trace_done();
  return 0;
}
