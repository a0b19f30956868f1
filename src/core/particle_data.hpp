#pragma once
// Particle states read from a file (a LAMMPS data file, see
// src/io/lammps_data.hpp), before the core turns them into its Particles store.
// Struct of arrays, one entry per particle, sorted by id.
#include <cstdint>
#include <vector>

namespace pfw {

struct ParticleData {
  std::vector<std::int64_t> id;             // unique, ascending
  std::vector<double> radius_m, density_kg_per_m3;
  std::vector<double> x_m, y_m, z_m;
  // Zero where the file has no Velocities section (then has_velocities = false).
  std::vector<double> vx_mps, vy_mps, vz_mps;
  std::vector<double> wx_radps, wy_radps, wz_radps;
  bool has_velocities = false;

  std::size_t size() const { return id.size(); }
};

}  // namespace pfw
