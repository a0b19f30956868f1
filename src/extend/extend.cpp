#include "extend/extend.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "common/atomic_file.hpp"
#include "common/format.hpp"
#include "common/input_error.hpp"
#include "common/json_text.hpp"
#include "io/candidates_file.hpp"
#include "io/config_load.hpp"
#include "io/sweep_file.hpp"
#include "sweep/sweep_runner.hpp"

namespace pfw::extend {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Keys a candidate may not set: the conditions set them, and the seed and
// the ensemble are the same for every model, so that only the ingredient
// differs between the baseline's runs and the candidate's.
const std::set<std::string> kReservedKeys{"fill.fill_pct", "wheel_test.rpm", "wheel_test.mode",
                                          "wheel_test.ensemble_drops", "time.seed"};

std::string key_of(const std::string& override_text) { return override_text.substr(0, override_text.find('=')); }

// The overrides of one condition (fill, rpm) and the ensemble size.
std::vector<std::string> condition_overrides(const compare::MeasuredCondition& m, int drops) {
  std::vector<std::string> o{"fill.fill_pct=" + format_number(m.fill_pct), "wheel_test.rpm=" + format_number(m.rpm)};
  if (drops > 0) o.push_back("wheel_test.ensemble_drops=" + std::to_string(drops));
  return o;
}

// Every candidate with every condition through the config loader, so that a
// bad override is reported against the candidates file, before anything runs.
void check_candidates(const ExtendOptions& opt, const std::vector<io::Candidate>& cands,
                      const std::vector<compare::MeasuredCondition>& measured) {
  const std::string file = opt.candidates_file.string();
  for (std::size_t i = 0; i < cands.size(); ++i) {
    const io::Candidate& c = cands[i];
    const std::string where = "[" + std::to_string(i) + "].set";
    for (std::size_t j = 0; j < c.set.size(); ++j)
      if (const std::string& s = c.set[j]; kReservedKeys.count(key_of(s)))
        throw InputError(file, where + "[" + std::to_string(j) + "] (candidate '" + c.name + "', line " +
                                   std::to_string(c.set_lines[j]) + ")",
                         s,
                         "extend sets " + key_of(s) +
                             " itself (the measured conditions, the ensemble and the seed are the same for every "
                             "model, so that only the ingredient differs)");
    for (const compare::MeasuredCondition& m : measured) {
      std::vector<std::string> o = condition_overrides(m, opt.drops);
      o.insert(o.end(), c.set.begin(), c.set.end());
      try {
        (void)io::load_wheel_config(opt.base_config, o);
      } catch (const InputError& e) {
        throw InputError(file, where + " (candidate '" + c.name + "', line " + std::to_string(c.line) + ")", "",
                         "the base config " + opt.base_config.string() + " with this candidate at fill " +
                             format_number(m.fill_pct) + " %, " + format_number(m.rpm) + " rpm: " + e.what());
      }
    }
  }
}

// A --set value as YAML: the value node as the loader will read it, a quoted
// scalar kept quoted (so "0.5" stays a string, as in a config).
void emit_value(YAML::Emitter& e, const std::string& value_text) {
  const YAML::Node n = YAML::Load(value_text);
  if (n.IsScalar() && n.Tag() == "!")
    e << YAML::DoubleQuoted << n.Scalar();
  else
    e << YAML::Flow << n;
}

// The sweep behind an extend: points model-major (the baseline, then each
// candidate), each over the measured conditions in the table's order.
std::string sweep_text(const ExtendOptions& opt, const std::vector<io::Candidate>& cands,
                       const std::vector<compare::MeasuredCondition>& measured) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "base" << YAML::Value << fs::absolute(opt.base_config).lexically_normal().string();
  e << YAML::Key << "threads_per_point" << YAML::Value << opt.threads;
  if (opt.seeds > 1) e << YAML::Key << "repeats" << YAML::Value << opt.seeds;
  e << YAML::Key << "points" << YAML::Value << YAML::BeginSeq;
  for (std::size_t model = 0; model <= cands.size(); ++model)
    for (const compare::MeasuredCondition& m : measured) {
      std::vector<std::string> o = condition_overrides(m, opt.drops);
      if (model > 0) o.insert(o.end(), cands[model - 1].set.begin(), cands[model - 1].set.end());
      e << YAML::BeginMap;
      for (const std::string& s : o) {
        const auto eq = s.find('=');
        e << YAML::Key << s.substr(0, eq) << YAML::Value;
        emit_value(e, s.substr(eq + 1));
      }
      e << YAML::EndMap;
    }
  e << YAML::EndSeq << YAML::EndMap;
  return "# Written by pfwheel extend (docs/extend.md): the base config " + opt.base_config.string() +
         " and the candidates of " + opt.candidates_file.string() + " over the measured conditions of " +
         opt.measured_file.string() + ". Points: the baseline, then each candidate, each over the conditions.\n" +
         e.c_str() + "\n";
}

std::optional<double> mean_of(const std::vector<double>& x) {
  if (x.empty()) return std::nullopt;
  double s = 0.0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

// The candidate's gain over the baseline over the conditions both scored.
void gain_of(const ModelResult& base, ModelResult& cand) {
  std::vector<double> b, c;
  double var = 0.0;
  bool spread_known = true;
  const auto& bc = base.comparison.conditions;
  const auto& cc = cand.comparison.conditions;
  for (std::size_t i = 0; i < bc.size() && i < cc.size(); ++i) {
    if (!bc[i].score || !cc[i].score) continue;
    b.push_back(*bc[i].score);
    c.push_back(*cc[i].score);
    const auto& sb = base.spread.condition_sd[i];
    const auto& sc = cand.spread.condition_sd[i];
    if (sb && sc) var += *sb * *sb + *sc * *sc;
    else spread_known = false;
  }
  cand.conditions_compared = static_cast<int>(b.size());
  if (b.empty()) {
    cand.note = "no condition scored by both the baseline and this candidate: no gain";
    return;
  }
  cand.gain = *mean_of(b) - *mean_of(c);
  if (!spread_known) {
    cand.note = "a condition with fewer than 2 drops: the gain's spread is unknown, so it is not called significant";
    return;
  }
  cand.gain_sd = std::sqrt(var) / static_cast<double>(b.size());
  cand.significant = *cand.gain > kSignificantSd * *cand.gain_sd;
  if (b.size() < bc.size())
    cand.note = "compared over " + std::to_string(b.size()) + " of " + std::to_string(bc.size()) +
                " conditions (the others not scored for one of the two models)";
}

json opt_number(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json per_condition_json(const ModelResult& m, const ModelResult* base, std::size_t seeds) {
  json a = json::array();
  const auto& cs = m.comparison.conditions;
  for (std::size_t i = 0; i < cs.size(); ++i) {
    const compare::Condition& c = cs[i];
    json row{{"fill_pct", c.measured.fill_pct},
             {"rpm", c.measured.rpm},
             {"score", opt_number(c.score)},
             {"score_sd", opt_number(m.spread.condition_sd[i])},
             {"drops", c.records.size()},
             {"runs", json::array()}};
    for (std::size_t r = i * seeds; r < (i + 1) * seeds && r < m.runs.size(); ++r) row["runs"].push_back(m.runs[r]);
    for (const char* col : {"zeta", "fd_hz", "k_N_per_m"})
      row[std::string(col)] = c.simulated.count(col) ? json(c.simulated.at(col).mean) : json(nullptr);
    if (base) {
      const std::optional<double>& b = base->comparison.conditions[i].score;
      row["baseline_score"] = opt_number(b);
      row["gain"] = b && c.score ? json(*b - *c.score) : json(nullptr);
    }
    a.push_back(row);
  }
  return a;
}

}  // namespace

ExtendReport run_extend(const ExtendOptions& opt) {
  ExtendReport r;
  r.base_config = opt.base_config.string();
  r.candidates_file = opt.candidates_file.string();
  r.measured_file = opt.measured_file.string();
  r.out_dir = opt.out_dir.string();

  // Everything checked before anything is written.
  r.measured = compare::read_measured_table(opt.measured_file);
  if (!io::is_wheel_test_config(opt.base_config))
    throw InputError(opt.base_config.string(), "wheel_test", "", "extend needs a drop test config (a wheel_test section)");
  const wheel::WheelRunConfig base = io::load_wheel_config(opt.base_config);
  if (base.drop.mode != wheel::TestMode::drop)
    throw InputError(opt.base_config.string(), "wheel_test.mode", io::to_string(base.drop.mode),
                     "extend compares drop tests: must be drop");
  r.drops_per_run = opt.drops > 0 ? opt.drops : base.drop.ensemble_drops;
  const std::vector<io::Candidate> cands = io::read_candidates_file(opt.candidates_file);
  check_candidates(opt, cands, r.measured);

  fs::create_directories(opt.out_dir);
  const fs::path sweep_file = opt.out_dir / "extend_sweep.yaml";
  r.sweep_file = sweep_file.string();
  write_text_atomic(sweep_file, sweep_text(opt, cands, r.measured));
  const io::SweepSpec spec = io::load_sweep_file(sweep_file);
  const std::size_t n_cond = r.measured.size();
  const std::size_t n_seed = static_cast<std::size_t>(std::max(1, opt.seeds));
  r.seeds = static_cast<int>(n_seed);
  if (spec.tasks.size() != (cands.size() + 1) * n_cond * n_seed)
    throw std::logic_error("extend: the sweep has " + std::to_string(spec.tasks.size()) + " tasks, expected " +
                           std::to_string((cands.size() + 1) * n_cond * n_seed));

  sweep::SweepOptions so;
  so.out_dir = opt.out_dir;
  so.jobs = opt.jobs;
  so.threads = opt.threads;
  so.quiet = opt.quiet;
  so.command_line = opt.command_line;
  so.pfwheel = opt.pfwheel;
  r.sweep_exit = opt.slurm ? sweep::run_slurm(spec, so) : sweep::run_local(spec, so);
  if (r.sweep_exit == kExitInterrupted) return r;

  compare::CompareOptions copt;
  copt.diagnose = opt.diagnose;
  auto evaluate = [&](std::size_t model, const std::string& name, const std::vector<std::string>& set) {
    ModelResult m;
    m.name = name;
    m.set = set;
    std::vector<fs::path> records;
    for (std::size_t task = model * n_cond * n_seed; task < (model + 1) * n_cond * n_seed; ++task) {
      const fs::path dir = opt.out_dir / "points" / spec.tasks[task].name;
      m.runs.push_back(dir.string());
      try {
        for (const fs::path& p : compare::find_drop_records({dir})) records.push_back(p);
      } catch (const InputError&) {
        m.failed_runs.push_back(dir.string() + ": no drop record (the run did not complete: " + dir.string() +
                                "/task.json, stderr.txt)");
      }
    }
    m.comparison = compare::compare(records, r.measured, copt);
    m.spread = compare::score_spread(m.comparison);
    return m;
  };
  r.baseline = evaluate(0, "baseline", {});
  for (std::size_t i = 0; i < cands.size(); ++i) {
    ModelResult m = evaluate(i + 1, cands[i].name, cands[i].set);
    gain_of(r.baseline, m);
    if (m.significant && (!r.gain || *m.gain > *r.gain)) {
      r.gain = m.gain;
      r.named_cause = m.name;
    }
    r.candidates.push_back(std::move(m));
  }
  if (r.named_cause) {
    const ModelResult& best = *std::find_if(r.candidates.begin(), r.candidates.end(),
                                            [&](const ModelResult& m) { return m.name == *r.named_cause; });
    for (const ModelResult& m : r.candidates) {
      if (m.name == best.name || !m.significant) continue;
      // The two candidates' scores differ by gain_best - gain_m; its sd from
      // their own spreads (the baseline's cancels).
      double var = 0.0;
      int both = 0;
      for (std::size_t i = 0; i < n_cond; ++i) {
        const auto& a = best.spread.condition_sd[i];
        const auto& b = m.spread.condition_sd[i];
        if (!best.comparison.conditions[i].score || !m.comparison.conditions[i].score || !a || !b) continue;
        var += *a * *a + *b * *b;
        ++both;
      }
      const double sd = both > 0 ? std::sqrt(var) / both : 0.0;
      if (*best.gain - *m.gain <= kSignificantSd * sd) r.indistinguishable_from.push_back(m.name);
    }
  }
  write_text_atomic(opt.out_dir / "extend.json", json_text(report_json(r)) + "\n");
  return r;
}

json report_json(const ExtendReport& r) {
  json cands = json::array();
  for (const ModelResult& m : r.candidates)
    cands.push_back({{"name", m.name},
                     {"set", m.set},
                     {"score", opt_number(m.comparison.score)},
                     {"score_sd", opt_number(m.spread.overall_sd)},
                     {"gain", opt_number(m.gain)},
                     {"gain_sd", opt_number(m.gain_sd)},
                     {"significant", m.significant},
                     {"conditions_compared", m.conditions_compared},
                     {"score_per_condition", per_condition_json(m, &r.baseline, static_cast<std::size_t>(r.seeds))},
                     {"failed_runs", m.failed_runs},
                     {"errors", m.comparison.errors.size()},
                     {"note", m.note}});
  return {{"base_config", r.base_config},
          {"candidates_file", r.candidates_file},
          {"measured_file", r.measured_file},
          {"out_dir", r.out_dir},
          {"sweep_file", r.sweep_file},
          {"drops_per_run", r.drops_per_run},
          {"score_rule",
           "compare's: per condition sqrt(sum_j w_j ln(sim_j / meas_j)^2 / sum_j w_j) of the PIA's zeta, fd and k "
           "(docs/compare.md), overall the mean over the conditions; 0 is a match"},
          {"significance_rule",
           "gain = baseline score - candidate score over the conditions both scored; significant when gain > " +
               format_number(kSignificantSd) +
               " sd, sd = sqrt(sum over conditions of both models' bootstrap score variances) / conditions "
               "(each condition's drops resampled; docs/extend.md)"},
          {"baseline_score", opt_number(r.baseline.comparison.score)},
          {"baseline_score_sd", opt_number(r.baseline.spread.overall_sd)},
          {"baseline_score_per_condition", per_condition_json(r.baseline, nullptr, static_cast<std::size_t>(r.seeds))},
          {"baseline_failed_runs", r.baseline.failed_runs},
          {"candidates", cands},
          {"named_cause", r.named_cause ? json(*r.named_cause) : json(nullptr)},
          {"indistinguishable_from", r.indistinguishable_from},
          {"seeds", r.seeds},
          {"gain", opt_number(r.gain)},
          {"sweep_exit", r.sweep_exit}};
}

std::string report_text(const ExtendReport& r) {
  std::ostringstream o;
  char b[256];
  auto num = [](const std::optional<double>& v, const char* fmt) {
    if (!v) return std::string("-");
    char t[32];
    std::snprintf(t, sizeof t, fmt, *v);
    return std::string(t);
  };
  o << "extend: " << r.base_config << " and " << r.candidates.size() << " candidate(s) of " << r.candidates_file
    << " against " << r.measured_file << " (" << r.seeds << " seed(s) x " << r.drops_per_run
    << " drop(s) per condition; runs in " << r.out_dir << "/points)\n";
  std::snprintf(b, sizeof b, "%-24s %8s %7s %8s %7s  %s\n", "model", "score", "sd", "gain", "sd", "");
  o << b;
  std::snprintf(b, sizeof b, "%-24s %8s %7s %8s %7s\n", "baseline", num(r.baseline.comparison.score, "%.3f").c_str(),
                num(r.baseline.spread.overall_sd, "%.3f").c_str(), "", "");
  o << b;
  for (const ModelResult& m : r.candidates) {
    std::snprintf(b, sizeof b, "%-24s %8s %7s %8s %7s  %s\n", m.name.c_str(), num(m.comparison.score, "%.3f").c_str(),
                  num(m.spread.overall_sd, "%.3f").c_str(), num(m.gain, "%+.3f").c_str(),
                  num(m.gain_sd, "%.3f").c_str(), m.significant ? "significant" : "");
    o << b;
    if (!m.note.empty()) o << "    note: " << m.note << "\n";
    for (const std::string& f : m.failed_runs) o << "    not completed: " << f << "\n";
  }
  o << "per condition: score; mean zeta, fd Hz, k kN/m simulated (the measured on the condition's line):\n";
  for (std::size_t i = 0; i < r.measured.size(); ++i) {
    const compare::MeasuredCondition& m = r.measured[i];
    std::snprintf(b, sizeof b, "  fill %.0f %%, %.0f rpm (zeta %.3g, fd %.3g, k %.4g)\n", m.fill_pct, m.rpm, m.zeta,
                  m.fd_hz, m.k_N_per_m / 1e3);
    o << b;
    auto row = [&](const ModelResult& mr) {
      const compare::Condition& c = mr.comparison.conditions[i];
      if (c.simulated.empty()) {
        std::snprintf(b, sizeof b, "    %-22s not simulated\n", mr.name.c_str());
      } else {
        std::snprintf(b, sizeof b, "    %-22s %7s  %.3g %.3g %.4g\n", mr.name.c_str(), num(c.score, "%.3f").c_str(),
                      c.simulated.at("zeta").mean, c.simulated.at("fd_hz").mean,
                      c.simulated.at("k_N_per_m").mean / 1e3);
      }
      o << b;
    };
    row(r.baseline);
    for (const ModelResult& mr : r.candidates) row(mr);
  }
  if (r.named_cause)
  {
    o << "named cause: " << *r.named_cause << ", gain " << num(r.gain, "%.3f") << " (significant: more than "
      << format_number(kSignificantSd) << " sd)\n";
    if (!r.indistinguishable_from.empty()) {
      o << "  but the data do not tell it apart from:";
      for (const std::string& n : r.indistinguishable_from) o << " " << n;
      o << " (their gains differ by less than " << format_number(kSignificantSd) << " sd)\n";
    }
  }
  else
    o << "named cause: none (no candidate's gain exceeds " << format_number(kSignificantSd) << " sd of its spread)\n";
  return o.str();
}

}  // namespace pfw::extend
