#pragma once
// The state of a charge in a turning vessel (a drum, the wheel), measured
// from its particles alone, over a window of whole revolutions (issue 14;
// docs/critical_speed.md):
//
//   com_offset_mm               |time mean over the window (trapezoid) of the
//                               charge's centre of mass offset from the axis|
//                               (the offset in the plane across the axis), mm. A charge
//                               pressed evenly against the wall is centred:
//                               the offset falls towards 0 past the critical speed.
//   com_drift_mm                |mean offset over the window's last whole
//                               revolutions - over its first|, mm (each
//                               span floor(revolutions / 2) whole
//                               revolutions, so that a lopsided charge
//                               turning rigidly with the vessel, whose lab
//                               offset goes round with it, cancels in each):
//                               large when the charge is still changing (the
//                               run is flagged unsteady); NaN under 2 revolutions.
//   granular_temperature_mps    rms over particles and samples of the
//                               velocity relative to the vessel's rigid
//                               rotation, |v - omega x (x - axis)|, m/s
//   granular_temperature_frac   the same over omega R (R: the reference radius);
//                               NaN at rest
//   fraction_near_wall          fraction of particles whose surface stays
//                               within near_wall_gap_m (2 diameters) of the
//                               outer wall at every sample of the window
//   fraction_corotating         fraction whose mean angular velocity about
//                               the axis over the window is within 5 % of the
//                               vessel's; NaN at rest
//   revolutions_measured        the window in revolutions of the vessel
//
// Pure accumulation over samples; the caller says when to sample (often
// enough that no particle turns half a revolution between samples) and how
// far each particle is from the wall. State for checkpoints in state_fields.
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/particles.hpp"
#include "pfw/kernels/vec3.hpp"

namespace pfw {

struct ChargeAxis {
  k::Vec3 point_m;
  k::Vec3 direction;      // unit
  double omega_radps = 0; // the vessel's angular velocity about direction (signed)
};

struct ChargeResult {
  double com_offset_mm = 0, com_drift_mm = 0;
  double granular_temperature_mps = 0, granular_temperature_frac = 0;
  double fraction_near_wall = 0, fraction_corotating = 0;
  double revolutions_measured = 0;
  double window_s = 0, window_start_s = 0, mean_omega_radps = 0;
  std::int64_t samples = 0;
  k::Vec3 com_offset_m;   // the time-mean offset vector (com_offset_mm is its length)
  k::Vec3 axis{0, 0, 1};  // the vessel's axis (unit)
};

class ChargeMeasures {
public:
  // Fraction of the vessel's angular velocity within which a particle co-rotates.
  static constexpr double kCorotatingTolerance = 0.05;

  ChargeMeasures() = default;
  // reference_radius_m: R of omega R (the vessel's outer radius);
  // near_wall_gap_m: the near-wall distance (2 diameters).
  ChargeMeasures(double reference_radius_m, double near_wall_gap_m)
      : reference_radius_m_(reference_radius_m), near_wall_gap_m_(near_wall_gap_m) {}

  // One sample at time_s; wall_gap_m(i) is the distance from particle slot
  // i's surface to the outer wall, m.
  template <class WallGap>
  void sample(const Particles& p, const ChargeAxis& axis, double time_s, WallGap&& wall_gap_m);

  bool started() const { return samples_ > 0; }
  std::int64_t samples() const { return samples_; }
  double window_s() const { return samples_ > 0 ? last_time_s_ - first_time_s_ : 0.0; }
  double first_time_s() const { return first_time_s_; }
  // Whether a sample is due at time t, one every every_s from the first (so
  // the sample times follow from the state: a resumed run samples where the
  // whole one did).
  bool due(double t_s, double every_s) const {
    return samples_ == 0 || t_s >= first_time_s_ + static_cast<double>(samples_) * every_s - 1e-12;
  }
  // Whether the samples so far span a window of window_s.
  bool covers(double window_s) const { return samples_ > 0 && this->window_s() >= window_s - 1e-9; }
  double near_wall_gap_m() const { return near_wall_gap_m_; }
  ChargeResult result() const;

  template <class Archive, class Self>
  static void state_fields(Archive& ar, Self& s) {
    ar.field("reference_radius_m", s.reference_radius_m_);
    ar.field("near_wall_gap_m", s.near_wall_gap_m_);
    ar.field("present", s.present_);
    ar.field("near_throughout", s.near_throughout_);
    ar.field("last_angle_rad", s.last_angle_rad_);
    ar.field("turned_rad", s.turned_rad_);
    ar.field("com_offsets_m", s.com_offsets_m_);
    ar.field("sample_times_s", s.sample_times_s_);
    ar.field("sum_rel_speed_sq", s.sum_rel_speed_sq_);
    ar.field("particle_samples", s.particle_samples_);
    ar.field("vessel_turned_rad", s.vessel_turned_rad_);
    ar.field("first_time_s", s.first_time_s_);
    ar.field("last_time_s", s.last_time_s_);
    ar.field("last_omega_radps", s.last_omega_radps_);
    ar.field("samples", s.samples_);
    ar.field("axis", s.axis_);
  }
  template <class W> void save_state(W& w) const { state_fields(w, *this); }
  template <class R> void load_state(R& r) { state_fields(r, *this); }

private:
  void begin(const Particles& p);
  double reference_radius_m_ = 1.0, near_wall_gap_m_ = 0.0;
  // Per particle id (present: the id is one of the charge's).
  std::vector<std::uint8_t> present_, near_throughout_;
  std::vector<double> last_angle_rad_, turned_rad_;
  // Per sample: the offset vector (3 components) and the time.
  std::vector<double> com_offsets_m_, sample_times_s_;
  double sum_rel_speed_sq_ = 0;
  std::int64_t particle_samples_ = 0;
  double vessel_turned_rad_ = 0;  // integral of omega dt (trapezoid over samples)
  double first_time_s_ = 0, last_time_s_ = 0, last_omega_radps_ = 0;
  std::int64_t samples_ = 0;
  k::Vec3 axis_{0, 0, 1};
};

template <class WallGap>
void ChargeMeasures::sample(const Particles& p, const ChargeAxis& axis, double time_s, WallGap&& wall_gap_m) {
  if (samples_ == 0) begin(p);
  const k::Vec3 a = axis.direction;
  // A basis (e1, e2) of the plane across the axis, for the particles' angles.
  const k::Vec3 helper = std::fabs(a.x) < 0.9 ? k::Vec3{1, 0, 0} : k::Vec3{0, 1, 0};
  const k::Vec3 c = k::cross(helper, a);
  const k::Vec3 e1 = c * (1.0 / k::norm(c));
  const k::Vec3 e2 = k::cross(a, e1);
  const double w = axis.omega_radps;
  k::Vec3 com{0, 0, 0};
  double mass = 0;
  const double pi = 3.14159265358979323846;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::size_t id = static_cast<std::size_t>(p.id[i]);
    const k::Vec3 r = k::Vec3{p.x_m[i], p.y_m[i], p.z_m[i]} - axis.point_m;
    const k::Vec3 across = r - a * k::dot(r, a);
    com = com + across * p.mass_kg[i];
    mass += p.mass_kg[i];
    const k::Vec3 v_rigid = k::cross(a * w, r);
    const k::Vec3 v_rel = k::Vec3{p.vx_mps[i], p.vy_mps[i], p.vz_mps[i]} - v_rigid;
    sum_rel_speed_sq_ += k::dot(v_rel, v_rel);
    const double angle = std::atan2(k::dot(across, e2), k::dot(across, e1));
    if (samples_ > 0) {
      double d = angle - last_angle_rad_[id];
      d -= 2.0 * pi * std::round(d / (2.0 * pi));  // the shorter way round
      turned_rad_[id] += d;
    }
    last_angle_rad_[id] = angle;
    if (wall_gap_m(i) > near_wall_gap_m_) near_throughout_[id] = 0;
  }
  particle_samples_ += static_cast<std::int64_t>(p.size());
  com = mass > 0 ? com * (1.0 / mass) : com;
  com_offsets_m_.insert(com_offsets_m_.end(), {com.x, com.y, com.z});
  sample_times_s_.push_back(time_s);
  if (samples_ > 0) vessel_turned_rad_ += 0.5 * (w + last_omega_radps_) * (time_s - last_time_s_);
  else first_time_s_ = time_s;
  last_time_s_ = time_s;
  last_omega_radps_ = w;
  axis_ = a;
  ++samples_;
}

}  // namespace pfw
