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
  return static_cast<std::uint32_t>(x_.size() - 1);
}

void ChainmailNet::add_link(std::uint32_t a, std::uint32_t b, double rest_length_m) {
  if (a >= x_.size() || b >= x_.size() || a == b) throw std::invalid_argument("chainmail link needs two distinct nodes");
  if (!(rest_length_m > 0.0)) throw std::invalid_argument("chainmail link rest length must be positive");
  links_.push_back({a, b, rest_length_m});
  tension_.push_back(0.0);
  forces_ready_ = false;
}

void ChainmailNet::set_link_law(double stiffness_n_per_m, double damping_ns_per_m) {
  k_ = stiffness_n_per_m;
  c_ = damping_ns_per_m;
  forces_ready_ = false;
}

double ChainmailNet::stable_step_s() const {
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
  elastic_j_ = 0.0;
  damping_power_w_ = 0.0;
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
  damping_power_before_w_ = damping_power_w_;
  for (std::size_t i = 0; i < x_.size(); ++i) {
    if (fixed_[i]) continue;  // follows its prescribed state
    const double im = 1.0 / mass_[i];
    v_[i] = {k::half_kick(v_[i].x, f_[i].x * im, dt_s), k::half_kick(v_[i].y, f_[i].y * im, dt_s),
             k::half_kick(v_[i].z, f_[i].z * im, dt_s)};
    x_[i] = {k::drift(x_[i].x, v_[i].x, dt_s), k::drift(x_[i].y, v_[i].y, dt_s), k::drift(x_[i].z, v_[i].z, dt_s)};
  }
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
