/* sparse_chol.c -- sparse L D L^T factorisation over a pattern fixed at creation (see
 * sparse_chol.h). Creation does all the graph work once: a minimum-degree ordering simulated on
 * the explicit elimination graph (the node of least degree is eliminated next and its neighbours
 * become a clique; a leaf has one neighbour, so chains and trees are eliminated from their leaves
 * inwards and never fill), the permuted upper triangle of the pattern, and the symbolic
 * factorisation of Liu's elimination tree as in Davis's LDL: the pattern of row k of L is the
 * set of tree nodes reached from the nonzeros of column k of A, and it is stored, in the
 * topological order the numeric step needs, together with the column structure of L. The numeric
 * factorisation is then LDL's up-looking row-by-row sparse triangular solve with every pattern
 * read from those arrays, and the solve is two sweeps over the columns of L. References: T. A.
 * Davis, "Algorithm 849: A concise sparse Cholesky factorization package", ACM TOMS 31 (2005);
 * A. George and J. W. H. Liu, "The evolution of the minimum degree ordering algorithm", SIAM
 * Review 31 (1989). */
#include "sparse_chol.h"

#include <string.h>

struct mrc__spchol {
  mrc_allocator alloc;
  int n, m;
  int *perm, *iperm;  /* perm[k] = original index of pivot k; iperm its inverse */
  int *Ap, *Ai;       /* permuted upper triangle with diagonal, by column (rows <= column) */
  int *diag_slot;     /* where diag[i] goes in Ax */
  int *edge_slot;     /* where edge[e] goes in Ax */
  int *Lp, *Li;       /* strictly lower L by column, rows increasing */
  int *Rp, *Ri;       /* row k of L: the columns it is computed from, topological order */
  int *fill;          /* per column of L, entries computed so far (numeric scratch) */
  double *Ax, *Lx, *D, *Y;
};

static void *spc_alloc(const mrc_allocator *a, size_t count, size_t size) {
  return mrc__calloc(a, count ? count : 1, size);
}

/* ---- minimum-degree ordering on the explicit elimination graph ----------------------------- */

/* Adjacency lists in one pool; a list that outgrows its room moves to the pool's end. */
typedef struct md_graph {
  const mrc_allocator *a;
  int *pool;
  size_t used, cap;
  size_t *start;
  int *len, *room;
} md_graph;

static int md_push(md_graph *g, int u, int v) {
  if (g->len[u] == g->room[u]) {
    const int room = g->room[u] ? 2 * g->room[u] : 4;
    if (g->used + (size_t)room > g->cap) {
      size_t cap = 2 * g->cap;
      int *pool;
      if (cap < g->used + (size_t)room) cap = g->used + (size_t)room;
      pool = (int *)spc_alloc(g->a, cap, sizeof(int));
      if (pool == NULL) return MRC_ERR_NOMEM;
      memcpy(pool, g->pool, g->used * sizeof(int));
      mrc__free(g->a, g->pool);
      g->pool = pool;
      g->cap = cap;
    }
    memcpy(g->pool + g->used, g->pool + g->start[u], (size_t)g->len[u] * sizeof(int));
    g->start[u] = g->used;
    g->used += (size_t)room;
    g->room[u] = room;
  }
  g->pool[g->start[u] + (size_t)g->len[u]++] = v;
  return MRC_OK;
}

static void md_remove(md_graph *g, int u, int v) {
  int *adj = g->pool + g->start[u];
  int i;
  for (i = 0; i < g->len[u]; i++)
    if (adj[i] == v) {
      adj[i] = adj[--g->len[u]];
      return;
    }
}

/* Degree buckets: doubly linked lists of the uneliminated nodes by current degree. */
typedef struct md_buckets {
  int *head, *next, *prev, *deg;
} md_buckets;

static void md_insert(md_buckets *b, int u, int d) {
  b->deg[u] = d;
  b->prev[u] = -1;
  b->next[u] = b->head[d];
  if (b->head[d] >= 0) b->prev[b->head[d]] = u;
  b->head[d] = u;
}

static void md_unlink(md_buckets *b, int u) {
  if (b->prev[u] >= 0)
    b->next[b->prev[u]] = b->next[u];
  else
    b->head[b->deg[u]] = b->next[u];
  if (b->next[u] >= 0) b->prev[b->next[u]] = b->prev[u];
}

/* Eliminates pivot p: p leaves its neighbours' lists and the neighbours become a clique. */
static int md_eliminate(md_graph *g, md_buckets *b, size_t *mark, size_t *stamp, int p, int *mindeg) {
  const int *adj = g->pool + g->start[p];
  const int np = g->len[p];
  int i, j, rc;
  for (i = 0; i < np; i++) md_remove(g, adj[i], p);
  for (i = 0; i < np; i++) {
    const int u = g->pool[g->start[p] + (size_t)i];
    const int nu = g->len[u];
    ++*stamp;
    for (j = 0; j < nu; j++) mark[g->pool[g->start[u] + (size_t)j]] = *stamp;
    for (j = 0; j < np; j++) {
      const int v = g->pool[g->start[p] + (size_t)j];
      if (v == u || mark[v] == *stamp) continue;
      rc = md_push(g, u, v);
      if (rc != MRC_OK) return rc;
    }
  }
  for (i = 0; i < np; i++) {
    const int u = g->pool[g->start[p] + (size_t)i];
    md_unlink(b, u);
    md_insert(b, u, g->len[u]);
    if (g->len[u] < *mindeg) *mindeg = g->len[u];
  }
  return MRC_OK;
}

/* perm[k] = the node eliminated k-th. */
static int md_order(int n, int m, const int *ei, const int *ej, const mrc_allocator *a, int *perm) {
  md_graph g;
  md_buckets b;
  size_t *mark, stamp = 0;
  int *ints, e, k, u, mindeg = 0, rc = MRC_OK;
  memset(&g, 0, sizeof g);
  g.a = a;
  g.cap = 4 * (size_t)n + 2 * (size_t)m;
  g.pool = (int *)spc_alloc(a, g.cap, sizeof(int));
  g.start = (size_t *)spc_alloc(a, (size_t)n, sizeof(size_t));
  mark = (size_t *)spc_alloc(a, (size_t)n, sizeof(size_t));
  ints = (int *)spc_alloc(a, 6 * (size_t)n, sizeof(int));
  if (g.pool == NULL || g.start == NULL || mark == NULL || ints == NULL) {
    rc = MRC_ERR_NOMEM;
    goto done;
  }
  g.len = ints;
  g.room = ints + n;
  b.head = ints + 2 * n;
  b.next = ints + 3 * n;
  b.prev = ints + 4 * n;
  b.deg = ints + 5 * n;
  /* Every list starts with room 4; distinct neighbours only. */
  for (u = 0; u < n; u++) {
    g.start[u] = 4 * (size_t)u;
    g.room[u] = 4;
  }
  g.used = 4 * (size_t)n;
  for (e = 0; e < m && rc == MRC_OK; e++) {
    const int i = ei[e], j = ej[e];
    const int *adj = g.pool + g.start[i];
    int q, seen = 0;
    for (q = 0; q < g.len[i]; q++) seen |= adj[q] == j;
    if (!seen) {
      rc = md_push(&g, i, j);
      if (rc == MRC_OK) rc = md_push(&g, j, i);
    }
  }
  if (rc != MRC_OK) goto done;
  for (u = 0; u < n; u++) b.head[u] = -1;
  for (u = n - 1; u >= 0; u--) md_insert(&b, u, g.len[u]);
  for (k = 0; k < n; k++) {
    int p;
    while (b.head[mindeg] < 0) mindeg++;
    p = b.head[mindeg];
    md_unlink(&b, p);
    perm[k] = p;
    rc = md_eliminate(&g, &b, mark, &stamp, p, &mindeg);
    if (rc != MRC_OK) break;
  }
done:
  mrc__free(a, g.pool);
  mrc__free(a, g.start);
  mrc__free(a, mark);
  mrc__free(a, ints);
  return rc;
}

/* ---- symbolic factorisation ---------------------------------------------------------------- */

/* The permuted upper triangle: column k holds the rows i <= k of A(perm, perm), duplicates merged;
 * diag_slot and edge_slot say where each given value is summed. */
static int build_upper(mrc__spchol *S, const int *ei, const int *ej) {
  const int n = S->n, m = S->m;
  int *count, *where, *raw_row, k, e, q;
  int rc = MRC_OK;
  count = (int *)spc_alloc(&S->alloc, (size_t)n + 1, sizeof(int));
  where = (int *)spc_alloc(&S->alloc, (size_t)n, sizeof(int));
  raw_row = (int *)spc_alloc(&S->alloc, (size_t)n + (size_t)m, sizeof(int));
  S->Ap = (int *)spc_alloc(&S->alloc, (size_t)n + 1, sizeof(int));
  S->Ai = (int *)spc_alloc(&S->alloc, (size_t)n + (size_t)m, sizeof(int));
  S->diag_slot = (int *)spc_alloc(&S->alloc, (size_t)n, sizeof(int));
  S->edge_slot = (int *)spc_alloc(&S->alloc, (size_t)m, sizeof(int));
  if (count == NULL || where == NULL || raw_row == NULL || S->Ap == NULL || S->Ai == NULL ||
      S->diag_slot == NULL || S->edge_slot == NULL) {
    rc = MRC_ERR_NOMEM;
    goto done;
  }
  /* Bucket the entries by column, in raw positions, then merge duplicates column by column. */
  for (k = 0; k < n; k++) count[k + 1] = 1;
  for (e = 0; e < m; e++) {
    const int a = S->iperm[ei[e]], b = S->iperm[ej[e]];
    count[(a > b ? a : b) + 1]++;
  }
  for (k = 0; k < n; k++) count[k + 1] += count[k];
  {
    int *raw_slot = S->Ai; /* reused: raw position -> merged position */
    int *fillp = where;
    for (k = 0; k < n; k++) fillp[k] = count[k];
    for (k = 0; k < n; k++) {
      const int pos = fillp[k]++;
      raw_row[pos] = k;
      S->diag_slot[S->perm[k]] = pos; /* raw for now */
    }
    for (e = 0; e < m; e++) {
      const int a = S->iperm[ei[e]], b = S->iperm[ej[e]];
      const int col = a > b ? a : b, pos = fillp[col]++;
      raw_row[pos] = a < b ? a : b;
      S->edge_slot[e] = pos;
    }
    for (k = 0; k < n; k++) where[k] = -1;
    q = 0;
    for (k = 0; k < n; k++) {
      int p;
      S->Ap[k] = q;
      for (p = count[k]; p < count[k + 1]; p++) {
        const int r = raw_row[p];
        if (where[r] < S->Ap[k]) where[r] = q++;
        raw_slot[p] = where[r];
      }
    }
    S->Ap[n] = q;
    for (k = 0; k < n; k++) S->diag_slot[k] = raw_slot[S->diag_slot[k]];
    for (e = 0; e < m; e++) S->edge_slot[e] = raw_slot[S->edge_slot[e]];
    /* rows of the merged entries, overwriting the raw map from the front (q <= raw positions) */
    for (k = 0; k < n; k++) where[k] = -1;
    for (k = 0; k < n; k++) {
      int p;
      for (p = count[k]; p < count[k + 1]; p++) {
        const int r = raw_row[p], slot = raw_slot[p];
        if (where[r] != slot) {
          where[r] = slot;
          S->Ai[slot] = r;
        }
      }
    }
  }
done:
  mrc__free(&S->alloc, count);
  mrc__free(&S->alloc, where);
  mrc__free(&S->alloc, raw_row);
  return rc;
}

/* Row k's pattern: the etree paths from the nonzeros of column k of A, in topological order into
 * stack[top..n) (returns top). */
static int row_pattern(const mrc__spchol *S, const int *parent, int *flag, int *stack, int k) {
  int p, top = S->n;
  flag[k] = k;
  for (p = S->Ap[k]; p < S->Ap[k + 1]; p++) {
    int i = S->Ai[p], len = 0;
    if (i >= k) continue;
    for (; flag[i] != k; i = parent[i]) {
      stack[len++] = i; /* the front of the stack holds the path while it is walked */
      flag[i] = k;
    }
    while (len > 0) stack[--top] = stack[--len];
  }
  return top;
}

static int symbolic(mrc__spchol *S) {
  const int n = S->n;
  int *parent, *flag, *stack, *colcount, k, rc = MRC_OK;
  parent = (int *)spc_alloc(&S->alloc, (size_t)n, sizeof(int));
  flag = (int *)spc_alloc(&S->alloc, (size_t)n, sizeof(int));
  stack = (int *)spc_alloc(&S->alloc, (size_t)n, sizeof(int));
  colcount = (int *)spc_alloc(&S->alloc, (size_t)n, sizeof(int));
  S->Lp = (int *)spc_alloc(&S->alloc, (size_t)n + 1, sizeof(int));
  S->Rp = (int *)spc_alloc(&S->alloc, (size_t)n + 1, sizeof(int));
  if (parent == NULL || flag == NULL || stack == NULL || colcount == NULL || S->Lp == NULL || S->Rp == NULL) {
    rc = MRC_ERR_NOMEM;
    goto done;
  }
  /* Elimination tree and counts (LDL's symbolic pass). */
  for (k = 0; k < n; k++) {
    int p;
    parent[k] = -1;
    flag[k] = k;
    S->Rp[k + 1] = 0;
    for (p = S->Ap[k]; p < S->Ap[k + 1]; p++) {
      int i = S->Ai[p];
      if (i >= k) continue;
      for (; flag[i] != k; i = parent[i]) {
        if (parent[i] == -1) parent[i] = k;
        colcount[i]++;
        S->Rp[k + 1]++;
        flag[i] = k;
      }
    }
  }
  S->Lp[0] = S->Rp[0] = 0;
  for (k = 0; k < n; k++) {
    S->Lp[k + 1] = S->Lp[k] + colcount[k];
    S->Rp[k + 1] += S->Rp[k];
  }
  S->Li = (int *)spc_alloc(&S->alloc, (size_t)S->Lp[n], sizeof(int));
  S->Ri = (int *)spc_alloc(&S->alloc, (size_t)S->Lp[n], sizeof(int));
  S->Lx = (double *)spc_alloc(&S->alloc, (size_t)S->Lp[n], sizeof(double));
  if (S->Li == NULL || S->Ri == NULL || S->Lx == NULL) {
    rc = MRC_ERR_NOMEM;
    goto done;
  }
  /* Row patterns and the row indices of L (columns filled in increasing row order). */
  for (k = 0; k < n; k++) {
    flag[k] = -1;
    colcount[k] = 0;
  }
  for (k = 0; k < n; k++) {
    int top = row_pattern(S, parent, flag, stack, k), q = S->Rp[k];
    for (; top < n; top++) {
      const int i = stack[top];
      S->Ri[q++] = i;
      S->Li[S->Lp[i] + colcount[i]++] = k;
    }
  }
done:
  mrc__free(&S->alloc, parent);
  mrc__free(&S->alloc, flag);
  mrc__free(&S->alloc, stack);
  mrc__free(&S->alloc, colcount);
  return rc;
}

/* ---- life cycle ---------------------------------------------------------------------------- */

int mrc__spchol_create(mrc__spchol **out, int n, int m, const int *ei, const int *ej, const mrc_allocator *alloc) {
  mrc_allocator a;
  mrc__spchol *S;
  int e, k, rc;
  if (out == NULL) return MRC_ERR_NULL;
  *out = NULL;
  if (m > 0 && (ei == NULL || ej == NULL)) return MRC_ERR_NULL;
  if (n < 1 || m < 0) return MRC_ERR_RANGE;
  for (e = 0; e < m; e++)
    if (ei[e] < 0 || ei[e] >= n || ej[e] < 0 || ej[e] >= n || ei[e] == ej[e]) return MRC_ERR_RANGE;
  mrc__allocator_init(&a, alloc);
  S = (mrc__spchol *)mrc__calloc(&a, 1, sizeof *S);
  if (S == NULL) return MRC_ERR_NOMEM;
  S->alloc = a;
  S->n = n;
  S->m = m;
  S->perm = (int *)spc_alloc(&a, (size_t)n, sizeof(int));
  S->iperm = (int *)spc_alloc(&a, (size_t)n, sizeof(int));
  S->fill = (int *)spc_alloc(&a, (size_t)n, sizeof(int));
  S->D = (double *)spc_alloc(&a, (size_t)n, sizeof(double));
  S->Y = (double *)spc_alloc(&a, (size_t)n, sizeof(double));
  rc = (S->perm && S->iperm && S->fill && S->D && S->Y) ? MRC_OK : MRC_ERR_NOMEM;
  if (rc == MRC_OK) rc = md_order(n, m, ei, ej, &a, S->perm);
  if (rc == MRC_OK) {
    for (k = 0; k < n; k++) S->iperm[S->perm[k]] = k;
    rc = build_upper(S, ei, ej);
  }
  if (rc == MRC_OK) rc = symbolic(S);
  if (rc == MRC_OK) {
    S->Ax = (double *)spc_alloc(&a, (size_t)S->Ap[n], sizeof(double));
    if (S->Ax == NULL) rc = MRC_ERR_NOMEM;
  }
  if (rc != MRC_OK) {
    mrc__spchol_free(S);
    return rc;
  }
  *out = S;
  return MRC_OK;
}

void mrc__spchol_free(mrc__spchol *S) {
  mrc_allocator a;
  if (S == NULL) return;
  a = S->alloc;
  mrc__free(&a, S->perm);
  mrc__free(&a, S->iperm);
  mrc__free(&a, S->Ap);
  mrc__free(&a, S->Ai);
  mrc__free(&a, S->diag_slot);
  mrc__free(&a, S->edge_slot);
  mrc__free(&a, S->Lp);
  mrc__free(&a, S->Li);
  mrc__free(&a, S->Rp);
  mrc__free(&a, S->Ri);
  mrc__free(&a, S->fill);
  mrc__free(&a, S->Ax);
  mrc__free(&a, S->Lx);
  mrc__free(&a, S->D);
  mrc__free(&a, S->Y);
  mrc__free(&a, S);
}

size_t mrc__spchol_nnz(const mrc__spchol *S) { return (size_t)S->Lp[S->n]; }

const int *mrc__spchol_perm(const mrc__spchol *S) { return S->perm; }

/* ---- numeric factorisation and solve ------------------------------------------------------- */

int mrc__spchol_factor(mrc__spchol *S, const double *diag, const double *edge) {
  const int n = S->n;
  double *Y = S->Y, *Ax = S->Ax, *Lx = S->Lx, *D = S->D;
  int k, e;
  memset(Ax, 0, (size_t)S->Ap[n] * sizeof *Ax);
  for (k = 0; k < n; k++) Ax[S->diag_slot[k]] += diag[k];
  for (e = 0; e < S->m; e++) Ax[S->edge_slot[e]] += edge[e];
  for (k = 0; k < n; k++) S->fill[k] = 0;
  for (k = 0; k < n; k++) {
    int p, q;
    double dk;
    for (p = S->Ap[k]; p < S->Ap[k + 1]; p++) Y[S->Ai[p]] += Ax[p];
    dk = Y[k];
    Y[k] = 0.0;
    /* Row k of L by a sparse triangular solve against the rows above it. */
    for (q = S->Rp[k]; q < S->Rp[k + 1]; q++) {
      const int i = S->Ri[q];
      const int end = S->Lp[i] + S->fill[i];
      const double yi = Y[i];
      double lki;
      Y[i] = 0.0;
      for (p = S->Lp[i]; p < end; p++) Y[S->Li[p]] -= Lx[p] * yi;
      lki = yi / D[i];
      dk -= lki * yi;
      Lx[end] = lki;
      S->fill[i]++;
    }
    if (!(dk > 0.0 && dk < HUGE_VAL)) {
      memset(Y, 0, (size_t)n * sizeof *Y);
      return MRC_ERR_SINGULAR;
    }
    D[k] = dk;
  }
  return MRC_OK;
}

void mrc__spchol_solve(mrc__spchol *S, double *b) {
  const int n = S->n;
  double *x = S->Y; /* zero between factorisations, and left zero again */
  int k, p;
  for (k = 0; k < n; k++) x[k] = b[S->perm[k]];
  for (k = 0; k < n; k++) {
    const double xk = x[k];
    for (p = S->Lp[k]; p < S->Lp[k + 1]; p++) x[S->Li[p]] -= S->Lx[p] * xk;
  }
  for (k = n - 1; k >= 0; k--) {
    double xk = x[k] / S->D[k];
    for (p = S->Lp[k]; p < S->Lp[k + 1]; p++) xk -= S->Lx[p] * x[S->Li[p]];
    x[k] = xk;
  }
  for (k = 0; k < n; k++) {
    b[S->perm[k]] = x[k];
    x[k] = 0.0;
  }
}
