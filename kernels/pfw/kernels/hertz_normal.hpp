#pragma once
// Hertz normal contact of two elastic spheres (Hertz 1882; Johnson, Contact
// Mechanics, 1985, ch. 4). Pure functions of the overlap delta and the
// effective radius R* and modulus E* (see materials.hpp for the mixing).
// The contact law computes the contact radius a = sqrt(R* delta) once and
// passes it to every sub-model (as LAMMPS' GranularModel does): one sqrt
// per contact instead of one per term.
#include <cmath>

#include "pfw/kernels/config.hpp"

namespace pfw::k {

// Elastic normal force magnitude F_n = (4/3) E* sqrt(R*) delta^(3/2), N.
PFW_HD inline double hertz_force_n(double overlap_m, double r_eff_m, double e_eff_pa) {
  return (4.0 / 3.0) * e_eff_pa * std::sqrt(r_eff_m * overlap_m) * overlap_m;
}

// Tangent stiffness dF_n/d delta = S_n = 2 E* sqrt(R* delta), N/m.
PFW_HD inline double hertz_stiffness_n_per_m(double overlap_m, double r_eff_m, double e_eff_pa) {
  return 2.0 * e_eff_pa * std::sqrt(r_eff_m * overlap_m);
}

// Elastic energy stored, integral of F_n: (8/15) E* sqrt(R*) delta^(5/2), J.
PFW_HD inline double hertz_energy_j(double overlap_m, double r_eff_m, double e_eff_pa) {
  return (8.0 / 15.0) * e_eff_pa * std::sqrt(r_eff_m * overlap_m) * overlap_m * overlap_m;
}

// Contact radius a = sqrt(R* delta), m.
PFW_HD inline double hertz_contact_radius_m(double overlap_m, double r_eff_m) {
  return std::sqrt(r_eff_m * overlap_m);
}

// The same three quantities from the contact radius a.
PFW_HD inline double hertz_force_from_radius_n(double a_m, double overlap_m, double e_eff_pa) {
  return (4.0 / 3.0) * e_eff_pa * a_m * overlap_m;
}
PFW_HD inline double hertz_stiffness_from_radius_n_per_m(double a_m, double e_eff_pa) {
  return 2.0 * e_eff_pa * a_m;
}
PFW_HD inline double hertz_energy_from_radius_j(double a_m, double overlap_m, double e_eff_pa) {
  return (8.0 / 15.0) * e_eff_pa * a_m * overlap_m * overlap_m;
}

}  // namespace pfw::k
