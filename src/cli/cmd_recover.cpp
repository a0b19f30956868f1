// pfwheel recover PATH
// PATH: a run's output folder (its run.h5.partial) or an HDF5 file a run was
// writing. Brings the file to its last committed flush: a run killed while a
// flush was being applied left that flush in FILE.journal, and HDF5's own
// driver (h5py, ParaView, h5dump) reads the file only after the journal is
// replayed (src/io/h5_journal.hpp, docs/reliability.md). The run is not
// resumed; `pfwheel run --resume OUT` replays the journal too.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <string>

#include "cli/commands.hpp"
#include "common/input_error.hpp"
#include "io/journal_recovery.hpp"

namespace pfw::cli {

void register_recover(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "recover", "Replay the journal of a killed run's HDF5 file (run.h5.partial) so that h5py and ParaView read "
                 "its last flush; the run is not resumed");
  auto path = std::make_shared<std::string>();
  cmd->add_option("path", *path, "A run's output folder (its run.h5.partial) or an HDF5 file a run wrote")->required();
  cmd->callback([path, &exit_code] {
    namespace fs = std::filesystem;
    fs::path file = *path;
    std::error_code ec;
    if (fs::is_directory(file, ec)) file /= "run.h5.partial";
    const fs::path journal = io::h5::journal_path_for(file);
    if (!fs::exists(file, ec) && !fs::exists(journal, ec))
      throw InputError(*path, "", "",
                       fs::is_directory(*path, ec) ? "no run.h5.partial in this folder (a finished run's run.h5 needs "
                                                     "no recovery)"
                                                   : "no such file");
    switch (io::h5::recover_journal(file)) {  // OutputError: the journal is whole but cannot be applied
      case io::h5::JournalRecovery::nothing_to_do:
        std::cout << file.string() << ": no journal to replay; the file is as its last flush left it\n";
        break;
      case io::h5::JournalRecovery::replayed:
        std::cout << file.string() << ": replayed its journal; the file is as its last flush left it\n";
        break;
      case io::h5::JournalRecovery::in_use:
        std::cout << file.string() << ": a running process is writing it; nothing done (its flushes are whole)\n";
        break;
      case io::h5::JournalRecovery::discarded_incomplete:
        std::cout << file.string()
                  << ": dropped a journal that was being written when the run was killed; the file is as the "
                     "flush before left it\n";
        break;
    }
    exit_code = 0;
  });
}

}  // namespace pfw::cli
