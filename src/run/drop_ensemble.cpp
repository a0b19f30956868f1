#include "run/drop_ensemble.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

#include "common/atomic_file.hpp"
#include "common/json_text.hpp"
#include "common/input_error.hpp"
#include "io/checkpoint.hpp"
#include "io/config_load.hpp"
#include "pfw/version.hpp"

namespace pfw::run {

namespace {

// Student's t, 97.5 % quantile, for 1..30 degrees of freedom (any table,
// e.g. NIST/SEMATECH e-Handbook 1.3.6.7.2); the normal's 1.96 beyond.
double t975(int dof) {
  static constexpr double kTable[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                      2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                      2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  return dof >= 1 && dof <= 30 ? kTable[dof - 1] : 1.96;
}

std::string drop_folder(int k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "drop_%02d", k);
  return buf;
}

// The spun-up state of this config, computed or (same config and build) reused.
struct SpunUp {
  std::string state;
  double time_s = 0;
  bool steady = false, reused = false;
  double wall_s = 0;
};

SpunUp spun_up_state(const wheel::WheelRunConfig& cfg, const std::filesystem::path& file, bool quiet,
                     bool& interrupted) {
  SpunUp out;
  if (std::filesystem::exists(file)) {
    try {
      const io::Checkpoint c = io::read_checkpoint(file);
      if (c.kind == "spun_up" && c.config_text == cfg.source_text) {
        out.state = c.run_state;
        out.time_s = c.time_s;
        out.reused = true;
        wheel::RollingDrop probe(cfg);  // the steady flag, and a check that it loads
        state::Reader r(out.state, file.string());
        probe.load_state(r);
        out.steady = probe.steady_reached();
        if (!quiet) std::printf("  spun-up state reused: %s (%.4g s of hold)\n", file.string().c_str(), out.time_s);
        return out;
      }
    } catch (const std::exception&) {
      // another build or config, or damaged: computed again below
    }
  }
  const double t0 = wall_clock_s();
  wheel::RollingDrop drop(cfg);
  drop.hold_until_ready();
  install_stop_handlers();
  Progress progress(drop.time_s(), drop.sim().steps_done(), quiet);
  while (!drop.ready_to_release()) {
    if (g_stop_requested.load()) {
      interrupted = true;
      progress.finish();
      return out;
    }
    drop.step();
    progress.update(drop.time_s(), drop.sim().steps_done(), drop.max_hold_end_s(), /*end_is_bound=*/true);
  }
  progress.finish();
  state::Writer w;
  drop.save_state(w);
  io::Checkpoint c;
  c.kind = "spun_up";
  c.code_version = kVersion;
  c.config_file = cfg.source_file;
  c.config_text = cfg.source_text;
  c.step = drop.sim().steps_done();
  c.time_s = drop.time_s();
  c.run_state = w.take();
  io::write_checkpoint(file, c);
  out.state = c.run_state;
  out.time_s = c.time_s;
  out.steady = drop.steady_reached();
  out.wall_s = wall_clock_s() - t0;
  if (!quiet)
    std::printf("  spun up in %.4g s simulated (%s), %.1f s wall: %s\n", out.time_s,
                out.steady ? "steady" : "at spin_max_s, not steady", out.wall_s, file.string().c_str());
  return out;
}

}  // namespace

nlohmann::json ensemble_statistics(const std::vector<double>& v) {
  const int n = static_cast<int>(v.size());
  if (n == 0) return {{"n", 0}};
  double mean = 0;
  for (double x : v) mean += x;
  mean /= n;
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  nlohmann::json j{{"n", n}, {"mean", mean}};
  if (n >= 2) {
    const double sd = std::sqrt(ss / (n - 1));
    const double half = t975(n - 1) * sd / std::sqrt(static_cast<double>(n));
    j["sd"] = sd;
    j["ci95"] = {mean - half, mean + half};
  }
  return j;
}

DropEnsemble::DropEnsemble(RunRequest request)
    : request_(std::move(request)), cfg_(io::load_wheel_config(request_.config_file, request_.overrides)) {
  out_ = output_dir(request_.config_file, request_.out_dir);
}

EnsembleResult DropEnsemble::execute() {
  EnsembleResult res;
  const double t0 = wall_clock_s();
  std::filesystem::create_directories(out_);
  // The spin-up and the trunk at the drops' thread count (--threads, or a
  // sweep's threads_per_point), not at OpenMP's default of every core.
  set_threads(request_.threads);
  bool interrupted = false;
  SpunUp spun = spun_up_state(cfg_, out_ / kSpunUpFileName, request_.quiet, interrupted);
  if (interrupted) {
    res.exit_code = kExitInterrupted;
    res.summary = {{"status", "interrupted"}, {"stage", "spin-up"}};
    return res;
  }
  const int n = cfg_.drop.ensemble_drops;
  const double window_s = wheel::steady_window_s(cfg_.drop);
  nlohmann::json drops = nlohmann::json::array();
  const char* names[] = {"zeta", "fd_hz", "fn_hz", "k_N_per_m", "c_Ns_per_m"};
  std::map<std::string, std::vector<double>> values;
  std::string status = "completed";
  // The trunk: the spun-up state held on to the last release computed
  // (RollingDrop::hold_to), so that each drop goes on from the one before's
  // release and the holds between phases are simulated once: (n - 1) / n of
  // a window in all, not (n - 1) / 2 windows. Empty: not yet past the
  // spun-up state.
  std::string trunk;
  double trunk_delay_s = 0.0;
  double trunk_wall_s = 0.0;
  for (int k = 0; k < n; ++k) {
    const std::string name = drop_folder(k + 1);
    const std::filesystem::path dir = out_ / name;
    EnsembleStart start;
    start.source = (out_ / kSpunUpFileName).string();
    start.release_delay_s = window_s * k / n;
    start.release_phase_deg = cfg_.drop.rpm != 0.0 ? 360.0 * k / n * (cfg_.drop.rpm > 0 ? 1.0 : -1.0) : 0.0;
    nlohmann::json summary;
    bool reused = false;
    if (std::ifstream in(dir / "summary.json"); in) {
      try {
        in >> summary;
        reused = summary.value("status", "") == "completed" && summary.value("code_version", "") == kVersion;
      } catch (const nlohmann::json::exception&) {
      }
    }
    if (!reused) {
      RunRequest r = request_;
      r.out_dir = dir.string();
      if (std::filesystem::exists(dir / io::kCheckpointFileName)) {  // killed before: go on from its checkpoint
        r.resume_dir = r.out_dir;
        r.config_file.clear();
        r.overrides.clear();
        r.out_dir.clear();
      } else if (start.release_delay_s > 0.0) {
        // The delays grow with k, so the trunk is always behind this release.
        const double held_from = wall_clock_s();
        install_stop_handlers();
        if (!request_.quiet)
          std::printf("  %s: holding on to %.4g s after the spun-up state (from %.4g s)\n", name.c_str(),
                      start.release_delay_s, trunk_delay_s);
        wheel::RollingDrop held(cfg_);
        state::Reader from(trunk.empty() ? spun.state : trunk, start.source);
        held.load_state(from);
        if (!held.hold_to(spun.time_s + start.release_delay_s, [] { return g_stop_requested.load(); })) {
          status = "interrupted";
          res.exit_code = kExitInterrupted;
          break;
        }
        state::Writer w;
        held.save_state(w);
        trunk = w.take();
        trunk_delay_s = start.release_delay_s;
        trunk_wall_s += wall_clock_s() - held_from;
        spun.state.clear();  // the trunk goes on from here on
        spun.state.shrink_to_fit();
        start.spun_up_state = trunk;
        start.held_to_release = true;
      } else {
        start.spun_up_state = spun.state;
      }
      if (!request_.quiet)
        std::printf("  %s: released %.4g s after the spun-up state (%.4g deg)\n", name.c_str(), start.release_delay_s,
                    start.release_phase_deg);
      DropRun run(r, start);
      const DropRunResult dr = run.execute();
      std::ifstream in(dir / "summary.json");
      in >> summary;
      if (dr.exit_code == kExitInterrupted) {
        status = "interrupted";
        res.exit_code = kExitInterrupted;
        break;
      }
      if (dr.exit_code != kExitOk) {
        status = "drop failed";
        res.exit_code = kExitRunStopped;
      }
    }
    nlohmann::json d{{"folder", name},
                     {"release_delay_s", start.release_delay_s},
                     {"release_phase_deg", start.release_phase_deg},
                     {"status", summary.value("status", "?")},
                     {"release_time_s", summary.value("release_time_s", -1.0)},
                     {"impact_time_s", summary.value("impact_time_s", -1.0)},
                     {"wall_seconds", summary.value("wall_seconds", 0.0)},
                     {"reused", reused},
                     {"identified", summary.contains("identified") ? summary["identified"] : nlohmann::json()}};
    if (d["identified"].is_object())
      for (const char* p : names) values[p].push_back(d["identified"][p].get<double>());
    drops.push_back(d);
  }
  nlohmann::json stats = nlohmann::json::object();
  for (const char* p : names) stats[p] = ensemble_statistics(values[p]);
  res.summary = {{"status", status},
                 {"code_version", kVersion},
                 {"config_file", cfg_.source_file},
                 {"fill_pct", cfg_.fill.fill_pct},
                 {"rpm", cfg_.drop.rpm},
                 {"ensemble_drops", n},
                 {"spun_up", {{"file", kSpunUpFileName},
                              {"time_s", spun.time_s},
                              {"steady", spun.steady},
                              {"reused", spun.reused},
                              {"wall_seconds", spun.wall_s}}},
                 {"trunk", {{"held_s", trunk_delay_s}, {"wall_seconds", trunk_wall_s}}},
                 {"drops", drops},
                 {"identified", stats},
                 {"wall_seconds", wall_clock_s() - t0}};
  write_text_atomic(out_ / "ensemble.json", json_text(res.summary) + "\n");
  return res;
}

}  // namespace pfw::run
