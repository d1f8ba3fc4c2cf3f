/* paper.c -- the frame every table program's main runs in (see paper.h): arguments and run cache
 * first, then the program's own layout, then computing, printing and freeing. */
#include "paper.h"

int paper_start(int argc, char **argv, const char *about, const double *volts, size_t n_volts, paper_args *a,
                paper_ctx **ctx) {
  const int rc = paper_parse_args(argc, argv, about, paper_kmh, 4, volts, n_volts, 0, a);
  if (rc >= 0)
    return rc;
  *ctx = paper_ctx_create();
  return *ctx == NULL ? 1 : -1;
}

int paper_finish(paper_ctx *ctx, paper_table *t, const paper_args *a, int rc, paper_extra_fn extra) {
  if (rc == 0)
    rc = paper_compute_table(ctx, t);
  if (rc == 0 && extra != NULL && a->paper_conditions)
    rc = extra(ctx, t);
  if (rc == 0)
    paper_print(t, a);
  paper_table_free(t);
  paper_ctx_free(ctx);
  return rc == 0 ? 0 : 1;
}

int paper_wpm_main(int argc, char **argv, const char *about, int number, int source, const char *title,
                   const int *models, size_t nmodels, const double (*paper_w)[8], const double *paper_score) {
  static const double volts[1] = {2.25};
  paper_args a;
  paper_ctx *ctx = NULL;
  int rc = paper_start(argc, argv, about, volts, 1, &a, &ctx);
  if (rc >= 0)
    return rc;
  rc = paper_wpm_table(ctx, number, source, title, models, nmodels, paper_w, paper_score, &a);
  paper_ctx_free(ctx);
  return rc == 0 ? 0 : 1;
}
