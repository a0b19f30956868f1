#pragma once
// The few HDF5 C-library calls that pfwheel's writers share (run.h5,
// sweep.h5): handles closed on scope exit, errors as exceptions, UTF-8
// string attributes, fixed-size datasets. Private to src/io.
#include <hdf5.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace pfw::io::h5 {

[[noreturn]] inline void h5_fail(const std::string& what) { throw std::runtime_error("HDF5: cannot " + what); }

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

// A fixed-size dataset written in one go: n rows of `cols` values (cols 0: 1-D).
inline void write_dataset(hid_t parent, const std::string& name, hid_t file_type, hid_t mem_type, const void* data,
                   hsize_t n, hsize_t cols) {
  const hsize_t dims[2] = {n, cols};
  Handle space(check(H5Screate_simple(cols ? 2 : 1, dims, nullptr), "create space"), H5Sclose);
  Handle d(check(H5Dcreate2(parent, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                 "create dataset " + name),
           H5Dclose);
  if (n > 0) check(H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write dataset " + name);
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

}  // namespace pfw::io::h5
