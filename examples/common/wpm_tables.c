/* wpm_tables.c -- the weighted product tables (see wpm_tables.h). The method runs on the computed
 * crash table of each setting, so the consistent ranking is the one the physics gives; a cell is
 * marked D in a setting when its value or its column's best alternative rests on an error of the
 * paper, and a score when any cell of its row is. */
#include "wpm_tables.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "print.h"
#include "published.h"
#include "table.h"

/* What stays fixed over the voltages of one table. */
typedef struct wpm_spec {
  int number, source;
  const int *models;
  size_t nmodels, ns; /* models, speeds */
  const double (*paper_w)[8];
  const double *paper_score;
  const paper_args *a;
} wpm_spec;

/* The blocks of one voltage: weighted displacement, weighted deceleration, score. */
typedef struct wpm_blocks {
  paper_block *disp, *decel, *score;
  char vlabel[24]; /* " at V V" when the table has several voltages, else "" */
} wpm_blocks;

/* The published matrix belongs to the paper's four speeds at 2.25 V, in that order. */
static int published_conditions(const wpm_spec *w, double volts) {
  const paper_args *a = w->a;
  return w->ns == 4 && volts == 2.25 && paper_find(paper_kmh, 4, a->speeds[0]) == 0 &&
         paper_find(paper_kmh, 4, a->speeds[1]) == 1 && paper_find(paper_kmh, 4, a->speeds[2]) == 2 &&
         paper_find(paper_kmh, 4, a->speeds[3]) == 3;
}

/* A block with a row per model and a column per speed (or the one column "score"). */
static paper_block *new_block(paper_table *t, const char *head, const char *tag, const wpm_spec *w,
                              int by_speed) {
  paper_block *b = paper_block_new(t, head, tag, 1.0, 4);
  if (b == NULL)
    return NULL;
  paper_model_rows(b, w->models, w->nmodels);
  if (by_speed) {
    paper_speed_cols(b, w->a);
  } else {
    b->ncols = 1;
    snprintf(b->col[0], sizeof b->col[0], "score");
  }
  return b;
}

/* Adds the three blocks of one voltage with their labels and their cells' conditions and
 * published values. 0 on success. */
static int add_blocks(paper_table *t, const wpm_spec *w, double volts, wpm_blocks *bl) {
  const int published = published_conditions(w, volts);
  char head[128], tag[48];
  size_t i, j;
  bl->vlabel[0] = '\0';
  if (w->a->n_volts > 1)
    snprintf(bl->vlabel, sizeof bl->vlabel, " at %g V", volts);
  snprintf(head, sizeof head, "Weighted-normalized maximum displacement, w = %.4g%s", 0.6 / (double)w->ns,
           bl->vlabel);
  snprintf(tag, sizeof tag, "weighted displacement%s", bl->vlabel);
  bl->disp = new_block(t, head, tag, w, 1);
  snprintf(head, sizeof head, "Weighted-normalized maximum deceleration, w = %.4g%s", 0.4 / (double)w->ns,
           bl->vlabel);
  snprintf(tag, sizeof tag, "weighted deceleration%s", bl->vlabel);
  bl->decel = new_block(t, head, tag, w, 1);
  snprintf(head, sizeof head, "Weighted score%s", bl->vlabel);
  snprintf(tag, sizeof tag, "score%s", bl->vlabel);
  bl->score = new_block(t, head, tag, w, 0);
  if (!bl->disp || !bl->decel || !bl->score)
    return 1;
  for (i = 0; i < w->nmodels; i++) {
    for (j = 0; j < 2 * w->ns; j++)
      paper_cell_init(j < w->ns ? &bl->disp->cell[i][j] : &bl->decel->cell[i][j - w->ns], w->number,
                      w->models[i], w->a->speeds[j % w->ns], volts,
                      j < w->ns ? PQ_MAX_DISPLACEMENT : PQ_MAX_DECELERATION,
                      published ? w->paper_w[i][j] : NAN);
    paper_cell_init(&bl->score->cell[i][0], w->number, w->models[i], NAN, volts, PQ_WPM_SCORE,
                    published ? w->paper_score[i] : NAN);
  }
  return 0;
}

/* The crash-table cells the method is fed with: src[model][speed] for the displacements, then
 * src[model][ns + speed] for the decelerations, both settings. 0 on success. */
static int compute_inputs(paper_ctx *ctx, const wpm_spec *w, double volts,
                          paper_cell src[PAPER_MAX_ROWS][PAPER_MAX_COLS]) {
  size_t i, j;
  for (i = 0; i < w->nmodels; i++)
    for (j = 0; j < 2 * w->ns; j++) {
      paper_cell *c = &src[i][j];
      paper_cell_init(c, w->source, w->models[i], w->a->speeds[j % w->ns], volts,
                      j < w->ns ? PQ_MAX_DISPLACEMENT : PQ_MAX_DECELERATION, NAN);
      if (paper_compute(ctx, c) != 0)
        return 1;
    }
  return 0;
}

/* Index of the best (smallest) alternative of criterion j in setting s. */
static size_t best_of_column(const wpm_spec *w, paper_cell src[PAPER_MAX_ROWS][PAPER_MAX_COLS], size_t j,
                             int s) {
  size_t best = 0, m;
  for (m = 1; m < w->nmodels; m++)
    if (src[m][j].value[s] < src[best][j].value[s])
      best = m;
  return best;
}

/* Runs the method on setting s of the inputs and fills the blocks' values and notes of s; the
 * scores are left in score. 0 on success. */
static int fill_setting(const wpm_spec *w, paper_cell src[PAPER_MAX_ROWS][PAPER_MAX_COLS], int s,
                        const wpm_blocks *bl, double score[PAPER_MAX_ROWS]) {
  const size_t nc = 2 * w->ns;
  double x[PAPER_MAX_ROWS * PAPER_MAX_COLS], wt[PAPER_MAX_COLS], wx[PAPER_MAX_ROWS * PAPER_MAX_COLS];
  size_t i, j;
  int wrc;
  for (j = 0; j < nc; j++)
    wt[j] = (j < w->ns ? 0.6 : 0.4) / (double)w->ns;
  for (i = 0; i < w->nmodels; i++)
    for (j = 0; j < nc; j++)
      x[i * nc + j] = src[i][j].value[s];
  wrc = mrc_wpm(w->nmodels, nc, x, wt, NULL, NULL, wx, score);
  if (wrc != MRC_OK) {
    fprintf(stderr, "mrc_wpm: %s\n", mrc_strerror(wrc));
    return 1;
  }
  for (i = 0; i < w->nmodels; i++) {
    paper_cell *sc = &bl->score->cell[i][0];
    int row_marked = 0;
    for (j = 0; j < nc; j++) {
      paper_cell *c = j < w->ns ? &bl->disp->cell[i][j] : &bl->decel->cell[i][j - w->ns];
      const size_t best = best_of_column(w, src, j, s);
      c->value[s] = wx[i * nc + j];
      c->time[s] = NAN;
      /* r_ij depends on x_ij and on the column's best alternative. */
      c->note[s] = (src[i][j].note[s] != NULL || src[best][j].note[s] != NULL) ? &paper_note_derived : NULL;
      row_marked |= c->note[s] != NULL;
    }
    sc->value[s] = score[i];
    sc->time[s] = NAN;
    sc->note[s] = row_marked ? &paper_note_derived : NULL;
  }
  return 0;
}

/* order[0..n) = the indices of score, highest first (ties keep the earlier first). */
static void rank_by_score(const double *score, size_t n, size_t *order) {
  size_t u, v;
  for (u = 0; u < n; u++)
    order[u] = u;
  for (u = 0; u < n; u++)
    for (v = u + 1; v < n; v++)
      if (score[order[v]] > score[order[u]]) {
        const size_t tmp = order[u];
        order[u] = order[v];
        order[v] = tmp;
      }
}

/* Appends the models' labels by descending score, " >" between them, to buf (length *len). */
static void append_ranking(char *buf, size_t size, size_t *len, const wpm_spec *w, const double *score) {
  size_t order[PAPER_MAX_ROWS], u;
  rank_by_score(score, w->nmodels, order);
  for (u = 0; u < w->nmodels && *len < size; u++)
    *len += (size_t)snprintf(buf + *len, size - *len, "%s %s", u ? " >" : "",
                             paper_model_label(w->models[order[u]]));
}

/* The ranking line of setting s, and the paper's own ranking where the paper publishes one. */
static void add_ranking(paper_table *t, const wpm_spec *w, int s, const char *vlabel, const double *score,
                        int published) {
  char *buf = t->epilogue[s];
  const size_t size = sizeof t->epilogue[s];
  size_t len = strlen(buf);
  len += (size_t)snprintf(buf + len, size - len, "Ranking%s (%s):", vlabel, paper_setting_name(s));
  append_ranking(buf, size, &len, w, score);
  if (published && len < size) {
    len += (size_t)snprintf(buf + len, size - len, "; paper:");
    append_ranking(buf, size, &len, w, w->paper_score);
  }
  if (len < size)
    snprintf(buf + len, size - len, "\n");
}

/* The blocks and ranking lines of one voltage. 0 on success. */
static int add_voltage(paper_ctx *ctx, paper_table *t, const wpm_spec *w, double volts) {
  paper_cell src[PAPER_MAX_ROWS][PAPER_MAX_COLS];
  double score[PAPER_MAX_ROWS];
  wpm_blocks bl;
  int s;
  if (add_blocks(t, w, volts, &bl) != 0 || compute_inputs(ctx, w, volts, src) != 0)
    return 1;
  for (s = 0; s < PAPER_SETTINGS; s++) {
    if (fill_setting(w, src, s, &bl, score) != 0)
      return 1;
    add_ranking(t, w, s, bl.vlabel, score, published_conditions(w, volts));
  }
  return 0;
}

int paper_wpm_table(paper_ctx *ctx, int number, int source, const char *title, const int *models,
                    size_t nmodels, const double (*paper_w)[8], const double *paper_score,
                    const paper_args *a) {
  paper_table t;
  wpm_spec w;
  size_t iv;
  int rc = 0;
  if (nmodels > PAPER_MAX_ROWS || 2 * a->n_speeds > PAPER_MAX_COLS) {
    fprintf(stderr, "table %d: at most %d speeds\n", number, PAPER_MAX_COLS / 2);
    return 1;
  }
  w.number = number;
  w.source = source;
  w.models = models;
  w.nmodels = nmodels;
  w.ns = a->n_speeds;
  w.paper_w = paper_w;
  w.paper_score = paper_score;
  w.a = a;
  paper_table_init(&t, number, title);
  for (iv = 0; iv < a->n_volts && rc == 0; iv++)
    rc = add_voltage(ctx, &t, &w, a->volts[iv]);
  if (rc == 0)
    paper_print(&t, a);
  paper_table_free(&t);
  return rc;
}
