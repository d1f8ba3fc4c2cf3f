/* internal.h -- private declarations shared by the library's source files: the allocator and
 * error-message helpers every handle uses, the layout of the MRA device (read by the network when
 * an MRA element copies a device), and the Spencer modified Bouc-Wen kernel (paper eqs 1-7) as
 * inline functions, so that the standalone device and the network element evaluate one and the
 * same physics. Nothing here is part of the public interface. */
#ifndef MRC_INTERNAL_H
#define MRC_INTERNAL_H

#include "mrcrash.h"

#include <math.h>
#include <stdarg.h>
#include <stddef.h>

#define MRC_ERRMSG_CAP 256

/* ---- allocation ---------------------------------------------------------------------------- */
/* Copies *src, or installs malloc/free when src is NULL or has neither function. MRC_ERR_ARG
 * (dst untouched) when src has one of alloc and free without the other. */
int mrc__allocator_init(mrc_allocator *dst, const mrc_allocator *src);
void *mrc__alloc(const mrc_allocator *a, size_t size);
void *mrc__calloc(const mrc_allocator *a, size_t count, size_t size); /* zeroed; NULL on overflow */
void mrc__free(const mrc_allocator *a, void *p);

/* ---- error messages ------------------------------------------------------------------------ */
/* Formats "<strerror(code)>: <detail>" into buf (MRC_ERRMSG_CAP bytes) and returns code. A NULL
 * fmt stores strerror(code) alone; code MRC_OK clears the buffer. */
int mrc__fail(char *buf, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* ---- options structs (options.c) ---------------------------------------------------------- */
/* *_options_init for a struct whose first field is its size: size = the caller's sizeof (>= v1,
 * the first version's size, else MRC_ERR_SIZE), defaults = this version's full struct (full
 * bytes). Writes exactly size bytes: known fields from defaults, later ones zeroed. */
int mrc__options_init(void *o, size_t size, const void *defaults, size_t full, size_t v1);
/* Reads the caller's options src (any size >= v1) into dst (full bytes): this version's defaults,
 * then the caller's known prefix; dst's size field becomes full. MRC_ERR_SIZE names the struct
 * (name, e.g. "mrc_sim_options") in err (may be NULL). */
int mrc__options_read(void *dst, const void *defaults, size_t full, size_t v1, const void *src, const char *name,
                      char *err);

static inline int mrc__finite(double x) { return isfinite(x) ? 1 : 0; }

/* ---- the MRA device ------------------------------------------------------------------------ */
struct mrc_mra {
  mrc_allocator alloc;
  double p[MRC_MRA_PARAM_COUNT]; /* parameters by mrc_mra_param key */
  double volts;                  /* commanded voltage v */
  double s[MRC_MRA_STATE_COUNT]; /* y, z, u */
  double t;                      /* co-simulation time */
  double d, ddot;                /* stroke and rate at time t */
  double energy;                 /* absorbed energy since reset, J */
  int interp;                    /* mrc_mra_interp */
  char err[MRC_ERRMSG_CAP];
  /* co-simulation (mra.c): the integrator of mrc_mra_advance, which lives inside this handle's
   * allocation (never freed on its own); the step size carried across host steps (0 = choose
   * anew); its counters since creation, by mrc_stat key; and the host step being integrated: the
   * stroke d(tau) = path[0] + path[1] tau + path[2] tau^2 + path[3] tau^3 and the scales of the
   * integrated variables (y, z, u, E) */
  mrc_ode *ode;
  double h_next;
  int64_t stat[MRC_STAT_COUNT];
  double path[4];
  double scale[4];
};

/* Table 2 defaults, by key. */
extern const double mrc__mra_defaults[MRC_MRA_PARAM_COUNT];
/* Checks one parameter value against its bounds and, with the other parameters in p, the joint
 * condition c0a + c1a > 0 (so that c0 + c1 > 0 at every voltage u >= 0). Returns MRC_OK or
 * MRC_ERR_VALUE with a message in err (may be NULL). */
int mrc__mra_check_param(const double *p, int key, double value, char *err);
/* Checks an MRA state (y, z, u): finite, u >= 0. Returns MRC_OK or MRC_ERR_VALUE with a message
 * in err (may be NULL) that starts with who (e.g. "MRA element 2: ", or ""). */
int mrc__mra_check_state(const double *s, const char *who, char *err);

/* Voltage-dependent coefficients, eqs 4-6. */
static inline void mrc__mra_coefs(const double *p, double u, double *alpha, double *c0, double *c1) {
  *alpha = p[MRC_MRA_ALPHA_A] + p[MRC_MRA_ALPHA_B] * u;
  *c0 = p[MRC_MRA_C0A] + p[MRC_MRA_C0B] * u;
  *c1 = p[MRC_MRA_C1A] + p[MRC_MRA_C1B] * u;
}

/* The element contract: F = f0 + c*ddot, with ydot eliminated from eqs 1-2. */
static inline void mrc__mra_affine(const double *p, const double *s, double d, double *f0, double *c) {
  double alpha, c0, c1;
  mrc__mra_coefs(p, s[MRC_MRA_STATE_U], &alpha, &c0, &c1);
  {
    const double inv = 1.0 / (c0 + c1);
    *f0 = c1 * inv * (alpha * s[MRC_MRA_STATE_Z] + p[MRC_MRA_K0] * (d - s[MRC_MRA_STATE_Y])) +
          p[MRC_MRA_K1] * (d - p[MRC_MRA_X0]);
    *c = c0 * c1 * inv;
  }
}

/* |z|^(n-1), with the common exponents exact and cheap. */
static inline double mrc__mra_zpow(double az, double n) {
  if (n == 2.0) return az;
  if (n == 1.0) return 1.0;
  return pow(az, n - 1.0);
}

/* zdot by eq 3 at relative rate w = ddot - ydot. */
static inline double mrc__mra_zdot(const double *p, double z, double w) {
  const double az = fabs(z);
  const double zn1 = mrc__mra_zpow(az, p[MRC_MRA_N]);
  return -p[MRC_MRA_GAMMA] * fabs(w) * z * zn1 - p[MRC_MRA_BETA] * w * az * zn1 + p[MRC_MRA_A] * w;
}

/* State derivatives (ydot, zdot, udot) by eqs 3 and 7 at rate ddot, command v, ydot known. */
static inline void mrc__mra_derivs_at(const double *p, const double *s, double ddot, double ydot, double v,
                                      double *ds) {
  ds[MRC_MRA_STATE_Y] = ydot;
  ds[MRC_MRA_STATE_Z] = mrc__mra_zdot(p, s[MRC_MRA_STATE_Z], ddot - ydot);
  ds[MRC_MRA_STATE_U] = -p[MRC_MRA_ETA] * (s[MRC_MRA_STATE_U] - v);
}

/* State derivatives (ydot, zdot, udot) by eqs 2, 3 and 7 at stroke d, rate ddot, command v. */
static inline void mrc__mra_derivs(const double *p, const double *s, double d, double ddot, double v,
                                   double *ds) {
  double alpha, c0, c1;
  const double y = s[MRC_MRA_STATE_Y], z = s[MRC_MRA_STATE_Z], u = s[MRC_MRA_STATE_U];
  mrc__mra_coefs(p, u, &alpha, &c0, &c1);
  mrc__mra_derivs_at(p, s, ddot, (alpha * z + c0 * ddot + p[MRC_MRA_K0] * (d - y)) / (c0 + c1), v, ds);
}

/* The force F = c1 ydot + k1 (d - x0) (eq 1) of one device at a known rate ddot, with ydot by
 * eq 2, in one pass: the value of f0 + c ddot (mrc__mra_affine) to rounding, for one division
 * instead of two. *ydot gets ydot. */
static inline double mrc__mra_force_at(const double *p, const double *s, double d, double ddot, double *ydot) {
  double alpha, c0, c1;
  mrc__mra_coefs(p, s[MRC_MRA_STATE_U], &alpha, &c0, &c1);
  *ydot = (alpha * s[MRC_MRA_STATE_Z] + c0 * ddot + p[MRC_MRA_K0] * (d - s[MRC_MRA_STATE_Y])) / (c0 + c1);
  return c1 * *ydot + p[MRC_MRA_K1] * (d - p[MRC_MRA_X0]);
}

#endif /* MRC_INTERNAL_H */
