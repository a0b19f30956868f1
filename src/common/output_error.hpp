#pragma once
// An output that could not be written: a full disk, a file over its size
// limit, a folder that vanished. Not bad input and not a bug: the run stops
// with the reason (the operating system's) and the file, keeping its last
// checkpoint (written whole or not at all) to resume from once there is room.
#include <stdexcept>
#include <string>

namespace pfw {

struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace pfw
