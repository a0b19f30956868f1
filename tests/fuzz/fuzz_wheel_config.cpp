// libFuzzer harness: pfw::io::load_wheel_config_text (the drop test config, YAML,
// docs/config_reference.md) with the input's "#--set key=value" lines as
// overrides. Bad input must give pfw::InputError, nothing else.
#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "fuzz_config_common.hpp"
#include "io/config_load.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const pfw::fuzz::ConfigInput in = pfw::fuzz::split_config_input(data, size);
  // The file name names the config in messages; relative paths (data_file,
  // mesh_file) resolve from its folder, which holds mesh.stl and state.data.
  static const std::filesystem::path file = pfw::fuzz::config_file("wheel.yaml");
  pfw::fuzz::expect_input_error_only([&] {
    const pfw::wheel::WheelRunConfig cfg = pfw::io::load_wheel_config_text(in.text, file, in.overrides);
    // A config that loads is stored as its source text (run.h5, a
    // checkpoint's config_text) and `pfwheel run --resume` reloads that text
    // without the overrides: it must load again.
    try {
      (void)pfw::io::load_wheel_config_text(cfg.source_text, file);
    } catch (const pfw::InputError& e) {
      pfw::fuzz::finding("the stored source_text of a config that loaded does not load again", e.what());
    }
  });
  return 0;
}
