#pragma once
// The rig (issue 3) is the only part of pfwheel that sees Bullet. Until the
// rig lands, this is its one entry point: the linked Bullet version, printed
// by `pfwheel --version` so that every run names the physics library it uses.
#include <string>

namespace pfw::rig {

// Bullet's version as "major.minor" (btGetVersion()).
std::string bullet_version();

}  // namespace pfw::rig
