/* fuzz_net.c -- libFuzzer harness of networks and crash runs: the input is a small program of
 * builder calls (nodes, springs, dashpots, MRA elements, finalisation, the paper's models through
 * mrc_model_build), setters (initial conditions, masses, coefficients, MRA parameters and states,
 * constant, scheduled and controlled voltages), reads with ids in and out of range, right-hand side
 * evaluations, and crash runs with every method id (valid and not), bounded end times and step
 * counts so that one input runs in milliseconds. Oracles: every status is documented; a failed
 * setter or run leaves the network as it was (counts, kinds, topology, MRA parameters, initial
 * state and the right-hand side there) and says why in mrc_net_errmsg; reads give ids and indices
 * in range; a run that returns MRC_OK has finite series, final state and peaks, sample times from
 * 0 to t_end, every located peak at least every stored sample of the same quantity, and (adaptive
 * methods) the work-energy balance: initial kinetic energy = kinetic energy + the elements'
 * absorbed energies at every sample, within a tolerance tied to the run's rtol and atol. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"

#define MAX_NODES 10
#define MAX_ELEMS 16
#define MAX_STATE (2 * MAX_NODES + 4 * MAX_ELEMS)
#define MAX_SAMPLES 8192
#define MAX_RUNS 3 /* crash runs per input */
#define SNAP_CAP (8 + 4 * MAX_NODES + (6 + MRC_MRA_PARAM_COUNT) * MAX_ELEMS + 3 * MAX_STATE)

/* A controller whose law and failure mode the input chose. */
typedef struct controller {
  int id;       /* name in the trace: ctl<id> */
  int mode;     /* 0 law; 1 rejects (> 0), 2 aborts (< 0), 3 commands NaN, 4 commands -1 V, after t_switch */
  double gain, offset, t_switch;
  unsigned node;
} controller;

typedef struct harness {
  mrc_net *net;
  int finalized;
  double mass[MAX_NODES]; /* of mass nodes, as last set with success (0 otherwise) */
  controller ctl[MAX_ELEMS];
  int next_ctl;
  int runs;
} harness;

static int ctl_fn(double t, size_t n, const double *x, const double *v, double *volts, void *user) {
  const controller *c = (const controller *)user;
  (void)x;
  if (c->mode != 0 && t > c->t_switch) {
    if (c->mode == 1) return 1;
    if (c->mode == 2) return -1;
    *volts = c->mode == 3 ? NAN : -1.0;
    return 0;
  }
  *volts = c->offset + c->gain * fabs(v[c->node % n]);
  return 0;
}

static void trace_controller(const controller *c) {
  char guard[96] = "";
  const char *ts = fz_d(c->t_switch);
  switch (c->mode) {
  case 1: snprintf(guard, sizeof guard, "if (t > %s) return 1; ", ts); break;
  case 2: snprintf(guard, sizeof guard, "if (t > %s) return -1; ", ts); break;
  case 3: snprintf(guard, sizeof guard, "if (t > %s) { *volts = NAN; return 0; } ", ts); break;
  case 4: snprintf(guard, sizeof guard, "if (t > %s) { *volts = -1.0; return 0; } ", ts); break;
  default: break;
  }
  fz_def("static int ctl%d(double t, size_t n, const double *x, const double *v, double *volts, void *user) {\n"
         "  (void)t; (void)x; (void)user; %s*volts = %s + %s * fabs(v[%u %% n]); return 0;\n}",
         c->id, guard, fz_d(c->offset), fz_d(c->gain), c->node);
}

/* ---- snapshots ------------------------------------------------------------------------------ */
static size_t snapshot(const harness *H, double *s) {
  mrc_net *net = H->net;
  int nn = 0, ne = 0, i, k;
  size_t n = 0, size = 0;
  (void)mrc_net_node_count(net, &nn);
  (void)mrc_net_element_count(net, &ne);
  s[n++] = nn;
  s[n++] = ne;
  for (i = 0; i < nn && i < MAX_NODES + 2; i++) {
    int kind = -1;
    (void)mrc_net_node_kind(net, i, &kind);
    s[n++] = kind;
  }
  for (i = 0; i < ne && i < MAX_ELEMS + 2; i++) {
    int kind = -1, a = -1, b = -1, count = -1;
    (void)mrc_net_element_kind(net, i, &kind);
    (void)mrc_net_element_nodes(net, i, &a, &b);
    s[n++] = kind;
    s[n++] = a;
    s[n++] = b;
    s[n++] = mrc_net_mra_count(net, i, &count);
    s[n++] = count;
    if (kind == MRC_ELEMENT_MRA)
      for (k = 0; k < MRC_MRA_PARAM_COUNT; k++) {
        double v = NAN;
        (void)mrc_net_get_mra_param(net, i, k, &v);
        s[n++] = v;
      }
  }
  s[n++] = mrc_net_state_size(net, &size);
  if (size > 0 && size <= MAX_STATE) {
    double y[MAX_STATE], dy[MAX_STATE];
    s[n++] = (double)size;
    s[n++] = mrc_net_initial_state(net, y, size);
    memcpy(s + n, y, size * sizeof(double));
    n += size;
    memset(dy, 0, sizeof dy);
    s[n++] = mrc_net_rhs(net, 0.0, y, dy);
    memcpy(s + n, dy, size * sizeof(double));
    n += size;
  }
  return n;
}

/* A setter or builder call failed: the network must be as it was, with a message. */
static void after_failure(const harness *H, const double *before, size_t nb, int rc, const char *call) {
  double after[SNAP_CAP];
  const size_t na = snapshot(H, after);
  if (na != nb) fz_fail("unchanged_on_failure", "%s failed with %s and changed the network's size", call, fz_rc(rc));
  fz_check_same(before, after, nb < na ? nb : na, "unchanged_on_failure", call);
  if (mrc_net_errmsg(H->net)[0] == '\0') fz_fail("errmsg", "%s failed with %s and left no message", call, fz_rc(rc));
}

/* ---- decoding helpers ----------------------------------------------------------------------- */
static int node_count(const harness *H) {
  int n = 0;
  (void)mrc_net_node_count(H->net, &n);
  return n;
}
static int elem_count(const harness *H) {
  int n = 0;
  (void)mrc_net_element_count(H->net, &n);
  return n;
}

static void reset_shadow(harness *H) {
  memset(H->mass, 0, sizeof H->mass);
  memset(H->ctl, 0, sizeof H->ctl);
  H->finalized = 0;
}

static int add_op(harness *H, fz_in *in, unsigned op, char *call, size_t cap) {
  mrc_net *net = H->net;
  const int nn = node_count(H), ne = elem_count(H);
  int id = -1, rc;
  if ((op <= 2 && nn >= MAX_NODES) || (op >= 3 && ne >= MAX_ELEMS)) return MRC_OK;
  switch (op) {
  case 0: {
    const double x = fz_real(in, -0.1, 0.1);
    rc = mrc_net_add_fixed(net, x, &id);
    snprintf(call, cap, "mrc_net_add_fixed(net, %s, &id)", fz_d(x));
    break;
  }
  case 1: {
    const double m = fz_real_log(in, 1.0, 3000.0), x0 = fz_real(in, -0.1, 0.1), v0 = fz_real(in, -2.0, 15.0);
    rc = mrc_net_add_mass(net, m, x0, v0, &id);
    snprintf(call, cap, "mrc_net_add_mass(net, %s, %s, %s, &id)", fz_d(m), fz_d(x0), fz_d(v0));
    if (rc == MRC_OK && id >= 0 && id < MAX_NODES) H->mass[id] = m;
    break;
  }
  case 2: {
    const double x0 = fz_real(in, -0.1, 0.1);
    rc = mrc_net_add_massless(net, x0, &id);
    snprintf(call, cap, "mrc_net_add_massless(net, %s, &id)", fz_d(x0));
    break;
  }
  case 3: {
    const int a = fz_id(in, nn), b = fz_id(in, nn);
    const double k = fz_real_log(in, 1e2, 1e7), d0 = fz_real(in, -0.05, 0.05);
    rc = mrc_net_add_spring(net, a, b, k, d0, &id);
    snprintf(call, cap, "mrc_net_add_spring(net, %d, %d, %s, %s, &id)", a, b, fz_d(k), fz_d(d0));
    break;
  }
  case 4: {
    const int a = fz_id(in, nn), b = fz_id(in, nn);
    const double c = fz_real_log(in, 1.0, 1e5);
    rc = mrc_net_add_dashpot(net, a, b, c, &id);
    snprintf(call, cap, "mrc_net_add_dashpot(net, %d, %d, %s, &id)", a, b, fz_d(c));
    break;
  }
  default: {
    const int a = fz_id(in, nn), b = fz_id(in, nn), count = (int)fz_pick(in, 5);
    const int key = (int)fz_pick(in, MRC_MRA_PARAM_COUNT + 1);
    const double value = fz_real(in, 0.0, 3e4), volts = fz_real(in, 0.0, 5.0);
    mrc_mra *dev = NULL;
    if (mrc_mra_create(&dev, NULL) != MRC_OK) return MRC_OK;
    fz_call("mrc_mra_create(&dev, NULL);");
    if (key < MRC_MRA_PARAM_COUNT)
      fz_call("mrc_mra_set(dev, %d, %s); /* -> %s */", key, fz_d(value), fz_rc(mrc_mra_set(dev, key, value)));
    fz_call("mrc_mra_set_voltage(dev, %s); /* -> %s */", fz_d(volts), fz_rc(mrc_mra_set_voltage(dev, volts)));
    rc = mrc_net_add_mra(net, a, b, dev, count, &id);
    snprintf(call, cap, "mrc_net_add_mra(net, %d, %d, dev, %d, &id)", a, b, count);
    mrc_mra_free(dev); /* the trace frees it after the add (one_op) */
    break;
  }
  }
  if (rc == MRC_OK && !(id >= 0 && id == (op <= 2 ? nn : ne)))
    fz_fail("ids", "%s gave id %d; ids are consecutive from 0 (expected %d)", call, id, op <= 2 ? nn : ne);
  return rc;
}

static int set_op(harness *H, fz_in *in, unsigned op, char *call, size_t cap) {
  mrc_net *net = H->net;
  const int nn = node_count(H), ne = elem_count(H);
  int rc;
  switch (op) {
  case 7: {
    const int node = fz_id(in, nn);
    const double x0 = fz_real(in, -0.1, 0.1), v0 = (fz_u8(in) & 1) ? 0.0 : fz_real(in, -2.0, 15.0);
    rc = mrc_net_set_initial(net, node, x0, v0);
    snprintf(call, cap, "mrc_net_set_initial(net, %d, %s, %s)", node, fz_d(x0), fz_d(v0));
    break;
  }
  case 8: {
    const int node = fz_id(in, nn);
    const double m = fz_real_log(in, 1.0, 3000.0);
    rc = mrc_net_set_mass(net, node, m);
    snprintf(call, cap, "mrc_net_set_mass(net, %d, %s)", node, fz_d(m));
    if (rc == MRC_OK && node >= 0 && node < MAX_NODES) H->mass[node] = m;
    break;
  }
  case 9: {
    const int elem = fz_id(in, ne);
    const double v = fz_real_log(in, 1.0, 1e7);
    rc = mrc_net_set_coef(net, elem, v);
    snprintf(call, cap, "mrc_net_set_coef(net, %d, %s)", elem, fz_d(v));
    break;
  }
  case 10: {
    const int elem = fz_id(in, ne), key = (int)fz_pick(in, MRC_MRA_PARAM_COUNT + 2) - 1;
    double def = 1.0, v;
    if (mrc_mra_param_default(key, &def) != MRC_OK || def == 0.0) def = 1.0;
    v = fz_real(in, 0.0, 3.0 * fabs(def));
    if (key == MRC_MRA_N) v += 1.0;
    rc = mrc_net_set_mra_param(net, elem, key, v);
    snprintf(call, cap, "mrc_net_set_mra_param(net, %d, %d, %s)", elem, key, fz_d(v));
    break;
  }
  case 11: {
    const int elem = fz_id(in, ne);
    double s[3];
    s[0] = fz_real(in, -0.05, 0.05);
    s[1] = fz_real(in, -7e-3, 7e-3);
    s[2] = fz_real(in, 0.0, 5.0);
    fz_call("st[0] = %s; st[1] = %s; st[2] = %s;", fz_d(s[0]), fz_d(s[1]), fz_d(s[2]));
    rc = mrc_net_set_mra_state(net, elem, s);
    snprintf(call, cap, "mrc_net_set_mra_state(net, %d, st)", elem);
    break;
  }
  case 12: {
    const int elem = fz_id(in, ne);
    const double v = fz_real(in, 0.0, 5.0);
    rc = mrc_net_set_voltage(net, elem, v);
    snprintf(call, cap, "mrc_net_set_voltage(net, %d, %s)", elem, fz_d(v));
    break;
  }
  case 13: {
    const int elem = fz_id(in, ne);
    const size_t n = fz_pick(in, 6);
    double t[5], v[5], tt = 0.0;
    size_t i;
    char list[2][5 * 28 + 4];
    size_t lt = 0, lv = 0;
    list[0][0] = list[1][0] = '\0';
    for (i = 0; i < n && i < 5; i++) {
      tt += fz_real(in, -0.002, 0.03);
      t[i] = tt;
      v[i] = fz_real(in, 0.0, 5.0);
      lt += (size_t)snprintf(list[0] + lt, sizeof list[0] - lt, "%s%s", i ? ", " : "", fz_d(t[i]));
      lv += (size_t)snprintf(list[1] + lv, sizeof list[1] - lv, "%s%s", i ? ", " : "", fz_d(v[i]));
    }
    if (n > 0) fz_call("{ static const double ts[] = {%s}, vs[] = {%s}; memcpy(sch_t, ts, sizeof ts); memcpy(sch_v, vs, sizeof vs); }",
                       list[0], list[1]);
    rc = mrc_net_set_voltage_schedule(net, elem, t, v, n < 5 ? n : 5);
    snprintf(call, cap, "mrc_net_set_voltage_schedule(net, %d, sch_t, sch_v, %zu)", elem, n < 5 ? n : 5);
    break;
  }
  default: {
    const int elem = fz_id(in, ne);
    controller c;
    c.mode = (int)fz_pick(in, 6);
    if (c.mode > 4) c.mode = 0;
    c.gain = fz_real(in, 0.0, 1.0);
    c.offset = fz_real(in, 0.0, 3.0);
    c.t_switch = fz_real(in, 0.0, 0.08);
    c.node = fz_u8(in);
    c.id = H->next_ctl++;
    if (elem >= 0 && elem < MAX_ELEMS) {
      H->ctl[elem] = c;
      rc = mrc_net_set_voltage_controller(net, elem, ctl_fn, &H->ctl[elem]);
    } else {
      static controller spare;
      spare = c;
      rc = mrc_net_set_voltage_controller(net, elem, ctl_fn, &spare);
    }
    trace_controller(&c);
    snprintf(call, cap, "mrc_net_set_voltage_controller(net, %d, ctl%d, NULL)", elem, c.id);
    break;
  }
  }
  return rc;
}

/* ---- the paper's models --------------------------------------------------------------------- */
static void model_op(harness *H, fz_in *in) {
  static const char *const fields[14] = {"speed", "voltage", "mra_count", "u0", "x0", "m", "k2",
                                         "c2", "m1", "m2", "k3", "c3", "k4", "c4"};
  const int model = (int)fz_pick(in, MRC_MODEL_COUNT + 2) - 1;
  const unsigned mask = fz_u16(in);
  mrc_model_options o;
  mrc_net *fresh = NULL;
  double *field[14];
  int i, rc;
  (void)mrc_model_options_init(&o, sizeof o);
  field[0] = &o.speed, field[1] = &o.voltage, field[2] = NULL, field[3] = &o.u0, field[4] = &o.x0, field[5] = &o.m;
  field[6] = &o.k2, field[7] = &o.c2, field[8] = &o.m1, field[9] = &o.m2, field[10] = &o.k3, field[11] = &o.c3;
  field[12] = &o.k4, field[13] = &o.c4;
  fz_call("mrc_model_options_init(&mo, sizeof mo);");
  for (i = 0; i < 14; i++) {
    if (!((mask >> i) & 1u)) continue;
    if (i == 2) {
      o.mra_count = (int)fz_pick(in, 5);
      fz_call("mo.mra_count = %d;", o.mra_count);
      continue;
    }
    switch (i) {
    case 0: *field[i] = fz_real(in, 0.5, 30.0); break;
    case 1: case 3: *field[i] = fz_real(in, 0.0, 5.0); break;
    case 4: *field[i] = fz_real(in, -0.2, 0.3); break;
    case 5: case 8: case 9: *field[i] = fz_real_log(in, 10.0, 3000.0); break;
    case 6: case 10: case 12: *field[i] = fz_real_log(in, 1e3, 1e7); break;
    default: *field[i] = fz_real_log(in, 10.0, 1e5); break;
    }
    fz_call("mo.%s = %s;", fields[i], fz_d(*field[i]));
  }
  rc = mrc_model_build(model, &o, NULL, &fresh);
  fz_call("mrc_net_free(net); net = NULL; mrc_model_build(%d, &mo, NULL, &net); /* -> %s */", model, fz_rc(rc));
  fz_check_status(rc, "mrc_model_build");
  if (rc != MRC_OK) {
    if (fresh != NULL) fz_fail("out_null", "mrc_model_build failed with %s and left *out non-NULL", fz_rc(rc));
    /* keep the old network in the harness; the printed program rebuilds nothing, so say so */
    fz_call("/* (the harness keeps its previous network: read `net` below as that one) */");
    return;
  }
  mrc_net_free(H->net);
  H->net = fresh;
  reset_shadow(H);
  H->finalized = 1;
  if (model <= MRC_MODEL_1DOF_EXTENDED) {
    H->mass[1] = o.m;
  } else {
    H->mass[1] = o.m1;
    H->mass[2] = o.m2;
  }
}

/* ---- reads ---------------------------------------------------------------------------------- */
static void read_op(harness *H, fz_in *in) {
  mrc_net *net = H->net;
  const int nn = node_count(H), ne = elem_count(H);
  const unsigned what = fz_pick(in, 8);
  int rc, a = -9, b = -9, k = -9;
  size_t ix = 0, size = 0;
  double v = NAN;
  const int size_rc = mrc_net_state_size(net, &size);
  switch (what) {
  case 0: {
    const int node = fz_id(in, nn);
    rc = mrc_net_node_kind(net, node, &k);
    fz_call("mrc_net_node_kind(net, %d, &k); /* -> %s, %d */", node, fz_rc(rc), k);
    if (rc == MRC_OK && !(k >= MRC_NODE_FIXED && k <= MRC_NODE_MASSLESS && node >= 0 && node < nn))
      fz_fail("read_range", "node %d of %d has kind %d", node, nn, k);
    break;
  }
  case 1: {
    const int elem = fz_id(in, ne);
    rc = mrc_net_element_kind(net, elem, &k);
    fz_call("mrc_net_element_kind(net, %d, &k); /* -> %s, %d */", elem, fz_rc(rc), k);
    if (rc == MRC_OK && !(k >= MRC_ELEMENT_SPRING && k <= MRC_ELEMENT_MRA && elem >= 0 && elem < ne))
      fz_fail("read_range", "element %d of %d has kind %d", elem, ne, k);
    break;
  }
  case 2: {
    const int elem = fz_id(in, ne);
    rc = mrc_net_element_nodes(net, elem, &a, &b);
    fz_call("mrc_net_element_nodes(net, %d, &aa, &bb); /* -> %s, %d %d */", elem, fz_rc(rc), a, b);
    if (rc == MRC_OK && !(a >= 0 && a < nn && b >= 0 && b < nn && a != b))
      fz_fail("read_range", "element %d joins nodes %d and %d of %d", elem, a, b, nn);
    break;
  }
  case 3: {
    const int elem = fz_id(in, ne);
    rc = mrc_net_mra_count(net, elem, &k);
    fz_call("mrc_net_mra_count(net, %d, &k); /* -> %s, %d */", elem, fz_rc(rc), k);
    if (rc == MRC_OK && k < 1) fz_fail("read_range", "MRA element %d has %d devices", elem, k);
    break;
  }
  case 4: {
    const int elem = fz_id(in, ne), key = (int)fz_pick(in, MRC_MRA_PARAM_COUNT + 2) - 1;
    rc = mrc_net_get_mra_param(net, elem, key, &v);
    fz_call("mrc_net_get_mra_param(net, %d, %d, &vv); /* -> %s, %s */", elem, key, fz_rc(rc), fz_d(v));
    if (rc == MRC_OK && !fz_finite(v)) fz_fail("finite", "MRA parameter %d of element %d is %s", key, elem, fz_d(v));
    break;
  }
  case 5: {
    const int var = (int)fz_pick(in, 8) - 1, item = fz_id(in, var <= MRC_VAR_NODE_V ? nn : ne);
    rc = mrc_net_state_index(net, var, item, &ix);
    fz_call("mrc_net_state_index(net, %d, %d, &ix); /* -> %s, %zu */", var, item, fz_rc(rc), ix);
    if (rc == MRC_OK && !(size_rc == MRC_OK && ix < size))
      fz_fail("read_range", "state index %zu of variable %d item %d, state size %zu", ix, var, item, size);
    break;
  }
  case 6: {
    const int model = (int)fz_pick(in, MRC_MODEL_COUNT + 2) - 1, role = (int)fz_pick(in, 7) - 1;
    const char *name = mrc_model_name(model);
    rc = mrc_model_role_id(model, role, &k);
    fz_call("mrc_model_role_id(%d, %d, &k); /* -> %s, %d; name %s */", model, role, fz_rc(rc), k, name ? name : "NULL");
    if ((name != NULL) != (model >= 0 && model < MRC_MODEL_COUNT))
      fz_fail("read_range", "mrc_model_name(%d) = %s", model, name ? name : "NULL");
    if (rc == MRC_OK && !(k >= 0 && k <= 4)) fz_fail("read_range", "model %d role %d has id %d", model, role, k);
    break;
  }
  default: {
    double y[MAX_STATE + 1];
    const size_t n = size + fz_pick(in, 3) - 1;
    rc = mrc_net_initial_state(net, y, n <= MAX_STATE ? n : MAX_STATE);
    fz_call("mrc_net_initial_state(net, y, %zu); /* -> %s */", n <= MAX_STATE ? n : MAX_STATE, fz_rc(rc));
    if (rc == MRC_OK) fz_check_finite(y, n, "finite", "initial state");
    break;
  }
  }
  fz_check_status(rc, "a network read");
}

static void rhs_op(harness *H, fz_in *in) {
  double y[MAX_STATE], dy[MAX_STATE], x[MAX_NODES], v[MAX_NODES], a[MAX_NODES], d[MAX_ELEMS], dd[MAX_ELEMS],
      f[MAX_ELEMS];
  size_t size = 0, i;
  const double t = fz_real(in, 0.0, 0.1);
  int rc, finite_in = 1;
  if (mrc_net_state_size(H->net, &size) != MRC_OK || size > MAX_STATE) return;
  (void)mrc_net_initial_state(H->net, y, size);
  fz_call("mrc_net_initial_state(net, y, %zu);", size);
  for (i = 0; i < size && fz_more(in); i++) {
    if (fz_u8(in) < 200) continue;
    y[i] += fz_real(in, -0.05, 0.05);
    fz_call("y[%zu] = %s;", i, fz_d(y[i]));
  }
  for (i = 0; i < size; i++) finite_in &= fz_finite(y[i]);
  rc = mrc_net_rhs(H->net, t, y, dy);
  fz_call("mrc_net_rhs(net, %s, y, dy); /* -> %s */", fz_d(t), fz_rc(rc));
  if (rc <= 0) fz_check_status(rc, "mrc_net_rhs");
  if (rc == MRC_OK && finite_in) fz_check_finite(dy, size, "rhs_finite", "mrc_net_rhs dydt");
  rc = mrc_net_eval(H->net, t, y, x, v, a, d, dd, f);
  fz_call("mrc_net_eval(net, %s, y, x, v, a, d, dd, f); /* -> %s */", fz_d(t), fz_rc(rc));
  if (rc <= 0) fz_check_status(rc, "mrc_net_eval");
  if (rc == MRC_OK && finite_in) {
    const size_t nn = (size_t)node_count(H), ne = (size_t)elem_count(H);
    fz_check_finite(x, nn, "rhs_finite", "mrc_net_eval x");
    fz_check_finite(v, nn, "rhs_finite", "mrc_net_eval v");
    fz_check_finite(a, nn, "rhs_finite", "mrc_net_eval a");
    fz_check_finite(f, ne, "rhs_finite", "mrc_net_eval f");
  }
}

/* ---- crash runs ----------------------------------------------------------------------------- */
static void get_series(const mrc_result *r, int s, int item, double *out, size_t ns) {
  const int rc = mrc_result_series(r, s, item, out, ns);
  if (rc != MRC_OK) fz_fail("series", "mrc_result_series(%d, %d) -> %s on an OK result", s, item, fz_rc(rc));
}

/* A located maximum must not be below any stored sample of the same quantity, beyond rounding:
 * relative to the quantity's own samples, and to `floor`, the largest such quantity anywhere in
 * the network (a compression that stays at rounding noise has no meaningful maximum). */
static void check_peak(const mrc_result *r, int peak, int item, const double *q, size_t ns, double t_end, double floor) {
  double pv = NAN, pt = NAN, top = -INFINITY, scale = 0.0;
  size_t j, at = 0;
  const int rc = mrc_result_peak(r, peak, item, &pv, &pt);
  fz_check_status(rc, "mrc_result_peak");
  if (rc == MRC_ERR_STATE) return; /* kind not asked for */
  if (rc != MRC_OK) fz_fail("peak", "mrc_result_peak(%d, %d) -> %s on an OK result", peak, item, fz_rc(rc));
  if (!fz_finite(pv) || !(pt >= 0.0 && pt <= t_end))
    fz_fail("run_finite", "peak %d of item %d = %s at t = %s (run to %s)", peak, item, fz_d(pv), fz_d(pt), fz_d(t_end));
  for (j = 0; j < ns; j++) {
    if (fabs(q[j]) > scale) scale = fabs(q[j]);
    if (q[j] > top) {
      top = q[j];
      at = j;
    }
  }
  if (ns > 0 && pv < top - (1e-9 * scale + 1e-12 * floor + 1e-300))
    fz_fail("peak_below_sample", "mrc_result_peak(%d, %d) = %s at t = %s, below the stored sample %zu = %s", peak, item,
            fz_d(pv), fz_d(pt), at, fz_d(top));
}

/* Work space of the run checks: a run's series, and per sample the kinetic energy, the absorbed
 * energies and the scale of the energy residual's rounding. */
static double buf[6][MAX_SAMPLES], q[MAX_SAMPLES], ke[MAX_SAMPLES], eabs[MAX_SAMPLES], escale[MAX_SAMPLES];

/* Sizes, final state, statistics and sample times of an OK result; returns the sample count. */
static size_t check_shape(const harness *H, const mrc_result *r, const mrc_sim_options *o) {
  double yend[MAX_STATE];
  const int nn = node_count(H), ne = elem_count(H);
  int rn = -1, re = -1;
  size_t ns = 0, n_state = 0, net_state = 0, j;
  int64_t steps = -1, accepted = -1;
  (void)mrc_result_node_count(r, &rn);
  (void)mrc_result_element_count(r, &re);
  (void)mrc_result_sample_count(r, &ns);
  (void)mrc_result_state_size(r, &n_state);
  (void)mrc_net_state_size(H->net, &net_state);
  if (rn != nn || re != ne || n_state != net_state || n_state > MAX_STATE)
    fz_fail("result_sizes", "result has %d nodes, %d elements, state %zu; network %d, %d, %zu", rn, re, n_state, nn, ne,
            net_state);
  if (ns > MAX_SAMPLES) fz_fail("result_sizes", "%zu samples", ns);
  if (mrc_result_final_state(r, yend, n_state) != MRC_OK) fz_fail("result_sizes", "final state not readable");
  fz_check_finite(yend, n_state, "run_finite", "final state");
  (void)mrc_result_stat(r, MRC_STAT_STEPS, &steps);
  (void)mrc_result_stat(r, MRC_STAT_ACCEPTED, &accepted);
  if (!(accepted >= 1 && accepted <= steps))
    fz_fail("stats", "%lld steps attempted, %lld accepted", (long long)steps, (long long)accepted);
  if (ns > 0) {
    get_series(r, MRC_SERIES_TIME, 0, buf[0], ns);
    if (buf[0][0] != 0.0 || buf[0][ns - 1] != o->t_end)
      fz_fail("sample_times", "samples from %s to %s, run from 0 to %s", fz_d(buf[0][0]), fz_d(buf[0][ns - 1]),
              fz_d(o->t_end));
    for (j = 1; j < ns; j++)
      if (!(buf[0][j] > buf[0][j - 1])) fz_fail("sample_times", "sample %zu at %s after %s", j, fz_d(buf[0][j]), fz_d(buf[0][j - 1]));
  }
  return ns;
}

/* The largest magnitude of each kind of quantity over the whole network, the rounding floors of
 * check_peak: fl[0] x and d, fl[1] v, fl[2] a, fl[3] f, fl[4] energies and f*d. */
static void rounding_floors(const harness *H, const mrc_result *r, size_t ns, double *fl) {
  const int nn = node_count(H), ne = elem_count(H);
  double mx = 0.0;
  int i, s;
  size_t j;
  memset(fl, 0, 5 * sizeof *fl);
  for (i = 0; i < nn; i++)
    for (s = 0; s < 3; s++) {
      get_series(r, MRC_SERIES_NODE_X + s, i, buf[1], ns);
      for (j = 0; j < ns; j++) fl[s] = fmax(fl[s], fabs(buf[1][j]));
    }
  for (i = 0; i < ne; i++) {
    get_series(r, MRC_SERIES_ELEM_D, i, buf[1], ns);
    get_series(r, MRC_SERIES_ELEM_FORCE, i, buf[2], ns);
    get_series(r, MRC_SERIES_ELEM_ENERGY, i, buf[3], ns);
    for (j = 0; j < ns; j++) {
      fl[0] = fmax(fl[0], fabs(buf[1][j]));
      fl[3] = fmax(fl[3], fabs(buf[2][j]));
      fl[4] = fmax(fl[4], fabs(buf[3][j]) + fabs(buf[1][j] * buf[2][j]));
    }
  }
  for (i = 0; i < nn && i < MAX_NODES; i++) mx += H->mass[i];
  fl[4] += 0.5 * mx * fl[1] * fl[1];
}

/* Node series finite, node peaks above their samples; adds the kinetic energies to ke. */
static void check_nodes(const harness *H, const mrc_result *r, size_t ns, double t_end, const double *fl) {
  const int nn = node_count(H);
  int i, kind;
  size_t j;
  for (i = 0; i < nn; i++) {
    kind = -1;
    (void)mrc_net_node_kind(H->net, i, &kind);
    get_series(r, MRC_SERIES_NODE_X, i, buf[1], ns);
    get_series(r, MRC_SERIES_NODE_V, i, buf[2], ns);
    get_series(r, MRC_SERIES_NODE_A, i, buf[3], ns);
    fz_check_finite(buf[1], ns, "run_finite", "series NODE_X");
    fz_check_finite(buf[2], ns, "run_finite", "series NODE_V");
    fz_check_finite(buf[3], ns, "run_finite", "series NODE_A");
    check_peak(r, MRC_PEAK_NODE_MAX_X, i, buf[1], ns, t_end, fl[0]);
    for (j = 0; j < ns; j++) q[j] = fabs(buf[3][j]);
    check_peak(r, MRC_PEAK_NODE_MAX_ABS_A, i, q, ns, t_end, fl[2]);
    for (j = 0; j < ns; j++) q[j] = fabs(buf[2][j]);
    check_peak(r, MRC_PEAK_NODE_MAX_ABS_V, i, q, ns, t_end, fl[1]);
    if (kind == MRC_NODE_MASS && i < MAX_NODES)
      for (j = 0; j < ns; j++) {
        ke[j] += 0.5 * H->mass[i] * buf[2][j] * buf[2][j];
        escale[j] += H->mass[i] * fabs(buf[2][j]);
      }
  }
}

/* Element series finite (MRA series for MRA elements only), element peaks above their samples;
 * adds the absorbed energies to eabs. */
static void check_elements(const harness *H, const mrc_result *r, size_t ns, double t_end, const double *fl) {
  const int ne = elem_count(H);
  int i, kind, s;
  size_t j;
  for (i = 0; i < ne; i++) {
    kind = -1;
    (void)mrc_net_element_kind(H->net, i, &kind);
    get_series(r, MRC_SERIES_ELEM_D, i, buf[1], ns);
    get_series(r, MRC_SERIES_ELEM_DDOT, i, buf[2], ns);
    get_series(r, MRC_SERIES_ELEM_FORCE, i, buf[3], ns);
    get_series(r, MRC_SERIES_ELEM_ENERGY, i, buf[4], ns);
    fz_check_finite(buf[1], ns, "run_finite", "series ELEM_D");
    fz_check_finite(buf[2], ns, "run_finite", "series ELEM_DDOT");
    fz_check_finite(buf[3], ns, "run_finite", "series ELEM_FORCE");
    fz_check_finite(buf[4], ns, "run_finite", "series ELEM_ENERGY");
    for (j = 0; j < ns; j++) q[j] = fabs(buf[3][j]);
    check_peak(r, MRC_PEAK_ELEM_MAX_ABS_F, i, q, ns, t_end, fl[3]);
    for (j = 0; j < ns; j++) q[j] = fabs(buf[1][j]);
    check_peak(r, MRC_PEAK_ELEM_MAX_ABS_D, i, q, ns, t_end, fl[0]);
    check_peak(r, MRC_PEAK_ELEM_MAX_ENERGY, i, buf[4], ns, t_end, fl[4]);
    for (j = 0; j < ns; j++) q[j] = buf[3][j] * buf[1][j];
    check_peak(r, MRC_PEAK_ELEM_MAX_FD, i, q, ns, t_end, fl[4]);
    for (j = 0; j < ns; j++) {
      eabs[j] += buf[4][j];
      escale[j] += fabs(buf[4][j]) + 1.0;
    }
    if (kind == MRC_ELEMENT_MRA) {
      for (s = MRC_SERIES_MRA_Y; s <= MRC_SERIES_MRA_VOLTAGE; s++) {
        get_series(r, s, i, buf[5], ns);
        fz_check_finite(buf[5], ns, "run_finite", "series MRA_*");
      }
    } else if (mrc_result_series(r, MRC_SERIES_MRA_Y, i, buf[5], ns) != MRC_ERR_ELEMENT) {
      fz_fail("series", "MRA series of element %d, which is not an MRA, did not answer MRC_ERR_ELEMENT", i);
    }
  }
}

/* Work-energy balance: kinetic energy + absorbed energies is the initial kinetic energy. The
 * energies are states integrated under the same error control, so the residual is of the order
 * of the tolerances times the energies and momenta involved; 1e3 leaves room for the global
 * error growing over the steps. A fixed-step RK4 run has no tolerance to compare with. */
static void check_energy(const mrc_sim_options *o, size_t ns) {
  double e0;
  size_t j;
  if (o->ode.method == MRC_METHOD_RK4 || ns == 0) return;
  e0 = ke[0] + eabs[0];
  for (j = 0; j < ns; j++) {
    const double resid = ke[j] + eabs[j] - e0;
    const double tol = 1e3 * (o->ode.rtol * (ke[0] + ke[j] + escale[j]) + o->ode.atol * (escale[0] + escale[j]));
    if (!fz_finite(e0) || !fz_finite(ke[j] + eabs[j]) || !fz_finite(tol)) continue; /* beyond double's range */
    if (!(fabs(resid) <= tol))
      fz_fail("energy_balance",
              "at sample %zu (t = %s): kinetic %s + absorbed %s differs from the initial %s by %s (tolerance %s, "
              "rtol %s, atol %s)",
              j, fz_d(buf[0][j]), fz_d(ke[j]), fz_d(eabs[j]), fz_d(e0), fz_d(resid), fz_d(tol), fz_d(o->ode.rtol),
              fz_d(o->ode.atol));
  }
}

static void check_run(const harness *H, const mrc_result *r, const mrc_sim_options *o) {
  double fl[5];
  const size_t ns = check_shape(H, r, o);
  rounding_floors(H, r, ns, fl);
  memset(ke, 0, sizeof ke);
  memset(eabs, 0, sizeof eabs);
  memset(escale, 0, sizeof escale);
  check_nodes(H, r, ns, o->t_end, fl);
  check_elements(H, r, ns, o->t_end, fl);
  check_energy(o, ns);
}

static void run_op(harness *H, fz_in *in) {
  static const int methods[8] = {MRC_METHOD_RK4, MRC_METHOD_RK45, MRC_METHOD_RK45_HYST, MRC_METHOD_RODAS,
                                 MRC_METHOD_RK45, 0, MRC_METHOD_AUTO, MRC_METHOD_RK45_HYST};
  mrc_sim_options o;
  mrc_result *r = NULL;
  double before[SNAP_CAP];
  size_t nb, size = 0;
  unsigned hsel, ssel, psel;
  int rc;
  double t0;
  (void)mrc_sim_options_init(&o, sizeof o);
  o.ode.method = methods[fz_pick(in, 8)];
  o.ode.rtol = fz_real_log(in, 1e-9, 1e-2);
  o.ode.atol = fz_real_log(in, 1e-12, 1e-4);
  o.t_end = fz_real_log(in, 1e-4, 0.08);
  hsel = fz_u8(in);
  o.ode.h = fz_real_log(in, 1e-6, 1e-2);
  if (o.ode.method != MRC_METHOD_RK4 && !(hsel & 1u)) o.ode.h = 0.0;
  o.ode.hmin = (hsel & 2u) ? fz_real_log(in, 1e-12, 1e-6) : 0.0;
  o.ode.hmax = (hsel & 4u) ? fz_real_log(in, 1e-5, 1e-2) : 0.0;
  o.ode.max_steps = 1 + (int64_t)(fz_u16(in) % 4000u);
  ssel = fz_u8(in);
  if (ssel < 160)
    o.sample_dt = fz_finite(o.t_end) && o.t_end > 0.0 ? o.t_end / (double)(1 + ssel % 100u) : 1e-3;
  else if (ssel < 200)
    o.sample_dt = 0.0;
  else
    o.sample_dt = fz_real(in, 0.0, 0.01);
  psel = fz_u8(in);
  o.peaks = psel < 200 ? MRC_PEAKS_ALL : (int64_t)fz_u8(in);
  /* bound the work of one input: a stiff-solver step costs the cube of the state size (AUTO may
   * take every step with it) */
  if (mrc_net_state_size(H->net, &size) == MRC_OK &&
      (o.ode.method == MRC_METHOD_RODAS || o.ode.method == MRC_METHOD_AUTO)) {
    const int64_t cap = (int64_t)(4e6 / (double)((size + 1) * (size + 1) * (size + 1))) + 20;
    if (o.ode.max_steps > cap) o.ode.max_steps = cap;
  }
  if (fz_finite(o.t_end) && fz_finite(o.sample_dt) && o.sample_dt > 0.0 && o.t_end / o.sample_dt > MAX_SAMPLES - 2)
    o.sample_dt = o.t_end / (MAX_SAMPLES - 2);
  fz_call("mrc_sim_options_init(&so, sizeof so); so.ode.method = %d; so.ode.rtol = %s; so.ode.atol = %s; so.ode.h = %s;",
          o.ode.method, fz_d(o.ode.rtol), fz_d(o.ode.atol), fz_d(o.ode.h));
  fz_call("so.ode.hmin = %s; so.ode.hmax = %s; so.ode.max_steps = %lld; so.t_end = %s; so.sample_dt = %s; so.peaks = %lld;",
          fz_d(o.ode.hmin), fz_d(o.ode.hmax), (long long)o.ode.max_steps, fz_d(o.t_end), fz_d(o.sample_dt),
          (long long)o.peaks);
  nb = snapshot(H, before);
  t0 = fz_cpu();
  rc = mrc_sim_run(H->net, &o, &r);
  fz_call("mrc_sim_run(net, &so, &res); /* -> %s */", fz_rc(rc));
  fz_check_time(t0, "mrc_sim_run");
  fz_check_status(rc, "mrc_sim_run");
  if (rc != MRC_OK) {
    if (r != NULL) fz_fail("out_null", "mrc_sim_run failed with %s and left *out non-NULL", fz_rc(rc));
    after_failure(H, before, nb, rc, "mrc_sim_run");
    return;
  }
  check_run(H, r, &o);
  {
    double after[SNAP_CAP];
    const size_t na = snapshot(H, after);
    fz_check_same(before, after, na < nb ? na : nb, "run_leaves_network", "mrc_sim_run (OK)");
  }
  mrc_result_free(r);
  fz_call("mrc_result_free(res); res = NULL;");
}

/* ---- the program ---------------------------------------------------------------------------- */
static void one_op(harness *H, fz_in *in) {
  const unsigned op = fz_pick(in, 20);
  char call[256];
  double before[SNAP_CAP];
  size_t nb;
  int rc;
  if (op == 15) {
    model_op(H, in);
    return;
  }
  if (op == 16 || op == 17) {
    if (H->runs++ < MAX_RUNS) run_op(H, in);
    return;
  }
  if (op == 18) {
    read_op(H, in);
    return;
  }
  if (op == 19) {
    rhs_op(H, in);
    return;
  }
  nb = snapshot(H, before);
  call[0] = '\0';
  if (op <= 5) {
    rc = add_op(H, in, op, call, sizeof call);
    if (call[0] == '\0') return;
  } else if (op == 6) {
    rc = mrc_net_finalize(H->net);
    snprintf(call, sizeof call, "mrc_net_finalize(net)");
    if (rc == MRC_OK) {
      if (H->finalized) fz_fail("finalize_twice", "mrc_net_finalize accepted a finalised network");
      H->finalized = 1;
    }
  } else {
    rc = set_op(H, in, op, call, sizeof call);
  }
  fz_call("%s; /* -> %s */", call, fz_rc(rc));
  if (op == 5) fz_call("mrc_mra_free(dev);");
  fz_check_status(rc, call);
  if (rc != MRC_OK) after_failure(H, before, nb, rc, call);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static harness H;
  fz_in in;
  int ops = 0;
  fz_in_init(&in, data, size);
  fz_trace_reset("fuzz_net");
  memset(&H, 0, sizeof H);
  fz_def("static double sch_t[5], sch_v[5];");
  fz_call("mrc_net *net = NULL; mrc_mra *dev = NULL; mrc_result *res = NULL; mrc_model_options mo; mrc_sim_options so;");
  fz_call("double st[3], y[%d], dy[%d], x[%d], v[%d], a[%d], d[%d], dd[%d], f[%d], vv; int id, k, aa, bb; size_t ix;",
          MAX_STATE + 1, MAX_STATE, MAX_NODES, MAX_NODES, MAX_NODES, MAX_ELEMS, MAX_ELEMS, MAX_ELEMS);
  if (mrc_net_create(&H.net, NULL) != MRC_OK) return 0;
  fz_call("mrc_net_create(&net, NULL);");
  while (fz_more(&in) && ops++ < 40) one_op(&H, &in);
  mrc_net_free(H.net);
  fz_call("mrc_net_free(net);");
  fz_trace_done();
  return 0;
}
