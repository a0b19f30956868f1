// pfwheel: discrete-element simulator of a particle-filled wheel.
#include <CLI/CLI.hpp>

#include <iostream>

#include "cli/commands.hpp"
#include "common/input_error.hpp"
#include "common/output_error.hpp"
#include "io/hdf5_library.hpp"
#include "common/shell_quote.hpp"
#include "pfw/version.hpp"
#include "rig/bullet_info.hpp"

namespace pfw::cli {

std::string shell_words(int argc, const char* const* argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) line += (i ? " " : "") + shell_quote(argv[i]);
  return line;
}

}  // namespace pfw::cli

int main(int argc, char** argv) {
  pfw::io::prepare_hdf5_library();
  CLI::App app{"pfwheel: discrete-element simulator of a particle-filled wheel "
               "and its rolling drop test"};
  app.set_version_flag("--version", std::string("pfwheel ") + pfw::kVersion + " (Bullet " +
                                        pfw::rig::bullet_version() + ")");
  app.require_subcommand(1);
  int exit_code = pfw::kExitOk;
  const std::string command_line = pfw::cli::shell_words(argc, argv);
  pfw::cli::register_run(app, exit_code, command_line);
  pfw::cli::register_bench(app, exit_code);
  pfw::cli::register_identify(app, exit_code);
  pfw::cli::register_diagnose(app, exit_code);
  pfw::cli::register_sweep(app, exit_code, command_line);
  pfw::cli::register_extend(app, exit_code, command_line);
  pfw::cli::register_compare(app, exit_code);
  pfw::cli::register_recover(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 gives 0 for --help/--version; any flag error is bad input.
    const int rc = app.exit(e);
    return rc == 0 ? pfw::kExitOk : pfw::kExitBadInput;
  } catch (const pfw::InputError& e) {
    std::cerr << "pfwheel: error: " << e.what() << "\n";
    return pfw::kExitBadInput;
  } catch (const pfw::OutputError& e) {
    std::cerr << "pfwheel: output failed: " << e.what() << "\n";
    return pfw::kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "pfwheel: internal error: " << e.what() << "\n";
    return pfw::kExitFailure;
  }
  return exit_code;
}
