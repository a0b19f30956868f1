#pragma once
// A sweep file (YAML, docs/sweeps.md):
//
//   base: rdt/small.yaml            # relative to the sweep file
//   grid:                           # the full product of these values
//     fill.fill_pct: [80, 90]
//     wheel_test.rpm: [0, 44, 87, 131]
//   points:                         # and/or single points
//     - {fill.fill_pct: 100, gravity_mps2: [0, -1.62, 0]}
//   repeats: 3                      # each point with time.seed = base seed + 0, 1, 2
//   threads_per_point: 1            # OpenMP threads of each point's run
//   slurm: {partition: debug, time_limit: "02:00:00", mem_mb: 2000, extra_args: []}
//
// Key paths are those of `pfwheel run --set`. load_sweep_file checks the
// whole sweep before anything runs: the file's own keys and types, and every
// point's config (the base with the point's values) through the same loader
// as `pfwheel run`, so an unknown key path, a value of the wrong type or a
// base config with errors stops it with an InputError that names the sweep
// file, the grid or point key, the value and the rule.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace pfw::io {

// One run of a sweep: a point (a set of key values) at one repeat.
struct SweepTask {
  int point = 0;                 // 0-based, grid points first (row-major, first key slowest), then points:
  int repeat = 0;                // 0-based
  std::string name;              // its folder under OUT/points/: p0001, or p0001_r2 with repeats
  // The point's values (key path, value as YAML flow text), in the sweep's key order.
  std::vector<std::pair<std::string, std::string>> inputs;
  std::vector<std::string> overrides;  // key.path=value as --set, the seed's last with repeats
  std::uint64_t seed = 0;              // time.seed of this run
};

struct SlurmResources {
  std::string partition;         // empty: the cluster's default partition
  std::string time_limit;        // sbatch --time, e.g. "02:00:00"; empty: the partition's
  std::int64_t mem_mb = 0;       // sbatch --mem per task, MB; 0: the partition's default
  std::vector<std::string> extra_args;  // further sbatch options, e.g. "--qos=long"
};

struct SweepSpec {
  std::filesystem::path file;        // the sweep file as given
  std::string text;                  // its text (stored in sweep.h5)
  std::filesystem::path base_config; // resolved against the sweep file's folder
  bool wheel_test = false;           // the base is a drop test config
  std::vector<std::string> keys;     // every swept key path, in order of first mention
  // Each key's value in the base config's text (flow YAML), for points that
  // do not set it; absent where the base leaves the key to its default.
  std::map<std::string, std::string> base_values;
  int repeats = 1;
  int threads_per_point = 1;
  SlurmResources slurm;
  std::vector<SweepTask> tasks;      // points x repeats, point-major
};

// Reads and checks the sweep file (see above); throws InputError (exit 2).
SweepSpec load_sweep_file(const std::filesystem::path& file);

}  // namespace pfw::io
