#pragma once
// Checks shared by the subcommands' options, with one-line messages that
// name the rule (CLI11's numeric ranges print the double's full range).
#include <CLI/CLI.hpp>

#include <cmath>
#include <filesystem>
#include <string>

#include "common/input_error.hpp"
#include "io/child_call.hpp"

namespace pfw::cli {

// A whole number >= min (counts: threads, steps).
inline CLI::Validator whole_number_at_least(long long min) {
  return CLI::Validator(
      [min](std::string& s) -> std::string {
        std::size_t used = 0;
        long long v = 0;
        try {
          v = std::stoll(s, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != s.size() || s.empty() || v < min) return "must be a whole number >= " + std::to_string(min);
        return {};
      },
      "INT>=" + std::to_string(min));
}

// A finite number > 0 (durations, limits).
inline CLI::Validator positive_number() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        std::size_t used = 0;
        double v = 0;
        try {
          v = std::stod(s, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != s.size() || s.empty() || !(v > 0) || !std::isfinite(v)) return "must be a finite number > 0";
        return {};
      },
      "NUMBER>0");
}

// How long reading one HDF5 record may take (it is read in a child
// process: io/record_h5.hpp read_record_guarded).
inline void add_record_timeout_option(CLI::App* sub, io::ChildLimits& limits) {
  sub->add_option("--record-timeout-s", limits.timeout_s,
                  "wall-clock limit on reading one HDF5 record, s (default 60): a damaged file that hangs "
                  "libhdf5 is then reported as such")
      ->check(positive_number());
}

// The config file named on the command line exists; checked once the whole
// command line is read, so a misspelt option is reported as such first.
inline void require_config_file(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "", "", "no such config file");
}

// The measured table in the source tree the binary was built from (compare
// and extend's default).
inline std::string default_measured_table() {
#ifdef PFW_SOURCE_DIR
  return std::string(PFW_SOURCE_DIR) + "/configs/measured/rdt_parameters.csv";
#else
  return "configs/measured/rdt_parameters.csv";
#endif
}

// This executable (/proc/self/exe), which sweeps start their runs with.
inline std::filesystem::path self_executable() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the pfwheel executable (/proc/self/exe)");
  return p;
}

}  // namespace pfw::cli
