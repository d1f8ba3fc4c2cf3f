/* fig_data.c -- writes the data behind the paper's Figures 4, 7, 8, 9, 11, 12 and 13 as CSV files
 * into a folder (which must exist): the MRA characterisation under a 1.5 cm, 2.5 Hz sinusoidal
 * stroke (Fig 4), the 1-DoF and 2-DoF crash kinematics (Figs 7, 11), the MRA force, stroke and
 * stroke rate of the integrated models per voltage and per speed (Figs 8, 9, 13) and the 2-DoF
 * peaks against the impact speed (Fig 12). Crash runs use the consistent setting (common/settings.h)
 * over 1 s, sampled every 0.5 ms; peaks are the library's exact extrema. */
#include "cli.h"
#include "runs.h"
#include "settings.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FIG_DT 5e-4

static FILE *open_csv(const char *dir, const char *name, const char *header) {
  char path[1024];
  FILE *f;
  snprintf(path, sizeof path, "%s/%s", dir, name);
  f = fopen(path, "w");
  if (f == NULL) {
    fprintf(stderr, "fig_data: cannot write %s (does the folder exist?)\n", path);
    return NULL;
  }
  fprintf(f, "%s\n", header);
  return f;
}

static int close_csv(FILE *f, const char *name) {
  if (fclose(f) != 0) {
    fprintf(stderr, "fig_data: error writing %s\n", name);
    return 1;
  }
  printf("wrote %s\n", name);
  return 0;
}

/* Fig 4: Spencer's damper alone under x(t) = A sin(2 pi f t), voltage held from the start (u = v). */
static int fig4(const char *dir, const paper_args *a) {
  static const char name[] = "fig4_mra_characterization.csv";
  const double amp = 0.015, freq = 2.5, w = 2.0 * 3.14159265358979323846 * freq, dt = 1e-4,
               t_end = 3.0 / freq;
  FILE *f = open_csv(dir, name, "voltage_V,time_s,displacement_m,velocity_m_s,force_N");
  size_t iv;
  int rc = 0;
  if (f == NULL)
    return 1;
  for (iv = 0; iv < a->n_volts && rc == 0; iv++) {
    mrc_mra *m = NULL;
    long k, n = (long)floor(t_end / dt + 0.5);
    double force = 0.0;
    rc = mrc_mra_create(&m, NULL);
    if (rc == MRC_OK)
      rc = mrc_mra_set_voltage(m, a->volts[iv]);
    if (rc == MRC_OK)
      rc = mrc_mra_reset(m);
    if (rc == MRC_OK)
      rc = mrc_mra_set_stroke(m, 0.0, amp * w);
    if (rc == MRC_OK)
      rc = mrc_mra_force(m, NULL, 0.0, amp * w, &force);
    if (rc == MRC_OK)
      fprintf(f, "%.10g,0,0,%.10g,%.10g\n", a->volts[iv], amp * w, force);
    for (k = 1; k <= n && rc == MRC_OK; k++) {
      const double t = (double)k * dt, x = amp * sin(w * t), v = amp * w * cos(w * t);
      rc = mrc_mra_advance(m, dt, x, v, &force);
      if (rc == MRC_OK)
        fprintf(f, "%.10g,%.10g,%.10g,%.10g,%.10g\n", a->volts[iv], t, x, v, force);
    }
    if (rc != MRC_OK)
      fprintf(stderr, "fig_data: MRA characterisation: %s\n", m ? mrc_mra_errmsg(m) : mrc_strerror(rc));
    mrc_mra_free(m);
  }
  return close_csv(f, name) || rc != MRC_OK;
}

/* The stored samples of one crash run. */
typedef struct series_set {
  size_t n;
  double *t, *x[2], *v[2], *acc[2], *force, *stroke, *rate;
} series_set;

static void series_free(series_set *s) {
  int i;
  free(s->t);
  for (i = 0; i < 2; i++) {
    free(s->x[i]);
    free(s->v[i]);
    free(s->acc[i]);
  }
  free(s->force);
  free(s->stroke);
  free(s->rate);
  memset(s, 0, sizeof *s);
}

static double *series_of(const mrc_result *r, int which, int item, size_t n) {
  double *out = malloc(n * sizeof *out);
  if (out != NULL && mrc_result_series(r, which, item, out, n) != MRC_OK) {
    free(out);
    out = NULL;
  }
  return out;
}

/* Runs a model in the consistent setting and keeps the series of the front mass ([0]), the
 * occupant ([1]) and, per device, of the MRA element. */
static int run_series(int model, double kmh, double volts, series_set *s) {
  mrc_net *net = NULL;
  mrc_result *res = NULL;
  int front = 0, occ = 0, mra = -1, count = 1, i, ok;
  memset(s, 0, sizeof *s);
  if (paper_run_result(model, kmh, volts, PAPER_CONSISTENT, 0.0, FIG_DT, &net, &res) != 0)
    return 1;
  (void)mrc_result_sample_count(res, &s->n);
  (void)mrc_model_role_id(model, MRC_ROLE_FRONT, &front);
  (void)mrc_model_role_id(model, MRC_ROLE_OCCUPANT, &occ);
  s->t = series_of(res, MRC_SERIES_TIME, 0, s->n);
  ok = s->t != NULL;
  for (i = 0; i < 2; i++) {
    const int node = i == 0 ? front : occ;
    s->x[i] = series_of(res, MRC_SERIES_NODE_X, node, s->n);
    s->v[i] = series_of(res, MRC_SERIES_NODE_V, node, s->n);
    s->acc[i] = series_of(res, MRC_SERIES_NODE_A, node, s->n);
    ok = ok && s->x[i] && s->v[i] && s->acc[i];
  }
  if (mrc_model_role_id(model, MRC_ROLE_MRA, &mra) == MRC_OK) {
    size_t k;
    (void)mrc_net_mra_count(net, mra, &count);
    s->force = series_of(res, MRC_SERIES_ELEM_FORCE, mra, s->n);
    s->stroke = series_of(res, MRC_SERIES_ELEM_D, mra, s->n);
    s->rate = series_of(res, MRC_SERIES_ELEM_DDOT, mra, s->n);
    ok = ok && s->force && s->stroke && s->rate;
    for (k = 0; ok && k < s->n; k++)
      s->force[k] /= count;
  }
  mrc_result_free(res);
  mrc_net_free(net);
  if (!ok) {
    fprintf(stderr, "fig_data: reading the series of %s failed\n", mrc_model_name(model));
    series_free(s);
    return 1;
  }
  return 0;
}

/* Figs 7 and 11: positions, velocities and accelerations of every model's masses. */
static int fig_kinematics(const char *dir, const char *name, const int *models, size_t nmodels,
                          int two_masses) {
  FILE *f = open_csv(dir, name,
                     two_masses ? "model,time_s,x1_m,v1_m_s,a1_m_s2,x2_m,v2_m_s,a2_m_s2"
                                : "model,time_s,x_m,v_m_s,a_m_s2");
  size_t i, k;
  int rc = 0;
  if (f == NULL)
    return 1;
  for (i = 0; i < nmodels && rc == 0; i++) {
    series_set s;
    rc = run_series(models[i], 35.0, 2.25, &s);
    for (k = 0; rc == 0 && k < s.n; k++) {
      fprintf(f, "%s,%.10g,%.10g,%.10g,%.10g", mrc_model_name(models[i]), s.t[k], s.x[0][k], s.v[0][k],
              s.acc[0][k]);
      if (two_masses)
        fprintf(f, ",%.10g,%.10g,%.10g", s.x[1][k], s.v[1][k], s.acc[1][k]);
      fprintf(f, "\n");
    }
    series_free(&s);
  }
  return close_csv(f, name) || rc != 0;
}

/* Figs 8, 9 and 13: force of one MRA against time, stroke and stroke rate. */
static int fig_mra(const char *dir, const char *name, const int *models, size_t nmodels, const double *speeds,
                   size_t nspeeds, const double *volts, size_t nvolts) {
  FILE *f = open_csv(dir, name, "model,velocity_kmh,voltage_V,time_s,force_N,stroke_m,stroke_rate_m_s");
  size_t i, j, l, k;
  int rc = 0;
  if (f == NULL)
    return 1;
  for (i = 0; i < nmodels && rc == 0; i++)
    for (j = 0; j < nspeeds && rc == 0; j++)
      for (l = 0; l < nvolts && rc == 0; l++) {
        series_set s;
        rc = run_series(models[i], speeds[j], volts[l], &s);
        for (k = 0; rc == 0 && k < s.n; k++)
          fprintf(f, "%s,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", mrc_model_name(models[i]), speeds[j],
                  volts[l], s.t[k], s.force[k], s.stroke[k], s.rate[k]);
        series_free(&s);
      }
  return close_csv(f, name) || rc != 0;
}

/* Fig 12: peaks of both 2-DoF masses against the impact speed (exact extrema, no series). */
static int fig12(const char *dir, const paper_args *a) {
  static const char name[] = "fig12_2dof_peaks.csv";
  static const int models[5] = {MRC_MODEL_2DOF_BASE, MRC_MODEL_2DOF_INTEGRATED_M1, MRC_MODEL_2DOF_EXTENDED_M1,
                                MRC_MODEL_2DOF_INTEGRATED_M2, MRC_MODEL_2DOF_EXTENDED_M2};
  FILE *f = open_csv(dir, name,
                     "model,velocity_kmh,front_max_displacement_m,occupant_max_displacement_m,"
                     "front_max_deceleration_g,occupant_max_deceleration_g");
  size_t i, j;
  int rc = 0;
  if (f == NULL)
    return 1;
  for (i = 0; i < 5 && rc == 0; i++)
    for (j = 0; j < a->n_speeds && rc == 0; j++) {
      mrc_net *net = NULL;
      mrc_result *res = NULL;
      double x1 = 0, x2 = 0, a1 = 0, a2 = 0;
      int front = 0, occ = 0;
      (void)mrc_model_role_id(models[i], MRC_ROLE_FRONT, &front);
      (void)mrc_model_role_id(models[i], MRC_ROLE_OCCUPANT, &occ);
      rc = paper_run_result(models[i], a->speeds[j], 2.25, PAPER_CONSISTENT, 0.0, 0.0, &net, &res);
      if (rc != 0)
        break;
      rc |= mrc_result_peak(res, MRC_PEAK_NODE_MAX_X, front, &x1, NULL) != MRC_OK;
      rc |= mrc_result_peak(res, MRC_PEAK_NODE_MAX_X, occ, &x2, NULL) != MRC_OK;
      rc |= mrc_result_peak(res, MRC_PEAK_NODE_MAX_ABS_A, front, &a1, NULL) != MRC_OK;
      rc |= mrc_result_peak(res, MRC_PEAK_NODE_MAX_ABS_A, occ, &a2, NULL) != MRC_OK;
      if (rc == 0)
        fprintf(f, "%s,%.10g,%.10g,%.10g,%.10g,%.10g\n", mrc_model_name(models[i]), a->speeds[j], x1, x2,
                a1 / PAPER_G, a2 / PAPER_G);
      mrc_result_free(res);
      mrc_net_free(net);
    }
  return close_csv(f, name) || rc != 0;
}

int main(int argc, char **argv) {
  static const double speeds[4] = {35.0, 45.0, 65.0, 85.0};
  static const double volts[4] = {0.0, 0.75, 1.5, 2.25};
  static const int dof1[3] = {MRC_MODEL_1DOF_BASE, MRC_MODEL_1DOF_INTEGRATED, MRC_MODEL_1DOF_EXTENDED};
  static const int dof2[5] = {MRC_MODEL_2DOF_BASE, MRC_MODEL_2DOF_INTEGRATED_M1, MRC_MODEL_2DOF_EXTENDED_M1,
                              MRC_MODEL_2DOF_INTEGRATED_M2, MRC_MODEL_2DOF_EXTENDED_M2};
  static const int integ1[1] = {MRC_MODEL_1DOF_INTEGRATED};
  static const int integ2[2] = {MRC_MODEL_2DOF_INTEGRATED_M1, MRC_MODEL_2DOF_INTEGRATED_M2};
  static const double at35[1] = {35.0}, at225[1] = {2.25};
  paper_args a;
  int rc =
      paper_parse_args(argc, argv,
                       "Writes the data of Figs 4, 7, 8, 9, 11, 12, 13 as CSV files into FOLDER (which must "
                       "exist).\nFigs 7, 11 and 13 are at 35 km/h and 2.25 V; --voltages sets Figs 4 and 8, "
                       "--speeds Figs 9 and 12.",
                       speeds, 4, volts, 4, 1, &a);
  if (rc >= 0)
    return rc;
  rc = 0;
  rc = fig4(a.out_dir, &a);
  if (rc == 0)
    rc = fig_kinematics(a.out_dir, "fig7_1dof_kinematics.csv", dof1, 3, 0);
  if (rc == 0)
    rc =
        fig_mra(a.out_dir, "fig8_1dof_integrated_mra_by_voltage.csv", integ1, 1, at35, 1, a.volts, a.n_volts);
  if (rc == 0)
    rc = fig_mra(a.out_dir, "fig9_1dof_integrated_mra_by_speed.csv", integ1, 1, a.speeds, a.n_speeds, at225,
                 1);
  if (rc == 0)
    rc = fig_kinematics(a.out_dir, "fig11_2dof_kinematics.csv", dof2, 5, 1);
  if (rc == 0)
    rc = fig12(a.out_dir, &a);
  if (rc == 0)
    rc = fig_mra(a.out_dir, "fig13_2dof_integrated_mra.csv", integ2, 2, at35, 1, at225, 1);
  return rc ? 1 : 0;
}
