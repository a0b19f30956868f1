// libFuzzer harness: pfw::io::read_record_any on an HDF5 record
// (FILE.h5:/record, src/io/record_h5.hpp). The input is the whole HDF5 file,
// written to <scratch>/record.h5. Bad input must give pfw::InputError,
// nothing else. Note: most of what runs here is Debian's libhdf5 (not
// instrumented, so ASan sees only what its interceptors see), whose file
// format parser is not hardened against damaged files.
#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "io/record_h5.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = pfw::fuzz::scratch() / "record.h5";
  static const std::string spec = file.string() + ":/record";
  pfw::fuzz::write_bytes(file, data, size);
  pfw::fuzz::expect_input_error_only([&] { (void)pfw::io::read_record_any(spec); });
  return 0;
}
