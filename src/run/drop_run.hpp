#pragma once
// A rolling drop test run (`pfwheel run` on a config with `wheel_test:`): the
// test in silico through the run loop, then its virtual record and the
// identification stage on it, as the measured records go through it. With
// wheel_test.mode spin, a spin run: the same wheel held and spun, its charge
// measured over whole revolutions after the hold (summary.json `charge`).
// Writes OUT/run.h5 (+ run.xdmf), OUT/record.csv (the accelerometer in the
// record interchange format) and OUT/summary.json with the identified model.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "core/charge_measures.hpp"
#include "ident/identify.hpp"
#include "io/checkpoint.hpp"
#include "ident/record.hpp"
#include "run/run_context.hpp"
#include "run/scene_run.hpp"
#include "wheel/rolling_drop.hpp"

namespace pfw::run {


struct DropRunResult : RunResult {
  std::optional<ident::IdentResult> identified;  // none when the record has no full window
  std::string identified_note;                   // why not, then
  std::int64_t escaped = 0;
};

// The record a drop test leaves: the accelerometer (with the thesis's gain)
// from record_lead_s before the release, with the wheel angle and the run's
// facts as metadata. status: the run's ("completed", "escaped", ...).
ident::Record virtual_record(const wheel::RollingDrop& drop, const wheel::WheelRunConfig& cfg,
                             const std::string& status);

// Where a drop of an ensemble starts: the spun-up state (a RollingDrop's
// saved state, held at the end of its hold) and when after it to release.
struct EnsembleStart {
  std::string spun_up_state;    // RollingDrop::save_state bytes
  std::string source;           // the file it came from, for messages and the summary
  double release_delay_s = 0;   // after the spun-up state
  double release_phase_deg = 0; // the wheel's turn in that time
  // The state is the spun-up one already held to this drop's release (the
  // ensemble's trunk, RollingDrop::hold_to): released at once.
  bool held_to_release = false;
};

class DropRun {
public:
  // Loads the config and builds the wheel; throws InputError on bad input,
  // including what only shows once the pieces meet (the fill fits, the step
  // is stable): nothing is written before. With request.resume_dir: the
  // config and the state come from that folder's checkpoint.
  // With start (and no resume_dir): the drop of an ensemble, from its
  // spun-up state (drop_ensemble.hpp).
  explicit DropRun(RunRequest request, const std::optional<EnsembleStart>& start = std::nullopt);
  ~DropRun();
  const wheel::WheelRunConfig& config() const { return cfg_; }
  const wheel::RollingDrop& drop() const { return *drop_; }
  int threads() const { return threads_; }
  const std::filesystem::path& out_dir() const { return out_; }
  DropRunResult execute();

private:
  RunRequest request_;
  wheel::WheelRunConfig cfg_;
  int threads_ = 0;
  std::unique_ptr<wheel::RollingDrop> drop_;
  std::filesystem::path out_;
  std::optional<io::Checkpoint> resumed_;  // the checkpoint a resumed run goes on from
  std::optional<EnsembleStart> member_;    // an ensemble's drop
  std::size_t resumed_sensor_rows_ = 0;
  wheel::SystemEnergy resumed_start_energy_;
  ChargeMeasures charge_;  // spin runs (wheel_test.mode spin)
};

}  // namespace pfw::run
