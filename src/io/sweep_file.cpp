#include "io/sweep_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "common/input_error.hpp"
#include "io/config_load.hpp"
#include "io/config_schema.hpp"

namespace pfw::io {

namespace {

// The most runs one sweep may have: far beyond any study here (the full map
// is 144), and a bound on what a 1 kB file can make the loader allocate.
constexpr std::int64_t kMaxTasks = 100000;

const std::set<std::string> kTopKeys{"base", "grid", "points", "repeats", "threads_per_point", "slurm"};
const std::set<std::string> kSlurmKeys{"partition", "time_limit", "mem_mb", "extra_args"};

// A value as --set text: flow YAML, a quoted scalar kept quoted (so "0.5"
// stays the string the user wrote and the loader refuses it where a number
// belongs, as it does in a config).
std::string value_text(const YAML::Node& n) {
  if (n.IsScalar() && n.Tag() == "!") {
    YAML::Emitter e;
    e << YAML::DoubleQuoted << n.Scalar();
    return e.c_str();
  }
  return schema::show(n);
}

std::string where_of(const std::string& section, std::size_t index, const std::string& key) {
  return section == "grid" ? "grid." + key : "points[" + std::to_string(index) + "]." + key;
}

std::int64_t read_int(const YAML::Node& n, const std::string& file, const std::string& key, std::int64_t min,
                      std::int64_t max) {
  std::int64_t v = 0;
  bool ok = n.IsScalar() && n.Tag() != "!";
  if (ok) {
    try {
      std::size_t used = 0;
      v = std::stoll(n.Scalar(), &used);
      ok = used == n.Scalar().size();
    } catch (const std::exception&) {
      ok = false;
    }
  }
  if (!ok || v < min || v > max)
    throw InputError(file, key, schema::show(n),
                     "must be a whole number in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  return v;
}

std::string read_string(const YAML::Node& n, const std::string& file, const std::string& key) {
  if (!n.IsScalar()) throw InputError(file, key, schema::show(n), "must be a string");
  return n.Scalar();
}

// A map key as text; a key that is a list or a map is refused.
std::string key_text(const YAML::Node& key, const std::string& file, const std::string& section) {
  if (!key.IsScalar())
    throw InputError(file, section, schema::show(key), "keys must be plain names (key paths), not lists or maps");
  return key.Scalar();
}

// A point's (key, value node) pairs, checked for shape (not yet for meaning).
using PointValues = std::vector<std::pair<std::string, YAML::Node>>;

std::vector<PointValues> grid_points(const YAML::Node& grid, const std::string& file) {
  if (!grid.IsMap() || grid.size() == 0)
    throw InputError(file, "grid", schema::show(grid), "must be a map of key paths to non-empty lists of values");
  std::vector<std::pair<std::string, std::vector<YAML::Node>>> axes;
  for (const auto& kv : grid) {
    const std::string key = key_text(kv.first, file, "grid");
    const YAML::Node& vals = kv.second;
    if (!vals.IsSequence() || vals.size() == 0)
      throw InputError(file, "grid." + key, schema::show(vals), "must be a non-empty list of values");
    std::vector<YAML::Node> v(vals.begin(), vals.end());
    axes.emplace_back(key, std::move(v));
  }
  std::int64_t count = 1;  // the product's size, checked before it is built
  for (const auto& [key, vals] : axes) {
    count *= static_cast<std::int64_t>(vals.size());
    if (count > kMaxTasks)
      throw InputError(file, "grid", "", "the grid's product has more than " + std::to_string(kMaxTasks) +
                                             " points (split the sweep)");
  }
  std::vector<PointValues> out{{}};
  for (const auto& [key, vals] : axes) {  // row-major: the first key varies slowest
    std::vector<PointValues> next;
    for (const PointValues& p : out)
      for (const YAML::Node& v : vals) {
        PointValues q = p;
        q.emplace_back(key, v);
        next.push_back(std::move(q));
      }
    out = std::move(next);
  }
  return out;
}

// Loads the base with the overrides, as `pfwheel run` would; returns its seed.
std::uint64_t check_config(const SweepSpec& s, const std::vector<std::string>& overrides) {
  if (s.wheel_test) return load_wheel_config(s.base_config, overrides).time.seed;
  return load_scene_config(s.base_config, overrides).time.seed;
}

// The node at a --set key path (a.b[2].c) in a YAML tree, or an undefined one.
YAML::Node node_at(YAML::Node cur, const std::string& path) {
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) {
    long index = -1;
    if (const auto b = part.find('['); b != std::string::npos) {
      index = std::strtol(part.c_str() + b + 1, nullptr, 10);
      part.erase(b);
    }
    if (!cur.IsMap() || !cur[part]) return YAML::Node(YAML::NodeType::Undefined);
    cur.reset(cur[part]);
    if (index >= 0) {
      if (!cur.IsSequence() || static_cast<std::size_t>(index) >= cur.size())
        return YAML::Node(YAML::NodeType::Undefined);
      cur.reset(cur[static_cast<std::size_t>(index)]);
    }
  }
  return cur;
}

}  // namespace

SweepSpec load_sweep_file(const std::filesystem::path& path) {
  SweepSpec s;
  s.file = path;
  const std::string file = path.string();
  {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(file, "", "", "cannot open the sweep file");
    std::ostringstream t;
    t << f.rdbuf();
    s.text = t.str();
  }
  YAML::Node root;
  try {
    root = YAML::Load(s.text);
  } catch (const YAML::ParserException& e) {
    throw InputError(file, "line " + std::to_string(e.mark.line + 1), "", "not valid YAML: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(file, "", "", "must be a map with base: and grid: and/or points:");
  for (const auto& kv : root) {
    const std::string k = key_text(kv.first, file, "");
    if (kTopKeys.count(k) == 0)
      throw InputError(file, k, "", "unknown sweep key (allowed: base, grid, points, repeats, threads_per_point, slurm)");
  }
  if (!root["base"]) throw InputError(file, "base", "", "required: the config every point starts from");
  const std::string base = read_string(root["base"], file, "base");
  s.base_config = std::filesystem::path(base).is_absolute() ? std::filesystem::path(base)
                                                            : std::filesystem::absolute(path).parent_path() / base;
  s.base_config = s.base_config.lexically_normal();
  if (!std::filesystem::is_regular_file(s.base_config))
    throw InputError(file, "base", base, "no such config file (" + s.base_config.string() + ")");
  s.wheel_test = is_wheel_test_config(s.base_config);
  if (root["repeats"]) s.repeats = static_cast<int>(read_int(root["repeats"], file, "repeats", 1, kMaxTasks));
  if (root["threads_per_point"])
    s.threads_per_point = static_cast<int>(read_int(root["threads_per_point"], file, "threads_per_point", 1, 1024));
  if (const YAML::Node sl = root["slurm"]) {
    if (!sl.IsMap()) throw InputError(file, "slurm", schema::show(sl), "must be a map");
    for (const auto& kv : sl)
      if (kSlurmKeys.count(key_text(kv.first, file, "slurm")) == 0)
        throw InputError(file, "slurm." + kv.first.Scalar(), "",
                         "unknown key (allowed: partition, time_limit, mem_mb, extra_args)");
    if (sl["partition"]) s.slurm.partition = read_string(sl["partition"], file, "slurm.partition");
    if (sl["time_limit"]) s.slurm.time_limit = read_string(sl["time_limit"], file, "slurm.time_limit");
    if (sl["mem_mb"]) s.slurm.mem_mb = read_int(sl["mem_mb"], file, "slurm.mem_mb", 1, std::int64_t{1} << 40);
    if (const YAML::Node ex = sl["extra_args"]) {
      if (!ex.IsSequence()) throw InputError(file, "slurm.extra_args", schema::show(ex), "must be a list of strings");
      for (std::size_t i = 0; i < ex.size(); ++i)
        s.slurm.extra_args.push_back(read_string(ex[i], file, "slurm.extra_args[" + std::to_string(i) + "]"));
    }
  }

  // The points, each remembered with where it came from for messages.
  struct Source {
    std::string section;
    std::size_t index;
  };
  std::vector<PointValues> points;
  std::vector<Source> sources;
  if (!root["grid"] && !root["points"]) throw InputError(file, "", "", "needs grid: and/or points:");
  if (const YAML::Node g = root["grid"])
    for (PointValues& p : grid_points(g, file)) {
      points.push_back(std::move(p));
      sources.push_back({"grid", 0});
    }
  if (const YAML::Node pts = root["points"]) {
    if (!pts.IsSequence() || pts.size() == 0)
      throw InputError(file, "points", schema::show(pts), "must be a non-empty list of maps {key.path: value}");
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const YAML::Node& p = pts[i];
      if (!p.IsMap() || p.size() == 0)
        throw InputError(file, "points[" + std::to_string(i) + "]", schema::show(p),
                         "must be a non-empty map {key.path: value}");
      PointValues v;
      for (const auto& kv : p) v.emplace_back(key_text(kv.first, file, "points[" + std::to_string(i) + "]"), kv.second);
      points.push_back(std::move(v));
      sources.push_back({"points", i});
    }
  }

  if (static_cast<std::int64_t>(points.size()) * s.repeats > kMaxTasks)
    throw InputError(file, "repeats", std::to_string(s.repeats),
                     std::to_string(points.size()) + " points x " + std::to_string(s.repeats) + " repeats is more than " +
                         std::to_string(kMaxTasks) + " runs (split the sweep)");
  std::map<std::string, std::size_t> seen;  // a point's values as text -> its number
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::vector<std::pair<std::string, std::string>> inputs;
    std::vector<std::string> overrides;
    std::string signature;
    for (const auto& [key, node] : points[i]) {
      if (key.size() > 256)  // the config loader's bound on a key path, named here
        throw InputError(file, where_of(sources[i].section, sources[i].index, key.substr(0, 40) + "..."), "",
                         "key path longer than 256 characters");
      if (key == "time.seed" && s.repeats > 1)
        throw InputError(file, where_of(sources[i].section, sources[i].index, key), value_text(node),
                         "time.seed is set by repeats (base seed + 0 .. repeats - 1): sweep it with repeats: 1");
      inputs.emplace_back(key, value_text(node));
      overrides.push_back(key + "=" + value_text(node));
      signature += key + "=" + value_text(node) + "\n";
      if (std::find(s.keys.begin(), s.keys.end(), key) == s.keys.end()) s.keys.push_back(key);
    }
    if (auto [it, fresh] = seen.emplace(signature, i); !fresh)
      throw InputError(file, sources[i].section == "grid" ? "grid" : "points[" + std::to_string(sources[i].index) + "]",
                       "", "repeats point " + std::to_string(it->second + 1) + ": every point must differ");
    std::uint64_t seed = 0;
    try {
      seed = check_config(s, overrides);
    } catch (const InputError& e) {
      // A point's own value (its key as where, or its --set text) or the base's.
      for (const auto& [key, value] : inputs)
        if (e.where() == key || e.where() == "--set " + key + "=" + value ||
            e.where().rfind(key + "[", 0) == 0 || e.where().rfind(key + ".", 0) == 0) {
          std::string rule = e.rule();
          if (const auto pos = rule.find(" (value from --set)"); pos != std::string::npos) rule.erase(pos);
          throw InputError(file, where_of(sources[i].section, sources[i].index, key), value,
                           rule + " (point " + std::to_string(i + 1) + " of base " + s.base_config.filename().string() +
                               (e.where() == key || e.where().rfind("--set", 0) == 0 ? "" : ", at " + e.where()) + ")");
        }
      throw InputError(file, "base", base, std::string("the base config has an error: ") + e.what());
    }
    for (int r = 0; r < s.repeats; ++r) {
      SweepTask t;
      t.point = static_cast<int>(i);
      t.repeat = r;
      char name[32];
      if (s.repeats > 1)
        std::snprintf(name, sizeof name, "p%04zu_r%d", i + 1, r + 1);
      else
        std::snprintf(name, sizeof name, "p%04zu", i + 1);
      t.name = name;
      t.inputs = inputs;
      t.overrides = overrides;
      t.seed = seed + static_cast<std::uint64_t>(r);
      if (s.repeats > 1) t.overrides.push_back("time.seed=" + std::to_string(t.seed));
      s.tasks.push_back(std::move(t));
    }
  }
  // The base's own values of the swept keys (it loaded above, so it parses).
  std::ifstream bf(s.base_config, std::ios::binary);
  std::ostringstream bt;
  bt << bf.rdbuf();
  const YAML::Node base_root = YAML::Load(bt.str());
  for (const std::string& key : s.keys)
    if (const YAML::Node v = node_at(base_root, key); v.IsDefined() && !v.IsNull()) s.base_values[key] = value_text(v);
  return s;
}

}  // namespace pfw::io
