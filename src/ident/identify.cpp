#include "ident/identify.hpp"

#include <cmath>
#include <cstdio>
#include <string>
#include <stdexcept>

#include "common/format.hpp"
#include "common/input_error.hpp"
#include "signal/butterworth.hpp"
#include "signal/hilbert.hpp"

namespace pfw::ident {
namespace {
std::string num(double v) { return format_number(v); }
}  // namespace


const char* method_name(Method m) { return m == Method::timefit ? "timefit" : "pia"; }

std::optional<Method> parse_method(const std::string& s) {
  if (s == "pia") return Method::pia;
  if (s == "timefit") return Method::timefit;
  return std::nullopt;
}

void IdentOptions::validate() const {
  if (!(window_s > 0.0) || !std::isfinite(window_s))
    throw InputError("", "--window", num(window_s), "must be a positive number of seconds");
  if (filter_order < 1 || filter_order > 20)
    throw InputError("", "filter_order", std::to_string(filter_order), "must be 1..20");
  if (!(cutoff_hz > 0.0)) throw InputError("", "cutoff_hz", std::to_string(cutoff_hz), "must be positive");
  if (mass_kg && !(*mass_kg > 0.0 && std::isfinite(*mass_kg)))
    throw InputError("", "--mass", num(*mass_kg), "must be a positive mass in kg");
}

PiaTrust pia_trust(const LsdofParams& p, double cutoff_hz, double filter_floor_alpha_per_s) {
  const auto short_num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return std::string(b);
  };
  PiaTrust t;
  t.at_filter_floor = p.alpha_per_s >= 0.5 * filter_floor_alpha_per_s;
  // zeta <= 0 is no decay at all (a simulated drop of the reduced wheel came
  // back at -0.001 where the timefit gave 0.66), outside every LSDOF
  // response; the certified grid's lowest zeta is 0.02.
  const bool in_grid = p.zeta > 0.0 && p.zeta <= 0.3 && p.fn_hz * (1.0 + p.zeta) < cutoff_hz;
  t.certified = in_grid && !t.at_filter_floor;
  if (t.at_filter_floor)
    t.note = "the PIA's decay rate " + short_num(p.alpha_per_s) + " 1/s is at least half its filter's floor (" +
             short_num(filter_floor_alpha_per_s) + " 1/s for an impulse): the decay is the filter's as much "
             "as the record's; read the timefit";
  else if (!in_grid)
    t.note = "outside the PIA's certified range (0 < zeta <= 0.3, fn (1 + zeta) below the " + num(cutoff_hz) +
             " Hz filter): zeta " + short_num(p.zeta) + ", fn " + short_num(p.fn_hz) + " Hz; read the timefit";
  return t;
}

EstimatorAgreement estimators_agree(const LsdofParams& pia, const TimefitResult& tf) {
  EstimatorAgreement a;
  const LsdofParams& t = tf.params;
  if (!tf.converged || !(t.zeta > 0.0) || !(t.fd_hz > 0.0)) return a;
  a.checked = true;
  a.zeta_relative_difference = std::abs(pia.zeta - t.zeta) / t.zeta;
  a.fd_relative_difference = std::abs(pia.fd_hz - t.fd_hz) / t.fd_hz;
  a.agree = a.zeta_relative_difference <= kAgreeZetaRelative && a.fd_relative_difference <= kAgreeFdRelative;
  if (!a.agree) {
    char b[320];
    std::snprintf(b, sizeof b,
                  "the PIA (zeta %.3g, fd %.3g Hz) and the timefit (zeta %.3g, fd %.3g Hz) differ by more than "
                  "their certified errors (zeta %.0f %%, fd %.1f %%): the record is not an LSDOF decay the "
                  "certified set covers",
                  pia.zeta, pia.fd_hz, t.zeta, t.fd_hz, 100 * kAgreeZetaRelative, 100 * kAgreeFdRelative);
    a.note = b;
  }
  return a;
}

IdentResult identify(const Record& rec, const IdentOptions& opt, IdentTrace* trace) {
  opt.validate();
  validate_record(rec);
  IdentResult res;
  res.file = rec.source_file;
  res.method = opt.method;
  if (opt.mass_kg) {
    res.mass_kg = *opt.mass_kg;
  } else if (const auto m = rec.meta_number("mass_kg")) {
    if (!(*m > 0.0)) throw InputError(rec.source_file, "mass_kg", rec.metadata.at("mass_kg"), "must be positive");
    res.mass_kg = *m;
  } else {
    throw InputError(rec.source_file, "mass_kg", "", "the record has no '# mass_kg = ...' line; give --mass");
  }
  res.gravity_mps2 = rec.meta_number("gravity_mps2").value_or(opt.default_gravity_mps2);
  if (!(res.gravity_mps2 > 0.0))
    throw InputError(rec.source_file, "gravity_mps2", rec.metadata.at("gravity_mps2"),
                     "must be positive (its sign is that of the free-fall reading, -g)");
  res.fs_hz = rec.fs_hz();
  if (!(opt.cutoff_hz < 0.5 * res.fs_hz))
    throw InputError(rec.source_file, "cutoff_hz", num(opt.cutoff_hz),
                     "must lie below half the sampling rate " + num(0.5 * res.fs_hz) + " Hz");
  // Step 1: zero-phase Butterworth over the whole record (filtering the whole
  // record, not just the window, keeps the filter's edge effects away from
  // the impact and the window's start).
  const signal::Sos sos = signal::butter_lowpass(opt.filter_order, opt.cutoff_hz, res.fs_hz);
  const auto filtered = signal::sosfiltfilt(sos, rec.accel_mps2);
  res.impact = detect_impact(rec, res.gravity_mps2, opt.impact);
  res.window_n = std::size_t(std::lround(opt.window_s * res.fs_hz));
  res.window_s = double(res.window_n) / res.fs_hz;
  if (res.window_n < 16)
    throw InputError(rec.source_file, "--window", num(opt.window_s),
                     "window shorter than 16 samples at " + num(res.fs_hz) + " Hz");
  if (res.impact.index + res.window_n > rec.size())
    throw InputError(rec.source_file, rec.where(rec.size() - 1), "",
                     "too few samples for the window: " + num(opt.window_s) + " s after the impact at " +
                         rec.where(res.impact.index) + " needs " + std::to_string(res.window_n) + " samples, the record has " +
                         std::to_string(rec.size() - res.impact.index));
  res.impact_time_s = rec.time_s[res.impact.index];
  const std::vector<double> window(filtered.begin() + std::ptrdiff_t(res.impact.index),
                                   filtered.begin() + std::ptrdiff_t(res.impact.index + res.window_n));
  res.pia = run_pia(window, res.fs_hz, res.mass_kg);
  {
    // The filter floor: a unit impulse at the window's start, through the same filter and window.
    std::vector<double> impulse(res.impact.index + res.window_n, 0.0);
    impulse[res.impact.index] = 1.0;
    const auto smeared = signal::sosfiltfilt(sos, impulse);
    const std::vector<double> w(smeared.begin() + std::ptrdiff_t(res.impact.index), smeared.end());
    res.pia_filter_floor_alpha_per_s = run_pia(w, res.fs_hz, res.mass_kg).params.alpha_per_s;
  }
  TimefitInput tin;
  tin.accel = &rec.accel_mps2;
  tin.impact = res.impact.index;
  tin.fall_start = res.impact.fall_start;
  tin.fall_level_mps2 = res.impact.fall_level_mps2;
  tin.window_n = res.window_n;
  tin.fs_hz = res.fs_hz;
  tin.sos = sos;
  tin.mass_kg = res.mass_kg;
  res.timefit = run_timefit(tin);
  const PiaTrust trust = pia_trust(res.pia.params, opt.cutoff_hz, res.pia_filter_floor_alpha_per_s);
  res.agreement = estimators_agree(res.pia.params, res.timefit);
  res.pia_certified = trust.certified && res.agreement.agree;
  res.pia_at_filter_floor = trust.at_filter_floor;
  res.pia_note = !trust.certified ? trust.note : res.agreement.note;
  if (trace) {
    trace->filtered = filtered;
    trace->envelope = signal::hilbert_envelope(window);
  }
  return res;
}

BatchStats batch_stats(const std::vector<IdentResult>& results) {
  BatchStats b;
  b.n = int(results.size());
  std::vector<double> z, fd, fn, al, k, c;
  for (const auto& r : results) {
    const auto& p = r.chosen();
    z.push_back(p.zeta);
    fd.push_back(p.fd_hz);
    fn.push_back(p.fn_hz);
    al.push_back(p.alpha_per_s);
    k.push_back(p.k_N_per_m);
    c.push_back(p.c_Ns_per_m);
  }
  b.zeta = summarize(z);
  b.fd_hz = summarize(fd);
  b.fn_hz = summarize(fn);
  b.alpha_per_s = summarize(al);
  b.k_N_per_m = summarize(k);
  b.c_Ns_per_m = summarize(c);
  if (z.size() >= 3) {
    try {
      b.zeta_normality = shapiro_wilk(z);
    } catch (const std::invalid_argument&) {
      // all zeta equal: no distribution to test
    }
  }
  return b;
}

}  // namespace pfw::ident
