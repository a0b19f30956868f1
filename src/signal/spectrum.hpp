#pragma once
// Amplitude spectrum of a window and its highest peak: the PIA's omega_d.
#include <vector>

namespace pfw::signal {

struct Spectrum {
  std::vector<double> f_hz;       // 0 .. fs/2 on the padded grid
  std::vector<double> amplitude;  // |X(f)| * dt (the Fourier-transform scale)
};

// Rectangular window (no taper): the record starts at impact and its first,
// largest cycles carry the mode; a Hann taper would weight them down and move
// the peak. The mean is not removed: the drop's acceleration integrates to
// the velocity change, and subtracting the mean adds a window-long step whose
// sinc ripple (zeros every 1/T) moved the peak by up to 7 % in a probe at
// zeta 0.3; the peak search starts above DC instead (highest_peak). Zero-padded
// to the power of two >= pad_factor * n (default 8: bin spacing fs/(8 n), so
// 0.0625 Hz for a 2 s window at 500 Hz), which samples the continuous spectrum
// of the finite window finely; padding adds no resolution.
Spectrum amplitude_spectrum(const std::vector<double>& x, double fs_hz, int pad_factor = 8);

struct Peak {
  double f_hz;       // interpolated peak frequency
  double amplitude;  // amplitude at the highest bin
  std::size_t bin;   // index of the highest bin
};

// The highest bin with f >= f_min_hz (f_min_hz keeps the DC neighbourhood out:
// identify() uses 1 / window length, the lowest frequency a window resolves),
// refined by a parabola through the log amplitudes of it and its two
// neighbours (Smith, "Spectral Audio Signal Processing", quadratic
// interpolation of spectral peaks; exact for a Gaussian peak, and with 8x
// padding its bias is a small fraction of a bin).
Peak highest_peak(const Spectrum& s, double f_min_hz);

}  // namespace pfw::signal
