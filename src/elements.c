/* elements.c -- the laws of the elements with modes: the unilateral contact (linear spring and
 * dashpot, or Hunt-Crossley, force kept >= 0) and the plastic crush element (loading curve,
 * unloading line of stiffness k_u from the largest compression, permanent set). Within a mode
 * each law is affine in the compression rate, as every element is; the mode ends where its
 * switching function becomes negative, which a crash run locates on the dense output before it
 * applies the switch here and restarts the integration, so no step straddles a kink. Each
 * switching function of one mode is the negative of the one of the mode it switches to (contact)
 * or starts positive in it, so a restart never sees its own event again. The network's
 * evaluation (network.c) and the formulations (net_form.c) call these functions. */
#include "net_impl.h"
#include "net_jac.h"

#include <math.h>

static double pos(double x) { return x > 0.0 ? x : 0.0; }
static double min2(double a, double b) { return a < b ? a : b; }

/* ---- contact ------------------------------------------------------------------------------- */

/* min(delta, q) with q of the sign of the closed force (delta > 0): > 0 exactly while the
 * contact carries a positive force. */
static double contact_margin(const mrc__element *e, double d, double ddot) {
  const double delta = d - e->gap, r = e->c / e->k * ddot;
  const double q = e->expo == 1.0 ? delta + r : delta * (1.0 + r);
  return min2(delta, q);
}

/* ---- crush --------------------------------------------------------------------------------- */

/* The segment s of the loading curve holding d (d[s] <= d < d[s+1]; the last point's for d beyond
 * it, 0 for d < 0). */
static size_t crush_segment(const mrc__element *e, double d) {
  size_t lo = 0, hi = e->curve_n;
  if (d < e->curve_d[0]) return 0;
  while (hi - lo > 1) {
    const size_t mid = (lo + hi) / 2;
    if (e->curve_d[mid] <= d)
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

static double crush_slope(const mrc__element *e, size_t s) {
  return s + 1 < e->curve_n ? (e->curve_f[s + 1] - e->curve_f[s]) / (e->curve_d[s + 1] - e->curve_d[s]) : 0.0;
}

/* F(d) on segment s (extended linearly beyond it). */
static double crush_curve(const mrc__element *e, size_t s, double d) {
  return e->curve_f[s] + crush_slope(e, s) * (d - e->curve_d[s]);
}

/* The energy given back when unloading from force f at compression d along k_u, stopping at
 * d = 0: f^2/(2 k_u) when the unloading line reaches f = 0 at d >= 0, else f d - k_u d^2 / 2. */
static double crush_recoverable(const mrc__element *e, double d, double f) {
  if (f <= 0.0 || d <= 0.0) return 0.0;
  return f <= e->ku * d ? f * f / (2.0 * e->ku) : f * d - 0.5 * e->ku * d * d;
}

/* ---- the element contract ------------------------------------------------------------------ */

void mrc__elem_mode_from_state(const mrc__element *e, const double *y, double d, double *md) {
  if (e->kind == MRC_ELEMENT_CONTACT) {
    md[0] = d - e->gap > 0.0 ? MRC__CONTACT_CLOSED : MRC__CONTACT_OPEN;
    md[1] = 0.0;
    return;
  }
  {
    const double h = y[e->is + MRC__CRUSH_HMAX];
    if (d > 0.0 && d >= h) {
      md[0] = MRC__CRUSH_LOADING;
      md[1] = (double)crush_segment(e, d);
      return;
    }
    md[1] = h > 0.0 ? crush_curve(e, crush_segment(e, h), h) : 0.0;
    md[0] = d > 0.0 && md[1] - e->ku * (h - d) > 0.0 ? MRC__CRUSH_ELASTIC : MRC__CRUSH_FREE;
  }
}

void mrc__elem_affine(const mrc__element *e, const double *y, double d, const double *md, double *f0, double *c) {
  const int mode = (int)md[0];
  *c = 0.0;
  *f0 = 0.0;
  if (e->kind == MRC_ELEMENT_CONTACT) {
    const double delta = d - e->gap;
    if (mode != MRC__CONTACT_CLOSED) return;
    if (e->expo == 1.0) {
      *f0 = e->k * delta;
      *c = e->c;
    } else {
      /* past the opening (inside a step that ends at it) the law continues with delta^p = 0 */
      const double dp = pow(pos(delta), e->expo);
      *f0 = e->k * dp;
      *c = e->c * dp;
    }
    return;
  }
  if (mode == MRC__CRUSH_LOADING)
    *f0 = crush_curve(e, (size_t)md[1], d);
  else if (mode == MRC__CRUSH_ELASTIC)
    *f0 = md[1] - e->ku * (y[e->is + MRC__CRUSH_HMAX] - d);
}

double mrc__elem_switch_value(const mrc__element *e, const double *y, double d, double ddot, double f,
                              const double *md) {
  const int mode = (int)md[0];
  if (e->kind == MRC_ELEMENT_CONTACT) {
    const double g = contact_margin(e, d, ddot);
    return mode == MRC__CONTACT_CLOSED ? g : -g;
  }
  {
    const double h = y[e->is + MRC__CRUSH_HMAX];
    if (mode == MRC__CRUSH_LOADING) {
      /* units differ between the two; only the sign of each matters */
      const size_t s = (size_t)md[1];
      return s + 1 < e->curve_n ? min2(ddot, e->curve_d[s + 1] - d) : ddot;
    }
    if (mode == MRC__CRUSH_ELASTIC) return min2(min2(h - d, f / e->ku), d);
    /* free: back in contact where the unloading line (or d = 0) is reached again */
    return pos(h - md[1] / e->ku) - d;
  }
}

/* The crush element's energy split set exactly (absorbed = dissipated + stored) at a switch. */
static void crush_split(const mrc__element *e, double *y, double d, double f) {
  const double stored = crush_recoverable(e, d, f);
  y[e->is + MRC__CRUSH_STORED] = stored;
  y[e->is + MRC__CRUSH_DISS] = y[e->ie] - stored;
}

int mrc__elem_switch(const mrc__element *e, double *y, double d, double ddot, double f, double *md) {
  const int mode = (int)md[0];
  double *h = y + e->is + MRC__CRUSH_HMAX;
  if (e->kind == MRC_ELEMENT_CONTACT) {
    md[0] = mode == MRC__CONTACT_CLOSED ? MRC__CONTACT_OPEN : MRC__CONTACT_CLOSED;
    return mode == MRC__CONTACT_CLOSED ? MRC_EVENT_CONTACT_OPEN : MRC_EVENT_CONTACT_CLOSE;
  }
  if (mode == MRC__CRUSH_LOADING) {
    const size_t s = (size_t)md[1];
    if (s + 1 < e->curve_n && !(ddot < 0.0) && d >= e->curve_d[s + 1]) {
      md[1] = (double)(s + 1);
      crush_split(e, y, d, crush_curve(e, s + 1, d));
      return MRC_EVENT_CRUSH_POINT;
    }
    *h = d;
    md[0] = MRC__CRUSH_ELASTIC;
    md[1] = crush_curve(e, s, d);
    crush_split(e, y, d, md[1]);
    return MRC_EVENT_CRUSH_UNLOAD;
  }
  if (mode == MRC__CRUSH_ELASTIC) {
    if (d >= *h && !(f / e->ku < 0.0)) {
      md[0] = MRC__CRUSH_LOADING;
      md[1] = (double)crush_segment(e, *h);
      crush_split(e, y, d, crush_curve(e, (size_t)md[1], d));
      return MRC_EVENT_CRUSH_RELOAD;
    }
    md[0] = MRC__CRUSH_FREE;
    crush_split(e, y, d, 0.0);
    return MRC_EVENT_CRUSH_FREE;
  }
  (void)f;
  if (d >= *h) {
    md[0] = MRC__CRUSH_LOADING;
    md[1] = (double)crush_segment(e, d);
    crush_split(e, y, d, crush_curve(e, (size_t)md[1], d));
  } else {
    md[0] = MRC__CRUSH_ELASTIC;
    crush_split(e, y, d, md[1] - e->ku * (*h - d));
  }
  return MRC_EVENT_CRUSH_TOUCH;
}

void mrc__elem_derivs(const mrc__element *e, const double *y, double d, double ddot, double f, const double *md,
                      double *ds) {
  const int mode = (int)md[0];
  double stored = 0.0;
  (void)y;
  ds[MRC__CRUSH_HMAX] = 0.0;
  if (mode == MRC__CRUSH_LOADING) {
    /* the rate of the recoverable energy along the curve, F' = the segment's slope */
    const double sl = crush_slope(e, (size_t)md[1]);
    ds[MRC__CRUSH_HMAX] = ddot;
    if (d > 0.0) stored = (f <= e->ku * d ? f * sl / e->ku : sl * d + f - e->ku * d) * ddot;
  } else if (mode == MRC__CRUSH_ELASTIC) {
    stored = f * ddot;
  }
  ds[MRC__CRUSH_STORED] = stored;
  ds[MRC__CRUSH_DISS] = f * ddot - stored;
}

/* ---- derivatives of the laws, for the network's analytic Jacobian (net_jac.c) ----------------- */

void mrc__elem_affine_partials(const mrc__element *e, const double *y, double d, const double *md, int from_state,
                               double *df0_dd, double *dc_dd, double *df0_dh) {
  const int mode = (int)md[0];
  *df0_dd = 0.0;
  *dc_dd = 0.0;
  *df0_dh = 0.0;
  if (e->kind == MRC_ELEMENT_CONTACT) {
    const double delta = d - e->gap;
    if (mode != MRC__CONTACT_CLOSED) return;
    if (e->expo == 1.0) {
      *df0_dd = e->k;
    } else if (delta > 0.0) {
      const double dp1 = e->expo * pow(delta, e->expo - 1.0);
      *df0_dd = e->k * dp1;
      *dc_dd = e->c * dp1;
    }
    return;
  }
  if (mode == MRC__CRUSH_LOADING) {
    *df0_dd = crush_slope(e, (size_t)md[1]);
  } else if (mode == MRC__CRUSH_ELASTIC) {
    const double h = y[e->is + MRC__CRUSH_HMAX];
    *df0_dd = e->ku;
    *df0_dh = -e->ku;
    /* outside a run the force at the largest compression, F(h), follows the state */
    if (from_state && h > 0.0) *df0_dh += crush_slope(e, crush_segment(e, h));
  }
}

void mrc__elem_derivs_partials(const mrc__element *e, const double *y, double d, double ddot, double f,
                               const double *md, double P[3][3]) {
  const int mode = (int)md[0];
  int k;
  (void)y;
  for (k = 0; k < 3; ++k) P[k][0] = P[k][1] = P[k][2] = 0.0;
  if (mode == MRC__CRUSH_LOADING) {
    const double sl = crush_slope(e, (size_t)md[1]);
    P[MRC__CRUSH_HMAX][1] = 1.0;
    if (d > 0.0) {
      if (f <= e->ku * d) {
        /* stored' = f sl ddot / ku */
        P[MRC__CRUSH_STORED][1] = f * sl / e->ku;
        P[MRC__CRUSH_STORED][2] = sl * ddot / e->ku;
      } else {
        /* stored' = (sl d + f - ku d) ddot */
        P[MRC__CRUSH_STORED][0] = (sl - e->ku) * ddot;
        P[MRC__CRUSH_STORED][1] = sl * d + f - e->ku * d;
        P[MRC__CRUSH_STORED][2] = ddot;
      }
    }
  } else if (mode == MRC__CRUSH_ELASTIC) {
    P[MRC__CRUSH_STORED][1] = f;
    P[MRC__CRUSH_STORED][2] = ddot;
  }
  /* dissipated' = f ddot - stored' */
  P[MRC__CRUSH_DISS][0] = -P[MRC__CRUSH_STORED][0];
  P[MRC__CRUSH_DISS][1] = f - P[MRC__CRUSH_STORED][1];
  P[MRC__CRUSH_DISS][2] = ddot - P[MRC__CRUSH_STORED][2];
}
