/* test_wpm.c -- the weighted product method (eq 16). The paper's Tables 8 and 10 are recomputed
 * from the published inputs of Tables 7 and 9 and every printed cell and score is checked to the
 * four decimals the paper prints; small cases are checked against closed forms worked by hand;
 * properties of the method (unit independence, pairwise ratios independent of the reference, a
 * zero weight removing its criterion) are checked on the paper's data; and every bad input is
 * checked to return its own status code without touching the outputs. */
#include "mrc_test.h"

#include <float.h>
#include <stdint.h>
#include <string.h>

#define CRITERIA 8 /* max displacement at 35/45/65/85 km/h, then max deceleration at the same */

/* Weights of the paper: 0.6 for displacement and 0.4 for deceleration, split evenly over the four
 * speeds. Every criterion is minimised (sense NULL in the calls). */
static const double paper_weights[CRITERIA] = {0.15, 0.15, 0.15, 0.15, 0.10, 0.10, 0.10, 0.10};

/* Table 7: 1-DoF base, integrated, extended; m then g (the method is unit-free). */
static const double table7[3][CRITERIA] = {
    {0.4407, 0.5666, 0.8185, 1.0703, 17.8851, 22.9952, 33.2153, 43.4354},
    {0.3637, 0.4665, 0.6722, 0.8779, 16.269, 20.9468, 30.3027, 39.6588},
    {1.2566, 1.6031, 2.2962, 2.9893, 4.7084, 6.1078, 8.907, 11.7063}};

/* Table 8: weighted-normalised cells, then the weighted score. */
static const double table8[3][CRITERIA + 1] = {
    {0.9716, 0.9713, 0.9709, 0.9707, 0.8751, 0.8758, 0.8767, 0.8771, 0.5241},
    {1.0000, 1.0000, 1.0000, 1.0000, 0.8834, 0.8840, 0.8848, 0.8851, 0.6116},
    {0.8303, 0.8310, 0.8317, 0.8321, 1.0000, 1.0000, 1.0000, 1.0000, 0.4775}};

/* Table 9: 2-DoF occupant cabin M2; base, integrated M1, extended M1, integrated M2, extended M2. */
static const double table9[5][CRITERIA] = {
    {0.5334, 0.6858, 0.9906, 1.2955, 11.8476, 15.2326, 22.0026, 28.7727},
    {0.4718, 0.6079, 0.8800, 1.1522, 13.5796, 17.429, 25.1279, 32.8267},
    {1.2614, 1.6282, 2.3617, 3.0952, 4.2584, 5.4326, 7.7811, 10.1295},
    {0.4752, 0.6135, 0.8902, 1.1669, 13.4408, 17.2303, 24.8098, 32.3898},
    {0.8542, 1.1093, 1.6198, 2.1305, 14.3038, 18.3907, 26.5643, 34.7379}};

/* Table 10, laid out as Table 8. */
static const double table10[5][CRITERIA + 1] = {
    {0.9818, 0.9821, 0.9824, 0.9826, 0.9027, 0.9020, 0.9013, 0.9009, 0.6153},
    {1.0000, 1.0000, 1.0000, 1.0000, 0.8905, 0.8900, 0.8894, 0.8891, 0.6267},
    {0.8629, 0.8626, 0.8624, 0.8622, 1.0000, 1.0000, 1.0000, 1.0000, 0.5534},
    {0.9989, 0.9986, 0.9983, 0.9981, 0.8914, 0.8910, 0.8905, 0.8903, 0.6259},
    {0.9148, 0.9137, 0.9125, 0.9119, 0.8859, 0.8852, 0.8845, 0.8841, 0.4265}};

/* A printed four-decimal value p is reproduced when the computed c rounds to it: |c - p| <= 5e-5. */
#define PRINTED_HALF_UNIT 0.5e-4

/* Recomputes a published weighted-product table from its inputs and checks every cell and score,
 * and that each normalised cell raised to its weight is the weighted cell. */
static void check_table(size_t m, const double *inputs, const double *published) {
  double r[5 * CRITERIA], w[5 * CRITERIA], s[5];
  size_t i, j;
  assert_true(m <= 5);
  assert_ok(mrc_wpm(m, CRITERIA, inputs, paper_weights, NULL, r, w, s));
  for (i = 0; i < m; ++i) {
    double product = 1.0;
    for (j = 0; j < CRITERIA; ++j) {
      const double printed = published[i * (CRITERIA + 1) + j];
      assert_close(w[i * CRITERIA + j], printed, 0.0, PRINTED_HALF_UNIT);
      assert_close(w[i * CRITERIA + j], pow(r[i * CRITERIA + j], paper_weights[j]), 1e-15, 0.0);
      product *= w[i * CRITERIA + j];
    }
    assert_close(s[i], published[i * (CRITERIA + 1) + CRITERIA], 0.0, PRINTED_HALF_UNIT);
    assert_close(s[i], product, 1e-15, 0.0);
  }
}

/* Table 8: every cell and score, and the paper's conclusion that the integrated model ranks first
 * ahead of the base and then the extended model. */
static void table8_reproduced(void **state) {
  double s[3];
  (void)state;
  check_table(3, &table7[0][0], &table8[0][0]);
  assert_ok(mrc_wpm(3, CRITERIA, &table7[0][0], paper_weights, NULL, NULL, NULL, s));
  assert_gt(s[1], s[0]);
  assert_gt(s[0], s[2]);
}

/* Table 10: every cell and score; integrated M1 ranks first, integrated M2 a close second. */
static void table10_reproduced(void **state) {
  double s[5];
  (void)state;
  check_table(5, &table9[0][0], &table10[0][0]);
  assert_ok(mrc_wpm(5, CRITERIA, &table9[0][0], paper_weights, NULL, NULL, NULL, s));
  assert_gt(s[1], s[3]);
  assert_gt(s[3], s[0]);
  assert_gt(s[0], s[2]);
  assert_gt(s[2], s[4]);
}

/* Two alternatives, two criteria, both minimised, weights 1/2 each:
 *   x = [1 4; 2 2]  ->  r = [1 1/2; 1/2 1],  w = [1 1/sqrt2; 1/sqrt2 1],  scores both 1/sqrt2. */
static void closed_form_minimise(void **state) {
  const double x[4] = {1.0, 4.0, 2.0, 2.0};
  const double wt[2] = {0.5, 0.5};
  const double h = sqrt(0.5);
  const double r_exact[4] = {1.0, 0.5, 0.5, 1.0};
  const double w_exact[4] = {1.0, h, h, 1.0};
  double r[4], w[4], s[2];
  int k;
  (void)state;
  assert_ok(mrc_wpm(2, 2, x, wt, NULL, r, w, s));
  for (k = 0; k < 4; ++k) {
    assert_close(r[k], r_exact[k], 0.0, 0.0); /* quotients of small integers are exact */
    assert_close(w[k], w_exact[k], 1e-15, 0.0);
  }
  assert_close(s[0], 0.5 * sqrt(2.0), 1e-15, 0.0);
  assert_close(s[1], 0.5 * sqrt(2.0), 1e-15, 0.0);
}

/* Three alternatives, one maximised criterion (weight 2) and one minimised (weight 1):
 *   x = [2 3; 8 6; 4 12]
 *   maximised column: r = 2/8, 8/8, 4/8 -> w = 1/16, 1, 1/4
 *   minimised column: r = 3/3, 3/6, 3/12 -> w = 1, 1/2, 1/4
 *   scores 1/16, 1/2, 1/16. An explicit all-minimise sense array equals sense = NULL. */
static void closed_form_mixed_senses(void **state) {
  const double x[6] = {2.0, 3.0, 8.0, 6.0, 4.0, 12.0};
  const double wt[2] = {2.0, 1.0};
  const int sense[2] = {MRC_WPM_MAXIMIZE, MRC_WPM_MINIMIZE};
  const int all_min[2] = {MRC_WPM_MINIMIZE, MRC_WPM_MINIMIZE};
  const double r_exact[6] = {0.25, 1.0, 1.0, 0.5, 0.5, 0.25};
  const double w_exact[6] = {1.0 / 16.0, 1.0, 1.0, 0.5, 0.25, 0.25};
  const double s_exact[3] = {1.0 / 16.0, 0.5, 1.0 / 16.0};
  double r[6], w[6], s[3], s_null[3], s_min[3];
  int k;
  (void)state;
  assert_ok(mrc_wpm(3, 2, x, wt, sense, r, w, s));
  for (k = 0; k < 6; ++k) {
    assert_close(r[k], r_exact[k], 0.0, 0.0);
    assert_close(w[k], w_exact[k], 1e-15, 0.0);
  }
  for (k = 0; k < 3; ++k) assert_close(s[k], s_exact[k], 1e-15, 0.0);

  assert_ok(mrc_wpm(3, 2, x, wt, NULL, NULL, NULL, s_null));
  assert_ok(mrc_wpm(3, 2, x, wt, all_min, NULL, NULL, s_min));
  assert_memory_equal(s_null, s_min, sizeof s_min);
  /* minimised column 0: r = 1, 1/4, 1/2 -> w = 1, 1/16, 1/4; column 1 as above */
  assert_close(s_null[0], 1.0, 1e-15, 0.0);
  assert_close(s_null[1], 1.0 / 32.0, 1e-15, 0.0);
  assert_close(s_null[2], 1.0 / 16.0, 1e-15, 0.0);
}

/* A single alternative is the best on every criterion: all cells and its score are exactly 1. */
static void single_alternative(void **state) {
  const double x[3] = {0.3, 7.0, 1e-200};
  const double wt[3] = {0.2, 0.0, 5.0};
  const int sense[3] = {MRC_WPM_MAXIMIZE, MRC_WPM_MINIMIZE, MRC_WPM_MINIMIZE};
  double r[3], w[3], s;
  int k;
  (void)state;
  assert_ok(mrc_wpm(1, 3, x, wt, sense, r, w, &s));
  for (k = 0; k < 3; ++k) {
    assert_close(r[k], 1.0, 0.0, 0.0);
    assert_close(w[k], 1.0, 0.0, 0.0);
  }
  assert_close(s, 1.0, 0.0, 0.0);
}

/* A zero weight removes its criterion: its weighted cells are exactly 1 whatever the values, and
 * the scores equal those computed without that column. */
static void zero_weight_removes_criterion(void **state) {
  double wt[CRITERIA], w[3 * CRITERIA], s[3];
  double reduced[3][CRITERIA - 1], s_reduced[3];
  size_t i, j;
  const size_t dropped = 5; /* deceleration at 45 km/h */
  (void)state;
  memcpy(wt, paper_weights, sizeof wt);
  wt[dropped] = 0.0;
  assert_ok(mrc_wpm(3, CRITERIA, &table7[0][0], wt, NULL, NULL, w, s));
  for (i = 0; i < 3; ++i) {
    size_t c = 0;
    assert_close(w[i * CRITERIA + dropped], 1.0, 0.0, 0.0);
    for (j = 0; j < CRITERIA; ++j)
      if (j != dropped) reduced[i][c++] = table7[i][j];
  }
  {
    double wt_reduced[CRITERIA - 1];
    size_t c = 0;
    for (j = 0; j < CRITERIA; ++j)
      if (j != dropped) wt_reduced[c++] = paper_weights[j];
    assert_ok(mrc_wpm(3, CRITERIA - 1, &reduced[0][0], wt_reduced, NULL, NULL, NULL, s_reduced));
  }
  for (i = 0; i < 3; ++i) assert_close(s[i], s_reduced[i], 1e-15, 0.0);

  /* all weights zero: every alternative scores exactly 1 */
  memset(wt, 0, sizeof wt);
  assert_ok(mrc_wpm(3, CRITERIA, &table7[0][0], wt, NULL, NULL, NULL, s));
  for (i = 0; i < 3; ++i) assert_close(s[i], 1.0, 0.0, 0.0);
}

/* The method is unit-free: rescaling a criterion (m -> mm, g -> m/s^2) leaves every output
 * unchanged, and bit for bit when the scale is a power of two. */
static void unit_independence(void **state) {
  double scaled[5][CRITERIA], w0[5 * CRITERIA], s0[5], w1[5 * CRITERIA], s1[5];
  size_t i, j;
  (void)state;
  assert_ok(mrc_wpm(5, CRITERIA, &table9[0][0], paper_weights, NULL, NULL, w0, s0));

  for (i = 0; i < 5; ++i)
    for (j = 0; j < CRITERIA; ++j) scaled[i][j] = table9[i][j] * 1024.0;
  assert_ok(mrc_wpm(5, CRITERIA, &scaled[0][0], paper_weights, NULL, NULL, w1, s1));
  assert_memory_equal(w0, w1, sizeof w0);
  assert_memory_equal(s0, s1, sizeof s0);

  for (i = 0; i < 5; ++i)
    for (j = 0; j < CRITERIA; ++j) scaled[i][j] = table9[i][j] * (j < 4 ? 1000.0 : 9.81);
  assert_ok(mrc_wpm(5, CRITERIA, &scaled[0][0], paper_weights, NULL, NULL, w1, s1));
  for (i = 0; i < 5 * CRITERIA; ++i) assert_close(w1[i], w0[i], 1e-14, 0.0);
  for (i = 0; i < 5; ++i) assert_close(s1[i], s0[i], 1e-14, 0.0);
}

/* Eq 16 as the paper writes it compares two alternatives directly: P(X_I/X_J) = prod_k
 * (x_Jk/x_Ik)^w_k for minimised criteria (the reciprocal of the printed x_Ik/x_Jk, since smaller
 * is better). The normalisation by the column's best cancels in the ratio score_I / score_J, so
 * the ranking does not depend on which alternative is the reference. */
static void pairwise_ratio_is_eq16(void **state) {
  double s[5];
  size_t a, b, k;
  (void)state;
  assert_ok(mrc_wpm(5, CRITERIA, &table9[0][0], paper_weights, NULL, NULL, NULL, s));
  for (a = 0; a < 5; ++a)
    for (b = 0; b < 5; ++b) {
      double p = 1.0;
      for (k = 0; k < CRITERIA; ++k) p *= pow(table9[b][k] / table9[a][k], paper_weights[k]);
      assert_close(s[a] / s[b], p, 1e-14, 0.0);
    }
}

/* Every output is optional, and the ones given are the same whatever the others are. */
static void outputs_optional(void **state) {
  double r[3 * CRITERIA], w[3 * CRITERIA], s[3], r1[3 * CRITERIA], w1[3 * CRITERIA], s1[3];
  (void)state;
  assert_ok(mrc_wpm(3, CRITERIA, &table7[0][0], paper_weights, NULL, r, w, s));
  assert_ok(mrc_wpm(3, CRITERIA, &table7[0][0], paper_weights, NULL, NULL, NULL, NULL));
  assert_ok(mrc_wpm(3, CRITERIA, &table7[0][0], paper_weights, NULL, r1, NULL, NULL));
  assert_ok(mrc_wpm(3, CRITERIA, &table7[0][0], paper_weights, NULL, NULL, w1, NULL));
  assert_ok(mrc_wpm(3, CRITERIA, &table7[0][0], paper_weights, NULL, NULL, NULL, s1));
  assert_memory_equal(r, r1, sizeof r);
  assert_memory_equal(w, w1, sizeof w);
  assert_memory_equal(s, s1, sizeof s);
}

/* Calls mrc_wpm on a 2x2 problem with one input replaced, expects `code`, and checks that no
 * output was written. */
static void expect_failure(const double *x, const double *wt, const int *sense, size_t m, size_t n,
                           int code) {
  double r[4], w[4], s[2];
  const double sentinel = -12345.0;
  int k;
  for (k = 0; k < 4; ++k) r[k] = w[k] = sentinel;
  s[0] = s[1] = sentinel;
  assert_status(mrc_wpm(m, n, x, wt, sense, r, w, s), code);
  for (k = 0; k < 4; ++k) {
    assert_close(r[k], sentinel, 0.0, 0.0);
    assert_close(w[k], sentinel, 0.0, 0.0);
  }
  assert_close(s[0], sentinel, 0.0, 0.0);
  assert_close(s[1], sentinel, 0.0, 0.0);
}

static void bad_inputs(void **state) {
  const double x[4] = {1.0, 2.0, 3.0, 4.0};
  const double wt[2] = {0.6, 0.4};
  const int sense[2] = {MRC_WPM_MINIMIZE, MRC_WPM_MAXIMIZE};
  const double bad_values[] = {0.0, -0.0, -1.0, NAN, INFINITY, -INFINITY};
  const double bad_weights[] = {-1e-300, -0.5, NAN, INFINITY, -INFINITY};
  const int bad_senses[] = {-1, 2, 7};
  size_t k;
  int cell;
  (void)state;

  expect_failure(NULL, wt, sense, 2, 2, MRC_ERR_NULL);
  expect_failure(x, NULL, sense, 2, 2, MRC_ERR_NULL);
  expect_failure(NULL, NULL, NULL, 0, 0, MRC_ERR_NULL); /* NULL is reported before sizes */

  expect_failure(x, wt, sense, 0, 2, MRC_ERR_RANGE);
  expect_failure(x, wt, sense, 2, 0, MRC_ERR_RANGE);
  expect_failure(x, wt, sense, 0, 0, MRC_ERR_RANGE);
  /* m*n doubles would not fit in the address space: rejected before any element is read */
  expect_failure(x, wt, sense, SIZE_MAX / 2, 2, MRC_ERR_RANGE);

  for (k = 0; k < sizeof bad_values / sizeof bad_values[0]; ++k)
    for (cell = 0; cell < 4; ++cell) {
      double xb[4];
      memcpy(xb, x, sizeof xb);
      xb[cell] = bad_values[k];
      expect_failure(xb, wt, sense, 2, 2, MRC_ERR_VALUE);
      expect_failure(xb, wt, NULL, 2, 2, MRC_ERR_VALUE);
    }
  for (k = 0; k < sizeof bad_weights / sizeof bad_weights[0]; ++k)
    for (cell = 0; cell < 2; ++cell) {
      double wb[2];
      memcpy(wb, wt, sizeof wb);
      wb[cell] = bad_weights[k];
      expect_failure(x, wb, sense, 2, 2, MRC_ERR_VALUE);
    }
  for (k = 0; k < sizeof bad_senses / sizeof bad_senses[0]; ++k)
    for (cell = 0; cell < 2; ++cell) {
      int sb[2];
      memcpy(sb, sense, sizeof sb);
      sb[cell] = bad_senses[k];
      expect_failure(x, wt, sb, 2, 2, MRC_ERR_KEY);
    }

  /* the smallest positive values are valid: a subnormal entry is a legitimate ratio */
  {
    const double tiny[4] = {nextafter(0.0, 1.0), 1.0, 1.0, DBL_MIN};
    double s[2];
    assert_ok(mrc_wpm(2, 2, tiny, wt, NULL, NULL, NULL, s));
    /* scores in (0, 1]: each is a product of ratios <= 1 raised to positive weights */
    assert_gt(s[0], 0.0);
    assert_le(s[0], 1.0);
    assert_gt(s[1], 0.0);
    assert_le(s[1], 1.0);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(table8_reproduced),
      cmocka_unit_test(table10_reproduced),
      cmocka_unit_test(closed_form_minimise),
      cmocka_unit_test(closed_form_mixed_senses),
      cmocka_unit_test(single_alternative),
      cmocka_unit_test(zero_weight_removes_criterion),
      cmocka_unit_test(unit_independence),
      cmocka_unit_test(pairwise_ratio_is_eq16),
      cmocka_unit_test(outputs_optional),
      cmocka_unit_test(bad_inputs),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
