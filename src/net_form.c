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

#include <string.h>

/* Per-step data of the hysteresis formulation: per switching function (s, w_r, theta_r). */
enum { REF = 3 };

struct mrc__form {
  mrc_net *net;
  int kind; /* mrc_formulation */
  mrc__net_view view;
  double *a, *mass;     /* per node */
  int *node_kind, *elem_kind;
  size_t *is, *ie;      /* per element */
  int *adj_start, *adj; /* elements incident to each node, in element order (CSR) */
  size_t *sten;         /* stencil scratch */
  /* hysteresis formulation */
  size_t nsw;           /* switching functions: one per MRA element */
  int *sw_elem;         /* element of switching function j */
  int *sw_of;           /* per element: its switching function, -1 for none */
  mrc__bw *bw;          /* per switching function: the closed form */
  double *data;         /* the current per-step data, REF per switching function */
  const double *active; /* the data evaluations use: data, or a saved copy */
};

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
  for (j = 0; j < f->nsw; j++) {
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
  size_t nmra = 0, bytes, off = 0;
  int i;
  mrc__form *f;
  char *mem;
  *out = NULL;
  if (formulation != MRC_FORMULATION_PLAIN && formulation != MRC_FORMULATION_HYSTERESIS)
    return mrc__fail(net->err, MRC_ERR_VALUE, "formulation %d is not an mrc_formulation (0 plain, 1 hysteresis)",
                     formulation);
  for (i = 0; i < net->ne; i++) nmra += net->els[i].kind == MRC_ELEMENT_MRA;
  bytes = region(1, sizeof *f) + region(2 * nn, sizeof(double)) + region(REF * nmra, sizeof(double)) +
          region(nmra, sizeof(mrc__bw)) + region(2 * ne, sizeof(size_t)) + region(nn + ne, sizeof(int)) +
          region(nn + 1 + 2 * ne, sizeof(int)) + region(ne + nmra, sizeof(int));
  /* stencil scratch: a node's acceleration reads at most 7 components per incident element */
  bytes += region(7 * ne + 8, sizeof(size_t));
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
  CARVE(f->data, double, REF * nmra);
  CARVE(f->bw, mrc__bw, nmra);
  CARVE(f->is, size_t, ne);
  CARVE(f->ie, size_t, ne);
  CARVE(f->node_kind, int, nn);
  CARVE(f->elem_kind, int, ne);
  CARVE(f->adj_start, int, nn + 1);
  CARVE(f->adj, int, 2 * ne);
  CARVE(f->sw_of, int, ne);
  CARVE(f->sw_elem, int, nmra);
  CARVE(f->sten, size_t, 7 * ne + 8);
#undef CARVE
  fill_layout(f);
  f->active = f->data;
  if (f->nsw > 0) net->form = f;
  *out = f;
  return MRC_OK;
}

void mrc__form_close(mrc__form *f) {
  mrc_net *net;
  if (f == NULL) return;
  net = f->net;
  net->form = NULL;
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
  const int rc = mrc_net_rhs(f->net, t, y, dydt);
  if (rc != MRC_OK) return rc;
  accelerations(f);
  return MRC_OK;
}

int mrc__form_rhs_callback(double t, const double *y, double *dydt, void *form) {
  return mrc_net_rhs(((mrc__form *)form)->net, t, y, dydt);
}

/* ---- the hysteresis formulation -------------------------------------------------------------- */

double mrc__form_mra_z(const mrc__form *f, int elem, double w) {
  const int j = f->sw_of[elem];
  const double *r = f->active + REF * (size_t)j;
  return r[0] * mrc__bw_value(&f->bw[j], r[2] + r[0] * (w - r[1]));
}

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

int mrc__form_start(mrc__form *f, double t, const double *y) {
  mrc_net *net = f->net;
  size_t j;
  int rc;
  if (f->nsw == 0) return MRC_OK;
  rc = hyst_check(f, y);
  if (rc != MRC_OK) return rc;
  f->active = f->data;
  /* each stretch starts at the current w and z in the positive direction; one evaluation then
   * gives every wdot, since z at the reference point does not depend on the direction chosen */
  for (j = 0; j < f->nsw; j++) {
    const mrc__element *e = &net->els[f->sw_elem[j]];
    double *r = f->data + REF * j;
    r[0] = 1.0;
    r[1] = rel_stroke(net, e, y);
    r[2] = mrc__bw_phase(&f->bw[j], y[e->is + MRC_MRA_STATE_Z]);
  }
  rc = mrc__form_eval(f, t, y);
  if (rc != MRC_OK) return rc;
  for (j = 0; j < f->nsw; j++) {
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
  size_t j;
  for (j = 0; j < f->nsw; j++) g[j] = f->active[REF * j] * rel_rate(f->net, f->sw_elem[j], y);
}

void mrc__form_switch(mrc__form *f, size_t j, double *y) {
  const mrc_net *net = f->net;
  size_t k;
  f->active = f->data;
  /* every z continues from its closed form; the reversing element turns */
  for (k = 0; k < f->nsw; k++) {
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
}

size_t mrc__form_data_size(const mrc__form *f) { return REF * f->nsw; }
void mrc__form_save(const mrc__form *f, double *buf) {
  if (f->nsw > 0) memcpy(buf, f->data, REF * f->nsw * sizeof(double));
}
void mrc__form_load(mrc__form *f, const double *buf) {
  if (f->nsw > 0) memcpy(f->data, buf, REF * f->nsw * sizeof(double));
  f->active = f->data;
}
void mrc__form_use(mrc__form *f, const double *buf) { f->active = buf != NULL ? buf : f->data; }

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

static int has_massless(const mrc_net *net, const mrc__element *e) {
  return net->nodes[e->a].kind == MRC_NODE_MASSLESS || net->nodes[e->b].kind == MRC_NODE_MASSLESS;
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
  if (e->is != MRC__NONE) {
    s[n++] = e->is + MRC_MRA_STATE_Y;
    s[n++] = e->is + MRC_MRA_STATE_Z;
    s[n++] = e->is + MRC_MRA_STATE_U;
  }
  return n;
}

int mrc__form_stencil(mrc__form *f, int q, int item, const size_t **idx, size_t *n) {
  const mrc_net *net = f->net;
  size_t *s = f->sten, m = 0;
  *idx = s;
  *n = 0;
  switch (q) {
  case MRC__Q_NODE_X:
    if (net->nodes[item].ix != MRC__NONE) s[m++] = net->nodes[item].ix;
    break;
  case MRC__Q_NODE_V:
    if (net->nodes[item].kind == MRC_NODE_MASSLESS) return 0;
    if (net->nodes[item].iv != MRC__NONE) s[m++] = net->nodes[item].iv;
    break;
  case MRC__Q_NODE_A: {
    int k;
    if (net->nodes[item].kind != MRC_NODE_MASS) break; /* 0 */
    for (k = f->adj_start[item]; k < f->adj_start[item + 1]; k++) {
      const mrc__element *e = &net->els[f->adj[k]];
      if (has_massless(net, e) && e->kind != MRC_ELEMENT_SPRING) return 0;
      m = element_stencil(net, f->adj[k], s, m);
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
  case MRC__Q_ELEM_F: {
    const mrc__element *e = &net->els[item];
    /* a spring's force needs no velocity (c = 0), so massless ends do not matter to it */
    if (has_massless(net, e) && !(q == MRC__Q_ELEM_F && e->kind == MRC_ELEMENT_SPRING)) return 0;
    m = element_stencil(net, item, s, m);
    break;
  }
  default: /* MRC__Q_ELEM_E */
    s[m++] = net->els[item].ie;
    break;
  }
  *n = m;
  return 1;
}

/* Force of element i at state y from its stencil (massless ends only for a spring: rate 0). */
static double element_force(const mrc__form *f, int i, const double *y) {
  const mrc_net *net = f->net;
  const mrc__element *e = &net->els[i];
  const double d = mrc__node_x(net, y, e->a) - mrc__node_x(net, y, e->b);
  const double dd = has_massless(net, e) ? 0.0 : node_v(net, y, e->a) - node_v(net, y, e->b);
  double f0, c;
  element_affine(f, i, y, d, &f0, &c);
  return f0 + c * dd;
}

double mrc__form_local(const mrc__form *f, int q, int item, const double *y) {
  const mrc_net *net = f->net;
  switch (q) {
  case MRC__Q_NODE_X:
    return mrc__node_x(net, y, item);
  case MRC__Q_NODE_V:
    return node_v(net, y, item);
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
    return node_v(net, y, e->a) - node_v(net, y, e->b);
  }
  case MRC__Q_ELEM_F:
    return element_force(f, item, y);
  default:
    return y[net->els[item].ie];
  }
}
