/* table12.c -- reproduces the paper's Table 12: the maximum stroke of one MRA in the three
 * integrated models at 35-85 km/h and 0, 0.75, 1.5, 2.25 V. The stroke is the maximum |compression|
 * of the MRA element: the crush of M (1-DoF), of M1 (2-DoF integrated M1), and M2 relative to M1
 * (2-DoF integrated M2). See common/paper.h. */
#include "paper.h"

#include <math.h>
#include <stdio.h>

static const int models[3] = {MRC_MODEL_1DOF_INTEGRATED, MRC_MODEL_2DOF_INTEGRATED_M1,
                              MRC_MODEL_2DOF_INTEGRATED_M2};
static const char *const tags[3] = {"stroke 1-DoF", "stroke M1", "stroke M2"};
static const char *const titles[3] = {"1-DoF integrated model", "2-DoF integrated model with M1",
                                      "2-DoF integrated model with M2"};
/* [model][speed][voltage], m */
static const double paper_s[3][4][4] = {{{0.4407, 0.4407, 0.4407, 0.4407},
                                         {0.5666, 0.5666, 0.5666, 0.5666},
                                         {0.8184, 0.8184, 0.8184, 0.8184},
                                         {1.0702, 1.0702, 1.0702, 1.0702}},
                                        {{0.2912, 0.2860, 0.2810, 0.2762},
                                         {0.3746, 0.3683, 0.3623, 0.3566},
                                         {0.5413, 0.5330, 0.5250, 0.5174},
                                         {0.7080, 0.6976, 0.6877, 0.6782}},
                                        {{0.1468, 0.1401, 0.1338, 0.1280},
                                         {0.1890, 0.1814, 0.1743, 0.1676},
                                         {0.2735, 0.2641, 0.2553, 0.2469},
                                         {0.3580, 0.3468, 0.3362, 0.3263}}};

static const double paper_volts[4] = {0.0, 0.75, 1.5, 2.25};

/* The block of model m: rows = speeds, columns = voltages. 0 on success. */
static int stroke_block(paper_table *t, const paper_args *a, size_t m) {
  char title[96];
  paper_block *b;
  size_t i, j;
  snprintf(title, sizeof title, "Maximum stroke (m), %s", titles[m]);
  b = paper_block_new(t, title, tags[m], 1.0, 4);
  if (b == NULL)
    return 1;
  paper_speed_rows(b, a);
  b->ncols = a->n_volts;
  for (j = 0; j < a->n_volts; j++)
    paper_volt_label(b->col[j], sizeof b->col[j], a->volts[j]);
  for (i = 0; i < a->n_speeds; i++) {
    const int ks = paper_find(paper_kmh, 4, a->speeds[i]);
    for (j = 0; j < a->n_volts; j++) {
      const int kv = paper_find(paper_volts, 4, a->volts[j]);
      paper_cell_init(&b->cell[i][j], 12, models[m], a->speeds[i], a->volts[j], PQ_MRA_STROKE,
                      (ks < 0 || kv < 0) ? NAN : paper_s[m][ks][kv]);
    }
  }
  return 0;
}

int main(int argc, char **argv) {
  paper_args a;
  paper_table t;
  paper_ctx *ctx;
  size_t m;
  int rc = paper_start(argc, argv, "Table 12: maximum stroke of one MRA in the integrated models.",
                       paper_volts, 4, &a, &ctx);
  if (rc >= 0)
    return rc;
  rc = 0;
  paper_table_init(&t, 12, "maximum displacement (stroke) of one MRA during the crash (m)");
  for (m = 0; m < 3 && rc == 0; m++)
    rc = stroke_block(&t, &a, m);
  return paper_finish(ctx, &t, &a, rc, NULL);
}
