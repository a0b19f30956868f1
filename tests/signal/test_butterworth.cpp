// Butterworth design and zero-phase filtering.
#include <gtest/gtest.h>

#include <cmath>

#include "common/units.hpp"
#include "signal/butterworth.hpp"

using namespace pfw::signal;
using pfw::units::kTwoPi;

TEST(Butterworth, MagnitudeMatchesAnalytic) {
  for (int order : {1, 2, 3, 5, 8, 12}) {
    for (double fc : {5.0, 28.0, 100.0}) {
      const Sos sos = butter_lowpass(order, fc, 500.0);
      EXPECT_EQ(int(sos.size()), (order + 1) / 2);
      for (double f = 0.0; f < 250.0; f += 0.5) {
        const double h = std::abs(sos_response(sos, f, 500.0));
        const double ha = butter_magnitude_analytic(order, fc, 500.0, f);
        // 1e-9 absolute: round-off of a 6-section cascade is ~1e-14; the
        // bound leaves room for the high-order poles near z = 1.
        EXPECT_NEAR(h, ha, 1e-9) << "order " << order << " fc " << fc << " f " << f;
      }
      EXPECT_NEAR(std::abs(sos_response(sos, fc, 500.0)), std::sqrt(0.5), 1e-12);  // -3 dB at fc
    }
  }
}

TEST(Butterworth, DefaultPassesBelow25RemovesFrom33) {
  const Sos sos = butter_lowpass(kDefaultOrder, kDefaultCutoffHz, 500.0);
  auto db2 = [&](double f) { return 20 * std::log10(std::norm(sos_response(sos, f, 500.0))); };  // forward-backward
  EXPECT_GT(db2(25.0), -0.6);   // 0.53 dB loss at 25 Hz (butterworth.hpp)
  EXPECT_LT(db2(33.0), -35.0);  // 35 dB at 33 Hz
  EXPECT_LT(db2(35.0), -47.0);  // 48 dB at the 35 Hz engine line
  EXPECT_LT(db2(70.0), -100.0);
}

TEST(Butterworth, ZeroPhaseOnSine) {
  const double fs = 500.0, f = 10.0;
  const Sos sos = butter_lowpass(kDefaultOrder, kDefaultCutoffHz, fs);
  std::vector<double> x(2000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(kTwoPi * f * double(i) / fs);
  const auto y = sosfiltfilt(sos, x);
  // Away from the ends (0.5 s each side, many filter time constants), the
  // output is the input times |H|^2 with no shift.
  const double g2 = std::norm(sos_response(sos, f, fs));
  double num = 0, den = 0;
  for (std::size_t i = 250; i < 1750; ++i) {
    EXPECT_NEAR(y[i], g2 * x[i], 1e-6);
    const double c = std::cos(kTwoPi * f * double(i) / fs);
    num += y[i] * c;
    den += y[i] * x[i];
  }
  EXPECT_NEAR(std::atan2(num, den), 0.0, 1e-6);  // phase of the output against the sine
}

TEST(Butterworth, ForwardOnlyHasPhaseShift) {
  // The same sine through the causal filter lags: the test above would see it.
  const double fs = 500.0, f = 10.0;
  const Sos sos = butter_lowpass(kDefaultOrder, kDefaultCutoffHz, fs);
  std::vector<double> x(2000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(kTwoPi * f * double(i) / fs);
  const auto y = sosfilt(sos, x);
  double maxdiff = 0;
  for (std::size_t i = 500; i < 1500; ++i) maxdiff = std::max(maxdiff, std::abs(y[i] - x[i]));
  EXPECT_GT(maxdiff, 0.1);
}

TEST(Butterworth, RejectsBadDesign) {
  EXPECT_THROW(butter_lowpass(0, 28, 500), std::invalid_argument);
  EXPECT_THROW(butter_lowpass(4, 250, 500), std::invalid_argument);
  EXPECT_THROW(butter_lowpass(4, -1, 500), std::invalid_argument);
}
