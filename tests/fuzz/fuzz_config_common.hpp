#pragma once
// The config harnesses' input: a YAML document; every line that starts with
// "#--set " (a comment to YAML) is also passed as a --set override, so one
// input covers the loader and the override path checks (apply_override).
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_common.hpp"

namespace pfw::fuzz {

// The config's file name, in a scratch folder that holds the files a config
// may name (mesh.stl, state.data: the loader only checks that they exist).
inline std::filesystem::path config_file(const char* name) {
  static const bool made = [] {
    for (const char* f : {"mesh.stl", "state.data"}) std::ofstream(scratch() / f) << "\n";
    return true;
  }();
  (void)made;
  return scratch() / name;
}

struct ConfigInput {
  std::string text;
  std::vector<std::string> overrides;
};

inline ConfigInput split_config_input(const std::uint8_t* data, std::size_t size) {
  ConfigInput in;
  in.text.assign(reinterpret_cast<const char*>(data), size);
  std::istringstream lines(in.text);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("#--set ", 0) == 0) in.overrides.push_back(line.substr(7));
  return in;
}

}  // namespace pfw::fuzz
