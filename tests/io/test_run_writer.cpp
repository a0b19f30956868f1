// RunWriter: a tiny run written and read back with the HDF5 C API; XDMF and
// HDF5 cross-checked by check_run_output.py (h5py + xml.etree).
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/input_error.hpp"
#include "common/state_archive.hpp"
#include "io/run_writer.hpp"
#include "test_util.hpp"

namespace pfw::io {
namespace {

SceneConfig scene() {
  SceneConfig c;
  c.source_file = "configs/tiny.yaml";
  c.source_text = "time: {duration_s: 0.01}\n# " + std::string(100000, 'x') + "\n";  // > 64 KiB attribute
  return c;
}

RunInfo info() {
  RunInfo i;
  i.code_version = "v0.1.0-test";
  i.threads = 2;
  i.time_step_s = 1e-5;
  i.rayleigh_time_s = 3.3e-4;
  i.particles = 3;
  i.wall_names = {"drum", "end_lo"};
  i.command_line = "pfwheel run configs/tiny.yaml";
  return i;
}

// Three particles stored out of id order, as the core's spatial sort leaves them.
Particles particles(double t) {
  Particles p;
  p.id = {30, 10, 20};
  p.radius_m = {0.003, 0.001, 0.002};
  p.x_m = {3, 1, 2}, p.y_m = {3.1, 1.1, 2.1}, p.z_m = {3.2, 1.2, 2.2};
  p.vx_mps = {30 + t, 10 + t, 20 + t}, p.vy_mps = {0, 0, 0}, p.vz_mps = {0, 0, 0};
  p.wx_radps = {0, 0, 0}, p.wy_radps = {0, 0, 0}, p.wz_radps = {-3, -1, -2};
  return p;
}

SeriesSample sample(std::int64_t step) {
  SeriesSample s;
  s.step = step;
  s.time_s = double(step) * 1e-5;
  s.energy.kinetic_translational_j = 1.0 + double(step);
  s.energy.dissipated_normal_damping_j = 0.5;
  s.energy.dissipated_sliding_friction_j = 0.25;
  s.particle_contacts = step;
  s.wall_contacts = 2 * step;
  s.wall_loads = {WallLoad{{1, 2, 3}, {4, 5, 6}}, WallLoad{{-1, -2, -3}, {-4, -5, -6}}};
  return s;
}

std::vector<double> read_doubles(hid_t f, const char* path, std::vector<hsize_t>* dims = nullptr) {
  const hid_t d = H5Dopen2(f, path, H5P_DEFAULT);
  EXPECT_GE(d, 0) << path;
  const hid_t s = H5Dget_space(d);
  hsize_t dd[2] = {0, 1};
  const int rank = H5Sget_simple_extent_dims(s, dd, nullptr);
  if (dims) dims->assign(dd, dd + rank);
  std::vector<double> v(dd[0] * (rank == 2 ? dd[1] : 1));
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(s);
  H5Dclose(d);
  return v;
}

std::string read_string_attr(hid_t obj, const char* name) {
  const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  EXPECT_GE(a, 0) << name;
  const hid_t t = H5Aget_type(a);
  char* p = nullptr;
  H5Aread(a, t, &p);
  std::string s = p ? p : "";
  H5free_memory(p);
  H5Tclose(t);
  H5Aclose(a);
  return s;
}

double read_double_attr(hid_t obj, const char* name) {
  const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  double v = 0;
  H5Aread(a, H5T_NATIVE_DOUBLE, &v);
  H5Aclose(a);
  return v;
}

TEST(RunWriter, TinyRunReadsBack) {
  const auto dir = test::scratch_dir() / "out";  // created by the writer
  {
    RunWriter w(dir, scene(), info());
    EXPECT_TRUE(std::filesystem::exists(dir / "run.h5.partial"));
    w.write_snapshot(0, 0.0, particles(0));
    for (std::int64_t k = 0; k < 1100; ++k) w.append_series(sample(k));  // > 1024 rows: two chunks
    w.write_snapshot(1100, 0.011, particles(1));
    RunSummary s;
    s.wall_seconds = 1.5;
    s.simulated_seconds = 0.011;
    s.steps = 1100;
    s.particle_steps_per_s = 2200;
    s.extra = {{"neighbour_builds", 12}, {"note", "tiny"}};
    w.finish(s);
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "run.h5.partial"));
  ASSERT_TRUE(std::filesystem::exists(dir / "run.h5"));
  ASSERT_TRUE(std::filesystem::exists(dir / "run.xdmf"));
  ASSERT_TRUE(std::filesystem::exists(dir / "summary.json"));
  for (const auto& e : std::filesystem::directory_iterator(dir))  // no temporaries left
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();

  const hid_t f = H5Fopen((dir / "run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(read_string_attr(f, "status"), "completed");
  EXPECT_EQ(read_string_attr(f, "config_text"), scene().source_text);
  EXPECT_EQ(read_string_attr(f, "config_file"), "configs/tiny.yaml");
  EXPECT_EQ(read_string_attr(f, "code_version"), "v0.1.0-test");
  EXPECT_EQ(read_string_attr(f, "command_line"), "pfwheel run configs/tiny.yaml");
  EXPECT_EQ(read_double_attr(f, "wall_seconds"), 1.5);
  EXPECT_EQ(read_double_attr(f, "time_step_s"), 1e-5);
  EXPECT_EQ(read_double_attr(f, "rayleigh_time_s"), 3.3e-4);

  std::vector<hsize_t> dims;
  const auto t = read_doubles(f, "/series/time_s", &dims);
  ASSERT_EQ(dims, (std::vector<hsize_t>{1100}));
  EXPECT_EQ(t[0], 0.0);
  EXPECT_EQ(t[1], 1e-5);
  EXPECT_EQ(t[1099], 1099 * 1e-5);
  const auto ke = read_doubles(f, "/series/energy/kinetic_translational_j");
  EXPECT_EQ(ke[1099], 1100.0);
  EXPECT_EQ(read_doubles(f, "/series/energy/dissipated_total_j")[5], 0.75);
  EXPECT_EQ(read_doubles(f, "/series/energy/work_by_walls_j").size(), 1100u);
  EXPECT_EQ(read_doubles(f, "/series/wall_contacts")[1099], 2 * 1099.0);
  const auto force = read_doubles(f, "/series/walls/end_lo/force_n", &dims);
  ASSERT_EQ(dims, (std::vector<hsize_t>{1100, 3}));
  EXPECT_EQ(force[3 * 7 + 2], -3.0);
  EXPECT_EQ(read_doubles(f, "/series/walls/drum/torque_nm")[3 * 1099 + 1], 5.0);

  // Snapshots sorted by id.
  EXPECT_EQ(read_doubles(f, "/snapshots/0000000/id"), (std::vector<double>{10, 20, 30}));
  const auto pos = read_doubles(f, "/snapshots/0000001/position_m", &dims);
  ASSERT_EQ(dims, (std::vector<hsize_t>{3, 3}));
  EXPECT_EQ(pos, (std::vector<double>{1, 1.1, 1.2, 2, 2.1, 2.2, 3, 3.1, 3.2}));
  EXPECT_EQ(read_doubles(f, "/snapshots/0000001/velocity_mps")[3], 21.0);
  EXPECT_EQ(read_doubles(f, "/snapshots/0000001/angular_velocity_radps")[8], -3.0);
  EXPECT_EQ(read_doubles(f, "/snapshots/0000001/radius_m"), (std::vector<double>{0.001, 0.002, 0.003}));
  const hid_t g = H5Gopen2(f, "/snapshots/0000001", H5P_DEFAULT);
  EXPECT_EQ(read_double_attr(g, "time_s"), 0.011);
  H5Gclose(g);
  H5Fclose(f);

  const auto j = nlohmann::json::parse(test::read_file(dir / "summary.json"));
  EXPECT_EQ(j["particles"], 3);
  EXPECT_EQ(j["steps"], 1100);
  EXPECT_EQ(j["threads"], 2);
  EXPECT_EQ(j["wall_seconds"], 1.5);
  EXPECT_EQ(j["simulated_seconds"], 0.011);
  EXPECT_EQ(j["particle_steps_per_s"], 2200.0);
  EXPECT_EQ(j["status"], "completed");
  EXPECT_EQ(j["code_version"], "v0.1.0-test");
  EXPECT_EQ(j["final_energies"]["kinetic_translational_j"], 1100.0);
  EXPECT_EQ(j["final_energies"]["dissipated_total_j"], 0.75);
  EXPECT_EQ(j["neighbour_builds"], 12);  // extra merged in
  EXPECT_EQ(j["note"], "tiny");

  // h5py + xml.etree: XDMF well-formed and every reference resolves with the right shape.
  const std::string cmd = std::string(PFW_PYTHON) + " " + PFW_SOURCE_DIR + "/tests/io/check_run_output.py '" +
                          dir.string() + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

// The metadata cache never evicts (so a kill -9 leaves the file as its last
// flush did), so it would hold every snapshot's metadata: a real-modulus drop
// (370 snapshots) peaked at 250 MB and small.yaml with a snapshot every 40
// steps at 890 MB. A flush past the bound reopens the file. 600 snapshots
// with a mesh take the cache past the bound several times (each adds about
// 20 kB); the bound is checked after every flush, with one snapshot's
// metadata of margin (what the flush that reopens found), and everything
// written before and after the reopens reads back in order.
TEST(RunWriter, MetadataCacheStaysBoundedAndReopensLoseNothing) {
  const auto dir = test::scratch_dir() / "out";
  constexpr std::int64_t kSnapshots = 600;
  RunWriter::MeshFrame mesh;
  mesh.name = "net";
  mesh.vertices_m = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  mesh.cells = {0, 1, 1, 2};
  mesh.nodes_per_cell = 2;
  std::size_t largest = 0, before_first_reopen = 0;
  {
    RunWriter w(dir, scene(), info());
    const int table = w.add_table("sensors", {{"time_s"}, {"phase", 0, true}});
    for (std::int64_t k = 0; k < kSnapshots; ++k) {
      w.append_series(sample(k));
      w.append_row(table, {double(k), double(k % 3)});
      mesh.cell_values = {{"tension_n", {double(k), -double(k)}}};
      w.write_snapshot(k, double(k) * 1e-5, particles(double(k)), {mesh});
      if (w.file_reopens() == 0) before_first_reopen = w.metadata_cache_bytes();
      largest = std::max(largest, w.metadata_cache_bytes());
    }
    EXPECT_GE(w.file_reopens(), 3);  // several reopens, not one at the end
    RunSummary s;
    s.steps = kSnapshots;
    w.finish(s);
  }
  // Past the bound by at most one snapshot's metadata (well under 10 %).
  EXPECT_LE(largest, RunWriter::kMetadataCacheBoundBytes + RunWriter::kMetadataCacheBoundBytes / 10);
  EXPECT_GT(before_first_reopen, 0u);
  const hid_t f = H5Fopen((dir / "run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  std::vector<hsize_t> dims;
  const auto steps = read_doubles(f, "/series/step", &dims);
  ASSERT_EQ(dims, (std::vector<hsize_t>{kSnapshots}));
  for (std::int64_t k = 0; k < kSnapshots; ++k) ASSERT_EQ(steps[std::size_t(k)], double(k));
  const auto table_t = read_doubles(f, "/sensors/time_s");
  ASSERT_EQ(table_t.size(), std::size_t(kSnapshots));
  EXPECT_EQ(table_t.back(), double(kSnapshots - 1));
  EXPECT_EQ(read_doubles(f, "/sensors/phase").back(), double((kSnapshots - 1) % 3));
  for (std::int64_t k : {std::int64_t{0}, kSnapshots / 2, kSnapshots - 1}) {
    char path[64];
    std::snprintf(path, sizeof path, "/snapshots/%07lld/meshes/net/tension_n", static_cast<long long>(k));
    EXPECT_EQ(read_doubles(f, path), (std::vector<double>{double(k), -double(k)})) << path;
    std::snprintf(path, sizeof path, "/snapshots/%07lld/velocity_mps", static_cast<long long>(k));
    EXPECT_EQ(read_doubles(f, path)[0], 10.0 + double(k)) << path;
  }
  H5Fclose(f);
  const auto j = nlohmann::json::parse(test::read_file(dir / "summary.json"));
  EXPECT_EQ(j["snapshots"], kSnapshots);
}

TEST(RunWriter, WithoutFinishLeavesThePartialFileReadable) {
  const auto dir = test::scratch_dir();
  {
    RunWriter w(dir, scene(), info());
    w.append_series(sample(0));
    w.write_snapshot(0, 0.0, particles(0));
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "run.h5"));
  EXPECT_FALSE(std::filesystem::exists(dir / "summary.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / "run.xdmf"));
  const hid_t f = H5Fopen((dir / "run.h5.partial").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(read_string_attr(f, "status"), "running");
  EXPECT_EQ(read_doubles(f, "/snapshots/0000000/id"), (std::vector<double>{10, 20, 30}));
  H5Fclose(f);
}

TEST(RunWriter, InterruptedStatusAndStaleOutputsRemoved) {
  const auto dir = test::scratch_dir();
  test::write_file(dir / "summary.json", "{\"stale\": true}");
  test::write_file(dir / RunWriter::kResumeSourceName, "an earlier run's");
  RunWriter w(dir, scene(), info());
  EXPECT_FALSE(std::filesystem::exists(dir / "summary.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / RunWriter::kResumeSourceName));
  RunSummary s;
  s.status = "interrupted";
  w.finish(s);
  const auto j = nlohmann::json::parse(test::read_file(dir / "summary.json"));
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_TRUE(j["final_energies"].empty());
  EXPECT_EQ(j["snapshots"], 0);
}

// A run that writes kCheckpointed rows and snapshots, checkpoints its writer,
// writes two more and is killed (its writer destroyed, run.h5.partial left):
// returns the checkpoint's writer state.
constexpr std::int64_t kCheckpointed = 3;
std::string run_killed_after_its_checkpoint(const std::filesystem::path& dir) {
  RunWriter w(dir, scene(), info());
  const int table = w.add_table("sensors", {{"time_s"}});
  std::string state;
  for (std::int64_t k = 0; k < kCheckpointed + 2; ++k) {
    if (k == kCheckpointed) {
      w.flush();
      state::Writer sw;
      w.save_state(sw);
      state = sw.take();
    }
    w.append_series(sample(k));
    w.append_row(table, {double(k)});
    w.write_snapshot(k, double(k) * 1e-5, particles(double(k)));
  }
  return state;
}

// Overwrites the first bytes of the object header at `path` in the closed
// file with zeros: HDF5 then refuses the object ("bad object header version").
void damage_object_header(const std::filesystem::path& file, const char* path) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t o = H5Oopen(f, path, H5P_DEFAULT);
  ASSERT_GE(o, 0) << path;
  H5O_info_t oi;
  ASSERT_GE(H5Oget_info2(o, &oi, H5O_INFO_BASIC), 0);
  H5Oclose(o);
  H5Fclose(f);
  std::fstream io(file, std::ios::binary | std::ios::in | std::ios::out);
  io.seekp(static_cast<std::streamoff>(oi.addr));
  const std::string zeros(32, '\0');
  io.write(zeros.data(), static_cast<std::streamsize>(zeros.size()));
  ASSERT_TRUE(io.good()) << path;
}

// A kill -9 inside a flush can leave /snapshots naming a snapshot whose
// header never reached the disk, or /snapshots itself half updated; the
// resume must not read them (it once failed: "cannot delete snapshot
// 0000094"). Here both are damaged on purpose, and the resumed run's file
// must be the whole run's.
TEST(RunWriter, ResumeReadsNothingWrittenAfterItsCheckpoint) {
  const auto dir = test::scratch_dir();
  const std::string state = run_killed_after_its_checkpoint(dir);
  damage_object_header(dir / "run.h5.partial", "/snapshots/0000004");
  damage_object_header(dir / "run.h5.partial", "/snapshots");
  {
    RunWriter w(RunWriter::ResumeTag{}, dir, "configs/tiny.yaml", info(), state);
    const int table = w.add_table("sensors", {{"time_s"}});
    for (std::int64_t k = kCheckpointed; k < kCheckpointed + 3; ++k) {
      w.append_series(sample(k));
      w.append_row(table, {double(k)});
      w.write_snapshot(k, double(k) * 1e-5, particles(double(k)));
    }
    w.finish(RunSummary{});
  }
  EXPECT_FALSE(std::filesystem::exists(dir / ".run.h5.partial.partial"));  // the rebuild's file, renamed
  const hid_t f = H5Fopen((dir / "run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(read_doubles(f, "/series/step"), (std::vector<double>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(read_doubles(f, "/sensors/time_s"), (std::vector<double>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(read_string_attr(f, "config_text"), scene().source_text);  // the root's attributes carried over
  H5G_info_t gi;
  const hid_t snaps = H5Gopen2(f, "/snapshots", H5P_DEFAULT);
  ASSERT_GE(snaps, 0);
  ASSERT_GE(H5Gget_info(snaps, &gi), 0);
  EXPECT_EQ(gi.nlinks, 6u);
  H5Gclose(snaps);
  for (int k = 0; k < 6; ++k) {
    char path[64];
    std::snprintf(path, sizeof path, "/snapshots/%07d/velocity_mps", k);
    EXPECT_EQ(read_doubles(f, path)[0], 10.0 + k) << path;  // the particle of id 10 comes first
  }
  H5Fclose(f);
  const auto j = nlohmann::json::parse(test::read_file(dir / "summary.json"));
  EXPECT_EQ(j["snapshots"], 6);
  EXPECT_EQ(j["series_rows"], 6);
}

// What the checkpoint covers must read: a snapshot before it that does not
// is an input error naming it, and the file is left as it was.
TEST(RunWriter, ResumeRefusesASnapshotDamagedBeforeItsCheckpoint) {
  const auto dir = test::scratch_dir();
  const std::string state = run_killed_after_its_checkpoint(dir);
  damage_object_header(dir / "run.h5.partial", "/snapshots/0000001");
  const std::string before = test::read_file(dir / "run.h5.partial");
  try {
    RunWriter w(RunWriter::ResumeTag{}, dir, "configs/tiny.yaml", info(), state);
    FAIL() << "resumed from a damaged file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("snapshot 0000001, written before the checkpoint, does not read"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(test::read_file(dir / "run.h5.partial"), before);
  EXPECT_FALSE(std::filesystem::exists(dir / ".run.h5.partial.partial"));
}

double read_int_attr(hid_t obj, const char* name) {
  const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  std::int64_t v = -1;
  H5Aread(a, H5T_NATIVE_INT64, &v);
  H5Aclose(a);
  return double(v);
}

// A resume rebuilds the file, so the checkpoint's snapshot addresses are the
// old file's until the resumed run writes its own checkpoint. A resume
// stopped before that (it failed so, "snapshot 0000032 ... does not read",
// in cli.resume's kill test) is resumed again from the file kept beside.
TEST(RunWriter, AResumeStoppedBeforeItsFirstCheckpointResumesAgain) {
  const auto dir = test::scratch_dir();
  const std::string state0 = run_killed_after_its_checkpoint(dir);
  const auto before = dir / RunWriter::kResumeSourceName;
  const auto resumed_writes = [&](RunWriter& w, std::int64_t from, std::int64_t to) {
    const int table = 0;  // each resumed writer's add_table("sensors"), below
    for (std::int64_t k = from; k < to; ++k) {
      w.append_series(sample(k));
      w.append_row(table, {double(k)});
      w.write_snapshot(k, double(k) * 1e-5, particles(double(k)));
    }
  };
  {
    RunWriter w(RunWriter::ResumeTag{}, dir, "configs/tiny.yaml", info(), state0);
    w.add_table("sensors", {{"time_s"}});
    resumed_writes(w, kCheckpointed, kCheckpointed + 2);
  }  // killed before its first checkpoint
  ASSERT_TRUE(std::filesystem::exists(before));
  std::string state1;
  {
    RunWriter w(RunWriter::ResumeTag{}, dir, "configs/tiny.yaml", info(), state0);  // the same checkpoint again
    w.add_table("sensors", {{"time_s"}});
    resumed_writes(w, kCheckpointed, kCheckpointed + 1);
    w.flush();
    state::Writer sw;
    w.save_state(sw);
    state1 = sw.take();
    w.discard_resume_source();  // the run loop's step once the checkpoint is on disk
    EXPECT_FALSE(std::filesystem::exists(before));
    resumed_writes(w, kCheckpointed + 1, kCheckpointed + 2);
  }  // killed after it
  {
    RunWriter w(RunWriter::ResumeTag{}, dir, "configs/tiny.yaml", info(), state1);
    w.add_table("sensors", {{"time_s"}});
    resumed_writes(w, kCheckpointed + 1, kCheckpointed + 3);
    w.finish(RunSummary{});
    w.discard_resume_source();
  }
  EXPECT_FALSE(std::filesystem::exists(before));
  const hid_t f = H5Fopen((dir / "run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(read_doubles(f, "/series/step"), (std::vector<double>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(read_doubles(f, "/sensors/time_s"), (std::vector<double>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(read_doubles(f, "/snapshots/0000005/velocity_mps")[0], 15.0);
  EXPECT_EQ(read_int_attr(f, "resumes"), 2.0);  // two resumes behind the file, the first one's rebuild undone
  H5Fclose(f);
  // A checkpoint whose file is gone (here: the first one's, discarded) is refused.
  std::filesystem::rename(dir / "run.h5", dir / "run.h5.partial");
  try {
    RunWriter w(RunWriter::ResumeTag{}, dir, "configs/tiny.yaml", info(), state0);
    FAIL() << "resumed into another file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is not the output that the checkpoint was written with"), std::string::npos)
        << e.what();
  }
}

TEST(RunWriter, MisuseIsAnInternalError) {
  const auto dir = test::scratch_dir();
  RunWriter w(dir, scene(), info());
  SeriesSample s = sample(0);
  s.wall_loads.pop_back();
  EXPECT_THROW(w.append_series(s), std::invalid_argument);
  RunSummary bad;
  bad.status = "done";  // not an outcome of the run loop
  EXPECT_THROW(w.finish(bad), std::invalid_argument);
  w.finish(RunSummary{});
  EXPECT_THROW(w.finish(RunSummary{}), std::logic_error);
}

}  // namespace
}  // namespace pfw::io
