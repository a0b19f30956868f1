#pragma once
// Neighbour search on a uniform cell grid with a Verlet skin.
//
// Each particle carries its own half skin h_i, and a pair is listed when
// |x_i - x_j| < r_i + r_j + h_i + h_j: the list then stays valid while every
// particle is within its own h_i of where it was (Simulation::needs_rebuild).
// Most particles have the base half skin; a few fast ones ("wide" particles,
// h_i above the base) get more, so that they do not force a rebuild of the
// whole list every few steps (Simulation::choose_half_skins).
//
// Cells are at least 2 r_max + 2 h_base wide, so every pair of base
// particles within reach lies in the same or an adjacent cell; a wide
// particle searches as many cells around it as its reach needs. The grid
// covers the particles' bounding box at build time. Pairs come out as a half
// list (i < j) sorted by (i, j), built in fixed blocks of particles whose
// results are concatenated in block order: the list is the same whatever the
// thread count.
//
// With periodic boundaries (core/periodic.hpp) the grid spans the period
// along its axis, in at least 3 cells (so that the stencil never meets a
// cell twice), its cells wrap around, and distances are between nearest images.
#include <cstdint>
#include <vector>

#include "core/periodic.hpp"

namespace pfw {

struct PairList {
  std::vector<std::uint32_t> i, j;   // i < j, sorted by (i, j)
  std::vector<std::uint32_t> first;  // pairs of particle p as i: [first[p], first[p+1])
  std::size_t size() const { return i.size(); }
};

class NeighbourGrid {
public:
  // Bins the particles; the cell width is at least min_cell_m. A periodic
  // axis must hold at least 3 cells: throws std::invalid_argument otherwise.
  void bin(const double* x, const double* y, const double* z, std::size_t n, double min_cell_m,
           const Periodic& periodic = {});

  // Order that sorts particles by cell (stable, so equal cells keep their
  // relative order): for cache locality of the force loops.
  std::vector<std::size_t> spatial_order() const;

  // All pairs with |x_i - x_j| < r_i + r_j + h_i + h_j (h: half_skin_m, each
  // >= half_skin_base_m), using the last bin(), whose cells must be at least
  // 2 r_max + 2 half_skin_base_m wide.
  void build_pairs(const double* x, const double* y, const double* z, const double* radius,
                   const double* half_skin_m, std::size_t n, double half_skin_base_m, PairList& out) const;

private:
  double lo_[3] = {0, 0, 0};
  double cell_m_[3] = {1, 1, 1};  // per axis (a periodic axis divides its period evenly)
  Periodic periodic_;
  long dims_[3] = {1, 1, 1};
  std::vector<std::uint32_t> cell_of_;     // per particle
  std::vector<std::uint32_t> cell_start_;  // CSR over cells
  std::vector<std::uint32_t> cell_items_;  // particle indices, ascending within a cell
};

}  // namespace pfw
