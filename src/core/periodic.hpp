#pragma once
// Periodic boundaries along one coordinate axis (as LAMMPS's periodic box):
// the slab [min_m, min_m + length_m) repeats along `axis` (0, 1, 2: x, y, z).
// Particles are wrapped back into the slab at every neighbour build (between
// builds they may stray up to their skin outside it), and a pair's distance
// is that of its nearest images: exact while no contact reaches across half
// a period, which the period's minimum (3 neighbour cells) guarantees.
#include <cmath>

namespace pfw {

struct Periodic {
  int axis = -1;  // -1: none
  double min_m = 0.0, length_m = 0.0;

  bool on() const { return axis >= 0; }
  // The coordinate c brought into [min_m, min_m + length_m).
  double wrap(double c) const {
    const double u = c - min_m;
    double w = u - length_m * std::floor(u / length_m);
    if (w >= length_m) w = 0.0;  // round-off of a u just below a multiple of the period
    return min_m + w;
  }
  // The shift that takes a coordinate difference d = c_i - c_j to its
  // nearest image: d - image(d) is in [-length/2, length/2].
  double image(double d) const { return length_m * std::nearbyint(d / length_m); }
};

}  // namespace pfw
