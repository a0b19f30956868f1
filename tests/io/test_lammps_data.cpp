// LAMMPS data files (atom_style sphere): a small file written here, the peers'
// spun state, and the malformed-file errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "common/input_error.hpp"
#include "common/units.hpp"
#include "io/lammps_data.hpp"
#include "test_util.hpp"

namespace pfw::io {
namespace {

const std::string kSmall = R"(LAMMPS data file written by the test

3 atoms
1 atom types

-1 1 xlo xhi
-1 1 ylo yhi
-1 1 zlo zhi

Atoms # sphere

3 1 0.0127 900 0.3 0.2 0.1
1 1 0.0254 950 -0.1 0 0.5 0 0 0
2 1 0.0127 900 1e-3 2E-3 -3.5e-1

Velocities

2 1 2 3 4 5 6
1 -1 -2 -3 -4 -5 -6
3 0 0 0 0 0 13.72
)";

ParticleData read(const std::string& text) {
  return read_lammps_data(test::write_file(test::scratch_dir() / "state.data", text));
}

InputError error(const std::string& text) {
  try {
    read(text);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error";
  return InputError("", "", "", "");
}

std::string with(std::string text, const std::string& from, const std::string& to) {
  text.replace(text.find(from), from.size(), to);
  return text;
}

TEST(LammpsData, SmallFileSortedById) {
  const ParticleData d = read(kSmall);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d.id, (std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_EQ(d.radius_m[0], 0.0127);
  EXPECT_EQ(d.density_kg_per_m3[0], 950.0);
  EXPECT_EQ(d.x_m[1], 1e-3);
  EXPECT_EQ(d.y_m[1], 2e-3);
  EXPECT_EQ(d.z_m[1], -0.35);
  EXPECT_TRUE(d.has_velocities);
  EXPECT_EQ(d.vx_mps[0], -1.0);
  EXPECT_EQ(d.wz_radps[0], -6.0);
  EXPECT_EQ(d.vy_mps[1], 2.0);
  EXPECT_EQ(d.wz_radps[2], 13.72);
}

TEST(LammpsData, WithoutVelocities) {
  const ParticleData d = read(kSmall.substr(0, kSmall.find("Velocities")));
  EXPECT_FALSE(d.has_velocities);
  EXPECT_EQ(d.vx_mps, (std::vector<double>{0, 0, 0}));
}

TEST(LammpsData, PeersSpunState) {
  const std::filesystem::path gz = "/work/shared/peers/spun_clean.data.gz";
  if (!std::filesystem::exists(gz)) GTEST_SKIP() << "no " << gz;
  const auto out = test::scratch_dir() / "spun_clean.data";
  const std::string cmd = "gzip -dc '" + gz.string() + "' > '" + out.string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const ParticleData d = read_lammps_data(out);
  ASSERT_EQ(d.size(), 20000u);
  EXPECT_TRUE(d.has_velocities);
  EXPECT_EQ(d.id.front(), 1);
  EXPECT_EQ(d.id.back(), 20000);
  EXPECT_EQ(d.radius_m[0], 0.00635);
  EXPECT_EQ(d.x_m[0], 0.29552377753758136);
  EXPECT_EQ(d.wz_radps[0], 13.748330242218481);
  // peers/README.md: KE = 122.9 J (translational + rotational, m = 0.965 g).
  double ke = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double r = d.radius_m[i];
    const double m = d.density_kg_per_m3[i] * 4.0 / 3.0 * units::kPi * r * r * r;
    const double v2 = d.vx_mps[i] * d.vx_mps[i] + d.vy_mps[i] * d.vy_mps[i] + d.vz_mps[i] * d.vz_mps[i];
    const double w2 = d.wx_radps[i] * d.wx_radps[i] + d.wy_radps[i] * d.wy_radps[i] + d.wz_radps[i] * d.wz_radps[i];
    ke += 0.5 * m * v2 + 0.5 * 0.4 * m * r * r * w2;
  }
  EXPECT_NEAR(ke, 122.9, 0.5);  // the README quotes 4 digits
}

TEST(LammpsData, Errors) {
  auto e = error(with(kSmall, "3 atoms", "4 atoms"));
  EXPECT_NE(e.rule().find("has 3 lines but the header says 4"), std::string::npos) << e.what();
  e = error(with(kSmall, "3 1 0.0127 900 0.3 0.2 0.1", "3 1 0.0127 900 0.3 0.2"));
  EXPECT_EQ(e.where(), "line 12") << e.what();
  EXPECT_NE(e.rule().find("7 columns"), std::string::npos);
  e = error(with(kSmall, "3 1 0.0127 900 0.3 0.2 0.1", "3 1 -0.0127 900 0.3 0.2 0.1"));
  EXPECT_EQ(e.where(), "line 12");
  EXPECT_EQ(e.rule(), "diameter must be > 0");
  e = error(with(kSmall, "3 1 0.0127 900 0.3 0.2 0.1", "3 1 0.0127 900 0.3 nan 0.1"));
  EXPECT_EQ(e.value(), "nan");
  e = error(with(kSmall, "3 1 0.0127 900 0.3 0.2 0.1", "1 1 0.0127 900 0.3 0.2 0.1"));
  EXPECT_NE(e.rule().find("appears twice in Atoms"), std::string::npos);
  e = error(with(kSmall, "3 0 0 0 0 0 13.72", "7 0 0 0 0 0 13.72"));
  EXPECT_EQ(e.where(), "line 20") << e.what();
  EXPECT_NE(e.rule().find("not in Atoms"), std::string::npos);
  e = error(with(kSmall, "3 0 0 0 0 0 13.72", ""));
  EXPECT_NE(e.rule().find("no line in the Velocities"), std::string::npos);
  e = error(with(kSmall, "Atoms # sphere", "Atoms # atomic"));
  EXPECT_NE(e.rule().find("atom_style sphere"), std::string::npos);
  e = error(with(kSmall, "Velocities", "Velocitys"));
  EXPECT_EQ(e.rule(), "unknown section name");
  e = error(kSmall.substr(0, kSmall.find("Atoms")));
  EXPECT_EQ(e.rule(), "no Atoms section");
  EXPECT_THROW(read_lammps_data(test::scratch_dir() / "absent.data"), InputError);
}

}  // namespace
}  // namespace pfw::io
