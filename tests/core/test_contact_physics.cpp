// Single-contact physics of the DEM core against analytic results.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "analytic/damped_hertz.hpp"
#include "analytic/hertz_analytic.hpp"
#include "common/units.hpp"
#include "core/test_scenes.hpp"

namespace pfw::testing {
namespace {

constexpr double kR = 0.00635;  // the wheel's sphere: d = 12.7 mm

// Two equal spheres approaching head-on at relative speed v; returns the
// measured peak force, contact duration and rebound speed ratio.
// max_pull_n: the largest force pulling the two together (0 if none).
struct ImpactResult { double peak_force_n, contact_time_s, restitution, max_pull_n; };

ImpactResult head_on(double v_rel, const MaterialConfig& mat, double steps_per_contact, bool limit_damping = false) {
  const double m = mat.density_kg_per_m3 * 4.0 / 3.0 * units::kPi * kR * kR * kR;
  const double ee = analytic::e_eff(mat.youngs_modulus_pa, mat.poisson_ratio, mat.youngs_modulus_pa, mat.poisson_ratio);
  const analytic::HertzImpact h{0.5 * m, 0.5 * kR, ee, v_rel};
  SceneSpec s;
  s.mat = mat;
  s.contact.limit_damping = limit_damping;
  const double gap = 0.2 * kR;
  s.spheres = {{{-kR - gap / 2, 0, 0}, {0.5 * v_rel, 0, 0}, {}}, {{kR + gap / 2, 0, 0}, {-0.5 * v_rel, 0, 0}, {}}};
  s.dt_s = h.contact_time_s() / steps_per_contact;
  s.skin_m = 0.5 * kR;
  auto sim = build(s);
  ImpactResult r{0, 0, 0, 0};
  int contact_steps = 0;
  bool touched = false;
  for (int it = 0; it < 100000; ++it) {
    sim->step();
    const auto smp = sim->sample();
    if (smp.particle_contacts > 0) {
      touched = true;
      ++contact_steps;
      const auto& p = sim->particles();
      r.peak_force_n = std::max(r.peak_force_n, std::fabs(p.fx_n[slot_of(p, 1)]));
      r.max_pull_n = std::max(r.max_pull_n, p.fx_n[slot_of(p, 1)]);  // sphere 1 is on the -x side
    } else if (touched) {
      break;
    }
  }
  const auto& p = sim->particles();
  const double v_after = p.vx_mps[slot_of(p, 2)] - p.vx_mps[slot_of(p, 1)];
  // Forces act over contact_steps intervals of dt (overlap > 0 at each
  // sampled end of step): resolution of one step.
  r.contact_time_s = contact_steps * s.dt_s;
  r.restitution = v_after / v_rel;
  return r;
}

TEST(HertzImpact, PeakForceAndDurationAtTwoSpeeds) {
  for (double v : {0.5, 4.0}) {  // a gentle settle and the drum's rim speed
    const MaterialConfig mat = material(1.0, 0.0);
    const double m = mat.density_kg_per_m3 * 4.0 / 3.0 * units::kPi * kR * kR * kR;
    const analytic::HertzImpact h{0.5 * m, 0.5 * kR,
                                  analytic::e_eff(1e7, 0.3, 1e7, 0.3), v};
    // 400 steps per contact: the duration is counted in whole steps (0.25 %
    // resolution) and the sampled peak misses the true one by at most
    // (pi/400)^2/8 ~ 1e-5 relative; the 2 % then tests the force law,
    // not the sampling.
    const ImpactResult r = head_on(v, mat, 400.0);
    EXPECT_NEAR(r.peak_force_n / h.peak_force_n(), 1.0, 0.02) << "v = " << v;
    EXPECT_NEAR(r.contact_time_s / h.contact_time_s(), 1.0, 0.02) << "v = " << v;
    // Elastic: rebound at the impact speed (energy error of Verlet ~ dt^2).
    EXPECT_NEAR(r.restitution, 1.0, 1e-3) << "v = " << v;
  }
}

TEST(Restitution, RecoveredForThreeValues) {
  for (double e : {0.3, 0.6, 0.9}) {
    for (double v : {0.5, 4.0}) {  // speed independence of the Hertz-Tsuji law
      // 200 steps per contact: the damping sees half-step velocities, an
      // O(dt / t_c) error in the dissipated energy, ~0.5 % here; 2 % is the
      // issue's bound.
      const ImpactResult r = head_on(v, material(e, 0.0), 200.0);
      EXPECT_NEAR(r.restitution / e, 1.0, 0.02) << "e = " << e << ", v = " << v;
    }
  }
}

// contact.limit_damping: the normal force is floored at zero. Tsuji's form
// pulls a parting contact together at its end (its dashpot outpulls the
// spring as the overlap vanishes); floored, it never pulls and, with Tsuji's
// beta, would rebound above e (the oracle: 0.3 -> 0.397, 0.6 -> 0.632,
// 0.9 -> 0.902). pfwheel solves beta for the floored law
// (k::limited_tsuji_beta), so the configured e is what a head-on impact
// gives either way: checked against the independent oracle (its own RK4 at
// half the step: 1e-4 bounds the two integrations' difference and the
// bisection's) and in the DEM at two speeds, to the 2 % of the test above
// (its 0.5 % half-step error at 200 steps per contact).
TEST(Restitution, LimitedDampingNeverPullsAndKeepsTheConfiguredRestitution) {
  for (double e : {0.3, 0.6, 0.9}) {
    const double tsuji = k::tsuji_beta(e), limited = k::limited_tsuji_beta(e);
    EXPECT_GT(analytic::damped_hertz_restitution(std::sqrt(5.0) * -tsuji, 1e-4, true), e + 0.001) << e;
    EXPECT_NEAR(analytic::damped_hertz_restitution(std::sqrt(5.0) * -limited, 1e-4, true), e, 1e-4) << e;
    EXPECT_LT(limited, tsuji) << e;  // more damping while it acts, none at the end
    for (double v : {0.5, 4.0}) {
      const ImpactResult whole = head_on(v, material(e, 0.0), 200.0, false);
      const ImpactResult floored = head_on(v, material(e, 0.0), 200.0, true);
      EXPECT_GT(whole.max_pull_n, 0.0) << "e = " << e << ", v = " << v << ": Tsuji's form pulls at the end";
      EXPECT_EQ(floored.max_pull_n, 0.0) << "e = " << e << ", v = " << v;
      EXPECT_NEAR(floored.restitution / e, 1.0, 0.02) << "e = " << e << ", v = " << v;
      std::printf("e %.1f, v %.1f m/s: whole %.4f, floored %.4f (beta %.4f, floored %.4f), pull %.3g N\n", e, v,
                  whole.restitution, floored.restitution, tsuji, limited, whole.max_pull_n);
    }
  }
}

TEST(Restitution, TsujiFormIsExactForHertz) {
  // The dimensionless damped-Hertz impact x'' = -x^1.5 - sqrt(5)|beta| x^0.25 x'
  // (an oracle separate from the DEM code) rebounds at exactly e with
  // Tsuji's beta(e): the 2 sqrt(5/6) factor makes the form exact, contrary to
  // the caution in physics.md (checked independently with scipy's solve_ivp
  // to 1e-10; docs/physics.md).
  for (double e : {0.1, 0.3, 0.6, 0.9}) {
    const double beta = k::tsuji_beta(e);
    EXPECT_NEAR(analytic::damped_hertz_restitution(std::sqrt(5.0) * -beta), e, 1e-5) << e;
  }
}

TEST(StaticOverlap, SphereRestingOnPlane) {
  SceneSpec s;
  s.mat = material(0.3, 0.0);  // strong damping: settles in a few bounces
  s.gravity = {0, -9.81, 0};
  s.walls = {plane_wall({0, 0, 0}, {0, 1, 0})};
  s.spheres = {{{0, kR + 1e-4, 0}, {}, {}}};
  auto sim = build(s);
  sim->advance(20000);  // 0.9 s: many times the contact period
  const auto& p = sim->particles();
  const double m = p.mass_kg[0];
  const double expect = analytic::static_overlap_m(m * 9.81, kR, analytic::e_eff(1e7, 0.3, 1e7, 0.3));
  const double overlap = kR - p.y_m[0];
  // At rest the Hertz force balances the weight exactly; the residual motion
  // after 0.9 s is below 1e-6 of the overlap, so 0.1 % is generous.
  EXPECT_NEAR(overlap / expect, 1.0, 1e-3);
  EXPECT_LT(std::fabs(p.vy_mps[0]), 1e-6);
}

TEST(Mindlin, StickThenSlipUnderGrowingTangentialLoad) {
  // A sphere pressed on a plane by its weight, its rotation locked (infinite
  // inertia: otherwise it would roll), pushed sideways by a force growing
  // at rate Fdot. It must stick with the Mindlin stiffness S_t and start to
  // slide when the load reaches mu m g.
  const double mu = 0.4;
  SceneSpec s;
  s.mat = material(0.3, mu);
  s.gravity = {0, -9.81, 0};
  s.walls = {plane_wall({0, 0, 0}, {0, 1, 0})};
  s.spheres = {{{0, kR - 1e-5, 0}, {}, {}}};
  auto sim = build(s);
  Particles& p = sim->mutable_particles();
  p.inv_inertia_per_kg_m2[0] = 0.0;
  sim->advance(20000);  // settle
  const double m = p.mass_kg[0], w = m * 9.81;
  const double delta = kR - p.y_m[0];
  const double s_t = k::mindlin_stiffness_n_per_m(delta, kR, analytic::g_eff(1e7, 0.3, 1e7, 0.3));
  const double x0 = p.x_m[0];
  const double dt = sim->step_s();
  const double gamma_t = k::damping_coefficient_ns_per_m(k::tsuji_beta(0.3), s_t, m);
  const double ramp_s = 0.5;  // mu m g reached at 0.25 s: quasi-static against a contact period ~1e-3 s
  const double fdot = 2.0 * mu * w / ramp_s;
  double slip_load = -1.0, max_friction = 0.0;
  for (int it = 1; it * dt < ramp_s; ++it) {
    const double load = fdot * it * dt;
    p.ext_fx_n[0] = load;
    sim->step();
    const double friction = sim->sample().wall_loads[0].force_n[0];  // the sphere's pull on the plane
    const double normal = -sim->sample().wall_loads[0].force_n[1];
    max_friction = std::max(max_friction, friction / (mu * normal));
    if (load < 0.8 * mu * w && it % 500 == 0) {
      // Stick: the spring and its dashpot carry the load,
      // load = S_t x + gamma_t v (S_t is constant: a sideways load leaves
      // the overlap alone). Quasi-static, so inertia adds < 1e-4; 0.5 %
      // covers the half-step lag of the applied load at the first checks.
      const double disp = p.x_m[0] - x0;
      EXPECT_NEAR(disp / ((load - gamma_t * p.vx_mps[0]) / s_t), 1.0, 0.005) << "load " << load;
      EXPECT_NEAR(friction / load, 1.0, 0.005);
    }
    // Slip: the contact no longer carries the whole load.
    if (slip_load < 0 && load > 0.5 * mu * w && friction < 0.99 * load) slip_load = load;
  }
  // The Coulomb cap holds exactly (to round-off) and is reached.
  EXPECT_LT(max_friction, 1.0 + 1e-9);
  EXPECT_GT(max_friction, 0.999);
  // Slip starts where the load crosses mu W: the 1 % detection threshold
  // makes the onset at most ~1 % late.
  ASSERT_GT(slip_load, 0.0);
  EXPECT_NEAR(slip_load / (mu * w), 1.0, 0.015);
}

}  // namespace
}  // namespace pfw::testing
