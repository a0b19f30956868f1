#include "wheel/fill_packing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common/format.hpp"
#include "core/splitmix64.hpp"

namespace pfw::wheel {
namespace {

// The nearest point of the region's centre space to p, in the (radius, z)
// half-plane at p's angle: the space {radius >= rim_min} inside the circle
// of radius disc about (rc, 0) is convex there, so the disc's projection
// followed by the rim's (onto their corner where needed) is the nearest.
k::Vec3 project(k::Vec3 p, double rim_min, double rc, double disc) {
  double rho = std::hypot(p.x, p.y), z = p.z;
  const double cx = p.x / rho, cy = p.y / rho;  // rho > 0: the centres never reach the axle (rim_min > 0)
  const double dr = rho - rc, d = std::hypot(dr, z);
  if (d > disc) { rho = rc + dr * disc / d; z *= disc / d; }
  if (rho < rim_min) {
    rho = rim_min;
    const double zmax = std::sqrt(std::max(0.0, disc * disc - (rim_min - rc) * (rim_min - rc)));
    z = std::clamp(z, -zmax, zmax);
  }
  return {rho * cx, rho * cy, z};
}

}  // namespace

RandomPack random_pack(const PackRegion& region, std::size_t n, double radius_m, std::uint64_t seed,
                       double gap_fraction, int max_sweeps) {
  const double r_gap = radius_m * (1.0 + gap_fraction);
  const double clear = r_gap + region.wall_margin_m;  // centre to wall
  const double rim_min = region.rim_radius_m + clear, rc = region.centre_radius_m;
  const double disc = region.arc_radius_m - clear;
  if (!(disc > 0.0) || !(rc + disc > rim_min))
    throw std::invalid_argument("no room for a sphere of radius " + format_number(radius_m) +
                                " m between the rim and the carcass");
  const double reach = 2.0 * r_gap;  // closest allowed centre distance
  RandomPack out;
  auto& x = out.centres_m;
  x.reserve(n);
  SplitMix64 rng{seed ^ 0x5eed'f111'7a0cULL};
  const double box = rc + disc, zbox = disc;
  while (x.size() < n) {  // rejection sampling: the region is a fair part of its box
    const k::Vec3 p{rng.uniform(-box, box), rng.uniform(-box, box), rng.uniform(-zbox, zbox)};
    const double rho = std::hypot(p.x, p.y);
    if (rho >= rim_min && std::hypot(rho - rc, p.z) <= disc) x.push_back(p);
  }
  // A cell grid of width `reach` over the box: overlapping pairs lie in the
  // same or adjacent cells.
  const long nx = static_cast<long>(std::ceil(2.0 * box / reach)) + 1, nz = static_cast<long>(std::ceil(2.0 * zbox / reach)) + 1;
  const auto cell_of = [&](k::Vec3 p) {
    const long i = std::clamp(static_cast<long>((p.x + box) / reach), 0L, nx - 1);
    const long j = std::clamp(static_cast<long>((p.y + box) / reach), 0L, nx - 1);
    const long kz = std::clamp(static_cast<long>((p.z + zbox) / reach), 0L, nz - 1);
    return (kz * nx + j) * nx + i;
  };
  const std::size_t cells = static_cast<std::size_t>(nx * nx * nz);
  std::vector<std::size_t> start(cells + 1), items(n), cell(n);
  std::vector<k::Vec3> move(n);
  double worst = 0.0, best_before = HUGE_VAL, best_in_window = HUGE_VAL;
  constexpr int kStallSweeps = 1000;
  for (int sweep = 0; sweep < max_sweeps; ++sweep) {
    std::fill(start.begin(), start.end(), 0);
    for (std::size_t i = 0; i < n; ++i) ++start[(cell[i] = static_cast<std::size_t>(cell_of(x[i]))) + 1];
    for (std::size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
    {
      std::vector<std::size_t> fill(start.begin(), start.end() - 1);
      for (std::size_t i = 0; i < n; ++i) items[fill[cell[i]]++] = i;
    }
    std::fill(move.begin(), move.end(), k::Vec3{});
    worst = 0.0;
    double closest = 2.0 * reach;
    for (std::size_t i = 0; i < n; ++i) {
      const long c = static_cast<long>(cell[i]);
      const long ci = c % nx, cj = (c / nx) % nx, ck = c / (nx * nx);
      for (long dk = -1; dk <= 1; ++dk)
        for (long dj = -1; dj <= 1; ++dj)
          for (long di = -1; di <= 1; ++di) {
            const long a = ci + di, b = cj + dj, kk = ck + dk;
            if (a < 0 || b < 0 || kk < 0 || a >= nx || b >= nx || kk >= nz) continue;
            const auto q = static_cast<std::size_t>((kk * nx + b) * nx + a);
            for (std::size_t s = start[q]; s < start[q + 1]; ++s) {
              const std::size_t j = items[s];
              if (j <= i) continue;
              const k::Vec3 dx = x[i] - x[j];
              const double d = k::norm(dx);
              closest = std::min(closest, d);
              if (d >= reach) continue;
              const double overlap = reach - d;
              worst = std::max(worst, overlap);
              // Coincident centres (probability zero, but possible): part them along the axle.
              const k::Vec3 u = d > 1e-12 * radius_m ? (1.0 / d) * dx : k::Vec3{0, 0, 1};
              move[i] += (0.5 * overlap) * u;
              move[j] -= (0.5 * overlap) * u;
            }
          }
    }
    out.sweeps = sweep;
    out.min_gap_fraction = (closest - 2.0 * radius_m) / radius_m;
    // Done once no two spheres overlap by more than the gap at the padded
    // radius: every pair is then at least 2 r + gap r apart (no contact).
    if (worst <= gap_fraction * radius_m) return out;
    // A pack at its jamming density stops improving: give up once the least
    // worst overlap of kStallSweeps sweeps is not a tenth below the last
    // window's.
    best_in_window = std::min(best_in_window, worst);
    if ((sweep + 1) % kStallSweeps == 0) {
      if (best_in_window > 0.9 * best_before) break;
      best_before = best_in_window;
      best_in_window = HUGE_VAL;
    }
    for (std::size_t i = 0; i < n; ++i) x[i] = project(x[i] + move[i], rim_min, rc, disc);
  }
  throw std::invalid_argument("after " + std::to_string(out.sweeps + 1) + " relaxation sweeps two of the " +
                              std::to_string(n) + " spheres of radius " + format_number(radius_m) +
                              " m still overlap by " + format_number(worst / radius_m) +
                              " of the radius, and the overlaps had stopped shrinking or the sweeps ran out: the "
                              "carcass does not hold them");
}

}  // namespace pfw::wheel
