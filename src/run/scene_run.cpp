#include "run/scene_run.hpp"

#include <cmath>

#include "common/input_error.hpp"
#include "io/config_load.hpp"
#include "io/lammps_data.hpp"
#include "io/stl_reader.hpp"
#include "run/run_loop.hpp"
#include "run/timing_report.hpp"

namespace pfw::run {

LoadedScene load_scene(const std::string& config_file, const std::vector<std::string>& overrides) {
  LoadedScene out;
  out.config = io::load_scene_config(config_file, overrides);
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
  void write_snapshot(io::RunWriter& w) override { w.write_snapshot(sim_.steps_done(), sim_.time_s(), sim_.particles()); }

private:
  Simulation& sim_;
  std::int64_t total_steps_;
};

}  // namespace

SceneRun::SceneRun(RunRequest request)
    : request_(std::move(request)), loaded_(load_scene(request_.config_file, request_.overrides)) {
  threads_ = set_threads(request_.threads);
  out_ = output_dir(request_.config_file, request_.out_dir);
  total_steps_ =
      static_cast<std::int64_t>(std::ceil(loaded_.config.time.duration_s / loaded_.scene.sim->step_s() - 1e-9));
}

RunResult SceneRun::execute() {
  Simulation& sim = *loaded_.scene.sim;
  const SceneConfig& cfg = loaded_.config;
  io::RunWriter writer(out_, cfg, run_info(sim, loaded_.scene.time_step.rayleigh_time_s, threads_, request_.command_line));
  SceneSteps steps(sim, total_steps_);
  const LoopOutcome loop = run_loop(steps, writer, cfg.output, request_.quiet);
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
  r.exit_code = loop.interrupted() ? kExitInterrupted : loop.completed() ? kExitOk : kExitFailure;
  return r;
}

}  // namespace pfw::run
