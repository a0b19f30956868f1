// The diagnosis: the baseline and every candidate of the catalogue fitted to
// each record, then the decision (significance, held-out gain, AICc) over
// the pooled records.
#include "diagnose/diagnose.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "common/input_error.hpp"
#include "diagnose/candidate.hpp"
#include "diagnose/fitting.hpp"
#include "diagnose/models.hpp"
#include "diagnose/segment.hpp"
#include "ident/stats.hpp"

namespace pfw::diagnose {
namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

Eigen::VectorXd baseline_start(const ident::IdentResult& id) {
  Eigen::VectorXd p(5);
  const auto& t = id.timefit;
  p << t.params.fn_hz, t.params.zeta, t.amplitude_mps2, t.phase_rad, t.offset_mps2;
  return p;
}

void add_derived(ModelFit& f, const ident::IdentResult& id) {
  // k and c of the LSDOF part, as identify reports them.
  double fn = 0, zeta = 0;
  for (const auto& [k, v] : f.parameters) {
    if (k == "fn_hz") fn = v;
    if (k == "zeta") zeta = v;
  }
  const auto lp = ident::lsdof_from_fn_zeta(fn, zeta, id.mass_kg);
  f.parameters.emplace_back("fd_hz", lp.fd_hz);
  f.parameters.emplace_back("k_N_per_m", lp.k_N_per_m);
  f.parameters.emplace_back("c_Ns_per_m", lp.c_Ns_per_m);
}

// The baseline, with its impact sample refined on the fitted samples like
// every candidate's (timefit chose it on noisy data over the whole segment;
// one sample off leaves ~0.5 m/s^2 of misfit at the kink, which a candidate
// allowed to move its impact would otherwise win as spurious "significance").
// Returns the segment with the baseline's impact, which the candidates start from.
Segment fit_baseline(const PreparedRecord& pr, const DiagnoseOptions& opt, Fitted& base) {
  LsdofModel m(pr.seg);
  Refine r{std::numeric_limits<double>::max(), 1.0, 1, 2.0,  // alpha 2: always refined
           [](const Segment& sg) { return std::make_unique<LsdofModel>(sg); }};
  base = fit_best(m, {baseline_start(pr.ident)}, "lsdof", opt, &r);
  return shifted(pr.seg, base.fit.impact_shift);
}

// One candidate on the baseline's segment; its impact_shift counted from
// timefit's impact, as the baseline's.
Fitted fit_candidate(const Candidate& c, const CandidateInput& in) {
  Fitted f;
  if (std::string why = c.not_applicable(in); !why.empty()) {
    f.fit.name = c.name();
    f.fit.applicable = false;
    f.fit.note = std::move(why);
  } else {
    f = c.fit(in);
  }
  f.fit.impact_shift += in.base.fit.impact_shift;
  return f;
}

std::vector<Fitted> fit_all(const PreparedRecord& pr, const DiagnoseOptions& opt, Fitted& base) {
  const Segment s = fit_baseline(pr, opt, base);
  const CandidateInput in{s, base, pr.ident, opt};
  std::vector<Fitted> c;
  for (const Candidate* cand : catalogue()) c.push_back(fit_candidate(*cand, in));
  add_derived(base.fit, pr.ident);
  for (auto& f : c)
    if (f.fit.applicable) add_derived(f.fit, pr.ident);
  return c;
}

}  // namespace

const std::vector<std::string>& candidate_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Candidate* c : catalogue()) n.push_back(c->name());
    return n;
  }();
  return names;
}

bool is_candidate(const std::string& name) { return find_candidate(name) != nullptr; }

std::string model_names_text() {
  std::string t = "lsdof";
  const auto& names = candidate_names();
  for (std::size_t i = 0; i < names.size(); ++i) t += (i + 1 < names.size() ? ", " : " or ") + names[i];
  return t;
}

void DiagnoseOptions::validate() const {
  ident.validate();
  if (!(block_s > 0.0) || !std::isfinite(block_s))
    throw InputError("", "--block", num(block_s), "must be a positive number of seconds");
  if (block_s * 4 > ident.window_s)
    throw InputError("", "--block", num(block_s), "must be at most a quarter of the window (" + num(ident.window_s) + " s)");
  if (max_order < 1) throw InputError("", "max_order", std::to_string(max_order), "must be at least 1");
}

Diagnosis diagnose(const std::vector<ident::Record>& records, const DiagnoseOptions& opt) {
  opt.validate();
  if (records.empty()) throw InputError("", "RECORD", "", "at least one record is needed");
  Diagnosis d;
  d.pooled = records.size() > 1;
  // Pooling needs one condition: same rpm and fill_pct (as text, as recorded).
  auto cond = [](const ident::Record& r) {
    auto get = [&r](const char* k) {
      const auto it = r.metadata.find(k);
      return it == r.metadata.end() ? std::string("?") : it->second;
    };
    return "rpm=" + get("rpm") + " fill_pct=" + get("fill_pct");
  };
  const std::string c0 = cond(records.front());
  for (const auto& r : records)
    if (cond(r) != c0)
      throw InputError(r.source_file, "metadata", cond(r),
                       "records pooled in one diagnosis must share one condition (" + c0 +
                           "); diagnose different conditions separately");
  if (d.pooled) d.condition = c0;

  std::vector<std::vector<Fitted>> all;
  std::vector<Fitted> bases;
  double q_lb = 0, noise2 = 0, n_noise = 0;
  int lags = 0;
  for (const auto& rec : records) {
    const PreparedRecord pr = prepare(rec, opt, true);
    Fitted base;
    auto cands = fit_all(pr, opt, base);
    RecordDiagnosis rd;
    rd.file = rec.source_file;
    rd.ident = pr.ident;
    rd.noise_floor_mps2 = pr.noise_floor_mps2 > 0 ? pr.noise_floor_mps2 : base.fit.residual.heldout_rms_mps2;
    noise2 += rd.noise_floor_mps2 * rd.noise_floor_mps2 * base.fit.n_heldout;
    n_noise += base.fit.n_heldout;
    rd.baseline = base.fit;
    for (const auto& c : cands) rd.candidates.push_back(c.fit);
    q_lb += base.fit.residual.ljung_box_q;
    lags += base.fit.residual.ljung_box_lags;
    d.records.push_back(std::move(rd));
    bases.push_back(std::move(base));
    all.push_back(std::move(cands));
  }
  const double noise_floor = std::sqrt(noise2 / std::max(1.0, n_noise));
  // Pooled baseline: Ljung-Box statistics add (independent records).
  d.baseline_pooled = d.records.front().baseline.residual;
  if (d.pooled) {
    double s_fit = 0, s_ho = 0, n_f = 0, n_h = 0;
    for (const auto& b : bases) {
      s_fit += b.fit.sse_fit;
      s_ho += b.fit.sse_heldout;
      n_f += b.fit.n_fit;
      n_h += b.fit.n_heldout;
    }
    d.baseline_pooled.rms_mps2 = std::sqrt(s_fit / n_f);
    d.baseline_pooled.heldout_rms_mps2 = std::sqrt(s_ho / n_h);
    d.baseline_pooled.ljung_box_q = q_lb;
    d.baseline_pooled.ljung_box_lags = lags;
    d.baseline_pooled.ljung_box_p = ident::chi2_sf(q_lb, lags);
  }
  d.baseline_white = d.baseline_pooled.ljung_box_p >= opt.white_alpha;

  const auto& table = catalogue();
  bool any_significant = false;
  for (std::size_t j = 0; j < table.size(); ++j) {
    CandidateVerdict v;
    v.name = table[j]->name();
    double T = 0, sse0_ho = 0, sse1_ho = 0, n_ho = 0, daicc = 0;
    int q = 0;
    // A candidate with variants, pooled: the variant with the least summed fitted SSE.
    const ModelFit& first = all.front()[j].fit;
    const bool variants = first.applicable && !first.variant_sse_fit.empty();
    std::size_t variant = 0;
    if (variants) {
      std::size_t nv = first.variant_sse_fit.size();
      for (const auto& a : all) nv = std::min(nv, a[j].fit.variant_sse_fit.size());
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < nv; ++k) {
        double sum = 0;
        for (const auto& a : all) sum += a[j].fit.variant_sse_fit[k];
        if (sum < best) {
          best = sum;
          variant = k;
        }
      }
    }
    for (std::size_t r = 0; r < all.size(); ++r) {
      const auto& f = all[r][j].fit;
      const auto& b = bases[r].fit;
      if (!f.applicable) {
        v.applicable = false;
        break;
      }
      double s1 = f.sse_fit, h1 = f.sse_heldout;
      if (variants) {
        s1 = f.variant_sse_fit[variant];
        h1 = f.variant_sse_heldout[variant];
      }
      T += b.n_eff * std::log(b.sse_fit / std::max(s1, std::numeric_limits<double>::min()));
      q += table[j]->extra_params();
      sse0_ho += b.sse_heldout;
      sse1_ho += h1;
      n_ho += b.n_heldout;
      daicc += ident::aicc(s1, f.n_fit, f.n_eff, f.num_params) - b.aicc;
    }
    if (v.applicable) {
      v.lr_statistic = std::max(0.0, T);
      v.extra_params = q;
      v.p_value = ident::chi2_sf(v.lr_statistic, q);
      if (variants)  // the best of several variants: Bonferroni
        v.p_value = std::min(1.0, v.p_value * double(first.variant_sse_fit.size()));
      v.heldout_rms_mps2 = std::sqrt(sse1_ho / std::max(1.0, n_ho));
      v.gain = 1.0 - std::sqrt(sse1_ho / std::max(sse0_ho, std::numeric_limits<double>::min()));
      v.delta_aicc = daicc;
      bool plausible = true;
      for (const auto& a : all) plausible = plausible && a[j].fit.plausible;
      v.significant = plausible && v.p_value < opt.alpha && v.gain >= opt.min_gain && v.delta_aicc < 0;
      v.explains = v.significant && (v.heldout_rms_mps2 <= opt.explain_ratio * noise_floor ||
                                     v.heldout_rms_mps2 <= opt.explain_rel * d.baseline_pooled.heldout_rms_mps2);
      any_significant = any_significant || v.significant;
    }
    d.verdicts.push_back(v);
  }
  std::vector<const CandidateVerdict*> named;
  for (const auto& v : d.verdicts)
    if (v.significant && v.explains) named.push_back(&v);
  // Most supported first: the lowest information criterion (delta AICc).
  std::stable_sort(named.begin(), named.end(),
                   [](const CandidateVerdict* a, const CandidateVerdict* b) { return a->delta_aicc < b->delta_aicc; });
  for (const auto* v : named) d.significant_causes.push_back(v->name);
  if (!named.empty()) {
    d.named_cause = named.front()->name;
    d.gain = named.front()->gain;
  } else {
    d.named_cause = (!d.baseline_white || any_significant) ? "unexplained" : "none";
    d.gain = 0.0;
  }
  return d;
}

ModelFit fit_model(const ident::Record& record, const std::string& name, const DiagnoseOptions& opt) {
  opt.validate();
  const Candidate* cand = find_candidate(name);
  if (name != "lsdof" && !cand) throw InputError("", "--model", name, "must be " + model_names_text());
  const PreparedRecord pr = prepare(record, opt, false);
  Fitted base;
  const Segment s = fit_baseline(pr, opt, base);
  Fitted f = cand ? fit_candidate(*cand, CandidateInput{s, base, pr.ident, opt}) : base;
  if (!f.fit.applicable)
    throw InputError(record.source_file, "--model", name, "not applicable to this record: " + f.fit.note);
  add_derived(f.fit, pr.ident);
  return f.fit;
}

}  // namespace pfw::diagnose
