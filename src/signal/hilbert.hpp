#pragma once
// Envelope by the Hilbert transform: the analytic signal built in the frequency
// domain, as scipy.signal.hilbert does (Marple 1999, "Computing the discrete-time
// analytic signal via FFT", IEEE Trans. Signal Processing 47(9)).
#include <complex>
#include <vector>

namespace pfw::signal {

// x + i H{x}: FFT of length N = x.size() (no padding), keep DC and (N even)
// Nyquist, double the positive frequencies, zero the negative ones, inverse FFT.
// The DFT treats x as one period of a periodic signal, so a record that ends
// far from where it starts (a decaying transient does) gets a jump at the wrap
// and the envelope is distorted over the first and last few periods.
std::vector<std::complex<double>> analytic_signal(const std::vector<double>& x);
// |analytic_signal(x)|.
std::vector<double> hilbert_envelope(const std::vector<double>& x);

}  // namespace pfw::signal
