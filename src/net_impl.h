/* net_impl.h -- private layout of a network, shared by the files that own it: network.c
 * (building, the right-hand side) and net_form.c (the formulations of a run, their events and the
 * read-only view a run gets, declared in net_run.h). No other stage includes it. */
#ifndef MRC_NET_IMPL_H
#define MRC_NET_IMPL_H

#include "hysteresis.h"
#include "net_run.h"

#define MRC__NONE ((size_t)-1)

enum { MRC__VOLT_CONST = 0, MRC__VOLT_SCHED = 1, MRC__VOLT_CTRL = 2 };

typedef struct mrc__node {
  int kind;       /* mrc_node_kind */
  double m;       /* mass, kg (mass nodes) */
  double inv_m;   /* 1/m (mass nodes), 0 otherwise */
  double x0, v0;  /* initial position / velocity (fixed nodes: their position) */
  size_t ix, iv;  /* state indices of x and v, MRC__NONE if not states */
  int ml;         /* index among massless nodes, -1 otherwise */
  int reach;      /* scratch of the floating-node check */
} mrc__node;

typedef struct mrc__element {
  int kind;                       /* mrc_element_kind */
  int a, b;                       /* nodes: vehicle side, barrier side */
  double k, d0;                   /* spring */
  double c;                       /* dashpot */
  double p[MRC_MRA_PARAM_COUNT];  /* MRA parameters */
  double s0[MRC_MRA_STATE_COUNT]; /* MRA initial state */
  int count;                      /* MRA devices in parallel */
  int vmode;                      /* MRC__VOLT_* */
  double volts;                   /* constant commanded voltage */
  double *sched_t, *sched_v;      /* schedule (one allocation, sched_t owns it) */
  size_t sched_n;
  mrc_voltage_fn ctrl;
  void *ctrl_user;
  size_t is; /* first internal state index, MRC__NONE if none */
  size_t ie; /* absorbed-energy state index */
} mrc__element;

struct mrc_net {
  mrc_allocator alloc;
  mrc__node *nodes;
  mrc__element *els;
  int nn, node_cap, ne, el_cap;
  int finalized;
  int n_mass, n_ml, has_ctrl;
  struct mrc__form *form;       /* the hysteresis formulation of a run in progress (MRA z from
                                   the closed form, net_form.c), NULL for the plain one */
  int busy;                     /* 1 while a callback of this network runs (a voltage controller,
                                   a run's monitor): calls on the network then return
                                   MRC_ERR_STATE instead of changing what the caller is using */
  size_t n_state;
  double *work;                 /* one allocation for the arrays below */
  double *wx, *wv, *wfs;        /* per node: position, velocity, sum of element forces */
  double *wd, *wdd, *wf0, *wc;  /* per element: compression, rate, affine parts */
  double *wf, *wvolt, *wz;      /* per element: force, commanded voltage, closed-form z */
  double *wdiag, *wedge, *wr;   /* massless-node system C v = r: diagonal, off-diagonal entries
                                   (one per damping element between two massless nodes), r */
  struct mrc__spchol *chol;     /* its sparse factorisation, pattern fixed at finalisation */
  char err[MRC_ERRMSG_CAP];
};

/* z of MRA element `elem` in the hysteresis formulation f at relative stroke w = d - y, from the
 * turning reference of the step being evaluated (net_form.c). */
double mrc__form_mra_z(const struct mrc__form *f, int elem, double w);

/* Position of node i at state y. */
static inline double mrc__node_x(const mrc_net *net, const double *y, int i) {
  const mrc__node *nd = &net->nodes[i];
  return nd->ix != MRC__NONE ? y[nd->ix] : nd->x0;
}

/* Fills wx, wv (massless velocities solved), wd, wdd, wf0, wc, wf, wfs (and wz in a
 * hysteresis-exact run) from state y. */
int mrc__net_kinematics(mrc_net *net, const double *y);
/* dydt at (t, y) of a finalised network, unscreened: what the integrators call through a run's
 * formulation (they screen states and derivatives themselves, and a non-finite derivative
 * rejects the step rather than aborting it). mrc_net_rhs is this plus the screening. */
int mrc__net_rhs(mrc_net *net, double t, const double *y, double *dydt);

#endif /* MRC_NET_IMPL_H */
