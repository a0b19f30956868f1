#pragma once
// Test oracle: the restitution of the Tsuji-damped Hertz impact, computed
// from the dimensionless equation of motion, independently of the DEM code.
//
// With F = -(4/3)E* sqrt(R*) d^(3/2) - gamma_n(d) d' and gamma_n from Tsuji's
// form, scaling d by d0 = (m* v0^2 / K)^(2/5), K = (4/3)E* sqrt(R*), and time by
// d0/v0 gives the parameter-free equation
//     x'' = -x^(3/2) - g x^(1/4) x',   x(0) = 0, x'(0) = 1,   g = sqrt(5) |beta|,
// so the restitution e = -x'(t_end) at separation depends on beta alone
// (Antypov & Elliott 2011). With Tsuji's beta(e) it returns e itself to
// 1e-7 (tests/core/test_contact_physics.cpp), so the law needs no calibration.
#include <cmath>


namespace pfw::analytic {

// Restitution of the dimensionless Hertz-Tsuji impact with damping g, by
// classical RK4 at step h (dimensionless contact time is ~3.22). Separation is
// located by linear interpolation of the last step. The singular x^(1/4) at
// the start limits RK4 to low order there; h = 1e-4 gives e to ~1e-6
// (tests/kernels/test_restitution_calibration.cpp checks against halving h).
// limited: the force is floored at zero (contact.limit_damping): it never
// pulls the bodies together (x'' <= 0), so late in the rebound, where the
// dashpot would outpull the spring, they coast apart.
inline double damped_hertz_restitution(double g, double h = 1e-4, bool limited = false) {
  auto acc = [g, limited](double x, double v) {
    const double xp = x > 0.0 ? x : 0.0;
    const double a = -xp * std::sqrt(xp) - g * std::sqrt(std::sqrt(xp)) * v;
    return limited && a > 0.0 ? 0.0 : a;
  };
  double x = 0.0, v = 1.0;
  for (int i = 0; i < 10000000; ++i) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    const double vn = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    if (i > 0 && xn <= 0.0) {
      const double s = x / (x - xn);  // fraction of the step to x = 0
      return -(v + s * (vn - v));
    }
    x = xn;
    v = vn;
  }
  return 0.0;  // never separates (not reached for finite g)
}

}  // namespace pfw::analytic
