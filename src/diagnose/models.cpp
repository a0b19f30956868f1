#include "diagnose/models.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/units.hpp"
#include "signal/butterworth.hpp"

namespace pfw::diagnose {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// RK4 steps per sample: at 500 Hz and fn <= 25 Hz, wn h <= 0.16, where RK4's
// relative phase error is (wn h)^4 / 120 ~ 5e-6 per radian (far below the
// noise); the friction regularisation (candidates/dry_friction.cpp) needs
// h a_f / v_eps < 2.8 for stability (a_f 2 m/s^2, v_eps 2e-3 m/s: 1.0).
constexpr int kSubsteps = 2;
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
  const double wn = units::kTwoPi * fn_hz, s = zeta * wn, wd = wn * std::sqrt(std::max(0.0, 1 - zeta * zeta));
  const double a0 = amplitude * std::cos(phase);
  const double da0 = -amplitude * (s * std::cos(phase) + wd * std::sin(phase));
  v0 = -(da0 + 2 * s * a0) / (wn * wn);
  x0 = -(a0 + 2 * s * v0) / (wn * wn);
}

OdeScales ode_scales(const Eigen::VectorXd& b) {
  OdeScales sc;
  lsdof_initial_state(b[0], b[1], b[2], b[3], sc.x0_m, sc.v0_mps);
  const double wn = units::kTwoPi * b[0];
  sc.x_ref_m = std::max(std::hypot(sc.x0_m, sc.v0_mps / wn), 1e-6);
  sc.v_ref_mps = std::max(std::hypot(sc.v0_mps, wn * sc.x0_m), 1e-6);
  return sc;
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

Eigen::VectorXd extended(const Eigen::VectorXd& base, std::initializer_list<double> more) {
  Eigen::VectorXd v(base.size() + Eigen::Index(more.size()));
  v.head(base.size()) = base;
  Eigen::Index i = base.size();
  for (double m : more) v[i++] = m;
  return v;
}
std::vector<std::string> extended(std::vector<std::string> base, std::initializer_list<const char*> more) {
  for (const char* m : more) base.emplace_back(m);
  return base;
}

void LsdofModel::signal(const Eigen::VectorXd& p, std::vector<double>& out) const {
  fill_pre(out);
  ident::LsdofResponse::after_impact(p, seg_.n_pre, seg_.dt_s, out);
}

// ---- the drop ODE ----

std::vector<std::string> OdeModel::state_param_names() { return {"fn_hz", "zeta", "x0_m", "v0_mps", "offset_mps2"}; }
Eigen::VectorXd OdeModel::state_lower_bounds() const {
  Eigen::VectorXd lo(5);
  lo << 0.3, 0.0, -kInf, -kInf, -kInf;
  return lo;
}
Eigen::VectorXd OdeModel::state_upper_bounds() const {
  Eigen::VectorXd hi(5);
  hi << 0.45 * seg_.fs_hz, 0.999, kInf, kInf, kInf;
  return hi;
}
Eigen::VectorXd OdeModel::state_typical_scale() const {
  Eigen::VectorXd s(5);
  s << 1.0, 0.01, 0.1 * x_ref_, 0.1 * v_ref_, 0.1;
  return s;
}

void OdeModel::initial(const Eigen::VectorXd& p, double& x, double& v, double& offset) const {
  x = p[2];
  v = p[3];
  offset = p[4];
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
