/* batch.c -- many crash runs of one finalised network, one per row of a table of parameter values
 * (include/mrcrash.h, "Batch runs"). A batch holds the network, the run options and its columns:
 * input columns say which setter each value of a row goes to, output columns which number of the
 * run's result each value of an output row is. A batch run opens one crash run (sim.c's run
 * object: integrator, formulation, working set and result, allocated once) and reruns it for every
 * row, each row applied over the original network and undone after its run, in reverse column
 * order to the values saved when it was applied, so rows are independent and the network is left
 * as it was. Only the network's public setters and getters and the result's accessors are used;
 * the run object is the one private entry (batch -> sim). Severity metrics are computed on pulses
 * recorded during each row's run by severity_run.c's recorder (batch -> severity), so they are
 * mrc_pulse_run's. */
#include "severity_impl.h"
#include "sim_impl.h"

#include <stdio.h>
#include <string.h>

typedef struct batch_col {
  int what, item, key;
  size_t slot; /* input columns: first of the values saved to undo the column; metric columns: pulse */
} batch_col;

/* The pulse of one node named by metric columns, recorded during every row's run. */
typedef struct batch_pulse {
  mrc__pulse_recorder rec;
  int ok; /* the row's pulse is set */
} batch_pulse;

struct mrc_batch {
  mrc_net *net;
  mrc_allocator alloc; /* the network's */
  mrc_sim_options o;   /* full size, checked */
  batch_col *in, *out;
  size_t n_in, cap_in, n_out, cap_out;
  double *undo; /* saved values of the row being run */
  size_t n_undo, cap_undo;
  batch_pulse *pulses; /* one per node of the metric columns */
  size_t n_pulses, cap_pulses;
  int nn, ne;
  size_t n_state;
  char err[MRC_ERRMSG_CAP];
};

/* ---- lifetime ------------------------------------------------------------------------------- */

int mrc_batch_create(mrc_net *net, const mrc_sim_options *o, mrc_batch **out) {
  mrc_batch *b;
  mrc_sim_options full;
  int rc;
  if (out == NULL) return MRC_ERR_NULL;
  *out = NULL;
  if (net == NULL) return MRC_ERR_NULL;
  if (o == NULL) return mrc__fail(mrc__net_errbuf(net), MRC_ERR_NULL, "mrc_batch_create: options are NULL");
  if (!mrc__net_is_finalized(net))
    return mrc__fail(mrc__net_errbuf(net), MRC_ERR_STATE, "mrc_batch_create: the network must be finalised");
  rc = mrc__sim_options_read(net, o, &full);
  if (rc != MRC_OK) return rc;
  b = (mrc_batch *)mrc__calloc(mrc__net_allocator(net), 1, sizeof *b);
  if (b == NULL) return mrc__fail(mrc__net_errbuf(net), MRC_ERR_NOMEM, "batch");
  b->net = net;
  b->alloc = *mrc__net_allocator(net);
  b->o = full;
  (void)mrc_net_node_count(net, &b->nn);
  (void)mrc_net_element_count(net, &b->ne);
  (void)mrc_net_state_size(net, &b->n_state);
  *out = b;
  return MRC_OK;
}

void mrc_batch_free(mrc_batch *b) {
  mrc_allocator a;
  if (b == NULL) return;
  a = b->alloc;
  while (b->n_pulses > 0) mrc_pulse_free(b->pulses[--b->n_pulses].rec.p);
  mrc__free(&a, b->pulses);
  mrc__free(&a, b->in);
  mrc__free(&a, b->out);
  mrc__free(&a, b->undo);
  mrc__free(&a, b);
}

const char *mrc_batch_errmsg(const mrc_batch *b) { return b == NULL ? "" : b->err; }

int mrc_batch_input_count(const mrc_batch *b, size_t *n) {
  if (b == NULL || n == NULL) return MRC_ERR_NULL;
  *n = b->n_in;
  return MRC_OK;
}

int mrc_batch_output_count(const mrc_batch *b, size_t *n) {
  if (b == NULL || n == NULL) return MRC_ERR_NULL;
  *n = b->n_out;
  return MRC_OK;
}

/* Room for `need` items of `size` bytes in *p (capacity *cap), by doubling. */
static int batch_grow(const mrc_allocator *a, void **p, size_t *cap, size_t need, size_t size) {
  size_t c = *cap ? *cap : 8;
  void *q;
  if (need <= *cap) return MRC_OK;
  while (c < need) c *= 2;
  q = mrc__calloc(a, c, size);
  if (q == NULL) return MRC_ERR_NOMEM;
  if (*p != NULL) memcpy(q, *p, *cap * size);
  mrc__free(a, *p);
  *p = q;
  *cap = c;
  return MRC_OK;
}

/* ---- input columns -------------------------------------------------------------------------- */

static const char *batch_mra_param_text(int key) {
  const char *s = mrc_mra_param_name(key);
  return s != NULL ? s : "?";
}

static const char *const batch_state_names[MRC_MRA_STATE_COUNT] = {"y", "z", "u"};

/* What input column c sets, as text ("c0a of MRA element 4"). */
static void batch_input_text(const batch_col *c, char *buf, size_t cap) {
  switch (c->what) {
  case MRC_BATCH_IN_MASS: snprintf(buf, cap, "mass of node %d", c->item); break;
  case MRC_BATCH_IN_X0: snprintf(buf, cap, "x0 of node %d", c->item); break;
  case MRC_BATCH_IN_V0: snprintf(buf, cap, "v0 of node %d", c->item); break;
  case MRC_BATCH_IN_SPEED: snprintf(buf, cap, "speed of every mass node"); break;
  case MRC_BATCH_IN_COEF: snprintf(buf, cap, "coefficient of element %d", c->item); break;
  case MRC_BATCH_IN_D0: snprintf(buf, cap, "d0 of spring %d", c->item); break;
  case MRC_BATCH_IN_MRA_PARAM: snprintf(buf, cap, "%s of MRA element %d", batch_mra_param_text(c->key), c->item); break;
  case MRC_BATCH_IN_VOLTAGE: snprintf(buf, cap, "voltage of MRA element %d", c->item); break;
  default: snprintf(buf, cap, "initial %s of MRA element %d", batch_state_names[c->key], c->item); break;
  }
}

static int batch_node_is(const mrc_batch *b, int node, int kind) {
  int k = -1;
  return node >= 0 && node < b->nn && mrc_net_node_kind(b->net, node, &k) == MRC_OK && (kind < 0 || k == kind);
}

static int batch_elem_kind(const mrc_batch *b, int elem) {
  int k = -1;
  if (elem < 0 || elem >= b->ne || mrc_net_element_kind(b->net, elem, &k) != MRC_OK) return -1;
  return k;
}

/* Checks an input column against the network; message into b->err naming column `col`. */
static int batch_input_check(mrc_batch *b, const batch_col *c, size_t col) {
  const int ek = batch_elem_kind(b, c->item);
  switch (c->what) {
  case MRC_BATCH_IN_MASS:
  case MRC_BATCH_IN_V0:
    if (!batch_node_is(b, c->item, MRC_NODE_MASS))
      return mrc__fail(b->err, MRC_ERR_NODE, "input column %zu: node %d is not a mass node", col, c->item);
    return MRC_OK;
  case MRC_BATCH_IN_X0:
    if (!batch_node_is(b, c->item, -1)) return mrc__fail(b->err, MRC_ERR_NODE, "input column %zu: no node %d", col, c->item);
    return MRC_OK;
  case MRC_BATCH_IN_SPEED: return MRC_OK;
  case MRC_BATCH_IN_COEF:
    if (ek != MRC_ELEMENT_SPRING && ek != MRC_ELEMENT_DASHPOT)
      return mrc__fail(b->err, MRC_ERR_ELEMENT, "input column %zu: element %d is not a spring or dashpot", col, c->item);
    return MRC_OK;
  case MRC_BATCH_IN_D0:
    if (ek != MRC_ELEMENT_SPRING)
      return mrc__fail(b->err, MRC_ERR_ELEMENT, "input column %zu: element %d is not a spring", col, c->item);
    return MRC_OK;
  case MRC_BATCH_IN_MRA_PARAM:
  case MRC_BATCH_IN_VOLTAGE:
  case MRC_BATCH_IN_MRA_STATE:
    if (ek != MRC_ELEMENT_MRA)
      return mrc__fail(b->err, MRC_ERR_ELEMENT, "input column %zu: element %d is not an MRA element", col, c->item);
    if (c->what == MRC_BATCH_IN_MRA_PARAM && mrc_mra_param_name(c->key) == NULL)
      return mrc__fail(b->err, MRC_ERR_KEY, "input column %zu: %d is not an mrc_mra_param key", col, c->key);
    if (c->what == MRC_BATCH_IN_MRA_STATE && (c->key < 0 || c->key >= MRC_MRA_STATE_COUNT))
      return mrc__fail(b->err, MRC_ERR_KEY, "input column %zu: %d is not an mrc_mra_state key (0 y, 1 z, 2 u)", col,
                       c->key);
    return MRC_OK;
  default:
    return mrc__fail(b->err, MRC_ERR_KEY, "input column %zu: target %d is not an mrc_batch_input", col, c->what);
  }
}

int mrc_batch_add_input(mrc_batch *b, int target, int item, int key, size_t *column) {
  batch_col c;
  size_t slots;
  int rc;
  if (b == NULL) return MRC_ERR_NULL;
  c.what = target;
  c.item = item;
  c.key = key;
  c.slot = b->n_undo;
  rc = batch_input_check(b, &c, b->n_in);
  if (rc != MRC_OK) return rc;
  slots = target == MRC_BATCH_IN_SPEED ? (size_t)b->nn : target == MRC_BATCH_IN_MRA_STATE ? 3 : 2;
  if (batch_grow(&b->alloc, (void **)&b->in, &b->cap_in, b->n_in + 1, sizeof c) != MRC_OK ||
      batch_grow(&b->alloc, (void **)&b->undo, &b->cap_undo, b->n_undo + slots, sizeof(double)) != MRC_OK)
    return mrc__fail(b->err, MRC_ERR_NOMEM, "input column %zu", b->n_in);
  b->in[b->n_in] = c;
  b->n_undo += slots;
  if (column != NULL) *column = b->n_in;
  b->n_in++;
  b->err[0] = '\0';
  return MRC_OK;
}

/* Sets input column c to v, first saving what it replaces into u[]. */
static int batch_input_apply(mrc_batch *b, const batch_col *c, double v, double *u) {
  mrc_net *net = b->net;
  double s[MRC_MRA_STATE_COUNT];
  int i, rc;
  switch (c->what) {
  case MRC_BATCH_IN_MASS:
    (void)mrc_net_get_mass(net, c->item, &u[0]);
    return mrc_net_set_mass(net, c->item, v);
  case MRC_BATCH_IN_X0:
    (void)mrc_net_get_initial(net, c->item, &u[0], &u[1]);
    return mrc_net_set_initial(net, c->item, v, u[1]);
  case MRC_BATCH_IN_V0:
    (void)mrc_net_get_initial(net, c->item, &u[0], &u[1]);
    return mrc_net_set_initial(net, c->item, u[0], v);
  case MRC_BATCH_IN_SPEED:
    for (i = 0; i < b->nn; i++) (void)mrc_net_get_initial(net, i, NULL, &u[i]); /* all saved first */
    for (i = 0; i < b->nn; i++) {
      double x0;
      if (!batch_node_is(b, i, MRC_NODE_MASS)) continue;
      (void)mrc_net_get_initial(net, i, &x0, NULL);
      rc = mrc_net_set_initial(net, i, x0, v);
      if (rc != MRC_OK) return rc;
    }
    return MRC_OK;
  case MRC_BATCH_IN_COEF:
    (void)mrc_net_get_coef(net, c->item, &u[0]);
    return mrc_net_set_coef(net, c->item, v);
  case MRC_BATCH_IN_D0:
    (void)mrc_net_get_d0(net, c->item, &u[0]);
    return mrc_net_set_d0(net, c->item, v);
  case MRC_BATCH_IN_MRA_PARAM:
    (void)mrc_net_get_mra_param(net, c->item, c->key, &u[0]);
    return mrc_net_set_mra_param(net, c->item, c->key, v);
  case MRC_BATCH_IN_VOLTAGE:
    (void)mrc_net_get_voltage(net, c->item, &u[0]);
    return mrc_net_set_voltage(net, c->item, v);
  default:
    (void)mrc_net_get_mra_state(net, c->item, s);
    memcpy(u, s, sizeof s);
    s[c->key] = v;
    return mrc_net_set_mra_state(net, c->item, s);
  }
}

/* Puts back what batch_input_apply saved in u[] (after a setter refused the value, it is still there). */
static int batch_input_undo(mrc_batch *b, const batch_col *c, const double *u) {
  mrc_net *net = b->net;
  double x0, v0;
  int i, rc;
  switch (c->what) {
  case MRC_BATCH_IN_MASS: return mrc_net_set_mass(net, c->item, u[0]);
  case MRC_BATCH_IN_X0:
  case MRC_BATCH_IN_V0: return mrc_net_set_initial(net, c->item, u[0], u[1]);
  case MRC_BATCH_IN_SPEED:
    for (i = 0; i < b->nn; i++) {
      if (!batch_node_is(b, i, MRC_NODE_MASS)) continue;
      (void)mrc_net_get_initial(net, i, &x0, &v0);
      rc = mrc_net_set_initial(net, i, x0, u[i]);
      if (rc != MRC_OK) return rc;
    }
    return MRC_OK;
  case MRC_BATCH_IN_COEF: return mrc_net_set_coef(net, c->item, u[0]);
  case MRC_BATCH_IN_D0: return mrc_net_set_d0(net, c->item, u[0]);
  case MRC_BATCH_IN_MRA_PARAM: return mrc_net_set_mra_param(net, c->item, c->key, u[0]);
  case MRC_BATCH_IN_VOLTAGE: return mrc_net_set_voltage(net, c->item, u[0]);
  default: return mrc_net_set_mra_state(net, c->item, u);
  }
}

/* ---- output columns ------------------------------------------------------------------------- */

static int batch_output_check(mrc_batch *b, const batch_col *c, size_t col) {
  switch (c->what) {
  case MRC_BATCH_OUT_PEAK:
  case MRC_BATCH_OUT_PEAK_TIME:
    if (c->key < 0 || c->key >= MRC_PEAK_COUNT)
      return mrc__fail(b->err, MRC_ERR_KEY, "output column %zu: %d is not an mrc_peak", col, c->key);
    if (c->key <= MRC_PEAK_NODE_MAX_ABS_V && !batch_node_is(b, c->item, -1))
      return mrc__fail(b->err, MRC_ERR_NODE, "output column %zu: no node %d for a node peak", col, c->item);
    if (c->key >= MRC_PEAK_ELEM_MAX_ABS_F && batch_elem_kind(b, c->item) < 0)
      return mrc__fail(b->err, MRC_ERR_ELEMENT, "output column %zu: no element %d for an element peak", col, c->item);
    if (!((b->o.peaks >> c->key) & 1))
      return mrc__fail(b->err, MRC_ERR_STATE, "output column %zu: peak kind %d is not in the options' peaks", col,
                       c->key);
    return MRC_OK;
  case MRC_BATCH_OUT_MONITOR:
  case MRC_BATCH_OUT_MONITOR_TIME:
    if (c->key != MRC_MONITOR_MAX && c->key != MRC_MONITOR_MIN)
      return mrc__fail(b->err, MRC_ERR_KEY, "output column %zu: %d is not an mrc_monitor_extremum", col, c->key);
    if (c->item < 0 || (size_t)c->item >= b->o.n_monitors)
      return mrc__fail(b->err, MRC_ERR_RANGE, "output column %zu: monitor value %d of %zu", col, c->item,
                       b->o.n_monitors);
    return MRC_OK;
  case MRC_BATCH_OUT_WORK_ENERGY:
    if (c->key < MRC_BATCH_KE0 || c->key > MRC_BATCH_RESIDUAL_END)
      return mrc__fail(b->err, MRC_ERR_KEY, "output column %zu: %d is not an mrc_batch_energy", col, c->key);
    return MRC_OK;
  case MRC_BATCH_OUT_STAT:
    if (c->key < 0 || c->key >= MRC_STAT_COUNT)
      return mrc__fail(b->err, MRC_ERR_KEY, "output column %zu: %d is not an mrc_stat", col, c->key);
    return MRC_OK;
  case MRC_BATCH_OUT_FINAL_STATE:
    if (c->item < 0 || (size_t)c->item >= b->n_state)
      return mrc__fail(b->err, MRC_ERR_RANGE, "output column %zu: state component %d of %zu", col, c->item,
                       b->n_state);
    return MRC_OK;
  case MRC_BATCH_OUT_METRIC:
  case MRC_BATCH_OUT_METRIC_TIME:
    if (c->key < 0 || c->key >= MRC_BATCH_METRIC_COUNT)
      return mrc__fail(b->err, MRC_ERR_KEY, "output column %zu: %d is not an mrc_batch_metric", col, c->key);
    if (!batch_node_is(b, c->item, MRC_NODE_MASS))
      return mrc__fail(b->err, MRC_ERR_NODE, "output column %zu: node %d is not a mass node (a pulse needs one)", col,
                       c->item);
    return MRC_OK;
  default:
    return mrc__fail(b->err, MRC_ERR_KEY, "output column %zu: %d is not an mrc_batch_output", col, c->what);
  }
}

/* The pulse of node `node` for a metric column: the one an earlier column made, or a new one;
 * its index into *slot. */
static int batch_pulse_of(mrc_batch *b, int node, size_t *slot) {
  batch_pulse *bp;
  size_t k;
  for (k = 0; k < b->n_pulses; k++)
    if (b->pulses[k].rec.node == node) {
      *slot = k;
      return MRC_OK;
    }
  if (batch_grow(&b->alloc, (void **)&b->pulses, &b->cap_pulses, b->n_pulses + 1, sizeof *bp) != MRC_OK)
    return MRC_ERR_NOMEM;
  bp = &b->pulses[b->n_pulses];
  memset(bp, 0, sizeof *bp);
  if (mrc_pulse_create(&bp->rec.p, &b->alloc) != MRC_OK) return MRC_ERR_NOMEM;
  bp->rec.node = node;
  *slot = b->n_pulses++;
  return MRC_OK;
}

int mrc_batch_add_output(mrc_batch *b, int output, int item, int key, size_t *column) {
  batch_col c;
  int rc;
  if (b == NULL) return MRC_ERR_NULL;
  c.what = output;
  c.item = item;
  c.key = key;
  c.slot = 0;
  rc = batch_output_check(b, &c, b->n_out);
  if (rc != MRC_OK) return rc;
  if ((output == MRC_BATCH_OUT_METRIC || output == MRC_BATCH_OUT_METRIC_TIME) &&
      batch_pulse_of(b, item, &c.slot) != MRC_OK)
    return mrc__fail(b->err, MRC_ERR_NOMEM, "output column %zu: the pulse of node %d", b->n_out, item);
  if (batch_grow(&b->alloc, (void **)&b->out, &b->cap_out, b->n_out + 1, sizeof c) != MRC_OK)
    return mrc__fail(b->err, MRC_ERR_NOMEM, "output column %zu", b->n_out);
  b->out[b->n_out] = c;
  if (column != NULL) *column = b->n_out;
  b->n_out++;
  b->err[0] = '\0';
  return MRC_OK;
}

/* Output column c of a finished run. */
static double batch_output_value(const mrc_result *r, const batch_col *c) {
  double v = NAN, t = NAN, e[3] = {NAN, NAN, NAN};
  int64_t s = 0;
  switch (c->what) {
  case MRC_BATCH_OUT_PEAK:
  case MRC_BATCH_OUT_PEAK_TIME:
    (void)mrc_result_peak(r, c->key, c->item, &v, &t);
    return c->what == MRC_BATCH_OUT_PEAK ? v : t;
  case MRC_BATCH_OUT_MONITOR:
  case MRC_BATCH_OUT_MONITOR_TIME:
    (void)mrc_result_monitor(r, (size_t)c->item, c->key, &v, &t);
    return c->what == MRC_BATCH_OUT_MONITOR ? v : t;
  case MRC_BATCH_OUT_WORK_ENERGY:
    (void)mrc_result_work_energy(r, &e[0], &e[1], &e[2]);
    return e[c->key];
  case MRC_BATCH_OUT_STAT:
    (void)mrc_result_stat(r, c->key, &s);
    return (double)s;
  default:
    return r->y_end[c->item];
  }
}

/* ---- severity metrics ------------------------------------------------------------------------ */

static const char *const batch_metric_names[MRC_BATCH_METRIC_COUNT] = {
    "ASI", "THIV", "PHD", "OLC", "HIC15", "HIC36", "delta-v", "max deceleration", "crush", "rebound"};

/* Metric key of pulse p: its value and the time its function returns first. */
static int batch_metric(mrc_pulse *p, int key, double *v, double *t) {
  double other = NAN;
  switch (key) {
  case MRC_BATCH_METRIC_ASI: return mrc_pulse_asi(p, v, t);
  case MRC_BATCH_METRIC_THIV: return mrc_pulse_thiv(p, v, t);
  case MRC_BATCH_METRIC_PHD: return mrc_pulse_phd(p, v, t);
  case MRC_BATCH_METRIC_OLC: return mrc_pulse_olc(p, v, &other, t);
  case MRC_BATCH_METRIC_HIC15: return mrc_pulse_hic(p, 0.015, v, t, &other);
  case MRC_BATCH_METRIC_HIC36: return mrc_pulse_hic(p, 0.036, v, t, &other);
  case MRC_BATCH_METRIC_DELTA_V: return mrc_pulse_delta_v(p, v, t);
  case MRC_BATCH_METRIC_MAX_DECEL: return mrc_pulse_max_decel(p, v, t);
  case MRC_BATCH_METRIC_CRUSH: return mrc_pulse_crush(p, v, t);
  default: return mrc_pulse_rebound(p, v, t);
  }
}

/* The run's monitor when the batch records pulses: the options' monitor first (its values keep
 * their indices), then one recorder per pulse, each with a value of its own, as in mrc_pulse_run. */
static int batch_monitor(double t, const double *y, const double *x, const double *v, const double *a, const double *d,
                         const double *ddot, const double *f, double *g, void *user) {
  mrc_batch *b = (mrc_batch *)user;
  size_t k;
  int rc = 0;
  if (b->o.n_monitors > 0) rc = b->o.monitor(t, y, x, v, a, d, ddot, f, g, b->o.monitor_user);
  for (k = 0; k < b->n_pulses && rc == 0; k++) rc = mrc__pulse_record(t, y, x, v, a, d, ddot, f, g, &b->pulses[k].rec);
  return rc;
}

/* The options a batch's runs use: the batch's, with the pulse recorders when there are metrics. */
static void batch_run_options(mrc_batch *b, mrc_sim_options *o) {
  size_t k;
  *o = b->o;
  if (b->n_pulses == 0) return;
  for (k = 0; k < b->n_pulses; k++) {
    mrc__pulse_recorder *r = &b->pulses[k].rec;
    r->user = NULL; /* batch_monitor calls the options' monitor itself, once */
    r->n_user = b->o.n_monitors + k;
  }
  o->monitor = batch_monitor;
  o->monitor_user = b;
  o->n_monitors = b->o.n_monitors + b->n_pulses;
}

/* Each pulse of the row's run made from its knots; the first failure (a recorder out of memory,
 * fewer than 2 knots) as the row's status. */
static int batch_pulses_set(mrc_batch *b, size_t i, size_t *fails) {
  size_t k;
  int rc = MRC_OK;
  for (k = 0; k < b->n_pulses; k++) {
    batch_pulse *bp = &b->pulses[k];
    int prc = bp->rec.failed ? bp->rec.failed : mrc__pulse_set_recorded(bp->rec.p, mrc__pulse_recorded(&bp->rec));
    bp->ok = prc == MRC_OK;
    if (prc != MRC_OK && rc == MRC_OK) {
      rc = prc;
      if (*fails == 0)
        snprintf(b->err, MRC_ERRMSG_CAP, "row %zu: the pulse of node %d: %.200s", i, bp->rec.node,
                 mrc_pulse_errmsg(bp->rec.p));
    }
  }
  return rc;
}

/* Metric column j of row i into *out; a metric the pulse does not attain gives NaN and its status. */
static int batch_metric_column(mrc_batch *b, const batch_col *c, size_t i, size_t j, size_t fails, double *out) {
  batch_pulse *bp = &b->pulses[c->slot];
  double v = NAN, t = NAN;
  int rc = bp->ok ? batch_metric(bp->rec.p, c->key, &v, &t) : MRC_ERR_STATE;
  *out = rc != MRC_OK ? NAN : c->what == MRC_BATCH_OUT_METRIC ? v : t;
  if (rc != MRC_OK && fails == 0 && bp->ok)
    snprintf(b->err, MRC_ERRMSG_CAP, "row %zu, output column %zu (%s of node %d): %.180s", i, j,
             batch_metric_names[c->key], c->item, mrc_pulse_errmsg(bp->rec.p));
  return rc;
}

/* ---- running ---------------------------------------------------------------------------------- */

/* Row i: applies its values, runs, writes its outputs; returns the row's status, with the first
 * failing row's message in b->err. *undo_rc gets a failure to undo the row (the batch then stops). */
static int batch_run_row(mrc_batch *b, mrc__run *R, size_t i, const double *in, double *out, size_t *fails, int *undo_rc) {
  char what[64];
  size_t j, applied = 0;
  int rc = MRC_OK;
  for (j = 0; j < b->n_in && rc == MRC_OK; j++) {
    const double v = in[j];
    if (!mrc__finite(v)) {
      rc = MRC_ERR_VALUE;
      if (*fails == 0) {
        batch_input_text(&b->in[j], what, sizeof what);
        mrc__fail(b->err, rc, "row %zu, input column %zu (%s): %g is not finite", i, j, what, v);
      }
      break;
    }
    rc = batch_input_apply(b, &b->in[j], v, b->undo + b->in[j].slot);
    applied = j + 1; /* a refused value leaves the old one, which the undo sets again */
    if (rc != MRC_OK && *fails == 0) {
      batch_input_text(&b->in[j], what, sizeof what);
      snprintf(b->err, MRC_ERRMSG_CAP, "row %zu, input column %zu (%s): %.120s", i, j, what,
               mrc_net_errmsg(b->net));
    }
  }
  if (rc == MRC_OK) {
    for (j = 0; j < b->n_pulses; j++) {
      b->pulses[j].rec.n = 0;
      b->pulses[j].rec.last = 0;
      b->pulses[j].rec.failed = 0;
      b->pulses[j].rec.step_end = &R->step_end; /* knots at the integrator's own states */
    }
    rc = mrc__run_exec(R);
    if (rc != MRC_OK && *fails == 0) {
      const mrc__pulse_recorder *r = NULL;
      for (j = 0; j < b->n_pulses; j++)
        if (b->pulses[j].rec.failed) r = &b->pulses[j].rec;
      if (r != NULL) rc = r->failed;
      if (r != NULL)
        snprintf(b->err, MRC_ERRMSG_CAP, "row %zu: recording %zu knots of node %d", i, r->n, r->node);
      else
        snprintf(b->err, MRC_ERRMSG_CAP, "row %zu: %.220s", i, mrc_net_errmsg(b->net));
    }
    if (rc == MRC_OK) rc = batch_pulses_set(b, i, fails);
  }
  if (rc != MRC_OK) {
    for (j = 0; j < b->n_out; j++) out[j] = NAN;
  } else {
    for (j = 0; j < b->n_out; j++) {
      const batch_col *c = &b->out[j];
      if (c->what == MRC_BATCH_OUT_METRIC || c->what == MRC_BATCH_OUT_METRIC_TIME) {
        const int mrc = batch_metric_column(b, c, i, j, *fails + (rc != MRC_OK), &out[j]);
        if (rc == MRC_OK) rc = mrc;
      } else {
        out[j] = batch_output_value(R->res, c);
      }
    }
  }
  while (applied > 0) {
    const batch_col *c = &b->in[--applied];
    const int urc = batch_input_undo(b, c, b->undo + c->slot);
    if (urc != MRC_OK && *undo_rc == MRC_OK) {
      batch_input_text(c, what, sizeof what);
      *undo_rc = mrc__fail(b->err, urc, "row %zu: restoring input column %zu (%s) failed: %.80s", i, applied, what,
                           mrc_net_errmsg(b->net));
    }
  }
  if (rc != MRC_OK) (*fails)++;
  return rc;
}

/* Checks done once per call: pointers, widths, voltage columns. */
static int batch_run_check(mrc_batch *b, size_t rows, const double *in, size_t in_width, const double *out,
                     size_t out_width, const int *status) {
  size_t j;
  if (status == NULL && rows > 0) return mrc__fail(b->err, MRC_ERR_NULL, "status array");
  if (in_width != b->n_in)
    return mrc__fail(b->err, MRC_ERR_RANGE, "input rows of %zu values, but the batch has %zu input columns", in_width,
                     b->n_in);
  if (out_width != b->n_out)
    return mrc__fail(b->err, MRC_ERR_RANGE, "output rows of %zu values, but the batch has %zu output columns",
                     out_width, b->n_out);
  if (rows > 0 && ((in == NULL && in_width > 0) || (out == NULL && out_width > 0)))
    return mrc__fail(b->err, MRC_ERR_NULL, "input or output matrix");
  for (j = 0; j < b->n_in; j++) {
    int mode = -1;
    if (b->in[j].what != MRC_BATCH_IN_VOLTAGE) continue;
    (void)mrc_net_voltage_mode(b->net, b->in[j].item, &mode);
    if (mode != MRC_VOLTAGE_CONSTANT)
      return mrc__fail(b->err, MRC_ERR_STATE,
                       "input column %zu: MRA element %d has a voltage schedule or controller, not a constant voltage",
                       j, b->in[j].item);
  }
  return MRC_OK;
}

int mrc_batch_run(mrc_batch *b, size_t rows, const double *in, size_t in_width, double *out, size_t out_width,
                  int *status, size_t *failed) {
  mrc_sim_options o;
  mrc__run R;
  size_t i, fails = 0;
  int rc, undo_rc = MRC_OK;
  if (b == NULL) return MRC_ERR_NULL;
  b->err[0] = '\0';
  rc = batch_run_check(b, rows, in, in_width, out, out_width, status);
  if (rc != MRC_OK) return rc;
  if (failed != NULL) *failed = 0;
  if (rows == 0) return MRC_OK;
  memset(&R, 0, sizeof R);
  batch_run_options(b, &o);
  rc = mrc__run_open(&R, b->net, &o);
  if (rc != MRC_OK) {
    snprintf(b->err, MRC_ERRMSG_CAP, "%.250s", mrc_net_errmsg(b->net));
    mrc__run_close(&R);
    return rc;
  }
  for (i = 0; i < rows; i++) {
    const double *row_in = in != NULL ? in + i * in_width : NULL;
    double *row_out = out != NULL ? out + i * out_width : NULL;
    status[i] = undo_rc == MRC_OK ? batch_run_row(b, &R, i, row_in, row_out, &fails, &undo_rc) : undo_rc;
  }
  mrc__run_close(&R);
  mrc__net_errbuf(b->net)[0] = '\0';
  if (failed != NULL) *failed = fails;
  return undo_rc;
}
