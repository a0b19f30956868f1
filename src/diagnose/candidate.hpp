#pragma once
// A candidate effect of the diagnosis's catalogue: one physical effect the
// LSDOF model misses, as an extended model with its starts, its fit, its
// signature statistic and its plausibility. Each candidate is one file under
// src/diagnose/candidates/ and one row of the table in catalogue.cpp
// (docs/diagnosis.md, "Adding a candidate").
#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

#include "diagnose/diagnose.hpp"
#include "diagnose/fitting.hpp"
#include "diagnose/models.hpp"
#include "diagnose/segment.hpp"
#include "ident/identify.hpp"

namespace pfw::diagnose {

// What a candidate's fit starts from: the baseline fitted on its own impact.
struct CandidateInput {
  const Segment& seg;  // the baseline's segment (its impact sample)
  const Fitted& base;  // the baseline's fit on seg
  const ident::IdentResult& ident;
  const DiagnoseOptions& opt;
};

class Candidate {
public:
  virtual ~Candidate() = default;
  virtual std::string name() const = 0;
  // Parameters the effect adds to the baseline: the degrees of freedom of its
  // likelihood-ratio statistic.
  virtual int extra_params() const = 0;
  // Of those, the ones fitted outside the model's parameter vector (the
  // registry's test checks the rest against the model).
  virtual int params_outside_model() const { return 0; }
  // Why the effect cannot apply to this record; empty when it can.
  virtual std::string not_applicable(const CandidateInput&) const { return {}; }
  // Variants fitted on every record, the best kept (rotation_locked: the
  // rotation orders); the decision pools the variant with the least summed
  // fitted SSE and corrects its p-value for the number tried. 0: one model,
  // no variants.
  virtual int num_variants(const CandidateInput&) const { return 0; }
  // The extended model of variant v on segment s (a shifted one when the
  // impact is refined).
  virtual std::unique_ptr<SegmentModel> model(const Segment& s, const CandidateInput& in, int v) const = 0;
  // LM starts of variant v on segment s.
  virtual std::vector<Eigen::VectorXd> starts(const Segment& s, const CandidateInput& in, int v) const = 0;
  // Whether the impact sample is refined after every fit, not only after a
  // significant one.
  virtual bool always_refine_impact() const { return false; }
  // The fit on in.seg, then describe(): the model from its starts, its impact
  // refined (fit_best); with variants, each from its starts and the best
  // refitted with its impact refined. impact_shift counted from in.seg's impact.
  virtual Fitted fit(const CandidateInput& in) const;
  // Sets the fit's signature statistic (a physical reading of the effect,
  // units in its name), derived parameters and plausibility (an implausible
  // fit cannot be significant; note says why).
  virtual void describe(Fitted& f, const CandidateInput& in) const = 0;

protected:
  // fit_best of variant v on segment s, its impact refined as refine() says.
  Fitted fit_on(const Segment& s, const CandidateInput& in, int v) const;
  Refine refine(const CandidateInput& in, int v) const;
};

// The catalogue: every candidate once, in the order reported (catalogue.cpp).
const std::vector<const Candidate*>& catalogue();
// The candidate of that name, or nullptr.
const Candidate* find_candidate(const std::string& name);

}  // namespace pfw::diagnose
