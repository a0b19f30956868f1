// pfwheel bench CONFIG.yaml [--steps N] [--settle-steps M] [--threads N] [--contact-law W] [--set ...] [--json]
// Settles the scene (or the drop test), then times N steps of the step
// pipeline alone (no output), with the time each stage took. Speed
// comparisons with the peer codes live in tests/perf/, run side by side on
// one machine, never in unit tests.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "common/json_text.hpp"
#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "io/config_load.hpp"
#include "pfw/version.hpp"
#include "run/run_context.hpp"
#include "run/scene_run.hpp"
#include "run/timing_report.hpp"
#include "wheel/rolling_drop.hpp"

namespace pfw::cli {

namespace {

struct BenchArgs {
  std::string config;
  std::vector<std::string> overrides;
  std::int64_t steps = 10000;
  std::int64_t settle_steps = 2000;
  int threads = 0;
  std::string contact_law = "widest";
  bool json = false;
};

// What a bench steps: the scene's simulation, or the drop test around it.
struct Bench {
  const Simulation* sim = nullptr;
  std::function<void(ContactLawVectors)> set_contact_law;
  std::function<void()> step;          // one step
  std::function<bool()> can_step;      // false once a drop test is done
  std::function<nlohmann::json()> facts;  // what the kind of run adds to the report
  std::string time_step_explanation;
};

int bench_command(const BenchArgs& a) {
  const int threads = run::set_threads(a.threads);
  std::unique_ptr<run::LoadedScene> scene;
  std::unique_ptr<wheel::RollingDrop> drop;
  Bench b;
  wheel::DropStageTiming drop0;  // the drop test's split at the start of the timed steps
  if (io::is_wheel_test_config(a.config)) {
    const wheel::WheelRunConfig cfg = io::load_wheel_config(a.config, a.overrides);
    drop = std::make_unique<wheel::RollingDrop>(cfg);
    b.sim = &drop->sim();
    b.set_contact_law = [&](ContactLawVectors v) { drop->set_contact_law_vectors(v); };
    b.step = [&] { drop->step(); };
    b.can_step = [&] { return !drop->done(); };
    b.facts = [&] {
      return nlohmann::json{{"drop_phase", wheel::phase_name(drop->phase())},
                            {"carcass_nodes", drop->model().mesh.nodes_m.size()},
                            {"drop_stage_seconds", run::stage_seconds_json(drop->timing_total() - drop0)}};
    };
    b.time_step_explanation = drop->model().time_step.explanation;
  } else {
    scene = std::make_unique<run::LoadedScene>(run::load_scene(a.config, a.overrides));
    b.sim = scene->scene.sim.get();
    b.set_contact_law = [&](ContactLawVectors v) { scene->scene.sim->set_contact_law_vectors(v); };
    b.step = [&] { scene->scene.sim->step(); };
    b.can_step = [] { return true; };
    b.facts = [] { return nlohmann::json::object(); };
    b.time_step_explanation = scene->scene.time_step.explanation;
  }
  const Simulation& sim = *b.sim;
  b.set_contact_law(a.contact_law == "scalar"     ? ContactLawVectors::scalar
                    : a.contact_law == "baseline" ? ContactLawVectors::baseline
                                                  : ContactLawVectors::widest);
  const double n = static_cast<double>(sim.particles().size());
  if (!a.json)
    std::printf("bench %s: %.0f particles, %d threads, %s\n  settling %lld steps...\n", a.config.c_str(), n, threads,
                b.time_step_explanation.c_str(), static_cast<long long>(a.settle_steps));
  for (std::int64_t s = 0; s < a.settle_steps && b.can_step(); ++s) b.step();
  const std::int64_t builds0 = sim.neighbour_builds();
  const StageTiming split0 = sim.timing();
  if (drop) drop0 = drop->timing_total();
  const std::int64_t steps0 = sim.steps_done();
  const double t0 = run::wall_clock_s();
  for (std::int64_t s = 0; s < a.steps && b.can_step(); ++s) b.step();
  const double seconds = run::wall_clock_s() - t0;
  const std::int64_t steps = sim.steps_done() - steps0;
  const SeriesSample s = sim.sample();
  nlohmann::json j = {
      {"config", a.config},
      {"code_version", kVersion},
      {"particles", sim.particles().size()},
      {"steps", steps},
      {"settle_steps", a.settle_steps},
      {"threads", threads},
      {"contact_law_isa", sim.contact_law_isa()},  // avx2, baseline (SSE2 on x86-64) or scalar
      {"seconds", seconds},
      {"particle_steps_per_s", seconds > 0 ? n * static_cast<double>(steps) / seconds : 0.0},
      // Each contact counted for both of its particles, as LAMMPS' contact/atom.
      {"contacts_per_particle", 2.0 * static_cast<double>(s.particle_contacts) / n},
      {"wall_contacts", s.wall_contacts},
      {"neighbour_builds", sim.neighbour_builds() - builds0},
      {"pairs_in_list", sim.pair_list_size()},
      {"time_step_s", sim.step_s()},
      {"kinetic_j", s.energy.kinetic_total_j()},
      {"peak_rss_mb", run::peak_rss_mb()}};
  j["stage_seconds"] = run::stage_seconds_json(sim.timing() - split0);
  j.update(b.facts());
  if (a.json) {
    std::cout << json_text(j, -1) << "\n";
  } else {
    std::printf("  %lld steps in %.3f s: %.3g particle-steps/s, %.2f contacts/particle, %lld rebuilds, peak RSS %.1f MB, contact law %s\n",
                static_cast<long long>(steps), seconds, j["particle_steps_per_s"].get<double>(),
                j["contacts_per_particle"].get<double>(), static_cast<long long>(sim.neighbour_builds() - builds0),
                run::peak_rss_mb(), sim.contact_law_isa());
    std::printf("  time split (DEM): %s\n", json_text(j["stage_seconds"], -1).c_str());
    if (drop) std::printf("  time split (drop test, phase %s at the end): %s\n", j["drop_phase"].get<std::string>().c_str(),
                          json_text(j["drop_stage_seconds"], -1).c_str());
  }
  return 0;
}

}  // namespace

void register_bench(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<BenchArgs>();
  auto* sub = app.add_subcommand("bench", "Settle a scene or a drop test, then time N steps (no output files)");
  sub->add_option("config", args->config, "Scene or drop test config (YAML)")->required();
  sub->add_option("--steps", args->steps, "Timed steps (default 10000; a drop test stops when it is done)")
      ->check(whole_number_at_least(1));
  sub->add_option("--settle-steps", args->settle_steps, "Untimed steps before timing (default 2000)")
      ->check(whole_number_at_least(0));
  sub->add_option("--threads", args->threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)")
      ->check(whole_number_at_least(1));
  sub->add_option("--contact-law", args->contact_law,
                  "Vectors of the contact-law loop: widest (default: AVX2 where the CPU has it), baseline "
                  "(SSE2 on x86-64) or scalar; the same results, for timing")
      ->check(CLI::IsMember({"widest", "baseline", "scalar"}));
  sub->add_option("--set", args->overrides, "Override a config value: key.path=value (repeatable)");
  sub->add_flag("--json", args->json, "Print one JSON object");
  sub->callback([args, &exit_code] {
    require_config_file(args->config);
    exit_code = bench_command(*args);
  });
}

}  // namespace pfw::cli
