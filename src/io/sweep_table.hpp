#pragma once
// A sweep's aggregate, one row per run: OUT/sweep.csv and OUT/sweep.h5
// (docs/sweeps.md). Both are written whole or not at all (temp + rename).
#include <filesystem>
#include <string>
#include <vector>

namespace pfw::io {

// One column: numbers (NaN where a row has none) or texts.
struct SweepColumn {
  std::string name;   // units in the name's suffix (wall_s, k_N_per_m)
  std::string units;  // the same, as the HDF5 `units` attribute ("1" for pure numbers, "" for texts)
  std::string doc;    // one line: what it is (the HDF5 `description` attribute)
  bool numeric = true;
  std::vector<double> numbers;
  std::vector<std::string> texts;
};

struct SweepTableInfo {
  std::string sweep_file;
  std::string sweep_text;
  std::string base_config;
  std::string base_config_text;
  std::string code_version;
  std::string command_line;
};

// CSV: a header row of column names, numbers in shortest round-trip form
// (empty where NaN), texts quoted where they need it (RFC 4180).
// HDF5: /points/<column> datasets (float64 or UTF-8 strings) with units and
// description attributes; the root's attributes hold the SweepTableInfo.
void write_sweep_table(const std::filesystem::path& out_dir, const std::vector<SweepColumn>& columns,
                       const SweepTableInfo& info);

}  // namespace pfw::io
