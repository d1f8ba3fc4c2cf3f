/* net_jac.c -- the analytic Jacobian df/dy of a network's right-hand side, assembled from the
 * element contract: each element gives the partials of its f0 and c (with the rate held) and of
 * its internal state derivatives (mra.c and elements.c, beside the laws), and the network chains
 * them through the compressions d = x_a - x_b and rates ddot = v_a - v_b. The velocities of
 * massless nodes are functions of the state through their force balance C v = r; by the implicit
 * function theorem their derivatives solve C Dv = R, the same matrix (already factored by the
 * evaluation at y) with right-hand sides R that are the derivatives of r with the velocities held,
 * one column of the state at a time; those rows are the massless positions' rows of the Jacobian,
 * where they are stored as they are found. The absorbed-energy rows differentiate E' = f ddot
 * (quadratic in the state). In the hysteresis-exact formulation every MRA's z is the closed form of
 * its relative stroke w = d - y, so its partials enter through dz/dw = A - (gamma s sgn(z) + beta)
 * |z|^n (s the direction of the stretch, eq 3 over wdot) and the state z has no column. Elements
 * with modes are differentiated in their current mode (a mode switch is an event, never inside a
 * step). A run hands this callback to its Rosenbrock steps instead of central differences, which
 * cost 2 (n + 1) right-hand sides per Jacobian. Nothing allocates: the work is the Jacobian's own
 * array and the network's work arrays. */
#include "mra_jac.h"
#include "net_impl.h"
#include "net_jac.h"
#include "net_eval.h"

#include <string.h>

/* The partials of one element's force with its rate held (the sparse row p of the derivation),
 * its damping c, and for the rows of its own states the pieces they are made of. */
typedef struct netjac_elem {
  size_t idx[5];
  double val[5];
  int m;
  double c;
} netjac_elem;

static void netjac_push(netjac_elem *P, size_t idx, double val) {
  if (idx == MRC__NONE || val == 0.0) return;
  P->idx[P->m] = idx;
  P->val[P->m] = val;
  P->m++;
}

/* d(d)/dy: +1 at x_a, -1 at x_b (nodes whose positions are states). */
static void netjac_push_d(const mrc_net *net, const mrc__element *e, netjac_elem *P, double w) {
  netjac_push(P, net->nodes[e->a].ix, w);
  netjac_push(P, net->nodes[e->b].ix, -w);
}

/* The MRA state (y, z, u) of element i as the evaluation used it (z closed form in the hysteresis
 * formulation), and there dz/dw. */
static double netjac_mra_state(const mrc_net *net, int i, const double *y, double *s3) {
  const mrc__element *e = &net->els[i];
  memcpy(s3, y + e->is, MRC_MRA_STATE_COUNT * sizeof(double));
  if (net->form == NULL) return 0.0;
  s3[MRC_MRA_STATE_Z] = net->wz[i];
  return mrc__mra_dz_dw(e->p, s3[MRC_MRA_STATE_Z], mrc__form_mra_sense(net->form, i));
}

/* The damping c of element i at the evaluated state, from its law: the evaluator keeps c only
 * where massless nodes need it. */
static double netjac_damping(const mrc_net *net, int i, const double *y) {
  const mrc__element *e = &net->els[i];
  const double d = net->wd[i];
  double f0 = 0.0, c = 0.0;
  switch (e->kind) {
  case MRC_ELEMENT_SPRING:
    return 0.0;
  case MRC_ELEMENT_DASHPOT:
    return e->c;
  case MRC_ELEMENT_CONTACT:
  case MRC_ELEMENT_CRUSH: {
    double md[MRC__MODE_DATA];
    mrc__elem_affine(e, y, d, mrc__net_modes(net, e, y, d, md), &f0, &c);
    return c;
  }
  default: {
    double s3[MRC_MRA_STATE_COUNT];
    (void)netjac_mra_state(net, i, y, s3);
    mrc__mra_affine(e->p, s3, d, &f0, &c);
    return c * (double)e->count;
  }
  }
}

static void netjac_partials(const mrc_net *net, int i, const double *y, netjac_elem *P) {
  const mrc__element *e = &net->els[i];
  const double d = net->wd[i], ddot = net->wdd[i];
  P->m = 0;
  P->c = netjac_damping(net, i, y);
  switch (e->kind) {
  case MRC_ELEMENT_SPRING:
    netjac_push_d(net, e, P, e->k);
    return;
  case MRC_ELEMENT_DASHPOT:
    return;
  case MRC_ELEMENT_CONTACT:
  case MRC_ELEMENT_CRUSH: {
    double md[MRC__MODE_DATA], df0_dd, dc_dd, df0_dh;
    mrc__elem_affine_partials(e, y, d, mrc__net_modes(net, e, y, d, md), net->mdata == NULL, &df0_dd, &dc_dd,
                              &df0_dh);
    netjac_push_d(net, e, P, df0_dd + dc_dd * ddot);
    if (e->kind == MRC_ELEMENT_CRUSH) netjac_push(P, e->is + MRC__CRUSH_HMAX, df0_dh);
    return;
  }
  default: {
    double s3[MRC_MRA_STATE_COUNT], g[MRC__MRA_AFFINE_PARTIALS];
    const double gz = netjac_mra_state(net, i, y, s3), N = (double)e->count;
    mrc__mra_affine_partials(e->p, s3, d, g);
    if (net->form != NULL) {
      /* z = Z(d - y) */
      netjac_push_d(net, e, P, N * (g[MRC__MRA_DF0_DD] + g[MRC__MRA_DF0_DZ] * gz));
      netjac_push(P, e->is + MRC_MRA_STATE_Y, N * (g[MRC__MRA_DF0_DY] - g[MRC__MRA_DF0_DZ] * gz));
    } else {
      netjac_push_d(net, e, P, N * g[MRC__MRA_DF0_DD]);
      netjac_push(P, e->is + MRC_MRA_STATE_Y, N * g[MRC__MRA_DF0_DY]);
      netjac_push(P, e->is + MRC_MRA_STATE_Z, N * g[MRC__MRA_DF0_DZ]);
    }
    netjac_push(P, e->is + MRC_MRA_STATE_U, N * (g[MRC__MRA_DF0_DU] + g[MRC__MRA_DC_DU] * ddot));
    return;
  }
  }
}

/* row += w * Dv_k, node k's velocity's row (mass: the unit row of its v; massless: its position's
 * row of J, solved before; fixed: none). */
static void netjac_add_dv(const mrc_net *net, double *J, size_t n, double *row, double w, int k) {
  const mrc__node *nd = &net->nodes[k];
  size_t j;
  if (w == 0.0) return;
  if (nd->kind == MRC_NODE_MASS) {
    row[nd->iv] += w;
  } else if (nd->kind == MRC_NODE_MASSLESS) {
    const double *dv = J + nd->ix * n;
    for (j = 0; j < n; ++j) row[j] += w * dv[j];
  }
}

/* row += w * D(ddot) of element e. */
static void netjac_add_rate(const mrc_net *net, double *J, size_t n, double *row, double w, const mrc__element *e) {
  netjac_add_dv(net, J, n, row, w, e->a);
  netjac_add_dv(net, J, n, row, -w, e->b);
}

/* row += w * Df of the element: p + c D(ddot). */
static void netjac_add_force(const mrc_net *net, double *J, size_t n, double *row, double w, const mrc__element *e,
                             const netjac_elem *P) {
  int k;
  for (k = 0; k < P->m; ++k) row[P->idx[k]] += w * P->val[k];
  netjac_add_rate(net, J, n, row, w * P->c, e);
}

/* row += w * D(d) of element e. */
static void netjac_add_stroke(const mrc_net *net, double *row, double w, const mrc__element *e) {
  const size_t ia = net->nodes[e->a].ix, ib = net->nodes[e->b].ix;
  if (ia != MRC__NONE) row[ia] += w;
  if (ib != MRC__NONE) row[ib] -= w;
}

/* The massless velocities' rows: R (the derivatives of r with the velocities held, built as the
 * evaluation builds r, with p for f0 and the known velocities' rows for v) into the massless
 * positions' rows, then C Dv = R column by column through the factors of the evaluation. */
static void netjac_massless(mrc_net *net, const double *y, double *J, size_t n) {
  double *col = net->wml;
  size_t j;
  int i;
  for (i = 0; i < net->ne; i++) {
    const mrc__element *e = &net->els[i];
    const mrc__node *na = &net->nodes[e->a], *nb = &net->nodes[e->b];
    netjac_elem P;
    int k;
    if (na->ml < 0 && nb->ml < 0) continue;
    netjac_partials(net, i, y, &P);
    if (na->ml >= 0) {
      double *row = J + na->ix * n;
      for (k = 0; k < P.m; ++k) row[P.idx[k]] -= P.val[k];
      if (nb->kind == MRC_NODE_MASS) row[nb->iv] += P.c;
    }
    if (nb->ml >= 0) {
      double *row = J + nb->ix * n;
      for (k = 0; k < P.m; ++k) row[P.idx[k]] += P.val[k];
      if (na->kind == MRC_NODE_MASS) row[na->iv] += P.c;
    }
  }
  for (j = 0; j < n; ++j) {
    for (i = 0; i < net->nn; i++)
      if (net->nodes[i].ml >= 0) col[net->nodes[i].ml] = J[net->nodes[i].ix * n + j];
    mrc__eval_solve_massless(net, col);
    for (i = 0; i < net->nn; i++)
      if (net->nodes[i].ml >= 0) J[net->nodes[i].ix * n + j] = col[net->nodes[i].ml];
  }
}

/* The rows of MRA element i's states (y, z, u). */
static void netjac_mra_rows(const mrc_net *net, int i, const double *y, double *J, size_t n) {
  const mrc__element *e = &net->els[i];
  double s3[MRC_MRA_STATE_COUNT], D[3][5];
  const double gz = netjac_mra_state(net, i, y, s3);
  int k;
  mrc__mra_derivs_partials(e->p, s3, net->wd[i], net->wdd[i], D);
  for (k = 0; k < MRC_MRA_STATE_COUNT; ++k) {
    double *row = J + (e->is + (size_t)k) * n;
    double dd = D[k][MRC__MRA_P_D], dy = D[k][MRC__MRA_P_Y], dz = D[k][MRC__MRA_P_Z];
    if (net->form != NULL) {
      dd += dz * gz;
      dy -= dz * gz;
      dz = 0.0;
    }
    netjac_add_stroke(net, row, dd, e);
    netjac_add_rate(net, J, n, row, D[k][MRC__MRA_P_DDOT], e);
    row[e->is + MRC_MRA_STATE_Y] += dy;
    row[e->is + MRC_MRA_STATE_Z] += dz;
    row[e->is + MRC_MRA_STATE_U] += D[k][MRC__MRA_P_U];
  }
}

/* The rows of crush element i's states, from their partials in (d, ddot, f). */
static void netjac_crush_rows(const mrc_net *net, int i, const double *y, double *J, size_t n, const netjac_elem *P) {
  const mrc__element *e = &net->els[i];
  double md[MRC__MODE_DATA], D[3][3];
  int k;
  mrc__elem_derivs_partials(e, y, net->wd[i], net->wdd[i], net->wf[i], mrc__net_modes(net, e, y, net->wd[i], md), D);
  for (k = 0; k < 3; ++k) {
    double *row = J + (e->is + (size_t)k) * n;
    netjac_add_stroke(net, row, D[k][0], e);
    netjac_add_rate(net, J, n, row, D[k][1], e);
    if (D[k][2] != 0.0) netjac_add_force(net, J, n, row, D[k][2], e, P);
  }
}

/* The slope of a voltage schedule at t (the segment schedule_at interpolates on; 0 outside). */
static double netjac_schedule_slope(const mrc__element *e, double t) {
  size_t lo;
  if (e->sched_n < 2 || t < e->sched_t[0] || t >= e->sched_t[e->sched_n - 1]) return 0.0;
  lo = mrc__sched_segment(e, t);
  return (e->sched_v[lo + 1] - e->sched_v[lo]) / (e->sched_t[lo + 1] - e->sched_t[lo]);
}

int mrc__net_has_jacobian(const mrc_net *net) {
  int i;
  if (!net->finalized) return 0;
  for (i = 0; i < net->ne; i++)
    if (net->els[i].kind == MRC_ELEMENT_MRA && net->els[i].vmode == MRC__VOLT_CTRL) return 0;
  return 1;
}

int mrc__net_jac_callback(double t, const double *y, const double *f, double *dfdy, double *dfdt, void *user) {
  mrc_net *net = (mrc_net *)user;
  const size_t n = net->n_state;
  int i;
  (void)f;
  if (mrc__net_kinematics(net, y) != MRC_OK) return 1;
  memset(dfdy, 0, n * n * sizeof(double));
  memset(dfdt, 0, n * sizeof(double));
  if (net->n_ml > 0) netjac_massless(net, y, dfdy, n);
  for (i = 0; i < net->nn; i++) {
    const mrc__node *nd = &net->nodes[i];
    if (nd->kind == MRC_NODE_MASS) dfdy[nd->ix * n + nd->iv] = 1.0;
  }
  for (i = 0; i < net->ne; i++) {
    const mrc__element *e = &net->els[i];
    const mrc__node *na = &net->nodes[e->a], *nb = &net->nodes[e->b];
    netjac_elem P;
    netjac_partials(net, i, y, &P);
    /* accelerations: -f on a, +f on b */
    if (na->kind == MRC_NODE_MASS) netjac_add_force(net, dfdy, n, dfdy + na->iv * n, -na->inv_m, e, &P);
    if (nb->kind == MRC_NODE_MASS) netjac_add_force(net, dfdy, n, dfdy + nb->iv * n, nb->inv_m, e, &P);
    /* E' = f ddot */
    netjac_add_force(net, dfdy, n, dfdy + e->ie * n, net->wdd[i], e, &P);
    netjac_add_rate(net, dfdy, n, dfdy + e->ie * n, net->wf[i], e);
    if (e->kind == MRC_ELEMENT_MRA) {
      netjac_mra_rows(net, i, y, dfdy, n);
      if (e->vmode == MRC__VOLT_SCHED)
        dfdt[e->is + MRC_MRA_STATE_U] = e->p[MRC_MRA_ETA] * netjac_schedule_slope(e, t);
    } else if (e->kind == MRC_ELEMENT_CRUSH) {
      netjac_crush_rows(net, i, y, dfdy, n, &P);
    }
  }
  return 0;
}
