#pragma once
// The one run loop, for every kind of run (a scene, a drop test): it steps
// the run until the run says it is finished, a stop signal arrives, the run
// ends itself (a sphere escaped) or a step fails; it writes the series and
// the snapshots at the output config's rates, and always one of each at the
// start and the end; it draws the progress line. What a kind of run writes
// in its series and snapshots, and what it steps, is the SteppedRun's.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "common/state_archive.hpp"

#include "core/scene_config.hpp"
#include "io/run_writer.hpp"
#include "run/run_context.hpp"

namespace pfw::run {

class SteppedRun {
public:
  virtual ~SteppedRun() = default;
  virtual void step() = 0;
  virtual bool finished() const = 0;
  // Non-empty: the run ends itself now with this status (e.g. "escaped").
  virtual std::string ended_status() const { return {}; }
  // The instability guard: non-empty when the state has broken down (what,
  // where and the likely cause); checked after every step.
  virtual std::string instability() const { return {}; }
  // The energy guard: non-empty when the run has made energy (its balance's
  // residual above kEnergyGrowthBound of the energy it has handled,
  // energy_growth_message); checked at every series row, where the energy
  // is computed anyway.
  virtual std::string energy_growth() const { return {}; }
  // True while the run wants snapshots 8 times as often (a drop test's
  // impact, so that the carcass is seen deform); a function of the state, so
  // a resumed run writes the same snapshots.
  virtual bool dense_snapshots() const { return false; }
  virtual std::int64_t steps_done() const = 0;
  virtual double time_s() const = 0;
  virtual double end_time_s() const = 0;  // at most, as far as known now; for progress and ETA
  virtual bool end_time_is_bound() const { return false; }  // end_time_s() a bound, not the end
  virtual void write_series(io::RunWriter& w) = 0;    // a row of every series
  virtual void write_snapshot(io::RunWriter& w) = 0;  // a snapshot (and the rows buffered since the last)
  // Everything the run would need to go on bit for bit (its model and its
  // own counters), for checkpoints (common/state_archive.hpp). A resumed
  // run is built from its checkpoint by its owner (DropRun, SceneRun)
  // before the loop starts.
  virtual void save_state(state::Writer& w) const = 0;
};

// The energy guard's bound: a run that has created more than this fraction
// of the energy it has handled (what it started with, took in and gave out,
// each taken positive: handled_j) is unstable. Sound runs create a little,
// first order in the step (velocity Verlet's dissipation sees half-step
// velocities): configs/drum_small.yaml over 0.5 s creates 0.86 % at its
// 0.15 T_R, 1.9 % at 0.3 T_R, 4.4 % at 0.5 T_R, and then 22.6 % at 0.8 T_R,
// where the step no longer resolves the contacts (measured 2026-12-20); the
// drop tests' balance stays under 1 %. 10 % is ten times the configs' error
// and stops the run whose integration breaks down before any other guard.
constexpr double kEnergyGrowthBound = 0.10;
// Non-empty when created_j > kEnergyGrowthBound * handled_j: the figures and
// the likely cause.
std::string energy_growth_message(double created_j, double handled_j);

// Checkpoints of a run (io/checkpoint.hpp): where, how often, and the facts
// that let `pfwheel run --resume` rebuild the run.
struct CheckpointPlan {
  std::filesystem::path file;  // empty: no checkpoints
  double every_s = 0;          // simulated time between checkpoints, s; 0: at stop signals only
  std::string kind, config_file, config_text;
};

struct LoopOutcome {
  // "completed", "interrupted", a run's own ended_status(), "unstable: <what,
  // where, why, the checkpoint to go back to>" when the guard fired, or
  // "failed: <why>" when a step threw std::runtime_error.
  std::string status = "completed";
  double wall_s = 0;
  std::int64_t checkpoints = 0;  // written by this loop
  // An output could not be written (status "failed: output: <output_error>"):
  // the run stopped and its owner must not write more (it throws OutputError).
  bool output_failed = false;
  std::string output_error;  // what, where, and the checkpoint to resume from
  bool completed() const { return status == "completed"; }
  bool interrupted() const { return status == "interrupted"; }
  bool failed() const { return status.rfind("failed", 0) == 0; }
  bool unstable() const { return status.rfind("unstable", 0) == 0; }
};

// resumed_loop_state: a checkpoint's loop_state, for a run whose state (and
// writer) were restored from it: the loop goes on where that one stood (no
// rows or snapshot at the start; the wall time before it counts in wall_s).
LoopOutcome run_loop(SteppedRun& run, io::RunWriter& writer, const OutputConfig& output, bool quiet,
                     const CheckpointPlan& checkpoints = {},
                     const std::optional<std::string>& resumed_loop_state = std::nullopt);

}  // namespace pfw::run
