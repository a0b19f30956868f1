// pfwheel diagnose: placeholder until the diagnosis stage (issue 5) lands.
#include <CLI/CLI.hpp>

#include <iostream>

#include "cli/commands.hpp"
#include "common/input_error.hpp"

namespace pfw::cli {
void register_diagnose(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("diagnose", "Diagnose drop records against the LSDOF model (not implemented yet)");
  sub->allow_extras();
  sub->callback([&exit_code] {
    std::cerr << "pfwheel diagnose: not implemented yet (issue 5)\n";
    exit_code = kExitFailure;
  });
}
}  // namespace pfw::cli
