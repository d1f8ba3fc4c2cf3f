/* settings.h -- the vocabulary every part of the table and figure programs shares: the two
 * settings a published value is computed in (`consistent`: the library's physics with the paper's
 * stated parameters; `as_published`: the choices behind the published numbers where they are
 * physical options -- initial filter state, accumulator offset, horizon, the paper's metric
 * definitions), the model options and horizon of a run in each, the quantities compared, and the
 * facts about the paper's eight models that the rules and the printing depend on. */
#ifndef MRC_PAPER_SETTINGS_H
#define MRC_PAPER_SETTINGS_H

#include "mrcrash.h"

#define PAPER_G 9.81 /* m/s^2: the value that reproduces the paper's decelerations */

enum paper_setting { PAPER_CONSISTENT = 0, PAPER_AS_PUBLISHED = 1, PAPER_SETTINGS = 2 };

/* The quantities of the CSV output (names and units in paper_quantity_name/unit). */
enum paper_quantity {
  PQ_MAX_DISPLACEMENT = 0,       /* occupant (M or M2) max crush, m */
  PQ_MAX_DECELERATION = 1,       /* occupant max |a|, g */
  PQ_FRONT_MAX_DISPLACEMENT = 2, /* front mass (M or M1) max crush, m */
  PQ_MRA_ENERGY = 3,             /* energy absorbed by one MRA, kJ */
  PQ_MRA_STROKE = 4,             /* max |stroke| of one MRA, m */
  PQ_MRA_FORCE_MAX = 5,          /* max |force| of one MRA, N */
  PQ_WPM_SCORE = 6,              /* weighted product method cell or score, dimensionless */
  PQ_COUNT = 7
};

const char *paper_quantity_name(int q);
const char *paper_quantity_unit(int q);
const char *paper_setting_name(int setting);
/* One line saying what a setting is, for the printed tables. */
const char *paper_setting_about(int setting);
/* Short model label for printed tables ("Base model", "Integrated M1", ...). */
const char *paper_model_label(int model);

/* Model options and end time of a run of `model` at `kmh` and `volts` in a setting. */
void paper_setting_options(int setting, int model, double kmh, double volts, mrc_model_options *o,
                           double *t_end);
/* The horizon (s) of the paper's runs behind its tables: 0.25 s for 1-DoF models, 0.2 s for 2-DoF. */
double paper_published_horizon(int model);
/* 1 for the three 1-DoF models, else 0. */
int paper_model_is_1dof(int model);
/* 1 for the models with MRA devices (all but the two base models), else 0. */
int paper_model_has_mra(int model);
/* 1 for the weighted product tables (8 and 10), whose cells are dimensionless, else 0. */
int paper_table_is_wpm(int table);

#endif /* MRC_PAPER_SETTINGS_H */
