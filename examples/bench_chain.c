/* bench_chain.c -- the cost of a crash run with every extremum located, against the size of the
 * network: a chain of N masses (1 kg each) joined by springs (1e6 N/m) and dashpots (10 N s/m), the
 * last one against a fixed barrier, the first starting at 10 m/s toward it, run for 0.01 s with
 * RK45 at rtol 1e-6 and MRC_PEAKS_ALL, for N = 1,000, 2,000 and 10,000. Prints each CPU time (best
 * of a few runs) and the ratio time(2N)/time(N), which is 2 when the cost per step is proportional
 * to the network's size (the steps do not depend on N: the wave reaches about the same number of
 * masses). Targets: ratio <= 2.3 at N = 1,000; 10,000 masses in under 2 s. The time without any
 * extremum located is printed beside it. With --massless each link runs through a massless node
 * (mass -[dashpot 50 N s/m]- node -[spring | dashpot]- mass), whose velocity the peaks of the
 * link need (the network's massless solve, not the peaks, then sets how the cost grows).
 * Usage: bench_chain [--massless] [N...] */
#include "mrcrash.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void) { return (double)clock() / (double)CLOCKS_PER_SEC; }

static mrc_net *chain(int n, int massless) {
  mrc_net *net = NULL;
  int i, prev = -1, wall, id, s;
  if (mrc_net_create(&net, NULL) != MRC_OK) return NULL;
  for (i = 0; i < n; i++) {
    mrc_net_add_mass(net, 1.0, 0.0, i == 0 ? 10.0 : 0.0, &id);
    if (prev >= 0 && massless) {
      mrc_net_add_massless(net, 0.0, &s);
      mrc_net_add_dashpot(net, prev, s, 50.0, NULL);
      mrc_net_add_spring(net, s, id, 1e6, 0.0, NULL);
      mrc_net_add_dashpot(net, s, id, 10.0, NULL);
    } else if (prev >= 0) {
      mrc_net_add_spring(net, prev, id, 1e6, 0.0, NULL);
      mrc_net_add_dashpot(net, prev, id, 10.0, NULL);
    }
    prev = id;
  }
  mrc_net_add_fixed(net, 0.0, &wall);
  mrc_net_add_spring(net, prev, wall, 1e6, 0.0, NULL);
  mrc_net_add_dashpot(net, prev, wall, 10.0, NULL);
  if (mrc_net_finalize(net) != MRC_OK) {
    fprintf(stderr, "chain of %d: %s\n", n, mrc_net_errmsg(net));
    mrc_net_free(net);
    return NULL;
  }
  return net;
}

/* Best of `reps` runs, in seconds; *steps gets the accepted steps. */
static double time_run(mrc_net *net, int reps, int64_t peaks, int64_t *steps) {
  mrc_sim_options o;
  double best = 1e300;
  int r;
  mrc_sim_options_init(&o, sizeof o);
  o.t_end = 0.01;
  o.ode.rtol = 1e-6;
  o.peaks = peaks;
  for (r = 0; r < reps; r++) {
    mrc_result *res = NULL;
    const double t0 = now();
    const int rc = mrc_sim_run(net, &o, &res);
    const double dt = now() - t0;
    if (rc != MRC_OK) {
      fprintf(stderr, "run failed: %s\n", mrc_net_errmsg(net));
      return -1.0;
    }
    mrc_result_stat(res, MRC_STAT_ACCEPTED, steps);
    mrc_result_free(res);
    if (dt < best) best = dt;
  }
  return best;
}

int main(int argc, char **argv) {
  static const int defaults[] = {1000, 2000, 10000}, defaults_massless[] = {100, 200, 400};
  int sizes[16], count = 0, i, massless = 0;
  double times[16];
  for (i = 1; i < argc && count < 16; i++) {
    if (strcmp(argv[i], "--massless") == 0)
      massless = 1;
    else
      sizes[count++] = atoi(argv[i]);
  }
  if (count == 0)
    for (i = 0; i < 3; i++) sizes[count++] = massless ? defaults_massless[i] : defaults[i];
  printf("chain of N masses%s, t_end 0.01 s, RK45 rtol 1e-6 (CPU s, best of 3; 1 above 2,000)\n",
         massless ? " linked through massless nodes" : "");
  printf("%8s %8s %12s %12s %16s\n", "N", "steps", "all peaks", "no peaks", "all: t(N)/t(N/2)");
  for (i = 0; i < count; i++) {
    int64_t steps = 0, steps0 = 0;
    const int reps = sizes[i] <= 2000 ? 3 : 1;
    mrc_net *net = chain(sizes[i], massless);
    double t_none;
    if (net == NULL) return 1;
    times[i] = time_run(net, reps, MRC_PEAKS_ALL, &steps);
    t_none = time_run(net, reps, 0, &steps0);
    mrc_net_free(net);
    if (times[i] < 0.0 || t_none < 0.0) return 1;
    printf("%8d %8lld %12.4f %12.4f", sizes[i], (long long)steps, times[i], t_none);
    if (i > 0 && sizes[i] == 2 * sizes[i - 1])
      printf(" %16.2f\n", times[i] / times[i - 1]);
    else
      printf(" %16s\n", "");
  }
  return 0;
}
