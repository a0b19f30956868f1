#include "io/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <type_traits>

#include "common/atomic_file.hpp"
#include "common/fnv1a.hpp"
#include "common/input_error.hpp"
#include "common/state_archive.hpp"
#include "pfw/version.hpp"

namespace pfw::io {

namespace {

constexpr char kMagic[] = "pfwheel checkpoint\n";
constexpr std::uint32_t kFormat = 1;


// A reader of the head only (peek_checkpoint) stops after the first fields.
struct HeadReader : state::Reader {
  using state::Reader::Reader;
};
template <class Archive>
bool ar_stops_after_head(Archive&) { return std::is_same_v<Archive, HeadReader>; }

template <class Archive, class C>
void checkpoint_fields(Archive& ar, C& c) {
  ar.field("kind", c.kind);  // these four first: peek_checkpoint reads them alone
  ar.field("code_version", c.code_version);
  ar.field("step", c.step);
  ar.field("time_s", c.time_s);
  if (ar_stops_after_head(ar)) return;
  ar.field("config_file", c.config_file);
  ar.field("config_text", c.config_text);
  ar.field("writer_state", c.writer_state);
  ar.field("loop_state", c.loop_state);
  ar.field("run_state", c.run_state);
}

// Writes all of `data` to fd, or throws with errno's reason.
void write_all(int fd, const std::string& data, const std::filesystem::path& file) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw OutputError("cannot write the checkpoint " + file.string() + ": " + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace

void write_checkpoint(const std::filesystem::path& file, const Checkpoint& c) {
  state::Writer w;
  checkpoint_fields(w, c);
  std::string head(kMagic);
  head.append(reinterpret_cast<const char*>(&kFormat), sizeof kFormat);
  const std::uint64_t sum = fnv1a64(w.bytes());
  const std::string tail(reinterpret_cast<const char*>(&sum), sizeof sum);

  const std::filesystem::path tmp = temp_path_for(file);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputError("cannot create the checkpoint " + tmp.string() + ": " + std::strerror(errno));
  try {
    write_all(fd, head, tmp);  // in pieces: the body is not copied
    write_all(fd, w.bytes(), tmp);
    write_all(fd, tail, tmp);
    // On disk before the rename: a crash after it must find the new data.
    if (::fsync(fd) != 0)
      throw OutputError("cannot flush the checkpoint " + tmp.string() + ": " + std::strerror(errno));
  } catch (...) {
    ::close(fd);
    std::filesystem::remove(tmp);
    throw;
  }
  ::close(fd);
  publish(tmp, file);
  sync_folder_of(file);  // the rename itself reaches the disk with the folder's entry
}

Checkpoint peek_checkpoint(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string data(4096, '\0');
  in.read(data.data(), static_cast<std::streamsize>(data.size()));
  data.resize(static_cast<std::size_t>(in.gcount()));
  const std::size_t head = sizeof kMagic - 1 + sizeof kFormat;
  if (!in.good() && data.size() < head) return read_checkpoint(file);  // small or missing: the full checks
  Checkpoint c;
  try {
    if (data.compare(0, sizeof kMagic - 1, kMagic) != 0) return read_checkpoint(file);
    HeadReader r(std::string_view(data).substr(head), file.string());
    checkpoint_fields(r, c);
  } catch (const state::MismatchError&) {
    return read_checkpoint(file);  // the full read names what is wrong
  }
  return c;
}

Checkpoint read_checkpoint(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(name, "", "", "no checkpoint here (a run writes one every output.checkpoint_every_s "
                                          "and when stopped by SIGINT/SIGTERM)");
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t head = sizeof kMagic - 1 + sizeof kFormat;
  if (data.size() < head + 8 || data.compare(0, sizeof kMagic - 1, kMagic) != 0)
    throw InputError(name, "", "", "not a pfwheel checkpoint");
  std::uint32_t format = 0;
  std::memcpy(&format, data.data() + sizeof kMagic - 1, sizeof format);
  if (format != kFormat)
    throw InputError(name, "format", std::to_string(format),
                     "this pfwheel reads checkpoint format " + std::to_string(kFormat));
  const std::string_view body = std::string_view(data).substr(head, data.size() - head - 8);
  std::uint64_t sum = 0;
  std::memcpy(&sum, data.data() + data.size() - 8, sizeof sum);
  if (sum != fnv1a64(body)) throw InputError(name, "checksum", "", "the checkpoint is damaged (its checksum fails)");
  Checkpoint c;
  try {
    state::Reader r(body, name);
    checkpoint_fields(r, c);
    if (!r.at_end()) throw state::MismatchError(name + ": data after the last field");
  } catch (const state::MismatchError& e) {
    throw InputError(name, "", "", std::string("unreadable checkpoint: ") + e.what());
  }
  if (c.code_version != kVersion)
    throw InputError(name, "code_version", c.code_version,
                     std::string("the checkpoint was written by another pfwheel build; this one is ") + kVersion +
                         " (a resumed run is only bit for bit the same on the build that began it)");
  return c;
}

}  // namespace pfw::io
