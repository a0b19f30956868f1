#pragma once
// The identification stage's entry point: one drop record in, the LSDOF model
// out, by the thesis's PIA and by timefit. Measured records (read from CSV or
// HDF5) and the simulator's virtual accelerometer call this same function.
#include <optional>
#include <string>
#include <vector>

#include "ident/impact.hpp"
#include "ident/pia.hpp"
#include "ident/record.hpp"
#include "ident/stats.hpp"
#include "ident/timefit.hpp"

namespace pfw::ident {

enum class Method { pia, timefit };
const char* method_name(Method m);
std::optional<Method> parse_method(const std::string& s);

struct IdentOptions {
  Method method = Method::pia;  // pia by default: comparable with the thesis's tables
  double window_s = 2.0;        // the thesis analysed ~2 s after impact for iRings (brief)
  int filter_order = signal::kDefaultOrder;
  double cutoff_hz = signal::kDefaultCutoffHz;
  std::optional<double> mass_kg;  // overrides the record's mass_kg
  // Used where the record has no gravity_mps2: standard gravity (the rig is on Earth).
  double default_gravity_mps2 = 9.80665;
  ImpactOptions impact;
  // Throws InputError naming the option, its value and the rule.
  void validate() const;
};

// Whether the PIA and the timefit read the same model. On the certified set
// (docs/identification.md) the PIA's zeta is within 15 % and its fd within
// 5 % of the truth, the timefit's zeta within 5 % and its fn within 2 % (its
// fd within 2.5 %: zeta's 5 % moves sqrt(1 - zeta^2) by under 0.5 % up to
// zeta 0.3). So on a record that set covers the two differ by at most the sum
// of their errors, taken relative to the timefit's value: zeta by (0.15 +
// 0.05) / 0.95 = 21 %, fd by (0.05 + 0.025) / 0.975 = 7.7 %. A larger
// difference says that the record is not an LSDOF decay the set covers (a
// ringing that grows, a response of two modes). Checked only where the
// timefit converged to a decay (zeta > 0); otherwise checked is false.
struct EstimatorAgreement {
  bool checked = false, agree = true;
  double zeta_relative_difference = 0, fd_relative_difference = 0;  // |pia - timefit| / timefit
  std::string note;  // why they disagree; empty when they agree
};
inline constexpr double kAgreeZetaRelative = (0.15 + 0.05) / 0.95;
inline constexpr double kAgreeFdRelative = (0.05 + 0.025) / 0.975;

struct IdentResult {
  std::string file;
  Method method = Method::pia;
  double mass_kg = 0, gravity_mps2 = 0, fs_hz = 0, window_s = 0;
  Impact impact;
  double impact_time_s = 0;
  std::size_t window_n = 0;
  PiaResult pia;
  TimefitResult timefit;
  // Where the PIA can be trusted (docs/identification.md, "The certified
  // set"): 0 < zeta <= 0.3 with the upper half-power frequency fn (1 + zeta)
  // below the filter's cutoff. Its filter floor: the decay rate the PIA
  // returns for a unit impulse through its own filter at this rate and
  // window; a decay of half of it or more (the certified set's largest,
  // zeta 0.3 at fn 18 Hz, is alpha 34 1/s, half the default floor) is the
  // filter's as much as the record's.
  double pia_filter_floor_alpha_per_s = 0;
  bool pia_certified = false, pia_at_filter_floor = false;
  // The two estimators against each other (estimators_agree): a PIA inside
  // its range on a record where the timefit reads another model is not
  // certified either.
  EstimatorAgreement agreement;
  std::string pia_note;  // why not certified; empty when it is
  const LsdofParams& chosen() const { return method == Method::timefit ? timefit.params : pia.params; }
};

// The filtered record, the PIA window and its envelope: what postproc plots.
struct IdentTrace {
  std::vector<double> filtered;  // whole record through the PIA filter
  std::vector<double> envelope;  // Hilbert envelope of the window
};

// Runs both estimators; result.method says which one chosen() reports.
// Throws InputError for a record the stage cannot use (no impact, too short).
IdentResult identify(const Record& record, const IdentOptions& opt, IdentTrace* trace = nullptr);

// Whether a PIA result is to be trusted (IdentResult's pia_certified,
// pia_at_filter_floor and pia_note), from its parameters, the filter's
// cutoff and the filter floor.
struct PiaTrust {
  bool certified = false, at_filter_floor = false;
  std::string note;  // why not certified; empty when it is
};
PiaTrust pia_trust(const LsdofParams& p, double cutoff_hz, double filter_floor_alpha_per_s);

EstimatorAgreement estimators_agree(const LsdofParams& pia, const TimefitResult& timefit);

struct BatchStats {
  int n = 0;
  Summary zeta, fd_hz, fn_hz, alpha_per_s, k_N_per_m, c_Ns_per_m;
  std::optional<ShapiroWilk> zeta_normality;  // n >= 3 and zeta not constant
};
// Statistics of the chosen estimator over several drops of one condition.
BatchStats batch_stats(const std::vector<IdentResult>& results);

}  // namespace pfw::ident
