#include "io/sweep_table.hpp"

#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>

#include "common/atomic_file.hpp"
#include "common/format.hpp"
#include "io/h5_util.hpp"

namespace pfw::io {

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string csv_text(const std::vector<SweepColumn>& cols, std::size_t rows) {
  std::ostringstream out;
  for (std::size_t c = 0; c < cols.size(); ++c) out << (c ? "," : "") << csv_field(cols[c].name);
  out << "\n";
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      if (c) out << ",";
      if (!cols[c].numeric)
        out << csv_field(cols[c].texts[r]);
      else if (std::isfinite(cols[c].numbers[r]))
        out << format_number(cols[c].numbers[r]);
    }
    out << "\n";
  }
  return out.str();
}

void write_h5(const std::filesystem::path& file, const std::vector<SweepColumn>& cols, const SweepTableInfo& info,
              std::size_t rows) {
  using namespace h5;
  Handle f(check(H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create " + file.string()),
           H5Fclose);
  attr_string(f.get(), "sweep_file", info.sweep_file);
  attr_string(f.get(), "sweep_text", info.sweep_text);
  attr_string(f.get(), "base_config", info.base_config);
  attr_string(f.get(), "config_text", info.base_config_text);
  attr_string(f.get(), "code_version", info.code_version);
  attr_string(f.get(), "command_line", info.command_line);
  attr_int64(f.get(), "rows", static_cast<std::int64_t>(rows));
  Handle g = group(f.get(), "points");
  std::vector<std::string> order;
  for (const SweepColumn& c : cols) {
    if (c.numeric)
      write_dataset(g.get(), c.name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, c.numbers.data(), rows, 0);
    else
      write_strings(g.get(), c.name, c.texts);
    Handle d(check(H5Dopen2(g.get(), c.name.c_str(), H5P_DEFAULT), "open dataset " + c.name), H5Dclose);
    attr_string(d.get(), "units", c.units);
    attr_string(d.get(), "description", c.doc);
    order.push_back(c.name);
  }
  attr_strings(g.get(), "column_order", order);  // the CSV's column order (HDF5 lists links by name)
  check(H5Fflush(f.get(), H5F_SCOPE_GLOBAL), "flush " + file.string());
}

}  // namespace

void write_sweep_table(const std::filesystem::path& out_dir, const std::vector<SweepColumn>& columns,
                       const SweepTableInfo& info) {
  const std::size_t rows = columns.empty() ? 0 : (columns[0].numeric ? columns[0].numbers.size() : columns[0].texts.size());
  for (const SweepColumn& c : columns)
    if ((c.numeric ? c.numbers.size() : c.texts.size()) != rows)
      throw std::logic_error("sweep table: column " + c.name + " has a different row count");
  const std::filesystem::path h5_final = out_dir / "sweep.h5";
  const std::filesystem::path h5_tmp = temp_path_for(h5_final);
  write_h5(h5_tmp, columns, info, rows);
  publish(h5_tmp, h5_final);
  write_text_atomic(out_dir / "sweep.csv", csv_text(columns, rows));
}

}  // namespace pfw::io
