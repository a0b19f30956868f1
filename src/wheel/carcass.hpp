#pragma once
// The carcass in the drop test: the chainmail net (or, for the `rigid` model,
// the same nodes carried by the rim), its contacts with the pad and the rim,
// and the loads it passes to the rim through the beads.
//
// Coupling: one velocity Verlet step for the spheres, the net and the hub
// together, every force of a step evaluated at the same state (docs/wheel.md):
//   begin_step  the rig has moved the hub to t + dt; the beads follow it, the
//               free nodes take their half kick (forces at t) and drift;
//   (the DEM computes the spheres' forces at t + dt on the nodes then)
//   end_step    links, pad and rim contacts at t + dt, plus the spheres'
//               forces: the second half kick; the beads' load on the rim.
// A single step for all (no substeps of the net under a held sphere force:
// that multiple-time-step split pumps energy into the light nodes wherever a
// stiff pad contact or a taut link rings near the DEM step, the known
// resonance of impulse splitting). The DEM step is therefore limited by the
// node's stiffest contact as well (step_limit_s), and the links' stiffness by
// the step (0 in the config: the net alone stable at 4 steps, carcass.cpp).
#include <cstdint>
#include <vector>

#include "core/materials.hpp"
#include "pfw/kernels/contact_law.hpp"
#include "wheel/carcass_mesh.hpp"
#include "wheel/chainmail.hpp"
#include "wheel/wheel_config.hpp"

namespace pfw::wheel {

// The rim's pose: the hub centre, its angle about the axle (+z) from the
// reference pose, and their rates. Lab frame.
struct RimPose {
  k::Vec3 centre_m, velocity_mps;
  double angle_rad = 0, omega_radps = 0;
  // Where a point given in the reference pose (hub at the origin, angle 0) is
  // now, and back: a lab point in the rim frame.
  k::Vec3 place(k::Vec3 p0) const;
  k::Vec3 to_rim_frame(k::Vec3 p) const;
  k::Vec3 velocity_at(k::Vec3 p) const;
};

// The pad: a horizontal plane (normal +y) at height y_m; absent while held high.
struct Pad {
  bool present = false;
  double y_m = 0;
};

// Energies of the carcass, J (kinetic and potential of the free nodes;
// running integrals since the start).
struct CarcassEnergy {
  double kinetic_j = 0, potential_j = 0, elastic_links_j = 0, elastic_contacts_j = 0;
  double dissipated_links_j = 0, dissipated_contacts_j = 0;
  double stiffness_work_j = 0;    // the Mindlin springs' own imbalance in pad and rim contacts (diagnostics.hpp)
};

// Axial stiffness of one chainmail ring pulled along a diameter, N/m (Roark),
// and the width of mail each link of the mesh stands for, m (the
// compliant links of link_law ring_geometry: k = k_ring w / L).
double ring_axial_stiffness_n_per_m(double youngs_modulus_pa, double inner_diameter_m, double wire_diameter_m);
std::vector<double> link_widths_m(const CarcassMesh& mesh);

class Carcass {
public:
  // mats: the run's material table; the material indices of carcass, pad and rim.
  Carcass(const CarcassMesh& mesh, const CarcassConfig& cfg, double rim_radius_m, const MaterialTable& mats,
          int carcass_material, int pad_material, int rim_material, double dem_step_s, k::Vec3 gravity_mps2,
          const RimPose& start);

  // The two halves of a step (see above): begin_step with the rim's pose at
  // the step's end, end_step with the spheres' forces on the nodes then (one
  // per node, lab frame; empty for the rigid model).
  void begin_step(const RimPose& pose, const Pad& pad);
  void end_step(const std::vector<k::Vec3>& sphere_forces_n);
  // The largest DEM step for which a free node's contact with the pad or the
  // rim stays resolved (2 / omega with a factor of 2; omega of the lightest
  // node on the contact's Hertz stiffness at a node load of 400 N, carcass.cpp),
  // for a carcass of this mesh and config: the DEM step is chosen with it
  // before the carcass is built. Infinite for the rigid model, whose nodes
  // ride with the hub.
  static double step_limit_s(const CarcassMesh& mesh, const CarcassConfig& cfg, const MaterialTable& mats,
                             int carcass_material, int pad_material, int rim_material);

  const std::vector<k::Vec3>& positions() const { return net_.positions(); }
  const std::vector<k::Vec3>& velocities() const { return net_.velocities(); }
  // The taut links' stiffness (their mean for ring_geometry), and the ring's (0 for step_limited).
  double link_stiffness_n_per_m() const { return link_stiffness_n_per_m_; }
  double ring_stiffness_n_per_m() const { return ring_stiffness_n_per_m_; }
  // The damping ratio of each link's two-node mode that the relaxation time
  // gives (c / (2 sqrt(k m_red)); zeros for the rigid model).
  struct RatioRange { double min = 1e300, mean = 0, max = 0; };
  RatioRange link_damping_ratio_applied() const { return rigid_ ? RatioRange{0, 0, 0} : applied_ratio_; }
  const ChainmailNet& net() const { return net_; }
  double total_mass_kg() const { return net_.total_mass_kg(); }
  double bead_mass_kg() const { return bead_mass_kg_; }          // lumped into the rim
  double bead_inertia_kgm2() const { return bead_inertia_kgm2_; }  // about the axle
  bool rigid() const { return rigid_; }
  // Loads on the rim at the last force evaluation: force at the hub centre
  // and torque about the axle, from the beads and the nodes' contacts with
  // the rim (and, for the rigid model, the pad).
  k::Vec3 rim_force_n() const { return rim_force_n_; }
  double rim_torque_nm() const { return rim_torque_nm_; }
  // Vertical force of the pad on the carcass, N, and the pad contacts, at
  // the last evaluation.
  double pad_force_n() const { return pad_force_n_; }
  int pad_contacts() const { return pad_contacts_; }
  CarcassEnergy energy() const;
  const std::vector<double>& link_tensions() const { return net_.tensions(); }
  const CarcassMesh& mesh() const { return mesh_; }
  // The carcass's state (common/state_archive.hpp): the net, the contact
  // histories, the pad and the loads of the last evaluation.
  void save_state(state::Writer& w) const { state_fields(w, *this); }
  void load_state(state::Reader& r) { state_fields(r, *this); }

private:
  template <class Archive, class Self>
  static void state_fields(Archive& ar, Self& s) {
    ar.object("net", s.net_);
    ar.field("pad_hist", s.pad_hist_); ar.field("rim_hist", s.rim_hist_);
    ar.field("pad_touch", s.pad_touch_); ar.field("rim_touch", s.rim_touch_);
    ar.field("sub_pose", s.sub_pose_); ar.field("pad", s.pad_);
    ar.field("rim_force_n", s.rim_force_n_); ar.field("rim_torque_nm", s.rim_torque_nm_);
    ar.field("pad_force_n", s.pad_force_n_); ar.field("pad_contacts", s.pad_contacts_);
    ar.field("contact_elastic_j", s.contact_elastic_j_); ar.field("contact_dissipated_j", s.contact_dissipated_j_);
    ar.field("contact_stiffness_work_j", s.contact_stiffness_work_j_);
  }
  void contacts(const std::vector<k::Vec3>& x, const std::vector<k::Vec3>& v, std::vector<k::Vec3>& f, double dt_s);

  CarcassMesh mesh_;
  ChainmailNet net_;
  bool rigid_ = false;
  double node_radius_m_, rim_radius_m_;
  k::ContactCoeffs pad_coeffs_, rim_coeffs_;   // per unit node mass: m* set per node
  std::vector<double> node_mass_kg_;
  std::vector<k::ContactHistory> pad_hist_, rim_hist_;
  std::vector<std::uint8_t> pad_touch_, rim_touch_;
  k::Vec3 gravity_mps2_;
  double dem_step_s_;
  double link_stiffness_n_per_m_ = 0, ring_stiffness_n_per_m_ = 0;
  RatioRange applied_ratio_;
  double bead_mass_kg_ = 0, bead_inertia_kgm2_ = 0;
  // The rim's pose at the state being evaluated (read by the contact hook).
  RimPose sub_pose_;
  Pad pad_;
  // Loads of the last force evaluation.
  k::Vec3 rim_force_n_;
  double rim_torque_nm_ = 0, pad_force_n_ = 0;
  int pad_contacts_ = 0;
  double contact_elastic_j_ = 0, contact_dissipated_j_ = 0, contact_stiffness_work_j_ = 0;
};

}  // namespace pfw::wheel
