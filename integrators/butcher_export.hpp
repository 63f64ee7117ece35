// The coefficients of an offered Butcher table (arkode_tables.hpp) as plain arrays, for programs
// that analyse a scheme (its stability polynomial R(z) = 1 + z b^T (I - z A)^{-1} 1) without
// including SUNDIALS. SUNDIALS tables are loaded with ARKodeButcherTable_LoadERKByName, the
// project's own ones are built as the ARKODE adapter builds them (arkode_tables.cpp).
#pragma once

#include <string>
#include <vector>

namespace dem2d {

struct ButcherCoefficients {
  std::string name;
  int stages = 0;
  std::vector<double> A;    // stages x stages, row major
  std::vector<double> b;    // stages
  std::vector<double> c;    // stages
  int order = 0;            // q
  int embedding_order = 0;  // p, 0 without an embedding
};

// The table of that name as it is defined (not the FSAL-safe variant ARKODE runs: same R(z));
// throws std::invalid_argument for an unknown name.
ButcherCoefficients butcher_coefficients(const std::string& name);

}  // namespace dem2d
