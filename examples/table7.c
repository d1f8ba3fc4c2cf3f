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

/* A cell holding the crush of c's model at time[s] of the run of setting from[s], instead of a peak. */
static int position_cell(const paper_cell *c, double paper, int sig, const double time[PAPER_SETTINGS],
                         const int from[PAPER_SETTINGS], int node, paper_cell *pos) {
  int s;
  *pos = *c;
  pos->quantity = PQ_MAX_DISPLACEMENT;
  pos->paper = paper;
  pos->sig = sig;
  for (s = 0; s < PAPER_SETTINGS; s++) {
    if (paper_position_at(c->model, c->kmh, c->volts, from[s], time[s], node, &pos->value[s]) != 0)
      return 1;
    pos->time[s] = NAN;
  }
  return 0;
}

/* The crush and its time for the base and integrated models at 35 km/h, and how flat the base
 * model's peak is at the printed time. */
static int crush_rows(paper_table *t, const paper_cell *base, paper_cell *integ, int node) {
  static const double printed_time[PAPER_SETTINGS] = {0.075, 0.075};
  static const int own_run[PAPER_SETTINGS] = {PAPER_CONSISTENT, PAPER_AS_PUBLISHED};
  paper_cell at;
  paper_text_row(t, "Base: max crush at 35 km/h (m)", base, 1.0, 3, PAPER_TEXT_QUOTED);
  at = time_of(base, 0.075, 2, &note_peak_time);
  paper_text_row(t, "Base: time of the max crush (s)", &at, 1.0, 3, PAPER_TEXT_QUOTED);
  if (position_cell(base, 0.441, 3, printed_time, own_run, node, &at) != 0)
    return 1;
  paper_text_row(t, "Base: crush at t = 0.075 s (m)", &at, 1.0, 3, PAPER_TEXT_CHECK);
  integ->note[PAPER_AS_PUBLISHED] = &note_0411;
  paper_text_row(t, "Integrated: max crush (m)", integ, 1.0, 3, PAPER_TEXT_QUOTED);
  at = time_of(integ, 0.073, 2, NULL);
  paper_text_row(t, "Integrated: time of the max crush (s)", &at, 1.0, 3, PAPER_TEXT_QUOTED);
  return 0;
}

/* A text row of the reduction (%) from from[s] to to[s] in each setting, shaped like the
 * integrated model's cell; marked D in a setting where `marked` (if given) has a note. */
static void reduction_row(paper_table *t, const char *label, const paper_cell *integ, double paper, int sig,
                          const double from[PAPER_SETTINGS], const double to[PAPER_SETTINGS],
                          const paper_cell *marked, int kind) {
  paper_cell red = *integ;
  int s;
  red.quantity = PQ_MAX_DISPLACEMENT;
  red.paper = paper;
  red.sig = sig;
  for (s = 0; s < PAPER_SETTINGS; s++) {
    red.value[s] = 100.0 * (from[s] - to[s]) / from[s];
    red.time[s] = NAN;
    red.note[s] = marked != NULL && marked->note[s] != NULL ? &paper_note_derived : NULL;
  }
  paper_text_row(t, label, &red, 1.0, 2, kind);
}

/* The reductions of the integrated model against the base model at 35 km/h, computed and from the
 * paper's own Table 7 (the conclusion prints 9.04 %). */
static void reduction_rows(paper_table *t, const paper_cell *base, const paper_cell *integ,
                           const paper_cell *base_g, const paper_cell *integ_g) {
  const double x_base[PAPER_SETTINGS] = {paper_x[0][0], paper_x[0][0]};
  const double x_integ[PAPER_SETTINGS] = {paper_x[1][0], paper_x[1][0]};
  const double g_base[PAPER_SETTINGS] = {paper_g[0][0], paper_g[0][0]};
  const double g_integ[PAPER_SETTINGS] = {paper_g[1][0], paper_g[1][0]};
  reduction_row(t, "Crush reduction at 35 km/h (%)", integ, 17.47, 4, base->value, integ->value, integ,
                PAPER_TEXT_QUOTED);
  reduction_row(t, "Deceleration reduction (%)", integ, 9.03, 3, base_g->value, integ_g->value, integ_g,
                PAPER_TEXT_QUOTED);
  reduction_row(t, "Crush reduction, from Table 7 (%)", integ, 17.47, 4, x_base, x_integ, NULL,
                PAPER_TEXT_CHECK);
  reduction_row(t, "Decel. reduction, from Table 7 (%)", integ, 9.03, 3, g_base, g_integ, NULL,
                PAPER_TEXT_CHECK);
}

/* The integrated model's MRA force peak at 85 km/h and where it happens: the crush at the time of
 * the peak, in the run it came from. */
static int force_rows(paper_table *t, paper_cell *force, int node) {
  paper_cell pos;
  int from[PAPER_SETTINGS], s;
  for (s = 0; s < PAPER_SETTINGS; s++)
    from[s] = force->note[s] != NULL && force->note[s]->kind == 'E' ? PAPER_CONSISTENT : s;
  if (position_cell(force, 0.2, 1, force->time, from, node, &pos) != 0)
    return 1;
  force->note[PAPER_AS_PUBLISHED] = &note_59kN;
  paper_text_row(t, "Integrated: MRA force peak at 85 km/h (kN)", force, 1e-3, 1, PAPER_TEXT_QUOTED_CSV);
  paper_text_row(t, "Integrated: crush at that force peak (m)", &pos, 1.0, 1, PAPER_TEXT_QUOTED);
  return 0;
}

static int text_values(paper_ctx *ctx, paper_table *t) {
  paper_cell base, integ, base_g, integ_g, force;
  int node = 0;
  text_cell(&base, MRC_MODEL_1DOF_BASE, 35.0, PQ_MAX_DISPLACEMENT, 0.441, 3);
  text_cell(&integ, MRC_MODEL_1DOF_INTEGRATED, 35.0, PQ_MAX_DISPLACEMENT, 0.411, 3);
  text_cell(&base_g, MRC_MODEL_1DOF_BASE, 35.0, PQ_MAX_DECELERATION, NAN, 0);
  text_cell(&integ_g, MRC_MODEL_1DOF_INTEGRATED, 35.0, PQ_MAX_DECELERATION, NAN, 0);
  text_cell(&force, MRC_MODEL_1DOF_INTEGRATED, 85.0, PQ_MRA_FORCE_MAX, 59e3, 2);
  if (paper_compute(ctx, &base) || paper_compute(ctx, &integ) || paper_compute(ctx, &base_g) ||
      paper_compute(ctx, &integ_g) || paper_compute(ctx, &force))
    return 1;
  (void)mrc_model_role_id(MRC_MODEL_1DOF_BASE, MRC_ROLE_OCCUPANT, &node);
  if (crush_rows(t, &base, &integ, node) != 0)
    return 1;
  reduction_rows(t, &base, &integ, &base_g, &integ_g);
  return force_rows(t, &force, node);
}

int main(int argc, char **argv) {
  static const double volts[1] = {2.25};
  paper_args a;
  paper_table t;
  paper_ctx *ctx;
  int rc = paper_start(argc, argv, "Table 7: 1-DoF models, maximum displacement and deceleration.",
                       volts, 1, &a, &ctx);
  if (rc >= 0)
    return rc;
  paper_table_init(&t, 7, "1-DoF models: maximum displacement and maximum deceleration of the vehicle");
  rc = paper_crash_blocks(&t, models, 3, paper_x, paper_g, &a);
  return paper_finish(ctx, &t, &a, rc, text_values);
}
