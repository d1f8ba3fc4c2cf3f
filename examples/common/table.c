/* table.c -- building and computing the tables of table.h. A cell's as_published value comes from
 * the consistent run when the published value rests on an error of the paper, so that the value
 * shown is the physical one and the note says why it differs. */
#include "table.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "published.h"

const double paper_kmh[4] = {35.0, 45.0, 65.0, 85.0};

void paper_cell_init(paper_cell *c, int table, int model, double kmh, double volts, int quantity,
                     double paper) {
  memset(c, 0, sizeof *c);
  c->used = 1;
  c->table = table;
  c->model = model;
  c->kmh = kmh;
  c->volts = volts;
  c->quantity = quantity;
  c->paper = paper;
}

void paper_table_init(paper_table *t, int number, const char *title) {
  memset(t, 0, sizeof *t);
  t->number = number;
  t->title = title;
}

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

int paper_compute(paper_ctx *ctx, paper_cell *c) {
  int s;
  for (s = 0; s < PAPER_SETTINGS; s++) {
    const paper_note *note =
        s == PAPER_AS_PUBLISHED ? paper_published_note(c->table, c->model, c->quantity) : NULL;
    const int run_setting = (note != NULL && note->kind == 'E') ? PAPER_CONSISTENT : s;
    if (paper_run_value(ctx, c->model, c->kmh, c->volts, run_setting, c->quantity, &c->value[s],
                        &c->time[s]) != 0)
      return 1;
    c->note[s] = note;
  }
  return 0;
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

void paper_speed_rows(paper_block *b, const paper_args *a) {
  size_t i;
  snprintf(b->row_head, sizeof b->row_head, "speed");
  b->nrows = a->n_speeds;
  for (i = 0; i < a->n_speeds; i++)
    paper_speed_label(b->row[i], sizeof b->row[i], a->speeds[i]);
}

void paper_speed_cols(paper_block *b, const paper_args *a) {
  size_t j;
  b->ncols = a->n_speeds;
  for (j = 0; j < a->n_speeds; j++)
    paper_speed_label(b->col[j], sizeof b->col[j], a->speeds[j]);
}

void paper_model_rows(paper_block *b, const int *models, size_t nmodels) {
  size_t i;
  b->nrows = nmodels;
  for (i = 0; i < nmodels; i++)
    snprintf(b->row[i], sizeof b->row[i], "%s", paper_model_label(models[i]));
}

int paper_find(const double *list, size_t n, double x) {
  size_t i;
  for (i = 0; i < n; i++)
    if (fabs(list[i] - x) <= 1e-9 * (1.0 + fabs(x)))
      return (int)i;
  return -1;
}

/* One block of a crash table: quantity q (0 displacement, 1 deceleration) of every model at every
 * speed of the arguments, at one voltage. */
static int crash_block(paper_table *t, int q, double volts, const int *models, size_t nmodels,
                       const double (*published)[4], const paper_args *a) {
  char title[128], tag[48], vtag[24] = "";
  paper_block *b;
  size_t i, j;
  if (a->n_volts > 1)
    snprintf(vtag, sizeof vtag, " %g V", volts);
  snprintf(title, sizeof title, "%s%s%.4g V",
           q == 0 ? "Maximum displacement (m)" : "Maximum deceleration (g)", " at ", volts);
  snprintf(tag, sizeof tag, "%s%s", q == 0 ? "max displacement" : "max deceleration", vtag);
  b = paper_block_new(t, title, tag, 1.0, 4);
  if (b == NULL)
    return 1;
  paper_model_rows(b, models, nmodels);
  paper_speed_cols(b, a);
  for (i = 0; i < nmodels; i++)
    for (j = 0; j < a->n_speeds; j++) {
      const int k = volts == 2.25 ? paper_find(paper_kmh, 4, a->speeds[j]) : -1;
      paper_cell_init(&b->cell[i][j], t->number, models[i], a->speeds[j], volts,
                      q == 0 ? PQ_MAX_DISPLACEMENT : PQ_MAX_DECELERATION, k < 0 ? NAN : published[i][k]);
    }
  return 0;
}

int paper_crash_blocks(paper_table *t, const int *models, size_t nmodels, const double (*paper_x)[4],
                       const double (*paper_g)[4], const paper_args *a) {
  size_t iv;
  if (nmodels > PAPER_MAX_ROWS || a->n_speeds > PAPER_MAX_COLS)
    return 1;
  for (iv = 0; iv < a->n_volts; iv++)
    if (crash_block(t, 0, a->volts[iv], models, nmodels, paper_x, a) != 0 ||
        crash_block(t, 1, a->volts[iv], models, nmodels, paper_g, a) != 0)
      return 1;
  return 0;
}
