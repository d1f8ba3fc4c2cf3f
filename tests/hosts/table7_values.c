/* table7_values.c -- the cells of Table 7 in the consistent setting at full precision (%.17g):
 * the reference the Octave test compares matlab/examples/table7_csv.m with to 1e-12 relative.
 * Each value comes from the helpers the table7 program uses (examples/common: paper_run_value),
 * in table7 --csv's row order: model,velocity_kmh,quantity,value. */
#include "runs.h"

#include <stdio.h>

int main(void) {
  static const int models[3] = {MRC_MODEL_1DOF_BASE, MRC_MODEL_1DOF_INTEGRATED, MRC_MODEL_1DOF_EXTENDED};
  static const double speeds[4] = {35.0, 45.0, 65.0, 85.0};
  static const int quantities[2] = {PQ_MAX_DISPLACEMENT, PQ_MAX_DECELERATION};
  paper_ctx *ctx = paper_ctx_create();
  double v = 0.0, t = 0.0;
  int q, i, k;
  if (ctx == NULL)
    return 1;
  for (q = 0; q < 2; q++)
    for (i = 0; i < 3; i++)
      for (k = 0; k < 4; k++) {
        if (paper_run_value(ctx, models[i], speeds[k], 2.25, PAPER_CONSISTENT, quantities[q], &v, &t) != 0)
          return 1;
        printf("%s,%g,%s,%.17g\n", mrc_model_name(models[i]), speeds[k], paper_quantity_name(quantities[q]), v);
      }
  if (paper_run_value(ctx, MRC_MODEL_1DOF_INTEGRATED, 85.0, 2.25, PAPER_CONSISTENT, PQ_MRA_FORCE_MAX, &v, &t) != 0)
    return 1;
  printf("%s,%g,%s,%.17g\n", mrc_model_name(MRC_MODEL_1DOF_INTEGRATED), 85.0, paper_quantity_name(PQ_MRA_FORCE_MAX), v);
  paper_ctx_free(ctx);
  return 0;
}
