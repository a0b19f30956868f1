// The scene config loader: values and defaults of a good config, and one test
// per validation rule (message parts: where, value, rule).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include "common/input_error.hpp"
#include "io/candidates_file.hpp"
#include "io/config_load.hpp"
#include "wheel/carcass_sizing.hpp"
#include "test_util.hpp"

namespace pfw::io {
namespace {

using test::scratch_dir;
using test::write_file;

// Smallest valid config: the required keys only.
const std::string kMinimal = R"(time: {duration_s: 0.5}
materials:
  - {name: pp, density_kg_per_m3: 900, youngs_modulus_pa: 1.0e7, poisson_ratio: 0.3, restitution: 0.6, sliding_friction: 0.4}
particles: {material: pp, radius_m: 0.00635, count: 100}
walls:
  - {kind: cylinder, material: pp, radius_m: 0.15, length_m: 0.1, motion: {rpm: 131}}
)";

// Replaces the first `from` in `text` by `to` (the test fails if absent).
std::string with(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

SceneConfig load(const std::string& text, const std::vector<std::string>& sets = {}) {
  const auto file = write_file(scratch_dir() / "scene.yaml", text);
  return load_scene_config(file, sets);
}

InputError load_error(const std::string& text, const std::vector<std::string>& sets = {}) {
  const auto file = write_file(scratch_dir() / "scene.yaml", text);
  try {
    load_scene_config(file, sets);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file.string());
    return e;
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return InputError("", "", "", "");
}

TEST(ConfigLoad, MinimalConfigGetsTheStructDefaults) {
  const SceneConfig c = load(kMinimal);
  const SceneConfig d;  // the defaults of scene_config.hpp
  EXPECT_EQ(c.time.duration_s, 0.5);
  EXPECT_EQ(c.time.step_s, d.time.step_s);
  EXPECT_EQ(c.time.rayleigh_fraction, d.time.rayleigh_fraction);
  EXPECT_EQ(c.time.seed, d.time.seed);
  EXPECT_EQ(c.gravity_mps2, d.gravity_mps2);
  EXPECT_EQ(c.contact.normal_damping, NormalDampingModel::tsuji);
  EXPECT_EQ(c.contact.rolling, RollingModel::none);
  EXPECT_EQ(c.contact.tangential_damping_factor, 1.0);
  ASSERT_EQ(c.materials.size(), 1u);
  EXPECT_EQ(c.materials[0].name, "pp");
  EXPECT_EQ(c.materials[0].youngs_modulus_pa, 1.0e7);
  EXPECT_EQ(c.materials[0].rolling_friction, 0.0);
  EXPECT_EQ(c.particles.fill, FillKind::lattice);
  EXPECT_EQ(c.particles.count, 100);
  EXPECT_EQ(c.particles.lattice_spacing_m, 0.0);
  EXPECT_FALSE(c.particles.initial_solid_body_rotation);
  ASSERT_EQ(c.walls.size(), 1u);
  EXPECT_EQ(c.walls[0].name, "cylinder0");  // default: kind + index
  EXPECT_EQ(c.walls[0].kind, WallKind::cylinder);
  EXPECT_EQ(c.walls[0].motion.rpm, 131.0);
  EXPECT_EQ(c.walls[0].motion.axis, (Vec3Array{0, 0, 1}));
  EXPECT_EQ(c.neighbour.skin_m, d.neighbour.skin_m);
  EXPECT_EQ(c.neighbour.sort_every_builds, d.neighbour.sort_every_builds);
  EXPECT_EQ(c.output.series_every_steps, d.output.series_every_steps);
  EXPECT_EQ(c.output.snapshot_every_steps, d.output.snapshot_every_steps);
  EXPECT_EQ(c.source_text, kMinimal);
  EXPECT_NE(c.source_file.find("scene.yaml"), std::string::npos);
}

TEST(ConfigLoad, EveryKeyIsRead) {
  const auto dir = scratch_dir();
  write_file(dir / "drum.stl", "solid d\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                               "endloop\nendfacet\nendsolid d\n");
  const std::string text = R"(
time: {duration_s: 2.5, step_s: 1.0e-5, rayleigh_fraction: 0.2, seed: 42}
gravity_mps2: [0, -1.62, 0]
contact: {normal_damping: tsuji, rolling: epsd, tangential_damping_factor: 0.5}
materials:
  - {name: pp, density_kg_per_m3: 900, youngs_modulus_pa: 1.5e9, poisson_ratio: 0.42, restitution: 0.6, sliding_friction: 0.4, rolling_friction: 0.01}
  - {name: steel, density_kg_per_m3: 7800, youngs_modulus_pa: 2.0e11, poisson_ratio: 0.29, restitution: 1, sliding_friction: 0}
particles: {material: pp, radius_m: 0.00635, count: 20000, fill: lattice, lattice_spacing_m: 0.0135,
            lattice_jitter_m: 0.0002, initial_solid_body_rotation: true}
walls:
  - {name: drum, kind: cylinder, material: steel, point_m: [0, 0, 0.01], axis: [0, 0, 2], radius_m: 0.3048,
     length_m: 0.27, motion: {rpm: -44, axis_point_m: [0, 0.1, 0], axis: [0, 0, -3]}}
  - {name: end_lo, kind: disc, material: steel, point_m: [0, 0, -0.135], normal: [0, 0, 1], disc_radius_m: 0.3048}
  - {kind: plane, material: pp, point_m: [0, -0.5, 0], normal: [0, 3, 4]}
  - {name: shell, kind: mesh, material: steel, mesh_file: drum.stl, mesh_scale: 0.001}
neighbour: {skin_m: 0.003175, sort_every_builds: 5}
output: {series_every_steps: 10, snapshot_every_steps: 0}
)";
  const SceneConfig c = load_scene_config(write_file(dir / "scene.yaml", text));
  EXPECT_EQ(c.time.duration_s, 2.5);
  EXPECT_EQ(c.time.step_s, 1.0e-5);
  EXPECT_EQ(c.time.rayleigh_fraction, 0.2);
  EXPECT_EQ(c.time.seed, 42u);
  EXPECT_EQ(c.gravity_mps2, (Vec3Array{0, -1.62, 0}));
  EXPECT_EQ(c.contact.normal_damping, NormalDampingModel::tsuji);
  EXPECT_EQ(c.contact.rolling, RollingModel::epsd);
  EXPECT_EQ(c.contact.tangential_damping_factor, 0.5);
  ASSERT_EQ(c.materials.size(), 2u);
  EXPECT_EQ(c.materials[0].poisson_ratio, 0.42);
  EXPECT_EQ(c.materials[0].rolling_friction, 0.01);
  EXPECT_EQ(c.materials[1].name, "steel");
  EXPECT_EQ(c.materials[1].restitution, 1.0);
  EXPECT_EQ(c.particles.count, 20000);
  EXPECT_EQ(c.particles.lattice_spacing_m, 0.0135);
  EXPECT_EQ(c.particles.lattice_jitter_m, 0.0002);
  EXPECT_TRUE(c.particles.initial_solid_body_rotation);
  ASSERT_EQ(c.walls.size(), 4u);
  const WallConfig& drum = c.walls[0];
  EXPECT_EQ(drum.name, "drum");
  EXPECT_EQ(drum.material, "steel");
  EXPECT_EQ(drum.point_m, (Vec3Array{0, 0, 0.01}));
  EXPECT_EQ(drum.axis, (Vec3Array{0, 0, 1}));  // normalised
  EXPECT_EQ(drum.radius_m, 0.3048);
  EXPECT_EQ(drum.length_m, 0.27);
  EXPECT_EQ(drum.motion.rpm, -44.0);
  EXPECT_EQ(drum.motion.axis_point_m, (Vec3Array{0, 0.1, 0}));
  EXPECT_EQ(drum.motion.axis, (Vec3Array{0, 0, -1}));
  EXPECT_EQ(c.walls[1].kind, WallKind::disc);
  EXPECT_EQ(c.walls[1].disc_radius_m, 0.3048);
  EXPECT_EQ(c.walls[1].motion.rpm, 0.0);  // no motion: at rest
  EXPECT_EQ(c.walls[2].name, "plane2");
  EXPECT_NEAR(c.walls[2].normal[1], 0.6, 1e-15);
  EXPECT_NEAR(c.walls[2].normal[2], 0.8, 1e-15);
  EXPECT_EQ(c.walls[3].kind, WallKind::mesh);
  EXPECT_EQ(c.walls[3].mesh_scale, 0.001);
  // Resolved against the config's folder, stored absolute.
  EXPECT_EQ(std::filesystem::path(c.walls[3].mesh_file), std::filesystem::absolute(dir / "drum.stl").lexically_normal());
  EXPECT_EQ(c.neighbour.skin_m, 0.003175);
  EXPECT_EQ(c.neighbour.sort_every_builds, 5);
  EXPECT_EQ(c.output.series_every_steps, 10);
  EXPECT_EQ(c.output.snapshot_every_steps, 0);
}

TEST(ConfigLoad, LammpsDataFill) {
  const auto dir = scratch_dir();
  write_file(dir / "state.data", "title\n\n1 atoms\n\nAtoms\n\n1 1 0.0127 900 0 0 0\n");
  const std::string text = with(kMinimal, "particles: {material: pp, radius_m: 0.00635, count: 100}",
                                "particles: {material: pp, fill: lammps_data, data_file: state.data}");
  const SceneConfig c = load_scene_config(write_file(dir / "scene.yaml", text));
  EXPECT_EQ(c.particles.fill, FillKind::lammps_data);
  EXPECT_EQ(std::filesystem::path(c.particles.data_file), (dir / "state.data").lexically_normal());
}

TEST(ConfigLoad, ShippedConfigsLoad) {
  for (const char* name : {"drum_benchmark.yaml", "drum_small.yaml"}) {
    SCOPED_TRACE(name);
    const SceneConfig c = load_scene_config(std::filesystem::path(PFW_SOURCE_DIR) / "configs" / name);
    EXPECT_EQ(c.walls.size(), 3u);
    EXPECT_EQ(c.walls[0].kind, WallKind::cylinder);
    for (const auto& w : c.walls) EXPECT_EQ(w.motion.rpm, 131.0) << w.name;
    EXPECT_EQ(c.particles.fill, FillKind::lattice);
    EXPECT_TRUE(c.particles.initial_solid_body_rotation);
  }
  const SceneConfig big = load_scene_config(std::filesystem::path(PFW_SOURCE_DIR) / "configs/drum_benchmark.yaml");
  EXPECT_EQ(big.particles.count, 20000);
  EXPECT_EQ(big.particles.radius_m, 0.00635);
  EXPECT_EQ(big.time.step_s, 5.0e-5);
  EXPECT_EQ(big.contact.normal_damping, NormalDampingModel::tsuji);
  EXPECT_EQ(big.walls[0].radius_m, 0.3048);
  EXPECT_EQ(big.walls[0].length_m, 0.27);
  const SceneConfig small = load_scene_config(std::filesystem::path(PFW_SOURCE_DIR) / "configs/drum_small.yaml");
  EXPECT_EQ(small.particles.count, 2000);
  EXPECT_EQ(small.walls[0].radius_m, 0.15);
  EXPECT_EQ(small.contact.normal_damping, NormalDampingModel::tsuji);
}

// ---- One test per rule --------------------------------------------------------

void expect_error(const InputError& e, const std::string& where, const std::string& value,
                  const std::string& rule_part) {
  EXPECT_EQ(e.where(), where) << e.what();
  EXPECT_EQ(e.value(), value) << e.what();
  EXPECT_NE(e.rule().find(rule_part), std::string::npos) << e.what();
}

TEST(ConfigRules, MessageFormat) {
  const auto e = load_error(with(kMinimal, "restitution: 0.6", "restitution: 1.5"));
  const std::string file = (scratch_dir() / "scene.yaml").string();
  EXPECT_EQ(std::string(e.what()), file + ": materials[0].restitution: value '1.5': must be in (0, 1]");
}

TEST(ConfigRules, UnknownKeyAnywhere) {
  expect_error(load_error(with(kMinimal, "motion: {rpm: 131}", "motoin: {rpm: 131}")), "walls[0].motoin", "",
               "unknown key (allowed: kind, name, material");
  expect_error(load_error(with(kMinimal, "motion: {rpm: 131}", "motion: {rmp: 131}")), "walls[0].motion.rmp", "",
               "unknown key");
  expect_error(load_error(kMinimal + "extra: 1\n"), "extra", "", "unknown key");
  expect_error(load_error(with(kMinimal, "duration_s: 0.5", "duration_s: 0.5, dt: 1")), "time.dt", "", "unknown key");
}

TEST(ConfigRules, DuplicateKey) {
  expect_error(load_error(with(kMinimal, "duration_s: 0.5", "duration_s: 0.5, duration_s: 1")), "time.duration_s",
               "", "key given twice");
}

TEST(ConfigRules, MissingRequired) {
  expect_error(load_error(with(kMinimal, "time: {duration_s: 0.5}\n", "")), "time", "", "required section is missing");
  expect_error(load_error(with(kMinimal, "time: {duration_s: 0.5}", "time: {step_s: 0}")), "time.duration_s", "",
               "required key is missing");
  expect_error(load_error(with(kMinimal, "radius_m: 0.00635, ", "")), "particles.radius_m", "",
               "required key is missing (fill is lattice)");
  expect_error(load_error(with(kMinimal, "count: 100", "radius_m: 0.001")), "particles.radius_m", "", "given twice");
  expect_error(load_error(with(kMinimal, ", sliding_friction: 0.4", "")), "materials[0].sliding_friction", "",
               "required key is missing");
  expect_error(load_error(with(kMinimal, "radius_m: 0.15, ", "")), "walls[0].radius_m", "",
               "required key is missing (kind is cylinder)");
  expect_error(load_error(with(kMinimal, "kind: cylinder, ", "")), "walls[0].kind", "", "required key is missing");
  expect_error(load_error(with(kMinimal, "material: pp, radius_m", "radius_m")), "particles.material", "",
               "required key is missing");
}

TEST(ConfigRules, MaterialsListNeedsOneItem) {
  const std::string no_mat = "time: {duration_s: 0.5}\nmaterials: []\nparticles: {material: pp, radius_m: 0.1, count: 1}\n";
  expect_error(load_error(no_mat), "materials", "[]", "at least 1 item");
  const std::string absent = "time: {duration_s: 0.5}\nparticles: {material: pp, radius_m: 0.1, count: 1}\n";
  expect_error(load_error(absent), "materials", "", "required section is missing");
}

TEST(ConfigRules, WrongType) {
  expect_error(load_error(with(kMinimal, "duration_s: 0.5", "duration_s: half")), "time.duration_s", "half",
               "must be a number > 0");
  expect_error(load_error(with(kMinimal, "duration_s: 0.5", "duration_s: '0.5'")), "time.duration_s", "0.5",
               "must be a number");
  expect_error(load_error(with(kMinimal, "duration_s: 0.5", "duration_s: [0.5]")), "time.duration_s", "[0.5]",
               "must be a number");
  expect_error(load_error(with(kMinimal, "count: 100", "count: 100.5")), "particles.count", "100.5",
               "must be an integer >= 1");
  expect_error(load_error(with(kMinimal, "count: 100", "count: 2e4")), "particles.count", "2e4", "must be an integer");
  expect_error(load_error(kMinimal + "gravity_mps2: [0, -9.81]\n"), "gravity_mps2", "[0, -9.81]",
               "must be a list of exactly 3 numbers");
  expect_error(load_error(kMinimal + "gravity_mps2: [0, g, 0]\n"), "gravity_mps2[1]", "g", "must be a number");
  expect_error(load_error(kMinimal + "gravity_mps2: -9.81\n"), "gravity_mps2", "-9.81", "exactly 3 numbers");
  expect_error(load_error(with(kMinimal, "count: 100", "count: 100, initial_solid_body_rotation: yes")),
               "particles.initial_solid_body_rotation", "yes", "must be true or false");
  expect_error(load_error(with(kMinimal, "time: {duration_s: 0.5}", "time: 0.5")), "time", "0.5",
               "must be a map of keys");
  expect_error(load_error(with(kMinimal, "walls:\n  - {kind", "walls:\n  - 3\n  - {kind")), "walls[0]", "3",
               "must be a map of keys");
  expect_error(load_error(kMinimal + "neighbour: {skin_m: .nan}\n"), "neighbour.skin_m", ".nan", "must be a number");
}

TEST(ConfigRules, Ranges) {
  struct Case { std::string from, to, where, value, rule; };
  const std::vector<Case> cases = {
      {"density_kg_per_m3: 900", "density_kg_per_m3: 0", "materials[0].density_kg_per_m3", "0", "must be > 0"},
      {"youngs_modulus_pa: 1.0e7", "youngs_modulus_pa: -1", "materials[0].youngs_modulus_pa", "-1", "must be > 0"},
      {"poisson_ratio: 0.3", "poisson_ratio: 0.5", "materials[0].poisson_ratio", "0.5", "must be in [0, 0.5)"},
      {"poisson_ratio: 0.3", "poisson_ratio: -0.1", "materials[0].poisson_ratio", "-0.1", "must be in [0, 0.5)"},
      {"restitution: 0.6", "restitution: 0", "materials[0].restitution", "0", "must be in (0, 1]"},
      {"sliding_friction: 0.4", "sliding_friction: -0.4", "materials[0].sliding_friction", "-0.4", "must be >= 0"},
      {"sliding_friction: 0.4", "sliding_friction: 0.4, rolling_friction: -1", "materials[0].rolling_friction", "-1",
       "must be >= 0"},
      {"radius_m: 0.00635", "radius_m: -0.00635", "particles.radius_m", "-0.00635", "must be > 0"},
      {"count: 100", "count: 0", "particles.count", "0", "must be >= 1"},
      {"duration_s: 0.5", "duration_s: 0", "time.duration_s", "0", "must be > 0"},
      {"duration_s: 0.5", "duration_s: 0.5, step_s: -1e-5", "time.step_s", "-1e-5", "must be >= 0"},
      {"duration_s: 0.5", "duration_s: 0.5, rayleigh_fraction: 0", "time.rayleigh_fraction", "0", "must be in (0, 1]"},
      {"duration_s: 0.5", "duration_s: 0.5, rayleigh_fraction: 1.2", "time.rayleigh_fraction", "1.2",
       "must be in (0, 1]"},
      {"radius_m: 0.15", "radius_m: 0", "walls[0].radius_m", "0", "must be > 0"},
      {"length_m: 0.1", "length_m: -0.1", "walls[0].length_m", "-0.1", "must be >= 0"},
      {"{rpm: 131}", "{rpm: 131, axis: [0, 0, 0]}", "walls[0].motion.axis", "[0, 0, 0]", "must be a non-zero direction"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.to);
    expect_error(load_error(with(kMinimal, c.from, c.to)), c.where, c.value, c.rule);
  }
  expect_error(load_error(kMinimal + "neighbour: {skin_m: -1}\n"), "neighbour.skin_m", "-1", "must be >= 0");
  expect_error(load_error(kMinimal + "neighbour: {sort_every_builds: 0}\n"), "neighbour.sort_every_builds", "0",
               "must be >= 1");
  expect_error(load_error(kMinimal + "output: {series_every_steps: 0}\n"), "output.series_every_steps", "0",
               "must be >= 1");
  expect_error(load_error(kMinimal + "output: {snapshot_every_steps: -1}\n"), "output.snapshot_every_steps", "-1",
               "must be >= 0");
  expect_error(load_error(kMinimal + "  - {kind: disc, material: pp, disc_radius_m: 0}\n"), "walls[1].disc_radius_m",
               "0", "must be > 0");
  expect_error(load_error(kMinimal + "  - {kind: plane, material: pp, normal: [0, 0, 0]}\n"), "walls[1].normal",
               "[0, 0, 0]", "non-zero");
  expect_error(load_error(with(kMinimal, "duration_s: 0.5", "duration_s: 0.5, seed: -1")), "time.seed", "-1",
               "must be >= 0");
}

TEST(ConfigRules, Enums) {
  expect_error(load_error(kMinimal + "contact: {normal_damping: hooke}\n"), "contact.normal_damping", "hooke",
               "must be one of tsuji");
  expect_error(load_error(kMinimal + "contact: {rolling: yes}\n"), "contact.rolling", "yes", "must be one of none, epsd");
  expect_error(load_error(with(kMinimal, "kind: cylinder", "kind: cone")), "walls[0].kind", "cone",
               "must be one of plane, disc, cylinder, mesh");
  expect_error(load_error(with(kMinimal, "count: 100", "count: 100, fill: random")), "particles.fill", "random",
               "must be one of lattice, lammps_data");
}

TEST(ConfigRules, KeysThatDoNotApplyToTheKind) {
  expect_error(load_error(kMinimal + "  - {kind: plane, material: pp, radius_m: 0.1}\n"), "walls[1].radius_m", "",
               "applies only when kind is cylinder");
  expect_error(load_error(with(kMinimal, "count: 100", "count: 100, data_file: x.data")), "particles.data_file", "",
               "applies only when fill is lammps_data");
}

TEST(ConfigRules, MaterialNames) {
  expect_error(load_error(with(kMinimal, "material: pp, radius_m: 0.00635", "material: steel, radius_m: 0.00635")),
               "particles.material", "steel", "no material of that name (defined: pp)");
  expect_error(load_error(with(kMinimal, "kind: cylinder, material: pp", "kind: cylinder, material: steel")),
               "walls[0].material", "steel", "no material of that name");
  const std::string twice =
      with(kMinimal, "materials:\n",
           "materials:\n  - {name: pp, density_kg_per_m3: 1, youngs_modulus_pa: 1, poisson_ratio: 0, restitution: 1, "
           "sliding_friction: 0}\n");
  expect_error(load_error(twice), "materials[1].name", "pp", "material names must be unique");
}

TEST(ConfigRules, WallNames) {
  expect_error(load_error(kMinimal + "  - {kind: plane, material: pp, name: cylinder0}\n"), "walls[1].name",
               "cylinder0", "wall names must be unique");
}

TEST(ConfigRules, FilesMustExist) {
  expect_error(load_error(kMinimal + "  - {kind: mesh, material: pp, mesh_file: nowhere.stl}\n"), "walls[1].mesh_file",
               "nowhere.stl", "must name an existing file");
  expect_error(load_error(with(kMinimal, "radius_m: 0.00635, count: 100", "fill: lammps_data")),
               "particles.data_file", "", "required key is missing (fill is lammps_data)");
  expect_error(load_error(with(kMinimal, "radius_m: 0.00635, count: 100", "fill: lammps_data, data_file: no.data")),
               "particles.data_file", "no.data", "must name an existing file");
}

TEST(ConfigRules, LatticeNeedsACylinder) {
  const std::string no_walls = kMinimal.substr(0, kMinimal.find("walls:"));
  expect_error(load_error(no_walls), "particles.fill", "lattice", "needs a cylinder wall");
}

TEST(ConfigRules, NotYaml) {
  const auto e = load_error("time: {duration_s: 0.5\nmaterials: [\n  - {name: pp\n");
  EXPECT_EQ(e.where().rfind("line ", 0), 0u) << e.what();
  EXPECT_NE(e.rule().find("not valid YAML"), std::string::npos) << e.what();
  const auto e2 = load_error("time:\n  duration_s: 0.5\n   bad indent: [\n");
  EXPECT_EQ(e2.where(), "line 3") << e2.what();
  expect_error(load_error("just some words\n"), "line 1", "just some words", "must be a map of keys");
}

TEST(ConfigRules, MissingFile) {
  try {
    load_scene_config(scratch_dir() / "absent.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(e.rule().find("cannot open"), std::string::npos);
  }
}

// docs/config_reference.md carries each generated reference between two
// markers; regenerate with `pfw_io_tests --gtest_filter=ConfigReference.*`
// and PFW_WRITE_CONFIG_REFERENCE=1 in the environment.
void check_generated(const std::string& marker, const std::string& generated) {
  const auto path = std::filesystem::path(PFW_SOURCE_DIR) / "docs/config_reference.md";
  std::string doc = test::read_file(path);
  const std::string begin = "<!-- BEGIN GENERATED: " + marker + " -->\n";
  const std::string end = "<!-- END GENERATED -->";
  const auto b = doc.find(begin);
  ASSERT_NE(b, std::string::npos) << marker;
  const auto e = doc.find(end, b);
  ASSERT_NE(e, std::string::npos) << marker;
  if (std::getenv("PFW_WRITE_CONFIG_REFERENCE")) {
    doc.replace(b + begin.size(), e - b - begin.size(), generated);
    write_file(path, doc);
  }
  EXPECT_EQ(doc.substr(b + begin.size(), e - b - begin.size()), generated)
      << "docs/config_reference.md is out of date: regenerate it (see this test)";
}

TEST(ConfigReference, DocsMatchTheSchema) { check_generated("config_reference_markdown()", config_reference_markdown()); }

TEST(ConfigReference, DocsMatchTheDropTestSchema) {
  check_generated("wheel_config_reference_markdown()", wheel_config_reference_markdown());
}

// Every drop test config under configs/rdt/ loads.
TEST(WheelConfig, TheShippedConfigsLoad) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(PFW_SOURCE_DIR) / "configs/rdt")) {
    if (e.path().extension() != ".yaml") continue;
    ASSERT_TRUE(is_wheel_test_config(e.path())) << e.path();
    const wheel::WheelRunConfig c = load_wheel_config(e.path());
    EXPECT_EQ(c.carcass.model, wheel::CarcassModel::chainmail) << e.path();
    ++n;
  }
  EXPECT_EQ(n, 9);  // eight thesis conditions and small.yaml
}

// Every candidates file under configs/candidates/ reads, and each of its
// candidates loads on small.yaml at the 3,000 spheres the files are run at.
TEST(WheelConfig, TheShippedCandidatesLoad) {
  int n = 0;
  const auto root = std::filesystem::path(PFW_SOURCE_DIR);
  for (const auto& e : std::filesystem::directory_iterator(root / "configs/candidates")) {
    if (e.path().extension() != ".yaml") continue;
    for (const Candidate& c : read_candidates_file(e.path())) {
      std::vector<std::string> sets{"fill.max_count=3000"};
      sets.insert(sets.end(), c.set.begin(), c.set.end());
      EXPECT_NO_THROW(load_wheel_config(root / "configs/rdt/small.yaml", sets)) << e.path() << ": " << c.name;
      ++n;
    }
  }
  EXPECT_GE(n, 2);
}

// The rig's chassis compliance: off by default, read when given, and a
// stiffness without a mass refused at the mass, naming the stiffness.
TEST(WheelConfig, ChassisComplianceKeys) {
  const auto small = std::filesystem::path(PFW_SOURCE_DIR) / "configs/rdt/small.yaml";
  const wheel::WheelRunConfig d = load_wheel_config(small);
  EXPECT_EQ(d.rig.chassis_stiffness_n_per_m, 0.0);
  EXPECT_EQ(d.rig.chassis_mass_kg, 0.0);
  EXPECT_EQ(d.rig.chassis_damping_ns_per_m, 0.0);
  const wheel::WheelRunConfig c = load_wheel_config(
      small, {"rig.chassis_stiffness_n_per_m=36513", "rig.chassis_mass_kg=60", "rig.chassis_damping_ns_per_m=700"});
  EXPECT_EQ(c.rig.chassis_stiffness_n_per_m, 36513.0);
  EXPECT_EQ(c.rig.chassis_mass_kg, 60.0);
  EXPECT_EQ(c.rig.chassis_damping_ns_per_m, 700.0);
  try {
    load_wheel_config(small, {"rig.chassis_stiffness_n_per_m=36513"});
    ADD_FAILURE() << "a chassis stiffness without a chassis mass was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "rig.chassis_mass_kg");
    EXPECT_EQ(e.value(), "0");
    EXPECT_NE(e.rule().find("must be > 0 when rig.chassis_stiffness_n_per_m > 0 (= 36513 N/m)"), std::string::npos)
        << e.rule();
  }
  try {
    load_wheel_config(small, {"rig.chassis_damping_ns_per_m=-1"});
    ADD_FAILURE() << "a negative chassis damping was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(e.where().find("rig.chassis_damping_ns_per_m"), std::string::npos) << e.what();
  }
}

// The carcass's shape ingredients: off by default; an out-of-round
// amplitude that would put the tread on the rim refused, naming the bound.
TEST(WheelConfig, CarcassShapeIngredientKeys) {
  const auto small = std::filesystem::path(PFW_SOURCE_DIR) / "configs/rdt/small.yaml";
  const wheel::WheelRunConfig d = load_wheel_config(small);
  EXPECT_EQ(d.carcass.shear_lock_angle_deg, 0.0);
  EXPECT_EQ(d.carcass.out_of_round_order, 0);
  EXPECT_EQ(d.carcass.out_of_round_amplitude_m, 0.0);
  const wheel::WheelRunConfig c = load_wheel_config(
      small, {"carcass.shear_lock_angle_deg=30", "carcass.out_of_round_order=2", "carcass.out_of_round_amplitude_m=0.01"});
  EXPECT_EQ(c.carcass.shear_lock_angle_deg, 30.0);
  EXPECT_EQ(c.carcass.out_of_round_order, 2);
  EXPECT_EQ(c.carcass.out_of_round_amplitude_m, 0.01);
  try {
    load_wheel_config(small, {"carcass.out_of_round_amplitude_m=-0.2"});
    ADD_FAILURE() << "an amplitude reaching the rim was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "carcass.out_of_round_amplitude_m");
    EXPECT_EQ(e.value(), "-0.2");
    EXPECT_NE(e.rule().find("must be below carcass.outer_radius_m - rim.radius_m (= 0.1778 m)"), std::string::npos)
        << e.rule();
  }
  try {
    load_wheel_config(small, {"carcass.shear_lock_angle_deg=90"});
    ADD_FAILURE() << "a lock angle of 90 degrees was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(e.where().find("carcass.shear_lock_angle_deg"), std::string::npos) << e.what();
  }
}

// carcass.sizing: as_given by default (the file's geometry); from_fill
// derives the tread and the beads from the width and the full fill. A --set
// of the sizing drops the file's geometry keys; the same keys given in the
// file or by --set beside from_fill are refused, as is a width that cannot
// hold the fill.
TEST(WheelConfig, CarcassSizingKeys) {
  const auto small = std::filesystem::path(PFW_SOURCE_DIR) / "configs/rdt/small.yaml";
  const wheel::WheelRunConfig d = load_wheel_config(small);
  EXPECT_EQ(d.carcass.sizing, wheel::CarcassSizing::as_given);
  EXPECT_EQ(d.carcass.outer_radius_m, 0.3048);
  EXPECT_EQ(d.fill.placement, wheel::FillPlacement::lattice);
  const wheel::WheelRunConfig c = load_wheel_config(small, {"carcass.sizing=from_fill", "fill.placement=random"});
  const wheel::MeridianArc arc =
      wheel::size_arc_to_hold(0.127, 0.2667, wheel::FillConfig{}.full_charge_volume_m3() / 0.60);
  EXPECT_EQ(c.carcass.outer_radius_m, arc.tread_radius_m);
  EXPECT_EQ(c.carcass.bead_half_width_m, arc.bead_half_width_m);
  EXPECT_NEAR(c.carcass.outer_radius_m, 0.2739, 5e-5);  // 21.57 in (tests/wheel/test_carcass_sizing.cpp)
  EXPECT_EQ(c.fill.placement, wheel::FillPlacement::random);
  const auto refused = [&](const std::vector<std::string>& sets, const std::string& where, const std::string& rule) {
    try {
      load_wheel_config(small, sets);
      ADD_FAILURE() << "accepted: " << sets.back();
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), where) << e.what();
      EXPECT_NE(e.rule().find(rule), std::string::npos) << e.what();
    }
  };
  refused({"carcass.outer_radius_m=0.3", "carcass.sizing=from_fill"}, "carcass.outer_radius_m",
          "applies only when sizing is as_given");
  refused({"carcass.ground_width_m=0.25"}, "carcass.ground_width_m", "applies only when sizing is from_fill");
  refused({"carcass.sizing=from_fill", "carcass.ground_width_m=0.1"}, "carcass.ground_width_m",
          "cannot hold the 100 % fill");
  refused({"fill.placement=poured"}, "fill.placement", "one of lattice, random");
  // The file itself giving its geometry beside from_fill.
  std::ifstream in(small);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find("  model: chainmail");
  ASSERT_NE(at, std::string::npos);
  text.insert(at, "  sizing: from_fill\n");
  try {
    load_wheel_config_text(text, small, {});
    ADD_FAILURE() << "a file's outer radius beside sizing from_fill was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "carcass.outer_radius_m") << e.what();
  }
}

// Where the motor's reaction goes: arm by default (the rig of before), ground
// read when set, and anything else refused naming the key and the choices.
TEST(WheelConfig, MotorReactionKey) {
  const auto small = std::filesystem::path(PFW_SOURCE_DIR) / "configs/rdt/small.yaml";
  EXPECT_EQ(load_wheel_config(small).rig.motor_reaction, rig::MotorReaction::arm);
  EXPECT_EQ(load_wheel_config(small, {"rig.motor_reaction=ground"}).rig.motor_reaction, rig::MotorReaction::ground);
  EXPECT_EQ(load_wheel_config(small, {"rig.motor_reaction=arm"}).rig.motor_reaction, rig::MotorReaction::arm);
  try {
    load_wheel_config(small, {"rig.motor_reaction=chassis"});
    ADD_FAILURE() << "a motor reaction 'chassis' was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "rig.motor_reaction");
    EXPECT_EQ(e.value(), "chassis");
    EXPECT_NE(e.rule().find("must be one of arm, ground"), std::string::npos) << e.rule();
  }
}

}  // namespace
}  // namespace pfw::io
