#include "core/neighbour_grid.hpp"

#include <algorithm>
#include <cmath>

namespace pfw {

void NeighbourGrid::bin(const double* x, const double* y, const double* z, std::size_t n,
                        double min_cell_m) {
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  const double* c[3] = {x, y, z};
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) { lo[d] = std::min(lo[d], c[d][i]); hi[d] = std::max(hi[d], c[d][i]); }
  if (n == 0) for (int d = 0; d < 3; ++d) { lo[d] = 0; hi[d] = 0; }
  cell_m_ = min_cell_m;
  // Bound the cell count (a particle thrown far away must not blow the grid
  // up): at most ~4 cells per particle, coarsening if needed.
  for (;;) {
    double cells = 1;
    for (int d = 0; d < 3; ++d) {
      dims_[d] = std::max<long>(1, static_cast<long>((hi[d] - lo[d]) / cell_m_) + 1);
      cells *= static_cast<double>(dims_[d]);
    }
    if (cells <= 4.0 * static_cast<double>(n) + 64.0) break;
    cell_m_ *= 1.25;
  }
  for (int d = 0; d < 3; ++d) lo_[d] = lo[d];
  const std::size_t ncell = static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]);
  cell_of_.resize(n);
  cell_start_.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    long q[3];
    for (int d = 0; d < 3; ++d)
      q[d] = std::clamp<long>(static_cast<long>((c[d][i] - lo_[d]) / cell_m_), 0, dims_[d] - 1);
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
  static constexpr int kHalf[13][3] = {{1, -1, -1}, {1, -1, 0}, {1, -1, 1}, {1, 0, -1}, {1, 0, 0},
                                       {1, 0, 1},   {1, 1, -1}, {1, 1, 0},  {1, 1, 1},  {0, 1, -1},
                                       {0, 1, 0},   {0, 1, 1},  {0, 0, 1}};
#pragma omp parallel for schedule(dynamic, 1) if (nblocks > 1)
  for (std::size_t b = 0; b < nblocks; ++b) {
    std::vector<std::uint64_t>& f = found[b];
    f.reserve(kBlock * 8);
    const std::size_t k0 = b * kBlock, k1 = std::min(n, k0 + kBlock);
    // Walk particles in cell order (cell_items_), so that a block's
    // particles share cells and their neighbours stay in cache.
    for (std::size_t kk = k0; kk < k1; ++kk) {
      const std::uint32_t i = cell_items_[kk];
      if (wide[i]) continue;
      long cx, cy, cz;
      cell_coords(i, cx, cy, cz);
      const long cell = static_cast<long>(cell_of_[i]);
      const double xi = x[i], yi = y[i], zi = z[i], ri = radius[i] + 2.0 * half_skin_base_m;
      auto test = [&](std::uint32_t j) {
        if (wide[j]) return;
        const double dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
        const double reach = ri + radius[j];
        if (dx * dx + dy * dy + dz * dz < reach * reach) f.push_back(key(i, j));
      };
      for (std::uint32_t k = static_cast<std::uint32_t>(kk) + 1; k < cell_start_[static_cast<std::size_t>(cell) + 1]; ++k)
        test(cell_items_[k]);
      for (const auto& o : kHalf) {
        const long ix = cx + o[0], iy = cy + o[1], iz = cz + o[2];
        if (ix < 0 || iy < 0 || iz < 0 || ix >= dims_[0] || iy >= dims_[1] || iz >= dims_[2]) continue;
        const std::size_t c = cell_at(ix, iy, iz);
        for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) test(cell_items_[k]);
      }
    }
  }
  // Wide particles, in index order: every partner within their reach, a
  // pair of two wide particles taken by the one of lower index.
  std::vector<std::uint64_t>& fw = found[nblocks];
  for (const std::uint32_t w : wide_list) {
    long cx, cy, cz;
    cell_coords(w, cx, cy, cz);
    const long m = static_cast<long>(std::ceil((radius[w] + half_skin_m[w] + rmax + hmax) / cell_m_));
    for (long ix = std::max(0L, cx - m); ix <= std::min(dims_[0] - 1, cx + m); ++ix)
      for (long iy = std::max(0L, cy - m); iy <= std::min(dims_[1] - 1, cy + m); ++iy)
        for (long iz = std::max(0L, cz - m); iz <= std::min(dims_[2] - 1, cz + m); ++iz) {
          const std::size_t c = cell_at(ix, iy, iz);
          for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
            const std::uint32_t j = cell_items_[k];
            if (j == w || (wide[j] && j < w)) continue;
            const double dx = x[w] - x[j], dy = y[w] - y[j], dz = z[w] - z[j];
            const double reach = radius[w] + radius[j] + half_skin_m[w] + half_skin_m[j];
            if (dx * dx + dy * dy + dz * dz < reach * reach) fw.push_back(key(w, j));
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
