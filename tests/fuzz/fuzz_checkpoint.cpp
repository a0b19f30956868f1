// libFuzzer harness: pfw::io::read_checkpoint and peek_checkpoint on a
// damaged checkpoint file (src/io/checkpoint.hpp). Each input is read twice:
// as it is (mostly refused by the checksum), and with its last 8 bytes
// replaced by the FNV-1a checksum of its body, so that the field reader
// (common/state_archive.hpp) behind the checksum is fuzzed too. Bad input
// must give pfw::InputError, nothing else.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "fuzz_common.hpp"
#include "io/checkpoint.hpp"

namespace {

constexpr std::size_t kHead = sizeof("pfwheel checkpoint\n") - 1 + 4;  // magic line, format number

std::uint64_t fnv1a64(std::string_view s) {  // as checkpoint.cpp
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

void read_both(const std::filesystem::path& file) {
  pfw::fuzz::expect_input_error_only([&] { (void)pfw::io::read_checkpoint(file); });
  pfw::fuzz::expect_input_error_only([&] { (void)pfw::io::peek_checkpoint(file); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = pfw::fuzz::scratch() / pfw::io::kCheckpointFileName;
  pfw::fuzz::write_bytes(file, data, size);
  read_both(file);
  if (size >= kHead + 8) {
    std::string fixed(reinterpret_cast<const char*>(data), size);
    const std::uint64_t sum = fnv1a64(std::string_view(fixed).substr(kHead, size - kHead - 8));
    std::memcpy(fixed.data() + size - 8, &sum, sizeof sum);
    pfw::fuzz::write_bytes(file, reinterpret_cast<const std::uint8_t*>(fixed.data()), fixed.size());
    read_both(file);
  }
  return 0;
}
