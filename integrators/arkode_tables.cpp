#include "arkode_tables.hpp"

#include <arkode/arkode_butcher_erk.h>

#include <stdexcept>
#include <vector>

#include "butcher_tables.hpp"

namespace dem2d {

namespace {

// The names of ARKODE_ERKTableID in SUNDIALS 6.4.1 (arkode_butcher_erk.h), in enum order.
const char* const kSundialsErkNames[] = {
    "ARKODE_HEUN_EULER_2_1_2",     "ARKODE_BOGACKI_SHAMPINE_4_2_3", "ARKODE_ARK324L2SA_ERK_4_2_3",
    "ARKODE_ZONNEVELD_5_3_4",      "ARKODE_ARK436L2SA_ERK_6_3_4",   "ARKODE_SAYFY_ABURUB_6_3_4",
    "ARKODE_CASH_KARP_6_4_5",      "ARKODE_FEHLBERG_6_4_5",         "ARKODE_DORMAND_PRINCE_7_4_5",
    "ARKODE_ARK548L2SA_ERK_8_4_5", "ARKODE_VERNER_8_5_6",           "ARKODE_FEHLBERG_13_7_8",
    "ARKODE_KNOTH_WOLKE_3_3",      "ARKODE_ARK437L2SA_ERK_7_3_4",   "ARKODE_ARK548L2SAb_ERK_8_4_5",
};
static_assert(sizeof(kSundialsErkNames) / sizeof(kSundialsErkNames[0]) ==
                  static_cast<std::size_t>(ARKODE_MAX_ERK_NUM - ARKODE_MIN_ERK_NUM + 1),
              "one name per ARKODE_ERKTableID");

ButcherTablePtr create(int stages, int order, const double* c, const double* a, const double* b) {
  // ARKodeButcherTable_Create copies its arrays; it takes non-const pointers.
  double c_copy[4], a_copy[16], b_copy[4];
  for (int i = 0; i < stages; ++i) {
    c_copy[i] = c[i];
    b_copy[i] = b[i];
    for (int j = 0; j < stages; ++j) a_copy[i * stages + j] = a[i * stages + j];
  }
  return ButcherTablePtr(ARKodeButcherTable_Create(stages, order, 0, c_copy, a_copy, b_copy, nullptr));
}

ButcherTablePtr make_own_table(const std::string& name) {
  if (name == "forward-euler") {
    const double c[] = {0.0}, a[] = {0.0}, b[] = {1.0};
    return create(1, 1, c, a, b);
  }
  if (name == "explicit-midpoint") {
    const double c[] = {0.0, 0.5};
    const double a[] = {0.0, 0.0, 0.5, 0.0};
    const double b[] = {0.0, 1.0};
    return create(2, 2, c, a, b);
  }
  if (name == "classic-rk4") {
    const double c[] = {0.0, 0.5, 0.5, 1.0};
    const double a[] = {0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0};
    const double b[] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};
    return create(4, 4, c, a, b);
  }
  if (name == "ssprk3") {
    const double c[] = {0.0, 1.0, 0.5};
    const double a[] = {0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.25, 0.25, 0.0};
    const double b[] = {1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0};
    return create(3, 3, c, a, b);
  }
  return nullptr;
}

const char* const kOwnNames[] = {"forward-euler", "explicit-midpoint", "classic-rk4", "ssprk3"};

std::vector<ArkodeTableInfo> build_catalog() {
  std::vector<ArkodeTableInfo> out;
  auto add = [&](const std::string& name, bool built_in) {
    ButcherTablePtr t = make_butcher_table(name);
    if (!t) throw std::logic_error("cannot build the Butcher table " + name);
    ArkodeTableInfo info;
    info.name = name;
    info.stages = t->stages;
    info.order = t->q;
    info.embedding_order = t->d != nullptr ? t->p : 0;
    info.built_in = built_in;
    out.push_back(info);
  };
  for (const char* name : kSundialsErkNames) add(name, true);
  for (const char* name : kOwnNames) add(name, false);
  return out;
}

}  // namespace

ButcherTablePtr make_butcher_table(const std::string& name) {
  if (ButcherTablePtr own = make_own_table(name)) return own;
  for (const char* n : kSundialsErkNames)
    if (name == n) return ButcherTablePtr(ARKodeButcherTable_LoadERKByName(name.c_str()));
  return nullptr;
}

ButcherTablePtr fsal_safe(ButcherTablePtr table) {
  if (!table) return table;
  const int s = table->stages;
  if (table->c[s - 1] != 1.0) return table;
  bool fsal = table->b[s - 1] == 0.0;
  for (int j = 0; j < s - 1 && fsal; ++j) fsal = table->A[s - 1][j] == table->b[j];
  if (fsal) return table;
  const int s1 = s + 1;
  std::vector<double> c(s1, 0.0), a(static_cast<std::size_t>(s1 * s1), 0.0), b(s1, 0.0), d(s1, 0.0);
  for (int i = 0; i < s; ++i) {
    c[i] = table->c[i];
    b[i] = table->b[i];
    if (table->d) d[i] = table->d[i];
    for (int j = 0; j < s; ++j) a[static_cast<std::size_t>(i * s1 + j)] = table->A[i][j];
    a[static_cast<std::size_t>(s * s1 + i)] = table->b[i];
  }
  c[s] = 1.0;
  return ButcherTablePtr(ARKodeButcherTable_Create(s1, table->q, table->d ? table->p : 0, c.data(), a.data(),
                                                   b.data(), table->d ? d.data() : nullptr));
}

const std::vector<ArkodeTableInfo>& arkode_tables() {
  static const std::vector<ArkodeTableInfo> catalog = build_catalog();
  return catalog;
}

const ArkodeTableInfo* find_arkode_table(const std::string& name) {
  for (const ArkodeTableInfo& t : arkode_tables())
    if (t.name == name) return &t;
  return nullptr;
}

}  // namespace dem2d
