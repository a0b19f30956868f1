#include "core/charge_measures.hpp"

#include <algorithm>

namespace pfw {

void ChargeMeasures::begin(const Particles& p) {
  std::size_t n = 0;
  for (std::int64_t id : p.id) n = std::max(n, static_cast<std::size_t>(id) + 1);
  present_.assign(n, 0);
  for (std::int64_t id : p.id) present_[static_cast<std::size_t>(id)] = 1;
  near_throughout_ = present_;
  last_angle_rad_.assign(n, 0.0);
  turned_rad_.assign(n, 0.0);
}

ChargeResult ChargeMeasures::result() const {
  ChargeResult r;
  r.samples = samples_;
  if (samples_ == 0) return r;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  const double pi = 3.14159265358979323846;
  r.window_s = last_time_s_ - first_time_s_;
  r.window_start_s = first_time_s_;
  r.mean_omega_radps = r.window_s > 0 ? vessel_turned_rad_ / r.window_s : last_omega_radps_;
  r.revolutions_measured = std::fabs(vessel_turned_rad_) / (2.0 * pi);
  // The mean offset vector over the window and over each half of it.
  auto mean_offset = [&](std::size_t from, std::size_t to) {
    k::Vec3 m{0, 0, 0};
    for (std::size_t s = from; s < to; ++s) m = m + k::Vec3{com_offsets_m_[3 * s], com_offsets_m_[3 * s + 1], com_offsets_m_[3 * s + 2]};
    return to > from ? m * (1.0 / static_cast<double>(to - from)) : m;
  };
  const std::size_t n = sample_times_s_.size();
  // The time mean over the window (the trapezoid rule: its two end samples
  // half each, so a window of whole turns weighs every angle the same).
  k::Vec3 integral{0, 0, 0};
  for (std::size_t s = 0; s + 1 < n; ++s) {
    const k::Vec3 a{com_offsets_m_[3 * s], com_offsets_m_[3 * s + 1], com_offsets_m_[3 * s + 2]};
    const k::Vec3 b{com_offsets_m_[3 * s + 3], com_offsets_m_[3 * s + 4], com_offsets_m_[3 * s + 5]};
    integral = integral + (0.5 * (sample_times_s_[s + 1] - sample_times_s_[s])) * (a + b);
  }
  r.com_offset_m = r.window_s > 0 ? integral * (1.0 / r.window_s) : mean_offset(0, n);
  r.com_offset_mm = 1e3 * k::norm(r.com_offset_m);
  r.axis = axis_;
  // The first and the last floor(revolutions / 2) whole revolutions, counted
  // in samples (they are even in the vessel's turn; their times carry up to a
  // step's jitter, which a cut by time would let add or drop a sample). A
  // window of N revolutions ends on the sample at or before the N-th turn,
  // so it may measure up to one sample's turn short of N: counted as N (a
  // window of 2 measured 1.998, and its drift was once never computed).
  const double turn_per_sample = n > 1 ? r.revolutions_measured / static_cast<double>(n - 1) : 0.0;
  const double whole = std::floor((r.revolutions_measured + turn_per_sample) / 2.0 + 1e-9);
  r.com_drift_mm = nan;
  if (whole >= 1.0 && n > 1 && r.window_s > 0) {
    const double per_rev = 2.0 * pi / std::fabs(r.mean_omega_radps) / (r.window_s / static_cast<double>(n - 1));
    const auto span = static_cast<std::size_t>(std::llround(whole * per_rev));
    if (span > 0 && span < n) r.com_drift_mm = 1e3 * k::norm(mean_offset(n - span, n) - mean_offset(0, span));
  }
  r.granular_temperature_mps = std::sqrt(sum_rel_speed_sq_ / static_cast<double>(particle_samples_));
  const double w = std::fabs(r.mean_omega_radps);
  r.granular_temperature_frac = w > 0 ? r.granular_temperature_mps / (w * reference_radius_m_) : nan;
  std::size_t ids = 0, near = 0, corot = 0;
  for (std::size_t id = 0; id < near_throughout_.size(); ++id) {
    if (!present_[id]) continue;
    ++ids;
    near += near_throughout_[id];
    if (r.window_s > 0 && w > 0) {
      const double wi = turned_rad_[id] / r.window_s;
      corot += std::fabs(wi - r.mean_omega_radps) <= kCorotatingTolerance * w;
    }
  }
  r.fraction_near_wall = ids ? static_cast<double>(near) / static_cast<double>(ids) : nan;
  r.fraction_corotating = ids && w > 0 && r.window_s > 0 ? static_cast<double>(corot) / static_cast<double>(ids) : nan;
  return r;
}

}  // namespace pfw
