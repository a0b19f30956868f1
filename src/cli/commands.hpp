#pragma once
// Each subcommand of `pfwheel` lives in its own cmd_*.cpp and registers itself
// on the top-level CLI11 app. A subcommand reports user errors by throwing
// pfw::InputError (exit 2); its callback sets `exit_code` for anything else.
#include <string>

namespace CLI { class App; }

namespace pfw::cli {

// command_line: the whole command as given (stored in run.h5), from shell_words.
void register_run(CLI::App& app, int& exit_code, const std::string& command_line);
void register_bench(CLI::App& app, int& exit_code);
void register_identify(CLI::App& app, int& exit_code);
void register_diagnose(CLI::App& app, int& exit_code);
void register_sweep(CLI::App& app, int& exit_code, const std::string& command_line);
void register_compare(CLI::App& app, int& exit_code);
void register_extend(CLI::App& app, int& exit_code, const std::string& command_line);
void register_recover(CLI::App& app, int& exit_code);

// argv as one line a POSIX shell reads back as the same words (shell_quote).
std::string shell_words(int argc, const char* const* argv);

}  // namespace pfw::cli
