#include "diagnose/candidate.hpp"

namespace pfw::diagnose {

Refine Candidate::refine(const CandidateInput& in, int v) const {
  return Refine{in.base.fit.sse_fit, in.base.fit.n_eff, extra_params(), always_refine_impact() ? 2.0 : in.opt.alpha,
                [this, &in, v](const Segment& sg) { return model(sg, in, v); }};
}

Fitted Candidate::fit_on(const Segment& s, const CandidateInput& in, int v) const {
  const auto m = model(s, in, v);
  const Refine r = refine(in, v);
  Fitted f = fit_best(*m, starts(s, in, v), name(), in.opt, &r);
  f.variant = v;
  return f;
}

Fitted Candidate::fit(const CandidateInput& in) const {
  const int nv = num_variants(in);
  if (nv == 0) {
    Fitted f = fit_on(in.seg, in, 0);
    describe(f, in);
    return f;
  }
  // Every variant fitted as it starts; the best (the last of equal SSE) is
  // refitted from the best fit with its impact refined.
  Fitted best;
  bool have = false;
  std::vector<double> sse_fit, sse_heldout;
  for (int v = 0; v < nv; ++v) {
    const auto m = model(in.seg, in, v);
    Fitted f = fit_best(*m, starts(in.seg, in, v), name(), in.opt);
    sse_fit.push_back(f.fit.sse_fit);
    sse_heldout.push_back(f.fit.sse_heldout);
    if (!have || f.fit.sse_fit < best.fit.sse_fit) {
      best = std::move(f);
      have = true;
    }
  }
  int v_best = 0;
  for (std::size_t k = 0; k < sse_fit.size(); ++k)
    if (sse_fit[k] == best.fit.sse_fit) v_best = int(k);
  const auto m = model(in.seg, in, v_best);
  const Refine r = refine(in, v_best);
  Fitted f = fit_best(*m, {best.p}, name(), in.opt, &r);
  f.variant = v_best;
  sse_fit[std::size_t(v_best)] = f.fit.sse_fit;
  sse_heldout[std::size_t(v_best)] = f.fit.sse_heldout;
  f.fit.variant_sse_fit = std::move(sse_fit);
  f.fit.variant_sse_heldout = std::move(sse_heldout);
  describe(f, in);
  return f;
}

}  // namespace pfw::diagnose
