#include "ident/lm_fit.hpp"

#include <cmath>
#include <limits>

namespace pfw::ident {

Eigen::VectorXd ResidualModel::lower_bounds() const {
  return Eigen::VectorXd::Constant(num_params(), -std::numeric_limits<double>::infinity());
}
Eigen::VectorXd ResidualModel::upper_bounds() const {
  return Eigen::VectorXd::Constant(num_params(), std::numeric_limits<double>::infinity());
}
Eigen::VectorXd ResidualModel::typical_scale() const { return Eigen::VectorXd::Ones(num_params()); }

double sum_squares(const ResidualModel& model, const Eigen::VectorXd& p) {
  Eigen::VectorXd r(model.num_residuals());
  model.residuals(p, r);
  return r.squaredNorm();
}

Eigen::MatrixXd numeric_jacobian(const ResidualModel& model, const Eigen::VectorXd& p) {
  const Eigen::Index m = model.num_residuals(), n = p.size();
  Eigen::MatrixXd J(m, n);
  const Eigen::VectorXd lo = model.lower_bounds(), hi = model.upper_bounds(), scale = model.typical_scale();
  Eigen::VectorXd rp(m), rm(m);
  for (Eigen::Index j = 0; j < n; ++j) {
    // Central differences, step cbrt(eps) ~ 6e-6 relative: balances truncation
    // (h^2) and round-off (eps/h) errors (Nocedal & Wright, Sec. 8.1).
    const double h = 6e-6 * std::max(std::abs(p[j]), scale[j]);
    Eigen::VectorXd pp = p, pm = p;
    pp[j] = std::min(p[j] + h, hi[j]);
    pm[j] = std::max(p[j] - h, lo[j]);
    model.residuals(pp, rp);
    model.residuals(pm, rm);
    J.col(j) = (rp - rm) / (pp[j] - pm[j]);
  }
  return J;
}

namespace {
Eigen::MatrixXd jac(const ResidualModel& model, const Eigen::VectorXd& p) {
  Eigen::MatrixXd J(model.num_residuals(), p.size());
  if (!model.jacobian(p, J)) J = numeric_jacobian(model, p);
  return J;
}
Eigen::VectorXd clip(Eigen::VectorXd p, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  return p.cwiseMax(lo).cwiseMin(hi);
}
}  // namespace

FitResult lm_fit(const ResidualModel& model, Eigen::VectorXd p0, const LmOptions& opt) {
  const Eigen::VectorXd lo = model.lower_bounds(), hi = model.upper_bounds();
  FitResult res;
  Eigen::VectorXd p = clip(std::move(p0), lo, hi);
  Eigen::VectorXd r(model.num_residuals());
  model.residuals(p, r);
  double sse = r.squaredNorm();
  double lambda = opt.initial_lambda;
  for (int it = 0; it < opt.max_iterations; ++it) {
    res.iterations = it + 1;
    const Eigen::MatrixXd J = jac(model, p);
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool improved = false;
    // Marquardt's scaling: damp each parameter by its own curvature, so the
    // step does not depend on the parameters' units.
    Eigen::VectorXd d = A.diagonal().cwiseMax(1e-30);
    for (int tries = 0; tries < 30 && !improved; ++tries) {
      Eigen::MatrixXd Ad = A;
      Ad.diagonal() += lambda * d;
      const Eigen::VectorXd step = Ad.ldlt().solve(-g);
      const Eigen::VectorXd pn = clip(p + step, lo, hi);
      Eigen::VectorXd rn(r.size());
      model.residuals(pn, rn);
      const double ssen = rn.squaredNorm();
      if (std::isfinite(ssen) && ssen <= sse) {
        const double change = sse - ssen;
        p = pn;
        r = rn;
        sse = ssen;
        lambda = std::max(lambda / 10.0, 1e-12);
        improved = true;
        if (change <= opt.rel_tolerance * std::max(sse, std::numeric_limits<double>::min())) res.converged = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) {
      res.converged = true;  // no downhill step at any damping: a minimum to working precision
      break;
    }
    if (res.converged) break;
  }
  res.p = p;
  res.sse = sse;
  res.dof = int(r.size() - p.size());
  const Eigen::MatrixXd J = jac(model, p);
  const Eigen::MatrixXd A = J.transpose() * J;
  // Pseudo-inverse by eigen-decomposition: a parameter the data do not
  // constrain gets an infinite sigma instead of a garbage one.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
  const Eigen::VectorXd ev = es.eigenvalues();
  const double tol = ev.cwiseAbs().maxCoeff() * 1e-14 * double(p.size());
  Eigen::VectorXd inv(ev.size());
  bool singular = false;
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    if (ev[i] > tol) inv[i] = 1.0 / ev[i];
    else { inv[i] = 0.0; singular = true; }
  }
  const double s2 = res.dof > 0 ? sse / res.dof : std::numeric_limits<double>::quiet_NaN();
  res.covariance = s2 * es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
  res.sigma = res.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  if (singular) res.sigma.setConstant(std::numeric_limits<double>::infinity());
  return res;
}

FilteredSegmentModel::FilteredSegmentModel(signal::Sos sos, std::vector<double> raw_segment)
    : sos_(std::move(sos)), target_(signal::sosfiltfilt(sos_, raw_segment)) {}

void FilteredSegmentModel::residuals(const Eigen::VectorXd& p, Eigen::VectorXd& r) const {
  std::vector<double> s;
  signal(p, s);
  const auto f = signal::sosfiltfilt(sos_, s);
  r.resize(Eigen::Index(f.size()));
  for (std::size_t i = 0; i < f.size(); ++i) r[Eigen::Index(i)] = f[i] - target_[i];
}

}  // namespace pfw::ident
