// libFuzzer harness: pfw::io::load_sweep_file (docs/sweeps.md). It takes a
// path, so the input is written to <scratch>/sweeps/sweep.yaml; beside it are
// copies of the repository's base configs, so a sweep naming one of them is
// checked point by point (each point's config through the run loader):
//   <scratch>/sweeps/tiny_drum.yaml   tests/sweep/data/tiny_drum.yaml  (scene)
//   <scratch>/sweeps/spin_small.yaml  configs/sweeps/spin_small.yaml  (drop test)
//   <scratch>/sweeps/spin_full.yaml   configs/sweeps/spin_full.yaml
//   <scratch>/rdt/small.yaml          configs/rdt/small.yaml           (base: ../rdt/small.yaml)
// Bad input must give pfw::InputError, nothing else.
#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "io/sweep_file.hpp"

#ifndef PFW_SOURCE_DIR
#error "PFW_SOURCE_DIR must name the source tree (tests/fuzz/CMakeLists.txt)"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = [] {
    const std::filesystem::path src = PFW_SOURCE_DIR;
    const std::filesystem::path dir = pfw::fuzz::scratch();
    pfw::fuzz::copy_into(src / "tests/sweep/data/tiny_drum.yaml", dir / "sweeps/tiny_drum.yaml");
    pfw::fuzz::copy_into(src / "configs/sweeps/spin_small.yaml", dir / "sweeps/spin_small.yaml");
    pfw::fuzz::copy_into(src / "configs/sweeps/spin_full.yaml", dir / "sweeps/spin_full.yaml");
    pfw::fuzz::copy_into(src / "configs/rdt/small.yaml", dir / "rdt/small.yaml");
    return dir / "sweeps/sweep.yaml";
  }();
  pfw::fuzz::write_bytes(file, data, size);
  pfw::fuzz::expect_input_error_only([&] { (void)pfw::io::load_sweep_file(file); });
  return 0;
}
