// Neighbour search with per-particle skins (the adaptive skin): the pair
// list against brute force, and whole runs with adaptive skins against the
// same runs with one skin for all. With no re-sorting the two lists differ
// only in pairs that never touch, so the runs must agree bit for bit; a
// contact the adaptive list missed would show as a difference.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <random>
#include <set>

#include "common/units.hpp"
#include "core/neighbour_grid.hpp"
#include "core/test_scenes.hpp"

namespace pfw::testing {
namespace {

TEST(NeighbourGrid, PerParticleSkinsMatchBruteForce) {
  // A dense random cloud, radii 4-7 mm, base half skin 0.8 mm, 2 % of the
  // particles wide (half skins up to the cap the simulation uses).
  constexpr std::size_t n = 3000;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-0.08, 0.08), rad(0.004, 0.007), u(0.0, 1.0);
  std::vector<double> x(n), y(n), z(n), r(n), h(n);
  const double base = 0.0008, rmax = 0.007;
  std::size_t wide = 0;
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = pos(rng); y[i] = pos(rng); z[i] = pos(rng); r[i] = rad(rng);
    h[i] = base;
    if (u(rng) < 0.02) { h[i] = base + 2.0 * rmax * u(rng); ++wide; }
  }
  ASSERT_GT(wide, 20u);
  NeighbourGrid grid;
  grid.bin(x.data(), y.data(), z.data(), n, 2.0 * rmax + 2.0 * base);
  PairList list;
  grid.build_pairs(x.data(), y.data(), z.data(), r.data(), h.data(), n, base, list);

  std::set<std::pair<std::uint32_t, std::uint32_t>> want;
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = i + 1; j < n; ++j) {
      const double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j], reach = r[i] + r[j] + h[i] + h[j];
      if (dx * dx + dy * dy + dz * dz < reach * reach) want.insert({i, j});
    }
  ASSERT_EQ(list.size(), want.size());
  std::size_t k = 0;
  for (const auto& [i, j] : want) {  // same pairs, in (i, j) order, CSR consistent
    ASSERT_EQ(list.i[k], i);
    ASSERT_EQ(list.j[k], j);
    ASSERT_GE(k, list.first[i]);
    ASSERT_LT(k, list.first[i + 1]);
    ++k;
  }
}

struct SkinRun {
  std::vector<double> state;
  std::int64_t builds = 0;
  std::size_t most_wide = 0;
};

// The spun drum of test_scenes.hpp with the spatial re-sort off, so both
// runs keep the same slots: the lists differ only in pairs that never touch.
SkinRun analytic_drum(bool adaptive, int threads) {
  omp_set_num_threads(threads);
  SceneSpec s = spun_drum();
  s.sort_every_builds = 0;
  s.adaptive_skin = adaptive;
  auto sim = build(s);
  SkinRun out;
  for (int n = 0; n < 1500; ++n) {
    sim->step();
    out.most_wide = std::max(out.most_wide, sim->wide_particles());
  }
  out.state = state_bits(sim->particles());
  out.builds = sim->neighbour_builds();
  return out;
}

TEST(AdaptiveSkin, SameBitsAsOneSkinForAllInADrum) {
  const SkinRun classic = analytic_drum(false, 2), adaptive = analytic_drum(true, 2);
  ASSERT_GE(classic.state.size() / 9, Simulation::kParallelMinParticles);  // the parallel loops run
  EXPECT_EQ(classic.most_wide, 0u);
  EXPECT_GT(adaptive.most_wide, 0u);
  // The point of it: the thrown spheres no longer set the rebuild interval.
  EXPECT_LT(2 * adaptive.builds, classic.builds) << adaptive.builds << " against " << classic.builds;
  EXPECT_TRUE(bitwise_equal(classic.state, adaptive.state));
  EXPECT_TRUE(bitwise_equal(adaptive.state, analytic_drum(true, 1).state));  // thread-count independent
}

// 243 spheres in a closed triangle-mesh drum turning at 2 rev/s, three of
// them thrown at 3 m/s: the mesh candidates of the wide particles.
SkinRun mesh_drum_run(bool adaptive) {
  SceneSpec s;
  s.mat = material(0.6, 0.4);
  s.gravity = {0, -9.81, 0};
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j)
      for (int l = 0; l < 3; ++l)
        s.spheres.push_back({{-0.054 + 0.0135 * i, -0.054 + 0.0135 * j, -0.0135 + 0.0135 * l}, {}, {}});
  for (std::size_t t = 0; t < 3; ++t) s.spheres[40 + 70 * t].v = {3.0, 1.0 - static_cast<double>(t), 0.5};
  const double omega = 4.0 * units::kPi;
  auto base = build(s);
  Wall drum = mesh_drum(0.08, 0.06, 48);
  SimulationParams sp;
  sp.step_s = base->step_s();
  sp.skin_m = s.skin_m;
  sp.gravity_mps2 = s.gravity;
  sp.sort_every_builds = 0;
  sp.adaptive_skin = adaptive;
  Simulation sim(base->particles(), {drum}, MaterialTable({s.mat}, s.contact), sp);
  SkinRun out;
  for (int n = 1; n <= 4000; ++n) {
    sim.set_wall_pose(0, {0, 0, 0}, omega * n * sp.step_s, {0, 0, 0}, omega);
    sim.step();
    out.most_wide = std::max(out.most_wide, sim.wide_particles());
  }
  out.state = state_bits(sim.particles());
  out.builds = sim.neighbour_builds();
  return out;
}

TEST(AdaptiveSkin, SameBitsAsOneSkinForAllInAMeshDrum) {
  const SkinRun classic = mesh_drum_run(false), adaptive = mesh_drum_run(true);
  EXPECT_GT(adaptive.most_wide, 0u);
  EXPECT_LT(adaptive.builds, classic.builds) << adaptive.builds << " against " << classic.builds;
  EXPECT_TRUE(bitwise_equal(classic.state, adaptive.state));
}

}  // namespace
}  // namespace pfw::testing
