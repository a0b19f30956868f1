#pragma once
// Reader for LAMMPS data files with atom_style sphere, as written by the
// peers' decks (/work/shared/peers: clean_data.py): header counts, an Atoms
// section `id type diameter density x y z` (three image flags after it are
// accepted and ignored) and an optional Velocities section `id vx vy vz wx wy wz`.
#include <filesystem>

#include "core/particle_data.hpp"

namespace pfw::io {

// Returns the particles sorted by id. Other sections (Masses, ...) are
// skipped; the atom type column is ignored (one material). Throws
// pfw::InputError naming the file and "line N" for a malformed line, a count
// that disagrees with the header, a duplicate or unknown id, a non-positive
// diameter or density, or a non-finite number.
ParticleData read_lammps_data(const std::filesystem::path& file);

}  // namespace pfw::io
