#include "io/lammps_data.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <numeric>
#include <string>
#include <system_error>
#include <vector>

#include "common/input_error.hpp"

namespace pfw::io {

namespace {

std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> w;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t j = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > j) w.push_back(line.substr(j, i - j));
  }
  return w;
}

struct LineReader {
  std::string file;
  std::size_t line = 0;
  std::string where() const { return "line " + std::to_string(line); }
  [[noreturn]] void fail(const std::string& value, const std::string& rule) const {
    throw InputError(file, where(), value, rule);
  }
  double number(const std::string& s, const char* what) const {
    double v = 0.0;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v))
      fail(s, std::string(what) + " must be a finite number");
    return v;
  }
  std::int64_t integer(const std::string& s, const char* what) const {
    std::int64_t v = 0;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size()) fail(s, std::string(what) + " must be an integer");
    return v;
  }
};

// Section names of the LAMMPS data format (read_data doc); a line starting with
// one of them begins that section.
bool is_section_header(const std::string& w0) {
  static const char* const names[] = {
      "Atoms", "Velocities", "Masses", "Ellipsoids", "Lines", "Triangles", "Bodies", "Bonds", "Angles",
      "Dihedrals", "Impropers", "Pair", "PairIJ", "Bond", "Angle", "Dihedral", "Improper", "BondBond",
      "BondAngle", "MiddleBondTorsion", "EndBondTorsion", "AngleTorsion", "AngleAngleTorsion",
      "BondBond13", "AngleAngle"};
  return std::any_of(std::begin(names), std::end(names), [&](const char* n) { return w0 == n; });
}

}  // namespace

ParticleData read_lammps_data(const std::filesystem::path& file) {
  LineReader r;
  r.file = file.string();
  std::ifstream in(file);
  if (!in) throw InputError(r.file, "", "", "cannot open the LAMMPS data file");

  std::int64_t header_atoms = -1;
  std::string section;  // "" = header
  std::size_t atoms_line = 0;
  struct Atom { std::int64_t id; double d, rho, x, y, z; std::size_t line; };
  struct Vel { std::int64_t id; double v[6]; std::size_t line; };
  std::vector<Atom> atoms;
  std::vector<Vel> vels;
  bool seen_velocities = false;

  std::string raw;
  std::getline(in, raw);  // the first line is a title, always skipped
  r.line = 1;
  while (std::getline(in, raw)) {
    ++r.line;
    const std::string comment = raw.find('#') != std::string::npos ? raw.substr(raw.find('#') + 1) : "";
    const auto w = words(raw.substr(0, raw.find('#')));
    if (w.empty()) continue;
    if (std::isalpha(static_cast<unsigned char>(w[0][0]))) {
      if (!is_section_header(w[0])) r.fail(w[0], "unknown section name");
      section = w[0];
      if (section == "Atoms") {
        if (atoms_line != 0) r.fail("Atoms", "second Atoms section (first at line " + std::to_string(atoms_line) + ")");
        atoms_line = r.line;
        const auto style = words(comment);
        if (!style.empty() && style[0] != "sphere")
          r.fail(style[0], "Atoms must be atom_style sphere (id type diameter density x y z)");
      }
      if (section == "Velocities") {
        if (seen_velocities) r.fail("Velocities", "second Velocities section");
        seen_velocities = true;
      }
      continue;
    }
    if (section.empty()) {
      // Header: "N atoms", "N atom types", "lo hi xlo xhi", ...; only the atom
      // count is needed here.
      if (w.size() == 2 && w[1] == "atoms") header_atoms = r.integer(w[0], "the atom count");
      continue;
    }
    if (section == "Atoms") {
      // 7 columns, or 10 with the image flags that write_data appends.
      if (w.size() != 7 && w.size() != 10)
        r.fail(raw, "an Atoms line must be 'id type diameter density x y z' (7 columns, or 10 with image flags), got " +
                        std::to_string(w.size()));
      Atom a{r.integer(w[0], "id"), r.number(w[2], "diameter"), r.number(w[3], "density"),
             r.number(w[4], "x"), r.number(w[5], "y"), r.number(w[6], "z"), r.line};
      r.integer(w[1], "type");
      if (!(a.d > 0.0)) r.fail(w[2], "diameter must be > 0");
      if (!(a.rho > 0.0)) r.fail(w[3], "density must be > 0");
      atoms.push_back(a);
    } else if (section == "Velocities") {
      if (w.size() != 7)
        r.fail(raw, "a Velocities line must be 'id vx vy vz wx wy wz' (7 columns), got " + std::to_string(w.size()));
      Vel v{r.integer(w[0], "id"), {}, r.line};
      for (std::size_t k = 0; k < 6; ++k) v.v[k] = r.number(w[k + 1], "a velocity");
      vels.push_back(v);
    }
    // Lines of the other sections are skipped.
  }

  if (atoms_line == 0) throw InputError(r.file, "", "", "no Atoms section");
  if (header_atoms < 0) throw InputError(r.file, "", "", "the header has no 'N atoms' line");
  if (static_cast<std::int64_t>(atoms.size()) != header_atoms)
    throw InputError(r.file, "line " + std::to_string(atoms_line), std::to_string(atoms.size()),
                     "the Atoms section has " + std::to_string(atoms.size()) + " lines but the header says " +
                         std::to_string(header_atoms) + " atoms");
  std::sort(atoms.begin(), atoms.end(), [](const Atom& a, const Atom& b) { return a.id < b.id; });
  for (std::size_t i = 1; i < atoms.size(); ++i)
    if (atoms[i].id == atoms[i - 1].id)
      throw InputError(r.file, "line " + std::to_string(std::max(atoms[i].line, atoms[i - 1].line)),
                       std::to_string(atoms[i].id), "atom id appears twice in Atoms");

  ParticleData out;
  const std::size_t n = atoms.size();
  out.id.resize(n);
  for (auto* v : {&out.radius_m, &out.density_kg_per_m3, &out.x_m, &out.y_m, &out.z_m, &out.vx_mps, &out.vy_mps,
                  &out.vz_mps, &out.wx_radps, &out.wy_radps, &out.wz_radps})
    v->assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    out.id[i] = atoms[i].id;
    out.radius_m[i] = 0.5 * atoms[i].d;
    out.density_kg_per_m3[i] = atoms[i].rho;
    out.x_m[i] = atoms[i].x;
    out.y_m[i] = atoms[i].y;
    out.z_m[i] = atoms[i].z;
  }
  if (seen_velocities) {
    std::vector<bool> set(n, false);
    for (const Vel& v : vels) {
      const auto it = std::lower_bound(out.id.begin(), out.id.end(), v.id);
      if (it == out.id.end() || *it != v.id)
        throw InputError(r.file, "line " + std::to_string(v.line), std::to_string(v.id),
                         "Velocities names an id that is not in Atoms");
      const auto i = static_cast<std::size_t>(it - out.id.begin());
      if (set[i])
        throw InputError(r.file, "line " + std::to_string(v.line), std::to_string(v.id),
                         "atom id appears twice in Velocities");
      set[i] = true;
      out.vx_mps[i] = v.v[0];
      out.vy_mps[i] = v.v[1];
      out.vz_mps[i] = v.v[2];
      out.wx_radps[i] = v.v[3];
      out.wy_radps[i] = v.v[4];
      out.wz_radps[i] = v.v[5];
    }
    for (std::size_t i = 0; i < n; ++i)
      if (!set[i])
        throw InputError(r.file, "line " + std::to_string(atoms[i].line), std::to_string(out.id[i]),
                         "atom has no line in the Velocities section");
    out.has_velocities = true;
  }
  return out;
}

}  // namespace pfw::io
