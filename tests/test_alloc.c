/* test_alloc.c -- the hot paths allocate nothing. A counting allocator is handed to every handle;
 * then (1) mrc_net_rhs and mrc_net_eval on many random states of a parallel and a series MRA
 * network make no allocation at all; (2) the generic integrators allocate nothing after creation,
 * however many steps they take and whatever dense output is asked for; (3) a crash run allocates
 * a fixed number of blocks whatever the number of steps: the count of a run is the same at
 * t_end 0.05 s and 0.3 s and at rtol 1e-5 and 1e-9 (RK4: at two step sizes), for every method,
 * with stored series (and without, for RK45_HYST), while the step counts differ several-fold; (4)
 * every block a run takes is returned, by mrc_result_free on success and by the run itself when
 * it fails; (5) an allocator with only one of alloc and free is refused by every function that
 * takes an allocator, and one with neither is the default; (6) a run with user monitors takes one
 * block more (the store of their zero crossings) whatever its steps. The allocator is shown to be
 * in use (the counts are not zero), so none of this can pass by the library bypassing it. */
#include "mrc_test.h"

#include <stdlib.h>
#include <string.h>

/* A 10 km/h impact: the stiffness, and so the step count of the explicit methods, grows with the
 * speed, and the code paths this test watches are those of any crash. */
#define V0 (10.0 / 3.6)

/* ---- the counting allocator -------------------------------------------------------------- */

typedef struct counter {
  long allocs;      /* calls of alloc */
  long outstanding; /* blocks not yet freed */
} counter;

static void *count_alloc(void *ctx, size_t size) {
  counter *c = (counter *)ctx;
  void *p = malloc(size);
  if (p != NULL) {
    c->allocs++;
    c->outstanding++;
  }
  return p;
}

static void count_free(void *ctx, void *ptr) {
  counter *c = (counter *)ctx;
  if (ptr != NULL) c->outstanding--;
  free(ptr);
}

static mrc_allocator counting(counter *c) {
  mrc_allocator a;
  memset(c, 0, sizeof *c);
  a.alloc = count_alloc;
  a.free = count_free;
  a.ctx = c;
  return a;
}

/* ---- test networks ----------------------------------------------------------------------- */

/* Two Table 2 devices at 2.25 V, filter starting at u = 0 (the paper's crash set-up). */
static mrc_mra *crash_device(const mrc_allocator *a) {
  mrc_mra *dev = NULL;
  const double s0[3] = {0.0, 0.0, 0.0};
  assert_ok(mrc_mra_create(&dev, a));
  assert_ok(mrc_mra_set_voltage(dev, 2.25));
  assert_ok(mrc_mra_set_state(dev, s0));
  return dev;
}

/* 1-DoF integrated: M -[k2 | c2 | 2 x MRA]- barrier (elements in parallel, no massless node). */
static mrc_net *net_parallel(const mrc_allocator *a) {
  mrc_net *net = NULL;
  mrc_mra *dev = crash_device(a);
  int wall, m;
  assert_ok(mrc_net_create(&net, a));
  assert_ok(mrc_net_add_fixed(net, 0.0, &wall));
  assert_ok(mrc_net_add_mass(net, 873.0, 0.0, V0, &m));
  assert_ok(mrc_net_add_spring(net, m, wall, 344150.0, 0.0, NULL));
  assert_ok(mrc_net_add_dashpot(net, m, wall, 2427.0, NULL));
  assert_ok(mrc_net_add_mra(net, m, wall, dev, 2, NULL));
  assert_ok(mrc_net_finalize(net));
  mrc_mra_free(dev);
  return net;
}

/* 2-DoF extended M1: M2 -[k4 | c4]- M1 -[2 x MRA]- s1 -[k3 | c3]- barrier, with the MRA on a
 * piecewise-linear voltage schedule: the massless-node solve and the schedule lookup are on the
 * hot path too. */
static mrc_net *net_series(const mrc_allocator *a) {
  mrc_net *net = NULL;
  mrc_mra *dev = crash_device(a);
  const double ts[3] = {0.0, 0.02, 0.1}, vs[3] = {2.25, 1.0, 2.25};
  int wall, m1, m2, s1, mra;
  assert_ok(mrc_net_create(&net, a));
  assert_ok(mrc_net_add_fixed(net, 0.0, &wall));
  assert_ok(mrc_net_add_mass(net, 582.0, 0.0, V0, &m1));
  assert_ok(mrc_net_add_mass(net, 291.0, 0.0, V0, &m2));
  assert_ok(mrc_net_add_massless(net, 0.0, &s1));
  assert_ok(mrc_net_add_spring(net, m2, m1, 45821.0, 0.0, NULL));
  assert_ok(mrc_net_add_dashpot(net, m2, m1, 11196.0, NULL));
  assert_ok(mrc_net_add_mra(net, m1, s1, dev, 2, &mra));
  assert_ok(mrc_net_add_spring(net, s1, wall, 74681.0, 0.0, NULL));
  assert_ok(mrc_net_add_dashpot(net, s1, wall, 18176.0, NULL));
  assert_ok(mrc_net_set_voltage_schedule(net, mra, ts, vs, 3));
  assert_ok(mrc_net_finalize(net));
  mrc_mra_free(dev);
  return net;
}

typedef mrc_net *(*net_builder)(const mrc_allocator *a);
static const net_builder builders[2] = {net_parallel, net_series};

/* ---- (1) the network right-hand side -------------------------------------------------------- */

/* xorshift64*: reproducible states without global state */
static double uniform(uint64_t *s, double lo, double hi) {
  *s ^= *s >> 12;
  *s ^= *s << 25;
  *s ^= *s >> 27;
  return lo + (hi - lo) * (double)((*s * UINT64_C(2685821657736338717)) >> 11) * (1.0 / 9007199254740992.0);
}

/* A random state of the network: positions and velocities of crash size, MRA z inside the
 * Bouc-Wen bounds (|z| < sqrt(A/(gamma+beta)) = 6.4 mm), u in [0, 2.25] V. */
static void random_state(const mrc_net *net, double *y, size_t n, uint64_t *seed) {
  int ne, i;
  size_t k;
  for (k = 0; k < n; k++) y[k] = uniform(seed, -1.0, 1.0);
  assert_ok(mrc_net_element_count(net, &ne));
  for (i = 0; i < ne; i++) {
    size_t iz, iu;
    if (mrc_net_state_index(net, MRC_VAR_MRA_Z, i, &iz) != MRC_OK) continue;
    assert_ok(mrc_net_state_index(net, MRC_VAR_MRA_U, i, &iu));
    y[iz] = uniform(seed, -6e-3, 6e-3);
    y[iu] = uniform(seed, 0.0, 2.25);
  }
}

static void test_rhs_never_allocates(void **state) {
  int b;
  (void)state;
  for (b = 0; b < 2; b++) {
    counter c;
    const mrc_allocator a = counting(&c);
    mrc_net *net = builders[b](&a);
    uint64_t seed = b == 0 ? UINT64_C(0x9e3779b97f4a7c15) : UINT64_C(0xd1b54a32d192ed03);
    double y[32], dydt[32], x[8], v[8], acc[8], d[8], dd[8], f[8];
    size_t n;
    long before;
    int k;
    assert_ok(mrc_net_state_size(net, &n));
    assert_true(n <= 32);
    assert_true(c.allocs > 0); /* the network does use the allocator */
    before = c.allocs;
    for (k = 0; k < 2000; k++) {
      random_state(net, y, n, &seed);
      assert_ok(mrc_net_rhs(net, uniform(&seed, 0.0, 0.3), y, dydt));
      assert_ok(mrc_net_rhs_callback(0.01, y, dydt, net));
      assert_ok(mrc_net_eval(net, 0.01, y, x, v, acc, d, dd, f));
    }
    assert_int_equal(c.allocs, before);
    mrc_net_free(net);
    assert_int_equal(c.outstanding, 0);
  }
}

/* ---- (2) the generic integrators ------------------------------------------------------------ */

/* A damped oscillator, y'' + 0.1 y' + 4 y = 0. */
static int oscillator(double t, const double *y, double *dydt, void *user) {
  (void)t;
  (void)user;
  dydt[0] = y[1];
  dydt[1] = -4.0 * y[0] - 0.1 * y[1];
  return 0;
}

static void test_ode_steps_never_allocate(void **state) {
  const int methods[2] = {MRC_METHOD_RK4, MRC_METHOD_RK45};
  int k;
  (void)state;
  for (k = 0; k < 2; k++) {
    counter c;
    const mrc_allocator a = counting(&c);
    mrc_ode_options o;
    mrc_ode *ode = NULL;
    const double y0[2] = {1.0, 0.0};
    double y[2], t_prev, t_now;
    long before;
    int64_t accepted = 0;
    int i;
    assert_ok(mrc_ode_options_init(&o, sizeof o));
    o.method = methods[k];
    o.h = methods[k] == MRC_METHOD_RK4 ? 1e-3 : 0.0;
    o.rtol = 1e-9;
    o.atol = 1e-12;
    assert_ok(mrc_ode_create(&ode, 2, &o, &a));
    assert_true(c.allocs > 0);
    before = c.allocs;
    assert_ok(mrc_ode_init(ode, oscillator, NULL, 0.0, y0));
    for (i = 0; i < 5000; i++) {
      assert_ok(mrc_ode_step(ode, 1e6));
      assert_ok(mrc_ode_last_step(ode, &t_prev, &t_now, NULL));
      assert_ok(mrc_ode_dense(ode, 0.5 * (t_prev + t_now), y));
    }
    assert_ok(mrc_ode_evolve(ode, t_now + 1.0, y));
    assert_ok(mrc_ode_init(ode, oscillator, NULL, 0.0, y0)); /* a restart allocates nothing either */
    assert_ok(mrc_ode_evolve(ode, 3.0, y));
    assert_ok(mrc_ode_stat(ode, MRC_STAT_ACCEPTED, &accepted));
    assert_true(accepted > 10);
    assert_int_equal(c.allocs, before);
    mrc_ode_free(ode);
    assert_int_equal(c.outstanding, 0);
  }
}

/* ---- (3) and (4) crash runs -------------------------------------------------------------- */

typedef struct run_count {
  long allocs;   /* blocks taken by mrc_sim_run */
  int64_t steps; /* accepted steps of the run */
} run_count;

static run_count counted_run(mrc_net *net, counter *c, int method, double tol, double t_end, double sample_dt) {
  mrc_sim_options o;
  mrc_result *r = NULL;
  run_count rc;
  const long base = c->outstanding, before = c->allocs;
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.method = method;
  if (method == MRC_METHOD_RK4) {
    o.ode.h = tol; /* for RK4 the second parameter is the fixed step */
  } else {
    o.ode.rtol = tol;
    o.ode.atol = tol * 1e-3;
  }
  o.t_end = t_end;
  o.sample_dt = sample_dt;
  assert_ok(mrc_sim_run(net, &o, &r));
  rc.allocs = c->allocs - before;
  assert_ok(mrc_result_stat(r, MRC_STAT_ACCEPTED, &rc.steps));
  mrc_result_free(r);
  assert_int_equal(c->outstanding, base); /* everything the run took came back */
  return rc;
}

static void test_run_allocations_do_not_grow_with_steps(void **state) {
  const int methods[3] = {MRC_METHOD_RK4, MRC_METHOD_RK45, MRC_METHOD_RK45_HYST};
  /* loose and tight: rtol for the adaptive methods, the step for RK4 (both inside its stability
   * limit, about 11 us on these networks at 10 km/h) */
  const double loose[3] = {8e-6, 1e-5, 1e-5}, tight[3] = {4e-6, 1e-9, 1e-9};
  /* with stored series (1 ms) for every method; peaks only as well for the cheap method (the
   * explicit methods' hundreds of thousands of steps are what makes this test take time) */
  const double sample_dts[2] = {1e-3, 0.0};
  int b, k, s;
  (void)state;
  for (b = 0; b < 2; b++) {
    counter c;
    const mrc_allocator a = counting(&c);
    mrc_net *net = builders[b](&a);
    for (k = 0; k < 3; k++) {
      for (s = 0; s < (methods[k] == MRC_METHOD_RK45_HYST ? 2 : 1); s++) {
        const run_count short_loose = counted_run(net, &c, methods[k], loose[k], 0.05, sample_dts[s]);
        const run_count long_loose = counted_run(net, &c, methods[k], loose[k], 0.3, sample_dts[s]);
        const run_count short_tight = counted_run(net, &c, methods[k], tight[k], 0.05, sample_dts[s]);
        const run_count long_tight = counted_run(net, &c, methods[k], tight[k], 0.3, sample_dts[s]);
        /* the comparison means something: longer and tighter runs take more steps, the longest
         * and tightest more than twice as many as the shortest and loosest (RK45 is held to its
         * stability limit, so its tolerance changes its step count little) */
        assert_true(long_loose.steps > short_loose.steps);
        assert_true(long_tight.steps > short_tight.steps);
        assert_true(short_tight.steps > short_loose.steps);
        assert_true(long_tight.steps > long_loose.steps);
        assert_true(long_tight.steps > 2 * short_loose.steps);
        assert_true(short_loose.allocs > 0);
        assert_int_equal(long_loose.allocs, short_loose.allocs);
        assert_int_equal(short_tight.allocs, short_loose.allocs);
        assert_int_equal(long_tight.allocs, short_loose.allocs);
      }
    }
    mrc_net_free(net);
    assert_int_equal(c.outstanding, 0);
  }
}

/* A user monitor: g0 = x of node 1 less 0.1 mm (it crosses 0 in the first millisecond), g1 = its
 * velocity. */
static int monitor_x_v(double t, const double *y, const double *x, const double *v, const double *a,
                       const double *d, const double *ddot, const double *f, double *g, void *user) {
  (void)t, (void)y, (void)a, (void)d, (void)ddot, (void)f, (void)user;
  g[0] = x[1] - 1e-4;
  g[1] = v[1];
  return 0;
}

/* With user monitors too, a run's blocks do not grow with its steps: one more than without
 * (the store of zero crossings, which doubles from 64 only when that many are found). */
static void test_monitored_run_allocations(void **state) {
  counter c;
  const mrc_allocator a = counting(&c);
  mrc_net *net = net_series(&a);
  long allocs[4], plain;
  int64_t steps[4];
  int k;
  (void)state;
  plain = counted_run(net, &c, MRC_METHOD_RK45_HYST, 1e-5, 0.05, 1e-3).allocs;
  for (k = 0; k < 4; k++) {
    mrc_sim_options o;
    mrc_result *r = NULL;
    const long base = c.outstanding, before = c.allocs;
    size_t count = 0;
    assert_ok(mrc_sim_options_init(&o, sizeof o));
    o.formulation = MRC_FORMULATION_HYSTERESIS;
    o.ode.rtol = k % 2 ? 1e-9 : 1e-5;
    o.ode.atol = o.ode.rtol * 1e-3;
    o.t_end = k < 2 ? 0.05 : 0.3;
    o.n_monitors = 2;
    o.monitor = monitor_x_v;
    assert_ok(mrc_sim_run(net, &o, &r));
    allocs[k] = c.allocs - before;
    assert_ok(mrc_result_stat(r, MRC_STAT_ACCEPTED, &steps[k]));
    assert_ok(mrc_result_monitor_crossings(r, 0, NULL, NULL, 0, &count));
    assert_int_equal(count, 1);
    mrc_result_free(r);
    assert_int_equal(c.outstanding, base);
  }
  assert_true(steps[3] > 2 * steps[0]);
  for (k = 0; k < 4; k++) assert_int_equal(allocs[k], plain + 1);
  mrc_net_free(net);
  assert_int_equal(c.outstanding, 0);
}

/* A run that fails part-way (step limit) returns every block it took. */
static void test_failed_run_returns_memory(void **state) {
  counter c;
  const mrc_allocator a = counting(&c);
  mrc_net *net = net_series(&a);
  mrc_sim_options o;
  mrc_result *r = NULL;
  const long base = c.outstanding, before = c.allocs;
  (void)state;
  assert_ok(mrc_sim_options_init(&o, sizeof o));
  o.ode.method = MRC_METHOD_RK45;
  o.ode.max_steps = 100;
  o.t_end = 0.3;
  assert_status(mrc_sim_run(net, &o, &r), MRC_ERR_MAX_STEPS);
  assert_null(r);
  assert_true(c.allocs > before);
  assert_int_equal(c.outstanding, base);
  mrc_net_free(net);
  assert_int_equal(c.outstanding, 0);
}

/* ---- (5) a half-filled allocator ------------------------------------------------------------ */

/* An allocator with alloc but no free, or free but no alloc, is refused by every function that
 * takes one: silently putting malloc or free in the missing place would hand the caller's blocks
 * to the C library's free (or the reverse). The counter shows the half that is there was not
 * called either. Both NULL is the default, malloc/free. */
static void test_half_filled_allocator_refused(void **state) {
  int half;
  (void)state;
  for (half = 0; half < 2; half++) {
    counter c;
    mrc_allocator a = counting(&c);
    mrc_mra *dev = NULL, *copy = NULL;
    mrc_net *net = NULL, *model = NULL;
    mrc_ode *ode = NULL;
    if (half == 0) a.free = NULL;
    else a.alloc = NULL;
    assert_status(mrc_mra_create(&dev, &a), MRC_ERR_ARG);
    assert_null(dev);
    assert_status(mrc_net_create(&net, &a), MRC_ERR_ARG);
    assert_null(net);
    assert_status(mrc_ode_create(&ode, 2, NULL, &a), MRC_ERR_ARG);
    assert_null(ode);
    /* a model with an MRA (its device is made first) and one without (the network only) */
    assert_status(mrc_model_build(MRC_MODEL_1DOF_INTEGRATED, NULL, &a, &model), MRC_ERR_ARG);
    assert_null(model);
    assert_status(mrc_model_build(MRC_MODEL_2DOF_BASE, NULL, &a, &model), MRC_ERR_ARG);
    assert_null(model);
    /* a clone: refused, with a message on the source device, which stays usable */
    assert_ok(mrc_mra_create(&dev, NULL));
    copy = dev; /* must become NULL */
    assert_status(mrc_mra_clone(dev, &copy, &a), MRC_ERR_ARG);
    assert_null(copy);
    assert_non_null(strstr(mrc_mra_errmsg(dev), "allocator"));
    assert_ok(mrc_mra_set_voltage(dev, 1.0));
    assert_ok(mrc_mra_clone(dev, &copy, NULL));
    mrc_mra_free(copy);
    mrc_mra_free(dev);
    assert_int_equal(c.allocs, 0);
    assert_int_equal(c.outstanding, 0);
  }
}

/* Both functions NULL (a zeroed struct) means malloc/free, as a NULL allocator does; ctx is then
 * not used. */
static void test_empty_allocator_is_the_default(void **state) {
  mrc_allocator a;
  mrc_mra *dev = NULL, *copy = NULL;
  mrc_net *net = NULL, *model = NULL;
  mrc_ode *ode = NULL;
  int wall;
  (void)state;
  memset(&a, 0, sizeof a);
  assert_ok(mrc_mra_create(&dev, &a));
  assert_ok(mrc_mra_clone(dev, &copy, &a));
  assert_ok(mrc_net_create(&net, &a));
  assert_ok(mrc_net_add_fixed(net, 0.0, &wall));
  assert_ok(mrc_ode_create(&ode, 2, NULL, &a));
  assert_ok(mrc_model_build(MRC_MODEL_1DOF_INTEGRATED, NULL, &a, &model));
  mrc_net_free(model);
  mrc_ode_free(ode);
  mrc_net_free(net);
  mrc_mra_free(copy);
  mrc_mra_free(dev);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_rhs_never_allocates),
      cmocka_unit_test(test_ode_steps_never_allocate),
      cmocka_unit_test(test_run_allocations_do_not_grow_with_steps),
      cmocka_unit_test(test_failed_run_returns_memory),
      cmocka_unit_test(test_half_filled_allocator_refused),
      cmocka_unit_test(test_empty_allocator_is_the_default),
      cmocka_unit_test(test_monitored_run_allocations),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
