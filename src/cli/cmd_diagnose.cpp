// pfwheel diagnose RECORD... [--json] [--mass KG] [--window S]
// What the LSDOF model of the identification stage misses in drop records
// (src/diagnose/diagnose.hpp, docs/diagnosis.md): the baseline's residual
// statistics, each candidate effect of the catalogue fitted as an extended
// model with its significance, held-out error and information criterion, the
// named cause and its gain. Several records of one condition are pooled.
// Every record is read and diagnosed before anything is printed.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/json_text.hpp"
#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "common/input_error.hpp"
#include "diagnose/diagnose.hpp"
#include "io/record_h5.hpp"

namespace pfw::cli {
namespace {

using nlohmann::json;

json params_json(const diagnose::Params& p) {
  json j = json::object();
  for (const auto& [k, v] : p) {
    if (k == "order") j[k] = int(v);
    else if (k == "phase_locked_to_wheel_angle") j[k] = v != 0.0;
    else j[k] = v;
  }
  return j;
}

json residual_json(const diagnose::ResidualStats& r) {
  return json{{"rms_mps2", r.rms_mps2},
              {"heldout_rms_mps2", r.heldout_rms_mps2},
              {"ljung_box", {{"q", r.ljung_box_q}, {"lags", r.ljung_box_lags}, {"p", r.ljung_box_p},
                             {"decimation", r.decimation}}},
              {"mean_mps2", r.mean_mps2},
              {"skewness", r.skewness},
              {"spectral_peak_hz", r.peak_hz},
              {"spectral_peak_power_fraction", r.peak_fraction}};
}

json fit_json(const diagnose::ModelFit& f) {
  json j{{"name", f.name}, {"applicable", f.applicable}};
  if (!f.note.empty()) j["note"] = f.note;
  if (!f.applicable) return j;
  j["parameters"] = params_json(f.parameters);
  j["num_params"] = f.num_params;
  j["plausible"] = f.plausible;
  j["converged"] = f.converged;
  if (!f.signature_name.empty()) j["signature"] = {{"name", f.signature_name}, {"value", f.signature_value}};
  j["residual"] = residual_json(f.residual);
  j["n_fit"] = f.n_fit;
  j["n_heldout"] = f.n_heldout;
  j["n_eff"] = f.n_eff;
  j["aicc"] = f.aicc;
  return j;
}

json diagnosis_json(const diagnose::Diagnosis& d, const diagnose::DiagnoseOptions& opt) {
  json out;
  // Baseline: the first record's parameters; pooled residual statistics.
  const auto& b0 = d.records.front().baseline;
  out["baseline"] = {{"model", "lsdof"},
                     {"parameters", params_json(b0.parameters)},
                     {"residual_rms_mps2", d.baseline_pooled.rms_mps2},
                     {"heldout_rms_mps2", d.baseline_pooled.heldout_rms_mps2},
                     {"residual_statistics", residual_json(d.baseline_pooled)},
                     {"white", d.baseline_white},
                     {"noise_floor_mps2", d.records.front().noise_floor_mps2},
                     {"aicc", b0.aicc}};
  out["candidates"] = json::array();
  for (std::size_t j = 0; j < d.verdicts.size(); ++j) {
    const auto& v = d.verdicts[j];
    json c{{"name", v.name}, {"applicable", v.applicable}};
    const auto& f = d.records.front().candidates[j];
    if (!v.applicable) {
      c["note"] = f.note;
      out["candidates"].push_back(c);
      continue;
    }
    c["signature"] = {{"name", f.signature_name}, {"value", f.signature_value}};
    c["lr_statistic"] = v.lr_statistic;
    c["extra_params"] = v.extra_params;
    c["p_value"] = v.p_value;
    c["parameters"] = params_json(f.parameters);
    c["heldout_rms_mps2"] = v.heldout_rms_mps2;
    c["aicc"] = f.aicc;
    c["delta_aicc"] = v.delta_aicc;
    c["gain"] = v.gain;
    c["plausible"] = f.plausible;
    if (!f.note.empty()) c["note"] = f.note;
    c["significant"] = v.significant;
    c["explains_residual"] = v.explains;
    out["candidates"].push_back(c);
  }
  out["named_cause"] = d.named_cause;
  out["significant_causes"] = d.significant_causes;
  out["gain"] = d.gain;
  out["pooled"] = d.pooled;
  if (d.pooled) {
    out["pooling"] = {{"n_records", d.records.size()},
                      {"condition", d.condition},
                      {"note", "statistics summed over the records (likelihood-ratio and Ljung-Box statistics add; "
                               "held-out errors pooled); parameters are the first record's, per-record fits under "
                               "\"records\""}};
  }
  out["records"] = json::array();
  for (const auto& r : d.records) {
    json jr{{"file", r.file},
            {"impact_time_s", r.ident.impact_time_s},
            {"noise_floor_mps2", r.noise_floor_mps2},
            {"baseline", fit_json(r.baseline)}};
    jr["candidates"] = json::array();
    for (const auto& c : r.candidates) jr["candidates"].push_back(fit_json(c));
    out["records"].push_back(jr);
  }
  out["thresholds"] = {{"alpha", opt.alpha},
                       {"min_gain", opt.min_gain},
                       {"white_alpha", opt.white_alpha},
                       {"explain_ratio", opt.explain_ratio},
                       {"explain_rel", opt.explain_rel},
                       {"block_s", opt.block_s},
                       {"window_s", opt.ident.window_s},
                       {"calibration", "clean synthetic records, docs/diagnosis.md"}};
  return out;
}

void print_text(const diagnose::Diagnosis& d) {
  if (d.pooled) std::printf("pooled %zu records (%s)\n", d.records.size(), d.condition.c_str());
  const auto& b = d.records.front().baseline;
  double fn = 0, zeta = 0;
  for (const auto& [k, v] : b.parameters) {
    if (k == "fn_hz") fn = v;
    if (k == "zeta") zeta = v;
  }
  std::printf("baseline lsdof: fn %.4g Hz, zeta %.4g; residual rms %.4g m/s^2, held-out %.4g m/s^2, "
              "Ljung-Box p %.3g (%s)\n",
              fn, zeta, d.baseline_pooled.rms_mps2, d.baseline_pooled.heldout_rms_mps2, d.baseline_pooled.ljung_box_p,
              d.baseline_white ? "white" : "not white");
  std::printf("%-24s %10s %12s %10s %10s %8s %s\n", "candidate", "p_value", "heldout_rms", "gain", "dAICc", "verdict",
              "signature");
  for (std::size_t j = 0; j < d.verdicts.size(); ++j) {
    const auto& v = d.verdicts[j];
    const auto& f = d.records.front().candidates[j];
    if (!v.applicable) {
      std::printf("%-24s %s\n", v.name.c_str(), ("not applicable: " + f.note).c_str());
      continue;
    }
    const char* verdict = v.explains ? "named" : v.significant ? "signif." : "-";
    std::printf("%-24s %10.3g %12.4g %+10.3f %10.1f %8s %s = %.4g%s\n", v.name.c_str(), v.p_value, v.heldout_rms_mps2,
                v.gain, v.delta_aicc, verdict, f.signature_name.c_str(), f.signature_value,
                f.plausible ? "" : ("  (" + f.note + ")").c_str());
  }
  std::printf("named cause: %s", d.named_cause.c_str());
  if (d.named_cause != "none" && d.named_cause != "unexplained") std::printf(" (gain %.3f)", d.gain);
  std::printf("\n");
}

}  // namespace

// `pfwheel identify --model NAME`: one extended model fitted to each record
// on its own (the whole window), its parameters printed. Declared in
// cmd_identify.cpp, which owns the option.
int identify_model(const std::vector<std::string>& records, const std::string& model,
                   const std::optional<double>& mass_kg, double window_s, bool as_json,
                   const io::ChildLimits& read_limits) {
  diagnose::DiagnoseOptions opt;
  opt.ident.window_s = window_s;
  opt.ident.mass_kg = mass_kg;
  opt.ident.method = ident::Method::timefit;
  opt.validate();
  if (model != "lsdof" && !diagnose::is_candidate(model))
    throw InputError("", "--model", model, "must be " + diagnose::model_names_text());
  std::vector<std::pair<std::string, diagnose::ModelFit>> fits;
  for (const auto& path : records) {
    const auto rec = io::read_record_guarded(path, read_limits);
    fits.emplace_back(rec.source_file, diagnose::fit_model(rec, model, opt));
  }
  if (as_json) {
    json out{{"model", model}, {"records", json::array()}};
    for (const auto& [file, f] : fits) {
      json m{{"name", f.name},
             {"parameters", params_json(f.parameters)},
             {"residual_rms_mps2", f.residual.rms_mps2},
             {"ljung_box_p", f.residual.ljung_box_p},
             {"aicc", f.aicc},
             {"impact_shift_samples", f.impact_shift},
             {"converged", f.converged},
             {"plausible", f.plausible}};
      if (!f.signature_name.empty()) m["signature"] = {{"name", f.signature_name}, {"value", f.signature_value}};
      if (!f.note.empty()) m["note"] = f.note;
      out["records"].push_back(json{{"file", file}, {"model", m}});
    }
    std::cout << json_text(out) << "\n";
  } else {
    for (const auto& [file, f] : fits) {
      std::printf("%s: model %s, residual rms %.4g m/s^2%s\n", file.c_str(), f.name.c_str(), f.residual.rms_mps2,
                  f.plausible ? "" : ("  (" + f.note + ")").c_str());
      for (const auto& [k, v] : f.parameters) std::printf("  %-30s %.6g\n", k.c_str(), v);
    }
  }
  return kExitOk;
}

void register_diagnose(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("diagnose",
                                 "Diagnose drop records: what the LSDOF model misses, which candidate effect explains "
                                 "it, and the gain of the extended model on held-out data");
  struct Args {
    std::vector<std::string> records;
    std::optional<double> mass_kg;
    double window_s = 2.0;
    bool json = false;
    io::ChildLimits read_limits;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("RECORD", args->records,
                  "record files: CSV (docs/identification.md), or FILE.h5:/GROUP; several records of one condition "
                  "are pooled")
      ->required();
  sub->add_option("--mass", args->mass_kg, "wheel mass in kg (overrides the records' mass_kg)");
  sub->add_option("--window", args->window_s, "analysis window after impact, s (default 2)");
  sub->add_flag("--json", args->json, "print one JSON object");
  add_record_timeout_option(sub, args->read_limits);
  sub->callback([args, &exit_code] {
    diagnose::DiagnoseOptions opt;
    opt.ident.window_s = args->window_s;
    opt.ident.mass_kg = args->mass_kg;
    opt.ident.method = ident::Method::timefit;
    opt.validate();
    std::vector<ident::Record> recs;
    for (const auto& path : args->records) recs.push_back(io::read_record_guarded(path, args->read_limits));
    const auto d = diagnose::diagnose(recs, opt);
    if (args->json) std::cout << json_text(diagnosis_json(d, opt)) << "\n";
    else print_text(d);
    exit_code = kExitOk;
  });
}

}  // namespace pfw::cli
