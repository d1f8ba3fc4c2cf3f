/* ode_core_impl.h -- the layout of the integrator object and the pieces every method's step
 * shares, for the two files that implement mrc_ode: ode.c (options, lifetime, the explicit
 * methods, the common adaptive step loop with its step-size control and failure reporting, dense
 * output, queries) and rodas.c (the Rosenbrock method: its stages, Jacobian and linear algebra).
 * A method's attempt of one step computes into scratch arrays and reports an outcome and an error
 * norm; the shared loop decides acceptance, the next step size and the failure status, so every
 * adaptive method behaves the same way on rejection, non-finite values, callbacks and limits.
 * Nothing here is part of the public interface. */
#ifndef MRC_ODE_CORE_IMPL_H
#define MRC_ODE_CORE_IMPL_H

#include "internal.h"

#include <float.h>
#include <stddef.h>

/* Stage arrays per set. RK4 keeps k1..k4 and the end derivative; Dormand-Prince k1..k7 (k7 is the
 * derivative at the end of the step, the next step's k1); RODAS f(t, y), U1..U6 and f at the end. */
#define MRC__RK4_STAGES 5
#define MRC__DP_STAGES 7
#define MRC__RODAS_STAGES 8
#define MRC__MAX_STAGES 8

/* Steps below this fraction of |t| cannot advance the time meaningfully in double precision. */
#define MRC__ROUNDOFF_STEP 1e-14

/* Why the last attempt did not succeed, kept for the failure message. */
enum mrc__ode_why {
  WHY_NONE = 0,
  WHY_ERROR_TEST,
  WHY_RHS_REJECT,
  WHY_RHS_ABORT,
  WHY_DYDT,
  WHY_STATE,
  WHY_JAC_REJECT,  /* the Jacobian callback returned > 0 */
  WHY_JAC_ABORT,   /* the Jacobian callback returned < 0 */
  WHY_JAC_VALUE,   /* the Jacobian (callback or differences) has a non-finite entry */
  WHY_SINGULAR     /* the stage matrix of the Rosenbrock method is singular */
};

/* Outcome of one right-hand side evaluation or one step attempt. */
enum mrc__ode_outcome { OUT_OK = 0, OUT_REJECT, OUT_ABORT, OUT_NONFINITE, OUT_SINGULAR };

struct mrc_ode {
  mrc_allocator alloc;
  size_t n;
  mrc_ode_options opt; /* validated copy, size = sizeof */
  double hmax;         /* effective upper step limit: +inf when opt.hmax is 0 */
  double hmin;         /* the user's step floor (opt.hmin, or the one given by mrc__ode_restart) */
  int stages;          /* arrays per stage set */
  int kend;            /* index of the end-of-step derivative in a stage set */
  int adaptive;        /* error-controlled method (RK45, RODAS) */
  int order;           /* order of the propagated solution (the starting-step estimate) */
  double ctrl_alpha;   /* PI exponent of the current error: 1/(q+1) - 0.75 beta, q the order of
                          the error estimate */

  mrc_rhs_fn f;
  void *user;
  mrc_jac_fn jac; /* RODAS: user Jacobian, or NULL for finite differences */
  void *jac_user;
  int ready;    /* mrc_ode_init succeeded */
  int has_step; /* a step was accepted since init: dense output is defined */
  int jac_valid; /* RODAS: jac_m and dfdt hold the Jacobian at the current (t, y) */

  double t;        /* current time */
  double t_prev;   /* start of the last accepted step */
  double h_last;   /* size of the last accepted step, as used in its stages */
  double h;        /* next step: the controller's proposal (adaptive) or the fixed step (RK4) */
  double log_err_prev; /* PI memory: log of the last accepted error norm, >= log(CTRL_ERR_FLOOR) */
  int rejected;        /* a rejection happened since the last acceptance: do not grow h */
  double grid_t0;      /* RK4: full steps land on grid_t0 + k*h, free of accumulated round-off */
  int64_t grid_k;

  int64_t stat[MRC_STAT_COUNT];

  /* why the last attempt failed */
  int why;
  int why_rc;
  size_t why_index;
  double why_t;
  double why_err;

  double *y;       /* state at t */
  double *y_prev;  /* state at t_prev */
  double *y_new;   /* scratch: end state of the step being attempted */
  double *y_stage; /* scratch: stage argument */
  double *k[2][MRC__MAX_STAGES]; /* k[cur]: stages of the last accepted step; k[cur ^ 1]: scratch */
  int cur;
  /* RODAS only (NULL otherwise) */
  double *jac_m; /* n x n row-major df/dy at (t, y) */
  double *dfdt;  /* n, df/dt at (t, y) */
  double *lu;    /* n x n LU factors of the stage matrix, row-major, rows permuted */
  double *colscale; /* n, magnitudes that make up each column of the stage matrix */
  size_t *piv;   /* n, row permutation of the factors */
  char err[MRC_ERRMSG_CAP];
};

/* Index of the first non-finite entry, or n. The screening pass has no early exit, so that it
 * compiles to a branch-free (vectorisable) loop; the index is looked for only after a hit. */
static inline size_t mrc__ode_first_nonfinite(const double *x, size_t n) {
  size_t i;
  int bad = 0;
  for (i = 0; i < n; ++i) bad |= !(fabs(x[i]) <= DBL_MAX);
  if (!bad) return n;
  for (i = 0; i < n; ++i)
    if (!isfinite(x[i])) break;
  return i;
}

/* One counted evaluation; a non-finite output is caught here, where its component is known. */
static inline int mrc__ode_eval(mrc_ode *ode, double t, const double *y, double *dydt) {
  size_t i;
  int rc;
  ode->stat[MRC_STAT_RHS_CALLS]++;
  rc = ode->f(t, y, dydt, ode->user);
  if (rc != 0) {
    ode->why = rc > 0 ? WHY_RHS_REJECT : WHY_RHS_ABORT;
    ode->why_rc = rc;
    ode->why_t = t;
    return rc > 0 ? OUT_REJECT : OUT_ABORT;
  }
  i = mrc__ode_first_nonfinite(dydt, ode->n);
  if (i < ode->n) {
    ode->why = WHY_DYDT;
    ode->why_index = i;
    ode->why_t = t;
    return OUT_NONFINITE;
  }
  return OUT_OK;
}

/* Screens a computed end state. */
static inline int mrc__ode_check_state(mrc_ode *ode, const double *y, double t) {
  const size_t i = mrc__ode_first_nonfinite(y, ode->n);
  if (i < ode->n) {
    ode->why = WHY_STATE;
    ode->why_index = i;
    ode->why_t = t;
    return OUT_NONFINITE;
  }
  return OUT_OK;
}

/* The RMS norm of the error test, err = sqrt((1/n) sum (e_i/sc_i)^2) with
 * sc_i = atol + rtol*max(|y_i|, |y_new,i|). A component with sc_i = 0 (atol = 0 and 0 at both
 * ends) contributes 0 if its error is 0 and rejects the step otherwise. */
static inline double mrc__ode_error_norm(const mrc_ode *ode, const double *y, const double *yn, const double *e) {
  const double rtol = ode->opt.rtol, atol = ode->opt.atol;
  double sum = 0.0;
  size_t i;
  for (i = 0; i < ode->n; ++i) {
    const double ay = fabs(y[i]), an = fabs(yn[i]);
    const double sc = atol + rtol * (ay > an ? ay : an);
    const double q = sc > 0.0 ? e[i] / sc : (e[i] == 0.0 ? 0.0 : HUGE_VAL);
    sum += q * q;
  }
  return sqrt(sum / (double)ode->n);
}

/* ---- RODAS (rodas.c) ----------------------------------------------------------------------- */
/* Doubles of the Rosenbrock work arrays beyond the stage sets, for an n-component system: the
 * Jacobian, the LU factors, df/dt and the column scales (ode.c places the n pivots after them). */
size_t mrc__rodas_work_doubles(size_t n);
/* One attempt of size h from (t, y) to t_new into the scratch stage set, with the error norm in
 * *errnorm when the outcome is OUT_OK; when the step passes the error test, the derivative at the
 * new state is evaluated too (and its failure is the attempt's outcome). */
int mrc__rodas_attempt(mrc_ode *ode, double h, double t_new, double *errnorm);
/* The continuous extension's r3, r4 (r5 = 0) of component i of the last accepted step, in the
 * nested form of ode.c's dense output. */
void mrc__rodas_dense_coefs(const mrc_ode *ode, size_t i, double *r3, double *r4);

#endif /* MRC_ODE_CORE_IMPL_H */
