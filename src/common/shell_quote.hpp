#pragma once
// A word as a POSIX shell reads it back: words with anything but
// [A-Za-z0-9_./=:,+@%^-] are single-quoted (the command lines stored in
// outputs, the Slurm job script).
#include <string>

namespace pfw {

inline std::string shell_quote(const std::string& w) {
  const bool plain = !w.empty() && w.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                                       "0123456789_./=:,+@%^-") == std::string::npos;
  if (plain) return w;
  std::string q = "'";
  for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace pfw
