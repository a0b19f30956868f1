// pfwheel sweep SWEEP.yaml [--jobs N] [--out DIR] [--executor local|slurm] [--threads N] [--quiet]
// pfwheel sweep --collect OUT
// pfwheel sweep SWEEP.yaml --out OUT --task I   (one run; what the Slurm job array's tasks call)
#include <CLI/CLI.hpp>

#include <unistd.h>

#include <filesystem>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "common/input_error.hpp"
#include "io/sweep_file.hpp"
#include "sweep/sweep_runner.hpp"

namespace pfw::cli {

namespace {

struct SweepArgs {
  std::string sweep_file;
  std::string out_dir;
  std::string collect_dir;
  std::string executor = "local";
  int jobs = 1;
  int threads = 0;
  int task = -1;
  bool quiet = false;
};

}  // namespace

void register_sweep(CLI::App& app, int& exit_code, const std::string& command_line) {
  auto a = std::make_shared<SweepArgs>();
  auto* sub = app.add_subcommand(
      "sweep",
      "Run a parameter sweep (docs/sweeps.md): every point of SWEEP.yaml as an ordinary run in OUT/points/<task>/, "
      "aggregated into OUT/sweep.csv and OUT/sweep.h5. Resumable: the same command again skips finished runs, "
      "resumes interrupted ones from their checkpoints and reruns failed ones. Exit 0 all completed, 1 some failed "
      "or unfinished, 2 bad sweep file, 130 stopped by a signal");
  sub->add_option("sweep", a->sweep_file, "Sweep file (YAML: base, grid and/or points, repeats, threads_per_point, slurm)");
  sub->add_option("--out", a->out_dir, "Output folder (default out/<sweep file name>)");
  sub->add_option("--jobs", a->jobs, "Runs at a time (local executor; default 1)")->check(whole_number_at_least(1));
  sub->add_option("--threads", a->threads, "OpenMP threads of each run (default: the sweep file's threads_per_point, 1)")
      ->check(whole_number_at_least(1));
  sub->add_option("--executor", a->executor, "local: processes on this machine; slurm: an sbatch job array, waited for")
      ->check(CLI::IsMember({"local", "slurm"}));
  sub->add_option("--collect", a->collect_dir,
                  "Aggregate the runs in this sweep output folder into sweep.csv and sweep.h5, running nothing");
  sub->add_option("--task", a->task, "Run only this task (0-based; the Slurm job array's tasks use it)")
      ->check(whole_number_at_least(0));
  sub->add_flag("--quiet", a->quiet, "Print only errors");
  sub->callback([a, &exit_code, &command_line] {
    sweep::SweepOptions opt;
    opt.jobs = a->jobs;
    opt.threads = a->threads;
    opt.quiet = a->quiet;
    opt.command_line = command_line;
    opt.pfwheel = self_executable();
    if (!a->collect_dir.empty()) {
      if (!a->sweep_file.empty() || a->task >= 0 || !a->out_dir.empty())
        throw InputError("", "--collect", a->collect_dir, "takes no SWEEP file, --out or --task: only the folder");
      opt.out_dir = a->collect_dir;
      const io::SweepSpec spec = io::load_sweep_file(sweep::manifest_sweep_file(opt.out_dir));
      exit_code = sweep::collect(spec, opt);
      return;
    }
    if (a->sweep_file.empty()) throw CLI::RequiredError("sweep");
    if (!std::filesystem::is_regular_file(a->sweep_file))
      throw InputError(a->sweep_file, "", "", "no such sweep file");
    const io::SweepSpec spec = io::load_sweep_file(a->sweep_file);  // every point checked; nothing written yet
    opt.out_dir = a->out_dir.empty() ? std::filesystem::path("out") / std::filesystem::path(a->sweep_file).stem()
                                     : std::filesystem::path(a->out_dir);
    if (a->task >= 0) {
      if (a->out_dir.empty()) throw InputError("", "--task", std::to_string(a->task), "needs --out");
      exit_code = sweep::run_task(spec, opt, a->task);
    } else if (a->executor == "slurm") {
      exit_code = sweep::run_slurm(spec, opt);
    } else {
      exit_code = sweep::run_local(spec, opt);
    }
  });
}

}  // namespace pfw::cli
