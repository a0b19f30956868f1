#pragma once
// The chainmail carcass as a net of point masses joined by tension-only links
// (kernels/pfw/kernels/tension_link.hpp): the mass of the rings sits at the
// nodes, the links carry tension only, and fixed nodes (the beads, clamped to
// the rim) follow a prescribed position. First piece of issue 3: the net on
// its own, integrated by velocity Verlet; the coupling to the spheres and the
// rim comes with the wheel.
#include <cstdint>
#include <vector>

#include "pfw/kernels/vec3.hpp"

namespace pfw::wheel {

struct ChainmailLink {
  std::uint32_t a = 0, b = 0;
  double rest_length_m = 0;
};

class ChainmailNet {
public:
  // Adds a node of mass mass_kg at x; fixed nodes do not move.
  std::uint32_t add_node(k::Vec3 x_m, double mass_kg, bool fixed);
  void add_link(std::uint32_t a, std::uint32_t b, double rest_length_m);

  // Link stiffness (N/m) and dashpot (N s/m); the same for every link.
  void set_link_law(double stiffness_n_per_m, double damping_ns_per_m);

  // One velocity Verlet step under gravity (and the external forces set with
  // set_external_force, e.g. from sphere contacts).
  void step(double dt_s, k::Vec3 gravity_mps2);

  // Largest step for which the stiffest link stays stable: 2 sqrt(m_min / (2 k))
  // (two nodes of mass m on a spring: omega = sqrt(2 k / m)).
  double stable_step_s() const;

  std::size_t nodes() const { return x_.size(); }
  const std::vector<k::Vec3>& positions() const { return x_; }
  const std::vector<k::Vec3>& velocities() const { return v_; }
  const std::vector<ChainmailLink>& links() const { return links_; }
  // Tension of each link at the last force evaluation, N (never negative).
  const std::vector<double>& tensions() const { return tension_; }
  double kinetic_energy_j() const;
  double total_mass_kg() const;
  double elastic_energy_j() const { return elastic_j_; }
  double dissipated_j() const { return dissipated_j_; }
  void set_external_force(std::uint32_t node, k::Vec3 f_n) { ext_[node] = f_n; forces_ready_ = false; }
  // For static solutions by dynamic relaxation (kinetic damping).
  void zero_velocities() { for (k::Vec3& v : v_) v = {}; }

private:
  void compute_forces(k::Vec3 gravity_mps2);

  std::vector<k::Vec3> x_, v_, f_, ext_;
  std::vector<double> mass_;
  std::vector<std::uint8_t> fixed_;
  std::vector<ChainmailLink> links_;
  std::vector<double> tension_;
  double k_ = 0, c_ = 0;
  double elastic_j_ = 0, dissipated_j_ = 0, damping_power_w_ = 0;
  bool forces_ready_ = false;
};

}  // namespace pfw::wheel
