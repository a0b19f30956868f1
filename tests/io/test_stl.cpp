// STL reading: ASCII and binary files written here, vertex merging, scaling,
// and the malformed-file errors.
#include <gtest/gtest.h>

#include <cstring>

#include "common/input_error.hpp"
#include "io/stl_reader.hpp"
#include "test_util.hpp"

namespace pfw::io {
namespace {

using V = std::array<double, 3>;
// A unit square in z = 0 as two triangles sharing an edge (4 distinct vertices).
const std::vector<std::array<V, 3>> kSquare = {{V{0, 0, 0}, V{1, 0, 0}, V{1, 1, 0}},
                                               {V{0, 0, 0}, V{1, 1, 0}, V{0, 1, 0}}};

std::string ascii_stl(const std::vector<std::array<V, 3>>& tris) {
  std::string s = "solid square made by the test\n";
  for (const auto& t : tris) {
    s += "  facet normal 0 0 1\n    outer loop\n";
    for (const auto& v : t)
      s += "      vertex " + std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + "\n";
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid square\n";
}

std::string binary_stl(const std::vector<std::array<V, 3>>& tris, const char* header = "binary by the test") {
  std::string s(80, '\0');
  std::memcpy(s.data(), header, std::strlen(header));
  const auto put32 = [&](std::uint32_t u) {
    for (int k = 0; k < 4; ++k) s.push_back(static_cast<char>((u >> (8 * k)) & 0xffu));
  };
  const auto putf = [&](float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    put32(u);
  };
  put32(static_cast<std::uint32_t>(tris.size()));
  for (const auto& t : tris) {
    putf(0), putf(0), putf(1);
    for (const auto& v : t)
      for (double c : v) putf(static_cast<float>(c));
    s.push_back('\0'), s.push_back('\0');
  }
  return s;
}

void expect_square(const TriangleMesh& m, double scale) {
  ASSERT_EQ(m.vertices_m.size(), 4u);  // the shared edge's two vertices are merged
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.triangles[0][0], m.triangles[1][0]);
  EXPECT_EQ(m.triangles[0][2], m.triangles[1][1]);
  for (std::size_t t = 0; t < 2; ++t)
    for (std::size_t k = 0; k < 3; ++k)
      for (std::size_t d = 0; d < 3; ++d)
        EXPECT_EQ(m.vertices_m[static_cast<std::size_t>(m.triangles[t][k])][d], kSquare[t][k][d] * scale);
}

TEST(Stl, Ascii) {
  const auto f = test::write_file(test::scratch_dir() / "sq.stl", ascii_stl(kSquare));
  expect_square(read_stl(f, 1.0), 1.0);
  expect_square(read_stl(f, 0.001), 0.001);
}

TEST(Stl, Binary) {
  const auto f = test::write_file(test::scratch_dir() / "sq.stl", binary_stl(kSquare));
  expect_square(read_stl(f, 2.0), 2.0);
}

TEST(Stl, BinaryWhoseHeaderSaysSolid) {
  const auto f = test::write_file(test::scratch_dir() / "sq.stl", binary_stl(kSquare, "solid but binary"));
  expect_square(read_stl(f, 1.0), 1.0);
}

TEST(Stl, PeersCoarseDrum) {
  const std::filesystem::path peers = "/work/shared/peers/drum_coarse.stl";
  if (!std::filesystem::exists(peers)) GTEST_SKIP() << "no " << peers;
  const TriangleMesh m = read_stl(peers, 1.0);
  EXPECT_EQ(m.triangles.size(), 512u);  // peers/README.md: 512 triangles
  // A closed surface: V - E + F = 2 with E = 3F/2.
  EXPECT_EQ(static_cast<long>(m.vertices_m.size()) - 3 * 512 / 2 + 512, 2);
}

InputError stl_error(const std::string& bytes) {
  const auto f = test::write_file(test::scratch_dir() / "bad.stl", bytes);
  try {
    read_stl(f, 1.0);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error";
  return InputError("", "", "", "");
}

TEST(Stl, MalformedAscii) {
  std::string s = ascii_stl(kSquare);
  auto e = stl_error(s.substr(0, s.find("endsolid")));
  EXPECT_NE(e.rule().find("missing 'endsolid'"), std::string::npos) << e.what();
  std::string bad = s;
  bad.replace(bad.find("vertex 1.000000 0.000000"), 6, "vertx ");
  e = stl_error(bad);
  EXPECT_EQ(e.where(), "line 5") << e.what();
  EXPECT_EQ(e.rule(), "expected 'vertex'");
  bad = s;
  bad.replace(bad.find("1.000000 0.000000 0.000000"), 8, "1.0abc  ");
  e = stl_error(bad);
  EXPECT_EQ(e.where(), "line 5") << e.what();
  EXPECT_EQ(e.value(), "1.0abc");
  EXPECT_EQ(stl_error("solid empty\nendsolid empty\n").rule(), "the STL file has no facets");
  e = stl_error(ascii_stl({{V{0, 0, 0}, V{0, 0, 0}, V{1, 1, 0}}}));
  EXPECT_EQ(e.where(), "line 2");
  EXPECT_NE(e.rule().find("degenerate"), std::string::npos);
}

TEST(Stl, MalformedBinary) {
  std::string b = binary_stl(kSquare);
  auto e = stl_error(b.substr(0, b.size() - 10));
  EXPECT_EQ(e.where(), "byte 80") << e.what();
  EXPECT_NE(e.rule().find("counts 2 facets"), std::string::npos) << e.what();
  EXPECT_NE(stl_error("garbage").rule().find("shorter than its 84-byte header"), std::string::npos);
  e = stl_error(binary_stl({{V{0, 0, 0}, V{1, 0, 0}, V{1e300, 1, 0}}}));  // inf as float
  EXPECT_EQ(e.where(), "byte 84 (facet 0)") << e.what();
  EXPECT_NE(e.rule().find("finite"), std::string::npos);
}

TEST(Stl, MissingFileAndBadScale) {
  EXPECT_THROW(read_stl(test::scratch_dir() / "none.stl", 1.0), InputError);
  const auto f = test::write_file(test::scratch_dir() / "sq.stl", ascii_stl(kSquare));
  EXPECT_THROW(read_stl(f, 0.0), InputError);
}

}  // namespace
}  // namespace pfw::io
