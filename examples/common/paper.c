/* paper.c -- the shared machinery of the table and figure programs (see paper.h): settings, runs
 * and their peaks, the rules that say which published values rest on an error of the paper, the
 * weighted product tables, and the printed and CSV layouts. Every peak comes from the library's
 * exact extrema on the integrator's dense output (mrc_result_peak); the one metric the library
 * does not offer, the paper's max of F*x with x a mass position, is located here on the same
 * dense output. Crash runs use the hysteresis-exact method (Dormand-Prince with the Bouc-Wen
 * variable in closed form) at rtol 1e-9, atol 1e-12, far below the 4 digits compared; the F*x
 * probe integrates the plain network with Dormand-Prince at the same tolerances. */
#include "paper.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PAPER_RTOL 1e-9
#define PAPER_ATOL 1e-12

static const char *const quantity_names[PQ_COUNT] = {
    "max_displacement", "max_deceleration", "front_max_displacement", "mra_energy", "mra_stroke",
    "mra_force_max",    "wpm_score"};
static const char *const quantity_units[PQ_COUNT] = {"m", "g", "m", "kJ", "m", "N", "1"};

const char *paper_quantity_name(int q) { return (q >= 0 && q < PQ_COUNT) ? quantity_names[q] : "?"; }
const char *paper_quantity_unit(int q) { return (q >= 0 && q < PQ_COUNT) ? quantity_units[q] : "?"; }

const char *paper_setting_name(int setting) {
  return setting == PAPER_CONSISTENT ? "consistent" : "as_published";
}

const char *paper_setting_about(int setting) {
  if (setting == PAPER_CONSISTENT)
    return "u(0) = 0, x0 = 0.143 m, two MRAs, eq 3 as printed, maxima over 1.0 s;\n"
           "    MRA energy = max of the running integral of F d(stroke) (eq 17), per device";
  return "u(0) = 0; 1-DoF: x0 = 0.143 m, maxima over 0.25 s; 2-DoF: x0 dropped, maxima over 0.2 s;\n"
         "    MRA energy = max of F*x (x: the position of the mass the MRA drives), per device";
}

static const char *const model_labels[MRC_MODEL_COUNT] = {"Base model",    "Integrated",    "Extended",
                                                          "Base model",    "Integrated M1", "Extended M1",
                                                          "Integrated M2", "Extended M2"};

const char *paper_model_label(int model) {
  return (model >= 0 && model < MRC_MODEL_COUNT) ? model_labels[model] : "?";
}

static int is_1dof(int model) { return model <= MRC_MODEL_1DOF_EXTENDED; }
static int has_mra(int model) { return model != MRC_MODEL_1DOF_BASE && model != MRC_MODEL_2DOF_BASE; }
/* Horizon of the paper's runs behind its tables. */
static double published_horizon(int model) { return is_1dof(model) ? 0.25 : 0.2; }

/* ---- command line --------------------------------------------------------------------------- */
static void usage(FILE *f, const char *prog, const char *about, int want_dir) {
  fprintf(f, "usage: %s %s[--speeds LIST] [--voltages LIST]%s\n%s\n", prog,
          want_dir ? "" : "[--csv | --summary] ", want_dir ? " FOLDER" : "", about);
  if (!want_dir)
    fprintf(f,
            "  --csv            long-format CSV: table,model,velocity_kmh,voltage_V,quantity,unit,setting,\n"
            "                   computed,paper (paper empty where the paper publishes no value)\n"
            "  --summary        only how many published values each setting reproduces, as CSV\n");
  fprintf(f, "  --speeds LIST    impact speeds in km/h, comma separated (default: the paper's)\n"
             "  --voltages LIST  commanded MRA voltages in V, comma separated (default: the paper's)\n");
}

static int parse_list(const char *s, double *out, size_t *n, int allow_zero) {
  size_t k = 0;
  const char *p = s;
  if (*p == '\0')
    return -1;
  for (;;) {
    char *end = NULL;
    double v = strtod(p, &end);
    if (end == p || !isfinite(v) || v < 0.0 || (!allow_zero && v == 0.0) || k == PAPER_MAX_LIST)
      return -1;
    out[k++] = v;
    if (*end == '\0')
      break;
    if (*end != ',')
      return -1;
    p = end + 1;
  }
  *n = k;
  return 0;
}

int paper_parse_args(int argc, char **argv, const char *about, const double *speeds, size_t n_speeds,
                     const double *volts, size_t n_volts, int want_dir, paper_args *a) {
  const char *prog = argc > 0 ? argv[0] : "paper";
  int i;
  memset(a, 0, sizeof *a);
  memcpy(a->speeds, speeds, n_speeds * sizeof *speeds);
  memcpy(a->volts, volts, n_volts * sizeof *volts);
  a->n_speeds = n_speeds;
  a->n_volts = n_volts;
  a->paper_conditions = 1;
  for (i = 1; i < argc; i++) {
    const char *arg = argv[i];
    if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
      usage(stdout, prog, about, want_dir);
      return 0;
    } else if (strcmp(arg, "--csv") == 0 && !want_dir) {
      a->csv = 1;
    } else if (strcmp(arg, "--summary") == 0 && !want_dir) {
      a->summary = 1;
    } else if (strcmp(arg, "--speeds") == 0 || strcmp(arg, "--voltages") == 0) {
      const int is_speed = arg[2] == 's';
      if (i + 1 >= argc || parse_list(argv[i + 1], is_speed ? a->speeds : a->volts,
                                      is_speed ? &a->n_speeds : &a->n_volts, !is_speed) != 0) {
        fprintf(stderr, "%s: %s needs a comma-separated list of %s\n", prog, arg,
                is_speed ? "speeds > 0 (km/h)" : "voltages >= 0 (V)");
        usage(stderr, prog, about, want_dir);
        return 2;
      }
      a->paper_conditions = 0;
      i++;
    } else if (want_dir && arg[0] != '-' && a->out_dir == NULL) {
      a->out_dir = arg;
    } else {
      fprintf(stderr, "%s: unexpected argument '%s'\n", prog, arg);
      usage(stderr, prog, about, want_dir);
      return 2;
    }
  }
  if (want_dir && a->out_dir == NULL) {
    fprintf(stderr, "%s: missing output folder\n", prog);
    usage(stderr, prog, about, want_dir);
    return 2;
  }
  return -1;
}

/* ---- settings and runs ---------------------------------------------------------------------- */
void paper_setting_options(int setting, int model, double kmh, double volts, mrc_model_options *o,
                           double *t_end) {
  (void)mrc_model_options_init(o, sizeof *o);
  o->speed = kmh / 3.6;
  o->voltage = volts;
  o->u0 = 0.0; /* both settings: the voltage is switched on at impact */
  *t_end = 1.0;
  if (setting == PAPER_AS_PUBLISHED) {
    *t_end = published_horizon(model);
    if (!is_1dof(model))
      o->x0 = 0.0; /* eqs 12-15 print the accumulator spring without x0 */
  }
}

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

/* Maximum over [0, t_end] of f_elem(t) * x_node(t) / count, located on the integrator's continuous
 * extension: each accepted step whose values at its ends and middle beat the best so far is
 * searched by Brent's method (mrc_maximize). Steps are microseconds long against the milliseconds over which the
 * product varies, so the product is unimodal on a step. */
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

static int max_force_times_x(mrc_net *net, int elem, int node, double t_end, double *best, double *t_best) {
  product_probe p;
  mrc_ode_options oo;
  mrc_ode *ode = NULL;
  size_t n = 0;
  int nn = 0, ne = 0, rc;
  double t = 0.0, g_prev;
  (void)mrc_net_state_size(net, &n);
  (void)mrc_net_node_count(net, &nn);
  (void)mrc_net_element_count(net, &ne);
  p.net = net;
  p.elem = elem;
  p.node = node;
  p.y = malloc(n * sizeof *p.y);
  p.x = malloc((size_t)nn * sizeof *p.x);
  p.f = malloc((size_t)ne * sizeof *p.f);
  (void)mrc_ode_options_init(&oo, sizeof oo);
  oo.method = MRC_METHOD_RK45;
  oo.rtol = PAPER_RTOL;
  oo.atol = PAPER_ATOL;
  rc = (p.y && p.x && p.f) ? mrc_ode_create(&ode, n, &oo, NULL) : MRC_ERR_NOMEM;
  if (rc == MRC_OK)
    rc = mrc_net_initial_state(net, p.y, n);
  if (rc == MRC_OK)
    rc = mrc_ode_init(ode, mrc_net_rhs_callback, net, 0.0, p.y);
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
      if (fmax(g_prev, fmax(g_mid, g_end)) > *best) {
        /* the step's best point starts the library's Brent search over the step */
        const double tm = 0.5 * (t0 + t1);
        const double x0 = g_mid >= g_prev && g_mid >= g_end ? tm : (g_prev >= g_end ? t0 : t1);
        product_step ps;
        double tx = x0, gx = fmax(g_prev, fmax(g_mid, g_end));
        ps.p = &p;
        ps.ode = ode;
        (void)mrc_maximize(product_step_at, &ps, t0, t1, x0, 1e-12 * (1.0 + t1), &tx, &gx);
        (void)mrc_ode_state(ode, p.y); /* the search moved p.y along the step */
        if (gx > *best) {
          *best = gx;
          *t_best = tx;
        }
      }
      g_prev = g_end;
      t = t1;
    }
  }
  mrc_ode_free(ode);
  free(p.y);
  free(p.x);
  free(p.f);
  return rc;
}

/* The peaks of one run, per MRA device where the quantity belongs to the MRA element. */
typedef struct run_peaks {
  double occ_x, occ_x_t, occ_a, occ_a_t, front_x, front_x_t;
  double mra_energy, mra_energy_t, mra_stroke, mra_stroke_t, mra_force, mra_force_t;
  int fx_done;             /* mra_fx located (only where a cell asks for it) */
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
  if (has_mra(model)) {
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

/* The paper's F*x of Table 11 for one device, over a setting's horizon. */
static int run_fx_of(int model, double kmh, double volts, int setting, run_peaks *p) {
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
  p->mra_fx = fx / count;
  p->mra_fx_t = fx_t;
  p->fx_done = rc == MRC_OK;
  return rc != MRC_OK;
}

static int lookup_run(paper_ctx *ctx, int model, double kmh, double volts, int setting, run_peaks **out) {
  size_t i;
  for (i = 0; i < ctx->n; i++) {
    run_entry *e = &ctx->e[i];
    if (e->model == model && e->setting == setting && e->kmh == kmh && e->volts == volts) {
      *out = &e->p;
      return 0;
    }
  }
  if (ctx->n == PAPER_CACHE) {
    fprintf(stderr, "too many distinct runs for one program\n");
    return 1;
  }
  {
    run_entry *e = &ctx->e[ctx->n];
    e->model = model;
    e->setting = setting;
    e->kmh = kmh;
    e->volts = volts;
    if (run_peaks_of(model, kmh, volts, setting, &e->p) != 0)
      return 1;
    ctx->n++;
    *out = &e->p;
  }
  return 0;
}

/* ---- notes ---------------------------------------------------------------------------------- */
static const paper_note note_zsign = {
    'E', "the paper's 1-DoF MRA runs drive the hysteretic variable by (ydot - xdot), the reverse of "
         "eq 3, so that alpha*z acts with the wrong sign"};
static const paper_note note_stroke_signal = {
    'E', "the paper's 1-DoF stroke row repeats the base model's crush (Table 7 row 1), not the MRA "
         "stroke, which does fall as the voltage rises"};
static const paper_note note_spike = {
    'E', "the published value is the t = 0 spike 2*c0a*v0/M2 of an algebraic loop started with "
         "ydot = 0, not a physical peak"};
const paper_note paper_note_derived = {'D',
                                       "computed from published values that rest on errors of the paper"};

const paper_note *paper_published_note(int table, int model, int quantity) {
  if (has_mra(model) && is_1dof(model))
    return table == 12 ? &note_stroke_signal : &note_zsign;
  if (model == MRC_MODEL_2DOF_EXTENDED_M2 && quantity == PQ_MAX_DECELERATION && table == 9)
    return &note_spike;
  return NULL;
}

/* ---- cells ---------------------------------------------------------------------------------- */
static int value_of(const run_peaks *p, int quantity, int setting, double *value, double *time) {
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
    *value = (setting == PAPER_CONSISTENT ? p->mra_energy : p->mra_fx) * 1e-3;
    *time = setting == PAPER_CONSISTENT ? p->mra_energy_t : p->mra_fx_t;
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

int paper_compute(paper_ctx *ctx, paper_cell *c) {
  int s;
  for (s = 0; s < PAPER_SETTINGS; s++) {
    const paper_note *note =
        s == PAPER_AS_PUBLISHED ? paper_published_note(c->table, c->model, c->quantity) : NULL;
    /* A published value that rests on an error of the paper is shown with the consistent value. */
    const int run_setting = (note != NULL && note->kind == 'E') ? PAPER_CONSISTENT : s;
    run_peaks *p = NULL;
    if (lookup_run(ctx, c->model, c->kmh, c->volts, run_setting, &p) != 0)
      return 1;
    if (c->quantity == PQ_MRA_ENERGY && run_setting == PAPER_AS_PUBLISHED && !p->fx_done &&
        run_fx_of(c->model, c->kmh, c->volts, run_setting, p) != 0)
      return 1;
    if (value_of(p, c->quantity, run_setting, &c->value[s], &c->time[s]) != 0)
      return 1;
    c->note[s] = note;
  }
  return 0;
}

int paper_reproduced(const paper_cell *c, int setting) {
  const int sig = c->sig > 0 ? c->sig : 4;
  double unit;
  if (!isfinite(c->paper) || c->paper == 0.0)
    return 0;
  unit = pow(10.0, floor(log10(fabs(c->paper))) - (sig - 1));
  /* A hair of slack for the binary representation of the published decimal. */
  return fabs(c->value[setting] - c->paper) <= 0.5 * unit * (1.0 + 1e-9);
}

double paper_deviation(const paper_cell *c, int setting) {
  if (!isfinite(c->paper) || c->paper == 0.0)
    return NAN;
  return (c->value[setting] - c->paper) / c->paper;
}

/* ---- tables --------------------------------------------------------------------------------- */
paper_block *paper_block_new(paper_table *t, const char *title, const char *tag, double scale, int decimals) {
  paper_block *b;
  if (t->nblocks == sizeof t->block / sizeof t->block[0])
    return NULL;
  b = calloc(1, sizeof *b);
  if (b == NULL)
    return NULL;
  snprintf(b->title, sizeof b->title, "%s", title);
  snprintf(b->tag, sizeof b->tag, "%s", tag);
  b->scale = scale;
  b->decimals = decimals;
  t->block[t->nblocks++] = b;
  return b;
}

void paper_text_row(paper_table *t, const char *label, const paper_cell *c, double scale, int decimals,
                    int kind) {
  const size_t k = t->ntext;
  if (k == sizeof t->text / sizeof t->text[0])
    return;
  snprintf(t->text_label[k], sizeof t->text_label[k], "%s", label);
  t->text[k] = *c;
  t->text_scale[k] = scale;
  t->text_decimals[k] = decimals;
  t->text_kind[k] = kind;
  t->ntext++;
}

void paper_table_free(paper_table *t) {
  size_t i;
  for (i = 0; i < t->nblocks; i++)
    free(t->block[i]);
  t->nblocks = 0;
}

int paper_compute_table(paper_ctx *ctx, paper_table *t) {
  size_t i, r, k;
  for (i = 0; i < t->nblocks; i++) {
    paper_block *b = t->block[i];
    for (r = 0; r < b->nrows; r++)
      for (k = 0; k < b->ncols; k++)
        if (b->cell[r][k].used && paper_compute(ctx, &b->cell[r][k]) != 0)
          return 1;
  }
  return 0;
}

void paper_speed_label(char *buf, size_t n, double kmh) { snprintf(buf, n, "%g km/h", kmh); }
void paper_volt_label(char *buf, size_t n, double volts) { snprintf(buf, n, "%g V", volts); }

int paper_find(const double *list, size_t n, double x) {
  size_t i;
  for (i = 0; i < n; i++)
    if (fabs(list[i] - x) <= 1e-9 * (1.0 + fabs(x)))
      return (int)i;
  return -1;
}

/* ---- printing ------------------------------------------------------------------------------- */
static void csv_number(double x) {
  if (isfinite(x))
    printf("%.10g", x);
}

static void csv_header(void) {
  printf("table,model,velocity_kmh,voltage_V,quantity,unit,setting,computed,paper\n");
}

static void csv_cell(const paper_cell *c) {
  int s;
  /* The WPM cells of a criterion are dimensionless, like the scores. */
  const int wpm = c->table == 8 || c->table == 10;
  for (s = 0; s < PAPER_SETTINGS; s++) {
    printf("%d,%s,", c->table, mrc_model_name(c->model));
    csv_number(c->kmh);
    printf(",");
    csv_number(c->volts);
    printf(",%s,%s,%s,", paper_quantity_name(c->quantity), wpm ? "1" : paper_quantity_unit(c->quantity),
           paper_setting_name(s));
    csv_number(c->value[s]);
    printf(",");
    csv_number(c->paper);
    printf("\n");
  }
}

static void format_deviation(char *buf, size_t n, double dev) {
  if (!isfinite(dev))
    snprintf(buf, n, "%s", "");
  else if (fabs(dev) < 0.1)
    snprintf(buf, n, "%+.3f%%", 100.0 * dev);
  else
    snprintf(buf, n, "%+.1f%%", 100.0 * dev);
}

/* The notes met while printing one setting, numbered in order of appearance. */
typedef struct note_list {
  size_t n;
  const paper_note *note[16];
} note_list;

static size_t note_number(note_list *l, const paper_note *note) {
  size_t i;
  for (i = 0; i < l->n; i++)
    if (l->note[i] == note)
      return i + 1;
  if (l->n == sizeof l->note / sizeof l->note[0])
    return 0;
  l->note[l->n++] = note;
  return l->n;
}

static void flag_of(const paper_cell *c, int s, note_list *notes, char *buf, size_t n) {
  if (paper_reproduced(c, s))
    snprintf(buf, n, "=");
  else if (c->note[s] != NULL)
    snprintf(buf, n, "%c%u", c->note[s]->kind, (unsigned)note_number(notes, c->note[s]));
  else
    snprintf(buf, n, "%s", "");
}

/* Counts of one setting over a table. */
typedef struct tally {
  int published, reproduced, marked[3]; /* marked: E, N, D */
} tally;

static void count_cell(tally *t, const paper_cell *c, int s) {
  if (!isfinite(c->paper))
    return;
  t->published++;
  if (paper_reproduced(c, s))
    t->reproduced++;
  else if (c->note[s] != NULL)
    t->marked[c->note[s]->kind == 'E' ? 0 : c->note[s]->kind == 'N' ? 1 : 2]++;
}

static void print_block(const paper_block *b, int s, note_list *notes, tally *tl) {
  size_t r, k;
  printf("\n%s\n", b->title);
  printf("%-16s", "");
  for (k = 0; k < b->ncols; k++)
    printf("  %-27s", b->col[k]);
  printf("\n%-16s", b->row_head[0] ? b->row_head : "model");
  for (k = 0; k < b->ncols; k++)
    printf("  %7s %8s %8s", "paper", "computed", "dev");
  printf("\n");
  for (r = 0; r < b->nrows; r++) {
    printf("%-16s", b->row[r]);
    for (k = 0; k < b->ncols; k++) {
      const paper_cell *c = &b->cell[r][k];
      char paper[24] = "", dev[24], flag[8];
      if (!c->used) {
        printf("  %-27s", "");
        continue;
      }
      if (isfinite(c->paper))
        snprintf(paper, sizeof paper, "%.*f", b->decimals, c->paper * b->scale);
      format_deviation(dev, sizeof dev, paper_deviation(c, s));
      flag_of(c, s, notes, flag, sizeof flag);
      printf("  %7s %8.*f %8s%-2s", paper, b->decimals, c->value[s] * b->scale, dev, flag);
      count_cell(tl, c, s);
    }
    printf("\n");
  }
}

/* Why a cell deviates from the paper by more than 0.1 % in a setting (static text or buf). */
static const char *cause_of(const paper_cell *c, int s, char *buf, size_t n) {
  const paper_note *note = c->note[PAPER_AS_PUBLISHED];
  /* Whether the value shown comes from a consistent run. */
  const int from_consistent = s == PAPER_CONSISTENT || (note != NULL && note->kind == 'E');
  const int wpm = c->table == 8 || c->table == 10;
  size_t used = 0;
  buf[0] = '\0';
  if (paper_reproduced(c, s))
    return "within the precision the paper prints";
  if (wpm) {
    if (note != NULL)
      return note->text;
    return s == PAPER_CONSISTENT ? "follows from the consistent values of the crash table it is computed from"
                                 : "not explained";
  }
  if (c->quantity == PQ_MRA_ENERGY && from_consistent)
    used += (size_t)snprintf(buf + used, n - used,
                             "eq 17 (the running integral of F d(stroke)) instead of the paper's max of F*x");
  if (note != NULL && used < n)
    used += (size_t)snprintf(buf + used, n - used, "%s%s", used ? "; " : "", note->text);
  if (from_consistent && !is_1dof(c->model) && has_mra(c->model) && (note == NULL || note->kind != 'N') &&
      used < n)
    used += (size_t)snprintf(buf + used, n - used, "%sx0 = 0.143 m kept (the paper's 2-DoF runs drop it)",
                             used ? "; " : "");
  if (isfinite(c->time[s]) && c->time[s] > published_horizon(c->model) && used < n)
    used += (size_t)snprintf(buf + used, n - used, "%sthe peak comes after the paper's %g s horizon",
                             used ? "; " : "", published_horizon(c->model));
  if (used == 0)
    return "not explained";
  return buf;
}

/* Lists the cells of one setting that deviate by more than 0.1 %, grouped by cause. */
static void print_deviations(const paper_table *t, int s) {
  enum { MAX_CAUSES = 12 };
  char causes[MAX_CAUSES][320];
  size_t ncauses = 0, g, i, r, k;
  int any = 0;
  /* First pass: collect the distinct causes; second: print each with its cells. */
  for (g = 0; g <= MAX_CAUSES; g++) {
    size_t printed = 0, col = 0;
    for (i = 0; i < t->nblocks + 1; i++) {
      const paper_block *b = i < t->nblocks ? t->block[i] : NULL;
      const size_t nrows = b ? b->nrows : t->ntext, ncols = b ? b->ncols : 1;
      for (r = 0; r < nrows; r++)
        for (k = 0; k < ncols; k++) {
          const paper_cell *c = b ? &b->cell[r][k] : &t->text[r];
          char buf[320], item[160];
          const char *cause;
          const double dev = paper_deviation(c, s);
          size_t j;
          if (!c->used || !isfinite(dev) || fabs(dev) <= 1e-3)
            continue;
          cause = cause_of(c, s, buf, sizeof buf);
          for (j = 0; j < ncauses; j++)
            if (strcmp(causes[j], cause) == 0)
              break;
          if (j == ncauses && ncauses < MAX_CAUSES)
            snprintf(causes[ncauses++], sizeof causes[0], "%s", cause);
          if (j != g)
            continue;
          if (!any)
            printf("\nDeviations above 0.1 %% and their causes:\n");
          any = 1;
          if (printed == 0) {
            printf("- %s:\n   ", g < MAX_CAUSES ? cause : "other causes");
            col = 3;
          }
          if (b)
            snprintf(item, sizeof item, " %s %s%s%s (%+.2f%%", b->tag, b->row[r], b->ncols > 1 ? " " : "",
                     b->ncols > 1 ? b->col[k] : "", 100.0 * dev);
          else
            snprintf(item, sizeof item, " %s (%+.2f%%", t->text_label[r], 100.0 * dev);
          if (isfinite(c->time[s]) && c->time[s] > published_horizon(c->model))
            snprintf(item + strlen(item), sizeof item - strlen(item), ", peak at %.3f s", c->time[s]);
          snprintf(item + strlen(item), sizeof item - strlen(item), ")%s", ";");
          if (col > 3 && col + strlen(item) > 110) {
            printf("\n   ");
            col = 3;
          }
          printf("%s", item);
          col += strlen(item);
          printed++;
        }
    }
    if (printed)
      printf("\n");
  }
}

static void print_text_rows(const paper_table *t, note_list notes[PAPER_SETTINGS], tally tl[PAPER_SETTINGS]) {
  size_t i;
  int s;
  if (t->ntext == 0)
    return;
  printf("\n%-48s %9s  %-22s %-22s\n", "Values quoted in the text (and checks)", "paper", "consistent",
         "as_published");
  for (i = 0; i < t->ntext; i++) {
    const paper_cell *c = &t->text[i];
    const double sc = t->text_scale[i];
    const int dec = t->text_decimals[i];
    char label[96];
    snprintf(label, sizeof label, "%s%s", t->text_kind[i] == PAPER_TEXT_CHECK ? "check: " : "",
             t->text_label[i]);
    printf("%-48s %9.*f ", label, dec, c->paper * sc);
    for (s = 0; s < PAPER_SETTINGS; s++) {
      char dev[24], flag[8], cellbuf[48];
      format_deviation(dev, sizeof dev, paper_deviation(c, s));
      flag_of(c, s, &notes[s], flag, sizeof flag);
      snprintf(cellbuf, sizeof cellbuf, "%.*f %s %s", dec + 1, c->value[s] * sc, dev, flag);
      printf(" %-22s", cellbuf);
      count_cell(&tl[s], c, s);
    }
    printf("\n");
  }
}

static void print_tally(const char *what, const tally *tl) {
  int s;
  printf("  %s:", what);
  for (s = 0; s < PAPER_SETTINGS; s++) {
    printf("%s %s reproduces %d of %d to 4 significant digits", s ? ";" : "", paper_setting_name(s),
           tl[s].reproduced, tl[s].published);
    if (s == PAPER_AS_PUBLISHED && tl[s].marked[0] + tl[s].marked[1] + tl[s].marked[2] > 0)
      printf(" (the others: %d E, %d N, %d D, %d unmarked)", tl[s].marked[0], tl[s].marked[1],
             tl[s].marked[2],
             tl[s].published - tl[s].reproduced - tl[s].marked[0] - tl[s].marked[1] - tl[s].marked[2]);
  }
  printf(".\n");
}

/* Counts over the table cells (tl) and the values quoted in the text (tt), per setting. */
static void tally_table(const paper_table *t, tally tl[PAPER_SETTINGS], tally tt[PAPER_SETTINGS]) {
  size_t i, r, k;
  int s;
  memset(tl, 0, PAPER_SETTINGS * sizeof *tl);
  memset(tt, 0, PAPER_SETTINGS * sizeof *tt);
  for (s = 0; s < PAPER_SETTINGS; s++) {
    for (i = 0; i < t->nblocks; i++)
      for (r = 0; r < t->block[i]->nrows; r++)
        for (k = 0; k < t->block[i]->ncols; k++)
          if (t->block[i]->cell[r][k].used)
            count_cell(&tl[s], &t->block[i]->cell[r][k], s);
    for (i = 0; i < t->ntext; i++)
      if (t->text_kind[i] != PAPER_TEXT_CHECK)
        count_cell(&tt[s], &t->text[i], s);
  }
}

static void summary_row(int number, const char *what, const tally *tl) {
  const tally *p = &tl[PAPER_AS_PUBLISHED];
  printf("%d,%s,%d,%d,%d,%d,%d,%d,%d\n", number, what, p->published, tl[PAPER_CONSISTENT].reproduced,
         p->reproduced, p->marked[0], p->marked[1], p->marked[2],
         p->published - p->reproduced - p->marked[0] - p->marked[1] - p->marked[2]);
}

void paper_print(const paper_table *t, const paper_args *a) {
  note_list notes[PAPER_SETTINGS];
  tally tl[PAPER_SETTINGS], tt[PAPER_SETTINGS], unused[PAPER_SETTINGS];
  size_t i, r, k;
  int s;
  tally_table(t, tl, tt);
  if (a->summary) {
    printf("table,values,published,consistent_reproduced,as_published_reproduced,as_published_E,"
           "as_published_N,as_published_D,as_published_unmarked\n");
    summary_row(t->number, "table", tl);
    if (t->ntext > 0)
      summary_row(t->number, "text", tt);
    return;
  }
  if (a->csv) {
    csv_header();
    for (i = 0; i < t->nblocks; i++)
      for (r = 0; r < t->block[i]->nrows; r++)
        for (k = 0; k < t->block[i]->ncols; k++)
          if (t->block[i]->cell[r][k].used)
            csv_cell(&t->block[i]->cell[r][k]);
    for (i = 0; i < t->ntext; i++)
      if (t->text_kind[i] == PAPER_TEXT_QUOTED_CSV)
        csv_cell(&t->text[i]);
    return;
  }
  memset(notes, 0, sizeof notes);
  memset(unused, 0, sizeof unused);
  printf("\nTable %d -- %s\n", t->number, t->title);
  printf("Per cell: the published value, the computed one, their relative deviation and a flag: '=' the\n"
         "published value is reproduced to 4 significant digits (or to its printed precision, if fewer);\n"
         "E it rests on an error of the paper, which is not imitated: the consistent value is shown;\n"
         "N no variant reproduces it; D it is computed from values marked E.\n");
  for (s = 0; s < PAPER_SETTINGS; s++) {
    printf("\n=== setting %s: %s\n", paper_setting_name(s), paper_setting_about(s));
    for (i = 0; i < t->nblocks; i++)
      print_block(t->block[i], s, &notes[s], &unused[s]);
    if (t->epilogue[s][0] != '\0')
      printf("\n%s", t->epilogue[s]);
  }
  print_text_rows(t, notes, unused);
  for (s = 0; s < PAPER_SETTINGS; s++) {
    if (notes[s].n > 0)
      printf("\nNotes (%s):\n", paper_setting_name(s));
    for (i = 0; i < notes[s].n; i++)
      printf("  %c%u: %s\n", notes[s].note[i]->kind, (unsigned)(i + 1), notes[s].note[i]->text);
  }
  for (s = 0; s < PAPER_SETTINGS; s++) {
    printf("\n--- %s", paper_setting_name(s));
    print_deviations(t, s);
  }
  printf("\nTable %d summary of the published values:\n", t->number);
  print_tally("table cells", tl);
  if (t->ntext > 0)
    print_tally("values quoted in the text", tt);
}

/* ---- crash tables --------------------------------------------------------------------------- */
const double paper_kmh[4] = {35.0, 45.0, 65.0, 85.0};

int paper_crash_blocks(paper_table *t, const int *models, size_t nmodels, const double (*paper_x)[4],
                       const double (*paper_g)[4], const paper_args *a) {
  size_t iv, i, j, q;
  if (nmodels > PAPER_MAX_ROWS || a->n_speeds > PAPER_MAX_COLS)
    return 1;
  for (iv = 0; iv < a->n_volts; iv++) {
    const double volts = a->volts[iv];
    char vtag[24] = "";
    if (a->n_volts > 1)
      snprintf(vtag, sizeof vtag, " %g V", volts);
    for (q = 0; q < 2; q++) {
      char title[128], tag[48];
      paper_block *b;
      snprintf(title, sizeof title, "%s%s%.4g V",
               q == 0 ? "Maximum displacement (m)" : "Maximum deceleration (g)", " at ", volts);
      snprintf(tag, sizeof tag, "%s%s", q == 0 ? "max displacement" : "max deceleration", vtag);
      b = paper_block_new(t, title, tag, 1.0, 4);
      if (b == NULL)
        return 1;
      b->nrows = nmodels;
      b->ncols = a->n_speeds;
      for (j = 0; j < a->n_speeds; j++)
        paper_speed_label(b->col[j], sizeof b->col[j], a->speeds[j]);
      for (i = 0; i < nmodels; i++) {
        snprintf(b->row[i], sizeof b->row[i], "%s", paper_model_label(models[i]));
        for (j = 0; j < a->n_speeds; j++) {
          paper_cell *c = &b->cell[i][j];
          const int k = volts == 2.25 ? paper_find(paper_kmh, 4, a->speeds[j]) : -1;
          c->used = 1;
          c->table = t->number;
          c->model = models[i];
          c->kmh = a->speeds[j];
          c->volts = volts;
          c->quantity = q == 0 ? PQ_MAX_DISPLACEMENT : PQ_MAX_DECELERATION;
          c->paper = k < 0 ? NAN : (q == 0 ? paper_x[i][k] : paper_g[i][k]);
        }
      }
    }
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

/* ---- weighted product tables ---------------------------------------------------------------- */
int paper_wpm_table(paper_ctx *ctx, int number, int source, const char *title, const int *models,
                    size_t nmodels, const double (*paper_w)[8], const double *paper_score,
                    const paper_args *a) {
  paper_table t;
  size_t iv, i, j, ns = a->n_speeds;
  int s, rc = 0;
  memset(&t, 0, sizeof t);
  t.number = number;
  t.title = title;
  if (nmodels > PAPER_MAX_ROWS || 2 * ns > PAPER_MAX_COLS) {
    fprintf(stderr, "table %d: at most %d speeds\n", number, PAPER_MAX_COLS / 2);
    return 1;
  }
  for (iv = 0; iv < a->n_volts && rc == 0; iv++) {
    const double volts = a->volts[iv];
    /* The published matrix belongs to the paper's four speeds at 2.25 V, in that order. */
    const int published = ns == 4 && volts == 2.25 && paper_find(paper_kmh, 4, a->speeds[0]) == 0 &&
                          paper_find(paper_kmh, 4, a->speeds[1]) == 1 &&
                          paper_find(paper_kmh, 4, a->speeds[2]) == 2 &&
                          paper_find(paper_kmh, 4, a->speeds[3]) == 3;
    paper_cell src[PAPER_MAX_ROWS][PAPER_MAX_COLS];
    double x[PAPER_MAX_ROWS * PAPER_MAX_COLS], w[PAPER_MAX_COLS], wx[PAPER_MAX_ROWS * PAPER_MAX_COLS];
    double score[PAPER_MAX_ROWS];
    char head[128], tag[48], vlabel[24] = "";
    paper_block *bd, *ba, *bs;
    if (a->n_volts > 1)
      snprintf(vlabel, sizeof vlabel, " at %g V", volts);
    snprintf(head, sizeof head, "Weighted-normalized maximum displacement, w = %.4g%s", 0.6 / (double)ns,
             vlabel);
    snprintf(tag, sizeof tag, "weighted displacement%s", vlabel);
    bd = paper_block_new(&t, head, tag, 1.0, 4);
    snprintf(head, sizeof head, "Weighted-normalized maximum deceleration, w = %.4g%s", 0.4 / (double)ns,
             vlabel);
    snprintf(tag, sizeof tag, "weighted deceleration%s", vlabel);
    ba = paper_block_new(&t, head, tag, 1.0, 4);
    snprintf(head, sizeof head, "Weighted score%s", vlabel);
    snprintf(tag, sizeof tag, "score%s", vlabel);
    bs = paper_block_new(&t, head, tag, 1.0, 4);
    if (!bd || !ba || !bs) {
      rc = 1;
      break;
    }
    bd->nrows = ba->nrows = bs->nrows = nmodels;
    bd->ncols = ba->ncols = ns;
    bs->ncols = 1;
    snprintf(bs->col[0], sizeof bs->col[0], "score");
    for (j = 0; j < ns; j++) {
      paper_speed_label(bd->col[j], sizeof bd->col[j], a->speeds[j]);
      paper_speed_label(ba->col[j], sizeof ba->col[j], a->speeds[j]);
    }
    /* The crash-table cells the method is fed with. */
    for (i = 0; i < nmodels && rc == 0; i++) {
      snprintf(bd->row[i], sizeof bd->row[i], "%s", paper_model_label(models[i]));
      snprintf(ba->row[i], sizeof ba->row[i], "%s", paper_model_label(models[i]));
      snprintf(bs->row[i], sizeof bs->row[i], "%s", paper_model_label(models[i]));
      for (j = 0; j < 2 * ns && rc == 0; j++) {
        paper_cell *c = &src[i][j];
        memset(c, 0, sizeof *c);
        c->used = 1;
        c->table = source;
        c->model = models[i];
        c->kmh = a->speeds[j % ns];
        c->volts = volts;
        c->quantity = j < ns ? PQ_MAX_DISPLACEMENT : PQ_MAX_DECELERATION;
        c->paper = NAN;
        rc = paper_compute(ctx, c);
      }
    }
    for (j = 0; j < 2 * ns; j++)
      w[j] = (j < ns ? 0.6 : 0.4) / (double)ns;
    for (s = 0; s < PAPER_SETTINGS && rc == 0; s++) {
      int wrc;
      for (i = 0; i < nmodels; i++)
        for (j = 0; j < 2 * ns; j++)
          x[i * 2 * ns + j] = src[i][j].value[s];
      wrc = mrc_wpm(nmodels, 2 * ns, x, w, NULL, NULL, wx, score);
      if (wrc != MRC_OK) {
        fprintf(stderr, "mrc_wpm: %s\n", mrc_strerror(wrc));
        rc = 1;
        break;
      }
      for (i = 0; i < nmodels; i++) {
        int row_marked = 0;
        for (j = 0; j < 2 * ns; j++) {
          paper_block *b = j < ns ? bd : ba;
          paper_cell *c = &b->cell[i][j % ns];
          size_t best = 0, m;
          for (m = 1; m < nmodels; m++)
            if (src[m][j].value[s] < src[best][j].value[s])
              best = m;
          c->used = 1;
          c->table = number;
          c->model = models[i];
          c->kmh = a->speeds[j % ns];
          c->volts = volts;
          c->quantity = j < ns ? PQ_MAX_DISPLACEMENT : PQ_MAX_DECELERATION;
          c->paper = published ? paper_w[i][j] : NAN;
          c->value[s] = wx[i * 2 * ns + j];
          c->time[s] = NAN;
          /* r_ij depends on x_ij and on the column's best alternative. */
          c->note[s] =
              (src[i][j].note[s] != NULL || src[best][j].note[s] != NULL) ? &paper_note_derived : NULL;
          row_marked |= c->note[s] != NULL;
        }
        {
          paper_cell *c = &bs->cell[i][0];
          c->used = 1;
          c->table = number;
          c->model = models[i];
          c->kmh = NAN;
          c->volts = volts;
          c->quantity = PQ_WPM_SCORE;
          c->paper = published ? paper_score[i] : NAN;
          c->value[s] = score[i];
          c->time[s] = NAN;
          c->note[s] = row_marked ? &paper_note_derived : NULL;
        }
      }
      /* Ranking, best first. */
      {
        size_t order[PAPER_MAX_ROWS], u, v;
        size_t len = strlen(t.epilogue[s]);
        for (u = 0; u < nmodels; u++)
          order[u] = u;
        for (u = 0; u < nmodels; u++)
          for (v = u + 1; v < nmodels; v++)
            if (score[order[v]] > score[order[u]]) {
              const size_t tmp = order[u];
              order[u] = order[v];
              order[v] = tmp;
            }
        len += (size_t)snprintf(t.epilogue[s] + len, sizeof t.epilogue[s] - len, "Ranking%s (%s):", vlabel,
                                paper_setting_name(s));
        for (u = 0; u < nmodels && len < sizeof t.epilogue[s]; u++)
          len += (size_t)snprintf(t.epilogue[s] + len, sizeof t.epilogue[s] - len, "%s %s", u ? " >" : "",
                                  paper_model_label(models[order[u]]));
        if (published && len < sizeof t.epilogue[s]) {
          size_t po[PAPER_MAX_ROWS];
          for (u = 0; u < nmodels; u++)
            po[u] = u;
          for (u = 0; u < nmodels; u++)
            for (v = u + 1; v < nmodels; v++)
              if (paper_score[po[v]] > paper_score[po[u]]) {
                const size_t tmp = po[u];
                po[u] = po[v];
                po[v] = tmp;
              }
          len += (size_t)snprintf(t.epilogue[s] + len, sizeof t.epilogue[s] - len, "; paper:");
          for (u = 0; u < nmodels && len < sizeof t.epilogue[s]; u++)
            len += (size_t)snprintf(t.epilogue[s] + len, sizeof t.epilogue[s] - len, "%s %s", u ? " >" : "",
                                    paper_model_label(models[po[u]]));
        }
        if (len < sizeof t.epilogue[s])
          snprintf(t.epilogue[s] + len, sizeof t.epilogue[s] - len, "\n");
      }
    }
  }
  if (rc == 0)
    paper_print(&t, a);
  paper_table_free(&t);
  return rc;
}

/* ---- a table program's frame ----------------------------------------------------------------- */

int paper_start(int argc, char **argv, const char *about, const double *volts, size_t n_volts, paper_args *a,
                paper_ctx **ctx) {
  const int rc = paper_parse_args(argc, argv, about, paper_kmh, 4, volts, n_volts, 0, a);
  if (rc >= 0)
    return rc;
  *ctx = paper_ctx_create();
  return *ctx == NULL ? 1 : -1;
}

int paper_finish(paper_ctx *ctx, paper_table *t, const paper_args *a, int rc, paper_extra_fn extra) {
  if (rc == 0)
    rc = paper_compute_table(ctx, t);
  if (rc == 0 && extra != NULL && a->paper_conditions)
    rc = extra(ctx, t);
  if (rc == 0)
    paper_print(t, a);
  paper_table_free(t);
  paper_ctx_free(ctx);
  return rc == 0 ? 0 : 1;
}
