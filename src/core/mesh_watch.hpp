#pragma once
// Whether the mesh walls' motion since the last neighbour build leaves the
// mesh candidates valid, tested locally. A particle's candidates are the
// triangles within r_i + 2 h_i of it at the build; any other triangle T was
// farther. A point of T moves by the barycentric mix of its vertices'
// displacements, so the pair's distance has shrunk by at most
// max over T's vertices v of |dx_i - dx_v| (the displacements in any one
// frame: a rigid map changes no distance). No contact can have been missed
// while that stays within 2 h_i. The plain test (Simulation::frames_pass)
// bounds it by d_i + D_T with the largest D_T of the whole mesh and the
// smallest margin of all particles; a carcass that deforms with the
// spheres riding on it then rebuilds the list for the whole bed although
// nothing moved relative to its neighbours. Here the particles are binned
// by build position into cells of the watch radius R_w; each cell holds the
// box of the displacements of the vertices of the triangles whose box,
// widened by R_w, covers it. The farthest point of that box from dx_i
// bounds |dx_i - dx_v| for every such vertex. Particles outside a
// triangle's cells were farther than R_w from it: for them the bound is the
// whole mesh's vertex box against the whole bed's box, within R_w - r_max.
// Exact: a clear is never a missed contact (MeshWatch.* checks it by brute
// force).
#include <array>
#include <cstdint>
#include <vector>

#include "core/walls.hpp"

namespace pfw {

class MeshWatch {
public:
  // At a build, from the build positions: the particles' cells and half
  // skins, and each mesh triangle's watch cells.
  void build(const std::vector<Wall>& walls, const double* x, const double* y, const double* z,
             const double* half_skin_m, std::size_t n, double watch_radius_m, double r_max_m);
  // vertex_displacement_m[w]: each vertex of mesh wall w moved since the
  // build (empty: not moved), particle_displacement_m: each particle's, both
  // in the same frame. True if no triangle can have come within r_i of a
  // particle that does not list it.
  bool clear(const std::vector<Wall>& walls, const std::vector<std::vector<k::Vec3>>& vertex_displacement_m,
             const std::vector<k::Vec3>& particle_displacement_m) const;

private:
  struct Box {
    k::Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    void add(k::Vec3 p);
    void add(const Box& b);
    bool empty() const { return lo.x > hi.x; }
  };
  static double farthest_m(const Box& a, const Box& b);

  double watch_radius_m_ = 0, r_max_m_ = 0;
  std::vector<std::uint32_t> particle_cell_;
  std::vector<double> half_skin_m_;
  std::size_t cells_ = 0;
  // Per mesh wall: each triangle's watch cells (CSR over its triangles).
  std::vector<std::vector<std::uint32_t>> tri_start_, tri_cells_;
  mutable std::vector<Box> cell_vertices_;
};

}  // namespace pfw
