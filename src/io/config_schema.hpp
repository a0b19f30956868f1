#pragma once
// Table-driven config schema: one row per key says its name, type, whether it
// is required, its range rule and the struct member it fills. The same table
// drives reading and validation (read), --set path checking (SectionInfo::find)
// and the generated key reference (docs/config_reference.md). A new key is one
// row; a new section is one Section<T> and one .section()/.list() row in its
// parent (see scene_schema() in config_load.cpp).
//
// Defaults are not repeated here: an optional key that is absent leaves the
// member as the struct's own initialiser (src/core/scene_config.hpp is the one
// place defaults live); the reference renders them from a default-constructed T.
//
// Private to src/io: includes yaml-cpp, never included by core or physics code.
#include "common/format.hpp"
#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/input_error.hpp"
#include "pfw/kernels/vec3.hpp"

namespace pfw::io::schema {

// Where values come from, for messages and relative paths.
struct Context {
  std::string file;                     // the config file, as given
  std::filesystem::path base_dir;       // relative file paths resolve here
  std::set<std::string> overridden;     // key paths set by --set

  [[noreturn]] void fail(const std::string& path, const std::string& value,
                         std::string rule) const {
    if (overridden.count(path) != 0) rule += " (value from --set)";
    throw InputError(file, path, value, std::move(rule));
  }
};

// The node as text for messages: a scalar as written, anything else in flow style.
std::string show(const YAML::Node& node);
using pfw::format_number;  // shortest decimal text that reads back as exactly v (common/format.hpp)
std::string join(const std::vector<std::string>& items, const std::string& sep);

// Range rule on a number; text completes "must be ...".
struct Rule {
  std::function<bool(double)> ok;
  std::string text;  // "" = any finite value
};
inline Rule any() { return {[](double) { return true; }, ""}; }
inline Rule gt(double a) { return {[a](double v) { return v > a; }, "> " + format_number(a)}; }
inline Rule ge(double a) { return {[a](double v) { return v >= a; }, ">= " + format_number(a)}; }
// [a, b) and (a, b]
inline Rule closed_open(double a, double b) {
  return {[a, b](double v) { return v >= a && v < b; },
          "in [" + format_number(a) + ", " + format_number(b) + ")"};
}
inline Rule open_closed(double a, double b) {
  return {[a, b](double v) { return v > a && v <= b; },
          "in (" + format_number(a) + ", " + format_number(b) + "]"};
}

enum class Need { required, optional };
// A vector that is a direction is refused when zero and normalised.
enum class VecKind { any, direction };

using Vec3 = std::array<double, 3>;
inline Vec3 as_array(const Vec3& v) { return v; }
inline Vec3 as_array(const k::Vec3& v) { return {v.x, v.y, v.z}; }

class SectionInfo;

// The untyped description of one key (for docs and --set paths).
struct KeyInfo {
  std::string key;
  std::string type;                 // "number", "integer", "boolean", "string", ...
  bool required = false;
  std::string default_text;         // rendered from a default-constructed struct
  std::string rule;                 // "> 0", "in (0, 1]", "" = none
  std::string doc;
  const SectionInfo* child = nullptr;   // section and list keys
  bool is_list = false;
  std::size_t min_items = 0;            // list keys
  // A section with a discriminator key (walls: kind; particles: fill) can
  // limit a key to some of its values, and require it for some.
  std::vector<std::string> only_when;
  std::vector<std::string> required_when;
  // The key that gives the same setting in other units (Section::exclusive):
  // a --set of this key removes that one from the config.
  std::string same_setting_as;
};

inline KeyInfo make_key(std::string key, std::string type, bool required, std::string default_text,
                        std::string rule, std::string doc) {
  KeyInfo k;
  k.key = std::move(key);
  k.type = std::move(type);
  k.required = required;
  k.default_text = std::move(default_text);
  k.rule = std::move(rule);
  k.doc = std::move(doc);
  return k;
}

class SectionInfo {
public:
  virtual ~SectionInfo() = default;
  const std::vector<KeyInfo>& keys() const { return keys_; }
  const KeyInfo* find(const std::string& key) const {
    for (const auto& k : keys_)
      if (k.key == key) return &k;
    return nullptr;
  }
  std::vector<std::string> key_names() const {
    std::vector<std::string> out;
    for (const auto& k : keys_) out.push_back(k.key);
    return out;
  }
  const std::string& discriminator() const { return discriminator_; }

protected:
  std::vector<KeyInfo> keys_;
  std::string discriminator_;
};

// Leaf readers, shared by every section. Each throws through ctx.fail with the
// key path, the value as written and the rule.
double read_number(const YAML::Node& n, const Context& ctx, const std::string& path, const Rule& rule);
std::int64_t read_int64(const YAML::Node& n, const Context& ctx, const std::string& path,
                        std::int64_t lo, std::int64_t hi);
bool read_bool(const YAML::Node& n, const Context& ctx, const std::string& path);
std::string read_string(const YAML::Node& n, const Context& ctx, const std::string& path);
Vec3 read_vec3(const YAML::Node& n, const Context& ctx, const std::string& path, VecKind kind);
// An existing regular file; returns its absolute path (relative to ctx.base_dir).
std::string read_file_path(const YAML::Node& n, const Context& ctx, const std::string& path);
// The keys of a map node in file order; refuses non-maps and duplicate keys.
// A null node (a key with nothing after it) is an empty map.
std::vector<std::pair<std::string, YAML::Node>> map_entries(const YAML::Node& n, const Context& ctx,
                                                            const std::string& path);

inline std::string child_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

// The typed section: a table of keys bound to members of T.
template <class T>
class Section : public SectionInfo {
public:
  using Reader = std::function<void(const YAML::Node&, T&, const Context&, const std::string&)>;
  // A rule across keys, run after every key of the section is read.
  using Check = std::function<void(T&, const Context&, const std::string& path)>;

  Section& number(std::string key, double T::*m, Need need, Rule rule, std::string doc) {
    std::string rtext = rule.text;
    return add(make_key(std::move(key), "number", need == Need::required, format_number(T{}.*m), rtext, std::move(doc)),
               [m, rule](const YAML::Node& n, T& t, const Context& c, const std::string& p) {
                 t.*m = read_number(n, c, p, rule);
               });
  }

  template <class I>
  Section& integer(std::string key, I T::*m, Need need, I lo, std::string doc) {
    static_assert(std::is_integral_v<I>);
    const auto hi = static_cast<std::int64_t>(
        std::min<std::uintmax_t>(std::numeric_limits<I>::max(), std::numeric_limits<std::int64_t>::max()));
    const auto lo64 = static_cast<std::int64_t>(lo);
    return add(make_key(std::move(key), "integer", need == Need::required, std::to_string(T{}.*m),
                ">= " + std::to_string(lo64), std::move(doc)),
               [m, lo64, hi](const YAML::Node& n, T& t, const Context& c, const std::string& p) {
                 t.*m = static_cast<I>(read_int64(n, c, p, lo64, hi));
               });
  }

  // A list of numbers, each checked against rule.
  Section& numbers(std::string key, std::vector<double> T::*m, Need need, Rule rule, std::string doc) {
    std::string def = "[";
    const T defaults{};
    for (double v : defaults.*m) def += (def.size() > 1 ? ", " : "") + format_number(v);
    def += "]";
    return add(make_key(std::move(key), "list of numbers", need == Need::required, def, rule.text, std::move(doc)),
               [m, rule](const YAML::Node& n, T& t, const Context& c, const std::string& p) {
                 if (!n.IsSequence()) c.fail(p, show(n), "must be a list of numbers");
                 (t.*m).clear();
                 for (std::size_t i = 0; i < n.size(); ++i)
                   (t.*m).push_back(read_number(n[i], c, p + "[" + std::to_string(i) + "]", rule));
               });
  }

  Section& boolean(std::string key, bool T::*m, std::string doc) {
    return add(make_key(std::move(key), "boolean", false, (T{}.*m) ? "true" : "false", "", std::move(doc)),
               [m](const YAML::Node& n, T& t, const Context& c, const std::string& p) {
                 t.*m = read_bool(n, c, p);
               });
  }

  Section& text(std::string key, std::string T::*m, Need need, std::string doc) {
    return add(make_key(std::move(key), "string", need == Need::required, T{}.*m, "non-empty", std::move(doc)),
               [m](const YAML::Node& n, T& t, const Context& c, const std::string& p) {
                 t.*m = read_string(n, c, p);
               });
  }

  Section& file(std::string key, std::string T::*m, Need need, std::string doc) {
    return add(make_key(std::move(key), "file path", need == Need::required, T{}.*m,
                "an existing file, relative to the config file", std::move(doc)),
               [m](const YAML::Node& n, T& t, const Context& c, const std::string& p) {
                 t.*m = read_file_path(n, c, p);
               });
  }

  // V: Vec3 (std::array) or k::Vec3, the kernels' vector.
  template <class V>
  Section& vec3(std::string key, V T::*m, Need need, VecKind kind, std::string doc) {
    const Vec3 d = as_array(T{}.*m);
    return add(make_key(std::move(key), "[x, y, z]", need == Need::required,
                "[" + format_number(d[0]) + ", " + format_number(d[1]) + ", " + format_number(d[2]) + "]",
                kind == VecKind::direction ? "non-zero; normalised" : "", std::move(doc)),
               [m, kind](const YAML::Node& n, T& t, const Context& c, const std::string& p) {
                 const Vec3 v = read_vec3(n, c, p, kind);
                 t.*m = V{v[0], v[1], v[2]};
               });
  }

  // An enumeration: the names in `choices` are the only values allowed.
  template <class E>
  Section& choice(std::string key, E T::*m, Need need, std::vector<std::pair<std::string, E>> choices,
                  std::string doc) {
    std::vector<std::string> names;
    std::string def;
    for (const auto& [name, value] : choices) {
      names.push_back(name);
      if (value == T{}.*m) def = name;
    }
    const std::string rule = "one of " + join(names, ", ");
    return add(make_key(std::move(key), "choice", need == Need::required, def, rule, std::move(doc)),
               [m, choices, rule](const YAML::Node& n, T& t, const Context& c, const std::string& p) {
                 const std::string s = read_string(n, c, p);
                 for (const auto& [name, value] : choices)
                   if (name == s) { t.*m = value; return; }
                 c.fail(p, s, "must be " + rule);
               });
  }

  // Marks the last key added as the section's discriminator (read first).
  Section& discriminates() {
    discriminator_ = keys_.back().key;
    return *this;
  }
  // Limits the last key added to some discriminator values / requires it for some.
  Section& when(std::vector<std::string> only, std::vector<std::string> required = {}) {
    keys_.back().only_when = std::move(only);
    keys_.back().required_when = std::move(required);
    return *this;
  }

  template <class S>
  Section& section(std::string key, S T::*m, Need need, const Section<S>& child, std::string doc) {
    KeyInfo k = make_key(std::move(key), "section", need == Need::required, "", "", std::move(doc));
    k.child = &child;
    return add(std::move(k), [m, &child](const YAML::Node& n, T& t, const Context& c, const std::string& p) {
      child.read(n, t.*m, c, p);
    });
  }

  template <class S>
  Section& list(std::string key, std::vector<S> T::*m, std::size_t min_items, const Section<S>& child,
                std::string doc) {
    KeyInfo k = make_key(std::move(key), "list of sections", min_items > 0, "[]",
              min_items > 0 ? "at least " + std::to_string(min_items) + " item(s)" : "", std::move(doc));
    k.child = &child;
    k.is_list = true;
    k.min_items = min_items;
    return add(std::move(k),
               [m, &child, min_items](const YAML::Node& n, T& t, const Context& c, const std::string& p) {
                 if (!n.IsNull() && !n.IsSequence()) c.fail(p, show(n), "must be a list");
                 if (n.size() < min_items)
                   c.fail(p, show(n), "must have at least " + std::to_string(min_items) + " item(s)");
                 (t.*m).clear();
                 for (std::size_t i = 0; i < n.size(); ++i) {
                   S item{};
                   child.read(n[i], item, c, p + "[" + std::to_string(i) + "]");
                   (t.*m).push_back(std::move(item));
                 }
               });
  }

  Section& check(Check fn) {
    checks_.push_back(std::move(fn));
    return *this;
  }

  // Two keys that give one setting in other units (a cadence in simulated
  // time and in steps): a section gives one of them; a --set of either
  // replaces the file's (KeyInfo::same_setting_as).
  Section& exclusive(const std::string& key, const std::string& other) {
    if (index_of(key) == keys_.size() || index_of(other) == keys_.size())
      throw std::logic_error("Section::exclusive: " + key + " and " + other + " must both be keys of the section");
    keys_[index_of(key)].same_setting_as = other;
    keys_[index_of(other)].same_setting_as = key;
    return *this;
  }

  // A key that no longer exists: a config that still gives it is refused
  // with `why` (what replaces it), not as an unknown key.
  Section& retired(std::string key, std::string why) {
    retired_.emplace_back(std::move(key), std::move(why));
    return *this;
  }

  // Reads and validates `node` (a map) into `out`; `path` is the node's key path.
  void read(const YAML::Node& node, T& out, const Context& ctx, const std::string& path) const {
    const auto entries = map_entries(node, ctx, path);
    std::map<std::string, YAML::Node> given;
    for (const auto& [key, value] : entries) {
      for (const auto& [gone, why] : retired_)
        if (key == gone) ctx.fail(child_path(path, key), "", "retired key: " + why);
      if (find(key) == nullptr)
        ctx.fail(child_path(path, key), "", "unknown key (allowed: " + join(key_names(), ", ") + ")");
      given.emplace(key, value);
    }
    // One setting in two units: one of the two keys (a --set of either has
    // removed the other from the tree).
    for (const KeyInfo& k : keys_) {
      if (k.same_setting_as.empty() || index_of(k.key) > index_of(k.same_setting_as)) continue;  // each pair once
      const auto a = given.find(k.same_setting_as), b = given.find(k.key);
      if (a != given.end() && b != given.end())
        ctx.fail(child_path(path, k.key), show(b->second),
                 "cannot be given beside " + child_path(path, k.same_setting_as) + " = " + show(a->second) +
                     " (the same setting in other units): give one of the two");
    }
    // The discriminator first: it decides which of the other keys apply.
    std::string disc;
    if (!discriminator_.empty()) {
      const std::size_t i = index_of(discriminator_);
      const std::string dpath = child_path(path, discriminator_);
      if (auto it = given.find(discriminator_); it != given.end()) {
        readers_[i](it->second, out, ctx, dpath);
        disc = read_string(it->second, ctx, dpath);
      } else if (keys_[i].required) {
        ctx.fail(dpath, "", "required key is missing");
      } else {
        disc = keys_[i].default_text;
      }
    }
    for (std::size_t i = 0; i < keys_.size(); ++i) {
      const KeyInfo& k = keys_[i];
      if (k.key == discriminator_) continue;
      const std::string kpath = child_path(path, k.key);
      const bool applies = k.only_when.empty() || contains(k.only_when, disc);
      auto it = given.find(k.key);
      if (it != given.end()) {
        if (!applies)
          ctx.fail(kpath, "", "applies only when " + discriminator_ + " is " + join(k.only_when, " or "));
        readers_[i](it->second, out, ctx, kpath);
      } else if (k.required || contains(k.required_when, disc)) {
        ctx.fail(kpath, "", std::string("required ") + (k.child ? "section" : "key") +
                                " is missing" + (k.required ? "" : " (" + discriminator_ + " is " + disc + ")"));
      }
    }
    for (const auto& fn : checks_) fn(out, ctx, path);
  }

private:
  Section& add(KeyInfo k, Reader r) {
    keys_.push_back(std::move(k));
    readers_.push_back(std::move(r));
    return *this;
  }
  std::size_t index_of(const std::string& key) const {
    for (std::size_t i = 0; i < keys_.size(); ++i)
      if (keys_[i].key == key) return i;
    return keys_.size();
  }
  static bool contains(const std::vector<std::string>& v, const std::string& s) {
    for (const auto& x : v)
      if (x == s) return true;
    return false;
  }

  std::vector<Reader> readers_;
  std::vector<Check> checks_;
  std::vector<std::pair<std::string, std::string>> retired_;
};

// The key reference as Markdown: one table per section, in table order.
std::string reference_markdown(const SectionInfo& root, const std::string& root_name);

}  // namespace pfw::io::schema
