/* mujoco_crash.c -- the MRA inside a real host simulator: the paper's 1-DoF integrated model run in
 * MuJoCo with the MRA pair computed by mrcrash through co-simulation (mujoco_host.c), compared with
 * mrcrash's own network run of the same model (mrc_model_build). Both in the consistent setting of
 * the table programs: 35 km/h, 2.25 V, two MRAs, u(0) = 0, x0 = 0.143 m, maxima over 1.0 s; the
 * MRA energy is the maximum of the running integral of F d(stroke), per device. Prints the host's
 * and the library's max crush, max deceleration and MRA energy, and their relative difference.
 * See docs/hosts.md for the coupling scheme and how the difference falls with the host step. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mrcrash.h"
#include "mujoco_host.h"

#define G 9.81        /* m/s^2, as in the paper's tables */
#define T_END 1.0     /* s: the consistent setting's horizon */
#define DT_MIN 1e-7   /* s: below this the run takes more than ten million steps */
#define DT_MAX 1e-2   /* s: above this the 5 ms voltage filter and the MRA's rise go unresolved */

typedef struct crash_args {
  double kmh, volts, dt;
  int csv, base, coupling;
} crash_args;

typedef struct quantities {
  double crush;  /* m */
  double decel;  /* g */
  double energy; /* kJ per device */
} quantities;

static void usage(FILE *f, const char *argv0) {
  fprintf(f,
          "usage: %s [--csv] [--speed KMH] [--voltage V] [--dt S] [--hold] [--base]\n"
          "The 1-DoF integrated model in MuJoCo (RK4 at a fixed step) with the MRA pair from mrcrash,\n"
          "against mrcrash's own run of the same model.\n"
          "  --csv          rows quantity,host,library,unit (max_crush m, max_decel g, mra_energy kJ)\n"
          "  --speed KMH    impact speed in [0.001, 1000] km/h, default 35\n"
          "  --voltage V    commanded MRA voltage in [0, 1000] V, default 2.25\n"
          "  --dt S         MuJoCo timestep in [%g, %g] s, default 1e-4\n"
          "  --hold         hold the MRA force of the step's start (first order) instead of\n"
          "                 extrapolating it to the step's middle (second order for a smooth force)\n"
          "  --base         the structure alone (the 1-DoF base model), no MRA\n",
          argv0, DT_MIN, DT_MAX);
}

/* A finite number in [lo, hi] from the whole of text; non-zero (with a message) otherwise. */
static int parse_number(const char *option, const char *text, double lo, double hi, double *out) {
  char *end = NULL;
  double v;
  if (text == NULL) {
    fprintf(stderr, "mujoco_crash: %s needs a value\n", option);
    return 1;
  }
  errno = 0;
  v = strtod(text, &end);
  if (end == text || *end != '\0' || errno == ERANGE || !isfinite(v) || v < lo || v > hi) {
    fprintf(stderr, "mujoco_crash: %s '%s' must be a number in [%g, %g]\n", option, text, lo, hi);
    return 1;
  }
  *out = v;
  return 0;
}

/* The value of --speed, --voltage or --dt into *a; 0 if arg is none of them, 1 if it is (*bad set
 * when its value is wrong or missing). */
static int value_option(const char *arg, const char *value, crash_args *a, int *bad) {
  if (strcmp(arg, "--speed") == 0)
    *bad = parse_number(arg, value, 1e-3, 1e3, &a->kmh);
  else if (strcmp(arg, "--voltage") == 0)
    *bad = parse_number(arg, value, 0.0, 1e3, &a->volts);
  else if (strcmp(arg, "--dt") == 0)
    *bad = parse_number(arg, value, DT_MIN, DT_MAX, &a->dt);
  else
    return 0;
  return 1;
}

/* 0 to run, 1 after --help, 2 on a bad argument. */
static int parse_args(int argc, char **argv, crash_args *a) {
  int i, bad = 0;
  a->kmh = 35.0;
  a->volts = 2.25;
  a->dt = 1e-4;
  a->csv = a->base = 0;
  a->coupling = HOST_EXTRAPOLATE;
  for (i = 1; i < argc && !bad; i++) {
    const char *arg = argv[i];
    if (strcmp(arg, "--csv") == 0) {
      a->csv = 1;
    } else if (strcmp(arg, "--base") == 0) {
      a->base = 1;
    } else if (strcmp(arg, "--hold") == 0) {
      a->coupling = HOST_HOLD;
    } else if (value_option(arg, i + 1 < argc ? argv[i + 1] : NULL, a, &bad)) {
      i++;
    } else if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
      usage(stdout, argv[0]);
      return 1;
    } else {
      fprintf(stderr, "mujoco_crash: unknown argument '%s'\n", arg);
      bad = 1;
    }
  }
  if (bad)
    usage(stderr, argv[0]);
  return bad ? 2 : 0;
}

/* The three quantities from the run's peaks (the MRA energy only for the integrated model). */
static int library_peaks(const mrc_result *res, int model, const mrc_model_options *o, quantities *q) {
  int node = 0, elem = 0, rc;
  double x = 0.0, a = 0.0, e = 0.0;
  (void)mrc_model_role_id(model, MRC_ROLE_FRONT, &node);
  rc = mrc_result_peak(res, MRC_PEAK_NODE_MAX_X, node, &x, NULL);
  if (rc == MRC_OK)
    rc = mrc_result_peak(res, MRC_PEAK_NODE_MAX_ABS_A, node, &a, NULL);
  if (rc == MRC_OK && model == MRC_MODEL_1DOF_INTEGRATED) {
    (void)mrc_model_role_id(model, MRC_ROLE_MRA, &elem);
    rc = mrc_result_peak(res, MRC_PEAK_ELEM_MAX_ENERGY, elem, &e, NULL);
  }
  q->crush = x;
  q->decel = a / G;
  q->energy = e / o->mra_count / 1e3;
  return rc;
}

/* mrcrash's own run: the network of the model, hysteresis-exact Dormand-Prince at rtol 1e-9 (as
 * the table programs), its peaks located on the dense output. */
static int library_run(int model, const mrc_model_options *o, quantities *q) {
  mrc_net *net = NULL;
  mrc_result *res = NULL;
  mrc_sim_options so;
  int rc;
  (void)mrc_sim_options_init(&so, sizeof so);
  so.ode.method = MRC_METHOD_RK45_HYST;
  so.ode.rtol = 1e-9;
  so.ode.atol = 1e-12;
  so.t_end = T_END;
  so.sample_dt = 0.0;
  rc = mrc_model_build(model, o, NULL, &net);
  if (rc == MRC_OK)
    rc = mrc_sim_run(net, &so, &res);
  if (rc == MRC_OK)
    rc = library_peaks(res, model, o, q);
  if (rc != MRC_OK)
    fprintf(stderr, "mujoco_crash: the library's run failed: %s%s%s\n", mrc_strerror(rc), net ? ": " : "",
            net ? mrc_net_errmsg(net) : "");
  mrc_result_free(res);
  mrc_net_free(net);
  return rc != MRC_OK;
}

static int host_quantities(const crash_args *a, const mrc_model_options *o, quantities *q, int64_t *steps) {
  host_setup s;
  host_peaks p;
  s.model = o;
  s.with_mra = !a->base;
  s.dt = a->dt;
  s.t_end = T_END;
  s.coupling = a->coupling;
  if (host_run(&s, &p) != 0)
    return 1;
  q->crush = p.max_crush;
  q->decel = p.max_decel / G;
  q->energy = p.mra_energy / 1e3;
  *steps = p.steps;
  return 0;
}

static double relative(double host, double lib) { return lib != 0.0 ? (host - lib) / fabs(lib) : host - lib; }

static void print_csv(const crash_args *a, const quantities *h, const quantities *l) {
  printf("quantity,host,library,unit\n");
  printf("max_crush,%.10g,%.10g,m\n", h->crush, l->crush);
  printf("max_decel,%.10g,%.10g,g\n", h->decel, l->decel);
  if (!a->base)
    printf("mra_energy,%.10g,%.10g,kJ\n", h->energy, l->energy);
}

static void print_text(const crash_args *a, const quantities *h, const quantities *l, int64_t steps) {
  printf("1-DoF %s model at %g km/h, %g V: MuJoCo %s (RK4, dt = %g s, %lld steps, MRA force %s)\n"
         "against mrcrash's own network run (hysteresis-exact RK45, rtol 1e-9); maxima over %g s.\n\n",
         a->base ? "base" : "integrated", a->kmh, a->volts, host_version(), a->dt, (long long)steps,
         a->coupling == HOST_HOLD ? "held" : "extrapolated", T_END);
  printf("%-12s %14s %14s %11s  %s\n", "quantity", "host", "library", "host/lib-1", "unit");
  printf("%-12s %14.8f %14.8f %11.3e  %s\n", "max_crush", h->crush, l->crush, relative(h->crush, l->crush),
         "m");
  printf("%-12s %14.8f %14.8f %11.3e  %s\n", "max_decel", h->decel, l->decel, relative(h->decel, l->decel),
         "g");
  if (!a->base)
    printf("%-12s %14.8f %14.8f %11.3e  %s (per device)\n", "mra_energy", h->energy, l->energy,
           relative(h->energy, l->energy), "kJ");
}

int main(int argc, char **argv) {
  crash_args a;
  mrc_model_options o;
  quantities host, lib;
  int64_t steps = 0;
  const int parsed = parse_args(argc, argv, &a);
  if (parsed != 0)
    return parsed == 1 ? 0 : 2;
  (void)mrc_model_options_init(&o, sizeof o);
  o.speed = a.kmh / 3.6;
  o.voltage = a.volts;
  o.u0 = 0.0;
  if (library_run(a.base ? MRC_MODEL_1DOF_BASE : MRC_MODEL_1DOF_INTEGRATED, &o, &lib) != 0)
    return 1;
  if (host_quantities(&a, &o, &host, &steps) != 0)
    return 1;
  if (a.csv)
    print_csv(&a, &host, &lib);
  else
    print_text(&a, &host, &lib, steps);
  return 0;
}
