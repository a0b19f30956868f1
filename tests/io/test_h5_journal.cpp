// The journalled HDF5 driver (io/h5_journal.hpp): a kill -9 at any byte of a
// flush leaves a file that opens as the flush before or the flush itself
// left it. The disk is stopped at a chosen byte by replacing the driver's
// system calls: every write, truncation and removal after that byte is
// dropped, as the process's death would drop them, and the file is then
// opened as the next run would open it.
#include "io/h5_journal.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "io/h5_util.hpp"
#include "test_util.hpp"

namespace pfw::io::h5 {
namespace {

// ---- a disk that stops after a budget of changes ----
// Units: one per byte written, one per truncation or removal (so that a kill
// can fall between two of them). A negative budget never stops.
struct StoppingDisk {
  static inline std::int64_t budget = -1;
  static inline bool stopped = false;
  // Stopped by a full disk instead: from the budget on, a write goes as far
  // as the blocks the file has (its size) and then fails with ENOSPC.
  static inline bool full = false;
  static inline std::vector<std::int64_t> call_units;  // what each call took, for the kill points

  static bool spend(std::int64_t units, std::int64_t& allowed) {
    call_units.push_back(units);
    if (stopped) return false;
    if (budget < 0) {
      allowed = units;
      return true;
    }
    allowed = std::min(budget, units);
    budget -= allowed;
    if (allowed < units) stopped = true;
    return allowed > 0;
  }
  static ssize_t pwrite(int fd, const void* p, std::size_t n, off_t at) {
    if (full && stopped) {
      call_units.push_back(static_cast<std::int64_t>(n));
      struct stat st {};
      ::fstat(fd, &st);
      const std::int64_t in_place = std::clamp<std::int64_t>(st.st_size - at, 0, static_cast<std::int64_t>(n));
      if (in_place > 0) return ::pwrite(fd, p, static_cast<std::size_t>(in_place), at);
      errno = ENOSPC;
      return -1;
    }
    std::int64_t allowed = 0;
    if (spend(static_cast<std::int64_t>(n), allowed) || allowed > 0)
      if (::pwrite(fd, p, static_cast<std::size_t>(allowed), at) != allowed) return -1;
    if (full && allowed < static_cast<std::int64_t>(n)) {
      stopped = true;
      if (allowed > 0) return static_cast<ssize_t>(allowed);  // a short write; the next one fails
      errno = ENOSPC;
      return -1;
    }
    return static_cast<ssize_t>(n);  // killed: the process believes it all went
  }
  static int ftruncate(int fd, off_t n) {
    if (full && stopped) return ::ftruncate(fd, n);  // a size needs no blocks
    std::int64_t allowed = 0;
    return spend(1, allowed) ? ::ftruncate(fd, n) : 0;
  }
  static int fsync(int fd) { return stopped && !full ? 0 : ::fdatasync(fd); }
  static int unlink(const char* path) {
    if (full && stopped) return ::unlink(path);
    std::int64_t allowed = 0;
    return spend(1, allowed) ? ::unlink(path) : 0;
  }
  static void install(std::int64_t units, bool as_full_disk = false) {
    budget = units, stopped = false, full = as_full_disk;
    call_units.clear();
    testing::set_disk_calls({&pwrite, &ftruncate, &fsync, &unlink});
  }
};

// ---- the file: two flushes whose states the test tells apart ----
constexpr hsize_t kRowsFlush1 = 100, kRowsFlush2 = 3000;

hid_t journal_access() {
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  set_journal_driver(fapl);
  return fapl;
}
void set_state(hid_t file, std::int64_t state) {
  const hid_t space = H5Screate(H5S_SCALAR);
  if (H5Aexists(file, "state") > 0) H5Adelete(file, "state");
  const hid_t a = H5Acreate2(file, "state", H5T_NATIVE_INT64, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_INT64, &state);
  H5Aclose(a);
  H5Sclose(space);
}
void write_rows(hid_t d, hsize_t from, hsize_t to) {
  const hsize_t dims[1] = {to};
  ASSERT_GE(H5Dset_extent(d, dims), 0);
  std::vector<double> v;
  for (hsize_t i = from; i < to; ++i) v.push_back(0.5 * static_cast<double>(i));
  const hid_t fs = H5Dget_space(d);
  const hsize_t start[1] = {from}, count[1] = {to - from};
  H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, nullptr, count, nullptr);
  const hid_t ms = H5Screate_simple(1, count, nullptr);
  ASSERT_GE(H5Dwrite(d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, v.data()), 0);
  H5Sclose(ms);
  H5Sclose(fs);
}

// Flush 1: /rows with kRowsFlush1 rows, state 1. Left open for flush 2.
hid_t write_flush_1(const std::filesystem::path& path) {
  const hid_t fapl = journal_access();
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  EXPECT_GE(f, 0);
  const hsize_t dims[1] = {0}, maxdims[1] = {H5S_UNLIMITED}, chunk[1] = {64};
  const hid_t space = H5Screate_simple(1, dims, maxdims);
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(dcpl, 1, chunk);
  const hid_t d = H5Dcreate2(f, "rows", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  write_rows(d, 0, kRowsFlush1);
  H5Dclose(d);
  H5Pclose(dcpl);
  H5Sclose(space);
  set_state(f, 1);
  EXPECT_GE(H5Fflush(f, H5F_SCOPE_GLOBAL), 0);
  return f;
}
// Flush 2: more rows (new chunks, a grown chunk index, a moved header), a
// new compressed group, state 2; then the close. Returns the flush's
// failure, or "" when it went through.
std::string write_flush_2_and_close(hid_t f) {
  const hid_t d = H5Dopen2(f, "rows", H5P_DEFAULT);
  write_rows(d, kRowsFlush1, kRowsFlush2);
  H5Dclose(d);
  const hid_t g = H5Gcreate2(f, "later", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const hsize_t n[1] = {5000};
  std::vector<std::int64_t> ids(n[0]);
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<std::int64_t>(3 * i);
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(dcpl, 1, n);
  H5Pset_deflate(dcpl, 4);
  const hid_t space = H5Screate_simple(1, n, nullptr);
  const hid_t ds = H5Dcreate2(g, "ids", H5T_NATIVE_INT64, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  H5Dwrite(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, ids.data());
  H5Dclose(ds);
  H5Sclose(space);
  H5Pclose(dcpl);
  H5Gclose(g);
  set_state(f, 2);
  std::string failure;
  H5E_BEGIN_TRY {
    if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) {
      failure = "flush failed: " + h5_system_reason();
      // What a writer's handles do as it unwinds: more writes, then the
      // close, whose commit must not put a longer journal over the whole one.
      const hsize_t more_n[1] = {20000};
      const std::vector<double> more(more_n[0], 1.0);
      const hid_t more_space = H5Screate_simple(1, more_n, nullptr);
      const hid_t more_d =
          H5Dcreate2(f, "after_the_failure", H5T_NATIVE_DOUBLE, more_space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      H5Dwrite(more_d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, more.data());
      H5Dclose(more_d);
      H5Sclose(more_space);
    }
    H5Fclose(f);
  }
  H5E_END_TRY;
  if (const std::string why = take_close_failure(); !why.empty())
    failure += (failure.empty() ? "close failed: " : "; close failed: ") + why;
  return failure;
}

// The state a file reads as: 1 or 2 when it opens and holds that flush's
// data exactly, -1 when it does not open, 0 when it opens with anything else.
// Opened with HDF5's own driver (as h5py would) after `recover` ran or not.
int state_of(const std::filesystem::path& path) {
  int result = -1;
  H5E_BEGIN_TRY {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f >= 0) {
      result = 0;
      std::int64_t state = 0;
      const hid_t a = H5Aopen(f, "state", H5P_DEFAULT);
      const bool has_state = a >= 0 && H5Aread(a, H5T_NATIVE_INT64, &state) >= 0;
      if (a >= 0) H5Aclose(a);
      const hsize_t rows = state == 2 ? kRowsFlush2 : kRowsFlush1;
      const hid_t d = H5Dopen2(f, "rows", H5P_DEFAULT);
      bool ok = has_state && (state == 1 || state == 2) && d >= 0;
      if (ok) {
        const hid_t s = H5Dget_space(d);
        hsize_t dims[1] = {0};
        H5Sget_simple_extent_dims(s, dims, nullptr);
        H5Sclose(s);
        std::vector<double> v(rows);
        ok = dims[0] == rows && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0;
        for (hsize_t i = 0; ok && i < rows; ++i) ok = v[i] == 0.5 * static_cast<double>(i);
      }
      if (d >= 0) H5Dclose(d);
      const bool later = H5Lexists(f, "later", H5P_DEFAULT) > 0;
      if (ok && state == 2) {
        const hid_t ds = later ? H5Dopen2(f, "later/ids", H5P_DEFAULT) : -1;
        std::vector<std::int64_t> ids(5000);
        ok = ds >= 0 && H5Dread(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, ids.data()) >= 0;
        for (std::size_t i = 0; ok && i < ids.size(); ++i) ok = ids[i] == static_cast<std::int64_t>(3 * i);
        if (ds >= 0) H5Dclose(ds);
      } else if (ok) {
        ok = !later;
      }
      if (ok) result = static_cast<int>(state);
      H5Fclose(f);
    }
  }
  H5E_END_TRY;
  return result;
}

// Flush 1 whole, then flush 2 with the disk stopped after `units`. Returns
// the calls' units of flush 2 (and the close).
std::vector<std::int64_t> run_to(const std::filesystem::path& path, std::int64_t units,
                                 std::string* failure = nullptr, bool as_full_disk = false) {
  testing::reset_disk_calls();
  const hid_t f = write_flush_1(path);
  StoppingDisk::install(units, as_full_disk);
  const std::string why = write_flush_2_and_close(f);
  if (failure) *failure = why;
  testing::reset_disk_calls();
  return StoppingDisk::call_units;
}

// Kill points: each call's start, every page boundary in it and the byte
// after, its middle and its last byte, and the end.
std::vector<std::int64_t> kill_points(const std::vector<std::int64_t>& calls) {
  constexpr std::int64_t page = kJournalPageBytes;
  std::vector<std::int64_t> points;
  std::int64_t at = 0;
  for (std::int64_t u : calls) {
    points.insert(points.end(), {at, at + u / 2, at + u - 1});
    for (std::int64_t b = page; b < u; b += page) points.insert(points.end(), {at + b, at + b + 1});
    at += u;
  }
  points.push_back(at);
  return points;
}

TEST(H5Journal, AKillAtAnyByteOfAFlushLeavesTheFlushBeforeOrTheFlush) {
  const auto dir = test::scratch_dir();
  const auto path = dir / "run.h5.partial";
  const std::vector<std::int64_t> calls = run_to(path, -1);
  ASSERT_EQ(state_of(path), 2);
  EXPECT_FALSE(std::filesystem::exists(journal_path_for(path))) << "a closed file keeps no journal";
  // The first call is the journal's one write: a kill inside it must leave
  // flush 1; once it is whole, flush 2.
  ASSERT_GE(calls.size(), 3u) << "the journal, the file's pages, the truncations";
  const std::int64_t journal_units = calls.front();
  int seen_1 = 0, seen_2 = 0;
  for (const std::int64_t k : kill_points(calls)) {
    run_to(path, k);
    const JournalRecovery r = recover_journal(path);
    const int state = state_of(path);
    const int expected = k < journal_units ? 1 : 2;
    EXPECT_EQ(state, expected) << "killed after " << k << " of " << journal_units << " journal units";
    if (k > 0 && k < journal_units) {
      EXPECT_EQ(r, JournalRecovery::discarded_incomplete) << k;
    }
    (state == 1 ? seen_1 : seen_2) += 1;
    EXPECT_FALSE(std::filesystem::exists(journal_path_for(path))) << "recovered, the journal is gone: " << k;
  }
  EXPECT_GT(seen_1, 0);
  EXPECT_GT(seen_2, 0);
}

// The control: the same kills with the journal thrown away, which is what
// HDF5's own driver gives (the flush written in place, nothing to replay),
// leave files that do not read. So the test above can fail, and the journal
// is what passes it.
TEST(H5Journal, WithoutItsJournalAKillInsideAFlushLeavesAFileThatDoesNotRead) {
  const auto dir = test::scratch_dir();
  const auto path = dir / "run.h5.partial";
  const std::vector<std::int64_t> calls = run_to(path, -1);
  int broken = 0;
  for (const std::int64_t k : kill_points(calls)) {
    if (k <= calls.front()) continue;  // the journal's write: the file is untouched
    run_to(path, k);
    std::filesystem::remove(journal_path_for(path));
    const int state = state_of(path);
    if (state != 1 && state != 2) ++broken;
  }
  EXPECT_GT(broken, 0) << "no kill inside the flush broke the file: the test above would pass without the journal";
}

// A full disk at any byte of the flush: the flush fails with the system's
// reason, nothing more is written (a second journal over a whole one would
// lose it), and the file comes back as one flush or the other.
TEST(H5Journal, AFullDiskInsideAFlushFailsWithTheReasonAndLeavesAWholeFile) {
  const auto dir = test::scratch_dir();
  const auto path = dir / "run.h5.partial";
  const std::vector<std::int64_t> calls = run_to(path, -1);
  const std::int64_t journal_units = calls.front();
  int failed = 0;
  for (const std::int64_t k : kill_points(calls)) {
    std::string failure;
    run_to(path, k, &failure, /*as_full_disk=*/true);
    // Past the last write that needs new blocks (a truncation needs none) the flush goes through.
    if (!failure.empty()) {
      ++failed;
      EXPECT_NE(failure.find("No space left on device"), std::string::npos) << k << ": " << failure;
    } else {
      EXPECT_GE(k, calls[0] + calls[1]) << "the flush went through with the disk full after " << k << " units";
    }
    recover_journal(path);
    EXPECT_EQ(state_of(path), k < journal_units ? 1 : 2) << "disk full after " << k << " units";
  }
  EXPECT_GT(failed, 0);
}

TEST(H5Journal, ReplayingAJournalTwiceGivesTheSameFile) {
  const auto dir = test::scratch_dir();
  const auto path = dir / "run.h5.partial";
  const std::vector<std::int64_t> calls = run_to(path, -1);
  // Killed after the journal and half the file's pages: keep the journal,
  // replay it, put it back and replay it again.
  run_to(path, calls[0] + calls[1] / 2);
  const auto journal = journal_path_for(path);
  ASSERT_TRUE(std::filesystem::exists(journal));
  const std::string kept = test::read_file(journal);
  ASSERT_EQ(recover_journal(path), JournalRecovery::replayed);
  const std::string once = test::read_file(path);
  test::write_file(journal, kept);
  ASSERT_EQ(recover_journal(path), JournalRecovery::replayed);
  EXPECT_EQ(test::read_file(path), once);
  EXPECT_EQ(state_of(path), 2);
}

TEST(H5Journal, OpeningThroughTheDriverReplaysAndAnyDriverReadsTheFile) {
  const auto dir = test::scratch_dir();
  const auto path = dir / "run.h5.partial";
  const std::vector<std::int64_t> calls = run_to(path, -1);
  run_to(path, calls[0] + 1);  // the journal whole, the file barely begun
  const hid_t fapl = journal_access();
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl);  // the resumed run's open
  H5Pclose(fapl);
  ASSERT_GE(f, 0);
  H5Fclose(f);
  EXPECT_EQ(state_of(path), 2);  // HDF5's own driver, as h5py and ParaView read it
}

// `pfwheel recover OUT`: a run killed while a flush was being applied left
// it in the journal, and HDF5's own driver (h5py, ParaView) reads the file
// only once the command has replayed it. Run again, it has nothing to do;
// while a live writer holds the file, it leaves the file alone.
TEST(H5Journal, RecoverCommandReplaysTheJournalForOtherReaders) {
  const auto dir = test::scratch_dir();
  const auto path = dir / "run.h5.partial";
  const std::vector<std::int64_t> calls = run_to(path, -1);
  run_to(path, calls[0] + calls[1] / 2);  // the journal whole, half the file's pages applied
  ASSERT_TRUE(std::filesystem::exists(journal_path_for(path)));
  const auto recover = [&](int& rc) {
    const std::string cmd = std::string(PFW_PFWHEEL) + " recover '" + dir.string() + "' 2>&1";
    std::string out;
    FILE* p = popen(cmd.c_str(), "r");
    std::array<char, 512> buf{};
    while (p && fgets(buf.data(), static_cast<int>(buf.size()), p)) out += buf.data();
    rc = p ? pclose(p) : -1;  // the wait status
    return out;
  };
  {  // a live writer's lock: nothing done
    const int fd = ::open(path.c_str(), O_RDWR);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
    int rc = -1;
    EXPECT_NE(recover(rc).find("a running process is writing it; nothing done"), std::string::npos);
    EXPECT_EQ(rc, 0);  // exit 0
    ::close(fd);
    EXPECT_TRUE(std::filesystem::exists(journal_path_for(path)));
  }
  int rc = -1;
  EXPECT_NE(recover(rc).find("replayed its journal"), std::string::npos);
  EXPECT_EQ(rc, 0);
  EXPECT_FALSE(std::filesystem::exists(journal_path_for(path)));
  EXPECT_EQ(state_of(path), 2);  // HDF5's own driver reads the last flush
  EXPECT_NE(recover(rc).find("no journal to replay"), std::string::npos);
  EXPECT_EQ(rc, 0);
  std::filesystem::remove(path);  // a folder without the file: bad input, exit 2
  EXPECT_NE(recover(rc).find("no run.h5.partial in this folder"), std::string::npos);
  EXPECT_EQ(WEXITSTATUS(rc), 2);
}

}  // namespace
}  // namespace pfw::io::h5
