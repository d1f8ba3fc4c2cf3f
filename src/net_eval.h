/* net_eval.h -- the network's compiled evaluator, private to the files that own the network
 * (network.c, net_form.c through mrc__net_kinematics and mrc__net_rhs). At finalisation the
 * elements are laid out by kind in arrays of their own (springs, dashpots, MRAs, elements with
 * modes) with the parameters each evaluation reads and the state indices it writes, the nodes as
 * lists of where their positions and velocities come from, and the massless nodes with the
 * elements at each of them in element order. Every formulation evaluates through mrc__eval_run,
 * which fills the network's work arrays (and the view a run reads) in the same arithmetic, in the
 * same order, as the element laws written one at a time. */
#ifndef MRC_NET_EVAL_H
#define MRC_NET_EVAL_H

#include "net_impl.h"

typedef struct mrc__eval mrc__eval;

/* Lays the finalised state layout of net out for evaluation (net->ev); the massless-node clusters
 * are analysed once here. Errors: MRC_ERR_NOMEM (message in the network). */
int mrc__eval_build(mrc_net *net);
void mrc__eval_free(mrc__eval *ev, const mrc_allocator *alloc);
/* Copies the parameters that setters may change after finalisation (masses, spring and dashpot
 * coefficients, MRA parameters and voltage modes, fixed positions) into the layout again. */
void mrc__eval_refresh(mrc_net *net);
/* Evaluates the network at (t, y): positions, velocities (massless ones solved), compression,
 * rate and force of every element, node force sums (wx, wv, wd, wdd, wf, wfs, and wz in the
 * hysteresis formulation); with dydt != NULL also the commanded voltages (wvolt) and the
 * right-hand side. Errors: MRC_ERR_SINGULAR (a massless node lost its damping), those of a
 * voltage controller. */
int mrc__eval_run(mrc_net *net, double t, const double *y, double *dydt);

/* Solves C u = col in place for the massless nodes (col indexed by massless index, n_ml entries)
 * with the velocity system of the latest evaluation. */
void mrc__eval_solve_massless(mrc_net *net, double *col);

#endif /* MRC_NET_EVAL_H */
