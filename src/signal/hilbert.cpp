#include "signal/hilbert.hpp"

#include <unsupported/Eigen/FFT>

namespace pfw::signal {

std::vector<std::complex<double>> analytic_signal(const std::vector<double>& x) {
  const std::size_t n = x.size();
  if (n == 0) return {};
  std::vector<std::complex<double>> in(x.begin(), x.end()), spec, out;
  Eigen::FFT<double> fft;
  fft.fwd(spec, in);
  // h[k]: 1 at DC (and Nyquist for even n), 2 for 0 < k < n/2, 0 above.
  for (std::size_t k = 1; k < n; ++k) {
    if (2 * k < n) spec[k] *= 2.0;
    else if (2 * k > n) spec[k] = 0.0;
  }
  fft.inv(out, spec);  // Eigen's inverse is scaled by 1/n
  return out;
}

std::vector<double> hilbert_envelope(const std::vector<double>& x) {
  const auto z = analytic_signal(x);
  std::vector<double> e(z.size());
  for (std::size_t i = 0; i < z.size(); ++i) e[i] = std::abs(z[i]);
  return e;
}

}  // namespace pfw::signal
