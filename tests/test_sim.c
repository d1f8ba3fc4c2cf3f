/* test_sim.c -- crash runs against independent truth: the 1-DoF Kelvin-Voigt crash against its
 * closed form (trajectory, peak crush and peak deceleration with their times; the paper's 0.4407 m
 * at 35 km/h), RK4's fourth-order convergence and RK45's tolerance proportionality, a 2-DoF chain
 * with stiffness-proportional damping against its modal closed form, series arrangements through
 * massless nodes against their equivalent single elements, the work-energy balance on every
 * network here (MRA networks included), an MRA element against the standalone device driven
 * along the same stroke, and every run error with its code and message. */
#include "mrc_test.h"

#include <stdlib.h>
#include <string.h>

#define V35 (35.0 / 3.6)

/* ---- helpers ------------------------------------------------------------------------------- */

static mrc_result *run_net(mrc_net *net, int method, double rtol, double h, double t_end, double dt) {
  mrc_sim_options o;
  mrc_result *r = NULL;
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.method = method;
  o.ode.rtol = rtol;
  o.ode.atol = rtol * 1e-3;
  o.ode.h = h;
  o.t_end = t_end;
  o.sample_dt = dt;
  assert_ok(mrc_sim_run(net, &o, &r));
  assert_non_null(r);
  return r;
}

static double *series(const mrc_result *r, int s, int item, size_t *n) {
  double *out;
  assert_ok(mrc_result_sample_count(r, n));
  out = (double *)malloc((*n ? *n : 1) * sizeof(double));
  assert_non_null(out);
  assert_ok(mrc_result_series(r, s, item, out, *n));
  return out;
}

/* Masses are kept beside each test network, since the energy balance needs them. */
typedef struct massbook {
  int n;
  int node[8];
  double m[8];
} massbook;

static int add_mass(mrc_net *net, massbook *b, double m, double v0) {
  int id;
  assert_ok(mrc_net_add_mass(net, m, 0.0, v0, &id));
  b->node[b->n] = id;
  b->m[b->n] = m;
  b->n++;
  return id;
}

/* Kinetic energy plus absorbed energies stays at its initial value: the worst relative deviation
 * over the samples. */
static double balance(const mrc_net *net, const mrc_result *r, const massbook *b) {
  int ne, i, e;
  size_t n, j;
  double worst = 0.0, ke0 = 0.0;
  double *ke, *sum;
  assert_ok(mrc_net_element_count(net, &ne));
  assert_ok(mrc_result_sample_count(r, &n));
  ke = (double *)calloc(n, sizeof(double));
  sum = (double *)calloc(n, sizeof(double));
  assert_true(ke != NULL && sum != NULL);
  for (i = 0; i < b->n; i++) {
    size_t m;
    double *v = series(r, MRC_SERIES_NODE_V, b->node[i], &m);
    for (j = 0; j < n; j++) ke[j] += 0.5 * b->m[i] * v[j] * v[j];
    free(v);
  }
  for (e = 0; e < ne; e++) {
    size_t m;
    double *E = series(r, MRC_SERIES_ELEM_ENERGY, e, &m);
    for (j = 0; j < n; j++) sum[j] += E[j];
    free(E);
  }
  ke0 = ke[0];
  for (j = 0; j < n; j++) {
    const double dev = fabs(ke[j] + sum[j] - ke0) / ke0;
    if (dev > worst) worst = dev;
  }
  free(ke);
  free(sum);
  return worst;
}

/* ---- 1-DoF Kelvin-Voigt: m x'' + c x' + k x = 0, x(0) = 0, x'(0) = v0 ------------------------ */

typedef struct kv {
  double m, k, c, v0, s, wd;
} kv;

static kv kv_paper(void) {
  kv p;
  p.m = 873.0;
  p.k = 344150.0;
  p.c = 2427.0;
  p.v0 = V35;
  p.s = p.c / (2.0 * p.m);
  p.wd = sqrt(p.k / p.m - p.s * p.s);
  return p;
}
static double kv_x(const kv *p, double t) { return p->v0 / p->wd * exp(-p->s * t) * sin(p->wd * t); }
static double kv_v(const kv *p, double t) {
  return p->v0 / p->wd * exp(-p->s * t) * (p->wd * cos(p->wd * t) - p->s * sin(p->wd * t));
}
static double kv_a(const kv *p, double t) { return -(p->c * kv_v(p, t) + p->k * kv_x(p, t)) / p->m; }
static double kv_jerk(const kv *p, double t) { return -(p->c * kv_a(p, t) + p->k * kv_v(p, t)) / p->m; }

/* Root of g on [a, b] by bisection (g changes sign). */
static double bisect(const kv *p, double (*g)(const kv *, double), double a, double b) {
  int i;
  double ga = g(p, a);
  for (i = 0; i < 200; i++) {
    const double mid = 0.5 * (a + b), gm = g(p, mid);
    if ((gm < 0) == (ga < 0)) {
      a = mid;
      ga = gm;
    } else {
      b = mid;
    }
  }
  return 0.5 * (a + b);
}

static mrc_net *kv_net(const kv *p, int *mass, massbook *b) {
  mrc_net *net;
  int w;
  assert_ok(mrc_net_create(&net, NULL));
  *mass = add_mass(net, b, p->m, p->v0);
  assert_ok(mrc_net_add_fixed(net, 0.0, &w));
  assert_ok(mrc_net_add_spring(net, *mass, w, p->k, 0.0, NULL));
  assert_ok(mrc_net_add_dashpot(net, *mass, w, p->c, NULL));
  assert_ok(mrc_net_finalize(net));
  return net;
}

static void test_kv_closed_form(void **state) {
  const kv p = kv_paper();
  massbook b = {0, {0}, {0}};
  int m;
  mrc_net *net = kv_net(&p, &m, &b);
  mrc_result *r = run_net(net, MRC_METHOD_RK45, 1e-10, 0.0, 0.5, 1e-3);
  size_t n, j;
  double *t = series(r, MRC_SERIES_TIME, 0, &n), *x = series(r, MRC_SERIES_NODE_X, m, &n);
  double *a = series(r, MRC_SERIES_NODE_A, m, &n);
  double xmax, tx, amax, ta;
  (void)state;
  assert_int_equal(n, 501);
  assert_close(t[n - 1], 0.5, 0, 0);
  for (j = 0; j < n; j++) {
    assert_close(x[j], kv_x(&p, t[j]), 0, 1e-9);
    assert_close(a[j], kv_a(&p, t[j]), 0, 1e-6);
  }
  /* Peak crush where v = 0: t* = atan(wd / s) / wd. */
  {
    const double ts = atan(p.wd / p.s) / p.wd;
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, m, &xmax, &tx));
    assert_close(xmax, kv_x(&p, ts), 1e-10, 0);
    assert_close(tx, ts, 0, 1e-7);
    /* the paper's Table 7 base value, and its text's 0.075 s */
    assert_close(xmax, 0.4407, 0, 5e-5);
    assert_close(tx, 0.0758, 0, 5e-4);
  }
  /* Peak deceleration where the jerk vanishes near the peak crush (|a| is largest there). */
  {
    const double tj = bisect(&p, kv_jerk, 0.05, 0.1);
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_A, m, &amax, &ta));
    assert_close(amax, fabs(kv_a(&p, tj)), 1e-10, 0);
    assert_close(ta, tj, 0, 1e-6);
    /* Table 7 base: 17.8851 g with g = 9.81 */
    assert_close(amax / 9.81, 17.8851, 0, 5e-4);
  }
  /* Peak |velocity| is the initial one (the motion decays), on the boundary of the run. */
  {
    double vmax, tv;
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_V, m, &vmax, &tv));
    assert_close(vmax, p.v0, 1e-14, 0);
    assert_close(tv, 0.0, 0, 0);
  }
  assert_lt(balance(net, r, &b), 1e-8);
  free(t);
  free(x);
  free(a);
  mrc_result_free(r);
  mrc_net_free(net);
}

static double kv_final_error(const kv *p, int method, double rtol, double h, int64_t *steps) {
  massbook b = {0, {0}, {0}};
  int m;
  mrc_net *net = kv_net(p, &m, &b);
  mrc_result *r = run_net(net, method, rtol, h, 0.2, 0.0);
  double y[4];
  assert_ok(mrc_result_final_state(r, y, 4));
  if (steps != NULL) assert_ok(mrc_result_stat(r, MRC_STAT_ACCEPTED, steps));
  mrc_result_free(r);
  mrc_net_free(net);
  return fabs(y[0] - kv_x(p, 0.2)) + fabs(y[1] - kv_v(p, 0.2)) / p->wd;
}

static void test_rk4_order(void **state) {
  const kv p = kv_paper();
  const double e1 = kv_final_error(&p, MRC_METHOD_RK4, 0, 2e-3, NULL);
  const double e2 = kv_final_error(&p, MRC_METHOD_RK4, 0, 1e-3, NULL);
  const double e3 = kv_final_error(&p, MRC_METHOD_RK4, 0, 5e-4, NULL);
  (void)state;
  assert_gt(e1 / e2, 14.0);
  assert_lt(e1 / e2, 18.0);
  assert_gt(e2 / e3, 14.0);
  assert_lt(e2 / e3, 18.0);
}

static void test_rk45_tolerance(void **state) {
  const kv p = kv_paper();
  int64_t s5, s7, s9;
  const double e5 = kv_final_error(&p, MRC_METHOD_RK45, 1e-5, 0, &s5);
  const double e7 = kv_final_error(&p, MRC_METHOD_RK45, 1e-7, 0, &s7);
  const double e9 = kv_final_error(&p, MRC_METHOD_RK45, 1e-9, 0, &s9);
  (void)state;
  /* errors fall with the tolerance, stay within a modest factor of it, and cost more steps */
  assert_gt(e5, 10.0 * e7);
  assert_gt(e7, 10.0 * e9);
  assert_lt(e5, 100.0 * 1e-5 * 0.5);
  assert_lt(e9, 100.0 * 1e-9 * 0.5);
  assert_gt((double)s9, (double)s7);
  assert_gt((double)s7, (double)s5);
}

/* Peaks found with RK4 on its cubic Hermite dense output converge too. */
static void test_rk4_peaks(void **state) {
  const kv p = kv_paper();
  massbook b = {0, {0}, {0}};
  int m;
  mrc_net *net = kv_net(&p, &m, &b);
  mrc_result *r = run_net(net, MRC_METHOD_RK4, 0, 1e-4, 0.3, 0.0);
  double xmax, tx;
  const double ts = atan(p.wd / p.s) / p.wd;
  (void)state;
  assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, m, &xmax, &tx));
  assert_close(xmax, kv_x(&p, ts), 1e-9, 0);
  assert_close(tx, ts, 0, 1e-5);
  mrc_result_free(r);
  mrc_net_free(net);
}

/* ---- 2-DoF chain, C = beta K: modes decouple into damped oscillators ------------------------ */

static void test_two_dof_modal(void **state) {
  const double m1 = 582.0, m2 = 291.0, k3 = 74681.0, k4 = 45821.0, beta = 0.004, v0 = V35;
  massbook b = {0, {0}, {0}};
  mrc_net *net;
  mrc_result *r;
  int n1, n2, w;
  size_t n, j;
  double *t, *x1, *x2;
  double lam[2], phi[2][2], q0dot[2];
  (void)state;
  assert_ok(mrc_net_create(&net, NULL));
  n2 = add_mass(net, &b, m2, v0);
  n1 = add_mass(net, &b, m1, v0);
  assert_ok(mrc_net_add_fixed(net, 0.0, &w));
  assert_ok(mrc_net_add_spring(net, n2, n1, k4, 0.0, NULL));
  assert_ok(mrc_net_add_dashpot(net, n2, n1, beta * k4, NULL));
  assert_ok(mrc_net_add_spring(net, n1, w, k3, 0.0, NULL));
  assert_ok(mrc_net_add_dashpot(net, n1, w, beta * k3, NULL));
  assert_ok(mrc_net_finalize(net));
  /* K = [[k3 + k4, -k4], [-k4, k4]] on (x1, x2), M = diag(m1, m2). Mass-normalised modes of
   * A = M^-1/2 K M^-1/2 by the 2x2 symmetric eigen-decomposition. */
  {
    const double a11 = (k3 + k4) / m1, a22 = k4 / m2, a12 = -k4 / sqrt(m1 * m2);
    const double tr = a11 + a22, disc = sqrt(0.25 * (a11 - a22) * (a11 - a22) + a12 * a12);
    int i;
    lam[0] = 0.5 * tr - disc;
    lam[1] = 0.5 * tr + disc;
    for (i = 0; i < 2; i++) {
      double u1 = a12, u2 = lam[i] - a11, nrm = sqrt(u1 * u1 + u2 * u2);
      u1 /= nrm;
      u2 /= nrm;
      phi[i][0] = u1 / sqrt(m1); /* x = sum_i phi_i q_i, phi_i^T M phi_i = 1 */
      phi[i][1] = u2 / sqrt(m2);
      q0dot[i] = phi[i][0] * m1 * v0 + phi[i][1] * m2 * v0;
    }
  }
  r = run_net(net, MRC_METHOD_RK45, 1e-10, 0.0, 0.4, 2e-3);
  t = series(r, MRC_SERIES_TIME, 0, &n);
  x1 = series(r, MRC_SERIES_NODE_X, n1, &n);
  x2 = series(r, MRC_SERIES_NODE_X, n2, &n);
  for (j = 0; j < n; j++) {
    double e1 = 0.0, e2 = 0.0;
    int i;
    for (i = 0; i < 2; i++) {
      const double w0 = sqrt(lam[i]), z = 0.5 * beta * w0, wd = w0 * sqrt(1.0 - z * z);
      const double q = q0dot[i] / wd * exp(-z * w0 * t[j]) * sin(wd * t[j]);
      e1 += phi[i][0] * q;
      e2 += phi[i][1] * q;
    }
    assert_close(x1[j], e1, 0, 1e-9);
    assert_close(x2[j], e2, 0, 1e-9);
  }
  assert_lt(balance(net, r, &b), 1e-8);
  free(t);
  free(x1);
  free(x2);
  mrc_result_free(r);
  mrc_net_free(net);
}

/* ---- series through massless nodes ----------------------------------------------------------- */

/* (k1 | c1) - s - (k2 | c2) with equal time constants c/k is exactly one Kelvin-Voigt element
 * (k1 k2/(k1+k2) | c1 c2/(c1+c2)); and c1 - s - c2 is the dashpot c1 c2/(c1+c2). */
static void test_series_equivalence(void **state) {
  const double m = 50.0, v0 = 3.0, k1 = 2.0e4, k2 = 5.0e4, tau = 0.01, ca = 300.0, cb = 700.0, ks = 9000.0;
  massbook b1 = {0, {0}, {0}}, b2 = {0, {0}, {0}};
  mrc_net *ser, *eq;
  mrc_result *rs, *re;
  int ms, me, s1, s2, w;
  size_t n, j;
  double *xs, *xe;
  (void)state;
  assert_ok(mrc_net_create(&ser, NULL));
  ms = add_mass(ser, &b1, m, v0);
  assert_ok(mrc_net_add_massless(ser, 0.0, &s1));
  assert_ok(mrc_net_add_massless(ser, 0.0, &s2));
  assert_ok(mrc_net_add_fixed(ser, 0.0, &w));
  assert_ok(mrc_net_add_spring(ser, ms, s1, k1, 0.0, NULL));
  assert_ok(mrc_net_add_dashpot(ser, ms, s1, tau * k1, NULL));
  assert_ok(mrc_net_add_spring(ser, s1, w, k2, 0.0, NULL));
  assert_ok(mrc_net_add_dashpot(ser, s1, w, tau * k2, NULL));
  assert_ok(mrc_net_add_dashpot(ser, ms, s2, ca, NULL));
  assert_ok(mrc_net_add_dashpot(ser, s2, w, cb, NULL));
  assert_ok(mrc_net_add_spring(ser, ms, w, ks, 0.0, NULL));
  assert_ok(mrc_net_finalize(ser));

  assert_ok(mrc_net_create(&eq, NULL));
  me = add_mass(eq, &b2, m, v0);
  assert_ok(mrc_net_add_fixed(eq, 0.0, &w));
  {
    const double keq = k1 * k2 / (k1 + k2);
    assert_ok(mrc_net_add_spring(eq, me, w, keq + ks, 0.0, NULL));
    assert_ok(mrc_net_add_dashpot(eq, me, w, tau * keq + ca * cb / (ca + cb), NULL));
  }
  assert_ok(mrc_net_finalize(eq));
  rs = run_net(ser, MRC_METHOD_RK45, 1e-10, 0.0, 0.3, 1e-3);
  re = run_net(eq, MRC_METHOD_RK45, 1e-10, 0.0, 0.3, 1e-3);
  xs = series(rs, MRC_SERIES_NODE_X, ms, &n);
  xe = series(re, MRC_SERIES_NODE_X, me, &n);
  for (j = 0; j < n; j++) assert_close(xs[j], xe[j], 0, 1e-10);
  {
    double ps, pe;
    assert_ok(mrc_result_peak(rs, MRC_PEAK_NODE_MAX_X, ms, &ps, NULL));
    assert_ok(mrc_result_peak(re, MRC_PEAK_NODE_MAX_X, me, &pe, NULL));
    assert_close(ps, pe, 1e-9, 0);
  }
  assert_lt(balance(ser, rs, &b1), 1e-8);
  free(xs);
  free(xe);
  mrc_result_free(rs);
  mrc_result_free(re);
  mrc_net_free(ser);
  mrc_net_free(eq);
}

/* ---- MRA networks ---------------------------------------------------------------------------- */

static mrc_mra *device(double volts) {
  mrc_mra *d;
  const double s0[3] = {0.0, 0.0, 0.0};
  assert_ok(mrc_mra_create(&d, NULL));
  assert_ok(mrc_mra_set_voltage(d, volts));
  assert_ok(mrc_mra_set_state(d, s0));
  return d;
}

/* The paper's 1-DoF MRA crashes at 35 km/h: variant 0 M -[k2 | c2 | 2 MRA]- barrier (integrated),
 * variant 1 M -[2 MRA]- s -[k2 | c2]- barrier (extended). *mass and *mra get the ids. */
static mrc_net *one_dof_mra(int variant, const mrc_mra *d, massbook *b, int *mass, int *mra) {
  mrc_net *net;
  int w, s;
  assert_ok(mrc_net_create(&net, NULL));
  *mass = add_mass(net, b, 873.0, V35);
  assert_ok(mrc_net_add_fixed(net, 0.0, &w));
  if (variant == 0) {
    assert_ok(mrc_net_add_spring(net, *mass, w, 344150.0, 0.0, NULL));
    assert_ok(mrc_net_add_dashpot(net, *mass, w, 2427.0, NULL));
    assert_ok(mrc_net_add_mra(net, *mass, w, d, 2, mra));
  } else {
    assert_ok(mrc_net_add_massless(net, 0.0, &s));
    assert_ok(mrc_net_add_mra(net, *mass, s, d, 2, mra));
    assert_ok(mrc_net_add_spring(net, s, w, 344150.0, 0.0, NULL));
    assert_ok(mrc_net_add_dashpot(net, s, w, 2427.0, NULL));
  }
  assert_ok(mrc_net_finalize(net));
  return net;
}

/* Both 1-DoF MRA crashes conserve energy: kinetic + absorbed. */
static void test_mra_energy_balance(void **state) {
  mrc_mra *d = device(2.25);
  int variant;
  (void)state;
  for (variant = 0; variant < 2; variant++) {
    massbook b = {0, {0}, {0}};
    int m, e;
    mrc_net *net = one_dof_mra(variant, d, &b, &m, &e);
    mrc_result *r = run_net(net, MRC_METHOD_RK45, 1e-10, 0.0, 0.3, 1e-3);
    assert_lt(balance(net, r, &b), 1e-8);
    mrc_result_free(r);
    mrc_net_free(net);
  }
  mrc_mra_free(d);
}

/* A nearly immovable mass drives an MRA element; the standalone device co-simulated along the
 * network's own stroke gives the same force history. */
static void test_mra_element_matches_device(void **state) {
  mrc_mra *d = device(1.5);
  massbook b = {0, {0}, {0}};
  mrc_net *net;
  mrc_result *r;
  int m, w, e;
  size_t n, j;
  double *t, *dd, *rate, *f, fmax = 0.0;
  const double v0 = 2.0;
  (void)state;
  assert_ok(mrc_net_create(&net, NULL));
  m = add_mass(net, &b, 1e9, v0);
  assert_ok(mrc_net_add_fixed(net, 0.0, &w));
  assert_ok(mrc_net_add_mra(net, m, w, d, 1, &e));
  assert_ok(mrc_net_finalize(net));
  r = run_net(net, MRC_METHOD_RK45, 1e-11, 0.0, 0.05, 1e-4);
  t = series(r, MRC_SERIES_TIME, 0, &n);
  dd = series(r, MRC_SERIES_ELEM_D, e, &n);
  rate = series(r, MRC_SERIES_ELEM_DDOT, e, &n);
  f = series(r, MRC_SERIES_ELEM_FORCE, e, &n);
  for (j = 0; j < n; j++)
    if (fabs(f[j]) > fmax) fmax = fabs(f[j]);
  assert_ok(mrc_mra_set_stroke(d, dd[0], rate[0]));
  for (j = 1; j < n; j++) {
    double fd;
    assert_ok(mrc_mra_advance(d, t[j] - t[j - 1], dd[j], rate[j], &fd));
    assert_close(fd, f[j], 0, 1e-6 * fmax);
  }
  {
    double E, *En = series(r, MRC_SERIES_ELEM_ENERGY, e, &n);
    assert_ok(mrc_mra_energy(d, &E));
    assert_close(E, En[n - 1], 1e-6, 0);
    free(En);
  }
  free(t);
  free(dd);
  free(rate);
  free(f);
  mrc_result_free(r);
  mrc_net_free(net);
  mrc_mra_free(d);
}

/* The hysteresis-exact method against RK45 at a tight tolerance on the 1-DoF integrated and
 * extended MRA crashes: same peaks, same energy balance, a small fraction of the steps. */
static void test_hysteresis_exact(void **state) {
  mrc_mra *d = device(2.25);
  int variant;
  (void)state;
  for (variant = 0; variant < 2; variant++) {
    massbook b = {0, {0}, {0}};
    mrc_result *ref, *r;
    int m, e, q;
    int64_t steps_ref, steps;
    mrc_net *net = one_dof_mra(variant, d, &b, &m, &e);
    ref = run_net(net, MRC_METHOD_RK45, 1e-11, 0.0, 0.4, 1e-3);
    r = run_net(net, MRC_METHOD_RK45_HYST, 1e-9, 0.0, 0.4, 1e-3);
    for (q = 0; q < 3; q++) {
      static const int peaks[3] = {MRC_PEAK_NODE_MAX_X, MRC_PEAK_NODE_MAX_ABS_A, MRC_PEAK_ELEM_MAX_ABS_F};
      const int item = q < 2 ? m : e;
      double v_ref, t_ref, v, t;
      assert_ok(mrc_result_peak(ref, peaks[q], item, &v_ref, &t_ref));
      assert_ok(mrc_result_peak(r, peaks[q], item, &v, &t));
      assert_close(v, v_ref, 1e-8, 0);
      assert_close(t, t_ref, 0, 1e-6);
    }
    {
      size_t n, j;
      double *fr = series(ref, MRC_SERIES_ELEM_FORCE, e, &n), *f = series(r, MRC_SERIES_ELEM_FORCE, e, &n), fmax;
      assert_ok(mrc_result_peak(ref, MRC_PEAK_ELEM_MAX_ABS_F, e, &fmax, NULL));
      for (j = 0; j < n; j++) assert_close(f[j], fr[j], 0, 1e-7 * fmax);
      free(fr);
      free(f);
    }
    assert_lt(balance(net, r, &b), 1e-8);
    assert_ok(mrc_result_stat(ref, MRC_STAT_ACCEPTED, &steps_ref));
    assert_ok(mrc_result_stat(r, MRC_STAT_ACCEPTED, &steps));
    assert_lt(20.0 * (double)steps, (double)steps_ref); /* at rtol 1e-9; about 1/250 at rtol 1e-6 */
    mrc_result_free(ref);
    mrc_result_free(r);
    mrc_net_free(net);
  }
  mrc_mra_free(d);
}

/* The hysteresis-exact method needs the closed form: n = 2, and a network to run on. */
static void test_hysteresis_exact_limits(void **state) {
  mrc_mra *d = device(1.0);
  mrc_net *net;
  mrc_sim_options o;
  mrc_result *r = NULL;
  mrc_ode *ode = NULL;
  mrc_ode_options oo;
  int m, w, e;
  (void)state;
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_mass(net, 100.0, 0.0, 1.0, &m));
  assert_ok(mrc_net_add_fixed(net, 0.0, &w));
  assert_ok(mrc_net_add_mra(net, m, w, d, 1, &e));
  assert_ok(mrc_net_finalize(net));
  assert_ok(mrc_net_set_mra_param(net, e, MRC_MRA_N, 1.5));
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.method = MRC_METHOD_RK45_HYST;
  assert_status(mrc_sim_run(net, &o, &r), MRC_ERR_METHOD);
  assert_net_msg(net, "n = 2");
  assert_ok(mrc_net_set_mra_param(net, e, MRC_MRA_N, 2.0));
  {
    const double s_out[3] = {0.0, 0.5, 0.0}; /* z far beyond sqrt(A/(gamma+beta)) */
    assert_ok(mrc_net_set_mra_state(net, e, s_out));
    assert_status(mrc_sim_run(net, &o, &r), MRC_ERR_VALUE);
    assert_net_msg(net, "outside the Bouc-Wen bounds");
  }
  assert_ok(mrc_ode_options_init(&oo, sizeof oo));
  oo.method = MRC_METHOD_RK45_HYST;
  assert_status(mrc_ode_create(&ode, 4, &oo, NULL), MRC_ERR_METHOD);
  assert_null(ode);
  mrc_net_free(net);
  mrc_mra_free(d);
}

/* ---- run errors ------------------------------------------------------------------------------ */

static int ctrl_abort(double t, size_t n, const double *x, const double *v, double *volts, void *user) {
  (void)n, (void)x, (void)v, (void)user;
  *volts = 1.0;
  return t > 0.01 ? -1 : 0;
}


static void test_run_errors(void **state) {
  const kv p = kv_paper();
  massbook b = {0, {0}, {0}};
  mrc_sim_options o;
  mrc_result *r = (mrc_result *)&o;
  mrc_net *net, *open;
  int m, w, e;
  (void)state;
  assert_ok(mrc_net_create(&open, NULL));
  assert_ok(mrc_net_add_mass(open, 1.0, 0.0, 1.0, NULL));
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  assert_status(mrc_sim_run(open, &o, &r), MRC_ERR_STATE);
  assert_null(r);
  assert_net_msg(open, "finalised");
  mrc_net_free(open);
  assert_status(mrc_sim_options_init(&o, 3), MRC_ERR_SIZE);

  net = kv_net(&p, &m, &b);
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  assert_status(mrc_sim_run(net, NULL, &r), MRC_ERR_NULL);
  assert_status(mrc_sim_run(NULL, &o, &r), MRC_ERR_NULL);
  o.t_end = -1.0;
  assert_status(mrc_sim_run(net, &o, &r), MRC_ERR_VALUE);
  assert_net_msg(net, "t_end");
  o.t_end = 0.1;
  o.sample_dt = NAN;
  assert_status(mrc_sim_run(net, &o, &r), MRC_ERR_VALUE);
  o.sample_dt = 0.0;
  o.size = 8;
  assert_status(mrc_sim_run(net, &o, &r), MRC_ERR_SIZE);
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.method = 99;
  assert_status(mrc_sim_run(net, &o, &r), MRC_ERR_METHOD);
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.max_steps = 10;
  o.sample_dt = 0.0;
  assert_status(mrc_sim_run(net, &o, &r), MRC_ERR_MAX_STEPS);
  assert_net_msg(net, "t = ");
  assert_null(r);
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.method = MRC_METHOD_RK4;
  o.ode.h = 0.0;
  assert_status(mrc_sim_run(net, &o, &r), MRC_ERR_VALUE);
  mrc_net_free(net);

  /* Overflowing forces: a non-finite state. */
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_mass(net, 1e-300, 0.0, 1.0, &m));
  assert_ok(mrc_net_add_fixed(net, 0.0, &w));
  assert_ok(mrc_net_add_spring(net, m, w, 1e300, 0.0, NULL));
  assert_ok(mrc_net_finalize(net));
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.method = MRC_METHOD_RK4;
  o.ode.h = 1e-3;
  assert_status(mrc_sim_run(net, &o, &r), MRC_ERR_NONFINITE);
  assert_net_msg(net, "run stopped at t = ");
  mrc_net_free(net);

  /* The stiff MRA crash cannot be integrated explicitly with a large minimum step. */
  {
    mrc_mra *d = device(2.25);
    assert_ok(mrc_net_create(&net, NULL));
    assert_ok(mrc_net_add_mass(net, 873.0, 0.0, V35, &m));
    assert_ok(mrc_net_add_fixed(net, 0.0, &w));
    assert_ok(mrc_net_add_mra(net, m, w, d, 2, &e));
    assert_ok(mrc_net_add_spring(net, m, w, 344150.0, 0.0, NULL));
    assert_ok(mrc_net_finalize(net));
    assert_ok(mrc_sim_options_init(&o, sizeof o));
    o.ode.hmin = 1e-3;
    o.ode.rtol = 1e-8;
    assert_status(mrc_sim_run(net, &o, &r), MRC_ERR_STEP_UNDERFLOW);
    assert_net_msg(net, "run stopped at t = ");
    /* A controller that aborts mid-run. */
    assert_ok(mrc_net_set_voltage_controller(net, e, ctrl_abort, NULL));
    assert_ok(mrc_sim_options_init(&o, sizeof o));
    assert_status(mrc_sim_run(net, &o, &r), MRC_ERR_CALLBACK);
    assert_net_msg(net, "run stopped at t = 0.0");
    assert_net_msg(net, "voltage controller of MRA element 0 returned -1 at t = 0.01");
    mrc_net_free(net);
    mrc_mra_free(d);
  }
}

/* Locating only some extrema gives the same values for those, refuses the others. */
static void test_peak_selection(void **state) {
  mrc_mra *d = device(2.25);
  massbook b = {0, {0}, {0}};
  int m, e;
  mrc_net *net = one_dof_mra(0, d, &b, &m, &e);
  mrc_sim_options o;
  mrc_result *all, *two;
  double v1, t1, v2, t2;
  (void)state;
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  assert_true(o.peaks == MRC_PEAKS_ALL);
  o.ode.method = MRC_METHOD_RK45_HYST;
  o.sample_dt = 0.0;
  o.t_end = 0.3;
  assert_ok(mrc_sim_run(net, &o, &all));
  o.peaks = ((int64_t)1 << MRC_PEAK_NODE_MAX_X) | ((int64_t)1 << MRC_PEAK_NODE_MAX_ABS_A);
  assert_ok(mrc_sim_run(net, &o, &two));
  assert_ok(mrc_result_peak(all, MRC_PEAK_NODE_MAX_X, m, &v1, &t1));
  assert_ok(mrc_result_peak(two, MRC_PEAK_NODE_MAX_X, m, &v2, &t2));
  assert_close(v2, v1, 0, 0);
  assert_close(t2, t1, 0, 0);
  assert_ok(mrc_result_peak(all, MRC_PEAK_NODE_MAX_ABS_A, m, &v1, &t1));
  assert_ok(mrc_result_peak(two, MRC_PEAK_NODE_MAX_ABS_A, m, &v2, &t2));
  assert_close(v2, v1, 0, 0);
  assert_status(mrc_result_peak(two, MRC_PEAK_ELEM_MAX_ABS_F, e, &v2, &t2), MRC_ERR_STATE);
  assert_status(mrc_result_peak(two, MRC_PEAK_NODE_MAX_ABS_V, m, &v2, &t2), MRC_ERR_STATE);
  mrc_result_free(all);
  mrc_result_free(two);
  mrc_net_free(net);
  mrc_mra_free(d);
}

/* A maximum still rising at a step end builds no dense output for that step (the sign of x' = v,
 * of v a for |v|, of E' at the end says it lies after it): asked for alone, with no samples, the
 * peak crush of the Kelvin-Voigt crash is still its closed form's, t* = atan(wd / s) / wd, and
 * the dashpot's absorbed energy, rising to the end, is the work-energy balance's there. Every
 * method. */
static void test_rising_peak_alone(void **state) {
  const kv p = kv_paper();
  const int methods[3] = {MRC_METHOD_RK45, MRC_METHOD_RK4, MRC_METHOD_RODAS};
  const double ts = atan(p.wd / p.s) / p.wd, t_end = 0.5;
  const double e_end =
      0.5 * p.m * (p.v0 * p.v0 - kv_v(&p, t_end) * kv_v(&p, t_end)) - 0.5 * p.k * kv_x(&p, t_end) * kv_x(&p, t_end);
  massbook b = {0, {0}, {0}};
  int m, i;
  mrc_net *net = kv_net(&p, &m, &b);
  (void)state;
  for (i = 0; i < 3; i++) {
    mrc_sim_options o;
    mrc_result *r = NULL;
    double v, t;
    assert_ok(mrc_sim_options_init(&o, sizeof o));
    o.ode.method = methods[i];
    o.ode.rtol = 1e-10;
    o.ode.atol = 1e-13;
    o.ode.h = methods[i] == MRC_METHOD_RK4 ? 1e-4 : 0.0;
    o.t_end = t_end;
    o.sample_dt = 0.0;
    o.peaks = ((int64_t)1 << MRC_PEAK_NODE_MAX_X) | ((int64_t)1 << MRC_PEAK_ELEM_MAX_ENERGY);
    assert_ok(mrc_sim_run(net, &o, &r));
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, m, &v, &t));
    assert_close(v, kv_x(&p, ts), 1e-9, 0);
    assert_close(t, ts, 0, 1e-7);
    assert_ok(mrc_result_peak(r, MRC_PEAK_ELEM_MAX_ENERGY, 1, &v, &t)); /* the dashpot */
    assert_close(v, e_end, 1e-8, 0);
    assert_close(t, t_end, 0, 0);
    mrc_result_free(r);
  }
  mrc_net_free(net);
}

static void test_result_accessors(void **state) {
  const kv p = kv_paper();
  massbook b = {0, {0}, {0}};
  int m, nn, ne;
  mrc_net *net = kv_net(&p, &m, &b);
  mrc_result *r = run_net(net, MRC_METHOD_RK45, 1e-8, 0.0, 0.1, 0.03);
  double buf[8];
  size_t n;
  int64_t s[MRC_STAT_COUNT];
  int i;
  (void)state;
  assert_ok(mrc_result_sample_count(r, &n));
  assert_int_equal(n, 5); /* 0, 0.03, 0.06, 0.09 and the end 0.1 */
  assert_ok(mrc_result_series(r, MRC_SERIES_TIME, 0, buf, n));
  assert_close(buf[3], 0.09, 1e-15, 0);
  assert_close(buf[4], 0.1, 0, 0);
  assert_status(mrc_result_series(r, MRC_SERIES_TIME, 0, buf, n - 1), MRC_ERR_RANGE);
  assert_status(mrc_result_series(r, MRC_SERIES_NODE_X, 5, buf, n), MRC_ERR_NODE);
  assert_status(mrc_result_series(r, MRC_SERIES_ELEM_FORCE, 5, buf, n), MRC_ERR_ELEMENT);
  assert_status(mrc_result_series(r, 77, 0, buf, n), MRC_ERR_KEY);
  assert_status(mrc_result_series(r, MRC_SERIES_MRA_Z, 0, buf, n), MRC_ERR_ELEMENT); /* a spring */
  assert_status(mrc_result_series(r, MRC_SERIES_TIME, 0, NULL, n), MRC_ERR_NULL);
  {
    size_t ns;
    assert_ok(mrc_result_state_size(r, &ns));
    assert_int_equal(ns, 4);
  }
  assert_status(mrc_result_peak(r, 77, 0, NULL, NULL), MRC_ERR_KEY);
  assert_status(mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, 9, NULL, NULL), MRC_ERR_NODE);
  assert_status(mrc_result_peak(r, MRC_PEAK_ELEM_MAX_ABS_F, 9, NULL, NULL), MRC_ERR_ELEMENT);
  assert_status(mrc_result_final_state(r, buf, 3), MRC_ERR_RANGE);
  assert_ok(mrc_result_node_count(r, &nn));
  assert_ok(mrc_result_element_count(r, &ne));
  assert_int_equal(nn, 2);
  assert_int_equal(ne, 2);
  for (i = 0; i < MRC_STAT_COUNT; i++) assert_ok(mrc_result_stat(r, i, &s[i]));
  assert_int_equal(s[MRC_STAT_STEPS], s[MRC_STAT_ACCEPTED] + s[MRC_STAT_REJECTED]);
  assert_ge((double)s[MRC_STAT_RHS_CALLS], 6.0 * (double)s[MRC_STAT_ACCEPTED]);
  assert_status(mrc_result_stat(r, MRC_STAT_COUNT, &s[0]), MRC_ERR_KEY);
  /* Spring force peak = k * peak crush at the same time; f*d peak for the spring is k x^2. */
  {
    double fk, tf, xm, tx, fd;
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, m, &xm, &tx));
    assert_ok(mrc_result_peak(r, MRC_PEAK_ELEM_MAX_ABS_D, 0, &fk, &tf));
    assert_close(fk, xm, 1e-12, 0);
    assert_close(tf, tx, 0, 1e-6);
    assert_ok(mrc_result_peak(r, MRC_PEAK_ELEM_MAX_FD, 0, &fd, NULL));
    assert_close(fd, p.k * xm * xm, 1e-9, 0);
  }
  mrc_result_free(r);
  mrc_result_free(NULL);
  mrc_net_free(net);
}


/* ---- formulations -------------------------------------------------------------------------- */

static mrc_result *run_form(mrc_net *net, int method, int formulation, double rtol, double h, double t_end) {
  mrc_sim_options o;
  mrc_result *r = NULL;
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.method = method;
  o.ode.rtol = rtol;
  o.ode.atol = rtol * 1e-3;
  o.ode.h = h;
  o.t_end = t_end;
  o.formulation = formulation;
  assert_ok(mrc_sim_run(net, &o, &r));
  return r;
}

/* The hysteresis formulation is independent of the method: RK4, RK45 and RODAS each give the
 * peaks of a tight plain RK45 run; the old method id is the same run as RK45 + the formulation. */
static void test_formulation_with_every_method(void **state) {
  mrc_mra *d = device(2.25);
  massbook b = {0, {0}, {0}};
  int m, e, k;
  mrc_net *net = one_dof_mra(1, d, &b, &m, &e); /* extended: a massless node too */
  mrc_result *ref = run_form(net, MRC_METHOD_RK45, MRC_FORMULATION_PLAIN, 1e-11, 0.0, 0.3);
  static const int methods[3] = {MRC_METHOD_RK4, MRC_METHOD_RK45, MRC_METHOD_RODAS};
  static const double rtols[3] = {0.0, 1e-9, 1e-8}, hs[3] = {2e-5, 0.0, 0.0};
  static const double tol[3] = {1e-8, 1e-8, 1e-6};
  double xr, ar, fr, tx;
  (void)state;
  assert_ok(mrc_result_peak(ref, MRC_PEAK_NODE_MAX_X, m, &xr, &tx));
  assert_ok(mrc_result_peak(ref, MRC_PEAK_NODE_MAX_ABS_A, m, &ar, NULL));
  assert_ok(mrc_result_peak(ref, MRC_PEAK_ELEM_MAX_ABS_F, e, &fr, NULL));
  for (k = 0; k < 3; k++) {
    mrc_result *r = run_form(net, methods[k], MRC_FORMULATION_HYSTERESIS, rtols[k], hs[k], 0.3);
    double x, a, f, t, rmax, ke0;
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, m, &x, &t));
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_A, m, &a, NULL));
    assert_ok(mrc_result_peak(r, MRC_PEAK_ELEM_MAX_ABS_F, e, &f, NULL));
    assert_close(x, xr, tol[k], 0);
    assert_close(t, tx, 0, 1e-5);
    assert_close(a, ar, 10 * tol[k], 0);
    assert_close(f, fr, 10 * tol[k], 0);
    assert_ok(mrc_result_work_energy(r, &ke0, &rmax, NULL));
    assert_lt(rmax, 1e-6 * ke0);
    mrc_result_free(r);
  }
  {
    mrc_result *alias = run_form(net, MRC_METHOD_RK45_HYST, MRC_FORMULATION_PLAIN, 1e-8, 0.0, 0.3);
    mrc_result *both = run_form(net, MRC_METHOD_RK45, MRC_FORMULATION_HYSTERESIS, 1e-8, 0.0, 0.3);
    double v1, t1, v2, t2;
    int64_t s1, s2;
    assert_ok(mrc_result_peak(alias, MRC_PEAK_NODE_MAX_X, m, &v1, &t1));
    assert_ok(mrc_result_peak(both, MRC_PEAK_NODE_MAX_X, m, &v2, &t2));
    assert_close(v1, v2, 0, 0);
    assert_close(t1, t2, 0, 0);
    assert_ok(mrc_result_stat(alias, MRC_STAT_STEPS, &s1));
    assert_ok(mrc_result_stat(both, MRC_STAT_STEPS, &s2));
    assert_int_equal(s1, s2);
    mrc_result_free(alias);
    mrc_result_free(both);
  }
  {
    mrc_sim_options o;
    mrc_result *r = NULL;
    assert_ok(mrc_sim_options_init(&o, sizeof o));
    assert_int_equal(o.formulation, MRC_FORMULATION_PLAIN);
    o.formulation = 7;
    assert_status(mrc_sim_run(net, &o, &r), MRC_ERR_VALUE);
    assert_net_msg(net, "formulation 7");
    assert_null(r);
  }
  mrc_result_free(ref);
  mrc_net_free(net);
  mrc_mra_free(d);
}

/* A program compiled against 1.0 passes its smaller struct (size and fields up to peaks) and gets
 * 1.0's run: the same peaks as the full struct with the appended fields at their defaults. */
typedef struct sim_options_1_0 {
  size_t size;
  mrc_ode_options ode;
  double t_end;
  double sample_dt;
  int64_t peaks;
} sim_options_1_0;

static void test_options_of_version_1_0(void **state) {
  mrc_mra *d = device(2.25);
  massbook b = {0, {0}, {0}};
  int m, e, k;
  mrc_net *net = one_dof_mra(0, d, &b, &m, &e);
  mrc_sim_options o;
  sim_options_1_0 old;
  mrc_result *full = NULL, *small = NULL;
  (void)state;
  assert_ok(mrc_sim_options_init((mrc_sim_options *)(void *)&old, sizeof old));
  assert_int_equal(old.size, sizeof old);
  assert_true(old.peaks == MRC_PEAKS_ALL);
  old.t_end = 0.2;
  old.ode.rtol = 1e-8;
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.t_end = 0.2;
  o.ode.rtol = 1e-8;
  assert_ok(mrc_sim_run(net, &o, &full));
  assert_ok(mrc_sim_run(net, (const mrc_sim_options *)(const void *)&old, &small));
  for (k = 0; k < MRC_PEAK_COUNT; k++) {
    const int item = k <= MRC_PEAK_NODE_MAX_ABS_V ? m : e;
    double v1, t1, v2, t2;
    assert_ok(mrc_result_peak(full, k, item, &v1, &t1));
    assert_ok(mrc_result_peak(small, k, item, &v2, &t2));
    assert_close(v2, v1, 0, 0);
    assert_close(t2, t1, 0, 0);
  }
  {
    size_t nm = 9;
    assert_ok(mrc_result_monitor_count(small, &nm));
    assert_int_equal(nm, 0);
  }
  mrc_result_free(full);
  mrc_result_free(small);
  mrc_net_free(net);
  mrc_mra_free(d);
}

/* ---- peaks never below samples (issue 16, defect 2) ------------------------------------------ */

typedef struct node_ref {
  int node;
} node_ref;

static int ctrl_half_speed(double t, size_t n, const double *x, const double *v, double *volts, void *user) {
  (void)t, (void)n, (void)x;
  *volts = 0.5 * fabs(v[((const node_ref *)user)->node]);
  return 0;
}

/* Every located maximum is at least every stored sample of its quantity. */
static void assert_peaks_cover_samples(const mrc_result *r) {
  int nn, ne, i;
  size_t n, j;
  assert_ok(mrc_result_node_count(r, &nn));
  assert_ok(mrc_result_element_count(r, &ne));
  assert_ok(mrc_result_sample_count(r, &n));
  for (i = 0; i < ne; i++) {
    size_t m;
    double *dd = series(r, MRC_SERIES_ELEM_D, i, &m), *f = series(r, MRC_SERIES_ELEM_FORCE, i, &m);
    double *E = series(r, MRC_SERIES_ELEM_ENERGY, i, &m), pf, pd, pe, pfd;
    assert_ok(mrc_result_peak(r, MRC_PEAK_ELEM_MAX_ABS_F, i, &pf, NULL));
    assert_ok(mrc_result_peak(r, MRC_PEAK_ELEM_MAX_ABS_D, i, &pd, NULL));
    assert_ok(mrc_result_peak(r, MRC_PEAK_ELEM_MAX_ENERGY, i, &pe, NULL));
    assert_ok(mrc_result_peak(r, MRC_PEAK_ELEM_MAX_FD, i, &pfd, NULL));
    for (j = 0; j < n; j++) {
      assert_ge(pf, fabs(f[j]));
      assert_ge(pd, fabs(dd[j]));
      assert_ge(pe, E[j]);
      assert_ge(pfd, f[j] * dd[j]);
    }
    free(dd);
    free(f);
    free(E);
  }
  for (i = 0; i < nn; i++) {
    size_t m;
    double *x = series(r, MRC_SERIES_NODE_X, i, &m), *v = series(r, MRC_SERIES_NODE_V, i, &m);
    double *a = series(r, MRC_SERIES_NODE_A, i, &m), px, pv, pa;
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, i, &px, NULL));
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_V, i, &pv, NULL));
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_A, i, &pa, NULL));
    for (j = 0; j < n; j++) {
      assert_ge(px, x[j]);
      assert_ge(pv, fabs(v[j]));
      assert_ge(pa, fabs(a[j]));
    }
    free(x);
    free(v);
    free(a);
  }
}

/* The fuzzing case: 1-DoF extended model at 9.72 m/s, volts = 0.5 |v_M|, RK4 h = 1.66e-5 to
 * 0.05 s. The dashpot's f*d had samples (1e-5 s apart) up to 748.34 J above its located maximum
 * 746.46 J: the cubic dense output of the stiff MRA rises between two step ends that are both
 * lower, where a search started from the step ends does not look. Samples now seed the maxima. */
static void test_peaks_never_below_samples(void **state) {
  mrc_model_options mo;
  mrc_net *net = NULL;
  mrc_sim_options o;
  mrc_result *r = NULL;
  node_ref who;
  int mra, mass;
  (void)state;
  assert_ok(mrc_model_options_init(&mo, sizeof mo));
  mo.speed = 9.72;
  assert_ok(mrc_model_build(MRC_MODEL_1DOF_EXTENDED, &mo, NULL, &net));
  assert_ok(mrc_model_role_id(MRC_MODEL_1DOF_EXTENDED, MRC_ROLE_MRA, &mra));
  assert_ok(mrc_model_role_id(MRC_MODEL_1DOF_EXTENDED, MRC_ROLE_FRONT, &mass));
  who.node = mass;
  assert_ok(mrc_net_set_voltage_controller(net, mra, ctrl_half_speed, &who));
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.method = MRC_METHOD_RK4;
  o.ode.h = 1.66e-5;
  o.t_end = 0.05;
  o.sample_dt = 1e-5;
  assert_ok(mrc_sim_run(net, &o, &r));
  assert_peaks_cover_samples(r);
  mrc_result_free(r);
  o.ode.method = MRC_METHOD_RK45;
  o.ode.h = 0.0;
  assert_ok(mrc_sim_run(net, &o, &r));
  assert_peaks_cover_samples(r);
  mrc_result_free(r);
  mrc_net_free(net);
}

/* ---- user monitors --------------------------------------------------------------------------- */

typedef struct mon_user {
  int node;     /* g0 = x, g1 = v of this node */
  double t_abort; /* return -1 after this time (0 = never) */
  int nan_after;  /* write NaN after t_abort instead */
  mrc_net *net;   /* when set: try a nested run and keep its status */
  int nested_rc;
  long calls;
} mon_user;

static int monitor_xv(double t, const double *y, const double *x, const double *v, const double *a,
                      const double *d, const double *ddot, const double *f, double *g, void *user) {
  mon_user *u = (mon_user *)user;
  (void)y, (void)a, (void)d, (void)ddot, (void)f;
  u->calls++;
  g[0] = x[u->node];
  g[1] = v[u->node];
  if (u->net != NULL && u->nested_rc == 1) {
    mrc_sim_options o;
    mrc_result *r = NULL;
    mrc_sim_options_init(&o, sizeof o);
    u->nested_rc = mrc_sim_run(u->net, &o, &r);
    mrc_result_free(r);
  }
  if (u->t_abort > 0.0 && t > u->t_abort) {
    if (!u->nan_after) return -1;
    g[1] = NAN;
  }
  return 0;
}

static mrc_result *run_monitored(mrc_net *net, mon_user *u, double rtol, double t_end, int *rc) {
  mrc_sim_options o;
  mrc_result *r = NULL;
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.rtol = rtol;
  o.ode.atol = rtol * 1e-3;
  o.t_end = t_end;
  o.n_monitors = 2;
  o.monitor = monitor_xv;
  o.monitor_user = u;
  *rc = mrc_sim_run(net, &o, &r);
  return r;
}

/* On the Kelvin-Voigt crash: a monitor equal to x gives the built-in peak crush (same value and
 * time to 1e-12), its minimum the closed form's; v's zero crossings fall where the closed form's
 * velocity vanishes, t* + k pi / wd with t* = atan(wd / s) / wd, alternately falling and rising. */
static void test_monitor_kelvin_voigt(void **state) {
  const kv p = kv_paper();
  massbook b = {0, {0}, {0}};
  int m, rc, k;
  mrc_net *net = kv_net(&p, &m, &b);
  mon_user u;
  mrc_result *r;
  double vx, tx, vb, tb, vmin, tmin, times[8];
  int dirs[8];
  size_t n, count;
  const double ts = atan(p.wd / p.s) / p.wd, period = 3.14159265358979323846 / p.wd;
  (void)state;
  memset(&u, 0, sizeof u);
  u.node = m;
  r = run_monitored(net, &u, 1e-10, 0.5, &rc);
  assert_ok(rc);
  assert_ok(mrc_result_monitor_count(r, &n));
  assert_int_equal(n, 2);
  assert_ok(mrc_result_monitor(r, 0, MRC_MONITOR_MAX, &vx, &tx));
  assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, m, &vb, &tb));
  assert_close(vx, vb, 1e-12, 0);
  assert_close(tx, tb, 0, 1e-12);
  assert_ok(mrc_result_monitor(r, 0, MRC_MONITOR_MIN, &vmin, &tmin));
  assert_close(tmin, ts + period, 0, 1e-6);
  assert_close(vmin, kv_x(&p, ts + period), 1e-9, 0);
  assert_ok(mrc_result_monitor_crossings(r, 1, times, dirs, 8, &count));
  assert_int_equal(count, 3); /* 0.0758, 0.2344, 0.3930 s */
  for (k = 0; k < 3; k++) {
    assert_close(times[k], ts + k * period, 0, 1e-9);
    assert_int_equal(dirs[k], k % 2 == 0 ? -1 : 1);
  }
  assert_ok(mrc_result_monitor_crossings(r, 1, times, NULL, 1, &count));
  assert_int_equal(count, 3);
  assert_ok(mrc_result_monitor_crossings(r, 1, NULL, NULL, 0, &count));
  assert_int_equal(count, 3);
  assert_status(mrc_result_monitor_crossings(r, 2, times, dirs, 8, &count), MRC_ERR_RANGE);
  assert_status(mrc_result_monitor(r, 2, MRC_MONITOR_MAX, &vx, &tx), MRC_ERR_RANGE);
  assert_status(mrc_result_monitor(r, 0, 2, &vx, &tx), MRC_ERR_KEY);
  assert_status(mrc_result_monitor_crossings(r, 0, NULL, NULL, 1, &count), MRC_ERR_NULL);
  /* v's maximum is the initial speed, at t = 0 */
  assert_ok(mrc_result_monitor(r, 1, MRC_MONITOR_MAX, &vx, &tx));
  assert_close(vx, p.v0, 0, 0);
  assert_close(tx, 0.0, 0, 0);
  mrc_result_free(r);
  mrc_net_free(net);
}

/* Rebound of the 1-DoF integrated MRA crash: the monitor's zero crossing of v against bisection
 * on the dense output of an RK45 integration of the same network at rtol 1e-12. */
static void test_monitor_rebound_time(void **state) {
  mrc_mra *d = device(2.25);
  massbook b = {0, {0}, {0}};
  int m, e, rc;
  mrc_net *net = one_dof_mra(0, d, &b, &m, &e);
  mon_user u;
  mrc_result *r;
  double t_cross, t_ref = 0.0;
  int dir;
  size_t count, iv, n;
  (void)state;
  memset(&u, 0, sizeof u);
  u.node = m;
  r = run_monitored(net, &u, 1e-9, 0.2, &rc);
  assert_ok(rc);
  assert_ok(mrc_result_monitor_crossings(r, 1, &t_cross, &dir, 1, &count));
  assert_int_equal(count, 1);
  assert_int_equal(dir, -1);
  assert_ok(mrc_net_state_size(net, &n));
  assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_V, m, &iv));
  {
    mrc_ode *ode;
    mrc_ode_options oo;
    double *y = (double *)calloc(n, sizeof(double)), t0, t1;
    int i;
    assert_ok(mrc_ode_options_init(&oo, sizeof oo));
    oo.rtol = 1e-12;
    oo.atol = 1e-15;
    assert_ok(mrc_ode_create(&ode, n, &oo, NULL));
    assert_ok(mrc_net_initial_state(net, y, n));
    assert_ok(mrc_ode_init(ode, mrc_net_rhs_callback, net, 0.0, y));
    do {
      assert_ok(mrc_ode_step(ode, 0.2));
      assert_ok(mrc_ode_state(ode, y));
    } while (y[iv] > 0.0);
    assert_ok(mrc_ode_last_step(ode, &t0, &t1, NULL));
    for (i = 0; i < 100; i++) {
      const double mid = 0.5 * (t0 + t1);
      assert_ok(mrc_ode_dense(ode, mid, y));
      if (y[iv] > 0.0)
        t0 = mid;
      else
        t1 = mid;
    }
    t_ref = 0.5 * (t0 + t1);
    mrc_ode_free(ode);
    free(y);
  }
  assert_close(t_cross, t_ref, 0, 1e-9);
  {
    double xm, tm;
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, m, &xm, &tm));
    assert_close(tm, t_cross, 0, 1e-7); /* peak crush where the velocity vanishes */
  }
  mrc_result_free(r);
  mrc_net_free(net);
  mrc_mra_free(d);
}

static void test_monitor_errors(void **state) {
  const kv p = kv_paper();
  massbook b = {0, {0}, {0}};
  int m, rc;
  mrc_net *net = kv_net(&p, &m, &b);
  mon_user u;
  mrc_result *r;
  mrc_sim_options o;
  (void)state;
  memset(&u, 0, sizeof u);
  u.node = m;
  u.t_abort = 0.01;
  r = run_monitored(net, &u, 1e-8, 0.1, &rc);
  assert_int_equal(rc, MRC_ERR_CALLBACK);
  assert_null(r);
  assert_net_msg(net, "monitor returned -1 at t = 0.01");
  u.nan_after = 1;
  r = run_monitored(net, &u, 1e-8, 0.1, &rc);
  assert_int_equal(rc, MRC_ERR_CALLBACK);
  assert_net_msg(net, "monitor value 1 is nan");
  assert_null(r);
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.n_monitors = 1;
  assert_status(mrc_sim_run(net, &o, &r), MRC_ERR_NULL);
  assert_net_msg(net, "monitor function is NULL");
  /* a monitor that starts a run of its own network is refused, and the outer run is intact */
  memset(&u, 0, sizeof u);
  u.node = m;
  u.net = net;
  u.nested_rc = 1;
  r = run_monitored(net, &u, 1e-8, 0.2, &rc);
  assert_ok(rc);
  assert_int_equal(u.nested_rc, MRC_ERR_STATE);
  {
    double xm;
    const double ts = atan(p.wd / p.s) / p.wd;
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, m, &xm, NULL));
    assert_close(xm, kv_x(&p, ts), 1e-8, 0);
  }
  mrc_result_free(r);
  /* the network works again after the run */
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.t_end = 0.01;
  assert_ok(mrc_sim_run(net, &o, &r));
  mrc_result_free(r);
  mrc_net_free(net);
}

/* ---- the work-energy residual and the kinetic-energy series ------------------------------------ */

/* The residual from the result's series, with element `skip` (or none, -1) left out. */
static double series_residual(const mrc_result *r, int skip, double ke0) {
  int ne, e;
  size_t n, j;
  double worst = 0.0, *ke = series(r, MRC_SERIES_KINETIC_ENERGY, 0, &n);
  double *sum = (double *)calloc(n, sizeof(double));
  assert_ok(mrc_result_element_count(r, &ne));
  for (e = 0; e < ne; e++) {
    size_t m;
    double *E;
    if (e == skip) continue;
    E = series(r, MRC_SERIES_ELEM_ENERGY, e, &m);
    for (j = 0; j < n; j++) sum[j] += E[j];
    free(E);
  }
  for (j = 0; j < n; j++)
    if (fabs(ke0 - ke[j] - sum[j]) > worst) worst = fabs(ke0 - ke[j] - sum[j]);
  free(ke);
  free(sum);
  return worst;
}

/* Within the run's tolerance on the 1-DoF, 2-DoF and a random network with massless nodes; the
 * same check with one element's energy left out fails, so it can. */
static void check_work_energy(mrc_net *net, const massbook *b, int method, int formulation) {
  mrc_result *r = run_form(net, method, formulation, 1e-9, 0.0, 0.3);
  double ke0, rmax, rend, ke_direct = 0.0;
  size_t n, j;
  int i;
  double *ke = series(r, MRC_SERIES_KINETIC_ENERGY, 0, &n);
  assert_ok(mrc_result_work_energy(r, &ke0, &rmax, &rend));
  for (i = 0; i < b->n; i++) {
    size_t m;
    double *v = series(r, MRC_SERIES_NODE_V, b->node[i], &m);
    ke_direct += 0.5 * b->m[i] * v[0] * v[0];
    for (j = 0; j < n; j++) ke[j] -= 0.5 * b->m[i] * v[j] * v[j];
    free(v);
  }
  for (j = 0; j < n; j++) assert_close(ke[j], 0.0, 0, 1e-12 * ke0);
  assert_close(ke0, ke_direct, 1e-15, 0);
  assert_gt(ke0, 0.0);
  assert_lt(rmax, 1e-6 * ke0);
  assert_le(fabs(rend), rmax);
  assert_lt(series_residual(r, -1, ke0), 1e-6 * ke0);
  assert_gt(series_residual(r, 0, ke0), 1e-3 * ke0);
  assert_ok(mrc_result_work_energy(r, NULL, NULL, NULL));
  assert_status(mrc_result_work_energy(NULL, &ke0, NULL, NULL), MRC_ERR_NULL);
  free(ke);
  mrc_result_free(r);
}

static void test_work_energy_residual(void **state) {
  const kv p = kv_paper();
  mrc_mra *d = device(2.25);
  massbook b1 = {0, {0}, {0}}, b2 = {0, {0}, {0}}, b3 = {0, {0}, {0}};
  int m, e, i;
  mrc_net *net;
  (void)state;
  net = kv_net(&p, &m, &b1);
  check_work_energy(net, &b1, MRC_METHOD_RK45, MRC_FORMULATION_PLAIN);
  mrc_net_free(net);
  net = one_dof_mra(1, d, &b2, &m, &e);
  check_work_energy(net, &b2, MRC_METHOD_RK45, MRC_FORMULATION_HYSTERESIS);
  mrc_net_free(net);
  {
    /* 2-DoF: M2 -[k4 | c4 | MRA]- M1 -[k3 | c3]- barrier */
    int n1, n2, w;
    assert_ok(mrc_net_create(&net, NULL));
    n2 = add_mass(net, &b3, 291.0, V35);
    n1 = add_mass(net, &b3, 582.0, V35);
    assert_ok(mrc_net_add_fixed(net, 0.0, &w));
    assert_ok(mrc_net_add_spring(net, n2, n1, 45821.0, 0.0, NULL));
    assert_ok(mrc_net_add_dashpot(net, n2, n1, 11196.0, NULL));
    assert_ok(mrc_net_add_mra(net, n2, n1, d, 2, NULL));
    assert_ok(mrc_net_add_spring(net, n1, w, 74681.0, 0.0, NULL));
    assert_ok(mrc_net_add_dashpot(net, n1, w, 18176.0, NULL));
    assert_ok(mrc_net_finalize(net));
    check_work_energy(net, &b3, MRC_METHOD_RK45, MRC_FORMULATION_PLAIN);
    check_work_energy(net, &b3, MRC_METHOD_RODAS, MRC_FORMULATION_HYSTERESIS);
    mrc_net_free(net);
  }
  {
    /* random: 4 masses and 3 massless nodes; every massless node joined to two random other
     * nodes by a spring | dashpot pair, every mass to a random node by a spring, a fixed wall */
    massbook b = {0, {0}, {0}};
    unsigned seed = 12345u;
    int ids[8], w;
    assert_ok(mrc_net_create(&net, NULL));
    assert_ok(mrc_net_add_fixed(net, 0.0, &w));
    ids[0] = w;
    for (i = 1; i <= 4; i++) ids[i] = add_mass(net, &b, 10.0 + 5.0 * i, 2.0 - 0.5 * i);
    for (i = 5; i <= 7; i++) assert_ok(mrc_net_add_massless(net, 0.0, &ids[i]));
    for (i = 1; i <= 7; i++) {
      int k;
      for (k = 0; k < (i >= 5 ? 2 : 1); k++) {
        int j;
        seed = seed * 1103515245u + 12345u;
        j = (int)((seed >> 16) % 8u);
        if (ids[j] == ids[i]) j = (j + 1) % 8;
        assert_ok(mrc_net_add_spring(net, ids[i], ids[j], 2000.0 + 100.0 * i, 0.0, NULL));
        if (i >= 5 || k == 0) assert_ok(mrc_net_add_dashpot(net, ids[i], ids[j], 20.0 + i, NULL));
      }
    }
    assert_ok(mrc_net_finalize(net));
    check_work_energy(net, &b, MRC_METHOD_RK45, MRC_FORMULATION_PLAIN);
    mrc_net_free(net);
  }
  mrc_mra_free(d);
}

/* Built-in quantities that need a massless velocity are refined from the states of the node's
 * cluster alone; a monitor evaluates the whole network. Both give the same extrema on the 1-DoF
 * extended MRA crash: the series dashpot's force, the mass's deceleration and the series node's
 * velocity. */
typedef struct series_ids {
  int mass, node, dashpot;
} series_ids;

static int monitor_series(double t, const double *y, const double *x, const double *v, const double *a,
                          const double *d, const double *ddot, const double *f, double *g, void *user) {
  const series_ids *id = (const series_ids *)user;
  (void)t, (void)y, (void)x, (void)d, (void)ddot;
  g[0] = f[id->dashpot];
  g[1] = a[id->mass];
  g[2] = v[id->node];
  return 0;
}

static void test_monitor_equals_builtin_through_massless(void **state) {
  mrc_mra *d = device(2.25);
  massbook b = {0, {0}, {0}};
  series_ids id;
  int e;
  mrc_net *net = one_dof_mra(1, d, &b, &id.mass, &e);
  mrc_sim_options o;
  mrc_result *r = NULL;
  double vm, tm, vb, tb;
  (void)state;
  id.node = 2;    /* nodes: mass, barrier, series node */
  id.dashpot = 2; /* elements: MRA, spring, dashpot */
  {
    int kind;
    assert_ok(mrc_net_node_kind(net, id.node, &kind));
    assert_int_equal(kind, MRC_NODE_MASSLESS);
    assert_ok(mrc_net_element_kind(net, id.dashpot, &kind));
    assert_int_equal(kind, MRC_ELEMENT_DASHPOT);
  }
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.rtol = 1e-9;
  o.ode.atol = 1e-12;
  o.t_end = 0.3;
  o.formulation = MRC_FORMULATION_HYSTERESIS;
  o.n_monitors = 3;
  o.monitor = monitor_series;
  o.monitor_user = &id;
  assert_ok(mrc_sim_run(net, &o, &r));
  /* the times agree to the refinement's tolerance (1e-7 of a two-step bracket); they are equal
   * while the cluster solve and the network's solve round alike, as they do today */
  assert_ok(mrc_result_monitor(r, 0, MRC_MONITOR_MAX, &vm, &tm));
  assert_ok(mrc_result_peak(r, MRC_PEAK_ELEM_MAX_ABS_F, id.dashpot, &vb, &tb));
  assert_close(vm, vb, 1e-12, 0);
  assert_close(tm, tb, 0, 1e-10);
  assert_ok(mrc_result_monitor(r, 1, MRC_MONITOR_MIN, &vm, &tm));
  assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_A, id.mass, &vb, &tb));
  assert_close(-vm, vb, 1e-12, 0);
  assert_close(tm, tb, 0, 1e-10);
  assert_ok(mrc_result_monitor(r, 2, MRC_MONITOR_MAX, &vm, &tm));
  assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_V, id.node, &vb, &tb));
  assert_close(vm, vb, 1e-12, 0);
  assert_close(tm, tb, 0, 1e-10);
  mrc_result_free(r);
  mrc_net_free(net);
  mrc_mra_free(d);
}

/* A force and a compression each within double's range whose product f*d is not: a 1e300 kg mass
 * held at x = 1e150 m by a spring of 1e150 N/m. Its force is 1e300 N, its acceleration 1 m/s^2 and
 * every state and derivative of the run is finite, so the integrator accepts every step (RK4 at
 * h = 8.4e-5 s to t_end = 1e-4 s: the run ends inside the second step), but f*d = 1e450 J. The
 * run returned MRC_OK with an infinite MRC_PEAK_ELEM_MAX_FD; it must fail with MRC_ERR_NONFINITE
 * naming the peak, leave the network usable, and run without that peak when it is not asked for. */
static void test_peak_fd_overflow_is_an_error(void **state) {
  mrc_net *net;
  mrc_sim_options o;
  mrc_result *r = NULL;
  double v = 0.0, t = -1.0;
  int m, w, e;
  (void)state;
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_fixed(net, 0.0, &w));
  assert_ok(mrc_net_add_mass(net, 1e300, 1e150, 0.0, &m));
  assert_ok(mrc_net_add_spring(net, m, w, 1e150, 0.0, &e));
  assert_ok(mrc_net_finalize(net));
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.method = MRC_METHOD_RK4;
  o.ode.h = 8.4e-5;
  o.t_end = 1.0e-4;
  assert_status(mrc_sim_run(net, &o, &r), MRC_ERR_NONFINITE);
  assert_null(r);
  assert_net_msg(net, "peak max f*d of element 0 is beyond double's range");
  /* the same run without that peak: every other value is finite and the network still runs */
  o.peaks = MRC_PEAKS_ALL & ~((int64_t)1 << MRC_PEAK_ELEM_MAX_FD);
  assert_ok(mrc_sim_run(net, &o, &r));
  assert_ok(mrc_result_peak(r, MRC_PEAK_ELEM_MAX_ABS_F, e, &v, &t));
  /* |f| = k x is largest at the start, 1e300 N, and falls as the mass moves at 1 m/s^2 */
  assert_close(v, 1e300, 1e-12, 0.0);
  assert_close(t, 0.0, 0.0, 0.0);
  mrc_result_free(r);
  mrc_net_free(net);
}

/* Step control in the hysteresis formulation leaves each MRA's z out of the error norm: z is the
 * closed form of the relative stroke w = d - y, which the steps control through d and y. The
 * outputs must still meet the run's tolerance: at rtol 1e-6 against a reference run at rtol 1e-11
 * (the plain formulation, every state in its norm), on both 1-DoF MRA crashes, every element's
 * absorbed-energy series within 1e-6 of its largest value, the relative stroke w within 1e-6 of
 * the largest stroke, the reported z within its conditioning times w's error (|dz/dw| <= A for
 * gamma = beta: z crosses its range over a stroke of about 2 z_max / A just after a reversal), and
 * the work-energy residual within 1e-6 of the initial kinetic energy. */
static double worst_deviation(const double *ref, const double *run, size_t n, double *top) {
  double worst = 0.0;
  size_t j;
  *top = 0.0;
  for (j = 0; j < n; j++) {
    if (fabs(ref[j]) > *top) *top = fabs(ref[j]);
    if (fabs(run[j] - ref[j]) > worst) worst = fabs(run[j] - ref[j]);
  }
  return worst;
}

static void test_outputs_meet_tolerance(void **state) {
  mrc_mra *d = device(2.25);
  double A;
  int variant;
  (void)state;
  assert_ok(mrc_mra_get(d, MRC_MRA_A, &A));
  for (variant = 0; variant < 2; variant++) {
    massbook b = {0, {0}, {0}};
    mrc_result *ref, *r;
    int m, e, ne, i;
    size_t n, j;
    double ke0, rmax, top, dtop, wtop, werr, zerr;
    double *dr, *ds, *yr, *ys, *zr, *zs;
    mrc_net *net = one_dof_mra(variant, d, &b, &m, &e);
    ref = run_net(net, MRC_METHOD_RK45, 1e-11, 0.0, 0.4, 1e-3);
    r = run_net(net, MRC_METHOD_RK45_HYST, 1e-6, 0.0, 0.4, 1e-3);
    assert_ok(mrc_net_element_count(net, &ne));
    for (i = 0; i < ne; i++) {
      double *er = series(ref, MRC_SERIES_ELEM_ENERGY, i, &n), *es = series(r, MRC_SERIES_ELEM_ENERGY, i, &n);
      const double worst = worst_deviation(er, es, n, &top);
      print_message("variant %d energy of element %d: worst deviation %.3g of %.6g\n", variant, i, worst, top);
      assert_gt(top, 0.0);
      assert_le(worst, 1e-6 * top);
      free(er);
      free(es);
    }
    dr = series(ref, MRC_SERIES_ELEM_D, e, &n), ds = series(r, MRC_SERIES_ELEM_D, e, &n);
    yr = series(ref, MRC_SERIES_MRA_Y, e, &n), ys = series(r, MRC_SERIES_MRA_Y, e, &n);
    zr = series(ref, MRC_SERIES_MRA_Z, e, &n), zs = series(r, MRC_SERIES_MRA_Z, e, &n);
    (void)worst_deviation(dr, ds, n, &dtop);
    for (j = 0; j < n; j++) dr[j] -= yr[j], ds[j] -= ys[j]; /* w = d - y */
    werr = worst_deviation(dr, ds, n, &wtop);
    zerr = worst_deviation(zr, zs, n, &top);
    print_message("variant %d MRA %d: w worst deviation %.3g (largest stroke %.4g), z worst deviation %.3g of %.6g "
                  "(bound A * w error = %.3g)\n", variant, e, werr, dtop, zerr, top, A * werr);
    assert_gt(top, 0.0);
    assert_le(werr, 1e-6 * dtop);
    assert_le(zerr, 1.001 * A * werr + 1e-15);
    free(dr), free(ds), free(yr), free(ys), free(zr), free(zs);
    assert_ok(mrc_result_work_energy(r, &ke0, &rmax, NULL));
    assert_le(rmax, 1e-6 * ke0);
    mrc_result_free(ref);
    mrc_result_free(r);
    mrc_net_free(net);
  }
  mrc_mra_free(d);
}

/* One RK45_HYST crash of model at kmh to 1.0 s at rtol: its statistics and the occupant's two
 * peaks. */
typedef struct crash_out {
  int64_t calls, accepted, rejected;
  double peak_x, peak_a;
} crash_out;

/* The same with the method (its own formulation; RK45_HYST's and AUTO's the hysteresis one; RK4
 * at a step of 1e-5 s), the horizon and whether the two peaks are asked for (else 0). */
static void crash_run_with(int model, double kmh, int method, double rtol, double t_end, int peaks, crash_out *o) {
  mrc_model_options mo;
  mrc_sim_options so;
  mrc_net *net = NULL;
  mrc_result *r = NULL;
  int node;
  assert_ok(mrc_model_options_init(&mo, sizeof mo));
  mo.speed = kmh / 3.6;
  assert_ok(mrc_model_build(model, &mo, NULL, &net));
  assert_ok(mrc_model_role_id(model, MRC_ROLE_OCCUPANT, &node));
  assert_ok(mrc_sim_options_init(&so, sizeof so));
  so.ode.method = method;
  so.ode.rtol = rtol;
  so.ode.atol = 1e-3 * rtol;
  so.ode.h = method == MRC_METHOD_RK4 ? 1e-5 : 0.0;
  if (method == MRC_METHOD_AUTO) so.formulation = MRC_FORMULATION_HYSTERESIS;
  so.t_end = t_end;
  so.sample_dt = 0.0;
  so.peaks = peaks ? ((int64_t)1 << MRC_PEAK_NODE_MAX_X) | ((int64_t)1 << MRC_PEAK_NODE_MAX_ABS_A) : 0;
  assert_ok(mrc_sim_run(net, &so, &r));
  assert_ok(mrc_result_stat(r, MRC_STAT_RHS_CALLS, &o->calls));
  assert_ok(mrc_result_stat(r, MRC_STAT_ACCEPTED, &o->accepted));
  assert_ok(mrc_result_stat(r, MRC_STAT_REJECTED, &o->rejected));
  o->peak_x = o->peak_a = 0.0;
  if (peaks) {
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, node, &o->peak_x, NULL));
    assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_A, node, &o->peak_a, NULL));
  }
  mrc_result_free(r);
  mrc_net_free(net);
}

static void crash_run(int model, double kmh, double rtol, crash_out *o) {
  crash_run_with(model, kmh, MRC_METHOD_RK45_HYST, rtol, 1.0, 1, o);
}

static int64_t crash_calls(int model, double kmh, double rtol, double *peak_x, double *peak_a) {
  crash_out o;
  crash_run(model, kmh, rtol, &o);
  *peak_x = o.peak_x;
  *peak_a = o.peak_a;
  return o.calls;
}

/* Where a device's relative rate is 0 to within what the integration resolves (at its largest
 * crush in the extended models, at rest after it), a sign change at a step end is no reversal
 * event: the cost of a crash then falls with the tolerance, as an adaptive integration's should
 * (RHS calls at rtol 1e-4 no more than at 1e-5; before, such sign changes were events that came in
 * pairs a few ulps of t apart, and rtol 1e-4 cost 4 times rtol 1e-5 on the 1-DoF extended model
 * at 35 km/h), and both peaks keep the tolerance's accuracy against a run at 1e-9. */
static void test_cost_falls_with_tolerance(void **state) {
  static const int models[3] = {MRC_MODEL_1DOF_EXTENDED, MRC_MODEL_2DOF_EXTENDED_M1, MRC_MODEL_2DOF_EXTENDED_M2};
  static const double speeds[2] = {35.0, 65.0};
  int m, s;
  (void)state;
  for (m = 0; m < 3; m++)
    for (s = 0; s < 2; s++) {
      double xr, ar, x5, a5, x4, a4;
      const int64_t ref = crash_calls(models[m], speeds[s], 1e-9, &xr, &ar);
      const int64_t c5 = crash_calls(models[m], speeds[s], 1e-5, &x5, &a5);
      const int64_t c4 = crash_calls(models[m], speeds[s], 1e-4, &x4, &a4);
      print_message("%s %g km/h: RHS calls %lld (1e-9), %lld (1e-5), %lld (1e-4); peak errors at 1e-4 %.2g %.2g\n",
                    mrc_model_name(models[m]), speeds[s], (long long)ref, (long long)c5, (long long)c4,
                    fabs(x4 - xr) / xr, fabs(a4 - ar) / ar);
      assert_true(c4 <= c5);
      assert_close(x5, xr, 1e-4, 0.0);
      assert_close(a5, ar, 1e-4, 0.0);
      assert_close(x4, xr, 1e-3, 0.0);
      assert_close(a4, ar, 1e-3, 0.0);
    }
}

/* A maximum located inside a Dormand-Prince step takes its value from that step taken again from
 * its start to the located time (peaks.c, polish_at): the continuous extension is of order 4, the
 * steps of order 5. On the 2-DoF extended-M1 crash at 65 and 85 km/h, rtol 1e-5, the peak
 * deceleration read off the continuous extension was 1.04e-6 and 1.15e-6 from a run at rtol 1e-12;
 * polished, 4.2e-7 and 3.3e-7 (a run that ends at the reference's peak time has 1.8e-7 and 2.2e-7
 * at its last step end: the same order, from other steps). Each polish costs six right-hand side
 * calls, counted with the run's: with the peaks asked for, a run makes a positive multiple of 6
 * more calls than the same run without them (the steps are the same), and none more with RK4 and
 * RODAS, whose steps are not Dormand-Prince ones. A run polishes at most one maximum per accepted
 * step so far: a chain of 200 masses with every peak (the default) locates far more maxima than it
 * takes steps, and its polishes then cost exactly 6 calls per accepted step, no more than its
 * integration. */
static void test_peaks_take_step_accuracy(void **state) {
  static const double speeds[2] = {65.0, 85.0};
  static const int methods[4] = {MRC_METHOD_RK45_HYST, MRC_METHOD_AUTO, MRC_METHOD_RK4, MRC_METHOD_RODAS};
  int s, k;
  (void)state;
  for (s = 0; s < 2; s++) {
    crash_out ref, run;
    double err;
    crash_run_with(MRC_MODEL_2DOF_EXTENDED_M1, speeds[s], MRC_METHOD_RK45_HYST, 1e-12, 0.3, 1, &ref);
    crash_run_with(MRC_MODEL_2DOF_EXTENDED_M1, speeds[s], MRC_METHOD_RK45_HYST, 1e-5, 0.3, 1, &run);
    err = fabs(run.peak_a - ref.peak_a) / ref.peak_a;
    print_message("2dof_extended_m1 %g km/h, rtol 1e-5: peak deceleration %.12g against %.12g, error %.3g\n",
                  speeds[s], run.peak_a, ref.peak_a, err);
    assert_le(err, 6e-7);
  }
  for (k = 0; k < 4; k++) {
    crash_out with, without;
    crash_run_with(MRC_MODEL_1DOF_INTEGRATED, 45.0, methods[k], 1e-6, 0.3, 1, &with);
    crash_run_with(MRC_MODEL_1DOF_INTEGRATED, 45.0, methods[k], 1e-6, 0.3, 0, &without);
    print_message("method %d: %lld RHS calls with the peaks, %lld without, %lld and %lld steps\n", methods[k],
                  (long long)with.calls, (long long)without.calls, (long long)with.accepted,
                  (long long)without.accepted);
    assert_int_equal(with.accepted, without.accepted);
    assert_int_equal(with.rejected, without.rejected);
    if (methods[k] == MRC_METHOD_RK45_HYST || methods[k] == MRC_METHOD_AUTO) {
      assert_true(with.calls > without.calls);
      assert_int_equal((with.calls - without.calls) % 6, 0);
    } else {
      assert_int_equal(with.calls, without.calls);
    }
  }
  {
    mrc_net *net = NULL;
    mrc_sim_options so;
    mrc_result *r = NULL;
    int64_t calls[2], acc[2];
    int i, prev = -1, id, wall, all;
    assert_ok(mrc_net_create(&net, NULL));
    for (i = 0; i < 200; i++) {
      assert_ok(mrc_net_add_mass(net, 1.0, 0.0, i == 0 ? 10.0 : 0.0, &id));
      if (prev >= 0) {
        assert_ok(mrc_net_add_spring(net, prev, id, 1e6, 0.0, NULL));
        assert_ok(mrc_net_add_dashpot(net, prev, id, 10.0, NULL));
      }
      prev = id;
    }
    assert_ok(mrc_net_add_fixed(net, 0.0, &wall));
    assert_ok(mrc_net_add_spring(net, prev, wall, 1e6, 0.0, NULL));
    assert_ok(mrc_net_finalize(net));
    for (all = 0; all < 2; all++) {
      assert_ok(mrc_sim_options_init(&so, sizeof so));
      so.t_end = 0.02;
      so.sample_dt = 0.0;
      so.peaks = all ? MRC_PEAKS_ALL : 0;
      assert_ok(mrc_sim_run(net, &so, &r));
      assert_ok(mrc_result_stat(r, MRC_STAT_RHS_CALLS, &calls[all]));
      assert_ok(mrc_result_stat(r, MRC_STAT_ACCEPTED, &acc[all]));
      mrc_result_free(r);
    }
    print_message("chain of 200: %lld RHS calls with every peak, %lld without, %lld steps\n", (long long)calls[1],
                  (long long)calls[0], (long long)acc[0]);
    assert_int_equal(acc[1], acc[0]);
    assert_int_equal(calls[1] - calls[0], 6 * acc[0]);
    mrc_net_free(net);
  }
}

/* The step after a reversal is one an explicit method takes stably (mrc__ode_limit_stiff): the
 * unloading branch's internal coordinate decays at about 1600 1/s, and the controller's step from
 * the smooth stretch before was 5 to 10 times beyond Dormand-Prince's stability bound there, so 2
 * to 3 attempts were rejected at each of the 6 to 8 reversals of a 1-DoF integrated crash to 1.0 s
 * (18 to 20 rejected steps per crash at rtol 1e-4; 7 to 9 with the limit, the controller's own).
 * Both peaks keep the tolerance's accuracy against a run at 1e-9. */
static void test_reversal_steps_pass(void **state) {
  static const double speeds[4] = {35.0, 45.0, 65.0, 85.0};
  int s;
  (void)state;
  for (s = 0; s < 4; s++) {
    crash_out ref, o;
    crash_run(MRC_MODEL_1DOF_INTEGRATED, speeds[s], 1e-9, &ref);
    crash_run(MRC_MODEL_1DOF_INTEGRATED, speeds[s], 1e-4, &o);
    print_message("%g km/h: %lld accepted, %lld rejected; peak errors %.2g %.2g\n", speeds[s], (long long)o.accepted,
                  (long long)o.rejected, fabs(o.peak_x - ref.peak_x) / ref.peak_x,
                  fabs(o.peak_a - ref.peak_a) / ref.peak_a);
    assert_true(o.rejected <= 10);
    assert_close(o.peak_x, ref.peak_x, 1e-5, 0.0);
    assert_close(o.peak_a, ref.peak_a, 1e-5, 0.0);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_kv_closed_form),     cmocka_unit_test(test_rk4_order),
      cmocka_unit_test(test_rk45_tolerance),     cmocka_unit_test(test_rk4_peaks),
      cmocka_unit_test(test_two_dof_modal),      cmocka_unit_test(test_series_equivalence),
      cmocka_unit_test(test_mra_energy_balance), cmocka_unit_test(test_mra_element_matches_device),
      cmocka_unit_test(test_hysteresis_exact),   cmocka_unit_test(test_hysteresis_exact_limits),
      cmocka_unit_test(test_peak_selection),     cmocka_unit_test(test_rising_peak_alone),     cmocka_unit_test(test_run_errors),
      cmocka_unit_test(test_result_accessors),   cmocka_unit_test(test_formulation_with_every_method),
      cmocka_unit_test(test_options_of_version_1_0), cmocka_unit_test(test_peaks_never_below_samples),
      cmocka_unit_test(test_monitor_kelvin_voigt), cmocka_unit_test(test_monitor_rebound_time),
      cmocka_unit_test(test_monitor_errors),     cmocka_unit_test(test_work_energy_residual),
      cmocka_unit_test(test_monitor_equals_builtin_through_massless),
      cmocka_unit_test(test_peak_fd_overflow_is_an_error),
      cmocka_unit_test(test_outputs_meet_tolerance),
      cmocka_unit_test(test_cost_falls_with_tolerance),
      cmocka_unit_test(test_peaks_take_step_accuracy),
      cmocka_unit_test(test_reversal_steps_pass),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
