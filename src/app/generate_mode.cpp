#include "generate_mode.hpp"

#include <iostream>

namespace dem2d {

int run_generate_mode(const RunConfig&) {
  std::cerr << "dem2d: generation mode is not built yet\n";
  return 2;
}

}  // namespace dem2d
