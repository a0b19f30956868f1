#include "ident/lm_fit.hpp"

#include <ceres/ceres.h>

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

Eigen::VectorXd clip(Eigen::VectorXd p, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  return p.cwiseMax(lo).cwiseMin(hi);
}

// The model as Ceres's one cost block: residuals and Jacobian come from the
// model (analytic where it has one, central differences otherwise). Ceres
// evaluates the residuals at a candidate, then residuals and Jacobian again
// once the step is accepted; the last residuals and Jacobian are kept so that
// neither that repeat nor the covariance at the solution costs an evaluation.
class ModelCost final : public ceres::CostFunction {
public:
  explicit ModelCost(const ResidualModel& model) : model_(model) {
    set_num_residuals(int(model.num_residuals()));
    mutable_parameter_block_sizes()->push_back(int(model.num_params()));
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Eigen::VectorXd> p(parameters[0], model_.num_params());
    const Eigen::VectorXd& r = residuals_at(p);
    if (r.size() != num_residuals() || !r.allFinite()) return false;  // Ceres rejects the step
    Eigen::Map<Eigen::VectorXd>(residuals, num_residuals()) = r;
    if (jacobians && jacobians[0]) {
      const Eigen::MatrixXd& J = jacobian_at(p);
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          jacobians[0], num_residuals(), J.cols()) = J;
    }
    return true;
  }

  const Eigen::VectorXd& residuals_at(const Eigen::Ref<const Eigen::VectorXd>& p) const {
    if (!(p.size() == r_at_.size() && p == r_at_)) {
      r_at_ = p;
      model_.residuals(r_at_, r_);
    }
    return r_;
  }

  const Eigen::MatrixXd& jacobian_at(const Eigen::Ref<const Eigen::VectorXd>& p) const {
    if (!(p.size() == J_at_.size() && p == J_at_)) {
      J_at_ = p;
      J_.resize(model_.num_residuals(), p.size());
      if (!model_.jacobian(J_at_, J_)) J_ = numeric_jacobian(model_, J_at_);
    }
    return J_;
  }

private:
  const ResidualModel& model_;
  mutable Eigen::VectorXd r_at_, r_, J_at_;
  mutable Eigen::MatrixXd J_;
};

ceres::Solver::Options solver_options(const LmOptions& opt) {
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // A handful of parameters against ~10^3 residuals: QR of J directly.
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = opt.max_iterations;
  // The one stopping rule: a step changes the cost by less than this
  // fraction. The gradient and step-size rules are off: their absolute
  // thresholds depend on the parameters' units.
  o.function_tolerance = opt.rel_tolerance;
  o.gradient_tolerance = 0.0;
  o.parameter_tolerance = 0.0;
  // Ceres's LM damping is 1 / radius on the Jacobi-scaled normal equations.
  o.initial_trust_region_radius = 1.0 / opt.initial_lambda;
  // Bounds by projecting the step onto the box, without Ceres's projected
  // line search: that search takes the Jacobian (2 n residual evaluations by
  // central differences) at its trial points, and with it the diagnosis of
  // one record cost 1.4 times as much (docs/benchmarks.md, "Fit solver").
  o.max_num_line_search_step_size_iterations = 0;
  // Deterministic: one thread, nothing printed.
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  return o;
}

}  // namespace

FitResult lm_fit(const ResidualModel& model, Eigen::VectorXd p0, const LmOptions& opt) {
  const Eigen::VectorXd lo = model.lower_bounds(), hi = model.upper_bounds();
  FitResult res;
  Eigen::VectorXd p = clip(std::move(p0), lo, hi);
  ModelCost cost(model);
  res.dof = int(model.num_residuals() - p.size());
  if (!cost.residuals_at(p).allFinite()) {
    // No fit from here (the callers skip such a start); Ceres would also
    // stop at once, and report it on stderr through glog.
    res.p = p;
    res.sse = std::numeric_limits<double>::infinity();
    res.covariance = Eigen::MatrixXd::Constant(p.size(), p.size(), std::numeric_limits<double>::quiet_NaN());
    res.sigma = Eigen::VectorXd::Constant(p.size(), std::numeric_limits<double>::infinity());
    return res;
  }
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  problem.AddResidualBlock(&cost, nullptr, p.data());
  for (Eigen::Index j = 0; j < p.size(); ++j) {
    if (std::isfinite(lo[j])) problem.SetParameterLowerBound(p.data(), int(j), lo[j]);
    if (std::isfinite(hi[j])) problem.SetParameterUpperBound(p.data(), int(j), hi[j]);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(opt), &problem, &summary);
  res.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  res.converged = summary.termination_type == ceres::CONVERGENCE;
  res.p = p;
  res.sse = cost.residuals_at(p).squaredNorm();
  const Eigen::MatrixXd& J = cost.jacobian_at(p);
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
  const double s2 = res.dof > 0 ? res.sse / res.dof : std::numeric_limits<double>::quiet_NaN();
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
