// rotation_locked: a line locked to the wheel's rotation (an out-of-round or
// unbalanced wheel, the carcass's bulges rolled out): baseline
// + B cos(k theta) + C sin(k theta) after impact, theta the wheel angle
// (measured, or 2 pi f_rot t). Its variants are the orders k = 1..kmax
// (k f_rot <= max_line_hz).
#include <cmath>
#include <limits>

#include "common/units.hpp"
#include "diagnose/candidate.hpp"
#include "ident/varpro.hpp"

namespace pfw::diagnose {
namespace {

// Params: the baseline's, line_cos_mps2, line_sin_mps2.
class RotationLockedModel : public LsdofModel {
public:
  RotationLockedModel(const Segment& s, int order) : LsdofModel(s), order_(order) {}
  std::vector<std::string> param_names() const override {
    return extended(LsdofModel::param_names(), {"line_cos_mps2", "line_sin_mps2"});
  }
  Eigen::VectorXd lower_bounds() const override { return extended(LsdofModel::lower_bounds(), {-kInf, -kInf}); }
  Eigen::VectorXd upper_bounds() const override { return extended(LsdofModel::upper_bounds(), {kInf, kInf}); }
  Eigen::VectorXd typical_scale() const override { return extended(LsdofModel::typical_scale(), {0.1, 0.1}); }
  void signal(const Eigen::VectorXd& p, std::vector<double>& out) const override {
    LsdofModel::signal(p.head(5), out);
    for (std::size_t i = seg_.n_pre; i < out.size(); ++i) {
      const double th = order_ * angle(i);
      out[i] += p[5] * std::cos(th) + p[6] * std::sin(th);
    }
  }
  // Wheel angle at segment sample i.
  double angle(std::size_t i) const {
    if (seg_.wheel_angle_rad) return (*seg_.wheel_angle_rad)[i];
    return units::kTwoPi * seg_.rotation_hz * double(i) * seg_.dt_s;
  }

private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  int order_;
};

class RotationLocked final : public Candidate {
public:
  std::string name() const override { return "rotation_locked"; }
  int extra_params() const override { return 2; }

  std::string not_applicable(const CandidateInput& in) const override {
    if (!(in.seg.rotation_hz > 0)) return "the wheel is not spinning (rpm 0 or missing, no wheel_angle_rad)";
    if (max_order(in) < 1) return "rotation frequency above the analysed band";
    return {};
  }
  int num_variants(const CandidateInput& in) const override { return max_order(in); }

  std::unique_ptr<SegmentModel> model(const Segment& s, const CandidateInput&, int v) const override {
    return std::make_unique<RotationLockedModel>(s, v + 1);
  }

  // The baseline with the line's linear parts solved on its residual.
  std::vector<Eigen::VectorXd> starts(const Segment& s, const CandidateInput& in, int v) const override {
    const int k = v + 1;
    const auto& base = in.base;
    const std::size_t n = s.raw.size();
    const RotationLockedModel m(s, k);
    const auto r0 = LsdofModel(s).full_residual(base.p);
    std::vector<double> y(r0.size());
    for (std::size_t i = 0; i < y.size(); ++i) y[i] = -r0[i];
    std::vector<double> c(n, 0.0), sn(n, 0.0);
    for (std::size_t i = s.n_pre; i < n; ++i) {
      c[i] = std::cos(k * m.angle(i));
      sn[i] = std::sin(k * m.angle(i));
    }
    const auto c_f = signal::sosfiltfilt(s.sos, c), sn_f = signal::sosfiltfilt(s.sos, sn);
    const Eigen::VectorXd bc = ident::project_filtered({&c_f, &sn_f}, y, s.mask).coef;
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
      std::vector<double> pre, one(n, 0.0);
      m.fill_pre(pre);
      for (std::size_t i = s.n_pre; i < n; ++i) {
        pre[i] = 0.0;
        one[i] = 1.0;
      }
      const auto yt = ident::minus_filtered(s.sos, s.filtered, pre);
      const auto one_f = signal::sosfiltfilt(s.sos, one);
      double best = std::numeric_limits<double>::infinity();
      Eigen::VectorXd pb = p0;
      constexpr int kNf = 36;  // log grid 1 Hz to max_line_hz
      for (int j = 0; j < kNf; ++j) {
        const double fn = ident::log_grid_hz(in.opt.max_line_hz, j, kNf);
        if (std::abs(fn / (k * s.rotation_hz) - 1.0) < 0.1) continue;  // the line itself
        for (double z : {0.01, 0.03, 0.1, 0.2, 0.3, 0.5}) {
          std::vector<double> mc, ms;
          ident::decaying_mode_basis(fn, z, n, s.n_pre, s.dt_s, mc, ms);
          const auto mc_f = signal::sosfiltfilt(s.sos, mc), ms_f = signal::sosfiltfilt(s.sos, ms);
          const Eigen::VectorXd cf = ident::project_filtered({&mc_f, &ms_f, &one_f, &c_f, &sn_f}, yt, s.mask).coef;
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
    return starts;
  }

  void describe(Fitted& f, const CandidateInput& in) const override {
    const int order = f.variant + 1;
    const auto& p = f.p;
    const double amp = std::hypot(p[5], p[6]);
    f.fit.note = "order " + std::to_string(order);
    f.fit.parameters = {{"fn_hz", p[0]},
                        {"zeta", p[1]},
                        {"amplitude_mps2", p[2]},
                        {"phase_rad", p[3]},
                        {"offset_mps2", p[4]},
                        {"order", double(order)},
                        {"rotation_hz", in.seg.rotation_hz},
                        {"line_hz", order * in.seg.rotation_hz},
                        {"line_amplitude_mps2", amp},
                        {"line_phase_rad", std::atan2(-p[6], p[5])},
                        {"phase_locked_to_wheel_angle", in.seg.wheel_angle_rad ? 1.0 : 0.0}};
    f.fit.signature_name = "line_amplitude_mps2";
    f.fit.signature_value = amp;
  }

private:
  static int max_order(const CandidateInput& in) {
    return std::min(in.opt.max_order, int(std::floor(in.opt.max_line_hz / in.seg.rotation_hz)));
  }
};

}  // namespace

namespace candidates {
const Candidate& rotation_locked() {
  static const RotationLocked c;
  return c;
}
}  // namespace candidates

}  // namespace pfw::diagnose
