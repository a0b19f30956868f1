#include "io/candidates_file.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>

#include "common/input_error.hpp"
#include "io/config_schema.hpp"

namespace pfw::io {

namespace {

std::string at_line(const std::string& where, const YAML::Node& n) {
  return where + " (line " + std::to_string(n.Mark().line + 1) + ")";
}

bool plain_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (const char ch : s) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_' ||
                    ch == '-' || ch == '.';
    if (!ok) return false;
  }
  return s != "." && s != "..";
}

}  // namespace

std::vector<Candidate> read_candidates_file(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::string text;
  {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(file, "", "", "cannot open the candidates file");
    std::ostringstream t;
    t << f.rdbuf();
    text = t.str();
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(file, "line " + std::to_string(e.mark.line + 1), "", "not valid YAML: " + e.msg);
  }
  if (!root.IsSequence() || root.size() == 0)
    throw InputError(file, "", root.IsDefined() && !root.IsNull() ? schema::show(root) : "",
                     "must be a non-empty YAML list of candidates, each {name: STRING, set: [KEY.PATH=VALUE, ...]}");
  if (root.size() > kMaxCandidates)
    throw InputError(file, "", std::to_string(root.size()) + " candidates",
                     "at most " + std::to_string(kMaxCandidates) + " candidates in one file");
  std::vector<Candidate> out;
  std::set<std::string> names;
  for (std::size_t i = 0; i < root.size(); ++i) {
    const YAML::Node item = root[i];
    const std::string where = "[" + std::to_string(i) + "]";
    if (!item.IsMap())
      throw InputError(file, at_line(where, item), schema::show(item), "must be a map {name: STRING, set: [...]}");
    for (const auto& kv : item) {
      const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : schema::show(kv.first);
      if (k != "name" && k != "set")
        throw InputError(file, at_line(where + "." + k, kv.first), "", "unknown key (allowed: name, set)");
    }
    Candidate c;
    c.line = item.Mark().line + 1;
    const YAML::Node name = item["name"];
    if (!name) throw InputError(file, at_line(where + ".name", item), "", "required: the candidate's name");
    if (!name.IsScalar() || !plain_name(name.Scalar()))
      throw InputError(file, at_line(where + ".name", name), schema::show(name),
                       "must be 1-64 letters, digits, '_', '-' or '.' (it names the candidate's runs)");
    c.name = name.Scalar();
    if (c.name == "baseline")
      throw InputError(file, at_line(where + ".name", name), c.name, "is reserved for the base config's own runs");
    if (!names.insert(c.name).second)
      throw InputError(file, at_line(where + ".name", name), c.name, "a second candidate of this name");
    const YAML::Node set = item["set"];
    if (!set) throw InputError(file, at_line(where + ".set", item), "", "required: the overrides that switch it on");
    if (!set.IsSequence() || set.size() == 0)
      throw InputError(file, at_line(where + ".set", set), schema::show(set),
                       "must be a non-empty list of KEY.PATH=VALUE (as pfwheel run --set)");
    for (std::size_t j = 0; j < set.size(); ++j) {
      const YAML::Node o = set[j];
      const std::string w = where + ".set[" + std::to_string(j) + "]";
      if (!o.IsScalar()) throw InputError(file, at_line(w, o), schema::show(o), "must be a string KEY.PATH=VALUE");
      const std::string s = o.Scalar();
      const auto eq = s.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == s.size())
        throw InputError(file, at_line(w, o), s, "must be KEY.PATH=VALUE (as pfwheel run --set)");
      c.set.push_back(s);
      c.set_lines.push_back(o.Mark().line + 1);
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace pfw::io
