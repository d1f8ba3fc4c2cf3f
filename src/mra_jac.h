/* mra_jac.h -- the derivatives of the MRA's laws (Spencer's model, eqs 1-7, as in internal.h)
 * that the network's analytic Jacobian (net_jac.c) assembles: of the element contract's f0 and c,
 * and of the state derivatives (ydot, zdot, udot) with respect to the stroke, its rate and the
 * state, per device, at the voltage filter's state u. Implemented in mra.c beside the laws. */
#ifndef MRC_MRA_JAC_H
#define MRC_MRA_JAC_H

#include "internal.h"

/* Entries of mrc__mra_affine_partials. */
enum { MRC__MRA_DF0_DD = 0, MRC__MRA_DF0_DY, MRC__MRA_DF0_DZ, MRC__MRA_DF0_DU, MRC__MRA_DC_DU, MRC__MRA_AFFINE_PARTIALS };
/* Arguments of mrc__mra_derivs_partials: stroke d, rate ddot, state y, z, u. */
enum { MRC__MRA_P_D = 0, MRC__MRA_P_DDOT, MRC__MRA_P_Y, MRC__MRA_P_Z, MRC__MRA_P_U };

/* df0/dd, df0/dy, df0/dz, df0/du and dc/du of one device at state s and stroke d (c depends on u
 * only) into g[MRC__MRA_AFFINE_PARTIALS]. */
void mrc__mra_affine_partials(const double *p, const double *s, double d, double *g);
/* J[k][a] = d(ds_k)/d(argument a) of the state derivatives (ydot, zdot, udot) by eqs 2, 3, 7 at
 * stroke d and rate ddot (the command v enters udot additively: d/dt only). At w = ddot - ydot = 0
 * the kink of |w| contributes 0 (the mean of the two one-sided derivatives). */
void mrc__mra_derivs_partials(const double *p, const double *s, double d, double ddot, double J[3][5]);
/* dz/dw of the Bouc-Wen law along a stretch of direction sense (+1 or -1, the sign of wdot):
 * A - (gamma sense sgn(z) + beta) |z|^n, eq 3 divided by wdot. */
double mrc__mra_dz_dw(const double *p, double z, double sense);

#endif /* MRC_MRA_JAC_H */
