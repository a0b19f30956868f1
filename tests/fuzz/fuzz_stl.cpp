// libFuzzer harness: pfw::io::read_stl (ASCII and binary STL, mesh walls).
// It takes a path: the input is written to <scratch>/mesh.stl. Bad input must
// give pfw::InputError, nothing else; a mesh that reads must be well formed
// (finite vertices, every triangle three distinct vertex indices in range).
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "io/stl_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = pfw::fuzz::scratch() / "mesh.stl";
  pfw::fuzz::write_bytes(file, data, size);
  pfw::fuzz::expect_input_error_only([&] {
    const pfw::TriangleMesh m = pfw::io::read_stl(file, 0.001);
    if (m.triangles.empty()) pfw::fuzz::finding("read_stl gave a mesh with no triangles", "");
    for (const auto& v : m.vertices_m)
      for (double c : v)
        if (!std::isfinite(c)) pfw::fuzz::finding("read_stl gave a non-finite vertex", std::to_string(c));
    const auto nv = static_cast<long long>(m.vertices_m.size());
    for (const auto& t : m.triangles) {
      for (int k : t)
        if (k < 0 || k >= nv) pfw::fuzz::finding("read_stl gave a vertex index out of range", std::to_string(k));
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) pfw::fuzz::finding("read_stl gave a degenerate triangle", "");
    }
  });
  return 0;
}
