/* severity_run.c -- the pulse of a node of a crash run, taken from the run itself rather than from
 * its stored samples: a monitor installed next to the caller's records the node's exact state
 * (x, v, a) at the start and at each accepted step end, and the pulse between two such times is
 * the quintic Hermite through the positions, velocities and accelerations at both ends (samples
 * and trial points in between become knots of that quintic, severity_impl.h says why). That is a continuous
 * extension of the integrated solution with error O(h^6) in x for a step h, matching the values
 * the integrator accepted at every knot, so the metrics carry the run's own accuracy, not that of a
 * sampling rate, and cost O(1) per step to record. This file only writes the knots into the
 * pulse's storage; the Hermite, its int |a| and its extrema are pulse.c's, and everything downstream
 * (THIV, OLC, ASI, ...) is the same code in severity.c as for measured pulses. */
#include "severity_impl.h"
#include "sim_impl.h"

#include <string.h>

/* The values of the times waiting after knot r->last, from the quintic between it and the knot
 * just written at r->n - 1. */
static void record_fill(mrc__pulse_recorder *r) {
  mrc_pulse *p = r->p;
  const size_t k0 = r->last, k1 = r->n - 1;
  double *w = p->w[MRC_AXIS_X], *acc = p->a[MRC_AXIS_X], c[6];
  size_t j;
  if (k1 <= k0 + 1) return;
  mrc__pulse_quintic(p->t[k1] - p->t[k0], p->s[k0], w[k0], acc[k0], p->s[k1], w[k1], acc[k1], c);
  for (j = k0 + 1; j < k1; j++) mrc__pulse_quintic_eval(c, p->t[j] - p->t[k0], &acc[j], &w[j], &p->s[j]);
}

int mrc__pulse_record(double t, const double *y, const double *x, const double *v, const double *a, const double *d,
                      const double *ddot, const double *f, double *g, void *user) {
  mrc__pulse_recorder *r = (mrc__pulse_recorder *)user;
  mrc_pulse *p = r->p;
  const int knot = r->step_end == NULL || *r->step_end || r->n == 0;
  int rc = 0;
  if (r->user != NULL) rc = r->user(t, y, x, v, a, d, ddot, f, g, r->user_data);
  g[r->n_user] = 0.0; /* the pulse_recorder locates nothing */
  if (rc != 0) return rc;
  if (r->n == 0) {
    p->v0 = v[r->node];
    r->x0 = x[r->node];
  } else if (knot) {
    while (r->n > r->last + 1 && !(p->t[r->n - 1] < t)) r->n--; /* a sample at this step end: the knot */
    if (!(t > p->t[r->last])) return 0;
  } else if (!(t > p->t[r->n - 1])) {
    return 0; /* a refinement's trial point behind the last time */
  }
  if (r->n == p->cap && mrc__pulse_reserve(p, p->cap ? 2 * p->cap : 1024, r->n) != MRC_OK) {
    r->failed = MRC_ERR_NOMEM;
    return -1;
  }
  p->t[r->n] = t;
  r->n++;
  if (!knot) return 0; /* its values come with the next knot (record_fill) */
  p->a[MRC_AXIS_X][r->n - 1] = a[r->node];
  p->w[MRC_AXIS_X][r->n - 1] = v[r->node] - p->v0;
  p->s[r->n - 1] = (x[r->node] - r->x0) - p->v0 * (t - p->t[0]);
  if (r->n > 1) record_fill(r);
  r->last = r->n - 1;
  return 0;
}

/* The times recorded up to the last knot: those after it never got their values (a run ends at a
 * step end, so none are left unless it failed). */
size_t mrc__pulse_recorded(const mrc__pulse_recorder *r) { return r->n > 0 ? r->last + 1 : 0; }

/* The recorder reads the run's step-end flag. */
static void record_opened(mrc__run *R, void *recorder) { ((mrc__pulse_recorder *)recorder)->step_end = &R->step_end; }

int mrc_pulse_run(mrc_pulse *p, mrc_net *net, const mrc_sim_options *o, int node, mrc_result **out) {
  mrc_sim_options so;
  mrc__pulse_recorder r;
  mrc_result *res = NULL;
  int rc, nn, kind;
  if (p == NULL) return MRC_ERR_NULL;
  p->n = 0;
  if (net == NULL) return mrc__fail(p->err, MRC_ERR_NULL, "net is NULL");
  if (out != NULL) *out = NULL;
  if ((rc = mrc_net_node_count(net, &nn)) != MRC_OK) return mrc__fail(p->err, rc, "%s", mrc_net_errmsg(net));
  if (node < 0 || node >= nn) return mrc__fail(p->err, MRC_ERR_NODE, "node %d of a network of %d nodes", node, nn);
  if ((rc = mrc_net_node_kind(net, node, &kind)) != MRC_OK) return mrc__fail(p->err, rc, "%s", mrc_net_errmsg(net));
  if (kind != MRC_NODE_MASS)
    return mrc__fail(p->err, MRC_ERR_NODE, "node %d is not a mass node (its acceleration is not defined)", node);
  (void)mrc_sim_options_init(&so, sizeof so);
  if (o != NULL) {
    /* the caller's struct as it compiled it, over this version's defaults: read as mrc_sim_run reads it */
    rc = mrc__sim_options_read(net, o, &so);
    if (rc != MRC_OK) return mrc__fail(p->err, rc, "%s", mrc_net_errmsg(net));
  }
  memset(&r, 0, sizeof r);
  r.p = p;
  r.node = node;
  r.user = so.n_monitors > 0 ? so.monitor : NULL;
  r.user_data = so.monitor_user;
  r.n_user = so.n_monitors;
  if (so.n_monitors > 0 && so.monitor == NULL)
    return mrc__fail(p->err, MRC_ERR_NULL, "n_monitors = %zu without a monitor", so.n_monitors);
  so.monitor = mrc__pulse_record;
  so.monitor_user = &r;
  so.n_monitors = r.n_user + 1;
  rc = mrc__sim_run_with(net, &so, &res, record_opened, &r);
  r.step_end = NULL;
  if (rc != MRC_OK) {
    if (r.failed) return mrc__fail(p->err, r.failed, "recording %zu knots of node %d", r.n, node);
    return mrc__fail(p->err, rc, "the crash run: %s", mrc_net_errmsg(net));
  }
  if ((rc = mrc__pulse_set_recorded(p, mrc__pulse_recorded(&r))) != MRC_OK) { /* fewer than 2 knots */
    mrc_result_free(res);
    return rc;
  }
  if (out != NULL)
    *out = res;
  else
    mrc_result_free(res);
  return mrc__fail(p->err, MRC_OK, NULL);
}
