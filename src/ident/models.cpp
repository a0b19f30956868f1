#include "ident/models.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace pfw::ident {

void ExpDecayModel::residuals(const Eigen::VectorXd& p, Eigen::VectorXd& r) const {
  r.resize(Eigen::Index(t_.size()));
  for (std::size_t i = 0; i < t_.size(); ++i) r[Eigen::Index(i)] = (p[0] * std::exp(-p[1] * t_[i]) - y_[i]) / y_[i];
}

bool ExpDecayModel::jacobian(const Eigen::VectorXd& p, Eigen::MatrixXd& J) const {
  J.resize(Eigen::Index(t_.size()), 2);
  for (std::size_t i = 0; i < t_.size(); ++i) {
    const double e = std::exp(-p[1] * t_[i]);
    J(Eigen::Index(i), 0) = e / y_[i];
    J(Eigen::Index(i), 1) = -p[0] * t_[i] * e / y_[i];
  }
  return true;
}

double lsdof_drop_accel(double t_s, double fn_hz, double zeta, double amplitude, double phase_rad, double offset) {
  const double wn = 2.0 * std::numbers::pi * fn_hz;
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  return amplitude * std::exp(-zeta * wn * t_s) * std::cos(wd * t_s + phase_rad) + offset;
}

LsdofDropModel::LsdofDropModel(signal::Sos sos, std::vector<double> raw_segment, std::size_t n_pre, double pre_level_mps2,
                               double dt_s, double fs_hz)
    : FilteredSegmentModel(std::move(sos), raw_segment),
      n_(raw_segment.size()), n_pre_(n_pre), pre_level_(pre_level_mps2), dt_(dt_s), fs_(fs_hz) {}

Eigen::VectorXd LsdofDropModel::lower_bounds() const {
  Eigen::VectorXd lo(5);
  // fn > 0; zeta in the underdamped range the model describes (zeta -> 1
  // makes wd -> 0 and the model degenerate).
  lo << 1e-3, 1e-4, -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
      -std::numeric_limits<double>::infinity();
  return lo;
}
Eigen::VectorXd LsdofDropModel::upper_bounds() const {
  Eigen::VectorXd hi(5);
  hi << 0.5 * fs_, 0.999, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
      std::numeric_limits<double>::infinity();
  return hi;
}
Eigen::VectorXd LsdofDropModel::typical_scale() const {
  Eigen::VectorXd s(5);
  s << 1.0, 0.01, 1.0, 0.1, 0.1;
  return s;
}

void LsdofDropModel::signal(const Eigen::VectorXd& p, std::vector<double>& out) const {
  out.resize(n_);
  for (std::size_t i = 0; i < n_pre_; ++i) out[i] = pre_level_;
  for (std::size_t i = n_pre_; i < n_; ++i)
    out[i] = lsdof_drop_accel(double(i - n_pre_) * dt_, p[0], p[1], p[2], p[3], p[4]);
}

}  // namespace pfw::ident
