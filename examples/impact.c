/* impact.c -- a single mass against a fixed barrier through one element with modes, every
 * parameter on the command line: a contact (linear spring and dashpot, or Hunt-Crossley, force
 * kept >= 0) or a crush element (piecewise-linear loading curve, unloading stiffness). Prints the
 * largest crush and its time, the end of contact, the rebound velocity, the restitution, the
 * permanent set and the dissipated energy, from the run's located extrema and element events.
 *
 *   impact --mass 1000 --speed 10 --element contact --k 5e5 --c 2e3 --gap 0 [--exponent 1]
 *   impact --mass 1000 --speed 10 --element crush --curve 0:0,0.1:2e5,0.4:2.6e5 --unload 5e6
 *
 * The mass starts at the barrier (x = 0) moving toward it at --speed; --csv prints
 * quantity,value,unit rows. */
#include <mrcrash.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { CURVE_MAX = 64, EV_MAX = 256 };

typedef struct impact_args {
  double mass, speed, k, c, gap, exponent, unload, t_end, rtol;
  int crush, csv;
  size_t n;
  double cd[CURVE_MAX], cf[CURVE_MAX];
} impact_args;

static void usage(FILE *out) {
  fprintf(out, "usage: impact --mass KG --speed M/S --element contact --k K [--c C] [--gap M] [--exponent P]\n"
               "       impact --mass KG --speed M/S --element crush --curve D:F,D:F,... --unload K_U\n"
               "       [--t-end S] [--rtol R] [--csv]\n"
               "A single mass against a fixed barrier through one contact or crush element.\n");
}

static int bad(const char *what, const char *value) {
  if (value != NULL)
    fprintf(stderr, "impact: %s: '%s'\n", what, value);
  else
    fprintf(stderr, "impact: %s\n", what);
  usage(stderr);
  return 2;
}

/* A finite number from the whole of s. */
static int number(const char *s, double *x) {
  char *end;
  if (s == NULL || *s == '\0') return 0;
  *x = strtod(s, &end);
  return *end == '\0' && isfinite(*x);
}

/* "d:F,d:F,..." into the curve arrays. */
static int parse_curve(const char *s, impact_args *a) {
  const char *p = s;
  a->n = 0;
  while (*p != '\0') {
    char *end;
    if (a->n == CURVE_MAX) return 0;
    a->cd[a->n] = strtod(p, &end);
    if (end == p || *end != ':') return 0;
    p = end + 1;
    a->cf[a->n] = strtod(p, &end);
    if (end == p || (*end != ',' && *end != '\0')) return 0;
    if (!isfinite(a->cd[a->n]) || !isfinite(a->cf[a->n])) return 0;
    a->n++;
    p = *end == ',' ? end + 1 : end;
  }
  return a->n > 0;
}

/* Returns -1 to go on, else the exit status. */
static int parse(int argc, char **argv, impact_args *a) {
  int i, have_element = 0, have_k = 0, have_curve = 0, have_unload = 0, have_mass = 0, have_speed = 0;
  memset(a, 0, sizeof *a);
  a->exponent = 1.0;
  a->t_end = 1.0;
  a->rtol = 1e-10;
  for (i = 1; i < argc; i++) {
    const char *o = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
    double *dst = NULL;
    if (strcmp(o, "--help") == 0 || strcmp(o, "-h") == 0) {
      usage(stdout);
      return 0;
    }
    if (strcmp(o, "--csv") == 0) {
      a->csv = 1;
      continue;
    }
    if (v == NULL) return bad("missing value after", o);
    i++;
    if (strcmp(o, "--element") == 0) {
      if (strcmp(v, "contact") == 0)
        a->crush = 0;
      else if (strcmp(v, "crush") == 0)
        a->crush = 1;
      else
        return bad("--element must be contact or crush, not", v);
      have_element = 1;
      continue;
    }
    if (strcmp(o, "--curve") == 0) {
      if (!parse_curve(v, a)) return bad("--curve must be D:F points separated by commas", v);
      have_curve = 1;
      continue;
    }
    if (strcmp(o, "--mass") == 0) dst = &a->mass, have_mass = 1;
    else if (strcmp(o, "--speed") == 0) dst = &a->speed, have_speed = 1;
    else if (strcmp(o, "--k") == 0) dst = &a->k, have_k = 1;
    else if (strcmp(o, "--c") == 0) dst = &a->c;
    else if (strcmp(o, "--gap") == 0) dst = &a->gap;
    else if (strcmp(o, "--exponent") == 0) dst = &a->exponent;
    else if (strcmp(o, "--unload") == 0) dst = &a->unload, have_unload = 1;
    else if (strcmp(o, "--t-end") == 0) dst = &a->t_end;
    else if (strcmp(o, "--rtol") == 0) dst = &a->rtol;
    else return bad("unknown option", o);
    if (!number(v, dst)) return bad(o, v);
  }
  if (!have_element) return bad("--element is required", NULL);
  if (!have_mass || !(a->mass > 0.0)) return bad("--mass (kg, > 0) is required", NULL);
  if (!have_speed || !(a->speed > 0.0)) return bad("--speed (m/s, > 0) is required", NULL);
  if (!(a->t_end > 0.0) || !(a->rtol > 0.0)) return bad("--t-end and --rtol must be > 0", NULL);
  if (!a->crush && !have_k) return bad("--k is required for a contact", NULL);
  if (a->crush && (!have_curve || !have_unload)) return bad("--curve and --unload are required for a crush element", NULL);
  return -1;
}

typedef struct impact_out {
  double max_crush, t_max, contact_end, rebound, restitution, set, dissipated;
} impact_out;

/* The network, the run and what the program reports. */
static int simulate(const impact_args *a, impact_out *out) {
  mrc_net *net = NULL;
  mrc_result *r = NULL;
  mrc_sim_options o;
  int mass, wall, elem, rc, kinds[EV_MAX];
  double t[EV_MAX], rates[EV_MAX], y[16];
  size_t n = 0, ns, i, ix;
  rc = mrc_net_create(&net, NULL);
  if (rc == MRC_OK) rc = mrc_net_add_mass(net, a->mass, 0.0, a->speed, &mass);
  if (rc == MRC_OK) rc = mrc_net_add_fixed(net, 0.0, &wall);
  if (rc == MRC_OK)
    rc = a->crush ? mrc_net_add_crush(net, mass, wall, a->cd, a->cf, a->n, a->unload, &elem)
                  : mrc_net_add_contact(net, mass, wall, a->k, a->c, a->gap, a->exponent, &elem);
  if (rc == MRC_OK) rc = mrc_net_finalize(net);
  if (rc == MRC_OK) rc = mrc_sim_options_init(&o, sizeof o);
  if (rc == MRC_OK) {
    o.t_end = a->t_end;
    o.sample_dt = 0.0;
    o.ode.rtol = a->rtol;
    o.ode.atol = a->rtol * 1e-3;
    rc = mrc_sim_run(net, &o, &r);
  }
  if (rc != MRC_OK) {
    const char *why = net != NULL ? mrc_net_errmsg(net) : "";
    fprintf(stderr, "impact: %s\n", why[0] != '\0' ? why : mrc_strerror(rc));
    mrc_net_free(net);
    return 1;
  }
  /* the largest crush: the crush element's largest compression, the contact's penetration */
  (void)mrc_result_peak(r, MRC_PEAK_NODE_MAX_X, mass, &out->max_crush, &out->t_max);
  if (!a->crush) out->max_crush -= a->gap;
  (void)mrc_result_element_events(r, elem, t, kinds, rates, EV_MAX, &n);
  out->contact_end = NAN;
  for (i = 0; i < n && i < EV_MAX; i++)
    if (kinds[i] == MRC_EVENT_CONTACT_OPEN || kinds[i] == MRC_EVENT_CRUSH_FREE) out->contact_end = t[i];
  (void)mrc_result_state_size(r, &ns);
  (void)mrc_result_final_state(r, y, ns);
  (void)mrc_net_state_index(net, MRC_VAR_NODE_V, mass, &ix);
  out->rebound = -y[ix]; /* positive away from the barrier */
  out->restitution = out->rebound / a->speed;
  /* what the contact's dashpot took: the kinetic energy lost (0 once the undamped contact opens) */
  out->dissipated = 0.5 * a->mass * (a->speed * a->speed - y[ix] * y[ix]);
  out->set = 0.0; /* a closed contact is elastic: nothing remains */
  if (a->crush) {
    size_t jx;
    (void)mrc_net_state_index(net, MRC_VAR_CRUSH_DISSIPATED, elem, &jx);
    out->dissipated = y[jx];
    /* where the force reached 0: the mass has flown off since at the rebound speed */
    (void)mrc_net_state_index(net, MRC_VAR_NODE_X, mass, &jx);
    out->set = isnan(out->contact_end) ? NAN : y[jx] + out->rebound * (a->t_end - out->contact_end);
  }
  mrc_result_free(r);
  mrc_net_free(net);
  return 0;
}

int main(int argc, char **argv) {
  impact_args a;
  impact_out out;
  int rc = parse(argc, argv, &a), i;
  const char *names[7] = {"max_crush", "time_max_crush", "contact_end", "rebound_velocity", "restitution",
                          "permanent_set", "energy_dissipated"};
  const char *units[7] = {"m", "s", "s", "m/s", "", "m", "J"};
  double values[7];
  if (rc >= 0) return rc;
  if (simulate(&a, &out) != 0) return 1;
  values[0] = out.max_crush;
  values[1] = out.t_max;
  values[2] = out.contact_end;
  values[3] = out.rebound;
  values[4] = out.restitution;
  values[5] = out.set;
  values[6] = out.dissipated;
  if (a.csv) printf("quantity,value,unit\n");
  for (i = 0; i < 7; i++) {
    if (a.csv)
      printf("%s,%.9g,%s\n", names[i], values[i], units[i]);
    else
      printf("%-18s %.9g %s\n", names[i], values[i], units[i]);
  }
  return 0;
}
