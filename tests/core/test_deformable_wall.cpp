// A deformable mesh wall (the wheel's carcass) against the same mesh as a
// driven rigid wall: moved rigidly, vertex by vertex with the rigid motion's
// velocities, it must give the same dynamics and energies, and the forces it
// hands back to its vertices must add up to its load.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "common/units.hpp"
#include "core/test_scenes.hpp"

namespace pfw::testing {
namespace {

struct WallRun {
  EnergyLedger energy;
  std::vector<k::Vec3> positions;
  k::Vec3 load_n, node_force_sum_n;
};

// Five spheres apart from each other, dropped into the drum turning at 60 rpm,
// for 0.2 s: they bounce, slide and roll on the mesh (faces and seams). Apart,
// they never meet, so the motion is regular and round-off stays round-off (a
// dense bed would be chaotic and amplify it to anything).
WallRun run_drum(bool deformable) {
  const double big_r = 0.08, len = 0.06, omega = 2.0 * units::kPi;
  SceneSpec s;
  s.mat = material(0.6, 0.4);
  s.gravity = {0, -9.81, 0};
  for (int i = 0; i < 5; ++i) s.spheres.push_back({{-0.03 + 0.015 * i, -0.06 + 0.002 * i, -0.02 + 0.01 * i}, {}, {}});
  auto base = build(s);
  Wall drum = mesh_drum(big_r, len, 48);
  drum.deformable = deformable;
  MaterialTable mats({s.mat}, s.contact);
  SimulationParams sp;
  sp.step_s = base->step_s();
  sp.skin_m = s.skin_m;
  sp.gravity_mps2 = s.gravity;
  Simulation sim(base->particles(), {drum}, mats, sp);
  const Wall& w0 = sim.walls()[0];
  std::vector<k::Vec3> x(w0.vertices0_m.size()), v(x.size());
  const auto steps = static_cast<int>(0.2 / sp.step_s);
  for (int n = 1; n <= steps; ++n) {
    const double th = omega * n * sp.step_s;
    sim.set_wall_pose(0, {0, 0, 0}, th, {0, 0, 0}, omega);
    if (deformable) {
      for (std::size_t i = 0; i < x.size(); ++i) {
        RigidRotation r = w0.motion;
        r.set_pose({0, 0, 0}, th, {0, 0, 0}, omega);
        x[i] = r.place_point(w0.vertices0_m[i]);
        v[i] = r.velocity_at(x[i]);
      }
      sim.set_mesh_nodes(0, x, v);
    }
    sim.step();
  }
  WallRun r;
  r.energy = sim.energy();
  const Particles& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) r.positions.push_back({p.x_m[i], p.y_m[i], p.z_m[i]});
  const WallLoad& L = sim.wall_loads()[0];
  r.load_n = {L.force_n[0], L.force_n[1], L.force_n[2]};
  if (deformable)
    for (const k::Vec3& f : sim.mesh_node_forces(0)) r.node_force_sum_n += f;
  return r;
}

TEST(DeformableWall, MovedRigidlyItMatchesTheDrivenRigidWall) {
  const WallRun rigid = run_drum(false), defo = run_drum(true);
  // The two differ only in how the contact point's velocity is formed
  // (omega x r, or the barycentric mix of the vertices' omega x r: the same
  // linear field) and in the neighbour rebuild schedule: round-off. Energies
  // within 1e-9 of the total and positions within 1e-9 of a radius allow
  // round-off grown a million-fold, and catch any real difference (a wrong
  // weight, a velocity off by a step's rotation, which moved these spheres
  // by millimetres).
  const double total = rigid.energy.kinetic_total_j() + std::fabs(rigid.energy.potential_gravity_j);
  EXPECT_NEAR(defo.energy.kinetic_total_j(), rigid.energy.kinetic_total_j(), 1e-9 * total);
  EXPECT_NEAR(defo.energy.dissipated_total_j(), rigid.energy.dissipated_total_j(), 1e-9 * total);
  EXPECT_NEAR(defo.energy.work_by_walls_j, rigid.energy.work_by_walls_j, 1e-9 * total);
  double worst = 0.0;
  for (std::size_t i = 0; i < rigid.positions.size(); ++i)
    worst = std::max(worst, k::norm(defo.positions[i] - rigid.positions[i]));
  EXPECT_LT(worst, 1e-9 * 0.00635);
  EXPECT_GT(rigid.energy.dissipated_total_j(), 0.0);  // the spheres did collide with the wall
}

TEST(DeformableWall, VertexForcesAddUpToTheWallLoad) {
  const WallRun defo = run_drum(true);
  // Barycentric weights sum to one: the shares of each contact force add up
  // to it, to round-off of the sums (1e-12 of the load).
  ASSERT_GT(k::norm(defo.load_n), 0.0);
  EXPECT_LT(k::norm(defo.node_force_sum_n - defo.load_n), 1e-12 * k::norm(defo.load_n) + 1e-15);
}

// Normal restitution, -v_n after / v_n before, of a sphere (radius 6.35 mm,
// no gravity) at 0.5 m/s against a free deformable triangle whose three
// vertices each weigh vertex_mass_kg, struck at its centroid (weights 1/3,
// so the struck point weighs 3 vertex masses). The test integrates the
// vertices as the carcass does its nodes: half kick, drift, the DEM step,
// half kick with the forces it handed back.
double restitution_on_free_triangle(double e, double vertex_mass_kg, bool with_masses) {
  const double r = 0.00635, side = 0.06, v0 = 0.5;
  SceneSpec s;
  s.mat = material(e, 0.0);
  s.spheres.push_back({{0, 0, r + 0.0005}, {0, 0, -v0}, {}});
  auto base = build(s);
  Wall tri;
  tri.name = "triangle";
  tri.kind = WallKind::mesh;
  const double h = side * std::sqrt(3.0) / 2.0;  // centroid at the origin
  tri.vertices0_m = {{-side / 2, -h / 3, 0}, {side / 2, -h / 3, 0}, {0, 2 * h / 3, 0}};
  tri.triangles = {{0, 1, 2}};
  tri.vertices_m = tri.vertices0_m;
  tri.vertex_velocities_mps.assign(3, {});
  tri.motion.driven = true;
  tri.motion.axis = {0, 0, 1};
  tri.deformable = true;
  if (with_masses) tri.vertex_inverse_mass_per_kg.assign(3, 1.0 / vertex_mass_kg);
  MaterialTable mats({s.mat}, s.contact);
  SimulationParams sp;
  sp.step_s = base->step_s();
  sp.skin_m = s.skin_m;
  Simulation sim(base->particles(), {tri}, mats, sp);
  std::vector<k::Vec3> x = tri.vertices0_m, v(3), f(3);
  const double dt = sp.step_s;
  bool touched = false;
  for (int n = 0; n < 200000; ++n) {
    for (int i = 0; i < 3; ++i) {
      v[static_cast<std::size_t>(i)] += (0.5 * dt / vertex_mass_kg) * f[static_cast<std::size_t>(i)];
      x[static_cast<std::size_t>(i)] += dt * v[static_cast<std::size_t>(i)];
    }
    sim.set_mesh_nodes(0, x, v);
    sim.step();
    f = sim.mesh_node_forces(0);
    for (int i = 0; i < 3; ++i) v[static_cast<std::size_t>(i)] += (0.5 * dt / vertex_mass_kg) * f[static_cast<std::size_t>(i)];
    const bool touching = k::norm(f[0]) > 0.0;
    if (touched && !touching) break;
    touched = touched || touching;
  }
  EXPECT_TRUE(touched);
  const double v_sphere = sim.particles().vz_mps[0], v_tri = (v[0].z + v[1].z + v[2].z) / 3.0;
  return (v_sphere - v_tri) / v0;
}

// Two equal spheres of that kind meeting head-on at 0.5 m/s: the same
// two-body problem (reduced mass m / 2) as the sphere on a triangle of total
// mass m.
double restitution_of_two_spheres(double e) {
  const double r = 0.00635, v0 = 0.5;
  SceneSpec s;
  s.mat = material(e, 0.0);
  s.spheres.push_back({{0, 0, r + 0.0002}, {0, 0, -0.5 * v0}, {}});
  s.spheres.push_back({{0, 0, -r - 0.0002}, {0, 0, 0.5 * v0}, {}});
  auto sim = build(s);
  bool touched = false;
  for (int n = 0; n < 200000; ++n) {
    sim->step();
    const bool touching = sim->particles().z_m[0] - sim->particles().z_m[1] < 2 * r;
    if (touched && !touching) break;
    touched = touched || touching;
  }
  EXPECT_TRUE(touched);
  return (sim->particles().vz_mps[0] - sim->particles().vz_mps[1]) / v0;
}

// A sphere on the carcass meets the inertia of the mesh point it touches:
// the contact's damping (Tsuji's, from the restitution e for a two-body
// collision of reduced mass m*) must take m* = m M / (m + M), M the point's
// apparent mass, as a sphere-sphere contact takes it. Then the sphere on a
// free triangle of its own mass rebounds as two equal spheres do. With the
// sphere's mass alone (the wall as if infinitely heavy, as before
// 2026-12-20) the damping is sqrt(2) too large and the rebound too slow.
TEST(DeformableWall, ASphereOnALightMeshReboundsWithTheReducedMass) {
  const double e = 0.5;
  const double m = 900.0 * 4.0 / 3.0 * units::kPi * std::pow(0.00635, 3);
  const double pair = restitution_of_two_spheres(e);
  const double tri = restitution_on_free_triangle(e, m / 3.0, true);
  const double heavy = restitution_on_free_triangle(e, m / 3.0, false);
  std::printf("restitution: two spheres %.4f, sphere on a triangle of its mass %.4f (%.4f with the sphere's mass "
              "alone)\n", pair, tri, heavy);
  // Both step at 0.15 T_R; the triangle's vertices are integrated as the
  // carcass's nodes, a half kick apart from the sphere's Verlet. Measured
  // (2026-12-20): 0.5010 and 0.5044 at 0.15 T_R, 0.4991 and 0.4953 at
  // 0.075 T_R: the coupling and the contact's last step move e by under
  // 0.4 %, so 1 % bounds them and still tells 0.50 from the 0.37 that the
  // sqrt(2) damping gives.
  EXPECT_NEAR(pair, e, 0.01);
  EXPECT_NEAR(tri, pair, 0.01);
  EXPECT_LT(heavy, pair - 0.08);
}

}  // namespace
}  // namespace pfw::testing
