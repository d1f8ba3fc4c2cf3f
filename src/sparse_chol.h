/* sparse_chol.h -- sparse Cholesky (square-root-free, A = L D L^T) of a symmetric positive definite
 * matrix whose sparsity pattern is known once and whose values change at every use: the pattern
 * is given as the diagonal plus a list of off-diagonal entries ("edges" of the matrix's graph);
 * creation chooses a minimum-degree elimination order (a chain or a tree factors with no fill,
 * any graph is accepted) and computes the structure of L (elimination tree, column pointers, row
 * indices and, for each row, the columns it is computed from). Afterwards each factorisation and
 * solve works over that fixed structure in O(nnz(L)) operations and allocates nothing. Private to
 * the library; independent of the network that uses it for its massless-node velocities. */
#ifndef MRC_SPARSE_CHOL_H
#define MRC_SPARSE_CHOL_H

#include "internal.h"

typedef struct mrc__spchol mrc__spchol;

/* Analyses the n x n pattern with the diagonal and the m off-diagonal entries (ei[e], ej[e])
 * (0 <= ei, ej < n, ei != ej; an entry may repeat, its values are then summed; (i, j) and (j, i)
 * are the same entry). n >= 1. Errors: MRC_ERR_NULL, MRC_ERR_RANGE (an index out of range or a
 * diagonal given as an edge), MRC_ERR_NOMEM. */
int mrc__spchol_create(mrc__spchol **out, int n, int m, const int *ei, const int *ej, const mrc_allocator *alloc);
void mrc__spchol_free(mrc__spchol *S);

/* Strictly lower nonzeros of L (the fill is this minus the distinct edges). */
size_t mrc__spchol_nnz(const mrc__spchol *S);
/* The elimination order: perm[k] = the index eliminated k-th (n entries, owned by S). */
const int *mrc__spchol_perm(const mrc__spchol *S);

/* Factorises the matrix with diagonal diag[n] and off-diagonal values edge[m] (in the order of the
 * pattern's edges). MRC_ERR_SINGULAR when a pivot is not positive (or not finite): the matrix is
 * not positive definite; S stays usable for the next factorisation. */
int mrc__spchol_factor(mrc__spchol *S, const double *diag, const double *edge);
/* Solves A x = b in place (b[n] in, x[n] out) with the last successful factorisation. */
void mrc__spchol_solve(mrc__spchol *S, double *b);

#endif /* MRC_SPARSE_CHOL_H */
