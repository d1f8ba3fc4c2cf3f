/* net_eval.c -- the network's compiled evaluator (net_eval.h): one evaluation of positions,
 * velocities, element forces, node force sums and the right-hand side over a layout made at
 * finalisation, with each element kind in an array of its own, so an evaluation walks compact
 * records and never dispatches on an element's kind. A network without massless nodes is
 * evaluated in one pass per kind; with massless nodes, the affine parts f0 + c*ddot come first,
 * then each massless node's force balance, assembled from the elements at that node in element
 * order: a node whose velocity system is 1x1 (no element that carries a rate joins it to another
 * massless node, the common series arrangement) is solved by one division, and the clusters of
 * two or more nodes by the sparse L D L^T factorisation analysed here once (sparse_chol.c). Node
 * force sums are accumulated in element order. Every sum and product is the one the element laws
 * written element by element give (internal.h, elements.c, and the closed-form z of the
 * hysteresis formulation as net_form.c evaluates it), so the results are those of that
 * evaluation to the last bit and the single quantities net_form.c evaluates on their own agree
 * with them. */
#include "net_eval.h"
#include "sparse_chol.h"

#include <string.h>

/* Every node has its incidences: the elements at it in element order, each with the node's side
 * (-1 at a, +1 at b: the element's force acts as -f on a and +f on b) and, for the force balance
 * of a massless node, the other end when its velocity is known (a mass or fixed node), -1 when
 * that end is massless too. */
typedef struct ev_incidence {
  int e;
  int other;
  double sign;
} ev_incidence;

typedef struct ev_fixed {
  int node, inc0, inc1;
  double x0;
} ev_fixed;

typedef struct ev_mass {
  int node, inc0, inc1;
  size_t ix, iv;
  double inv_m;
} ev_mass;

/* A massless node, with its slot in the cluster system (-1 for a node solved alone). */
typedef struct ev_massless {
  int node, inc0, inc1;
  int slot;
  size_t ix;
} ev_massless;

/* An element's two ends as an evaluation reads them: the state index of each end's position and
 * velocity when it is a mass node (the evaluation reads y itself, so that the element's
 * arithmetic does not wait for the copy into wx, wv), MRC__NONE otherwise (wx, wv: a fixed
 * node's constants, or a massless node's position and solved velocity). */
typedef struct ev_ends {
  size_t xa, xb, va, vb;
  int mf; /* a is a mass node and b a fixed one: the commonest ends, read without a test each */
} ev_ends;

typedef struct ev_spring {
  int e, a, b;
  ev_ends ends;
  size_t ie;
  double k, d0;
} ev_spring;

typedef struct ev_dashpot {
  int e, a, b;
  ev_ends ends;
  size_t ie;
  double c;
} ev_dashpot;

typedef struct ev_mra {
  int e, a, b;
  ev_ends ends;
  int vmode;
  size_t is, ie;
  double count, volts;
  double p[MRC_MRA_PARAM_COUNT];
} ev_mra;

/* Contacts and crush elements: their laws (elements.c) read the element itself. */
typedef struct ev_modal {
  int e, a, b;
  size_t ie;
  const mrc__element *el;
} ev_modal;

struct mrc__eval {
  int nfix, nmass, nml, nspring, ndash, nmra, nmodal;
  ev_fixed *fix;
  ev_mass *mass;
  ev_massless *ml;
  ev_incidence *inc; /* 2 per element, by node */
  ev_spring *spring;
  ev_dashpot *dash;
  ev_mra *mra;
  ev_modal *modal;
  int nctrl, *ctrl; /* the MRAs whose voltage a controller commands (indices into mra) */
  /* massless nodes in clusters of two or more: the system C v = r of their velocities */
  int ncn, nedge;
  int *cn_node;    /* per slot: its node */
  int *edge_elem;  /* per off-diagonal entry: its element (one that carries a rate between two
                      cluster nodes), in element order */
  double *cdiag, *cr, *cedge;
  mrc__spchol *chol;
};

/* ---- layout ------------------------------------------------------------------------------- */

/* Bytes of `count` items of `size`, rounded up so that every region stays aligned for doubles. */
static size_t ev_region(size_t count, size_t size) {
  const size_t b = count * size, al = sizeof(double);
  return (b + al - 1) / al * al;
}

/* Whether element e is an entry of the massless-node system between two massless nodes: any
 * element but a spring (a spring's c is 0) with both ends massless. */
static int ev_joins_massless(const mrc_net *net, const mrc__element *e) {
  return e->kind != MRC_ELEMENT_SPRING && net->nodes[e->a].ml >= 0 && net->nodes[e->b].ml >= 0;
}

typedef struct ev_counts {
  int nfix, nmass, nml, nspring, ndash, nmra, nmodal, ncn, nedge;
} ev_counts;

static void ev_count(const mrc_net *net, ev_counts *n, int *degree) {
  int i;
  memset(n, 0, sizeof *n);
  for (i = 0; i < net->nn; i++) {
    const int kind = net->nodes[i].kind;
    n->nfix += kind == MRC_NODE_FIXED;
    n->nmass += kind == MRC_NODE_MASS;
    n->nml += kind == MRC_NODE_MASSLESS;
    degree[i] = 0;
  }
  for (i = 0; i < net->ne; i++) {
    const mrc__element *e = &net->els[i];
    n->nspring += e->kind == MRC_ELEMENT_SPRING;
    n->ndash += e->kind == MRC_ELEMENT_DASHPOT;
    n->nmra += e->kind == MRC_ELEMENT_MRA;
    n->nmodal += mrc__has_modes(e->kind);
    if (ev_joins_massless(net, e)) {
      n->nedge++;
      degree[e->a]++;
      degree[e->b]++;
    }
  }
  for (i = 0; i < net->nn; i++) n->ncn += degree[i] > 0;
}

/* The incidences of every node, node after node and in element order at each (a counting sort
 * over the elements, so finalising a large network stays linear); pos has nn + 1 entries and
 * ends with each node's first incidence. */
static void ev_incidences(ev_incidence *inc, const mrc_net *net, int *pos) {
  int i, k;
  for (i = 0; i <= net->nn; i++) pos[i] = 0;
  for (k = 0; k < net->ne; k++) {
    pos[net->els[k].a + 1]++;
    pos[net->els[k].b + 1]++;
  }
  for (i = 0; i < net->nn; i++) pos[i + 1] += pos[i];
  for (k = 0; k < net->ne; k++) {
    const mrc__element *e = &net->els[k];
    ev_incidence *ia = &inc[pos[e->a]++], *ib = &inc[pos[e->b]++];
    ia->e = ib->e = k;
    ia->sign = -1.0;
    ib->sign = 1.0;
    ia->other = net->nodes[e->b].ml >= 0 ? -1 : e->b;
    ib->other = net->nodes[e->a].ml >= 0 ? -1 : e->a;
  }
  for (i = net->nn; i > 0; i--) pos[i] = pos[i - 1];
  pos[0] = 0;
}

/* The nodes: fixed, mass and massless lists with their incidences (pos: nn + 1 scratch). */
static void ev_place_nodes(mrc__eval *ev, const mrc_net *net, const int *degree, int *pos) {
  int i, nf = 0, nm = 0, nl = 0, slot = 0;
  ev_incidences(ev->inc, net, pos);
  for (i = 0; i < net->nn; i++) {
    const mrc__node *nd = &net->nodes[i];
    const int start = pos[i], end = pos[i + 1];
    if (nd->kind == MRC_NODE_FIXED) {
      ev_fixed *f = &ev->fix[nf++];
      f->node = i;
      f->inc0 = start;
      f->inc1 = end;
    } else if (nd->kind == MRC_NODE_MASS) {
      ev_mass *m = &ev->mass[nm++];
      m->node = i;
      m->inc0 = start;
      m->inc1 = end;
      m->ix = nd->ix;
      m->iv = nd->iv;
    } else {
      ev_massless *m = &ev->ml[nl++];
      m->node = i;
      m->inc0 = start;
      m->inc1 = end;
      m->ix = nd->ix;
      m->slot = degree[i] > 0 ? slot++ : -1;
      if (m->slot >= 0) ev->cn_node[m->slot] = i;
    }
  }
}

/* The state indices of element e's ends (ev_ends). */
static ev_ends ev_ends_of(const mrc_net *net, const mrc__element *e) {
  const mrc__node *na = &net->nodes[e->a], *nb = &net->nodes[e->b];
  ev_ends s;
  s.xa = na->kind == MRC_NODE_MASS ? na->ix : MRC__NONE;
  s.va = na->kind == MRC_NODE_MASS ? na->iv : MRC__NONE;
  s.xb = nb->kind == MRC_NODE_MASS ? nb->ix : MRC__NONE;
  s.vb = nb->kind == MRC_NODE_MASS ? nb->iv : MRC__NONE;
  s.mf = na->kind == MRC_NODE_MASS && nb->kind == MRC_NODE_FIXED;
  return s;
}

/* The elements by kind (parameters are copied by mrc__eval_refresh). */
static void ev_place_elements(mrc__eval *ev, const mrc_net *net) {
  int i, ns = 0, nd = 0, nm = 0, nx = 0;
  for (i = 0; i < net->ne; i++) {
    const mrc__element *e = &net->els[i];
    switch (e->kind) {
    case MRC_ELEMENT_SPRING:
      ev->spring[ns].e = i;
      ev->spring[ns].a = e->a;
      ev->spring[ns].b = e->b;
      ev->spring[ns].ends = ev_ends_of(net, e);
      ev->spring[ns++].ie = e->ie;
      break;
    case MRC_ELEMENT_DASHPOT:
      ev->dash[nd].e = i;
      ev->dash[nd].a = e->a;
      ev->dash[nd].b = e->b;
      ev->dash[nd].ends = ev_ends_of(net, e);
      ev->dash[nd++].ie = e->ie;
      break;
    case MRC_ELEMENT_MRA:
      ev->mra[nm].e = i;
      ev->mra[nm].a = e->a;
      ev->mra[nm].b = e->b;
      ev->mra[nm].ends = ev_ends_of(net, e);
      ev->mra[nm].is = e->is;
      ev->mra[nm++].ie = e->ie;
      break;
    default:
      ev->modal[nx].e = i;
      ev->modal[nx].a = e->a;
      ev->modal[nx].b = e->b;
      ev->modal[nx].ie = e->ie;
      ev->modal[nx++].el = e;
      break;
    }
  }
}

/* The pattern of the cluster system, analysed once: slots in massless order, entries in element
 * order (so its factorisation is the one of the whole massless system restricted to them). */
static int ev_analyse_clusters(mrc__eval *ev, mrc_net *net, int *degree) {
  int *pairs, *slot_of = degree; /* reused: node -> slot */
  int i, k = 0, s = 0, rc;
  if (ev->ncn == 0) return MRC_OK;
  for (i = 0; i < net->nn; i++) slot_of[i] = degree[i] > 0 ? s++ : -1;
  pairs = (int *)mrc__calloc(&net->alloc, 2 * (size_t)ev->nedge, sizeof(int));
  if (pairs == NULL) return mrc__fail(net->err, MRC_ERR_NOMEM, "massless-node system of %d entries", ev->nedge);
  for (i = 0; i < net->ne; i++) {
    const mrc__element *e = &net->els[i];
    if (!ev_joins_massless(net, e)) continue;
    ev->edge_elem[k] = i;
    pairs[k] = slot_of[e->a];
    pairs[ev->nedge + k++] = slot_of[e->b];
  }
  rc = mrc__spchol_create(&ev->chol, ev->ncn, ev->nedge, pairs, pairs + ev->nedge, &net->alloc);
  mrc__free(&net->alloc, pairs);
  if (rc != MRC_OK)
    return mrc__fail(net->err, rc, "analysing the massless-node system (%d nodes in clusters, %d entries)", ev->ncn,
                     ev->nedge);
  return MRC_OK;
}

int mrc__eval_build(mrc_net *net) {
  ev_counts n;
  size_t bytes, off = 0;
  int *degree, rc;
  char *mem;
  mrc__eval *ev;
  degree = (int *)mrc__calloc(&net->alloc, 2 * (size_t)net->nn + 2, sizeof(int)); /* and nn + 1 scratch */
  if (degree == NULL) return mrc__fail(net->err, MRC_ERR_NOMEM, "network evaluator layout");
  ev_count(net, &n, degree);
  bytes = ev_region(1, sizeof *ev) + ev_region((size_t)n.nfix, sizeof(ev_fixed)) +
          ev_region((size_t)n.nmass, sizeof(ev_mass)) + ev_region((size_t)n.nml, sizeof(ev_massless)) +
          ev_region(2 * (size_t)net->ne, sizeof(ev_incidence)) + ev_region((size_t)n.nspring, sizeof(ev_spring)) +
          ev_region((size_t)n.ndash, sizeof(ev_dashpot)) + ev_region((size_t)n.nmra, sizeof(ev_mra)) +
          ev_region((size_t)n.nmodal, sizeof(ev_modal)) + ev_region((size_t)n.nmra, sizeof(int)) +
          ev_region((size_t)n.ncn, sizeof(int)) + ev_region((size_t)n.nedge, sizeof(int)) +
          ev_region(2 * (size_t)n.ncn + (size_t)n.nedge, sizeof(double));
  mem = (char *)mrc__calloc(&net->alloc, 1, bytes);
  if (mem == NULL) {
    mrc__free(&net->alloc, degree);
    return mrc__fail(net->err, MRC_ERR_NOMEM, "network evaluator layout (%zu bytes)", bytes);
  }
#define EV_CARVE(ptr, type, count)                                                                 \
  do {                                                                                             \
    (ptr) = (type *)(void *)(mem + off);                                                           \
    off += ev_region((size_t)(count), sizeof(type));                                               \
  } while (0)
  EV_CARVE(ev, mrc__eval, 1);
  EV_CARVE(ev->fix, ev_fixed, n.nfix);
  EV_CARVE(ev->mass, ev_mass, n.nmass);
  EV_CARVE(ev->ml, ev_massless, n.nml);
  EV_CARVE(ev->inc, ev_incidence, 2 * net->ne);
  EV_CARVE(ev->spring, ev_spring, n.nspring);
  EV_CARVE(ev->dash, ev_dashpot, n.ndash);
  EV_CARVE(ev->mra, ev_mra, n.nmra);
  EV_CARVE(ev->modal, ev_modal, n.nmodal);
  EV_CARVE(ev->ctrl, int, n.nmra);
  EV_CARVE(ev->cn_node, int, n.ncn);
  EV_CARVE(ev->edge_elem, int, n.nedge);
  EV_CARVE(ev->cdiag, double, 2 * n.ncn + n.nedge);
#undef EV_CARVE
  ev->cr = ev->cdiag + n.ncn;
  ev->cedge = ev->cr + n.ncn;
  ev->nfix = n.nfix;
  ev->nmass = n.nmass;
  ev->nml = n.nml;
  ev->nspring = n.nspring;
  ev->ndash = n.ndash;
  ev->nmra = n.nmra;
  ev->nmodal = n.nmodal;
  ev->ncn = n.ncn;
  ev->nedge = n.nedge;
  ev_place_nodes(ev, net, degree, degree + net->nn + 1);
  ev_place_elements(ev, net);
  rc = ev_analyse_clusters(ev, net, degree);
  mrc__free(&net->alloc, degree);
  if (rc != MRC_OK) {
    mrc__eval_free(ev, &net->alloc);
    return rc;
  }
  net->ev = ev;
  mrc__eval_refresh(net);
  return MRC_OK;
}

void mrc__eval_free(mrc__eval *ev, const mrc_allocator *alloc) {
  if (ev == NULL) return;
  mrc__spchol_free(ev->chol);
  mrc__free(alloc, ev);
}

void mrc__eval_refresh(mrc_net *net) {
  mrc__eval *ev = net->ev;
  int k;
  if (ev == NULL) return;
  for (k = 0; k < ev->nfix; k++) {
    /* a fixed node's position and velocity are the same at every evaluation */
    ev->fix[k].x0 = net->nodes[ev->fix[k].node].x0;
    net->wx[ev->fix[k].node] = ev->fix[k].x0;
    net->wv[ev->fix[k].node] = 0.0;
  }
  for (k = 0; k < ev->nmass; k++) ev->mass[k].inv_m = net->nodes[ev->mass[k].node].inv_m;
  for (k = 0; k < ev->nspring; k++) {
    const mrc__element *e = &net->els[ev->spring[k].e];
    ev->spring[k].k = e->k;
    ev->spring[k].d0 = e->d0;
  }
  for (k = 0; k < ev->ndash; k++) ev->dash[k].c = net->els[ev->dash[k].e].c;
  for (k = 0; k < ev->nmra; k++) {
    const mrc__element *e = &net->els[ev->mra[k].e];
    memcpy(ev->mra[k].p, e->p, sizeof e->p);
    ev->mra[k].count = (double)e->count;
    ev->mra[k].vmode = e->vmode;
    ev->mra[k].volts = e->volts;
  }
  ev->nctrl = 0;
  for (k = 0; k < ev->nmra; k++)
    if (ev->mra[k].vmode == MRC__VOLT_CTRL) ev->ctrl[ev->nctrl++] = k;
}

/* ---- evaluation --------------------------------------------------------------------------- */

/* The element passes are written once, for every phase and for evaluations with and without a
 * right-hand side, and inlined where they are called with those as constants, so that each
 * specialised pass carries no test of either. */
#if defined(__GNUC__)
#define EV_INLINE static inline __attribute__((always_inline))
#else
#define EV_INLINE static inline
#endif

/* Phases of an element pass: everything at once (every velocity is known), the affine parts
 * only (into wf0, wc, before the massless nodes' balance), or the rest once velocities are
 * known. */
enum { EV_ALL = 0, EV_AFFINE = 1, EV_FINISH = 2 };

/* Positions and known velocities of the nodes with states (those of fixed nodes are written by
 * mrc__eval_refresh, massless velocities come from their balance). */
static void ev_gather(const mrc__eval *ev, mrc_net *net, const double *y) {
  double *x = net->wx, *v = net->wv;
  int k;
  for (k = 0; k < ev->nmass; k++) {
    x[ev->mass[k].node] = y[ev->mass[k].ix];
    v[ev->mass[k].node] = y[ev->mass[k].iv];
  }
  for (k = 0; k < ev->nml; k++) x[ev->ml[k].node] = y[ev->ml[k].ix];
}

/* z of the k-th MRA element at relative stroke w in the hysteresis formulation: the closed form
 * from its turning reference (s, w_r, theta_r) of the step being evaluated, as
 * mrc__form_mra_z evaluates it. */
static double ev_closed_z(const mrc_net *net, int k, double w) {
  const double *r = net->href + 3 * (size_t)k;
  return r[0] * mrc__bw_value(&net->hbw[k], r[2] + r[0] * (w - r[1]));
}

/* Commanded voltage of a scheduled element at time t: piecewise linear, held outside. */
static double ev_schedule_at(const mrc__element *e, double t) {
  const size_t last = e->sched_n - 1;
  size_t lo, hi;
  if (t <= e->sched_t[0]) return e->sched_v[0];
  if (t >= e->sched_t[last]) return e->sched_v[last];
  lo = mrc__sched_segment(e, t);
  hi = lo + 1;
  return e->sched_v[lo] + (e->sched_v[hi] - e->sched_v[lo]) * (t - e->sched_t[lo]) / (e->sched_t[hi] - e->sched_t[lo]);
}

/* Compression d = x_a - x_b and rate ddot = v_a - v_b of an element with ends s between nodes a
 * and b: the values of wx, wv, read from y where an end is a mass node. */
EV_INLINE double ev_comp(const ev_ends *s, const double *y, const double *x, int a, int b) {
  if (s->mf) return y[s->xa] - x[b];
  return (s->xa != MRC__NONE ? y[s->xa] : x[a]) - (s->xb != MRC__NONE ? y[s->xb] : x[b]);
}

/* A fixed end's velocity is 0, and v - 0.0 is v to the bit (-0.0 included). */
EV_INLINE double ev_rate(const ev_ends *s, const double *y, const double *v, int a, int b) {
  if (s->mf) return y[s->va];
  return (s->va != MRC__NONE ? y[s->va] : v[a]) - (s->vb != MRC__NONE ? y[s->vb] : v[b]);
}

/* Each pass reads everything an element needs (positions, velocities, states, parameters) before
 * it writes any output: the outputs are doubles that the compiler must otherwise assume may be
 * the parameters or velocities it reads next, and would load those again after every store. */
EV_INLINE void ev_springs(const mrc__eval *ev, mrc_net *net, const double *y, double *dydt, int phase) {
  const double *x = net->wx, *v = net->wv;
  int k;
  for (k = 0; k < ev->nspring; k++) {
    const ev_spring *s = &ev->spring[k];
    double d = 0.0, dd = 0.0, f;
    if (phase != EV_AFFINE) dd = ev_rate(&s->ends, y, v, s->a, s->b);
    if (phase != EV_FINISH) {
      d = ev_comp(&s->ends, y, x, s->a, s->b);
      f = s->k * (d - s->d0); /* c = 0: the force needs no rate */
      net->wd[s->e] = d;
      net->wf[s->e] = f;
      if (phase == EV_AFFINE) {
        net->wf0[s->e] = f;
        net->wc[s->e] = 0.0;
        continue;
      }
    } else {
      f = net->wf[s->e];
    }
    net->wdd[s->e] = dd;
    if (dydt != NULL) dydt[s->ie] = f * dd;
  }
}

EV_INLINE void ev_dashpots(const mrc__eval *ev, mrc_net *net, const double *y, double *dydt, int phase) {
  const double *x = net->wx, *v = net->wv;
  int k;
  for (k = 0; k < ev->ndash; k++) {
    const ev_dashpot *s = &ev->dash[k];
    const double c = s->c;
    double dd, f;
    if (phase != EV_FINISH) {
      const double d = ev_comp(&s->ends, y, x, s->a, s->b);
      if (phase == EV_AFFINE) {
        net->wd[s->e] = d;
        net->wf0[s->e] = 0.0;
        net->wc[s->e] = c;
        continue;
      }
      dd = ev_rate(&s->ends, y, v, s->a, s->b);
      net->wd[s->e] = d;
    } else {
      dd = ev_rate(&s->ends, y, v, s->a, s->b);
    }
    f = 0.0 + c * dd;
    net->wdd[s->e] = dd;
    net->wf[s->e] = f;
    if (dydt != NULL) dydt[s->ie] = f * dd;
  }
}

/* The MRAs: force and, with dydt, the derivatives of y, z and u (eqs 2, 3, 7; a controller's
 * command follows, ev_controllers) and of the absorbed energy. In the hysteresis formulation z is
 * the closed form's, and zdot only carries it along as output. Without massless nodes (EV_ALL)
 * ev_mras_known_rates; with them the affine parts first (EV_AFFINE), then the rest once the
 * massless nodes' velocities are known (EV_FINISH). */

/* The command of MRA m at time t (its schedule's, or its fixed voltage). */
static double ev_mra_volts(const mrc_net *net, const ev_mra *m, double t) {
  return m->vmode == MRC__VOLT_SCHED ? ev_schedule_at(&net->els[m->e], t) : m->volts;
}

/* MRA m's outputs at rate dd with force f, and with dydt its derivatives ds (for command volts)
 * and the absorbed energy's rate. */
EV_INLINE void ev_mra_write(mrc_net *net, const ev_mra *m, double *dydt, double dd, double f, const double *ds,
                            double volts) {
  net->wdd[m->e] = dd;
  net->wf[m->e] = f;
  if (dydt != NULL) {
    double *out = dydt + m->is;
    net->wvolt[m->e] = volts;
    out[MRC_MRA_STATE_Y] = ds[MRC_MRA_STATE_Y];
    out[MRC_MRA_STATE_Z] = ds[MRC_MRA_STATE_Z];
    out[MRC_MRA_STATE_U] = ds[MRC_MRA_STATE_U];
    dydt[m->ie] = f * dd;
  }
}

/* The MRAs of a network without massless nodes (every rate known): the force directly from eq 1
 * with ydot (mrc__mra_force_at), which the derivatives reuse. */
EV_INLINE void ev_mras_known_rates(const mrc__eval *ev, mrc_net *net, double t, const double *y, double *dydt) {
  const double *x = net->wx, *v = net->wv;
  const int closed = net->href != NULL;
  int k;
  for (k = 0; k < ev->nmra; k++) {
    const ev_mra *m = &ev->mra[k];
    const double *st = y + m->is;
    const double d = ev_comp(&m->ends, y, x, m->a, m->b), dd = ev_rate(&m->ends, y, v, m->a, m->b);
    double s3[MRC_MRA_STATE_COUNT], ds[MRC_MRA_STATE_COUNT], ydot, f, volts = m->volts;
    s3[MRC_MRA_STATE_Y] = st[MRC_MRA_STATE_Y];
    s3[MRC_MRA_STATE_U] = st[MRC_MRA_STATE_U];
    s3[MRC_MRA_STATE_Z] = closed ? ev_closed_z(net, k, d - st[MRC_MRA_STATE_Y]) : st[MRC_MRA_STATE_Z];
    f = m->count * mrc__mra_force_at(m->p, s3, d, dd, &ydot);
    net->wd[m->e] = d;
    if (closed) net->wz[m->e] = s3[MRC_MRA_STATE_Z];
    if (dydt != NULL) {
      volts = ev_mra_volts(net, m, t);
      mrc__mra_derivs_at(m->p, s3, dd, ydot, volts, ds);
    }
    ev_mra_write(net, m, dydt, dd, f, ds, volts);
  }
}

EV_INLINE void ev_mras(const mrc__eval *ev, mrc_net *net, double t, const double *y, double *dydt, int phase) {
  const double *x = net->wx, *v = net->wv;
  const int closed = net->href != NULL;
  int k;
  if (phase == EV_ALL) {
    ev_mras_known_rates(ev, net, t, y, dydt);
    return;
  }
  for (k = 0; k < ev->nmra; k++) {
    const ev_mra *m = &ev->mra[k];
    const double *st = y + m->is;
    double s3[MRC_MRA_STATE_COUNT], ds[MRC_MRA_STATE_COUNT], d, f0, c, dd, volts = m->volts;
    s3[MRC_MRA_STATE_Y] = st[MRC_MRA_STATE_Y];
    s3[MRC_MRA_STATE_U] = st[MRC_MRA_STATE_U];
    if (phase == EV_AFFINE) {
      d = ev_comp(&m->ends, y, x, m->a, m->b);
      s3[MRC_MRA_STATE_Z] = closed ? ev_closed_z(net, k, d - st[MRC_MRA_STATE_Y]) : st[MRC_MRA_STATE_Z];
      mrc__mra_affine(m->p, s3, d, &f0, &c);
      net->wd[m->e] = d;
      if (closed) net->wz[m->e] = s3[MRC_MRA_STATE_Z];
      net->wf0[m->e] = f0 * m->count;
      net->wc[m->e] = c * m->count;
      continue;
    }
    /* EV_FINISH: the affine parts are known, and now every rate */
    dd = ev_rate(&m->ends, y, v, m->a, m->b);
    d = net->wd[m->e];
    s3[MRC_MRA_STATE_Z] = closed ? net->wz[m->e] : st[MRC_MRA_STATE_Z];
    if (dydt != NULL) {
      volts = ev_mra_volts(net, m, t);
      mrc__mra_derivs(m->p, s3, d, dd, volts, ds);
    }
    ev_mra_write(net, m, dydt, dd, net->wf0[m->e] + net->wc[m->e] * dd, ds, volts);
  }
}

EV_INLINE void ev_modals(const mrc__eval *ev, mrc_net *net, const double *y, double *dydt, int phase) {
  const double *x = net->wx, *v = net->wv;
  int k;
  for (k = 0; k < ev->nmodal; k++) {
    const ev_modal *m = &ev->modal[k];
    const double d = phase != EV_FINISH ? x[m->a] - x[m->b] : net->wd[m->e];
    double md[MRC__MODE_DATA], f0, c, dd, f;
    const double *mode = mrc__net_modes(net, m->el, y, d, md);
    if (phase != EV_FINISH) {
      mrc__elem_affine(m->el, y, d, mode, &f0, &c);
      net->wd[m->e] = d;
      if (phase == EV_AFFINE) {
        net->wf0[m->e] = f0;
        net->wc[m->e] = c;
        continue;
      }
    } else {
      f0 = net->wf0[m->e];
      c = net->wc[m->e];
    }
    dd = v[m->a] - v[m->b];
    f = f0 + c * dd;
    net->wdd[m->e] = dd;
    net->wf[m->e] = f;
    if (dydt != NULL) {
      if (m->el->kind == MRC_ELEMENT_CRUSH) mrc__elem_derivs(m->el, y, d, dd, f, mode, dydt + m->el->is);
      dydt[m->ie] = f * dd;
    }
  }
}

EV_INLINE void ev_elements(const mrc__eval *ev, mrc_net *net, double t, const double *y, double *dydt, int phase) {
  ev_springs(ev, net, y, dydt, phase);
  ev_dashpots(ev, net, y, dydt, phase);
  ev_mras(ev, net, t, y, dydt, phase);
  ev_modals(ev, net, y, dydt, phase);
}

static int ev_singular(mrc_net *net) {
  return mrc__fail(net->err, MRC_ERR_SINGULAR, "the massless-node velocity system is singular (a damping path lost "
                                               "its damping)");
}

/* Velocities of the massless nodes from their force balance: at node j, the sum over its
 * elements of c (v_j - v_other) equals the sum of sigma f0 (sigma = -1 where j is the element's
 * a side, +1 where it is b), summed in element order; a node alone by one division, the clusters
 * by the sparse factorisation. */
static int ev_solve_massless(const mrc__eval *ev, mrc_net *net) {
  double *v = net->wv;
  const double *f0s = net->wf0, *cs = net->wc;
  int k, q;
  for (k = 0; k < ev->nml; k++) {
    const ev_massless *m = &ev->ml[k];
    double diag = 0.0, r = 0.0;
    for (q = m->inc0; q < m->inc1; q++) {
      const ev_incidence *in = &ev->inc[q];
      const double c = cs[in->e];
      diag += c;
      r += in->sign * f0s[in->e];
      if (in->other >= 0) r += c * v[in->other];
    }
    if (m->slot >= 0) {
      ev->cdiag[m->slot] = diag;
      ev->cr[m->slot] = r;
    } else {
      if (!(diag > 0.0 && diag < HUGE_VAL)) return ev_singular(net);
      v[m->node] = r / diag;
    }
  }
  if (ev->ncn == 0) return MRC_OK;
  for (q = 0; q < ev->nedge; q++) ev->cedge[q] = -cs[ev->edge_elem[q]];
  if (mrc__spchol_factor(ev->chol, ev->cdiag, ev->cedge) != MRC_OK) return ev_singular(net);
  mrc__spchol_solve(ev->chol, ev->cr);
  for (k = 0; k < ev->ncn; k++) v[ev->cn_node[k]] = ev->cr[k];
  return MRC_OK;
}

/* C u = col for the massless nodes with the C of the latest evaluation (col indexed by the nodes'
 * massless index): what a derivative of the velocities needs, e.g. the network's Jacobian. A node
 * alone divides by its diagonal again; the clusters reuse the factors, their right-hand side
 * scratch being free once the velocities are out. */
void mrc__eval_solve_massless(mrc_net *net, double *col) {
  const mrc__eval *ev = net->ev;
  const double *cs = net->wc;
  int k, q;
  for (k = 0; k < ev->nml; k++) {
    const ev_massless *m = &ev->ml[k];
    const int j = net->nodes[m->node].ml;
    if (m->slot >= 0) {
      ev->cr[m->slot] = col[j];
      continue;
    }
    {
      double diag = 0.0;
      for (q = m->inc0; q < m->inc1; q++) diag += cs[ev->inc[q].e];
      col[j] /= diag;
    }
  }
  if (ev->ncn == 0) return;
  mrc__spchol_solve(ev->chol, ev->cr);
  for (k = 0; k < ev->nml; k++) {
    const ev_massless *m = &ev->ml[k];
    if (m->slot >= 0) col[net->nodes[m->node].ml] = ev->cr[m->slot];
  }
}

/* The sum of the element forces at a node, in element order. */
EV_INLINE double ev_force_sum(const mrc__eval *ev, const double *f, int inc0, int inc1) {
  double fs = 0.0;
  int q;
  for (q = inc0; q < inc1; q++) fs += ev->inc[q].sign * f[ev->inc[q].e];
  return fs;
}

/* Node force sums and, with dydt, the nodes' derivatives. A right-hand side needs the sums at
 * the mass nodes only: those at fixed and massless nodes (a reaction, and a residual of the
 * balance) are then written as 0, and an evaluation without dydt gives them. */
EV_INLINE void ev_nodes(const mrc__eval *ev, mrc_net *net, const double *y, double *dydt) {
  double *fs = net->wfs;
  const double *f = net->wf, *v = net->wv;
  int k;
  for (k = 0; k < ev->nmass; k++) {
    const ev_mass *m = &ev->mass[k];
    const double sum = ev_force_sum(ev, f, m->inc0, m->inc1);
    fs[m->node] = sum;
    if (dydt != NULL) {
      dydt[m->ix] = y[m->iv]; /* = v[m->node], without waiting for its copy */
      dydt[m->iv] = sum * m->inv_m;
    }
  }
  for (k = 0; k < ev->nfix; k++) {
    const ev_fixed *m = &ev->fix[k];
    fs[m->node] = dydt != NULL ? 0.0 : ev_force_sum(ev, f, m->inc0, m->inc1);
  }
  for (k = 0; k < ev->nml; k++) {
    const ev_massless *m = &ev->ml[k];
    fs[m->node] = dydt != NULL ? 0.0 : ev_force_sum(ev, f, m->inc0, m->inc1);
    if (dydt != NULL) dydt[m->ix] = v[m->node];
  }
}

/* A controller's command at time t (it sees wx, wv; the network is busy meanwhile). */
static int ev_controller(mrc_net *net, int i, double t, double *volts) {
  const mrc__element *e = &net->els[i];
  const int was_busy = net->busy;
  int rc;
  *volts = 0.0;
  net->busy = 1;
  rc = e->ctrl(t, (size_t)net->nn, net->wx, net->wv, volts, e->ctrl_user);
  net->busy = was_busy;
  if (rc < 0)
    return mrc__fail(net->err, MRC_ERR_CALLBACK, "voltage controller of MRA element %d returned %d at t = %.9g s", i,
                     rc, t);
  if (rc > 0) return rc;
  if (!(mrc__finite(*volts) && *volts >= 0.0))
    return mrc__fail(net->err, MRC_ERR_CALLBACK,
                     "voltage controller of MRA element %d commanded %g V at t = %.9g s (must be finite, >= 0)", i,
                     *volts, t);
  return MRC_OK;
}

/* The controllers' commands at time t, once the kinematics is complete, into wvolt and udot. */
static int ev_controllers(const mrc__eval *ev, mrc_net *net, double t, const double *y, double *dydt) {
  int k;
  for (k = 0; k < ev->nctrl; k++) {
    const ev_mra *m = &ev->mra[ev->ctrl[k]];
    double volts;
    const int rc = ev_controller(net, m->e, t, &volts);
    if (rc != MRC_OK) return rc;
    net->wvolt[m->e] = volts;
    dydt[m->is + MRC_MRA_STATE_U] = -m->p[MRC_MRA_ETA] * (y[m->is + MRC_MRA_STATE_U] - volts);
  }
  return MRC_OK;
}

int mrc__eval_run(mrc_net *net, double t, const double *y, double *dydt) {
  const mrc__eval *ev = net->ev;
  int rc;
  ev_gather(ev, net, y);
  if (ev->nml == 0) {
    if (dydt != NULL)
      ev_elements(ev, net, t, y, dydt, EV_ALL);
    else
      ev_elements(ev, net, t, y, NULL, EV_ALL);
  } else {
    ev_elements(ev, net, t, y, NULL, EV_AFFINE);
    rc = ev_solve_massless(ev, net);
    if (rc != MRC_OK) return rc;
    if (dydt != NULL)
      ev_elements(ev, net, t, y, dydt, EV_FINISH);
    else
      ev_elements(ev, net, t, y, NULL, EV_FINISH);
  }
  if (dydt == NULL) {
    ev_nodes(ev, net, y, NULL);
    return MRC_OK;
  }
  ev_nodes(ev, net, y, dydt);
  return ev_controllers(ev, net, t, y, dydt);
}

int mrc__net_kinematics(mrc_net *net, const double *y) { return mrc__eval_run(net, 0.0, y, NULL); }

int mrc__net_rhs(mrc_net *net, double t, const double *y, double *dydt) { return mrc__eval_run(net, t, y, dydt); }
