/* ode_impl.h -- private access to the generic integrators for the layers above them. The crash-run
 * layer drives an mrc_ode step by step and must keep the continuous extension of a step after the
 * integrator has moved on (to locate extrema between steps and to interpolate samples), and needs
 * the derivative at the current state without paying for another right-hand side evaluation. A
 * saved step is a flat array of doubles, [t_prev, t, then the method's interpolation
 * coefficients], so the caller can store as many steps as it likes without knowing the method's
 * layout. The MRA device owns an integrator inside its own allocation and restarts it once per
 * host step with the step size it carries. Nothing here is part of the public interface. */
#ifndef MRC_ODE_IMPL_H
#define MRC_ODE_IMPL_H

#include "internal.h"

/* doubles needed to save the dense output of one accepted step */
size_t mrc__ode_dense_size(const mrc_ode *ode);
/* copies the last accepted step's dense output into buf (mrc__ode_dense_size doubles) */
void mrc__ode_dense_save(const mrc_ode *ode, double *buf);
/* RK45's part of mrc__ode_dense_save (dopri5.c): its five coefficient blocks of the last accepted
   step into buf (after the two times), the values of the component-wise path, in one pass. */
void mrc__dopri5_dense_save(const mrc_ode *ode, double *buf);
/* y(t) from a saved buffer, t inside that step; n = system size; method = the ode's method */
void mrc__ode_dense_eval(int method, size_t n, const double *buf, double t, double *y);
/* the same for the m components idx[0..m) only, each written to y[idx[j]] (the others are left
   as they are): what a quantity that reads a few states costs, whatever n is. Same values as
   mrc__ode_dense_eval, bit for bit. */
void mrc__ode_dense_eval_some(int method, size_t n, const double *buf, double t, const size_t *idx, size_t m,
                              double *y);
/* The time derivative of sum_j coef[j] y[idx[j]] on a saved step's dense output at t: the rate of
   a quantity linear in the state, without evaluating the right-hand side. At the step's ends it is
   the derivative the explicit methods interpolate (RK4, RK45: f there, to rounding); RODAS's
   continuous extension need not match f at the ends. 0 for a degenerate step. */
double mrc__ode_dense_rate(int method, size_t n, const double *buf, double t, const size_t *idx, const double *coef,
                           size_t m);
/* 1 when the last accepted step was a Dormand-Prince step (MRC_METHOD_RK45, RK45_HYST, and AUTO
   in its explicit phase): its saved step can be taken again to any time inside it by
   mrc__dopri5_solution. */
int mrc__ode_last_step_dopri5(const mrc_ode *ode);
/* The fifth-order solution y(t0 + h) of one Dormand-Prince step of size h from (t0, y0) through f
   (6 calls): the state a step of the method ending at t0 + h propagates, as accurate as a step
   end, where the continuous extension is one order lower. work: 6 n doubles; y: n (the stage
   states on the way). 0, or the first nonzero status of f (dopri5.c). */
int mrc__dopri5_solution(mrc_rhs_fn f, void *user, size_t n, double t0, const double *y0, double h, double *work,
                         double *y);
/* the derivative f(t, y) at the current time and state (RK45: FSAL stage; RK4 and RODAS: the end
   derivative already computed); pointer valid until the next step; NULL before mrc_ode_init
   (after it, f(t0, y0), which mrc_ode_init evaluates) */
const double *mrc__ode_current_deriv(const mrc_ode *ode);

/* After mrc_ode_step returns MRC_OK, the last right-hand side evaluation of every method was
   f(t, y) at the new time and state (RK45: the FSAL stage; RK4 and RODAS: the end derivative):
   a caller whose callback leaves outputs behind (the network's view) may read them for the step
   end without evaluating again. test_ode checks it for every method. */

/* Continues the integration from (t, y), a state the caller has changed (an event's switch at t,
   inside or at the end of the last step), without a restart: the controller keeps its proposed
   step, no longer than the last accepted one, its PI memory and the statistics (RK4: its fixed
   step, the grid restarts at t); the one
   evaluation f(t, y) becomes the next step's first stage. Dense output is undefined until the
   next step. Errors: MRC_ERR_STATE (not initialised, or busy), MRC_ERR_VALUE (t or y not finite),
   MRC_ERR_CALLBACK / MRC_ERR_NONFINITE from that evaluation (the integrator then needs
   mrc_ode_init). */
int mrc__ode_resume(mrc_ode *ode, double t, const double *y);

/* After a resume into a phase with a fast decay of rate lambda (1/s, > 0; a device's internal
   coordinate on the branch a reversal has just entered): the next step of a method with a real
   stability boundary b (mrc__ode_method.stability) is no longer than 0.4 b / lambda (ode.c,
   CTRL_STIFF_START), so that its first attempt is stable and not rejected for the mode it has
   not met yet. The controller grows the step from there. No effect on a fixed-step method, on one without a
   boundary (RODAS, AUTO in its stiff mode), or for lambda <= 0 or not finite. */
void mrc__ode_limit_stiff(mrc_ode *ode, double lambda);

/* Which components enter the error norm: in_norm[i] != 0 for a state whose error the steps
   control, 0 for an output the integration carries along (a quadrature such as an absorbed
   energy, a value known in closed form), whose error then follows from the others' and is not
   tested. The norm's mean runs over the controlled components; Hairer's starting step uses the
   same norm. NULL (the default) puts every component in, the public behaviour. Kept across
   mrc_ode_init. Errors: MRC_ERR_VALUE (no component left in), MRC_ERR_STATE (busy). */
int mrc__ode_set_error_mask(mrc_ode *ode, const unsigned char *in_norm);

/* Which components are outputs: is_output[i] != 0 for a component no derivative depends on
   (df_j/dy_i = 0 for every j, the caller's promise: an absorbed energy, a value carried beside its
   closed form). RODAS (and AUTO in its stiff phases) then leaves their columns of a difference
   Jacobian at 0 without evaluating them, factors its stage matrix on the other components only
   and solves for the outputs by substitution, which is the same solution in exact arithmetic. The
   other methods are unaffected. NULL (the default) makes every component dynamic, the public
   behaviour. Kept across mrc_ode_init. Errors: MRC_ERR_STATE (busy). */
int mrc__ode_set_outputs(mrc_ode *ode, const unsigned char *is_output);

/* validates an options struct as mrc_ode_create does, with the reason in err (MRC_ERRMSG_CAP
   bytes, may be NULL), so that a caller can report why its integrator could not be created */
int mrc__ode_check_options(const mrc_ode_options *opt, char *err);

/* Bytes of an integrator for n components with the options opt (validated as by mrc_ode_create,
   with the reason in err), for an owner that keeps it inside its own allocation. */
int mrc__ode_footprint(size_t n, const mrc_ode_options *opt, size_t *bytes, char *err);
/* Builds that integrator in mem (mrc__ode_footprint bytes, aligned for double; zeroed here). The
   owner frees mem itself; mrc_ode_free on the result does nothing. NULL if opt is invalid. */
mrc_ode *mrc__ode_place(void *mem, size_t n, const mrc_ode_options *opt);
/* mrc_ode_init for an adaptive method, with the first step h0 (0 = automatic) and the step floor
   hmin (>= 0) given here instead of the options' h and hmin (which a later mrc_ode_init uses
   again). Errors: those of mrc_ode_init, MRC_ERR_METHOD (RK4), MRC_ERR_VALUE (h0, hmin). */
int mrc__ode_restart(mrc_ode *ode, mrc_rhs_fn f, void *user, double t0, const double *y0, double h0, double hmin);

#endif /* MRC_ODE_IMPL_H */
