#pragma once
// Viscoelastic normal damping of a Hertzian contact, the form of Tsuji, Tanaka
// & Ishida (1992, Powder Technol. 71:239) as used by LAMMPS (`damping tsuji`)
// and LIGGGHTS (`model hertz`):
//   gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),  beta = ln e / sqrt(ln^2 e + pi^2)
// and F_damp = -gamma_n v_n. Because S_n grows as delta^(1/2), gamma_n grows as
// delta^(1/4); the restitution is then independent of the impact speed, and
// with this beta it is e itself: the dimensionless impact equation rebounds
// at e to 1e-7 (tests/analytic/damped_hertz.hpp; Antypov & Elliott 2011,
// EPL 94:50004, give the analytical solution).
#include <cmath>

#include <numbers>

#include "pfw/kernels/config.hpp"

namespace pfw::k {

// beta of Tsuji's form for a restitution e in (0, 1]; beta in (-1, 0].
PFW_HD inline double tsuji_beta(double restitution) {
  const double pi = std::numbers::pi;
  const double l = std::log(restitution);
  return l / std::sqrt(l * l + pi * pi);
}

// beta for the same restitution e when the normal force is floored at zero
// (contact.limit_damping): the floor takes away the dashpot's pull at the
// end of a contact, so Tsuji's beta(e) would rebound above e (0.397 for
// 0.3). Solved once per material pair: bisection on the dimensionless impact
// x'' = min(0, -x^(3/2) - sqrt(5) |beta| x^(1/4) x'), x(0) = 0, x'(0) = 1
// (Antypov & Elliott's scaling, speed-free; RK4 at h = 2e-4, e to ~1e-5),
// whose rebound falls monotonically with |beta|. Checked against the test
// oracle tests/analytic/damped_hertz.hpp at a finer step.
inline double limited_impact_restitution(double beta, double h = 2e-4) {
  const double g = 2.2360679774997897 /* sqrt(5) */ * -beta;
  auto acc = [g](double x, double v) {
    const double xp = x > 0.0 ? x : 0.0;
    const double a = -xp * std::sqrt(xp) - g * std::sqrt(std::sqrt(xp)) * v;
    return a > 0.0 ? 0.0 : a;
  };
  double x = 0.0, v = 1.0;
  for (int i = 0; i < 50000000; ++i) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    const double vn = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    if (i > 0 && xn <= 0.0) return -(v + x / (x - xn) * (vn - v));
    x = xn;
    v = vn;
  }
  return 0.0;
}

inline double limited_tsuji_beta(double restitution) {
  if (restitution >= 1.0) return 0.0;
  // The floored rebound at Tsuji's beta(e) is above e and falls towards 0 as
  // |beta| grows (beta is then just the damping's scale; past -1 it has no
  // e of Tsuji's form): widen the bracket downwards until it holds e.
  double hi = tsuji_beta(restitution), lo = hi - 1.0;
  while (limited_impact_restitution(lo) > restitution && lo > -1e3) lo -= 2.0 * (hi - lo);
  for (int it = 0; it < 100 && hi - lo > 1e-10; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (limited_impact_restitution(mid) > restitution) hi = mid; else lo = mid;
  }
  return 0.5 * (lo + hi);
}

// Damping coefficient gamma, N s/m, from beta (<= 0), a contact stiffness S
// (normal S_n or tangential S_t) and the effective mass.
PFW_HD inline double damping_coefficient_ns_per_m(double beta, double stiffness_n_per_m,
                                                  double m_eff_kg) {
  return -2.0 * 0.91287092917527685 /* sqrt(5/6) */ * beta * std::sqrt(stiffness_n_per_m * m_eff_kg);
}

}  // namespace pfw::k
