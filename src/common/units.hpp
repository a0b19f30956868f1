#pragma once
// Unit conversions and constants: the one place each is written. pi is
// std::numbers::pi everywhere; the conversions keep the operation order the
// code always used (rpm * 2 * pi / 60), so no result changes by a bit.
#include <numbers>

namespace pfw::units {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Revolutions per minute <-> radians per second and hertz.
constexpr double rpm_to_radps(double rpm) { return rpm * 2.0 * kPi / 60.0; }
constexpr double radps_to_rpm(double radps) { return radps * 60.0 / (2.0 * kPi); }
constexpr double rpm_to_hz(double rpm) { return rpm / 60.0; }

// Degrees to radians.
constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }

}  // namespace pfw::units
