/* runs.c -- crash runs of the paper's models and the cache of their peaks (see runs.h). Every peak
 * comes from the library's exact extrema on the integrator's dense output (mrc_result_peak). Crash
 * runs use the hysteresis-exact method (Dormand-Prince with the Bouc-Wen variable in closed form)
 * at rtol 1e-9, atol 1e-12, far below the 4 digits compared. The one metric the library does not
 * offer as a peak, Table 11's max of F*x, is a user monitor of the run (section below). */
#include "runs.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PAPER_RTOL 1e-9
#define PAPER_ATOL 1e-12

/* ---- one crash run -------------------------------------------------------------------------- */
static void sim_options(mrc_sim_options *so, double t_end, double sample_dt) {
  (void)mrc_sim_options_init(so, sizeof *so);
  so->ode.method = MRC_METHOD_RK45_HYST;
  so->ode.rtol = PAPER_RTOL;
  so->ode.atol = PAPER_ATOL;
  so->t_end = t_end;
  so->sample_dt = sample_dt;
}

static void report_failure(const char *what, int model, double kmh, double volts, int rc,
                           const mrc_net *net) {
  fprintf(stderr, "%s of %s at %g km/h, %g V failed: %s%s%s\n", what, mrc_model_name(model), kmh, volts,
          mrc_strerror(rc), net ? ": " : "", net ? mrc_net_errmsg(net) : "");
}

int paper_run_result(int model, double kmh, double volts, int setting, double t_end_override,
                     double sample_dt, mrc_net **net, mrc_result **res) {
  mrc_model_options o;
  mrc_sim_options so;
  double t_end;
  int rc;
  *net = NULL;
  *res = NULL;
  paper_setting_options(setting, model, kmh, volts, &o, &t_end);
  if (t_end_override > 0.0)
    t_end = t_end_override;
  rc = mrc_model_build(model, &o, NULL, net);
  if (rc != MRC_OK) {
    report_failure("building", model, kmh, volts, rc, NULL);
    return 1;
  }
  sim_options(&so, t_end, sample_dt);
  rc = mrc_sim_run(*net, &so, res);
  if (rc != MRC_OK) {
    report_failure("the crash run", model, kmh, volts, rc, *net);
    mrc_net_free(*net);
    *net = NULL;
    return 1;
  }
  return 0;
}

int paper_position_at(int model, double kmh, double volts, int setting, double t, int node, double *x) {
  mrc_net *net = NULL;
  mrc_result *res = NULL;
  size_t n = 0, index = 0;
  double *y;
  int rc;
  if (paper_run_result(model, kmh, volts, setting, t, 0.0, &net, &res) != 0)
    return 1;
  (void)mrc_net_state_size(net, &n);
  y = malloc(n * sizeof *y);
  rc = y ? mrc_result_final_state(res, y, n) : MRC_ERR_NOMEM;
  if (rc == MRC_OK)
    rc = mrc_net_state_index(net, MRC_VAR_NODE_X, node, &index);
  if (rc == MRC_OK)
    *x = y[index];
  free(y);
  mrc_result_free(res);
  mrc_net_free(net);
  return rc != MRC_OK;
}

/* ---- Table 11's max of F*x ---------------------------------------------------------------------
 * The paper's "energy absorbed by one MRA" (Table 11, as_published) is the maximum over the
 * horizon of F(t) * x(t): the MRA element's force times the position of the mass it drives (the
 * element's vehicle-side node: M, M1 or M2), per device. No built-in peak is that product, so the
 * crash run is given it as a user monitor, whose maximum the run locates on the dense output as it
 * locates the built-in peaks (same method and tolerances as every other run here). */
typedef struct product {
  int elem, node;
} product;

static int product_monitor(double t, const double *y, const double *x, const double *v, const double *a,
                           const double *d, const double *ddot, const double *f, double *g, void *user) {
  const product *p = (const product *)user;
  (void)t, (void)y, (void)v, (void)a, (void)d, (void)ddot;
  g[0] = f[p->elem] * x[p->node];
  return 0;
}

/* Maximum over [0, t_end] of f_elem(t) * x_node(t) and its time. */
static int max_force_times_x(mrc_net *net, int elem, int node, double t_end, double *best, double *t_best) {
  mrc_sim_options so;
  mrc_result *res = NULL;
  product p;
  int rc;
  p.elem = elem;
  p.node = node;
  sim_options(&so, t_end, 0.0);
  so.peaks = 0; /* only the product is wanted */
  so.n_monitors = 1;
  so.monitor = product_monitor;
  so.monitor_user = &p;
  rc = mrc_sim_run(net, &so, &res);
  if (rc == MRC_OK)
    rc = mrc_result_monitor(res, 0, MRC_MONITOR_MAX, best, t_best);
  mrc_result_free(res);
  return rc;
}

/* The paper's F*x for one device over a setting's horizon, and its time. Non-zero on error. */
static int mra_fx_of(int model, double kmh, double volts, int setting, double *fx_per_device, double *t_fx) {
  mrc_model_options o;
  mrc_net *net = NULL;
  double t_end, fx = 0.0, fx_t = 0.0;
  int mra = -1, count = 1, a = 0, b = 0, rc;
  paper_setting_options(setting, model, kmh, volts, &o, &t_end);
  rc = mrc_model_build(model, &o, NULL, &net);
  if (rc == MRC_OK)
    rc = mrc_model_role_id(model, MRC_ROLE_MRA, &mra);
  if (rc == MRC_OK)
    rc = mrc_net_mra_count(net, mra, &count);
  if (rc == MRC_OK)
    rc = mrc_net_element_nodes(net, mra, &a, &b);
  if (rc == MRC_OK)
    rc = max_force_times_x(net, mra, a, t_end, &fx, &fx_t);
  if (rc != MRC_OK)
    report_failure("the F*x search", model, kmh, volts, rc, net);
  mrc_net_free(net);
  *fx_per_device = fx / count;
  *t_fx = fx_t;
  return rc != MRC_OK;
}

/* ---- the cache of runs and their peaks ------------------------------------------------------ */
/* The peaks of one run, per MRA device where the quantity belongs to the MRA element. */
typedef struct run_peaks {
  double occ_x, occ_x_t, occ_a, occ_a_t, front_x, front_x_t;
  double mra_energy, mra_energy_t, mra_stroke, mra_stroke_t, mra_force, mra_force_t;
  int fx_done;             /* mra_fx located (only where a value asks for it) */
  double mra_fx, mra_fx_t; /* the paper's F*x */
} run_peaks;

typedef struct run_entry {
  int model, setting;
  double kmh, volts;
  run_peaks p;
} run_entry;

#define PAPER_CACHE 2048
struct paper_ctx {
  size_t n;
  run_entry e[PAPER_CACHE];
};

paper_ctx *paper_ctx_create(void) { return calloc(1, sizeof(paper_ctx)); }
void paper_ctx_free(paper_ctx *ctx) { free(ctx); }

static int peak(const mrc_result *r, int which, int item, double *value, double *time) {
  int rc = mrc_result_peak(r, which, item, value, time);
  if (rc != MRC_OK)
    fprintf(stderr, "peak %d of item %d: %s\n", which, item, mrc_strerror(rc));
  return rc;
}

static int run_peaks_of(int model, double kmh, double volts, int setting, run_peaks *p) {
  mrc_net *net = NULL;
  mrc_result *res = NULL;
  int occ = 0, front = 0, mra = -1, count = 1, rc = 0;
  memset(p, 0, sizeof *p);
  if (paper_run_result(model, kmh, volts, setting, 0.0, 0.0, &net, &res) != 0)
    return 1;
  (void)mrc_model_role_id(model, MRC_ROLE_OCCUPANT, &occ);
  (void)mrc_model_role_id(model, MRC_ROLE_FRONT, &front);
  if (paper_model_has_mra(model)) {
    (void)mrc_model_role_id(model, MRC_ROLE_MRA, &mra);
    (void)mrc_net_mra_count(net, mra, &count);
  }
  rc |= peak(res, MRC_PEAK_NODE_MAX_X, occ, &p->occ_x, &p->occ_x_t);
  rc |= peak(res, MRC_PEAK_NODE_MAX_ABS_A, occ, &p->occ_a, &p->occ_a_t);
  rc |= peak(res, MRC_PEAK_NODE_MAX_X, front, &p->front_x, &p->front_x_t);
  if (mra >= 0) {
    rc |= peak(res, MRC_PEAK_ELEM_MAX_ENERGY, mra, &p->mra_energy, &p->mra_energy_t);
    rc |= peak(res, MRC_PEAK_ELEM_MAX_ABS_D, mra, &p->mra_stroke, &p->mra_stroke_t);
    rc |= peak(res, MRC_PEAK_ELEM_MAX_ABS_F, mra, &p->mra_force, &p->mra_force_t);
    p->mra_energy /= count;
    p->mra_force /= count;
  }
  mrc_result_free(res);
  mrc_net_free(net);
  return rc != 0;
}

static int lookup_run(paper_ctx *ctx, int model, double kmh, double volts, int setting, run_peaks **out) {
  size_t i;
  run_entry *e;
  for (i = 0; i < ctx->n; i++) {
    e = &ctx->e[i];
    if (e->model == model && e->setting == setting && e->kmh == kmh && e->volts == volts) {
      *out = &e->p;
      return 0;
    }
  }
  if (ctx->n == PAPER_CACHE) {
    fprintf(stderr, "too many distinct runs for one program\n");
    return 1;
  }
  e = &ctx->e[ctx->n];
  e->model = model;
  e->setting = setting;
  e->kmh = kmh;
  e->volts = volts;
  if (run_peaks_of(model, kmh, volts, setting, &e->p) != 0)
    return 1;
  ctx->n++;
  *out = &e->p;
  return 0;
}

int paper_run_value(paper_ctx *ctx, int model, double kmh, double volts, int setting, int quantity,
                    double *value, double *time) {
  run_peaks *p = NULL;
  const int fx = quantity == PQ_MRA_ENERGY && setting == PAPER_AS_PUBLISHED;
  if (lookup_run(ctx, model, kmh, volts, setting, &p) != 0)
    return 1;
  if (fx && !p->fx_done) {
    if (mra_fx_of(model, kmh, volts, setting, &p->mra_fx, &p->mra_fx_t) != 0)
      return 1;
    p->fx_done = 1;
  }
  switch (quantity) {
  case PQ_MAX_DISPLACEMENT:
    *value = p->occ_x;
    *time = p->occ_x_t;
    return 0;
  case PQ_MAX_DECELERATION:
    *value = p->occ_a / PAPER_G;
    *time = p->occ_a_t;
    return 0;
  case PQ_FRONT_MAX_DISPLACEMENT:
    *value = p->front_x;
    *time = p->front_x_t;
    return 0;
  case PQ_MRA_ENERGY:
    *value = (fx ? p->mra_fx : p->mra_energy) * 1e-3;
    *time = fx ? p->mra_fx_t : p->mra_energy_t;
    return 0;
  case PQ_MRA_STROKE:
    *value = p->mra_stroke;
    *time = p->mra_stroke_t;
    return 0;
  case PQ_MRA_FORCE_MAX:
    *value = p->mra_force;
    *time = p->mra_force_t;
    return 0;
  default:
    return 1;
  }
}
