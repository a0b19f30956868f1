#pragma once
// Write-then-rename: an output file appears whole or not at all, so a run that
// is killed or refused never leaves a half-written result behind.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "common/output_error.hpp"

namespace pfw {

// Temporary sibling of `final_path` (same directory, so rename is atomic).
inline std::filesystem::path temp_path_for(const std::filesystem::path& final_path) {
  // Built by appending: GCC 12's -Wrestrict misfires on "literal" + std::string&&
  // at -O2 (GCC bug 105329), which -Werror turns into a build failure.
  std::string name = ".";
  name += final_path.filename().string();
  name += ".partial";
  return final_path.parent_path() / name;
}

// Publishes a finished temporary file under its final name.
inline void publish(const std::filesystem::path& tmp, const std::filesystem::path& final_path) {
  std::filesystem::rename(tmp, final_path);
}

// Makes a rename in `file`'s folder durable: the folder's entry reaches the
// disk (a crash after the rename then finds the new file under its name).
inline void sync_folder_of(const std::filesystem::path& file) {
  const std::filesystem::path dir = file.parent_path().empty() ? std::filesystem::path(".") : file.parent_path();
  if (const int fd = ::open(dir.c_str(), O_RDONLY | O_CLOEXEC); fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

// Replaces `final_path` with the finished file `tmp` so that a crash at any
// moment leaves one or the other whole: tmp's data on disk first, then the
// rename, then the folder's entry.
inline void publish_durably(const std::filesystem::path& tmp, const std::filesystem::path& final_path) {
  const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    const std::string why = std::strerror(errno);
    if (fd >= 0) ::close(fd);
    throw OutputError("cannot flush " + tmp.string() + " to disk: " + why);
  }
  ::close(fd);
  publish(tmp, final_path);
  sync_folder_of(final_path);
}

// Writes a whole text file atomically.
inline void write_text_atomic(const std::filesystem::path& final_path, const std::string& text) {
  const auto tmp = temp_path_for(final_path);
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw OutputError("cannot open " + tmp.string() + " for writing");
    f << text;
    if (!f.flush()) {
      f.close();
      std::filesystem::remove(tmp);
      throw OutputError("cannot write " + tmp.string() + " (the disk may be full)");
    }
  }
  publish(tmp, final_path);
}

}  // namespace pfw
