#pragma once
// A tension-only link between two nodes of the chainmail carcass: a chain of
// rings carries tension when pulled taut and nothing when slack (no
// compression, no bending). Taut, it is a stiff spring of axial stiffness k
// with a dashpot c on the extension rate; slack, it exerts no force at all.
#include "pfw/kernels/config.hpp"
#include "pfw/kernels/vec3.hpp"

namespace pfw::k {

struct LinkForce {
  Vec3 on_a_n;           // force on node a (node b gets the opposite)
  double tension_n = 0;  // >= 0 always: a link never pushes
  double elastic_j = 0;  // k (L - L0)^2 / 2 when taut
  double damping_power_w = 0;  // c (dL/dt)^2 dissipated while taut
};

PFW_HD inline LinkForce tension_link(Vec3 xa, Vec3 xb, Vec3 va, Vec3 vb, double rest_length_m,
                                     double stiffness_n_per_m, double damping_ns_per_m) {
  LinkForce f;
  const Vec3 d = xb - xa;
  const double len = norm(d);
  const double stretch = len - rest_length_m;
  if (stretch <= 0.0 || len == 0.0) return f;  // slack: no force
  const Vec3 u = (1.0 / len) * d;
  const double rate = dot(vb - va, u);
  double t = stiffness_n_per_m * stretch + damping_ns_per_m * rate;
  if (t < 0.0) t = 0.0;  // the dashpot may not make a taut link push either
  f.tension_n = t;
  f.on_a_n = t * u;
  f.elastic_j = 0.5 * stiffness_n_per_m * stretch * stretch;
  f.damping_power_w = t > 0.0 ? damping_ns_per_m * rate * rate : 0.0;
  return f;
}

}  // namespace pfw::k

namespace pfw::k {

// One Gauss-Seidel update of a tension-only compliant link in an implicit
// (XPBD, Macklin, Mueller & Chentanez 2016, eqs. 18 and 26) solve of a step of
// dt: the link's stiffness k enters as the compliance 1 / (k dt^2) and its
// dashpot c as gamma = c / (k dt), so a link far stiffer than the step
// resolves is integrated stably, at its own stiffness. lambda is the
// link's accumulated multiplier of the step (<= 0: tension only; the
// tension is -lambda / dt^2); xa0, xb0 the nodes at the step's start; wa, wb
// the inverse masses (0 for a fixed node). Returns the increment of lambda
// and the unit vector a -> b; node a moves by -wa dl n, b by +wb dl n.
struct LinkCorrection {
  double dlambda = 0;
  Vec3 n;
};
// What a link's update needs that does not change within a step (computed
// once per step, not once per sweep: the same operations, so the same bits).
struct CompliantLinkCoeffs {
  double wa = 0, wb = 0, rest_length_m = 0;
  double alpha = 0;        // compliance over dt^2: 1 / (k dt^2)
  double gamma = 0;        // c / (k dt)
  double denominator = 0;  // (1 + gamma) (wa + wb) + alpha
};
PFW_HD inline CompliantLinkCoeffs compliant_link_coeffs(double wa, double wb, double rest_length_m,
                                                        double stiffness_n_per_m, double damping_ns_per_m,
                                                        double dt_s) {
  CompliantLinkCoeffs k;
  k.wa = wa;
  k.wb = wb;
  k.rest_length_m = rest_length_m;
  k.alpha = 1.0 / (stiffness_n_per_m * dt_s * dt_s);
  k.gamma = damping_ns_per_m / (stiffness_n_per_m * dt_s);
  k.denominator = (1.0 + k.gamma) * (wa + wb) + k.alpha;
  return k;
}
PFW_HD inline LinkCorrection compliant_link_update(Vec3 xa, Vec3 xb, Vec3 xa0, Vec3 xb0, const CompliantLinkCoeffs& k,
                                                   double lambda) {
  LinkCorrection out;
  const Vec3 d = xb - xa;
  const double len = norm(d);
  if (len == 0.0 || k.wa + k.wb == 0.0) return out;
  const double c = len - k.rest_length_m;
  if (c <= 0.0 && lambda == 0.0) return out;  // slack and not pulled yet this step
  out.n = (1.0 / len) * d;
  const double moved = dot(out.n, (xb - xb0) - (xa - xa0));
  double dl = (-c - k.alpha * lambda - k.gamma * moved) / k.denominator;
  if (lambda + dl > 0.0) dl = -lambda;  // a link never pushes
  out.dlambda = dl;
  return out;
}
}  // namespace pfw::k
