/* paper.h -- what a program that reproduces one of the paper's Tables 7-12 includes: the parts of
 * the shared machinery (settings.h: the two settings and the quantities; cli.h: the command line;
 * runs.h: crash runs and their cached peaks; table.h: cells, blocks and tables; published.h: the
 * rules about the published values; print.h: the printed, CSV and summary forms; wpm_tables.h:
 * the weighted product tables) and the frame of a table program's main. Each table program only
 * states the paper's layout and its published numbers. */
#ifndef MRC_PAPER_H
#define MRC_PAPER_H

#include <stddef.h>

#include "cli.h"
#include "print.h"
#include "published.h"
#include "runs.h"
#include "settings.h"
#include "table.h"
#include "wpm_tables.h"

/* Parses the arguments (the paper's speeds and the given voltages as defaults) and creates the
 * run cache: returns -1 to go on, or the program's exit status. */
int paper_start(int argc, char **argv, const char *about, const double *volts, size_t n_volts, paper_args *a,
                paper_ctx **ctx);
/* Values a program adds after its table is computed, at the paper's own conditions. */
typedef int (*paper_extra_fn)(paper_ctx *ctx, paper_table *t);
/* Computes the table the program built (rc: 0 when building it went well), adds the extra values
 * (may be NULL), prints it and frees the table and the cache: returns the exit status. */
int paper_finish(paper_ctx *ctx, paper_table *t, const paper_args *a, int rc, paper_extra_fn extra);

/* The whole main of a weighted product table program at the paper's voltage 2.25 V (see
 * paper_wpm_table for the arguments): returns the exit status. */
int paper_wpm_main(int argc, char **argv, const char *about, int number, int source, const char *title,
                   const int *models, size_t nmodels, const double (*paper_w)[8], const double *paper_score);

#endif /* MRC_PAPER_H */
