// Internal to integrators/: builds the ARKodeButcherTable of an offered name (arkode_tables.hpp).
// Includes SUNDIALS, so only integrators/*.cpp may include it.
#pragma once

#include <arkode/arkode_butcher.h>

#include <memory>
#include <string>

namespace dem2d {

struct ButcherTableDeleter {
  void operator()(ARKodeButcherTableMem* table) const { ARKodeButcherTable_Free(table); }
};
using ButcherTablePtr = std::unique_ptr<ARKodeButcherTableMem, ButcherTableDeleter>;

// The table of that name (SUNDIALS built-in or the project's own); nullptr for an unknown name.
ButcherTablePtr make_butcher_table(const std::string& name);

// Work-around for SUNDIALS 6.4.1 (fixed in 6.5.0, "methods with c[s-1] = 1 but a[s-1,j] != b[j]
// were incorrectly treated as having the first same as last (FSAL) property"): ERKStep then reuses
// the last stage's f as the first stage of the next step, although that stage is not at y_{n+1}.
// Measured here: classic-rk4 fell to order 3, ARK324L2SA_ERK_4_2_3 and SAYFY_ABURUB_6_3_4 to 2.
// For such a table this returns an equivalent (s+1)-stage table whose extra stage is
// c = 1, a = b, b = d = 0, i.e. f(t_{n+1}, y_{n+1}): FSAL for real, so the reuse becomes exact and
// the cost stays s evaluations per step. Other tables are returned unchanged.
ButcherTablePtr fsal_safe(ButcherTablePtr table);

}  // namespace dem2d
