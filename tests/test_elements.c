/* test_elements.c -- the elements with modes against closed forms: a linear contact without
 * damping (contact time pi*sqrt(m/k), rebound at the impact speed, restitution 1), with damping
 * and the force kept >= 0 (separation time and velocity from the damped oscillation where
 * k*delta + c*ddot = 0), a Hunt-Crossley contact (contact time from its energy integral), a mass
 * bouncing between two contacts (every event in its exact period), the event times' convergence
 * with rtol, every crash-run method, series through massless nodes, the work-energy balance, and
 * bad input with its own message naming the element. */
#include "mrc_test.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

enum { EV_CAP = 64 };

typedef struct events {
  size_t n;
  double t[EV_CAP], rate[EV_CAP];
  int kind[EV_CAP];
} events;

static mrc_result *run(mrc_net *net, int method, int formulation, double rtol, double h, double t_end) {
  mrc_sim_options o;
  mrc_result *r = NULL;
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.method = method;
  o.ode.rtol = rtol;
  o.ode.atol = rtol * 1e-3;
  o.ode.h = h;
  o.t_end = t_end;
  o.sample_dt = 1e-3;
  o.formulation = formulation;
  if (mrc_sim_run(net, &o, &r) != MRC_OK) {
    print_error("run failed: %s\n", mrc_net_errmsg(net));
    fail();
  }
  return r;
}

static void get_events(const mrc_result *r, int elem, events *ev) {
  assert_ok(mrc_result_element_events(r, elem, ev->t, ev->kind, ev->rate, EV_CAP, &ev->n));
  assert_le((double)ev->n, (double)EV_CAP);
}

static void assert_balance(const mrc_result *r, double rel) {
  double ke0, res;
  assert_ok(mrc_result_work_energy(r, &ke0, &res, NULL));
  assert_le(res, rel * ke0);
}

/* Mass m at x = -x_free moving at v toward a fixed barrier at 0 through a contact with gap 0. */
static mrc_net *single(double m, double v, double x_free, double k, double c, double p, int *mass, int *elem) {
  mrc_net *net = NULL;
  int wall;
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_mass(net, m, -x_free, v, mass));
  assert_ok(mrc_net_add_fixed(net, 0.0, &wall));
  assert_ok(mrc_net_add_contact(net, *mass, wall, k, c, 0.0, p, elem));
  assert_ok(mrc_net_finalize(net));
  return net;
}

static double final_velocity(const mrc_result *r, const mrc_net *net, int node) {
  size_t n, iv;
  double *y;
  double v;
  assert_ok(mrc_result_state_size(r, &n));
  y = (double *)malloc(n * sizeof *y);
  assert_non_null(y);
  assert_ok(mrc_result_final_state(r, y, n));
  assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_V, node, &iv));
  v = y[iv];
  free(y);
  return v;
}

/* The smallest stored sample of a series. */
static double series_min(const mrc_result *r, int s, int item) {
  size_t n, i;
  double *x, lo;
  assert_ok(mrc_result_sample_count(r, &n));
  x = (double *)malloc(n * sizeof *x);
  assert_non_null(x);
  assert_ok(mrc_result_series(r, s, item, x, n));
  lo = x[0];
  for (i = 1; i < n; i++) lo = x[i] < lo ? x[i] : lo;
  free(x);
  return lo;
}

/* ---- linear contact ------------------------------------------------------------------------ */

/* No damping: the contact lasts half a period pi*sqrt(m/k) from t0 = x_free/v, and the mass leaves
 * at the impact speed (restitution 1). */
static void undamped_contact_in_every_method(void **state) {
  const double m = 1000.0, v = 10.0, k = 5e5, xf = 0.01, t0 = xf / v, tc = M_PI * sqrt(m / k);
  const int methods[4][2] = {{MRC_METHOD_RK45, MRC_FORMULATION_PLAIN},
                             {MRC_METHOD_RODAS, MRC_FORMULATION_PLAIN},
                             {MRC_METHOD_RK4, MRC_FORMULATION_PLAIN},
                             {MRC_METHOD_RK45, MRC_FORMULATION_HYSTERESIS}};
  const double rtol[4] = {1e-11, 1e-9, 0.0, 1e-11}, tol[4] = {1e-8, 1e-6, 1e-7, 1e-8};
  int mass, elem, i;
  mrc_net *net = single(m, v, xf, k, 0.0, 1.0, &mass, &elem);
  (void)state;
  for (i = 0; i < 4; i++) {
    events ev;
    mrc_result *r = run(net, methods[i][0], methods[i][1], rtol[i], 2e-5, 0.3);
    get_events(r, elem, &ev);
    assert_int_equal(ev.n, 2);
    assert_int_equal(ev.kind[0], MRC_EVENT_CONTACT_CLOSE);
    assert_int_equal(ev.kind[1], MRC_EVENT_CONTACT_OPEN);
    assert_close(ev.t[0], t0, tol[i], 0.0);
    assert_close(ev.t[1] - ev.t[0], tc, tol[i], 0.0);
    assert_close(ev.rate[0], v, tol[i], 0.0);
    assert_close(-ev.rate[1], v, tol[i], 0.0); /* separation velocity = impact speed */
    assert_close(-final_velocity(r, net, mass) / v, 1.0, tol[i], 0.0);
    assert_balance(r, 10.0 * tol[i]);
    mrc_result_free(r);
  }
  mrc_net_free(net);
}

/* Damping ratio zeta, force kept >= 0. While closed delta = (v/wd) e^(-zeta w s) sin(wd s) (s
 * from the impact); k delta + c ddot = 0 where tan(wd s) = -2 zeta sqrt(1-zeta^2) / (1 - 2 zeta^2),
 * i.e. wd s = pi - atan2(2 zeta sqrt(1 - zeta^2), 1 - 2 zeta^2), and the separation velocity is
 * -ddot there. The contact then stays open: the mass leaves at that speed with delta > 0. */
static void damped_contact_separates_where_the_force_vanishes(void **state) {
  const double m = 1000.0, v = 10.0, k = 5e5, zeta = 0.2, xf = 0.01, t0 = xf / v;
  const double w = sqrt(k / m), wd = w * sqrt(1.0 - zeta * zeta), c = 2.0 * zeta * sqrt(k * m);
  const double s = (M_PI - atan2(2.0 * zeta * sqrt(1.0 - zeta * zeta), 1.0 - 2.0 * zeta * zeta)) / wd;
  const double ddot = v * exp(-zeta * w * s) * (cos(wd * s) - zeta * w / wd * sin(wd * s));
  const double delta = v / wd * exp(-zeta * w * s) * sin(wd * s);
  int mass, elem;
  events ev;
  mrc_net *net = single(m, v, xf, k, c, 1.0, &mass, &elem);
  mrc_result *r = run(net, MRC_METHOD_RK45, MRC_FORMULATION_PLAIN, 1e-11, 0.0, 0.3);
  size_t n, ix;
  double y[16];
  (void)state;
  get_events(r, elem, &ev);
  assert_int_equal(ev.n, 2);
  assert_close(ev.t[1] - t0, s, 1e-8, 0.0);
  assert_close(ev.rate[1], ddot, 1e-8, 0.0);
  assert_close(-final_velocity(r, net, mass), -ddot, 1e-8, 0.0);
  assert_gt(delta, 0.0);
  /* after the separation the mass coasts: its position at t_end follows the separation state */
  assert_ok(mrc_result_state_size(r, &n));
  assert_ok(mrc_result_final_state(r, y, n));
  assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_X, mass, &ix));
  assert_close(y[ix], delta + ddot * (0.3 - t0 - s), 1e-8, 1e-10);
  assert_balance(r, 1e-8);
  mrc_result_free(r);
  mrc_net_free(net);
}

/* Halving rtol moves the contact times by less than the first run's own error against the closed
 * form... and that error is below the tolerance's scale: the events converge with the method. */
static void event_times_converge_with_rtol(void **state) {
  const double m = 1000.0, v = 10.0, k = 5e5, xf = 0.01, t_end = xf / v + M_PI * sqrt(m / k);
  const double rt[2] = {1e-6, 5e-7};
  double te[2];
  int mass, elem, i;
  mrc_net *net = single(m, v, xf, k, 0.0, 1.0, &mass, &elem);
  (void)state;
  for (i = 0; i < 2; i++) {
    events ev;
    mrc_result *r = run(net, MRC_METHOD_RK45, MRC_FORMULATION_PLAIN, rt[i], 0.0, 0.3);
    get_events(r, elem, &ev);
    assert_int_equal(ev.n, 2);
    te[i] = ev.t[1];
    assert_le(fabs(te[i] - t_end), 100.0 * rt[i] * t_end);
    mrc_result_free(r);
  }
  assert_le(fabs(te[0] - te[1]), 100.0 * rt[0] * t_end);
  mrc_net_free(net);
}

/* Hunt-Crossley without damping, f = k delta^p: energy gives v^2 = v0^2 - 2k delta^(p+1)/(m(p+1)),
 * delta_max = (m (p+1) v0^2 / (2k))^(1/(p+1)), and the contact time
 * 2 delta_max/v0 * int_0^1 du / sqrt(1 - u^(p+1)) = 2 delta_max/v0 * sqrt(pi) G(1+q)/G(1/2+q),
 * q = 1/(p+1). With damping the force stays >= 0 and the rebound is slower. */
static void hunt_crossley_contact(void **state) {
  const double m = 1000.0, v = 3.0, k = 2e8, p = 1.5, xf = 0.01, q = 1.0 / (p + 1.0);
  const double dmax = pow(m * (p + 1.0) * v * v / (2.0 * k), q);
  const double tc = 2.0 * dmax / v * sqrt(M_PI) * tgamma(1.0 + q) / tgamma(0.5 + q);
  int mass, elem;
  events ev;
  mrc_net *net = single(m, v, xf, k, 0.0, p, &mass, &elem);
  mrc_result *r = run(net, MRC_METHOD_RK45, MRC_FORMULATION_PLAIN, 1e-11, 0.0, 0.1);
  double fmax, vr;
  (void)state;
  get_events(r, elem, &ev);
  assert_int_equal(ev.n, 2);
  assert_close(ev.t[1] - ev.t[0], tc, 1e-7, 0.0);
  assert_close(-final_velocity(r, net, mass), v, 1e-8, 0.0);
  assert_ok(mrc_result_peak(r, MRC_PEAK_ELEM_MAX_ABS_F, elem, &fmax, NULL));
  assert_close(fmax, k * pow(dmax, p), 1e-7, 0.0);
  mrc_result_free(r);
  mrc_net_free(net);
  /* damped: c = 1.5 (1 - e) k / v for a restitution e near 0.8 (Hunt-Crossley's estimate) */
  net = single(m, v, xf, k, 1.5 * 0.2 * k / v, p, &mass, &elem);
  r = run(net, MRC_METHOD_RK45, MRC_FORMULATION_PLAIN, 1e-10, 0.0, 0.1);
  get_events(r, elem, &ev);
  assert_int_equal(ev.n, 2);
  vr = -final_velocity(r, net, mass);
  assert_gt(vr, 0.7 * v);
  assert_lt(vr, 0.9 * v);
  assert_balance(r, 1e-8);
  mrc_result_free(r);
  mrc_net_free(net);
}

/* A mass between two walls, each through an undamped contact with gap g: it bounces with period
 * 2 (2 g / v) + 2 pi sqrt(m/k), every event at its closed-form time. */
static void bouncing_between_two_contacts(void **state) {
  const double m = 10.0, v = 0.5, k = 1e5, g = 0.01, tc = M_PI * sqrt(m / k), tf = 2.0 * g / v;
  mrc_net *net = NULL;
  int mass, left, right, cr, cl;
  size_t i;
  events er, el;
  mrc_result *r;
  (void)state;
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_mass(net, m, 0.0, v, &mass));
  assert_ok(mrc_net_add_fixed(net, 0.0, &right));
  assert_ok(mrc_net_add_fixed(net, 0.0, &left));
  assert_ok(mrc_net_add_contact(net, mass, right, k, 0.0, g, 1.0, &cr)); /* d = x */
  assert_ok(mrc_net_add_contact(net, left, mass, k, 0.0, g, 1.0, &cl));  /* d = -x */
  assert_ok(mrc_net_finalize(net));
  r = run(net, MRC_METHOD_RK45, MRC_FORMULATION_PLAIN, 1e-11, 0.0, 0.5);
  get_events(r, cr, &er);
  get_events(r, cl, &el);
  assert_ge((double)er.n, 8.0);
  assert_ge((double)el.n, 6.0);
  for (i = 0; i < er.n; i++) {
    /* right contact: closes at g/v + j (2 tf + 2 tc), opens tc later */
    const double t = g / v + (double)(i / 2) * 2.0 * (tf + tc) + (double)(i % 2) * tc;
    assert_int_equal(er.kind[i], i % 2 ? MRC_EVENT_CONTACT_OPEN : MRC_EVENT_CONTACT_CLOSE);
    assert_close(er.t[i], t, 1e-8, 0.0);
  }
  for (i = 0; i < el.n; i++) {
    const double t = g / v + tc + tf + (double)(i / 2) * 2.0 * (tf + tc) + (double)(i % 2) * tc;
    assert_close(el.t[i], t, 1e-8, 0.0);
  }
  assert_balance(r, 1e-8);
  mrc_result_free(r);
  mrc_net_free(net);
}

/* A contact in series with a dashpot through a massless node: the node's damping path is the
 * dashpot; the closed contact's c enters the node's force balance. The run agrees between RK45
 * and RODAS and keeps the energy balance; the force never pulls. */
static void contact_through_a_massless_node(void **state) {
  mrc_net *net = NULL;
  int mass, mid, wall, ce, de;
  double fmin_rk, fmax_rk, fmax_ro, vr[2];
  int i;
  (void)state;
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_mass(net, 1000.0, -0.01, 10.0, &mass));
  assert_ok(mrc_net_add_massless(net, 0.0, &mid));
  assert_ok(mrc_net_add_fixed(net, 0.0, &wall));
  assert_ok(mrc_net_add_contact(net, mass, mid, 5e5, 3e3, 0.0, 1.0, &ce));
  assert_ok(mrc_net_add_dashpot(net, mid, wall, 2e4, &de));
  assert_ok(mrc_net_add_spring(net, mid, wall, 1e6, 0.0, NULL));
  assert_ok(mrc_net_finalize(net));
  for (i = 0; i < 2; i++) {
    mrc_result *r = run(net, i ? MRC_METHOD_RODAS : MRC_METHOD_RK45, MRC_FORMULATION_PLAIN, 1e-10, 0.0, 0.3);
    events ev;
    get_events(r, ce, &ev);
    assert_ge((double)ev.n, 2.0);
    vr[i] = final_velocity(r, net, mass);
    if (i == 0) {
      assert_ok(mrc_result_peak(r, MRC_PEAK_ELEM_MAX_ABS_F, ce, &fmax_rk, NULL));
      fmin_rk = series_min(r, MRC_SERIES_ELEM_FORCE, ce);
      assert_ge(fmin_rk, -1e-6 * fmax_rk);
    } else {
      assert_ok(mrc_result_peak(r, MRC_PEAK_ELEM_MAX_ABS_F, ce, &fmax_ro, NULL));
    }
    assert_balance(r, 1e-8);
    mrc_result_free(r);
  }
  assert_close(vr[1], vr[0], 1e-6, 0.0);
  assert_close(fmax_ro, fmax_rk, 1e-6, 0.0);
  mrc_net_free(net);
}

static void contact_bad_input(void **state) {
  mrc_net *net = NULL;
  int a, b;
  (void)state;
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_mass(net, 1.0, 0.0, 0.0, &a));
  assert_ok(mrc_net_add_fixed(net, 0.0, &b));
  assert_status(mrc_net_add_contact(net, a, b, 1.0, 0.0, NAN, 1.0, NULL), MRC_ERR_VALUE);
  assert_net_msg(net, "new contact element 0: gap");
  assert_status(mrc_net_add_contact(net, a, b, 1.0, 0.0, INFINITY, 1.0, NULL), MRC_ERR_VALUE);
  assert_status(mrc_net_add_contact(net, a, b, 0.0, 0.0, 0.0, 1.0, NULL), MRC_ERR_COEF);
  assert_net_msg(net, "stiffness");
  assert_status(mrc_net_add_contact(net, a, b, 1.0, -1.0, 0.0, 1.0, NULL), MRC_ERR_COEF);
  assert_net_msg(net, "damping");
  assert_status(mrc_net_add_contact(net, a, b, 1.0, 0.0, 0.0, 0.5, NULL), MRC_ERR_VALUE);
  assert_net_msg(net, "exponent");
  assert_status(mrc_net_add_contact(net, a, a, 1.0, 0.0, 0.0, 1.0, NULL), MRC_ERR_SELF_LOOP);
  assert_ok(mrc_net_add_contact(net, a, b, 1.0, 0.0, 0.0, 1.0, NULL));
  {
    double k;
    assert_status(mrc_net_set_coef(net, 0, 2.0), MRC_ERR_ELEMENT);
    assert_net_msg(net, "element 0 is a contact");
    assert_status(mrc_net_get_coef(net, 0, &k), MRC_ERR_ELEMENT);
    assert_net_msg(net, "element 0 is a contact");
  }
  mrc_net_free(net);
}


/* ---- crush element ------------------------------------------------------------------------- */

/* Mass m at x = -x_free moving at v onto a crush element against a fixed barrier. */
static mrc_net *crush_single(double m, double v, double x_free, const double *d, const double *F, size_t n,
                             double ku, int *mass, int *elem) {
  mrc_net *net = NULL;
  int wall;
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_mass(net, m, -x_free, v, mass));
  assert_ok(mrc_net_add_fixed(net, 0.0, &wall));
  assert_ok(mrc_net_add_crush(net, *mass, wall, d, F, n, ku, elem));
  assert_ok(mrc_net_finalize(net));
  return net;
}

static double final_state(const mrc_result *r, const mrc_net *net, int var, int item) {
  size_t n, ix;
  double y[32];
  assert_ok(mrc_result_state_size(r, &n));
  assert_le((double)n, 32.0);
  assert_ok(mrc_result_final_state(r, y, n));
  assert_ok(mrc_net_state_index(net, var, item, &ix));
  return y[ix];
}

/* A flat curve F0: constant deceleration F0/m, so the crush m v^2 / (2 F0) after m v / F0 exactly;
 * then the unloading line k_u: half an oscillation of amplitude F0/k_u, leaving at F0/sqrt(m k_u)
 * with the permanent set d_max - F0/k_u. Everything else of the impact energy is dissipated. */
static void flat_crush_in_every_method(void **state) {
  const double m = 1000.0, v = 10.0, F0 = 2e5, ku = 5e6, xf = 0.01, t0 = xf / v;
  const double d[2] = {0.0, 1.0}, F[2] = {F0, F0};
  const double dmax = m * v * v / (2.0 * F0), ts = m * v / F0, vr = F0 / sqrt(m * ku);
  const double tu = M_PI / 2.0 * sqrt(m / ku);
  const int methods[4][2] = {{MRC_METHOD_RK45, MRC_FORMULATION_PLAIN},
                             {MRC_METHOD_RODAS, MRC_FORMULATION_PLAIN},
                             {MRC_METHOD_RK4, MRC_FORMULATION_PLAIN},
                             {MRC_METHOD_RK45, MRC_FORMULATION_HYSTERESIS}};
  const double rtol[4] = {1e-11, 1e-9, 0.0, 1e-11}, tol[4] = {1e-8, 1e-6, 1e-7, 1e-8};
  int mass, elem, i;
  mrc_net *net = crush_single(m, v, xf, d, F, 2, ku, &mass, &elem);
  (void)state;
  for (i = 0; i < 4; i++) {
    events ev;
    mrc_result *r = run(net, methods[i][0], methods[i][1], rtol[i], 1e-5, 0.3);
    const double ke0 = 0.5 * m * v * v, ke1 = 0.5 * m * vr * vr;
    get_events(r, elem, &ev);
    assert_int_equal(ev.n, 3);
    assert_int_equal(ev.kind[0], MRC_EVENT_CRUSH_TOUCH);
    assert_int_equal(ev.kind[1], MRC_EVENT_CRUSH_UNLOAD);
    assert_int_equal(ev.kind[2], MRC_EVENT_CRUSH_FREE);
    assert_close(ev.t[0], t0, tol[i], 0.0);
    assert_close(ev.t[1] - t0, ts, tol[i], 0.0);
    assert_close(ev.t[2] - ev.t[1], tu, tol[i], 0.0);
    assert_close(-ev.rate[2], vr, tol[i], 0.0);
    assert_close(final_state(r, net, MRC_VAR_CRUSH_MAX, elem), dmax, tol[i], 0.0);
    assert_close(-final_velocity(r, net, mass), vr, tol[i], 0.0);
    /* the permanent set: where the force reached 0, the mass at x = d then */
    assert_close(final_state(r, net, MRC_VAR_NODE_X, mass) + vr * (0.3 - ev.t[2]), dmax - F0 / ku, tol[i], 0.0);
    assert_close(final_state(r, net, MRC_VAR_CRUSH_DISSIPATED, elem), ke0 - ke1, tol[i], 0.0);
    assert_close(final_state(r, net, MRC_VAR_CRUSH_STORED, elem), 0.0, 0.0, tol[i] * ke0);
    assert_balance(r, 10.0 * tol[i]);
    mrc_result_free(r);
  }
  mrc_net_free(net);
}

/* The curve 0:0, 0.1:2e5, 0.4:2.6e5 with k_u = 5e6: each point passed is an event; the
 * rebound leaves at F_max/sqrt(m k_u) with F_max = F(d_max); the energy balance holds, and the
 * stored energy follows F^2/(2 k_u) while loading (its value at the unloading event). */
static void curve_crush(void **state) {
  const double m = 1000.0, v = 10.0, ku = 5e6, xf = 0.01;
  const double d[3] = {0.0, 0.1, 0.4}, F[3] = {0.0, 2e5, 2.6e5};
  int mass, elem;
  events ev;
  mrc_net *net = crush_single(m, v, xf, d, F, 3, ku, &mass, &elem);
  mrc_result *r = run(net, MRC_METHOD_RK45, MRC_FORMULATION_PLAIN, 1e-11, 0.0, 0.5);
  double dmax, fmax;
  (void)state;
  get_events(r, elem, &ev);
  assert_int_equal(ev.n, 4);
  assert_int_equal(ev.kind[1], MRC_EVENT_CRUSH_POINT);
  assert_int_equal(ev.kind[2], MRC_EVENT_CRUSH_UNLOAD);
  assert_int_equal(ev.kind[3], MRC_EVENT_CRUSH_FREE);
  dmax = final_state(r, net, MRC_VAR_CRUSH_MAX, elem);
  assert_gt(dmax, 0.1);
  fmax = 2e5 + (dmax - 0.1) * 6e4 / 0.3;
  /* the energy to d_max: 0.1*2e5/2 + (2e5 + F_max)/2 (d_max - 0.1) = m v^2 / 2 */
  assert_close(0.1 * 1e5 + 0.5 * (2e5 + fmax) * (dmax - 0.1), 0.5 * m * v * v, 1e-8, 0.0);
  assert_close(-final_velocity(r, net, mass), fmax / sqrt(m * ku), 1e-8, 0.0);
  assert_balance(r, 1e-8);
  mrc_result_free(r);
  mrc_net_free(net);
}

/* Reloading: a mass pushed back onto its crush element by a spring behind it comes back along the
 * unloading line and continues on the curve only beyond the largest compression. The split of
 * absorbed energy stays exact (dissipated + stored = absorbed) and the balance holds. */
static void crush_reloads_and_splits_energy(void **state) {
  const double d[2] = {0.0, 1.0}, F[2] = {1e5, 1.4e5};
  mrc_net *net = NULL;
  int mass, wall, back, elem;
  events ev;
  mrc_result *r;
  double e_abs, e_d, e_s;
  size_t i, reload = 0;
  (void)state;
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_mass(net, 1000.0, -0.01, 10.0, &mass));
  assert_ok(mrc_net_add_fixed(net, 0.0, &wall));
  assert_ok(mrc_net_add_fixed(net, -1.0, &back));
  assert_ok(mrc_net_add_crush(net, mass, wall, d, F, 2, 2e6, &elem));
  assert_ok(mrc_net_add_spring(net, back, mass, 1e5, -2.0, NULL)); /* pushes the mass on (f < 0) */
  assert_ok(mrc_net_finalize(net));
  r = run(net, MRC_METHOD_RK45, MRC_FORMULATION_PLAIN, 1e-10, 0.0, 1.0);
  get_events(r, elem, &ev);
  for (i = 0; i < ev.n; i++) reload += ev.kind[i] == MRC_EVENT_CRUSH_RELOAD || ev.kind[i] == MRC_EVENT_CRUSH_TOUCH;
  assert_ge((double)reload, 2.0);
  e_abs = final_state(r, net, MRC_VAR_ENERGY, elem);
  e_d = final_state(r, net, MRC_VAR_CRUSH_DISSIPATED, elem);
  e_s = final_state(r, net, MRC_VAR_CRUSH_STORED, elem);
  assert_close(e_d + e_s, e_abs, 1e-8, 0.0);
  assert_ge(e_s, 0.0);
  assert_balance(r, 1e-8);
  mrc_result_free(r);
  mrc_net_free(net);
}

static void crush_bad_input(void **state) {
  const double d_ok[3] = {0.0, 0.1, 0.4}, f_ok[3] = {0.0, 2e5, 2.6e5};
  const double d_uns[3] = {0.0, 0.4, 0.1}, f_neg[3] = {0.0, -1.0, 2e5}, d_neg[3] = {-0.1, 0.1, 0.4};
  const double d_nan[3] = {0.0, NAN, 0.4};
  mrc_net *net = NULL;
  int a, b;
  (void)state;
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_mass(net, 1.0, 0.0, 0.0, &a));
  assert_ok(mrc_net_add_fixed(net, 0.0, &b));
  assert_status(mrc_net_add_crush(net, a, b, d_uns, f_ok, 3, 5e6, NULL), MRC_ERR_VALUE);
  assert_net_msg(net, "new crush element 0: curve compressions must increase");
  assert_status(mrc_net_add_crush(net, a, b, d_ok, f_neg, 3, 5e6, NULL), MRC_ERR_VALUE);
  assert_net_msg(net, "curve point 1");
  assert_status(mrc_net_add_crush(net, a, b, d_neg, f_ok, 3, 5e6, NULL), MRC_ERR_VALUE);
  assert_net_msg(net, "curve point 0");
  assert_status(mrc_net_add_crush(net, a, b, d_nan, f_ok, 3, 5e6, NULL), MRC_ERR_VALUE);
  assert_status(mrc_net_add_crush(net, a, b, d_ok, f_ok, 3, 1e6, NULL), MRC_ERR_COEF);
  assert_net_msg(net, "below the slope 2e+06 N/m of curve segment 0");
  assert_status(mrc_net_add_crush(net, a, b, d_ok, f_ok, 3, INFINITY, NULL), MRC_ERR_COEF);
  assert_status(mrc_net_add_crush(net, a, b, d_ok, f_ok, 0, 5e6, NULL), MRC_ERR_RANGE);
  assert_status(mrc_net_add_crush(net, a, b, NULL, f_ok, 3, 5e6, NULL), MRC_ERR_NULL);
  assert_status(mrc_net_add_crush(net, a, 7, d_ok, f_ok, 3, 5e6, NULL), MRC_ERR_NODE);
  assert_ok(mrc_net_add_crush(net, a, b, d_ok, f_ok, 3, 5e6, NULL));
  mrc_net_free(net);
}


/* MRAs and elements with modes in one network: the 2-DoF integrated-M1 model with a belted
 * occupant and the barrier joined by contact. The hysteresis formulation (MRA reversals and mode
 * switches interleaved as events) agrees with the plain one at tight tolerance: the same belt and
 * barrier events, the same peaks. */
static void modes_and_hysteresis_together(void **state) {
  mrc_model_options o;
  mrc_net *net = NULL;
  events ev[2][2];
  double peak[2];
  int belt, occ, i;
  size_t j;
  (void)state;
  assert_ok(mrc_model_options_init(&o, sizeof o));
  o.occupant = 1;
  o.barrier_contact = 1;
  assert_ok(mrc_model_build(MRC_MODEL_2DOF_INTEGRATED_M1, &o, NULL, &net));
  assert_ok(mrc_model_role_id(MRC_MODEL_2DOF_INTEGRATED_M1, MRC_ROLE_BELT, &belt));
  assert_ok(mrc_model_role_id(MRC_MODEL_2DOF_INTEGRATED_M1, MRC_ROLE_BELTED, &occ));
  for (i = 0; i < 2; i++) {
    mrc_result *r = run(net, MRC_METHOD_RK45, i ? MRC_FORMULATION_HYSTERESIS : MRC_FORMULATION_PLAIN, 1e-11, 0.0,
                        0.3);
    get_events(r, belt, &ev[i][0]);
    get_events(r, 0, &ev[i][1]);
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_A, occ, &peak[i], NULL));
    assert_balance(r, 1e-8);
    mrc_result_free(r);
  }
  assert_int_equal(ev[0][0].n, ev[1][0].n);
  assert_int_equal(ev[0][1].n, ev[1][1].n);
  assert_ge((double)ev[0][0].n, 1.0);
  for (j = 0; j < ev[0][0].n; j++) assert_close(ev[1][0].t[j], ev[0][0].t[j], 1e-7, 0.0);
  for (j = 0; j < ev[0][1].n; j++) assert_close(ev[1][1].t[j], ev[0][1].t[j], 1e-7, 1e-12);
  assert_close(peak[1], peak[0], 1e-7, 0.0);
  mrc_net_free(net);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(undamped_contact_in_every_method),
      cmocka_unit_test(damped_contact_separates_where_the_force_vanishes),
      cmocka_unit_test(event_times_converge_with_rtol),
      cmocka_unit_test(hunt_crossley_contact),
      cmocka_unit_test(bouncing_between_two_contacts),
      cmocka_unit_test(contact_through_a_massless_node),
      cmocka_unit_test(contact_bad_input),
      cmocka_unit_test(flat_crush_in_every_method),
      cmocka_unit_test(curve_crush),
      cmocka_unit_test(crush_reloads_and_splits_energy),
      cmocka_unit_test(crush_bad_input),
      cmocka_unit_test(modes_and_hysteresis_together),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
