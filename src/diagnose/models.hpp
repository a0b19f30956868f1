#pragma once
// The LSDOF baseline and the model families of the catalogue as residual
// functors over a drop segment (pre-impact free fall + window), compared with
// the filtered record on a subset of samples (the fitted blocks). Each
// candidate's own model lives in its file under src/diagnose/candidates/.
#include <Eigen/Dense>
#include <initializer_list>
#include <string>
#include <vector>

#include "diagnose/segment.hpp"
#include "ident/lm_fit.hpp"
#include "ident/models.hpp"

namespace pfw::diagnose {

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
// Params fn_hz, zeta, amplitude_mps2, phase_rad, offset_mps2 (as timefit),
// fn within 0.3 Hz to 0.45 fs.
class LsdofModel : public SegmentModel {
public:
  using SegmentModel::SegmentModel;
  std::vector<std::string> param_names() const override { return ident::LsdofResponse::param_names(); }
  Eigen::VectorXd lower_bounds() const override { return response().lower_bounds(); }
  Eigen::VectorXd upper_bounds() const override { return response().upper_bounds(); }
  Eigen::VectorXd typical_scale() const override { return ident::LsdofResponse::typical_scale(); }
  void signal(const Eigen::VectorXd& p, std::vector<double>& out) const override;

private:
  ident::LsdofResponse response() const { return {0.3, 0.45 * seg_.fs_hz}; }
};

// The single-degree-of-freedom drop ODE with one added effect, x up from the
// static equilibrium, integrated by RK4 from its state at impact; the model
// signal is x'' + offset. Params by default fn_hz, zeta, x0_m, v0_mps,
// offset_mps2 (state_param_names and the state_* boxes), then the effect's;
// the effect gives the acceleration (candidates/stiffness_nonlinearity.cpp,
// dry_friction.cpp, contact_loss.cpp).
class OdeModel : public SegmentModel {
public:
  OdeModel(const Segment& s, double x_ref_m, double v_ref_mps) : SegmentModel(s), x_ref_(x_ref_m), v_ref_(v_ref_mps) {}
  void signal(const Eigen::VectorXd& p, std::vector<double>& out) const override;
  // Time after impact at which the modelled motion stops (|v| < 1 % of v_ref
  // for good), or -1 if it does not within the segment.
  double stop_time_s(const Eigen::VectorXd& p) const;
  // State at impact and the sensor offset from the parameters.
  virtual void initial(const Eigen::VectorXd& p, double& x, double& v, double& offset) const;

protected:
  virtual double accel(const Eigen::VectorXd& p, double x, double v) const = 0;
  static std::vector<std::string> state_param_names();
  Eigen::VectorXd state_lower_bounds() const;
  Eigen::VectorXd state_upper_bounds() const;
  Eigen::VectorXd state_typical_scale() const;
  double x_ref_, v_ref_;

private:
  void advance_one_sample(const Eigen::VectorXd& p, double& x, double& v) const;
};

// The baseline's motion at impact as the ODE models take it: the state
// (x0, v0) of the linear ODE whose acceleration is the baseline's, and the
// reference amplitude and speed (the motion's scale) the effects are written in.
struct OdeScales {
  double x0_m = 0, v0_mps = 0, x_ref_m = 0, v_ref_mps = 0;
};
OdeScales ode_scales(const Eigen::VectorXd& baseline_p);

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

// A parameter vector, box or name list with the extension's entries appended.
Eigen::VectorXd extended(const Eigen::VectorXd& base, std::initializer_list<double> more);
std::vector<std::string> extended(std::vector<std::string> base, std::initializer_list<const char*> more);

}  // namespace pfw::diagnose
