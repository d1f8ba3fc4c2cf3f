/* bench_batch.c -- the cost per case of a batch run against standalone runs of the same crashes:
 * the 2-DoF integrated-M1 model (mrc_model_build), a grid of 4 speeds (35, 45, 65, 85 km/h) x 4
 * voltages (0 to 2.25 V) x 4 damper sizes (c0a, c0b, alpha_a, alpha_b scaled by 0.5 to 2), run
 * for 0.3 s by RK45 with the hysteresis formulation at rtol 1e-6, two peaks located (occupant
 * deceleration, front crush), no series stored. The standalone loop sets the same parameters on
 * one network (no rebuild) and calls mrc_sim_run and mrc_result_free for each case; the batch
 * loop is one mrc_batch_run over the table. Prints the CPU time per case of both (best of a few
 * repetitions) and their ratio; target: batch / standalone <= 1.05. Also checks that both give
 * the same peaks bit for bit.
 * Built with SUNDIALS CVODE (bench_batch.cmake finds it as bench_solvers.cmake does), it also
 * runs every case by CVODE BDF (dense direct solver, difference-quotient Jacobian, the network's
 * right-hand side through mrc_net_rhs_callback, the peaks located on CVODE's own Nordsieck
 * interpolant), each at the cheapest tolerance of a half-decade ladder whose two peaks are within
 * 1e-6 (relative) of a reference (mrcrash RK45 with the hysteresis formulation at rtol 1e-12),
 * prints the batch's own largest error against the same reference and the ratio of CVODE's CPU
 * time per case to the batch's; target >= 50x. Without CVODE that part is skipped with a message.
 * Usage: bench_batch [repetitions] */
#define _POSIX_C_SOURCE 199309L

#include "mrcrash.h"
#include "common/bench_clock.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum { N_SPEED = 4, N_VOLT = 4, N_SIZE = 4, ROWS = N_SPEED * N_VOLT * N_SIZE, N_IN = 6, N_OUT = 2 };
static const int scaled[4] = {MRC_MRA_C0A, MRC_MRA_C0B, MRC_MRA_ALPHA_A, MRC_MRA_ALPHA_B};

static int fail(const char *what, int rc, const char *msg) {
  fprintf(stderr, "bench_batch: %s: %s (%s)\n", what, mrc_strerror(rc), msg);
  return 1;
}

/* The case table: speed (m/s), voltage (V), then the four scaled MRA parameters. */
static void table(double *in, const double *base) {
  const double kmh[N_SPEED] = {35.0, 45.0, 65.0, 85.0};
  size_t r = 0;
  int i, j, k, p;
  for (i = 0; i < N_SPEED; i++)
    for (j = 0; j < N_VOLT; j++)
      for (k = 0; k < N_SIZE; k++, r++) {
        const double size = 0.5 + 0.5 * (double)k;
        in[r * N_IN + 0] = kmh[i] / 3.6;
        in[r * N_IN + 1] = 2.25 * (double)j / (N_VOLT - 1);
        for (p = 0; p < 4; p++) in[r * N_IN + 2 + (size_t)p] = size * base[p];
      }
}

/* The parameters of a case set on the network, as the batch's input columns set them. */
static void apply_row(mrc_net *net, const double *row, int mra) {
  int i, n = 0, p;
  mrc_net_node_count(net, &n);
  for (i = 0; i < n; i++) {
    int kind = 0;
    double x0 = 0.0;
    mrc_net_node_kind(net, i, &kind);
    if (kind != MRC_NODE_MASS) continue;
    mrc_net_get_initial(net, i, &x0, NULL);
    mrc_net_set_initial(net, i, x0, row[0]);
  }
  mrc_net_set_voltage(net, mra, row[1]);
  for (p = 0; p < 4; p++) mrc_net_set_mra_param(net, mra, scaled[p], row[2 + p]);
}

/* The batch of the table: six input columns, the two peaks. */
static int make_batch(mrc_net *net, const mrc_sim_options *o, int mra, int front, int occupant, mrc_batch **out) {
  mrc_batch *b = NULL;
  int p, rc = mrc_batch_create(net, o, &b);
  if (rc != MRC_OK) return rc;
  mrc_batch_add_input(b, MRC_BATCH_IN_SPEED, 0, 0, NULL);
  mrc_batch_add_input(b, MRC_BATCH_IN_VOLTAGE, mra, 0, NULL);
  for (p = 0; p < 4; p++) mrc_batch_add_input(b, MRC_BATCH_IN_MRA_PARAM, mra, scaled[p], NULL);
  mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK, occupant, MRC_PEAK_NODE_MAX_ABS_A, NULL);
  mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK, front, MRC_PEAK_NODE_MAX_X, NULL);
  *out = b;
  return MRC_OK;
}

/* One case by hand: the parameters set on the network, mrc_sim_run, the two peaks. */
static int standalone(mrc_net *net, const mrc_sim_options *o, const double *row, int mra, int front, int occupant,
                      double *out) {
  mrc_result *r = NULL;
  int rc;
  apply_row(net, row, mra);
  rc = mrc_sim_run(net, o, &r);
  if (rc != MRC_OK) return rc;
  mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_A, occupant, &out[0], NULL);
  mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, front, &out[1], NULL);
  mrc_result_free(r);
  return MRC_OK;
}

/* ---- accuracy: a reference for every case --------------------------------------------------- */

/* The peaks of every case by RK45 with the hysteresis formulation at rtol REF_RTOL (atol 1e-3 of
 * it, as for the other solvers), the reference the batch and CVODE are measured against. */
#define REF_RTOL 1e-12
#define TARGET_ERR 1e-6

static int reference(mrc_net *net, const mrc_sim_options *base, const double *in, int mra, int front, int occupant,
                     double *ref) {
  mrc_sim_options o = *base;
  size_t r;
  o.ode.rtol = REF_RTOL;
  o.ode.atol = 1e-3 * REF_RTOL;
  for (r = 0; r < ROWS; r++) {
    const int rc = standalone(net, &o, in + r * N_IN, mra, front, occupant, ref + r * N_OUT);
    if (rc != MRC_OK) return rc;
  }
  return MRC_OK;
}

/* The larger relative error of the two peaks of a case. */
static double case_error(const double *got, const double *ref) {
  const double e0 = fabs(got[0] - ref[0]) / fabs(ref[0]), e1 = fabs(got[1] - ref[1]) / fabs(ref[1]);
  return e0 > e1 ? e0 : e1;
}

#ifdef MRC_HAVE_CVODE
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

/* ---- the peaks on CVODE's interpolant ---------------------------------------------------------
 * After every accepted step the two monitored values (occupant |a|, from one network evaluation,
 * and front x) are taken at the step end; a running maximum that stops rising is refined by
 * mrc_maximize over the two steps around it, on CVODE's Nordsieck polynomial of each step (the
 * Taylor coefficients CVodeGetDky gives at the step end), as the library refines its own peaks on
 * its continuous extension. The same method as bench_solvers', for two nodes. */
#define NORDSIECK_MAX 6 /* BDF orders up to 5 */

typedef struct cv_track {
  mrc_net *net;
  size_t n, ia, ix; /* state size; index of the occupant's v (its derivative is a), front's x */
  int cur, nsteps, q[2];
  double t0[2], t1[2], anchor[2];
  double *coef[2]; /* Taylor coefficients of the step, NORDSIECK_MAX x n each */
  double *ytmp, *ftmp;
  double best[2], best_t[2];
  int pending[2], k; /* k: the monitor mrc_maximize is refining */
} cv_track;

static double cv_value(cv_track *tr, int k, double t, const double *y) {
  if (k == 1) return y[tr->ix];
  if (mrc_net_rhs(tr->net, t, y, tr->ftmp) != MRC_OK) return -HUGE_VAL;
  return fabs(tr->ftmp[tr->ia]);
}

static int cv_at(double t, double *value, void *user) {
  cv_track *tr = (cv_track *)user;
  const int s = (tr->nsteps > 1 && t < tr->t0[tr->cur]) ? 1 - tr->cur : tr->cur;
  const double dt = t - tr->anchor[s], *c = tr->coef[s];
  size_t i;
  int j;
  for (i = 0; i < tr->n; i++) tr->ytmp[i] = c[(size_t)tr->q[s] * tr->n + i];
  for (j = tr->q[s] - 1; j >= 0; j--)
    for (i = 0; i < tr->n; i++) tr->ytmp[i] = tr->ytmp[i] * dt + c[(size_t)j * tr->n + i];
  *value = cv_value(tr, tr->k, t, tr->ytmp);
  return 0;
}

static void cv_settle(cv_track *tr, int k, int at_end) {
  const double lo = (!at_end && tr->nsteps >= 2) ? tr->t0[1 - tr->cur] : tr->t0[tr->cur];
  const double hi = tr->t1[tr->cur];
  double tx = tr->best_t[k], gx = tr->best[k];
  tr->k = k;
  if (hi > lo) (void)mrc_maximize(cv_at, tr, lo, hi, tr->best_t[k], 1e-9 * (hi - lo) + 1e-15 * fabs(hi), &tx, &gx);
  if (gx > tr->best[k]) {
    tr->best[k] = gx;
    tr->best_t[k] = tx;
  }
  tr->pending[k] = 0;
}

/* After the step [t0, t1] ending at y1, whose coefficients are in slot 1 - cur. */
static void cv_step(cv_track *tr, double t0, double t1, const double *y1) {
  int k;
  tr->cur = 1 - tr->cur;
  tr->t0[tr->cur] = t0;
  tr->t1[tr->cur] = t1;
  tr->nsteps++;
  for (k = 0; k < 2; k++) {
    const double g = cv_value(tr, k, t1, y1);
    if (g > tr->best[k]) {
      tr->best[k] = g;
      tr->best_t[k] = t1;
      tr->pending[k] = 1;
    } else if (tr->pending[k]) {
      cv_settle(tr, k, 0);
    }
  }
}

static int cv_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *net) {
  return mrc_net_rhs_callback(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), net);
}

/* One case by CVODE BDF at rtol (atol 1e-3 rtol) to t_end: the two peaks into out[2] and the CPU
 * time of the integration and peak location (set-up excluded) into *seconds. */
static int cvode_case(mrc_net *net, double t_end, double rtol, size_t ia, size_t ix, double *out, double *seconds) {
  SUNContext ctx = NULL;
  N_Vector y = NULL, dky = NULL;
  SUNMatrix A = NULL;
  SUNLinearSolver LS = NULL;
  void *mem = NULL;
  cv_track tr;
  size_t n = 0;
  double t = 0.0, tprev = 0.0, t0;
  int rc = -1, k;
  memset(&tr, 0, sizeof tr);
  mrc_net_state_size(net, &n);
  tr.net = net;
  tr.n = n;
  tr.ia = ia;
  tr.ix = ix;
  tr.coef[0] = (double *)calloc((2 * NORDSIECK_MAX + 2) * n, sizeof(double));
  if (tr.coef[0] == NULL) return -1;
  tr.coef[1] = tr.coef[0] + NORDSIECK_MAX * n;
  tr.ytmp = tr.coef[1] + NORDSIECK_MAX * n;
  tr.ftmp = tr.ytmp + n;
#if defined(SUNDIALS_VERSION_MAJOR) && SUNDIALS_VERSION_MAJOR >= 7
  if (SUNContext_Create(SUN_COMM_NULL, &ctx) != 0) goto done;
#else
  if (SUNContext_Create(NULL, &ctx) != 0) goto done;
#endif
  y = N_VNew_Serial((sunindextype)n, ctx);
  dky = N_VNew_Serial((sunindextype)n, ctx);
  if (y == NULL || dky == NULL) goto done;
  mrc_net_initial_state(net, N_VGetArrayPointer(y), n);
  mem = CVodeCreate(CV_BDF, ctx);
  if (mem == NULL || CVodeInit(mem, cv_rhs, 0.0, y) != CV_SUCCESS ||
      CVodeSStolerances(mem, rtol, 1e-3 * rtol) != CV_SUCCESS || CVodeSetUserData(mem, net) != CV_SUCCESS ||
      CVodeSetMaxNumSteps(mem, 10000000L) != CV_SUCCESS || CVodeSetStopTime(mem, t_end) != CV_SUCCESS)
    goto done;
  A = SUNDenseMatrix((sunindextype)n, (sunindextype)n, ctx);
  LS = SUNLinSol_Dense(y, A, ctx);
  if (A == NULL || LS == NULL || CVodeSetLinearSolver(mem, LS, A) != CV_SUCCESS) goto done;
  t0 = cpu_now();
  tr.cur = 1;
  for (k = 0; k < 2; k++) {
    tr.best[k] = cv_value(&tr, k, 0.0, N_VGetArrayPointer(y));
    tr.pending[k] = 1;
  }
  while (t < t_end) {
    sunrealtype tret = 0.0, tcur = 0.0, hlast = 0.0;
    const int s = 1 - tr.cur;
    int q = 0, j;
    double fact = 1.0;
    size_t i;
    if (CVode(mem, t_end, y, &tret, CV_ONE_STEP) < 0) goto done;
    CVodeGetCurrentTime(mem, &tcur);
    CVodeGetLastStep(mem, &hlast);
    CVodeGetLastOrder(mem, &q);
    if (q + 1 > NORDSIECK_MAX) goto done;
    tr.q[s] = q;
    for (j = 0; j <= q; j++) {
      const double *src;
      if (CVodeGetDky(mem, tcur, j, dky) != CV_SUCCESS) goto done;
      src = N_VGetArrayPointer(dky);
      if (j > 0) fact *= (double)j;
      for (i = 0; i < n; i++) tr.coef[s][(size_t)j * n + i] = src[i] / fact;
    }
    tr.anchor[s] = tcur;
    t = tret;
    cv_step(&tr, tprev > tcur - hlast ? tprev : tcur - hlast, t, N_VGetArrayPointer(y));
    tprev = t;
  }
  for (k = 0; k < 2; k++)
    if (tr.pending[k] && tr.nsteps > 0) cv_settle(&tr, k, 1);
  *seconds = cpu_now() - t0;
  out[0] = tr.best[0];
  out[1] = tr.best[1];
  rc = (isfinite(out[0]) && isfinite(out[1])) ? 0 : -1;
done:
  if (mem != NULL) CVodeFree(&mem);
  if (LS != NULL) SUNLinSolFree(LS);
  if (A != NULL) SUNMatDestroy(A);
  if (y != NULL) N_VDestroy(y);
  if (dky != NULL) N_VDestroy(dky);
  if (ctx != NULL) SUNContext_Free(&ctx);
  free(tr.coef[0]);
  return rc;
}

/* The batch at the loosest tolerance of a ladder (one for the whole batch, as a study runs) whose
 * every case meets TARGET_ERR on both peaks: its rtol into *rtol, CPU time per case (best of reps)
 * into *per_case. */
static int batch_cheapest(mrc_net *net, const mrc_sim_options *base, const double *in, const double *ref, int mra,
                          int front, int occupant, int reps, double *rtol, double *per_case, double *err) {
  static const double ladder[] = {1e-4, 3e-5, 1e-5, 3e-6, 1e-6};
  static double out[ROWS * N_OUT];
  static int status[ROWS];
  size_t i, r, failed = 0;
  for (i = 0; i < sizeof ladder / sizeof ladder[0]; i++) {
    mrc_sim_options o = *base;
    mrc_batch *b = NULL;
    double worst = 0.0, best = 1e30;
    int rep, rc;
    o.ode.rtol = ladder[i];
    o.ode.atol = 1e-3 * ladder[i];
    if ((rc = make_batch(net, &o, mra, front, occupant, &b)) != MRC_OK) return rc;
    for (rep = 0; rep < reps; rep++) {
      const double t0 = cpu_now();
      rc = mrc_batch_run(b, ROWS, in, N_IN, out, N_OUT, status, &failed);
      if (cpu_now() - t0 < best) best = cpu_now() - t0;
      if (rc != MRC_OK || failed != 0) break;
    }
    mrc_batch_free(b);
    if (rep < reps) continue;
    for (r = 0; r < ROWS; r++)
      if (case_error(out + r * N_OUT, ref + r * N_OUT) > worst) worst = case_error(out + r * N_OUT, ref + r * N_OUT);
    if (worst <= TARGET_ERR) {
      *rtol = ladder[i];
      *per_case = best / ROWS;
      *err = worst;
      return MRC_OK;
    }
  }
  return MRC_ERR_VALUE;
}

/* Every case by CVODE at the cheapest tolerance of the ladder meeting TARGET_ERR on both peaks
 * (best CPU time of `reps` runs at each tolerance); prints the ratio to the batch's time per case. */
static int compare_cvode(mrc_net *net, const mrc_sim_options *o, const double *in, const double *ref, int mra,
                         int front, int occupant, double batch_per_case, int reps) {
  static const double ladder[] = {1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 3e-9, 1e-9, 3e-10, 1e-10};
  const size_t n_tol = sizeof ladder / sizeof ladder[0];
  size_t ia = 0, ix = 0, r, i, unmet = 0;
  double total = 0.0, worst_err = 0.0, loosest = 0.0, tightest = 1.0;
  mrc_net_state_index(net, MRC_VAR_NODE_V, occupant, &ia);
  mrc_net_state_index(net, MRC_VAR_NODE_X, front, &ix);
  for (r = 0; r < ROWS; r++) {
    double best = -1.0, err_best = 0.0, tol_best = 0.0;
    apply_row(net, in + r * N_IN, mra);
    for (i = 0; i < n_tol; i++) {
      double pk[2] = {NAN, NAN}, sec = 1e30, s = 0.0;
      int rep;
      for (rep = 0; rep < reps; rep++) {
        if (cvode_case(net, o->t_end, ladder[i], ia, ix, pk, &s) != 0) break;
        if (s < sec) sec = s;
      }
      if (rep < reps || case_error(pk, ref + r * N_OUT) > TARGET_ERR) continue;
      if (best < 0.0 || sec < best) {
        best = sec;
        err_best = case_error(pk, ref + r * N_OUT);
        tol_best = ladder[i];
      }
    }
    if (best < 0.0) {
      unmet++;
      continue;
    }
    total += best;
    if (err_best > worst_err) worst_err = err_best;
    if (tol_best > loosest) loosest = tol_best;
    if (tol_best < tightest) tightest = tol_best;
  }
  if (unmet > 0) {
    printf("CVODE BDF: %zu of %d cases meet %.0e on both peaks at no tolerance down to 1e-10\n", unmet, ROWS,
           TARGET_ERR);
    return 1;
  }
  printf("CVODE BDF (dense, DQ Jacobian) at each case's cheapest rtol meeting %.0e on both peaks (rtol %.0e to "
         "%.0e, largest error %.2e): %8.2f us per case\n",
         TARGET_ERR, loosest, tightest, worst_err, 1e6 * total / ROWS);
  printf("ratio CVODE/batch      : %8.1fx faster by the batch at rtol 1e-6 (target >= 50x)\n",
         total / ROWS / batch_per_case);
  {
    double rtol = 0.0, per_case = 0.0, err = 0.0;
    if (batch_cheapest(net, o, in, ref, mra, front, occupant, reps, &rtol, &per_case, &err) == MRC_OK)
      printf("batch at its cheapest rtol meeting %.0e (rtol %.0e, largest error %.2e): %8.2f us per case, "
             "%.1fx faster than CVODE (target >= 50x)\n",
             TARGET_ERR, rtol, err, 1e6 * per_case, total / ROWS / per_case);
  }
  return 0;
}
#endif

int main(int argc, char **argv) {
  const int reps = argc > 1 ? atoi(argv[1]) : 5;
  const int model = MRC_MODEL_2DOF_INTEGRATED_M1;
  static double in[ROWS * N_IN], out_b[ROWS * N_OUT], out_s[ROWS * N_OUT], ref[ROWS * N_OUT];
  static int status[ROWS];
  double base[4], best_b = 1e30, best_s = 1e30;
  mrc_sim_options o;
  mrc_net *net = NULL;
  mrc_batch *b = NULL;
  int mra, front, occupant, rep, p, rc, status_cv = 0;
  size_t r, failed = 0;
  double worst = 0.0;
  if (argc > 2 || reps < 1) {
    fprintf(stderr, "usage: %s [repetitions]  (a whole number >= 1, default 5)\n", argv[0]);
    return 2;
  }
  mrc_sim_options_init(&o, sizeof o);
  o.formulation = MRC_FORMULATION_HYSTERESIS;
  o.t_end = 0.3;
  o.sample_dt = 0.0;
  o.peaks = ((int64_t)1 << MRC_PEAK_NODE_MAX_ABS_A) | ((int64_t)1 << MRC_PEAK_NODE_MAX_X);
  rc = mrc_model_build(model, NULL, NULL, &net);
  if (rc != MRC_OK) return fail("model", rc, "");
  mrc_model_role_id(model, MRC_ROLE_MRA, &mra);
  mrc_model_role_id(model, MRC_ROLE_FRONT, &front);
  mrc_model_role_id(model, MRC_ROLE_OCCUPANT, &occupant);
  for (p = 0; p < 4; p++) mrc_net_get_mra_param(net, mra, scaled[p], &base[p]);
  table(in, base);
  rc = make_batch(net, &o, mra, front, occupant, &b);
  if (rc != MRC_OK) return fail("batch", rc, mrc_net_errmsg(net));
  for (rep = 0; rep < reps; rep++) {
    /* alternate the two so that a change of machine load hits both alike */
    double t0 = cpu_now(), t;
    rc = mrc_batch_run(b, ROWS, in, N_IN, out_b, N_OUT, status, &failed);
    t = cpu_now() - t0;
    if (rc != MRC_OK || failed != 0) return fail("batch run", rc != MRC_OK ? rc : status[0], mrc_batch_errmsg(b));
    if (t < best_b) best_b = t;
    t0 = cpu_now();
    for (r = 0; r < ROWS; r++) {
      rc = standalone(net, &o, in + r * N_IN, mra, front, occupant, out_s + r * N_OUT);
      if (rc != MRC_OK) return fail("standalone run", rc, mrc_net_errmsg(net));
    }
    t = cpu_now() - t0;
    if (t < best_s) best_s = t;
  }
  if (memcmp(out_b, out_s, sizeof out_b) != 0) {
    fprintf(stderr, "bench_batch: the batch and the standalone runs differ\n");
    return 1;
  }
  printf("2-DoF integrated-M1, %d cases (4 speeds x 4 voltages x 4 sizes), RK45 + hysteresis, rtol 1e-6, 2 peaks\n",
         ROWS);
  printf("standalone mrc_sim_run : %8.2f us per case\n", 1e6 * best_s / ROWS);
  printf("mrc_batch_run          : %8.2f us per case\n", 1e6 * best_b / ROWS);
  printf("ratio batch/standalone : %8.3f (target <= 1.05); outputs identical bit for bit\n", best_b / best_s);
  rc = reference(net, &o, in, mra, front, occupant, ref);
  if (rc != MRC_OK) return fail("reference run", rc, mrc_net_errmsg(net));
  for (r = 0; r < ROWS; r++)
    if (case_error(out_b + r * N_OUT, ref + r * N_OUT) > worst) worst = case_error(out_b + r * N_OUT, ref + r * N_OUT);
  printf("batch accuracy         : largest relative error of the two peaks %.2e (reference: RK45 + hysteresis "
         "at rtol %.0e)\n",
         worst, REF_RTOL);
#ifdef MRC_HAVE_CVODE
  status_cv = compare_cvode(net, &o, in, ref, mra, front, occupant, best_b / ROWS, reps < 3 ? reps : 3);
#else
  printf("CVODE comparison skipped: built without SUNDIALS CVODE (libsundials-dev)\n");
#endif
  mrc_batch_free(b);
  mrc_net_free(net);
  return status_cv;
}
