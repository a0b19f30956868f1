#pragma once
// A triangle surface (a mesh wall), as the core uses it. Read from STL by
// src/io/stl_reader.hpp; the core sees only this plain struct, never the file.
#include <array>
#include <vector>

namespace pfw {

struct TriangleMesh {
  // Distinct vertices, lab frame, metres (already scaled). Vertices that were
  // bit-for-bit equal in the file are merged into one, so neighbouring
  // triangles share indices (edges and vertices can be found by index).
  std::vector<std::array<double, 3>> vertices_m;
  // Indices into vertices_m, in the file's winding order (the STL convention:
  // counter-clockwise seen from the side the facet normal points to).
  std::vector<std::array<int, 3>> triangles;
};

}  // namespace pfw
