// libFuzzer harness: pfw::compare::read_measured_table (`pfwheel compare
// --measured FILE`, the format of configs/measured/rdt_parameters.csv). It
// takes a path: the input is written to <scratch>/table.csv. Bad input must
// give pfw::InputError, nothing else; a table that reads must hold finite
// conditions with fill in (0, 100], rpm >= 0, zeta, fd and k > 0, and no
// condition twice.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "compare/compare.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = pfw::fuzz::scratch() / "table.csv";
  pfw::fuzz::write_bytes(file, data, size);
  pfw::fuzz::expect_input_error_only([&] {
    const auto rows = pfw::compare::read_measured_table(file);
    if (rows.empty()) pfw::fuzz::finding("read_measured_table gave no condition", "");
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto& m = rows[i];
      for (double v : {m.fill_pct, m.rpm, m.zeta, m.fd_hz, m.k_N_per_m, m.c_Ns_per_m, m.mass_kg})
        if (!std::isfinite(v)) pfw::fuzz::finding("read_measured_table gave a non-finite value", std::to_string(v));
      if (!(m.fill_pct > 0 && m.fill_pct <= 100) || m.rpm < 0 || !(m.zeta > 0) || !(m.fd_hz > 0) || !(m.k_N_per_m > 0))
        pfw::fuzz::finding("read_measured_table gave a condition outside its rules", std::to_string(m.line));
      for (std::size_t j = 0; j < i; ++j)
        if (rows[j].fill_pct == m.fill_pct && rows[j].rpm == m.rpm)
          pfw::fuzz::finding("read_measured_table gave a condition twice", std::to_string(m.line));
    }
  });
  return 0;
}
