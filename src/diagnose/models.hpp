#pragma once
// The LSDOF baseline and the extended models of the catalogue as residual
// functors over a drop segment (pre-impact free fall + window), compared with
// the filtered record on a subset of samples (the fitted blocks).
#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

#include "ident/models.hpp"

#include "signal/butterworth.hpp"
#include "ident/lm_fit.hpp"

namespace pfw::diagnose {

// The segment every model is compared on, as timefit builds it.
struct Segment {
  std::vector<double> raw;       // record from n_pre samples before impact to window end
  std::vector<double> filtered;  // the whole record's sosfiltfilt over the segment (no edge effects)
  std::size_t n_pre = 0;         // samples before the impact sample
  std::size_t n_window = 0;      // window samples from n_pre on; the rest is a tail that keeps
                                 // the filter's end effect out of the window (modelled, not counted)
  double pre_level_mps2 = 0;     // free-fall plateau
  std::size_t n_fall = 0;        // first free-fall sample (the release); before it the hold
  double hold_level_mps2 = 0;    // mean of the hold before release (0 for an ideal record)
  double dt_s = 0, fs_hz = 0, gravity_mps2 = 9.80665;
  signal::Sos sos;
  std::optional<std::vector<double>> wheel_angle_rad;  // over the segment, when the record has it
  double rotation_hz = 0;                              // rpm / 60 (0: not spinning)
  std::vector<std::size_t> mask;                       // samples the residual uses (fitted blocks)
  std::vector<std::size_t> heldout;                    // held-out blocks (not used by the fit)
  // Impact samples (values of n_pre) a model may choose: timefit's search
  // range about the detected impact, widened by 3 samples on either side.
  std::size_t impact_lo = 0, impact_hi = 0;
  std::size_t n_detected = 0;  // the detected impact (ident::detect_impact) as an n_pre
};

// Signal model on a segment: residual = (filtfilt(signal) - filtered)[mask].
class SegmentModel : public ident::ResidualModel {
public:
  explicit SegmentModel(const Segment& s) : seg_(s) {}
  Eigen::Index num_residuals() const override { return Eigen::Index(seg_.mask.size()); }
  void residuals(const Eigen::VectorXd& p, Eigen::VectorXd& r) const override;
  // Filtered model minus filtered record over the whole segment.
  std::vector<double> full_residual(const Eigen::VectorXd& p) const;
  // Raw model acceleration over the whole segment.
  virtual void signal(const Eigen::VectorXd& p, std::vector<double>& out) const = 0;
  // The measured levels before impact: the hold, then the free fall.
  void fill_pre(std::vector<double>& out) const;
  const Segment& segment() const { return seg_; }

protected:
  const Segment& seg_;
};

// Baseline: A exp(-zeta wn t) cos(wd t + phi) + offset after impact.
// Params fn_hz, zeta, amplitude_mps2, phase_rad, offset_mps2 (as timefit).
class LsdofModel : public SegmentModel {
public:
  using SegmentModel::SegmentModel;
  std::vector<std::string> param_names() const override { return ident::LsdofDropModel::lsdof_param_names(); }
  Eigen::VectorXd lower_bounds() const override;
  Eigen::VectorXd upper_bounds() const override;
  Eigen::VectorXd typical_scale() const override;
  void signal(const Eigen::VectorXd& p, std::vector<double>& out) const override;
};

// rotation_locked of order k: baseline + B cos(k theta) + C sin(k theta) after
// impact, theta the wheel angle (measured, or 2 pi f_rot t). Params: the
// baseline's and line_cos_mps2, line_sin_mps2.
class RotationLockedModel : public LsdofModel {
public:
  RotationLockedModel(const Segment& s, int order) : LsdofModel(s), order_(order) {}
  std::vector<std::string> param_names() const override;  // the baseline's, line_cos_mps2, line_sin_mps2
  Eigen::VectorXd lower_bounds() const override;
  Eigen::VectorXd upper_bounds() const override;
  Eigen::VectorXd typical_scale() const override;
  void signal(const Eigen::VectorXd& p, std::vector<double>& out) const override;
  double angle(std::size_t i) const;  // wheel angle at segment sample i (after impact)
  int order() const { return order_; }

private:
  int order_;
};

// second_mode: baseline + A2 exp(-zeta2 wn2 t) cos(wd2 t + phi2).
class SecondModeModel : public LsdofModel {
public:
  using LsdofModel::LsdofModel;
  std::vector<std::string> param_names() const override;  // the baseline's, fn2_hz, zeta2, amplitude2_mps2, phase2_rad
  Eigen::VectorXd lower_bounds() const override;
  Eigen::VectorXd upper_bounds() const override;
  Eigen::VectorXd typical_scale() const override;
  void signal(const Eigen::VectorXd& p, std::vector<double>& out) const override;
};

// The single-degree-of-freedom drop ODE with one added effect, x up from the
// static equilibrium, integrated by RK4 (4 steps per sample) from x0, v0 at
// impact; the model signal is x'' + offset. Params: fn_hz, zeta, x0_m, v0_mps,
// offset_mps2, then the effect's parameters:
//   stiffness: restoring -wn^2 x (1 + b u + c u^2), u = x / x_ref: a quadratic
//              (asymmetric, e.g. Hertzian about its preload) and a cubic
//              (hardening c > 0, softening c < 0) term     (quadratic_coef, cubic_coef)
//   friction:  -a_f v / sqrt(v^2 + v_eps^2), a_f = friction_n / m   (friction_mps2)
//   contact:   x'' = max(-g_r, -wn^2 x - 2 zeta wn v) while x < g_r / wn^2
//              (in contact), -g_r otherwise (free flight)      (release_mps2);
//              params fn_hz, zeta, v0_mps, offset_mps2, release_mps2: the
//              impact is the touch-down, x0 = g_r / wn^2 (not fitted)
class OdeModel : public SegmentModel {
public:
  enum class Kind { stiffness, friction, contact };
  OdeModel(const Segment& s, Kind kind, double x_ref_m, double v_ref_mps)
      : SegmentModel(s), kind_(kind), x_ref_(x_ref_m), v_ref_(v_ref_mps) {}
  std::vector<std::string> param_names() const override;
  Eigen::VectorXd lower_bounds() const override;
  Eigen::VectorXd upper_bounds() const override;
  Eigen::VectorXd typical_scale() const override;
  void signal(const Eigen::VectorXd& p, std::vector<double>& out) const override;
  // Time after impact at which the modelled motion stops (|v| < 1 % of v_ref
  // for good), or -1 if it does not within the segment (friction).
  double stop_time_s(const Eigen::VectorXd& p) const;
  Kind kind() const { return kind_; }

  // State at impact and the sensor offset from the parameters.
  void initial(const Eigen::VectorXd& p, double& x, double& v, double& offset) const;

private:
  double accel(const Eigen::VectorXd& p, double x, double v) const;
  void advance_one_sample(const Eigen::VectorXd& p, double& x, double& v) const;
  Kind kind_;
  double x_ref_, v_ref_;
};

// A model with some of its parameters held at given values; the others
// (`free`, indices into the full vector) are fitted. m must outlive it.
class HeldParams : public ident::ResidualModel {
public:
  HeldParams(const ident::ResidualModel& m, Eigen::VectorXd full, std::vector<Eigen::Index> free)
      : m_(m), full_(std::move(full)), free_(std::move(free)) {}
  std::vector<std::string> param_names() const override;
  Eigen::Index num_residuals() const override { return m_.num_residuals(); }
  void residuals(const Eigen::VectorXd& q, Eigen::VectorXd& r) const override { m_.residuals(expand(q), r); }
  Eigen::VectorXd lower_bounds() const override { return pick(m_.lower_bounds()); }
  Eigen::VectorXd upper_bounds() const override { return pick(m_.upper_bounds()); }
  Eigen::VectorXd typical_scale() const override { return pick(m_.typical_scale()); }
  Eigen::VectorXd expand(const Eigen::VectorXd& q) const;  // free values -> full vector
  Eigen::VectorXd pick(const Eigen::VectorXd& p) const;    // full vector -> free values

private:
  const ident::ResidualModel& m_;
  Eigen::VectorXd full_;
  std::vector<Eigen::Index> free_;
};

// Initial state (x0, v0) of the linear ODE whose acceleration is
// A exp(-s t) cos(wd t + phi): a = -wn^2 x - 2 s v, a' = -wn^2 v - 2 s a.
void lsdof_initial_state(double fn_hz, double zeta, double amplitude, double phase, double& x0, double& v0);

}  // namespace pfw::diagnose
