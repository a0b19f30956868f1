// The certified set: synthetic drops with known parameters (synthetic_drop.hpp:
// hold, free fall from 6 in, LSDOF response, 500 Hz, white noise and engine
// lines at 35 and 70 Hz). Tolerances are the issue's; none is loosened.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "common/units.hpp"
#include "ident/identify.hpp"
#include "synthetic_drop.hpp"

using namespace pfw;

namespace {
const double kZetas[] = {0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9};
const double kFns[] = {3.0, 5.0, 8.0, 12.0, 18.0, 25.0};
double rel(double est, double truth) { return std::abs(est - truth) / truth; }

ident::IdentResult run(double fn, double z, unsigned seed) {
  test::DropSpec s;
  s.fn_hz = fn;
  s.zeta = z;
  s.seed = seed;
  return ident::identify(test::make_drop(s), ident::IdentOptions{});
}

// The PIA's domain: the mode's half-power band, up to fn (1 + zeta), inside
// the low-pass's pass band (below its 28 Hz cutoff). Above it the filter
// removes the upper half of the mode's peak and the envelope decays at the
// filter's rate, not the wheel's (PiaBias.FilterEdge documents it).
bool in_pia_domain(double fn, double z) { return z <= 0.3 && fn * (1 + z) < signal::kDefaultCutoffHz; }

// Each record of the grid inside the PIA's domain, identified: f(fn, zeta,
// result), with the seeds of the whole grid's order (101, 102, ...). Returns
// how many.
template <class F>
int for_each_pia_domain_record(F&& f) {
  unsigned seed = 100;
  int n = 0;
  for (double z : kZetas) {
    for (double fn : kFns) {
      ++seed;
      if (!in_pia_domain(fn, z)) continue;
      ++n;
      f(fn, z, run(fn, z, seed));
    }
  }
  return n;
}
}  // namespace

TEST(Certified, TimefitRecoversZetaAndFnOverTheGrid) {
  double worst_z = 0, worst_f = 0;
  unsigned seed = 100;
  for (double z : kZetas) {
    for (double fn : kFns) {
      const auto r = run(fn, z, ++seed);
      const double ez = rel(r.timefit.params.zeta, z), ef = rel(r.timefit.params.fn_hz, fn);
      worst_z = std::max(worst_z, ez);
      worst_f = std::max(worst_f, ef);
      EXPECT_LE(ez, 0.05) << "fn " << fn << " zeta " << z << ": zeta " << r.timefit.params.zeta;
      EXPECT_LE(ef, 0.02) << "fn " << fn << " zeta " << z << ": fn " << r.timefit.params.fn_hz;
      EXPECT_TRUE(r.timefit.converged);
      // The reported 1-sigma is finite and the truth lies within a few of it
      // only loosely: filtered residuals are correlated, so s^2 (J^T J)^-1
      // understates the spread (docs/identification.md).
      EXPECT_TRUE(std::isfinite(r.timefit.zeta_sigma));
    }
  }
  std::printf("timefit worst over %zu records: fn %.2f %%, zeta %.2f %%\n", std::size(kZetas) * std::size(kFns),
              100 * worst_f, 100 * worst_z);
}

TEST(Certified, PiaRecoversZetaAndFdInItsDomain) {
  double worst_z = 0, worst_f = 0;
  const int n = for_each_pia_domain_record([&](double fn, double z, const ident::IdentResult& r) {
    const double fd = fn * std::sqrt(1 - z * z);
    const double ez = rel(r.pia.params.zeta, z), ef = rel(r.pia.params.fd_hz, fd);
    worst_z = std::max(worst_z, ez);
    worst_f = std::max(worst_f, ef);
    EXPECT_LE(ez, 0.15) << "fn " << fn << " zeta " << z << ": zeta " << r.pia.params.zeta;
    EXPECT_LE(ef, 0.05) << "fn " << fn << " zeta " << z << ": fd " << r.pia.params.fd_hz << " true " << fd;
  });
  std::printf("pia worst over %d records (zeta <= 0.3, fn (1 + zeta) < 28 Hz): fd %.2f %%, zeta %.2f %%\n", n,
              100 * worst_f, 100 * worst_z);
}

TEST(PiaBias, HighDampingSpectralPeakAboveOmegaD) {
  // fn = 5 Hz, zeta = 0.9: omega_d = 2.18 Hz, but the acceleration spectrum
  // of so damped a response peaks far higher (brief: ~3.6 Hz), and the PIA
  // takes that peak for omega_d; k = m (wd^2 + alpha^2) follows it up.
  const double fn = 5.0, z = 0.9, fd = fn * std::sqrt(1 - z * z);
  const auto r = run(fn, z, 7);
  std::printf("pia at fn 5, zeta 0.9: fd %.3f Hz (true %.3f), zeta %.3f, k %.4g N/m (true %.4g); timefit fn %.3f zeta %.3f\n",
              r.pia.params.fd_hz, fd, r.pia.params.zeta, r.pia.params.k_N_per_m,
              34.55 * std::pow(units::kTwoPi * fn, 2), r.timefit.params.fn_hz, r.timefit.params.zeta);
  EXPECT_GT(r.pia.params.fd_hz, 1.3 * fd);  // well above: more than 30 %
  EXPECT_GT(r.pia.params.fd_hz, 3.0);
  EXPECT_LT(r.pia.params.fd_hz, 4.0);
  // k follows fd: with the PIA's alpha, k = m (wd^2 + alpha^2).
  const double wd = units::kTwoPi * r.pia.params.fd_hz, al = r.pia.params.alpha_per_s;
  EXPECT_NEAR(r.pia.params.k_N_per_m, 34.55 * (wd * wd + al * al), 1e-6 * r.pia.params.k_N_per_m);
  EXPECT_LT(r.pia.params.zeta, 0.8);  // and zeta comes out low
  // timefit is not fooled.
  EXPECT_LE(rel(r.timefit.params.zeta, z), 0.05);
  EXPECT_LE(rel(r.timefit.params.fn_hz, fn), 0.02);
}

TEST(PiaBias, FilterEdge) {
  // fn = 25 Hz, zeta 0.2 and 0.3: the mode's upper half-power frequency (30,
  // 32.5 Hz) lies in the stop band; the PIA's envelope then decays at about
  // the filter's own rate and zeta comes out 25-40 % low. timefit, which
  // passes its model through the same filter, is unaffected.
  for (double z : {0.2, 0.3}) {
    const auto r = run(25.0, z, 11);
    std::printf("pia at fn 25, zeta %.1f: zeta %.4f (%.1f %% low); timefit zeta %.4f\n", z, r.pia.params.zeta,
                100 * (1 - r.pia.params.zeta / z), r.timefit.params.zeta);
    EXPECT_LT(r.pia.params.zeta, 0.8 * z);
    EXPECT_LE(rel(r.timefit.params.zeta, z), 0.05);
  }
}

// The stage says when the PIA's result is not to be trusted: inside the
// certified grid it is certified; at fn 25 Hz (the mode's half-power band in
// the filter's stop band) and at zeta 0.7 it is flagged as outside; a
// decay faster than the filter's own (fn 18 Hz, zeta 0.9: alpha 102 1/s; the
// PIA returns 61 1/s, saturated under the floor's 71 1/s) is flagged as at
// the filter's floor.
TEST(PiaValidity, CertifiedInsideTheGridFlaggedOutsideAndAtTheFilterFloor) {
  const auto ok = run(4.0, 0.1, 3);
  EXPECT_TRUE(ok.pia_certified) << ok.pia_note;
  EXPECT_FALSE(ok.pia_at_filter_floor);
  EXPECT_TRUE(ok.pia_note.empty());
  // The floor: the PIA of the filter's own impulse response (order 12 at 28 Hz, 500 Hz).
  EXPECT_GT(ok.pia_filter_floor_alpha_per_s, 50.0);
  EXPECT_LT(ok.pia_filter_floor_alpha_per_s, 90.0);
  const auto edge = run(25.0, 0.3, 11);
  EXPECT_FALSE(edge.pia_certified);
  EXPECT_NE(edge.pia_note.find("read the timefit"), std::string::npos) << edge.pia_note;
  const auto heavy = run(4.0, 0.7, 5);
  EXPECT_FALSE(heavy.pia_certified) << heavy.pia.params.zeta;
  const auto fast = run(18.0, 0.9, 7);
  std::printf("fn 18 Hz, zeta 0.9: PIA alpha %.1f 1/s, floor %.1f 1/s\n", fast.pia.params.alpha_per_s,
              fast.pia_filter_floor_alpha_per_s);
  EXPECT_TRUE(fast.pia_at_filter_floor);
  EXPECT_FALSE(fast.pia_certified);
  EXPECT_NE(fast.pia_note.find("filter's floor"), std::string::npos) << fast.pia_note;
}

// A PIA zeta at or below 0 is no decay (a simulated drop came back at
// -0.001 where the timefit read 0.66): outside the certified range. The
// rule on its own, with the floor of the default filter (70.7 1/s).
TEST(PiaValidity, NoDecayIsNotCertified) {
  ident::LsdofParams p;
  p.fn_hz = 4.2;
  p.zeta = -0.001;
  p.alpha_per_s = p.zeta * 2.0 * 3.14159265358979 * p.fn_hz;
  const auto t = ident::pia_trust(p, 28.0, 70.7);
  EXPECT_FALSE(t.certified);
  EXPECT_FALSE(t.at_filter_floor);
  EXPECT_NE(t.note.find("0 < zeta <= 0.3"), std::string::npos) << t.note;
  p.zeta = 0.0;
  p.alpha_per_s = 0.0;
  EXPECT_FALSE(ident::pia_trust(p, 28.0, 70.7).certified);
  // The grid's lowest zeta is certified; the bound is at zero, not above it.
  p.zeta = 0.02;
  p.alpha_per_s = p.zeta * 2.0 * 3.14159265358979 * p.fn_hz;
  EXPECT_TRUE(ident::pia_trust(p, 28.0, 70.7).certified);
}

TEST(Batch, StatisticsOfRepeatedDrops) {
  std::vector<ident::IdentResult> res;
  for (unsigned seed = 1; seed <= 8; ++seed) res.push_back(run(4.0, 0.1, seed));
  const auto b = ident::batch_stats(res);
  EXPECT_EQ(b.n, 8);
  EXPECT_NEAR(b.zeta.mean, 0.1, 0.015);
  EXPECT_GT(b.zeta.sd, 0.0);  // the noise differs between drops
  EXPECT_LT(b.zeta.lo_2sigma, b.zeta.mean);
  ASSERT_TRUE(b.zeta_normality);
  EXPECT_GT(b.zeta_normality->w, 0.0);
  EXPECT_LE(b.zeta_normality->w, 1.0);
}

// The PIA against the timefit. On every record of the certified set whose
// PIA lies in its domain the two agree within the sum of their certified
// errors (the rule's tolerances are exactly those sums, so this can fail only
// if an estimator leaves its certified error or the rule is wrong), and the
// PIA stays certified.
TEST(EstimatorAgreement, TheCertifiedSetAgrees) {
  double worst_z = 0, worst_f = 0;
  const int n = for_each_pia_domain_record([&](double fn, double z, const ident::IdentResult& r) {
    EXPECT_TRUE(r.agreement.checked) << "fn " << fn << " zeta " << z;
    EXPECT_TRUE(r.agreement.agree) << "fn " << fn << " zeta " << z << ": " << r.agreement.note;
    EXPECT_TRUE(r.pia_certified) << "fn " << fn << " zeta " << z << ": " << r.pia_note;
    worst_z = std::max(worst_z, r.agreement.zeta_relative_difference);
    worst_f = std::max(worst_f, r.agreement.fd_relative_difference);
  });
  std::printf("PIA against timefit over %d certified records: zeta %.1f %% (tolerance %.1f %%), fd %.2f %% (%.1f %%)\n",
              n, 100 * worst_z, 100 * ident::kAgreeZetaRelative, 100 * worst_f, 100 * ident::kAgreeFdRelative);
}

// A ringing that grows (zeta -0.02) is no decay: the PIA reads a decay inside
// its range from it (zeta about 0.11), the timefit ends at its lower bound.
// Before the cross-check the PIA was certified here (docs/identification.md,
// "Biases"); now it is not, and the note says why.
TEST(EstimatorAgreement, AGrowingRingingIsNotCertified) {
  const auto r = run(4.0, -0.02, 13);
  EXPECT_TRUE(ident::pia_trust(r.pia.params, signal::kDefaultCutoffHz, r.pia_filter_floor_alpha_per_s).certified)
      << "the PIA's range alone: zeta " << r.pia.params.zeta;
  EXPECT_FALSE(r.agreement.agree) << "PIA zeta " << r.pia.params.zeta << ", timefit " << r.timefit.params.zeta;
  EXPECT_FALSE(r.pia_certified);
  EXPECT_NE(r.pia_note.find("differ by more than their certified errors"), std::string::npos) << r.pia_note;
}

// The rule at its bounds, and where it cannot be checked.
TEST(EstimatorAgreement, TheRuleAtItsBounds) {
  ident::TimefitResult tf;
  tf.converged = true;
  tf.params.zeta = 0.1;
  tf.params.fd_hz = 4.0;
  ident::LsdofParams pia = tf.params;
  pia.zeta = 0.1 * (1 + 0.99 * ident::kAgreeZetaRelative);
  pia.fd_hz = 4.0 * (1 - 0.99 * ident::kAgreeFdRelative);
  EXPECT_TRUE(ident::estimators_agree(pia, tf).agree);
  pia.zeta = 0.1 * (1 + 1.01 * ident::kAgreeZetaRelative);
  EXPECT_FALSE(ident::estimators_agree(pia, tf).agree);
  pia.zeta = 0.1;
  pia.fd_hz = 4.0 * (1 + 1.01 * ident::kAgreeFdRelative);
  const auto a = ident::estimators_agree(pia, tf);
  EXPECT_TRUE(a.checked);
  EXPECT_FALSE(a.agree);
  EXPECT_NEAR(a.fd_relative_difference, 1.01 * ident::kAgreeFdRelative, 1e-12);
  // A timefit that did not converge, or converged to no decay, checks nothing.
  tf.converged = false;
  EXPECT_FALSE(ident::estimators_agree(pia, tf).checked);
  EXPECT_TRUE(ident::estimators_agree(pia, tf).agree);
  tf.converged = true;
  tf.params.zeta = 0.0;
  EXPECT_FALSE(ident::estimators_agree(pia, tf).checked);
}
