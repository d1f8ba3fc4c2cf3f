/* bench_crash32.c -- a fixed workload for instruction counts: the 32 crashes of bench_solvers (the
 * paper's eight models at 35, 45, 65 and 85 km/h, 2.25 V, 0 to 0.3 s) run once each with one
 * method and tolerance (default RK45 with the hysteresis formulation at rtol 3e-6, atol 1e-3 rtol,
 * the occupant's two peaks located, no samples: bench_solvers' cheapest setting meeting 1e-6), so
 * that `valgrind --tool=callgrind ./build/examples/bench_crash32` compares the per-step cost of two
 * builds exactly, free of timing noise. It prints the steps, RHS calls and peaks of every crash
 * (to the last digit, for comparing results), the rejected steps, and the totals. RK4 takes fixed
 * steps of 1e-5 s in the plain formulation: every crash stays inside its stability region (at
 * 2e-5 the 1-DoF integrated crash at 45 km/h did not), though not within 1e-6 of the peaks (its
 * cost per step is the point here; bench_solvers picks RK4's step by accuracy).
 * Usage: bench_crash32 [--method rk4|rk45|hyst|rodas|auto] [--rtol R] [--t-end S] [--repeat N] */
#include "mrcrash.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int usage(const char *prog) {
  fprintf(stderr, "usage: %s [--method rk4|rk45|hyst|rodas|auto] [--rtol R] [--t-end S] [--repeat N]\n", prog);
  return 2;
}

int main(int argc, char **argv) {
  static const double speeds_kmh[4] = {35.0, 45.0, 65.0, 85.0};
  int method = MRC_METHOD_RK45_HYST, repeat = 1, i, m, s, r;
  double rtol = 3e-6, t_end = 0.3;
  int64_t steps = 0, rejected = 0, rhs = 0;
  for (i = 1; i < argc; i++) {
    if (i + 1 < argc && strcmp(argv[i], "--method") == 0) {
      const char *a = argv[++i];
      if (strcmp(a, "rk4") == 0) method = MRC_METHOD_RK4;
      else if (strcmp(a, "rk45") == 0) method = MRC_METHOD_RK45;
      else if (strcmp(a, "hyst") == 0) method = MRC_METHOD_RK45_HYST;
      else if (strcmp(a, "rodas") == 0) method = MRC_METHOD_RODAS;
      else if (strcmp(a, "auto") == 0) method = MRC_METHOD_AUTO;
      else return usage(argv[0]);
    } else if (i + 1 < argc && strcmp(argv[i], "--rtol") == 0) {
      rtol = atof(argv[++i]);
    } else if (i + 1 < argc && strcmp(argv[i], "--t-end") == 0) {
      t_end = atof(argv[++i]);
    } else if (i + 1 < argc && strcmp(argv[i], "--repeat") == 0) {
      repeat = atoi(argv[++i]);
    } else {
      return usage(argv[0]);
    }
  }
  if (!(rtol > 0.0 && t_end > 0.0 && repeat >= 1)) return usage(argv[0]);
  for (m = 0; m < MRC_MODEL_COUNT; m++)
    for (s = 0; s < 4; s++) {
      mrc_model_options mo;
      mrc_sim_options so;
      mrc_net *net = NULL;
      mrc_result *res = NULL;
      int occ = 0, rc;
      double px = 0.0, pa = 0.0;
      int64_t st = 0, rej = 0, calls = 0;
      mrc_model_options_init(&mo, sizeof mo);
      mo.speed = speeds_kmh[s] / 3.6;
      mo.voltage = 2.25;
      rc = mrc_model_build(m, &mo, NULL, &net);
      if (rc == MRC_OK) rc = mrc_model_role_id(m, MRC_ROLE_OCCUPANT, &occ);
      mrc_sim_options_init(&so, sizeof so);
      so.ode.method = method;
      if (method == MRC_METHOD_AUTO) so.formulation = MRC_FORMULATION_HYSTERESIS;
      so.ode.rtol = rtol;
      so.ode.atol = 1e-3 * rtol;
      so.ode.h = method == MRC_METHOD_RK4 ? 1e-5 : 0.0;
      so.t_end = t_end;
      so.sample_dt = 0.0;
      so.peaks = ((int64_t)1 << MRC_PEAK_NODE_MAX_X) | ((int64_t)1 << MRC_PEAK_NODE_MAX_ABS_A);
      for (r = 0; r < repeat && rc == MRC_OK; r++) {
        mrc_result_free(res);
        res = NULL;
        rc = mrc_sim_run(net, &so, &res);
      }
      if (rc != MRC_OK) {
        fprintf(stderr, "%s at %g km/h: %s\n", mrc_model_name(m), speeds_kmh[s], mrc_strerror(rc));
        mrc_net_free(net);
        return 1;
      }
      mrc_result_peak(res, MRC_PEAK_NODE_MAX_X, occ, &px, NULL);
      mrc_result_peak(res, MRC_PEAK_NODE_MAX_ABS_A, occ, &pa, NULL);
      mrc_result_stat(res, MRC_STAT_ACCEPTED, &st);
      mrc_result_stat(res, MRC_STAT_REJECTED, &rej);
      mrc_result_stat(res, MRC_STAT_RHS_CALLS, &calls);
      printf("%-26s %4.0f km/h  steps %5lld  rejected %4lld  rhs %6lld  max x %.17g  max |a| %.17g\n", mrc_model_name(m),
             speeds_kmh[s], (long long)st, (long long)rej, (long long)calls, px, pa);
      steps += st;
      rejected += rej;
      rhs += calls;
      mrc_result_free(res);
      mrc_net_free(net);
    }
  printf("total: steps %lld  rejected %lld  rhs calls %lld\n", (long long)steps, (long long)rejected, (long long)rhs);
  return 0;
}
