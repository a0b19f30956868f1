// Spin-up of a reduced wheel (configs/rdt/small.yaml: the full-size wheel with
// larger spheres) at half fill, held clear of the pad (at 90 % fill the
// charge has too little room to tumble at any speed): well above the Davis speed
// (Froude number omega^2 R / g >> 1) the charge is pressed to the carcass and
// turns with it; well below (Fr << 1) it stays at the bottom while the wheel
// turns under it. The measure: the share of spheres that move less than one
// diameter in the rim frame while the wheel turns a quarter of a revolution
// (a sphere left behind at the bottom moves sqrt(2) x its radius, 0.2-0.4 m,
// 7-14 diameters, in the rim frame), after 1 s to settle (the fill starts at
// the bottom, turning with the wheel).
#include <gtest/gtest.h>

#include <cmath>

#include "common/units.hpp"
#include "io/config_load.hpp"
#include "wheel/rolling_drop.hpp"

namespace pfw::wheel {
namespace {


// Share of spheres that moved less than a diameter in the rim frame.
double pressed_share(double rpm) {
  WheelRunConfig cfg = io::load_wheel_config(
      PFW_SOURCE_DIR "/configs/rdt/small.yaml",
      {"wheel_test.rpm=" + std::to_string(rpm), "fill.fill_pct=50", "wheel_test.spin_min_s=10",
       "wheel_test.spin_max_s=10"});
  RollingDrop test(cfg);
  const double settle_s = 1.0, window_s = 0.25 * 60.0 / rpm;  // a quarter turn of the wheel
  while (test.time_s() < settle_s) test.step();
  const Particles& p0 = test.sim().particles();
  std::vector<std::pair<std::int64_t, k::Vec3>> before;
  for (std::size_t i = 0; i < p0.size(); ++i)
    before.emplace_back(p0.id[i], test.pose().to_rim_frame({p0.x_m[i], p0.y_m[i], p0.z_m[i]}));
  while (test.time_s() < settle_s + window_s) test.step();
  EXPECT_EQ(test.phase(), DropPhase::hold);  // never released
  EXPECT_EQ(test.escaped(), 0);
  const Particles& p = test.sim().particles();
  std::vector<k::Vec3> after(p.size() + 1);
  for (std::size_t i = 0; i < p.size(); ++i)
    after[static_cast<std::size_t>(p.id[i])] = test.pose().to_rim_frame({p.x_m[i], p.y_m[i], p.z_m[i]});
  const double d = 2.0 * test.model().sphere_radius_m;
  int pressed = 0;
  for (const auto& [id, x] : before) pressed += k::norm(after[static_cast<std::size_t>(id)] - x) < d;
  return static_cast<double>(pressed) / static_cast<double>(before.size());
}

double froude(double rpm) {
  const double w = units::rpm_to_radps(rpm);
  return w * w * 0.3048 / 9.81;
}

// 131 rpm: Fr = 5.9, the thesis's top speed. Centrifuged, a sphere keeps its
// place on the carcass; those that move are the inner layers, still
// compacting and sloshing 1 s into the spin (measured: 68 % stay put over
// the quarter turn). The criterion, "most",
// is the bound: a charge that had not locked would move nearly all.
TEST(SpinUp, WellAboveDavisTheChargeTurnsWithTheWheel) {
  ASSERT_GT(froude(131), 4.0);
  const double share = pressed_share(131);
  std::printf("131 rpm (Fr %.2f): %.1f %% of the spheres pressed\n", froude(131), 100.0 * share);
  EXPECT_GT(share, 0.50);
}

// 15 rpm: Fr = 0.08. The charge slumps at the bottom; in the rim frame the
// spheres stay with the lab's bottom or flow down its surface while the rim
// turns under them (measured: 0.5 % stay put, those caught in the limp
// carcass's folds). "They tumble": no majority stays.
TEST(SpinUp, WellBelowDavisTheChargeTumbles) {
  ASSERT_LT(froude(15), 0.1);
  const double share = pressed_share(15);
  std::printf("15 rpm (Fr %.3f): %.1f %% of the spheres pressed\n", froude(15), 100.0 * share);
  EXPECT_LT(share, 0.50);
}

}  // namespace
}  // namespace pfw::wheel
