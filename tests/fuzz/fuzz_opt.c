/* fuzz_opt.c -- libFuzzer harness of the two small numerical services: the weighted product
 * method (mrc_wpm) on matrices, weights and senses from the input, and mrc_maximize on functions
 * the input picks (smooth unimodal, oscillating, flat, kinked, stepped, NaN or infinite on part of
 * the interval, a callback that stops the search) with intervals, starting points and tolerances
 * valid and not. Oracles for mrc_wpm: every status is documented; MRC_OK exactly when the inputs
 * are valid (sizes > 0, values finite and > 0, weights finite and >= 0, senses known); then every
 * normalized value is in [0, 1] (0 only by underflow) with a 1 in each criterion, weighted = normalized^weight and
 * score = the product of a row's weighted values. Oracles for mrc_maximize: every status is
 * documented; invalid arguments give MRC_ERR_VALUE without a call of g; g is never evaluated
 * outside [a, b] and never again after it asked to stop (MRC_ERR_CALLBACK); MRC_OK means no
 * evaluation was non-finite, t_max lies in [a, b], g(t_max) = g_max, g_max is at least every value
 * seen, and for a parabola the maximiser is found to the tolerance. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fuzz_common.h"

/* ---- mrc_wpm -------------------------------------------------------------------------------- */
#define WPM_MAX 5

static void wpm_case(fz_in *in) {
  const size_t m = fz_pick(in, WPM_MAX + 1), n = fz_pick(in, WPM_MAX + 1);
  double x[WPM_MAX * WPM_MAX], w[WPM_MAX], r[WPM_MAX * WPM_MAX], wt[WPM_MAX * WPM_MAX], sc[WPM_MAX];
  int sense[WPM_MAX], valid = m > 0 && n > 0, null_sense = (fz_u8(in) & 3u) == 0;
  const unsigned outs = fz_u8(in);
  size_t i, j;
  int rc;
  char line[1024];
  size_t len = 0;
  for (i = 0; i < m * n; i++) {
    x[i] = fz_real_log(in, 1e-3, 1e3);
    valid &= fz_finite(x[i]) && x[i] > 0.0;
  }
  for (j = 0; j < n; j++) {
    w[j] = fz_real(in, 0.0, 1.0);
    {
      const unsigned v = fz_pick(in, 10);
      sense[j] = v < 4 ? MRC_WPM_MINIMIZE : v < 8 ? MRC_WPM_MAXIMIZE : v == 8 ? 7 : -1;
    }
    valid &= fz_finite(w[j]) && w[j] >= 0.0;
    if (!null_sense) valid &= sense[j] == MRC_WPM_MINIMIZE || sense[j] == MRC_WPM_MAXIMIZE;
  }
  line[0] = '\0';
  for (i = 0; i < m * n && len < sizeof line - 40; i++)
    len += (size_t)snprintf(line + len, sizeof line - len, "%s%s", i ? ", " : "", fz_d(x[i]));
  fz_call("{ static const double xs[] = {%s}; memcpy(x, xs, sizeof xs); }", m * n > 0 ? line : "0");
  len = 0;
  line[0] = '\0';
  for (j = 0; j < n; j++)
    len += (size_t)snprintf(line + len, sizeof line - len, "w[%zu] = %s; sense[%zu] = %d; ", j, fz_d(w[j]), j, sense[j]);
  fz_call("%s", line);
  for (i = 0; i < m * n; i++) r[i] = wt[i] = NAN;
  for (i = 0; i < m; i++) sc[i] = NAN;
  rc = mrc_wpm(m, n, x, w, null_sense ? NULL : sense, (outs & 1u) ? r : NULL, (outs & 2u) ? wt : NULL,
               (outs & 4u) ? sc : NULL);
  fz_call("mrc_wpm(%zu, %zu, x, w, %s, %s, %s, %s); /* -> %s */", m, n, null_sense ? "NULL" : "sense",
          (outs & 1u) ? "r" : "NULL", (outs & 2u) ? "wt" : "NULL", (outs & 4u) ? "sc" : "NULL", fz_rc(rc));
  fz_check_status(rc, "mrc_wpm");
  if ((rc == MRC_OK) != (valid != 0))
    fz_fail("wpm_valid", "mrc_wpm -> %s on %s inputs", fz_rc(rc), valid ? "valid" : "invalid");
  if (rc != MRC_OK) return;
  /* recompute what was not asked for, so that the relations can be checked */
  if (!(outs & 7u)) return;
  (void)mrc_wpm(m, n, x, w, null_sense ? NULL : sense, r, wt, sc);
  for (j = 0; j < n; j++) {
    double top = 0.0;
    for (i = 0; i < m; i++) {
      const double rij = r[i * n + j], wij = wt[i * n + j];
      /* the ratio of two valid values may underflow to 0 (1e-300 / 1e300): [0, 1] */
      if (!(rij >= 0.0 && rij <= 1.0)) fz_fail("wpm_range", "normalized[%zu][%zu] = %s outside [0, 1]", i, j, fz_d(rij));
      if (rij > top) top = rij;
      if (!(fabs(wij - pow(rij, w[j])) <= 4.0 * DBL_EPSILON * fabs(pow(rij, w[j])) + DBL_MIN))
        fz_fail("wpm_weighted", "weighted[%zu][%zu] = %s, normalized^weight = %s", i, j, fz_d(wij), fz_d(pow(rij, w[j])));
    }
    if (top != 1.0) fz_fail("wpm_range", "criterion %zu: the best normalized value is %s, not 1", j, fz_d(top));
  }
  for (i = 0; i < m; i++) {
    double p = 1.0;
    for (j = 0; j < n; j++) p *= wt[i * n + j];
    if (!(fabs(sc[i] - p) <= 8.0 * DBL_EPSILON * p + DBL_MIN))
      fz_fail("wpm_score", "score[%zu] = %s, product of its weighted values %s", i, fz_d(sc[i]), fz_d(p));
  }
}

/* ---- mrc_maximize --------------------------------------------------------------------------- */
typedef struct fn {
  int family;
  double c, s, k, split;
  int bad_side; /* which side of split is bad: 0 left, 1 right */
  double bad;   /* the bad value (NaN, inf, -inf) */
  int stop_after; /* 0 never; else return 1 at this call */
  double a, b;
  int calls, stopped, outside, nonfinite;
  double seen_max, first_outside;
} fn;

static double fn_value(const fn *f, double t) {
  switch (f->family) {
  case 0: return f->k - f->s * (t - f->c) * (t - f->c);
  case 1: return f->k * t * t * t - f->s * t + f->c;
  case 2: return sin(f->s * t + f->c);
  case 3: return ((t < f->split) == (f->bad_side == 0)) ? f->bad : f->k + f->s * t;
  case 4: return -fabs(t - f->c);
  case 5: return f->k;
  case 6: return t < f->c ? 0.0 : 1.0;
  default: return ((t < f->split) == (f->bad_side == 0)) ? f->bad : f->k - f->s * (t - f->c) * (t - f->c);
  }
}

static int g(double t, double *value, void *user) {
  fn *f = (fn *)user;
  f->calls++;
  if (f->stopped) f->stopped++; /* called again after asking to stop */
  if (!(t >= f->a && t <= f->b)) {
    if (!f->outside) f->first_outside = t;
    f->outside++;
  }
  *value = fn_value(f, t);
  if (!fz_finite(*value)) f->nonfinite++;
  else if (*value > f->seen_max) f->seen_max = *value;
  if (f->stop_after > 0 && f->calls == f->stop_after) {
    f->stopped = 1;
    return 1;
  }
  return 0;
}

static void trace_fn(const fn *f, int id) {
  const char *bad = f->bad_side ? ">=" : "<";
  switch (f->family) {
  case 0: fz_def("static double G%d(double t) { return %s - %s * (t - %s) * (t - %s); }", id, fz_d(f->k), fz_d(f->s), fz_d(f->c), fz_d(f->c)); break;
  case 1: fz_def("static double G%d(double t) { return %s * t * t * t - %s * t + %s; }", id, fz_d(f->k), fz_d(f->s), fz_d(f->c)); break;
  case 2: fz_def("static double G%d(double t) { return sin(%s * t + %s); }", id, fz_d(f->s), fz_d(f->c)); break;
  case 3:
    fz_def("static double G%d(double t) { return t %s %s ? %s : %s + %s * t; }", id, bad, fz_d(f->split), fz_d(f->bad),
           fz_d(f->k), fz_d(f->s));
    break;
  case 4: fz_def("static double G%d(double t) { return -fabs(t - %s); }", id, fz_d(f->c)); break;
  case 5: fz_def("static double G%d(double t) { (void)t; return %s; }", id, fz_d(f->k)); break;
  case 6: fz_def("static double G%d(double t) { return t < %s ? 0.0 : 1.0; }", id, fz_d(f->c)); break;
  default:
    fz_def("static double G%d(double t) { return t %s %s ? %s : %s - %s * (t - %s) * (t - %s); }", id, bad,
           fz_d(f->split), fz_d(f->bad), fz_d(f->k), fz_d(f->s), fz_d(f->c), fz_d(f->c));
    break;
  }
  if (f->stop_after > 0)
    fz_def("static int g%d(double t, double *value, void *user) { static int calls; (void)user; *value = G%d(t); return ++calls == %d; }",
           id, id, f->stop_after);
  else
    fz_def("static int g%d(double t, double *value, void *user) { (void)user; *value = G%d(t); return 0; }", id, id);
}

static void maximize_case(fz_in *in, int id) {
  static const double bads[3] = {NAN, INFINITY, -INFINITY};
  fn f;
  double a, b, x0, tol, t_max = NAN, g_max = NAN;
  int rc, valid;
  memset(&f, 0, sizeof f);
  f.family = (int)fz_pick(in, 8);
  f.c = fz_real(in, -2.0, 2.0);
  f.s = fz_real_log(in, 1e-3, 1e3);
  f.k = fz_real(in, -10.0, 10.0);
  f.split = fz_real(in, -2.0, 2.0);
  f.bad_side = (int)(fz_u8(in) & 1u);
  f.bad = bads[fz_pick(in, 3)];
  f.stop_after = (fz_u8(in) & 7u) == 0 ? 1 + (int)fz_pick(in, 30) : 0;
  a = fz_real(in, -2.0, 2.0);
  b = a + fz_real(in, 0.0, 3.0);
  if ((fz_u8(in) & 15u) == 0) b = a - 1.0;
  {
    const unsigned sel = fz_u8(in);
    x0 = sel < 200 ? a + (b - a) * fz_lin(in, 0.0, 1.0) : sel < 220 ? a : sel < 240 ? b : fz_real(in, -4.0, 4.0);
  }
  tol = fz_real_log(in, 1e-12, 1e-1);
  f.a = a;
  f.b = b;
  f.seen_max = -INFINITY;
  trace_fn(&f, id);
  valid = fz_finite(a) && fz_finite(b) && fz_finite(x0) && fz_finite(tol) && a <= b && x0 >= a && x0 <= b && tol > 0.0;
  rc = mrc_maximize(g, &f, a, b, x0, tol, &t_max, &g_max);
  fz_call("mrc_maximize(g%d, NULL, %s, %s, %s, %s, &t_max, &g_max); /* -> %s, t_max %s, g_max %s, %d calls */", id, fz_d(a),
          fz_d(b), fz_d(x0), fz_d(tol), fz_rc(rc), fz_d(t_max), fz_d(g_max), f.calls);
  fz_check_status(rc, "mrc_maximize");
  if (!valid) {
    if (rc != MRC_ERR_VALUE || f.calls != 0)
      fz_fail("maximize_args", "invalid arguments -> %s after %d calls of g, expected MRC_ERR_VALUE and none", fz_rc(rc),
              f.calls);
    return;
  }
  if (f.outside)
    fz_fail("maximize_outside", "g evaluated %d times outside [%s, %s], first at t = %s", f.outside, fz_d(a), fz_d(b),
            fz_d(f.first_outside));
  if (f.stopped > 1) fz_fail("maximize_stop", "g called %d more times after it asked to stop", f.stopped - 1);
  if (f.stopped && rc != MRC_ERR_CALLBACK) fz_fail("maximize_stop", "g asked to stop; mrc_maximize -> %s", fz_rc(rc));
  if (f.calls > 260) fz_fail("maximize_calls", "%d evaluations of g", f.calls);
  if (rc != MRC_OK) return;
  if (f.nonfinite) {
    fz_fail("maximize_nonfinite", "MRC_OK with g_max = %s though %d evaluations of g were not finite", fz_d(g_max),
            f.nonfinite);
    return; /* what follows presumes a finite g */
  }
  if (!fz_finite(g_max) || !(t_max >= a && t_max <= b))
    fz_fail("maximize_nonfinite", "MRC_OK with t_max = %s, g_max = %s on [%s, %s]", fz_d(t_max), fz_d(g_max), fz_d(a), fz_d(b));
  if (fn_value(&f, t_max) != g_max)
    fz_fail("maximize_value", "g(t_max = %s) = %s, reported g_max %s", fz_d(t_max), fz_d(fn_value(&f, t_max)), fz_d(g_max));
  if (g_max < f.seen_max)
    fz_fail("maximize_best", "g_max = %s below a value seen during the search, %s", fz_d(g_max), fz_d(f.seen_max));
  /* a vertex far from [a, b] leaves g flat to rounding across it: no maximiser to find */
  if (f.family == 0 && f.s > 0.0 && fz_finite(f.s) && fabs(f.c) <= 10.0 && fz_finite(f.k)) {
    /* the parabola's maximiser, clamped to [a, b]; near it g is flat to rounding over
     * sqrt(eps (|k| + s (b - a)^2) / s), so that is the resolution beside tol */
    const double want = f.c < a ? a : f.c > b ? b : f.c;
    const double flat = sqrt(8.0 * DBL_EPSILON * (fabs(f.k) + f.s * (b - a) * (b - a) + 1.0) / f.s);
    if (!(fabs(t_max - want) <= 4.0 * tol + flat + 1e-14 * (fabs(a) + fabs(b))))
      fz_fail("maximize_accuracy", "parabola with vertex %s on [%s, %s]: t_max = %s (tol %s)", fz_d(f.c), fz_d(a), fz_d(b),
              fz_d(t_max), fz_d(tol));
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  fz_in in;
  int cases = 0;
  fz_in_init(&in, data, size);
  fz_trace_reset("fuzz_opt");
  fz_call("double x[%d], w[%d], r[%d], wt[%d], sc[%d], t_max, g_max; int sense[%d];", WPM_MAX * WPM_MAX, WPM_MAX,
          WPM_MAX * WPM_MAX, WPM_MAX * WPM_MAX, WPM_MAX, WPM_MAX);
  while (fz_more(&in) && cases++ < 8) {
    if (fz_u8(&in) & 1u)
      maximize_case(&in, cases);
    else
      wpm_case(&in);
  }
  fz_trace_done();
  return 0;
}
