#include "run/drop_run.hpp"

#include <cmath>
#include <map>

#include "common/format.hpp"
#include "common/input_error.hpp"
#include "common/output_error.hpp"
#include "common/units.hpp"
#include "ident/ident_json.hpp"
#include "io/config_load.hpp"
#include "pfw/version.hpp"
#include "run/charge_report.hpp"
#include "run/run_loop.hpp"
#include "run/timing_report.hpp"
#include "wheel/carcass_sizing.hpp"

namespace pfw::run {

namespace {

// The record starts this long before the release (a hold segment, as the
// thesis's records have before the drop).
constexpr double kRecordLeadS = 0.5;

std::vector<double> sensor_row(const wheel::SensorSample& s) {
  std::vector<double> r{s.time_s, s.accel_arm_mps2, s.accel_record_mps2, s.accel_centre_mps2, s.wheel_angle_rad,
                        s.wheel_speed_rpm, s.pad_force_n};
  r.insert(r.end(), s.carcass_radius_m.begin(), s.carcass_radius_m.end());
  r.push_back(static_cast<double>(s.phase));
  return r;
}

// The energy balance of the whole test: what went in (the energy at the
// start, the motor's work, the potential energy lost) against where it is
// (kinetic, elastic, dissipated), and the relative gap.
// e0: at the run's start (t = 0, or the spun-up state an ensemble's drop
// starts from): the running integrals count from there.
struct BalanceTerms {
  double motor_j, dissipated_j, stiffness_j, input_j, output_j;
  // Everything the balance adds, each taken positive: the energy the run has
  // handled (the energy guard's scale).
  double handled_j;
};
BalanceTerms balance_terms(const wheel::SystemEnergy& e0, const wheel::SystemEnergy& e) {
  BalanceTerms b{};
  b.motor_j = e.motor_work_j - e0.motor_work_j;
  b.dissipated_j = e.dissipated_j - e0.dissipated_j;
  b.stiffness_j = e.stiffness_work_j - e0.stiffness_work_j;
  b.input_j = e0.kinetic_j + e0.elastic_j + b.motor_j + (e0.potential_j - e.potential_j);
  b.output_j = e.kinetic_j + e.elastic_j + b.dissipated_j - b.stiffness_j;
  b.handled_j = std::fabs(e0.kinetic_j) + std::fabs(e0.elastic_j) + std::fabs(b.motor_j) +
                std::fabs(e0.potential_j - e.potential_j) + std::fabs(e.kinetic_j) + std::fabs(e.elastic_j) +
                std::fabs(b.dissipated_j) + std::fabs(b.stiffness_j);
  return b;
}

nlohmann::json energy_balance(const wheel::SystemEnergy& e0, const wheel::SystemEnergy& e) {
  const BalanceTerms b = balance_terms(e0, e);
  const double motor_j = b.motor_j, stiffness_j = b.stiffness_j, input = b.input_j, output = b.output_j;
  return {{"input_j", input},
          {"output_j", output},
          {"relative_error", input != 0.0 ? (output - input) / std::fabs(input) : 0.0},
          {"motor_work_j", motor_j},
          {"potential_lost_j", e0.potential_j - e.potential_j},
          {"kinetic_j", e.kinetic_j},
          {"elastic_j", e.elastic_j},
          {"dissipated_spheres_j", e.dissipated_spheres_j - e0.dissipated_spheres_j},
          {"dissipated_carcass_j", e.dissipated_carcass_j - e0.dissipated_carcass_j},
          {"dissipated_rig_j", e.dissipated_rig_j - e0.dissipated_rig_j},  // the chassis dashpot's; 0 without
          {"stiffness_work_j", stiffness_j}};
}

// The link guard's bound on a carcass link's stretch, (length - rest) / rest.
// Taut, the mail is near-inextensible: the rings' own elasticity stretches a
// link by at most 0.54 % in any run measured (carcass.max_link_strain,
// small.yaml; 0.2 % at full scale), and a 4 mm ring of 0.8 mm wire yields
// at about 0.4 % (Roark's ring at 500 MPa). Ten times the most seen means
// the net is torn, not loaded.
constexpr double kMaxLinkStrain = 0.05;

// The drop test stepped through its sequence; its series are the DEM's and
// the wheel's, its snapshot also flushes the sensor rows gathered since.
// Snapshots 8 times as often for this long after the impact, s.
constexpr double kDenseSnapshotsS = 0.25;

// What each value of the tables' phase column means (wheel::DropPhase).
constexpr const char* kPhaseCodes = "0 hold, 1 fall, 2 contact, 3 done";

class DropSteps : public SteppedRun {
public:
  // The run's state: the drop's, the sensor rows already in the file and the
  // energy at the start (the balance's reference).
  template <class Archive, class Drop, class Rows, class Energy, class Charge>
  static void state_fields(Archive& ar, Drop& drop, Rows& sensor_rows, Energy& start_energy, Charge& charge) {
    ar.object("drop", drop);
    ar.field("sensor_rows", sensor_rows);
    ar.field("start_energy", start_energy);
    ar.object("charge", charge);
  }
  // resumed: the sensor rows and start energy of a run restored from a checkpoint.
  // charge: a spin run's measures (sampled once the hold is ready).
  DropSteps(wheel::RollingDrop& drop, const wheel::WheelRunConfig& cfg, io::RunWriter& w,
            const std::optional<std::pair<std::size_t, wheel::SystemEnergy>>& resumed, ChargeMeasures& charge)
      : drop_(drop), charge_(charge), spin_(cfg.drop.mode == wheel::TestMode::spin) {
    const double rev_s = wheel::steady_window_s(cfg.drop);
    sample_every_s_ = rev_s * cfg.drop.charge_sample_deg / 360.0;
    window_s_ = rev_s * cfg.drop.charge_revolutions;
    end_s_ = drop.max_hold_end_s() + window_s_ + sample_every_s_;  // a spin run's, at most
    const std::size_t n_probe = cfg.drop.radius_probe_angles_deg.size();
    const io::RunWriter::Column phase{"phase", 0, true, kPhaseCodes};
    sensors_ = w.add_table("sensors", {{"time_s"}, {"accel_arm_mps2"}, {"accel_record_mps2"}, {"accel_centre_mps2"},
                                       {"wheel_angle_rad"}, {"wheel_speed_rpm"}, {"pad_force_n"},
                                       {"carcass_radius_m", n_probe}, phase});
    wheel_ = w.add_table("wheel", {{"time_s"}, {"kinetic_j"}, {"potential_j"}, {"elastic_j"}, {"dissipated_j"},
                                   {"motor_work_j"}, {"balance_j"}, {"hub_centre_m", 3}, {"hub_speed_rpm"},
                                   {"arm_angle_rad"}, {"pad_force_n"}, {"escaped", 0, true}, phase});
    w.set_attribute("radius_probe_angles_deg", cfg.drop.radius_probe_angles_deg);
    w.set_attribute("phase_codes", kPhaseCodes);
    if (resumed) {
      sensor_rows_ = resumed->first;
      e0_ = resumed->second;
    } else {
      e0_ = drop_.energy();
    }
  }
  void save_state(state::Writer& w) const override { state_fields(w, drop_, sensor_rows_, e0_, charge_); }
  std::string instability() const override {
    if (std::string what = drop_.sim().instability(); !what.empty()) return what;
    const std::vector<k::Vec3>& x = drop_.carcass().positions();
    const std::vector<k::Vec3>& v = drop_.carcass().velocities();
    for (std::size_t n = 0; n < x.size(); ++n)
      if (!std::isfinite(x[n].x + x[n].y + x[n].z + v[n].x + v[n].y + v[n].z))
        return "carcass node " + std::to_string(n) +
               ": its state is not finite: a contact of the node (pad, rim, spheres) too stiff for the step";
    if (const auto s = drop_.carcass().net().largest_stretch(); s.strain > kMaxLinkStrain) {
      const wheel::ChainmailLink& L = drop_.carcass().net().links()[s.link];
      return "carcass link " + std::to_string(s.link) + " (nodes " + std::to_string(L.a) + "-" + std::to_string(L.b) +
             ") is stretched by " + std::to_string(100.0 * s.strain) + " % (the bound is " +
             std::to_string(100.0 * kMaxLinkStrain) +
             " %): the taut mail is near-inextensible, so the link solve has not held it (raise "
             "carcass.link_solve_max_sweeps), the links are far too soft (link_law step_limited with a low "
             "carcass.link_stiffness_n_per_m), or a contact of the net (spheres, pad, rim) too stiff for the "
             "step or a wall moving too fast tears it";
    }
    return {};
  }
  std::string energy_growth() const override {
    const BalanceTerms b = balance_terms(e0_, drop_.energy());
    return energy_growth_message(b.output_j - b.input_j, b.handled_j);
  }
  const wheel::SystemEnergy& start_energy() const { return e0_; }

  void step() override {
    drop_.step();
    if (spin_ && drop_.ready_to_release()) sample_charge();
  }
  bool finished() const override {
    if (!spin_) return drop_.done();
    return charge_.covers(window_s_);
  }
  std::string ended_status() const override { return drop_.escaped() > 0 ? "escaped" : ""; }
  // The first 0.25 s after the impact, where the carcass deforms most.
  bool dense_snapshots() const override {
    return drop_.phase() == wheel::DropPhase::contact && drop_.time_s() < drop_.impact_time_s() + kDenseSnapshotsS;
  }
  std::int64_t steps_done() const override { return drop_.sim().steps_done(); }
  double time_s() const override { return drop_.sim().time_s(); }
  double end_time_s() const override { return spin_ ? end_s_ : drop_.max_time_s(); }
  bool end_time_is_bound() const override { return spin_ || drop_.max_time_is_bound(); }
  void write_series(io::RunWriter& w) override {
    w.append_series(drop_.sim().sample());
    const wheel::SystemEnergy e = drop_.energy();
    const rig::HubState h = drop_.rig().hub();
    w.append_row(wheel_, {drop_.time_s(), e.kinetic_j, e.potential_j, e.elastic_j, e.dissipated_j, e.motor_work_j,
                          e.balance_j() - e0_.balance_j(), h.centre_m.x, h.centre_m.y, h.centre_m.z,
                          units::radps_to_rpm(h.angular_velocity_radps), drop_.rig().arm_angle_rad(),
                          drop_.carcass().pad_force_n(), static_cast<double>(drop_.escaped()),
                          static_cast<double>(drop_.phase())});
  }
  void write_snapshot(io::RunWriter& w) override {
    for (; sensor_rows_ < drop_.samples().size(); ++sensor_rows_)
      w.append_row(sensors_, sensor_row(drop_.samples()[sensor_rows_]));
    const Simulation& sim = drop_.sim();
    // The rim and carcass surfaces, and the chainmail's links with their tensions.
    std::vector<io::RunWriter::MeshFrame> meshes = mesh_wall_frames(sim);
    const wheel::CarcassMesh& mesh = drop_.model().mesh;
    const std::vector<double>& tension = drop_.carcass().link_tensions();
    if (tension.size() == mesh.links.size()) {
      io::RunWriter::MeshFrame links;
      links.name = "carcass_links";
      for (const k::Vec3& x : drop_.carcass().positions()) links.vertices_m.insert(links.vertices_m.end(), {x.x, x.y, x.z});
      for (const auto& l : mesh.links) links.cells.insert(links.cells.end(), {l[0], l[1]});
      links.nodes_per_cell = 2;
      links.cell_values.push_back({"tension_n", tension});
      meshes.push_back(std::move(links));
    }
    if (!spin_) meshes.push_back(pad_frame());
    w.write_snapshot(sim.steps_done(), sim.time_s(), sim.particles(), meshes);  // flushes the file
  }

private:
  // The pad as a 1.2 m x 0.6 m square (the simulation's pad is a plane)
  // under the hub: at its height once placed, before the release where the
  // release would place it (drop_height_m below the carcass's lowest point).
  io::RunWriter::MeshFrame pad_frame() const {
    const double y = drop_.pad_present() ? drop_.pad_height_m() : drop_.pad_height_if_released_m();
    const k::Vec3 c = drop_.rig().hub().centre_m;
    io::RunWriter::MeshFrame f;
    f.name = "pad";
    for (const auto& [dx, dz] : {std::pair{-0.6, -0.3}, {0.6, -0.3}, {0.6, 0.3}, {-0.6, 0.3}})
      f.vertices_m.insert(f.vertices_m.end(), {c.x + dx, y, c.z + dz});
    f.cells = {0, 2, 1, 0, 3, 2};  // normals up (+y)
    return f;
  }
  // A sample every sample_every_s_ from the first, taken at the first step
  // of the ready hold.
  void sample_charge() {
    const double t = drop_.time_s();
    if (!charge_.due(t, sample_every_s_)) return;
    const rig::HubState h = drop_.rig().hub();
    const ChargeAxis axis{h.centre_m, {0, 0, 1}, h.angular_velocity_radps};
    const wheel::CarcassMesh& mesh = drop_.model().mesh;
    const Particles& p = drop_.sim().particles();
    charge_.sample(p, axis, t, [&](std::size_t i) {
      // The sphere's surface to the carcass's meridian arc (its shape at
      // rest: the circle of radius arc_radius_m about arc_centre_radius_m).
      const double x = p.x_m[i] - h.centre_m.x, y = p.y_m[i] - h.centre_m.y, z = p.z_m[i] - h.centre_m.z;
      const double rho = std::sqrt(x * x + y * y) - mesh.arc_centre_radius_m;
      return mesh.arc_radius_m - std::sqrt(rho * rho + z * z) - p.radius_m[i];
    });
  }
  wheel::RollingDrop& drop_;
  ChargeMeasures& charge_;
  bool spin_ = false;
  double sample_every_s_ = 0, window_s_ = 0, end_s_ = 0;
  int sensors_ = 0, wheel_ = 0;
  std::size_t sensor_rows_ = 0;
  wheel::SystemEnergy e0_;
};

// The carcass's link law and, for compliant links, how their solve went.
nlohmann::json carcass_json(const wheel::Carcass& c, const wheel::CarcassConfig& cfg) {
  nlohmann::json j{{"model", io::to_string(cfg.model)},
                   {"link_law", io::to_string(cfg.link_law)},
                   {"link_stiffness_n_per_m", c.link_stiffness_n_per_m()},
                   {"link_relaxation_time_s", cfg.link_relaxation_time_s}};
  const auto zeta = c.link_damping_ratio_applied();
  j["link_damping_ratio_applied"] = {{"min", zeta.min}, {"mean", zeta.mean}, {"max", zeta.max}};
  if (c.net().compliant())
    j.update({{"ring_stiffness_n_per_m", c.ring_stiffness_n_per_m()},
              {"link_solve_max_sweeps", c.net().max_sweeps()},
              {"link_solve_mean_sweeps", c.net().mean_sweeps()},
              {"link_solve_max_residual", c.net().max_residual()},
              {"max_link_strain", c.net().max_link_strain()}});
  return j;
}

// The carcass's size as used (carcass.sizing from_fill derives it: docs/wheel.md)
// and how full the fill makes it: the continuous meridian's volume, not the mesh's.
nlohmann::json carcass_geometry_json(const wheel::WheelRunConfig& cfg, const wheel::WheelModel& model) {
  const wheel::MeridianArc arc =
      wheel::meridian_arc(cfg.rim.radius_m, cfg.carcass.bead_half_width_m, cfg.carcass.outer_radius_m);
  const double volume = arc.enclosed_volume_m3();
  const double r = model.sphere_radius_m;
  const double charge = static_cast<double>(model.spheres) * 4.0 / 3.0 * units::kPi * r * r * r;
  nlohmann::json j{{"sizing", io::to_string(cfg.carcass.sizing)},
                   {"outer_radius_m", arc.tread_radius_m},
                   {"bead_half_width_m", arc.bead_half_width_m},
                   {"section_width_m", arc.max_width_m()},
                   {"meridian_length_m", arc.length_m()},
                   {"taut_outer_radius_m", arc.taut_tread_radius_m()},
                   {"enclosed_volume_m3", volume},
                   {"solid_fraction_at_full", cfg.fill.full_charge_volume_m3() / volume},
                   {"solid_fraction", charge / volume},
                   {"fill_placement", io::to_string(cfg.fill.placement)}};
  if (cfg.fill.placement == wheel::FillPlacement::random) j["fill_relaxation_sweeps"] = model.fill_relaxation_sweeps;
  return j;
}

// The chosen estimator's model (the PIA: the thesis's), with the PIA and the
// timefit side by side and whether the PIA's is within its certified range.
nlohmann::json identified_json(const ident::IdentResult& r) {
  const auto params = [](const ident::LsdofParams& p) {
    return nlohmann::json{{"zeta", p.zeta},           {"fd_hz", p.fd_hz},         {"fn_hz", p.fn_hz},
                          {"alpha_per_s", p.alpha_per_s}, {"k_N_per_m", p.k_N_per_m}, {"c_Ns_per_m", p.c_Ns_per_m}};
  };
  const ident::LsdofParams& p = r.chosen();
  nlohmann::json j{{"method", ident::method_name(r.method)}, {"zeta", p.zeta},       {"fd_hz", p.fd_hz},
                   {"fn_hz", p.fn_hz},                       {"k_N_per_m", p.k_N_per_m}, {"c_Ns_per_m", p.c_Ns_per_m},
                   {"mass_kg", r.mass_kg},                   {"impact_time_s", r.impact_time_s}};
  j["pia"] = params(r.pia.params);
  j["pia"]["certified"] = r.pia_certified;
  j["pia"]["at_filter_floor"] = r.pia_at_filter_floor;
  j["pia"]["filter_floor_alpha_per_s"] = r.pia_filter_floor_alpha_per_s;
  j["pia"]["timefit_agreement"] = ident::agreement_json(r.agreement);
  if (!r.pia_note.empty()) j["pia"]["note"] = r.pia_note;
  j["timefit"] = params(r.timefit.params);
  j["timefit"]["converged"] = r.timefit.converged;
  return j;
}

}  // namespace

ident::Record virtual_record(const wheel::RollingDrop& drop, const wheel::WheelRunConfig& cfg,
                             const std::string& status) {
  std::vector<double> accel, angle;
  double t_first = -1.0;
  for (const wheel::SensorSample& s : drop.samples()) {
    if (s.time_s < drop.release_time_s() - kRecordLeadS - 1e-12) continue;
    if (t_first < 0.0) t_first = s.time_s;
    accel.push_back(s.accel_record_mps2);
    angle.push_back(s.wheel_angle_rad);
  }
  std::map<std::string, std::string> meta{{"rpm", format_number(cfg.drop.rpm)},
                                          {"mass_kg", format_number(drop.wheel_mass_kg())},
                                          {"fill_pct", format_number(cfg.fill.fill_pct)},
                                          {"gravity_mps2", format_number(cfg.gravity_magnitude_mps2())},
                                          {"source", "pfwheel virtual accelerometer (gain applied)"},
                                          {"code_version", kVersion},
                                          {"config_file", cfg.source_file},
                                          {"carcass", io::to_string(cfg.carcass.model)},
                                          {"status", status}};
  ident::Record rec = ident::virtual_record(accel, cfg.drop.sample_rate_hz, meta, "virtual", t_first);
  rec.wheel_angle_rad = angle;
  return rec;
}

DropRun::DropRun(RunRequest request, const std::optional<EnsembleStart>& start) : request_(std::move(request)) {
  if (!request_.resume_dir.empty()) {
    out_ = request_.resume_dir;
    resumed_ = io::read_checkpoint(out_ / io::kCheckpointFileName);
    if (resumed_->kind != "drop")
      throw InputError((out_ / io::kCheckpointFileName).string(), "kind", resumed_->kind,
                       "not a drop test's checkpoint");
    cfg_ = io::load_wheel_config_text(resumed_->config_text, resumed_->config_file);
  } else {
    cfg_ = io::load_wheel_config(request_.config_file, request_.overrides);
    out_ = output_dir(request_.config_file, request_.out_dir);
  }
  threads_ = set_threads(request_.threads);
  drop_ = std::make_unique<wheel::RollingDrop>(cfg_);
  if (cfg_.drop.mode == wheel::TestMode::spin) {
    if (start) throw InputError(cfg_.source_file, "wheel_test.mode", "spin", "a spin run is not a drop of an ensemble");
    drop_->hold_until_ready();  // never released (a resumed run's flag comes back with its state)
    // Within 2 sphere diameters of the carcass (issue 14's fraction_near_wall).
    charge_ = ChargeMeasures(cfg_.carcass.outer_radius_m, 4.0 * drop_->model().sphere_radius_m);
  }
  if (start) {  // resumed, the member's own checkpoint holds its state
    if (!resumed_) {
      try {
        state::Reader r(start->spun_up_state, start->source);
        drop_->load_state(r);
      } catch (const state::MismatchError& e) {
        throw InputError(start->source, "", "", std::string("does not fit this config: ") + e.what());
      }
      drop_->release_after(start->held_to_release ? 0.0 : start->release_delay_s);
    }
    member_ = start;
    member_->spun_up_state.clear();  // loaded: only its facts stay, for the summary
  }
  if (resumed_) {  // before anything is written: a checkpoint that does not fit stops here
    try {
      state::Reader r(resumed_->run_state, (out_ / io::kCheckpointFileName).string());
      DropSteps::state_fields(r, *drop_, resumed_sensor_rows_, resumed_start_energy_, charge_);
    } catch (const state::MismatchError& e) {
      throw InputError((out_ / io::kCheckpointFileName).string(), "", "",
                       std::string("does not fit the run it names: ") + e.what());
    }
    std::string().swap(resumed_->run_state);  // loaded: tens of MB at full scale
  }
}

DropRun::~DropRun() = default;

DropRunResult DropRun::execute() {
  wheel::RollingDrop& drop = *drop_;
  const Simulation& sim = drop.sim();
  const io::RunInfo info = run_info(sim, drop.model().time_step.rayleigh_time_s, threads_, request_.command_line, cfg_.output);
  std::unique_ptr<io::RunWriter> writer_ptr =
      resumed_ ? std::make_unique<io::RunWriter>(io::RunWriter::ResumeTag{}, out_, cfg_.source_file, info,
                                                 resumed_->writer_state)
               : std::make_unique<io::RunWriter>(out_, cfg_.source_file, cfg_.source_text, info);
  io::RunWriter& writer = *writer_ptr;
  std::optional<std::pair<std::size_t, wheel::SystemEnergy>> restored;
  if (resumed_) restored.emplace(resumed_sensor_rows_, resumed_start_energy_);
  DropSteps steps(drop, cfg_, writer, restored, charge_);
  const CheckpointPlan plan{out_ / io::kCheckpointFileName, cfg_.output.checkpoint_every_s, "drop", cfg_.source_file,
                            cfg_.source_text};
  const LoopOutcome loop = run_loop(steps, writer, cfg_.output, request_.quiet, plan,
                                    resumed_ ? std::optional<std::string>(resumed_->loop_state) : std::nullopt);

  if (loop.output_failed) throw OutputError(loop.output_error);
  DropRunResult r;
  r.escaped = drop.escaped();
  nlohmann::json identified = nullptr;
  if (drop.release_time_s() >= 0.0) {
    const ident::Record rec = virtual_record(drop, cfg_, loop.status);
    ident::write_record_csv((out_ / "record.csv").string(), rec);
    try {
      r.identified = ident::identify(rec, ident::IdentOptions{});
      identified = identified_json(*r.identified);
    } catch (const InputError& e) {
      r.identified_note = e.what();  // e.g. an interrupted run without a full window
    }
  }
  io::RunSummary& sum = r.summary;
  sum.wall_seconds = loop.wall_s;
  sum.simulated_seconds = sim.time_s();
  sum.steps = sim.steps_done();
  sum.particle_steps_per_s =
      loop.wall_s > 0 ? static_cast<double>(sim.steps_done()) * static_cast<double>(sim.particles().size()) / loop.wall_s
                      : 0.0;
  sum.status = loop.status;
  const wheel::SystemEnergy e = drop.energy();
  const wheel::WheelModel& model = drop.model();
  sum.extra = {{"escaped", drop.escaped()},
               {"identified", identified},
               {"wheel_mass_kg", drop.wheel_mass_kg()},
               {"rpm", cfg_.drop.rpm},
               {"fill_pct", cfg_.fill.fill_pct},
               {"carcass_model", io::to_string(cfg_.carcass.model)},
               {"carcass", carcass_json(drop.carcass(), cfg_.carcass)},
               {"carcass_geometry", carcass_geometry_json(cfg_, model)},
               {"sphere_radius_m", model.sphere_radius_m},
               {"time_step_s", sim.step_s()},
               {"release_time_s", drop.release_time_s()},
               {"impact_time_s", drop.impact_time_s()},
               {"steady_at_release", drop.steady_reached()},
               {"pad_height_m", drop.pad_height_m()},
               {"energy_balance", energy_balance(steps.start_energy(), e)},
               {"neighbour_builds", sim.neighbour_builds()},
               {"peak_overlap_fraction", sim.peak_overlap_fraction()},
               {"peak_wall_overlap_fraction", sim.peak_wall_overlap_fraction()},
               {"peak_rss_mb", peak_rss_mb()},
               {"stage_seconds_by_phase", stage_seconds_by_phase_json(drop)}};
  if (!r.identified_note.empty()) sum.extra["identified_note"] = r.identified_note;
  // The compliant chassis, where configured (docs/rig.md); absent: a rigid pivot.
  if (cfg_.rig.chassis_stiffness_n_per_m > 0.0)
    sum.extra["rig_chassis"] = {{"stiffness_n_per_m", cfg_.rig.chassis_stiffness_n_per_m},
                                {"mass_kg", cfg_.rig.chassis_mass_kg},
                                {"damping_ns_per_m", cfg_.rig.chassis_damping_ns_per_m},
                                {"max_abs_displacement_since_release_m", drop.rig().chassis_max_abs_displacement_m()}};
  // Where the motor's reaction goes and its torque limit (docs/rig.md): the
  // ingredients that the summary alone should tell apart.
  sum.extra["rig_motor"] = {
      {"reaction", cfg_.rig.motor_reaction == rig::MotorReaction::ground ? "ground" : "arm"},
      {"max_torque_nm", cfg_.rig.motor_max_torque_nm}};
  sum.extra["mode"] = io::to_string(cfg_.drop.mode);
  sum.extra["gravity_mps2"] = cfg_.gravity_magnitude_mps2();  // |g|, m/s^2
  if (cfg_.drop.mode == wheel::TestMode::spin) sum.extra["charge"] =
        charge_json(charge_.result(), ChargeFacts{cfg_.carcass.outer_radius_m,
                                                  {cfg_.gravity_mps2[0], cfg_.gravity_mps2[1], cfg_.gravity_mps2[2]},
                                                  drop.model().sphere_radius_m, charge_.near_wall_gap_m()});
  if (member_) {
    sum.extra["ensemble"] = {{"spun_up_state", member_->source},
                             {"release_delay_s", member_->release_delay_s},
                             {"release_phase_deg", member_->release_phase_deg}};
  }
  writer.finish(sum);
  r.exit_code = loop.completed() ? kExitOk : loop.interrupted() ? kExitInterrupted : kExitRunStopped;
  return r;
}

}  // namespace pfw::run
