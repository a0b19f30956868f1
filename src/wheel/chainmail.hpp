#pragma once
// The chainmail carcass as a net of point masses joined by tension-only links
// (kernels/pfw/kernels/tension_link.hpp): the mass of the rings sits at the
// nodes, the links carry tension only, and fixed nodes (the beads, clamped to
// the rim) follow a prescribed position. The net on its own, integrated by
// velocity Verlet; the coupling to the spheres and the rim is the carcass's
// (carcass.hpp).
#include <cstdint>
#include <functional>
#include <vector>

#include "common/state_archive.hpp"
#include "pfw/kernels/tension_link.hpp"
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

  // Link stiffness (N/m) and dashpot (N s/m); the same for every link,
  // integrated explicitly (stable up to stable_step_s()).
  void set_link_law(double stiffness_n_per_m, double damping_ns_per_m);
  // Compliant links instead: each link its own stiffness and dashpot (N/m,
  // N s/m), solved implicitly within each step (kernels' compliant_link_step:
  // stable at any step, whatever the stiffness), by Gauss-Seidel sweeps in
  // link order until no link's multiplier changes by more than
  // `tolerance` of the largest (or max_sweeps). stable_step_s() is then
  // unlimited; the sweeps and the largest remaining change of the last step
  // are reported (last_sweeps, last_residual).
  void set_compliant_links(std::vector<double> stiffness_n_per_m, std::vector<double> damping_ns_per_m,
                           int max_sweeps, double tolerance);
  bool compliant() const { return compliant_; }
  int last_sweeps() const { return last_sweeps_; }
  double last_residual() const { return last_residual_; }
  // Over all steps so far: the most sweeps a step took, the largest
  // remaining relative change, and the largest elastic strain of a taut
  // link, T / (k L) (how inextensible the taut mail was).
  int max_sweeps() const { return max_sweeps_seen_; }
  double mean_sweeps() const { return solves_ > 0 ? static_cast<double>(total_sweeps_) / static_cast<double>(solves_) : 0.0; }
  // Whether each step's sweeps start from the last step's multipliers (the
  // default) or from zero: the same equations and tolerance, fewer sweeps.
  void set_warm_start(bool on) { warm_start_ = on; }
  // The solve's stopping rule alone (set_compliant_links sets it too).
  void set_link_solve(int max_sweeps, double tolerance) { max_sweeps_ = max_sweeps; tolerance_ = tolerance; }
  double max_residual() const { return max_residual_seen_; }
  double max_link_strain() const { return max_strain_seen_; }
  // The link stretched most beyond its rest length now, by geometry:
  // (|x_b - x_a| - L) / L (negative when every link is slack), and which.
  struct LinkStretch { double strain = -1; std::size_t link = 0; };
  LinkStretch largest_stretch() const;

  // One velocity Verlet step under gravity (and the external forces set with
  // set_external_force, e.g. from sphere contacts): first_half (half kick
  // with the forces of the last evaluation, drift), then, with the fixed
  // nodes and the external forces set for the step's end, second_half
  // (forces at the new state, half kick). A coupled caller (the wheel) does
  // its own work between the two.
  void step(double dt_s, k::Vec3 gravity_mps2) { first_half(dt_s, gravity_mps2); second_half(dt_s, gravity_mps2); }
  void first_half(double dt_s, k::Vec3 gravity_mps2);
  void second_half(double dt_s, k::Vec3 gravity_mps2);

  // Largest step for which the links stay stable: 2 / omega_max with the
  // Gershgorin bound omega_max^2 <= max over free nodes of sum over its links
  // of k (1/m_a + 1/m_b) (exact for two nodes on one link: 2 k / m).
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
  void set_external_forces(const std::vector<k::Vec3>& f_n) { ext_ = f_n; forces_ready_ = false; }
  // Prescribed state of a fixed node at the end of the coming step (ignored
  // for free nodes).
  void set_fixed_state(std::uint32_t node, k::Vec3 x_m, k::Vec3 v_mps);
  // Sets any node's state (an initial condition) and whether it is fixed.
  void set_node_state(std::uint32_t node, k::Vec3 x_m, k::Vec3 v_mps);
  void set_fixed(std::uint32_t node, bool fixed) {
    fixed_[node] = fixed ? 1 : 0;
    forces_ready_ = false;
    coeffs_dt_s_ = -1.0;  // a link's inverse masses changed
  }
  bool is_fixed(std::uint32_t node) const { return fixed_[node] != 0; }
  double node_mass_kg(std::uint32_t node) const { return mass_[node]; }
  // Contact forces added at every force evaluation: hook(x, v, f, dt_s) adds
  // to f; dt_s is the step the forces are for (0 at the first evaluation,
  // which must not advance any contact history).
  using ContactHook = std::function<void(const std::vector<k::Vec3>& x, const std::vector<k::Vec3>& v,
                                         std::vector<k::Vec3>& f, double dt_s)>;
  void set_contact_hook(ContactHook hook) { hook_ = std::move(hook); forces_ready_ = false; }
  // Total force on each node at the last evaluation (for a fixed node: what
  // the links, contacts and external forces put on it).
  const std::vector<k::Vec3>& forces() const { return f_; }
  double potential_energy_j(k::Vec3 gravity_mps2) const;  // -m g . x over the free nodes
  // For static solutions by dynamic relaxation (kinetic damping).
  void zero_velocities() { for (k::Vec3& v : v_) v = {}; }
  // The net's state (common/state_archive.hpp): nodes, forces and the
  // running integrals; its links and masses come from the config.
  void save_state(state::Writer& w) const { state_fields(w, *this); }
  void load_state(state::Reader& r) {
    state_fields(r, *this);
    coeffs_dt_s_ = -1.0;  // the fixed nodes may differ
  }

private:
  template <class Archive, class Self>
  static void state_fields(Archive& ar, Self& s) {
    std::uint64_t nodes = s.x_.size();
    ar.field("nodes", nodes);
    if (nodes != s.x_.size()) throw state::MismatchError("the saved net has " + std::to_string(nodes) + " nodes");
    ar.field("x_m", s.x_); ar.field("v_mps", s.v_); ar.field("f_n", s.f_); ar.field("ext_n", s.ext_);
    ar.field("fixed", s.fixed_); ar.field("tension_n", s.tension_);
    ar.field("elastic_j", s.elastic_j_); ar.field("dissipated_j", s.dissipated_j_);
    ar.field("damping_power_w", s.damping_power_w_); ar.field("damping_power_before_w", s.damping_power_before_w_);
    ar.field("forces_ready", s.forces_ready_);
    ar.field("x_start_m", s.x_start_);
    ar.field("last_sweeps", s.last_sweeps_); ar.field("last_residual", s.last_residual_);
    ar.field("max_sweeps_seen", s.max_sweeps_seen_); ar.field("max_residual_seen", s.max_residual_seen_);
    ar.field("max_strain_seen", s.max_strain_seen_);
    ar.field("lambda", s.lambda_);  // the next step's warm start
    ar.field("total_sweeps", s.total_sweeps_); ar.field("solves", s.solves_);
  }
  void compute_forces(k::Vec3 gravity_mps2, double dt_s);
  void solve_compliant_links(double dt_s);
  std::vector<std::uint32_t> sweep_order() const;

  std::vector<k::Vec3> x_, v_, f_, ext_;
  std::vector<double> mass_;
  std::vector<std::uint8_t> fixed_;
  std::vector<ChainmailLink> links_;
  std::vector<double> tension_;
  ContactHook hook_;
  double k_ = 0, c_ = 0;
  bool compliant_ = false;
  std::vector<double> link_k_, link_c_, lambda_;
  std::vector<k::Vec3> x_start_;  // compliant: the nodes at the start of the step (the end of the last)
  std::vector<k::Vec3> predicted_;  // compliant: the nodes after the drift, before the links' solve
  struct SolveLink {  // a link as the sweeps read it, in their order (sweep_order)
    std::uint32_t a, b, link;
    k::CompliantLinkCoeffs coeffs;  // for steps of coeffs_dt_s_
  };
  std::vector<SolveLink> solve_links_;
  double coeffs_dt_s_ = -1.0;
  int max_sweeps_ = 0, last_sweeps_ = 0;
  double tolerance_ = 0, last_residual_ = 0;
  int max_sweeps_seen_ = 0;
  bool warm_start_ = true;
  std::int64_t total_sweeps_ = 0, solves_ = 0;
  double max_residual_seen_ = 0, max_strain_seen_ = 0;
  double elastic_j_ = 0, dissipated_j_ = 0, damping_power_w_ = 0, damping_power_before_w_ = 0;
  bool forces_ready_ = false;
};

}  // namespace pfw::wheel
