/* severity_impl.h -- private layout of a pulse (the acceleration channels and the exact integrals
 * of the pulse at its samples or knots) and the operations on it that pulse.c owns: storage,
 * evaluation, int |a|, extrema and bracketed roots, for both representations (the piecewise-linear
 * interpolant of samples, the quintic Hermite of a crash run's knots). severity.c (the metrics) and
 * severity_run.c (recording a run's pulse) build on these and never on each other; the SAE J211-1
 * filter's checks and passes (cfc.c) are below pulse.c. Nothing here is part of the public
 * interface. */
#ifndef MRC_SEVERITY_IMPL_H
#define MRC_SEVERITY_IMPL_H

#include "internal.h"

#include <float.h>

#define MRC__PULSE_ARRAYS 10   /* t, a[3], w[3], s, abs_int, work */

struct mrc_pulse {
  mrc_allocator alloc;
  size_t n, cap;  /* samples set (0 = no pulse), storage for cap samples */
  double v0;      /* m/s at t[0] */
  double *block;  /* one allocation holding every array below */
  double *t;      /* s */
  double *a[3];   /* m/s^2 by mrc_axis; a[Y], a[Z] meaningful when has[] says so */
  double *w[3];   /* W = int_t0^t a at the samples, m/s */
  double *s;      /* S = int_t0^t W of the longitudinal channel, m: x(t) = v0 (t - t0) + S */
  double *abs_int;/* int_t0^t |a_x|, m/s */
  double *work;   /* scratch of n values (HIC's chunk maxima) */
  int has[3];
  int dense;      /* 0: samples, a piecewise linear; 1: states of a run, S piecewise quintic */
  double ascale;  /* dense: the largest |a_x| at a knot, the scale of each segment's rounding test */
  char err[MRC_ERRMSG_CAP];
};

/* ---- pulse.c ---- */

/* Storage for n samples, keeping the first `keep` of every array (severity_run.c grows it). */
int mrc__pulse_reserve(mrc_pulse *p, size_t n, size_t keep);
/* The n knots written into t, a_x, w_x and s (and v0) become the pulse, recorded from a run:
 * int |a| is integrated over them. MRC_ERR_RANGE (no pulse) when n < 2. */
int mrc__pulse_set_recorded(mrc_pulse *p, size_t n);
/* MRC_OK when a pulse is set, MRC_ERR_STATE with a message otherwise. */
int mrc__pulse_ready(mrc_pulse *p);
/* Segment k (t[k] <= t <= t[k+1]) of time t, clamped to the record. */
size_t mrc__pulse_segment(const mrc_pulse *p, double t);
/* Channel c of the pulse at t: a, W and (longitudinal only) S; each output may be NULL. */
void mrc__pulse_eval(const mrc_pulse *p, int c, double t, double *a, double *w, double *s);
/* int_t0^t |a_x| on the pulse. */
double mrc__pulse_abs_integral(const mrc_pulse *p, double t);
/* The minimum over the record of W_x, and of a_x, and where each is, located on the pulse. */
void mrc__pulse_w_min(const mrc_pulse *p, double *wmin, double *tmin);
void mrc__pulse_a_min(const mrc_pulse *p, double *amin, double *tmin);
/* The root of a function rising through 0 on [lo, hi] (f(lo) = flo < 0 <= f(hi)), to rounding. */
int mrc__root(double (*f)(const mrc_pulse *, double, const void *), const mrc_pulse *p, const void *ctx,
              double lo, double hi, double flo, double *root);

/* ---- severity_run.c ---- */

/* Records the pulse of mass node `node` of a run into p: installed as the run's monitor (user =
 * the recorder), it calls the caller's monitor `user` first (its n_user values), sets value
 * g[n_user] to 0 and writes a knot; mrc__pulse_set_recorded(p, n) then makes the pulse. Batch runs
 * (batch.c) record with it too, so their metrics are those of mrc_pulse_run bit for bit.
 * With step_end set (the run's mrc__run.step_end), only the integrator's own states are knots with
 * their own values (t = 0 and every step end): the position, velocity and acceleration there are
 * consistent with each other to the step's local error, as the quintic between two knots needs. A
 * state of the dense output (a sample, a trial point) is not: its position's second derivative
 * differs from its acceleration by the interpolant's error, which the quintic over a short segment
 * amplifies (a sample a few ns before a step end put 1e3 g into a 13 g pulse). Such a time is kept
 * in the record, and its values are the quintic's between the step ends around it once the second
 * is known, so that HIC's window ends still run over every sample. */
typedef struct mrc__pulse_recorder {
  mrc_pulse *p;
  int node;
  size_t n;            /* times recorded: knots and, after the last knot, times waiting for values */
  size_t last;         /* the latest knot of the integrator's own state (valid when n > 0) */
  double x0;           /* the node's position at the start */
  int failed;          /* MRC_ERR_NOMEM while recording */
  const int *step_end; /* the run's flag (NULL: every call is a knot) */
  mrc_monitor_fn user; /* the caller's monitor and its values, called first */
  void *user_data;
  size_t n_user;
} mrc__pulse_recorder;
/* The quintic Hermite of one segment: S(t0 + u) = sum c[i] u^i from (S, W, a) at both ends, h the
 * segment's length. */
void mrc__pulse_quintic(double h, double s0, double w0, double a0, double s1, double w1, double a1, double *c);
/* a = S'', W = S' and S at u of the polynomial c (each output may be NULL). */
void mrc__pulse_quintic_eval(const double *c, double u, double *a, double *w, double *s);
int mrc__pulse_record(double t, const double *y, const double *x, const double *v, const double *a, const double *d,
                      const double *ddot, const double *f, double *g, void *user);
/* How many of the recorded times are the pulse's: up to and with the last knot. */
size_t mrc__pulse_recorded(const mrc__pulse_recorder *r);

/* ---- cfc.c ---- */

/* Largest |value| the filter takes: the passes' partial sums stay within a few times the largest
 * input (|b1| < 2, |b2| < 1), so this leaves room before overflow. */
#define MRC__CFC_MAX_VALUE 1e300

/* SAE J211-1 filter: checks t[n] and cfc (message into err, may be NULL), and filters x into y
 * (y may be x) once checked. */
int mrc__cfc_check(const double *t, size_t n, double cfc, char *err);
void mrc__cfc_apply(const double *t, const double *x, size_t n, double cfc, double *y);

#endif /* MRC_SEVERITY_IMPL_H */
