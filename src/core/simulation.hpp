#pragma once
// The DEM step pipeline. One step of velocity Verlet:
//   1. half kick + drift of every particle        (parallel over particles)
//   2. walls placed at the new time
//   3. neighbour rebuild if any particle moved its half skin (or a mesh wall
//      and a particle together moved its full skin) since the last build
//   4. particle-particle contact forces (parallel over blocks of particles,
//      each taking its pairs as i): a particle's side of each contact is
//      summed at once, j's side goes to the pair's own slot; no races
//   5. per particle: wall contacts, gather of its pairs' forces in a fixed
//      order, gravity, second half kick      (parallel over particles)
//   6. energy and wall-load sums reduced in fixed blocks, in block order
// Every reduction and every list has an order fixed by the data, never by
// the threads, so a run is bitwise identical at any thread count.
// Every loop of the step (all but the neighbour rebuild) gives each thread
// one contiguous stretch of particles that changes little from step to step,
// so their data stays in its core's cache: with dynamic scheduling the data
// moved between the cores each step, and 2 threads at times ran little
// faster than one (docs/benchmarks.md has the figures). In the two
// force passes the stretches are sized by the threads' measured times
// (block_balancer.hpp), as the work per particle varies across the bed.
#include <array>
#include <cstdint>
#include <vector>

#include "common/state_archive.hpp"
#include "core/block_balancer.hpp"
#include "core/diagnostics.hpp"
#include "core/materials.hpp"
#include "core/neighbour_grid.hpp"
#include "core/periodic.hpp"
#include "core/particles.hpp"
#include "core/walls.hpp"
#include "pfw/kernels/contact_law.hpp"

namespace pfw {

// Wall time spent in each stage of the pipeline since the start, s (the
// split LAMMPS prints as Pair/Neigh/Modify): for `pfwheel bench` and profiling.
struct StageTiming {
  double integrate_s = 0;      // first half kick and drift, wall placement
  double rebuild_check_s = 0;  // the displacement test
  double rebuild_s = 0;        // binning, re-sorting, pair search, history carry-over
  double pair_forces_s = 0;    // particle-particle contacts
  double particle_pass_s = 0;  // wall contacts, force gather, second half kick, sums
  StageTiming& operator+=(const StageTiming& o) {
    integrate_s += o.integrate_s;
    rebuild_check_s += o.rebuild_check_s;
    rebuild_s += o.rebuild_s;
    pair_forces_s += o.pair_forces_s;
    particle_pass_s += o.particle_pass_s;
    return *this;
  }
  StageTiming operator-(const StageTiming& o) const {
    return {integrate_s - o.integrate_s, rebuild_check_s - o.rebuild_check_s, rebuild_s - o.rebuild_s,
            pair_forces_s - o.pair_forces_s, particle_pass_s - o.particle_pass_s};
  }
};

// How the pair pass runs its contact-law loop (pair_forces.cpp): with the
// widest vectors the CPU has (AVX2 on x86 CPUs with it, else the build's
// baseline, SSE2 on x86-64), the baseline, or one contact at a time. All
// give the same bits (PairPass.* tests); the choice is for those tests and
// for timing.
enum class ContactLawVectors { widest, baseline, scalar };

// A batch of wall contacts on their way through the contact law
// (particle_pass.cpp), and the copy of the law's loop that takes it.
struct WallContactBatch;
using WallLawFn = void (*)(const MaterialTable&, double, WallContactBatch& __restrict);

struct SimulationParams {
  double step_s = 0;
  double skin_m = 0;
  int sort_every_builds = 10;  // 0: never re-sort
  // Fast particles get a wider skin of their own (choose_half_skins), so a
  // few of them do not force the whole list to be rebuilt every few steps.
  // Off: every particle has half of skin_m, the classic Verlet list.
  bool adaptive_skin = true;
  ContactLawVectors contact_law_vectors = ContactLawVectors::widest;
  k::Vec3 gravity_mps2;
  Periodic periodic;  // none by default
};

class Simulation {
public:
  // Below this many particles the loops run on one thread: waking a team
  // costs more than the work (and much more on a loaded machine). Results
  // are unchanged, since the blocks, not the threads, fix every sum's order.
  static constexpr std::size_t kParallelMinParticles = 2048;

  Simulation(Particles particles, std::vector<Wall> walls, MaterialTable materials,
             SimulationParams params);

  void step();
  void advance(std::int64_t steps) { for (std::int64_t s = 0; s < steps; ++s) step(); }

  double time_s() const { return time_s_; }
  std::int64_t steps_done() const { return step_; }
  double step_s() const { return p_.step_s; }
  const Particles& particles() const { return parts_; }
  Particles& mutable_particles() { return parts_; }  // for tests that set states
  const std::vector<Wall>& walls() const { return walls_; }
  std::int64_t neighbour_builds() const { return builds_; }
  // The deepest contact overlap of the run so far, over the smaller radius,
  // between spheres and of a sphere on a wall (the instability guard stops a
  // run whose step passes 1 between spheres).
  double peak_overlap_fraction() const { return peak_overlap_frac_; }
  double peak_wall_overlap_fraction() const { return peak_wall_overlap_frac_; }
  // Of those, the builds that the particles alone did not need (each was
  // within its skin in some frame): a mesh wall moved too far.
  std::int64_t neighbour_builds_for_meshes() const { return builds_for_meshes_; }
  // The contact-law loop this run uses: "avx2", "baseline" or "scalar".
  const char* contact_law_isa() const;
  void set_contact_law_vectors(ContactLawVectors v) { p_.contact_law_vectors = v; }
  std::size_t pair_list_size() const { return pairs_.size(); }
  // Particles given a half skin above the base at the last build.
  std::size_t wide_particles() const { return wide_count_; }
  const StageTiming& timing() const { return timing_; }

  // Energies (states at the end of the last step, running integrals since
  // the start), contact counts and wall loads of the last step.
  SeriesSample sample() const;
  EnergyLedger energy() const;

  // Recomputes forces at the current state (after tests edit particles).
  void refresh();

  // The state the next step continues from (common/state_archive.hpp):
  // everything a step reads that an earlier step wrote (particles, walls'
  // poses, the pair list in its order, contact histories, the rebuild test's
  // references, the sums of the last step). A Simulation built from the
  // same config and given it steps on bit for bit as the saved one would
  // have. Wall-clock timings and the thread balance are not state (they
  // change no result). load_state throws state::MismatchError when the saved
  // run has other particles or walls.
  void save_state(state::Writer& w) const;
  void load_state(state::Reader& r);

  // The instability guard (docs/reliability.md): an empty string while every
  // particle's position, velocity and angular velocity are finite and every
  // speed is below the bound; else what broke, naming the particle (its id)
  // and the likely cause. The bound: half the slowest elastic wave speed
  // sqrt(E / rho) of the particle materials: Hertz's quasi-static contact
  // holds for impacts far slower than that (Johnson, Contact Mechanics,
  // ch. 11), so a sphere beyond it is outside every contact law here.
  std::string instability() const;
  double speed_bound_mps() const { return speed_bound_mps_; }

  // Coupling to bodies outside the DEM (the wheel's rig and carcass). Before
  // step(), the caller sets the pose of each driven wall and the vertices of
  // each deformable mesh at the step's end time; after it, it reads the
  // loads (sample().wall_loads) and the forces on the mesh vertices.
  void set_wall_pose(std::size_t wall, k::Vec3 axis_point_m, double angle_rad, k::Vec3 velocity_mps,
                     double omega_radps);
  void set_mesh_nodes(std::size_t wall, const std::vector<k::Vec3>& positions_m,
                      const std::vector<k::Vec3>& velocities_mps);
  // Force the particles exert on each vertex of a deformable mesh in the last
  // force evaluation, lab frame (empty for other walls).
  const std::vector<k::Vec3>& mesh_node_forces(std::size_t wall) const { return mesh_node_forces_.at(wall); }
  // The walls' loads of the last force evaluation (sample() without the O(N) energy sums).
  const std::vector<WallLoad>& wall_loads() const { return last_loads_; }

private:
  struct PairForce {  // what pair k applies to its particle j (i's side is summed at once)
    k::Vec3 force_on_i_n, torque_on_j_nm;
  };
  struct WallSlot {   // wall contact history of a particle
    int wall = -1, element = 0;
    k::ContactHistory history;
    k::RollingHistory rolling;
  };
  static constexpr int kWallSlots = 6;
  struct MeshForce {  // a contact force on a deformable mesh, to be shared by its vertices
    std::uint32_t wall, triangle;
    std::array<double, 3> weights;
    k::Vec3 force_on_wall_n;
  };
  // Reference frames of the rebuild test: the lab, then the motion of up to
  // three moving walls (their pose at the last build, to map positions then
  // to positions now as if carried by the wall).
  static constexpr std::size_t kMaxFrames = 4;
  struct FramePose { k::Vec3 axis_point_m; double angle_rad = 0; };
  struct FrameMap {
    k::Vec3 from, to;
    double rot[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    k::Vec3 apply(k::Vec3 p) const {
      const k::Vec3 r = p - from;
      return to + k::Vec3{rot[0] * r.x + rot[1] * r.y + rot[2] * r.z, rot[3] * r.x + rot[4] * r.y + rot[5] * r.z,
                          rot[6] * r.x + rot[7] * r.y + rot[8] * r.z};
    }
  };
  struct Sums {       // one block's contributions to the step totals
    double elastic_n = 0, elastic_t = 0, elastic_r = 0;
    double diss_n = 0, diss_t = 0, diss_f = 0, diss_r = 0, work_walls = 0, work_stiffness = 0;
    std::int64_t contacts = 0;
    double max_overlap_frac = 0;  // the deepest contact's overlap over its smaller radius
    void overlap(double frac) { max_overlap_frac = frac > max_overlap_frac ? frac : max_overlap_frac; }
    void add(const k::ContactOut& o) {  // one contact's energies
      elastic_n += o.elastic_normal_j; elastic_t += o.elastic_tangential_j; elastic_r += o.elastic_rolling_j;
      diss_n += o.dissipated_normal_j; diss_t += o.dissipated_tangential_damping_j;
      diss_f += o.dissipated_friction_j; diss_r += o.dissipated_rolling_j;
      work_stiffness += o.stiffness_work_j;
      ++contacts;
    }
  };

  template <class Archive, class Self>
  static void state_fields(Archive& ar, Self& s);
  void kick_drift();
  bool needs_rebuild();
  bool frames_pass(const FrameMap* maps, const bool* use);
  void rebuild();
  void choose_half_skins();
  void pair_forces();
  void particle_pass(bool kick);
  bool queue_wall_contacts(std::size_t i, k::Vec3 f, k::Vec3 t, WallContactBatch& bt);
  void finish_wall_contacts(WallLawFn law, WallContactBatch& bt, Sums& s, WallLoad* loads,
                            std::vector<MeshForce>& mesh_forces, bool kick);
  void store_and_kick(std::size_t i, k::Vec3 f, k::Vec3 t, bool kick);
  FrameMap frame_map(std::size_t f) const;
  double mesh_displacement_m(std::size_t wall, std::size_t f, const FrameMap& m) const;
  void reduce();

  Particles parts_;
  std::vector<Wall> walls_;
  MaterialTable mats_;
  SimulationParams p_;
  double time_s_ = 0;
  std::int64_t step_ = 0;

  NeighbourGrid grid_;
  PairList pairs_;
  std::vector<k::ContactHistory> pair_hist_;
  std::vector<k::RollingHistory> pair_roll_;     // only where rolling resistance is on
  bool rolling_ = false;
  std::vector<std::uint8_t> pair_touch_;
  std::vector<k::Vec3> pair_sum_force_, pair_sum_torque_;  // per particle: its contacts as i
  // Pairs in which particle p is j, in ascending pair order (CSR over p):
  // their j-side forces (zero while a pair does not touch, so the particle
  // pass sums them all without a test), and each pair's slot there.
  std::vector<std::uint32_t> jfirst_, jslot_;
  std::vector<PairForce> jside_;
  std::vector<WallSlot> wall_slots_;            // kWallSlots per particle
  std::vector<std::uint8_t> wall_slots_used_;   // per particle: slots [0, used) hold contacts
  MeshCandidates mesh_cand_;
  BlockBalancer pair_balance_, part_balance_;  // thread runs of the two parallel passes
  std::vector<double> xref_, yref_, zref_;      // positions at the last build
  std::vector<double> half_skin_m_;             // per particle, at the last build (>= skin_m / 2)
  std::size_t wide_count_ = 0;
  int frame_hint_ = 0;                          // the frame needs_rebuild tries first
  std::vector<int> frame_wall_;                 // -1: the lab; else the wall whose motion it is
  std::vector<FramePose> frame_build_;
  std::vector<std::vector<k::Vec3>> mesh_build_vertices_;  // per wall (meshes): vertices at the last build
  std::vector<std::vector<k::Vec3>> mesh_node_forces_;     // per wall (deformable meshes)
  std::vector<std::vector<MeshForce>> part_block_mesh_forces_;
  std::int64_t builds_ = 0, builds_for_meshes_ = 0;
  double peak_overlap_frac_ = 0, peak_wall_overlap_frac_ = 0;
  bool particles_within_skins_ = false;  // set by needs_rebuild()
  bool any_mesh_ = false;
  double rmax_m_ = 0;
  double speed_bound_mps_ = 0;

  std::vector<Sums> pair_block_sums_, part_block_sums_;
  std::vector<WallLoad> part_block_loads_;      // walls_.size() per particle block
  EnergyLedger ledger_;                         // running integrals
  StageTiming timing_;
  Sums last_;                                   // states of the last step
  std::int64_t last_wall_contacts_ = 0;
  std::vector<WallLoad> last_loads_;
};

}  // namespace pfw
