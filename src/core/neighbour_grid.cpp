#include "core/neighbour_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pfw {

void NeighbourGrid::bin(const double* x, const double* y, const double* z, std::size_t n,
                        double min_cell_m, const Periodic& periodic) {
  periodic_ = periodic;
  const int pa = periodic.axis;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  const double* c[3] = {x, y, z};
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) { lo[d] = std::min(lo[d], c[d][i]); hi[d] = std::max(hi[d], c[d][i]); }
  if (n == 0) for (int d = 0; d < 3; ++d) { lo[d] = 0; hi[d] = 0; }
  if (pa >= 0) {
    lo[pa] = periodic.min_m;
    const long cells = static_cast<long>(periodic.length_m / min_cell_m);
    if (cells < 3)
      throw std::invalid_argument("NeighbourGrid: the period " + std::to_string(periodic.length_m) +
                                  " m holds fewer than 3 cells of " + std::to_string(min_cell_m) + " m");
    dims_[pa] = cells;
    cell_m_[pa] = periodic.length_m / static_cast<double>(cells);
  }
  double width = min_cell_m;
  // Bound the cell count (a particle thrown far away must not blow the grid
  // up): at most ~4 cells per particle, coarsening the open axes if needed.
  for (;;) {
    double cells = 1;
    bool coarsenable = false;
    for (int d = 0; d < 3; ++d) {
      if (d != pa) {
        dims_[d] = std::max<long>(1, static_cast<long>((hi[d] - lo[d]) / width) + 1);
        cell_m_[d] = width;
        coarsenable |= dims_[d] > 1;
      }
      cells *= static_cast<double>(dims_[d]);
    }
    if (cells <= 4.0 * static_cast<double>(n) + 64.0 || !coarsenable) break;
    width *= 1.25;
  }
  for (int d = 0; d < 3; ++d) lo_[d] = lo[d];
  const std::size_t ncell = static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]);
  cell_of_.resize(n);
  cell_start_.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    long q[3];
    for (int d = 0; d < 3; ++d) {
      const long raw = static_cast<long>(std::floor((c[d][i] - lo_[d]) / cell_m_[d]));
      q[d] = d == pa ? ((raw % dims_[d]) + dims_[d]) % dims_[d] : std::clamp<long>(raw, 0, dims_[d] - 1);
    }
    const auto cell = static_cast<std::uint32_t>((q[0] * dims_[1] + q[1]) * dims_[2] + q[2]);
    cell_of_[i] = cell;
    ++cell_start_[cell + 1];
  }
  for (std::size_t k = 0; k < ncell; ++k) cell_start_[k + 1] += cell_start_[k];
  cell_items_.resize(n);
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) cell_items_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
}

std::vector<std::size_t> NeighbourGrid::spatial_order() const {
  return std::vector<std::size_t>(cell_items_.begin(), cell_items_.end());
}

void NeighbourGrid::build_pairs(const double* x, const double* y, const double* z,
                                const double* radius, const double* half_skin_m, std::size_t n,
                                double half_skin_base_m, PairList& out) const {
  // Base pairs (neither particle wide): a half stencil, each particle
  // looking at its own cell (partners after it in the cell's list) and the
  // 13 neighbour cells that come after its cell in grid order, so every pair
  // is met once. Pairs with a wide particle: each wide particle scans the
  // cells its reach covers. Pairs are then put in canonical (lo, hi) order by
  // a counting sort on lo and a sort of each short run.
  constexpr std::size_t kBlock = 1024;  // fixed: the result must not depend on threads
  const std::size_t nblocks = (n + kBlock - 1) / kBlock;
  std::vector<std::vector<std::uint64_t>> found(nblocks + 1);  // (lo << 32) | hi; the last: wide pairs
  std::vector<std::uint8_t> wide(n, 0);
  std::vector<std::uint32_t> wide_list;
  double rmax = 0.0, hmax = half_skin_base_m;
  for (std::size_t i = 0; i < n; ++i) {
    rmax = std::max(rmax, radius[i]);
    hmax = std::max(hmax, half_skin_m[i]);
    if (half_skin_m[i] > half_skin_base_m) { wide[i] = 1; wide_list.push_back(static_cast<std::uint32_t>(i)); }
  }
  auto key = [](std::uint32_t a, std::uint32_t b) {
    return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
  };
  auto cell_coords = [this](std::uint32_t i, long& cx, long& cy, long& cz) {
    const long cell = static_cast<long>(cell_of_[i]);
    cz = cell % dims_[2]; cy = (cell / dims_[2]) % dims_[1]; cx = cell / (dims_[2] * dims_[1]);
  };
  auto cell_at = [this](long ix, long iy, long iz) {
    return static_cast<std::size_t>((ix * dims_[1] + iy) * dims_[2] + iz);
  };
  // Along a periodic axis cells wrap round (index d in [-dims, 2 dims)).
  const int pa = periodic_.axis;
  const auto wrap_index = [this, pa](int d, long q) {
    return d == pa ? (q < 0 ? q + dims_[d] : q >= dims_[d] ? q - dims_[d] : q) : q;
  };
  // The squared distance between the nearest images of i and j.
  const Periodic per = periodic_;
  const auto dist2 = [&](std::uint32_t i, std::uint32_t j) {
    double d[3] = {x[i] - x[j], y[i] - y[j], z[i] - z[j]};
    if (pa >= 0) d[pa] -= per.image(d[pa]);
    return d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  };
  static constexpr int kHalf[13][3] = {{1, -1, -1}, {1, -1, 0}, {1, -1, 1}, {1, 0, -1}, {1, 0, 0},
                                       {1, 0, 1},   {1, 1, -1}, {1, 1, 0},  {1, 1, 1},  {0, 1, -1},
                                       {0, 1, 0},   {0, 1, 1},  {0, 0, 1}};
  // Each particle's position and radius in cell order (its wide flag in the
  // fourth place as a negative radius): the search reads each neighbour
  // cell as one contiguous run instead of gathering from four arrays.
  struct Packed { double x, y, z, r; };
  std::vector<Packed> packed(n);
#pragma omp parallel for schedule(static) if (n >= 4096)
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t i = cell_items_[k];
    packed[k] = Packed{x[i], y[i], z[i], wide[i] ? -1.0 : radius[i]};
  }
#pragma omp parallel for schedule(dynamic, 1) if (nblocks > 1)
  for (std::size_t b = 0; b < nblocks; ++b) {
    std::vector<std::uint64_t>& f = found[b];
    // Every candidate's key is written and the count advanced by whether it
    // is within reach: no branch on the distance, which a dense bed makes
    // unpredictable (a fifth of the candidates listed, on the full-scale
    // wheel's bench: docs/benchmarks.md).
    f.resize(kBlock * 8);
    std::size_t used = 0;
    const std::size_t k0 = b * kBlock, k1 = std::min(n, k0 + kBlock);
    // Walk particles in cell order (cell_items_), so that a block's
    // particles share cells and their neighbours stay in cache. The 13
    // forward cells are found once per cell, as runs of the particle order:
    // cells adjacent in z are adjacent in it, so (ix, iy, iz-1..iz+1) is one
    // run, and the stencil is 5 runs (13 single cells along a periodic z).
    struct Run { std::uint32_t from, to; };
    Run runs[13];
    int nruns = 0;
    long runs_cell = -1;
    for (std::size_t kk = k0; kk < k1; ++kk) {
      const std::uint32_t i = cell_items_[kk];
      if (wide[i]) continue;
      const long cell = static_cast<long>(cell_of_[i]);
      if (cell != runs_cell) {
        runs_cell = cell;
        nruns = 0;
        long cx, cy, cz;
        cell_coords(i, cx, cy, cz);
        auto add_cells = [&](long ix, long iy, long z0, long z1) {  // z0..z1 on one (ix, iy) row
          if (ix < 0 || iy < 0 || ix >= dims_[0] || iy >= dims_[1]) return;
          z0 = std::max(z0, 0L);
          z1 = std::min(z1, dims_[2] - 1);
          if (z0 <= z1) runs[nruns++] = Run{cell_start_[cell_at(ix, iy, z0)], cell_start_[cell_at(ix, iy, z1) + 1]};
        };
        for (const auto& o : kHalf) {
          const long ix = wrap_index(0, cx + o[0]), iy = wrap_index(1, cy + o[1]);
          if (pa == 2) {
            const long iz = wrap_index(2, cz + o[2]);
            add_cells(ix, iy, iz, iz);
          } else if (o[0] == 0 && o[1] == 0) {
            add_cells(ix, iy, cz + 1, cz + 1);
          } else if (o[2] == -1) {  // the row's first cell stands for all three
            add_cells(ix, iy, cz - 1, cz + 1);
          }
        }
      }
      const Packed pi = packed[kk];
      const double ri = pi.r + 2.0 * half_skin_base_m;
      // The distance as dist2(i, j) computes it (the same operations).
      auto scan = [&](std::uint32_t from, std::uint32_t to) {
        if (used + (to - from) > f.size()) f.resize(std::max<std::size_t>(2 * f.size(), used + (to - from)));
        std::uint64_t* dst = f.data();
        for (std::uint32_t k = from; k < to; ++k) {
          const Packed& q = packed[k];
          double d[3] = {pi.x - q.x, pi.y - q.y, pi.z - q.z};
          if (pa >= 0) d[pa] -= per.image(d[pa]);
          const double reach = ri + q.r;
          dst[used] = key(i, cell_items_[k]);
          // A wide partner (negative radius) has its own pass below.
          used += static_cast<std::size_t>((q.r >= 0.0) & (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < reach * reach));
        }
      };
      scan(static_cast<std::uint32_t>(kk) + 1, cell_start_[static_cast<std::size_t>(cell) + 1]);
      for (int r = 0; r < nruns; ++r) scan(runs[r].from, runs[r].to);
    }
    f.resize(used);
  }
  // Wide particles, in index order: every partner within their reach, a
  // pair of two wide particles taken by the one of lower index.
  std::vector<std::uint64_t>& fw = found[nblocks];
  for (const std::uint32_t w : wide_list) {
    long cq[3];
    cell_coords(w, cq[0], cq[1], cq[2]);
    // The cells within reach along each axis: a range, or (periodic, the
    // reach spanning the period) every cell once.
    long from[3], to[3];
    for (int d = 0; d < 3; ++d) {
      const long m = static_cast<long>(std::ceil((radius[w] + half_skin_m[w] + rmax + hmax) / cell_m_[d]));
      if (d == pa && 2 * m + 1 >= dims_[d]) { from[d] = 0; to[d] = dims_[d] - 1; }
      else if (d == pa) { from[d] = cq[d] - m; to[d] = cq[d] + m; }
      else { from[d] = std::max(0L, cq[d] - m); to[d] = std::min(dims_[d] - 1, cq[d] + m); }
    }
    for (long ix = from[0]; ix <= to[0]; ++ix)
      for (long iy = from[1]; iy <= to[1]; ++iy)
        for (long iz = from[2]; iz <= to[2]; ++iz) {
          const std::size_t c = cell_at(wrap_index(0, ix), wrap_index(1, iy), wrap_index(2, iz));
          for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
            const std::uint32_t j = cell_items_[k];
            if (j == w || (wide[j] && j < w)) continue;
            const double reach = radius[w] + radius[j] + half_skin_m[w] + half_skin_m[j];
            if (dist2(w, j) < reach * reach) fw.push_back(key(w, j));
          }
        }
  }
  // Counting sort by lo, then sort each lo's partners.
  out.first.assign(n + 1, 0);
  std::size_t total = 0;
  for (const auto& f : found) {
    total += f.size();
    for (std::uint64_t kv : f) ++out.first[(kv >> 32) + 1];
  }
  for (std::size_t p = 0; p < n; ++p) out.first[p + 1] += out.first[p];
  out.i.resize(total);
  out.j.resize(total);
  std::vector<std::uint32_t> fill(out.first.begin(), out.first.end() - 1);
  for (const auto& f : found)
    for (std::uint64_t kv : f) {
      const auto lo = static_cast<std::uint32_t>(kv >> 32);
      out.j[fill[lo]++] = static_cast<std::uint32_t>(kv & 0xffffffffu);
    }
#pragma omp parallel for schedule(static) if (n >= 4096)
  for (std::size_t p = 0; p < n; ++p) {
    std::sort(out.j.begin() + out.first[p], out.j.begin() + out.first[p + 1]);
    for (std::uint32_t k = out.first[p]; k < out.first[p + 1]; ++k) out.i[k] = static_cast<std::uint32_t>(p);
  }
}

}  // namespace pfw
