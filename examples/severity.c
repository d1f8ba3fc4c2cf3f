/* severity.c -- crash severity metrics (ASI, THIV, PHD, OLC, HIC15, HIC36, delta-v, peak
 * deceleration) of a measured pulse, the SAE J211-1 filter of one, and a table the paper does not
 * have: the metrics of the occupant cabin (M2, or M for the 1-DoF models) of all eight models at
 * 35/45/65/85 km/h with the MRA at 0 and 2.25 V.
 *   severity --pulse FILE --speed KMH [--cfc CLASS] [--csv]
 *   severity --filter --cfc CLASS --pulse FILE        (the filtered pulse as CSV on stdout)
 *   severity [--csv]                                   (the table)
 * FILE is CSV with a header naming the columns time_s and accel_ms2. The table's pulses are the
 * occupant's, taken from the run itself (mrc_pulse_run: the exact states joined by quintic
 * Hermites, plus 10 kHz samples for HIC's window ends) from the start of the crash until the
 * barrier lets go (the total force of the elements on the barrier, which can only push, falls
 * below zero at a 10 kHz sample), when the linear structure would otherwise pull the vehicle
 * back. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mrcrash.h"

#define TABLE_SAMPLE_DT 1e-4 /* s: 10 kHz, the rate of crash-test accelerometer channels */
#define TABLE_T_END 1.0      /* s: long enough for every model and speed to leave the barrier */

/* ---- the metrics -------------------------------------------------------------------------- */

enum metric { M_ASI, M_THIV, M_PHD, M_OLC, M_HIC15, M_HIC36, M_DELTA_V, M_MAX_DECEL, M_COUNT };
static const char *const metric_name[M_COUNT] = {"asi", "thiv", "phd", "olc", "hic15", "hic36", "delta_v", "max_decel"};
static const char *const metric_unit[M_COUNT] = {"1", "km/h", "g", "g", "1", "1", "m/s", "g"};

typedef struct metric_value {
  int rc;      /* MRC_OK, or why there is no value */
  double value;
  double time; /* s: the instant of the value, or the window's start (ASI, PHD, HIC) */
  char why[256];
} metric_value;

static void compute_metrics(mrc_pulse *p, metric_value *m) {
  int k;
  double t2;
  for (k = 0; k < M_COUNT; k++) {
    metric_value *v = &m[k];
    switch (k) {
    case M_ASI: v->rc = mrc_pulse_asi(p, &v->value, &v->time); break;
    case M_THIV: v->rc = mrc_pulse_thiv(p, &v->value, &v->time); break;
    case M_PHD: v->rc = mrc_pulse_phd(p, &v->value, &v->time); break;
    case M_OLC: v->rc = mrc_pulse_olc(p, &v->value, &t2, &v->time); v->time = t2; break;
    case M_HIC15: v->rc = mrc_pulse_hic(p, 0.015, &v->value, &v->time, &t2); break;
    case M_HIC36: v->rc = mrc_pulse_hic(p, 0.036, &v->value, &v->time, &t2); break;
    case M_DELTA_V: v->rc = mrc_pulse_delta_v(p, &v->value, &v->time); break;
    default: v->rc = mrc_pulse_max_decel(p, &v->value, &v->time); break;
    }
    snprintf(v->why, sizeof v->why, "%s", v->rc == MRC_OK ? "" : mrc_pulse_errmsg(p));
  }
}

/* ---- reading a pulse ---------------------------------------------------------------------- */

typedef struct series {
  double *t, *a;
  size_t n, cap;
} series;

static int series_push(series *s, double t, double a) {
  if (s->n == s->cap) {
    const size_t cap = s->cap ? 2 * s->cap : 1024;
    double *nt = (double *)realloc(s->t, cap * sizeof(double)), *na;
    if (nt == NULL) return 1;
    s->t = nt;
    na = (double *)realloc(s->a, cap * sizeof(double));
    if (na == NULL) return 1;
    s->a = na;
    s->cap = cap;
  }
  s->t[s->n] = t;
  s->a[s->n++] = a;
  return 0;
}

/* Splits a CSV line in place at commas (trailing newline and spaces removed); returns the count. */
static int split_fields(char *line, char **field, int max) {
  int n = 0;
  char *p = line, *end = line + strlen(line);
  while (end > line && (end[-1] == '\n' || end[-1] == '\r' || end[-1] == ' ')) *--end = '\0';
  if (*line == '\0') return 0;
  for (;;) {
    char *c = strchr(p, ',');
    while (*p == ' ') p++;
    if (n < max) field[n] = p;
    n++;
    if (c == NULL) break;
    *c = '\0';
    p = c + 1;
  }
  return n;
}

static int parse_number(const char *text, double *x) {
  char *end;
  errno = 0;
  *x = strtod(text, &end);
  while (*end == ' ') end++;
  return end != text && *end == '\0' && errno == 0 && isfinite(*x);
}

/* Reads FILE into s; prints "FILE:LINE: what is wrong" and returns non-zero on malformed input. */
static int read_pulse(const char *path, series *s) {
  char line[4096], *field[64];
  FILE *f = fopen(path, "r");
  int it = -1, ia = -1, nf, k;
  long ln = 0;
  if (f == NULL) {
    fprintf(stderr, "%s: cannot open: %s\n", path, strerror(errno));
    return 1;
  }
  while (fgets(line, sizeof line, f) != NULL) {
    ln++;
    nf = split_fields(line, field, 64);
    if (nf == 0) continue;
    if (it < 0) { /* the header */
      for (k = 0; k < nf && k < 64; k++) {
        if (strcmp(field[k], "time_s") == 0) it = k;
        if (strcmp(field[k], "accel_ms2") == 0) ia = k;
      }
      if (it < 0 || ia < 0) {
        fprintf(stderr, "%s:%ld: the header must name the columns time_s and accel_ms2\n", path, ln);
        fclose(f);
        return 1;
      }
      continue;
    }
    {
      const int need = (it > ia ? it : ia) + 1;
      double t, a;
      if (nf < need) {
        fprintf(stderr, "%s:%ld: %d column%s, the %s column is missing\n", path, ln, nf, nf == 1 ? "" : "s",
                nf <= it ? "time_s" : "accel_ms2");
        fclose(f);
        return 1;
      }
      if (!parse_number(field[it], &t) || !parse_number(field[ia], &a)) {
        const int bad_t = !parse_number(field[it], &t);
        fprintf(stderr, "%s:%ld: '%s' in column %s is not a finite number\n", path, ln, bad_t ? field[it] : field[ia],
                bad_t ? "time_s" : "accel_ms2");
        fclose(f);
        return 1;
      }
      if (s->n > 0 && !(t > s->t[s->n - 1])) {
        fprintf(stderr, "%s:%ld: time %.17g is not after the previous row's %.17g (times must increase)\n", path, ln,
                t, s->t[s->n - 1]);
        fclose(f);
        return 1;
      }
      if (series_push(s, t, a)) {
        fprintf(stderr, "%s:%ld: out of memory\n", path, ln);
        fclose(f);
        return 1;
      }
    }
  }
  fclose(f);
  if (it < 0) {
    fprintf(stderr, "%s: empty file (expected a header naming time_s and accel_ms2, then rows)\n", path);
    return 1;
  }
  if (s->n < 2) {
    fprintf(stderr, "%s: %zu data row%s, a pulse needs at least 2\n", path, s->n, s->n == 1 ? "" : "s");
    return 1;
  }
  return 0;
}

/* ---- the three jobs --------------------------------------------------------------------------- */

static void print_metrics(const metric_value *m, int csv, FILE *out) {
  int k;
  if (csv) fprintf(out, "metric,value,unit,time_s\n");
  for (k = 0; k < M_COUNT; k++) {
    if (csv) {
      if (m[k].rc == MRC_OK)
        fprintf(out, "%s,%.9g,%s,%.9g\n", metric_name[k], m[k].value, metric_unit[k], m[k].time);
      else
        fprintf(out, "%s,NA,%s,NA\n", metric_name[k], metric_unit[k]);
    } else if (m[k].rc == MRC_OK) {
      fprintf(out, "%-10s %12.6g %-5s at t = %.6g s\n", metric_name[k], m[k].value, metric_unit[k], m[k].time);
    } else {
      fprintf(out, "%-10s %12s        %s\n", metric_name[k], "n/a", m[k].why);
    }
  }
}

/* The library names a sample by its index in the data: t[i] is data row i + 1, line i + 2. */
static void report_pulse_error(const char *path, mrc_pulse *p, int rc) {
  fprintf(stderr, "%s: %s: %s (sample t[i] is on line i + 2 of the file)\n", path, mrc_status_name(rc),
          mrc_pulse_errmsg(p));
}

static int run_pulse(const char *path, double kmh, double cfc, int filter_only, int csv) {
  series s = {NULL, NULL, 0, 0};
  mrc_pulse *p = NULL;
  metric_value m[M_COUNT];
  int rc, status = 1;
  if (read_pulse(path, &s)) goto done;
  if ((rc = mrc_pulse_create(&p, NULL)) != MRC_OK) {
    fprintf(stderr, "severity: %s\n", mrc_strerror(rc));
    goto done;
  }
  if ((rc = mrc_pulse_set(p, s.t, s.a, s.n, filter_only ? 1.0 : kmh / 3.6)) != MRC_OK) {
    report_pulse_error(path, p, rc);
    goto done;
  }
  if (cfc > 0.0 && (rc = mrc_pulse_filter(p, cfc)) != MRC_OK) {
    report_pulse_error(path, p, rc);
    goto done;
  }
  if (filter_only) {
    size_t i;
    (void)mrc_pulse_channel(p, MRC_AXIS_X, s.a, s.n);
    printf("time_s,accel_ms2\n");
    for (i = 0; i < s.n; i++) printf("%.9g,%.9g\n", s.t[i], s.a[i]);
    status = 0;
    goto done;
  }
  compute_metrics(p, m);
  if (!csv) printf("Pulse %s: %zu samples, %.6g s, impact speed %g km/h%s\n", path, s.n, s.t[s.n - 1] - s.t[0], kmh,
                   cfc > 0.0 ? ", filtered" : "");
  if (!csv && cfc > 0.0) printf("  (SAE J211-1 CFC %g)\n", cfc);
  print_metrics(m, csv, stdout);
  status = 0;
done:
  mrc_pulse_free(p);
  free(s.t);
  free(s.a);
  return status;
}

/* The occupant's pulse of one crash, until the barrier force first falls below zero. */
static int model_pulse(int model, double kmh, double volts, mrc_pulse *p) {
  mrc_model_options o;
  mrc_sim_options so;
  mrc_net *net = NULL;
  mrc_result *r = NULL;
  double *t = NULL, *fb = NULL, *f = NULL;
  size_t n = 0, i, end;
  int occupant, barrier, ne, e, rc, status = 1;
  (void)mrc_model_options_init(&o, sizeof o);
  o.speed = kmh / 3.6;
  o.voltage = volts;
  (void)mrc_sim_options_init(&so, sizeof so);
  so.ode.method = MRC_METHOD_RK45_HYST;
  so.ode.rtol = 1e-9;
  so.ode.atol = 1e-12;
  so.t_end = TABLE_T_END;
  so.sample_dt = TABLE_SAMPLE_DT;
  so.peaks = 0;
  if ((rc = mrc_model_build(model, &o, NULL, &net)) != MRC_OK || (rc = mrc_sim_run(net, &so, &r)) != MRC_OK) {
    fprintf(stderr, "%s at %g km/h, %g V: %s %s\n", mrc_model_name(model), kmh, volts, mrc_strerror(rc),
            net ? mrc_net_errmsg(net) : "");
    goto done;
  }
  (void)mrc_model_role_id(model, MRC_ROLE_OCCUPANT, &occupant);
  (void)mrc_model_role_id(model, MRC_ROLE_BARRIER, &barrier);
  (void)mrc_result_sample_count(r, &n);
  (void)mrc_result_element_count(r, &ne);
  t = (double *)malloc(n * sizeof(double));
  fb = (double *)calloc(n, sizeof(double));
  f = (double *)malloc(n * sizeof(double));
  if (t == NULL || fb == NULL || f == NULL) goto done;
  (void)mrc_result_series(r, MRC_SERIES_TIME, 0, t, n);
  for (e = 0; e < ne; e++) {
    int na, nb;
    (void)mrc_net_element_nodes(net, e, &na, &nb);
    if (na != barrier && nb != barrier) continue;
    (void)mrc_result_series(r, MRC_SERIES_ELEM_FORCE, e, f, n);
    for (i = 0; i < n; i++) fb[i] += f[i];
  }
  for (end = 1; end < n && !(fb[end] < 0.0); end++) {
  }
  /* the pulse itself from a second run to that time, on the run's continuous states (no
   * sampling error; the samples stay for HIC's window ends) */
  so.t_end = t[end < n ? end : n - 1];
  if ((rc = mrc_pulse_run(p, net, &so, occupant, NULL)) != MRC_OK) {
    fprintf(stderr, "%s at %g km/h, %g V: %s\n", mrc_model_name(model), kmh, volts, mrc_pulse_errmsg(p));
    goto done;
  }
  status = 0;
done:
  free(t);
  free(fb);
  free(f);
  mrc_result_free(r);
  mrc_net_free(net);
  return status;
}

static int run_table(int csv) {
  static const double speeds[4] = {35.0, 45.0, 65.0, 85.0}, volts[2] = {0.0, 2.25};
  mrc_pulse *p = NULL;
  metric_value m[M_COUNT];
  int model, iv, is, k;
  if (mrc_pulse_create(&p, NULL) != MRC_OK) return 1;
  if (csv)
    printf("model,velocity_kmh,voltage_V,metric,value,unit\n");
  else {
    printf("Crash severity of the occupant cabin (M2; M for the 1-DoF models), pulse sampled at 10 kHz until\n"
           "the barrier lets go; g = 9.81 m/s^2. ASI, HIC dimensionless; THIV km/h; PHD, OLC, max decel g;\n"
           "delta-v m/s. n/a: the condition is never met (the head does not travel 0.6 m).\n\n");
    printf("%-18s %5s %5s %7s %7s %7s %7s %8s %8s %7s %7s\n", "model", "km/h", "V", "ASI", "THIV", "PHD", "OLC",
           "HIC15", "HIC36", "dv", "decel");
  }
  for (model = 0; model < MRC_MODEL_COUNT; model++)
    for (iv = 0; iv < 2; iv++)
      for (is = 0; is < 4; is++) {
        if (model_pulse(model, speeds[is], volts[iv], p)) {
          mrc_pulse_free(p);
          return 1;
        }
        compute_metrics(p, m);
        if (csv) {
          for (k = 0; k < M_COUNT; k++) {
            printf("%s,%g,%g,%s,", mrc_model_name(model), speeds[is], volts[iv], metric_name[k]);
            if (m[k].rc == MRC_OK)
              printf("%.6g,%s\n", m[k].value, metric_unit[k]);
            else
              printf("NA,%s\n", metric_unit[k]);
          }
        } else {
          printf("%-18s %5g %5g", mrc_model_name(model), speeds[is], volts[iv]);
          for (k = 0; k < M_COUNT; k++) {
            const int w = k == M_HIC15 || k == M_HIC36 ? 8 : 7;
            if (m[k].rc == MRC_OK)
              printf(" %*.*f", w, k == M_ASI ? 3 : 2, m[k].value);
            else
              printf(" %*s", w, "n/a");
          }
          printf("\n");
        }
      }
  mrc_pulse_free(p);
  return 0;
}

static void usage(FILE *f) {
  fprintf(f, "usage: severity [--csv]                                      the eight models' table\n"
             "       severity --pulse FILE --speed KMH [--cfc CLASS] [--csv] metrics of a pulse\n"
             "       severity --filter --cfc CLASS --pulse FILE             the filtered pulse as CSV\n"
             "FILE: CSV with a header naming time_s and accel_ms2 (s, m/s^2, times increasing).\n");
}

int main(int argc, char **argv) {
  const char *pulse = NULL;
  double kmh = 0.0, cfc = 0.0;
  int csv = 0, filter = 0, i;
  for (i = 1; i < argc; i++) {
    const char *arg = argv[i];
    double x;
    if (strcmp(arg, "--csv") == 0) {
      csv = 1;
    } else if (strcmp(arg, "--filter") == 0) {
      filter = 1;
    } else if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
      usage(stdout);
      return 0;
    } else if ((strcmp(arg, "--pulse") == 0 || strcmp(arg, "--speed") == 0 || strcmp(arg, "--cfc") == 0) &&
               i + 1 < argc) {
      const char *val = argv[++i];
      if (strcmp(arg, "--pulse") == 0) {
        pulse = val;
        continue;
      }
      if (!parse_number(val, &x) || !(x > 0.0)) {
        fprintf(stderr, "severity: %s %s: expected a number > 0\n", arg, val);
        return 2;
      }
      if (strcmp(arg, "--speed") == 0)
        kmh = x;
      else
        cfc = x;
    } else {
      fprintf(stderr, "severity: unexpected argument '%s'\n", arg);
      usage(stderr);
      return 2;
    }
  }
  if (filter) {
    if (pulse == NULL || cfc <= 0.0) {
      fprintf(stderr, "severity: --filter needs --cfc CLASS and --pulse FILE\n");
      return 2;
    }
    return run_pulse(pulse, 0.0, cfc, 1, 1);
  }
  if (pulse != NULL) {
    if (kmh <= 0.0) {
      fprintf(stderr, "severity: --pulse needs --speed KMH (the impact speed)\n");
      return 2;
    }
    return run_pulse(pulse, kmh, cfc, 0, csv);
  }
  if (kmh > 0.0 || cfc > 0.0) {
    fprintf(stderr, "severity: --speed and --cfc need --pulse FILE\n");
    return 2;
  }
  return run_table(csv);
}
