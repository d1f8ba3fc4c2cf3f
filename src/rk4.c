/* rk4.c -- the stepper behind MRC_METHOD_RK4: the classical fourth-order Runge-Kutta method at a
 * fixed step, with the cubic Hermite interpolant through the values and derivatives at both ends
 * of a step as its dense output. It has no error estimate, so the step loop of ode.c never retries
 * one of its steps smaller: any failure of an attempt (a callback asking for a smaller step, a
 * non-finite value) ends the step at once with its status. Four right-hand side calls per step:
 * the three inner stages and the derivative at the new state, which is the next step's first
 * stage. The method and its properties are described in docs/numerics.md. */
#include "ode_core_impl.h"

/* One step of size h from (t, y) to t_new: k1 = f(t, y) (the loop's stage 0), k2, k3 at the
 * midpoint, k4 at the end, y_new = y + h/6 (k1 + 2 k2 + 2 k3 + k4), then f(t_new, y_new). */
static int rk4_attempt(mrc_ode *ode, double h, double t_new, double *errnorm) {
  const size_t n = ode->n;
  const double *restrict y = ode->y;
  double *const *kw = ode->k[ode->cur ^ 1];
  const double *restrict k1 = kw[0];
  double *restrict k2 = kw[1], *restrict k3 = kw[2], *restrict k4 = kw[3], *restrict kend = kw[4];
  double *restrict ys = ode->y_stage, *restrict yn = ode->y_new;
  const double th = ode->t + 0.5 * h, c = 0.5 * h, c6 = h / 6.0;
  size_t i;
  int out;
  *errnorm = 0.0;
  for (i = 0; i < n; ++i) ys[i] = y[i] + c * k1[i];
  if ((out = mrc__ode_eval(ode, th, ys, k2)) != OUT_OK) return out;
  for (i = 0; i < n; ++i) ys[i] = y[i] + c * k2[i];
  if ((out = mrc__ode_eval(ode, th, ys, k3)) != OUT_OK) return out;
  for (i = 0; i < n; ++i) ys[i] = y[i] + h * k3[i];
  if ((out = mrc__ode_eval(ode, t_new, ys, k4)) != OUT_OK) return out;
  for (i = 0; i < n; ++i) yn[i] = y[i] + c6 * ((k1[i] + k4[i]) + 2.0 * (k2[i] + k3[i]));
  if ((out = mrc__ode_check_state(ode, yn, t_new)) != OUT_OK) return out;
  return mrc__ode_eval(ode, t_new, yn, kend);
}

/* Cubic Hermite: r3 = h f_prev - r2, r4 = r2 - h f - r3 (r5 = 0). */
static void rk4_dense_coefs(const mrc_ode *ode, size_t i, double *r) {
  double *const *k = ode->k[ode->cur];
  const double h = ode->h_last;
  r[2] = h * k[0][i] - r[1];
  r[3] = r[1] - h * k[4][i] - r[2];
}

const mrc__ode_method mrc__rk4_method = {
    "RK4",           /* name */
    MRC_METHOD_RK4,  /* id */
    4,               /* order */
    0,               /* error_order: fixed step */
    5,               /* stages: k1..k4 and the end derivative */
    4,               /* dense_blocks */
    NULL,            /* work_size */
    NULL,            /* place */
    NULL,            /* start */
    rk4_attempt,     /* attempt */
    NULL,            /* accepted */
    rk4_dense_coefs, /* dense_coefs */
    NULL,            /* stability: its steps lie on a grid, never limited */
};
