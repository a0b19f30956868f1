#include "io/h5_journal.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <map>
#include <mutex>
#include <new>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/atomic_file.hpp"
#include "common/fnv1a.hpp"
#include "common/output_error.hpp"

namespace pfw::io::h5 {

namespace {

constexpr std::uint64_t kPage = kJournalPageBytes;

// The journal: a header of five 8-byte fields (magic, page bytes, page
// count, the file's bytes kept from before the flush, the file's size after
// it), then per page its index and its bytes, then the FNV-1a checksum of
// all that and the end magic. Integers little-endian (the machines pfwheel
// runs on; a journal never leaves the machine that wrote it).
constexpr char kMagic[8] = {'P', 'F', 'W', 'J', 'R', 'N', 'L', '1'};
constexpr char kEndMagic[8] = {'P', 'F', 'W', 'J', 'E', 'N', 'D', '1'};
constexpr std::uint64_t kHeaderBytes = 40, kTrailerBytes = 16, kEntryBytes = 8 + kPage;

testing::DiskCalls posix_calls() { return {::pwrite, ::ftruncate, ::fdatasync, ::unlink}; }
testing::DiskCalls g_disk = posix_calls();

std::uint64_t fnv1a(const unsigned char* p, std::size_t n) {
  return fnv1a64(std::string_view(reinterpret_cast<const char*>(p), n));
}
void put_u64(std::vector<unsigned char>& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<unsigned char>(v >> (8 * i)));
}
std::uint64_t get_u64(const unsigned char* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

bool write_all(int fd, const unsigned char* p, std::uint64_t n, std::uint64_t at) {
  while (n > 0) {
    const ssize_t k = g_disk.pwrite(fd, p, static_cast<std::size_t>(std::min<std::uint64_t>(n, 1u << 30)),
                                    static_cast<off_t>(at));
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) {
      if (k == 0) errno = EIO;
      return false;
    }
    p += k, n -= static_cast<std::uint64_t>(k), at += static_cast<std::uint64_t>(k);
  }
  return true;
}
// Reads [at, at + n) of the file; bytes past `valid` (its end, or where a
// pending truncation cut it) read as zeros.
bool read_disk(int fd, unsigned char* p, std::uint64_t n, std::uint64_t at, std::uint64_t valid) {
  const std::uint64_t have = at >= valid ? 0 : std::min(n, valid - at);
  std::uint64_t done = 0;
  while (done < have) {
    const ssize_t k = ::pread(fd, p + done, static_cast<std::size_t>(have - done), static_cast<off_t>(at + done));
    if (k < 0 && errno == EINTR) continue;
    if (k < 0) return false;
    if (k == 0) break;  // the file is shorter than it was: the rest reads as zeros
    done += static_cast<std::uint64_t>(k);
  }
  if (n > done) std::memset(p + done, 0, static_cast<std::size_t>(n - done));
  return true;
}

// The driver's errors go on HDF5's error stack in the form that its own POSIX
// driver uses, so that h5_system_reason finds "No space left on device".
herr_t push_error(const char* func, hid_t minor, const std::string& what, int err) {
  H5Epush2(H5E_DEFAULT, __FILE__, func, __LINE__, H5E_ERR_CLS, H5E_VFL, minor,
           "%s, errno = %d, error message = '%s'", what.c_str(), err, std::strerror(err));
  return -1;
}

// One flush's pages, and what it does to the file's size.
struct Commit {
  std::map<std::uint64_t, std::vector<unsigned char>> pages;  // page index -> kPage bytes
  std::uint64_t kept_bytes = 0;  // the file's bytes from before the flush that stay (below any truncation)
  std::uint64_t size_bytes = 0;  // the file's size after the flush
};

// Writes a commit's pages into the file and gives it its size; syncs it.
// Done twice it gives the same file: every byte at or past kept_bytes is a
// page's or zero.
bool apply(int fd, const Commit& c, std::uint64_t disk_bytes) {
  if (c.kept_bytes < disk_bytes && g_disk.ftruncate(fd, static_cast<off_t>(c.kept_bytes)) != 0) return false;
  // Runs of consecutive pages go in one write.
  std::vector<unsigned char> run;
  std::uint64_t run_first = 0, run_next = 0;
  const auto flush_run = [&] { return run.empty() || write_all(fd, run.data(), run.size(), run_first * kPage); };
  for (const auto& [index, bytes] : c.pages) {
    if (run.empty() || index != run_next || run.size() >= (8u << 20)) {
      if (!flush_run()) return false;
      run.clear();
      run_first = index;
    }
    run.insert(run.end(), bytes.begin(), bytes.end());
    run_next = index + 1;
  }
  if (!flush_run()) return false;
  if (g_disk.ftruncate(fd, static_cast<off_t>(c.size_bytes)) != 0) return false;
  return g_disk.fsync(fd) == 0;
}

std::vector<unsigned char> encode(const Commit& c) {
  std::vector<unsigned char> out;
  out.reserve(kHeaderBytes + c.pages.size() * kEntryBytes + kTrailerBytes);
  out.insert(out.end(), kMagic, kMagic + 8);
  put_u64(out, kPage);
  put_u64(out, c.pages.size());
  put_u64(out, c.kept_bytes);
  put_u64(out, c.size_bytes);
  for (const auto& [index, bytes] : c.pages) {
    put_u64(out, index);
    out.insert(out.end(), bytes.begin(), bytes.end());
  }
  put_u64(out, fnv1a(out.data(), out.size()));
  out.insert(out.end(), kEndMagic, kEndMagic + 8);
  return out;
}

// A journal's commit, or false when it is not whole (a kill while it was
// written, or bytes of an older journal left past a shorter one's end).
bool decode(const std::vector<unsigned char>& j, Commit& c) {
  if (j.size() < kHeaderBytes + kTrailerBytes || std::memcmp(j.data(), kMagic, 8) != 0) return false;
  if (get_u64(j.data() + 8) != kPage) return false;
  const std::uint64_t count = get_u64(j.data() + 16);
  if (count > (j.size() - kHeaderBytes - kTrailerBytes) / kEntryBytes) return false;
  const std::uint64_t body = kHeaderBytes + count * kEntryBytes;
  if (j.size() != body + kTrailerBytes) return false;
  if (get_u64(j.data() + body) != fnv1a(j.data(), body) || std::memcmp(j.data() + body + 8, kEndMagic, 8) != 0)
    return false;
  c.kept_bytes = get_u64(j.data() + 24);
  c.size_bytes = get_u64(j.data() + 32);
  for (std::uint64_t k = 0; k < count; ++k) {
    const unsigned char* e = j.data() + kHeaderBytes + k * kEntryBytes;
    c.pages[get_u64(e)].assign(e + 8, e + kEntryBytes);
  }
  return true;
}

// The driver's file: HDF5 sees `pub` (it must come first), the rest is ours.
struct JournalFile {
  H5FD_t pub{};
  int fd = -1, journal_fd = -1;  // journal_fd: -1 when opened read-only
  std::string name, journal_name;
  dev_t device{};
  ino_t inode{};
  haddr_t eoa = 0;
  std::uint64_t disk_bytes = 0;  // the file's size on disk (as the last commit left it)
  Commit pending;                // pending.size_bytes: the file's size as HDF5 sees it
  // The journal is this writer's to remove at the close: it held the file's
  // lock, or committed (HDF5's file locking turned off).
  bool owns_journal = false;
  // A commit failed (a full disk): nothing more goes to the disk, since a new
  // journal written over a whole one whose pages were half applied would
  // lose the only copy of them. The next open replays or drops the journal.
  bool failed = false;
};
JournalFile* as_file(H5FD_t* f) { return reinterpret_cast<JournalFile*>(f); }
const JournalFile* as_file(const H5FD_t* f) { return reinterpret_cast<const JournalFile*>(f); }

// Reads [at, at + n) as HDF5 last wrote it: pending pages, else the disk.
bool read_current(const JournalFile& f, unsigned char* out, std::uint64_t n, std::uint64_t at) {
  const std::uint64_t end = at + n;
  while (at < end) {
    const std::uint64_t page = at / kPage, in = at % kPage;
    const auto it = f.pending.pages.find(page);
    std::uint64_t k;
    if (it != f.pending.pages.end()) {
      k = std::min(kPage - in, end - at);
      std::memcpy(out, it->second.data() + in, static_cast<std::size_t>(k));
    } else {  // up to the next pending page, from the disk in one read
      const auto next = f.pending.pages.upper_bound(page);
      const std::uint64_t stop = next == f.pending.pages.end() ? end : std::min(end, next->first * kPage);
      k = stop - at;
      if (!read_disk(f.fd, out, k, at, std::min(f.pending.kept_bytes, f.disk_bytes))) return false;
    }
    out += k, at += k;
  }
  return true;
}

// Brings the file to its size `bytes` (HDF5's truncate, which may also grow it).
void resize(JournalFile& f, std::uint64_t bytes) {
  Commit& c = f.pending;
  if (bytes < c.size_bytes) {
    c.pages.erase(c.pages.lower_bound((bytes + kPage - 1) / kPage), c.pages.end());
    if (const auto it = c.pages.find(bytes / kPage); it != c.pages.end())
      std::fill(it->second.begin() + static_cast<std::ptrdiff_t>(bytes % kPage), it->second.end(), 0);
    c.kept_bytes = std::min(c.kept_bytes, bytes);
  }
  c.size_bytes = bytes;
}

bool commit(JournalFile& f) {
  Commit& c = f.pending;
  if (c.pages.empty() && c.size_bytes == f.disk_bytes && c.kept_bytes >= f.disk_bytes) return true;
  if (f.failed) {
    errno = EIO;
    return false;
  }
  f.failed = true;  // until this commit is through
  const std::vector<unsigned char> j = encode(c);
  if (!write_all(f.journal_fd, j.data(), j.size(), 0) || g_disk.fsync(f.journal_fd) != 0) return false;
  if (!apply(f.fd, c, f.disk_bytes)) return false;
  // Emptied, not synced: a journal that comes back after a power loss
  // replays onto the file it was applied to, which changes nothing.
  if (g_disk.ftruncate(f.journal_fd, 0) != 0) return false;
  f.failed = false;
  f.disk_bytes = c.size_bytes;
  f.owns_journal = true;
  c.pages.clear();
  c.kept_bytes = c.size_bytes;
  return true;
}

// flock's answer where the file system has no locks: go on without them.
bool no_locks_here(int err) { return err == ENOSYS || err == EOPNOTSUPP; }

// ---- the driver's callbacks (HDF5 1.10's H5FD_class_t) ----

H5FD_t* drv_open(const char* name, unsigned flags, hid_t, haddr_t) {
  const bool rw = (flags & H5F_ACC_RDWR) != 0;
  const bool fresh = (flags & H5F_ACC_TRUNC) != 0;
  const std::string journal = journal_path_for(name).string();
  try {
    // A new file has no flush to go back to; any other comes back to its last.
    if (fresh) {
      if (g_disk.unlink(journal.c_str()) != 0 && errno != ENOENT) {
        push_error(__func__, H5E_CANTOPENFILE, "cannot remove the stale journal " + journal, errno);
        return nullptr;
      }
    } else {
      recover_journal(name);
    }
  } catch (const std::exception& e) {
    push_error(__func__, H5E_CANTOPENFILE, e.what(), errno ? errno : EIO);
    return nullptr;
  }
  int o = (rw ? O_RDWR : O_RDONLY) | O_CLOEXEC;
  if (fresh) o |= O_TRUNC;
  if (flags & H5F_ACC_CREAT) o |= O_CREAT;
  if (flags & H5F_ACC_EXCL) o |= O_EXCL;
  const int fd = ::open(name, o, 0666);
  if (fd < 0) {
    push_error(__func__, H5E_CANTOPENFILE, std::string("unable to open file: name = '") + name + "'", errno);
    return nullptr;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    push_error(__func__, H5E_CANTOPENFILE, std::string("unable to fstat file ") + name, err);
    return nullptr;
  }
  int jfd = -1;
  if (rw) {
    // Not truncated: a second writer of the same file (a run started twice
    // on one --out) gets here before HDF5's lock stops it, and must leave
    // the first's journal as it is (drv_close).
    jfd = ::open(journal.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (jfd < 0) {
      const int err = errno;
      ::close(fd);
      push_error(__func__, H5E_CANTOPENFILE, "unable to create the journal " + journal, err);
      return nullptr;
    }
    sync_folder_of(journal);  // the journal's name must survive a power loss with its bytes
  }
  auto* f = new (std::nothrow) JournalFile;
  if (!f) {
    ::close(fd);
    if (jfd >= 0) ::close(jfd);
    push_error(__func__, H5E_CANTALLOC, "unable to allocate the file", ENOMEM);
    return nullptr;
  }
  f->fd = fd, f->journal_fd = jfd;
  f->name = name, f->journal_name = journal;
  f->device = st.st_dev, f->inode = st.st_ino;
  f->disk_bytes = static_cast<std::uint64_t>(st.st_size);
  f->pending.kept_bytes = f->pending.size_bytes = f->disk_bytes;
  return &f->pub;
}

std::mutex g_close_failure_mutex;
std::string g_close_failure;  // take_close_failure's
void record_close_failure(const JournalFile& f, const std::string& failure) {
  const std::lock_guard<std::mutex> lock(g_close_failure_mutex);
  if (g_close_failure.empty()) g_close_failure = f.name + ": " + failure;
}

// Always closes and says yes: any error inside H5Fclose makes HDF5 1.10 keep
// the file's identifier with the file freed, and close it again at exit,
// which crashes. A commit that fails here leaves the file as its last flush
// left it (or a whole journal); the failure goes to take_close_failure.
herr_t drv_close(H5FD_t* file) {
  JournalFile* f = as_file(file);
  if (f->journal_fd >= 0) {
    std::string failure;
    const bool failed_before = f->failed;
    if (!commit(*f))
      failure = failed_before ? std::string("an earlier flush failed, so the close wrote nothing (the journal is "
                                            "replayed or dropped at the next open)")
                              : std::string("the close's commit failed: ") + std::strerror(errno);
    else if (f->owns_journal && g_disk.unlink(f->journal_name.c_str()) != 0 && errno != ENOENT)
      failure = "cannot remove the journal " + f->journal_name + ": " + std::strerror(errno);
    ::close(f->journal_fd);
    if (!failure.empty()) record_close_failure(*f, failure);
  }
  ::close(f->fd);
  delete f;
  return 0;
}

int drv_cmp(const H5FD_t* a, const H5FD_t* b) {
  const JournalFile *x = as_file(a), *y = as_file(b);
  if (x->device != y->device) return x->device < y->device ? -1 : 1;
  if (x->inode != y->inode) return x->inode < y->inode ? -1 : 1;
  return 0;
}

herr_t drv_query(const H5FD_t*, unsigned long* flags) {
  // As HDF5's POSIX driver, less the POSIX-compatible handle (the file on
  // disk lags HDF5's writes until a flush) and SWMR.
  if (flags)
    *flags = H5FD_FEAT_AGGREGATE_METADATA | H5FD_FEAT_ACCUMULATE_METADATA | H5FD_FEAT_DATA_SIEVE |
             H5FD_FEAT_AGGREGATE_SMALLDATA | H5FD_FEAT_DEFAULT_VFD_COMPATIBLE;
  return 0;
}

haddr_t drv_get_eoa(const H5FD_t* file, H5FD_mem_t) { return as_file(file)->eoa; }
herr_t drv_set_eoa(H5FD_t* file, H5FD_mem_t, haddr_t addr) {
  as_file(file)->eoa = addr;
  return 0;
}
haddr_t drv_get_eof(const H5FD_t* file, H5FD_mem_t) { return as_file(file)->pending.size_bytes; }

herr_t drv_get_handle(H5FD_t* file, hid_t, void** handle) {
  if (!handle) return push_error(__func__, H5E_BADVALUE, "no handle pointer", EINVAL);
  *handle = &as_file(file)->fd;
  return 0;
}

herr_t drv_read(H5FD_t* file, H5FD_mem_t, hid_t, haddr_t addr, size_t size, void* buf) {
  const JournalFile* f = as_file(file);
  if (!read_current(*f, static_cast<unsigned char*>(buf), size, addr))
    return push_error(__func__, H5E_READERROR, "file read failed: file = '" + f->name + "'", errno);
  return 0;
}

herr_t drv_write(H5FD_t* file, H5FD_mem_t, hid_t, haddr_t addr, size_t size, const void* buf) {
  JournalFile* f = as_file(file);
  if (f->journal_fd < 0) return push_error(__func__, H5E_WRITEERROR, "file opened read-only: " + f->name, EBADF);
  const auto* in = static_cast<const unsigned char*>(buf);
  const std::uint64_t end = addr + size;
  try {
    for (std::uint64_t at = addr; at < end;) {
      const std::uint64_t page = at / kPage, off = at % kPage, k = std::min(kPage - off, end - at);
      auto it = f->pending.pages.find(page);
      if (it == f->pending.pages.end()) {
        std::vector<unsigned char> bytes(kPage);
        if (k < kPage && !read_current(*f, bytes.data(), kPage, page * kPage))
          return push_error(__func__, H5E_WRITEERROR, "file read failed: file = '" + f->name + "'", errno);
        it = f->pending.pages.emplace(page, std::move(bytes)).first;
      }
      std::memcpy(it->second.data() + off, in, static_cast<std::size_t>(k));
      in += k, at += k;
    }
  } catch (const std::bad_alloc&) {
    return push_error(__func__, H5E_WRITEERROR, "out of memory for the pending writes of " + f->name, ENOMEM);
  }
  f->pending.size_bytes = std::max(f->pending.size_bytes, end);
  return 0;
}

void record_close_failure(const JournalFile& f, const std::string& failure);

// A flush of the close (closing) that fails says yes, as drv_close does.
herr_t drv_flush(H5FD_t* file, hid_t, hbool_t closing) {
  JournalFile* f = as_file(file);
  const bool failed_before = f->failed;
  if (f->journal_fd < 0 || commit(*f)) return 0;
  const std::string why = failed_before ? "a flush of " + f->name + " failed before, so nothing more is written to it"
                                        : "unable to commit the flush of " + f->name;
  if (closing) {
    record_close_failure(*f, why + ": " + std::strerror(errno));
    return 0;
  }
  return push_error(__func__, H5E_WRITEERROR, why, errno);
}

herr_t drv_truncate(H5FD_t* file, hid_t, hbool_t) {
  JournalFile* f = as_file(file);
  if (f->journal_fd >= 0 && f->eoa != f->pending.size_bytes) resize(*f, f->eoa);
  return 0;
}

herr_t drv_lock(H5FD_t* file, hbool_t rw) {
  JournalFile* f = as_file(file);
  if (::flock(f->fd, (rw ? LOCK_EX : LOCK_SH) | LOCK_NB) != 0 && !no_locks_here(errno))
    return push_error(__func__, H5E_CANTLOCKFILE, "unable to lock file " + f->name, errno);
  if (rw) f->owns_journal = true;
  return 0;
}
herr_t drv_unlock(H5FD_t* file) {
  if (::flock(as_file(file)->fd, LOCK_UN) != 0 && !no_locks_here(errno))
    return push_error(__func__, H5E_CANTUNLOCKFILE, "unable to unlock file " + as_file(file)->name, errno);
  return 0;
}

const H5FD_class_t kDriver = {
    "pfw_journal",
    static_cast<haddr_t>((std::uint64_t{1} << 63) - 1),  // off_t's largest
    H5F_CLOSE_WEAK,
    nullptr,  // terminate
    nullptr, nullptr, nullptr,  // no driver info in the superblock: any driver reads the file
    0, nullptr, nullptr, nullptr,
    0, nullptr, nullptr,
    drv_open, drv_close, drv_cmp, drv_query,
    nullptr, nullptr, nullptr,  // type map, alloc, free: HDF5's defaults
    drv_get_eoa, drv_set_eoa, drv_get_eof, drv_get_handle,
    drv_read, drv_write, drv_flush, drv_truncate,
    drv_lock, drv_unlock,
    H5FD_FLMAP_DICHOTOMY,
};

hid_t driver_id() {
  static std::mutex mu;
  static hid_t id = -1;
  const std::lock_guard<std::mutex> lock(mu);
  if (id < 0 || H5Iis_valid(id) <= 0) id = H5FDregister(&kDriver);
  if (id < 0) throw OutputError("HDF5: cannot register pfwheel's journalled file driver");
  return id;
}

}  // namespace

void set_journal_driver(hid_t fapl) {
  if (H5Pset_driver(fapl, driver_id(), nullptr) < 0)
    throw OutputError("HDF5: cannot set the journalled file driver on a file access list");
}

std::filesystem::path journal_path_for(const std::filesystem::path& file) {
  std::filesystem::path j = file;
  j += ".journal";
  return j;
}

JournalRecovery recover_journal(const std::filesystem::path& file) {
  const std::filesystem::path jpath = journal_path_for(file);
  std::error_code ec;
  if (!std::filesystem::exists(jpath, ec)) return JournalRecovery::nothing_to_do;
  const auto drop = [&] {
    if (g_disk.unlink(jpath.c_str()) != 0 && errno != ENOENT)
      throw OutputError(jpath.string() + ": cannot remove the journal: " + std::strerror(errno));
  };
  const int fd = ::open(file.c_str(), O_RDWR | O_CLOEXEC);
  const int open_err = errno;
  if (fd < 0 && open_err == ENOENT) {  // a journal without its file: nothing to bring back
    drop();
    return JournalRecovery::nothing_to_do;
  }
  // A writer that is alive holds the file's lock (drv_open): its journal is
  // its own business.
  if (fd >= 0 && ::flock(fd, LOCK_EX | LOCK_NB) != 0 && !no_locks_here(errno)) {
    ::close(fd);
    return JournalRecovery::in_use;
  }
  std::vector<unsigned char> j;
  bool read_ok = false;
  int read_err = 0;
  if (const int jfd = ::open(jpath.c_str(), O_RDONLY | O_CLOEXEC); jfd >= 0) {
    struct stat st {};
    read_ok = ::fstat(jfd, &st) == 0;
    if (read_ok) {
      j.resize(static_cast<std::size_t>(st.st_size));
      read_ok = read_disk(jfd, j.data(), j.size(), 0, j.size());
    }
    read_err = errno;
    ::close(jfd);
  } else {
    read_err = errno;
  }
  Commit c;
  const bool whole = read_ok && decode(j, c);
  if (fd < 0) {  // a file we may read but not write: fine unless it needs the replay
    if (!whole) return JournalRecovery::nothing_to_do;
    throw OutputError(file.string() + ": its journal " + jpath.string() +
                      " holds a flush that was being written when the run was killed, and the file cannot be "
                      "opened for writing to replay it (" + std::strerror(open_err) + ")");
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  if (!read_ok) throw OutputError(jpath.string() + ": cannot read the journal: " + std::strerror(read_err));
  if (!whole) {
    drop();
    return j.empty() ? JournalRecovery::nothing_to_do : JournalRecovery::discarded_incomplete;
  }
  struct stat fst {};
  if (::fstat(fd, &fst) != 0 || !apply(fd, c, static_cast<std::uint64_t>(fst.st_size)))
    throw OutputError(file.string() + ": cannot replay its journal " + jpath.string() + " (" + std::strerror(errno) +
                      "); the journal is kept, and the replay is tried again at the next open");
  drop();
  return JournalRecovery::replayed;
}

std::string take_close_failure() {
  const std::lock_guard<std::mutex> lock(g_close_failure_mutex);
  return std::exchange(g_close_failure, {});
}

namespace testing {
void set_disk_calls(const DiskCalls& calls) { g_disk = calls; }
void reset_disk_calls() { g_disk = posix_calls(); }
}  // namespace testing

}  // namespace pfw::io::h5
