// The Butcher tables an ARKODE run may choose, by name.
//
//   * every explicit table built into SUNDIALS 6.4.1 (arkode_butcher_erk.h), by its SUNDIALS name,
//     loaded with ARKodeButcherTable_LoadERKByName;
//   * the project's own tables, created with ARKodeButcherTable_Create and handed to ERKStepSetTable:
//       forward-euler      s = 1, q = 1            (Euler 1768)
//       explicit-midpoint  s = 2, q = 2            (Runge 1895)
//       classic-rk4        s = 4, q = 4            (Kutta 1901)
//       ssprk3             s = 3, q = 3, SSP       (Shu & Osher 1988, eq. 2.18)
//     none of which carries an embedding, so they are fixed-step only.
//
// This header is SUNDIALS-free; the table objects themselves stay inside arkode_tables.cpp and
// arkode_stepper.cpp.
#pragma once

#include <string>
#include <vector>

namespace dem2d {

struct ArkodeTableInfo {
  std::string name;
  int stages = 0;
  int order = 0;            // q, the order of the solution
  int embedding_order = 0;  // p, 0 when the table has no embedding
  bool built_in = false;    // a SUNDIALS table (true) or one of the project's own (false)
};

// All offered tables, SUNDIALS ones first, in the order of the ARKODE_ERKTableID enum.
const std::vector<ArkodeTableInfo>& arkode_tables();
// The table of that name, or nullptr.
const ArkodeTableInfo* find_arkode_table(const std::string& name);

}  // namespace dem2d
