/* deviations.c -- the grouped list of deviations above 0.1 % (see deviations.h). The cells of the
 * blocks and the text rows are visited once per cause, in order of the first cell with that cause,
 * so that each cause is printed once with all its cells; causes beyond the first MAX_CAUSES share
 * one last group. */
#include "deviations.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "published.h"

enum { MAX_CAUSES = 12, CAUSE_LEN = 320 };

/* The distinct causes met so far. */
typedef struct cause_list {
  size_t n;
  char text[MAX_CAUSES][CAUSE_LEN];
} cause_list;

/* Index of a cause in the list, added when new; MAX_CAUSES when the list is full. */
static size_t cause_index(cause_list *l, const char *cause) {
  size_t j;
  for (j = 0; j < l->n; j++)
    if (strcmp(l->text[j], cause) == 0)
      return j;
  if (l->n < MAX_CAUSES)
    snprintf(l->text[l->n++], sizeof l->text[0], "%s", cause);
  return j;
}

/* How one deviating cell is named in the list: "tag row col (+x.xx%[, peak at t s]);". */
static void item_of(const paper_table *t, const paper_block *b, size_t r, size_t k, int s, double dev,
                    char *item, size_t n) {
  const paper_cell *c = b ? &b->cell[r][k] : &t->text[r];
  if (b)
    snprintf(item, n, " %s %s%s%s (%+.2f%%", b->tag, b->row[r], b->ncols > 1 ? " " : "",
             b->ncols > 1 ? b->col[k] : "", 100.0 * dev);
  else
    snprintf(item, n, " %s (%+.2f%%", t->text_label[r], 100.0 * dev);
  if (paper_peak_after_horizon(c, s))
    snprintf(item + strlen(item), n - strlen(item), ", peak at %.3f s", c->time[s]);
  snprintf(item + strlen(item), n - strlen(item), ")%s", ";");
}

/* Where the printing of one group stands. */
typedef struct group_out {
  int any;        /* the list's heading is printed */
  size_t printed; /* cells printed in this group */
  size_t col;     /* column of the line being written */
} group_out;

static void print_item(group_out *o, size_t g, const char *cause, const char *item) {
  if (!o->any)
    printf("\nDeviations above 0.1 %% and their causes:\n");
  o->any = 1;
  if (o->printed == 0) {
    printf("- %s:\n   ", g < MAX_CAUSES ? cause : "other causes");
    o->col = 3;
  }
  if (o->col > 3 && o->col + strlen(item) > 110) {
    printf("\n   ");
    o->col = 3;
  }
  printf("%s", item);
  o->col += strlen(item);
  o->printed++;
}

/* Prints the cells of group g (block cells, then text rows, i == nblocks), collecting causes. */
static void print_group(const paper_table *t, int s, size_t g, cause_list *causes, group_out *o) {
  size_t i, r, k;
  o->printed = 0;
  o->col = 0;
  for (i = 0; i < t->nblocks + 1; i++) {
    const paper_block *b = i < t->nblocks ? t->block[i] : NULL;
    const size_t nrows = b ? b->nrows : t->ntext, ncols = b ? b->ncols : 1;
    for (r = 0; r < nrows; r++)
      for (k = 0; k < ncols; k++) {
        const paper_cell *c = b ? &b->cell[r][k] : &t->text[r];
        char buf[CAUSE_LEN], item[160];
        const char *cause;
        const double dev = paper_deviation(c, s);
        if (!c->used || !isfinite(dev) || fabs(dev) <= 1e-3)
          continue;
        cause = paper_deviation_cause(c, s, buf, sizeof buf);
        if (cause_index(causes, cause) != g)
          continue;
        item_of(t, b, r, k, s, dev, item, sizeof item);
        print_item(o, g, cause, item);
      }
  }
  if (o->printed)
    printf("\n");
}

void paper_print_deviations(const paper_table *t, int s) {
  cause_list causes;
  group_out o;
  size_t g;
  causes.n = 0;
  o.any = 0;
  for (g = 0; g <= MAX_CAUSES; g++)
    print_group(t, s, g, &causes, &o);
}
