#pragma once
// summary.json's `charge` (issue 14; docs/critical_speed.md): a window's
// charge measures with the facts that make them readable (the Froude number,
// Davis' speed, whether the window was steady, the angle at which the charge
// sits from straight down: for a bed with a flat free surface in a vessel
// centred on the axis, its dynamic angle of repose). Spin runs of the wheel and
// scene runs with charge_measures (the annular drum) write the same keys.
#include <nlohmann/json.hpp>

#include "core/charge_measures.hpp"

namespace pfw::run {

struct ChargeFacts {
  double reference_radius_m = 0;  // R of omega R and of Fr = omega^2 R / g
  k::Vec3 gravity_mps2;           // g (Fr takes |g|; the charge's angle, its direction)
  double sphere_radius_m = 0;
  double near_wall_gap_m = 0;     // fraction_near_wall's distance (2 diameters)
};

nlohmann::json charge_json(const ChargeResult& c, const ChargeFacts& facts);

}  // namespace pfw::run
