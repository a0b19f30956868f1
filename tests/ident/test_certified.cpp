// The certified set: synthetic drops with known parameters (synthetic_drop.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "ident/identify.hpp"
#include "synthetic_drop.hpp"

using namespace pfw;

namespace {
const double kZetas[] = {0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9};
const double kFns[] = {3.0, 5.0, 8.0, 12.0, 18.0, 25.0};

double rel(double est, double truth) { return std::abs(est - truth) / truth; }
}  // namespace

TEST(Certified, Grid) {
  int fails_tf = 0, fails_pia = 0;
  unsigned seed = 100;
  double worst_tf_z = 0, worst_tf_f = 0, worst_pia_z = 0, worst_pia_f = 0;
  for (double z : kZetas) {
    for (double fn : kFns) {
      test::DropSpec s;
      s.fn_hz = fn;
      s.zeta = z;
      s.seed = ++seed;
      const auto rec = test::make_drop(s);
      ident::IdentOptions opt;
      const auto res = ident::identify(rec, opt);
      const double fd = fn * std::sqrt(1 - z * z);
      const double ez = rel(res.timefit.params.zeta, z), ef = rel(res.timefit.params.fn_hz, fn);
      const double pz = rel(res.pia.params.zeta, z), pf = rel(res.pia.params.fd_hz, fd);
      std::printf("fn %5.1f zeta %4.2f | timefit fn %7.3f zeta %.4f (%5.2f%% %5.2f%%) | pia fd %7.3f/%7.3f zeta %.4f (%6.2f%% %6.2f%%)\n",
                  fn, z, res.timefit.params.fn_hz, res.timefit.params.zeta, 100 * ef, 100 * ez,
                  res.pia.params.fd_hz, fd, res.pia.params.zeta, 100 * pf, 100 * pz);
      worst_tf_z = std::max(worst_tf_z, ez);
      worst_tf_f = std::max(worst_tf_f, ef);
      if (ez > 0.05 || ef > 0.02) ++fails_tf;
      if (z <= 0.3) {
        worst_pia_z = std::max(worst_pia_z, pz);
        worst_pia_f = std::max(worst_pia_f, pf);
        if (pz > 0.15 || pf > 0.05) ++fails_pia;
      }
    }
  }
  std::printf("worst timefit: fn %.2f%% zeta %.2f%%; worst pia (zeta<=0.3): fd %.2f%% zeta %.2f%%\n", 100 * worst_tf_f,
              100 * worst_tf_z, 100 * worst_pia_f, 100 * worst_pia_z);
  EXPECT_EQ(fails_tf, 0);
  EXPECT_EQ(fails_pia, 0);
}
