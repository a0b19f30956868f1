#pragma once
// Digital Butterworth low-pass as cascaded second-order sections (SOS), and the
// zero-phase forward-backward filter (filtfilt) the PIA smooths records with.
#include <complex>
#include <vector>

namespace pfw::signal {

// One biquad, a0 = 1: y = b0 x + b1 x1 + b2 x2 - a1 y1 - a2 y2.
struct Biquad {
  double b0, b1, b2, a1, a2;
};
using Sos = std::vector<Biquad>;

// Defaults of the PIA filter (docs/identification.md, "Low-pass"). Order 12 at
// 28 Hz, designed at 500 Hz, loses 0.53 dB at 25 Hz and removes 35 dB at
// 33 Hz and 48 dB at 35 Hz after forward-backward filtering (magnitude squared):
// the thesis kept < 25 Hz and removed the engine lines from 33 Hz (Sec. 3.2.2).
inline constexpr int kDefaultOrder = 12;
inline constexpr double kDefaultCutoffHz = 28.0;

// Low-pass of `order` (1..20) with -3 dB (single pass) at cutoff_hz < fs/2:
// analog prototype poles, prewarped so the digital -3 dB point is exactly at
// cutoff_hz, mapped by the bilinear transform (all zeros at z = -1). Conjugate
// pole pairs make one section each; an odd order adds a first-order section.
// Each section has unit gain at DC. Throws std::invalid_argument on bad input.
Sos butter_lowpass(int order, double cutoff_hz, double fs_hz);

// Frequency response of the cascade at f_hz (single pass).
std::complex<double> sos_response(const Sos& sos, double f_hz, double fs_hz);
// Analytic single-pass magnitude of the digital Butterworth designed as above:
// 1 / sqrt(1 + (tan(pi f/fs) / tan(pi fc/fs))^(2 order)).
double butter_magnitude_analytic(int order, double cutoff_hz, double fs_hz, double f_hz);

// Causal filtering, zero initial state (direct form II transposed per section).
std::vector<double> sosfilt(const Sos& sos, const std::vector<double>& x);
// One sample of a causal stream: state holds 2 values per section (DF-II-T),
// zero to start; returns the filtered sample.
double sosfilt_sample(const Sos& sos, double x, std::vector<double>& state);
// Section states of a steady unit input (scipy.signal.sosfilt_zi): scaled by
// x, they start a stream at a steady input x with no transient.
std::vector<double> sos_unit_step_states(const Sos& sos);

// Zero-phase filter: forward, then backward, so the phase cancels and the
// magnitude is |H|^2. Edges as scipy.signal.sosfiltfilt's default: odd
// extension of padlen = 3 (2 nsections + 1) samples at each end (shortened to
// x.size() - 1 for short inputs), and each pass starts from the section states
// of a steady input equal to its first sample (scipy's sosfilt_zi scaled), so
// no start-up transient enters the record. We match scipy so that the
// cross-check in tests/ident can compare sample by sample.
std::vector<double> sosfiltfilt(const Sos& sos, const std::vector<double>& x);
int sosfiltfilt_padlen(const Sos& sos);

}  // namespace pfw::signal
