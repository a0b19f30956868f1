// pfwheel run CONFIG.yaml [--set key.path=value ...] [--out DIR] [--threads N] [--quiet]
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli/commands.hpp"
#include "cli/drop_run.hpp"
#include "cli/scene_setup.hpp"
#include "common/input_error.hpp"
#include "io/config_load.hpp"
#include "io/run_writer.hpp"
#include "pfw/version.hpp"

namespace pfw::cli {

namespace {

struct RunArgs {
  std::string config;
  std::vector<std::string> overrides;
  std::string out_dir;
  int threads = 0;
  bool quiet = false;
};

int run_command(const RunArgs& a, const std::string& command_line) {
  if (io::is_wheel_test_config(a.config))
    return run_drop_test(a.config, a.overrides, a.out_dir, a.threads, a.quiet, command_line);
  LoadedScene ls = load_scene(a.config, a.overrides);  // bad input stops here, nothing written
  const int threads = set_threads(a.threads);
  Simulation& sim = *ls.scene.sim;
  const SceneConfig& cfg = ls.config;
  const std::filesystem::path out = output_dir(a.config, a.out_dir);
  const auto total_steps = static_cast<std::int64_t>(std::ceil(cfg.time.duration_s / sim.step_s() - 1e-9));
  if (!a.quiet) {
    std::printf("pfwheel %s: %s\n", kVersion, a.config.c_str());
    std::printf("  %zu particles, %zu walls, %d threads\n", sim.particles().size(), sim.walls().size(), threads);
    std::printf("  %s\n", ls.scene.time_step.explanation.c_str());
    std::printf("  %lld steps to %.4g s; output in %s\n", static_cast<long long>(total_steps), cfg.time.duration_s,
                out.string().c_str());
  }
  const io::RunInfo info = run_info(sim, ls.scene.time_step.rayleigh_time_s, threads, command_line);
  io::RunWriter writer(out, cfg, info);

  install_stop_handlers();
  Progress progress(cfg.time.duration_s, a.quiet);
  const double t0 = wall_clock_s();
  writer.append_series(sim.sample());
  writer.write_snapshot(sim.steps_done(), sim.time_s(), sim.particles());
  const std::int64_t series_every = cfg.output.series_every_steps;
  const std::int64_t snap_every = cfg.output.snapshot_every_steps;
  bool interrupted = false;
  while (sim.steps_done() < total_steps) {
    if (g_stop_requested.load()) { interrupted = true; break; }
    sim.step();
    const std::int64_t s = sim.steps_done();
    if (s % series_every == 0) writer.append_series(sim.sample());
    if (snap_every > 0 && s % snap_every == 0 && s != total_steps)
      writer.write_snapshot(s, sim.time_s(), sim.particles());
    progress.update(sim.time_s(), s);
  }
  progress.finish();
  const std::int64_t s = sim.steps_done();
  if (s % series_every != 0) writer.append_series(sim.sample());
  writer.write_snapshot(s, sim.time_s(), sim.particles());
  const double wall = wall_clock_s() - t0;
  io::RunSummary sum;
  sum.wall_seconds = wall;
  sum.simulated_seconds = sim.time_s();
  sum.steps = s;
  sum.particle_steps_per_s = wall > 0 ? static_cast<double>(s) * static_cast<double>(sim.particles().size()) / wall : 0.0;
  sum.status = interrupted ? "interrupted" : "completed";
  const EnergyLedger e = sim.energy();
  const SeriesSample last = sim.sample();
  sum.extra = {{"neighbour_builds", sim.neighbour_builds()},
               {"time_step_s", sim.step_s()},
               {"particle_contacts", last.particle_contacts},
               {"wall_contacts", last.wall_contacts},
               {"peak_rss_mb", peak_rss_mb()},
               {"kinetic_j", e.kinetic_total_j()},
               {"dissipated_j", e.dissipated_total_j()}};
  writer.finish(sum);
  if (!a.quiet) {
    std::printf("%s after %.4g s simulated (%lld steps) in %.2f s wall: %.3g particle-steps/s\n",
                sum.status.c_str(), sum.simulated_seconds, static_cast<long long>(s), wall, sum.particle_steps_per_s);
    std::printf("  kinetic %.4g J, elastic %.4g J, dissipated %.4g J (damping %.4g, friction %.4g, rolling %.4g), "
                "wall work %.4g J\n",
                e.kinetic_total_j(), e.elastic_total_j(), e.dissipated_total_j(),
                e.dissipated_normal_damping_j + e.dissipated_tangential_damping_j, e.dissipated_sliding_friction_j,
                e.dissipated_rolling_j, e.work_by_walls_j);
    std::printf("  %lld particle contacts (%.2f per particle), %lld wall contacts, %lld neighbour builds\n",
                static_cast<long long>(last.particle_contacts),
                2.0 * static_cast<double>(last.particle_contacts) / static_cast<double>(sim.particles().size()),
                static_cast<long long>(last.wall_contacts), static_cast<long long>(sim.neighbour_builds()));
    std::printf("  wrote %s/run.h5, run.xdmf, summary.json\n", out.string().c_str());
  }
  return interrupted ? kExitInterrupted : kExitOk;
}

}  // namespace

void register_run(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<RunArgs>();
  auto* sub = app.add_subcommand("run", "Run a simulation: writes OUT/run.h5, OUT/run.xdmf and OUT/summary.json (a drop test config, with wheel_test:, also OUT/record.csv)");
  sub->add_option("config", args->config, "Scene config (YAML)")->required()->check(CLI::ExistingFile);
  sub->add_option("--set", args->overrides, "Override a config value: key.path=value (repeatable)");
  sub->add_option("--out", args->out_dir, "Output directory (default out/<config name>)");
  sub->add_option("--threads", args->threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--quiet", args->quiet, "No progress line and no summary on stdout");
  sub->callback([args, &exit_code, &app] {
    std::string cmd = "pfwheel run " + args->config;
    for (const auto& o : args->overrides) cmd += " --set " + o;
    (void)app;
    exit_code = run_command(*args, cmd);
  });
}

}  // namespace pfw::cli
