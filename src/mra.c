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
 * Y = (y, z, u, E), E the absorbed energy (dE/dt = F*ddot, a quadrature carried as a fourth
 * component), with the library's Rosenbrock method (MRC_METHOD_RODAS, rodas.c: Hairer and
 * Wanner's RODAS, order 4 with an embedded order 3, stiffly accurate and L-stable, so the fast
 * Bouc-Wen mode is damped in one step however large the step), through an mrc_ode the device owns
 * inside its own allocation and restarts at every host step. Rosenbrock methods need the exact
 * Jacobian: it is analytic here and given through mrc_ode_set_jacobian, with the structure
 *     [ Jyy Jyz Jyu 0 ]     udot depends on u alone, and E on nothing of itself.
 *     [ Jzy Jzz Jzu 0 ]
 *     [  0   0  -eta 0 ]
 *     [ JEy JEz JEu 0 ]
 * The stroke d(t) is a known function inside the step (cubic Hermite through (d, ddot) at both
 * ends, or linear), so the explicit time dependence enters exactly through the df/dt term of the
 * non-autonomous Rosenbrock formulation, computed analytically from the stroke's acceleration.
 * Error control: each component i is measured against atol_i + rtol*|Y_i| (for E, |Y_i| is the
 * total absorbed energy) with rtol = MRC__MRA_TOL and atol_i = MRC__MRA_TOL times a physical
 * scale s_i: the saturation amplitude z_max = (A/(beta+gamma))^(1/n) for y and z, 1 V for u, and
 * F_s*z_max for E, with F_s = (alpha(u) + k0 + k1)*z_max the force scale of the hysteresis and the
 * springs (u the larger of the filtered and commanded voltage). The integrator works on Y_i/s_i,
 * for which this is its uniform mixed tolerance, with both tolerances MRC__MRA_TOL/2: its RMS norm
 * over the four components is then at most 1 only if every component's error is within its own
 * tolerance (the max-norm test of the first version of this device). The step-size controller is
 * the integrator's (docs/numerics.md); steps never cross the end of the host step, and the size
 * the controller proposes at the end of one host step starts the next one. Where the relative
 * rate w = xdot - ydot changes sign, the right-hand side has a kink (|w|) that costs the method
 * its order locally; the error control shortens the steps around it. Cutting steps at the
 * estimated crossing was tried and measured to change neither the accuracy nor the number of steps
 * (the fast z transient that follows a reversal already holds the steps short there), so it is not
 * done. The integrator works on its own copy of the state: a failure (step-size underflow, too
 * many steps, a non-finite value) leaves the device as it was. Nothing allocates. */
#include "internal.h"
#include "mra_jac.h"
#include "ode_impl.h"

#include <float.h>
#include <string.h>

/* Relative tolerance of the internal integration (and absolute, in units of each component's
 * physical scale), per component. The embedded order-3 estimate overstates the order-4 error by
 * two orders of magnitude here; measured against a fixed-step reference (docs/mra.md) the force
 * stays within 1e-9 of its peak and the energy within 1e-11 at host steps from 1e-6 to 1e-2 s. */
#define MRC__MRA_TOL 1e-10
/* The shortest host step mrc_mra_advance accepts, s (documented in the header): a millionth of the
 * fastest Bouc-Wen time scale, and far above the steps whose stroke interpolation overflows. */
#define MRC__MRA_DT_MIN 1e-15
/* Internal step attempts allowed in one host step before the call fails (documented in the header).
 * A host step of 1e-6 to 1 s along a stroke of up to 10 m/s takes at most about 2,300 (measured
 * with sinusoidal strokes of 1 to 30 Hz, the first step after a reset included); 20,000 leaves a
 * margin of 9 and bounds a hopeless host step (50,000 s of a cubic stroke path) to about 0.02 s
 * of processor time (0.25 s under AddressSanitizer) instead of the 0.8 s that a million took. */
#define MRC__MRA_MAX_STEPS 20000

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

/* The integrator of mrc_mra_advance lives in the device's own allocation, after the struct at an
 * offset rounded up to 16 bytes (the block is aligned for double, and so the integrator is). */
#define MRC__MRA_ODE_OFFSET ((sizeof(mrc_mra) + 15u) / 16u * 16u)

static int mrc__mra_ode_jac(double tau, const double *Yh, const double *fh, double *dfdy, double *dfdt, void *user);

static void mrc__mra_ode_options(mrc_ode_options *o) {
  mrc_ode_options_init(o, sizeof *o);
  o->method = MRC_METHOD_RODAS;
  o->rtol = 0.5 * MRC__MRA_TOL; /* RMS over 4 components <= 1 => each within MRC__MRA_TOL */
  o->atol = 0.5 * MRC__MRA_TOL;
  o->max_steps = MRC__MRA_MAX_STEPS;
}

/* A zeroed block holding a device and its integrator; NULL if out of memory. */
static mrc_mra *mrc__mra_alloc(const mrc_allocator *a) {
  mrc_ode_options o;
  size_t ode_bytes = 0;
  mrc__mra_ode_options(&o);
  if (mrc__ode_footprint(4, &o, &ode_bytes, NULL) != MRC_OK) return NULL;
  return (mrc_mra *)mrc__calloc(a, 1, MRC__MRA_ODE_OFFSET + ode_bytes);
}

/* Lays the integrator out in the block of device m, with the analytic Jacobian. */
static void mrc__mra_attach_ode(mrc_mra *m) {
  mrc_ode_options o;
  mrc__mra_ode_options(&o);
  m->ode = mrc__ode_place((char *)m + MRC__MRA_ODE_OFFSET, 4, &o);
  mrc_ode_set_jacobian(m->ode, mrc__mra_ode_jac, m);
}

int mrc_mra_create(mrc_mra **out, const mrc_allocator *alloc) {
  mrc_allocator a;
  mrc_mra *m;
  if (out == NULL) return MRC_ERR_NULL;
  *out = NULL;
  if (mrc__allocator_init(&a, alloc) != MRC_OK) return MRC_ERR_ARG;
  m = mrc__mra_alloc(&a);
  if (m == NULL) return MRC_ERR_NOMEM;
  m->alloc = a;
  memcpy(m->p, mrc__mra_defaults, sizeof m->p);
  m->volts = 0.0;
  m->interp = MRC_INTERP_HERMITE;
  m->err[0] = '\0';
  mrc__mra_reset_state(m);
  mrc__mra_attach_ode(m);
  *out = m;
  return MRC_OK;
}

int mrc_mra_clone(const mrc_mra *m, mrc_mra **out, const mrc_allocator *alloc) {
  mrc_allocator a;
  mrc_mra *c;
  if (out == NULL) return MRC_ERR_NULL;
  *out = NULL;
  if (m == NULL) return MRC_ERR_NULL;
  if (mrc__allocator_init(&a, alloc) != MRC_OK)
    return mrc__fail(mrc__mra_errbuf(m), MRC_ERR_ARG, "allocator has one of alloc and free without the other");
  c = mrc__mra_alloc(&a);
  if (c == NULL) return mrc__fail(mrc__mra_errbuf(m), MRC_ERR_NOMEM, "cloning the device");
  /* The device's fields, not its integrator: between host steps the integrator holds nothing the
   * next step uses (it restarts from the device's state and carried step size). */
  memcpy(c, m, sizeof *c);
  c->alloc = a;
  c->err[0] = '\0';
  mrc__mra_attach_ode(c);
  *out = c;
  return MRC_OK;
}

void mrc_mra_free(mrc_mra *m) {
  if (m != NULL) {
    mrc_allocator a = m->alloc;
    mrc__free(&a, m); /* the integrator goes with the block */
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
int mrc__mra_check_state(const double *s, const char *who, char *err) {
  static const char *const names[MRC_MRA_STATE_COUNT] = {"y", "z", "u"};
  int i;
  for (i = 0; i < MRC_MRA_STATE_COUNT; ++i)
    if (!mrc__finite(s[i]))
      return mrc__fail(err, MRC_ERR_VALUE, "%sstate %s = %g is not finite", who, names[i], s[i]);
  if (s[MRC_MRA_STATE_U] < 0.0)
    return mrc__fail(err, MRC_ERR_VALUE, "%sstate u = %g V (filtered voltage) must be >= 0", who,
                     s[MRC_MRA_STATE_U]);
  return MRC_OK;
}

int mrc_mra_set_state(mrc_mra *m, const double *state) {
  int rc;
  if (m == NULL) return MRC_ERR_NULL;
  if (state == NULL) return mrc__fail(m->err, MRC_ERR_NULL, "mrc_mra_set_state: state is NULL");
  rc = mrc__mra_check_state(state, "", m->err);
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
  if (state != NULL && (rc = mrc__mra_check_state(state, "", err)) != MRC_OK) return rc;
  return MRC_OK;
}

/* Finite inputs can still overflow (a parameter near DBL_MAX): an evaluation that is not finite
 * is an error, never a silent inf or NaN. */
static int mrc__mra_overflow(const mrc_mra *m, const char *fn, const char *what, double value, double d, double ddot) {
  return mrc__fail(mrc__mra_errbuf(m), MRC_ERR_VALUE,
                   "%s: %s = %g at d = %g m, ddot = %g m/s is not finite (the parameters or the state overflow)", fn,
                   what, value, d, ddot);
}

int mrc_mra_affine(const mrc_mra *m, const double *state, double d, double *f0, double *c) {
  const double *s;
  double f0v, cv;
  int rc;
  if (m == NULL) return MRC_ERR_NULL;
  if (c == NULL) return mrc__fail(mrc__mra_errbuf(m), MRC_ERR_NULL, "mrc_mra_affine: c is NULL");
  rc = mrc__mra_eval_args(m, state, d, 0.0, f0, "mrc_mra_affine", &s);
  if (rc != MRC_OK) return rc;
  mrc__mra_affine(m->p, s, d, &f0v, &cv);
  if (!mrc__finite(f0v)) return mrc__mra_overflow(m, "mrc_mra_affine", "f0", f0v, d, 0.0);
  if (!mrc__finite(cv)) return mrc__mra_overflow(m, "mrc_mra_affine", "c", cv, d, 0.0);
  *f0 = f0v;
  *c = cv;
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
  if (!mrc__finite(f0 + c * ddot)) return mrc__mra_overflow(m, "mrc_mra_force", "F", f0 + c * ddot, d, ddot);
  *force = f0 + c * ddot;
  return MRC_OK;
}

int mrc_mra_derivs(const mrc_mra *m, const double *state, double d, double ddot, double *dstate) {
  static const char *const names[MRC_MRA_STATE_COUNT] = {"ydot", "zdot", "udot"};
  const double *s;
  double ds[MRC_MRA_STATE_COUNT];
  int rc, i;
  if (m == NULL) return MRC_ERR_NULL;
  rc = mrc__mra_eval_args(m, state, d, ddot, dstate, "mrc_mra_derivs", &s);
  if (rc != MRC_OK) return rc;
  mrc__mra_derivs(m->p, s, d, ddot, m->volts, ds);
  for (i = 0; i < MRC_MRA_STATE_COUNT; ++i)
    if (!mrc__finite(ds[i])) return mrc__mra_overflow(m, "mrc_mra_derivs", names[i], ds[i], d, ddot);
  memcpy(dstate, ds, sizeof ds);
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
  if (key < 0 || key >= MRC_STAT_COUNT) return mrc__fail(mrc__mra_errbuf(m), MRC_ERR_KEY, "no statistic has key %d", key);
  *value = m->stat[key];
  return MRC_OK;
}

/* The stroke inside one host step, as a function of the local time tau in [0, dt]:
 * d = path[0] + path[1] tau + path[2] tau^2 + path[3] tau^3 (path[2] = path[3] = 0 for linear;
 * path[1] is then the slope). */
static void mrc__path_init(mrc_mra *m, double dt, double d1, double v1) {
  double *path = m->path;
  const double d0 = m->d, v0 = m->ddot, slope = (d1 - d0) / dt;
  path[0] = d0;
  if (m->interp == MRC_INTERP_LINEAR) {
    path[1] = slope;
    path[2] = 0.0;
    path[3] = 0.0;
  } else {
    path[1] = v0;
    path[2] = (3.0 * slope - 2.0 * v0 - v1) / dt;
    path[3] = (v0 + v1 - 2.0 * slope) / (dt * dt);
  }
}

static void mrc__path_eval(const double *path, double tau, double *d, double *ddot, double *dddot) {
  *d = path[0] + tau * (path[1] + tau * (path[2] + tau * path[3]));
  *ddot = path[1] + tau * (2.0 * path[2] + 3.0 * tau * path[3]);
  *dddot = 2.0 * path[2] + 6.0 * tau * path[3];
}

/* Right-hand side of Y = (y, z, u, E): the kernel's (ydot, zdot, udot) and dE/dt = F*ddot, with F
 * from eq 1 (c1*ydot + k1*(d - x0), identical to f0 + c*ddot). */
static void mrc__mra_rhs(const mrc_mra *m, double tau, const double *Y, double *f) {
  double d, ddot, dddot, alpha, c0, c1;
  mrc__path_eval(m->path, tau, &d, &ddot, &dddot);
  mrc__mra_derivs(m->p, Y, d, ddot, m->volts, f);
  mrc__mra_coefs(m->p, Y[MRC_MRA_STATE_U], &alpha, &c0, &c1);
  f[3] = (c1 * f[MRC_MRA_STATE_Y] + m->p[MRC_MRA_K1] * (d - m->p[MRC_MRA_X0])) * ddot;
}

/* Analytic Jacobian of the right-hand side with respect to (y, z, u) (rows y, z, u, E; the E
 * column is zero), and the explicit time derivative ft along the stroke. The kink of |w| at
 * w = 0 is resolved with sign(0) = 0. */
static void mrc__mra_jacobian(const mrc_mra *m, double tau, const double *Y, double J[4][3], double ft[4]) {
  const double *p = m->p;
  const double y = Y[MRC_MRA_STATE_Y], z = Y[MRC_MRA_STATE_Z], u = Y[MRC_MRA_STATE_U];
  const double k0 = p[MRC_MRA_K0], k1 = p[MRC_MRA_K1], n = p[MRC_MRA_N];
  const double gam = p[MRC_MRA_GAMMA], bet = p[MRC_MRA_BETA];
  double d, ddot, dddot, alpha, c0, c1;
  mrc__path_eval(m->path, tau, &d, &ddot, &dddot);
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

/* The integrator's view: Yh_i = Y_i / scale_i, local time tau. */
static int mrc__mra_ode_rhs(double tau, const double *Yh, double *fh, void *user) {
  const mrc_mra *m = (const mrc_mra *)user;
  double Y[4], f[4];
  int i;
  for (i = 0; i < 4; ++i) Y[i] = Yh[i] * m->scale[i];
  mrc__mra_rhs(m, tau, Y, f);
  for (i = 0; i < 4; ++i) fh[i] = f[i] / m->scale[i];
  return 0;
}

/* d(Yh_i)'/d(Yh_j) = J_ij s_j / s_i; the E column stays 0 (dfdy arrives zeroed). */
static int mrc__mra_ode_jac(double tau, const double *Yh, const double *fh, double *dfdy, double *dfdt, void *user) {
  const mrc_mra *m = (const mrc_mra *)user;
  const double *s = m->scale;
  double Y[4], J[4][3], ft[4];
  int i, j;
  (void)fh;
  for (i = 0; i < 4; ++i) Y[i] = Yh[i] * s[i];
  mrc__mra_jacobian(m, tau, Y, J, ft);
  for (i = 0; i < 4; ++i) {
    for (j = 0; j < 3; ++j) dfdy[4 * i + j] = J[i][j] * s[j] / s[i];
    dfdt[i] = ft[i] / s[i];
  }
  return 0;
}

/* Physical scales of (y, z, u, E), see the top of this file. */
static void mrc__mra_scales(mrc_mra *m) {
  const double *p = m->p;
  const double bg = p[MRC_MRA_BETA] + p[MRC_MRA_GAMMA];
  const double umax = m->volts > m->s[MRC_MRA_STATE_U] ? m->volts : m->s[MRC_MRA_STATE_U];
  double zmax = 1e-3, fs;
  if (bg > 0.0 && p[MRC_MRA_A] > 0.0) zmax = pow(p[MRC_MRA_A] / bg, 1.0 / p[MRC_MRA_N]);
  if (!(zmax > 0.0) || !mrc__finite(zmax)) zmax = 1e-3;
  fs = (p[MRC_MRA_ALPHA_A] + p[MRC_MRA_ALPHA_B] * umax) * zmax + (p[MRC_MRA_K0] + p[MRC_MRA_K1]) * zmax;
  if (!(fs > 0.0) || !mrc__finite(fs)) fs = 1.0;
  m->scale[0] = zmax;
  m->scale[1] = zmax;
  m->scale[2] = 1.0;
  m->scale[3] = fs * zmax;
}

/* Adds the integrator's counters of this call to the device's. */
static void mrc__mra_count(mrc_mra *m) {
  int k;
  for (k = 0; k < MRC_STAT_COUNT; ++k) {
    int64_t v = 0;
    mrc_ode_stat(m->ode, k, &v);
    m->stat[k] += v;
  }
}

/* The force at the end of a host step with state s (the rate of the linear stroke is its slope). */
static double mrc__mra_end_force(const mrc_mra *m, const double *s, double dt, double d, double ddot) {
  double f0, c;
  const double rate = m->interp == MRC_INTERP_LINEAR ? (d - m->d) / dt : ddot;
  mrc__mra_affine(m->p, s, d, &f0, &c);
  return f0 + c * rate;
}

/* Refuses a host step that cannot be integrated meaningfully: not finite or not positive, below
 * the floor MRC__MRA_DT_MIN, or so small against the device time that t + dt rounds to t. */
static int mrc__mra_check_step(mrc_mra *m, double dt) {
  if (!mrc__finite(dt) || !(dt > 0.0))
    return mrc__fail(m->err, MRC_ERR_ARG, "host step dt = %g s must be finite and > 0", dt);
  if (dt < MRC__MRA_DT_MIN)
    return mrc__fail(m->err, MRC_ERR_ARG, "host step dt = %g s is below the floor of %g s", dt, MRC__MRA_DT_MIN);
  if (m->t + dt == m->t)
    return mrc__fail(m->err, MRC_ERR_ARG, "host step dt = %g s is lost in the device time t = %.17g s (t + dt == t)",
                     dt, m->t);
  return MRC_OK;
}

int mrc_mra_advance(mrc_mra *m, double dt, double d, double ddot, double *force) {
  double Y[4], f_end, s_end[MRC_MRA_STATE_COUNT];
  int rc, i;
  if (m == NULL) return MRC_ERR_NULL;
  rc = mrc__mra_check_step(m, dt);
  if (rc != MRC_OK) return rc;
  if (!mrc__finite(d)) return mrc__fail(m->err, MRC_ERR_VALUE, "stroke d = %g m at the step's end is not finite", d);
  if (!mrc__finite(ddot))
    return mrc__fail(m->err, MRC_ERR_VALUE, "stroke rate ddot = %g m/s at the step's end is not finite", ddot);
  {
    double f0, c;
    mrc__mra_affine(m->p, m->s, m->d, &f0, &c);
    if (!mrc__finite(f0 + c * m->ddot))
      return mrc__mra_overflow(m, "mrc_mra_advance", "the force at the step's start", f0 + c * m->ddot, m->d, m->ddot);
  }
  mrc__path_init(m, dt, d, ddot);
  mrc__mra_scales(m);
  for (i = 0; i < 3; ++i) Y[i] = m->s[i] / m->scale[i];
  Y[3] = m->energy / m->scale[3];
  /* local time from 0; no step below 64 ulps of the host step */
  rc = mrc__ode_restart(m->ode, mrc__mra_ode_rhs, m, 0.0, Y, m->h_next, 64.0 * DBL_EPSILON * dt);
  if (rc == MRC_OK) rc = mrc_ode_evolve(m->ode, dt, Y);
  mrc__mra_count(m);
  if (rc == MRC_ERR_MAX_STEPS) {
    double tau = 0.0;
    mrc_ode_time(m->ode, &tau);
    return mrc__fail(m->err, MRC_ERR_CONVERGENCE,
                     "the host step dt = %g s from t = %g s needs more than %d internal steps (stopped %g s into it): "
                     "split it into shorter host steps",
                     dt, m->t, MRC__MRA_MAX_STEPS, tau);
  }
  if (rc != MRC_OK) {
    double tau = 0.0;
    mrc_ode_time(m->ode, &tau);
    return mrc__fail(m->err, MRC_ERR_CONVERGENCE,
                     "the Bouc-Wen state could not be integrated over the host step dt = %g s from t = %g s (stopped "
                     "%g s into it): %s",
                     dt, m->t, tau, mrc_ode_errmsg(m->ode));
  }
  for (i = 0; i < 3; ++i) s_end[i] = Y[i] * m->scale[i];
  /* Eq 7 keeps u between its start and the commanded voltage, both >= 0: a state this device
   * produces must be one it accepts, so the last ulps of the integration do not make u negative. */
  if (s_end[MRC_MRA_STATE_U] < 0.0) s_end[MRC_MRA_STATE_U] = 0.0;
  f_end = mrc__mra_end_force(m, s_end, dt, d, ddot);
  if (!mrc__finite(f_end)) return mrc__mra_overflow(m, "mrc_mra_advance", "the force at the step's end", f_end, d, ddot);

  /* Commit. */
  {
    double h_next = 0.0;
    mrc_ode_last_step(m->ode, NULL, NULL, &h_next);
    memcpy(m->s, s_end, sizeof m->s);
    m->energy = Y[3] * m->scale[3];
    m->t += dt;
    m->d = d;
    m->ddot = ddot;
    m->h_next = h_next;
    if (force != NULL) *force = f_end;
  }
  return MRC_OK;
}

/* ---- derivatives of the laws, for the network's analytic Jacobian (net_jac.c) ----------------- */

void mrc__mra_affine_partials(const double *p, const double *s, double d, double *g) {
  double alpha, c0, c1;
  const double y = s[MRC_MRA_STATE_Y], z = s[MRC_MRA_STATE_Z];
  mrc__mra_coefs(p, s[MRC_MRA_STATE_U], &alpha, &c0, &c1);
  {
    const double inv = 1.0 / (c0 + c1), ratio = c1 * inv;
    const double c0b = p[MRC_MRA_C0B], c1b = p[MRC_MRA_C1B];
    /* d(c1/(c0+c1))/du and d(c0 c1/(c0+c1))/du (eqs 5-6 are affine in u) */
    const double dratio = (c1b * c0 - c1 * c0b) * inv * inv;
    const double dc = (c0b * c1 * c1 + c1b * c0 * c0) * inv * inv;
    g[MRC__MRA_DF0_DD] = ratio * p[MRC_MRA_K0] + p[MRC_MRA_K1];
    g[MRC__MRA_DF0_DY] = -ratio * p[MRC_MRA_K0];
    g[MRC__MRA_DF0_DZ] = ratio * alpha;
    g[MRC__MRA_DF0_DU] = dratio * (alpha * z + p[MRC_MRA_K0] * (d - y)) + ratio * p[MRC_MRA_ALPHA_B] * z;
    g[MRC__MRA_DC_DU] = dc;
  }
}

void mrc__mra_derivs_partials(const double *p, const double *s, double d, double ddot, double J[3][5]) {
  double alpha, c0, c1;
  const double y = s[MRC_MRA_STATE_Y], z = s[MRC_MRA_STATE_Z], u = s[MRC_MRA_STATE_U];
  const double n = p[MRC_MRA_N], gam = p[MRC_MRA_GAMMA], bet = p[MRC_MRA_BETA];
  mrc__mra_coefs(p, u, &alpha, &c0, &c1);
  {
    const double inv = 1.0 / (c0 + c1);
    const double ydot = (alpha * z + c0 * ddot + p[MRC_MRA_K0] * (d - y)) * inv;
    const double w = ddot - ydot, az = fabs(z), zn1 = mrc__mra_zpow(az, n);
    const double sw = w > 0.0 ? 1.0 : w < 0.0 ? -1.0 : 0.0, sz = z > 0.0 ? 1.0 : z < 0.0 ? -1.0 : 0.0;
    /* eq 3: zdot = w (A - (gamma sgn(w z) + beta) |z|^n) = -gamma |w| z |z|^(n-1) - beta w |z|^n + A w */
    const double dz_dw = -gam * sw * z * zn1 - bet * az * zn1 + p[MRC_MRA_A];
    const double dz_dz = -n * zn1 * (gam * fabs(w) + bet * w * sz);
    double dy[5];
    int k;
    dy[MRC__MRA_P_D] = p[MRC_MRA_K0] * inv;
    dy[MRC__MRA_P_DDOT] = c0 * inv;
    dy[MRC__MRA_P_Y] = -p[MRC_MRA_K0] * inv;
    dy[MRC__MRA_P_Z] = alpha * inv;
    dy[MRC__MRA_P_U] = (p[MRC_MRA_ALPHA_B] * z + p[MRC_MRA_C0B] * ddot - ydot * (p[MRC_MRA_C0B] + p[MRC_MRA_C1B])) * inv;
    for (k = 0; k < 5; ++k) {
      J[MRC_MRA_STATE_Y][k] = dy[k];
      /* through w = ddot - ydot */
      J[MRC_MRA_STATE_Z][k] = -dz_dw * dy[k];
      J[MRC_MRA_STATE_U][k] = 0.0;
    }
    J[MRC_MRA_STATE_Z][MRC__MRA_P_DDOT] += dz_dw;
    J[MRC_MRA_STATE_Z][MRC__MRA_P_Z] += dz_dz;
    J[MRC_MRA_STATE_U][MRC__MRA_P_U] = -p[MRC_MRA_ETA];
  }
}

double mrc__mra_dz_dw(const double *p, double z, double sense) {
  const double az = fabs(z), zn1 = mrc__mra_zpow(az, p[MRC_MRA_N]);
  return p[MRC_MRA_A] - p[MRC_MRA_GAMMA] * sense * z * zn1 - p[MRC_MRA_BETA] * az * zn1;
}
