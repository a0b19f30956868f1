#include "io/config_schema.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <system_error>

namespace pfw::io::schema {

std::string show(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "";
  if (node.IsScalar()) return node.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << node;
  return e.c_str();
}


std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

namespace {

// A plain (unquoted) scalar: a quoted "0.5" is a string in YAML and is refused
// where a number is expected, so a typo cannot hide behind quotes.
bool plain_scalar(const YAML::Node& n) { return n.IsScalar() && n.Tag() != "!"; }

}  // namespace

double read_number(const YAML::Node& n, const Context& ctx, const std::string& path, const Rule& rule) {
  const std::string what = rule.text.empty() ? "must be a number" : "must be a number " + rule.text;
  if (!plain_scalar(n)) ctx.fail(path, show(n), what);
  const std::string& s = n.Scalar();
  double v = 0.0;
  const char* first = s.data();
  const char* last = s.data() + s.size();
  if (first != last && *first == '+') ++first;  // YAML allows a leading '+'; from_chars does not
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last || !std::isfinite(v)) ctx.fail(path, s, what);
  if (!rule.ok(v)) ctx.fail(path, s, "must be " + rule.text);
  return v;
}

std::int64_t read_int64(const YAML::Node& n, const Context& ctx, const std::string& path,
                        std::int64_t lo, std::int64_t hi) {
  const std::string what = "must be an integer >= " + std::to_string(lo);
  if (!plain_scalar(n)) ctx.fail(path, show(n), what);
  const std::string& s = n.Scalar();
  std::int64_t v = 0;
  const char* first = s.data();
  const char* last = s.data() + s.size();
  if (first != last && *first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec == std::errc::result_out_of_range) ctx.fail(path, s, "must be at most " + std::to_string(hi));
  if (ec != std::errc() || ptr != last) ctx.fail(path, s, what);
  if (v < lo) ctx.fail(path, s, "must be >= " + std::to_string(lo));
  if (v > hi) ctx.fail(path, s, "must be at most " + std::to_string(hi));
  return v;
}

bool read_bool(const YAML::Node& n, const Context& ctx, const std::string& path) {
  // YAML 1.2 core schema booleans only (not yes/no/on/off).
  if (plain_scalar(n)) {
    const std::string& s = n.Scalar();
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
  }
  ctx.fail(path, show(n), "must be true or false");
}

std::string read_string(const YAML::Node& n, const Context& ctx, const std::string& path) {
  if (!n.IsScalar() || n.Scalar().empty()) ctx.fail(path, show(n), "must be a non-empty string");
  return n.Scalar();
}

Vec3 read_vec3(const YAML::Node& n, const Context& ctx, const std::string& path, VecKind kind) {
  if (!n.IsSequence() || n.size() != 3) ctx.fail(path, show(n), "must be a list of exactly 3 numbers");
  Vec3 v{};
  for (std::size_t i = 0; i < 3; ++i)
    v[i] = read_number(n[i], ctx, path + "[" + std::to_string(i) + "]", any());
  if (kind == VecKind::direction) {
    const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(len > 0.0)) ctx.fail(path, show(n), "must be a non-zero direction");
    for (double& x : v) x /= len;
  }
  return v;
}

std::string read_file_path(const YAML::Node& n, const Context& ctx, const std::string& path) {
  const std::string s = read_string(n, ctx, path);
  std::filesystem::path p(s);
  if (p.is_relative()) p = ctx.base_dir / p;
  p = std::filesystem::absolute(p).lexically_normal();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec))
    ctx.fail(path, s, "must name an existing file (looked for " + p.string() + ")");
  return p.string();
}

std::vector<std::pair<std::string, YAML::Node>> map_entries(const YAML::Node& n, const Context& ctx,
                                                            const std::string& path) {
  std::vector<std::pair<std::string, YAML::Node>> out;
  if (!n.IsDefined() || n.IsNull()) return out;
  if (!n.IsMap()) ctx.fail(path.empty() ? "line 1" : path, show(n), "must be a map of keys");
  for (const auto& kv : n) {
    if (!kv.first.IsScalar()) ctx.fail(path, show(kv.first), "keys must be plain names");
    const std::string key = kv.first.Scalar();
    for (const auto& [k, v] : out)
      if (k == key) ctx.fail(child_path(path, key), "", "key given twice");
    out.emplace_back(key, kv.second);
  }
  return out;
}

namespace {

// prefix: the key path of the section ("" at the top level).
void reference_section(const SectionInfo& s, const std::string& title, const std::string& prefix,
                       std::ostringstream& out) {
  out << "### " << title << "\n\n";
  if (!s.discriminator().empty())
    out << "Which keys apply depends on `" << s.discriminator() << "`.\n\n";
  out << "| key | type | required | default | rule | meaning |\n|---|---|---|---|---|---|\n";
  std::vector<std::pair<std::string, const SectionInfo*>> children;
  for (const auto& k : s.keys()) {
    std::string req = k.required ? "yes" : "no";
    if (!k.required_when.empty()) req = "if " + s.discriminator() + " is " + join(k.required_when, " or ");
    std::string doc = k.doc;
    if (!k.only_when.empty())
      doc += " (only when " + s.discriminator() + " is " + join(k.only_when, " or ") + ")";
    std::string def = k.required || !k.required_when.empty() ? "" : k.default_text;
    if (!def.empty()) def = "`" + def + "`";
    out << "| `" << k.key << "` | " << k.type << " | " << req << " | " << def << " | " << k.rule << " | "
        << doc << " |\n";
    if (k.child) children.emplace_back(child_path(prefix, k.key) + (k.is_list ? "[i]" : ""), k.child);
  }
  out << "\n";
  for (const auto& [cpath, child] : children) reference_section(*child, "`" + cpath + "`", cpath, out);
}

}  // namespace

std::string reference_markdown(const SectionInfo& root, const std::string& root_name) {
  std::ostringstream out;
  reference_section(root, root_name, "", out);
  return out.str();
}

}  // namespace pfw::io::schema
