/* ode_core_impl.h -- the layout of the integrator object, the private method table and the pieces
 * every stepper shares, for the files that implement mrc_ode: ode.c (options, lifetime, the step
 * loop with its step-size control, limits, statistics and failure reporting, dense output,
 * queries) and one file per stepper behind the table (rk4.c, dopri5.c, rodas.c, in the manner of
 * GSL's ode-initval2). A stepper's attempt of one step computes into scratch arrays and reports
 * an outcome and an error norm; the loop decides acceptance, the next step size and the failure
 * status from the table's properties alone, so every method behaves the same way on rejection,
 * non-finite values, callbacks and limits, and a new method is one new file and one table entry.
 * Nothing here is part of the public interface. */
#ifndef MRC_ODE_CORE_IMPL_H
#define MRC_ODE_CORE_IMPL_H

#include "internal.h"

#include <float.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* Largest number of stage arrays of any method (RODAS: f(t, y), U1..U6, f at the end). */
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

typedef struct mrc__ode_method mrc__ode_method;

/* One stepper. The loop in ode.c reads only these entries; the stepper reads and writes the
 * integrator's arrays as described at struct mrc_ode. Stage set conventions: stage 0 is f at the
 * start of the step (the loop copies the last accepted step's end derivative there), stage
 * `stages - 1` is f at its end (the current derivative of mrc__ode_current_deriv). */
struct mrc__ode_method {
  const char *name;   /* in messages: "RK4", "RK45", "RODAS" */
  int id;             /* the mrc_method it implements */
  int order;          /* order p of the propagated solution (Hairer's starting step) */
  int error_order;    /* order q of the embedded error estimate; 0 = a fixed-step method without
                         one, whose steps lie on a grid and are never retried smaller */
  size_t stages;      /* arrays of n doubles per stage set (two sets alternate) */
  size_t dense_blocks; /* coefficient blocks of n doubles in a saved step (4 or 5, see ode.c) */
  /* Work beyond the state and stage arrays for n components: doubles, then size_t indices (the
   * loop places them in that order, indices last). Returns 0 if the sizes overflow; NULL = none. */
  int (*work_size)(size_t n, size_t *doubles, size_t *indices);
  void (*place)(mrc_ode *ode, double *work, size_t *indices); /* NULL = no work arrays */
  void (*start)(mrc_ode *ode);    /* a run starts (mrc_ode_init); NULL = nothing to do */
  /* One attempt of size h from (t, y) to t_new into the scratch stage set and y_new. Returns an
   * mrc__ode_outcome; on OUT_OK *errnorm is the scaled error norm (fixed step: 0), and when it is
   * <= 1 the end derivative has been evaluated into stage `stages - 1` too. Records the cause of
   * any failure (why, why_t, ...). */
  int (*attempt)(mrc_ode *ode, double h, double t_new, double *errnorm);
  void (*accepted)(mrc_ode *ode); /* after the loop committed a step; NULL = nothing to do */
  /* r[2 .. dense_blocks-1] of component i of the last accepted step (r[0], r[1] are set: y_prev
   * and y - y_prev), in the nested form of ode.c's dense output */
  void (*dense_coefs)(const mrc_ode *ode, size_t i, double *r);
  /* The real stability boundary of the step the method would take next: a step with h*|lambda|
   * beyond it on a real eigenvalue -lambda < 0 amplifies that mode. 0 for a method without one (an
   * L-stable method, or AUTO in its stiff mode); NULL: always 0. */
  double (*stability)(const mrc_ode *ode);
};

/* The steppers (rk4.c, dopri5.c, rodas.c). */
extern const mrc__ode_method mrc__rk4_method;
extern const mrc__ode_method mrc__dopri5_method;
extern const mrc__ode_method mrc__rodas_method;
extern const mrc__ode_method mrc__auto_method; /* auto.c: switches between the two above */
double mrc__dopri5_stability(const mrc_ode *ode); /* dopri5.c: its real stability boundary */

struct mrc_ode {
  mrc_allocator alloc;
  size_t n;
  const mrc__ode_method *method; /* the stepper of opt.method */
  mrc_ode_options opt; /* validated copy, size = sizeof */
  double hmax;         /* effective upper step limit: +inf when opt.hmax is 0 */
  double hmin;         /* the user's step floor (opt.hmin, or the one given by mrc__ode_restart) */
  int kend;            /* index of the end-of-step derivative in a stage set: stages - 1 */
  int adaptive;        /* the method has an error estimate (error_order > 0) */
  double ctrl_alpha;   /* PI exponent of the current error: 1/(q+1) - 0.75 beta, q the order of
                          the error estimate */

  mrc_rhs_fn f;
  void *user;
  mrc_jac_fn jac; /* RODAS: user Jacobian, or NULL for finite differences */
  void *jac_user;
  int ready;    /* mrc_ode_init succeeded */
  int has_step; /* a step was accepted since init: dense output is defined */
  int busy;     /* inside init or a step, i.e. possibly inside one of its own callbacks: calls
                   that would change the object are refused (MRC_ERR_STATE) */
  int jac_valid; /* RODAS: jac_m and dfdt hold the Jacobian at the current (t, y) */

  double t;        /* current time */
  double t_prev;   /* start of the last accepted step */
  double h_last;   /* size of the last accepted step, as used in its stages */
  double h;        /* next step: the controller's proposal (adaptive) or the fixed step (RK4) */
  double log_err_prev; /* PI memory: log of the last accepted error norm, >= log(CTRL_ERR_FLOOR) */
  int rejected;        /* a rejection happened since the last acceptance: do not grow h */
  double grid_t0;      /* fixed step: full steps land on grid_t0 + k*h, free of accumulated round-off */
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
  /* RODAS only (NULL otherwise), placed by its table entry */
  double *jac_m; /* n x n row-major df/dy at (t, y) */
  double *dfdt;  /* n, df/dt at (t, y) */
  double *lu;    /* n x n LU factors of the stage matrix, row-major, rows permuted */
  double *colscale; /* n, magnitudes that make up each column of the stage matrix */
  size_t *piv;   /* n, row permutation of the factors */
  /* The components some derivative depends on first (nd of them), then the outputs no derivative
   * depends on (mrc__ode_set_outputs; nd = n and the identity by default): RODAS factors the
   * stage matrix on the first ones alone and solves for the outputs by substitution. */
  size_t nd, *order;
  double *bd; /* n: a stage vector gathered onto the first nd components */
  char err[MRC_ERRMSG_CAP];
  /* Components of the error norm (mrc__ode_set_error_mask): err_w[i] = 1 for a component whose
   * error the steps control, 0 for an output carried along (a quadrature, a closed form). The
   * norm's mean runs over the err_count controlled components. err_masked = 0: every component,
   * the public behaviour, evaluated without reading err_w. */
  double *err_w; /* n */
  double err_count;
  int err_masked;
  /* AUTO only (auto.c): which method takes the next attempt and which took the last accepted
   * step (its dense output), the counters of the switching tests, the explicit method's latest
   * h*|lambda|, the controller exponents of the two methods and the span of the last accepted
   * step (a restart inside it continues in the current mode); the explicit step size at the
   * switch, the one below which no switch is tried and for how many more explicit steps */
  int sw_stiff, sw_dense_stiff, sw_hits, sw_misses, sw_block;
  double sw_hlamb, sw_alpha_explicit, sw_alpha_implicit, sw_t0, sw_t1, sw_h_enter, sw_h_block;
  double *sw_vec;   /* n: the power iteration's last iterate (valid while sw_vec_valid) */
  int sw_vec_valid;
};

/* 1 when x is inf or NaN, 0 otherwise, from the bits: the exponent field e is all ones, 2047,
 * exactly for those, and (e + 1) >> 11 is 1 then and 0 otherwise. OR-ed over a loop, it screens
 * an array in a branch-free integer pass that vectorises, alone or beside the loop's own work. */
static inline uint64_t mrc__ode_bad_bit(double x) {
  uint64_t u;
  memcpy(&u, &x, sizeof u);
  return (((u >> 52) & 0x7ff) + 1) >> 11;
}

/* Index of the first non-finite entry, or n: the screening pass has no early exit, and the index
 * is looked for only after a hit. */
static inline size_t mrc__ode_first_nonfinite(const double *x, size_t n) {
  size_t i;
  uint64_t bad = 0;
  for (i = 0; i < n; ++i) bad |= mrc__ode_bad_bit(x[i]);
  if (!bad) return n;
  for (i = 0; i < n; ++i)
    if (!isfinite(x[i])) break;
  return i;
}

/* One counted evaluation whose output the caller screens (mrc__ode_eval, or a screen folded into
 * the loop that reads the output next, ending in mrc__ode_bad_dydt on a hit). */
static inline int mrc__ode_call(mrc_ode *ode, double t, const double *y, double *dydt) {
  int rc;
  ode->stat[MRC_STAT_RHS_CALLS]++;
  rc = ode->f(t, y, dydt, ode->user);
  if (rc == 0) return OUT_OK;
  ode->why = rc > 0 ? WHY_RHS_REJECT : WHY_RHS_ABORT;
  ode->why_rc = rc;
  ode->why_t = t;
  return rc > 0 ? OUT_REJECT : OUT_ABORT;
}

/* Records that the derivative dydt evaluated at t has a non-finite entry (a screen found one). */
static inline int mrc__ode_bad_dydt(mrc_ode *ode, const double *dydt, double t) {
  ode->why = WHY_DYDT;
  ode->why_index = mrc__ode_first_nonfinite(dydt, ode->n);
  ode->why_t = t;
  return OUT_NONFINITE;
}

/* Records that the computed end state y at t has a non-finite entry (a screen found one). */
static inline int mrc__ode_bad_state(mrc_ode *ode, const double *y, double t) {
  ode->why = WHY_STATE;
  ode->why_index = mrc__ode_first_nonfinite(y, ode->n);
  ode->why_t = t;
  return OUT_NONFINITE;
}

/* One counted evaluation; a non-finite output is caught here, where its component is known. */
static inline int mrc__ode_eval(mrc_ode *ode, double t, const double *y, double *dydt) {
  const int out = mrc__ode_call(ode, t, y, dydt);
  if (out != OUT_OK) return out;
  return mrc__ode_first_nonfinite(dydt, ode->n) < ode->n ? mrc__ode_bad_dydt(ode, dydt, t) : OUT_OK;
}

/* Screens a computed end state. */
static inline int mrc__ode_check_state(mrc_ode *ode, const double *y, double t) {
  return mrc__ode_first_nonfinite(y, ode->n) < ode->n ? mrc__ode_bad_state(ode, y, t) : OUT_OK;
}

/* The RMS norm of the error test, err = sqrt((1/n) sum (e_i/sc_i)^2) with
 * sc_i = atol + rtol*max(|y_i|, |y_new,i|), over the controlled components only when a mask is
 * set (the sum weighted by err_w, the mean over err_count). A component with sc_i = 0 (atol = 0 and 0 at both
 * ends) contributes 0 if its error is 0 and rejects the step otherwise. */
static inline double mrc__ode_error_norm(const mrc_ode *ode, const double *y, const double *yn, const double *e) {
  const double rtol = ode->opt.rtol, atol = ode->opt.atol;
  double sum = 0.0;
  size_t i;
  if (ode->err_masked) {
    const double *w = ode->err_w;
    for (i = 0; i < ode->n; ++i) {
      const double ay = fabs(y[i]), an = fabs(yn[i]);
      const double sc = atol + rtol * (ay > an ? ay : an);
      const double q = sc > 0.0 ? e[i] / sc : (e[i] == 0.0 ? 0.0 : HUGE_VAL);
      sum += w[i] != 0.0 ? q * q : 0.0; /* an output may have sc = 0: never 0 * inf */
    }
    return sqrt(sum / ode->err_count);
  }
  for (i = 0; i < ode->n; ++i) {
    const double ay = fabs(y[i]), an = fabs(yn[i]);
    const double sc = atol + rtol * (ay > an ? ay : an);
    const double q = sc > 0.0 ? e[i] / sc : (e[i] == 0.0 ? 0.0 : HUGE_VAL);
    sum += q * q;
  }
  return sqrt(sum / (double)ode->n);
}

#endif /* MRC_ODE_CORE_IMPL_H */
