/* mrc_test.h -- helpers shared by the cmocka test programs: the includes cmocka needs, a relative
 * and absolute closeness assertion (cmocka 1.1.5 has no double comparison), and an assertion that
 * a call failed with a given status code. */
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

#endif /* MRC_TEST_H */
