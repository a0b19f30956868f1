#include "diagnose/models.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace pfw::diagnose {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// RK4 steps per sample: at 500 Hz and fn <= 25 Hz, wn h <= 0.16, where RK4's
// relative phase error is (wn h)^4 / 120 ~ 5e-6 per radian (far below the
// noise); the friction regularisation (below) needs h a_f / v_eps < 2.8 for
// stability (a_f 2 m/s^2, v_eps 2e-3 m/s: 1.0).
constexpr int kSubsteps = 2;
// Coulomb friction regularised as v / sqrt(v^2 + v_eps^2) (a smooth sign
// without a transcendental call: the fit evaluates it ~10^7 times), v_eps =
// 1e-3 of the impact-velocity scale: sticks to within 0.1 % of the motion's speed.
constexpr double kFrictionEps = 1e-3;
}  // namespace

void SegmentModel::residuals(const Eigen::VectorXd& p, Eigen::VectorXd& r) const {
  const auto full = full_residual(p);
  r.resize(Eigen::Index(seg_.mask.size()));
  for (std::size_t j = 0; j < seg_.mask.size(); ++j) r[Eigen::Index(j)] = full[seg_.mask[j]];
}

std::vector<double> SegmentModel::full_residual(const Eigen::VectorXd& p) const {
  std::vector<double> s;
  signal(p, s);
  auto f = signal::sosfiltfilt(seg_.sos, s);
  for (std::size_t i = 0; i < f.size(); ++i) f[i] -= seg_.filtered[i];
  return f;
}

void SegmentModel::fill_pre(std::vector<double>& out) const {
  out.assign(seg_.raw.size(), seg_.pre_level_mps2);
  for (std::size_t i = 0; i < std::min(seg_.n_fall, out.size()); ++i) out[i] = seg_.hold_level_mps2;
}

void lsdof_initial_state(double fn_hz, double zeta, double amplitude, double phase, double& x0, double& v0) {
  const double wn = kTwoPi * fn_hz, s = zeta * wn, wd = wn * std::sqrt(std::max(0.0, 1 - zeta * zeta));
  const double a0 = amplitude * std::cos(phase);
  const double da0 = -amplitude * (s * std::cos(phase) + wd * std::sin(phase));
  v0 = -(da0 + 2 * s * a0) / (wn * wn);
  x0 = -(a0 + 2 * s * v0) / (wn * wn);
}

std::vector<std::string> HeldParams::param_names() const {
  const auto all = m_.param_names();
  std::vector<std::string> out;
  for (auto i : free_) out.push_back(all[std::size_t(i)]);
  return out;
}
Eigen::VectorXd HeldParams::expand(const Eigen::VectorXd& q) const {
  Eigen::VectorXd p = full_;
  for (std::size_t j = 0; j < free_.size(); ++j) p[free_[j]] = q[Eigen::Index(j)];
  return p;
}
Eigen::VectorXd HeldParams::pick(const Eigen::VectorXd& p) const {
  Eigen::VectorXd q(Eigen::Index(free_.size()));
  for (std::size_t j = 0; j < free_.size(); ++j) q[Eigen::Index(j)] = p[free_[j]];
  return q;
}

// ---- LSDOF and its additive extensions ----

Eigen::VectorXd LsdofModel::lower_bounds() const {
  Eigen::VectorXd lo(5);
  lo << 0.3, 1e-4, -kInf, -kInf, -kInf;
  return lo;
}
Eigen::VectorXd LsdofModel::upper_bounds() const {
  Eigen::VectorXd hi(5);
  hi << 0.45 * seg_.fs_hz, 0.999, kInf, kInf, kInf;
  return hi;
}
Eigen::VectorXd LsdofModel::typical_scale() const {
  Eigen::VectorXd s(5);
  s << 1.0, 0.01, 1.0, 0.1, 0.1;
  return s;
}
void LsdofModel::signal(const Eigen::VectorXd& p, std::vector<double>& out) const {
  const std::size_t n = seg_.raw.size();
  fill_pre(out);
  const double wn = kTwoPi * p[0], wd = wn * std::sqrt(1 - p[1] * p[1]), s = p[1] * wn;
  for (std::size_t i = seg_.n_pre; i < n; ++i) {
    const double t = double(i - seg_.n_pre) * seg_.dt_s;
    out[i] = p[2] * std::exp(-s * t) * std::cos(wd * t + p[3]) + p[4];
  }
}

namespace {
Eigen::VectorXd extend(const Eigen::VectorXd& base, std::initializer_list<double> more) {
  Eigen::VectorXd v(base.size() + Eigen::Index(more.size()));
  v.head(base.size()) = base;
  Eigen::Index i = base.size();
  for (double m : more) v[i++] = m;
  return v;
}
}  // namespace

namespace {
std::vector<std::string> extend_names(std::vector<std::string> base, std::initializer_list<const char*> more) {
  for (const char* m : more) base.emplace_back(m);
  return base;
}
}  // namespace

std::vector<std::string> RotationLockedModel::param_names() const {
  return extend_names(LsdofModel::param_names(), {"line_cos_mps2", "line_sin_mps2"});
}
std::vector<std::string> SecondModeModel::param_names() const {
  return extend_names(LsdofModel::param_names(), {"fn2_hz", "zeta2", "amplitude2_mps2", "phase2_rad"});
}

Eigen::VectorXd RotationLockedModel::lower_bounds() const { return extend(LsdofModel::lower_bounds(), {-kInf, -kInf}); }
Eigen::VectorXd RotationLockedModel::upper_bounds() const { return extend(LsdofModel::upper_bounds(), {kInf, kInf}); }
Eigen::VectorXd RotationLockedModel::typical_scale() const { return extend(LsdofModel::typical_scale(), {0.1, 0.1}); }

double RotationLockedModel::angle(std::size_t i) const {
  if (seg_.wheel_angle_rad) return (*seg_.wheel_angle_rad)[i];
  return kTwoPi * seg_.rotation_hz * double(i) * seg_.dt_s;
}

void RotationLockedModel::signal(const Eigen::VectorXd& p, std::vector<double>& out) const {
  LsdofModel::signal(p.head(5), out);
  for (std::size_t i = seg_.n_pre; i < out.size(); ++i) {
    const double th = order_ * angle(i);
    out[i] += p[5] * std::cos(th) + p[6] * std::sin(th);
  }
}

Eigen::VectorXd SecondModeModel::lower_bounds() const {
  return extend(LsdofModel::lower_bounds(), {0.3, 1e-3, -kInf, -kInf});
}
Eigen::VectorXd SecondModeModel::upper_bounds() const {
  return extend(LsdofModel::upper_bounds(), {0.45 * seg_.fs_hz, 0.9, kInf, kInf});
}
Eigen::VectorXd SecondModeModel::typical_scale() const {
  return extend(LsdofModel::typical_scale(), {1.0, 0.01, 1.0, 0.1});
}
void SecondModeModel::signal(const Eigen::VectorXd& p, std::vector<double>& out) const {
  LsdofModel::signal(p.head(5), out);
  const double wn = kTwoPi * p[5], wd = wn * std::sqrt(1 - p[6] * p[6]), s = p[6] * wn;
  for (std::size_t i = seg_.n_pre; i < out.size(); ++i) {
    const double t = double(i - seg_.n_pre) * seg_.dt_s;
    out[i] += p[7] * std::exp(-s * t) * std::cos(wd * t + p[8]);
  }
}

// ---- ODE models ----

std::vector<std::string> OdeModel::param_names() const {
  if (kind_ == Kind::stiffness)
    return {"fn_hz", "zeta", "x0_m", "v0_mps", "offset_mps2", "quadratic_coef", "cubic_coef"};
  if (kind_ == Kind::contact) return {"fn_hz", "zeta", "v0_mps", "offset_mps2", "release_mps2"};
  return {"fn_hz", "zeta", "x0_m", "v0_mps", "offset_mps2", "friction_mps2"};
}
Eigen::VectorXd OdeModel::lower_bounds() const {
  if (kind_ == Kind::contact) {
    Eigen::VectorXd lo(5);
    lo << 0.3, 0.0, -kInf, -kInf, 0.1 * seg_.gravity_mps2;
    return lo;
  }
  Eigen::VectorXd lo(kind_ == Kind::stiffness ? 7 : 6);
  lo.head(5) << 0.3, 0.0, -kInf, -kInf, -kInf;
  // Polynomial coefficients within +-2 at the reference amplitude: beyond that
  // the restoring force changes sign inside the motion (no longer a spring).
  if (kind_ == Kind::stiffness) lo.tail(2) << -2.0, -2.0;
  else lo[5] = kind_ == Kind::friction ? 0.0 : 0.1 * seg_.gravity_mps2;
  return lo;
}
Eigen::VectorXd OdeModel::upper_bounds() const {
  if (kind_ == Kind::contact) {
    Eigen::VectorXd hi(5);
    hi << 0.45 * seg_.fs_hz, 0.999, kInf, kInf, kInf;
    return hi;
  }
  Eigen::VectorXd hi(kind_ == Kind::stiffness ? 7 : 6);
  hi.head(5) << 0.45 * seg_.fs_hz, 0.999, kInf, kInf, kInf;
  if (kind_ == Kind::stiffness) hi.tail(2) << 2.0, 2.0;
  else hi[5] = kInf;
  return hi;
}
Eigen::VectorXd OdeModel::typical_scale() const {
  if (kind_ == Kind::contact) {
    Eigen::VectorXd s(5);
    s << 1.0, 0.01, 0.1 * v_ref_, 0.1, 0.1;
    return s;
  }
  Eigen::VectorXd s(kind_ == Kind::stiffness ? 7 : 6);
  s.head(5) << 1.0, 0.01, 0.1 * x_ref_, 0.1 * v_ref_, 0.1;
  if (kind_ == Kind::stiffness) s.tail(2) << 0.01, 0.01;
  else s[5] = 0.1;
  return s;
}

void OdeModel::initial(const Eigen::VectorXd& p, double& x, double& v, double& offset) const {
  if (kind_ == Kind::contact) {
    // The impact is the touch-down: the spring is unloaded, x0 = g_r / wn^2
    // above the equilibrium; fixing it (not fitting x0) keeps the bounce
    // sequence tied to the physics and the sum of squares far less rough.
    const double wn = kTwoPi * p[0];
    x = p[4] / (wn * wn);
    v = p[2];
    offset = p[3];
    return;
  }
  x = p[2];
  v = p[3];
  offset = p[4];
}

double OdeModel::accel(const Eigen::VectorXd& p, double x, double v) const {
  const double wn = kTwoPi * p[0], wn2 = wn * wn, c = 2 * p[1] * wn;
  switch (kind_) {
    case Kind::stiffness: {
      const double u = x / x_ref_;
      return -wn2 * x * (1.0 + p[5] * u + p[6] * u * u) - c * v;
    }
    case Kind::friction:
    {
      const double e = kFrictionEps * v_ref_;
      return -wn2 * x - c * v - p[5] * v / std::sqrt(v * v + e * e);
    }
    case Kind::contact: {
      const double gr = p[4];
      if (x >= gr / wn2) return -gr;  // above the touch-down point: free flight
      return std::max(-gr, -wn2 * x - c * v);  // the pad pushes, never pulls
    }
  }
  return 0.0;
}

// Classical RK4 over one sample interval in kSubsteps steps.
void OdeModel::advance_one_sample(const Eigen::VectorXd& p, double& x, double& v) const {
  const double h = seg_.dt_s / kSubsteps;
  for (int k = 0; k < kSubsteps; ++k) {
    const double a1 = accel(p, x, v);
    const double x2 = x + 0.5 * h * v, v2 = v + 0.5 * h * a1;
    const double a2 = accel(p, x2, v2);
    const double x3 = x + 0.5 * h * v2, v3 = v + 0.5 * h * a2;
    const double a3 = accel(p, x3, v3);
    const double x4 = x + h * v3, v4 = v + h * a3;
    const double a4 = accel(p, x4, v4);
    x += h / 6 * (v + 2 * v2 + 2 * v3 + v4);
    v += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
  }
}

void OdeModel::signal(const Eigen::VectorXd& p, std::vector<double>& out) const {
  const std::size_t n = seg_.raw.size();
  fill_pre(out);
  double x = 0, v = 0, off = 0;
  initial(p, x, v, off);
  for (std::size_t i = seg_.n_pre; i < n; ++i) {
    out[i] = accel(p, x, v) + off;
    advance_one_sample(p, x, v);
  }
}

double OdeModel::stop_time_s(const Eigen::VectorXd& p) const {
  const std::size_t n = seg_.raw.size();
  double x = 0, v = 0, off = 0, last_moving = 0.0;
  initial(p, x, v, off);
  for (std::size_t i = seg_.n_pre; i < std::min(n, seg_.n_pre + seg_.n_window); ++i) {
    if (std::abs(v) > 0.01 * v_ref_) last_moving = double(i - seg_.n_pre) * seg_.dt_s;
    advance_one_sample(p, x, v);
  }
  const double end = double(seg_.n_window - 1) * seg_.dt_s;
  return last_moving < end - 0.1 ? last_moving : -1.0;
}

}  // namespace pfw::diagnose
