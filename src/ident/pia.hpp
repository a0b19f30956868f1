#pragma once
// The PIA's steps 2-5 on the filtered window (step 1, the filter, and the
// impact detection run in identify()).
#include <cstddef>
#include <vector>

#include "ident/lsdof.hpp"

namespace pfw::ident {

struct EnvelopeFit {
  double amplitude = 0, alpha_per_s = 0;
  double amplitude_sigma = 0, alpha_sigma = 0;
  std::size_t first = 0, last = 0;  // fitted samples [first, last) of the envelope
};

// Envelope fit range, our choice (the thesis names none): from the envelope's
// maximum, where the Hilbert onset distortion (the envelope of a transient
// that starts abruptly rises from ~0.6 of the true one over a fraction of a
// period) has passed, to the first sample below kEnvelopeFloorFraction of it,
// where the onset's slowly decaying 1/t tail, the filter's ringing and the
// noise floor take over. 5 %: a probe over the certified grid (fn 3-18 Hz,
// zeta 0.02-0.3, three noise seeds) gave alpha within 4 % for zeta <= 0.2 and
// 9 % at 0.3; fitting the whole window as-is gave -6 % to -26 %.
inline constexpr double kEnvelopeFloorFraction = 0.05;

// Non-linear least squares of A exp(-alpha t) to env(t) over that range,
// t = i dt from the window start, with relative residuals (ExpDecayModel),
// started from a straight line through log env over the same samples.
EnvelopeFit fit_envelope(const std::vector<double>& env, double dt_s);

struct PiaResult {
  LsdofParams params;
  EnvelopeFit envelope;
  double tau_s = 0;  // 1 / alpha, the thesis's Table A-1 column
};
// window: the filtered acceleration from impact over the analysis window.
PiaResult run_pia(const std::vector<double>& window, double fs_hz, double mass_kg);

}  // namespace pfw::ident
