// pfwheel compare RUNS... [--measured FILE] [--json]
// RUNS: drop run folders, ensembles (drop_NN/), a sweep's output, or record
// CSV files. Every simulated record goes through the thesis's stage (the PIA
// over 2 s after impact) and is compared, condition by condition, with the
// measured table (src/compare/compare.hpp, docs/compare.md).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "common/input_error.hpp"
#include "common/json_text.hpp"
#include "compare/compare.hpp"

namespace pfw::cli {
namespace {

using nlohmann::json;

json opt_number(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json condition_json(const compare::Condition& c) {
  const compare::MeasuredCondition& m = c.measured;
  json j{{"fill_pct", m.fill_pct},
         {"rpm", m.rpm},
         {"measured",
          {{"zeta", m.zeta}, {"fd_hz", m.fd_hz}, {"k_N_per_m", m.k_N_per_m}, {"c_Ns_per_m", m.c_Ns_per_m},
           {"mass_kg", m.mass_kg}, {"source", m.source}, {"line", m.line}}}};
  if (c.simulated.empty()) {
    j["simulated"] = nullptr;
    j["error"] = nullptr;
  } else {
    json sim = json::object(), err = json::object();
    for (const auto& [col, s] : c.simulated)
      sim[col] = {{"mean", s.mean}, {"sd", s.sd}, {"n", s.n}, {"lo95", s.lo95}, {"hi95", s.hi95}};
    for (const auto& [col, e] : c.relative_error) err[col] = e;
    j["simulated"] = sim;
    j["error"] = err;
  }
  json w = json::object();
  for (const auto& [col, cw] : c.weights) w[col] = {{"weight", cw.weight}, {"why", cw.why}};
  j["weights"] = w;
  j["score"] = opt_number(c.score);
  j["records"] = c.records;
  j["note"] = c.note;
  j["differences"] = c.differences;
  if (!c.simulated.empty()) {
    const compare::Observations& o = c.observed;
    j["observations"] = {{"fd_in_3_to_4_5_hz_fraction", o.fd_in_3_to_4_5_hz},
                         {"pia_certified_fraction", o.pia_certified},
                         {"pia_at_filter_floor_fraction", o.pia_at_filter_floor},
                         {"asymmetry_mean", o.asymmetry_mean},
                         {"named_cause", o.named_cause},
                         {"significant_causes", o.significant_causes},
                         {"rotation_locked", o.rotation_locked},
                         {"rotation_frequency_hz", o.rotation_frequency_hz},
                         {"diagnosis_note", o.diagnosis_note}};
  }
  return j;
}

json errors_json(const compare::Comparison& r) {
  json e = json::array();
  for (const auto& [file, what] : r.errors) e.push_back({{"file", file}, {"error", what}});
  return e;
}

json comparison_json(const compare::Comparison& r, const std::string& measured_file) {
  json conds = json::array(), per = json::array(), trans = json::array();
  const compare::ScoreSpread spread = compare::score_spread(r);
  for (std::size_t i = 0; i < r.conditions.size(); ++i) {
    const compare::Condition& c = r.conditions[i];
    conds.push_back(condition_json(c));
    conds.back()["score_sd"] = opt_number(spread.condition_sd[i]);
    per.push_back({{"fill_pct", c.measured.fill_pct}, {"rpm", c.measured.rpm}, {"score", opt_number(c.score)},
                   {"score_sd", opt_number(spread.condition_sd[i])}});
  }
  for (const compare::Transition& t : r.transitions) {
    json mz = json::array(), sz = json::array();
    for (const auto& [rpm, z] : t.measured_zeta) mz.push_back({rpm, z});
    for (const auto& [rpm, z] : t.simulated_zeta) sz.push_back({rpm, z});
    trans.push_back({{"fill_pct", t.fill_pct}, {"zeta_level", t.level}, {"measured_zeta", mz}, {"simulated_zeta", sz},
                     {"measured_rpm", opt_number(t.measured_rpm)}, {"simulated_rpm", opt_number(t.simulated_rpm)},
                     {"note", t.note}});
  }
  return {{"measured_file", measured_file},
          {"identification", {{"method", "pia"}, {"window_s", r.ident.window_s}, {"cutoff_hz", r.ident.cutoff_hz},
                              {"filter_order", r.ident.filter_order}}},
          {"score_rule",
           "per condition sqrt(sum_j w_j ln(sim_j / meas_j)^2 / sum_j w_j) over the columns j with weight w_j "
           "(weights: why each column counts); overall the mean over the simulated conditions; 0 is a match"},
          {"conditions", conds},
          {"score", opt_number(r.score)},
          {"score_sd", opt_number(spread.overall_sd)},
          {"score_per_condition", per},
          {"conditions_simulated", r.conditions_simulated},
          {"transitions", trans},
          {"unmatched", r.unmatched},
          {"errors", errors_json(r)}};
}

void print_text(const compare::Comparison& r, const std::string& measured_file) {
  std::printf("measured: %s; simulated records through the PIA, %.3g s window\n", measured_file.c_str(),
              r.ident.window_s);
  std::printf("%5s %5s %3s  %-22s %-22s %-24s %6s\n", "fill", "rpm", "n", "zeta sim (meas)", "fd Hz sim (meas)",
              "k kN/m sim (meas)", "score");
  for (const compare::Condition& c : r.conditions) {
    const compare::MeasuredCondition& m = c.measured;
    if (c.simulated.empty()) {
      std::printf("%5.0f %5.0f %3d  (not simulated: zeta %.3g, fd %.3g Hz, k %.4g kN/m)\n", m.fill_pct, m.rpm, 0,
                  m.zeta, m.fd_hz, m.k_N_per_m / 1e3);
      continue;
    }
    const auto& z = c.simulated.at("zeta");
    const auto& f = c.simulated.at("fd_hz");
    const auto& k = c.simulated.at("k_N_per_m");
    char zs[64], fs[64], ks[64];
    std::snprintf(zs, sizeof zs, "%.3g+-%.2g (%.3g)", z.mean, z.sd, m.zeta);
    std::snprintf(fs, sizeof fs, "%.3g+-%.2g (%.3g)", f.mean, f.sd, m.fd_hz);
    std::snprintf(ks, sizeof ks, "%.3g+-%.2g (%.3g)", k.mean / 1e3, k.sd / 1e3, m.k_N_per_m / 1e3);
    std::printf("%5.0f %5.0f %3d  %-22s %-22s %-24s %6.3f\n", m.fill_pct, m.rpm, z.n, zs, fs, ks,
                c.score ? *c.score : 0.0);
    if (!c.note.empty()) std::printf("      note: %s\n", c.note.c_str());
    const compare::Observations& o = c.observed;
    std::printf("      fd in 3-4.5 Hz: %.0f %% of drops; PIA certified: %.0f %%; asymmetry %.2f; diagnosis: %s%s\n",
                100 * o.fd_in_3_to_4_5_hz, 100 * o.pia_certified, o.asymmetry_mean,
                o.named_cause.empty() ? o.diagnosis_note.c_str() : o.named_cause.c_str(),
                o.rotation_locked ? " (rotation-locked line significant)" : "");
    for (const std::string& d : c.differences) std::printf("      - %s\n", d.c_str());
  }
  if (r.score)
    std::printf("score %.3f over %d simulated condition(s) (0: a match; ln 2 = 0.69: a factor of 2 off)\n", *r.score,
                r.conditions_simulated);
  for (const compare::Transition& t : r.transitions) {
    std::printf("fill %.0f %%: zeta falls through %.2g at ", t.fill_pct, t.level);
    if (t.measured_rpm) std::printf("%.0f rpm measured, ", *t.measured_rpm);
    else std::printf("no measured speed, ");
    if (t.simulated_rpm) std::printf("%.0f rpm simulated\n", *t.simulated_rpm);
    else std::printf("no simulated speed (%s)\n", t.note.c_str());
  }
  for (const std::string& u : r.unmatched) std::printf("not compared: %s\n", u.c_str());
}

}  // namespace

void register_compare(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand(
      "compare",
      "Compare simulated drops with the measured table: each record through the thesis's PIA, per condition (fill, "
      "rpm) the simulated mean, sd and 95 % interval beside the measured value, the error, a score per condition "
      "and overall, the transition of zeta against rpm, and what the diagnosis finds in the simulated records");
  struct Args {
    std::vector<std::string> runs;
    std::string measured = default_measured_table();
    bool json = false;
    bool no_diagnose = false;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("RUNS", args->runs,
                  "drop run folders, ensembles (their drop_NN/), a sweep's output folder, or record CSV files")
      ->required();
  sub->add_option("--measured", args->measured,
                  "measured table in the format of configs/measured/rdt_parameters.csv (default: that file)");
  sub->add_flag("--json", args->json, "print one JSON object");
  sub->add_flag("--no-diagnose", args->no_diagnose, "skip the diagnosis of each condition's records (faster)");
  sub->callback([args, &exit_code] {
    const std::vector<compare::MeasuredCondition> measured = compare::read_measured_table(args->measured);
    std::vector<std::filesystem::path> paths(args->runs.begin(), args->runs.end());
    const std::vector<std::filesystem::path> records = compare::find_drop_records(paths);
    compare::CompareOptions opt;
    opt.diagnose = !args->no_diagnose;
    const compare::Comparison r = compare::compare(records, measured, opt);
    if (args->json) std::cout << json_text(comparison_json(r, args->measured)) << "\n";
    else print_text(r, args->measured);
    for (const auto& [file, what] : r.errors) std::fprintf(stderr, "pfwheel: error: %s\n", what.c_str());
    if (r.conditions_simulated == 0)
      std::fprintf(stderr, "pfwheel compare: no record matched a measured condition (%zu record(s) found)\n",
                   records.size());
    // As `pfwheel identify` over several records: the others are compared,
    // and a bad one makes the exit status 2.
    exit_code = r.errors.empty() ? kExitOk : kExitBadInput;
  });
}

}  // namespace pfw::cli
