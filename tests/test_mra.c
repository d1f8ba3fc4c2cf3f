/* test_mra.c -- tests of the MRA device (the paper's eqs 1-7 with Table 2): parameters and their
 * validation, state handling, the model-exchange evaluations against the equations written out
 * by hand, and co-simulation (mrc_mra_advance) against independent truth: closed forms of the
 * Bouc-Wen law, the voltage filter and the viscous energy, and a reference that integrates the
 * model-exchange derivatives along the same interpolated stroke with classical RK4 at a tiny
 * fixed step. Also checked: the bound on z, dissipation per cycle and its growth with voltage,
 * error codes that leave the device unchanged, and that nothing allocates after creation. */
#include "mrc_test.h"

#include <float.h>
#include <stdlib.h>
#include <string.h>

/* ---- helpers -------------------------------------------------------------------------------- */

/* Allocator that counts its calls, to see who allocates what. */
typedef struct counting_alloc {
  int allocs, frees;
} counting_alloc;

static void *count_alloc(void *ctx, size_t size) {
  ((counting_alloc *)ctx)->allocs++;
  return malloc(size);
}

static void count_free(void *ctx, void *p) {
  if (p != NULL) ((counting_alloc *)ctx)->frees++;
  free(p);
}

/* Everything observable about a device, to prove that a failing call changed nothing. */
typedef struct snapshot {
  double p[MRC_MRA_PARAM_COUNT], s[3], volts, t, d, ddot, energy;
} snapshot;

static void take(const mrc_mra *m, snapshot *s) {
  int k;
  for (k = 0; k < MRC_MRA_PARAM_COUNT; ++k) assert_ok(mrc_mra_get(m, k, &s->p[k]));
  assert_ok(mrc_mra_get_state(m, s->s));
  assert_ok(mrc_mra_get_voltage(m, &s->volts));
  assert_ok(mrc_mra_time(m, &s->t));
  assert_ok(mrc_mra_get_stroke(m, &s->d, &s->ddot));
  assert_ok(mrc_mra_energy(m, &s->energy));
}

static void assert_unchanged(const mrc_mra *m, const snapshot *before) {
  snapshot now;
  take(m, &now);
  assert_memory_equal(&now, before, sizeof now);
}

static void assert_errmsg_has(const mrc_mra *m, const char *a, const char *b) {
  const char *msg = mrc_mra_errmsg(m);
  if (strstr(msg, a) == NULL || (b != NULL && strstr(msg, b) == NULL)) {
    print_error("message \"%s\" should name \"%s\"%s%s\n", msg, a, b ? " and " : "", b ? b : "");
    fail();
  }
}

static double zmax_default(void) { return sqrt(301.0 / (3.63e6 + 3.63e6)); } /* (A/(beta+gamma))^(1/n) */

/* Strokes: the paper's characterisation (1.5 cm at 2.5 Hz), and a crash-like cubic (10 m/s at
 * impact, decaying to 0 at 30 ms, then rebounding). The cubic is reproduced exactly by the cubic
 * Hermite interpolation of the device for every host step, so one reference serves all. */
#define SINE_AMP 0.015
#define SINE_OMEGA (2.0 * 3.14159265358979323846 * 2.5)
static void stroke_sine(double t, double *d, double *v) {
  *d = SINE_AMP * sin(SINE_OMEGA * t);
  *v = SINE_AMP * SINE_OMEGA * cos(SINE_OMEGA * t);
}

#define CRASH_V0 10.0
#define CRASH_T1 0.03
#define CRASH_T2 0.06
static void stroke_crash(double t, double *d, double *v) {
  *d = CRASH_V0 * (t - (1.0 / CRASH_T1 + 1.0 / CRASH_T2) * t * t / 2.0 + t * t * t / (3.0 * CRASH_T1 * CRASH_T2));
  *v = CRASH_V0 * (1.0 - t / CRASH_T1) * (1.0 - t / CRASH_T2);
}

typedef void (*stroke_fn)(double t, double *d, double *v);

/* The stroke a co-simulated device sees inside one host step [0, dt], written in the Hermite
 * basis (the library uses the power form), or linear with a constant rate. */
typedef struct test_path {
  int linear;
  double dt, d0, v0, d1, v1;
} test_path;

static void path_at(const test_path *p, double tau, double *d, double *v) {
  const double s = tau / p->dt;
  if (p->linear) {
    *d = p->d0 + s * (p->d1 - p->d0);
    *v = (p->d1 - p->d0) / p->dt;
  } else {
    const double h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s), h10 = s * (1.0 - s) * (1.0 - s);
    const double h01 = s * s * (3.0 - 2.0 * s), h11 = s * s * (s - 1.0);
    const double g00 = 6.0 * s * (s - 1.0), g10 = (1.0 - s) * (1.0 - 3.0 * s), g11 = s * (3.0 * s - 2.0);
    *d = h00 * p->d0 + h10 * p->dt * p->v0 + h01 * p->d1 + h11 * p->dt * p->v1;
    *v = (g00 * (p->d0 - p->d1)) / p->dt + g10 * p->v0 + g11 * p->v1;
  }
}

/* (y, z, u, E)' by the model-exchange functions along a path. */
static void ref_rhs(const mrc_mra *m, const test_path *p, double tau, const double *Y, double *f) {
  double d, v, F;
  path_at(p, tau, &d, &v);
  assert_ok(mrc_mra_derivs(m, Y, d, v, f));
  assert_ok(mrc_mra_force(m, Y, d, v, &F));
  f[3] = F * v;
}

/* Classical RK4 over one host step with n equal sub-steps. */
static void ref_rk4(const mrc_mra *m, const test_path *p, double *Y, int n) {
  const double h = p->dt / n;
  double k1[4], k2[4], k3[4], k4[4], Z[4];
  int i, j;
  for (i = 0; i < n; ++i) {
    const double t = i * h;
    ref_rhs(m, p, t, Y, k1);
    for (j = 0; j < 4; ++j) Z[j] = Y[j] + 0.5 * h * k1[j];
    ref_rhs(m, p, t + 0.5 * h, Z, k2);
    for (j = 0; j < 4; ++j) Z[j] = Y[j] + 0.5 * h * k2[j];
    ref_rhs(m, p, t + 0.5 * h, Z, k3);
    for (j = 0; j < 4; ++j) Z[j] = Y[j] + h * k3[j];
    ref_rhs(m, p, t + h, Z, k4);
    for (j = 0; j < 4; ++j) Y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
  }
}

/* Co-simulates a fresh device at `volts` over [0, t_end] at host step dt, feeding the exact
 * stroke and rate at step ends, beside a reference RK4 (sub-step <= h_ref) along the same
 * interpolated stroke, and returns the largest force difference at step ends, the peak |F|, and
 * the energy difference at the end and the reference energy. */
typedef struct cosim_cmp {
  double max_dF, peak_F, max_dE, E_ref, max_abs_z;
} cosim_cmp;

static cosim_cmp cosim_vs_reference(stroke_fn stroke, double volts, int interp, double dt, double t_end,
                                    double h_ref) {
  mrc_mra *m;
  cosim_cmp r = {0.0, 0.0, 0.0, 0.0, 0.0};
  double Y[4], d0, v0;
  const long steps = lround(t_end / dt);
  const int nsub = (int)ceil(dt / h_ref - 1e-9);
  long i;
  assert_ok(mrc_mra_create(&m, NULL));
  assert_ok(mrc_mra_set_voltage(m, volts));
  assert_ok(mrc_mra_reset(m));
  assert_ok(mrc_mra_set_interp(m, interp));
  stroke(0.0, &d0, &v0);
  assert_ok(mrc_mra_set_stroke(m, d0, v0));
  assert_ok(mrc_mra_get_state(m, Y));
  Y[3] = 0.0;
  for (i = 0; i < steps; ++i) {
    test_path p;
    double F, F_ref, E, d1, v1;
    p.linear = interp == MRC_INTERP_LINEAR;
    p.dt = dt;
    stroke((double)i * dt, &p.d0, &p.v0);
    stroke((double)(i + 1) * dt, &p.d1, &p.v1);
    d1 = p.d1;
    v1 = p.v1;
    ref_rk4(m, &p, Y, nsub);
    assert_ok(mrc_mra_force(m, Y, d1, p.linear ? (p.d1 - p.d0) / dt : v1, &F_ref));
    assert_ok(mrc_mra_advance(m, dt, d1, v1, &F));
    assert_ok(mrc_mra_energy(m, &E));
    if (fabs(F - F_ref) > r.max_dF) r.max_dF = fabs(F - F_ref);
    if (fabs(F_ref) > r.peak_F) r.peak_F = fabs(F_ref);
    if (fabs(E - Y[3]) > r.max_dE) r.max_dE = fabs(E - Y[3]);
    {
      double s[3];
      assert_ok(mrc_mra_get_state(m, s));
      if (fabs(s[1]) > r.max_abs_z) r.max_abs_z = fabs(s[1]);
    }
  }
  r.E_ref = Y[3];
  mrc_mra_free(m);
  return r;
}

/* ---- parameters ----------------------------------------------------------------------------- */

static void test_defaults_names_bounds(void **st) {
  /* Table 2 of the paper, SI units, in key order. */
  static const double table2[14] = {2100, 350, 28300, 295, 14000, 69500, 4690, 500, 0.143, 3.63e6, 3.63e6, 301, 2, 190};
  static const char *names[14] = {"c0a", "c0b", "c1a", "c1b", "alpha_a", "alpha_b", "k0",
                                  "k1",  "x0",  "gamma", "beta", "A", "n", "eta"};
  mrc_mra *m;
  double v, lo, hi, s[3];
  int k;
  (void)st;
  assert_ok(mrc_mra_create(&m, NULL));
  for (k = 0; k < MRC_MRA_PARAM_COUNT; ++k) {
    assert_ok(mrc_mra_get(m, k, &v));
    assert_close(v, table2[k], 0.0, 0.0);
    assert_ok(mrc_mra_param_default(k, &v));
    assert_close(v, table2[k], 0.0, 0.0);
    assert_string_equal(mrc_mra_param_name(k), names[k]);
    assert_ok(mrc_mra_param_bounds(k, &lo, &hi));
    assert_gt(hi, DBL_MAX); /* +inf */
    if (k == MRC_MRA_X0) {
      assert_lt(lo, -DBL_MAX); /* -inf */
    } else if (k == MRC_MRA_N) {
      assert_close(lo, 1.0, 0.0, 0.0);
    } else {
      assert_close(lo, 0.0, 0.0, 0.0);
    }
  }
  assert_null(mrc_mra_param_name(-1));
  assert_null(mrc_mra_param_name(MRC_MRA_PARAM_COUNT));
  assert_status(mrc_mra_param_default(MRC_MRA_PARAM_COUNT, &v), MRC_ERR_KEY);
  assert_status(mrc_mra_param_default(0, NULL), MRC_ERR_NULL);
  assert_status(mrc_mra_param_bounds(-1, &lo, &hi), MRC_ERR_KEY);
  assert_status(mrc_mra_param_bounds(0, NULL, &hi), MRC_ERR_NULL);
  /* A fresh device: voltage 0, reset state, nothing absorbed, no failure recorded. */
  assert_ok(mrc_mra_get_voltage(m, &v));
  assert_close(v, 0.0, 0.0, 0.0);
  assert_ok(mrc_mra_get_state(m, s));
  for (k = 0; k < 3; ++k) assert_close(s[k], 0.0, 0.0, 0.0);
  assert_ok(mrc_mra_energy(m, &v));
  assert_close(v, 0.0, 0.0, 0.0);
  assert_ok(mrc_mra_time(m, &v));
  assert_close(v, 0.0, 0.0, 0.0);
  assert_string_equal(mrc_mra_errmsg(m), "");
  mrc_mra_free(m);
}

static void test_set_get_and_validation(void **st) {
  mrc_mra *m;
  snapshot before;
  double v;
  int k;
  (void)st;
  assert_ok(mrc_mra_create(&m, NULL));
  for (k = 0; k < MRC_MRA_PARAM_COUNT; ++k) {
    const double good = (k == MRC_MRA_X0) ? -0.25 : 1.5 + k;
    assert_ok(mrc_mra_set(m, k, good));
    assert_ok(mrc_mra_get(m, k, &v));
    assert_close(v, good, 0.0, 0.0);
  }
  for (k = 0; k < MRC_MRA_PARAM_COUNT; ++k) {
    const double bad[3] = {NAN, INFINITY, -INFINITY};
    int i;
    for (i = 0; i < 3; ++i) {
      take(m, &before);
      assert_status(mrc_mra_set(m, k, bad[i]), MRC_ERR_VALUE);
      assert_errmsg_has(m, mrc_mra_param_name(k), "not finite");
      assert_unchanged(m, &before);
    }
    if (k != MRC_MRA_X0) { /* every parameter but the accumulator offset is non-negative */
      take(m, &before);
      assert_status(mrc_mra_set(m, k, -2.5), MRC_ERR_VALUE);
      assert_errmsg_has(m, mrc_mra_param_name(k), "-2.5");
      assert_unchanged(m, &before);
    }
  }
  take(m, &before);
  assert_status(mrc_mra_set(m, MRC_MRA_N, 0.75), MRC_ERR_VALUE);
  assert_errmsg_has(m, "n = 0.75", ">= 1");
  assert_status(mrc_mra_set(m, MRC_MRA_ETA, 0.0), MRC_ERR_VALUE);
  assert_errmsg_has(m, "eta", "> 0");
  assert_unchanged(m, &before);
  assert_ok(mrc_mra_set(m, MRC_MRA_N, 1.0));   /* the bound of n is inclusive */
  assert_ok(mrc_mra_set(m, MRC_MRA_ETA, 1e-9)); /* eta only needs to be positive */
  assert_ok(mrc_mra_set(m, MRC_MRA_X0, 0.0));
  /* Joint condition c0a + c1a > 0: either may be 0, not both. */
  assert_ok(mrc_mra_set(m, MRC_MRA_C0A, 0.0));
  take(m, &before);
  assert_status(mrc_mra_set(m, MRC_MRA_C1A, 0.0), MRC_ERR_VALUE);
  assert_errmsg_has(m, "c1a", "c0a + c1a");
  assert_unchanged(m, &before);
  assert_ok(mrc_mra_set(m, MRC_MRA_C0A, 3.0));
  assert_ok(mrc_mra_set(m, MRC_MRA_C1A, 0.0));
  take(m, &before);
  assert_status(mrc_mra_set(m, MRC_MRA_C0A, 0.0), MRC_ERR_VALUE);
  assert_unchanged(m, &before);
  /* Unknown keys and NULL. */
  assert_status(mrc_mra_set(m, -1, 1.0), MRC_ERR_KEY);
  assert_errmsg_has(m, "-1", NULL);
  assert_status(mrc_mra_set(m, MRC_MRA_PARAM_COUNT, 1.0), MRC_ERR_KEY);
  assert_status(mrc_mra_get(m, 99, &v), MRC_ERR_KEY);
  assert_errmsg_has(m, "99", NULL);
  assert_status(mrc_mra_get(m, 0, NULL), MRC_ERR_NULL);
  assert_unchanged(m, &before);
  assert_status(mrc_mra_set(NULL, 0, 1.0), MRC_ERR_NULL);
  assert_status(mrc_mra_get(NULL, 0, &v), MRC_ERR_NULL);
  assert_int_not_equal(strlen(mrc_mra_errmsg(NULL)), 0);
  mrc_mra_free(m);
}

static void test_state_voltage_reset(void **st) {
  mrc_mra *m;
  snapshot before;
  double s[3] = {0.01, -0.002, 1.2}, r[3], v, d, dd, E, t;
  int i;
  (void)st;
  assert_ok(mrc_mra_create(&m, NULL));
  assert_ok(mrc_mra_set_voltage(m, 2.25));
  assert_ok(mrc_mra_get_voltage(m, &v));
  assert_close(v, 2.25, 0.0, 0.0);
  assert_ok(mrc_mra_set_state(m, s));
  assert_ok(mrc_mra_get_state(m, r));
  assert_memory_equal(r, s, sizeof s);
  for (i = 0; i < 3; ++i) {
    double bad[3];
    memcpy(bad, s, sizeof bad);
    bad[i] = (i == 1) ? INFINITY : NAN;
    take(m, &before);
    assert_status(mrc_mra_set_state(m, bad), MRC_ERR_VALUE);
    assert_errmsg_has(m, i == 0 ? "y" : i == 1 ? "z" : "u", "not finite");
    assert_unchanged(m, &before);
  }
  {
    const double neg_u[3] = {0.0, 0.0, -0.1};
    assert_status(mrc_mra_set_state(m, neg_u), MRC_ERR_VALUE);
    assert_errmsg_has(m, "u = -0.1", ">= 0");
  }
  assert_status(mrc_mra_set_state(m, NULL), MRC_ERR_NULL);
  assert_status(mrc_mra_set_voltage(m, -0.5), MRC_ERR_VALUE);
  assert_errmsg_has(m, "-0.5", "voltage");
  assert_status(mrc_mra_set_voltage(m, NAN), MRC_ERR_VALUE);
  assert_unchanged(m, &before);
  /* History, then reset: y = z = 0, u = commanded voltage, time/stroke/energy 0, parameters kept. */
  assert_ok(mrc_mra_set_stroke(m, 0.0, 0.5));
  assert_ok(mrc_mra_advance(m, 1e-3, 5e-4, 0.5, NULL));
  assert_ok(mrc_mra_set(m, MRC_MRA_K1, 777.0));
  assert_ok(mrc_mra_reset(m));
  assert_ok(mrc_mra_get_state(m, r));
  assert_close(r[0], 0.0, 0.0, 0.0);
  assert_close(r[1], 0.0, 0.0, 0.0);
  assert_close(r[2], 2.25, 0.0, 0.0);
  assert_ok(mrc_mra_get_stroke(m, &d, &dd));
  assert_ok(mrc_mra_energy(m, &E));
  assert_ok(mrc_mra_time(m, &t));
  assert_close(d, 0.0, 0.0, 0.0);
  assert_close(dd, 0.0, 0.0, 0.0);
  assert_close(E, 0.0, 0.0, 0.0);
  assert_close(t, 0.0, 0.0, 0.0);
  assert_ok(mrc_mra_get(m, MRC_MRA_K1, &v));
  assert_close(v, 777.0, 0.0, 0.0);
  assert_status(mrc_mra_reset(NULL), MRC_ERR_NULL);
  mrc_mra_free(m);
}

/* ---- model exchange ------------------------------------------------------------------------- */

static void test_affine_force_derivs_by_hand(void **st) {
  /* Non-default parameters, so that nothing coincides by accident. */
  const double c0a = 2100, c0b = 350, c1a = 28300, c1b = 295, aa = 14000, ab = 69500, k0 = 4690, k1 = 500;
  const double x0 = 0.143, gam = 3.63e6, bet = 2.1e6, A = 301, eta = 190, v = 1.7;
  const double s[3] = {0.0123, -0.0041, 0.8}; /* y, z, u */
  const double d = 0.0311, dd = -0.47;
  mrc_mra *m;
  double f0, c, F, ds[3];
  int k;
  (void)st;
  assert_ok(mrc_mra_create(&m, NULL));
  assert_ok(mrc_mra_set(m, MRC_MRA_BETA, bet));
  assert_ok(mrc_mra_set_voltage(m, v));
  {
    /* eqs 4-6, eq 2, eq 1, eq 3 with n = 2 (z|z|^(n-1) = z|z|, |z|^n = z^2), eq 7 */
    const double u = s[2], alpha = aa + ab * u, c0 = c0a + c0b * u, c1 = c1a + c1b * u;
    const double ydot = (alpha * s[1] + c0 * dd + k0 * (d - s[0])) / (c0 + c1);
    const double F_hand = c1 * ydot + k1 * (d - x0);
    const double w = dd - ydot;
    const double zdot = -gam * fabs(w) * s[1] * fabs(s[1]) - bet * w * s[1] * s[1] + A * w;
    const double udot = -eta * (u - v);
    assert_ok(mrc_mra_affine(m, s, d, &f0, &c));
    assert_ok(mrc_mra_force(m, s, d, dd, &F));
    assert_close(F, f0 + c * dd, 1e-14, 0.0);
    assert_close(F, F_hand, 1e-13, 0.0);
    assert_close(c, c0 * c1 / (c0 + c1), 1e-15, 0.0);
    assert_ok(mrc_mra_derivs(m, s, d, dd, ds));
    assert_close(ds[0], ydot, 1e-13, 0.0);
    assert_close(ds[1], zdot, 1e-12, 0.0);
    assert_close(ds[2], udot, 1e-14, 0.0);
  }
  /* General exponent: |z|^n with pow. */
  assert_ok(mrc_mra_set(m, MRC_MRA_N, 1.5));
  {
    const double u = s[2], alpha = aa + ab * u, c0 = c0a + c0b * u, c1 = c1a + c1b * u;
    const double ydot = (alpha * s[1] + c0 * dd + k0 * (d - s[0])) / (c0 + c1), w = dd - ydot;
    const double az = fabs(s[1]);
    const double zdot = -gam * fabs(w) * s[1] * pow(az, 0.5) - bet * w * pow(az, 1.5) + A * w;
    assert_ok(mrc_mra_derivs(m, s, d, dd, ds));
    assert_close(ds[1], zdot, 1e-12, 0.0);
  }
  /* NULL state means the device's own state; nothing is modified. */
  assert_ok(mrc_mra_set_state(m, s));
  {
    double F1, F2, ds1[3], ds2[3], after[3];
    assert_ok(mrc_mra_force(m, NULL, d, dd, &F1));
    assert_ok(mrc_mra_force(m, s, d, dd, &F2));
    assert_close(F1, F2, 0.0, 0.0);
    assert_ok(mrc_mra_derivs(m, NULL, d, dd, ds1));
    assert_ok(mrc_mra_derivs(m, s, d, dd, ds2));
    assert_memory_equal(ds1, ds2, sizeof ds1);
    assert_ok(mrc_mra_get_state(m, after));
    assert_memory_equal(after, s, sizeof after);
  }
  /* Bad inputs of the pure evaluations. */
  {
    snapshot before;
    const double bad_state[3] = {0.0, NAN, 0.0};
    take(m, &before);
    assert_status(mrc_mra_force(m, NULL, NAN, dd, &F), MRC_ERR_VALUE);
    assert_errmsg_has(m, "stroke d", NULL);
    assert_status(mrc_mra_derivs(m, NULL, d, INFINITY, ds), MRC_ERR_VALUE);
    assert_errmsg_has(m, "ddot", NULL);
    assert_status(mrc_mra_affine(m, NULL, -INFINITY, &f0, &c), MRC_ERR_VALUE);
    assert_status(mrc_mra_force(m, bad_state, d, dd, &F), MRC_ERR_VALUE);
    assert_errmsg_has(m, "state z", NULL);
    assert_status(mrc_mra_force(m, NULL, d, dd, NULL), MRC_ERR_NULL);
    assert_status(mrc_mra_affine(m, NULL, d, NULL, &c), MRC_ERR_NULL);
    assert_status(mrc_mra_affine(m, NULL, d, &f0, NULL), MRC_ERR_NULL);
    assert_status(mrc_mra_derivs(m, NULL, d, dd, NULL), MRC_ERR_NULL);
    assert_status(mrc_mra_force(NULL, s, d, dd, &F), MRC_ERR_NULL);
    assert_status(mrc_mra_affine(NULL, s, d, &f0, &c), MRC_ERR_NULL);
    assert_status(mrc_mra_derivs(NULL, s, d, dd, ds), MRC_ERR_NULL);
    assert_unchanged(m, &before);
  }
  for (k = 0; k < 3; ++k) assert_lt(fabs(ds[k]), HUGE_VAL); /* finite */
  mrc_mra_free(m);
}

/* ---- co-simulation against a reference ------------------------------------------------------ */

/* The characterisation stroke over one cycle from reset, at the top voltage. Reference RK4 with
 * sub-steps <= 2e-6 s: halving it moves the reference force by < 2e-9 of the peak, so it is far
 * tighter than the 1e-6 asked of the device. */
static void test_cosim_sine_matches_reference(void **st) {
  const double host[4] = {1e-5, 1e-4, 1e-3, 1e-2};
  int i;
  (void)st;
  for (i = 0; i < 4; ++i) {
    const cosim_cmp r = cosim_vs_reference(stroke_sine, 2.25, MRC_INTERP_HERMITE, host[i], 0.4, 2e-6);
    print_message("sine, host step %g s: max |F - F_ref| = %.2e of the peak, |E - E_ref| = %.2e of E\n", host[i],
                  r.max_dF / r.peak_F, r.max_dE / r.E_ref);
    assert_gt(r.peak_F, 1000.0);
    assert_close(r.max_dF, 0.0, 0.0, 1e-6 * r.peak_F);
    assert_gt(r.E_ref, 10.0);
    assert_close(r.max_dE, 0.0, 0.0, 1e-6 * r.E_ref);
  }
}

static void test_cosim_linear_interp_matches_reference(void **st) {
  const double host[2] = {1e-4, 1e-2};
  int i;
  (void)st;
  for (i = 0; i < 2; ++i) {
    const cosim_cmp r = cosim_vs_reference(stroke_sine, 0.75, MRC_INTERP_LINEAR, host[i], 0.4, 2e-6);
    print_message("sine, linear stroke, host step %g s: max |F - F_ref| = %.2e of the peak, |E - E_ref| = %.2e of E\n",
                  host[i], r.max_dF / r.peak_F, r.max_dE / r.E_ref);
    assert_close(r.max_dF, 0.0, 0.0, 1e-6 * r.peak_F);
    assert_close(r.max_dE, 0.0, 0.0, 1e-6 * r.E_ref);
  }
}

/* Crash-like stroke at host steps 1e-6 .. 1e-2 s. The stroke is a cubic, which the Hermite
 * interpolation reproduces at any host step, so one reference (RK4 at 1e-7 s, where the stiff
 * eigenvalue near -1e6 1/s gives h*lambda = 0.1; halving it moves the force by < 1e-11 of the
 * peak) is sampled at every microsecond and compared with each run at its step ends. */
static void test_cosim_crash_matches_reference(void **st) {
  const double host[5] = {1e-6, 1e-5, 1e-4, 1e-3, 1e-2};
  const double t_end = 0.04;
  const long n_us = 40000;
  double *F_ref = malloc(sizeof(double) * (size_t)(n_us + 1));
  double *E_ref = malloc(sizeof(double) * (size_t)(n_us + 1));
  double Y[4] = {0.0, 0.0, 2.25, 0.0}, peak = 0.0;
  mrc_mra *m;
  long i;
  int h;
  (void)st;
  assert_non_null(F_ref);
  assert_non_null(E_ref);
  assert_ok(mrc_mra_create(&m, NULL));
  assert_ok(mrc_mra_set_voltage(m, 2.25));
  F_ref[0] = 0.0;
  E_ref[0] = 0.0;
  for (i = 0; i < n_us; ++i) {
    test_path p;
    p.linear = 0;
    p.dt = t_end / (double)n_us;
    stroke_crash((double)i * p.dt, &p.d0, &p.v0);
    stroke_crash((double)(i + 1) * p.dt, &p.d1, &p.v1);
    ref_rk4(m, &p, Y, 10);
    assert_ok(mrc_mra_force(m, Y, p.d1, p.v1, &F_ref[i + 1]));
    E_ref[i + 1] = Y[3];
    if (fabs(F_ref[i + 1]) > peak) peak = fabs(F_ref[i + 1]);
  }
  assert_gt(peak, 2e4); /* c*ddot alone is about 19.5 kN at impact */
  for (h = 0; h < 5; ++h) {
    const long every = lround(host[h] / (t_end / (double)n_us));
    double max_dF = 0.0, max_dE = 0.0, d0, v0;
    assert_ok(mrc_mra_reset(m));
    stroke_crash(0.0, &d0, &v0);
    assert_ok(mrc_mra_set_stroke(m, d0, v0));
    for (i = every; i <= n_us; i += every) {
      double d, v, F, E;
      stroke_crash((double)i * (t_end / (double)n_us), &d, &v);
      assert_ok(mrc_mra_advance(m, host[h], d, v, &F));
      assert_ok(mrc_mra_energy(m, &E));
      if (fabs(F - F_ref[i]) > max_dF) max_dF = fabs(F - F_ref[i]);
      if (fabs(E - E_ref[i]) > max_dE) max_dE = fabs(E - E_ref[i]);
    }
    print_message("crash, host step %g s: max |F - F_ref| = %.2e of the peak, |E - E_ref| = %.2e of E\n", host[h],
                  max_dF / peak, max_dE / E_ref[n_us]);
    assert_close(max_dF, 0.0, 0.0, 1e-6 * peak);
    assert_close(max_dE, 0.0, 0.0, 1e-6 * E_ref[n_us]);
  }
  mrc_mra_free(m);
  free(F_ref);
  free(E_ref);
}

/* ---- co-simulation against closed forms ----------------------------------------------------- */

/* With alpha = 0, c0 = 0 and k0 = 0, eq 2 gives ydot = 0, so xdot - ydot = ddot and eq 3 is the
 * pure Bouc-Wen law along the stroke. For gamma = beta, n = 2, z >= 0 and a rising stroke,
 * dz/dd = A - 2 gamma z^2, so z = z_max tanh(sqrt(2 A gamma) d); for n = 1,
 * z = A/(2 gamma) (1 - exp(-2 gamma d)). The force is then k1 (d - x0) alone, so the energy is
 * k1 ((d - x0)^2 - x0^2)/2. The stroke is 10 m/s, the stiffest the device meets in a crash. */
static void test_cosim_bouc_wen_closed_form(void **st) {
  const double host[5] = {1e-6, 1e-5, 1e-4, 1e-3, 1e-2};
  const double gam = 3.63e6, A = 301.0, k1 = 500.0, x0 = 0.143, rate = 10.0;
  int h, n;
  (void)st;
  for (n = 1; n <= 2; ++n) {
    for (h = 0; h < 5; ++h) {
      mrc_mra *m;
      const long steps = lround(0.01 / host[h]);
      long i;
      double max_dz = 0.0, s[3], E;
      assert_ok(mrc_mra_create(&m, NULL));
      assert_ok(mrc_mra_set(m, MRC_MRA_ALPHA_A, 0.0));
      assert_ok(mrc_mra_set(m, MRC_MRA_ALPHA_B, 0.0));
      assert_ok(mrc_mra_set(m, MRC_MRA_C0A, 0.0));
      assert_ok(mrc_mra_set(m, MRC_MRA_C0B, 0.0));
      assert_ok(mrc_mra_set(m, MRC_MRA_K0, 0.0));
      assert_ok(mrc_mra_set(m, MRC_MRA_N, (double)n));
      assert_ok(mrc_mra_set_voltage(m, 1.0));
      assert_ok(mrc_mra_reset(m));
      assert_ok(mrc_mra_set_stroke(m, 0.0, rate));
      for (i = 1; i <= steps; ++i) {
        const double d = rate * host[h] * (double)i;
        const double z = n == 2 ? sqrt(A / (2.0 * gam)) * tanh(sqrt(2.0 * A * gam) * d)
                                : A / (2.0 * gam) * (1.0 - exp(-2.0 * gam * d));
        double F;
        assert_ok(mrc_mra_advance(m, host[h], d, rate, &F));
        assert_ok(mrc_mra_get_state(m, s));
        assert_close(s[0], 0.0, 0.0, 0.0); /* ydot = 0 exactly */
        if (fabs(s[1] - z) > max_dz) max_dz = fabs(s[1] - z);
        assert_close(F, k1 * (d - x0), 1e-14, 0.0);
      }
      /* z reaches 4e-3 m (n = 2) or 4e-5 m (n = 1) */
      assert_close(max_dz, 0.0, 0.0, 1e-8 * (n == 2 ? sqrt(A / (2.0 * gam)) : A / (2.0 * gam)));
      assert_ok(mrc_mra_energy(m, &E));
      assert_close(E, k1 * ((0.1 - x0) * (0.1 - x0) - x0 * x0) / 2.0, 1e-9, 0.0);
      mrc_mra_free(m);
    }
  }
}

/* The voltage filter, eq 7: u(t) = v + (u0 - v) exp(-eta t), at rest. */
static void test_cosim_voltage_filter_closed_form(void **st) {
  mrc_mra *m;
  const double s0[3] = {0.0, 0.0, 0.0}, v = 2.25, eta = 190.0;
  int i;
  (void)st;
  assert_ok(mrc_mra_create(&m, NULL));
  assert_ok(mrc_mra_set_voltage(m, v));
  assert_ok(mrc_mra_set_state(m, s0));
  for (i = 1; i <= 50; ++i) {
    double s[3];
    assert_ok(mrc_mra_advance(m, 1e-3, 0.0, 0.0, NULL));
    assert_ok(mrc_mra_get_state(m, s));
    assert_close(s[2], v * (1.0 - exp(-eta * 1e-3 * i)), 1e-9, 1e-12);
  }
  mrc_mra_free(m);
}

/* With alpha = 0 and k0 = 0 the force is viscous plus the spring: F = c ddot + k1 (d - x0) with
 * c = c0 c1/(c0 + c1) at u = v, so the energy over the crash cubic is
 * c * int ddot^2 dt + k1 ((d - x0)^2 - x0^2)/2, the integral of a quartic done exactly below. */
static void test_cosim_viscous_energy_closed_form(void **st) {
  const double v = 1.5, c0 = 2100 + 350 * v, c1 = 28300 + 295 * v, c = c0 * c1 / (c0 + c1);
  const double k1 = 500, x0 = 0.143, T = 0.04;
  /* ddot = V0 (1 - t/T1)(1 - t/T2) = V0 (1 + p t + q t^2) with p = -(1/T1 + 1/T2), q = 1/(T1 T2);
   * ddot^2 / V0^2 = 1 + 2p t + (p^2 + 2q) t^2 + 2pq t^3 + q^2 t^4. */
  const double p = -(1.0 / CRASH_T1 + 1.0 / CRASH_T2), q = 1.0 / (CRASH_T1 * CRASH_T2);
  const double int_v2 = CRASH_V0 * CRASH_V0 *
                        (T + p * T * T + (p * p + 2.0 * q) * T * T * T / 3.0 + p * q * T * T * T * T / 2.0 +
                         q * q * T * T * T * T * T / 5.0);
  double dT, vT;
  int h;
  (void)st;
  stroke_crash(T, &dT, &vT);
  for (h = 0; h < 3; ++h) {
    const double dt = h == 0 ? 1e-5 : h == 1 ? 1e-3 : 1e-2;
    const long steps = lround(T / dt);
    mrc_mra *m;
    long i;
    double E, d0, v0;
    assert_ok(mrc_mra_create(&m, NULL));
    assert_ok(mrc_mra_set(m, MRC_MRA_ALPHA_A, 0.0));
    assert_ok(mrc_mra_set(m, MRC_MRA_ALPHA_B, 0.0));
    assert_ok(mrc_mra_set(m, MRC_MRA_K0, 0.0));
    assert_ok(mrc_mra_set_voltage(m, v));
    assert_ok(mrc_mra_reset(m));
    stroke_crash(0.0, &d0, &v0);
    assert_ok(mrc_mra_set_stroke(m, d0, v0));
    for (i = 1; i <= steps; ++i) {
      double d, vv;
      stroke_crash(dt * (double)i, &d, &vv);
      assert_ok(mrc_mra_advance(m, dt, d, vv, NULL));
    }
    assert_ok(mrc_mra_energy(m, &E));
    assert_close(E, c * int_v2 + k1 * ((dT - x0) * (dT - x0) - x0 * x0) / 2.0, 1e-9, 0.0);
    mrc_mra_free(m);
  }
}

/* ---- physical properties -------------------------------------------------------------------- */

/* Started inside |z| <= z_max = (A/(beta+gamma))^(1/n), z stays inside: on the crash stroke
 * (z is driven hard against the bound at 10 m/s) and on the characterisation, from several
 * starting points. The integration may approach the bound to within its tolerance (1e-10
 * relative); a violation by more than that would be a defect of the method. */
static void test_z_stays_bounded(void **st) {
  const double zmax = zmax_default(), starts[3] = {-0.999, 0.0, 0.9};
  int i, k;
  (void)st;
  for (k = 0; k < 2; ++k) {
    for (i = 0; i < 3; ++i) {
      mrc_mra *m;
      const double s0[3] = {0.0, starts[i] * zmax, 2.25};
      const double dt = k == 0 ? 1e-4 : 1e-3, t_end = k == 0 ? 0.04 : 0.8;
      const long steps = lround(t_end / dt);
      long j;
      double d0, v0, max_z = 0.0;
      assert_ok(mrc_mra_create(&m, NULL));
      assert_ok(mrc_mra_set_voltage(m, 2.25));
      assert_ok(mrc_mra_set_state(m, s0));
      (k == 0 ? stroke_crash : stroke_sine)(0.0, &d0, &v0);
      assert_ok(mrc_mra_set_stroke(m, d0, v0));
      for (j = 1; j <= steps; ++j) {
        double d, v, s[3];
        (k == 0 ? stroke_crash : stroke_sine)(dt * (double)j, &d, &v);
        assert_ok(mrc_mra_advance(m, dt, d, v, NULL));
        assert_ok(mrc_mra_get_state(m, s));
        if (fabs(s[1]) > max_z) max_z = fabs(s[1]);
      }
      assert_le(max_z, zmax * (1.0 + 1e-10));
      assert_gt(max_z, 0.99 * zmax); /* the bound is reached, so the check has teeth */
      mrc_mra_free(m);
    }
  }
}

/* Characterisation at 0, 0.75, 1.5, 2.25 V: every cycle dissipates energy, the 3rd and 4th cycles
 * agree (settled), and the dissipation and the force range grow with the voltage. The loops run
 * as the paper describes Fig. 4: clockwise in the force-displacement plane (the closed integral
 * of F dx, which the trapezoidal rule on the samples must also give to 1e-3, is positive) and
 * anti-clockwise in the force-velocity plane (the closed integral of F dxdot is negative). */
static void test_dissipation_grows_with_voltage(void **st) {
  const double volts[4] = {0.0, 0.75, 1.5, 2.25}, dt = 1e-4, period = 0.4;
  const long per_cycle = lround(period / dt);
  double prev_E = 0.0, prev_range = 0.0;
  int iv;
  (void)st;
  for (iv = 0; iv < 4; ++iv) {
    mrc_mra *m;
    double E_cycle[4], E_start = 0.0, fmax = -INFINITY, fmin = INFINITY, d0, v0;
    int cyc;
    assert_ok(mrc_mra_create(&m, NULL));
    assert_ok(mrc_mra_set_voltage(m, volts[iv]));
    assert_ok(mrc_mra_reset(m));
    stroke_sine(0.0, &d0, &v0);
    assert_ok(mrc_mra_set_stroke(m, d0, v0));
    double F_prev = 0.0, d_prev = d0, v_prev = v0, loop_Fdx = 0.0, loop_Fdv = 0.0;
    for (cyc = 0; cyc < 4; ++cyc) {
      long j;
      double E;
      for (j = 1; j <= per_cycle; ++j) {
        double d, v, F;
        stroke_sine(dt * (double)(cyc * per_cycle + j), &d, &v);
        assert_ok(mrc_mra_advance(m, dt, d, v, &F));
        if (cyc == 2) {
          if (F > fmax) fmax = F;
          if (F < fmin) fmin = F;
          loop_Fdx += 0.5 * (F + F_prev) * (d - d_prev);
          loop_Fdv += 0.5 * (F + F_prev) * (v - v_prev);
        }
        F_prev = F;
        d_prev = d;
        v_prev = v;
      }
      assert_ok(mrc_mra_energy(m, &E));
      E_cycle[cyc] = E - E_start;
      E_start = E;
      assert_gt(E_cycle[cyc], 0.0);
    }
    assert_close(E_cycle[3], E_cycle[2], 1e-6, 0.0);
    assert_close(loop_Fdx, E_cycle[2], 1e-3, 0.0);
    assert_lt(loop_Fdv, -0.1 * E_cycle[2]);
    assert_gt(E_cycle[2], prev_E * 1.2);
    assert_gt(fmax - fmin, prev_range * 1.2);
    prev_E = E_cycle[2];
    prev_range = fmax - fmin;
    mrc_mra_free(m);
  }
}

/* ---- errors and memory ---------------------------------------------------------------------- */

static void test_cosim_bad_inputs_leave_device_unchanged(void **st) {
  mrc_mra *m;
  snapshot before;
  double F, t, E, v, d;
  int64_t n;
  (void)st;
  assert_ok(mrc_mra_create(&m, NULL));
  assert_ok(mrc_mra_set_voltage(m, 1.5));
  assert_ok(mrc_mra_reset(m));
  assert_ok(mrc_mra_set_stroke(m, 0.0, 0.2));
  assert_ok(mrc_mra_advance(m, 1e-3, 2e-4, 0.2, &F));
  take(m, &before);
  assert_status(mrc_mra_advance(m, 0.0, 0.0, 0.0, &F), MRC_ERR_ARG);
  assert_errmsg_has(m, "dt = 0", NULL);
  assert_status(mrc_mra_advance(m, -1e-3, 0.0, 0.0, &F), MRC_ERR_ARG);
  assert_status(mrc_mra_advance(m, NAN, 0.0, 0.0, &F), MRC_ERR_ARG);
  assert_status(mrc_mra_advance(m, INFINITY, 0.0, 0.0, &F), MRC_ERR_ARG);
  assert_status(mrc_mra_advance(m, 1e-3, NAN, 0.0, &F), MRC_ERR_VALUE);
  assert_errmsg_has(m, "stroke d = nan", NULL);
  assert_status(mrc_mra_advance(m, 1e-3, 0.0, -INFINITY, &F), MRC_ERR_VALUE);
  assert_errmsg_has(m, "ddot = -inf", NULL);
  assert_status(mrc_mra_set_stroke(m, NAN, 0.0), MRC_ERR_VALUE);
  assert_status(mrc_mra_set_stroke(m, 0.0, INFINITY), MRC_ERR_VALUE);
  assert_status(mrc_mra_set_interp(m, 2), MRC_ERR_KEY);
  assert_errmsg_has(m, "interpolation 2", NULL);
  assert_status(mrc_mra_set_interp(m, -1), MRC_ERR_KEY);
  assert_status(mrc_mra_stat(m, MRC_STAT_COUNT, &n), MRC_ERR_KEY);
  assert_status(mrc_mra_stat(m, MRC_STAT_STEPS, NULL), MRC_ERR_NULL);
  assert_status(mrc_mra_time(m, NULL), MRC_ERR_NULL);
  assert_status(mrc_mra_energy(m, NULL), MRC_ERR_NULL);
  assert_status(mrc_mra_get_stroke(m, &d, NULL), MRC_ERR_NULL);
  assert_status(mrc_mra_get_voltage(m, NULL), MRC_ERR_NULL);
  assert_status(mrc_mra_get_state(m, NULL), MRC_ERR_NULL);
  assert_unchanged(m, &before);
  /* NULL handles everywhere. */
  assert_status(mrc_mra_advance(NULL, 1e-3, 0.0, 0.0, &F), MRC_ERR_NULL);
  assert_status(mrc_mra_set_stroke(NULL, 0.0, 0.0), MRC_ERR_NULL);
  assert_status(mrc_mra_set_interp(NULL, MRC_INTERP_LINEAR), MRC_ERR_NULL);
  assert_status(mrc_mra_time(NULL, &t), MRC_ERR_NULL);
  assert_status(mrc_mra_energy(NULL, &E), MRC_ERR_NULL);
  assert_status(mrc_mra_get_stroke(NULL, &d, &v), MRC_ERR_NULL);
  assert_status(mrc_mra_set_voltage(NULL, 1.0), MRC_ERR_NULL);
  assert_status(mrc_mra_get_voltage(NULL, &v), MRC_ERR_NULL);
  {
    double s3[3] = {0.0, 0.0, 0.0};
    assert_status(mrc_mra_get_state(NULL, s3), MRC_ERR_NULL);
    assert_status(mrc_mra_set_state(NULL, s3), MRC_ERR_NULL);
  }
  assert_status(mrc_mra_stat(NULL, MRC_STAT_STEPS, &n), MRC_ERR_NULL);
  assert_status(mrc_mra_create(NULL, NULL), MRC_ERR_NULL);
  {
    mrc_mra *other = m;
    assert_status(mrc_mra_clone(NULL, &other, NULL), MRC_ERR_NULL);
    assert_null(other); /* a failed create or clone leaves NULL behind */
    assert_status(mrc_mra_clone(m, NULL, NULL), MRC_ERR_NULL);
  }
  mrc_mra_free(NULL);
  /* The device still works, continuing from where it was: a failed call is not a step. */
  assert_ok(mrc_mra_advance(m, 1e-3, 4e-4, 0.2, &F));
  assert_ok(mrc_mra_time(m, &t));
  assert_close(t, 2e-3, 1e-15, 0.0);
  mrc_mra_free(m);
}

/* Stiff parameters beyond what the integrator can follow make it give up with a status, not a
 * NaN, and leave the device as it was. */
static void test_cosim_failure_leaves_device_unchanged(void **st) {
  mrc_mra *m;
  snapshot before;
  double F;
  (void)st;
  assert_ok(mrc_mra_create(&m, NULL));
  assert_ok(mrc_mra_set(m, MRC_MRA_A, 1e300));
  assert_ok(mrc_mra_set(m, MRC_MRA_GAMMA, 0.0));
  assert_ok(mrc_mra_set(m, MRC_MRA_BETA, 0.0));
  assert_ok(mrc_mra_set_stroke(m, 0.0, 1e10));
  take(m, &before);
  assert_status(mrc_mra_advance(m, 1e-3, 1e7, 1e10, &F), MRC_ERR_CONVERGENCE);
  assert_int_not_equal(strlen(mrc_mra_errmsg(m)), 0);
  assert_unchanged(m, &before);
  mrc_mra_free(m);
}

/* Finite inputs that overflow (c0a = DBL_MAX makes c0*c1 infinite) are errors with outputs left
 * untouched, never an infinite or NaN result; the device works again once the value is sane. */
static void test_overflow_is_an_error(void **st) {
  mrc_mra *m;
  snapshot before;
  double F = 7.0, f0 = 7.0, c = 7.0, ds[3];
  (void)st;
  assert_ok(mrc_mra_create(&m, NULL));
  assert_ok(mrc_mra_set(m, MRC_MRA_C0A, DBL_MAX));
  assert_status(mrc_mra_force(m, NULL, 0.1, 1.0, &F), MRC_ERR_VALUE);
  assert_errmsg_has(m, "mrc_mra_force: F = ", "overflow");
  assert_close(F, 7.0, 0.0, 0.0);
  assert_status(mrc_mra_affine(m, NULL, 0.1, &f0, &c), MRC_ERR_VALUE);
  assert_errmsg_has(m, "mrc_mra_affine: c = inf", NULL);
  assert_close(f0, 7.0, 0.0, 0.0);
  assert_close(c, 7.0, 0.0, 0.0);
  assert_ok(mrc_mra_derivs(m, NULL, 0.1, 1.0, ds)); /* ydot = c0 ddot/(c0 + c1): finite */
  assert_ok(mrc_mra_set(m, MRC_MRA_A, DBL_MAX));      /* zdot = A w overflows */
  ds[1] = 7.0;
  assert_ok(mrc_mra_set(m, MRC_MRA_C0A, 2100.0));
  assert_status(mrc_mra_derivs(m, NULL, 0.1, 10.0, ds), MRC_ERR_VALUE);
  assert_errmsg_has(m, "mrc_mra_derivs: zdot = inf", NULL);
  assert_close(ds[1], 7.0, 0.0, 0.0);
  assert_ok(mrc_mra_set(m, MRC_MRA_A, 301.0));
  assert_ok(mrc_mra_set(m, MRC_MRA_C0A, DBL_MAX));
  assert_ok(mrc_mra_set_stroke(m, 0.0, 1.0));
  take(m, &before);
  assert_status(mrc_mra_advance(m, 1e-3, 1e-3, 1.0, &F), MRC_ERR_VALUE);
  assert_errmsg_has(m, "mrc_mra_advance", "overflow");
  assert_unchanged(m, &before);
  assert_ok(mrc_mra_set(m, MRC_MRA_C0A, 2100.0));
  assert_ok(mrc_mra_force(m, NULL, 0.1, 1.0, &F));
  assert_ok(mrc_mra_advance(m, 1e-3, 1e-3, 1.0, &F));
  mrc_mra_free(m);
}

/* A host step too short to mean anything is a bad argument, not a failed integration: below the
 * documented floor of 1e-15 s (1e-300 s used to report MRC_ERR_CONVERGENCE). */
static void test_tiny_host_step_is_an_argument_error(void **st) {
  mrc_mra *m;
  snapshot before;
  double F;
  (void)st;
  assert_ok(mrc_mra_create(&m, NULL));
  assert_ok(mrc_mra_set_stroke(m, 0.0, 12.8));
  take(m, &before);
  assert_status(mrc_mra_advance(m, 1e-300, 0.0, 12.8, &F), MRC_ERR_ARG);
  assert_errmsg_has(m, "dt = 1e-300 s is below the floor", NULL);
  assert_status(mrc_mra_advance(m, 5e-16, 0.0, 12.8, &F), MRC_ERR_ARG);
  assert_unchanged(m, &before);
  assert_ok(mrc_mra_advance(m, 1e-15, 1.28e-14, 12.8, &F)); /* the floor itself is accepted */
  mrc_mra_free(m);
  /* Above the floor but lost in the device time: at t = 1e10 s an ulp is 1.9e-6 s. */
  assert_ok(mrc_mra_create(&m, NULL));
  assert_ok(mrc_mra_advance(m, 1e10, 0.0, 0.0, &F));
  take(m, &before);
  assert_status(mrc_mra_advance(m, 1e-7, 0.0, 0.0, &F), MRC_ERR_ARG);
  assert_errmsg_has(m, "lost in the device time", "t + dt == t");
  assert_unchanged(m, &before);
  mrc_mra_free(m);
}

/* A state the device produces is one it accepts: from u = 0 at 0 V eq 7 keeps u = 0 exactly, and
 * the integration's last ulps must not leave it negative (these host steps gave u = -4.05e-16 and
 * -7.85e-16, which mrc_mra_set_state then refused). */
static void test_advanced_state_can_be_set_again(void **st) {
  static const double dts[] = {0.01594323, 0.004389, 0.004457, 0.004462};
  size_t k;
  (void)st;
  for (k = 0; k < sizeof dts / sizeof *dts; ++k) {
    mrc_mra *m;
    double F, s[3];
    assert_ok(mrc_mra_create(&m, NULL));
    assert_ok(mrc_mra_advance(m, dts[k], 12.8 * dts[k], 12.8, &F));
    assert_ok(mrc_mra_get_state(m, s));
    assert_ge(s[2], 0.0);
    assert_ok(mrc_mra_set_state(m, s));
    mrc_mra_free(m);
  }
}

/* A host step far too long for its stroke (50,000 s along the cubic Hermite path from 10 m/s to
 * -4.6 m/s, found by fuzzing) fails with MRC_ERR_CONVERGENCE after a bounded number of internal
 * step attempts (20,000, documented; it used to take a million, 0.8 s), leaves the device as it
 * was, and says what to do. A sane host step takes at most a few thousand attempts (below). */
static void test_hopeless_host_step_gives_up_promptly(void **st) {
  mrc_mra *m;
  double F, s0[3], s1[3], t0, t1;
  int64_t n0, n1;
  (void)st;
  assert_ok(mrc_mra_create(&m, NULL));
  assert_ok(mrc_mra_set(m, MRC_MRA_C1A, 400.0));
  assert_ok(mrc_mra_set_voltage(m, 2.25));
  assert_ok(mrc_mra_reset(m));
  assert_ok(mrc_mra_advance(m, 1e-3, 0.01, 10.0, &F));
  assert_ok(mrc_mra_get_state(m, s0));
  assert_ok(mrc_mra_time(m, &t0));
  assert_ok(mrc_mra_stat(m, MRC_STAT_STEPS, &n0));
  assert_status(mrc_mra_advance(m, 5e4, 0.26677500572213314, -4.6384374761577778, &F), MRC_ERR_CONVERGENCE);
  assert_ok(mrc_mra_stat(m, MRC_STAT_STEPS, &n1));
  assert_le((double)(n1 - n0), 20000.0);
  assert_non_null(strstr(mrc_mra_errmsg(m), "split it"));
  assert_ok(mrc_mra_get_state(m, s1));
  assert_ok(mrc_mra_time(m, &t1));
  assert_memory_equal(s0, s1, sizeof s0);
  assert_close(t1, t0, 0.0, 0.0);
  /* the device still works: a one-second host step along the same kind of stroke */
  assert_ok(mrc_mra_stat(m, MRC_STAT_STEPS, &n0));
  assert_ok(mrc_mra_advance(m, 1.0, 0.02, -4.6, &F));
  assert_ok(mrc_mra_stat(m, MRC_STAT_STEPS, &n1));
  assert_le((double)(n1 - n0), 10000.0);
  mrc_mra_free(m);
}

/* mrc_mra_affine does not take ddot: finite f0 and c can still give an F = f0 + c*ddot that
 * overflows, which mrc_mra_force refuses (MRC_ERR_VALUE, f untouched) while affine is OK. */
static void test_force_overflow_at_huge_rate(void **st) {
  mrc_mra *m;
  double f0, c, f = -1.0;
  (void)st;
  assert_ok(mrc_mra_create(&m, NULL));
  assert_ok(mrc_mra_affine(m, NULL, 0.3, &f0, &c));
  assert_gt(c, 1.0);
  assert_status(mrc_mra_force(m, NULL, 0.3, DBL_MAX, &f), MRC_ERR_VALUE);
  assert_close(f, -1.0, 0.0, 0.0);
  assert_ok(mrc_mra_force(m, NULL, 0.3, DBL_MAX / (4.0 * c), &f));
  assert_close(f, f0 + c * (DBL_MAX / (4.0 * c)), 1e-15, 0.0);
  mrc_mra_free(m);
}

static void test_allocator_and_no_allocation_after_create(void **st) {
  counting_alloc ca = {0, 0};
  const mrc_allocator a = {count_alloc, count_free, &ca};
  mrc_mra *m, *c;
  double s[3], ds[3], F, f0, cc, E1, E2;
  int i;
  (void)st;
  assert_ok(mrc_mra_create(&m, &a));
  assert_int_equal(ca.allocs, 1);
  assert_ok(mrc_mra_set_voltage(m, 2.25));
  assert_ok(mrc_mra_reset(m));
  assert_ok(mrc_mra_set_stroke(m, 0.0, 0.2));
  for (i = 1; i <= 200; ++i) {
    assert_ok(mrc_mra_advance(m, 1e-3, 0.01 * sin(0.1 * i), 0.1 * cos(0.1 * i), &F));
    assert_ok(mrc_mra_get_state(m, s));
    assert_ok(mrc_mra_derivs(m, s, 0.01, 0.1, ds));
    assert_ok(mrc_mra_force(m, NULL, 0.01, 0.1, &F));
    assert_ok(mrc_mra_affine(m, NULL, 0.01, &f0, &cc));
  }
  (void)mrc_mra_advance(m, -1.0, 0.0, 0.0, &F);
  assert_int_equal(ca.allocs, 1);
  assert_int_equal(ca.frees, 0);
  /* A clone takes its own allocator and carries the whole history: both continue identically. */
  assert_ok(mrc_mra_clone(m, &c, &a));
  assert_int_equal(ca.allocs, 2);
  assert_string_equal(mrc_mra_errmsg(c), "");
  for (i = 201; i <= 260; ++i) {
    double F1, F2;
    assert_ok(mrc_mra_advance(m, 1e-3, 0.01 * sin(0.1 * i), 0.1 * cos(0.1 * i), &F1));
    assert_ok(mrc_mra_advance(c, 1e-3, 0.01 * sin(0.1 * i), 0.1 * cos(0.1 * i), &F2));
    assert_close(F1, F2, 0.0, 0.0);
  }
  assert_ok(mrc_mra_energy(m, &E1));
  assert_ok(mrc_mra_energy(c, &E2));
  assert_close(E1, E2, 0.0, 0.0);
  assert_gt(E1, 0.0);
  assert_int_equal(ca.allocs, 2);
  mrc_mra_free(c);
  mrc_mra_free(m);
  assert_int_equal(ca.frees, 2);
}

/* The step size is carried across host steps: at a host step much shorter than the internal step
 * the device needs about one internal step per call, not a fresh start-up sequence each time. */
static void test_step_size_is_carried(void **st) {
  mrc_mra *m;
  int64_t steps, acc, rej;
  const long n = 20000;
  long i;
  (void)st;
  assert_ok(mrc_mra_create(&m, NULL));
  assert_ok(mrc_mra_set_voltage(m, 2.25));
  assert_ok(mrc_mra_reset(m));
  {
    double d0, v0;
    stroke_sine(0.0, &d0, &v0);
    assert_ok(mrc_mra_set_stroke(m, d0, v0));
  }
  for (i = 1; i <= n; ++i) {
    double d, v;
    stroke_sine(1e-5 * (double)i, &d, &v);
    assert_ok(mrc_mra_advance(m, 1e-5, d, v, NULL));
  }
  assert_ok(mrc_mra_stat(m, MRC_STAT_STEPS, &steps));
  assert_ok(mrc_mra_stat(m, MRC_STAT_ACCEPTED, &acc));
  assert_ok(mrc_mra_stat(m, MRC_STAT_REJECTED, &rej));
  assert_int_equal(steps, acc + rej);
  assert_ge((double)acc, (double)n);
  assert_lt((double)acc, (double)(n + n / 20));
  mrc_mra_free(m);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_defaults_names_bounds),
      cmocka_unit_test(test_set_get_and_validation),
      cmocka_unit_test(test_state_voltage_reset),
      cmocka_unit_test(test_affine_force_derivs_by_hand),
      cmocka_unit_test(test_cosim_sine_matches_reference),
      cmocka_unit_test(test_cosim_linear_interp_matches_reference),
      cmocka_unit_test(test_cosim_crash_matches_reference),
      cmocka_unit_test(test_cosim_bouc_wen_closed_form),
      cmocka_unit_test(test_cosim_voltage_filter_closed_form),
      cmocka_unit_test(test_cosim_viscous_energy_closed_form),
      cmocka_unit_test(test_z_stays_bounded),
      cmocka_unit_test(test_dissipation_grows_with_voltage),
      cmocka_unit_test(test_cosim_bad_inputs_leave_device_unchanged),
      cmocka_unit_test(test_cosim_failure_leaves_device_unchanged),
      cmocka_unit_test(test_allocator_and_no_allocation_after_create),
      cmocka_unit_test(test_step_size_is_carried),
      cmocka_unit_test(test_overflow_is_an_error),
      cmocka_unit_test(test_tiny_host_step_is_an_argument_error),
      cmocka_unit_test(test_advanced_state_can_be_set_again),
      cmocka_unit_test(test_hopeless_host_step_gives_up_promptly),
      cmocka_unit_test(test_force_overflow_at_huge_rate),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
