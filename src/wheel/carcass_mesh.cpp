#include "wheel/carcass_mesh.hpp"

#include <cmath>
#include <stdexcept>

#include "common/units.hpp"
#include "wheel/chainmail.hpp"

namespace pfw::wheel {

CarcassMesh make_carcass_mesh(const CarcassGeometry& g) {
  if (!(g.outer_radius_m > g.rim_radius_m) || !(g.rim_radius_m > 0.0) || !(g.bead_half_width_m > 0.0))
    throw std::invalid_argument("carcass: need outer radius > rim radius > 0 and a bead width > 0");
  if (g.segments_around < 8 || g.segments_meridian < 2)
    throw std::invalid_argument("carcass: need at least 8 segments around and 2 along the meridian");
  const double ro = g.outer_radius_m, rr = g.rim_radius_m, b = g.bead_half_width_m;
  CarcassMesh m;
  // Circle through (rr, -b), (ro, 0), (rr, b) in the (radius, z) plane, its
  // centre on z = 0: (ro - rc)^2 = (rr - rc)^2 + b^2.
  const double rc = (ro * ro - rr * rr - b * b) / (2.0 * (ro - rr));
  const double rho = ro - rc;
  const double phi_max = std::atan2(b, rr - rc);  // in (0, pi)
  m.arc_centre_radius_m = rc;
  m.arc_radius_m = rho;
  m.arc_half_angle_rad = phi_max;
  const int na = g.segments_around, nm = g.segments_meridian;
  m.around = na;
  m.meridian_segments = nm;
  const double pi = units::kPi;
  for (int im = 0; im <= nm; ++im) {
    const double phi = -phi_max + 2.0 * phi_max * im / nm;
    const double r = rc + rho * std::cos(phi), z = rho * std::sin(phi);
    for (int ia = 0; ia < na; ++ia) {
      const double th = 2.0 * pi * ia / na;
      m.nodes_m.push_back({r * std::cos(th), r * std::sin(th), z});
      m.on_bead.push_back(im == 0 || im == nm ? 1 : 0);
    }
  }
  auto link = [&m](std::uint32_t a, std::uint32_t c) {
    m.links.push_back({a, c});
    m.link_rest_m.push_back(k::norm(m.nodes_m[c] - m.nodes_m[a]));
  };
  for (int im = 0; im <= nm; ++im)
    for (int ia = 0; ia < na; ++ia) {
      const std::uint32_t p = m.node(im, ia, na), q = m.node(im, (ia + 1) % na, na);
      if (im > 0 && im < nm) link(p, q);        // around (the beads are clamped: no links needed)
      if (im < nm) link(p, m.node(im + 1, ia, na));  // along the meridian
      if (im < nm) {
        // Quad (im, ia) (im+1, ia) (im+1, ia+1) (im, ia+1) as two triangles,
        // wound so that the normal points away from the meridian arc's centre.
        const std::uint32_t p1 = m.node(im + 1, ia, na), q1 = m.node(im + 1, (ia + 1) % na, na);
        m.triangles.push_back({p, q, p1});
        m.triangles.push_back({q, q1, p1});
      }
    }
  return m;
}

ChainmailNet make_chainmail(const CarcassMesh& mesh, double areal_density_kg_per_m2,
                            double link_stiffness_n_per_m, double link_damping_ns_per_m) {
  if (!(areal_density_kg_per_m2 > 0.0)) throw std::invalid_argument("chainmail areal density must be positive");
  std::vector<double> mass(mesh.nodes_m.size(), 0.0);
  for (const auto& t : mesh.triangles) {
    const k::Vec3 a = mesh.nodes_m[t[0]], b = mesh.nodes_m[t[1]], c = mesh.nodes_m[t[2]];
    const double third = areal_density_kg_per_m2 * 0.5 * k::norm(k::cross(b - a, c - a)) / 3.0;
    for (std::uint32_t v : t) mass[v] += third;
  }
  ChainmailNet net;
  for (std::size_t i = 0; i < mesh.nodes_m.size(); ++i) net.add_node(mesh.nodes_m[i], mass[i], mesh.on_bead[i] != 0);
  for (std::size_t l = 0; l < mesh.links.size(); ++l) net.add_link(mesh.links[l][0], mesh.links[l][1], mesh.link_rest_m[l]);
  net.set_link_law(link_stiffness_n_per_m, link_damping_ns_per_m);
  return net;
}

}  // namespace pfw::wheel
