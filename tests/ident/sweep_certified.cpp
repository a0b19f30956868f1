// Seed sweep of the certified grid (ctest label "long", not in the ci
// preset): how often the tolerances fail by chance, i.e. the
// false-fail rate of the fixed-seed tests in test_certified.cpp.
//   pfw_ident_sweep [NSEEDS=10]
// Fails if more than 2 % of the records miss a tolerance.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "ident/identify.hpp"
#include "synthetic_drop.hpp"

using namespace pfw;

int main(int argc, char** argv) {
  const double zs[] = {0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9}, fns[] = {3, 5, 8, 12, 18, 25};
  const int nseeds = argc > 1 ? std::atoi(argv[1]) : 10;
  int tf_fail = 0, pia_fail = 0, n_tf = 0, n_pia = 0;
  double wtz = 0, wtf = 0, wpz = 0, wpf = 0;
  for (int sd = 0; sd < nseeds; ++sd) {
    for (double z : zs) {
      for (double fn : fns) {
        test::DropSpec s;
        s.fn_hz = fn;
        s.zeta = z;
        s.seed = 1000u + unsigned(sd) * 97u + unsigned(fn * 10 + z * 1000);
        const auto r = ident::identify(test::make_drop(s), ident::IdentOptions{});
        const double ez = std::abs(r.timefit.params.zeta / z - 1), ef = std::abs(r.timefit.params.fn_hz / fn - 1);
        ++n_tf;
        if (ez > 0.05 || ef > 0.02) {
          ++tf_fail;
          std::printf("timefit miss: seed %d fn %g zeta %g: zeta err %.2f %% fn err %.2f %%\n", sd, fn, z, 100 * ez, 100 * ef);
        }
        wtz = std::max(wtz, ez);
        wtf = std::max(wtf, ef);
        if (z <= 0.3 && fn * (1 + z) < signal::kDefaultCutoffHz) {
          const double fd = fn * std::sqrt(1 - z * z);
          const double pz = std::abs(r.pia.params.zeta / z - 1), pf = std::abs(r.pia.params.fd_hz / fd - 1);
          ++n_pia;
          if (pz > 0.15 || pf > 0.05) {
            ++pia_fail;
            std::printf("pia miss: seed %d fn %g zeta %g: zeta err %.2f %% fd err %.2f %%\n", sd, fn, z, 100 * pz, 100 * pf);
          }
          wpz = std::max(wpz, pz);
          wpf = std::max(wpf, pf);
        }
      }
    }
  }
  std::printf("timefit: %d of %d records miss, worst zeta %.2f %% fn %.2f %%\n", tf_fail, n_tf, 100 * wtz, 100 * wtf);
  std::printf("pia:     %d of %d records miss, worst zeta %.2f %% fd %.2f %%\n", pia_fail, n_pia, 100 * wpz, 100 * wpf);
  return (tf_fail > n_tf / 50 || pia_fail > n_pia / 50) ? 1 : 0;
}
