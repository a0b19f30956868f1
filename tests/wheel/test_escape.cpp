// count_escaped (src/wheel/wheel_model.cpp): the spheres whose centre has
// left the carcass, against the carcass's own shape. The carcass at rest is
// a surface of revolution: its meridian is the circular arc through the
// beads and the tread (CarcassMesh's arc), closed by the rim between the
// beads, so a point (rho, z) in the rim frame is inside when it lies in the
// arc's disc beyond the rim. Points are drawn all around and across the
// wheel; those within 6 mm of that surface are left out (the mesh's facets
// depart from the arc by the chords' sagitta, under 1 mm here). Points
// outside go through the exact ray-crossing test, points inside through the
// meridian screen, so both paths are held to the analytic answer.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "io/config_load.hpp"
#include "wheel/wheel_model.hpp"

namespace pfw::wheel {
namespace {

TEST(Escape, CountMatchesTheCarcassShapeAtRest) {
  const WheelRunConfig cfg = io::load_wheel_config(PFW_SOURCE_DIR "/configs/rdt/small.yaml", {});
  const RimPose start;  // hub at the origin, angle 0
  const WheelModel m = build_wheel(cfg, start);
  const CarcassMesh& mesh = m.mesh;
  const double rc = mesh.arc_centre_radius_m, ra = mesh.arc_radius_m, rim = cfg.rim.radius_m;
  const double bead_z = ra * std::sin(mesh.arc_half_angle_rad);
  ASSERT_NEAR(rc + ra * std::cos(mesh.arc_half_angle_rad), rim, 1e-9);  // the beads sit on the rim
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Particles p;
  std::int64_t expected = 0;
  const double margin = 0.006;
  while (p.size() < 4000) {
    const double x = 0.4 * u(rng), y = 0.4 * u(rng), z = 0.25 * u(rng);
    const double rho = std::hypot(x, y);
    const double to_arc = std::hypot(rho - rc, z) - ra;  // < 0 inside the arc's disc
    const double to_rim = rho - rim;                     // > 0 beyond the rim
    const bool near_arc = std::fabs(to_arc) < margin && rho > rim - margin;
    const bool near_rim = std::fabs(to_rim) < margin && std::fabs(z) < bead_z + margin;
    if (near_arc || near_rim) continue;
    const bool inside = to_arc < 0.0 && to_rim > 0.0;
    expected += !inside;
    const std::size_t i = p.size();
    p.resize(i + 1);
    p.id[i] = static_cast<std::int64_t>(i);
    p.x_m[i] = x;
    p.y_m[i] = y;
    p.z_m[i] = z;
  }
  ASSERT_GT(expected, 1000);             // both kinds are well represented
  ASSERT_LT(expected, p.size() - 300);
  EXPECT_EQ(count_escaped(p, *m.carcass, mesh, rim, start), expected);
}

}  // namespace
}  // namespace pfw::wheel
