#pragma once
// timefit: the LSDOF drop response fitted to the filtered acceleration in the
// time domain, with uncertainties from the fit covariance.
#include <vector>

#include "signal/butterworth.hpp"
#include "ident/lm_fit.hpp"
#include "ident/lsdof.hpp"

namespace pfw::ident {

struct TimefitInput {
  const std::vector<double>* accel = nullptr;  // the whole raw record
  std::size_t impact = 0;       // detected first sample after impact
  std::size_t fall_start = 0;   // first sample of the free fall
  double fall_level_mps2 = 0;   // the free-fall plateau
  std::size_t window_n = 0;     // samples in the analysis window
  double fs_hz = 0;
  signal::Sos sos;
  double mass_kg = 0;
};

struct TimefitResult {
  LsdofParams params;
  double fn_sigma_hz = 0, zeta_sigma = 0, amplitude_mps2 = 0, amplitude_sigma = 0, phase_rad = 0, phase_sigma = 0,
         offset_mps2 = 0, offset_sigma = 0, k_sigma = 0, c_sigma = 0;
  double rms_residual_mps2 = 0;
  std::size_t impact_index = 0;  // the impact sample the fit chose (see timefit.cpp)
  int iterations = 0;
  bool converged = false;
};

TimefitResult run_timefit(const TimefitInput& in);

}  // namespace pfw::ident
