/* rodas.c -- the stepper behind MRC_METHOD_RODAS: Hairer and Wanner's RODAS, six stages of order 4
 * with an embedded order-3 solution, both stiffly accurate, so that the method is L-stable; its
 * order-3 continuous extension; the Jacobian df/dy (and df/dt) from a user callback or by central
 * differences; and the LU factorisation with partial pivoting of the stage matrix. A step costs
 * one Jacobian (reused when the step is retried at the same point), one factorisation and six
 * solves; the stage derivatives are five right-hand side calls, plus one at the new state once the
 * step has passed the error test. Only the attempt of one step lives here, behind the method table
 * of ode_core_impl.h: acceptance, step-size control, landing and the failure statuses are the loop
 * that every method shares (ode.c), so RODAS behaves exactly like Dormand-Prince on rejections,
 * callbacks, non-finite values and limits. Its work arrays are part of the integrator's one
 * allocation. The method, its source and its properties are described in docs/numerics.md
 * ("Rosenbrock method (RODAS)"). */
#include "ode_core_impl.h"

#include <string.h>

/* ---- the method ------------------------------------------------------------------------------
 * Hairer & Wanner, Solving Ordinary Differential Equations II, 2nd ed., Springer 1996, Secs. IV.7
 * and VI.3, and their code RODAS, in the transformed variables U_i = sum_j gamma_ij k_j, which
 * need no matrix-vector products with J:
 *   (I/(h gamma) - J) U_i = f(t + c_i h, y + sum_j a_ij U_j) + sum_j (c_ij/h) U_j + h d_i df/dt
 * for i = 1..6, y_new = y + sum_j a_6j U_j + U_6. Stiff accuracy: stage 5's argument is
 * y + sum_j a_5j U_j, stage 6's is that plus U_5 (the embedded order-3 solution), and y_new is
 * stage 6's argument plus U_6, so U_6 is the difference of the two solutions: the error estimate.
 * The coefficients were checked against the order conditions (order 4 for y_new, 3 for the
 * embedded solution and for the continuous extension at every theta) after the change back to
 * the untransformed form, and against the stability function: R(-inf) = 0, |R| <= 1 in the left
 * half-plane (docs/numerics.md). */
static const double RODAS_GAMMA = 0.25;
static const double RODAS_C[6] = {0.0, 0.386, 0.21, 0.63, 1.0, 1.0};
/* gamma_i = sum_j gamma_ij, the weights of h*df/dt of a non-autonomous system */
static const double RODAS_D[6] = {0.25, -0.1043, 0.1035, -0.3620000000000023e-01, 0.0, 0.0};
static const double RODAS_A[6][5] = {
    {0.0, 0.0, 0.0, 0.0, 0.0},
    {0.1544000000000000e+01, 0.0, 0.0, 0.0, 0.0},
    {0.9466785280815826e+00, 0.2557011698983284e+00, 0.0, 0.0, 0.0},
    {0.3314825187068521e+01, 0.2896124015972201e+01, 0.9986419139977817e+00, 0.0, 0.0},
    {0.1221224509226641e+01, 0.6019134481288629e+01, 0.1253708332932087e+02, -0.6878860361058950e+00, 0.0},
    {0.1221224509226641e+01, 0.6019134481288629e+01, 0.1253708332932087e+02, -0.6878860361058950e+00, 1.0},
};
static const double RODAS_CC[6][5] = {
    {0.0, 0.0, 0.0, 0.0, 0.0},
    {-0.5668800000000000e+01, 0.0, 0.0, 0.0, 0.0},
    {-0.2430093356833875e+01, -0.2063599157091915e+00, 0.0, 0.0, 0.0},
    {-0.1073529058151375e+00, -0.9594562251023355e+01, -0.2047028614809616e+02, 0.0, 0.0},
    {0.7496443313967647e+01, -0.1024680431464352e+02, -0.3399990352819905e+02, 0.1170890893206160e+02, 0.0},
    {0.8083246795921522e+01, -0.7981132988064893e+01, -0.3152159432874371e+02, 0.1631930543123136e+02,
     -0.6058818238834054e+01},
};
/* Continuous extension of order 3: y(theta) = (1 - theta) y + theta (y_new + (1 - theta)(D2 +
 * theta D3)), D2 = sum_j d2_j U_j, D3 = sum_j d3_j U_j (j = 1..5). */
static const double RODAS_DENSE2[5] = {0.1012623508344586e+02, -0.7487995877610167e+01, -0.3480091861555747e+02,
                                       -0.7992771707568823e+01, 0.1025137723295662e+01};
static const double RODAS_DENSE3[5] = {-0.6762803392801253e+00, 0.6087714651680015e+01, 0.1643084320892478e+02,
                                       0.2476722511418386e+02, -0.6594389125716872e+01};

/* Work arrays beyond the stage sets: J (n x n), the LU factors (n x n), df/dt, the column
 * magnitudes of the stage matrix and a gathered stage vector (n each), then the n pivots and the
 * order of the components (dynamic ones first, mrc__ode_set_outputs). */
static int rodas_work_size(size_t n, size_t *doubles, size_t *indices) {
  /* 2 n^2 + 3 n <= 5 n^2 doubles: guard that first, without forming n^2 */
  if (n > (size_t)-1 / (5 * sizeof(double)) / n) return 0;
  *doubles = 2 * n * n + 3 * n;
  *indices = 2 * n;
  return 1;
}

static void rodas_place(mrc_ode *ode, double *work, size_t *indices) {
  const size_t n = ode->n;
  size_t i;
  ode->jac_m = work;
  ode->lu = work + n * n;
  ode->dfdt = work + 2 * n * n;
  ode->colscale = ode->dfdt + n;
  ode->bd = ode->colscale + n;
  ode->piv = indices;
  ode->order = indices + n;
  ode->nd = n;
  for (i = 0; i < n; ++i) ode->order[i] = i;
}

/* The Jacobian belongs to the point it was taken at: a new run or an accepted step leaves it. */
static void rodas_forget_jacobian(mrc_ode *ode) { ode->jac_valid = 0; }

int mrc_ode_set_jacobian(mrc_ode *ode, mrc_jac_fn jac, void *user) {
  if (ode == NULL) return MRC_ERR_NULL;
  if (ode->busy)
    return mrc__fail(ode->err, MRC_ERR_STATE, "mrc_ode_set_jacobian called while the integrator is in use (from "
                                              "inside one of its own callbacks)");
  ode->jac = jac;
  ode->jac_user = jac != NULL ? user : NULL;
  ode->jac_valid = 0; /* the next step evaluates the new one */
  return MRC_OK;
}

/* ---- linear algebra ------------------------------------------------------------------------- */
/* LU factorisation with partial pivoting of the n x n row-major matrix a, in place (unit lower
 * triangle L below the diagonal, U on and above it); piv[k] is the row swapped with row k at step
 * k. colmax[k] bounds the magnitudes that make up column k (for W = sigma I - J, the largest
 * |J_ik|, with sigma added on the diagonal), so that a column cancelled while W was formed counts
 * as what it is. A pivot within n*eps*colmax[k] of zero is indistinguishable from the rounding
 * errors of forming and eliminating the matrix (partial pivoting keeps the multipliers <= 1), so
 * the matrix is singular to working precision: the column is returned. Returns n on success. */
static size_t rodas_lu_factor(double *a, size_t *piv, const double *colmax, size_t n) {
  size_t k, i, j;
  for (k = 0; k < n; ++k) {
    size_t p = k;
    double big = fabs(a[k * n + k]);
    for (i = k + 1; i < n; ++i) {
      const double v = fabs(a[i * n + k]);
      if (v > big) {
        big = v;
        p = i;
      }
    }
    piv[k] = p;
    if (!(big > (double)n * DBL_EPSILON * colmax[k]) || !(big <= DBL_MAX)) return k;
    if (p != k) {
      double *rk = a + k * n, *rp = a + p * n;
      for (j = 0; j < n; ++j) {
        const double tmp = rk[j];
        rk[j] = rp[j];
        rp[j] = tmp;
      }
    }
    {
      const double *restrict rk = a + k * n;
      const double inv = 1.0 / rk[k];
      for (i = k + 1; i < n; ++i) {
        double *restrict ri = a + i * n;
        const double l = ri[k] * inv;
        ri[k] = l;
        if (l != 0.0)
          for (j = k + 1; j < n; ++j) ri[j] -= l * rk[j];
      }
    }
  }
  return n;
}

/* Solves (LU) x = P b in place. Column-oriented: each solved component updates the ones after it
 * (before it, going back), so that the updates are independent of each other instead of one
 * dependent chain of additions per row, and a zero component, common with a network's sparse
 * Jacobian and its sparse stage right-hand sides, skips its column. */
static void rodas_lu_solve(const double *lu, const size_t *piv, size_t n, double *b) {
  size_t k, i;
  for (k = 0; k < n; ++k) {
    const size_t p = piv[k];
    if (p != k) {
      const double tmp = b[k];
      b[k] = b[p];
      b[p] = tmp;
    }
  }
  for (k = 0; k + 1 < n; ++k) {
    const double bk = b[k];
    if (bk != 0.0)
      for (i = k + 1; i < n; ++i) b[i] -= lu[i * n + k] * bk;
  }
  for (k = n; k-- > 0;) {
    const double bk = b[k] / lu[k * n + k];
    b[k] = bk;
    if (bk != 0.0)
      for (i = 0; i < k; ++i) b[i] -= lu[i * n + k] * bk;
  }
}

/* ---- Jacobian ------------------------------------------------------------------------------- */
/* Screens the Jacobian for non-finite entries. */
static int rodas_check_jacobian(mrc_ode *ode) {
  const size_t n = ode->n;
  size_t i = mrc__ode_first_nonfinite(ode->jac_m, n * n);
  if (i < n * n) {
    ode->why_index = i % n;
  } else {
    i = mrc__ode_first_nonfinite(ode->dfdt, n);
    if (i == n) return OUT_OK;
    ode->why_index = n; /* the df/dt column */
  }
  ode->why = WHY_JAC_VALUE;
  ode->why_t = ode->t;
  return OUT_NONFINITE;
}

/* One central difference of f along one argument: *arg is a component of the state y or the time
 * *tm, moved by +inc and by -inc, with f(*tm, y) at the two points into fp and fm. Column entry i
 * is then (hi[i] - lo[i]) / *den, with the increments actually represented. When the right-hand
 * side refuses one of the points or gives a non-finite value there (a state at a physical bound),
 * the one-sided difference against f0 = f(t, y) from the other point is used. *arg is restored. */
static int rodas_difference(mrc_ode *ode, double *arg, double inc, const double *tm, const double *y,
                            const double *f0, double *fp, double *fm, const double **hi, const double **lo,
                            double *den) {
  const double base = *arg;
  double sp, sm;
  int out_p, out_m;
  *arg = base + inc;
  sp = *arg - base;
  out_p = mrc__ode_eval(ode, *tm, y, fp);
  if (out_p == OUT_ABORT) {
    *arg = base;
    return out_p;
  }
  *arg = base - inc;
  sm = base - *arg;
  out_m = mrc__ode_eval(ode, *tm, y, fm);
  *arg = base;
  if (out_m == OUT_ABORT) return out_m;
  if (out_p == OUT_OK) {
    *hi = fp;
    *lo = out_m == OUT_OK ? fm : f0;
    *den = out_m == OUT_OK ? sp + sm : sp;
    return OUT_OK;
  }
  if (out_m != OUT_OK) return out_m;
  *hi = f0;
  *lo = fm;
  *den = sm;
  return OUT_OK;
}

/* Relative increment of the difference Jacobian, 2^-21 = 32 sqrt(eps) (about 4.8e-7). The
 * textbook sqrt(eps) balances truncation against rounding only when f is computed to a few ulps
 * of its own size; where f is a small difference of large terms (the Bouc-Wen law near
 * saturation, A - (gamma+beta) z^2 -> 0) its rounding is much larger, and the resulting noise in J
 * made the error estimate jitter at tight tolerances (on the 1-DoF MRA crash at rtol 1e-11: 1494
 * rejections in 7260 steps with forward differences). A larger increment trades that noise for a
 * truncation error, which central differences make of second order (about 1e-13 relative).
 *
 * Why central: a forward difference errs by inc/2 times the second derivative, and a network has
 * second derivatives far larger than its Jacobian suggests. The absorbed-energy states integrate
 * f * ddot, quadratic in the state; through a massless node held by a spring k and a dashpot c,
 * d(ddot)/dx = -k/c, so that term's second derivative is about k^2/c. With k = 1e12 N/m (a nearly
 * rigid link) a forward difference put an error of 1e20 * inc into the energy rows, which the
 * error estimate saw as a local error growing like h^2: every step was cut to about 1e-10 s and the
 * run ended at max_steps. A central difference is exact on quadratic terms: the 1-DoF extended
 * crash with k2 = 1e12 now takes about 4,000 steps (tests/test_stiff.c), and the paper's crashes
 * take the same steps or fewer (bench_solvers: 541 against 623 per crash at rtol 1e-8). The price
 * is n more right-hand side calls per Jacobian. */
static const double RODAS_FD_REL = 4.76837158203125e-07;

/* The Jacobian at the current point (t, y), whose derivative f(t, y) is the scratch set's first
 * stage. By central differences, column j uses the increment RODAS_FD_REL * max(|y_j|, |h f_j|,
 * atol/r) with r = max(rtol, sqrt(eps)): relative to the component, to its change over the step,
 * or to the level below which the absolute tolerance rules (RODAS_FD_REL itself if all three
 * vanish); df/dt uses RODAS_FD_REL * max(|t|, h). (With forward differences df/dt had to use
 * sqrt(eps), since a larger increment's first-order truncation cost steps on the Prothero-Robinson
 * problem at tight tolerances; the central difference's second-order truncation allows the larger
 * one, whose rounding error is 30 times smaller. That matters where a stiff component follows a
 * moving point, f = -b (y - V t) with b = 1e8: the rounding of y - V t, amplified by b, made df/dt
 * wrong by sqrt(eps) relative, and the error estimate cut the steps 5-fold.) 2 (n + 1) right-hand
 * side calls. */
static int rodas_jacobian(mrc_ode *ode, double h) {
  const size_t n = ode->n;
  const double t = ode->t;
  double *const *kw = ode->k[ode->cur ^ 1];
  const double *f0 = kw[0];
  double *J = ode->jac_m, *ft = ode->dfdt;
  int out;
  size_t i, j;
  ode->stat[MRC_STAT_JACOBIANS]++;
  memset(J, 0, n * n * sizeof(double));
  memset(ft, 0, n * sizeof(double));
  if (ode->jac != NULL) {
    const int rc = ode->jac(t, ode->y, f0, J, ft, ode->jac_user);
    if (rc != 0) {
      ode->why = rc > 0 ? WHY_JAC_REJECT : WHY_JAC_ABORT;
      ode->why_rc = rc;
      ode->why_t = t;
      return rc > 0 ? OUT_REJECT : OUT_ABORT;
    }
  } else {
    const double rel = RODAS_FD_REL, sqeps = sqrt(DBL_EPSILON);
    const double r = ode->opt.rtol > sqeps ? ode->opt.rtol : sqeps;
    const double level = ode->opt.atol / r;
    /* the arrays of stages U5 and U6: free until the stages are computed */
    double *ys = ode->y_stage, *fp = kw[6], *fm = kw[5];
    const double *hi, *lo;
    double tm = t, den;
    size_t a;
    memcpy(ys, ode->y, n * sizeof(double));
    /* the columns of the outputs no derivative depends on stay 0 */
    for (a = 0; a < ode->nd; ++a) {
      double inc;
      j = ode->order[a];
      inc = fabs(ys[j]);
      if (fabs(h * f0[j]) > inc) inc = fabs(h * f0[j]);
      if (level > inc) inc = level;
      inc = inc > 0.0 ? rel * inc : rel;
      if ((out = rodas_difference(ode, &ys[j], inc, &tm, ys, f0, fp, fm, &hi, &lo, &den)) != OUT_OK) return out;
      for (i = 0; i < n; ++i) J[i * n + j] = (hi[i] - lo[i]) / den;
    }
    out = rodas_difference(ode, &tm, rel * (fabs(t) > h ? fabs(t) : h), &tm, ys, f0, fp, fm, &hi, &lo, &den);
    if (out != OUT_OK) return out;
    for (i = 0; i < n; ++i) ft[i] = (hi[i] - lo[i]) / den;
  }
  out = rodas_check_jacobian(ode);
  if (out != OUT_OK) return out;
  ode->jac_valid = 1;
  return OUT_OK;
}

/* ---- the stage matrix ------------------------------------------------------------------------
 * W = I/(h gamma) - J. With outputs (mrc__ode_set_outputs: components no derivative depends on,
 * whose columns of J are 0) W is block lower triangular, [W_DD 0; -J_QD I/(h gamma)] in the order
 * dynamic components D first, outputs Q after: only W_DD is factored, and an output's component
 * of a solution follows from the dynamic ones by substitution. Without outputs the order is the
 * identity, D is every component and this is the plain LU of W. */
static int rodas_stage_matrix(mrc_ode *ode, double h) {
  const size_t n = ode->n, nd = ode->nd, *ord = ode->order;
  const double sigma = 1.0 / (h * RODAS_GAMMA);
  const double *J = ode->jac_m;
  double *lu = ode->lu, *colmax = ode->colscale;
  size_t a, b, k;
  for (b = 0; b < nd; ++b) colmax[b] = 0.0;
  for (a = 0; a < nd; ++a) {
    const double *Ja = J + ord[a] * n;
    for (b = 0; b < nd; ++b) {
      const double jab = Ja[ord[b]];
      const double size = a == b ? sigma + fabs(jab) : fabs(jab);
      lu[a * nd + b] = (a == b ? sigma : 0.0) - jab;
      if (size > colmax[b]) colmax[b] = size;
    }
  }
  ode->stat[MRC_STAT_LU]++;
  k = rodas_lu_factor(lu, ode->piv, colmax, nd);
  if (k < nd) {
    ode->why = WHY_SINGULAR;
    ode->why_index = ord[k];
    ode->why_t = ode->t;
    return OUT_SINGULAR;
  }
  return OUT_OK;
}

/* Solves W x = u in place with the factors of rodas_stage_matrix: the dynamic components through
 * the LU (gathered into bd and back), then each output q as (u_q + sum_d J_qd x_d) / (1/(h gamma)),
 * the sum over the dynamic components in their order. */
static void rodas_stage_solve(mrc_ode *ode, double h, double *u) {
  const size_t n = ode->n, nd = ode->nd, *ord = ode->order;
  const double sigma = 1.0 / (h * RODAS_GAMMA);
  const double *J = ode->jac_m;
  double *bd = ode->bd;
  size_t a, m;
  for (a = 0; a < nd; ++a) bd[a] = u[ord[a]];
  rodas_lu_solve(ode->lu, ode->piv, nd, bd);
  for (a = 0; a < nd; ++a) u[ord[a]] = bd[a];
  for (m = nd; m < n; ++m) {
    const size_t q = ord[m];
    const double *Jq = J + q * n;
    double acc = u[q];
    for (a = 0; a < nd; ++a) acc += Jq[ord[a]] * bd[a];
    u[q] = acc / sigma;
  }
}

/* ---- one step ------------------------------------------------------------------------------- */
static int rodas_attempt(mrc_ode *ode, double h, double t_new, double *errnorm) {
  const size_t n = ode->n;
  const double t = ode->t;
  const double *restrict y = ode->y;
  double *const *kw = ode->k[ode->cur ^ 1];
  double *const *U = kw + 1; /* U[0..5] = U1..U6 */
  double *restrict ys = ode->y_stage, *restrict yn = ode->y_new;
  const double *ft = ode->dfdt;
  size_t i, j;
  int s, out;

  if (!ode->jac_valid && (out = rodas_jacobian(ode, h)) != OUT_OK) return out;

  /* the stage matrix I/(h gamma) - J on the components some derivative depends on, and its
   * factors (rodas_stage_matrix) */
  if ((out = rodas_stage_matrix(ode, h)) != OUT_OK) return out;

  /* the six stages */
  for (s = 0; s < 6; ++s) {
    double *restrict u = U[s];
    const double hd = h * RODAS_D[s];
    if (s == 0) {
      memcpy(u, kw[0], n * sizeof(double)); /* f(t, y) */
    } else {
      const double ts = RODAS_C[s] == 1.0 ? t_new : t + RODAS_C[s] * h;
      /* stage by stage over the components: each sum in the same order as term by term */
      memcpy(ys, y, n * sizeof(double));
      for (j = 0; j < (size_t)s; ++j) {
        const double a = RODAS_A[s][j];
        const double *restrict uj = U[j];
        for (i = 0; i < n; ++i) ys[i] += a * uj[i];
      }
      if ((out = mrc__ode_eval(ode, ts, ys, u)) != OUT_OK) return out;
    }
    for (i = 0; i < n; ++i) u[i] += hd * ft[i];
    for (j = 0; j < (size_t)s; ++j) {
      const double c = RODAS_CC[s][j] / h;
      const double *restrict uj = U[j];
      for (i = 0; i < n; ++i) u[i] += c * uj[i];
    }
    rodas_stage_solve(ode, h, u);
  }

  /* y_new = stage 6's argument (the embedded solution) + U6 */
  for (i = 0; i < n; ++i) yn[i] = ys[i] + U[5][i];
  if ((out = mrc__ode_check_state(ode, yn, t_new)) != OUT_OK) return out;
  *errnorm = mrc__ode_error_norm(ode, y, yn, U[5]);
  /* the derivative at the new state: the next step's first stage, the Jacobian's base point and
   * the crash-run layer's current derivative; only for a step that will be accepted */
  if (*errnorm <= 1.0 && (out = mrc__ode_eval(ode, t_new, yn, kw[7])) != OUT_OK) return out;
  return OUT_OK;
}

/* ---- continuous extension ------------------------------------------------------------------- */
/* r3 = D2, r4 = D3 of the nested form (r5 = 0). */
static void rodas_dense_coefs(const mrc_ode *ode, size_t i, double *r) {
  double *const *U = ode->k[ode->cur] + 1;
  double d2 = 0.0, d3 = 0.0;
  int j;
  for (j = 0; j < 5; ++j) {
    d2 += RODAS_DENSE2[j] * U[j][i];
    d3 += RODAS_DENSE3[j] * U[j][i];
  }
  r[2] = d2;
  r[3] = d3;
}

const mrc__ode_method mrc__rodas_method = {
    "RODAS",               /* name */
    MRC_METHOD_RODAS,      /* id */
    4,                     /* order */
    3,                     /* error_order */
    8,                     /* stages: f(t, y), U1..U6, f at the new state */
    4,                     /* dense_blocks */
    rodas_work_size,       /* work_size */
    rodas_place,           /* place */
    rodas_forget_jacobian, /* start */
    rodas_attempt,         /* attempt */
    rodas_forget_jacobian, /* accepted */
    rodas_dense_coefs,     /* dense_coefs */
    NULL,                  /* stability: L-stable */
};
