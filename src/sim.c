/* sim.c -- a crash run of a finalised network, as a handful of stages: open (options read by the
 * one options helper, the formulation, the integrator, the working set and the result), start
 * (initial state and values), step (one accepted step of the integrator, its step-end values read
 * from the integrator's own last evaluation, its dense output built only if the step is searched),
 * events (the formulation's switching functions located on the dense output; the step ends there
 * and the integration continues from the switched state), samples (stored from the dense output),
 * peaks and monitors (peaks.c), the work-energy check, and finish (results). The network is seen
 * only through its run interface (net_run.h) and the integrator through ode_impl.h. */
#include "sim_impl.h"
#include "net_jac.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* ---- options -------------------------------------------------------------------------------- */

/* The first version of mrc_sim_options ends with `peaks`; fields appended later take their
 * defaults when a caller compiled against an older header passes its smaller struct. */
#define SIM_OPTIONS_V1_SIZE (offsetof(mrc_sim_options, peaks) + sizeof(int64_t))

static void sim_defaults(mrc_sim_options *o) {
  memset(o, 0, sizeof *o);
  o->size = sizeof *o;
  (void)mrc_ode_options_init(&o->ode, sizeof o->ode);
  o->t_end = 1.0;
  o->sample_dt = 1e-3;
  o->peaks = MRC_PEAKS_ALL;
  o->formulation = MRC_FORMULATION_PLAIN;
}

int mrc_sim_options_init(mrc_sim_options *o, size_t size) {
  mrc_sim_options d;
  sim_defaults(&d);
  return mrc__options_init(o, size, &d, sizeof d, SIM_OPTIONS_V1_SIZE);
}

/* The caller's options (any size from the first version's up) over the defaults, into *dst. */
static int sim_options_read(mrc_net *net, const mrc_sim_options *o, mrc_sim_options *dst) {
  mrc_sim_options d;
  sim_defaults(&d);
  return mrc__options_read(dst, &d, sizeof d, SIM_OPTIONS_V1_SIZE, o, "mrc_sim_options", mrc__net_errbuf(net));
}

static int sim_check_options(mrc_net *net, mrc_sim_options *o) {
  char *err = mrc__net_errbuf(net);
  if (!(mrc__finite(o->t_end) && o->t_end > 0.0))
    return mrc__fail(err, MRC_ERR_VALUE, "end time t_end = %g s must be finite and > 0", o->t_end);
  if (!(mrc__finite(o->sample_dt) && o->sample_dt >= 0.0))
    return mrc__fail(err, MRC_ERR_VALUE, "sampling interval %g s must be finite and >= 0", o->sample_dt);
  if (o->n_monitors > 0 && o->monitor == NULL)
    return mrc__fail(err, MRC_ERR_NULL, "n_monitors = %zu but the monitor function is NULL", o->n_monitors);
  if (o->n_monitors > ((size_t)1 << 24))
    return mrc__fail(err, MRC_ERR_RANGE, "n_monitors = %zu is too many", o->n_monitors);
  if (o->ode.method == MRC_METHOD_RK45_HYST) {
    /* the compatible alias: RK45 with the hysteresis formulation */
    o->ode.method = MRC_METHOD_RK45;
    o->formulation = MRC_FORMULATION_HYSTERESIS;
  }
  return MRC_OK;
}

int mrc__sim_options_read(mrc_net *net, const mrc_sim_options *o, mrc_sim_options *dst) {
  const int rc = sim_options_read(net, o, dst);
  return rc != MRC_OK ? rc : sim_check_options(net, dst);
}

static int sample_count(double t_end, double dt, size_t *ns) {
  double k;
  if (dt == 0.0) {
    *ns = 0;
    return MRC_OK;
  }
  k = floor(t_end / dt * (1.0 + 1e-12));
  if (!(k < 1e8)) return MRC_ERR_RANGE;
  *ns = (size_t)k + 1;
  if (k * dt < t_end * (1.0 - 1e-12)) (*ns)++;
  return MRC_OK;
}

static double sample_time(const mrc__run *R, size_t j) {
  return j + 1 == R->ns ? R->o.t_end : (double)j * R->o.sample_dt;
}

/* ---- open and close ------------------------------------------------------------------------- */

/* The working set: one block of doubles, the watch list and the flags in its tail. */
static int run_alloc(mrc__run *R) {
  const size_t nq = R->nq, nidx = (nq * sizeof(size_t) + sizeof(double) - 1) / sizeof(double);
  const size_t nwork = 9 * R->n + 2 * R->dsize + 2 * R->ndata + 4 * nq + 2 * R->nsw + 2 * R->nm + 2 * nidx + 2 * nq;
  double *p;
  R->work = (double *)mrc__calloc(mrc__net_allocator(R->net), nwork, sizeof(double));
  if (R->work == NULL) return MRC_ERR_NOMEM;
  p = R->work;
  R->y = p, p += R->n;
  R->ytmp = p, p += R->n;
  R->dtmp = p, p += R->n;
  R->ring = p, p += 2 * R->dsize;
  R->pol = p, p += 6 * R->n;
  R->data[0] = p, p += R->ndata;
  R->data[1] = p, p += R->ndata;
  R->g = p, p += nq;
  R->gs = p, p += nq;
  R->best = p, p += nq;
  R->best_t = p, p += nq;
  R->gsw = p, p += R->nsw;
  R->sw_ext = p, p += R->nsw;
  R->gm = p, p += R->nm;
  R->gm_prev = p, p += R->nm;
  R->watch = (size_t *)(void *)p, p += nidx;
  R->rate_idx = (size_t *)(void *)p, p += nidx;
  R->pending = (int *)(void *)p, p += nq; /* nq doubles hold nq ints */
  R->rate_abs = (int *)(void *)p;
  return MRC_OK;
}

/* Stage 1: options, formulation, integrator, working set and result (everything a run allocates). */
int mrc__run_open(mrc__run *R, mrc_net *net, const mrc_sim_options *o) {
  char *err = mrc__net_errbuf(net);
  mrc_ode_options oo;
  int rc;
  R->net = net;
  if (o == NULL) return mrc__fail(err, MRC_ERR_NULL, "options");
  if (mrc__net_busy(net))
    return mrc__fail(err, MRC_ERR_STATE, "mrc_sim_run called from inside a callback of this network");
  if (!mrc__net_is_finalized(net)) return mrc__fail(err, MRC_ERR_STATE, "the network must be finalised before a run");
  rc = sim_options_read(net, o, &R->o);
  if (rc != MRC_OK) return rc;
  rc = sim_check_options(net, &R->o);
  if (rc != MRC_OK) return rc;
  if (sample_count(R->o.t_end, R->o.sample_dt, &R->ns) != MRC_OK)
    return mrc__fail(err, MRC_ERR_RANGE, "t_end / sample_dt = %g samples is too many", R->o.t_end / R->o.sample_dt);
  err[0] = '\0';
  (void)mrc_net_state_size(net, &R->n);
  oo = R->o.ode;
  R->method = oo.method;
  rc = mrc_ode_create(&R->ode, R->n, &oo, mrc__net_allocator(net));
  if (rc != MRC_OK)
    return mrc__fail(err, rc, "integrator options (method %d, rtol %g, atol %g, h %g)", o->ode.method, o->ode.rtol,
                     o->ode.atol, o->ode.h);
  R->dsize = mrc__ode_dense_size(R->ode);
  rc = mrc__form_open(net, R->o.formulation, &R->form);
  if (rc != MRC_OK) return rc;
  /* [issue 15, item 4] the Rosenbrock steps (RODAS, AUTO) use the network's analytic Jacobian */
  if (mrc__net_has_jacobian(net)) (void)mrc_ode_set_jacobian(R->ode, mrc__net_jac_callback, net);
  R->view = mrc__form_view(R->form);
  R->nsw = mrc__form_switch_count(R->form);
  R->ndata = mrc__form_data_size(R->form);
  R->nb = (size_t)(MRC__MON_NODE * R->view->nn + MRC__MON_ELEM * R->view->ne);
  R->nm = R->o.n_monitors;
  R->nq = R->nb + 2 * R->nm;
  if (run_alloc(R) != MRC_OK) return mrc__fail(err, MRC_ERR_NOMEM, "run working set");
  {
    /* the formulation's error mask (net_run.h), built in ytmp's bytes before the run uses them */
    unsigned char *in_norm = (unsigned char *)(void *)R->ytmp;
    if (mrc__form_error_mask(R->form, in_norm) > 0) (void)mrc__ode_set_error_mask(R->ode, in_norm);
    if (mrc__form_outputs(R->form, in_norm) > 0) (void)mrc__ode_set_outputs(R->ode, in_norm);
  }
  R->res = mrc__result_new(net, R->view, R->ns, R->nm);
  if (R->res == NULL) return mrc__fail(err, MRC_ERR_NOMEM, "run result (%zu samples)", R->ns);
  return MRC_OK;
}

/* Last stage: releases the working set and the result, unless it was handed over (res = NULL). */
void mrc__run_close(mrc__run *R) {
  mrc_ode_free(R->ode);
  mrc__form_close(R->form);
  mrc__free(mrc__net_allocator(R->net), R->work);
  mrc_result_free(R->res);
  R->ode = NULL;
  R->form = NULL;
  R->work = NULL;
  R->res = NULL;
}

/* An integrator failure: it says what and when; a failing controller or solve has said why in the
 * network's message. */
static int run_ode_failed(mrc__run *R, int rc) {
  char *err = mrc__net_errbuf(R->net);
  double tf = 0.0;
  char why[MRC_ERRMSG_CAP];
  memcpy(why, err, sizeof why);
  mrc_ode_time(R->ode, &tf);
  if (why[0] != '\0' && rc == MRC_ERR_CALLBACK)
    snprintf(err, MRC_ERRMSG_CAP, "run stopped at t = %.9g s: %.200s", tf, why);
  else
    snprintf(err, MRC_ERRMSG_CAP, "run stopped at t = %.9g s: %s", tf, mrc_ode_errmsg(R->ode));
  return rc;
}

/* ---- the work-energy balance ---------------------------------------------------------------- */

/* KE(0) - KE(t) - sum of absorbed energies, from the view of an evaluation at state y. */
static double work_energy_residual(const mrc__run *R, const double *y) {
  const mrc__net_view *w = R->view;
  double absorbed = 0.0;
  int i;
  for (i = 0; i < w->ne; i++) absorbed += y[w->ie[i]];
  return R->ke0 - mrc__view_kinetic_energy(w) - absorbed;
}

static void work_energy_check(mrc__run *R, const double *y) {
  const double r = work_energy_residual(R, y);
  if (fabs(r) > R->res_max) R->res_max = fabs(r);
  R->res_end = r;
}

/* ---- stages of a step ----------------------------------------------------------------------- */

/* The state whose derivative is the rate of built-in quantity k, or (size_t)-1; *abs_of: the
 * quantity is the absolute value of that state. */
static size_t run_rate_index(const mrc__run *R, size_t k, int *abs_of) {
  const mrc__net_view *w = R->view;
  const size_t nodes = (size_t)MRC__MON_NODE * (size_t)w->nn;
  size_t idx = (size_t)-1;
  *abs_of = 0;
  if (k < nodes) {
    const int i = (int)(k / MRC__MON_NODE);
    const int var = k % MRC__MON_NODE == 0 ? MRC_VAR_NODE_X : MRC_VAR_NODE_V;
    if (k % MRC__MON_NODE == 1 || w->node_kind[i] != MRC_NODE_MASS) return (size_t)-1;
    if (mrc_net_state_index(R->net, var, i, &idx) != MRC_OK) return (size_t)-1;
    *abs_of = var == MRC_VAR_NODE_V;
    return idx;
  }
  if ((k - nodes) % MRC__MON_ELEM == 2) return w->ie[(k - nodes) / MRC__MON_ELEM];
  return idx;
}

/* The watched quantities (the kinds asked for, and every user monitor value) and their rates. */
static void run_watch_list(mrc__run *R) {
  size_t k;
  R->nwatch = 0;
  for (k = 0; k < R->nq; k++) {
    if (R->pending[k] < 0) continue;
    R->watch[R->nwatch] = k;
    R->rate_abs[R->nwatch] = 0;
    R->rate_idx[R->nwatch] = k < R->nb ? run_rate_index(R, k, &R->rate_abs[R->nwatch]) : (size_t)-1;
    R->nwatch++;
  }
}

/* Stage 2: the initial state, the formulation's data, the integrator, the values at t = 0. */
static int run_start(mrc__run *R) {
  size_t k;
  int rc;
  (void)mrc_net_initial_state(R->net, R->y, R->n);
  rc = mrc__form_start(R->form, 0.0, R->y);
  if (rc != MRC_OK) return rc;
  rc = mrc_ode_init(R->ode, mrc__form_rhs_callback, R->form, 0.0, R->y);
  if (rc != MRC_OK) return run_ode_failed(R, rc);
  for (k = 0; k < R->nq; k++) R->pending[k] = 0; /* user monitors: always watched */
  for (k = 0; k < R->nb; k++) {
    /* kinds not asked for are neither watched nor refined */
    int kind;
    const size_t nodes = (size_t)MRC__MON_NODE * (size_t)R->view->nn;
    kind = k < nodes ? MRC_PEAK_NODE_MAX_X + (int)(k % MRC__MON_NODE)
                     : MRC_PEAK_ELEM_MAX_ABS_F + (int)((k - nodes) % MRC__MON_ELEM);
    R->pending[k] = ((R->o.peaks >> kind) & 1) ? 0 : -1;
  }
  run_watch_list(R);
  rc = R->ns > 0 ? mrc__form_rhs(R->form, 0.0, R->y, R->dtmp) : mrc__form_eval(R->form, 0.0, R->y);
  if (rc != MRC_OK) return rc;
  R->ke0 = mrc__view_kinetic_energy(R->view);
  R->res->ke0 = R->ke0;
  work_energy_check(R, R->y);
  R->step_end = 1;
  rc = mrc__run_values(R, 0.0, R->y, R->g);
  R->step_end = 0;
  if (rc != MRC_OK) return rc;
  mrc__peaks_start(R);
  for (k = 0; k < R->nm; k++) R->gm_prev[k] = R->gm[k];
  if (R->ns > 0) {
    mrc__result_store(R->res, R->view, 0, 0.0, R->y);
    R->next = 1;
  }
  return MRC_OK;
}

void mrc__run_need_dense(mrc__run *R) {
  if (R->built[R->cur]) return;
  mrc__ode_dense_save(R->ode, R->ring + (size_t)R->cur * R->dsize);
  R->built[R->cur] = 1;
}

/* One accepted step of the integrator, recorded with its formulation data (its dense output only
 * when something searches it). */
static int step_integrate(mrc__run *R) {
  const int rc = mrc_ode_step(R->ode, R->o.t_end);
  if (rc != MRC_OK) return run_ode_failed(R, rc);
  mrc_ode_last_step(R->ode, &R->t0, &R->t1, NULL);
  mrc_ode_state(R->ode, R->y);
  R->cur = R->nsteps == 0 ? 0 : 1 - R->cur;
  R->built[R->cur] = 0; /* mrc__run_need_dense builds it if the step is searched */
  R->dp[R->cur] = mrc__ode_last_step_dopri5(R->ode);
  mrc__form_save(R->form, R->data[R->cur]);
  R->ring_t[R->cur][0] = R->t0;
  R->ring_t[R->cur][1] = R->t1;
  R->nsteps++;
  return MRC_OK;
}

/* Switching function j at time t of the latest step. */
static int switch_at(mrc__run *R, size_t j, double t, double *value) {
  int rc;
  mrc__run_dense(R, t, R->ytmp);
  rc = mrc__form_eval(R->form, t, R->ytmp);
  if (rc != MRC_OK) return rc;
  mrc__form_switches(R->form, R->ytmp, R->gsw);
  *value = R->gsw[j];
  return MRC_OK;
}

/* Switching function j at time t of the latest step as the rate of its linear quantity on the
 * dense output (R->sw_*): no evaluation of the network. */
static int switch_rate_at(mrc__run *R, size_t j, double t, double *value) {
  (void)j;
  *value = mrc__ode_dense_rate(R->method, R->n, R->ring + (size_t)R->cur * R->dsize, t, R->sw_idx, R->sw_coef,
                               R->sw_m);
  return MRC_OK;
}

/* Locates where switching function j (negative at the step end, g1) turned negative in the
 * latest step, into *te. An MRA reversal is the sign change of the relative stroke rate, the
 * derivative of a quantity linear in the state: it is found on the derivative of the dense
 * polynomial, when that agrees on the sign change (the explicit methods' interpolants take f at
 * the ends; RODAS's need not); otherwise, and for contact and crush events, on the network's
 * evaluation along the dense output. *evaluated: 0 the network was not evaluated, 1 it was, 2 it
 * failed at the step's start. */
static int locate_switch(mrc__run *R, size_t j, double g1, double *te, int *evaluated) {
  double glo, ghi;
  int rc;
  *evaluated = 0;
  R->sw_m = mrc__form_switch_linear(R->form, j, R->sw_idx, R->sw_coef);
  if (R->sw_m > 0) {
    (void)switch_rate_at(R, j, R->t1, &ghi);
    if (ghi < 0.0) {
      (void)switch_rate_at(R, j, R->t0, &glo);
      if (glo < 0.0) glo = 0.0; /* started on the switch itself */
      return mrc__locate_root(R, switch_rate_at, j, R->t0, R->t1, glo, ghi, te);
    }
  }
  *evaluated = 1;
  rc = switch_at(R, j, R->t0, &glo);
  if (rc != MRC_OK) {
    *evaluated = 2; /* the network failed at the step's start */
    return rc;
  }
  if (glo < 0.0) glo = 0.0; /* started on the switch itself */
  return mrc__locate_root(R, switch_at, j, R->t0, R->t1, glo, g1, te);
}

/* Whether the reversal that switching function j shows at the latest step end (g < 0 there) is
 * still below what the integration resolves (mrc__form_switch_resolution): its rate |g| below the
 * resolution of the rate, and the stroke it has gone back since the farthest step end of its
 * stretch within the resolution of the stroke. Such a turn is no event yet: the closed form follows
 * its stretch back by less than the integration resolves, which moves z by less than the error
 * the tolerance allows in w does. A rate that hovers about 0 at the integration's noise (a device
 * at rest, an explicit method at its stability bound, where each sign change at a step end was an
 * event and the next one came a few ulps later) so makes no events; a reversal that carries on is
 * one as soon as either bound is passed. pos: the switch's position at the step end
 * (mrc__form_switch_position). Contacts and crush elements (resolutions 0) switch at once. */
static int reversal_unresolved(mrc__run *R, size_t j, double g, double pos) {
  double stroke;
  const double rate = mrc__form_switch_resolution(R->form, j, R->y, R->o.ode.rtol, R->o.ode.atol, &stroke);
  return fabs(g) < rate && R->sw_ext[j] - pos <= stroke;
}

/* Events: the earliest switching function that turned negative inside the latest step, located
 * on its dense output to where the new mode has begun. The step then ends there. *which gets the
 * function (or stays (size_t)-1); *fresh tells whether the view still holds the step end. */
static int step_events(mrc__run *R, size_t *which, int *fresh) {
  double *g1 = R->gs; /* scratch: the switching functions at the step end */
  double best = R->t1;
  size_t j;
  *which = (size_t)-1;
  if (R->nsw == 0) return MRC_OK;
  mrc__form_switches(R->form, R->y, R->gsw);
  memcpy(g1, R->gsw, R->nsw * sizeof(double));
  /* with the view still at the step end: each stretch's farthest point, and the turns that are
   * not resolved yet count as none */
  for (j = 0; j < R->nsw; j++) {
    const double pos = mrc__form_switch_position(R->form, j, R->y);
    if (pos > R->sw_ext[j]) R->sw_ext[j] = pos;
    if (g1[j] < 0.0 && reversal_unresolved(R, j, g1[j], pos)) g1[j] = 0.0;
  }
  for (j = 0; j < R->nsw; j++) {
    double te = R->t1;
    int rc, evaluated;
    if (!(g1[j] < 0.0)) continue;
    mrc__run_need_dense(R);
    rc = locate_switch(R, j, g1[j], &te, &evaluated);
    if (evaluated) *fresh = 0;
    if (rc != MRC_OK) {
      if (evaluated == 2) continue; /* the network failed at the step's start: no event */
      return rc;
    }
    if (te < best || *which == (size_t)-1) {
      best = te;
      *which = j;
    }
  }
  if (*which != (size_t)-1) {
    /* the step ends at the switch: the dense output before it is the solution */
    *fresh = 0;
    R->t1 = best;
    R->ring_t[R->cur][1] = best;
    mrc__ode_dense_eval(R->method, R->n, R->ring + (size_t)R->cur * R->dsize, best, R->y);
  }
  return MRC_OK;
}

/* Samples inside the latest step: stored, and offered to the extrema as candidates. */
static int step_samples(mrc__run *R, int *fresh) {
  while (R->next < R->ns && sample_time(R, R->next) <= R->t1) {
    const double ts = sample_time(R, R->next);
    int rc;
    if (ts == R->t1)
      memcpy(R->ytmp, R->y, R->n * sizeof(double));
    else {
      mrc__run_need_dense(R);
      mrc__ode_dense_eval(R->method, R->n, R->ring + (size_t)R->cur * R->dsize, ts, R->ytmp);
    }
    rc = mrc__form_rhs(R->form, ts, R->ytmp, R->dtmp);
    if (rc != MRC_OK) return rc;
    mrc__form_closed_form(R->form, R->ytmp);
    mrc__result_store(R->res, R->view, R->next, ts, R->ytmp);
    rc = mrc__run_values(R, ts, R->ytmp, R->gs);
    if (rc != MRC_OK) return rc;
    mrc__peaks_sample(R, ts);
    R->next++;
    *fresh = 0;
  }
  return MRC_OK;
}

/* The values at the step end: the work-energy check, extrema and crossings. */
static int step_values(mrc__run *R, int fresh) {
  int rc;
  if (!fresh) {
    rc = mrc__form_eval(R->form, R->t1, R->y);
    if (rc != MRC_OK) return rc;
  }
  work_energy_check(R, R->y);
  if (R->nm > 0) mrc__form_closed_form(R->form, R->y); /* the monitors see the z the run reports */
  R->step_end = 1;
  rc = mrc__run_values(R, R->t1, R->y, R->g);
  R->step_end = 0;
  if (rc != MRC_OK) return rc;
  rc = mrc__crossings_step(R);
  if (rc != MRC_OK) return rc;
  return mrc__peaks_step(R);
}

static void add_stats(mrc__run *R) {
  int i;
  for (i = 0; i < MRC_STAT_COUNT; i++) {
    int64_t v = 0;
    mrc_ode_stat(R->ode, i, &v);
    R->stats[i] += v;
  }
}

/* After an event: the switch applied to the state, and the integration continues there with the
 * controller's step and memory (one evaluation at the switched state, no restart). After an MRA's
 * reversal the step is no longer than the new branch's fast decay lets an explicit method take
 * stably (mrc__ode_limit_stiff): the controller's step, made for the smooth stretch before, left
 * the stability region there several times over, and 2 to 3 attempts were rejected at each
 * reversal of a crash before one passed. */
static int step_restart(mrc__run *R, size_t which) {
  int rc, elem;
  double rate;
  const int kind = mrc__form_switch(R->form, which, R->y, &elem, &rate);
  if (kind >= 0 && mrc__result_add_event(R->res, elem, kind, R->t1, rate) != MRC_OK)
    return mrc__fail(mrc__net_errbuf(R->net), MRC_ERR_NOMEM, "run result (element events)");
  R->sw_ext[which] = -HUGE_VAL; /* a new stretch */
  rc = mrc__ode_resume(R->ode, R->t1, R->y);
  if (rc != MRC_OK) return run_ode_failed(R, rc);
  mrc__ode_limit_stiff(R->ode, mrc__form_switch_stiffness(R->form, which, R->y));
  return MRC_OK;
}

/* Stage 3: one step with its events, samples, extrema and crossings. *done at t_end. */
static int run_step(mrc__run *R, int *done) {
  size_t which;
  int fresh = 1, rc;
  rc = step_integrate(R);
  if (rc != MRC_OK) return rc;
  /* the view holds the step end: every method's last evaluation was there (ode_impl.h) */
  mrc__form_view_complete(R->form);
  rc = step_events(R, &which, &fresh);
  if (rc != MRC_OK) return rc;
  rc = step_samples(R, &fresh);
  if (rc != MRC_OK) return rc;
  rc = step_values(R, fresh);
  if (rc != MRC_OK) return rc;
  if (which != (size_t)-1) {
    rc = step_restart(R, which);
    if (rc != MRC_OK) return rc;
  }
  *done = R->t1 >= R->o.t_end;
  return MRC_OK;
}

/* Stage 4: extrema still rising at the end, and the result's totals. */
static int run_finish(mrc__run *R) {
  mrc_result *res = R->res;
  size_t k;
  const int rc = mrc__peaks_finish(R);
  if (rc != MRC_OK) return rc;
  res->peaks = R->o.peaks;
  memcpy(res->peak_v, R->best, R->nb * sizeof(double));
  memcpy(res->peak_t, R->best_t, R->nb * sizeof(double));
  for (k = 0; k < R->nm; k++) {
    res->mon_v[2 * k] = R->best[R->nb + 2 * k];
    res->mon_t[2 * k] = R->best_t[R->nb + 2 * k];
    res->mon_v[2 * k + 1] = -R->best[R->nb + 2 * k + 1];
    res->mon_t[2 * k + 1] = R->best_t[R->nb + 2 * k + 1];
  }
  memcpy(res->y_end, R->y, R->n * sizeof(double));
  mrc__form_closed_form(R->form, res->y_end);
  add_stats(R);
  memcpy(res->stats, R->stats, sizeof res->stats);
  res->res_max = R->res_max;
  res->res_end = R->res_end;
  return MRC_OK;
}

/* The per-run bookkeeping back to its state before a start: a run object runs again from here. */
static void run_reset(mrc__run *R) {
  size_t j;
  R->next = 0;
  R->cur = 0;
  R->built[0] = R->built[1] = 0;
  R->nsteps = 0;
  R->npolish = 0;
  R->t0 = R->t1 = 0.0;
  memset(R->stats, 0, sizeof R->stats);
  R->ke0 = R->res_max = R->res_end = 0.0;
  R->res->n_cross = 0;
  for (j = 0; j < R->nsw; j++) R->sw_ext[j] = -HUGE_VAL;
}

int mrc__run_exec(mrc__run *R) {
  int rc, done = 0;
  run_reset(R);
  rc = run_start(R);
  while (rc == MRC_OK && !done) rc = run_step(R, &done);
  if (rc == MRC_OK) rc = run_finish(R);
  return rc;
}

int mrc__sim_run_with(mrc_net *net, const mrc_sim_options *o, mrc_result **out, void (*opened)(mrc__run *, void *),
                      void *ctx) {
  mrc__run R;
  int rc;
  if (out == NULL) return MRC_ERR_NULL;
  *out = NULL;
  if (net == NULL) return MRC_ERR_NULL;
  memset(&R, 0, sizeof R);
  rc = mrc__run_open(&R, net, o);
  if (rc == MRC_OK && opened != NULL) opened(&R, ctx);
  if (rc == MRC_OK) rc = mrc__run_exec(&R);
  if (rc == MRC_OK) {
    mrc__net_errbuf(net)[0] = '\0';
    *out = R.res;
    R.res = NULL;
  }
  mrc__run_close(&R);
  return rc;
}

int mrc_sim_run(mrc_net *net, const mrc_sim_options *o, mrc_result **out) {
  return mrc__sim_run_with(net, o, out, NULL, NULL);
}
