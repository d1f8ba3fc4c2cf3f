/* bench_rhs.c -- cost of the network right-hand side against a hand-fused right-hand side of the
 * same model. For the 1-DoF integrated and the 2-DoF integrated-M1 models (35 km/h, 2.25 V, two
 * MRAs) the model's equations are written out here by hand, in the network's state layout, the
 * way a user would code that one model; they are first checked against mrc_net_rhs on random
 * states (agreement to 1e-12 of the largest term in each component), then both are timed over
 * the same states, each called through an mrc_rhs_fn pointer as an integrator calls it, in
 * interleaved rounds. Prints nanoseconds per call (fastest round) and the ratio network / fused.
 * Usage: bench_rhs [--calls N] [--rounds R] */
#define _POSIX_C_SOURCE 199309L

#include "mrcrash.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ---- the model's parameters, as a hand-written RHS would keep them ---------------------------- */
typedef struct fused_params {
  double m, m1, m2;                        /* masses, kg */
  double k2, c2, k3, c3, k4, c4;           /* structure */
  double c0a, c0b, c1a, c1b, aa, ab, k0, k1, x0, gamma, beta, A, eta; /* Table 2 (n = 2) */
  double volts;                            /* commanded voltage */
  double count;                            /* devices in parallel */
} fused_params;

/* Spencer's device (eqs 1-7, n = 2) at stroke d, rate dd: total force of `count` devices and the
 * internal derivatives. */
#define FUSED_MRA(P, d, dd, yy, z, u, F, dy, dz, du)                                                \
  do {                                                                                             \
    const double alpha_ = (P)->aa + (P)->ab * (u), c0_ = (P)->c0a + (P)->c0b * (u);                \
    const double c1_ = (P)->c1a + (P)->c1b * (u);                                                  \
    const double ydot_ = (alpha_ * (z) + c0_ * (dd) + (P)->k0 * ((d) - (yy))) / (c0_ + c1_);       \
    const double w_ = (dd) - ydot_;                                                                \
    (F) = (P)->count * (c1_ * ydot_ + (P)->k1 * ((d) - (P)->x0));                                  \
    (dy) = ydot_;                                                                                  \
    (dz) = -(P)->gamma * fabs(w_) * (z) * fabs(z) - (P)->beta * w_ * (z) * (z) + (P)->A * w_;      \
    (du) = -(P)->eta * ((u) - (P)->volts);                                                         \
  } while (0)

/* 1-DoF integrated, M -[k2 | c2 | 2 x MRA]- barrier. State: x, v, y, z, u, E_k2, E_c2, E_mra. */
static int rhs_fused_1dof(double t, const double *y, double *dydt, void *user) {
  const fused_params *P = (const fused_params *)user;
  const double x = y[0], v = y[1];
  const double fk = P->k2 * x, fc = P->c2 * v;
  double F, dy, dz, du;
  (void)t;
  FUSED_MRA(P, x, v, y[2], y[3], y[4], F, dy, dz, du);
  dydt[0] = v;
  dydt[1] = -(fk + fc + F) / P->m;
  dydt[2] = dy;
  dydt[3] = dz;
  dydt[4] = du;
  dydt[5] = fk * v;
  dydt[6] = fc * v;
  dydt[7] = F * v;
  return 0;
}

/* 2-DoF integrated M1, M2 -[k4 | c4]- M1 -[k3 | c3 | 2 x MRA]- barrier. State: x1, v1, x2, v2,
 * y, z, u, E_k3, E_c3, E_k4, E_c4, E_mra. */
static int rhs_fused_2dof(double t, const double *y, double *dydt, void *user) {
  const fused_params *P = (const fused_params *)user;
  const double x1 = y[0], v1 = y[1], x2 = y[2], v2 = y[3];
  const double dc = x2 - x1, vc = v2 - v1;
  const double fk3 = P->k3 * x1, fc3 = P->c3 * v1, fk4 = P->k4 * dc, fc4 = P->c4 * vc;
  double F, dy, dz, du;
  (void)t;
  FUSED_MRA(P, x1, v1, y[4], y[5], y[6], F, dy, dz, du);
  dydt[0] = v1;
  dydt[1] = (fk4 + fc4 - fk3 - fc3 - F) / P->m1;
  dydt[2] = v2;
  dydt[3] = -(fk4 + fc4) / P->m2;
  dydt[4] = dy;
  dydt[5] = dz;
  dydt[6] = du;
  dydt[7] = fk3 * v1;
  dydt[8] = fc3 * v1;
  dydt[9] = fk4 * vc;
  dydt[10] = fc4 * vc;
  dydt[11] = F * v1;
  return 0;
}

/* Magnitude of the largest term of each component of the fused formulas: the scale of the
 * rounding error both implementations make, against which their agreement is judged. */
static void term_scale(int dof, const fused_params *P, const double *y, double *s) {
  const double x = y[0], v = y[1];
  const size_t im = dof == 1 ? 2 : 4;
  const double yy = y[im], z = y[im + 1], u = y[im + 2];
  const double alpha = P->aa + P->ab * u, c0 = P->c0a + P->c0b * u, c1 = P->c1a + P->c1b * u;
  const double ys = (fabs(alpha * z) + fabs(c0 * v) + fabs(P->k0 * (x - yy))) / (c0 + c1);
  const double ws = fabs(v) + ys; /* bound of |w| = |v - ydot| */
  const double Fs = P->count * (c1 * ys + fabs(P->k1 * (x - P->x0)) + P->k1 * fabs(P->x0));
  const double zs = (P->gamma + P->beta) * ws * z * z + P->A * ws;
  if (dof == 1) {
    const double fks = fabs(P->k2 * x), fcs = fabs(P->c2 * v);
    s[0] = fabs(v);
    s[1] = (fks + fcs + Fs) / P->m;
    s[5] = fks * fabs(v);
    s[6] = fcs * fabs(v);
    s[7] = Fs * fabs(v);
  } else {
    const double x2 = y[2], v2 = y[3];
    const double fk3 = fabs(P->k3 * x), fc3 = fabs(P->c3 * v);
    const double fk4 = P->k4 * (fabs(x2) + fabs(x)), fc4 = P->c4 * (fabs(v2) + fabs(v));
    s[0] = fabs(v);
    s[1] = (fk3 + fc3 + fk4 + fc4 + Fs) / P->m1;
    s[2] = fabs(v2);
    s[3] = (fk4 + fc4) / P->m2;
    s[7] = fk3 * fabs(v);
    s[8] = fc3 * fabs(v);
    s[9] = fk4 * (fabs(v2) + fabs(v));
    s[10] = fc4 * (fabs(v2) + fabs(v));
    s[11] = Fs * fabs(v);
  }
  s[im] = ys;
  s[im + 1] = zs;
  s[im + 2] = P->eta * (fabs(u) + P->volts);
}

/* ---- set-up ------------------------------------------------------------------------------------ */

static int params_from(const mrc_model_options *mo, fused_params *P) {
  static const int keys[] = {MRC_MRA_C0A, MRC_MRA_C0B,   MRC_MRA_C1A,  MRC_MRA_C1B, MRC_MRA_ALPHA_A,
                             MRC_MRA_ALPHA_B, MRC_MRA_K0, MRC_MRA_K1, MRC_MRA_GAMMA, MRC_MRA_BETA,
                             MRC_MRA_A,   MRC_MRA_ETA};
  double *dst[] = {&P->c0a, &P->c0b, &P->c1a, &P->c1b, &P->aa, &P->ab, &P->k0, &P->k1, &P->gamma, &P->beta, &P->A, &P->eta};
  size_t i;
  double n = 0.0;
  for (i = 0; i < sizeof keys / sizeof keys[0]; i++)
    if (mrc_mra_param_default(keys[i], dst[i]) != MRC_OK) return -1;
  if (mrc_mra_param_default(MRC_MRA_N, &n) != MRC_OK || n != 2.0) return -1;
  P->m = mo->m;
  P->m1 = mo->m1;
  P->m2 = mo->m2;
  P->k2 = mo->k2;
  P->c2 = mo->c2;
  P->k3 = mo->k3;
  P->c3 = mo->c3;
  P->k4 = mo->k4;
  P->c4 = mo->c4;
  P->x0 = mo->x0;
  P->volts = mo->voltage;
  P->count = (double)mo->mra_count;
  return 0;
}

/* The fused functions hard-code the state layout, as a hand-written RHS would: check it is the
 * network's. */
static int layout_matches(const mrc_net *net, int dof) {
  size_t i, n;
  const int mass[2][2] = {{1, -1}, {1, 2}};
  const int mra_elem = dof == 1 ? 2 : 4, ne = dof == 1 ? 3 : 5;
  size_t next = 0;
  int k;
  if (mrc_net_state_size(net, &n) != MRC_OK || n != (size_t)(dof == 1 ? 8 : 12)) return 0;
  for (k = 0; k < 2; k++) {
    const int node = mass[dof - 1][k];
    if (node < 0) continue;
    if (mrc_net_state_index(net, MRC_VAR_NODE_X, node, &i) != MRC_OK || i != next++) return 0;
    if (mrc_net_state_index(net, MRC_VAR_NODE_V, node, &i) != MRC_OK || i != next++) return 0;
  }
  for (k = MRC_VAR_MRA_Y; k <= MRC_VAR_MRA_U; k++)
    if (mrc_net_state_index(net, k, mra_elem, &i) != MRC_OK || i != next++) return 0;
  for (k = 0; k < ne; k++)
    if (mrc_net_state_index(net, MRC_VAR_ENERGY, k, &i) != MRC_OK || i != next++) return 0;
  return 1;
}

/* xorshift64*, uniform in [lo, hi) */
static double uniform(uint64_t *s, double lo, double hi) {
  *s ^= *s >> 12;
  *s ^= *s << 25;
  *s ^= *s >> 27;
  return lo + (hi - lo) * (double)((*s * UINT64_C(2685821657736338717)) >> 11) * (1.0 / 9007199254740992.0);
}

/* Crash-sized random states: x in [-0.2, 1.2] m, v in [-15, 15] m/s, y in [-0.5, 1] m, z inside
 * the Bouc-Wen bounds (|z| < 6.4 mm), u in [0, 2.25] V, energies in [0, 3e4] J. */
static void random_states(int dof, double *Y, size_t count, size_t n, uint64_t *seed) {
  size_t k, i;
  const size_t im = dof == 1 ? 2 : 4;
  for (k = 0; k < count; k++) {
    double *y = Y + k * n;
    for (i = 0; i < im; i += 2) {
      y[i] = uniform(seed, -0.2, 1.2);
      y[i + 1] = uniform(seed, -15.0, 15.0);
    }
    y[im] = uniform(seed, -0.5, 1.0);
    y[im + 1] = uniform(seed, -6.4e-3, 6.4e-3);
    y[im + 2] = uniform(seed, 0.0, 2.25);
    for (i = im + 3; i < n; i++) y[i] = uniform(seed, 0.0, 3e4);
  }
}

static double cpu_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Seconds for `calls` calls of f cycling through the states. The function is reached through a
 * volatile pointer, so it is an opaque indirect call for both implementations, as it is inside an
 * integrator. */
static double one_round(mrc_rhs_fn fn, void *user, const double *Y, size_t count, size_t n, double *out, long calls,
                        double *checksum) {
  mrc_rhs_fn volatile f = fn;
  const double t0 = cpu_now();
  double dt;
  long c;
  size_t k = 0;
  for (c = 0; c < calls; c++) {
    f(0.01, Y + k * n, out, user);
    if (++k == count) k = 0;
  }
  dt = cpu_now() - t0;
  *checksum += out[1];
  return dt;
}

/* mrc_net_rhs called directly (no forwarding through the callback), same loop. */
static double one_round_direct(mrc_net *net, const double *Y, size_t count, size_t n, double *out, long calls,
                               double *checksum) {
  mrc_net *volatile vnet = net;
  const double t0 = cpu_now();
  double dt;
  long c;
  size_t k = 0;
  for (c = 0; c < calls; c++) {
    mrc_net_rhs(vnet, 0.01, Y + k * n, out);
    if (++k == count) k = 0;
  }
  dt = cpu_now() - t0;
  *checksum += out[1];
  return dt;
}

static int usage(const char *prog) {
  fprintf(stderr, "usage: %s [--calls N] [--rounds R]\n", prog);
  return 2;
}

#define N_STATES 512

int main(int argc, char **argv) {
  const int models[2] = {MRC_MODEL_1DOF_INTEGRATED, MRC_MODEL_2DOF_INTEGRATED_M1};
  const mrc_rhs_fn fused[2] = {rhs_fused_1dof, rhs_fused_2dof};
  long calls = 2000000;
  int rounds = 15, i, which;
  double checksum = 0.0;
  for (i = 1; i < argc; i++) {
    if (i + 1 < argc && strcmp(argv[i], "--calls") == 0) {
      calls = atol(argv[++i]);
    } else if (i + 1 < argc && strcmp(argv[i], "--rounds") == 0) {
      rounds = atoi(argv[++i]);
    } else {
      return usage(argv[0]);
    }
  }
  if (calls < 1 || rounds < 1) return usage(argv[0]);

  printf("network RHS vs hand-fused RHS, ns per call (fastest of %d interleaved rounds of %ld calls over %d "
         "random states)\n",
         rounds, calls, N_STATES);
  printf("%-20s %6s %12s %14s %12s %10s %16s\n", "model", "states", "max_diff", "net_callback", "net_direct", "fused",
         "ratio(callback)");
  for (which = 0; which < 2; which++) {
    const int dof = which == 0 ? 1 : 2;
    mrc_model_options mo;
    fused_params P;
    mrc_net *net = NULL;
    size_t n = 0, k, j;
    double *Y, *a, *b, *s, worst = 0.0, t_net, t_direct, t_fused;
    uint64_t seed = UINT64_C(0x2545f4914f6cdd1d);
    int r;
    mrc_model_options_init(&mo, sizeof mo);
    if (mrc_model_build(models[which], &mo, NULL, &net) != MRC_OK || params_from(&mo, &P) != 0 ||
        mrc_net_state_size(net, &n) != MRC_OK) {
      fprintf(stderr, "%s: could not set up\n", mrc_model_name(models[which]));
      return 1;
    }
    if (!layout_matches(net, dof)) {
      fprintf(stderr, "%s: the network's state layout is not the one the fused RHS assumes\n",
              mrc_model_name(models[which]));
      return 1;
    }
    Y = (double *)malloc(N_STATES * n * sizeof(double));
    a = (double *)malloc(3 * n * sizeof(double));
    if (Y == NULL || a == NULL) return 1;
    b = a + n;
    s = b + n;
    random_states(dof, Y, N_STATES, n, &seed);

    /* Agreement first: the fused RHS is the same model. */
    for (k = 0; k < N_STATES; k++) {
      const double *y = Y + k * n;
      if (mrc_net_rhs(net, 0.01, y, a) != MRC_OK || fused[which](0.01, y, b, &P) != 0) return 1;
      term_scale(dof, &P, y, s);
      for (j = 0; j < n; j++) {
        const double e = fabs(a[j] - b[j]) / (s[j] > 0.0 ? s[j] : 1.0);
        if (!(e <= 1e-12)) {
          fprintf(stderr, "%s: component %zu differs: network %.17g, fused %.17g (scale %g)\n",
                  mrc_model_name(models[which]), j, a[j], b[j], s[j]);
          return 1;
        }
        if (e > worst) worst = e;
      }
    }

    /* The three are timed in interleaved rounds, so that a disturbance of the (shared) machine
     * hits all of them alike; each keeps its fastest round. */
    t_net = t_direct = t_fused = HUGE_VAL;
    for (r = 0; r < rounds; r++) {
      t_net = fmin(t_net, one_round(mrc_net_rhs_callback, net, Y, N_STATES, n, a, calls, &checksum));
      t_direct = fmin(t_direct, one_round_direct(net, Y, N_STATES, n, a, calls, &checksum));
      t_fused = fmin(t_fused, one_round(fused[which], &P, Y, N_STATES, n, b, calls, &checksum));
    }
    t_net *= 1e9 / (double)calls;
    t_direct *= 1e9 / (double)calls;
    t_fused *= 1e9 / (double)calls;
    printf("%-20s %6zu %12.1e %14.1f %12.1f %10.1f %15.2fx\n", mrc_model_name(models[which]), n, worst, t_net,
           t_direct, t_fused, t_net / t_fused);
    free(Y);
    free(a);
    mrc_net_free(net);
  }
  printf("(target: network <= 1.5x fused; checksum %.3g)\n", checksum);
  return 0;
}
