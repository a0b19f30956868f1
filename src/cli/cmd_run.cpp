// pfwheel run CONFIG.yaml [--set key.path=value ...] [--out DIR] [--threads N] [--quiet]
// pfwheel run --resume OUT [--threads N] [--quiet]
// Parses the command and prints; the runs themselves are src/run's.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "common/input_error.hpp"
#include "io/checkpoint.hpp"
#include "io/config_load.hpp"
#include "pfw/version.hpp"
#include "run/drop_ensemble.hpp"
#include "run/drop_run.hpp"
#include "run/scene_run.hpp"

namespace pfw::cli {

namespace {

void print_result_line(const io::RunSummary& sum) {
  std::printf("%s after %.4g s simulated (%lld steps) in %.2f s wall: %.3g particle-steps/s\n", sum.status.c_str(),
              sum.simulated_seconds, static_cast<long long>(sum.steps), sum.wall_seconds, sum.particle_steps_per_s);
}

int run_scene(const run::RunRequest& req) {
  run::SceneRun r(req);  // bad input stops here, nothing written
  const Simulation& sim = r.sim();
  if (!req.quiet) {
    std::printf("pfwheel %s: %s\n", kVersion, r.scene().config.source_file.c_str());
    std::printf("  %zu particles, %zu walls, %d threads\n", sim.particles().size(), sim.walls().size(), r.threads());
    std::printf("  %s\n", r.scene().scene.time_step.explanation.c_str());
    std::printf("  %lld steps to %.4g s; output in %s\n", static_cast<long long>(r.total_steps()),
                r.scene().config.time.duration_s, r.out_dir().string().c_str());
  }
  const run::RunResult res = r.execute();
  if (res.exit_code == run::kExitRunStopped)
    std::fprintf(stderr, "pfwheel: the run stopped itself (exit %d): %s\n", run::kExitRunStopped,
                 res.summary.status.c_str());
  if (!req.quiet) {
    print_result_line(res.summary);
    const EnergyLedger e = sim.energy();
    const SeriesSample last = sim.sample();
    std::printf("  kinetic %.4g J, elastic %.4g J, dissipated %.4g J (damping %.4g, friction %.4g, rolling %.4g), "
                "wall work %.4g J\n",
                e.kinetic_total_j(), e.elastic_total_j(), e.dissipated_total_j(),
                e.dissipated_normal_damping_j + e.dissipated_tangential_damping_j, e.dissipated_sliding_friction_j,
                e.dissipated_rolling_j, e.work_by_walls_j);
    std::printf("  %lld particle contacts (%.2f per particle), %lld wall contacts, %lld neighbour builds\n",
                static_cast<long long>(last.particle_contacts),
                2.0 * static_cast<double>(last.particle_contacts) / static_cast<double>(sim.particles().size()),
                static_cast<long long>(last.wall_contacts), static_cast<long long>(sim.neighbour_builds()));
    std::printf("  wrote %s/run.h5, run.xdmf, summary.json\n", r.out_dir().string().c_str());
  }
  return res.exit_code;
}

int run_drop(const run::RunRequest& req) {
  run::DropRun r(req);  // bad input stops here, nothing written
  const wheel::WheelRunConfig& cfg = r.config();
  const wheel::RollingDrop& drop = r.drop();
  const wheel::WheelModel& model = drop.model();
  if (!req.quiet) {
    std::printf("pfwheel %s: %s %s\n", kVersion,
                cfg.drop.mode == wheel::TestMode::spin ? "spin run (the hold, then the charge measured)"
                                                       : "rolling drop test",
                cfg.source_file.c_str());
    std::printf("  %lld spheres (r = %.4g m, %.1f %% of %lld), carcass %s (%zu nodes, link k %.3g N/m), %d threads\n",
                static_cast<long long>(model.spheres), model.sphere_radius_m, cfg.fill.fill_pct,
                static_cast<long long>(cfg.fill.max_count), io::to_string(cfg.carcass.model), model.mesh.nodes_m.size(),
                drop.carcass().link_stiffness_n_per_m(), r.threads());
    std::printf("  %s\n", model.time_step.explanation.c_str());
    std::printf("  %.4g rpm, drop %.4g m, wheel mass %.4g kg; output in %s\n", cfg.drop.rpm, cfg.drop.drop_height_m,
                drop.wheel_mass_kg(), r.out_dir().string().c_str());
  }
  const run::DropRunResult res = r.execute();
  const io::RunSummary& sum = res.summary;
  if (!req.quiet) {
    print_result_line(sum);
    if (cfg.drop.mode == wheel::TestMode::spin) {
      const nlohmann::json& c = sum.extra["charge"];
      const auto num = [&](const char* k) { return c[k].is_number() ? c[k].get<double>() : std::nan(""); };
      std::printf("  spin run: hold %s; charge over %.3g revolutions at %.4g rpm (Fr %.3g, Davis %.4g rpm): centre "
                  "of mass %.3g mm off the axis (drift %.3g mm, %s), granular temperature %.3g of omega R, %.3g near "
                  "the wall, %.3g co-rotating; %lld escaped\n",
                  drop.steady_reached() ? "steady" : "at spin_max_s, not steady", num("revolutions_measured"),
                  num("mean_rpm"), num("froude_number"), num("davis_rpm"), num("com_offset_mm"), num("com_drift_mm"),
                  c["steady"].get<bool>() ? "steady" : "UNSTEADY", num("granular_temperature_frac"),
                  num("fraction_near_wall"), num("fraction_corotating"), static_cast<long long>(res.escaped));
      std::printf("  wrote %s/run.h5, run.xdmf, summary.json\n", r.out_dir().string().c_str());
    }
  }
  if (!req.quiet && cfg.drop.mode == wheel::TestMode::drop) {
    std::printf("  released at %.4g s (%s), impact at %.4g s; %lld escaped\n", drop.release_time_s(),
                drop.steady_reached() ? "steady" : "at spin_max_s, not steady", drop.impact_time_s(),
                static_cast<long long>(res.escaped));
    const nlohmann::json& eb = sum.extra["energy_balance"];
    std::printf("  energy: in %.4g J (motor %.4g, potential %.4g), out %.4g J: balance %.3g %%\n",
                eb["input_j"].get<double>(), eb["motor_work_j"].get<double>(), eb["potential_lost_j"].get<double>(),
                eb["output_j"].get<double>(), 100.0 * eb["relative_error"].get<double>());
    if (res.identified) {
      const ident::LsdofParams& p = res.identified->chosen();
      std::printf("  identified (%s): zeta %.4g, fd %.4g Hz, fn %.4g Hz, k %.4g N/m, c %.4g N s/m\n",
                  ident::method_name(res.identified->method), p.zeta, p.fd_hz, p.fn_hz, p.k_N_per_m, p.c_Ns_per_m);
      const ident::LsdofParams& t = res.identified->timefit.params;
      std::printf("  timefit beside it: zeta %.4g, fd %.4g Hz, fn %.4g Hz, k %.4g N/m\n", t.zeta, t.fd_hz, t.fn_hz,
                  t.k_N_per_m);
      if (!res.identified->pia_certified) std::printf("  note: %s\n", res.identified->pia_note.c_str());
    } else if (!res.identified_note.empty()) {
      std::printf("  not identified: %s\n", res.identified_note.c_str());
    }
    std::printf("  wrote %s/run.h5, run.xdmf, record.csv, summary.json\n", r.out_dir().string().c_str());
  }
  if (res.exit_code == run::kExitRunStopped && res.escaped > 0)
    std::fprintf(stderr, "pfwheel: %lld spheres left the carcass at t = %.4g s: the run stopped (exit %d)\n",
                 static_cast<long long>(res.escaped), sum.simulated_seconds, run::kExitRunStopped);
  else if (res.exit_code == run::kExitRunStopped)
    std::fprintf(stderr, "pfwheel: the drop test stopped itself at t = %.4g s (exit %d): %s\n", sum.simulated_seconds,
                 run::kExitRunStopped, sum.status.c_str());
  return res.exit_code;
}

int run_ensemble(const run::RunRequest& req) {
  run::DropEnsemble e(req);  // bad input stops here, nothing written
  const wheel::WheelRunConfig& cfg = e.config();
  if (!req.quiet)
    std::printf("pfwheel %s: an ensemble of %d rolling drop tests %s (%.4g rpm, fill %.1f %%); output in %s\n",
                kVersion, cfg.drop.ensemble_drops, cfg.source_file.c_str(), cfg.drop.rpm, cfg.fill.fill_pct,
                e.out_dir().string().c_str());
  const run::EnsembleResult res = e.execute();
  if (!req.quiet && res.summary.contains("identified")) {
    for (const char* p : {"zeta", "fd_hz", "k_N_per_m"}) {
      const nlohmann::json& s = res.summary["identified"][p];
      if (s.value("n", 0) >= 2)
        std::printf("  %s: mean %.4g, sd %.3g, 95 %% interval [%.4g, %.4g] over %d drops\n", p,
                    s["mean"].get<double>(), s["sd"].get<double>(), s["ci95"][0].get<double>(),
                    s["ci95"][1].get<double>(), s["n"].get<int>());
    }
    std::printf("  %s in %.1f s wall; wrote %s/ensemble.json\n", res.summary["status"].get<std::string>().c_str(),
                res.summary["wall_seconds"].get<double>(), e.out_dir().string().c_str());
  }
  return res.exit_code;
}

}  // namespace

void register_run(CLI::App& app, int& exit_code, const std::string& command_line) {
  auto req = std::make_shared<run::RunRequest>();
  auto* sub = app.add_subcommand("run", "Run a simulation: writes OUT/run.h5, OUT/run.xdmf and OUT/summary.json (a drop test config, with wheel_test:, also OUT/record.csv)");
  sub->add_option("config", req->config_file, "Scene or drop test config (YAML); not with --resume");
  sub->add_option("--set", req->overrides, "Override a config value: key.path=value (repeatable)");
  sub->add_option("--out", req->out_dir, "Output directory (default out/<config name>)");
  sub->add_option("--threads", req->threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)")
      ->check(whole_number_at_least(1));
  sub->add_flag("--quiet", req->quiet, "No progress line and no summary on stdout");
  sub->add_option("--resume", req->resume_dir,
                  "Continue the run in this output folder from its last checkpoint (OUT/checkpoint.pfwstate, written "
                  "every output.checkpoint_every_s and at SIGINT/SIGTERM): the config comes from the checkpoint, and "
                  "the outputs come out as the uninterrupted run's, bit for bit");
  sub->callback([req, &exit_code, &command_line] {
    req->command_line = command_line;
    if (!req->resume_dir.empty()) {
      if (!req->config_file.empty() || !req->overrides.empty() || !req->out_dir.empty())
        throw InputError("", "--resume", req->resume_dir,
                         "takes no CONFIG, --set or --out: the run goes on with the config of its checkpoint, in its "
                         "folder");
      const io::Checkpoint c = io::peek_checkpoint(std::filesystem::path(req->resume_dir) / io::kCheckpointFileName);
      if (!req->quiet)
        std::printf("resuming %s from its checkpoint at %.6g s simulated (step %lld)\n", req->resume_dir.c_str(),
                    c.time_s, static_cast<long long>(c.step));
      exit_code = c.kind == "drop" ? run_drop(*req) : run_scene(*req);
      return;
    }
    if (req->config_file.empty()) throw CLI::RequiredError("config");
    require_config_file(req->config_file);
    if (!io::is_wheel_test_config(req->config_file)) {
      exit_code = run_scene(*req);
    } else if (io::load_wheel_config(req->config_file, req->overrides).drop.ensemble_drops > 1) {
      exit_code = run_ensemble(*req);
    } else {
      exit_code = run_drop(*req);
    }
  });
}

}  // namespace pfw::cli
