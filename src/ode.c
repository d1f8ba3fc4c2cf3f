/* ode.c -- the integrator object behind mrc_ode and its explicit methods: options, lifetime, the
 * classical fourth-order Runge-Kutta at a fixed step, Dormand-Prince 5(4) with first-same-as-last
 * stages and Hairer's fourth-order continuous extension, and what every adaptive method shares
 * (the Rosenbrock method of rodas.c included): the step loop with its PI step-size controller,
 * Hairer's starting-step estimate, the landing on stop times, and the failure statuses and
 * messages. Every method runs over any right-hand side callback and keeps everything it needs in
 * work arrays sized at creation, so a step never allocates. Every step is computed into scratch
 * arrays and committed only when it is accepted: on any failure the time, the state and the dense
 * output of the last accepted step are untouched. Two sets of stage arrays alternate between steps
 * for that reason. Dense output is evaluated on demand from the stored stages (nothing extra is
 * computed per step), and the crash-run layer reaches it through the private functions of
 * ode_impl.h. The methods, their sources and their properties are described in docs/numerics.md. */
#include "ode_impl.h"
#include "ode_core_impl.h"

#include <float.h>
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

/* The first published layout of mrc_ode_options ends with max_steps; callers compiled against it
 * (or any later, longer layout) are accepted. */
#define MRC__ODE_OPTIONS_V1_SIZE (offsetof(mrc_ode_options, max_steps) + sizeof(int64_t))

/* ---- Dormand-Prince 5(4) tableau (Dormand & Prince 1980; Hairer, Norsett & Wanner, Solving
 * ODEs I, Table II.5.2). The nodes c6 = c7 = 1, so stages 6 and 7 are at the end of the step. ---- */
static const double DP_C2 = 1.0 / 5.0, DP_C3 = 3.0 / 10.0, DP_C4 = 4.0 / 5.0, DP_C5 = 8.0 / 9.0;
static const double DP_A21 = 1.0 / 5.0;
static const double DP_A31 = 3.0 / 40.0, DP_A32 = 9.0 / 40.0;
static const double DP_A41 = 44.0 / 45.0, DP_A42 = -56.0 / 15.0, DP_A43 = 32.0 / 9.0;
static const double DP_A51 = 19372.0 / 6561.0, DP_A52 = -25360.0 / 2187.0, DP_A53 = 64448.0 / 6561.0,
                    DP_A54 = -212.0 / 729.0;
static const double DP_A61 = 9017.0 / 3168.0, DP_A62 = -355.0 / 33.0, DP_A63 = 46732.0 / 5247.0,
                    DP_A64 = 49.0 / 176.0, DP_A65 = -5103.0 / 18656.0;
/* Fifth-order weights (the propagated solution, local extrapolation); b2 = b7 = 0. */
static const double DP_B1 = 35.0 / 384.0, DP_B3 = 500.0 / 1113.0, DP_B4 = 125.0 / 192.0,
                    DP_B5 = -2187.0 / 6784.0, DP_B6 = 11.0 / 84.0;
/* Error weights b - bhat against the embedded fourth-order solution; e2 = 0. */
static const double DP_E1 = 71.0 / 57600.0, DP_E3 = -71.0 / 16695.0, DP_E4 = 71.0 / 1920.0,
                    DP_E5 = -17253.0 / 339200.0, DP_E6 = 22.0 / 525.0, DP_E7 = -1.0 / 40.0;
/* Hairer's continuous extension (the fifth coefficient vector of his dense output); d2 = 0. */
static const double DP_D1 = -12715105075.0 / 11282082432.0, DP_D3 = 87487479700.0 / 32700410799.0,
                    DP_D4 = -10690763975.0 / 1880347072.0, DP_D5 = 701980252875.0 / 199316789632.0,
                    DP_D6 = -1453857185.0 / 822651844.0, DP_D7 = 69997945.0 / 29380423.0;

/* ---- PI step-size control (Gustafsson; Hairer & Wanner's dopri5 constants) -------------------- */
static const double CTRL_SAFETY = 0.9;
static const double CTRL_FAC_MIN = 0.2;  /* a step shrinks at most 5x ... */
static const double CTRL_FAC_MAX = 10.0; /* ... and grows at most 10x */
static const double CTRL_BETA = 0.04;    /* weight of the previous error: damps step oscillations */
static const double CTRL_ERR_FLOOR = 1e-4; /* remembered error never below this (no runaway growth) */

/* ---- options ------------------------------------------------------------------------------- */
static void ode_defaults(mrc_ode_options *o) {
  memset(o, 0, sizeof *o);
  o->size = sizeof *o;
  o->method = MRC_METHOD_RK45;
  o->rtol = 1e-6;
  o->atol = 1e-9;
  o->h = 0.0;
  o->hmin = 0.0;
  o->hmax = 0.0;
  o->max_steps = 10000000;
}

int mrc_ode_options_init(mrc_ode_options *o, size_t size) {
  mrc_ode_options d;
  ode_defaults(&d);
  return mrc__options_init(o, size, &d, sizeof d, MRC__ODE_OPTIONS_V1_SIZE);
}

/* Validates opt and copies its known prefix into *dst (dst->size = sizeof *dst). The message goes
 * to err (may be NULL). */
static int ode_options_read(const mrc_ode_options *opt, mrc_ode_options *dst, char *err) {
  mrc_ode_options o, d;
  int rc;
  ode_defaults(&d);
  rc = mrc__options_read(&o, &d, sizeof o, MRC__ODE_OPTIONS_V1_SIZE, opt, "mrc_ode_options", err);
  if (rc != MRC_OK) return rc;
  if (o.method != MRC_METHOD_RK4 && o.method != MRC_METHOD_RK45 && o.method != MRC_METHOD_RODAS)
    return mrc__fail(err, MRC_ERR_METHOD, "method id %d is not an mrc_method", o.method);
  if (!mrc__finite(o.rtol) || o.rtol < 0.0)
    return mrc__fail(err, MRC_ERR_VALUE, "rtol = %g must be finite and >= 0", o.rtol);
  if (!mrc__finite(o.atol) || o.atol < 0.0)
    return mrc__fail(err, MRC_ERR_VALUE, "atol = %g must be finite and >= 0", o.atol);
  if (o.method != MRC_METHOD_RK4 && o.rtol == 0.0 && o.atol == 0.0)
    return mrc__fail(err, MRC_ERR_VALUE, "rtol and atol are both 0: no error test is possible");
  if (!mrc__finite(o.h) || o.h < 0.0)
    return mrc__fail(err, MRC_ERR_VALUE, "h = %g must be finite and >= 0", o.h);
  if (o.method == MRC_METHOD_RK4 && o.h == 0.0)
    return mrc__fail(err, MRC_ERR_VALUE, "RK4 needs its fixed step: h must be > 0");
  if (!mrc__finite(o.hmin) || o.hmin < 0.0)
    return mrc__fail(err, MRC_ERR_VALUE, "hmin = %g must be finite and >= 0", o.hmin);
  if (!mrc__finite(o.hmax) || o.hmax < 0.0)
    return mrc__fail(err, MRC_ERR_VALUE, "hmax = %g must be finite and >= 0 (0 = unlimited)", o.hmax);
  if (o.hmax > 0.0 && o.hmin > o.hmax)
    return mrc__fail(err, MRC_ERR_VALUE, "hmin = %g exceeds hmax = %g", o.hmin, o.hmax);
  if (o.h > 0.0 && (o.h < o.hmin || (o.hmax > 0.0 && o.h > o.hmax)))
    return mrc__fail(err, MRC_ERR_VALUE, "h = %g is outside [hmin, hmax] = [%g, %g]", o.h, o.hmin, o.hmax);
  if (o.max_steps < 1)
    return mrc__fail(err, MRC_ERR_VALUE, "max_steps = %" PRId64 " must be >= 1", o.max_steps);
  if (dst != NULL) *dst = o;
  return MRC_OK;
}

int mrc__ode_check_options(const mrc_ode_options *opt, char *err) {
  if (opt == NULL) return mrc__fail(err, MRC_ERR_NULL, "options pointer is NULL");
  return ode_options_read(opt, NULL, err);
}

/* ---- lifetime ------------------------------------------------------------------------------ */
/* Stage arrays per set of a method. */
static size_t ode_stage_count(int method) {
  switch (method) {
  case MRC_METHOD_RK4: return MRC__RK4_STAGES;
  case MRC_METHOD_RODAS: return MRC__RODAS_STAGES;
  default: return MRC__DP_STAGES;
  }
}

/* Bytes of the one block holding an integrator for n components with validated options o: the
 * struct, then y, y_prev, y_new, y_stage and two stage sets, then the Rosenbrock work arrays and
 * its pivots (size_t, last, so that every double array stays aligned). 0 if it would overflow. */
static size_t ode_block_bytes(size_t n, const mrc_ode_options *o) {
  const size_t arrays = 4 + 2 * ode_stage_count(o->method);
  const size_t cap = ((size_t)-1 - sizeof(mrc_ode)) / 2;
  size_t doubles, extra_doubles = 0, pivots = 0;
  if (n > cap / sizeof(double) / arrays) return 0;
  doubles = arrays * n;
  if (o->method == MRC_METHOD_RODAS) {
    /* 2 n^2 + 2 n <= 4 n^2 doubles: guard that first, without forming n^2 */
    if (n > cap / (4 * sizeof(double)) / n) return 0;
    extra_doubles = mrc__rodas_work_doubles(n);
    if (extra_doubles > cap / sizeof(double) - doubles) return 0;
    pivots = n;
  }
  doubles += extra_doubles;
  if (pivots > (cap - doubles * sizeof(double)) / sizeof(size_t)) return 0;
  return sizeof(mrc_ode) + doubles * sizeof(double) + pivots * sizeof(size_t);
}

/* Lays the integrator out in zeroed memory of ode_block_bytes(n, o) bytes. */
static mrc_ode *ode_place(void *mem, size_t n, const mrc_ode_options *o, const mrc_allocator *a) {
  mrc_ode *ode = (mrc_ode *)mem;
  const size_t stages = ode_stage_count(o->method);
  size_t s, j;
  double *p;
  ode->alloc = *a;
  ode->n = n;
  ode->opt = *o;
  ode->hmax = o->hmax > 0.0 ? o->hmax : HUGE_VAL;
  ode->hmin = o->hmin;
  ode->stages = (int)stages;
  ode->kend = (int)stages - 1;
  ode->adaptive = o->method != MRC_METHOD_RK4;
  /* Order of the propagated solution and of the error estimate (q): Dormand-Prince 5 and 4,
   * RODAS 4 and 3. The PI controller's exponent of the current error is 1/(q+1) - 0.75 beta. */
  ode->order = o->method == MRC_METHOD_RODAS ? 4 : 5;
  ode->ctrl_alpha = 1.0 / (double)ode->order - 0.75 * CTRL_BETA;
  p = (double *)(void *)(ode + 1);
  ode->y = p;
  ode->y_prev = p + n;
  ode->y_new = p + 2 * n;
  ode->y_stage = p + 3 * n;
  p += 4 * n;
  for (s = 0; s < 2; ++s)
    for (j = 0; j < stages; ++j, p += n) ode->k[s][j] = p;
  if (o->method == MRC_METHOD_RODAS) {
    ode->jac_m = p;
    ode->lu = p + n * n;
    ode->dfdt = p + 2 * n * n;
    ode->colscale = ode->dfdt + n;
    p += mrc__rodas_work_doubles(n);
    ode->piv = (size_t *)(void *)p;
  }
  return ode;
}

int mrc_ode_create(mrc_ode **out, size_t n, const mrc_ode_options *opt, const mrc_allocator *alloc) {
  mrc_allocator a;
  mrc_ode_options o;
  mrc_ode *ode;
  size_t bytes;
  int rc;
  if (out == NULL) return MRC_ERR_NULL;
  *out = NULL;
  if (n == 0) return MRC_ERR_ARG;
  if (opt == NULL) {
    mrc_ode_options_init(&o, sizeof o);
  } else {
    rc = ode_options_read(opt, &o, NULL);
    if (rc != MRC_OK) return rc;
  }
  bytes = ode_block_bytes(n, &o);
  if (bytes == 0) return MRC_ERR_NOMEM;
  mrc__allocator_init(&a, alloc);
  /* One block: the struct's size is a multiple of its alignment, which covers double's. */
  ode = (mrc_ode *)mrc__calloc(&a, 1, bytes);
  if (ode == NULL) return MRC_ERR_NOMEM;
  *out = ode_place(ode, n, &o, &a);
  return MRC_OK;
}

int mrc__ode_footprint(size_t n, const mrc_ode_options *opt, size_t *bytes, char *err) {
  mrc_ode_options o;
  int rc;
  if (opt == NULL || bytes == NULL) return mrc__fail(err, MRC_ERR_NULL, "options or size pointer is NULL");
  if (n == 0) return mrc__fail(err, MRC_ERR_ARG, "an integrator needs n >= 1 components");
  rc = ode_options_read(opt, &o, err);
  if (rc != MRC_OK) return rc;
  *bytes = ode_block_bytes(n, &o);
  if (*bytes == 0) return mrc__fail(err, MRC_ERR_NOMEM, "n = %zu components is too many", n);
  return MRC_OK;
}

mrc_ode *mrc__ode_place(void *mem, size_t n, const mrc_ode_options *opt) {
  mrc_ode_options o;
  mrc_allocator none;
  if (mem == NULL || ode_options_read(opt, &o, NULL) != MRC_OK) return NULL;
  memset(mem, 0, ode_block_bytes(n, &o));
  /* The owner frees the memory; mrc_ode_free must not be called on a placed integrator. */
  none.alloc = NULL;
  none.free = NULL;
  none.ctx = NULL;
  return ode_place(mem, n, &o, &none);
}

void mrc_ode_free(mrc_ode *ode) {
  if (ode != NULL && ode->alloc.free != NULL) {
    const mrc_allocator a = ode->alloc;
    mrc__free(&a, ode);
  }
}

const char *mrc_ode_errmsg(const mrc_ode *ode) { return ode != NULL ? ode->err : ""; }

/* ---- failures ------------------------------------------------------------------------------ */
/* Text of the last failed attempt's cause, for messages. */
static void ode_why_text(const mrc_ode *ode, char *buf, size_t cap) {
  switch (ode->why) {
  case WHY_ERROR_TEST:
    snprintf(buf, cap, "error norm %.3g > 1", ode->why_err);
    break;
  case WHY_RHS_REJECT:
    snprintf(buf, cap, "the right-hand side rejected the step (returned %d at stage time %.12g)", ode->why_rc,
             ode->why_t);
    break;
  case WHY_RHS_ABORT:
    snprintf(buf, cap, "the right-hand side returned %d at stage time %.12g", ode->why_rc, ode->why_t);
    break;
  case WHY_DYDT:
    snprintf(buf, cap, "dydt[%zu] is not finite at stage time %.12g", ode->why_index, ode->why_t);
    break;
  case WHY_STATE:
    snprintf(buf, cap, "state component %zu is not finite after the step to %.12g", ode->why_index, ode->why_t);
    break;
  case WHY_JAC_REJECT:
    snprintf(buf, cap, "the Jacobian callback rejected the step (returned %d at time %.12g)", ode->why_rc, ode->why_t);
    break;
  case WHY_JAC_ABORT:
    snprintf(buf, cap, "the Jacobian callback returned %d at time %.12g", ode->why_rc, ode->why_t);
    break;
  case WHY_JAC_VALUE:
    snprintf(buf, cap, "the Jacobian has a non-finite entry in column %zu at time %.12g", ode->why_index, ode->why_t);
    break;
  case WHY_SINGULAR:
    snprintf(buf, cap, "the stage matrix I/(h gamma) - J is singular (no usable pivot in column %zu)", ode->why_index);
    break;
  default:
    snprintf(buf, cap, "no cause recorded");
    break;
  }
}

/* The step-size floor at time t: the user's hmin, and never below the round-off level of t. */
static inline double ode_hmin(const mrc_ode *ode, double t) {
  const double roundoff = MRC__ROUNDOFF_STEP * fabs(t);
  return ode->hmin > roundoff ? ode->hmin : roundoff;
}

static int ode_fail_max_steps(mrc_ode *ode) {
  return mrc__fail(ode->err, MRC_ERR_MAX_STEPS, "max_steps = %" PRId64 " step attempts used up at t = %.12g",
                   ode->opt.max_steps, ode->t);
}

/* ---- step planning ------------------------------------------------------------------------- */
/* Chooses the step from t toward t_stop given the wanted size h. The last step before t_stop lands
 * on it exactly; a remainder that would leave a sliver is absorbed by stretching the step by at
 * most 1% (adaptive only: a fixed step is never lengthened beyond round-off) or split into two
 * equal steps. Returns 1 when the step was shortened below h. */
static int ode_plan(const mrc_ode *ode, double h, double t_stop, double *hstep, double *t_new) {
  const double t = ode->t;
  const double r = t_stop - t;
  /* differences of this size are round-off in t itself (a grid point reached by summation) */
  const double slack = 16.0 * DBL_EPSILON * (fabs(t) + h);
  if (r <= h + slack || (ode->adaptive && r <= 1.01 * h && r <= ode->hmax)) {
    *hstep = r;
    *t_new = t_stop;
    return r < h;
  }
  if (r < (ode->adaptive ? 2.0 * h : 1.01 * h)) {
    *t_new = t + 0.5 * r;
    *hstep = *t_new - t;
    return 1;
  }
  if (ode->opt.method == MRC_METHOD_RK4) {
    *t_new = ode->grid_t0 + (double)(ode->grid_k + 1) * h;
  } else {
    *t_new = t + h;
  }
  *hstep = *t_new - t;
  return 0;
}

/* Commits the attempted step: the scratch state and stage set become current. */
static void ode_accept(mrc_ode *ode, double hstep, double t_new) {
  double *old = ode->y_prev;
  ode->y_prev = ode->y;
  ode->y = ode->y_new;
  ode->y_new = old;
  ode->cur ^= 1;
  /* The new step's first stage is this step's end derivative (FSAL for RK45, the reuse for RK4,
   * f(t, y) for RODAS). It is copied, not aliased, so the stages of this step survive a failed
   * next attempt. */
  memcpy(ode->k[ode->cur ^ 1][0], ode->k[ode->cur][ode->kend], ode->n * sizeof(double));
  ode->t_prev = ode->t;
  ode->t = t_new;
  ode->h_last = hstep;
  ode->has_step = 1;
  ode->jac_valid = 0; /* RODAS: the Jacobian belongs to the point just left */
  ode->stat[MRC_STAT_ACCEPTED]++;
}

/* ---- classical RK4 ------------------------------------------------------------------------- */
static int rk4_step(mrc_ode *ode, double t_stop) {
  const size_t n = ode->n;
  const double t = ode->t;
  const double *restrict y = ode->y;
  double *const *kw = ode->k[ode->cur ^ 1];
  const double *restrict k1 = kw[0];
  double *restrict k2 = kw[1], *restrict k3 = kw[2], *restrict k4 = kw[3], *restrict kend = kw[4];
  double *restrict ys = ode->y_stage, *restrict yn = ode->y_new;
  double h, t_new, th;
  size_t i;
  int shortened, out;
  char why[160];

  if (ode->stat[MRC_STAT_STEPS] >= ode->opt.max_steps) return ode_fail_max_steps(ode);
  shortened = ode_plan(ode, ode->h, t_stop, &h, &t_new);
  if (!(t_new > t) || (t_new != t_stop && h < MRC__ROUNDOFF_STEP * fabs(t)))
    return mrc__fail(ode->err, MRC_ERR_STEP_UNDERFLOW, "fixed step h = %.6g is below the round-off level at t = %.12g",
                     ode->h, t);
  ode->stat[MRC_STAT_STEPS]++;
  th = t + 0.5 * h;
  {
    const double c = 0.5 * h;
    for (i = 0; i < n; ++i) ys[i] = y[i] + c * k1[i];
  }
  out = mrc__ode_eval(ode, th, ys, k2);
  if (out == OUT_OK) {
    const double c = 0.5 * h;
    for (i = 0; i < n; ++i) ys[i] = y[i] + c * k2[i];
    out = mrc__ode_eval(ode, th, ys, k3);
  }
  if (out == OUT_OK) {
    for (i = 0; i < n; ++i) ys[i] = y[i] + h * k3[i];
    out = mrc__ode_eval(ode, t_new, ys, k4);
  }
  if (out == OUT_OK) {
    const double c = h / 6.0;
    for (i = 0; i < n; ++i) yn[i] = y[i] + c * ((k1[i] + k4[i]) + 2.0 * (k2[i] + k3[i]));
    out = mrc__ode_check_state(ode, yn, t_new);
  }
  if (out == OUT_OK) out = mrc__ode_eval(ode, t_new, yn, kend);
  if (out != OUT_OK) {
    ode->stat[MRC_STAT_REJECTED]++;
    ode_why_text(ode, why, sizeof why);
    if (out == OUT_NONFINITE)
      return mrc__fail(ode->err, MRC_ERR_NONFINITE, "%s, in the RK4 step from t = %.12g (h = %.6g)", why, t, h);
    return mrc__fail(ode->err, MRC_ERR_CALLBACK, "%s, in the RK4 step from t = %.12g (h = %.6g)%s", why, t, h,
                     out == OUT_REJECT ? "; a fixed-step method cannot retry with a smaller step" : "");
  }
  ode_accept(ode, h, t_new);
  if (shortened || t_new == t_stop) {
    ode->grid_t0 = t_new; /* a landing or split step restarts the grid at the new time */
    ode->grid_k = 0;
  } else {
    ode->grid_k++;
  }
  return MRC_OK;
}

/* ---- Dormand-Prince 5(4) ------------------------------------------------------------------- */
/* One attempt of size h from (t, y) to t_new into the scratch set; *errnorm is the RMS of the
 * scaled local error estimate when the outcome is OUT_OK. */
static int dp_attempt(mrc_ode *ode, double h, double t_new, double *errnorm) {
  const size_t n = ode->n;
  const double t = ode->t;
  const double *restrict y = ode->y;
  double *const *kw = ode->k[ode->cur ^ 1];
  const double *restrict k1 = kw[0];
  double *restrict k2 = kw[1], *restrict k3 = kw[2], *restrict k4 = kw[3], *restrict k5 = kw[4];
  double *restrict k6 = kw[5], *restrict k7 = kw[6];
  double *restrict ys = ode->y_stage, *restrict yn = ode->y_new;
  const double rtol = ode->opt.rtol, atol = ode->opt.atol;
  double sum = 0.0;
  size_t i;
  int out;
  {
    const double a1 = h * DP_A21;
    for (i = 0; i < n; ++i) ys[i] = y[i] + a1 * k1[i];
  }
  if ((out = mrc__ode_eval(ode, t + DP_C2 * h, ys, k2)) != OUT_OK) return out;
  {
    const double a1 = h * DP_A31, a2 = h * DP_A32;
    for (i = 0; i < n; ++i) ys[i] = y[i] + (a1 * k1[i] + a2 * k2[i]);
  }
  if ((out = mrc__ode_eval(ode, t + DP_C3 * h, ys, k3)) != OUT_OK) return out;
  {
    const double a1 = h * DP_A41, a2 = h * DP_A42, a3 = h * DP_A43;
    for (i = 0; i < n; ++i) ys[i] = y[i] + (a1 * k1[i] + a2 * k2[i] + a3 * k3[i]);
  }
  if ((out = mrc__ode_eval(ode, t + DP_C4 * h, ys, k4)) != OUT_OK) return out;
  {
    const double a1 = h * DP_A51, a2 = h * DP_A52, a3 = h * DP_A53, a4 = h * DP_A54;
    for (i = 0; i < n; ++i) ys[i] = y[i] + (a1 * k1[i] + a2 * k2[i] + a3 * k3[i] + a4 * k4[i]);
  }
  if ((out = mrc__ode_eval(ode, t + DP_C5 * h, ys, k5)) != OUT_OK) return out;
  {
    const double a1 = h * DP_A61, a2 = h * DP_A62, a3 = h * DP_A63, a4 = h * DP_A64, a5 = h * DP_A65;
    for (i = 0; i < n; ++i) ys[i] = y[i] + (a1 * k1[i] + a2 * k2[i] + a3 * k3[i] + a4 * k4[i] + a5 * k5[i]);
  }
  if ((out = mrc__ode_eval(ode, t_new, ys, k6)) != OUT_OK) return out;
  {
    const double b1 = h * DP_B1, b3 = h * DP_B3, b4 = h * DP_B4, b5 = h * DP_B5, b6 = h * DP_B6;
    for (i = 0; i < n; ++i) yn[i] = y[i] + (b1 * k1[i] + b3 * k3[i] + b4 * k4[i] + b5 * k5[i] + b6 * k6[i]);
  }
  if ((out = mrc__ode_check_state(ode, yn, t_new)) != OUT_OK) return out;
  if ((out = mrc__ode_eval(ode, t_new, yn, k7)) != OUT_OK) return out;
  {
    const double e1 = h * DP_E1, e3 = h * DP_E3, e4 = h * DP_E4, e5 = h * DP_E5, e6 = h * DP_E6, e7 = h * DP_E7;
    for (i = 0; i < n; ++i) {
      const double e = e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i];
      const double ay = fabs(y[i]), an = fabs(yn[i]);
      const double sc = atol + rtol * (ay > an ? ay : an);
      /* sc is 0 only with atol = 0 on a component that is 0 at both ends */
      const double q = sc > 0.0 ? e / sc : (e == 0.0 ? 0.0 : HUGE_VAL);
      sum += q * q;
    }
  }
  *errnorm = sqrt(sum / (double)n);
  return OUT_OK;
}

/* The step loop of the adaptive methods: attempts of the method until one passes the error test,
 * then the PI controller's next step. A rejected attempt (failed error test, a callback asking for
 * a smaller step, a non-finite value, a singular stage matrix) is retried smaller; a step at the
 * floor that still fails ends the step with the status of its cause. */
static int ode_adaptive_step(mrc_ode *ode, double t_stop) {
  const double h_wanted = ode->h;
  const double alpha = ode->ctrl_alpha;
  double h = h_wanted;
  char why[160];
  for (;;) {
    double hstep, t_new, errnorm = 0.0, fac, floor_h;
    int shortened, out;
    if (ode->stat[MRC_STAT_STEPS] >= ode->opt.max_steps) return ode_fail_max_steps(ode);
    shortened = ode_plan(ode, h, t_stop, &hstep, &t_new);
    ode->stat[MRC_STAT_STEPS]++;
    out = ode->opt.method == MRC_METHOD_RODAS ? mrc__rodas_attempt(ode, hstep, t_new, &errnorm)
                                              : dp_attempt(ode, hstep, t_new, &errnorm);
    if (out == OUT_ABORT) {
      ode->stat[MRC_STAT_REJECTED]++;
      ode_why_text(ode, why, sizeof why);
      return mrc__fail(ode->err, MRC_ERR_CALLBACK, "%s, in the step from t = %.12g (h = %.6g)", why, ode->t, hstep);
    }
    if (out == OUT_OK && errnorm <= 1.0) {
      /* PI controller: h_new = h * safety * err^-alpha * err_prev^beta, within [0.2, 10] */
      double h_new;
      if (errnorm > 0.0) {
        const double log_err = log(errnorm);
        fac = CTRL_SAFETY * exp(CTRL_BETA * ode->log_err_prev - alpha * log_err);
        ode->log_err_prev = errnorm > CTRL_ERR_FLOOR ? log_err : log(CTRL_ERR_FLOOR);
      } else {
        fac = CTRL_FAC_MAX;
        ode->log_err_prev = log(CTRL_ERR_FLOOR);
      }
      if (fac > CTRL_FAC_MAX) fac = CTRL_FAC_MAX;
      if (fac < CTRL_FAC_MIN) fac = CTRL_FAC_MIN;
      if (ode->rejected && fac > 1.0) fac = 1.0; /* just failed: do not grow again at once */
      h_new = hstep * fac;
      /* A step shortened to land on t_stop says nothing against the size it replaced. */
      if (shortened && !ode->rejected && h_new < h_wanted) h_new = h_wanted;
      ode->rejected = 0;
      ode_accept(ode, hstep, t_new);
      floor_h = ode_hmin(ode, ode->t);
      if (h_new < floor_h) h_new = floor_h;
      if (h_new > ode->hmax) h_new = ode->hmax;
      ode->h = h_new;
      return MRC_OK;
    }
    /* rejected: error test failed, a callback asked for a smaller step, something was not finite
     * or the stage matrix was singular (the last three carry no error information and get the
     * largest reduction) */
    ode->stat[MRC_STAT_REJECTED]++;
    ode->rejected = 1;
    if (out == OUT_OK) {
      ode->why = WHY_ERROR_TEST;
      ode->why_err = errnorm;
      fac = CTRL_SAFETY * exp(-alpha * log(errnorm)); /* errnorm > 1 (or +inf) here */
      if (fac < CTRL_FAC_MIN) fac = CTRL_FAC_MIN;
    } else {
      fac = CTRL_FAC_MIN;
    }
    floor_h = ode_hmin(ode, ode->t);
    h = hstep * fac;
    if (h < floor_h) h = floor_h;
    if (hstep <= floor_h || !(ode->t + h > ode->t)) {
      const int code = out == OUT_NONFINITE ? MRC_ERR_NONFINITE
                       : out == OUT_SINGULAR ? MRC_ERR_SINGULAR
                                             : MRC_ERR_STEP_UNDERFLOW;
      ode_why_text(ode, why, sizeof why);
      return mrc__fail(ode->err, code, "at t = %.12g the step could not be reduced below h = %.3g (minimum %.3g): %s",
                       ode->t, hstep, floor_h, why);
    }
  }
}

/* Hairer's starting step (Solving ODEs I, II.4): h0 = 0.01 ||y0||/||f0||, corrected by a
 * difference estimate of the second derivative from one explicit Euler trial so that
 * h^p max(||f0||, ||y''||) is about 0.01, p the order of the method (5 for Dormand-Prince, 4 for
 * RODAS). Norms are the RMS norms of the error test. */
static int ode_initial_step(mrc_ode *ode, double *h_out) {
  const size_t n = ode->n;
  const double t0 = ode->t;
  const double *y0 = ode->y;
  const double *f0 = ode->k[ode->cur][ode->kend];
  double *y1 = ode->y_stage, *f1 = ode->k[ode->cur ^ 1][1];
  double d0 = 0.0, d1 = 0.0, d2 = 0.0, h0, h1, dmax;
  size_t i;
  int out;
  for (i = 0; i < n; ++i) {
    const double sc = ode->opt.atol + ode->opt.rtol * fabs(y0[i]);
    if (sc > 0.0) { /* a zero scale (atol = 0, y0_i = 0) gives no length information */
      d0 += (y0[i] / sc) * (y0[i] / sc);
      d1 += (f0[i] / sc) * (f0[i] / sc);
    }
  }
  d0 = sqrt(d0 / (double)n);
  d1 = sqrt(d1 / (double)n);
  h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  if (h0 > ode->hmax) h0 = ode->hmax;
  for (i = 0; i < n; ++i) y1[i] = y0[i] + h0 * f0[i];
  out = mrc__ode_eval(ode, t0 + h0, y1, f1);
  if (out == OUT_ABORT) return out;
  if (out != OUT_OK) {
    /* The trial point is unusable; start from h0 and let the error test take over. */
    *h_out = h0;
    return OUT_OK;
  }
  for (i = 0; i < n; ++i) {
    const double sc = ode->opt.atol + ode->opt.rtol * fabs(y0[i]);
    const double q = sc > 0.0 ? (f1[i] - f0[i]) / sc : 0.0;
    d2 += q * q;
  }
  d2 = sqrt(d2 / (double)n) / h0;
  dmax = d1 > d2 ? d1 : d2;
  h1 = dmax <= 1e-15 ? (h0 * 1e-3 > 1e-6 ? h0 * 1e-3 : 1e-6) : pow(0.01 / dmax, 1.0 / (double)ode->order);
  *h_out = h1 < 100.0 * h0 ? h1 : 100.0 * h0;
  return OUT_OK;
}

/* ---- public stepping ----------------------------------------------------------------------- */
/* mrc_ode_init with the first step h0 (0 = automatic; RK4: the fixed step) and the step floor
 * hmin given explicitly. */
static int ode_start(mrc_ode *ode, mrc_rhs_fn f, void *user, double t0, const double *y0, double h0, double hmin) {
  size_t i;
  int out;
  char why[160];
  ode->ready = 0;
  ode->has_step = 0;
  if (f == NULL) return mrc__fail(ode->err, MRC_ERR_NULL, "right-hand side callback is NULL");
  if (y0 == NULL) return mrc__fail(ode->err, MRC_ERR_NULL, "initial state y0 is NULL");
  if (!mrc__finite(t0)) return mrc__fail(ode->err, MRC_ERR_VALUE, "initial time t0 = %g is not finite", t0);
  for (i = 0; i < ode->n; ++i)
    if (!mrc__finite(y0[i]))
      return mrc__fail(ode->err, MRC_ERR_VALUE, "initial state component %zu = %g is not finite", i, y0[i]);
  mrc__fail(ode->err, MRC_OK, NULL);
  ode->f = f;
  ode->user = user;
  memset(ode->stat, 0, sizeof ode->stat);
  ode->why = WHY_NONE;
  ode->t = t0;
  ode->t_prev = t0;
  ode->h_last = 0.0;
  ode->cur = 0;
  ode->rejected = 0;
  ode->log_err_prev = log(CTRL_ERR_FLOOR);
  ode->grid_t0 = t0;
  ode->grid_k = 0;
  ode->jac_valid = 0;
  ode->hmin = hmin;
  memcpy(ode->y, y0, ode->n * sizeof(double));
  memcpy(ode->y_prev, y0, ode->n * sizeof(double));
  out = mrc__ode_eval(ode, t0, ode->y, ode->k[0][ode->kend]);
  if (out != OUT_OK) {
    ode_why_text(ode, why, sizeof why);
    return mrc__fail(ode->err, out == OUT_NONFINITE ? MRC_ERR_NONFINITE : MRC_ERR_CALLBACK,
                     "%s, evaluating the initial derivative at t = %.12g", why, t0);
  }
  memcpy(ode->k[1][0], ode->k[0][ode->kend], ode->n * sizeof(double));
  if (ode->opt.method == MRC_METHOD_RK4) {
    ode->h = h0;
  } else {
    double h = h0, floor_h;
    if (h == 0.0) {
      out = ode_initial_step(ode, &h);
      if (out != OUT_OK) {
        ode_why_text(ode, why, sizeof why);
        return mrc__fail(ode->err, MRC_ERR_CALLBACK, "%s, estimating the first step at t = %.12g", why, t0);
      }
    }
    floor_h = ode_hmin(ode, t0);
    if (h < floor_h) h = floor_h;
    if (h > ode->hmax) h = ode->hmax;
    ode->h = h;
  }
  ode->ready = 1;
  return MRC_OK;
}

int mrc_ode_init(mrc_ode *ode, mrc_rhs_fn f, void *user, double t0, const double *y0) {
  if (ode == NULL) return MRC_ERR_NULL;
  return ode_start(ode, f, user, t0, y0, ode->opt.h, ode->opt.hmin);
}

int mrc__ode_restart(mrc_ode *ode, mrc_rhs_fn f, void *user, double t0, const double *y0, double h0, double hmin) {
  if (ode == NULL) return MRC_ERR_NULL;
  if (!ode->adaptive) return mrc__fail(ode->err, MRC_ERR_METHOD, "a restart with a first step needs an adaptive method");
  if (!(mrc__finite(h0) && h0 >= 0.0) || !(mrc__finite(hmin) && hmin >= 0.0))
    return mrc__fail(ode->err, MRC_ERR_VALUE, "first step h0 = %g and floor hmin = %g must be finite and >= 0", h0, hmin);
  return ode_start(ode, f, user, t0, y0, h0, hmin);
}

int mrc_ode_step(mrc_ode *ode, double t_stop) {
  if (ode == NULL) return MRC_ERR_NULL;
  if (!ode->ready) return mrc__fail(ode->err, MRC_ERR_STATE, "mrc_ode_init has not succeeded");
  if (!(t_stop > ode->t))
    return mrc__fail(ode->err, MRC_ERR_ARG, "t_stop = %.12g is not after the current time t = %.12g", t_stop, ode->t);
  return ode->opt.method == MRC_METHOD_RK4 ? rk4_step(ode, t_stop) : ode_adaptive_step(ode, t_stop);
}

int mrc_ode_evolve(mrc_ode *ode, double t_out, double *y) {
  if (ode == NULL) return MRC_ERR_NULL;
  if (!ode->ready) return mrc__fail(ode->err, MRC_ERR_STATE, "mrc_ode_init has not succeeded");
  if (!mrc__finite(t_out) || t_out < ode->t)
    return mrc__fail(ode->err, MRC_ERR_ARG, "t_out = %.12g is not finite or before the current time t = %.12g", t_out,
                     ode->t);
  while (ode->t < t_out) {
    const int rc = mrc_ode_step(ode, t_out);
    if (rc != MRC_OK) return rc;
  }
  if (y != NULL) memcpy(y, ode->y, ode->n * sizeof(double));
  return MRC_OK;
}

/* ---- dense output -------------------------------------------------------------------------- */
/* Every method uses Hairer's nested form on theta = (t - t_prev)/(t_cur - t_prev):
 *   y(theta) = r1 + theta (r2 + (1 - theta)(r3 + theta (r4 + (1 - theta) r5)))
 * with r1 = y_prev, r2 = y - y_prev. For the explicit methods r3 = h f_prev - r2 and
 * r4 = r2 - h f - r3: with r5 = 0 this is the cubic Hermite interpolant through (y, f) at both
 * ends (RK4); Dormand-Prince adds r5 = h sum_j d_j k_j, which raises the interpolant to fourth
 * order. RODAS's continuous extension has the same shape with r5 = 0 and its own r3, r4
 * (combinations of its stages, rodas.c), so the saved layout of RK4 serves it too. */
static inline double dense_theta(double t_prev, double t_cur, double t) {
  const double span = t_cur - t_prev;
  return span > 0.0 ? (t - t_prev) / span : 0.0;
}

static inline double dense_poly(double r1, double r2, double r3, double r4, double r5, double th) {
  const double th1 = 1.0 - th;
  return r1 + th * (r2 + th1 * (r3 + th * (r4 + th1 * r5)));
}

/* The coefficients of component i of the last accepted step. */
static inline void dense_coefs(const mrc_ode *ode, size_t i, double *r) {
  double *const *k = ode->k[ode->cur];
  const double h = ode->h_last;
  const double *k1 = k[0], *kend = k[ode->kend];
  r[0] = ode->y_prev[i];
  r[1] = ode->y[i] - ode->y_prev[i];
  if (ode->opt.method == MRC_METHOD_RODAS) {
    mrc__rodas_dense_coefs(ode, i, &r[2], &r[3]);
    r[4] = 0.0;
    return;
  }
  r[2] = h * k1[i] - r[1];
  r[3] = r[1] - h * kend[i] - r[2];
  if (ode->opt.method == MRC_METHOD_RK45)
    r[4] = h * (DP_D1 * k1[i] + DP_D3 * k[2][i] + DP_D4 * k[3][i] + DP_D5 * k[4][i] + DP_D6 * k[5][i] +
                DP_D7 * k[6][i]);
  else
    r[4] = 0.0;
}

int mrc_ode_dense(const mrc_ode *ode, double t, double *y) {
  size_t i;
  double th, r[5];
  if (ode == NULL || y == NULL) return MRC_ERR_NULL;
  if (!ode->ready || !ode->has_step) return MRC_ERR_STATE;
  {
    /* times computed as t_prev + theta (t - t_prev) may miss the ends by round-off: clamp those */
    const double slack = 4.0 * DBL_EPSILON * (fabs(ode->t_prev) > fabs(ode->t) ? fabs(ode->t_prev) : fabs(ode->t));
    if (!(t >= ode->t_prev - slack && t <= ode->t + slack)) return MRC_ERR_RANGE;
    if (t < ode->t_prev) t = ode->t_prev;
    if (t > ode->t) t = ode->t;
  }
  th = dense_theta(ode->t_prev, ode->t, t);
  for (i = 0; i < ode->n; ++i) {
    dense_coefs(ode, i, r);
    y[i] = dense_poly(r[0], r[1], r[2], r[3], r[4], th);
  }
  return MRC_OK;
}

/* Saved layout: [t_prev, t, r1..r4 (n each), r5 (Dormand-Prince only)]. */
size_t mrc__ode_dense_size(const mrc_ode *ode) {
  if (ode == NULL) return 0;
  return 2 + (ode->opt.method == MRC_METHOD_RK45 ? 5 : 4) * ode->n;
}

void mrc__ode_dense_save(const mrc_ode *ode, double *buf) {
  const size_t n = ode->n;
  const size_t blocks = ode->opt.method == MRC_METHOD_RK45 ? 5 : 4;
  size_t i, b;
  double r[5];
  if (!ode->has_step) {
    /* no step yet: the degenerate step [t, t] holding the current state */
    buf[0] = ode->t;
    buf[1] = ode->t;
    for (i = 0; i < n; ++i) {
      buf[2 + i] = ode->y[i];
      for (b = 1; b < blocks; ++b) buf[2 + b * n + i] = 0.0;
    }
    return;
  }
  buf[0] = ode->t_prev;
  buf[1] = ode->t;
  for (i = 0; i < n; ++i) {
    dense_coefs(ode, i, r);
    for (b = 0; b < blocks; ++b) buf[2 + b * n + i] = r[b];
  }
}

void mrc__ode_dense_eval(int method, size_t n, const double *buf, double t, double *y) {
  const double th = dense_theta(buf[0], buf[1], t);
  const double *r1 = buf + 2, *r2 = r1 + n, *r3 = r2 + n, *r4 = r3 + n;
  size_t i;
  if (method == MRC_METHOD_RK45) {
    const double *r5 = r4 + n;
    for (i = 0; i < n; ++i) y[i] = dense_poly(r1[i], r2[i], r3[i], r4[i], r5[i], th);
  } else {
    for (i = 0; i < n; ++i) y[i] = dense_poly(r1[i], r2[i], r3[i], r4[i], 0.0, th);
  }
}

void mrc__ode_dense_eval_some(int method, size_t n, const double *buf, double t, const size_t *idx, size_t m,
                              double *y) {
  const double th = dense_theta(buf[0], buf[1], t);
  const double *r1 = buf + 2, *r2 = r1 + n, *r3 = r2 + n, *r4 = r3 + n, *r5 = r4 + n;
  size_t j;
  for (j = 0; j < m; ++j) {
    const size_t i = idx[j];
    y[i] = dense_poly(r1[i], r2[i], r3[i], r4[i], method == MRC_METHOD_RK45 ? r5[i] : 0.0, th);
  }
}

const double *mrc__ode_current_deriv(const mrc_ode *ode) {
  if (ode == NULL || !ode->ready) return NULL;
  return ode->k[ode->cur][ode->kend];
}

/* ---- queries ------------------------------------------------------------------------------- */
int mrc_ode_time(const mrc_ode *ode, double *t) {
  if (ode == NULL || t == NULL) return MRC_ERR_NULL;
  if (!ode->ready) return MRC_ERR_STATE;
  *t = ode->t;
  return MRC_OK;
}

int mrc_ode_state(const mrc_ode *ode, double *y) {
  if (ode == NULL || y == NULL) return MRC_ERR_NULL;
  if (!ode->ready) return MRC_ERR_STATE;
  memcpy(y, ode->y, ode->n * sizeof(double));
  return MRC_OK;
}

int mrc_ode_last_step(const mrc_ode *ode, double *t_prev, double *t, double *h_next) {
  if (ode == NULL) return MRC_ERR_NULL;
  if (!ode->ready) return MRC_ERR_STATE;
  if (t_prev != NULL) *t_prev = ode->has_step ? ode->t_prev : ode->t;
  if (t != NULL) *t = ode->t;
  if (h_next != NULL) *h_next = ode->h;
  return MRC_OK;
}

int mrc_ode_stat(const mrc_ode *ode, int key, int64_t *value) {
  if (ode == NULL || value == NULL) return MRC_ERR_NULL;
  if (key < 0 || key >= MRC_STAT_COUNT) return MRC_ERR_KEY;
  *value = ode->stat[key];
  return MRC_OK;
}
