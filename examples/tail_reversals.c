/* tail_reversals.c -- how often an MRA's relative rate changes sign along a crash, per tenth of a
 * second: one of the paper's models to 1.0 s with one method and tolerance, sampled every 10 us,
 * the sign of the relative stroke's increment w(t_i) - w(t_i-1) (w = d - y, the stroke of the
 * device's hysteretic part) counted where it turns. A reference run (RK45_HYST at rtol 1e-10)
 * gives the true count; an explicit run at a loose tolerance shows the integration's noise where
 * the true rate is about 0 (the near-rest tail, the extended models' largest crush; see
 * docs/performance.md, "Numerical reversals at loose tolerances"). A sign change there is an event
 * of the hysteresis formulation only where the integration resolves it (docs/numerics.md,
 * "Hysteresis formulation").
 *
 *   tail_reversals [--model ID] [--speed KMH] [--rtol R] [--method rk45|rk45_hyst|rodas|auto] [--check]
 *
 * --check exits with status 1 unless the run's count equals the reference's in every window (a
 * test runs the plain formulation, which integrates z, against the closed-form reference).
 * --model takes an mrc_model id of a model with an MRA element (1, the 1-DoF integrated model, by
 * default; 2 is the 1-DoF extended one). Defaults: 35 km/h, rtol 1e-4 (atol 1e-3 rtol, as the
 * benchmarks), rk45_hyst; the plain-formulation methods (rk45, rodas) run in their own
 * formulation, the others in the hysteresis one. */
#include <mrcrash.h>

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { WINDOWS = 10 };

typedef struct count {
  int changes[WINDOWS];
  int64_t steps, rejected, rhs;
} count;

static void usage(FILE *out, const char *prog) {
  fprintf(out, "usage: %s [--model ID] [--speed KMH] [--rtol R] [--method rk45|rk45_hyst|rodas|auto] [--check]\n",
          prog);
}

/* Sign changes of w's increments between consecutive samples, by tenth of a second. */
static int count_changes(const mrc_result *r, int mra, count *c) {
  size_t n, i;
  double *t, *d, *y, prev = 0.0;
  int rc = mrc_result_sample_count(r, &n);
  if (rc != MRC_OK) return rc;
  t = (double *)malloc(3 * n * sizeof(double));
  if (t == NULL) return MRC_ERR_NOMEM;
  d = t + n;
  y = d + n;
  rc = mrc_result_series(r, MRC_SERIES_TIME, 0, t, n);
  if (rc == MRC_OK) rc = mrc_result_series(r, MRC_SERIES_ELEM_D, mra, d, n);
  if (rc == MRC_OK) rc = mrc_result_series(r, MRC_SERIES_MRA_Y, mra, y, n);
  for (i = 1; rc == MRC_OK && i < n; i++) {
    const double dw = (d[i] - y[i]) - (d[i - 1] - y[i - 1]);
    int w = (int)(t[i] * WINDOWS);
    if (w >= WINDOWS) w = WINDOWS - 1;
    if (prev != 0.0 && dw * prev < 0.0) c->changes[w]++;
    if (dw != 0.0) prev = dw;
  }
  free(t);
  return rc;
}

/* One run of the model at speed kmh with the method and tolerance given. */
static int run(int model, double kmh, int method, int formulation, double rtol, count *c) {
  mrc_model_options mo;
  mrc_sim_options so;
  mrc_net *net = NULL;
  mrc_result *r = NULL;
  int rc, mra = -1;
  memset(c, 0, sizeof *c);
  mrc_model_options_init(&mo, sizeof mo);
  mo.speed = kmh / 3.6;
  rc = mrc_model_build(model, &mo, NULL, &net);
  if (rc == MRC_OK) rc = mrc_model_role_id(model, MRC_ROLE_MRA, &mra);
  if (rc != MRC_OK) {
    fprintf(stderr, "could not build model %d with an MRA (status %d)\n", model, rc);
    mrc_net_free(net);
    return rc;
  }
  mrc_sim_options_init(&so, sizeof so);
  so.ode.method = method;
  so.formulation = formulation;
  so.ode.rtol = rtol;
  so.ode.atol = 1e-3 * rtol;
  so.t_end = 1.0;
  so.sample_dt = 1e-5;
  rc = mrc_sim_run(net, &so, &r);
  if (rc != MRC_OK) {
    fprintf(stderr, "run failed: %s\n", mrc_net_errmsg(net));
    mrc_net_free(net);
    return rc;
  }
  rc = count_changes(r, mra, c);
  if (rc != MRC_OK) fprintf(stderr, "could not read the run's series (status %d)\n", rc);
  mrc_result_stat(r, MRC_STAT_ACCEPTED, &c->steps);
  mrc_result_stat(r, MRC_STAT_REJECTED, &c->rejected);
  mrc_result_stat(r, MRC_STAT_RHS_CALLS, &c->rhs);
  mrc_result_free(r);
  mrc_net_free(net);
  return rc;
}

static void print_row(const char *label, const count *c) {
  int w;
  printf("%-26s", label);
  for (w = 0; w < WINDOWS; w++) printf(" %4d", c->changes[w]);
  printf("   %6lld %5lld %7lld\n", (long long)c->steps, (long long)c->rejected, (long long)c->rhs);
}

int main(int argc, char **argv) {
  double kmh = 35.0, rtol = 1e-4;
  int method = MRC_METHOD_RK45_HYST, formulation = MRC_FORMULATION_HYSTERESIS, i, w, check = 0, same = 1;
  int model = MRC_MODEL_1DOF_INTEGRATED;
  const char *name = "rk45_hyst";
  char label[64];
  count ref, c;
  for (i = 1; i < argc; i++) {
    if (i + 1 < argc && strcmp(argv[i], "--speed") == 0) {
      kmh = atof(argv[++i]);
    } else if (i + 1 < argc && strcmp(argv[i], "--rtol") == 0) {
      rtol = atof(argv[++i]);
    } else if (i + 1 < argc && strcmp(argv[i], "--model") == 0) {
      model = atoi(argv[++i]);
    } else if (strcmp(argv[i], "--check") == 0) {
      check = 1;
    } else if (i + 1 < argc && strcmp(argv[i], "--method") == 0) {
      name = argv[++i];
      if (strcmp(name, "rk45") == 0) {
        method = MRC_METHOD_RK45;
        formulation = MRC_FORMULATION_PLAIN;
      } else if (strcmp(name, "rk45_hyst") == 0) {
        method = MRC_METHOD_RK45_HYST;
      } else if (strcmp(name, "rodas") == 0) {
        method = MRC_METHOD_RODAS;
        formulation = MRC_FORMULATION_PLAIN;
      } else if (strcmp(name, "auto") == 0) {
        method = MRC_METHOD_AUTO;
      } else {
        usage(stderr, argv[0]);
        return 2;
      }
    } else {
      usage(argv[i][0] == '-' && argv[i][1] == 'h' ? stdout : stderr, argv[0]);
      return argv[i][0] == '-' && argv[i][1] == 'h' ? 0 : 2;
    }
  }
  if (!(kmh > 0.0 && rtol > 0.0 && rtol < 1.0)) {
    fprintf(stderr, "--speed must be > 0 and --rtol in (0, 1)\n");
    return 2;
  }
  if (run(model, kmh, MRC_METHOD_RK45_HYST, MRC_FORMULATION_HYSTERESIS, 1e-10, &ref) != MRC_OK) return 1;
  if (run(model, kmh, method, formulation, rtol, &c) != MRC_OK) return 1;
  printf("%s at %g km/h to 1.0 s: sign changes of the MRA's relative rate (samples every 10 us)\n",
         mrc_model_name(model), kmh);
  printf("%-26s", "run \\ window from t (s)");
  for (w = 0; w < WINDOWS; w++) printf(" %4.1f", (double)w / WINDOWS);
  printf("   %6s %5s %7s\n", "steps", "rej", "rhs");
  print_row("reference rk45_hyst 1e-10", &ref);
  snprintf(label, sizeof label, "%s %g", name, rtol);
  print_row(label, &c);
  for (w = 0; w < WINDOWS; w++) same &= c.changes[w] == ref.changes[w];
  if (check && !same) {
    printf("the run's sign changes differ from the reference's\n");
    return 1;
  }
  return 0;
}
