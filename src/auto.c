/* auto.c -- the stepper behind MRC_METHOD_AUTO: stiffness switching in the manner of LSODA, with
 * Dormand-Prince 5(4) (dopri5.c) in non-stiff phases and the L-stable Rosenbrock method RODAS
 * (rodas.c) in stiff ones. Both are used through their own table entries, so this file holds only
 * the decision: the explicit method's stiffness test (Hairer's dopri5: h*|lambda| estimated from
 * its two stages at the end of the step), the implicit method's test for the end of stiffness (h
 * times a power-iteration estimate of the spectral radius of the Jacobian it has already formed),
 * both with hysteresis, and what a switch changes (the controller's exponent, the Jacobian's
 * validity, the counter). The integrator's arrays are laid out for the larger of the two (RODAS's
 * eight stage arrays and work, Dormand-Prince's five dense blocks), and each accepted step's dense
 * output is that of the method that took it. The method and its thresholds are described in
 * docs/numerics.md ("Stiffness switching"). */
#include "ode_core_impl.h"

#include <string.h>

/* Hairer's dopri5 test: a step is suspect when h*|lambda| exceeds a threshold near the real
 * stability boundary of Dormand-Prince (about 3.3), stiffness is declared after 15 suspect
 * accepted steps, and 6 unsuspect ones in a row clear the count. The threshold is 3.0, not
 * Hairer's 3.25: in the near-rest tail of a crash the controller holds the stability-bound step at
 * h*|lambda| = 3.1 to 3.24, and 3.25 was never reached. */
static const double AUTO_STIFF_HLAMB = 3.0;
static const int AUTO_STIFF_HITS = 15;
static const int AUTO_STIFF_CLEAR = 6;
/* While no suspect step is counted, the test runs on every AUTO_STIFF_EVERY-th accepted step only
 * (Hairer's dopri5 runs it on every 1000th): its weighted norms cost about a tenth of an explicit
 * step, and a stiff phase is then found at most 3 steps later. */
enum { AUTO_STIFF_EVERY = 4 };
/* Back to the explicit method when RODAS's accepted steps satisfy h*rho(J) < 1.6, half the
 * explicit method's boundary (the margin lets its controller grow the step without running into
 * the stability limit at once), on 5 accepted steps in a row. */
static const double AUTO_NONSTIFF_HRHO = 1.6;
static const int AUTO_NONSTIFF_HITS = 5;
/* At once when h*rho(J) falls below an eighth of that: the stiffness has passed, not wavered (in
 * a crash, a transient of the device after a reversal: rho fell from 4.6e3 to 32 1/s in one step,
 * and the 5 steps of waiting cost more than the phase had saved). */
static const double AUTO_NONSTIFF_HRHO_NOW = 0.2;
/* A stiff phase must pay: a Rosenbrock step costs about five explicit ones (its stages, the
 * Jacobian, the LU and six solves), so when 5 accepted RODAS steps in a row are shorter than
 * AUTO_PAYOFF_GAIN times the explicit step at the switch, the phase is accuracy-bound, not
 * stability-bound, and the explicit method takes over again. It then tries no switch while its
 * step stays below that size. In the middle of a crash the stiffness test can fire at
 * h*|lambda| > 3 where RODAS's step grows little (1dof_extended near 0.31 s: 27 Rosenbrock steps of
 * 0.27-0.78 ms after an explicit step of 0.26 ms); in the near-rest tail the explicit step is 2 ms
 * and the Rosenbrock step grows to 20 ms. */
static const double AUTO_PAYOFF_GAIN = 3.0;
static const int AUTO_PAYOFF_STEPS = 5;
/* ... and only where the explicit method, at its boundary h*|lambda| = 3, would take a step within
 * AUTO_PAYOFF_GAIN of RODAS's (h*rho < 9): where rho is far larger, RODAS's short step is still
 * the cheaper one. */
static const double AUTO_PAYOFF_HRHO = 9.0;
/* The block lasts AUTO_PAYOFF_BLOCK accepted explicit steps: the phase it was judged on passes
 * (in the plain formulation a lasting block kept later reversals, stiff again, explicit: 1,602
 * steps against 520 at 35 km/h in tests/test_stiff.c). */
static const int AUTO_PAYOFF_BLOCK = 60;
/* Power iteration: warm-up products, then the measured ones (geometric mean of their growth). Its
 * 12 products with J cost about as much as the step's six solves, and far from the switch back
 * they decide nothing: the spectral radius moves with the state, slowly within a phase, so the
 * last estimate times the new step stands in for a new one while that is above
 * AUTO_POWER_SKIP times the switch-back threshold, except on every AUTO_POWER_EVERY-th Jacobian
 * (a drifting radius is measured again within that many steps, and a restart measures anew). */
enum { AUTO_POWER_WARM = 4, AUTO_POWER_MEASURE = 8, AUTO_POWER_EVERY = 4 };
/* From the last estimate's iterate (auto_spectral_radius). */
enum { AUTO_POWER_WARM_AGAIN = 1, AUTO_POWER_MEASURE_AGAIN = 4 };
static const double AUTO_POWER_SKIP = 4.0;

/* RODAS's work, then the power iteration's iterate (n). */
static int auto_work_size(size_t n, size_t *doubles, size_t *indices) {
  if (!mrc__rodas_method.work_size(n, doubles, indices)) return 0;
  *doubles += n;
  return 1;
}

/* The controller's exponents 1/(q+1) - 0.75 beta of the two methods: the loop has set the one of
 * this table's error order (Dormand-Prince's, q = 4) before the work is placed. */
static void auto_place(mrc_ode *ode, double *work, size_t *indices) {
  size_t rodas_doubles = 0, rodas_indices = 0;
  (void)mrc__rodas_method.work_size(ode->n, &rodas_doubles, &rodas_indices);
  mrc__rodas_method.place(ode, work, indices);
  ode->sw_vec = work + rodas_doubles;
  ode->sw_vec_valid = 0;
  ode->sw_alpha_explicit = ode->ctrl_alpha;
  ode->sw_alpha_implicit =
      ode->ctrl_alpha + 1.0 / (double)(mrc__rodas_method.error_order + 1) -
      1.0 / (double)(mrc__dopri5_method.error_order + 1);
}

static void auto_set_mode(mrc_ode *ode, int stiff) {
  if (stiff) ode->sw_h_enter = ode->h_last;
  ode->sw_stiff = stiff;
  ode->sw_hits = 0;
  ode->sw_misses = 0;
  ode->sw_hlamb = 0.0; /* in the stiff mode: the last estimate of the spectral radius */
  ode->ctrl_alpha = stiff ? ode->sw_alpha_implicit : ode->sw_alpha_explicit;
  ode->jac_valid = 0;
  ode->sw_vec_valid = 0; /* a new phase measures its spectral radius from a fixed start */
}

/* A run starts in the explicit method; a restart at a time inside the last accepted step (a crash
 * run's event) continues the phase it interrupts, so that a stiff tail with events in it is not
 * detected anew after each of them. */
static void auto_start(mrc_ode *ode) {
  const int cont = ode->sw_t1 > ode->sw_t0 && ode->t >= ode->sw_t0 && ode->t <= ode->sw_t1;
  if (cont) {
    ode->ctrl_alpha = ode->sw_stiff ? ode->sw_alpha_implicit : ode->sw_alpha_explicit;
    ode->jac_valid = 0;
  } else {
    auto_set_mode(ode, 0);
    ode->sw_h_block = 0.0;
    ode->sw_block = 0;
  }
  ode->sw_dense_stiff = ode->sw_stiff;
  ode->sw_hlamb = 0.0;
}

/* Dormand-Prince, with the end derivative moved to this table's last stage, and Hairer's estimate
 * h*|lambda| ~ h ||k7 - k6|| / ||y_new - y6|| (stages 6 and 7 are both at t + h, at the states y6
 * and y_new): the growth of f between two nearby states, the dominant eigenvalue where the step is
 * stability-bound. The norm is the error test's (weights atol + rtol |y|, over the components it
 * controls): unweighted, a crash run's energy states (1e4 J) dominate both differences, and the
 * estimate stayed near 0.04 in a tail held at the stability limit. */
static int auto_attempt_explicit(mrc_ode *ode, double h, double t_new, double *errnorm) {
  const size_t n = ode->n;
  double *const *kw = ode->k[ode->cur ^ 1];
  const int out = mrc__dopri5_method.attempt(ode, h, t_new, errnorm);
  if (out != OUT_OK || !(*errnorm <= 1.0)) return out;
  memcpy(kw[mrc__auto_method.stages - 1], kw[6], n * sizeof(double));
  ode->sw_hlamb = -1.0; /* not measured */
  if (ode->sw_hits > 0 || ode->stat[MRC_STAT_ACCEPTED] % AUTO_STIFF_EVERY == 0) {
    const double *k6 = kw[5], *k7 = kw[6], *y6 = ode->y_stage, *yn = ode->y_new;
    double num = 0.0, den = 0.0;
    size_t i;
    for (i = 0; i < n; ++i) {
      const double ay = fabs(ode->y[i]), an = fabs(yn[i]);
      const double sc = ode->opt.atol + ode->opt.rtol * (ay > an ? ay : an);
      const double w = ode->err_masked && ode->err_w[i] == 0.0 ? 0.0 : sc > 0.0 ? 1.0 / sc : 1.0;
      const double a = (k7[i] - k6[i]) * w, b = (yn[i] - y6[i]) * w;
      num += a * a;
      den += b * b;
    }
    ode->sw_hlamb = den > 0.0 ? h * sqrt(num / den) : 0.0;
  }
  return out;
}

static int auto_attempt(mrc_ode *ode, double h, double t_new, double *errnorm) {
  return ode->sw_stiff ? mrc__rodas_method.attempt(ode, h, t_new, errnorm) : auto_attempt_explicit(ode, h, t_new, errnorm);
}

/* Weighted RMS-free 2-norm sqrt(sum (x_i iw_i)^2), iw the inverse weights of the error test. */
static double auto_norm(const double *iw, const double *x, size_t n) {
  double s = 0.0;
  size_t i;
  for (i = 0; i < n; ++i) {
    const double q = x[i] * iw[i];
    s += q * q;
  }
  return sqrt(s);
}

/* Spectral radius of the Jacobian of the step just taken (jac_m) by power iteration, in the norm
 * of the error test (a similarity transform, so the eigenvalues are those of J): the geometric
 * mean of the growth over the measured products after the warm-up ones, which also averages the
 * oscillation of the iterate for a complex pair. 0 for a nilpotent J. The iterate starts from
 * the last estimate's (sw_vec) while the stiff phase lasts: J moves slowly within a phase, so it
 * is near the dominant direction already and AUTO_POWER_WARM_AGAIN + AUTO_POWER_MEASURE_AGAIN
 * products do what AUTO_POWER_WARM + AUTO_POWER_MEASURE do from a fixed start. Uses y_new,
 * y_stage and colscale, free between steps. */
static double auto_spectral_radius(mrc_ode *ode) {
  const size_t n = ode->n;
  const double *J = ode->jac_m;
  double *v = ode->y_new, *w = ode->y_stage, *iw = ode->colscale, log_growth = 0.0;
  const int again = ode->sw_vec_valid;
  const int warm = again ? AUTO_POWER_WARM_AGAIN : AUTO_POWER_WARM;
  const int measure = again ? AUTO_POWER_MEASURE_AGAIN : AUTO_POWER_MEASURE;
  size_t i, j;
  int k;
  for (i = 0; i < n; ++i) {
    const double sc = ode->opt.atol + ode->opt.rtol * fabs(ode->y[i]);
    iw[i] = sc > 0.0 ? 1.0 / sc : 1.0;
    /* no special direction to start from, unless the last estimate's */
    v[i] = again ? ode->sw_vec[i] : sc > 0.0 ? sc * (1.0 + 0.1 * (double)(i % 7)) : 1.0;
  }
  {
    const double nv = auto_norm(iw, v, n);
    if (!(nv > 0.0) || !(nv <= DBL_MAX)) {
      ode->sw_vec_valid = 0;
      return 0.0;
    }
    for (i = 0; i < n; ++i) v[i] /= nv;
  }
  for (k = 0; k < warm + measure; ++k) {
    double nw, *tmp;
    for (i = 0; i < n; ++i) {
      const double *row = J + i * n;
      double s = 0.0;
      for (j = 0; j < n; ++j) s += row[j] * v[j];
      w[i] = s;
    }
    nw = auto_norm(iw, w, n);
    if (!(nw > 0.0) || !(nw <= DBL_MAX)) {
      ode->sw_vec_valid = 0;
      return nw > 0.0 ? HUGE_VAL : 0.0;
    }
    if (k >= warm) log_growth += log(nw);
    for (i = 0; i < n; ++i) w[i] /= nw;
    tmp = v, v = w, w = tmp;
  }
  memcpy(ode->sw_vec, v, n * sizeof(double));
  ode->sw_vec_valid = 1;
  return exp(log_growth / (double)measure);
}

/* After a committed step: the dense output belongs to the method that took it, then the test of
 * that method decides the next attempt's. */
static void auto_accepted(mrc_ode *ode) {
  ode->sw_dense_stiff = ode->sw_stiff;
  ode->sw_t0 = ode->t_prev;
  ode->sw_t1 = ode->t;
  if (!ode->sw_stiff) {
    if (ode->sw_hlamb < 0.0) {
      if (ode->sw_block > 0) ode->sw_block--;
      return; /* the test did not run */
    }
    const int blocked = ode->sw_block > 0 && ode->h_last < ode->sw_h_block &&
                        ode->h_last >= ode->sw_h_block / (2.0 * AUTO_PAYOFF_GAIN);
    if (ode->sw_block > 0) ode->sw_block--;
    if (ode->sw_hlamb > AUTO_STIFF_HLAMB && !blocked) {
      ode->sw_misses = 0;
      if (++ode->sw_hits >= AUTO_STIFF_HITS) {
        auto_set_mode(ode, 1);
        ode->stat[MRC_STAT_METHOD_SWITCHES]++;
      }
    } else if (++ode->sw_misses >= AUTO_STIFF_CLEAR) {
      ode->sw_hits = 0;
    }
    return;
  }
  mrc__rodas_method.accepted(ode); /* the Jacobian belongs to the step's start */
  {
    const int short_step = ode->h_last < AUTO_PAYOFF_GAIN * ode->sw_h_enter;
    if (short_step || !(ode->sw_hlamb > 0.0) || ode->h_last * ode->sw_hlamb < AUTO_POWER_SKIP * AUTO_NONSTIFF_HRHO ||
        ode->stat[MRC_STAT_JACOBIANS] % AUTO_POWER_EVERY == 0)
      ode->sw_hlamb = auto_spectral_radius(ode);
    /* in the stiff mode sw_misses counts the steps in a row that do not pay */
    ode->sw_misses = short_step && ode->h_last * ode->sw_hlamb < AUTO_PAYOFF_HRHO ? ode->sw_misses + 1 : 0;
  }
  if (ode->sw_misses >= AUTO_PAYOFF_STEPS) {
    ode->sw_h_block = AUTO_PAYOFF_GAIN * ode->sw_h_enter;
    ode->sw_block = AUTO_PAYOFF_BLOCK;
    auto_set_mode(ode, 0);
    ode->stat[MRC_STAT_METHOD_SWITCHES]++;
    return;
  }
  if (ode->h_last * ode->sw_hlamb < AUTO_NONSTIFF_HRHO) {
    if (++ode->sw_hits >= AUTO_NONSTIFF_HITS || ode->h_last * ode->sw_hlamb < AUTO_NONSTIFF_HRHO_NOW) {
      auto_set_mode(ode, 0);
      ode->stat[MRC_STAT_METHOD_SWITCHES]++;
    }
  } else {
    ode->sw_hits = 0;
  }
}

static void auto_dense_coefs(const mrc_ode *ode, size_t i, double *r) {
  if (ode->sw_dense_stiff)
    mrc__rodas_method.dense_coefs(ode, i, r); /* cubic: r[4] stays 0 */
  else
    mrc__dopri5_method.dense_coefs(ode, i, r);
}

/* The boundary of the method that takes the next step: Dormand-Prince's, none in the stiff mode. */
static double auto_stability(const mrc_ode *ode) { return ode->sw_stiff ? 0.0 : mrc__dopri5_stability(ode); }

const mrc__ode_method mrc__auto_method = {
    "AUTO",           /* name */
    MRC_METHOD_AUTO,  /* id */
    5,                /* order: the run starts with Dormand-Prince */
    4,                /* error_order: Dormand-Prince's; a switch sets the controller's exponent */
    8,                /* stages: RODAS's; Dormand-Prince's seven, its end derivative copied last */
    5,                /* dense_blocks: Dormand-Prince's; RODAS's steps leave the fifth 0 */
    auto_work_size,   /* work_size */
    auto_place,       /* place */
    auto_start,       /* start */
    auto_attempt,     /* attempt */
    auto_accepted,    /* accepted */
    auto_dense_coefs, /* dense_coefs */
    auto_stability,   /* stability */
};
