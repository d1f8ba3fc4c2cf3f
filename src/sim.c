/* sim.c -- crash runs of a finalised network and their results. The run drives a generic
 * integrator step by step over the network's right-hand side, stores sampled series from the
 * integrator's continuous extension, and locates extrema exactly: each monitored quantity (node
 * position, |acceleration| and |velocity|; element |force|, |stroke|, absorbed energy and
 * force x compression) is watched at every step end, and when its running maximum stops rising
 * the maximum is refined by Brent's method on the dense output of the two steps around it, each
 * trial point evaluated through the network itself. The absorbed energies are states of the
 * network, integrated with the same error control as the motion. */
#include "net_impl.h"
#include "ode_impl.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

enum { MON_NODE = 3, MON_ELEM = 4 }; /* monitors per node / per element */

/* Series stored per sample, by mrc_series id (TIME is separate). */
enum { NODE_SERIES = 3, ELEM_SERIES = 8 };

struct mrc_result {
  mrc_allocator alloc;
  int nn, ne;
  size_t ns;      /* samples */
  size_t n_state; /* state size */
  double *t;      /* ns */
  double *node;   /* NODE_SERIES x nn x ns */
  double *elem;   /* ELEM_SERIES x ne x ns */
  double *peak_v, *peak_t; /* monitors */
  int64_t peaks;           /* the kinds located (mrc_sim_options.peaks) */
  int *mra;                /* per element: 1 for an MRA */
  double *y_end;
  int64_t stats[MRC_STAT_COUNT];
};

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
  return mrc__options_read(dst, &d, sizeof d, SIM_OPTIONS_V1_SIZE, o, "mrc_sim_options", net->err);
}

/* ---- the run's working set ----------------------------------------------------------------- */

typedef struct run {
  mrc_net *net;
  mrc_ode *ode;
  int method;
  size_t n, dsize, nmon;
  double *y, *ytmp, *dtmp;
  double *ring;      /* two saved dense steps */
  double ring_t[2][2];
  int cur;           /* ring slot of the latest step */
  int nsteps;        /* accepted steps so far */
  double *g;         /* monitor values at the latest step end */
  double *best, *best_t;
  int *pending;      /* maximum set at the latest step end, not yet refined */
  double *gtmp;
  /* hysteresis-exact runs: per ring slot, each element's (s, w_r, theta_r) valid in that step */
  int hyst;
  double *ref[2];
  int64_t stats[MRC_STAT_COUNT]; /* totals of integrator segments already ended by reversals */
} run;

/* The mrc_peak kind that monitor k locates. */
static int monitor_kind(const mrc_net *net, size_t k) {
  const size_t nodes = (size_t)MON_NODE * (size_t)net->nn;
  return k < nodes ? MRC_PEAK_NODE_MAX_X + (int)(k % MON_NODE)
                   : MRC_PEAK_ELEM_MAX_ABS_F + (int)((k - nodes) % MON_ELEM);
}

static int kind_wanted(int64_t peaks, int kind) { return (int)((peaks >> kind) & 1); }

/* Monitor values from the network's work arrays, after mrc__net_kinematics at state y. */
static void monitor_values(const mrc_net *net, const double *y, double *g) {
  int i;
  for (i = 0; i < net->nn; i++) {
    const mrc__node *nd = &net->nodes[i];
    g[MON_NODE * i + 0] = net->wx[i];
    g[MON_NODE * i + 1] = fabs(net->wfs[i] * nd->inv_m);
    g[MON_NODE * i + 2] = fabs(net->wv[i]);
  }
  for (i = 0; i < net->ne; i++) {
    double *ge = g + MON_NODE * net->nn + MON_ELEM * i;
    ge[0] = fabs(net->wf[i]);
    ge[1] = fabs(net->wd[i]);
    ge[2] = y[net->els[i].ie];
    ge[3] = net->wf[i] * net->wd[i];
  }
}

/* ---- hysteresis-exact runs ------------------------------------------------------------------
 * The Bouc-Wen variable of every MRA element is the closed-form function of its relative stroke
 * w = d - y (hysteresis.h) along each stretch where the relative rate wdot = ddot - ydot keeps its
 * sign s. A sign change is an event: it is located on the dense output, the integration restarts
 * there, and the element's reference (s, w_r, theta_r) turns to the new direction. */

static void refs_save(run *R, int slot) {
  int i;
  double *r = R->ref[slot];
  for (i = 0; i < R->net->ne; i++) {
    const mrc__element *e = &R->net->els[i];
    r[3 * i] = e->bw_s;
    r[3 * i + 1] = e->bw_wr;
    r[3 * i + 2] = e->bw_th;
  }
}

static void refs_load(run *R, int slot) {
  int i;
  const double *r = R->ref[slot];
  for (i = 0; i < R->net->ne; i++) {
    mrc__element *e = &R->net->els[i];
    e->bw_s = r[3 * i];
    e->bw_wr = r[3 * i + 1];
    e->bw_th = r[3 * i + 2];
  }
}

/* Relative stroke w = d - y of MRA element e at state y. */
static double rel_stroke(const mrc_net *net, const mrc__element *e, const double *y) {
  return mrc__node_x(net, y, e->a) - mrc__node_x(net, y, e->b) - y[e->is + MRC_MRA_STATE_Y];
}

/* The relative stroke rate wdot = ddot - ydot of MRA element i, from the network's work arrays
 * and the derivative dydt of the same state. */
static double rel_rate(const mrc_net *net, int i, const double *dydt) {
  return net->wdd[i] - dydt[net->els[i].is + MRC_MRA_STATE_Y];
}

/* wdot of MRA element i at state y, time t (runs the network). */
static int wdot_at(run *R, int i, double t, const double *y, double *wdot) {
  const int rc = mrc_net_rhs(R->net, t, y, R->dtmp);
  if (rc != MRC_OK) return rc;
  *wdot = rel_rate(R->net, i, R->dtmp);
  return MRC_OK;
}

/* Sets every MRA element's reference at state y (time t): the stretch starts at the current w
 * and z, in the direction of the sign of wdot (positive when wdot = 0). One evaluation gives
 * every wdot, since z at the reference point does not depend on the direction chosen. */
static int hyst_start(run *R, double t, const double *y) {
  mrc_net *net = R->net;
  int i, rc;
  for (i = 0; i < net->ne; i++) {
    mrc__element *e = &net->els[i];
    if (e->kind != MRC_ELEMENT_MRA) continue;
    e->bw_s = 1.0;
    e->bw_wr = rel_stroke(net, e, y);
    e->bw_th = mrc__bw_phase(&e->bw, y[e->is + MRC_MRA_STATE_Z]);
  }
  rc = mrc_net_rhs(net, t, y, R->dtmp);
  if (rc != MRC_OK) return rc;
  for (i = 0; i < net->ne; i++) {
    mrc__element *e = &net->els[i];
    if (e->kind != MRC_ELEMENT_MRA) continue;
    if (rel_rate(net, i, R->dtmp) < 0.0) {
      e->bw_s = -1.0;
      e->bw_th = mrc__bw_phase(&e->bw, -y[e->is + MRC_MRA_STATE_Z]);
    }
  }
  return MRC_OK;
}

/* Turns MRA element e at state y: z there (closed form, written into y) starts a stretch in the
 * opposite direction. */
static void hyst_turn(const mrc_net *net, mrc__element *e, double *y) {
  const double w = rel_stroke(net, e, y), z = mrc__bw_z(e, w);
  y[e->is + MRC_MRA_STATE_Z] = z;
  e->bw_s = -e->bw_s;
  e->bw_wr = w;
  e->bw_th = mrc__bw_phase(&e->bw, e->bw_s * z);
}

/* After an accepted step [t0, t1] with end derivative dy1 (and the network's work arrays at the
 * step end): the earliest reversal of wdot of any MRA element inside the step, located by the
 * Illinois method on the dense output to the time where the new direction has begun. Returns 1
 * and (*elem, *te) when there is one; *searched tells whether the search ran the network (and so
 * replaced the work arrays). */
static int hyst_event(run *R, double t0, double t1, const double *dy1, int *elem, double *te, int *searched) {
  mrc_net *net = R->net;
  const double *buf = R->ring + (size_t)R->cur * R->dsize;
  double *g1 = R->gtmp; /* s*wdot at t1 per element, from the kinematics at the step end */
  int i, found = 0;
  double best = t1;
  for (i = 0; i < net->ne; i++) {
    const mrc__element *e = &net->els[i];
    g1[i] = e->kind == MRC_ELEMENT_MRA ? e->bw_s * rel_rate(net, i, dy1) : 0.0;
  }
  for (i = 0; i < net->ne; i++) {
    const mrc__element *e = &net->els[i];
    double lo = t0, hi = t1, glo, ghi = g1[i];
    int it, side = 0;
    if (!(ghi < 0.0)) continue;
    *searched = 1;
    mrc__ode_dense_eval(R->method, R->n, buf, t0, R->ytmp);
    if (wdot_at(R, i, t0, R->ytmp, &glo) != MRC_OK) continue;
    glo *= e->bw_s;
    if (glo < 0.0) glo = 0.0; /* started on the reversal itself */
    for (it = 0; it < 200 && hi - lo > 1e-14 * (1.0 + fabs(hi)); it++) {
      double tm = (glo * hi - ghi * lo) / (glo - ghi), gm;
      if (!(tm > lo && tm < hi)) tm = 0.5 * (lo + hi);
      mrc__ode_dense_eval(R->method, R->n, buf, tm, R->ytmp);
      if (wdot_at(R, i, tm, R->ytmp, &gm) != MRC_OK) break;
      gm *= e->bw_s;
      if (gm < 0.0) {
        hi = tm;
        ghi = gm;
        if (side == -1) glo *= 0.5;
        side = -1;
      } else {
        lo = tm;
        glo = gm;
        if (side == 1) ghi *= 0.5;
        side = 1;
      }
    }
    if (hi < best || !found) {
      best = hi;
      *elem = i;
      found = 1;
    }
  }
  *te = best;
  return found;
}

/* The state at time t from whichever saved step covers it. */
static void dense_at(run *R, double t, double *y) {
  const int prev = 1 - R->cur;
  const int slot = (R->nsteps > 1 && t < R->ring_t[R->cur][0]) ? prev : R->cur;
  mrc__ode_dense_eval(R->method, R->n, R->ring + (size_t)slot * R->dsize, t, y);
  if (R->hyst) refs_load(R, slot);
}

/* Monitor k at time t on the dense output; the lowest double if the network cannot evaluate. */
static double monitor_at(run *R, size_t k, double t) {
  dense_at(R, t, R->ytmp);
  if (mrc__net_kinematics(R->net, R->ytmp) != MRC_OK) return -DBL_MAX; /* finite, for mrc_maximize */
  monitor_values(R->net, R->ytmp, R->gtmp);
  return R->gtmp[k];
}

/* Monitor k as an mrc_scalar_fn of time, for mrc_maximize. */
typedef struct probe {
  run *R;
  size_t k;
} probe;

static int probe_at(double t, double *value, void *user) {
  const probe *p = (const probe *)user;
  *value = monitor_at(p->R, p->k, t);
  return 0;
}

/* Refines the pending maximum of monitor k. It was set at the end of the previous step and the
 * latest step fell below it: search the two steps around it (only the first step when it was
 * set at the initial point). At the end of the run it may still be rising at the last step's
 * end: search that step. */
static void settle(run *R, size_t k, int at_end) {
  const int prev = 1 - R->cur;
  const double lo = (!at_end && R->nsteps >= 2) ? R->ring_t[prev][0] : R->ring_t[R->cur][0];
  const double hi = R->ring_t[R->cur][1];
  /* The value is flat at its maximum: a time tolerance of 1e-7 of the bracket leaves an error of
   * order 1e-14 of the value's variation across the bracket. */
  const double tol = 1e-7 * (hi - lo) + 1e-15 * fabs(hi);
  double tx = R->best_t[k], gx = R->best[k];
  probe p;
  p.R = R;
  p.k = k;
  if (hi > lo) (void)mrc_maximize(probe_at, &p, lo, hi, R->best_t[k], tol, &tx, &gx);
  if (gx > R->best[k]) {
    R->best[k] = gx;
    R->best_t[k] = tx;
  }
  R->pending[k] = 0;
}

/* After an accepted step: new maxima become pending, fallen pending maxima are refined. */
static void watch(run *R, double t) {
  size_t k;
  for (k = 0; k < R->nmon; k++) {
    if (R->pending[k] < 0) continue;
    if (R->g[k] > R->best[k]) {
      R->best[k] = R->g[k];
      R->best_t[k] = t;
      R->pending[k] = 1;
    } else if (R->pending[k]) {
      settle(R, k, 0);
    }
  }
}

/* ---- results ------------------------------------------------------------------------------- */

static double *node_series(const mrc_result *r, int s, int item) {
  return r->node + ((size_t)s * (size_t)r->nn + (size_t)item) * r->ns;
}
static double *elem_series(const mrc_result *r, int s, int item) {
  return r->elem + ((size_t)s * (size_t)r->ne + (size_t)item) * r->ns;
}

/* Stores sample j from state y at time t: runs the network's right-hand side there. */
static int store_sample(run *R, mrc_result *res, size_t j, double t, const double *y) {
  mrc_net *net = R->net;
  int i, rc;
  rc = mrc_net_rhs(net, t, y, R->dtmp);
  if (rc != MRC_OK) return rc;
  res->t[j] = t;
  for (i = 0; i < net->nn; i++) {
    const mrc__node *nd = &net->nodes[i];
    node_series(res, 0, i)[j] = net->wx[i];
    node_series(res, 1, i)[j] = net->wv[i];
    node_series(res, 2, i)[j] = net->wfs[i] * nd->inv_m;
  }
  for (i = 0; i < net->ne; i++) {
    const mrc__element *e = &net->els[i];
    elem_series(res, 0, i)[j] = net->wd[i];
    elem_series(res, 1, i)[j] = net->wdd[i];
    elem_series(res, 2, i)[j] = net->wf[i];
    elem_series(res, 3, i)[j] = y[e->ie];
    if (e->is != MRC__NONE) {
      elem_series(res, 4, i)[j] = y[e->is + MRC_MRA_STATE_Y];
      elem_series(res, 5, i)[j] = y[e->is + MRC_MRA_STATE_Z];
      elem_series(res, 6, i)[j] = y[e->is + MRC_MRA_STATE_U];
      elem_series(res, 7, i)[j] = net->wvolt[i];
    }
  }
  return MRC_OK;
}

void mrc_result_free(mrc_result *r) {
  mrc_allocator a;
  if (r == NULL) return;
  a = r->alloc;
  mrc__free(&a, r->t);
  mrc__free(&a, r->node);
  mrc__free(&a, r->elem);
  mrc__free(&a, r->peak_v);
  mrc__free(&a, r->y_end);
  mrc__free(&a, r->mra);
  mrc__free(&a, r);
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

static double sample_time(const mrc_sim_options *o, size_t j, size_t ns) {
  return j + 1 == ns ? o->t_end : (double)j * o->sample_dt;
}

static mrc_result *result_new(const mrc_net *net, size_t ns) {
  mrc_result *r = (mrc_result *)mrc__calloc(&net->alloc, 1, sizeof *r);
  const size_t nmon = (size_t)(MON_NODE * net->nn + MON_ELEM * net->ne);
  if (r == NULL) return NULL;
  r->alloc = net->alloc;
  r->nn = net->nn;
  r->ne = net->ne;
  r->ns = ns;
  r->n_state = net->n_state;
  r->t = (double *)mrc__calloc(&r->alloc, ns ? ns : 1, sizeof(double));
  r->node = (double *)mrc__calloc(&r->alloc, NODE_SERIES * (size_t)net->nn * (ns ? ns : 1), sizeof(double));
  r->elem = (double *)mrc__calloc(&r->alloc, ELEM_SERIES * ((size_t)net->ne + 1) * (ns ? ns : 1), sizeof(double));
  r->peak_v = (double *)mrc__calloc(&r->alloc, 2 * nmon, sizeof(double));
  r->y_end = (double *)mrc__calloc(&r->alloc, net->n_state, sizeof(double));
  r->mra = (int *)mrc__calloc(&r->alloc, (size_t)net->ne + 1, sizeof(int));
  if (r->t == NULL || r->node == NULL || r->elem == NULL || r->peak_v == NULL || r->y_end == NULL ||
      r->mra == NULL) {
    mrc_result_free(r);
    return NULL;
  }
  {
    int i;
    for (i = 0; i < net->ne; i++) r->mra[i] = net->els[i].kind == MRC_ELEMENT_MRA;
  }
  r->peak_t = r->peak_v + nmon;
  return r;
}

static int sim_check_options(mrc_net *net, const mrc_sim_options *o) {
  if (!(mrc__finite(o->t_end) && o->t_end > 0.0))
    return mrc__fail(net->err, MRC_ERR_VALUE, "end time t_end = %g s must be finite and > 0", o->t_end);
  if (!(mrc__finite(o->sample_dt) && o->sample_dt >= 0.0))
    return mrc__fail(net->err, MRC_ERR_VALUE, "sampling interval %g s must be finite and >= 0", o->sample_dt);
  return MRC_OK;
}

/* Checks that every MRA element has a closed-form hysteresis and a state inside its bounds. */
static int hyst_check(mrc_net *net, const double *y) {
  int i, rc;
  for (i = 0; i < net->ne; i++) {
    mrc__element *e = &net->els[i];
    double z;
    if (e->kind != MRC_ELEMENT_MRA) continue;
    rc = mrc__bw_init(&e->bw, e->p, net->err);
    if (rc != MRC_OK) return rc;
    z = y[e->is + MRC_MRA_STATE_Z];
    if (!mrc__bw_inside(&e->bw, z) || !mrc__bw_inside(&e->bw, -z))
      return mrc__fail(net->err, MRC_ERR_VALUE,
                       "MRA element %d: initial z = %g m lies outside the Bouc-Wen bounds of the hysteresis-exact "
                       "method",
                       i, z);
  }
  return MRC_OK;
}

static void add_stats(run *R) {
  int i;
  for (i = 0; i < MRC_STAT_COUNT; i++) {
    int64_t v = 0;
    mrc_ode_stat(R->ode, i, &v);
    R->stats[i] += v;
  }
}

int mrc_sim_run(mrc_net *net, const mrc_sim_options *o, mrc_result **out) {
  run R;
  mrc_sim_options opts;
  mrc_result *res = NULL;
  mrc_ode_options oo;
  size_t ns = 0, next = 0, k, nwork;
  double *work = NULL;
  int rc, i;
  if (out == NULL) return MRC_ERR_NULL;
  *out = NULL;
  if (net == NULL) return MRC_ERR_NULL;
  if (o == NULL) return mrc__fail(net->err, MRC_ERR_NULL, "options");
  if (!net->finalized) return mrc__fail(net->err, MRC_ERR_STATE, "the network must be finalised before a run");
  rc = sim_options_read(net, o, &opts);
  if (rc != MRC_OK) return rc;
  o = &opts;
  rc = sim_check_options(net, o);
  if (rc != MRC_OK) return rc;
  if (sample_count(o->t_end, o->sample_dt, &ns) != MRC_OK)
    return mrc__fail(net->err, MRC_ERR_RANGE, "t_end / sample_dt = %g samples is too many", o->t_end / o->sample_dt);

  memset(&R, 0, sizeof R);
  net->err[0] = '\0';
  R.net = net;
  R.n = net->n_state;
  oo = o->ode;
  R.hyst = oo.method == MRC_METHOD_RK45_HYST;
  if (R.hyst) oo.method = MRC_METHOD_RK45;
  R.method = oo.method;
  rc = mrc_ode_create(&R.ode, R.n, &oo, &net->alloc);
  if (rc != MRC_OK)
    return mrc__fail(net->err, rc, "integrator options (method %d, rtol %g, atol %g, h %g)", o->ode.method,
                     o->ode.rtol, o->ode.atol, o->ode.h);
  R.dsize = mrc__ode_dense_size(R.ode);
  R.nmon = (size_t)(MON_NODE * net->nn + MON_ELEM * net->ne);
  nwork = 3 * R.n + 2 * R.dsize + 5 * R.nmon + 6 * (size_t)net->ne;
  work = (double *)mrc__calloc(&net->alloc, nwork, sizeof(double));
  res = result_new(net, ns);
  if (work == NULL || res == NULL) {
    rc = mrc__fail(net->err, MRC_ERR_NOMEM, "run working set and result (%zu samples)", ns);
    goto done;
  }
  R.y = work;
  R.ytmp = R.y + R.n;
  R.dtmp = R.ytmp + R.n;
  R.ring = R.dtmp + R.n;
  R.g = R.ring + 2 * R.dsize;
  R.best = R.g + R.nmon;
  R.best_t = R.best + R.nmon;
  R.gtmp = R.best_t + R.nmon;
  R.ref[0] = R.gtmp + R.nmon;
  R.ref[1] = R.ref[0] + 3 * (size_t)net->ne;
  R.pending = (int *)(void *)(R.ref[1] + 3 * (size_t)net->ne); /* the last nmon doubles hold flags */

  mrc_net_initial_state(net, R.y, R.n);
  if (R.hyst) {
    rc = hyst_check(net, R.y);
    if (rc != MRC_OK) goto done;
    net->hyst = 1;
    rc = hyst_start(&R, 0.0, R.y);
    if (rc != MRC_OK) goto done;
  }
  rc = mrc_ode_init(R.ode, mrc_net_rhs_callback, net, 0.0, R.y);
  if (rc != MRC_OK) goto ode_failed;
  rc = mrc__net_kinematics(net, R.y);
  if (rc != MRC_OK) goto done;
  monitor_values(net, R.y, R.g);
  for (k = 0; k < R.nmon; k++) {
    R.best[k] = R.g[k];
    R.best_t[k] = 0.0;
    R.pending[k] = 1;
  }
  for (i = 0; i < net->nn; i++) {
    /* constant monitors need no watching: a fixed node's x, v, a; a massless node's a (0) */
    const int kind = net->nodes[i].kind;
    if (kind == MRC_NODE_FIXED) R.pending[MON_NODE * i] = R.pending[MON_NODE * i + 2] = 0;
    if (kind != MRC_NODE_MASS) R.pending[MON_NODE * i + 1] = 0;
  }
  for (k = 0; k < R.nmon; k++) {
    /* kinds not asked for are neither watched nor refined (-1: never pending, never rising) */
    if (!kind_wanted(o->peaks, monitor_kind(net, k))) {
      R.pending[k] = -1;
      R.best[k] = HUGE_VAL;
    }
  }
  if (ns > 0) {
    rc = store_sample(&R, res, 0, 0.0, R.y);
    if (rc != MRC_OK) goto done;
    next = 1;
  }

  for (;;) {
    double t0, t1, te = 0.0;
    int turn = -1, fresh = 0; /* fresh: the work arrays hold the kinematics at (t1, y) */
    rc = mrc_ode_step(R.ode, o->t_end);
    if (rc != MRC_OK) goto ode_failed;
    mrc_ode_last_step(R.ode, &t0, &t1, NULL);
    mrc_ode_state(R.ode, R.y);
    R.cur = R.nsteps == 0 ? 0 : 1 - R.cur;
    mrc__ode_dense_save(R.ode, R.ring + (size_t)R.cur * R.dsize);
    R.ring_t[R.cur][0] = t0;
    R.ring_t[R.cur][1] = t1;
    R.nsteps++;
    if (R.hyst) {
      refs_save(&R, R.cur);
      int searched = 0;
      rc = mrc__net_kinematics(net, R.y);
      if (rc != MRC_OK) goto done;
      if (hyst_event(&R, t0, t1, mrc__ode_current_deriv(R.ode), &turn, &te, &searched)) {
        /* the step ends at the reversal: the dense output before it is the solution */
        t1 = te;
        R.ring_t[R.cur][1] = te;
        mrc__ode_dense_eval(R.method, R.n, R.ring + (size_t)R.cur * R.dsize, te, R.y);
      }
      fresh = !searched;
    }
    while (next < ns && sample_time(o, next, ns) <= t1) {
      const double ts = sample_time(o, next, ns);
      if (ts == t1) {
        memcpy(R.ytmp, R.y, R.n * sizeof(double));
      } else {
        mrc__ode_dense_eval(R.method, R.n, R.ring + (size_t)R.cur * R.dsize, ts, R.ytmp);
      }
      rc = store_sample(&R, res, next, ts, R.ytmp);
      if (rc != MRC_OK) goto done;
      next++;
      fresh = 0;
    }
    if (!fresh) {
      rc = mrc__net_kinematics(net, R.y);
      if (rc != MRC_OK) goto done;
    }
    monitor_values(net, R.y, R.g);
    watch(&R, t1);
    if (R.hyst) refs_load(&R, R.cur); /* refinement may have visited the step before */
    if (turn >= 0) {
      /* every z continues from its closed form; the reversing element turns */
      for (i = 0; i < net->ne; i++) {
        const mrc__element *e = &net->els[i];
        if (e->kind == MRC_ELEMENT_MRA) R.y[e->is + MRC_MRA_STATE_Z] = mrc__bw_z(e, rel_stroke(net, e, R.y));
      }
      hyst_turn(net, &net->els[turn], R.y);
      add_stats(&R);
      if (R.stats[MRC_STAT_STEPS] >= oo.max_steps) {
        rc = mrc__fail(net->err, MRC_ERR_MAX_STEPS, "run stopped at t = %.9g s after %lld steps", t1,
                       (long long)R.stats[MRC_STAT_STEPS]);
        goto done;
      }
      rc = mrc_ode_init(R.ode, mrc_net_rhs_callback, net, t1, R.y);
      if (rc != MRC_OK) goto ode_failed;
    }
    if (t1 >= o->t_end) break;
  }
  for (k = 0; k < R.nmon; k++)
    if (R.pending[k] > 0) settle(&R, k, 1);
  res->peaks = o->peaks;
  for (k = 0; k < R.nmon; k++) {
    res->peak_v[k] = R.best[k];
    res->peak_t[k] = R.best_t[k];
  }
  memcpy(res->y_end, R.y, R.n * sizeof(double));
  add_stats(&R);
  memcpy(res->stats, R.stats, sizeof res->stats);
  rc = MRC_OK;
  goto done;

ode_failed : {
  /* the integrator says what and when; a failing controller or solve has said why in net->err */
  double tf = 0.0;
  char why[MRC_ERRMSG_CAP];
  memcpy(why, net->err, sizeof why);
  mrc_ode_time(R.ode, &tf);
  if (why[0] != '\0' && rc == MRC_ERR_CALLBACK)
    snprintf(net->err, MRC_ERRMSG_CAP, "run stopped at t = %.9g s: %.200s", tf, why);
  else
    snprintf(net->err, MRC_ERRMSG_CAP, "run stopped at t = %.9g s: %s", tf, mrc_ode_errmsg(R.ode));
}
done:
  net->hyst = 0;
  mrc_ode_free(R.ode);
  mrc__free(&net->alloc, work);
  if (rc != MRC_OK) {
    mrc_result_free(res);
    return rc;
  }
  net->err[0] = '\0';
  *out = res;
  return MRC_OK;
}

/* ---- accessors ----------------------------------------------------------------------------- */

int mrc_result_sample_count(const mrc_result *r, size_t *n) {
  if (r == NULL || n == NULL) return MRC_ERR_NULL;
  *n = r->ns;
  return MRC_OK;
}

int mrc_result_node_count(const mrc_result *r, int *n) {
  if (r == NULL || n == NULL) return MRC_ERR_NULL;
  *n = r->nn;
  return MRC_OK;
}

int mrc_result_element_count(const mrc_result *r, int *n) {
  if (r == NULL || n == NULL) return MRC_ERR_NULL;
  *n = r->ne;
  return MRC_OK;
}

int mrc_result_stat(const mrc_result *r, int key, int64_t *value) {
  if (r == NULL || value == NULL) return MRC_ERR_NULL;
  if (key < 0 || key >= MRC_STAT_COUNT) return MRC_ERR_KEY;
  *value = r->stats[key];
  return MRC_OK;
}

int mrc_result_state_size(const mrc_result *r, size_t *n) {
  if (r == NULL || n == NULL) return MRC_ERR_NULL;
  *n = r->n_state;
  return MRC_OK;
}

int mrc_result_series(const mrc_result *r, int series, int item, double *out, size_t n) {
  const double *src;
  if (r == NULL || (out == NULL && n > 0)) return MRC_ERR_NULL;
  if (n != r->ns) return MRC_ERR_RANGE;
  if (series == MRC_SERIES_TIME) {
    src = r->t;
  } else if (series >= MRC_SERIES_NODE_X && series <= MRC_SERIES_NODE_A) {
    if (item < 0 || item >= r->nn) return MRC_ERR_NODE;
    src = node_series(r, series - MRC_SERIES_NODE_X, item);
  } else if (series >= MRC_SERIES_ELEM_D && series <= MRC_SERIES_MRA_VOLTAGE) {
    if (item < 0 || item >= r->ne) return MRC_ERR_ELEMENT;
    if (series >= MRC_SERIES_MRA_Y && !r->mra[item]) return MRC_ERR_ELEMENT;
    src = elem_series(r, series - MRC_SERIES_ELEM_D, item);
  } else {
    return MRC_ERR_KEY;
  }
  if (n > 0) memcpy(out, src, n * sizeof(double));
  return MRC_OK;
}

int mrc_result_peak(const mrc_result *r, int peak, int item, double *value, double *time) {
  size_t k;
  if (r == NULL) return MRC_ERR_NULL;
  if (peak >= MRC_PEAK_NODE_MAX_X && peak <= MRC_PEAK_NODE_MAX_ABS_V) {
    if (item < 0 || item >= r->nn) return MRC_ERR_NODE;
    k = (size_t)(MON_NODE * item + (peak - MRC_PEAK_NODE_MAX_X));
  } else if (peak >= MRC_PEAK_ELEM_MAX_ABS_F && peak <= MRC_PEAK_ELEM_MAX_FD) {
    if (item < 0 || item >= r->ne) return MRC_ERR_ELEMENT;
    k = (size_t)(MON_NODE * r->nn + MON_ELEM * item + (peak - MRC_PEAK_ELEM_MAX_ABS_F));
  } else {
    return MRC_ERR_KEY;
  }
  if (!kind_wanted(r->peaks, peak)) return MRC_ERR_STATE;
  if (value != NULL) *value = r->peak_v[k];
  if (time != NULL) *time = r->peak_t[k];
  return MRC_OK;
}

int mrc_result_final_state(const mrc_result *r, double *y, size_t n) {
  if (r == NULL || y == NULL) return MRC_ERR_NULL;
  if (n != r->n_state) return MRC_ERR_RANGE;
  memcpy(y, r->y_end, n * sizeof(double));
  return MRC_OK;
}
