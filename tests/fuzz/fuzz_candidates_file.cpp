// libFuzzer harness: the candidates file of `pfwheel extend` (docs/extend.md)
// as extend reads it: pfw::io::read_candidates_file, then each candidate's
// overrides applied to a drop test base config through the config loader
// (what extend's check does at every measured condition). The input is
// written to <scratch>/candidates.yaml; the base is a copy of
// tests/wheel/tiny_wheel.yaml. Bad input must give pfw::InputError, nothing
// else.
#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "io/candidates_file.hpp"
#include "io/config_load.hpp"

#ifndef PFW_SOURCE_DIR
#error "PFW_SOURCE_DIR must name the source tree (tests/fuzz/CMakeLists.txt)"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d = pfw::fuzz::scratch();
    pfw::fuzz::copy_into(std::filesystem::path(PFW_SOURCE_DIR) / "tests/wheel/tiny_wheel.yaml", d / "tiny_wheel.yaml");
    return d;
  }();
  const std::filesystem::path file = dir / "candidates.yaml";
  pfw::fuzz::write_bytes(file, data, size);
  pfw::fuzz::expect_input_error_only([&] {
    for (const pfw::io::Candidate& c : pfw::io::read_candidates_file(file))
      (void)pfw::io::load_wheel_config(dir / "tiny_wheel.yaml", c.set);
  });
  return 0;
}
