/* mrc_test.h -- helpers shared by the cmocka test programs: the includes cmocka needs, a relative
 * and absolute closeness assertion (cmocka 1.1.5 has no double comparison), an assertion that
 * a call failed with a given status code, and a dense reference solve. */
#ifndef MRC_TEST_H
#define MRC_TEST_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
/* cmocka.h must follow the headers above */
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mrcrash.h"

/* Passes when |a - b| <= atol + rtol*|b|, both finite; prints the numbers otherwise. */
#define assert_close(a, b, rtol, atol) mrc_test_close_((a), (b), (rtol), (atol), #a, __FILE__, __LINE__)

static inline void mrc_test_close_(double a, double b, double rtol, double atol, const char *what,
                                   const char *file, int line) {
  if (!(isfinite(a) && isfinite(b) && fabs(a - b) <= atol + rtol * fabs(b))) {
    print_error("%s = %.17g, expected %.17g (rtol %g, atol %g, |diff| %g)\n", what, a, b, rtol, atol,
                fabs(a - b));
    _fail(file, line);
  }
}

/* Ordered comparisons of doubles that print both numbers when they fail: assert_lt(a, b) passes
 * when a < b, assert_le when a <= b (a NaN fails every one of them). */
#define assert_lt(a, b) mrc_test_order_((a), (b), 0, #a, #b, "<", __FILE__, __LINE__)
#define assert_le(a, b) mrc_test_order_((a), (b), 1, #a, #b, "<=", __FILE__, __LINE__)
#define assert_gt(a, b) mrc_test_order_((b), (a), 0, #b, #a, "<", __FILE__, __LINE__)
#define assert_ge(a, b) mrc_test_order_((b), (a), 1, #b, #a, "<=", __FILE__, __LINE__)

static inline void mrc_test_order_(double a, double b, int or_equal, const char *wa, const char *wb,
                                   const char *op, const char *file, int line) {
  if (!(or_equal ? a <= b : a < b)) {
    print_error("expected %s %s %s: %.17g %s %.17g is false\n", wa, op, wb, a, op, b);
    _fail(file, line);
  }
}

/* Passes when the call returned `code`; prints both names otherwise. */
#define assert_status(call, code)                                                                  \
  do {                                                                                             \
    int mrc_test_rc_ = (call);                                                                     \
    if (mrc_test_rc_ != (code)) {                                                                  \
      print_error("%s returned %d (%s), expected %d (%s)\n", #call, mrc_test_rc_,                  \
                  mrc_strerror(mrc_test_rc_), (int)(code), mrc_strerror(code));                   \
      _fail(__FILE__, __LINE__);                                                                   \
    }                                                                                              \
  } while (0)

#define assert_ok(call) assert_status(call, MRC_OK)

/* Passes when the network's last message contains needle; prints both otherwise. */
#define assert_net_msg(net, needle) mrc_test_net_msg_((net), (needle), __FILE__, __LINE__)

static inline void mrc_test_net_msg_(const mrc_net *net, const char *needle, const char *file, int line) {
  const char *msg = mrc_net_errmsg(net);
  if (strstr(msg, needle) == NULL) {
    print_error("errmsg \"%s\" lacks \"%s\"\n", msg, needle);
    _fail(file, line);
  }
}

/* x = A^-1 b in place of b by Gaussian elimination with partial pivoting (A row-major, n x n,
 * overwritten): the independent dense reference of the tests of sparse and massless solves. */
static inline void mrc_test_dense_solve(double *A, double *b, int n) {
  int i, j, k;
  for (k = 0; k < n; k++) {
    int piv = k;
    for (i = k + 1; i < n; i++)
      if (fabs(A[i * n + k]) > fabs(A[piv * n + k])) piv = i;
    if (piv != k) {
      for (j = 0; j < n; j++) {
        const double t = A[k * n + j];
        A[k * n + j] = A[piv * n + j];
        A[piv * n + j] = t;
      }
      {
        const double t = b[k];
        b[k] = b[piv];
        b[piv] = t;
      }
    }
    for (i = k + 1; i < n; i++) {
      const double l = A[i * n + k] / A[k * n + k];
      for (j = k; j < n; j++) A[i * n + j] -= l * A[k * n + j];
      b[i] -= l * b[k];
    }
  }
  for (i = n - 1; i >= 0; i--) {
    double t = b[i];
    for (j = i + 1; j < n; j++) t -= A[i * n + j] * b[j];
    b[i] = t / A[i * n + i];
  }
}

#endif /* MRC_TEST_H */
