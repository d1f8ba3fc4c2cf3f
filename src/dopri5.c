/* dopri5.c -- the stepper behind MRC_METHOD_RK45: Dormand and Prince's explicit Runge-Kutta pair
 * 5(4) with first-same-as-last stages (the seventh stage, the derivative at the new state, is the
 * next step's first), local extrapolation (the fifth-order solution is propagated, the embedded
 * fourth-order one only measures the error) and Hairer's fourth-order continuous extension. Six
 * right-hand side calls per attempt. Only the attempt lives here; acceptance, the step-size
 * controller and the failure statuses are the loop of ode.c. The method, its source and its
 * properties are described in docs/numerics.md. */
#include "ode_core_impl.h"
#include "ode_impl.h"

/* ---- Dormand-Prince 5(4) tableau (Dormand & Prince 1980; Hairer, Norsett & Wanner, Solving
 * ODEs I, Table II.5.2). The nodes c6 = c7 = 1, so stages 6 and 7 are at the end of the step. ---- */
static const double DP_C2 = 1.0 / 5.0, DP_C3 = 3.0 / 10.0, DP_C4 = 4.0 / 5.0, DP_C5 = 8.0 / 9.0;
static const double DP_A21 = 1.0 / 5.0;
static const double DP_A31 = 3.0 / 40.0, DP_A32 = 9.0 / 40.0;
static const double DP_A41 = 44.0 / 45.0, DP_A42 = -56.0 / 15.0, DP_A43 = 32.0 / 9.0;
static const double DP_A51 = 19372.0 / 6561.0, DP_A52 = -25360.0 / 2187.0, DP_A53 = 64448.0 / 6561.0,
                    DP_A54 = -212.0 / 729.0;
static const double DP_A61 = 9017.0 / 3168.0, DP_A62 = -355.0 / 33.0, DP_A63 = 46732.0 / 5247.0,
                    DP_A64 = 49.0 / 176.0, DP_A65 = -5103.0 / 18656.0;
/* Fifth-order weights (the propagated solution, local extrapolation); b2 = b7 = 0. */
static const double DP_B1 = 35.0 / 384.0, DP_B3 = 500.0 / 1113.0, DP_B4 = 125.0 / 192.0,
                    DP_B5 = -2187.0 / 6784.0, DP_B6 = 11.0 / 84.0;
/* Error weights b - bhat against the embedded fourth-order solution; e2 = 0. */
static const double DP_E1 = 71.0 / 57600.0, DP_E3 = -71.0 / 16695.0, DP_E4 = 71.0 / 1920.0,
                    DP_E5 = -17253.0 / 339200.0, DP_E6 = 22.0 / 525.0, DP_E7 = -1.0 / 40.0;
/* Hairer's continuous extension (the fifth coefficient vector of his dense output); d2 = 0. */
static const double DP_D1 = -12715105075.0 / 11282082432.0, DP_D3 = 87487479700.0 / 32700410799.0,
                    DP_D4 = -10690763975.0 / 1880347072.0, DP_D5 = 701980252875.0 / 199316789632.0,
                    DP_D6 = -1453857185.0 / 822651844.0, DP_D7 = 69997945.0 / 29380423.0;

static double dopri5_norm(const mrc_ode *ode, double h, uint64_t *bad);
static double dopri5_masked_norm(const mrc_ode *ode, double h, uint64_t *bad);

/* One attempt of size h from (t, y) to t_new into the scratch set; *errnorm is the RMS of the
 * scaled local error estimate when the outcome is OUT_OK. */
static int dopri5_attempt(mrc_ode *ode, double h, double t_new, double *errnorm) {
  const size_t n = ode->n;
  const double t = ode->t;
  const double *restrict y = ode->y;
  double *const *kw = ode->k[ode->cur ^ 1];
  const double *restrict k1 = kw[0];
  double *restrict k2 = kw[1], *restrict k3 = kw[2], *restrict k4 = kw[3], *restrict k5 = kw[4];
  double *restrict k6 = kw[5], *restrict k7 = kw[6];
  double *restrict ys = ode->y_stage, *restrict yn = ode->y_new;
  size_t i;
  int out;
  {
    const double a1 = h * DP_A21;
    for (i = 0; i < n; ++i) ys[i] = y[i] + a1 * k1[i];
  }
  /* Each stage's derivative is screened in the loop that reads it next, before the next
   * evaluation (mrc__ode_call, mrc__ode_bad_dydt): the same outcome as mrc__ode_eval's pass, with
   * no loop of its own. k1 was screened when it was evaluated. */
  if ((out = mrc__ode_call(ode, t + DP_C2 * h, ys, k2)) != OUT_OK) return out;
  {
    const double a1 = h * DP_A31, a2 = h * DP_A32;
    uint64_t bad = 0;
    for (i = 0; i < n; ++i) {
      ys[i] = y[i] + (a1 * k1[i] + a2 * k2[i]);
      bad |= mrc__ode_bad_bit(k2[i]);
    }
    if (bad) return mrc__ode_bad_dydt(ode, k2, t + DP_C2 * h);
  }
  if ((out = mrc__ode_call(ode, t + DP_C3 * h, ys, k3)) != OUT_OK) return out;
  {
    const double a1 = h * DP_A41, a2 = h * DP_A42, a3 = h * DP_A43;
    uint64_t bad = 0;
    for (i = 0; i < n; ++i) {
      ys[i] = y[i] + (a1 * k1[i] + a2 * k2[i] + a3 * k3[i]);
      bad |= mrc__ode_bad_bit(k3[i]);
    }
    if (bad) return mrc__ode_bad_dydt(ode, k3, t + DP_C3 * h);
  }
  if ((out = mrc__ode_call(ode, t + DP_C4 * h, ys, k4)) != OUT_OK) return out;
  {
    const double a1 = h * DP_A51, a2 = h * DP_A52, a3 = h * DP_A53, a4 = h * DP_A54;
    uint64_t bad = 0;
    for (i = 0; i < n; ++i) {
      ys[i] = y[i] + (a1 * k1[i] + a2 * k2[i] + a3 * k3[i] + a4 * k4[i]);
      bad |= mrc__ode_bad_bit(k4[i]);
    }
    if (bad) return mrc__ode_bad_dydt(ode, k4, t + DP_C4 * h);
  }
  if ((out = mrc__ode_call(ode, t + DP_C5 * h, ys, k5)) != OUT_OK) return out;
  {
    const double a1 = h * DP_A61, a2 = h * DP_A62, a3 = h * DP_A63, a4 = h * DP_A64, a5 = h * DP_A65;
    uint64_t bad = 0;
    for (i = 0; i < n; ++i) {
      ys[i] = y[i] + (a1 * k1[i] + a2 * k2[i] + a3 * k3[i] + a4 * k4[i] + a5 * k5[i]);
      bad |= mrc__ode_bad_bit(k5[i]);
    }
    if (bad) return mrc__ode_bad_dydt(ode, k5, t + DP_C5 * h);
  }
  if ((out = mrc__ode_call(ode, t_new, ys, k6)) != OUT_OK) return out;
  {
    const double b1 = h * DP_B1, b3 = h * DP_B3, b4 = h * DP_B4, b5 = h * DP_B5, b6 = h * DP_B6;
    uint64_t bad = 0, bad_new = 0;
    for (i = 0; i < n; ++i) {
      yn[i] = y[i] + (b1 * k1[i] + b3 * k3[i] + b4 * k4[i] + b5 * k5[i] + b6 * k6[i]);
      bad |= mrc__ode_bad_bit(k6[i]);
      bad_new |= mrc__ode_bad_bit(yn[i]);
    }
    if (bad) return mrc__ode_bad_dydt(ode, k6, t_new);
    if (bad_new) return mrc__ode_bad_state(ode, yn, t_new);
  }
  if ((out = mrc__ode_call(ode, t_new, yn, k7)) != OUT_OK) return out;
  {
    /* k7's screen is folded into the error norm's loop, which reads it */
    uint64_t bad = 0;
    const double e = ode->err_masked ? dopri5_masked_norm(ode, h, &bad) : dopri5_norm(ode, h, &bad);
    if (bad) return mrc__ode_bad_dydt(ode, k7, t_new);
    *errnorm = e;
  }
  return OUT_OK;
}

/* The fifth-order solution y(t0 + h) of one Dormand-Prince step from (t0, y0), the state a step of
 * the method ending there would propagate: stages 1 to 6 through f (6 calls; the seventh, at the
 * new state, is only the error estimate's), the combinations written as dopri5_attempt writes
 * them. work holds the six stages (6 n); y the stage states, then the solution. 0, or the first
 * nonzero status of f. A crash run locates an extremum on the continuous extension, one order
 * below the steps, and takes the value there from this solution (peaks.c). */
int mrc__dopri5_solution(mrc_rhs_fn f, void *user, size_t n, double t0, const double *y0, double h, double *work,
                         double *y) {
  double *restrict k1 = work, *restrict k2 = k1 + n, *restrict k3 = k2 + n, *restrict k4 = k3 + n;
  double *restrict k5 = k4 + n, *restrict k6 = k5 + n;
  size_t i;
  int rc;
  if ((rc = f(t0, y0, k1, user)) != 0) return rc;
  for (i = 0; i < n; ++i) y[i] = y0[i] + (h * DP_A21) * k1[i];
  if ((rc = f(t0 + DP_C2 * h, y, k2, user)) != 0) return rc;
  for (i = 0; i < n; ++i) y[i] = y0[i] + ((h * DP_A31) * k1[i] + (h * DP_A32) * k2[i]);
  if ((rc = f(t0 + DP_C3 * h, y, k3, user)) != 0) return rc;
  for (i = 0; i < n; ++i) y[i] = y0[i] + ((h * DP_A41) * k1[i] + (h * DP_A42) * k2[i] + (h * DP_A43) * k3[i]);
  if ((rc = f(t0 + DP_C4 * h, y, k4, user)) != 0) return rc;
  for (i = 0; i < n; ++i)
    y[i] = y0[i] + ((h * DP_A51) * k1[i] + (h * DP_A52) * k2[i] + (h * DP_A53) * k3[i] + (h * DP_A54) * k4[i]);
  if ((rc = f(t0 + DP_C5 * h, y, k5, user)) != 0) return rc;
  for (i = 0; i < n; ++i)
    y[i] = y0[i] + ((h * DP_A61) * k1[i] + (h * DP_A62) * k2[i] + (h * DP_A63) * k3[i] + (h * DP_A64) * k4[i] +
                    (h * DP_A65) * k5[i]);
  if ((rc = f(t0 + h, y, k6, user)) != 0) return rc;
  for (i = 0; i < n; ++i)
    y[i] = y0[i] + ((h * DP_B1) * k1[i] + (h * DP_B3) * k3[i] + (h * DP_B4) * k4[i] + (h * DP_B5) * k5[i] +
                    (h * DP_B6) * k6[i]);
  return 0;
}

/* The scaled RMS norm of the local error estimate h sum_j e_j k_j of the attempt just made (its
 * stages in the scratch set, its end state in y_new), over every component; *bad is nonzero when
 * k7 has a non-finite entry (the norm is then not to be used). */
static double dopri5_norm(const mrc_ode *ode, double h, uint64_t *bad) {
  const size_t n = ode->n;
  double *const *kw = ode->k[ode->cur ^ 1];
  const double *restrict k1 = kw[0], *restrict k3 = kw[2], *restrict k4 = kw[3], *restrict k5 = kw[4];
  const double *restrict k6 = kw[5], *restrict k7 = kw[6];
  const double *restrict y = ode->y, *restrict yn = ode->y_new;
  const double rtol = ode->opt.rtol, atol = ode->opt.atol;
  const double e1 = h * DP_E1, e3 = h * DP_E3, e4 = h * DP_E4, e5 = h * DP_E5, e6 = h * DP_E6, e7 = h * DP_E7;
  double sum = 0.0;
  uint64_t k7bad = 0;
  size_t i;
  if (atol > 0.0) {
    /* every scale is >= atol > 0 (the states are finite here): the same sum without the test */
    for (i = 0; i < n; ++i) {
      const double e = e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i];
      const double ay = fabs(y[i]), an = fabs(yn[i]);
      const double q = e / (atol + rtol * (ay > an ? ay : an));
      sum += q * q;
      k7bad |= mrc__ode_bad_bit(k7[i]);
    }
    *bad = k7bad;
    return sqrt(sum / (double)n);
  }
  for (i = 0; i < n; ++i) {
    const double e = e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i];
    const double ay = fabs(y[i]), an = fabs(yn[i]);
    const double sc = atol + rtol * (ay > an ? ay : an);
    /* sc is 0 only with atol = 0 on a component that is 0 at both ends */
    const double q = sc > 0.0 ? e / sc : (e == 0.0 ? 0.0 : HUGE_VAL);
    sum += q * q;
    k7bad |= mrc__ode_bad_bit(k7[i]);
  }
  *bad = k7bad;
  return sqrt(sum / (double)n);
}

/* The same with an error mask: the weighted sum over the controlled components, as
 * mrc__ode_error_norm; kept apart so that the unmasked loops need no weights. k7 is screened on
 * every component, controlled or not. */
static double dopri5_masked_norm(const mrc_ode *ode, double h, uint64_t *bad) {
  const size_t n = ode->n;
  double *const *kw = ode->k[ode->cur ^ 1];
  const double *restrict k1 = kw[0], *restrict k3 = kw[2], *restrict k4 = kw[3], *restrict k5 = kw[4];
  const double *restrict k6 = kw[5], *restrict k7 = kw[6], *restrict w = ode->err_w;
  const double *restrict y = ode->y, *restrict yn = ode->y_new;
  const double rtol = ode->opt.rtol, atol = ode->opt.atol;
  const double e1 = h * DP_E1, e3 = h * DP_E3, e4 = h * DP_E4, e5 = h * DP_E5, e6 = h * DP_E6, e7 = h * DP_E7;
  double sum = 0.0;
  uint64_t k7bad = 0;
  size_t i;
  for (i = 0; i < n; ++i) {
    const double e = e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i];
    const double ay = fabs(y[i]), an = fabs(yn[i]);
    const double sc = atol + rtol * (ay > an ? ay : an);
    const double q = sc > 0.0 ? e / sc : (e == 0.0 ? 0.0 : HUGE_VAL);
    sum += w[i] != 0.0 ? q * q : 0.0; /* an output may have sc = 0: never 0 * inf */
    k7bad |= mrc__ode_bad_bit(k7[i]);
  }
  *bad = k7bad;
  return sqrt(sum / ode->err_count);
}

/* Hairer's continuous extension adds r5 = h sum_j d_j k_j to the cubic Hermite interpolant, which
 * raises the dense output to fourth order. The weights are scaled by h first, as the stages of the
 * attempt are: d_j k_j alone overflows for derivatives near DBL_MAX (|d_4| = 5.7) where h d_j k_j,
 * an increment of the state like those of the accepted step, does not. */
static void dopri5_dense_coefs(const mrc_ode *ode, size_t i, double *r) {
  double *const *k = ode->k[ode->cur];
  const double h = ode->h_last;
  r[2] = h * k[0][i] - r[1];
  r[3] = r[1] - h * k[6][i] - r[2];
  r[4] = (h * DP_D1) * k[0][i] + (h * DP_D3) * k[2][i] + (h * DP_D4) * k[3][i] + (h * DP_D5) * k[4][i] +
         (h * DP_D6) * k[5][i] + (h * DP_D7) * k[6][i];
}

/* The whole saved step at once (the layout of mrc__ode_dense_save after [t_prev, t]): the same
 * operations as dopri5_dense_coefs, component by component, in loops over each block. */
void mrc__dopri5_dense_save(const mrc_ode *ode, double *buf) {
  const size_t n = ode->n;
  double *const *k = ode->k[ode->cur];
  const double h = ode->h_last;
  const double d1 = h * DP_D1, d3 = h * DP_D3, d4 = h * DP_D4, d5 = h * DP_D5, d6 = h * DP_D6, d7 = h * DP_D7;
  const double *restrict y0 = ode->y_prev, *restrict y1 = ode->y;
  const double *restrict k1 = k[0], *restrict k3 = k[2], *restrict k4 = k[3], *restrict k5 = k[4];
  const double *restrict k6 = k[5], *restrict k7 = k[6];
  double *restrict r1 = buf, *restrict r2 = r1 + n, *restrict r3 = r2 + n, *restrict r4 = r3 + n;
  double *restrict r5 = r4 + n;
  size_t i;
  for (i = 0; i < n; ++i) {
    const double a = y1[i] - y0[i], b = h * k1[i] - a;
    r1[i] = y0[i];
    r2[i] = a;
    r3[i] = b;
    r4[i] = a - h * k7[i] - b;
    r5[i] = d1 * k1[i] + d3 * k3[i] + d4 * k4[i] + d5 * k5[i] + d6 * k6[i] + d7 * k7[i];
  }
}

/* The fifth-order solution's stability function R(z) = sum_{j<=5} z^j/j! + z^6/600 leaves the
 * unit interval on the negative real axis at z = -3.3066, where it reaches +1 (docs/numerics.md). */
double mrc__dopri5_stability(const mrc_ode *ode) {
  (void)ode;
  return 3.3066;
}

const mrc__ode_method mrc__dopri5_method = {
    "RK45",             /* name */
    MRC_METHOD_RK45,    /* id */
    5,                  /* order */
    4,                  /* error_order */
    7,                  /* stages: k1..k7, k7 = f at the new state */
    5,                  /* dense_blocks */
    NULL,               /* work_size */
    NULL,               /* place */
    NULL,               /* start */
    dopri5_attempt,     /* attempt */
    NULL,               /* accepted */
    dopri5_dense_coefs, /* dense_coefs */
    mrc__dopri5_stability, /* stability */
};
