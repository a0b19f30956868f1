// The carcass sized from its fill (carcass_sizing.hpp) and the random fill
// packing (fill_packing.hpp): the arc's volume against a quadrature, the
// sized arc's width and volume, the thesis's diameter range as a check, and
// the packing's promises (no contact, inside the section, seeded).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "common/input_error.hpp"
#include "common/units.hpp"
#include "io/config_load.hpp"
#include "wheel/carcass_sizing.hpp"
#include "wheel/fill_packing.hpp"
#include "wheel/rolling_drop.hpp"
#include "wheel/wheel_model.hpp"

namespace pfw::wheel {
namespace {

constexpr double kInch = 0.0254;

// V = pi * integral over z of (outer^2 - inner^2), the section's radial
// extent at each z, by the midpoint rule on a million slices.
double volume_by_quadrature(const MeridianArc& a) {
  const int n = 1'000'000;
  const double rho = a.arc_radius_m, dz = 2.0 * rho / n;
  double v = 0.0;
  for (int i = 0; i < n; ++i) {
    const double z = -rho + (i + 0.5) * dz, h = std::sqrt(rho * rho - z * z);
    const double outer = a.centre_radius_m + h, inner = std::max(a.rim_radius_m, a.centre_radius_m - h);
    if (outer > inner) v += (outer * outer - inner * inner) * dz;
  }
  return units::kPi * v;
}

double full_charge_volume_m3() { return FillConfig{}.full_charge_volume_m3(); }

// Pappus's closed form against the quadrature, for an arc whose centre lies
// inside the rim (the configs' 24 in, 8 in beads) and one whose centre lies
// outside it. The midpoint rule's error on the square-root ends is about
// (dz / rho)^1.5, 1e-9 here: 1e-7 is that with room.
TEST(MeridianArc, VolumeMatchesAQuadrature) {
  for (const MeridianArc& a : {meridian_arc(0.127, 0.1016, 0.3048), meridian_arc(0.127, 0.1327, 0.2739)}) {
    const double closed = a.enclosed_volume_m3(), numeric = volume_by_quadrature(a);
    EXPECT_NEAR(closed / numeric, 1.0, 1e-7) << "tread " << a.tread_radius_m;
  }
  // The configs' carcass: 0.0459 m^3, so 21,053 spheres of 0.5 in fill it at 0.49.
  const MeridianArc given = meridian_arc(0.127, 0.1016, 0.3048);
  EXPECT_NEAR(full_charge_volume_m3() / given.enclosed_volume_m3(), 0.492, 0.001);
}

// The sized arc is the width asked for, passes through the beads on the
// rim, and encloses the volume asked for (bisection to 1e-13 m of tread:
// relative volume error far below 1e-9).
TEST(MeridianArc, SizedArcHasTheWidthAndHoldsTheVolume) {
  const double width = 10.5 * kInch, volume = full_charge_volume_m3() / 0.60;
  const MeridianArc a = size_arc_to_hold(0.127, width, volume);
  EXPECT_NEAR(a.max_width_m(), width, 1e-12);
  EXPECT_NEAR(a.enclosed_volume_m3() / volume, 1.0, 1e-9);
  const double off = a.rim_radius_m - a.centre_radius_m;
  EXPECT_NEAR(off * off + a.bead_half_width_m * a.bead_half_width_m, a.arc_radius_m * a.arc_radius_m, 1e-12);
  EXPECT_GE(a.centre_radius_m, a.rim_radius_m);  // the widest point off the rim, where the ground width is
}

// The check that the outer diameter gives (it is not an input): at the
// defaults (10.5 in wide, the full pack at 0.60) the round carcass is
// 21.6 in and the same length of mail pulled taut reaches 24.1 in, so the
// thesis's 22-24 in lies between its round and its most stretched shape
// (spun, "expanding its diameter and shrinking its width"). At the ends of
// the stated ranges the round carcass reaches 22 in only for a pack as loose
// as 0.58 at 10 in or 0.555 at 10.5 in: printed for docs/wheel.md. (11 in
// at 0.64 is less volume than the half disc on the rim: refused.)
TEST(MeridianArc, TheThesisDiameterRangeLiesBetweenTheRoundAndTheTautCarcass) {
  const MeridianArc a = size_arc_to_hold(0.127, 10.5 * kInch, full_charge_volume_m3() / 0.60);
  EXPECT_LE(2.0 * a.tread_radius_m, 22.0 * kInch);
  EXPECT_GE(2.0 * a.taut_tread_radius_m(), 24.0 * kInch);
  for (double width_in : {10.0, 10.5, 11.0})
    for (double phi : {0.555, 0.58, 0.60, 0.62, 0.64}) {
      if (width_in == 11.0 && phi == 0.64) {  // less than the half disc that 11 in on the rim encloses
        EXPECT_THROW(size_arc_to_hold(0.127, width_in * kInch, full_charge_volume_m3() / phi), std::invalid_argument);
        continue;
      }
      const MeridianArc s = size_arc_to_hold(0.127, width_in * kInch, full_charge_volume_m3() / phi);
      std::printf("width %.1f in, full pack %.3f: round %.2f in, taut %.2f in, beads %.2f in apart, mail %.3f m\n",
                  width_in, phi, 2.0 * s.tread_radius_m / kInch, 2.0 * s.taut_tread_radius_m() / kInch,
                  2.0 * s.bead_half_width_m / kInch, s.length_m());
    }
}

// A width that cannot hold the volume is refused, saying what it can hold.
TEST(MeridianArc, AWidthTooNarrowForTheFillIsRefused) {
  try {
    size_arc_to_hold(0.127, 0.10, full_charge_volume_m3() / 0.60);
    ADD_FAILURE() << "a 0.10 m section was sized to hold the full fill";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("encloses from"), std::string::npos) << e.what();
  }
}

// The random packing: n centres, every pair at least 2 r + gap r apart,
// every centre its radius and margin inside the section, the same for the
// same seed and another for another seed.
TEST(RandomPack, NoContactInsideTheSectionAndSeeded) {
  const MeridianArc a = size_arc_to_hold(0.127, 10.5 * kInch, full_charge_volume_m3() / 0.60);
  const PackRegion region{0.127, a.centre_radius_m, a.arc_radius_m, 0.002};
  const double r = 0.0122, gap = 0.005;
  const std::size_t n = 2000;  // a solid fraction of 0.40 of the section
  const RandomPack p = random_pack(region, n, r, 7, gap);
  ASSERT_EQ(p.centres_m.size(), n);
  double closest = 1e9, deepest_wall = 1e9;
  for (std::size_t i = 0; i < n; ++i) {
    const k::Vec3 c = p.centres_m[i];
    const double rho = std::hypot(c.x, c.y);
    deepest_wall = std::min({deepest_wall, rho - 0.127, a.arc_radius_m - std::hypot(rho - a.centre_radius_m, c.z)});
    for (std::size_t j = i + 1; j < n; ++j) closest = std::min(closest, k::norm(c - p.centres_m[j]));
  }
  EXPECT_GE(closest, 2.0 * r + gap * r - 1e-12);
  EXPECT_GE(deepest_wall, r * (1.0 + gap) + region.wall_margin_m - 1e-12);
  EXPECT_NEAR(p.min_gap_fraction, (closest - 2.0 * r) / r, 1e-12);
  const RandomPack same = random_pack(region, n, r, 7, gap), other = random_pack(region, n, r, 8, gap);
  EXPECT_EQ(same.centres_m.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(same.centres_m[i].x, p.centres_m[i].x);
    EXPECT_EQ(same.centres_m[i].z, p.centres_m[i].z);
  }
  EXPECT_NE(other.centres_m[0].x, p.centres_m[0].x);
}

// More spheres than any random pack holds (a solid fraction of 0.70 of the
// section, above random close packing's 0.64) are refused once the
// overlaps stop shrinking, not after the whole sweep budget.
TEST(RandomPack, MoreThanTheSectionHoldsIsRefused) {
  const MeridianArc a = size_arc_to_hold(0.127, 10.5 * kInch, full_charge_volume_m3() / 0.60);
  const double r = 0.0122;
  const auto n = static_cast<std::size_t>(0.70 * a.enclosed_volume_m3() / (4.0 / 3.0 * units::kPi * r * r * r));
  try {
    random_pack({0.127, a.centre_radius_m, a.arc_radius_m, 0.0}, n, r, 1);
    ADD_FAILURE() << n << " spheres packed at a solid fraction of 0.70";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("stopped shrinking"), std::string::npos) << e.what();
  }
}

// The whole path on small.yaml: the carcass from its fill, the reduced
// wheel's 2,700 spheres (90 % of 3,000) packed at random inside the mesh.
// The fill lattice cannot place them there and says what to do instead.
TEST(RandomPack, AReducedWheelFillsTheCarcassSizedFromItsFill) {
  const auto small = std::filesystem::path(PFW_SOURCE_DIR) / "configs/rdt/small.yaml";
  const std::vector<std::string> sized{"carcass.sizing=from_fill", "fill.max_count=3000"};
  std::vector<std::string> random = sized;
  random.push_back("fill.placement=random");
  RollingDrop test(io::load_wheel_config(small, random));
  EXPECT_EQ(test.model().spheres, 2700);
  EXPECT_GT(test.model().fill_relaxation_sweeps, 0);
  test.step();  // the first step's contacts: none, with the walls (the meshes' faces) or between spheres
  EXPECT_EQ(test.sim().peak_wall_overlap_fraction(), 0.0);
  EXPECT_EQ(test.sim().peak_overlap_fraction(), 0.0);
  try {
    build_wheel(io::load_wheel_config(small, sized), RimPose{});
    ADD_FAILURE() << "the lattice placed the reduced wheel in the sized carcass";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "fill.fill_pct");
    EXPECT_NE(e.rule().find("fill.placement random"), std::string::npos) << e.rule();
  }
}

}  // namespace
}  // namespace pfw::wheel
