#include "ident/models.hpp"

#include <cmath>
#include <limits>

#include "common/units.hpp"

namespace pfw::ident {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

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
  const double wn = units::kTwoPi * fn_hz;
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  return amplitude * std::exp(-zeta * wn * t_s) * std::cos(wd * t_s + phase_rad) + offset;
}

LsdofDropModel::LsdofDropModel(signal::Sos sos, std::vector<double> raw_segment, std::size_t n_pre,
                               double pre_level_mps2, double dt_s, double fs_hz)
    : FilteredSegmentModel(std::move(sos), raw_segment),
      n_(raw_segment.size()), n_pre_(n_pre), pre_level_(pre_level_mps2), dt_(dt_s), fs_(fs_hz) {}

Eigen::VectorXd LsdofResponse::lower_bounds() const {
  Eigen::VectorXd lo(5);
  lo << fn_min_hz, 1e-4, -kInf, -kInf, -kInf;
  return lo;
}
Eigen::VectorXd LsdofResponse::upper_bounds() const {
  Eigen::VectorXd hi(5);
  hi << fn_max_hz, 0.999, kInf, kInf, kInf;
  return hi;
}
Eigen::VectorXd LsdofResponse::typical_scale() {
  Eigen::VectorXd s(5);
  s << 1.0, 0.01, 1.0, 0.1, 0.1;
  return s;
}
void LsdofResponse::after_impact(const Eigen::VectorXd& p, std::size_t n0, double dt_s, std::vector<double>& out) {
  for (std::size_t i = n0; i < out.size(); ++i)
    out[i] = lsdof_drop_accel(double(i - n0) * dt_s, p[0], p[1], p[2], p[3], p[4]);
}

void LsdofDropModel::signal(const Eigen::VectorXd& p, std::vector<double>& out) const {
  out.resize(n_);
  for (std::size_t i = 0; i < n_pre_; ++i) out[i] = pre_level_;
  LsdofResponse::after_impact(p, n_pre_, dt_, out);
}

}  // namespace pfw::ident
