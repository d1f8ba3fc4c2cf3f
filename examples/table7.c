/* table7.c -- reproduces the paper's Table 7 (maximum displacement and deceleration of the three
 * 1-DoF models at 35-85 km/h, 2.25 V) and the 1-DoF values quoted in its text (crush and time of
 * the base and integrated models, the reductions 17.47 % and 9.03 %, the MRA force peak of 59 kN
 * near 0.2 m), in the `consistent` and `as_published` settings; see common/paper.h. */
#include "paper.h"

#include <math.h>

static const int models[3] = {MRC_MODEL_1DOF_BASE, MRC_MODEL_1DOF_INTEGRATED, MRC_MODEL_1DOF_EXTENDED};
static const double paper_x[3][4] = {
    {0.4407, 0.5666, 0.8185, 1.0703}, {0.3637, 0.4665, 0.6722, 0.8779}, {1.2566, 1.6031, 2.2962, 2.9893}};
static const double paper_g[3][4] = {{17.8851, 22.9952, 33.2153, 43.4354},
                                     {16.269, 20.9468, 30.3027, 39.6588},
                                     {4.7084, 6.1078, 8.907, 11.7063}};

static const paper_note note_peak_time = {
    'N', "the printed peak time is a millisecond early: the crush is flat around its peak, and the "
         "crush at the printed time is within 0.02 % of the peak (next row)"};
static const paper_note note_0411 = {
    'N', "not reproduced by any variant; the paper's own Table 7 gives 0.3637 m at 35 km/h for this "
         "model (perhaps an earlier run)"};
static const paper_note note_59kN = {
    'N', "not reproduced by any variant: with u(0) = 0 the peak comes near 0.2 m as printed, but "
         "lower (also with the paper's reversed z sign); with the voltage on before impact it comes at "
         "t = 0, x = 0"};

static void text_cell(paper_cell *c, int model, double kmh, int quantity, double paper, int sig) {
  paper_cell_init(c, 7, model, kmh, 2.25, quantity, paper);
  c->sig = sig;
}

/* A text row holding the time of a cell's peak instead of its value. */
static paper_cell time_of(const paper_cell *c, double paper, int sig, const paper_note *note) {
  paper_cell t = *c;
  int s;
  t.paper = paper;
  t.sig = sig;
  for (s = 0; s < PAPER_SETTINGS; s++) {
    t.value[s] = c->time[s];
    t.time[s] = NAN;
  }
  if (note)
    t.note[PAPER_AS_PUBLISHED] = note;
  return t;
}

static int text_values(paper_ctx *ctx, paper_table *t) {
  paper_cell base, integ, base_g, integ_g, red, force, pos, at;
  int s, node = 0;
  text_cell(&base, MRC_MODEL_1DOF_BASE, 35.0, PQ_MAX_DISPLACEMENT, 0.441, 3);
  text_cell(&integ, MRC_MODEL_1DOF_INTEGRATED, 35.0, PQ_MAX_DISPLACEMENT, 0.411, 3);
  text_cell(&base_g, MRC_MODEL_1DOF_BASE, 35.0, PQ_MAX_DECELERATION, NAN, 0);
  text_cell(&integ_g, MRC_MODEL_1DOF_INTEGRATED, 35.0, PQ_MAX_DECELERATION, NAN, 0);
  text_cell(&force, MRC_MODEL_1DOF_INTEGRATED, 85.0, PQ_MRA_FORCE_MAX, 59e3, 2);
  if (paper_compute(ctx, &base) || paper_compute(ctx, &integ) || paper_compute(ctx, &base_g) ||
      paper_compute(ctx, &integ_g) || paper_compute(ctx, &force))
    return 1;
  paper_text_row(t, "Base: max crush at 35 km/h (m)", &base, 1.0, 3, PAPER_TEXT_QUOTED);
  paper_text_row(t, "Base: time of the max crush (s)", (at = time_of(&base, 0.075, 2, &note_peak_time), &at),
                 1.0, 3, PAPER_TEXT_QUOTED);
  /* Position of the base model at the printed time: how flat the peak is. */
  pos = base;
  pos.paper = 0.441;
  pos.sig = 3;
  (void)mrc_model_role_id(MRC_MODEL_1DOF_BASE, MRC_ROLE_OCCUPANT, &node);
  for (s = 0; s < PAPER_SETTINGS; s++) {
    if (paper_position_at(MRC_MODEL_1DOF_BASE, 35.0, 2.25, s, 0.075, node, &pos.value[s]) != 0)
      return 1;
    pos.time[s] = NAN;
  }
  paper_text_row(t, "Base: crush at t = 0.075 s (m)", &pos, 1.0, 3, PAPER_TEXT_CHECK);
  integ.note[PAPER_AS_PUBLISHED] = &note_0411;
  paper_text_row(t, "Integrated: max crush (m)", &integ, 1.0, 3, PAPER_TEXT_QUOTED);
  paper_text_row(t, "Integrated: time of the max crush (s)", (at = time_of(&integ, 0.073, 2, NULL), &at), 1.0,
                 3, PAPER_TEXT_QUOTED);
  t->text[t->ntext - 1].note[PAPER_AS_PUBLISHED] = &note_0411;
  /* Reductions of the integrated model against the base model at 35 km/h, in %. */
  red = integ;
  red.quantity = PQ_MAX_DISPLACEMENT;
  red.paper = 17.47;
  red.sig = 4;
  for (s = 0; s < PAPER_SETTINGS; s++) {
    red.value[s] = 100.0 * (base.value[s] - integ.value[s]) / base.value[s];
    red.time[s] = NAN;
    red.note[s] = integ.note[s] != NULL && s == PAPER_AS_PUBLISHED ? &paper_note_derived : NULL;
  }
  paper_text_row(t, "Crush reduction at 35 km/h (%)", &red, 1.0, 2, PAPER_TEXT_QUOTED);
  red.paper = 9.03;
  red.sig = 3;
  for (s = 0; s < PAPER_SETTINGS; s++) {
    red.value[s] = 100.0 * (base_g.value[s] - integ_g.value[s]) / base_g.value[s];
    red.note[s] = integ_g.note[s] != NULL ? &paper_note_derived : NULL;
  }
  paper_text_row(t, "Deceleration reduction (%)", &red, 1.0, 2, PAPER_TEXT_QUOTED);
  /* The same reductions from the paper's own Table 7 (the conclusion prints 9.04 %). */
  red.paper = 17.47;
  red.sig = 4;
  for (s = 0; s < PAPER_SETTINGS; s++) {
    red.value[s] = 100.0 * (paper_x[0][0] - paper_x[1][0]) / paper_x[0][0];
    red.note[s] = NULL;
  }
  paper_text_row(t, "Crush reduction, from Table 7 (%)", &red, 1.0, 2, PAPER_TEXT_CHECK);
  red.paper = 9.03;
  red.sig = 3;
  for (s = 0; s < PAPER_SETTINGS; s++)
    red.value[s] = 100.0 * (paper_g[0][0] - paper_g[1][0]) / paper_g[0][0];
  paper_text_row(t, "Decel. reduction, from Table 7 (%)", &red, 1.0, 2, PAPER_TEXT_CHECK);
  /* Where the peak happens: the crush at the time of the force peak, in the run it came from. */
  pos = force;
  pos.quantity = PQ_MAX_DISPLACEMENT;
  pos.paper = 0.2;
  pos.sig = 1;
  for (s = 0; s < PAPER_SETTINGS; s++) {
    const int from = force.note[s] != NULL && force.note[s]->kind == 'E' ? PAPER_CONSISTENT : s;
    if (paper_position_at(force.model, 85.0, 2.25, from, force.time[s], node, &pos.value[s]) != 0)
      return 1;
    pos.time[s] = NAN;
  }
  force.note[PAPER_AS_PUBLISHED] = &note_59kN;
  paper_text_row(t, "Integrated: MRA force peak at 85 km/h (kN)", &force, 1e-3, 1, PAPER_TEXT_QUOTED_CSV);
  paper_text_row(t, "Integrated: crush at that force peak (m)", &pos, 1.0, 1, PAPER_TEXT_QUOTED);
  return 0;
}

int main(int argc, char **argv) {
  static const double volts[1] = {2.25};
  paper_args a;
  paper_table t;
  paper_ctx *ctx;
  int rc = paper_start(argc, argv, "Table 7: 1-DoF models, maximum displacement and deceleration.", volts, 1, &a, &ctx);
  if (rc >= 0)
    return rc;
  paper_table_init(&t, 7, "1-DoF models: maximum displacement and maximum deceleration of the vehicle");
  rc = paper_crash_blocks(&t, models, 3, paper_x, paper_g, &a);
  return paper_finish(ctx, &t, &a, rc, text_values);
}
