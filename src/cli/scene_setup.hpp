#pragma once
// What `run` and `bench` share: load and validate the config, read the mesh
// and particle files it names, build the scene, set the thread count, and
// catch SIGINT/SIGTERM so a long run stops cleanly with its output intact.
#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "core/scene_config.hpp"
#include "io/run_writer.hpp"

namespace pfw::cli {

struct LoadedScene {
  SceneConfig config;
  BuiltScene scene;
};

// Everything that can fail on bad input happens here, before any output.
LoadedScene load_scene(const std::string& config_file, const std::vector<std::string>& overrides);

// What every run's output records about itself: code version, threads,
// step, particles, walls, command line.
io::RunInfo run_info(const Simulation& sim, double rayleigh_time_s, int threads, const std::string& command_line);

// --out, or out/<config name> when none is given.
std::filesystem::path output_dir(const std::string& config_file, const std::string& out_dir);

// threads <= 0: leave OpenMP's default (OMP_NUM_THREADS or all cores).
int set_threads(int threads);

// Set by SIGINT/SIGTERM once install_stop_handlers() has run.
extern std::atomic<bool> g_stop_requested;
void install_stop_handlers();

// Peak resident memory of this process, MB (VmHWM), or -1 where unknown.
double peak_rss_mb();

// A one-line progress display (simulated time, steps/s, ETA), redrawn in
// place; silent when stdout is not a terminal or when quiet.
class Progress {
public:
  Progress(double end_time_s, bool quiet);
  void update(double time_s, std::int64_t steps_done);
  void finish();
private:
  double end_time_s_;
  bool active_;
  double start_wall_s_;
  double last_draw_s_ = -1.0;
};

double wall_clock_s();

}  // namespace pfw::cli
