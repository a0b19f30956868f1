// Test helper (not installed): writes synthetic drop records and dumps the
// PIA's intermediate signals, for the ctest CLI checks and the scipy
// cross-check (test_scipy_crosscheck.py).
//   pfw_ident_tool make OUT.csv FN_HZ ZETA SEED [AFTER_S] [hold-only]
//   pfw_ident_tool dump RECORD.csv OUTDIR   -> filtered.csv envelope.csv spectrum.csv info.json
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "signal/butterworth.hpp"
#include "signal/hilbert.hpp"
#include "ident/identify.hpp"
#include "signal/spectrum.hpp"
#include "synthetic_drop.hpp"

using namespace pfw;

namespace {
void write_column(const std::string& path, const char* header, const std::vector<double>& a,
                  const std::vector<double>* b = nullptr) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) std::exit(1);
  std::fprintf(f, "%s\n", header);
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (b) std::fprintf(f, "%.17g,%.17g\n", a[i], (*b)[i]);
    else std::fprintf(f, "%.17g\n", a[i]);
  }
  std::fclose(f);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc >= 6 && std::string(argv[1]) == "make") {
    test::DropSpec s;
    s.fn_hz = std::atof(argv[3]);
    s.zeta = std::atof(argv[4]);
    s.seed = unsigned(std::atoi(argv[5]));
    if (argc >= 7) s.after_s = std::atof(argv[6]);
    auto rec = test::make_drop(s);
    if (argc >= 8 && std::string(argv[7]) == "hold-only")
      for (double& a : rec.accel_mps2) a = 0.01 * a;  // no free fall anywhere
    ident::write_record_csv(argv[2], rec);
    return 0;
  }
  if (argc == 4 && std::string(argv[1]) == "dump") {
    const auto rec = ident::read_record_csv(argv[2]);
    const std::string dir = argv[3];
    ident::IdentTrace tr;
    const auto res = ident::identify(rec, ident::IdentOptions{}, &tr);
    write_column(dir + "/filtered.csv", "filtered_mps2", tr.filtered);
    write_column(dir + "/envelope.csv", "envelope_mps2", tr.envelope);
    const std::vector<double> window(tr.filtered.begin() + std::ptrdiff_t(res.impact.index),
                                     tr.filtered.begin() + std::ptrdiff_t(res.impact.index + res.window_n));
    const auto sp = signal::amplitude_spectrum(window, res.fs_hz);
    write_column(dir + "/spectrum.csv", "f_hz,amplitude", sp.f_hz, &sp.amplitude);
    std::FILE* f = std::fopen((dir + "/info.json").c_str(), "w");
    if (!f) return 1;
    std::fprintf(f,
                 "{\"impact_index\": %zu, \"window_n\": %zu, \"fs_hz\": %.17g, \"order\": %d, \"cutoff_hz\": %.17g, "
                 "\"fd_hz\": %.17g}\n",
                 res.impact.index, res.window_n, res.fs_hz, signal::kDefaultOrder, signal::kDefaultCutoffHz,
                 res.pia.params.fd_hz);
    std::fclose(f);
    return 0;
  }
  std::fprintf(stderr, "usage: pfw_ident_tool make OUT FN ZETA SEED [AFTER_S] [hold-only] | dump RECORD OUTDIR\n");
  return 1;
}
