/* paper.h -- shared machinery of the programs that reproduce the paper's Tables 7-12 and figure
 * data: command-line options, the two settings (`consistent`: the library's physics with the
 * paper's stated parameters; `as_published`: the choices behind the published numbers where they
 * are physical options -- initial filter state, accumulator offset, horizon, the paper's metric
 * definitions), a cache of crash runs with their exact peaks, the notes that mark published
 * values resting on an error of the paper, and printing of tables (paper, computed, relative
 * deviation per cell) and long-format CSV. Each table program only states the paper's layout and
 * its published numbers. */
#ifndef MRC_PAPER_H
#define MRC_PAPER_H

#include <stddef.h>
#include <stdio.h>

#include "mrcrash.h"

#define PAPER_G 9.81      /* m/s^2: the value that reproduces the paper's decelerations */
#define PAPER_MAX_LIST 16 /* most speeds or voltages one program takes */
#define PAPER_MAX_ROWS 16
#define PAPER_MAX_COLS 16

enum paper_setting { PAPER_CONSISTENT = 0, PAPER_AS_PUBLISHED = 1, PAPER_SETTINGS = 2 };

/* The quantities of the CSV output (names and units in paper_quantity_name/unit). */
enum paper_quantity {
  PQ_MAX_DISPLACEMENT = 0,       /* occupant (M or M2) max crush, m */
  PQ_MAX_DECELERATION = 1,       /* occupant max |a|, g */
  PQ_FRONT_MAX_DISPLACEMENT = 2, /* front mass (M or M1) max crush, m */
  PQ_MRA_ENERGY = 3,             /* energy absorbed by one MRA, kJ */
  PQ_MRA_STROKE = 4,             /* max |stroke| of one MRA, m */
  PQ_MRA_FORCE_MAX = 5,          /* max |force| of one MRA, N */
  PQ_WPM_SCORE = 6,              /* weighted product method cell or score, dimensionless */
  PQ_COUNT = 7
};

const char *paper_quantity_name(int q);
const char *paper_quantity_unit(int q);
const char *paper_setting_name(int setting);
/* One line saying what a setting is, for the printed tables. */
const char *paper_setting_about(int setting);
/* Short model label for printed tables ("Base model", "Integrated M1", ...). */
const char *paper_model_label(int model);

/* ---- command line --------------------------------------------------------------------------- */
typedef struct paper_args {
  int csv;
  int summary; /* --summary: only the counts of reproduced published values, as CSV */
  size_t n_speeds, n_volts;
  double speeds[PAPER_MAX_LIST]; /* km/h */
  double volts[PAPER_MAX_LIST];  /* V */
  int paper_conditions;          /* 1 when neither list was given: the paper's own conditions */
  const char *out_dir;           /* first positional argument (fig_data only), else NULL */
} paper_args;

/* Parses --csv, --summary, --speeds LIST, --voltages LIST, --help (and, when want_dir, one folder).
 * Returns -1 to go on, or the exit status: 0 after --help, 2 after a bad argument (usage on stderr). */
int paper_parse_args(int argc, char **argv, const char *about, const double *speeds, size_t n_speeds,
                     const double *volts, size_t n_volts, int want_dir, paper_args *a);

/* ---- settings and runs ---------------------------------------------------------------------- */
/* Model options and end time of a run of `model` at `kmh` and `volts` in a setting. */
void paper_setting_options(int setting, int model, double kmh, double volts, mrc_model_options *o,
                           double *t_end);
/* Runs a setting's crash and returns a new result with its network (peaks only unless sample_dt
 * > 0). Prints the failure and returns non-zero on error. */
int paper_run_result(int model, double kmh, double volts, int setting, double t_end_override,
                     double sample_dt, mrc_net **net, mrc_result **res);

typedef struct paper_ctx paper_ctx;
paper_ctx *paper_ctx_create(void);
void paper_ctx_free(paper_ctx *ctx);

/* Why a published value is not reproduced: 'E' it rests on an error of the paper (the computed
 * value shown is then the consistent one), 'N' no variant reproduces it, 'D' it is derived from
 * values that rest on errors of the paper. */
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

/* Computes both settings of a cell from its table, model, condition and quantity. 0 on success. */
int paper_compute(paper_ctx *ctx, paper_cell *cell);

/* The as_published note of a cell (NULL if none), by the rules of the paper's digest. */
const paper_note *paper_published_note(int table, int model, int quantity);
extern const paper_note paper_note_derived;

/* Published values reproduced: |computed - paper| <= half a unit of the sig-th significant digit. */
int paper_reproduced(const paper_cell *c, int setting);
double paper_deviation(const paper_cell *c, int setting); /* relative, NAN without a paper value */

/* ---- printing --------------------------------------------------------------------------------- */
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

paper_block *paper_block_new(paper_table *t, const char *title, const char *tag, double scale, int decimals);
/* What a text row is: a value quoted in the text (also a CSV row when its quantity is one of the
 * CSV quantities), or a check that explains one (neither counted among the published values nor
 * written as CSV). */
enum paper_text_kind { PAPER_TEXT_QUOTED = 0, PAPER_TEXT_QUOTED_CSV = 1, PAPER_TEXT_CHECK = 2 };
void paper_text_row(paper_table *t, const char *label, const paper_cell *c, double scale, int decimals,
                    int kind);
/* Prints the whole table (both settings, notes, deviations above 0.1 % with their causes and the
 * count of reproduced cells), its CSV rows (a->csv, with the header), or the counts (a->summary). */
void paper_print(const paper_table *t, const paper_args *a);
void paper_table_free(paper_table *t);

/* Fills each block's cells with paper_compute. 0 on success. */
int paper_compute_table(paper_ctx *ctx, paper_table *t);

/* ---- a table program's frame ----------------------------------------------------------------- */
/* The paper's four speeds, km/h. */
extern const double paper_kmh[4];
/* Parses the arguments (the paper's speeds and the given voltages as defaults) and creates the
 * run cache: returns -1 to go on, or the program's exit status. */
int paper_start(int argc, char **argv, const char *about, const double *volts, size_t n_volts, paper_args *a,
                paper_ctx **ctx);
/* Values a program adds after its table is computed, at the paper's own conditions. */
typedef int (*paper_extra_fn)(paper_ctx *ctx, paper_table *t);
/* Computes the table the program built (rc: 0 when building it went well), adds the extra values
 * (may be NULL), prints it and frees the table and the cache: returns the exit status. */
int paper_finish(paper_ctx *ctx, paper_table *t, const paper_args *a, int rc, paper_extra_fn extra);

/* Label helpers. */
void paper_speed_label(char *buf, size_t n, double kmh);
void paper_volt_label(char *buf, size_t n, double volts);
/* Index of x in list (tolerance 1e-9), or -1. */
int paper_find(const double *list, size_t n, double x);

/* The displacement and deceleration blocks of a crash table (7, 9): rows = models, columns =
 * speeds, one pair of blocks per voltage. paper_x[model][speed] and paper_g[model][speed] are the
 * published values at the paper's speeds 35, 45, 65, 85 km/h and 2.25 V. */
int paper_crash_blocks(paper_table *t, const int *models, size_t nmodels, const double (*paper_x)[4],
                       const double (*paper_g)[4], const paper_args *a);

/* Position (m) of a node at time t of a setting's run (the final state of a run ending at t). */
int paper_position_at(int model, double kmh, double volts, int setting, double t, int node, double *x);

/* Weighted product tables (8, 10) over the displacement and deceleration of a crash table
 * (7, 9): displacement weight 0.6 and deceleration 0.4, each split evenly over the speeds.
 * paper_w[model][0..7] are the published cells (4 speeds x 2 criteria), paper_score[model]. */
int paper_wpm_table(paper_ctx *ctx, int number, int source, const char *title, const int *models,
                    size_t nmodels, const double (*paper_w)[8], const double *paper_score,
                    const paper_args *a);

#endif /* MRC_PAPER_H */
