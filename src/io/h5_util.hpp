#pragma once
// The few HDF5 C-library calls that pfwheel's writers share (run.h5,
// sweep.h5): handles closed on scope exit, errors as exceptions, UTF-8
// string attributes, fixed-size datasets. Private to src/io.
#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/output_error.hpp"

namespace pfw::io::h5 {

// The operating system's reason in HDF5's error stack (a failed write names
// errno's text there, "No space left on device"), or "".
inline std::string h5_system_reason() {
  std::string reason;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* e, void* out) -> herr_t {
        auto& r = *static_cast<std::string*>(out);
        if (!r.empty() || !e->desc) return 0;
        const std::string d = e->desc;
        const std::string key = "error message = '";
        const std::size_t k = d.find(key);
        if (k != std::string::npos) r = d.substr(k + key.size(), d.find('\'', k + key.size()) - k - key.size());
        return 0;
      },
      &reason);
  return reason;
}

// Every HDF5 failure of a writer is an output that could not be written.
[[noreturn]] inline void h5_fail(const std::string& what) {
  const std::string why = h5_system_reason();
  throw OutputError("HDF5: cannot " + what + (why.empty() ? "" : " (" + why + ")"));
}

inline hid_t check(hid_t id, const std::string& what) {
  if (id < 0) h5_fail(what);
  return id;
}
inline void check(herr_t rc, const std::string& what) {
  if (rc < 0) h5_fail(what);
}

// An HDF5 handle closed on scope exit.
class Handle {
public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      close_ = o.close_;
      o.id_ = -1;
    }
    return *this;
  }
  ~Handle() { reset(); }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }
  hid_t get() const { return id_; }

private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

inline Handle group(hid_t parent, const std::string& name) {
  return {check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create group " + name),
          H5Gclose};
}
inline void delete_attr_if_any(hid_t obj, const char* name) {
  if (H5Aexists(obj, name) > 0) check(H5Adelete(obj, name), std::string("replace attribute ") + name);
}

// Strings are variable-length UTF-8: h5py reads them as str, and a long
// config text lives in the global heap (no 64 KiB attribute limit).
inline void attr_string(hid_t obj, const char* name, const std::string& value) {
  delete_attr_if_any(obj, name);
  Handle type(check(H5Tcopy(H5T_C_S1), "copy string type"), H5Tclose);
  check(H5Tset_size(type.get(), H5T_VARIABLE), "set string size");
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "set string charset");
  Handle space(check(H5Screate(H5S_SCALAR), "create scalar space"), H5Sclose);
  Handle a(check(H5Acreate2(obj, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                 std::string("create attribute ") + name),
           H5Aclose);
  const char* p = value.c_str();
  check(H5Awrite(a.get(), type.get(), &p), std::string("write attribute ") + name);
}

inline void attr_strings(hid_t obj, const char* name, const std::vector<std::string>& values) {
  delete_attr_if_any(obj, name);
  Handle type(check(H5Tcopy(H5T_C_S1), "copy string type"), H5Tclose);
  check(H5Tset_size(type.get(), H5T_VARIABLE), "set string size");
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "set string charset");
  const hsize_t n = values.size();
  Handle space(check(H5Screate_simple(1, &n, nullptr), "create space"), H5Sclose);
  Handle a(check(H5Acreate2(obj, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                 std::string("create attribute ") + name),
           H5Aclose);
  std::vector<const char*> p;
  for (const auto& v : values) p.push_back(v.c_str());
  if (n > 0) check(H5Awrite(a.get(), type.get(), p.data()), std::string("write attribute ") + name);
}

template <class T>
inline void attr_scalar(hid_t obj, const char* name, hid_t type, T value) {
  delete_attr_if_any(obj, name);
  Handle space(check(H5Screate(H5S_SCALAR), "create scalar space"), H5Sclose);
  Handle a(check(H5Acreate2(obj, name, type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                 std::string("create attribute ") + name),
           H5Aclose);
  check(H5Awrite(a.get(), type, &value), std::string("write attribute ") + name);
}
inline void attr_double(hid_t obj, const char* name, double v) { attr_scalar(obj, name, H5T_NATIVE_DOUBLE, v); }
inline void attr_int64(hid_t obj, const char* name, std::int64_t v) { attr_scalar(obj, name, H5T_NATIVE_INT64, v); }

// Gzip level of the run's snapshots and sweep tables (with the shuffle filter,
// which groups the bytes of each significance together first): level 4 is
// the usual knee of size against time (docs/output_format.md has both measured).
inline constexpr unsigned kDeflateLevel = 4;

// A dataset creation list, chunked by `chunk_rows` rows of `cols` values
// (cols 0: 1-D), shuffled and deflated.
inline Handle compressed_layout(int rank, hsize_t chunk_rows, hsize_t cols) {
  Handle dcpl(check(H5Pcreate(H5P_DATASET_CREATE), "create property list"), H5Pclose);
  const hsize_t chunk[2] = {chunk_rows, cols};
  check(H5Pset_chunk(dcpl.get(), rank, chunk), "set chunk");
  check(H5Pset_shuffle(dcpl.get()), "set shuffle");
  check(H5Pset_deflate(dcpl.get(), kDeflateLevel), "set deflate");
  return dcpl;
}

// A fixed-size dataset written in one go: n rows of `cols` values (cols 0:
// 1-D); compressed: chunked, shuffled and deflated (chunks of up to 64 Ki rows).
inline void write_dataset(hid_t parent, const std::string& name, hid_t file_type, hid_t mem_type, const void* data,
                          hsize_t n, hsize_t cols, bool compressed = false) {
  const hsize_t dims[2] = {n, cols};
  const int rank = cols ? 2 : 1;
  Handle space(check(H5Screate_simple(rank, dims, nullptr), "create space"), H5Sclose);
  Handle dcpl = compressed && n > 0 ? compressed_layout(rank, std::min<hsize_t>(n, 65536), cols)
                                    : Handle(check(H5Pcreate(H5P_DATASET_CREATE), "create property list"), H5Pclose);
  Handle d(check(H5Dcreate2(parent, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                 "create dataset " + name),
           H5Dclose);
  if (n > 0) check(H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write dataset " + name);
}

inline void attr_doubles(hid_t obj, const char* name, const std::vector<double>& values) {
  delete_attr_if_any(obj, name);
  const hsize_t n = values.size();
  Handle space(check(H5Screate_simple(1, &n, nullptr), "create space"), H5Sclose);
  Handle a(check(H5Acreate2(obj, name, H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                 std::string("create attribute ") + name),
           H5Aclose);
  if (n > 0) check(H5Awrite(a.get(), H5T_NATIVE_DOUBLE, values.data()), std::string("write attribute ") + name);
}

// The unit of a dataset from its name's suffix (the names carry their units,
// the `units` attribute says them for tools that read attributes); counts,
// codes and ids are "1". A name with no known suffix is a programming error:
// every dataset pfwheel writes has a unit.
inline std::string units_of(const std::string& name) {
  static const std::pair<const char*, const char*> kSuffixes[] = {
      {"_mps2", "m/s^2"}, {"_radps", "rad/s"}, {"_mps", "m/s"}, {"_rpm", "rpm"}, {"_rad", "rad"}, {"_deg", "degree"},
      {"_nm", "N m"},     {"_n", "N"},         {"_j", "J"},     {"_kg", "kg"},   {"_hz", "Hz"},   {"_m", "m"},
      {"_s", "s"},        {"_frac", "1"},      {"_pct", "%"}};
  for (const auto& [suffix, unit] : kSuffixes) {
    const std::string sfx = suffix;
    if (name.size() > sfx.size() && name.compare(name.size() - sfx.size(), sfx.size(), sfx) == 0) return unit;
  }
  static const char* kCounts[] = {"step", "id", "particle_contacts", "wall_contacts", "phase", "escaped"};
  for (const char* c : kCounts)
    if (name == c) return "1";
  if (name.rfind("polyvertex_", 0) == 0) return "1";
  throw std::logic_error("HDF5 dataset " + name + " has no unit: give its name a unit suffix (h5_util.hpp)");
}

// A 1-D dataset of variable-length UTF-8 strings.
inline void write_strings(hid_t parent, const std::string& name, const std::vector<std::string>& values) {
  Handle type(check(H5Tcopy(H5T_C_S1), "copy string type"), H5Tclose);
  check(H5Tset_size(type.get(), H5T_VARIABLE), "set string size");
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "set string charset");
  std::vector<const char*> p;
  for (const auto& v : values) p.push_back(v.c_str());
  write_dataset(parent, name, type.get(), type.get(), p.data(), values.size(), 0);
}

// The `units` attribute of the dataset parent/name, from its name.
inline void set_units(hid_t parent, const std::string& name) {
  Handle d(check(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), "open dataset " + name), H5Dclose);
  attr_string(d.get(), "units", units_of(name));
}

}  // namespace pfw::io::h5
