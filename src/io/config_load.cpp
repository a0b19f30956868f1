#include "io/config_load.hpp"

#include <fstream>
#include <regex>
#include <sstream>

#include "common/input_error.hpp"
#include "io/config_schema.hpp"

namespace pfw::io {

using schema::Need;
using schema::Section;
using schema::VecKind;

namespace {

// Enum spellings: one table each, used by the schema and by to_string.
const std::vector<std::pair<std::string, WallKind>> kWallKinds{
    {"plane", WallKind::plane}, {"disc", WallKind::disc}, {"cylinder", WallKind::cylinder}, {"mesh", WallKind::mesh}};
const std::vector<std::pair<std::string, FillKind>> kFillKinds{{"lattice", FillKind::lattice},
                                                               {"lammps_data", FillKind::lammps_data}};
const std::vector<std::pair<std::string, NormalDampingModel>> kDampingModels{
    {"tsuji", NormalDampingModel::tsuji}};
const std::vector<std::pair<std::string, RollingModel>> kRollingModels{{"none", RollingModel::none},
                                                                       {"epsd", RollingModel::epsd}};

template <class E>
const char* name_of(const std::vector<std::pair<std::string, E>>& table, E value) {
  for (const auto& [name, v] : table)
    if (v == value) return name.c_str();
  return "?";
}

// Rules that span keys or sections, run once the whole scene is read.
void check_scene(SceneConfig& s, const schema::Context& ctx, const std::string&) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < s.materials.size(); ++i) {
    for (const auto& n : names)
      if (n == s.materials[i].name)
        ctx.fail("materials[" + std::to_string(i) + "].name", n, "material names must be unique");
    names.push_back(s.materials[i].name);
  }
  const auto known_material = [&](const std::string& path, const std::string& name) {
    for (const auto& n : names)
      if (n == name) return;
    ctx.fail(path, name, "no material of that name (defined: " + schema::join(names, ", ") + ")");
  };
  known_material("particles.material", s.particles.material);

  bool has_cylinder = false;
  std::vector<std::string> wall_names;
  for (std::size_t i = 0; i < s.walls.size(); ++i) {
    WallConfig& w = s.walls[i];
    const std::string path = "walls[" + std::to_string(i) + "]";
    known_material(path + ".material", w.material);
    if (w.name.empty()) w.name = std::string(to_string(w.kind)) + std::to_string(i);
    for (const auto& n : wall_names)
      if (n == w.name) ctx.fail(path + ".name", w.name, "wall names must be unique");
    wall_names.push_back(w.name);
    has_cylinder = has_cylinder || w.kind == WallKind::cylinder;
  }
  // The lattice fill and the solid-body start both use the first cylinder wall
  // (scene_config.hpp, ParticlesConfig).
  if (s.particles.fill == FillKind::lattice && !has_cylinder)
    ctx.fail("particles.fill", "lattice", "needs a cylinder wall to fill (walls has none)");
  if (s.particles.initial_solid_body_rotation && !has_cylinder)
    ctx.fail("particles.initial_solid_body_rotation", "true", "needs a cylinder wall whose motion to follow");
}

// The whole schema, built once. Every key of the config is one row below.
struct SceneSchema {
  Section<TimeConfig> time;
  Section<ContactConfig> contact;
  Section<MaterialConfig> material;
  Section<ParticlesConfig> particles;
  Section<WallMotionConfig> motion;
  Section<WallConfig> wall;
  Section<NeighbourConfig> neighbour;
  Section<OutputConfig> output;
  Section<SceneConfig> scene;

  SceneSchema() {
    using schema::closed_open;
    using schema::ge;
    using schema::gt;
    using schema::open_closed;
    time.number("duration_s", &TimeConfig::duration_s, Need::required, gt(0), "simulated time, s")
        .number("step_s", &TimeConfig::step_s, Need::optional, ge(0),
                "time step, s; 0: rayleigh_fraction * Rayleigh time (a step above the Rayleigh time is refused)")
        .number("rayleigh_fraction", &TimeConfig::rayleigh_fraction, Need::optional, open_closed(0, 1),
                "automatic step as a fraction of the Rayleigh time")
        .integer("seed", &TimeConfig::seed, Need::optional, std::uint64_t{0},
                 "random seed (lattice jitter)");

    contact.choice("normal_damping", &ContactConfig::normal_damping, Need::optional, kDampingModels,
                   "normal damping from restitution: tsuji (as LAMMPS and LIGGGHTS; exact head-on e for Hertz)")
        .choice("rolling", &ContactConfig::rolling, Need::optional, kRollingModels,
                "rolling resistance model")
        .number("tangential_damping_factor", &ContactConfig::tangential_damping_factor, Need::optional, ge(0),
                "tangential damping as a multiple of the normal damping ratio");

    material.text("name", &MaterialConfig::name, Need::required, "unique name, referenced by particles and walls")
        .number("density_kg_per_m3", &MaterialConfig::density_kg_per_m3, Need::required, gt(0), "kg/m^3")
        .number("youngs_modulus_pa", &MaterialConfig::youngs_modulus_pa, Need::required, gt(0), "Pa")
        .number("poisson_ratio", &MaterialConfig::poisson_ratio, Need::required, closed_open(0, 0.5), "")
        .number("restitution", &MaterialConfig::restitution, Need::required, open_closed(0, 1),
                "normal coefficient of restitution")
        .number("sliding_friction", &MaterialConfig::sliding_friction, Need::required, ge(0),
                "Coulomb coefficient")
        .number("rolling_friction", &MaterialConfig::rolling_friction, Need::optional, ge(0),
                "rolling resistance coefficient (dimensionless)");

    particles.choice("fill", &ParticlesConfig::fill, Need::optional, kFillKinds,
                     "lattice: jittered cubic lattice in the first cylinder wall; lammps_data: read data_file")
        .discriminates()
        .text("material", &ParticlesConfig::material, Need::required, "material name")
        .number("radius_m", &ParticlesConfig::radius_m, Need::optional, gt(0), "m")
        .when({"lattice"}, {"lattice"})
        .integer("count", &ParticlesConfig::count, Need::optional, std::int64_t{1}, "number of particles")
        .when({"lattice"}, {"lattice"})
        .number("lattice_spacing_m", &ParticlesConfig::lattice_spacing_m, Need::optional, ge(0),
                "m; 0: 2.1 radius")
        .when({"lattice"})
        .number("lattice_jitter_m", &ParticlesConfig::lattice_jitter_m, Need::optional, ge(0),
                "uniform +- jitter of each site, m")
        .when({"lattice"})
        .boolean("initial_solid_body_rotation", &ParticlesConfig::initial_solid_body_rotation,
                 "start with the first cylinder's rigid rotation (omega x r and spin omega)")
        .file("data_file", &ParticlesConfig::data_file, Need::optional,
              "LAMMPS data file (atom_style sphere); gives count, radii, densities, positions")
        .when({"lammps_data"}, {"lammps_data"});

    motion.number("rpm", &WallMotionConfig::rpm, Need::optional, schema::any(),
                  "rotation rate, rev/min; positive is right-handed about axis")
        .vec3("axis_point_m", &WallMotionConfig::axis_point_m, Need::optional, VecKind::any, "a point on the axis, m")
        .vec3("axis", &WallMotionConfig::axis, Need::optional, VecKind::direction, "rotation axis");

    // kind is required although WallKind has a default: the kind decides which
    // keys apply, and a wall silently taken as a plane would be a trap.
    wall.choice("kind", &WallConfig::kind, Need::required, kWallKinds, "wall shape")
        .discriminates()
        .text("name", &WallConfig::name, Need::optional, "unique name (default: kind + index, e.g. cylinder0)")
        .text("material", &WallConfig::material, Need::required, "material name")
        .vec3("point_m", &WallConfig::point_m, Need::optional, VecKind::any,
              "plane/disc: a point on it; cylinder: centre of the axis segment, m")
        .when({"plane", "disc", "cylinder"})
        .vec3("normal", &WallConfig::normal, Need::optional, VecKind::direction,
              "normal pointing to the particles' side")
        .when({"plane", "disc"})
        .number("disc_radius_m", &WallConfig::disc_radius_m, Need::optional, gt(0), "radius of the disc, m")
        .when({"disc"}, {"disc"})
        .vec3("axis", &WallConfig::axis, Need::optional, VecKind::direction, "cylinder axis")
        .when({"cylinder"})
        .number("radius_m", &WallConfig::radius_m, Need::optional, gt(0), "inner radius, m (particles inside)")
        .when({"cylinder"}, {"cylinder"})
        .number("length_m", &WallConfig::length_m, Need::optional, ge(0),
                "length along the axis centred on point_m, m; 0: infinite")
        .when({"cylinder"})
        .file("mesh_file", &WallConfig::mesh_file, Need::optional, "ASCII or binary STL file")
        .when({"mesh"}, {"mesh"})
        .number("mesh_scale", &WallConfig::mesh_scale, Need::optional, gt(0),
                "factor from file units to metres (0.001 for mm)")
        .when({"mesh"})
        .section("motion", &WallConfig::motion, Need::optional, motion, "prescribed rotation (default: at rest)");

    neighbour.number("skin_m", &NeighbourConfig::skin_m, Need::optional, ge(0),
                     "neighbour-list skin, m; 0: 0.25 particle diameter")
        .integer("sort_every_builds", &NeighbourConfig::sort_every_builds, Need::optional, 1,
                 "spatial re-sort of the particles every this many list builds");

    output.integer("series_every_steps", &OutputConfig::series_every_steps, Need::optional, std::int64_t{1},
                   "energies, contacts and wall loads every this many steps")
        .integer("snapshot_every_steps", &OutputConfig::snapshot_every_steps, Need::optional, std::int64_t{0},
                 "particle states every this many steps; 0: first and last only");

    scene.section("time", &SceneConfig::time, Need::required, time, "time span and step")
        .vec3("gravity_mps2", &SceneConfig::gravity_mps2, Need::optional, VecKind::any, "gravity, m/s^2")
        .section("contact", &SceneConfig::contact, Need::optional, contact, "contact model choices")
        .list("materials", &SceneConfig::materials, 1, material, "material table")
        .section("particles", &SceneConfig::particles, Need::required, particles, "the particles and their fill")
        .list("walls", &SceneConfig::walls, 0, wall, "walls, in order (wall loads are reported in this order)")
        .section("neighbour", &SceneConfig::neighbour, Need::optional, neighbour, "neighbour search")
        .section("output", &SceneConfig::output, Need::optional, output, "what the run writes and how often")
        .check(check_scene);
  }
};

const SceneSchema& scene_schema() {
  static const SceneSchema s;
  return s;
}

// One parsed `--set key.path=value`: the path's segments, each a key and an
// optional list index.
struct PathSegment {
  std::string key;
  long index = -1;
};

// Applies one override to the tree, after checking its path against the schema.
void apply_override(YAML::Node& root, const std::string& text, schema::Context& ctx) {
  const std::string where = "--set " + text;
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(ctx.file, where, "", "must be key.path=value");
  const std::string path = text.substr(0, eq);
  const std::string value_text = text.substr(eq + 1);

  static const std::regex seg_re(R"(([A-Za-z_][A-Za-z0-9_]*)(\[([0-9]+)\])?)");
  std::vector<PathSegment> segs;
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) {
    std::smatch m;
    if (!std::regex_match(part, m, seg_re))
      throw InputError(ctx.file, where, part, "not a key path segment (key or key[index])");
    segs.push_back({m[1].str(), m[3].matched ? std::stol(m[3].str()) : -1});
  }
  if (path.back() == '.' || segs.empty()) throw InputError(ctx.file, where, path, "not a key path");

  // Check against the schema and walk the tree, creating maps as needed.
  const schema::SectionInfo* sec = &scene_schema().scene;
  YAML::Node cur;
  cur.reset(root);
  std::string so_far;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const PathSegment& s = segs[i];
    const bool last = i + 1 == segs.size();
    const schema::KeyInfo* k = sec ? sec->find(s.key) : nullptr;
    const std::string here = schema::child_path(so_far, s.key);
    if (k == nullptr)
      throw InputError(ctx.file, where, "",
                       "no key '" + here + "' in the config schema" +
                           (sec ? " (allowed here: " + schema::join(sec->key_names(), ", ") + ")" : ""));
    if (s.index >= 0 && !k->is_list) throw InputError(ctx.file, where, "", "'" + here + "' is not a list");
    if (k->child && !last && k->is_list && s.index < 0)
      throw InputError(ctx.file, where, "", "'" + here + "' is a list: give an index, " + here + "[0]");
    if (!k->child && !last) throw InputError(ctx.file, where, "", "'" + here + "' has no keys below it");
    if (!cur.IsMap()) cur = YAML::Node(YAML::NodeType::Map);  // only reached for a null/absent section
    if (last && s.index < 0) {
      cur[s.key] = YAML::Load(value_text);
      ctx.overridden.insert(here);
      return;
    }
    YAML::Node next = cur[s.key];
    so_far = here;
    if (s.index >= 0) {
      if (!next.IsSequence() || static_cast<std::size_t>(s.index) >= next.size())
        throw InputError(ctx.file, where, "",
                         "'" + here + "' has " + std::to_string(next.IsSequence() ? next.size() : 0) +
                             " item(s): no index " + std::to_string(s.index));
      so_far += "[" + std::to_string(s.index) + "]";
      if (last) {
        next[static_cast<std::size_t>(s.index)] = YAML::Load(value_text);
        ctx.overridden.insert(so_far);
        return;
      }
      next.reset(next[static_cast<std::size_t>(s.index)]);
    } else if (!next.IsMap()) {
      cur[s.key] = YAML::Node(YAML::NodeType::Map);
      next.reset(cur[s.key]);
    }
    sec = k->child;
    cur.reset(next);
  }
}

}  // namespace

const char* to_string(WallKind kind) { return name_of(kWallKinds, kind); }
const char* to_string(FillKind kind) { return name_of(kFillKinds, kind); }
const char* to_string(NormalDampingModel model) { return name_of(kDampingModels, model); }
const char* to_string(RollingModel model) { return name_of(kRollingModels, model); }

SceneConfig load_scene_config_text(const std::string& text, const std::filesystem::path& file,
                                   const std::vector<std::string>& set_overrides) {
  schema::Context ctx;
  ctx.file = file.string();
  ctx.base_dir = std::filesystem::absolute(file).parent_path();

  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(ctx.file, "line " + std::to_string(e.mark.line + 1), "", "not valid YAML: " + e.msg);
  }
  for (const auto& o : set_overrides) {
    try {
      apply_override(root, o, ctx);
    } catch (const YAML::ParserException& e) {
      throw InputError(ctx.file, "--set " + o, "", "value is not valid YAML: " + e.msg);
    }
  }

  SceneConfig cfg;
  scene_schema().scene.read(root, cfg, ctx, "");
  cfg.source_file = file.string();
  if (set_overrides.empty()) {
    cfg.source_text = text;
  } else {
    // The effective config first (it loads as is), then the original text as
    // comments, so an output file says both what ran and what was written.
    YAML::Emitter e;
    e << root;
    std::ostringstream out;
    out << "# Effective config: " << file.string() << " with";
    for (const auto& o : set_overrides) out << " --set " << o;
    out << "\n" << e.c_str() << "\n# --- original text of " << file.string() << " ---\n";
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) out << "# " << line << "\n";
    cfg.source_text = out.str();
  }
  return cfg;
}

SceneConfig load_scene_config(const std::filesystem::path& file, const std::vector<std::string>& set_overrides) {
  std::ifstream f(file, std::ios::binary);
  if (!f) throw InputError(file.string(), "", "", "cannot open the config file");
  std::ostringstream text;
  text << f.rdbuf();
  return load_scene_config_text(text.str(), file, set_overrides);
}

std::string config_reference_markdown() {
  return schema::reference_markdown(scene_schema().scene, "Top level");
}

}  // namespace pfw::io
