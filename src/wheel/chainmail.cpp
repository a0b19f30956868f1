#include "wheel/chainmail.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pfw/kernels/integrator.hpp"
#include "pfw/kernels/tension_link.hpp"

namespace pfw::wheel {

std::uint32_t ChainmailNet::add_node(k::Vec3 x_m, double mass_kg, bool fixed) {
  if (!(mass_kg > 0.0)) throw std::invalid_argument("chainmail node mass must be positive");
  x_.push_back(x_m);
  v_.push_back({});
  f_.push_back({});
  ext_.push_back({});
  mass_.push_back(mass_kg);
  fixed_.push_back(fixed ? 1 : 0);
  forces_ready_ = false;
  coeffs_dt_s_ = -1.0;
  return static_cast<std::uint32_t>(x_.size() - 1);
}

void ChainmailNet::add_link(std::uint32_t a, std::uint32_t b, double rest_length_m) {
  if (a >= x_.size() || b >= x_.size() || a == b) throw std::invalid_argument("chainmail link needs two distinct nodes");
  if (!(rest_length_m > 0.0)) throw std::invalid_argument("chainmail link rest length must be positive");
  links_.push_back({a, b, rest_length_m});
  tension_.push_back(0.0);
  forces_ready_ = false;
  coeffs_dt_s_ = -1.0;
}

void ChainmailNet::set_link_law(double stiffness_n_per_m, double damping_ns_per_m) {
  k_ = stiffness_n_per_m;
  c_ = damping_ns_per_m;
  forces_ready_ = false;
}

void ChainmailNet::set_compliant_links(std::vector<double> stiffness_n_per_m, std::vector<double> damping_ns_per_m,
                                       int max_sweeps, double tolerance) {
  if (stiffness_n_per_m.size() != links_.size() || damping_ns_per_m.size() != links_.size())
    throw std::invalid_argument("chainmail: one stiffness and one dashpot per link");
  for (double k : stiffness_n_per_m)
    if (!(k > 0.0)) throw std::invalid_argument("chainmail: a compliant link's stiffness must be positive");
  compliant_ = true;
  link_k_ = std::move(stiffness_n_per_m);
  link_c_ = std::move(damping_ns_per_m);
  lambda_.assign(links_.size(), 0.0);
  max_sweeps_ = max_sweeps;
  tolerance_ = tolerance;
  forces_ready_ = false;
  coeffs_dt_s_ = -1.0;
}

// The order of the sweeps: the links coloured greedily so that no two of a
// colour share a node, colour by colour, each in link order. Consecutive
// updates are then independent and the processor may overlap them; in link
// order each waits for the last (they share a node). On small.yaml, one run
// each: 16.0 ns per link update in link order, 14.2 in colours. A
// Gauss-Seidel sweep in any fixed order converges to the same solution.
std::vector<std::uint32_t> ChainmailNet::sweep_order() const {
  const std::size_t nl = links_.size();
  std::vector<std::vector<std::uint32_t>> colours;  // links of each colour, in link order
  std::vector<std::uint64_t> node_colours(x_.size(), 0);  // bit c: the node has a link of colour c
  std::vector<std::uint32_t> overflow;              // past 64 colours (not for a mesh): last, in order
  for (std::size_t l = 0; l < nl; ++l) {
    const std::uint64_t used = node_colours[links_[l].a] | node_colours[links_[l].b];
    int c = 0;
    while (c < 64 && (used >> c & 1u)) ++c;
    if (c == 64) { overflow.push_back(static_cast<std::uint32_t>(l)); continue; }
    if (static_cast<std::size_t>(c) == colours.size()) colours.emplace_back();
    colours[static_cast<std::size_t>(c)].push_back(static_cast<std::uint32_t>(l));
    node_colours[links_[l].a] |= std::uint64_t{1} << c;
    node_colours[links_[l].b] |= std::uint64_t{1} << c;
  }
  std::vector<std::uint32_t> order;
  order.reserve(nl);
  for (const auto& c : colours) order.insert(order.end(), c.begin(), c.end());
  order.insert(order.end(), overflow.begin(), overflow.end());
  return order;
}

// The links' implicit solve of the step: the free nodes have drifted to
// their predicted positions; the links pull them back (positions and, by
// the same displacement over dt, velocities), the fixed nodes stay where
// they are prescribed. The tensions then act on the fixed nodes (the
// beads' load on the rim) through compute_forces. Energy: the links' work on
// all nodes over the step, F . (x_end - x_start) with F the solved tensions
// (first order, as the rig's load work), less the change of their elastic
// energy, is what the solve dissipated.
void ChainmailNet::solve_compliant_links(double dt_s) {
  const std::size_t nl = links_.size();
  if (coeffs_dt_s_ != dt_s) {  // once per step length and set of fixed nodes, not once per sweep
    const std::vector<std::uint32_t> order = sweep_order();
    solve_links_.resize(nl);
    for (std::size_t s = 0; s < nl; ++s) {
      const std::uint32_t l = order[s];
      const ChainmailLink& L = links_[l];
      const double wa = fixed_[L.a] ? 0.0 : 1.0 / mass_[L.a], wb = fixed_[L.b] ? 0.0 : 1.0 / mass_[L.b];
      solve_links_[s] = SolveLink{L.a, L.b, l, k::compliant_link_coeffs(wa, wb, L.rest_length_m, link_k_[l], link_c_[l], dt_s)};
    }
    coeffs_dt_s_ = dt_s;
  }
  predicted_ = x_;
  last_sweeps_ = 0;
  last_residual_ = 0.0;
  k::Vec3* __restrict x = x_.data();
  const k::Vec3* __restrict x0 = x_start_.data();
  double* __restrict lambda = lambda_.data();
  // Warm start: the sweeps begin from the last step's multipliers, applied
  // along the links' directions now, instead of from zero. The equations
  // solved are the same and so is their solution; the sweeps only start
  // nearer to it (the net's tensions change little in a step), so the
  // tolerance is met in fewer sweeps, and nearer the solution
  // (LinkLaw.WarmStarted*). A link released since (slack now) is let go by
  // its first update.
  if (!warm_start_) std::fill(lambda_.begin(), lambda_.end(), 0.0);
  for (std::size_t s = 0; s < nl && warm_start_; ++s) {
    const SolveLink& L = solve_links_[s];
    if (lambda[L.link] == 0.0) continue;
    const k::Vec3 d = x[L.b] - x[L.a];
    const double len = k::norm(d);
    if (len == 0.0) { lambda[L.link] = 0.0; continue; }
    const k::Vec3 n = (1.0 / len) * d;
    x[L.a] -= (L.coeffs.wa * lambda[L.link]) * n;
    x[L.b] += (L.coeffs.wb * lambda[L.link]) * n;
  }
  for (int sweep = 0; sweep < max_sweeps_; ++sweep) {
    double largest = 0.0, change = 0.0;
    for (std::size_t s = 0; s < nl; ++s) {
      const SolveLink& L = solve_links_[s];
      const k::LinkCorrection c = k::compliant_link_update(x[L.a], x[L.b], x0[L.a], x0[L.b], L.coeffs, lambda[L.link]);
      if (c.dlambda == 0.0) continue;
      lambda[L.link] += c.dlambda;
      x[L.a] -= (L.coeffs.wa * c.dlambda) * c.n;
      x[L.b] += (L.coeffs.wb * c.dlambda) * c.n;
      largest = std::max(largest, -lambda[L.link]);
      change = std::max(change, std::fabs(c.dlambda));
    }
    last_sweeps_ = sweep + 1;
    ++total_sweeps_;
    last_residual_ = largest > 0.0 ? change / largest : 0.0;
    if (change <= tolerance_ * largest) break;
  }
  const double elastic_before_j = elastic_j_;
  elastic_j_ = 0.0;
  double work_j = 0.0;
  const double inv_dt2 = 1.0 / (dt_s * dt_s);
  for (std::size_t l = 0; l < nl; ++l) {
    const ChainmailLink& L = links_[l];
    const double t = -lambda_[l] * inv_dt2;
    tension_[l] = t;
    if (t == 0.0) continue;
    elastic_j_ += 0.5 * t * t / link_k_[l];
    max_strain_seen_ = std::max(max_strain_seen_, t / (link_k_[l] * L.rest_length_m));
    const k::Vec3 d = x_[L.b] - x_[L.a];
    const k::Vec3 u = (1.0 / k::norm(d)) * d;  // the force on a: +t u, on b: -t u
    work_j += t * (k::dot(u, x_[L.a] - x_start_[L.a]) - k::dot(u, x_[L.b] - x_start_[L.b]));
  }
  dissipated_j_ += -work_j - (elastic_j_ - elastic_before_j);
  ++solves_;
  max_sweeps_seen_ = std::max(max_sweeps_seen_, last_sweeps_);
  max_residual_seen_ = std::max(max_residual_seen_, last_residual_);
  for (std::size_t i = 0; i < x_.size(); ++i)
    if (!fixed_[i]) v_[i] += (1.0 / dt_s) * (x_[i] - predicted_[i]);
}

ChainmailNet::LinkStretch ChainmailNet::largest_stretch() const {
  LinkStretch out;
  for (std::size_t l = 0; l < links_.size(); ++l) {
    const ChainmailLink& L = links_[l];
    const double e = (k::norm(x_[L.b] - x_[L.a]) - L.rest_length_m) / L.rest_length_m;
    if (e > out.strain || l == 0) out = {e, l};
  }
  return out;
}

double ChainmailNet::stable_step_s() const {
  if (compliant_) return 1e300;
  std::vector<double> row(x_.size(), 0.0);
  for (const ChainmailLink& L : links_) {
    const double kk = k_ * (1.0 / mass_[L.a] + 1.0 / mass_[L.b]);
    row[L.a] += kk;
    row[L.b] += kk;
  }
  double w2 = 0.0;
  for (std::size_t i = 0; i < x_.size(); ++i)
    if (!fixed_[i]) w2 = std::max(w2, row[i]);
  return w2 > 0.0 ? 2.0 / std::sqrt(w2) : 1e300;
}

void ChainmailNet::set_fixed_state(std::uint32_t node, k::Vec3 x_m, k::Vec3 v_mps) {
  if (!fixed_[node]) return;
  // The forces of the last evaluation stay: the next step's first half kick
  // must use them (the state at the start of the step), and its force
  // evaluation after the drift sees the node where it is now set. Marking
  // them stale would re-evaluate them with the fixed nodes already moved on,
  // a force that leads the motion, and pumps energy into the net.
  x_[node] = x_m;
  v_[node] = v_mps;
}

void ChainmailNet::set_node_state(std::uint32_t node, k::Vec3 x_m, k::Vec3 v_mps) {
  x_[node] = x_m;
  v_[node] = v_mps;
  forces_ready_ = false;
}

void ChainmailNet::compute_forces(k::Vec3 gravity_mps2, double dt_s) {
  for (std::size_t i = 0; i < x_.size(); ++i) f_[i] = (fixed_[i] ? k::Vec3{} : mass_[i] * gravity_mps2) + ext_[i];
  damping_power_w_ = 0.0;
  if (compliant_) {  // the free nodes had their links in the solve; the fixed ones take the tensions here
    for (std::size_t l = 0; l < links_.size(); ++l) {
      const ChainmailLink& L = links_[l];
      if (tension_[l] == 0.0 || !(fixed_[L.a] || fixed_[L.b])) continue;
      const k::Vec3 d = x_[L.b] - x_[L.a];
      const k::Vec3 on_a = (tension_[l] / k::norm(d)) * d;
      if (fixed_[L.a]) f_[L.a] += on_a;
      if (fixed_[L.b]) f_[L.b] -= on_a;
    }
    if (hook_) hook_(x_, v_, f_, dt_s);
    forces_ready_ = true;
    return;
  }
  elastic_j_ = 0.0;
  // Serial over links in order: deterministic. (A parallel version would
  // colour the links or gather per node, as the particle core does.)
  for (std::size_t l = 0; l < links_.size(); ++l) {
    const ChainmailLink& L = links_[l];
    const k::LinkForce lf = k::tension_link(x_[L.a], x_[L.b], v_[L.a], v_[L.b], L.rest_length_m, k_, c_);
    f_[L.a] += lf.on_a_n;
    f_[L.b] -= lf.on_a_n;
    tension_[l] = lf.tension_n;
    elastic_j_ += lf.elastic_j;
    damping_power_w_ += lf.damping_power_w;
  }
  if (hook_) hook_(x_, v_, f_, dt_s);
  forces_ready_ = true;
}

void ChainmailNet::first_half(double dt_s, k::Vec3 gravity_mps2) {
  if (!forces_ready_) compute_forces(gravity_mps2, 0.0);
  if (compliant_ && x_start_.size() != x_.size()) x_start_ = x_;  // the first step: where the nodes are
  damping_power_before_w_ = damping_power_w_;
  for (std::size_t i = 0; i < x_.size(); ++i) {
    if (fixed_[i]) continue;  // follows its prescribed state
    const double im = 1.0 / mass_[i];
    v_[i] = {k::half_kick(v_[i].x, f_[i].x * im, dt_s), k::half_kick(v_[i].y, f_[i].y * im, dt_s),
             k::half_kick(v_[i].z, f_[i].z * im, dt_s)};
    x_[i] = {k::drift(x_[i].x, v_[i].x, dt_s), k::drift(x_[i].y, v_[i].y, dt_s), k::drift(x_[i].z, v_[i].z, dt_s)};
  }
  if (compliant_) solve_compliant_links(dt_s);
}

void ChainmailNet::second_half(double dt_s, k::Vec3 gravity_mps2) {
  compute_forces(gravity_mps2, dt_s);
  for (std::size_t i = 0; i < x_.size(); ++i) {
    if (fixed_[i]) continue;
    const double im = 1.0 / mass_[i];
    v_[i] = {k::half_kick(v_[i].x, f_[i].x * im, dt_s), k::half_kick(v_[i].y, f_[i].y * im, dt_s),
             k::half_kick(v_[i].z, f_[i].z * im, dt_s)};
  }
  dissipated_j_ += 0.5 * (damping_power_before_w_ + damping_power_w_) * dt_s;  // trapezoid over the step
  // The next step's start (the fixed nodes are moved on before its first half).
  if (compliant_) x_start_ = x_;
}

double ChainmailNet::potential_energy_j(k::Vec3 gravity_mps2) const {
  double e = 0.0;
  for (std::size_t i = 0; i < x_.size(); ++i)
    if (!fixed_[i]) e -= mass_[i] * k::dot(gravity_mps2, x_[i]);
  return e;
}

double ChainmailNet::total_mass_kg() const {
  double m = 0.0;
  for (double x : mass_) m += x;
  return m;
}

double ChainmailNet::kinetic_energy_j() const {
  double e = 0.0;
  for (std::size_t i = 0; i < x_.size(); ++i)
    if (!fixed_[i]) e += 0.5 * mass_[i] * k::norm2(v_[i]);
  return e;
}

}  // namespace pfw::wheel
