// Batch statistics, the Shapiro-Wilk test (Royston 1995, AS R94), and the
// chi-square tail and Ljung-Box test of the diagnosis.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "ident/stats.hpp"

using namespace pfw::ident;

TEST(Stats, SummaryMeanSdInterval) {
  const auto s = summarize({1.0, 2.0, 3.0, 4.0});
  EXPECT_EQ(s.n, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_NEAR(s.sd, std::sqrt(5.0 / 3.0), 1e-15);  // n - 1 in the denominator
  EXPECT_NEAR(s.lo_2sigma, 2.5 - 2 * std::sqrt(5.0 / 3.0), 1e-14);
  EXPECT_NEAR(s.hi_2sigma, 2.5 + 2 * std::sqrt(5.0 / 3.0), 1e-14);
}

TEST(Stats, NormalQuantileInvertsCdf) {
  for (double p : {1e-10, 1e-4, 0.01, 0.02425, 0.1, 0.5, 0.8, 0.97575, 0.999, 1 - 1e-9})
    EXPECT_NEAR(normal_cdf(normal_quantile(p)), p, 1e-13 + 1e-12 * p);
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-12);
}

// Reference values from scipy 1.10.1 (Debian bookworm), which runs the same
// AS R94 algorithm in single precision (hence W to ~1e-6, p to ~1e-4 rel.):
//   /usr/bin/python3 -c "from scipy import stats; print(stats.shapiro(DATA))"
TEST(Stats, ShapiroWilkMatchesScipy) {
  struct Case {
    std::vector<double> x;
    double w, p;
  };
  std::vector<double> expo;
  for (int i = 0; i < 30; ++i) expo.push_back(std::round(std::exp(3.0 * i / 29.0) * 1e6) / 1e6);  // np.round(np.exp(np.linspace(0,3,30)),6)
  const Case cases[] = {
      {{0.92, 0.95, 0.88, 0.91, 0.97, 0.85, 0.90, 0.93, 0.89, 0.94}, 0.9947300553321838, 0.9997627139091492},
      {{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20}, 0.9603754281997681, 0.55137699842453},
      {{0.1, 0.2, 5.0}, 0.7652996778488159, 0.034098345786333084},
      {{1.0, 1.1, 1.3, 2.0, 5.0, 9.0}, 0.7756794691085815, 0.03512009233236313},
      {expo, 0.8630614280700684, 0.0011784702073782682},
  };
  for (const auto& c : cases) {
    const auto r = shapiro_wilk(c.x);
    EXPECT_NEAR(r.w, c.w, 2e-6) << "n = " << c.x.size();
    EXPECT_NEAR(r.p, c.p, 2e-4 * c.p + 1e-6) << "n = " << c.x.size();
  }
}

TEST(Stats, ShapiroWilkAnalyticN3) {
  // n = 3, equally spaced: W = 1 exactly, p = 1 (the exact distribution for n = 3).
  const auto r = shapiro_wilk({1.0, 2.0, 3.0});
  EXPECT_NEAR(r.w, 1.0, 1e-12);
  EXPECT_NEAR(r.p, 1.0, 1e-9);
}

TEST(Stats, ShapiroWilkRejectsBadInput) {
  EXPECT_THROW(shapiro_wilk({1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(shapiro_wilk({2.0, 2.0, 2.0, 2.0}), std::invalid_argument);
}

TEST(Stats, ChiSquareTailMatchesTables) {
  // 95 % points of the chi-square distribution (Abramowitz & Stegun, Table 26.8).
  EXPECT_NEAR(chi2_sf(3.841459, 1), 0.05, 1e-6);
  EXPECT_NEAR(chi2_sf(5.991465, 2), 0.05, 1e-6);
  EXPECT_NEAR(chi2_sf(18.307038, 10), 0.05, 1e-6);
  EXPECT_NEAR(chi2_sf(2.0, 2), std::exp(-1.0), 1e-12);  // dof 2: exp(-x/2)
  EXPECT_DOUBLE_EQ(chi2_sf(0.0, 3), 1.0);
}

TEST(Stats, LjungBoxSeparatesWhiteFromCorrelated) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0, 1);
  std::vector<double> w(200), ar(200);
  double prev = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    w[i] = n(rng);
    prev = 0.7 * prev + n(rng);
    ar[i] = prev;
  }
  EXPECT_GT(ljung_box(w, 10).p, 0.01);
  EXPECT_LT(ljung_box(ar, 10).p, 1e-10);
}
