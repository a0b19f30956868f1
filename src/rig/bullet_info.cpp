#include "rig/bullet_info.hpp"

#include <LinearMath/btScalar.h>

namespace pfw::rig {

std::string bullet_version() {
  const int v = btGetVersion();  // e.g. 324 for 3.24
  return std::to_string(v / 100) + "." + std::to_string(v % 100);
}

}  // namespace pfw::rig
