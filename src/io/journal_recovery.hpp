#pragma once
// Bringing a file written through the journalled HDF5 driver
// (io/h5_journal.hpp) to its last committed flush, without HDF5's headers:
// for `pfwheel recover` and the resume.
#include <filesystem>

namespace pfw::io::h5 {

// FILE.journal: where the driver keeps the flush it is committing.
std::filesystem::path journal_path_for(const std::filesystem::path& file);

enum class JournalRecovery {
  nothing_to_do,         // no journal, or an empty one
  replayed,              // a whole journal: the file is now as that flush left it
  discarded_incomplete,  // a journal killed while it was written: the file is as the flush before left it
  in_use,                // a live writer holds the file's lock: its journal is its own (nothing done)
};
// Brings `file` to its last committed flush (above). Throws OutputError,
// naming the file, when a whole journal cannot be applied (the file is not
// writable, or the disk is full); the journal is then kept.
JournalRecovery recover_journal(const std::filesystem::path& file);

}  // namespace pfw::io::h5
