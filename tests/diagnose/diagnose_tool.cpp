// Test helper (not installed) for the diagnosis stage:
//   pfw_diagnose_tool sweep N [FIRST_SEED] [EFFECT]
//       N seeded draws per effect (all effects, or one); prints the named
//       cause counts, detection and false-alarm rates with their binomial
//       95 % lower/upper bounds, and gains; exit 1 if a claimed rate fails.
//   pfw_diagnose_tool thesis OUTDIR
//       the records and tables of docs/thesis_numbers.md
//   pfw_diagnose_tool make OUT.csv EFFECT SEED [NOISE_SEED]
//       one drawn record (NOISE_SEED: the same draw with other noise) (effect names as in the catalogue, or none,
//       quadratic_damping).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "common/units.hpp"
#include "diagnose/diagnose.hpp"
#include "synthetic_effects.hpp"

using namespace pfw;

namespace {
const test::Effect kAll[] = {test::Effect::none,          test::Effect::rotation_locked, test::Effect::stiffness_nonlinearity,
                             test::Effect::dry_friction,  test::Effect::contact_loss,    test::Effect::second_mode,
                             test::Effect::quadratic_damping};

bool parse_effect(const std::string& s, test::Effect& e) {
  for (auto x : kAll)
    if (s == test::effect_name(x)) {
      e = x;
      return true;
    }
  return false;
}

// Clopper-Pearson bounds of a binomial proportion k / n at 95 % one-sided,
// by bisection on the binomial tail (exact, no normal approximation).
double binom_cdf(int k, int n, double p) {
  double s = 0;
  for (int i = 0; i <= k; ++i) s += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) +
                                            i * std::log(p) + (n - i) * std::log1p(-p));
  return s;
}
double lower95(int k, int n) {  // P(X >= k | p) = 0.05
  if (k == 0) return 0.0;
  double lo = 0, hi = 1;
  for (int it = 0; it < 60; ++it) {
    const double m = 0.5 * (lo + hi);
    (1.0 - binom_cdf(k - 1, n, m) < 0.05 ? lo : hi) = m;
  }
  return lo;
}
double upper95(int k, int n) {  // P(X <= k | p) = 0.05
  if (k == n) return 1.0;
  double lo = 0, hi = 1;
  for (int it = 0; it < 60; ++it) {
    const double m = 0.5 * (lo + hi);
    (binom_cdf(k, n, m) > 0.05 ? lo : hi) = m;
  }
  return hi;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc >= 3 && std::string(argv[1]) == "sweep") {
    const int n = std::atoi(argv[2]);
    const unsigned first = argc >= 4 ? unsigned(std::atoi(argv[3])) : 1u;
    std::vector<test::Effect> effects(std::begin(kAll), std::end(kAll));
    if (argc >= 5) {
      test::Effect e;
      if (!parse_effect(argv[4], e)) return 2;
      effects = {e};
    }
    const bool verbose = std::getenv("PFW_DIAGNOSE_VERBOSE") != nullptr;
    diagnose::DiagnoseOptions opt;
    bool ok = true;
    for (auto e : effects) {
      std::map<std::string, int> counts;
      double gain_sum = 0, gain_min = 1e9, gain_max = -1e9;
      int named_ok = 0;
      std::vector<double> cand_p, lb_p;  // clean records: the calibration data
      const auto t0 = std::chrono::steady_clock::now();
      // Clean records: three times the draws (the false-alarm rate is the small one).
      const int ne = e == test::Effect::none ? 3 * n : n;
      for (int i = 0; i < ne; ++i) {
        auto spec = test::draw(e, first + unsigned(i));
        if (std::getenv("PFW_NOISELESS")) spec.noise_sd_mps2 = spec.line35_mps2 = spec.line70_mps2 = 0.0;
        const auto gen = test::make_effect_drop(spec);
        const auto d = diagnose::diagnose({gen.record}, opt);
        if (e == test::Effect::none) {
          // The smallest p-value of a candidate that passes every other test
          // (gain, AICc, plausibility): significant at any alpha above it.
          double pm = 1.0;
          for (std::size_t j = 0; j < d.verdicts.size(); ++j) {
            const auto& v = d.verdicts[j];
            if (v.applicable && v.gain >= opt.min_gain && v.delta_aicc < 0 && d.records[0].candidates[j].plausible)
              pm = std::min(pm, v.p_value);
          }
          cand_p.push_back(pm);
          lb_p.push_back(d.baseline_pooled.ljung_box_p);
        }
        ++counts[d.named_cause];
        const std::string want = e == test::Effect::quadratic_damping ? "" : test::effect_name(e);
        const bool right = e == test::Effect::quadratic_damping ? !diagnose::is_candidate(d.named_cause)
                                                                : d.named_cause == want;
        named_ok += right;
        gain_sum += d.gain;
        gain_min = std::min(gain_min, d.gain);
        gain_max = std::max(gain_max, d.gain);
        if (verbose || !right) {
          std::printf("  %-24s seed %4u fn %6.3f zeta %5.3f rpm %5.1f -> %-22s gain %+.3f |", test::effect_name(e),
                      spec.seed, spec.fn_hz, spec.zeta, spec.rpm, d.named_cause.c_str(), d.gain);
          std::printf(" LB p %.2g noise %.3f base_ho %.3f |", d.baseline_pooled.ljung_box_p, d.records[0].noise_floor_mps2,
                      d.baseline_pooled.heldout_rms_mps2);
          for (const auto& v : d.verdicts)
            if (v.applicable) std::printf(" %s p=%.1e g=%+.3f ho=%.3f%s%s", v.name.substr(0, 6).c_str(), v.p_value, v.gain, v.heldout_rms_mps2,
                                          v.significant ? "S" : "", v.explains ? "E" : "");
          std::printf("\n");
        }
      }
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("%-24s n %4d  right %4d (%.1f %%, 95 %% bounds [%.3f, %.3f])  gain mean %+.3f [%+.3f, %+.3f]  %.2f s/record\n",
                  test::effect_name(e), ne, named_ok, 100.0 * named_ok / ne, lower95(named_ok, ne), upper95(named_ok, ne),
                  gain_sum / ne, gain_min, gain_max, secs / ne);
      if (!cand_p.empty()) {
        std::printf("    calibration on %zu clean records: share with a candidate significant at alpha", cand_p.size());
        for (double a : {1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
          int k = 0;
          for (double v : cand_p) k += v < a;
          std::printf("  %.0e: %d", a, k);
        }
        std::printf("\n    share with Ljung-Box p below");
        for (double a : {1e-2, 1e-3, 1e-4}) {
          int k = 0;
          for (double v : lb_p) k += v < a;
          std::printf("  %.0e: %d", a, k);
        }
        std::printf("\n");
      }
      std::printf("    named:");
      for (const auto& [k, v] : counts) std::printf(" %s=%d", k.c_str(), v);
      std::printf("\n");
      // Claims checked by the long sweep (docs/diagnosis.md): >= 95 % named
      // right per catalogue effect, <= 2 % false alarms on clean records,
      // no catalogue name for quadratic damping in >= 95 %.
      const double rate = double(named_ok) / ne;
      if (e == test::Effect::none ? rate < 0.98 : rate < 0.95) ok = false;
    }
    return ok ? 0 : 1;
  }
  if ((argc == 5 || argc == 6) && std::string(argv[1]) == "make") {
    test::Effect e;
    if (!parse_effect(argv[3], e)) return 2;
    auto spec = test::draw(e, unsigned(std::atoi(argv[4])));
    if (argc == 6) spec.seed = unsigned(std::atoi(argv[5]));  // same wheel, other noise
    const auto gen = test::make_effect_drop(spec);
    const auto [lo, hi] = test::coupled_hz(spec);
    std::fprintf(stderr,
                 "%s fn %.4g zeta %.4g rpm %.4g order %d line %.3g eps %.3g friction %.3g f2 %.4g zeta2 %.3g mu %.3g "
                 "(coupled %.4g, %.4g Hz) cq %.3g flight %d stop %.3g\n",
                 test::effect_name(e), spec.fn_hz, spec.zeta, spec.rpm, spec.order, spec.line_mps2, spec.duffing_eps,
                 spec.friction_mps2, spec.f2_hz, spec.zeta2, spec.mass_ratio, lo, hi, spec.cq_per_m,
                 gen.flight_samples, gen.stop_time_s);
    ident::write_record_csv(argv[2], gen.record);
    return 0;
  }
  if (argc == 3 && std::string(argv[1]) == "thesis") {
    // Synthetic records from Table 4-1 (configs/measured/rdt_parameters.csv):
    // a purely linear wheel with each row's identified k, zeta and mass,
    // through the thesis's own pipeline (PIA) and the diagnosis; then the
    // 131 rpm case as a rotation-locked line at twice the 2.18 Hz rotation.
    struct Row {
      double fill, mass, rpm, k_kn, zeta, fd_hz;
    };
    const Row rows[] = {{80, 32.88, 0, 691.5, 0.92, 3.6386},    {80, 32.88, 44, 222.3, 0.8767, 3.8656},
                        {80, 32.88, 87, 109.0, 0.6602, 3.2610}, {80, 32.88, 131, 21.70, 0.0346, 3.9859},
                        {90, 34.55, 0, 762.2, 0.9156, 3.6292},  {90, 34.55, 44, 415.6, 0.8350, 4.0385},
                        {90, 34.55, 87, 42.09, 0.7971, 3.3428}, {90, 34.55, 131, 21.72, 0.0269, 3.9859}};
    const std::string dir = argv[2];
    diagnose::DiagnoseOptions opt;
    std::printf("| fill %% | rpm | linear wheel fn_hz | zeta (table) | PIA fd_hz | PIA zeta | table fd_hz | timefit fn_hz | timefit zeta | diagnosis | record |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& r : rows) {
      test::EffectSpec s;
      s.fn_hz = std::sqrt(r.k_kn * 1e3 / r.mass) / units::kTwoPi;
      s.zeta = r.zeta;
      s.mass_kg = r.mass;
      s.rpm = r.rpm;
      s.seed = 1;
      auto rec = test::make_effect_drop(s).record;
      rec.metadata["fill_pct"] = std::to_string(int(r.fill));
      char name[128];
      std::snprintf(name, sizeof name, "%s/thesis_linear_%d_%d.csv", dir.c_str(), int(r.fill), int(r.rpm));
      ident::write_record_csv(name, rec);
      const auto id = ident::identify(rec, opt.ident);
      const auto d = diagnose::diagnose({rec}, opt);
      std::printf("| %g | %g | %.2f | %.4g | %.3f | %.4f | %.4g | %.3f | %.4f | %s | %s |\n", r.fill, r.rpm, s.fn_hz,
                  r.zeta, id.pia.params.fd_hz, id.pia.params.zeta, r.fd_hz, id.timefit.params.fn_hz,
                  id.timefit.params.zeta, d.named_cause.c_str(), name + dir.size() + 1);
    }
    // The same rows, the linear wheel built from the printed (fd, zeta)
    // pair instead of k: fn = fd / sqrt(1 - zeta^2).
    std::printf("\n| fill %% | rpm | linear wheel fn_hz (from fd, zeta) | zeta (table) | PIA fd_hz | PIA zeta | table fd_hz | diagnosis |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    for (const auto& r : rows) {
      test::EffectSpec s;
      s.fn_hz = r.fd_hz / std::sqrt(1 - r.zeta * r.zeta);
      s.zeta = r.zeta;
      s.mass_kg = r.mass;
      s.rpm = r.rpm;
      s.seed = 1;
      auto rec = test::make_effect_drop(s).record;
      const auto id = ident::identify(rec, opt.ident);
      const auto d = diagnose::diagnose({rec}, opt);
      std::printf("| %g | %g | %.2f | %.4g | %.3f | %.4f | %.4g | %s |\n", r.fill, r.rpm, s.fn_hz, r.zeta,
                  id.pia.params.fd_hz, id.pia.params.zeta, r.fd_hz, d.named_cause.c_str());
    }
    // 131 rpm, 90 % fill: a moderately damped linear wheel (the thesis's
    // ADAMS twin had fn 2 Hz) with the two carcass bulges rolled out at
    // twice the rotation frequency, 2 x 131 / 60 = 4.37 Hz.
    std::printf("\n| case | PIA fd_hz | PIA zeta | timefit fn_hz | timefit zeta | named cause | order | line_hz | line amplitude (m/s^2) | mode fn_hz, zeta under the line | gain | record |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (double line : {2.0, 5.0, 10.0}) {
      test::EffectSpec s;
      s.effect = test::Effect::rotation_locked;
      s.fn_hz = 2.0;
      s.zeta = 0.2;
      s.mass_kg = 34.55;
      s.rpm = 131;
      s.order = 2;
      s.line_mps2 = line;
      s.write_angle = true;
      s.seed = 1;
      auto rec = test::make_effect_drop(s).record;
      char name[128];
      std::snprintf(name, sizeof name, "%s/thesis_bulges_90_131_line%g.csv", dir.c_str(), line);
      ident::write_record_csv(name, rec);
      const auto id = ident::identify(rec, opt.ident);
      const auto d = diagnose::diagnose({rec}, opt);
      double order = 0, lhz = 0, amp = 0, mfn = 0, mz = 0;
      for (const auto& [k, v] : d.records[0].candidates[0].parameters) {
        if (k == "order") order = v;
        if (k == "line_hz") lhz = v;
        if (k == "line_amplitude_mps2") amp = v;
        if (k == "fn_hz") mfn = v;
        if (k == "zeta") mz = v;
      }
      std::printf("| fn 2 Hz, zeta 0.2 + line %g m/s^2 | %.3f | %.4f | %.3f | %.4f | %s | %g | %.3f | %.3g | %.3f, %.3f | %.3f | %s |\n",
                  line, id.pia.params.fd_hz, id.pia.params.zeta, id.timefit.params.fn_hz, id.timefit.params.zeta,
                  d.named_cause.c_str(), order, lhz, amp, mfn, mz, d.gain, name + dir.size() + 1);
    }
    return 0;
  }
  std::fprintf(stderr, "usage: pfw_diagnose_tool sweep N [FIRST_SEED] [EFFECT] | make OUT.csv EFFECT SEED [NOISE_SEED]\n");
  return 1;
}
