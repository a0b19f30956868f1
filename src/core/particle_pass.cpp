// Step 5 of Simulation::step (simulation.hpp): each particle's forces summed
// (gravity, its contacts as i and as j, its wall contacts) and its second
// half kick.
//
// The wall contacts go through the contact law in batches, as the pairs do
// (pair_forces.cpp), in three passes over each block's particles:
//   1. per particle in order: the forces of gravity and the pairs; for one
//      at a wall, its contacts' geometry, relative velocities and history
//      into the batch (a particle away from the walls, most of them, is
//      finished at once);
//   2. the contact law on the whole batch, in a loop the compiler
//      vectorises;
//   3. per queued particle in order, its contacts in order: the forces and
//      torques onto it, the loads onto the walls, the energies into the
//      block's sums, the history back into its slots; then its kick.
// Each value is that of one contact at a time, bit for bit: the same
// operations on the same operands, summed in the same order (WallPass.*).
#include <algorithm>
#include <cstdint>

#include "core/batch_energies.hpp"
#include "core/contact_law_isa.hpp"
#include "core/scratch_array.hpp"
#include "core/simulation.hpp"
#include "pfw/kernels/contact_law.hpp"
#include "pfw/kernels/integrator.hpp"

namespace pfw {

namespace {
constexpr std::size_t kParticleBlock = 256;     // fixed block size: reductions in block order are thread-count independent
constexpr std::size_t kWallPrefetchAhead = 8;   // particles
}  // namespace

// One batch of wall contacts: the law's inputs and results, one array per
// quantity so that pass 2 reads and writes them as vectors, and what pass 3
// needs to put each result where it goes.
struct WallContactBatch {
  static constexpr int kContacts = 64;
  int n = 0;   // contacts queued
  int np = 0;  // particles queued (each with at least one contact), in order
  // Per queued particle: its slot index, its contacts' count, and its force
  // and torque before the walls.
  std::uint32_t particle[kContacts];
  int contacts[kContacts];
  // (ScratchArray: left unset until written; the kernels' structs would zero
  // themselves, some 10 KB of stores per block of particles.)
  ScratchArray<k::Vec3, kContacts> f, t;
  // Per contact, the law's inputs.
  double nx[kContacts], ny[kContacts], nz[kContacts], overlap[kContacts];
  double vx[kContacts], vy[kContacts], vz[kContacts];  // velocity of the sphere relative to the wall at the contact
  double wx[kContacts], wy[kContacts], wz[kContacts];  // angular velocity of the sphere less the wall's
  double r_eff[kContacts], m_eff[kContacts];
  int species[kContacts], material[kContacts];
  k::ContactHistory hist[kContacts];
  k::RollingHistory roll[kContacts];
  // Per contact, the law's results.
  double fx[kContacts], fy[kContacts], fz[kContacts];     // contact force on the sphere
  double nfx[kContacts], nfy[kContacts], nfz[kContacts];  // normal x tangential force
  double tx[kContacts], ty[kContacts], tz[kContacts];     // rolling torque on the sphere
  BatchEnergies<kContacts> energy;
  // Per contact, for pass 3.
  int wall[kContacts], element[kContacts];
  double lever[kContacts];
  ScratchArray<k::Vec3, kContacts> point, v_wall;  // the contact point; the wall's velocity under the sphere
  std::array<double, 3> weights[kContacts];     // a deformable mesh's barycentric weights
};

namespace {
// Pass 2. __restrict: without it the compiler must assume that the batch
// overlaps the material table and keeps the loop scalar.
template <bool kRolling>
PFW_INLINE void wall_law_loop(const MaterialTable& mats, double dt, WallContactBatch& bt_ref) {
  WallContactBatch& __restrict bt = bt_ref;
  const int n = bt.n;
  for (int c = 0; c < n; ++c) {
    k::ContactGeom g;
    g.overlap_m = bt.overlap[c];
    g.normal = {bt.nx[c], bt.ny[c], bt.nz[c]};
    const k::ContactCoeffs cf = mats.coeffs(bt.species[c], bt.material[c], bt.r_eff[c], bt.m_eff[c]);
    const k::ContactOut o = k::contact_response(g, {bt.vx[c], bt.vy[c], bt.vz[c]}, {bt.wx[c], bt.wy[c], bt.wz[c]}, cf,
                                                bt.hist[c], kRolling ? &bt.roll[c] : nullptr, dt);
    const k::Vec3 nxf = k::cross(g.normal, o.force_tangential_n);
    bt.fx[c] = o.force_n.x; bt.fy[c] = o.force_n.y; bt.fz[c] = o.force_n.z;
    bt.nfx[c] = nxf.x; bt.nfy[c] = nxf.y; bt.nfz[c] = nxf.z;
    bt.tx[c] = o.rolling_torque_nm.x; bt.ty[c] = o.rolling_torque_nm.y; bt.tz[c] = o.rolling_torque_nm.z;
    bt.energy.store(c, o);
  }
}

// The loop's three copies (contact_law_isa.hpp).
template <bool kRolling>
__attribute__((optimize("no-tree-loop-vectorize"))) void wall_law_scalar(const MaterialTable& mats, double dt,
                                                                         WallContactBatch& __restrict bt) {
  wall_law_loop<kRolling>(mats, dt, bt);
}
template <bool kRolling>
void wall_law_baseline(const MaterialTable& mats, double dt, WallContactBatch& __restrict bt) {
  wall_law_loop<kRolling>(mats, dt, bt);
}
#if PFW_HAVE_AVX2_PATH
template <bool kRolling>
__attribute__((target("avx2"))) void wall_law_avx2(const MaterialTable& mats, double dt,
                                                   WallContactBatch& __restrict bt) {
  wall_law_loop<kRolling>(mats, dt, bt);
}
#endif

template <bool kRolling>
WallLawFn wall_law_for(ContactLawVectors v) {
  switch (contact_law_isa_for(v)) {
    case ContactLawIsa::scalar: return &wall_law_scalar<kRolling>;
    case ContactLawIsa::baseline: return &wall_law_baseline<kRolling>;
    case ContactLawIsa::avx2: break;
  }
#if PFW_HAVE_AVX2_PATH
  return &wall_law_avx2<kRolling>;
#else
  return &wall_law_baseline<kRolling>;  // not reached: no AVX2 copy, contact_law_isa_for never says avx2
#endif
}
}  // namespace

// The particle's force and torque, and its second half kick (inlined: a
// call per particle cost 2 % of a small drop).
PFW_INLINE void Simulation::store_and_kick(std::size_t i, k::Vec3 f, k::Vec3 t, bool kick) {
  Particles& q = parts_;
  q.fx_n[i] = f.x; q.fy_n[i] = f.y; q.fz_n[i] = f.z;
  q.tx_nm[i] = t.x; q.ty_nm[i] = t.y; q.tz_nm[i] = t.z;
  if (!kick) return;
  const double dt = p_.step_s, im = q.inv_mass_per_kg[i], ii = q.inv_inertia_per_kg_m2[i];
  q.vx_mps[i] = k::half_kick(q.vx_mps[i], f.x * im, dt);
  q.vy_mps[i] = k::half_kick(q.vy_mps[i], f.y * im, dt);
  q.vz_mps[i] = k::half_kick(q.vz_mps[i], f.z * im, dt);
  q.wx_radps[i] = k::half_kick(q.wx_radps[i], t.x * ii, dt);
  q.wy_radps[i] = k::half_kick(q.wy_radps[i], t.y * ii, dt);
  q.wz_radps[i] = k::half_kick(q.wz_radps[i], t.z * ii, dt);
}

void Simulation::particle_pass(bool kick) {
  Particles& q = parts_;
  const std::size_t n = q.size();
  const std::size_t nb = block_count(n, kParticleBlock);
  const std::size_t nw = walls_.size();
  part_block_sums_.assign(nb, Sums{});
  part_block_loads_.assign(nb * nw, WallLoad{});
  part_block_mesh_forces_.resize(nb);
  for (Wall& w : walls_) w.update_triangle_planes();
  const k::Vec3 grav = p_.gravity_mps2;
  const WallLawFn law = rolling_ ? wall_law_for<true>(p_.contact_law_vectors) : wall_law_for<false>(p_.contact_law_vectors);
  part_balance_.run(nb, n >= kParallelMinParticles, [&](std::size_t b) {
    Sums s;
    WallLoad* loads = part_block_loads_.data() + b * nw;
    std::vector<MeshForce>& mesh_forces = part_block_mesh_forces_[b];
    mesh_forces.clear();
    WallContactBatch bt;
    const std::size_t i1 = std::min(n, (b + 1) * kParticleBlock);
    for (std::size_t i = b * kParticleBlock; i < i1; ++i) {
      // The wall history of the few particles at a wall is scattered through
      // a large array: ask for it a few particles ahead, within this block
      // (the next block's flags may be written by another thread meanwhile:
      // a data race, if a harmless one, that ThreadSanitizer reported).
      if (i + kWallPrefetchAhead < i1 && wall_slots_used_[i + kWallPrefetchAhead]) {
        const char* ahead = reinterpret_cast<const char*>(wall_slots_.data() + (i + kWallPrefetchAhead) * kWallSlots);
        __builtin_prefetch(ahead);
        __builtin_prefetch(ahead + 64);
      }
      const double m = q.mass_kg[i];
      k::Vec3 f = m * grav + k::Vec3{q.ext_fx_n[i], q.ext_fy_n[i], q.ext_fz_n[i]}, t{};
      // Its contacts as i (summed by the pair pass), then as j in ascending
      // pair order (the pairs that do not touch hold zeros: adding them
      // leaves every bit as it was, and a test would cost more).
      f += pair_sum_force_[i];
      t += pair_sum_torque_[i];
      for (std::uint32_t e = jfirst_[i]; e < jfirst_[i + 1]; ++e) {
        f -= jside_[e].force_on_i_n;
        t += jside_[e].torque_on_j_nm;
      }
      if (bt.n > WallContactBatch::kContacts - kWallSlots) finish_wall_contacts(law, bt, s, loads, mesh_forces, kick);
      if (nw == 0 || !queue_wall_contacts(i, f, t, bt)) store_and_kick(i, f, t, kick);
    }
    finish_wall_contacts(law, bt, s, loads, mesh_forces, kick);
    part_block_sums_[b] = s;
  });
}

// Pass 1 for particle i with its force f and torque t so far: queues its
// wall contacts, if it has any (false: none, and its ended contacts are
// forgotten). The batch has room for kWallSlots more.
bool Simulation::queue_wall_contacts(std::size_t i, k::Vec3 f, k::Vec3 t, WallContactBatch& bt) {
  const Particles& q = parts_;
  const double m = q.mass_kg[i], r = q.radius_m[i];
  const k::Vec3 p{q.x_m[i], q.y_m[i], q.z_m[i]};
  WallSlot* slots = wall_slots_.data() + i * kWallSlots;
  std::uint8_t& used = wall_slots_used_[i];  // a byte per particle: the slots are only read where used
  int nh = 0;
  ScratchArray<WallHit, kWallSlots> hits;
  if (may_touch_a_wall(walls_, mesh_cand_, i, p, r))  // few particles
    nh = find_wall_contacts(walls_, mesh_cand_, i, p, r, hits.data(), kWallSlots);
  if (nh == 0) {
    for (int h = 0; h < used; ++h) slots[h] = WallSlot{};  // forget the contacts that ended
    used = 0;
    return false;
  }
  const k::Vec3 v{q.vx_mps[i], q.vy_mps[i], q.vz_mps[i]};
  const k::Vec3 w{q.wx_radps[i], q.wy_radps[i], q.wz_radps[i]};
  bt.particle[bt.np] = static_cast<std::uint32_t>(i);
  bt.contacts[bt.np] = nh;
  bt.f[bt.np] = f;
  bt.t[bt.np] = t;
  ++bt.np;
  for (int h = 0; h < nh; ++h) {
    const WallHit& hit = hits[h];
    const int c = bt.n++;
    bt.hist[c] = k::ContactHistory{};
    bt.roll[c] = k::RollingHistory{};
    for (int o = 0; o < used; ++o)
      if (slots[o].wall == hit.wall && slots[o].element == hit.element) {
        bt.hist[c] = slots[o].history;
        bt.roll[c] = slots[o].rolling;
        break;
      }
    const Wall& wall = walls_[static_cast<std::size_t>(hit.wall)];
    const double lever = r - 0.5 * hit.geom.overlap_m;
    // The wall's own surface point under the sphere moves the contact: a
    // deformable mesh knows its velocity only on its surface (barycentric),
    // and a rigid wall's field, taken there too, gives the same number.
    const k::Vec3 on_wall = p - (r - hit.geom.overlap_m) * hit.geom.normal;
    std::array<double, 3> wgt{};
    double m_eff = m;  // against an infinitely heavy wall
    if (wall.deformable) {
      const auto& tri = wall.triangles[static_cast<std::size_t>(hit.element)];
      wgt = barycentric_weights(on_wall, wall.vertices_m[static_cast<std::size_t>(tri[0])],
                                wall.vertices_m[static_cast<std::size_t>(tri[1])],
                                wall.vertices_m[static_cast<std::size_t>(tri[2])]);
      if (!wall.vertex_inverse_mass_per_kg.empty()) {
        double inv_point = 0.0;  // 1 / (the mesh point's apparent mass)
        for (int k = 0; k < 3; ++k)
          inv_point += wgt[static_cast<std::size_t>(k)] * wgt[static_cast<std::size_t>(k)] *
                       wall.vertex_inverse_mass_per_kg[static_cast<std::size_t>(tri[static_cast<std::size_t>(k)])];
        m_eff = m / (1.0 + m * inv_point);
      }
    }
    const k::Vec3 v_wall = wall.deformable ? wall.velocity_at_weights(hit.element, wgt) : wall.velocity_at(on_wall, hit.element);
    const k::Vec3 v_rel = v - v_wall - lever * k::cross(w, hit.geom.normal);
    const k::Vec3 w_rel = w - wall.motion.angular_velocity();
    bt.nx[c] = hit.geom.normal.x; bt.ny[c] = hit.geom.normal.y; bt.nz[c] = hit.geom.normal.z;
    bt.overlap[c] = hit.geom.overlap_m;
    bt.vx[c] = v_rel.x; bt.vy[c] = v_rel.y; bt.vz[c] = v_rel.z;
    bt.wx[c] = w_rel.x; bt.wy[c] = w_rel.y; bt.wz[c] = w_rel.z;
    bt.r_eff[c] = r;
    bt.m_eff[c] = m_eff;
    bt.species[c] = q.species[i];
    bt.material[c] = wall.material;
    bt.wall[c] = hit.wall;
    bt.element[c] = hit.element;
    bt.lever[c] = lever;
    bt.point[c] = k::contact_point(p, r, hit.geom);
    bt.v_wall[c] = v_wall;
    bt.weights[c] = wgt;
  }
  return true;
}

// Passes 2 and 3 on the batch queued so far; empties it.
void Simulation::finish_wall_contacts(WallLawFn law, WallContactBatch& bt, Sums& s, WallLoad* loads,
                                      std::vector<MeshForce>& mesh_forces, bool kick) {
  if (bt.np == 0) return;
  const double dt = p_.step_s;
  law(mats_, dt, bt);
  int c = 0;
  for (int pi = 0; pi < bt.np; ++pi) {
    const std::size_t i = bt.particle[pi];
    const double r = parts_.radius_m[i];
    k::Vec3 f = bt.f[pi], t = bt.t[pi];
    WallSlot* slots = wall_slots_.data() + i * kWallSlots;
    std::uint8_t& used = wall_slots_used_[i];
    const int nh = bt.contacts[pi];
    for (int h = 0; h < nh; ++h, ++c) {
      const Wall& wall = walls_[static_cast<std::size_t>(bt.wall[c])];
      const k::Vec3 force{bt.fx[c], bt.fy[c], bt.fz[c]}, nxf{bt.nfx[c], bt.nfy[c], bt.nfz[c]};
      const k::Vec3 rolling{bt.tx[c], bt.ty[c], bt.tz[c]};
      s.overlap(bt.overlap[c] / r);
      f += force;
      t += -bt.lever[c] * nxf + rolling;
      WallLoad& L = loads[bt.wall[c]];
      const k::Vec3 rel = bt.point[c] - wall.motion.axis_point_m;
      const k::Vec3 tw = k::cross(rel, -force) - rolling;
      L.force_n[0] -= force.x; L.force_n[1] -= force.y; L.force_n[2] -= force.z;
      L.torque_nm[0] += tw.x; L.torque_nm[1] += tw.y; L.torque_nm[2] += tw.z;
      s.add(bt.energy.contact(c));
      s.work_walls += k::dot(force, bt.v_wall[c]) * dt + k::dot(rolling, wall.motion.angular_velocity()) * dt;
      if (wall.deformable)  // the force goes back to the triangle's vertices
        mesh_forces.push_back(MeshForce{static_cast<std::uint32_t>(bt.wall[c]), static_cast<std::uint32_t>(bt.element[c]),
                                        bt.weights[c], -1.0 * force});
      WallSlot next;
      next.wall = bt.wall[c];
      next.element = bt.element[c];
      next.history = bt.hist[c];
      next.rolling = bt.roll[c];
      slots[h] = next;
    }
    for (int h = nh; h < used; ++h) slots[h] = WallSlot{};  // the contacts that ended
    used = static_cast<std::uint8_t>(nh);
    store_and_kick(i, f, t, kick);
  }
  bt.n = 0;
  bt.np = 0;
}

}  // namespace pfw
