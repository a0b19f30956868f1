#pragma once
// A candidates file of `pfwheel extend` (docs/extend.md): a YAML list of
// model ingredients to try, each a name and the config overrides that switch
// it on, in the form of `pfwheel run --set`:
//
//   - name: chassis_compliance
//     set: [rig.chassis_stiffness_n_per_m=3.0e4, rig.chassis_mass_kg=60]
//   - name: rolling_resistance
//     set: [contact.rolling=epsd, "materials[0].rolling_friction=0.1"]
//
// read_candidates_file checks the file's own shape (names, lists, the
// key=value form); what the overrides mean is checked against the base
// config by the caller, through the config loader. Errors are InputErrors
// naming the file, the entry (`[2].set[0]`, with its line), the value and
// the rule.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace pfw::io {

struct Candidate {
  std::string name;              // unique; letters, digits, '_', '-', '.' (it names folders and JSON entries)
  std::vector<std::string> set;  // key.path=value, as `pfwheel run --set`
  std::size_t line = 0;          // 1-based line of the entry in the file
  std::vector<std::size_t> set_lines;  // 1-based line of each override
};

// The most candidates one file may hold: each costs a full ensemble per
// measured condition, so a thousand is already a cluster's week.
inline constexpr std::size_t kMaxCandidates = 1000;

std::vector<Candidate> read_candidates_file(const std::filesystem::path& file);

}  // namespace pfw::io
