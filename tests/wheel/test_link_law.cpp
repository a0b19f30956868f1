// The chainmail's link law from the ring geometry (carcass.link_law:
// ring_geometry): the stiffness of one ring from Roark's formula, and a
// mesh's links standing for the same sheet whatever the mesh.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "wheel/carcass.hpp"
#include "wheel/carcass_mesh.hpp"

namespace pfw::wheel {
namespace {

// Roark's thin ring pulled along a diameter, evaluated by hand for the
// configs' ring: ID 4 mm, wire 0.8 mm, E 193 GPa. R = 2.4 mm,
// I = pi 0.8^4 / 64 mm^4 = 0.020106 mm^4, E I = 3.8805e-3 N m^2,
// (pi/4 - 2/pi) R^3 = 0.148778 x 1.3824e-8 m^3 = 2.05671e-9 m^3:
// k = 1.8868e6 N/m (5 significant figures of the hand computation).
TEST(LinkLaw, RingStiffnessIsRoarksThinRingPulledAlongADiameter) {
  EXPECT_NEAR(ring_axial_stiffness_n_per_m(1.93e11, 0.004, 0.0008), 1.8868e6, 0.0001e6);
  // The formula's scaling: wire^4 over the mean radius^3.
  const double k1 = ring_axial_stiffness_n_per_m(1e11, 0.004, 0.001);
  const double k2 = ring_axial_stiffness_n_per_m(1e11, 0.009, 0.002);  // wire x2, mean radius x2.2
  EXPECT_NEAR(k2 / k1, 16.0 / std::pow(2.2, 3), 1e-12);
}

// A link of length L standing for a strip of width w has k = k_ring w / L.
// Under a uniform strain e along the links, the net stores
// (1/2) k_ring e^2 sum(w L) over those links: the sheet's energy when
// sum(w L) is the area the links cover. So the mail is the same sheet on any
// mesh when sum(w L) is the carcass's area for the meridian links and that
// area less the two half-rows beside the beads for the around links (the
// beads' rows carry no around links: clamped to the rim).
TEST(LinkLaw, TheLinksStandForTheSameSheetOnAnyMesh) {
  std::vector<double> err_meridian, err_around;
  for (const auto& [around, meridian] : {std::pair{32, 12}, std::pair{64, 24}, std::pair{128, 48}}) {
    CarcassGeometry g;
    g.segments_around = around;
    g.segments_meridian = meridian;
    const CarcassMesh m = make_carcass_mesh(g);
    // The area, and that of the first and last rows of quads (the beads' rows).
    double area = 0.0, bead_rows = 0.0;
    for (std::size_t i = 0; i < m.triangles.size(); ++i) {
      const auto& t = m.triangles[i];
      const double a = 0.5 * k::norm(k::cross(m.nodes_m[t[1]] - m.nodes_m[t[0]], m.nodes_m[t[2]] - m.nodes_m[t[0]]));
      area += a;
      const std::size_t row = i / (2 * static_cast<std::size_t>(around));  // two triangles per quad
      if (row == 0 || row + 1 == static_cast<std::size_t>(meridian)) bead_rows += a;
    }
    const std::vector<double> w = link_widths_m(m);
    double around_wl = 0.0, meridian_wl = 0.0;
    for (std::size_t l = 0; l < m.links.size(); ++l) {
      const bool is_around = m.links[l][0] / static_cast<std::uint32_t>(around) ==
                             m.links[l][1] / static_cast<std::uint32_t>(around);
      (is_around ? around_wl : meridian_wl) += w[l] * m.link_rest_m[l];
    }
    err_meridian.push_back(std::fabs(meridian_wl / area - 1.0));
    err_around.push_back(std::fabs(around_wl / (area - 0.5 * bead_rows) - 1.0));
    std::printf("%d x %d: meridian links off their area by %.3g, around links by %.3g\n", around, meridian,
                err_meridian.back(), err_around.back());
  }
  // What is left is the chords against the arcs and the flat triangles
  // against the curved surface: second order in the segment, so each
  // halving of the mesh divides it by 4 (measured 4.0-4.2; 3.5 is the
  // bound), and on the full-scale mesh (64 x 24) it is below 0.5 % (0.23 %).
  for (const std::vector<double>* e : {&err_meridian, &err_around}) {
    EXPECT_GT((*e)[0] / (*e)[1], 3.5);
    EXPECT_GT((*e)[1] / (*e)[2], 3.5);
    EXPECT_LT((*e)[1], 0.005);
  }
}

}  // namespace
}  // namespace pfw::wheel
