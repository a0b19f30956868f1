#pragma once
// `pfwheel run` on a rolling drop test config (top-level key `wheel_test`).
#include <string>
#include <vector>

namespace pfw::cli {

// Runs the test; returns the exit status (0 done, 130 interrupted, 3 spheres
// escaped, 1 the wheel never landed). Bad input throws InputError first.
int run_drop_test(const std::string& config, const std::vector<std::string>& overrides, const std::string& out_dir,
                  int threads, bool quiet, const std::string& command_line);

}  // namespace pfw::cli
