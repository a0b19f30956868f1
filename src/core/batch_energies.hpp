#pragma once
// The energies of a batch of contacts on their way through a batched
// contact-law loop (the pairs, pair_forces.cpp; the walls, particle_pass.cpp):
// one array per quantity, so that the loop stores them as vectors, and each
// contact's back as a k::ContactOut for the block's sums.
#include <cstddef>

#include "pfw/kernels/contact_law.hpp"

namespace pfw {

template <std::size_t N>
struct BatchEnergies {
  double el_n[N], el_t[N], el_r[N];
  double di_n[N], di_t[N], di_f[N], di_r[N], w_st[N];

  PFW_INLINE void store(std::size_t c, const k::ContactOut& o) {
    el_n[c] = o.elastic_normal_j; el_t[c] = o.elastic_tangential_j; el_r[c] = o.elastic_rolling_j;
    di_n[c] = o.dissipated_normal_j; di_t[c] = o.dissipated_tangential_damping_j;
    di_f[c] = o.dissipated_friction_j; di_r[c] = o.dissipated_rolling_j;
    w_st[c] = o.stiffness_work_j;
  }
  // Contact c's energies (its forces left zero).
  k::ContactOut contact(std::size_t c) const {
    k::ContactOut o;
    o.elastic_normal_j = el_n[c]; o.elastic_tangential_j = el_t[c]; o.elastic_rolling_j = el_r[c];
    o.dissipated_normal_j = di_n[c]; o.dissipated_tangential_damping_j = di_t[c];
    o.dissipated_friction_j = di_f[c]; o.dissipated_rolling_j = di_r[c];
    o.stiffness_work_j = w_st[c];
    return o;
  }
};

}  // namespace pfw
