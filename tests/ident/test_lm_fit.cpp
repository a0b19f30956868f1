// lm_fit on Ceres Solver: bounds, a start without finite residuals, and
// bit-identical repeats (one thread, fixed options).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ident/lm_fit.hpp"
#include "ident/models.hpp"

using namespace pfw::ident;

namespace {
// y = a + b t, with an optional upper bound on b; NaN residuals where a < 0
// when `nan_below_zero` (a model undefined in part of its parameter space).
struct Line : ResidualModel {
  std::vector<double> t, y;
  double b_max = std::numeric_limits<double>::infinity();
  bool nan_below_zero = false;
  std::vector<std::string> param_names() const override { return {"a", "b"}; }
  Eigen::Index num_residuals() const override { return Eigen::Index(t.size()); }
  void residuals(const Eigen::VectorXd& p, Eigen::VectorXd& r) const override {
    r.resize(Eigen::Index(t.size()));
    for (std::size_t i = 0; i < t.size(); ++i)
      r[Eigen::Index(i)] = nan_below_zero && p[0] < 0 ? std::nan("") : p[0] + p[1] * t[i] - y[i];
  }
  Eigen::VectorXd upper_bounds() const override {
    Eigen::VectorXd hi(2);
    hi << std::numeric_limits<double>::infinity(), b_max;
    return hi;
  }
};

Line line_data() {
  Line m;
  for (int i = 0; i < 11; ++i) {
    m.t.push_back(0.1 * i);
    m.y.push_back(3.0 + 2.0 * m.t.back() + (i % 2 ? 0.01 : -0.01));
  }
  return m;
}
}  // namespace

TEST(LmFit, StopsOnAnActiveBound) {
  Line m = line_data();
  m.b_max = 1.0;  // the free optimum has b = 2
  Eigen::VectorXd p0(2);
  p0 << 0.0, 0.0;
  const auto fr = lm_fit(m, p0);
  EXPECT_TRUE(fr.converged);
  EXPECT_DOUBLE_EQ(fr.p[1], 1.0);
  // With b held at the bound the optimum has a = mean(y - t). A projected
  // step does not bring the coupled a all the way there (the unconstrained
  // step assumes b moves); Ceres ends within 5 % of the optimum's sum of
  // squares (1.146 against 1.101; the hand-written LM it replaced, 3.85).
  double a = 0, sse_opt = 0;
  for (std::size_t i = 0; i < m.t.size(); ++i) a += m.y[i] - m.t[i];
  a /= double(m.t.size());
  for (std::size_t i = 0; i < m.t.size(); ++i) sse_opt += std::pow(a + m.t[i] - m.y[i], 2);
  EXPECT_GE(fr.sse, sse_opt);
  EXPECT_LT(fr.sse, 1.05 * sse_opt);
}

TEST(LmFit, StartWithoutFiniteResidualsGivesNoFit) {
  Line m = line_data();
  m.nan_below_zero = true;
  Eigen::VectorXd p0(2);
  p0 << -1.0, 0.0;
  const auto fr = lm_fit(m, p0);
  EXPECT_FALSE(fr.converged);
  EXPECT_FALSE(std::isfinite(fr.sse));  // the callers skip such a start
}

TEST(LmFit, RepeatsBitForBit) {
  std::vector<double> t, y;
  for (int i = 0; i < 200; ++i) {
    t.push_back(i * 0.01);
    y.push_back(5.0 * std::exp(-1.7 * i * 0.01) * (1.0 + 0.01 * std::sin(7.0 * i)));
  }
  const ExpDecayModel m(t, y);
  Eigen::VectorXd p0(2);
  p0 << 1.0, 0.2;
  const auto a = lm_fit(m, p0), b = lm_fit(m, p0);
  EXPECT_EQ(a.p, b.p);
  EXPECT_EQ(a.covariance, b.covariance);
  EXPECT_EQ(a.sse, b.sse);
  EXPECT_EQ(a.iterations, b.iterations);
}
