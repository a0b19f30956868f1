#include "diagnose/diagnose.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "common/input_error.hpp"
#include "diagnose/models.hpp"
#include "signal/spectrum.hpp"

namespace pfw::diagnose {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Pre-impact part of the segment, as timefit (0.1 s of the free fall).
constexpr double kPreImpactS = 0.1;
// The segment starts this long before the release where the record has a
// hold: the model then carries the hold -> free-fall step, whose ringing
// through the order-12 filter (pole time constant ~45 ms) still reaches
// 0.1 m/s^2 at the impact after a 0.176 s fall. And it is compared with the
// whole record's filtered signal: filtering only the segment put the engine
// lines' edge transients (0.3 m/s^2 rms) into the first 0.1 s after impact.
constexpr double kBeforeReleaseS = 0.1;
// Fitted samples before impact: 20 ms, the filter's pre-echo of the kink.
constexpr double kPreMaskS = 0.02;
// Margin kept from the release and the impact when the noise floor is read
// off the filtered hold or free fall: the order-12 filter's response to the
// 0 -> -g step rings for ~30 ms on either side (zero phase).
constexpr double kNoiseMarginS = 0.1;  // 0.05 s left 0.05 m/s^2 of ringing in a noiseless record
// Samples modelled but not counted at both ends of the segment: filtfilt's
// end effects on the record's engine lines (2 m/s^2 at 35 Hz) reach ~0.1 m/s^2
// over the last ~40 samples, twice the filtered noise; the model has no
// lines, so they would count as misfit. 0.1 s after the window (where the
// record has it) and the first half of the pre-impact part are left out.
constexpr double kTailS = 0.1;
// Impact samples a model may choose, about the detected impact (the first
// sample that leaves the free-fall band, late on a slow rise): timefit's own
// search range (24 ms before, 3 samples after) widened by the 3 samples of
// the refinement on either side.
constexpr double kImpactBeforeS = 0.03;
constexpr long kImpactAfter = 6;

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// ---- statistics ----

// Regularised upper incomplete gamma Q(a, x) (series below a + 1, Lentz's
// continued fraction above; Numerical Recipes 3rd ed., Sec. 6.2).
double gamma_q(double a, double x) {
  if (x <= 0) return 1.0;
  const double lg = std::lgamma(a);
  if (x < a + 1) {
    double sum = 1.0 / a, del = sum, ap = a;
    for (int n = 0; n < 1000; ++n) {
      ap += 1;
      del *= x / ap;
      sum += del;
      if (std::abs(del) < std::abs(sum) * 1e-15) break;
    }
    return std::max(0.0, 1.0 - sum * std::exp(-x + a * std::log(x) - lg));
  }
  const double tiny = 1e-300;
  double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1) < 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - lg) * h;
}

struct Fitted {
  ModelFit fit;
  Eigen::VectorXd p;
};

// Builds a candidate's model on a (shifted) segment.
using Factory = std::function<std::unique_ptr<SegmentModel>(const Segment&)>;
// What fit_best needs to decide whether to refine the impact sample.
struct Refine {
  double sse0 = 0, n_eff = 0;  // the baseline's fitted SSE and effective count
  int extra = 1;               // extra parameters over the baseline
  double alpha = 1e-4;
  Factory factory;
};

double aicc(double sse, int n_fit, double n_eff, int k) {
  const double ms = std::max(sse / double(n_fit), std::numeric_limits<double>::min());
  const double denom = std::max(1.0, n_eff - k - 1);
  return n_eff * std::log(ms) + 2.0 * k + 2.0 * k * (k + 1) / denom;
}

ResidualStats residual_stats(const Segment& seg, const std::vector<double>& res, const DiagnoseOptions& opt,
                             double& sse_fit, double& sse_ho) {
  ResidualStats st;
  sse_fit = 0;
  for (auto i : seg.mask) sse_fit += res[i] * res[i];
  sse_ho = 0;
  for (auto i : seg.heldout) sse_ho += res[i] * res[i];
  st.rms_mps2 = std::sqrt(sse_fit / double(std::max<std::size_t>(1, seg.mask.size())));
  st.heldout_rms_mps2 = seg.heldout.empty() ? 0.0 : std::sqrt(sse_ho / double(seg.heldout.size()));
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
  const auto lb = ljung_box(dec, opt.ljung_box_lags);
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
  f.fit.aicc = aicc(f.fit.sse_fit, f.fit.n_fit, f.fit.n_eff, int(p.size()));
  const auto names = model.param_names();
  for (std::size_t i = 0; i < names.size(); ++i) f.fit.parameters.emplace_back(names[i], p[Eigen::Index(i)]);
  return f;
}

int extra_params(const std::string& name);
double chi2_sf_local(double x, double dof);

// The segment with the model's impact moved by d samples; the fitted and
// held-out samples stay the same, so sums of squares stay comparable.
Segment shifted(const Segment& s, int d) {
  Segment o = s;
  o.n_pre = std::size_t(long(s.n_pre) + d);
  o.n_window = std::size_t(long(s.n_window) - d);
  return o;
}

// LM from each start; the lowest fitted SSE wins. With `refine`, a fit that
// is significant against the baseline is refitted with the impact 1-3 samples
// either side (within the segment's allowed impacts): timefit chose the
// impact sample with the LSDOF model, and an unmodelled effect pulls that
// choice (a second mode moved it by one sample in a noiseless record, leaving
// 0.2 m/s^2 of misfit at the kink; by 6-10 samples in noisy ones, which
// second_mode and contact_loss handle with starts of their own).
Fitted fit_best(const SegmentModel& model, const std::vector<Eigen::VectorXd>& starts, const std::string& name,
                const DiagnoseOptions& opt, const Refine* refine = nullptr) {
  // 80 iterations and 1e-9: the decision compares sums of squares to ~1e-3;
  // every fit in the synthetic sweep converged well inside this.
  ident::LmOptions lm;
  lm.max_iterations = 80;
  lm.rel_tolerance = 1e-9;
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
  if (!(chi2_sf_local(T, refine->extra) < refine->alpha)) return f;
  const Segment& s = model.segment();
  auto allowed = [&s](int d) {
    const long i = long(s.n_pre) + d;
    return i >= long(s.impact_lo) && i <= long(s.impact_hi) && i > long(s.n_fall) + 1;
  };
  const Eigen::VectorXd p_first = f.p;  // every shift from the first fit: independent of the order tried
  for (int d : {-1, 1, -2, 2, -3, 3}) {
    if (!allowed(d)) continue;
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

// ---- the segment ----

struct Prepared {
  ident::IdentResult ident;
  Segment seg;
  double noise_floor = 0;
};

Prepared prepare(const ident::Record& rec, const DiagnoseOptions& opt, bool heldout) {
  Prepared pr;
  ident::IdentTrace trace;
  pr.ident = ident::identify(rec, opt.ident, &trace);
  const auto& id = pr.ident;
  const std::size_t impact = id.timefit.impact_index;
  const std::size_t fall = id.impact.fall_start;
  const auto before = std::size_t(std::lround(kBeforeReleaseS * id.fs_hz));
  const std::size_t first = fall > before ? fall - before : 0;
  const std::size_t last = std::min(rec.size(), impact + id.window_n + std::size_t(std::lround(kTailS * id.fs_hz)));
  Segment& s = pr.seg;
  s.n_window = id.window_n;
  s.raw.assign(rec.accel_mps2.begin() + std::ptrdiff_t(first), rec.accel_mps2.begin() + std::ptrdiff_t(last));
  s.n_pre = impact - first;
  s.n_fall = fall - first;
  s.pre_level_mps2 = id.impact.fall_level_mps2;
  s.hold_level_mps2 = 0.0;
  for (std::size_t i = 0; i < s.n_fall; ++i) s.hold_level_mps2 += s.raw[i];
  if (s.n_fall > 0) s.hold_level_mps2 /= double(s.n_fall);
  s.dt_s = 1.0 / id.fs_hz;
  s.fs_hz = id.fs_hz;
  s.gravity_mps2 = id.gravity_mps2;
  s.sos = signal::butter_lowpass(opt.ident.filter_order, opt.ident.cutoff_hz, id.fs_hz);
  s.filtered.assign(trace.filtered.begin() + std::ptrdiff_t(first), trace.filtered.begin() + std::ptrdiff_t(last));
  if (const auto rpm = rec.meta_number("rpm")) s.rotation_hz = std::abs(*rpm) / 60.0;
  if (rec.wheel_angle_rad) {
    // Unwrapped, so that k theta is smooth across the 2 pi wrap (cos and sin
    // do not care, but the angle's rate gives f_rot where rpm is missing).
    std::vector<double> th(rec.wheel_angle_rad->begin() + std::ptrdiff_t(first),
                           rec.wheel_angle_rad->begin() + std::ptrdiff_t(last));
    for (std::size_t i = 1; i < th.size(); ++i) {
      double d = th[i] - th[i - 1];
      while (d > std::numbers::pi) d -= kTwoPi;
      while (d < -std::numbers::pi) d += kTwoPi;
      th[i] = th[i - 1] + d;
    }
    const double rate_hz = (th.back() - th.front()) / (kTwoPi * double(th.size() - 1) * s.dt_s);
    if (std::abs(rate_hz) > 0.05) {  // below 3 rpm the wheel is not spinning
      s.wheel_angle_rad = th;
      s.rotation_hz = std::abs(rate_hz);
    }
  }
  {
    const long det = long(id.impact.index) - long(first);
    const long before_n = std::lround(kImpactBeforeS * id.fs_hz);
    s.impact_lo = std::size_t(std::max(long(s.n_fall) + 2, det - before_n));
    s.impact_hi = std::size_t(std::max(long(s.impact_lo), det + kImpactAfter));
    s.n_detected = std::size_t(std::clamp(det, long(s.impact_lo), long(s.impact_hi)));
  }
  const auto block_n = std::max<std::size_t>(1, std::size_t(std::lround(opt.block_s * id.fs_hz)));
  const auto pre_mask = std::size_t(std::lround(kPreMaskS * id.fs_hz));
  for (std::size_t i = s.n_pre > pre_mask ? s.n_pre - pre_mask : 0; i < s.n_pre + s.n_window; ++i) {
    if (i < s.n_pre || !heldout || ((i - s.n_pre) / block_n) % 2 == 0) s.mask.push_back(i);
    else s.heldout.push_back(i);
  }
  // Noise floor: the filtered record over the hold before release, else over
  // the steady part of the free fall.
  const auto margin = std::size_t(std::lround(kNoiseMarginS * id.fs_hz));
  auto rms_about_mean = [&](std::size_t a, std::size_t b) {
    double m = 0;
    for (std::size_t i = a; i < b; ++i) m += trace.filtered[i];
    m /= double(b - a);
    double q = 0;
    for (std::size_t i = a; i < b; ++i) q += (trace.filtered[i] - m) * (trace.filtered[i] - m);
    return std::sqrt(q / double(b - a));
  };
  if (fall > 2 * margin + std::size_t(0.1 * id.fs_hz)) pr.noise_floor = rms_about_mean(margin, fall - margin);
  else if (id.impact.index > fall + 2 * margin + 20) pr.noise_floor = rms_about_mean(fall + margin, id.impact.index - margin);
  return pr;
}

// ---- the candidates ----

Eigen::VectorXd baseline_start(const ident::IdentResult& id) {
  Eigen::VectorXd p(5);
  const auto& t = id.timefit;
  p << t.params.fn_hz, t.params.zeta, t.amplitude_mps2, t.phase_rad, t.offset_mps2;
  return p;
}

// Linear least squares of the residual y on filtered regressor columns over the mask.
Eigen::VectorXd project(const Segment& s, const std::vector<std::vector<double>>& cols, const std::vector<double>& y) {
  Eigen::MatrixXd X(Eigen::Index(s.mask.size()), Eigen::Index(cols.size()));
  Eigen::VectorXd Y(Eigen::Index(s.mask.size()));
  std::vector<std::vector<double>> fc;
  for (const auto& c : cols) fc.push_back(signal::sosfiltfilt(s.sos, c));
  for (std::size_t j = 0; j < s.mask.size(); ++j) {
    for (std::size_t k = 0; k < cols.size(); ++k) X(Eigen::Index(j), Eigen::Index(k)) = fc[k][s.mask[j]];
    Y[Eigen::Index(j)] = y[s.mask[j]];
  }
  return X.colPivHouseholderQr().solve(Y);
}

Fitted fit_rotation(const Segment& s, const Fitted& base, const DiagnoseOptions& opt) {
  Fitted out;
  out.fit.name = "rotation_locked";
  if (!(s.rotation_hz > 0)) {
    out.fit.applicable = false;
    out.fit.note = "the wheel is not spinning (rpm 0 or missing, no wheel_angle_rad)";
    return out;
  }
  const int kmax = std::min(opt.max_order, int(std::floor(opt.max_line_hz / s.rotation_hz)));
  if (kmax < 1) {
    out.fit.applicable = false;
    out.fit.note = "rotation frequency above the analysed band";
    return out;
  }
  const auto r0 = LsdofModel(s).full_residual(base.p);
  std::vector<double> y(r0.size());
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = -r0[i];
  bool have = false;
  std::vector<double> sse_fit, sse_ho;
  for (int k = 1; k <= kmax; ++k) {
    RotationLockedModel m(s, k);
    std::vector<double> c(s.raw.size(), 0.0), sn(s.raw.size(), 0.0);
    for (std::size_t i = s.n_pre; i < s.raw.size(); ++i) {
      c[i] = std::cos(k * m.angle(i));
      sn[i] = std::sin(k * m.angle(i));
    }
    const Eigen::VectorXd bc = project(s, {c, sn}, y);
    Eigen::VectorXd p0(7);
    p0 << base.p, bc[0], bc[1];
    std::vector<Eigen::VectorXd> starts{p0};
    // A strong line can capture the baseline itself (timefit then reports
    // the line as an undamped mode, zeta ~ 0, at k f_rot: the thesis's 131 rpm
    // numbers). Where the baseline's fd sits within 5 % of this order's line,
    // the mode is searched afresh with the line in the model: a grid over
    // (fn, zeta) with both the mode's and the line's linear parts solved.
    const double fd_base = base.p[0] * std::sqrt(1 - base.p[1] * base.p[1]);
    if (std::abs(fd_base / (k * s.rotation_hz) - 1.0) < 0.05) {
      std::vector<double> pre, one(s.raw.size(), 0.0);
      m.fill_pre(pre);
      for (std::size_t i = s.n_pre; i < s.raw.size(); ++i) {
        pre[i] = 0.0;
        one[i] = 1.0;
      }
      const auto pre_f = signal::sosfiltfilt(s.sos, pre);
      std::vector<double> yt(s.raw.size());
      for (std::size_t i = 0; i < yt.size(); ++i) yt[i] = s.filtered[i] - pre_f[i];
      double best = std::numeric_limits<double>::infinity();
      Eigen::VectorXd pb = p0;
      for (int j = 0; j < 36; ++j) {
        const double fn = std::exp(std::log(opt.max_line_hz) * j / 35.0);
        if (std::abs(fn / (k * s.rotation_hz) - 1.0) < 0.1) continue;  // the line itself
        for (double z : {0.01, 0.03, 0.1, 0.2, 0.3, 0.5}) {
          const double wn = kTwoPi * fn, wd = wn * std::sqrt(1 - z * z);
          std::vector<double> mc(s.raw.size(), 0.0), ms(s.raw.size(), 0.0);
          for (std::size_t i = s.n_pre; i < s.raw.size(); ++i) {
            const double t = double(i - s.n_pre) * s.dt_s;
            mc[i] = std::exp(-z * wn * t) * std::cos(wd * t);
            ms[i] = std::exp(-z * wn * t) * std::sin(wd * t);
          }
          const Eigen::VectorXd cf = project(s, {mc, ms, one, c, sn}, yt);
          Eigen::VectorXd q(7);
          q << fn, z, std::hypot(cf[0], cf[1]), std::atan2(-cf[1], cf[0]), cf[2], cf[3], cf[4];
          const double sse = ident::sum_squares(m, q);
          if (sse < best) {
            best = sse;
            pb = q;
          }
        }
      }
      starts.push_back(pb);
    }
    Fitted f = fit_best(m, starts, "rotation_locked", opt);
    sse_fit.push_back(f.fit.sse_fit);
    sse_ho.push_back(f.fit.sse_heldout);
    if (!have || f.fit.sse_fit < out.fit.sse_fit) {
      out = std::move(f);
      have = true;
      out.fit.note = "order " + std::to_string(k);
    }
  }
  int order = 1;
  for (std::size_t k = 0; k < sse_fit.size(); ++k)
    if (sse_fit[k] == out.fit.sse_fit) order = int(k) + 1;
  {
    Refine r{base.fit.sse_fit, base.fit.n_eff, 2, opt.alpha,
             [order](const Segment& sg) { return std::make_unique<RotationLockedModel>(sg, order); }};
    RotationLockedModel m(s, order);
    out = fit_best(m, {out.p}, "rotation_locked", opt, &r);
    sse_fit[std::size_t(order - 1)] = out.fit.sse_fit;
    sse_ho[std::size_t(order - 1)] = out.fit.sse_heldout;
    out.fit.note = "order " + std::to_string(order);
  }
  const auto& p = out.p;
  const double amp = std::hypot(p[5], p[6]);
  out.fit.parameters = {{"fn_hz", p[0]},
                        {"zeta", p[1]},
                        {"amplitude_mps2", p[2]},
                        {"phase_rad", p[3]},
                        {"offset_mps2", p[4]},
                        {"order", double(order)},
                        {"rotation_hz", s.rotation_hz},
                        {"line_hz", order * s.rotation_hz},
                        {"line_amplitude_mps2", amp},
                        {"line_phase_rad", std::atan2(-p[6], p[5])},
                        {"phase_locked_to_wheel_angle", s.wheel_angle_rad ? 1.0 : 0.0}};
  out.fit.signature_name = "line_amplitude_mps2";
  out.fit.signature_value = amp;
  out.fit.order_sse_fit = sse_fit;
  out.fit.order_sse_heldout = sse_ho;
  return out;
}

// The segment cut at sample `end` (the model's filter end effect then falls
// on the last kTailS, which the mask leaves out).
Segment truncated(const Segment& s, std::size_t end) {
  Segment o = s;
  end = std::min(end, s.raw.size());
  o.raw.resize(end);
  o.filtered.resize(end);
  if (o.wheel_angle_rad) o.wheel_angle_rad->resize(end);
  const auto tail = std::size_t(std::lround(kTailS * s.fs_hz));
  o.n_window = std::min(s.n_window, end > s.n_pre + tail ? end - tail - s.n_pre : 0);
  o.mask.clear();
  for (auto i : s.mask)
    if (i < s.n_pre + o.n_window) o.mask.push_back(i);
  o.heldout.clear();
  for (auto i : s.heldout)
    if (i < s.n_pre + o.n_window) o.heldout.push_back(i);
  return o;
}

// contact_loss. The model fixes x0 at the touch-down, so the impact sample
// is part of its physics, and so is the touch-down speed g t_fall. timefit
// chose the impact with the LSDOF model, which a bouncing record pulls by up
// to 6 samples; the detector's impact (the first sample out of the free-fall
// band) is at or up to 3 samples after the touch-down (its jump c v0 can be
// small). And a bouncing record's sum of squares is rough in (fn, zeta, v0):
// every bounce's timing depends on all earlier ones, and a free flight level
// g_r trades against v0 (the same flight time 2 v0 / g_r). So:
//   1. a grid over (impact, fn, zeta), the impact the baseline's or 0-3
//      samples before the detector's, v0 = g t_fall for that impact, scored
//      on the first 0.5 s (the first bounces);
//   2. from the 3 best points, continuation over the first 0.3, 0.5, 0.8 and
//      1.2 s with (fn, zeta, v0) fitted and g_r held at g (the flight level a
//      free fall reads), then every parameter over the whole window; each
//      grid point and the baseline are fitted directly as well (continuation
//      can lose a record with few bounces);
//   3. the impact of the best fit refined as for every candidate.
// (The 6 misses of the long sweep at 314bfc4 started 0-6 samples off the
// impact, with v0 from timefit's impact up to 4.5 % off, and g_r drifted to
// 8.1-9.1 m/s^2 in the continuation.)
Fitted fit_contact(const Segment& s, const Fitted& base, const DiagnoseOptions& opt, double x_ref, double v_ref,
                   const Refine& r) {
  const auto kind = OdeModel::Kind::contact;
  const double g = s.gravity_mps2;
  auto allowed = [&s](int d) {
    const long i = long(s.n_pre) + d;
    return i >= long(s.impact_lo) && i <= long(s.impact_hi) && i > long(s.n_fall) + 1;
  };
  auto touchdown_speed = [&](const Segment& sg) { return -g * double(sg.n_pre - sg.n_fall) * sg.dt_s; };
  std::vector<int> shifts{0};
  for (int k = 0; k <= 3; ++k) {
    const int d = int(long(s.n_detected) - k - long(s.n_pre));
    if (allowed(d) && std::find(shifts.begin(), shifts.end(), d) == shifts.end()) shifts.push_back(d);
  }
  struct Point {
    double sse;
    int shift;
    Eigen::VectorXd q;
  };
  std::vector<Point> grid;
  // 48 log-spaced fn 1.5-25 Hz (6 % steps) by 7 damping ratios; the grid's
  // segment ends 0.5 s after impact plus the tail (a third of the cost).
  const auto early_end = s.n_pre + std::size_t(std::lround((0.5 + kTailS) / s.dt_s)) + 8;
  for (int d : shifts) {
    const Segment se = truncated(shifted(s, d), early_end);
    const OdeModel me(se, kind, x_ref, v_ref);
    const double v0 = touchdown_speed(se);
    for (int jf = 0; jf < 48; ++jf)
      for (double z : {0.03, 0.06, 0.1, 0.15, 0.2, 0.3, 0.45}) {
        Eigen::VectorXd q(5);
        q << 1.5 * std::pow(25.0 / 1.5, jf / 47.0), z, v0, 0.0, g;
        grid.push_back({ident::sum_squares(me, q), d, q});
      }
  }
  std::sort(grid.begin(), grid.end(), [](const Point& a, const Point& c) { return a.sse < c.sse; });
  grid.resize(std::min<std::size_t>(3, grid.size()));
  ident::LmOptions lm;
  lm.max_iterations = 80;
  lm.rel_tolerance = 1e-9;
  ident::LmOptions lc;
  lc.max_iterations = 40;
  double best_sse = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_p;
  int best_shift = 0;
  auto full_fit = [&](int d, const Eigen::VectorXd& st) {
    const Segment sd = shifted(s, d);
    const OdeModel md(sd, kind, x_ref, v_ref);
    auto fr = ident::lm_fit(md, st, lm);
    if (std::isfinite(fr.sse) && fr.sse < best_sse) {
      best_sse = fr.sse;
      best_p = fr.p;
      best_shift = d;
    }
  };
  {
    const auto& b = base.p;
    Eigen::VectorXd q0(5);
    q0 << b[0], b[1], touchdown_speed(s), b[4], g;
    full_fit(0, q0);
  }
  for (const auto& pt : grid) {
    const Segment sd = shifted(s, pt.shift);
    Eigen::VectorXd q = pt.q;
    for (double span_s : {0.3, 0.5, 0.8, 1.2}) {
      const Segment part = truncated(sd, sd.n_pre + std::size_t(std::lround((span_s + kTailS) / s.dt_s)) + 8);
      const OdeModel mp(part, kind, x_ref, v_ref);
      const HeldParams hp(mp, q, {0, 1, 2});
      q = hp.expand(ident::lm_fit(hp, hp.pick(q), lc).p);
    }
    full_fit(pt.shift, q);
    full_fit(pt.shift, pt.q);
  }
  const Segment sb = shifted(s, best_shift);
  const OdeModel mb(sb, kind, x_ref, v_ref);
  Fitted f = fit_best(mb, {best_p}, "contact_loss", opt, &r);
  f.fit.impact_shift += best_shift;
  return f;
}

Fitted fit_ode(const Segment& s, const Fitted& base, OdeModel::Kind kind, const Prepared& pr,
               const DiagnoseOptions& opt) {
  const auto& b = base.p;
  double x0 = 0, v0 = 0;
  lsdof_initial_state(b[0], b[1], b[2], b[3], x0, v0);
  const double wn = kTwoPi * b[0];
  const double x_ref = std::max(std::hypot(x0, v0 / wn), 1e-6);
  const double v_ref = std::max(std::hypot(v0, wn * x0), 1e-6);
  OdeModel m(s, kind, x_ref, v_ref);
  Eigen::VectorXd p0(6);
  std::vector<Eigen::VectorXd> starts;
  const char* name = "";
  switch (kind) {
    case OdeModel::Kind::stiffness:
      name = "stiffness_nonlinearity";
      // (0, 0) is the baseline; hardening and softening starts as well, since
      // a strong nonlinearity moves the frequency out of the basin of (0, 0).
      for (double c3 : {0.0, 0.5, -0.3}) {
        Eigen::VectorXd q(7);
        q << b[0], b[1], x0, v0, b[4], 0.0, c3;
        starts.push_back(q);
      }
      break;
    case OdeModel::Kind::friction: {
      name = "dry_friction";
      p0 << b[0], b[1], x0, v0, b[4], 0.0;
      starts.push_back(p0);
      // All the decay by friction: the acceleration amplitude falls 4 a_f
      // per cycle; reaching zero at 3 time constants gives a_f = A s / (12 fd).
      const double s_dec = b[1] * wn, fd = b[0] * std::sqrt(1 - b[1] * b[1]);
      p0 << b[0], 0.2 * b[1], x0, v0, b[4], std::abs(b[2]) * s_dec / (12.0 * fd);
      starts.push_back(p0);
      break;
    }
    case OdeModel::Kind::contact:
      name = "contact_loss";
      break;
  }
  // contact_loss fixes x0 at the touch-down, so it cannot absorb an impact
  // sample chosen by the baseline one or two samples off: its impact is
  // always searched (alpha 2 passes every fit), the others only when significant.
  Refine r{base.fit.sse_fit, base.fit.n_eff, extra_params(name), kind == OdeModel::Kind::contact ? 2.0 : opt.alpha,
           [kind, x_ref, v_ref](const Segment& sg) { return std::make_unique<OdeModel>(sg, kind, x_ref, v_ref); }};
  Fitted f = kind == OdeModel::Kind::contact ? fit_contact(s, base, opt, x_ref, v_ref, r)
                                              : fit_best(m, starts, name, opt, &r);
  const auto& p = f.p;
  // The fitted model on its own impact, for the stop time and the flights.
  const Segment sf = shifted(s, f.fit.impact_shift);
  const OdeModel mf(sf, kind, x_ref, v_ref);
  switch (kind) {
    case OdeModel::Kind::stiffness: {
      f.fit.parameters.emplace_back("reference_amplitude_m", x_ref);
      // Local exponent of the restoring force at the reference amplitude,
      // d ln F / d ln x at u = 1 (1: linear, 1.5: Hertzian, < 1 softening).
      const double b1 = p[5], c3 = p[6];
      f.fit.parameters.emplace_back("stiffness_exponent", 1.0 + (b1 + 2 * c3) / std::max(1e-6, 1 + b1 + c3));
      // Frequency shift at the reference amplitude, by Lindstedt-Poincare for
      // x'' + wn^2 (x + b x^2 / A + c x^3 / A^2) = 0: 3 c / 8 - 5 b^2 / 12.
      f.fit.signature_name = "frequency_shift_at_reference";
      f.fit.signature_value = 3.0 * c3 / 8.0 - 5.0 * b1 * b1 / 12.0;
      break;
    }
    case OdeModel::Kind::friction:
      f.fit.parameters.emplace_back("friction_n", p[5] * pr.ident.mass_kg);
      f.fit.parameters.emplace_back("stop_time_s", mf.stop_time_s(p));
      f.fit.signature_name = "stop_time_s";  // -1: the model does not stop in the window
      f.fit.signature_value = mf.stop_time_s(p);
      break;
    case OdeModel::Kind::contact: {
      std::vector<double> sig;
      mf.signal(p, sig);
      int flight = 0;
      for (std::size_t i = sf.n_pre; i < sf.n_pre + sf.n_window; ++i)
        if (std::abs(sig[i] - p[3] + p[4]) < 1e-9 * p[4]) ++flight;
      f.fit.signature_name = "flight_fraction";  // share of the window in free flight
      f.fit.signature_value = double(flight) / double(sf.n_window);
      f.fit.parameters.emplace_back("flight_fraction", f.fit.signature_value);
      // Free flight reads the record's own free-fall level (the arm-mounted
      // accelerometer reads 1.26 times the centre's, brief): within 25 %.
      const double fall = std::abs(s.pre_level_mps2);
      if (flight == 0) {
        f.fit.plausible = false;
        f.fit.note = "the fitted model never leaves the pad";
      } else if (std::abs(p[4] / fall - 1.0) > 0.25) {
        f.fit.plausible = false;
        f.fit.note = "the flight level differs from the record's free fall by more than 25 %";
      }
      break;
    }
  }
  return f;
}

std::vector<Eigen::VectorXd> second_mode_starts(const Segment& s, const Fitted& base, const DiagnoseOptions& opt);

Fitted fit_second_mode(const Segment& s, const Fitted& base, const DiagnoseOptions& opt) {
  SecondModeModel m(s);
  Refine r{base.fit.sse_fit, base.fit.n_eff, 4, opt.alpha,
           [](const Segment& sg) { return std::make_unique<SecondModeModel>(sg); }};
  Fitted f = fit_best(m, second_mode_starts(s, base, opt), "second_mode", opt, &r);
  // The baseline's impact was chosen by timefit with the LSDOF model, which
  // a second mode's fast start pulls 6-10 samples early (every second_mode
  // miss of the long sweep at commit 314bfc4); the fit starts afresh at the
  // detected impact as well (both lie in the range timefit searched).
  const int d = int(long(s.n_detected) - long(s.n_pre));
  if (std::abs(d) > 3) {
    const Segment sd = shifted(s, d);
    SecondModeModel md(sd);
    Fitted g = fit_best(md, second_mode_starts(sd, base, opt), "second_mode", opt, &r);
    if (g.fit.sse_fit < f.fit.sse_fit) {
      g.fit.impact_shift += d;
      f = std::move(g);
    }
  }
  f.fit.signature_name = "amplitude_ratio";  // second mode / first mode, at impact
  f.fit.signature_value = std::abs(f.p[7]) / std::max(std::abs(f.p[2]), 1e-12);
  const double fd2 = f.p[5] * std::sqrt(1 - f.p[6] * f.p[6]), fd1 = f.p[0] * std::sqrt(1 - f.p[1] * f.p[1]);
  f.fit.parameters.emplace_back("fd2_hz", fd2);
  // Two modes, not one mode split in two: 15 % apart (a 2 s window resolves
  // 0.5 Hz; two decays at one frequency mimic a non-exponential envelope).
  // And it must decay (by 20 % over the window): a mode that does not is a
  // persistent line, rotation_locked's signature, not a structural mode.
  const double window_s = double(s.n_window) * s.dt_s;
  if (std::abs(fd2 / fd1 - 1.0) < 0.15) {
    f.fit.plausible = false;
    f.fit.note = "the two frequencies are less than 15 % apart";
  } else if (std::min(f.p[6] * f.p[5], f.p[1] * f.p[0]) * kTwoPi * window_s < 0.22) {
    f.fit.plausible = false;
    f.fit.note = "one of the two modes does not decay within the window (a persistent line)";
  }
  return f;
}

// Starts of the second_mode fit on segment s (impact at s.n_pre).
std::vector<Eigen::VectorXd> second_mode_starts(const Segment& s, const Fitted& base, const DiagnoseOptions& opt) {
  const auto& b = base.p;
  const std::size_t n = s.raw.size();
  // Grid over (fn2, zeta2) with the linear parts of both modes and the offset
  // solved exactly (variable projection, as timefit's start).
  SecondModeModel m(s);
  std::vector<double> pre, one(n, 0.0), c1, s1;
  m.fill_pre(pre);
  for (std::size_t i = s.n_pre; i < n; ++i) pre[i] = 0.0;
  const auto pre_f = signal::sosfiltfilt(s.sos, pre);
  std::vector<double> y(n);
  for (std::size_t i = 0; i < n; ++i) y[i] = s.filtered[i] - pre_f[i];
  for (std::size_t i = s.n_pre; i < n; ++i) one[i] = 1.0;
  auto mode_cols = [&](double f, double z, std::vector<double>& c, std::vector<double>& sn) {
    const double wn = kTwoPi * f, wd = wn * std::sqrt(1 - z * z);
    c.assign(n, 0.0);
    sn.assign(n, 0.0);
    for (std::size_t i = s.n_pre; i < n; ++i) {
      const double t = double(i - s.n_pre) * s.dt_s;
      c[i] = std::exp(-z * wn * t) * std::cos(wd * t);
      sn[i] = std::exp(-z * wn * t) * std::sin(wd * t);
    }
  };
  // Grid over the second mode's (f2, zeta2) with the first mode held at the
  // baseline's, the linear parts of both and the offset solved exactly
  // (variable projection, as timefit's start). The baseline's frequency is a
  // compromise between the two modes, so a single best grid point can be a
  // spurious one: LM starts from the three deepest local minima over f2.
  constexpr int kNf = 36;  // log grid 1-25 Hz, 9 % steps
  const double fmax = std::min(opt.max_line_hz, 0.45 * s.fs_hz);
  mode_cols(b[0], b[1], c1, s1);
  std::vector<double> f_best(kNf, std::numeric_limits<double>::infinity());
  std::vector<Eigen::VectorXd> q_best(kNf);
  for (int j = 0; j < kNf; ++j) {
    const double f2 = std::exp(std::log(fmax) * j / (kNf - 1));
    if (std::abs(f2 / b[0] - 1.0) < 0.1) continue;  // the first mode itself
    for (double z2 : {0.01, 0.03, 0.1, 0.3}) {
      std::vector<double> c2, s2;
      mode_cols(f2, z2, c2, s2);
      const Eigen::VectorXd c = project(s, {c1, s1, c2, s2, one}, y);
      Eigen::VectorXd q(9);
      q << b[0], b[1], std::hypot(c[0], c[1]), std::atan2(-c[1], c[0]), c[4], f2, z2, std::hypot(c[2], c[3]),
          std::atan2(-c[3], c[2]);
      const double sse = ident::sum_squares(m, q);
      if (sse < f_best[std::size_t(j)]) {
        f_best[std::size_t(j)] = sse;
        q_best[std::size_t(j)] = q;
      }
    }
  }
  std::vector<std::pair<double, int>> minima;
  for (int j = 0; j < kNf; ++j) {
    const double v = f_best[std::size_t(j)];
    if (!std::isfinite(v)) continue;
    const double left = j > 0 ? f_best[std::size_t(j - 1)] : std::numeric_limits<double>::infinity();
    const double right = j + 1 < kNf ? f_best[std::size_t(j + 1)] : std::numeric_limits<double>::infinity();
    if (v <= left && v <= right) minima.emplace_back(v, j);
  }
  std::sort(minima.begin(), minima.end());
  std::vector<Eigen::VectorXd> starts;
  for (std::size_t i = 0; i < minima.size() && i < 3; ++i) starts.push_back(q_best[std::size_t(minima[i].second)]);
  if (starts.empty()) {
    Eigen::VectorXd q(9);
    q << b, 2.0 * b[0], 0.05, 0.0, 0.0;
    starts.push_back(q);
  }
  return starts;
}

// Extra parameters of a candidate over the baseline (for the LR statistic).
int extra_params(const std::string& name) {
  if (name == "rotation_locked" || name == "stiffness_nonlinearity") return 2;
  if (name == "second_mode") return 4;
  return 1;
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
Segment fit_baseline(const Prepared& pr, const DiagnoseOptions& opt, Fitted& base) {
  LsdofModel m(pr.seg);
  Refine r{std::numeric_limits<double>::max(), 1.0, 1, 2.0,  // alpha 2: always refined
           [](const Segment& sg) { return std::make_unique<LsdofModel>(sg); }};
  base = fit_best(m, {baseline_start(pr.ident)}, "lsdof", opt, &r);
  return shifted(pr.seg, base.fit.impact_shift);
}

// One candidate on the baseline's segment s; its impact_shift counted from
// timefit's impact, as the baseline's.
Fitted fit_candidate(const std::string& name, const Segment& s, const Fitted& base, const Prepared& pr,
                     const DiagnoseOptions& opt) {
  Fitted f;
  if (name == "rotation_locked") f = fit_rotation(s, base, opt);
  else if (name == "stiffness_nonlinearity") f = fit_ode(s, base, OdeModel::Kind::stiffness, pr, opt);
  else if (name == "dry_friction") f = fit_ode(s, base, OdeModel::Kind::friction, pr, opt);
  else if (name == "contact_loss") f = fit_ode(s, base, OdeModel::Kind::contact, pr, opt);
  else f = fit_second_mode(s, base, opt);
  f.fit.impact_shift += base.fit.impact_shift;
  return f;
}

std::vector<Fitted> fit_all(const Prepared& pr, const DiagnoseOptions& opt, Fitted& base) {
  const Segment s = fit_baseline(pr, opt, base);
  std::vector<Fitted> c;
  for (const char* name : kCandidates) c.push_back(fit_candidate(name, s, base, pr, opt));
  add_derived(base.fit, pr.ident);
  for (auto& f : c)
    if (f.fit.applicable) add_derived(f.fit, pr.ident);
  return c;
}

}  // namespace

bool is_candidate(const std::string& name) {
  for (const char* c : kCandidates)
    if (name == c) return true;
  return false;
}

void DiagnoseOptions::validate() const {
  ident.validate();
  if (!(block_s > 0.0) || !std::isfinite(block_s))
    throw InputError("", "--block", num(block_s), "must be a positive number of seconds");
  if (block_s * 4 > ident.window_s)
    throw InputError("", "--block", num(block_s), "must be at most a quarter of the window (" + num(ident.window_s) + " s)");
  if (max_order < 1) throw InputError("", "max_order", std::to_string(max_order), "must be at least 1");
}

double chi2_sf(double x, double dof) { return x <= 0 ? 1.0 : gamma_q(0.5 * dof, 0.5 * x); }
namespace {
double chi2_sf_local(double x, double dof) { return chi2_sf(x, dof); }
}  // namespace

LjungBox ljung_box(const std::vector<double>& x, int lags) {
  LjungBox lb;
  const std::size_t n = x.size();
  lb.lags = std::min(lags, int(n) - 2);
  if (lb.lags < 1) return lb;
  double m = 0;
  for (double v : x) m += v;
  m /= double(n);
  double c0 = 0;
  for (double v : x) c0 += (v - m) * (v - m);
  if (!(c0 > 0)) return lb;
  double q = 0;
  for (int k = 1; k <= lb.lags; ++k) {
    double ck = 0;
    for (std::size_t i = std::size_t(k); i < n; ++i) ck += (x[i] - m) * (x[i - std::size_t(k)] - m);
    const double r = ck / c0;
    q += r * r / double(n - std::size_t(k));
  }
  lb.q = double(n) * double(n + 2) * q;
  lb.p = chi2_sf(lb.q, lb.lags);
  return lb;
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
    const Prepared pr = prepare(rec, opt, true);
    Fitted base;
    auto cands = fit_all(pr, opt, base);
    RecordDiagnosis rd;
    rd.file = rec.source_file;
    rd.ident = pr.ident;
    rd.noise_floor_mps2 = pr.noise_floor > 0 ? pr.noise_floor : base.fit.residual.heldout_rms_mps2;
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
    d.baseline_pooled.ljung_box_p = chi2_sf(q_lb, lags);
  }
  d.baseline_white = d.baseline_pooled.ljung_box_p >= opt.white_alpha;

  const std::size_t nc = std::size(kCandidates);
  bool any_significant = false;
  for (std::size_t j = 0; j < nc; ++j) {
    CandidateVerdict v;
    v.name = kCandidates[j];
    double T = 0, sse0_ho = 0, sse1_ho = 0, n_ho = 0, daicc = 0;
    int q = 0;
    // rotation_locked pooled: the order with the least summed fitted SSE.
    std::size_t order = 0;
    if (v.name == "rotation_locked" && all.front()[j].fit.applicable) {
      std::size_t no = all.front()[j].fit.order_sse_fit.size();
      for (const auto& a : all) no = std::min(no, a[j].fit.order_sse_fit.size());
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < no; ++k) {
        double sum = 0;
        for (const auto& a : all) sum += a[j].fit.order_sse_fit[k];
        if (sum < best) {
          best = sum;
          order = k;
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
      if (v.name == "rotation_locked") {
        s1 = f.order_sse_fit[order];
        h1 = f.order_sse_heldout[order];
      }
      T += b.n_eff * std::log(b.sse_fit / std::max(s1, std::numeric_limits<double>::min()));
      q += extra_params(v.name);
      sse0_ho += b.sse_heldout;
      sse1_ho += h1;
      n_ho += b.n_heldout;
      daicc += aicc(s1, f.n_fit, f.n_eff, f.num_params) - b.aicc;
    }
    if (v.applicable) {
      v.lr_statistic = std::max(0.0, T);
      v.extra_params = q;
      v.p_value = chi2_sf(v.lr_statistic, q);
      if (v.name == "rotation_locked")  // the best of several orders: Bonferroni
        v.p_value = std::min(1.0, v.p_value * double(all.front()[j].fit.order_sse_fit.size()));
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
  if (name != "lsdof" && !is_candidate(name))
    throw InputError("", "--model", name,
                     "must be lsdof, rotation_locked, stiffness_nonlinearity, dry_friction, contact_loss or "
                     "second_mode");
  const Prepared pr = prepare(record, opt, false);
  Fitted base;
  const Segment s = fit_baseline(pr, opt, base);
  Fitted f = name == "lsdof" ? base : fit_candidate(name, s, base, pr, opt);
  if (!f.fit.applicable)
    throw InputError(record.source_file, "--model", name, "not applicable to this record: " + f.fit.note);
  add_derived(f.fit, pr.ident);
  return f.fit;
}

}  // namespace pfw::diagnose
