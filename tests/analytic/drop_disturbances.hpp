#pragma once
// What a measured drop record carries besides the wheel's response, for the
// synthetic records of tests/ident and tests/diagnose: white noise and the
// engine's lines near 35 and 70 Hz (brief: harmonics near 35 and 70 Hz at
// speed), with random phases. One seeded generator: the two phases first,
// then one noise draw per sample in order, so a record is the same on every
// platform and standard library of a given <random>.
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

namespace pfw::testing {

struct DropDisturbances {
  double noise_sd_mps2 = 0, line35_mps2 = 0, line70_mps2 = 0;
};

// Adds the disturbances to accel (sample i at t = i / fs_hz).
inline void add_drop_disturbances(std::vector<double>& accel, double fs_hz, std::uint64_t seed,
                                  const DropDisturbances& d) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, d.noise_sd_mps2);
  std::uniform_real_distribution<double> ph(0.0, 2.0 * std::numbers::pi);
  const double p35 = ph(rng), p70 = ph(rng);
  for (std::size_t i = 0; i < accel.size(); ++i) {
    const double t = double(i) / fs_hz;
    accel[i] += noise(rng) + d.line35_mps2 * std::sin(2 * std::numbers::pi * 35.0 * t + p35) +
                d.line70_mps2 * std::sin(2 * std::numbers::pi * 70.0 * t + p70);
  }
}

}  // namespace pfw::testing
