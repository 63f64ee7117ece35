#include "critical_time_step.hpp"

#include <cmath>
#include <limits>

#include "contact_law.hpp"

namespace dem2d {

double central_difference_stability_limit(double zeta) { return 2.0 * (std::sqrt(1.0 + zeta * zeta) - zeta); }

CriticalTimeStep critical_time_step(const Scene& scene) {
  CriticalTimeStep best;
  best.dt_s = std::numeric_limits<double>::infinity();
  best.mode = "none";
  const Material& mat = scene.material;
  auto consider = [&](double stiffness, double eff_mass, double damping_coeff, const char* mode) {
    if (stiffness <= 0.0 || eff_mass <= 0.0) return;
    const double omega = std::sqrt(stiffness / eff_mass);
    const double zeta = damping_coeff / (2.0 * std::sqrt(eff_mass * stiffness));
    const double dt = central_difference_stability_limit(zeta) / omega;
    if (dt < best.dt_s) best = {dt, omega, zeta, mode};
  };
  for (const Body& b : scene.bodies) {
    if (b.fixed) continue;
    const double m_pair = 0.5 * b.mass_kg;
    const double cn = mat.normal_damping_ratio >= 0.0
                          ? dashpot_from_ratio(mat.normal_damping_ratio, m_pair, mat.normal_stiffness_n_m)
                          : mat.normal_damping_n_s_m;
    const double cs = mat.shear_damping_ratio >= 0.0
                          ? dashpot_from_ratio(mat.shear_damping_ratio, m_pair, mat.shear_stiffness_n_m)
                          : mat.shear_damping_n_s_m;
    consider(mat.normal_stiffness_n_m, m_pair, cn, "normal");
    consider(mat.wall_stiffness(), b.mass_kg, 0.0, "wall");
    const double r = b.bounding_radius_m;
    const double inv_mass_t = 2.0 / b.mass_kg + (b.inertia_kg_m2 > 0.0 ? 2.0 * r * r / b.inertia_kg_m2 : 0.0);
    consider(mat.shear_stiffness_n_m, 1.0 / inv_mass_t, cs, "shear-rotation");
  }
  return best;
}

}  // namespace dem2d
