#pragma once
// Numbers in messages and text outputs: the shortest form that reads back as
// the same double (so a message quotes exactly the value that was used, with
// no 6-decimal padding of std::to_string).
#include <cstdio>
#include <cstdlib>
#include <string>

namespace pfw {

// The shortest of the %g and the %f forms that read back exactly; the plain
// form when they tie or it is shorter ("100", not "1e+02"; "1e-07" stays).
inline std::string format_number(double v) {
  char g[32], f[64];
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(g, sizeof g, "%.*g", prec, v);
    if (std::strtod(g, nullptr) == v) break;
  }
  std::string best = g;
  if (v == v && v < 1e21 && v > -1e21) {  // finite and of a size %f writes briefly
    for (int prec = 0; prec <= 20; ++prec) {
      std::snprintf(f, sizeof f, "%.*f", prec, v);
      if (std::strtod(f, nullptr) == v) {
        if (std::string(f).size() <= best.size()) best = f;
        break;
      }
    }
  }
  return best;
}

}  // namespace pfw
