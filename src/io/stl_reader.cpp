#include "io/stl_reader.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "common/input_error.hpp"

namespace pfw::io {

namespace {

using Vertex = std::array<double, 3>;

// Exact merge: equal coordinates (as read, before scaling) give one vertex.
// std::map on the coordinates, not a tolerance: a tolerance would join
// vertices the mesh author meant to keep apart, and exact matches are what
// mesh exporters write for shared corners.
class VertexIndex {
public:
  int add(const Vertex& v) {
    auto [it, inserted] = index_.try_emplace(v, static_cast<int>(vertices_.size()));
    if (inserted) vertices_.push_back(v);
    return it->second;
  }
  std::vector<Vertex>& vertices() { return vertices_; }

private:
  std::map<Vertex, int> index_;
  std::vector<Vertex> vertices_;
};

struct Builder {
  std::string file;
  VertexIndex index;
  TriangleMesh mesh;

  void add(const std::array<Vertex, 3>& corners, const std::string& where) {
    std::array<int, 3> t{};
    for (int k = 0; k < 3; ++k) {
      for (double c : corners[static_cast<std::size_t>(k)])
        if (!std::isfinite(c)) throw InputError(file, where, std::to_string(c), "vertex coordinates must be finite");
      t[static_cast<std::size_t>(k)] = index.add(corners[static_cast<std::size_t>(k)]);
    }
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      throw InputError(file, where, "", "degenerate facet: two of its corners are the same vertex");
    mesh.triangles.push_back(t);
  }

  TriangleMesh finish(double scale) {
    if (mesh.triangles.empty()) throw InputError(file, "", "", "the STL file has no facets");
    mesh.vertices_m = std::move(index.vertices());
    for (auto& v : mesh.vertices_m)
      for (double& c : v) c *= scale;
    return std::move(mesh);
  }
};

std::uint32_t le_u32(const unsigned char* p) {
  return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
}
float le_f32(const unsigned char* p) {
  const std::uint32_t u = le_u32(p);
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

TriangleMesh read_binary(const std::string& bytes, Builder& b, double scale) {
  if (bytes.size() < 84)
    throw InputError(b.file, "byte " + std::to_string(bytes.size()), "",
                     "binary STL shorter than its 84-byte header");
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::uint64_t n = le_u32(p + 80);
  const std::uint64_t need = 84 + 50 * n;
  if (bytes.size() != need)
    throw InputError(b.file, "byte 80", std::to_string(n),
                     "binary STL header counts " + std::to_string(n) + " facets, which take " + std::to_string(need) +
                         " bytes, but the file has " + std::to_string(bytes.size()));
  for (std::uint64_t i = 0; i < n; ++i) {
    const unsigned char* f = p + 84 + 50 * i + 12;  // skip the stored normal
    std::array<Vertex, 3> c{};
    for (std::size_t k = 0; k < 3; ++k)
      for (std::size_t d = 0; d < 3; ++d) c[k][d] = double(le_f32(f + 12 * k + 4 * d));
    b.add(c, "byte " + std::to_string(84 + 50 * i) + " (facet " + std::to_string(i) + ")");
  }
  return b.finish(scale);
}

// ASCII: solid / facet normal / outer loop / vertex x3 / endloop / endfacet /
// endsolid, one keyword group per line as every exporter writes it, but read
// token by token so line breaks do not matter.
TriangleMesh read_ascii(const std::string& text, Builder& b, double scale) {
  std::istringstream in(text);
  std::vector<std::pair<std::string, std::size_t>> tok;  // token and its line
  std::size_t line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    std::istringstream ls(line);
    for (std::string t; ls >> t;) tok.emplace_back(t, line_no);
  }
  std::size_t i = 0;
  const auto where = [&](std::size_t k) {
    return "line " + std::to_string(k < tok.size() ? tok[k].second : line_no);
  };
  const auto expect = [&](const char* word) {
    if (i >= tok.size() || tok[i].first != word)
      throw InputError(b.file, where(i), i < tok.size() ? tok[i].first : "", std::string("expected '") + word + "'");
    ++i;
  };
  const auto number = [&]() {
    if (i >= tok.size()) throw InputError(b.file, where(i), "", "expected a number");
    const std::string& s = tok[i].first;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0') throw InputError(b.file, where(i), s, "expected a number");
    ++i;
    return v;
  };
  expect("solid");
  // The solid's name runs to the end of its line.
  const std::size_t name_line = tok[i - 1].second;
  while (i < tok.size() && tok[i].second == name_line) ++i;
  while (true) {
    if (i >= tok.size()) throw InputError(b.file, where(i), "", "missing 'endsolid'");
    if (tok[i].first == "endsolid") break;
    const std::size_t facet_at = i;
    expect("facet");
    expect("normal");
    for (int k = 0; k < 3; ++k) number();
    expect("outer");
    expect("loop");
    std::array<Vertex, 3> c{};
    for (auto& v : c) {
      expect("vertex");
      for (double& x : v) x = number();
    }
    expect("endloop");
    expect("endfacet");
    b.add(c, where(facet_at));
  }
  return b.finish(scale);
}

}  // namespace

TriangleMesh read_stl(const std::filesystem::path& file, double scale) {
  Builder b;
  b.file = file.string();
  if (!(scale > 0.0) || !std::isfinite(scale))
    throw InputError(b.file, "mesh_scale", std::to_string(scale), "must be > 0");
  std::ifstream f(file, std::ios::binary);
  if (!f) throw InputError(b.file, "", "", "cannot open the STL file");
  std::ostringstream buf;
  buf << f.rdbuf();
  const std::string bytes = buf.str();

  // Binary when the size matches the header's facet count (exporters do write
  // "solid" into binary headers); otherwise ASCII if it starts with "solid".
  bool binary = false;
  if (bytes.size() >= 84) {
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
    binary = bytes.size() == 84 + 50 * std::uint64_t(le_u32(p + 80));
  }
  std::size_t s = 0;
  while (s < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[s]))) ++s;
  if (!binary && bytes.compare(s, 5, "solid") == 0) return read_ascii(bytes, b, scale);
  return read_binary(bytes, b, scale);
}

}  // namespace pfw::io
