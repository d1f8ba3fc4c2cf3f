/* table9.c -- reproduces the paper's Table 9 (maximum displacement and deceleration of the
 * occupant cabin M2 in the five 2-DoF models at 35-85 km/h, 2.25 V) and the 2-DoF values quoted in
 * its text (front-mass crush 0.342 / 0.276 / 0.348 m, MRA force peaks 20.14 kN and 6.63 kN), in the
 * `consistent` and `as_published` settings; see common/paper.h. */
#include "paper.h"

#include <math.h>

static const int models[5] = {MRC_MODEL_2DOF_BASE, MRC_MODEL_2DOF_INTEGRATED_M1, MRC_MODEL_2DOF_EXTENDED_M1,
                              MRC_MODEL_2DOF_INTEGRATED_M2, MRC_MODEL_2DOF_EXTENDED_M2};
static const double paper_x[5][4] = {{0.5334, 0.6858, 0.9906, 1.2955},
                                     {0.4718, 0.6079, 0.8800, 1.1522},
                                     {1.2614, 1.6282, 2.3617, 3.0952},
                                     {0.4752, 0.6135, 0.8902, 1.1669},
                                     {0.8542, 1.1093, 1.6198, 2.1305}};
static const double paper_g[5][4] = {{11.8476, 15.2326, 22.0026, 28.7727},
                                     {13.5796, 17.429, 25.1279, 32.8267},
                                     {4.2584, 5.4326, 7.7811, 10.1295},
                                     {13.4408, 17.2303, 24.8098, 32.3898},
                                     {14.3038, 18.3907, 26.5643, 34.7379}};

static int text_row(paper_ctx *ctx, paper_table *t, const char *label, int model, int quantity, double paper,
                    int sig, double scale, int decimals) {
  paper_cell c;
  paper_cell_init(&c, 9, model, 35.0, 2.25, quantity, paper);
  c.sig = sig;
  if (paper_compute(ctx, &c) != 0)
    return 1;
  paper_text_row(t, label, &c, scale, decimals, PAPER_TEXT_QUOTED_CSV);
  return 0;
}

/* The published deceleration of the extended M2 model is the closed-form t = 0 spike 2*c0a*v0/M2
 * of an algebraic loop started with ydot = 0: the force of two MRAs' dashpots c0 against the full
 * impact speed. Evaluated here from the model's parameters, as a check row. */
static void spike_check(paper_table *t) {
  paper_cell c;
  mrc_model_options o;
  double c0a = 0.0;
  int s;
  paper_cell_init(&c, 9, MRC_MODEL_2DOF_EXTENDED_M2, 35.0, 2.25, PQ_MAX_DECELERATION, 14.3038);
  (void)mrc_model_options_init(&o, sizeof o);
  (void)mrc_mra_param_default(MRC_MRA_C0A, &c0a);
  for (s = 0; s < PAPER_SETTINGS; s++) {
    c.value[s] = o.mra_count * c0a * (35.0 / 3.6) / o.m2 / PAPER_G;
    c.time[s] = NAN;
  }
  paper_text_row(t, "Extended M2: 2*c0a*v0/M2 at 35 km/h (g)", &c, 1.0, 4, PAPER_TEXT_CHECK);
}

/* The values the paper's 2-DoF section quotes in its text, and the closed form behind the
 * extended M2 deceleration, at the paper's own conditions. */
static int text_values(paper_ctx *ctx, paper_table *t) {
  int rc = text_row(ctx, t, "Base: front M1 max crush (m)", MRC_MODEL_2DOF_BASE, PQ_FRONT_MAX_DISPLACEMENT,
                    0.342, 3, 1.0, 3);
  rc |= text_row(ctx, t, "Integrated M1: front M1 crush (m)", MRC_MODEL_2DOF_INTEGRATED_M1,
                 PQ_FRONT_MAX_DISPLACEMENT, 0.276, 3, 1.0, 3);
  rc |= text_row(ctx, t, "Integrated M2: front M1 crush (m)", MRC_MODEL_2DOF_INTEGRATED_M2,
                 PQ_FRONT_MAX_DISPLACEMENT, 0.348, 3, 1.0, 3);
  rc |= text_row(ctx, t, "Integrated M1: MRA force peak (kN)", MRC_MODEL_2DOF_INTEGRATED_M1,
                 PQ_MRA_FORCE_MAX, 20.14e3, 4, 1e-3, 2);
  rc |= text_row(ctx, t, "Integrated M2: MRA force peak (kN)", MRC_MODEL_2DOF_INTEGRATED_M2,
                 PQ_MRA_FORCE_MAX, 6.63e3, 3, 1e-3, 2);
  if (rc == 0)
    spike_check(t);
  return rc;
}

int main(int argc, char **argv) {
  static const double volts[1] = {2.25};
  paper_args a;
  paper_table t;
  paper_ctx *ctx;
  int rc = paper_start(argc, argv,
                       "Table 9: 2-DoF models, maximum displacement and deceleration of the cabin.", volts, 1,
                       &a, &ctx);
  if (rc >= 0)
    return rc;
  paper_table_init(&t, 9,
                   "2-DoF models: maximum displacement and maximum deceleration of the occupant cabin M2");
  rc = paper_crash_blocks(&t, models, 5, paper_x, paper_g, &a);
  return paper_finish(ctx, &t, &a, rc, text_values);
}
