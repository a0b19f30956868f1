#pragma once
// An HDF5 file driver whose flushes are atomic, for the files a run writes
// while it runs (run.h5.partial). HDF5 1.10 has no journal: a flush writes
// the superblock, object headers and chunk indexes in place, one write after
// another, and a kill -9 (or a full disk) between two of them leaves a file
// that no longer opens, or names objects whose headers never reached the
// disk. Worse, the space HDF5 frees between flushes (an object header that
// moved) can take new raw data while the last flush's metadata still points
// at it.
//
// This driver keeps every write between two flushes in memory, in pages of
// kJournalPageBytes. A flush (H5Fflush, or the close) commits them:
//   1. writes them to the journal beside the file (FILE.journal), with their
//      count, the file's new size and a checksum, and syncs it;
//   2. writes them into the file and syncs it;
//   3. empties the journal.
// A kill -9 or a power loss at any moment leaves the file as one flush or the
// next left it: recover_journal, which every open through the driver calls,
// replays a whole journal (one killed in step 2) and drops one that is not
// whole (killed in step 1). Replaying twice gives the same file.
//
// The files are plain HDF5 files: h5py, ParaView and h5dump read them with
// HDF5's own driver. Only a file killed in step 2 needs its journal replayed
// first (`pfwheel recover OUT` or `pfwheel run --resume OUT` does;
// docs/reliability.md).
#include <hdf5.h>
#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <string>

#include "io/journal_recovery.hpp"

namespace pfw::io::h5 {

inline constexpr std::size_t kJournalPageBytes = 4096;

// Sets the file access list `fapl` to the journalled driver.
void set_journal_driver(hid_t fapl);

// The failure of the last close through the driver whose commit did not go
// through ("FILE: reason"), or "" when none; cleared by the call. A close
// cannot fail in HDF5 1.10 without crashing the exit, so it reports here: a
// writer that closes a finished file checks before it publishes it.
std::string take_close_failure();

namespace testing {
// The system calls through which the driver changes files on disk. A test
// replaces them to stop the disk at a chosen byte, as a kill -9 would, and
// then looks at what is left (tests/io/test_h5_journal.cpp).
struct DiskCalls {
  ssize_t (*pwrite)(int fd, const void* data, std::size_t bytes, off_t offset);
  int (*ftruncate)(int fd, off_t bytes);
  int (*fsync)(int fd);
  int (*unlink)(const char* path);
};
void set_disk_calls(const DiskCalls& calls);
void reset_disk_calls();  // the POSIX ones
}  // namespace testing

}  // namespace pfw::io::h5
