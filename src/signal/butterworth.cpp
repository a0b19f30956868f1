#include "signal/butterworth.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/units.hpp"

namespace pfw::signal {

Sos butter_lowpass(int order, double cutoff_hz, double fs_hz) {
  if (order < 1 || order > 20) throw std::invalid_argument("Butterworth order must be 1..20");
  if (!(fs_hz > 0.0) || !(cutoff_hz > 0.0) || !(cutoff_hz < 0.5 * fs_hz))
    throw std::invalid_argument("Butterworth cutoff must lie in (0, fs/2)");
  const double k2 = 2.0 * fs_hz;
  const double wa = k2 * std::tan(units::kPi * cutoff_hz / fs_hz);  // prewarped analog cutoff, rad/s
  Sos sos;
  // Upper-half-plane poles of the normalised prototype, k = 0 .. order/2 - 1.
  for (int k = 0; k < order / 2; ++k) {
    const double theta = units::kPi * (2.0 * k + 1.0 + order) / (2.0 * order);
    const std::complex<double> s = wa * std::polar(1.0, theta);
    const std::complex<double> z = (k2 + s) / (k2 - s);
    const double a1 = -2.0 * z.real();
    const double a2 = std::norm(z);
    const double g = (1.0 + a1 + a2) / 4.0;  // unit DC gain: H(1) = g*4 / (1 + a1 + a2)
    sos.push_back({g, 2.0 * g, g, a1, a2});
  }
  if (order % 2 == 1) {
    const double zr = (k2 - wa) / (k2 + wa);
    const double g = (1.0 - zr) / 2.0;
    sos.push_back({g, g, 0.0, -zr, 0.0});
  }
  return sos;
}

std::complex<double> sos_response(const Sos& sos, double f_hz, double fs_hz) {
  const std::complex<double> zi = std::polar(1.0, -units::kTwoPi * f_hz / fs_hz);  // z^-1
  std::complex<double> h = 1.0;
  for (const auto& q : sos)
    h *= (q.b0 + q.b1 * zi + q.b2 * zi * zi) / (1.0 + q.a1 * zi + q.a2 * zi * zi);
  return h;
}

double butter_magnitude_analytic(int order, double cutoff_hz, double fs_hz, double f_hz) {
  const double r = std::tan(units::kPi * f_hz / fs_hz) / std::tan(units::kPi * cutoff_hz / fs_hz);
  return 1.0 / std::sqrt(1.0 + std::pow(r, 2.0 * order));
}

// Steady-state section states for a unit step input (scipy.signal.sosfilt_zi):
// each section has unit DC gain, so its input and output are both 1 in steady
// state, and the DF-II-T states follow from y = x = 1.
std::vector<double> sos_unit_step_states(const Sos& sos) {
  std::vector<double> s(2 * sos.size());
  double in = 1.0;  // steady input of section j: product of the DC gains before it
  for (std::size_t j = 0; j < sos.size(); ++j) {
    const auto& q = sos[j];
    const double out = in * (q.b0 + q.b1 + q.b2) / (1.0 + q.a1 + q.a2);
    const double s2 = q.b2 * in - q.a2 * out;  // s2 = b2 x - a2 y
    s[2 * j] = q.b1 * in - q.a1 * out + s2;    // s1 = b1 x - a1 y + s2
    s[2 * j + 1] = s2;
    in = out;
  }
  return s;
}

double sosfilt_sample(const Sos& sos, double x, std::vector<double>& state) {
  double u = x;
  for (std::size_t j = 0; j < sos.size(); ++j) {
    const auto& q = sos[j];
    double& s1 = state[2 * j];
    double& s2 = state[2 * j + 1];
    const double y = q.b0 * u + s1;
    s1 = q.b1 * u - q.a1 * y + s2;
    s2 = q.b2 * u - q.a2 * y;
    u = y;
  }
  return u;
}

namespace {

// Filters in place with per-section DF-II-transposed states s (2 per section).
void run(const Sos& sos, std::vector<double>& x, std::vector<double>& s) {
  for (double& v : x) v = sosfilt_sample(sos, v, s);
}

}  // namespace

std::vector<double> sosfilt(const Sos& sos, const std::vector<double>& x) {
  std::vector<double> y = x;
  std::vector<double> s(2 * sos.size(), 0.0);
  run(sos, y, s);
  return y;
}

int sosfiltfilt_padlen(const Sos& sos) {
  // scipy.signal.sosfiltfilt: ntaps = 2 n + 1, less the number of sections
  // that are first order in both numerator and denominator (b2 = a2 = 0).
  int nb = 0, na = 0;
  for (const auto& q : sos) {
    nb += q.b2 == 0.0;
    na += q.a2 == 0.0;
  }
  return 3 * (2 * int(sos.size()) + 1 - std::min(nb, na));
}

std::vector<double> sosfiltfilt(const Sos& sos, const std::vector<double>& x) {
  const std::size_t n = x.size();
  if (n == 0) return {};
  const std::size_t pad = std::min<std::size_t>(std::size_t(sosfiltfilt_padlen(sos)), n - 1);
  // Odd extension about each end: 2 x[0] - x[pad..1], x, 2 x[n-1] - x[n-2..n-1-pad].
  std::vector<double> e;
  e.reserve(n + 2 * pad);
  for (std::size_t i = pad; i >= 1; --i) e.push_back(2.0 * x[0] - x[i]);
  e.insert(e.end(), x.begin(), x.end());
  for (std::size_t i = 1; i <= pad; ++i) e.push_back(2.0 * x[n - 1] - x[n - 1 - i]);
  const auto zi = sos_unit_step_states(sos);
  auto s = zi;
  for (double& v : s) v *= e.front();
  run(sos, e, s);
  std::reverse(e.begin(), e.end());
  s = zi;
  for (double& v : s) v *= e.front();
  run(sos, e, s);
  std::reverse(e.begin(), e.end());
  return std::vector<double>(e.begin() + std::ptrdiff_t(pad), e.begin() + std::ptrdiff_t(pad + n));
}

}  // namespace pfw::signal
