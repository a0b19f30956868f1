#include "core/mesh_watch.hpp"

#include <algorithm>
#include <cmath>

namespace pfw {

void MeshWatch::Box::add(k::Vec3 p) {
  lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
  hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
}

void MeshWatch::Box::add(const Box& b) {
  if (b.empty()) return;
  add(b.lo);
  add(b.hi);
}

double MeshWatch::farthest_m(const Box& a, const Box& b) {
  const double dx = std::max(a.hi.x - b.lo.x, b.hi.x - a.lo.x);
  const double dy = std::max(a.hi.y - b.lo.y, b.hi.y - a.lo.y);
  const double dz = std::max(a.hi.z - b.lo.z, b.hi.z - a.lo.z);
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

void MeshWatch::build(const std::vector<Wall>& walls, const double* x, const double* y, const double* z,
                      const double* half_skin_m, std::size_t n, double watch_radius_m, double r_max_m) {
  watch_radius_m_ = watch_radius_m;
  r_max_m_ = r_max_m;
  tri_start_.assign(walls.size(), {});
  tri_cells_.assign(walls.size(), {});
  particle_cell_.assign(n, 0);
  half_skin_m_.assign(half_skin_m, half_skin_m + n);
  cells_ = 0;
  if (n == 0) return;
  // Cells of the watch radius over the particles' box (coarser if a flung
  // particle would make the grid absurd: larger cells only widen the watch).
  Box bed;
  for (std::size_t i = 0; i < n; ++i) bed.add(k::Vec3{x[i], y[i], z[i]});
  const k::Vec3 lo = bed.lo, hi = bed.hi;
  double c = std::max(watch_radius_m, 1e-9);
  auto dim = [&](double a, double b) { return std::max<long>(1, static_cast<long>((b - a) / c) + 1); };
  long nx = dim(lo.x, hi.x), ny = dim(lo.y, hi.y), nz = dim(lo.z, hi.z);
  while (static_cast<double>(nx) * static_cast<double>(ny) * static_cast<double>(nz) > 4.0 * static_cast<double>(n) + 1e5) {
    c *= 2.0;
    nx = dim(lo.x, hi.x), ny = dim(lo.y, hi.y), nz = dim(lo.z, hi.z);
  }
  auto cell_of = [&](double v, double l, long nmax) {
    return std::clamp<long>(static_cast<long>(std::floor((v - l) / c)), 0, nmax - 1);
  };
  auto index = [&](long ix, long iy, long iz) { return static_cast<std::uint32_t>((ix * ny + iy) * nz + iz); };
  cells_ = static_cast<std::size_t>(nx * ny * nz);
  for (std::size_t i = 0; i < n; ++i)
    particle_cell_[i] = index(cell_of(x[i], lo.x, nx), cell_of(y[i], lo.y, ny), cell_of(z[i], lo.z, nz));
  // A triangle's watch cells: those its box, widened by the watch radius,
  // covers (a box wholly outside the bed's watches none: every particle is
  // farther than the watch radius).
  const double r = watch_radius_m;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    if (walls[w].kind != WallKind::mesh) continue;
    const Wall& wall = walls[w];
    std::vector<std::uint32_t>& start = tri_start_[w];
    std::vector<std::uint32_t>& cells = tri_cells_[w];
    start.assign(wall.triangles.size() + 1, 0);
    for (std::size_t t = 0; t < wall.triangles.size(); ++t) {
      Box b;
      for (int v : wall.triangles[t]) b.add(wall.vertices_m[static_cast<std::size_t>(v)]);
      const k::Vec3 b0{b.lo.x - r, b.lo.y - r, b.lo.z - r}, b1{b.hi.x + r, b.hi.y + r, b.hi.z + r};
      if (!(b1.x < lo.x || b0.x > hi.x || b1.y < lo.y || b0.y > hi.y || b1.z < lo.z || b0.z > hi.z))
        for (long ix = cell_of(b0.x, lo.x, nx); ix <= cell_of(b1.x, lo.x, nx); ++ix)
          for (long iy = cell_of(b0.y, lo.y, ny); iy <= cell_of(b1.y, lo.y, ny); ++iy)
            for (long iz = cell_of(b0.z, lo.z, nz); iz <= cell_of(b1.z, lo.z, nz); ++iz)
              cells.push_back(index(ix, iy, iz));
      start[t + 1] = static_cast<std::uint32_t>(cells.size());
    }
  }
}

bool MeshWatch::clear(const std::vector<Wall>& walls, const std::vector<std::vector<k::Vec3>>& vertex_displacement_m,
                      const std::vector<k::Vec3>& particle_displacement_m) const {
  const std::size_t ncell = cells_;
  cell_vertices_.assign(ncell, Box{});
  Box bed, mesh;
  for (const k::Vec3& d : particle_displacement_m) bed.add(d);
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const std::vector<k::Vec3>& disp = vertex_displacement_m[w];
    if (disp.empty()) continue;
    const auto& tris = walls[w].triangles;
    const std::vector<std::uint32_t>& start = tri_start_[w];
    const std::vector<std::uint32_t>& cells = tri_cells_[w];
    for (std::size_t t = 0; t < tris.size(); ++t) {
      Box b;
      for (int v : tris[t]) b.add(disp[static_cast<std::size_t>(v)]);
      mesh.add(b);
      for (std::uint32_t q = start[t]; q < start[t + 1]; ++q) cell_vertices_[cells[q]].add(b);
    }
  }
  if (mesh.empty()) return true;
  // Particles farther than R_w from a triangle at the build.
  if (farthest_m(mesh, bed) > watch_radius_m_ - r_max_m_) return false;
  for (std::size_t i = 0; i < particle_cell_.size(); ++i) {
    const Box& near = cell_vertices_[particle_cell_[i]];
    if (!near.empty() && farthest_m(near, Box{particle_displacement_m[i], particle_displacement_m[i]}) > 2.0 * half_skin_m_[i])
      return false;
  }
  return true;
}

}  // namespace pfw
