/* test_batch.c -- batch runs (mrc_batch_*). Every row's outputs must equal, bit for bit, those of
 * mrc_sim_run on a network built afresh with that row's parameters (the independent truth: no
 * batch code is involved there); rows are independent (a reversed table gives the same rows), the
 * network is left exactly as it was, a failing row (a refused value, NaN, a run that cannot
 * start) gets its status and NaN outputs while the others are still computed, and the errors name
 * the row and column. Inputs are seen to take effect through closed forms (KE(0) = (m1 + m2) v^2 / 2
 * with the row's speed and mass). A counting allocator shows that a batch call takes the same
 * blocks for 1 row as for 40 rows of different step counts, all returned; and two threads with a
 * network each give the serial results bit for bit. */
#define _POSIX_C_SOURCE 200112L

#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "mrc_test.h"

#define MODEL MRC_MODEL_2DOF_INTEGRATED_M1
/* 2-DoF ids (mrc_model_build): nodes 1 M1 (front), 2 M2 (occupant); element 4 the MRA */
enum { FRONT = 1, OCCUPANT = 2, MRA = 4, K3 = 0 };
enum { N_IN = 4, N_OUT = 6 };

static void sim_opts(mrc_sim_options *o) {
  mrc_sim_options_init(o, sizeof *o);
  o->formulation = MRC_FORMULATION_HYSTERESIS;
  o->t_end = 0.3;
  o->sample_dt = 0.0;
  o->ode.rtol = 1e-7;
  o->ode.atol = 1e-10;
}

static mrc_net *model(const mrc_allocator *a) {
  mrc_net *net = NULL;
  assert_ok(mrc_model_build(MODEL, NULL, a, &net));
  return net;
}

/* The batch's columns: speed, voltage, c0a, mass of M2; peaks, KE(0), residual, steps. */
static mrc_batch *make_batch(mrc_net *net, const mrc_sim_options *o) {
  mrc_batch *b = NULL;
  size_t col = 99;
  assert_ok(mrc_batch_create(net, o, &b));
  assert_ok(mrc_batch_add_input(b, MRC_BATCH_IN_SPEED, 0, 0, &col));
  assert_int_equal(col, 0);
  assert_ok(mrc_batch_add_input(b, MRC_BATCH_IN_VOLTAGE, MRA, 0, NULL));
  assert_ok(mrc_batch_add_input(b, MRC_BATCH_IN_MRA_PARAM, MRA, MRC_MRA_C0A, NULL));
  assert_ok(mrc_batch_add_input(b, MRC_BATCH_IN_MASS, OCCUPANT, 0, &col));
  assert_int_equal(col, 3);
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK, OCCUPANT, MRC_PEAK_NODE_MAX_ABS_A, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK, FRONT, MRC_PEAK_NODE_MAX_X, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK_TIME, MRA, MRC_PEAK_ELEM_MAX_ABS_F, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_WORK_ENERGY, 0, MRC_BATCH_KE0, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_WORK_ENERGY, 0, MRC_BATCH_RESIDUAL_MAX, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_STAT, 0, MRC_STAT_STEPS, NULL));
  return b;
}

/* Row i of the test table: speeds 20-80 km/h, voltages 0-2.25 V, c0a and M2 varied. */
static void table_row(size_t i, double *row) {
  row[0] = (20.0 + 60.0 * (double)(i % 7) / 6.0) / 3.6;
  row[1] = 2.25 * (double)(i % 4) / 3.0;
  row[2] = 2100.0 * (0.5 + 0.25 * (double)(i % 5));
  row[3] = 291.0 * (1.0 + 0.1 * (double)(i % 3));
}

/* The same crash by mrc_sim_run on a network built with the row's parameters. */
static void reference(const double *row, const mrc_sim_options *o, double *out) {
  mrc_model_options mo;
  mrc_net *net = NULL;
  mrc_result *r = NULL;
  int64_t steps = 0;
  mrc_model_options_init(&mo, sizeof mo);
  mo.speed = row[0];
  mo.voltage = row[1];
  mo.m2 = row[3];
  assert_ok(mrc_model_build(MODEL, &mo, NULL, &net));
  assert_ok(mrc_net_set_mra_param(net, MRA, MRC_MRA_C0A, row[2]));
  assert_ok(mrc_sim_run(net, o, &r));
  assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_A, OCCUPANT, &out[0], NULL));
  assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, FRONT, &out[1], NULL));
  assert_ok(mrc_result_peak(r, MRC_PEAK_ELEM_MAX_ABS_F, MRA, NULL, &out[2]));
  assert_ok(mrc_result_work_energy(r, &out[3], &out[4], NULL));
  assert_ok(mrc_result_stat(r, MRC_STAT_STEPS, &steps));
  out[5] = (double)steps;
  mrc_result_free(r);
  mrc_net_free(net);
}

static void assert_same_bits(const double *a, const double *b, size_t n, size_t row) {
  size_t j;
  for (j = 0; j < n; j++) {
    if (memcmp(&a[j], &b[j], sizeof(double)) != 0) {
      print_error("row %zu, output %zu: batch %.17g, standalone %.17g\n", row, j, a[j], b[j]);
      fail();
    }
  }
}

/* Every parameter a column can touch, to see the network left as it was. */
static void snapshot(mrc_net *net, double *s) {
  int i;
  for (i = 0; i < 3; i++) {
    assert_ok(mrc_net_get_initial(net, i, &s[2 * i], &s[2 * i + 1]));
  }
  assert_ok(mrc_net_get_mass(net, OCCUPANT, &s[6]));
  assert_ok(mrc_net_get_mass(net, FRONT, &s[7]));
  assert_ok(mrc_net_get_voltage(net, MRA, &s[8]));
  for (i = 0; i < MRC_MRA_PARAM_COUNT; i++) assert_ok(mrc_net_get_mra_param(net, MRA, i, &s[9 + i]));
  assert_ok(mrc_net_get_mra_state(net, MRA, &s[9 + MRC_MRA_PARAM_COUNT]));
  assert_ok(mrc_net_get_coef(net, K3, &s[12 + MRC_MRA_PARAM_COUNT]));
  assert_ok(mrc_net_get_d0(net, K3, &s[13 + MRC_MRA_PARAM_COUNT]));
}
enum { SNAP = 14 + MRC_MRA_PARAM_COUNT };

static void test_rows_equal_standalone_runs(void **state) {
  enum { ROWS = 9 };
  mrc_sim_options o;
  mrc_net *net = model(NULL);
  mrc_batch *b;
  double in[ROWS * N_IN], out[ROWS * N_OUT], rev_in[ROWS * N_IN], rev_out[ROWS * N_OUT], ref[N_OUT];
  double before[SNAP], after[SNAP];
  int status[ROWS];
  size_t i, failed = 99, n = 0;
  (void)state;
  sim_opts(&o);
  b = make_batch(net, &o);
  assert_ok(mrc_batch_input_count(b, &n));
  assert_int_equal(n, N_IN);
  assert_ok(mrc_batch_output_count(b, &n));
  assert_int_equal(n, N_OUT);
  for (i = 0; i < ROWS; i++) {
    table_row(i, in + i * N_IN);
    memcpy(rev_in + (ROWS - 1 - i) * N_IN, in + i * N_IN, N_IN * sizeof(double));
  }
  snapshot(net, before);
  assert_ok(mrc_batch_run(b, ROWS, in, N_IN, out, N_OUT, status, &failed));
  assert_int_equal(failed, 0);
  snapshot(net, after);
  assert_memory_equal(before, after, sizeof before);
  assert_ok(mrc_batch_run(b, ROWS, rev_in, N_IN, rev_out, N_OUT, status, &failed));
  for (i = 0; i < ROWS; i++) {
    const double *row = in + i * N_IN;
    const double m = 582.0 + row[3];
    assert_int_equal(status[i], MRC_OK);
    reference(row, &o, ref);
    assert_same_bits(out + i * N_OUT, ref, N_OUT, i);
    assert_same_bits(rev_out + (ROWS - 1 - i) * N_OUT, ref, N_OUT, i);
    /* the row's speed and occupant mass are those run: KE(0) in closed form */
    assert_close(out[i * N_OUT + 3], 0.5 * m * row[0] * row[0], 1e-14, 0.0);
    assert_le(out[i * N_OUT + 4], 1e-5 * out[i * N_OUT + 3]);
  }
  /* the step counts differ between rows: the rows are really different crashes */
  assert_gt(fabs(out[0 * N_OUT + 5] - out[6 * N_OUT + 5]), 5.0);
  mrc_batch_free(b);
  mrc_net_free(net);
}

static void test_failing_rows(void **state) {
  enum { ROWS = 5 };
  mrc_sim_options o;
  mrc_net *net = model(NULL);
  mrc_batch *b;
  double in[ROWS * N_IN], out[ROWS * N_OUT], ref[N_OUT], before[SNAP], after[SNAP];
  int status[ROWS];
  size_t i, failed = 0;
  (void)state;
  sim_opts(&o);
  b = make_batch(net, &o);
  for (i = 0; i < ROWS; i++) table_row(i, in + i * N_IN);
  in[1 * N_IN + 3] = -5.0; /* row 1: a negative mass */
  in[3 * N_IN + 2] = NAN;  /* row 3: NaN c0a */
  snapshot(net, before);
  assert_ok(mrc_batch_run(b, ROWS, in, N_IN, out, N_OUT, status, &failed));
  snapshot(net, after);
  assert_memory_equal(before, after, sizeof before);
  assert_int_equal(failed, 2);
  assert_int_equal(status[1], MRC_ERR_MASS);
  assert_int_equal(status[3], MRC_ERR_VALUE);
  assert_non_null(strstr(mrc_batch_errmsg(b), "row 1, input column 3 (mass of node 2)"));
  for (i = 0; i < N_OUT; i++) {
    assert_true(isnan(out[1 * N_OUT + i]));
    assert_true(isnan(out[3 * N_OUT + i]));
  }
  for (i = 0; i < ROWS; i += 2) {
    assert_int_equal(status[i], MRC_OK);
    reference(in + i * N_IN, &o, ref);
    assert_same_bits(out + i * N_OUT, ref, N_OUT, i);
  }
  /* NaN alone: the message names row and column */
  assert_ok(mrc_batch_run(b, 4, in, N_IN, out, N_OUT, status, &failed));
  assert_ok(mrc_batch_run(b, 1, in + 3 * N_IN, N_IN, out, N_OUT, status, &failed));
  assert_int_equal(failed, 1);
  assert_non_null(strstr(mrc_batch_errmsg(b), "row 0, input column 2 (c0a of MRA element 4): nan is not finite"));
  mrc_batch_free(b);
  mrc_net_free(net);
}

/* A run that fails: the hysteresis formulation needs n = 2, so a row setting n = 1.5 fails at its
 * start (MRC_ERR_METHOD) and the next row, back at n = 2, runs. */
static void test_failing_run(void **state) {
  mrc_sim_options o;
  mrc_net *net = model(NULL);
  mrc_batch *b = NULL;
  double in[2] = {1.5, 2.0}, out[2];
  int status[2];
  size_t failed = 0;
  (void)state;
  sim_opts(&o);
  assert_ok(mrc_batch_create(net, &o, &b));
  assert_ok(mrc_batch_add_input(b, MRC_BATCH_IN_MRA_PARAM, MRA, MRC_MRA_N, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK, FRONT, MRC_PEAK_NODE_MAX_X, NULL));
  assert_ok(mrc_batch_run(b, 2, in, 1, out, 1, status, &failed));
  assert_int_equal(failed, 1);
  assert_int_equal(status[0], MRC_ERR_METHOD);
  assert_int_equal(status[1], MRC_OK);
  assert_true(isnan(out[0]));
  assert_gt(out[1], 0.1);
  assert_non_null(strstr(mrc_batch_errmsg(b), "row 0: "));
  mrc_batch_free(b);
  mrc_net_free(net);
}

static void test_bad_columns_and_widths(void **state) {
  mrc_sim_options o;
  mrc_net *net = model(NULL), *open = NULL;
  mrc_batch *b = NULL;
  double in[1] = {1.0}, out[1];
  int status[1];
  (void)state;
  sim_opts(&o);
  assert_status(mrc_batch_create(net, NULL, &b), MRC_ERR_NULL);
  assert_ok(mrc_net_create(&open, NULL));
  assert_status(mrc_batch_create(open, &o, &b), MRC_ERR_STATE);
  assert_null(b);
  mrc_net_free(open);
  o.peaks = (int64_t)1 << MRC_PEAK_NODE_MAX_X;
  assert_ok(mrc_batch_create(net, &o, &b));
  assert_status(mrc_batch_add_input(b, 99, 0, 0, NULL), MRC_ERR_KEY);
  assert_non_null(strstr(mrc_batch_errmsg(b), "input column 0: target 99"));
  assert_status(mrc_batch_add_input(b, MRC_BATCH_IN_MASS, 0, 0, NULL), MRC_ERR_NODE); /* the barrier */
  assert_status(mrc_batch_add_input(b, MRC_BATCH_IN_COEF, MRA, 0, NULL), MRC_ERR_ELEMENT);
  assert_status(mrc_batch_add_input(b, MRC_BATCH_IN_D0, 1, 0, NULL), MRC_ERR_ELEMENT); /* a dashpot */
  assert_status(mrc_batch_add_input(b, MRC_BATCH_IN_MRA_PARAM, MRA, 14, NULL), MRC_ERR_KEY);
  assert_status(mrc_batch_add_input(b, MRC_BATCH_IN_MRA_STATE, MRA, 3, NULL), MRC_ERR_KEY);
  assert_status(mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK, FRONT, MRC_PEAK_NODE_MAX_ABS_A, NULL), MRC_ERR_STATE);
  assert_status(mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK, 9, MRC_PEAK_NODE_MAX_X, NULL), MRC_ERR_NODE);
  assert_status(mrc_batch_add_output(b, MRC_BATCH_OUT_MONITOR, 0, MRC_MONITOR_MAX, NULL), MRC_ERR_RANGE);
  assert_status(mrc_batch_add_output(b, MRC_BATCH_OUT_FINAL_STATE, 1000, 0, NULL), MRC_ERR_RANGE);
  assert_status(mrc_batch_add_output(b, 42, 0, 0, NULL), MRC_ERR_KEY);
  assert_non_null(strstr(mrc_batch_errmsg(b), "output column 0"));
  assert_ok(mrc_batch_add_input(b, MRC_BATCH_IN_COEF, K3, 0, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK, FRONT, MRC_PEAK_NODE_MAX_X, NULL));
  assert_status(mrc_batch_run(b, 1, in, 2, out, 1, status, NULL), MRC_ERR_RANGE);
  assert_non_null(strstr(mrc_batch_errmsg(b), "input rows of 2 values, but the batch has 1 input columns"));
  assert_status(mrc_batch_run(b, 1, in, 1, out, 0, status, NULL), MRC_ERR_RANGE);
  assert_status(mrc_batch_run(b, 1, in, 1, out, 1, NULL, NULL), MRC_ERR_NULL);
  assert_ok(mrc_batch_run(b, 0, NULL, 1, NULL, 1, NULL, NULL));
  mrc_batch_free(b);
  mrc_batch_free(NULL);
  mrc_net_free(net);
}

/* A voltage column needs a constant voltage when the batch runs. */
static void test_voltage_column_needs_constant_voltage(void **state) {
  mrc_sim_options o;
  mrc_net *net = model(NULL);
  mrc_batch *b = NULL;
  const double t[2] = {0.0, 0.1}, v[2] = {0.0, 2.0};
  double in[1] = {1.0}, out[1] = {7.0};
  int status[1];
  (void)state;
  sim_opts(&o);
  assert_ok(mrc_batch_create(net, &o, &b));
  assert_ok(mrc_batch_add_input(b, MRC_BATCH_IN_VOLTAGE, MRA, 0, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK, FRONT, MRC_PEAK_NODE_MAX_X, NULL));
  assert_ok(mrc_net_set_voltage_schedule(net, MRA, t, v, 2));
  assert_status(mrc_batch_run(b, 1, in, 1, out, 1, status, NULL), MRC_ERR_STATE);
  assert_close(out[0], 7.0, 0.0, 0.0);
  mrc_batch_free(b);
  mrc_net_free(net);
}

/* A monitor g = x of the front node through the batch: its maximum is the built-in peak crush. */
static int front_x(double t, const double *y, const double *x, const double *v, const double *a, const double *d,
                   const double *ddot, const double *f, double *g, void *user) {
  (void)t, (void)y, (void)v, (void)a, (void)d, (void)ddot, (void)f, (void)user;
  g[0] = x[FRONT];
  return 0;
}

static void test_monitor_and_state_columns(void **state) {
  mrc_sim_options o;
  mrc_net *net = model(NULL);
  mrc_batch *b = NULL;
  double in[2 * 3] = {10.0, 0.01, 0.02, 15.0, 0.0, 0.0}, out[2 * 3];
  int status[2];
  size_t ix = 0;
  (void)state;
  sim_opts(&o);
  o.n_monitors = 1;
  o.monitor = front_x;
  assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_X, OCCUPANT, &ix));
  assert_ok(mrc_batch_create(net, &o, &b));
  assert_ok(mrc_batch_add_input(b, MRC_BATCH_IN_V0, FRONT, 0, NULL));
  assert_ok(mrc_batch_add_input(b, MRC_BATCH_IN_MRA_STATE, MRA, MRC_MRA_STATE_U, NULL));
  assert_ok(mrc_batch_add_input(b, MRC_BATCH_IN_X0, OCCUPANT, 0, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_MONITOR, 0, MRC_MONITOR_MAX, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK, FRONT, MRC_PEAK_NODE_MAX_X, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_FINAL_STATE, (int)ix, 0, NULL));
  assert_ok(mrc_batch_run(b, 2, in, 3, out, 3, status, NULL));
  assert_int_equal(status[0], MRC_OK);
  assert_int_equal(status[1], MRC_OK);
  assert_close(out[0], out[1], 1e-12, 0.0);
  assert_close(out[3], out[4], 1e-12, 0.0);
  assert_gt(out[4], out[1]); /* the faster front crushes more */
  mrc_batch_free(b);
  mrc_net_free(net);
}

/* ---- severity metrics ------------------------------------------------------------------------ */

/* The metrics of a row by hand: a network built with the row's speed, mrc_pulse_run of each node
 * and the metric functions (no batch code involved). */
static void metric_reference(double speed, const mrc_sim_options *o, double *out, int *status) {
  mrc_model_options mo;
  mrc_net *net = NULL;
  mrc_pulse *p = NULL;
  mrc_result *r = NULL;
  double t1 = 0.0, t2 = 0.0;
  mrc_model_options_init(&mo, sizeof mo);
  mo.speed = speed;
  assert_ok(mrc_model_build(MODEL, &mo, NULL, &net));
  assert_ok(mrc_pulse_create(&p, NULL));
  assert_ok(mrc_pulse_run(p, net, o, OCCUPANT, &r));
  assert_ok(mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, FRONT, &out[0], NULL));
  mrc_result_free(r);
  *status = mrc_pulse_olc(p, &out[1], &t1, &t2);
  out[2] = t2;
  if (*status != MRC_OK) out[1] = out[2] = NAN;
  assert_ok(mrc_pulse_hic(p, 0.036, &out[3], &t1, &t2));
  assert_ok(mrc_pulse_run(p, net, o, FRONT, NULL));
  assert_ok(mrc_pulse_max_decel(p, &out[4], &out[5]));
  mrc_pulse_free(p);
  mrc_net_free(net);
}

static void test_metric_columns(void **state) {
  /* 2 km/h: the occupant's free flight never reaches OLC's 65 mm before the crash is over */
  const double speeds[3] = {50.0 / 3.6, 2.0 / 3.6, 80.0 / 3.6};
  mrc_sim_options o;
  mrc_net *net = model(NULL);
  mrc_batch *b = NULL;
  double out[3 * 6], ref[6];
  int status[3], ref_status = 0;
  size_t i, failed = 0, col = 0;
  (void)state;
  sim_opts(&o);
  o.peaks = (int64_t)1 << MRC_PEAK_NODE_MAX_X;
  assert_ok(mrc_batch_create(net, &o, &b));
  assert_ok(mrc_batch_add_input(b, MRC_BATCH_IN_SPEED, 0, 0, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK, FRONT, MRC_PEAK_NODE_MAX_X, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_METRIC, OCCUPANT, MRC_BATCH_METRIC_OLC, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_METRIC_TIME, OCCUPANT, MRC_BATCH_METRIC_OLC, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_METRIC, OCCUPANT, MRC_BATCH_METRIC_HIC36, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_METRIC, FRONT, MRC_BATCH_METRIC_MAX_DECEL, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_METRIC_TIME, FRONT, MRC_BATCH_METRIC_MAX_DECEL, &col));
  assert_int_equal(col, 5);
  assert_status(mrc_batch_add_output(b, MRC_BATCH_OUT_METRIC, OCCUPANT, MRC_BATCH_METRIC_COUNT, NULL), MRC_ERR_KEY);
  assert_status(mrc_batch_add_output(b, MRC_BATCH_OUT_METRIC, 0, MRC_BATCH_METRIC_OLC, NULL), MRC_ERR_NODE);
  assert_non_null(strstr(mrc_batch_errmsg(b), "not a mass node"));
  assert_ok(mrc_batch_run(b, 3, speeds, 1, out, 6, status, &failed));
  assert_int_equal(failed, 1);
  for (i = 0; i < 3; i++) {
    metric_reference(speeds[i], &o, ref, &ref_status);
    assert_int_equal(status[i], ref_status);
    assert_same_bits(out + 6 * i, ref, 6, i);
  }
  /* the failed metric: NaN in its columns, the row's other columns written, the row named */
  assert_int_equal(status[1], MRC_ERR_NOT_ATTAINED);
  assert_true(isnan(out[6 + 1]) && isnan(out[6 + 2]));
  assert_gt(out[6 + 0], 0.0);
  assert_non_null(strstr(mrc_batch_errmsg(b), "row 1, output column 1 (OLC of node 2)"));
  assert_gt(out[1], 0.0);
  mrc_batch_free(b);
  mrc_net_free(net);
}

/* ---- no allocation per row ------------------------------------------------------------------- */
typedef struct counter {
  long allocs, outstanding;
} counter;
static void *count_alloc(void *ctx, size_t size) {
  counter *c = (counter *)ctx;
  void *p = malloc(size);
  if (p != NULL) c->allocs++, c->outstanding++;
  return p;
}
static void count_free(void *ctx, void *ptr) {
  counter *c = (counter *)ctx;
  if (ptr != NULL) c->outstanding--;
  free(ptr);
}

static void test_no_allocation_per_row(void **state) {
  enum { ROWS = 40 };
  counter c = {0, 0};
  mrc_allocator a;
  mrc_sim_options o;
  mrc_net *net;
  mrc_batch *b;
  double in[ROWS * N_IN], out[ROWS * N_OUT];
  int status[ROWS];
  long one, many, base;
  size_t i;
  (void)state;
  a.alloc = count_alloc;
  a.free = count_free;
  a.ctx = &c;
  net = model(&a);
  sim_opts(&o);
  b = make_batch(net, &o);
  for (i = 0; i < ROWS; i++) table_row(i, in + i * N_IN);
  base = c.outstanding;
  c.allocs = 0;
  assert_ok(mrc_batch_run(b, 1, in, N_IN, out, N_OUT, status, NULL));
  one = c.allocs;
  assert_int_equal(c.outstanding, base);
  c.allocs = 0;
  assert_ok(mrc_batch_run(b, ROWS, in, N_IN, out, N_OUT, status, NULL));
  many = c.allocs;
  assert_int_equal(c.outstanding, base);
  print_message("allocations of a batch call: %ld for 1 row, %ld for %d rows (steps %g to %g)\n", one, many, ROWS,
                out[5], out[6 * N_OUT + 5]);
  assert_true(one > 0); /* the allocator is the one in use */
  assert_int_equal(many, one);
  mrc_batch_free(b);
  mrc_net_free(net);
  assert_int_equal(c.outstanding, 0);
}

/* Metric columns add the pulses' storage, made when the columns are added and grown only past the
 * longest pulse of an earlier row: after one call over the table, a call of 40 rows takes the
 * blocks of a call of 1 row, all returned. */
static void test_no_allocation_per_row_with_metrics(void **state) {
  enum { ROWS = 40 };
  counter c = {0, 0};
  mrc_allocator a;
  mrc_sim_options o;
  mrc_net *net;
  mrc_batch *b;
  double in[ROWS * N_IN], out[ROWS * (N_OUT + 2)];
  int status[ROWS];
  long one, many, base;
  size_t i;
  (void)state;
  a.alloc = count_alloc;
  a.free = count_free;
  a.ctx = &c;
  net = model(&a);
  sim_opts(&o);
  b = make_batch(net, &o);
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_METRIC, OCCUPANT, MRC_BATCH_METRIC_OLC, NULL));
  assert_ok(mrc_batch_add_output(b, MRC_BATCH_OUT_METRIC, FRONT, MRC_BATCH_METRIC_MAX_DECEL, NULL));
  for (i = 0; i < ROWS; i++) table_row(i, in + i * N_IN);
  assert_ok(mrc_batch_run(b, ROWS, in, N_IN, out, N_OUT + 2, status, NULL));
  for (i = 0; i < ROWS; i++) assert_int_equal(status[i], MRC_OK);
  base = c.outstanding;
  c.allocs = 0;
  assert_ok(mrc_batch_run(b, 1, in, N_IN, out, N_OUT + 2, status, NULL));
  one = c.allocs;
  assert_int_equal(c.outstanding, base);
  c.allocs = 0;
  assert_ok(mrc_batch_run(b, ROWS, in, N_IN, out, N_OUT + 2, status, NULL));
  many = c.allocs;
  assert_int_equal(c.outstanding, base);
  print_message("with metric columns: %ld allocations for 1 row, %ld for %d rows\n", one, many, ROWS);
  assert_true(one > 0);
  assert_int_equal(many, one);
  assert_gt(out[N_OUT], 0.0); /* row 0's OLC, g */
  mrc_batch_free(b);
  mrc_net_free(net);
  assert_int_equal(c.outstanding, 0);
}

/* ---- threads: a network and a batch each -------------------------------------------------------- */
enum { T_ROWS = 6, N_THREADS = 2 };
typedef struct job {
  double in[T_ROWS * N_IN], out[T_ROWS * N_OUT];
  int status[T_ROWS], rc;
} job;

static void *thread_main(void *arg) {
  job *j = (job *)arg;
  mrc_sim_options o;
  mrc_net *net = NULL;
  mrc_batch *b = NULL;
  sim_opts(&o);
  j->rc = mrc_model_build(MODEL, NULL, NULL, &net);
  if (j->rc == MRC_OK) j->rc = mrc_batch_create(net, &o, &b);
  if (j->rc == MRC_OK) j->rc = mrc_batch_add_input(b, MRC_BATCH_IN_SPEED, 0, 0, NULL);
  if (j->rc == MRC_OK) j->rc = mrc_batch_add_input(b, MRC_BATCH_IN_VOLTAGE, MRA, 0, NULL);
  if (j->rc == MRC_OK) j->rc = mrc_batch_add_input(b, MRC_BATCH_IN_MRA_PARAM, MRA, MRC_MRA_C0A, NULL);
  if (j->rc == MRC_OK) j->rc = mrc_batch_add_input(b, MRC_BATCH_IN_MASS, OCCUPANT, 0, NULL);
  if (j->rc == MRC_OK) j->rc = mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK, OCCUPANT, MRC_PEAK_NODE_MAX_ABS_A, NULL);
  if (j->rc == MRC_OK) j->rc = mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK, FRONT, MRC_PEAK_NODE_MAX_X, NULL);
  if (j->rc == MRC_OK) j->rc = mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK_TIME, MRA, MRC_PEAK_ELEM_MAX_ABS_F, NULL);
  if (j->rc == MRC_OK) j->rc = mrc_batch_add_output(b, MRC_BATCH_OUT_WORK_ENERGY, 0, MRC_BATCH_KE0, NULL);
  if (j->rc == MRC_OK) j->rc = mrc_batch_add_output(b, MRC_BATCH_OUT_WORK_ENERGY, 0, MRC_BATCH_RESIDUAL_MAX, NULL);
  if (j->rc == MRC_OK) j->rc = mrc_batch_add_output(b, MRC_BATCH_OUT_STAT, 0, MRC_STAT_STEPS, NULL);
  if (j->rc == MRC_OK) j->rc = mrc_batch_run(b, T_ROWS, j->in, N_IN, j->out, N_OUT, j->status, NULL);
  mrc_batch_free(b);
  mrc_net_free(net);
  return NULL;
}

static void test_threads(void **state) {
  job serial, jobs[N_THREADS];
  pthread_t th[N_THREADS];
  size_t i;
  int t;
  (void)state;
  for (i = 0; i < T_ROWS; i++) table_row(i, serial.in + i * N_IN);
  thread_main(&serial);
  assert_ok(serial.rc);
  for (t = 0; t < N_THREADS; t++) {
    memcpy(jobs[t].in, serial.in, sizeof serial.in);
    assert_int_equal(pthread_create(&th[t], NULL, thread_main, &jobs[t]), 0);
  }
  for (t = 0; t < N_THREADS; t++) {
    assert_int_equal(pthread_join(th[t], NULL), 0);
    assert_ok(jobs[t].rc);
    for (i = 0; i < T_ROWS; i++) assert_same_bits(jobs[t].out + i * N_OUT, serial.out + i * N_OUT, N_OUT, i);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_rows_equal_standalone_runs),
      cmocka_unit_test(test_failing_rows),
      cmocka_unit_test(test_failing_run),
      cmocka_unit_test(test_bad_columns_and_widths),
      cmocka_unit_test(test_voltage_column_needs_constant_voltage),
      cmocka_unit_test(test_monitor_and_state_columns),
      cmocka_unit_test(test_metric_columns),
      cmocka_unit_test(test_no_allocation_per_row),
      cmocka_unit_test(test_no_allocation_per_row_with_metrics),
      cmocka_unit_test(test_threads),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
