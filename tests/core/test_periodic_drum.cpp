// The pieces of the annular drum (configs/drum_annulus.yaml; issue 14):
// periodic boundaries along one axis, a cylinder facing outward, a wall
// motion that starts later, and the charge measures, each against brute
// force or an analytic result.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <string>

#include "common/units.hpp"
#include "core/charge_measures.hpp"
#include "core/neighbour_grid.hpp"
#include "core/periodic.hpp"
#include "core/test_scenes.hpp"

namespace pfw::testing {
namespace {

constexpr double kR = 0.00635;

TEST(Periodic, WrapAndNearestImage) {
  const Periodic p{2, -0.03, 0.06};
  EXPECT_DOUBLE_EQ(p.wrap(0.031), -0.029);
  EXPECT_DOUBLE_EQ(p.wrap(-0.031), 0.029);
  EXPECT_DOUBLE_EQ(p.wrap(0.01), 0.01);
  EXPECT_GE(p.wrap(0.03), -0.03);
  EXPECT_LT(p.wrap(0.03 - 1e-18), 0.03);  // just below the face: never wrapped onto it
  EXPECT_DOUBLE_EQ(p.image(0.05), 0.06);  // 0.05 apart: the near image is 0.01 the other way
  EXPECT_DOUBLE_EQ(p.image(0.02), 0.0);
  EXPECT_DOUBLE_EQ(p.image(-0.05), -0.06);
}

TEST(Periodic, PairsMatchBruteForceNearestImages) {
  // A dense cloud in a slab 4.2 cells long along the periodic axis (each of
  // the three in turn: the search walks rows of cells along z, wrapped
  // differently when z is the periodic one), some particles up to a half
  // skin outside it (as between builds), 2 % wide (skins up to the cap).
  for (int axis = 0; axis < 3; ++axis) {
    SCOPED_TRACE("periodic axis " + std::to_string(axis));
    constexpr std::size_t n = 2500;
    const double base = 0.0008, rmax = 0.007, cell = 2.0 * rmax + 2.0 * base;
    const Periodic per{axis, -0.021, 4.2 * cell};
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> pos(-0.07, 0.07),
        ppos(per.min_m - base, per.min_m + per.length_m + base), rad(0.004, 0.007), u(0.0, 1.0);
    std::vector<double> c[3] = {std::vector<double>(n), std::vector<double>(n), std::vector<double>(n)};
    std::vector<double> r(n), h(n);
    std::size_t wide = 0;
    for (std::size_t i = 0; i < n; ++i) {
      for (int d = 0; d < 3; ++d) c[d][i] = d == axis ? ppos(rng) : pos(rng);
      r[i] = rad(rng);
      h[i] = base;
      if (u(rng) < 0.02) { h[i] = base + 2.0 * rmax * u(rng); ++wide; }
    }
    ASSERT_GT(wide, 20u);
    NeighbourGrid grid;
    grid.bin(c[0].data(), c[1].data(), c[2].data(), n, cell, per);
    PairList list;
    grid.build_pairs(c[0].data(), c[1].data(), c[2].data(), r.data(), h.data(), n, base, list);
    std::set<std::pair<std::uint32_t, std::uint32_t>> want;
    std::size_t across = 0;
    for (std::uint32_t i = 0; i < n; ++i)
      for (std::uint32_t j = i + 1; j < n; ++j) {
        double d[3] = {c[0][i] - c[0][j], c[1][i] - c[1][j], c[2][i] - c[2][j]};
        const double shift = per.image(d[axis]);
        d[axis] -= shift;
        const double reach = r[i] + r[j] + h[i] + h[j];
        if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < reach * reach) {
          want.insert({i, j});
          across += shift != 0.0;
        }
      }
    ASSERT_GT(across, 100u);  // the test sees pairs across the faces
    ASSERT_EQ(list.size(), want.size());  // none missed, none twice
    std::size_t k = 0;
    for (const auto& [i, j] : want) {
      ASSERT_EQ(list.i[k], i);
      ASSERT_EQ(list.j[k], j);
      ++k;
    }
  }
}

TEST(Periodic, PeriodUnderThreeCellsIsRefused) {
  std::vector<double> x{0}, y{0}, z{0};
  NeighbourGrid grid;
  EXPECT_THROW(grid.bin(x.data(), y.data(), z.data(), 1, 0.01, Periodic{2, 0.0, 0.029}), std::invalid_argument);
}

// Two spheres meeting obliquely with friction, once in the middle of space
// and once across the periodic face at z = +-L/2: the same collision, so the
// same velocities and spins after it. Not bit for bit (the coordinates
// differ by a period, and their differences round differently at 1e-17 m),
// so to 1e-9 relative: round-off, six orders below any physical effect.
TEST(Periodic, CollisionAcrossTheFaceEqualsTheSameOneInside) {
  const double L = 0.08, gap = 0.2 * kR;
  const auto collide = [&](bool periodic) {
    SceneSpec s;
    s.mat = material(0.6, 0.4);
    const double zc = periodic ? 0.5 * L : 0.0;  // the contact point's z
    s.spheres = {{{0.001, 0, zc - kR - gap / 2}, {0.2, 0.1, 1.0}, {0, 3, 0}},
                 {{-0.001, 0, zc + kR + gap / 2 - (periodic ? L : 0.0)}, {-0.1, 0, -1.0}, {}}};
    if (periodic) s.periodic = Periodic{2, -0.5 * L, L};
    auto sim = build(s);
    bool touched = false;
    int steps = 0;
    for (; steps < 20000; ++steps) {
      sim->step();
      const bool now = sim->sample().particle_contacts > 0;
      if (touched && !now) break;
      touched |= now;
    }
    EXPECT_TRUE(touched) << (periodic ? "periodic" : "open");
    const Particles& p = sim->particles();
    std::vector<double> out;
    for (std::int64_t id : {1, 2}) {
      const std::size_t i = slot_of(p, id);
      out.insert(out.end(), {p.vx_mps[i], p.vy_mps[i], p.vz_mps[i], p.wx_radps[i], p.wy_radps[i], p.wz_radps[i]});
    }
    out.push_back(steps);
    return out;
  };
  const std::vector<double> open = collide(false), per = collide(true);
  ASSERT_EQ(open.size(), per.size());
  EXPECT_EQ(open.back(), per.back());  // the same number of steps in contact
  for (std::size_t k = 0; k + 1 < open.size(); ++k) EXPECT_NEAR(per[k], open[k], 1e-9 * (1.0 + std::fabs(open[k]))) << k;
  EXPECT_LT(open[2], 0.0);  // sphere 1 came back: a real collision
}

TEST(Periodic, ParticlesAreWrappedBackIntoTheSlab) {
  // One sphere flying along +z through a slab of 0.06 m for 0.5 s (0.5 m):
  // after every build its z is back in [min, max), and its path is unchanged.
  SceneSpec s;
  s.mat = material(0.6, 0.4);
  s.spheres = {{{0, 0, 0}, {0, 0, 1.0}, {}}, {{0.05, 0, 0}, {}, {}}};  // a second one so the list is not empty
  s.periodic = Periodic{2, -0.03, 0.06};
  s.dt_s = 1e-4;
  auto sim = build(s);
  for (int i = 0; i < 5000; ++i) sim->step();
  const Particles& p = sim->particles();
  const std::size_t a = slot_of(p, 1);
  EXPECT_GE(p.z_m[a], -0.03 - 0.5 * s.skin_m);
  EXPECT_LT(p.z_m[a], 0.03 + 0.5 * s.skin_m);
  EXPECT_NEAR(s.periodic.wrap(p.z_m[a]), s.periodic.wrap(0.5), 1e-12);
  EXPECT_GT(sim->neighbour_builds(), 5);  // it was rebuilt (and wrapped) on the way
}

TEST(OutwardCylinder, GeometryIsTheOutsideOfTheCylinder) {
  const k::Vec3 axis{0, 0, 1}, point{0, 0, 0};
  const double R = 0.127;
  const k::ContactGeom g = k::sphere_cylinder_outside({R + kR - 1e-4, 0, 0.3}, kR, point, axis, R, 0.0);
  EXPECT_NEAR(g.overlap_m, 1e-4, 1e-15);
  EXPECT_DOUBLE_EQ(g.normal.x, 1.0);  // from the wall out, towards the sphere
  EXPECT_LE(k::sphere_cylinder_outside({0, R + kR + 1e-6, 0}, kR, point, axis, R, 0.0).overlap_m, 0.0);
  EXPECT_LE(k::sphere_cylinder_outside({R + kR - 1e-4, 0, 0.3}, kR, point, axis, R, 0.2).overlap_m, 0.0);  // past its end
}

TEST(OutwardCylinder, HeadOnBounceHasTheMaterialsRestitution) {
  // A sphere thrown radially at a fixed outward-facing cylinder (no gravity):
  // it comes back at e times its speed. 2 %: as Restitution.* (the damping
  // sees half-step velocities, an O(dt / t_c) error; here about 60 steps per
  // contact at 0.15 T_R).
  for (double e : {0.3, 0.6}) {
    SceneSpec s;
    s.mat = material(e, 0.4);
    WallConfig w;
    w.name = "rim";
    w.kind = WallKind::cylinder;
    w.facing = CylinderFacing::outward;
    w.radius_m = 0.127;
    w.axis = {0, 0, 1};
    s.walls = {w};
    const double v = 1.0;
    s.spheres = {{{0.127 + kR + 0.001, 0, 0}, {-v, 0, 0}, {}}};
    s.dt_s = 2e-6;
    auto sim = build(s);
    for (int i = 0; i < 20000 && !(sim->particles().vx_mps[0] > 0 && sim->sample().wall_contacts == 0); ++i) sim->step();
    EXPECT_NEAR(sim->particles().vx_mps[0] / v, e, 0.02 * e) << e;
  }
}

TEST(WallMotion, AtRestUntilItsStartThenAtItsRate) {
  RigidRotation m;
  m.rate_radps = 2.0;
  m.start_s = 0.5;
  m.advance_to(0.25);
  EXPECT_EQ(m.omega_radps, 0.0);
  EXPECT_EQ(m.angle_rad, 0.0);
  EXPECT_TRUE(m.moves());  // it will: the rebuild test keeps a frame for it
  m.advance_to(1.5);
  EXPECT_EQ(m.omega_radps, 2.0);
  EXPECT_DOUBLE_EQ(m.angle_rad, 2.0);
}

// Particles laid out on half a ring (a lopsided charge), sampled every 5
// degrees of the vessel's turn over 4 revolutions.
struct Ring { Particles p; std::vector<double> theta0, radius; };
Ring half_ring(std::size_t n, double R) {
  Ring r;
  r.p.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    r.p.id[i] = static_cast<std::int64_t>(i) + 1;
    r.p.radius_m[i] = kR;
    r.p.mass_kg[i] = 1.0;
    r.theta0.push_back(units::kPi * (static_cast<double>(i) + 0.5) / static_cast<double>(n));  // 0..pi
    r.radius.push_back(R - kR - 0.001 * static_cast<double>(i % 3));
  }
  return r;
}

TEST(ChargeMeasures, LopsidedChargeTurningRigidlyIsCorotatingSteadyAndCentredOnAverage) {
  const double R = 0.3, w = 5.0, rev_s = 2.0 * units::kPi / w;
  Ring ring = half_ring(60, R);
  ChargeMeasures c(R, 4.0 * kR);
  const ChargeAxis axis{{0, 0, 0}, {0, 0, 1}, w};
  for (int s = 0; s <= 4 * 72; ++s) {
    const double t = rev_s * s / 72.0;
    for (std::size_t i = 0; i < ring.p.size(); ++i) {
      const double th = ring.theta0[i] + w * t, rho = ring.radius[i];
      ring.p.x_m[i] = rho * std::cos(th); ring.p.y_m[i] = rho * std::sin(th); ring.p.z_m[i] = 0.01;
      ring.p.vx_mps[i] = -w * rho * std::sin(th); ring.p.vy_mps[i] = w * rho * std::cos(th); ring.p.vz_mps[i] = 0;
    }
    c.sample(ring.p, axis, t, [&](std::size_t i) { return R - std::hypot(ring.p.x_m[i], ring.p.y_m[i]) - kR; });
  }
  const ChargeResult r = c.result();
  EXPECT_NEAR(r.revolutions_measured, 4.0, 1e-12);
  EXPECT_NEAR(r.fraction_corotating, 1.0, 0.0);
  EXPECT_NEAR(r.fraction_near_wall, 1.0, 0.0);
  EXPECT_LT(r.granular_temperature_frac, 1e-12);
  // Its lab-frame centre goes round with it: the mean over whole turns is the
  // axis (the samples are even in angle, so it cancels to round-off), and the
  // drift between the first and last 2 whole turns is nil. The instantaneous
  // offset (2/pi of the ring's radius, 190 mm) is what a half-turn window would see.
  EXPECT_LT(r.com_offset_mm, 1e-9);
  EXPECT_LT(r.com_drift_mm, 1e-9);
}

TEST(ChargeMeasures, ChargeAtRestInTheLabIsNotCorotatingAndKeepsItsOffset) {
  // The same half ring held still while the vessel turns (a slumped bed):
  // offset = the centroid's distance from the axis, granular temperature =
  // rms(omega rho) / (omega R), nothing co-rotates.
  const double R = 0.3, w = 5.0, rev_s = 2.0 * units::kPi / w;
  Ring ring = half_ring(60, R);
  double cx = 0, cy = 0, sum_v2 = 0;
  for (std::size_t i = 0; i < ring.p.size(); ++i) {
    const double th = ring.theta0[i], rho = ring.radius[i];
    ring.p.x_m[i] = rho * std::cos(th); ring.p.y_m[i] = rho * std::sin(th);
    cx += ring.p.x_m[i] / 60.0; cy += ring.p.y_m[i] / 60.0;
    sum_v2 += w * w * rho * rho;
  }
  ChargeMeasures c(R, 4.0 * kR);
  const ChargeAxis axis{{0, 0, 0}, {0, 0, 1}, w};
  for (int s = 0; s <= 2 * 72; ++s)
    c.sample(ring.p, axis, rev_s * s / 72.0, [&](std::size_t) { return 0.0; });
  const ChargeResult r = c.result();
  EXPECT_NEAR(r.com_offset_mm, 1e3 * std::hypot(cx, cy), 1e-9);
  EXPECT_NEAR(r.com_drift_mm, 0.0, 1e-9);
  EXPECT_EQ(r.fraction_corotating, 0.0);
  EXPECT_NEAR(r.granular_temperature_frac, std::sqrt(sum_v2 / 60.0) / (w * R), 1e-12);
}

TEST(ChargeMeasures, AWindowOfTwoRevolutionsShortByPartOfASampleHasItsDrift) {
  // A window meant to be 2 revolutions ends at the last sample before the
  // second turn is complete: here 1.998 revolutions, as a spin run of the
  // reduced map measured them. It still has one whole revolution at each end.
  const double R = 0.3, w = 5.0, rev_s = 2.0 * units::kPi / w;
  Ring ring = half_ring(10, R);
  ChargeMeasures c(R, 4.0 * kR);
  const ChargeAxis axis{{0, 0, 0}, {0, 0, 1}, w};
  for (int s = 0; s < 2 * 72; ++s) c.sample(ring.p, axis, rev_s * s / 72.0, [](std::size_t) { return 0.0; });
  c.sample(ring.p, axis, rev_s * 1.998, [](std::size_t) { return 0.0; });
  const ChargeResult r = c.result();
  EXPECT_NEAR(r.revolutions_measured, 1.998, 1e-9);
  EXPECT_NEAR(r.com_drift_mm, 0.0, 1e-9);  // a charge held still: no drift, and computed
}

TEST(ChargeMeasures, DriftNeedsTwoWholeRevolutions) {
  const double R = 0.3, w = 5.0, rev_s = 2.0 * units::kPi / w;
  Ring ring = half_ring(10, R);
  ChargeMeasures c(R, 4.0 * kR);
  for (int s = 0; s <= 72; ++s) c.sample(ring.p, ChargeAxis{{0, 0, 0}, {0, 0, 1}, w}, rev_s * s / 72.0, [](std::size_t) { return 0.0; });
  EXPECT_TRUE(std::isnan(c.result().com_drift_mm));  // one revolution: no two whole ones to compare
}

}  // namespace
}  // namespace pfw::testing
