#pragma once
// STL reader for mesh walls: ASCII and binary files, told apart by content
// (a binary file whose 80-byte header happens to start with "solid" is still
// read as binary when its size matches its triangle count).
#include <filesystem>

#include "core/triangle_mesh.hpp"

namespace pfw::io {

// Reads `file`, multiplies every coordinate by `scale` (file units to metres)
// and merges vertices that are exactly equal in the file. Throws
// pfw::InputError naming the file and "line N" (ASCII) or "byte N" (binary)
// for a malformed file, a non-finite coordinate, a degenerate triangle (two
// corners at the same vertex) or a file with no triangles.
TriangleMesh read_stl(const std::filesystem::path& file, double scale = 1.0);

}  // namespace pfw::io
