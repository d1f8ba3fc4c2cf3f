/* consumer.c -- a C program built outside the mrcrash tree against an installed mrcrash (through
 * pkg-config, shared or fully static) or against its sources (add_subdirectory). It checks that the
 * header it was compiled with and the library it runs with agree, and that the library computes:
 * the weighted product method and an MRA force against closed forms. Prints one line and exits 0
 * when everything holds, 1 otherwise. */
#include <mrcrash.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

static int failures = 0;

static void check(int ok, const char *what) {
  if (!ok) {
    fprintf(stderr, "consumer: FAILED: %s\n", what);
    ++failures;
  }
}

static int close_to(double a, double b, double rtol) { return fabs(a - b) <= rtol * fabs(b); }

int main(void) {
  check(mrc_version_number() == MRC_VERSION_NUMBER, "library version equals the header's");
  check(mrc_abi_version() == MRC_ABI_VERSION, "library ABI equals the header's");
  check(strcmp(mrc_status_name(MRC_ERR_VALUE), "MRC_ERR_VALUE") == 0, "status names");

  {
    /* two alternatives, two minimised criteria of weight 1/2: x = [1 4; 2 2] scores 1/sqrt(2) each */
    const double x[4] = {1.0, 4.0, 2.0, 2.0}, w[2] = {0.5, 0.5};
    double s[2] = {0.0, 0.0};
    check(mrc_wpm(2, 2, x, w, NULL, NULL, NULL, s) == MRC_OK, "mrc_wpm succeeds");
    check(close_to(s[0], sqrt(0.5), 1e-15) && close_to(s[1], sqrt(0.5), 1e-15), "mrc_wpm scores");
    check(mrc_wpm(2, 2, NULL, w, NULL, NULL, NULL, s) == MRC_ERR_NULL, "mrc_wpm rejects NULL");
  }

  {
    /* A fresh device (Table 2, 0 V, y = z = u = 0): F = k1 (d - x0) + c0a c1a/(c0a + c1a) ddot
     * plus c1a/(c0a + c1a) k0 d from the internal spring (eqs 1-2 with ydot eliminated). */
    mrc_mra *mra = NULL;
    double f = 0.0;
    const double d = 0.01, ddot = 0.5;
    const double c0 = 2100.0, c1 = 28300.0, k0 = 4690.0, k1 = 500.0, x0 = 0.143;
    const double expect = c1 / (c0 + c1) * k0 * d + k1 * (d - x0) + c0 * c1 / (c0 + c1) * ddot;
    check(mrc_mra_create(&mra, NULL) == MRC_OK && mra != NULL, "mrc_mra_create");
    check(mrc_mra_force(mra, NULL, d, ddot, &f) == MRC_OK, "mrc_mra_force succeeds");
    check(close_to(f, expect, 1e-13), "MRA force closed form");
    mrc_mra_free(mra);
  }

  if (failures == 0) printf("mrcrash %s (ABI %d): consumer ok\n", mrc_version_string(), mrc_abi_version());
  return failures == 0 ? 0 : 1;
}
