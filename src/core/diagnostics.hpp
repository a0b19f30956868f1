#pragma once
// What a run reports over time: energies by kind (for the energy balance),
// contact counts and the loads on each wall. Filled by the core, written by
// the I/O layer.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace pfw {

// Energies in joules. Kinetic and elastic are states; the dissipated and work
// terms are running integrals since the start of the run. The balance
//   kinetic + elastic + potential + dissipated_total - work_by_walls = const
//   - work_by_walls - work_by_stiffness_change
// closes up to the integrator's error (tests/core/test_energy.cpp).
struct EnergyLedger {
  double kinetic_translational_j = 0.0;
  double kinetic_rotational_j = 0.0;
  double elastic_normal_j = 0.0;        // Hertz: (8/15) E* sqrt(R*) delta^(5/2)
  double elastic_tangential_j = 0.0;    // Mindlin spring: |F_t|^2 / (2 S_t)
  double elastic_rolling_j = 0.0;       // rolling spring (EPSD)
  double potential_gravity_j = 0.0;     // -m g . x, summed
  double dissipated_normal_damping_j = 0.0;
  double dissipated_tangential_damping_j = 0.0;
  double dissipated_sliding_friction_j = 0.0;
  double dissipated_rolling_j = 0.0;
  double work_by_walls_j = 0.0;         // work the moving walls did on the particles
  // Energy the tangential and rolling springs gained because their
  // stiffness follows the overlap (Mindlin history model; kernels/.../
  // mindlin_tangential.hpp). Not physical work: the model's own imbalance,
  // reported so that the balance closes and its size is visible.
  double work_by_stiffness_change_j = 0.0;

  double dissipated_total_j() const {
    return dissipated_normal_damping_j + dissipated_tangential_damping_j +
           dissipated_sliding_friction_j + dissipated_rolling_j;
  }
  double elastic_total_j() const {
    return elastic_normal_j + elastic_tangential_j + elastic_rolling_j;
  }
  double kinetic_total_j() const { return kinetic_translational_j + kinetic_rotational_j; }
};

// Force and torque that the particles exert on one wall, lab frame; torque
// about the wall's motion axis point.
struct WallLoad {
  std::array<double, 3> force_n{0.0, 0.0, 0.0};
  std::array<double, 3> torque_nm{0.0, 0.0, 0.0};
};

struct SeriesSample {
  std::int64_t step = 0;
  double time_s = 0.0;
  EnergyLedger energy;
  std::int64_t particle_contacts = 0;   // particle-particle contacts
  std::int64_t wall_contacts = 0;       // particle-wall contacts
  std::vector<WallLoad> wall_loads;     // one per wall, in config order
};

}  // namespace pfw
