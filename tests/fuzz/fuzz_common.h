/* fuzz_common.h -- what every fuzz harness of mrcrash shares: a reader that turns the fuzzer's
 * bytes into bounded integers, ids and doubles (ordinary values most of the time, the awkward ones
 * -- NaN, infinities, zero, huge, tiny, negative -- some of the time); a trace that records each
 * library call the harness makes as a line of C, so that a failing input can be shown as the
 * program it ran; and the oracles' common checks (a status is one of MRC_STATUS_MAP, a value is
 * finite, two snapshots are equal). An oracle that fails prints the trace and aborts, which is
 * what libFuzzer records as a finding and what makes a replayed regression input fail in ctest.
 *
 * Environment: MRC_FUZZ_PRINT=1 prints every call as it is made (to show what an input does, also
 * one that crashes);
 * MRC_FUZZ_IGNORE=id1,id2 lets the named oracles report without aborting (to fuzz past a defect
 * already known and not yet fixed). */
#ifndef MRC_FUZZ_COMMON_H
#define MRC_FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>

#include "mrcrash.h"

#if defined(__GNUC__)
#  define FZ_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#  define FZ_PRINTF(f, a)
#endif

/* ---- reading the input ------------------------------------------------------------------------ */
typedef struct fz_in {
  const uint8_t *p;
  size_t n, pos;
} fz_in;

void fz_in_init(fz_in *in, const uint8_t *data, size_t size);
int fz_more(const fz_in *in);          /* bytes left */
unsigned fz_u8(fz_in *in);             /* 0 once the input is used up */
unsigned fz_u16(fz_in *in);
unsigned fz_pick(fz_in *in, unsigned n); /* in [0, n) */
/* A real in [lo, hi] (linear), from two bytes. */
double fz_lin(fz_in *in, double lo, double hi);
/* A positive real spread logarithmically over [lo, hi] (0 < lo < hi). */
double fz_log10(fz_in *in, double lo, double hi);
/* Mostly fz_lin(lo, hi); one time in eight an awkward value (NaN, +-inf, 0, -0, -1, huge, tiny,
 * DBL_MAX, a negative copy of the range) or the 8 raw bytes of a double. */
double fz_real(fz_in *in, double lo, double hi);
/* The same spread logarithmically over [lo, hi]. */
double fz_real_log(fz_in *in, double lo, double hi);
/* The 8 raw bytes of a double (exact values in hand-written inputs). */
double fz_raw(fz_in *in);
/* An id among count valid ones, sometimes -1, count or far out of range. */
int fz_id(fz_in *in, int count);

/* ---- the trace ------------------------------------------------------------------------------ */
void fz_trace_reset(const char *harness);
/* A line of the printed program's body (main), or of the definitions before it. */
void fz_call(const char *fmt, ...) FZ_PRINTF(1, 2);
void fz_def(const char *fmt, ...) FZ_PRINTF(1, 2);
/* A double as C source: "NAN", "INFINITY", "-INFINITY" or 17 significant digits (rotating
 * buffers: up to 16 in one call). */
const char *fz_d(double x);
/* Name of a status code for the trace. */
const char *fz_rc(int rc);
/* Marks the end of an input's listing when MRC_FUZZ_PRINT is set. */
void fz_trace_done(void);

/* ---- oracles -------------------------------------------------------------------------------- */
/* Reports a violated oracle (id: short name, e.g. "state_roundtrip") with the trace, then aborts
 * unless the id is listed in MRC_FUZZ_IGNORE. */
void fz_fail(const char *id, const char *fmt, ...) FZ_PRINTF(2, 3);
/* rc must be a status of MRC_STATUS_MAP (or a positive value where allowed). */
void fz_check_status(int rc, const char *call);
int fz_finite(double x);
/* Processor time in seconds (clock()); a single library call that takes more than
 * FZ_SLOW_CALL_S spins: reported as the oracle "slow_call". */
#define FZ_SLOW_CALL_S 0.5
double fz_cpu(void);
void fz_check_time(double start, const char *call);
/* All n values finite, else fz_fail(id, "<what>[i] = ..."). */
void fz_check_finite(const double *x, size_t n, const char *id, const char *what);
/* Two snapshots must be bitwise equal (NaN-safe); reports the first differing double. */
void fz_check_same(const double *before, const double *after, size_t n, const char *id, const char *what);

#endif /* MRC_FUZZ_COMMON_H */
