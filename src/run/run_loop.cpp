#include "run/run_loop.hpp"

#include <cmath>
#include <stdexcept>

#include "io/checkpoint.hpp"
#include "pfw/version.hpp"

namespace pfw::run {

namespace {

// Where the loop stands: what it wrote last, when the next checkpoint is due.
struct LoopState {
  std::int64_t last_series = 0, last_snapshot = 0;
  double next_checkpoint_s = 0;
  double wall_s_before = 0;  // wall time of the sessions before (up to their last checkpoint)
  template <class Archive, class Self>
  static void fields(Archive& ar, Self& s) {
    ar.field("last_series", s.last_series);
    ar.field("last_snapshot", s.last_snapshot);
    ar.field("next_checkpoint_s", s.next_checkpoint_s);
    ar.field("wall_s_before", s.wall_s_before);
  }
};

// The file on disk first (flushed), then the checkpoint that points into it.
void checkpoint(const SteppedRun& run, io::RunWriter& writer, const CheckpointPlan& plan, const LoopState& loop) {
  writer.flush();
  io::Checkpoint c;
  c.kind = plan.kind;
  c.code_version = kVersion;
  c.config_file = plan.config_file;
  c.config_text = plan.config_text;
  c.step = run.steps_done();
  c.time_s = run.time_s();
  state::Writer w, l, r;
  writer.save_state(w);
  LoopState::fields(l, loop);
  run.save_state(r);
  c.writer_state = w.take();
  c.loop_state = l.take();
  c.run_state = r.take();
  io::write_checkpoint(plan.file, c);
}

}  // namespace

LoopOutcome run_loop(SteppedRun& run, io::RunWriter& writer, const OutputConfig& output, bool quiet,
                     const CheckpointPlan& plan, const std::optional<std::string>& resumed_loop_state) {
  install_stop_handlers();
  Progress progress(run.end_time_s(), quiet);
  LoopOutcome out;
  const double t0 = wall_clock_s();
  const std::int64_t series_every = output.series_every_steps;
  const std::int64_t snapshot_every = output.snapshot_every_steps;  // 0: first and last only
  const bool checkpoints = !plan.file.empty();
  const double every_s = plan.every_s;
  LoopState loop;
  if (resumed_loop_state) {
    state::Reader r(*resumed_loop_state, plan.file.string());
    LoopState::fields(r, loop);
  } else {
    run.write_series(writer);
    run.write_snapshot(writer);
    loop.last_series = loop.last_snapshot = run.steps_done();
    loop.next_checkpoint_s = every_s;
  }
  const auto save = [&] {
    LoopState at = loop;
    at.wall_s_before += wall_clock_s() - t0;
    checkpoint(run, writer, plan, at);
    ++out.checkpoints;
  };
  try {
    while (!run.finished()) {
      if (g_stop_requested.load()) {
        out.status = "interrupted";
        if (checkpoints) save();  // before the closing rows: the resumed run writes its own
        break;
      }
      run.step();
      const std::int64_t s = run.steps_done();
      if (s % series_every == 0) {
        run.write_series(writer);
        loop.last_series = s;
      }
      // The last snapshot is written once, after the loop.
      if (snapshot_every > 0 && s % snapshot_every == 0 && !run.finished()) {
        run.write_snapshot(writer);
        loop.last_snapshot = s;
      }
      if (std::string ended = run.ended_status(); !ended.empty()) {
        out.status = ended;
        break;
      }
      if (checkpoints && every_s > 0.0 && run.time_s() >= loop.next_checkpoint_s - 1e-12 && !run.finished()) {
        loop.next_checkpoint_s = (std::floor(run.time_s() / every_s + 1e-9) + 1.0) * every_s;
        save();
      }
      progress.update(run.time_s(), s);
    }
  } catch (const std::runtime_error& e) {  // a run that cannot go on (the wheel never landed)
    out.status = std::string("failed: ") + e.what();
  }
  progress.finish();
  if (run.steps_done() != loop.last_series) run.write_series(writer);
  if (run.steps_done() != loop.last_snapshot) run.write_snapshot(writer);
  out.wall_s = wall_clock_s() - t0 + loop.wall_s_before;
  // A finished run needs no checkpoint; a stopped or failed one keeps its last.
  if (checkpoints && out.completed()) std::filesystem::remove(plan.file);
  return out;
}

}  // namespace pfw::run
