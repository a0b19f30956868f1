// The Bullet rig on its own (no spheres): the drop on a linear pad spring
// against the LSDOF solution, the energy balance, the motor, the pin, the
// free fall and the accelerometer, determinism. The pad is a spring-damper
// computed here from hub() every step and handed over by set_load, as the DEM
// coupling will hand over its loads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/units.hpp"
#include "rig/rig.hpp"

namespace pfw::rig {
namespace {

constexpr double kG = 9.80665;
constexpr double kDrop_m = 0.1524;  // the brief: 6 in above the pad
const k::Vec3 kGravity{0, -kG, 0};

// F_y = -k (y - y_touch) - c v_y below touch, else 0.
struct Pad {
  double k_n_per_m = 0, c_ns_per_m = 0, y_touch_m = 0;
  double force_y_n(const HubState& h) const {
    const double pen = y_touch_m - h.centre_m.y;
    return pen > 0 ? k_n_per_m * pen - c_ns_per_m * h.velocity_mps.y : 0.0;
  }
  double spring_energy_j(double y_m) const {
    const double pen = y_touch_m - y_m;
    return pen > 0 ? 0.5 * k_n_per_m * pen * pen : 0.0;
  }
};

// A pad of natural frequency fn_hz and damping ratio zeta for the rig's
// lumped mass; touch where the default arm is horizontal.
Pad pad_for(const Rig& rig, double fn_hz, double zeta) {
  const double m = rig.effective_vertical_mass_kg();
  const double wn = 2 * std::numbers::pi * fn_hz;
  Pad p;
  p.k_n_per_m = m * wn * wn;
  p.c_ns_per_m = 2 * zeta * std::sqrt(p.k_n_per_m * m);
  p.y_touch_m = rig.config().hub_start_m.y - kDrop_m;
  return p;
}

struct Sample {
  double t_s, y_m, vy_mps, ay_mps2, arm_rad;
  bool contact;  // the pad acted during the step that follows this state
};

// Releases the rig and drops it on the pad for duration_s; sample i is the
// state at step i (ay: the acceleration over step i -> i + 1, with the force
// computed from state i).
std::vector<Sample> drop(Rig& rig, const Pad& pad, double duration_s) {
  rig.set_held(false);
  std::vector<Sample> out;
  const auto n = static_cast<long>(std::lround(duration_s / rig.config().step_s));
  out.reserve(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) {
    const HubState h = rig.hub();
    const double f = pad.force_y_n(h);
    rig.set_load({0, f, 0}, 0);
    Sample s{rig.time_s(), h.centre_m.y, h.velocity_mps.y, 0, rig.arm_angle_rad(), h.centre_m.y < pad.y_touch_m};
    rig.step();
    s.ay_mps2 = rig.hub().acceleration_mps2.y;
    out.push_back(s);
  }
  return out;
}

// Least squares of ay = a0 (y - y_touch) + a1 vy + a2 over the samples in
// contact from `first` while contact lasts: the LSDOF that best fits the
// simulated motion, omega_n^2 = -a0, 2 zeta omega_n = -a1.
struct Fit { double wn_radps, zeta, offset_mps2, rms_residual_rel; };
Fit fit_lsdof(const std::vector<Sample>& s, std::size_t first, double y_touch) {
  double A[3][3] = {}, b[3] = {};
  std::size_t n = 0;
  for (std::size_t i = first; i < s.size() && s[i].contact; ++i, ++n) {
    const double r[3] = {s[i].y_m - y_touch, s[i].vy_mps, 1.0};
    for (int p = 0; p < 3; ++p) {
      for (int q = 0; q < 3; ++q) A[p][q] += r[p] * r[q];
      b[p] += r[p] * s[i].ay_mps2;
    }
  }
  // Gaussian elimination with partial pivoting (3 x 3).
  int perm[3] = {0, 1, 2};
  for (int c = 0; c < 3; ++c) {
    int piv = c;
    for (int r = c + 1; r < 3; ++r) if (std::fabs(A[perm[r]][c]) > std::fabs(A[perm[piv]][c])) piv = r;
    std::swap(perm[c], perm[piv]);
    for (int r = c + 1; r < 3; ++r) {
      const double f = A[perm[r]][c] / A[perm[c]][c];
      for (int q = c; q < 3; ++q) A[perm[r]][q] -= f * A[perm[c]][q];
      b[perm[r]] -= f * b[perm[c]];
    }
  }
  double x[3];
  for (int c = 2; c >= 0; --c) {
    double acc = b[perm[c]];
    for (int q = c + 1; q < 3; ++q) acc -= A[perm[c]][q] * x[q];
    x[c] = acc / A[perm[c]][c];
  }
  double res2 = 0, a2 = 0;
  for (std::size_t i = first; i < first + n; ++i) {
    const double model = x[0] * (s[i].y_m - y_touch) + x[1] * s[i].vy_mps + x[2];
    res2 += (s[i].ay_mps2 - model) * (s[i].ay_mps2 - model);
    a2 += s[i].ay_mps2 * s[i].ay_mps2;
  }
  const double wn = std::sqrt(-x[0]);
  return {wn, -x[1] / (2 * wn), x[2], std::sqrt(res2 / a2)};
}

std::size_t first_contact(const std::vector<Sample>& s) {
  for (std::size_t i = 0; i < s.size(); ++i) if (s[i].contact) return i;
  return s.size();
}

// x(t) = y - y_eq of the LSDOF m x'' + c x' + k x = 0 from (x0, v0).
double lsdof_x(double wn, double zeta, double x0, double v0, double t) {
  const double sg = zeta * wn, wd = wn * std::sqrt(1 - zeta * zeta);
  return std::exp(-sg * t) * (x0 * std::cos(wd * t) + (v0 + sg * x0) / wd * std::sin(wd * t));
}

struct LsdofResult {
  double phi_max_rad = 0;         // largest arm elevation in contact
  double wd_err = 0, zeta_err = 0;  // equation-error fit vs analytic, relative
  double weight_err = 0;          // the fit's constant vs -W / m_eff (gravity referred to the hub)
  double centripetal = 0;         // bound on the arc's centripetal term v^2 sin(phi) / L, relative to W / m_eff
  double fit_residual = 0;        // rms of the fit's residual / rms acceleration
  double wd_ext_err = 0, zeta_ext_err = 0;  // from the extrema (when the hub stays on the pad)
  double y_dev = 0;               // largest |y - y_analytic| / largest deflection
  bool stayed = false, extrema = false;
};

LsdofResult run_lsdof(double fn_hz, double zeta) {
  Rig rig(RigConfig{}, kGravity);
  const Pad pad = pad_for(rig, fn_hz, zeta);
  const double m = rig.effective_vertical_mass_kg();
  const double wn = std::sqrt(pad.k_n_per_m / m), wd = wn * std::sqrt(1 - zeta * zeta);
  // Static deflection: the pad carries the weight referred to the hub.
  const double y_eq = pad.y_touch_m - rig.effective_vertical_weight_n() / pad.k_n_per_m;
  const std::vector<Sample> s = drop(rig, pad, 0.45);
  LsdofResult r;
  const std::size_t i0 = first_contact(s);
  if (i0 == s.size()) return r;
  std::size_t i_end = i0;
  while (i_end < s.size() && s[i_end].contact) ++i_end;
  r.stayed = i_end == s.size();
  for (std::size_t i = i0; i < i_end; ++i) r.phi_max_rad = std::max(r.phi_max_rad, std::fabs(s[i].arm_rad));

  // The LSDOF fitted to the simulated motion (equation-error least squares).
  const Fit fit = fit_lsdof(s, i0, pad.y_touch_m);
  r.wd_err = fit.wn_radps * std::sqrt(1 - fit.zeta * fit.zeta) / wd - 1;
  r.zeta_err = fit.zeta / zeta - 1;
  r.weight_err = fit.offset_mps2 / (-rig.effective_vertical_weight_n() / m) - 1;
  r.fit_residual = fit.rms_residual_rel;
  r.centripetal = s[i0].vy_mps * s[i0].vy_mps * std::sin(r.phi_max_rad) / rig.arm_length_m() /
                  (rig.effective_vertical_weight_n() / m);

  // The simulated y(t) against the analytic LSDOF solution from the touch state.
  double dev = 0, amp = 0;
  for (std::size_t i = i0; i < i_end; ++i) {
    const double xa = lsdof_x(wn, zeta, s[i0].y_m - y_eq, s[i0].vy_mps, s[i].t_s - s[i0].t_s);
    dev = std::max(dev, std::fabs(s[i].y_m - y_eq - xa));
    amp = std::max(amp, std::fabs(s[i].y_m - y_eq));
  }
  r.y_dev = dev / amp;

  // Extrema of y(t) (velocity zeros, refined by a parabola): spaced pi / wd,
  // the log decrement over one period gives zeta. Needs the hub on the pad.
  std::vector<double> te, xe;
  for (std::size_t i = i0 + 1; r.stayed && i + 1 < s.size() && te.size() < 3; ++i) {
    if ((s[i].vy_mps <= 0) == (s[i + 1].vy_mps <= 0)) continue;
    const double ym = s[i - 1].y_m, y0 = s[i].y_m, yp = s[i + 1].y_m, den = ym - 2 * y0 + yp;
    const double u = 0.5 * (ym - yp) / den;  // vertex, in steps from sample i
    te.push_back(s[i].t_s + u * rig.config().step_s);
    xe.push_back(y0 - 0.25 * (ym - yp) * u - y_eq);
  }
  if (te.size() == 3) {
    r.extrema = true;
    const double delta = std::log(xe[0] / xe[2]);  // one full period
    r.wd_ext_err = 2 * std::numbers::pi / (te[2] - te[0]) / wd - 1;
    r.zeta_ext_err = delta / std::sqrt(4 * std::numbers::pi * std::numbers::pi + delta * delta) / zeta - 1;
  }
  std::printf("[ rig ] fn %.0f Hz zeta %.2f (m_eff %.4f kg, k %.0f N/m, c %.1f N s/m): phi_max %.3f deg, "
              "fit wd %+.2e zeta %+.2e W %+.2e (arc bound %.1e; residual %.1e), y(t) %.2e of %.4f m", fn_hz, zeta,
              m, pad.k_n_per_m, pad.c_ns_per_m, r.phi_max_rad * 180 / std::numbers::pi, r.wd_err, r.zeta_err,
              r.weight_err, r.centripetal, r.fit_residual, r.y_dev, amp);
  if (r.extrema) std::printf(", extrema wd %+.2e zeta %+.2e", r.wd_ext_err, r.zeta_ext_err);
  std::printf("%s\n", r.stayed ? "" : " (first contact only)");
  return r;
}

// Tolerance 1 %. The spring sees k L^2 cos^2(phi): the small-angle
// nonlinearity lowers the frequency by at most sin^2(phi_max) / 2, which must
// stay inside a fifth of it.
constexpr double kLsdofTol = 0.01;
void expect_lsdof(const LsdofResult& r) {
  const double nonlinearity = 0.5 * std::sin(r.phi_max_rad) * std::sin(r.phi_max_rad);
  EXPECT_LT(nonlinearity, 0.2 * kLsdofTol);
  EXPECT_LT(std::fabs(r.wd_err), kLsdofTol);
  EXPECT_LT(std::fabs(r.zeta_err), kLsdofTol);
  // The constant term also takes the hub's centripetal acceleration on its
  // arc, L phi'^2 sin(phi), first order in the swing: bounded by it.
  EXPECT_LT(std::fabs(r.weight_err), r.centripetal);
  EXPECT_LT(r.y_dev, kLsdofTol);
}

// 15 Hz keeps the swing within ~2.6 degrees (the thesis wheel's 3-4 Hz would
// swing the arm ~10 degrees: the rig handles that, but it is no LSDOF then).
// zeta 0.8: the thesis's 0 rpm regime, the hub never leaves the pad; zeta
// 0.05: the 131 rpm regime, the hub bounces off after the first half period,
// which is then the whole record.
TEST(RigLsdof, HeavilyDampedDropMatchesTheLsdofSolution) {
  const LsdofResult r = run_lsdof(15.0, 0.8);
  ASSERT_TRUE(r.stayed);
  ASSERT_TRUE(r.extrema);
  expect_lsdof(r);
  EXPECT_LT(std::fabs(r.wd_ext_err), kLsdofTol);
  EXPECT_LT(std::fabs(r.zeta_ext_err), kLsdofTol);
}

TEST(RigLsdof, LightlyDampedFirstContactMatchesTheLsdofSolution) {
  const LsdofResult r = run_lsdof(15.0, 0.05);
  ASSERT_FALSE(r.stayed);
  expect_lsdof(r);
}

// What is left is the arm's geometry, not the coupling: twice the frequency
// halves the swing and cuts the deviation about fourfold (phi^2).
TEST(RigLsdof, WhatDeviatesIsTheArmGeometry) {
  const LsdofResult a = run_lsdof(15.0, 0.05), b = run_lsdof(30.0, 0.05);
  const double ratio = std::fabs(a.wd_err) / std::fabs(b.wd_err);
  std::printf("[ rig ] wd error 15 Hz / 30 Hz = %.2f, swing ratio^2 = %.2f\n", ratio,
              (a.phi_max_rad / b.phi_max_rad) * (a.phi_max_rad / b.phi_max_rad));
  EXPECT_GT(ratio, 3.0);
  EXPECT_LT(ratio, 5.0);
}

// ---- Energy -----------------------------------------------------------------

// The drop of the energy test: 131 rpm, a pad of 15 Hz and zeta 0.2 (the hub
// bounces a few times, so contact opens and closes), and tread friction on
// the pad: F_x = -mu F_y at the contact point R below the centre, i.e. that
// force at the centre plus a torque -mu R F_y about the axle, which the motor
// works against.
struct EnergyRun {
  double drop_j = 0;          // weight referred to the hub x the drop height
  double residual_j = 0;      // kinetic + potential - motor - load - initial, at the end
  double max_residual_j = 0;  // its largest magnitude on the way
  double defect_j = 0;        // what semi-implicit Euler leaves: sum of Q^2 dt^2 / (2 m_eff) + dL^2 / (2 I_hub)
  double load_work_j = 0, load_expected_j = 0;  // rig's ledger vs the pad's own power integrals
  double motor_work_j = 0, dissipated_j = 0;
  double min_rpm = 1e9, max_rpm = -1e9;
};

EnergyRun energy_run(double step_s, MotorReaction reaction = MotorReaction::arm) {
  constexpr double kMu = 0.3, kTreadRadius_m = 0.3048;
  RigConfig cfg;
  cfg.rpm = 131;
  cfg.step_s = step_s;
  cfg.motor_reaction = reaction;
  Rig rig(cfg, kGravity);
  const Pad pad = pad_for(rig, 15.0, 0.2);
  const double m = rig.effective_vertical_mass_kg(), w = rig.effective_vertical_weight_n(), l = rig.arm_length_m();
  EnergyRun out;
  out.drop_j = w * kDrop_m;
  const RigEnergy e0 = rig.energy();
  const double e0_j = e0.kinetic_j + e0.potential_j;
  double spring_work_j = 0, other_work_j = 0;  // power integrals of the loads, from the state at each step
  const auto steps = [&](double duration_s) {
    const auto n = std::lround(duration_s / step_s);
    for (long i = 0; i < n; ++i) {
      const HubState h = rig.hub();
      const double phi = rig.arm_angle_rad();
      const double fy = pad.force_y_n(h), fx = -kMu * fy, torque = -kMu * kTreadRadius_m * fy;
      rig.set_load({fx, fy, 0}, torque);
      const double damper_n = h.centre_m.y < pad.y_touch_m ? -pad.c_ns_per_m * h.velocity_mps.y : 0.0;
      out.dissipated_j -= damper_n * h.velocity_mps.y * step_s;
      other_work_j += (fx * h.velocity_mps.x + torque * h.angular_velocity_radps) * step_s;
      const double u0 = pad.spring_energy_j(h.centre_m.y);
      rig.step();
      spring_work_j -= pad.spring_energy_j(rig.hub().centre_m.y) - u0;
      // The semi-implicit Euler step changes kinetic energy by Q (v_n + v_n+1) dt / 2
      // while the ledger counts Q v_n+1 dt: a defect -Q^2 dt^2 / (2 m) per step.
      // Q: the generalised force of the swing referred to the hub (pad, friction
      // and gravity moments, and the motor's reaction on the arm, over L, where
      // the arm takes it); the spin's own defect from its change of rate dw.
      // Nothing when pinned.
      if (!rig.held()) {
        const double reaction_n = reaction == MotorReaction::arm ? rig.motor_torque_nm() / l : 0.0;
        const double q_n = (fy - w) * std::cos(phi) - fx * std::sin(phi) - reaction_n;
        out.defect_j += q_n * q_n * step_s * step_s / (2 * m);
      }
      const double dw = rig.hub().angular_velocity_radps - h.angular_velocity_radps;
      out.defect_j += 0.5 * rig.config().hub_inertia_kgm2 * dw * dw;
      const RigEnergy e = rig.energy();
      out.residual_j = e.kinetic_j + e.potential_j - e.motor_work_j - e.load_work_j - e.pin_work_j - e0_j;
      out.max_residual_j = std::max(out.max_residual_j, std::fabs(out.residual_j));
      const double rpm = units::radps_to_rpm(rig.hub().angular_velocity_radps);
      out.min_rpm = std::min(out.min_rpm, rpm);
      out.max_rpm = std::max(out.max_rpm, rpm);
    }
  };
  steps(0.05);  // held on the pin while the motor spins the hub
  rig.set_held(false);
  steps(0.6);
  const RigEnergy e = rig.energy();
  out.load_work_j = e.load_work_j;
  out.load_expected_j = spring_work_j - out.dissipated_j + other_work_j;
  out.motor_work_j = e.motor_work_j;
  return out;
}

TEST(RigEnergy, BalanceHoldsThroughADropWithMotorAndLoads) {
  const EnergyRun a = energy_run(5e-6), b = energy_run(2.5e-6);
  for (const EnergyRun* r : {&a, &b})
    std::printf("[ rig ] energy: drop %.4f J, motor work %.4f J, dissipated %.4f J, load work %.6f J "
                "(pad's own %.6f J), residual %.3e J (max %.3e J), Euler defect %.3e J, rpm %.4f..%.4f\n",
                r->drop_j, r->motor_work_j, r->dissipated_j, r->load_work_j, r->load_expected_j, r->residual_j,
                r->max_residual_j, r->defect_j, r->min_rpm, r->max_rpm);
  std::printf("[ rig ] 5 us / 2.5 us: residual %.3f, load-work mismatch %.3f\n", a.residual_j / b.residual_j,
              (a.load_work_j - a.load_expected_j) / (b.load_work_j - b.load_expected_j));
  // The balance: within 1e-3 of the drop's energy at the DEM's step (the
  // budget of a coupling error that must stay far below the pad's 22 J of
  // dissipation) ...
  EXPECT_LT(a.max_residual_j, 1e-3 * a.drop_j);
  // ... and it is the integrator's known defect, nothing else: equal to it
  // within 2 % (the rest: the arc's O(dphi^2) terms in the free fall), and
  // first order, halving with the step (+-10 %).
  EXPECT_NEAR(-a.residual_j / a.defect_j, 1.0, 0.02);
  EXPECT_NEAR(a.residual_j / b.residual_j, 2.0, 0.2);
  // load_work = -(dashpot's dissipation) - (spring energy change) + friction's
  // work, the pad's own power integrals: they differ by F (v_n+1 - v_n) dt per
  // step (the load held over the step), first order, within 1e-3 of the
  // energy the loads exchange.
  const double exchanged_j = a.dissipated_j + a.motor_work_j;
  EXPECT_LT(std::fabs(a.load_work_j - a.load_expected_j), 1e-3 * exchanged_j);
  EXPECT_NEAR((a.load_work_j - a.load_expected_j) / (b.load_work_j - b.load_expected_j), 2.0, 0.2);
}

// ---- Motor, pin, free fall ----------------------------------------------------

TEST(RigMotor, HoldsTheSetRpmAgainstATorqueLoadWhileHeld) {
  RigConfig cfg;
  cfg.rpm = 131;
  Rig rig(cfg, kGravity);
  const HubState start = rig.hub();
  const double arm0 = rig.arm_angle_rad(), w_set = units::rpm_to_radps(131);
  EXPECT_EQ(start.angular_velocity_radps, w_set);
  constexpr double kLoad_nm = -100;  // a rolling torque well inside the 500 N m limit
  rig.set_load({0, 0, 0}, kLoad_nm);
  double worst = 0;
  for (int i = 0; i < 40000; ++i) {  // 0.2 s
    rig.step();
    const HubState h = rig.hub();
    worst = std::max(worst, std::fabs(h.angular_velocity_radps - w_set));
    // The pin: the arm and the hub centre do not move at all.
    ASSERT_EQ(rig.arm_angle_rad(), arm0);
    ASSERT_EQ(h.centre_m.x, start.centre_m.x);
    ASSERT_EQ(h.centre_m.y, start.centre_m.y);
    ASSERT_EQ(h.velocity_mps.y, 0.0);
    ASSERT_EQ(rig.accelerometer_vertical_mps2(), 0.0);
  }
  // The dead-beat servo acts on the measured rate: the load's impulse over one
  // step, |T| dt / I_hub, is the whole error (plus rounding).
  const double bound = std::fabs(kLoad_nm) * cfg.step_s / cfg.hub_inertia_kgm2;
  std::printf("[ rig ] motor at 131 rpm, -100 N m: worst rate error %.3e rad/s (bound %.3e), torque %.4f N m, "
              "hub angle %.6f rad after %.3f s\n", worst, bound, rig.motor_torque_nm(), rig.hub().angle_rad,
              rig.time_s());
  EXPECT_LE(worst, bound * (1 + 1e-9));
  EXPECT_NEAR(rig.motor_torque_nm(), -kLoad_nm, 1e-9);
  // The angle is continuous (not wrapped): ~w t. The rate lags by the bound
  // at every step, so the angle lags by bound x t exactly, plus the rounding
  // of the angle's running sum (at most one ulp of the angle per step).
  const double angle_rounding = 40000 * std::numeric_limits<double>::epsilon() * rig.hub().angle_rad;
  EXPECT_NEAR(rig.hub().angle_rad, w_set * rig.time_s(), bound * rig.time_s() + angle_rounding);
}

TEST(RigMotor, TorqueLimitLetsTheHubSlowDown) {
  RigConfig cfg;
  cfg.rpm = 131;
  Rig rig(cfg, kGravity);
  const double w_set = units::rpm_to_radps(131);
  constexpr double kLoad_nm = -600;  // beyond the 500 N m limit: 100 N m net
  rig.set_load({0, 0, 0}, kLoad_nm);
  for (int i = 0; i < 20000; ++i) rig.step();
  // The first step the servo sees no error yet (the load alone acts); from
  // then on it is saturated: w = w_set - (600 dt + 100 (t - dt)) / I_hub.
  const double dt = cfg.step_s;
  const double expected =
      w_set + (kLoad_nm * dt + (kLoad_nm + cfg.motor_max_torque_nm) * (rig.time_s() - dt)) / cfg.hub_inertia_kgm2;
  EXPECT_EQ(rig.motor_torque_nm(), cfg.motor_max_torque_nm);
  EXPECT_NEAR(rig.hub().angular_velocity_radps, expected, 1e-9 * w_set);
}

// Holding again after a release catches the arm where it is: it stops dead,
// the hub keeps spinning, and the swing energy it had is booked as pin work,
// so the balance still closes (to the integrator's defect of the fall, ~1e-5
// of the drop energy here).
TEST(RigPin, CatchingTheArmStopsItAndBooksItsEnergy) {
  RigConfig cfg;
  cfg.rpm = 44;
  Rig rig(cfg, kGravity);
  const RigEnergy e0 = rig.energy();
  rig.set_held(false);
  for (int i = 0; i < 20000; ++i) rig.step();  // 0.1 s of free fall
  const HubState falling = rig.hub();
  const double swing_j = 0.5 * rig.effective_vertical_mass_kg() * k::norm2(falling.velocity_mps);
  rig.set_held(true);
  const double arm = rig.arm_angle_rad();
  for (int i = 0; i < 2000; ++i) rig.step();
  const HubState h = rig.hub();
  const RigEnergy e = rig.energy();
  EXPECT_EQ(rig.arm_angle_rad(), arm);
  EXPECT_EQ(h.velocity_mps.y, 0.0);
  EXPECT_EQ(h.centre_m.y, falling.centre_m.y);
  EXPECT_NEAR(h.angular_velocity_radps, units::rpm_to_radps(44), 1e-12);
  // The swing's kinetic energy is I_p w^2 / 2 = m_eff |v_hub|^2 / 2 exactly.
  EXPECT_NEAR(e.pin_work_j, -swing_j, 1e-12 * swing_j);
  const double residual = e.kinetic_j + e.potential_j - e.motor_work_j - e.load_work_j - e.pin_work_j -
                          (e0.kinetic_j + e0.potential_j);
  EXPECT_LT(std::fabs(residual), 1e-4 * rig.effective_vertical_weight_n() * kDrop_m);
}

// Reference free fall: I_p phi'' = -W L cos(phi) (W: weight referred to the
// hub), by RK4 at a fine step; the hub's vertical acceleration
// L (phi'' cos phi - phi'^2 sin phi).
struct Pendulum { double phi, dphi; };
double pendulum_ddphi(const Rig& rig, double phi) {
  return -rig.effective_vertical_weight_n() * std::cos(phi) / (rig.effective_vertical_mass_kg() * rig.arm_length_m());
}
Pendulum pendulum_at(const Rig& rig, double phi0, double t_s) {
  Pendulum p{phi0, 0};
  const int n = 20000;
  const double h = t_s / n;
  for (int i = 0; i < n; ++i) {
    const double k1p = p.dphi, k1v = pendulum_ddphi(rig, p.phi);
    const double k2p = p.dphi + 0.5 * h * k1v, k2v = pendulum_ddphi(rig, p.phi + 0.5 * h * k1p);
    const double k3p = p.dphi + 0.5 * h * k2v, k3v = pendulum_ddphi(rig, p.phi + 0.5 * h * k2p);
    const double k4p = p.dphi + h * k3v, k4v = pendulum_ddphi(rig, p.phi + h * k3p);
    p.phi += h / 6 * (k1p + 2 * k2p + 2 * k3p + k4p);
    p.dphi += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  return p;
}

TEST(RigFreeFall, ReleaseGivesTheExpectedAccelerometerReading) {
  RigConfig cfg;
  cfg.rpm = 131;  // the spin must not matter: the bearing passes through the hub's centre
  Rig rig(cfg, kGravity);
  for (int i = 0; i < 1000; ++i) rig.step();  // held: reads 0
  EXPECT_EQ(rig.accelerometer_vertical_mps2(), 0.0);
  const double phi0 = rig.arm_angle_rad(), l = rig.arm_length_m(), f = cfg.accelerometer_fraction;
  const double a_free = rig.effective_vertical_weight_n() / rig.effective_vertical_mass_kg();
  rig.set_held(false);
  const double t_release = rig.time_s();
  double worst_ratio = 0, worst_ref = 0, worst_spin = 0;
  double first_reading = 0, last_reading = 0;
  const double w_set = units::rpm_to_radps(131);
  for (int i = 0; i < 30000; ++i) {  // 0.15 s: the hub is still above the pad (touch at ~0.18 s)
    rig.step();
    const HubState h = rig.hub();
    const double acc = rig.accelerometer_vertical_mps2();
    if (i == 0) first_reading = acc;
    last_reading = acc;
    // Centre / accelerometer = 1 / accelerometer_fraction at every step (one
    // rigid arm through the pivot), and the record reading is the centre's.
    worst_ratio = std::max(worst_ratio, std::fabs(h.acceleration_mps2.y * f / acc - 1));
    EXPECT_NEAR(rig.accelerometer_record_mps2(), h.acceleration_mps2.y, 1e-9 * a_free);
    worst_spin = std::max(worst_spin, std::fabs(h.angular_velocity_radps - w_set));
    if (i % 3000 == 2999) {
      const Pendulum p = pendulum_at(rig, phi0, rig.time_s() - t_release);
      const double ref = f * l * (pendulum_ddphi(rig, p.phi) * std::cos(p.phi) - p.dphi * p.dphi * std::sin(p.phi));
      worst_ref = std::max(worst_ref, std::fabs(acc / ref - 1));
      // Semi-implicit Euler is half a step ahead in time: phi'' t dt / 2, here
      // allowed twice that.
      const double t = rig.time_s() - t_release;
      EXPECT_NEAR(rig.arm_angle_rad(), p.phi, std::fabs(pendulum_ddphi(rig, p.phi)) * t * cfg.step_s);
    }
  }
  // At release: -a_free cos^2(phi0) at the hub, times the fraction at the
  // accelerometer; over the first step it is that plus O(dt) (1e-6 here).
  const double expected0 = -f * a_free * std::cos(phi0) * std::cos(phi0);
  std::printf("[ rig ] free fall: accelerometer %.4f m/s^2 at release (expected %.4f; record %.4f = %.4f g), "
              "%.4f after 0.15 s; ratio err %.1e, vs RK4 %.1e, spin err %.1e rad/s\n",
              first_reading, expected0, first_reading / f, first_reading / f / kG, last_reading, worst_ratio,
              worst_ref, worst_spin);
  EXPECT_NEAR(first_reading / expected0, 1.0, 1e-5);
  // Tolerances: the ratio is kinematics (rounding: 1e-9); against the RK4
  // reference the rig carries semi-implicit Euler's first-order error,
  // ~ omega dt over the fall (1e-4 allowed).
  EXPECT_LT(worst_ratio, 1e-9);
  EXPECT_LT(worst_ref, 1e-4);
  EXPECT_LT(worst_spin, 1e-9 * w_set);
}

// ---- Determinism, config --------------------------------------------------------

std::vector<double> trace(int steps) {
  RigConfig cfg;
  cfg.rpm = 87;
  Rig rig(cfg, kGravity);
  const Pad pad = pad_for(rig, 15.0, 0.2);
  std::vector<double> out;
  for (int i = 0; i < steps; ++i) {
    if (i == 2000) rig.set_held(false);
    const HubState h = rig.hub();
    const double fy = pad.force_y_n(h);
    rig.set_load({-0.3 * fy, fy, 0}, -0.1 * fy);
    rig.step();
    const HubState g = rig.hub();
    const RigEnergy e = rig.energy();
    for (double v : {g.centre_m.x, g.centre_m.y, g.velocity_mps.x, g.velocity_mps.y, g.acceleration_mps2.y,
                     g.angle_rad, g.angular_velocity_radps, rig.arm_angle_rad(), rig.accelerometer_vertical_mps2(),
                     rig.motor_torque_nm(), e.kinetic_j, e.potential_j, e.motor_work_j, e.load_work_j})
      out.push_back(v);
  }
  return out;
}

TEST(RigDeterminism, TwoIdenticalRunsAreBitwiseIdentical) {
  const std::vector<double> a = trace(60000), b = trace(60000);  // 0.3 s: release, fall, impact, bounce
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
}

TEST(RigConfigCheck, DefaultsAndRefusals) {
  const RigConfig d;
  const Rig rig(d, kGravity);
  EXPECT_EQ(bullet_scalar_bytes(), 8);  // Debian's float64 build
  EXPECT_NEAR(rig.arm_length_m(), 0.40, 1e-15);
  EXPECT_NEAR(rig.arm_angle_rad(), std::asin(kDrop_m / 0.40), 1e-15);  // horizontal after the 6 in drop
  const k::Vec3 p = trailing_pivot_m(d.hub_start_m, 0.40, kDrop_m);
  EXPECT_EQ(p.x, d.pivot_m.x);
  EXPECT_EQ(p.y, d.pivot_m.y);
  EXPECT_NEAR(rig.effective_vertical_mass_kg(), 12.5 + (0.04 + 3.0 * 0.04) / 0.16, 1e-12);
  const auto refuses = [](auto edit, const char* field) {
    RigConfig c;
    edit(c);
    try {
      Rig r(c, kGravity);
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  refuses([](RigConfig& c) { c.hub_start_m = c.pivot_m; }, "hub_start_m");
  refuses([](RigConfig& c) { c.hub_start_m.z = 0.1; }, "hub_start_m");
  refuses([](RigConfig& c) { c.step_s = 0; }, "step_s");
  refuses([](RigConfig& c) { c.hub_mass_kg = -1; }, "hub_mass_kg");
  refuses([](RigConfig& c) { c.arm_inertia_kgm2 = std::nan(""); }, "arm_inertia_kgm2");
  refuses([](RigConfig& c) { c.motor_max_torque_nm = -1; }, "motor_max_torque_nm");
  refuses([](RigConfig& c) { c.accelerometer_fraction = 0; }, "accelerometer_fraction");
  refuses([](RigConfig& c) { c.chassis_stiffness_n_per_m = -1; }, "chassis_stiffness_n_per_m");
  refuses([](RigConfig& c) { c.chassis_stiffness_n_per_m = std::nan(""); }, "chassis_stiffness_n_per_m");
  refuses([](RigConfig& c) { c.chassis_stiffness_n_per_m = 3.6e4; }, "chassis_mass_kg");  // no mass on the spring
  refuses([](RigConfig& c) { c.chassis_mass_kg = -60; }, "chassis_mass_kg");
  refuses([](RigConfig& c) { c.chassis_damping_ns_per_m = -1; }, "chassis_damping_ns_per_m");
}

// ---- Chassis compliance ---------------------------------------------------------

// FNV-1a of raw bytes: a stored fingerprint of a run.
std::uint64_t fnv1a(const void* data, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

// The held-rig state after a release, a fall and loads, archived.
std::string archived_state(RigConfig cfg) {
  cfg.rpm = 87;
  Rig rig(cfg, kGravity);
  for (int i = 0; i < 3000; ++i) {
    if (i == 1000) rig.set_held(false);
    rig.set_load({1, -2, 0}, 3);
    rig.step();
  }
  state::Writer w;
  rig.save_state(w);
  return w.bytes();
}

// The defaults are the rig of before, bit for bit: the fingerprints of
// trace() (60000 steps: hold, release, fall, impact, bounces, with pad,
// friction and motor) and of an archived state were recorded from the build
// before the chassis existed (x86-64, gcc, -ffp-contract=off: the rig's
// arithmetic is IEEE and fixed; another compiler or CPU may round
// differently, and then these two constants are that platform's to record).
// Equal archives also mean no extra Bullet link and no extra field, so the
// rigid rigs' old checkpoints load. A chassis mass and damping without a
// stiffness are ignored.
TEST(RigChassis, RigidByDefaultIsTheRigOfBefore) {
  constexpr std::uint64_t kTraceBefore = 0x8f81765fb484791full, kStateBefore = 0x0f1423b63c0681d4ull;
  const std::vector<double> t = trace(60000);
  EXPECT_EQ(fnv1a(t.data(), t.size() * sizeof(double)), kTraceBefore);
  const std::string st = archived_state(RigConfig{});
  EXPECT_EQ(st.size(), 629u);
  EXPECT_EQ(fnv1a(st.data(), st.size()), kStateBefore);
  RigConfig ignored;
  ignored.chassis_mass_kg = 60;
  ignored.chassis_damping_ns_per_m = 500;
  EXPECT_EQ(archived_state(ignored), st);
  Rig rig(ignored, kGravity);
  rig.set_held(false);
  for (int i = 0; i < 1000; ++i) rig.step();
  EXPECT_EQ(rig.chassis_displacement_m(), 0.0);
  EXPECT_EQ(rig.chassis_max_abs_displacement_m(), 0.0);
  EXPECT_EQ(rig.energy().chassis_spring_j, 0.0);
  EXPECT_EQ(rig.energy().chassis_damper_work_j, 0.0);
}

// ASSUMED: a 60 kg chassis corner (docs/rig.md), its spring set for a
// 3.5 Hz mode of the held rig, sqrt(k / (m_chassis + m_arm + m_hub)) / 2 pi.
RigConfig chassis_config(double damping_ratio_held) {
  RigConfig c;
  c.chassis_mass_kg = 60;
  const double m_total = c.chassis_mass_kg + c.arm_mass_kg + c.hub_mass_kg;
  const double w = 2 * std::numbers::pi * 3.5;
  c.chassis_stiffness_n_per_m = m_total * w * w;
  c.chassis_damping_ns_per_m = 2 * damping_ratio_held * std::sqrt(c.chassis_stiffness_n_per_m * m_total);
  return c;
}

// Zero crossings of a sampled signal, linearly interpolated, s.
std::vector<double> zero_crossings(const std::vector<double>& x, double dt) {
  std::vector<double> t;
  for (std::size_t i = 0; i + 1 < x.size(); ++i)
    if ((x[i] < 0) != (x[i + 1] < 0)) t.push_back((double(i) + x[i] / (x[i] - x[i + 1])) * dt);
  return t;
}
// Frequency from the crossings over whole periods, at most `periods` of them, Hz.
double crossing_frequency_hz(const std::vector<double>& tc, std::size_t periods) {
  const std::size_t n = std::min(periods, (tc.size() - 1) / 2);
  return double(n) / (tc[2 * n] - tc[0]);
}

// The two vertical modes of the released rig with its hub on a ground spring
// K_g (set_load, from hub() every step): the chassis q and the hub's height
// over the pivot u (= L sin(phi), the arm horizontal at equilibrium). Small
// motions about it:
//   M = [[m_c + m_arm + m_hub, S], [S, m_eff]],  K = [[k + K_g, K_g], [K_g, K_g]]
// with S = m_hub + f m_arm (effective_vertical_weight_n() / g) and m_eff =
// effective_vertical_mass_kg(); det(K - w^2 M) = 0 gives the two. The ground
// spring's rest is placed so that the equilibrium has the arm horizontal
// (q_eq = g S / k, u_eq = 0) and the rig starts, pinned, at q = u = 0: both
// modes ring, and each modal coordinate phi_i^T M (x - x_eq) is a single
// cosine whose zero crossings time its frequency.
struct ModeResult { double f_hz[2], f_analytic_hz[2], phi_max_rad, identity_err; };
ModeResult chassis_modes(double ground_hz, double step_s) {
  RigConfig cfg = chassis_config(0);
  cfg.step_s = step_s;
  cfg.pivot_m = cfg.hub_start_m + k::Vec3{-0.40, 0, 0};  // the arm horizontal at the start
  Rig rig(cfg, kGravity);
  const double mt = cfg.chassis_mass_kg + cfg.arm_mass_kg + cfg.hub_mass_kg;
  const double s = rig.effective_vertical_weight_n() / kG, me = rig.effective_vertical_mass_kg();
  const double k = cfg.chassis_stiffness_n_per_m, kg = me * std::pow(2 * std::numbers::pi * ground_hz, 2);
  const double a = mt * me - s * s, b = mt * kg + me * (k + kg) - 2 * s * kg, c = k * kg;
  const double disc = std::sqrt(b * b - 4 * a * c), lambda[2] = {(b - disc) / (2 * a), (b + disc) / (2 * a)};
  const double q_eq = kG * s / k, y0 = cfg.hub_start_m.y, y_rest = y0 + q_eq + kG * s / kg;
  double phi[2][2];
  for (int i = 0; i < 2; ++i) {  // (K - lambda M) phi = 0, its first row
    phi[i][0] = kg - lambda[i] * s;
    phi[i][1] = -(k + kg - lambda[i] * mt);
  }

  // Pinned, the chassis stays at its start under any load.
  rig.set_load({0, -500, 0}, 0);
  for (int i = 0; i < 100; ++i) rig.step();
  EXPECT_EQ(rig.chassis_displacement_m(), 0.0);
  EXPECT_EQ(rig.hub().centre_m.y, y0);

  rig.set_held(false);
  const double f = cfg.accelerometer_fraction;
  const auto n = std::lround(2.7 / step_s);  // 10 periods of the slow mode (3.9 Hz) and some
  std::vector<double> eta[2];
  ModeResult r{};
  double q_prev = 0, dq_prev = 0, a_scale = 0;
  for (long i = 0; i < n; ++i) {
    const HubState h = rig.hub();
    rig.set_load({0, kg * (y_rest - h.centre_m.y), 0}, 0);
    rig.step();
    const double q = rig.chassis_displacement_m(), u = rig.hub().centre_m.y - y0 - q;
    const double x[2] = {q - q_eq, u};
    for (int m = 0; m < 2; ++m)
      eta[m].push_back(phi[m][0] * (mt * x[0] + s * x[1]) + phi[m][1] * (s * x[0] + me * x[1]));
    r.phi_max_rad = std::max(r.phi_max_rad, std::fabs(rig.arm_angle_rad()));
    // The accelerometer is a point of the arm between the moving pivot and
    // the hub: its reading is (1 - f) a_pivot + f a_hub, a_pivot the chassis's
    // (its rate is its last step's displacement / dt in semi-implicit Euler).
    const double dq = q - q_prev, a_pivot = (dq - dq_prev) / (step_s * step_s);
    if (i > 0) {
      const double expected = (1 - f) * a_pivot + f * rig.hub().acceleration_mps2.y;
      r.identity_err = std::max(r.identity_err, std::fabs(rig.accelerometer_vertical_mps2() - expected));
      a_scale = std::max(a_scale, std::fabs(expected));
    }
    q_prev = q, dq_prev = dq;
  }
  r.identity_err /= a_scale;
  for (int m = 0; m < 2; ++m) {
    r.f_hz[m] = crossing_frequency_hz(zero_crossings(eta[m], step_s), 10);
    r.f_analytic_hz[m] = std::sqrt(lambda[m]) / (2 * std::numbers::pi);
  }
  std::printf("[ rig ] chassis modes, hub on a %.0f Hz ground spring (k %.0f N/m, K_g %.0f N/m, dt %.0e s): "
              "%.6f Hz vs %.6f Hz (%+.2e), %.6f Hz vs %.6f Hz (%+.2e); held-rig mode %.4f Hz; arm swing %.2e rad; "
              "accelerometer identity %.1e\n",
              ground_hz, k, kg, step_s, r.f_hz[0], r.f_analytic_hz[0], r.f_hz[0] / r.f_analytic_hz[0] - 1, r.f_hz[1],
              r.f_analytic_hz[1], r.f_hz[1] / r.f_analytic_hz[1] - 1, std::sqrt(k / mt) / (2 * std::numbers::pi),
              r.phi_max_rad, r.identity_err);
  return r;
}

// Two ground springs: a stiff one (the pad of the LSDOF tests, 15 Hz on
// m_eff), where the chassis mode is that of the hub held still,
// k / (M - 2 S + m_eff), and a soft one (4 Hz), near the chassis's own
// frequency, where the two modes repel each other and the off-diagonal S is
// what sets them. (Measured: a 0.80 m arm, half the swing, cuts both
// deviations 4.0-fold.) Tolerance: semi-implicit Euler's frequency error is
// (w dt)^2 / 24 (2e-7 at 16 Hz and 20 us) and the crossings' timing over 10
// periods ~1e-6, together within 1e-5; the rest is the geometry the linear
// model drops, the arm's swing phi (the moment arms' cos phi, the hub's arc),
// which shifts the frequencies by at most sin^2(phi_max) / 2, as in the LSDOF
// tests. The chassis rises by q_eq = 3.8 mm once the ground spring takes
// the hub's share, which swings the arm 1.9e-2 rad with the stiff spring:
// the bound is then 1.9e-4, still 40 times below what a kilogram missing
// from the ~61 kg of the chassis mode would shift (8e-3).
TEST(RigChassis, ModesMatchTheTwoMassModel) {
  for (const double ground_hz : {15.0, 4.0}) {
    const ModeResult r = chassis_modes(ground_hz, 2e-5);
    const double geometry = 0.5 * std::sin(r.phi_max_rad) * std::sin(r.phi_max_rad);
    EXPECT_LT(geometry, 2.5e-4);
    for (int m = 0; m < 2; ++m)
      EXPECT_NEAR(r.f_hz[m] / r.f_analytic_hz[m], 1.0, 1e-5 + geometry) << ground_hz << " Hz, mode " << m;
    // Kinematics: the accelerometer carries the chassis's motion, to rounding
    // (the finite differences of q: ~1e-17 m over dt^2 = 1e-10 s^2).
    EXPECT_LT(r.identity_err, 1e-6);
  }
}

// The drop of the energy test on the compliant chassis, damped (zeta 0.2 of
// the held-rig mode): 131 rpm, the 15 Hz zeta 0.2 pad the hub bounces on,
// tread friction; 0.05 s held, 0.6 s after the release. The balance with the
// chassis: kinetic + potential (chassis spring included) - motor - load - pin
// - damper work, constant but for the integration error.
struct ChassisEnergyRun {
  double residual_j = 0, max_residual_j = 0;  // the balance's drift from the start: at the end, largest
  double exchanged_j = 0;                     // |motor| + |load| + |damper| works: the energy handled
  double damper_j = 0, spring_j = 0, max_chassis_m = 0;
};
ChassisEnergyRun chassis_energy_run(double step_s, MotorReaction reaction = MotorReaction::arm) {
  constexpr double kMu = 0.3, kTreadRadius_m = 0.3048;
  RigConfig cfg = chassis_config(0.2);
  cfg.rpm = 131;
  cfg.step_s = step_s;
  cfg.motor_reaction = reaction;
  Rig rig(cfg, kGravity);
  const Pad pad = pad_for(rig, 15.0, 0.2);
  const RigEnergy e0 = rig.energy();
  const double e0_j = e0.kinetic_j + e0.potential_j;
  ChassisEnergyRun out;
  const auto steps = [&](double duration_s) {
    const auto n = std::lround(duration_s / step_s);
    for (long i = 0; i < n; ++i) {
      const double fy = pad.force_y_n(rig.hub());
      rig.set_load({-kMu * fy, fy, 0}, -kMu * kTreadRadius_m * fy);
      rig.step();
      const RigEnergy e = rig.energy();
      out.residual_j = e.kinetic_j + e.potential_j - e.motor_work_j - e.load_work_j - e.pin_work_j -
                       e.chassis_damper_work_j - e0_j;
      out.max_residual_j = std::max(out.max_residual_j, std::fabs(out.residual_j));
    }
  };
  steps(0.05);
  rig.set_held(false);
  steps(0.6);
  const RigEnergy e = rig.energy();
  out.exchanged_j = std::fabs(e.motor_work_j) + std::fabs(e.load_work_j) + std::fabs(e.chassis_damper_work_j);
  out.damper_j = e.chassis_damper_work_j;
  out.spring_j = e.chassis_spring_j;
  out.max_chassis_m = rig.chassis_max_abs_displacement_m();
  return out;
}

// Tolerances as in the rigid rig's energy test: the drift within 1e-3 of
// the energy handled, and first order (halving with the step, +-10 %).
TEST(RigChassis, EnergyBalanceClosesWithTheChassis) {
  const ChassisEnergyRun a = chassis_energy_run(5e-6), b = chassis_energy_run(2.5e-6);
  for (const ChassisEnergyRun* r : {&a, &b})
    std::printf("[ rig ] chassis energy: residual %.3e J (max %.3e J) of %.3f J handled; damper work %.4f J, "
                "spring %.4f J, chassis peak %.3f mm\n", r->residual_j, r->max_residual_j, r->exchanged_j,
                r->damper_j, r->spring_j, 1e3 * r->max_chassis_m);
  std::printf("[ rig ] chassis energy 5 us / 2.5 us: residual %.3f, max %.3f\n", a.residual_j / b.residual_j,
              a.max_residual_j / b.max_residual_j);
  // The chassis took part: it moved by millimetres and its damper took joules.
  EXPECT_GT(a.max_chassis_m, 1e-3);
  EXPECT_LT(a.damper_j, -0.5);
  EXPECT_LT(a.max_residual_j, 1e-3 * a.exchanged_j);
  EXPECT_NEAR(a.residual_j / b.residual_j, 2.0, 0.2);
  EXPECT_NEAR(a.max_residual_j / b.max_residual_j, 2.0, 0.2);
}

// A checkpoint of the compliant rig (mid-contact, the chassis moving) loads
// into a rig of the same config and steps on bit for bit; a rigid rig's
// archive does not fit a compliant one (the config is part of a
// checkpoint's identity), nor the other way round.
std::vector<double> chassis_trace(Rig& rig, const Pad& pad, int steps) {
  std::vector<double> out;
  for (int i = 0; i < steps; ++i) {
    const double fy = pad.force_y_n(rig.hub());
    rig.set_load({-0.3 * fy, fy, 0}, -0.1 * fy);
    rig.step();
    const HubState g = rig.hub();
    const RigEnergy e = rig.energy();
    for (double v : {g.centre_m.x, g.centre_m.y, g.velocity_mps.y, g.acceleration_mps2.y, g.angle_rad,
                     g.angular_velocity_radps, rig.arm_angle_rad(), rig.accelerometer_vertical_mps2(),
                     rig.chassis_displacement_m(), rig.chassis_max_abs_displacement_m(), rig.motor_torque_nm(),
                     e.kinetic_j, e.potential_j, e.load_work_j, e.chassis_spring_j, e.chassis_damper_work_j})
      out.push_back(v);
  }
  return out;
}

TEST(RigChassis, CheckpointStepsOnBitForBit) {
  RigConfig cfg = chassis_config(0.1);
  cfg.rpm = 87;
  Rig a(cfg, kGravity);
  const Pad pad = pad_for(a, 15.0, 0.2);
  a.set_held(false);
  chassis_trace(a, pad, 40000);  // 0.2 s: the fall and the first contact (touch at ~0.18 s)
  ASSERT_NE(a.chassis_displacement_m(), 0.0);
  state::Writer w;
  a.save_state(w);
  Rig b(cfg, kGravity);
  state::Reader r(w.bytes(), "test");
  b.load_state(r);
  EXPECT_TRUE(r.at_end());
  const std::vector<double> ta = chassis_trace(a, pad, 20000), tb = chassis_trace(b, pad, 20000);
  ASSERT_EQ(ta.size(), tb.size());
  EXPECT_EQ(std::memcmp(ta.data(), tb.data(), ta.size() * sizeof(double)), 0);

  Rig rigid(RigConfig{}, kGravity);
  state::Writer wr;
  rigid.save_state(wr);
  state::Reader r_rigid(wr.bytes(), "rigid");
  EXPECT_THROW(b.load_state(r_rigid), state::MismatchError);  // no chassis fields in it
  state::Reader r_compliant(w.bytes(), "compliant");
  rigid.load_state(r_compliant);
  EXPECT_FALSE(r_compliant.at_end());  // the chassis fields left over: a nested archive's next field fails
}

// ---- Where the motor's reaction goes ---------------------------------------------

// The arm free, gravity off, no load but a one-step kick: a load torque on the
// hub over the first step that slows it by kKick_radps below the set speed
// (the motor applies 0 over that step: it acts on the rate at the step's
// start, which is the set one). From then on the servo is saturated at
// +motor_max_torque_nm for kKick_radps I_hub / T (2400 steps at 5 us); the
// run takes kSaturated of them. The rig's mass matrix in (arm angle, hub
// angle relative to the arm) is constant (the hub's centre of mass is on its
// bearing), [[I_p + I_hub, I_hub], [I_hub, I_hub]], so the joint torques give
// constant accelerations:
//   arm:    (0 on the arm's hinge, T on the hub's)  I_p phi'' = -T, I_hub w_hub' = T
//   ground: (T on the arm's hinge, T on the hub's)  I_p phi'' = 0,  I_hub w_hub' = T
// (w_hub the hub's lab rate; I_p = effective_vertical_mass_kg() L^2 the arm
// and hub about the pivot). Bullet's sign for a joint torque (+Q on the
// child, -Q on the parent) is what this measures: the opposite sign on the
// arm's hinge would swing the arm at -2 T / I_p under ground.
struct ReactionRun {
  double arm_rate_radps = 0, arm_rate_expected_radps = 0;      // after the saturated steps
  double arm_turn_rad = 0, arm_turn_expected_rad = 0;          // arm angle change from the start
  double hub_rate_radps = 0, hub_rate_expected_radps = 0;      // lab rate
  double max_abs_arm_rate_radps = 0, max_abs_chassis_m = 0;    // over the whole run
  double momentum_change = 0;  // (I_p w_arm + I_hub w_hub) after the kick to the end, / (T t): 1 under ground, 0 under arm
  bool saturated = true;       // the motor at +motor_max_torque_nm at every step after the kick
};
constexpr double kKick_radps = 50;
constexpr int kSaturated = 2000;

ReactionRun reaction_run(MotorReaction reaction, bool with_chassis) {
  RigConfig cfg = with_chassis ? chassis_config(0.2) : RigConfig{};
  cfg.rpm = 131;
  cfg.motor_reaction = reaction;
  Rig rig(cfg, k::Vec3{0, 0, 0});
  rig.set_held(false);
  const double dt = cfg.step_s, ih = cfg.hub_inertia_kgm2, t_max = cfg.motor_max_torque_nm;
  const double l = rig.arm_length_m(), ip = rig.effective_vertical_mass_kg() * l * l;
  const double w_set = units::rpm_to_radps(cfg.rpm), phi0 = rig.arm_angle_rad();
  // The arm's rate over the last step from its angle: semi-implicit Euler
  // moves the angle by the new rate x dt (the angles' rounding, ~6e-17 rad,
  // is 1e-11 rad/s of it).
  double phi_prev = phi0;
  const auto step = [&] {
    phi_prev = rig.arm_angle_rad();
    rig.step();
  };
  const auto arm_rate = [&] { return (rig.arm_angle_rad() - phi_prev) / dt; };
  ReactionRun out;
  rig.set_load({0, 0, 0}, -ih * kKick_radps / dt);
  step();
  rig.set_load({0, 0, 0}, 0);
  const double momentum0 = ip * arm_rate() + ih * rig.hub().angular_velocity_radps;
  const double w_hub0 = rig.hub().angular_velocity_radps, phi1 = rig.arm_angle_rad();
  out.max_abs_arm_rate_radps = std::fabs(arm_rate());
  for (int i = 0; i < kSaturated; ++i) {
    step();
    out.saturated = out.saturated && rig.motor_torque_nm() == t_max;
    out.max_abs_arm_rate_radps = std::max(out.max_abs_arm_rate_radps, std::fabs(arm_rate()));
    out.max_abs_chassis_m = std::max(out.max_abs_chassis_m, std::fabs(rig.chassis_displacement_m()));
  }
  const double t = kSaturated * dt;
  const double alpha = reaction == MotorReaction::arm ? -t_max / ip : 0.0;
  out.arm_rate_radps = arm_rate();
  out.arm_rate_expected_radps = alpha * t;
  // Semi-implicit Euler: the rate first, then the angle with the new rate:
  // sum over k = 1..n of alpha k dt^2 = alpha dt^2 n (n + 1) / 2.
  out.arm_turn_rad = rig.arm_angle_rad() - phi0;
  out.arm_turn_expected_rad = (phi1 - phi0) + alpha * dt * dt * kSaturated * (kSaturated + 1) / 2.0;
  out.hub_rate_radps = rig.hub().angular_velocity_radps;
  out.hub_rate_expected_radps = w_hub0 + t_max * t / ih;
  out.momentum_change = (ip * out.arm_rate_radps + ih * out.hub_rate_radps - momentum0) / (t_max * t);
  std::printf("[ rig ] motor reaction %s%s: saturated %d steps at %.0f N m (kick to %.3f rad/s below %.4f); arm rate "
              "%.9e rad/s (fixed-pivot expectation %.9e, off by %.1e), turn %.9e rad (expected %.9e, off by %.1e); hub %.9f rad/s "
              "(off by %.1e); momentum change / T t %.12f; largest |arm rate| %.1e rad/s; chassis peak %.2e m\n",
              reaction == MotorReaction::arm ? "arm" : "ground", with_chassis ? " (chassis)" : "", kSaturated, t_max,
              w_set - w_hub0, w_set, out.arm_rate_radps, out.arm_rate_expected_radps,
              out.arm_rate_radps - out.arm_rate_expected_radps, out.arm_turn_rad, out.arm_turn_expected_rad,
              out.arm_turn_rad - out.arm_turn_expected_rad, out.hub_rate_radps,
              out.hub_rate_radps - out.hub_rate_expected_radps, out.momentum_change, out.max_abs_arm_rate_radps,
              out.max_abs_chassis_m);
  return out;
}

// Tolerances: the accelerations are constant (the mass matrix is), so
// semi-implicit Euler has no truncation error here and what is left is
// rounding: ~1e-16 relative per step, accumulated over 2000 steps, so 1e-9
// relative to the arm-reaction values (2.3 rad/s, 1.2e-2 rad) is rounding
// with three orders to spare; under ground the arm's rate and turn must
// vanish to the same 1e-9 of those values (the sign error above would give
// twice them).
TEST(RigMotorReaction, ArmSwingsBackOnlyWhenItTakesTheReaction) {
  const ReactionRun a = reaction_run(MotorReaction::arm, false), g = reaction_run(MotorReaction::ground, false);
  for (const ReactionRun* r : {&a, &g}) {
    EXPECT_TRUE(r->saturated);
    EXPECT_NEAR(r->hub_rate_radps, r->hub_rate_expected_radps, 1e-9 * r->hub_rate_expected_radps);
  }
  const double rate_scale = std::fabs(a.arm_rate_expected_radps), turn_scale = std::fabs(a.arm_turn_expected_rad);
  EXPECT_GT(rate_scale, 1.0);  // the arm's swing back is large: 2.3 rad/s
  EXPECT_NEAR(a.arm_rate_radps, a.arm_rate_expected_radps, 1e-9 * rate_scale);
  EXPECT_NEAR(a.arm_turn_rad, a.arm_turn_expected_rad, 1e-9 * turn_scale);
  EXPECT_NEAR(a.momentum_change, 0.0, 1e-9);  // the motor is internal: angular momentum about the pivot kept
  EXPECT_LT(g.max_abs_arm_rate_radps, 1e-9 * rate_scale);
  EXPECT_LT(std::fabs(g.arm_turn_rad), 1e-9 * turn_scale);
  EXPECT_NEAR(g.momentum_change, 1.0, 1e-9);  // the ground's reaction is external: T t of momentum taken in
}

// With the chassis compliance the hinge's reaction goes to the chassis link,
// which only translates: under ground nothing but the hub moves (the arm
// still, the chassis at its start: gravity off, so no preload), while under
// arm the swinging arm shakes the chassis. Tolerances as above (rounding);
// the chassis's motion under ground bounded by 1e-9 of its motion under arm.
TEST(RigMotorReaction, WithTheChassisTheGroundTakesTheReaction) {
  const ReactionRun a = reaction_run(MotorReaction::arm, true), g = reaction_run(MotorReaction::ground, true);
  for (const ReactionRun* r : {&a, &g}) {
    EXPECT_TRUE(r->saturated);
    EXPECT_NEAR(r->hub_rate_radps, r->hub_rate_expected_radps, 1e-9 * r->hub_rate_expected_radps);
  }
  EXPECT_GT(std::fabs(a.arm_rate_radps), 1.0);
  EXPECT_GT(a.max_abs_chassis_m, 1e-6);
  EXPECT_LT(g.max_abs_arm_rate_radps, 1e-9 * std::fabs(a.arm_rate_radps));
  EXPECT_LT(g.max_abs_chassis_m, 1e-9 * a.max_abs_chassis_m);
  EXPECT_NEAR(g.momentum_change, 1.0, 1e-9);
}

// The energy test's drop (131 rpm, the 15 Hz zeta 0.2 pad, tread friction the
// motor works against) with the reaction on the ground: the motor's work is
// then its torque on the hub's absolute angle, and the balance closes as
// under arm, with the same tolerances: within 1e-3 of the drop's energy,
// equal to semi-implicit Euler's defect within 2 % (that defect now without
// the motor's reaction in the swing's force), halving with the step (+-10 %).
TEST(RigMotorReaction, EnergyBalanceClosesWithTheReactionOnTheGround) {
  const EnergyRun a = energy_run(5e-6, MotorReaction::ground), b = energy_run(2.5e-6, MotorReaction::ground);
  for (const EnergyRun* r : {&a, &b})
    std::printf("[ rig ] energy, reaction on the ground: motor work %.4f J, dissipated %.4f J, load work %.6f J "
                "(pad's own %.6f J), residual %.3e J (max %.3e J), Euler defect %.3e J, rpm %.4f..%.4f\n",
                r->motor_work_j, r->dissipated_j, r->load_work_j, r->load_expected_j, r->residual_j,
                r->max_residual_j, r->defect_j, r->min_rpm, r->max_rpm);
  std::printf("[ rig ] reaction on the ground, 5 us / 2.5 us: residual %.3f, max %.3f\n", a.residual_j / b.residual_j,
              a.max_residual_j / b.max_residual_j);
  EXPECT_LT(a.max_residual_j, 1e-3 * a.drop_j);
  EXPECT_NEAR(-a.residual_j / a.defect_j, 1.0, 0.02);
  EXPECT_NEAR(a.residual_j / b.residual_j, 2.0, 0.2);
  const double exchanged_j = a.dissipated_j + a.motor_work_j;
  EXPECT_LT(std::fabs(a.load_work_j - a.load_expected_j), 1e-3 * exchanged_j);

  // With the chassis compliance (as RigChassis.EnergyBalanceClosesWithTheChassis):
  // within 1e-3 of the energy handled, first order.
  const ChassisEnergyRun ca = chassis_energy_run(5e-6, MotorReaction::ground),
                         cb = chassis_energy_run(2.5e-6, MotorReaction::ground);
  std::printf("[ rig ] chassis energy, reaction on the ground: residual %.3e J (max %.3e J) of %.3f J handled, "
              "5 us / 2.5 us %.3f (max %.3f); chassis peak %.3f mm\n", ca.residual_j, ca.max_residual_j,
              ca.exchanged_j, ca.residual_j / cb.residual_j, ca.max_residual_j / cb.max_residual_j,
              1e3 * ca.max_chassis_m);
  EXPECT_LT(ca.max_residual_j, 1e-3 * ca.exchanged_j);
  EXPECT_NEAR(ca.residual_j / cb.residual_j, 2.0, 0.2);
  EXPECT_NEAR(ca.max_residual_j / cb.max_residual_j, 2.0, 0.2);
}

// The default is the rig of before (RigChassis.RigidByDefaultIsTheRigOfBefore
// holds its fingerprints); a value outside the enum is refused, naming the field.
TEST(RigMotorReaction, ArmByDefaultAndAnUnknownValueRefused) {
  EXPECT_EQ(RigConfig{}.motor_reaction, MotorReaction::arm);
  RigConfig c;
  c.motor_reaction = static_cast<MotorReaction>(7);
  try {
    Rig r(c, kGravity);
    ADD_FAILURE() << "accepted a bad motor_reaction";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("motor_reaction"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pfw::rig
