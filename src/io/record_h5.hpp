#pragma once
// Drop records in an HDF5 group, for the records pfwheel writes: the same
// channels as the CSV interchange format (src/ident/record.hpp).
//   <group>/time_s            float64 [n]
//   <group>/accel_mps2        float64 [n]
//   <group>/wheel_angle_rad   float64 [n]   (optional)
//   <group> attributes        one variable-length string per metadata key
// HDF5 stays inside src/io: this header does not include it.
#include <string>

#include "ident/record.hpp"
#include "io/child_call.hpp"

namespace pfw::io {

// Writes (creating the file if absent, replacing the group if present).
void write_record_h5(const std::string& path, const std::string& group, const ident::Record& r);
// Reads and validates like the CSV reader; errors are pfw::InputError naming
// the file, the group or dataset and the rule.
ident::Record read_record_h5(const std::string& path, const std::string& group);

// A record named on the command line: FILE.h5:/GROUP (or .hdf5:) for an HDF5
// group, anything else a CSV file.
ident::Record read_record_any(const std::string& spec);

// read_record_any for the command line: an HDF5 record is parsed in a child
// process (io/child_call.hpp) under `limits`, so a damaged file that crashes,
// hangs or exhausts libhdf5 is an InputError naming the file and what
// happened (exit 2), never the end of pfwheel. A CSV record is read here.
// The record and its errors are those read_record_any gives.
ident::Record read_record_guarded(const std::string& spec, const ChildLimits& limits = {});

}  // namespace pfw::io
