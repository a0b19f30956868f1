#pragma once
// The drop record: one accelerometer channel (and optionally the wheel angle)
// sampled evenly in time, with the metadata of the drop. The same type carries a
// measured record read from CSV and a virtual one made by a simulation, so both
// go through the one identification path (identify.hpp).
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace pfw::ident {

struct Record {
  std::vector<double> time_s;
  std::vector<double> accel_mps2;  // vertical, gravity included: -g in free fall, 0 at rest
  std::optional<std::vector<double>> wheel_angle_rad;  // in [0, 2 pi)
  // Every `# key = value` line, known keys (rpm, mass_kg, fill_pct,
  // gravity_mps2) and unknown ones alike, kept as text so they pass through.
  std::map<std::string, std::string> metadata;
  std::string source_file;  // "" for a virtual record
  // Line in source_file of each sample (1-based); empty for a virtual record.
  // Errors found later (no impact, too short for the window) name the line.
  std::vector<std::size_t> source_line;

  std::size_t size() const { return time_s.size(); }
  double dt_s() const { return size() > 1 ? (time_s.back() - time_s.front()) / double(size() - 1) : 0.0; }
  double fs_hz() const { return 1.0 / dt_s(); }
  // Numeric metadata value, or nullopt where the key is absent.
  std::optional<double> meta_number(const std::string& key) const;
  // "line N" for sample i, or "sample i" for a virtual record.
  std::string where(std::size_t i) const;
};

// Known metadata keys; their values must parse as finite numbers.
inline const char* const kKnownMetaKeys[] = {"rpm", "mass_kg", "fill_pct", "gravity_mps2"};

// A virtual record (the simulator's accelerometer): samples at t0_s + i / fs_hz.
// Validated like a file; errors name `name` and "sample i".
Record virtual_record(std::vector<double> accel_mps2, double fs_hz, std::map<std::string, std::string> metadata,
                      std::string name = "virtual", double t0_s = 0.0);

// Reads a record CSV (format in docs/identification.md). Throws pfw::InputError
// naming the file, the line and the rule for every kind of bad record.
Record read_record_csv(const std::string& path);
// Parses CSV text; `name` is used in error messages and as source_file.
Record parse_record_csv(const std::string& text, const std::string& name);
// Checks the invariants read_record_csv enforces (used for virtual records too).
void validate_record(const Record& r);
// Writes a record; numbers in shortest round-trip form, so read(write(r)) == r exactly.
std::string format_record_csv(const Record& r);
void write_record_csv(const std::string& path, const Record& r);

}  // namespace pfw::ident
