#pragma once
// A reduced wheel for the wheel tests: the full-size carcass and rig with
// max_count spheres (larger ones, the same charge volume and mass), the
// benchmark's softened polypropylene, and the materials of configs/rdt/.
#include "wheel/wheel_config.hpp"

namespace pfw::wheel::testing {

inline WheelRunConfig reduced_wheel(std::int64_t max_count, double fill_pct, double rpm) {
  WheelRunConfig c;
  c.source_file = "test";
  c.materials = {
      // name, density, E, nu, restitution, sliding, rolling
      {"pp", 900.0, 1.0e7, 0.3, 0.6, 0.4, 0.0},
      {"steel", 7900.0, 1.93e11, 0.3, 0.6, 0.3, 0.0},
      {"aluminium", 2700.0, 6.9e10, 0.33, 0.6, 0.3, 0.0},
      {"hdpe", 950.0, 0.8e9, 0.46, 0.5, 0.3, 0.0},
  };
  c.fill.max_count = max_count;
  c.fill.fill_pct = fill_pct;
  c.drop.rpm = rpm;
  c.carcass.segments_around = 32;
  c.carcass.segments_meridian = 12;
  return c;
}

}  // namespace pfw::wheel::testing
