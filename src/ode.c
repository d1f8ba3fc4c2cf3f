/* ode.c -- the integrator object behind mrc_ode: options, lifetime, the step loop shared by every
 * method, dense output and queries. The methods themselves are steppers behind the private method
 * table of ode_core_impl.h (rk4.c, dopri5.c, rodas.c); the loop reads only the table: an attempt
 * of the stepper, then acceptance, the PI step-size controller (methods with an error estimate) or
 * the fixed grid (methods without one), Hairer's starting-step estimate, the landing on stop
 * times, the step floor, the limits, the statistics and the failure statuses and messages. Every
 * method runs over any right-hand side callback and keeps everything it needs in work arrays sized
 * at creation, so a step never allocates. Every step is computed into scratch arrays and committed
 * only when it is accepted: on any failure the time, the state and the dense output of the last
 * accepted step are untouched. Two sets of stage arrays alternate between steps for that reason.
 * Dense output is evaluated on demand from the stored stages (nothing extra is computed per step),
 * and the crash-run layer reaches it through the private functions of ode_impl.h. The methods,
 * their sources and their properties are described in docs/numerics.md. */
#include "ode_impl.h"
#include "ode_core_impl.h"

#include <float.h>
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

/* The first published layout of mrc_ode_options ends with max_steps; callers compiled against it
 * (or any later, longer layout) are accepted. */
#define MRC__ODE_OPTIONS_V1_SIZE (offsetof(mrc_ode_options, max_steps) + sizeof(int64_t))

/* ---- PI step-size control (Gustafsson; Hairer & Wanner's dopri5 constants) -------------------- */
static const double CTRL_SAFETY = 0.9;
static const double CTRL_FAC_MIN = 0.2;  /* a step shrinks at most 5x ... */
static const double CTRL_FAC_MAX = 10.0; /* ... and grows at most 10x */
static const double CTRL_BETA = 0.04;    /* weight of the previous error: damps step oscillations */
static const double CTRL_ERR_FLOOR = 1e-4; /* remembered error never below this (no runaway growth) */
/* The first step into a fast decay (mrc__ode_limit_stiff) at this fraction of the stability
 * boundary: h*lambda = 1.32 for Dormand-Prince. In the crashes of bench_floor every first attempt
 * after a reversal at this fraction passed (errors 0.05 to 0.7), where the controller's step had
 * left the stability region 5 to 10 times over and 2 to 3 attempts were rejected per reversal. */
static const double CTRL_STIFF_START = 0.4;

static const mrc__ode_method *ode_method_of(int id);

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
  const mrc__ode_method *m;
  int rc;
  ode_defaults(&d);
  rc = mrc__options_read(&o, &d, sizeof o, MRC__ODE_OPTIONS_V1_SIZE, opt, "mrc_ode_options", err);
  if (rc != MRC_OK) return rc;
  if (o.method == MRC_METHOD_RK45_HYST)
    return mrc__fail(err, MRC_ERR_METHOD, "method RK45_HYST (id %d) is a crash-run formulation (mrc_sim_run), not "
                                          "an integration method", o.method);
  m = ode_method_of(o.method);
  if (m == NULL) return mrc__fail(err, MRC_ERR_METHOD, "method id %d is not an mrc_method", o.method);
  /* rtol >= 1 lets the error equal the solution: no digit correct (often a percentage) */
  if (!mrc__finite(o.rtol) || o.rtol < 0.0 || o.rtol >= 1.0)
    return mrc__fail(err, MRC_ERR_VALUE, "rtol = %g must be >= 0 and < 1 (a relative error, not a percentage)", o.rtol);
  if (!mrc__finite(o.atol) || o.atol < 0.0)
    return mrc__fail(err, MRC_ERR_VALUE, "atol = %g must be finite and >= 0", o.atol);
  if (m->error_order > 0 && o.rtol == 0.0 && o.atol == 0.0)
    return mrc__fail(err, MRC_ERR_VALUE, "rtol and atol are both 0: no error test is possible");
  if (!mrc__finite(o.h) || o.h < 0.0)
    return mrc__fail(err, MRC_ERR_VALUE, "h = %g must be finite and >= 0", o.h);
  if (m->error_order == 0 && o.h == 0.0)
    return mrc__fail(err, MRC_ERR_VALUE, "%s needs its fixed step: h must be > 0", m->name);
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
/* The stepper of a method id; NULL for an id that is not an integration method. */
static const mrc__ode_method *ode_method_of(int id) {
  static const mrc__ode_method *const table[] = {&mrc__rk4_method, &mrc__dopri5_method, &mrc__rodas_method,
                                                        &mrc__auto_method};
  size_t i;
  for (i = 0; i < sizeof table / sizeof table[0]; ++i)
    if (table[i]->id == id) return table[i];
  return NULL;
}

/* Bytes of the one block holding an integrator for n components with method m: the struct, then
 * y, y_prev, y_new, y_stage, the error mask's weights and two stage sets, then the method's work doubles and its indices
 * (size_t, last, so that every double array stays aligned). 0 if it would overflow. */
static size_t ode_block_bytes(size_t n, const mrc__ode_method *m) {
  const size_t arrays = 5 + 2 * m->stages;
  const size_t cap = ((size_t)-1 - sizeof(mrc_ode)) / 2;
  size_t doubles, extra_doubles = 0, indices = 0;
  if (n > cap / sizeof(double) / arrays) return 0;
  doubles = arrays * n;
  if (m->work_size != NULL && !m->work_size(n, &extra_doubles, &indices)) return 0;
  if (extra_doubles > cap / sizeof(double) - doubles) return 0;
  doubles += extra_doubles;
  if (indices > (cap - doubles * sizeof(double)) / sizeof(size_t)) return 0;
  return sizeof(mrc_ode) + doubles * sizeof(double) + indices * sizeof(size_t);
}

/* Lays the integrator out in zeroed memory of ode_block_bytes(n, method) bytes. */
static mrc_ode *ode_place(void *mem, size_t n, const mrc_ode_options *o, const mrc_allocator *a) {
  mrc_ode *ode = (mrc_ode *)mem;
  const mrc__ode_method *m = ode_method_of(o->method);
  size_t s, j, extra = 0, indices = 0;
  double *p;
  ode->alloc = *a;
  ode->n = n;
  ode->method = m;
  ode->opt = *o;
  ode->hmax = o->hmax > 0.0 ? o->hmax : HUGE_VAL;
  ode->hmin = o->hmin;
  ode->kend = (int)m->stages - 1;
  ode->adaptive = m->error_order > 0;
  /* The PI controller's exponent of the current error is 1/(q+1) - 0.75 beta, q the order of the
   * error estimate (Dormand-Prince 4, RODAS 3). */
  ode->ctrl_alpha = ode->adaptive ? 1.0 / (double)(m->error_order + 1) - 0.75 * CTRL_BETA : 0.0;
  p = (double *)(void *)(ode + 1);
  ode->y = p;
  ode->y_prev = p + n;
  ode->y_new = p + 2 * n;
  ode->y_stage = p + 3 * n;
  ode->err_w = p + 4 * n;
  p += 5 * n;
  for (s = 0; s < 2; ++s)
    for (j = 0; j < m->stages; ++j, p += n) ode->k[s][j] = p;
  if (m->work_size != NULL) (void)m->work_size(n, &extra, &indices);
  if (m->place != NULL) m->place(ode, p, (size_t *)(void *)(p + extra));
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
  bytes = ode_block_bytes(n, ode_method_of(o.method));
  if (bytes == 0) return MRC_ERR_NOMEM;
  if (mrc__allocator_init(&a, alloc) != MRC_OK) return MRC_ERR_ARG;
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
  *bytes = ode_block_bytes(n, ode_method_of(o.method));
  if (*bytes == 0) return mrc__fail(err, MRC_ERR_NOMEM, "n = %zu components is too many", n);
  return MRC_OK;
}

mrc_ode *mrc__ode_place(void *mem, size_t n, const mrc_ode_options *opt) {
  mrc_ode_options o;
  mrc_allocator none;
  if (mem == NULL || ode_options_read(opt, &o, NULL) != MRC_OK) return NULL;
  memset(mem, 0, ode_block_bytes(n, ode_method_of(o.method)));
  /* The owner frees the memory; mrc_ode_free must not be called on a placed integrator. */
  none.alloc = NULL;
  none.free = NULL;
  none.ctx = NULL;
  return ode_place(mem, n, &o, &none);
}

/* Freeing cannot fail; called from inside one of the integrator's own callbacks (busy), it does
 * nothing rather than free the memory the step in progress is using: free it after the call that
 * runs the callback has returned. */
void mrc_ode_free(mrc_ode *ode) {
  if (ode != NULL && !ode->busy && ode->alloc.free != NULL) {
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

/* The step-size floor at time t of a step toward t_stop: the user's hmin, and never below the
 * round-off level of t nor 1e-14 of the span t_stop - t left to cover (nothing for t_stop = +inf).
 * The span's part is what makes a floor near t = 0, where 1e-14 |t| is none: without it a stiff
 * explicit integration from t0 = 0 takes steps of 1e-309 s (subnormal) until max_steps, where a
 * step of 1e-14 of the span could only cover it in 1e14 steps, far more than max_steps allows. */
static inline double ode_hmin(const mrc_ode *ode, double t, double t_stop) {
  const double span = t_stop - t;
  double roundoff = MRC__ROUNDOFF_STEP * fabs(t);
  if (span <= DBL_MAX && MRC__ROUNDOFF_STEP * span > roundoff) roundoff = MRC__ROUNDOFF_STEP * span;
  return ode->hmin > roundoff ? ode->hmin : roundoff;
}

/* A failed step is at its floor when it is within this fraction above the floor: the rounded step
 * t_new - t of a step planned at the floor exceeds it by up to an ulp of t, about 2 % of the
 * round-off floor 1e-14 |t|. */
static const double ODE_FLOOR_SLACK = 1.0 / 16.0;

static int ode_fail_max_steps(mrc_ode *ode) {
  return mrc__fail(ode->err, MRC_ERR_MAX_STEPS, "max_steps = %" PRId64 " step attempts used up at t = %.12g",
                   ode->opt.max_steps, ode->t);
}

/* ---- step planning ------------------------------------------------------------------------- */
/* Chooses the step from t toward t_stop given the wanted size h. The last step before t_stop lands
 * on it exactly; a remainder that would leave a sliver is absorbed by stretching the step by at
 * most 1% (adaptive only: a fixed step is never lengthened beyond round-off) or split into two
 * equal steps. A fixed step lands on its grid. Returns 1 when the step was shortened below h. */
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
  *t_new = ode->adaptive ? t + h : ode->grid_t0 + (double)(ode->grid_k + 1) * h;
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
  ode->stat[MRC_STAT_ACCEPTED]++;
  if (ode->method->accepted != NULL) ode->method->accepted(ode);
}

/* ---- the step loop ------------------------------------------------------------------------- */
/* The next step after an accepted one of size hstep with error norm errnorm <= 1. PI controller:
 * h_new = h * safety * err^-alpha * err_prev^beta, within [0.2, 10], never larger right after a
 * rejection; a step shortened to land on t_stop says nothing against the size h_wanted it replaced. */
static double ode_next_step(mrc_ode *ode, double hstep, double t_new, double t_stop, double errnorm, double h_wanted,
                            int shortened) {
  double fac, h_new, floor_h;
  if (errnorm > 0.0) {
    const double log_err = log(errnorm);
    fac = CTRL_SAFETY * exp(CTRL_BETA * ode->log_err_prev - ode->ctrl_alpha * log_err);
    ode->log_err_prev = errnorm > CTRL_ERR_FLOOR ? log_err : log(CTRL_ERR_FLOOR);
  } else {
    fac = CTRL_FAC_MAX;
    ode->log_err_prev = log(CTRL_ERR_FLOOR);
  }
  if (fac > CTRL_FAC_MAX) fac = CTRL_FAC_MAX;
  if (fac < CTRL_FAC_MIN) fac = CTRL_FAC_MIN;
  if (ode->rejected && fac > 1.0) fac = 1.0; /* just failed: do not grow again at once */
  h_new = hstep * fac;
  if (shortened && !ode->rejected && h_new < h_wanted) h_new = h_wanted;
  floor_h = t_new < t_stop ? ode_hmin(ode, t_new, t_stop) : ode_hmin(ode, t_new, HUGE_VAL);
  if (h_new < floor_h) h_new = floor_h;
  if (h_new > ode->hmax) h_new = ode->hmax;
  if (!(h_new > 0.0)) h_new = hstep; /* a subnormal step times 0.2: keep a positive step */
  if (!(h_new <= DBL_MAX)) h_new = DBL_MAX; /* a step near DBL_MAX times 10: keep a finite step */
  return h_new;
}

/* The status of a failed attempt (outcome out) that cannot be retried. */
static int ode_fail_code(int out) {
  return out == OUT_NONFINITE ? MRC_ERR_NONFINITE : out == OUT_SINGULAR ? MRC_ERR_SINGULAR : MRC_ERR_STEP_UNDERFLOW;
}

/* A fixed-step method cannot retry a failed attempt smaller: the step ends with its cause. */
static int ode_fail_fixed(mrc_ode *ode, int out, double hstep) {
  char why[160];
  ode_why_text(ode, why, sizeof why);
  if (out == OUT_REJECT)
    return mrc__fail(ode->err, MRC_ERR_CALLBACK,
                     "%s, in the %s step from t = %.12g (h = %.6g); a fixed-step method cannot retry with a smaller "
                     "step",
                     why, ode->method->name, ode->t, hstep);
  return mrc__fail(ode->err, ode_fail_code(out), "%s, in the %s step from t = %.12g (h = %.6g)", why,
                   ode->method->name, ode->t, hstep);
}

/* One accepted step toward t_stop: attempts of the method until one passes (errnorm <= 1), then
 * the next step size. An attempt that fails (failed error test, a callback asking for a smaller
 * step, a non-finite value, a singular stage matrix) is retried smaller by an adaptive method
 * (the last three carry no error information and get the largest reduction, 1/5). The step is at
 * its floor when the failed attempt was no longer than the floor (hmin or 1e-14 |t|) within
 * ODE_FLOOR_SLACK, or when the next attempt could not be shorter in floating point (t + h rounds
 * to t or to the same end time): then the step ends at once with the status of the cause
 * (NONFINITE, SINGULAR, else STEP_UNDERFLOW). A step of length 0 is never attempted. */
static int ode_step_loop(mrc_ode *ode, double t_stop) {
  const double h_wanted = ode->h;
  double h = h_wanted;
  char why[160];
  if (ode->adaptive) {
    const double floor_h = ode_hmin(ode, ode->t, t_stop);
    if (h < floor_h && floor_h <= ode->hmax) h = floor_h; /* no step below the floor but a landing */
  }
  for (;;) {
    double hstep, t_new, errnorm = 0.0, fac, floor_h, next;
    int shortened, out;
    if (ode->stat[MRC_STAT_STEPS] >= ode->opt.max_steps) return ode_fail_max_steps(ode);
    shortened = ode_plan(ode, h, t_stop, &hstep, &t_new);
    if (!(t_new > ode->t) || !(hstep > 0.0) || (!ode->adaptive && t_new != t_stop && hstep < MRC__ROUNDOFF_STEP * fabs(ode->t)))
      return mrc__fail(ode->err, MRC_ERR_STEP_UNDERFLOW,
                       "the step h = %.6g does not advance the time beyond the round-off level at t = %.12g", h, ode->t);
    ode->stat[MRC_STAT_STEPS]++;
    out = ode->method->attempt(ode, hstep, t_new, &errnorm);
    if (out == OUT_ABORT) {
      ode->stat[MRC_STAT_REJECTED]++;
      ode_why_text(ode, why, sizeof why);
      return mrc__fail(ode->err, MRC_ERR_CALLBACK, "%s, in the step from t = %.12g (h = %.6g)", why, ode->t, hstep);
    }
    if (out == OUT_OK && errnorm <= 1.0) {
      if (ode->adaptive) {
        const double h_new = ode_next_step(ode, hstep, t_new, t_stop, errnorm, h_wanted, shortened);
        ode->rejected = 0;
        ode_accept(ode, hstep, t_new);
        ode->h = h_new;
      } else {
        ode_accept(ode, hstep, t_new);
        if (shortened || t_new == t_stop) {
          ode->grid_t0 = t_new; /* a landing or split step restarts the grid at the new time */
          ode->grid_k = 0;
        } else {
          ode->grid_k++;
        }
      }
      return MRC_OK;
    }
    ode->stat[MRC_STAT_REJECTED]++;
    if (!ode->adaptive) return ode_fail_fixed(ode, out, hstep);
    ode->rejected = 1;
    if (out == OUT_OK) {
      ode->why = WHY_ERROR_TEST;
      ode->why_err = errnorm;
      fac = CTRL_SAFETY * exp(-ode->ctrl_alpha * log(errnorm)); /* errnorm > 1 (or +inf) here */
      if (fac < CTRL_FAC_MIN) fac = CTRL_FAC_MIN;
    } else {
      fac = CTRL_FAC_MIN;
    }
    floor_h = ode_hmin(ode, ode->t, t_stop);
    h = hstep * fac;
    if (h < floor_h) h = floor_h;
    next = (ode->t + h) - ode->t; /* the step the next attempt would take */
    if (hstep <= (1.0 + ODE_FLOOR_SLACK) * floor_h || !(next > 0.0) || !(next < hstep)) {
      ode_why_text(ode, why, sizeof why);
      return mrc__fail(ode->err, ode_fail_code(out),
                       "at t = %.12g the step could not be reduced below h = %.3g (minimum %.3g): %s", ode->t, hstep,
                       floor_h, why);
    }
  }
}

/* ---- the first step ------------------------------------------------------------------------ */
/* Whether component i enters the error norm (every one unless a mask is set). */
static inline int ode_in_norm(const mrc_ode *ode, size_t i) { return !ode->err_masked || ode->err_w[i] != 0.0; }

/* The RMS norm sqrt((1/n) sum (x_i/sc_i)^2), sc_i = atol + rtol |y0_i| (a zero scale gives no
 * length information: skipped; with an error mask, over the controlled components only), and in *ln its logarithm, which stays finite when the norm
 * overflows (|f|/tol beyond 1e154): each term is then taken relative to the largest, in
 * logarithms. *ln is -inf when every term is 0. */
static double ode_norm(const mrc_ode *ode, const double *x, const double *y0, double *ln) {
  const size_t n = ode->n;
  double sum = 0.0, lmax = -HUGE_VAL;
  size_t i;
  const double count = ode->err_masked ? ode->err_count : (double)n;
  for (i = 0; i < n; ++i) {
    const double sc = ode->opt.atol + ode->opt.rtol * fabs(y0[i]);
    if (sc > 0.0 && ode_in_norm(ode, i)) sum += (x[i] / sc) * (x[i] / sc);
  }
  if (sum <= DBL_MAX) {
    const double norm = sqrt(sum / count);
    *ln = log(norm);
    return norm;
  }
  for (i = 0; i < n; ++i) {
    const double sc = ode->opt.atol + ode->opt.rtol * fabs(y0[i]);
    if (sc > 0.0 && x[i] != 0.0 && ode_in_norm(ode, i) && log(fabs(x[i])) - log(sc) > lmax)
      lmax = log(fabs(x[i])) - log(sc);
  }
  sum = 0.0;
  for (i = 0; i < n; ++i) {
    const double sc = ode->opt.atol + ode->opt.rtol * fabs(y0[i]);
    if (sc > 0.0 && x[i] != 0.0 && ode_in_norm(ode, i)) sum += exp(2.0 * (log(fabs(x[i])) - log(sc) - lmax));
  }
  *ln = lmax + 0.5 * log(sum / count);
  return HUGE_VAL;
}

/* Hairer's starting step (Solving ODEs I, II.4): h0 = 0.01 ||y0||/||f0||, corrected by a
 * difference estimate of the second derivative from one explicit Euler trial so that
 * h^p max(||f0||, ||y''||) is about 0.01, p the order of the method (5 for Dormand-Prince, 4 for
 * RODAS). Norms are the RMS norms of the error test. When a norm overflows (y' = 1e150 from y = 0
 * at atol 1e-9), the same formulas are evaluated in logarithms, so the step is still finite and
 * positive instead of 0. */
static int ode_initial_step(mrc_ode *ode, double *h_out) {
  const size_t n = ode->n;
  const double t0 = ode->t;
  const double *y0 = ode->y;
  const double *f0 = ode->k[ode->cur][ode->kend];
  double *y1 = ode->y_stage, *f1 = ode->k[ode->cur ^ 1][1];
  double d0, d1, d2, ln_d0, ln_d1, ln_d2, dmax, ln_dmax, h0, h1;
  size_t i;
  int out;
  d0 = ode_norm(ode, y0, y0, &ln_d0);
  d1 = ode_norm(ode, f0, y0, &ln_d1);
  if (d0 < 1e-5 || d1 < 1e-5)
    h0 = 1e-6;
  else if (d0 <= DBL_MAX && d1 <= DBL_MAX)
    h0 = 0.01 * d0 / d1;
  else
    h0 = exp(log(0.01) + ln_d0 - ln_d1);
  if (h0 > ode->hmax) h0 = ode->hmax;
  if (!(h0 <= DBL_MAX)) h0 = DBL_MAX;
  for (i = 0; i < n; ++i) y1[i] = y0[i] + h0 * f0[i];
  out = mrc__ode_eval(ode, t0 + h0, y1, f1);
  if (out == OUT_ABORT) return out;
  if (out != OUT_OK) {
    /* The trial point is unusable; start from h0 and let the error test take over. */
    *h_out = h0;
    return OUT_OK;
  }
  for (i = 0; i < n; ++i) y1[i] = f1[i] - f0[i];
  d2 = ode_norm(ode, y1, y0, &ln_d2);
  if (mrc__ode_first_nonfinite(y1, n) < n) {
    /* the difference of two finite derivatives overflowed: halve it first */
    for (i = 0; i < n; ++i) y1[i] = 0.5 * f1[i] - 0.5 * f0[i];
    (void)ode_norm(ode, y1, y0, &ln_d2);
    ln_d2 += log(2.0);
    d2 = HUGE_VAL;
  }
  d2 /= h0;
  ln_d2 -= log(h0);
  dmax = d1 > d2 ? d1 : d2;
  ln_dmax = ln_d1 > ln_d2 ? ln_d1 : ln_d2;
  if (dmax <= 1e-15)
    h1 = h0 * 1e-3 > 1e-6 ? h0 * 1e-3 : 1e-6;
  else if (dmax <= DBL_MAX)
    h1 = pow(0.01 / dmax, 1.0 / (double)ode->method->order);
  else
    h1 = exp((log(0.01) - ln_dmax) / (double)ode->method->order);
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
  if (ode->method->start != NULL) ode->method->start(ode);
  if (!ode->adaptive) {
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
    floor_h = ode_hmin(ode, t0, HUGE_VAL); /* the span is not known yet: the first step raises it */
    if (h < floor_h) h = floor_h;
    if (h > ode->hmax) h = ode->hmax;
    if (!(h > 0.0)) h = DBL_MIN; /* only at t0 = 0 without hmin, for an estimate below every double */
    ode->h = h;
  }
  ode->ready = 1;
  return MRC_OK;
}

/* Calls that change the integrator are refused while it is busy: from inside one of its own
 * callbacks they would pull the state, stages or step size from under the step in progress. */
static int ode_refuse_busy(mrc_ode *ode, const char *what) {
  return mrc__fail(ode->err, MRC_ERR_STATE,
                   "%s called while the integrator is in use (from inside one of its own callbacks, at t = %.12g)",
                   what, ode->t);
}

int mrc_ode_init(mrc_ode *ode, mrc_rhs_fn f, void *user, double t0, const double *y0) {
  int rc;
  if (ode == NULL) return MRC_ERR_NULL;
  if (ode->busy) return ode_refuse_busy(ode, "mrc_ode_init");
  ode->busy = 1;
  rc = ode_start(ode, f, user, t0, y0, ode->opt.h, ode->opt.hmin);
  ode->busy = 0;
  return rc;
}

int mrc__ode_restart(mrc_ode *ode, mrc_rhs_fn f, void *user, double t0, const double *y0, double h0, double hmin) {
  int rc;
  if (ode == NULL) return MRC_ERR_NULL;
  if (ode->busy) return ode_refuse_busy(ode, "a restart");
  if (!ode->adaptive) return mrc__fail(ode->err, MRC_ERR_METHOD, "a restart with a first step needs an adaptive method");
  if (!(mrc__finite(h0) && h0 >= 0.0) || !(mrc__finite(hmin) && hmin >= 0.0))
    return mrc__fail(ode->err, MRC_ERR_VALUE, "first step h0 = %g and floor hmin = %g must be finite and >= 0", h0, hmin);
  ode->busy = 1;
  rc = ode_start(ode, f, user, t0, y0, h0, hmin);
  ode->busy = 0;
  return rc;
}

void mrc__ode_limit_stiff(mrc_ode *ode, double lambda) {
  const double b = ode->method->stability != NULL ? ode->method->stability(ode) : 0.0;
  double cap;
  if (!ode->adaptive || !(b > 0.0) || !(lambda > 0.0 && lambda < HUGE_VAL)) return;
  cap = CTRL_STIFF_START * b / lambda; /* the step loop keeps any step above its floor */
  if (ode->h > cap) ode->h = cap;
}

int mrc__ode_resume(mrc_ode *ode, double t, const double *y) {
  size_t i;
  int out;
  char why[160];
  if (ode == NULL || y == NULL) return MRC_ERR_NULL;
  if (ode->busy) return ode_refuse_busy(ode, "a resume");
  if (!ode->ready) return mrc__fail(ode->err, MRC_ERR_STATE, "mrc_ode_init has not succeeded");
  if (!mrc__finite(t)) return mrc__fail(ode->err, MRC_ERR_VALUE, "resume time t = %g is not finite", t);
  for (i = 0; i < ode->n; ++i)
    if (!mrc__finite(y[i]))
      return mrc__fail(ode->err, MRC_ERR_VALUE, "resumed state component %zu = %g is not finite", i, y[i]);
  ode->busy = 1;
  ode->has_step = 0;
  /* the controller's growth was for a smooth continuation, which the event ended: the first
   * step after it is no longer than the step that led to it */
  if (ode->adaptive && ode->h_last > 0.0 && ode->h > ode->h_last) ode->h = ode->h_last;
  ode->t = t;
  ode->t_prev = t;
  ode->h_last = 0.0;
  ode->grid_t0 = t;
  ode->grid_k = 0;
  memcpy(ode->y, y, ode->n * sizeof(double));
  memcpy(ode->y_prev, y, ode->n * sizeof(double));
  /* the one evaluation: the next step's first stage (and the current derivative) */
  out = mrc__ode_eval(ode, t, ode->y, ode->k[ode->cur][ode->kend]);
  if (out != OUT_OK) {
    ode->ready = 0;
    ode->busy = 0;
    ode_why_text(ode, why, sizeof why);
    return mrc__fail(ode->err, out == OUT_NONFINITE ? MRC_ERR_NONFINITE : MRC_ERR_CALLBACK,
                     "%s, evaluating the derivative at the resumed state at t = %.12g", why, t);
  }
  memcpy(ode->k[ode->cur ^ 1][0], ode->k[ode->cur][ode->kend], ode->n * sizeof(double));
  if (ode->method->start != NULL) ode->method->start(ode);
  if (ode->adaptive && ode->h > ode->hmax) ode->h = ode->hmax;
  ode->busy = 0;
  return MRC_OK;
}

int mrc__ode_set_outputs(mrc_ode *ode, const unsigned char *is_output) {
  size_t i, nd = 0, m;
  if (ode == NULL) return MRC_ERR_NULL;
  if (ode->busy) return ode_refuse_busy(ode, "setting the outputs");
  if (ode->order == NULL) return MRC_OK; /* a method without a stage matrix */
  for (i = 0; i < ode->n; ++i)
    if (is_output == NULL || !is_output[i]) ode->order[nd++] = i;
  for (i = 0, m = nd; i < ode->n; ++i)
    if (is_output != NULL && is_output[i]) ode->order[m++] = i;
  ode->nd = nd;
  ode->jac_valid = 0;
  return MRC_OK;
}

int mrc__ode_set_error_mask(mrc_ode *ode, const unsigned char *in_norm) {
  size_t i, count = 0;
  if (ode == NULL) return MRC_ERR_NULL;
  if (ode->busy) return ode_refuse_busy(ode, "setting the error mask");
  if (in_norm == NULL) {
    ode->err_masked = 0;
    return MRC_OK;
  }
  for (i = 0; i < ode->n; ++i) count += in_norm[i] != 0;
  if (count == 0) return mrc__fail(ode->err, MRC_ERR_VALUE, "the error mask leaves no component in the error norm");
  for (i = 0; i < ode->n; ++i) ode->err_w[i] = in_norm[i] != 0 ? 1.0 : 0.0;
  ode->err_count = (double)count;
  ode->err_masked = count < ode->n;
  return MRC_OK;
}

int mrc_ode_step(mrc_ode *ode, double t_stop) {
  int rc;
  if (ode == NULL) return MRC_ERR_NULL;
  if (ode->busy) return ode_refuse_busy(ode, "mrc_ode_step");
  if (!ode->ready) return mrc__fail(ode->err, MRC_ERR_STATE, "mrc_ode_init has not succeeded");
  if (!(t_stop > ode->t))
    return mrc__fail(ode->err, MRC_ERR_ARG, "t_stop = %.12g is not after the current time t = %.12g", t_stop, ode->t);
  ode->busy = 1;
  rc = ode_step_loop(ode, t_stop);
  ode->busy = 0;
  return rc;
}

int mrc_ode_evolve(mrc_ode *ode, double t_out, double *y) {
  if (ode == NULL) return MRC_ERR_NULL;
  if (ode->busy) return ode_refuse_busy(ode, "mrc_ode_evolve");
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
 * with r1 = y_prev, r2 = y - y_prev, and r3, r4 (and r5 when the table's dense_blocks is 5) from
 * the stepper. For the explicit methods r3 = h f_prev - r2 and r4 = r2 - h f - r3: with r5 = 0
 * this is the cubic Hermite interpolant through (y, f) at both ends (RK4); Dormand-Prince adds
 * r5 = h sum_j d_j k_j, which raises the interpolant to fourth order. RODAS's continuous extension
 * has the same shape with r5 = 0 and its own r3, r4 (combinations of its stages), so one saved
 * layout of 4 or 5 blocks serves every method. */
static inline double dense_theta(double t_prev, double t_cur, double t) {
  const double span = t_cur - t_prev;
  return span > 0.0 ? (t - t_prev) / span : 0.0;
}

static inline double dense_poly(double r1, double r2, double r3, double r4, double r5, double th) {
  const double th1 = 1.0 - th;
  return r1 + th * (r2 + th1 * (r3 + th * (r4 + th1 * r5)));
}

/* The interpolant's value, or, where its coefficients overflow (states and h f near DBL_MAX: then
 * 0 * inf and inf - inf make a NaN even at the step's ends), the chord between the ends y0 = r1
 * and y1, which is finite for every accepted step: the dense output is never NaN. */
static inline double dense_value(double r1, double r2, double r3, double r4, double r5, double th, double y1) {
  const double v = dense_poly(r1, r2, r3, r4, r5, th);
  double chord;
  if (mrc__finite(v)) return v;
  if (th <= 0.0) return r1;
  if (th >= 1.0) return y1;
  chord = r1 + th * r2;
  return mrc__finite(chord) ? chord : (1.0 - th) * r1 + th * y1;
}

/* The coefficients of component i of the last accepted step (r[4] = 0 for a 4-block method). */
static inline void dense_coefs(const mrc_ode *ode, size_t i, double *r) {
  r[0] = ode->y_prev[i];
  r[1] = ode->y[i] - ode->y_prev[i];
  r[4] = 0.0;
  ode->method->dense_coefs(ode, i, r);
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
    y[i] = dense_value(r[0], r[1], r[2], r[3], r[4], th, ode->y[i]);
  }
  /* the ends exactly: y_prev + (y - y_prev) cancels to 0 for a state of 1e-160 after one of 3 */
  if (th >= 1.0) memcpy(y, ode->y, ode->n * sizeof(double));
  if (th <= 0.0) memcpy(y, ode->y_prev, ode->n * sizeof(double));
  return MRC_OK;
}

/* Saved layout: [t_prev, t, r1..r4 (n each), r5 (methods with 5 blocks: Dormand-Prince)]. */
size_t mrc__ode_dense_size(const mrc_ode *ode) {
  if (ode == NULL) return 0;
  return 2 + ode->method->dense_blocks * ode->n;
}

int mrc__ode_last_step_dopri5(const mrc_ode *ode) {
  return ode->method == &mrc__dopri5_method || (ode->method == &mrc__auto_method && !ode->sw_dense_stiff);
}

void mrc__ode_dense_save(const mrc_ode *ode, double *buf) {
  const size_t n = ode->n;
  const size_t blocks = ode->method->dense_blocks;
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
  /* Dormand-Prince's steps in one pass, AUTO's explicit ones too (the same stages in the same
   * slots) */
  if (mrc__ode_last_step_dopri5(ode)) {
    mrc__dopri5_dense_save(ode, buf + 2);
    return;
  }
  for (i = 0; i < n; ++i) {
    dense_coefs(ode, i, r);
    for (b = 0; b < blocks; ++b) buf[2 + b * n + i] = r[b];
  }
}

void mrc__ode_dense_eval(int method, size_t n, const double *buf, double t, double *y) {
  const double th = dense_theta(buf[0], buf[1], t);
  const double *r1 = buf + 2, *r2 = r1 + n, *r3 = r2 + n, *r4 = r3 + n;
  const mrc__ode_method *m = ode_method_of(method);
  size_t i;
  if (m != NULL && m->dense_blocks == 5) {
    const double *r5 = r4 + n;
    for (i = 0; i < n; ++i) y[i] = dense_value(r1[i], r2[i], r3[i], r4[i], r5[i], th, r1[i] + r2[i]);
  } else {
    for (i = 0; i < n; ++i) y[i] = dense_value(r1[i], r2[i], r3[i], r4[i], 0.0, th, r1[i] + r2[i]);
  }
}

void mrc__ode_dense_eval_some(int method, size_t n, const double *buf, double t, const size_t *idx, size_t m,
                              double *y) {
  const double th = dense_theta(buf[0], buf[1], t);
  const double *r1 = buf + 2, *r2 = r1 + n, *r3 = r2 + n, *r4 = r3 + n, *r5 = r4 + n;
  const mrc__ode_method *me = ode_method_of(method);
  const int five = me != NULL && me->dense_blocks == 5;
  size_t j;
  for (j = 0; j < m; ++j) {
    const size_t i = idx[j];
    y[i] = dense_value(r1[i], r2[i], r3[i], r4[i], five ? r5[i] : 0.0, th, r1[i] + r2[i]);
  }
}

double mrc__ode_dense_rate(int method, size_t n, const double *buf, double t, const size_t *idx, const double *coef,
                           size_t m) {
  const double span = buf[1] - buf[0];
  const double th = dense_theta(buf[0], buf[1], t), th1 = 1.0 - th;
  const double *r2 = buf + 2 + n, *r3 = r2 + n, *r4 = r3 + n, *r5 = r4 + n;
  const mrc__ode_method *me = ode_method_of(method);
  const int five = me != NULL && me->dense_blocks == 5;
  double sum = 0.0;
  size_t j;
  if (!(span > 0.0)) return 0.0;
  for (j = 0; j < m; ++j) {
    const size_t i = idx[j];
    /* d/dtheta of r1 + th (r2 + th1 (r3 + th (r4 + th1 r5))), inside out */
    const double c5 = five ? r5[i] : 0.0;
    const double C = r4[i] + th1 * c5, dC = -c5;
    const double B = r3[i] + th * C, dB = C + th * dC;
    const double A = r2[i] + th1 * B, dA = -B + th1 * dB;
    sum += coef[j] * (A + th * dA);
  }
  return sum / span;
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
