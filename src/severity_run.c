/* severity_run.c -- the pulse of a node of a crash run, taken from the run itself rather than from
 * its stored samples: a monitor installed next to the caller's records the node's exact state
 * (x, v, a) every time the run evaluates the network in time order (each accepted step end, each
 * sample, trial points of the refinements), and the pulse between two such times is the quintic
 * Hermite through the positions, velocities and accelerations at both ends. That is a continuous
 * extension of the integrated solution with error O(h^6) in x for a step h, matching the values
 * the integrator accepted at every knot, so the metrics carry the run's own accuracy, not that of a
 * sampling rate, and cost O(1) per step to record. This file only writes the knots into the
 * pulse's storage; the Hermite, its int |a| and its extrema are pulse.c's, and everything downstream
 * (THIV, OLC, ASI, ...) is the same code in severity.c as for measured pulses. */
#include "severity_impl.h"
#include "sim_impl.h"

#include <string.h>

int mrc__pulse_record(double t, const double *y, const double *x, const double *v, const double *a, const double *d,
                      const double *ddot, const double *f, double *g, void *user) {
  mrc__pulse_recorder *r = (mrc__pulse_recorder *)user;
  mrc_pulse *p = r->p;
  int rc = 0;
  if (r->user != NULL) rc = r->user(t, y, x, v, a, d, ddot, f, g, r->user_data);
  g[r->n_user] = 0.0; /* the pulse_recorder locates nothing */
  if (rc != 0) return rc;
  if (r->n == 0) {
    p->v0 = v[r->node];
    r->x0 = x[r->node];
  } else if (!(t > p->t[r->n - 1])) {
    return 0; /* a refinement's trial point behind the last knot */
  }
  if (r->n == p->cap && mrc__pulse_reserve(p, p->cap ? 2 * p->cap : 1024, r->n) != MRC_OK) {
    r->failed = MRC_ERR_NOMEM;
    return -1;
  }
  p->t[r->n] = t;
  p->a[MRC_AXIS_X][r->n] = a[r->node];
  p->w[MRC_AXIS_X][r->n] = v[r->node] - p->v0;
  p->s[r->n] = (x[r->node] - r->x0) - p->v0 * (t - p->t[0]);
  r->n++;
  return 0;
}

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
  rc = mrc_sim_run(net, &so, &res);
  if (rc != MRC_OK) {
    if (r.failed) return mrc__fail(p->err, r.failed, "recording %zu knots of node %d", r.n, node);
    return mrc__fail(p->err, rc, "the crash run: %s", mrc_net_errmsg(net));
  }
  if ((rc = mrc__pulse_set_recorded(p, r.n)) != MRC_OK) { /* fewer than 2 knots */
    mrc_result_free(res);
    return rc;
  }
  if (out != NULL)
    *out = res;
  else
    mrc_result_free(res);
  return mrc__fail(p->err, MRC_OK, NULL);
}
