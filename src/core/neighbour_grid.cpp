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
                                const double* radius, std::size_t n, double skin_m,
                                PairList& out) const {
  constexpr std::size_t kBlock = 1024;  // fixed: the result must not depend on threads
  const std::size_t nblocks = (n + kBlock - 1) / kBlock;
  std::vector<std::vector<std::uint32_t>> bj(nblocks);
  std::vector<std::vector<std::uint32_t>> bcount(nblocks);
#pragma omp parallel for schedule(dynamic, 1) if (nblocks > 1)
  for (std::size_t b = 0; b < nblocks; ++b) {
    const std::size_t i0 = b * kBlock, i1 = std::min(n, i0 + kBlock);
    std::vector<std::uint32_t>& js = bj[b];
    std::vector<std::uint32_t>& counts = bcount[b];
    js.reserve((i1 - i0) * 8);
    counts.reserve(i1 - i0);
    for (std::size_t i = i0; i < i1; ++i) {
      const std::size_t before = js.size();
      const long cell = static_cast<long>(cell_of_[i]);
      const long cz = cell % dims_[2], cy = (cell / dims_[2]) % dims_[1], cx = cell / (dims_[2] * dims_[1]);
      for (long ix = std::max<long>(0, cx - 1); ix <= std::min(dims_[0] - 1, cx + 1); ++ix)
        for (long iy = std::max<long>(0, cy - 1); iy <= std::min(dims_[1] - 1, cy + 1); ++iy)
          for (long iz = std::max<long>(0, cz - 1); iz <= std::min(dims_[2] - 1, cz + 1); ++iz) {
            const std::size_t c = static_cast<std::size_t>((ix * dims_[1] + iy) * dims_[2] + iz);
            for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
              const std::uint32_t j = cell_items_[k];
              if (j <= i) continue;
              const double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
              const double reach = radius[i] + radius[j] + skin_m;
              if (dx * dx + dy * dy + dz * dz < reach * reach) js.push_back(j);
            }
          }
      std::sort(js.begin() + static_cast<long>(before), js.end());
      counts.push_back(static_cast<std::uint32_t>(js.size() - before));
    }
  }
  std::size_t total = 0;
  for (const auto& v : bj) total += v.size();
  out.i.resize(total);
  out.j.resize(total);
  out.first.assign(n + 1, 0);
  std::size_t k = 0;
  for (std::size_t b = 0; b < nblocks; ++b) {
    std::size_t pos = 0;
    for (std::size_t q = 0; q < bcount[b].size(); ++q) {
      const std::size_t i = b * kBlock + q;
      for (std::uint32_t c = 0; c < bcount[b][q]; ++c, ++k, ++pos) {
        out.i[k] = static_cast<std::uint32_t>(i);
        out.j[k] = bj[b][pos];
      }
      out.first[i + 1] = static_cast<std::uint32_t>(k);
    }
  }
}

}  // namespace pfw
