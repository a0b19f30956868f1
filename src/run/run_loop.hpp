#pragma once
// The one run loop, for every kind of run (a scene, a drop test): it steps
// the run until the run says it is finished, a stop signal arrives, the run
// ends itself (a sphere escaped) or a step fails; it writes the series and
// the snapshots at the output config's rates, and always one of each at the
// start and the end; it draws the progress line. What a kind of run writes
// in its series and snapshots, and what it steps, is the SteppedRun's.
#include <cstdint>
#include <string>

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
  virtual std::int64_t steps_done() const = 0;
  virtual double time_s() const = 0;
  virtual double end_time_s() const = 0;  // at most; for progress and ETA
  virtual void write_series(io::RunWriter& w) = 0;    // a row of every series
  virtual void write_snapshot(io::RunWriter& w) = 0;  // a snapshot (and the rows buffered since the last)
};

struct LoopOutcome {
  // "completed", "interrupted", a run's own ended_status(), or
  // "failed: <why>" when a step threw std::runtime_error.
  std::string status = "completed";
  double wall_s = 0;
  bool completed() const { return status == "completed"; }
  bool interrupted() const { return status == "interrupted"; }
  bool failed() const { return status.rfind("failed", 0) == 0; }
};

LoopOutcome run_loop(SteppedRun& run, io::RunWriter& writer, const OutputConfig& output, bool quiet);

}  // namespace pfw::run
