/* test_models.c -- the paper's eight models: options and their validation, the topologies of the
 * paper's Tables 3 and 6 node by node and element by element, the base models against their
 * closed form and the paper's published peaks (which pins g = 9.81 m/s^2 and v0 = km/h / 3.6),
 * every MRA model against an independent integration (the equations of motion derived by hand from
 * the topology, integrated by a fixed-step RK4 written here), the physical trends the paper
 * reports, and the work-energy balance of every model. Unoptimised builds (no NDEBUG: Debug,
 * sanitizers) run fewer and shorter crashes with the same tolerances. */
#include "mrc_test.h"

#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#ifdef NDEBUG
#define FULL_RUNS 1
#else
#define FULL_RUNS 0
#endif

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
/* The size of the first version of mrc_model_options (it ends with c4). */
#define V1_SIZE (offsetof(mrc_model_options, c4) + sizeof(double))
#define KMH(v) ((v) / 3.6)
#define G 9.81

static const double speeds_kmh[4] = {35.0, 45.0, 65.0, 85.0};

static mrc_model_options defaults(void) {
  mrc_model_options o;
  assert_ok(mrc_model_options_init(&o, sizeof o));
  return o;
}

static mrc_net *build(int model, const mrc_model_options *o) {
  mrc_net *net = NULL;
  assert_ok(mrc_model_build(model, o, NULL, &net));
  assert_non_null(net);
  return net;
}

static mrc_result *run(mrc_net *net, double t_end, double rtol, double sample_dt) {
  mrc_sim_options so;
  mrc_result *r = NULL;
  int rc;
  assert_ok(mrc_sim_options_init(&so, sizeof so));
  so.ode.method = MRC_METHOD_RK45;
  so.ode.rtol = rtol;
  so.ode.atol = rtol * 1e-3;
  so.t_end = t_end;
  so.sample_dt = sample_dt;
  rc = mrc_sim_run(net, &so, &r);
  if (rc != MRC_OK)
    print_error("mrc_sim_run: %s\n", mrc_net_errmsg(net));
  assert_int_equal(rc, MRC_OK);
  return r;
}

static double peak_value(const mrc_result *r, int which, int item) {
  double v = NAN;
  assert_ok(mrc_result_peak(r, which, item, &v, NULL));
  return v;
}

static int role(int model, int which) {
  int id = -1;
  assert_ok(mrc_model_role_id(model, which, &id));
  return id;
}

/* Peaks of a crash in the consistent setting (the defaults: u(0) = 0, x0 = 0.143 m, two MRAs). */
typedef struct crash_peaks {
  double occ_x, occ_a, mra_energy, mra_stroke;
} crash_peaks;

static crash_peaks crash(int model, double kmh, double volts, double t_end) {
  mrc_model_options o = defaults();
  crash_peaks p = {0, 0, 0, 0};
  mrc_net *net;
  mrc_result *r;
  int mra = -1;
  o.speed = KMH(kmh);
  o.voltage = volts;
  net = build(model, &o);
  r = run(net, t_end, 1e-8, 0.0);
  p.occ_x = peak_value(r, MRC_PEAK_NODE_MAX_X, role(model, MRC_ROLE_OCCUPANT));
  p.occ_a = peak_value(r, MRC_PEAK_NODE_MAX_ABS_A, role(model, MRC_ROLE_OCCUPANT));
  if (mrc_model_role_id(model, MRC_ROLE_MRA, &mra) == MRC_OK) {
    p.mra_energy = peak_value(r, MRC_PEAK_ELEM_MAX_ENERGY, mra);
    p.mra_stroke = peak_value(r, MRC_PEAK_ELEM_MAX_ABS_D, mra);
  }
  mrc_result_free(r);
  mrc_net_free(net);
  return p;
}

/* ---- options, names, validation ------------------------------------------------------------ */
static void test_options_defaults(void **state) {
  mrc_model_options o;
  (void)state;
  assert_status(mrc_model_options_init(NULL, sizeof o), MRC_ERR_NULL);
  assert_status(mrc_model_options_init(&o, V1_SIZE - 1), MRC_ERR_SIZE);
  /* the first version's struct (up to c4) is accepted; the options appended later are off */
  assert_ok(mrc_model_options_init(&o, sizeof o));
  o.occupant = 1;
  o.barrier_contact = 1;
  assert_ok(mrc_model_options_init(&o, V1_SIZE));
  assert_int_equal(o.occupant, 1); /* beyond the caller's size: untouched */
  assert_status(mrc_model_options_init(&o, 0), MRC_ERR_SIZE);
  /* A caller compiled against a later, larger struct: the tail is cleared, the rest filled. */
  {
    struct {
      mrc_model_options o;
      double later[4];
    } big;
    mrc_net *net = NULL;
    memset(&big, 0xff, sizeof big);
    assert_ok(mrc_model_options_init(&big.o, sizeof big));
    assert_int_equal(big.o.size, sizeof big);
    assert_close(big.later[3], 0.0, 0.0, 0.0);
    assert_close(big.o.c4, 11196.0, 0.0, 0.0);
    assert_ok(mrc_model_build(MRC_MODEL_2DOF_BASE, &big.o, NULL, &net));
    mrc_net_free(net);
  }
  assert_ok(mrc_model_options_init(&o, sizeof o));
  assert_int_equal(o.size, sizeof o);
  assert_close(o.speed, 35.0 / 3.6, 1e-15, 0.0);
  assert_close(o.voltage, 2.25, 0.0, 0.0);
  assert_int_equal(o.mra_count, 2);
  assert_close(o.u0, 0.0, 0.0, 0.0);
  assert_close(o.x0, 0.143, 0.0, 0.0);
  assert_null(o.mra);
  /* Tables 4 and 5 of the paper. */
  assert_close(o.m, 873.0, 0.0, 0.0);
  assert_close(o.k2, 344150.0, 0.0, 0.0);
  assert_close(o.c2, 2427.0, 0.0, 0.0);
  assert_close(o.m1, 582.0, 0.0, 0.0);
  assert_close(o.m2, 291.0, 0.0, 0.0);
  assert_close(o.k3, 74681.0, 0.0, 0.0);
  assert_close(o.c3, 18176.0, 0.0, 0.0);
  assert_close(o.k4, 45821.0, 0.0, 0.0);
  assert_close(o.c4, 11196.0, 0.0, 0.0);
}

static void test_names(void **state) {
  static const char *const names[MRC_MODEL_COUNT] = {
      "1dof_base",          "1dof_integrated",  "1dof_extended",      "2dof_base",
      "2dof_integrated_m1", "2dof_extended_m1", "2dof_integrated_m2", "2dof_extended_m2"};
  int m;
  (void)state;
  for (m = 0; m < MRC_MODEL_COUNT; m++)
    assert_string_equal(mrc_model_name(m), names[m]);
  assert_null(mrc_model_name(-1));
  assert_null(mrc_model_name(MRC_MODEL_COUNT));
}

/* Builds with one field of the defaults spoiled: must fail with code and leave *out NULL. */
static void expect_build_error(mrc_model_options o, int model, int code) {
  mrc_net *net = (mrc_net *)&o; /* any non-NULL value: it must be reset */
  assert_status(mrc_model_build(model, &o, NULL, &net), code);
  assert_null(net);
}

/* mrc_model_check returns mrc_model_build's status and a message that names what is wrong. */
static void expect_check_names(const mrc_model_options *o, int model, int code, const char *needle) {
  char msg[256];
  assert_status(mrc_model_check(model, o, msg, sizeof msg), code);
  if (strstr(msg, needle) == NULL) {
    print_error("mrc_model_check message \"%s\" lacks \"%s\"\n", msg, needle);
    fail();
  }
}

static void test_build_validation(void **state) {
  const mrc_model_options d = defaults();
  mrc_model_options o;
  mrc_net *net = NULL;
  int m;
  (void)state;
  assert_status(mrc_model_build(MRC_MODEL_1DOF_BASE, &d, NULL, NULL), MRC_ERR_NULL);
  expect_build_error(d, -1, MRC_ERR_MODEL);
  expect_build_error(d, MRC_MODEL_COUNT, MRC_ERR_MODEL);
  o = d;
  o.size = V1_SIZE - 1;
  expect_build_error(o, MRC_MODEL_1DOF_BASE, MRC_ERR_SIZE);
  o.size = 0;
  expect_build_error(o, MRC_MODEL_1DOF_BASE, MRC_ERR_SIZE);
  for (m = 0; m < MRC_MODEL_COUNT; m++) {
    /* Every field is checked whichever model is built. */
#define SPOIL(field, bad)                                                                                    \
  do {                                                                                                       \
    o = d;                                                                                                   \
    o.field = bad;                                                                                           \
    expect_build_error(o, m, MRC_ERR_VALUE);                                                                 \
    expect_check_names(&o, m, MRC_ERR_VALUE, "mrc_model_options." #field " = ");                           \
  } while (0)
    SPOIL(speed, 0.0);
    SPOIL(speed, -1.0);
    SPOIL(speed, NAN);
    SPOIL(speed, INFINITY);
    SPOIL(voltage, -0.1);
    SPOIL(voltage, NAN);
    SPOIL(mra_count, 0);
    SPOIL(mra_count, -2);
    SPOIL(u0, -1e-3);
    SPOIL(u0, INFINITY);
    SPOIL(x0, NAN);
    SPOIL(m, 0.0);
    SPOIL(m1, -1.0);
    SPOIL(m2, NAN);
    SPOIL(k2, -1.0);
    SPOIL(c2, NAN);
    SPOIL(k3, -1.0);
    SPOIL(c3, -1.0);
    SPOIL(k4, INFINITY);
    SPOIL(c4, -1.0);
#undef SPOIL
  }
  /* NULL options are the defaults. */
  assert_ok(mrc_model_build(MRC_MODEL_2DOF_EXTENDED_M2, NULL, NULL, &net));
  mrc_net_free(net);
  expect_check_names(NULL, MRC_MODEL_2DOF_EXTENDED_M2, MRC_OK, "");
  expect_check_names(&d, 99, MRC_ERR_MODEL, "model 99");
  o = d;
  o.size = 3;
  expect_check_names(&o, MRC_MODEL_1DOF_BASE, MRC_ERR_SIZE, "mrc_model_options");
  {
    char tiny[8];
    o = d;
    o.speed = -1.0;
    assert_status(mrc_model_check(MRC_MODEL_1DOF_BASE, &o, tiny, sizeof tiny), MRC_ERR_VALUE);
    assert_int_equal(strlen(tiny), sizeof tiny - 1); /* truncated, terminated */
    assert_status(mrc_model_check(MRC_MODEL_1DOF_BASE, &o, NULL, 0), MRC_ERR_VALUE);
  }
}

/* A series node whose only damping would be an MRA with c0a = 0 floats: build and check say so,
 * the message naming the node and what each of its elements lacks. */
static void test_floating_series_node(void **state) {
  mrc_model_options o = defaults();
  mrc_mra *dev;
  mrc_net *net = NULL;
  (void)state;
  assert_ok(mrc_mra_create(&dev, NULL));
  assert_ok(mrc_mra_set(dev, MRC_MRA_C0A, 0.0));
  o.mra = dev;
  o.c2 = 0.0;
  assert_status(mrc_model_build(MRC_MODEL_1DOF_EXTENDED, &o, NULL, &net), MRC_ERR_FLOATING);
  assert_null(net);
  expect_check_names(&o, MRC_MODEL_1DOF_EXTENDED, MRC_ERR_FLOATING, "1dof_extended: ");
  expect_check_names(&o, MRC_MODEL_1DOF_EXTENDED, MRC_ERR_FLOATING, "massless node 2");
  expect_check_names(&o, MRC_MODEL_1DOF_EXTENDED, MRC_ERR_FLOATING, "dashpot 1 has c = 0");
  expect_check_names(&o, MRC_MODEL_1DOF_EXTENDED, MRC_ERR_FLOATING, "MRA 2 has c0a = 0");
  /* The integrated model has no series node: the same options build. */
  expect_check_names(&o, MRC_MODEL_1DOF_INTEGRATED, MRC_OK, "");
  mrc_mra_free(dev);
}

/* ---- topology ------------------------------------------------------------------------------- */
typedef struct elem_spec {
  int kind, a, b;
  double coef; /* k or c; 0 for an MRA */
} elem_spec;

typedef struct topo_spec {
  int model;
  int n_nodes;
  int node_kind[4];
  int n_elems;
  elem_spec elem[5];
  int series; /* id of the massless node, -1 if none */
} topo_spec;

enum { FX = MRC_NODE_FIXED, MS = MRC_NODE_MASS, ML = MRC_NODE_MASSLESS };
enum { SP = MRC_ELEMENT_SPRING, DP = MRC_ELEMENT_DASHPOT, MR = MRC_ELEMENT_MRA };

/* The digest's topologies with the ids documented at mrc_model_build: barrier 0, M or M1 1, M2 2,
 * series node last; elements k, c of the barrier-side structure, then k4, c4, then the MRA. */
static const topo_spec topologies[MRC_MODEL_COUNT] = {
    {MRC_MODEL_1DOF_BASE, 2, {FX, MS}, 2, {{SP, 1, 0, 344150}, {DP, 1, 0, 2427}}, -1},
    {MRC_MODEL_1DOF_INTEGRATED, 2, {FX, MS}, 3, {{SP, 1, 0, 344150}, {DP, 1, 0, 2427}, {MR, 1, 0, 0}}, -1},
    {MRC_MODEL_1DOF_EXTENDED, 3, {FX, MS, ML}, 3, {{SP, 2, 0, 344150}, {DP, 2, 0, 2427}, {MR, 1, 2, 0}}, 2},
    {MRC_MODEL_2DOF_BASE,
     3,
     {FX, MS, MS},
     4,
     {{SP, 1, 0, 74681}, {DP, 1, 0, 18176}, {SP, 2, 1, 45821}, {DP, 2, 1, 11196}},
     -1},
    {MRC_MODEL_2DOF_INTEGRATED_M1,
     3,
     {FX, MS, MS},
     5,
     {{SP, 1, 0, 74681}, {DP, 1, 0, 18176}, {SP, 2, 1, 45821}, {DP, 2, 1, 11196}, {MR, 1, 0, 0}},
     -1},
    {MRC_MODEL_2DOF_EXTENDED_M1,
     4,
     {FX, MS, MS, ML},
     5,
     {{SP, 3, 0, 74681}, {DP, 3, 0, 18176}, {SP, 2, 1, 45821}, {DP, 2, 1, 11196}, {MR, 1, 3, 0}},
     3},
    {MRC_MODEL_2DOF_INTEGRATED_M2,
     3,
     {FX, MS, MS},
     5,
     {{SP, 1, 0, 74681}, {DP, 1, 0, 18176}, {SP, 2, 1, 45821}, {DP, 2, 1, 11196}, {MR, 2, 1, 0}},
     -1},
    {MRC_MODEL_2DOF_EXTENDED_M2,
     4,
     {FX, MS, MS, ML},
     5,
     {{SP, 1, 0, 74681}, {DP, 1, 0, 18176}, {SP, 3, 1, 45821}, {DP, 3, 1, 11196}, {MR, 2, 3, 0}},
     3},
};

static void test_topologies(void **state) {
  mrc_model_options o = defaults();
  int m;
  (void)state;
  o.speed = 12.5;
  o.voltage = 1.2;
  o.u0 = 0.4;
  o.x0 = 0.05;
  o.mra_count = 3;
  for (m = 0; m < MRC_MODEL_COUNT; m++) {
    const topo_spec *t = &topologies[m];
    mrc_net *net = build(m, &o);
    int n = -1, i, id = -1;
    size_t ns = 0, idx = 0;
    double *y, *dy;
    assert_int_equal(t->model, m);
    assert_ok(mrc_net_node_count(net, &n));
    assert_int_equal(n, t->n_nodes);
    assert_ok(mrc_net_element_count(net, &n));
    assert_int_equal(n, t->n_elems);
    for (i = 0; i < t->n_nodes; i++) {
      int kind = -1;
      assert_ok(mrc_net_node_kind(net, i, &kind));
      assert_int_equal(kind, t->node_kind[i]);
    }
    assert_ok(mrc_net_state_size(net, &ns));
    y = calloc(ns, sizeof *y);
    dy = calloc(ns, sizeof *dy);
    assert_non_null(y);
    assert_non_null(dy);
    assert_ok(mrc_net_initial_state(net, y, ns));
    for (i = 0; i < t->n_elems; i++) {
      const elem_spec *e = &t->elem[i];
      int kind = -1, a = -1, b = -1;
      assert_ok(mrc_net_element_kind(net, i, &kind));
      assert_int_equal(kind, e->kind);
      assert_ok(mrc_net_element_nodes(net, i, &a, &b));
      assert_int_equal(a, e->a);
      assert_int_equal(b, e->b);
      if (kind == MRC_ELEMENT_MRA) {
        int count = 0;
        double v = 0.0, dudt, u;
        assert_ok(mrc_net_mra_count(net, i, &count));
        assert_int_equal(count, 3);
        assert_ok(mrc_net_get_mra_param(net, i, MRC_MRA_X0, &v));
        assert_close(v, 0.05, 0.0, 0.0);
        assert_ok(mrc_net_get_mra_param(net, i, MRC_MRA_C1A, &v));
        assert_close(v, 28300.0, 0.0, 0.0);
        assert_ok(mrc_net_state_index(net, MRC_VAR_MRA_Y, i, &idx));
        assert_close(y[idx], 0.0, 0.0, 0.0);
        assert_ok(mrc_net_state_index(net, MRC_VAR_MRA_Z, i, &idx));
        assert_close(y[idx], 0.0, 0.0, 0.0);
        assert_ok(mrc_net_state_index(net, MRC_VAR_MRA_U, i, &idx));
        u = y[idx];
        assert_close(u, 0.4, 0.0, 0.0);
        /* The commanded voltage, seen through the filter of eq 7: udot = -eta (u - v). */
        assert_ok(mrc_net_rhs(net, 0.0, y, dy));
        dudt = dy[idx];
        assert_close(u + dudt / 190.0, 1.2, 1e-12, 0.0);
      }
    }
    /* Every node starts at x = 0, every mass at the impact speed. */
    for (i = 0; i < t->n_nodes; i++) {
      if (t->node_kind[i] == FX)
        continue;
      assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_X, i, &idx));
      assert_close(y[idx], 0.0, 0.0, 0.0);
      if (t->node_kind[i] == MS) {
        assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_V, i, &idx));
        assert_close(y[idx], 12.5, 0.0, 0.0);
      }
    }
    /* Coefficients of Tables 4 and 5 on the right elements: displace every node a little and
     * compare each spring force with k (x_a - x_b) and each dashpot force with c (v_a - v_b). */
    {
      double x[4], v[4], d[5], dd[5], f[5];
      for (i = 0; i < t->n_nodes; i++) {
        if (t->node_kind[i] == FX)
          continue;
        assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_X, i, &idx));
        y[idx] = 0.01 * (double)(i + 1);
      }
      assert_ok(mrc_net_eval(net, 0.0, y, x, v, NULL, d, dd, f));
      for (i = 0; i < t->n_elems; i++) {
        const elem_spec *e = &t->elem[i];
        assert_close(d[i], x[e->a] - x[e->b], 1e-15, 1e-15);
        if (e->kind == SP)
          assert_close(f[i], e->coef * (x[e->a] - x[e->b]), 1e-12, 1e-9);
        if (e->kind == DP)
          assert_close(f[i], e->coef * (v[e->a] - v[e->b]), 1e-12, 1e-9);
      }
    }
    /* Roles. */
    assert_int_equal(role(m, MRC_ROLE_BARRIER), 0);
    assert_int_equal(role(m, MRC_ROLE_FRONT), 1);
    assert_int_equal(role(m, MRC_ROLE_OCCUPANT), t->n_nodes >= 3 && t->node_kind[2] == MS ? 2 : 1);
    if (t->series >= 0)
      assert_int_equal(role(m, MRC_ROLE_SERIES), t->series);
    else
      assert_status(mrc_model_role_id(m, MRC_ROLE_SERIES, &id), MRC_ERR_MODEL);
    if (t->elem[t->n_elems - 1].kind == MR)
      assert_int_equal(role(m, MRC_ROLE_MRA), t->n_elems - 1);
    else
      assert_status(mrc_model_role_id(m, MRC_ROLE_MRA, &id), MRC_ERR_MODEL);
    assert_status(mrc_model_role_id(m, 99, &id), MRC_ERR_MODEL);
    assert_status(mrc_model_role_id(m, MRC_ROLE_FRONT, NULL), MRC_ERR_NULL);
    free(y);
    free(dy);
    mrc_net_free(net);
  }
  {
    int id = -1;
    assert_status(mrc_model_role_id(-1, MRC_ROLE_FRONT, &id), MRC_ERR_MODEL);
    assert_status(mrc_model_role_id(MRC_MODEL_COUNT, MRC_ROLE_FRONT, &id), MRC_ERR_MODEL);
  }
}

/* The MRA parameters may be overridden by a device; x0 still comes from the options. */
static void test_mra_override(void **state) {
  mrc_model_options o = defaults();
  mrc_mra *dev = NULL;
  mrc_net *net;
  double v = 0.0;
  (void)state;
  assert_ok(mrc_mra_create(&dev, NULL));
  assert_ok(mrc_mra_set(dev, MRC_MRA_C0A, 3000.0));
  assert_ok(mrc_mra_set(dev, MRC_MRA_X0, 0.3));
  o.mra = dev;
  o.x0 = 0.0;
  net = build(MRC_MODEL_2DOF_INTEGRATED_M2, &o);
  assert_ok(mrc_net_get_mra_param(net, role(MRC_MODEL_2DOF_INTEGRATED_M2, MRC_ROLE_MRA), MRC_MRA_C0A, &v));
  assert_close(v, 3000.0, 0.0, 0.0);
  assert_ok(mrc_net_get_mra_param(net, role(MRC_MODEL_2DOF_INTEGRATED_M2, MRC_ROLE_MRA), MRC_MRA_X0, &v));
  assert_close(v, 0.0, 0.0, 0.0);
  /* The caller's device is untouched. */
  assert_ok(mrc_mra_get(dev, MRC_MRA_X0, &v));
  assert_close(v, 0.3, 0.0, 0.0);
  mrc_net_free(net);
  mrc_mra_free(dev);
}

/* ---- base models ---------------------------------------------------------------------------- */
/* The 1-DoF base crash is M x'' + c x' + k x = 0, x(0) = 0, x'(0) = v0, underdamped:
 *   x(t) = (v0 / wd) e^(-s t) sin(wd t),  s = c / (2M),  wd = sqrt(k/M - s^2);
 * the crush peaks where x' = 0, at tan(wd t) = wd / s. The acceleration is x'' in closed form;
 * its largest magnitude is found on the closed form by a grid and golden-section refinement. */
static double base_acc(double t, double v0, double s, double wd) {
  const double b = v0 / wd, e = exp(-s * t);
  return b * e * ((s * s - wd * wd) * sin(wd * t) - 2.0 * s * wd * cos(wd * t));
}

static void test_1dof_base_closed_form(void **state) {
  const double m = 873.0, k = 344150.0, c = 2427.0;
  const double s = c / (2.0 * m), wd = sqrt(k / m - s * s);
  int i;
  (void)state;
  for (i = 0; i < 4; i++) {
    const double v0 = KMH(speeds_kmh[i]);
    const double t_peak = atan(wd / s) / wd;
    const double x_peak = v0 / wd * exp(-s * t_peak) * sin(wd * t_peak);
    double best_t = 0.0, best = 0.0, lo, hi, t, x_lib, t_lib, a_lib, ta_lib;
    mrc_model_options o = defaults();
    mrc_net *net;
    mrc_result *r;
    int j;
    for (t = 0.0; t <= 0.3; t += 1e-4)
      if (fabs(base_acc(t, v0, s, wd)) > best) {
        best = fabs(base_acc(t, v0, s, wd));
        best_t = t;
      }
    lo = best_t - 1e-4;
    hi = best_t + 1e-4;
    for (j = 0; j < 100; j++) {
      const double a = lo + (hi - lo) * 0.381966, b = hi - (hi - lo) * 0.381966;
      if (fabs(base_acc(a, v0, s, wd)) > fabs(base_acc(b, v0, s, wd)))
        hi = b;
      else
        lo = a;
    }
    best = fabs(base_acc(0.5 * (lo + hi), v0, s, wd));
    o.speed = v0;
    net = build(MRC_MODEL_1DOF_BASE, &o);
    r = run(net, 0.3, 1e-11, 0.0);
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, 1, &x_lib, &t_lib));
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_A, 1, &a_lib, &ta_lib));
    assert_close(x_lib, x_peak, 1e-9, 0.0);
    assert_close(t_lib, t_peak, 1e-6, 0.0);
    assert_close(a_lib, best, 1e-9, 0.0);
    assert_close(ta_lib, 0.5 * (lo + hi), 1e-5, 0.0);
    mrc_result_free(r);
    mrc_net_free(net);
  }
}

/* |value - paper| within half a unit of the paper's sig-th significant digit. */
static void assert_digits(double value, double paper, int sig) {
  const double unit = pow(10.0, floor(log10(fabs(paper))) - (sig - 1));
  assert_close(value, paper, 0.0, 0.5 * unit * (1.0 + 1e-9));
}

/* Tables 7 and 9, base rows, and the text's 0.342 m for M1 of the 2-DoF base model. These hold
 * with g = 9.81 m/s^2 and v0 = km/h / 3.6 only (9.80665 or the text's 9.772 m/s miss them). */
static void test_base_models_match_paper(void **state) {
  static const double x7[4] = {0.4407, 0.5666, 0.8185, 1.0703}, g7[4] = {17.8851, 22.9952, 33.2153, 43.4354};
  static const double x9[4] = {0.5334, 0.6858, 0.9906, 1.2955}, g9[4] = {11.8476, 15.2326, 22.0026, 28.7727};
  int i;
  (void)state;
  for (i = 0; i < 4; i++) {
    mrc_model_options o = defaults();
    mrc_net *net;
    mrc_result *r;
    o.speed = KMH(speeds_kmh[i]);
    net = build(MRC_MODEL_1DOF_BASE, &o);
    r = run(net, 0.25, 1e-10, 0.0);
    assert_digits(peak_value(r, MRC_PEAK_NODE_MAX_X, 1), x7[i], 4);
    assert_digits(peak_value(r, MRC_PEAK_NODE_MAX_ABS_A, 1) / G, g7[i], 4);
    mrc_result_free(r);
    mrc_net_free(net);
    net = build(MRC_MODEL_2DOF_BASE, &o);
    r = run(net, 0.2, 1e-10, 0.0);
    assert_digits(peak_value(r, MRC_PEAK_NODE_MAX_X, 2), x9[i], 4);
    assert_digits(peak_value(r, MRC_PEAK_NODE_MAX_ABS_A, 2) / G, g9[i], 4);
    if (i == 0)
      assert_digits(peak_value(r, MRC_PEAK_NODE_MAX_X, 1), 0.342, 3);
    mrc_result_free(r);
    mrc_net_free(net);
  }
}

/* ---- MRA models against an independent integration -------------------------------------- */
/* The equations of motion of each MRA model, derived by hand from its topology (paper Table 6 as
 * corrected in the header): N devices in parallel, each with Spencer's force
 *   F = f0 + c*xr',  f0 = c1/(c0+c1) (alpha z + k0 (xr - y)) + k1 (xr - x0),  c = c0 c1 / (c0+c1),
 * xr the device's compression, y' = (alpha z + c0 xr' + k0 (xr - y)) / (c0 + c1), z by eq 3 with
 * w = xr' - y', u' = -eta (u - v). A series node s carries no mass: the forces on it balance,
 * which gives its velocity explicitly. State: x1 v1 x2 v2 xs y z u E (E: MRA energy, all devices).
 * For 1-DoF models x1, v1 belong to M. Table 2 parameters, written out here. */
typedef struct ref_crash {
  int model, count;
  double volts, x0;
} ref_crash;

typedef struct ref_out {
  double a_occ, a_front, force, stroke;
} ref_out;

static void ref_affine(const ref_crash *rc, const double *s, double xr, double *f0, double *c) {
  const double u = s[7], alpha = 14000.0 + 69500.0 * u, c0 = 2100.0 + 350.0 * u, c1 = 28300.0 + 295.0 * u;
  *f0 = c1 / (c0 + c1) * (alpha * s[6] + 4690.0 * (xr - s[5])) + 500.0 * (xr - rc->x0);
  *c = c0 * c1 / (c0 + c1);
}

static void ref_rhs(const ref_crash *rc, const double *s, double *ds, ref_out *out) {
  const double x1 = s[0], v1 = s[1], x2 = s[2], v2 = s[3], xs = s[4];
  const double n = (double)rc->count;
  double f0 = 0, c = 0, xr = 0, vr = 0, vs = 0, a1 = 0, a2 = 0, f4;
  switch (rc->model) {
  case MRC_MODEL_1DOF_INTEGRATED: /* M -[k2 | c2 | N MRA]- barrier */
    xr = x1;
    vr = v1;
    ref_affine(rc, s, xr, &f0, &c);
    a1 = -(344150.0 * x1 + 2427.0 * v1 + n * (f0 + c * vr)) / 873.0;
    break;
  case MRC_MODEL_1DOF_EXTENDED: /* M -[N MRA]- s -[k2 | c2]- barrier: N F = k2 xs + c2 vs */
    xr = x1 - xs;
    ref_affine(rc, s, xr, &f0, &c);
    vs = (n * f0 + n * c * v1 - 344150.0 * xs) / (n * c + 2427.0);
    vr = v1 - vs;
    a1 = -n * (f0 + c * vr) / 873.0;
    break;
  case MRC_MODEL_2DOF_INTEGRATED_M1: /* M2 -[k4 | c4]- M1 -[k3 | c3 | N MRA]- barrier */
    xr = x1;
    vr = v1;
    ref_affine(rc, s, xr, &f0, &c);
    f4 = 45821.0 * (x2 - x1) + 11196.0 * (v2 - v1);
    a1 = (-(74681.0 * x1 + 18176.0 * v1) - n * (f0 + c * vr) + f4) / 582.0;
    a2 = -f4 / 291.0;
    break;
  case MRC_MODEL_2DOF_EXTENDED_M1: /* M2 -[k4 | c4]- M1 -[N MRA]- s1 -[k3 | c3]- barrier */
    xr = x1 - xs;
    ref_affine(rc, s, xr, &f0, &c);
    vs = (n * f0 + n * c * v1 - 74681.0 * xs) / (n * c + 18176.0);
    vr = v1 - vs;
    f4 = 45821.0 * (x2 - x1) + 11196.0 * (v2 - v1);
    a1 = (-n * (f0 + c * vr) + f4) / 582.0;
    a2 = -f4 / 291.0;
    break;
  case MRC_MODEL_2DOF_INTEGRATED_M2: /* M2 -[k4 | c4 | N MRA]- M1 -[k3 | c3]- barrier */
    xr = x2 - x1;
    vr = v2 - v1;
    ref_affine(rc, s, xr, &f0, &c);
    f4 = 45821.0 * (x2 - x1) + 11196.0 * (v2 - v1);
    a1 = (-(74681.0 * x1 + 18176.0 * v1) + f4 + n * (f0 + c * vr)) / 582.0;
    a2 = (-f4 - n * (f0 + c * vr)) / 291.0;
    break;
  default: /* MRC_MODEL_2DOF_EXTENDED_M2: M2 -[N MRA]- s2 -[k4 | c4]- M1 -[k3 | c3]- barrier */
    xr = x2 - xs;
    ref_affine(rc, s, xr, &f0, &c);
    vs = (n * f0 + n * c * v2 - 45821.0 * (xs - x1) + 11196.0 * v1) / (n * c + 11196.0);
    vr = v2 - vs;
    f4 = 45821.0 * (xs - x1) + 11196.0 * (vs - v1);
    a1 = (-(74681.0 * x1 + 18176.0 * v1) + f4) / 582.0;
    a2 = -n * (f0 + c * vr) / 291.0;
    break;
  }
  {
    const double u = s[7], alpha = 14000.0 + 69500.0 * u, c0 = 2100.0 + 350.0 * u, c1 = 28300.0 + 295.0 * u;
    const double yd = (alpha * s[6] + c0 * vr + 4690.0 * (xr - s[5])) / (c0 + c1), w = vr - yd, z = s[6];
    ds[5] = yd;
    ds[6] = -3.63e6 * fabs(w) * z * fabs(z) - 3.63e6 * w * z * z + 301.0 * w;
    ds[7] = -190.0 * (u - rc->volts);
  }
  ds[0] = v1;
  ds[1] = a1;
  ds[2] = v2;
  ds[3] = a2;
  ds[4] = vs;
  ds[8] = n * (f0 + c * vr) * vr;
  if (out) {
    const int one = rc->model <= MRC_MODEL_1DOF_EXTENDED;
    out->a_front = a1;
    out->a_occ = one ? a1 : a2;
    out->force = n * (f0 + c * vr);
    out->stroke = xr;
  }
}

/* Running maximum of a sampled signal, refined by the parabola through the sample and its two
 * neighbours (the samples are the fixed steps of the reference, a fraction of a microsecond). */
typedef struct ref_peak {
  double prev2, prev, best;
  int n;
} ref_peak;

static void ref_peak_add(ref_peak *p, double v) {
  if (p->n >= 2 && p->prev >= p->prev2 && p->prev >= v) {
    const double den = p->prev2 - 2.0 * p->prev + v;
    const double top = den < 0.0 ? p->prev - 0.125 * (p->prev2 - v) * (p->prev2 - v) / den : p->prev;
    if (top > p->best)
      p->best = top;
  }
  if (v > p->best)
    p->best = v;
  p->prev2 = p->prev;
  p->prev = v;
  p->n++;
}

typedef struct ref_result {
  double occ_x, front_x, occ_a, force, stroke, energy, final[9];
} ref_result;

static void ref_integrate(const ref_crash *rc, double v0, double t_end, double h, ref_result *res) {
  double s[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0}, k1[9], k2[9], k3[9], k4[9], tmp[9];
  ref_peak px = {0, 0, -1e300, 0}, pf = {0, 0, -1e300, 0}, pa = {0, 0, -1e300, 0}, pF = {0, 0, -1e300, 0},
           pd = {0, 0, -1e300, 0}, pe = {0, 0, -1e300, 0};
  const long steps = (long)floor(t_end / h + 0.5);
  const int one = rc->model <= MRC_MODEL_1DOF_EXTENDED;
  long i;
  int j;
  s[1] = v0;
  s[3] = one ? 0.0 : v0;
  for (i = 0;; i++) {
    ref_out o;
    ref_rhs(rc, s, k1, &o);
    ref_peak_add(&px, one ? s[0] : s[2]);
    ref_peak_add(&pf, s[0]);
    ref_peak_add(&pa, fabs(o.a_occ));
    ref_peak_add(&pF, fabs(o.force));
    ref_peak_add(&pd, fabs(o.stroke));
    ref_peak_add(&pe, s[8]);
    if (i == steps)
      break;
    for (j = 0; j < 9; j++)
      tmp[j] = s[j] + 0.5 * h * k1[j];
    ref_rhs(rc, tmp, k2, NULL);
    for (j = 0; j < 9; j++)
      tmp[j] = s[j] + 0.5 * h * k2[j];
    ref_rhs(rc, tmp, k3, NULL);
    for (j = 0; j < 9; j++)
      tmp[j] = s[j] + h * k3[j];
    ref_rhs(rc, tmp, k4, NULL);
    for (j = 0; j < 9; j++)
      s[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
  }
  res->occ_x = px.best;
  res->front_x = pf.best;
  res->occ_a = pa.best;
  res->force = pF.best;
  res->stroke = pd.best;
  res->energy = pe.best;
  memcpy(res->final, s, sizeof s);
}

static void compare_with_reference(int model, double kmh, double t_end) {
  const ref_crash rc = {model, 2, 2.25, 0.143};
  ref_result ref;
  mrc_model_options o = defaults();
  mrc_net *net;
  mrc_result *r;
  size_t n = 0, idx = 0;
  double *y;
  const int mra = role(model, MRC_ROLE_MRA), one = model <= MRC_MODEL_1DOF_EXTENDED;
  const double tol = 1e-6;
  o.speed = KMH(kmh);
  net = build(model, &o);
  r = run(net, t_end, 1e-10, 0.0);
  ref_integrate(&rc, o.speed, t_end, 2.5e-7, &ref);
  assert_close(peak_value(r, MRC_PEAK_NODE_MAX_X, role(model, MRC_ROLE_OCCUPANT)), ref.occ_x, tol, 0.0);
  assert_close(peak_value(r, MRC_PEAK_NODE_MAX_X, role(model, MRC_ROLE_FRONT)), ref.front_x, tol, 0.0);
  assert_close(peak_value(r, MRC_PEAK_NODE_MAX_ABS_A, role(model, MRC_ROLE_OCCUPANT)), ref.occ_a, tol, 0.0);
  assert_close(peak_value(r, MRC_PEAK_ELEM_MAX_ABS_F, mra), ref.force, tol, 0.0);
  assert_close(peak_value(r, MRC_PEAK_ELEM_MAX_ABS_D, mra), ref.stroke, tol, 0.0);
  assert_close(peak_value(r, MRC_PEAK_ELEM_MAX_ENERGY, mra), ref.energy, tol, 0.0);
  /* The end state: positions and velocities (absolute tolerance on the scale of the crush and
   * the impact speed, as they pass through zero). */
  assert_ok(mrc_net_state_size(net, &n));
  y = calloc(n, sizeof *y);
  assert_non_null(y);
  assert_ok(mrc_result_final_state(r, y, n));
  assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_X, 1, &idx));
  assert_close(y[idx], ref.final[0], tol, tol * ref.front_x);
  assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_V, 1, &idx));
  assert_close(y[idx], ref.final[1], tol, tol * o.speed);
  if (!one) {
    assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_X, 2, &idx));
    assert_close(y[idx], ref.final[2], tol, tol * ref.occ_x);
    assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_V, 2, &idx));
    assert_close(y[idx], ref.final[3], tol, tol * o.speed);
  }
  free(y);
  mrc_result_free(r);
  mrc_net_free(net);
}

static void test_mra_models_match_reference(void **state) {
  static const int models[6] = {MRC_MODEL_1DOF_INTEGRATED,    MRC_MODEL_1DOF_EXTENDED,
                                MRC_MODEL_2DOF_INTEGRATED_M1, MRC_MODEL_2DOF_EXTENDED_M1,
                                MRC_MODEL_2DOF_INTEGRATED_M2, MRC_MODEL_2DOF_EXTENDED_M2};
  int i;
  (void)state;
  for (i = 0; i < 6; i++) {
    /* Unoptimised builds: two models over the impact phase only. */
    if (!FULL_RUNS && models[i] != MRC_MODEL_1DOF_EXTENDED && models[i] != MRC_MODEL_2DOF_INTEGRATED_M2)
      continue;
    compare_with_reference(models[i], 35.0, FULL_RUNS ? 1.0 : 0.15);
  }
}

/* ---- trends ------------------------------------------------------------------------------- */
static int is_base(int m) { return m == MRC_MODEL_1DOF_BASE || m == MRC_MODEL_2DOF_BASE; }
static int base_of(int m) { return m <= MRC_MODEL_1DOF_EXTENDED ? MRC_MODEL_1DOF_BASE : MRC_MODEL_2DOF_BASE; }

static void test_trends(void **state) {
  const double t_end = FULL_RUNS ? 1.0 : 0.4;
  const int nspeeds = FULL_RUNS ? 4 : 2;
  static const double volts[4] = {0.0, 0.75, 1.5, 2.25};
  crash_peaks p[MRC_MODEL_COUNT][4];
  int j, m;
  (void)state;
  for (j = 0; j < nspeeds; j++) {
    const double kmh = FULL_RUNS ? speeds_kmh[j] : speeds_kmh[3 * j];
    for (m = 0; m < MRC_MODEL_COUNT; m++)
      p[m][j] = crash(m, kmh, 2.25, t_end);
    for (m = 0; m < MRC_MODEL_COUNT; m++) {
      /* Integrated models reduce the occupant's crush against their base model; extended models
       * reduce its peak deceleration. */
      if (m == MRC_MODEL_1DOF_INTEGRATED || m == MRC_MODEL_2DOF_INTEGRATED_M1 ||
          m == MRC_MODEL_2DOF_INTEGRATED_M2)
        assert_lt(p[m][j].occ_x, p[base_of(m)][j].occ_x);
      if (m == MRC_MODEL_1DOF_EXTENDED || m == MRC_MODEL_2DOF_EXTENDED_M1 || m == MRC_MODEL_2DOF_EXTENDED_M2)
        assert_lt(p[m][j].occ_a, p[base_of(m)][j].occ_a);
    }
  }
  /* The energy absorbed by the MRAs grows with the impact speed. */
  for (m = 0; m < MRC_MODEL_COUNT; m++) {
    if (is_base(m))
      continue;
    for (j = 1; j < nspeeds; j++)
      assert_gt(p[m][j].mra_energy, p[m][j - 1].mra_energy);
  }
  /* The stroke of the 2-DoF integrated MRAs falls as the voltage rises (Table 12). */
  for (m = MRC_MODEL_2DOF_INTEGRATED_M1; m <= MRC_MODEL_2DOF_INTEGRATED_M2; m += 2) {
    double prev = INFINITY;
    for (j = 0; j < 4; j++) {
      const double stroke = crash(m, 35.0, volts[j], t_end).mra_stroke;
      assert_lt(stroke, prev);
      prev = stroke;
    }
  }
}

/* ---- work-energy balance ------------------------------------------------------------------- */
/* Initial kinetic energy = kinetic energy + the sum of every element's absorbed energy, at every
 * sample: the springs' share is their stored energy, the dashpots' and MRAs' what they dissipated
 * or stored. */
static void test_energy_balance(void **state) {
  int m;
  (void)state;
  for (m = 0; m < MRC_MODEL_COUNT; m++) {
    mrc_model_options o = defaults();
    mrc_net *net;
    mrc_result *r;
    size_t ns = 0, k;
    int nodes = 0, elems = 0, i;
    double ke0 = 0.0, *v, *e, *total;
    o.speed = KMH(85.0);
    net = build(m, &o);
    r = run(net, FULL_RUNS ? 1.0 : 0.2, 1e-11, 1e-3);
    assert_ok(mrc_result_sample_count(r, &ns));
    assert_ok(mrc_net_node_count(net, &nodes));
    assert_ok(mrc_net_element_count(net, &elems));
    v = calloc(ns, sizeof *v);
    e = calloc(ns, sizeof *e);
    total = calloc(ns, sizeof *total);
    assert_non_null(v);
    assert_non_null(e);
    assert_non_null(total);
    for (i = 0; i < nodes; i++) {
      int kind = -1;
      const double mass = m <= MRC_MODEL_1DOF_EXTENDED ? 873.0 : (i == 1 ? 582.0 : 291.0);
      assert_ok(mrc_net_node_kind(net, i, &kind));
      if (kind != MRC_NODE_MASS)
        continue;
      ke0 += 0.5 * mass * o.speed * o.speed;
      assert_ok(mrc_result_series(r, MRC_SERIES_NODE_V, i, v, ns));
      for (k = 0; k < ns; k++)
        total[k] += 0.5 * mass * v[k] * v[k];
    }
    for (i = 0; i < elems; i++) {
      assert_ok(mrc_result_series(r, MRC_SERIES_ELEM_ENERGY, i, e, ns));
      for (k = 0; k < ns; k++)
        total[k] += e[k];
    }
    for (k = 0; k < ns; k++)
      assert_close(total[k], ke0, 1e-8, 0.0);
    free(v);
    free(e);
    free(total);
    mrc_result_free(r);
    mrc_net_free(net);
  }
}


/* ---- occupant and barrier-contact options ------------------------------------------------- */

static mrc_result *run_tight(mrc_net *net, double t_end) {
  mrc_sim_options so;
  mrc_result *r = NULL;
  assert_ok(mrc_sim_options_init(&so, sizeof so));
  so.ode.rtol = 1e-11;
  so.ode.atol = 1e-14;
  so.t_end = t_end;
  so.sample_dt = 1e-3;
  assert_ok(mrc_sim_run(net, &so, &r));
  return r;
}

/* The 1-DoF base model joined to the barrier by contact is the damped ElastoGap: closed from the
 * impact, delta = (v/wd) e^(-zeta w t) sin(wd t) until k delta + c ddot = 0 at
 * wd t = pi - atan2(2 zeta sqrt(1 - zeta^2), 1 - 2 zeta^2); the vehicle leaves at -ddot there. */
static void test_barrier_contact_1dof(void **state) {
  mrc_model_options o;
  mrc_net *net = NULL;
  mrc_result *r;
  double t[8], rate[8];
  int kind[8], elem_kind;
  size_t n;
  (void)state;
  assert_ok(mrc_model_options_init(&o, sizeof o));
  o.barrier_contact = 1;
  assert_ok(mrc_model_build(MRC_MODEL_1DOF_BASE, &o, NULL, &net));
  assert_ok(mrc_net_element_kind(net, 0, &elem_kind));
  assert_int_equal(elem_kind, MRC_ELEMENT_CONTACT);
  r = run_tight(net, 0.5);
  assert_ok(mrc_result_element_events(r, 0, t, kind, rate, 8, &n));
  assert_int_equal(n, 2);
  assert_int_equal(kind[1], MRC_EVENT_CONTACT_OPEN);
  {
    const double w = sqrt(o.k2 / o.m), zeta = o.c2 / (2.0 * sqrt(o.k2 * o.m)), wd = w * sqrt(1.0 - zeta * zeta);
    const double ts = (M_PI - atan2(2.0 * zeta * sqrt(1.0 - zeta * zeta), 1.0 - 2.0 * zeta * zeta)) / wd;
    const double dd = o.speed * exp(-zeta * w * ts) * (cos(wd * ts) - zeta * w / wd * sin(wd * ts));
    assert_close(t[1], ts, 1e-8, 1e-12);
    assert_close(rate[1], dd, 1e-8, 0.0);
  }
  mrc_result_free(r);
  mrc_net_free(net);
}

/* An occupant whose belt never tightens (slack beyond the crush) leaves the vehicle's run as it
 * was and keeps its speed; with the default belt, the belt closes and opens and the whole
 * network keeps its work-energy balance in every model. Role ids name the new node and element. */
static void test_occupant_option(void **state) {
  mrc_model_options o;
  int model;
  (void)state;
  assert_ok(mrc_model_options_init(&o, sizeof o));
  assert_int_equal(o.occupant, 0);
  assert_int_equal(o.barrier_contact, 0);
  o.occupant = 1;
  o.belt_slack = 10.0;
  {
    mrc_net *net = NULL;
    mrc_result *r;
    double x, v;
    int occ;
    size_t n;
    assert_ok(mrc_model_build(MRC_MODEL_1DOF_BASE, &o, NULL, &net));
    assert_ok(mrc_model_role_id(MRC_MODEL_1DOF_BASE, MRC_ROLE_BELTED, &occ));
    r = run_tight(net, 0.2);
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, 1, &x, NULL));
    assert_close(x, 0.440714229, 1e-8, 0.0);
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_V, occ, &v, NULL));
    assert_close(v, o.speed, 1e-12, 0.0);
    assert_ok(mrc_model_role_id(MRC_MODEL_1DOF_BASE, MRC_ROLE_BELT, &occ));
    assert_ok(mrc_result_element_events(r, occ, NULL, NULL, NULL, 0, &n));
    assert_int_equal(n, 0);
    mrc_result_free(r);
    mrc_net_free(net);
  }
  o.belt_slack = 0.02;
  o.barrier_contact = 1;
  for (model = 0; model < MRC_MODEL_COUNT; model++) {
    mrc_net *net = NULL;
    mrc_result *r;
    int occ, belt, kind, nn, ne;
    size_t n;
    double ke0, res;
    assert_ok(mrc_model_build(model, &o, NULL, &net));
    assert_ok(mrc_model_role_id(model, MRC_ROLE_BELTED, &occ));
    assert_ok(mrc_model_role_id(model, MRC_ROLE_BELT, &belt));
    assert_ok(mrc_net_node_count(net, &nn));
    assert_ok(mrc_net_element_count(net, &ne));
    assert_int_equal(occ, nn - 1);
    assert_int_equal(belt, ne - 1);
    assert_ok(mrc_net_node_kind(net, occ, &kind));
    assert_int_equal(kind, MRC_NODE_MASS);
    assert_ok(mrc_net_element_kind(net, belt, &kind));
    assert_int_equal(kind, MRC_ELEMENT_CONTACT);
    r = run_tight(net, 0.3);
    assert_ok(mrc_result_element_events(r, belt, NULL, NULL, NULL, 0, &n));
    assert_ge((double)n, 1.0); /* the belt tightens */
    assert_ok(mrc_result_work_energy(r, &ke0, &res, NULL));
    assert_le(res, 1e-8 * ke0);
    mrc_result_free(r);
    mrc_net_free(net);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_options_defaults),
      cmocka_unit_test(test_names),
      cmocka_unit_test(test_build_validation),
      cmocka_unit_test(test_floating_series_node),
      cmocka_unit_test(test_topologies),
      cmocka_unit_test(test_mra_override),
      cmocka_unit_test(test_1dof_base_closed_form),
      cmocka_unit_test(test_base_models_match_paper),
      cmocka_unit_test(test_mra_models_match_reference),
      cmocka_unit_test(test_trends),
      cmocka_unit_test(test_energy_balance),
      cmocka_unit_test(test_barrier_contact_1dof),
      cmocka_unit_test(test_occupant_option),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
