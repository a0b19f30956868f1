#include "ident/pia.hpp"

#include <algorithm>
#include <cmath>

#include "signal/hilbert.hpp"
#include "ident/models.hpp"
#include "signal/spectrum.hpp"

namespace pfw::ident {

EnvelopeFit fit_envelope(const std::vector<double>& env, double dt_s) {
  const std::size_t n = env.size();
  const auto peak_it = std::max_element(env.begin(), env.end());
  const std::size_t first = std::size_t(peak_it - env.begin());
  const double floor = kEnvelopeFloorFraction * *peak_it;
  std::size_t last = first;
  while (last < n && env[last] >= floor) ++last;
  // At least 5 samples (two parameters and some redundancy), within the window.
  last = std::min(n, std::max(last, first + 5));
  std::vector<double> t, y;
  for (std::size_t i = first; i < last; ++i) {
    if (!(env[i] > 0.0)) continue;
    t.push_back(double(i) * dt_s);
    y.push_back(env[i]);
  }
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double cnt = double(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double ly = std::log(y[i]);
    sx += t[i];
    sy += ly;
    sxx += t[i] * t[i];
    sxy += t[i] * ly;
  }
  double alpha0 = 1.0, a0 = *peak_it;
  const double det = cnt * sxx - sx * sx;
  if (t.size() >= 2 && det > 0) {
    const double slope = (cnt * sxy - sx * sy) / det;
    alpha0 = std::max(-slope, 1e-3);
    a0 = std::exp((sy - slope * sx) / cnt);
  }
  ExpDecayModel model(std::move(t), std::move(y));
  Eigen::VectorXd p0(2);
  p0 << a0, alpha0;
  const FitResult fr = lm_fit(model, p0);
  EnvelopeFit ef{fr.p[0], fr.p[1], fr.sigma[0], fr.sigma[1], first, last};
  return ef;
}

PiaResult run_pia(const std::vector<double>& window, double fs_hz, double mass_kg) {
  PiaResult res;
  // Step 2: Hilbert envelope of the filtered window.
  const auto env = signal::hilbert_envelope(window);
  // Step 3: A exp(-alpha t).
  res.envelope = fit_envelope(env, 1.0 / fs_hz);
  // Step 4: omega_d = the highest spectral peak of the window. Bins below one
  // cycle per window are left out: the window cannot resolve them.
  const double window_s = double(window.size()) / fs_hz;
  const signal::Peak pk = signal::highest_peak(signal::amplitude_spectrum(window, fs_hz), 1.0 / window_s);
  // Step 5: zeta, wn, k, c.
  res.params = lsdof_from_fd_alpha(pk.f_hz, res.envelope.alpha_per_s, mass_kg);
  res.tau_s = 1.0 / res.envelope.alpha_per_s;
  return res;
}

}  // namespace pfw::ident
