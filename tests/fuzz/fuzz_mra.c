/* fuzz_mra.c -- libFuzzer harness of the MRA device (mrc_mra_*): the input is a short program of
 * parameter and voltage settings, states, model-exchange evaluations (affine, force, derivs),
 * stroke settings and co-simulation advances. After every call the oracles check that the status
 * is a documented one; that a failed call left the device exactly as it was (parameters, voltage,
 * state, time, stroke, energy, interpolation); that a parameter is accepted exactly when the
 * documented bounds say so and reads back as set; that evaluations returning MRC_OK give finite
 * numbers with c >= 0 and F = f0 + c*ddot; that an advance moves time by dt and stores the stroke;
 * and that the state the device holds can always be set again (mrc_mra_get_state ->
 * mrc_mra_set_state). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fuzz_common.h"

#define SNAP_SIZE (MRC_MRA_PARAM_COUNT + 10)

static void snapshot(const mrc_mra *m, double *s) {
  int k, interp = -1;
  for (k = 0; k < MRC_MRA_PARAM_COUNT; k++) (void)mrc_mra_get(m, k, &s[k]);
  s += MRC_MRA_PARAM_COUNT;
  (void)mrc_mra_get_voltage(m, &s[0]);
  (void)mrc_mra_get_state(m, &s[1]);
  (void)mrc_mra_time(m, &s[4]);
  (void)mrc_mra_energy(m, &s[5]);
  (void)mrc_mra_get_stroke(m, &s[6], &s[7]);
  (void)mrc_mra_get_interp(m, &interp);
  s[8] = (double)interp;
  s[9] = 0.0;
}

/* What mrc_mra_set must answer, from the documented bounds (and c0a + c1a > 0). */
static int expected_set(const mrc_mra *m, int key, double v) {
  double lo, hi, other = 0.0;
  if (mrc_mra_param_bounds(key, &lo, &hi) != MRC_OK) return MRC_ERR_KEY;
  if (!fz_finite(v) || v < lo || v > hi) return MRC_ERR_VALUE;
  if (key == MRC_MRA_ETA && !(v > 0.0)) return MRC_ERR_VALUE;
  if (key == MRC_MRA_C0A || key == MRC_MRA_C1A) {
    (void)mrc_mra_get(m, key == MRC_MRA_C0A ? MRC_MRA_C1A : MRC_MRA_C0A, &other);
    if (!(v + other > 0.0)) return MRC_ERR_VALUE;
  }
  return MRC_OK;
}

/* A parameter value near the key's default, sometimes anything. */
static double param_value(fz_in *in, int key) {
  double def = 1.0;
  if (mrc_mra_param_default(key, &def) != MRC_OK || def == 0.0) def = 1.0;
  return key == MRC_MRA_N ? fz_real(in, 1.0, 4.0) : fz_real(in, 0.0, 3.0 * fabs(def)) * (def < 0.0 ? -1.0 : 1.0);
}

static void read_state(fz_in *in, double *s) {
  s[0] = fz_real(in, -0.2, 0.2);
  s[1] = fz_real(in, -7e-3, 7e-3);
  s[2] = fz_real(in, 0.0, 5.0);
}

static const char *state_src(const double *s) { return s == NULL ? "NULL" : "st"; }

static void trace_state(const double *s) {
  if (s != NULL) fz_call("st[0] = %s; st[1] = %s; st[2] = %s;", fz_d(s[0]), fz_d(s[1]), fz_d(s[2]));
}

/* The state the device holds must be accepted back unchanged. */
static void check_roundtrip(mrc_mra *m) {
  double s[3], before[SNAP_SIZE], after[SNAP_SIZE];
  int rc;
  snapshot(m, before);
  (void)mrc_mra_get_state(m, s);
  rc = mrc_mra_set_state(m, s);
  fz_check_status(rc, "mrc_mra_set_state");
  if (rc != MRC_OK) {
    fz_call("mrc_mra_get_state(m, st); mrc_mra_set_state(m, st); /* -> %s */", fz_rc(rc));
    fz_fail("state_roundtrip", "the device's own state (y, z, u) = (%s, %s, %s) is refused by mrc_mra_set_state: %s",
            fz_d(s[0]), fz_d(s[1]), fz_d(s[2]), mrc_mra_errmsg(m));
  }
  snapshot(m, after);
  fz_check_same(before, after, SNAP_SIZE, "state_roundtrip", "setting the state just read");
}

static void check_eval(const mrc_mra *m, const double *state, double d, double ddot) {
  double f0 = NAN, c = NAN, f = NAN, ds[3];
  int r1 = mrc_mra_affine(m, state, d, &f0, &c);
  int r2 = mrc_mra_force(m, state, d, ddot, &f);
  int r3 = mrc_mra_derivs(m, state, d, ddot, ds);
  trace_state(state);
  fz_call("mrc_mra_affine(m, %s, %s, &f0, &cc); /* -> %s, f0 %s, c %s */", state_src(state), fz_d(d), fz_rc(r1),
          fz_d(f0), fz_d(c));
  fz_call("mrc_mra_force(m, %s, %s, %s, &f); /* -> %s, f %s */", state_src(state), fz_d(d), fz_d(ddot), fz_rc(r2),
          fz_d(f));
  fz_call("mrc_mra_derivs(m, %s, %s, %s, ds); /* -> %s */", state_src(state), fz_d(d), fz_d(ddot), fz_rc(r3));
  fz_check_status(r1, "mrc_mra_affine");
  fz_check_status(r2, "mrc_mra_force");
  fz_check_status(r3, "mrc_mra_derivs");
  if (r1 == MRC_OK) {
    if (!fz_finite(f0) || !fz_finite(c)) fz_fail("eval_finite", "mrc_mra_affine OK with f0 = %s, c = %s", fz_d(f0), fz_d(c));
    if (!(c >= 0.0)) fz_fail("affine_c", "mrc_mra_affine gives c = %s < 0", fz_d(c));
  }
  if (r2 == MRC_OK && !fz_finite(f)) fz_fail("eval_finite", "mrc_mra_force OK with F = %s", fz_d(f));
  if (r3 == MRC_OK) fz_check_finite(ds, 3, "eval_finite", "mrc_mra_derivs dstate");
  if (r1 == MRC_OK && r2 == MRC_OK && fz_finite(f)) {
    const double want = f0 + c * ddot, scale = fabs(f0) + fabs(c * ddot);
    if (!(fabs(f - want) <= 1e-12 * scale + 1e-300))
      fz_fail("force_affine", "F = %s but f0 + c*ddot = %s", fz_d(f), fz_d(want));
  }
  /* force is OK exactly when affine is and f0 + c*ddot stays finite (F itself may overflow) */
  if (fz_finite(ddot) && (r2 == MRC_OK) != (r1 == MRC_OK && fz_finite(f0 + c * ddot)))
    fz_fail("eval_agree", "mrc_mra_affine -> %s (f0 + c*ddot = %s) but mrc_mra_force -> %s on the same state and stroke",
            fz_rc(r1), fz_d(f0 + c * ddot), fz_rc(r2));
}

static void do_advance(mrc_mra *m, double dt, double d, double ddot, int want_force) {
  double before[SNAP_SIZE], after[SNAP_SIZE], f = NAN;
  int rc;
  double cpu0;
  snapshot(m, before);
  cpu0 = fz_cpu();
  rc = mrc_mra_advance(m, dt, d, ddot, want_force ? &f : NULL);
  fz_call("mrc_mra_advance(m, %s, %s, %s, %s); /* -> %s, F %s */", fz_d(dt), fz_d(d), fz_d(ddot),
          want_force ? "&f" : "NULL", fz_rc(rc), fz_d(f));
  fz_check_status(rc, "mrc_mra_advance");
  fz_check_time(cpu0, "mrc_mra_advance");
  snapshot(m, after);
  if (rc != MRC_OK) {
    fz_check_same(before, after, SNAP_SIZE, "unchanged_on_failure", "mrc_mra_advance");
    return;
  }
  if (want_force && !fz_finite(f)) fz_fail("advance_finite", "mrc_mra_advance OK with F = %s", fz_d(f));
  fz_check_finite(after + MRC_MRA_PARAM_COUNT + 1, 5, "advance_finite", "state, time and energy after mrc_mra_advance");
  {
    const double t0 = before[MRC_MRA_PARAM_COUNT + 4], t1 = after[MRC_MRA_PARAM_COUNT + 4];
    if (!(fabs(t1 - (t0 + dt)) <= 4e-16 * (fabs(t0) + dt)))
      fz_fail("advance_time", "time %s + dt %s gave %s", fz_d(t0), fz_d(dt), fz_d(t1));
  }
  if (after[MRC_MRA_PARAM_COUNT + 6] != d || after[MRC_MRA_PARAM_COUNT + 7] != ddot)
    fz_fail("advance_stroke", "stroke after the step (%s, %s), asked (%s, %s)", fz_d(after[MRC_MRA_PARAM_COUNT + 6]),
            fz_d(after[MRC_MRA_PARAM_COUNT + 7]), fz_d(d), fz_d(ddot));
}

/* One decoded call; returns 0 when the device is gone (never: every op keeps it). */
static void one_op(fz_in *in, mrc_mra *m) {
  double before[SNAP_SIZE], after[SNAP_SIZE];
  const unsigned op = fz_pick(in, 15);
  int rc = MRC_OK, checked = 0;
  snapshot(m, before);
  switch (op) {
  case 0: {
    const int key = (int)fz_pick(in, MRC_MRA_PARAM_COUNT + 2) - 1;
    const double v = param_value(in, key);
    const int want = expected_set(m, key, v);
    double back = NAN;
    rc = mrc_mra_set(m, key, v);
    fz_call("mrc_mra_set(m, %d, %s); /* -> %s */", key, fz_d(v), fz_rc(rc));
    fz_check_status(rc, "mrc_mra_set");
    if (rc != want) fz_fail("param_bounds", "mrc_mra_set(key %d, %s) -> %s, the documented bounds say %s", key, fz_d(v),
                            fz_rc(rc), fz_rc(want));
    if (rc == MRC_OK && (mrc_mra_get(m, key, &back) != MRC_OK || back != v))
      fz_fail("param_readback", "parameter %d set to %s reads back %s", key, fz_d(v), fz_d(back));
    break;
  }
  case 1: {
    const double v = fz_real(in, 0.0, 5.0);
    double back = NAN;
    rc = mrc_mra_set_voltage(m, v);
    fz_call("mrc_mra_set_voltage(m, %s); /* -> %s */", fz_d(v), fz_rc(rc));
    fz_check_status(rc, "mrc_mra_set_voltage");
    if ((rc == MRC_OK) != (fz_finite(v) && v >= 0.0))
      fz_fail("voltage_bounds", "mrc_mra_set_voltage(%s) -> %s", fz_d(v), fz_rc(rc));
    if (rc == MRC_OK && (mrc_mra_get_voltage(m, &back) != MRC_OK || back != v))
      fz_fail("param_readback", "voltage set to %s reads back %s", fz_d(v), fz_d(back));
    break;
  }
  case 2: {
    double s[3], back[3];
    read_state(in, s);
    rc = mrc_mra_set_state(m, s);
    trace_state(s);
    fz_call("mrc_mra_set_state(m, st); /* -> %s */", fz_rc(rc));
    fz_check_status(rc, "mrc_mra_set_state");
    if (rc == MRC_OK) {
      (void)mrc_mra_get_state(m, back);
      fz_check_same(s, back, 3, "param_readback", "state set then read");
    }
    break;
  }
  case 3: {
    double v = 0.0;
    rc = mrc_mra_reset(m);
    fz_call("mrc_mra_reset(m); /* -> %s */", fz_rc(rc));
    fz_check_status(rc, "mrc_mra_reset");
    snapshot(m, after);
    (void)mrc_mra_get_voltage(m, &v);
    {
      const double *s = after + MRC_MRA_PARAM_COUNT;
      if (s[1] != 0.0 || s[2] != 0.0 || s[3] != v || s[4] != 0.0 || s[5] != 0.0 || s[6] != 0.0 || s[7] != 0.0)
        fz_fail("reset", "after reset (y, z, u) = (%s, %s, %s), t %s, energy %s, stroke (%s, %s)", fz_d(s[1]),
                fz_d(s[2]), fz_d(s[3]), fz_d(s[4]), fz_d(s[5]), fz_d(s[6]), fz_d(s[7]));
    }
    checked = 1;
    break;
  }
  case 4: case 5: {
    double s[3];
    const int own = fz_u8(in) & 1;
    double d, ddot;
    if (!own) read_state(in, s);
    d = fz_real(in, -0.3, 0.3);
    ddot = fz_real(in, -20.0, 20.0);
    check_eval(m, own ? NULL : s, d, ddot);
    checked = 1;
    break;
  }
  case 6: {
    const int interp = (int)fz_pick(in, 4) - 1;
    rc = mrc_mra_set_interp(m, interp);
    fz_call("mrc_mra_set_interp(m, %d); /* -> %s */", interp, fz_rc(rc));
    fz_check_status(rc, "mrc_mra_set_interp");
    break;
  }
  case 7: {
    const double d = fz_real(in, -0.3, 0.3), ddot = fz_real(in, -20.0, 20.0);
    rc = mrc_mra_set_stroke(m, d, ddot);
    fz_call("mrc_mra_set_stroke(m, %s, %s); /* -> %s */", fz_d(d), fz_d(ddot), fz_rc(rc));
    fz_check_status(rc, "mrc_mra_set_stroke");
    break;
  }
  case 8: case 9: case 10: {
    const double dt = fz_real_log(in, 1e-7, 0.05);
    const double d = fz_real(in, -0.3, 0.3), ddot = fz_real(in, -20.0, 20.0);
    do_advance(m, dt, d, ddot, fz_u8(in) & 1);
    checked = 1;
    break;
  }
  case 11: { /* exact values, for hand-written inputs */
    const double dt = fz_raw(in), d = fz_raw(in), ddot = fz_raw(in);
    do_advance(m, dt, d, ddot, 1);
    checked = 1;
    break;
  }
  case 12: {
    mrc_mra *c = NULL;
    double sc[SNAP_SIZE];
    rc = mrc_mra_clone(m, &c, NULL);
    fz_call("mrc_mra_clone(m, &cl, NULL); /* -> %s */ mrc_mra_free(cl);", fz_rc(rc));
    fz_check_status(rc, "mrc_mra_clone");
    if (rc == MRC_OK) {
      snapshot(c, sc);
      fz_check_same(before, sc, SNAP_SIZE, "clone", "clone differs from its original");
      check_roundtrip(c);
    }
    mrc_mra_free(c);
    break;
  }
  case 13: {
    const int key = (int)fz_pick(in, MRC_STAT_COUNT + 2) - 1;
    int64_t v = -1;
    rc = mrc_mra_stat(m, key, &v);
    fz_call("mrc_mra_stat(m, %d, &n); /* -> %s */", key, fz_rc(rc));
    fz_check_status(rc, "mrc_mra_stat");
    if (rc == MRC_OK && v < 0) fz_fail("stat", "statistic %d = %lld < 0", key, (long long)v);
    break;
  }
  default: {
    const int key = (int)fz_pick(in, MRC_MRA_PARAM_COUNT + 2) - 1;
    double v = NAN;
    rc = mrc_mra_get(m, key, &v);
    fz_call("mrc_mra_get(m, %d, &v); /* -> %s, %s */", key, fz_rc(rc), fz_d(v));
    fz_check_status(rc, "mrc_mra_get");
    if ((rc == MRC_OK) != (key >= 0 && key < MRC_MRA_PARAM_COUNT)) fz_fail("key", "mrc_mra_get(key %d) -> %s", key, fz_rc(rc));
    break;
  }
  }
  if (!checked && rc != MRC_OK) {
    snapshot(m, after);
    fz_check_same(before, after, SNAP_SIZE, "unchanged_on_failure", "the failed call");
    if (mrc_mra_errmsg(m)[0] == '\0') fz_fail("errmsg", "a call failed with %s and left no message", fz_rc(rc));
  }
  check_roundtrip(m);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  fz_in in;
  mrc_mra *m = NULL;
  int ops = 0, rc;
  fz_in_init(&in, data, size);
  fz_trace_reset("fuzz_mra");
  fz_call("mrc_mra *m = NULL, *cl = NULL; double st[3], f0, cc, f, ds[3], v; int64_t n;");
  rc = mrc_mra_create(&m, NULL);
  fz_call("mrc_mra_create(&m, NULL); /* -> %s */", fz_rc(rc));
  if (rc != MRC_OK) return 0;
  while (fz_more(&in) && ops++ < 48) one_op(&in, m);
  fz_call("mrc_mra_free(m);");
  mrc_mra_free(m);
  fz_trace_done();
  return 0;
}
