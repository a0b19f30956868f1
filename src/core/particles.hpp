#pragma once
// Particle state as a struct of arrays: the force and integration loops stream
// through each component contiguously (and a GPU port maps one array to one
// buffer). Index i is the storage slot, which the neighbour search re-sorts for
// locality; `id` is the particle's permanent identity, used in every output.
#include <cstdint>
#include <vector>

namespace pfw {

struct Particles {
  std::vector<std::int64_t> id;
  std::vector<int> species;                 // index into the material table
  std::vector<double> radius_m, mass_kg, inv_mass_per_kg, inv_inertia_per_kg_m2;
  std::vector<double> x_m, y_m, z_m;        // position, lab frame
  std::vector<double> vx_mps, vy_mps, vz_mps;
  std::vector<double> wx_radps, wy_radps, wz_radps;   // angular velocity
  std::vector<double> fx_n, fy_n, fz_n;     // total force of the current step
  std::vector<double> tx_nm, ty_nm, tz_nm;  // total torque of the current step
  std::vector<double> ext_fx_n, ext_fy_n, ext_fz_n;  // external force set by the caller (a load, a probe)

  std::size_t size() const { return id.size(); }
  void resize(std::size_t n);
  // Applies a permutation: new slot k holds old slot order[k].
  void permute(const std::vector<std::size_t>& order);
};

// Mass, inverse mass and inverse moment of inertia of slot i as a solid
// sphere of its radius and the given density.
void set_sphere_mass(Particles& p, std::size_t i, double density_kg_per_m3);

}  // namespace pfw
