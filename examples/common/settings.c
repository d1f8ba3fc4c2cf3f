/* settings.c -- names and definitions of the two settings, the quantities and the models (see
 * settings.h). Here the as_published setting differs from the consistent one only in the options
 * of a run (accumulator offset, horizon); its metric (runs.c: the MRA energy as F*x) and the
 * values that rest on an error of the paper (published.c) are decided per value. */
#include "settings.h"

static const char *const quantity_names[PQ_COUNT] = {
    "max_displacement", "max_deceleration", "front_max_displacement", "mra_energy", "mra_stroke",
    "mra_force_max",    "wpm_score"};
static const char *const quantity_units[PQ_COUNT] = {"m", "g", "m", "kJ", "m", "N", "1"};

const char *paper_quantity_name(int q) { return (q >= 0 && q < PQ_COUNT) ? quantity_names[q] : "?"; }
const char *paper_quantity_unit(int q) { return (q >= 0 && q < PQ_COUNT) ? quantity_units[q] : "?"; }

const char *paper_setting_name(int setting) {
  return setting == PAPER_CONSISTENT ? "consistent" : "as_published";
}

const char *paper_setting_about(int setting) {
  if (setting == PAPER_CONSISTENT)
    return "u(0) = 0, x0 = 0.143 m, two MRAs, eq 3 as printed, maxima over 1.0 s;\n"
           "    MRA energy = max of the running integral of F d(stroke) (eq 17), per device";
  return "u(0) = 0; 1-DoF: x0 = 0.143 m, maxima over 0.25 s; 2-DoF: x0 dropped, maxima over 0.2 s;\n"
         "    MRA energy = max of F*x (x: the position of the mass the MRA drives), per device";
}

static const char *const model_labels[MRC_MODEL_COUNT] = {"Base model",    "Integrated",    "Extended",
                                                          "Base model",    "Integrated M1", "Extended M1",
                                                          "Integrated M2", "Extended M2"};

const char *paper_model_label(int model) {
  return (model >= 0 && model < MRC_MODEL_COUNT) ? model_labels[model] : "?";
}

int paper_model_is_1dof(int model) { return model <= MRC_MODEL_1DOF_EXTENDED; }

int paper_model_has_mra(int model) { return model != MRC_MODEL_1DOF_BASE && model != MRC_MODEL_2DOF_BASE; }

int paper_table_is_wpm(int table) { return table == 8 || table == 10; }

double paper_published_horizon(int model) { return paper_model_is_1dof(model) ? 0.25 : 0.2; }

void paper_setting_options(int setting, int model, double kmh, double volts, mrc_model_options *o,
                           double *t_end) {
  (void)mrc_model_options_init(o, sizeof *o);
  o->speed = kmh / 3.6;
  o->voltage = volts;
  o->u0 = 0.0; /* both settings: the voltage is switched on at impact */
  *t_end = 1.0;
  if (setting == PAPER_AS_PUBLISHED) {
    *t_end = paper_published_horizon(model);
    if (!paper_model_is_1dof(model))
      o->x0 = 0.0; /* eqs 12-15 print the accumulator spring without x0 */
  }
}
