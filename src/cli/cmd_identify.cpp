#include <CLI/CLI.hpp>

#include "cli/commands.hpp"

namespace pfw::cli {
void register_identify(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("identify", "(not yet implemented)");
  sub->callback([&exit_code] { exit_code = 1; });
}
}  // namespace pfw::cli
