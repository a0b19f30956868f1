#include "io/run_writer.hpp"

#include <hdf5.h>
#include <sys/resource.h>
#include <sys/statvfs.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "common/atomic_file.hpp"
#include "common/json_text.hpp"
#include "common/input_error.hpp"
#include "common/state_archive.hpp"
#include "io/checkpoint.hpp"
#include "io/h5_journal.hpp"
#include "io/h5_util.hpp"

namespace pfw::io {

namespace {

using namespace h5;

// The energy datasets, one per EnergyLedger field, named as the fields.
struct EnergyField {
  const char* name;
  double EnergyLedger::*member;
};
constexpr EnergyField kEnergyFields[] = {
    {"kinetic_translational_j", &EnergyLedger::kinetic_translational_j},
    {"kinetic_rotational_j", &EnergyLedger::kinetic_rotational_j},
    {"elastic_normal_j", &EnergyLedger::elastic_normal_j},
    {"elastic_tangential_j", &EnergyLedger::elastic_tangential_j},
    {"elastic_rolling_j", &EnergyLedger::elastic_rolling_j},
    {"potential_gravity_j", &EnergyLedger::potential_gravity_j},
    {"dissipated_normal_damping_j", &EnergyLedger::dissipated_normal_damping_j},
    {"dissipated_tangential_damping_j", &EnergyLedger::dissipated_tangential_damping_j},
    {"dissipated_sliding_friction_j", &EnergyLedger::dissipated_sliding_friction_j},
    {"dissipated_rolling_j", &EnergyLedger::dissipated_rolling_j},
    {"work_by_walls_j", &EnergyLedger::work_by_walls_j},
    {"work_by_stiffness_change_j", &EnergyLedger::work_by_stiffness_change_j},
};
// A field added to EnergyLedger must get a row above (and in docs/output_format.md).
static_assert(std::is_same_v<hid_t, std::int64_t>, "RunWriter::write_meshes takes an hid_t as std::int64_t");
static_assert(sizeof(EnergyLedger) == std::size(kEnergyFields) * sizeof(double),
              "EnergyLedger changed: update kEnergyFields");

// Series rows per chunk: 1024 rows of 8 bytes is an 8 KiB chunk, small enough
// for short runs and few enough chunks for long ones.
constexpr hsize_t kSeriesChunkRows = 1024;

// File access for a run's file: through the journalled driver
// (io/h5_journal.hpp), so that the file on disk is always as one flush
// (every snapshot and checkpoint) left it, and a kill -9 at any moment leaves
// a file that opens with everything up to its last flush
// (docs/reliability.md). The metadata cache never evicts, so that the
// metadata goes to the driver at the flushes only and the pages it keeps in
// memory between two flushes are the raw data and little else. HDF5 allows
// evictions off only with the cache's automatic resizing off.
Handle run_file_access() {
  Handle fapl(check(H5Pcreate(H5P_FILE_ACCESS), "create file access list"), H5Pclose);
  set_journal_driver(fapl.get());
  H5AC_cache_config_t mdc;
  mdc.version = H5AC__CURR_CACHE_CONFIG_VERSION;
  check(H5Pget_mdc_config(fapl.get(), &mdc), "read the metadata cache config");
  mdc.evictions_enabled = false;
  mdc.incr_mode = H5C_incr__off;
  mdc.flash_incr_mode = H5C_flash_incr__off;
  mdc.decr_mode = H5C_decr__off;
  check(H5Pset_mdc_config(fapl.get(), &mdc), "set the metadata cache config");
  return fapl;
}

// Closes a run's file. The close commits what HDF5 writes in it; a commit
// that fails there (a full disk) leaves the file as its last flush left it,
// and is an output error, not a file presented as closed.
void close_run_file(Handle& file) {
  take_close_failure();
  file.reset();
  if (const std::string why = take_close_failure(); !why.empty()) throw OutputError("HDF5: cannot close " + why);
}

// A resumed run's writer opens what the run created before (existing = true).
Handle group(hid_t parent, const std::string& name, bool existing) {
  if (existing && H5Lexists(parent, name.c_str(), H5P_DEFAULT) > 0)
    return {check(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), "open group " + name), H5Gclose};
  return h5::group(parent, name);
}

// An extendible dataset of rows (1-D, or rows of `cols` values).
class Series {
public:
  Series() = default;
  // existing: open the dataset a run began (resumed), else create it.
  Series(hid_t parent, const std::string& name, hid_t type, hsize_t cols, bool existing = false)
      : type_(type), cols_(cols), name_(name) {
    if (existing) {
      d_ = Handle(check(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), "open dataset " + name), H5Dclose);
      path_ = object_path(d_.get());
      return;
    }
    const int rank = cols ? 2 : 1;
    const hsize_t dims[2] = {0, cols};
    const hsize_t maxdims[2] = {H5S_UNLIMITED, cols};
    Handle space(check(H5Screate_simple(rank, dims, maxdims), "create space"), H5Sclose);
    // Not compressed: a resumed run shrinks these to its checkpoint, which
    // rewrites the last chunk; a deflated chunk that a kill -9 left half
    // overwritten past the last flush no longer inflates (HDF5 1.10), a raw
    // one does. The snapshots, written once, are compressed.
    Handle dcpl(check(H5Pcreate(H5P_DATASET_CREATE), "create property list"), H5Pclose);
    const hsize_t chunk[2] = {kSeriesChunkRows, cols};
    check(H5Pset_chunk(dcpl.get(), rank, chunk), "set chunk");
    d_ = Handle(check(H5Dcreate2(parent, name.c_str(), type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                      "create dataset " + name),
                H5Dclose);
    path_ = object_path(d_.get());
    attr_string(d_.get(), "units", units_of(name));
  }
  // Closes the dataset, and opens it again in `file` (the same file, reopened).
  void close() { d_.reset(); }
  void reopen(hid_t file) {
    d_ = Handle(check(H5Dopen2(file, path_.c_str(), H5P_DEFAULT), "open dataset " + path_), H5Dclose);
  }
  hid_t id() const { return d_.get(); }
  bool integer() const { return H5Tget_class(type_) == H5T_INTEGER; }
  void append(const void* row, hsize_t row_index) {
    const int rank = cols_ ? 2 : 1;
    const hsize_t dims[2] = {row_index + 1, cols_};
    check(H5Dset_extent(d_.get(), dims), "extend " + name_);
    Handle fs(check(H5Dget_space(d_.get()), "get space"), H5Sclose);
    const hsize_t start[2] = {row_index, 0};
    const hsize_t count[2] = {1, cols_};
    check(H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), "select row");
    Handle ms(check(H5Screate_simple(rank, count, nullptr), "create space"), H5Sclose);
    check(H5Dwrite(d_.get(), type_, ms.get(), fs.get(), H5P_DEFAULT, row), "write " + name_);
  }
  // Drops the rows from `rows` on (those a resumed run writes again).
  void truncate(hsize_t rows) {
    const hsize_t dims[2] = {rows, cols_};
    check(H5Dset_extent(d_.get(), dims), "shrink " + name_);
  }

private:
  static std::string object_path(hid_t obj) {
    const ssize_t n = H5Iget_name(obj, nullptr, 0);
    if (n <= 0) h5_fail("get the path of a dataset");
    std::string p(static_cast<std::size_t>(n) + 1, '\0');
    H5Iget_name(obj, p.data(), p.size());
    p.resize(static_cast<std::size_t>(n));
    return p;
  }
  Handle d_;
  hid_t type_ = -1;
  hsize_t cols_ = 0;
  std::string name_;
  std::string path_;  // from the file's root, for reopen()
};

struct SnapshotInfo {
  std::string group;   // "0000003"
  std::int64_t step;
  double time_s;
  std::int64_t n;
  // Where the snapshot's group header lies in the file: a resume reads the
  // snapshot there, not through /snapshots, whose index later writes change
  // (rebuild_from_checkpoint).
  std::uint64_t header_address = 0;
};

std::uint64_t header_address(hid_t obj) {
  H5O_info_t oi;
  check(H5Oget_info2(obj, &oi, H5O_INFO_BASIC), "read an object's address");
  return oi.addr;
}

std::string snapshot_name(std::size_t index) {
  char buf[24];  // 7 digits, up to 20 for the largest index
  std::snprintf(buf, sizeof buf, "%07zu", index);
  return buf;
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string fmt17(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

template <class Layout>
std::string xdmf_text(const std::vector<SnapshotInfo>& snaps, const std::vector<Layout>& meshes,
                      const std::string& h5name) {
  std::ostringstream x;
  const auto item = [&](const std::string& path, std::int64_t n, int cols, const char* number_type) {
    x << "          <DataItem Dimensions=\"" << n;
    if (cols) x << ' ' << cols;
    x << "\" NumberType=\"" << number_type << "\" Precision=\"8\" Format=\"HDF\">" << xml_escape(h5name) << ":"
      << path << "</DataItem>\n";
  };
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!-- pfwheel particle snapshots: open in ParaView with the Xdmf3 reader (docs/output_format.md) -->\n"
    << "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n"
    << "  <Domain>\n"
    << "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& s : snaps) {
    const std::string g = "/snapshots/" + s.group;
    x << "      <Grid Name=\"snapshot_" << s.group << "\" GridType=\"Uniform\">\n"
      << "        <Time Value=\"" << fmt17(s.time_s) << "\"/>\n"
      << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << s.n << "\" NodesPerElement=\"1\">\n";
    item("/xdmf/polyvertex_" + std::to_string(s.n), s.n, 0, "Int");
    x << "        </Topology>\n"
      << "        <Geometry GeometryType=\"XYZ\">\n";
    item(g + "/position_m", s.n, 3, "Float");
    x << "        </Geometry>\n";
    const struct { const char* name; const char* ds; const char* type; int cols; const char* num; } attrs[] = {
        {"velocity_mps", "velocity_mps", "Vector", 3, "Float"},
        {"angular_velocity_radps", "angular_velocity_radps", "Vector", 3, "Float"},
        {"radius_m", "radius_m", "Scalar", 0, "Float"},
        {"id", "id", "Scalar", 0, "Int"},
    };
    for (const auto& a : attrs) {
      x << "        <Attribute Name=\"" << a.name << "\" AttributeType=\"" << a.type << "\" Center=\"Node\">\n";
      item(g + "/" + a.ds, s.n, a.cols, a.num);
      x << "        </Attribute>\n";
    }
    x << "      </Grid>\n";
  }
  x << "    </Grid>\n";
  // Each mesh its own temporal collection beside the particles' (ParaView
  // reads them as named blocks: particles, rim, carcass, carcass_links).
  for (const auto& mesh : meshes) {
    x << "    <Grid Name=\"" << xml_escape(mesh.name) << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const auto& s : snaps) {
      const std::string mg = "/snapshots/" + s.group + "/meshes/" + mesh.name;
      x << "      <Grid Name=\"" << xml_escape(mesh.name) << "_" << s.group << "\" GridType=\"Uniform\">\n"
        << "        <Time Value=\"" << fmt17(s.time_s) << "\"/>\n"
        << "        <Topology TopologyType=\"" << (mesh.nodes_per_cell == 3 ? "Triangle" : "Polyline")
        << "\" NumberOfElements=\"" << mesh.cells << "\" NodesPerElement=\"" << mesh.nodes_per_cell << "\">\n";
      item("/meshes/" + mesh.name + "/cells", mesh.cells, static_cast<int>(mesh.nodes_per_cell), "Int");
      x << "        </Topology>\n        <Geometry GeometryType=\"XYZ\">\n";
      item(mg + "/position_m", mesh.vertices, 3, "Float");
      x << "        </Geometry>\n";
      for (const std::string& v : mesh.cell_values) {
        x << "        <Attribute Name=\"" << xml_escape(v) << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n";
        item(mg + "/" + v, mesh.cells, 0, "Float");
        x << "        </Attribute>\n";
      }
      x << "      </Grid>\n";
    }
    x << "    </Grid>\n";
  }
  x << "  </Domain>\n</Xdmf>\n";
  return x.str();
}

}  // namespace

namespace {
// Adds the wall time of its scope to `total_s`.
class ScopeTimer {
public:
  explicit ScopeTimer(double& total_s) : total_s_(total_s), t0_(std::chrono::steady_clock::now()) {}
  ~ScopeTimer() { total_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
  ScopeTimer(const ScopeTimer&) = delete;
  ScopeTimer& operator=(const ScopeTimer&) = delete;

private:
  double& total_s_;
  std::chrono::steady_clock::time_point t0_;
};
}  // namespace

namespace {
// Stops before a write that would not fit, with a message that says so. A
// flush that fails half way (a full disk, the file size limit) leaves the
// file as the flush before left it, or a whole journal that the resume
// replays once there is room (io/h5_journal.hpp); a clean stop before it is
// still the clearer error. Checked
// before every snapshot against the free space of the folder and the
// process's file size limit, with room for the snapshot written raw (the
// most it can take) and a margin of 4 MiB for the series and the metadata.
// A disk filled by another process between the check and the write is not
// caught (docs/reliability.md).
void require_room(const std::filesystem::path& file, std::uint64_t bytes) {
  const std::uint64_t need = bytes + (std::uint64_t{4} << 20);
  std::error_code ec;
  const std::uint64_t size = std::filesystem::exists(file, ec) ? std::filesystem::file_size(file, ec) : 0;
  const auto mb = [](std::uint64_t b) { return std::to_string(b >> 20) + " MiB"; };
  struct statvfs fs {};
  if (::statvfs(file.parent_path().c_str(), &fs) == 0) {
    const std::uint64_t free_bytes = static_cast<std::uint64_t>(fs.f_bavail) * fs.f_frsize;
    if (free_bytes < need)
      throw OutputError("not enough room for the next snapshot in " + file.parent_path().string() + ": it needs up to " +
                        mb(need) + ", " + mb(free_bytes) + " are free (stopped before writing, so the file stays whole)");
  }
  struct rlimit lim {};
  if (::getrlimit(RLIMIT_FSIZE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY && size + need > lim.rlim_cur)
    throw OutputError("the next snapshot would take " + file.string() + " past the file size limit (ulimit -f) of " +
                      mb(lim.rlim_cur) + " (stopped before writing, so the file stays whole)");
}
}  // namespace

namespace {
// Copies every attribute of `from` onto `to` (types and shapes as they are).
void copy_attributes(hid_t from, hid_t to) {
  H5O_info_t oi;
  check(H5Oget_info2(from, &oi, H5O_INFO_NUM_ATTRS), "count an object's attributes");
  for (hsize_t i = 0; i < oi.num_attrs; ++i) {
    Handle a(check(H5Aopen_by_idx(from, ".", H5_INDEX_NAME, H5_ITER_INC, i, H5P_DEFAULT, H5P_DEFAULT), "open an attribute"),
             H5Aclose);
    const ssize_t len = H5Aget_name(a.get(), 0, nullptr);
    if (len < 0) h5_fail("read an attribute's name");
    std::string name(static_cast<std::size_t>(len) + 1, '\0');
    H5Aget_name(a.get(), name.size(), name.data());
    name.resize(static_cast<std::size_t>(len));
    Handle type(check(H5Aget_type(a.get()), "read the type of attribute " + name), H5Tclose);
    Handle space(check(H5Aget_space(a.get()), "read the shape of attribute " + name), H5Sclose);
    const hssize_t points = H5Sget_simple_extent_npoints(space.get());
    if (points < 0) h5_fail("read the shape of attribute " + name);
    const bool strings = H5Tis_variable_str(type.get()) > 0;  // the writers' only variable-length type
    std::vector<unsigned char> buf(static_cast<std::size_t>(points) * (strings ? sizeof(char*) : H5Tget_size(type.get())));
    check(H5Aread(a.get(), type.get(), buf.data()), "read attribute " + name);
    Handle b(check(H5Acreate2(to, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), "copy attribute " + name),
             H5Aclose);
    const herr_t rc = H5Awrite(b.get(), type.get(), buf.data());
    if (strings) H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, buf.data());
    check(rc, "copy attribute " + name);
  }
}

// The number of resumes behind a run's file (its root attribute "resumes"),
// or -1 if it does not open or has none.
std::int64_t resumes_of(const std::filesystem::path& file) {
  std::int64_t n = -1;
  H5E_BEGIN_TRY {
    const Handle f(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    const Handle a(f.get() < 0 ? -1 : H5Aopen(f.get(), "resumes", H5P_DEFAULT), H5Aclose);
    if (a.get() < 0 || H5Aread(a.get(), H5T_NATIVE_INT64, &n) < 0) n = -1;
  }
  H5E_END_TRY;
  return n;
}

// Rebuilds `source` as its checkpoint left it, into `target` (a new file):
// the root's attributes, every object beside /snapshots (the series and
// tables whole: the resumed writer shrinks them to the checkpoint's rows)
// and the checkpoint's snapshots, each read at its header's address.
// Nothing written after the checkpoint is read: a kill -9 inside a flush can
// leave /snapshots naming a snapshot whose header never reached the disk
// (seen once: "cannot delete snapshot 0000094"), and the snapshots written
// before it keep their headers where the checkpoint says. `source` is only
// read, so a resume that fails here leaves it as it was. Gives the new file
// `resumes` and each snapshot's header address in it.
void rebuild_from_checkpoint(const std::filesystem::path& source, const std::filesystem::path& target,
                             std::vector<SnapshotInfo>& snapshots, std::int64_t resumes) {
  const std::string name = source.string();
  const auto damaged = [&](const std::string& what) {
    return InputError(name, "", "", what + ": the output was damaged, the run cannot be resumed from it");
  };
  Handle old_file;
  H5E_BEGIN_TRY { old_file = Handle(H5Fopen(source.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose); }
  H5E_END_TRY;
  if (old_file.get() < 0) throw damaged("it does not open as HDF5");
  Handle new_file(check(H5Fcreate(target.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create " + target.string()),
                  H5Fclose);
  try {
    const hid_t from = old_file.get(), to = new_file.get();
    copy_attributes(from, to);
    attr_int64(to, "resumes", resumes);
    H5G_info_t gi;
    check(H5Gget_info(from, &gi), "list the root of " + name);
    for (hsize_t i = 0; i < gi.nlinks; ++i) {
      ssize_t len = -1;
      H5E_BEGIN_TRY { len = H5Lget_name_by_idx(from, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT); }
      H5E_END_TRY;
      if (len < 0) throw damaged("its root group does not list");
      std::string link(static_cast<std::size_t>(len) + 1, '\0');
      H5Lget_name_by_idx(from, ".", H5_INDEX_NAME, H5_ITER_INC, i, link.data(), link.size(), H5P_DEFAULT);
      link.resize(static_cast<std::size_t>(len));
      // /xdmf is written by finish(), again at the resumed run's end.
      if (link == "snapshots" || link == "xdmf") continue;
      herr_t rc = -1;
      H5E_BEGIN_TRY { rc = H5Ocopy(from, link.c_str(), to, link.c_str(), H5P_DEFAULT, H5P_DEFAULT); }
      H5E_END_TRY;
      if (rc < 0) throw damaged("/" + link + " does not read");
    }
    Handle snaps = h5::group(to, "snapshots");
    for (SnapshotInfo& s : snapshots) {
      const auto lost = [&] { return damaged("snapshot " + s.group + ", written before the checkpoint, does not read"); };
      hid_t id = -1;
      H5E_BEGIN_TRY { id = H5Oopen_by_addr(from, s.header_address); }
      H5E_END_TRY;
      if (id < 0) throw lost();
      const Handle obj(id, H5Oclose);
      std::int64_t step = -1;
      herr_t rc = -1;
      H5E_BEGIN_TRY {
        const Handle a(H5Aopen(obj.get(), "step", H5P_DEFAULT), H5Aclose);
        rc = a.get() < 0 ? -1 : H5Aread(a.get(), H5T_NATIVE_INT64, &step);
      }
      H5E_END_TRY;
      if (rc < 0) throw lost();
      if (step != s.step)
        throw InputError(name, "", "", "snapshot " + s.group + " is of step " + std::to_string(step) +
                                           ", the checkpoint's of step " + std::to_string(s.step) +
                                           ": this output is not the checkpoint's run");
      H5E_BEGIN_TRY { rc = H5Ocopy(obj.get(), ".", snaps.get(), s.group.c_str(), H5P_DEFAULT, H5P_DEFAULT); }
      H5E_END_TRY;
      if (rc < 0) throw lost();
      const Handle copy(check(H5Oopen(snaps.get(), s.group.c_str(), H5P_DEFAULT), "open snapshot " + s.group), H5Oclose);
      s.header_address = header_address(copy.get());
    }
    snaps.reset();
    check(H5Fflush(to, H5F_SCOPE_GLOBAL), "flush " + target.string());
  } catch (...) {
    new_file.reset();
    std::filesystem::remove(target);
    throw;
  }
}
}  // namespace

struct RunWriter::Impl {
  std::filesystem::path out_dir, partial, final_h5;
  RunInfo info;
  std::string config_file;
  Handle file, series_group, snapshots_group;
  Series step, time;
  std::vector<Series> energy;
  Series dissipated_total, particle_contacts, wall_contacts;
  std::vector<Series> wall_force, wall_torque;
  hsize_t rows = 0;
  SeriesSample last;
  bool have_last = false;
  std::vector<SnapshotInfo> snapshots;
  bool finished = false;
  struct Table {
    std::vector<Series> columns;
    std::vector<hsize_t> widths;
    hsize_t rows = 0;
  };
  std::vector<Table> tables;
  // The meshes of the run's snapshots (the same at every snapshot), for the XDMF.
  struct MeshLayout {
    std::string name;
    std::int64_t vertices = 0, cells = 0, nodes_per_cell = 0;
    std::vector<std::string> cell_values;
  };
  std::vector<MeshLayout> meshes;
  bool existing = false;                 // resumed: the file and its datasets exist
  // The resumes behind the file (its root attribute "resumes"): the
  // checkpoint's snapshot addresses are those of the file with its count.
  std::int64_t resumes = 0;
  std::vector<hsize_t> resumed_table_rows;  // per table, from the checkpoint
  // Wall time spent writing (this session's: a resumed run counts from its
  // resume), s, for summary.json's output_seconds.
  double snapshot_write_s = 0, series_write_s = 0, resume_rebuild_s = 0;
  std::int64_t reopens = 0;  // by flush_and_bound_cache, for summary.json

  void open_layout();
  std::vector<Series*> all_series();
  void flush_and_bound_cache(const std::string& what);
  std::size_t metadata_cache_bytes() const;
};

// Creates (or, resumed, opens) the series datasets.
void RunWriter::Impl::open_layout() {
  const hid_t root = file.get();
  series_group = group(root, "series", existing);
  const hid_t sg = series_group.get();
  step = Series(sg, "step", H5T_NATIVE_INT64, 0, existing);
  time = Series(sg, "time_s", H5T_NATIVE_DOUBLE, 0, existing);
  Handle eg = group(sg, "energy", existing);
  for (const auto& f : kEnergyFields) energy.emplace_back(eg.get(), f.name, H5T_NATIVE_DOUBLE, 0, existing);
  dissipated_total = Series(eg.get(), "dissipated_total_j", H5T_NATIVE_DOUBLE, 0, existing);
  particle_contacts = Series(sg, "particle_contacts", H5T_NATIVE_INT64, 0, existing);
  wall_contacts = Series(sg, "wall_contacts", H5T_NATIVE_INT64, 0, existing);
  Handle wg = group(sg, "walls", existing);
  for (const auto& name : info.wall_names) {
    Handle w = group(wg.get(), name, existing);
    wall_force.emplace_back(w.get(), "force_n", H5T_NATIVE_DOUBLE, 3, existing);
    wall_torque.emplace_back(w.get(), "torque_nm", H5T_NATIVE_DOUBLE, 3, existing);
  }
  snapshots_group = group(root, "snapshots", existing);
}

std::vector<Series*> RunWriter::Impl::all_series() {
  std::vector<Series*> out{&step, &time, &dissipated_total, &particle_contacts, &wall_contacts};
  for (auto* list : {&energy, &wall_force, &wall_torque})
    for (Series& x : *list) out.push_back(&x);
  return out;
}

// Flushes the file (a kill -9 after it keeps everything written so far) and,
// where the metadata cache has grown past kMetadataCacheBoundBytes, closes and
// reopens the file. The cache never evicts (run_file_access), so it holds the
// metadata of every object written since the file was opened: about 35 kB of
// HDF5's accounting, and 360 kB of resident memory, per snapshot (measured on
// small.yaml with a snapshot every 40 steps). A real-modulus drop writes
// twelve times the softened one's snapshots, and its memory grew with them.
// After a flush every entry is clean, so the close writes nothing more and
// the reopened file starts with an empty cache.
void RunWriter::Impl::flush_and_bound_cache(const std::string& what) {
  check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flush " + what);
  if (metadata_cache_bytes() <= RunWriter::kMetadataCacheBoundBytes) return;
  std::vector<Series*> open = all_series();
  for (Table& t : tables)
    for (Series& c : t.columns) open.push_back(&c);
  for (Series* x : open) x->close();
  series_group.reset();
  snapshots_group.reset();
  close_run_file(file);
  const Handle fapl = run_file_access();
  file = Handle(check(H5Fopen(partial.c_str(), H5F_ACC_RDWR, fapl.get()), "reopen " + partial.string()), H5Fclose);
  for (Series* x : open) x->reopen(file.get());
  series_group = Handle(check(H5Gopen2(file.get(), "series", H5P_DEFAULT), "open group series"), H5Gclose);
  snapshots_group = Handle(check(H5Gopen2(file.get(), "snapshots", H5P_DEFAULT), "open group snapshots"), H5Gclose);
  ++reopens;
}

namespace {
template <class Archive, class Impl>
void writer_fields(Archive& ar, Impl& m) {
  ar.field("resumes", m.resumes);
  ar.field("rows", m.rows);
  ar.field("have_last", m.have_last);
  ar.field("last.step", m.last.step);
  ar.field("last.time_s", m.last.time_s);
  ar.field("last.energy", m.last.energy);
  ar.field("last.particle_contacts", m.last.particle_contacts);
  ar.field("last.wall_contacts", m.last.wall_contacts);
  ar.field("last.wall_loads", m.last.wall_loads);
  std::vector<std::int64_t> steps, counts;
  std::vector<double> times;
  std::vector<std::uint64_t> addresses;
  for (const SnapshotInfo& x : m.snapshots) {
    steps.push_back(x.step);
    counts.push_back(x.n);
    times.push_back(x.time_s);
    addresses.push_back(x.header_address);
  }
  ar.field("snapshot_steps", steps);
  ar.field("snapshot_times_s", times);
  ar.field("snapshot_particles", counts);
  ar.field("snapshot_header_addresses", addresses);
  std::vector<std::string> mesh_names, mesh_values;
  std::vector<std::int64_t> mesh_sizes;  // vertices, cells, nodes per cell of each
  for (const auto& x : m.meshes) {
    mesh_names.push_back(x.name);
    std::string v;
    for (const auto& c : x.cell_values) v += (v.empty() ? "" : ",") + c;
    mesh_values.push_back(v);
    mesh_sizes.insert(mesh_sizes.end(), {x.vertices, x.cells, x.nodes_per_cell});
  }
  ar.field("mesh_names", mesh_names);
  ar.field("mesh_cell_values", mesh_values);
  ar.field("mesh_sizes", mesh_sizes);
  if (mesh_sizes.size() != 3 * mesh_names.size() || mesh_values.size() != mesh_names.size())
    throw state::MismatchError("the writer's mesh lists differ in length");
  if constexpr (std::is_same_v<Archive, state::Reader>) {
    m.meshes.clear();
    for (std::size_t k = 0; k < mesh_names.size(); ++k) {
      typename std::decay_t<decltype(m.meshes)>::value_type x;
      x.name = mesh_names[k];
      x.vertices = mesh_sizes[3 * k], x.cells = mesh_sizes[3 * k + 1], x.nodes_per_cell = mesh_sizes[3 * k + 2];
      std::stringstream ss(mesh_values[k]);
      for (std::string c; std::getline(ss, c, ',');) x.cell_values.push_back(c);
      m.meshes.push_back(std::move(x));
    }
  }
  if (steps.size() != times.size() || steps.size() != counts.size() || steps.size() != addresses.size())
    throw state::MismatchError("the writer's snapshot lists differ in length");
  if constexpr (std::is_same_v<Archive, state::Reader>) {
    m.snapshots.clear();
    for (std::size_t k = 0; k < steps.size(); ++k)
      m.snapshots.push_back({snapshot_name(k), steps[k], times[k], counts[k], addresses[k]});
  }
}
}  // namespace

void RunWriter::save_state(state::Writer& w) const {
  const Impl& m = *impl_;
  writer_fields(w, m);
  std::vector<hsize_t> table_rows;
  for (const Impl::Table& t : m.tables) table_rows.push_back(t.rows);
  w.field("table_rows", table_rows);
}

RunWriter::RunWriter(const std::filesystem::path& out_dir, const SceneConfig& cfg, const RunInfo& info)
    : RunWriter(out_dir, cfg.source_file, cfg.source_text, info) {}

RunWriter::RunWriter(const std::filesystem::path& out_dir, const std::string& config_file,
                     const std::string& config_text, const RunInfo& info)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.out_dir = out_dir;
  m.info = info;
  m.config_file = config_file;
  // Before anything is written: an output folder that cannot be made is a bad --out.
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec || !std::filesystem::is_directory(out_dir))
    throw InputError(out_dir.string(), "", "", "cannot create the output folder: " + (ec ? ec.message() : "not a directory"));
  m.partial = out_dir / "run.h5.partial";
  m.final_h5 = out_dir / "run.h5";
  // Results of an earlier run in the same folder would otherwise sit beside
  // this run's partial file and be taken for its results (or, the file an
  // earlier resume kept, take its space).
  for (const char* stale : {"run.h5", "run.xdmf", "summary.json", kResumeSourceName})
    std::filesystem::remove(out_dir / stale);
  std::filesystem::remove(temp_path_for(m.partial));  // a resume's rebuild, killed before it was renamed

  const Handle fapl = run_file_access();
  m.file = Handle(check(H5Fcreate(m.partial.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()),
                        "create " + m.partial.string()),
                  H5Fclose);
  const hid_t root = m.file.get();
  attr_string(root, "config_text", config_text);
  attr_string(root, "config_file", config_file);
  attr_string(root, "code_version", info.code_version);
  attr_int64(root, "threads", info.threads);
  attr_double(root, "time_step_s", info.time_step_s);
  attr_double(root, "rayleigh_time_s", info.rayleigh_time_s);
  attr_int64(root, "particles", info.particles);
  attr_strings(root, "wall_names", info.wall_names);
  attr_string(root, "command_line", info.command_line);
  attr_string(root, "snapshot_compression", info.compress_snapshots ? "gzip level 4 after shuffle" : "none");
  attr_string(root, "status", "running");
  attr_int64(root, "resumes", 0);
  m.open_layout();
}

RunWriter::RunWriter(ResumeTag, const std::filesystem::path& out_dir, const std::string& config_file,
                     const RunInfo& info, const std::string& writer_state)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.out_dir = out_dir;
  m.info = info;
  m.config_file = config_file;
  m.existing = true;
  m.partial = out_dir / "run.h5.partial";
  m.final_h5 = out_dir / "run.h5";
  state::Reader r(writer_state, (out_dir / kCheckpointFileName).string());
  writer_fields(r, m);
  r.field("table_rows", m.resumed_table_rows);
  // A run stopped by a signal finished its file as run.h5 (status
  // "interrupted"): it goes on as the partial file again.
  if (!std::filesystem::exists(m.partial) && std::filesystem::exists(m.final_h5))
    std::filesystem::rename(m.final_h5, m.partial);
  for (const char* stale : {"run.h5", "run.xdmf", "summary.json"}) std::filesystem::remove(out_dir / stale);
  // A run killed inside a flush left the flush in the partial file's
  // journal: replayed if whole, else dropped (the file is then as the flush
  // before left it). Either way the file is whole before it is read.
  recover_journal(m.partial);
  // The file the checkpoint's addresses are in: the partial file, or the one
  // an earlier resume rebuilt it from, when that resume was stopped before
  // its first checkpoint (discard_resume_source).
  const std::filesystem::path before = out_dir / kResumeSourceName;
  std::filesystem::path source;
  for (const auto& p : {m.partial, before})
    if (source.empty() && std::filesystem::exists(p) && resumes_of(p) == m.resumes) source = p;
  if (source.empty()) {
    if (!std::filesystem::exists(m.partial) && !std::filesystem::exists(before))
      throw InputError(m.partial.string(), "", "", "missing: the run's output to resume is not in " + out_dir.string());
    throw InputError(m.partial.string(), "resumes", std::to_string(resumes_of(m.partial)),
                     "is not the output that the checkpoint was written with (that one had been resumed " +
                         std::to_string(m.resumes) + " times): it does not open, or it is another run's");
  }
  // Built beside, then in place: a kill at any moment leaves the source.
  const std::filesystem::path rebuilt = temp_path_for(m.partial);
  {
    const ScopeTimer timer(m.resume_rebuild_s);
    rebuild_from_checkpoint(source, rebuilt, m.snapshots, m.resumes + 1);
    if (source == m.partial) {
      std::filesystem::rename(m.partial, before);
      sync_folder_of(before);
    }
    publish_durably(rebuilt, m.partial);
  }
  ++m.resumes;
  const Handle fapl = run_file_access();
  m.file = Handle(check(H5Fopen(m.partial.c_str(), H5F_ACC_RDWR, fapl.get()), "open " + m.partial.string()), H5Fclose);
  const hid_t root = m.file.get();
  attr_string(root, "status", "running");
  attr_string(root, "resumed_command_line", info.command_line);
  attr_int64(root, "threads", info.threads);
  m.open_layout();
  // The rows written after the checkpoint are written again by the resumed
  // run (the tables' in add_table).
  for (Series* x : m.all_series()) x->truncate(m.rows);
}

RunWriter::~RunWriter() = default;  // Impl's handles close the file; run.h5.partial stays.

const std::filesystem::path& RunWriter::out_dir() const { return impl_->out_dir; }

void RunWriter::append_series(const SeriesSample& s) {
  Impl& m = *impl_;
  const ScopeTimer timer(m.series_write_s);
  if (m.finished) throw std::logic_error("RunWriter::append_series after finish");
  if (s.wall_loads.size() != m.info.wall_names.size())
    throw std::invalid_argument("RunWriter::append_series: " + std::to_string(s.wall_loads.size()) +
                                " wall loads for " + std::to_string(m.info.wall_names.size()) + " walls");
  const hsize_t r = m.rows;
  m.step.append(&s.step, r);
  m.time.append(&s.time_s, r);
  for (std::size_t i = 0; i < std::size(kEnergyFields); ++i) m.energy[i].append(&(s.energy.*kEnergyFields[i].member), r);
  const double total = s.energy.dissipated_total_j();
  m.dissipated_total.append(&total, r);
  m.particle_contacts.append(&s.particle_contacts, r);
  m.wall_contacts.append(&s.wall_contacts, r);
  for (std::size_t w = 0; w < s.wall_loads.size(); ++w) {
    m.wall_force[w].append(s.wall_loads[w].force_n.data(), r);
    m.wall_torque[w].append(s.wall_loads[w].torque_nm.data(), r);
  }
  m.rows = r + 1;
  m.last = s;
  m.have_last = true;
}

int RunWriter::add_table(const std::string& group_name, const std::vector<Column>& columns) {
  Impl& m = *impl_;
  Handle g = group(m.file.get(), group_name, m.existing);
  Impl::Table t;
  for (const Column& c : columns) {
    t.columns.emplace_back(g.get(), c.name, c.integer ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE,
                           static_cast<hsize_t>(c.width), m.existing);
    if (!c.codes.empty() && !m.existing) attr_string(t.columns.back().id(), "codes", c.codes);
    t.widths.push_back(static_cast<hsize_t>(c.width));
  }
  if (m.existing) {
    if (m.tables.size() >= m.resumed_table_rows.size())
      throw state::MismatchError("the checkpoint's writer has " + std::to_string(m.resumed_table_rows.size()) +
                                 " tables; the resumed run adds more");
    t.rows = m.resumed_table_rows[m.tables.size()];
    for (Series& c : t.columns) c.truncate(t.rows);
  }
  m.tables.push_back(std::move(t));
  return static_cast<int>(m.tables.size() - 1);
}

void RunWriter::append_row(int table, const std::vector<double>& values) {
  const ScopeTimer timer(impl_->series_write_s);
  Impl& m = *impl_;
  if (m.finished) throw std::logic_error("RunWriter::append_row after finish");
  Impl::Table& t = m.tables.at(static_cast<std::size_t>(table));
  std::size_t need = 0;
  for (hsize_t w : t.widths) need += w ? w : 1;
  if (values.size() != need)
    throw std::invalid_argument("RunWriter::append_row: " + std::to_string(values.size()) + " values for " +
                                std::to_string(need));
  std::size_t at = 0;
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    const std::size_t w = t.widths[c] ? t.widths[c] : 1;
    if (t.columns[c].integer()) {  // counts and codes: whole numbers by construction
      std::vector<std::int64_t> v(values.begin() + static_cast<std::ptrdiff_t>(at),
                                  values.begin() + static_cast<std::ptrdiff_t>(at + w));
      t.columns[c].append(v.data(), t.rows);
    } else {
      t.columns[c].append(values.data() + at, t.rows);
    }
    at += w;
  }
  ++t.rows;
}

void RunWriter::set_attribute(const std::string& name, double value) { attr_double(impl_->file.get(), name.c_str(), value); }
void RunWriter::set_attribute(const std::string& name, const std::vector<double>& values) {
  attr_doubles(impl_->file.get(), name.c_str(), values);
}
void RunWriter::set_attribute(const std::string& name, const std::string& value) {
  attr_string(impl_->file.get(), name.c_str(), value);
}
std::size_t RunWriter::Impl::metadata_cache_bytes() const {
  std::size_t max_b = 0, min_clean_b = 0, cur_b = 0;
  int entries = 0;
  check(H5Fget_mdc_size(file.get(), &max_b, &min_clean_b, &cur_b, &entries), "read the metadata cache size");
  return cur_b;
}
std::size_t RunWriter::metadata_cache_bytes() const { return impl_->metadata_cache_bytes(); }
std::int64_t RunWriter::file_reopens() const { return impl_->reopens; }

void RunWriter::flush() { impl_->flush_and_bound_cache(impl_->partial.string()); }

void RunWriter::discard_resume_source() {
  const std::filesystem::path before = impl_->out_dir / kResumeSourceName;
  std::error_code ec;
  if (std::filesystem::remove(before, ec)) sync_folder_of(before);
}

void RunWriter::write_meshes(std::int64_t snapshot_group, const std::vector<MeshFrame>& meshes) {
  Impl& m = *impl_;
  std::vector<Impl::MeshLayout> layout;
  Handle all_cells = group(m.file.get(), "meshes", /*existing=*/true);
  Handle sg = group(snapshot_group, "meshes");
  for (const MeshFrame& f : meshes) {
    Impl::MeshLayout l;
    l.name = f.name;
    l.vertices = static_cast<std::int64_t>(f.vertices_m.size() / 3);
    l.nodes_per_cell = f.nodes_per_cell;
    l.cells = static_cast<std::int64_t>(f.cells.size()) / f.nodes_per_cell;
    Handle cg = group(all_cells.get(), f.name, /*existing=*/true);
    if (H5Lexists(cg.get(), "cells", H5P_DEFAULT) <= 0) {  // once per run (a resumed run has them)
      write_dataset(cg.get(), "cells", H5T_STD_I64LE, H5T_NATIVE_INT64, f.cells.data(), static_cast<hsize_t>(l.cells),
                    static_cast<hsize_t>(f.nodes_per_cell), true);
      attr_string(cg.get(), "topology", f.nodes_per_cell == 3 ? "Triangle" : "Polyline");
      Handle d(check(H5Dopen2(cg.get(), "cells", H5P_DEFAULT), "open dataset cells"), H5Dclose);
      attr_string(d.get(), "units", "1");
    }
    Handle mg = group(sg.get(), f.name);
    write_dataset(mg.get(), "position_m", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, f.vertices_m.data(),
                  static_cast<hsize_t>(l.vertices), 3, m.info.compress_snapshots);
    set_units(mg.get(), "position_m");
    for (const auto& [name, values] : f.cell_values) {
      if (static_cast<std::int64_t>(values.size()) != l.cells)
        throw std::invalid_argument("RunWriter: mesh " + f.name + " value " + name + " has " +
                                    std::to_string(values.size()) + " values for " + std::to_string(l.cells) + " cells");
      write_dataset(mg.get(), name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, values.data(), static_cast<hsize_t>(l.cells), 0,
                    m.info.compress_snapshots);
      set_units(mg.get(), name);
      l.cell_values.push_back(name);
    }
    layout.push_back(std::move(l));
  }
  m.meshes = std::move(layout);
}

void RunWriter::write_snapshot(std::int64_t step, double time_s, const Particles& p,
                               const std::vector<MeshFrame>& meshes) {
  Impl& m = *impl_;
  const ScopeTimer timer(m.snapshot_write_s);
  if (m.finished) throw std::logic_error("RunWriter::write_snapshot after finish");
  const std::size_t n = p.size();
  std::uint64_t raw_bytes = n * 14 * sizeof(double);  // id, radius and three vectors a particle
  for (const MeshFrame& f : meshes)
    raw_bytes += (f.vertices_m.size() + f.cells.size() + f.cell_values.size() * f.cells.size()) * sizeof(double);
  require_room(m.partial, raw_bytes);
  // The core keeps particles in a spatially sorted order; outputs are by id.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  std::vector<std::int64_t> id(n);
  std::vector<double> r(n), pos(3 * n), vel(3 * n), ang(3 * n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = order[k];
    id[k] = p.id[i];
    r[k] = p.radius_m[i];
    pos[3 * k] = p.x_m[i], pos[3 * k + 1] = p.y_m[i], pos[3 * k + 2] = p.z_m[i];
    vel[3 * k] = p.vx_mps[i], vel[3 * k + 1] = p.vy_mps[i], vel[3 * k + 2] = p.vz_mps[i];
    ang[3 * k] = p.wx_radps[i], ang[3 * k + 1] = p.wy_radps[i], ang[3 * k + 2] = p.wz_radps[i];
  }
  const std::string name = snapshot_name(m.snapshots.size());
  Handle g = group(m.snapshots_group.get(), name);
  const hsize_t hn = n;
  const auto put = [&](const char* ds, hid_t file_type, hid_t mem_type, const void* data, hsize_t cols) {
    write_dataset(g.get(), ds, file_type, mem_type, data, hn, cols, m.info.compress_snapshots);
    set_units(g.get(), ds);
  };
  put("id", H5T_STD_I64LE, H5T_NATIVE_INT64, id.data(), 0);
  put("position_m", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, pos.data(), 3);
  put("velocity_mps", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, vel.data(), 3);
  put("angular_velocity_radps", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ang.data(), 3);
  put("radius_m", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, r.data(), 0);
  if (!meshes.empty()) write_meshes(g.get(), meshes);
  attr_int64(g.get(), "step", step);
  attr_double(g.get(), "time_s", time_s);
  const std::uint64_t address = header_address(g.get());
  g.reset();  // closed before the flush, which may reopen the file
  // A killed run keeps everything up to here.
  m.flush_and_bound_cache(m.partial.string());
  m.snapshots.push_back({name, step, time_s, static_cast<std::int64_t>(n), address});
}

void RunWriter::finish(const RunSummary& s) {
  Impl& m = *impl_;
  if (m.finished) throw std::logic_error("RunWriter::finish called twice");
  // The run loop's outcomes (run/run_loop.hpp): a run that stopped itself
  // (escaped spheres, a failed drop) still gets its file and its summary.
  if (s.status != "completed" && s.status != "interrupted" && s.status != "escaped" &&
      s.status.rfind("failed: ", 0) != 0 && s.status.rfind("unstable: ", 0) != 0)
    throw std::invalid_argument("RunWriter::finish: status '" + s.status +
                                "' is not completed, interrupted, escaped, failed: <why> or unstable: <why>");
  const hid_t root = m.file.get();
  attr_double(root, "wall_seconds", s.wall_seconds);
  attr_double(root, "simulated_seconds", s.simulated_seconds);
  attr_int64(root, "steps", s.steps);
  attr_double(root, "particle_steps_per_s", s.particle_steps_per_s);
  attr_string(root, "status", s.status);

  // XDMF's Polyvertex topology takes explicit connectivity: 0..n-1, one
  // dataset per particle count (one in a run whose count does not change).
  {
    Handle xg = group(root, "xdmf");
    std::map<std::int64_t, bool> done;
    for (const auto& snap : m.snapshots) {
      if (done[snap.n]) continue;
      done[snap.n] = true;
      std::vector<std::int64_t> idx(static_cast<std::size_t>(snap.n));
      std::iota(idx.begin(), idx.end(), std::int64_t{0});
      const std::string pv = "polyvertex_" + std::to_string(snap.n);
      write_dataset(xg.get(), pv, H5T_STD_I64LE, H5T_NATIVE_INT64, idx.data(), static_cast<hsize_t>(snap.n), 0);
      set_units(xg.get(), pv);
    }
  }

  // Close every handle before the rename (datasets, groups, then the file).
  m.step = Series();
  m.time = Series();
  m.energy.clear();
  m.dissipated_total = Series();
  m.particle_contacts = Series();
  m.wall_contacts = Series();
  m.wall_force.clear();
  m.wall_torque.clear();
  m.series_group.reset();
  m.snapshots_group.reset();
  check(H5Fflush(root, H5F_SCOPE_GLOBAL), "flush " + m.partial.string());
  close_run_file(m.file);
  m.finished = true;
  std::filesystem::rename(m.partial, m.final_h5);

  write_text_atomic(m.out_dir / "run.xdmf", xdmf_text(m.snapshots, m.meshes, "run.h5"));

  nlohmann::json j;
  j["particles"] = m.info.particles;
  j["steps"] = s.steps;
  j["threads"] = m.info.threads;
  j["wall_seconds"] = s.wall_seconds;
  j["simulated_seconds"] = s.simulated_seconds;
  j["particle_steps_per_s"] = s.particle_steps_per_s;
  j["status"] = s.status;
  j["code_version"] = m.info.code_version;
  j["time_step_s"] = m.info.time_step_s;
  j["config_file"] = m.config_file;
  j["series_rows"] = m.rows;
  j["snapshots"] = m.snapshots.size();
  j["snapshot_compression"] = m.info.compress_snapshots ? "gzip" : "none";
  j["output_seconds"] = {
      {"snapshots_s", m.snapshot_write_s}, {"series_s", m.series_write_s}, {"resume_rebuild_s", m.resume_rebuild_s}};
  j["run_h5_bytes"] = static_cast<std::int64_t>(std::filesystem::file_size(m.final_h5));
  nlohmann::json e = nlohmann::json::object();
  if (m.have_last) {
    for (const auto& f : kEnergyFields) e[f.name] = m.last.energy.*f.member;
    e["dissipated_total_j"] = m.last.energy.dissipated_total_j();
    e["step"] = m.last.step;
    e["time_s"] = m.last.time_s;
  }
  j["final_energies"] = e;  // {} when no series row was written
  if (s.extra.is_object()) j.update(s.extra);
  else if (!s.extra.is_null()) j["extra"] = s.extra;
  write_summary_json(m.out_dir / "summary.json", j);
}

void RunWriter::write_summary_json(const std::filesystem::path& path, const nlohmann::json& j) {
  write_text_atomic(path, json_text(j) + "\n");
}

}  // namespace pfw::io
