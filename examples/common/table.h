/* table.h -- what a table program builds: cells (a quantity of a model at a condition, with its
 * published value and the value computed in each setting), blocks of cells laid out as the
 * paper's tables are, values quoted in the paper's text, and the tables they make up; the layout
 * shared by the crash tables 7 and 9; and the computing of cells through the run cache. */
#ifndef MRC_PAPER_TABLE_H
#define MRC_PAPER_TABLE_H

#include <stddef.h>

#include "cli.h"
#include "runs.h"
#include "settings.h"

#define PAPER_MAX_ROWS 16
#define PAPER_MAX_COLS 16

/* Why a published value is not reproduced: 'E' it rests on an error of the paper (the computed
 * value shown is then the consistent one), 'N' no variant reproduces it, 'D' it is derived from
 * values that rest on errors of the paper. The rules that attach them are in published.h. */
typedef struct paper_note {
  char kind;
  const char *text;
} paper_note;

/* One cell: a quantity of a model at a condition. */
typedef struct paper_cell {
  int used;
  int table;    /* 7 ... 12 */
  int model;    /* mrc_model */
  double kmh;   /* impact speed, km/h; NAN for a score over speeds */
  double volts; /* commanded voltage, V */
  int quantity; /* paper_quantity */
  double paper; /* published value, NAN if none */
  int sig;      /* significant digits to compare with (0 = 4) */
  double value[PAPER_SETTINGS];
  double time[PAPER_SETTINGS]; /* time of the peak, s (NAN if not a peak) */
  const paper_note *note[PAPER_SETTINGS];
} paper_cell;

/* A used cell of a table with its condition and published value (NAN if none), nothing computed. */
void paper_cell_init(paper_cell *c, int table, int model, double kmh, double volts, int quantity,
                     double paper);

typedef struct paper_block {
  char title[128];
  char tag[48];      /* short name of the block's quantity, for the list of deviations */
  char row_head[24]; /* heading of the row labels ("model" when empty) */
  size_t nrows, ncols;
  char row[PAPER_MAX_ROWS][40];
  char col[PAPER_MAX_COLS][24];
  paper_cell cell[PAPER_MAX_ROWS][PAPER_MAX_COLS];
  double scale; /* printed = value * scale (e.g. 1e-3 for kN) */
  int decimals; /* printed decimals of computed values */
} paper_block;

typedef struct paper_table {
  int number;
  const char *title;
  size_t nblocks;
  paper_block *block[32];
  /* Values quoted in the text: one row each, printed with both settings side by side. */
  size_t ntext;
  char text_label[16][72];
  paper_cell text[16];
  double text_scale[16];
  int text_decimals[16];
  int text_kind[16];                  /* paper_text_kind */
  char epilogue[PAPER_SETTINGS][512]; /* extra lines printed after a setting's blocks */
} paper_table;

/* An empty table (free it with paper_table_free). */
void paper_table_init(paper_table *t, int number, const char *title);
/* A new block of zeroed cells at the end of the table, or NULL when the table is full or out of
 * memory. */
paper_block *paper_block_new(paper_table *t, const char *title, const char *tag, double scale, int decimals);
/* What a text row is: a value quoted in the text (also a CSV row when its quantity is one of the
 * CSV quantities), or a check that explains one (neither counted among the published values nor
 * written as CSV). */
enum paper_text_kind { PAPER_TEXT_QUOTED = 0, PAPER_TEXT_QUOTED_CSV = 1, PAPER_TEXT_CHECK = 2 };
/* Appends a copy of c as a text row (ignored when the table holds 16 already). */
void paper_text_row(paper_table *t, const char *label, const paper_cell *c, double scale, int decimals,
                    int kind);
void paper_table_free(paper_table *t);

/* Computes both settings of a cell from its table, model, condition and quantity, with the
 * as_published note the rules of published.h attach. 0 on success. */
int paper_compute(paper_ctx *ctx, paper_cell *cell);
/* Fills each block's cells with paper_compute. 0 on success. */
int paper_compute_table(paper_ctx *ctx, paper_table *t);

/* Label helpers. */
void paper_speed_label(char *buf, size_t n, double kmh);
void paper_volt_label(char *buf, size_t n, double volts);
/* Index of x in list (tolerance 1e-9), or -1. */
int paper_find(const double *list, size_t n, double x);

/* Rows of a block = the speeds of the arguments, labelled "N km/h" under the heading "speed". */
void paper_speed_rows(paper_block *b, const paper_args *a);
/* Columns of a block = the speeds of the arguments, labelled "N km/h". */
void paper_speed_cols(paper_block *b, const paper_args *a);
/* Rows of a block = the models (at most PAPER_MAX_ROWS), labelled by paper_model_label. */
void paper_model_rows(paper_block *b, const int *models, size_t nmodels);

/* The paper's four speeds, km/h. */
extern const double paper_kmh[4];

/* The displacement and deceleration blocks of a crash table (7, 9): rows = models, columns =
 * speeds, one pair of blocks per voltage. paper_x[model][speed] and paper_g[model][speed] are the
 * published values at the paper's speeds 35, 45, 65, 85 km/h and 2.25 V. */
int paper_crash_blocks(paper_table *t, const int *models, size_t nmodels, const double (*paper_x)[4],
                       const double (*paper_g)[4], const paper_args *a);

#endif /* MRC_PAPER_TABLE_H */
