/* dropin.c -- one program built two ways: linked to the library build, and compiled with the
 * single-file drop-in (mrcrash.c + mrcrash.h) alone. It prints, with %.17g so that every bit
 * shows, numbers from each stage of the library: the weighted product method on the paper's
 * Table 7, the MRA device co-simulated along the paper's characterisation stroke (1.5 cm at
 * 2.5 Hz, 2.25 V), and a crash run of the 1-DoF integrated model at 35 km/h. The two builds must
 * print identical text. Exits 1 if any call fails. */
#include "mrcrash.h"

#include <math.h>
#include <stdio.h>

static int failed(int status, const char *what) {
  if (status == MRC_OK) return 0;
  fprintf(stderr, "dropin: %s failed: %s\n", what, mrc_strerror(status));
  return 1;
}

static int weighted_product(void) {
  const double table7[3 * 8] = {0.4407, 0.5666, 0.8185, 1.0703, 17.8851, 22.9952, 33.2153, 43.4354,
                                0.3637, 0.4665, 0.6722, 0.8779, 16.269,  20.9468, 30.3027, 39.6588,
                                1.2566, 1.6031, 2.2962, 2.9893, 4.7084,  6.1078,  8.907,   11.7063};
  const double weights[8] = {0.15, 0.15, 0.15, 0.15, 0.10, 0.10, 0.10, 0.10};
  double scores[3];
  int i;
  if (failed(mrc_wpm(3, 8, table7, weights, NULL, NULL, NULL, scores), "mrc_wpm")) return 1;
  for (i = 0; i < 3; ++i) printf("wpm score %d %.17g\n", i, scores[i]);
  return 0;
}

static int mra_cosimulation(void) {
  const double pi = 3.14159265358979323846, amplitude = 0.015, freq = 2.5, dt = 1e-3;
  mrc_mra *mra = NULL;
  double force = 0.0, energy = 0.0;
  int k, rc = 0;
  if (failed(mrc_mra_create(&mra, NULL), "mrc_mra_create")) return 1;
  rc |= failed(mrc_mra_set_voltage(mra, 2.25), "mrc_mra_set_voltage");
  rc |= failed(mrc_mra_reset(mra), "mrc_mra_reset");
  rc |= failed(mrc_mra_set_stroke(mra, 0.0, amplitude * 2.0 * pi * freq), "mrc_mra_set_stroke");
  for (k = 1; k <= 400 && rc == 0; ++k) { /* one cycle */
    const double t = k * dt, w = 2.0 * pi * freq;
    rc |= failed(mrc_mra_advance(mra, dt, amplitude * sin(w * t), amplitude * w * cos(w * t), &force),
                 "mrc_mra_advance");
    if (k % 40 == 0) printf("mra t %.17g force %.17g\n", t, force);
  }
  rc |= failed(mrc_mra_energy(mra, &energy), "mrc_mra_energy");
  if (rc == 0) printf("mra energy %.17g\n", energy);
  mrc_mra_free(mra);
  return rc;
}

static int crash_run(void) {
  const int model = MRC_MODEL_1DOF_INTEGRATED;
  mrc_model_options mo;
  mrc_sim_options so;
  mrc_net *net = NULL;
  mrc_result *res = NULL;
  int front = 0, mra = 0, rc = 0;
  double value = 0.0, time = 0.0;
  int64_t steps = 0;
  rc |= failed(mrc_model_options_init(&mo, sizeof mo), "mrc_model_options_init");
  rc |= failed(mrc_sim_options_init(&so, sizeof so), "mrc_sim_options_init");
  if (rc) return 1;
  so.t_end = 0.1;
  so.sample_dt = 0.0;
  if (failed(mrc_model_build(model, &mo, NULL, &net), "mrc_model_build")) return 1;
  rc |= failed(mrc_model_role_id(model, MRC_ROLE_FRONT, &front), "mrc_model_role_id");
  rc |= failed(mrc_model_role_id(model, MRC_ROLE_MRA, &mra), "mrc_model_role_id");
  if (rc == 0 && !failed(mrc_sim_run(net, &so, &res), "mrc_sim_run")) {
    rc |= failed(mrc_result_peak(res, MRC_PEAK_NODE_MAX_X, front, &value, &time), "mrc_result_peak");
    printf("crash max crush %.17g at %.17g\n", value, time);
    rc |= failed(mrc_result_peak(res, MRC_PEAK_NODE_MAX_ABS_A, front, &value, &time), "mrc_result_peak");
    printf("crash max deceleration %.17g at %.17g\n", value, time);
    rc |= failed(mrc_result_peak(res, MRC_PEAK_ELEM_MAX_ABS_F, mra, &value, &time), "mrc_result_peak");
    printf("crash max MRA force %.17g at %.17g\n", value, time);
    rc |= failed(mrc_result_stat(res, MRC_STAT_ACCEPTED, &steps), "mrc_result_stat");
    printf("crash accepted steps %lld\n", (long long)steps);
  } else {
    rc = 1;
  }
  mrc_result_free(res);
  mrc_net_free(net);
  return rc;
}

int main(void) {
  int rc = 0;
  printf("mrcrash %s\n", mrc_version_string());
  rc |= weighted_product();
  rc |= mra_cosimulation();
  rc |= crash_run();
  return rc ? 1 : 0;
}
