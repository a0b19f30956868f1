#include "wheel/carcass_mesh.hpp"

#include <cmath>
#include <stdexcept>

#include "common/units.hpp"
#include "wheel/carcass_sizing.hpp"
#include "wheel/chainmail.hpp"

namespace pfw::wheel {

CarcassMesh make_carcass_mesh(const CarcassGeometry& g) {
  if (!(g.outer_radius_m > g.rim_radius_m) || !(g.rim_radius_m > 0.0) || !(g.bead_half_width_m > 0.0))
    throw std::invalid_argument("carcass: need outer radius > rim radius > 0 and a bead width > 0");
  if (g.segments_around < 8 || g.segments_meridian < 2)
    throw std::invalid_argument("carcass: need at least 8 segments around and 2 along the meridian");
  if (!(g.shear_lock_angle_deg >= 0.0 && g.shear_lock_angle_deg < 90.0))
    throw std::invalid_argument("carcass: the shear lock angle must be in [0, 90) degrees");
  const double ro = g.outer_radius_m, rr = g.rim_radius_m, b = g.bead_half_width_m;
  const bool out_of_round = g.out_of_round_order > 0 && g.out_of_round_amplitude_m != 0.0;
  if (g.out_of_round_order < 0 || !std::isfinite(g.out_of_round_amplitude_m) ||
      !(std::fabs(g.out_of_round_amplitude_m) < ro - rr))
    throw std::invalid_argument("carcass: the out-of-round order must be >= 0 and its amplitude below the outer "
                                "radius minus the rim's");
  struct Arc { double rc, rho, phi_max; };
  const auto arc_of = [rr, b](double tread) {
    const MeridianArc a = meridian_arc(rr, b, tread);
    return Arc{a.centre_radius_m, a.arc_radius_m, a.half_angle_rad};  // phi_max in (0, pi)
  };
  CarcassMesh m;
  const Arc smallest = arc_of(out_of_round ? ro - std::fabs(g.out_of_round_amplitude_m) : ro);
  m.arc_centre_radius_m = smallest.rc;
  m.arc_radius_m = smallest.rho;
  m.arc_half_angle_rad = smallest.phi_max;
  const int na = g.segments_around, nm = g.segments_meridian;
  m.around = na;
  m.meridian_segments = nm;
  const double pi = units::kPi;
  std::vector<Arc> arcs(static_cast<std::size_t>(na));
  for (int ia = 0; ia < na; ++ia) {
    const double th = 2.0 * pi * ia / na;
    arcs[static_cast<std::size_t>(ia)] =
        arc_of(out_of_round ? ro + g.out_of_round_amplitude_m * std::cos(g.out_of_round_order * th) : ro);
  }
  for (int im = 0; im <= nm; ++im) {
    for (int ia = 0; ia < na; ++ia) {
      const Arc& A = arcs[static_cast<std::size_t>(ia)];
      const double phi = -A.phi_max + 2.0 * A.phi_max * im / nm;
      const double r = A.rc + A.rho * std::cos(phi), z = A.rho * std::sin(phi);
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
  m.diagonal_links_begin = m.links.size();
  if (g.shear_lock_angle_deg > 0.0) {
    const double sin_lock = std::sin(g.shear_lock_angle_deg * pi / 180.0);
    for (int im = 0; im < nm; ++im)
      for (int ia = 0; ia < na; ++ia) {
        const std::uint32_t p = m.node(im, ia, na), q = m.node(im, (ia + 1) % na, na);
        const std::uint32_t p1 = m.node(im + 1, ia, na), q1 = m.node(im + 1, (ia + 1) % na, na);
        const k::Vec3 xp = m.nodes_m[p], xq = m.nodes_m[q], xp1 = m.nodes_m[p1], xq1 = m.nodes_m[q1];
        // Sides: the mean of the two around and of the two meridian edges.
        const double side_around = 0.5 * (k::norm(xq - xp) + k::norm(xq1 - xp1));
        const double side_meridian = 0.5 * (k::norm(xp1 - xp) + k::norm(xq1 - xq));
        const double area = 0.5 * (k::norm(k::cross(xq - xp, xp1 - xp)) + k::norm(k::cross(xq1 - xq, xp1 - xq)));
        for (const auto [u, v] : {std::array<std::uint32_t, 2>{p, q1}, std::array<std::uint32_t, 2>{q, p1}}) {
          const double d0 = k::norm(m.nodes_m[v] - m.nodes_m[u]);
          m.links.push_back({u, v});
          m.link_rest_m.push_back(std::sqrt(d0 * d0 + 2.0 * side_around * side_meridian * sin_lock));
          m.diagonal_quad_area_m2.push_back(area);
        }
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
