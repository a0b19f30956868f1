// summary.json's charge angle (run/charge_report.cpp): a bed whose free
// surface is a plane tilted by theta is an annular segment symmetric about the
// radius at theta from straight down, so its centre of mass sits there and
// the reported angle is the surface's tilt, the dynamic angle of repose.
#include <gtest/gtest.h>

#include <cmath>

#include "core/charge_measures.hpp"
#include "run/charge_report.hpp"

namespace pfw {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Points on a fine grid in the annulus Ri < rho < R below the plane at
// distance h from the axis whose normal is at theta from down (towards +x:
// the way a wall turning positively about +z moves at the bottom).
Particles segment(double theta_deg, double h_m) {
  const double R = 0.3048, Ri = 0.127, th = theta_deg * kPi / 180.0;
  const double nx = std::sin(th), ny = -std::cos(th);
  Particles p;
  std::int64_t id = 0;
  for (double x = -R; x <= R; x += 0.002)
    for (double y = -R; y <= R; y += 0.002) {
      const double rho = std::hypot(x, y);
      if (rho < Ri || rho > R || x * nx + y * ny < h_m) continue;
      p.resize(p.size() + 1);
      const std::size_t i = p.size() - 1;
      p.id[i] = ++id;
      p.x_m[i] = x; p.y_m[i] = y; p.z_m[i] = 0;
      p.radius_m[i] = 0.00635;
      p.mass_kg[i] = 1.0;
    }
  return p;
}

TEST(ChargeReport, AngleOfTheChargeIsTheTiltOfAPlaneSurface) {
  for (double theta : {20.0, 35.0}) {
    for (double h : {0.02, 0.15}) {  // a bed over the rim's foot, and a shallow one below it
      const Particles p = segment(theta, h);
      ChargeMeasures c(0.3048, 0.0254);
      const double w = 3.0;
      for (int s = 0; s <= 144; ++s) c.sample(p, ChargeAxis{{0, 0, 0}, {0, 0, 1}, w}, s * 0.01, [](std::size_t) { return 0.0; });
      const nlohmann::json j = run::charge_json(c.result(), run::ChargeFacts{0.3048, {0, -9.81, 0}, 0.00635, 0.0254});
      // 0.2 degrees: the 2 mm grid's ragged edge against a segment tens of cm across.
      EXPECT_NEAR(j["com_angle_from_down_deg"].get<double>(), theta, 0.2) << theta << " " << h;
      // The same bed turned the other way is lifted the other way: the angle
      // is still measured towards the wall's motion at the bottom.
      ChargeMeasures back(0.3048, 0.0254);
      for (int s = 0; s <= 144; ++s)
        back.sample(p, ChargeAxis{{0, 0, 0}, {0, 0, 1}, -w}, s * 0.01, [](std::size_t) { return 0.0; });
      const nlohmann::json jb = run::charge_json(back.result(), run::ChargeFacts{0.3048, {0, -9.81, 0}, 0.00635, 0.0254});
      EXPECT_NEAR(jb["com_angle_from_down_deg"].get<double>(), -theta, 0.2);
    }
  }
}

}  // namespace
}  // namespace pfw
