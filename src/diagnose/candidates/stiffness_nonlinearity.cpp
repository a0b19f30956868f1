// stiffness_nonlinearity: the drop ODE with a restoring force
// -wn^2 x (1 + b u + c u^2), u = x / x_ref: a quadratic (asymmetric, e.g.
// Hertzian about its preload) and a cubic (hardening c > 0, softening c < 0)
// term. Params: the ODE's fn_hz, zeta, x0_m, v0_mps, offset_mps2, then
// quadratic_coef, cubic_coef.
#include <algorithm>
#include <cmath>

#include "common/units.hpp"
#include "diagnose/candidate.hpp"

namespace pfw::diagnose {
namespace {

class StiffnessModel : public OdeModel {
public:
  using OdeModel::OdeModel;
  std::vector<std::string> param_names() const override {
    return extended(state_param_names(), {"quadratic_coef", "cubic_coef"});
  }
  // Polynomial coefficients within +-2 at the reference amplitude: beyond that
  // the restoring force changes sign inside the motion (no longer a spring).
  Eigen::VectorXd lower_bounds() const override { return extended(state_lower_bounds(), {-2.0, -2.0}); }
  Eigen::VectorXd upper_bounds() const override { return extended(state_upper_bounds(), {2.0, 2.0}); }
  Eigen::VectorXd typical_scale() const override { return extended(state_typical_scale(), {0.01, 0.01}); }

protected:
  double accel(const Eigen::VectorXd& p, double x, double v) const override {
    const double wn = units::kTwoPi * p[0], wn2 = wn * wn, c = 2 * p[1] * wn;
    const double u = x / x_ref_;
    return -wn2 * x * (1.0 + p[5] * u + p[6] * u * u) - c * v;
  }
};

class StiffnessNonlinearity final : public Candidate {
public:
  std::string name() const override { return "stiffness_nonlinearity"; }
  int extra_params() const override { return 2; }

  std::unique_ptr<SegmentModel> model(const Segment& s, const CandidateInput& in, int) const override {
    const auto sc = ode_scales(in.base.p);
    return std::make_unique<StiffnessModel>(s, sc.x_ref_m, sc.v_ref_mps);
  }

  // (0, 0) is the baseline; hardening and softening starts as well, since a
  // strong nonlinearity moves the frequency out of the basin of (0, 0).
  std::vector<Eigen::VectorXd> starts(const Segment&, const CandidateInput& in, int) const override {
    const auto& b = in.base.p;
    const auto sc = ode_scales(b);
    std::vector<Eigen::VectorXd> starts;
    for (double c3 : {0.0, 0.5, -0.3}) {
      Eigen::VectorXd q(7);
      q << b[0], b[1], sc.x0_m, sc.v0_mps, b[4], 0.0, c3;
      starts.push_back(q);
    }
    return starts;
  }

  void describe(Fitted& f, const CandidateInput& in) const override {
    const auto& p = f.p;
    f.fit.parameters.emplace_back("reference_amplitude_m", ode_scales(in.base.p).x_ref_m);
    // Local exponent of the restoring force at the reference amplitude,
    // d ln F / d ln x at u = 1 (1: linear, 1.5: Hertzian, < 1 softening).
    const double b1 = p[5], c3 = p[6];
    f.fit.parameters.emplace_back("stiffness_exponent", 1.0 + (b1 + 2 * c3) / std::max(1e-6, 1 + b1 + c3));
    // Frequency shift at the reference amplitude, by Lindstedt-Poincare for
    // x'' + wn^2 (x + b x^2 / A + c x^3 / A^2) = 0: 3 c / 8 - 5 b^2 / 12.
    f.fit.signature_name = "frequency_shift_at_reference";
    f.fit.signature_value = 3.0 * c3 / 8.0 - 5.0 * b1 * b1 / 12.0;
  }
};

}  // namespace

namespace candidates {
const Candidate& stiffness_nonlinearity() {
  static const StiffnessNonlinearity c;
  return c;
}
}  // namespace candidates

}  // namespace pfw::diagnose
