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

namespace pfw::io {

// Writes (creating the file if absent, replacing the group if present).
void write_record_h5(const std::string& path, const std::string& group, const ident::Record& r);
// Reads and validates like the CSV reader; errors are pfw::InputError naming
// the file, the group or dataset and the rule.
ident::Record read_record_h5(const std::string& path, const std::string& group);

// A record named on the command line: FILE.h5:/GROUP (or .hdf5:) for an HDF5
// group, anything else a CSV file.
ident::Record read_record_any(const std::string& spec);

}  // namespace pfw::io
