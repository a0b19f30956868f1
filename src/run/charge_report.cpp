#include "run/charge_report.hpp"

#include <algorithm>
#include <cmath>

#include "common/units.hpp"

namespace pfw::run {

nlohmann::json charge_json(const ChargeResult& c, const ChargeFacts& f) {
  const double g = f.gravity_mps2;
  const double r_m = f.reference_radius_m;
  const double w = std::fabs(c.mean_omega_radps);
  const auto finite_or_null = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  // Unsteady: the charge's centre moved by more than a tenth of its offset
  // and more than half a sphere radius between the window's halves.
  const double drift_limit_mm = std::max(0.1 * c.com_offset_mm, 0.5e3 * f.sphere_radius_m);
  return {{"com_offset_mm", c.com_offset_mm},
          {"com_drift_mm", finite_or_null(c.com_drift_mm)},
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
