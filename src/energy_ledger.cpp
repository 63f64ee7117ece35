#include "energy_ledger.hpp"

#include <algorithm>
#include <cmath>

namespace dem2d {

double potential_energy(const Scene& scene, const StateView& state) {
  double e = 0.0;
  for (std::size_t i = 0; i < state.body_count; ++i) {
    const Body& b = scene.bodies[i];
    if (b.fixed) continue;
    e -= b.mass_kg * dot(scene.gravity_m_s2, state.x(i));
  }
  return e;
}

void fill_monitors(const Scene& scene, const std::vector<double>& f, const double* v, LedgerRow& row) {
  double sum_f = 0.0, max_f = 0.0, sum_v = 0.0, max_v = 0.0;
  std::size_t n_free = 0;
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    if (scene.bodies[i].fixed) continue;
    ++n_free;
    const double fm = std::sqrt(f[3 * i] * f[3 * i] + f[3 * i + 1] * f[3 * i + 1]);
    const double vm = std::sqrt(v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1]);
    sum_f += fm;
    sum_v += vm;
    max_f = std::max(max_f, fm);
    max_v = std::max(max_v, vm);
  }
  const double inv = n_free ? 1.0 / static_cast<double>(n_free) : 0.0;
  row.unbalanced_force_n = sum_f * inv;
  row.max_unbalanced_force_n = max_f;
  row.mean_speed_m_s = sum_v * inv;
  row.max_speed_m_s = max_v;
}

}  // namespace dem2d
