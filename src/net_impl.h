/* net_impl.h -- private layout of a network, shared by the files that own it: network.c
 * (building), net_eval.c (the evaluation) and net_form.c (the formulations of a run, their events
 * and the read-only view a run gets, declared in net_run.h). No other stage includes it. */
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
  double gap, expo;               /* contact: gap (m), exponent (1 = linear, else Hunt-Crossley) */
  double ku;                      /* crush: unloading stiffness (N/m) */
  double *curve_d, *curve_f;      /* crush: loading curve (one allocation, curve_d owns it) */
  size_t curve_n;
  int nis;   /* number of internal states (MRA 3, crush 3, else 0) */
  size_t im; /* index among the elements with modes (contact, crush), MRC__NONE for none */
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
  const double *mdata;          /* modes of the elements with modes in the run in progress
                                   (MRC__MODE_DATA per element, the formulation's active data);
                                   NULL outside a run, where modes follow from the state */
  int n_modal;                  /* elements with modes */
  int busy;                     /* 1 while a callback of this network runs (a voltage controller,
                                   a run's monitor): calls on the network then return
                                   MRC_ERR_STATE instead of changing what the caller is using */
  const double *href;           /* the hysteresis formulation's turning references in use, 3 per
                                   MRA element in element order (s, w_r, theta_r: net_form.c's
                                   per-step data), NULL in the plain formulation */
  const mrc__bw *hbw;           /* their closed forms, one per MRA element */
  size_t n_state;
  double *work;                 /* one allocation for the arrays below */
  double *wx, *wv, *wfs;        /* per node: position, velocity, sum of element forces */
  double *wd, *wdd, *wf;        /* per element: compression, rate, force */
  double *wf0, *wc;             /* per element: affine parts (networks with massless nodes) */
  double *wvolt, *wz;           /* per element: commanded voltage, closed-form z */
  double *wml;                  /* per node: scratch of a derivative's massless solve (net_jac.c) */
  struct mrc__eval *ev;         /* the evaluator's layout (net_eval.c), made at finalisation */
  char err[MRC_ERRMSG_CAP];
};

/* z of MRA element `elem` in the hysteresis formulation f at relative stroke w = d - y, from the
 * turning reference of the step being evaluated (net_form.c). */
double mrc__form_mra_z(const struct mrc__form *f, int elem, double w);
/* The direction (+1 or -1, the sign of wdot) of the stretch that reference describes (net_jac.c
 * differentiates the closed form with it). */
double mrc__form_mra_sense(const struct mrc__form *f, int elem);

/* ---- elements with modes (elements.c) -------------------------------------------------------- */
/* Doubles of per-step data per element with modes: the mode, and the crush element's loading
 * segment (loading) or force at its largest compression (unloading, free). */
enum { MRC__MODE_DATA = 2 };
/* Contact modes and crush modes. */
enum { MRC__CONTACT_OPEN = 0, MRC__CONTACT_CLOSED = 1 };
enum { MRC__CRUSH_FREE = 0, MRC__CRUSH_ELASTIC = 1, MRC__CRUSH_LOADING = 2 };
/* Crush internal states, from e->is. */
enum { MRC__CRUSH_HMAX = 0, MRC__CRUSH_DISS = 1, MRC__CRUSH_STORED = 2 };

/* Whether element kind k has modes. */
static inline int mrc__has_modes(int k) { return k == MRC_ELEMENT_CONTACT || k == MRC_ELEMENT_CRUSH; }
/* The mode an element is in at state y with compression d when no run sets it (md[MRC__MODE_DATA]). */
void mrc__elem_mode_from_state(const mrc__element *e, const double *y, double d, double *md);
/* f0 and c of the element in mode md at compression d (state y). */
void mrc__elem_affine(const mrc__element *e, const double *y, double d, const double *md, double *f0, double *c);
/* Its switching function (>= 0 while in mode md) after an evaluation: d, ddot, force f. */
double mrc__elem_switch_value(const mrc__element *e, const double *y, double d, double ddot, double f,
                              const double *md);
/* Applies the switch out of mode md at state y (restart data in md, restart state in y); returns
 * the event (mrc_element_event). */
int mrc__elem_switch(const mrc__element *e, double *y, double d, double ddot, double f, double *md);
/* Derivatives of the internal states into ds (crush: largest compression, dissipated, stored). */
void mrc__elem_derivs(const mrc__element *e, const double *y, double d, double ddot, double f, const double *md,
                      double *ds);

/* The modes of element e (with modes) for an evaluation at state y, compression d: the run's, or
 * those the state gives (into md). */
static inline const double *mrc__net_modes(const mrc_net *net, const mrc__element *e, const double *y, double d,
                                           double *md) {
  if (net->mdata != NULL) return net->mdata + MRC__MODE_DATA * e->im;
  mrc__elem_mode_from_state(e, y, d, md);
  return md;
}

/* The segment [sched_t[lo], sched_t[lo + 1]] of element e's voltage schedule that holds t, for
 * sched_t[0] <= t < sched_t[sched_n - 1] (bisection): where the evaluation interpolates the
 * commanded voltage (net_eval.c) and the Jacobian takes its slope (net_jac.c). */
static inline size_t mrc__sched_segment(const mrc__element *e, double t) {
  size_t lo = 0, hi = e->sched_n - 1;
  while (hi - lo > 1) {
    const size_t mid = (lo + hi) / 2;
    if (e->sched_t[mid] <= t)
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

/* Position of node i at state y. */
static inline double mrc__node_x(const mrc_net *net, const double *y, int i) {
  const mrc__node *nd = &net->nodes[i];
  return nd->ix != MRC__NONE ? y[nd->ix] : nd->x0;
}

/* Fills wx, wv (massless velocities solved), wd, wdd, wf, wfs (and wz in a hysteresis-exact
 * run) from state y (net_eval.c). */
int mrc__net_kinematics(mrc_net *net, const double *y);
/* dydt at (t, y) of a finalised network, unscreened (net_eval.c): what the integrators call
 * through a run's formulation (they screen states and derivatives themselves, and a non-finite
 * derivative rejects the step rather than aborting it). mrc_net_rhs is this plus the screening. */
int mrc__net_rhs(mrc_net *net, double t, const double *y, double *dydt);

#endif /* MRC_NET_IMPL_H */
