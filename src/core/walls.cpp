#include "core/walls.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <stdexcept>

#include "common/units.hpp"
#include "core/scratch_array.hpp"

namespace pfw {

namespace {
k::Vec3 v3(const Vec3Array& a) { return {a[0], a[1], a[2]}; }
k::Vec3 unit(k::Vec3 v) { return (1.0 / k::norm(v)) * v; }
}  // namespace

void Wall::place(double t_s) {
  motion.advance_to(t_s);
  point_m = motion.place_point(point0_m);
  direction = motion.rotate_vector(direction0);
  if (deformable) return;
  for (std::size_t i = 0; i < vertices0_m.size(); ++i) vertices_m[i] = motion.place_point(vertices0_m[i]);
}

void Wall::update_triangle_planes() {
  if (kind != WallKind::mesh) return;
  triangle_planes.resize(triangles.size());
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const k::Vec3 a = vertices_m[static_cast<std::size_t>(triangles[t][0])];
    const k::Vec3 nrm = k::cross(vertices_m[static_cast<std::size_t>(triangles[t][1])] - a,
                                 vertices_m[static_cast<std::size_t>(triangles[t][2])] - a);
    TrianglePlane& pl = triangle_planes[t];
    pl.normal = nrm;
    pl.offset_m3 = k::dot(nrm, a);
    pl.normal2_m4 = k::norm2(nrm);
  }
}

k::Vec3 Wall::velocity_at(k::Vec3 p, int element) const {
  if (!deformable) return motion.velocity_at(p);
  const auto& tri = triangles[static_cast<std::size_t>(element)];
  return velocity_at_weights(element, barycentric_weights(p, vertices_m[static_cast<std::size_t>(tri[0])],
                                                          vertices_m[static_cast<std::size_t>(tri[1])],
                                                          vertices_m[static_cast<std::size_t>(tri[2])]));
}

k::Vec3 Wall::velocity_at_weights(int element, const std::array<double, 3>& wgt) const {
  const auto& tri = triangles[static_cast<std::size_t>(element)];
  const auto a = static_cast<std::size_t>(tri[0]), b = static_cast<std::size_t>(tri[1]),
             c = static_cast<std::size_t>(tri[2]);
  return wgt[0] * vertex_velocities_mps[a] + wgt[1] * vertex_velocities_mps[b] + wgt[2] * vertex_velocities_mps[c];
}

std::array<double, 3> barycentric_weights(k::Vec3 p, k::Vec3 a, k::Vec3 b, k::Vec3 c) {
  const k::Vec3 e0 = b - a, e1 = c - a, d = p - a;
  const double d00 = k::dot(e0, e0), d01 = k::dot(e0, e1), d11 = k::dot(e1, e1);
  const double d20 = k::dot(d, e0), d21 = k::dot(d, e1);
  const double den = d00 * d11 - d01 * d01;
  if (!(den > 0.0)) return {1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0};  // degenerate: share evenly
  double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  // The closest point of a sphere contact lies in the triangle; clamp the
  // round-off (and an edge point's tiny excursion) so no weight is negative.
  v = std::clamp(v, 0.0, 1.0);
  w = std::clamp(w, 0.0, 1.0);
  if (v + w > 1.0) { const double s = v + w; v /= s; w /= s; }
  return {1.0 - v - w, v, w};
}

std::vector<Wall> make_walls(const SceneConfig& cfg, const std::vector<TriangleMesh>& meshes,
                             const std::vector<std::string>& material_names) {
  std::vector<Wall> walls;
  std::size_t mesh_index = 0;
  for (const WallConfig& wc : cfg.walls) {
    Wall w;
    w.name = wc.name;
    w.kind = wc.kind;
    const auto it = std::find(material_names.begin(), material_names.end(), wc.material);
    if (it == material_names.end()) throw std::invalid_argument("wall material not found: " + wc.material);
    w.material = static_cast<int>(it - material_names.begin());
    w.motion.axis_point0_m = v3(wc.motion.axis_point_m);
    w.motion.axis_point_m = w.motion.axis_point0_m;
    w.motion.axis = unit(v3(wc.motion.axis));
    w.motion.rate_radps = units::rpm_to_radps(wc.motion.rpm);
    w.motion.start_s = wc.motion.start_s;
    w.point0_m = v3(wc.point_m);
    switch (wc.kind) {
      case WallKind::plane:
      case WallKind::disc:
        w.direction0 = unit(v3(wc.normal));
        w.radius_m = wc.disc_radius_m;
        // A plane is unbounded: rotating about anything but its normal, its
        // points would move without bound.
        if (wc.kind == WallKind::plane && w.motion.rate_radps != 0.0 &&
            std::fabs(std::fabs(k::dot(w.direction0, w.motion.axis)) - 1.0) > 1e-12)
          throw std::invalid_argument("wall '" + wc.name + "': a rotating unbounded plane must rotate about its normal");
        break;
      case WallKind::cylinder:
        w.direction0 = unit(v3(wc.axis));
        w.radius_m = wc.radius_m;
        w.half_length_m = 0.5 * wc.length_m;
        w.outward = wc.facing == CylinderFacing::outward;
        break;
      case WallKind::mesh: {
        const TriangleMesh& m = meshes.at(mesh_index++);
        for (const auto& v : m.vertices_m) w.vertices0_m.push_back(v3(v));
        w.triangles = m.triangles;
        w.vertices_m = w.vertices0_m;
        break;
      }
    }
    w.place(0.0);
    walls.push_back(std::move(w));
  }
  return walls;
}

void build_mesh_candidates(const std::vector<Wall>& walls, const double* x, const double* y,
                           const double* z, const double* radius, const double* half_skin_m, std::size_t n,
                           MeshCandidates& out) {
  out.clear();
  out.start.assign(n + 1, 0);
  bool any_mesh = false;
  for (const Wall& w : walls) any_mesh |= (w.kind == WallKind::mesh);
  if (!any_mesh || n == 0) return;
  // Triangle boxes are expanded by the base reach (largest radius plus the
  // smallest skin), which covers most particles; one with a wider skin looks
  // in every cell its extra reach touches.
  double rmax = 0.0, h_min = half_skin_m[0];
  for (std::size_t i = 0; i < n; ++i) { rmax = std::max(rmax, radius[i]); h_min = std::min(h_min, half_skin_m[i]); }
  const double reach = rmax + 2.0 * h_min;
  // Uniform grid of triangle bounding boxes (expanded by reach) over the
  // particles' bounding box; each particle then tests only its cell's list.
  k::Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < n; ++i) {
    lo = {std::min(lo.x, x[i]), std::min(lo.y, y[i]), std::min(lo.z, z[i])};
    hi = {std::max(hi.x, x[i]), std::max(hi.y, y[i]), std::max(hi.z, z[i])};
  }
  const double cell = std::max(2.0 * reach, 1e-9);
  auto dim = [&](double a, double b) { return std::max<long>(1, static_cast<long>((b - a) / cell) + 1); };
  long nx = dim(lo.x, hi.x), ny = dim(lo.y, hi.y), nz = dim(lo.z, hi.z);
  // Guard against absurd grids (a particle flung far away): coarsen.
  double c = cell;
  while (static_cast<double>(nx) * static_cast<double>(ny) * static_cast<double>(nz) > 8.0 * static_cast<double>(n) + 1e6) {
    c *= 2.0;
    nx = std::max<long>(1, static_cast<long>((hi.x - lo.x) / c) + 1);
    ny = std::max<long>(1, static_cast<long>((hi.y - lo.y) / c) + 1);
    nz = std::max<long>(1, static_cast<long>((hi.z - lo.z) / c) + 1);
  }
  auto cell_of = [&](double v, double l, long nmax) {
    long q = static_cast<long>(std::floor((v - l) / c));
    return std::clamp<long>(q, 0, nmax - 1);
  };
  auto cell_index = [&](long ix, long iy, long iz) { return static_cast<std::size_t>((ix * ny + iy) * nz + iz); };
  const std::size_t ncell = static_cast<std::size_t>(nx * ny * nz);
  // The triangles' boxes (expanded by reach) binned into the cells, as one
  // flat list per cell in triangle order (counted, then filled: a vector per
  // cell cost more than the search, allocated anew at every build).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> tri_ids;  // (wall, tri)
  std::vector<std::array<double, 6>> tri_box;  // per id: the triangle's bounding box, x0 x1 y0 y1 z0 z1
  std::vector<std::array<long, 6>> tri_cells;  // per id: its cell range, ix0 ix1 iy0 iy1 iz0 iz1
  std::vector<std::uint32_t> cell_start(ncell + 1, 0);
  auto for_cells = [&](const std::array<long, 6>& cr, auto&& visit) {  // each cell of a range, in grid order
    for (long ix = cr[0]; ix <= cr[1]; ++ix)
      for (long iy = cr[2]; iy <= cr[3]; ++iy)
        for (long iz = cr[4]; iz <= cr[5]; ++iz) visit(cell_index(ix, iy, iz));
  };
  for (std::size_t wi = 0; wi < walls.size(); ++wi) {
    const Wall& w = walls[wi];
    if (w.kind != WallKind::mesh) continue;
    for (std::size_t t = 0; t < w.triangles.size(); ++t) {
      const auto& tri = w.triangles[t];
      k::Vec3 a = w.vertices_m[static_cast<std::size_t>(tri[0])], b = w.vertices_m[static_cast<std::size_t>(tri[1])],
              cc = w.vertices_m[static_cast<std::size_t>(tri[2])];
      const std::array<double, 6> box{std::min({a.x, b.x, cc.x}), std::max({a.x, b.x, cc.x}),
                                      std::min({a.y, b.y, cc.y}), std::max({a.y, b.y, cc.y}),
                                      std::min({a.z, b.z, cc.z}), std::max({a.z, b.z, cc.z})};
      const double x0 = box[0] - reach, x1 = box[1] + reach;
      const double y0 = box[2] - reach, y1 = box[3] + reach;
      const double z0 = box[4] - reach, z1 = box[5] + reach;
      if (x1 < lo.x || x0 > hi.x || y1 < lo.y || y0 > hi.y || z1 < lo.z || z0 > hi.z) continue;
      tri_ids.emplace_back(static_cast<std::uint32_t>(wi), static_cast<std::uint32_t>(t));
      tri_box.push_back(box);
      const std::array<long, 6> cr{cell_of(x0, lo.x, nx), cell_of(x1, lo.x, nx), cell_of(y0, lo.y, ny),
                                   cell_of(y1, lo.y, ny), cell_of(z0, lo.z, nz), cell_of(z1, lo.z, nz)};
      tri_cells.push_back(cr);
      for_cells(cr, [&](std::size_t q) { ++cell_start[q + 1]; });
    }
  }
  for (std::size_t q = 0; q < ncell; ++q) cell_start[q + 1] += cell_start[q];
  std::vector<std::uint32_t> cell_items(cell_start[ncell]);
  {
    std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t id = 0; id < tri_cells.size(); ++id) {
      for_cells(tri_cells[id], [&](std::size_t q) { cell_items[fill[q]++] = static_cast<std::uint32_t>(id); });
    }
  }
  using Span = std::span<const std::uint32_t>;  // a list of triangle ids
  auto cell_list = [&](std::size_t q) { return Span(cell_items.data() + cell_start[q], cell_start[q + 1] - cell_start[q]); };
  // Each particle's candidates, in blocks of particles run in parallel and
  // joined in block order: the list is the serial loop's, at any thread count.
  constexpr std::size_t kBlock = 256;
  const std::size_t nb = (n + kBlock - 1) / kBlock;
  std::vector<std::vector<std::uint32_t>> block_ids(nb);  // per block: its particles' candidates (ids into tri_ids)
  std::vector<std::uint32_t> count(n, 0);
#pragma omp parallel for schedule(dynamic, 1) if (n >= 4096)
  for (std::size_t b = 0; b < nb; ++b) {
    std::vector<std::uint32_t> ids;  // a wide particle's triangles, from several cells
    std::vector<std::uint32_t>& found = block_ids[b];
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
      const k::Vec3 p{x[i], y[i], z[i]};
      const double r = radius[i] + 2.0 * half_skin_m[i];
      const double extra = r - reach;  // > 0: a wide particle
      const double rb = r * (1.0 + 1e-9);
      Span list = cell_list(cell_index(cell_of(x[i], lo.x, nx), cell_of(y[i], lo.y, ny), cell_of(z[i], lo.z, nz)));
      if (extra > 0.0) {
        ids.clear();
        for (long ix = cell_of(p.x - extra, lo.x, nx); ix <= cell_of(p.x + extra, lo.x, nx); ++ix)
          for (long iy = cell_of(p.y - extra, lo.y, ny); iy <= cell_of(p.y + extra, lo.y, ny); ++iy)
            for (long iz = cell_of(p.z - extra, lo.z, nz); iz <= cell_of(p.z + extra, lo.z, nz); ++iz) {
              const Span l = cell_list(cell_index(ix, iy, iz));
              ids.insert(ids.end(), l.begin(), l.end());
            }
        std::sort(ids.begin(), ids.end());
        ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
        list = Span(ids);
      }
      const std::size_t before = found.size();
      for (std::uint32_t id : list) {
        // A triangle whose box is farther than r from p is too (most of a
        // cell's list): six comparisons instead of the closest-point search.
        // (rb: r and a margin far above the round-off of either test.)
        const std::array<double, 6>& bx = tri_box[id];
        if (p.x < bx[0] - rb || p.x > bx[1] + rb || p.y < bx[2] - rb || p.y > bx[3] + rb || p.z < bx[4] - rb ||
            p.z > bx[5] + rb)
          continue;
        const Wall& w = walls[tri_ids[id].first];
        const auto& tri = w.triangles[tri_ids[id].second];
        const k::TriangleGeom tg = k::sphere_triangle(p, r, w.vertices_m[static_cast<std::size_t>(tri[0])],
                                                      w.vertices_m[static_cast<std::size_t>(tri[1])],
                                                      w.vertices_m[static_cast<std::size_t>(tri[2])]);
        if (tg.geom.overlap_m > 0.0) found.push_back(id);
      }
      count[i] = static_cast<std::uint32_t>(found.size() - before);
    }
  }
  for (std::size_t i = 0; i < n; ++i) out.start[i + 1] = out.start[i] + count[i];
  out.wall_and_tri_wall.reserve(out.start[n]);
  out.wall_and_tri_tri.reserve(out.start[n]);
  for (const std::vector<std::uint32_t>& found : block_ids)
    for (std::uint32_t id : found) {
      out.wall_and_tri_wall.push_back(tri_ids[id].first);
      out.wall_and_tri_tri.push_back(tri_ids[id].second);
    }
}

int find_wall_contacts(const std::vector<Wall>& walls, const MeshCandidates& cand, std::size_t i,
                       k::Vec3 p, double r, WallHit* hits, int max_hits) {
  int nh = 0;
  auto push = [&](int wall, int element, const k::ContactGeom& g) {
    if (nh < max_hits) hits[nh++] = WallHit{wall, element, g};
  };
  for (std::size_t wi = 0; wi < walls.size(); ++wi) {
    const Wall& w = walls[wi];
    switch (w.kind) {
      case WallKind::plane: {
        const k::ContactGeom g = k::sphere_plane(p, r, w.point_m, w.direction);
        if (g.overlap_m > 0.0) push(static_cast<int>(wi), 0, g);
        break;
      }
      case WallKind::disc: {
        const k::ContactGeom g = k::sphere_disc(p, r, w.point_m, w.direction, w.radius_m);
        if (g.overlap_m > 0.0) push(static_cast<int>(wi), 0, g);
        break;
      }
      case WallKind::cylinder: {
        const k::ContactGeom g = w.cylinder_contact(p, r);
        if (g.overlap_m > 0.0) push(static_cast<int>(wi), 0, g);
        break;
      }
      case WallKind::mesh: break;
    }
  }
  if (cand.start.empty()) return nh;
  // Mesh triangles: faces first, then edges/vertices not already covered.
  struct MeshHit { int wall, tri; k::TriangleGeom tg; };
  constexpr int kMaxMesh = 16;
  ScratchArray<MeshHit, kMaxMesh> mh;
  int nm = 0;
  // A triangle's plane farther than r from p by more than the round-off of
  // either test (1e-9 r + 1e-12 m, with coordinates of metres) leaves it out
  // exactly as the closest-point search would: the triangle is no nearer
  // than its plane. Measured on configs/rdt/small.yaml, 57 % of the
  // candidates go at this test.
  const double slab = r + 1e-9 * r + 1e-12, slab2 = slab * slab;
  for (std::uint32_t c = cand.start[i]; c < cand.start[i + 1] && nm < kMaxMesh; ++c) {
    const Wall& w = walls[cand.wall_and_tri_wall[c]];
    const std::uint32_t ti = cand.wall_and_tri_tri[c];
    if (ti < w.triangle_planes.size()) {
      const Wall::TrianglePlane& pl = w.triangle_planes[ti];
      const double d = k::dot(p, pl.normal) - pl.offset_m3;  // the plane's distance times |normal|
      if (d * d > slab2 * pl.normal2_m4) continue;
    }
    const auto& tri = w.triangles[ti];
    const k::TriangleGeom tg = k::sphere_triangle(p, r, w.vertices_m[static_cast<std::size_t>(tri[0])],
                                                  w.vertices_m[static_cast<std::size_t>(tri[1])],
                                                  w.vertices_m[static_cast<std::size_t>(tri[2])]);
    if (tg.geom.overlap_m > 0.0)
      mh[nm++] = MeshHit{static_cast<int>(cand.wall_and_tri_wall[c]), static_cast<int>(cand.wall_and_tri_tri[c]), tg};
  }
  const double eps = 1e-9 * r + 1e-12;
  int accepted[kMaxMesh];
  int na = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (int h = 0; h < nm; ++h) {
      const bool is_face = mh[h].tg.feature == k::TriFeature::face;
      if ((pass == 0) != is_face) continue;
      bool covered = false;
      for (int a = 0; a < na && !covered; ++a) {
        const MeshHit& f = mh[accepted[a]];
        if (k::norm2(f.tg.closest - mh[h].tg.closest) < eps * eps) covered = true;
        else if (!is_face && f.tg.feature == k::TriFeature::face) {
          // On the plane of an accepted face contact: the seam belongs to it.
          const Wall& w = walls[static_cast<std::size_t>(f.wall)];
          const auto& tri = w.triangles[static_cast<std::size_t>(f.tri)];
          const k::Vec3 a0 = w.vertices_m[static_cast<std::size_t>(tri[0])];
          const k::Vec3 nrm = k::cross(w.vertices_m[static_cast<std::size_t>(tri[1])] - a0,
                                       w.vertices_m[static_cast<std::size_t>(tri[2])] - a0);
          const double len = k::norm(nrm);
          if (len > 0.0 && std::fabs(k::dot(mh[h].tg.closest - a0, nrm)) < eps * len) covered = true;
        }
      }
      if (!covered) {
        accepted[na++] = h;
        push(mh[h].wall, mh[h].tri, mh[h].tg.geom);
      }
    }
  }
  return nh;
}

}  // namespace pfw
