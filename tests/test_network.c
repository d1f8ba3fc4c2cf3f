/* test_network.c -- the network builder and its right-hand side: every builder error with its
 * code and message, the flat state layout, accelerations of hand-checked configurations, the
 * massless-node force balance against a hand solution, and voltage schedules and controllers. */
#include "mrc_test.h"

#include <float.h>
#include <stdlib.h>
#include <string.h>

static void test_builder_errors(void **state) {
  mrc_net *net = NULL;
  mrc_mra *mra = NULL;
  int m, f, s, id = -7;
  (void)state;
  assert_status(mrc_net_create(NULL, NULL), MRC_ERR_NULL);
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_mra_create(&mra, NULL));
  assert_status(mrc_net_add_mass(NULL, 1.0, 0.0, 0.0, &m), MRC_ERR_NULL);
  assert_status(mrc_net_add_mass(net, 0.0, 0.0, 0.0, &id), MRC_ERR_MASS);
  assert_net_msg(net, "mass 0 kg");
  assert_int_equal(id, -7);
  assert_status(mrc_net_add_mass(net, -1.0, 0.0, 0.0, NULL), MRC_ERR_MASS);
  assert_status(mrc_net_add_mass(net, NAN, 0.0, 0.0, NULL), MRC_ERR_MASS);
  /* a subnormal mass: 1/m overflows, so every acceleration of the node would be infinite */
  assert_status(mrc_net_add_mass(net, 4.3e-317, 0.0, 0.0, NULL), MRC_ERR_MASS);
  assert_status(mrc_net_add_mass(net, 1.0, INFINITY, 0.0, NULL), MRC_ERR_VALUE);
  assert_ok(mrc_net_add_mass(net, 2.0, 0.0, 1.0, &m));
  assert_ok(mrc_net_add_fixed(net, 0.0, &f));
  assert_ok(mrc_net_add_massless(net, 0.0, &s));
  assert_int_equal(m, 0);
  assert_int_equal(f, 1);
  assert_int_equal(s, 2);

  assert_status(mrc_net_add_spring(net, m, 9, 1.0, 0.0, NULL), MRC_ERR_NODE);
  assert_net_msg(net, "node b = 9 does not exist");
  assert_status(mrc_net_add_spring(net, -1, f, 1.0, 0.0, NULL), MRC_ERR_NODE);
  assert_net_msg(net, "node a = -1");
  assert_status(mrc_net_add_dashpot(net, m, m, 1.0, NULL), MRC_ERR_SELF_LOOP);
  assert_net_msg(net, "joins node 0 to itself");
  assert_status(mrc_net_add_spring(net, m, f, -1.0, 0.0, NULL), MRC_ERR_COEF);
  assert_net_msg(net, "k = -1");
  assert_status(mrc_net_add_spring(net, m, f, 1.0, NAN, NULL), MRC_ERR_COEF);
  assert_status(mrc_net_add_dashpot(net, m, f, INFINITY, NULL), MRC_ERR_COEF);
  assert_status(mrc_net_add_mra(net, m, f, mra, 0, NULL), MRC_ERR_VALUE);
  assert_net_msg(net, "device count 0");
  assert_status(mrc_net_add_mra(net, m, f, NULL, 1, NULL), MRC_ERR_NULL);

  /* A massless node held only by springs is floating. */
  assert_ok(mrc_net_add_spring(net, m, s, 10.0, 0.0, NULL));
  assert_ok(mrc_net_add_spring(net, s, f, 10.0, 0.0, NULL));
  assert_status(mrc_net_finalize(net), MRC_ERR_FLOATING);
  assert_net_msg(net, "massless node 2");
  assert_net_msg(net, "spring 0 does not damp; spring 1 does not damp");
  /* A damping path heals it; the network is still buildable after the failed finalisation. */
  assert_ok(mrc_net_add_dashpot(net, s, f, 3.0, &id));
  assert_ok(mrc_net_finalize(net));
  assert_status(mrc_net_finalize(net), MRC_ERR_STATE);
  assert_status(mrc_net_add_mass(net, 1.0, 0.0, 0.0, NULL), MRC_ERR_STATE);
  assert_status(mrc_net_add_spring(net, m, f, 1.0, 0.0, NULL), MRC_ERR_STATE);
  /* Removing the only damping of the massless node after finalisation is refused. */
  assert_status(mrc_net_set_coef(net, id, 0.0), MRC_ERR_FLOATING);
  assert_ok(mrc_net_set_coef(net, id, 4.0));
  assert_status(mrc_net_set_coef(net, 99, 4.0), MRC_ERR_ELEMENT);
  assert_status(mrc_net_set_mass(net, f, 1.0), MRC_ERR_NODE);
  assert_status(mrc_net_set_mass(net, m, 0.0), MRC_ERR_MASS);
  assert_status(mrc_net_set_mass(net, m, 4.3e-317), MRC_ERR_MASS);
  assert_status(mrc_net_set_initial(net, s, 0.0, 1.0), MRC_ERR_VALUE);
  assert_status(mrc_net_set_initial(net, 17, 0.0, 1.0), MRC_ERR_NODE);
  assert_status(mrc_net_set_voltage(net, id, 1.0), MRC_ERR_ELEMENT);
  assert_net_msg(net, "not an MRA");
  mrc_net_free(net);

  /* No mass at all. */
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_fixed(net, 0.0, &f));
  assert_ok(mrc_net_add_massless(net, 0.0, &s));
  assert_ok(mrc_net_add_dashpot(net, s, f, 1.0, NULL));
  assert_status(mrc_net_finalize(net), MRC_ERR_NO_MASS);
  assert_net_msg(net, "no mass node");
  {
    size_t n;
    assert_status(mrc_net_state_size(net, &n), MRC_ERR_STATE);
  }
  mrc_net_free(net);
  mrc_net_free(NULL);
  mrc_mra_free(mra);
}

/* Layout: mass (x, v) pairs, massless x, MRA (y, z, u), energies. */
static void test_state_layout(void **state) {
  mrc_net *net;
  mrc_mra *mra;
  int m1, m2, s, b, e_mra, e_k;
  size_t n, ix;
  double y[32];
  (void)state;
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_mra_create(&mra, NULL));
  assert_ok(mrc_net_add_mass(net, 1.0, 0.1, 2.0, &m1));
  assert_ok(mrc_net_add_massless(net, 0.3, &s));
  assert_ok(mrc_net_add_mass(net, 2.0, 0.2, 3.0, &m2));
  assert_ok(mrc_net_add_fixed(net, 0.0, &b));
  assert_ok(mrc_net_add_spring(net, m2, m1, 5.0, 0.0, &e_k));
  assert_ok(mrc_net_add_mra(net, m1, s, mra, 2, &e_mra));
  assert_ok(mrc_net_add_dashpot(net, s, b, 1.0, NULL));
  assert_ok(mrc_net_finalize(net));
  assert_ok(mrc_net_state_size(net, &n));
  assert_int_equal(n, 2 + 2 + 1 + 3 + 3);
  assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_X, m2, &ix));
  assert_int_equal(ix, 2);
  assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_V, m2, &ix));
  assert_int_equal(ix, 3);
  assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_X, s, &ix));
  assert_int_equal(ix, 4);
  assert_status(mrc_net_state_index(net, MRC_VAR_NODE_V, s, &ix), MRC_ERR_NODE);
  assert_status(mrc_net_state_index(net, MRC_VAR_NODE_X, b, &ix), MRC_ERR_NODE);
  assert_ok(mrc_net_state_index(net, MRC_VAR_MRA_Z, e_mra, &ix));
  assert_int_equal(ix, 6);
  assert_status(mrc_net_state_index(net, MRC_VAR_MRA_Z, e_k, &ix), MRC_ERR_ELEMENT);
  assert_ok(mrc_net_state_index(net, MRC_VAR_ENERGY, 2, &ix));
  assert_int_equal(ix, 10);
  assert_status(mrc_net_state_index(net, 42, 0, &ix), MRC_ERR_KEY);
  assert_status(mrc_net_initial_state(net, y, n - 1), MRC_ERR_RANGE);
  assert_ok(mrc_net_initial_state(net, y, n));
  assert_close(y[0], 0.1, 0, 0);
  assert_close(y[1], 2.0, 0, 0);
  assert_close(y[4], 0.3, 0, 0);
  assert_close(y[10], 0.0, 0, 0);
  {
    int count = 0, kind = -1, a = -1, bb = -1;
    assert_ok(mrc_net_mra_count(net, e_mra, &count));
    assert_int_equal(count, 2);
    assert_ok(mrc_net_element_kind(net, e_mra, &kind));
    assert_int_equal(kind, MRC_ELEMENT_MRA);
    assert_ok(mrc_net_node_kind(net, s, &kind));
    assert_int_equal(kind, MRC_NODE_MASSLESS);
    assert_ok(mrc_net_element_nodes(net, e_mra, &a, &bb));
    assert_int_equal(a, m1);
    assert_int_equal(bb, s);
  }
  mrc_net_free(net);
  mrc_mra_free(mra);
}

/* Two masses, a spring and dashpot between them and to the wall: accelerations by hand. */
static void test_rhs_by_hand(void **state) {
  mrc_net *net;
  int m1, m2, w;
  double y[8], dy[8];
  size_t n;
  (void)state;
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_mass(net, 2.0, 0.3, 1.5, &m1));
  assert_ok(mrc_net_add_mass(net, 5.0, 0.1, -0.5, &m2));
  assert_ok(mrc_net_add_fixed(net, 1.0, &w));
  assert_ok(mrc_net_add_spring(net, m1, w, 100.0, -0.5, NULL)); /* d = x1 - 1 */
  assert_ok(mrc_net_add_dashpot(net, m2, m1, 7.0, NULL));       /* d = x2 - x1 */
  assert_ok(mrc_net_finalize(net));
  assert_ok(mrc_net_state_size(net, &n));
  assert_int_equal(n, 6);
  assert_ok(mrc_net_initial_state(net, y, n));
  assert_ok(mrc_net_rhs(net, 0.0, y, dy));
  {
    const double fs = 100.0 * ((0.3 - 1.0) - (-0.5)); /* spring force, compression positive */
    const double fd = 7.0 * (-0.5 - 1.5);             /* dashpot on (m2, m1) */
    assert_close(dy[0], 1.5, 1e-15, 0);
    assert_close(dy[1], (-fs + fd) / 2.0, 1e-14, 1e-14);
    assert_close(dy[3], -fd / 5.0, 1e-14, 1e-14);
    assert_close(dy[4], fs * 1.5, 1e-14, 1e-14); /* spring power f * ddot */
    assert_close(dy[5], fd * (-2.0), 1e-14, 1e-14);
  }
  assert_status(mrc_net_rhs(NULL, 0.0, y, dy), MRC_ERR_NULL);
  assert_ok(mrc_net_rhs_callback(0.0, y, dy, net));
  mrc_net_free(net);
}

/* Chain mass -[c1]- s1 -[k2 | c2]- s2 -[c3]- wall: two massless nodes, velocities by hand. */
static void test_massless_balance(void **state) {
  mrc_net *net;
  int m, s1, s2, w;
  double y[8], dy[8], x[4], v[4], f[4];
  const double c1 = 3.0, c2 = 5.0, k2 = 40.0, c3 = 2.0, vm = 1.2;
  size_t n;
  (void)state;
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_mass(net, 1.0, 0.0, vm, &m));
  assert_ok(mrc_net_add_massless(net, 0.05, &s1));
  assert_ok(mrc_net_add_massless(net, -0.02, &s2));
  assert_ok(mrc_net_add_fixed(net, 0.0, &w));
  assert_ok(mrc_net_add_dashpot(net, m, s1, c1, NULL));
  assert_ok(mrc_net_add_spring(net, s1, s2, k2, 0.0, NULL));
  assert_ok(mrc_net_add_dashpot(net, s1, s2, c2, NULL));
  assert_ok(mrc_net_add_dashpot(net, s2, w, c3, NULL));
  assert_ok(mrc_net_finalize(net));
  assert_ok(mrc_net_state_size(net, &n));
  assert_ok(mrc_net_initial_state(net, y, n));
  assert_ok(mrc_net_rhs(net, 0.0, y, dy));
  assert_ok(mrc_net_eval(net, 0.0, y, x, v, NULL, NULL, NULL, f));
  {
    /* Balance: c1 (vm - v1) = k2 (x1 - x2) + c2 (v1 - v2) = c3 v2. Solve the 2x2 by Cramer. */
    const double fk = k2 * (0.05 + 0.02);
    const double a11 = c1 + c2, a12 = -c2, b1 = c1 * vm - fk;
    const double a21 = -c2, a22 = c2 + c3, b2 = fk;
    const double det = a11 * a22 - a12 * a21;
    const double v1 = (b1 * a22 - a12 * b2) / det, v2 = (a11 * b2 - a21 * b1) / det;
    assert_close(v[s1], v1, 1e-14, 1e-15);
    assert_close(v[s2], v2, 1e-14, 1e-15);
    assert_close(dy[2], v1, 1e-14, 1e-15);
    assert_close(dy[3], v2, 1e-14, 1e-15);
    assert_close(f[0], c1 * (vm - v1), 1e-13, 1e-14);
    assert_close(f[3], c3 * v2, 1e-13, 1e-14);
    assert_close(dy[1], -c1 * (vm - v1), 1e-13, 1e-14);
  }
  mrc_net_free(net);
}

static int ctrl_calls;
static int ctrl_half_speed(double t, size_t n, const double *x, const double *v, double *volts, void *user) {
  (void)t;
  (void)x;
  assert_int_equal(n, 2);
  ctrl_calls++;
  *volts = *(const double *)user * fabs(v[0]);
  return 0;
}
static int ctrl_abort(double t, size_t n, const double *x, const double *v, double *volts, void *user) {
  (void)t, (void)n, (void)x, (void)v, (void)user;
  *volts = 0.0;
  return -3;
}
static int ctrl_nan(double t, size_t n, const double *x, const double *v, double *volts, void *user) {
  (void)t, (void)n, (void)x, (void)v, (void)user;
  *volts = NAN;
  return 0;
}

/* The filter equation sees the commanded voltage: udot = -eta (u - v(t)). */
static void test_voltage_modes(void **state) {
  mrc_net *net;
  mrc_mra *mra;
  int m, w, e;
  double y[16], dy[16], eta, gain = 0.5;
  size_t n, iu;
  const double ts[3] = {0.0, 0.1, 0.2}, vs[3] = {0.0, 2.0, 1.0};
  (void)state;
  assert_ok(mrc_mra_create(&mra, NULL));
  assert_ok(mrc_mra_set_voltage(mra, 1.5));
  assert_ok(mrc_mra_reset(mra));
  assert_ok(mrc_mra_get(mra, MRC_MRA_ETA, &eta));
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_mass(net, 10.0, 0.0, 4.0, &m));
  assert_ok(mrc_net_add_fixed(net, 0.0, &w));
  assert_ok(mrc_net_add_mra(net, m, w, mra, 2, &e));
  assert_ok(mrc_net_finalize(net));
  assert_ok(mrc_net_state_size(net, &n));
  assert_ok(mrc_net_state_index(net, MRC_VAR_MRA_U, e, &iu));
  assert_ok(mrc_net_initial_state(net, y, n));
  assert_close(y[iu], 1.5, 0, 0); /* reset device: u starts at its commanded voltage */
  y[iu] = 0.25;
  assert_ok(mrc_net_rhs(net, 0.0, y, dy));
  assert_close(dy[iu], -eta * (0.25 - 1.5), 1e-15, 0);
  assert_ok(mrc_net_set_voltage_schedule(net, e, ts, vs, 3));
  assert_ok(mrc_net_rhs(net, 0.05, y, dy));
  assert_close(dy[iu], -eta * (0.25 - 1.0), 1e-14, 0);
  assert_ok(mrc_net_rhs(net, 0.15, y, dy));
  assert_close(dy[iu], -eta * (0.25 - 1.5), 1e-14, 0);
  assert_ok(mrc_net_rhs(net, 9.0, y, dy));
  assert_close(dy[iu], -eta * (0.25 - 1.0), 1e-14, 0);
  assert_ok(mrc_net_rhs(net, -1.0, y, dy));
  assert_close(dy[iu], -eta * (0.25 - 0.0), 1e-14, 0);
  {
    const double bad_t[2] = {0.1, 0.1}, bad_v[2] = {1.0, -1.0};
    assert_status(mrc_net_set_voltage_schedule(net, e, bad_t, vs, 2), MRC_ERR_VALUE);
    assert_status(mrc_net_set_voltage_schedule(net, e, ts, bad_v, 2), MRC_ERR_VALUE);
    assert_status(mrc_net_set_voltage_schedule(net, e, ts, vs, 0), MRC_ERR_RANGE);
  }
  assert_ok(mrc_net_set_voltage_controller(net, e, ctrl_half_speed, &gain));
  ctrl_calls = 0;
  assert_ok(mrc_net_rhs(net, 0.0, y, dy));
  assert_int_equal(ctrl_calls, 1);
  assert_close(dy[iu], -eta * (0.25 - 0.5 * 4.0), 1e-14, 0);
  assert_ok(mrc_net_set_voltage_controller(net, e, ctrl_abort, NULL));
  assert_status(mrc_net_rhs(net, 0.0, y, dy), MRC_ERR_CALLBACK);
  assert_net_msg(net, "returned -3");
  assert_ok(mrc_net_set_voltage_controller(net, e, ctrl_nan, NULL));
  assert_status(mrc_net_rhs(net, 0.0, y, dy), MRC_ERR_CALLBACK);
  assert_net_msg(net, "commanded nan V");
  assert_status(mrc_net_set_voltage(net, e, -1.0), MRC_ERR_VALUE);
  assert_ok(mrc_net_set_voltage(net, e, 0.75));
  assert_ok(mrc_net_rhs(net, 0.0, y, dy));
  assert_close(dy[iu], -eta * (0.25 - 0.75), 1e-14, 0);
  mrc_net_free(net);
  mrc_mra_free(mra);
}

/* Every value that can be set reads back as set, before and after finalisation; wrong ids and
 * kinds are refused with the right code and a message naming them. */
static void test_getters_round_trip(void **state) {
  mrc_net *net;
  mrc_mra *mra;
  int m, s, w, k, c, e, mode = -1;
  double x, v, val, st[3];
  const double s0[3] = {0.01, -0.002, 0.7}, ts[3] = {0.0, 0.01, 0.03}, vs[3] = {0.5, 2.0, 1.0};
  double tb[3], vb[3];
  size_t n = 99;
  int pass;
  (void)state;
  assert_ok(mrc_mra_create(&mra, NULL));
  assert_ok(mrc_mra_set_voltage(mra, 1.25));
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_mass(net, 12.5, 0.1, 3.0, &m));
  assert_ok(mrc_net_add_massless(net, -0.2, &s));
  assert_ok(mrc_net_add_fixed(net, 0.3, &w));
  assert_ok(mrc_net_add_spring(net, m, s, 1e4, 0.02, &k));
  assert_ok(mrc_net_add_dashpot(net, s, w, 50.0, &c));
  assert_ok(mrc_net_add_mra(net, m, w, mra, 2, &e));
  for (pass = 0; pass < 2; pass++) { /* before, then after finalisation */
    assert_ok(mrc_net_get_mass(net, m, &val));
    assert_close(val, pass ? 20.0 : 12.5, 0.0, 0.0);
    assert_ok(mrc_net_get_initial(net, m, &x, &v));
    assert_close(x, pass ? -0.05 : 0.1, 0.0, 0.0);
    assert_close(v, pass ? 4.5 : 3.0, 0.0, 0.0);
    assert_ok(mrc_net_get_initial(net, s, &x, &v));
    assert_close(x, -0.2, 0.0, 0.0);
    assert_close(v, 0.0, 0.0, 0.0);
    assert_ok(mrc_net_get_initial(net, w, &x, NULL));
    assert_close(x, 0.3, 0.0, 0.0);
    assert_ok(mrc_net_get_coef(net, k, &val));
    assert_close(val, pass ? 2e4 : 1e4, 0.0, 0.0);
    assert_ok(mrc_net_get_coef(net, c, &val));
    assert_close(val, pass ? 75.0 : 50.0, 0.0, 0.0);
    assert_ok(mrc_net_get_d0(net, k, &val));
    assert_close(val, pass ? -0.01 : 0.02, 0.0, 0.0);
    assert_ok(mrc_net_voltage_mode(net, e, &mode));
    assert_int_equal(mode, MRC_VOLTAGE_CONSTANT);
    assert_ok(mrc_net_get_voltage(net, e, &val));
    assert_close(val, pass ? 0.25 : 1.25, 0.0, 0.0); /* the device's voltage until set */
    assert_ok(mrc_net_get_mra_state(net, e, st));
    assert_close(st[2], pass ? s0[2] : 0.0, 0.0, 0.0); /* u of a device created at 0 V */
    if (pass == 0) {
      assert_ok(mrc_net_finalize(net));
      assert_ok(mrc_net_set_mass(net, m, 20.0));
      assert_ok(mrc_net_set_initial(net, m, -0.05, 4.5));
      assert_ok(mrc_net_set_coef(net, k, 2e4));
      assert_ok(mrc_net_set_coef(net, c, 75.0));
      assert_ok(mrc_net_set_d0(net, k, -0.01));
      assert_ok(mrc_net_set_voltage(net, e, 0.25));
      assert_ok(mrc_net_set_mra_state(net, e, s0));
    }
  }
  assert_close(st[0], s0[0], 0.0, 0.0);
  assert_close(st[1], s0[1], 0.0, 0.0);

  /* The spring's new d0 is the one the right-hand side uses: f = k (d - d0). */
  {
    double y[16], f[8];
    size_t ns;
    assert_ok(mrc_net_state_size(net, &ns));
    assert_ok(mrc_net_initial_state(net, y, ns));
    assert_ok(mrc_net_eval(net, 0.0, y, NULL, NULL, NULL, NULL, NULL, f));
    assert_close(f[k], 2e4 * ((-0.05 - -0.2) - -0.01), 1e-15, 0.0);
  }

  /* Schedules: count query, copy, too little room, then the controller mode. */
  assert_ok(mrc_net_set_voltage_schedule(net, e, ts, vs, 3));
  assert_ok(mrc_net_voltage_mode(net, e, &mode));
  assert_int_equal(mode, MRC_VOLTAGE_SCHEDULE);
  assert_ok(mrc_net_get_voltage_schedule(net, e, NULL, NULL, 0, &n));
  assert_int_equal(n, 3);
  n = 0;
  assert_status(mrc_net_get_voltage_schedule(net, e, tb, vb, 2, &n), MRC_ERR_RANGE);
  assert_int_equal(n, 3);
  assert_net_msg(net, "has 3 points");
  assert_ok(mrc_net_get_voltage_schedule(net, e, tb, vb, 3, &n));
  for (pass = 0; pass < 3; pass++) {
    assert_close(tb[pass], ts[pass], 0.0, 0.0);
    assert_close(vb[pass], vs[pass], 0.0, 0.0);
  }
  assert_status(mrc_net_get_voltage(net, e, &val), MRC_ERR_STATE);
  assert_net_msg(net, "is a schedule, not a constant");
  assert_ok(mrc_net_set_voltage_controller(net, e, ctrl_abort, NULL));
  assert_ok(mrc_net_voltage_mode(net, e, &mode));
  assert_int_equal(mode, MRC_VOLTAGE_CONTROLLER);
  assert_status(mrc_net_get_voltage_schedule(net, e, tb, vb, 3, &n), MRC_ERR_STATE);
  assert_net_msg(net, "is a controller, not a schedule");

  /* Wrong ids and kinds. */
  assert_status(mrc_net_get_mass(net, s, &val), MRC_ERR_NODE);
  assert_net_msg(net, "node 1 is massless, not a mass");
  assert_status(mrc_net_get_mass(net, 7, &val), MRC_ERR_NODE);
  assert_net_msg(net, "node 7 does not exist");
  assert_status(mrc_net_get_initial(net, -1, &x, &v), MRC_ERR_NODE);
  assert_status(mrc_net_get_coef(net, e, &val), MRC_ERR_ELEMENT);
  assert_net_msg(net, "element 2 is an MRA");
  assert_status(mrc_net_get_coef(net, 3, &val), MRC_ERR_ELEMENT);
  assert_status(mrc_net_get_d0(net, c, &val), MRC_ERR_ELEMENT);
  assert_net_msg(net, "element 1 is a dashpot, not a spring");
  assert_status(mrc_net_set_d0(net, c, 0.0), MRC_ERR_ELEMENT);
  assert_status(mrc_net_set_d0(net, k, NAN), MRC_ERR_COEF);
  assert_ok(mrc_net_get_d0(net, k, &val));
  assert_close(val, -0.01, 0.0, 0.0); /* unchanged by the refusal */
  assert_status(mrc_net_voltage_mode(net, k, &mode), MRC_ERR_ELEMENT);
  assert_net_msg(net, "element 0 is a spring, not an MRA");
  assert_status(mrc_net_get_voltage(net, c, &val), MRC_ERR_ELEMENT);
  assert_status(mrc_net_get_mra_state(net, k, st), MRC_ERR_ELEMENT);
  assert_status(mrc_net_get_voltage_schedule(net, e, tb, vb, 3, NULL), MRC_ERR_NULL);
  assert_status(mrc_net_get_mass(net, m, NULL), MRC_ERR_NULL);
  assert_status(mrc_net_get_coef(NULL, k, &val), MRC_ERR_NULL);
  assert_status(mrc_net_set_d0(NULL, k, 0.0), MRC_ERR_NULL);
  mrc_net_free(net);
  mrc_mra_free(mra);
}

/* The element force is count x the device force from the model-exchange call. */
static void test_mra_element_force(void **state) {
  mrc_net *net;
  mrc_mra *mra;
  int m, w, e;
  double y[16], dy[16], f[2], fdev, sdev[3], ddev[3];
  size_t n, is;
  (void)state;
  assert_ok(mrc_mra_create(&mra, NULL));
  assert_ok(mrc_mra_set_voltage(mra, 2.25));
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_mass(net, 873.0, 0.12, 7.0, &m));
  assert_ok(mrc_net_add_fixed(net, 0.0, &w));
  assert_ok(mrc_net_add_mra(net, m, w, mra, 3, &e));
  assert_ok(mrc_net_finalize(net));
  assert_ok(mrc_net_state_size(net, &n));
  assert_ok(mrc_net_state_index(net, MRC_VAR_MRA_Y, e, &is));
  assert_ok(mrc_net_initial_state(net, y, n));
  {
    const double bad_z[3] = {0.0, NAN, 0.0}, bad_u[3] = {0.0, 0.0, -0.5};
    assert_status(mrc_net_set_mra_state(net, e, bad_z), MRC_ERR_VALUE);
    assert_net_msg(net, "MRA element 0: state z = nan is not finite");
    assert_status(mrc_net_set_mra_state(net, e, bad_u), MRC_ERR_VALUE);
    assert_net_msg(net, "MRA element 0: state u = -0.5 V");
  }
  y[is] = 0.01;
  y[is + 1] = 0.004;
  y[is + 2] = 1.1;
  assert_ok(mrc_net_rhs(net, 0.0, y, dy));
  assert_ok(mrc_net_eval(net, 0.0, y, NULL, NULL, NULL, NULL, NULL, f));
  memcpy(sdev, y + is, sizeof sdev);
  assert_ok(mrc_mra_force(mra, sdev, 0.12, 7.0, &fdev));
  assert_ok(mrc_mra_derivs(mra, sdev, 0.12, 7.0, ddev));
  assert_close(f[e], 3.0 * fdev, 1e-14, 0);
  assert_close(dy[1], -3.0 * fdev / 873.0, 1e-14, 0);
  assert_close(dy[is], ddev[0], 1e-14, 0);
  assert_close(dy[is + 1], ddev[1], 1e-14, 0);
  assert_close(dy[is + 2], ddev[2], 1e-14, 0);
  mrc_net_free(net);
  mrc_mra_free(mra);
}

/* A controller that calls back into its own network: the calls that would evaluate or change the
 * network under the running evaluation are refused with MRC_ERR_STATE, reads still work, and the
 * run is exactly the one without those calls. (Before the busy flag the nested calls overwrote the
 * work arrays the outer evaluation was reading and changed the spring under the run, status OK.) */
typedef struct reentry {
  mrc_net *net;
  double y[16], dy[16];
  int meddle, calls, refused, reads_ok, named;
} reentry;

static int ctrl_reentrant(double t, size_t n, const double *x, const double *v, double *volts, void *user) {
  reentry *r = (reentry *)user;
  (void)n, (void)x;
  r->calls++;
  if (r->meddle) {
    double k = 0.0;
    r->refused += mrc_net_rhs(r->net, t, r->y, r->dy) == MRC_ERR_STATE;
    r->named += strstr(mrc_net_errmsg(r->net), "mrc_net_rhs called from inside a callback of this network") != NULL;
    r->refused += mrc_net_set_coef(r->net, 0, 1.0) == MRC_ERR_STATE;
    r->refused += mrc_net_eval(r->net, t, r->y, NULL, NULL, NULL, NULL, NULL, NULL) == MRC_ERR_STATE;
    r->refused += mrc_net_set_voltage(r->net, 2, 0.0) == MRC_ERR_STATE;
    r->refused += mrc_net_rhs_callback(t, r->y, r->dy, r->net) == MRC_ERR_STATE;
    r->reads_ok += mrc_net_get_mra_param(r->net, 2, MRC_MRA_C0A, &k) == MRC_OK;
  }
  *volts = 0.5 * fabs(v[1]);
  return 0;
}

static double reentry_run(int meddle, reentry *r) {
  mrc_sim_options so;
  mrc_result *res = NULL;
  double crush = 0.0;
  size_t n;
  int e, mass;
  memset(r, 0, sizeof *r);
  r->meddle = meddle;
  assert_ok(mrc_model_build(MRC_MODEL_1DOF_INTEGRATED, NULL, NULL, &r->net));
  assert_ok(mrc_model_role_id(MRC_MODEL_1DOF_INTEGRATED, MRC_ROLE_MRA, &e));
  assert_ok(mrc_model_role_id(MRC_MODEL_1DOF_INTEGRATED, MRC_ROLE_FRONT, &mass));
  assert_ok(mrc_net_set_voltage_controller(r->net, e, ctrl_reentrant, r));
  assert_ok(mrc_net_state_size(r->net, &n));
  assert_ok(mrc_net_initial_state(r->net, r->y, n)); /* the state the meddling calls pass: t = 0 */
  assert_ok(mrc_sim_options_init(&so, sizeof so));
  so.t_end = 0.15;
  so.sample_dt = 0.0;
  so.peaks = (int64_t)1 << MRC_PEAK_NODE_MAX_X;
  assert_ok(mrc_sim_run(r->net, &so, &res));
  assert_ok(mrc_result_peak(res, MRC_PEAK_NODE_MAX_X, mass, &crush, NULL));
  mrc_result_free(res);
  /* outside the callback the network is usable again */
  assert_ok(mrc_net_rhs(r->net, 0.0, r->y, r->dy));
  mrc_net_free(r->net);
  return crush;
}

static void test_callback_cannot_reenter(void **state) {
  reentry plain, meddling;
  const double crush = reentry_run(0, &plain);
  const double crush_meddled = reentry_run(1, &meddling);
  (void)state;
  assert_int_equal(meddling.calls, plain.calls);
  assert_int_equal(meddling.refused, 5 * meddling.calls);
  assert_int_equal(meddling.reads_ok, meddling.calls);
  assert_int_equal(meddling.named, meddling.calls);
  assert_close(crush_meddled, crush, 0.0, 0.0);
}

/* Force balance at every massless node of a random tree with extra cross links (fill): the sum of
 * the element forces on a massless node is zero, whatever the numbering. */
static void test_massless_tree_balance(void **state) {
  enum { NS = 60 };
  mrc_net *net;
  int ids[NS + 2], i, mass, wall;
  double y[512], dy[512], f[512], sum[NS + 2], scale = 0.0;
  unsigned rs = 99u;
  int ne = 0, ea[512], eb[512];
  size_t n;
  (void)state;
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_mass(net, 50.0, 0.0, 3.0, &mass));
  assert_ok(mrc_net_add_fixed(net, 0.0, &wall));
  for (i = 0; i < NS; i++) assert_ok(mrc_net_add_massless(net, 0.001 * (i % 5), &ids[i]));
  for (i = 0; i < NS; i++) {
    int a, k;
    rs = rs * 1103515245u + 12345u;
    a = i == 0 ? mass : ids[(int)((rs >> 8) % (unsigned)i)];
    k = (int)((rs >> 20) % 3u);
    ea[ne] = a, eb[ne++] = ids[i];
    assert_ok(mrc_net_add_dashpot(net, a, ids[i], 10.0 + 5.0 * k, NULL));
    ea[ne] = a, eb[ne++] = ids[i];
    assert_ok(mrc_net_add_spring(net, a, ids[i], 1e3 * (1 + k), 0.0, NULL));
    if (i % 6 == 5) { /* to the wall and across, so the system fills */
      ea[ne] = ids[i], eb[ne++] = wall;
      assert_ok(mrc_net_add_dashpot(net, ids[i], wall, 7.0, NULL));
      ea[ne] = ids[i], eb[ne++] = ids[i / 2];
      assert_ok(mrc_net_add_dashpot(net, ids[i], ids[i / 2], 3.0, NULL));
    }
  }
  assert_ok(mrc_net_finalize(net));
  assert_ok(mrc_net_state_size(net, &n));
  assert_ok(mrc_net_initial_state(net, y, n));
  assert_ok(mrc_net_rhs(net, 0.0, y, dy));
  assert_ok(mrc_net_eval(net, 0.0, y, NULL, NULL, NULL, NULL, NULL, f));
  memset(sum, 0, sizeof sum);
  for (i = 0; i < ne; i++) {
    sum[ea[i]] -= f[i];
    sum[eb[i]] += f[i];
    scale = fmax(scale, fabs(f[i]));
  }
  assert_gt(scale, 1.0);
  for (i = 0; i < NS; i++) assert_close(sum[ids[i]], 0.0, 0.0, 1e-12 * scale);
  mrc_net_free(net);
}

/* A non-finite state is refused naming its index, and finite values that overflow are an error,
 * never OK with inf or NaN in the outputs; the integrators' entry leaves screening to them. */
static void test_nonfinite_state_and_overflow(void **state) {
  mrc_net *net;
  mrc_mra *mra;
  int m, w, e;
  double y[16], dy[16], f[4];
  size_t n, iz;
  (void)state;
  assert_ok(mrc_mra_create(&mra, NULL));
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_mass(net, 10.0, 0.01, 4.0, &m));
  assert_ok(mrc_net_add_fixed(net, 0.0, &w));
  assert_ok(mrc_net_add_mra(net, m, w, mra, 1, &e));
  assert_ok(mrc_net_finalize(net));
  assert_ok(mrc_net_state_size(net, &n));
  assert_ok(mrc_net_state_index(net, MRC_VAR_MRA_Z, e, &iz));
  assert_ok(mrc_net_initial_state(net, y, n));
  y[1] = NAN;
  assert_status(mrc_net_rhs(net, 0.0, y, dy), MRC_ERR_VALUE);
  assert_net_msg(net, "y[1] (v of node 0) = nan");
  assert_status(mrc_net_eval(net, 0.0, y, NULL, NULL, NULL, NULL, NULL, f), MRC_ERR_VALUE);
  assert_net_msg(net, "mrc_net_eval: y[1]");
  assert_ok(mrc_net_rhs_callback(0.0, y, dy, net)); /* the integrator sees the NaN itself */
  y[1] = 4.0;
  y[iz + 1] = INFINITY; /* the filtered voltage u, named as such */
  assert_status(mrc_net_rhs(net, 0.0, y, dy), MRC_ERR_VALUE);
  assert_net_msg(net, "(u of MRA element 0) = inf");
  y[iz + 1] = 0.0;
  assert_ok(mrc_net_rhs(net, 0.0, y, dy));
  /* c0a = DBL_MAX: c = c0 c1/(c0 + c1) overflows */
  assert_ok(mrc_net_set_mra_param(net, e, MRC_MRA_C0A, DBL_MAX));
  assert_status(mrc_net_rhs(net, 0.0, y, dy), MRC_ERR_VALUE);
  assert_net_msg(net, "overflows");
  assert_status(mrc_net_eval(net, 0.0, y, NULL, NULL, NULL, NULL, NULL, f), MRC_ERR_VALUE);
  assert_net_msg(net, "of element 0");
  assert_ok(mrc_net_set_mra_param(net, e, MRC_MRA_C0A, 2100.0));
  assert_ok(mrc_net_rhs(net, 0.0, y, dy));
  /* finite forces on a tiny (normal) mass: the acceleration overflows, and eval says so */
  assert_ok(mrc_net_set_mass(net, m, 1e-308));
  y[0] = 1e10;
  assert_status(mrc_net_eval(net, 0.0, y, NULL, NULL, NULL, NULL, NULL, f), MRC_ERR_VALUE);
  assert_net_msg(net, "the acceleration of node 0");
  assert_status(mrc_net_rhs(net, 0.0, y, dy), MRC_ERR_VALUE);
  mrc_net_free(net);
  mrc_mra_free(mra);
}

/* The floating-node message says what is really missing: an MRA with c0a = 0 has c = 0 at u = 0,
 * so it is no damping path (the message used to suggest "dashpot c > 0 or MRA"). */
static void test_floating_reason(void **state) {
  mrc_net *net;
  mrc_mra *mra;
  int m, s, w, s2;
  (void)state;
  assert_ok(mrc_mra_create(&mra, NULL));
  assert_ok(mrc_mra_set(mra, MRC_MRA_C0A, 0.0));
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_mass(net, 1.0, 0.0, 1.0, &m));
  assert_ok(mrc_net_add_massless(net, 0.0, &s));
  assert_ok(mrc_net_add_massless(net, 0.0, &s2));
  assert_ok(mrc_net_add_fixed(net, 0.0, &w));
  assert_ok(mrc_net_add_mra(net, m, s, mra, 2, NULL));       /* element 0 */
  assert_ok(mrc_net_add_spring(net, s, w, 1e3, 0.0, NULL));  /* element 1 */
  assert_ok(mrc_net_add_dashpot(net, s, w, 0.0, NULL));      /* element 2 */
  assert_ok(mrc_net_add_dashpot(net, s, s2, 4.0, NULL));     /* element 3: to another floating node */
  assert_status(mrc_net_finalize(net), MRC_ERR_FLOATING);
  assert_net_msg(net, "massless node 1 (its velocity is undetermined)");
  assert_net_msg(net, "MRA 0 has c0a = 0 (needs c0a, c1a > 0)");
  assert_net_msg(net, "dashpot 2 has c = 0");
  assert_net_msg(net, "dashpot 3 leads to node 2, also undamped");
  mrc_net_free(net);
  mrc_mra_free(mra);
}

/* Counting allocator: all memory goes through it, and the RHS allocates nothing. */
typedef struct counter {
  int allocs, frees;
} counter;
static void *count_alloc(void *ctx, size_t size) {
  ((counter *)ctx)->allocs++;
  return malloc(size);
}
static void count_free(void *ctx, void *p) {
  if (p != NULL) ((counter *)ctx)->frees++;
  free(p);
}

static void test_allocator(void **state) {
  counter c = {0, 0};
  mrc_allocator a;
  mrc_net *net;
  mrc_mra *mra;
  int m, s, w, i, before;
  double y[16], dy[16];
  size_t n;
  (void)state;
  a.alloc = count_alloc;
  a.free = count_free;
  a.ctx = &c;
  assert_ok(mrc_mra_create(&mra, NULL));
  assert_ok(mrc_net_create(&net, &a));
  assert_ok(mrc_net_add_mass(net, 1.0, 0.0, 1.0, &m));
  assert_ok(mrc_net_add_massless(net, 0.0, &s));
  assert_ok(mrc_net_add_fixed(net, 0.0, &w));
  assert_ok(mrc_net_add_mra(net, m, s, mra, 2, NULL));
  assert_ok(mrc_net_add_dashpot(net, s, w, 10.0, NULL));
  assert_ok(mrc_net_add_spring(net, s, w, 10.0, 0.0, NULL));
  assert_ok(mrc_net_finalize(net));
  assert_ok(mrc_net_state_size(net, &n));
  assert_ok(mrc_net_initial_state(net, y, n));
  before = c.allocs;
  for (i = 0; i < 1000; i++) assert_ok(mrc_net_rhs(net, 1e-4 * i, y, dy));
  assert_int_equal(c.allocs, before);
  assert_int_not_equal(c.allocs, 0);
  mrc_net_free(net);
  assert_int_equal(c.allocs, c.frees);
  mrc_mra_free(mra);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_builder_errors),   cmocka_unit_test(test_state_layout),
      cmocka_unit_test(test_rhs_by_hand),      cmocka_unit_test(test_massless_balance),
      cmocka_unit_test(test_voltage_modes),    cmocka_unit_test(test_mra_element_force),
      cmocka_unit_test(test_allocator),        cmocka_unit_test(test_callback_cannot_reenter),
      cmocka_unit_test(test_massless_tree_balance), cmocka_unit_test(test_getters_round_trip),
      cmocka_unit_test(test_nonfinite_state_and_overflow), cmocka_unit_test(test_floating_reason),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
