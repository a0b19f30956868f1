// libFuzzer harness: pfw::io::read_lammps_data (a scene's particles.data_file:
// LAMMPS data files, atom_style sphere, with optional Velocities). It takes a
// path: the input is written to <scratch>/state.data. Bad input must give
// pfw::InputError, nothing else; particles that read must be sorted by
// unique id, with finite positions and velocities, positive radii and
// densities, and every column as long as the id list.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "io/lammps_data.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = pfw::fuzz::scratch() / "state.data";
  pfw::fuzz::write_bytes(file, data, size);
  pfw::fuzz::expect_input_error_only([&] {
    const pfw::ParticleData p = pfw::io::read_lammps_data(file);
    const std::size_t n = p.id.size();
    for (const auto* col : {&p.radius_m, &p.density_kg_per_m3, &p.x_m, &p.y_m, &p.z_m, &p.vx_mps, &p.vy_mps,
                            &p.vz_mps, &p.wx_radps, &p.wy_radps, &p.wz_radps}) {
      if (col->size() != n) pfw::fuzz::finding("read_lammps_data gave columns of different lengths", "");
      for (double v : *col)
        if (!std::isfinite(v)) pfw::fuzz::finding("read_lammps_data gave a non-finite value", std::to_string(v));
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!(p.radius_m[i] > 0.0) || !(p.density_kg_per_m3[i] > 0.0))
        pfw::fuzz::finding("read_lammps_data gave a non-positive radius or density", std::to_string(p.id[i]));
      if (i > 0 && !(p.id[i - 1] < p.id[i]))
        pfw::fuzz::finding("read_lammps_data gave ids not sorted or not unique", std::to_string(p.id[i]));
    }
  });
  return 0;
}
