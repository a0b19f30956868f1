// contact_loss: the wheel leaves the pad. The drop ODE with
// x'' = max(-g_r, -wn^2 x - 2 zeta wn v) while x < g_r / wn^2 (in contact:
// the pad pushes, never pulls) and -g_r otherwise (free flight). The impact
// is the touch-down, x0 = g_r / wn^2 (not fitted). Params: fn_hz, zeta,
// v0_mps, offset_mps2, release_mps2 (g_r).
#include <algorithm>
#include <cmath>
#include <limits>

#include "common/units.hpp"
#include "diagnose/candidate.hpp"

namespace pfw::diagnose {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

class ContactModel : public OdeModel {
public:
  using OdeModel::OdeModel;
  std::vector<std::string> param_names() const override {
    return {"fn_hz", "zeta", "v0_mps", "offset_mps2", "release_mps2"};
  }
  Eigen::VectorXd lower_bounds() const override {
    Eigen::VectorXd lo(5);
    lo << 0.3, 0.0, -kInf, -kInf, 0.1 * seg_.gravity_mps2;
    return lo;
  }
  Eigen::VectorXd upper_bounds() const override {
    Eigen::VectorXd hi(5);
    hi << 0.45 * seg_.fs_hz, 0.999, kInf, kInf, kInf;
    return hi;
  }
  Eigen::VectorXd typical_scale() const override {
    Eigen::VectorXd s(5);
    s << 1.0, 0.01, 0.1 * v_ref_, 0.1, 0.1;
    return s;
  }
  // The impact is the touch-down: the spring is unloaded, x0 = g_r / wn^2
  // above the equilibrium; fixing it (not fitting x0) keeps the bounce
  // sequence tied to the physics and the sum of squares far less rough.
  void initial(const Eigen::VectorXd& p, double& x, double& v, double& offset) const override {
    const double wn = units::kTwoPi * p[0];
    x = p[4] / (wn * wn);
    v = p[2];
    offset = p[3];
  }

protected:
  double accel(const Eigen::VectorXd& p, double x, double v) const override {
    const double wn = units::kTwoPi * p[0], wn2 = wn * wn, c = 2 * p[1] * wn;
    const double gr = p[4];
    if (x >= gr / wn2) return -gr;           // above the touch-down point: free flight
    return std::max(-gr, -wn2 * x - c * v);  // the pad pushes, never pulls
  }
};

// Touch-down speed of a free fall from the segment's release to its impact.
double touchdown_speed(const Segment& s) { return -s.gravity_mps2 * double(s.n_pre - s.n_fall) * s.dt_s; }

class ContactLoss final : public Candidate {
public:
  std::string name() const override { return "contact_loss"; }
  // The vector has the baseline's count (fn, zeta, v0, offset, g_r against
  // fn, zeta, A, phi, offset); the one extra is the touch-down sample, which
  // fixes x0 and is searched by the grid and the refinement as a parameter
  // of the physics. Counting it keeps the test conservative.
  int extra_params() const override { return 1; }
  int params_outside_model() const override { return 1; }
  // The model fixes x0 at the touch-down, so it cannot absorb an impact
  // sample chosen by the baseline one or two samples off: its impact is
  // always searched.
  bool always_refine_impact() const override { return true; }

  std::unique_ptr<SegmentModel> model(const Segment& s, const CandidateInput& in, int) const override {
    const auto sc = ode_scales(in.base.p);
    return std::make_unique<ContactModel>(s, sc.x_ref_m, sc.v_ref_mps);
  }

  // The baseline's frequency, damping and offset, falling freely onto the pad.
  std::vector<Eigen::VectorXd> starts(const Segment& s, const CandidateInput& in, int) const override {
    const auto& b = in.base.p;
    Eigen::VectorXd q0(5);
    q0 << b[0], b[1], touchdown_speed(s), b[4], s.gravity_mps2;
    return {q0};
  }

  // The impact sample is part of the model's physics, and so is the
  // touch-down speed g t_fall. timefit chose the impact with the LSDOF model,
  // which a bouncing record pulls by up to 6 samples; the detector's impact
  // (the first sample out of the free-fall band) is at or up to 3 samples
  // after the touch-down (its jump c v0 can be small). And a bouncing
  // record's sum of squares is rough in (fn, zeta, v0): every bounce's timing
  // depends on all earlier ones, and a free flight level g_r trades against
  // v0 (the same flight time 2 v0 / g_r). So:
  //   1. a grid over (impact, fn, zeta), the impact the baseline's or 0-3
  //      samples before the detector's, v0 = g t_fall for that impact, scored
  //      on the first 0.5 s (the first bounces);
  //   2. from the 3 best points, continuation over the first 0.3, 0.5, 0.8 and
  //      1.2 s with (fn, zeta, v0) fitted and g_r held at g (the flight level a
  //      free fall reads), then every parameter over the whole window; each
  //      grid point and the baseline are fitted directly as well (continuation
  //      can lose a record with few bounces);
  //   3. the impact of the best fit refined as for every candidate.
  // Starting 0-6 samples off the impact, or from timefit's v0, lost records of
  // the long sweep; so did letting g_r drift in the continuation
  // (docs/diagnosis.md).
  Fitted fit(const CandidateInput& in) const override {
    const Segment& s = in.seg;
    const auto sc = ode_scales(in.base.p);
    const double g = s.gravity_mps2;
    std::vector<int> shifts{0};
    for (int k = 0; k <= 3; ++k) {
      const int d = int(long(s.n_detected) - k - long(s.n_pre));
      if (impact_allowed(s, d) && std::find(shifts.begin(), shifts.end(), d) == shifts.end()) shifts.push_back(d);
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
      const ContactModel me(se, sc.x_ref_m, sc.v_ref_mps);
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
    const ident::LmOptions lm = diagnosis_lm_options();
    ident::LmOptions lc;  // the continuation's steps: each only moves the fit on
    lc.max_iterations = 40;
    double best_sse = std::numeric_limits<double>::infinity();
    Eigen::VectorXd best_p;
    int best_shift = 0;
    auto full_fit = [&](int d, const Eigen::VectorXd& st) {
      const Segment sd = shifted(s, d);
      const ContactModel md(sd, sc.x_ref_m, sc.v_ref_mps);
      auto fr = ident::lm_fit(md, st, lm);
      if (std::isfinite(fr.sse) && fr.sse < best_sse) {
        best_sse = fr.sse;
        best_p = fr.p;
        best_shift = d;
      }
    };
    full_fit(0, starts(s, in, 0).front());
    for (const auto& pt : grid) {
      const Segment sd = shifted(s, pt.shift);
      Eigen::VectorXd q = pt.q;
      for (double span_s : {0.3, 0.5, 0.8, 1.2}) {
        const Segment part = truncated(sd, sd.n_pre + std::size_t(std::lround((span_s + kTailS) / s.dt_s)) + 8);
        const ContactModel mp(part, sc.x_ref_m, sc.v_ref_mps);
        const HeldParams hp(mp, q, {0, 1, 2});
        q = hp.expand(ident::lm_fit(hp, hp.pick(q), lc).p);
      }
      full_fit(pt.shift, q);
      full_fit(pt.shift, pt.q);
    }
    const Segment sb = shifted(s, best_shift);
    const ContactModel mb(sb, sc.x_ref_m, sc.v_ref_mps);
    const Refine r = refine(in, 0);
    Fitted f = fit_best(mb, {best_p}, name(), in.opt, &r);
    f.fit.impact_shift += best_shift;
    describe(f, in);
    return f;
  }

  void describe(Fitted& f, const CandidateInput& in) const override {
    const auto& p = f.p;
    // The fitted model on its own impact, for the flights.
    const Segment sf = shifted(in.seg, f.fit.impact_shift);
    const auto sc = ode_scales(in.base.p);
    const ContactModel mf(sf, sc.x_ref_m, sc.v_ref_mps);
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
    const double fall = std::abs(in.seg.pre_level_mps2);
    if (flight == 0) {
      f.fit.plausible = false;
      f.fit.note = "the fitted model never leaves the pad";
    } else if (std::abs(p[4] / fall - 1.0) > 0.25) {
      f.fit.plausible = false;
      f.fit.note = "the flight level differs from the record's free fall by more than 25 %";
    }
  }
};

}  // namespace

namespace candidates {
const Candidate& contact_loss() {
  static const ContactLoss c;
  return c;
}
}  // namespace candidates

}  // namespace pfw::diagnose
