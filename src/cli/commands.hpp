#pragma once
// Each subcommand of `pfwheel` lives in its own cmd_*.cpp and registers itself
// on the top-level CLI11 app. A subcommand reports user errors by throwing
// pfw::InputError (exit 2); its callback sets `exit_code` for anything else.
namespace CLI { class App; }

namespace pfw::cli {

void register_run(CLI::App& app, int& exit_code);
void register_bench(CLI::App& app, int& exit_code);
void register_identify(CLI::App& app, int& exit_code);
void register_diagnose(CLI::App& app, int& exit_code);

}  // namespace pfw::cli
