#include "run/run_loop.hpp"

#include <stdexcept>

namespace pfw::run {

LoopOutcome run_loop(SteppedRun& run, io::RunWriter& writer, const OutputConfig& output, bool quiet) {
  install_stop_handlers();
  Progress progress(run.end_time_s(), quiet);
  LoopOutcome out;
  const double t0 = wall_clock_s();
  const std::int64_t series_every = output.series_every_steps;
  const std::int64_t snapshot_every = output.snapshot_every_steps;  // 0: first and last only
  run.write_series(writer);
  run.write_snapshot(writer);
  std::int64_t last_series = run.steps_done(), last_snapshot = run.steps_done();
  try {
    while (!run.finished()) {
      if (g_stop_requested.load()) {
        out.status = "interrupted";
        break;
      }
      run.step();
      const std::int64_t s = run.steps_done();
      if (s % series_every == 0) {
        run.write_series(writer);
        last_series = s;
      }
      // The last snapshot is written once, after the loop.
      if (snapshot_every > 0 && s % snapshot_every == 0 && !run.finished()) {
        run.write_snapshot(writer);
        last_snapshot = s;
      }
      if (std::string ended = run.ended_status(); !ended.empty()) {
        out.status = ended;
        break;
      }
      progress.update(run.time_s(), s);
    }
  } catch (const std::runtime_error& e) {  // a run that cannot go on (the wheel never landed)
    out.status = std::string("failed: ") + e.what();
  }
  progress.finish();
  if (run.steps_done() != last_series) run.write_series(writer);
  if (run.steps_done() != last_snapshot) run.write_snapshot(writer);
  out.wall_s = wall_clock_s() - t0;
  return out;
}

}  // namespace pfw::run
