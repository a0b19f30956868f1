// Energy conservation (no dissipation) and the energy balance (with it).
#include <gtest/gtest.h>

#include <cmath>

#include "core/test_scenes.hpp"

namespace pfw::testing {
namespace {

constexpr double kR = 0.00635;

// A box of six planes holding a loose cloud of spheres on a lattice with
// seeded pseudo-random velocities.
SceneSpec box_cloud(int per_side, double speed, const MaterialConfig& mat) {
  SceneSpec s;
  s.mat = mat;
  const double a = 3.0 * kR, half = 0.5 * per_side * a;
  s.walls = {plane_wall({-half, 0, 0}, {1, 0, 0}), plane_wall({half, 0, 0}, {-1, 0, 0}),
             plane_wall({0, -half, 0}, {0, 1, 0}), plane_wall({0, half, 0}, {0, -1, 0}),
             plane_wall({0, 0, -half}, {0, 0, 1}), plane_wall({0, 0, half}, {0, 0, -1})};
  for (int w = 0; w < 6; ++w) s.walls[static_cast<std::size_t>(w)].name = "wall" + std::to_string(w);
  std::uint64_t seed = 12345;
  auto rnd = [&seed]() {  // LCG: enough for initial velocities
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(seed >> 11) * 0x1.0p-53 * 2.0 - 1.0;
  };
  for (int i = 0; i < per_side; ++i)
    for (int j = 0; j < per_side; ++j)
      for (int l = 0; l < per_side; ++l)
        s.spheres.push_back({{-half + (i + 0.5) * a, -half + (j + 0.5) * a, -half + (l + 0.5) * a},
                             {speed * rnd(), speed * rnd(), speed * rnd()},
                             {100 * rnd(), 100 * rnd(), 100 * rnd()}});
  s.gravity = {0, -9.81, 0};
  return s;
}

// Runs `steps` steps of the scene at dt = frac * T_R and returns the worst
// balance error over the run; *lost gets the energy dissipated by the end.
double worst_balance_error_j(SceneSpec s, double frac, int steps, double* lost = nullptr) {
  s.dt_s = frac * rayleigh_time_s(s.mat, kR);
  auto sim = build(s);
  const double e0 = total_energy(sim->energy());
  double worst = 0.0;
  for (int it = 0; it < steps; ++it) {
    sim->step();
    worst = std::max(worst, std::fabs(total_energy(sim->energy()) - e0));
  }
  if (lost) *lost = sim->energy().dissipated_total_j();
  return worst;
}

TEST(Energy, ConservedWithoutDampingAndFriction) {
  const SceneSpec s = box_cloud(5, 1.0, material(1.0, 0.0));
  const double e0 = total_energy(build(s)->energy());
  // Velocity Verlet is symplectic: the error stays bounded and is O(dt^2).
  // Measured worst relative errors over 10,000 steps: 7.2e-4 at 0.15 T_R,
  // 1.7e-4 at 0.075 T_R, 3.3e-5 at 0.0375 T_R (this scene, ~70 steps per
  // collision at 1 m/s). The bound 1e-4 is met at 0.0375 T_R.
  const double fine = worst_balance_error_j(s, 0.0375, 10000) / std::fabs(e0);
  EXPECT_LT(fine, 1e-4);
  // Second order: the same simulated time at twice the step has about four
  // times the error (3 to 6 allows for the error's oscillation).
  const double coarse = worst_balance_error_j(s, 0.075, 5000) / std::fabs(e0);
  EXPECT_GT(coarse / fine, 3.0);
  EXPECT_LT(coarse / fine, 6.0);
  std::printf("conservative: worst relative error %.3g at 0.0375 T_R, %.3g at 0.075 T_R\n", fine, coarse);
}

TEST(Energy, BalanceClosedWithDampingFrictionAndRolling) {
  MaterialConfig mat = material(0.6, 0.4, 1e7, 0.3, 900.0, 0.05);
  SceneSpec s = box_cloud(5, 1.0, mat);
  s.contact.rolling = RollingModel::epsd;
  {
    auto sim = build(s);
    sim->advance(2000);
    const EnergyLedger e = sim->energy();
    // Every kind of loss acts in this scene.
    EXPECT_GT(e.dissipated_normal_damping_j, 0.0);
    EXPECT_GT(e.dissipated_tangential_damping_j, 0.0);
    EXPECT_GT(e.dissipated_sliding_friction_j, 0.0);
    EXPECT_GT(e.dissipated_rolling_j, 0.0);
  }
  // The dissipative forces see half-step velocities (integrator.hpp, as in
  // LAMMPS and LIGGGHTS), so the energy they remove is first-order accurate
  // in dt: measured 5 % of the dissipated energy at 0.15 T_R, halving with
  // each halving of the step. At 0.0375 T_R it must be under 3 % (measured
  // 1.2 %), and the convergence must be first order (ratio 1.5-3 for a
  // halved step over the same simulated time).
  double lost_fine = 0, lost_coarse = 0;
  const double fine = worst_balance_error_j(s, 0.0375, 10000, &lost_fine) / 1.0;
  const double coarse = worst_balance_error_j(s, 0.075, 5000, &lost_coarse);
  EXPECT_LT(fine / lost_fine, 0.03);
  EXPECT_GT((coarse / lost_coarse) / (fine / lost_fine), 1.5);
  EXPECT_LT((coarse / lost_coarse) / (fine / lost_fine), 3.0);
  std::printf("balance: worst error / dissipated = %.3g at 0.0375 T_R, %.3g at 0.075 T_R\n",
              fine / lost_fine, coarse / lost_coarse);
}

}  // namespace
}  // namespace pfw::testing
