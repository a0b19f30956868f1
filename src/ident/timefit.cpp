#include "ident/timefit.hpp"

#include <cmath>
#include <limits>

#include "common/units.hpp"
#include "ident/models.hpp"
#include "ident/varpro.hpp"

namespace pfw::ident {
namespace {

// Pre-impact part of the segment: up to 0.1 s of the free fall (a few periods
// of the 28 Hz filter's impulse response, so the smoothing of the impact
// kink lies wholly inside the fitted segment), never into the hold.
constexpr double kPreImpactS = 0.1;
// The detected impact is the first sample clearly off the free-fall plateau
// (impact.cpp); a slow rise (fn 3 Hz, low zeta: ~1.2 m/s^2 per sample at
// 500 Hz) leaves the plateau's noise band several samples after the true
// impact. The fit tries each sample from 24 ms before to 3 samples after the
// detected one and keeps the lowest sum of squares: with the right impact
// sample the model is exact, with a wrong one it misfits the kink.
constexpr double kImpactSearchBeforeS = 0.024;
constexpr int kImpactSearchAfter = 3;

struct Start {
  Eigen::VectorXd p;
  double sse = std::numeric_limits<double>::infinity();
};

// Grid over (fn, zeta) with the linear parameters solved exactly at each
// point (variable projection, ident/varpro.hpp: the filtered model is linear
// in B cos + C sin and the offset). Gives LM a start in the right basin over
// the whole 0.02-0.9 zeta and 3-25 Hz range.
Start grid_start(const LsdofDropModel& m) {
  const std::size_t n = m.size(), n0 = m.n_pre();
  std::vector<double> pre(n, 0.0);
  for (std::size_t i = 0; i < n0; ++i) pre[i] = m.pre_level();
  const auto y = minus_filtered(m.sos(), m.filtered_target(), pre);
  std::vector<double> one(n, 0.0);
  for (std::size_t i = n0; i < n; ++i) one[i] = 1.0;
  const auto one_f = signal::sosfiltfilt(m.sos(), one);
  const double fmax = std::min(40.0, 0.45 * 1.0 / m.dt());
  Start best;
  const double zetas[] = {0.01, 0.02, 0.04, 0.07, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95};
  constexpr int kNf = 48;  // log grid 1-40 Hz: 8 % steps, inside every basin
  for (int jf = 0; jf < kNf; ++jf) {
    const double fn = log_grid_hz(fmax, jf, kNf);
    for (double z : zetas) {
      std::vector<double> bc, bs;
      decaying_mode_basis(fn, z, n, n0, m.dt(), bc, bs);
      const auto fc = signal::sosfiltfilt(m.sos(), bc), fs = signal::sosfiltfilt(m.sos(), bs);
      const Projection pr = project_filtered({&fc, &fs, &one_f}, y, {});
      if (pr.sse < best.sse) {
        best.sse = pr.sse;
        // B cos + C sin = A cos(wd t + phi), A = hypot(B, C), phi = atan2(-C, B)
        const auto& c = pr.coef;
        best.p.resize(5);
        best.p << fn, z, std::hypot(c[0], c[1]), std::atan2(-c[1], c[0]), c[2];
      }
    }
  }
  return best;
}

}  // namespace

TimefitResult run_timefit(const TimefitInput& in) {
  const auto& a = *in.accel;
  const double dt = 1.0 / in.fs_hz;
  const auto npre_max = std::size_t(std::lround(kPreImpactS * in.fs_hz));
  auto make_model = [&](std::size_t impact) {
    const std::size_t first = std::max(in.fall_start, impact > npre_max ? impact - npre_max : 0);
    const std::size_t last = std::min(a.size(), impact + in.window_n);
    std::vector<double> seg(a.begin() + std::ptrdiff_t(first), a.begin() + std::ptrdiff_t(last));
    return LsdofDropModel(in.sos, std::move(seg), impact - first, in.fall_level_mps2, dt, in.fs_hz);
  };
  const LsdofDropModel m0 = make_model(in.impact);
  const Start start = grid_start(m0);
  FitResult best;
  double best_ms = std::numeric_limits<double>::infinity();
  std::size_t best_impact = in.impact;
  const int before = int(std::lround(kImpactSearchBeforeS * in.fs_hz));
  for (int d = -before; d <= kImpactSearchAfter; ++d) {
    const long cand = long(in.impact) + d;
    if (cand <= long(in.fall_start) + 1 || std::size_t(cand) + in.window_n > a.size()) continue;
    // Shifting the impact by d samples shifts the response's time origin: the
    // start's phase moves by wd d dt and its amplitude by exp(alpha d dt).
    Eigen::VectorXd p0 = start.p;
    const double wn = units::kTwoPi * p0[0], wd = wn * std::sqrt(1 - p0[1] * p0[1]);
    p0[3] += wd * d * dt;
    p0[2] *= std::exp(-p0[1] * wn * d * dt);
    const LsdofDropModel m = make_model(std::size_t(cand));
    FitResult fr = lm_fit(m, p0);
    // The candidates' segments differ by a shift of at most 15 samples and
    // all start in the flat free fall; the mean square (not the sum) keeps
    // the comparison fair where a short free fall clips a segment's start.
    const double ms = fr.sse / double(m.num_residuals());
    if (ms < best_ms) {
      best_ms = ms;
      best = std::move(fr);
      best_impact = std::size_t(cand);
    }
  }
  TimefitResult r;
  const Eigen::VectorXd& p = best.p;
  r.params = lsdof_from_fn_zeta(p[0], p[1], in.mass_kg);
  r.fn_sigma_hz = best.sigma[0];
  r.zeta_sigma = best.sigma[1];
  r.amplitude_mps2 = p[2];
  r.amplitude_sigma = best.sigma[2];
  r.phase_rad = p[3];
  r.phase_sigma = best.sigma[3];
  r.offset_mps2 = p[4];
  r.offset_sigma = best.sigma[4];
  // k = m wn^2, c = 2 zeta m wn: first-order propagation of the (fn, zeta) covariance.
  const double twopi = units::kTwoPi, wn = twopi * p[0], mass = in.mass_kg;
  const Eigen::Matrix2d C = best.covariance.topLeftCorner(2, 2);
  const Eigen::Vector2d gk(2 * mass * wn * twopi, 0.0), gc(2 * p[1] * mass * twopi, 2 * mass * wn);
  r.k_sigma = std::sqrt(std::max(0.0, double(gk.transpose() * C * gk)));
  r.c_sigma = std::sqrt(std::max(0.0, double(gc.transpose() * C * gc)));
  r.rms_residual_mps2 = std::sqrt(best.sse / double(std::max(1, best.dof + 5)));
  r.impact_index = best_impact;
  r.iterations = best.iterations;
  r.converged = best.converged;
  return r;
}

}  // namespace pfw::ident
