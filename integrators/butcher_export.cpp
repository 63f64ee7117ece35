#include "butcher_export.hpp"

#include <stdexcept>

#include "butcher_tables.hpp"

namespace dem2d {

ButcherCoefficients butcher_coefficients(const std::string& name) {
  const ButcherTablePtr t = make_butcher_table(name);
  if (!t) throw std::invalid_argument("butcher_coefficients: no Butcher table named '" + name + "'");
  ButcherCoefficients out;
  out.name = name;
  out.stages = t->stages;
  out.order = t->q;
  out.embedding_order = t->d != nullptr ? t->p : 0;
  const auto s = static_cast<std::size_t>(t->stages);
  out.A.assign(s * s, 0.0);
  out.b.assign(s, 0.0);
  out.c.assign(s, 0.0);
  for (std::size_t i = 0; i < s; ++i) {
    out.b[i] = t->b[i];
    out.c[i] = t->c[i];
    for (std::size_t j = 0; j < s; ++j) out.A[i * s + j] = t->A[i][j];
  }
  return out;
}

}  // namespace dem2d
