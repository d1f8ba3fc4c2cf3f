/* cfc.c -- the channel frequency class filter of SAE J211-1 (and ISO 6487) that measured crash
 * pulses are passed through before any metric: the standard's two-pole Butterworth low-pass
 * (bilinear transform, prewarped at the design frequency 2.0775 CFC, its coefficients exactly as
 * the standard's Appendix C writes them), run forward and then backward so that the four-pole
 * result has no phase shift: a peak stays where it was. The standard's difference equation
 * assumes uniform sampling, so the times are checked against a uniform grid, and a sampling rate
 * below 10 CFC is refused: there the bilinear warp moves the -3 dB point more than 5 % away from
 * 5/3 CFC. Each pass starts from the steady state of its first input value, so a constant passes
 * unchanged and a record that starts at rest needs no padding. */
#include "severity_impl.h"

#define MRC__CFC_MIN_RATE 10.0 /* samples per second per unit of CFC */
#define MRC__CFC_GRID_TOL 0.01 /* of the step: how far a time may sit from its grid point */


int mrc__cfc_check(const double *t, size_t n, double cfc, char *err) {
  double T;
  size_t i;
  if (n < 2) return mrc__fail(err, MRC_ERR_RANGE, "the filter needs at least 2 samples, got %zu", n);
  if (!mrc__finite(cfc) || !(cfc > 0.0)) return mrc__fail(err, MRC_ERR_VALUE, "CFC = %g must be finite and > 0", cfc);
  for (i = 0; i < n; i++) {
    if (!mrc__finite(t[i])) return mrc__fail(err, MRC_ERR_VALUE, "t[%zu] = %g is not finite", i, t[i]);
    if (i > 0 && !(t[i] > t[i - 1]))
      return mrc__fail(err, MRC_ERR_VALUE, "t[%zu] = %.17g is not after t[%zu] = %.17g", i, t[i], i - 1, t[i - 1]);
  }
  T = (t[n - 1] - t[0]) / (double)(n - 1);
  if (!mrc__finite(T) || !(T > 0.0))
    return mrc__fail(err, MRC_ERR_VALUE, "the record's span from %g to %g s overflows", t[0], t[n - 1]);
  for (i = 1; i + 1 < n; i++) {
    const double off = t[i] - (t[0] + (double)i * T);
    if (fabs(off) > MRC__CFC_GRID_TOL * T)
      return mrc__fail(err, MRC_ERR_SAMPLING, "t[%zu] = %.9g s is %.3g steps off the uniform grid of step %.9g s "
                       "(tolerance %.2g)", i, t[i], off / T, T, MRC__CFC_GRID_TOL);
  }
  if (1.0 / T < MRC__CFC_MIN_RATE * cfc)
    return mrc__fail(err, MRC_ERR_SAMPLING, "sampled at %.6g Hz, CFC %g needs at least %.6g Hz (10 x CFC)", 1.0 / T,
                     cfc, MRC__CFC_MIN_RATE * cfc);
  return MRC_OK;
}

/* One pass of the two-pole section over n values read at x[i0 + k*step] and written to y at the
 * same places (y may be x), from the steady state of the first value read. */
static void cfc_pass(const double *x, double *y, size_t n, ptrdiff_t i0, ptrdiff_t step, const double *c) {
  double x1 = x[i0], x2 = x[i0], y1 = x[i0], y2 = x[i0];
  size_t k;
  for (k = 0; k < n; k++) {
    const ptrdiff_t i = i0 + (ptrdiff_t)k * step;
    const double xi = x[i];
    const double yi = c[0] * xi + c[1] * x1 + c[2] * x2 + c[3] * y1 + c[4] * y2;
    y[i] = yi;
    x2 = x1;
    x1 = xi;
    y2 = y1;
    y1 = yi;
  }
}

void mrc__cfc_apply(const double *t, const double *x, size_t n, double cfc, double *y) {
  const double T = (t[n - 1] - t[0]) / (double)(n - 1);
  const double wd = 2.0 * 3.14159265358979323846 * cfc * 2.0775;
  const double wa = sin(wd * T / 2.0) / cos(wd * T / 2.0);
  const double D = 1.0 + sqrt(2.0) * wa + wa * wa;
  double c[5];
  c[0] = wa * wa / D;
  c[1] = 2.0 * c[0];
  c[2] = c[0];
  c[3] = -2.0 * (wa * wa - 1.0) / D;
  c[4] = (-1.0 + sqrt(2.0) * wa - wa * wa) / D;
  cfc_pass(x, y, n, 0, 1, c);
  cfc_pass(y, y, n, (ptrdiff_t)n - 1, -1, c);
}

int mrc_cfc_filter(const double *t, const double *x, size_t n, double cfc, double *y) {
  size_t i;
  int rc;
  if (t == NULL || x == NULL || y == NULL) return MRC_ERR_NULL;
  if ((rc = mrc__cfc_check(t, n, cfc, NULL)) != MRC_OK) return rc;
  for (i = 0; i < n; i++)
    if (!mrc__finite(x[i]) || fabs(x[i]) > MRC__CFC_MAX_VALUE) return MRC_ERR_VALUE;
  mrc__cfc_apply(t, x, n, cfc, y);
  return MRC_OK;
}
