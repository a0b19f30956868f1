#include "diagnose/segment.hpp"

#include <algorithm>
#include <cmath>

#include "common/units.hpp"

namespace pfw::diagnose {
namespace {

// The segment starts this long before the release where the record has a
// hold: the model then carries the hold -> free-fall step, whose ringing
// through the order-12 filter (pole time constant ~45 ms) still reaches
// 0.1 m/s^2 at the impact after a 0.176 s fall. And it is compared with the
// whole record's filtered signal: filtering only the segment put the engine
// lines' edge transients (0.3 m/s^2 rms) into the first 0.1 s after impact.
constexpr double kBeforeReleaseS = 0.1;
// Fitted samples before impact: 20 ms, the filter's pre-echo of the kink.
constexpr double kPreMaskS = 0.02;
// Margin kept from the release and the impact when the noise floor is read
// off the filtered hold or free fall: the order-12 filter's response to the
// 0 -> -g step rings for ~30 ms on either side (zero phase); 0.05 s left
// 0.05 m/s^2 of ringing in a noiseless record.
constexpr double kNoiseMarginS = 0.1;
// Impact samples a model may choose, about the detected impact (the first
// sample that leaves the free-fall band, late on a slow rise): timefit's own
// search range (24 ms before, 3 samples after) widened by the 3 samples of
// the refinement on either side.
constexpr double kImpactBeforeS = 0.03;
constexpr long kImpactAfter = 6;

}  // namespace

PreparedRecord prepare(const ident::Record& rec, const DiagnoseOptions& opt, bool heldout) {
  PreparedRecord pr;
  ident::IdentTrace trace;
  pr.ident = ident::identify(rec, opt.ident, &trace);
  const auto& id = pr.ident;
  const std::size_t impact = id.timefit.impact_index;
  const std::size_t fall = id.impact.fall_start;
  const auto before = std::size_t(std::lround(kBeforeReleaseS * id.fs_hz));
  const std::size_t first = fall > before ? fall - before : 0;
  // Filtfilt's end effects on the record's engine lines (2 m/s^2 at 35 Hz)
  // reach ~0.1 m/s^2 over the last ~40 samples, twice the filtered noise:
  // the segment runs kTailS past the window (where the record has it).
  const std::size_t last = std::min(rec.size(), impact + id.window_n + std::size_t(std::lround(kTailS * id.fs_hz)));
  Segment& s = pr.seg;
  s.n_window = id.window_n;
  s.raw.assign(rec.accel_mps2.begin() + std::ptrdiff_t(first), rec.accel_mps2.begin() + std::ptrdiff_t(last));
  s.n_pre = impact - first;
  s.n_fall = fall - first;
  s.pre_level_mps2 = id.impact.fall_level_mps2;
  s.hold_level_mps2 = 0.0;
  for (std::size_t i = 0; i < s.n_fall; ++i) s.hold_level_mps2 += s.raw[i];
  if (s.n_fall > 0) s.hold_level_mps2 /= double(s.n_fall);
  s.dt_s = 1.0 / id.fs_hz;
  s.fs_hz = id.fs_hz;
  s.gravity_mps2 = id.gravity_mps2;
  s.sos = signal::butter_lowpass(opt.ident.filter_order, opt.ident.cutoff_hz, id.fs_hz);
  s.filtered.assign(trace.filtered.begin() + std::ptrdiff_t(first), trace.filtered.begin() + std::ptrdiff_t(last));
  if (const auto rpm = rec.meta_number("rpm")) s.rotation_hz = units::rpm_to_hz(std::abs(*rpm));
  if (rec.wheel_angle_rad) {
    // Unwrapped, so that k theta is smooth across the 2 pi wrap (cos and sin
    // do not care, but the angle's rate gives f_rot where rpm is missing).
    std::vector<double> th(rec.wheel_angle_rad->begin() + std::ptrdiff_t(first),
                           rec.wheel_angle_rad->begin() + std::ptrdiff_t(last));
    for (std::size_t i = 1; i < th.size(); ++i) {
      double d = th[i] - th[i - 1];
      while (d > units::kPi) d -= units::kTwoPi;
      while (d < -units::kPi) d += units::kTwoPi;
      th[i] = th[i - 1] + d;
    }
    const double rate_hz = (th.back() - th.front()) / (units::kTwoPi * double(th.size() - 1) * s.dt_s);
    if (std::abs(rate_hz) > 0.05) {  // below 3 rpm the wheel is not spinning
      s.wheel_angle_rad = th;
      s.rotation_hz = std::abs(rate_hz);
    }
  }
  {
    const long det = long(id.impact.index) - long(first);
    const long before_n = std::lround(kImpactBeforeS * id.fs_hz);
    s.impact_lo = std::size_t(std::max(long(s.n_fall) + 2, det - before_n));
    s.impact_hi = std::size_t(std::max(long(s.impact_lo), det + kImpactAfter));
    s.n_detected = std::size_t(std::clamp(det, long(s.impact_lo), long(s.impact_hi)));
  }
  const auto block_n = std::max<std::size_t>(1, std::size_t(std::lround(opt.block_s * id.fs_hz)));
  const auto pre_mask = std::size_t(std::lround(kPreMaskS * id.fs_hz));
  for (std::size_t i = s.n_pre > pre_mask ? s.n_pre - pre_mask : 0; i < s.n_pre + s.n_window; ++i) {
    if (i < s.n_pre || !heldout || ((i - s.n_pre) / block_n) % 2 == 0) s.mask.push_back(i);
    else s.heldout.push_back(i);
  }
  // Noise floor: the filtered record over the hold before release, else over
  // the steady part of the free fall.
  const auto margin = std::size_t(std::lround(kNoiseMarginS * id.fs_hz));
  auto rms_about_mean = [&](std::size_t a, std::size_t b) {
    double m = 0;
    for (std::size_t i = a; i < b; ++i) m += trace.filtered[i];
    m /= double(b - a);
    double q = 0;
    for (std::size_t i = a; i < b; ++i) q += (trace.filtered[i] - m) * (trace.filtered[i] - m);
    return std::sqrt(q / double(b - a));
  };
  if (fall > 2 * margin + std::size_t(0.1 * id.fs_hz)) pr.noise_floor_mps2 = rms_about_mean(margin, fall - margin);
  else if (id.impact.index > fall + 2 * margin + 20)
    pr.noise_floor_mps2 = rms_about_mean(fall + margin, id.impact.index - margin);
  return pr;
}

Segment shifted(const Segment& s, int d) {
  Segment o = s;
  o.n_pre = std::size_t(long(s.n_pre) + d);
  o.n_window = std::size_t(long(s.n_window) - d);
  return o;
}

bool impact_allowed(const Segment& s, int d) {
  const long i = long(s.n_pre) + d;
  return i >= long(s.impact_lo) && i <= long(s.impact_hi) && i > long(s.n_fall) + 1;
}

Segment truncated(const Segment& s, std::size_t end) {
  Segment o = s;
  end = std::min(end, s.raw.size());
  o.raw.resize(end);
  o.filtered.resize(end);
  if (o.wheel_angle_rad) o.wheel_angle_rad->resize(end);
  const auto tail = std::size_t(std::lround(kTailS * s.fs_hz));
  o.n_window = std::min(s.n_window, end > s.n_pre + tail ? end - tail - s.n_pre : 0);
  o.mask.clear();
  for (auto i : s.mask)
    if (i < s.n_pre + o.n_window) o.mask.push_back(i);
  o.heldout.clear();
  for (auto i : s.heldout)
    if (i < s.n_pre + o.n_window) o.heldout.push_back(i);
  return o;
}

}  // namespace pfw::diagnose
