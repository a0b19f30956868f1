#include <CLI/CLI.hpp>

#include "cli/commands.hpp"

namespace pfw::cli {
void register_run(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("run", "(not yet implemented)");
  sub->callback([&exit_code] { exit_code = 1; });
}
}  // namespace pfw::cli
