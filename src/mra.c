/* mra.c -- the standalone magneto-rheological absorber: Spencer's modified Bouc-Wen model (the
 * paper's eqs 1-7) as a device object with validated parameters (Table 2 defaults), an internal
 * state (y, z, u), pure model-exchange evaluations for hosts that integrate the state themselves,
 * and co-simulation, where the device advances itself over a host step along an interpolated
 * stroke with an adaptive L-stable Rosenbrock method. All physics comes from the inline kernel in
 * internal.h, so the network element evaluates exactly the same model.
 *
 * The method inside mrc_mra_advance
 * ---------------------------------
 * The Bouc-Wen equation is stiff: its local eigenvalue is about
 * -(gamma+beta)*|xdot-ydot|*n*|z|^(n-1), near -8e5 1/s at 10 m/s with Table 2, while the host's
 * mechanics moves over milliseconds. Inside each host step the device integrates
 * Y = (y, z, u, E), E the energy absorbed in the step (dE/dt = F*ddot, a quadrature carried as a
 * fourth component), with Hairer and Wanner's RODAS (Solving ODEs II, sec. IV.7): a 6-stage
 * Rosenbrock method of order 4 with an embedded order-3 solution, both stiffly accurate, so the
 * method is L-stable (R(inf) = 0) and damps the fast Bouc-Wen mode in one step however large the
 * step. Rosenbrock methods need the exact Jacobian: it is analytic here, with the structure
 *     [ Jyy Jyz Jyu 0 ]     udot depends on u alone, and E on nothing of itself,
 *     [ Jzy Jzz Jzu 0 ]     so each stage solves one scalar equation for u, a 2x2 system for
 *     [  0   0  -eta 0 ]    (y, z) and back-substitutes E: no general factorisation is needed.
 *     [ JEy JEz JEu 0 ]
 * The stroke d(t) is a known function inside the step (cubic Hermite through (d, ddot) at both
 * ends, or linear), so the explicit time dependence enters exactly through the df/dt term of the
 * non-autonomous Rosenbrock formulation, computed analytically from the stroke's acceleration.
 * Error control: the difference of the order-4 and order-3 solutions (the last stage) is measured
 * in the max norm, component i weighted by atol_i + rtol*|Y_i| (for E, |Y_i| is the total absorbed
 * energy), with rtol = MRC__MRA_TOL and
 * atol_i = MRC__MRA_TOL times a physical scale: the saturation amplitude
 * z_max = (A/(beta+gamma))^(1/n) for y and z, 1 V for u, and F_s*z_max for E, with
 * F_s = (alpha(u) + k0 + k1)*z_max the force scale of the hysteresis and the springs (u the larger
 * of the filtered and commanded voltage). The step size follows the standard
 * controller h_new = h * clamp(0.9*err^(-1/4), 0.2, 5) (no growth right after a rejection), is
 * never taken across the end of the host step, and the controller's proposal is carried from one
 * host step to the next. Where the relative rate w = xdot - ydot changes sign, the right-hand side
 * has a kink (|w|) that costs the method its order locally; the error control shortens the steps
 * around it. Cutting steps at the estimated crossing was tried and measured to change neither the
 * accuracy nor the number of steps (the fast z transient that follows a reversal already holds
 * the steps short there), so it is not done. The work is
 * done on a copy of the state: a failure (step-size underflow, too many steps) leaves the device
 * as it was. Nothing allocates. */
#include "internal.h"

#include <float.h>
#include <string.h>

/* Relative tolerance of the internal integration (and absolute, in units of each component's
 * physical scale). The embedded order-3 estimate overstates the order-4 error by two orders of
 * magnitude here; measured against a fixed-step reference (docs/mra.md) the force stays within
 * 1e-9 of its peak and the energy within 1e-11 at host steps from 1e-6 to 1e-2 s. */
#define MRC__MRA_TOL 1e-10
/* Internal steps allowed in one host step before the call fails. */
#define MRC__MRA_MAX_STEPS 1000000

const double mrc__mra_defaults[MRC_MRA_PARAM_COUNT] = {
    2100.0,  /* c0a */
    350.0,   /* c0b */
    28300.0, /* c1a */
    295.0,   /* c1b */
    14000.0, /* alpha_a */
    69500.0, /* alpha_b */
    4690.0,  /* k0 */
    500.0,   /* k1 */
    0.143,   /* x0 */
    3.63e6,  /* gamma */
    3.63e6,  /* beta */
    301.0,   /* A */
    2.0,     /* n */
    190.0,   /* eta */
};

static const char *const mrc__mra_names[MRC_MRA_PARAM_COUNT] = {
    "c0a", "c0b", "c1a", "c1b", "alpha_a", "alpha_b", "k0",
    "k1",  "x0",  "gamma", "beta", "A", "n", "eta",
};

static int mrc__mra_key_ok(int key) { return key >= 0 && key < MRC_MRA_PARAM_COUNT; }

/* The const accessors still report failures on the handle: the message buffer is the one part of
 * a device that a const call may write (a handle is never shared between threads). */
static char *mrc__mra_errbuf(const mrc_mra *m) { return (char *)m->err; }

const char *mrc_mra_param_name(int key) { return mrc__mra_key_ok(key) ? mrc__mra_names[key] : NULL; }

int mrc_mra_param_default(int key, double *value) {
  if (value == NULL) return MRC_ERR_NULL;
  if (!mrc__mra_key_ok(key)) return MRC_ERR_KEY;
  *value = mrc__mra_defaults[key];
  return MRC_OK;
}

int mrc_mra_param_bounds(int key, double *lo, double *hi) {
  if (lo == NULL || hi == NULL) return MRC_ERR_NULL;
  if (!mrc__mra_key_ok(key)) return MRC_ERR_KEY;
  *hi = INFINITY;
  switch (key) {
  case MRC_MRA_X0: *lo = -INFINITY; break;
  case MRC_MRA_N: *lo = 1.0; break;
  default: *lo = 0.0; break; /* eta: exclusive */
  }
  return MRC_OK;
}

int mrc__mra_check_param(const double *p, int key, double value, char *err) {
  const char *name;
  if (!mrc__mra_key_ok(key)) return mrc__fail(err, MRC_ERR_KEY, "no MRA parameter has key %d", key);
  name = mrc__mra_names[key];
  if (!mrc__finite(value)) return mrc__fail(err, MRC_ERR_VALUE, "parameter %s = %g is not finite", name, value);
  switch (key) {
  case MRC_MRA_X0: break;
  case MRC_MRA_N:
    if (value < 1.0) return mrc__fail(err, MRC_ERR_VALUE, "parameter n = %g must be >= 1", value);
    break;
  case MRC_MRA_ETA:
    if (!(value > 0.0)) return mrc__fail(err, MRC_ERR_VALUE, "parameter eta = %g must be > 0", value);
    break;
  default:
    if (value < 0.0) return mrc__fail(err, MRC_ERR_VALUE, "parameter %s = %g must be >= 0", name, value);
    break;
  }
  if (key == MRC_MRA_C0A || key == MRC_MRA_C1A) {
    const double c0a = key == MRC_MRA_C0A ? value : p[MRC_MRA_C0A];
    const double c1a = key == MRC_MRA_C1A ? value : p[MRC_MRA_C1A];
    if (!(c0a + c1a > 0.0))
      return mrc__fail(err, MRC_ERR_VALUE,
                       "parameter %s = %g would make c0a + c1a = %g, which must be > 0 so that c0 + c1 > 0",
                       name, value, c0a + c1a);
  }
  return MRC_OK;
}

/* ---- life cycle ---------------------------------------------------------------------------- */

static void mrc__mra_reset_state(mrc_mra *m) {
  m->s[MRC_MRA_STATE_Y] = 0.0;
  m->s[MRC_MRA_STATE_Z] = 0.0;
  m->s[MRC_MRA_STATE_U] = m->volts;
  m->t = 0.0;
  m->d = 0.0;
  m->ddot = 0.0;
  m->energy = 0.0;
  m->h_next = 0.0;
}

int mrc_mra_create(mrc_mra **out, const mrc_allocator *alloc) {
  mrc_allocator a;
  mrc_mra *m;
  if (out == NULL) return MRC_ERR_NULL;
  *out = NULL;
  mrc__allocator_init(&a, alloc);
  m = (mrc_mra *)mrc__calloc(&a, 1, sizeof *m);
  if (m == NULL) return MRC_ERR_NOMEM;
  m->alloc = a;
  memcpy(m->p, mrc__mra_defaults, sizeof m->p);
  m->volts = 0.0;
  m->interp = MRC_INTERP_HERMITE;
  m->err[0] = '\0';
  mrc__mra_reset_state(m);
  *out = m;
  return MRC_OK;
}

int mrc_mra_clone(const mrc_mra *m, mrc_mra **out, const mrc_allocator *alloc) {
  mrc_allocator a;
  mrc_mra *c;
  if (out == NULL) return MRC_ERR_NULL;
  *out = NULL;
  if (m == NULL) return MRC_ERR_NULL;
  mrc__allocator_init(&a, alloc);
  c = (mrc_mra *)mrc__alloc(&a, sizeof *c);
  if (c == NULL) return mrc__fail(mrc__mra_errbuf(m), MRC_ERR_NOMEM, "cloning the device");
  memcpy(c, m, sizeof *c);
  c->alloc = a;
  c->err[0] = '\0';
  *out = c;
  return MRC_OK;
}

void mrc_mra_free(mrc_mra *m) {
  if (m != NULL) {
    mrc_allocator a = m->alloc;
    mrc__free(&a, m);
  }
}

const char *mrc_mra_errmsg(const mrc_mra *m) {
  return m == NULL ? "a required pointer argument is NULL: the device handle" : m->err;
}

/* ---- parameters, voltage, state ------------------------------------------------------------ */

int mrc_mra_set(mrc_mra *m, int key, double value) {
  int rc;
  if (m == NULL) return MRC_ERR_NULL;
  rc = mrc__mra_check_param(m->p, key, value, m->err);
  if (rc != MRC_OK) return rc;
  m->p[key] = value;
  return MRC_OK;
}

int mrc_mra_get(const mrc_mra *m, int key, double *value) {
  if (m == NULL) return MRC_ERR_NULL;
  if (value == NULL) return mrc__fail(mrc__mra_errbuf(m), MRC_ERR_NULL, "mrc_mra_get: value is NULL");
  if (!mrc__mra_key_ok(key)) return mrc__fail(mrc__mra_errbuf(m), MRC_ERR_KEY, "no MRA parameter has key %d", key);
  *value = m->p[key];
  return MRC_OK;
}

int mrc_mra_set_voltage(mrc_mra *m, double volts) {
  if (m == NULL) return MRC_ERR_NULL;
  if (!mrc__finite(volts) || volts < 0.0)
    return mrc__fail(m->err, MRC_ERR_VALUE, "commanded voltage %g V must be finite and >= 0", volts);
  m->volts = volts;
  return MRC_OK;
}

int mrc_mra_get_voltage(const mrc_mra *m, double *volts) {
  if (m == NULL) return MRC_ERR_NULL;
  if (volts == NULL) return mrc__fail(mrc__mra_errbuf(m), MRC_ERR_NULL, "mrc_mra_get_voltage: volts is NULL");
  *volts = m->volts;
  return MRC_OK;
}

int mrc_mra_get_state(const mrc_mra *m, double *state) {
  if (m == NULL) return MRC_ERR_NULL;
  if (state == NULL) return mrc__fail(mrc__mra_errbuf(m), MRC_ERR_NULL, "mrc_mra_get_state: state is NULL");
  memcpy(state, m->s, sizeof m->s);
  return MRC_OK;
}

/* A state array is usable when every entry is finite and the filtered voltage is not negative. */
static int mrc__mra_check_state(const double *s, char *err) {
  static const char *const names[MRC_MRA_STATE_COUNT] = {"y", "z", "u"};
  int i;
  for (i = 0; i < MRC_MRA_STATE_COUNT; ++i)
    if (!mrc__finite(s[i])) return mrc__fail(err, MRC_ERR_VALUE, "state %s = %g is not finite", names[i], s[i]);
  if (s[MRC_MRA_STATE_U] < 0.0)
    return mrc__fail(err, MRC_ERR_VALUE, "state u = %g V (filtered voltage) must be >= 0", s[MRC_MRA_STATE_U]);
  return MRC_OK;
}

int mrc_mra_set_state(mrc_mra *m, const double *state) {
  int rc;
  if (m == NULL) return MRC_ERR_NULL;
  if (state == NULL) return mrc__fail(m->err, MRC_ERR_NULL, "mrc_mra_set_state: state is NULL");
  rc = mrc__mra_check_state(state, m->err);
  if (rc != MRC_OK) return rc;
  memcpy(m->s, state, sizeof m->s);
  m->h_next = 0.0; /* a jump in the state restarts the step-size controller */
  return MRC_OK;
}

int mrc_mra_reset(mrc_mra *m) {
  if (m == NULL) return MRC_ERR_NULL;
  mrc__mra_reset_state(m);
  return MRC_OK;
}

/* ---- model exchange ------------------------------------------------------------------------ */

/* Common checks of the pure evaluations; *s is the state to use. */
static int mrc__mra_eval_args(const mrc_mra *m, const double *state, double d, double ddot, const void *out,
                              const char *fn, const double **s) {
  char *err = mrc__mra_errbuf(m);
  int rc;
  *s = state != NULL ? state : m->s;
  if (out == NULL) return mrc__fail(err, MRC_ERR_NULL, "%s: output pointer is NULL", fn);
  if (!mrc__finite(d)) return mrc__fail(err, MRC_ERR_VALUE, "%s: stroke d = %g m is not finite", fn, d);
  if (!mrc__finite(ddot)) return mrc__fail(err, MRC_ERR_VALUE, "%s: stroke rate ddot = %g m/s is not finite", fn, ddot);
  if (state != NULL && (rc = mrc__mra_check_state(state, err)) != MRC_OK) return rc;
  return MRC_OK;
}

int mrc_mra_affine(const mrc_mra *m, const double *state, double d, double *f0, double *c) {
  const double *s;
  int rc;
  if (m == NULL) return MRC_ERR_NULL;
  if (c == NULL) return mrc__fail(mrc__mra_errbuf(m), MRC_ERR_NULL, "mrc_mra_affine: c is NULL");
  rc = mrc__mra_eval_args(m, state, d, 0.0, f0, "mrc_mra_affine", &s);
  if (rc != MRC_OK) return rc;
  mrc__mra_affine(m->p, s, d, f0, c);
  return MRC_OK;
}

int mrc_mra_force(const mrc_mra *m, const double *state, double d, double ddot, double *force) {
  const double *s;
  double f0, c;
  int rc;
  if (m == NULL) return MRC_ERR_NULL;
  rc = mrc__mra_eval_args(m, state, d, ddot, force, "mrc_mra_force", &s);
  if (rc != MRC_OK) return rc;
  mrc__mra_affine(m->p, s, d, &f0, &c);
  *force = f0 + c * ddot;
  return MRC_OK;
}

int mrc_mra_derivs(const mrc_mra *m, const double *state, double d, double ddot, double *dstate) {
  const double *s;
  int rc;
  if (m == NULL) return MRC_ERR_NULL;
  rc = mrc__mra_eval_args(m, state, d, ddot, dstate, "mrc_mra_derivs", &s);
  if (rc != MRC_OK) return rc;
  mrc__mra_derivs(m->p, s, d, ddot, m->volts, dstate);
  return MRC_OK;
}

/* ---- co-simulation ------------------------------------------------------------------------- */

int mrc_mra_set_interp(mrc_mra *m, int interp) {
  if (m == NULL) return MRC_ERR_NULL;
  if (interp != MRC_INTERP_HERMITE && interp != MRC_INTERP_LINEAR)
    return mrc__fail(m->err, MRC_ERR_KEY, "stroke interpolation %d is neither MRC_INTERP_HERMITE (0) nor "
                                          "MRC_INTERP_LINEAR (1)", interp);
  m->interp = interp;
  return MRC_OK;
}

int mrc_mra_get_interp(const mrc_mra *m, int *interp) {
  if (m == NULL || interp == NULL) return MRC_ERR_NULL;
  *interp = m->interp;
  return MRC_OK;
}

int mrc_mra_set_stroke(mrc_mra *m, double d, double ddot) {
  if (m == NULL) return MRC_ERR_NULL;
  if (!mrc__finite(d)) return mrc__fail(m->err, MRC_ERR_VALUE, "stroke d = %g m is not finite", d);
  if (!mrc__finite(ddot)) return mrc__fail(m->err, MRC_ERR_VALUE, "stroke rate ddot = %g m/s is not finite", ddot);
  m->d = d;
  m->ddot = ddot;
  return MRC_OK;
}

int mrc_mra_time(const mrc_mra *m, double *t) {
  if (m == NULL) return MRC_ERR_NULL;
  if (t == NULL) return mrc__fail(mrc__mra_errbuf(m), MRC_ERR_NULL, "mrc_mra_time: t is NULL");
  *t = m->t;
  return MRC_OK;
}

int mrc_mra_energy(const mrc_mra *m, double *joules) {
  if (m == NULL) return MRC_ERR_NULL;
  if (joules == NULL) return mrc__fail(mrc__mra_errbuf(m), MRC_ERR_NULL, "mrc_mra_energy: joules is NULL");
  *joules = m->energy;
  return MRC_OK;
}

int mrc_mra_get_stroke(const mrc_mra *m, double *d, double *ddot) {
  if (m == NULL) return MRC_ERR_NULL;
  if (d == NULL || ddot == NULL)
    return mrc__fail(mrc__mra_errbuf(m), MRC_ERR_NULL, "mrc_mra_get_stroke: d or ddot is NULL");
  *d = m->d;
  *ddot = m->ddot;
  return MRC_OK;
}

int mrc_mra_stat(const mrc_mra *m, int key, int64_t *value) {
  if (m == NULL) return MRC_ERR_NULL;
  if (value == NULL) return mrc__fail(mrc__mra_errbuf(m), MRC_ERR_NULL, "mrc_mra_stat: value is NULL");
  switch (key) {
  case MRC_STAT_STEPS: *value = m->n_steps; break;
  case MRC_STAT_ACCEPTED: *value = m->n_steps - m->n_rejected; break;
  case MRC_STAT_REJECTED: *value = m->n_rejected; break;
  case MRC_STAT_RHS_CALLS: *value = m->n_rhs; break;
  default: return mrc__fail(mrc__mra_errbuf(m), MRC_ERR_KEY, "no statistic has key %d", key);
  }
  return MRC_OK;
}

/* The stroke inside one host step, as a function of the local time tau in [0, dt]. */
typedef struct mrc__stroke_path {
  double d0, v0; /* stroke and rate at tau = 0 */
  double a2, a3; /* d = d0 + v0 tau + a2 tau^2 + a3 tau^3 (both 0 for linear; v0 is then the slope) */
} mrc__stroke_path;

static void mrc__path_init(mrc__stroke_path *path, int interp, double dt, double d0, double v0, double d1,
                           double v1) {
  const double slope = (d1 - d0) / dt;
  path->d0 = d0;
  if (interp == MRC_INTERP_LINEAR) {
    path->v0 = slope;
    path->a2 = 0.0;
    path->a3 = 0.0;
  } else {
    path->v0 = v0;
    path->a2 = (3.0 * slope - 2.0 * v0 - v1) / dt;
    path->a3 = (v0 + v1 - 2.0 * slope) / (dt * dt);
  }
}

static void mrc__path_eval(const mrc__stroke_path *path, double tau, double *d, double *ddot, double *dddot) {
  *d = path->d0 + tau * (path->v0 + tau * (path->a2 + tau * path->a3));
  *ddot = path->v0 + tau * (2.0 * path->a2 + 3.0 * tau * path->a3);
  *dddot = 2.0 * path->a2 + 6.0 * tau * path->a3;
}

/* Right-hand side of Y = (y, z, u, E): the kernel's (ydot, zdot, udot) and dE/dt = F*ddot, with F
 * from eq 1 (c1*ydot + k1*(d - x0), identical to f0 + c*ddot). */
static void mrc__mra_rhs(const mrc_mra *m, const mrc__stroke_path *path, double tau, const double *Y,
                           double *f) {
  double d, ddot, dddot, alpha, c0, c1;
  mrc__path_eval(path, tau, &d, &ddot, &dddot);
  mrc__mra_derivs(m->p, Y, d, ddot, m->volts, f);
  mrc__mra_coefs(m->p, Y[MRC_MRA_STATE_U], &alpha, &c0, &c1);
  f[3] = (c1 * f[MRC_MRA_STATE_Y] + m->p[MRC_MRA_K1] * (d - m->p[MRC_MRA_X0])) * ddot;
}

/* Analytic Jacobian of the right-hand side with respect to (y, z, u) (rows y, z, u, E; the E
 * column is zero), and the explicit time derivative ft along the stroke. The kink of |w| at
 * w = 0 is resolved with sign(0) = 0. */
static void mrc__mra_jacobian(const mrc_mra *m, const mrc__stroke_path *path, double tau, const double *Y,
                              double J[4][3], double ft[4]) {
  const double *p = m->p;
  const double y = Y[MRC_MRA_STATE_Y], z = Y[MRC_MRA_STATE_Z], u = Y[MRC_MRA_STATE_U];
  const double k0 = p[MRC_MRA_K0], k1 = p[MRC_MRA_K1], n = p[MRC_MRA_N];
  const double gam = p[MRC_MRA_GAMMA], bet = p[MRC_MRA_BETA];
  double d, ddot, dddot, alpha, c0, c1;
  mrc__path_eval(path, tau, &d, &ddot, &dddot);
  mrc__mra_coefs(p, u, &alpha, &c0, &c1);
  {
    const double inv = 1.0 / (c0 + c1);
    const double g = (alpha * z + c0 * ddot + k0 * (d - y)) * inv; /* ydot, eq 2 */
    const double w = ddot - g;
    const double az = fabs(z);
    const double zn1 = mrc__mra_zpow(az, n), zn = az * zn1;
    const double sw = (w > 0.0) - (w < 0.0), sz = (z > 0.0) - (z < 0.0);
    const double h_w = p[MRC_MRA_A] - gam * sw * z * zn1 - bet * zn; /* d zdot / d w */
    const double h_z = -n * zn1 * (gam * fabs(w) + bet * w * sz);    /* d zdot / d z at fixed w */
    const double g_y = -k0 * inv, g_z = alpha * inv;
    const double g_u = (p[MRC_MRA_ALPHA_B] * z + p[MRC_MRA_C0B] * ddot - g * (p[MRC_MRA_C0B] + p[MRC_MRA_C1B])) * inv;
    const double F = c1 * g + k1 * (d - p[MRC_MRA_X0]);
    const double g_t = (k0 * ddot + c0 * dddot) * inv;
    const double F_t = c1 * g_t + k1 * ddot;
    J[0][0] = g_y;
    J[0][1] = g_z;
    J[0][2] = g_u;
    J[1][0] = -h_w * g_y;
    J[1][1] = h_z - h_w * g_z;
    J[1][2] = -h_w * g_u;
    J[2][0] = 0.0;
    J[2][1] = 0.0;
    J[2][2] = -p[MRC_MRA_ETA];
    J[3][0] = c1 * g_y * ddot;
    J[3][1] = c1 * g_z * ddot;
    J[3][2] = (c1 * g_u + p[MRC_MRA_C1B] * g) * ddot;
    ft[0] = g_t;
    ft[1] = h_w * (dddot - g_t);
    ft[2] = 0.0;
    ft[3] = F_t * ddot + F * dddot;
  }
}

/* RODAS coefficients (Hairer and Wanner's set, order 4 with embedded order 3) in the transformed
 * variables U_i: (1/(h*gamma) - J) U_i = f(t + c_i h, Y + sum_j a_ij U_j) + sum_j (c_ij/h) U_j
 * + h*d_i*ft. Stage 5 is the embedded solution's argument; Y1 = Y + sum a_5j U_j + U_5 + U_6. */
static const double mrc__ro_gamma = 0.25;
static const double mrc__ro_c[6] = {0.0, 0.386, 0.21, 0.63, 1.0, 1.0};
static const double mrc__ro_d[6] = {0.25, -0.1043, 0.1035, -0.3620000000000023e-01, 0.0, 0.0};
static const double mrc__ro_a[5][4] = {
    {0.0, 0.0, 0.0, 0.0},
    {0.1544000000000000e+01, 0.0, 0.0, 0.0},
    {0.9466785280815826e+00, 0.2557011698983284e+00, 0.0, 0.0},
    {0.3314825187068521e+01, 0.2896124015972201e+01, 0.9986419139977817e+00, 0.0},
    {0.1221224509226641e+01, 0.6019134481288629e+01, 0.1253708332932087e+02, -0.6878860361058950e+00},
};
static const double mrc__ro_cc[6][5] = {
    {0.0, 0.0, 0.0, 0.0, 0.0},
    {-0.5668800000000000e+01, 0.0, 0.0, 0.0, 0.0},
    {-0.2430093356833875e+01, -0.2063599157091915e+00, 0.0, 0.0, 0.0},
    {-0.1073529058151375e+00, -0.9594562251023355e+01, -0.2047028614809616e+02, 0.0, 0.0},
    {0.7496443313967647e+01, -0.1024680431464352e+02, -0.3399990352819905e+02, 0.1170890893206160e+02, 0.0},
    {0.8083246795921522e+01, -0.7981132988064893e+01, -0.3152159432874371e+02, 0.1631930543123136e+02,
     -0.6058818238834054e+01},
};

/* The stage matrix sigma*I - J, factorised through its structure. */
typedef struct mrc__stage_matrix {
  double sigma;                /* 1/(h*gamma) */
  double J[4][3];
  double m11, m12, m21, m22;   /* the (y, z) block of sigma*I - J */
  double inv_det, inv_u;
} mrc__stage_matrix;

static int mrc__stage_factor(mrc__stage_matrix *s) {
  const double det_scale = fabs(s->m11 * s->m22) + fabs(s->m12 * s->m21);
  const double det = s->m11 * s->m22 - s->m12 * s->m21;
  if (!(fabs(det) > 1e-14 * det_scale) || !mrc__finite(det)) return 1;
  s->inv_det = 1.0 / det;
  s->inv_u = 1.0 / (s->sigma - s->J[2][2]);
  return 0;
}

/* Solves (sigma*I - J) x = r in place. */
static void mrc__stage_solve(const mrc__stage_matrix *s, double *r) {
  const double xu = r[2] * s->inv_u;
  const double ry = r[0] + s->J[0][2] * xu, rz = r[1] + s->J[1][2] * xu;
  const double xy = (s->m22 * ry - s->m12 * rz) * s->inv_det;
  const double xz = (s->m11 * rz - s->m21 * ry) * s->inv_det;
  r[0] = xy;
  r[1] = xz;
  r[2] = xu;
  r[3] = (r[3] + s->J[3][0] * xy + s->J[3][1] * xz + s->J[3][2] * xu) / s->sigma;
}

/* Absolute tolerances of (y, z, u, E) from the device's physical scales. */
static void mrc__mra_atol(const mrc_mra *m, double *atol) {
  const double *p = m->p;
  const double bg = p[MRC_MRA_BETA] + p[MRC_MRA_GAMMA];
  const double umax = m->volts > m->s[MRC_MRA_STATE_U] ? m->volts : m->s[MRC_MRA_STATE_U];
  double zmax = 1e-3, fs;
  if (bg > 0.0 && p[MRC_MRA_A] > 0.0) zmax = pow(p[MRC_MRA_A] / bg, 1.0 / p[MRC_MRA_N]);
  if (!(zmax > 0.0) || !mrc__finite(zmax)) zmax = 1e-3;
  fs = (p[MRC_MRA_ALPHA_A] + p[MRC_MRA_ALPHA_B] * umax) * zmax + (p[MRC_MRA_K0] + p[MRC_MRA_K1]) * zmax;
  if (!(fs > 0.0)) fs = 1.0;
  atol[0] = MRC__MRA_TOL * zmax;
  atol[1] = MRC__MRA_TOL * zmax;
  atol[2] = MRC__MRA_TOL * 1.0;
  atol[3] = MRC__MRA_TOL * fs * zmax;
}

/* Error of a step in the weighted max norm (components scaled by atol_i + rtol*max|Y_i|); inf if
 * anything is not finite. E_base is the energy before the host step, so that E is judged
 * relative to the total absorbed energy. */
static double mrc__err_norm(const double *Y0, const double *Y1, const double *e, const double *atol,
                            double E_base) {
  double err = 0.0;
  int i;
  for (i = 0; i < 4; ++i) {
    double a0 = fabs(Y0[i]), a1 = fabs(Y1[i]), sc, r;
    if (i == 3) {
      a0 = fabs(Y0[i] + E_base);
      a1 = fabs(Y1[i] + E_base);
    }
    sc = atol[i] + MRC__MRA_TOL * (a0 > a1 ? a0 : a1);
    r = fabs(e[i]) / sc;
    if (!mrc__finite(Y1[i]) || !mrc__finite(r)) return INFINITY;
    if (r > err) err = r;
  }
  return err;
}

/* One RODAS step of size h from (tau, Y0). Writes Y1 and the weighted error estimate *err.
 * Returns 0, or 1 if the stage matrix was singular (the step is then retried smaller). */
static int mrc__rodas_step(mrc_mra *m, const mrc__stroke_path *path, double tau, const double *Y0, double h,
                           const double *atol, double E_base, double *Y1, double *err) {
  mrc__stage_matrix S;
  double ft[4], U[6][4], arg[4], f[4];
  int i, j, k;
  mrc__mra_jacobian(m, path, tau, Y0, S.J, ft);
  S.sigma = 1.0 / (h * mrc__ro_gamma);
  S.m11 = S.sigma - S.J[0][0];
  S.m12 = -S.J[0][1];
  S.m21 = -S.J[1][0];
  S.m22 = S.sigma - S.J[1][1];
  if (mrc__stage_factor(&S) != 0) return 1;
  memcpy(arg, Y0, sizeof arg);
  for (i = 0; i < 6; ++i) {
    if (i > 0 && i < 5) {
      for (k = 0; k < 4; ++k) {
        double acc = Y0[k];
        for (j = 0; j < i; ++j) acc += mrc__ro_a[i][j] * U[j][k];
        arg[k] = acc;
      }
    } else if (i == 5) {
      for (k = 0; k < 4; ++k) arg[k] += U[4][k]; /* the embedded (order 3) solution */
    }
    mrc__mra_rhs(m, path, tau + mrc__ro_c[i] * h, arg, f);
    for (k = 0; k < 4; ++k) {
      double acc = f[k] + h * mrc__ro_d[i] * ft[k];
      for (j = 0; j < i; ++j) acc += mrc__ro_cc[i][j] / h * U[j][k];
      U[i][k] = acc;
    }
    mrc__stage_solve(&S, U[i]);
  }
  m->n_rhs += 6;
  for (k = 0; k < 4; ++k) Y1[k] = arg[k] + U[5][k];
  *err = mrc__err_norm(Y0, Y1, U[5], atol, E_base);
  return 0;
}

int mrc_mra_advance(mrc_mra *m, double dt, double d, double ddot, double *force) {
  mrc__stroke_path path;
  double Y[4], Y1[4], atol[4];
  double tau = 0.0, h, h_carry, hmin;
  int64_t steps = 0, rejected = 0;
  int last_rejected = 0;
  if (m == NULL) return MRC_ERR_NULL;
  if (!mrc__finite(dt) || !(dt > 0.0))
    return mrc__fail(m->err, MRC_ERR_ARG, "host step dt = %g s must be finite and > 0", dt);
  if (!mrc__finite(d)) return mrc__fail(m->err, MRC_ERR_VALUE, "stroke d = %g m at the step's end is not finite", d);
  if (!mrc__finite(ddot))
    return mrc__fail(m->err, MRC_ERR_VALUE, "stroke rate ddot = %g m/s at the step's end is not finite", ddot);
  mrc__path_init(&path, m->interp, dt, m->d, m->ddot, d, ddot);
  memcpy(Y, m->s, sizeof m->s);
  Y[3] = 0.0;
  mrc__mra_atol(m, atol);
  hmin = 64.0 * DBL_EPSILON * dt;

  h = m->h_next;
  if (!(h > 0.0)) {
    /* No step to carry: Hairer, Norsett and Wanner's first guess 0.01*|Y|/|f| in the weighted
     * norm (a too large guess only costs rejections). */
    double f[4], ny = 0.0, nf = 0.0;
    int k;
    mrc__mra_rhs(m, &path, 0.0, Y, f);
    m->n_rhs += 1;
    for (k = 0; k < 4; ++k) {
      const double sc = atol[k] + MRC__MRA_TOL * fabs(Y[k]);
      if (fabs(Y[k]) / sc > ny) ny = fabs(Y[k]) / sc;
      if (fabs(f[k]) / sc > nf) nf = fabs(f[k]) / sc;
    }
    h = (ny > 1e-5 && nf > 1e-5) ? 0.01 * ny / nf : 1e-6 * dt;
  }
  h_carry = h;

  while (tau < dt) {
    const double remaining = dt - tau;
    const int truncated = h >= remaining * (1.0 - 1e-12);
    const double h_try = truncated ? remaining : h;
    double err, fac;
    if (++steps > MRC__MRA_MAX_STEPS) {
      m->n_steps += steps;
      m->n_rejected += rejected;
      return mrc__fail(m->err, MRC_ERR_CONVERGENCE,
                       "more than %d internal steps in one host step (dt = %g s, at t = %g s)",
                       MRC__MRA_MAX_STEPS, dt, m->t + tau);
    }
    if (mrc__rodas_step(m, &path, tau, Y, h_try, atol, m->energy, Y1, &err) != 0) err = INFINITY;
    if (!(err <= 1.0)) {
      ++rejected;
      last_rejected = 1;
      fac = mrc__finite(err) ? 0.9 * pow(err, -0.25) : 0.1;
      h = h_try * (fac > 0.1 ? fac : 0.1);
      if (h < hmin) {
        m->n_steps += steps;
        m->n_rejected += rejected;
        return mrc__fail(m->err, MRC_ERR_CONVERGENCE,
                         "internal step fell below %g s at t = %g s (dt = %g s): the Bouc-Wen state "
                         "cannot be integrated to tolerance",
                         hmin, m->t + tau, dt);
      }
      continue;
    }
    /* Next step from the error estimate; a step shortened to the host step's end keeps the
     * planned size unless its own estimate asks for less. */
    fac = err > 0.0 ? 0.9 * pow(err, -0.25) : 5.0;
    if (fac < 0.2) fac = 0.2;
    if (truncated) {
      const double h_est = h_try * fac;
      h_carry = h_est < h ? h_est : h;
      tau = dt;
    } else {
      if (fac > 5.0) fac = 5.0;
      if (last_rejected && fac > 1.0) fac = 1.0;
      h = h_try * fac;
      h_carry = h;
      tau += h_try;
    }
    last_rejected = 0;
    memcpy(Y, Y1, sizeof Y);
  }

  /* Commit. */
  {
    double f0, c, rate_end = ddot;
    if (m->interp == MRC_INTERP_LINEAR) rate_end = (d - m->d) / dt;
    memcpy(m->s, Y, sizeof m->s);
    m->energy += Y[3];
    m->t += dt;
    m->d = d;
    m->ddot = ddot;
    m->h_next = h_carry;
    m->n_steps += steps;
    m->n_rejected += rejected;
    if (force != NULL) {
      mrc__mra_affine(m->p, m->s, d, &f0, &c);
      *force = f0 + c * rate_end;
    }
  }
  return MRC_OK;
}
