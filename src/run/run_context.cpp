#include "run/run_context.hpp"

#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <csignal>
#include <cstdio>
#include <fstream>

#include "pfw/version.hpp"

namespace pfw::run {

std::atomic<bool> g_stop_requested{false};

namespace {
extern "C" void on_stop_signal(int) { g_stop_requested.store(true); }
}  // namespace

void install_stop_handlers() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

int set_threads(int threads) {
  if (threads > 0) omp_set_num_threads(threads);
  return omp_get_max_threads();
}

double peak_rss_mb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return -1.0;
}

double wall_clock_s() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

Progress::Progress(double start_time_s, std::int64_t start_steps, bool quiet)
    : terminal_(!quiet && isatty(STDOUT_FILENO)),
      log_(!quiet && !terminal_),
      log_every_s_(kLogEveryS),
      start_wall_s_(wall_clock_s()),
      start_time_s_(start_time_s),
      start_steps_(start_steps),
      last_draw_s_(start_wall_s_) {
  if (const char* e = std::getenv("PFWHEEL_PROGRESS_EVERY_S")) {
    char* end = nullptr;
    const double v = std::strtod(e, &end);
    if (end != e && *end == '\0' && v > 0.0 && std::isfinite(v)) log_every_s_ = v;  // else the default
  }
}

void Progress::update(double time_s, std::int64_t steps_done, double end_time_s, bool end_is_bound) {
  if (!terminal_ && !log_) return;
  const double now = wall_clock_s();
  if (now - last_draw_s_ < (terminal_ ? 0.5 : log_every_s_)) return;  // a terminal: twice a second at most
  last_draw_s_ = now;
  const double elapsed = now - start_wall_s_, simulated = time_s - start_time_s_;
  const double rate = elapsed > 0 ? static_cast<double>(steps_done - start_steps_) / elapsed : 0.0;
  const double eta = simulated > 0 ? elapsed * (end_time_s - time_s) / simulated : 0.0;
  // A drop before its impact ends at most at end_time_s (a steady hold or an
  // early impact ends it sooner), so its ETA is at most this.
  const char* at_most = end_is_bound ? "at most " : "";
  if (terminal_)
    std::printf("\r  t = %.4f / %s%.4f s simulated | %.0f steps/s | ETA %s%.0f s   ", time_s, at_most, end_time_s,
                rate, at_most, eta);
  else
    std::printf("  t = %.4f / %s%.4f s simulated, %lld steps, %.0f s wall, %.0f steps/s, ETA %s%.0f s\n", time_s,
                at_most, end_time_s, static_cast<long long>(steps_done), elapsed, rate, at_most, eta);
  std::fflush(stdout);
}

void Progress::finish() {
  if (terminal_) { std::printf("\n"); std::fflush(stdout); }
}

io::RunInfo run_info(const Simulation& sim, double rayleigh_time_s, int threads, const std::string& command_line,
                     const OutputConfig& output) {
  io::RunInfo info;
  info.code_version = kVersion;
  info.threads = threads;
  info.time_step_s = sim.step_s();
  info.rayleigh_time_s = rayleigh_time_s;
  info.particles = static_cast<std::int64_t>(sim.particles().size());
  for (const Wall& w : sim.walls()) info.wall_names.push_back(w.name);
  info.command_line = command_line;
  info.compress_snapshots = output.compress_snapshots;
  return info;
}

std::vector<io::RunWriter::MeshFrame> mesh_wall_frames(const Simulation& sim) {
  std::vector<io::RunWriter::MeshFrame> out;
  for (const Wall& w : sim.walls()) {
    if (w.kind != WallKind::mesh) continue;
    io::RunWriter::MeshFrame f;
    f.name = w.name;
    for (const k::Vec3& v : w.vertices_m) f.vertices_m.insert(f.vertices_m.end(), {v.x, v.y, v.z});
    for (const auto& t : w.triangles) f.cells.insert(f.cells.end(), {t[0], t[1], t[2]});
    f.nodes_per_cell = 3;
    out.push_back(std::move(f));
  }
  return out;
}

std::filesystem::path output_dir(const std::string& config_file, const std::string& out_dir) {
  return out_dir.empty() ? std::filesystem::path("out") / std::filesystem::path(config_file).stem()
                         : std::filesystem::path(out_dir);
}

}  // namespace pfw::run
