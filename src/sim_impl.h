/* sim_impl.h -- private layout of a crash run and of its result, shared by the files of the
 * crash-run stage: sim.c (the run's stages: open, start, step, events, samples, finish),
 * peaks.c (extrema and zero crossings located on the dense output) and result.c (the result and
 * its accessors). The run sees the network only through net_run.h and the integrator through
 * ode_impl.h. Nothing here is part of the public interface. */
#ifndef MRC_SIM_IMPL_H
#define MRC_SIM_IMPL_H

#include "net_run.h"
#include "ode_impl.h"

enum { MRC__MON_NODE = 3, MRC__MON_ELEM = 4 }; /* built-in extrema per node / per element */
enum { MRC__NODE_SERIES = 3, MRC__ELEM_SERIES = 8 }; /* stored series per node / element */

/* One zero crossing of a user monitor value. */
typedef struct mrc__crossing {
  double t;
  size_t k;
  int dir;
} mrc__crossing;

/* One mode switch of a contact or crush element. */
typedef struct mrc__elem_event {
  double t, rate;
  int elem, kind;
} mrc__elem_event;

struct mrc_result {
  mrc_allocator alloc;
  int nn, ne;
  size_t ns;               /* samples */
  size_t n_state;          /* state size */
  double *t;               /* ns */
  double *node;            /* MRC__NODE_SERIES x nn x ns */
  double *elem;            /* MRC__ELEM_SERIES x ne x ns */
  double *ke;              /* ns: kinetic energy */
  double *peak_v, *peak_t; /* built-in extrema */
  int64_t peaks;           /* the kinds located (mrc_sim_options.peaks) */
  int *mra;                /* per element: 1 for an MRA */
  double *y_end;
  int64_t stats[MRC_STAT_COUNT];
  size_t nm;               /* user monitors */
  double *mon_v, *mon_t;   /* 2 nm: [2k] the maximum of g_k, [2k + 1] the minimum */
  mrc__crossing *cross;    /* in time order; grows by doubling (never per step) */
  size_t n_cross, cap_cross;
  double ke0, res_max, res_end; /* work-energy balance */
  mrc__elem_event *ev;     /* element mode switches, in time order; grows by doubling */
  size_t n_ev, cap_ev;
};

/* The run's working set. Watched quantities: nb built-in ones (MRC__MON_NODE per node, then
 * MRC__MON_ELEM per element), then two per user monitor (+g_k and -g_k, whose maxima are g_k's
 * maximum and minus its minimum). */
typedef struct mrc__run {
  mrc_net *net;
  mrc__form *form;
  const mrc__net_view *view;
  mrc_ode *ode;
  mrc_sim_options o;
  mrc_result *res;
  int method;
  size_t n, dsize, nsw, ndata;
  size_t nb, nm, nq;
  size_t ns, next;   /* samples, next sample to store */
  double *work;      /* one allocation for the arrays below */
  double *y, *ytmp;  /* step-end state, scratch state */
  double *dtmp;      /* scratch derivative */
  double *ring;      /* two saved dense steps */
  double ring_t[2][2];
  double *data[2];   /* the formulation's per-step data of each saved step */
  int cur;           /* ring slot of the latest step */
  int built[2];      /* the slot holds its step's dense output: built on first need only (a step
                        with no sample, event, crossing or candidate extremum needs none) */
  int dp[2];         /* the slot's step is a Dormand-Prince one (mrc__ode_last_step_dopri5): a
                        maximum located inside it takes its value from that step taken again to
                        the maximum's time (peaks.c) */
  double *pol;       /* 6 n: the stages of that step */
  int npolish;       /* maxima valued from a step taken again so far: at most nsteps (polish_at) */
  int nsteps;        /* accepted steps since the start */
  int step_end;      /* 1 while the values are those of the integrator's own state (t = 0 and each
                        step end), 0 at samples and trial points (the dense output's) */
  double *g;         /* watched values at the latest step end (or sample) */
  double *gs;        /* watched values at a sample */
  double *best, *best_t;
  int *pending;      /* 1: maximum set at the latest step end, not yet refined; -1: not watched */
  size_t *watch;     /* the watched quantities (pending >= 0) in increasing order: the per-step
                        bookkeeping visits only these, the kinds asked for by o.peaks */
  size_t nwatch;
  size_t *rate_idx;  /* per watch entry: the state whose derivative gives the quantity's rate at a
                        step end (a node's x: x' = v; |v|: v v' with v' = a; energy: E'), or
                        (size_t)-1; a maximum still rising at a step end cannot lie inside that
                        step, which then needs no dense output for it */
  int *rate_abs;     /* per watch entry: 1 when the rate is that of |y[rate_idx]| */
  double *gsw;       /* switching functions */
  double *sw_ext;    /* per switching function: the farthest position along its stretch at a step
                        end since the stretch began (mrc__form_switch_position; -HUGE_VAL before
                        the first), for reversal_unresolved in sim.c */
  size_t sw_idx[3];  /* the switching function being located as a rate of the state (its terms) */
  double sw_coef[3];
  size_t sw_m;
  double *gm;        /* user monitor values (callback output) */
  double *gm_prev;   /* user monitor values at the previous step end */
  double t0, t1;     /* the latest step */
  int64_t stats[MRC_STAT_COUNT]; /* totals of integrator segments already ended by events */
  double ke0, res_max, res_end;
} mrc__run;

/* ---- sim.c: a run object that runs again (batch.c) ------------------------------------------ */
/* The caller's options (any size from the first version's up) over the defaults into *dst,
 * checked as a run checks them (message in the network). */
int mrc__sim_options_read(mrc_net *net, const mrc_sim_options *o, mrc_sim_options *dst);
/* Stage 1 of a run of net with options o: everything a run allocates (integrator, formulation,
 * working set, result) is allocated here, once. R must be zeroed. The hysteresis formulation
 * stays open on the network until mrc__run_close. */
int mrc__run_open(mrc__run *R, mrc_net *net, const mrc_sim_options *o);
/* One run from the network's current initial state and parameters into R->res (overwritten),
 * allocating nothing (the store of monitor crossings grows only past the most any earlier run of
 * R needed). After a failure R may run again. */
int mrc__run_exec(mrc__run *R);
/* Releases what mrc__run_open took, the result too unless it was handed over (R->res = NULL);
 * safe after a failed open. */
void mrc__run_close(mrc__run *R);
/* mrc_sim_run, with opened(R, ctx) called once the run is open and before it starts (NULL: none):
 * a caller inside the library reads the run's own fields from there (severity_run.c's recorder,
 * the step-end flag). */
int mrc__sim_run_with(mrc_net *net, const mrc_sim_options *o, mrc_result **out, void (*opened)(mrc__run *, void *),
                      void *ctx);

/* Builds the latest step's dense output in its ring slot if it is not there yet. Valid while the
 * integrator still holds that step (before an event's resume). */
void mrc__run_need_dense(mrc__run *R);

/* ---- peaks.c ---------------------------------------------------------------------------------- */
/* The dense output at time t (from whichever saved step covers it) into y, with the formulation's
 * data of that step selected for the evaluations that follow. */
void mrc__run_dense(mrc__run *R, double t, double *y);
/* Calls the user monitor at (t, y) after an evaluation there, into R->gm (network busy meanwhile).
 * MRC_ERR_CALLBACK with a message when it fails or returns a non-finite value. */
int mrc__run_monitor(mrc__run *R, double t, const double *y);
/* Every watched value at (t, y) after an evaluation there, into g[nq]. */
int mrc__run_values(mrc__run *R, double t, const double *y, double *g);
/* Extremum bookkeeping: at the start (values in R->g), at a sample (values in R->gs, time ts),
 * at a step end (values in R->g) and at the end of the run. */
void mrc__peaks_start(mrc__run *R);
void mrc__peaks_sample(mrc__run *R, double ts);
int mrc__peaks_step(mrc__run *R);
int mrc__peaks_finish(mrc__run *R);
/* Zero crossings of the user monitors inside the latest step (values at its end in R->g). */
int mrc__crossings_step(mrc__run *R);
/* The time in [lo, hi] where a function of time with glo >= 0 > ghi changes sign, by the Illinois
 * method; value(t) returns 0 and the function's value, or an error status. */
typedef int (*mrc__time_fn)(mrc__run *R, size_t k, double t, double *value);
int mrc__locate_root(mrc__run *R, mrc__time_fn value, size_t k, double lo, double hi, double glo, double ghi,
                     double *root);

/* ---- result.c --------------------------------------------------------------------------------- */
mrc_result *mrc__result_new(mrc_net *net, const mrc__net_view *view, size_t ns, size_t nm);
/* Stores sample j at time t from the view of an RHS evaluation at state y. */
void mrc__result_store(mrc_result *r, const mrc__net_view *view, size_t j, double t, const double *y);
/* Appends a crossing; MRC_ERR_NOMEM if its storage cannot grow. */
int mrc__result_add_crossing(mrc_result *r, size_t k, double t, int dir);
/* Appends an element event; MRC_ERR_NOMEM if its storage cannot grow. */
int mrc__result_add_event(mrc_result *r, int elem, int kind, double t, double rate);
/* Kinetic energy of the network from a view. */
double mrc__view_kinetic_energy(const mrc__net_view *view);

#endif /* MRC_SIM_IMPL_H */
