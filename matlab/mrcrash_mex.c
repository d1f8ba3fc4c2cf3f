/* mrcrash_mex.c -- the one MEX gateway between MATLAB/Octave and mrcrash, written against the MEX
 * API only (mex.h, mx* and mex* functions) so that the same source builds with MATLAB's `mex` and
 * Octave's `mkoctfile --mex`. It is called as mrcrash_mex(command, args...) by the .m functions
 * beside it, dispatches on the command through one table, converts MATLAB values to the C types of
 * include/mrcrash.h and back, and turns every failure into a MATLAB error: a library status as the
 * identifier mrcrash:<STATUS_NAME> with the handle's detailed message, bad input found here as
 * mrcrash:MRC_ERR_ARG (count, type, handle) or mrcrash:MRC_ERR_VALUE (NaN), naming the argument.
 * Library objects live in a table of handles owned by this file: MATLAB holds only uint64 ids,
 * which are never reused (not even after the MEX file is reloaded), so a closed or made-up id is
 * refused by name, never dereferenced. Every
 * object is created through a counting allocator (the `alloc_count` command reports it, for the
 * leak tests), and whatever is still live is freed when the MEX file is cleared (mexAtExit).
 * Node and element numbers are 1-based on the MATLAB side (library id + 1). */
#include "mex.h"
#include "mrcrash.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

/* ---- argument descriptions and errors ----------------------------------------------------------
 * The command being run and its argument names, so that any error can say which argument is at
 * fault in the words of the .m function's help. */
static const char *g_cmd = "mrcrash_mex";

static void fail_arg(int pos, const char *name, const char *what) {
  char buf[512];
  snprintf(buf, sizeof buf, "%s: argument %d (%s) %s", g_cmd, pos, name, what);
  mexErrMsgIdAndTxt("mrcrash:MRC_ERR_ARG", "%s", buf);
}

static void fail_value(const char *name, const char *what) {
  char buf[512];
  snprintf(buf, sizeof buf, "%s: %s %s", g_cmd, name, what);
  mexErrMsgIdAndTxt("mrcrash:MRC_ERR_VALUE", "%s", buf);
}

/* A library failure: identifier from the status name, text from the handle's message (or the
 * status text when the handle has none). */
static void fail_status(int rc, const char *errmsg) {
  const char *name = mrc_status_name(rc);
  char id[96], buf[1024];
  snprintf(id, sizeof id, "mrcrash:%s", name ? name : "MRC_ERR_UNKNOWN");
  snprintf(buf, sizeof buf, "%s: %s", g_cmd, (errmsg && errmsg[0]) ? errmsg : mrc_strerror(rc));
  mexErrMsgIdAndTxt(id, "%s", buf);
}

/* ---- counting allocator ------------------------------------------------------------------------ */
static long long g_live_blocks = 0, g_total_blocks = 0;

static void *count_alloc(void *ctx, size_t size) {
  void *p = malloc(size);
  (void)ctx;
  if (p != NULL) {
    g_live_blocks++;
    g_total_blocks++;
  }
  return p;
}

static void count_free(void *ctx, void *p) {
  (void)ctx;
  if (p != NULL) {
    g_live_blocks--;
    free(p);
  }
}

static const mrc_allocator g_alloc = {count_alloc, count_free, NULL};

/* ---- the handle table -------------------------------------------------------------------------- */
enum { KIND_MRA = 1, KIND_NET = 2 };

typedef struct controller {
  mxArray *fn;        /* persistent function handle, or NULL */
  int elem;           /* library element id */
} controller;

typedef struct entry {
  unsigned long long id; /* 0 = free slot */
  int kind;
  void *ptr;
  int busy;              /* a network inside its own run */
  controller *ctl;       /* networks: one slot per element (grown on demand) */
  int n_ctl;
} entry;

static entry *g_table = NULL;
static int g_cap = 0;
static unsigned long long g_next_id = 0; /* 0 until the first handle: then seeded */
static int g_registered = 0;

/* Ids are a per-load prefix (24 bits from the clock and an address) and a counter (40 bits), so
 * that a handle kept from before the MEX file was cleared and loaded again is refused rather than
 * taken for a new object with the same counter. */
static unsigned long long first_id(void) {
  int local = 0;
  unsigned long long seed = (unsigned long long)time(NULL) * 1000003ULL ^ (unsigned long long)clock() ^
                            (unsigned long long)(size_t)&local;
  seed ^= seed >> 29;
  seed *= 0xbf58476d1ce4e5b9ULL;
  seed ^= seed >> 32;
  return ((seed & 0xffffffULL) | 1ULL) << 40; /* never 0 */
}

static const char *kind_name(int kind) { return kind == KIND_MRA ? "MRA device" : "network"; }

static void entry_release(entry *e) {
  int i;
  for (i = 0; i < e->n_ctl; i++)
    if (e->ctl[i].fn != NULL)
      mxDestroyArray(e->ctl[i].fn);
  free(e->ctl);
  if (e->kind == KIND_MRA)
    mrc_mra_free((mrc_mra *)e->ptr);
  else if (e->kind == KIND_NET)
    mrc_net_free((mrc_net *)e->ptr);
  memset(e, 0, sizeof *e);
}

static void at_exit(void) {
  int i;
  for (i = 0; i < g_cap; i++)
    if (g_table[i].id != 0)
      entry_release(&g_table[i]);
  free(g_table);
  g_table = NULL;
  g_cap = 0;
}

static int live_handles(void) {
  int i, n = 0;
  for (i = 0; i < g_cap; i++)
    n += g_table[i].id != 0;
  return n;
}

/* Registers a new library object; on failure to grow the table the object is freed first. */
static mxArray *register_handle(int kind, void *ptr) {
  int i, slot = -1;
  mxArray *out;
  for (i = 0; i < g_cap && slot < 0; i++)
    if (g_table[i].id == 0)
      slot = i;
  if (slot < 0) {
    int cap = g_cap ? 2 * g_cap : 16;
    entry *t = (entry *)realloc(g_table, (size_t)cap * sizeof *t);
    if (t == NULL) {
      entry tmp;
      memset(&tmp, 0, sizeof tmp);
      tmp.kind = kind;
      tmp.ptr = ptr;
      entry_release(&tmp);
      fail_status(MRC_ERR_NOMEM, "out of memory for the handle table");
    }
    memset(t + g_cap, 0, (size_t)(cap - g_cap) * sizeof *t);
    slot = g_cap;
    g_table = t;
    g_cap = cap;
  }
  if (g_next_id == 0)
    g_next_id = first_id();
  g_table[slot].id = g_next_id++;
  g_table[slot].kind = kind;
  g_table[slot].ptr = ptr;
  out = mxCreateNumericMatrix(1, 1, mxUINT64_CLASS, mxREAL);
  *(unsigned long long *)mxGetData(out) = g_table[slot].id;
  return out;
}

/* The live entry an argument names, of the given kind; an error naming the argument otherwise.
 * A busy network is refused unless `allow_busy`. */
static entry *lookup(const mxArray *a, int pos, const char *name, int kind) {
  unsigned long long id;
  int i;
  if (!mxIsUint64(a) || mxGetNumberOfElements(a) != 1 || mxIsComplex(a))
    fail_arg(pos, name, "must be an mrcrash handle (a uint64 scalar returned by mrcrash)");
  id = *(const unsigned long long *)mxGetData(a);
  for (i = 0; i < g_cap; i++) {
    entry *e = &g_table[i];
    if (e->id != id || id == 0)
      continue;
    if (e->kind != kind) {
      char buf[128];
      snprintf(buf, sizeof buf, "is a %s handle, not a %s handle", kind_name(e->kind), kind_name(kind));
      fail_arg(pos, name, buf);
    }
    if (e->busy) {
      char buf[512];
      snprintf(buf, sizeof buf, "%s: argument %d (%s) is running (called from its own controller)", g_cmd,
               pos, name);
      mexErrMsgIdAndTxt("mrcrash:MRC_ERR_STATE", "%s", buf);
    }
    return e;
  }
  fail_arg(pos, name, "is not a live handle (already freed, or not made by mrcrash)");
  return NULL;
}

static mrc_mra *arg_mra(const mxArray *a, int pos, const char *name) {
  return (mrc_mra *)lookup(a, pos, name, KIND_MRA)->ptr;
}

/* ---- numbers, strings, vectors ----------------------------------------------------------------- */
static int is_real_numeric(const mxArray *a) {
  return (mxIsNumeric(a) || mxIsLogical(a)) && !mxIsComplex(a) && !mxIsSparse(a);
}

static double arg_double(const mxArray *a, int pos, const char *name) {
  double v;
  if (!is_real_numeric(a) || mxGetNumberOfElements(a) != 1)
    fail_arg(pos, name, "must be a real numeric scalar");
  v = mxGetScalar(a);
  if (isnan(v)) {
    char buf[128];
    snprintf(buf, sizeof buf, "(argument %d) is NaN", pos);
    fail_value(name, buf);
  }
  return v;
}

/* An integer in [lo, hi] (pos <= 0: a struct field, named by `name` alone). */
static int whole_number(double v, double lo, double hi) { return v == floor(v) && v >= lo && v <= hi; }

static int arg_int(const mxArray *a, int pos, const char *name, double lo, double hi) {
  double v = arg_double(a, pos, name);
  if (!whole_number(v, lo, hi)) {
    char buf[128];
    snprintf(buf, sizeof buf, "must be a whole number in [%g, %g]", lo, hi);
    fail_arg(pos, name, buf);
  }
  return (int)v;
}

/* A 1-based node or element number to the library's 0-based id. */
static int arg_id(const mxArray *a, int pos, const char *name) { return arg_int(a, pos, name, 1, 2147483647.0) - 1; }

/* A char vector into buf (truncation refused). */
static void arg_string(const mxArray *a, int pos, const char *name, char *buf, size_t n) {
  if (!mxIsChar(a) || (mxGetM(a) > 1 && mxGetN(a) > 1) || mxGetString(a, buf, (mwSize)n) != 0)
    fail_arg(pos, name, "must be a char vector (a short name)");
}

/* A real double vector of any orientation, every entry not NaN; *n its length. */
static const double *arg_vector(const mxArray *a, int pos, const char *name, size_t *n) {
  const double *p;
  size_t i;
  if (!mxIsDouble(a) || mxIsComplex(a) || mxIsSparse(a) || (mxGetM(a) > 1 && mxGetN(a) > 1))
    fail_arg(pos, name, "must be a real double vector");
  *n = mxGetNumberOfElements(a);
  p = mxGetPr(a);
  for (i = 0; i < *n; i++)
    if (isnan(p[i])) {
      char buf[128];
      snprintf(buf, sizeof buf, "(argument %d) has a NaN at entry %lu", pos, (unsigned long)(i + 1));
      fail_value(name, buf);
    }
  return p;
}

static mxArray *scalar(double v) { return mxCreateDoubleScalar(v); }

static mxArray *column(const double *v, size_t n) {
  mxArray *a = mxCreateDoubleMatrix((mwSize)n, 1, mxREAL);
  if (n > 0)
    memcpy(mxGetPr(a), v, n * sizeof *v);
  return a;
}

/* Index of `name` among n names from a lookup function, or -1. */
static int find_name(const char *name, const char *(*lookup_name)(int), int n) {
  int i;
  for (i = 0; i < n; i++) {
    const char *s = lookup_name(i);
    if (s != NULL && strcmp(s, name) == 0)
      return i;
  }
  return -1;
}

static int arg_param_key(const mxArray *a, int pos) {
  char buf[64];
  int key;
  arg_string(a, pos, "name", buf, sizeof buf);
  key = find_name(buf, mrc_mra_param_name, MRC_MRA_PARAM_COUNT);
  if (key < 0) {
    char msg[256];
    snprintf(msg, sizeof msg, "'%s' is not an MRA parameter (c0a, c0b, c1a, c1b, alpha_a, alpha_b, "
                              "k0, k1, x0, gamma, beta, a, n, eta)", buf);
    fail_arg(pos, "name", msg);
  }
  return key;
}

/* ---- commands: the MRA device ------------------------------------------------------------------ */
typedef void (*command_fn)(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]);

static void check_mra(int rc, const mrc_mra *m) {
  if (rc != MRC_OK)
    fail_status(rc, m ? mrc_mra_errmsg(m) : NULL);
}

static void cmd_mra_create(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_mra *m = NULL;
  (void)nlhs, (void)nrhs, (void)prhs;
  check_mra(mrc_mra_create(&m, &g_alloc), NULL);
  plhs[0] = register_handle(KIND_MRA, m);
}

static void cmd_mra_clone(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_mra *m = arg_mra(prhs[0], 1, "mra"), *c = NULL;
  (void)nlhs, (void)nrhs;
  check_mra(mrc_mra_clone(m, &c, &g_alloc), m);
  plhs[0] = register_handle(KIND_MRA, c);
}

static void cmd_free(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[], int kind, const char *name) {
  (void)nlhs, (void)plhs, (void)nrhs;
  entry_release(lookup(prhs[0], 1, name, kind));
}

static void cmd_mra_free(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  cmd_free(nlhs, plhs, nrhs, prhs, KIND_MRA, "mra");
}

static void cmd_mra_set(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_mra *m = arg_mra(prhs[0], 1, "mra");
  int key = arg_param_key(prhs[1], 2);
  (void)nlhs, (void)plhs, (void)nrhs;
  check_mra(mrc_mra_set(m, key, arg_double(prhs[2], 3, "value")), m);
}

static void cmd_mra_get(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_mra *m = arg_mra(prhs[0], 1, "mra");
  int key = arg_param_key(prhs[1], 2);
  double v = 0.0;
  (void)nlhs, (void)nrhs;
  check_mra(mrc_mra_get(m, key, &v), m);
  plhs[0] = scalar(v);
}

static void cmd_mra_param_names(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  int k;
  (void)nlhs, (void)nrhs, (void)prhs;
  plhs[0] = mxCreateCellMatrix(1, MRC_MRA_PARAM_COUNT);
  for (k = 0; k < MRC_MRA_PARAM_COUNT; k++)
    mxSetCell(plhs[0], (mwIndex)k, mxCreateString(mrc_mra_param_name(k)));
}

static void cmd_mra_set_voltage(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_mra *m = arg_mra(prhs[0], 1, "mra");
  (void)nlhs, (void)plhs, (void)nrhs;
  check_mra(mrc_mra_set_voltage(m, arg_double(prhs[1], 2, "volts")), m);
}

static void cmd_mra_get_voltage(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_mra *m = arg_mra(prhs[0], 1, "mra");
  double v = 0.0;
  (void)nlhs, (void)nrhs;
  check_mra(mrc_mra_get_voltage(m, &v), m);
  plhs[0] = scalar(v);
}

/* A (y, z, u) argument; an empty matrix means the device's own state (NULL). */
static const double *arg_state(const mxArray *a, int pos) {
  size_t n = 0;
  const double *s;
  if (mxIsEmpty(a))
    return NULL;
  s = arg_vector(a, pos, "state", &n);
  if (n != MRC_MRA_STATE_COUNT)
    fail_arg(pos, "state", "must hold 3 values [y z u]");
  return s;
}

static void cmd_mra_get_state(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_mra *m = arg_mra(prhs[0], 1, "mra");
  double s[MRC_MRA_STATE_COUNT];
  (void)nlhs, (void)nrhs;
  check_mra(mrc_mra_get_state(m, s), m);
  plhs[0] = column(s, MRC_MRA_STATE_COUNT);
}

static void cmd_mra_set_state(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_mra *m = arg_mra(prhs[0], 1, "mra");
  const double *s = arg_state(prhs[1], 2);
  (void)nlhs, (void)plhs, (void)nrhs;
  if (s == NULL)
    fail_arg(2, "state", "must hold 3 values [y z u]");
  check_mra(mrc_mra_set_state(m, s), m);
}

static void cmd_mra_reset(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_mra *m = arg_mra(prhs[0], 1, "mra");
  (void)nlhs, (void)plhs, (void)nrhs;
  check_mra(mrc_mra_reset(m), m);
}

/* force and derivs: (mra, d, ddot [, state]); d and ddot scalars. */
static void cmd_mra_force(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_mra *m = arg_mra(prhs[0], 1, "mra");
  double d = arg_double(prhs[1], 2, "d"), ddot = arg_double(prhs[2], 3, "ddot"), f = 0.0;
  const double *s = nrhs > 3 ? arg_state(prhs[3], 4) : NULL;
  (void)nlhs;
  check_mra(mrc_mra_force(m, s, d, ddot, &f), m);
  plhs[0] = scalar(f);
}

static void cmd_mra_derivs(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_mra *m = arg_mra(prhs[0], 1, "mra");
  double d = arg_double(prhs[1], 2, "d"), ddot = arg_double(prhs[2], 3, "ddot"), ds[MRC_MRA_STATE_COUNT];
  const double *s = nrhs > 3 ? arg_state(prhs[3], 4) : NULL;
  (void)nlhs;
  check_mra(mrc_mra_derivs(m, s, d, ddot, ds), m);
  plhs[0] = column(ds, MRC_MRA_STATE_COUNT);
}

static void cmd_mra_set_stroke(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_mra *m = arg_mra(prhs[0], 1, "mra");
  double d = arg_double(prhs[1], 2, "d"), ddot = arg_double(prhs[2], 3, "ddot");
  (void)nlhs, (void)plhs, (void)nrhs;
  check_mra(mrc_mra_set_stroke(m, d, ddot), m);
}

static void cmd_mra_set_interp(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_mra *m = arg_mra(prhs[0], 1, "mra");
  char buf[32];
  int interp = MRC_INTERP_HERMITE;
  (void)nlhs, (void)plhs, (void)nrhs;
  arg_string(prhs[1], 2, "interp", buf, sizeof buf);
  if (strcmp(buf, "hermite") == 0)
    interp = MRC_INTERP_HERMITE;
  else if (strcmp(buf, "linear") == 0)
    interp = MRC_INTERP_LINEAR;
  else
    fail_arg(2, "interp", "must be 'hermite' or 'linear'");
  check_mra(mrc_mra_set_interp(m, interp), m);
}

/* advance: (mra, dt, d, ddot) with d, ddot vectors of the stroke at the ends of successive host
 * steps of dt each; returns the force at each step's end. A failure part-way raises the error with
 * the step number; the steps before it stay taken. */
static void cmd_mra_advance(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_mra *m = arg_mra(prhs[0], 1, "mra");
  double dt = arg_double(prhs[1], 2, "dt");
  size_t n = 0, n2 = 0, i;
  const double *d = arg_vector(prhs[2], 3, "d", &n), *ddot = arg_vector(prhs[3], 4, "ddot", &n2);
  double *f;
  (void)nlhs, (void)nrhs;
  if (n2 != n)
    fail_arg(4, "ddot", "must have as many entries as d");
  plhs[0] = mxCreateDoubleMatrix((mwSize)n, 1, mxREAL);
  f = mxGetPr(plhs[0]);
  for (i = 0; i < n; i++) {
    int rc = mrc_mra_advance(m, dt, d[i], ddot[i], &f[i]);
    if (rc != MRC_OK) {
      char buf[640];
      snprintf(buf, sizeof buf, "step %lu: %s", (unsigned long)(i + 1), mrc_mra_errmsg(m));
      mxDestroyArray(plhs[0]);
      plhs[0] = NULL;
      fail_status(rc, buf);
    }
  }
}

/* info: a struct of the co-simulation state (time, stroke, rate, energy, voltage, state). */
static void cmd_mra_info(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  static const char *fields[] = {"time", "d", "ddot", "energy", "voltage", "state"};
  mrc_mra *m = arg_mra(prhs[0], 1, "mra");
  double t = 0.0, d = 0.0, ddot = 0.0, e = 0.0, v = 0.0, s[MRC_MRA_STATE_COUNT];
  (void)nlhs, (void)nrhs;
  check_mra(mrc_mra_time(m, &t), m);
  check_mra(mrc_mra_get_stroke(m, &d, &ddot), m);
  check_mra(mrc_mra_energy(m, &e), m);
  check_mra(mrc_mra_get_voltage(m, &v), m);
  check_mra(mrc_mra_get_state(m, s), m);
  plhs[0] = mxCreateStructMatrix(1, 1, 6, fields);
  mxSetField(plhs[0], 0, "time", scalar(t));
  mxSetField(plhs[0], 0, "d", scalar(d));
  mxSetField(plhs[0], 0, "ddot", scalar(ddot));
  mxSetField(plhs[0], 0, "energy", scalar(e));
  mxSetField(plhs[0], 0, "voltage", scalar(v));
  mxSetField(plhs[0], 0, "state", column(s, MRC_MRA_STATE_COUNT));
}

/* ---- commands: networks ------------------------------------------------------------------------ */
static entry *arg_net_entry(const mxArray *a, int pos) { return lookup(a, pos, "net", KIND_NET); }
static mrc_net *arg_net(const mxArray *a, int pos) { return (mrc_net *)arg_net_entry(a, pos)->ptr; }

/* A network's message names nodes and elements by the library's ids, which count from 0: say so,
 * since MATLAB numbers them from 1. */
static void fail_net(int rc, const char *msg) {
  char buf[1024];
  if (msg != NULL && (strstr(msg, "node ") != NULL || strstr(msg, "element ") != NULL)) {
    snprintf(buf, sizeof buf, "%s [library ids count from 0: MATLAB number = id + 1]", msg);
    msg = buf;
  }
  fail_status(rc, msg);
}

static void check_net(int rc, const mrc_net *net) {
  if (rc != MRC_OK)
    fail_net(rc, net ? mrc_net_errmsg(net) : NULL);
}

static void cmd_net_create(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_net *net = NULL;
  (void)nlhs, (void)nrhs, (void)prhs;
  check_net(mrc_net_create(&net, &g_alloc), NULL);
  plhs[0] = register_handle(KIND_NET, net);
}

static void cmd_net_free(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  cmd_free(nlhs, plhs, nrhs, prhs, KIND_NET, "net");
}

/* The 1-based number of a node or element just added. The id is read through its pointer, so
 * after the add call has set it (arguments are evaluated in no fixed order). */
static void added(mxArray *plhs[], int rc, const mrc_net *net, const int *id) {
  check_net(rc, net);
  plhs[0] = scalar((double)*id + 1.0);
}

static void cmd_net_add_fixed(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_net *net = arg_net(prhs[0], 1);
  double x = nrhs > 1 ? arg_double(prhs[1], 2, "x") : 0.0;
  int id = -1;
  (void)nlhs;
  added(plhs, mrc_net_add_fixed(net, x, &id), net, &id);
}

static void cmd_net_add_mass(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_net *net = arg_net(prhs[0], 1);
  double m = arg_double(prhs[1], 2, "m");
  double x0 = nrhs > 2 ? arg_double(prhs[2], 3, "x0") : 0.0, v0 = nrhs > 3 ? arg_double(prhs[3], 4, "v0") : 0.0;
  int id = -1;
  (void)nlhs;
  added(plhs, mrc_net_add_mass(net, m, x0, v0, &id), net, &id);
}

static void cmd_net_add_massless(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_net *net = arg_net(prhs[0], 1);
  double x0 = nrhs > 1 ? arg_double(prhs[1], 2, "x0") : 0.0;
  int id = -1;
  (void)nlhs;
  added(plhs, mrc_net_add_massless(net, x0, &id), net, &id);
}

static void cmd_net_add_spring(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_net *net = arg_net(prhs[0], 1);
  int a = arg_id(prhs[1], 2, "a"), b = arg_id(prhs[2], 3, "b"), id = -1;
  double k = arg_double(prhs[3], 4, "k"), d0 = nrhs > 4 ? arg_double(prhs[4], 5, "d0") : 0.0;
  (void)nlhs;
  added(plhs, mrc_net_add_spring(net, a, b, k, d0, &id), net, &id);
}

static void cmd_net_add_dashpot(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_net *net = arg_net(prhs[0], 1);
  int a = arg_id(prhs[1], 2, "a"), b = arg_id(prhs[2], 3, "b"), id = -1;
  double c = arg_double(prhs[3], 4, "c");
  (void)nlhs, (void)nrhs;
  added(plhs, mrc_net_add_dashpot(net, a, b, c, &id), net, &id);
}

static void cmd_net_add_mra(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_net *net = arg_net(prhs[0], 1);
  int a = arg_id(prhs[1], 2, "a"), b = arg_id(prhs[2], 3, "b"), id = -1;
  mrc_mra *dev = arg_mra(prhs[3], 4, "mra");
  int count = nrhs > 4 ? arg_int(prhs[4], 5, "count", 1, 2147483647.0) : 1;
  (void)nlhs;
  added(plhs, mrc_net_add_mra(net, a, b, dev, count, &id), net, &id);
}

static void cmd_net_finalize(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_net *net = arg_net(prhs[0], 1);
  (void)nlhs, (void)plhs, (void)nrhs;
  check_net(mrc_net_finalize(net), net);
}

static void cmd_net_set_initial(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_net *net = arg_net(prhs[0], 1);
  int node = arg_id(prhs[1], 2, "node");
  double x0 = arg_double(prhs[2], 3, "x0"), v0 = nrhs > 3 ? arg_double(prhs[3], 4, "v0") : 0.0;
  (void)nlhs, (void)plhs;
  check_net(mrc_net_set_initial(net, node, x0, v0), net);
}

static void cmd_net_set_mass(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_net *net = arg_net(prhs[0], 1);
  int node = arg_id(prhs[1], 2, "node");
  (void)nlhs, (void)plhs, (void)nrhs;
  check_net(mrc_net_set_mass(net, node, arg_double(prhs[2], 3, "m")), net);
}

static void cmd_net_set_coef(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_net *net = arg_net(prhs[0], 1);
  int elem = arg_id(prhs[1], 2, "elem");
  (void)nlhs, (void)plhs, (void)nrhs;
  check_net(mrc_net_set_coef(net, elem, arg_double(prhs[2], 3, "value")), net);
}

static void cmd_net_set_mra_param(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_net *net = arg_net(prhs[0], 1);
  int elem = arg_id(prhs[1], 2, "elem"), key = arg_param_key(prhs[2], 3);
  (void)nlhs, (void)plhs, (void)nrhs;
  check_net(mrc_net_set_mra_param(net, elem, key, arg_double(prhs[3], 4, "value")), net);
}

static void cmd_net_get_mra_param(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  mrc_net *net = arg_net(prhs[0], 1);
  int elem = arg_id(prhs[1], 2, "elem"), key = arg_param_key(prhs[2], 3);
  double v = 0.0;
  (void)nlhs, (void)nrhs;
  check_net(mrc_net_get_mra_param(net, elem, key, &v), net);
  plhs[0] = scalar(v);
}

/* info: node kinds, element kinds and ends, MRA counts and the flat state size (1-based ids). */
static void cmd_net_info(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  static const char *fields[] = {"node_kind", "element_kind", "element_nodes", "mra_count"};
  static const char *node_kinds[] = {"fixed", "mass", "massless"};
  static const char *elem_kinds[] = {"spring", "dashpot", "mra"};
  mrc_net *net = arg_net(prhs[0], 1);
  int nn = 0, ne = 0, i, kind = 0, a = 0, b = 0, count = 0;
  mxArray *nk, *ek, *en, *mc;
  (void)nlhs, (void)nrhs;
  check_net(mrc_net_node_count(net, &nn), net);
  check_net(mrc_net_element_count(net, &ne), net);
  nk = mxCreateCellMatrix(1, (mwSize)nn);
  ek = mxCreateCellMatrix(1, (mwSize)ne);
  en = mxCreateDoubleMatrix((mwSize)ne, 2, mxREAL);
  mc = mxCreateDoubleMatrix(1, (mwSize)ne, mxREAL);
  for (i = 0; i < nn; i++) {
    (void)mrc_net_node_kind(net, i, &kind);
    mxSetCell(nk, (mwIndex)i, mxCreateString(node_kinds[kind % 3]));
  }
  for (i = 0; i < ne; i++) {
    (void)mrc_net_element_kind(net, i, &kind);
    (void)mrc_net_element_nodes(net, i, &a, &b);
    mxSetCell(ek, (mwIndex)i, mxCreateString(elem_kinds[kind % 3]));
    mxGetPr(en)[i] = a + 1;
    mxGetPr(en)[(size_t)ne + (size_t)i] = b + 1;
    count = 0;
    if (kind == MRC_ELEMENT_MRA)
      (void)mrc_net_mra_count(net, i, &count);
    mxGetPr(mc)[i] = count;
  }
  plhs[0] = mxCreateStructMatrix(1, 1, 4, fields);
  mxSetField(plhs[0], 0, "node_kind", nk);
  mxSetField(plhs[0], 0, "element_kind", ek);
  mxSetField(plhs[0], 0, "element_nodes", en);
  mxSetField(plhs[0], 0, "mra_count", mc);
}

/* ---- voltages and controllers ------------------------------------------------------------------ */
static void cmd_net_set_voltage(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]);

/* The controller slot of an element, grown on demand (the table lives in malloc'd memory). */
static controller *controller_slot(entry *e, int elem) {
  if (elem >= e->n_ctl) {
    int n = elem + 1, i;
    controller *c = (controller *)realloc(e->ctl, (size_t)n * sizeof *c);
    if (c == NULL)
      fail_status(MRC_ERR_NOMEM, "out of memory for the controller table");
    for (i = e->n_ctl; i < n; i++) {
      c[i].fn = NULL;
      c[i].elem = i;
    }
    e->ctl = c;
    e->n_ctl = n;
  }
  return &e->ctl[elem];
}

static void drop_controller(entry *e, int elem) {
  if (elem < e->n_ctl && e->ctl[elem].fn != NULL) {
    mxDestroyArray(e->ctl[elem].fn);
    e->ctl[elem].fn = NULL;
  }
}

/* What a controller callback needs during one run, copied out of the table (which may move if
 * the controller creates handles); the function handle cannot go away meanwhile, because the
 * network is busy and the MEX file locked. */
typedef struct call_ctx {
  mxArray *fn;
  int elem;
  char *error; /* the run's first controller failure (one buffer per run) */
  size_t error_size;
} call_ctx;

/* The library's controller callback: volts = fn(t, x, v) with x and v column vectors over the
 * nodes (1-based), called through mrc_controller_call.m, which catches a MATLAB error and returns
 * its text (MATLAB and Octave report trapped errors differently; try/catch is the same in both).
 * An error, or a result that is not one real number, aborts the run (-1) and the reason becomes
 * part of the run's error. */
static int matlab_controller(double t, size_t n_nodes, const double *x, const double *v, double *volts,
                             void *user) {
  call_ctx *cc = (call_ctx *)user;
  mxArray *in[4], *out[2] = {NULL, NULL}, *ex;
  char text[600] = "";
  int rc = 0;
  in[0] = cc->fn;
  in[1] = scalar(t);
  in[2] = column(x, n_nodes);
  in[3] = column(v, n_nodes);
  ex = mexCallMATLABWithTrap(2, out, 4, in, "mrc_controller_call");
  if (ex != NULL) {
    snprintf(text, sizeof text, "the call failed (is mrc_controller_call.m on the path?)");
    mxDestroyArray(ex);
    out[0] = out[1] = NULL;
  } else if (out[1] != NULL && mxIsChar(out[1]) && !mxIsEmpty(out[1])) {
    (void)mxGetString(out[1], text, sizeof text);
  } else if (out[0] == NULL || !is_real_numeric(out[0]) || mxGetNumberOfElements(out[0]) != 1) {
    snprintf(text, sizeof text, "it must return one real number (volts)");
  } else {
    *volts = mxGetScalar(out[0]);
  }
  if (text[0] != '\0') {
    if (cc->error[0] == '\0')
      snprintf(cc->error, cc->error_size, "the MATLAB controller at t = %.9g s: %s", t, text);
    rc = -1;
  }
  if (out[0] != NULL)
    mxDestroyArray(out[0]);
  if (out[1] != NULL)
    mxDestroyArray(out[1]);
  mxDestroyArray(in[1]);
  mxDestroyArray(in[2]);
  mxDestroyArray(in[3]);
  return rc;
}

/* set_voltage: (net, elem, v) where v is a constant (V), a schedule of two columns [t v] (or, when
 * it is not 2 x 2, two rows [t; v]), or a function handle volts = f(t, x, v). */
static void set_schedule(mrc_net *net, int elem, const mxArray *a) {
  size_t m = mxGetM(a), n = mxGetN(a), k, len;
  const double *p;
  double *t, *v;
  if (!mxIsDouble(a) || mxIsComplex(a) || mxIsSparse(a) || (m != 2 && n != 2))
    fail_arg(3, "volts", "must be a number, a schedule [t(:) v(:)] of two columns, or a function handle");
  p = mxGetPr(a);
  for (k = 0; k < m * n; k++)
    if (isnan(p[k]))
      fail_value("volts", "(argument 3, schedule) has a NaN");
  len = n == 2 ? m : n; /* two columns [t v] (also when 2 x 2), else two rows [t; v] */
  t = (double *)mxMalloc(len * sizeof *t);
  v = (double *)mxMalloc(len * sizeof *v);
  for (k = 0; k < len; k++) {
    t[k] = n == 2 ? p[k] : p[2 * k];
    v[k] = n == 2 ? p[m + k] : p[2 * k + 1];
  }
  {
    int rc = mrc_net_set_voltage_schedule(net, elem, t, v, len);
    mxFree(t);
    mxFree(v);
    check_net(rc, net);
  }
}

static void cmd_net_set_voltage(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  entry *e = arg_net_entry(prhs[0], 1);
  mrc_net *net = (mrc_net *)e->ptr;
  int elem = arg_id(prhs[1], 2, "elem");
  const mxArray *a = prhs[2];
  (void)nlhs, (void)plhs, (void)nrhs;
  if (mxIsClass(a, "function_handle")) {
    controller *c;
    mxArray *fn;
    /* the user pointer is bound at run time (bind_controllers); the library checks elem first */
    check_net(mrc_net_set_voltage_controller(net, elem, matlab_controller, NULL), net);
    c = controller_slot(e, elem);
    fn = mxDuplicateArray(a);
    mexMakeArrayPersistent(fn);
    drop_controller(e, elem);
    c->fn = fn;
    return;
  }
  if (is_real_numeric(a) && mxGetNumberOfElements(a) == 1) {
    check_net(mrc_net_set_voltage(net, elem, arg_double(a, 3, "volts")), net);
  } else {
    set_schedule(net, elem, a);
  }
  drop_controller(e, elem);
}

/* ---- the paper's models ------------------------------------------------------------------------ */
static int arg_model(const mxArray *a, int pos) {
  char buf[64];
  int model;
  arg_string(a, pos, "model", buf, sizeof buf);
  model = find_name(buf, mrc_model_name, MRC_MODEL_COUNT);
  if (model < 0) {
    char id[64], msg[256];
    snprintf(id, sizeof id, "mrcrash:%s", mrc_status_name(MRC_ERR_MODEL));
    snprintf(msg, sizeof msg, "%s: argument %d (model): '%s' is not a model (1dof_base ... 2dof_extended_m2)",
             g_cmd, pos, buf);
    mexErrMsgIdAndTxt(id, "%s", msg);
  }
  return model;
}

/* One field of an options struct: a real scalar, not NaN, named in errors as opts.<name>. */
static double option_double(const mxArray *f, const char *opts, const char *name) {
  char label[96];
  double v;
  snprintf(label, sizeof label, "%s.%s", opts, name);
  if (!is_real_numeric(f) || mxGetNumberOfElements(f) != 1) {
    char buf[256];
    snprintf(buf, sizeof buf, "%s: option %s must be a real numeric scalar", g_cmd, label);
    mexErrMsgIdAndTxt("mrcrash:MRC_ERR_ARG", "%s", buf);
  }
  v = mxGetScalar(f);
  if (isnan(v))
    fail_value(label, "is NaN");
  return v;
}

static void unknown_option(const char *opts, const char *name, const char *known) {
  char buf[640];
  snprintf(buf, sizeof buf, "%s: %s.%s is not an option (known: %s)", g_cmd, opts, name, known);
  mexErrMsgIdAndTxt("mrcrash:MRC_ERR_ARG", "%s", buf);
}

static void check_options_struct(const mxArray *a, int pos, const char *name) {
  if (!mxIsStruct(a) || mxGetNumberOfElements(a) != 1)
    fail_arg(pos, name, "must be a scalar struct of options");
}

#define MODEL_DOUBLE_FIELDS(X) \
  X(speed) X(voltage) X(u0) X(x0) X(m) X(k2) X(c2) X(m1) X(m2) X(k3) X(c3) X(k4) X(c4)

static int model_option(mrc_model_options *o, const char *name, const mxArray *f) {
#define MODEL_FIELD_(field)                                                                        \
  if (strcmp(name, #field) == 0) {                                                                 \
    o->field = option_double(f, "opts", name);                                                     \
    return 1;                                                                                      \
  }
  MODEL_DOUBLE_FIELDS(MODEL_FIELD_)
#undef MODEL_FIELD_
  if (strcmp(name, "mra_count") == 0) {
    double v = option_double(f, "opts", name);
    if (!whole_number(v, 1, 2147483647.0))
      fail_value("opts.mra_count", "must be a whole number >= 1");
    o->mra_count = (int)v;
    return 1;
  }
  if (strcmp(name, "mra") == 0) {
    o->mra = (const mrc_mra *)lookup(f, 2, "opts.mra", KIND_MRA)->ptr;
    return 1;
  }
  return 0;
}

static void read_model_options(const mxArray *a, mrc_model_options *o) {
  int i, n;
  (void)mrc_model_options_init(o, sizeof *o);
  if (a == NULL || (mxIsEmpty(a) && !mxIsStruct(a)))
    return;
  check_options_struct(a, 2, "opts");
  n = mxGetNumberOfFields(a);
  for (i = 0; i < n; i++) {
    const char *name = mxGetFieldNameByNumber(a, i);
    if (!model_option(o, name, mxGetFieldByNumber(a, 0, i)))
      unknown_option("opts", name, "speed, voltage, mra_count, u0, x0, mra, m, k2, c2, m1, m2, k3, c3, k4, c4");
  }
}

static void cmd_model_build(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  int model = arg_model(prhs[0], 1);
  mrc_model_options o;
  mrc_net *net = NULL;
  (void)nlhs;
  read_model_options(nrhs > 1 ? prhs[1] : NULL, &o);
  check_net(mrc_model_build(model, &o, &g_alloc, &net), NULL);
  plhs[0] = register_handle(KIND_NET, net);
}

static const char *role_names[] = {"occupant", "front", "barrier", "mra", "series"};

static void cmd_model_role(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  int model = arg_model(prhs[0], 1), role = -1, id = -1, i;
  char buf[32];
  (void)nlhs, (void)nrhs;
  arg_string(prhs[1], 2, "role", buf, sizeof buf);
  for (i = 0; i < 5; i++)
    if (strcmp(buf, role_names[i]) == 0)
      role = i;
  if (role < 0)
    fail_arg(2, "role", "must be 'occupant', 'front', 'barrier', 'mra' or 'series'");
  check_net(mrc_model_role_id(model, role, &id), NULL);
  plhs[0] = scalar((double)id + 1.0);
}

static void cmd_model_names(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  int k;
  (void)nlhs, (void)nrhs, (void)prhs;
  plhs[0] = mxCreateCellMatrix(1, MRC_MODEL_COUNT);
  for (k = 0; k < MRC_MODEL_COUNT; k++)
    mxSetCell(plhs[0], (mwIndex)k, mxCreateString(mrc_model_name(k)));
}

/* ---- crash runs -------------------------------------------------------------------------------- */
static const char *peak_names[MRC_PEAK_COUNT] = {"node_max_x",      "node_max_abs_a",  "node_max_abs_v",
                                                 "elem_max_abs_f",  "elem_max_abs_d",  "elem_max_energy",
                                                 "elem_max_fd"};
static const char *peak_name(int p) { return (p >= 0 && p < MRC_PEAK_COUNT) ? peak_names[p] : NULL; }

static int option_method(const mxArray *f) {
  static const char *names[] = {"rk4", "rk45", "rk45_hyst", "rodas"};
  char buf[32];
  int i;
  if (!mxIsChar(f) || mxGetString(f, buf, sizeof buf) != 0)
    fail_value("opts.method", "must be 'rk4', 'rk45', 'rk45_hyst' or 'rodas'");
  for (i = 0; i < 4; i++)
    if (strcmp(buf, names[i]) == 0)
      return i + 1; /* MRC_METHOD_RK4 = 1 ... MRC_METHOD_RODAS = 4 */
  fail_value("opts.method", "must be 'rk4', 'rk45', 'rk45_hyst' or 'rodas'");
  return 0;
}

static int64_t option_peaks(const mxArray *f) {
  int64_t mask = 0;
  size_t i, n;
  if (!mxIsCell(f))
    fail_value("opts.peaks", "must be a cell array of peak names (e.g. {'node_max_x'})");
  n = mxGetNumberOfElements(f);
  for (i = 0; i < n; i++) {
    const mxArray *c = mxGetCell(f, (mwIndex)i);
    char buf[32];
    int p = -1;
    if (c == NULL || !mxIsChar(c) || mxGetString(c, buf, sizeof buf) != 0 ||
        (p = find_name(buf, peak_name, MRC_PEAK_COUNT)) < 0)
      fail_value("opts.peaks", "holds something that is not a peak name (node_max_x, node_max_abs_a, "
                               "node_max_abs_v, elem_max_abs_f, elem_max_abs_d, elem_max_energy, elem_max_fd)");
    mask |= (int64_t)1 << p;
  }
  return mask;
}

static int sim_option(mrc_sim_options *o, const char *name, const mxArray *f) {
  if (strcmp(name, "t_end") == 0)
    o->t_end = option_double(f, "opts", name);
  else if (strcmp(name, "sample_dt") == 0)
    o->sample_dt = option_double(f, "opts", name);
  else if (strcmp(name, "method") == 0)
    o->ode.method = option_method(f);
  else if (strcmp(name, "rtol") == 0)
    o->ode.rtol = option_double(f, "opts", name);
  else if (strcmp(name, "atol") == 0)
    o->ode.atol = option_double(f, "opts", name);
  else if (strcmp(name, "h") == 0)
    o->ode.h = option_double(f, "opts", name);
  else if (strcmp(name, "hmin") == 0)
    o->ode.hmin = option_double(f, "opts", name);
  else if (strcmp(name, "hmax") == 0)
    o->ode.hmax = option_double(f, "opts", name);
  else if (strcmp(name, "max_steps") == 0) {
    double v = option_double(f, "opts", name);
    if (!whole_number(v, 1, 9.2e18))
      fail_value("opts.max_steps", "must be a whole number >= 1");
    o->ode.max_steps = (int64_t)v;
  } else if (strcmp(name, "peaks") == 0)
    o->peaks = option_peaks(f);
  else
    return 0;
  return 1;
}

static void read_sim_options(const mxArray *a, mrc_sim_options *o) {
  int i, n;
  (void)mrc_sim_options_init(o, sizeof *o);
  if (a == NULL || (mxIsEmpty(a) && !mxIsStruct(a)))
    return;
  check_options_struct(a, 2, "opts");
  n = mxGetNumberOfFields(a);
  for (i = 0; i < n; i++) {
    const char *name = mxGetFieldNameByNumber(a, i);
    if (!sim_option(o, name, mxGetFieldByNumber(a, 0, i)))
      unknown_option("opts", name, "t_end, sample_dt, method, rtol, atol, h, hmin, hmax, max_steps, peaks");
  }
}

/* A samples x items matrix of one series; NaN columns where the series does not apply. */
static mxArray *series_matrix(const mrc_result *r, int series, int items, size_t ns) {
  mxArray *a = mxCreateDoubleMatrix((mwSize)ns, (mwSize)items, mxREAL);
  double *p = mxGetPr(a);
  int i;
  size_t k;
  for (i = 0; i < items; i++)
    if (ns > 0 && mrc_result_series(r, series, i, p + (size_t)i * ns, ns) != MRC_OK)
      for (k = 0; k < ns; k++)
        p[(size_t)i * ns + k] = NAN;
  return a;
}

/* peaks.<name> = struct('value', 1 x items, 'time', 1 x items), NaN where not located. */
static mxArray *peaks_struct(const mrc_result *r, int nn, int ne) {
  static const char *vt[] = {"value", "time"};
  mxArray *s = mxCreateStructMatrix(1, 1, MRC_PEAK_COUNT, peak_names);
  int p, i;
  for (p = 0; p < MRC_PEAK_COUNT; p++) {
    const int items = p <= MRC_PEAK_NODE_MAX_ABS_V ? nn : ne;
    mxArray *pk = mxCreateStructMatrix(1, 1, 2, vt);
    mxArray *val = mxCreateDoubleMatrix(1, (mwSize)items, mxREAL), *tim = mxCreateDoubleMatrix(1, (mwSize)items, mxREAL);
    for (i = 0; i < items; i++)
      if (mrc_result_peak(r, p, i, &mxGetPr(val)[i], &mxGetPr(tim)[i]) != MRC_OK)
        mxGetPr(val)[i] = mxGetPr(tim)[i] = NAN;
    mxSetField(pk, 0, "value", val);
    mxSetField(pk, 0, "time", tim);
    mxSetField(s, 0, peak_names[p], pk);
  }
  return s;
}

static mxArray *stats_struct(const mrc_result *r) {
  static const char *names[MRC_STAT_COUNT] = {"steps", "accepted", "rejected", "rhs_calls", "jacobians", "lu",
                                              "method_switches"};
  mxArray *s = mxCreateStructMatrix(1, 1, MRC_STAT_COUNT, names);
  int k;
  for (k = 0; k < MRC_STAT_COUNT; k++) {
    int64_t v = 0;
    (void)mrc_result_stat(r, k, &v);
    mxSetField(s, 0, names[k], scalar((double)v));
  }
  return s;
}

/* The whole result as one MATLAB struct (series as samples x nodes/elements matrices). */
static mxArray *result_struct(const mrc_result *r) {
  static const char *fields[] = {"t",      "x",     "v",     "a",     "d",     "ddot",        "force", "energy",
                                 "mra_y",  "mra_z", "mra_u", "mra_voltage", "peaks", "stats", "final_state"};
  static const int series[] = {MRC_SERIES_NODE_X,    MRC_SERIES_NODE_V,    MRC_SERIES_NODE_A,
                               MRC_SERIES_ELEM_D,    MRC_SERIES_ELEM_DDOT, MRC_SERIES_ELEM_FORCE,
                               MRC_SERIES_ELEM_ENERGY, MRC_SERIES_MRA_Y,   MRC_SERIES_MRA_Z,
                               MRC_SERIES_MRA_U,     MRC_SERIES_MRA_VOLTAGE};
  mxArray *s = mxCreateStructMatrix(1, 1, 15, fields), *y;
  size_t ns = 0, n = 0;
  int nn = 0, ne = 0, k;
  (void)mrc_result_sample_count(r, &ns);
  (void)mrc_result_node_count(r, &nn);
  (void)mrc_result_element_count(r, &ne);
  (void)mrc_result_state_size(r, &n);
  mxSetField(s, 0, "t", series_matrix(r, MRC_SERIES_TIME, 1, ns));
  for (k = 0; k < 11; k++)
    mxSetField(s, 0, fields[k + 1], series_matrix(r, series[k], k < 3 ? nn : ne, ns));
  mxSetField(s, 0, "peaks", peaks_struct(r, nn, ne));
  mxSetField(s, 0, "stats", stats_struct(r));
  y = mxCreateDoubleMatrix((mwSize)n, 1, mxREAL);
  (void)mrc_result_final_state(r, mxGetPr(y), n);
  mxSetField(s, 0, "final_state", y);
  return s;
}

/* Binds each controller of the network to its call context for the length of one run. */
static void bind_controllers(entry *e, call_ctx *ctx, char *error, size_t error_size) {
  int i;
  error[0] = '\0';
  for (i = 0; i < e->n_ctl; i++) {
    ctx[i].fn = e->ctl[i].fn;
    ctx[i].elem = i;
    ctx[i].error = error;
    ctx[i].error_size = error_size;
    if (e->ctl[i].fn != NULL)
      (void)mrc_net_set_voltage_controller((mrc_net *)e->ptr, i, matlab_controller, &ctx[i]);
  }
}

/* run: (net [, opts]). The network is busy during the run: a controller that calls mrcrash on it
 * (even to free it) gets an error, which then ends the run. The MEX file is locked meanwhile. */
static void cmd_sim_run(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  entry *e = arg_net_entry(prhs[0], 1);
  mrc_net *net = (mrc_net *)e->ptr;
  unsigned long long id = e->id;
  mrc_sim_options o;
  mrc_result *res = NULL;
  call_ctx *ctx = NULL;
  char cb_error[768];
  int rc, i;
  (void)nlhs;
  read_sim_options(nrhs > 1 ? prhs[1] : NULL, &o);
  if (e->n_ctl > 0)
    ctx = (call_ctx *)mxMalloc((size_t)e->n_ctl * sizeof *ctx);
  bind_controllers(e, ctx, cb_error, sizeof cb_error);
  e->busy = 1;
  mexLock();
  rc = mrc_sim_run(net, &o, &res);
  mexUnlock();
  g_cmd = "mrc_sim_run"; /* a controller's own calls renamed the command */
  /* the table may have moved while MATLAB code ran: find the entry again by its id */
  for (i = 0; i < g_cap; i++)
    if (g_table[i].id == id)
      e = &g_table[i];
  e->busy = 0;
  if (rc != MRC_OK) {
    char buf[1024];
    mrc_result_free(res);
    if (ctx != NULL)
      mxFree(ctx);
    snprintf(buf, sizeof buf, "%s%s%s", mrc_net_errmsg(net), cb_error[0] ? "; " : "", cb_error);
    fail_net(rc, buf);
  }
  if (ctx != NULL)
    mxFree(ctx);
  plhs[0] = result_struct(res);
  mrc_result_free(res);
}

/* ---- library-wide -------------------------------------------------------------------------------- */
static void cmd_version(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  (void)nlhs, (void)nrhs, (void)prhs;
  plhs[0] = mxCreateString(mrc_version_string());
}

/* alloc_count: [live blocks, blocks ever allocated, live handles], for the leak tests. */
static void cmd_alloc_count(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  double *p;
  (void)nlhs, (void)nrhs, (void)prhs;
  plhs[0] = mxCreateDoubleMatrix(1, 3, mxREAL);
  p = mxGetPr(plhs[0]);
  p[0] = (double)g_live_blocks;
  p[1] = (double)g_total_blocks;
  p[2] = (double)live_handles();
}

/* ---- dispatch ---------------------------------------------------------------------------------- */
typedef struct command {
  const char *name;   /* also the .m function's name after "mrc_" */
  command_fn fn;
  int min_in, max_in; /* arguments after the command string */
  int outputs;        /* values returned (0 or 1) */
  const char *usage;
} command;

static const command commands[] = {
    {"version", cmd_version, 0, 0, 1, "()"},
    {"alloc_count", cmd_alloc_count, 0, 0, 1, "()"},
    {"mra_create", cmd_mra_create, 0, 0, 1, "()"},
    {"mra_clone", cmd_mra_clone, 1, 1, 1, "(mra)"},
    {"mra_free", cmd_mra_free, 1, 1, 0, "(mra)"},
    {"mra_set", cmd_mra_set, 3, 3, 0, "(mra, name, value)"},
    {"mra_get", cmd_mra_get, 2, 2, 1, "(mra, name)"},
    {"mra_param_names", cmd_mra_param_names, 0, 0, 1, "()"},
    {"mra_set_voltage", cmd_mra_set_voltage, 2, 2, 0, "(mra, volts)"},
    {"mra_get_voltage", cmd_mra_get_voltage, 1, 1, 1, "(mra)"},
    {"mra_get_state", cmd_mra_get_state, 1, 1, 1, "(mra)"},
    {"mra_set_state", cmd_mra_set_state, 2, 2, 0, "(mra, state)"},
    {"mra_reset", cmd_mra_reset, 1, 1, 0, "(mra)"},
    {"mra_force", cmd_mra_force, 3, 4, 1, "(mra, d, ddot [, state])"},
    {"mra_derivs", cmd_mra_derivs, 3, 4, 1, "(mra, d, ddot [, state])"},
    {"mra_set_stroke", cmd_mra_set_stroke, 3, 3, 0, "(mra, d, ddot)"},
    {"mra_set_interp", cmd_mra_set_interp, 2, 2, 0, "(mra, interp)"},
    {"mra_advance", cmd_mra_advance, 4, 4, 1, "(mra, dt, d, ddot)"},
    {"mra_info", cmd_mra_info, 1, 1, 1, "(mra)"},
    {"net_create", cmd_net_create, 0, 0, 1, "()"},
    {"net_free", cmd_net_free, 1, 1, 0, "(net)"},
    {"net_add_fixed", cmd_net_add_fixed, 1, 2, 1, "(net [, x])"},
    {"net_add_mass", cmd_net_add_mass, 2, 4, 1, "(net, m [, x0, v0])"},
    {"net_add_massless", cmd_net_add_massless, 1, 2, 1, "(net [, x0])"},
    {"net_add_spring", cmd_net_add_spring, 4, 5, 1, "(net, a, b, k [, d0])"},
    {"net_add_dashpot", cmd_net_add_dashpot, 4, 4, 1, "(net, a, b, c)"},
    {"net_add_mra", cmd_net_add_mra, 4, 5, 1, "(net, a, b, mra [, count])"},
    {"net_finalize", cmd_net_finalize, 1, 1, 0, "(net)"},
    {"net_set_initial", cmd_net_set_initial, 3, 4, 0, "(net, node, x0 [, v0])"},
    {"net_set_mass", cmd_net_set_mass, 3, 3, 0, "(net, node, m)"},
    {"net_set_coef", cmd_net_set_coef, 3, 3, 0, "(net, elem, value)"},
    {"net_set_mra_param", cmd_net_set_mra_param, 4, 4, 0, "(net, elem, name, value)"},
    {"net_get_mra_param", cmd_net_get_mra_param, 3, 3, 1, "(net, elem, name)"},
    {"net_set_voltage", cmd_net_set_voltage, 3, 3, 0, "(net, elem, volts | [t v] | @(t, x, v) ...)"},
    {"net_info", cmd_net_info, 1, 1, 1, "(net)"},
    {"model_build", cmd_model_build, 1, 2, 1, "(model [, opts])"},
    {"model_role", cmd_model_role, 2, 2, 1, "(model, role)"},
    {"model_names", cmd_model_names, 0, 0, 1, "()"},
    {"sim_run", cmd_sim_run, 1, 2, 1, "(net [, opts])"},
};

void mexFunction(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
  char name[64];
  static char label[80];
  size_t i;
  if (!g_registered) {
    mexAtExit(at_exit);
    g_registered = 1;
  }
  g_cmd = "mrcrash_mex";
  if (nrhs < 1 || !mxIsChar(prhs[0]) || mxGetString(prhs[0], name, sizeof name) != 0)
    mexErrMsgIdAndTxt("mrcrash:MRC_ERR_ARG", "mrcrash_mex: the first argument must be a command name");
  for (i = 0; i < sizeof commands / sizeof commands[0]; i++) {
    const command *c = &commands[i];
    if (strcmp(c->name, name) != 0)
      continue;
    snprintf(label, sizeof label, "mrc_%s", c->name);
    g_cmd = label;
    if (nrhs - 1 < c->min_in || nrhs - 1 > c->max_in)
      mexErrMsgIdAndTxt("mrcrash:MRC_ERR_ARG", "%s: expected %s, got %d argument%s", label, c->usage, nrhs - 1,
                        nrhs - 1 == 1 ? "" : "s");
    if (nlhs > c->outputs && !(nlhs == 1 && c->outputs == 0))
      mexErrMsgIdAndTxt("mrcrash:MRC_ERR_ARG", "%s: returns %d value%s, %d requested", label, c->outputs,
                        c->outputs == 1 ? "" : "s", nlhs);
    c->fn(nlhs, plhs, nrhs - 1, prhs + 1);
    return;
  }
  mexErrMsgIdAndTxt("mrcrash:MRC_ERR_ARG", "mrcrash_mex: unknown command '%s'", name);
}
