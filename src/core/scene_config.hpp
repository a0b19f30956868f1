#pragma once
// The simulation's input, as plain structs with documented defaults. The YAML
// loader (src/io/config_load.*) fills and validates them; the core never sees
// YAML. All quantities SI, units in the names.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace pfw {

using Vec3Array = std::array<double, 3>;

// One material. Contact properties of a pair of materials follow the mixing
// rule of src/core/materials.hpp (exact Hertz composition of E and nu,
// geometric mean of restitution and friction coefficients).
struct MaterialConfig {
  std::string name;
  double density_kg_per_m3 = 0.0;
  double youngs_modulus_pa = 0.0;
  double poisson_ratio = 0.0;       // in [0, 0.5)
  double restitution = 0.0;         // normal coefficient of restitution, in (0, 1]
  double sliding_friction = 0.0;    // Coulomb coefficient mu >= 0
  double rolling_friction = 0.0;    // rolling resistance coefficient mu_r >= 0 (dimensionless)
};

// How the normal damping coefficient is derived from the restitution.
enum class NormalDampingModel {
  // Tsuji et al. (1992) coefficient as in LAMMPS `damping tsuji` and LIGGGHTS
  // hertz: beta = ln e / sqrt(ln^2 e + pi^2). For the Hertz contact it gives
  // the head-on restitution e exactly (tests/core, Restitution.*), so no
  // calibrated variant is needed; the key stays for future damping laws.
  tsuji,
};

enum class RollingModel {
  none,
  epsd,  // Ai et al. (2011) type C elastic-plastic spring-dashpot
};

struct ContactConfig {
  NormalDampingModel normal_damping = NormalDampingModel::tsuji;
  RollingModel rolling = RollingModel::none;
  // Tangential damping as a multiple of the normal damping ratio (LAMMPS
  // `tangential mindlin NULL 1.0 mu`: 1.0).
  double tangential_damping_factor = 1.0;
  // Whether the normal force may turn attractive as a contact parts (the
  // dashpot's pull while the overlap shrinks fast): false keeps Tsuji's form
  // whole, as LAMMPS and LIGGGHTS do by default; true floors the normal
  // force at zero (LAMMPS `limit_damping`): dry spheres do not stick. Either
  // way a head-on impact rebounds at the configured restitution: floored,
  // beta is solved for it (k::limited_tsuji_beta), where LAMMPS keeps
  // Tsuji's beta and so rebounds above it (0.397 for 0.3).
  bool limit_damping = false;
};

// Prescribed rigid motion of a wall: rotation at a constant rate about an axis.
struct WallMotionConfig {
  double rpm = 0.0;                       // positive: right-handed about axis
  double start_s = 0.0;                   // at rest before this time, s (then at rpm at once)
  Vec3Array axis_point_m{0.0, 0.0, 0.0};
  Vec3Array axis{0.0, 0.0, 1.0};          // normalised by the loader
};

enum class WallKind { plane, disc, cylinder, mesh };
enum class CylinderFacing { inward, outward };

struct WallConfig {
  std::string name;
  WallKind kind = WallKind::plane;
  std::string material;
  // plane / disc: a point on it and the normal pointing into the particles' side.
  Vec3Array point_m{0.0, 0.0, 0.0};
  Vec3Array normal{0.0, 1.0, 0.0};
  double disc_radius_m = 0.0;             // disc only: the plane limited to this radius
  // cylinder: axis through point_m along axis, length along the axis centred
  // on point_m (length_m = 0: infinite); the particles inside it, or outside
  // it with facing outward.
  Vec3Array axis{0.0, 0.0, 1.0};
  double radius_m = 0.0;
  double length_m = 0.0;
  CylinderFacing facing = CylinderFacing::inward;  // cylinder: particles inside (a drum) or outside (a drum's inner rim)
  // mesh: an ASCII or binary STL file (path relative to the config file),
  // scaled by mesh_scale (e.g. 0.001 for a file in mm).
  std::string mesh_file;
  double mesh_scale = 1.0;
  WallMotionConfig motion;
};

enum class FillKind { lattice, lammps_data };

// How the particles are created.
struct ParticlesConfig {
  std::string material;
  double radius_m = 0.0;
  std::int64_t count = 0;
  FillKind fill = FillKind::lattice;
  // lattice: jittered simple-cubic lattice at spacing lattice_spacing_m inside
  // the first cylinder wall, lowest sites first (the peers' gen_case.py).
  double lattice_spacing_m = 0.0;         // 0: 2.1 radius
  double lattice_jitter_m = 0.0;          // uniform +- jitter in each direction
  // Initial velocity: solid-body rotation with the first cylinder's motion
  // (the peers' prep gives every particle omega x r and spin omega).
  bool initial_solid_body_rotation = false;
  // lammps_data: a LAMMPS data file (atom_style sphere: id type diameter
  // density x y z; optional Velocities: id vx vy vz wx wy wz), path relative
  // to the config file; count, radius_m and the material's density come from it.
  std::string data_file;
};

struct NeighbourConfig {
  double skin_m = 0.0;                    // 0: 0.25 * particle diameter (the decks' 0.25 d)
  int sort_every_builds = 10;             // spatial re-sort of particles, for cache locality
  bool adaptive_skin = true;              // wider skins for the few fast particles (Simulation::choose_half_skins)
};

struct TimeConfig {
  double duration_s = 0.0;
  // 0: rayleigh_fraction * Rayleigh time T_R. A set step above the stable
  // limit (T_R itself, see src/core/time_step.hpp) is refused.
  double step_s = 0.0;
  double rayleigh_fraction = 0.15;        // common safe choice 0.1-0.2 T_R (physics.md)
  std::uint64_t seed = 1;
};

struct OutputConfig {
  std::int64_t series_every_steps = 100;     // energies, contact count, wall loads
  std::int64_t snapshot_every_steps = 2000;  // particle states (0: first and last only)
  // The same cadences in simulated time, s (0: counted in steps, above). A
  // cadence in time keeps a run's files the same when its step changes: the
  // real modulus takes 12 times as many steps, and so 12 times as many
  // snapshots counted in steps. A config gives one of each pair.
  double series_every_s = 0.0;
  double snapshot_every_s = 0.0;
  // A checkpoint (OUT/checkpoint.pfwstate, `pfwheel run --resume OUT`) every
  // this much simulated time, s, and at SIGINT/SIGTERM; 0: at the signals only.
  double checkpoint_every_s = 0.25;
  // Snapshots gzip-compressed (level 4 after the shuffle filter): about half
  // the file for a few per cent more write time (docs/output_format.md).
  bool compress_snapshots = true;
};

// Periodic boundaries along one coordinate axis (as LAMMPS's and LIGGGHTS's
// periodic box): a particle leaving the slab [min_m, max_m) comes back on
// its other side, and particles near the two faces touch across them.
enum class PeriodicAxis { none, x, y, z };
struct PeriodicConfig {
  PeriodicAxis axis = PeriodicAxis::none;
  double min_m = 0.0, max_m = 0.0;
  int index() const { return axis == PeriodicAxis::none ? -1 : static_cast<int>(axis) - 1; }
};

// A scene run's charge measures (core/charge_measures.hpp; issue 14): walls[0]
// is the vessel (its axis, its rate and its radius, the reference R of
// omega R); measured over `revolutions` whole revolutions of it, sampled every
// sample_deg of its turn, starting spin_up_revolutions after its motion starts.
struct ChargeMeasureConfig {
  double revolutions = 0.0;          // 0: no charge measures
  double spin_up_revolutions = 5.0;
  double sample_deg = 5.0;
  bool enabled() const { return revolutions > 0.0; }
};

struct SceneConfig {
  std::string source_file;                 // the config file, for messages
  std::string source_text;                 // the config text, stored in every output
  TimeConfig time;
  Vec3Array gravity_mps2{0.0, -9.81, 0.0};
  ContactConfig contact;
  std::vector<MaterialConfig> materials;
  ParticlesConfig particles;
  std::vector<WallConfig> walls;
  NeighbourConfig neighbour;
  OutputConfig output;
  PeriodicConfig periodic;
  ChargeMeasureConfig charge_measures;
};

}  // namespace pfw
