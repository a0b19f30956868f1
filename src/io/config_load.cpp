#include "io/config_load.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include <fstream>
#include <regex>
#include <sstream>

#include "common/input_error.hpp"
#include "io/config_schema.hpp"
#include "wheel/carcass_sizing.hpp"
#include "wheel/wheel_config.hpp"

namespace pfw::io {

using schema::Need;
using schema::Section;
using schema::VecKind;

namespace {

// Enum spellings: one table each, used by the schema and by to_string.
const std::vector<std::pair<std::string, WallKind>> kWallKinds{
    {"plane", WallKind::plane}, {"disc", WallKind::disc}, {"cylinder", WallKind::cylinder}, {"mesh", WallKind::mesh}};
const std::vector<std::pair<std::string, CylinderFacing>> kFacings{{"inward", CylinderFacing::inward},
                                                                   {"outward", CylinderFacing::outward}};
const std::vector<std::pair<std::string, PeriodicAxis>> kPeriodicAxes{
    {"none", PeriodicAxis::none}, {"x", PeriodicAxis::x}, {"y", PeriodicAxis::y}, {"z", PeriodicAxis::z}};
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

// The material table's names, each checked to be unique; and a check that
// a reference names one of them.
struct MaterialNames {
  std::vector<std::string> names;
  const schema::Context& ctx;
  MaterialNames(const std::vector<MaterialConfig>& materials, const schema::Context& c) : ctx(c) {
    for (std::size_t i = 0; i < materials.size(); ++i) {
      for (const auto& n : names)
        if (n == materials[i].name)
          ctx.fail("materials[" + std::to_string(i) + "].name", n, "material names must be unique");
      names.push_back(materials[i].name);
    }
  }
  void require(const std::string& path, const std::string& name) const {
    for (const auto& n : names)
      if (n == name) return;
    ctx.fail(path, name, "no material of that name (defined: " + schema::join(names, ", ") + ")");
  }
};

std::string vec_text(const Vec3Array& v) {
  return "[" + schema::format_number(v[0]) + ", " + schema::format_number(v[1]) + ", " + schema::format_number(v[2]) + "]";
}
// Whether direction v (any length) lies along coordinate axis a.
bool along_axis(const Vec3Array& v, int a) {
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  return n > 0.0 && std::fabs(v[static_cast<std::size_t>(a)]) / n > 1.0 - 1e-12;
}

// A periodic scene must be the same all along its axis: otherwise a sphere
// wrapped across the period would meet another world (or jump in energy).
void check_periodic(const SceneConfig& s, const schema::Context& ctx) {
  const int a = s.periodic.index();
  if (a < 0) return;
  const std::string axis = std::string(1, "xyz"[a]);
  if (!(s.periodic.max_m > s.periodic.min_m))
    ctx.fail("periodic.max_m", schema::format_number(s.periodic.max_m),
             "must exceed periodic.min_m = " + schema::format_number(s.periodic.min_m));
  if (s.gravity_mps2[static_cast<std::size_t>(a)] != 0.0)
    ctx.fail("gravity_mps2", vec_text(s.gravity_mps2),
             "must have no component along the periodic axis " + axis +
                 " (a sphere wrapped across the period would jump in potential energy)");
  const std::string same = "a periodic scene takes only walls that are the same all along its axis " + axis +
                           " (planes parallel to it, cylinders along it with length_m 0)";
  for (std::size_t i = 0; i < s.walls.size(); ++i) {
    const WallConfig& w = s.walls[i];
    const std::string path = "walls[" + std::to_string(i) + "]";
    switch (w.kind) {
      case WallKind::mesh:
      case WallKind::disc: ctx.fail(path + ".kind", to_string(w.kind), same); break;
      case WallKind::plane:
        if (w.normal[static_cast<std::size_t>(a)] != 0.0) ctx.fail(path + ".normal", vec_text(w.normal), same);
        break;
      case WallKind::cylinder:
        if (!along_axis(w.axis, a)) ctx.fail(path + ".axis", vec_text(w.axis), same);
        if (w.length_m != 0.0) ctx.fail(path + ".length_m", schema::format_number(w.length_m), same);
        break;
    }
    if (w.motion.rpm != 0.0 && !along_axis(w.motion.axis, a))
      ctx.fail(path + ".motion.axis", vec_text(w.motion.axis),
               "a wall of a periodic scene turns about an axis along the periodic axis " + axis);
  }
}

// walls[0] is the vessel whose charge is measured; the run must last the window.
void check_charge_measures(const SceneConfig& s, const schema::Context& ctx) {
  const ChargeMeasureConfig& c = s.charge_measures;
  if (!c.enabled()) return;
  if (s.walls.empty() || s.walls[0].kind != WallKind::cylinder || s.walls[0].facing != CylinderFacing::inward)
    ctx.fail("charge_measures.revolutions", schema::format_number(c.revolutions),
             "needs walls[0] to be the vessel: a cylinder with the charge inside it");
  const WallConfig& v = s.walls[0];
  if (v.motion.rpm == 0.0)
    ctx.fail("walls[0].motion.rpm", "0", "the vessel whose charge is measured (charge_measures) must turn");
  const double end_s = v.motion.start_s + (c.spin_up_revolutions + c.revolutions) * 60.0 / std::fabs(v.motion.rpm);
  if (s.time.duration_s < end_s * (1.0 - 1e-9))
    ctx.fail("time.duration_s", schema::format_number(s.time.duration_s),
             "must cover the charge window: walls[0].motion.start_s + (charge_measures.spin_up_revolutions + "
             "revolutions) revolutions at walls[0].motion.rpm = " + schema::format_number(end_s) + " s");
}

// Rules that span keys or sections, run once the whole scene is read.
void check_scene(SceneConfig& s, const schema::Context& ctx, const std::string&) {
  const MaterialNames materials(s.materials, ctx);
  const auto known_material = [&](const std::string& path, const std::string& name) { materials.require(path, name); };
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
  check_periodic(s, ctx);
  check_charge_measures(s, ctx);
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
  Section<PeriodicConfig> periodic;
  Section<ChargeMeasureConfig> charge;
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
                "tangential damping as a multiple of the normal damping ratio")
        .boolean("limit_damping", &ContactConfig::limit_damping,
                 "floor the normal force at zero, so the dashpot never pulls a parting contact (LAMMPS "
                 "limit_damping; beta solved for the configured restitution); false: Tsuji's form whole");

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
        .vec3("axis", &WallMotionConfig::axis, Need::optional, VecKind::direction, "rotation axis")
        .number("start_s", &WallMotionConfig::start_s, Need::optional, ge(0),
                "at rest before this time, s, then at rpm at once (a bed settled in a drum at rest, then started)");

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
        .number("radius_m", &WallConfig::radius_m, Need::optional, gt(0), "radius, m")
        .when({"cylinder"}, {"cylinder"})
        .choice("facing", &WallConfig::facing, Need::optional, kFacings,
                "inward: the particles inside it (a drum); outward: outside it (a drum's inner rim, a shaft)")
        .when({"cylinder"})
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
                 "spatial re-sort of the particles every this many list builds")
        .boolean("adaptive_skin", &NeighbourConfig::adaptive_skin,
                 "give the few fastest particles wider skins of their own, so they do not force the whole list to be "
                 "rebuilt every few steps (false: one skin for all, as LAMMPS and LIGGGHTS)");

    output.integer("series_every_steps", &OutputConfig::series_every_steps, Need::optional, std::int64_t{1},
                   "energies, contacts and wall loads every this many steps")
        .integer("snapshot_every_steps", &OutputConfig::snapshot_every_steps, Need::optional, std::int64_t{0},
                 "particle states every this many steps; 0: first and last only")
        .number("series_every_s", &OutputConfig::series_every_s, Need::optional, ge(0),
                "energies, contacts and wall loads every this much simulated time, s, whatever the step; 0: every "
                "series_every_steps steps (give one of the two; a --set of either replaces the file's)")
        .number("snapshot_every_s", &OutputConfig::snapshot_every_s, Need::optional, ge(0),
                "particle states every this much simulated time, s, whatever the step (a drop test writes them 8 "
                "times as often in the first 0.25 s after the impact, as it does counted in steps); 0: every "
                "snapshot_every_steps steps (give one of the two; a --set of either replaces the file's)")
        .exclusive("series_every_s", "series_every_steps")
        .exclusive("snapshot_every_s", "snapshot_every_steps")
        .number("checkpoint_every_s", &OutputConfig::checkpoint_every_s, Need::optional, ge(0),
                "a checkpoint (OUT/checkpoint.pfwstate, for `pfwheel run --resume OUT`) every this much simulated "
                "time, s, and at SIGINT/SIGTERM; 0: at the signals only")
        .boolean("compress_snapshots", &OutputConfig::compress_snapshots,
                 "gzip the snapshot datasets (level 4 after the shuffle filter; every HDF5 reader undoes it); false: "
                 "raw, a larger file written a little faster");

    periodic.choice("axis", &PeriodicConfig::axis, Need::optional, kPeriodicAxes,
                    "the coordinate axis along which the scene repeats (none: no periodic boundaries)")
        .number("min_m", &PeriodicConfig::min_m, Need::optional, schema::any(), "the slab's low face, m")
        .number("max_m", &PeriodicConfig::max_m, Need::optional, schema::any(),
                "the slab's high face, m (period max_m - min_m: at least 3 (2 radius + skin))");
    charge.number("revolutions", &ChargeMeasureConfig::revolutions, Need::optional, ge(0),
                  "measure the charge over this many revolutions of walls[0] (0: not measured)")
        .number("spin_up_revolutions", &ChargeMeasureConfig::spin_up_revolutions, Need::optional, ge(0),
                "revolutions of walls[0] after its motion.start_s before the window opens")
        .number("sample_deg", &ChargeMeasureConfig::sample_deg, Need::optional, schema::open_closed(0, 90),
                "one sample every this many degrees of walls[0]'s turn");

    scene.section("time", &SceneConfig::time, Need::required, time, "time span and step")
        .vec3("gravity_mps2", &SceneConfig::gravity_mps2, Need::optional, VecKind::any, "gravity, m/s^2")
        .section("contact", &SceneConfig::contact, Need::optional, contact, "contact model choices")
        .list("materials", &SceneConfig::materials, 1, material, "material table")
        .section("particles", &SceneConfig::particles, Need::required, particles, "the particles and their fill")
        .list("walls", &SceneConfig::walls, 0, wall, "walls, in order (wall loads are reported in this order)")
        .section("neighbour", &SceneConfig::neighbour, Need::optional, neighbour, "neighbour search")
        .section("output", &SceneConfig::output, Need::optional, output, "what the run writes and how often")
        .section("periodic", &SceneConfig::periodic, Need::optional, periodic,
                 "periodic boundaries along one coordinate axis (default: none)")
        .section("charge_measures", &SceneConfig::charge_measures, Need::optional, charge,
                 "the charge's state over whole revolutions of walls[0] (summary.json charge)")
        .check(check_scene);
  }
};

const SceneSchema& scene_schema() {
  static const SceneSchema s;
  return s;
}

const std::vector<std::pair<std::string, wheel::TestMode>> kTestModes{
    {"drop", wheel::TestMode::drop}, {"spin", wheel::TestMode::spin}};
const std::vector<std::pair<std::string, wheel::LinkLaw>> kLinkLaws{
    {"step_limited", wheel::LinkLaw::step_limited}, {"ring_geometry", wheel::LinkLaw::ring_geometry}};
const std::vector<std::pair<std::string, wheel::CarcassModel>> kCarcassModels{
    {"rigid", wheel::CarcassModel::rigid}, {"chainmail", wheel::CarcassModel::chainmail}};
const std::vector<std::pair<std::string, wheel::CarcassSizing>> kCarcassSizings{
    {"as_given", wheel::CarcassSizing::as_given}, {"from_fill", wheel::CarcassSizing::from_fill}};
const std::vector<std::pair<std::string, wheel::FillPlacement>> kFillPlacements{
    {"lattice", wheel::FillPlacement::lattice}, {"random", wheel::FillPlacement::random}};
const std::vector<std::pair<std::string, rig::MotorReaction>> kMotorReactions{
    {"arm", rig::MotorReaction::arm}, {"ground", rig::MotorReaction::ground}};

// Rules across the drop test's sections.
void check_wheel(wheel::WheelRunConfig& w, const schema::Context& ctx, const std::string&) {
  const MaterialNames materials(w.materials, ctx);
  const auto known = [&](const std::string& path, const std::string& name) { materials.require(path, name); };
  known("fill.material", w.fill.material);
  known("carcass.material", w.carcass.material);
  known("rim.material", w.rim.material);
  known("pad.material", w.pad.material);
  if (w.carcass.sizing == wheel::CarcassSizing::from_fill) {
    // The tread radius and the beads follow from the width and the full
    // fill's volume (carcass_sizing.hpp): written into the config, so that
    // every user of the geometry sees the derived carcass.
    try {
      const wheel::MeridianArc arc = wheel::size_arc_to_hold(
          w.rim.radius_m, w.carcass.ground_width_m, w.fill.full_charge_volume_m3() / w.carcass.full_solid_fraction);
      w.carcass.outer_radius_m = arc.tread_radius_m;
      w.carcass.bead_half_width_m = arc.bead_half_width_m;
    } catch (const std::invalid_argument& e) {
      ctx.fail("carcass.ground_width_m", schema::format_number(w.carcass.ground_width_m),
               std::string("cannot hold the 100 % fill at carcass.full_solid_fraction ") +
                   schema::format_number(w.carcass.full_solid_fraction) + ": " + e.what());
    }
  }
  if (!(w.carcass.outer_radius_m > w.rim.radius_m))
    ctx.fail("carcass.outer_radius_m", schema::format_number(w.carcass.outer_radius_m),
             "must exceed rim.radius_m = " + schema::format_number(w.rim.radius_m));
  if (!(w.drop.anti_alias_cutoff_hz < 0.5 * w.drop.sample_rate_hz))
    ctx.fail("wheel_test.anti_alias_cutoff_hz", schema::format_number(w.drop.anti_alias_cutoff_hz),
             "must be below the Nyquist frequency, wheel_test.sample_rate_hz / 2 = " +
                 schema::format_number(0.5 * w.drop.sample_rate_hz) + " Hz");
  if (!(w.gravity_mps2[1] < 0.0) || w.gravity_mps2[0] != 0.0 || w.gravity_mps2[2] != 0.0)
    ctx.fail("gravity_mps2",
             "[" + schema::format_number(w.gravity_mps2[0]) + ", " + schema::format_number(w.gravity_mps2[1]) + ", " +
                 schema::format_number(w.gravity_mps2[2]) + "]",
             "a drop test needs gravity along -y, [0, -g, 0] with g > 0 (the wheel falls onto the pad below it)");
  if (w.carcass.link_law == wheel::LinkLaw::ring_geometry && w.carcass.link_stiffness_n_per_m != 0.0)
    ctx.fail("carcass.link_stiffness_n_per_m", schema::format_number(w.carcass.link_stiffness_n_per_m),
             "applies to carcass.link_law step_limited only (ring_geometry takes the rings' own stiffness)");
  if (w.carcass.ring_wire_diameter_m >= w.carcass.ring_inner_diameter_m)
    ctx.fail("carcass.ring_wire_diameter_m", schema::format_number(w.carcass.ring_wire_diameter_m),
             "must be below carcass.ring_inner_diameter_m = " + schema::format_number(w.carcass.ring_inner_diameter_m));
  if (!(w.drop.spin_max_s >= w.drop.spin_min_s))
    ctx.fail("wheel_test.spin_max_s", schema::format_number(w.drop.spin_max_s),
             "must be at least wheel_test.spin_min_s = " + schema::format_number(w.drop.spin_min_s));
  if (w.drop.radius_probe_angles_deg.empty())
    ctx.fail("wheel_test.radius_probe_angles_deg", "[]", "must list at least one angle");
  if (!(std::fabs(w.carcass.out_of_round_amplitude_m) < w.carcass.outer_radius_m - w.rim.radius_m))
    ctx.fail("carcass.out_of_round_amplitude_m", schema::format_number(w.carcass.out_of_round_amplitude_m),
             "must be below carcass.outer_radius_m - rim.radius_m (= " +
                 schema::format_number(w.carcass.outer_radius_m - w.rim.radius_m) +
                 " m) in size: the tread would reach the rim");
  if (w.rig.chassis_stiffness_n_per_m > 0.0 && !(w.rig.chassis_mass_kg > 0.0))
    ctx.fail("rig.chassis_mass_kg", schema::format_number(w.rig.chassis_mass_kg),
             "must be > 0 when rig.chassis_stiffness_n_per_m > 0 (= " +
                 schema::format_number(w.rig.chassis_stiffness_n_per_m) + " N/m): the chassis on the spring needs a mass");
  if (w.drop.mode == wheel::TestMode::spin && w.drop.ensemble_drops > 1)
    ctx.fail("wheel_test.ensemble_drops", std::to_string(w.drop.ensemble_drops),
             "must be 1 in a spin run (wheel_test.mode spin drops nothing; sweep seeds with repeats instead)");
}

// The rolling drop test's config: a document of its own (top-level key
// `wheel_test`), sharing the scene's material, contact, neighbour and output
// sections.
struct WheelSchema {
  Section<TimeConfig> time;
  Section<wheel::CarcassConfig> carcass;
  Section<wheel::RimConfig> rim;
  Section<wheel::FillConfig> fill;
  Section<wheel::PadConfig> pad;
  Section<wheel::DropConfig> drop;
  Section<rig::RigConfig> rig;
  Section<wheel::WheelRunConfig> root;

  WheelSchema() {
    using schema::closed_open;
    using schema::ge;
    using schema::gt;
    using schema::open_closed;
    const SceneSchema& sc = scene_schema();
    time.number("step_s", &TimeConfig::step_s, Need::optional, ge(0),
                "time step, s; 0: rayleigh_fraction * Rayleigh time, or less where the carcass's contacts need it "
                "(then rounded down to whole steps per sensor sample)")
        .number("rayleigh_fraction", &TimeConfig::rayleigh_fraction, Need::optional, open_closed(0, 1),
                "automatic step as a fraction of the spheres' Rayleigh time")
        .integer("seed", &TimeConfig::seed, Need::optional, std::uint64_t{0}, "random seed (fill jitter)");
    carcass.choice("sizing", &wheel::CarcassConfig::sizing, Need::optional, kCarcassSizings,
                   "as_given: outer_radius_m and bead_half_width_m as written; from_fill: the section "
                   "ground_width_m wide that holds the 100 % fill at full_solid_fraction (thesis facts; "
                   "docs/wheel.md); a --set of it drops the keys the other sizing takes")
        .discriminates()
        .choice("model", &wheel::CarcassConfig::model, Need::optional, kCarcassModels,
                   "rigid: the mesh turns with the rim; chainmail: tension-only net, beads on the rim")
        .text("material", &wheel::CarcassConfig::material, Need::optional, "material of the carcass (spheres, pad and rim contacts)")
        .number("outer_radius_m", &wheel::CarcassConfig::outer_radius_m, Need::optional, gt(0),
                "tread radius of the carcass as built, m (24 in wheel)")
        .when({"as_given"})
        .number("bead_half_width_m", &wheel::CarcassConfig::bead_half_width_m, Need::optional, gt(0),
                "half the bead-to-bead distance, m (ASSUMED 4 in)")
        .when({"as_given"})
        .number("ground_width_m", &wheel::CarcassConfig::ground_width_m, Need::optional, gt(0),
                "the section's width along the axle, m (thesis: 10-11 in ground width)")
        .when({"from_fill"})
        .number("full_solid_fraction", &wheel::CarcassConfig::full_solid_fraction, Need::optional,
                open_closed(0, 0.74),
                "solid fraction of the 100 % fill in the carcass (ASSUMED 0.60: a poured "
                "random pack, between loose 0.555 and close 0.64)")
        .when({"from_fill"})
        .integer("segments_around", &wheel::CarcassConfig::segments_around, Need::optional, 8,
                 "mesh divisions around the wheel")
        .integer("segments_meridian", &wheel::CarcassConfig::segments_meridian, Need::optional, 2,
                 "mesh divisions from bead to bead")
        .number("shear_lock_angle_deg", &wheel::CarcassConfig::shear_lock_angle_deg, Need::optional,
                closed_open(0, 90),
                "in-plane shear of the mail: each quad's two diagonals are tension-only links that lock once it has "
                "sheared this many degrees from its as-built right angle (the rings jam); 0: none, the quad net a "
                "mechanism in shear (ASSUMED where set: no figure in the thesis)")
        .integer("out_of_round_order", &wheel::CarcassConfig::out_of_round_order, Need::optional, 0,
                 "an out-of-round carcass as built: bulges around the wheel (the thesis's video shows 2); 0: round")
        .number("out_of_round_amplitude_m", &wheel::CarcassConfig::out_of_round_amplitude_m, Need::optional,
                schema::any(), "tread radius as built = outer_radius_m + this x cos(out_of_round_order theta), m; below the outer "
                "radius minus the rim's (ASSUMED where set: the thesis gives no amplitude)")
        .number("areal_density_kg_per_m2", &wheel::CarcassConfig::areal_density_kg_per_m2, Need::optional, gt(0),
                "chainmail mass per area, kg/m^2 (ASSUMED 5)")
        .number("link_stiffness_n_per_m", &wheel::CarcassConfig::link_stiffness_n_per_m, Need::optional, ge(0),
                "axial stiffness of a taut link, N/m; 0: the net alone stable at 4 steps")
        .number("link_relaxation_time_s", &wheel::CarcassConfig::link_relaxation_time_s, Need::optional, ge(0),
                "Kelvin-Voigt relaxation time of a taut link, s: its dashpot is stiffness x this (mesh-independent; "
                "replaces link_damping_ratio)")
        .choice("link_law", &wheel::CarcassConfig::link_law, Need::optional, kLinkLaws,
                "step_limited: the stiffest link an explicit step resolves (numerical); ring_geometry: the rings' "
                "own stiffness (Roark ring, k = k_ring w / L), solved implicitly")
        .number("ring_inner_diameter_m", &wheel::CarcassConfig::ring_inner_diameter_m, Need::optional, gt(0),
                "chainmail ring inner diameter, m (4 mm rings); link_law ring_geometry")
        .number("ring_wire_diameter_m", &wheel::CarcassConfig::ring_wire_diameter_m, Need::optional, gt(0),
                "chainmail ring wire diameter, m (ASSUMED 0.8 mm); link_law ring_geometry")
        .number("link_solve_tolerance", &wheel::CarcassConfig::link_solve_tolerance, Need::optional, open_closed(0, 1),
                "compliant links: sweeps stop when no multiplier changes by more than this fraction of the largest")
        .integer("link_solve_max_sweeps", &wheel::CarcassConfig::link_solve_max_sweeps, Need::optional, 1,
                 "compliant links: at most this many Gauss-Seidel sweeps per step")
        .number("node_contact_radius_m", &wheel::CarcassConfig::node_contact_radius_m, Need::optional, gt(0),
                "contact radius of a carcass node on the pad and the rim, m")
        .retired("link_damping_ratio",
                 "a ratio of each link's two-node mode made the dashpot follow the mesh size; give "
                 "link_relaxation_time_s instead (0.2 at the 64 x 24 mesh is 1.0e-5 s; docs/wheel.md)");
    rim.number("radius_m", &wheel::RimConfig::radius_m, Need::optional, gt(0), "rim radius, m (10 in rim)")
        .text("material", &wheel::RimConfig::material, Need::optional, "rim material");
    fill.text("material", &wheel::FillConfig::material, Need::optional, "sphere material")
        .number("fill_pct", &wheel::FillConfig::fill_pct, Need::optional, open_closed(0, 100),
                "fill, % of max_count (thesis: 80, 90)")
        .integer("max_count", &wheel::FillConfig::max_count, Need::optional, std::int64_t{1},
                 "spheres at 100 % fill (21053: the thesis; fewer: a reduced wheel of larger spheres)")
        .number("sphere_radius_m", &wheel::FillConfig::sphere_radius_m, Need::optional, gt(0),
                "sphere radius at max_count = 21053, m; scaled by (21053 / max_count)^(1/3)")
        .number("lattice_jitter_fraction", &wheel::FillConfig::lattice_jitter_fraction, Need::optional,
                closed_open(0, 0.02), "fill lattice jitter, fraction of the radius (seeded)")
        .choice("placement", &wheel::FillConfig::placement, Need::optional, kFillPlacements,
                "lattice: the lowest sites of an FCC lattice; random: a relaxed random packing of the whole "
                "section (seeded; for fills the lattice cannot place)");
    pad.text("material", &wheel::PadConfig::material, Need::optional, "landing pad material (HDPE)");
    drop.number("rpm", &wheel::DropConfig::rpm, Need::optional, schema::any(), "engine set speed, rev/min")
        .number("drop_height_m", &wheel::DropConfig::drop_height_m, Need::optional, gt(0),
                "carcass's lowest point to the pad at release, m (6 in)")
        .number("spin_min_s", &wheel::DropConfig::spin_min_s, Need::optional, ge(0), "shortest hold, s")
        .number("spin_max_s", &wheel::DropConfig::spin_max_s, Need::optional, gt(0),
                "longest hold, s (released then even if not steady; summary says so)")
        .number("steady_tolerance", &wheel::DropConfig::steady_tolerance, Need::optional, gt(0),
                "steady when the charge's rim-frame kinetic energy changes by less than this between revolutions")
        .number("after_impact_s", &wheel::DropConfig::after_impact_s, Need::optional, gt(0),
                "simulated time after the first pad contact, s")
        .number("max_fall_s", &wheel::DropConfig::max_fall_s, Need::optional, gt(0),
                "a fall longer than this is an error, s")
        .number("sample_rate_hz", &wheel::DropConfig::sample_rate_hz, Need::optional, gt(0), "sensor rate, Hz (500)")
        .integer("anti_alias_order", &wheel::DropConfig::anti_alias_order, Need::optional, 1,
                 "anti-alias Butterworth order (causal, at the DEM rate)")
        .number("anti_alias_cutoff_hz", &wheel::DropConfig::anti_alias_cutoff_hz, Need::optional, gt(0),
                "anti-alias cutoff, Hz (below sample_rate_hz / 2)")
        .numbers("radius_probe_angles_deg", &wheel::DropConfig::radius_probe_angles_deg, Need::optional, schema::any(),
                 "lab-frame angles of the carcass radius sensors, degrees (0: +x, -90: down)")
        .integer("ensemble_drops", &wheel::DropConfig::ensemble_drops, Need::optional, 1,
                 "drops of this condition, each from the one saved spun-up state (OUT/spun_up.pfwstate), released "
                 "k / ensemble_drops of a revolution later (of 0.5 s at 0 rpm); OUT/drop_NN/ each, OUT/ensemble.json")
        .choice("mode", &wheel::DropConfig::mode, Need::optional, kTestModes,
                "drop: the rolling drop test; spin: the hold only, then the charge measured over "
                "charge_revolutions (summary.json charge; docs/critical_speed.md)")
        .integer("charge_revolutions", &wheel::DropConfig::charge_revolutions, Need::optional, 1,
                 "spin runs: whole revolutions measured after the hold (of 0.5 s at 0 rpm)")
        .number("charge_sample_deg", &wheel::DropConfig::charge_sample_deg, Need::optional, open_closed(0, 30),
                "spin runs: wheel turn between charge samples, degrees (time: of 0.5 s / 72 at 0 rpm)");
    rig.vec3("pivot_m", &rig::RigConfig::pivot_m, Need::optional, VecKind::any,
             "arm hinge relative to the hub centre at the hold, m; its distance is the arm length (ASSUMED)")
        .number("accelerometer_fraction", &rig::RigConfig::accelerometer_fraction, Need::optional, open_closed(0, 1),
                "accelerometer distance from the pivot / arm length (thesis: 1 / 1.2626)")
        .number("arm_mass_kg", &rig::RigConfig::arm_mass_kg, Need::optional, gt(0), "kg (ASSUMED)")
        .number("arm_inertia_kgm2", &rig::RigConfig::arm_inertia_kgm2, Need::optional, ge(0),
                "about the arm's centre of mass, kg m^2 (ASSUMED)")
        .number("arm_com_fraction", &rig::RigConfig::arm_com_fraction, Need::optional, closed_open(0, 1),
                "arm centre of mass distance from the pivot / arm length")
        .number("hub_mass_kg", &rig::RigConfig::hub_mass_kg, Need::optional, gt(0), "rim and hub, kg (ASSUMED)")
        .number("hub_inertia_kgm2", &rig::RigConfig::hub_inertia_kgm2, Need::optional, gt(0),
                "rim and hub about the axle, kg m^2 (ASSUMED)")
        .number("motor_max_torque_nm", &rig::RigConfig::motor_max_torque_nm, Need::optional, gt(0),
                "engine torque limit at the wheel, N m (ASSUMED)")
        .choice("motor_reaction", &rig::RigConfig::motor_reaction, Need::optional, kMotorReactions,
                "where the motor's reaction torque goes: arm (a hub motor on the arm, the default) or ground (the "
                "engine on the chassis driving the wheel through a chain or CVT, as on the thesis's Baja; ASSUMED "
                "which)")
        .number("chassis_stiffness_n_per_m", &rig::RigConfig::chassis_stiffness_n_per_m, Need::optional, ge(0),
                "spring from the ground to a chassis mass that carries the pivot and moves along y, N/m; 0: rigid "
                "ground (a rig mode for the thesis's 3-4 Hz peak at every speed; ASSUMED; docs/rig.md)")
        .number("chassis_mass_kg", &rig::RigConfig::chassis_mass_kg, Need::optional, ge(0),
                "mass of the chassis that carries the pivot, kg; > 0 when chassis_stiffness_n_per_m > 0 (ASSUMED: a "
                "Baja corner, 40-80 kg)")
        .number("chassis_damping_ns_per_m", &rig::RigConfig::chassis_damping_ns_per_m, Need::optional, ge(0),
                "dashpot beside the chassis spring, N s/m; 0: none (ASSUMED)");
    root.section("wheel_test", &wheel::WheelRunConfig::drop, Need::required, drop,
                 "the test: speed, drop height, hold, sensors")
        .section("time", &wheel::WheelRunConfig::time, Need::optional, time, "time step and seed")
        .vec3("gravity_mps2", &wheel::WheelRunConfig::gravity_mps2, Need::optional, VecKind::any, "gravity, m/s^2 (y up)")
        .section("contact", &wheel::WheelRunConfig::contact, Need::optional, sc.contact, "contact model choices")
        .list("materials", &wheel::WheelRunConfig::materials, 1, sc.material, "material table")
        .section("carcass", &wheel::WheelRunConfig::carcass, Need::optional, carcass, "the carcass")
        .section("rim", &wheel::WheelRunConfig::rim, Need::optional, rim, "the rim")
        .section("fill", &wheel::WheelRunConfig::fill, Need::optional, fill, "the spheres")
        .section("pad", &wheel::WheelRunConfig::pad, Need::optional, pad, "the landing pad")
        .section("rig", &wheel::WheelRunConfig::rig, Need::optional, rig, "the suspension arm and hub")
        .section("neighbour", &wheel::WheelRunConfig::neighbour, Need::optional, sc.neighbour, "neighbour search")
        .section("output", &wheel::WheelRunConfig::output, Need::optional, sc.output, "series and snapshot rates")
        .check(check_wheel);
  }
};

const WheelSchema& wheel_schema() {
  static const WheelSchema s;
  return s;
}

// One parsed `--set key.path=value`: the path's segments, each a key and an
// optional list index.
struct PathSegment {
  std::string key;
  long index = -1;
};

// Applies one override to the tree, after checking its path against the schema.
void apply_override(YAML::Node& root, const std::string& text, schema::Context& ctx,
                    const schema::SectionInfo& root_section) {
  const std::string where = "--set " + text;
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(ctx.file, where, "", "must be key.path=value");
  const std::string path = text.substr(0, eq);
  const std::string value_text = text.substr(eq + 1);
  // Bounded before the regex: std::regex recurses once per character and a
  // long enough key overflows the stack (found by fuzzing).
  constexpr std::size_t kMaxKeyPath = 256;
  if (path.size() > kMaxKeyPath)
    throw InputError(ctx.file, "--set " + path.substr(0, 40) + "...", "",
                     "key path longer than " + std::to_string(kMaxKeyPath) + " characters");

  static const std::regex seg_re(R"(([A-Za-z_][A-Za-z0-9_]*)(\[([0-9]+)\])?)");
  std::vector<PathSegment> segs;
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) {
    std::smatch m;
    if (!std::regex_match(part, m, seg_re))
      throw InputError(ctx.file, where, part, "not a key path segment (key or key[index])");
    long index = -1;
    if (m[3].matched) {
      const std::string digits = m[3].str();
      const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), index);
      if (ec != std::errc() || end != digits.data() + digits.size() || index > 1'000'000)
        throw InputError(ctx.file, where, part, "list index too large (at most 1000000)");
    }
    segs.push_back({m[1].str(), index});
  }
  if (path.back() == '.' || segs.empty()) throw InputError(ctx.file, where, path, "not a key path");

  // Check against the schema and walk the tree, creating maps as needed.
  const schema::SectionInfo* sec = &root_section;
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
      if (!k->same_setting_as.empty()) cur.remove(k->same_setting_as);  // the override replaces the file's setting
      // A discriminator's override drops the file's keys that its new value
      // does not take (carcass.sizing from_fill: the file's outer radius);
      // a key that an override gave stays, and is refused if it does not apply.
      if (sec->discriminator() == s.key) {
        const YAML::Node v = YAML::Load(value_text);
        const std::string value = v.IsScalar() ? v.Scalar() : std::string();
        for (const schema::KeyInfo& other : sec->keys()) {
          if (other.only_when.empty() ||
              std::find(other.only_when.begin(), other.only_when.end(), value) != other.only_when.end())
            continue;
          if (ctx.overridden.count(schema::child_path(so_far, other.key)) == 0) cur.remove(other.key);
        }
      }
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
const char* to_string(wheel::CarcassSizing sizing) { return name_of(kCarcassSizings, sizing); }
const char* to_string(wheel::FillPlacement placement) { return name_of(kFillPlacements, placement); }
const char* to_string(RollingModel model) { return name_of(kRollingModels, model); }

namespace {

// Parses the text, applies the overrides, and gives the stored config text
// (the original, or the effective YAML followed by the original as comments).
struct Parsed {
  YAML::Node root;
  schema::Context ctx;
  std::string source_text;
};

Parsed parse(const std::string& text, const std::filesystem::path& file, const std::vector<std::string>& set_overrides,
             const schema::SectionInfo& root_section) {
  Parsed p;
  p.ctx.file = file.string();
  p.ctx.base_dir = std::filesystem::absolute(file).parent_path();
  try {
    p.root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(p.ctx.file, "line " + std::to_string(e.mark.line + 1), "", "not valid YAML: " + e.msg);
  }
  for (const auto& o : set_overrides) {
    try {
      apply_override(p.root, o, p.ctx, root_section);
    } catch (const YAML::ParserException& e) {
      throw InputError(p.ctx.file, "--set " + o, "", "value is not valid YAML: " + e.msg);
    }
  }
  if (set_overrides.empty()) {
    p.source_text = text;
  } else {
    YAML::Emitter e;
    e << p.root;
    std::ostringstream out;
    out << "# Effective config: " << file.string() << " with";
    for (const auto& o : set_overrides) out << " --set " << o;
    out << "\n" << e.c_str() << "\n# --- original text of " << file.string() << " ---\n";
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) out << "# " << line << "\n";
    p.source_text = out.str();
  }
  return p;
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream f(file, std::ios::binary);
  if (!f) throw InputError(file.string(), "", "", "cannot open the config file");
  std::ostringstream text;
  text << f.rdbuf();
  return text.str();
}

}  // namespace

SceneConfig load_scene_config_text(const std::string& text, const std::filesystem::path& file,
                                   const std::vector<std::string>& set_overrides) {
  Parsed p = parse(text, file, set_overrides, scene_schema().scene);
  SceneConfig cfg;
  scene_schema().scene.read(p.root, cfg, p.ctx, "");
  cfg.source_file = file.string();
  cfg.source_text = std::move(p.source_text);
  return cfg;
}

SceneConfig load_scene_config(const std::filesystem::path& file, const std::vector<std::string>& set_overrides) {
  return load_scene_config_text(read_text(file), file, set_overrides);
}

bool is_wheel_test_config(const std::filesystem::path& file) {
  try {
    const YAML::Node root = YAML::Load(read_text(file));
    return root.IsMap() && root["wheel_test"];
  } catch (const YAML::Exception&) {
    return false;  // the scene loader reports the syntax error
  }
}

wheel::WheelRunConfig load_wheel_config_text(const std::string& text, const std::filesystem::path& file,
                                             const std::vector<std::string>& set_overrides) {
  Parsed p = parse(text, file, set_overrides, wheel_schema().root);
  wheel::WheelRunConfig cfg;
  wheel_schema().root.read(p.root, cfg, p.ctx, "");
  cfg.source_file = file.string();
  cfg.source_text = std::move(p.source_text);
  return cfg;
}

wheel::WheelRunConfig load_wheel_config(const std::filesystem::path& file,
                                        const std::vector<std::string>& set_overrides) {
  return load_wheel_config_text(read_text(file), file, set_overrides);
}

std::string config_reference_markdown() {
  return schema::reference_markdown(scene_schema().scene, "Top level");
}

std::string wheel_config_reference_markdown() {
  return schema::reference_markdown(wheel_schema().root, "Top level (drop test)");
}

const char* to_string(wheel::CarcassModel model) { return name_of(kCarcassModels, model); }
const char* to_string(wheel::LinkLaw law) { return name_of(kLinkLaws, law); }
const char* to_string(wheel::TestMode mode) { return name_of(kTestModes, mode); }

}  // namespace pfw::io
