#pragma once
// Turns a validated SceneConfig into a ready Simulation: materials, time
// step, walls, and the particles (a lattice fill or states read from a file).
#include <memory>
#include <vector>

#include "core/particle_data.hpp"
#include "core/scene_config.hpp"
#include "core/simulation.hpp"
#include "core/time_step.hpp"
#include "core/triangle_mesh.hpp"

namespace pfw {

struct BuiltScene {
  std::unique_ptr<Simulation> sim;
  TimeStepChoice time_step;
};

// meshes: one per mesh wall, in config order; data: the particle file when
// particles.fill is lammps_data (else nullptr). Throws InputError for scene
// errors that only show once the pieces meet (e.g. a lattice that does not
// hold the requested count).
BuiltScene build_scene(const SceneConfig& cfg, const std::vector<TriangleMesh>& meshes,
                       const ParticleData* data);

// Jittered simple-cubic lattice inside the first cylinder wall, outside every
// cylinder facing outward and (periodic) inside the slab, lowest sites
// (along gravity) first; seeded, so the same config gives the same packing.
Particles lattice_fill(const SceneConfig& cfg, const MaterialTable& mats);

// The first cylinder wall of a config (the one a lattice fills and whose
// rigid rotation initial_solid_body_rotation gives), or nullptr.
const WallConfig* first_cylinder(const SceneConfig& cfg);

// Gives every particle the rigid rotation of `motion` at its rate (velocity
// omega x r and spin omega): the peers' start of a spun drum.
void give_solid_body_rotation(Particles& p, const WallMotionConfig& motion);

// The periodic boundaries of a config, for SimulationParams.
Periodic periodic_of(const SceneConfig& cfg);

}  // namespace pfw
