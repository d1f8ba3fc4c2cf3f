/* bench_massless.c -- cost of one network right-hand side when it is dominated by the massless-node
 * velocities: a chain of N massless nodes between a mass (1000 kg, 10 m/s) and a fixed node, each
 * link a spring (1e5 N/m) and a dashpot (1e3 N s/m) in parallel, so every evaluation solves an
 * N x N tridiagonal force balance. For N = 1,000, 2,000 and 5,000 it prints the time per
 * mrc_net_rhs call (fastest of several rounds, each long enough to time) and the ratios to
 * N = 1,000; linear growth reads as ratios near 2 and 5. The massless nodes are created in a
 * scrambled order, so the linear cost does not rely on a lucky numbering. Exits 1 when one
 * evaluation at N = 5,000 takes 5 ms or more. Usage: bench_massless [--rounds R] */
#define _POSIX_C_SOURCE 199309L

#include "mrcrash.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The chain M - s_p(0) - s_p(1) - ... - s_p(N-1) - fixed, massless ids in a scrambled order p. */
static mrc_net *build_chain(int n) {
  mrc_net *net = NULL;
  int *id = (int *)malloc((size_t)n * sizeof(int)), *order = (int *)malloc((size_t)n * sizeof(int));
  int mass, wall, i, prev, rc;
  unsigned s = 12345u;
  if (id == NULL || order == NULL || mrc_net_create(&net, NULL) != MRC_OK) goto fail;
  rc = mrc_net_add_mass(net, 1000.0, 0.0, 10.0, &mass);
  if (rc == MRC_OK) rc = mrc_net_add_fixed(net, 0.0, &wall);
  for (i = 0; i < n; i++) order[i] = i;
  for (i = n - 1; i > 0; i--) {
    int j, t;
    s = s * 1103515245u + 12345u;
    j = (int)((s >> 8) % (unsigned)(i + 1));
    t = order[i];
    order[i] = order[j];
    order[j] = t;
  }
  for (i = 0; i < n && rc == MRC_OK; i++) rc = mrc_net_add_massless(net, 0.0, &id[i]);
  prev = mass;
  for (i = 0; i <= n && rc == MRC_OK; i++) {
    const int next = i < n ? id[order[i]] : wall;
    rc = mrc_net_add_spring(net, prev, next, 1e5, 0.0, NULL);
    if (rc == MRC_OK) rc = mrc_net_add_dashpot(net, prev, next, 1e3, NULL);
    prev = next;
  }
  if (rc == MRC_OK) rc = mrc_net_finalize(net);
  if (rc != MRC_OK) {
    fprintf(stderr, "building the chain of %d: %s\n", n, mrc_net_errmsg(net));
    goto fail;
  }
  free(id);
  free(order);
  return net;
fail:
  mrc_net_free(net);
  free(id);
  free(order);
  return NULL;
}

/* Seconds per mrc_net_rhs call at a compressed state, fastest of `rounds` timed rounds. */
static double time_rhs(mrc_net *net, int rounds) {
  size_t n = 0, i;
  double *y, *dy, best = 1e300;
  int r;
  mrc_net_state_size(net, &n);
  y = (double *)malloc(n * sizeof(double));
  dy = (double *)malloc(n * sizeof(double));
  if (y == NULL || dy == NULL) return -1.0;
  mrc_net_initial_state(net, y, n);
  for (i = 2; i < n; i++) y[i] += 1e-4 * (double)(i % 17); /* a state that is not all zeros */
  for (r = 0; r < rounds; r++) {
    long calls = 0, batch = 1;
    const double t0 = now();
    double t1 = t0;
    while (t1 - t0 < 0.1) {
      long k;
      for (k = 0; k < batch; k++)
        if (mrc_net_rhs(net, 0.0, y, dy) != MRC_OK) {
          fprintf(stderr, "mrc_net_rhs: %s\n", mrc_net_errmsg(net));
          free(y);
          free(dy);
          return -1.0;
        }
      calls += batch;
      batch *= 2;
      t1 = now();
    }
    if ((t1 - t0) / (double)calls < best) best = (t1 - t0) / (double)calls;
  }
  free(y);
  free(dy);
  return best;
}

int main(int argc, char **argv) {
  static const int sizes[] = {1000, 2000, 5000};
  double secs[3];
  int rounds = 5, k;
  if (argc == 3 && strcmp(argv[1], "--rounds") == 0) rounds = atoi(argv[2]);
  if (argc != 1 && !(argc == 3 && rounds >= 1)) {
    fprintf(stderr, "usage: %s [--rounds R]\n", argv[0]);
    return 2;
  }
  printf("massless_nodes,us_per_rhs,ratio_to_1000\n");
  for (k = 0; k < 3; k++) {
    mrc_net *net = build_chain(sizes[k]);
    if (net == NULL) return 1;
    secs[k] = time_rhs(net, rounds);
    mrc_net_free(net);
    if (secs[k] < 0.0) return 1;
    printf("%d,%.1f,%.2f\n", sizes[k], 1e6 * secs[k], secs[k] / secs[0]);
  }
  if (!(secs[2] < 5e-3)) {
    fprintf(stderr, "one right-hand side at 5,000 massless nodes took %.3f ms (target: under 5 ms)\n", 1e3 * secs[2]);
    return 1;
  }
  return 0;
}
