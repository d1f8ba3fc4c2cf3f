/* net_run.h -- what a crash run may know of a network: a read-only view of its node and element
 * outputs after an evaluation, the formulation chosen for the run (how the state is evaluated:
 * plain, or with the Bouc-Wen variable of every MRA in closed form), the formulation's events as
 * switching functions, and the evaluation of single quantities from the few state components they
 * depend on. The network owns all of it (net_form.c); the run sees no node or element struct, so
 * the arrows stay sim -> network -> mra. Nothing here is part of the public interface.
 *
 * Events. A formulation reports a number of switching functions g_j(t, y). Each is >= 0 while
 * its element stays in its current mode (a hysteresis stretch of one direction; later a contact
 * open or closed, a crush element loading or unloading); the mode ends where g_j becomes
 * negative. The run locates that time on the integrator's dense output, applies the switch of j
 * there (which may change the state: restart data) and continues the integration, so no step ever
 * straddles a kink. The per-step data of the formulation (for the hysteresis: each MRA's turning
 * reference) is saved into caller-provided buffers, so that a run can evaluate the dense output
 * of a step it has already left with the data that was valid in it. */
#ifndef MRC_NET_RUN_H
#define MRC_NET_RUN_H

#include "internal.h"

/* Node and element outputs of the latest evaluation (mrc__form_eval or mrc__form_rhs). */
typedef struct mrc__net_view {
  int nn, ne;
  size_t n_state;
  const double *x, *v, *a;            /* per node: m, m/s, m/s^2 (0 for fixed and massless) */
  const double *d, *ddot, *f, *volts; /* per element: compression, rate, force; commanded V
                                         (MRA elements, after mrc__form_rhs only) */
  const double *mass;                 /* per node: kg for mass nodes, 0 otherwise */
  const int *node_kind;               /* per node: mrc_node_kind */
  const int *elem_kind;               /* per element: mrc_element_kind */
  const size_t *is;                   /* per element: first internal state index (MRA: y, z, u),
                                         MRC__NO_STATE for none */
  const size_t *ie;                   /* per element: absorbed-energy state index */
} mrc__net_view;

#define MRC__NO_STATE ((size_t)-1)

/* Quantities that can be evaluated one at a time (mrc__form_stencil, mrc__form_local). */
enum {
  MRC__Q_NODE_X = 0,
  MRC__Q_NODE_V = 1,
  MRC__Q_NODE_A = 2,
  MRC__Q_ELEM_D = 3,
  MRC__Q_ELEM_DDOT = 4,
  MRC__Q_ELEM_F = 5,
  MRC__Q_ELEM_E = 6
};

/* ---- the network as a run sees it ------------------------------------------------------------ */
/* The network's message buffer (MRC_ERRMSG_CAP bytes), its allocator, and whether it is
 * finalised. */
char *mrc__net_errbuf(mrc_net *net);
const mrc_allocator *mrc__net_allocator(const mrc_net *net);
int mrc__net_is_finalized(const mrc_net *net);
/* The busy flag: 1 while a callback of this network runs (calls on it then return MRC_ERR_STATE). */
int mrc__net_busy(const mrc_net *net);
void mrc__net_set_busy(mrc_net *net, int busy);

/* ---- a formulation for one run ---------------------------------------------------------------- */
typedef struct mrc__form mrc__form;

/* Opens formulation `formulation` (mrc_formulation) of the finalised network for a run. The
 * network evaluates in that formulation until mrc__form_close. Errors (message in the network):
 * MRC_ERR_VALUE (unknown formulation), MRC_ERR_NOMEM. */
int mrc__form_open(mrc_net *net, int formulation, mrc__form **out);
/* Returns the network to the plain formulation and frees the object; NULL is a no-op. */
void mrc__form_close(mrc__form *f);
/* The view of the latest evaluation (valid as long as the formulation is open). */
const mrc__net_view *mrc__form_view(const mrc__form *f);

/* Kinematics at (t, y): positions, velocities (massless ones solved), element compression, rate
 * and force, node accelerations. No controller runs. */
int mrc__form_eval(mrc__form *f, double t, const double *y);
/* The right-hand side at (t, y) into dydt, with everything mrc__form_eval fills and the commanded
 * voltages. */
int mrc__form_rhs(mrc__form *f, double t, const double *y, double *dydt);
/* The right-hand side as an mrc_rhs_fn, user = the formulation. It leaves the view as
 * mrc__form_rhs does except the node accelerations, which only mrc__form_view_complete fills. */
int mrc__form_rhs_callback(double t, const double *y, double *dydt, void *form);
/* Completes the view of the latest callback evaluation (the node accelerations), so that the
 * view at a step end is read from the integrator's own evaluation there. */
void mrc__form_view_complete(mrc__form *f);

/* Which states are outputs no derivative depends on (is_output[i] = 1; n_state entries; returns
 * their number): every element's absorbed energy (no element law reads one) and, in the
 * hysteresis formulation, each MRA's z, carried beside its closed form. For the integrator's
 * stage matrix (mrc__ode_set_outputs). */
size_t mrc__form_outputs(const mrc__form *f, unsigned char *is_output);

/* Which states enter the integrator's error norm (in_norm[i] = 1; n_state entries). In the
 * hysteresis formulation every state but each MRA's z: the right-hand side, the reports and every
 * switch use z's closed form of the relative stroke w = d - y, and the integrated z only carries
 * the closed form's rate along (nothing reads it back, and a switch resets it to the closed form).
 * Its error estimate is the Bouc-Wen rate's kink at a reversal, which the step across a reversal
 * must not be rejected for: the steps then follow x, v, y and u, as a solver without z does. The
 * energies stay in: they are outputs a run reports to the run's tolerance (docs/numerics.md,
 * "Step control on closed-form and bookkeeping states", has the measurements). The plain
 * formulation keeps every state in the norm. Returns the number of components left out. */
size_t mrc__form_error_mask(const mrc__form *f, unsigned char *in_norm);

/* Checks that the run can start at (t, y) in this formulation and sets its per-step data there
 * (one evaluation). Errors: MRC_ERR_METHOD (an MRA whose law has no closed form), MRC_ERR_VALUE
 * (a state the formulation cannot start from), those of the evaluation. */
int mrc__form_start(mrc__form *f, double t, const double *y);
/* Number of switching functions (0 for the plain formulation). */
size_t mrc__form_switch_count(const mrc__form *f);
/* Values g[j] of every switching function after an evaluation (mrc__form_eval or _rhs) at y. */
void mrc__form_switches(const mrc__form *f, const double *y, double *g);
/* What the integration resolves of MRA reversal j at state y (after an evaluation there), to first
 * order in state errors of the error test's scales atol + rtol |y_i|: returns the resolution of
 * its switching function's rate wdot, sum_i |d wdot / d y_i| (atol + rtol |y_i|) over the states
 * it depends on (the ends' positions and the mass ends' velocities, the device's y and u), and
 * *stroke gets that of the relative stroke w = x_a - x_b - y (the sum of the scales of its
 * states). 0 and 0 for contact and crush elements. */
double mrc__form_switch_resolution(const mrc__form *f, size_t j, const double *y, double rtol, double atol,
                                   double *stroke);
/* How far along its stretch MRA reversal j is at y: s w, with s the stretch's direction (it grows
 * while the stretch goes on); 0 for contact and crush elements. */
double mrc__form_switch_position(const mrc__form *f, size_t j, const double *y);
/* The decay rate (1/s) of MRA reversal j's internal coordinate on the stretch in use at y, the
 * magnitude of d(ydot)/dy = -(alpha dz/dw + k0) / (c0 + c1) with z = y's z (set by a switch) and
 * dz/dw in the stretch's direction: on the branch a reversal enters, the fastest mode the
 * integration meets next (about 1600 1/s for the paper's device unloading, at every speed). 0 for
 * contact and crush elements. */
double mrc__form_switch_stiffness(const mrc__form *f, size_t j, const double *y);
/* Switching function j as the rate of a quantity linear in the state, g_j = d/dt sum_i coef[i]
 * y[idx[i]] (at most 3 terms): an MRA's s wdot = s (xdot_a - xdot_b - ydot) in the hysteresis
 * formulation, with s from the data in use. Returns the number of terms, or 0 where g_j needs
 * the network (contact and crush elements). */
size_t mrc__form_switch_linear(const mrc__form *f, size_t j, size_t *idx, double *coef);
/* Applies the switch of function j at state y (the time where g_j has just become negative):
 * writes the restart state into y and updates the per-step data. Returns the element event
 * (mrc_element_event) with its element in *elem and its compression rate in *rate, or -1 (an MRA's
 * reversal, *elem = -1). */
int mrc__form_switch(mrc__form *f, size_t j, double *y, int *elem, double *rate);
/* Writes into y the outputs the formulation knows in closed form at y, from the data in use: each
 * MRA's z in the hysteresis formulation (the integrated z only follows it; what a run reports,
 * and its monitors see, is the z its forces used). Nothing in the plain one. */
void mrc__form_closed_form(const mrc__form *f, double *y);
/* Doubles of per-step data; copies it out, in, or selects a saved copy (NULL = the formulation's
 * own, current data) for the evaluations that follow, without copying. */
size_t mrc__form_data_size(const mrc__form *f);
void mrc__form_save(const mrc__form *f, double *buf);
void mrc__form_load(mrc__form *f, const double *buf);
void mrc__form_use(mrc__form *f, const double *buf);

/* Whether quantity q (MRC__Q_*) of node or element `item` can be evaluated from a few state
 * components alone: those of its own element(s) and, where a massless node's velocity enters,
 * those of the elements of that node's cluster (the massless nodes joined to it by elements that
 * carry a rate, whose velocities are solved together; at most 16 nodes). If so returns 1 with
 * their indices in (*idx)[0..*n) (valid until the next call); else 0 and it needs
 * mrc__form_eval. */
int mrc__form_stencil(mrc__form *f, int q, int item, const size_t **idx, size_t *n);
/* Quantity q of `item` at state y, reading only the components of its stencil (solving the
 * clusters it needs, as the network's evaluation does, so the values are the same). */
double mrc__form_local(mrc__form *f, int q, int item, const double *y);

#endif /* MRC_NET_RUN_H */
