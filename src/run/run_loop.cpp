#include "run/run_loop.hpp"

#include <algorithm>

#include <cmath>
#include <stdexcept>

#include "common/output_error.hpp"
#include "io/checkpoint.hpp"
#include "pfw/version.hpp"

namespace pfw::run {

namespace {

// Where the loop stands: what it wrote last, when the next checkpoint is due.
struct LoopState {
  std::int64_t last_series = 0, last_snapshot = 0;
  double next_checkpoint_s = 0;
  double last_checkpoint_s = -1;  // simulated time of the last checkpoint (< 0: none yet)
  double wall_s_before = 0;  // wall time of the sessions before (up to their last checkpoint)
  template <class Archive, class Self>
  static void fields(Archive& ar, Self& s) {
    ar.field("last_series", s.last_series);
    ar.field("last_snapshot", s.last_snapshot);
    ar.field("next_checkpoint_s", s.next_checkpoint_s);
    ar.field("last_checkpoint_s", s.last_checkpoint_s);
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
  writer.discard_resume_source();  // the checkpoint now points into the file being written
}

// The guard's message: where it fired and the checkpoint to go back to.
std::string unstable_status(const SteppedRun& run, const std::string& what, const CheckpointPlan& plan,
                            const LoopState& loop) {
  std::string s = "unstable: step " + std::to_string(run.steps_done()) + " (t = " + std::to_string(run.time_s()) +
                  " s): " + what;
  if (loop.last_checkpoint_s >= 0.0)
    s += "; the last checkpoint is " + plan.file.string() + ", at t = " + std::to_string(loop.last_checkpoint_s) +
         " s (a run resumed from it repeats this one exactly: fix the cause in the config and run again, or "
         "resume to look at the state before it)";
  else
    s += "; no checkpoint was written before it";
  return s;
}

}  // namespace

std::string energy_growth_message(double created_j, double handled_j) {
  if (!(created_j > kEnergyGrowthBound * handled_j) && std::isfinite(created_j)) return {};
  return "the run has created " + std::to_string(created_j) + " J, " +
         std::to_string(100.0 * created_j / handled_j) + " % of the " + std::to_string(handled_j) +
         " J it has handled (the bound is " + std::to_string(100.0 * kEnergyGrowthBound) +
         " %): the integration is unstable, so the step is too long for a contact's stiffness (against the "
         "Rayleigh limit) or a wall moves too fast for it";
}

LoopOutcome run_loop(SteppedRun& run, io::RunWriter& writer, const OutputConfig& output, bool quiet,
                     const CheckpointPlan& plan, const std::optional<std::string>& resumed_loop_state) {
  install_stop_handlers();
  Progress progress(run.time_s(), run.steps_done(), quiet);
  LoopOutcome out;
  const double t0 = wall_clock_s();
  // Each cadence counted in steps or, where its _s key is given, in simulated
  // time: then a row is due when the step crosses a multiple of the period
  // (stateless, so a resumed run writes the rows the uninterrupted one does).
  const std::int64_t series_every = output.series_every_steps;
  const std::int64_t snapshot_every = output.snapshot_every_steps;  // 0: first and last only
  const double series_every_s = output.series_every_s, snapshot_every_s = output.snapshot_every_s;
  const auto crossed = [](double before_s, double after_s, double period_s) {
    return std::floor(after_s / period_s + 1e-9) > std::floor(before_s / period_s + 1e-9);
  };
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
    at.last_checkpoint_s = run.time_s();
    at.wall_s_before += wall_clock_s() - t0;
    checkpoint(run, writer, plan, at);
    loop.last_checkpoint_s = at.last_checkpoint_s;  // once it is on disk
    ++out.checkpoints;
  };
  try {
    while (!run.finished()) {
      if (g_stop_requested.load()) {
        out.status = "interrupted";
        if (checkpoints) save();  // before the closing rows: the resumed run writes its own
        break;
      }
      const double before_s = run.time_s();
      run.step();
      const std::int64_t s = run.steps_done();
      // Every step (an O(N) scan, about 1 % of a step): the step it names is
      // the first, and a broken state is never written as a result.
      if (std::string what = run.instability(); !what.empty()) {
        out.status = unstable_status(run, what, plan, loop);
        break;
      }
      if (series_every_s > 0.0 ? crossed(before_s, run.time_s(), series_every_s) : s % series_every == 0) {
        run.write_series(writer);
        loop.last_series = s;
        if (std::string what = run.energy_growth(); !what.empty()) {
          out.status = unstable_status(run, what, plan, loop);
          break;
        }
      }
      // The last snapshot is written once, after the loop.
      const bool dense = run.dense_snapshots();
      const bool snapshot_due =
          snapshot_every_s > 0.0
              ? crossed(before_s, run.time_s(), dense ? snapshot_every_s / 8.0 : snapshot_every_s)
              : snapshot_every > 0 && s % (dense ? std::max<std::int64_t>(1, snapshot_every / 8) : snapshot_every) == 0;
      if (snapshot_due && !run.finished()) {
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
      progress.update(run.time_s(), s, run.end_time_s(), run.end_time_is_bound());
    }
  } catch (const OutputError& e) {  // a full disk: stop, keep the last checkpoint
    out.output_failed = true;
    out.output_error = std::string(e.what()) + " at step " + std::to_string(run.steps_done()) +
                 (loop.last_checkpoint_s >= 0.0
                      ? "; the last checkpoint, at t = " + std::to_string(loop.last_checkpoint_s) + " s, is " +
                            plan.file.string() + ": make room and resume with pfwheel run --resume " +
                            plan.file.parent_path().string()
                      : "; no checkpoint was written before it");
    out.status = "failed: output: " + out.output_error;
  } catch (const std::runtime_error& e) {  // a run that cannot go on (the wheel never landed)
    out.status = std::string("failed: ") + e.what();
  }
  progress.finish();
  if (out.output_failed) {  // nothing more can be written
    out.wall_s = wall_clock_s() - t0 + loop.wall_s_before;
    return out;
  }
  if (run.steps_done() != loop.last_series) run.write_series(writer);
  if (run.steps_done() != loop.last_snapshot) run.write_snapshot(writer);
  out.wall_s = wall_clock_s() - t0 + loop.wall_s_before;
  // A finished run needs no checkpoint; a stopped or failed one keeps its last.
  if (out.completed()) {
    if (checkpoints) std::filesystem::remove(plan.file);
    writer.discard_resume_source();
  }
  return out;
}

}  // namespace pfw::run
