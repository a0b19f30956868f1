// The instability guard (Simulation::instability): quiet on a sane state,
// and it names the particle whose state is not finite or whose speed is
// beyond the bound (half the slowest elastic wave speed of the particle
// materials).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/test_scenes.hpp"

namespace pfw {
namespace {

Simulation two_spheres(double e_pa) {
  const MaterialConfig m = testing::material(0.6, 0.4, e_pa);
  Particles p = testing::make_particles({{{0, 0, 0}, {1, 0, 0}, {}}, {{0.1, 0, 0}, {-1, 0, 0}, {}}}, 900.0);
  SimulationParams sp;
  sp.step_s = 1e-5;
  sp.skin_m = 0.003;
  return Simulation(p, {}, MaterialTable({m}, ContactConfig{}), sp);
}

TEST(Guard, QuietOnASaneStateAndBoundByTheWaveSpeed) {
  Simulation sim = two_spheres(1e7);
  EXPECT_EQ(sim.instability(), "");
  // sqrt(1e7 / 900) = 105.4 m/s: the bound is half of it.
  EXPECT_NEAR(sim.speed_bound_mps(), 0.5 * std::sqrt(1e7 / 900.0), 1e-9);
}

TEST(Guard, NamesAParticleBeyondTheSpeedBound) {
  Simulation sim = two_spheres(1e7);
  sim.mutable_particles().vy_mps[1] = 1.01 * sim.speed_bound_mps();
  const std::string what = sim.instability();
  EXPECT_NE(what.find("particle id 2 moves at"), std::string::npos) << what;
  EXPECT_NE(what.find("time step"), std::string::npos) << what;
  sim.mutable_particles().vy_mps[1] = 0.99 * sim.speed_bound_mps();
  EXPECT_EQ(sim.instability(), "");
}

TEST(Guard, NamesAParticleWhoseStateIsNotFinite) {
  for (int field = 0; field < 3; ++field) {
    Simulation sim = two_spheres(1e7);
    Particles& p = sim.mutable_particles();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (field == 0) p.x_m[0] = nan;
    if (field == 1) p.vz_mps[0] = std::numeric_limits<double>::infinity();
    if (field == 2) p.wx_radps[0] = nan;
    const std::string what = sim.instability();
    EXPECT_NE(what.find("particle id 1: its state is not finite"), std::string::npos) << field << ": " << what;
  }
}

// Enough particles for the parallel scan (Simulation::kParallelMinParticles),
// two of them at fault: the guard names the first in the particles' order,
// as the serial scan did, whichever thread found which.
TEST(Guard, TheParallelScanNamesTheFirstParticleAtFault) {
  const MaterialConfig m = testing::material(0.6, 0.4, 1e7);
  const std::size_t n = 2 * Simulation::kParallelMinParticles;
  std::vector<testing::SphereInit> s(n);
  for (std::size_t i = 0; i < n; ++i) s[i] = {{0.05 * double(i % 64), 0.05 * double(i / 64), 0}, {}, {}, 0.01};
  SimulationParams sp;
  sp.step_s = 1e-5;
  sp.skin_m = 0.003;
  for (int order = 0; order < 2; ++order) {
    Simulation sim(testing::make_particles(s, 900.0), {}, MaterialTable({m}, ContactConfig{}), sp);
    ASSERT_EQ(sim.instability(), "");
    Particles& p = sim.mutable_particles();
    const std::size_t early = n / 4, late = 3 * n / 4;  // in the two threads' halves
    // order 0: too fast first, not finite later; order 1: the other way round.
    p.vx_mps[order == 0 ? early : late] = 2.0 * sim.speed_bound_mps();
    p.y_m[order == 0 ? late : early] = std::numeric_limits<double>::quiet_NaN();
    const std::string what = sim.instability();
    const std::string first = "particle id " + std::to_string(p.id[early]);
    EXPECT_EQ(what.rfind(first, 0), 0u) << what;
    EXPECT_NE(what.find(order == 0 ? "moves at" : "is not finite"), std::string::npos) << what;
  }
}

// Two spheres of radius r = 6.35 mm placed overlapping by a fraction of r:
// the guard is quiet at 90 % and names the overlap at 110 % (its bound is a
// whole radius).
TEST(Guard, NamesAContactOverlappingBeyondARadius) {
  const MaterialConfig m = testing::material(0.6, 0.4, 1e7);
  const double r = 0.00635;
  for (double frac : {0.9, 1.1}) {
    Particles p = testing::make_particles({{{0, 0, 0}, {}, {}}, {{2 * r - frac * r, 0, 0}, {}, {}}}, 900.0);
    SimulationParams sp;
    sp.step_s = 1e-5;
    sp.skin_m = 0.003;
    const Simulation sim(p, {}, MaterialTable({m}, ContactConfig{}), sp);  // its first forces are computed
    EXPECT_NEAR(sim.peak_overlap_fraction(), frac, 1e-12);
    const std::string what = sim.instability();
    if (frac < 1.0) EXPECT_EQ(what, "");
    else EXPECT_NE(what.find("a contact overlaps by 110.0"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace pfw
