#include "compare/compare.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "common/format.hpp"
#include "common/input_error.hpp"
#include "ident/stats.hpp"

namespace pfw::compare {

namespace {

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream s(line);
  while (std::getline(s, cell, ',')) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
    out.push_back(cell);
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double parse_number(const std::string& file, std::size_t line, const std::string& column, const std::string& text) {
  double v = 0;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || p != text.data() + text.size() || !std::isfinite(v))
    throw InputError(file, "line " + std::to_string(line) + ", column " + column, text, "must be a finite number");
  return v;
}

// Student's t quantile t_{0.975, dof}: the table to 30, then the Cornish-Fisher
// expansion about the normal quantile (error < 1e-3 past 30).
double t975(int dof) {
  static const double table[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                 2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                 2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof >= 1 && dof <= 30) return table[dof - 1];
  const double z = 1.959963984540054;
  return z + (z * z * z + z) / (4.0 * dof);
}

Stat stat_of(const std::vector<double>& x) {
  Stat s;
  const ident::Summary m = ident::summarize(x);
  s.n = m.n;
  s.mean = m.mean;
  s.sd = m.sd;
  const double half = s.n >= 2 ? t975(s.n - 1) * s.sd / std::sqrt(static_cast<double>(s.n)) : 0.0;
  s.lo95 = s.mean - half;
  s.hi95 = s.mean + half;
  return s;
}

double column_of(const ident::LsdofParams& p, const std::string& c) {
  if (c == "zeta") return p.zeta;
  if (c == "fd_hz") return p.fd_hz;
  if (c == "k_N_per_m") return p.k_N_per_m;
  return p.c_Ns_per_m;
}

double measured_column(const MeasuredCondition& m, const std::string& c) {
  if (c == "zeta") return m.zeta;
  if (c == "fd_hz") return m.fd_hz;
  if (c == "k_N_per_m") return m.k_N_per_m;
  return m.c_Ns_per_m;
}

struct Drop {
  std::string file;
  ident::Record record;
  ident::IdentResult ident;
};

Transition transition_of(double fill, const std::vector<const Condition*>& rows, double level) {
  Transition t;
  t.fill_pct = fill;
  t.level = level;
  for (const Condition* c : rows) {
    t.measured_zeta.emplace_back(c->measured.rpm, c->measured.zeta);
    if (c->simulated.count("zeta")) t.simulated_zeta.emplace_back(c->measured.rpm, c->simulated.at("zeta").mean);
  }
  auto crossing = [level](const std::vector<std::pair<double, double>>& z) -> std::optional<double> {
    for (std::size_t i = 0; i + 1 < z.size(); ++i)
      if (z[i].second >= level && z[i + 1].second < level)
        return z[i].first + (z[i].second - level) / (z[i].second - z[i + 1].second) * (z[i + 1].first - z[i].first);
    return std::nullopt;
  };
  t.measured_rpm = crossing(t.measured_zeta);
  t.simulated_rpm = crossing(t.simulated_zeta);
  if (t.simulated_zeta.size() < 2)
    t.note = "fewer than two simulated speeds at this fill: no simulated transition";
  else if (!t.simulated_rpm)
    t.note = "the simulated zeta does not fall through " + format_number(level) + " between the simulated speeds";
  return t;
}

// What the thesis observed (brief, "What the thesis observed") against a
// simulated condition: each rule one sentence, stated where it fires.
// Three significant figures, for sentences.
std::string g3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

std::vector<std::string> differences(const Condition& c) {
  std::vector<std::string> out;
  const Observations& o = c.observed;
  const double zeta = c.simulated.at("zeta").mean, zeta_sd = c.simulated.at("zeta").sd;
  const double fd = c.simulated.at("fd_hz").mean, rpm = c.measured.rpm;
  const bool top_speed = rpm >= 130.0;
  if (c.measured.zeta >= 0.5 && zeta < 0.3)
    out.push_back("too light: zeta " + g3(zeta) + " against " + g3(c.measured.zeta) +
                  ", the heavy damping the thesis measured at this speed is missing");
  if (c.measured.zeta < 0.1 && zeta > 0.1)
    out.push_back("too heavy: zeta " + g3(zeta) + " against " + g3(c.measured.zeta) +
                  ", the long light ring the thesis measured at this speed is missing");
  if (o.fd_in_3_to_4_5_hz < 0.5)
    out.push_back("lacks the 3-4 Hz peak the thesis saw at every speed (fd " + g3(fd) + " Hz)");
  if (top_speed && !o.rotation_locked && o.diagnosis_note.empty())
    out.push_back("lacks the oscillation near twice the rotation (" + g3(2.0 * o.rotation_frequency_hz) +
                  " Hz) the thesis saw at 131 rpm: no significant rotation-locked line");
  if (!top_speed && rpm > 0.0 && o.rotation_locked)
    out.push_back("adds a rotation-locked line, which the thesis reported only at 131 rpm");
  if (top_speed && std::fabs(o.asymmetry_mean) < 0.1)
    out.push_back("lacks the asymmetry about zero the thesis saw at 131 rpm (" + g3(o.asymmetry_mean) + ")");
  if (zeta > 0.0 && zeta_sd > 0.5 * zeta)
    out.push_back("a large spread across drops: zeta sd " + g3(zeta_sd) + " of a mean " +
                  g3(zeta));
  if (o.named_cause == "unexplained")
    out.push_back("a residual that no candidate of the diagnosis explains");
  return out;
}

}  // namespace

std::vector<MeasuredCondition> read_measured_table(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw InputError(file, "", "", "cannot open the measured table");
  std::string line;
  std::size_t n = 0;
  std::map<std::string, std::size_t> col;
  std::vector<MeasuredCondition> out;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> cells = split_csv_line(line);
    if (col.empty()) {
      for (std::size_t i = 0; i < cells.size(); ++i) col[cells[i]] = i;
      for (const char* need : {"fill_pct", "rpm", "zeta", "fd_hz", "k_kN_per_m"})
        if (!col.count(need))
          throw InputError(file, "line " + std::to_string(n), line,
                           std::string("the header must name the column ") + need +
                               " (the format of configs/measured/rdt_parameters.csv)");
      continue;
    }
    auto cell = [&](const char* name) -> std::string {
      const auto it = col.find(name);
      return it != col.end() && it->second < cells.size() ? cells[it->second] : std::string();
    };
    if (cell("fill_pct").empty()) continue;  // another wheel (the pneumatic tyre's row)
    MeasuredCondition m;
    m.line = n;
    m.fill_pct = parse_number(file, n, "fill_pct", cell("fill_pct"));
    m.rpm = parse_number(file, n, "rpm", cell("rpm"));
    m.zeta = parse_number(file, n, "zeta", cell("zeta"));
    m.fd_hz = parse_number(file, n, "fd_hz", cell("fd_hz"));
    m.k_N_per_m = 1e3 * parse_number(file, n, "k_kN_per_m", cell("k_kN_per_m"));
    if (!cell("c_kNs_per_m").empty()) m.c_Ns_per_m = 1e3 * parse_number(file, n, "c_kNs_per_m", cell("c_kNs_per_m"));
    if (!cell("mass_kg").empty()) m.mass_kg = parse_number(file, n, "mass_kg", cell("mass_kg"));
    m.source = cell("source");
    for (const auto& [column, name] : {std::pair<const char*, const char*>{"weight_zeta", "zeta"},
                                       {"weight_fd_hz", "fd_hz"}, {"weight_k", "k_N_per_m"}, {"weight_c", "c_Ns_per_m"}}) {
      if (cell(column).empty()) continue;
      const double w = parse_number(file, n, column, cell(column));
      if (!(w >= 0.0)) throw InputError(file, "line " + std::to_string(n) + ", column " + column, cell(column), "must be >= 0");
      m.given_weights[name] = w;
    }
    if (!(m.fill_pct > 0 && m.fill_pct <= 100))
      throw InputError(file, "line " + std::to_string(n) + ", column fill_pct", cell("fill_pct"), "must be in (0, 100]");
    if (m.rpm < 0) throw InputError(file, "line " + std::to_string(n) + ", column rpm", cell("rpm"), "must be >= 0");
    if (!(m.zeta > 0) || !(m.fd_hz > 0) || !(m.k_N_per_m > 0))
      throw InputError(file, "line " + std::to_string(n), line, "zeta, fd_hz and k_kN_per_m must be > 0");
    for (const MeasuredCondition& o : out)
      if (o.fill_pct == m.fill_pct && o.rpm == m.rpm)
        throw InputError(file, "line " + std::to_string(n), line,
                         "a second row for fill " + cell("fill_pct") + " %, " + cell("rpm") + " rpm (first at line " +
                             std::to_string(o.line) + ")");
    out.push_back(m);
  }
  if (out.empty()) throw InputError(file, "", "", "no condition (a row with fill_pct, rpm, zeta, fd_hz, k_kN_per_m)");
  return out;
}

std::vector<std::filesystem::path> find_drop_records(const std::vector<std::filesystem::path>& paths) {
  namespace fs = std::filesystem;
  std::set<fs::path> found;
  for (const fs::path& p : paths) {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) {
      found.insert(p);
      continue;
    }
    if (!fs::is_directory(p, ec)) throw InputError(p.string(), "", "", "no such run folder or record");
    std::size_t before = found.size();
    for (auto it = fs::recursive_directory_iterator(p, fs::directory_options::skip_permission_denied, ec);
         it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (ec) break;
      if (it.depth() > 3) {
        it.disable_recursion_pending();
        continue;
      }
      if (it->is_regular_file(ec) && it->path().filename() == "record.csv") found.insert(it->path());
    }
    if (found.size() == before)
      throw InputError(p.string(), "", "", "holds no drop record (record.csv of a drop run, an ensemble's drop_NN/ or "
                                           "a sweep's points/)");
  }
  return {found.begin(), found.end()};
}

std::map<std::string, ColumnWeight> column_weights(const MeasuredCondition& m) {
  if (!m.given_weights.empty()) {
    std::map<std::string, ColumnWeight> w;
    for (const char* col : kColumns) {
      const auto it = m.given_weights.find(col);
      w[col] = it != m.given_weights.end() ? ColumnWeight{it->second, "given by the table"}
                                           : ColumnWeight{0.0, "the table gives weights, none for this column"};
    }
    return w;
  }
  // configs/measured/README.md, "The printed columns do not agree with each
  // other": zeta is consistent with k and c within ~0.05 everywhere but at
  // 87 rpm, and is the table's most trusted column; the printed fd (the
  // spectral peak) agrees with k and zeta only where the damping is low
  // (131 rpm) or at 90 % / 87 rpm, and is 1.6-2.6 times below what k and
  // zeta imply at 0 and 44 rpm; k is what the README recommends comparing
  // at 131 rpm. c follows from k and zeta: not counted twice.
  const bool light = m.rpm >= 130.0;
  const bool fd_consistent = light || (m.fill_pct == 90.0 && m.rpm == 87.0);
  std::map<std::string, ColumnWeight> w;
  w["zeta"] = {1.0, "the table's most consistent column"};
  w["fd_hz"] = fd_consistent ? ColumnWeight{1.0, "consistent with k and zeta here"}
                             : ColumnWeight{0.0, "1.6-2.6x below what k and zeta imply here: not trusted"};
  w["k_N_per_m"] = light ? ColumnWeight{1.0, "the light-damping regime, where k, zeta and fd agree"}
                         : ColumnWeight{0.0, "with fd inconsistent, k's meaning is uncertain here: not scored"};
  w["c_Ns_per_m"] = {0.0, "follows from k and zeta: not counted twice"};
  return w;
}

std::optional<double> condition_score(const std::map<std::string, double>& simulated_mean, const MeasuredCondition& m,
                                      const std::map<std::string, ColumnWeight>& weights) {
  double num = 0.0, den = 0.0;
  for (const char* col : kColumns) {
    const auto w = weights.find(col);
    const auto sim = simulated_mean.find(col);
    const double meas = measured_column(m, col);
    if (w == weights.end() || sim == simulated_mean.end() || !(w->second.weight > 0.0) || !(meas > 0.0) ||
        !(sim->second > 0.0))
      continue;
    const double l = std::log(sim->second / meas);
    num += w->second.weight * l * l;
    den += w->second.weight;
  }
  if (!(den > 0.0)) return std::nullopt;
  return std::sqrt(num / den);
}

ScoreSpread score_spread(const Comparison& cmp, int resamples, std::uint64_t seed) {
  ScoreSpread out;
  out.resamples = resamples;
  out.condition_sd.resize(cmp.conditions.size());
  // mt19937_64's sequence is fixed by the standard; the index is taken by
  // modulo (a bias below n / 2^64), not by a library distribution, whose
  // algorithm is not: the same spread on every platform.
  std::mt19937_64 gen(seed);
  double var_sum = 0.0;
  int scored = 0;
  bool all_known = true;
  for (std::size_t i = 0; i < cmp.conditions.size(); ++i) {
    const Condition& c = cmp.conditions[i];
    if (!c.score) continue;
    ++scored;
    // The units resampled: the runs where there are several, else the drops.
    std::vector<std::vector<std::size_t>> units;
    {
      std::map<std::string, std::size_t> index;
      for (std::size_t d = 0; d < c.records.size(); ++d) {
        const auto [it, fresh] = index.emplace(c.record_runs[d], index.size());
        if (fresh) units.emplace_back();
        units[it->second].push_back(d);
      }
      if (units.size() < 2) {
        units.clear();
        for (std::size_t d = 0; d < c.records.size(); ++d) units.push_back({d});
      }
    }
    const std::size_t n = units.size();
    if (n < 2 || resamples < 2) {
      all_known = false;
      continue;
    }
    std::vector<double> scores;
    for (int b = 0; b < resamples; ++b) {
      std::map<std::string, double> means;
      std::size_t drops = 0;
      for (const char* col : kColumns) means[col] = 0.0;
      for (std::size_t u = 0; u < n; ++u) {
        for (std::size_t d : units[static_cast<std::size_t>(gen() % n)]) {
          for (const char* col : kColumns) means[col] += c.drop_values.at(col)[d];
          ++drops;
        }
      }
      for (auto& [col, v] : means) v /= static_cast<double>(drops);
      if (const std::optional<double> sc = condition_score(means, c.measured, c.weights)) scores.push_back(*sc);
    }
    if (scores.size() < 2) {
      all_known = false;
      continue;
    }
    // Two passes: the one-pass sum of squares loses the small spreads.
    double mean = 0.0, var = 0.0;
    for (double v : scores) mean += v;
    mean /= static_cast<double>(scores.size());
    for (double v : scores) var += (v - mean) * (v - mean);
    var /= static_cast<double>(scores.size() - 1);
    const double sd = std::sqrt(var * static_cast<double>(n) / static_cast<double>(n - 1));
    out.condition_sd[i] = sd;
    var_sum += sd * sd;
  }
  if (scored > 0 && all_known) out.overall_sd = std::sqrt(var_sum) / scored;
  return out;
}

Comparison compare(const std::vector<std::filesystem::path>& records, const std::vector<MeasuredCondition>& measured,
                   const CompareOptions& opt) {
  opt.ident.validate();
  Comparison out;
  out.ident = opt.ident;
  for (const MeasuredCondition& m : measured) {
    Condition c;
    c.measured = m;
    c.weights = column_weights(m);
    out.conditions.push_back(c);
  }
  std::vector<std::vector<Drop>> drops(out.conditions.size());
  for (const std::filesystem::path& p : records) {
    ident::Record rec;
    try {
      rec = ident::read_record_csv(p.string());
    } catch (const InputError& e) {
      out.errors.emplace_back(p.string(), e.what());
      continue;
    }
    const auto fill = rec.meta_number("fill_pct"), rpm = rec.meta_number("rpm");
    const auto status = rec.metadata.find("status");
    if (status != rec.metadata.end() && status->second != "completed") {
      out.unmatched.push_back(p.string() + ": the drop's status is '" + status->second + "', not completed");
      continue;
    }
    if (!fill || !rpm) {
      out.unmatched.push_back(p.string() + ": no fill_pct and rpm in its metadata");
      continue;
    }
    std::size_t hit = out.conditions.size();
    for (std::size_t i = 0; i < out.conditions.size(); ++i)
      if (std::fabs(out.conditions[i].measured.fill_pct - *fill) <= opt.fill_tolerance_pct &&
          std::fabs(out.conditions[i].measured.rpm - *rpm) <= opt.rpm_tolerance)
        hit = i;
    if (hit == out.conditions.size()) {
      std::ostringstream s;
      s << p.string() << ": fill " << *fill << " %, " << *rpm << " rpm is no measured condition";
      out.unmatched.push_back(s.str());
      continue;
    }
    Drop d;
    d.file = p.string();
    try {
      d.ident = ident::identify(rec, opt.ident);
    } catch (const InputError& e) {
      out.errors.emplace_back(p.string(), e.what());
      continue;
    }
    d.record = std::move(rec);
    drops[hit].push_back(std::move(d));
  }

  double score_sum = 0.0;
  int scored = 0;
  for (std::size_t i = 0; i < out.conditions.size(); ++i) {
    Condition& c = out.conditions[i];
    const std::vector<Drop>& ds = drops[i];
    if (ds.empty()) continue;
    ++out.conditions_simulated;
    for (const Drop& d : ds) {
      c.records.push_back(d.file);
      const std::filesystem::path dir = std::filesystem::path(d.file).parent_path();
      const bool ensemble_member = dir.filename().string().rfind("drop_", 0) == 0;
      c.record_runs.push_back((ensemble_member ? dir.parent_path() : dir).string());
    }
    if (ds.size() < static_cast<std::size_t>(kMinEnsemble))
      c.note = std::to_string(ds.size()) + " drop(s): fewer than the " + std::to_string(kMinEnsemble) +
               " of an ensemble, so the interval is wide or absent (the thesis made about 30 per condition)";
    std::map<std::string, double> means;
    for (const char* col : kColumns) {
      std::vector<double>& x = c.drop_values[col];
      for (const Drop& d : ds) x.push_back(column_of(d.ident.chosen(), col));
      c.simulated[col] = stat_of(x);
      means[col] = c.simulated[col].mean;
      const double meas = measured_column(c.measured, col);
      if (meas > 0.0) c.relative_error[col] = (c.simulated[col].mean - meas) / meas;
    }
    c.score = condition_score(means, c.measured, c.weights);
    if (c.score) {
      score_sum += *c.score;
      ++scored;
    }
    // Observations.
    Observations& o = c.observed;
    double asym = 0.0;
    for (const Drop& d : ds) {
      const ident::IdentResult& r = d.ident;
      if (r.pia.params.fd_hz >= 3.0 && r.pia.params.fd_hz <= 4.5) o.fd_in_3_to_4_5_hz += 1.0;
      if (r.pia_certified) o.pia_certified += 1.0;
      if (r.pia_at_filter_floor) o.pia_at_filter_floor += 1.0;
      const std::size_t i0 = r.impact.index, i1 = std::min(d.record.size(), i0 + r.window_n);
      double hi = -1e300, lo = 1e300;
      for (std::size_t k = i0; k < i1; ++k) {
        hi = std::max(hi, d.record.accel_mps2[k]);
        lo = std::min(lo, d.record.accel_mps2[k]);
      }
      if (hi > lo) asym += (hi + lo) / (hi - lo);
    }
    const double nd = static_cast<double>(ds.size());
    o.fd_in_3_to_4_5_hz /= nd;
    o.pia_certified /= nd;
    o.pia_at_filter_floor /= nd;
    o.asymmetry_mean = asym / nd;
    o.rotation_frequency_hz = c.measured.rpm / 60.0;
    if (opt.diagnose) {
      std::vector<ident::Record> recs;
      for (const Drop& d : ds) recs.push_back(d.record);
      diagnose::DiagnoseOptions dopt;  // as `pfwheel diagnose`: its baseline is the timefit's
      dopt.ident = opt.ident;
      dopt.ident.method = ident::Method::timefit;
      try {
        const diagnose::Diagnosis g = diagnose::diagnose(recs, dopt);
        o.named_cause = g.named_cause;
        o.significant_causes = g.significant_causes;
        for (const diagnose::CandidateVerdict& v : g.verdicts)
          if (v.name == "rotation_locked") o.rotation_locked = v.significant;
      } catch (const InputError& e) {
        o.diagnosis_note = std::string("not diagnosed: ") + e.what();
      }
    } else {
      o.diagnosis_note = "not diagnosed (asked not to)";
    }
    c.differences = differences(c);
  }
  if (scored > 0) out.score = score_sum / scored;

  std::set<double> fills;
  for (const Condition& c : out.conditions) fills.insert(c.measured.fill_pct);
  for (double f : fills) {
    std::vector<const Condition*> rows;
    for (const Condition& c : out.conditions)
      if (c.measured.fill_pct == f) rows.push_back(&c);
    std::sort(rows.begin(), rows.end(), [](const Condition* a, const Condition* b) { return a->measured.rpm < b->measured.rpm; });
    out.transitions.push_back(transition_of(f, rows, opt.transition_zeta));
  }
  return out;
}

}  // namespace pfw::compare
