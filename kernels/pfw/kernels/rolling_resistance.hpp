#pragma once
// Rolling resistance: the elastic-plastic spring-dashpot model, type C of Ai,
// Chen, Rotter & Ooi (2011, Powder Technol. 206:269), without its optional
// viscous term. The rolling torque is a spring in the relative rotation,
//   M_r <- M_r - k_r (omega_rel dt),  k_r = 2.25 S_n mu_r^2 R*^2,
// capped at mu_r R* F_n (full mobilisation, where it acts like type A's
// constant torque). Chosen over type A because a constant torque chatters
// about omega_rel = 0 and cannot hold a sphere at rest on a slope.
// omega_rel is the relative angular velocity with its twisting component
// (along n) removed.
#include "pfw/kernels/config.hpp"
#include "pfw/kernels/mindlin_tangential.hpp"
#include "pfw/kernels/vec3.hpp"

namespace pfw::k {

struct RollingOut {
  Vec3 torque_nm;                    // on body i (body j gets the opposite)
  double dissipated_j = 0;           // spring energy removed at the cap
  double elastic_j = 0;              // spring energy after the step
  double stiffness_work_j = 0;       // |M|^2/2 (1/k_r - 1/k_r,prev): k_r follows the overlap
};

// m_hist, k_r_prev: torque and stiffness of the previous step (in/out).
PFW_HD inline RollingOut epsd_rolling(Vec3& m_hist, double& k_r_prev, Vec3 n, Vec3 omega_rel_radps, double dt_s,
                                      double s_n_n_per_m, double mu_r, double r_eff_m,
                                      double fn_n) {
  RollingOut out;
  const double k_r = 2.25 * s_n_n_per_m * mu_r * mu_r * r_eff_m * r_eff_m;
  if (k_r <= 0.0) { m_hist = Vec3{}; k_r_prev = 0.0; return out; }
  const Vec3 w_roll = omega_rel_radps - dot(omega_rel_radps, n) * n;
  m_hist = rotate_into_tangent_plane(m_hist, n);
  // At fixed torque the spring energy |M|^2/(2 k_r) changes with k_r.
  if (k_r_prev > 0.0) out.stiffness_work_j = 0.5 * norm2(m_hist) * (1.0 / k_r - 1.0 / k_r_prev);
  k_r_prev = k_r;
  m_hist -= (k_r * dt_s) * w_roll;
  const double cap = mu_r * r_eff_m * fn_n;
  const double m2 = norm2(m_hist);
  if (m2 > cap * cap) {
    const double scale = cap / std::sqrt(m2);
    out.dissipated_j = 0.5 * m2 * (1.0 - scale * scale) / k_r;
    m_hist = scale * m_hist;
  }
  out.elastic_j = 0.5 * norm2(m_hist) / k_r;
  out.torque_nm = m_hist;
  return out;
}

}  // namespace pfw::k
