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
