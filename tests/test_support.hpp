// Small scene builders shared by the physics tests.
#pragma once

#include <omp.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "central_difference.hpp"
#include "contact/force_evaluation.hpp"
#include "model/scene.hpp"
#include "model/state_layout.hpp"

namespace dem2d::testing {

struct SceneBuilder {
  Scene scene;
  std::vector<double> x, y, th, vx, vy, om;

  // Adds a body made of world-frame shapes; returns its index.
  std::size_t add(std::vector<Shape> shapes, Vec2 velocity = {}, double omega = 0.0, bool fixed = false) {
    Vec2 centroid;
    Body b = make_body(std::move(shapes), scene.material.density_kg_m3, centroid);
    b.user_id = static_cast<std::int64_t>(scene.bodies.size()) + 1;
    b.fixed = fixed;
    if (fixed) {
      b.prescribed_velocity_m_s = velocity;
      b.prescribed_omega_rad_s = omega;
    }
    scene.bodies.push_back(std::move(b));
    x.push_back(centroid.x);
    y.push_back(centroid.y);
    th.push_back(0.0);
    vx.push_back(velocity.x);
    vy.push_back(velocity.y);
    om.push_back(omega);
    return scene.bodies.size() - 1;
  }
  std::size_t disc(Vec2 c, double r, Vec2 velocity = {}, double omega = 0.0) {
    Shape s;
    s.kind = ShapeKind::circle;
    s.p0 = c;
    s.radius_m = r;
    return add({s}, velocity, omega);
  }
  // A polygon of the given counter-clockwise ring, rounded by rounding_m (the ballast's 0.5 mm by default).
  std::size_t polygon(std::vector<Vec2> ring, double rounding_m = 5e-4) {
    Shape s;
    s.kind = ShapeKind::polygon;
    s.radius_m = rounding_m;
    s.vertices = std::move(ring);
    return add({s});
  }
  std::size_t fixed_segment(Vec2 a, Vec2 b, double thickness) {
    Shape s;
    s.kind = ShapeKind::segment;
    s.p0 = a;
    s.p1 = b;
    s.radius_m = 0.5 * thickness;
    return add({s}, {}, 0.0, true);
  }
  BodyStateArray state() const {
    BodyStateArray s;
    s.resize(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      s.position()[3 * i] = x[i];
      s.position()[3 * i + 1] = y[i];
      s.position()[3 * i + 2] = th[i];
      s.velocity()[3 * i] = vx[i];
      s.velocity()[3 * i + 1] = vy[i];
      s.velocity()[3 * i + 2] = om[i];
    }
    return s;
  }
  Scene& finalize() {
    scene.finalize();
    return scene;
  }
};

// Sets threads OpenMP threads and returns paths o for the force pass on them: the threaded pass from the
// first slot when threads > 1, the serial one otherwise (the threading tests' setting).
inline ForcePaths use_threads(int threads, ForcePaths o = {}) {
  o.threaded = threads > 1;
  o.min_parallel_slots = 0;
  omp_set_num_threads(threads);
  return o;
}

// columns x rows discs (radii uniform in [0.5, 1] m, density 2650 kg/m^3) on a triangular lattice of the
// given pitch (m), with random velocities (components uniform in [-3, 3] m/s), in a box under the
// scene's default gravity: kn = 1e8 N/m, ks = 5e7 N/m, friction 0.5, normal damping ratio 0.3, shear
// 0.1 (the threading tests' scene).
inline SceneBuilder settling_scene(int columns = 20, int rows = 15, double pitch = 2.02) {
  SceneBuilder b;
  b.scene.material.normal_stiffness_n_m = 1e8;
  b.scene.material.shear_stiffness_n_m = 5e7;
  b.scene.material.normal_damping_ratio = 0.3;
  b.scene.material.shear_damping_ratio = 0.1;  // both dashpots, so every term of the law is exercised
  b.scene.material.friction_angle_deg = std::atan(0.5) * 180.0 / M_PI;
  b.scene.domain = {0.0, (columns + 0.5) * pitch, 0.0, rows * pitch + 2.0};
  std::mt19937_64 rng(7);
  for (int row = 0; row < rows; ++row)
    for (int col = 0; col < columns; ++col) {
      auto uniform = [&rng]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
      const double r = 0.5 + 0.5 * uniform();
      const Vec2 v{6.0 * uniform() - 3.0, 6.0 * uniform() - 3.0};
      b.disc({(col + 0.5 + (row % 2 ? 0.5 : 0.0)) * pitch, 0.5 * pitch + row * pitch * std::sqrt(3.0) / 2.0},
             r, v);
    }
  return b;
}

// n discs of radius 1 m in a strip of two rows, disc i at x = i pitch / 2 (m), in the lower row when i is
// even: neighbours along the strip are pitch apart, 2 - pitch m pressed together. kn = 1e8 N/m, ks =
// 5e7 N/m, normal damping ratio 0.3, friction 20 degrees. A disc with lifted(i) true sits 30 to 42 m up,
// clear of all others.
inline SceneBuilder pressed_strip(int n, double pitch, bool (*lifted)(int, int) = nullptr) {
  SceneBuilder b;
  b.scene.material.normal_stiffness_n_m = 1e8;
  b.scene.material.shear_stiffness_n_m = 5e7;
  b.scene.material.normal_damping_ratio = 0.3;
  b.scene.material.friction_angle_deg = 20.0;
  b.scene.domain = {-2.0, n * pitch + 2.0, 0.0, 50.0};
  for (int i = 0; i < n; ++i) {
    const double row_y = (i % 2 == 0) ? 1.0 : 1.0 + pitch * std::sqrt(3.0) / 2.0;
    b.disc({i * pitch / 2.0, lifted && lifted(i, n) ? 30.0 + (i % 5) * 3.0 : row_y}, 1.0);
  }
  return b;
}

// The material of the settling gas below: kn = 1e6 N/m, ks = 5e5 N/m, damping ratios 0.2 (normal) and
// 0.1 (shear), friction 30 degrees.
inline void gas_material(Material& m) {
  m.normal_stiffness_n_m = 1e6;
  m.shear_stiffness_n_m = 5e5;
  m.normal_damping_ratio = 0.2;
  m.shear_damping_ratio = 0.1;
  m.friction_angle_deg = 30.0;
}

// count polydisperse discs (radii 10-20 mm) on a loose grid from the box's lower left corner, with
// small random velocities (seeded), for settling and gas scenes.
inline void add_gas(SceneBuilder& sb, int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double rmax = 0.02, pitch = 2.2 * rmax;
  const int per_row = static_cast<int>((sb.scene.domain.width_m() - pitch) / pitch);
  for (int i = 0; i < count; ++i) {
    const double r = 0.01 + 0.01 * u(rng);
    const double x = sb.scene.domain.xmin_m + pitch * (1 + i % per_row);
    const double y = sb.scene.domain.ymin_m + pitch * (1 + i / per_row);
    sb.disc({x, y}, r, {0.5 * (u(rng) - 0.5), 0.5 * (u(rng) - 0.5)});
  }
}

// Two equal discs of radius r approaching head on at v0 each, surfaces `gap` apart, no gravity, no
// friction, normal damping ratio zeta (docs/verification.md sec. 1). Returns omega_n = sqrt(kn / m*),
// m* = m / 2.
inline double two_disc_impact(SceneBuilder& sb, double zeta, bool clip, double gap, double r = 0.1,
                              double v0 = 1.0) {
  sb.scene.gravity_m_s2 = {0.0, 0.0};
  sb.scene.domain = {-10.0, 10.0, -10.0, 10.0};
  Material& m = sb.scene.material;
  m.normal_stiffness_n_m = 1e8;
  m.shear_stiffness_n_m = 0.0;
  m.friction_angle_deg = 0.0;
  m.normal_damping_ratio = zeta;
  m.clip_tension = clip;
  sb.disc({-r - 0.5 * gap, 0.0}, r, {v0, 0.0});
  sb.disc({r + 0.5 * gap, 0.0}, r, {-v0, 0.0});
  const double mstar = 0.5 * sb.scene.bodies[0].mass_kg;
  return std::sqrt(m.normal_stiffness_n_m / mstar);
}

inline std::unique_ptr<CentralDifference> central_difference(const Scene& scene, const BodyStateArray& s,
                                                             double dt, const ForcePaths& paths = {}) {
  CentralDifferenceSettings settings;
  settings.dt_s = dt;
  settings.paths = paths;
  return std::make_unique<CentralDifference>(scene, s, settings);
}

}  // namespace dem2d::testing
