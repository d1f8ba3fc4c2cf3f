/* test_net_jac.c -- the network's analytic Jacobian (src/net_jac.c, private: linked to the static
 * library) against central differences of the right-hand side at random states: a network with
 * every element kind (springs, dashpots, MRAs with constant and scheduled voltages and several
 * devices, linear and Hunt-Crossley contacts closed, crush elements loading and unloading), a
 * massless singleton and a cluster of two massless nodes, in the plain and the hysteresis-exact
 * formulation; and the paper's models. The differences are central with a relative increment of
 * 1e-6 and its half, extrapolated (truncation of fourth order, rounding about 1e-10 of the row's
 * scale); each entry is compared
 * in the scale of its row, |dJ_ij| s_j / max(max_k |J_ik| s_k, |f_i|) with s the state's
 * magnitudes, and the worst entry is printed. */
#include "mrc_test.h"

#include "net_impl.h"
#include "net_jac.h"

#include <stdlib.h>
#include <string.h>

#define NMAX 64

typedef struct zoo {
  mrc_net *net;
  int m1, m2, s1, c1, c2;              /* nodes */
  int mra_sched, mra_s1, mra_cl;       /* MRA elements */
  int crush_load, crush_unload;        /* crush elements */
} zoo;

static double uniform(unsigned *seed, double lo, double hi) {
  *seed = *seed * 1103515245u + 12345u;
  return lo + (hi - lo) * (double)((*seed >> 8) & 0xFFFFFF) / (double)0xFFFFFF;
}

static zoo build_zoo(void) {
  zoo z;
  int fx, id;
  mrc_mra *dev = NULL;
  const double cd[3] = {0.0, 0.1, 0.4}, cf[3] = {0.0, 4e4, 6e4};
  const double st[3] = {0.0, 0.05, 0.2}, sv[3] = {0.5, 2.0, 1.0};
  assert_ok(mrc_net_create(&z.net, NULL));
  assert_ok(mrc_mra_create(&dev, NULL));
  assert_ok(mrc_mra_set_voltage(dev, 1.0));
  assert_ok(mrc_net_add_fixed(z.net, 0.0, &fx));
  assert_ok(mrc_net_add_mass(z.net, 800.0, 0.0, 10.0, &z.m1));
  assert_ok(mrc_net_add_mass(z.net, 80.0, 0.0, 10.0, &z.m2));
  assert_ok(mrc_net_add_massless(z.net, 0.0, &z.s1));
  assert_ok(mrc_net_add_massless(z.net, 0.0, &z.c1));
  assert_ok(mrc_net_add_massless(z.net, 0.0, &z.c2));
  /* the occupant on the vehicle: 2 MRAs on a schedule, a spring */
  assert_ok(mrc_net_add_mra(z.net, z.m2, z.m1, dev, 2, &z.mra_sched));
  assert_ok(mrc_net_set_voltage_schedule(z.net, z.mra_sched, st, sv, 3));
  assert_ok(mrc_net_add_spring(z.net, z.m2, z.m1, 3e4, 0.01, &id));
  /* the singleton: vehicle -MRA- s1 -[spring | dashpot]- barrier */
  assert_ok(mrc_net_add_mra(z.net, z.m1, z.s1, dev, 1, &z.mra_s1));
  assert_ok(mrc_net_add_spring(z.net, z.s1, fx, 1e6, 0.0, &id));
  assert_ok(mrc_net_add_dashpot(z.net, z.s1, fx, 2e3, &id));
  /* the cluster: vehicle -dashpot- c1 -MRA- c2 -[spring | dashpot]- barrier, contacts to the barrier */
  assert_ok(mrc_net_add_dashpot(z.net, z.m1, z.c1, 500.0, &id));
  assert_ok(mrc_net_add_mra(z.net, z.c1, z.c2, dev, 3, &z.mra_cl));
  assert_ok(mrc_net_add_spring(z.net, z.c2, fx, 5e5, 0.0, &id));
  assert_ok(mrc_net_add_dashpot(z.net, z.c2, fx, 800.0, &id));
  assert_ok(mrc_net_add_contact(z.net, z.c1, fx, 1e5, 100.0, -0.3, 1.0, &id));
  assert_ok(mrc_net_add_contact(z.net, z.c2, fx, 2e6, 3e3, -0.3, 1.5, &id));
  /* crush elements to the barrier, one loading, one unloading (their states decide, below) */
  assert_ok(mrc_net_add_crush(z.net, z.m1, fx, cd, cf, 3, 1e6, &z.crush_load));
  assert_ok(mrc_net_add_crush(z.net, z.m2, fx, cd, cf, 3, 1e6, &z.crush_unload));
  assert_ok(mrc_net_finalize(z.net));
  mrc_mra_free(dev);
  return z;
}

static size_t state_index(const mrc_net *net, int var, int item) {
  size_t i = 0;
  assert_ok(mrc_net_state_index(net, var, item, &i));
  return i;
}

/* A random state of the zoo away from every mode boundary: contacts closed, crush element
 * crush_load on its curve inside a segment (d = h), crush_unload below its largest compression
 * with a positive force, every MRA's z well inside its bounds. */
static void zoo_state(const zoo *z, unsigned *seed, double *y, size_t n) {
  const mrc_net *net = z->net;
  const int mras[3] = {z->mra_sched, z->mra_s1, z->mra_cl};
  size_t i;
  int k;
  for (i = 0; i < n; ++i) y[i] = uniform(seed, 1e3, 2e4); /* energies, crush energies */
  y[state_index(net, MRC_VAR_NODE_X, z->m1)] = uniform(seed, 0.15, 0.35);
  y[state_index(net, MRC_VAR_NODE_V, z->m1)] = uniform(seed, -5.0, 10.0);
  y[state_index(net, MRC_VAR_NODE_X, z->m2)] = uniform(seed, 0.2, 0.3);
  y[state_index(net, MRC_VAR_NODE_V, z->m2)] = uniform(seed, -5.0, 10.0);
  y[state_index(net, MRC_VAR_NODE_X, z->s1)] = uniform(seed, 0.0, 0.1);
  y[state_index(net, MRC_VAR_NODE_X, z->c1)] = uniform(seed, 0.0, 0.1);
  y[state_index(net, MRC_VAR_NODE_X, z->c2)] = uniform(seed, 0.0, 0.05);
  for (k = 0; k < 3; ++k) {
    y[state_index(net, MRC_VAR_MRA_Y, mras[k])] = uniform(seed, -0.02, 0.02);
    y[state_index(net, MRC_VAR_MRA_Z, mras[k])] = uniform(seed, -4e-3, 4e-3);
    y[state_index(net, MRC_VAR_MRA_U, mras[k])] = uniform(seed, 0.0, 2.0);
  }
  y[state_index(net, MRC_VAR_CRUSH_MAX, z->crush_load)] = y[state_index(net, MRC_VAR_NODE_X, z->m1)] - 1e-3;
  /* m2's crush: h a little above d, F(h) - k_u (h - d) > 0 */
  y[state_index(net, MRC_VAR_CRUSH_MAX, z->crush_unload)] =
      y[state_index(net, MRC_VAR_NODE_X, z->m2)] + uniform(seed, 0.001, 0.02);
}

typedef int (*rhs_at)(double t, const double *y, double *dydt, void *user);

/* Whether every MRA's relative rate w = ddot - ydot and its z are clear of 0 at y (|zdot| =
 * |w| g(z) with g >= 0.6 A here): at w = 0 the law has the kink of |w|, at z = 0 (w < 0) a jump of
 * its second derivative, which the differences (moving z by up to 1e-4) would straddle. */
static int zoo_rates_clear(const zoo *z, rhs_at rhs, void *user, const double *y, size_t n) {
  const int mras[3] = {z->mra_sched, z->mra_s1, z->mra_cl};
  double f[NMAX];
  int k;
  assert_true(n <= NMAX);
  assert_int_equal(rhs(0.01, y, f, user), 0);
  for (k = 0; k < 3; ++k) {
    /* the z the evaluation used: the closed form's in the hysteresis formulation */
    const double zk = z->net->form != NULL ? z->net->wz[mras[k]] : y[state_index(z->net, MRC_VAR_MRA_Z, mras[k])];
    if (!(fabs(f[state_index(z->net, MRC_VAR_MRA_Z, mras[k])]) > 0.3)) return 0;
    if (!(fabs(zk) > 5e-4)) return 0;
  }
  return 1;
}

/* The worst entry of the analytic Jacobian against central differences of rhs at (t, y). */

static double compare(mrc_net *net, rhs_at rhs, void *user, double t, const double *y0, size_t n, const char *what) {
  static double J[NMAX * NMAX], D[NMAX * NMAX], ft[NMAX], fp[NMAX], fm[NMAX], y[NMAX], s[NMAX], f0[NMAX];
  double worst = 0.0, dt_worst = 0.0;
  size_t i, j, wi = 0, wj = 0;
  assert_true(n <= NMAX);
  memcpy(y, y0, n * sizeof(double));
  assert_int_equal(rhs(t, y, f0, user), 0);
  assert_int_equal(mrc__net_jac_callback(t, y, f0, J, ft, net), 0);
  for (j = 0; j < n; ++j) {
    const double hj = 1e-6 * (fabs(y[j]) > 1e-3 ? fabs(y[j]) : 1e-3);
    s[j] = fabs(y[j]) > 1e-3 ? fabs(y[j]) : 1e-3;
    int r;
    for (r = 0; r < 2; ++r) {
      const double hr = r == 0 ? hj : 0.5 * hj;
      y[j] = y0[j] + hr;
      assert_int_equal(rhs(t, y, fp, user), 0);
      y[j] = y0[j] - hr;
      assert_int_equal(rhs(t, y, fm, user), 0);
      y[j] = y0[j];
      for (i = 0; i < n; ++i) {
        const double dr = (fp[i] - fm[i]) / (2.0 * hr);
        /* Richardson: (4 D(h/2) - D(h)) / 3 cancels the h^2 term (the closed form of z curves
         * on the scale 1/sqrt(A (gamma + beta)) = 21 um) */
        D[i * n + j] = r == 0 ? dr : (4.0 * dr - D[i * n + j]) / 3.0;
      }
    }
  }
  for (i = 0; i < n; ++i) {
    double scale = 0.0;
    for (j = 0; j < n; ++j)
      if (fabs(D[i * n + j]) * s[j] > scale) scale = fabs(D[i * n + j]) * s[j];
    /* an entry is the change of f_i per relative change of y_j: |f_i| is its natural scale too
     * (where the row's entries cancel to far below it, the differences' rounding is of its size) */
    if (fabs(f0[i]) > scale) scale = fabs(f0[i]);
    if (scale == 0.0) scale = 1.0;
    for (j = 0; j < n; ++j) {
      const double e = fabs(J[i * n + j] - D[i * n + j]) * s[j] / scale;
      if (e > worst) {
        worst = e;
        wi = i;
        wj = j;
      }
    }
  }
  {
    /* df/dt against a central difference in t */
    const double ht = 1e-6;
    assert_int_equal(rhs(t + ht, y, fp, user), 0);
    assert_int_equal(rhs(t - ht, y, fm, user), 0);
    for (i = 0; i < n; ++i) {
      const double d = (fp[i] - fm[i]) / (2.0 * ht);
      const double e = fabs(ft[i] - d) / (fabs(d) + 1e-6 * (fabs(f0[i]) + 1.0));
      if (e > dt_worst) dt_worst = e;
    }
  }
  print_message("%-34s n = %2zu: worst entry (%2zu, %2zu) analytic %.10g, differences %.10g, relative %.2e; "
                "df/dt %.2e\n",
                what, n, wi, wj, J[wi * n + wj], D[wi * n + wj], worst, dt_worst);
  assert_le(dt_worst, 1e-5);
  return worst;
}

static int plain_rhs(double t, const double *y, double *dydt, void *net) { return mrc__net_rhs((mrc_net *)net, t, y, dydt); }

static void test_zoo_plain(void **state) {
  zoo z = build_zoo();
  size_t n = 0;
  unsigned seed = 7u;
  double y[NMAX];
  int k, compared = 0;
  (void)state;
  assert_ok(mrc_net_state_size(z.net, &n));
  for (k = 0; k < 20; ++k) {
    zoo_state(&z, &seed, y, n);
    if (!zoo_rates_clear(&z, plain_rhs, z.net, y, n)) continue;
    assert_le(compare(z.net, plain_rhs, z.net, uniform(&seed, 0.0, 0.3), y, n, "every element, plain"), 1e-6);
    compared++;
  }
  assert_ge((double)compared, 8.0);
  mrc_net_free(z.net);
}

/* In the hysteresis formulation the closed form's reference is set where the run starts; the
 * Jacobian is checked there and at states moved from it (along the same stretch). */
static void test_zoo_hysteresis(void **state) {
  zoo z = build_zoo();
  size_t n = 0, i;
  unsigned seed = 11u;
  double y[NMAX], y1[NMAX];
  int k, m, compared = 0;
  (void)state;
  assert_ok(mrc_net_state_size(z.net, &n));
  for (k = 0; k < 8; ++k) {
    mrc__form *f = NULL;
    zoo_state(&z, &seed, y, n);
    assert_ok(mrc__form_open(z.net, MRC_FORMULATION_HYSTERESIS, &f));
    assert_ok(mrc__form_start(f, 0.0, y));
    for (m = 0; m < 3; ++m) {
      memcpy(y1, y, n * sizeof(double));
      for (i = 0; i < n; ++i) y1[i] *= 1.0 + (m == 0 ? 0.0 : uniform(&seed, -1e-3, 1e-3));
      if (!zoo_rates_clear(&z, mrc__form_rhs_callback, f, y1, n)) continue;
      assert_le(compare(z.net, mrc__form_rhs_callback, f, 0.01, y1, n, "every element, hysteresis-exact"), 1e-6);
      compared++;
    }
    mrc__form_close(f);
  }
  assert_ge((double)compared, 8.0);
  mrc_net_free(z.net);
}

/* The paper's 1-DoF models (the extended one has its massless series node) at their initial state
 * and at states of a run. */
static void test_paper_models(void **state) {
  const int models[3] = {MRC_MODEL_1DOF_INTEGRATED, MRC_MODEL_1DOF_EXTENDED, MRC_MODEL_2DOF_EXTENDED_M2};
  int k, formulation;
  (void)state;
  for (k = 0; k < 3; ++k) {
    for (formulation = 0; formulation < 2; ++formulation) {
      mrc_net *net = NULL;
      mrc__form *f = NULL;
      size_t n = 0, i;
      double y[NMAX];
      unsigned seed = 3u;
      char what[64];
      assert_ok(mrc_model_build(models[k], NULL, NULL, &net));
      assert_ok(mrc_net_state_size(net, &n));
      assert_ok(mrc_net_initial_state(net, y, n));
      for (i = 0; i < n; ++i) y[i] += uniform(&seed, 1e-4, 2e-3);
      assert_ok(mrc__form_open(net, formulation, &f));
      assert_ok(mrc__form_start(f, 0.0, y));
      snprintf(what, sizeof what, "model %d, %s", models[k], formulation ? "hysteresis-exact" : "plain");
      assert_le(compare(net, mrc__form_rhs_callback, f, 0.0, y, n, what), 1e-6);
      mrc__form_close(f);
      mrc_net_free(net);
    }
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_zoo_plain),
      cmocka_unit_test(test_zoo_hysteresis),
      cmocka_unit_test(test_paper_models),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
