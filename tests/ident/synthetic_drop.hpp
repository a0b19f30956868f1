#pragma once
// Synthetic rolling-drop records with known LSDOF parameters: the certified
// set the estimators are judged on. Written independently of the estimator
// code (it computes the response in closed form and calls nothing in
// pfw::ident but the Record container).
//
// Derivation. z: body height, up positive, z = 0 at touch-down (spring
// unstretched), t = 0 at impact. In contact m z'' = -k z - c z' - m g, so the
// equilibrium is z_s = -m g / k and x = z - z_s obeys m x'' + c x' + k x = 0
// with x(0) = g / wn^2 (the body starts the static deflection above its
// equilibrium) and x'(0) = -v0, v0 = sqrt(2 g h) (the free-fall speed).
// Underdamped: x = e^{-s t} (P cos wd t + Q sin wd t), s = zeta wn,
// P = x(0), Q = (x'(0) + s P) / wd, and
//   x'' = e^{-s t} [((s^2 - wd^2) P - 2 s wd Q) cos wd t + ((s^2 - wd^2) Q + 2 s wd P) sin wd t].
// The record's accel_mps2 is z'' = x'' (the project's convention: -g in free
// fall, 0 at rest): it starts at 2 zeta wn v0 - g just after impact and rings
// about 0. Before impact the record holds (0) and then falls freely (-g).
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "common/units.hpp"
#include "../analytic/drop_disturbances.hpp"
#include "ident/record.hpp"

namespace pfw::test {

struct DropSpec {
  double fn_hz = 4.0, zeta = 0.1;
  double fs_hz = 500.0;          // the rig's c-RIO rate
  double g = 9.81;
  double h_m = 0.1524;           // 6 in drop
  double hold_s = 0.5;           // held on the pin before release
  double after_s = 3.0;          // recorded after impact (window 2 s + margin)
  double noise_sd_mps2 = 0.2;    // white noise of the accelerometer
  double line35_mps2 = 2.0;      // engine lines (brief: near 35 and 70 Hz at speed)
  double line70_mps2 = 1.0;
  double mass_kg = 34.55;        // the 90 % wheel
  unsigned seed = 1;
};

inline double drop_accel_after_impact(const DropSpec& s, double t) {
  const double wn = units::kTwoPi * s.fn_hz;
  const double sg = s.zeta * wn, wd = wn * std::sqrt(1.0 - s.zeta * s.zeta);
  const double v0 = std::sqrt(2.0 * s.g * s.h_m);
  const double P = s.g / (wn * wn);
  const double Q = (-v0 + sg * P) / wd;
  const double e = std::exp(-sg * t);
  const double cc = (sg * sg - wd * wd) * P - 2.0 * sg * wd * Q;
  const double ss = (sg * sg - wd * wd) * Q + 2.0 * sg * wd * P;
  return e * (cc * std::cos(wd * t) + ss * std::sin(wd * t));
}

inline double impact_time(const DropSpec& s) { return s.hold_s + std::sqrt(2.0 * s.h_m / s.g); }

inline ident::Record make_drop(const DropSpec& s) {
  ident::Record r;
  const double t_imp = impact_time(s);
  const auto n = std::size_t((t_imp + s.after_s) * s.fs_hz);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = double(i) / s.fs_hz;
    double a;
    if (t < s.hold_s) a = 0.0;
    else if (t < t_imp) a = -s.g;
    else a = drop_accel_after_impact(s, t - t_imp);
    r.time_s.push_back(t);
    r.accel_mps2.push_back(a);
  }
  pfw::testing::add_drop_disturbances(r.accel_mps2, s.fs_hz, s.seed, {s.noise_sd_mps2, s.line35_mps2, s.line70_mps2});
  auto put = [&r](const char* key, double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    r.metadata.emplace(std::string(key), std::string(b));
  };
  put("rpm", 0.0);
  put("mass_kg", s.mass_kg);
  put("fill_pct", 90.0);
  put("gravity_mps2", s.g);
  char name[96];  // snprintf: GCC 12 warns falsely (-Wrestrict) on "lit" + std::string&&
  std::snprintf(name, sizeof name, "synthetic fn=%g zeta=%g", s.fn_hz, s.zeta);
  r.source_file = name;
  return r;
}

}  // namespace pfw::test
