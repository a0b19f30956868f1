#include "ident/impact.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "common/format.hpp"
#include "common/input_error.hpp"

namespace pfw::ident {
namespace {
std::string num(double v) { return format_number(v); }
}  // namespace


std::vector<double> running_median(const std::vector<double>& x, std::size_t width) {
  const std::size_t n = x.size(), h = width / 2;
  std::vector<double> out(n), buf;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i > h ? i - h : 0, b = std::min(n, i + h + 1);
    buf.assign(x.begin() + std::ptrdiff_t(a), x.begin() + std::ptrdiff_t(b));
    const auto mid = buf.begin() + std::ptrdiff_t(buf.size() / 2);
    std::nth_element(buf.begin(), mid, buf.end());
    out[i] = *mid;
  }
  return out;
}

Impact detect_impact(const Record& r, double g, const ImpactOptions& opt) {
  const std::size_t n = r.size();
  const auto width = std::size_t(2 * std::lround(0.5 * opt.median_s * r.fs_hz()) + 1);
  const auto filtered = running_median(r.accel_mps2, std::max<std::size_t>(width, 3));
  const double thr = -opt.fall_fraction * g;
  const auto min_fall = std::size_t(std::ceil(opt.min_fall_s * r.fs_hz()));
  // 1. The first run of at least min_fall samples below the threshold.
  std::size_t run_start = 0, i = 0;
  bool found = false;
  while (i < n) {
    if (filtered[i] < thr) {
      run_start = i;
      while (i < n && filtered[i] < thr) ++i;
      if (i - run_start >= min_fall) {
        found = true;
        break;
      }
    } else {
      ++i;
    }
  }
  if (!found)
    throw InputError(r.source_file, r.where(n - 1), "",
                     "no impact found: no free fall (acceleration below -" + num(opt.fall_fraction) +
                         " g for " + num(opt.min_fall_s) + " s) in the record");
  // 2. Plateau statistics on the raw samples at the start of the run (a
  //    median half-width in, so the release step is out), over the rest of
  //    the min_fall_s the run is known to last.
  const std::size_t half = width / 2;
  const std::size_t sa = std::min(run_start + half + 1, i - 2), sb = std::max(run_start + min_fall, sa + 2);
  double mean = 0.0, var = 0.0;
  for (std::size_t k = sa; k < sb; ++k) mean += r.accel_mps2[k];
  mean /= double(sb - sa);
  for (std::size_t k = sa; k < sb; ++k) var += (r.accel_mps2[k] - mean) * (r.accel_mps2[k] - mean);
  const double sd = std::sqrt(var / double(sb - sa - 1));
  // 3. Forward to the first raw sample above the plateau's band: the impact
  //    always starts upwards (the contact force adds 2 zeta wn v0 at once and
  //    a rise of v0 wn^2 per second; docs/identification.md).
  const double band = opt.departure_sigmas * sd;
  std::size_t k = sb;
  while (k < n && r.accel_mps2[k] - mean <= band) ++k;
  if (k >= n)
    throw InputError(r.source_file, r.where(run_start), "", "no impact found: the free fall starting here never ends");
  // 4. The plateau level again over the whole free fall up to the impact
  //    (timefit holds its model there): ~60 samples instead of ~17 average
  //    the engine lines and noise down.
  if (k > sa + 2 + 2 && k - 2 > sb) {
    mean = 0.0;
    var = 0.0;
    for (std::size_t j = sa; j < k - 2; ++j) mean += r.accel_mps2[j];
    mean /= double(k - 2 - sa);
    for (std::size_t j = sa; j < k - 2; ++j) var += (r.accel_mps2[j] - mean) * (r.accel_mps2[j] - mean);
    var /= double(k - 3 - sa);
  } else {
    var = sd * sd;
  }
  Impact imp;
  imp.index = k;
  imp.fall_start = run_start;
  imp.fall_level_mps2 = mean;
  imp.fall_noise_mps2 = std::sqrt(var);
  return imp;
}

}  // namespace pfw::ident
