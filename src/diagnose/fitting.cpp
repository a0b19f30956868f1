#include "diagnose/fitting.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ident/stats.hpp"
#include "signal/spectrum.hpp"

namespace pfw::diagnose {

ident::LmOptions diagnosis_lm_options() {
  ident::LmOptions lm;
  lm.max_iterations = 80;
  lm.rel_tolerance = 1e-9;
  return lm;
}

ResidualStats residual_stats(const Segment& seg, const std::vector<double>& res, const DiagnoseOptions& opt,
                             double& sse_fit, double& sse_heldout) {
  ResidualStats st;
  sse_fit = 0;
  for (auto i : seg.mask) sse_fit += res[i] * res[i];
  sse_heldout = 0;
  for (auto i : seg.heldout) sse_heldout += res[i] * res[i];
  st.rms_mps2 = std::sqrt(sse_fit / double(std::max<std::size_t>(1, seg.mask.size())));
  st.heldout_rms_mps2 = seg.heldout.empty() ? 0.0 : std::sqrt(sse_heldout / double(seg.heldout.size()));
  const std::vector<double> w(res.begin() + std::ptrdiff_t(seg.n_pre),
                              res.begin() + std::ptrdiff_t(seg.n_pre + seg.n_window));
  // Decimate to the filter's bandwidth: white noise through a low-pass at fc
  // has the autocorrelation sinc(2 fc tau), zero at tau = k / (2 fc), so every
  // D-th sample, D = round(fs / (2 fc)) (9 at 500 Hz and 28 Hz), is close to
  // white. D = 8 (the floor) left lag correlations of ~0.11, which made the
  // test reject 7 % of clean records at 1e-3.
  const int D = std::max(1, int(std::lround(seg.fs_hz / (2.0 * opt.ident.cutoff_hz))));
  std::vector<double> dec;
  for (std::size_t i = 0; i < w.size(); i += std::size_t(D)) dec.push_back(w[i]);
  const auto lb = ident::ljung_box(dec, opt.ljung_box_lags);
  st.ljung_box_q = lb.q;
  st.ljung_box_p = lb.p;
  st.ljung_box_lags = lb.lags;
  st.decimation = D;
  double m = 0;
  for (double v : w) m += v;
  m /= double(w.size());
  double m2 = 0, m3 = 0;
  for (double v : w) {
    m2 += (v - m) * (v - m);
    m3 += (v - m) * (v - m) * (v - m);
  }
  m2 /= double(w.size());
  m3 /= double(w.size());
  st.mean_mps2 = m;
  st.skewness = m2 > 0 ? m3 / std::pow(m2, 1.5) : 0.0;
  const auto sp = signal::amplitude_spectrum(w, seg.fs_hz);
  const double fmin = seg.fs_hz / double(w.size());
  const auto pk = signal::highest_peak(sp, fmin);
  st.peak_hz = pk.f_hz;
  double tot = 0, near = 0;
  for (std::size_t i = 0; i < sp.f_hz.size(); ++i) {
    if (sp.f_hz[i] < fmin || sp.f_hz[i] > opt.ident.cutoff_hz) continue;
    const double pw = sp.amplitude[i] * sp.amplitude[i];
    tot += pw;
    if (std::abs(sp.f_hz[i] - pk.f_hz) <= fmin) near += pw;
  }
  st.peak_fraction = tot > 0 ? near / tot : 0.0;
  return st;
}

Fitted evaluate(const SegmentModel& model, const Eigen::VectorXd& p, const std::string& name,
                const DiagnoseOptions& opt, bool converged) {
  Fitted f;
  f.p = p;
  f.fit.name = name;
  f.fit.converged = converged;
  const auto res = model.full_residual(p);
  f.fit.residual = residual_stats(model.segment(), res, opt, f.fit.sse_fit, f.fit.sse_heldout);
  f.fit.n_fit = int(model.segment().mask.size());
  f.fit.n_heldout = int(model.segment().heldout.size());
  f.fit.n_eff = double(f.fit.n_fit) * 2.0 * opt.ident.cutoff_hz / model.segment().fs_hz;
  f.fit.num_params = int(p.size());
  f.fit.aicc = ident::aicc(f.fit.sse_fit, f.fit.n_fit, f.fit.n_eff, int(p.size()));
  const auto names = model.param_names();
  for (std::size_t i = 0; i < names.size(); ++i) f.fit.parameters.emplace_back(names[i], p[Eigen::Index(i)]);
  return f;
}

Fitted fit_best(const SegmentModel& model, const std::vector<Eigen::VectorXd>& starts, const std::string& name,
                const DiagnoseOptions& opt, const Refine* refine) {
  const ident::LmOptions lm = diagnosis_lm_options();
  ident::FitResult best;
  best.sse = std::numeric_limits<double>::infinity();
  for (const auto& p0 : starts) {
    auto fr = ident::lm_fit(model, p0, lm);
    if (std::isfinite(fr.sse) && fr.sse < best.sse) best = std::move(fr);
  }
  if (!std::isfinite(best.sse)) {
    best.p = starts.front();
    best.converged = false;
  }
  Fitted f = evaluate(model, best.p, name, opt, best.converged);
  if (!refine || !refine->factory) return f;
  const double T = refine->n_eff * std::log(refine->sse0 / std::max(f.fit.sse_fit, 1e-300));
  if (!(ident::chi2_sf(T, refine->extra) < refine->alpha)) return f;
  const Segment& s = model.segment();
  const Eigen::VectorXd p_first = f.p;  // every shift from the first fit: independent of the order tried
  for (int d : {-1, 1, -2, 2, -3, 3}) {
    if (!impact_allowed(s, d)) continue;
    const Segment s2 = shifted(s, d);
    const auto m2 = refine->factory(s2);
    auto fr = ident::lm_fit(*m2, p_first, lm);
    if (std::isfinite(fr.sse) && fr.sse < f.fit.sse_fit) {
      f = evaluate(*m2, fr.p, name, opt, fr.converged);
      f.fit.impact_shift = d;
    }
  }
  return f;
}

}  // namespace pfw::diagnose
