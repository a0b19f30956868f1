#pragma once
// Impact detection: where the free fall of the drop ends.
#include <cstddef>
#include <vector>

#include "ident/record.hpp"

namespace pfw::ident {

struct ImpactOptions {
  // A sample is in free fall when the low-passed acceleration is below
  // -fall_fraction g: halfway between hold (0) and free fall (-g), the level
  // farthest from both, so noise and engine lines move neither across it.
  double fall_fraction = 0.5;
  // The free fall must last this long: the 6 in drop falls sqrt(2 h / g) =
  // 0.176 s, so 0.05 s keeps short dips (a knock on the arm) out.
  double min_fall_s = 0.05;
  // The impact is the first sample that leaves the plateau by more than this
  // many plateau standard deviations (4: a false trigger on Gaussian noise
  // once in ~30,000 samples, against ~90 free-fall samples per drop).
  double departure_sigmas = 4.0;
  // Running-median width: 0.03 s is about one period of the 35 Hz engine line
  // and shorter than the 0.176 s free fall by a factor of 6.
  double median_s = 0.03;
};

struct Impact {
  std::size_t index = 0;       // first sample after impact (start of the window)
  std::size_t fall_start = 0;  // first sample of the free-fall run
  double fall_level_mps2 = 0;  // mean raw acceleration over the plateau
  double fall_noise_mps2 = 0;  // its standard deviation
};

// Criterion (docs/identification.md, "Impact detection"):
// 1. smooth the record by a running median over median_s (robust to engine
//    lines and noise, and unlike a low-pass it does not ring: the zero-phase
//    Butterworth's pre-echo of a 25 Hz impact response crosses -g/2 up to
//    0.1 s before the impact);
// 2. the free fall is the first run of at least min_fall_s where the median
//    lies below -fall_fraction g;
// 3. the plateau level and spread come from the raw samples of the first
//    min_fall_s of the run (less the median's half-width);
// 4. the impact is the first raw sample after them above the plateau by more
//    than departure_sigmas standard deviations.
// A slowly rising response (low fn, low zeta) leaves the band a few samples
// after the true impact; timefit searches the samples before it. Throws
// InputError ("no impact found") naming the line where the search ended.
Impact detect_impact(const Record& r, double gravity_mps2, const ImpactOptions& opt = {});

// Centred running median of odd width (shrinking at the ends).
std::vector<double> running_median(const std::vector<double>& x, std::size_t width);

}  // namespace pfw::ident
