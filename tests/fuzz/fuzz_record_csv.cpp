// libFuzzer harness: the record CSV reader (pfw::ident::parse_record_csv, the
// text half of read_record_csv; docs/identification.md). Bad input must give
// pfw::InputError, nothing else; a record that reads must have a finite,
// positive sample step and survive format_record_csv -> parse_record_csv
// exactly (record.hpp promises read(write(r)) == r).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "ident/record.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  pfw::fuzz::expect_input_error_only([&] {
    const pfw::ident::Record r = pfw::ident::parse_record_csv(text, "fuzz.csv");
    // What the identification takes from an accepted record: a finite,
    // positive sample step and rate.
    if (!(std::isfinite(r.dt_s()) && r.dt_s() > 0 && std::isfinite(r.fs_hz())))
      pfw::fuzz::finding("parse_record_csv accepted a record without a finite, positive sample step",
                         "dt_s " + std::to_string(r.dt_s()) + ", fs_hz " + std::to_string(r.fs_hz()));
    pfw::ident::Record back;
    try {
      back = pfw::ident::parse_record_csv(pfw::ident::format_record_csv(r), "fuzz_written.csv");
    } catch (const pfw::InputError& e) {
      pfw::fuzz::finding("a record that read does not read back after format_record_csv", e.what());
    }
    if (back.time_s != r.time_s || back.accel_mps2 != r.accel_mps2 || back.wheel_angle_rad != r.wheel_angle_rad ||
        back.metadata != r.metadata)
      pfw::fuzz::finding("format_record_csv -> parse_record_csv is not exact", "record of " + std::to_string(r.size()) +
                                                                                   " samples");
  });
  return 0;
}
