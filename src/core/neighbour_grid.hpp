#pragma once
// Neighbour search on a uniform cell grid with a Verlet skin.
//
// Cells are at least the largest interaction distance (2 r_max + skin) wide,
// so every pair within reach lies in the same or an adjacent cell. The grid
// covers the particles' bounding box at build time. Pairs come out as a half
// list (i < j) sorted by (i, j), built in fixed blocks of particles whose
// results are concatenated in block order: the list is the same whatever the
// thread count.
#include <cstdint>
#include <vector>

namespace pfw {

struct PairList {
  std::vector<std::uint32_t> i, j;   // i < j, sorted by (i, j)
  std::vector<std::uint32_t> first;  // pairs of particle p as i: [first[p], first[p+1])
  std::size_t size() const { return i.size(); }
};

class NeighbourGrid {
public:
  // Bins the particles; the cell width is at least min_cell_m.
  void bin(const double* x, const double* y, const double* z, std::size_t n, double min_cell_m);

  // Order that sorts particles by cell (stable, so equal cells keep their
  // relative order): for cache locality of the force loops.
  std::vector<std::size_t> spatial_order() const;

  // All pairs with |x_i - x_j| < r_i + r_j + skin, using the last bin().
  void build_pairs(const double* x, const double* y, const double* z, const double* radius,
                   std::size_t n, double skin_m, PairList& out) const;

private:
  double lo_[3] = {0, 0, 0};
  double cell_m_ = 1;
  long dims_[3] = {1, 1, 1};
  std::vector<std::uint32_t> cell_of_;     // per particle
  std::vector<std::uint32_t> cell_start_;  // CSR over cells
  std::vector<std::uint32_t> cell_items_;  // particle indices, ascending within a cell
};

}  // namespace pfw
