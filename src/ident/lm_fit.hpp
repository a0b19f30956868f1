#pragma once
// Fit machinery shared by every identification model: a model is a residual
// functor (parameters -> residual vector); lm_fit minimises the sum of squares
// by Ceres Solver's Levenberg-Marquardt (bounded, single-threaded) and returns
// the parameter covariance. New models (the
// later "diagnose" stage) subclass ResidualModel, or FilteredSegmentModel when
// they are compared with a filtered record, and reuse lm_fit unchanged.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "signal/butterworth.hpp"

namespace pfw::ident {

class ResidualModel {
public:
  virtual ~ResidualModel() = default;
  virtual std::vector<std::string> param_names() const = 0;
  virtual Eigen::Index num_residuals() const = 0;
  virtual void residuals(const Eigen::VectorXd& p, Eigen::VectorXd& r) const = 0;
  // Analytic Jacobian d r / d p (num_residuals x num_params); return false
  // (the default) to have lm_fit difference numerically.
  virtual bool jacobian(const Eigen::VectorXd& /*p*/, Eigen::MatrixXd& /*J*/) const { return false; }
  // Box bounds; a step that leaves the box is projected back onto it.
  virtual Eigen::VectorXd lower_bounds() const;
  virtual Eigen::VectorXd upper_bounds() const;
  // Typical magnitude of each parameter: sets the numeric-difference steps.
  virtual Eigen::VectorXd typical_scale() const;
  Eigen::Index num_params() const { return Eigen::Index(param_names().size()); }
};

struct LmOptions {
  int max_iterations = 200;  // LM steps tried, accepted or not
  // Stop when a step changes the sum of squares by less than this fraction
  // (1e-12: well below any statistical significance, well above round-off).
  double rel_tolerance = 1e-12;
  double initial_lambda = 1e-3;  // Marquardt (1963)'s customary start
};

struct FitResult {
  Eigen::VectorXd p;
  Eigen::MatrixXd covariance;  // s^2 (J^T J)^-1 at p, s^2 = sse / dof
  Eigen::VectorXd sigma;       // sqrt(diag(covariance)), 1-sigma
  double sse = 0.0;
  int dof = 0;
  int iterations = 0;  // LM steps tried (accepted and rejected)
  bool converged = false;
};

// Sum of squares of r(p).
double sum_squares(const ResidualModel& model, const Eigen::VectorXd& p);
Eigen::MatrixXd numeric_jacobian(const ResidualModel& model, const Eigen::VectorXd& p);
FitResult lm_fit(const ResidualModel& model, Eigen::VectorXd p0, const LmOptions& opt = {});

// A model compared with a filtered record segment: the model's raw signal is
// passed through the same zero-phase filter as the data, so the filter's
// smoothing of the impact and its end effects appear on both sides alike
// (filtfilt is linear: residual = filtfilt(model - data)).
class FilteredSegmentModel : public ResidualModel {
public:
  FilteredSegmentModel(signal::Sos sos, std::vector<double> raw_segment);
  Eigen::Index num_residuals() const override { return Eigen::Index(target_.size()); }
  void residuals(const Eigen::VectorXd& p, Eigen::VectorXd& r) const override;
  // The unfiltered model over the segment (same length as the raw segment).
  virtual void signal(const Eigen::VectorXd& p, std::vector<double>& out) const = 0;
  const std::vector<double>& filtered_target() const { return target_; }
  const signal::Sos& sos() const { return sos_; }

private:
  signal::Sos sos_;
  std::vector<double> target_;  // filtfilt(raw segment)
};

}  // namespace pfw::ident
