// pfwheel extend BASE.yaml --candidates FILE [--measured FILE] [--json] [--out DIR] [--jobs N] [--threads N]
//                [--drops N] [--seeds N] [--executor local|slurm] [--diagnose] [--quiet]
// The baseline and each candidate ingredient over the measured conditions,
// through the sweep machinery, each compared with the measured table; the
// candidate that best closes the gap, with its gain and whether the gain
// exceeds the ensembles' spread (src/extend/extend.hpp, docs/extend.md).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "common/input_error.hpp"
#include "common/json_text.hpp"
#include "extend/extend.hpp"

namespace pfw::cli {

void register_extend(CLI::App& app, int& exit_code, const std::string& command_line) {
  auto* sub = app.add_subcommand(
      "extend",
      "Extend the model and measure the gain (docs/extend.md): BASE.yaml and each candidate of FILE (a YAML list of "
      "{name, set: [KEY.PATH=VALUE, ...]}) run over every measured condition as one resumable sweep in OUT, each "
      "model's drops compared with the measured table (the PIA; compare's score), each candidate's gain over the "
      "baseline with its spread, and the candidate that best closes the gap named where its gain is significant. "
      "Exit 0 done, 1 some runs failed (the rest compared), 2 bad input, 130 stopped by a signal (resumable)");
  struct Args {
    std::string base, candidates, measured = default_measured_table(), out;
    std::string executor = "local";
    int jobs = 1, threads = 1, drops = 0, seeds = 1;
    bool json = false, diagnose = false, quiet = false;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("BASE", a->base, "The drop test config every model starts from")->required();
  sub->add_option("--candidates", a->candidates, "Candidates file: a YAML list of {name: STRING, set: [KEY.PATH=VALUE, ...]}")
      ->required();
  sub->add_option("--measured", a->measured,
                  "Measured table in the format of configs/measured/rdt_parameters.csv (default: that file); its "
                  "conditions (fill, rpm) are the ones run");
  sub->add_flag("--json", a->json, "Print the report as one JSON object (it is also written to OUT/extend.json)");
  sub->add_option("--out", a->out, "Output folder: the sweep's runs and extend.json (default out/extend_<BASE name>)");
  sub->add_option("--jobs", a->jobs, "Runs at a time (local executor; default 1)")->check(whole_number_at_least(1));
  sub->add_option("--threads", a->threads, "OpenMP threads of each run (default 1; the results depend on it)")
      ->check(whole_number_at_least(1));
  sub->add_option("--drops", a->drops,
                  "Drops per condition and model (wheel_test.ensemble_drops; default: the base config's). The "
                  "gain's spread needs at least 2; issue 12 asks for 5")
      ->check(whole_number_at_least(1));
  sub->add_option("--seeds", a->seeds,
                  "Runs per condition and model, each its own fill (time.seed = the base's + 0, 1, ...; default 1). "
                  "With 2 or more the spread is resampled over seeds, which drops of one hold understate")
      ->check(whole_number_at_least(1));
  sub->add_option("--executor", a->executor, "local: processes on this machine; slurm: an sbatch job array, waited for")
      ->check(CLI::IsMember({"local", "slurm"}));
  sub->add_flag("--diagnose", a->diagnose, "Also diagnose each condition's drops (compare's observations; slower)");
  sub->add_flag("--quiet", a->quiet, "Print no progress (the report still)");
  sub->callback([a, &exit_code, &command_line] {
    require_config_file(a->base);
    extend::ExtendOptions opt;
    opt.base_config = a->base;
    opt.candidates_file = a->candidates;
    opt.measured_file = a->measured;
    opt.out_dir = a->out.empty() ? std::filesystem::path("out") / ("extend_" + std::filesystem::path(a->base).stem().string())
                                 : std::filesystem::path(a->out);
    opt.jobs = a->jobs;
    opt.threads = a->threads;
    opt.drops = a->drops;
    opt.seeds = a->seeds;
    opt.slurm = a->executor == "slurm";
    opt.quiet = a->quiet || a->json;  // --json: stdout holds the JSON alone
    opt.diagnose = a->diagnose;
    opt.command_line = command_line;
    opt.pfwheel = self_executable();
    const extend::ExtendReport r = extend::run_extend(opt);
    if (r.sweep_exit == kExitInterrupted) {
      std::fprintf(stderr, "pfwheel extend: stopped; the runs checkpointed: the same command goes on\n");
      exit_code = kExitInterrupted;
      return;
    }
    if (a->json) std::cout << json_text(extend::report_json(r)) << "\n";
    else std::cout << extend::report_text(r);
    exit_code = r.sweep_exit == kExitOk ? kExitOk : kExitFailure;
  });
}

}  // namespace pfw::cli
