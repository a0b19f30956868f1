#include "wheel/drop_test.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pfw::wheel {

namespace {
constexpr double kPi = 3.14159265358979323846;

rig::RigConfig rig_config(const WheelRunConfig& cfg, const RimPose& start, const Carcass& carcass, double step_s) {
  rig::RigConfig r;
  const RigSetup& s = cfg.rig;
  r.hub_start_m = start.centre_m;
  r.pivot_m = start.centre_m + k::Vec3{s.pivot_m[0], s.pivot_m[1], s.pivot_m[2]};
  r.accelerometer_fraction = s.accelerometer_fraction;
  r.arm_mass_kg = s.arm_mass_kg;
  r.arm_inertia_kgm2 = s.arm_inertia_kgm2;
  r.arm_com_fraction = s.arm_com_fraction;
  // The beads' nodes ride with the rim (chainmail.hpp): their mass is the hub's.
  r.hub_mass_kg = s.hub_mass_kg + carcass.bead_mass_kg();
  r.hub_inertia_kgm2 = s.hub_inertia_kgm2 + carcass.bead_inertia_kgm2();
  r.rpm = cfg.drop.rpm;
  r.motor_max_torque_nm = s.motor_max_torque_nm;
  r.step_s = step_s;
  return r;
}

RimPose start_pose(const WheelRunConfig& cfg) {
  RimPose p;
  p.omega_radps = cfg.drop.rpm * 2.0 * kPi / 60.0;
  return p;  // hub at the origin, angle 0
}

RimPose pose_of(const rig::HubState& h) {
  RimPose p;
  p.centre_m = h.centre_m;
  p.velocity_mps = h.velocity_mps;
  p.angle_rad = h.angle_rad;
  p.omega_radps = h.angular_velocity_radps;
  return p;
}
}  // namespace

const char* phase_name(DropPhase p) {
  switch (p) {
    case DropPhase::hold: return "hold";
    case DropPhase::fall: return "fall";
    case DropPhase::contact: return "contact";
    case DropPhase::done: return "done";
  }
  return "?";
}

DropTest::DropTest(const WheelRunConfig& cfg)
    : cfg_(cfg), model_(build_wheel(cfg, start_pose(cfg))),
      rig_(rig_config(cfg, start_pose(cfg), *model_.carcass, model_.time_step.step_s),
           k::Vec3{cfg.gravity_mps2[0], cfg.gravity_mps2[1], cfg.gravity_mps2[2]}) {
  pose_ = pose_of(rig_.hub());
  rig_.set_held(true);
  window_s_ = cfg.drop.rpm != 0.0 ? 60.0 / std::fabs(cfg.drop.rpm) : 0.5;
  const double fs_dem = 1.0 / model_.time_step.step_s;
  if (!(cfg.drop.anti_alias_cutoff_hz < 0.5 * cfg.drop.sample_rate_hz))
    throw std::invalid_argument("wheel_test.anti_alias_cutoff_hz must be below the Nyquist frequency of the samples");
  aa_ = signal::butter_lowpass(cfg.drop.anti_alias_order, cfg.drop.anti_alias_cutoff_hz, fs_dem);
  const std::size_t channels = 5 + cfg.drop.radius_probe_angles_deg.size();
  aa_state_.assign(channels, std::vector<double>(2 * aa_.size(), 0.0));
  sample_sensors();
}

double DropTest::max_time_s() const {
  return cfg_.drop.spin_max_s + cfg_.drop.max_fall_s + cfg_.drop.after_impact_s;
}

double DropTest::wheel_mass_kg() const {
  return cfg_.rig.hub_mass_kg + model_.carcass->total_mass_kg() + model_.charge_mass_kg;
}

double DropTest::charge_relative_kinetic_j() const {
  const Particles& q = model_.sim->particles();
  double e = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const k::Vec3 x{q.x_m[i], q.y_m[i], q.z_m[i]};
    const k::Vec3 dv = k::Vec3{q.vx_mps[i], q.vy_mps[i], q.vz_mps[i]} - pose_.velocity_at(x);
    e += 0.5 * q.mass_kg[i] * k::norm2(dv);
  }
  return e;
}

void DropTest::step() {
  if (done()) return;
  Simulation& sim = *model_.sim;
  Carcass& carcass = *model_.carcass;
  const bool chainmail = !carcass.rigid();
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
  // 2. The carcass's first half step, the beads at the new pose.
  carcass.begin_step(pose_, pad_);
  // 3. The DEM at t + dt.
  for (std::size_t w : {model_.rim_wall, model_.carcass_wall})
    sim.set_wall_pose(w, pose_.centre_m, pose_.angle_rad, pose_.velocity_mps, pose_.omega_radps);
  if (chainmail) sim.set_mesh_nodes(model_.carcass_wall, carcass.positions(), carcass.velocities());
  sim.step();
  // 4. The carcass's second half with the spheres' forces at t + dt.
  static const std::vector<k::Vec3> kNone;
  carcass.end_step(chainmail ? sim.mesh_node_forces(model_.carcass_wall) : kNone);
  sample_sensors();
  if (sim.steps_done() % model_.steps_per_sample == 0) check_escapes();
  update_phase();
}

void DropTest::update_phase() {
  const double t = time_s();
  const DropConfig& d = cfg_.drop;
  switch (phase_) {
    case DropPhase::hold: {
      if (model_.sim->steps_done() % 10 == 0) {
        window_sum_j_ += charge_relative_kinetic_j();
        ++window_count_;
      }
      if (t - window_start_s_ < window_s_ - 1e-12) break;
      const double mean = window_count_ > 0 ? window_sum_j_ / static_cast<double>(window_count_) : 0.0;
      const double g = std::sqrt(cfg_.gravity_mps2[0] * cfg_.gravity_mps2[0] + cfg_.gravity_mps2[1] * cfg_.gravity_mps2[1] +
                                 cfg_.gravity_mps2[2] * cfg_.gravity_mps2[2]);
      // The energy scale below which changes do not matter: lifting the
      // charge by one sphere diameter.
      const double e_ref = model_.charge_mass_kg * g * 2.0 * model_.sphere_radius_m;
      const bool steady = last_window_mean_j_ >= 0.0 &&
                          std::fabs(mean - last_window_mean_j_) < d.steady_tolerance * std::max(mean, e_ref);
      last_window_mean_j_ = mean;
      window_sum_j_ = 0.0;
      window_count_ = 0;
      window_start_s_ = t;
      if ((steady && t >= d.spin_min_s) || t >= d.spin_max_s) {
        steady_reached_ = steady;
        // Release: the pad drop_height_m below the carcass's lowest point.
        double y_min = 1e300;
        for (const k::Vec3& x : model_.carcass->positions()) y_min = std::min(y_min, x.y);
        pad_.present = true;
        pad_.y_m = y_min - cfg_.carcass.node_contact_radius_m - d.drop_height_m;
        rig_.set_held(false);
        release_s_ = t;
        phase_ = DropPhase::fall;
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

void DropTest::check_escapes() {
  escaped_ = count_escaped(model_.sim->particles(), *model_.carcass, model_.mesh, cfg_.rim.radius_m, pose_);
}

void DropTest::sample_sensors() {
  const rig::HubState h = rig_.hub();
  const Carcass& carcass = *model_.carcass;
  // Carcass radius at the probe angles: the tread row of nodes, interpolated
  // in lab-frame angle about the hub.
  const int na = model_.mesh.around;
  const std::size_t row = static_cast<std::size_t>(model_.mesh.meridian_segments / 2) * static_cast<std::size_t>(na);
  const std::vector<k::Vec3>& x = carcass.positions();
  std::vector<double> raw{accel_arm_mps2_, accel_record_mps2_, accel_centre_mps2_,
                          h.angular_velocity_radps * 60.0 / (2.0 * kPi), carcass.pad_force_n()};
  for (double deg : cfg_.drop.radius_probe_angles_deg) {
    const double phi = deg * kPi / 180.0;
    double best_lo = -1e300, best_hi = 1e300, r_lo = 0, r_hi = 0;
    for (int ia = 0; ia < na; ++ia) {
      const k::Vec3 d = x[row + static_cast<std::size_t>(ia)] - h.centre_m;
      double dphi = std::atan2(d.y, d.x) - phi;
      dphi = std::remainder(dphi, 2.0 * kPi);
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
  double a = std::fmod(h.angle_rad, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  if (a >= 2.0 * kPi) a = 0.0;
  s.wheel_angle_rad = a;
  s.phase = static_cast<int>(phase_);
  samples_.push_back(std::move(s));
}

SystemEnergy DropTest::energy() const {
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
  s.dissipated_j = s.dissipated_spheres_j + s.dissipated_carcass_j;
  s.stiffness_work_j = e.work_by_stiffness_change_j + c.stiffness_work_j;
  s.motor_work_j = r.motor_work_j;
  return s;
}

}  // namespace pfw::wheel
