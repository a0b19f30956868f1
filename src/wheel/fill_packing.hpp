#pragma once
// A random close-ish packing of equal spheres inside the carcass's section,
// for fills the fill lattice cannot place (a reduced wheel of large spheres in
// a carcass sized to its fill: the lattice loses a layer at every wall).
// Centres are drawn uniformly inside the region (seeded), then overlaps are
// relaxed geometrically: each sweep moves the two spheres of every
// overlapping pair apart by half their overlap (Jacobi: all pairs from the
// same positions, so the result does not depend on the order of the pairs)
// and puts every centre back inside the region, until no two spheres are
// closer than 2 r + gap_fraction r (the relaxation aims at 2 r (1 + gap_fraction)). A geometric method, not dynamics: the
// spheres' physics starts at the first DEM step, from rest in the rim frame.
// The same seed gives the same packing on any machine (serial, fixed order).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "pfw/kernels/vec3.hpp"

namespace pfw::wheel {

// The region in the wheel's reference frame (axle z through the origin): in
// the (radius, z) half-plane, inside the circle of arc_radius_m about
// (centre_radius_m, 0) and outside the rim's cylinder, each by the sphere's
// radius plus wall_margin_m (room for the meshes' flat faces inside the
// circle they approximate).
struct PackRegion {
  double rim_radius_m = 0, centre_radius_m = 0, arc_radius_m = 0, wall_margin_m = 0;
};

struct RandomPack {
  std::vector<k::Vec3> centres_m;
  int sweeps = 0;                  // relaxation sweeps done
  double min_gap_fraction = 0;     // the closest pair's gap, (d - 2 r) / r
};

// Throws std::invalid_argument when n spheres of radius_m do not fit: the
// region has no room for a centre, or the overlaps remain after max_sweeps
// or stop shrinking (the pack has jammed: the container's walls lower the
// densest random packing, the more the larger the spheres).
RandomPack random_pack(const PackRegion& region, std::size_t n, double radius_m, std::uint64_t seed,
                       double gap_fraction = 0.005, int max_sweeps = 20000);

}  // namespace pfw::wheel
