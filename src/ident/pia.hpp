#pragma once
// The PIA's steps 2-5 on the filtered window (step 1, the filter, and the
// impact detection run in identify()).
#include <vector>

#include "ident/lsdof.hpp"

namespace pfw::ident {

struct EnvelopeFit {
  double amplitude = 0, alpha_per_s = 0;
  double amplitude_sigma = 0, alpha_sigma = 0;
};
// Non-linear least squares of A exp(-alpha t) to env(t), t = i dt, i.e. the
// thesis's Matlab lsqcurvefit on the untransformed envelope (unweighted, so
// the early, large part dominates and the noise floor of the tail little).
// Started from a straight line through log env over the samples above 10 % of
// the maximum.
EnvelopeFit fit_envelope(const std::vector<double>& env, double dt_s);

struct PiaResult {
  LsdofParams params;
  EnvelopeFit envelope;
  double tau_s = 0;  // 1 / alpha, the thesis's Table A-1 column
};
// window: the filtered acceleration from impact over the analysis window.
PiaResult run_pia(const std::vector<double>& window, double fs_hz, double mass_kg);

}  // namespace pfw::ident
