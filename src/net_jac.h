/* net_jac.h -- the analytic Jacobian of a network's right-hand side (net_jac.c), in the
 * formulation of the run in progress, for the Rosenbrock steps of a crash run, and the element
 * derivatives it is assembled from (elements.c, beside the laws). The run sees only the callback
 * and whether it applies; nothing here is part of the public interface. */
#ifndef MRC_NET_JAC_H
#define MRC_NET_JAC_H

#include "internal.h"

struct mrc__element;

/* Whether the network's Jacobian is known analytically: every voltage is a constant or a
 * schedule (a controller's dependence on the state is the user's and not known). */
int mrc__net_has_jacobian(const mrc_net *net);
/* An mrc_jac_fn, user = the network (finalised, in the formulation of its run, if any): df/dy
 * (n x n row-major) and df/dt at (t, y). f is not used (the network is evaluated at y again, as
 * the integrator may have evaluated elsewhere since). Returns 0, or 1 (the step is retried
 * smaller) where the evaluation at y fails (a singular massless-node system). */
int mrc__net_jac_callback(double t, const double *y, const double *f, double *dfdy, double *dfdt, void *net);

/* Of a contact or crush element in mode md at compression d (state y): df0/dd, dc/dd and df0/dh
 * (h the crush element's largest compression, its first internal state); from_state: md is the
 * mode the state gives (mrc__elem_mode_from_state, outside a run), whose data follows h. */
void mrc__elem_affine_partials(const struct mrc__element *e, const double *y, double d, const double *md,
                               int from_state, double *df0_dd, double *dc_dd, double *df0_dh);
/* Of a crush element's internal state derivatives (mrc__elem_derivs): P[k] = the partials of
 * ds_k with respect to (d, ddot, f). */
void mrc__elem_derivs_partials(const struct mrc__element *e, const double *y, double d, double ddot, double f,
                               const double *md, double P[3][3]);

#endif /* MRC_NET_JAC_H */
