#include "wheel/carcass_mesh.hpp"

#include <cmath>
#include <stdexcept>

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
  const double pi = 3.14159265358979323846;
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

}  // namespace pfw::wheel
