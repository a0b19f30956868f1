#pragma once
// The full contact law: Hertz normal + viscoelastic damping + Mindlin
// tangential with Coulomb cap + optional EPSD rolling resistance, composed
// from the sub-model headers in a fixed order (as LAMMPS' GranularModel
// does). The same function serves sphere-sphere and sphere-wall contacts;
// the caller supplies the geometry and the relative velocities, and turns the
// force into torques with its own lever arms.
#include "pfw/kernels/config.hpp"
#include "pfw/kernels/contact_geometry.hpp"
#include "pfw/kernels/hertz_normal.hpp"
#include "pfw/kernels/mindlin_tangential.hpp"
#include "pfw/kernels/rolling_resistance.hpp"
#include "pfw/kernels/vec3.hpp"
#include "pfw/kernels/viscoelastic_damping.hpp"

namespace pfw::k {

// Coefficients of one contact, fixed for a material pair except m_eff/r_eff.
struct ContactCoeffs {
  double r_eff_m;      // 1/R* = 1/R1 + 1/R2
  double m_eff_kg;     // 1/m* = 1/m1 + 1/m2
  double e_eff_pa;     // E*
  double g_eff_pa;     // G*
  double beta_n;       // damping parameter (<= 0), normal
  double mu;           // sliding friction
  double mu_r;         // rolling friction (0: no rolling resistance)
  // gamma_t / gamma_n = (beta_t / beta_n) sqrt(S_t / S_n) = factor sqrt(4 G*/E*),
  // a constant of the material pair (materials.cpp): saves a sqrt per contact.
  double tangential_damping_ratio;
  // Floor of the signed normal force, N: -infinity lets the dashpot pull
  // the spheres together as they part (Tsuji's form, LAMMPS's and
  // LIGGGHTS's default); 0 keeps the contact from ever pulling (LAMMPS
  // pair granular `limit_damping`; contact.limit_damping).
  double min_normal_force_n;
};

// History carried by a contact from step to step.
// (32 bytes each: the force loop streams one per contact, so rolling
// history is kept apart and only where rolling resistance is on.)
struct ContactHistory {
  Vec3 tangential_m;                        // Mindlin spring displacement xi
  double tangential_stiffness_n_per_m = 0;  // S_t of the previous step
};
struct RollingHistory {
  Vec3 rolling_nm;                          // EPSD rolling torque
  double rolling_stiffness_nm_per_rad = 0;  // k_r of the previous step
};

struct ContactOut {
  Vec3 force_n;                // total contact force on body i
  Vec3 force_tangential_n;     // its tangential part (for the torque)
  Vec3 rolling_torque_nm;      // rolling torque on i (j gets the opposite)
  double elastic_normal_j = 0, elastic_tangential_j = 0, elastic_rolling_j = 0;
  double dissipated_normal_j = 0, dissipated_tangential_damping_j = 0;
  double dissipated_friction_j = 0, dissipated_rolling_j = 0;
  double stiffness_work_j = 0;  // energy the springs gained from their stiffness following the overlap
};

// g: geometry (overlap > 0); v_rel: velocity of i relative to j at the
// contact point; w_rel: angular velocity of i minus that of j; hr: rolling
// history, or nullptr where no material pair has rolling resistance.
PFW_HD PFW_INLINE ContactOut contact_response(const ContactGeom& g, Vec3 v_rel, Vec3 w_rel,
                                          const ContactCoeffs& c, ContactHistory& h, RollingHistory* hr,
                                          double dt_s) {
  ContactOut o;
  const Vec3 n = g.normal;
  const double d = g.overlap_m;
  const double vn = dot(v_rel, n);
  const Vec3 v_t = v_rel - vn * n;

  const double a = hertz_contact_radius_m(d, c.r_eff_m);
  const double s_n = hertz_stiffness_from_radius_n_per_m(a, c.e_eff_pa);
  const double gamma_n = damping_coefficient_ns_per_m(c.beta_n, s_n, c.m_eff_kg);
  const double f_el = hertz_force_from_radius_n(a, d, c.e_eff_pa);
  const double f_free = f_el - gamma_n * vn;  // signed: > 0 pushes i away from j
  const bool floored = f_free < c.min_normal_force_n;
  const double f_n = floored ? c.min_normal_force_n : f_free;
  o.elastic_normal_j = hertz_energy_from_radius_j(a, d, c.e_eff_pa);
  // What the dashpot takes: gamma vn^2 dt, or, floored, the work of the
  // force it could not apply, (f_el - f_n) vn dt.
  o.dissipated_normal_j = (floored ? (f_el - f_n) * vn : gamma_n * vn * vn) * dt_s;

  const double s_t = mindlin_stiffness_from_radius_n_per_m(a, c.g_eff_pa);
  const double gamma_t = c.tangential_damping_ratio * gamma_n;
  const double f_cap = f_n > 0.0 ? f_n : 0.0;  // Coulomb cap from the compressive force
  const TangentialOut t = mindlin_tangential(h.tangential_m, h.tangential_stiffness_n_per_m, n, v_t, dt_s, s_t, gamma_t, c.mu, f_cap);
  o.force_tangential_n = t.force_n;
  o.elastic_tangential_j = t.elastic_j;
  o.dissipated_friction_j = t.dissipated_friction_j;
  o.dissipated_tangential_damping_j = t.dissipated_damping_j;
  o.stiffness_work_j = t.stiffness_work_j;

  if (c.mu_r > 0.0 && hr) {
    const RollingOut r = epsd_rolling(hr->rolling_nm, hr->rolling_stiffness_nm_per_rad, n, w_rel, dt_s, s_n, c.mu_r, c.r_eff_m, f_cap);
    o.rolling_torque_nm = r.torque_nm;
    o.elastic_rolling_j = r.elastic_j;
    o.dissipated_rolling_j = r.dissipated_j;
    o.stiffness_work_j += r.stiffness_work_j;
  }
  o.force_n = f_n * n + t.force_n;
  return o;
}

}  // namespace pfw::k
