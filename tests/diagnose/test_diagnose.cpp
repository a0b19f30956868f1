// Tests of the diagnosis stage: the catalogue, the independent generator, and
// hidden effects that the diagnosis must name (docs/diagnosis.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "common/input_error.hpp"
#include "diagnose/candidate.hpp"
#include "diagnose/diagnose.hpp"
#include "diagnose/models.hpp"
#include "diagnose/segment.hpp"
#include "synthetic_drop.hpp"
#include "synthetic_effects.hpp"

using namespace pfw;

namespace {

// ---- the catalogue ----

// The table lists each candidate once, under a unique name, in the order
// docs/diagnosis.md reports them; each candidate's declared extra parameters
// (the likelihood-ratio test's degrees of freedom) are its model's parameters
// beyond the baseline's, for every variant, and each model's box and scales
// have one entry per parameter.
TEST(Catalogue, ListsEachCandidateOnceWithItsParameters) {
  const auto& table = diagnose::catalogue();
  std::vector<std::string> names;
  for (std::size_t i = 0; i < table.size(); ++i) {
    ASSERT_NE(table[i], nullptr);
    for (std::size_t j = 0; j < i; ++j) EXPECT_NE(table[i], table[j]) << "listed twice: " << table[i]->name();
    names.push_back(table[i]->name());
    EXPECT_EQ(diagnose::find_candidate(names.back()), table[i]);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"rotation_locked", "stiffness_nonlinearity", "dry_friction",
                                             "contact_loss", "second_mode"}));
  EXPECT_EQ(diagnose::candidate_names(), names);
  EXPECT_EQ(diagnose::find_candidate("lsdof"), nullptr);

  // A spinning wheel, so that every candidate applies.
  const diagnose::DiagnoseOptions opt;
  const auto rec = test::make_effect_drop(test::draw(test::Effect::rotation_locked, 1)).record;
  const auto pr = diagnose::prepare(rec, opt, true);
  diagnose::Fitted base;
  const auto& t = pr.ident.timefit;
  base.p.resize(5);
  base.p << t.params.fn_hz, t.params.zeta, t.amplitude_mps2, t.phase_rad, t.offset_mps2;
  const diagnose::CandidateInput in{pr.seg, base, pr.ident, opt};
  const diagnose::LsdofModel baseline(pr.seg);
  for (const auto* c : table) {
    ASSERT_EQ(c->not_applicable(in), "") << c->name();
    EXPECT_GE(c->params_outside_model(), 0) << c->name();
    for (int v = 0; v < std::max(1, c->num_variants(in)); ++v) {
      const auto m = c->model(pr.seg, in, v);
      const Eigen::Index k = m->num_params();
      EXPECT_EQ(c->extra_params(), k - baseline.num_params() + c->params_outside_model())
          << c->name() << " variant " << v;
      EXPECT_EQ(m->lower_bounds().size(), k) << c->name();
      EXPECT_EQ(m->upper_bounds().size(), k) << c->name();
      EXPECT_EQ(m->typical_scale().size(), k) << c->name();
      for (const auto& p0 : c->starts(pr.seg, in, v)) EXPECT_EQ(p0.size(), k) << c->name();
    }
  }
}

// A parameter held by HeldParams stays at its value; the others are fitted.
TEST(DiagnoseModels, HeldParamsFitsOnlyTheFreeOnes) {
  struct Quadratic : ident::ResidualModel {
    std::vector<double> t, y;
    std::vector<std::string> param_names() const override { return {"a", "b", "c"}; }
    Eigen::Index num_residuals() const override { return Eigen::Index(t.size()); }
    void residuals(const Eigen::VectorXd& p, Eigen::VectorXd& r) const override {
      r.resize(Eigen::Index(t.size()));
      for (std::size_t i = 0; i < t.size(); ++i) r[Eigen::Index(i)] = p[0] + p[1] * t[i] + p[2] * t[i] * t[i] - y[i];
    }
  } m;
  for (int i = 0; i < 20; ++i) {
    m.t.push_back(0.1 * i);
    m.y.push_back(1.0 + 2.0 * m.t.back() - 3.0 * m.t.back() * m.t.back());
  }
  Eigen::VectorXd full(3);
  full << 0.0, 2.0, 0.0;  // b held at its true value
  const diagnose::HeldParams h(m, full, {0, 2});
  EXPECT_EQ(h.param_names(), (std::vector<std::string>{"a", "c"}));
  const auto fr = ident::lm_fit(h, h.pick(full));
  const Eigen::VectorXd p = h.expand(fr.p);
  EXPECT_NEAR(p[0], 1.0, 1e-8);
  EXPECT_DOUBLE_EQ(p[1], 2.0);
  EXPECT_NEAR(p[2], -3.0, 1e-8);
}

// ---- the generator (test code, checked against the closed form) ----

TEST(DiagnoseGenerator, LinearRk4MatchesClosedForm) {
  test::EffectSpec s;
  s.fn_hz = 5.0;
  s.zeta = 0.1;
  s.noise_sd_mps2 = s.line35_mps2 = s.line70_mps2 = 0.0;
  const auto g = test::make_effect_drop(s);
  test::DropSpec d;
  d.fn_hz = 5.0;
  d.zeta = 0.1;
  const double t_imp = std::ceil(test::impact_time(s) * s.fs_hz) / s.fs_hz;
  double worst = 0;
  for (std::size_t i = 0; i < g.record.size(); ++i) {
    const double t = g.record.time_s[i];
    if (t < t_imp + 1e-12) continue;
    worst = std::max(worst, std::abs(g.record.accel_mps2[i] - test::drop_accel_after_impact(d, t - t_imp)));
  }
  EXPECT_LT(worst, 1e-6);  // RK4 with 16 steps per sample: ~1e-9 relative of a 30 m/s^2 response
}

TEST(DiagnoseGenerator, EffectsShowTheirOwnPhysics) {
  const auto cl = test::make_effect_drop(test::draw(test::Effect::contact_loss, 1));
  EXPECT_GT(cl.flight_samples, 5);  // the wheel leaves the pad
  // Every contact_loss draw does (seeds 5095 and 5111 first drew fn 3.1-3.3
  // Hz at zeta 0.29-0.3, where the pad's damping holds the wheel down).
  for (unsigned seed = 5090; seed < 5115; ++seed)
    EXPECT_GT(test::make_effect_drop(test::draw(test::Effect::contact_loss, seed)).flight_samples, 0) << seed;
  double lo = 1e9;
  for (double a : cl.record.accel_mps2) lo = std::min(lo, a);
  // No tension: never below -g beyond the engine lines (3 m/s^2) and 4 sigma of noise (0.8 m/s^2).
  EXPECT_GT(lo, -9.81 - 3.8);
  auto fs = test::draw(test::Effect::dry_friction, 2);
  fs.friction_mps2 = 2.0;
  const auto fr = test::make_effect_drop(fs);
  EXPECT_GT(fr.stop_time_s, 0.0);  // Coulomb friction stops it in finite time
  EXPECT_LT(fr.stop_time_s, 3.0);
}

// ---- hidden effects ----

// Default suite: 6 seeded draws per effect (seeds 1-6), 12 clean records
// (docs/diagnosis.md gives its run time). The 95 % claim itself rests on the long sweep
// (pfw_diagnose_tool sweep, label long, docs/diagnosis.md); here 5 of 6 must
// be named right: a true rate of 95 % passes that with probability 0.97, and
// 6 of 6 alone bounds the rate below only by 61 % (one-sided 95 %,
// Clopper-Pearson).
struct Tally {
  int right = 0, n = 0;
  double min_gain_named = 1e9;
};

Tally run_draws(test::Effect e, unsigned first, int n) {
  diagnose::DiagnoseOptions opt;
  Tally t;
  for (int i = 0; i < n; ++i) {
    const auto spec = test::draw(e, first + unsigned(i));
    const auto d = diagnose::diagnose({test::make_effect_drop(spec).record}, opt);
    const bool right = e == test::Effect::quadratic_damping ? !diagnose::is_candidate(d.named_cause)
                                                            : d.named_cause == test::effect_name(e);
    t.right += right;
    ++t.n;
    if (diagnose::is_candidate(d.named_cause)) {
      t.min_gain_named = std::min(t.min_gain_named, d.gain);
      EXPECT_GT(d.gain, 0.0) << "named " << d.named_cause << " without gain, seed " << spec.seed;
    }
    if (!right)
      std::printf("  %s seed %u (fn %.3g zeta %.3g rpm %g): named %s\n", test::effect_name(e), spec.seed, spec.fn_hz,
                  spec.zeta, spec.rpm, d.named_cause.c_str());
  }
  std::printf("%s: %d of %d named right\n", test::effect_name(e), t.right, t.n);
  return t;
}

TEST(HiddenEffect, RotationLocked) { EXPECT_GE(run_draws(test::Effect::rotation_locked, 1, 6).right, 5); }
TEST(HiddenEffect, StiffnessNonlinearity) {
  EXPECT_GE(run_draws(test::Effect::stiffness_nonlinearity, 1, 6).right, 5);
}
TEST(HiddenEffect, DryFriction) { EXPECT_GE(run_draws(test::Effect::dry_friction, 1, 6).right, 5); }
TEST(HiddenEffect, ContactLoss) { EXPECT_GE(run_draws(test::Effect::contact_loss, 1, 6).right, 5); }
TEST(HiddenEffect, SecondMode) { EXPECT_GE(run_draws(test::Effect::second_mode, 1, 6).right, 5); }
TEST(HiddenEffect, OutsideTheCatalogueIsNotNamed) {
  EXPECT_GE(run_draws(test::Effect::quadratic_damping, 1, 6).right, 5);
}

TEST(HiddenEffect, CleanRecordsGiveNoneAndNoGain) {
  diagnose::DiagnoseOptions opt;
  int none = 0;
  double gain_sum = 0;
  const int n = 12;
  for (int i = 0; i < n; ++i) {
    const auto spec = test::draw(test::Effect::none, unsigned(101 + i));
    const auto d = diagnose::diagnose({test::make_effect_drop(spec).record}, opt);
    none += d.named_cause == "none";
    // "Near zero": the best candidate's held-out gain on a clean record.
    double best = -1e9;
    for (const auto& v : d.verdicts)
      if (v.applicable) best = std::max(best, v.gain);
    gain_sum += best;
    EXPECT_LT(best, 0.1) << "seed " << spec.seed;
  }
  std::printf("clean: %d of %d none, mean best candidate gain %+.4f\n", none, n, gain_sum / n);
  EXPECT_GE(none, n - 1);  // the long sweep measures the rate: 1.7 % of 300
  EXPECT_LT(std::abs(gain_sum / n), 0.03);
}

// ---- pooling, the extended models on their own ----

TEST(Diagnose, PoolsRecordsOfOneCondition) {
  auto spec = test::draw(test::Effect::rotation_locked, 3);
  std::vector<ident::Record> recs;
  for (unsigned k = 0; k < 3; ++k) {
    spec.seed = 50 + k;  // new noise, same wheel and condition
    recs.push_back(test::make_effect_drop(spec).record);
  }
  const auto d = diagnose::diagnose(recs, diagnose::DiagnoseOptions{});
  EXPECT_TRUE(d.pooled);
  EXPECT_EQ(d.records.size(), 3u);
  EXPECT_EQ(d.named_cause, "rotation_locked");
  EXPECT_GT(d.gain, 0.5);
  // Another speed is another condition: refused.
  auto other = spec;
  other.rpm = spec.rpm + 20;
  recs.push_back(test::make_effect_drop(other).record);
  EXPECT_THROW(diagnose::diagnose(recs, diagnose::DiagnoseOptions{}), InputError);
}

double param(const diagnose::ModelFit& f, const std::string& name) {
  for (const auto& [k, v] : f.parameters)
    if (k == name) return v;
  ADD_FAILURE() << "no parameter " << name << " in " << f.name;
  return NAN;
}

// The draws behind the former misses of the long sweep (docs/diagnosis.md,
// "What the former misses were"): the impact sample timefit chooses with the LSDOF model is
// several samples off on these records, and the extended model must find the
// true one (the first sample of the response in the generator) on its own.
long true_impact(const test::EffectSpec& s) { return long(std::ceil(test::impact_time(s) * s.fs_hz)); }
long fitted_impact(const diagnose::RecordDiagnosis& r, std::size_t candidate) {
  return long(r.ident.timefit.impact_index) + r.candidates[candidate].impact_shift;
}

TEST(Diagnose, SecondModeFindsTheImpactTimefitMisses) {
  // fn 5.5 Hz, zeta 0.18 and a second mass at 16.7 Hz (coupled 4.73 and
  // 19.5 Hz): the fast mode pulls timefit's impact 8 samples early.
  const auto spec = test::draw(test::Effect::second_mode, 1012);
  const auto d = diagnose::diagnose({test::make_effect_drop(spec).record}, diagnose::DiagnoseOptions{});
  const auto& r = d.records[0];
  ASSERT_GE(std::abs(long(r.ident.timefit.impact_index) - true_impact(spec)), 4) << "the case no longer tests this";
  EXPECT_EQ(d.named_cause, "second_mode");
  EXPECT_LE(std::abs(fitted_impact(r, 4) - true_impact(spec)), 1);
  const auto [lo, hi] = test::coupled_hz(spec);
  EXPECT_NEAR(param(r.candidates[4], "fn_hz"), lo, 0.02 * lo);
  EXPECT_NEAR(param(r.candidates[4], "fn2_hz"), hi, 0.02 * hi);
}

TEST(Diagnose, ContactLossFitsALongBounceSequence) {
  // fn 7.1 Hz, zeta 0.058: in the air for 1.07 s of the 3 s, the bounces'
  // timing hangs on fn, zeta and v0 together; timefit's impact 4 samples late.
  const auto spec = test::draw(test::Effect::contact_loss, 1002);
  const auto d = diagnose::diagnose({test::make_effect_drop(spec).record}, diagnose::DiagnoseOptions{});
  const auto& r = d.records[0];
  ASSERT_GE(std::abs(long(r.ident.timefit.impact_index) - true_impact(spec)), 3) << "the case no longer tests this";
  EXPECT_EQ(d.named_cause, "contact_loss");
  EXPECT_EQ(fitted_impact(r, 3), true_impact(spec));
  const auto& f = r.candidates[3];
  EXPECT_NEAR(param(f, "fn_hz"), spec.fn_hz, 0.01 * spec.fn_hz);
  EXPECT_NEAR(param(f, "zeta"), spec.zeta, 0.05 * spec.zeta);
  EXPECT_NEAR(param(f, "v0_mps"), -std::sqrt(2 * spec.g * spec.h_m), 0.02);
  EXPECT_NEAR(param(f, "release_mps2"), spec.g, 0.01 * spec.g);
}

TEST(Diagnose, ExtendedModelsReportTheirParameters) {
  diagnose::DiagnoseOptions opt;
  {
    auto s = test::draw(test::Effect::rotation_locked, 4);
    s.write_angle = true;
    const auto f = diagnose::fit_model(test::make_effect_drop(s).record, "rotation_locked", opt);
    EXPECT_EQ(int(param(f, "order")), s.order);
    EXPECT_NEAR(param(f, "line_amplitude_mps2"), s.line_mps2, 0.1 * s.line_mps2);
    EXPECT_EQ(param(f, "phase_locked_to_wheel_angle"), 1.0);
  }
  {
    auto s = test::draw(test::Effect::dry_friction, 5);
    const auto f = diagnose::fit_model(test::make_effect_drop(s).record, "dry_friction", opt);
    EXPECT_NEAR(param(f, "friction_n"), s.friction_mps2 * s.mass_kg, 0.1 * s.friction_mps2 * s.mass_kg);
  }
  {
    auto s = test::draw(test::Effect::stiffness_nonlinearity, 6);
    const auto f = diagnose::fit_model(test::make_effect_drop(s).record, "stiffness_nonlinearity", opt);
    // Duffing hardening (eps > 0) has a local exponent above 1, softening below.
    EXPECT_EQ(param(f, "stiffness_exponent") > 1.0, s.duffing_eps > 0) << "eps " << s.duffing_eps;
  }
  {
    auto s = test::draw(test::Effect::contact_loss, 7);
    const auto f = diagnose::fit_model(test::make_effect_drop(s).record, "contact_loss", opt);
    EXPECT_NEAR(param(f, "release_mps2"), s.g, 0.05 * s.g);  // free flight at -g
    EXPECT_GT(param(f, "flight_fraction"), 0.0);
  }
  EXPECT_THROW(diagnose::fit_model(test::make_effect_drop(test::draw(test::Effect::none, 1)).record, "cubic_spline", opt),
               InputError);
}

}  // namespace
