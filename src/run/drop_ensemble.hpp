#pragma once
// An ensemble of drops of one condition (wheel_test.ensemble_drops > 1), as
// the thesis made 30 per condition: the hold is computed once, saved as
// OUT/spun_up.pfwstate, and each drop starts from it (not spun up again),
// released k / n of a revolution later (k = 0 .. n-1; of 0.5 s at 0 rpm), so
// the drops meet the pad at n wheel phases. The holds between releases are
// one trunk: drop k + 1 starts from the state held on from drop k's release
// (RollingDrop::hold_to), the same state bit for bit as holding k / n of a
// revolution from the spun-up state, simulated once. Drop k + 1 is an
// ordinary drop run in OUT/drop_NN/ (run.h5 from its start on: the spun-up
// state for drop_01, its release for the others; record.csv, summary.json);
// drop_01, released at once, is the plain run's drop bit for bit.
// OUT/ensemble.json: each drop's identified model and their mean, standard
// deviation and 95 % interval, and the trunk's hold.
//
// Resumable through the one checkpoint mechanism: run again, it reuses the
// spun-up state when its config text and build match, skips the finished
// drops and resumes a drop that has a checkpoint.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "run/drop_run.hpp"

namespace pfw::run {

inline constexpr const char* kSpunUpFileName = "spun_up.pfwstate";

struct EnsembleResult {
  nlohmann::json summary;  // as written to OUT/ensemble.json
  int exit_code = 0;
};

class DropEnsemble {
public:
  // Loads and checks the config (nothing written).
  explicit DropEnsemble(RunRequest request);
  const wheel::WheelRunConfig& config() const { return cfg_; }
  const std::filesystem::path& out_dir() const { return out_; }
  EnsembleResult execute();

private:
  RunRequest request_;
  wheel::WheelRunConfig cfg_;
  std::filesystem::path out_;
};

// Mean, sample standard deviation and the 95 % confidence interval of the
// mean (Student's t) of values; {n: 0} when there are none.
nlohmann::json ensemble_statistics(const std::vector<double>& values);

}  // namespace pfw::run
