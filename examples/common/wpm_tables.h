/* wpm_tables.h -- the weighted product tables (8, 10): the method of eq 16 (mrc_wpm) over the
 * computed displacement and deceleration of a crash table (7, 9), displacement weight 0.6 and
 * deceleration 0.4, each split evenly over the speeds, every criterion minimised, in each setting,
 * with the ranking it gives. */
#ifndef MRC_PAPER_WPM_TABLES_H
#define MRC_PAPER_WPM_TABLES_H

#include <stddef.h>

#include "cli.h"
#include "runs.h"

/* Computes and prints weighted product table `number` over crash table `source` for the models,
 * one set of blocks per voltage of the arguments. paper_w[model][0..7] are the published cells
 * (4 speeds x 2 criteria) and paper_score[model] the published scores, compared only at the
 * paper's four speeds in order and 2.25 V. 0 on success. */
int paper_wpm_table(paper_ctx *ctx, int number, int source, const char *title, const int *models,
                    size_t nmodels, const double (*paper_w)[8], const double *paper_score,
                    const paper_args *a);

#endif /* MRC_PAPER_WPM_TABLES_H */
