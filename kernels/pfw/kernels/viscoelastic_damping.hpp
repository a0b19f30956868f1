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

// Damping coefficient gamma, N s/m, from beta (<= 0), a contact stiffness S
// (normal S_n or tangential S_t) and the effective mass.
PFW_HD inline double damping_coefficient_ns_per_m(double beta, double stiffness_n_per_m,
                                                  double m_eff_kg) {
  return -2.0 * 0.91287092917527685 /* sqrt(5/6) */ * beta * std::sqrt(stiffness_n_per_m * m_eff_kg);
}

}  // namespace pfw::k
