// Energy ledger closure (VERIFICATION.md sec. 4): E_k + E_p + E_s + D_d + D_s - W_ext = const.
//
// 1. A few hundred polydisperse discs settling in the box under gravity with dashpots and friction,
//    at dt = 0.1 of the critical step: |energy_error| <= 1e-3 of the energy dissipated (the issue's
//    bound). The ledger books every dissipative term with the same trapezoid that moves the product
//    kinetic energy (energy_ledger.hpp), so what remains is the scheme's own error at contact onset and
//    separation, O((omega dt)^2) of each collision's energy.
// 2. The same gas undamped and frictionless: the error must not drift. Central difference conserves a
//    shadow energy, so |energy_error| stays bounded; we require the late-time mean |error| to be no
//    larger than twice the early-time mean (a secular drift would grow it in proportion to time).
// 3. External work: a constant load on a free disc and a fixed body moving at a prescribed velocity.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "test_support.hpp"

namespace dem2d {
namespace {

void add_gas(testing::SceneBuilder& sb, int count, std::uint64_t seed) {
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

TEST(EnergyLedger, SettlingPackingClosesWithinOneThousandthOfDissipation) {
  testing::SceneBuilder sb;
  sb.scene.domain = {0.0, 0.6, 0.0, 1.2};
  Material& m = sb.scene.material;
  m.density_kg_m3 = 2650.0;
  m.normal_stiffness_n_m = 1e6;
  m.shear_stiffness_n_m = 5e5;
  m.normal_damping_ratio = 0.2;
  m.shear_damping_ratio = 0.1;
  m.friction_angle_deg = 30.0;
  add_gas(sb, 300, 7);
  const Scene& scene = sb.finalize();
  const double dt = 0.1 * critical_time_step(scene).dt_s;
  auto cd = testing::central_difference(scene, sb.state(), dt);
  cd->advance_to(static_cast<std::uint64_t>(1.0 / dt));
  const LedgerRow r = cd->row();
  const double dissipated = r.damping_j + r.slip_j;
  ASSERT_GT(r.slip_j, 0.0);
  ASSERT_GT(r.damping_j, 0.0);
  ASSERT_GT(r.contacts, 300u);  // a settled bed
  std::printf("settling: energy_error %g J, dissipated %g J, ratio %g\n", r.energy_error_j, dissipated, r.energy_error_j / dissipated);
  EXPECT_LE(std::abs(r.energy_error_j), 1e-3 * dissipated)
      << "energy_error " << r.energy_error_j << " J, dissipated " << dissipated << " J (damping " << r.damping_j
      << ", slip " << r.slip_j << ")";
}

TEST(EnergyLedger, UndampedFrictionlessGasHasNoSecularDrift) {
  testing::SceneBuilder sb;
  sb.scene.domain = {0.0, 0.6, 0.0, 0.6};
  Material& m = sb.scene.material;
  m.normal_stiffness_n_m = 1e6;
  m.shear_stiffness_n_m = 0.0;
  m.friction_angle_deg = 0.0;
  add_gas(sb, 100, 3);
  const Scene& scene = sb.finalize();
  const double dt = 0.1 * critical_time_step(scene).dt_s;
  auto cd = testing::central_difference(scene, sb.state(), dt);
  const std::uint64_t steps = 40000, window = steps / 4;
  double early = 0.0, late = 0.0;
  for (std::uint64_t n = 100; n <= steps; n += 100) {
    cd->advance_to(n);
    const double e = std::abs(cd->row().energy_error_j);
    if (n <= window) early += e;
    if (n > steps - window) late += e;
  }
  const double total = cd->row().kinetic_j + cd->row().spring_j;
  EXPECT_EQ(cd->row().damping_j, 0.0);
  EXPECT_EQ(cd->row().slip_j, 0.0);
  EXPECT_LE(late, 2.0 * early + 1e-12) << "early mean " << early / 100 << " J, late mean " << late / 100 << " J";
  std::printf("undamped gas: early mean |error| %g J, late %g J, final %g J, E_k+E_s %g J, E_p %g J\n", early / 100, late / 100,
              cd->row().energy_error_j, total, cd->row().potential_j);
}

TEST(EnergyLedger, ExternalWorkOfLoadsAndMovingBodiesIsBooked) {
  testing::SceneBuilder sb;
  sb.scene.domain = {-5.0, 5.0, -5.0, 5.0};
  sb.scene.gravity_m_s2 = {0.0, -9.81};
  Material& m = sb.scene.material;
  m.normal_stiffness_n_m = 1e6;
  m.shear_stiffness_n_m = 5e5;
  m.normal_damping_ratio = 0.3;
  m.friction_angle_deg = 25.0;
  // A fixed floor moving sideways carries a disc by friction; another disc is pushed by a load.
  Shape floor;
  floor.kind = ShapeKind::segment;
  floor.p0 = {-4.0, 0.0};
  floor.p1 = {4.0, 0.0};
  floor.radius_m = 0.01;
  sb.add({floor}, {0.2, 0.0}, 0.0, true);
  sb.disc({0.0, 0.059}, 0.05);
  const std::size_t pushed = sb.disc({1.0, 0.059}, 0.05);
  sb.scene.bodies[pushed].external_force_n = {30.0, 0.0};
  const Scene& scene = sb.finalize();
  const double dt = 0.1 * critical_time_step(scene).dt_s;
  auto cd = testing::central_difference(scene, sb.state(), dt);
  cd->advance_to(static_cast<std::uint64_t>(1.0 / dt));
  const LedgerRow r = cd->row();
  ASSERT_GT(r.external_work_j, 1.0);
  EXPECT_LE(std::abs(r.energy_error_j), 1e-3 * (r.external_work_j + r.damping_j + r.slip_j))
      << "W_ext " << r.external_work_j << " J, error " << r.energy_error_j << " J";
}

}  // namespace
}  // namespace dem2d
