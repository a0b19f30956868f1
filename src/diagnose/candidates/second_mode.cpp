// second_mode: a second structural mode, baseline + A2 exp(-zeta2 wn2 t)
// cos(wd2 t + phi2) after impact. Params: the baseline's, fn2_hz, zeta2,
// amplitude2_mps2, phase2_rad.
#include <algorithm>
#include <cmath>
#include <limits>

#include "common/units.hpp"
#include "diagnose/candidate.hpp"
#include "ident/varpro.hpp"

namespace pfw::diagnose {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

class SecondModeModel : public LsdofModel {
public:
  using LsdofModel::LsdofModel;
  std::vector<std::string> param_names() const override {
    return extended(LsdofModel::param_names(), {"fn2_hz", "zeta2", "amplitude2_mps2", "phase2_rad"});
  }
  Eigen::VectorXd lower_bounds() const override {
    return extended(LsdofModel::lower_bounds(), {0.3, 1e-3, -kInf, -kInf});
  }
  Eigen::VectorXd upper_bounds() const override {
    return extended(LsdofModel::upper_bounds(), {0.45 * seg_.fs_hz, 0.9, kInf, kInf});
  }
  Eigen::VectorXd typical_scale() const override {
    return extended(LsdofModel::typical_scale(), {1.0, 0.01, 1.0, 0.1});
  }
  void signal(const Eigen::VectorXd& p, std::vector<double>& out) const override {
    LsdofModel::signal(p.head(5), out);
    const double wn = units::kTwoPi * p[5], wd = wn * std::sqrt(1 - p[6] * p[6]), s = p[6] * wn;
    for (std::size_t i = seg_.n_pre; i < out.size(); ++i) {
      const double t = double(i - seg_.n_pre) * seg_.dt_s;
      out[i] += p[7] * std::exp(-s * t) * std::cos(wd * t + p[8]);
    }
  }
};

class SecondMode final : public Candidate {
public:
  std::string name() const override { return "second_mode"; }
  int extra_params() const override { return 4; }

  std::unique_ptr<SegmentModel> model(const Segment& s, const CandidateInput&, int) const override {
    return std::make_unique<SecondModeModel>(s);
  }

  // Grid over the second mode's (f2, zeta2) with the first mode held at the
  // baseline's, the linear parts of both and the offset solved exactly
  // (variable projection, as timefit's start). The baseline's frequency is a
  // compromise between the two modes, so a single best grid point can be a
  // spurious one: LM starts from the three deepest local minima over f2.
  std::vector<Eigen::VectorXd> starts(const Segment& s, const CandidateInput& in, int) const override {
    const auto& b = in.base.p;
    const std::size_t n = s.raw.size();
    const SecondModeModel m(s);
    std::vector<double> pre, one(n, 0.0);
    m.fill_pre(pre);
    for (std::size_t i = s.n_pre; i < n; ++i) pre[i] = 0.0;
    const auto y = ident::minus_filtered(s.sos, s.filtered, pre);
    for (std::size_t i = s.n_pre; i < n; ++i) one[i] = 1.0;
    const auto one_f = signal::sosfiltfilt(s.sos, one);
    std::vector<double> c1, s1;
    ident::decaying_mode_basis(b[0], b[1], n, s.n_pre, s.dt_s, c1, s1);
    const auto c1_f = signal::sosfiltfilt(s.sos, c1), s1_f = signal::sosfiltfilt(s.sos, s1);
    constexpr int kNf = 36;  // log grid 1-25 Hz, 9 % steps
    const double fmax = std::min(in.opt.max_line_hz, 0.45 * s.fs_hz);
    std::vector<double> f_best(kNf, kInf);
    std::vector<Eigen::VectorXd> q_best(kNf);
    for (int j = 0; j < kNf; ++j) {
      const double f2 = ident::log_grid_hz(fmax, j, kNf);
      if (std::abs(f2 / b[0] - 1.0) < 0.1) continue;  // the first mode itself
      for (double z2 : {0.01, 0.03, 0.1, 0.3}) {
        std::vector<double> c2, s2;
        ident::decaying_mode_basis(f2, z2, n, s.n_pre, s.dt_s, c2, s2);
        const auto c2_f = signal::sosfiltfilt(s.sos, c2), s2_f = signal::sosfiltfilt(s.sos, s2);
        const Eigen::VectorXd c = ident::project_filtered({&c1_f, &s1_f, &c2_f, &s2_f, &one_f}, y, s.mask).coef;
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
      const double left = j > 0 ? f_best[std::size_t(j - 1)] : kInf;
      const double right = j + 1 < kNf ? f_best[std::size_t(j + 1)] : kInf;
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

  // The baseline's impact was chosen by timefit with the LSDOF model, which
  // a second mode's fast start pulls 6-10 samples early; the fit starts
  // afresh at the detected impact as well (both lie in the range timefit
  // searched).
  Fitted fit(const CandidateInput& in) const override {
    const Segment& s = in.seg;
    Fitted f = fit_on(s, in, 0);
    const int d = int(long(s.n_detected) - long(s.n_pre));
    if (std::abs(d) > 3) {
      Fitted g = fit_on(shifted(s, d), in, 0);
      if (g.fit.sse_fit < f.fit.sse_fit) {
        g.fit.impact_shift += d;
        f = std::move(g);
      }
    }
    describe(f, in);
    return f;
  }

  void describe(Fitted& f, const CandidateInput& in) const override {
    const auto& s = in.seg;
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
    } else if (std::min(f.p[6] * f.p[5], f.p[1] * f.p[0]) * units::kTwoPi * window_s < 0.22) {
      f.fit.plausible = false;
      f.fit.note = "one of the two modes does not decay within the window (a persistent line)";
    }
  }
};

}  // namespace

namespace candidates {
const Candidate& second_mode() {
  static const SecondMode c;
  return c;
}
}  // namespace candidates

}  // namespace pfw::diagnose
