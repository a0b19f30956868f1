// The chainmail net on its own: a hanging strip takes the catenary shape, and
// links never push.
#include <gtest/gtest.h>

#include <cmath>

#include "pfw/kernels/tension_link.hpp"
#include "wheel/chainmail.hpp"

namespace pfw::wheel {
namespace {

// Catenary parameter a for a chain of length len hung over a span s:
// len = 2 a sinh(s / (2 a)), solved by bisection (the left side falls with a).
double catenary_a(double len, double s) {
  double lo = 1e-6, hi = 1e6;
  for (int i = 0; i < 200; ++i) {
    const double mid = std::sqrt(lo * hi);
    if (2.0 * mid * std::sinh(s / (2.0 * mid)) > len) lo = mid; else hi = mid;
  }
  return std::sqrt(lo * hi);
}

TEST(Chainmail, HangingStripTakesTheCatenaryShape) {
  const int n_links = 40;
  const double span = 1.0, length = 1.2, mass = 1.0;  // m, m, kg
  const double l0 = length / n_links;
  ChainmailNet net;
  // Start from a V of the right length (not from the answer): two straight
  // halves down to the middle.
  const double depth = std::sqrt(0.25 * length * length - 0.25 * span * span);
  for (int i = 0; i <= n_links; ++i) {
    const double s = static_cast<double>(i) / n_links;  // 0..1 along the chain
    const double x = -0.5 * span + span * s;
    const double y = -depth * (1.0 - std::fabs(2.0 * s - 1.0));
    net.add_node({x, y, 0.0}, mass / n_links, i == 0 || i == n_links);
  }
  for (int i = 0; i < n_links; ++i) net.add_link(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i + 1), l0);
  // Stiff links: the largest tension (~ m g) stretches a link by ~1e-5 of its
  // length, far below the tolerance below.
  const double k = 1e6, c = 2.0;
  net.set_link_law(k, c);
  const double dt = 0.2 * net.stable_step_s();
  const k::Vec3 g{0.0, -9.81, 0.0};
  // Dynamic relaxation by kinetic damping: zero the velocities whenever the
  // kinetic energy passes a peak; the net then settles on its static shape.
  double ke_prev = 0.0;
  bool never_pushed = true, settled = false;
  for (int it = 0; it < 400000; ++it) {
    net.step(dt, g);
    const double ke = net.kinetic_energy_j();
    if (ke < ke_prev) net.zero_velocities();
    for (std::size_t l = 0; l < net.links().size(); ++l) {
      const auto& L = net.links()[l];
      const double len = k::norm(net.positions()[L.b] - net.positions()[L.a]);
      if (net.tensions()[l] < 0.0 || (len < L.rest_length_m && net.tensions()[l] != 0.0)) never_pushed = false;
    }
    ke_prev = net.kinetic_energy_j();
    if (it > 1000 && ke < 1e-14) { settled = true; break; }
  }
  ASSERT_TRUE(settled) << "no static shape reached";
  EXPECT_TRUE(never_pushed);
  const double a = catenary_a(length, span);
  const double sag = a * std::cosh(0.5 * span / a) - a;
  double worst = 0.0;
  for (const k::Vec3& p : net.positions()) {
    const double y_cat = a * std::cosh(p.x / a) - a * std::cosh(0.5 * span / a);
    worst = std::max(worst, std::fabs(p.y - y_cat));
  }
  // A chain of 40 equal links with its mass at the nodes approaches the
  // continuous catenary as 1/N^2 (~6e-4 of the sag here); link stretch adds
  // ~1e-5. 0.5 % of the sag is the bound.
  EXPECT_LT(worst / sag, 5e-3) << "worst deviation " << worst << " m, sag " << sag << " m";
  std::printf("catenary: worst deviation %.3g of the sag (%.4f m)\n", worst / sag, sag);
}

TEST(Chainmail, SlackLinkExertsNoForceAndTautLinkPulls) {
  // Closer than the rest length: no force, even when the ends approach.
  const k::LinkForce slack = k::tension_link({0, 0, 0}, {0.5, 0, 0}, {0, 0, 0}, {-1, 0, 0}, 1.0, 1e6, 10.0);
  EXPECT_EQ(slack.tension_n, 0.0);
  EXPECT_EQ(k::norm(slack.on_a_n), 0.0);
  // Stretched by 1 mm: pulls a towards b with k * 1e-3.
  const k::LinkForce taut = k::tension_link({0, 0, 0}, {1.001, 0, 0}, {0, 0, 0}, {0, 0, 0}, 1.0, 1e6, 10.0);
  EXPECT_NEAR(taut.tension_n, 1e3, 1e-6);
  EXPECT_GT(taut.on_a_n.x, 0.0);
  // Taut but closing fast: the dashpot would push; the link goes slack instead.
  const k::LinkForce closing = k::tension_link({0, 0, 0}, {1.0001, 0, 0}, {0, 0, 0}, {-100, 0, 0}, 1.0, 1e6, 10.0);
  EXPECT_EQ(closing.tension_n, 0.0);
}

// Compliant links (link_law ring_geometry): the link's own stiffness,
// integrated implicitly, so the step is chosen for accuracy and never sets the
// stiffness. A mass m hung from a fixed node by one link of stiffness k
// settles at the static stretch m g / k, the same at a step that resolves the
// link's period and at one 20 times beyond the explicit limit.
TEST(Chainmail, CompliantLinkHoldsTheStaticStretchOfItsOwnStiffnessAtAnyStep) {
  const double m = 2e-3, k = 2e6, l0 = 0.03, g = 9.81;  // a carcass node, a ring-geometry link
  const double explicit_limit_s = 2.0 / std::sqrt(k / m);  // 6.3e-5 s
  for (double dt : {0.05 * explicit_limit_s, 20.0 * explicit_limit_s}) {
    ChainmailNet net;
    net.add_node({0, 0, 0}, 1.0, true);
    net.add_node({0, -l0, 0}, m, false);
    net.add_link(0, 1, l0);
    // Critically damped, so that both steps settle within the run.
    net.set_compliant_links({k}, {2.0 * std::sqrt(k * m)}, 100, 1e-12);
    for (int i = 0; i < 20000; ++i) net.step(dt, {0, -g, 0});
    const double stretch = -net.positions()[1].y - l0;
    // The implicit solve's error at rest is its tolerance (1e-12 of the
    // tension); the run is 50-2000 link periods, far past the settling.
    EXPECT_NEAR(stretch, m * g / k, 1e-6 * m * g / k) << "dt " << dt;
    EXPECT_NEAR(net.tensions()[0], m * g, 1e-6 * m * g) << "dt " << dt;
  }
}

// Undamped and resolved (dt = T / 200), the link oscillates at its own
// frequency sqrt(k / m), and it never pushes; far beyond the explicit limit
// the solve stays bounded (an explicit spring would blow up at 1.01 x it):
// the kinetic energy never exceeds the initial elastic energy.
TEST(Chainmail, CompliantLinkRingsAtItsOwnFrequencyAndStaysBoundedBeyondTheExplicitLimit) {
  const double m = 2e-3, k = 2e6, l0 = 0.03, stretch0 = 1e-5;
  const double w = std::sqrt(k / m), period = 2.0 * 3.141592653589793 / w;
  {
    ChainmailNet net;
    net.add_node({0, 0, 0}, 1.0, true);
    net.add_node({0, -(l0 + stretch0), 0}, m, false);
    net.add_link(0, 1, l0);
    net.set_compliant_links({k}, {0.0}, 100, 1e-12);
    const double dt = period / 200.0;
    // The link is taut only while stretched: from the release at +stretch0
    // it pulls the mass back to the rest length in a quarter period, then
    // goes slack and the mass coasts. Time to the rest length:
    double t = 0;
    while (-net.positions()[1].y > l0) { net.step(dt, {0, 0, 0}); t += dt; }
    // A quarter period to within two steps (the crossing is found to a step).
    EXPECT_NEAR(t, 0.25 * period, 2.0 * dt);
    // Slack now: no tension, and the mass leaves at the speed the stretch
    // gave it, less the implicit solve's damping: like backward Euler it
    // takes (w dt)^2 / 2 of the amplitude per step (2.4 % over these 50
    // steps; why a link's own kHz mode, unresolved by any DEM step, is
    // damped out by the solve: docs/wheel.md). 0.5 % is the bound on what
    // else the quarter period's two-step crossing and the slack step add.
    const double steps = std::round(t / dt);
    net.step(dt, {0, 0, 0});
    EXPECT_EQ(net.tensions()[0], 0.0);
    const double expected = w * stretch0 * std::exp(-0.5 * (w * dt) * (w * dt) * steps);
    EXPECT_NEAR(net.velocities()[1].y, expected, 0.005 * w * stretch0);
  }
  {
    ChainmailNet net;
    net.add_node({0, 0, 0}, 1.0, true);
    net.add_node({0, -(l0 + stretch0), 0}, m, false);
    net.add_link(0, 1, l0);
    net.set_compliant_links({k}, {0.0}, 100, 1e-12);
    const double dt = 20.0 * 2.0 / w;
    const double e0 = 0.5 * k * stretch0 * stretch0;
    double ke_max = 0;
    for (int i = 0; i < 1000; ++i) {
      net.step(dt, {0, 0, 0});
      ke_max = std::max(ke_max, net.kinetic_energy_j());
    }
    EXPECT_LE(ke_max, e0 * (1.0 + 1e-9));
  }
}

}  // namespace
}  // namespace pfw::wheel
