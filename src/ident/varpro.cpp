#include "ident/varpro.hpp"

#include <cmath>

#include "common/units.hpp"

namespace pfw::ident {

double log_grid_hz(double fmax_hz, int j, int n) { return std::exp(std::log(fmax_hz) * j / (n - 1)); }

void decaying_mode_basis(double fn_hz, double zeta, std::size_t n, std::size_t n0, double dt_s,
                         std::vector<double>& cos_part, std::vector<double>& sin_part) {
  const double wn = units::kTwoPi * fn_hz, wd = wn * std::sqrt(1 - zeta * zeta), s = zeta * wn;
  cos_part.assign(n, 0.0);
  sin_part.assign(n, 0.0);
  for (std::size_t i = n0; i < n; ++i) {
    const double t = double(i - n0) * dt_s;
    const double e = std::exp(-s * t);
    cos_part[i] = e * std::cos(wd * t);
    sin_part[i] = e * std::sin(wd * t);
  }
}

std::vector<double> minus_filtered(const signal::Sos& sos, const std::vector<double>& target,
                                   const std::vector<double>& fixed) {
  const auto fixed_f = signal::sosfiltfilt(sos, fixed);
  std::vector<double> y(target.size());
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = target[i] - fixed_f[i];
  return y;
}

Projection project_filtered(const std::vector<const std::vector<double>*>& filtered_basis,
                            const std::vector<double>& y, const std::vector<std::size_t>& rows) {
  const std::size_t n = rows.empty() ? y.size() : rows.size();
  Eigen::MatrixXd X(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(filtered_basis.size()));
  Eigen::VectorXd Y(static_cast<Eigen::Index>(n));
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t i = rows.empty() ? j : rows[j];
    for (std::size_t k = 0; k < filtered_basis.size(); ++k)
      X(Eigen::Index(j), Eigen::Index(k)) = (*filtered_basis[k])[i];
    Y[Eigen::Index(j)] = y[i];
  }
  Projection p;
  p.coef = X.colPivHouseholderQr().solve(Y);
  p.sse = (X * p.coef - Y).squaredNorm();
  return p;
}

}  // namespace pfw::ident
