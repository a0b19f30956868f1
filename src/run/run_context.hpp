#pragma once
// What every run shares, whatever it runs: the thread count, the stop
// signals, the wall clock and memory, the progress line, the output folder
// and the facts a run's output records about itself.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/simulation.hpp"
#include "io/run_writer.hpp"

namespace pfw::run {

// Exit status of a run that stopped itself: spheres left the carcass, the
// drop failed (the wheel never reached the pad) or the instability guard
// fired; its summary.json says which.
inline constexpr int kExitRunStopped = 3;

// threads <= 0: leave OpenMP's default (OMP_NUM_THREADS or all cores).
int set_threads(int threads);

// Set by SIGINT/SIGTERM once install_stop_handlers() has run: the run loop
// stops at the next step with its output intact.
extern std::atomic<bool> g_stop_requested;
void install_stop_handlers();

// Peak resident memory of this process, MB (VmHWM), or -1 where unknown.
double peak_rss_mb();
double wall_clock_s();

// A one-line progress display (simulated time, steps/s, ETA), redrawn in
// place on a terminal; where stdout is not one (nohup, a batch job's log, a
// sweep task's log.txt) a line every kLogEveryS of wall time instead, so a
// long run's log shows how far it is (the environment's
// PFWHEEL_PROGRESS_EVERY_S, s, sets another interval); nothing when quiet.
// stderr is left to errors (a sweep reports a failed task by stderr's last line).
class Progress {
public:
  static constexpr double kLogEveryS = 60.0;
  // From the session's start (a resumed run's: its checkpoint), so that the
  // rates and the ETA are this session's.
  Progress(double start_time_s, std::int64_t start_steps, bool quiet);
  // end_time_s: the end as far as known now; end_is_bound: it is at most that.
  void update(double time_s, std::int64_t steps_done, double end_time_s, bool end_is_bound);
  void finish();
private:
  bool terminal_, log_;
  double log_every_s_;
  double start_wall_s_, start_time_s_;
  std::int64_t start_steps_;
  double last_draw_s_ = -1.0;
};

// What every run's output records about itself: code version, threads,
// step, particles, walls, command line.
io::RunInfo run_info(const Simulation& sim, double rayleigh_time_s, int threads, const std::string& command_line,
                     const OutputConfig& output);

// The simulation's mesh walls as they stand (a rim, an STL vessel, a
// carcass), for the snapshots: ParaView shows them beside the spheres.
std::vector<io::RunWriter::MeshFrame> mesh_wall_frames(const Simulation& sim);

// --out, or out/<config name> when none is given.
std::filesystem::path output_dir(const std::string& config_file, const std::string& out_dir);

// What the caller asks of a run (the command line's words).
struct RunRequest {
  std::string config_file;
  std::vector<std::string> overrides;  // key.path=value, as --set
  std::string out_dir;                 // empty: out/<config name>
  int threads = 0;                     // <= 0: OpenMP's default
  bool quiet = false;                  // no progress line
  std::string command_line;            // stored in run.h5
  // Non-empty: resume the run in this folder from its checkpoint (the
  // config, its overrides and the kind of run come from the checkpoint;
  // config_file and overrides must be empty).
  std::string resume_dir;
};

}  // namespace pfw::run
