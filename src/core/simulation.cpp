#include "core/simulation.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "pfw/kernels/integrator.hpp"

namespace pfw {

namespace {
constexpr std::size_t kParallelMin = Simulation::kParallelMinParticles;
// The instability guard's bound on a contact's overlap between spheres, over
// the smaller radius: a whole radius, the smaller sphere's centre at the
// other's surface, where no contact law means anything and the spheres are
// passing through each other. Hertz's law is a small-strain model, and runs
// far short of this bound can already be outside it: configs/drum_small.yaml
// (the softened PP at 131 rpm) peaks at 7.9 %, the reduced wheel's large
// spheres in the small drop at 43 % (summary.json's peak_overlap_fraction
// reports it for every run; docs/reliability.md).
constexpr double kMaxOverlapFraction = 1.0;

// Whether two walls share their motion, so one reference frame serves both.
// Driven walls are compared by their whole current state: the wheel gives
// the rim and the carcass the same pose, set together every step.
bool same_motion(const RigidRotation& a, const RigidRotation& b) {
  if (a.driven != b.driven) return false;
  if (!a.driven && (a.rate_radps != b.rate_radps || a.start_s != b.start_s)) return false;
  if (a.driven && a.omega_radps != b.omega_radps) return false;
  if (a.driven)
    return k::norm2(a.axis - b.axis) == 0.0 && k::norm2(a.axis_point_m - b.axis_point_m) == 0.0 &&
           k::norm2(a.axis_point0_m - b.axis_point0_m) == 0.0 && a.angle_rad == b.angle_rad &&
           k::norm2(a.velocity_mps - b.velocity_mps) == 0.0;
  if (a.rate_radps == 0.0) return true;
  // Same axis line: parallel directions and b's point on a's axis.
  const k::Vec3 rel = b.axis_point0_m - a.axis_point0_m;
  return k::norm(k::cross(a.axis, b.axis)) < 1e-12 && k::dot(a.axis, b.axis) > 0.0 &&
         k::norm(k::cross(rel, a.axis)) < 1e-12;
}
}  // namespace

Simulation::Simulation(Particles particles, std::vector<Wall> walls, MaterialTable materials,
                       SimulationParams params)
    : parts_(std::move(particles)), walls_(std::move(walls)), mats_(std::move(materials)), p_(params) {
  if (p_.step_s <= 0.0) throw std::invalid_argument("Simulation: time step must be positive");
  for (const Wall& w : walls_) any_mesh_ |= (w.kind == WallKind::mesh);
  frame_wall_.push_back(-1);  // the lab frame first
  for (std::size_t wi = 0; wi < walls_.size(); ++wi) {
    const Wall& w = walls_[wi];
    if (!w.motion.moves()) continue;
    bool known = false;
    for (int f : frame_wall_) known |= f >= 0 && same_motion(walls_[static_cast<std::size_t>(f)].motion, w.motion);
    if (!known && frame_wall_.size() < kMaxFrames) frame_wall_.push_back(static_cast<int>(wi));
  }
  frame_build_.resize(frame_wall_.size());
  mesh_build_vertices_.resize(walls_.size());
  mesh_node_forces_.resize(walls_.size());
  for (std::size_t wi = 0; wi < walls_.size(); ++wi)
    if (walls_[wi].deformable) mesh_node_forces_[wi].assign(walls_[wi].vertices_m.size(), k::Vec3{});
  for (double r : parts_.radius_m) rmax_m_ = std::max(rmax_m_, r);
  speed_bound_mps_ = 1e300;
  for (int sp : parts_.species) {
    const MaterialConfig& m = mats_.material(sp);
    speed_bound_mps_ = std::min(speed_bound_mps_, 0.5 * std::sqrt(m.youngs_modulus_pa / m.density_kg_per_m3));
  }
  rolling_ = mats_.any_rolling();
  wall_slots_.assign(parts_.size() * kWallSlots, WallSlot{});
  wall_slots_used_.assign(parts_.size(), 0);
  last_loads_.assign(walls_.size(), WallLoad{});
  for (Wall& w : walls_) w.place(0.0);
  rebuild();
  refresh();
}

template <class Archive, class Self>
void Simulation::state_fields(Archive& ar, Self& s) {
  std::uint64_t particles = s.parts_.size(), walls = s.walls_.size();
  ar.field("particles", particles);
  ar.field("walls", walls);
  if (particles != s.parts_.size() || walls != s.walls_.size())
    throw state::MismatchError("the saved state has " + std::to_string(particles) + " particles and " +
                               std::to_string(walls) + " walls; this run has " + std::to_string(s.parts_.size()) +
                               " and " + std::to_string(s.walls_.size()));
  auto& q = s.parts_;
  ar.field("id", q.id); ar.field("species", q.species);
  ar.field("radius_m", q.radius_m); ar.field("mass_kg", q.mass_kg);
  ar.field("inv_mass_per_kg", q.inv_mass_per_kg); ar.field("inv_inertia_per_kg_m2", q.inv_inertia_per_kg_m2);
  ar.field("x_m", q.x_m); ar.field("y_m", q.y_m); ar.field("z_m", q.z_m);
  ar.field("vx_mps", q.vx_mps); ar.field("vy_mps", q.vy_mps); ar.field("vz_mps", q.vz_mps);
  ar.field("wx_radps", q.wx_radps); ar.field("wy_radps", q.wy_radps); ar.field("wz_radps", q.wz_radps);
  ar.field("fx_n", q.fx_n); ar.field("fy_n", q.fy_n); ar.field("fz_n", q.fz_n);
  ar.field("tx_nm", q.tx_nm); ar.field("ty_nm", q.ty_nm); ar.field("tz_nm", q.tz_nm);
  ar.field("ext_fx_n", q.ext_fx_n); ar.field("ext_fy_n", q.ext_fy_n); ar.field("ext_fz_n", q.ext_fz_n);
  for (std::size_t w = 0; w < s.walls_.size(); ++w) {
    auto& wall = s.walls_[w];
    const std::string at = "wall[" + std::to_string(w) + "].";
    ar.field(at + "motion", wall.motion);
    ar.field(at + "point_m", wall.point_m);
    ar.field(at + "direction", wall.direction);
    ar.field(at + "vertices_m", wall.vertices_m);
    ar.field(at + "vertex_velocities_mps", wall.vertex_velocities_mps);
  }
  ar.field("time_s", s.time_s_); ar.field("step", s.step_);
  ar.field("pairs.i", s.pairs_.i); ar.field("pairs.j", s.pairs_.j); ar.field("pairs.first", s.pairs_.first);
  ar.field("pair_hist", s.pair_hist_); ar.field("pair_roll", s.pair_roll_); ar.field("pair_touch", s.pair_touch_);
  ar.field("pair_sum_force", s.pair_sum_force_); ar.field("pair_sum_torque", s.pair_sum_torque_);
  ar.field("jfirst", s.jfirst_); ar.field("jslot", s.jslot_); ar.field("jside", s.jside_);
  ar.field("wall_slots", s.wall_slots_); ar.field("wall_slots_used", s.wall_slots_used_);
  ar.field("mesh_cand.start", s.mesh_cand_.start);
  ar.field("mesh_cand.wall", s.mesh_cand_.wall_and_tri_wall);
  ar.field("mesh_cand.tri", s.mesh_cand_.wall_and_tri_tri);
  ar.field("xref", s.xref_); ar.field("yref", s.yref_); ar.field("zref", s.zref_);
  ar.field("half_skin_m", s.half_skin_m_); ar.field("wide_count", s.wide_count_);
  ar.field("frame_hint", s.frame_hint_); ar.field("frame_build", s.frame_build_);
  ar.field("mesh_build_vertices", s.mesh_build_vertices_);
  ar.field("mesh_node_forces", s.mesh_node_forces_);
  ar.field("builds", s.builds_); ar.field("builds_for_meshes", s.builds_for_meshes_);
  ar.field("peak_overlap_frac", s.peak_overlap_frac_);
  ar.field("peak_wall_overlap_frac", s.peak_wall_overlap_frac_);
  ar.field("ledger", s.ledger_); ar.field("last", s.last_);
  ar.field("last_wall_contacts", s.last_wall_contacts_); ar.field("last_loads", s.last_loads_);
}

void Simulation::save_state(state::Writer& w) const { state_fields(w, *this); }

void Simulation::load_state(state::Reader& r) {
  state_fields(r, *this);
  if (frame_build_.size() != frame_wall_.size() || mesh_build_vertices_.size() != walls_.size() ||
      jfirst_.size() != parts_.size() + 1 || wall_slots_.size() != parts_.size() * kWallSlots)
    throw state::MismatchError("the saved state's lists do not fit this run's particles and walls");
}

void Simulation::refresh() {
  pair_forces();
  particle_pass(false);
  reduce();
}

void Simulation::step() {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  kick_drift();
  time_s_ = static_cast<double>(step_ + 1) * p_.step_s;  // no accumulated round-off
  for (Wall& w : walls_) w.place(time_s_);
  const auto t1 = clock::now();
  const bool rebuild_now = needs_rebuild();
  if (rebuild_now && particles_within_skins_) ++builds_for_meshes_;
  const auto t2 = clock::now();
  if (rebuild_now) rebuild();
  const auto t3 = clock::now();
  pair_forces();
  const auto t4 = clock::now();
  particle_pass(true);
  reduce();
  const auto t5 = clock::now();
  auto sec = [](clock::duration d) { return std::chrono::duration<double>(d).count(); };
  timing_.integrate_s += sec(t1 - t0);
  timing_.rebuild_check_s += sec(t2 - t1);
  timing_.rebuild_s += sec(t3 - t2);
  timing_.pair_forces_s += sec(t4 - t3);
  timing_.particle_pass_s += sec(t5 - t4);
  ++step_;
}

void Simulation::kick_drift() {
  Particles& q = parts_;
  const double dt = p_.step_s;
  const std::size_t n = q.size();
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    const double im = q.inv_mass_per_kg[i], ii = q.inv_inertia_per_kg_m2[i];
    q.vx_mps[i] = k::half_kick(q.vx_mps[i], q.fx_n[i] * im, dt);
    q.vy_mps[i] = k::half_kick(q.vy_mps[i], q.fy_n[i] * im, dt);
    q.vz_mps[i] = k::half_kick(q.vz_mps[i], q.fz_n[i] * im, dt);
    q.wx_radps[i] = k::half_kick(q.wx_radps[i], q.tx_nm[i] * ii, dt);
    q.wy_radps[i] = k::half_kick(q.wy_radps[i], q.ty_nm[i] * ii, dt);
    q.wz_radps[i] = k::half_kick(q.wz_radps[i], q.tz_nm[i] * ii, dt);
    q.x_m[i] = k::drift(q.x_m[i], q.vx_mps[i], dt);
    q.y_m[i] = k::drift(q.y_m[i], q.vy_mps[i], dt);
    q.z_m[i] = k::drift(q.z_m[i], q.vz_mps[i], dt);
  }
}

// The neighbour list stays valid while no pair that was out of reach at the
// build can have come into contact. A pair (i, j) is listed when it is
// within r_i + r_j + h_i + h_j (h: each particle's half skin), and a pair's
// distance is unchanged by any rigid motion of the whole bed, so
// displacements d_i are measured relative to a reference rigid motion: if
// every particle has d_i <= h_i, no unlisted pair can have closed the gap of
// h_i + h_j. The references tried are the lab frame and the motion of each
// moving wall; a centrifuged charge riding with its drum (or wheel) then
// keeps its list for many revolutions' worth of steps instead of rebuilding
// every few steps (which the lab-frame test, the one LAMMPS and LIGGGHTS use,
// would demand). Mesh candidates (triangles within r_i + 2 h_i) stay valid
// while the particle's and the triangle's displacements in the same frame add
// up to at most 2 h_i; a triangle's points move by a barycentric mix of its
// vertices' displacements (the frame maps are affine), so its vertices bound it.
Simulation::FrameMap Simulation::frame_map(std::size_t f) const {
  FrameMap m;
  const int wi = frame_wall_[f];
  if (wi < 0) return m;  // the lab: identity
  const RigidRotation& mo = walls_[static_cast<std::size_t>(wi)].motion;
  const FramePose& b = frame_build_[f];
  m.from = b.axis_point_m;
  m.to = mo.axis_point_m;
  const double dth = mo.angle_rad - b.angle_rad;
  const k::Vec3 ex = mo.rotate_by({1, 0, 0}, dth), ey = mo.rotate_by({0, 1, 0}, dth), ez = mo.rotate_by({0, 0, 1}, dth);
  const double r[9] = {ex.x, ey.x, ez.x, ex.y, ey.y, ez.y, ex.z, ey.z, ez.z};
  std::copy(r, r + 9, m.rot);
  return m;
}

double Simulation::mesh_displacement_m(std::size_t wall, std::size_t f, const FrameMap& m) const {
  const Wall& w = walls_[wall];
  const int fw = frame_wall_[f];
  if (!w.deformable && (fw >= 0 ? same_motion(w.motion, walls_[static_cast<std::size_t>(fw)].motion) : !w.motion.moves()))
    return 0.0;  // a rigid mesh at rest in this frame
  double max2 = 0.0;
  const std::vector<k::Vec3>& ref = mesh_build_vertices_[wall];
  for (std::size_t v = 0; v < ref.size(); ++v) max2 = std::max(max2, k::norm2(w.vertices_m[v] - m.apply(ref[v])));
  return std::sqrt(max2);
}

bool Simulation::needs_rebuild() {
  particles_within_skins_ = false;
  const int nf = static_cast<int>(frame_wall_.size());
  FrameMap maps[kMaxFrames];
  for (int f = 0; f < nf; ++f) maps[f] = frame_map(static_cast<std::size_t>(f));
  // The frame that passed last time (or the one the skins were chosen in)
  // nearly always passes again: test it alone, and the others only if it fails.
  bool only[kMaxFrames] = {false, false, false, false};
  only[frame_hint_] = true;
  if (frames_pass(maps, only)) return false;
  bool rest[kMaxFrames];
  for (int f = 0; f < static_cast<int>(kMaxFrames); ++f) rest[f] = f < nf && f != frame_hint_;
  return !frames_pass(maps, rest);
}

namespace {
// One frame's test over all particles: the largest d_i^2 - h_i^2 (> 0: a
// particle left its skin) and, with meshes, the smallest margin 2 h_i - d_i
// left for the mesh's motion (d_i: the particle's displacement since the
// last build, measured in the frame). One frame a loop, with the map's
// numbers and the arrays in locals: the compiler keeps the reductions in
// registers (a loop over the frames inside re-read them from memory every
// particle). Max and min are order-independent: the same at any thread count.
struct SkinExcess {
  double over = -1e300, margin = 1e300;
};
template <bool kMesh>
SkinExcess skin_excess(k::Vec3 from, k::Vec3 to, const double* rot, const double* __restrict xr, const double* __restrict yr,
                       const double* __restrict zr, const double* __restrict x, const double* __restrict y,
                       const double* __restrict z, const double* __restrict h, std::size_t n, bool parallel) {
  const double fx = from.x, fy = from.y, fz = from.z, tx = to.x, ty = to.y, tz = to.z;
  const double r0 = rot[0], r1 = rot[1], r2 = rot[2], r3 = rot[3], r4 = rot[4], r5 = rot[5], r6 = rot[6], r7 = rot[7],
               r8 = rot[8];
  double over = -1e300, margin = 1e300;
#pragma omp parallel for schedule(static) reduction(max : over) reduction(min : margin) if (parallel)
  for (std::size_t i = 0; i < n; ++i) {
    // FrameMap::apply, written out: the same operations in the same order.
    const double px = xr[i] - fx, py = yr[i] - fy, pz = zr[i] - fz;
    const double ex = tx + (r0 * px + r1 * py + r2 * pz), ey = ty + (r3 * px + r4 * py + r5 * pz),
                 ez = tz + (r6 * px + r7 * py + r8 * pz);
    const double dx = x[i] - ex, dy = y[i] - ey, dz = z[i] - ez;
    const double d2 = dx * dx + dy * dy + dz * dz;
    over = std::max(over, d2 - h[i] * h[i]);
    if constexpr (kMesh) margin = std::min(margin, 2.0 * h[i] - std::sqrt(d2));
  }
  return {over, margin};
}
}  // namespace

// Whether the list is still valid measured in one of the frames in `use`
// (that frame becomes the hint).
bool Simulation::frames_pass(const FrameMap* maps, const bool* use) {
  const std::size_t n = parts_.size();
  const int nf = static_cast<int>(frame_wall_.size());
  const bool mesh = any_mesh_, parallel = n >= kParallelMin;
  for (int f = 0; f < nf; ++f) {
    if (!use[f]) continue;
    const auto test = mesh ? skin_excess<true> : skin_excess<false>;
    const SkinExcess e = test(maps[f].from, maps[f].to, maps[f].rot, xref_.data(), yref_.data(), zref_.data(), parts_.x_m.data(),
                              parts_.y_m.data(), parts_.z_m.data(), half_skin_m_.data(), n, parallel);
    if (e.over > 0.0) continue;
    particles_within_skins_ = true;
    bool mesh_ok = true;
    for (std::size_t wi = 0; wi < walls_.size() && mesh_ok; ++wi)
      if (walls_[wi].kind == WallKind::mesh &&
          mesh_displacement_m(wi, static_cast<std::size_t>(f), maps[f]) > e.margin)
        mesh_ok = false;
    if (mesh_ok) {
      frame_hint_ = f;
      return true;
    }
  }
  return false;
}

// Half skins for the next list. With one skin for all, the fastest particle
// sets the rebuild interval: in a centrifuged drum a handful of loose
// spheres crossing the hollow core at metres per second against a bed at
// rest in the drum's frame would force a rebuild every ~8 steps. So: in the
// reference frame where the bulk is slowest (the speed q that all but the few
// fastest particles stay under), the base half skin lasts
// about T = h_base / q; each particle faster than q gets the half skin that
// lasts T at its speed, capped at h_base + 2 r_max so a wide particle adds
// only tens of pairs to the list. Only efficiency depends on this choice:
// needs_rebuild() checks every particle against its own half skin.
void Simulation::choose_half_skins() {
  const std::size_t n = parts_.size();
  const double base = 0.5 * p_.skin_m;
  half_skin_m_.assign(n, base);
  wide_count_ = 0;
  if (p_.adaptive_skin && n >= 2 && base > 0.0) {
    // At most max(16, n / 256) wide particles: each adds tens of pairs.
    const std::size_t fast = std::min(n - 1, std::max<std::size_t>(16, n / 256));
    const Particles& q = parts_;
    std::vector<double> speed(n), best, sorted;
    double best_q = 1e300;
    for (std::size_t f = 0; f < frame_wall_.size(); ++f) {
      const int wi = frame_wall_[f];
      const RigidRotation* mo = wi >= 0 ? &walls_[static_cast<std::size_t>(wi)].motion : nullptr;
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
      for (std::size_t i = 0; i < n; ++i) {
        const k::Vec3 p{q.x_m[i], q.y_m[i], q.z_m[i]};
        const k::Vec3 v = k::Vec3{q.vx_mps[i], q.vy_mps[i], q.vz_mps[i]} - (mo ? mo->velocity_at(p) : k::Vec3{});
        speed[i] = k::norm(v);
      }
      sorted = speed;
      std::nth_element(sorted.begin(), sorted.end() - 1 - static_cast<long>(fast), sorted.end());
      const double qf = sorted[n - 1 - fast];
      if (qf < best_q) { best_q = qf; best = speed; frame_hint_ = static_cast<int>(f); }
    }
    const double interval_s = best_q > 0.0 ? base / best_q : 1e300;
    const double cap = base + 2.0 * rmax_m_;
    for (std::size_t i = 0; i < best.size(); ++i)  // best is empty only if speeds are NaN
      if (best[i] > best_q) {
        half_skin_m_[i] = std::max(base, std::min(cap, best[i] * interval_s));
        wide_count_ += half_skin_m_[i] > base;
      }
  }
}

void Simulation::rebuild() {
  const std::size_t n = parts_.size();
  // 1. Keep the history of the contacts that are touching now: the old
  // lists themselves where the particles keep their indices (a merge per
  // particle, in parallel, below), a list of them where they are re-sorted.
  const bool resort = p_.sort_every_builds > 0 && builds_ % p_.sort_every_builds == 0;
  struct Carried { std::uint32_t i, j; k::ContactHistory h; k::RollingHistory r; };
  std::vector<Carried> carried;
  PairList old_pairs;
  std::vector<k::ContactHistory> old_hist;
  std::vector<k::RollingHistory> old_roll;
  std::vector<std::uint8_t> old_touch;
  if (resort) {
    for (std::size_t k = 0; k < pairs_.size(); ++k)
      if (pair_touch_[k])
        carried.push_back({pairs_.i[k], pairs_.j[k], pair_hist_[k], rolling_ ? pair_roll_[k] : k::RollingHistory{}});
  } else {
    std::swap(old_pairs, pairs_);
    old_hist.swap(pair_hist_);
    old_roll.swap(pair_roll_);
    old_touch.swap(pair_touch_);
  }

  // 2. Periodic: every particle back into the slab (a translation by whole
  // periods: no contact, history or energy changes). Bin; every
  // sort_every_builds builds, re-sort the particles by cell.
  if (p_.periodic.on()) {
    std::vector<double>* coord[3] = {&parts_.x_m, &parts_.y_m, &parts_.z_m};
    for (double& c : *coord[p_.periodic.axis]) c = p_.periodic.wrap(c);
  }
  const double cell = 2.0 * rmax_m_ + p_.skin_m;
  grid_.bin(parts_.x_m.data(), parts_.y_m.data(), parts_.z_m.data(), n, cell, p_.periodic);
  if (resort) {
    const std::vector<std::size_t> order = grid_.spatial_order();
    std::vector<std::uint32_t> new_of_old(n);
    for (std::size_t k = 0; k < n; ++k) new_of_old[order[k]] = static_cast<std::uint32_t>(k);
    parts_.permute(order);
    std::vector<WallSlot> slots(wall_slots_.size());
    for (std::size_t k = 0; k < n; ++k)
      std::copy_n(wall_slots_.begin() + static_cast<long>(order[k] * kWallSlots), kWallSlots,
                  slots.begin() + static_cast<long>(k * kWallSlots));
    wall_slots_.swap(slots);
    std::vector<std::uint8_t> used(n);
    for (std::size_t k = 0; k < n; ++k) used[k] = wall_slots_used_[order[k]];
    wall_slots_used_.swap(used);
    for (Carried& c : carried) {
      std::uint32_t a = new_of_old[c.i], b = new_of_old[c.j];
      if (a > b) {  // roles swap: the history is i's relative to j, so it flips
        std::swap(a, b);
        c.h.tangential_m = -c.h.tangential_m;
        c.r.rolling_nm = -c.r.rolling_nm;
      }
      c.i = a; c.j = b;
    }
    std::sort(carried.begin(), carried.end(),
              [](const Carried& u, const Carried& v) { return u.i != v.i ? u.i < v.i : u.j < v.j; });
    grid_.bin(parts_.x_m.data(), parts_.y_m.data(), parts_.z_m.data(), n, cell, p_.periodic);
  }

  // 3. New half list, sorted by (i, j), with each particle's half skin.
  choose_half_skins();
  grid_.build_pairs(parts_.x_m.data(), parts_.y_m.data(), parts_.z_m.data(), parts_.radius_m.data(),
                    half_skin_m_.data(), n, 0.5 * p_.skin_m, pairs_);
  const std::size_t np = pairs_.size();
  // History slots are only read while a pair touches, and a pair that
  // starts touching zeroes its history; the slots of the others are zero.
  pair_hist_.assign(np, k::ContactHistory{});
  if (rolling_) pair_roll_.assign(np, k::RollingHistory{});
  pair_touch_.assign(np, 0);

  // 4. Carry the history over by a merge of sorted lists: each particle's
  // old and new partners (or the carried list against the new one). Every
  // touching pair is within reach, so each carried contact is found.
  if (!resort && !old_pairs.first.empty()) {
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t k = pairs_.first[i];
      const std::uint32_t k1 = pairs_.first[i + 1];
      for (std::uint32_t o = old_pairs.first[i]; o < old_pairs.first[i + 1] && k < k1; ++o) {
        if (!old_touch[o]) continue;
        while (k < k1 && pairs_.j[k] < old_pairs.j[o]) ++k;
        if (k < k1 && pairs_.j[k] == old_pairs.j[o]) {
          pair_hist_[k] = old_hist[o];
          if (rolling_) pair_roll_[k] = old_roll[o];
          pair_touch_[k] = 1;
        }
      }
    }
  }
  std::size_t k = 0;
  for (const Carried& c : carried) {
    while (k < np && (pairs_.i[k] < c.i || (pairs_.i[k] == c.i && pairs_.j[k] < c.j))) ++k;
    if (k < np && pairs_.i[k] == c.i && pairs_.j[k] == c.j) {
      pair_hist_[k] = c.h;
      if (rolling_) pair_roll_[k] = c.r;
      pair_touch_[k] = 1;
    }
  }

  // 5. Transpose: the pairs in which each particle is j, in ascending k.
  jfirst_.assign(n + 1, 0);
  for (std::size_t q = 0; q < np; ++q) ++jfirst_[pairs_.j[q] + 1];
  for (std::size_t p = 0; p < n; ++p) jfirst_[p + 1] += jfirst_[p];
  // jslot_[k]: where pair k's j-side goes in the transposed arrays, so the
  // pair pass scatters its writes and the particle pass reads in sequence.
  jslot_.resize(np);
  std::vector<std::uint32_t> fill(jfirst_.begin(), jfirst_.end() - 1);
  for (std::size_t q = 0; q < np; ++q) jslot_[q] = fill[pairs_.j[q]]++;
  jside_.assign(np, PairForce{});
  // Carried contacts touch: the next pair pass writes their j-sides.

  // 6. Mesh candidates and the reference positions.
  if (any_mesh_)
    build_mesh_candidates(walls_, parts_.x_m.data(), parts_.y_m.data(), parts_.z_m.data(),
                          parts_.radius_m.data(), half_skin_m_.data(), n, mesh_cand_);
  xref_ = parts_.x_m; yref_ = parts_.y_m; zref_ = parts_.z_m;
  for (std::size_t f = 0; f < frame_wall_.size(); ++f)
    if (frame_wall_[f] >= 0) {
      const RigidRotation& mo = walls_[static_cast<std::size_t>(frame_wall_[f])].motion;
      frame_build_[f] = FramePose{mo.axis_point_m, mo.angle_rad};
    }
  for (std::size_t wi = 0; wi < walls_.size(); ++wi)
    if (walls_[wi].kind == WallKind::mesh) mesh_build_vertices_[wi] = walls_[wi].vertices_m;
  ++builds_;
}

void Simulation::reduce() {
  Sums tot, walls_only;
  auto add = [](Sums& a, const Sums& b) {
    a.elastic_n += b.elastic_n; a.elastic_t += b.elastic_t; a.elastic_r += b.elastic_r;
    a.diss_n += b.diss_n; a.diss_t += b.diss_t; a.diss_f += b.diss_f; a.diss_r += b.diss_r;
    a.work_walls += b.work_walls; a.work_stiffness += b.work_stiffness; a.contacts += b.contacts;
    a.overlap(b.max_overlap_frac);
  };
  for (const Sums& s : pair_block_sums_) add(tot, s);
  const std::int64_t pair_contacts = tot.contacts;
  const double pair_overlap = tot.max_overlap_frac;
  for (const Sums& s : part_block_sums_) add(walls_only, s);
  add(tot, walls_only);
  ledger_.dissipated_normal_damping_j += tot.diss_n;
  ledger_.dissipated_tangential_damping_j += tot.diss_t;
  ledger_.dissipated_sliding_friction_j += tot.diss_f;
  ledger_.dissipated_rolling_j += tot.diss_r;
  ledger_.work_by_walls_j += tot.work_walls;
  ledger_.work_by_stiffness_change_j += tot.work_stiffness;
  last_ = tot;
  last_.contacts = pair_contacts;
  last_.max_overlap_frac = pair_overlap;  // the guard's: between spheres
  peak_overlap_frac_ = std::max(peak_overlap_frac_, pair_overlap);
  peak_wall_overlap_frac_ = std::max(peak_wall_overlap_frac_, walls_only.max_overlap_frac);
  last_wall_contacts_ = walls_only.contacts;
  const std::size_t nw = walls_.size();
  for (std::size_t w = 0; w < nw; ++w) {
    WallLoad L;
    for (std::size_t b = 0; b < part_block_sums_.size(); ++b) {
      const WallLoad& x = part_block_loads_[b * nw + w];
      for (int d = 0; d < 3; ++d) { L.force_n[static_cast<std::size_t>(d)] += x.force_n[static_cast<std::size_t>(d)];
                                    L.torque_nm[static_cast<std::size_t>(d)] += x.torque_nm[static_cast<std::size_t>(d)]; }
    }
    last_loads_[w] = L;
  }
  // Deformable meshes: contact forces to the vertices, in block order.
  for (std::size_t w = 0; w < nw; ++w)
    if (walls_[w].deformable) std::fill(mesh_node_forces_[w].begin(), mesh_node_forces_[w].end(), k::Vec3{});
  for (const std::vector<MeshForce>& list : part_block_mesh_forces_)
    for (const MeshForce& mf : list) {
      const auto& tri = walls_[mf.wall].triangles[mf.triangle];
      std::vector<k::Vec3>& nodes = mesh_node_forces_[mf.wall];
      for (int c = 0; c < 3; ++c)
        nodes[static_cast<std::size_t>(tri[static_cast<std::size_t>(c)])] += mf.weights[static_cast<std::size_t>(c)] * mf.force_on_wall_n;
    }
}

void Simulation::set_wall_pose(std::size_t wall, k::Vec3 axis_point_m, double angle_rad, k::Vec3 velocity_mps,
                               double omega_radps) {
  Wall& w = walls_.at(wall);
  if (!w.motion.driven) throw std::logic_error("Simulation::set_wall_pose: wall '" + w.name + "' is not driven");
  w.motion.set_pose(axis_point_m, angle_rad, velocity_mps, omega_radps);
}

void Simulation::set_mesh_nodes(std::size_t wall, const std::vector<k::Vec3>& positions_m,
                                const std::vector<k::Vec3>& velocities_mps) {
  Wall& w = walls_.at(wall);
  if (!w.deformable || positions_m.size() != w.vertices_m.size() || velocities_mps.size() != w.vertices_m.size())
    throw std::logic_error("Simulation::set_mesh_nodes: wall '" + w.name + "' is not deformable or sizes differ");
  w.vertices_m = positions_m;
  w.vertex_velocities_mps = velocities_mps;
}

std::string Simulation::instability() const {
  const Particles& q = parts_;
  const double bound2 = speed_bound_mps_ * speed_bound_mps_;
  const std::size_t n = q.size();
  // Run every step: a parallel scan first (serial, it was about 1 % of a
  // real-modulus run's perf samples), and the serial one below, which names
  // the first particle at fault, only when it found one.
  double v2_max = 0.0;
  int broken = 0;
#pragma omp parallel for schedule(static) reduction(max : v2_max) reduction(| : broken) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    const double v2 = q.vx_mps[i] * q.vx_mps[i] + q.vy_mps[i] * q.vy_mps[i] + q.vz_mps[i] * q.vz_mps[i];
    const double w2 = q.wx_radps[i] * q.wx_radps[i] + q.wy_radps[i] * q.wy_radps[i] + q.wz_radps[i] * q.wz_radps[i];
    broken |= !(std::isfinite(q.x_m[i]) && std::isfinite(q.y_m[i]) && std::isfinite(q.z_m[i]) && std::isfinite(v2) &&
                std::isfinite(w2));
    v2_max = std::max(v2_max, v2);
  }
  for (std::size_t i = 0; (broken || v2_max > bound2) && i < n; ++i) {
    const double v2 = q.vx_mps[i] * q.vx_mps[i] + q.vy_mps[i] * q.vy_mps[i] + q.vz_mps[i] * q.vz_mps[i];
    const double w2 = q.wx_radps[i] * q.wx_radps[i] + q.wy_radps[i] * q.wy_radps[i] + q.wz_radps[i] * q.wz_radps[i];
    const bool finite = std::isfinite(q.x_m[i]) && std::isfinite(q.y_m[i]) && std::isfinite(q.z_m[i]) &&
                        std::isfinite(v2) && std::isfinite(w2);
    if (!finite)
      return "particle id " + std::to_string(q.id[i]) +
             ": its state is not finite (NaN or infinite): the step is too long for its contacts (a stiffer "
             "material or a faster impact than the time step was chosen for), or a force or gravity too large";
    if (v2 > bound2)
      return "particle id " + std::to_string(q.id[i]) + " moves at " + std::to_string(std::sqrt(v2)) +
             " m/s, above the bound of " + std::to_string(speed_bound_mps_) +
             " m/s (half the elastic wave speed of the softest particle material): the time step may be too long "
             "against the Rayleigh limit, a stiffness too high, or a wall moving too fast";
  }
  if (last_.max_overlap_frac > kMaxOverlapFraction)
    return "a contact overlaps by " + std::to_string(100.0 * last_.max_overlap_frac) +
           " % of its smaller sphere's radius (the bound is " + std::to_string(100.0 * kMaxOverlapFraction) +
           " %): the spheres pass through each other, so the step is too long for the contacts' stiffness, or a "
           "wall or a load drives them together faster than their contacts can hold them apart";
  return {};
}

EnergyLedger Simulation::energy() const {
  EnergyLedger e = ledger_;
  const Particles& q = parts_;
  // Serial, in slot order: a diagnostic, computed only when sampled.
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double m = q.mass_kg[i];
    e.kinetic_translational_j += 0.5 * m * (q.vx_mps[i] * q.vx_mps[i] + q.vy_mps[i] * q.vy_mps[i] + q.vz_mps[i] * q.vz_mps[i]);
    e.kinetic_rotational_j += 0.5 / q.inv_inertia_per_kg_m2[i] *
                              (q.wx_radps[i] * q.wx_radps[i] + q.wy_radps[i] * q.wy_radps[i] + q.wz_radps[i] * q.wz_radps[i]);
    e.potential_gravity_j -= m * (p_.gravity_mps2.x * q.x_m[i] + p_.gravity_mps2.y * q.y_m[i] + p_.gravity_mps2.z * q.z_m[i]);
  }
  e.elastic_normal_j = last_.elastic_n;
  e.elastic_tangential_j = last_.elastic_t;
  e.elastic_rolling_j = last_.elastic_r;
  return e;
}

SeriesSample Simulation::sample() const {
  SeriesSample s;
  s.step = step_;
  s.time_s = time_s_;
  s.energy = energy();
  s.particle_contacts = last_.contacts;
  s.wall_contacts = last_wall_contacts_;
  s.wall_loads = last_loads_;
  return s;
}

}  // namespace pfw
