// Walls: a sphere in a rotating drum, and a mesh seam under a resting sphere.
#include <gtest/gtest.h>

#include <cmath>

#include "analytic/hertz_analytic.hpp"
#include "common/units.hpp"
#include "core/test_scenes.hpp"

namespace pfw::testing {
namespace {

constexpr double kR = 0.00635;

// One sphere in a drum of radius R (axis z) turning at Froude number fr;
// returns the fraction of the last revolution the sphere spent above the
// axis (y > 0), and the minimum distance from the wall during it.
struct DrumResult { double fraction_above_axis, max_gap_m; };

DrumResult single_sphere_in_drum(double fr) {
  const double big_r = 0.1, g = 9.81;
  const double omega = std::sqrt(fr * g / big_r);
  SceneSpec s;
  // Sliding and rolling friction: a sphere that rolls freely (no rolling
  // resistance) is never carried by the wall at any speed; it rolls up and
  // back like a ball in a rotating cylinder, whose rolling motion does not
  // depend on the drum's rate. To be carried over the top the rolling
  // torque must hold the sphere's weight moment, mu_r >= g / (omega^2 R) =
  // 1 / Fr: mu_r = 0.5 holds it at Fr = 4 and cannot at Fr = 0.25.
  s.mat = material(0.5, 0.5, 1e7, 0.3, 900.0, 0.5);
  s.contact.rolling = RollingModel::epsd;
  s.gravity = {0, -g, 0};
  WallConfig cyl;
  cyl.name = "drum";
  cyl.kind = WallKind::cylinder;
  cyl.axis = {0, 0, 1};
  cyl.radius_m = big_r;
  cyl.length_m = 0.0;
  cyl.motion.rpm = units::radps_to_rpm(omega);
  s.walls = {cyl};
  // Start moving with the wall (solid-body rotation, as the drum would
  // carry it): a free sphere started at rest would just roll in place at the
  // bottom like a ball on a treadmill, at any speed.
  const double rc = big_r - kR + 1e-5;
  s.spheres = {{{0, -rc, 0}, {omega * rc, 0, 0}, {0, 0, omega}}};
  auto sim = build(s);
  const double period = 2.0 * units::kPi / omega;
  const auto steps_per_rev = static_cast<int>(period / sim->step_s());
  sim->advance(2 * steps_per_rev);
  int above = 0;
  double max_gap = 0.0;
  for (int it = 0; it < steps_per_rev; ++it) {
    sim->step();
    const auto& p = sim->particles();
    if (p.y_m[0] > 0.0) ++above;
    max_gap = std::max(max_gap, big_r - kR - std::hypot(p.x_m[0], p.y_m[0]));
  }
  return {static_cast<double>(above) / steps_per_rev, max_gap};
}

TEST(RotatingDrum, SphereCentrifugesWellAboveCriticalSpeed) {
  const DrumResult r = single_sphere_in_drum(4.0);
  // Carried round with the wall: half of each revolution above the axis
  // (within the 1-step sampling and the spin-up's residual slip), and never
  // off the wall by more than a fraction of the overlap scale (0.1 mm).
  EXPECT_NEAR(r.fraction_above_axis, 0.5, 0.02);
  EXPECT_LT(r.max_gap_m, 1e-4);
}

TEST(RotatingDrum, SphereStaysLowWellBelowCriticalSpeed) {
  const DrumResult r = single_sphere_in_drum(0.25);
  // Gravity beats the centripetal need everywhere above the axis (Fr < 1):
  // the sphere is never carried over, it rocks and rolls near the bottom
  // (its start speed lifts it at most R Fr / 2 = R / 8).
  EXPECT_EQ(r.fraction_above_axis, 0.0);
}

TEST(MeshWall, SeamUnderARestingSphereCountsOnce) {
  // A square of two triangles whose shared edge runs under the sphere: the
  // sphere must rest at the plane's static overlap, not at half of it.
  SceneSpec s;
  s.mat = material(0.3, 0.0);
  s.gravity = {0, -9.81, 0};
  TriangleMesh m;
  const double h = 0.05;
  m.vertices_m = {{-h, 0, -h}, {h, 0, -h}, {h, 0, h}, {-h, 0, h}};
  m.triangles = {{0, 2, 1}, {0, 3, 2}};  // diagonal through the origin
  s.meshes = {m};
  WallConfig w;
  w.name = "pad";
  w.kind = WallKind::mesh;
  s.walls = {w};
  s.spheres = {{{0, kR + 1e-4, 0}, {}, {}}};
  auto sim = build(s);
  sim->advance(20000);
  const auto& p = sim->particles();
  const double expect = analytic::static_overlap_m(p.mass_kg[0] * 9.81, kR, analytic::e_eff(1e7, 0.3, 1e7, 0.3));
  // Same bound as the plane test (StaticOverlap.SphereRestingOnPlane).
  EXPECT_NEAR((kR - p.y_m[0]) / expect, 1.0, 1e-3);
  EXPECT_EQ(sim->sample().wall_contacts, 1);
}

}  // namespace
}  // namespace pfw::testing
