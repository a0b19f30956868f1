// --set key.path=value overrides: applied to the YAML tree before validation,
// paths checked against the schema.
#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "io/config_load.hpp"
#include "test_util.hpp"

namespace pfw::io {
namespace {

const std::string kBase = R"(time: {duration_s: 0.5}
materials:
  - {name: pp, density_kg_per_m3: 900, youngs_modulus_pa: 1.0e7, poisson_ratio: 0.3, restitution: 0.6, sliding_friction: 0.4}
particles: {material: pp, radius_m: 0.00635, count: 100}
walls:
  - {kind: cylinder, material: pp, radius_m: 0.15, length_m: 0.1, motion: {rpm: 131}}
  - {kind: disc, material: pp, disc_radius_m: 0.15}
)";

SceneConfig load(const std::vector<std::string>& sets) {
  return load_scene_config(test::write_file(test::scratch_dir() / "scene.yaml", kBase), sets);
}

InputError error(const std::vector<std::string>& sets) {
  try {
    load(sets);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("", "", "", "");
}

TEST(Overrides, ScalarsListsAndNewSections) {
  const SceneConfig c = load({"time.duration_s=0.1", "walls[0].motion.rpm=44", "particles.count=500",
                              "gravity_mps2=[0,-1.62,0]", "walls[1].motion.rpm=-10", "output.series_every_steps=7",
                              "contact.normal_damping=tsuji"});
  EXPECT_EQ(c.time.duration_s, 0.1);
  EXPECT_EQ(c.walls[0].motion.rpm, 44.0);
  EXPECT_EQ(c.walls[1].motion.rpm, -10.0);  // motion did not exist in the file
  EXPECT_EQ(c.particles.count, 500);
  EXPECT_EQ(c.gravity_mps2, (Vec3Array{0, -1.62, 0}));
  EXPECT_EQ(c.output.series_every_steps, 7);  // section did not exist in the file
  EXPECT_EQ(c.contact.normal_damping, NormalDampingModel::tsuji);
}

TEST(Overrides, SourceTextIsTheEffectiveConfigPlusTheOriginal) {
  const SceneConfig c = load({"time.duration_s=0.1"});
  EXPECT_NE(c.source_text.find("--set time.duration_s=0.1"), std::string::npos);
  EXPECT_NE(c.source_text.find("# --- original text of"), std::string::npos);
  EXPECT_NE(c.source_text.find("# time: {duration_s: 0.5}"), std::string::npos);
  // The stored text loads by itself and gives the overridden value.
  const SceneConfig again = load_scene_config_text(c.source_text, test::scratch_dir() / "again.yaml");
  EXPECT_EQ(again.time.duration_s, 0.1);
  EXPECT_EQ(again.particles.count, 100);
}

TEST(Overrides, LastOneWins) { EXPECT_EQ(load({"particles.count=5", "particles.count=6"}).particles.count, 6); }

TEST(Overrides, BadValuesAreReportedAtTheirKey) {
  const auto e = error({"time.duration_s=-1"});
  EXPECT_EQ(e.where(), "time.duration_s");
  EXPECT_EQ(e.value(), "-1");
  EXPECT_EQ(e.rule(), "must be > 0 (value from --set)");
  EXPECT_EQ(error({"gravity_mps2=[0,1]"}).where(), "gravity_mps2");
}

TEST(Overrides, PathsMustExistInTheSchema) {
  const auto e = error({"walls[0].motoin.rpm=44"});
  EXPECT_EQ(e.where(), "--set walls[0].motoin.rpm=44");
  EXPECT_NE(e.rule().find("no key 'walls[0].motoin' in the config schema"), std::string::npos) << e.what();
  EXPECT_NE(error({"tim.duration_s=1"}).rule().find("no key 'tim'"), std::string::npos);
  EXPECT_NE(error({"time.duration_s.x=1"}).rule().find("has no keys below it"), std::string::npos);
  EXPECT_NE(error({"walls.motion.rpm=1"}).rule().find("is a list: give an index"), std::string::npos);
  EXPECT_NE(error({"time[0].duration_s=1"}).rule().find("is not a list"), std::string::npos);
  EXPECT_NE(error({"walls[5].motion.rpm=1"}).rule().find("has 2 item(s): no index 5"), std::string::npos);
  EXPECT_NE(error({"time.duration_s"}).rule().find("must be key.path=value"), std::string::npos);
  EXPECT_NE(error({"=3"}).rule().find("must be key.path=value"), std::string::npos);
  EXPECT_NE(error({"time..duration_s=3"}).rule().find("not a key path segment"), std::string::npos);
  // Found by fuzzing (tests/fuzz/findings): an index past long's range threw
  // std::out_of_range, a 60,000-character key overflowed std::regex's stack.
  EXPECT_NE(error({"walls[99999999999999999999].motion.rpm=1"}).rule().find("list index too large"),
            std::string::npos);
  EXPECT_NE(error({std::string(60000, 'a') + "=1"}).rule().find("key path longer than 256 characters"),
            std::string::npos);
  EXPECT_NE(error({"gravity_mps2=[0,"}).rule().find("value is not valid YAML"), std::string::npos);
}

}  // namespace
}  // namespace pfw::io
