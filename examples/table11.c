/* table11.c -- reproduces the paper's Table 11: the maximum energy absorbed by one MRA in the three
 * integrated models at 35-85 km/h, 2.25 V. The consistent value is the maximum over time of the
 * running absorbed energy of eq 17 (the integral of F d(stroke)); the published values are the
 * maximum over time of F*x, x the position of the mass the MRA drives, a product and not a work.
 * See common/paper.h. */
#include "paper.h"

#include <math.h>
#include <stdio.h>

static const int models[3] = {MRC_MODEL_1DOF_INTEGRATED, MRC_MODEL_2DOF_INTEGRATED_M1,
                              MRC_MODEL_2DOF_INTEGRATED_M2};
/* [speed][model], kJ */
static const double paper_e[4][3] = {{3.9230, 2.0150, 1.8240},
                                     {6.5650, 3.2810, 2.9310},
                                     {13.8760, 6.7320, 5.9260},
                                     {23.8900, 11.4110, 9.9630}};

/* The block of one voltage: rows = speeds, columns = the three models. 0 on success. */
static int energy_block(paper_table *t, const paper_args *a, double volts) {
  char title[96];
  paper_block *b;
  size_t i, j;
  snprintf(title, sizeof title, "Maximum energy absorbed by one MRA (kJ) at %.4g V", volts);
  b = paper_block_new(t, title, "energy", 1.0, 4);
  if (b == NULL)
    return 1;
  paper_speed_rows(b, a);
  b->ncols = 3;
  snprintf(b->col[0], sizeof b->col[0], "1-DoF integrated");
  snprintf(b->col[1], sizeof b->col[1], "2-DoF integrated M1");
  snprintf(b->col[2], sizeof b->col[2], "2-DoF integrated M2");
  for (i = 0; i < a->n_speeds; i++) {
    const int k = volts == 2.25 ? paper_find(paper_kmh, 4, a->speeds[i]) : -1;
    for (j = 0; j < 3; j++)
      paper_cell_init(&b->cell[i][j], 11, models[j], a->speeds[i], volts, PQ_MRA_ENERGY,
                      k < 0 ? NAN : paper_e[k][j]);
  }
  return 0;
}

int main(int argc, char **argv) {
  static const double volts[1] = {2.25};
  paper_args a;
  paper_table t;
  paper_ctx *ctx;
  size_t iv;
  int rc = paper_start(argc, argv, "Table 11: maximum energy absorbed by one MRA in the integrated models.",
                       volts, 1, &a, &ctx);
  if (rc >= 0)
    return rc;
  rc = 0;
  paper_table_init(&t, 11, "maximum energy absorbed by one MRA (kJ)");
  for (iv = 0; iv < a.n_volts && rc == 0; iv++)
    rc = energy_block(&t, &a, a.volts[iv]);
  return paper_finish(ctx, &t, &a, rc, NULL);
}
