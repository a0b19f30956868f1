#include "signal/spectrum.hpp"

#include <cmath>
#include <complex>
#include <stdexcept>
#include <unsupported/Eigen/FFT>

namespace pfw::signal {

Spectrum amplitude_spectrum(const std::vector<double>& x, double fs_hz, int pad_factor) {
  const std::size_t n = x.size();
  if (n < 2) throw std::invalid_argument("spectrum needs at least 2 samples");
  std::size_t nfft = 1;
  while (nfft < std::size_t(pad_factor) * n) nfft *= 2;
  std::vector<std::complex<double>> in(nfft, 0.0), out;
  for (std::size_t i = 0; i < n; ++i) in[i] = x[i];
  Eigen::FFT<double> fft;
  fft.fwd(out, in);
  Spectrum s;
  const std::size_t nh = nfft / 2 + 1;
  s.f_hz.resize(nh);
  s.amplitude.resize(nh);
  for (std::size_t k = 0; k < nh; ++k) {
    s.f_hz[k] = double(k) * fs_hz / double(nfft);
    s.amplitude[k] = std::abs(out[k]) / fs_hz;
  }
  return s;
}

Peak highest_peak(const Spectrum& s, double f_min_hz) {
  std::size_t best = s.f_hz.size();
  for (std::size_t k = 0; k < s.f_hz.size(); ++k) {
    if (s.f_hz[k] < f_min_hz) continue;
    if (best == s.f_hz.size() || s.amplitude[k] > s.amplitude[best]) best = k;
  }
  if (best == s.f_hz.size()) throw std::invalid_argument("no spectral bin above f_min");
  Peak p{s.f_hz[best], s.amplitude[best], best};
  if (best > 0 && best + 1 < s.f_hz.size() && s.amplitude[best - 1] > 0 && s.amplitude[best + 1] > 0) {
    const double a = std::log(s.amplitude[best - 1]);
    const double b = std::log(s.amplitude[best]);
    const double c = std::log(s.amplitude[best + 1]);
    const double den = a - 2.0 * b + c;
    if (den < 0.0) {
      const double delta = 0.5 * (a - c) / den;  // in bins, |delta| <= 1/2 at a maximum
      p.f_hz = s.f_hz[best] + delta * (s.f_hz[1] - s.f_hz[0]);
    }
  }
  return p;
}

}  // namespace pfw::signal
