/* runs.c -- crash runs of the paper's models and the cache of their peaks (see runs.h). Every peak
 * comes from the library's exact extrema on the integrator's dense output (mrc_result_peak). Crash
 * runs use the hysteresis-exact method (Dormand-Prince with the Bouc-Wen variable in closed form)
 * at rtol 1e-9, atol 1e-12, far below the 4 digits compared. The one metric the library does not
 * offer as a peak, Table 11's max of F*x, has a section of its own below. */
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
 * element's vehicle-side node: M, M1 or M2), per device. No crash-run peak is that product, so
 * this section integrates the plain network once more with Dormand-Prince at the crash runs'
 * tolerances and locates the maximum on the continuous extension: each accepted step whose values
 * at its ends and middle beat the best so far is searched by Brent's method (mrc_maximize). Steps
 * are microseconds long against the milliseconds over which the product varies, so the product is
 * unimodal on a step. The rest of the file reaches this section only through mra_fx_of (the
 * maximum per device and its time), so that locating the product another way, such as by a
 * monitor of the crash run itself, changes this section alone. */
typedef struct product_probe {
  mrc_net *net;
  int elem, node;
  double *y, *x, *f;
} product_probe;

static double product_at(product_probe *p, double t) {
  (void)mrc_net_eval(p->net, t, p->y, p->x, NULL, NULL, NULL, NULL, p->f);
  return p->f[p->elem] * p->x[p->node];
}

static double product_dense(product_probe *p, const mrc_ode *ode, double t) {
  (void)mrc_ode_dense(ode, t, p->y);
  return product_at(p, t);
}

/* The product on one step's dense output, as an mrc_scalar_fn. */
typedef struct product_step {
  product_probe *p;
  const mrc_ode *ode;
} product_step;

static int product_step_at(double t, double *value, void *user) {
  const product_step *s = (const product_step *)user;
  *value = product_dense(s->p, s->ode, t);
  return 0;
}

/* The probe's work arrays and an integrator of the network started at its initial state. */
static int probe_open(product_probe *p, mrc_net *net, int elem, int node, mrc_ode **ode) {
  mrc_ode_options oo;
  size_t n = 0;
  int nn = 0, ne = 0, rc;
  (void)mrc_net_state_size(net, &n);
  (void)mrc_net_node_count(net, &nn);
  (void)mrc_net_element_count(net, &ne);
  p->net = net;
  p->elem = elem;
  p->node = node;
  p->y = malloc(n * sizeof *p->y);
  p->x = malloc((size_t)nn * sizeof *p->x);
  p->f = malloc((size_t)ne * sizeof *p->f);
  (void)mrc_ode_options_init(&oo, sizeof oo);
  oo.method = MRC_METHOD_RK45;
  oo.rtol = PAPER_RTOL;
  oo.atol = PAPER_ATOL;
  *ode = NULL;
  rc = (p->y && p->x && p->f) ? mrc_ode_create(ode, n, &oo, NULL) : MRC_ERR_NOMEM;
  if (rc == MRC_OK)
    rc = mrc_net_initial_state(net, p->y, n);
  if (rc == MRC_OK)
    rc = mrc_ode_init(*ode, mrc_net_rhs_callback, net, 0.0, p->y);
  return rc;
}

static void probe_close(product_probe *p, mrc_ode *ode) {
  mrc_ode_free(ode);
  free(p->y);
  free(p->x);
  free(p->f);
}

/* Searches the last step [t0, t1] (product g_prev, g_mid, g_end at its start, middle and end)
 * when one of those beats *best, and raises *best and *t_best to the step's maximum. */
static void search_step(product_probe *p, const mrc_ode *ode, double t0, double t1, double g_prev,
                        double g_mid, double g_end, double *best, double *t_best) {
  /* the step's best point starts the library's Brent search over the step */
  const double tm = 0.5 * (t0 + t1);
  const double x0 = g_mid >= g_prev && g_mid >= g_end ? tm : (g_prev >= g_end ? t0 : t1);
  product_step ps;
  double tx = x0, gx = fmax(g_prev, fmax(g_mid, g_end));
  if (gx <= *best)
    return;
  ps.p = p;
  ps.ode = ode;
  (void)mrc_maximize(product_step_at, &ps, t0, t1, x0, 1e-12 * (1.0 + t1), &tx, &gx);
  (void)mrc_ode_state(ode, p->y); /* the search moved p->y along the step */
  if (gx > *best) {
    *best = gx;
    *t_best = tx;
  }
}

/* Maximum over [0, t_end] of f_elem(t) * x_node(t) and its time. */
static int max_force_times_x(mrc_net *net, int elem, int node, double t_end, double *best, double *t_best) {
  product_probe p;
  mrc_ode *ode = NULL;
  double t = 0.0, g_prev;
  int rc = probe_open(&p, net, elem, node, &ode);
  if (rc == MRC_OK) {
    g_prev = product_at(&p, 0.0);
    *best = g_prev;
    *t_best = 0.0;
    while (rc == MRC_OK && t < t_end) {
      double t0, t1, h_next, g_mid, g_end;
      rc = mrc_ode_step(ode, t_end);
      if (rc != MRC_OK)
        break;
      (void)mrc_ode_last_step(ode, &t0, &t1, &h_next);
      g_mid = product_dense(&p, ode, 0.5 * (t0 + t1));
      (void)mrc_ode_state(ode, p.y);
      g_end = product_at(&p, t1);
      search_step(&p, ode, t0, t1, g_prev, g_mid, g_end, best, t_best);
      g_prev = g_end;
      t = t1;
    }
  }
  probe_close(&p, ode);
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
