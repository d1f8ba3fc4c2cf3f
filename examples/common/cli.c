/* cli.c -- parsing of the shared command line (see cli.h). A list option replaces the paper's
 * conditions, which turns off the values a program adds only at the paper's own conditions. */
#include "cli.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *f, const char *prog, const char *about, int want_dir) {
  fprintf(f, "usage: %s %s[--speeds LIST] [--voltages LIST]%s\n%s\n", prog,
          want_dir ? "" : "[--csv | --summary] ", want_dir ? " FOLDER" : "", about);
  if (!want_dir)
    fprintf(f,
            "  --csv            long-format CSV: table,model,velocity_kmh,voltage_V,quantity,unit,setting,\n"
            "                   computed,paper (paper empty where the paper publishes no value)\n"
            "  --summary        only how many published values each setting reproduces, as CSV\n");
  fprintf(f, "  --speeds LIST    impact speeds in km/h, comma separated (default: the paper's)\n"
             "  --voltages LIST  commanded MRA voltages in V, comma separated (default: the paper's)\n");
}

/* A comma-separated list of finite values >= 0 (> 0 unless allow_zero), at most PAPER_MAX_LIST. */
static int parse_list(const char *s, double *out, size_t *n, int allow_zero) {
  size_t k = 0;
  const char *p = s;
  if (*p == '\0')
    return -1;
  for (;;) {
    char *end = NULL;
    double v = strtod(p, &end);
    if (end == p || !isfinite(v) || v < 0.0 || (!allow_zero && v == 0.0) || k == PAPER_MAX_LIST)
      return -1;
    out[k++] = v;
    if (*end == '\0')
      break;
    if (*end != ',')
      return -1;
    p = end + 1;
  }
  *n = k;
  return 0;
}

/* --speeds or --voltages with its list in value (NULL when missing). 0, or 2 after usage. */
static int parse_list_option(const char *prog, const char *about, int want_dir, const char *opt,
                             const char *value, paper_args *a) {
  const int is_speed = opt[2] == 's';
  if (value == NULL || parse_list(value, is_speed ? a->speeds : a->volts,
                                  is_speed ? &a->n_speeds : &a->n_volts, !is_speed) != 0) {
    fprintf(stderr, "%s: %s needs a comma-separated list of %s\n", prog, opt,
            is_speed ? "speeds > 0 (km/h)" : "voltages >= 0 (V)");
    usage(stderr, prog, about, want_dir);
    return 2;
  }
  a->paper_conditions = 0;
  return 0;
}

static void set_defaults(const double *speeds, size_t n_speeds, const double *volts, size_t n_volts,
                         paper_args *a) {
  memset(a, 0, sizeof *a);
  memcpy(a->speeds, speeds, n_speeds * sizeof *speeds);
  memcpy(a->volts, volts, n_volts * sizeof *volts);
  a->n_speeds = n_speeds;
  a->n_volts = n_volts;
  a->paper_conditions = 1;
}

int paper_parse_args(int argc, char **argv, const char *about, const double *speeds, size_t n_speeds,
                     const double *volts, size_t n_volts, int want_dir, paper_args *a) {
  const char *prog = argc > 0 ? argv[0] : "paper";
  int i;
  set_defaults(speeds, n_speeds, volts, n_volts, a);
  for (i = 1; i < argc; i++) {
    const char *arg = argv[i];
    if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
      usage(stdout, prog, about, want_dir);
      return 0;
    } else if (strcmp(arg, "--csv") == 0 && !want_dir) {
      a->csv = 1;
    } else if (strcmp(arg, "--summary") == 0 && !want_dir) {
      a->summary = 1;
    } else if (strcmp(arg, "--speeds") == 0 || strcmp(arg, "--voltages") == 0) {
      if (parse_list_option(prog, about, want_dir, arg, i + 1 < argc ? argv[i + 1] : NULL, a) != 0)
        return 2;
      i++;
    } else if (want_dir && arg[0] != '-' && a->out_dir == NULL) {
      a->out_dir = arg;
    } else {
      fprintf(stderr, "%s: unexpected argument '%s'\n", prog, arg);
      usage(stderr, prog, about, want_dir);
      return 2;
    }
  }
  if (want_dir && a->out_dir == NULL) {
    fprintf(stderr, "%s: missing output folder\n", prog);
    usage(stderr, prog, about, want_dir);
    return 2;
  }
  return -1;
}
