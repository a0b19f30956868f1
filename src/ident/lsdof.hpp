#pragma once
// The LSDOF parameter set and the thesis's relations between its forms:
// alpha = zeta wn, wd = wn sqrt(1 - zeta^2), k = m wn^2, c = 2 zeta sqrt(k m).
namespace pfw::ident {

struct LsdofParams {
  double zeta = 0, fd_hz = 0, fn_hz = 0, alpha_per_s = 0, k_N_per_m = 0, c_Ns_per_m = 0;
};
// From the PIA's measured pair: omega_d (spectral peak) and alpha (envelope).
LsdofParams lsdof_from_fd_alpha(double fd_hz, double alpha_per_s, double mass_kg);
// From timefit's pair: fn and zeta.
LsdofParams lsdof_from_fn_zeta(double fn_hz, double zeta, double mass_kg);

}  // namespace pfw::ident
