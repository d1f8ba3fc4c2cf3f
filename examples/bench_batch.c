/* bench_batch.c -- the cost per case of a batch run against standalone runs of the same crashes:
 * the 2-DoF integrated-M1 model (mrc_model_build), a grid of 4 speeds (35, 45, 65, 85 km/h) x 4
 * voltages (0 to 2.25 V) x 4 damper sizes (c0a, c0b, alpha_a, alpha_b scaled by 0.5 to 2), run
 * for 0.3 s by RK45 with the hysteresis formulation at rtol 1e-6, two peaks located (occupant
 * deceleration, front crush), no series stored. The standalone loop sets the same parameters on
 * one network (no rebuild) and calls mrc_sim_run and mrc_result_free for each case; the batch
 * loop is one mrc_batch_run over the table. Prints the CPU time per case of both (best of a few
 * repetitions) and their ratio; target: batch / standalone <= 1.05. Also checks that both give
 * the same peaks bit for bit. Usage: bench_batch [repetitions] */
#include "mrcrash.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum { N_SPEED = 4, N_VOLT = 4, N_SIZE = 4, ROWS = N_SPEED * N_VOLT * N_SIZE, N_IN = 6, N_OUT = 2 };
static const int scaled[4] = {MRC_MRA_C0A, MRC_MRA_C0B, MRC_MRA_ALPHA_A, MRC_MRA_ALPHA_B};

static double now(void) { return (double)clock() / (double)CLOCKS_PER_SEC; }

static int fail(const char *what, int rc, const char *msg) {
  fprintf(stderr, "bench_batch: %s: %s (%s)\n", what, mrc_strerror(rc), msg);
  return 1;
}

/* The case table: speed (m/s), voltage (V), then the four scaled MRA parameters. */
static void table(double *in, const double *base) {
  const double kmh[N_SPEED] = {35.0, 45.0, 65.0, 85.0};
  size_t r = 0;
  int i, j, k, p;
  for (i = 0; i < N_SPEED; i++)
    for (j = 0; j < N_VOLT; j++)
      for (k = 0; k < N_SIZE; k++, r++) {
        const double size = 0.5 + 0.5 * (double)k;
        in[r * N_IN + 0] = kmh[i] / 3.6;
        in[r * N_IN + 1] = 2.25 * (double)j / (N_VOLT - 1);
        for (p = 0; p < 4; p++) in[r * N_IN + 2 + (size_t)p] = size * base[p];
      }
}

/* One case by hand: the parameters set on the network, mrc_sim_run, the two peaks. */
static int standalone(mrc_net *net, const mrc_sim_options *o, const double *row, int mra, int front, int occupant,
                      double *out) {
  mrc_result *r = NULL;
  int i, n = 0, rc, p;
  mrc_net_node_count(net, &n);
  for (i = 0; i < n; i++) {
    int kind = 0;
    double x0 = 0.0;
    mrc_net_node_kind(net, i, &kind);
    if (kind != MRC_NODE_MASS) continue;
    mrc_net_get_initial(net, i, &x0, NULL);
    mrc_net_set_initial(net, i, x0, row[0]);
  }
  mrc_net_set_voltage(net, mra, row[1]);
  for (p = 0; p < 4; p++) mrc_net_set_mra_param(net, mra, scaled[p], row[2 + p]);
  rc = mrc_sim_run(net, o, &r);
  if (rc != MRC_OK) return rc;
  mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_A, occupant, &out[0], NULL);
  mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, front, &out[1], NULL);
  mrc_result_free(r);
  return MRC_OK;
}

int main(int argc, char **argv) {
  const int reps = argc > 1 ? atoi(argv[1]) : 5;
  const int model = MRC_MODEL_2DOF_INTEGRATED_M1;
  static double in[ROWS * N_IN], out_b[ROWS * N_OUT], out_s[ROWS * N_OUT];
  static int status[ROWS];
  double base[4], best_b = 1e30, best_s = 1e30;
  mrc_sim_options o;
  mrc_net *net = NULL;
  mrc_batch *b = NULL;
  int mra, front, occupant, rep, p, rc;
  size_t r, failed = 0;
  mrc_sim_options_init(&o, sizeof o);
  o.formulation = MRC_FORMULATION_HYSTERESIS;
  o.t_end = 0.3;
  o.sample_dt = 0.0;
  o.peaks = ((int64_t)1 << MRC_PEAK_NODE_MAX_ABS_A) | ((int64_t)1 << MRC_PEAK_NODE_MAX_X);
  rc = mrc_model_build(model, NULL, NULL, &net);
  if (rc != MRC_OK) return fail("model", rc, "");
  mrc_model_role_id(model, MRC_ROLE_MRA, &mra);
  mrc_model_role_id(model, MRC_ROLE_FRONT, &front);
  mrc_model_role_id(model, MRC_ROLE_OCCUPANT, &occupant);
  for (p = 0; p < 4; p++) mrc_net_get_mra_param(net, mra, scaled[p], &base[p]);
  table(in, base);
  rc = mrc_batch_create(net, &o, &b);
  if (rc != MRC_OK) return fail("batch", rc, mrc_net_errmsg(net));
  mrc_batch_add_input(b, MRC_BATCH_IN_SPEED, 0, 0, NULL);
  mrc_batch_add_input(b, MRC_BATCH_IN_VOLTAGE, mra, 0, NULL);
  for (p = 0; p < 4; p++) mrc_batch_add_input(b, MRC_BATCH_IN_MRA_PARAM, mra, scaled[p], NULL);
  mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK, occupant, MRC_PEAK_NODE_MAX_ABS_A, NULL);
  mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK, front, MRC_PEAK_NODE_MAX_X, NULL);
  for (rep = 0; rep < reps; rep++) {
    /* alternate the two so that a change of machine load hits both alike */
    double t0 = now(), t;
    rc = mrc_batch_run(b, ROWS, in, N_IN, out_b, N_OUT, status, &failed);
    t = now() - t0;
    if (rc != MRC_OK || failed != 0) return fail("batch run", rc != MRC_OK ? rc : status[0], mrc_batch_errmsg(b));
    if (t < best_b) best_b = t;
    t0 = now();
    for (r = 0; r < ROWS; r++) {
      rc = standalone(net, &o, in + r * N_IN, mra, front, occupant, out_s + r * N_OUT);
      if (rc != MRC_OK) return fail("standalone run", rc, mrc_net_errmsg(net));
    }
    t = now() - t0;
    if (t < best_s) best_s = t;
  }
  if (memcmp(out_b, out_s, sizeof out_b) != 0) {
    fprintf(stderr, "bench_batch: the batch and the standalone runs differ\n");
    return 1;
  }
  printf("2-DoF integrated-M1, %d cases (4 speeds x 4 voltages x 4 sizes), RK45 + hysteresis, rtol 1e-6, 2 peaks\n",
         ROWS);
  printf("standalone mrc_sim_run : %8.2f us per case\n", 1e6 * best_s / ROWS);
  printf("mrc_batch_run          : %8.2f us per case\n", 1e6 * best_b / ROWS);
  printf("ratio batch/standalone : %8.3f (target <= 1.05); outputs identical bit for bit\n", best_b / best_s);
  mrc_batch_free(b);
  mrc_net_free(net);
  return 0;
}
