// dry_friction: the drop ODE with Coulomb friction -a_f v / sqrt(v^2 + v_eps^2),
// a_f = friction_n / m. Params: the ODE's fn_hz, zeta, x0_m, v0_mps,
// offset_mps2, then friction_mps2.
#include <cmath>
#include <limits>

#include "common/units.hpp"
#include "diagnose/candidate.hpp"

namespace pfw::diagnose {
namespace {

// Coulomb friction regularised as v / sqrt(v^2 + v_eps^2) (a smooth sign
// without a transcendental call: the fit evaluates it ~10^7 times), v_eps =
// 1e-3 of the impact-velocity scale: sticks to within 0.1 % of the motion's speed.
constexpr double kFrictionEps = 1e-3;

class FrictionModel : public OdeModel {
public:
  using OdeModel::OdeModel;
  std::vector<std::string> param_names() const override { return extended(state_param_names(), {"friction_mps2"}); }
  Eigen::VectorXd lower_bounds() const override { return extended(state_lower_bounds(), {0.0}); }
  Eigen::VectorXd upper_bounds() const override {
    return extended(state_upper_bounds(), {std::numeric_limits<double>::infinity()});
  }
  Eigen::VectorXd typical_scale() const override { return extended(state_typical_scale(), {0.1}); }

protected:
  double accel(const Eigen::VectorXd& p, double x, double v) const override {
    const double wn = units::kTwoPi * p[0], wn2 = wn * wn, c = 2 * p[1] * wn;
    const double e = kFrictionEps * v_ref_;
    return -wn2 * x - c * v - p[5] * v / std::sqrt(v * v + e * e);
  }
};

class DryFriction final : public Candidate {
public:
  std::string name() const override { return "dry_friction"; }
  int extra_params() const override { return 1; }

  std::unique_ptr<SegmentModel> model(const Segment& s, const CandidateInput& in, int) const override {
    const auto sc = ode_scales(in.base.p);
    return std::make_unique<FrictionModel>(s, sc.x_ref_m, sc.v_ref_mps);
  }

  // The baseline without friction, and all the decay by friction: the
  // acceleration amplitude falls 4 a_f per cycle; reaching zero at 3 time
  // constants gives a_f = A s / (12 fd).
  std::vector<Eigen::VectorXd> starts(const Segment&, const CandidateInput& in, int) const override {
    const auto& b = in.base.p;
    const auto sc = ode_scales(b);
    const double wn = units::kTwoPi * b[0];
    Eigen::VectorXd p0(6);
    std::vector<Eigen::VectorXd> starts;
    p0 << b[0], b[1], sc.x0_m, sc.v0_mps, b[4], 0.0;
    starts.push_back(p0);
    const double s_dec = b[1] * wn, fd = b[0] * std::sqrt(1 - b[1] * b[1]);
    p0 << b[0], 0.2 * b[1], sc.x0_m, sc.v0_mps, b[4], std::abs(b[2]) * s_dec / (12.0 * fd);
    starts.push_back(p0);
    return starts;
  }

  void describe(Fitted& f, const CandidateInput& in) const override {
    const auto& p = f.p;
    // The fitted model on its own impact, for the stop time.
    const Segment sf = shifted(in.seg, f.fit.impact_shift);
    const auto sc = ode_scales(in.base.p);
    const FrictionModel mf(sf, sc.x_ref_m, sc.v_ref_mps);
    f.fit.parameters.emplace_back("friction_n", p[5] * in.ident.mass_kg);
    f.fit.parameters.emplace_back("stop_time_s", mf.stop_time_s(p));
    f.fit.signature_name = "stop_time_s";  // -1: the model does not stop in the window
    f.fit.signature_value = mf.stop_time_s(p);
  }
};

}  // namespace

namespace candidates {
const Candidate& dry_friction() {
  static const DryFriction c;
  return c;
}
}  // namespace candidates

}  // namespace pfw::diagnose
