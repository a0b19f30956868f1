#pragma once
// The drop segment every model of the diagnosis is compared on, cut from a
// record as timefit cuts it, with its fitted and held-out samples.
#include <optional>
#include <vector>

#include "diagnose/diagnose.hpp"
#include "ident/identify.hpp"
#include "ident/record.hpp"
#include "signal/butterworth.hpp"

namespace pfw::diagnose {

// Samples modelled but not counted after the window: filtfilt's end effects
// on the record's engine lines would otherwise count as misfit of a model
// that has no lines (before impact, only the last 20 ms are counted).
inline constexpr double kTailS = 0.1;

struct Segment {
  std::vector<double> raw;       // record from n_pre samples before impact to window end
  std::vector<double> filtered;  // the whole record's sosfiltfilt over the segment (no edge effects)
  std::size_t n_pre = 0;         // samples before the impact sample
  std::size_t n_window = 0;      // window samples from n_pre on; the rest is a tail that keeps
                                 // the filter's end effect out of the window (modelled, not counted)
  double pre_level_mps2 = 0;     // free-fall plateau
  std::size_t n_fall = 0;        // first free-fall sample (the release); before it the hold
  double hold_level_mps2 = 0;    // mean of the hold before release (0 for an ideal record)
  double dt_s = 0, fs_hz = 0, gravity_mps2 = 9.80665;
  signal::Sos sos;
  std::optional<std::vector<double>> wheel_angle_rad;  // over the segment, when the record has it
  double rotation_hz = 0;                              // rpm / 60 (0: not spinning)
  std::vector<std::size_t> mask;                       // samples the residual uses (fitted blocks)
  std::vector<std::size_t> heldout;                    // held-out blocks (not used by the fit)
  // Impact samples (values of n_pre) a model may choose: timefit's search
  // range about the detected impact, widened by 3 samples on either side.
  std::size_t impact_lo = 0, impact_hi = 0;
  std::size_t n_detected = 0;  // the detected impact (ident::detect_impact) as an n_pre
};

// A record made ready for the diagnosis: its identification, its segment and
// the noise floor of its filtered acceleration.
struct PreparedRecord {
  ident::IdentResult ident;
  Segment seg;
  double noise_floor_mps2 = 0;  // 0 where the record has no steady hold or free fall to read it off
};

// heldout: split the window into fitted and held-out blocks (diagnose), or
// fit the whole window (fit_model).
PreparedRecord prepare(const ident::Record& rec, const DiagnoseOptions& opt, bool heldout);

// The segment with the model's impact moved by d samples; the fitted and
// held-out samples stay the same, so sums of squares stay comparable.
Segment shifted(const Segment& s, int d);
// Whether a model may put its impact d samples from the segment's.
bool impact_allowed(const Segment& s, int d);
// The segment cut at sample `end` (the model's filter end effect then falls
// on the last kTailS, which the mask leaves out).
Segment truncated(const Segment& s, std::size_t end);

}  // namespace pfw::diagnose
