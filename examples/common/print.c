/* print.c -- the report, CSV and summary forms of a table (see print.h) on stdout. A published
 * value counts as reproduced by published.h's rule; notes are numbered per setting in the order
 * the printed cells first meet them. */
#include "print.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "deviations.h"
#include "published.h"

/* ---- counts ----------------------------------------------------------------------------------- */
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

static int unmarked(const tally *t) {
  return t->published - t->reproduced - t->marked[0] - t->marked[1] - t->marked[2];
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

/* ---- summary and CSV -------------------------------------------------------------------------- */
static void summary_row(int number, const char *what, const tally *tl) {
  const tally *p = &tl[PAPER_AS_PUBLISHED];
  printf("%d,%s,%d,%d,%d,%d,%d,%d,%d\n", number, what, p->published, tl[PAPER_CONSISTENT].reproduced,
         p->reproduced, p->marked[0], p->marked[1], p->marked[2], unmarked(p));
}

static void print_summary(const paper_table *t) {
  tally tl[PAPER_SETTINGS], tt[PAPER_SETTINGS];
  tally_table(t, tl, tt);
  printf("table,values,published,consistent_reproduced,as_published_reproduced,as_published_E,"
         "as_published_N,as_published_D,as_published_unmarked\n");
  summary_row(t->number, "table", tl);
  if (t->ntext > 0)
    summary_row(t->number, "text", tt);
}

static void csv_number(double x) {
  if (isfinite(x))
    printf("%.10g", x);
}

static void csv_cell(const paper_cell *c) {
  int s;
  /* The WPM cells of a criterion are dimensionless, like the scores. */
  const int wpm = paper_table_is_wpm(c->table);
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

static void print_csv(const paper_table *t) {
  size_t i, r, k;
  printf("table,model,velocity_kmh,voltage_V,quantity,unit,setting,computed,paper\n");
  for (i = 0; i < t->nblocks; i++)
    for (r = 0; r < t->block[i]->nrows; r++)
      for (k = 0; k < t->block[i]->ncols; k++)
        if (t->block[i]->cell[r][k].used)
          csv_cell(&t->block[i]->cell[r][k]);
  for (i = 0; i < t->ntext; i++)
    if (t->text_kind[i] == PAPER_TEXT_QUOTED_CSV)
      csv_cell(&t->text[i]);
}

/* ---- the report --------------------------------------------------------------------------------- */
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

/* '=' reproduced, the note's kind and number, or nothing. */
static void flag_of(const paper_cell *c, int s, note_list *notes, char *buf, size_t n) {
  if (paper_reproduced(c, s))
    snprintf(buf, n, "=");
  else if (c->note[s] != NULL)
    snprintf(buf, n, "%c%u", c->note[s]->kind, (unsigned)note_number(notes, c->note[s]));
  else
    snprintf(buf, n, "%s", "");
}

static void print_block_head(const paper_block *b) {
  size_t k;
  printf("\n%s\n", b->title);
  printf("%-16s", "");
  for (k = 0; k < b->ncols; k++)
    printf("  %-27s", b->col[k]);
  printf("\n%-16s", b->row_head[0] ? b->row_head : "model");
  for (k = 0; k < b->ncols; k++)
    printf("  %7s %8s %8s", "paper", "computed", "dev");
  printf("\n");
}

static void print_block_cell(const paper_block *b, const paper_cell *c, int s, note_list *notes) {
  char paper[24] = "", dev[24], flag[8];
  if (!c->used) {
    printf("  %-27s", "");
    return;
  }
  if (isfinite(c->paper))
    snprintf(paper, sizeof paper, "%.*f", b->decimals, c->paper * b->scale);
  format_deviation(dev, sizeof dev, paper_deviation(c, s));
  flag_of(c, s, notes, flag, sizeof flag);
  printf("  %7s %8.*f %8s%-2s", paper, b->decimals, c->value[s] * b->scale, dev, flag);
}

static void print_block(const paper_block *b, int s, note_list *notes) {
  size_t r, k;
  print_block_head(b);
  for (r = 0; r < b->nrows; r++) {
    printf("%-16s", b->row[r]);
    for (k = 0; k < b->ncols; k++)
      print_block_cell(b, &b->cell[r][k], s, notes);
    printf("\n");
  }
}

/* One text row: label, published value, then value, deviation and flag in each setting. */
static void print_text_row(const paper_table *t, size_t i, note_list notes[PAPER_SETTINGS]) {
  const paper_cell *c = &t->text[i];
  const double sc = t->text_scale[i];
  const int dec = t->text_decimals[i];
  char label[96];
  int s;
  snprintf(label, sizeof label, "%s%s", t->text_kind[i] == PAPER_TEXT_CHECK ? "check: " : "",
           t->text_label[i]);
  printf("%-48s %9.*f ", label, dec, c->paper * sc);
  for (s = 0; s < PAPER_SETTINGS; s++) {
    char dev[24], flag[8], cellbuf[48];
    format_deviation(dev, sizeof dev, paper_deviation(c, s));
    flag_of(c, s, &notes[s], flag, sizeof flag);
    snprintf(cellbuf, sizeof cellbuf, "%.*f %s %s", dec + 1, c->value[s] * sc, dev, flag);
    printf(" %-22s", cellbuf);
  }
  printf("\n");
}

static void print_text_rows(const paper_table *t, note_list notes[PAPER_SETTINGS]) {
  size_t i;
  if (t->ntext == 0)
    return;
  printf("\n%-48s %9s  %-22s %-22s\n", "Values quoted in the text (and checks)", "paper", "consistent",
         "as_published");
  for (i = 0; i < t->ntext; i++)
    print_text_row(t, i, notes);
}

static void print_notes(const note_list notes[PAPER_SETTINGS]) {
  size_t i;
  int s;
  for (s = 0; s < PAPER_SETTINGS; s++) {
    if (notes[s].n > 0)
      printf("\nNotes (%s):\n", paper_setting_name(s));
    for (i = 0; i < notes[s].n; i++)
      printf("  %c%u: %s\n", notes[s].note[i]->kind, (unsigned)(i + 1), notes[s].note[i]->text);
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
             tl[s].marked[2], unmarked(&tl[s]));
  }
  printf(".\n");
}

static void print_report(const paper_table *t) {
  note_list notes[PAPER_SETTINGS];
  tally tl[PAPER_SETTINGS], tt[PAPER_SETTINGS];
  size_t i;
  int s;
  tally_table(t, tl, tt);
  memset(notes, 0, sizeof notes);
  printf("\nTable %d -- %s\n", t->number, t->title);
  printf("Per cell: the published value, the computed one, their relative deviation and a flag: '=' the\n"
         "published value is reproduced to 4 significant digits (or to its printed precision, if fewer);\n"
         "E it rests on an error of the paper, which is not imitated: the consistent value is shown;\n"
         "N no variant reproduces it; D it is computed from values marked E.\n");
  for (s = 0; s < PAPER_SETTINGS; s++) {
    printf("\n=== setting %s: %s\n", paper_setting_name(s), paper_setting_about(s));
    for (i = 0; i < t->nblocks; i++)
      print_block(t->block[i], s, &notes[s]);
    if (t->epilogue[s][0] != '\0')
      printf("\n%s", t->epilogue[s]);
  }
  print_text_rows(t, notes);
  print_notes(notes);
  for (s = 0; s < PAPER_SETTINGS; s++) {
    printf("\n--- %s", paper_setting_name(s));
    paper_print_deviations(t, s);
  }
  printf("\nTable %d summary of the published values:\n", t->number);
  print_tally("table cells", tl);
  if (t->ntext > 0)
    print_tally("values quoted in the text", tt);
}

void paper_print(const paper_table *t, const paper_args *a) {
  if (a->summary)
    print_summary(t);
  else if (a->csv)
    print_csv(t);
  else
    print_report(t);
}
