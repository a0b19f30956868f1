#include "run/scene_run.hpp"

#include <cmath>

#include "common/input_error.hpp"
#include "io/config_load.hpp"
#include "io/lammps_data.hpp"
#include "io/stl_reader.hpp"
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

// The scene stepped for time.duration_s.
class SceneSteps : public SteppedRun {
public:
  SceneSteps(Simulation& sim, std::int64_t total_steps) : sim_(sim), total_steps_(total_steps) {}
  void step() override { sim_.step(); }
  bool finished() const override { return sim_.steps_done() >= total_steps_; }
  std::int64_t steps_done() const override { return sim_.steps_done(); }
  double time_s() const override { return sim_.time_s(); }
  double end_time_s() const override { return static_cast<double>(total_steps_) * sim_.step_s(); }
  void write_series(io::RunWriter& w) override { w.append_series(sim_.sample()); }
  void write_snapshot(io::RunWriter& w) override {
    w.write_snapshot(sim_.steps_done(), sim_.time_s(), sim_.particles(), mesh_wall_frames(sim_));
  }
  void save_state(state::Writer& w) const override { w.object("dem", sim_); }
  std::string instability() const override { return sim_.instability(); }

private:
  Simulation& sim_;
  std::int64_t total_steps_;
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
      r.object("dem", *loaded_.scene.sim);
    } catch (const state::MismatchError& e) {
      throw InputError(file, "", "", std::string("does not fit the run it names: ") + e.what());
    }
    std::string().swap(resumed_->run_state);  // loaded: no second copy for the whole run
  }
  total_steps_ =
      static_cast<std::int64_t>(std::ceil(loaded_.config.time.duration_s / loaded_.scene.sim->step_s() - 1e-9));
}

RunResult SceneRun::execute() {
  Simulation& sim = *loaded_.scene.sim;
  const SceneConfig& cfg = loaded_.config;
  const io::RunInfo info = run_info(sim, loaded_.scene.time_step.rayleigh_time_s, threads_, request_.command_line);
  std::unique_ptr<io::RunWriter> writer_ptr =
      resumed_ ? std::make_unique<io::RunWriter>(io::RunWriter::ResumeTag{}, out_, cfg.source_file, info,
                                                 resumed_->writer_state)
               : std::make_unique<io::RunWriter>(out_, cfg, info);
  io::RunWriter& writer = *writer_ptr;
  SceneSteps steps(sim, total_steps_);
  const CheckpointPlan plan{out_ / io::kCheckpointFileName, cfg.output.checkpoint_every_s, "scene", cfg.source_file,
                            cfg.source_text};
  const LoopOutcome loop = run_loop(steps, writer, cfg.output, request_.quiet, plan,
                                    resumed_ ? std::optional<std::string>(resumed_->loop_state) : std::nullopt);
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
               {"time_step_s", sim.step_s()},
               {"particle_contacts", last.particle_contacts},
               {"wall_contacts", last.wall_contacts},
               {"peak_rss_mb", peak_rss_mb()},
               {"kinetic_j", e.kinetic_total_j()},
               {"dissipated_j", e.dissipated_total_j()},
               {"stage_seconds", stage_seconds_json(sim.timing())}};
  writer.finish(sum);
  r.exit_code = loop.interrupted() ? kExitInterrupted
                : loop.completed() ? kExitOk
                : loop.unstable()  ? kExitRunStopped
                                   : kExitFailure;
  return r;
}

}  // namespace pfw::run
