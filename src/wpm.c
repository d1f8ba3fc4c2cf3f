/* wpm.c -- the weighted product method of the paper (eq 16), the multi-criteria ranking it uses to
 * choose between vehicle models (Tables 8 and 10). Each criterion column is normalised against its
 * best alternative (the smallest value when the criterion is minimised, the largest when it is
 * maximised), so every normalised cell lies in (0, 1] and the best alternative scores 1 on it;
 * raising a cell to its criterion's weight gives the weighted-normalised decision matrix, and the
 * product across a row is that alternative's score. Dividing by the column's best makes the
 * method independent of units, which is why it can mix metres and g. The function has no handle,
 * so it reports failure by status code alone; it validates every input before writing any
 * output, so a failed call leaves the caller's arrays untouched. */
#include "internal.h"

#include <math.h>

int mrc_wpm(size_t m, size_t n, const double *x, const double *weights, const int *sense,
            double *normalized, double *weighted, double *scores) {
  size_t i, j;
  if (x == NULL || weights == NULL) return MRC_ERR_NULL;
  if (m == 0 || n == 0) return MRC_ERR_RANGE;
  /* m*n cells must be addressable; a product that wraps around would index out of bounds. */
  if (m > (size_t)-1 / sizeof(double) / n) return MRC_ERR_RANGE;

  for (j = 0; j < n; ++j) {
    if (!mrc__finite(weights[j]) || weights[j] < 0.0) return MRC_ERR_VALUE;
    if (sense != NULL && sense[j] != MRC_WPM_MINIMIZE && sense[j] != MRC_WPM_MAXIMIZE)
      return MRC_ERR_KEY;
  }
  /* Ratios of positive values are what eq 16 compares; a zero or negative entry has no ratio. */
  for (i = 0; i < m * n; ++i)
    if (!mrc__finite(x[i]) || !(x[i] > 0.0)) return MRC_ERR_VALUE;

  if (scores != NULL)
    for (i = 0; i < m; ++i) scores[i] = 1.0;

  for (j = 0; j < n; ++j) {
    const int maximize = sense != NULL && sense[j] == MRC_WPM_MAXIMIZE;
    double best = x[j];
    for (i = 1; i < m; ++i) {
      const double v = x[i * n + j];
      if (maximize ? v > best : v < best) best = v;
    }
    for (i = 0; i < m; ++i) {
      const double v = x[i * n + j];
      /* Both quotients put the best alternative at exactly 1 and the others below it. */
      const double r = maximize ? v / best : best / v;
      /* A zero weight removes the criterion: r^0 = 1 for every r > 0 (pow guarantees it). */
      const double w = pow(r, weights[j]);
      if (normalized != NULL) normalized[i * n + j] = r;
      if (weighted != NULL) weighted[i * n + j] = w;
      if (scores != NULL) scores[i] *= w;
    }
  }
  return MRC_OK;
}
