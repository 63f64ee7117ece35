// Text handed to gnuplot by the figure writers.
#pragma once

#include <string>

namespace dem2d::plots {

// A gnuplot single-quoted string: s between single quotes, each quote inside doubled.
inline std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

}  // namespace dem2d::plots
