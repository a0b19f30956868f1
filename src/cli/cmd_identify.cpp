// pfwheel identify RECORD... [--mass KG] [--method pia|timefit] [--window S] [--json]
// RECORD: a CSV file, or FILE.h5:/GROUP for a record pfwheel wrote to HDF5.
// Runs the identification stage (src/ident/identify.hpp) on drop records and
// prints the LSDOF parameters per record and, for several records, the batch
// statistics. Every record is read and identified before anything is printed,
// so a bad record (exit 2) leaves no partial output.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "common/json_text.hpp"
#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "common/input_error.hpp"
#include "diagnose/diagnose.hpp"
#include "ident/identify.hpp"
#include "ident/ident_json.hpp"
#include "io/record_h5.hpp"

namespace pfw::cli {
// cmd_diagnose.cpp: `--model NAME` fits an extended model of the diagnosis stage.
int identify_model(const std::vector<std::string>& records, const std::string& model,
                   const std::optional<double>& mass_kg, double window_s, bool as_json,
                   const io::ChildLimits& read_limits);
namespace {

using nlohmann::json;

json params_json(const ident::LsdofParams& p) {
  return json{{"zeta", p.zeta},           {"fd_hz", p.fd_hz},         {"fn_hz", p.fn_hz},
              {"alpha_per_s", p.alpha_per_s}, {"k_N_per_m", p.k_N_per_m}, {"c_Ns_per_m", p.c_Ns_per_m}};
}

json summary_json(const ident::Summary& s) {
  return json{{"mean", s.mean}, {"sd", s.sd}, {"lo_2sigma", s.lo_2sigma}, {"hi_2sigma", s.hi_2sigma}};
}

json record_json(const ident::IdentResult& r, const ident::Record& rec) {
  json j = params_json(r.chosen());
  j["file"] = r.file;
  j["method"] = ident::method_name(r.method);
  j["window_s"] = r.window_s;
  j["mass_kg"] = r.mass_kg;
  j["gravity_mps2"] = r.gravity_mps2;
  j["fs_hz"] = r.fs_hz;
  j["impact_time_s"] = r.impact_time_s;
  if (r.impact.index < rec.source_line.size()) j["impact_line"] = rec.source_line[r.impact.index];
  j["metadata"] = rec.metadata;
  json pia = params_json(r.pia.params);
  pia["tau_s"] = r.pia.tau_s;
  pia["envelope_amplitude_mps2"] = r.pia.envelope.amplitude;
  pia["alpha_sigma_per_s"] = r.pia.envelope.alpha_sigma;
  pia["envelope_fit_s"] = {double(r.pia.envelope.first) / r.fs_hz, double(r.pia.envelope.last) / r.fs_hz};
  pia["certified"] = r.pia_certified;
  pia["at_filter_floor"] = r.pia_at_filter_floor;
  pia["filter_floor_alpha_per_s"] = r.pia_filter_floor_alpha_per_s;
  pia["timefit_agreement"] = ident::agreement_json(r.agreement);
  if (!r.pia_note.empty()) pia["note"] = r.pia_note;
  j["pia"] = pia;
  const auto& t = r.timefit;
  json tf = params_json(t.params);
  tf["fn_hz_sigma"] = t.fn_sigma_hz;
  tf["zeta_sigma"] = t.zeta_sigma;
  tf["amplitude_mps2"] = t.amplitude_mps2;
  tf["amplitude_sigma_mps2"] = t.amplitude_sigma;
  tf["phase_rad"] = t.phase_rad;
  tf["phase_sigma_rad"] = t.phase_sigma;
  tf["offset_mps2"] = t.offset_mps2;
  tf["offset_sigma_mps2"] = t.offset_sigma;
  tf["k_sigma_N_per_m"] = t.k_sigma;
  tf["c_sigma_Ns_per_m"] = t.c_sigma;
  tf["rms_residual_mps2"] = t.rms_residual_mps2;
  tf["impact_time_s"] = rec.time_s[t.impact_index];
  tf["converged"] = t.converged;
  j["timefit"] = tf;
  return j;
}

json batch_json(const ident::BatchStats& b, ident::Method m) {
  json j{{"n", b.n},
         {"method", ident::method_name(m)},
         {"zeta", summary_json(b.zeta)},
         {"fd_hz", summary_json(b.fd_hz)},
         {"fn_hz", summary_json(b.fn_hz)},
         {"alpha_per_s", summary_json(b.alpha_per_s)},
         {"k_N_per_m", summary_json(b.k_N_per_m)},
         {"c_Ns_per_m", summary_json(b.c_Ns_per_m)}};
  if (b.zeta_normality) {
    j["zeta_normality"] = {{"test", "shapiro-wilk (Royston 1995, AS R94)"},
                           {"W", b.zeta_normality->w},
                           {"p", b.zeta_normality->p},
                           {"gaussian_at_5pct", b.zeta_normality->p >= 0.05}};
  } else {
    j["zeta_normality"] = nullptr;  // fewer than 3 drops, or all zeta equal
  }
  return j;
}

void print_table(const std::vector<ident::IdentResult>& res, const std::optional<ident::BatchStats>& batch,
                 ident::Method m) {
  std::printf("method: %s\n", ident::method_name(m));
  std::printf("%-32s %8s %8s %8s %10s %12s %12s %8s\n", "file", "zeta", "fd_hz", "fn_hz", "alpha_1/s", "k_N/m",
              "c_Ns/m", "window_s");
  for (const auto& r : res) {
    const auto& p = r.chosen();
    std::string name = r.file;
    if (name.size() > 32) name = "..." + name.substr(name.size() - 29);
    std::printf("%-32s %8.4f %8.4f %8.4f %10.4f %12.5g %12.5g %8.3f\n", name.c_str(), p.zeta, p.fd_hz, p.fn_hz,
                p.alpha_per_s, p.k_N_per_m, p.c_Ns_per_m, r.window_s);
  }
  for (const auto& r : res)
    if (m == ident::Method::pia && !r.pia_certified)
      std::printf("note: %s: %s (timefit: zeta %.4g, fn %.4g Hz)\n", r.file.c_str(), r.pia_note.c_str(),
                  r.timefit.params.zeta, r.timefit.params.fn_hz);
  if (batch) {
    auto row = [](const char* name, const ident::Summary& s) {
      std::printf("%-12s mean %12.5g  sd %12.5g  2-sigma [%12.5g, %12.5g]\n", name, s.mean, s.sd, s.lo_2sigma,
                  s.hi_2sigma);
    };
    std::printf("\nbatch of %d records\n", batch->n);
    row("zeta", batch->zeta);
    row("fd_hz", batch->fd_hz);
    row("fn_hz", batch->fn_hz);
    row("alpha_per_s", batch->alpha_per_s);
    row("k_N_per_m", batch->k_N_per_m);
    row("c_Ns_per_m", batch->c_Ns_per_m);
    if (batch->zeta_normality)
      std::printf("zeta normality: Shapiro-Wilk W = %.4f, p = %.4g (%s at 5 %%)\n", batch->zeta_normality->w,
                  batch->zeta_normality->p, batch->zeta_normality->p >= 0.05 ? "Gaussian not rejected" : "not Gaussian");
    else
      std::printf("zeta normality: needs at least 3 records with differing zeta\n");
  }
}


}  // namespace

void register_identify(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("identify",
                                 "Identify the LSDOF model (zeta, fd, fn, k, c) of drop records by the thesis's PIA "
                                 "or by a time-domain fit");
  struct Args {
    std::vector<std::string> records;
    std::optional<double> mass_kg;
    std::string method = "pia";
    double window_s = 2.0;
    bool json = false;
    std::string model;
    io::ChildLimits read_limits;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("RECORD", args->records,
                  "record files: CSV (docs/identification.md), or FILE.h5:/GROUP for an HDF5 record group")
      ->required();
  sub->add_option("--mass", args->mass_kg, "wheel mass in kg (overrides the records' mass_kg)");
  sub->add_option("--method", args->method, "estimator reported: pia (the thesis's, default) or timefit")
      ->check(CLI::IsMember({"pia", "timefit"}));
  sub->add_option("--window", args->window_s, "analysis window after impact, s (default 2)");
  sub->add_flag("--json", args->json, "print one JSON object");
  add_record_timeout_option(sub, args->read_limits);
  sub->add_option("--model", args->model,
                  "fit an extended model of the diagnosis stage instead (docs/diagnosis.md): " +
                      diagnose::model_names_text());
  sub->callback([args, &exit_code] {
    if (!args->model.empty()) {
      exit_code = identify_model(args->records, args->model, args->mass_kg, args->window_s, args->json,
                                 args->read_limits);
      return;
    }
    ident::IdentOptions opt;
    opt.method = *ident::parse_method(args->method);
    opt.window_s = args->window_s;
    opt.mass_kg = args->mass_kg;
    opt.validate();
    // One record: its error is the command's (exit 2, nothing on stdout).
    // Several: a bad one is an error entry (and a line on stderr), the
    // others are identified and pooled, and the exit status is 2.
    std::vector<ident::Record> recs;
    std::vector<ident::IdentResult> res;
    std::vector<std::pair<std::size_t, std::string>> errors;  // position in the list, message
    const bool single = args->records.size() == 1;
    for (std::size_t i = 0; i < args->records.size(); ++i) {
      try {
        ident::Record rec = io::read_record_guarded(args->records[i], args->read_limits);
        ident::IdentResult r = ident::identify(rec, opt);
        recs.push_back(std::move(rec));
        res.push_back(std::move(r));
      } catch (const InputError& e) {
        if (single) throw;
        errors.emplace_back(i, e.what());
        std::fprintf(stderr, "pfwheel: error: %s\n", e.what());
      }
    }
    std::optional<ident::BatchStats> batch;
    if (res.size() > 1) batch = ident::batch_stats(res);
    if (args->json) {
      json out;
      out["records"] = json::array();
      std::size_t good = 0, bad = 0;
      for (std::size_t i = 0; i < args->records.size(); ++i) {
        if (bad < errors.size() && errors[bad].first == i)
          out["records"].push_back({{"file", args->records[i]}, {"error", errors[bad++].second}});
        else
          out["records"].push_back(record_json(res[good], recs[good])), ++good;
      }
      if (batch) out["batch"] = batch_json(*batch, opt.method);
      std::cout << json_text(out) << "\n";
    } else if (!res.empty()) {
      print_table(res, batch, opt.method);
    }
    exit_code = errors.empty() ? kExitOk : kExitBadInput;
  });
}

}  // namespace pfw::cli
