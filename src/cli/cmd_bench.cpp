// pfwheel bench CONFIG.yaml [--steps N] [--settle-steps M] [--threads N] [--contact-law W] [--set ...] [--json]
// Settles the scene, then times N steps of the step pipeline alone (no
// output). Speed comparisons with the peer codes live in tests/perf/, run
// side by side on one machine, never in unit tests.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "run/run_context.hpp"
#include "run/scene_run.hpp"
#include "pfw/version.hpp"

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

int bench_command(const BenchArgs& a) {
  run::LoadedScene ls = run::load_scene(a.config, a.overrides);
  const int threads = run::set_threads(a.threads);
  Simulation& sim = *ls.scene.sim;
  sim.set_contact_law_vectors(a.contact_law == "scalar"     ? ContactLawVectors::scalar
                              : a.contact_law == "baseline" ? ContactLawVectors::baseline
                                                            : ContactLawVectors::widest);
  const double n = static_cast<double>(sim.particles().size());
  if (!a.json)
    std::printf("bench %s: %.0f particles, %d threads, %s\n  settling %lld steps...\n", a.config.c_str(), n, threads,
                ls.scene.time_step.explanation.c_str(), static_cast<long long>(a.settle_steps));
  sim.advance(a.settle_steps);
  const std::int64_t builds0 = sim.neighbour_builds();
  const StageTiming split0 = sim.timing();
  const double t0 = run::wall_clock_s();
  sim.advance(a.steps);
  const double seconds = run::wall_clock_s() - t0;
  const SeriesSample s = sim.sample();
  nlohmann::json j = {
      {"config", a.config},
      {"code_version", kVersion},
      {"particles", sim.particles().size()},
      {"steps", a.steps},
      {"settle_steps", a.settle_steps},
      {"threads", threads},
      {"contact_law_isa", sim.contact_law_isa()},  // avx2, baseline (SSE2 on x86-64) or scalar
      {"seconds", seconds},
      {"particle_steps_per_s", seconds > 0 ? n * static_cast<double>(a.steps) / seconds : 0.0},
      // Each contact counted for both of its particles, as LAMMPS' contact/atom.
      {"contacts_per_particle", 2.0 * static_cast<double>(s.particle_contacts) / n},
      {"wall_contacts", s.wall_contacts},
      {"neighbour_builds", sim.neighbour_builds() - builds0},
      {"pairs_in_list", sim.pair_list_size()},
      {"time_step_s", sim.step_s()},
      {"kinetic_j", s.energy.kinetic_total_j()},
      {"peak_rss_mb", run::peak_rss_mb()}};
  const StageTiming& split = sim.timing();
  j["stage_seconds"] = {{"integrate", split.integrate_s - split0.integrate_s},
                        {"rebuild_check", split.rebuild_check_s - split0.rebuild_check_s},
                        {"rebuild", split.rebuild_s - split0.rebuild_s},
                        {"pair_forces", split.pair_forces_s - split0.pair_forces_s},
                        {"particle_pass", split.particle_pass_s - split0.particle_pass_s}};
  if (a.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::printf("  %lld steps in %.3f s: %.3g particle-steps/s, %.2f contacts/particle, %lld rebuilds, peak RSS %.1f MB, contact law %s\n",
                static_cast<long long>(a.steps), seconds, j["particle_steps_per_s"].get<double>(),
                j["contacts_per_particle"].get<double>(), static_cast<long long>(sim.neighbour_builds() - builds0),
                run::peak_rss_mb(), sim.contact_law_isa());
    std::printf("  time split: %s\n", j["stage_seconds"].dump().c_str());
  }
  return 0;
}

}  // namespace

void register_bench(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<BenchArgs>();
  auto* sub = app.add_subcommand("bench", "Settle a scene, then time N steps (no output files)");
  sub->add_option("config", args->config, "Scene config (YAML)")->required()->check(CLI::ExistingFile);
  sub->add_option("--steps", args->steps, "Timed steps (default 10000)")->check(CLI::PositiveNumber);
  sub->add_option("--settle-steps", args->settle_steps, "Untimed steps before timing (default 2000)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--threads", args->threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--contact-law", args->contact_law,
                  "Vectors of the contact-law loop: widest (default: AVX2 where the CPU has it), baseline "
                  "(SSE2 on x86-64) or scalar; the same results, for timing")
      ->check(CLI::IsMember({"widest", "baseline", "scalar"}));
  sub->add_option("--set", args->overrides, "Override a config value: key.path=value (repeatable)");
  sub->add_flag("--json", args->json, "Print one JSON object");
  sub->callback([args, &exit_code] { exit_code = bench_command(*args); });
}

}  // namespace pfw::cli
