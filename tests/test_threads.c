/* test_threads.c -- independent handles in different threads. The header promises that handles
 * share nothing, so the library must have no hidden mutable state: this test runs the same crash
 * scenarios and MRA co-simulations first one after the other, then concurrently in several
 * threads (each thread creating, running and freeing its own networks and devices through its
 * own allocator), and requires every concurrent result to be bit-identical to the serial one.
 * It also checks that each thread's allocator saw only its own, balanced, allocations and that a
 * handle's error message is not disturbed by failures on other handles. Threads exist in this test
 * only (the library itself never creates any); .ci/run also runs it under ThreadSanitizer. */
#define _POSIX_C_SOURCE 200112L

#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "mrc_test.h"

#define N_THREADS 4
#define N_ROUNDS 4
#define PRINT_CAP 4096 /* doubles in one run's fingerprint */

/* ---- an allocator that counts, one per thread ---------------------------------------------- */
typedef struct counting_heap {
  long allocs, frees;
} counting_heap;

static void *heap_alloc(void *ctx, size_t size) {
  counting_heap *h = (counting_heap *)ctx;
  void *p = malloc(size);
  if (p != NULL) ++h->allocs;
  return p;
}

static void heap_free(void *ctx, void *p) {
  counting_heap *h = (counting_heap *)ctx;
  if (p != NULL) ++h->frees;
  free(p);
}

/* ---- fingerprints: every number a run produces, in a fixed order --------------------------- */
/* The first failed check of a run: its source line (0 if none) and, for a comparison of doubles
 * (CHECK_GT), the two numbers compared, so that the test can print them. */
typedef struct failed_check {
  int line;
  int compared;
  double a, b;
} failed_check;

typedef struct fingerprint {
  size_t n;
  double v[PRINT_CAP];
  failed_check failed;
} fingerprint;

/* The scenario code runs in worker threads, where cmocka's assertions (a longjmp to the test's
 * frame) must not be used: a failed check records its line and abandons the run instead. */
#define CHECK(fp, cond)                                                                            \
  do {                                                                                             \
    if (!(cond)) {                                                                                 \
      if ((fp)->failed.line == 0) (fp)->failed.line = __LINE__;                                    \
      return;                                                                                      \
    }                                                                                              \
  } while (0)
#define CHECK_OK(fp, call) CHECK(fp, (call) == MRC_OK)
/* CHECK of x > y on doubles: a failure also keeps the two numbers, which the test prints. */
#define CHECK_GT(fp, x, y)                                                                         \
  do {                                                                                             \
    const double check_a_ = (x), check_b_ = (y);                                                   \
    if (!(check_a_ > check_b_)) {                                                                  \
      if ((fp)->failed.line == 0) {                                                                \
        (fp)->failed.line = __LINE__;                                                              \
        (fp)->failed.compared = 1;                                                                 \
        (fp)->failed.a = check_a_;                                                                 \
        (fp)->failed.b = check_b_;                                                                 \
      }                                                                                            \
      return;                                                                                      \
    }                                                                                              \
  } while (0)

static void put(fingerprint *fp, double x) {
  if (fp->n < PRINT_CAP)
    fp->v[fp->n++] = x;
  else if (fp->failed.line == 0)
    fp->failed.line = __LINE__;
}

/* ---- scenarios ------------------------------------------------------------------------------ */
enum { SC_1DOF_INTEGRATED_35, SC_1DOF_INTEGRATED_85, SC_2DOF_EXTENDED_M1, SC_2DOF_BASE_RK4,
       SC_CONTROLLED, SC_MRA_COSIM, SC_COUNT };

static const double kmh = 1.0 / 3.6;

/* A commanded voltage ramping from 0 to 2.25 V over the first 10 ms: a controller callback with
 * its own user data (the ramp time), as a semi-active controller would have. */
static int ramp_controller(double t, size_t n_nodes, const double *x, const double *v, double *volts,
                           void *user) {
  const double ramp = *(const double *)user;
  (void)n_nodes;
  (void)x;
  (void)v;
  *volts = 2.25 * (t < ramp ? t / ramp : 1.0);
  return 0;
}

static const double ramp_time = 0.01;

/* An MRA device with the paper's Table 2 parameters at 2.25 V commanded and u(0) = 0 (switched on
 * at impact), x0 as given. */
static mrc_mra *make_device(const mrc_allocator *alloc, double x0) {
  mrc_mra *mra = NULL;
  if (mrc_mra_create(&mra, alloc) != MRC_OK || mrc_mra_set(mra, MRC_MRA_X0, x0) != MRC_OK ||
      mrc_mra_set_voltage(mra, 2.25) != MRC_OK) {
    mrc_mra_free(mra);
    return NULL;
  }
  return mra;
}

/* Builds scenario `sc` by hand from primitive elements (the paper's 1-DoF and 2-DoF topologies,
 * Tables 4-6) and finalises it into *out. *method and *h are the integration to use. */
static void build(int sc, const mrc_allocator *alloc, mrc_net **out, int *method, double *h,
                  fingerprint *fp) {
  mrc_net *net = NULL;
  int wall, m, m1, m2, s1, e;
  mrc_mra *mra = NULL;
  *out = NULL;
  CHECK_OK(fp, mrc_net_create(&net, alloc));
  *out = net; /* freed by the caller, finalised or not */
  CHECK_OK(fp, mrc_net_add_fixed(net, 0.0, &wall));
  *method = MRC_METHOD_RK45_HYST;
  *h = 0.0;
  switch (sc) {
  case SC_1DOF_INTEGRATED_35:
  case SC_1DOF_INTEGRATED_85:
  case SC_CONTROLLED:
    mra = make_device(alloc, 0.143);
    CHECK(fp, mra != NULL);
    CHECK_OK(fp, mrc_net_add_mass(net, 873.0, 0.0, (sc == SC_1DOF_INTEGRATED_85 ? 85.0 : 35.0) * kmh, &m));
    CHECK_OK(fp, mrc_net_add_spring(net, m, wall, 344150.0, 0.0, NULL));
    CHECK_OK(fp, mrc_net_add_dashpot(net, m, wall, 2427.0, NULL));
    CHECK_OK(fp, mrc_net_add_mra(net, m, wall, mra, 2, &e));
    if (sc == SC_CONTROLLED)
      CHECK_OK(fp, mrc_net_set_voltage_controller(net, e, ramp_controller, (void *)&ramp_time));
    break;
  case SC_2DOF_EXTENDED_M1:
    /* M2 -[k4 | c4]- M1 -[2 x MRA]- s1 -[k3 | c3]- barrier: a massless node, so the force balance
     * is solved in every right-hand side */
    mra = make_device(alloc, 0.0);
    CHECK(fp, mra != NULL);
    CHECK_OK(fp, mrc_net_add_mass(net, 291.0, 0.0, 35.0 * kmh, &m2));
    CHECK_OK(fp, mrc_net_add_mass(net, 582.0, 0.0, 35.0 * kmh, &m1));
    CHECK_OK(fp, mrc_net_add_massless(net, 0.0, &s1));
    CHECK_OK(fp, mrc_net_add_spring(net, m2, m1, 45821.0, 0.0, NULL));
    CHECK_OK(fp, mrc_net_add_dashpot(net, m2, m1, 11196.0, NULL));
    CHECK_OK(fp, mrc_net_add_mra(net, m1, s1, mra, 2, NULL));
    CHECK_OK(fp, mrc_net_add_spring(net, s1, wall, 74681.0, 0.0, NULL));
    CHECK_OK(fp, mrc_net_add_dashpot(net, s1, wall, 18176.0, NULL));
    break;
  case SC_2DOF_BASE_RK4:
    CHECK_OK(fp, mrc_net_add_mass(net, 291.0, 0.0, 45.0 * kmh, &m2));
    CHECK_OK(fp, mrc_net_add_mass(net, 582.0, 0.0, 45.0 * kmh, &m1));
    CHECK_OK(fp, mrc_net_add_spring(net, m2, m1, 45821.0, 0.0, NULL));
    CHECK_OK(fp, mrc_net_add_dashpot(net, m2, m1, 11196.0, NULL));
    CHECK_OK(fp, mrc_net_add_spring(net, m1, wall, 74681.0, 0.0, NULL));
    CHECK_OK(fp, mrc_net_add_dashpot(net, m1, wall, 18176.0, NULL));
    *method = MRC_METHOD_RK4;
    *h = 1e-4;
    break;
  default:
    CHECK(fp, 0);
  }
  mrc_mra_free(mra); /* the network copied it */
  CHECK_OK(fp, mrc_net_finalize(net));
}

/* Runs a network scenario and records its final state, every peak it has and two series. */
static void record_network(mrc_net *net, int method, double h, fingerprint *fp) {
  int n_nodes = 0, n_elems = 0, i, peak;
  size_t n_state = 0, n_samples = 0, k;
  double buf[512];
  int64_t accepted = 0, rhs = 0;
  mrc_sim_options o;
  mrc_result *r = NULL;

  CHECK_OK(fp, mrc_sim_options_init(&o, sizeof o));
  o.ode.method = method;
  o.ode.h = h;
  o.t_end = 0.12;
  o.sample_dt = 2e-3;
  CHECK_OK(fp, mrc_sim_run(net, &o, &r));

  if (mrc_net_state_size(net, &n_state) != MRC_OK || n_state > sizeof buf / sizeof buf[0] ||
      mrc_result_final_state(r, buf, n_state) != MRC_OK) {
    mrc_result_free(r);
    CHECK(fp, 0);
  }
  for (k = 0; k < n_state; ++k) put(fp, buf[k]);

  if (mrc_result_node_count(r, &n_nodes) != MRC_OK || mrc_result_element_count(r, &n_elems) != MRC_OK ||
      mrc_result_sample_count(r, &n_samples) != MRC_OK || n_samples < 10 ||
      n_samples > sizeof buf / sizeof buf[0]) {
    mrc_result_free(r);
    CHECK(fp, 0);
  }
  for (peak = 0; peak < MRC_PEAK_COUNT; ++peak) {
    const int n_items = peak <= MRC_PEAK_NODE_MAX_ABS_V ? n_nodes : n_elems;
    for (i = 0; i < n_items; ++i) {
      double value = 0.0, time = 0.0;
      /* a peak that does not apply to an item (a fixed node's |a|) is an error, also recorded */
      const int rc = mrc_result_peak(r, peak, i, &value, &time);
      put(fp, (double)rc);
      if (rc == MRC_OK) {
        put(fp, value);
        put(fp, time);
      }
    }
  }
  for (i = 0; i < n_nodes + n_elems; ++i) {
    const int series = i < n_nodes ? MRC_SERIES_NODE_X : MRC_SERIES_ELEM_FORCE;
    if (mrc_result_series(r, series, i < n_nodes ? i : i - n_nodes, buf, n_samples) != MRC_OK) {
      mrc_result_free(r);
      CHECK(fp, 0);
    }
    for (k = 0; k < n_samples; ++k) put(fp, buf[k]);
  }
  if (mrc_result_stat(r, MRC_STAT_ACCEPTED, &accepted) != MRC_OK ||
      mrc_result_stat(r, MRC_STAT_RHS_CALLS, &rhs) != MRC_OK || accepted <= 0) {
    mrc_result_free(r);
    CHECK(fp, 0);
  }
  put(fp, (double)accepted);
  put(fp, (double)rhs);
  mrc_result_free(r);
}

static void run_network(int sc, const mrc_allocator *alloc, fingerprint *fp) {
  mrc_net *net = NULL;
  int method = 0;
  double h = 0.0;
  build(sc, alloc, &net, &method, &h, fp);
  if (fp->failed.line == 0) record_network(net, method, h, fp);
  mrc_net_free(net);
}

/* Co-simulates one device along the paper's characterisation stroke (1.5 cm, 2.5 Hz, 2.25 V)
 * with host steps of 1 ms over one cycle and records the force after every step. */
static void cosimulate(mrc_mra *mra, fingerprint *fp) {
  const double pi = 3.14159265358979323846, a = 0.015, w = 2.0 * pi * 2.5, dt = 1e-3;
  double f = 0.0, e = 0.0;
  int k;
  CHECK_OK(fp, mrc_mra_reset(mra));
  CHECK_OK(fp, mrc_mra_set_stroke(mra, 0.0, a * w));
  for (k = 1; k <= 400; ++k) {
    const double t = k * dt;
    CHECK_OK(fp, mrc_mra_advance(mra, dt, a * sin(w * t), a * w * cos(w * t), &f));
    put(fp, f);
  }
  CHECK_OK(fp, mrc_mra_energy(mra, &e));
  CHECK_GT(fp, e, 0.0); /* a damper dissipates over a closed cycle */
  put(fp, e);
}

static void run_cosimulation(const mrc_allocator *alloc, fingerprint *fp) {
  mrc_mra *mra = make_device(alloc, 0.143);
  CHECK(fp, mra != NULL);
  cosimulate(mra, fp);
  mrc_mra_free(mra);
}

static void run_scenario(int sc, const mrc_allocator *alloc, fingerprint *fp) {
  fp->n = 0;
  memset(&fp->failed, 0, sizeof fp->failed);
  if (sc == SC_MRA_COSIM)
    run_cosimulation(alloc, fp);
  else
    run_network(sc, alloc, fp);
}

/* ---- the concurrent part ------------------------------------------------------------------- */
static fingerprint reference[SC_COUNT]; /* serial results, written before any thread starts */

typedef struct worker {
  int index;
  counting_heap heap;
  failed_check failed;  /* first failed check in this thread (line 0 if none) */
  int mismatches;       /* runs whose fingerprint differs from the serial one */
  int errmsg_disturbed; /* the handle's message changed while other threads failed */
  fingerprint fp;
} worker;

static pthread_barrier_t all_failed;

/* Fails a call on a handle of this thread, waits until every other thread has failed its own,
 * and checks the message is still the one this failure wrote. */
static int errmsg_is_per_handle(const mrc_allocator *alloc, int index) {
  mrc_net *net = NULL;
  int node = -1, failed_as_expected = 0, kept;
  char before[256] = "";
  if (mrc_net_create(&net, alloc) == MRC_OK && mrc_net_add_mass(net, 1.0 + index, 0.0, 0.0, &node) == MRC_OK) {
    /* a different bad value in every thread */
    failed_as_expected = mrc_net_set_mass(net, node, -1.0 - index) == MRC_ERR_MASS;
    strncpy(before, mrc_net_errmsg(net), sizeof before - 1);
    before[sizeof before - 1] = '\0';
  }
  pthread_barrier_wait(&all_failed); /* reached by every thread, whatever happened above */
  kept = failed_as_expected && before[0] != '\0' && strcmp(before, mrc_net_errmsg(net)) == 0;
  mrc_net_free(net);
  return kept;
}

static void *work(void *arg) {
  worker *wk = (worker *)arg;
  mrc_allocator alloc;
  int round, j;
  alloc.alloc = heap_alloc;
  alloc.free = heap_free;
  alloc.ctx = &wk->heap;
  if (!errmsg_is_per_handle(&alloc, wk->index)) ++wk->errmsg_disturbed;
  for (round = 0; round < N_ROUNDS; ++round)
    for (j = 0; j < SC_COUNT; ++j) {
      /* threads start at different scenarios so that different code runs at the same moment */
      const int sc = (j + wk->index + round) % SC_COUNT;
      run_scenario(sc, &alloc, &wk->fp);
      if (wk->fp.failed.line != 0 && wk->failed.line == 0) wk->failed = wk->fp.failed;
      if (wk->fp.n != reference[sc].n ||
          memcmp(wk->fp.v, reference[sc].v, wk->fp.n * sizeof wk->fp.v[0]) != 0)
        ++wk->mismatches;
    }
  return NULL;
}

/* In the test's own thread: fails, printing the line and any numbers, if a check failed. */
static void assert_no_failed_check(const failed_check *f) {
  if (f->line != 0 && f->compared)
    print_error("the check at line %d failed: expected %.17g > %.17g\n", f->line, f->a, f->b);
  assert_int_equal(f->line, 0);
}

static void concurrent_runs_match_serial(void **state) {
  static worker workers[N_THREADS];
  pthread_t threads[N_THREADS];
  counting_heap main_heap = {0, 0};
  mrc_allocator alloc;
  int i, sc;
  (void)state;

  alloc.alloc = heap_alloc;
  alloc.free = heap_free;
  alloc.ctx = &main_heap;
  for (sc = 0; sc < SC_COUNT; ++sc) {
    run_scenario(sc, &alloc, &reference[sc]);
    assert_no_failed_check(&reference[sc].failed);
    assert_true(reference[sc].n > 0);
  }
  assert_true(main_heap.allocs > 0);
  assert_true(main_heap.allocs == main_heap.frees);

  assert_int_equal(pthread_barrier_init(&all_failed, NULL, N_THREADS), 0);
  for (i = 0; i < N_THREADS; ++i) {
    memset(&workers[i], 0, sizeof workers[i]);
    workers[i].index = i;
    assert_int_equal(pthread_create(&threads[i], NULL, work, &workers[i]), 0);
  }
  for (i = 0; i < N_THREADS; ++i) assert_int_equal(pthread_join(threads[i], NULL), 0);
  pthread_barrier_destroy(&all_failed);

  for (i = 0; i < N_THREADS; ++i) {
    assert_no_failed_check(&workers[i].failed);
    assert_int_equal(workers[i].mismatches, 0);
    assert_int_equal(workers[i].errmsg_disturbed, 0);
    /* every allocation went through this thread's own allocator and was returned to it: the
     * serial pass's count N_ROUNDS times over plus the error probe's, the same in every thread */
    assert_true(workers[i].heap.allocs >= N_ROUNDS * main_heap.allocs);
    assert_true(workers[i].heap.allocs == workers[0].heap.allocs);
    assert_true(workers[i].heap.allocs == workers[i].heap.frees);
  }
  assert_true(main_heap.allocs == main_heap.frees); /* no thread used the main thread's allocator */
}

/* The scenarios differ from one another, so a mix-up between threads could not go unnoticed. */
static void scenarios_are_distinct(void **state) {
  int a, b;
  (void)state;
  for (a = 0; a < SC_COUNT; ++a)
    for (b = a + 1; b < SC_COUNT; ++b)
      assert_false(reference[a].n == reference[b].n &&
                   memcmp(reference[a].v, reference[b].v, reference[a].n * sizeof(double)) == 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(concurrent_runs_match_serial),
      cmocka_unit_test(scenarios_are_distinct),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
