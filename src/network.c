/* network.c -- composable mass-spring-damper networks. Nodes (fixed, mass, massless) and elements
 * (spring, dashpot, MRA, contact, crush) are added one by one; mrc_net_finalize validates the
 * topology, lays out one flat ODE state vector, sizes every work array and has the evaluator
 * (net_eval.c) lay the network out for evaluation, after which the right-hand side runs without
 * allocating. Every element reports its force as affine in its compression rate, f = f0 +
 * c*ddot, so the unknown velocities of massless nodes follow from one symmetric positive definite
 * linear system C v = r (a Laplacian weighted by the c's), whose pattern the topology fixes. This
 * file builds the network, answers queries, applies setters (keeping the evaluator's copy of the
 * parameters current) and screens what the public evaluations return. */
#include "net_eval.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

static const char *const kind_name[] = {"spring", "dashpot", "MRA", "contact", "crush"};

/* While one of the network's own callbacks runs (a voltage controller inside an evaluation, or a
 * run's monitor), net->busy is set: the caller up the stack is in the middle of an evaluation that
 * uses the work arrays and the elements, so every call that evaluates or changes the network is
 * refused instead of corrupting it. Reads of what was set stay allowed. */
static int busy_refusal(mrc_net *net, const char *call) {
  return mrc__fail(net->err, MRC_ERR_STATE, "%s called from inside a callback of this network", call);
}

#define NET_USABLE(net, call)                                                                      \
  do {                                                                                             \
    if ((net) == NULL) return MRC_ERR_NULL;                                                        \
    if ((net)->busy) return busy_refusal((net), (call));                                           \
  } while (0)
static const char *const node_kind_name[] = {"fixed", "mass", "massless"};

int mrc_net_create(mrc_net **out, const mrc_allocator *alloc) {
  mrc_allocator a;
  mrc_net *net;
  if (out == NULL) return MRC_ERR_NULL;
  *out = NULL;
  if (mrc__allocator_init(&a, alloc) != MRC_OK) return MRC_ERR_ARG;
  net = (mrc_net *)mrc__calloc(&a, 1, sizeof *net);
  if (net == NULL) return MRC_ERR_NOMEM;
  net->alloc = a;
  *out = net;
  return MRC_OK;
}

void mrc_net_free(mrc_net *net) {
  int i;
  mrc_allocator a;
  if (net == NULL) return;
  a = net->alloc;
  for (i = 0; i < net->ne; i++) {
    mrc__free(&a, net->els[i].sched_t);
    mrc__free(&a, net->els[i].curve_d);
  }
  mrc__free(&a, net->nodes);
  mrc__free(&a, net->els);
  mrc__free(&a, net->work);
  mrc__eval_free(net->ev, &a);
  mrc__free(&a, net);
}

const char *mrc_net_errmsg(const mrc_net *net) { return net != NULL ? net->err : "network handle is NULL"; }

/* ---- building ------------------------------------------------------------------------------ */

static int grow(mrc_net *net, void **arr, int *cap, int count, size_t elem_size) {
  void *p;
  int ncap;
  if (count < *cap) return MRC_OK;
  ncap = *cap ? 2 * *cap : 8;
  p = mrc__alloc(&net->alloc, (size_t)ncap * elem_size);
  if (p == NULL) return mrc__fail(net->err, MRC_ERR_NOMEM, "growing the network to %d items", ncap);
  if (*arr != NULL) {
    memcpy(p, *arr, (size_t)count * elem_size);
    mrc__free(&net->alloc, *arr);
  }
  *arr = p;
  *cap = ncap;
  return MRC_OK;
}

static int add_node(mrc_net *net, int kind, double m, double x0, double v0, int *id) {
  mrc__node *nd;
  int rc;
  if (net->finalized) return mrc__fail(net->err, MRC_ERR_STATE, "nodes cannot be added after finalisation");
  if (!mrc__finite(x0) || !mrc__finite(v0))
    return mrc__fail(net->err, MRC_ERR_VALUE, "initial position %g or velocity %g of new %s node is not finite", x0,
                     v0, node_kind_name[kind]);
  rc = grow(net, (void **)&net->nodes, &net->node_cap, net->nn, sizeof *net->nodes);
  if (rc != MRC_OK) return rc;
  nd = &net->nodes[net->nn];
  memset(nd, 0, sizeof *nd);
  nd->kind = kind;
  nd->m = m;
  nd->inv_m = kind == MRC_NODE_MASS ? 1.0 / m : 0.0;
  nd->x0 = x0;
  nd->v0 = v0;
  if (id != NULL) *id = net->nn;
  net->nn++;
  net->err[0] = '\0';
  return MRC_OK;
}

int mrc_net_add_fixed(mrc_net *net, double x, int *id) {
  NET_USABLE(net, "mrc_net_add_fixed");
  return add_node(net, MRC_NODE_FIXED, 0.0, x, 0.0, id);
}

/* A mass the right-hand side can divide by: finite, > 0, and with a finite inverse (a subnormal
 * mass would make every acceleration of its node infinite). */
static int mass_ok(double m) { return mrc__finite(m) && m > 0.0 && mrc__finite(1.0 / m); }

int mrc_net_add_mass(mrc_net *net, double m, double x0, double v0, int *id) {
  NET_USABLE(net, "mrc_net_add_mass");
  if (!mass_ok(m))
    return mrc__fail(net->err, MRC_ERR_MASS, "mass %g kg of new node %d (finite, > 0, with a finite 1/m)", m, net->nn);
  return add_node(net, MRC_NODE_MASS, m, x0, v0, id);
}

int mrc_net_add_massless(mrc_net *net, double x0, int *id) {
  NET_USABLE(net, "mrc_net_add_massless");
  return add_node(net, MRC_NODE_MASSLESS, 0.0, x0, 0.0, id);
}

static int check_nodes(mrc_net *net, int a, int b, int kind) {
  if (a < 0 || a >= net->nn)
    return mrc__fail(net->err, MRC_ERR_NODE, "new %s element %d: node a = %d does not exist (the network has %d nodes)",
                     kind_name[kind], net->ne, a, net->nn);
  if (b < 0 || b >= net->nn)
    return mrc__fail(net->err, MRC_ERR_NODE, "new %s element %d: node b = %d does not exist (the network has %d nodes)",
                     kind_name[kind], net->ne, b, net->nn);
  if (a == b)
    return mrc__fail(net->err, MRC_ERR_SELF_LOOP, "new %s element %d joins node %d to itself", kind_name[kind], net->ne,
                     a);
  return MRC_OK;
}

static int add_element(mrc_net *net, const mrc__element *proto, int *id) {
  int rc;
  if (net->finalized) return mrc__fail(net->err, MRC_ERR_STATE, "elements cannot be added after finalisation");
  rc = check_nodes(net, proto->a, proto->b, proto->kind);
  if (rc != MRC_OK) return rc;
  rc = grow(net, (void **)&net->els, &net->el_cap, net->ne, sizeof *net->els);
  if (rc != MRC_OK) return rc;
  net->els[net->ne] = *proto;
  if (id != NULL) *id = net->ne;
  net->ne++;
  net->err[0] = '\0';
  return MRC_OK;
}

int mrc_net_add_spring(mrc_net *net, int a, int b, double k, double d0, int *id) {
  mrc__element e;
  NET_USABLE(net, "mrc_net_add_spring");
  if (!(mrc__finite(k) && k >= 0.0))
    return mrc__fail(net->err, MRC_ERR_COEF, "new spring element %d: stiffness k = %g N/m", net->ne, k);
  if (!mrc__finite(d0))
    return mrc__fail(net->err, MRC_ERR_COEF, "new spring element %d: zero-force compression d0 = %g m", net->ne, d0);
  memset(&e, 0, sizeof e);
  e.kind = MRC_ELEMENT_SPRING;
  e.a = a;
  e.b = b;
  e.k = k;
  e.d0 = d0;
  return add_element(net, &e, id);
}

int mrc_net_add_dashpot(mrc_net *net, int a, int b, double c, int *id) {
  mrc__element e;
  NET_USABLE(net, "mrc_net_add_dashpot");
  if (!(mrc__finite(c) && c >= 0.0))
    return mrc__fail(net->err, MRC_ERR_COEF, "new dashpot element %d: damping c = %g N s/m", net->ne, c);
  memset(&e, 0, sizeof e);
  e.kind = MRC_ELEMENT_DASHPOT;
  e.a = a;
  e.b = b;
  e.c = c;
  return add_element(net, &e, id);
}

int mrc_net_add_mra(mrc_net *net, int a, int b, const mrc_mra *device, int count, int *id) {
  mrc__element e;
  NET_USABLE(net, "mrc_net_add_mra");
  if (net == NULL || device == NULL) return net == NULL ? MRC_ERR_NULL : mrc__fail(net->err, MRC_ERR_NULL, "device");
  if (count < 1)
    return mrc__fail(net->err, MRC_ERR_VALUE, "new MRA element %d: device count %d must be >= 1", net->ne, count);
  memset(&e, 0, sizeof e);
  e.kind = MRC_ELEMENT_MRA;
  e.a = a;
  e.b = b;
  memcpy(e.p, device->p, sizeof e.p);
  memcpy(e.s0, device->s, sizeof e.s0);
  e.count = count;
  e.vmode = MRC__VOLT_CONST;
  e.volts = device->volts;
  return add_element(net, &e, id);
}

int mrc_net_add_contact(mrc_net *net, int a, int b, double k, double c, double gap, double exponent, int *id) {
  mrc__element e;
  NET_USABLE(net, "mrc_net_add_contact");
  if (!(mrc__finite(k) && k > 0.0))
    return mrc__fail(net->err, MRC_ERR_COEF, "new contact element %d: stiffness k = %g must be finite and > 0", net->ne,
                     k);
  if (!(mrc__finite(c) && c >= 0.0))
    return mrc__fail(net->err, MRC_ERR_COEF, "new contact element %d: damping c = %g must be finite and >= 0", net->ne,
                     c);
  if (!mrc__finite(gap))
    return mrc__fail(net->err, MRC_ERR_VALUE, "new contact element %d: gap %g m is not finite", net->ne, gap);
  if (!(exponent >= 1.0 && exponent <= 4.0))
    return mrc__fail(net->err, MRC_ERR_VALUE, "new contact element %d: exponent %g must lie in [1, 4]", net->ne,
                     exponent);
  memset(&e, 0, sizeof e);
  e.kind = MRC_ELEMENT_CONTACT;
  e.a = a;
  e.b = b;
  e.k = k;
  e.c = c;
  e.gap = gap;
  e.expo = exponent;
  return add_element(net, &e, id);
}

/* The crush element's loading curve and unloading stiffness, checked point by point. */
static int check_crush(mrc_net *net, const double *d, const double *F, size_t n, double ku) {
  const int el = net->ne;
  size_t i;
  if (n == 0) return mrc__fail(net->err, MRC_ERR_RANGE, "new crush element %d: the loading curve has no points", el);
  for (i = 0; i < n; i++) {
    if (!mrc__finite(d[i]) || !mrc__finite(F[i]) || d[i] < 0.0 || F[i] < 0.0)
      return mrc__fail(net->err, MRC_ERR_VALUE,
                       "new crush element %d: curve point %zu (d = %g m, F = %g N) must be finite and >= 0", el, i,
                       d[i], F[i]);
    if (i > 0 && !(d[i] > d[i - 1]))
      return mrc__fail(net->err, MRC_ERR_VALUE,
                       "new crush element %d: curve compressions must increase (d[%zu] = %g m after %g m)", el, i,
                       d[i], d[i - 1]);
  }
  if (d[0] != 0.0)
    return mrc__fail(net->err, MRC_ERR_VALUE, "new crush element %d: the curve must start at d = 0 (d[0] = %g m)", el,
                     d[0]);
  if (!(mrc__finite(ku) && ku > 0.0))
    return mrc__fail(net->err, MRC_ERR_COEF, "new crush element %d: unloading stiffness k_u = %g N/m", el, ku);
  for (i = 0; i + 1 < n; i++) {
    const double slope = (F[i + 1] - F[i]) / (d[i + 1] - d[i]);
    if (slope > ku)
      return mrc__fail(net->err, MRC_ERR_COEF,
                       "new crush element %d: unloading stiffness k_u = %g N/m is below the slope %g N/m of curve "
                       "segment %zu",
                       el, ku, slope, i);
  }
  return MRC_OK;
}

int mrc_net_add_crush(mrc_net *net, int a, int b, const double *d, const double *F, size_t n, double k_unload,
                      int *id) {
  mrc__element e;
  double *buf;
  int rc;
  NET_USABLE(net, "mrc_net_add_crush");
  if (d == NULL || F == NULL) return mrc__fail(net->err, MRC_ERR_NULL, "new crush element %d: curve arrays", net->ne);
  rc = check_crush(net, d, F, n, k_unload);
  if (rc != MRC_OK) return rc;
  memset(&e, 0, sizeof e);
  e.kind = MRC_ELEMENT_CRUSH;
  e.a = a;
  e.b = b;
  e.ku = k_unload;
  rc = check_nodes(net, a, b, e.kind);
  if (rc != MRC_OK) return rc;
  buf = (double *)mrc__calloc(&net->alloc, 2 * n, sizeof(double));
  if (buf == NULL) return mrc__fail(net->err, MRC_ERR_NOMEM, "crush curve of %zu points", n);
  memcpy(buf, d, n * sizeof(double));
  memcpy(buf + n, F, n * sizeof(double));
  e.curve_d = buf;
  e.curve_f = buf + n;
  e.curve_n = n;
  rc = add_element(net, &e, id);
  if (rc != MRC_OK) mrc__free(&net->alloc, buf);
  return rc;
}

/* ---- finalisation -------------------------------------------------------------------------- */

/* Whether an element can carry a velocity-proportional force (c > 0) at every voltage u >= 0. */
static int element_damps(const mrc__element *e) {
  switch (e->kind) {
  case MRC_ELEMENT_DASHPOT:
    return e->c > 0.0;
  case MRC_ELEMENT_MRA:
    return e->p[MRC_MRA_C0A] > 0.0 && e->p[MRC_MRA_C1A] > 0.0;
  default:
    return 0;
  }
}

/* Why element e at floating node `node` gives it no damping path, as a short clause. */
static int element_reason(const mrc_net *net, int i, int node, char *buf, size_t cap) {
  const mrc__element *e = &net->els[i];
  const int other = e->a == node ? e->b : e->a;
  if (element_damps(e))
    return snprintf(buf, cap, "%s %d leads to node %d, also undamped", kind_name[e->kind], i, other);
  switch (e->kind) {
  case MRC_ELEMENT_SPRING:
    return snprintf(buf, cap, "spring %d does not damp", i);
  case MRC_ELEMENT_DASHPOT:
    return snprintf(buf, cap, "dashpot %d has c = 0", i);
  case MRC_ELEMENT_CONTACT:
  case MRC_ELEMENT_CRUSH:
    return snprintf(buf, cap, "%s %d may open", kind_name[e->kind], i);
  default:
    return snprintf(buf, cap, "MRA %d has %s = 0 (needs c0a, c1a > 0)", i,
                    e->p[MRC_MRA_C0A] > 0.0 ? "c1a" : "c0a");
  }
}

/* The elements at a floating massless node and why none of them gives it a damping path. */
static void floating_reason(const mrc_net *net, int node, char *buf, size_t cap) {
  size_t used = 0;
  int i, listed = 0;
  buf[0] = '\0';
  for (i = 0; i < net->ne && used + 1 < cap; i++) {
    const mrc__element *e = &net->els[i];
    int w;
    if (e->a != node && e->b != node) continue;
    if (listed++) used += (size_t)snprintf(buf + used, cap - used, "; ");
    if (used + 1 >= cap) break;
    w = element_reason(net, i, node, buf + used, cap - used);
    used += w > 0 ? (size_t)w : 0;
  }
  if (listed == 0) snprintf(buf, cap, "it has no elements");
}

/* Every massless node must reach a mass or fixed node through elements with c > 0; otherwise its
 * velocity is undetermined and C is singular. A simple relaxation over elements is enough: the
 * networks are small and this runs at finalisation or when a coefficient changes. */
static int check_floating(mrc_net *net) {
  int i, changed = 1;
  for (i = 0; i < net->nn; i++) net->nodes[i].reach = net->nodes[i].kind != MRC_NODE_MASSLESS;
  while (changed) {
    changed = 0;
    for (i = 0; i < net->ne; i++) {
      const mrc__element *e = &net->els[i];
      mrc__node *na = &net->nodes[e->a], *nb = &net->nodes[e->b];
      if (!element_damps(e) || na->reach == nb->reach) continue;
      na->reach = nb->reach = 1;
      changed = 1;
    }
  }
  for (i = 0; i < net->nn; i++) {
    if (!net->nodes[i].reach) {
      char why[160];
      floating_reason(net, i, why, sizeof why);
      return mrc__fail(net->err, MRC_ERR_FLOATING, "massless node %d (its velocity is undetermined): %s", i, why);
    }
  }
  return MRC_OK;
}

/* State layout: masses (x, v), massless x, element internal states, element energies. */
static void layout_state(mrc_net *net) {
  size_t idx = 0;
  int i;
  for (i = 0; i < net->nn; i++) {
    mrc__node *nd = &net->nodes[i];
    nd->ix = nd->iv = MRC__NONE;
    nd->ml = -1;
    if (nd->kind == MRC_NODE_MASS) {
      nd->ix = idx++;
      nd->iv = idx++;
    }
  }
  net->n_ml = 0;
  for (i = 0; i < net->nn; i++) {
    mrc__node *nd = &net->nodes[i];
    if (nd->kind == MRC_NODE_MASSLESS) {
      nd->ix = idx++;
      nd->ml = net->n_ml++;
    }
  }
  net->n_modal = 0;
  for (i = 0; i < net->ne; i++) {
    mrc__element *e = &net->els[i];
    e->is = e->im = MRC__NONE;
    e->nis = e->kind == MRC_ELEMENT_MRA ? MRC_MRA_STATE_COUNT : e->kind == MRC_ELEMENT_CRUSH ? 3 : 0;
    if (e->nis > 0) {
      e->is = idx;
      idx += (size_t)e->nis;
    }
    if (mrc__has_modes(e->kind)) e->im = (size_t)net->n_modal++;
    if (e->vmode == MRC__VOLT_CTRL) net->has_ctrl = 1;
  }
  for (i = 0; i < net->ne; i++) net->els[i].ie = idx++;
  net->n_state = idx;
}

/* Work arrays: per node x, v, force sum; per element d, ddot, f, f0, c, volts, z. The per-node
 * and the first three per-element arrays are contiguous (screen_outputs reads them so). */
static int place_work(mrc_net *net) {
  const size_t nn = (size_t)net->nn, ne = (size_t)net->ne, nwork = 4 * nn + 7 * ne;
  net->work = (double *)mrc__calloc(&net->alloc, nwork ? nwork : 1, sizeof(double));
  if (net->work == NULL) return mrc__fail(net->err, MRC_ERR_NOMEM, "network work arrays (%zu doubles)", nwork);
  net->wx = net->work;
  net->wv = net->wx + nn;
  net->wfs = net->wv + nn;
  net->wd = net->wfs + nn;
  net->wdd = net->wd + ne;
  net->wf = net->wdd + ne;
  net->wf0 = net->wf + ne;
  net->wc = net->wf0 + ne;
  net->wvolt = net->wc + ne;
  net->wz = net->wvolt + ne;
  net->wml = net->wz + ne;
  return MRC_OK;
}

/* Finalisation in its steps: the checks, the state layout, the work arrays, the evaluator's
 * layout. A failure undoes them all and leaves the network as it was, still buildable. */
int mrc_net_finalize(mrc_net *net) {
  int i, rc;
  NET_USABLE(net, "mrc_net_finalize");
  if (net->finalized) return mrc__fail(net->err, MRC_ERR_STATE, "the network is already finalised");
  net->n_mass = 0;
  for (i = 0; i < net->nn; i++) net->n_mass += net->nodes[i].kind == MRC_NODE_MASS;
  rc = net->n_mass > 0 ? check_floating(net)
                       : mrc__fail(net->err, MRC_ERR_NO_MASS, "the network's %d nodes include no mass node", net->nn);
  if (rc == MRC_OK) {
    layout_state(net);
    rc = place_work(net);
  }
  if (rc == MRC_OK) rc = mrc__eval_build(net);
  if (rc != MRC_OK) {
    mrc__free(&net->alloc, net->work);
    net->work = NULL;
    net->n_mass = 0;
    return rc;
  }
  net->finalized = 1;
  net->err[0] = '\0';
  return MRC_OK;
}

/* ---- queries and setters ------------------------------------------------------------------- */

#define NET_CHECK(net)                                                                             \
  do {                                                                                             \
    if ((net) == NULL) return MRC_ERR_NULL;                                                        \
  } while (0)

static int bad_node(const mrc_net *net, int node) { return node < 0 || node >= net->nn; }
static int bad_elem(const mrc_net *net, int elem) { return elem < 0 || elem >= net->ne; }

static int node_error(mrc_net *net, int node) {
  return mrc__fail(net->err, MRC_ERR_NODE, "node %d does not exist (the network has %d nodes)", node, net->nn);
}

static int elem_error(mrc_net *net, int elem) {
  return mrc__fail(net->err, MRC_ERR_ELEMENT, "element %d does not exist (the network has %d elements)", elem,
                   net->ne);
}

static int mra_elem(mrc_net *net, int elem) {
  if (bad_elem(net, elem)) return elem_error(net, elem);
  if (net->els[elem].kind != MRC_ELEMENT_MRA)
    return mrc__fail(net->err, MRC_ERR_ELEMENT, "element %d is a %s, not an MRA", elem, kind_name[net->els[elem].kind]);
  return MRC_OK;
}

int mrc_net_node_count(const mrc_net *net, int *count) {
  NET_CHECK(net);
  if (count == NULL) return MRC_ERR_NULL;
  *count = net->nn;
  return MRC_OK;
}

int mrc_net_element_count(const mrc_net *net, int *count) {
  NET_CHECK(net);
  if (count == NULL) return MRC_ERR_NULL;
  *count = net->ne;
  return MRC_OK;
}

int mrc_net_node_kind(const mrc_net *net, int node, int *kind) {
  NET_CHECK(net);
  if (kind == NULL) return MRC_ERR_NULL;
  if (bad_node(net, node)) return MRC_ERR_NODE;
  *kind = net->nodes[node].kind;
  return MRC_OK;
}

int mrc_net_element_kind(const mrc_net *net, int elem, int *kind) {
  NET_CHECK(net);
  if (kind == NULL) return MRC_ERR_NULL;
  if (bad_elem(net, elem)) return MRC_ERR_ELEMENT;
  *kind = net->els[elem].kind;
  return MRC_OK;
}

int mrc_net_element_nodes(const mrc_net *net, int elem, int *a, int *b) {
  NET_CHECK(net);
  if (bad_elem(net, elem)) return MRC_ERR_ELEMENT;
  if (a != NULL) *a = net->els[elem].a;
  if (b != NULL) *b = net->els[elem].b;
  return MRC_OK;
}

int mrc_net_mra_count(const mrc_net *net, int elem, int *count) {
  NET_CHECK(net);
  if (count == NULL) return MRC_ERR_NULL;
  if (bad_elem(net, elem) || net->els[elem].kind != MRC_ELEMENT_MRA) return MRC_ERR_ELEMENT;
  *count = net->els[elem].count;
  return MRC_OK;
}

int mrc_net_set_initial(mrc_net *net, int node, double x0, double v0) {
  mrc__node *nd;
  NET_USABLE(net, "mrc_net_set_initial");
  if (bad_node(net, node)) return node_error(net, node);
  if (!mrc__finite(x0) || !mrc__finite(v0))
    return mrc__fail(net->err, MRC_ERR_VALUE, "node %d: initial x0 = %g, v0 = %g must be finite", node, x0, v0);
  nd = &net->nodes[node];
  if (nd->kind != MRC_NODE_MASS && v0 != 0.0)
    return mrc__fail(net->err, MRC_ERR_VALUE, "node %d is %s: its velocity is not a state, v0 must be 0", node,
                     node_kind_name[nd->kind]);
  nd->x0 = x0;
  nd->v0 = v0;
  mrc__eval_refresh(net);
  return MRC_OK;
}

int mrc_net_set_mass(mrc_net *net, int node, double m) {
  NET_USABLE(net, "mrc_net_set_mass");
  if (bad_node(net, node)) return node_error(net, node);
  if (net->nodes[node].kind != MRC_NODE_MASS)
    return mrc__fail(net->err, MRC_ERR_NODE, "node %d is %s, not a mass", node, node_kind_name[net->nodes[node].kind]);
  if (!mass_ok(m))
    return mrc__fail(net->err, MRC_ERR_MASS, "node %d: mass %g kg (finite, > 0, with a finite 1/m)", node, m);
  net->nodes[node].m = m;
  net->nodes[node].inv_m = 1.0 / m;
  mrc__eval_refresh(net);
  return MRC_OK;
}

/* After finalisation a coefficient change must not leave a massless node floating. */
static int recheck(mrc_net *net) { return net->finalized ? check_floating(net) : MRC_OK; }

int mrc_net_set_coef(mrc_net *net, int elem, double value) {
  mrc__element *e;
  double old;
  int rc;
  NET_USABLE(net, "mrc_net_set_coef");
  if (bad_elem(net, elem)) return elem_error(net, elem);
  e = &net->els[elem];
  if (e->kind == MRC_ELEMENT_MRA)
    return mrc__fail(net->err, MRC_ERR_ELEMENT, "element %d is an MRA: use mrc_net_set_mra_param", elem);
  if (mrc__has_modes(e->kind))
    return mrc__fail(net->err, MRC_ERR_ELEMENT, "element %d is a %s: its coefficients are set when it is added", elem,
                     kind_name[e->kind]);
  if (!(mrc__finite(value) && value >= 0.0))
    return mrc__fail(net->err, MRC_ERR_COEF, "%s element %d: coefficient %g", kind_name[e->kind], elem, value);
  if (e->kind == MRC_ELEMENT_SPRING) {
    e->k = value;
    mrc__eval_refresh(net);
    return MRC_OK;
  }
  old = e->c;
  e->c = value;
  rc = recheck(net);
  if (rc != MRC_OK) e->c = old;
  mrc__eval_refresh(net);
  return rc;
}

int mrc_net_set_mra_param(mrc_net *net, int elem, int key, double value) {
  int rc;
  double old;
  NET_USABLE(net, "mrc_net_set_mra_param");
  rc = mra_elem(net, elem);
  if (rc != MRC_OK) return rc;
  if (key < 0 || key >= MRC_MRA_PARAM_COUNT)
    return mrc__fail(net->err, MRC_ERR_KEY, "MRA parameter key %d (valid 0..%d)", key, MRC_MRA_PARAM_COUNT - 1);
  rc = mrc__mra_check_param(net->els[elem].p, key, value, net->err);
  if (rc != MRC_OK) return rc;
  old = net->els[elem].p[key];
  net->els[elem].p[key] = value;
  rc = recheck(net);
  if (rc != MRC_OK) net->els[elem].p[key] = old;
  mrc__eval_refresh(net);
  return rc;
}

int mrc_net_get_mra_param(const mrc_net *net, int elem, int key, double *value) {
  NET_CHECK(net);
  if (value == NULL) return MRC_ERR_NULL;
  if (bad_elem(net, elem) || net->els[elem].kind != MRC_ELEMENT_MRA) return MRC_ERR_ELEMENT;
  if (key < 0 || key >= MRC_MRA_PARAM_COUNT) return MRC_ERR_KEY;
  *value = net->els[elem].p[key];
  return MRC_OK;
}

/* ---- reading back what was set ------------------------------------------------------------ */

/* The getters take a const network but still explain a failure: the message buffer is the one
 * part a const call writes (a handle is never used by two threads at once). */
static mrc_net *net_for_error(const mrc_net *net) { return (mrc_net *)net; }

static int getter_node(const mrc_net *net, int node, const void *out) {
  if (out == NULL) return mrc__fail(net_for_error(net)->err, MRC_ERR_NULL, "output pointer is NULL");
  if (bad_node(net, node)) return node_error(net_for_error(net), node);
  return MRC_OK;
}

/* elem must exist and, when kind >= 0, be of that kind. */
static int getter_elem(const mrc_net *net, int elem, int kind, const void *out) {
  if (out == NULL) return mrc__fail(net_for_error(net)->err, MRC_ERR_NULL, "output pointer is NULL");
  if (bad_elem(net, elem)) return elem_error(net_for_error(net), elem);
  if (kind >= 0 && net->els[elem].kind != kind)
    return mrc__fail(net_for_error(net)->err, MRC_ERR_ELEMENT, "element %d is a %s, not a%s %s", elem,
                     kind_name[net->els[elem].kind], kind == MRC_ELEMENT_MRA ? "n" : "", kind_name[kind]);
  return MRC_OK;
}

int mrc_net_get_mass(const mrc_net *net, int node, double *m) {
  int rc;
  NET_CHECK(net);
  rc = getter_node(net, node, m);
  if (rc != MRC_OK) return rc;
  if (net->nodes[node].kind != MRC_NODE_MASS)
    return mrc__fail(net_for_error(net)->err, MRC_ERR_NODE, "node %d is %s, not a mass", node,
                     node_kind_name[net->nodes[node].kind]);
  *m = net->nodes[node].m;
  return MRC_OK;
}

int mrc_net_get_initial(const mrc_net *net, int node, double *x0, double *v0) {
  NET_CHECK(net);
  if (bad_node(net, node)) return node_error(net_for_error(net), node);
  if (x0 != NULL) *x0 = net->nodes[node].x0;
  if (v0 != NULL) *v0 = net->nodes[node].v0;
  return MRC_OK;
}

int mrc_net_get_coef(const mrc_net *net, int elem, double *value) {
  int rc;
  NET_CHECK(net);
  rc = getter_elem(net, elem, -1, value);
  if (rc != MRC_OK) return rc;
  switch (net->els[elem].kind) {
  case MRC_ELEMENT_SPRING: *value = net->els[elem].k; return MRC_OK;
  case MRC_ELEMENT_DASHPOT: *value = net->els[elem].c; return MRC_OK;
  case MRC_ELEMENT_CONTACT:
  case MRC_ELEMENT_CRUSH:
    return mrc__fail(net_for_error(net)->err, MRC_ERR_ELEMENT, "element %d is a %s: it has no single coefficient",
                     elem, kind_name[net->els[elem].kind]);
  default:
    return mrc__fail(net_for_error(net)->err, MRC_ERR_ELEMENT, "element %d is an MRA: use mrc_net_get_mra_param",
                     elem);
  }
}

int mrc_net_get_d0(const mrc_net *net, int elem, double *d0) {
  int rc;
  NET_CHECK(net);
  rc = getter_elem(net, elem, MRC_ELEMENT_SPRING, d0);
  if (rc != MRC_OK) return rc;
  *d0 = net->els[elem].d0;
  return MRC_OK;
}

/* The private MRC__VOLT_* values are the public mrc_voltage_mode ones. */
int mrc_net_voltage_mode(const mrc_net *net, int elem, int *mode) {
  int rc;
  NET_CHECK(net);
  rc = getter_elem(net, elem, MRC_ELEMENT_MRA, mode);
  if (rc != MRC_OK) return rc;
  switch (net->els[elem].vmode) {
  case MRC__VOLT_SCHED: *mode = MRC_VOLTAGE_SCHEDULE; break;
  case MRC__VOLT_CTRL: *mode = MRC_VOLTAGE_CONTROLLER; break;
  default: *mode = MRC_VOLTAGE_CONSTANT; break;
  }
  return MRC_OK;
}

static const char *const volt_mode_name[] = {"a constant", "a schedule", "a controller"};

int mrc_net_get_voltage(const mrc_net *net, int elem, double *volts) {
  int rc;
  NET_CHECK(net);
  rc = getter_elem(net, elem, MRC_ELEMENT_MRA, volts);
  if (rc != MRC_OK) return rc;
  if (net->els[elem].vmode != MRC__VOLT_CONST)
    return mrc__fail(net_for_error(net)->err, MRC_ERR_STATE, "the voltage of MRA element %d is %s, not a constant",
                     elem, volt_mode_name[net->els[elem].vmode]);
  *volts = net->els[elem].volts;
  return MRC_OK;
}

int mrc_net_get_voltage_schedule(const mrc_net *net, int elem, double *t, double *v, size_t cap, size_t *n) {
  const mrc__element *e;
  int rc;
  NET_CHECK(net);
  rc = getter_elem(net, elem, MRC_ELEMENT_MRA, n);
  if (rc != MRC_OK) return rc;
  e = &net->els[elem];
  if (e->vmode != MRC__VOLT_SCHED)
    return mrc__fail(net_for_error(net)->err, MRC_ERR_STATE, "the voltage of MRA element %d is %s, not a schedule",
                     elem, volt_mode_name[e->vmode]);
  *n = e->sched_n;
  if (cap == 0) return MRC_OK;
  if (cap < e->sched_n)
    return mrc__fail(net_for_error(net)->err, MRC_ERR_RANGE,
                     "the schedule of MRA element %d has %zu points, more than the %zu given room", elem, e->sched_n,
                     cap);
  if (t == NULL || v == NULL) return mrc__fail(net_for_error(net)->err, MRC_ERR_NULL, "schedule arrays");
  memcpy(t, e->sched_t, e->sched_n * sizeof *t);
  memcpy(v, e->sched_v, e->sched_n * sizeof *v);
  return MRC_OK;
}

int mrc_net_get_mra_state(const mrc_net *net, int elem, double *state) {
  int rc;
  NET_CHECK(net);
  rc = getter_elem(net, elem, MRC_ELEMENT_MRA, state);
  if (rc != MRC_OK) return rc;
  memcpy(state, net->els[elem].s0, sizeof net->els[elem].s0);
  return MRC_OK;
}

int mrc_net_set_d0(mrc_net *net, int elem, double d0) {
  NET_USABLE(net, "mrc_net_set_d0");
  if (bad_elem(net, elem)) return elem_error(net, elem);
  if (net->els[elem].kind != MRC_ELEMENT_SPRING)
    return mrc__fail(net->err, MRC_ERR_ELEMENT, "element %d is a %s, not a spring", elem,
                     kind_name[net->els[elem].kind]);
  if (!mrc__finite(d0))
    return mrc__fail(net->err, MRC_ERR_COEF, "spring element %d: zero-force compression d0 = %g m", elem, d0);
  net->els[elem].d0 = d0;
  mrc__eval_refresh(net);
  return MRC_OK;
}

int mrc_net_set_mra_state(mrc_net *net, int elem, const double *state) {
  int rc;
  char who[32];
  NET_USABLE(net, "mrc_net_set_mra_state");
  if (state == NULL) return mrc__fail(net->err, MRC_ERR_NULL, "state");
  rc = mra_elem(net, elem);
  if (rc != MRC_OK) return rc;
  snprintf(who, sizeof who, "MRA element %d: ", elem);
  rc = mrc__mra_check_state(state, who, net->err);
  if (rc != MRC_OK) return rc;
  memcpy(net->els[elem].s0, state, sizeof net->els[elem].s0);
  return MRC_OK;
}

static void clear_schedule(mrc_net *net, mrc__element *e) {
  mrc__free(&net->alloc, e->sched_t);
  e->sched_t = e->sched_v = NULL;
  e->sched_n = 0;
}

int mrc_net_set_voltage(mrc_net *net, int elem, double volts) {
  int rc;
  NET_USABLE(net, "mrc_net_set_voltage");
  rc = mra_elem(net, elem);
  if (rc != MRC_OK) return rc;
  if (!(mrc__finite(volts) && volts >= 0.0))
    return mrc__fail(net->err, MRC_ERR_VALUE, "MRA element %d: voltage %g V must be finite and >= 0", elem, volts);
  clear_schedule(net, &net->els[elem]);
  net->els[elem].vmode = MRC__VOLT_CONST;
  net->els[elem].volts = volts;
  mrc__eval_refresh(net);
  return MRC_OK;
}

int mrc_net_set_voltage_schedule(mrc_net *net, int elem, const double *t, const double *v, size_t n) {
  int rc;
  size_t i;
  double *buf;
  mrc__element *e;
  NET_USABLE(net, "mrc_net_set_voltage_schedule");
  if (t == NULL || v == NULL) return mrc__fail(net->err, MRC_ERR_NULL, "schedule arrays");
  rc = mra_elem(net, elem);
  if (rc != MRC_OK) return rc;
  if (n == 0) return mrc__fail(net->err, MRC_ERR_RANGE, "MRA element %d: a schedule needs at least one point", elem);
  for (i = 0; i < n; i++) {
    if (!mrc__finite(t[i]) || !mrc__finite(v[i]) || v[i] < 0.0)
      return mrc__fail(net->err, MRC_ERR_VALUE, "MRA element %d: schedule point %zu (t = %g s, v = %g V)", elem, i,
                       t[i], v[i]);
    if (i > 0 && !(t[i] > t[i - 1]))
      return mrc__fail(net->err, MRC_ERR_VALUE, "MRA element %d: schedule times must increase (t[%zu] = %g after %g)",
                       elem, i, t[i], t[i - 1]);
  }
  buf = (double *)mrc__calloc(&net->alloc, 2 * n, sizeof(double));
  if (buf == NULL) return mrc__fail(net->err, MRC_ERR_NOMEM, "voltage schedule of %zu points", n);
  memcpy(buf, t, n * sizeof(double));
  memcpy(buf + n, v, n * sizeof(double));
  e = &net->els[elem];
  clear_schedule(net, e);
  e->sched_t = buf;
  e->sched_v = buf + n;
  e->sched_n = n;
  e->vmode = MRC__VOLT_SCHED;
  mrc__eval_refresh(net);
  return MRC_OK;
}

int mrc_net_set_voltage_controller(mrc_net *net, int elem, mrc_voltage_fn fn, void *user) {
  int rc;
  NET_USABLE(net, "mrc_net_set_voltage_controller");
  if (fn == NULL) return mrc__fail(net->err, MRC_ERR_NULL, "controller function");
  rc = mra_elem(net, elem);
  if (rc != MRC_OK) return rc;
  clear_schedule(net, &net->els[elem]);
  net->els[elem].vmode = MRC__VOLT_CTRL;
  net->els[elem].ctrl = fn;
  net->els[elem].ctrl_user = user;
  if (net->finalized) net->has_ctrl = 1;
  mrc__eval_refresh(net);
  return MRC_OK;
}

int mrc_net_state_size(const mrc_net *net, size_t *n) {
  NET_CHECK(net);
  if (n == NULL) return MRC_ERR_NULL;
  if (!net->finalized) return MRC_ERR_STATE;
  *n = net->n_state;
  return MRC_OK;
}

int mrc_net_state_index(const mrc_net *net, int var, int item, size_t *index) {
  size_t ix = MRC__NONE;
  NET_CHECK(net);
  if (index == NULL) return MRC_ERR_NULL;
  if (!net->finalized) return MRC_ERR_STATE;
  switch (var) {
  case MRC_VAR_NODE_X:
  case MRC_VAR_NODE_V:
    if (bad_node(net, item)) return MRC_ERR_NODE;
    ix = var == MRC_VAR_NODE_X ? net->nodes[item].ix : net->nodes[item].iv;
    if (ix == MRC__NONE) return MRC_ERR_NODE;
    break;
  case MRC_VAR_MRA_Y:
  case MRC_VAR_MRA_Z:
  case MRC_VAR_MRA_U:
    if (bad_elem(net, item) || net->els[item].kind != MRC_ELEMENT_MRA) return MRC_ERR_ELEMENT;
    ix = net->els[item].is + (size_t)(var - MRC_VAR_MRA_Y);
    break;
  case MRC_VAR_ENERGY:
    if (bad_elem(net, item)) return MRC_ERR_ELEMENT;
    ix = net->els[item].ie;
    break;
  case MRC_VAR_CRUSH_MAX:
  case MRC_VAR_CRUSH_DISSIPATED:
  case MRC_VAR_CRUSH_STORED:
    if (bad_elem(net, item) || net->els[item].kind != MRC_ELEMENT_CRUSH) return MRC_ERR_ELEMENT;
    ix = net->els[item].is + (size_t)(var - MRC_VAR_CRUSH_MAX);
    break;
  default:
    return MRC_ERR_KEY;
  }
  *index = ix;
  return MRC_OK;
}

int mrc_net_initial_state(const mrc_net *net, double *y, size_t n) {
  int i;
  NET_CHECK(net);
  if (y == NULL) return MRC_ERR_NULL;
  if (!net->finalized) return MRC_ERR_STATE;
  if (n != net->n_state) return MRC_ERR_RANGE;
  for (i = 0; i < net->nn; i++) {
    const mrc__node *nd = &net->nodes[i];
    if (nd->ix != MRC__NONE) y[nd->ix] = nd->x0;
    if (nd->iv != MRC__NONE) y[nd->iv] = nd->v0;
  }
  for (i = 0; i < net->ne; i++) {
    const mrc__element *e = &net->els[i];
    if (e->kind == MRC_ELEMENT_MRA) memcpy(y + e->is, e->s0, sizeof e->s0);
    if (e->kind == MRC_ELEMENT_CRUSH) y[e->is] = y[e->is + 1] = y[e->is + 2] = 0.0;
    y[e->ie] = 0.0;
  }
  return MRC_OK;
}

/* ---- screening ---------------------------------------------------------------------------- */

/* What flat state index i holds, for messages ("v of node 3", "u of MRA element 2"). */
static void describe_index(const mrc_net *net, size_t idx, char *buf, size_t cap) {
  int i;
  snprintf(buf, cap, "no variable");
  for (i = 0; i < net->nn; i++) {
    if (net->nodes[i].ix == idx) snprintf(buf, cap, "x of node %d", i);
    if (net->nodes[i].iv == idx) snprintf(buf, cap, "v of node %d", i);
  }
  for (i = 0; i < net->ne; i++) {
    const mrc__element *e = &net->els[i];
    if (e->kind == MRC_ELEMENT_MRA && idx >= e->is && idx < e->is + MRC_MRA_STATE_COUNT)
      snprintf(buf, cap, "%c of MRA element %d", "yzu"[idx - e->is], i);
    if (e->kind == MRC_ELEMENT_CRUSH && idx >= e->is && idx < e->is + 3)
      snprintf(buf, cap, "%s of crush element %d",
               idx == e->is ? "largest compression" : idx == e->is + 1 ? "dissipated energy" : "stored energy", i);
    if (e->ie == idx) snprintf(buf, cap, "absorbed energy of element %d", i);
  }
}

static size_t first_nonfinite(const double *x, size_t n) {
  size_t i;
  for (i = 0; i < n; i++)
    if (!mrc__finite(x[i])) break;
  return i;
}

/* Whether every x[i] is finite, cheaply enough to run on every evaluation: a double is not finite
 * when its exponent bits are all ones, and adding one to that field then carries into the top
 * bit; an integer OR over the array, which compilers vectorise. */
static int all_finite(const double *x, size_t n) {
  const uint64_t exponent = 0x7ff0000000000000u, one = 0x0010000000000000u;
  uint64_t carry = 0;
  size_t i;
  for (i = 0; i < n; i++) {
    uint64_t bits;
    memcpy(&bits, x + i, sizeof bits);
    carry |= (bits & exponent) + one;
  }
  return (carry >> 63) == 0;
}

/* MRC_ERR_VALUE naming the first non-finite entry of y (a state passed in) or dydt (finite inputs
 * that overflowed), MRC_OK when there is none. */
static int screen(mrc_net *net, const char *call, const char *what, const double *x, double t) {
  size_t i;
  char var[48];
  if (all_finite(x, net->n_state)) return MRC_OK;
  i = first_nonfinite(x, net->n_state);
  describe_index(net, i, var, sizeof var);
  return mrc__fail(net->err, MRC_ERR_VALUE, "%s: %s[%zu] (%s) = %g at t = %g s is not finite%s", call, what, i, var,
                   x[i], t, what[0] == 'y' ? "" : " (the state or a coefficient overflows)");
}

int mrc_net_rhs(mrc_net *net, double t, const double *y, double *dydt) {
  int rc;
  NET_USABLE(net, "mrc_net_rhs");
  if (y == NULL || dydt == NULL) return mrc__fail(net->err, MRC_ERR_NULL, "mrc_net_rhs: y or dydt is NULL");
  if (!net->finalized) return mrc__fail(net->err, MRC_ERR_STATE, "the network is not finalised");
  rc = mrc__net_rhs(net, t, y, dydt);
  if (rc != MRC_OK) return rc;
  /* One pass over the outputs: a non-finite state shows in them, and is then named exactly. */
  if (all_finite(dydt, net->n_state)) return MRC_OK;
  rc = screen(net, "mrc_net_rhs", "y", y, t);
  return rc != MRC_OK ? rc : screen(net, "mrc_net_rhs", "dydt", dydt, t);
}

/* The integrators screen every state and derivative themselves (a non-finite derivative rejects
 * the step, which a negative status here would turn into an abort), so this entry does not. */
int mrc_net_rhs_callback(double t, const double *y, double *dydt, void *user) {
  mrc_net *net = (mrc_net *)user;
  NET_USABLE(net, "mrc_net_rhs_callback");
  if (y == NULL || dydt == NULL) return mrc__fail(net->err, MRC_ERR_NULL, "mrc_net_rhs_callback: y or dydt is NULL");
  if (!net->finalized) return mrc__fail(net->err, MRC_ERR_STATE, "the network is not finalised");
  return mrc__net_rhs(net, t, y, dydt);
}

/* The work arrays mrc_net_eval reports from, all finite (finite inputs may still overflow). The
 * per-node arrays wx, wv, wfs and the per-element ones wd, wdd, wf are contiguous; a non-finite
 * affine part f0 or c shows in the force. */
static int screen_outputs(mrc_net *net, double t) {
  static const char *const node_what[] = {"position", "velocity", "force sum"};
  static const char *const elem_what[] = {"compression", "compression rate", "force"};
  const size_t nn = (size_t)net->nn, ne = (size_t)net->ne;
  size_t i = first_nonfinite(net->wd, 3 * ne); /* the elements first: the node sums follow them */
  if (i < 3 * ne)
    return mrc__fail(net->err, MRC_ERR_VALUE, "mrc_net_eval: the %s of element %zu at t = %g s is not finite (the "
                     "state or a coefficient overflows)", elem_what[i / ne], i % ne, t);
  i = first_nonfinite(net->wx, 3 * nn);
  if (i < 3 * nn)
    return mrc__fail(net->err, MRC_ERR_VALUE, "mrc_net_eval: the %s of node %zu at t = %g s is not finite (the state "
                     "or a coefficient overflows)", node_what[i / nn], i % nn, t);
  return MRC_OK;
}

int mrc_net_eval(mrc_net *net, double t, const double *y, double *x, double *v, double *a, double *d, double *ddot,
                 double *f) {
  int i, rc;
  NET_USABLE(net, "mrc_net_eval");
  if (y == NULL) return mrc__fail(net->err, MRC_ERR_NULL, "mrc_net_eval: y is NULL");
  if (!net->finalized) return mrc__fail(net->err, MRC_ERR_STATE, "the network is not finalised");
  rc = screen(net, "mrc_net_eval", "y", y, t);
  if (rc != MRC_OK) return rc;
  rc = mrc__net_kinematics(net, y);
  if (rc != MRC_OK) return rc;
  rc = screen_outputs(net, t);
  if (rc != MRC_OK) return rc;
  for (i = 0; i < net->nn; i++) {
    /* finite forces on a tiny mass can still overflow the acceleration */
    if (!mrc__finite(net->wfs[i] * net->nodes[i].inv_m))
      return mrc__fail(net->err, MRC_ERR_VALUE, "mrc_net_eval: the acceleration of node %d at t = %g s is not finite "
                       "(force %g N on %g kg)", i, t, net->wfs[i], net->nodes[i].m);
  }
  for (i = 0; i < net->nn; i++) {
    if (x != NULL) x[i] = net->wx[i];
    if (v != NULL) v[i] = net->wv[i];
    if (a != NULL) a[i] = net->wfs[i] * net->nodes[i].inv_m;
  }
  for (i = 0; i < net->ne; i++) {
    if (d != NULL) d[i] = net->wd[i];
    if (ddot != NULL) ddot[i] = net->wdd[i];
    if (f != NULL) f[i] = net->wf[i];
  }
  return MRC_OK;
}
