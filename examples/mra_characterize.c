/* mra_characterize.c -- the paper's characterisation of the MRA (Section 2, Fig. 4): the device
 * with Table 2 parameters is driven by the stroke x(t) = 0.015 sin(2 pi 2.5 t) m at 0, 0.75, 1.5
 * and 2.25 V, through mrc_mra_advance at a host step of 1e-4 s with the exact stroke and rate at
 * each step's end. For each voltage it reports the peak positive and negative force and the
 * energy dissipated per cycle, read from the 3rd cycle, and shows that the response has settled
 * by comparing with the 4th. The filtered voltage starts at the commanded one (device reset).
 *
 *   mra_characterize                 table for reading
 *   mra_characterize --csv           long-format CSV (table fig4, model mra)
 *   mra_characterize --series DIR    also writes DIR/fig4_<V>V.csv: t, x, xdot, F over the settled
 *                                    cycle, the data of Fig. 4a-c (F vs t, vs x, vs xdot) */
#include "mrcrash.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define AMPLITUDE 0.015 /* m */
#define FREQUENCY 2.5   /* Hz */
#define HOST_STEP 1e-4  /* s */
#define CYCLES 4        /* cycle 3 is reported, cycle 4 shows it is settled */
#define REPORTED 2      /* zero-based index of the reported cycle */
#define N_VOLTS 4

static const double pi = 3.14159265358979323846;

typedef struct cycle_stats {
  double f_max, f_min, energy;
} cycle_stats;

static void usage(FILE *to, const char *argv0) {
  fprintf(to,
          "usage: %s [--csv] [--series DIR]\n"
          "  Characterises the MRA (paper Fig. 4): 1.5 cm at 2.5 Hz, 0/0.75/1.5/2.25 V.\n"
          "  --csv         print long-format CSV instead of the table\n"
          "  --series DIR  write DIR/fig4_<V>V.csv (t, x, xdot, F) over the settled cycle\n",
          argv0);
}

static void stroke(double t, double *x, double *xdot) {
  const double w = 2.0 * pi * FREQUENCY;
  *x = AMPLITUDE * sin(w * t);
  *xdot = AMPLITUDE * w * cos(w * t);
}

/* Runs CYCLES cycles at one voltage; fills stats per cycle and, if `series` is not NULL, writes the
 * reported cycle's samples. Returns 0, or a status (message on stderr). */
static int characterize(double volts, cycle_stats *stats, FILE *series, int64_t *steps) {
  const long per_cycle = lround(1.0 / FREQUENCY / HOST_STEP);
  mrc_mra *m = NULL;
  double x, xdot, e_start = 0.0;
  int rc, cycle;
  if ((rc = mrc_mra_create(&m, NULL)) != MRC_OK) return rc;
  if ((rc = mrc_mra_set_voltage(m, volts)) != MRC_OK || (rc = mrc_mra_reset(m)) != MRC_OK) goto done;
  stroke(0.0, &x, &xdot);
  if ((rc = mrc_mra_set_stroke(m, x, xdot)) != MRC_OK) goto done;
  for (cycle = 0; cycle < CYCLES; ++cycle) {
    cycle_stats *s = &stats[cycle];
    long i;
    double e;
    s->f_max = -INFINITY;
    s->f_min = INFINITY;
    for (i = 1; i <= per_cycle; ++i) {
      const double t = HOST_STEP * (double)(cycle * per_cycle + i);
      double f;
      stroke(t, &x, &xdot);
      if ((rc = mrc_mra_advance(m, HOST_STEP, x, xdot, &f)) != MRC_OK) goto done;
      if (f > s->f_max) s->f_max = f;
      if (f < s->f_min) s->f_min = f;
      /* the reported cycle, closed by its starting point (the end of the cycle before) */
      if (series != NULL && (cycle == REPORTED || (cycle == REPORTED - 1 && i == per_cycle)))
        fprintf(series, "%.6f,%.9e,%.9e,%.9e\n", t, x, xdot, f);
    }
    if ((rc = mrc_mra_energy(m, &e)) != MRC_OK) goto done;
    s->energy = e - e_start;
    e_start = e;
  }
  rc = mrc_mra_stat(m, MRC_STAT_STEPS, steps);
done:
  if (rc != MRC_OK) fprintf(stderr, "mra_characterize: %s\n", mrc_mra_errmsg(m));
  mrc_mra_free(m);
  return rc;
}

int main(int argc, char **argv) {
  static const double volts[N_VOLTS] = {0.0, 0.75, 1.5, 2.25};
  cycle_stats stats[N_VOLTS][CYCLES];
  int64_t steps[N_VOLTS];
  const char *series_dir = NULL;
  int csv = 0, i, k;
  for (i = 1; i < argc; ++i) {
    if (strcmp(argv[i], "--csv") == 0) {
      csv = 1;
    } else if (strcmp(argv[i], "--series") == 0) {
      if (i + 1 >= argc) {
        fprintf(stderr, "mra_characterize: --series needs a directory\n");
        usage(stderr, argv[0]);
        return 2;
      }
      series_dir = argv[++i];
    } else if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
      usage(stdout, argv[0]);
      return 0;
    } else {
      fprintf(stderr, "mra_characterize: unexpected argument '%s'\n", argv[i]);
      usage(stderr, argv[0]);
      return 2;
    }
  }

  for (k = 0; k < N_VOLTS; ++k) {
    FILE *series = NULL;
    int rc;
    if (series_dir != NULL) {
      char path[4096];
      int n = snprintf(path, sizeof path, "%s/fig4_%gV.csv", series_dir, volts[k]);
      if (n < 0 || (size_t)n >= sizeof path || (series = fopen(path, "w")) == NULL) {
        fprintf(stderr, "mra_characterize: cannot write %s/fig4_%gV.csv\n", series_dir, volts[k]);
        return 1;
      }
      fprintf(series, "t,x,xdot,F\n");
    }
    rc = characterize(volts[k], stats[k], series, &steps[k]);
    if (series != NULL && fclose(series) != 0) {
      fprintf(stderr, "mra_characterize: error writing the series for %g V\n", volts[k]);
      return 1;
    }
    if (rc != MRC_OK) return 1;
  }

  if (csv) {
    printf("table,model,velocity_kmh,voltage_V,quantity,unit,computed,paper\n");
    for (k = 0; k < N_VOLTS; ++k) {
      const cycle_stats *s = &stats[k][REPORTED];
      printf("fig4,mra,,%g,force_max,N,%.10g,\n", volts[k], s->f_max);
      printf("fig4,mra,,%g,force_min,N,%.10g,\n", volts[k], s->f_min);
      printf("fig4,mra,,%g,energy_per_cycle,J,%.10g,\n", volts[k], s->energy);
    }
    return 0;
  }

  printf("MRA characterisation (paper Fig. 4): x = %.3g sin(2 pi %.3g t) m, Table 2 parameters,\n"
         "host step %.0e s through mrc_mra_advance; values of cycle %d, and the change to cycle %d.\n\n",
         AMPLITUDE, FREQUENCY, HOST_STEP, REPORTED + 1, REPORTED + 2);
  printf("%9s %12s %12s %16s %14s %14s\n", "voltage V", "F max N", "F min N", "E per cycle J", "change of E",
         "internal steps");
  for (k = 0; k < N_VOLTS; ++k) {
    const cycle_stats *s = &stats[k][REPORTED], *next = &stats[k][REPORTED + 1];
    printf("%9.2f %12.2f %12.2f %16.4f %14.1e %14lld\n", volts[k], s->f_max, s->f_min, s->energy,
           (next->energy - s->energy) / s->energy, (long long)steps[k]);
  }
  {
    double k1, x0;
    mrc_mra_param_default(MRC_MRA_K1, &k1);
    mrc_mra_param_default(MRC_MRA_X0, &x0);
    printf("\nSpencer's damper peaks near 1.5 kN at the top voltage; here %.2f kN. The accumulator preload\n"
           "k1*(x - x0) = %.1f N at x = 0 shifts every loop down, so |F min| exceeds F max.\n",
           fmax(stats[N_VOLTS - 1][REPORTED].f_max, -stats[N_VOLTS - 1][REPORTED].f_min) / 1000.0, -k1 * x0);
  }
  return 0;
}
