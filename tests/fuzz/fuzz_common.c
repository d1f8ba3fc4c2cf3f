/* fuzz_common.c -- the input reader, the C-call trace and the shared oracle checks of the fuzz
 * harnesses (see fuzz_common.h). The trace is a pair of fixed buffers, so recording a call never
 * allocates and an input that makes many calls only loses the tail of its listing. */
#include "fuzz_common.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ---- reading the input ------------------------------------------------------------------------ */
void fz_in_init(fz_in *in, const uint8_t *data, size_t size) {
  in->p = data;
  in->n = size;
  in->pos = 0;
}

int fz_more(const fz_in *in) { return in->pos < in->n; }

unsigned fz_u8(fz_in *in) { return in->pos < in->n ? in->p[in->pos++] : 0u; }

unsigned fz_u16(fz_in *in) {
  const unsigned hi = fz_u8(in);
  return (hi << 8) | fz_u8(in);
}

unsigned fz_pick(fz_in *in, unsigned n) { return n == 0 ? 0 : fz_u8(in) % n; }

double fz_lin(fz_in *in, double lo, double hi) { return lo + (hi - lo) * ((double)fz_u16(in) / 65535.0); }

double fz_log10(fz_in *in, double lo, double hi) {
  return pow(10.0, fz_lin(in, log10(lo), log10(hi)));
}

double fz_raw(fz_in *in) {
  uint8_t b[8];
  double x;
  size_t i;
  for (i = 0; i < 8; i++) b[i] = (uint8_t)fz_u8(in);
  memcpy(&x, b, sizeof x);
  return x;
}

static double awkward(fz_in *in, double lo, double hi) {
  switch (fz_pick(in, 16)) {
  case 0: return NAN;
  case 1: return INFINITY;
  case 2: return -INFINITY;
  case 3: return 0.0;
  case 4: return -0.0;
  case 5: return -1.0;
  case 6: return 1e300;
  case 7: return -1e300;
  case 8: return 1e-300;
  case 9: return DBL_MAX;
  case 10: return DBL_MIN * 0.5; /* subnormal */
  case 11: return -fz_lin(in, lo, hi);
  case 12: return hi * 1e6;
  case 13: return lo;
  case 14: return hi;
  default: return fz_raw(in);
  }
}

double fz_real(fz_in *in, double lo, double hi) {
  const unsigned sel = fz_u8(in);
  return sel < 224 ? fz_lin(in, lo, hi) : awkward(in, lo, hi);
}

double fz_real_log(fz_in *in, double lo, double hi) {
  const unsigned sel = fz_u8(in);
  return sel < 224 ? fz_log10(in, lo, hi) : awkward(in, lo, hi);
}

int fz_id(fz_in *in, int count) {
  const unsigned sel = fz_u8(in);
  if (sel < 232) return count > 0 ? (int)(sel % (unsigned)count) : 0;
  switch (sel & 3u) {
  case 0: return -1;
  case 1: return count;
  case 2: return count + 1000;
  default: return -2147483647 - 1;
  }
}

/* ---- the trace ------------------------------------------------------------------------------ */
#define FZ_TRACE_CAP (1u << 18)
static char trace_body[FZ_TRACE_CAP], trace_defs[FZ_TRACE_CAP / 4];
static size_t body_len, defs_len;
static const char *trace_harness = "";

/* With MRC_FUZZ_PRINT set every line is also written as it is recorded, so that an input which
 * crashes or hangs shows the calls up to that point. */
static int print_mode(void) {
  static int mode = -1;
  if (mode < 0) {
    const char *p = getenv("MRC_FUZZ_PRINT");
    mode = p != NULL && p[0] != '\0' && p[0] != '0';
  }
  return mode;
}

void fz_trace_reset(const char *harness) {
  if (print_mode()) fprintf(stderr, "/* ---- %s input: the calls it runs, as C ---- */\n", harness);
  body_len = defs_len = 0;
  trace_body[0] = trace_defs[0] = '\0';
  trace_harness = harness;
}

static void append(char *buf, size_t cap, size_t *len, const char *indent, const char *fmt, va_list ap) {
  int k;
  if (*len + 2 >= cap) return;
  k = snprintf(buf + *len, cap - *len, "%s", indent);
  if (k > 0) *len += (size_t)k < cap - *len ? (size_t)k : cap - *len - 1;
  k = vsnprintf(buf + *len, cap - *len, fmt, ap);
  if (k > 0) *len += (size_t)k < cap - *len ? (size_t)k : cap - *len - 1;
  if (*len + 1 < cap) {
    buf[(*len)++] = '\n';
    buf[*len] = '\0';
  }
}

static void stream(const char *indent, const char *fmt, va_list ap) {
  fputs(indent, stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
}

void fz_call(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  append(trace_body, sizeof trace_body, &body_len, "  ", fmt, ap);
  va_end(ap);
  if (print_mode()) {
    va_start(ap, fmt);
    stream("  ", fmt, ap);
    va_end(ap);
  }
}

void fz_def(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  append(trace_defs, sizeof trace_defs, &defs_len, "", fmt, ap);
  va_end(ap);
  if (print_mode()) {
    va_start(ap, fmt);
    stream("", fmt, ap);
    va_end(ap);
  }
}

const char *fz_d(double x) {
  static char ring[16][40];
  static unsigned next;
  char *s = ring[next++ % 16];
  if (isnan(x))
    snprintf(s, 40, "NAN");
  else if (isinf(x))
    snprintf(s, 40, x > 0 ? "INFINITY" : "-INFINITY");
  else if (x == 0.0 && signbit(x))
    snprintf(s, 40, "-0.0");
  else
    snprintf(s, 40, "%.17g", x);
  return s;
}

const char *fz_rc(int rc) {
  static char buf[4][24];
  static unsigned next;
  const char *name = mrc_status_name(rc);
  char *s;
  if (name != NULL) return name;
  s = buf[next++ % 4];
  snprintf(s, sizeof buf[0], "%d", rc);
  return s;
}

static void trace_print(void) {
  fprintf(stderr,
          "/* ---- %s input as C (link with -lmrcrash -lm) ---- */\n"
          "#include <math.h>\n#include <stdio.h>\n#include \"mrcrash.h\"\n%s"
          "int main(void) {\n%s  return 0;\n}\n/* ---- end ---- */\n",
          trace_harness, trace_defs, trace_body);
}

void fz_trace_done(void) {
  if (print_mode()) fprintf(stderr, "/* ---- end of the %s input ---- */\n", trace_harness);
}

/* ---- oracles -------------------------------------------------------------------------------- */
static int ignored(const char *id) {
  const char *list = getenv("MRC_FUZZ_IGNORE");
  const size_t n = strlen(id);
  while (list != NULL && *list != '\0') {
    const char *end = strchr(list, ',');
    const size_t k = end ? (size_t)(end - list) : strlen(list);
    if (k == n && strncmp(list, id, n) == 0) return 1;
    list = end ? end + 1 : NULL;
  }
  return 0;
}

void fz_fail(const char *id, const char *fmt, ...) {
  va_list ap;
  if (ignored(id)) {
    static int shown;
    if (shown++ < 3) fprintf(stderr, "ORACLE %s violated (not stopping: MRC_FUZZ_IGNORE)\n", id);
    return;
  }
  if (!print_mode()) trace_print();
  fprintf(stderr, "ORACLE %s violated: ", id);
  va_start(ap, fmt);
  vfprintf(stderr, fmt, ap);
  va_end(ap);
  fprintf(stderr, "\n");
  fflush(stderr);
  abort();
}

void fz_check_status(int rc, const char *call) {
  switch (rc) {
#define FZ_STATUS_CASE_(name, value, text) case name:
    MRC_STATUS_MAP(FZ_STATUS_CASE_)
#undef FZ_STATUS_CASE_
    return;
  default:
    fz_fail("status", "%s returned %d, which is not in MRC_STATUS_MAP", call, rc);
  }
}

double fz_cpu(void) { return (double)clock() / (double)CLOCKS_PER_SEC; }

void fz_check_time(double start, const char *call) {
  const double used = fz_cpu() - start;
  if (used > FZ_SLOW_CALL_S) fz_fail("slow_call", "%s took %.2f s of processor time", call, used);
}

int fz_finite(double x) { return !isnan(x) && !isinf(x); }

void fz_check_finite(const double *x, size_t n, const char *id, const char *what) {
  size_t i;
  for (i = 0; i < n; i++)
    if (!fz_finite(x[i])) {
      fz_fail(id, "%s[%zu] = %s is not finite after MRC_OK", what, i, fz_d(x[i]));
      return;
    }
}

void fz_check_same(const double *before, const double *after, size_t n, const char *id, const char *what) {
  size_t i;
  for (i = 0; i < n; i++)
    if (memcmp(&before[i], &after[i], sizeof(double)) != 0) {
      fz_fail(id, "%s: value %zu changed from %s to %s by a call that failed", what, i, fz_d(before[i]),
              fz_d(after[i]));
      return;
    }
}
