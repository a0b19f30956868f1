// A deformable mesh wall (the wheel's carcass) against the same mesh as a
// driven rigid wall: moved rigidly, vertex by vertex with the rigid motion's
// velocities, it must give the same dynamics and energies, and the forces it
// hands back to its vertices must add up to its load.
#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace pfw::testing
