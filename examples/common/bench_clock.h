/* bench_clock.h -- the two clocks the benchmarks time with, in one place. The process CPU clock
 * (cpu_now) times whole sections and batches, whose threads it counts together; a single crash
 * is timed on the monotonic clock (run_clock): reading the process CPU clock is a system call
 * (about 1.2 us per read on a virtual machine; `examples/bench_floor --clock` measures both here),
 * and that much was added to every crash timed on it, 4 % of a 30 us crash. The minimum over
 * repeats leaves out the runs another process interrupted. A program that includes this defines
 * _POSIX_C_SOURCE (199309L or later) before its first include. */
#ifndef MRC_BENCH_CLOCK_H
#define MRC_BENCH_CLOCK_H

#include <time.h>

static inline double cpu_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static inline double run_clock(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#endif
