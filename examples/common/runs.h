/* runs.h -- the crash runs behind every computed value: one run of a model in a setting (with its
 * network and result, for programs that read series or states), and a cache that makes each
 * distinct run once per program and answers with the quantities the tables compare, each the
 * library's exact extremum on the integrator's dense output with the time it happens. */
#ifndef MRC_PAPER_RUNS_H
#define MRC_PAPER_RUNS_H

#include "mrcrash.h"
#include "settings.h"

/* Runs a setting's crash (to t_end_override when > 0, else to the setting's horizon) and returns a
 * new result with its network (peaks only unless sample_dt > 0). Prints the failure and returns
 * non-zero on error, with *net and *res NULL. */
int paper_run_result(int model, double kmh, double volts, int setting, double t_end_override,
                     double sample_dt, mrc_net **net, mrc_result **res);

/* Position (m) of a node at time t of a setting's run (the final state of a run ending at t).
 * Non-zero on error. */
int paper_position_at(int model, double kmh, double volts, int setting, double t, int node, double *x);

/* A cache of crash runs and their peaks, keyed by model, speed, voltage and setting. */
typedef struct paper_ctx paper_ctx;
paper_ctx *paper_ctx_create(void);
void paper_ctx_free(paper_ctx *ctx);

/* The value of a quantity (PQ_MAX_DISPLACEMENT ... PQ_MRA_FORCE_MAX, in the units of settings.h)
 * in a setting's run of a model, per MRA device where the quantity belongs to the MRA element, and
 * the time of its peak (s). The MRA energy is eq 17's in the consistent setting and the paper's max
 * of F*x in the as_published one. Non-zero on error (printed) or for another quantity. */
int paper_run_value(paper_ctx *ctx, int model, double kmh, double volts, int setting, int quantity,
                    double *value, double *time);

#endif /* MRC_PAPER_RUNS_H */
