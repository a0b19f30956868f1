#include "wheel/carcass.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/units.hpp"
#include "pfw/kernels/contact_geometry.hpp"

namespace pfw::wheel {

namespace {
constexpr k::Vec3 kAxle{0, 0, 1};
// The node load at which the contact stiffness sets the step limit: a drop's
// peak pad force (3.4 kN measured on the reduced wheel) over the ~10 nodes
// of the patch. Hertz stiffness grows as the load^(1/3): a node at 5x this
// load is 1.7x stiffer, 1.3x faster, inside the factor 2 of the limit.
constexpr double kReferenceNodeLoadN = 400.0;
// The automatic link stiffness: the net alone stable at this many DEM steps.
constexpr double kLinkStepFactor = 4.0;

k::Vec3 rotate_z(k::Vec3 v, double th) {
  const double c = std::cos(th), s = std::sin(th);
  return {c * v.x - s * v.y, s * v.x + c * v.y, v.z};
}
}  // namespace

k::Vec3 RimPose::place(k::Vec3 p0) const { return centre_m + rotate_z(p0, angle_rad); }
k::Vec3 RimPose::to_rim_frame(k::Vec3 p) const { return rotate_z(p - centre_m, -angle_rad); }
k::Vec3 RimPose::velocity_at(k::Vec3 p) const { return velocity_mps + omega_radps * k::cross(kAxle, p - centre_m); }

double ring_axial_stiffness_n_per_m(double youngs_modulus_pa, double inner_diameter_m, double wire_diameter_m) {
  // Roark, Formulas for Stress and Strain, table of circular rings: a thin
  // ring of mean radius R and bending stiffness E I, pulled by two equal
  // opposite forces P along a diameter, stretches along it by
  // (pi/4 - 2/pi) P R^3 / (E I).
  const double r = 0.5 * (inner_diameter_m + wire_diameter_m);
  const double i = units::kPi * std::pow(wire_diameter_m, 4) / 64.0;
  return youngs_modulus_pa * i / ((units::kPi / 4.0 - 2.0 / units::kPi) * r * r * r);
}

std::vector<double> link_widths_m(const CarcassMesh& m) {
  const int na = m.around;
  auto at = [&](int im, int ia) { return m.nodes_m[m.node(im, ((ia % na) + na) % na, na)]; };
  std::vector<double> w(m.links.size());
  for (std::size_t l = 0; l < m.links.size(); ++l) {
    if (l >= m.diagonal_links_begin) {
      // A shear diagonal: the quad's mail shared by its two diagonals, as a
      // strip across the diagonal (area / 2 over its length). ASSUMED: the
      // locked weave passes the load along the diagonal as the rings along a
      // side do.
      w[l] = 0.5 * m.diagonal_quad_area_m2[l - m.diagonal_links_begin] / m.link_rest_m[l];
      continue;
    }
    const auto a = static_cast<int>(m.links[l][0]), b = static_cast<int>(m.links[l][1]);
    const int ima = a / na, ia = a % na, imb = b / na;
    if (ima == imb) {  // around, on an inner row: half the meridian segments on each side
      w[l] = 0.5 * (k::norm(at(ima, ia) - at(ima - 1, ia)) + k::norm(at(ima + 1, ia) - at(ima, ia)));
    } else {           // along the meridian: the mean of the around segments at its two ends
      w[l] = 0.5 * (k::norm(at(ima, ia + 1) - at(ima, ia)) + k::norm(at(imb, ia + 1) - at(imb, ia)));
    }
  }
  return w;
}

Carcass::Carcass(const CarcassMesh& mesh, const CarcassConfig& cfg, double rim_radius_m, const MaterialTable& mats,
                 int carcass_material, int pad_material, int rim_material, double dem_step_s, k::Vec3 gravity_mps2,
                 const RimPose& start)
    : mesh_(mesh), rigid_(cfg.model == CarcassModel::rigid), node_radius_m_(cfg.node_contact_radius_m),
      rim_radius_m_(rim_radius_m), gravity_mps2_(gravity_mps2),
      dem_step_s_(dem_step_s) {
  // Link law: k from config, or the stiffest for which the net alone is
  // stable at 4 DEM steps (omega_link dt = 0.5; stable_step_s scales as
  // 1 / sqrt(k)): a node also carries the spheres' contacts and may touch the
  // rim or the pad (up to omega dt = 1, step_limit_s), and the sum must stay
  // well inside velocity Verlet's omega dt < 2.
  net_ = make_chainmail(mesh_, cfg.areal_density_kg_per_m2, 1.0, 0.0);
  const double dt_unit_k = net_.stable_step_s();  // at k = 1 N/m
  double k_link = cfg.link_stiffness_n_per_m;
  if (k_link == 0.0) k_link = (dt_unit_k / (kLinkStepFactor * dem_step_s)) * (dt_unit_k / (kLinkStepFactor * dem_step_s));
  const std::size_t nn = net_.nodes();
  node_mass_kg_.resize(nn);
  for (std::size_t i = 0; i < nn; ++i) node_mass_kg_[i] = net_.node_mass_kg(static_cast<std::uint32_t>(i));
  link_stiffness_n_per_m_ = rigid_ ? 0.0 : k_link;
  // Kelvin-Voigt links: the dashpot is the stiffness times the mail's
  // relaxation time, whatever the mesh (wheel_config.hpp).
  const double tau_s = cfg.link_relaxation_time_s;
  net_.set_link_law(link_stiffness_n_per_m_, link_stiffness_n_per_m_ * tau_s);
  // The damping ratio that tau gives each link's two-node mode,
  // c / (2 sqrt(k m_red)): reported, since it does follow the mesh.
  auto note_ratio = [&](const ChainmailLink& L, double k_l, double c_l) {
    const double ma = node_mass_kg_[L.a], mb = node_mass_kg_[L.b];
    const double m_red = net_.is_fixed(L.a) ? mb : net_.is_fixed(L.b) ? ma : ma * mb / (ma + mb);
    const double zeta = k_l > 0.0 ? c_l / (2.0 * std::sqrt(k_l * m_red)) : 0.0;
    applied_ratio_.min = std::min(applied_ratio_.min, zeta);
    applied_ratio_.max = std::max(applied_ratio_.max, zeta);
    applied_ratio_.mean += zeta / static_cast<double>(net_.links().size());
  };
  if (!rigid_ && cfg.link_law == LinkLaw::step_limited)
    for (const ChainmailLink& L : net_.links()) note_ratio(L, k_link, k_link * tau_s);
  if (!rigid_ && cfg.link_law == LinkLaw::ring_geometry) {
    const double k_ring = ring_axial_stiffness_n_per_m(mats.material(carcass_material).youngs_modulus_pa,
                                                       cfg.ring_inner_diameter_m, cfg.ring_wire_diameter_m);
    std::vector<double> k(net_.links().size()), c(k.size());
    const std::vector<double> width = link_widths_m(mesh_);
    double k_sum = 0.0;
    for (std::size_t l = 0; l < k.size(); ++l) {
      const ChainmailLink& L = net_.links()[l];
      k[l] = k_ring * width[l] / L.rest_length_m;
      c[l] = k[l] * tau_s;
      note_ratio(L, k[l], c[l]);
      k_sum += k[l];
    }
    link_stiffness_n_per_m_ = k_sum / static_cast<double>(k.size());  // reported: the mean
    ring_stiffness_n_per_m_ = k_ring;
    net_.set_compliant_links(std::move(k), std::move(c), cfg.link_solve_max_sweeps, cfg.link_solve_tolerance);
  }
  if (!rigid_ && net_.stable_step_s() < 2.0 * dem_step_s)
    throw std::invalid_argument("the chainmail's links are too stiff for the step: the net alone is stable up to " +
                                std::to_string(net_.stable_step_s()) + " s, less than 2 steps of " +
                                std::to_string(dem_step_s) + " s (lower carcass.link_stiffness_n_per_m or set 0)");
  // Rigid model: every node is carried by the rim. Either way the fixed
  // nodes' mass is lumped into the rim (chainmail.hpp).
  for (std::size_t i = 0; i < nn; ++i) {
    const auto n = static_cast<std::uint32_t>(i);
    if (rigid_) net_.set_fixed(n, true);
    const k::Vec3 x = start.place(mesh_.nodes_m[i]);
    net_.set_node_state(n, x, start.velocity_at(x));  // all start with the rim's motion
    if (net_.is_fixed(n)) {
      const k::Vec3 p = mesh_.nodes_m[i];
      bead_mass_kg_ += node_mass_kg_[i];
      bead_inertia_kgm2_ += node_mass_kg_[i] * (p.x * p.x + p.y * p.y);
    }
  }
  // Contact coefficients of a node (a sphere of the ring size) on the pad
  // and on the rim; the effective mass is the node's, set per contact.
  pad_coeffs_ = mats.coeffs(carcass_material, pad_material, node_radius_m_, 1.0);
  rim_coeffs_ = mats.coeffs(carcass_material, rim_material, node_radius_m_, 1.0);
  pad_hist_.assign(nn, {});
  rim_hist_.assign(nn, {});
  pad_touch_.assign(nn, 0);
  rim_touch_.assign(nn, 0);
  sub_pose_ = start;
  net_.set_contact_hook([this](const std::vector<k::Vec3>& x, const std::vector<k::Vec3>& v, std::vector<k::Vec3>& f,
                               double dt) { contacts(x, v, f, dt); });
}

double Carcass::step_limit_s(const CarcassMesh& mesh, const CarcassConfig& cfg, const MaterialTable& mats,
                             int carcass_material, int pad_material, int rim_material) {
  if (cfg.model == CarcassModel::rigid) return 1e300;
  const ChainmailNet net = make_chainmail(mesh, cfg.areal_density_kg_per_m2, 1.0, 0.0);
  double m_min = 1e300;
  for (std::size_t i = 0; i < net.nodes(); ++i)
    if (!net.is_fixed(static_cast<std::uint32_t>(i))) m_min = std::min(m_min, net.node_mass_kg(static_cast<std::uint32_t>(i)));
  const double r = cfg.node_contact_radius_m;
  const double w_ref_n = kReferenceNodeLoadN;
  double limit = 1e300;
  for (int other : {pad_material, rim_material}) {
    const double e_eff = mats.pair(carcass_material, other).e_eff_pa;
    const double delta = std::pow(w_ref_n / ((4.0 / 3.0) * e_eff * std::sqrt(r)), 2.0 / 3.0);
    const double stiffness = 2.0 * e_eff * std::sqrt(r * delta);
    limit = std::min(limit, 0.5 * 2.0 / std::sqrt(stiffness / m_min));
  }
  return limit;
}

void Carcass::contacts(const std::vector<k::Vec3>& x, const std::vector<k::Vec3>& v, std::vector<k::Vec3>& f,
                       double dt) {
  contact_elastic_j_ = 0.0;
  pad_force_n_ = 0.0;
  pad_contacts_ = 0;
  k::Vec3 rim_f{};
  double rim_t = 0.0;
  const RimPose& rim = sub_pose_;
  auto account = [&](const k::ContactOut& o) {
    contact_elastic_j_ += o.elastic_normal_j + o.elastic_tangential_j;
    contact_dissipated_j_ += o.dissipated_normal_j + o.dissipated_tangential_damping_j + o.dissipated_friction_j;
    contact_stiffness_work_j_ += o.stiffness_work_j;
  };
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto n = static_cast<std::uint32_t>(i);
    const bool fixed = net_.is_fixed(n);
    // The pad.
    if (pad_.present) {
      const double overlap = node_radius_m_ - (x[i].y - pad_.y_m);
      if (overlap > 0.0) {
        if (!pad_touch_[i]) { pad_hist_[i] = {}; pad_touch_[i] = 1; }
        k::ContactCoeffs c = pad_coeffs_;
        c.m_eff_kg = node_mass_kg_[i];
        const k::ContactGeom g{overlap, {0, 1, 0}};
        const k::ContactOut o = k::contact_response(g, v[i], {}, c, pad_hist_[i], nullptr, dt);
        f[i] += o.force_n;
        pad_force_n_ += o.force_n.y;
        ++pad_contacts_;
        account(o);
      } else {
        pad_touch_[i] = 0;
      }
    }
    // The rim, for the free nodes, as a cylinder of any length: beside the
    // beads the wheel's disc and the rim's flanges keep the carcass out as
    // well. (Limited to the rim's width, sidewall nodes slipped past the
    // rim's edge into the rim radius and were then thrown out by the deep
    // overlap they had on the way back: the full-scale wheel blew up.)
    if (!fixed) {
      const k::Vec3 rel = x[i] - rim.centre_m;
      const double rho = std::hypot(rel.x, rel.y);
      const double overlap = rim_radius_m_ + node_radius_m_ - rho;
      if (overlap > 0.0 && rho > 0.0) {
        if (!rim_touch_[i]) { rim_hist_[i] = {}; rim_touch_[i] = 1; }
        k::ContactCoeffs c = rim_coeffs_;
        c.m_eff_kg = node_mass_kg_[i];
        const k::Vec3 normal{rel.x / rho, rel.y / rho, 0.0};
        const k::Vec3 cpt = x[i] - (node_radius_m_ - 0.5 * overlap) * normal;
        const k::ContactGeom g{overlap, normal};
        const k::ContactOut o = k::contact_response(g, v[i] - rim.velocity_at(cpt), {}, c, rim_hist_[i], nullptr, dt);
        f[i] += o.force_n;
        rim_f -= o.force_n;
        rim_t -= k::cross(cpt - rim.centre_m, o.force_n).z;
        account(o);
      } else {
        rim_touch_[i] = 0;
      }
    }
  }
  // What the net puts on the fixed nodes (links, contacts) is the beads'
  // load on the rim. f of a fixed node is complete here: links and
  // contacts are in, and it carries no gravity (chainmail.hpp).
  for (std::size_t i = 0; i < x.size(); ++i)
    if (net_.is_fixed(static_cast<std::uint32_t>(i))) {
      rim_f += f[i];
      rim_t += k::cross(x[i] - rim.centre_m, f[i]).z;
    }
  rim_force_n_ = rim_f;
  rim_torque_nm_ = rim_t;
}

void Carcass::begin_step(const RimPose& pose, const Pad& pad) {
  pad_ = pad;
  sub_pose_ = pose;
  for (std::size_t i = 0; i < net_.nodes(); ++i) {
    const auto n = static_cast<std::uint32_t>(i);
    if (!net_.is_fixed(n)) continue;
    const k::Vec3 x = pose.place(mesh_.nodes_m[i]);
    net_.set_fixed_state(n, x, pose.velocity_at(x));
  }
  net_.first_half(dem_step_s_, gravity_mps2_);
}

void Carcass::end_step(const std::vector<k::Vec3>& sphere_forces_n) {
  if (!sphere_forces_n.empty()) net_.set_external_forces(sphere_forces_n);
  net_.second_half(dem_step_s_, gravity_mps2_);
}

CarcassEnergy Carcass::energy() const {
  CarcassEnergy e;
  e.kinetic_j = net_.kinetic_energy_j();
  e.potential_j = net_.potential_energy_j(gravity_mps2_);
  e.elastic_links_j = net_.elastic_energy_j();
  e.elastic_contacts_j = contact_elastic_j_;
  e.dissipated_links_j = net_.dissipated_j();
  e.dissipated_contacts_j = contact_dissipated_j_;
  e.stiffness_work_j = contact_stiffness_work_j_;
  return e;
}

}  // namespace pfw::wheel
