/* bench_network.c -- cost of a simulated crash: for each of the paper's eight models at 35 km/h
 * and 2.25 V, and each integration method (RK4 at a fixed step, RK45, the hysteresis-exact RK45),
 * the steps, right-hand-side calls and microseconds of
 * CPU per crash (minimum over repeats), as CSV. Peaks only, no stored series, as a design sweep
 * would run. Usage: bench_network [--repeat N] [--rtol R] [--rk4-h H] [--t-end T] */
#include "mrcrash.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double cpu_seconds(void) { return (double)clock() / (double)CLOCKS_PER_SEC; }

static int usage(const char *prog) {
  fprintf(stderr, "usage: %s [--repeat N] [--rtol R] [--rk4-h H] [--t-end T]\n", prog);
  return 2;
}

int main(int argc, char **argv) {
  int repeat = 5, i, model;
  double rtol = 1e-6, rk4_h = 2e-6, t_end = 0.3;
  const int methods[3] = {MRC_METHOD_RK4, MRC_METHOD_RK45, MRC_METHOD_RK45_HYST};
  const char *method_names[3] = {"rk4", "rk45", "rk45_hyst"};
  for (i = 1; i < argc; i++) {
    if (i + 1 < argc && strcmp(argv[i], "--repeat") == 0) {
      repeat = atoi(argv[++i]);
    } else if (i + 1 < argc && strcmp(argv[i], "--rtol") == 0) {
      rtol = atof(argv[++i]);
    } else if (i + 1 < argc && strcmp(argv[i], "--rk4-h") == 0) {
      rk4_h = atof(argv[++i]);
    } else if (i + 1 < argc && strcmp(argv[i], "--t-end") == 0) {
      t_end = atof(argv[++i]);
    } else {
      return usage(argv[0]);
    }
  }
  if (repeat < 1 || !(rtol > 0.0) || !(rk4_h > 0.0) || !(t_end > 0.0)) return usage(argv[0]);

  printf("model,method,rtol,h,t_end,steps,rhs_calls,us_per_crash,max_displacement_m\n");
  for (model = 0; model < MRC_MODEL_COUNT; model++) {
    int k;
    for (k = 0; k < 3; k++) {
      mrc_model_options mo;
      mrc_sim_options so;
      mrc_net *net = NULL;
      double best = 1e300, xmax = 0.0;
      int64_t steps = 0, calls = 0;
      int rep, occ, rc;
      mrc_model_options_init(&mo, sizeof mo);
      rc = mrc_model_build(model, &mo, NULL, &net);
      if (rc != MRC_OK) {
        fprintf(stderr, "%s: %s\n", mrc_model_name(model), mrc_strerror(rc));
        return 1;
      }
      mrc_model_role_id(model, MRC_ROLE_OCCUPANT, &occ);
      mrc_sim_options_init(&so, sizeof so);
      so.ode.method = methods[k];
      so.ode.rtol = rtol;
      so.ode.atol = rtol * 1e-3;
      so.ode.h = methods[k] == MRC_METHOD_RK4 ? rk4_h : 0.0;
      so.t_end = t_end;
      so.sample_dt = 0.0;
      for (rep = 0; rep < repeat; rep++) {
        mrc_result *r = NULL;
        const double t0 = cpu_seconds();
        rc = mrc_sim_run(net, &so, &r);
        {
          const double dt = cpu_seconds() - t0;
          if (rc != MRC_OK) {
            fprintf(stderr, "%s %s: %s\n", mrc_model_name(model), method_names[k], mrc_net_errmsg(net));
            mrc_net_free(net);
            return 1;
          }
          if (dt < best) best = dt;
        }
        mrc_result_stat(r, MRC_STAT_ACCEPTED, &steps);
        mrc_result_stat(r, MRC_STAT_RHS_CALLS, &calls);
        mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, occ, &xmax, NULL);
        mrc_result_free(r);
      }
      printf("%s,%s,%g,%g,%g,%lld,%lld,%.1f,%.6f\n", mrc_model_name(model), method_names[k],
             methods[k] != MRC_METHOD_RK4 ? rtol : 0.0, methods[k] == MRC_METHOD_RK4 ? rk4_h : 0.0, t_end,
             (long long)steps, (long long)calls, best * 1e6, xmax);
      mrc_net_free(net);
    }
  }
  return 0;
}
