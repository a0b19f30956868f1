#pragma once
// Synthetic drop records with one hidden effect, for the diagnosis tests.
//
// Kept apart from the diagnosis code on purpose: nothing here calls
// src/diagnose. Each effect is simulated by integrating its own equation of
// motion (RK4, 16 steps per sample, with its own event handling for stick and
// lift-off); only the record container of pfw::ident is used. The drop is the
// one of tests/ident/synthetic_drop.hpp: hold 0.5 s, free fall from 6 in,
// touch-down at v0 = sqrt(2 g h), 3 s recorded after impact at 500 Hz, white
// noise 0.2 m/s^2 and engine lines of 2 m/s^2 at 35 Hz and 1 m/s^2 at 70 Hz.
//
// Coordinates: x up, from the static equilibrium of the wheel in contact
// (gravity balanced by the pad's static force); at touch-down x = g / wn^2
// (the linear spring is unstretched there) and x' = -v0. The record's
// accel_mps2 is x'' (0 at rest, -g in free fall).
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "common/units.hpp"
#include "../analytic/drop_disturbances.hpp"
#include "ident/record.hpp"

namespace pfw::test {

enum class Effect {
  none,
  rotation_locked,
  stiffness_nonlinearity,
  dry_friction,
  contact_loss,
  second_mode,
  quadratic_damping,  // outside the catalogue
};

inline const char* effect_name(Effect e) {
  switch (e) {
    case Effect::none: return "none";
    case Effect::rotation_locked: return "rotation_locked";
    case Effect::stiffness_nonlinearity: return "stiffness_nonlinearity";
    case Effect::dry_friction: return "dry_friction";
    case Effect::contact_loss: return "contact_loss";
    case Effect::second_mode: return "second_mode";
    case Effect::quadratic_damping: return "quadratic_damping";
  }
  return "?";
}

struct EffectSpec {
  Effect effect = Effect::none;
  double fn_hz = 4.0, zeta = 0.1;
  double fs_hz = 500.0, g = 9.81, h_m = 0.1524, hold_s = 0.5, after_s = 3.0;
  double noise_sd_mps2 = 0.2, line35_mps2 = 2.0, line70_mps2 = 1.0;
  double mass_kg = 34.55;
  double rpm = 0.0;
  bool write_angle = false;  // add the wheel_angle_rad column
  unsigned seed = 1;
  // rotation_locked: out-of-round profile r cos(k theta + phase) rolled under
  // the wheel (base excitation through the pad's spring and damper); r is set
  // so that the steady line in the acceleration has line_mps2.
  int order = 2;
  double line_mps2 = 1.0, line_phase_rad = 0.0, angle0_rad = 0.0;
  // stiffness_nonlinearity: Duffing spring k x (1 + eps (x / X0)^2), X0 the
  // linear response's initial amplitude; eps > 0 hardening, < 0 softening.
  double duffing_eps = 0.0;
  // dry_friction: Coulomb force friction_mps2 * m against the velocity, with stick.
  double friction_mps2 = 0.0;
  // second_mode: a second mass m2 = mass_ratio m1 on a spring and damper
  // (uncoupled frequency f2_hz, damping zeta2) riding on the wheel.
  double f2_hz = 12.0, zeta2 = 0.05, mass_ratio = 0.3;
  // quadratic_damping: extra force cq m v |v|.
  double cq_per_m = 0.0;
};

struct Generated {
  ident::Record record;
  int flight_samples = 0;  // contact_loss: samples in the air after the first impact
  double stop_time_s = -1;  // dry_friction: time the wheel sticks for good (-1: not in the record)
};

inline double impact_time(const EffectSpec& s) { return s.hold_s + std::sqrt(2.0 * s.h_m / s.g); }

namespace detail {
// One RK4 step of y' = f(y).
inline void rk4(std::vector<double>& y, double h, const std::function<void(const std::vector<double>&, std::vector<double>&)>& f) {
  const std::size_t n = y.size();
  std::vector<double> k1(n), k2(n), k3(n), k4(n), t(n);
  f(y, k1);
  for (std::size_t i = 0; i < n; ++i) t[i] = y[i] + 0.5 * h * k1[i];
  f(t, k2);
  for (std::size_t i = 0; i < n; ++i) t[i] = y[i] + 0.5 * h * k2[i];
  f(t, k3);
  for (std::size_t i = 0; i < n; ++i) t[i] = y[i] + h * k3[i];
  f(t, k4);
  for (std::size_t i = 0; i < n; ++i) y[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}
}  // namespace detail

// The response after impact, sampled at fs for after_s seconds (no noise).
inline std::vector<double> response_after_impact(const EffectSpec& s, double t_impact, Generated& info) {
  const double wn = units::kTwoPi * s.fn_hz, wn2 = wn * wn, c = 2 * s.zeta * wn;
  const double v0 = std::sqrt(2 * s.g * s.h_m);
  const double x_td = s.g / wn2;  // touch-down height above equilibrium
  const double X0 = std::hypot(x_td, v0 / wn);
  const double frot = units::rpm_to_hz(s.rpm), W = units::kTwoPi * frot * s.order;
  // rotation_locked: base excitation z_g = r cos(k theta + phase); the steady
  // acceleration amplitude is r W^2 |(wn^2 + i c W) / (wn^2 - W^2 + i c W)|.
  double r_profile = 0.0;
  if (s.effect == Effect::rotation_locked && W > 0) {
    const double num = std::hypot(wn2, c * W), den = std::hypot(wn2 - W * W, c * W);
    r_profile = s.line_mps2 / (W * W * num / den);
  }
  auto theta = [&](double t_abs) { return s.angle0_rad + units::kTwoPi * frot * t_abs; };
  const std::size_t n = std::size_t(s.after_s * s.fs_hz);
  std::vector<double> a(n);
  constexpr int kSub = 16;
  const double h = 1.0 / (s.fs_hz * kSub);
  double t = 0.0;

  if (s.effect == Effect::second_mode) {
    // Two masses: m1 (the wheel, carrying the accelerometer) on the pad spring
    // k1, c1; m2 = mu m1 on k2, c2 riding on m1. Equilibrium at 0; at
    // touch-down k1 is unstretched (x1 = (1 + mu) g / w1^2) and k2 carries no
    // load (free fall: x2 - x1 = mu g / k2 * m1 / m1 above its static value).
    const double mu = s.mass_ratio, w1 = wn, w2 = units::kTwoPi * s.f2_hz;
    const double k1 = w1 * w1, c1 = 2 * s.zeta * w1;        // per unit m1
    const double k2 = mu * w2 * w2, c2 = 2 * s.zeta2 * w2 * mu;  // per unit m1 (k2 / m1)
    std::vector<double> y = {(1 + mu) * s.g / k1, (1 + mu) * s.g / k1 + mu * s.g / k2, -v0, -v0};
    auto f = [&](const std::vector<double>& q, std::vector<double>& d) {
      const double rel = q[0] - q[1], vrel = q[2] - q[3];
      d[0] = q[2];
      d[1] = q[3];
      d[2] = -k1 * q[0] - c1 * q[2] - k2 * rel - c2 * vrel;
      d[3] = (k2 * rel + c2 * vrel) / mu;
    };
    std::vector<double> d(4);
    for (std::size_t i = 0; i < n; ++i) {
      f(y, d);
      a[i] = d[2];
      for (int k = 0; k < kSub; ++k) detail::rk4(y, h, f);
    }
    return a;
  }

  // One degree of freedom: y = (x, v, t); time is a state so that every RK4
  // stage sees its own time in the rotation-locked forcing.
  std::vector<double> y = {x_td, -v0, 0.0};
  bool stuck = false, airborne = false;
  double last_moving = 0.0;
  auto force = [&](const std::vector<double>& q, double tt, double vsign) -> double {
    const double x = q[0], v = q[1];
    switch (s.effect) {
      case Effect::stiffness_nonlinearity: return -wn2 * x * (1 + s.duffing_eps * (x / X0) * (x / X0)) - c * v;
      case Effect::dry_friction: return -wn2 * x - c * v - s.friction_mps2 * vsign;
      case Effect::quadratic_damping: return -wn2 * x - c * v - s.cq_per_m * v * std::abs(v);
      case Effect::rotation_locked: {
        const double th = s.order * theta(t_impact + tt) + s.line_phase_rad;
        const double zg = r_profile * std::cos(th);
        const double vg = -r_profile * s.order * units::kTwoPi * frot * std::sin(th);
        return -wn2 * (x - zg) - c * (v - vg);
      }
      case Effect::contact_loss: {
        // Compression of the pad d = x_td - x; its force k d + c d' pushes
        // only (no tension), and only while the wheel touches it (d > 0).
        const double d = x_td - x;
        if (d <= 0) return -s.g;
        const double fpad = wn2 * d - c * v;  // per unit mass
        return (fpad > 0 ? fpad : 0.0) - s.g;
      }
      default: return -wn2 * x - c * v;
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    const double vs = y[1] > 0 ? 1.0 : (y[1] < 0 ? -1.0 : 0.0);
    double acc = stuck ? 0.0 : force(y, y[2], vs);
    if (s.effect == Effect::contact_loss) {
      const bool air = (x_td - y[0] <= 0) || acc <= -s.g + 1e-12;
      if (air && i > 5) ++info.flight_samples;
      airborne = air;
    }
    a[i] = acc;
    for (int k = 0; k < kSub; ++k) {
      if (s.effect == Effect::dry_friction) {
        if (stuck) {
          // Sticks while the spring force stays inside the friction cone.
          if (std::abs(wn2 * y[0]) <= s.friction_mps2) {
            t += h;
            y[2] += h;
            continue;
          }
          stuck = false;
        }
        // Slip direction: the current velocity, or where the spring pulls.
        const double sgn = y[1] != 0 ? (y[1] > 0 ? 1.0 : -1.0) : (y[0] > 0 ? -1.0 : 1.0);
        const double v_before = y[1];
        detail::rk4(y, h, [&](const std::vector<double>& q, std::vector<double>& d) {
          d[0] = q[1];
          d[1] = force(q, q[2], sgn);
          d[2] = 1.0;
        });
        if (v_before * y[1] < 0 || y[1] == 0) {  // the velocity reversed within the step
          if (std::abs(wn2 * y[0]) <= s.friction_mps2) {
            stuck = true;
            y[1] = 0.0;
          }
        }
        if (!stuck) last_moving = t;
      } else {
        detail::rk4(y, h, [&](const std::vector<double>& q, std::vector<double>& d) {
          d[0] = q[1];
          d[1] = force(q, q[2], 0.0);
          d[2] = 1.0;
        });
      }
      t += h;
    }
  }
  (void)airborne;
  if (s.effect == Effect::dry_friction && stuck) info.stop_time_s = last_moving;
  return a;
}

inline Generated make_effect_drop(const EffectSpec& s) {
  Generated out;
  ident::Record& r = out.record;
  // The impact is put on the sample grid (the first sample at or after the
  // free fall's end): the response grid then starts at the impact, and the
  // free fall lasts up to one sample longer than sqrt(2 h / g).
  const auto n_imp = std::size_t(std::ceil(impact_time(s) * s.fs_hz));
  const double t_imp = double(n_imp) / s.fs_hz;
  const auto after = response_after_impact(s, t_imp, out);
  const std::size_t n = n_imp + after.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double t = double(i) / s.fs_hz;
    double a;
    if (i < std::size_t(s.hold_s * s.fs_hz)) a = 0.0;
    else if (i < n_imp) a = -s.g;
    else a = after[i - n_imp];
    r.time_s.push_back(t);
    r.accel_mps2.push_back(a);
  }
  pfw::testing::add_drop_disturbances(r.accel_mps2, s.fs_hz, s.seed, {s.noise_sd_mps2, s.line35_mps2, s.line70_mps2});
  if (s.write_angle) {
    std::vector<double> th(n);
    for (std::size_t i = 0; i < n; ++i) {
      double v = std::fmod(s.angle0_rad + units::rpm_to_radps(s.rpm) * double(i) / s.fs_hz, units::kTwoPi);
      if (v < 0) v += units::kTwoPi;
      if (v >= units::kTwoPi) v = 0.0;
      th[i] = v;
    }
    r.wheel_angle_rad = th;
  }
  auto put = [&r](const char* key, double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    r.metadata.emplace(std::string(key), std::string(b));
  };
  put("rpm", s.rpm);
  put("mass_kg", s.mass_kg);
  put("fill_pct", 90.0);
  put("gravity_mps2", s.g);
  r.metadata.emplace("hidden_effect", effect_name(s.effect));
  char name[96];
  std::snprintf(name, sizeof name, "synthetic %s fn=%g zeta=%g seed=%u", effect_name(s.effect), s.fn_hz, s.zeta,
                s.seed);
  r.source_file = name;
  return out;
}

// ---- random draws within the stated ranges (docs/diagnosis.md) ----

struct Ranges {
  double fn_lo = 3.0, fn_hi = 12.0;
};

// Undamped frequencies of the two-mass system of second_mode (per unit m1:
// K = [[k1 + k2, -k2], [-k2 / mu, k2 / mu]]).
inline std::pair<double, double> coupled_hz(const EffectSpec& s) {
  const double w1 = units::kTwoPi * s.fn_hz, w2 = units::kTwoPi * s.f2_hz, mu = s.mass_ratio;
  const double k1 = w1 * w1, k2 = mu * w2 * w2;
  const double tr = k1 + k2 + k2 / mu, det = k1 * k2 / mu;
  const double disc = std::sqrt(tr * tr - 4 * det);
  return {std::sqrt(0.5 * (tr - disc)) / units::kTwoPi, std::sqrt(0.5 * (tr + disc)) / units::kTwoPi};
}

inline EffectSpec draw(Effect e, unsigned seed) {
  std::mt19937_64 rng(0x9e3779b97f4a7c15ULL ^ (std::uint64_t(seed) * 1000003ULL + std::uint64_t(e)));
  auto U = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  auto logU = [&](double lo, double hi) { return std::exp(U(std::log(lo), std::log(hi))); };
  EffectSpec s;
  s.effect = e;
  s.seed = seed;
  const double rpms[] = {0.0, 44.0, 87.0, 131.0};
  s.rpm = rpms[int(U(0, 4)) % 4];
  s.write_angle = U(0, 1) < 0.5;
  s.angle0_rad = U(0, units::kTwoPi);
  switch (e) {
    case Effect::none:
      s.fn_hz = logU(3, 12);
      s.zeta = U(0.02, 0.6);
      break;
    case Effect::rotation_locked: {
      s.fn_hz = logU(3, 12);
      s.zeta = U(0.05, 0.5);
      s.rpm = U(40, 135);
      // Orders whose line lies in 1.4-20 Hz (below 1.4 Hz a 2 s window holds
      // fewer than 3 periods; the PIA band ends at 25 Hz).
      const double fr = units::rpm_to_hz(s.rpm);
      std::vector<int> ok;
      for (int k = 1; k <= 4; ++k)
        if (k * fr >= 1.4 && k * fr <= 20.0) ok.push_back(k);
      s.order = ok[std::size_t(U(0, double(ok.size()))) % ok.size()];
      s.line_mps2 = U(0.5, 3.0);
      s.line_phase_rad = U(0, units::kTwoPi);
      break;
    }
    case Effect::stiffness_nonlinearity:
      s.fn_hz = logU(3, 10);
      s.zeta = U(0.02, 0.1);
      s.duffing_eps = U(0, 1) < 0.5 ? U(0.3, 1.0) : -U(0.2, 0.35);
      break;
    case Effect::dry_friction:
      s.fn_hz = logU(3, 10);
      s.zeta = U(0.0, 0.03);
      s.friction_mps2 = U(0.5, 2.0);
      break;
    case Effect::contact_loss:
      // Redrawn until the wheel leaves the pad: at low fn and high zeta
      // (fn < 3.4 Hz with zeta > 0.28, ~1 % of the box) the pad's damping
      // force holds the wheel down and the record has no contact loss at all
      // (it is a linear record, for which "none" is the right answer).
      for (;;) {
        s.fn_hz = logU(3, 10);
        s.zeta = U(0.05, 0.3);
        Generated probe;
        response_after_impact(s, 0.0, probe);
        if (probe.flight_samples > 0) break;
      }
      break;
    case Effect::second_mode:
      // Redrawn until the coupled modes lie 1.5x apart and the upper one
      // below 20 Hz (inside the PIA band with its half-power width).
      for (;;) {
        s.fn_hz = logU(3, 8);
        s.zeta = U(0.03, 0.2);
        s.f2_hz = s.fn_hz * U(1.5, 4.0);
        s.zeta2 = U(0.02, 0.1);
        s.mass_ratio = U(0.15, 0.5);
        const auto [lo, hi] = coupled_hz(s);
        if (hi <= 20.0 && hi >= 1.5 * lo) break;
      }
      break;
    case Effect::quadratic_damping: {
      s.fn_hz = logU(3, 12);
      s.zeta = U(0.01, 0.05);
      // Quadratic force equal to a viscous one of zeta_q 0.05-0.2 at the impact speed.
      const double v0 = std::sqrt(2 * s.g * s.h_m);
      s.cq_per_m = 2 * U(0.05, 0.2) * units::kTwoPi * s.fn_hz / v0;
      break;
    }
  }
  return s;
}

}  // namespace pfw::test
