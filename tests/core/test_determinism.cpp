// Bitwise determinism: same run twice at 2 threads, and 1 against 2 threads.
// The design makes the second possible: every list and every reduction has
// an order fixed by the data (fixed blocks summed in block order, pairs
// sorted by index), never by the threads (see src/core/simulation.hpp).
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>

#include "core/scene.hpp"

namespace pfw {
namespace {

SceneConfig drum(int count) {
  SceneConfig c;
  MaterialConfig m;
  m.name = "pp"; m.density_kg_per_m3 = 900; m.youngs_modulus_pa = 1e7; m.poisson_ratio = 0.3;
  m.restitution = 0.6; m.sliding_friction = 0.4; m.rolling_friction = 0.02;
  c.materials = {m};
  c.contact.rolling = RollingModel::epsd;
  c.particles.material = "pp";
  c.particles.radius_m = 0.00635;
  c.particles.count = count;
  c.particles.lattice_spacing_m = 0.0135;
  c.particles.lattice_jitter_m = 0.0002;
  c.particles.initial_solid_body_rotation = false;
  WallConfig cyl;
  cyl.name = "drum"; cyl.kind = WallKind::cylinder; cyl.material = "pp";
  cyl.axis = {0, 0, 1}; cyl.radius_m = 0.2; cyl.length_m = 0.1; cyl.motion.rpm = 60;
  c.walls.push_back(cyl);
  for (double side : {-1.0, 1.0}) {
    WallConfig end;
    end.name = side < 0 ? "lo" : "hi";
    end.kind = WallKind::disc;
    end.material = "pp";
    end.point_m = {0, 0, 0.05 * side};
    end.normal = {0, 0, -side};
    end.disc_radius_m = 0.2;
    end.motion.rpm = 60;
    c.walls.push_back(end);
  }
  c.neighbour.skin_m = 0.003175;
  c.neighbour.sort_every_builds = 3;  // exercise re-sorting with history carried
  return c;
}

std::uint64_t state_hash(const Particles& p) {
  // FNV-1a over the bytes of every state array in id order.
  std::vector<std::size_t> slot(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) slot[static_cast<std::size_t>(p.id[i] - 1)] = i;
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&h](double v) {
    unsigned char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    for (unsigned char c : b) { h ^= c; h *= 1099511628211ULL; }
  };
  for (std::size_t s : slot)
    for (const auto* a : {&p.x_m, &p.y_m, &p.z_m, &p.vx_mps, &p.vy_mps, &p.vz_mps, &p.wx_radps, &p.wy_radps, &p.wz_radps})
      mix((*a)[s]);
  return h;
}

std::uint64_t run(int threads) {
  omp_set_num_threads(threads);
  // Above the size at which the loops go parallel, or the test proves nothing.
  constexpr int kCount = 3000;
  static_assert(kCount >= static_cast<int>(Simulation::kParallelMinParticles));
  BuiltScene b = build_scene(drum(kCount), {}, nullptr);
  b.sim->advance(1000);  // includes many rebuilds and re-sorts
  EXPECT_GT(b.sim->neighbour_builds(), 5);
  return state_hash(b.sim->particles());
}

TEST(Determinism, SameRunTwiceAtTwoThreads) { EXPECT_EQ(run(2), run(2)); }
TEST(Determinism, OneThreadEqualsTwoThreads) { EXPECT_EQ(run(1), run(2)); }

}  // namespace
}  // namespace pfw
