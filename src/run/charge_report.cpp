#include "run/charge_report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/units.hpp"

namespace pfw::run {

nlohmann::json charge_json(const ChargeResult& c, const ChargeFacts& f) {
  const double g = k::norm(f.gravity_mps2);
  // The mean centre's angle from straight down, positive the way the wall at
  // the bottom moves (the way a turning vessel lifts its bed). A bed whose
  // free surface is a plane is an annular segment symmetric about the radius
  // through its centre of mass, perpendicular to that plane: this angle is
  // then the surface's tilt, the dynamic angle of repose.
  double angle_deg = std::numeric_limits<double>::quiet_NaN();
  if (g > 0 && c.mean_omega_radps != 0.0 && c.com_offset_mm > 0.0) {
    const k::Vec3 down = f.gravity_mps2 * (1.0 / g);
    k::Vec3 lift = k::cross(c.axis, down) * (c.mean_omega_radps > 0 ? 1.0 : -1.0);
    lift = lift * (1.0 / k::norm(lift));
    angle_deg = std::atan2(k::dot(c.com_offset_m, lift), k::dot(c.com_offset_m, down)) * 180.0 / 3.14159265358979323846;
  }
  const double r_m = f.reference_radius_m;
  const double w = std::fabs(c.mean_omega_radps);
  const auto finite_or_null = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  // Unsteady: the charge's centre moved by more than a tenth of its offset
  // and more than half a sphere radius between the window's halves.
  const double drift_limit_mm = std::max(0.1 * c.com_offset_mm, 0.5e3 * f.sphere_radius_m);
  return {{"com_offset_mm", c.com_offset_mm},
          {"com_drift_mm", finite_or_null(c.com_drift_mm)},
          {"com_angle_from_down_deg", finite_or_null(angle_deg)},
          {"steady", std::isfinite(c.com_drift_mm) && c.com_drift_mm <= drift_limit_mm},
          {"steady_drift_limit_mm", drift_limit_mm},
          {"granular_temperature_mps", c.granular_temperature_mps},
          {"granular_temperature_frac", finite_or_null(c.granular_temperature_frac)},
          {"fraction_near_wall", c.fraction_near_wall},
          {"fraction_corotating", finite_or_null(c.fraction_corotating)},
          {"revolutions_measured", c.revolutions_measured},
          {"window_s", c.window_s},
          {"window_start_s", c.window_start_s},
          {"samples", c.samples},
          {"mean_rpm", units::radps_to_rpm(c.mean_omega_radps)},
          {"reference_radius_m", r_m},
          {"froude_number", w * w * r_m / g},
          {"davis_rpm", units::radps_to_rpm(std::sqrt(g / r_m))},
          {"near_wall_gap_m", f.near_wall_gap_m}};
}

}  // namespace pfw::run
