// consumer.cpp -- a C++17 program built outside the mrcrash tree against the installed CMake
// package. It holds handles in std::unique_ptr with the library's free functions as deleters (the
// usual way to own a C handle from C++), and checks versions, the weighted product method and an
// MRA force against closed forms. Prints one line and exits 0 when everything holds, 1 otherwise.
#include <mrcrash.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string_view>

namespace {

int failures = 0;

void check(bool ok, const char *what) {
  if (!ok) {
    std::fprintf(stderr, "consumer: FAILED: %s\n", what);
    ++failures;
  }
}

bool close_to(double a, double b, double rtol) { return std::fabs(a - b) <= rtol * std::fabs(b); }

struct mra_deleter {
  void operator()(mrc_mra *m) const noexcept { mrc_mra_free(m); }
};
using mra_ptr = std::unique_ptr<mrc_mra, mra_deleter>;

}  // namespace

int main() {
  check(mrc_version_number() == MRC_VERSION_NUMBER, "library version equals the header's");
  check(mrc_abi_version() == MRC_ABI_VERSION, "library ABI equals the header's");
  check(std::string_view(mrc_status_name(MRC_ERR_KEY)) == "MRC_ERR_KEY", "status names");

  {
    // x = [1 4; 2 2], both minimised, weights 1/2: both alternatives score 1/sqrt(2)
    const std::array<double, 4> x{1.0, 4.0, 2.0, 2.0};
    const std::array<double, 2> w{0.5, 0.5};
    std::array<double, 2> s{};
    check(mrc_wpm(2, 2, x.data(), w.data(), nullptr, nullptr, nullptr, s.data()) == MRC_OK, "mrc_wpm");
    for (double v : s) check(close_to(v, std::sqrt(0.5), 1e-15), "mrc_wpm scores");
  }

  {
    // fresh device, Table 2 at 0 V with y = z = u = 0 (see consumer.c for the closed form)
    mrc_mra *raw = nullptr;
    check(mrc_mra_create(&raw, nullptr) == MRC_OK, "mrc_mra_create");
    const mra_ptr mra(raw);
    const double d = 0.01, ddot = 0.5, c0 = 2100.0, c1 = 28300.0, k0 = 4690.0, k1 = 500.0, x0 = 0.143;
    const double expect = c1 / (c0 + c1) * k0 * d + k1 * (d - x0) + c0 * c1 / (c0 + c1) * ddot;
    double f = 0.0;
    check(mrc_mra_force(mra.get(), nullptr, d, ddot, &f) == MRC_OK, "mrc_mra_force");
    check(close_to(f, expect, 1e-13), "MRA force closed form");
  }

  if (failures == 0)
    std::printf("mrcrash %s (ABI %d): C++17 consumer ok\n", mrc_version_string(), mrc_abi_version());
  return failures == 0 ? 0 : 1;
}
