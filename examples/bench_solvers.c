/* bench_solvers.c -- work-precision benchmark of crash integration. The paper's eight models at
 * 35, 45, 65 and 85 km/h and 2.25 V are integrated over the crash (0 to 0.3 s, or to --t-end) by mrcrash's RK4
 * (at its largest stable step, found by bisection), RK45, RK45_HYST, RODAS and AUTO (with the hysteresis formulation), by SUNDIALS CVODE (BDF,
 * dense direct linear solver) and by GSL's rkf45 and msbdf, every one of them driving the same
 * network right-hand side through mrc_net_rhs_callback. For each method, model, speed and
 * tolerance it reports the relative error of the occupant node's peak crush and peak
 * deceleration against a tight reference, the accepted steps, the solver's right-hand-side calls
 * and the time per crash (minimum over repeats, monotonic clock); then the ratios targeted by the performance
 * issue. How each quantity is measured is explained at the definitions below and in
 * docs/performance.md.
 * Usage: bench_solvers [--csv] [--repeat N] [--quick] [--only M1,M2,...] [--rk4-accept E] [--t-end S] */
#define _POSIX_C_SOURCE 199309L

#include "mrcrash.h"
#include "common/bench_clock.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ---- the benchmark set ----------------------------------------------------------------------
 * t_end = 0.3 s (the default; --t-end sets another horizon, and the references and peaks, maxima
 * over the whole run [0, t_end], are then those of that horizon) is the crash as far as the
 * comparison needs it. Every peak deceleration comes
 * before 0.07 s; the base, integrated and extended-M2 models reach their peak crush by 0.2 s
 * (the paper's 2-DoF horizon), the 1-DoF extended model near 0.29-0.31 s; the 2-DoF extended-M1
 * crush is still rising slowly at 0.3 s (it peaks near 0.34 s), so there, as for the 1-DoF
 * extended model at the higher speeds, the maximum over [0, 0.3 s] is the end value, an equally
 * good test of accuracy. Past the paper's horizons (0.25 s and 0.2 s), it also makes every
 * method integrate through the stiff reversals of the hysteresis after the peaks. The paper's
 * tables run to 1.0 s (--t-end 1.0): there every crush peak lies inside the run, and the near-rest
 * tail, where the explicit methods are held by stability alone, is two thirds of the horizon. */
#define T_END_DEFAULT 0.3
static double g_t_end = T_END_DEFAULT;
#define N_SPEEDS 4
#define N_CRASHES (MRC_MODEL_COUNT * N_SPEEDS)
static const double speeds_kmh[N_SPEEDS] = {35.0, 45.0, 65.0, 85.0};

/* Tolerances: rtol in half-decade steps (so that each method's cheapest tolerance meeting an
 * accuracy is found to within a factor of about 3), atol = ATOL_RATIO * rtol on every component
 * (states are metres, m/s, volts and joules; 1e-3 of rtol keeps z, the smallest, under relative
 * control). The slow explicit methods (mrcrash RK45, GSL rkf45: held to microsecond steps by
 * the stiffness whatever the tolerance) run at the whole decades only. */
#define N_TOLS 13
static const double tolerances[N_TOLS] = {1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7,
                                          3e-8, 1e-8, 3e-9, 1e-9, 3e-10, 1e-10};
#define ATOL_RATIO 1e-3
/* The reference: RK45_HYST at REF_RTOL, checked against plain RK45 at the same tolerance. */
#define REF_RTOL 1e-12
/* Accuracy at which the speed ratios are taken: both peaks, every crash. */
#define TARGET_ERR 1e-6

typedef enum method_id {
  M_RK4 = 0,
  M_RK45,
  M_HYST,
  M_RODAS,
  M_AUTO,
  M_CVODE,
  M_RKF45,
  M_MSBDF,
  M_COUNT
} method_id;
static const char *const method_name[M_COUNT] = {"mrcrash_rk4",       "mrcrash_rk45", "mrcrash_rk45_hyst",
                                                 "mrcrash_rodas",     "mrcrash_auto_hyst", "cvode_bdf",
                                                 "gsl_rkf45",         "gsl_msbdf"};
static int method_is_mrcrash(int m) { return m <= M_AUTO; }

typedef struct crash {
  int model;
  double kmh;
  mrc_net *net;
  size_t n;      /* state size */
  size_t ix, iv; /* state indices of the occupant's position and velocity */
  int occ;       /* occupant node */
  double ref_x, ref_a;
  double rk4_h; /* RK4's largest stable step */
} crash;

/* One integration: peaks, work and seconds of its timed part (run_clock). */
typedef struct outcome {
  int ok;
  double peak_x, peak_a;
  int64_t steps, rhs;
  double seconds;
} outcome;

static int g_csv = 0; /* --csv: CSV on stdout, every other line on stderr */

static void say(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vfprintf(g_csv ? stderr : stdout, fmt, ap);
  va_end(ap);
}


/* ---- peak location on a foreign solver's dense output ----------------------------------------
 * mrcrash locates its peaks inside mrc_sim_run on its own continuous extension. For CVODE and
 * GSL the benchmark does the same on theirs: after every accepted step the occupant's x and |a|
 * are evaluated at the step end (a from one network evaluation there, outside the counted RHS
 * calls but inside the timed region, as mrcrash's monitoring is), a running maximum that stops
 * rising is refined by Brent's method over the two steps around it, and each trial point is the
 * solver's interpolant at that time fed through the network. CVODE's interpolant is its own:
 * the Nordsieck polynomial of the step, captured after each step as the Taylor coefficients
 * CVodeGetDky gives at the step end (exactly the polynomial CVodeGetDky evaluates in that step,
 * kept for one more step so that a maximum near a step boundary can be bracketed by both steps).
 * gsl_odeiv2 offers no continuous extension, so a GSL step is interpolated by the cubic Hermite
 * polynomial through the states and derivatives at its two ends (fourth-order accurate; the
 * derivatives come from the same network evaluation at each step end). */
enum { TRACK_NORDSIECK = 0, TRACK_HERMITE = 1 };
#define NORDSIECK_MAX 6 /* BDF orders up to 5: six Taylor coefficients */

typedef struct tracker {
  mrc_net *net;
  size_t n, ix, iv;
  int kind;
  int cur, nsteps;
  double t0[2], t1[2];
  double anchor[2]; /* Nordsieck: time the Taylor coefficients are taken at */
  int q[2];         /* Nordsieck: polynomial degree of the step */
  double *coef[2];  /* Nordsieck: q+1 Taylor coefficients at t1 (n each); Hermite: y0, f0, y1, f1 */
  double *ytmp, *ftmp;
  double best[2], best_t[2];
  int pending[2];
} tracker;

static int tracker_alloc(tracker *tr, mrc_net *net, size_t n, size_t ix, size_t iv, int kind) {
  const size_t per = (kind == TRACK_NORDSIECK ? NORDSIECK_MAX : 4) * n;
  double *buf = (double *)calloc(2 * per + 2 * n, sizeof(double));
  if (buf == NULL) return -1;
  memset(tr, 0, sizeof *tr);
  tr->net = net;
  tr->n = n;
  tr->ix = ix;
  tr->iv = iv;
  tr->kind = kind;
  tr->coef[0] = buf;
  tr->coef[1] = buf + per;
  tr->ytmp = buf + 2 * per;
  tr->ftmp = tr->ytmp + n;
  return 0;
}

static void tracker_free(tracker *tr) { free(tr->coef[0]); }

/* The interpolated state at t into y, from the saved step that covers t. */
static void tracker_state(const tracker *tr, double t, double *y) {
  const int prev = 1 - tr->cur;
  const int s = (tr->nsteps > 1 && t < tr->t0[tr->cur]) ? prev : tr->cur;
  const double *c = tr->coef[s];
  const size_t n = tr->n;
  size_t i;
  if (tr->kind == TRACK_NORDSIECK) {
    const double dt = t - tr->anchor[s];
    int k;
    for (i = 0; i < n; i++) y[i] = c[(size_t)tr->q[s] * n + i];
    for (k = tr->q[s] - 1; k >= 0; k--)
      for (i = 0; i < n; i++) y[i] = y[i] * dt + c[(size_t)k * n + i];
  } else {
    const double h = tr->t1[s] - tr->t0[s], u = (t - tr->t0[s]) / h, w = 1.0 - u;
    const double h00 = (1.0 + 2.0 * u) * w * w, h10 = u * w * w * h;
    const double h01 = u * u * (3.0 - 2.0 * u), h11 = -u * u * w * h;
    for (i = 0; i < n; i++) y[i] = h00 * c[i] + h10 * c[n + i] + h01 * c[2 * n + i] + h11 * c[3 * n + i];
  }
}

/* Monitor k (0: occupant x, 1: occupant |a|) at state y, time t; -inf if the network fails. */
static double monitor(tracker *tr, int k, double t, const double *y) {
  if (k == 0) return y[tr->ix];
  if (mrc_net_rhs(tr->net, t, y, tr->ftmp) != MRC_OK) return -HUGE_VAL;
  return fabs(tr->ftmp[tr->iv]);
}

static double monitor_at(tracker *tr, int k, double t) {
  tracker_state(tr, t, tr->ytmp);
  return monitor(tr, k, t, tr->ytmp);
}

/* Monitor k of a tracker as an mrc_scalar_fn of time, for the library's mrc_maximize. */
typedef struct probe {
  tracker *tr;
  int k;
} probe;

static int probe_at(double t, double *value, void *user) {
  const probe *p = (const probe *)user;
  *value = monitor_at(p->tr, p->k, t);
  return 0;
}

static void settle(tracker *tr, int k, int at_end) {
  const int prev = 1 - tr->cur;
  const double lo = (!at_end && tr->nsteps >= 2) ? tr->t0[prev] : tr->t0[tr->cur];
  const double hi = tr->t1[tr->cur];
  double tx = tr->best_t[k], gx = tr->best[k];
  probe p;
  p.tr = tr;
  p.k = k;
  /* the time tolerance 1e-9 of the bracket leaves an error of order 1e-18 of g's variation */
  if (hi > lo) (void)mrc_maximize(probe_at, &p, lo, hi, tr->best_t[k], 1e-9 * (hi - lo) + 4.0 * DBL_EPSILON * fabs(hi), &tx, &gx);
  if (gx > tr->best[k]) {
    tr->best[k] = gx;
    tr->best_t[k] = tx;
  }
  tr->pending[k] = 0;
}

/* Start at (t0, y0); for Hermite steps also keeps f(t0, y0) as the next step's start. */
static int tracker_start(tracker *tr, double t0, const double *y0) {
  int k;
  if (mrc_net_rhs(tr->net, t0, y0, tr->ftmp) != MRC_OK) return -1;
  tr->nsteps = 0;
  tr->cur = 1;
  for (k = 0; k < 2; k++) {
    tr->best[k] = k == 0 ? y0[tr->ix] : fabs(tr->ftmp[tr->iv]);
    tr->best_t[k] = t0;
    tr->pending[k] = 1;
  }
  if (tr->kind == TRACK_HERMITE) {
    /* the "end of the previous step", where the first step starts */
    memcpy(tr->coef[tr->cur] + 2 * tr->n, y0, tr->n * sizeof(double));
    memcpy(tr->coef[tr->cur] + 3 * tr->n, tr->ftmp, tr->n * sizeof(double));
  }
  return 0;
}

/* The slot that the step ending now is to be saved in (the caller fills coef and q for Nordsieck
 * steps before calling tracker_step). */
static int tracker_next_slot(const tracker *tr) { return 1 - tr->cur; }

/* After an accepted step [t0, t1] ending at y1 (Nordsieck: the slot was filled by the caller). */
static int tracker_step(tracker *tr, double t0, double t1, const double *y1) {
  const int s = 1 - tr->cur;
  const size_t n = tr->n;
  double g[2];
  int k;
  if (mrc_net_rhs(tr->net, t1, y1, tr->ftmp) != MRC_OK) return -1;
  if (tr->kind == TRACK_HERMITE) {
    const double *prev_end = tr->coef[tr->cur] + 2 * n; /* y, f at the end of the previous step */
    double *c = tr->coef[s];
    memcpy(c, prev_end, 2 * n * sizeof(double));
    memcpy(c + 2 * n, y1, n * sizeof(double));
    memcpy(c + 3 * n, tr->ftmp, n * sizeof(double));
  }
  g[0] = y1[tr->ix];
  g[1] = fabs(tr->ftmp[tr->iv]);
  tr->cur = s;
  tr->t0[s] = t0;
  tr->t1[s] = t1;
  tr->nsteps++;
  for (k = 0; k < 2; k++) {
    if (g[k] > tr->best[k]) {
      tr->best[k] = g[k];
      tr->best_t[k] = t1;
      tr->pending[k] = 1;
    } else if (tr->pending[k]) {
      settle(tr, k, 0);
    }
  }
  return 0;
}

static void tracker_finish(tracker *tr, double *peak_x, double *peak_a) {
  int k;
  for (k = 0; k < 2; k++)
    if (tr->pending[k] && tr->nsteps > 0) settle(tr, k, 1);
  *peak_x = tr->best[0];
  *peak_a = tr->best[1];
}

/* ---- mrcrash's own methods ------------------------------------------------------------------- */

/* formulation: mrc_formulation (RK45_HYST sets the hysteresis formulation itself). */
static int run_mrcrash(const crash *c, int method, int formulation, double rtol, double h, outcome *o) {
  mrc_sim_options so;
  mrc_result *r = NULL;
  double t0, t1;
  int rc;
  memset(o, 0, sizeof *o);
  mrc_sim_options_init(&so, sizeof so);
  so.ode.method = method;
  so.formulation = formulation;
  so.ode.rtol = rtol > 0.0 ? rtol : 1e-6;
  so.ode.atol = ATOL_RATIO * so.ode.rtol;
  so.ode.h = h;
  so.t_end = g_t_end;
  so.sample_dt = 0.0; /* peaks only, as a design sweep runs */
  /* only the two extrema compared, as for the other solvers */
  so.peaks = ((int64_t)1 << MRC_PEAK_NODE_MAX_X) | ((int64_t)1 << MRC_PEAK_NODE_MAX_ABS_A);
  t0 = run_clock();
  rc = mrc_sim_run(c->net, &so, &r);
  t1 = run_clock();
  if (rc != MRC_OK) return rc;
  o->seconds = t1 - t0;
  mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, c->occ, &o->peak_x, NULL);
  mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_A, c->occ, &o->peak_a, NULL);
  mrc_result_stat(r, MRC_STAT_ACCEPTED, &o->steps);
  mrc_result_stat(r, MRC_STAT_RHS_CALLS, &o->rhs);
  mrc_result_free(r);
  o->ok = isfinite(o->peak_x) && isfinite(o->peak_a);
  return o->ok ? MRC_OK : MRC_ERR_NONFINITE;
}

/* ---- SUNDIALS CVODE: BDF, Newton iteration, dense direct solver with CVODE's own
 * difference-quotient Jacobian (n RHS calls per Jacobian, counted). The RHS calls are counted by
 * the wrapper and checked against CVODE's nfe + nfeLS. ---------------------------------------- */
typedef struct counted_rhs {
  mrc_net *net;
  int64_t calls;
  size_t n;
  double *f0, *ytmp, *ftmp; /* finite-difference Jacobian (GSL) */
} counted_rhs;

static int cvode_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user) {
  counted_rhs *cr = (counted_rhs *)user;
  cr->calls++;
  return mrc_net_rhs_callback(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), cr->net);
}

static int run_cvode(const crash *c, double rtol, outcome *o) {
  SUNContext ctx = NULL;
  N_Vector y = NULL, dky = NULL;
  SUNMatrix A = NULL;
  SUNLinearSolver LS = NULL;
  void *mem = NULL;
  counted_rhs cr;
  tracker tr;
  double *y0 = NULL;
  double t = 0.0, tstart, tprev = 0.0;
  int rc = -1, flag;
  memset(o, 0, sizeof *o);
  memset(&cr, 0, sizeof cr);
  cr.net = c->net;
  if (tracker_alloc(&tr, c->net, c->n, c->ix, c->iv, TRACK_NORDSIECK) != 0) return -1;
#if defined(SUNDIALS_VERSION_MAJOR) && SUNDIALS_VERSION_MAJOR >= 7
  if (SUNContext_Create(SUN_COMM_NULL, &ctx) != 0) goto done;
#else
  if (SUNContext_Create(NULL, &ctx) != 0) goto done;
#endif
  y = N_VNew_Serial((sunindextype)c->n, ctx);
  dky = N_VNew_Serial((sunindextype)c->n, ctx);
  y0 = (double *)malloc(c->n * sizeof(double));
  if (y == NULL || dky == NULL || y0 == NULL) goto done;
  mrc_net_initial_state(c->net, y0, c->n);
  memcpy(N_VGetArrayPointer(y), y0, c->n * sizeof(double));
  mem = CVodeCreate(CV_BDF, ctx);
  if (mem == NULL) goto done;
  if (CVodeInit(mem, cvode_rhs, 0.0, y) != CV_SUCCESS) goto done;
  if (CVodeSStolerances(mem, rtol, ATOL_RATIO * rtol) != CV_SUCCESS) goto done;
  if (CVodeSetUserData(mem, &cr) != CV_SUCCESS) goto done;
  if (CVodeSetMaxNumSteps(mem, 10000000L) != CV_SUCCESS) goto done;
  if (CVodeSetStopTime(mem, g_t_end) != CV_SUCCESS) goto done;
  A = SUNDenseMatrix((sunindextype)c->n, (sunindextype)c->n, ctx);
  LS = SUNLinSol_Dense(y, A, ctx);
  if (A == NULL || LS == NULL || CVodeSetLinearSolver(mem, LS, A) != CV_SUCCESS) goto done;

  tstart = run_clock();
  if (tracker_start(&tr, 0.0, y0) != 0) goto done;
  while (t < g_t_end) {
    sunrealtype tret = 0.0, tcur = 0.0, hlast = 0.0;
    int q = 0, k, s;
    size_t i;
    double fact = 1.0;
    flag = CVode(mem, g_t_end, y, &tret, CV_ONE_STEP);
    if (flag < 0) goto done;
    CVodeGetCurrentTime(mem, &tcur);
    CVodeGetLastStep(mem, &hlast);
    CVodeGetLastOrder(mem, &q);
    if (q + 1 > NORDSIECK_MAX) goto done;
    s = tracker_next_slot(&tr);
    tr.q[s] = q;
    for (k = 0; k <= q; k++) {
      double *dst = tr.coef[s] + (size_t)k * c->n;
      const double *src;
      if (CVodeGetDky(mem, tcur, k, dky) != CV_SUCCESS) goto done;
      src = N_VGetArrayPointer(dky);
      if (k > 0) fact *= (double)k;
      for (i = 0; i < c->n; i++) dst[i] = src[i] / fact;
    }
    /* The polynomial is anchored at CVODE's internal time tcur; the step covers
     * [tcur - hlast, tret] (tret differs from tcur by rounding only, at the stop time). */
    tr.anchor[s] = tcur;
    t = tret;
    if (tracker_step(&tr, fmax(tprev, tcur - hlast), t, N_VGetArrayPointer(y)) != 0) goto done;
    tprev = t;
  }
  tracker_finish(&tr, &o->peak_x, &o->peak_a);
  o->seconds = run_clock() - tstart;
  {
    long nst = 0, nfe = 0, nfels = 0;
    CVodeGetNumSteps(mem, &nst);
    CVodeGetNumRhsEvals(mem, &nfe);
    CVodeGetNumLinRhsEvals(mem, &nfels);
    o->steps = (int64_t)nst;
    o->rhs = cr.calls;
    if ((int64_t)(nfe + nfels) != cr.calls) {
      fprintf(stderr, "cvode: counted %lld RHS calls, CVODE reports %ld + %ld\n", (long long)cr.calls, nfe, nfels);
      goto done;
    }
  }
  o->ok = isfinite(o->peak_x) && isfinite(o->peak_a);
  rc = o->ok ? 0 : -1;
done:
  if (mem != NULL) CVodeFree(&mem);
  if (LS != NULL) SUNLinSolFree(LS);
  if (A != NULL) SUNMatDestroy(A);
  if (y != NULL) N_VDestroy(y);
  if (dky != NULL) N_VDestroy(dky);
  if (ctx != NULL) SUNContext_Free(&ctx);
  free(y0);
  tracker_free(&tr);
  return rc;
}

/* ---- GSL odeiv2: rkf45 (explicit) and msbdf (BDF, needs a Jacobian). msbdf's Jacobian is a
 * forward difference of the same network RHS: column j from one extra call with y_j moved by
 * sqrt(eps) * max(|y_j|, 1e-3) (the floor 1e-3 is ATOL_RATIO, below which a component is held
 * by the absolute tolerance), df/dt likewise in t; n + 2 counted calls per Jacobian. GSL has no
 * automatic first step: both start at 1e-6 s. ---------------------------------------------- */
#define GSL_H_START 1e-6

static int gsl_rhs(double t, const double y[], double dydt[], void *params) {
  counted_rhs *cr = (counted_rhs *)params;
  cr->calls++;
  return mrc_net_rhs_callback(t, y, dydt, cr->net) == 0 ? GSL_SUCCESS : GSL_EBADFUNC;
}

static int gsl_jac(double t, const double y[], double *dfdy, double dfdt[], void *params) {
  counted_rhs *cr = (counted_rhs *)params;
  const size_t n = cr->n;
  const double sq = sqrt(DBL_EPSILON);
  size_t i, j;
  if (gsl_rhs(t, y, cr->f0, cr) != GSL_SUCCESS) return GSL_EBADFUNC;
  memcpy(cr->ytmp, y, n * sizeof(double));
  for (j = 0; j < n; j++) {
    const double yj = y[j];
    const double yp = yj + sq * fmax(fabs(yj), ATOL_RATIO);
    const double dj = yp - yj; /* the increment actually represented */
    cr->ytmp[j] = yp;
    if (gsl_rhs(t, cr->ytmp, cr->ftmp, cr) != GSL_SUCCESS) return GSL_EBADFUNC;
    for (i = 0; i < n; i++) dfdy[i * n + j] = (cr->ftmp[i] - cr->f0[i]) / dj;
    cr->ytmp[j] = yj;
  }
  {
    const double tp = t + sq * fmax(fabs(t), 1e-3);
    const double dt = tp - t;
    if (gsl_rhs(tp, y, cr->ftmp, cr) != GSL_SUCCESS) return GSL_EBADFUNC;
    for (i = 0; i < n; i++) dfdt[i] = (cr->ftmp[i] - cr->f0[i]) / dt;
  }
  return GSL_SUCCESS;
}

static int run_gsl(const crash *c, int method, double rtol, outcome *o) {
  gsl_odeiv2_system sys;
  gsl_odeiv2_driver *drv = NULL;
  counted_rhs cr;
  tracker tr;
  double *y = NULL, *work = NULL;
  double t = 0.0, h = GSL_H_START, tstart;
  int64_t steps = 0;
  int rc = -1;
  memset(o, 0, sizeof *o);
  memset(&cr, 0, sizeof cr);
  cr.net = c->net;
  cr.n = c->n;
  if (tracker_alloc(&tr, c->net, c->n, c->ix, c->iv, TRACK_HERMITE) != 0) return -1;
  y = (double *)malloc(c->n * sizeof(double));
  work = (double *)malloc(3 * c->n * sizeof(double));
  if (y == NULL || work == NULL) goto done;
  cr.f0 = work;
  cr.ytmp = work + c->n;
  cr.ftmp = work + 2 * c->n;
  mrc_net_initial_state(c->net, y, c->n);
  sys.function = gsl_rhs;
  sys.jacobian = method == M_MSBDF ? gsl_jac : NULL;
  sys.dimension = c->n;
  sys.params = &cr;
  drv = gsl_odeiv2_driver_alloc_y_new(&sys, method == M_MSBDF ? gsl_odeiv2_step_msbdf : gsl_odeiv2_step_rkf45,
                                      GSL_H_START, ATOL_RATIO * rtol, rtol);
  if (drv == NULL) goto done;

  tstart = run_clock();
  if (tracker_start(&tr, 0.0, y) != 0) goto done;
  while (t < g_t_end) {
    const double tprev = t;
    const int status = gsl_odeiv2_evolve_apply(drv->e, drv->c, drv->s, &sys, &t, g_t_end, &h, y);
    if (status != GSL_SUCCESS) goto done;
    if (!(t > tprev)) goto done;
    steps++;
    if (tracker_step(&tr, tprev, t, y) != 0) goto done;
    if (steps > 100000000) goto done;
  }
  tracker_finish(&tr, &o->peak_x, &o->peak_a);
  o->seconds = run_clock() - tstart;
  o->steps = steps;
  o->rhs = cr.calls;
  o->ok = isfinite(o->peak_x) && isfinite(o->peak_a);
  rc = o->ok ? 0 : -1;
done:
  if (drv != NULL) gsl_odeiv2_driver_free(drv);
  free(y);
  free(work);
  tracker_free(&tr);
  return rc;
}

/* ---- one measured point: the minimum time over repeats ---------------------------------------
 * Every configuration is run at least `min_rep` times, and more (up to MAX_REP) while the time
 * spent on it stays under REP_BUDGET seconds, so fast runs get many repeats and slow runs few
 * (the machines these run on are shared: the minimum is the least disturbed run). */
#define MAX_REP 200
#define REP_BUDGET 0.04

static int g_min_rep = 3;

static int run_once(const crash *c, int method, double rtol, outcome *o) {
  switch (method) {
  case M_RK4:
    return run_mrcrash(c, MRC_METHOD_RK4, MRC_FORMULATION_PLAIN, 0.0, c->rk4_h, o);
  case M_RK45:
    return run_mrcrash(c, MRC_METHOD_RK45, MRC_FORMULATION_PLAIN, rtol, 0.0, o);
  case M_HYST:
    return run_mrcrash(c, MRC_METHOD_RK45_HYST, MRC_FORMULATION_HYSTERESIS, rtol, 0.0, o);
  case M_RODAS:
    return run_mrcrash(c, MRC_METHOD_RODAS, MRC_FORMULATION_PLAIN, rtol, 0.0, o);
  case M_AUTO:
    return run_mrcrash(c, MRC_METHOD_AUTO, MRC_FORMULATION_HYSTERESIS, rtol, 0.0, o);
  case M_CVODE:
    return run_cvode(c, rtol, o);
  default:
    return run_gsl(c, method, rtol, o);
  }
}

static int measure(const crash *c, int method, double rtol, int min_rep, outcome *o) {
  double spent = 0.0, best;
  int rep, rc = run_once(c, method, rtol, o);
  if (rc != 0) return rc;
  best = o->seconds;
  spent = o->seconds;
  for (rep = 1; rep < MAX_REP && (rep < min_rep || spent < REP_BUDGET); rep++) {
    outcome again;
    rc = run_once(c, method, rtol, &again);
    if (rc != 0) return rc;
    spent += again.seconds;
    if (again.seconds < best) best = again.seconds;
  }
  o->seconds = best;
  return 0;
}

static double rel_err(double v, double ref) { return fabs(v - ref) / fabs(ref); }

/* The ratio timed again, interleaved: INTERLEAVE_ROUNDS rounds over the 32 crashes, each crash run
 * with method a at rtol_a and then with method b at rtol_b (each the minimum of `measure`), and
 * per method the sum over the crashes of each crash's fastest round. The sweep times one method
 * minutes after the other, so a drift of the shared machine's speed in between moved the printed
 * ratio by several per cent from run to run; interleaved, a drift hits both alike. */
#define INTERLEAVE_ROUNDS 3
static int interleaved_totals(const crash *cr, int a, double rtol_a, int b, double rtol_b, double *ta, double *tb) {
  double best_a[N_CRASHES], best_b[N_CRASHES];
  int round, ci;
  *ta = *tb = 0.0;
  for (round = 0; round < INTERLEAVE_ROUNDS; round++)
    for (ci = 0; ci < N_CRASHES; ci++) {
      outcome oa, ob;
      if (measure(&cr[ci], a, rtol_a, g_min_rep, &oa) != 0 || measure(&cr[ci], b, rtol_b, g_min_rep, &ob) != 0)
        return -1;
      if (round == 0 || oa.seconds < best_a[ci]) best_a[ci] = oa.seconds;
      if (round == 0 || ob.seconds < best_b[ci]) best_b[ci] = ob.seconds;
    }
  for (ci = 0; ci < N_CRASHES; ci++) {
    *ta += best_a[ci];
    *tb += best_b[ci];
  }
  return 0;
}

/* ---- RK4's largest stable step ----------------------------------------------------------------
 * RK4 is accepted at a step h when the run ends with a finite state and both peaks agree with the
 * reference within `accept` (default 1e-6). On every MRA model the worse of the two errors jumps
 * by three to ten orders of magnitude across the stability boundary of the Bouc-Wen mode
 * (h |lambda| = 2.79 for RK4), within one or two 15 % increases of h (1-DoF integrated at
 * 35 km/h: 5e-9 at h = 3.06 us, 5e-5 at 3.52 us; the mode is then held bounded by its
 * nonlinearity, the error growing to 0.2 before the run overflows near 20 us). So on those
 * models the threshold only tells stable from unstable; on the base models, which are not
 * stiff, the step found is the one at which RK4 just meets 1e-6. The step is
 * bracketed by doubling or halving from 1 us, then bisected on log h to within 1 %. */
static double g_rk4_accept = 1e-6;

static int rk4_ok(const crash *c, double h) {
  outcome o;
  if (run_mrcrash(c, MRC_METHOD_RK4, MRC_FORMULATION_PLAIN, 0.0, h, &o) != MRC_OK) return 0;
  return rel_err(o.peak_x, c->ref_x) <= g_rk4_accept && rel_err(o.peak_a, c->ref_a) <= g_rk4_accept;
}

static double rk4_largest_stable_step(const crash *c) {
  double lo, hi, h = 1e-6;
  if (rk4_ok(c, h)) {
    lo = h;
    for (;;) {
      hi = 2.0 * lo;
      if (hi > g_t_end) return g_t_end;
      if (!rk4_ok(c, hi)) break;
      lo = hi;
    }
  } else {
    hi = h;
    for (;;) {
      lo = 0.5 * hi;
      if (lo < 1e-9) return 0.0;
      if (rk4_ok(c, lo)) break;
      hi = lo;
    }
  }
  while (hi / lo > 1.01) {
    const double mid = sqrt(lo * hi);
    if (rk4_ok(c, mid))
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

/* ---- driver -------------------------------------------------------------------------------------- */

static int usage(const char *prog) {
  fprintf(stderr,
          "usage: %s [--csv] [--repeat N] [--quick] [--only M1,M2,...] [--rk4-accept E] [--t-end S]\n"
          "  --csv         one CSV row per (method, model, speed, tolerance) on stdout; tables on stderr\n"
          "  --repeat N    at least N timed repeats per point (default 3; more while under 40 ms)\n"
          "  --quick       mrcrash RK45 and GSL rkf45 at 1e-4, 1e-6, 1e-8 only, one repeat for them\n"
          "  --only        run only the methods named (mrcrash_rk4, mrcrash_rk45, mrcrash_rk45_hyst, mrcrash_rodas, mrcrash_auto_hyst,\n"
          "                cvode_bdf, gsl_rkf45, gsl_msbdf), comma-separated\n"
          "  --rk4-accept  peak error that still counts as a stable RK4 step (default 1e-6)\n"
          "  --t-end S     horizon of every run, s (default 0.3); references and peaks at that horizon\n",
          prog);
  return 2;
}

/* Whether a method runs at tolerance index j: the slow explicit ones at whole decades only, and
 * with --quick at 1e-4, 1e-6 and 1e-8 only. */
static int g_quick = 0;
static int runs_at(int m, int j) {
  if (m != M_RK45 && m != M_RKF45) return 1;
  if (g_quick) return j == 0 || j == 4 || j == 8;
  return j % 2 == 0;
}

int main(int argc, char **argv) {
  static crash crashes[N_CRASHES];
  static outcome res[M_COUNT][N_TOLS][N_CRASHES];
  static int have[M_COUNT][N_TOLS];
  int selected[M_COUNT];
  int i, m, j, ci;
  double wall0;
  double ref_dev = 0.0;
  for (m = 0; m < M_COUNT; m++) selected[m] = 1;
  for (i = 1; i < argc; i++) {
    if (i + 1 < argc && strcmp(argv[i], "--only") == 0) {
      const char *p = argv[++i];
      for (m = 0; m < M_COUNT; m++) selected[m] = 0;
      while (*p != '\0') {
        const size_t len = strcspn(p, ",");
        for (m = 0; m < M_COUNT; m++)
          if (strlen(method_name[m]) == len && strncmp(p, method_name[m], len) == 0) break;
        if (m == M_COUNT) return usage(argv[0]);
        selected[m] = 1;
        p += len + (p[len] == ',');
      }
    } else if (strcmp(argv[i], "--csv") == 0) {
      g_csv = 1;
    } else if (strcmp(argv[i], "--quick") == 0) {
      g_quick = 1;
    } else if (i + 1 < argc && strcmp(argv[i], "--repeat") == 0) {
      g_min_rep = atoi(argv[++i]);
      if (g_min_rep < 1) return usage(argv[0]);
    } else if (i + 1 < argc && strcmp(argv[i], "--t-end") == 0) {
      g_t_end = atof(argv[++i]);
      if (!(g_t_end > 0.0 && g_t_end <= 100.0)) return usage(argv[0]);
    } else if (i + 1 < argc && strcmp(argv[i], "--rk4-accept") == 0) {
      g_rk4_accept = atof(argv[++i]);
      if (!(g_rk4_accept > 0.0)) return usage(argv[0]);
    } else {
      return usage(argv[0]);
    }
  }
  gsl_set_error_handler_off(); /* GSL reports by status, never aborts the benchmark */
  wall0 = cpu_now();

  /* Networks and the reference. */
  for (ci = 0; ci < N_CRASHES; ci++) {
    crash *c = &crashes[ci];
    mrc_model_options mo;
    outcome ref, chk;
    int rc;
    c->model = ci / N_SPEEDS;
    c->kmh = speeds_kmh[ci % N_SPEEDS];
    mrc_model_options_init(&mo, sizeof mo);
    mo.speed = c->kmh / 3.6;
    mo.voltage = 2.25;
    rc = mrc_model_build(c->model, &mo, NULL, &c->net);
    if (rc == MRC_OK) rc = mrc_model_role_id(c->model, MRC_ROLE_OCCUPANT, &c->occ);
    if (rc == MRC_OK) rc = mrc_net_state_size(c->net, &c->n);
    if (rc == MRC_OK) rc = mrc_net_state_index(c->net, MRC_VAR_NODE_X, c->occ, &c->ix);
    if (rc == MRC_OK) rc = mrc_net_state_index(c->net, MRC_VAR_NODE_V, c->occ, &c->iv);
    if (rc != MRC_OK) {
      fprintf(stderr, "%s: %s\n", mrc_model_name(c->model), mrc_strerror(rc));
      return 1;
    }
    rc = run_mrcrash(c, MRC_METHOD_RK45_HYST, MRC_FORMULATION_HYSTERESIS, REF_RTOL, 0.0, &ref);
    if (rc == MRC_OK) rc = run_mrcrash(c, MRC_METHOD_RK45, MRC_FORMULATION_PLAIN, REF_RTOL, 0.0, &chk);
    if (rc != MRC_OK) {
      fprintf(stderr, "reference %s %g km/h: %s\n", mrc_model_name(c->model), c->kmh, mrc_net_errmsg(c->net));
      return 1;
    }
    c->ref_x = ref.peak_x;
    c->ref_a = ref.peak_a;
    ref_dev = fmax(ref_dev, fmax(rel_err(chk.peak_x, c->ref_x), rel_err(chk.peak_a, c->ref_a)));
  }

  /* Every method at every tolerance. */
  if (g_csv)
    printf("method,model,velocity_kmh,rtol,err_displacement,err_deceleration,steps,rhs_calls,us_per_crash\n");
  for (m = 0; m < M_COUNT; m++) {
    if (!selected[m]) continue;
    for (j = 0; j < N_TOLS; j++) {
      const double rtol = tolerances[j];
      const int reps = (g_quick && (m == M_RK45 || m == M_RKF45)) ? 1 : g_min_rep;
      if (m == M_RK4 && j > 0) break; /* one fixed step per crash */
      if (!runs_at(m, j)) continue;
      for (ci = 0; ci < N_CRASHES; ci++) {
        crash *c = &crashes[ci];
        outcome *o = &res[m][j][ci];
        if (m == M_RK4) c->rk4_h = rk4_largest_stable_step(c);
        if ((m == M_RK4 && c->rk4_h == 0.0) || measure(c, m, rtol, reps, o) != 0) {
          memset(o, 0, sizeof *o);
          o->ok = 0;
        }
        if (g_csv) {
          printf("%s,%s,%g,%g,", method_name[m], mrc_model_name(c->model), c->kmh, m == M_RK4 ? 0.0 : rtol);
          if (o->ok)
            printf("%.3e,%.3e,%lld,%lld,%.2f\n", rel_err(o->peak_x, c->ref_x), rel_err(o->peak_a, c->ref_a),
                   (long long)o->steps, (long long)o->rhs, o->seconds * 1e6);
          else
            printf("nan,nan,0,0,nan\n");
          fflush(stdout);
        }
      }
      have[m][j] = 1;
    }
  }

  /* The work-precision table: per method and tolerance, over the 32 crashes. */
  say("\nWork-precision over the %d crashes (8 models x 35/45/65/85 km/h, 2.25 V, t_end %.2f s);\n", N_CRASHES,
      g_t_end);
  say("errors: max over crashes of |peak - reference| / reference, occupant node; reference RK45_HYST at\n");
  say("rtol %.0e (plain RK45 at rtol %.0e agrees within %.1e on every peak); atol = %.0e * rtol.\n", REF_RTOL,
      REF_RTOL, ref_dev, ATOL_RATIO);
  say("time: per crash, minimum over repeats (monotonic clock), mean over crashes; RHS: the solver's own calls.\n\n");
  say("%-18s %-8s %-10s %-10s %10s %10s %12s %10s\n", "method", "rtol", "err_crush", "err_decel", "steps",
      "rhs_calls", "us_per_crash", "total_ms");
  for (m = 0; m < M_COUNT; m++) {
    for (j = 0; j < N_TOLS; j++) {
      double ex = 0.0, ea = 0.0, us = 0.0, st = 0.0, calls = 0.0;
      int fails = 0;
      if (!have[m][j]) continue;
      for (ci = 0; ci < N_CRASHES; ci++) {
        const outcome *o = &res[m][j][ci];
        if (!o->ok) {
          fails++;
          continue;
        }
        ex = fmax(ex, rel_err(o->peak_x, crashes[ci].ref_x));
        ea = fmax(ea, rel_err(o->peak_a, crashes[ci].ref_a));
        us += o->seconds * 1e6;
        st += (double)o->steps;
        calls += (double)o->rhs;
      }
      if (m == M_RK4)
        say("%-18s %-8s", method_name[m], "h_max");
      else
        say("%-18s %-8.0e", method_name[m], tolerances[j]);
      if (fails == N_CRASHES) {
        say(" failed on every crash\n");
        continue;
      }
      say(" %-10.2e %-10.2e %10.0f %10.0f %12.1f %10.2f", ex, ea, st / (N_CRASHES - fails),
          calls / (N_CRASHES - fails), us / (N_CRASHES - fails), us * 1e-3);
      if (fails) say("  (%d crashes failed)", fails);
      say("\n");
    }
  }
  if (selected[M_RK4]) {
    double hmin = HUGE_VAL, hmax = 0.0, hmin_mra = HUGE_VAL, hmax_mra = 0.0;
    for (ci = 0; ci < N_CRASHES; ci++) {
      const int base = crashes[ci].model == MRC_MODEL_1DOF_BASE || crashes[ci].model == MRC_MODEL_2DOF_BASE;
      hmin = fmin(hmin, crashes[ci].rk4_h);
      hmax = fmax(hmax, crashes[ci].rk4_h);
      if (!base) {
        hmin_mra = fmin(hmin_mra, crashes[ci].rk4_h);
        hmax_mra = fmax(hmax_mra, crashes[ci].rk4_h);
      }
    }
    say("\nRK4 largest stable step (peaks within %.0e): %.3g..%.3g s on the MRA models, %.3g..%.3g s overall.\n",
        g_rk4_accept, hmin_mra, hmax_mra, hmin, hmax);
  }

  /* The targets: for each method the cheapest tolerance at which both peaks of all 32
   * crashes are within TARGET_ERR of the reference, and the total time of the 32 crashes there. */
  {
    double total[M_COUNT];
    int at[M_COUNT], best_mrc = -1;
    say("\nAt <= %.0e relative error on both peaks of every crash (cheapest qualifying tolerance):\n", TARGET_ERR);
    for (m = 0; m < M_COUNT; m++) {
      total[m] = HUGE_VAL;
      at[m] = -1;
      if (!selected[m]) continue;
      for (j = 0; j < N_TOLS; j++) {
        double sum = 0.0, worst = 0.0;
        if (!have[m][j]) continue;
        for (ci = 0; ci < N_CRASHES; ci++) {
          const outcome *o = &res[m][j][ci];
          if (!o->ok) {
            worst = HUGE_VAL;
            break;
          }
          worst = fmax(worst, fmax(rel_err(o->peak_x, crashes[ci].ref_x), rel_err(o->peak_a, crashes[ci].ref_a)));
          sum += o->seconds;
        }
        if (worst <= TARGET_ERR && sum < total[m]) {
          total[m] = sum;
          at[m] = j;
        }
      }
      if (at[m] < 0)
        say("  %-18s does not reach it at any tolerance run\n", method_name[m]);
      else if (m == M_RK4)
        say("  %-18s at its largest stable step: %9.3f ms for the 32 crashes\n", method_name[m], total[m] * 1e3);
      else
        say("  %-18s at rtol %.0e: %9.3f ms for the 32 crashes\n", method_name[m], tolerances[at[m]],
            total[m] * 1e3);
      if (method_is_mrcrash(m) && at[m] >= 0 && (best_mrc < 0 || total[m] < total[best_mrc])) best_mrc = m;
    }
    if (best_mrc < 0) {
      say("no mrcrash method reaches %.0e: no ratios\n", TARGET_ERR);
    } else {
      /* the targets printed are those set for the default horizon; at another one the ratios alone */
      const int dflt = g_t_end == T_END_DEFAULT;
      say("\nBest mrcrash method: %s\n", method_name[best_mrc]);
      if (at[M_CVODE] >= 0) {
        double tm, tc;
        say("  vs CVODE BDF:    %8.1fx faster%s\n", total[M_CVODE] / total[best_mrc], dflt ? " (target >= 20x)" : "");
        if (interleaved_totals(crashes, best_mrc, tolerances[at[best_mrc]], M_CVODE, tolerances[at[M_CVODE]], &tm,
                               &tc) == 0)
          say("    interleaved, crash by crash (%d rounds): %.3f ms against %.3f ms, %.1fx\n", INTERLEAVE_ROUNDS,
              tm * 1e3, tc * 1e3, tc / tm);
      } else if (selected[M_CVODE])
        say("  vs CVODE BDF:    CVODE does not reach the accuracy at any tolerance run\n");
      if (at[M_RK45] >= 0)
        say("  vs mrcrash RK45: %8.1fx faster%s\n", total[M_RK45] / total[best_mrc], dflt ? " (target >= 100x)" : "");
      else if (selected[M_RK45])
        say("  vs mrcrash RK45: RK45 does not reach the accuracy at any tolerance run\n");
      say("  all 32 crashes:  %8.3f ms%s\n", total[best_mrc] * 1e3, dflt ? " (target < 5 ms)" : "");
    }
  }
  say("\nbenchmark CPU time: %.1f s\n", cpu_now() - wall0);
  for (ci = 0; ci < N_CRASHES; ci++) mrc_net_free(crashes[ci].net);
  return 0;
}
