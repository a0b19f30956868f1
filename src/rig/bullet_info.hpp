#pragma once
// The linked Bullet version, printed by `pfwheel --version` so that every
// run names the physics library it uses (only src/rig sees Bullet).
#include <string>

namespace pfw::rig {

// Bullet's version as "major.minor" (btGetVersion()).
std::string bullet_version();

}  // namespace pfw::rig
