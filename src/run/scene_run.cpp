#include "run/scene_run.hpp"

#include <algorithm>
#include <cmath>

#include "common/input_error.hpp"
#include "common/output_error.hpp"
#include "io/config_load.hpp"
#include "io/lammps_data.hpp"
#include "io/stl_reader.hpp"
#include "run/charge_report.hpp"
#include "run/run_loop.hpp"
#include "run/timing_report.hpp"

namespace pfw::run {

LoadedScene load_scene(const std::string& config_file, const std::vector<std::string>& overrides,
                       const std::string* config_text) {
  LoadedScene out;
  out.config = config_text ? io::load_scene_config_text(*config_text, config_file, overrides)
                           : io::load_scene_config(config_file, overrides);
  std::vector<TriangleMesh> meshes;
  for (const WallConfig& w : out.config.walls)
    if (w.kind == WallKind::mesh) meshes.push_back(io::read_stl(w.mesh_file, w.mesh_scale));
  ParticleData data;
  const bool from_file = out.config.particles.fill == FillKind::lammps_data;
  if (from_file) data = io::read_lammps_data(out.config.particles.data_file);
  out.scene = build_scene(out.config, meshes, from_file ? &data : nullptr);
  return out;
}

namespace {

// The scene stepped for time.duration_s. A vessel whose motion starts later
// (walls[i].motion.start_s) starts its charge in rigid rotation with it when
// particles.initial_solid_body_rotation asks; with charge_measures the
// charge is sampled over whole revolutions of walls[0].
class SceneSteps : public SteppedRun {
public:
  using StartEnergy = SceneStartEnergy;
  SceneSteps(Simulation& sim, const SceneConfig& cfg, std::int64_t total_steps, ChargeMeasures& charge,
             StartEnergy& e0)
      : sim_(sim), cfg_(cfg), total_steps_(total_steps), charge_(charge), e0_(e0) {
    if (!e0_.set) e0_ = start_energy(sim_.energy());
    const WallConfig* cyl = first_cylinder(cfg);
    if (cfg.particles.initial_solid_body_rotation && cyl && cyl->motion.start_s > 0.0) {
      start_motion_ = &cyl->motion;
      // The first step whose time has the vessel turning (RigidRotation::advance_to).
      start_step_ = static_cast<std::int64_t>(std::ceil(cyl->motion.start_s / sim.step_s() - 1e-9));
    }
    if (cfg.charge_measures.enabled()) {
      const WallMotionConfig& m = cfg.walls.at(0).motion;
      const double rev_s = 60.0 / std::fabs(m.rpm);
      window_open_s_ = m.start_s + cfg.charge_measures.spin_up_revolutions * rev_s;
      window_s_ = cfg.charge_measures.revolutions * rev_s;
      sample_every_s_ = rev_s * cfg.charge_measures.sample_deg / 360.0;
    }
  }
  void step() override {
    // The time of the state before the step is steps_done() * step_s: a
    // function of the step count, so a resumed run starts where the whole one did.
    if (start_motion_ && sim_.steps_done() == start_step_) {
      // The kinetic energy the start gives is the run's input, not made by it.
      const double before_j = sim_.energy().kinetic_total_j();
      give_solid_body_rotation(sim_.mutable_particles(), *start_motion_);
      const double given_j = sim_.energy().kinetic_total_j() - before_j;
      e0_.total_j += given_j;
      e0_.kinetic_j += given_j;
    }
    sim_.step();
    if (cfg_.charge_measures.enabled() && sim_.time_s() >= window_open_s_ - 1e-12 && !charge_.covers(window_s_))
      sample_charge();
  }
  bool finished() const override { return sim_.steps_done() >= total_steps_; }
  std::int64_t steps_done() const override { return sim_.steps_done(); }
  double time_s() const override { return sim_.time_s(); }
  double end_time_s() const override { return static_cast<double>(total_steps_) * sim_.step_s(); }
  void write_series(io::RunWriter& w) override { w.append_series(sim_.sample()); }
  void write_snapshot(io::RunWriter& w) override {
    w.write_snapshot(sim_.steps_done(), sim_.time_s(), sim_.particles(), mesh_wall_frames(sim_));
  }
  void save_state(state::Writer& w) const override { state_fields(w, sim_, cfg_, charge_, e0_); }
  template <class Archive, class Sim, class Charge, class Energy>
  static void state_fields(Archive& ar, Sim& sim, const SceneConfig& cfg, Charge& charge, Energy& e0) {
    ar.object("dem", sim);
    if (cfg.charge_measures.enabled()) ar.object("charge", charge);
    ar.field("start_total_j", e0.total_j); ar.field("start_kinetic_j", e0.kinetic_j);
    ar.field("start_potential_j", e0.potential_j); ar.field("start_elastic_j", e0.elastic_j);
  }
  std::string instability() const override { return sim_.instability(); }
  // The ledger's total (kinetic, elastic, potential, dissipated, less the
  // walls' and the stiffness change's work) is constant in a sound run.
  std::string energy_growth() const override {
    const EnergyLedger e = sim_.energy();
    const double created_j = (e.kinetic_total_j() + e.elastic_total_j() + e.potential_gravity_j +
                              e.dissipated_total_j() - e.work_by_walls_j - e.work_by_stiffness_change_j) -
                             e0_.total_j;
    const double handled_j = std::fabs(e0_.kinetic_j) + std::fabs(e0_.elastic_j) +
                             std::fabs(e.potential_gravity_j - e0_.potential_j) + std::fabs(e.kinetic_total_j()) +
                             std::fabs(e.elastic_total_j()) + std::fabs(e.dissipated_total_j()) +
                             std::fabs(e.work_by_walls_j) + std::fabs(e.work_by_stiffness_change_j);
    return energy_growth_message(created_j, handled_j);
  }

private:
  // A sample every sample_every_s_ from the window's first.
  void sample_charge() {
    const double t = sim_.time_s();
    if (!charge_.due(t, sample_every_s_)) return;
    const Wall& vessel = sim_.walls().at(0);
    const ChargeAxis axis{vessel.motion.axis_point_m, vessel.motion.axis, vessel.motion.omega_radps};
    const Particles& p = sim_.particles();
    charge_.sample(p, axis, t, [&](std::size_t i) {
      // The sphere's surface to the vessel's cylinder (particles inside it).
      k::Vec3 radial;
      k::cylinder_radial({p.x_m[i], p.y_m[i], p.z_m[i]}, vessel.point_m, vessel.direction, 0.0, radial);
      return vessel.radius_m - k::norm(radial) - p.radius_m[i];
    });
  }

  static StartEnergy start_energy(const EnergyLedger& e) {
    StartEnergy s;
    s.kinetic_j = e.kinetic_total_j();
    s.potential_j = e.potential_gravity_j;
    s.elastic_j = e.elastic_total_j();
    s.total_j = s.kinetic_j + s.elastic_j + s.potential_j + e.dissipated_total_j() - e.work_by_walls_j -
                e.work_by_stiffness_change_j;
    s.set = true;
    return s;
  }

  Simulation& sim_;
  const SceneConfig& cfg_;
  std::int64_t total_steps_;
  ChargeMeasures& charge_;
  StartEnergy& e0_;
  const WallMotionConfig* start_motion_ = nullptr;
  std::int64_t start_step_ = -1;
  double window_open_s_ = 0, window_s_ = 0, sample_every_s_ = 0;
};

}  // namespace

namespace {
std::optional<io::Checkpoint> scene_checkpoint(const RunRequest& req) {
  if (req.resume_dir.empty()) return std::nullopt;
  const std::filesystem::path file = std::filesystem::path(req.resume_dir) / io::kCheckpointFileName;
  io::Checkpoint c = io::read_checkpoint(file);
  if (c.kind != "scene") throw InputError(file.string(), "kind", c.kind, "not a scene run's checkpoint");
  return c;
}
}  // namespace

SceneRun::SceneRun(RunRequest request)
    : request_(std::move(request)), resumed_(scene_checkpoint(request_)),
      loaded_(resumed_ ? load_scene(resumed_->config_file, {}, &resumed_->config_text)
                       : load_scene(request_.config_file, request_.overrides)) {
  threads_ = set_threads(request_.threads);
  out_ = resumed_ ? std::filesystem::path(request_.resume_dir) : output_dir(request_.config_file, request_.out_dir);
  if (resumed_) {  // before anything is written: a checkpoint that does not fit stops here
    const std::string file = (out_ / io::kCheckpointFileName).string();
    try {
      state::Reader r(resumed_->run_state, file);
      SceneSteps::state_fields(r, *loaded_.scene.sim, loaded_.config, charge_, start_energy_);
      start_energy_.set = true;  // the guard's reference is the checkpoint's, not the resumed state's
    } catch (const state::MismatchError& e) {
      throw InputError(file, "", "", std::string("does not fit the run it names: ") + e.what());
    }
    std::string().swap(resumed_->run_state);  // loaded: no second copy for the whole run
  }
  total_steps_ =
      static_cast<std::int64_t>(std::ceil(loaded_.config.time.duration_s / loaded_.scene.sim->step_s() - 1e-9));
}

namespace {
// The smallest particle radius of a scene.
double min_radius_m(const Particles& p) {
  double r = 1e300;
  for (double x : p.radius_m) r = std::min(r, x);
  return p.size() ? r : 0.0;
}
}  // namespace

RunResult SceneRun::execute() {
  Simulation& sim = *loaded_.scene.sim;
  const SceneConfig& cfg = loaded_.config;
  const io::RunInfo info = run_info(sim, loaded_.scene.time_step.rayleigh_time_s, threads_, request_.command_line, cfg.output);
  std::unique_ptr<io::RunWriter> writer_ptr =
      resumed_ ? std::make_unique<io::RunWriter>(io::RunWriter::ResumeTag{}, out_, cfg.source_file, info,
                                                 resumed_->writer_state)
               : std::make_unique<io::RunWriter>(out_, cfg, info);
  io::RunWriter& writer = *writer_ptr;
  if (cfg.charge_measures.enabled() && !resumed_)
    charge_ = ChargeMeasures(cfg.walls.at(0).radius_m, 4.0 * min_radius_m(sim.particles()));  // 2 diameters
  SceneSteps steps(sim, cfg, total_steps_, charge_, start_energy_);
  const CheckpointPlan plan{out_ / io::kCheckpointFileName, cfg.output.checkpoint_every_s, "scene", cfg.source_file,
                            cfg.source_text};
  const LoopOutcome loop = run_loop(steps, writer, cfg.output, request_.quiet, plan,
                                    resumed_ ? std::optional<std::string>(resumed_->loop_state) : std::nullopt);
  if (loop.output_failed) throw OutputError(loop.output_error);
  RunResult r;
  io::RunSummary& sum = r.summary;
  const std::int64_t s = sim.steps_done();
  sum.wall_seconds = loop.wall_s;
  sum.simulated_seconds = sim.time_s();
  sum.steps = s;
  sum.particle_steps_per_s =
      loop.wall_s > 0 ? static_cast<double>(s) * static_cast<double>(sim.particles().size()) / loop.wall_s : 0.0;
  sum.status = loop.status;
  const EnergyLedger e = sim.energy();
  const SeriesSample last = sim.sample();
  sum.extra = {{"neighbour_builds", sim.neighbour_builds()},
               {"peak_overlap_fraction", sim.peak_overlap_fraction()},
               {"peak_wall_overlap_fraction", sim.peak_wall_overlap_fraction()},
               {"time_step_s", sim.step_s()},
               {"particle_contacts", last.particle_contacts},
               {"wall_contacts", last.wall_contacts},
               {"peak_rss_mb", peak_rss_mb()},
               {"kinetic_j", e.kinetic_total_j()},
               {"dissipated_j", e.dissipated_total_j()},
               {"stage_seconds", stage_seconds_json(sim.timing())}};
  if (cfg.periodic.index() >= 0)
    sum.extra["periodic"] = {{"axis", std::string(1, "xyz"[cfg.periodic.index()])},
                             {"min_m", cfg.periodic.min_m},
                             {"max_m", cfg.periodic.max_m}};
  if (cfg.charge_measures.enabled()) {
    const Vec3Array& g = cfg.gravity_mps2;
    sum.extra["charge"] = charge_json(
        charge_.result(), ChargeFacts{cfg.walls.at(0).radius_m, {g[0], g[1], g[2]},
                                      min_radius_m(sim.particles()), charge_.near_wall_gap_m()});
  }
  writer.finish(sum);
  r.exit_code = loop.interrupted() ? kExitInterrupted
                : loop.completed() ? kExitOk
                : loop.unstable()  ? kExitRunStopped
                                   : kExitFailure;
  return r;
}

}  // namespace pfw::run
