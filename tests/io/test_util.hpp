#pragma once
// Helpers shared by the I/O tests: a fresh scratch folder per test and text files in it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace pfw::io::test {

// A clean folder under the system's temporary directory, named for the
// running test (never in the source tree, wherever the binary is run from).
inline std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() / "pfw_io_tests" /
             (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::filesystem::path write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  return path;
}

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

}  // namespace pfw::io::test
