#pragma once
// Extend the model and measure the gain (issue 12, part 4; docs/extend.md):
// the base config and each candidate ingredient (io/candidates_file.hpp) run
// over every measured condition through the sweep machinery (one sweep in
// OUT, resumable: the same command again runs only what is not done), each
// model's drops compared with the measured table by compare::compare (the
// thesis's PIA, the same score), the gain of each candidate over the
// baseline with its sampling spread, and the candidate that best closes the
// gap named where its gain is significant.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "compare/compare.hpp"

namespace pfw::extend {

struct ExtendOptions {
  std::filesystem::path base_config;      // a drop test config (wheel_test.mode: drop)
  std::filesystem::path candidates_file;  // io::read_candidates_file
  std::filesystem::path measured_file;    // compare::read_measured_table
  std::filesystem::path out_dir;          // the sweep's folder; OUT/extend.json
  int jobs = 1;                           // runs at a time (local executor)
  int threads = 1;                        // OpenMP threads of every run (results depend on it: fixed)
  int drops = 0;                          // wheel_test.ensemble_drops of every run; 0: the base config's
  int seeds = 1;                          // runs per condition and model, time.seed = the base's + 0, 1, ... (the sweep's repeats)
  bool slurm = false;                     // an sbatch job array instead of local processes
  bool quiet = false;
  bool diagnose = false;                  // pool each condition's drops through the diagnosis (compare's observations)
  std::string command_line;               // stored with the sweep
  std::filesystem::path pfwheel;          // the executable the runs are started with
};

// A gain is significant when it exceeds this many of its standard deviations
// (about 97.7 % one-sided for a normal spread: a candidate that changes
// nothing is named in about 1 of 40 candidates).
inline constexpr double kSignificantSd = 2.0;

// One model: the baseline (the base config as it is) or a candidate.
struct ModelResult {
  std::string name;
  std::vector<std::string> set;             // its overrides (none for the baseline)
  std::vector<std::string> runs;            // its run folders (OUT/points/<task>), per measured condition its seeds
  std::vector<std::string> failed_runs;     // those that did not complete, with why
  compare::Comparison comparison;           // its drops against the measured table
  compare::ScoreSpread spread;              // the sampling sd of its scores
  // Candidates: the baseline's score minus this one's, both over the
  // conditions both scored (positive: closer to the measurements), its sd
  // from the two spreads (independent ensembles), and whether the gain
  // exceeds kSignificantSd of them.
  std::optional<double> gain, gain_sd;
  int conditions_compared = 0;
  bool significant = false;
  std::string note;  // why there is no gain or no spread, if so
};

struct ExtendReport {
  std::string base_config, candidates_file, measured_file, out_dir, sweep_file;
  std::vector<compare::MeasuredCondition> measured;
  ModelResult baseline;
  std::vector<ModelResult> candidates;
  // The significant candidate of the largest gain, and that gain; none when
  // no candidate's gain is significant.
  std::optional<std::string> named_cause;
  std::optional<double> gain;
  // The other significant candidates whose score the named one's does not
  // beat by kSignificantSd of their difference's sd: the data do not tell
  // them apart (say so, rather than pretend the first is the cause).
  std::vector<std::string> indistinguishable_from;
  int drops_per_run = 1, seeds = 1;
  int sweep_exit = 0;  // the sweep's exit status (0 all completed, 1 some failed)
};

// Checks every input first (the candidates against the base config through
// the config loader, each with each measured condition): an error is a
// pfw::InputError naming the file, the entry, the value and the rule, with
// nothing written. Then writes OUT/extend_sweep.yaml, runs it, compares, and
// writes OUT/extend.json. Stopped by a signal, it returns with sweep_exit
// 130 and compares nothing (the runs checkpointed: the same command goes on).
ExtendReport run_extend(const ExtendOptions& opt);

// extend.json / --json: baseline_score, candidates [{name, score, gain,
// significant, ...}], named_cause, gain, and the runs behind them.
nlohmann::json report_json(const ExtendReport& r);
// The same for a reader: a table per condition and the verdict.
std::string report_text(const ExtendReport& r);

}  // namespace pfw::extend
