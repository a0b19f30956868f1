#pragma once
// The residual functors of the identification stage.
#include <string>
#include <vector>

#include "ident/lm_fit.hpp"

namespace pfw::ident {

// PIA step 3: A exp(-alpha t) against the Hilbert envelope y(t). Params (A,
// alpha). Residuals are relative, (A exp(-alpha t) - y) / y: every part of
// the decay counts alike, not only its first, largest samples. Needs y > 0
// (fit_envelope passes only positive samples).
class ExpDecayModel : public ResidualModel {
public:
  ExpDecayModel(std::vector<double> t_s, std::vector<double> y) : t_(std::move(t_s)), y_(std::move(y)) {}
  std::vector<std::string> param_names() const override { return {"amplitude", "alpha_per_s"}; }
  Eigen::Index num_residuals() const override { return Eigen::Index(t_.size()); }
  void residuals(const Eigen::VectorXd& p, Eigen::VectorXd& r) const override;
  bool jacobian(const Eigen::VectorXd& p, Eigen::MatrixXd& J) const override;

private:
  std::vector<double> t_, y_;
};

// LSDOF drop response, acceleration after impact (t >= 0, t from the first
// sample after impact): A exp(-zeta wn t) cos(wd t + phi) + offset,
// wn = 2 pi fn, wd = wn sqrt(1 - zeta^2). This is the general solution of
// m z'' + c z' + k z = const for any impact velocity and static deflection
// (docs/identification.md derives it); the offset takes a sensor bias.
double lsdof_drop_accel(double t_s, double fn_hz, double zeta, double amplitude, double phase_rad, double offset);

// The LSDOF drop response as every model of it parametrises it (timefit's
// here, the diagnosis's baseline and its additive extensions): params fn_hz,
// zeta, amplitude_mps2, phase_rad, offset_mps2, in a box whose frequency
// bounds are the model's own. zeta stays in the underdamped range the model
// describes (zeta -> 1 makes wd -> 0 and the model degenerate).
struct LsdofResponse {
  double fn_min_hz = 0, fn_max_hz = 0;
  static std::vector<std::string> param_names() {
    return {"fn_hz", "zeta", "amplitude_mps2", "phase_rad", "offset_mps2"};
  }
  Eigen::VectorXd lower_bounds() const;
  Eigen::VectorXd upper_bounds() const;
  static Eigen::VectorXd typical_scale();
  // out[i] = lsdof_drop_accel at t = (i - n0) dt for n0 <= i < out.size();
  // the samples before n0 are left as they are.
  static void after_impact(const Eigen::VectorXd& p, std::size_t n0, double dt_s, std::vector<double>& out);
};

// timefit: the LSDOF response after impact, the free-fall level before it, the
// whole segment passed through the PIA filter and compared with the filtered
// record. Params as LsdofResponse, fn within 1e-3 Hz to fs / 2.
class LsdofDropModel : public FilteredSegmentModel {
public:
  // raw_segment: the record from n_pre samples before impact to the end of
  // the window; pre_level: the free-fall plateau (about -g) read off the record.
  LsdofDropModel(signal::Sos sos, std::vector<double> raw_segment, std::size_t n_pre, double pre_level_mps2,
                 double dt_s, double fs_hz);
  std::vector<std::string> param_names() const override { return LsdofResponse::param_names(); }
  Eigen::VectorXd lower_bounds() const override { return response().lower_bounds(); }
  Eigen::VectorXd upper_bounds() const override { return response().upper_bounds(); }
  Eigen::VectorXd typical_scale() const override { return LsdofResponse::typical_scale(); }
  void signal(const Eigen::VectorXd& p, std::vector<double>& out) const override;
  std::size_t n_pre() const { return n_pre_; }
  std::size_t size() const { return n_; }
  double pre_level() const { return pre_level_; }
  double dt() const { return dt_; }

private:
  // fn > 0, below the Nyquist frequency.
  LsdofResponse response() const { return {1e-3, 0.5 * fs_}; }
  std::size_t n_, n_pre_;
  double pre_level_, dt_, fs_;
};

}  // namespace pfw::ident
