#pragma once
// The simulated wheel against the measured one (issue 12, part 2): every
// simulated drop record identified by the same stage, method and window as
// the thesis's records (the PIA over 2 s after impact), grouped by condition
// (fill, rpm), beside the measured table (configs/measured/rdt_parameters.csv),
// with the error of each column, a score per condition and overall, the
// transition of zeta against rpm per fill, and what the simulated records
// show of what the thesis observed (docs/compare.md).
#include <filesystem>
#include <map>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "diagnose/diagnose.hpp"
#include "ident/identify.hpp"
#include "ident/record.hpp"

namespace pfw::compare {

// One row of the measured table: a condition's identified model, each the
// mean over the thesis's ~30 drops.
struct MeasuredCondition {
  double fill_pct = 0, rpm = 0, mass_kg = 0;
  double zeta = 0, fd_hz = 0, k_N_per_m = 0, c_Ns_per_m = 0;
  // Weights the table gives this row (columns weight_zeta, weight_fd_hz,
  // weight_k, weight_c), by compare's column names; where a row gives none,
  // column_weights' rules for the thesis's table apply.
  std::map<std::string, double> given_weights;
  std::string source;
  std::size_t line = 0;  // in the table file
};

// Reads a table in the format of configs/measured/rdt_parameters.csv (a
// header naming at least fill_pct, rpm, zeta, fd_hz and k_kN_per_m; c_kNs_per_m
// and mass_kg optional; weight_zeta, weight_fd_hz, weight_k, weight_c
// optional, each >= 0, for a table whose trust in its columns differs from
// the thesis's). Rows without a fill_pct (other wheels) are skipped.
// Throws pfw::InputError naming the file, the line, the value and the rule.
std::vector<MeasuredCondition> read_measured_table(const std::filesystem::path& file);

// The drop records under the given paths: a path is a record CSV, or a
// folder searched (to 3 levels: a run, an ensemble's drop_NN/, a sweep's
// points/NAME/drop_NN/) for record.csv files. Sorted; a path that holds
// none is an InputError.
std::vector<std::filesystem::path> find_drop_records(const std::vector<std::filesystem::path>& paths);

// The columns compared, their names in the output.
inline const char* const kColumns[] = {"zeta", "fd_hz", "k_N_per_m", "c_Ns_per_m"};

struct Stat {
  int n = 0;
  double mean = 0, sd = 0;
  double lo95 = 0, hi95 = 0;  // Student's t interval of the mean (n >= 2; the mean itself for n = 1)
};

// How much each column of one measured condition counts in its score, and
// why (configs/measured/README.md: the printed columns do not agree with
// each other everywhere).
struct ColumnWeight {
  double weight = 0;
  std::string why;
};
std::map<std::string, ColumnWeight> column_weights(const MeasuredCondition& m);

// A condition's score from simulated column means: sqrt(sum w_j ln(sim_j /
// meas_j)^2 / sum w_j) over the columns with a weight, a measured and a
// simulated value > 0; nullopt where no column counts.
std::optional<double> condition_score(const std::map<std::string, double>& simulated_mean, const MeasuredCondition& m,
                                      const std::map<std::string, ColumnWeight>& weights);

// What the simulated records of a condition show beside what the thesis
// observed (brief: "What the thesis observed").
struct Observations {
  double fd_in_3_to_4_5_hz = 0;  // fraction of drops whose PIA fd is in [3, 4.5] Hz (thesis: every speed)
  double pia_certified = 0;      // fraction of drops whose PIA lies in its certified set
  double pia_at_filter_floor = 0;
  // (max + min) / (max - min) of the raw acceleration over the window: 0 for
  // a response symmetric about zero (the thesis: not symmetric at 131 rpm).
  double asymmetry_mean = 0;
  // The diagnosis of the condition's records pooled (pfwheel diagnose).
  std::string named_cause;
  std::vector<std::string> significant_causes;
  bool rotation_locked = false;  // significant (the thesis: ~4 Hz near twice the rotation at 131 rpm)
  double rotation_frequency_hz = 0;
  std::string diagnosis_note;  // why the diagnosis did not run, if it did not
};

struct Condition {
  MeasuredCondition measured;
  std::vector<std::string> records;  // the simulated drops
  // Each drop's run (the folder that holds its drop_NN/, or its own): drops
  // of one run share a fill and a spun-up state, so the spread is
  // resampled over runs where there are several (score_spread).
  std::vector<std::string> record_runs;
  // Each drop's identified value per column (the chosen method's), in the
  // order of `records`: what the score's spread is resampled from.
  std::map<std::string, std::vector<double>> drop_values;
  std::map<std::string, Stat> simulated;
  std::map<std::string, double> relative_error;  // (simulated mean - measured) / measured
  std::map<std::string, ColumnWeight> weights;
  // sqrt(sum w_j ln(sim_j / meas_j)^2 / sum w_j): 0 when the simulation matches
  // the trusted columns, ln 2 = 0.69 for a factor of 2 off in each.
  std::optional<double> score;
  Observations observed;
  // What the simulation lacks or adds against what the thesis observed, in
  // words (the rules: differences() in compare.cpp, docs/compare.md).
  std::vector<std::string> differences;
  std::string note;  // e.g. fewer drops than an ensemble
};

// The fewest drops a condition should have (issue 12: an ensemble of at
// least 5 drops from one spun-up state).
inline constexpr int kMinEnsemble = 5;

// The rpm where zeta crosses `level` between two conditions of one fill
// (linear in rpm, the first crossing from below): measured and simulated.
struct Transition {
  double fill_pct = 0, level = 0;
  std::vector<std::pair<double, double>> measured_zeta, simulated_zeta;  // (rpm, zeta)
  std::optional<double> measured_rpm, simulated_rpm;
  std::string note;
};

struct Comparison {
  std::vector<Condition> conditions;  // every measured condition, simulated or not
  std::optional<double> score;         // mean of the conditions' scores
  int conditions_simulated = 0;
  std::vector<Transition> transitions;
  std::vector<std::string> unmatched;  // records of no measured condition, with why
  // Records that could not be read or identified: (file, the InputError's
  // message); the others are compared (as `pfwheel identify` does).
  std::vector<std::pair<std::string, std::string>> errors;
  ident::IdentOptions ident;           // the stage the records went through
};

// The sampling spread of the scores (what another ensemble of the same size
// would give): each condition's drops resampled with replacement, all
// columns of a drop together (they are correlated), the score recomputed
// from the resampled means; the sd over the resamples, times sqrt(n / (n -
// 1)) (the bootstrap's sd of a mean of n units is that much below the
// sample's s / sqrt(n)). Where a condition's drops come from several runs
// (fill seeds), the runs are resampled whole (a cluster bootstrap, n the
// runs): drops of one run share a fill and a hold, and resampling them one
// by one would take their likeness for precision. The conditions are independent
// ensembles, so the overall score's sd is sqrt(sum sd_c^2) / C over the C
// scored conditions. Deterministic: a fixed generator and seed.
struct ScoreSpread {
  std::vector<std::optional<double>> condition_sd;  // per Comparison::conditions; nullopt: unscored or fewer than 2 drops
  std::optional<double> overall_sd;                 // nullopt when any scored condition has no sd
  int resamples = 0;
};
ScoreSpread score_spread(const Comparison& c, int resamples = 2000, std::uint64_t seed = 20261220);

struct CompareOptions {
  ident::IdentOptions ident;  // PIA, 2 s window: the thesis's
  bool diagnose = true;       // pool each condition's records through the diagnosis
  double rpm_tolerance = 1.0, fill_tolerance_pct = 0.5;
  double transition_zeta = 0.3;  // between the heavy (0.8-0.9) and the light (0.03) regimes
};

// The records (read, identified) against the measured conditions. A record
// that cannot be read or identified is an entry of `errors`, not a throw.
Comparison compare(const std::vector<std::filesystem::path>& records, const std::vector<MeasuredCondition>& measured,
                   const CompareOptions& opt);

}  // namespace pfw::compare
