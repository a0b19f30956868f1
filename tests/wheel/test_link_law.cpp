// The chainmail's link law from the ring geometry (carcass.link_law:
// ring_geometry): the stiffness of one ring from Roark's formula, and a
// mesh's links standing for the same sheet whatever the mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "wheel/carcass.hpp"
#include "wheel/carcass_mesh.hpp"
#include "wheel/chainmail.hpp"

namespace pfw::wheel {
namespace {

// Roark's thin ring pulled along a diameter, evaluated by hand for the
// configs' ring: ID 4 mm, wire 0.8 mm, E 193 GPa. R = 2.4 mm,
// I = pi 0.8^4 / 64 mm^4 = 0.020106 mm^4, E I = 3.8805e-3 N m^2,
// (pi/4 - 2/pi) R^3 = 0.148778 x 1.3824e-8 m^3 = 2.05671e-9 m^3:
// k = 1.8868e6 N/m (5 significant figures of the hand computation).
TEST(LinkLaw, RingStiffnessIsRoarksThinRingPulledAlongADiameter) {
  EXPECT_NEAR(ring_axial_stiffness_n_per_m(1.93e11, 0.004, 0.0008), 1.8868e6, 0.0001e6);
  // The formula's scaling: wire^4 over the mean radius^3.
  const double k1 = ring_axial_stiffness_n_per_m(1e11, 0.004, 0.001);
  const double k2 = ring_axial_stiffness_n_per_m(1e11, 0.009, 0.002);  // wire x2, mean radius x2.2
  EXPECT_NEAR(k2 / k1, 16.0 / std::pow(2.2, 3), 1e-12);
}

// A link of length L standing for a strip of width w has k = k_ring w / L.
// Under a uniform strain e along the links, the net stores
// (1/2) k_ring e^2 sum(w L) over those links: the sheet's energy when
// sum(w L) is the area the links cover. So the mail is the same sheet on any
// mesh when sum(w L) is the carcass's area for the meridian links and that
// area less the two half-rows beside the beads for the around links (the
// beads' rows carry no around links: clamped to the rim).
TEST(LinkLaw, TheLinksStandForTheSameSheetOnAnyMesh) {
  std::vector<double> err_meridian, err_around;
  for (const auto& [around, meridian] : {std::pair{32, 12}, std::pair{64, 24}, std::pair{128, 48}}) {
    CarcassGeometry g;
    g.segments_around = around;
    g.segments_meridian = meridian;
    const CarcassMesh m = make_carcass_mesh(g);
    // The area, and that of the first and last rows of quads (the beads' rows).
    double area = 0.0, bead_rows = 0.0;
    for (std::size_t i = 0; i < m.triangles.size(); ++i) {
      const auto& t = m.triangles[i];
      const double a = 0.5 * k::norm(k::cross(m.nodes_m[t[1]] - m.nodes_m[t[0]], m.nodes_m[t[2]] - m.nodes_m[t[0]]));
      area += a;
      const std::size_t row = i / (2 * static_cast<std::size_t>(around));  // two triangles per quad
      if (row == 0 || row + 1 == static_cast<std::size_t>(meridian)) bead_rows += a;
    }
    const std::vector<double> w = link_widths_m(m);
    double around_wl = 0.0, meridian_wl = 0.0;
    for (std::size_t l = 0; l < m.links.size(); ++l) {
      const bool is_around = m.links[l][0] / static_cast<std::uint32_t>(around) ==
                             m.links[l][1] / static_cast<std::uint32_t>(around);
      (is_around ? around_wl : meridian_wl) += w[l] * m.link_rest_m[l];
    }
    err_meridian.push_back(std::fabs(meridian_wl / area - 1.0));
    err_around.push_back(std::fabs(around_wl / (area - 0.5 * bead_rows) - 1.0));
    std::printf("%d x %d: meridian links off their area by %.3g, around links by %.3g\n", around, meridian,
                err_meridian.back(), err_around.back());
  }
  // What is left is the chords against the arcs and the flat triangles
  // against the curved surface: second order in the segment, so each
  // halving of the mesh divides it by 4 (measured 4.0-4.2; 3.5 is the
  // bound), and on the full-scale mesh (64 x 24) it is below 0.5 % (0.23 %).
  for (const std::vector<double>* e : {&err_meridian, &err_around}) {
    EXPECT_GT((*e)[0] / (*e)[1], 3.5);
    EXPECT_GT((*e)[1] / (*e)[2], 3.5);
    EXPECT_LT((*e)[1], 0.005);
  }
}

}  // namespace
}  // namespace pfw::wheel

namespace pfw::wheel {
namespace {

// A taut strip of mail (width 10 mm, 0.1 m between two clamps, 1 % over its
// rest length) in N links of the ring law (k = k_ring w / L, node mass the
// areal density's), released in its first longitudinal mode; returns the
// mode's decay rate, 1/s, from the peaks of the middle node's displacement.
// dashpot(k, m_red) gives each link's dashpot, N s/m.
template <class Dashpot>
double strip_mode_decay_per_s(int n, double dt_s, Dashpot dashpot) {
  const double k_ring = 1.8868e6, width = 0.01, length = 0.1, areal = 5.0;  // the configs' mail
  const double seg = length / n, k = k_ring * width / seg, m = areal * width * seg;
  const double amp = 0.002 * length;  // strain swing 0.6 %: inside the 1 % pre-stretch, so no link goes slack
  ChainmailNet net;
  for (int i = 0; i <= n; ++i) {
    const double x = 1.01 * seg * i;
    const bool clamp = i == 0 || i == n;
    net.add_node({x + (clamp ? 0.0 : amp * std::sin(3.141592653589793 * i / n)), 0, 0}, m, clamp);
  }
  std::vector<double> ks, cs;
  for (int i = 0; i < n; ++i) {
    net.add_link(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i + 1), seg);
    ks.push_back(k);
    cs.push_back(dashpot(k, (i == 0 || i == n - 1) ? m : 0.5 * m));
  }
  net.set_compliant_links(ks, cs, 200, 1e-12);
  const std::uint32_t mid = static_cast<std::uint32_t>(n / 2);
  const double x_mid = 1.01 * seg * (n / 2);
  std::vector<double> t_peak, log_peak;
  double u_prev2 = 0, u_prev = amp;  // from the release, at rest at the peak
  for (int s = 1; s * dt_s < 2e-3; ++s) {  // about six periods
    net.step(dt_s, {0, 0, 0});
    const double u = net.positions()[mid].x - x_mid;
    if (s >= 2 && u_prev > u_prev2 && u_prev >= u && u_prev > 0) {
      t_peak.push_back((s - 1) * dt_s);
      log_peak.push_back(std::log(u_prev));
    }
    u_prev2 = u_prev;
    u_prev = u;
  }
  // Least squares slope of log(peak) against time, with the release.
  t_peak.insert(t_peak.begin(), 0.0);
  log_peak.insert(log_peak.begin(), std::log(amp));
  double st = 0, sl = 0, stt = 0, stl = 0;
  const double np = static_cast<double>(t_peak.size());
  for (std::size_t i = 0; i < t_peak.size(); ++i) {
    st += t_peak[i]; sl += log_peak[i]; stt += t_peak[i] * t_peak[i]; stl += t_peak[i] * log_peak[i];
  }
  return -(np * stl - st * sl) / (np * stt - st * st);
}

// The Kelvin-Voigt links (carcass.link_relaxation_time_s, tau): each mode of
// the net decays at tau w^2 / 2, so the strip's first mode (w = 2 N
// sqrt(k / m) sin(pi / 2N), which converges as the mesh refines) decays at
// the same rate on 8 and on 16 links. A dashpot set as a damping ratio of
// each link's two-node mode (the retired link_damping_ratio) halves the rate
// when the mesh halves: the contrast, asserted so that this test can tell
// the two apart.
TEST(LinkLaw, KelvinVoigtLinksDampTheSheetTheSameOnAnyMesh) {
  const double tau = 1.0e-5, dt = tau / 100;
  const double k_ring = 1.8868e6, length = 0.1, areal = 5.0;
  std::vector<double> rate, w2;
  for (int n : {8, 16}) {
    const double w = 2.0 * n * std::sqrt(k_ring / areal) / length * std::sin(3.141592653589793 / (2.0 * n));
    const double measured = strip_mode_decay_per_s(n, dt, [&](double k, double) { return k * tau; });
    // The implicit solve adds w^2 dt / 2 (backward Euler's damping, the test
    // above), 1 % at dt = tau / 100: in the expectation. 0.5 %: the peaks are
    // found to a step (1e-7 s, 3e-4 of the 0.33 ms period) and the fit over
    // six peaks; measured 0.02 % on both meshes (2026-12-20).
    EXPECT_NEAR(measured, 0.5 * w * w * (tau + dt), 0.005 * 0.5 * w * w * tau) << n << " links";
    w2.push_back(w * w);
    rate.push_back(measured);
    std::printf("%d links: decay %.5g 1/s, tau w^2 / 2 (+ the solve's w^2 dt / 2) %.5g 1/s\n", n, measured,
                0.5 * w * w * (tau + dt));
  }
  // The same rate on both meshes but for the discretisation of w, which
  // the coarse mesh has 0.96 % low in w^2: the ratio of the rates is that of
  // the w^2 (to the 0.5 % of each fit), and within 1.5 % of 1.
  EXPECT_NEAR(rate[1] / rate[0], w2[1] / w2[0], 0.005);
  EXPECT_NEAR(rate[1] / rate[0], 1.0, 0.015);
  const auto ratio_law = [](double k, double m_red) { return 2.0 * 0.2 * std::sqrt(k * m_red); };
  const double coarse = strip_mode_decay_per_s(8, dt, ratio_law), fine = strip_mode_decay_per_s(16, dt, ratio_law);
  std::printf("damping ratio per link: decay %.5g 1/s on 8 links, %.5g 1/s on 16\n", coarse, fine);
  EXPECT_LT(fine / coarse, 0.6) << "a damping ratio per link follows the mesh (expected about 1/2)";
}

}  // namespace
}  // namespace pfw::wheel

namespace pfw::wheel {
namespace {

// The links' implicit solve starts each step from the last step's
// multipliers (ChainmailNet::set_warm_start, on by default) instead of
// from zero: the same equations and the same stopping rule (no multiplier
// changing by more than the tolerance of the largest in a sweep), so the
// step it returns must be as close to the equations' solution as the cold
// start's, in fewer sweeps. The full-scale carcass (64 x 24, the ring law,
// 5 kg/m^2), its beads clamped, under the charge's outward pressure
// (5 kPa, about the 131 rpm charge's on the tread: rho_bulk omega^2 R h)
// and a contact patch's load (2 kN over a 60-degree arc) that moves around
// it at the 131 rpm tread speed, so that the tensions change every step as
// in the drop. Every 25th step of 0.1 s at the drop test's step, the same
// state is also stepped cold and with a solve converged to 1e-13 (the
// reference); the error is the largest node distance from the reference.
TEST(LinkLaw, WarmStartedSolveIsAsCloseToTheSolutionAsAColdOneInFewerSweeps) {
  CarcassGeometry g;
  const CarcassMesh mesh = make_carcass_mesh(g);
  ChainmailNet net = make_chainmail(mesh, 5.0, 1.0, 0.0);
  const double k_ring = ring_axial_stiffness_n_per_m(1.93e11, 0.004, 0.0008), tau = 1e-5;
  const std::vector<double> width = link_widths_m(mesh);
  std::vector<double> ks(net.links().size()), cs(ks.size());
  for (std::size_t l = 0; l < ks.size(); ++l) {
    ks[l] = k_ring * width[l] / net.links()[l].rest_length_m;
    cs[l] = ks[l] * tau;
  }
  const double tol = 1e-4;  // the configs' carcass.link_solve_tolerance
  net.set_compliant_links(ks, cs, 200, tol);
  const double dt = 4.878e-5, omega = 131.0 * 2.0 * 3.141592653589793 / 60.0;
  const std::size_t nn = net.nodes();
  // Each free node's share of the pressure: its triangles' area / 3 along
  // its outward radial direction.
  std::vector<double> node_area(nn, 0.0);
  for (const auto& t : mesh.triangles) {
    const double a = 0.5 * k::norm(k::cross(mesh.nodes_m[t[1]] - mesh.nodes_m[t[0]], mesh.nodes_m[t[2]] - mesh.nodes_m[t[0]]));
    for (std::uint32_t v : t) node_area[v] += a / 3.0;
  }
  auto loads = [&](double t_s) {
    std::vector<k::Vec3> f(nn);
    const double patch = omega * t_s;  // the patch's angle about the axle
    double patch_area = 0.0;
    for (std::size_t i = 0; i < nn; ++i) {
      const k::Vec3 p = mesh.nodes_m[i];
      const double r = std::hypot(p.x, p.y);
      const double off = std::remainder(std::atan2(p.y, p.x) - patch, 2.0 * 3.141592653589793);
      if (std::fabs(off) < 3.141592653589793 / 6.0) patch_area += node_area[i];
      f[i] = (5e3 * node_area[i] / r) * k::Vec3{p.x, p.y, 0.0};
    }
    for (std::size_t i = 0; i < nn; ++i) {
      const k::Vec3 p = mesh.nodes_m[i];
      const double r = std::hypot(p.x, p.y);
      const double off = std::remainder(std::atan2(p.y, p.x) - patch, 2.0 * 3.141592653589793);
      if (std::fabs(off) < 3.141592653589793 / 6.0) f[i] += (-2e3 * node_area[i] / patch_area / r) * k::Vec3{p.x, p.y, 0.0};
    }
    return f;
  };
  auto largest_distance = [](const ChainmailNet& a, const ChainmailNet& b) {
    double d = 0.0;
    for (std::size_t i = 0; i < a.nodes(); ++i) d = std::max(d, k::norm(a.positions()[i] - b.positions()[i]));
    return d;
  };
  double worst_warm = 0.0, worst_cold = 0.0, sweeps_warm = 0.0, sweeps_cold = 0.0;
  int compared = 0;
  for (int s = 0; s < 2050; ++s) {
    const std::vector<k::Vec3> f = loads((s + 1) * dt);
    if (s >= 50 && s % 25 == 0) {  // past the first steps' transient from the unloaded shape
      ChainmailNet cold = net, ref = net;
      cold.set_warm_start(false);
      ref.set_link_solve(100000, 1e-13);
      for (ChainmailNet* c : {&cold, &ref}) {
        c->set_external_forces(f);
        c->step(dt, {0, -9.81, 0});
      }
      net.set_external_forces(f);
      net.step(dt, {0, -9.81, 0});
      worst_warm = std::max(worst_warm, largest_distance(net, ref));
      worst_cold = std::max(worst_cold, largest_distance(cold, ref));
      sweeps_warm += net.last_sweeps();
      sweeps_cold += cold.last_sweeps();
      ++compared;
      continue;
    }
    net.set_external_forces(f);
    net.step(dt, {0, -9.81, 0});
  }
  std::printf("%d steps compared: largest node error %.3g m warm, %.3g m cold; mean sweeps %.1f warm, %.1f cold\n",
              compared, worst_warm, worst_cold, sweeps_warm / compared, sweeps_cold / compared);
  EXPECT_LE(worst_warm, worst_cold);
  EXPECT_LT(sweeps_warm, sweeps_cold);
}

}  // namespace
}  // namespace pfw::wheel
