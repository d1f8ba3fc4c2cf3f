/* ode_impl.h -- private access to the generic integrators for the crash-run layer, which drives an
 * mrc_ode step by step and must keep the continuous extension of a step after the integrator has
 * moved on (to locate extrema between steps and to interpolate samples), and needs the derivative
 * at the current state without paying for another right-hand side evaluation. A saved step is a
 * flat array of doubles, [t_prev, t, then the method's interpolation coefficients], so the caller
 * can store as many steps as it likes without knowing the method's layout. Nothing here is part of
 * the public interface. */
#ifndef MRC_ODE_IMPL_H
#define MRC_ODE_IMPL_H

#include "internal.h"

/* doubles needed to save the dense output of one accepted step */
size_t mrc__ode_dense_size(const mrc_ode *ode);
/* copies the last accepted step's dense output into buf (mrc__ode_dense_size doubles) */
void mrc__ode_dense_save(const mrc_ode *ode, double *buf);
/* y(t) from a saved buffer, t inside that step; n = system size; method = the ode's method */
void mrc__ode_dense_eval(int method, size_t n, const double *buf, double t, double *y);
/* the derivative f(t, y) at the current time and state (RK45: FSAL stage; RK4: the end
   derivative already computed); pointer valid until the next step; NULL before mrc_ode_init
   (after it, f(t0, y0), which mrc_ode_init evaluates) */
const double *mrc__ode_current_deriv(const mrc_ode *ode);

/* validates an options struct as mrc_ode_create does, with the reason in err (MRC_ERRMSG_CAP
   bytes, may be NULL), so that a caller can report why its integrator could not be created */
int mrc__ode_check_options(const mrc_ode_options *opt, char *err);

#endif /* MRC_ODE_IMPL_H */
