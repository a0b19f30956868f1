#include "ident/lsdof.hpp"

#include <cmath>

#include "common/units.hpp"

namespace pfw::ident {

LsdofParams lsdof_from_fd_alpha(double fd_hz, double alpha_per_s, double mass_kg) {
  LsdofParams p;
  const double wd = units::kTwoPi * fd_hz;
  const double wn = std::sqrt(wd * wd + alpha_per_s * alpha_per_s);  // wn^2 = wd^2 + alpha^2
  p.fd_hz = fd_hz;
  p.alpha_per_s = alpha_per_s;
  p.fn_hz = wn / units::kTwoPi;
  p.zeta = alpha_per_s / wn;
  p.k_N_per_m = mass_kg * wn * wn;
  p.c_Ns_per_m = 2.0 * p.zeta * std::sqrt(p.k_N_per_m * mass_kg);
  return p;
}

LsdofParams lsdof_from_fn_zeta(double fn_hz, double zeta, double mass_kg) {
  LsdofParams p;
  const double wn = units::kTwoPi * fn_hz;
  p.fn_hz = fn_hz;
  p.zeta = zeta;
  p.fd_hz = fn_hz * std::sqrt(1.0 - zeta * zeta);
  p.alpha_per_s = zeta * wn;
  p.k_N_per_m = mass_kg * wn * wn;
  p.c_Ns_per_m = 2.0 * zeta * std::sqrt(p.k_N_per_m * mass_kg);
  return p;
}

}  // namespace pfw::ident
