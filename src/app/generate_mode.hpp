// Generation mode (run.mode = generate): random polydisperse discs to a target void ratio, then DEM
// relaxation. Returns the exit code.
#pragma once

#include "config.hpp"

namespace dem2d {

int run_generate_mode(const RunConfig& config);

}  // namespace dem2d
