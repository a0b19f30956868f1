#pragma once
// Checkpoint files: a run's whole state on disk, so that `pfwheel run
// --resume OUT` goes on from it bit for bit (and a drop ensemble starts each
// drop from one saved spun-up state). One file per run folder,
// OUT/checkpoint.pfwstate, replaced atomically (written beside, flushed to
// disk, renamed): a kill at any moment leaves the previous checkpoint or the
// new one, never a mix. The file: a magic line, a format number, the fields
// of state_archive.hpp and a 64-bit FNV-1a checksum of them.
//
// A checkpoint holds the config text it was made with and the code version
// that made it; it is for the same pfwheel build (the state is raw memory).
#include <cstdint>
#include <filesystem>
#include <string>

namespace pfw::io {

struct Checkpoint {
  std::string kind;          // "scene" or "drop"
  std::string code_version;  // pfw::kVersion of the build that wrote it
  std::string config_file;   // as given to the run (messages, relative paths)
  std::string config_text;   // the effective config (overrides applied)
  std::int64_t step = 0;
  double time_s = 0;
  std::string writer_state;  // RunWriter::save_state
  std::string loop_state;    // the run loop's counters
  std::string run_state;     // the run's (Simulation, RollingDrop, ...)
};

inline constexpr const char* kCheckpointFileName = "checkpoint.pfwstate";

// Writes atomically (see above). Throws std::runtime_error naming the file on
// a write fault (a full disk): the previous checkpoint is then left as it was.
void write_checkpoint(const std::filesystem::path& file, const Checkpoint& c);
// Reads and checks one. Throws InputError (exit 2) naming the file when it
// is missing, damaged (checksum), of another format or of another build.
Checkpoint read_checkpoint(const std::filesystem::path& file);
// Its kind, code version, step and time only, from the file's first bytes
// (unchecked: read_checkpoint checks it all when the run loads it).
Checkpoint peek_checkpoint(const std::filesystem::path& file);

}  // namespace pfw::io
