/* test_sparse_chol.c -- the private sparse L D L^T factorisation (sparse_chol.c) against an
 * independent dense solve (Gaussian elimination with partial pivoting) on random symmetric
 * positive definite weighted Laplacians of chains, trees, stars, grids and random graphs, each
 * numbered at random; the no-fill property of the minimum-degree order on chains and trees
 * (L has exactly one entry per edge); summed repeated entries; a pivot that is not positive
 * reported as singular with the object still usable; and bad patterns refused. */
#include "mrc_test.h"

#include "sparse_chol.h"

#include <stdlib.h>
#include <string.h>

typedef struct rng {
  uint64_t s;
} rng;

static double rng_unit(rng *r) {
  r->s = r->s * 6364136223846793005ull + 1442695040888963407ull;
  return (double)(r->s >> 11) * (1.0 / 9007199254740992.0);
}

static int rng_int(rng *r, int n) { return (int)(rng_unit(r) * n) % n; }

/* A random relabelling of 0..n-1. */
static void shuffle(rng *r, int *label, int n) {
  int i;
  for (i = 0; i < n; i++) label[i] = i;
  for (i = n - 1; i > 0; i--) {
    const int j = rng_int(r, i + 1), t = label[i];
    label[i] = label[j];
    label[j] = t;
  }
}

enum { CHAIN, TREE, STAR, GRID, RANDOM };

/* Edges of a graph of the given shape on n nodes (grid: n = side^2), relabelled at random.
 * Returns the edge count. */
static int make_graph(rng *r, int shape, int n, int *ei, int *ej) {
  int *label = (int *)malloc((size_t)n * sizeof(int));
  int m = 0, i;
  shuffle(r, label, n);
  switch (shape) {
  case CHAIN:
    for (i = 1; i < n; i++, m++) ei[m] = i - 1, ej[m] = i;
    break;
  case TREE:
    for (i = 1; i < n; i++, m++) ei[m] = rng_int(r, i), ej[m] = i;
    break;
  case STAR:
    for (i = 1; i < n; i++, m++) ei[m] = 0, ej[m] = i;
    break;
  case GRID: {
    int side = 1, x, y;
    while ((side + 1) * (side + 1) <= n) side++;
    for (y = 0; y < side; y++)
      for (x = 0; x < side; x++) {
        if (x + 1 < side) ei[m] = y * side + x, ej[m++] = y * side + x + 1;
        if (y + 1 < side) ei[m] = y * side + x, ej[m++] = (y + 1) * side + x;
      }
    for (i = side * side; i < n; i++, m++) ei[m] = i - 1, ej[m] = i; /* the rest as a tail */
    break;
  }
  default:
    for (i = 1; i < n; i++, m++) ei[m] = rng_int(r, i), ej[m] = i; /* connected */
    for (i = 0; i < n; i++) {
      const int a = rng_int(r, n), b = rng_int(r, n);
      if (a != b) ei[m] = a, ej[m++] = b;
    }
    break;
  }
  for (i = 0; i < m; i++) {
    ei[i] = label[ei[i]];
    ej[i] = label[ej[i]];
  }
  free(label);
  return m;
}

/* A weighted Laplacian with weights in [0.1, 10] plus a grounding of a few nodes (as the fixed
 * and mass nodes of a network ground its massless ones): SPD. Fills diag and edge values and the
 * dense matrix. */
static void make_values(rng *r, int n, int m, const int *ei, const int *ej, double *diag, double *edge,
                        double *A) {
  int i;
  memset(A, 0, (size_t)n * (size_t)n * sizeof *A);
  for (i = 0; i < n; i++) diag[i] = (i % 7 == 0 || n < 3) ? 0.5 + rng_unit(r) : 0.0;
  for (i = 0; i < m; i++) {
    const double w = 0.1 + 9.9 * rng_unit(r);
    edge[i] = -w;
    diag[ei[i]] += w;
    diag[ej[i]] += w;
    A[ei[i] * n + ej[i]] -= w;
    A[ej[i] * n + ei[i]] -= w;
  }
  for (i = 0; i < n; i++) A[i * n + i] += diag[i];
}

/* Factor and solve one random system of the shape against the dense solve. */
static void check_shape(int shape, int n, uint64_t seed, size_t *nnz, int *edges) {
  rng r = {seed};
  int *ei = (int *)malloc(4 * (size_t)n * sizeof(int)), *ej = (int *)malloc(4 * (size_t)n * sizeof(int));
  double *diag = (double *)malloc((size_t)n * sizeof(double)), *edge = (double *)malloc(4 * (size_t)n * sizeof(double));
  double *A = (double *)malloc((size_t)n * (size_t)n * sizeof(double));
  double *x = (double *)malloc((size_t)n * sizeof(double)), *xref = (double *)malloc((size_t)n * sizeof(double));
  mrc__spchol *S = NULL;
  int m, i, round;
  m = make_graph(&r, shape, n, ei, ej);
  assert_ok(mrc__spchol_create(&S, n, m, ei, ej, NULL));
  for (round = 0; round < 3; round++) { /* new values over the same pattern */
    double scale = 0.0;
    make_values(&r, n, m, ei, ej, diag, edge, A);
    for (i = 0; i < n; i++) {
      x[i] = xref[i] = 2.0 * rng_unit(&r) - 1.0;
    }
    assert_ok(mrc__spchol_factor(S, diag, edge));
    mrc__spchol_solve(S, x);
    mrc_test_dense_solve(A, xref, n);
    for (i = 0; i < n; i++) scale = fmax(scale, fabs(xref[i]));
    for (i = 0; i < n; i++) assert_close(x[i], xref[i], 1e-9, 1e-9 * scale);
  }
  *nnz = mrc__spchol_nnz(S);
  *edges = m;
  mrc__spchol_free(S);
  free(ei), free(ej), free(diag), free(edge), free(A), free(x), free(xref);
}

static void test_against_dense(void **state) {
  static const int shapes[] = {CHAIN, TREE, STAR, GRID, RANDOM};
  static const int sizes[] = {1, 2, 3, 10, 64, 200};
  size_t s, k, nnz;
  int edges;
  (void)state;
  for (s = 0; s < sizeof shapes / sizeof *shapes; s++)
    for (k = 0; k < sizeof sizes / sizeof *sizes; k++)
      check_shape(shapes[s], sizes[k], 1000u * s + k + 1u, &nnz, &edges);
}

/* Chains, trees and stars in any numbering factor with no fill: one entry of L per edge (natural
 * order would fill a star numbered from its centre completely). Grids do fill, and still solve
 * (test_against_dense); the count pins that fill is counted at all. */
static void test_no_fill_on_trees(void **state) {
  static const int shapes[] = {CHAIN, TREE, STAR};
  size_t s, nnz;
  int edges, seed;
  (void)state;
  for (s = 0; s < sizeof shapes / sizeof *shapes; s++)
    for (seed = 1; seed <= 5; seed++) {
      check_shape(shapes[s], 300, (uint64_t)(77 * seed + (int)s), &nnz, &edges);
      assert_int_equal(nnz, (size_t)edges);
    }
  check_shape(GRID, 100, 5, &nnz, &edges);
  assert_gt((double)nnz, (double)edges);
}

/* A repeated entry is the sum of its values, in either orientation. */
static void test_repeated_entries(void **state) {
  const int ei[] = {0, 1, 1}, ej[] = {1, 0, 2};
  const double diag[] = {3.0, 5.0, 4.0}, edge[] = {-1.0, -0.5, -2.0};
  /* A = [3 -1.5 0; -1.5 5 -2; 0 -2 4] */
  double A[9] = {3.0, -1.5, 0.0, -1.5, 5.0, -2.0, 0.0, -2.0, 4.0};
  double x[3] = {1.0, 2.0, 3.0}, xref[3] = {1.0, 2.0, 3.0};
  mrc__spchol *S = NULL;
  int i;
  (void)state;
  assert_ok(mrc__spchol_create(&S, 3, 3, ei, ej, NULL));
  assert_int_equal(mrc__spchol_nnz(S), 2);
  assert_ok(mrc__spchol_factor(S, diag, edge));
  mrc__spchol_solve(S, x);
  mrc_test_dense_solve(A, xref, 3);
  for (i = 0; i < 3; i++) assert_close(x[i], xref[i], 1e-14, 1e-14);
  mrc__spchol_free(S);
}

/* Not positive definite: MRC_ERR_SINGULAR, and the next good factorisation works. */
static void test_singular_then_usable(void **state) {
  const int ei[] = {0, 1}, ej[] = {1, 2};
  const double lap[] = {1.0, 2.0, 1.0}, good[] = {2.0, 2.0, 2.0}, edge[] = {-1.0, -1.0};
  const double nan_diag[] = {NAN, 2.0, 2.0};
  double x[3] = {1.0, 0.0, 1.0};
  mrc__spchol *S = NULL;
  (void)state;
  assert_ok(mrc__spchol_create(&S, 3, 2, ei, ej, NULL));
  assert_status(mrc__spchol_factor(S, lap, edge), MRC_ERR_SINGULAR); /* a pure Laplacian */
  assert_status(mrc__spchol_factor(S, nan_diag, edge), MRC_ERR_SINGULAR);
  assert_ok(mrc__spchol_factor(S, good, edge));
  mrc__spchol_solve(S, x); /* [2 -1 0; -1 2 -1; 0 -1 2] x = (1, 0, 1): x = (1, 1, 1) */
  assert_close(x[0], 1.0, 1e-15, 0.0);
  assert_close(x[1], 1.0, 1e-15, 0.0);
  assert_close(x[2], 1.0, 1e-15, 0.0);
  mrc__spchol_free(S);
}

static void test_bad_patterns(void **state) {
  const int ei[] = {0, 1}, ej[] = {1, 1}, ek[] = {1, 3};
  mrc__spchol *S = (mrc__spchol *)&S;
  (void)state;
  assert_status(mrc__spchol_create(NULL, 2, 0, NULL, NULL, NULL), MRC_ERR_NULL);
  assert_status(mrc__spchol_create(&S, 3, 2, NULL, ej, NULL), MRC_ERR_NULL);
  assert_null(S);
  assert_status(mrc__spchol_create(&S, 3, 2, ei, ej, NULL), MRC_ERR_RANGE); /* (1, 1) */
  assert_status(mrc__spchol_create(&S, 3, 2, ei, ek, NULL), MRC_ERR_RANGE); /* node 3 */
  assert_status(mrc__spchol_create(&S, 0, 0, NULL, NULL, NULL), MRC_ERR_RANGE);
  assert_null(S);
  mrc__spchol_free(NULL);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_against_dense),    cmocka_unit_test(test_no_fill_on_trees),
      cmocka_unit_test(test_repeated_entries), cmocka_unit_test(test_singular_then_usable),
      cmocka_unit_test(test_bad_patterns),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
