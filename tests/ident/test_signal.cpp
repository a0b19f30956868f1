// LM fit machinery, impact detection.
#include <gtest/gtest.h>

#include <cmath>

#include "common/units.hpp"
#include "common/input_error.hpp"
#include "ident/identify.hpp"
#include "ident/lsdof.hpp"
#include "ident/pia.hpp"
#include "ident/impact.hpp"
#include "ident/lm_fit.hpp"
#include "ident/models.hpp"
#include "synthetic_drop.hpp"

using namespace pfw;
using namespace pfw::ident;

TEST(LmFit, RecoversExponentialAndCovariance) {
  // Noise-free: exact recovery; the covariance then has s = 0.
  std::vector<double> t, y;
  for (int i = 0; i < 200; ++i) {
    t.push_back(i * 0.01);
    y.push_back(5.0 * std::exp(-1.7 * i * 0.01));
  }
  ExpDecayModel m(t, y);
  Eigen::VectorXd p0(2);
  p0 << 1.0, 0.2;
  const auto fr = lm_fit(m, p0);
  EXPECT_TRUE(fr.converged);
  EXPECT_NEAR(fr.p[0], 5.0, 1e-8);
  EXPECT_NEAR(fr.p[1], 1.7, 1e-8);
  EXPECT_EQ(fr.dof, 198);
}

TEST(LmFit, NumericJacobianMatchesAnalytic) {
  std::vector<double> t{0.0, 0.1, 0.5, 1.0}, y{2.0, 1.5, 0.9, 0.4};
  ExpDecayModel m(t, y);
  Eigen::VectorXd p(2);
  p << 2.2, 0.8;
  Eigen::MatrixXd Ja;
  ASSERT_TRUE(m.jacobian(p, Ja));
  EXPECT_LT((numeric_jacobian(m, p) - Ja).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(Impact, FindsTheImpactSample) {
  for (double fn : {3.0, 12.0, 25.0}) {
    for (double z : {0.02, 0.3, 0.9}) {
      test::DropSpec s;
      s.fn_hz = fn;
      s.zeta = z;
      const auto rec = test::make_drop(s);
      const auto imp = detect_impact(rec, 9.81);
      const auto truth = std::size_t(std::ceil(test::impact_time(s) * s.fs_hz));  // first sample after impact
      // Never early; late by at most 12 samples (a slow rise at 3 Hz, zeta
      // 0.02 needs ~6 to clear the 4-sigma band), which timefit's impact
      // search (24 ms) covers.
      EXPECT_GE(imp.index, truth) << fn << " " << z;
      EXPECT_LE(imp.index, truth + 12) << fn << " " << z;
      EXPECT_NEAR(imp.fall_level_mps2, -9.81, 1.0);
    }
  }
}

TEST(Impact, NoFreeFallIsRefusedWithLine) {
  test::DropSpec s;
  auto rec = test::make_drop(s);
  for (double& a : rec.accel_mps2) a *= 0.01;
  rec.source_line.resize(rec.size());
  for (std::size_t i = 0; i < rec.size(); ++i) rec.source_line[i] = i + 2;
  try {
    detect_impact(rec, 9.81);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no impact found"), std::string::npos) << e.what();
    EXPECT_EQ(e.where(), "line " + std::to_string(rec.size() + 1));
  }
}

TEST(PiaSteps, EnvelopeFitOfCleanDecay) {
  // A pure exponential envelope with a rising onset, as the Hilbert envelope
  // of a transient has: the fit starts at the maximum and stops at 5 %.
  std::vector<double> env(1000);
  for (std::size_t i = 0; i < env.size(); ++i) {
    const double t = double(i) / 500.0;
    env[i] = 10.0 * std::exp(-4.0 * t) * (i < 20 ? 0.6 + 0.02 * double(i) : 1.0);
  }
  const auto ef = fit_envelope(env, 1.0 / 500.0);
  EXPECT_EQ(ef.first, 20u);                                      // the maximum
  // first sample under 5 % of the maximum (at t = 0.04 s): t = 0.04 + ln(20) / 4
  EXPECT_EQ(ef.last, std::size_t(std::ceil(500.0 * (0.04 + std::log(20.0) / 4.0))));
  EXPECT_NEAR(ef.alpha_per_s, 4.0, 1e-9);
  EXPECT_NEAR(ef.amplitude, 10.0, 1e-8);
}

TEST(PiaSteps, LsdofRelations) {
  const double m = 34.55;
  const auto p = lsdof_from_fn_zeta(5.0, 0.3, m);
  const double wn = units::kTwoPi * 5.0;
  EXPECT_NEAR(p.fd_hz, 5.0 * std::sqrt(1 - 0.09), 1e-12);
  EXPECT_NEAR(p.alpha_per_s, 0.3 * wn, 1e-12);
  EXPECT_NEAR(p.k_N_per_m, m * wn * wn, 1e-9);
  EXPECT_NEAR(p.c_Ns_per_m, 2 * 0.3 * std::sqrt(p.k_N_per_m * m), 1e-9);
  // The PIA's direction inverts it exactly.
  const auto q = lsdof_from_fd_alpha(p.fd_hz, p.alpha_per_s, m);
  EXPECT_NEAR(q.zeta, 0.3, 1e-14);
  EXPECT_NEAR(q.fn_hz, 5.0, 1e-12);
  EXPECT_NEAR(q.k_N_per_m, p.k_N_per_m, 1e-8);
  EXPECT_NEAR(q.c_Ns_per_m, p.c_Ns_per_m, 1e-9);
}

TEST(PiaSteps, TimefitIsExactOnNoiseFreeRecord) {
  test::DropSpec s;
  s.fn_hz = 7.0;
  s.zeta = 0.6;
  s.noise_sd_mps2 = 0.0;
  s.line35_mps2 = 0.0;
  s.line70_mps2 = 0.0;
  const auto r = identify(test::make_drop(s), IdentOptions{});
  // With the right impact sample the filtered model equals the filtered record.
  EXPECT_NEAR(r.timefit.params.fn_hz, 7.0, 1e-6);
  EXPECT_NEAR(r.timefit.params.zeta, 0.6, 1e-7);
  EXPECT_NEAR(r.timefit.offset_mps2, 0.0, 1e-6);
  EXPECT_LT(r.timefit.rms_residual_mps2, 1e-6);
  EXPECT_EQ(r.timefit.impact_index, std::size_t(std::ceil(test::impact_time(s) * s.fs_hz)));
}
