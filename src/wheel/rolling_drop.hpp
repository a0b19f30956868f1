#pragma once
// The rolling drop test in silico: the wheel (spheres, carcass, rim) in the
// DEM, the arm and hub in the rig, stepped together, through the sequence of
// the thesis's test:
//   hold   the arm pinned with the wheel clear of the pad, spinning at the
//          set rpm, until the charge is steady (DropConfig: its kinetic energy
//          in the rim frame, averaged over one revolution, changes by less
//          than steady_tolerance between successive revolutions);
//   fall   the pad is placed drop_height_m below the carcass's lowest point
//          and the arm released;
//   contact from the first pad contact, for after_impact_s;
//   done.
// Per step (explicit, staggered; see rig.hpp and carcass.hpp):
//   rig:     the loads of the last step on the hub -> pose at t + dt
//   carcass: from the pose at t to the pose at t + dt, spheres' forces held
//   DEM:     rim and carcass placed at t + dt -> the spheres' new forces
//   loads:   rim wall + carcass (beads, rim contacts; pad for `rigid`) -> hub
// Sensors are sampled every step through their anti-alias filters and kept
// every steps_per_sample steps.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "signal/butterworth.hpp"
#include "rig/rig.hpp"
#include "wheel/wheel_model.hpp"

namespace pfw::wheel {

enum class DropPhase { hold, fall, contact, done };
const char* phase_name(DropPhase p);
// The hold's steady-test window: one revolution, or 0.5 s at 0 rpm.
double steady_window_s(const DropConfig& d);

// One sensor sample (500 Hz by default), after the anti-alias filters.
struct SensorSample {
  double time_s = 0;
  double accel_arm_mps2 = 0;      // raw accelerometer on the arm (vertical, kinematic: -g in free fall)
  double accel_record_mps2 = 0;   // the same with the thesis's gain (x 1.2626): the record's channel
  double accel_centre_mps2 = 0;   // the hub centre's vertical acceleration
  double wheel_angle_rad = 0;     // in [0, 2 pi), not filtered
  double wheel_speed_rpm = 0;
  double pad_force_n = 0;         // vertical force of the pad on the carcass
  std::vector<double> carcass_radius_m;  // at DropConfig::radius_probe_angles_deg
  int phase = 0;                  // DropPhase
  void save_state(state::Writer& w) const { state_fields(w, *this); }
  void load_state(state::Reader& r) { state_fields(r, *this); }
  template <class Archive, class Self>
  static void state_fields(Archive& ar, Self& s) {
    ar.field("time_s", s.time_s); ar.field("accel_arm_mps2", s.accel_arm_mps2);
    ar.field("accel_record_mps2", s.accel_record_mps2); ar.field("accel_centre_mps2", s.accel_centre_mps2);
    ar.field("wheel_angle_rad", s.wheel_angle_rad); ar.field("wheel_speed_rpm", s.wheel_speed_rpm);
    ar.field("pad_force_n", s.pad_force_n); ar.field("carcass_radius_m", s.carcass_radius_m);
    ar.field("phase", s.phase);
  }
};

// Energy of the whole system, J: spheres, carcass, rig; and the work of the
// only outside source, the motor. Balance: total_j() - motor_work_j stays
// constant (closes to the coupling's and integrators' error).
struct SystemEnergy {
  double kinetic_j = 0, potential_j = 0, elastic_j = 0, dissipated_j = 0;
  double stiffness_work_j = 0;  // the Mindlin model's own imbalance (diagnostics.hpp)
  double motor_work_j = 0;
  double spheres_kinetic_j = 0, carcass_kinetic_j = 0, rig_kinetic_j = 0;
  double dissipated_spheres_j = 0, dissipated_carcass_j = 0;
  double dissipated_rig_j = 0;  // the chassis dashpot's (rig.chassis_damping_ns_per_m; 0 without)
  double balance_j() const { return kinetic_j + potential_j + elastic_j + dissipated_j - stiffness_work_j - motor_work_j; }
};

// Wall time spent in each stage of the drop test's step, s, and the steps
// taken: per phase of the sequence (timing()) or over the whole run
// (timing_total()). The DEM's own split (StageTiming) is part of it. For
// `pfwheel bench` and the run's summary: where a drop test spends its time.
struct DropStageTiming {
  std::int64_t steps = 0;
  std::int64_t neighbour_builds = 0, neighbour_builds_for_meshes = 0;  // Simulation's, in these steps
  double rig_s = 0;          // the Bullet rig's step and the loads handed to it
  double carcass_s = 0;      // the net: links, pad and rim contacts, both half steps
  double mesh_update_s = 0;  // the rim and carcass placed in the DEM (poses, mesh nodes)
  double dem_s = 0;          // Simulation::step: the spheres, their walls and the carcass mesh
  StageTiming dem;           // its split
  double sensors_s = 0;      // sensor channels and their anti-alias filters
  double escapes_s = 0;      // the screening for spheres outside the carcass
  double sequence_s = 0;     // the hold's steady test, release, impact
  double total_s() const { return rig_s + carcass_s + mesh_update_s + dem_s + sensors_s + escapes_s + sequence_s; }
  DropStageTiming& operator+=(const DropStageTiming& o);
  DropStageTiming operator-(const DropStageTiming& o) const;
};

class RollingDrop {
public:
  explicit RollingDrop(const WheelRunConfig& cfg);

  void step();
  bool done() const { return phase_ == DropPhase::done; }
  DropPhase phase() const { return phase_; }
  double time_s() const { return sim().time_s(); }
  // Simulated time the hold ends at, at the latest (an ensemble drop's
  // release time, or the first steady-test window's end past spin_max_s).
  double max_hold_end_s() const;
  // Simulated time the sequence will reach at most, as far as it is known
  // now (for progress and ETA): the longest hold and fall, then the release
  // plus the longest fall, then the impact plus after_impact_s (exact).
  double max_time_s() const;
  // Whether max_time_s() is still a bound (before the impact), not the end.
  bool max_time_is_bound() const { return phase_ == DropPhase::hold || phase_ == DropPhase::fall; }

  const Simulation& sim() const { return *model_.sim; }
  // For timing only: the same results at any choice (Simulation).
  void set_contact_law_vectors(ContactLawVectors v) { model_.sim->set_contact_law_vectors(v); }
  const WheelModel& model() const { return model_; }
  const rig::Rig& rig() const { return rig_; }
  const Carcass& carcass() const { return *model_.carcass; }
  const std::vector<SensorSample>& samples() const { return samples_; }
  SystemEnergy energy() const;
  std::int64_t escaped() const { return escaped_; }
  double release_time_s() const { return release_s_; }
  // Whether the hold ended on the steady criterion (false: at spin_max_s).
  bool steady_reached() const { return steady_reached_; }
  // The spun-up state of an ensemble. hold_until_ready(): where the hold
  // would end (steady, or spin_max_s), the wheel is not released but stays
  // held, and ready_to_release() turns true: the state to save. Then, on
  // that state (or a copy restored from it), release_after(delay_s) releases
  // it delay_s later, still held and spinning until then (0: at once, so
  // that a drop released at 0 is the plain run's, bit for bit).
  void hold_until_ready() { hold_until_ready_ = true; }
  bool ready_to_release() const { return ready_; }
  void release_after(double delay_s);
  // The trunk of an ensemble: holds on, spinning, until time_s() reaches t_s
  // (the step on which release_after(t_s - time_s()) would have released),
  // and stays held. release_after(0) on this state (or a copy restored from
  // it) then gives the drop that release_after(t_s - time_s()) gives, bit for
  // bit, so each drop of an ensemble goes on from the last one's release
  // instead of holding again from the spun-up state. Returns false, held
  // short of t_s, if stop() (checked every step) asks it to stop.
  bool hold_to(double t_s, const std::function<bool()>& stop = {});
  // Seconds of one steady-test window: a revolution, or 0.5 s at rest.
  double window_s() const { return window_s_; }
  double impact_time_s() const { return impact_s_; }
  double pad_height_m() const { return pad_.y_m; }
  bool pad_present() const { return pad_.present; }
  // Where the release puts the pad: drop_height_m below the carcass's lowest
  // point (its nodes' contact radius included), as the wheel stands now.
  double pad_height_if_released_m() const;
  // The wheel's mass as the identification takes it (the thesis's m): rim
  // and hub, carcass, charge, kg.
  double wheel_mass_kg() const;
  RimPose pose() const { return pose_; }
  // Indexed by DropPhase (the phase a step began in).
  const std::array<DropStageTiming, 4>& timing() const { return timing_; }
  DropStageTiming timing_total() const;
  // The whole test's state (common/state_archive.hpp): the DEM, the
  // carcass, the rig, the sequence and the sensors with their filters. A
  // RollingDrop built from the same config and given it goes on bit for bit
  // as the saved one would have (the saved spun-up state and the
  // checkpoints of src/io/checkpoint.hpp). The stage timings travel with it
  // (wall-clock figures, no result depends on them).
  void save_state(state::Writer& w) const { state_fields(w, *this); }
  void load_state(state::Reader& r) { state_fields(r, *this); }

private:
  template <class Archive, class Self>
  static void state_fields(Archive& ar, Self& s) {
    ar.object("dem", *s.model_.sim);
    ar.object("carcass", *s.model_.carcass);
    ar.object("rig", s.rig_);
    ar.field("pose", s.pose_); ar.field("pad", s.pad_); ar.field("phase", s.phase_);
    ar.field("release_s", s.release_s_); ar.field("impact_s", s.impact_s_);
    ar.field("hold_until_ready", s.hold_until_ready_); ar.field("ready", s.ready_);
    ar.field("release_at_s", s.release_at_s_);
    ar.field("escaped", s.escaped_); ar.field("steady_reached", s.steady_reached_);
    ar.field("window_sum_j", s.window_sum_j_); ar.field("last_window_mean_j", s.last_window_mean_j_);
    ar.field("window_count", s.window_count_); ar.field("window_start_s", s.window_start_s_);
    ar.field("aa_state", s.aa_state_); ar.field("samples", s.samples_);
    ar.field("accel_arm_mps2", s.accel_arm_mps2_); ar.field("accel_record_mps2", s.accel_record_mps2_);
    ar.field("accel_centre_mps2", s.accel_centre_mps2_);
    ar.field("timing", s.timing_);
  }
  void sample_sensors();
  void check_escapes();
  void update_phase();
  void release();
  double charge_relative_kinetic_j() const;

  WheelRunConfig cfg_;
  WheelModel model_;
  rig::Rig rig_;
  RimPose pose_;
  Pad pad_;
  DropPhase phase_ = DropPhase::hold;
  double release_s_ = -1, impact_s_ = -1;
  bool hold_until_ready_ = false, ready_ = false;
  double release_at_s_ = -1;  // release_after's time (< 0: none)
  std::int64_t escaped_ = 0;
  bool steady_reached_ = false;
  // Steady-state test while held.
  double window_s_ = 0, window_sum_j_ = 0, last_window_mean_j_ = -1;
  std::int64_t window_count_ = 0;
  double window_start_s_ = 0;
  // Sensors: one causal anti-alias filter state per filtered channel.
  signal::Sos aa_;
  std::vector<std::vector<double>> aa_state_;  // per channel: 2 values per section
  std::vector<SensorSample> samples_;
  double accel_arm_mps2_ = 0, accel_record_mps2_ = 0, accel_centre_mps2_ = 0;  // over the last DEM step
  std::array<DropStageTiming, 4> timing_;
};

}  // namespace pfw::wheel
