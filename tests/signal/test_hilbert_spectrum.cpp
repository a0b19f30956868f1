// Hilbert envelope and spectrum peak.
#include <gtest/gtest.h>

#include <cmath>

#include "common/units.hpp"
#include "signal/hilbert.hpp"
#include "signal/spectrum.hpp"

using namespace pfw::signal;
using pfw::units::kTwoPi;

TEST(Hilbert, EnvelopeOfPeriodicSineIsFlat) {
  // A whole number of periods: the DFT's periodic view is exact, no end effect.
  std::vector<double> x(1000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = 3.0 * std::cos(kTwoPi * 10.0 * double(i) / 1000.0 + 0.3);
  const auto z = analytic_signal(x);
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_NEAR(z[i].real(), x[i], 1e-12);
    EXPECT_NEAR(std::abs(z[i]), 3.0, 1e-12);
    EXPECT_NEAR(z[i].imag(), 3.0 * std::sin(kTwoPi * 10.0 * double(i) / 1000.0 + 0.3), 1e-12);
  }
}

TEST(Hilbert, OddLengthAndEndDistortionOfTransient) {
  std::vector<double> x(999);
  const double s = 3.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = double(i) / 500.0;
    x[i] = std::exp(-s * t) * std::cos(kTwoPi * 8.0 * t);
  }
  const auto e = hilbert_envelope(x);
  // Mid-record the envelope follows exp(-s t) to a few per cent ...
  for (std::size_t i = 300; i < 600; ++i) EXPECT_NEAR(e[i] / std::exp(-s * double(i) / 500.0), 1.0, 0.05);
  // ... while at the start, where the transient begins abruptly, it does not
  // (the end distortion the docs describe).
  EXPECT_GT(std::abs(e[0] - 1.0), 0.1);
}

TEST(Spectrum, PeakOfSineWithInterpolation) {
  std::vector<double> x(1000);
  const double f0 = 3.987;  // off the bin grid
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(kTwoPi * f0 * double(i) / 500.0);
  const auto sp = amplitude_spectrum(x, 500.0);
  EXPECT_DOUBLE_EQ(sp.f_hz[1] - sp.f_hz[0], 500.0 / 8192.0);  // 8x padding to a power of 2
  const auto pk = highest_peak(sp, 0.5);
  // 0.02 Hz, 1 % of the 1/T = 0.5 Hz resolution: the parabola through a sinc
  // main lobe (not a Gaussian) and the negative-frequency image bias it by ~0.01 Hz.
  EXPECT_NEAR(pk.f_hz, f0, 0.02);
}
