/* bench_floor.c -- how far a crash run through mrcrash's public API is from the floor: a
 * Dormand-Prince 5(4) solver fused by hand with the one model it solves. The model is the paper's
 * 1-DoF integrated crash (mass M, structure k2 | c2 and two MRAs in parallel against the barrier,
 * 2.25 V, filter from u = 0) in the hysteresis-exact formulation that mrcrash's
 * MRC_FORMULATION_HYSTERESIS evaluates: state x, v, y, u, the Bouc-Wen z in closed form along the
 * relative stroke w = x - y from the turning reference (s, w_r, theta_r), each reversal of wdot
 * located on the dense output and turning the reference there (the first step after it limited
 * by the stability bound on the new branch, as mrcrash limits it), the peak crush (max x) and the peak
 * deceleration (max |a|) by root finding of their derivatives on the dense output, each value then
 * from its step taken again to the located time (as mrcrash takes it). Both solvers run
 * at 35, 45, 65 and 85 km/h to t_end (default 1.0 s) over the tolerance ladder of bench_solvers;
 * each is then taken at its cheapest tolerance that keeps both peaks of all four crashes within
 * 1e-6 of a tight reference (mrcrash RK45_HYST at rtol 1e-12, itself checked against the fused
 * solver and plain RK45 at the same tolerance), and the time per crash and the ratio are printed per
 * speed. The mrcrash side is one mrc_sim_run call per crash (the cost of a single crash a user
 * pays, allocation of the run and its result included), with the method chosen by --method. The
 * fused solver runs once more with its stage evaluations behind a call through a function pointer,
 * as an integrator calls a right-hand side, which splits the ratio into what calling costs and
 * what is mrcrash's own. A
 * second section times the network right-hand side against hand-fused right-hand sides of the same
 * models in the network's state layout (ns per call).
 * (--api batch: per row of an mrc_batch_run instead, the cost a sweep pays per case.)
 * Usage: bench_floor [--method NAME] [--formulation plain|hysteresis] [--api run|batch] [--t-end S]
 *                    [--repeat N] [--calls N] [--rounds R] [--no-rhs] [--no-crash] [--clock] */
#define _POSIX_C_SOURCE 199309L

#include "mrcrash.h"
#include "common/bench_clock.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>


/* ---- the mrcrash methods this benchmark can run ----------------------------------------------
 * One row per method: its name on the command line, its mrc_method id, the formulation it runs
 * with unless --formulation says otherwise, and whether it is a fixed-step method (then the step,
 * not a tolerance, is searched). A method appended to mrc_method is one more row. */
typedef struct mrc_method_row {
  const char *name;
  int method;
  int formulation;
  int fixed_step;
} mrc_method_row;

static const mrc_method_row mrc_methods[] = {
    {"rk4", MRC_METHOD_RK4, MRC_FORMULATION_PLAIN, 1},
    {"rk45", MRC_METHOD_RK45, MRC_FORMULATION_PLAIN, 0},
    {"rk45_hyst", MRC_METHOD_RK45_HYST, MRC_FORMULATION_HYSTERESIS, 0},
    {"rodas", MRC_METHOD_RODAS, MRC_FORMULATION_PLAIN, 0},
    {"auto_hyst", MRC_METHOD_AUTO, MRC_FORMULATION_HYSTERESIS, 0},
};
#define N_MRC_METHODS (sizeof mrc_methods / sizeof mrc_methods[0])

/* ---- the crash set and the tolerance ladder (those of bench_solvers) ------------------------- */
#define N_SPEEDS 4
static const double speeds_kmh[N_SPEEDS] = {35.0, 45.0, 65.0, 85.0};
#define N_TOLS 13
static const double tolerances[N_TOLS] = {1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7,
                                          3e-8, 1e-8, 3e-9, 1e-9, 3e-10, 1e-10};
#define ATOL_RATIO 1e-3
#define REF_RTOL 1e-12
#define TARGET_ERR 1e-6
/* How far the fused solver at REF_RTOL may sit from the reference before the benchmark refuses to
 * compare (both integrate the same model; measured agreement is about 1e-13). */
#define FUSED_CHECK 1e-10
/* How far the fused solver with its stages called may sit from it (the same arithmetic: only a
 * compiler contracting products differently in the two builds of a stage moves a last bit). */
#define CALLED_CHECK 1e-12

/* ==== the hand-fused model ======================================================================
 * Parameters as a hand-written solver keeps them, read from the library's defaults and the model
 * options (so they are the network's), and the closed form of the Bouc-Wen law for n = 2
 * (docs/numerics.md, "Hysteresis formulation"): with p = s*z and theta the phase,
 *   p >= 0: p = q tanh(k theta),  q = sqrt(A/(gamma+beta)), k = sqrt(A (gamma+beta))
 *   p <  0: p = A theta (gamma = beta), r tan(m theta) (gamma > beta), r tanh(m theta) (gamma < beta),
 *           r = sqrt(A/|gamma-beta|), m = sqrt(A |gamma-beta|),
 * and z = s * p(theta_r + s (w - w_r)) along a stretch of constant s = sign(wdot). */
typedef struct fused_params {
  double m, m1, m2;                        /* masses, kg */
  double k2, c2, k3, c3, k4, c4;           /* structure */
  double c0a, c0b, c1a, c1b, aa, ab, k0, k1, x0, gamma, beta, A, eta; /* Table 2 (n = 2) */
  double volts;                            /* commanded voltage */
  double count;                            /* devices in parallel */
  double inv_m;                            /* 1/m */
  double q, k, r, mneg;                    /* closed form, as above */
  int neg;                                 /* negative branch: 0 linear, 1 tan, 2 tanh */
  double v0, u0;                           /* initial velocity and filtered voltage */
} fused_params;

/* The turning reference of the current stretch. */
typedef struct turn_ref {
  double s, wr, thr;
} turn_ref;

static double bw_value(const fused_params *P, double th) {
  if (th >= 0.0) return P->q * tanh(P->k * th);
  switch (P->neg) {
  case 0:
    return P->A * th;
  case 1:
    return P->r * tan(P->mneg * th);
  default:
    return P->r * tanh(P->mneg * th);
  }
}

static double bw_phase(const fused_params *P, double p) {
  if (p >= 0.0) return atanh(p / P->q) / P->k;
  switch (P->neg) {
  case 0:
    return p / P->A;
  case 1:
    return atan(p / P->r) / P->mneg;
  default:
    return atanh(p / P->r) / P->mneg;
  }
}

/* dp/dtheta = g(p) = A - gamma p |p| - beta p^2 */
static double bw_slope(const fused_params *P, double p) { return P->A - P->gamma * p * fabs(p) - P->beta * p * p; }

/* The 4-state right-hand side (x, v, y, u) along the stretch ref; z is returned for the jerk. */
static inline double hyst_rhs(const fused_params *P, const turn_ref *R, const double *y, double *f) {
  const double x = y[0], v = y[1], yy = y[2], u = y[3];
  const double z = R->s * bw_value(P, R->thr + R->s * (x - yy - R->wr));
  const double alpha = P->aa + P->ab * u, c0 = P->c0a + P->c0b * u, c1 = P->c1a + P->c1b * u;
  const double ydot = (alpha * z + c0 * v + P->k0 * (x - yy)) / (c0 + c1);
  const double F = P->count * (c1 * ydot + P->k1 * (x - P->x0));
  f[0] = v;
  f[1] = -(P->k2 * x + P->c2 * v + F) * P->inv_m;
  f[2] = ydot;
  f[3] = -P->eta * (u - P->volts);
  return z;
}

/* da/dt at state y along stretch ref (the peak deceleration is a root of it): differentiating
 * a = -(k2 x + c2 v + F)/m with F = count (c1 ydot + k1 (x - x0)), ydot = N/D,
 * N = alpha z + c0 v + k0 (x - y), D = c0 + c1, zdot = g(s z) wdot. */
static double hyst_jerk(const fused_params *P, const turn_ref *R, const double *y) {
  double f[4];
  const double z = hyst_rhs(P, R, y, f);
  const double v = y[1], u = y[3], a = f[1], ydot = f[2], udot = f[3];
  const double alpha = P->aa + P->ab * u, c0 = P->c0a + P->c0b * u, c1 = P->c1a + P->c1b * u;
  const double zdot = bw_slope(P, R->s * z) * (v - ydot);
  const double Nd = P->ab * udot * z + alpha * zdot + P->c0b * udot * v + c0 * a + P->k0 * (v - ydot);
  const double yddot = (Nd - ydot * (P->c0b + P->c1b) * udot) / (c0 + c1);
  const double Fd = P->count * (P->c1b * udot * ydot + c1 * yddot + P->k1 * v);
  return -(P->k2 * v + P->c2 * a + Fd) * P->inv_m;
}

/* ---- Dormand-Prince 5(4) with Hairer's dense output, fused with the model ---------------------- */
/* (the model is autonomous: the nodes c_i of the stages are not needed) */
static const double a21 = 1.0 / 5;
static const double a31 = 3.0 / 40, a32 = 9.0 / 40;
static const double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
static const double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
static const double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                    a65 = -5103.0 / 18656;
static const double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192, a75 = -2187.0 / 6784, a76 = 11.0 / 84;
static const double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                    e6 = 22.0 / 525, e7 = -1.0 / 40;
static const double dn1 = -12715105075.0 / 11282082432, dn3 = 87487479700.0 / 32700410799,
                    dn4 = -10690763975.0 / 1880347072, dn5 = 701980252875.0 / 199316789632,
                    dn6 = -1453857185.0 / 822651844, dn7 = 69997945.0 / 29380423;

/* The step is written out in each place that takes one (the integration, and the peaks taken
 * again from a step), as a hand-fused solver would: with two callers a compiler may keep it a
 * call, which cost the integration 29 % (47 against 36.5 us per crash). */
#if defined(__GNUC__)
#define FUSED_INLINE static inline __attribute__((always_inline))
#else
#define FUSED_INLINE static inline
#endif

/* One accepted step as the peak and event searches see it: [t0, t1] (t1 before the step's own end
 * when a reversal cut it), its length h for theta, the dense coefficients and the stretch. */
typedef struct saved_step {
  double t0, t1, h;
  double r[5][4];
  turn_ref ref;
} saved_step;

static void dense_at(const saved_step *S, double t, double *y) {
  const double th = (t - S->t0) / S->h, th1 = 1.0 - th;
  int i;
  for (i = 0; i < 4; i++)
    y[i] = S->r[0][i] + th * (S->r[1][i] + th1 * (S->r[2][i] + th * (S->r[3][i] + th1 * S->r[4][i])));
}

/* The two watched peaks: 0 = x (derivative v), 1 = |a| (derivative sign(a) * jerk). */
typedef struct fused_run {
  const fused_params *P;
  saved_step st[2];
  int cur, nsaved;
  double best[2], best_t[2];
  int pending[2];
  int64_t steps, rejected, rhs, reversals; /* rhs: the steps' own calls, not the searches' */
  double h_cap; /* after a reversal: the next step's limit (0: none) */
} fused_run;

static const saved_step *step_covering(const fused_run *F, double t) {
  const saved_step *c = &F->st[F->cur];
  if (F->nsaved > 1 && t < c->t0) return &F->st[1 - F->cur];
  return c;
}

static double peak_value(fused_run *F, int k, double t) {
  const saved_step *S = step_covering(F, t);
  double y[4], f[4];
  if (k == 0) {
    dense_at(S, t, y);
    return y[0];
  }
  dense_at(S, t, y);
  (void)hyst_rhs(F->P, &S->ref, y, f);
  return fabs(f[1]);
}

static double peak_slope(fused_run *F, int k, double t) {
  const saved_step *S = step_covering(F, t);
  double y[4], f[4];
  dense_at(S, t, y);
  if (k == 0) return y[1];
  (void)hyst_rhs(F->P, &S->ref, y, f);
  return (f[1] < 0.0 ? -1.0 : 1.0) * hyst_jerk(F->P, &S->ref, y);
}

/* A stage evaluation as a library makes one: the right-hand side reached through a function
 * pointer, opaque to the stages around it (dp_attempt's `call`; NULL: hyst_rhs written into the
 * stages, as a hand-fused solver has it). */
typedef void (*stage_fn)(const fused_params *P, const turn_ref *R, const double *y, double *f);
FUSED_INLINE double dp_attempt(const fused_params *P, const turn_ref *R, double h, const double *y, double k[7][4],
                               double *y1, double rtol, double atol, stage_fn call);

/* The value of peak k at t inside a saved step from that step taken again from its start to t, as
 * mrcrash takes a located maximum's value (the dense output is of order 4, the step of order 5):
 * six calls (the start's derivative and five stages) counted with the steps', and the end's
 * derivative for |a| as mrcrash evaluates the quantity there. dense: the value on the dense output,
 * kept at the step's ends. */
static double peak_polished(fused_run *F, int k, double t, double dense) {
  const saved_step *S = step_covering(F, t);
  double kk[7][4], y1[4];
  if (!(t > S->t0 && t < S->t0 + S->h)) return dense;
  (void)hyst_rhs(F->P, &S->ref, S->r[0], kk[0]);
  (void)dp_attempt(F->P, &S->ref, t - S->t0, S->r[0], kk, y1, 1.0, 1.0, NULL);
  F->rhs += 6;
  return k == 0 ? y1[0] : fabs(kk[6][1]);
}

/* Illinois on a slope that goes from > 0 at lo to <= 0 at hi. */
static double slope_root(fused_run *F, int k, double lo, double glo, double hi, double ghi) {
  const double tol = 1e-12 * (hi - lo) + 4.0 * DBL_EPSILON * fabs(hi);
  int side = 0, it;
  for (it = 0; it < 100 && hi - lo > tol; it++) {
    const double t = hi - ghi * (hi - lo) / (ghi - glo);
    const double tt = (t > lo && t < hi) ? t : 0.5 * (lo + hi);
    const double g = peak_slope(F, k, tt);
    if (g > 0.0) {
      lo = tt;
      glo = g;
      if (side == -1) ghi *= 0.5;
      side = -1;
    } else {
      hi = tt;
      ghi = g;
      if (side == 1) glo *= 0.5;
      side = 1;
    }
  }
  return 0.5 * (lo + hi);
}

/* The maximum of peak k over the saved steps around its running maximum: every place where its
 * slope turns from rising to falling, found on a few points per step and refined by Illinois. */
#define SETTLE_POINTS 4
static void settle(fused_run *F, int k) {
  const double lo = F->nsaved > 1 ? F->st[1 - F->cur].t0 : F->st[F->cur].t0;
  const double hi = F->st[F->cur].t1;
  const int pieces = (F->nsaved > 1 ? 2 : 1) * SETTLE_POINTS;
  double ta = lo, ga = peak_slope(F, k, lo);
  int j;
  for (j = 1; j <= pieces; j++) {
    const double tb = j == pieces ? hi : lo + (hi - lo) * (double)j / pieces;
    const double gb = peak_slope(F, k, tb);
    if (ga > 0.0 && gb <= 0.0) {
      const double t = slope_root(F, k, ta, ga, tb, gb);
      double v = peak_value(F, k, t);
      if (v > F->best[k]) v = peak_polished(F, k, t, v);
      if (v > F->best[k]) {
        F->best[k] = v;
        F->best_t[k] = t;
      }
    }
    ta = tb;
    ga = gb;
  }
  F->pending[k] = 0;
}

/* Peaks after the accepted step st[cur]: step-end values against the running maxima, a maximum
 * that stops rising refined over the two steps around it (as mrcrash's runs do). */
static void watch_peaks(fused_run *F, double x1, double a1) {
  const double g[2] = {x1, fabs(a1)};
  const double t1 = F->st[F->cur].t1;
  int k;
  for (k = 0; k < 2; k++) {
    if (g[k] > F->best[k]) {
      F->best[k] = g[k];
      F->best_t[k] = t1;
      F->pending[k] = 1;
    } else if (F->pending[k]) {
      settle(F, k);
    }
  }
}

/* The RMS error norm of Hairer over the four states. */
static double err_norm(const double *e, const double *y0, const double *y1, double rtol, double atol) {
  double s = 0.0;
  int i;
  for (i = 0; i < 4; i++) {
    const double sc = atol + rtol * fmax(fabs(y0[i]), fabs(y1[i]));
    const double q = e[i] / sc;
    s += q * q;
  }
  return sqrt(0.25 * s);
}

/* Reversal of the stretch inside the step just taken (slot cur, end state y1 with wdot's sign
 * changed): the first instant of the new direction by Illinois on g = s wdot of the dense state,
 * the step cut there, y1 the state there; the reference turns. */
static double reversal(fused_run *F, double *y1) {
  saved_step *S = &F->st[F->cur];
  const fused_params *P = F->P;
  double lo = S->t0, hi = S->t1, y[4], f[4], glo, ghi;
  const double tol = 1e-14 * fmax(fabs(hi), hi - lo);
  int side = 0, it;
  dense_at(S, lo, y);
  (void)hyst_rhs(P, &S->ref, y, f);
  glo = S->ref.s * (y[1] - f[2]);
  (void)hyst_rhs(P, &S->ref, y1, f);
  ghi = S->ref.s * (y1[1] - f[2]);
  for (it = 0; it < 200 && hi - lo > tol; it++) {
    double t = glo > 0.0 ? hi - ghi * (hi - lo) / (ghi - glo) : 0.5 * (lo + hi), g;
    if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
    dense_at(S, t, y);
    (void)hyst_rhs(P, &S->ref, y, f);
    g = S->ref.s * (y[1] - f[2]);
    if (g > 0.0) {
      lo = t;
      glo = g;
      if (side == -1) ghi *= 0.5;
      side = -1;
    } else {
      hi = t;
      ghi = g;
      if (side == 1) glo *= 0.5;
      side = 1;
    }
  }
  S->t1 = hi;
  dense_at(S, hi, y1);
  return hi;
}

static void turn(fused_run *F, const double *y1) {
  const fused_params *P = F->P;
  turn_ref *R = &F->st[F->cur].ref;
  turn_ref n;
  const double w = y1[0] - y1[2];
  const double z = R->s * bw_value(P, R->thr + R->s * (w - R->wr));
  n.s = -R->s;
  n.wr = w;
  n.thr = bw_phase(P, n.s * z);
  F->st[1 - F->cur].ref = n; /* the next step's slot */
  F->reversals++;
  {
    /* the first step on the new branch within 0.4 of Dormand-Prince's stability bound 3.3066 for
     * the decay of y there, |d ydot/dy| = |alpha dz/dw + k0| / (c0 + c1), as mrcrash limits it */
    const double u = y1[3], alpha = P->aa + P->ab * u, c0 = P->c0a + P->c0b * u, c1 = P->c1a + P->c1b * u;
    const double kw = fabs(alpha * bw_slope(P, n.s * z) + P->k0) / (c0 + c1);
    F->h_cap = kw > 0.0 ? 0.4 * 3.3066 / kw : 0.0;
  }
}

/* Hairer's starting step (Solving ODEs I, Sec. II.4), as mrcrash's RK45 starts. */
static double start_step(const fused_params *P, const turn_ref *R, const double *y0, const double *f0, double rtol,
                         double atol, int64_t *rhs) {
  double d0 = 0.0, d1 = 0.0, d2 = 0.0, h0, h1, y1[4], f1[4];
  int i;
  for (i = 0; i < 4; i++) {
    const double sc = atol + rtol * fabs(y0[i]);
    d0 += (y0[i] / sc) * (y0[i] / sc);
    d1 += (f0[i] / sc) * (f0[i] / sc);
  }
  d0 = sqrt(0.25 * d0);
  d1 = sqrt(0.25 * d1);
  h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  for (i = 0; i < 4; i++) y1[i] = y0[i] + h0 * f0[i];
  (void)hyst_rhs(P, R, y1, f1);
  (*rhs)++;
  for (i = 0; i < 4; i++) {
    const double sc = atol + rtol * fabs(y0[i]);
    const double q = (f1[i] - f0[i]) / sc;
    d2 += q * q;
  }
  d2 = sqrt(0.25 * d2) / h0;
  h1 = fmax(d1, d2) <= 1e-15 ? fmax(1e-6, h0 * 1e-3) : pow(0.01 / fmax(d1, d2), 0.2);
  return fmin(100.0 * h0, h1);
}

#define PI_BETA 0.04
#define PI_ALPHA (0.2 - 0.75 * PI_BETA)

/* One attempted step of length h from (y, k[0] = f(y)) along the stretch R: the stages into k,
 * the solution into y1 (k[6] = f(y1)), and the error norm. Its six evaluations are hyst_rhs
 * inlined, or `call` when it is not NULL. */
#define DP_STAGE(ys, ks) (call != NULL ? call(P, R, ys, ks) : (void)hyst_rhs(P, R, ys, ks))
FUSED_INLINE double dp_attempt(const fused_params *P, const turn_ref *R, double h, const double *y, double k[7][4],
                               double *y1, double rtol, double atol, stage_fn call) {
  double yt[4], e[4];
  int i;
  for (i = 0; i < 4; i++) yt[i] = y[i] + h * a21 * k[0][i];
  DP_STAGE(yt, k[1]);
  for (i = 0; i < 4; i++) yt[i] = y[i] + h * (a31 * k[0][i] + a32 * k[1][i]);
  DP_STAGE(yt, k[2]);
  for (i = 0; i < 4; i++) yt[i] = y[i] + h * (a41 * k[0][i] + a42 * k[1][i] + a43 * k[2][i]);
  DP_STAGE(yt, k[3]);
  for (i = 0; i < 4; i++) yt[i] = y[i] + h * (a51 * k[0][i] + a52 * k[1][i] + a53 * k[2][i] + a54 * k[3][i]);
  DP_STAGE(yt, k[4]);
  for (i = 0; i < 4; i++)
    yt[i] = y[i] + h * (a61 * k[0][i] + a62 * k[1][i] + a63 * k[2][i] + a64 * k[3][i] + a65 * k[4][i]);
  DP_STAGE(yt, k[5]);
  for (i = 0; i < 4; i++)
    y1[i] = y[i] + h * (a71 * k[0][i] + a73 * k[2][i] + a74 * k[3][i] + a75 * k[4][i] + a76 * k[5][i]);
  DP_STAGE(y1, k[6]);
  for (i = 0; i < 4; i++)
    e[i] = h * (e1 * k[0][i] + e3 * k[2][i] + e4 * k[3][i] + e5 * k[4][i] + e6 * k[5][i] + e7 * k[6][i]);
  if (!isfinite(y1[0] + y1[1] + y1[2] + y1[3])) return NAN;
  return err_norm(e, y, y1, rtol, atol);
}
#undef DP_STAGE

/* An accepted step [t, tn] from y to y1 into slot S, with its dense coefficients. */
static void dp_save(saved_step *S, double t, double tn, double h, const double *y, const double *y1,
                    double k[7][4]) {
  int i;
  S->t0 = t;
  S->t1 = tn;
  S->h = h;
  for (i = 0; i < 4; i++) {
    const double dy = y1[i] - y[i], bs = h * k[0][i] - dy;
    S->r[0][i] = y[i];
    S->r[1][i] = dy;
    S->r[2][i] = bs;
    S->r[3][i] = dy - h * k[6][i] - bs;
    S->r[4][i] = h * (dn1 * k[0][i] + dn3 * k[2][i] + dn4 * k[3][i] + dn5 * k[4][i] + dn6 * k[5][i] + dn7 * k[6][i]);
  }
}

/* After the step just saved (slot cur, ending at tn in y1 with k[6] = f(y1)): a reversal inside it
 * cuts it, turns the stretch and evaluates the new first stage there (z is continuous, so the
 * integration goes on with the controller's step); then the peaks; then the next step's stretch.
 * y, k[0] and the returned time are where the next step starts. */
static double after_step(fused_run *F, double tn, const double *y1, double *y, double k[7][4]) {
  const fused_params *P = F->P;
  const turn_ref *R = &F->st[F->cur].ref;
  double t = tn;
  memcpy(y, y1, 4 * sizeof(double));
  if (R->s * (y1[1] - k[6][2]) < 0.0) {
    t = reversal(F, y);
    (void)hyst_rhs(P, R, y, k[6]);
    watch_peaks(F, y[0], k[6][1]);
    turn(F, y); /* after the peaks: the older step's reference may still be read by them */
    (void)hyst_rhs(P, &F->st[1 - F->cur].ref, y, k[0]);
    F->rhs++;
  } else {
    memcpy(k[0], k[6], sizeof k[0]);
    watch_peaks(F, y[0], k[6][1]);
    F->st[1 - F->cur].ref = *R;
  }
  return t;
}

/* The start: state, first stretch (from w = 0, z = 0, in the direction of wdot there), the peaks'
 * values at t = 0 and f(y0) into k0. */
static void fused_start(fused_run *F, const fused_params *P, double *y, double *k0) {
  turn_ref R;
  memset(F, 0, sizeof *F);
  F->P = P;
  y[0] = 0.0;
  y[1] = P->v0;
  y[2] = 0.0;
  y[3] = P->u0;
  R.s = 1.0;
  R.wr = 0.0;
  R.thr = 0.0;
  (void)hyst_rhs(P, &R, y, k0);
  if (y[1] - k0[2] < 0.0) R.s = -1.0;
  (void)hyst_rhs(P, &R, y, k0);
  F->rhs = 1;
  F->best[0] = y[0];
  F->best[1] = fabs(k0[1]);
  F->pending[0] = F->pending[1] = 1;
  F->cur = 1;
  F->st[0].ref = R; /* the slot the first step is written to */
}

/* One crash by the fused solver from t = 0 to t_end: Dormand-Prince with the PI controller of
 * mrcrash's RK45, the stages evaluated as dp_attempt's `call` says. Returns 0, or -1 if it cannot
 * finish. */
FUSED_INLINE int fused_crash_with(const fused_params *P, double rtol, double t_end, double *peak_x, double *peak_a,
                                  fused_run *F, stage_fn call) {
  const double atol = ATOL_RATIO * rtol;
  double t = 0.0, y[4], k[7][4], y1[4], h, err_prev = 1e-4;
  int reject = 0, j;
  fused_start(F, P, y, k[0]);
  h = start_step(P, &F->st[0].ref, y, k[0], rtol, atol, &F->rhs);
  while (t < t_end) {
    saved_step *S = &F->st[1 - F->cur];
    const int last = t + 1.01 * h >= t_end;
    double err;
    if (last) h = t_end - t;
    err = dp_attempt(P, &S->ref, h, y, k, y1, rtol, atol, call);
    F->rhs += 6;
    F->steps++;
    if (F->steps > 100000000) return -1;
    if (err <= 1.0) {
      double fac = err > 0.0 ? 0.9 * pow(err, -PI_ALPHA) * pow(err_prev, PI_BETA) : 10.0;
      fac = fmin(10.0, fmax(0.2, fac));
      if (reject) fac = fmin(1.0, fac);
      err_prev = fmax(err, 1e-4);
      reject = 0;
      dp_save(S, t, last ? t_end : t + h, h, y, y1, k); /* the last step lands exactly */
      F->cur = 1 - F->cur;
      if (F->nsaved < 2) F->nsaved++;
      t = after_step(F, S->t1, y1, y, k);
      h *= fac;
      if (F->h_cap > 0.0) {
        if (h > F->h_cap) h = F->h_cap;
        F->h_cap = 0.0;
      }
    } else {
      /* rejected, or not finite (no error information: the full shrink) */
      if (h < 1e-14 * fmax(1.0, t)) return -1;
      h *= err == err ? fmax(0.2, 0.9 * pow(err, -PI_ALPHA)) : 0.2;
      reject = 1;
      F->rejected++;
    }
  }
  for (j = 0; j < 2; j++)
    if (F->pending[j] && F->nsaved > 0) settle(F, j);
  *peak_x = F->best[0];
  *peak_a = F->best[1];
  return 0;
}

/* The fused solver as written by hand, and the same solver with its stage evaluations behind a
 * call (hyst_rhs_called through a pointer the compiler cannot see through): the difference is
 * what inlining the model into the stages is worth, which a library calling a right-hand side
 * does not have. */
static int fused_crash(const fused_params *P, double rtol, double t_end, double *peak_x, double *peak_a,
                       fused_run *F) {
  return fused_crash_with(P, rtol, t_end, peak_x, peak_a, F, NULL);
}

static void hyst_rhs_called(const fused_params *P, const turn_ref *R, const double *y, double *f) {
  (void)hyst_rhs(P, R, y, f);
}
static stage_fn volatile g_stage_call = hyst_rhs_called;

static int fused_crash_called(const fused_params *P, double rtol, double t_end, double *peak_x, double *peak_a,
                              fused_run *F) {
  return fused_crash_with(P, rtol, t_end, peak_x, peak_a, F, g_stage_call);
}

/* ==== the network and its right-hand side against fused ones (the RHS section) =================== */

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

/* The floor solver's own right-hand side as an mrc_rhs_fn (4 states; the stretch of its state
 * layout: x, v, y, u with z from the first stretch's closed form). */
static const turn_ref g_rhs_ref = {1.0, 0.0, 0.0};
static int rhs_fused_hyst(double t, const double *y, double *dydt, void *user) {
  (void)t;
  (void)hyst_rhs((const fused_params *)user, &g_rhs_ref, y, dydt);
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
  double n = 0.0, a, b;
  memset(P, 0, sizeof *P);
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
  P->inv_m = 1.0 / mo->m;
  P->v0 = mo->speed;
  P->u0 = mo->u0;
  /* the closed form (needs A > 0 and gamma + beta > 0, as the defaults are) */
  a = P->gamma + P->beta;
  b = P->gamma - P->beta;
  if (!(P->A > 0.0 && a > 0.0)) return -1;
  P->q = sqrt(P->A / a);
  P->k = sqrt(P->A * a);
  P->neg = b == 0.0 ? 0 : (b > 0.0 ? 1 : 2);
  P->r = b != 0.0 ? sqrt(P->A / fabs(b)) : HUGE_VAL;
  P->mneg = sqrt(P->A * fabs(b));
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

#define N_STATES 512

/* The RHS section: the network RHS of the 1-DoF integrated and 2-DoF integrated-M1 models against
 * hand-fused ones in the network's layout, checked equal first; then the floor solver's own
 * 4-state RHS (its x, v, y, u taken from the same 1-DoF states). */
static int rhs_section(long calls, int rounds) {
  const int models[2] = {MRC_MODEL_1DOF_INTEGRATED, MRC_MODEL_2DOF_INTEGRATED_M1};
  const mrc_rhs_fn fused[2] = {rhs_fused_1dof, rhs_fused_2dof};
  double checksum = 0.0, t_hyst_best = HUGE_VAL;
  int which;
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
    double *Y, *Y4, *a, *b, *s, worst = 0.0, t_net, t_direct, t_fused;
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
    Y4 = (double *)malloc(N_STATES * 4 * sizeof(double));
    a = (double *)malloc(3 * n * sizeof(double));
    if (Y == NULL || Y4 == NULL || a == NULL) return 1;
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
      /* x, v, y, u of the 1-DoF states, w = x - y kept inside the first stretch's reach */
      if (dof == 1) {
        double *y4 = Y4 + 4 * k;
        y4[0] = y[0];
        y4[1] = y[1];
        y4[2] = y[0] - y[2] * 1e-3;
        y4[3] = y[4];
      }
    }

    /* The three (four) are timed in interleaved rounds, so that a disturbance of the (shared)
     * machine hits all of them alike; each keeps its fastest round. */
    t_net = t_direct = t_fused = HUGE_VAL;
    for (r = 0; r < rounds; r++) {
      t_net = fmin(t_net, one_round(mrc_net_rhs_callback, net, Y, N_STATES, n, a, calls, &checksum));
      t_direct = fmin(t_direct, one_round_direct(net, Y, N_STATES, n, a, calls, &checksum));
      t_fused = fmin(t_fused, one_round(fused[which], &P, Y, N_STATES, n, b, calls, &checksum));
      if (dof == 1) t_hyst_best = fmin(t_hyst_best, one_round(rhs_fused_hyst, &P, Y4, N_STATES, 4, b, calls, &checksum));
    }
    t_net *= 1e9 / (double)calls;
    t_direct *= 1e9 / (double)calls;
    t_fused *= 1e9 / (double)calls;
    printf("%-20s %6zu %12.1e %14.1f %12.1f %10.1f %15.2fx\n", mrc_model_name(models[which]), n, worst, t_net,
           t_direct, t_fused, t_net / t_fused);
    free(Y);
    free(Y4);
    free(a);
    mrc_net_free(net);
  }
  printf("%-20s %6d %12s %14s %12s %10.1f %16s\n", "1dof_hyst_fused", 4, "-", "-", "-", t_hyst_best * 1e9 / (double)calls,
         "-");
  printf("(1dof_hyst_fused: the floor solver's own RHS, x v y u with z in closed form; target: network <= 2x fused;"
         " checksum %.3g)\n",
         checksum);
  return 0;
}

/* ==== the crash section ============================================================================ */

typedef struct outcome {
  int ok;
  double peak_x, peak_a;
  int64_t steps, rhs, reversals;
  double seconds;
} outcome;

static double g_t_end = 1.0;
static int g_formulation = -1; /* -1: the method row's */

/* --api batch: rows of one mrc_batch_run call (the same crash each, no input columns); the time of
 * the call divided by the rows is a row's cost, the batch created outside the timed region. */
#define BATCH_ROWS 8
static int g_batch = 0;

static void sim_options(const mrc_method_row *M, double rtol, double h, mrc_sim_options *so) {
  mrc_sim_options_init(so, sizeof *so);
  so->ode.method = M->method;
  so->formulation = g_formulation >= 0 ? g_formulation : M->formulation;
  so->ode.rtol = rtol > 0.0 ? rtol : 1e-6;
  so->ode.atol = ATOL_RATIO * so->ode.rtol;
  so->ode.h = h;
  so->t_end = g_t_end;
  so->sample_dt = 0.0; /* peaks only, as a design sweep runs */
  so->peaks = ((int64_t)1 << MRC_PEAK_NODE_MAX_X) | ((int64_t)1 << MRC_PEAK_NODE_MAX_ABS_A);
}

static int run_batch(mrc_net *net, int occ, const mrc_sim_options *so, outcome *o) {
  mrc_batch *b = NULL;
  double out[BATCH_ROWS * 4], t0, t1;
  int status[BATCH_ROWS], rc;
  size_t failed = 0;
  rc = mrc_batch_create(net, so, &b);
  if (rc == MRC_OK) rc = mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK, occ, MRC_PEAK_NODE_MAX_X, NULL);
  if (rc == MRC_OK) rc = mrc_batch_add_output(b, MRC_BATCH_OUT_PEAK, occ, MRC_PEAK_NODE_MAX_ABS_A, NULL);
  if (rc == MRC_OK) rc = mrc_batch_add_output(b, MRC_BATCH_OUT_STAT, 0, MRC_STAT_ACCEPTED, NULL);
  if (rc == MRC_OK) rc = mrc_batch_add_output(b, MRC_BATCH_OUT_STAT, 0, MRC_STAT_RHS_CALLS, NULL);
  if (rc == MRC_OK) {
    t0 = cpu_now();
    rc = mrc_batch_run(b, BATCH_ROWS, NULL, 0, out, 4, status, &failed);
    t1 = cpu_now();
    if (rc == MRC_OK && failed > 0) rc = status[0] != MRC_OK ? status[0] : MRC_ERR_CALLBACK;
    o->seconds = (t1 - t0) / BATCH_ROWS;
    o->peak_x = out[0];
    o->peak_a = out[1];
    o->steps = (int64_t)out[2];
    o->rhs = (int64_t)out[3];
  }
  mrc_batch_free(b);
  return rc;
}

static int run_mrcrash(mrc_net *net, int occ, const mrc_method_row *M, double rtol, double h, outcome *o) {
  mrc_sim_options so;
  mrc_result *r = NULL;
  double t0, t1;
  int rc;
  memset(o, 0, sizeof *o);
  sim_options(M, rtol, h, &so);
  if (g_batch) {
    rc = run_batch(net, occ, &so, o);
    if (rc != MRC_OK) return rc;
  } else {
    t0 = run_clock();
    rc = mrc_sim_run(net, &so, &r);
    t1 = run_clock();
    if (rc != MRC_OK) return rc;
    o->seconds = t1 - t0;
    mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, occ, &o->peak_x, NULL);
    mrc_result_peak(r, MRC_PEAK_NODE_MAX_ABS_A, occ, &o->peak_a, NULL);
    mrc_result_stat(r, MRC_STAT_ACCEPTED, &o->steps);
    mrc_result_stat(r, MRC_STAT_RHS_CALLS, &o->rhs);
    mrc_result_free(r);
  }
  o->ok = isfinite(o->peak_x) && isfinite(o->peak_a);
  return o->ok ? MRC_OK : MRC_ERR_NONFINITE;
}

/* called: the fused solver with its stage evaluations behind a call (fused_crash_called). */
static int run_fused(const fused_params *P, double rtol, int called, outcome *o) {
  fused_run F;
  double t0, t1;
  int rc;
  memset(o, 0, sizeof *o);
  t0 = run_clock();
  rc = called ? fused_crash_called(P, rtol, g_t_end, &o->peak_x, &o->peak_a, &F)
              : fused_crash(P, rtol, g_t_end, &o->peak_x, &o->peak_a, &F);
  t1 = run_clock();
  if (rc != 0) return -1;
  o->seconds = t1 - t0;
  o->steps = F.steps - F.rejected;
  o->rhs = F.rhs;
  o->reversals = F.reversals;
  o->ok = isfinite(o->peak_x) && isfinite(o->peak_a);
  return o->ok ? 0 : -1;
}

typedef struct crash {
  double kmh;
  mrc_net *net;
  int occ;
  fused_params P;
  double ref_x, ref_a;
  double rk4_h;
} crash;

static double rel_err(double v, double ref) { return fabs(v - ref) / fabs(ref); }
static double worst_err(const outcome *o, const crash *c) {
  if (!o->ok) return HUGE_VAL;
  return fmax(rel_err(o->peak_x, c->ref_x), rel_err(o->peak_a, c->ref_a));
}

/* Each point: the solvers asked for (om: mrcrash, of: the fused solver, oc: the fused solver with
 * its stages called; NULL: not run) run alternately, at least min_rep times each and more while
 * they stay under REP_BUDGET seconds together (up to MAX_REP); each keeps its fastest run. */
#define MAX_REP 200
#define REP_BUDGET 0.08
static int g_min_rep = 3;

/* Keeps run x in *dst if it is the first or the fastest so far; a failed run clears *dst and
 * ends that solver's runs (*dst = NULL). */
static void keep_fastest(outcome **dst, int ok, const outcome *x, int rep, double *spent) {
  if (*dst == NULL) return;
  if (!ok) {
    memset(*dst, 0, sizeof **dst);
    *dst = NULL;
    return;
  }
  if (rep == 0 || x->seconds < (*dst)->seconds) **dst = *x;
  *spent += x->seconds;
}

static void measure(const crash *c, const mrc_method_row *M, double rtol_m, double h_m, double rtol_f, outcome *om,
                    outcome *of, outcome *oc) {
  double spent = 0.0;
  int rep;
  for (rep = 0; rep < MAX_REP && (rep < g_min_rep || spent < REP_BUDGET); rep++) {
    outcome a, b, d;
    const int ra = om != NULL ? run_mrcrash(c->net, c->occ, M, rtol_m, h_m, &a) : -1;
    const int rb = of != NULL ? run_fused(&c->P, rtol_f, 0, &b) : -1;
    const int rd = oc != NULL ? run_fused(&c->P, rtol_f, 1, &d) : -1;
    keep_fastest(&om, ra == MRC_OK, &a, rep, &spent);
    keep_fastest(&of, rb == 0, &b, rep, &spent);
    keep_fastest(&oc, rd == 0, &d, rep, &spent);
    if (om == NULL && of == NULL && oc == NULL) break;
  }
}

/* RK4's largest step with both peaks within TARGET_ERR, by doubling or halving from 1 us and
 * bisection on log h to 1 % (as bench_solvers finds it). */
static int rk4_ok(const crash *c, const mrc_method_row *M, double h) {
  outcome o;
  return run_mrcrash(c->net, c->occ, M, 0.0, h, &o) == MRC_OK && worst_err(&o, c) <= TARGET_ERR;
}

static double rk4_step(const crash *c, const mrc_method_row *M) {
  double lo, hi, h = 1e-6;
  if (rk4_ok(c, M, h)) {
    lo = h;
    for (;;) {
      hi = 2.0 * lo;
      if (hi > g_t_end) return g_t_end;
      if (!rk4_ok(c, M, hi)) break;
      lo = hi;
    }
  } else {
    hi = h;
    for (;;) {
      lo = 0.5 * hi;
      if (lo < 1e-9) return 0.0;
      if (rk4_ok(c, M, lo)) break;
      hi = lo;
    }
  }
  while (hi / lo > 1.01) {
    const double mid = sqrt(lo * hi);
    if (rk4_ok(c, M, mid))
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

static int set_up(crash *cr) {
  static const mrc_method_row ref_hyst = {"ref", MRC_METHOD_RK45_HYST, MRC_FORMULATION_HYSTERESIS, 0};
  static const mrc_method_row ref_plain = {"ref", MRC_METHOD_RK45, MRC_FORMULATION_PLAIN, 0};
  double dev_f = 0.0, dev_p = 0.0;
  int i;
  const int keep = g_formulation, keep_batch = g_batch;
  for (i = 0; i < N_SPEEDS; i++) {
    crash *c = &cr[i];
    mrc_model_options mo;
    outcome ref, chk, fz;
    int rc;
    c->kmh = speeds_kmh[i];
    mrc_model_options_init(&mo, sizeof mo);
    mo.speed = c->kmh / 3.6;
    rc = mrc_model_build(MRC_MODEL_1DOF_INTEGRATED, &mo, NULL, &c->net);
    if (rc == MRC_OK) rc = mrc_model_role_id(MRC_MODEL_1DOF_INTEGRATED, MRC_ROLE_OCCUPANT, &c->occ);
    if (rc != MRC_OK || params_from(&mo, &c->P) != 0 || !layout_matches(c->net, 1)) {
      fprintf(stderr, "1-DoF integrated at %g km/h: could not set up\n", c->kmh);
      return -1;
    }
    g_formulation = -1; /* the references run as their rows say, through mrc_sim_run */
    g_batch = 0;
    rc = run_mrcrash(c->net, c->occ, &ref_hyst, REF_RTOL, 0.0, &ref);
    if (rc == MRC_OK) rc = run_mrcrash(c->net, c->occ, &ref_plain, REF_RTOL, 0.0, &chk);
    g_formulation = keep;
    g_batch = keep_batch;
    if (rc != MRC_OK) {
      fprintf(stderr, "reference at %g km/h: %s\n", c->kmh, mrc_net_errmsg(c->net));
      return -1;
    }
    c->ref_x = ref.peak_x;
    c->ref_a = ref.peak_a;
    if (run_fused(&c->P, REF_RTOL, 0, &fz) != 0) {
      fprintf(stderr, "the fused solver fails at %g km/h, rtol %g\n", c->kmh, REF_RTOL);
      return -1;
    }
    dev_p = fmax(dev_p, worst_err(&chk, c));
    dev_f = fmax(dev_f, worst_err(&fz, c));
  }
  printf("reference: mrcrash RK45_HYST at rtol %.0e (atol %.0e); at the same rtol plain RK45 agrees within %.1e and\n"
         "the fused solver within %.1e on both peaks at every speed\n",
         REF_RTOL, ATOL_RATIO * REF_RTOL, dev_p, dev_f);
  if (!(dev_f <= FUSED_CHECK)) {
    fprintf(stderr, "the fused solver disagrees with mrcrash's tight run by %.2e (> %.0e): not the same model\n", dev_f,
            FUSED_CHECK);
    return -1;
  }
  return 0;
}

typedef outcome sweep[N_TOLS][N_SPEEDS];

/* The sweep table (worst error over the four speeds, mean steps and time per crash) and each
 * solver's cheapest qualifying tolerance index (-1: none) with the time of the four crashes there. */
static void print_sweep(const mrc_method_row *M, const crash *cr, const sweep om, const sweep of, int *best_m,
                        double *sum_m, int *best_f, double *sum_f) {
  int i, j;
  *best_m = *best_f = -1;
  *sum_m = *sum_f = HUGE_VAL;
  printf("%-8s %-10s %10s %12s   %-10s %10s %10s %12s\n", "rtol", "mrc_err", "mrc_steps", "mrc_us", "fused_err",
         "fused_st", "reversals", "fused_us");
  for (j = 0; j < N_TOLS; j++) {
    const int m_here = !M->fixed_step || j == 0; /* a fixed step is one point per speed */
    double em = 0.0, ef = 0.0, um = 0.0, uf = 0.0, sm = 0.0, sf = 0.0, rv = 0.0;
    for (i = 0; i < N_SPEEDS; i++) {
      em = fmax(em, worst_err(&om[j][i], &cr[i]));
      ef = fmax(ef, worst_err(&of[j][i], &cr[i]));
      um += om[j][i].seconds;
      uf += of[j][i].seconds;
      sm += (double)om[j][i].steps;
      sf += (double)of[j][i].steps;
      rv += (double)of[j][i].reversals;
    }
    if (M->fixed_step && j == 0)
      printf("%-8s", "h_max");
    else
      printf("%-8.0e", tolerances[j]);
    if (m_here)
      printf(" %-10.2e %10.0f %12.1f", em, sm / N_SPEEDS, um * 1e6 / N_SPEEDS);
    else
      printf(" %-10s %10s %12s", "-", "-", "-");
    printf("   %-10.2e %10.0f %10.1f %12.1f\n", ef, sf / N_SPEEDS, rv / N_SPEEDS, uf * 1e6 / N_SPEEDS);
    if (m_here && em <= TARGET_ERR && um < *sum_m) {
      *sum_m = um;
      *best_m = j;
    }
    if (ef <= TARGET_ERR && uf < *sum_f) {
      *sum_f = uf;
      *best_f = j;
    }
  }
}

/* Per speed, both solvers at their chosen tolerances, and the ratio. */
static void print_choice(const mrc_method_row *M, const crash *cr, const outcome *om, const outcome *of,
                         double rtol_m, double rtol_f, double sum_m, double sum_f) {
  int i;
  printf("\nAt <= %.0e on both peaks at every speed, each at its cheapest qualifying tolerance:\n", TARGET_ERR);
  if (M->fixed_step)
    printf("  mrcrash %s at its largest such step per speed; fused DOPRI5 at rtol %.0e\n\n", M->name, rtol_f);
  else
    printf("  mrcrash %s at rtol %.0e; fused DOPRI5 at rtol %.0e\n\n", M->name, rtol_m, rtol_f);
  printf("%-9s %-9s %9s %9s %10s   %-9s %9s %9s %9s %10s %8s\n", "speed_kmh", "mrc_err", "mrc_steps", "mrc_rhs",
         "mrc_us", "fused_err", "fused_st", "fused_rhs", "reversals", "fused_us", "ratio");
  for (i = 0; i < N_SPEEDS; i++) {
    const outcome *a = &om[i], *b = &of[i];
    printf("%-9.0f %-9.2e %9lld %9lld %10.1f   %-9.2e %9lld %9lld %9lld %10.1f %7.2fx\n", cr[i].kmh,
           worst_err(a, &cr[i]), (long long)a->steps, (long long)a->rhs, a->seconds * 1e6, worst_err(b, &cr[i]),
           (long long)b->steps, (long long)b->rhs, (long long)b->reversals, b->seconds * 1e6, a->seconds / b->seconds);
  }
  printf("%-9s %-9s %9s %9s %10.1f   %-9s %9s %9s %9s %10.1f %7.2fx\n", "mean", "", "", "", sum_m * 1e6 / N_SPEEDS, "",
         "", "", "", sum_f * 1e6 / N_SPEEDS, sum_m / sum_f);
  printf("(targets: mrcrash within 1.5x of the fused DOPRI5 at every speed; with stiffness switching, faster than it)\n");
}

/* The three at the chosen tolerances once more, interleaved: mrcrash, the fused solver, and the
 * fused solver with its stage evaluations called (run_fused's `called`). The called solver does
 * the same arithmetic, so it takes the same steps to the same peaks (checked); what it adds to the
 * fused solver's time is what calling a right-hand side costs an integrator, any integrator that
 * calls one, and the rest of mrcrash's ratio is its own. */
static int called_section(const mrc_method_row *M, const crash *cr, double rtol_m, double rtol_f) {
  outcome om[N_SPEEDS], of[N_SPEEDS], oc[N_SPEEDS];
  double sm = 0.0, sf = 0.0, sc = 0.0, dev = 0.0;
  int i;
  for (i = 0; i < N_SPEEDS; i++) {
    const double h = M->fixed_step ? cr[i].rk4_h : 0.0;
    measure(&cr[i], M, rtol_m, h, rtol_f, &om[i], &of[i], &oc[i]);
    if (!om[i].ok || !of[i].ok || !oc[i].ok || oc[i].steps != of[i].steps) {
      fprintf(stderr, "at %g km/h: a run failed, or the called solver took %lld steps against %lld\n", cr[i].kmh,
              (long long)oc[i].steps, (long long)of[i].steps);
      return 1;
    }
    dev = fmax(dev, fmax(rel_err(oc[i].peak_x, of[i].peak_x), rel_err(oc[i].peak_a, of[i].peak_a)));
    sm += om[i].seconds;
    sf += of[i].seconds;
    sc += oc[i].seconds;
  }
  if (!(dev <= CALLED_CHECK)) {
    fprintf(stderr, "the called solver's peaks differ from the fused solver's by %.2e (> %.0e)\n", dev, CALLED_CHECK);
    return 1;
  }
  printf("\nThe same, with the fused solver's six stage evaluations a step behind a call through a function\n"
         "pointer (called_us), as an integrator calls a right-hand side: the same steps, peaks within %.1e of\n"
         "the fused solver's; the three timed again, interleaved\n\n",
         dev);
  printf("%-9s %10s %10s %10s %13s %11s %10s\n", "speed_kmh", "mrc_us", "fused_us", "called_us", "called/fused",
         "mrc/called", "mrc/fused");
  for (i = 0; i < N_SPEEDS; i++)
    printf("%-9.0f %10.1f %10.1f %10.1f %12.2fx %10.2fx %9.2fx\n", cr[i].kmh, om[i].seconds * 1e6,
           of[i].seconds * 1e6, oc[i].seconds * 1e6, oc[i].seconds / of[i].seconds, om[i].seconds / oc[i].seconds,
           om[i].seconds / of[i].seconds);
  printf("%-9s %10.1f %10.1f %10.1f %12.2fx %10.2fx %9.2fx\n", "mean", sm * 1e6 / N_SPEEDS, sf * 1e6 / N_SPEEDS,
         sc * 1e6 / N_SPEEDS, sc / sf, sm / sc, sm / sf);
  return 0;
}

static int crash_section(const mrc_method_row *M) {
  static sweep om, of;
  crash cr[N_SPEEDS];
  int i, j, best_m, best_f, rc = 0;
  double sum_m, sum_f;
  const int form = g_formulation >= 0 ? g_formulation : M->formulation;
  memset(cr, 0, sizeof cr);
  printf("\ncrash cost: 1-DoF integrated model at 35/45/65/85 km/h, 2.25 V, u(0) = 0, t_end %.2f s\n", g_t_end);
  if (set_up(cr) != 0) return 1;
  printf("mrcrash: method %s, formulation %s, %s\n", M->name, form == MRC_FORMULATION_HYSTERESIS ? "hysteresis" : "plain",
         g_batch ? "a row of an mrc_batch_run of 8 rows per crash (peaks only)"
                 : "one mrc_sim_run per crash (peaks only, result included)");
  printf("fused:   hand-fused DOPRI5, state x v y u, z in closed form, reversals and peaks on the dense output\n");
  printf("time per crash: fastest of at least %d interleaved runs of each (monotonic clock)\n\n", g_min_rep);

  if (M->fixed_step)
    for (i = 0; i < N_SPEEDS; i++) cr[i].rk4_h = rk4_step(&cr[i], M);
  for (j = 0; j < N_TOLS; j++)
    for (i = 0; i < N_SPEEDS; i++) {
      const int m_here = !M->fixed_step || j == 0; /* a fixed step is one point per speed */
      measure(&cr[i], M, tolerances[j], M->fixed_step ? cr[i].rk4_h : 0.0, tolerances[j],
              m_here && (!M->fixed_step || cr[i].rk4_h > 0.0) ? &om[j][i] : NULL, &of[j][i], NULL);
    }
  print_sweep(M, cr, (const outcome(*)[N_SPEEDS])om, (const outcome(*)[N_SPEEDS])of, &best_m, &sum_m, &best_f, &sum_f);
  if (best_m < 0 || best_f < 0) {
    printf("\n%s does not reach %.0e on both peaks at every speed at any tolerance run\n",
           best_m < 0 ? "mrcrash" : "the fused solver", TARGET_ERR);
    rc = best_m < 0 ? 0 : 1;
  } else {
    print_choice(M, cr, om[best_m], of[best_f], tolerances[best_m], tolerances[best_f], sum_m, sum_f);
    rc = called_section(M, cr, tolerances[best_m], tolerances[best_f]);
  }
  for (i = 0; i < N_SPEEDS; i++) mrc_net_free(cr[i].net);
  return rc;
}

/* --clock: what one read of each clock adds to an interval timed on it (the least difference of
 * two reads in a row, over many pairs). */
static double read_cost(double (*clk)(void)) {
  double least = HUGE_VAL;
  int k;
  for (k = 0; k < 20000; k++) {
    const double a = clk(), b = clk();
    if (b - a < least) least = b - a;
  }
  return least;
}

static void clock_section(void) {
  printf("one read of the process CPU clock adds %.0f ns to an interval timed on it\n", 1e9 * read_cost(cpu_now));
  printf("one read of the monotonic clock adds   %.0f ns (a crash is timed on it)\n", 1e9 * read_cost(run_clock));
}

static int usage(const char *prog) {
  size_t k;
  fprintf(stderr,
          "usage: %s [--method NAME] [--formulation plain|hysteresis] [--api run|batch] [--t-end S]\n"
          "          [--repeat N] [--calls N] [--rounds R] [--no-rhs] [--no-crash] [--clock]\n"
          "  --method       mrcrash method of the crash section (default rk45_hyst):",
          prog);
  for (k = 0; k < N_MRC_METHODS; k++) fprintf(stderr, " %s", mrc_methods[k].name);
  fprintf(stderr, "\n"
                  "  --formulation  run formulation of the mrcrash method (default: the method's own)\n"
                  "  --api run|batch  time mrcrash per mrc_sim_run call (default) or per row of an 8-row mrc_batch_run\n"
                  "  --t-end S      horizon of the crashes, s (default 1.0)\n"
                  "  --repeat N     at least N timed runs of each solver per point (default 3)\n"
                  "  --calls N, --rounds R   RHS section: calls per round (default 2000000), rounds (default 15)\n"
                  "  --no-rhs, --no-crash    skip a section\n"
                  "  --clock        only print what one read of each clock costs\n");
  return 2;
}

int main(int argc, char **argv) {
  const mrc_method_row *M = NULL;
  long calls = 2000000;
  int rounds = 15, i, do_rhs = 1, do_crash = 1, rc = 0;
  size_t k;
  for (k = 0; k < N_MRC_METHODS; k++)
    if (strcmp(mrc_methods[k].name, "rk45_hyst") == 0) M = &mrc_methods[k];
  for (i = 1; i < argc; i++) {
    if (i + 1 < argc && strcmp(argv[i], "--method") == 0) {
      const char *name = argv[++i];
      M = NULL;
      for (k = 0; k < N_MRC_METHODS; k++)
        if (strcmp(mrc_methods[k].name, name) == 0) M = &mrc_methods[k];
      if (M == NULL) return usage(argv[0]);
    } else if (i + 1 < argc && strcmp(argv[i], "--formulation") == 0) {
      const char *f = argv[++i];
      if (strcmp(f, "plain") == 0)
        g_formulation = MRC_FORMULATION_PLAIN;
      else if (strcmp(f, "hysteresis") == 0)
        g_formulation = MRC_FORMULATION_HYSTERESIS;
      else
        return usage(argv[0]);
    } else if (i + 1 < argc && strcmp(argv[i], "--t-end") == 0) {
      g_t_end = atof(argv[++i]);
      if (!(g_t_end > 0.0 && g_t_end <= 100.0)) return usage(argv[0]);
    } else if (i + 1 < argc && strcmp(argv[i], "--repeat") == 0) {
      g_min_rep = atoi(argv[++i]);
      if (g_min_rep < 1) return usage(argv[0]);
    } else if (i + 1 < argc && strcmp(argv[i], "--calls") == 0) {
      calls = atol(argv[++i]);
    } else if (i + 1 < argc && strcmp(argv[i], "--rounds") == 0) {
      rounds = atoi(argv[++i]);
    } else if (i + 1 < argc && strcmp(argv[i], "--api") == 0) {
      const char *a = argv[++i];
      if (strcmp(a, "run") == 0)
        g_batch = 0;
      else if (strcmp(a, "batch") == 0)
        g_batch = 1;
      else
        return usage(argv[0]);
    } else if (strcmp(argv[i], "--no-rhs") == 0) {
      do_rhs = 0;
    } else if (strcmp(argv[i], "--no-crash") == 0) {
      do_crash = 0;
    } else if (strcmp(argv[i], "--clock") == 0) {
      clock_section();
      return 0;
    } else {
      return usage(argv[0]);
    }
  }
  if (calls < 1 || rounds < 1 || M == NULL) return usage(argv[0]);
  if (do_crash) rc = crash_section(M);
  if (rc == 0 && do_rhs) {
    if (do_crash) printf("\n");
    rc = rhs_section(calls, rounds);
  }
  return rc;
}
