#include "io/record_h5.hpp"

#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string_view>
#include <utility>
#include <string>
#include <new>
#include <stdexcept>
#include <vector>

#include "common/input_error.hpp"
#include "common/state_archive.hpp"

namespace pfw::io {
namespace {

// Closes an HDF5 handle on scope exit.
struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  Handle(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  ~Handle() {
    if (id >= 0) close(id);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
};

void write_dataset(hid_t g, const char* name, const std::vector<double>& v) {
  const hsize_t dims[1] = {hsize_t(v.size())};
  Handle space{H5Screate_simple(1, dims, nullptr), H5Sclose};
  Handle ds{H5Dcreate2(g, name, H5T_IEEE_F64LE, space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose};
  if (ds.id < 0 || H5Dwrite(ds.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
    throw std::runtime_error(std::string("HDF5: cannot write dataset ") + name);
}

bool read_dataset(hid_t g, const char* name, std::vector<double>& v, const std::string& file, const std::string& where) {
  if (H5Lexists(g, name, H5P_DEFAULT) <= 0) return false;
  Handle ds{H5Dopen2(g, name, H5P_DEFAULT), H5Dclose};
  Handle space{H5Dget_space(ds.id), H5Sclose};
  if (H5Sget_simple_extent_ndims(space.id) != 1)
    throw InputError(file, where + "/" + name, "", "dataset must be one-dimensional");
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space.id, &n, nullptr);
  // A record's length is bounded before anything is allocated: a damaged or
  // hostile file can claim 2^61 samples (found by fuzzing). 1e8 samples is
  // 55 h at 500 Hz, far past any drop record.
  constexpr hsize_t kMaxSamples = 100'000'000;
  if (n > kMaxSamples)
    throw InputError(file, where + "/" + name, std::to_string(n), "more than 100000000 samples: not a drop record");
  // A compact dataset keeps its values in its own header. One that holds
  // fewer bytes than its shape needs is damaged, and libhdf5 1.10 reads it
  // through a null pointer (found by fuzzing; h5py crashes on it too).
  Handle dcpl{H5Dget_create_plist(ds.id), H5Pclose};
  Handle ftype{H5Dget_type(ds.id), H5Tclose};
  if (dcpl.id >= 0 && ftype.id >= 0 && H5Pget_layout(dcpl.id) == H5D_COMPACT) {
    const hsize_t need = n * H5Tget_size(ftype.id), held = H5Dget_storage_size(ds.id);
    if (held < need)
      throw InputError(file, where + "/" + name, std::to_string(held) + " bytes",
                       "a compact dataset of " + std::to_string(n) + " values needs " + std::to_string(need) +
                           " bytes: the file is damaged");
  }
  v.resize(std::size_t(n));
  if (H5Dread(ds.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
    throw InputError(file, where + "/" + name, "", "cannot read as float64");
  return true;
}

herr_t collect_attr(hid_t loc, const char* name, const H5A_info_t*, void* data) {
  auto* md = static_cast<std::map<std::string, std::string>*>(data);
  Handle a{H5Aopen(loc, name, H5P_DEFAULT), H5Aclose};
  Handle t{H5Aget_type(a.id), H5Tclose};
  if (H5Tget_class(t.id) != H5T_STRING) return 0;  // not metadata of ours
  if (H5Tis_variable_str(t.id) <= 0) return 0;  // fixed-length strings: not written by us
  Handle mt{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(mt.id, H5T_VARIABLE);
  H5Tset_cset(mt.id, H5Tget_cset(t.id));  // h5py writes UTF-8; a cset mismatch fails the read
  char* s = nullptr;
  if (H5Aread(a.id, mt.id, &s) < 0) return -1;
  (*md)[name] = s ? s : "";
  Handle space{H5Aget_space(a.id), H5Sclose};
  H5Dvlen_reclaim(mt.id, space.id, H5P_DEFAULT, &s);
  return 0;
}

}  // namespace

void write_record_h5(const std::string& path, const std::string& group, const ident::Record& r) {
  ident::validate_record(r);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors come back as status codes
  const bool exists = std::filesystem::exists(path);
  Handle f{exists ? H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)
                  : H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
           H5Fclose};
  if (f.id < 0) throw std::runtime_error("HDF5: cannot open " + path + " for writing");
  if (H5Lexists(f.id, group.c_str(), H5P_DEFAULT) > 0) H5Ldelete(f.id, group.c_str(), H5P_DEFAULT);
  Handle lcpl{H5Pcreate(H5P_LINK_CREATE), H5Pclose};
  H5Pset_create_intermediate_group(lcpl.id, 1);
  Handle g{H5Gcreate2(f.id, group.c_str(), lcpl.id, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
  if (g.id < 0) throw std::runtime_error("HDF5: cannot create group " + group + " in " + path);
  write_dataset(g.id, "time_s", r.time_s);
  write_dataset(g.id, "accel_mps2", r.accel_mps2);
  if (r.wheel_angle_rad) write_dataset(g.id, "wheel_angle_rad", *r.wheel_angle_rad);
  Handle st{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(st.id, H5T_VARIABLE);
  H5Tset_cset(st.id, H5T_CSET_UTF8);  // as h5py writes str attributes
  Handle scalar{H5Screate(H5S_SCALAR), H5Sclose};
  for (const auto& [k, v] : r.metadata) {
    Handle a{H5Acreate2(g.id, k.c_str(), st.id, scalar.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
    const char* s = v.c_str();
    if (a.id < 0 || H5Awrite(a.id, st.id, &s) < 0) throw std::runtime_error("HDF5: cannot write attribute " + k);
  }
}

ident::Record read_record_h5(const std::string& path, const std::string& group) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Handle f{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (f.id < 0) throw InputError(path, "", "", "cannot open as an HDF5 file");
  if (H5Lexists(f.id, group.c_str(), H5P_DEFAULT) <= 0) throw InputError(path, group, "", "no such group");
  Handle g{H5Gopen2(f.id, group.c_str(), H5P_DEFAULT), H5Gclose};
  ident::Record r;
  r.source_file = path + ":" + group;
  if (!read_dataset(g.id, "time_s", r.time_s, path, group))
    throw InputError(path, group, "", "missing dataset 'time_s'");
  if (!read_dataset(g.id, "accel_mps2", r.accel_mps2, path, group))
    throw InputError(path, group, "", "missing dataset 'accel_mps2'");
  std::vector<double> ang;
  if (read_dataset(g.id, "wheel_angle_rad", ang, path, group)) r.wheel_angle_rad = std::move(ang);
  hsize_t idx = 0;
  if (H5Aiterate2(g.id, H5_INDEX_NAME, H5_ITER_INC, &idx, collect_attr, &r.metadata) < 0)
    throw InputError(path, group, "", "cannot read the metadata attributes as strings");
  for (const char* key : ident::kKnownMetaKeys) {
    const auto it = r.metadata.find(key);
    if (it != r.metadata.end() && !r.meta_number(key))
      throw InputError(path, group + "@" + key, it->second, std::string("metadata '") + key + "' must be a finite number");
  }
  ident::validate_record(r);
  return r;
}

namespace {

// FILE.h5:/GROUP (or .hdf5:) split into file and group; nullopt for a CSV.
std::optional<std::pair<std::string, std::string>> split_h5_spec(const std::string& spec) {
  for (const char* ext : {".h5:", ".hdf5:"}) {
    const auto pos = spec.rfind(ext);
    if (pos != std::string::npos) {
      const auto colon = pos + std::char_traits<char>::length(ext) - 1;
      return std::pair{spec.substr(0, colon), spec.substr(colon + 1)};
    }
  }
  return std::nullopt;
}

// A record's fields as the child sends them (state::Writer) and the parent
// takes them back (state::Reader): one list for both directions.
template <class Archive, class R>
void record_fields(Archive& ar, R& r, std::vector<std::string>& keys, std::vector<std::string>& values,
                   std::uint8_t& has_angle, std::vector<double>& angle) {
  ar.field("time_s", r.time_s);
  ar.field("accel_mps2", r.accel_mps2);
  ar.field("has_wheel_angle", has_angle);
  ar.field("wheel_angle_rad", angle);
  ar.field("metadata_keys", keys);
  ar.field("metadata_values", values);
  ar.field("source_file", r.source_file);
  ar.field("source_line", r.source_line);
}

// The child's answer: 'R' and a record, or 'E' and an InputError's parts.
constexpr char kRecordAnswer = 'R', kInputErrorAnswer = 'E';

std::string encode_record(ident::Record& r) {
  std::vector<std::string> keys, values;
  for (auto& [k, v] : r.metadata) keys.push_back(k), values.push_back(v);
  std::uint8_t has_angle = r.wheel_angle_rad.has_value();
  std::vector<double> angle = r.wheel_angle_rad.value_or(std::vector<double>{});
  state::Writer w;
  record_fields(w, r, keys, values, has_angle, angle);
  return kRecordAnswer + w.take();
}

ident::Record decode_record(std::string_view bytes, const std::string& spec) {
  state::Reader rd(bytes, spec + " (from the reader process)");
  ident::Record r;
  std::vector<std::string> keys, values;
  std::uint8_t has_angle = 0;
  std::vector<double> angle;
  record_fields(rd, r, keys, values, has_angle, angle);
  if (!rd.at_end() || keys.size() != values.size())
    throw std::runtime_error(spec + ": the reader process's answer does not decode");
  for (std::size_t i = 0; i < keys.size(); ++i) r.metadata[keys[i]] = values[i];
  if (has_angle) r.wheel_angle_rad = std::move(angle);
  return r;
}

// An InputError's parts, one list for both directions as above.
template <class Archive, class S>
void input_error_fields(Archive& ar, S& file, S& where, S& value, S& rule) {
  ar.field("file", file);
  ar.field("where", where);
  ar.field("value", value);
  ar.field("rule", rule);
}

std::string encode_input_error(const InputError& e) {
  state::Writer w;
  input_error_fields(w, e.file(), e.where(), e.value(), e.rule());
  return kInputErrorAnswer + w.take();
}

[[noreturn]] void throw_input_error(std::string_view bytes, const std::string& spec) {
  state::Reader rd(bytes, spec + " (from the reader process)");
  std::string file, where, value, rule;
  input_error_fields(rd, file, where, value, rule);
  throw InputError(file, where, value, rule);
}

}  // namespace

ident::Record read_record_any(const std::string& spec) {
  if (const auto h5 = split_h5_spec(spec)) return read_record_h5(h5->first, h5->second);
  return ident::read_record_csv(spec);
}

ident::Record read_record_guarded(const std::string& spec, const ChildLimits& limits) {
  const auto h5 = split_h5_spec(spec);
  if (!h5) return ident::read_record_csv(spec);
  const auto outcome = run_in_child(
      [&]() -> std::string {
        try {
          auto r = read_record_h5(h5->first, h5->second);
          return encode_record(r);
        } catch (const InputError& e) {
          return encode_input_error(e);
        } catch (const std::bad_alloc&) {
          return encode_input_error(InputError(
              h5->first, h5->second, "",
              "reading this record needs more than the reader process's " +
                  std::to_string(limits.memory_budget_bytes >> 20) + " MiB of memory: the file is damaged"));
        }
      },
      limits);
  if (outcome.kind == ChildOutcome::Kind::answered && !outcome.answer.empty()) {
    const std::string_view body = std::string_view(outcome.answer).substr(1);
    if (outcome.answer[0] == kRecordAnswer) return decode_record(body, spec);
    if (outcome.answer[0] == kInputErrorAnswer) throw_input_error(body, spec);
  }
  // The parse died or hung inside libhdf5 (an exception of ours other than
  // InputError and std::bad_alloc also lands here, as "ended with status 3").
  std::string rule = "the reader process " + outcome.describe(limits) + " reading this record";
  if (outcome.kind == ChildOutcome::Kind::timed_out) rule += " (--record-timeout-s)";
  rule += ": libhdf5 cannot read the file, which is damaged (pfwheel reads HDF5 records in a child process, so "
          "that such a file ends in this message: docs/reliability.md)";
  throw InputError(h5->first, h5->second, "", rule);
}

}  // namespace pfw::io
