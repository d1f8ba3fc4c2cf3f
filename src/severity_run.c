/* severity_run.c -- the pulse of a node of a crash run, taken from the run itself rather than from
 * its stored samples: a monitor installed next to the caller's records the node's exact state
 * (x, v, a) every time the run evaluates the network in time order (each accepted step end, each
 * sample, trial points of the refinements), and the pulse between two such times is the quintic
 * Hermite through the positions, velocities and accelerations at both ends. That is a continuous
 * extension of the integrated solution with error O(h^6) in x for a step h, matching the values
 * the integrator accepted at every knot, so the metrics carry the run's own accuracy, not that of a
 * sampling rate, and cost O(1) per step to record. Everything downstream (THIV, OLC, ASI, ...) is
 * the same code as for measured pulses; only evaluation, int |a| and the extrema of v and a differ
 * from the piecewise-linear case, because a is a cubic here. */
#include "severity_impl.h"

#include <string.h>

/* Coefficients of S(t_k + u) = sum c[i] u^i on segment k from (S, W, a) at both ends. */
static void pulse_dense_coefs(const mrc_pulse *p, size_t k, double *c) {
  const double h = p->t[k + 1] - p->t[k];
  const double y0 = p->s[k], d0 = p->w[MRC_AXIS_X][k], e0 = p->a[MRC_AXIS_X][k];
  const double y1 = p->s[k + 1], d1 = p->w[MRC_AXIS_X][k + 1], e1 = p->a[MRC_AXIS_X][k + 1];
  const double D = y1 - (y0 + d0 * h + 0.5 * e0 * h * h), D1 = (d1 - (d0 + e0 * h)) * h, D2 = (e1 - e0) * h * h;
  const double h3 = h * h * h;
  c[0] = y0;
  c[1] = d0;
  c[2] = 0.5 * e0;
  c[3] = (10.0 * D - 4.0 * D1 + 0.5 * D2) / h3;
  c[4] = (-15.0 * D + 7.0 * D1 - D2) / (h3 * h);
  c[5] = (6.0 * D - 3.0 * D1 + 0.5 * D2) / (h3 * h * h);
}

void mrc__dense_eval(const mrc_pulse *p, size_t k, double t, double *a, double *w, double *s) {
  double c[6];
  const double u = t - p->t[k];
  pulse_dense_coefs(p, k, c);
  if (s != NULL) *s = c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))));
  if (w != NULL) *w = c[1] + u * (2.0 * c[2] + u * (3.0 * c[3] + u * (4.0 * c[4] + u * 5.0 * c[5])));
  if (a != NULL) *a = 2.0 * c[2] + u * (6.0 * c[3] + u * (12.0 * c[4] + u * 20.0 * c[5]));
}

static double pulse_dense_a(const mrc_pulse *p, double t, const void *ctx) {
  double a;
  const size_t k = *(const size_t *)ctx;
  mrc__dense_eval(p, k, t, &a, NULL, NULL);
  return a;
}

static double pulse_dense_a_neg(const mrc_pulse *p, double t, const void *ctx) { return -pulse_dense_a(p, t, ctx); }

/* The zero of a inside (lo, hi) of segment k, where a changes sign between them. */
static double pulse_dense_a_zero(const mrc_pulse *p, size_t k, double lo, double hi, double alo) {
  double z;
  if (alo < 0.0)
    mrc__root(pulse_dense_a, p, &k, lo, hi, alo, &z);
  else
    mrc__root(pulse_dense_a_neg, p, &k, lo, hi, -alo, &z);
  return z;
}

/* int |a| over [ta, tb] within segment k: |W(b) - W(a)| between the sign changes of a, which are
 * looked for on MRC__DENSE_SUB sub-pieces of the segment. */
double mrc__dense_abs_integral(const mrc_pulse *p, size_t k, double ta, double tb) {
  const double h = (p->t[k + 1] - p->t[k]) / MRC__DENSE_SUB;
  double total = 0.0, l = ta, al, wl;
  if (!(tb > ta)) return 0.0;
  mrc__dense_eval(p, k, l, &al, &wl, NULL);
  while (l < tb) {
    double r = p->t[k] + h * (floor((l - p->t[k]) / h) + 1.0), ar, wr;
    if (!(r > l)) r = l + h;
    if (r > tb) r = tb;
    mrc__dense_eval(p, k, r, &ar, &wr, NULL);
    if ((al < 0.0 && ar > 0.0) || (al > 0.0 && ar < 0.0)) {
      double wz;
      const double z = pulse_dense_a_zero(p, k, l, r, al);
      mrc__dense_eval(p, k, z, NULL, &wz, NULL);
      total += fabs(wz - wl) + fabs(wr - wz);
    } else {
      total += fabs(wr - wl);
    }
    l = r;
    al = ar;
    wl = wr;
  }
  return total;
}

/* The minimum of W: at a knot, or where a rises through 0 inside a sub-piece. */
void mrc__dense_w_min(const mrc_pulse *p, double *wmin, double *tmin) {
  size_t k;
  int j;
  double best = p->w[MRC_AXIS_X][0], tb = p->t[0];
  for (k = 0; k + 1 < p->n; k++) {
    const double h = (p->t[k + 1] - p->t[k]) / MRC__DENSE_SUB;
    double l = p->t[k], al = p->a[MRC_AXIS_X][k];
    for (j = 1; j <= MRC__DENSE_SUB; j++) {
      const double r = j == MRC__DENSE_SUB ? p->t[k + 1] : p->t[k] + j * h;
      double ar, wz;
      mrc__dense_eval(p, k, r, &ar, NULL, NULL);
      if (al < 0.0 && ar > 0.0) {
        const double z = pulse_dense_a_zero(p, k, l, r, al);
        mrc__dense_eval(p, k, z, NULL, &wz, NULL);
        if (wz < best) {
          best = wz;
          tb = z;
        }
      }
      l = r;
      al = ar;
    }
    if (p->w[MRC_AXIS_X][k + 1] < best) {
      best = p->w[MRC_AXIS_X][k + 1];
      tb = p->t[k + 1];
    }
  }
  *wmin = best;
  *tmin = tb;
}

typedef struct pulse_amin_ctx {
  const mrc_pulse *p;
  size_t k;
} pulse_amin_ctx;

static int pulse_neg_a_scalar(double t, double *value, void *user) {
  const pulse_amin_ctx *c = (const pulse_amin_ctx *)user;
  double a;
  mrc__dense_eval(c->p, c->k, t, &a, NULL, NULL);
  *value = -a;
  return 0;
}

/* The minimum of a: the smallest value on the sub-piece grid, refined by Brent's method on the two
 * sub-pieces around it. */
void mrc__dense_a_min(const mrc_pulse *p, double *amin, double *tmin) {
  size_t k, kb = 0;
  int j, jb = 0;
  double best = p->a[MRC_AXIS_X][0];
  for (k = 0; k + 1 < p->n; k++)
    for (j = 1; j <= MRC__DENSE_SUB; j++) {
      const double h = (p->t[k + 1] - p->t[k]) / MRC__DENSE_SUB;
      double a;
      mrc__dense_eval(p, k, j == MRC__DENSE_SUB ? p->t[k + 1] : p->t[k] + j * h, &a, NULL, NULL);
      if (a < best) {
        best = a;
        kb = k;
        jb = j;
      }
    }
  *amin = best;
  *tmin = jb == 0 ? p->t[0] : p->t[kb] + jb * (p->t[kb + 1] - p->t[kb]) / MRC__DENSE_SUB;
  if (jb == MRC__DENSE_SUB) *tmin = p->t[kb + 1];
  if (p->n >= 2) {
    /* the bracket: one sub-piece either side, kept inside the segment (a is smooth only there) */
    const double h = (p->t[kb + 1] - p->t[kb]) / MRC__DENSE_SUB;
    const double lo = *tmin - h > p->t[kb] ? *tmin - h : p->t[kb];
    const double hi = *tmin + h < p->t[kb + 1] ? *tmin + h : p->t[kb + 1];
    pulse_amin_ctx c;
    double tm, gm;
    c.p = p;
    c.k = kb;
    if (hi > lo && mrc_maximize(pulse_neg_a_scalar, &c, lo, hi, *tmin, 1e-9 * (hi - lo), &tm, &gm) == MRC_OK &&
        -gm < *amin) {
      *amin = -gm;
      *tmin = tm;
    }
  }
}

/* ---- recording a run ----------------------------------------------------------------------- */

typedef struct pulse_recorder {
  mrc_pulse *p;
  int node;
  size_t n;           /* knots recorded */
  double x0;          /* the node's position at the start */
  int failed;         /* MRC_ERR_NOMEM while recording */
  mrc_monitor_fn user; /* the caller's monitor and its values, called first */
  void *user_data;
  size_t n_user;
} pulse_recorder;

static int pulse_record(double t, const double *y, const double *x, const double *v, const double *a, const double *d,
                  const double *ddot, const double *f, double *g, void *user) {
  pulse_recorder *r = (pulse_recorder *)user;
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
  pulse_recorder r;
  mrc_result *res = NULL;
  size_t k;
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
    /* the caller's struct as it compiled it, over this version's defaults (as mrc_sim_run reads it) */
    size_t size;
    memcpy(&size, o, sizeof size);
    if (size < offsetof(mrc_sim_options, peaks) + sizeof(int64_t))
      return mrc__fail(p->err, MRC_ERR_SIZE, "mrc_sim_options.size = %zu (set it with mrc_sim_options_init)", size);
    memcpy(&so, o, size < sizeof so ? size : sizeof so);
    so.size = sizeof so;
  }
  memset(&r, 0, sizeof r);
  r.p = p;
  r.node = node;
  r.user = so.n_monitors > 0 ? so.monitor : NULL;
  r.user_data = so.monitor_user;
  r.n_user = so.n_monitors;
  if (so.n_monitors > 0 && so.monitor == NULL)
    return mrc__fail(p->err, MRC_ERR_NULL, "n_monitors = %zu without a monitor", so.n_monitors);
  so.monitor = pulse_record;
  so.monitor_user = &r;
  so.n_monitors = r.n_user + 1;
  rc = mrc_sim_run(net, &so, &res);
  if (rc != MRC_OK) {
    if (r.failed) return mrc__fail(p->err, r.failed, "recording %zu knots of node %d", r.n, node);
    return mrc__fail(p->err, rc, "the crash run: %s", mrc_net_errmsg(net));
  }
  if (r.n < 2) {
    mrc_result_free(res);
    return mrc__fail(p->err, MRC_ERR_RANGE, "the run gave %zu knots, a pulse needs 2", r.n);
  }
  p->n = r.n;
  p->dense = 1;
  p->has[MRC_AXIS_X] = 1;
  p->has[MRC_AXIS_Y] = p->has[MRC_AXIS_Z] = 0;
  p->abs_int[0] = 0.0;
  for (k = 0; k + 1 < p->n; k++) p->abs_int[k + 1] = p->abs_int[k] + mrc__dense_abs_integral(p, k, p->t[k], p->t[k + 1]);
  if (out != NULL)
    *out = res;
  else
    mrc_result_free(res);
  return mrc__fail(p->err, MRC_OK, NULL);
}
