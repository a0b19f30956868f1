#include "ident/record.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "common/units.hpp"

namespace pfw::ident {
namespace {

std::string trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return std::string(s.substr(a, b - a));
}

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const auto pos = line.find(',', start);
    out.push_back(trim(std::string_view(line).substr(start, pos == std::string::npos ? std::string::npos : pos - start)));
    if (pos == std::string::npos) break;
    start = pos + 1;
  }
  return out;
}

// Whole-cell parse; std::from_chars accepts "nan"/"inf", which we refuse separately.
std::optional<double> parse_double(const std::string& s) {
  if (s.empty()) return std::nullopt;
  double v = 0.0;
  const char* first = s.data();
  if (*first == '+') ++first;  // from_chars refuses a leading '+'
  const auto res = std::from_chars(first, s.data() + s.size(), v);
  if (res.ec != std::errc() || res.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

std::string line_str(std::size_t n) { return "line " + std::to_string(n); }

std::string fmt(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip
  return std::string(buf, res.ptr);
}

}  // namespace

std::optional<double> Record::meta_number(const std::string& key) const {
  const auto it = metadata.find(key);
  if (it == metadata.end()) return std::nullopt;
  return parse_double(it->second);
}

std::string Record::where(std::size_t i) const {
  if (i < source_line.size()) return line_str(source_line[i]);
  return "sample " + std::to_string(i);
}

Record parse_record_csv(const std::string& text, const std::string& name) {
  Record r;
  r.source_file = name;
  std::istringstream in(text);
  std::string raw;
  std::size_t lineno = 0;
  bool have_header = false;
  std::size_t header_line = 0;
  int col_t = -1, col_a = -1, col_w = -1;
  std::size_t ncols = 0;
  std::vector<double> angle;
  while (std::getline(in, raw)) {
    ++lineno;
    const std::string line = trim(raw);
    if (line.empty()) continue;  // blank lines carry nothing
    if (!have_header && line[0] == '#') {
      const auto eq = line.find('=');
      if (eq == std::string::npos) continue;  // a plain comment
      const std::string key = trim(std::string_view(line).substr(1, eq - 1));
      const std::string value = trim(std::string_view(line).substr(eq + 1));
      if (key.empty()) throw InputError(name, line_str(lineno), line, "metadata line needs '# key = value'");
      for (const char* known : kKnownMetaKeys) {
        if (key == known) {
          const auto v = parse_double(value);
          if (!v || !std::isfinite(*v))
            throw InputError(name, line_str(lineno), value, "metadata '" + key + "' must be a finite number");
        }
      }
      r.metadata[key] = value;
      continue;
    }
    if (!have_header) {
      have_header = true;
      header_line = lineno;
      const auto names = split_commas(line);
      ncols = names.size();
      for (std::size_t c = 0; c < names.size(); ++c) {
        if (names[c] == "time_s") col_t = int(c);
        else if (names[c] == "accel_mps2") col_a = int(c);
        else if (names[c] == "wheel_angle_rad") col_w = int(c);
      }
      if (col_t < 0) throw InputError(name, line_str(lineno), line, "missing column 'time_s' in the header");
      if (col_a < 0) throw InputError(name, line_str(lineno), line, "missing column 'accel_mps2' in the header");
      continue;
    }
    const auto cells = split_commas(line);
    if (cells.size() != ncols)
      throw InputError(name, line_str(lineno), line,
                       "expected " + std::to_string(ncols) + " cells as in the header, found " + std::to_string(cells.size()));
    double vals[3] = {0, 0, 0};
    const int cols[3] = {col_t, col_a, col_w};
    for (int k = 0; k < 3; ++k) {
      if (cols[k] < 0) continue;
      const std::string& cell = cells[std::size_t(cols[k])];
      const auto v = parse_double(cell);
      if (!v) throw InputError(name, line_str(lineno), cell, "not a number");
      if (!std::isfinite(*v)) throw InputError(name, line_str(lineno), cell, "NaN or infinite value");
      vals[k] = *v;
    }
    r.time_s.push_back(vals[0]);
    r.accel_mps2.push_back(vals[1]);
    if (col_w >= 0) angle.push_back(vals[2]);
    r.source_line.push_back(lineno);
  }
  if (!have_header) throw InputError(name, line_str(lineno), "", "no header line (need columns time_s, accel_mps2)");
  if (col_w >= 0) r.wheel_angle_rad = std::move(angle);
  if (r.size() < 2) throw InputError(name, line_str(header_line), "", "too few samples: need at least 2 data lines");
  validate_record(r);
  return r;
}

void validate_record(const Record& r) {
  const std::string& name = r.source_file;
  const std::size_t n = r.size();
  if (r.accel_mps2.size() != n) throw InputError(name, "", "", "accel_mps2 and time_s differ in length");
  if (r.wheel_angle_rad && r.wheel_angle_rad->size() != n)
    throw InputError(name, "", "", "wheel_angle_rad and time_s differ in length");
  if (n < 2) throw InputError(name, "", std::to_string(n), "too few samples: need at least 2");
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(r.time_s[i]) || !std::isfinite(r.accel_mps2[i]) ||
        (r.wheel_angle_rad && !std::isfinite((*r.wheel_angle_rad)[i])))
      throw InputError(name, r.where(i), "", "NaN or infinite value");
  }
  for (std::size_t i = 1; i < n; ++i)
    if (!(r.time_s[i] > r.time_s[i - 1])) throw InputError(name, r.where(i), fmt(r.time_s[i]), "time_s must increase");
  // Every step against the first: 1e-4 of a step is far below any clock
  // jitter that would matter at 500 Hz and far above the rounding of times
  // printed with 6 or more significant digits.
  const double dt = r.time_s[1] - r.time_s[0];
  // A step the sampling rate cannot be taken from (1e308 apart, or 1e-320):
  // the tests below would pass it (inf - inf is NaN) and the stages after
  // would fail by accident.
  if (!std::isfinite(dt) || !std::isfinite(1.0 / dt) || !(dt > 0.0))
    throw InputError(name, r.where(1), fmt(r.time_s[1]),
                     "the first time step " + fmt(dt) + " s gives no finite sampling rate");
  for (std::size_t i = 1; i < n; ++i) {
    const double d = r.time_s[i] - r.time_s[i - 1];
    if (std::abs(d - dt) > 1e-4 * dt) {
      std::string rule = "time_s not evenly sampled: step ";
      rule.append(fmt(d)).append(" s against the first step ").append(fmt(dt)).append(" s");
      throw InputError(name, r.where(i), fmt(r.time_s[i]), rule);
    }
  }
  if (r.wheel_angle_rad) {
    for (std::size_t i = 0; i < n; ++i) {
      const double w = (*r.wheel_angle_rad)[i];
      if (w < 0.0 || w >= units::kTwoPi)
        throw InputError(name, r.where(i), fmt(w), "wheel_angle_rad must lie in [0, 2 pi)");
    }
  }
}

Record virtual_record(std::vector<double> accel_mps2, double fs_hz, std::map<std::string, std::string> metadata,
                      std::string name, double t0_s) {
  Record r;
  r.time_s.resize(accel_mps2.size());
  for (std::size_t i = 0; i < accel_mps2.size(); ++i) r.time_s[i] = t0_s + double(i) / fs_hz;
  r.accel_mps2 = std::move(accel_mps2);
  r.metadata = std::move(metadata);
  r.source_file = std::move(name);
  validate_record(r);
  return r;
}

Record read_record_csv(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path, "", "", "cannot open the record file");
  std::ostringstream ss;
  ss << f.rdbuf();
  return parse_record_csv(ss.str(), path);
}

std::string format_record_csv(const Record& r) {
  std::string out;
  for (const auto& [k, v] : r.metadata) out += "# " + k + " = " + v + "\n";
  out += r.wheel_angle_rad ? "time_s,accel_mps2,wheel_angle_rad\n" : "time_s,accel_mps2\n";
  for (std::size_t i = 0; i < r.size(); ++i) {
    out += fmt(r.time_s[i]);
    out += ',';
    out += fmt(r.accel_mps2[i]);
    if (r.wheel_angle_rad) {
      out += ',';
      out += fmt((*r.wheel_angle_rad)[i]);
    }
    out += '\n';
  }
  return out;
}

void write_record_csv(const std::string& path, const Record& r) { write_text_atomic(path, format_record_csv(r)); }

}  // namespace pfw::ident
