#pragma once
// The fitting machinery every model of the diagnosis shares: LM from several
// starts, the residual statistics of a fit, and the refinement of its impact
// sample.
#include <Eigen/Dense>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "diagnose/diagnose.hpp"
#include "diagnose/models.hpp"
#include "diagnose/segment.hpp"
#include "ident/lm_fit.hpp"

namespace pfw::diagnose {

struct Fitted {
  ModelFit fit;
  Eigen::VectorXd p;
  int variant = 0;  // which of a candidate's variants (rotation_locked: order - 1)
};

// Builds a model on a (shifted) segment.
using ModelFactory = std::function<std::unique_ptr<SegmentModel>(const Segment&)>;

// What fit_best needs to decide whether to refine the impact sample.
struct Refine {
  double sse0 = 0, n_eff = 0;  // the baseline's fitted SSE and effective count
  int extra = 1;               // extra parameters over the baseline
  double alpha = 1e-4;         // above 1: always refined
  ModelFactory factory;
};

// 80 iterations and 1e-9: the decision compares sums of squares to ~1e-3;
// every fit in the synthetic sweep converged well inside this.
ident::LmOptions diagnosis_lm_options();

// Residual statistics over the fitted and held-out samples of the segment;
// sse_fit and sse_heldout receive the two sums of squares.
ResidualStats residual_stats(const Segment& seg, const std::vector<double>& res, const DiagnoseOptions& opt,
                             double& sse_fit, double& sse_heldout);

// The fit record of model at p: sums of squares, residual statistics, AICc.
Fitted evaluate(const SegmentModel& model, const Eigen::VectorXd& p, const std::string& name,
                const DiagnoseOptions& opt, bool converged);

// LM from each start; the lowest fitted SSE wins. With `refine`, a fit that
// is significant against the baseline is refitted with the impact 1-3 samples
// either side (within the segment's allowed impacts): timefit chose the
// impact sample with the LSDOF model, and an unmodelled effect pulls that
// choice (a second mode moved it by one sample in a noiseless record, leaving
// 0.2 m/s^2 of misfit at the kink; by 6-10 samples in noisy ones, which
// second_mode and contact_loss handle with starts of their own).
Fitted fit_best(const SegmentModel& model, const std::vector<Eigen::VectorXd>& starts, const std::string& name,
                const DiagnoseOptions& opt, const Refine* refine = nullptr);

}  // namespace pfw::diagnose
