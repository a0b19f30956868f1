#pragma once
// Runs a sweep (io::SweepSpec) as ordinary `pfwheel run` processes, one per
// task, each in OUT/points/<task>/, and aggregates them into OUT/sweep.csv
// and OUT/sweep.h5 (docs/sweeps.md).
//
// One mechanism for restarts: a task is done when its folder holds the
// completed summary of the same overrides and build; a task killed midway
// left a checkpoint and goes on with `pfwheel run --resume`; a failed task is
// run again. So the same command again reruns only what is not done, and the
// aggregate comes out as an uninterrupted sweep's (the runs are bit for bit
// the same, docs/reliability.md), but for the wall times.
//
// Executors: local (--jobs N processes at a time on this machine) and slurm
// (an sbatch job array, one array task per unfinished task, each running
// `pfwheel sweep SWEEP --out OUT --task I`).
#include <filesystem>
#include <string>

#include "io/sweep_file.hpp"

namespace pfw::sweep {

struct SweepOptions {
  std::filesystem::path out_dir;
  int jobs = 1;                  // local: runs at a time
  int threads = 0;               // per run; 0: the sweep file's threads_per_point
  bool quiet = false;
  std::string command_line;      // stored in sweep.h5
  std::filesystem::path pfwheel; // the executable the runs are started with (this one)
};

// Exit statuses: 0 every task completed; 1 (kExitFailure) some failed (the
// others done, each failure in sweep.csv); 130 stopped by SIGINT/SIGTERM
// (the runs checkpointed, the aggregate holds what finished).
int run_local(const io::SweepSpec& spec, const SweepOptions& opt);
int run_slurm(const io::SweepSpec& spec, const SweepOptions& opt);
// One task, by its 0-based index (a Slurm array task).
int run_task(const io::SweepSpec& spec, const SweepOptions& opt, int task_index);
// Aggregates what is there (pfwheel sweep --collect OUT).
int collect(const io::SweepSpec& spec, const SweepOptions& opt);

// The sweep file that OUT's sweep was started with (OUT/sweep_manifest.json),
// for --collect.
std::filesystem::path manifest_sweep_file(const std::filesystem::path& out_dir);

}  // namespace pfw::sweep
