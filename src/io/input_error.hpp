// Bad input (config, bodies file, command line): the program exits 2 with this message and writes
// nothing to the output directory.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace dem2d {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// "key = value: allowed" in one place, so every message has the same form.
template <typename T>
[[noreturn]] void refuse(const std::string& key, const T& value, const std::string& allowed) {
  std::ostringstream s;
  s << key << " = " << value << " is not allowed: " << allowed;
  throw InputError(s.str());
}

}  // namespace dem2d
