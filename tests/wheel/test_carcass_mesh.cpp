// The carcass ring mesh: its shape, its closure between the beads, and the
// orientation of its triangles.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "common/units.hpp"
#include "wheel/carcass_mesh.hpp"
#include "wheel/chainmail.hpp"

namespace pfw::wheel {
namespace {

TEST(CarcassMesh, ShapeMatchesItsSurfaceOfRevolution) {
  const CarcassGeometry g;
  const CarcassMesh m = make_carcass_mesh(g);
  const double rc = m.arc_centre_radius_m, rho = m.arc_radius_m, phi = m.arc_half_angle_rad;
  // The arc passes through both beads and the tread.
  EXPECT_NEAR(rc + rho, g.outer_radius_m, 1e-12);
  EXPECT_NEAR(rc + rho * std::cos(phi), g.rim_radius_m, 1e-12);
  EXPECT_NEAR(rho * std::sin(phi), g.bead_half_width_m, 1e-12);
  // Links along one meridian are the arc's chords: 24 of 2 rho sin(dphi / 2).
  double meridian = 0.0;
  for (std::size_t l = 0; l < m.links.size(); ++l) {
    const auto& [a, b] = m.links[l];
    if (a % static_cast<std::uint32_t>(g.segments_around) == 0 && b == a + static_cast<std::uint32_t>(g.segments_around))
      meridian += m.link_rest_m[l];
  }
  const double dphi = 2.0 * phi / g.segments_meridian;
  EXPECT_NEAR(meridian, g.segments_meridian * 2.0 * rho * std::sin(0.5 * dphi), 1e-12);
  // ... which fall short of the developed width by dphi^2 / 24 (1.3e-3 here).
  EXPECT_NEAR(meridian / m.developed_width_m(), 1.0 - dphi * dphi / 24.0, 1e-5);
  // Area against Pappus: A = 2 pi integral r ds = 4 pi rho (rc phi + rho sin phi).
  // Flat triangles under-estimate it by the chord errors of both directions,
  // (pi / 64)^2 / 6 + dphi^2 / 24, about 1.7e-3 (measured 2.8e-3: the
  // triangles also cut the corners of the doubly curved surface); 5e-3 bounds it.
  double area = 0.0;
  for (const auto& t : m.triangles)
    area += 0.5 * k::norm(k::cross(m.nodes_m[t[1]] - m.nodes_m[t[0]], m.nodes_m[t[2]] - m.nodes_m[t[0]]));
  const double pappus = 4.0 * units::kPi * rho * (rc * phi + rho * std::sin(phi));
  EXPECT_LT(area, pappus);
  EXPECT_NEAR(area / pappus, 1.0, 5e-3);
  std::printf("carcass area %.5f m^2, Pappus %.5f m^2, developed width %.4f m\n", area, pappus, m.developed_width_m());
}

TEST(CarcassMesh, ClosedBetweenTheBeadsAndOrientedOutward) {
  const CarcassGeometry g;
  const CarcassMesh m = make_carcass_mesh(g);
  // Every edge is shared by two triangles except along the two bead circles.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
  for (const auto& t : m.triangles)
    for (int e = 0; e < 3; ++e) {
      std::uint32_t a = t[static_cast<std::size_t>(e)], b = t[static_cast<std::size_t>((e + 1) % 3)];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  int boundary = 0;
  for (const auto& [edge, n] : uses) {
    ASSERT_LE(n, 2);
    if (n == 1) {
      ++boundary;
      EXPECT_TRUE(m.on_bead[edge.first] && m.on_bead[edge.second]);
    }
  }
  EXPECT_EQ(boundary, 2 * g.segments_around);
  // An annulus: V - E + F = 0.
  const long v = static_cast<long>(m.nodes_m.size()), e = static_cast<long>(uses.size()),
             f = static_cast<long>(m.triangles.size());
  EXPECT_EQ(v - e + f, 0);
  // Normals point out of the tyre: away from the meridian arc's centre.
  for (const auto& t : m.triangles) {
    const k::Vec3 a = m.nodes_m[t[0]], b = m.nodes_m[t[1]], c = m.nodes_m[t[2]];
    const k::Vec3 mid = (1.0 / 3.0) * (a + b + c);
    const double r = std::hypot(mid.x, mid.y);
    const k::Vec3 centre{mid.x / r * m.arc_centre_radius_m, mid.y / r * m.arc_centre_radius_m, 0.0};
    EXPECT_GT(k::dot(k::cross(b - a, c - a), mid - centre), 0.0);
  }
}

TEST(CarcassMesh, ChainmailCarcassSagsAtRestWithoutPushing) {
  // The carcass alone at 0 rpm: with no charge to hold it out, the limp
  // chainmail sags under its own weight; its mass is the areal density times
  // the area, and no link ever pushes while it falls.
  const CarcassGeometry g;
  const CarcassMesh m = make_carcass_mesh(g);
  const double rho_a = 5.0;  // kg/m^2: a stand-in value for the net, not the wheel's
  ChainmailNet net = make_chainmail(m, rho_a, 2e5, 1.0);
  double area = 0.0;
  for (const auto& t : m.triangles)
    area += 0.5 * k::norm(k::cross(m.nodes_m[t[1]] - m.nodes_m[t[0]], m.nodes_m[t[2]] - m.nodes_m[t[0]]));
  EXPECT_NEAR(net.total_mass_kg(), rho_a * area, 1e-12 * rho_a * area);
  const double dt = 0.2 * net.stable_step_s();
  double lowest_start = 0.0;
  for (const k::Vec3& p : net.positions()) lowest_start = std::min(lowest_start, p.y);
  for (int it = 0; it < 20000; ++it) {
    net.step(dt, {0.0, -9.81, 0.0});
    for (std::size_t l = 0; l < net.links().size(); ++l) {
      const auto& L = net.links()[l];
      const double len = k::norm(net.positions()[L.b] - net.positions()[L.a]);
      ASSERT_GE(net.tensions()[l], 0.0);
      if (len < L.rest_length_m) {
        ASSERT_EQ(net.tensions()[l], 0.0);
      }
    }
  }
  // (The net has no contact with the rim yet: its upper half falls through
  // it. That contact comes with the wheel.) The bottom hangs below
  // the inflated tread (the thesis: "at rest it sags"), but no deeper than an
  // inextensible meridian chain of the developed width W hanging straight
  // down between the beads could reach: rim radius + sqrt((W/2)^2 - b^2)
  // (5 mm for the links' stretch, k = 2e5 N/m against newtons of weight).
  double lowest = 0.0;
  for (const k::Vec3& p : net.positions()) lowest = std::min(lowest, p.y);
  const double w2 = 0.5 * m.developed_width_m(), b = g.bead_half_width_m;
  EXPECT_LT(lowest, lowest_start);
  EXPECT_GT(lowest, -(g.rim_radius_m + std::sqrt(w2 * w2 - b * b)) - 0.005);
  std::printf("carcass at rest: bottom %.4f m (inflated radius %.4f m)\n", lowest, g.outer_radius_m);
}

TEST(CarcassMesh, RefusesAGeometryWithNoCarcass) {
  CarcassGeometry g;
  g.outer_radius_m = g.rim_radius_m;
  EXPECT_THROW(make_carcass_mesh(g), std::invalid_argument);
}

// The shear locks (shear_lock_angle_deg): off, the net is the around and
// meridian links alone, as before; on, each quad gets two diagonals, slack
// as built, that become taut when the quad shears past the lock angle in
// the sense that lengthens each.
TEST(CarcassMesh, ShearDiagonalsAreSlackUntilTheQuadShearsPastTheLockAngle) {
  CarcassGeometry g;
  const CarcassMesh plain = make_carcass_mesh(g);
  EXPECT_EQ(plain.diagonal_links_begin, plain.links.size());
  g.shear_lock_angle_deg = 30.0;
  const CarcassMesh m = make_carcass_mesh(g);
  const std::size_t quads = static_cast<std::size_t>(g.segments_around) * g.segments_meridian;
  ASSERT_EQ(m.diagonal_links_begin, plain.links.size());
  ASSERT_EQ(m.links.size(), plain.links.size() + 2 * quads);
  for (std::size_t l = 0; l < plain.links.size(); ++l) {  // the other links unchanged, in the same order
    EXPECT_EQ(m.links[l], plain.links[l]);
    EXPECT_EQ(m.link_rest_m[l], plain.link_rest_m[l]);
  }
  for (std::size_t l = m.diagonal_links_begin; l < m.links.size(); ++l)  // slack as built
    EXPECT_GT(m.link_rest_m[l], k::norm(m.nodes_m[m.links[l][1]] - m.nodes_m[m.links[l][0]]));
  // A quad on the flank (meridian row 10, index 0), sheared in its own plane
  // by gamma with its sides kept: the diagonal from p to q1 is
  // sqrt(a^2 + b^2 + 2 a b sin gamma). The rest length must fall between
  // gamma = 29 and 31 degrees: the quad is nearly flat (curvature changes
  // d0^2 against a^2 + b^2 by ~1e-4 of it, where a degree of shear changes
  // it by 2 a b cos 30 deg x 0.0175 ~ 1.5e-2 of it).
  const int na = g.segments_around, im = 10;
  const std::uint32_t p = m.node(im, 0, na), q = m.node(im, 1, na), p1 = m.node(im + 1, 0, na), q1 = m.node(im + 1, 1, na);
  const double a = 0.5 * (k::norm(m.nodes_m[q] - m.nodes_m[p]) + k::norm(m.nodes_m[q1] - m.nodes_m[p1]));
  const double b = 0.5 * (k::norm(m.nodes_m[p1] - m.nodes_m[p]) + k::norm(m.nodes_m[q1] - m.nodes_m[q]));
  double rest = 0.0;
  for (std::size_t l = m.diagonal_links_begin; l < m.links.size(); ++l)
    if (m.links[l][0] == p && m.links[l][1] == q1) rest = m.link_rest_m[l];
  ASSERT_GT(rest, 0.0);
  auto sheared = [&](double gamma_deg) {
    const double gm = gamma_deg * units::kPi / 180.0;
    return std::sqrt(a * a + b * b + 2.0 * a * b * std::sin(gm));
  };
  EXPECT_LT(sheared(29.0), rest);
  EXPECT_GT(sheared(31.0), rest);
}

// An out-of-round carcass (out_of_round_order, _amplitude_m): the tread
// follows outer_radius + A cos(n theta) around the wheel, every meridian
// still ends on the beads, the links are at rest in that shape, and the
// section the mesh reports (for the fill) is the smallest one.
TEST(CarcassMesh, OutOfRoundTreadFollowsItsHarmonicAndKeepsTheBeads) {
  CarcassGeometry g;
  const CarcassMesh round = make_carcass_mesh(g);
  g.out_of_round_order = 2;
  g.out_of_round_amplitude_m = 0.01;
  const CarcassMesh m = make_carcass_mesh(g);
  const int na = g.segments_around, nm = g.segments_meridian;
  ASSERT_EQ(m.nodes_m.size(), round.nodes_m.size());
  for (int ia = 0; ia < na; ++ia) {
    const double th = 2.0 * units::kPi * ia / na;
    const k::Vec3 tread = m.nodes_m[m.node(nm / 2, ia, na)];  // 24 segments: the middle row is the tread
    // Exact but for rounding: the arc is built through this very point.
    EXPECT_NEAR(std::hypot(tread.x, tread.y), g.outer_radius_m + 0.01 * std::cos(2.0 * th), 1e-12);
    EXPECT_NEAR(tread.z, 0.0, 1e-12);
    for (int im : {0, nm}) {
      const k::Vec3 bead = m.nodes_m[m.node(im, ia, na)];
      EXPECT_NEAR(std::hypot(bead.x, bead.y), g.rim_radius_m, 1e-12);
      EXPECT_NEAR(std::fabs(bead.z), g.bead_half_width_m, 1e-12);
    }
  }
  for (std::size_t l = 0; l < m.links.size(); ++l)
    EXPECT_NEAR(m.link_rest_m[l], k::norm(m.nodes_m[m.links[l][1]] - m.nodes_m[m.links[l][0]]), 1e-15);
  EXPECT_NEAR(m.arc_centre_radius_m + m.arc_radius_m, g.outer_radius_m - 0.01, 1e-12);
  // Order 0 (or amplitude 0) is the round mesh, bit for bit.
  g.out_of_round_order = 0;
  const CarcassMesh r0 = make_carcass_mesh(g);
  for (std::size_t i = 0; i < r0.nodes_m.size(); ++i) {
    EXPECT_EQ(r0.nodes_m[i].x, round.nodes_m[i].x);
    EXPECT_EQ(r0.nodes_m[i].y, round.nodes_m[i].y);
    EXPECT_EQ(r0.nodes_m[i].z, round.nodes_m[i].z);
  }
  g.out_of_round_order = 2;
  g.out_of_round_amplitude_m = g.outer_radius_m - g.rim_radius_m;  // the tread would reach the rim
  EXPECT_THROW(make_carcass_mesh(g), std::invalid_argument);
}

}  // namespace
}  // namespace pfw::wheel
