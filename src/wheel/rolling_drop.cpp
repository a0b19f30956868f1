#include "wheel/rolling_drop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/units.hpp"

namespace pfw::wheel {

namespace {

rig::RigConfig rig_config(const WheelRunConfig& cfg, const RimPose& start, const WheelModel& model) {
  const Carcass& carcass = *model.carcass;
  const double step_s = model.time_step.step_s;
  rig::RigConfig r = cfg.rig;
  // What the DEM hangs on the hub (the charge, the carcass but its beads):
  // the chassis spring carries it too at the start (its preload).
  r.chassis_carried_mass_kg = model.charge_mass_kg + carcass.total_mass_kg() - carcass.bead_mass_kg();
  r.hub_start_m = start.centre_m;
  r.pivot_m = start.centre_m + cfg.rig.pivot_m;  // the config gives it relative to the hub at the hold
  // The beads' nodes ride with the rim (chainmail.hpp): their mass is the hub's.
  r.hub_mass_kg = cfg.rig.hub_mass_kg + carcass.bead_mass_kg();
  r.hub_inertia_kgm2 = cfg.rig.hub_inertia_kgm2 + carcass.bead_inertia_kgm2();
  r.rpm = cfg.drop.rpm;
  r.step_s = step_s;
  return r;
}

RimPose start_pose(const WheelRunConfig& cfg) {
  RimPose p;
  p.omega_radps = units::rpm_to_radps(cfg.drop.rpm);
  return p;  // hub at the origin, angle 0
}

// Wall time since the last lap, s.
class StageClock {
public:
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

RimPose pose_of(const rig::HubState& h) {
  RimPose p;
  p.centre_m = h.centre_m;
  p.velocity_mps = h.velocity_mps;
  p.angle_rad = h.angle_rad;
  p.omega_radps = h.angular_velocity_radps;
  return p;
}
}  // namespace

double steady_window_s(const DropConfig& d) { return d.rpm != 0.0 ? 60.0 / std::fabs(d.rpm) : 0.5; }

const char* phase_name(DropPhase p) {
  switch (p) {
    case DropPhase::hold: return "hold";
    case DropPhase::fall: return "fall";
    case DropPhase::contact: return "contact";
    case DropPhase::done: return "done";
  }
  return "?";
}

RollingDrop::RollingDrop(const WheelRunConfig& cfg)
    : cfg_(cfg), model_(build_wheel(cfg, start_pose(cfg))),
      rig_(rig_config(cfg, start_pose(cfg), model_),
           k::Vec3{cfg.gravity_mps2[0], cfg.gravity_mps2[1], cfg.gravity_mps2[2]}) {
  pose_ = pose_of(rig_.hub());
  rig_.set_held(true);
  window_s_ = steady_window_s(cfg.drop);
  const double fs_dem = 1.0 / model_.time_step.step_s;
  if (!(cfg.drop.anti_alias_cutoff_hz < 0.5 * cfg.drop.sample_rate_hz))
    throw std::invalid_argument("wheel_test.anti_alias_cutoff_hz must be below the Nyquist frequency of the samples");
  aa_ = signal::butter_lowpass(cfg.drop.anti_alias_order, cfg.drop.anti_alias_cutoff_hz, fs_dem);
  const std::size_t channels = 5 + cfg.drop.radius_probe_angles_deg.size();
  aa_state_.assign(channels, std::vector<double>(2 * aa_.size(), 0.0));
  sample_sensors();
}

double RollingDrop::max_hold_end_s() const {
  // The hold ends at the end of a steady-test window: at the latest the first past spin_max_s.
  return release_at_s_ >= 0.0 ? release_at_s_ : cfg_.drop.spin_max_s + window_s_;
}

double RollingDrop::max_time_s() const {
  const DropConfig& d = cfg_.drop;
  switch (phase_) {
    case DropPhase::hold: return max_hold_end_s() + d.max_fall_s + d.after_impact_s;
    case DropPhase::fall: return release_s_ + d.max_fall_s + d.after_impact_s;
    case DropPhase::contact:
    case DropPhase::done: return impact_s_ + d.after_impact_s;
  }
  return 0.0;
}

double RollingDrop::wheel_mass_kg() const {
  return cfg_.rig.hub_mass_kg + model_.carcass->total_mass_kg() + model_.charge_mass_kg;
}

double RollingDrop::charge_relative_kinetic_j() const {
  const Particles& q = model_.sim->particles();
  double e = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const k::Vec3 x{q.x_m[i], q.y_m[i], q.z_m[i]};
    const k::Vec3 dv = k::Vec3{q.vx_mps[i], q.vy_mps[i], q.vz_mps[i]} - pose_.velocity_at(x);
    e += 0.5 * q.mass_kg[i] * k::norm2(dv);
  }
  return e;
}

void RollingDrop::step() {
  if (done()) return;
  Simulation& sim = *model_.sim;
  Carcass& carcass = *model_.carcass;
  const bool chainmail = !carcass.rigid();
  DropStageTiming& timing = timing_[static_cast<std::size_t>(phase_)];
  ++timing.steps;
  StageClock clock;
  // 1. The rig: every load on the rim at t (spheres on the rim wall, and on
  // the rigid carcass, which is part of the rim; the carcass's beads and
  // contacts) moves the hub to t + dt.
  const WallLoad& rim_load = sim.wall_loads()[model_.rim_wall];
  k::Vec3 force = k::Vec3{rim_load.force_n[0], rim_load.force_n[1], rim_load.force_n[2]} + carcass.rim_force_n();
  double torque = rim_load.torque_nm[2] + carcass.rim_torque_nm();
  if (!chainmail) {
    const WallLoad& c = sim.wall_loads()[model_.carcass_wall];
    force += k::Vec3{c.force_n[0], c.force_n[1], c.force_n[2]};
    torque += c.torque_nm[2];
  }
  const double v0 = rig_.hub().velocity_mps.y;
  rig_.set_load(force, torque);
  rig_.step();
  pose_ = pose_of(rig_.hub());
  accel_arm_mps2_ = rig_.accelerometer_vertical_mps2();
  accel_record_mps2_ = rig_.accelerometer_record_mps2();
  accel_centre_mps2_ = (pose_.velocity_mps.y - v0) / model_.time_step.step_s;
  timing.rig_s += clock.lap();
  // 2. The carcass's first half step, the beads at the new pose.
  carcass.begin_step(pose_, pad_);
  timing.carcass_s += clock.lap();
  // 3. The DEM at t + dt.
  for (std::size_t w : {model_.rim_wall, model_.carcass_wall})
    sim.set_wall_pose(w, pose_.centre_m, pose_.angle_rad, pose_.velocity_mps, pose_.omega_radps);
  if (chainmail) sim.set_mesh_nodes(model_.carcass_wall, carcass.positions(), carcass.velocities());
  timing.mesh_update_s += clock.lap();
  const StageTiming dem0 = sim.timing();
  const std::int64_t builds0 = sim.neighbour_builds(), mesh_builds0 = sim.neighbour_builds_for_meshes();
  sim.step();
  timing.dem_s += clock.lap();
  timing.dem += sim.timing() - dem0;
  timing.neighbour_builds += sim.neighbour_builds() - builds0;
  timing.neighbour_builds_for_meshes += sim.neighbour_builds_for_meshes() - mesh_builds0;
  // 4. The carcass's second half with the spheres' forces at t + dt.
  static const std::vector<k::Vec3> kNone;
  carcass.end_step(chainmail ? sim.mesh_node_forces(model_.carcass_wall) : kNone);
  timing.carcass_s += clock.lap();
  sample_sensors();
  timing.sensors_s += clock.lap();
  if (sim.steps_done() % model_.steps_per_sample == 0) check_escapes();
  timing.escapes_s += clock.lap();
  update_phase();
  timing.sequence_s += clock.lap();
}

DropStageTiming& DropStageTiming::operator+=(const DropStageTiming& o) {
  steps += o.steps;
  neighbour_builds += o.neighbour_builds;
  neighbour_builds_for_meshes += o.neighbour_builds_for_meshes;
  rig_s += o.rig_s;
  carcass_s += o.carcass_s;
  mesh_update_s += o.mesh_update_s;
  dem_s += o.dem_s;
  dem += o.dem;
  sensors_s += o.sensors_s;
  escapes_s += o.escapes_s;
  sequence_s += o.sequence_s;
  return *this;
}

DropStageTiming DropStageTiming::operator-(const DropStageTiming& o) const {
  DropStageTiming d = *this;
  d.steps -= o.steps;
  d.neighbour_builds -= o.neighbour_builds;
  d.neighbour_builds_for_meshes -= o.neighbour_builds_for_meshes;
  d.rig_s -= o.rig_s;
  d.carcass_s -= o.carcass_s;
  d.mesh_update_s -= o.mesh_update_s;
  d.dem_s -= o.dem_s;
  d.dem = dem - o.dem;
  d.sensors_s -= o.sensors_s;
  d.escapes_s -= o.escapes_s;
  d.sequence_s -= o.sequence_s;
  return d;
}

DropStageTiming RollingDrop::timing_total() const {
  DropStageTiming t;
  for (const DropStageTiming& p : timing_) t += p;
  return t;
}

void RollingDrop::update_phase() {
  const double t = time_s();
  const DropConfig& d = cfg_.drop;
  switch (phase_) {
    case DropPhase::hold: {
      if (release_at_s_ >= 0.0) {  // an ensemble's drop: its own release time
        if (t >= release_at_s_ - 1e-12) release();
        break;
      }
      if (model_.sim->steps_done() % 10 == 0) {
        window_sum_j_ += charge_relative_kinetic_j();
        ++window_count_;
      }
      if (t - window_start_s_ < window_s_ - 1e-12) break;
      const double mean = window_count_ > 0 ? window_sum_j_ / static_cast<double>(window_count_) : 0.0;
      const double g = cfg_.gravity_magnitude_mps2();
      // The energy scale below which changes do not matter: lifting the
      // charge by one sphere diameter.
      const double e_ref = model_.charge_mass_kg * g * 2.0 * model_.sphere_radius_m;
      const bool steady = last_window_mean_j_ >= 0.0 &&
                          std::fabs(mean - last_window_mean_j_) < d.steady_tolerance * std::max(mean, e_ref);
      last_window_mean_j_ = mean;
      window_sum_j_ = 0.0;
      window_count_ = 0;
      window_start_s_ = t;
      if (!ready_ && ((steady && t >= d.spin_min_s) || t >= d.spin_max_s)) {
        steady_reached_ = steady;
        ready_ = true;
        if (!hold_until_ready_) release();
      }
      break;
    }
    case DropPhase::fall:
      if (model_.carcass->pad_contacts() > 0) {
        impact_s_ = t;
        phase_ = DropPhase::contact;
      } else if (t - release_s_ > d.max_fall_s) {
        throw std::runtime_error("the wheel did not reach the pad within drop.max_fall_s = " +
                                 std::to_string(d.max_fall_s) + " s of its release");
      }
      break;
    case DropPhase::contact:
      if (t - impact_s_ >= d.after_impact_s - 1e-12) phase_ = DropPhase::done;
      break;
    case DropPhase::done: break;
  }
}

// The pad drop_height_m below the carcass's lowest point, the arm let go.
double RollingDrop::pad_height_if_released_m() const {
  double y_min = 1e300;
  for (const k::Vec3& x : model_.carcass->positions()) y_min = std::min(y_min, x.y);
  return y_min - cfg_.carcass.node_contact_radius_m - cfg_.drop.drop_height_m;
}

void RollingDrop::release() {
  pad_.present = true;
  pad_.y_m = pad_height_if_released_m();
  rig_.set_held(false);
  release_s_ = time_s();
  release_at_s_ = -1.0;
  phase_ = DropPhase::fall;
}

void RollingDrop::release_after(double delay_s) {
  if (phase_ != DropPhase::hold) throw std::logic_error("RollingDrop::release_after: already released");
  hold_until_ready_ = false;
  if (delay_s <= 0.0) release();
  else release_at_s_ = time_s() + delay_s;
}

bool RollingDrop::hold_to(double t_s, const std::function<bool()>& stop) {
  if (phase_ != DropPhase::hold) throw std::logic_error("RollingDrop::hold_to: already released");
  // As release_after's hold: update_phase takes its ensemble branch (no
  // steady-test windows), here with a release time it never reaches; the
  // loop stops on the step whose end that branch would have released at.
  hold_until_ready_ = false;
  release_at_s_ = std::numeric_limits<double>::infinity();
  while (time_s() < t_s - 1e-12) {
    if (stop && stop()) return false;
    step();
  }
  return true;
}

void RollingDrop::check_escapes() {
  escaped_ = count_escaped(model_.sim->particles(), *model_.carcass, model_.mesh, cfg_.rim.radius_m, pose_);
}

void RollingDrop::sample_sensors() {
  const rig::HubState h = rig_.hub();
  const Carcass& carcass = *model_.carcass;
  // Carcass radius at the probe angles: the tread row of nodes, interpolated
  // in lab-frame angle about the hub.
  const int na = model_.mesh.around;
  const std::size_t row = static_cast<std::size_t>(model_.mesh.meridian_segments / 2) * static_cast<std::size_t>(na);
  const std::vector<k::Vec3>& x = carcass.positions();
  std::vector<double> raw{accel_arm_mps2_, accel_record_mps2_, accel_centre_mps2_,
                          units::radps_to_rpm(h.angular_velocity_radps), carcass.pad_force_n()};
  for (double deg : cfg_.drop.radius_probe_angles_deg) {
    const double phi = units::deg_to_rad(deg);
    double best_lo = -1e300, best_hi = 1e300, r_lo = 0, r_hi = 0;
    for (int ia = 0; ia < na; ++ia) {
      const k::Vec3 d = x[row + static_cast<std::size_t>(ia)] - h.centre_m;
      double dphi = std::atan2(d.y, d.x) - phi;
      dphi = std::remainder(dphi, units::kTwoPi);
      const double r = std::hypot(d.x, d.y);
      if (dphi <= 0.0 && dphi > best_lo) { best_lo = dphi; r_lo = r; }
      if (dphi > 0.0 && dphi < best_hi) { best_hi = dphi; r_hi = r; }
    }
    const double w = best_hi - best_lo > 0.0 ? -best_lo / (best_hi - best_lo) : 0.0;
    raw.push_back((1.0 - w) * r_lo + w * r_hi);
  }
  // The filters run at the DEM rate, started at the first value (no
  // start-up transient: a steady input stays steady).
  std::vector<double> filtered(raw.size());
  for (std::size_t c = 0; c < raw.size(); ++c) {
    if (samples_.empty()) {  // start at a steady input equal to the first value
      aa_state_[c] = signal::sos_unit_step_states(aa_);
      for (double& v : aa_state_[c]) v *= raw[c];
    }
    filtered[c] = signal::sosfilt_sample(aa_, raw[c], aa_state_[c]);
  }
  if (model_.sim->steps_done() % model_.steps_per_sample != 0) return;
  SensorSample s;
  s.time_s = time_s();
  s.accel_arm_mps2 = filtered[0];
  s.accel_record_mps2 = filtered[1];
  s.accel_centre_mps2 = filtered[2];
  s.wheel_speed_rpm = filtered[3];
  s.pad_force_n = filtered[4];
  s.carcass_radius_m.assign(filtered.begin() + 5, filtered.end());
  double a = std::fmod(h.angle_rad, units::kTwoPi);
  if (a < 0.0) a += units::kTwoPi;
  if (a >= units::kTwoPi) a = 0.0;
  s.wheel_angle_rad = a;
  s.phase = static_cast<int>(phase_);
  samples_.push_back(std::move(s));
}

SystemEnergy RollingDrop::energy() const {
  const EnergyLedger e = model_.sim->energy();
  const CarcassEnergy c = model_.carcass->energy();
  const rig::RigEnergy r = rig_.energy();
  SystemEnergy s;
  s.spheres_kinetic_j = e.kinetic_total_j();
  s.carcass_kinetic_j = c.kinetic_j;
  s.rig_kinetic_j = r.kinetic_j;
  s.kinetic_j = s.spheres_kinetic_j + s.carcass_kinetic_j + s.rig_kinetic_j;
  s.potential_j = e.potential_gravity_j + c.potential_j + r.potential_j;
  s.elastic_j = e.elastic_total_j() + c.elastic_links_j + c.elastic_contacts_j;
  s.dissipated_spheres_j = e.dissipated_total_j();
  s.dissipated_carcass_j = c.dissipated_links_j + c.dissipated_contacts_j;
  s.dissipated_rig_j = -r.chassis_damper_work_j;
  s.dissipated_j = s.dissipated_spheres_j + s.dissipated_carcass_j + s.dissipated_rig_j;
  s.stiffness_work_j = e.work_by_stiffness_change_j + c.stiffness_work_j;
  s.motor_work_j = r.motor_work_j;
  return s;
}

}  // namespace pfw::wheel
