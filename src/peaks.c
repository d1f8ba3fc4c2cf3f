/* peaks.c -- extrema and zero crossings of a crash run, located on the integrator's dense output.
 * Every watched quantity (the built-in ones: node position, |acceleration|, |velocity|; element
 * |force|, |stroke|, absorbed energy, force x compression; and +g, -g of every user monitor value)
 * keeps its running maximum over the step ends and the stored samples. When a maximum set at a
 * step end or sample is followed by a lower step end, it is refined by Brent's method on the dense
 * output of the two steps around it, seeded with the best point seen, so a located maximum is
 * never below a stored value; inside a Dormand-Prince step its value is then that of the step
 * taken again to its time, of the steps' order (polish_at, at most one per accepted step). A
 * built-in quantity that reads a few states (any whose stencil has no massless velocity) is
 * evaluated at each trial point from those components alone: the dense output of its stencil and
 * the element contract, so a refinement costs O(1) and a step O(network size), however many
 * maxima fall in it. The others evaluate the network (and the monitor). A
 * user value's zero crossings are located where its sign differs between two step ends, by the
 * Illinois method. */
#include "sim_impl.h"

#include <float.h>
#include <math.h>
#include <string.h>

/* The slot of the saved step covering t: the previous step only when it was built (it is when a
 * candidate extremum was left at its end; settle searches it only then). */
static int run_slot(mrc__run *R, double t) {
  if (R->nsteps > 1 && t < R->ring_t[R->cur][0] && R->built[1 - R->cur]) return 1 - R->cur;
  mrc__run_need_dense(R);
  return R->cur;
}

void mrc__run_dense(mrc__run *R, double t, double *y) {
  const int slot = run_slot(R, t);
  mrc__ode_dense_eval(R->method, R->n, R->ring + (size_t)slot * R->dsize, t, y);
  mrc__form_use(R->form, R->data[slot]);
}

/* As mrc__run_dense for the components idx[0..m) only. */
static void run_dense_some(mrc__run *R, double t, const size_t *idx, size_t m, double *y) {
  const int slot = run_slot(R, t);
  mrc__ode_dense_eval_some(R->method, R->n, R->ring + (size_t)slot * R->dsize, t, idx, m, y);
  mrc__form_use(R->form, R->data[slot]);
}

int mrc__run_monitor(mrc__run *R, double t, const double *y) {
  const mrc__net_view *w = R->view;
  size_t k;
  int rc;
  mrc__net_set_busy(R->net, 1);
  rc = R->o.monitor(t, y, w->x, w->v, w->a, w->d, w->ddot, w->f, R->gm, R->o.monitor_user);
  mrc__net_set_busy(R->net, 0);
  if (rc != 0)
    return mrc__fail(mrc__net_errbuf(R->net), MRC_ERR_CALLBACK, "monitor returned %d at t = %.9g s", rc, t);
  for (k = 0; k < R->nm; k++)
    if (!mrc__finite(R->gm[k]))
      return mrc__fail(mrc__net_errbuf(R->net), MRC_ERR_CALLBACK, "monitor value %zu is %g at t = %.9g s", k,
                       R->gm[k], t);
  return MRC_OK;
}

/* Built-in quantity k from the view (and the state, for energies). */
static double builtin_value(const mrc__run *R, size_t k, const double *y) {
  const mrc__net_view *w = R->view;
  const size_t nodes = (size_t)MRC__MON_NODE * (size_t)w->nn;
  if (k < nodes) {
    const size_t i = k / MRC__MON_NODE;
    switch (k % MRC__MON_NODE) {
    case 0:
      return w->x[i];
    case 1:
      return fabs(w->a[i]);
    default:
      return fabs(w->v[i]);
    }
  } else {
    const size_t i = (k - nodes) / MRC__MON_ELEM;
    switch ((k - nodes) % MRC__MON_ELEM) {
    case 0:
      return fabs(w->f[i]);
    case 1:
      return fabs(w->d[i]);
    case 2:
      return y[w->ie[i]];
    default:
      return w->f[i] * w->d[i];
    }
  }
}

/* The mrc_peak kind of built-in quantity k, and the network quantity (MRC__Q_*) and item it reads. */
static int builtin_kind(const mrc__run *R, size_t k, int *q, int *item) {
  static const int node_q[MRC__MON_NODE] = {MRC__Q_NODE_X, MRC__Q_NODE_A, MRC__Q_NODE_V};
  static const int elem_q[MRC__MON_ELEM] = {MRC__Q_ELEM_F, MRC__Q_ELEM_D, MRC__Q_ELEM_E, MRC__Q_ELEM_F};
  const size_t nodes = (size_t)MRC__MON_NODE * (size_t)R->view->nn;
  if (k < nodes) {
    *q = node_q[k % MRC__MON_NODE];
    *item = (int)(k / MRC__MON_NODE);
    return MRC_PEAK_NODE_MAX_X + (int)(k % MRC__MON_NODE);
  }
  *q = elem_q[(k - nodes) % MRC__MON_ELEM];
  *item = (int)((k - nodes) / MRC__MON_ELEM);
  return MRC_PEAK_ELEM_MAX_ABS_F + (int)((k - nodes) % MRC__MON_ELEM);
}

/* A built-in value beyond double's range (f d of a force and a compression that are each finite)
 * is no maximum: the run fails, as mrc_maximize does, instead of returning inf. The value was
 * met at a step end or sample t (lo = hi = t) or inside [lo, hi] by the refinement. */
static int builtin_nonfinite(mrc__run *R, size_t k, double lo, double hi) {
  static const char *const names[] = {"max x", "max |a|", "max |v|", "max |f|", "max |d|", "max energy", "max f*d"};
  int q, item;
  const int kind = builtin_kind(R, k, &q, &item);
  char *err = mrc__net_errbuf(R->net);
  const char *what = kind >= MRC_PEAK_ELEM_MAX_ABS_F ? "element" : "node";
  if (lo == hi)
    return mrc__fail(err, MRC_ERR_NONFINITE, "peak %s of %s %d is beyond double's range at t = %.9g s", names[kind],
                     what, item, lo);
  return mrc__fail(err, MRC_ERR_NONFINITE, "peak %s of %s %d is beyond double's range between t = %.9g and %.9g s",
                   names[kind], what, item, lo, hi);
}

int mrc__run_values(mrc__run *R, double t, const double *y, double *g) {
  size_t j, k;
  int bad = 0;
  for (j = 0; j < R->nwatch && (k = R->watch[j]) < R->nb; j++) {
    g[k] = builtin_value(R, k, y);
    bad |= !(fabs(g[k]) <= DBL_MAX);
  }
  if (bad)
    for (j = 0; j < R->nwatch && (k = R->watch[j]) < R->nb; j++)
      if (!mrc__finite(g[k])) return builtin_nonfinite(R, k, t, t);
  if (R->nm > 0) {
    const int rc = mrc__run_monitor(R, t, y);
    if (rc != MRC_OK) return rc;
    for (k = 0; k < R->nm; k++) {
      g[R->nb + 2 * k] = R->gm[k];
      g[R->nb + 2 * k + 1] = -R->gm[k];
    }
  }
  return MRC_OK;
}

/* ---- refinement of a fallen maximum ------------------------------------------------------------ */

typedef struct probe {
  mrc__run *R;
  size_t k;
  int kind, q, item;
  int local;         /* evaluated from its stencil alone */
  const size_t *idx; /* the stencil */
  size_t m;
  int rc;            /* a failure of the network or monitor at a trial point */
} probe;

/* The probed quantity's value at t from the state y (the stencil's components of it for a local
 * quantity; a monitor's z is written into y), the formulation data of t's step in use. 0, or 1
 * with p->rc set on a failure. */
static int probe_value(probe *p, double t, double *y, double *value) {
  mrc__run *R = p->R;
  if (p->local) {
    double v = mrc__form_local(R->form, p->q, p->item, y);
    switch (p->kind) {
    case MRC_PEAK_NODE_MAX_X:
    case MRC_PEAK_ELEM_MAX_ENERGY:
      break;
    case MRC_PEAK_ELEM_MAX_FD:
      v *= mrc__form_local(R->form, MRC__Q_ELEM_D, p->item, y);
      break;
    default:
      v = fabs(v);
      break;
    }
    *value = v;
    return 0;
  }
  p->rc = mrc__form_eval(R->form, t, y);
  if (p->rc != MRC_OK) return 1;
  if (p->k < R->nb) {
    *value = builtin_value(R, p->k, y);
    return 0;
  }
  mrc__form_closed_form(R->form, y); /* the monitor sees the z the run reports */
  p->rc = mrc__run_monitor(R, t, y);
  if (p->rc != MRC_OK) return 1;
  {
    const size_t j = (p->k - R->nb) / 2;
    *value = (p->k - R->nb) % 2 == 0 ? R->gm[j] : -R->gm[j];
  }
  return 0;
}

/* A trial point of the search: the quantity on the dense output at t. */
static int probe_at(double t, double *value, void *user) {
  probe *p = (probe *)user;
  mrc__run *R = p->R;
  if (p->local)
    run_dense_some(R, t, p->idx, p->m, R->ytmp);
  else
    mrc__run_dense(R, t, R->ytmp);
  return probe_value(p, t, R->ytmp, value);
}

/* The value at t of the maximum the search located on the dense output of a Dormand-Prince step,
 * from that step taken again from its start to t (mrc__dopri5_solution, 6 right-hand side calls,
 * counted with the run's): the continuous extension is of order 4 against the steps' 5, and on
 * the paper's crashes it left the peak deceleration 5 times less accurate than the states at the
 * step ends (docs/numerics.md, "Extrema"). Each costs what a step costs, and a run that locates
 * every peak of a large network finds more maxima than it takes steps: a run takes at most one
 * per accepted step so far (R->npolish), so that they never cost more than the integration,
 * and the rest keep the search's value. 1 with *value, 0 when t is not inside such a step (a
 * step end's value is the integrator's own), the run's polishes are spent, or the step taken
 * again did not give a finite value (the search's stays), -1 on a failure of the network or the
 * monitor (p->rc). */
static int polish_at(probe *p, double t, double *value) {
  mrc__run *R = p->R;
  const int slot = run_slot(R, t);
  const double *buf = R->ring + (size_t)slot * R->dsize;
  double v;
  size_t i;
  int rc;
  if (!R->dp[slot] || !(t > buf[0] && t < buf[1]) || R->npolish >= R->nsteps) return 0;
  R->npolish++;
  mrc__form_use(R->form, R->data[slot]);
  rc = mrc__dopri5_solution(mrc__form_rhs_callback, R->form, R->n, buf[0], buf + 2, t - buf[0], R->pol, R->ytmp);
  R->stats[MRC_STAT_RHS_CALLS] += 6;
  if (rc < 0) {
    p->rc = rc;
    return -1;
  }
  if (rc > 0) return 0;
  for (i = 0; i < R->n; i++)
    if (!mrc__finite(R->ytmp[i])) return 0;
  if (probe_value(p, t, R->ytmp, &v) != 0) return -1;
  if (!mrc__finite(v)) return 0;
  *value = v;
  return 1;
}

/* Refines the pending maximum of quantity k. It was set at the end of the previous step (or at a
 * sample in it or in the latest step) and the latest step ended below it: search the two steps
 * around it (only the first step when it was set at the initial point). At the end of the run it
 * may still be rising at the last step's end: search that step. The search starts from the best
 * point seen and keeps it unless it finds better. */
static int settle(mrc__run *R, size_t k, int at_end) {
  const int prev = 1 - R->cur;
  const double lo = (!at_end && R->nsteps >= 2 && R->built[prev]) ? R->ring_t[prev][0] : R->ring_t[R->cur][0];
  const double hi = R->ring_t[R->cur][1];
  /* The value is flat at its maximum: a time tolerance of 1e-7 of the bracket leaves an error of
   * order 1e-14 of the value's variation across the bracket. */
  const double tol = 1e-7 * (hi - lo) + 1e-15 * fabs(hi);
  double tx = R->best_t[k], gx = R->best[k];
  probe p;
  memset(&p, 0, sizeof p);
  p.R = R;
  p.k = k;
  p.rc = MRC_OK;
  if (k < R->nb) {
    p.kind = builtin_kind(R, k, &p.q, &p.item);
    p.local = mrc__form_stencil(R->form, p.q, p.item, &p.idx, &p.m);
  }
  if (hi > lo && tx >= lo && tx <= hi) {
    const int rc = mrc_maximize(probe_at, &p, lo, hi, tx, tol, &tx, &gx);
    if (rc == MRC_OK && gx > R->best[k]) {
      /* better than the best point seen: its value from the integrator where it can be had,
       * kept if it is still better (a located maximum is never below a stored value) */
      if (polish_at(&p, tx, &gx) < 0) return p.rc;
      if (gx > R->best[k]) {
        R->best[k] = gx;
        R->best_t[k] = tx;
      }
    } else if (rc == MRC_ERR_NONFINITE && k < R->nb) {
      /* a trial point between finite step ends went beyond double's range: so does the maximum */
      R->pending[k] = 0;
      return builtin_nonfinite(R, k, lo, hi);
    }
  }
  R->pending[k] = 0;
  return p.rc;
}

void mrc__peaks_start(mrc__run *R) {
  const mrc__net_view *w = R->view;
  size_t k;
  int i;
  for (k = 0; k < R->nq; k++) {
    if (R->pending[k] < 0) continue;
    R->best[k] = R->g[k];
    R->best_t[k] = 0.0;
    R->pending[k] = 1;
  }
  for (i = 0; i < w->nn; i++) {
    /* constant quantities need no watching: a fixed node's x, v, a; a massless node's a (0) */
    const size_t k0 = (size_t)MRC__MON_NODE * (size_t)i;
    if (w->node_kind[i] == MRC_NODE_FIXED && R->pending[k0] > 0) R->pending[k0] = 0;
    if (w->node_kind[i] == MRC_NODE_FIXED && R->pending[k0 + 2] > 0) R->pending[k0 + 2] = 0;
    if (w->node_kind[i] != MRC_NODE_MASS && R->pending[k0 + 1] > 0) R->pending[k0 + 1] = 0;
  }
}

void mrc__peaks_sample(mrc__run *R, double ts) {
  size_t j;
  for (j = 0; j < R->nwatch; j++) {
    const size_t k = R->watch[j];
    if (!(R->gs[k] > R->best[k])) continue;
    R->best[k] = R->gs[k];
    R->best_t[k] = ts;
    R->pending[k] = 1;
  }
}

/* Whether watch entry j rises at the latest step end by the sign of its rate there, read from
 * f = the derivative at the step end (0 where the rate is not a state's derivative). */
static int still_rising(const mrc__run *R, size_t j, const double *f) {
  const size_t i = R->rate_idx[j];
  if (i == (size_t)-1) return 0;
  return R->rate_abs[j] ? R->y[i] * f[i] > 0.0 : f[i] > 0.0;
}

int mrc__peaks_step(mrc__run *R) {
  size_t j;
  int rc = MRC_OK, candidate = 0;
  /* f at the step end, while the step ends where the integrator's does (an event's cut step has
   * its dense output already) */
  const double *f = R->built[R->cur] ? NULL : mrc__ode_current_deriv(R->ode);
  for (j = 0; j < R->nwatch && rc == MRC_OK; j++) {
    const size_t k = R->watch[j];
    if (R->g[k] > R->best[k]) {
      R->best[k] = R->g[k];
      R->best_t[k] = R->t1;
      R->pending[k] = 1;
      /* still rising at the step end: the maximum lies after it, and a refinement searches the
       * next step only */
      if (f != NULL && still_rising(R, j, f)) continue;
    } else if (R->pending[k]) {
      rc = settle(R, k, 0);
    }
    candidate |= R->pending[k] == 1;
  }
  /* a maximum left pending here may be refined over this step and the next: keep this one's */
  if (candidate && rc == MRC_OK) mrc__run_need_dense(R);
  mrc__form_use(R->form, NULL); /* refinement may have visited the step before */
  return rc;
}

int mrc__peaks_finish(mrc__run *R) {
  size_t j;
  int rc = MRC_OK;
  for (j = 0; j < R->nwatch && rc == MRC_OK; j++)
    if (R->pending[R->watch[j]] > 0) rc = settle(R, R->watch[j], 1);
  mrc__form_use(R->form, NULL);
  return rc;
}

/* ---- roots ----------------------------------------------------------------------------------- */

int mrc__locate_root(mrc__run *R, mrc__time_fn value, size_t k, double lo, double hi, double glo, double ghi,
                     double *root) {
  int it, side = 0;
  for (it = 0; it < 200 && hi - lo > 1e-14 * (1.0 + fabs(hi)); it++) {
    double tm = (glo * hi - ghi * lo) / (glo - ghi), gm;
    int rc;
    if (!(tm > lo && tm < hi)) tm = 0.5 * (lo + hi);
    rc = value(R, k, tm, &gm);
    if (rc != MRC_OK) return rc;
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
  *root = hi;
  return MRC_OK;
}

/* g_k at time t of the latest step, and -g_k: the crossing is searched where the one whose value
 * is positive at the step's start turns negative. */
static int monitor_at(mrc__run *R, size_t k, double t, double *value) {
  int rc;
  mrc__run_dense(R, t, R->ytmp);
  rc = mrc__form_eval(R->form, t, R->ytmp);
  if (rc != MRC_OK) return rc;
  mrc__form_closed_form(R->form, R->ytmp);
  rc = mrc__run_monitor(R, t, R->ytmp);
  if (rc != MRC_OK) return rc;
  *value = R->gm[k];
  return MRC_OK;
}

static int monitor_neg_at(mrc__run *R, size_t k, double t, double *value) {
  const int rc = monitor_at(R, k, t, value);
  *value = -*value;
  return rc;
}

int mrc__crossings_step(mrc__run *R) {
  size_t k;
  int rc = MRC_OK;
  for (k = 0; k < R->nm && rc == MRC_OK; k++) {
    const double g0 = R->gm_prev[k], g1 = R->g[R->nb + 2 * k];
    /* a value that reaches 0 exactly at a step end crosses there (and not again as it leaves) */
    const int crossed = g0 == 0.0 ? 0 : (g1 == 0.0 ? 1 : (g0 > 0.0) != (g1 > 0.0));
    if (!crossed) continue;
    if (g1 == 0.0) {
      rc = mrc__result_add_crossing(R->res, k, R->t1, g0 < 0.0 ? 1 : -1);
    } else {
      double root = R->t1;
      if (g0 > 0.0)
        rc = mrc__locate_root(R, monitor_at, k, R->t0, R->t1, g0, g1, &root);
      else
        rc = mrc__locate_root(R, monitor_neg_at, k, R->t0, R->t1, -g0, -g1, &root);
      if (rc == MRC_OK) rc = mrc__result_add_crossing(R->res, k, root, g1 > 0.0 ? 1 : -1);
    }
  }
  mrc__form_use(R->form, NULL);
  for (k = 0; k < R->nm; k++) R->gm_prev[k] = R->g[R->nb + 2 * k];
  return rc;
}
