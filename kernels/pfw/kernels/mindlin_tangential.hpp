#pragma once
// Mindlin tangential spring with history and the Coulomb cap (Mindlin 1949;
// the no-slip Mindlin stiffness S_t = 8 G* sqrt(R* delta) as in LAMMPS
// `tangential mindlin` and LIGGGHTS `tangential history`).
//
// The history xi is the accumulated tangential displacement. Each step it is
// rotated into the current tangent plane (keeping its length, so a rigidly
// rotating pair keeps its spring), incremented by v_t dt, and the force is
// F_t = -S_t xi - gamma_t v_t. If |F_t| > mu |F_n| the contact slips: F_t is
// scaled to the cap and xi is reset to match it (LAMMPS granular's rule); the
// work of the capped force not stored in the spring is sliding friction.
#include "pfw/kernels/config.hpp"
#include "pfw/kernels/vec3.hpp"

namespace pfw::k {

PFW_HD inline double mindlin_stiffness_n_per_m(double overlap_m, double r_eff_m, double g_eff_pa) {
  return 8.0 * g_eff_pa * std::sqrt(r_eff_m * overlap_m);
}
// The same from the contact radius a = sqrt(R* delta).
PFW_HD inline double mindlin_stiffness_from_radius_n_per_m(double a_m, double g_eff_pa) {
  return 8.0 * g_eff_pa * a_m;
}

// Projects a history vector onto the plane normal to n and restores its length.
PFW_HD inline Vec3 rotate_into_tangent_plane(Vec3 h, Vec3 n) {
  const double len2_old = norm2(h);
  if (len2_old == 0.0) return h;
  const Vec3 p = h - dot(h, n) * n;
  const double len2_new = norm2(p);
  if (len2_new == 0.0) return Vec3{};
  return std::sqrt(len2_old / len2_new) * p;
}

struct TangentialOut {
  Vec3 force_n;                      // tangential force on body i
  double dissipated_friction_j = 0;  // work of the sliding force not kept by the spring
  double dissipated_damping_j = 0;   // tangential dashpot, this step
  double elastic_j = 0;              // spring energy after the step
  // Energy the spring gained because its stiffness followed the overlap
  // (1/2 |xi|^2 (S_t - S_t,prev)): the Mindlin history model is not
  // conservative under a changing normal load, and the ledger says so.
  double stiffness_work_j = 0;
};

// xi: history (in/out); s_t_prev: the stiffness of the previous step (in/out,
// 0 for a new contact); n: unit normal (from j to i); v_t: tangential
// relative velocity of i with respect to j at the contact point; fn_n: normal
// force magnitude used for the Coulomb cap (>= 0).
//
// Slip follows LIGGGHTS' rule: the force is the trial force scaled to the
// cap, carried by the spring alone (xi = -F_t / S_t), the dashpot being off
// while the contact slides. (LAMMPS instead keeps the dashpot inside the cap;
// its spring then holds an energy that only cancels the dashpot's force.)
PFW_HD inline TangentialOut mindlin_tangential(Vec3& xi, double& s_t_prev, Vec3 n, Vec3 v_t, double dt_s,
                                               double s_t_n_per_m, double gamma_t_ns_per_m,
                                               double mu, double fn_n) {
  TangentialOut out;
  xi = rotate_into_tangent_plane(xi, n);
  const double xi2_old = norm2(xi);
  out.stiffness_work_j = 0.5 * xi2_old * (s_t_n_per_m - s_t_prev);
  s_t_prev = s_t_n_per_m;
  const double u_old = 0.5 * s_t_n_per_m * xi2_old;
  xi += dt_s * v_t;
  Vec3 f = -s_t_n_per_m * xi - gamma_t_ns_per_m * v_t;
  const double cap = mu * fn_n;
  const double f2 = norm2(f);
  if (f2 > cap * cap) {
    f = (f2 > 0.0 ? cap / std::sqrt(f2) : 0.0) * f;
    xi = (s_t_n_per_m > 0.0 ? -1.0 / s_t_n_per_m : 0.0) * f;
    // Energy balance of the sliding step: the work the capped force takes
    // from the relative motion, less what the spring keeps, is friction.
    out.dissipated_friction_j = -dot(f, v_t) * dt_s - (0.5 * s_t_n_per_m * norm2(xi) - u_old);
  } else {
    out.dissipated_damping_j = gamma_t_ns_per_m * norm2(v_t) * dt_s;
  }
  out.elastic_j = 0.5 * s_t_n_per_m * norm2(xi);
  out.force_n = f;
  return out;
}

}  // namespace pfw::k
