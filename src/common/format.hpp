#pragma once
// Numbers in messages and text outputs: the shortest form that reads back as
// the same double (so a message quotes exactly the value that was used, with
// no 6-decimal padding of std::to_string).
#include <cstdio>
#include <cstdlib>
#include <string>

namespace pfw {

inline std::string format_number(double v) {
  char buf[32];
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

}  // namespace pfw
