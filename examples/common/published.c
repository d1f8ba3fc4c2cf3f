/* published.c -- the notes that mark published values resting on an error of the paper, the test
 * of reproduction at the paper's printed precision, and the causes of the deviations that remain
 * (see published.h). The causes name what differs between the consistent physics and the paper's
 * runs, so that every deviation above 0.1 % in a printed table is accounted for or flagged. */
#include "published.h"

#include <math.h>
#include <stdio.h>

static const paper_note note_zsign = {
    'E', "the paper's 1-DoF MRA runs drive the hysteretic variable by (ydot - xdot), the reverse of "
         "eq 3, so that alpha*z acts with the wrong sign"};
static const paper_note note_stroke_signal = {
    'E', "the paper's 1-DoF stroke row repeats the base model's crush (Table 7 row 1), not the MRA "
         "stroke, which does fall as the voltage rises"};
static const paper_note note_spike = {
    'E', "the published value is the t = 0 spike 2*c0a*v0/M2 of an algebraic loop started with "
         "ydot = 0, not a physical peak"};
const paper_note paper_note_derived = {'D',
                                       "computed from published values that rest on errors of the paper"};

const paper_note *paper_published_note(int table, int model, int quantity) {
  if (paper_model_has_mra(model) && paper_model_is_1dof(model))
    return table == 12 ? &note_stroke_signal : &note_zsign;
  if (model == MRC_MODEL_2DOF_EXTENDED_M2 && quantity == PQ_MAX_DECELERATION && table == 9)
    return &note_spike;
  return NULL;
}

int paper_reproduced(const paper_cell *c, int setting) {
  const int sig = c->sig > 0 ? c->sig : 4;
  double unit;
  if (!isfinite(c->paper) || c->paper == 0.0)
    return 0;
  unit = pow(10.0, floor(log10(fabs(c->paper))) - (sig - 1));
  /* A hair of slack for the binary representation of the published decimal. */
  return fabs(c->value[setting] - c->paper) <= 0.5 * unit * (1.0 + 1e-9);
}

double paper_deviation(const paper_cell *c, int setting) {
  if (!isfinite(c->paper) || c->paper == 0.0)
    return NAN;
  return (c->value[setting] - c->paper) / c->paper;
}

int paper_peak_after_horizon(const paper_cell *c, int setting) {
  return isfinite(c->time[setting]) && c->time[setting] > paper_published_horizon(c->model);
}

/* A weighted product cell deviates by what its crash-table inputs carry. */
static const char *wpm_cause(const paper_cell *c, int s) {
  const paper_note *note = c->note[PAPER_AS_PUBLISHED];
  if (note != NULL)
    return note->text;
  return s == PAPER_CONSISTENT ? "follows from the consistent values of the crash table it is computed from"
                               : "not explained";
}

const char *paper_deviation_cause(const paper_cell *c, int s, char *buf, size_t n) {
  const paper_note *note = c->note[PAPER_AS_PUBLISHED];
  /* Whether the value shown comes from a consistent run. */
  const int from_consistent = s == PAPER_CONSISTENT || (note != NULL && note->kind == 'E');
  size_t used = 0;
  buf[0] = '\0';
  if (paper_reproduced(c, s))
    return "within the precision the paper prints";
  if (paper_table_is_wpm(c->table))
    return wpm_cause(c, s);
  if (c->quantity == PQ_MRA_ENERGY && from_consistent)
    used += (size_t)snprintf(buf + used, n - used,
                             "eq 17 (the running integral of F d(stroke)) instead of the paper's max of F*x");
  if (note != NULL && used < n)
    used += (size_t)snprintf(buf + used, n - used, "%s%s", used ? "; " : "", note->text);
  if (from_consistent && !paper_model_is_1dof(c->model) && paper_model_has_mra(c->model) &&
      (note == NULL || note->kind != 'N') && used < n)
    used += (size_t)snprintf(buf + used, n - used, "%sx0 = 0.143 m kept (the paper's 2-DoF runs drop it)",
                             used ? "; " : "");
  if (paper_peak_after_horizon(c, s) && used < n)
    used += (size_t)snprintf(buf + used, n - used, "%sthe peak comes after the paper's %g s horizon",
                             used ? "; " : "", paper_published_horizon(c->model));
  if (used == 0)
    return "not explained";
  return buf;
}
