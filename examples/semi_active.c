/* semi_active.c -- semi-active control of the front MRA of the 2-DoF integrated-M1 model (the
 * paper's future work: the voltage chosen by impact severity). At 35, 45, 65 and 85 km/h it
 * compares two passive strategies, constant 0 V and constant 2.25 V (the paper's voltage), with two
 * semi-active ones: an open-loop one, the lowest constant voltage in [0, 2.25] V that keeps the
 * front mass's crush within a crush budget, found by bisection over crash runs at the impact speed;
 * and a closed-loop one, the controller of control_law.h, which commands full voltage while the
 * front structure at low voltage could not absorb the vehicle's energy within the remaining budget.
 * Lower voltage means lower MRA force and so lower occupant deceleration; the budget is the front
 * crush space that must not be overrun. Printed per speed and strategy: the occupant's (M2) peak
 * crush and deceleration, the front mass's (M1) peak crush and the peak force of one MRA device.
 * Every run: MRC_METHOD_RK45_HYST, rtol 1e-8, 1 s, u(0) = 0 (the voltage switched on at impact).
 * See docs/control.md. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "control_law.h"
#include "mrcrash.h"

#define G 9.81           /* m/s^2 */
#define V_MAX 2.25       /* V: the top of the voltage range compared (the paper's voltage) */
#define BUDGET_M 0.53    /* m: default front crush budget, see usage() */
#define BISECT_TOL 1e-4  /* V */
#define BLEND_BAND 0.1   /* relative width of the closed-loop law's blend */
#define T_END 1.0        /* s */

static const double speeds_kmh[4] = {35.0, 45.0, 65.0, 85.0};

enum strategy { S_PASSIVE_0 = 0, S_PASSIVE_MAX = 1, S_OPEN_LOOP = 2, S_CLOSED_LOOP = 3, S_COUNT = 4 };
static const char *const strategy_name[S_COUNT] = {"passive_0V", "passive_2.25V", "open_loop_budget",
                                                   "closed_loop_energy"};

typedef struct peaks {
  double occupant_crush; /* m */
  double occupant_decel; /* g */
  double front_crush;    /* m */
  double force_device;   /* N, one MRA device */
} peaks;

static void usage(FILE *f, const char *argv0) {
  fprintf(f,
          "usage: %s [--csv] [--budget METRES]\n"
          "Semi-active control of the 2-DoF integrated-M1 model at 35, 45, 65 and 85 km/h.\n"
          "  --csv             long-format CSV: strategy,velocity_kmh,voltage_V,quantity,unit,computed\n"
          "  --budget METRES   front crush budget B (> 0), default %.2f m: about the crush space of a\n"
          "                    car's front structure, and inside the band that 0-2.25 V can reach at 65 km/h\n",
          argv0, BUDGET_M);
}

/* One crash at `kmh`: constant `volts`, or the closed-loop law with budget B when volts < 0. */
static int run(double kmh, double volts, double budget, peaks *p) {
  const int model = MRC_MODEL_2DOF_INTEGRATED_M1;
  mrc_model_options o;
  mrc_sim_options so;
  mrc_net *net = NULL;
  mrc_result *res = NULL;
  front_budget_law law;
  int occupant, front, mra, count, rc;
  double a_max, f_max;
  mrc_model_options_init(&o, sizeof o);
  o.speed = kmh / 3.6;
  o.voltage = volts < 0.0 ? 0.0 : volts;
  mrc_model_role_id(model, MRC_ROLE_OCCUPANT, &occupant);
  mrc_model_role_id(model, MRC_ROLE_FRONT, &front);
  mrc_model_role_id(model, MRC_ROLE_MRA, &mra);
  rc = mrc_model_build(model, &o, NULL, &net);
  if (rc != MRC_OK) {
    fprintf(stderr, "semi_active: building the model failed: %s\n", mrc_strerror(rc));
    return rc;
  }
  if (volts < 0.0) {
    rc = front_budget_law_init(&law, net, &o, budget, 0.0, V_MAX, BLEND_BAND);
    if (rc == MRC_OK) rc = mrc_net_set_voltage_controller(net, mra, front_budget_controller, &law);
  }
  mrc_sim_options_init(&so, sizeof so);
  so.ode.method = MRC_METHOD_RK45_HYST;
  so.ode.rtol = 1e-8;
  so.t_end = T_END;
  so.sample_dt = 0.0;
  so.peaks = (1 << MRC_PEAK_NODE_MAX_X) | (1 << MRC_PEAK_NODE_MAX_ABS_A) | (1 << MRC_PEAK_ELEM_MAX_ABS_F);
  if (rc == MRC_OK) rc = mrc_sim_run(net, &so, &res);
  if (rc == MRC_OK) rc = mrc_result_peak(res, MRC_PEAK_NODE_MAX_X, occupant, &p->occupant_crush, NULL);
  if (rc == MRC_OK) rc = mrc_result_peak(res, MRC_PEAK_NODE_MAX_ABS_A, occupant, &a_max, NULL);
  if (rc == MRC_OK) rc = mrc_result_peak(res, MRC_PEAK_NODE_MAX_X, front, &p->front_crush, NULL);
  if (rc == MRC_OK) rc = mrc_result_peak(res, MRC_PEAK_ELEM_MAX_ABS_F, mra, &f_max, NULL);
  if (rc == MRC_OK) rc = mrc_net_mra_count(net, mra, &count);
  if (rc == MRC_OK) {
    p->occupant_decel = a_max / G;
    p->force_device = f_max / count;
  } else {
    fprintf(stderr, "semi_active: run at %g km/h failed: %s (%s)\n", kmh, mrc_strerror(rc), mrc_net_errmsg(net));
  }
  mrc_result_free(res);
  mrc_net_free(net);
  return rc;
}

/* The lowest constant voltage in [0, V_MAX] whose front crush is within the budget, by bisection
 * (the front crush falls monotonically with the voltage: more voltage, more MRA force). When even
 * V_MAX overruns the budget, V_MAX (*reached = 0). */
static int open_loop_voltage(double kmh, double budget, double *volts, peaks *p, int *reached) {
  double lo = 0.0, hi = V_MAX;
  peaks at;
  int rc = run(kmh, 0.0, budget, p);
  *reached = 1;
  *volts = 0.0;
  if (rc != MRC_OK || p->front_crush <= budget) return rc;
  rc = run(kmh, V_MAX, budget, p);
  *volts = V_MAX;
  if (rc != MRC_OK) return rc;
  if (p->front_crush > budget) {
    *reached = 0;
    return MRC_OK;
  }
  while (hi - lo > BISECT_TOL) { /* invariant: lo overruns the budget, hi (with peaks *p) does not */
    const double mid = 0.5 * (lo + hi);
    rc = run(kmh, mid, budget, &at);
    if (rc != MRC_OK) return rc;
    if (at.front_crush <= budget) {
      hi = mid;
      *p = at;
    } else {
      lo = mid;
    }
  }
  *volts = hi;
  return MRC_OK;
}

static void csv_rows(const char *strategy, double kmh, double volts, const peaks *p) {
  char v[32] = "";
  if (volts >= 0.0) snprintf(v, sizeof v, "%.6g", volts);
  printf("%s,%g,%s,occupant_max_crush,m,%.10g\n", strategy, kmh, v, p->occupant_crush);
  printf("%s,%g,%s,occupant_max_deceleration,g,%.10g\n", strategy, kmh, v, p->occupant_decel);
  printf("%s,%g,%s,front_max_crush,m,%.10g\n", strategy, kmh, v, p->front_crush);
  printf("%s,%g,%s,mra_max_force_per_device,N,%.10g\n", strategy, kmh, v, p->force_device);
}

int main(int argc, char **argv) {
  double budget = BUDGET_M;
  int csv = 0, i, s;
  for (i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--csv") == 0) {
      csv = 1;
    } else if (strcmp(argv[i], "--budget") == 0 && i + 1 < argc) {
      char *end;
      errno = 0;
      budget = strtod(argv[++i], &end);
      if (errno != 0 || end == argv[i] || *end != '\0' || !isfinite(budget) || budget <= 0.0) {
        fprintf(stderr, "semi_active: bad budget '%s' (metres, > 0)\n", argv[i]);
        usage(stderr, argv[0]);
        return 2;
      }
    } else if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
      usage(stdout, argv[0]);
      return 0;
    } else {
      fprintf(stderr, "semi_active: unknown or incomplete argument '%s'\n", argv[i]);
      usage(stderr, argv[0]);
      return 2;
    }
  }
  if (csv) {
    printf("strategy,velocity_kmh,voltage_V,quantity,unit,computed\n");
  } else {
    printf("Semi-active control, 2-DoF integrated M1, front crush budget B = %.3f m\n", budget);
    printf("(RK45_HYST, rtol 1e-8, 1 s, u(0) = 0; deceleration in g = %.2f m/s^2)\n\n", G);
    printf("%-6s %-19s %8s %12s %12s %12s %14s\n", "km/h", "strategy", "V", "M2 crush m", "M2 decel g",
           "M1 crush m", "F/device N");
  }
  for (i = 0; i < 4; i++) {
    const double kmh = speeds_kmh[i];
    for (s = 0; s < S_COUNT; s++) {
      peaks p;
      double volts;
      int reached = 1, rc;
      switch (s) {
      case S_PASSIVE_0: volts = 0.0; rc = run(kmh, volts, budget, &p); break;
      case S_PASSIVE_MAX: volts = V_MAX; rc = run(kmh, volts, budget, &p); break;
      case S_OPEN_LOOP: rc = open_loop_voltage(kmh, budget, &volts, &p, &reached); break;
      default: volts = -1.0; rc = run(kmh, volts, budget, &p); break;
      }
      if (rc != MRC_OK) return 1;
      if (csv) {
        csv_rows(strategy_name[s], kmh, volts, &p);
      } else {
        char v[32] = "closed";
        if (volts >= 0.0) snprintf(v, sizeof v, "%.4f", volts);
        printf("%-6g %-19s %8s %12.4f %12.2f %12.4f%s %13.0f\n", kmh, strategy_name[s], v, p.occupant_crush,
               p.occupant_decel, p.front_crush, p.front_crush > budget ? "*" : " ", p.force_device);
        if (!reached) printf("%-6s %-19s (even %.2f V overruns the budget)\n", "", "", V_MAX);
      }
    }
    if (!csv) printf("\n");
  }
  if (!csv) printf("* front crush over the budget\n");
  return 0;
}
