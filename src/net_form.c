/* net_form.c -- the formulations of a network for a crash run, owned by the network (net_run.h):
 * the plain one, where every state is integrated as it is, and the hysteresis-exact one, where
 * the Bouc-Wen variable z of every MRA element is the closed-form function of its relative stroke
 * w = d - y (hysteresis.h) along each stretch where the relative rate wdot = ddot - ydot keeps its
 * sign s. Each MRA element's switching function is s*wdot: its sign change is the event at which
 * the element's turning reference (s, w_r, theta_r) turns to the new direction. The file also
 * gives a run its read-only view of node and element outputs and evaluates single quantities from
 * the few state components they depend on, which keeps the cost of locating extrema per step
 * proportional to the network's size. */
#include "net_impl.h"
#include "mra_jac.h"

#include <math.h>
#include <string.h>

/* Per-step data of the hysteresis formulation: per switching function (s, w_r, theta_r). */
enum { REF = 3 };
/* The largest cluster of massless nodes whose velocities a single quantity solves on its own. */
enum { MRC__CLUSTER_MAX = 16 };

struct mrc__form {
  mrc_net *net;
  int kind; /* mrc_formulation */
  mrc__net_view view;
  double *a, *mass;     /* per node */
  int *node_kind, *elem_kind;
  size_t *is, *ie;      /* per element */
  int *adj_start, *adj; /* elements incident to each node, in element order (CSR) */
  size_t *sten;         /* stencil scratch */
  /* clusters: massless nodes joined by elements that can carry a rate (not springs), whose
   * velocities are solved together; a small one can be solved alone (MRC__CLUSTER_MAX nodes) */
  int ncl;
  int *cl_of, *cl_pos;     /* per node: its cluster (-1 unless massless), its place in it */
  int *cl_start, *cl_node; /* the nodes of each cluster, in massless-index order */
  int *cl_estart, *cl_elem;/* the elements incident to each cluster, in element order */
  int *cl_stamp, stamp;    /* which clusters one local evaluation has solved */
  double *vloc;            /* per node: velocities of the massless nodes solved locally */
  double *cC, *cr;         /* a cluster's system */
  /* hysteresis formulation */
  size_t nsw;           /* switching functions: one per MRA element (hysteresis formulation),
                           then one per element with modes (every formulation) */
  size_t nhyst;         /* of which the MRA elements' */
  int *sw_elem;         /* element of switching function j */
  int *sw_of;           /* per element: its switching function, -1 for none */
  mrc__bw *bw;          /* per switching function: the closed form */
  double *data;         /* the current per-step data: REF per MRA switching function, then
                           MRC__MODE_DATA per element with modes */
  const double *active; /* the data evaluations use: data, or a saved copy */
};

static void build_clusters(mrc__form *f);

/* Selects the per-step data evaluations use; the network reads its elements' modes from it. */
static void set_active(mrc__form *f, const double *buf) {
  f->active = buf;
  f->net->mdata = f->nsw > f->nhyst ? buf + REF * f->nhyst : NULL;
  f->net->href = f->nhyst > 0 ? buf : NULL; /* the evaluator's closed-form z (net_eval.c) */
}

/* ---- the network as a run sees it ------------------------------------------------------------ */

char *mrc__net_errbuf(mrc_net *net) { return net->err; }
const mrc_allocator *mrc__net_allocator(const mrc_net *net) { return &net->alloc; }
int mrc__net_is_finalized(const mrc_net *net) { return net->finalized; }
int mrc__net_busy(const mrc_net *net) { return net->busy; }
void mrc__net_set_busy(mrc_net *net, int busy) { net->busy = busy; }

/* ---- lifetime ---------------------------------------------------------------------------------- */

/* Bytes of a region of `count` items of `size` bytes, rounded up to keep doubles aligned. */
static size_t region(size_t count, size_t size) {
  const size_t b = count * size, al = sizeof(double);
  return (b + al - 1) / al * al;
}

/* Checks that every MRA element has a closed-form hysteresis and a state inside its bounds. */
static int hyst_check(mrc__form *f, const double *y) {
  mrc_net *net = f->net;
  size_t j;
  for (j = 0; j < f->nhyst; j++) {
    const int i = f->sw_elem[j];
    const mrc__element *e = &net->els[i];
    double z;
    int rc = mrc__bw_init(&f->bw[j], e->p, net->err);
    if (rc != MRC_OK) return rc;
    z = y[e->is + MRC_MRA_STATE_Z];
    if (!mrc__bw_inside(&f->bw[j], z) || !mrc__bw_inside(&f->bw[j], -z))
      return mrc__fail(net->err, MRC_ERR_VALUE,
                       "MRA element %d: initial z = %g m lies outside the Bouc-Wen bounds of the hysteresis-exact "
                       "method",
                       i, z);
  }
  return MRC_OK;
}

/* The view's static parts and the incidence lists. */
static void fill_layout(mrc__form *f) {
  const mrc_net *net = f->net;
  int i, k;
  for (i = 0; i < net->nn; i++) {
    f->node_kind[i] = net->nodes[i].kind;
    f->mass[i] = net->nodes[i].kind == MRC_NODE_MASS ? net->nodes[i].m : 0.0;
    f->adj_start[i + 1] = 0;
  }
  f->adj_start[0] = 0;
  for (i = 0; i < net->ne; i++) {
    const mrc__element *e = &net->els[i];
    f->elem_kind[i] = e->kind;
    f->is[i] = e->is == MRC__NONE ? MRC__NO_STATE : e->is;
    f->ie[i] = e->ie;
    f->sw_of[i] = -1;
    f->adj_start[e->a + 1]++;
    f->adj_start[e->b + 1]++;
  }
  for (i = 0; i < net->nn; i++) f->adj_start[i + 1] += f->adj_start[i];
  for (i = 0; i < net->nn; i++) f->a[i] = 0.0; /* running fill counter per node, then zeroed */
  for (i = 0; i < net->ne; i++) {
    const mrc__element *e = &net->els[i];
    f->adj[f->adj_start[e->a] + (int)f->a[e->a]++] = i;
    f->adj[f->adj_start[e->b] + (int)f->a[e->b]++] = i;
  }
  for (i = 0; i < net->nn; i++) f->a[i] = 0.0;
  f->nsw = 0;
  if (f->kind == MRC_FORMULATION_HYSTERESIS) {
    for (k = 0; k < net->ne; k++) {
      if (net->els[k].kind != MRC_ELEMENT_MRA) continue;
      f->sw_of[k] = (int)f->nsw;
      f->sw_elem[f->nsw++] = k;
    }
  }
  f->nhyst = f->nsw;
  for (k = 0; k < net->ne; k++) {
    if (!mrc__has_modes(net->els[k].kind)) continue;
    f->sw_of[k] = (int)f->nsw;
    f->sw_elem[f->nsw++] = k;
  }
  f->view.nn = net->nn;
  f->view.ne = net->ne;
  f->view.n_state = net->n_state;
  f->view.x = net->wx;
  f->view.v = net->wv;
  f->view.a = f->a;
  f->view.d = net->wd;
  f->view.ddot = net->wdd;
  f->view.f = net->wf;
  f->view.volts = net->wvolt;
  f->view.mass = f->mass;
  f->view.node_kind = f->node_kind;
  f->view.elem_kind = f->elem_kind;
  f->view.is = f->is;
  f->view.ie = f->ie;
}

int mrc__form_open(mrc_net *net, int formulation, mrc__form **out) {
  const size_t nn = (size_t)net->nn, ne = (size_t)net->ne;
  size_t nmra = 0, nmodal = 0, bytes, off = 0;
  int i;
  mrc__form *f;
  char *mem;
  *out = NULL;
  if (formulation != MRC_FORMULATION_PLAIN && formulation != MRC_FORMULATION_HYSTERESIS)
    return mrc__fail(net->err, MRC_ERR_VALUE, "formulation %d is not an mrc_formulation (0 plain, 1 hysteresis)",
                     formulation);
  for (i = 0; i < net->ne; i++) nmra += net->els[i].kind == MRC_ELEMENT_MRA;
  for (i = 0; i < net->ne; i++) nmodal += (size_t)mrc__has_modes(net->els[i].kind);
  /* the regions carved below, each rounded as CARVE rounds it */
  bytes = region(1, sizeof *f) + 2 * region(nn, sizeof(double)) + region(REF * nmra + MRC__MODE_DATA * nmodal, sizeof(double)) +
          region(nmra, sizeof(mrc__bw)) + 2 * region(ne, sizeof(size_t)) + region(nn, sizeof(int)) +
          region(ne, sizeof(int)) + region(nn + 1, sizeof(int)) + region(2 * ne, sizeof(int)) +
          region(ne, sizeof(int)) + region(nmra + nmodal, sizeof(int));
  /* stencil scratch: a node's acceleration reads at most 7 components per incident element and
   * per element incident to the clusters it needs (each element is incident to at most two) */
  bytes += region(21 * ne + 8, sizeof(size_t));
  bytes += 3 * region(nn, sizeof(int)) + 2 * region(nn + 1, sizeof(int)) + region(2 * ne, sizeof(int)) +
           region(2 * nn, sizeof(int)) + region(nn, sizeof(double)) +
           region(MRC__CLUSTER_MAX * MRC__CLUSTER_MAX, sizeof(double)) + region(MRC__CLUSTER_MAX, sizeof(double));
  mem = (char *)mrc__calloc(&net->alloc, 1, bytes);
  if (mem == NULL) return mrc__fail(net->err, MRC_ERR_NOMEM, "run formulation (%zu bytes)", bytes);
#define CARVE(ptr, type, count)                                                                    \
  do {                                                                                             \
    (ptr) = (type *)(void *)(mem + off);                                                           \
    off += region((count), sizeof(type));                                                          \
  } while (0)
  CARVE(f, mrc__form, 1);
  f->net = net;
  f->kind = formulation;
  CARVE(f->a, double, nn);
  CARVE(f->mass, double, nn);
  CARVE(f->data, double, REF * nmra + MRC__MODE_DATA * nmodal);
  CARVE(f->bw, mrc__bw, nmra);
  CARVE(f->is, size_t, ne);
  CARVE(f->ie, size_t, ne);
  CARVE(f->node_kind, int, nn);
  CARVE(f->elem_kind, int, ne);
  CARVE(f->adj_start, int, nn + 1);
  CARVE(f->adj, int, 2 * ne);
  CARVE(f->sw_of, int, ne);
  CARVE(f->sw_elem, int, nmra + nmodal);
  CARVE(f->sten, size_t, 21 * ne + 8);
  CARVE(f->cl_of, int, nn);
  CARVE(f->cl_pos, int, nn);
  CARVE(f->cl_start, int, nn + 1);
  CARVE(f->cl_node, int, nn);
  CARVE(f->cl_estart, int, nn + 1);
  CARVE(f->cl_elem, int, 2 * ne);
  CARVE(f->cl_stamp, int, 2 * nn); /* twice: the second half is scratch of the cluster build */
  CARVE(f->vloc, double, nn);
  CARVE(f->cC, double, MRC__CLUSTER_MAX * MRC__CLUSTER_MAX);
  CARVE(f->cr, double, MRC__CLUSTER_MAX);
#undef CARVE
  fill_layout(f);
  build_clusters(f);
  set_active(f, f->data);
  if (f->nhyst > 0) net->form = f;
  net->hbw = f->bw;
  *out = f;
  return MRC_OK;
}

void mrc__form_close(mrc__form *f) {
  mrc_net *net;
  if (f == NULL) return;
  net = f->net;
  net->form = NULL;
  net->mdata = NULL;
  net->href = NULL;
  net->hbw = NULL;
  mrc__free(&net->alloc, f);
}

const mrc__net_view *mrc__form_view(const mrc__form *f) { return &f->view; }

/* ---- evaluation -------------------------------------------------------------------------------- */

static void accelerations(mrc__form *f) {
  const mrc_net *net = f->net;
  int i;
  for (i = 0; i < net->nn; i++) f->a[i] = net->wfs[i] * net->nodes[i].inv_m;
}

int mrc__form_eval(mrc__form *f, double t, const double *y) {
  const int rc = mrc__net_kinematics(f->net, y);
  (void)t;
  if (rc != MRC_OK) return rc;
  accelerations(f);
  return MRC_OK;
}

int mrc__form_rhs(mrc__form *f, double t, const double *y, double *dydt) {
  const int rc = mrc__net_rhs(f->net, t, y, dydt);
  if (rc != MRC_OK) return rc;
  accelerations(f);
  return MRC_OK;
}

void mrc__form_view_complete(mrc__form *f) { accelerations(f); }

int mrc__form_rhs_callback(double t, const double *y, double *dydt, void *form) {
  return mrc__net_rhs(((mrc__form *)form)->net, t, y, dydt);
}

size_t mrc__form_error_mask(const mrc__form *f, unsigned char *in_norm) {
  const mrc_net *net = f->net;
  size_t k, j;
  for (k = 0; k < net->n_state; k++) in_norm[k] = 1;
  /* the plain formulation integrates z as the state it is (see net_run.h) */
  if (f->kind != MRC_FORMULATION_HYSTERESIS) return 0;
  for (j = 0; j < f->nhyst; j++) in_norm[net->els[f->sw_elem[j]].is + MRC_MRA_STATE_Z] = 0;
  return f->nhyst;
}

size_t mrc__form_outputs(const mrc__form *f, unsigned char *is_output) {
  const mrc_net *net = f->net;
  const size_t nz = f->kind == MRC_FORMULATION_HYSTERESIS ? f->nhyst : 0;
  size_t k;
  int i;
  for (k = 0; k < net->n_state; k++) is_output[k] = 0;
  for (i = 0; i < net->ne; i++) is_output[net->els[i].ie] = 1; /* no law reads an absorbed energy */
  for (k = 0; k < nz; k++) is_output[net->els[f->sw_elem[k]].is + MRC_MRA_STATE_Z] = 1;
  return (size_t)net->ne + nz;
}

/* ---- the hysteresis formulation -------------------------------------------------------------- */

double mrc__form_mra_z(const mrc__form *f, int elem, double w) {
  const int j = f->sw_of[elem];
  const double *r = f->active + REF * (size_t)j;
  return r[0] * mrc__bw_value(&f->bw[j], r[2] + r[0] * (w - r[1]));
}

double mrc__form_mra_sense(const mrc__form *f, int elem) { return f->active[REF * (size_t)f->sw_of[elem]]; }

/* Relative stroke w = d - y of MRA element e at state y. */
static double rel_stroke(const mrc_net *net, const mrc__element *e, const double *y) {
  return mrc__node_x(net, y, e->a) - mrc__node_x(net, y, e->b) - y[e->is + MRC_MRA_STATE_Y];
}

/* wdot = ddot - ydot of MRA element i after the kinematics at y (ydot by eq 2 with the closed-form
 * z; it does not depend on the commanded voltage, so no controller is needed). */
static double rel_rate(const mrc_net *net, int i, const double *y) {
  const mrc__element *e = &net->els[i];
  double s3[MRC_MRA_STATE_COUNT], ds[MRC_MRA_STATE_COUNT];
  memcpy(s3, y + e->is, sizeof s3);
  s3[MRC_MRA_STATE_Z] = net->wz[i];
  mrc__mra_derivs(e->p, s3, net->wd[i], net->wdd[i], 0.0, ds);
  return net->wdd[i] - ds[MRC_MRA_STATE_Y];
}

/* The modes at the start: as the state gives them, then each contact closed exactly where it
 * carries a positive force (which needs the rates, so one evaluation in the first modes). */
static int modes_start(mrc__form *f, double t, const double *y) {
  mrc_net *net = f->net;
  size_t j;
  int rc;
  for (j = f->nhyst; j < f->nsw; j++) {
    const mrc__element *e = &net->els[f->sw_elem[j]];
    const double d = mrc__node_x(net, y, e->a) - mrc__node_x(net, y, e->b);
    mrc__elem_mode_from_state(e, y, d, f->data + REF * f->nhyst + MRC__MODE_DATA * (j - f->nhyst));
  }
  rc = mrc__form_eval(f, t, y);
  if (rc != MRC_OK) return rc;
  for (j = f->nhyst; j < f->nsw; j++) {
    const int i = f->sw_elem[j];
    const mrc__element *e = &net->els[i];
    double *md = f->data + REF * f->nhyst + MRC__MODE_DATA * (j - f->nhyst);
    if (e->kind != MRC_ELEMENT_CONTACT) continue;
    md[0] = MRC__CONTACT_CLOSED;
    md[0] = mrc__elem_switch_value(e, y, net->wd[i], net->wdd[i], net->wf[i], md) > 0.0 ? MRC__CONTACT_CLOSED
                                                                                        : MRC__CONTACT_OPEN;
  }
  return MRC_OK;
}

int mrc__form_start(mrc__form *f, double t, const double *y) {
  mrc_net *net = f->net;
  size_t j;
  int rc, node;
  /* masses may have been set since the formulation was opened (a batch reruns one) */
  for (node = 0; node < net->nn; node++)
    f->mass[node] = net->nodes[node].kind == MRC_NODE_MASS ? net->nodes[node].m : 0.0;
  if (f->nsw == 0) return MRC_OK;
  set_active(f, f->data);
  if (f->nsw > f->nhyst) {
    rc = modes_start(f, t, y);
    if (rc != MRC_OK) return rc;
  }
  if (f->nhyst == 0) return MRC_OK;
  rc = hyst_check(f, y);
  if (rc != MRC_OK) return rc;
  /* each stretch starts at the current w and z in the positive direction; one evaluation then
   * gives every wdot, since z at the reference point does not depend on the direction chosen */
  for (j = 0; j < f->nhyst; j++) {
    const mrc__element *e = &net->els[f->sw_elem[j]];
    double *r = f->data + REF * j;
    r[0] = 1.0;
    r[1] = rel_stroke(net, e, y);
    r[2] = mrc__bw_phase(&f->bw[j], y[e->is + MRC_MRA_STATE_Z]);
  }
  rc = mrc__form_eval(f, t, y);
  if (rc != MRC_OK) return rc;
  for (j = 0; j < f->nhyst; j++) {
    const int i = f->sw_elem[j];
    double *r = f->data + REF * j;
    if (rel_rate(net, i, y) < 0.0) {
      r[0] = -1.0;
      r[2] = mrc__bw_phase(&f->bw[j], -y[net->els[i].is + MRC_MRA_STATE_Z]);
    }
  }
  return MRC_OK;
}

size_t mrc__form_switch_count(const mrc__form *f) { return f->nsw; }

void mrc__form_switches(const mrc__form *f, const double *y, double *g) {
  const mrc_net *net = f->net;
  size_t j;
  for (j = 0; j < f->nhyst; j++) g[j] = f->active[REF * j] * rel_rate(net, f->sw_elem[j], y);
  for (; j < f->nsw; j++) {
    const int i = f->sw_elem[j];
    g[j] = mrc__elem_switch_value(&net->els[i], y, net->wd[i], net->wdd[i], net->wf[i],
                                  net->mdata + MRC__MODE_DATA * (j - f->nhyst));
  }
}

/* atol + rtol |v|: the error test's scale of a state component of value v. */
static double tol_scale(double v, double rtol, double atol) { return atol + rtol * fabs(v); }

/* |d ydot/dy| = |alpha dz/dw + k0| / (c0 + c1) of an MRA with parameters p and coefficients
 * alpha, c0, c1 (eqs 4-6) at z on a stretch of direction sense: the decay rate of its internal
 * coordinate, and the rate's resolution per unit of w. */
static double mra_decay_rate(const double *p, double alpha, double c0, double c1, double z, double sense) {
  return fabs(alpha * mrc__mra_dz_dw(p, z, sense) + p[MRC_MRA_K0]) / (c0 + c1);
}

double mrc__form_switch_resolution(const mrc__form *f, size_t j, const double *y, double rtol, double atol,
                                   double *stroke) {
  const mrc_net *net = f->net;
  const mrc__element *e;
  const mrc__node *na, *nb;
  const double *p;
  double alpha, c0, c1, kw, kv, ku, sw, rate;
  int i;
  *stroke = 0.0;
  if (j >= f->nhyst) return 0.0;
  i = f->sw_elem[j];
  e = &net->els[i];
  p = e->p;
  na = &net->nodes[e->a];
  nb = &net->nodes[e->b];
  /* w = x_a - x_b - y and wdot = ddot - ydot with ydot = (alpha z(w) + c0 ddot + k0 w) / (c0 + c1):
   * dwdot/dw = -(alpha dz/dw + k0) / (c0 + c1) on the stretch, dwdot/dv = c1 / (c0 + c1) at a mass
   * end, dwdot/du = -(alpha_b z + c0_b ddot - ydot (c0_b + c1_b)) / (c0 + c1) (alpha, c0, c1 are
   * linear in u); a massless end's velocity is no state and is not counted */
  mrc__mra_coefs(p, y[e->is + MRC_MRA_STATE_U], &alpha, &c0, &c1);
  kw = mra_decay_rate(p, alpha, c0, c1, net->wz[i], f->active[REF * j]);
  kv = fabs(c1 / (c0 + c1));
  {
    double s3[MRC_MRA_STATE_COUNT], ydot;
    memcpy(s3, y + e->is, sizeof s3);
    s3[MRC_MRA_STATE_Z] = net->wz[i];
    (void)mrc__mra_force_at(p, s3, net->wd[i], net->wdd[i], &ydot);
    ku = fabs(p[MRC_MRA_ALPHA_B] * net->wz[i] + p[MRC_MRA_C0B] * net->wdd[i] - ydot * (p[MRC_MRA_C0B] + p[MRC_MRA_C1B])) /
         (c0 + c1);
  }
  sw = tol_scale(y[e->is + MRC_MRA_STATE_Y], rtol, atol);
  if (na->ix != MRC__NONE) sw += tol_scale(y[na->ix], rtol, atol);
  if (nb->ix != MRC__NONE) sw += tol_scale(y[nb->ix], rtol, atol);
  rate = kw * sw + ku * tol_scale(y[e->is + MRC_MRA_STATE_U], rtol, atol);
  if (na->kind == MRC_NODE_MASS) rate += kv * tol_scale(y[na->iv], rtol, atol);
  if (nb->kind == MRC_NODE_MASS) rate += kv * tol_scale(y[nb->iv], rtol, atol);
  *stroke = sw;
  return rate;
}

double mrc__form_switch_stiffness(const mrc__form *f, size_t j, const double *y) {
  const mrc__element *e;
  double alpha, c0, c1;
  if (j >= f->nhyst) return 0.0;
  e = &f->net->els[f->sw_elem[j]];
  mrc__mra_coefs(e->p, y[e->is + MRC_MRA_STATE_U], &alpha, &c0, &c1);
  return mra_decay_rate(e->p, alpha, c0, c1, y[e->is + MRC_MRA_STATE_Z], f->active[REF * j]);
}

double mrc__form_switch_position(const mrc__form *f, size_t j, const double *y) {
  if (j >= f->nhyst) return 0.0;
  return f->active[REF * j] * rel_stroke(f->net, &f->net->els[f->sw_elem[j]], y);
}

size_t mrc__form_switch_linear(const mrc__form *f, size_t j, size_t *idx, double *coef) {
  const mrc_net *net = f->net;
  const mrc__element *e;
  const double s = f->active[REF * j];
  size_t m = 0;
  if (j >= f->nhyst) return 0;
  e = &net->els[f->sw_elem[j]];
  /* s wdot = s (xdot_a - xdot_b - ydot); a fixed node's x is no state and has no rate */
  if (net->nodes[e->a].ix != MRC__NONE) idx[m] = net->nodes[e->a].ix, coef[m++] = s;
  if (net->nodes[e->b].ix != MRC__NONE) idx[m] = net->nodes[e->b].ix, coef[m++] = -s;
  idx[m] = e->is + MRC_MRA_STATE_Y, coef[m++] = -s;
  return m;
}

/* The switch of an element with modes: its new mode from the kinematics at y. */
static int mode_switch(mrc__form *f, size_t j, double *y, int *elem, double *rate) {
  mrc_net *net = f->net;
  const int i = f->sw_elem[j];
  int rc = mrc__net_kinematics(net, y);
  *elem = i;
  *rate = net->wdd[i];
  if (rc != MRC_OK) return -1;
  return mrc__elem_switch(&net->els[i], y, net->wd[i], net->wdd[i], net->wf[i],
                          f->data + REF * f->nhyst + MRC__MODE_DATA * (j - f->nhyst));
}

int mrc__form_switch(mrc__form *f, size_t j, double *y, int *elem, double *rate) {
  const mrc_net *net = f->net;
  size_t k;
  set_active(f, f->data);
  *elem = -1;
  *rate = 0.0;
  if (j >= f->nhyst) {
    /* the MRAs' z (carried along as output in the hysteresis formulation) continue as they are */
    return mode_switch(f, j, y, elem, rate);
  }
  /* every z continues from its closed form; the reversing element turns */
  for (k = 0; k < f->nhyst; k++) {
    const int i = f->sw_elem[k];
    const mrc__element *e = &net->els[i];
    y[e->is + MRC_MRA_STATE_Z] = mrc__form_mra_z(f, i, rel_stroke(net, e, y));
  }
  {
    const mrc__element *e = &net->els[f->sw_elem[j]];
    double *r = f->data + REF * j;
    const double w = rel_stroke(net, e, y), z = y[e->is + MRC_MRA_STATE_Z];
    r[0] = -r[0];
    r[1] = w;
    r[2] = mrc__bw_phase(&f->bw[j], r[0] * z);
  }
  return -1;
}

void mrc__form_closed_form(const mrc__form *f, double *y) {
  const mrc_net *net = f->net;
  size_t j;
  for (j = 0; j < f->nhyst; j++) {
    const int i = f->sw_elem[j];
    const mrc__element *e = &net->els[i];
    y[e->is + MRC_MRA_STATE_Z] = mrc__form_mra_z(f, i, rel_stroke(net, e, y));
  }
}

size_t mrc__form_data_size(const mrc__form *f) { return REF * f->nhyst + MRC__MODE_DATA * (f->nsw - f->nhyst); }
void mrc__form_save(const mrc__form *f, double *buf) {
  const size_t n = mrc__form_data_size(f);
  if (n > 0) memcpy(buf, f->data, n * sizeof(double));
}
void mrc__form_load(mrc__form *f, const double *buf) {
  const size_t n = mrc__form_data_size(f);
  if (n > 0) memcpy(f->data, buf, n * sizeof(double));
  set_active(f, f->data);
}
void mrc__form_use(mrc__form *f, const double *buf) { set_active(f, buf != NULL ? buf : f->data); }

/* ---- single quantities from their stencils ----------------------------------------------------- */

static double node_v(const mrc_net *net, const double *y, int i) {
  const mrc__node *nd = &net->nodes[i];
  return nd->iv != MRC__NONE ? y[nd->iv] : 0.0;
}

/* f0 and c of element i at compression d and state y: the element contract as the kinematics
 * evaluates it (same operations, so the same rounding). */
static void element_affine(const mrc__form *f, int i, const double *y, double d, double *f0, double *c) {
  const mrc__element *e = &f->net->els[i];
  switch (e->kind) {
  case MRC_ELEMENT_SPRING:
    *f0 = e->k * (d - e->d0);
    *c = 0.0;
    return;
  case MRC_ELEMENT_DASHPOT:
    *f0 = 0.0;
    *c = e->c;
    return;
  case MRC_ELEMENT_CONTACT:
  case MRC_ELEMENT_CRUSH: {
    double md[MRC__MODE_DATA];
    mrc__elem_affine(e, y, d, mrc__net_modes(f->net, e, y, d, md), f0, c);
    return;
  }
  default:
    if (f->net->form != NULL) {
      double s3[MRC_MRA_STATE_COUNT];
      memcpy(s3, y + e->is, sizeof s3);
      s3[MRC_MRA_STATE_Z] = mrc__form_mra_z(f, i, d - s3[MRC_MRA_STATE_Y]);
      mrc__mra_affine(e->p, s3, d, f0, c);
    } else {
      mrc__mra_affine(e->p, y + e->is, d, f0, c);
    }
    *f0 *= e->count;
    *c *= e->count;
    return;
  }
}

/* Appends the state components of element i's force to s (returns the new count). */
static size_t element_stencil(const mrc_net *net, int i, size_t *s, size_t n) {
  const mrc__element *e = &net->els[i];
  const int ends[2] = {e->a, e->b};
  int k;
  for (k = 0; k < 2; k++) {
    const mrc__node *nd = &net->nodes[ends[k]];
    if (nd->ix != MRC__NONE) s[n++] = nd->ix;
    if (nd->iv != MRC__NONE) s[n++] = nd->iv;
  }
  for (k = 0; k < e->nis; k++) s[n++] = e->is + (size_t)k;
  return n;
}

/* ---- clusters of massless nodes ---------------------------------------------------------------- */

static int uf_find(int *parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

/* Groups the massless nodes into clusters: two are in one cluster when an element that can carry
 * a rate (any but a spring) joins them, so the force balance couples their velocities. */
static void build_clusters(mrc__form *f) {
  const mrc_net *net = f->net;
  int *parent = f->cl_stamp + net->nn, *root_cl = f->cl_stamp;
  int i, c;
  for (i = 0; i < net->nn; i++) {
    parent[i] = i;
    root_cl[i] = -1;
    f->cl_of[i] = -1;
  }
  for (i = 0; i < net->ne; i++) {
    const mrc__element *e = &net->els[i];
    if (e->kind == MRC_ELEMENT_SPRING || net->nodes[e->a].kind != MRC_NODE_MASSLESS ||
        net->nodes[e->b].kind != MRC_NODE_MASSLESS)
      continue;
    parent[uf_find(parent, e->a)] = uf_find(parent, e->b);
  }
  f->ncl = 0;
  for (i = 0; i < net->nn; i++) {
    int r;
    if (net->nodes[i].kind != MRC_NODE_MASSLESS) continue;
    r = uf_find(parent, i);
    if (root_cl[r] < 0) root_cl[r] = f->ncl++;
    f->cl_of[i] = root_cl[r];
  }
  /* nodes of each cluster in node order (the order of their massless indices) */
  for (c = 0; c <= f->ncl; c++) f->cl_start[c] = 0;
  for (i = 0; i < net->nn; i++)
    if (f->cl_of[i] >= 0) f->cl_start[f->cl_of[i] + 1]++;
  for (c = 0; c < f->ncl; c++) f->cl_start[c + 1] += f->cl_start[c];
  for (c = 0; c < f->ncl; c++) root_cl[c] = 0; /* fill counters */
  for (i = 0; i < net->nn; i++) {
    const int k = f->cl_of[i];
    if (k < 0) continue;
    f->cl_pos[i] = root_cl[k];
    f->cl_node[f->cl_start[k] + root_cl[k]++] = i;
  }
  /* elements incident to each cluster, in element order, once each */
  for (c = 0; c <= f->ncl; c++) f->cl_estart[c] = 0;
  for (i = 0; i < net->ne; i++) {
    const int ka = f->cl_of[net->els[i].a], kb = f->cl_of[net->els[i].b];
    if (ka >= 0) f->cl_estart[ka + 1]++;
    if (kb >= 0 && kb != ka) f->cl_estart[kb + 1]++;
  }
  for (c = 0; c < f->ncl; c++) f->cl_estart[c + 1] += f->cl_estart[c];
  for (c = 0; c < f->ncl; c++) root_cl[c] = 0;
  for (i = 0; i < net->ne; i++) {
    const int ka = f->cl_of[net->els[i].a], kb = f->cl_of[net->els[i].b];
    if (ka >= 0) f->cl_elem[f->cl_estart[ka] + root_cl[ka]++] = i;
    if (kb >= 0 && kb != ka) f->cl_elem[f->cl_estart[kb] + root_cl[kb]++] = i;
  }
  for (i = 0; i < 2 * net->nn; i++) f->cl_stamp[i] = 0;
  f->stamp = 0;
}

static int cluster_size(const mrc__form *f, int c) { return f->cl_start[c + 1] - f->cl_start[c]; }

/* In-place Cholesky solve of the n x n SPD system C v = r (row-major), the network's own
 * algorithm, so that a cluster solved alone gets the velocities the whole system gives it. */
static int cluster_cholesky(double *C, double *r, int n) {
  int i, j, k;
  for (j = 0; j < n; j++) {
    double s = C[j * n + j];
    for (k = 0; k < j; k++) s -= C[j * n + k] * C[j * n + k];
    if (!(s > 0.0)) return MRC_ERR_SINGULAR;
    s = sqrt(s);
    C[j * n + j] = s;
    for (i = j + 1; i < n; i++) {
      double t = C[i * n + j];
      for (k = 0; k < j; k++) t -= C[i * n + k] * C[j * n + k];
      C[i * n + j] = t / s;
    }
  }
  for (i = 0; i < n; i++) {
    double t = r[i];
    for (k = 0; k < i; k++) t -= C[i * n + k] * r[k];
    r[i] = t / C[i * n + i];
  }
  for (i = n - 1; i >= 0; i--) {
    double t = r[i];
    for (k = i + 1; k < n; k++) t -= C[k * n + i] * r[k];
    r[i] = t / C[i * n + i];
  }
  return MRC_OK;
}

/* Velocity of node i at state y; massless nodes' from vloc (their cluster solved). */
static double local_v(const mrc__form *f, const double *y, int i) {
  return f->cl_of[i] >= 0 ? f->vloc[i] : node_v(f->net, y, i);
}

/* Solves the velocities of cluster c at state y into vloc (once per local evaluation). The force
 * balance is assembled as the network's kinematics assembles it, element by element in order. */
static void cluster_solve(mrc__form *f, int c, const double *y) {
  const mrc_net *net = f->net;
  const int n = cluster_size(f, c);
  double *C = f->cC, *r = f->cr;
  int k;
  if (f->cl_stamp[c] == f->stamp) return;
  f->cl_stamp[c] = f->stamp;
  memset(C, 0, (size_t)n * (size_t)n * sizeof *C);
  memset(r, 0, (size_t)n * sizeof *r);
  for (k = f->cl_estart[c]; k < f->cl_estart[c + 1]; k++) {
    const int i = f->cl_elem[k];
    const mrc__element *e = &net->els[i];
    const int ja = f->cl_of[e->a] == c ? f->cl_pos[e->a] : -1, jb = f->cl_of[e->b] == c ? f->cl_pos[e->b] : -1;
    const double d = mrc__node_x(net, y, e->a) - mrc__node_x(net, y, e->b);
    double f0, cc;
    element_affine(f, i, y, d, &f0, &cc);
    /* an end outside the cluster is a mass or fixed node, or (through a spring, cc = 0) a
     * massless node of another cluster, whose velocity then does not enter */
    if (ja >= 0) {
      C[ja * n + ja] += cc;
      r[ja] -= f0;
      if (jb >= 0)
        C[ja * n + jb] -= cc;
      else
        r[ja] += cc * (f->cl_of[e->b] >= 0 ? 0.0 : node_v(net, y, e->b));
    }
    if (jb >= 0) {
      C[jb * n + jb] += cc;
      r[jb] += f0;
      if (ja >= 0)
        C[jb * n + ja] -= cc;
      else
        r[jb] += cc * (f->cl_of[e->a] >= 0 ? 0.0 : node_v(net, y, e->a));
    }
  }
  if (cluster_cholesky(C, r, n) != MRC_OK) {
    /* singular: the whole network's evaluation reports it; here the value is not finite */
    for (k = 0; k < n; k++) r[k] = NAN;
  }
  for (k = 0; k < n; k++) f->vloc[f->cl_node[f->cl_start[c] + k]] = r[k];
}

/* Appends the stencil of node i's velocity: nothing for a mass or fixed node (its own v is added
 * by the caller), its cluster's elements for a massless node. 0 if the cluster is too large. */
static int velocity_stencil(mrc__form *f, int i, size_t *s, size_t *m) {
  const int c = f->cl_of[i];
  int k;
  if (c < 0 || f->cl_stamp[c] == f->stamp) return 1;
  if (cluster_size(f, c) > MRC__CLUSTER_MAX) return 0;
  f->cl_stamp[c] = f->stamp;
  for (k = f->cl_estart[c]; k < f->cl_estart[c + 1]; k++) *m = element_stencil(f->net, f->cl_elem[k], s, *m);
  return 1;
}

/* The velocities element i's rate needs: stencil (solve = 0) or values at y (solve = 1). */
static int element_rate_needs(mrc__form *f, int i, const double *y, int solve, size_t *s, size_t *m) {
  const mrc__element *e = &f->net->els[i];
  const int ends[2] = {e->a, e->b};
  int k;
  for (k = 0; k < 2; k++) {
    if (f->cl_of[ends[k]] < 0) continue;
    if (solve)
      cluster_solve(f, f->cl_of[ends[k]], y);
    else if (!velocity_stencil(f, ends[k], s, m))
      return 0;
  }
  return 1;
}

int mrc__form_stencil(mrc__form *f, int q, int item, const size_t **idx, size_t *n) {
  const mrc_net *net = f->net;
  size_t *s = f->sten, m = 0;
  *idx = s;
  *n = 0;
  f->stamp++; /* marks the clusters already in this stencil */
  switch (q) {
  case MRC__Q_NODE_X:
    if (net->nodes[item].ix != MRC__NONE) s[m++] = net->nodes[item].ix;
    break;
  case MRC__Q_NODE_V:
    if (net->nodes[item].iv != MRC__NONE) s[m++] = net->nodes[item].iv;
    if (!velocity_stencil(f, item, s, &m)) return 0;
    break;
  case MRC__Q_NODE_A: {
    int k;
    if (net->nodes[item].kind != MRC_NODE_MASS) break; /* 0 */
    for (k = f->adj_start[item]; k < f->adj_start[item + 1]; k++) {
      const int i = f->adj[k];
      m = element_stencil(net, i, s, m);
      if (net->els[i].kind != MRC_ELEMENT_SPRING && !element_rate_needs(f, i, NULL, 0, s, &m)) return 0;
    }
    break;
  }
  case MRC__Q_ELEM_D: {
    const mrc__element *e = &net->els[item];
    if (net->nodes[e->a].ix != MRC__NONE) s[m++] = net->nodes[e->a].ix;
    if (net->nodes[e->b].ix != MRC__NONE) s[m++] = net->nodes[e->b].ix;
    break;
  }
  case MRC__Q_ELEM_DDOT:
  case MRC__Q_ELEM_F:
    m = element_stencil(net, item, s, m);
    /* a spring's force needs no velocity (c = 0) */
    if (!(q == MRC__Q_ELEM_F && net->els[item].kind == MRC_ELEMENT_SPRING) &&
        !element_rate_needs(f, item, NULL, 0, s, &m))
      return 0;
    break;
  default: /* MRC__Q_ELEM_E */
    s[m++] = net->els[item].ie;
    break;
  }
  *n = m;
  return 1;
}

/* Force of element i at state y from its stencil (the clusters it needs solved). */
static double element_force(mrc__form *f, int i, const double *y) {
  const mrc_net *net = f->net;
  const mrc__element *e = &net->els[i];
  const double d = mrc__node_x(net, y, e->a) - mrc__node_x(net, y, e->b);
  double f0, c, dd = 0.0;
  if (e->kind != MRC_ELEMENT_SPRING) {
    (void)element_rate_needs(f, i, y, 1, NULL, NULL);
    dd = local_v(f, y, e->a) - local_v(f, y, e->b);
  }
  element_affine(f, i, y, d, &f0, &c);
  return f0 + c * dd;
}

double mrc__form_local(mrc__form *f, int q, int item, const double *y) {
  const mrc_net *net = f->net;
  f->stamp++; /* no cluster solved yet at this state */
  switch (q) {
  case MRC__Q_NODE_X:
    return mrc__node_x(net, y, item);
  case MRC__Q_NODE_V:
    if (f->cl_of[item] >= 0) cluster_solve(f, f->cl_of[item], y);
    return local_v(f, y, item);
  case MRC__Q_NODE_A: {
    /* the force sum in element order, as the kinematics accumulates it */
    double fs = 0.0;
    int k;
    if (net->nodes[item].kind != MRC_NODE_MASS) return 0.0;
    for (k = f->adj_start[item]; k < f->adj_start[item + 1]; k++) {
      const int i = f->adj[k];
      const double force = element_force(f, i, y);
      if (net->els[i].a == item)
        fs -= force;
      else
        fs += force;
    }
    return fs * net->nodes[item].inv_m;
  }
  case MRC__Q_ELEM_D: {
    const mrc__element *e = &net->els[item];
    return mrc__node_x(net, y, e->a) - mrc__node_x(net, y, e->b);
  }
  case MRC__Q_ELEM_DDOT: {
    const mrc__element *e = &net->els[item];
    (void)element_rate_needs(f, item, y, 1, NULL, NULL);
    return local_v(f, y, e->a) - local_v(f, y, e->b);
  }
  case MRC__Q_ELEM_F:
    return element_force(f, item, y);
  default:
    return y[net->els[item].ie];
  }
}
