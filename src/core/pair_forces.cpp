// Step 4 of Simulation::step (simulation.hpp): the particle-particle contacts.
//
// Each block of particles takes its pairs as i, in pair order, in three
// passes over batches of up to kBatch touching pairs:
//   1. test every listed pair for contact (a branch only where a contact
//      starts or ends, which is rare) and copy the touching ones' indices
//      and history into the batch;
//   2. the contact law on the whole batch: a loop with no stores outside the
//      batch and no taken branches, which the compiler vectorises (the
//      kernels' few branches become selects), computing several contacts
//      per instruction;
//   3. in pair order: i's side summed into its totals, j's side into the
//      pair's slot, the history back, the energies into the block's sums.
// The values are those of one contact at a time, bit for bit (the same
// operations on the same operands, no contraction: -ffp-contract=off), so
// runs are identical at any vector width and thread count (PairPass.*).
// What each vector width gains: docs/benchmarks.md (`pfwheel bench
// --contact-law`). The rolling law (EPSD) has
// conditional stores the compiler does not vectorise: with rolling
// resistance on, the loop runs one contact at a time, at the same bits.
#include <algorithm>
#include <cstdint>

#include "core/batch_energies.hpp"
#include "core/contact_law_isa.hpp"
#include "core/simulation.hpp"
#include "pfw/kernels/contact_law.hpp"

namespace pfw {

namespace {
constexpr std::size_t kPairBlockParticles = 256;  // fixed block size: the sums are thread-count independent
constexpr std::uint32_t kBatch = 64;              // touching pairs per batch

k::Vec3 periodic_unit(const Periodic& p) {
  return {p.axis == 0 ? 1.0 : 0.0, p.axis == 1 ? 1.0 : 0.0, p.axis == 2 ? 1.0 : 0.0};
}

// One batch's inputs and results, one array per quantity so that pass 2
// reads and writes them as vectors.
struct Batch {
  std::uint32_t n = 0;
  std::uint32_t pair[kBatch], i[kBatch], j[kBatch];
  k::ContactHistory hist[kBatch];
  k::RollingHistory roll[kBatch];
  double fx[kBatch], fy[kBatch], fz[kBatch];     // contact force on i
  double tx[kBatch], ty[kBatch], tz[kBatch];     // rolling torque on i
  double nfx[kBatch], nfy[kBatch], nfz[kBatch];  // normal x tangential force
  double li[kBatch], lj[kBatch];                 // lever arms
  BatchEnergies<kBatch> energy;
  double shift[kBatch];  // periodic: j's image is j + shift along the periodic axis
  double overlap_frac[kBatch];  // overlap over the smaller radius (the instability guard's)
};

struct ParticleArrays {  // read-only in this pass
  const double *x, *y, *z, *vx, *vy, *vz, *wx, *wy, *wz, *rad, *mass;
  const int* species;
  k::Vec3 periodic_axis;  // unit along the periodic axis (periodic runs only)
};

// Pass 2 (kPeriodic: j's nearest image, shifted by the batch's shift along
// the periodic axis). __restrict throughout: without it the compiler must assume that
// the batch may overlap the particle arrays and keeps the loop scalar. GCC 12
// needs it both on the wrappers' parameter and on the local reference here
// (PairPass.LoopIsVectorised reads the object code for packed square roots).
template <bool kRolling, bool kPeriodic>
PFW_INLINE void contact_law_loop(const ParticleArrays& p, const MaterialTable& mats, double dt, Batch& bt_ref) {
  Batch& __restrict bt = bt_ref;
  const double *__restrict x = p.x, *__restrict y = p.y, *__restrict z = p.z;
  const double *__restrict vx = p.vx, *__restrict vy = p.vy, *__restrict vz = p.vz;
  const double *__restrict wx = p.wx, *__restrict wy = p.wy, *__restrict wz = p.wz;
  const double *__restrict rad = p.rad, *__restrict mass = p.mass;
  const int* __restrict species = p.species;
  const std::uint32_t n = bt.n;
  for (std::uint32_t t = 0; t < n; ++t) {
    const std::uint32_t i = bt.i[t], j = bt.j[t];
    const double ri = rad[i], rj = rad[j];
    const k::Vec3 xj = kPeriodic ? k::Vec3{x[j], y[j], z[j]} + bt.shift[t] * p.periodic_axis : k::Vec3{x[j], y[j], z[j]};
    const k::ContactGeom g = k::sphere_sphere({x[i], y[i], z[i]}, ri, xj, rj);
    const k::Vec3 w_i{wx[i], wy[i], wz[i]};
    const k::Vec3 w_j{wx[j], wy[j], wz[j]};
    const double li = ri - 0.5 * g.overlap_m, lj = rj - 0.5 * g.overlap_m;  // lever arms
    // Velocity of i relative to j at the contact point.
    const k::Vec3 v_rel = k::Vec3{vx[i] - vx[j], vy[i] - vy[j], vz[i] - vz[j]} - k::cross(li * w_i + lj * w_j, g.normal);
    const double mi = mass[i], mj = mass[j];
    const k::ContactCoeffs c = mats.coeffs(species[i], species[j], ri * rj / (ri + rj), mi * mj / (mi + mj));
    const k::ContactOut o =
        k::contact_response(g, v_rel, w_i - w_j, c, bt.hist[t], kRolling ? &bt.roll[t] : nullptr, dt);
    const k::Vec3 nxf = k::cross(g.normal, o.force_tangential_n);
    bt.fx[t] = o.force_n.x; bt.fy[t] = o.force_n.y; bt.fz[t] = o.force_n.z;
    bt.tx[t] = o.rolling_torque_nm.x; bt.ty[t] = o.rolling_torque_nm.y; bt.tz[t] = o.rolling_torque_nm.z;
    bt.nfx[t] = nxf.x; bt.nfy[t] = nxf.y; bt.nfz[t] = nxf.z;
    bt.li[t] = li; bt.lj[t] = lj;
    bt.overlap_frac[t] = g.overlap_m / (ri < rj ? ri : rj);
    bt.energy.store(t, o);
  }
}

// The same loop compiled three ways: one contact at a time, with the
// build's baseline vectors (SSE2 on x86-64: 2 contacts per instruction) and,
// on x86 CPUs that have them, AVX2 (4). The kernels are inlined into each.
template <bool kRolling, bool kPeriodic>
__attribute__((optimize("no-tree-loop-vectorize"))) void law_scalar(const ParticleArrays& p, const MaterialTable& mats,
                                                                    double dt, Batch& __restrict bt) {
  contact_law_loop<kRolling, kPeriodic>(p, mats, dt, bt);
}
template <bool kRolling, bool kPeriodic>
void law_baseline(const ParticleArrays& p, const MaterialTable& mats, double dt, Batch& __restrict bt) {
  contact_law_loop<kRolling, kPeriodic>(p, mats, dt, bt);
}
#if PFW_HAVE_AVX2_PATH
template <bool kRolling, bool kPeriodic>
__attribute__((target("avx2"))) void law_avx2(const ParticleArrays& p, const MaterialTable& mats, double dt,
                                              Batch& __restrict bt) {
  contact_law_loop<kRolling, kPeriodic>(p, mats, dt, bt);
}
#endif

using LawFn = void (*)(const ParticleArrays&, const MaterialTable&, double, Batch& __restrict);

template <bool kRolling, bool kPeriodic>
LawFn law_for(ContactLawVectors v) {
  switch (contact_law_isa_for(v)) {
    case ContactLawIsa::scalar: return &law_scalar<kRolling, kPeriodic>;
    case ContactLawIsa::baseline: return &law_baseline<kRolling, kPeriodic>;
    case ContactLawIsa::avx2: break;
  }
#if PFW_HAVE_AVX2_PATH
  return &law_avx2<kRolling, kPeriodic>;
#else
  return &law_baseline<kRolling, kPeriodic>;  // not reached: no AVX2 copy, contact_law_isa_for never says avx2
#endif
}
template <bool kRolling>
LawFn law_for(ContactLawVectors v, bool periodic) {
  return periodic ? law_for<kRolling, true>(v) : law_for<kRolling, false>(v);
}
}  // namespace

const char* Simulation::contact_law_isa() const {
  switch (contact_law_isa_for(p_.contact_law_vectors)) {
    case ContactLawIsa::scalar: return "scalar";
    case ContactLawIsa::baseline: return "baseline";
    case ContactLawIsa::avx2: break;
  }
  return "avx2";
}

void Simulation::pair_forces() {
  const Particles& q = parts_;
  const std::size_t n = q.size();
  // Blocks of whole particles: all pairs of a particle as i fall in one
  // block, so its side of each contact is summed here, in pair order, and
  // only j's side is left in the pair's slot for the particle pass.
  const std::size_t nb = block_count(n, kPairBlockParticles);
  pair_block_sums_.assign(nb, Sums{});
  pair_sum_force_.resize(n);
  pair_sum_torque_.resize(n);
  const double dt = p_.step_s;
  const ParticleArrays pa{q.x_m.data(),      q.y_m.data(),      q.z_m.data(),      q.vx_mps.data(),
                          q.vy_mps.data(),   q.vz_mps.data(),   q.wx_radps.data(), q.wy_radps.data(),
                          q.wz_radps.data(), q.radius_m.data(), q.mass_kg.data(),  q.species.data(),
                          periodic_unit(p_.periodic)};
  // Raw pointers: the loops store into the history and force arrays, and
  // through the vectors the compiler would reload every base pointer after
  // each store.
  const double *__restrict x = pa.x, *__restrict y = pa.y, *__restrict z = pa.z, *__restrict rad = pa.rad;
  const std::uint32_t *__restrict first = pairs_.first.data(), *__restrict pj = pairs_.j.data(),
                                  *__restrict jslot = jslot_.data();
  std::uint8_t* __restrict touch = pair_touch_.data();
  k::ContactHistory* __restrict hist = pair_hist_.data();
  k::RollingHistory* __restrict roll = rolling_ ? pair_roll_.data() : nullptr;
  PairForce* __restrict jside = jside_.data();
  k::Vec3 *__restrict sum_f = pair_sum_force_.data(), *__restrict sum_t = pair_sum_torque_.data();
  const MaterialTable& mats = mats_;
  const Periodic per = p_.periodic;
  const LawFn law = roll ? law_for<true>(p_.contact_law_vectors, per.on())
                         : law_for<false>(p_.contact_law_vectors, per.on());
  pair_balance_.run(nb, n >= kParallelMinParticles, [&](std::size_t b) {
    Batch bt;
    Sums s;
    // Passes 2 and 3 on the batch collected so far.
    const auto flush = [&]() {
      law(pa, mats, dt, bt);
      for (std::uint32_t t = 0; t < bt.n; ++t) {
        const std::uint32_t kk = bt.pair[t], i = bt.i[t];
        const k::Vec3 f{bt.fx[t], bt.fy[t], bt.fz[t]}, nxf{bt.nfx[t], bt.nfy[t], bt.nfz[t]};
        const k::Vec3 rolling{bt.tx[t], bt.ty[t], bt.tz[t]};
        sum_f[i] += f;
        sum_t[i] += -bt.li[t] * nxf + rolling;
        jside[jslot[kk]] = PairForce{f, -bt.lj[t] * nxf - rolling};
        hist[kk] = bt.hist[t];
        if (roll) roll[kk] = bt.roll[t];
        s.add(bt.energy.contact(t));
        s.overlap(bt.overlap_frac[t]);
      }
      bt.n = 0;
    };
    const std::size_t i1 = std::min(n, (b + 1) * kPairBlockParticles);
    for (std::size_t i = b * kPairBlockParticles; i < i1; ++i) {  // pass 1
      sum_f[i] = k::Vec3{};
      sum_t[i] = k::Vec3{};
      const double xi = x[i], yi = y[i], zi = z[i], ri = rad[i];
      for (std::uint32_t kk = first[i]; kk < first[i + 1]; ++kk) {
        const std::uint32_t j = pj[kk];
        double d[3] = {xi - x[j], yi - y[j], zi - z[j]};
        double shift = 0.0;  // periodic: j's nearest image is j + shift along the axis
        if (per.on()) {
          shift = per.image(d[per.axis]);
          d[per.axis] -= shift;
        }
        const double rs = ri + rad[j];
        const double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        const bool now = k::spheres_touch(d2, rs);  // the test of k::sphere_sphere
        if (now != static_cast<bool>(touch[kk])) {    // a contact starts or ends
          touch[kk] = now;
          if (now) {  // a new contact starts from zero history
            hist[kk] = k::ContactHistory{};
            if (roll) roll[kk] = k::RollingHistory{};
          } else {    // one that ended forgets its force
            jside[jslot[kk]] = PairForce{};
          }
        }
        // Written always, kept only if touching: no branch to mispredict.
        bt.pair[bt.n] = kk;
        bt.i[bt.n] = static_cast<std::uint32_t>(i);
        bt.j[bt.n] = j;
        bt.shift[bt.n] = shift;
        bt.hist[bt.n] = hist[kk];
        if (roll) bt.roll[bt.n] = roll[kk];
        bt.n += now;
        if (bt.n == kBatch) flush();
      }
    }
    flush();
    pair_block_sums_[b] = s;
  });
}

}  // namespace pfw
