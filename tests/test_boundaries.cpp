// Periodic cells and moving boundaries (docs/boundaries.md), held to exact invariants and closed forms.
//
// 1. A frictional, damped gas in a doubly periodic cell, no gravity, no walls: every contact force acts on
//    both bodies with opposite signs, so the total linear momentum P = sum m v is an exact invariant of the
//    dynamics; the scheme keeps it to round-off (each step adds sum F dt = 0 up to the rounding of the
//    sums). The ledger closes: E_k + E_s + D_d + D_s - W_ext stays constant up to the scheme's error
//    (docs/verification.md sec. 4).
// 2. A body crossing the periodic boundary keeps its velocity and its contacts, shear spring included:
//    the dynamics is invariant under translation, so a colliding pair that drifts across the boundary
//    during its contact comes out with the velocities of the same pair in an open box.
// 3. A servo wall on an elastic lattice (nx columns of ny equal frictionless discs between walls, square
//    packing): at equilibrium each column carries F = sigma 2 r, its ny - 1 pair contacts and 2 wall
//    contacts in series, so the top wall settles where the column is shortened by
//    F ((ny - 1) / kn + 2 / k_wall), at its target stress.
// 4. Isotropic compression of a hexagonal lattice of equal frictionless discs (spacing a, springs kn):
//    under a homogeneous strain every bond of direction n shortens by a n . eps . n; the contact virial
//    over the cell area gives the 2-D moduli lambda = mu = sqrt(3) kn / 4 (a central-force triangular
//    network: Ostoja-Starzewski 2002, Appl. Mech. Rev. 55:35, sec. 3.1; per unit thickness), so
//    K = lambda + mu = sqrt(3) kn / 2 and nu = lambda / (lambda + 2 mu) = 1/3. For the finite isotropic
//    strain of a cell length L -> (1 - e) L the exact pressure is p = sqrt(3) kn e / (1 - e).
// 5. The plain-disc kernel and its lanes compute the generic pass's arithmetic with a boundary too
//    (periodic images, moving walls and cell, the boundary sums): the same bits.
// 6. ARKODE's events through the boundary (arkode_events.hpp): the margins of the switches of a pair
//    across a periodic direction are those of B's nearest image (pair_image(), as the force pass), and
//    those of a moving wall or cell side where it stands at the margin's time. Translation invariance (2)
//    holds under events too; a disc bouncing off a wall that moves at constant velocity u comes back, in
//    the wall's frame, with its speed reversed (an undamped, frictionless spring): v_out = 2 u - v_in
//    (Galilean invariance of the elastic bounce); the ledger of a periodic gas and of a servo cell closes
//    with located contact events.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include "arkode_stepper.hpp"
#include "central_difference.hpp"
#include "contact/force_evaluation.hpp"
#include "detection/contact_list.hpp"
#include "test_support.hpp"

namespace dem2d {
namespace {

using testing::SceneBuilder;

Vec2 momentum(const Scene& scene, const BodyStateArray& s) {
  Vec2 p;
  for (std::size_t i = 0; i < s.body_count; ++i)
    p += scene.bodies[i].mass_kg * Vec2{s.velocity()[3 * i], s.velocity()[3 * i + 1]};
  return p;
}

double momentum_scale(const Scene& scene, const BodyStateArray& s) {
  double sum = 0.0;
  for (std::size_t i = 0; i < s.body_count; ++i)
    sum += scene.bodies[i].mass_kg * (std::abs(s.velocity()[3 * i]) + std::abs(s.velocity()[3 * i + 1]));
  return sum;
}

double turnover(const LedgerRow& r0, const LedgerRow& r) {
  return std::abs(r0.kinetic_j) + std::abs(r.kinetic_j) + std::abs(r.spring_j) + std::abs(r.damping_j) +
         std::abs(r.slip_j) + std::abs(r.external_work_j);
}

// A 0.5 m cell without gravity, periodic along x (and y when periodic_y); kn = 1e6 N/m, ks = 5e5 N/m,
// friction 30 degrees, damping ratios 0.3 (normal) and 0.1 (shear).
SceneBuilder periodic_cell(bool periodic_y) {
  SceneBuilder sb;
  sb.scene.gravity_m_s2 = {0.0, 0.0};
  sb.scene.domain = {0.0, 0.5, 0.0, 0.5};
  sb.scene.domain.periodic_x = true;
  sb.scene.domain.periodic_y = periodic_y;
  Material& m = sb.scene.material;
  m.normal_stiffness_n_m = 1e6;
  m.shear_stiffness_n_m = 5e5;
  m.normal_damping_ratio = 0.3;
  m.shear_damping_ratio = 0.1;
  m.friction_angle_deg = 30.0;
  return sb;
}

// A gas of count discs (radii 10-20 mm) and, with shapes, a polygon, a capsule and a two-disc clump, in a
// doubly periodic cell (periodic_cell()).
SceneBuilder periodic_gas(int count, bool shapes) {
  SceneBuilder sb = periodic_cell(true);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < count; ++i) {
    const double x = 0.025 + 0.045 * (i % 11), y = 0.025 + 0.045 * (i / 11);
    sb.disc({x, y}, 0.01 + 0.01 * u(rng), {4.0 * (u(rng) - 0.5), 4.0 * (u(rng) - 0.5)});
  }
  if (shapes) {
    Shape poly;
    poly.kind = ShapeKind::polygon;
    poly.radius_m = 5e-4;
    poly.vertices = {{0.47, 0.41}, {0.50, 0.408}, {0.51, 0.43}, {0.48, 0.445}};  // across x = 0.5
    sb.add({poly}, {1.5, 1.0}, 3.0);
    Shape seg;
    seg.kind = ShapeKind::segment;
    seg.p0 = {0.10, 0.40};
    seg.p1 = {0.14, 0.41};
    seg.radius_m = 0.005;
    sb.add({seg}, {-1.0, 1.5}, -2.0);
    Shape c1, c2;
    c1.p0 = {0.29, 0.44};
    c1.radius_m = 0.012;
    c2.p0 = {0.31, 0.44};
    c2.radius_m = 0.012;
    sb.add({c1, c2}, {1.0, -1.2}, 1.0);
  }
  sb.finalize();
  return sb;
}

// The crossings of the boundary: bodies whose wrapped centre jumped by more than half the cell.
int count_wraps(const BodyStateArray& before, const BodyStateArray& after, double period) {
  int wraps = 0;
  for (std::size_t k = 0; k < 3 * before.body_count; k += 3)
    for (int c = 0; c < 2; ++c)
      if (std::abs(after.position()[k + c] - before.position()[k + c]) > 0.5 * period) ++wraps;
  return wraps;
}

void expect_gas_invariants(const Scene& scene, Stepper& st, std::uint64_t steps, const char* what,
                           double ledger_tolerance) {
  const BodyStateArray s0 = st.synchronized_state();
  const Vec2 p0 = momentum(scene, s0);
  const double scale = momentum_scale(scene, s0);
  const LedgerRow r0 = st.row();
  int wraps = 0;
  BodyStateArray before = s0;
  for (std::uint64_t k = 500; k <= steps; k += 500) {
    st.advance_to(k);
    const BodyStateArray now = st.synchronized_state();
    wraps += count_wraps(before, now, 0.5);
    before = now;
    const Vec2 p = momentum(scene, now);
    // Round-off: each step's sum of contact forces cancels to a few ulps of the largest term.
    EXPECT_NEAR(p.x, p0.x, 1e-12 * scale) << what << " step " << k;
    EXPECT_NEAR(p.y, p0.y, 1e-12 * scale) << what << " step " << k;
  }
  const LedgerRow r = st.row();
  EXPECT_GT(wraps, 20) << what << ": the bodies must cross the boundary";
  EXPECT_GT(r.damping_j + r.slip_j, 0.1 * r0.kinetic_j) << what << ": the gas must dissipate";
  EXPECT_LT(std::abs(r.energy_error_j), ledger_tolerance * turnover(r0, r)) << what;
}

// Central difference, discs (the plain-disc kernel's periodic instantiation) and the generic pass on
// the same scene (the same forces), then ARKODE (classic RK4, fixed steps). Ledger tolerance: the dashpot
// force jumps at each contact onset, which leaves every scheme without located onsets a first-order
// error per event (docs/verification.md sec. 1) of about c v_n^2 dt / 2 and random sign: with
// c = 2 zeta sqrt(m* kn) < 600 N s/m, a typical v_n of 0.5 m/s and dt = 0.005 of the contact period
// (2e-5 s), about 1e-3 J; a random walk over some hundred events gives a few 1e-2 J at most, below 1e-3 of
// the 100 J turnover, the tolerance.
TEST(PeriodicGas, ConservesMomentumToRoundOffAndClosesItsLedger) {
  for (bool shapes : {false, true}) {
    SceneBuilder sb = periodic_gas(88, shapes);
    const Scene& scene = sb.scene;
    double m_min = 1e300;
    for (const Body& body : scene.bodies) m_min = std::min(m_min, body.mass_kg);
    const double dt = 0.005 * 2.0 * M_PI * std::sqrt(0.5 * m_min / scene.material.normal_stiffness_n_m);
    auto cd = testing::central_difference(scene, sb.state(), dt);
    expect_gas_invariants(scene, *cd, 10000,
                          shapes ? "central difference, shapes" : "central difference, discs", 1e-3);
    if (!shapes) {
      ForcePaths generic;
      generic.disc_kernel = false;
      generic.plain_disc_path = false;
      auto reference = testing::central_difference(scene, sb.state(), dt, generic);
      reference->advance_to(10000);
      EXPECT_EQ(reference->synchronized_state().data, cd->synchronized_state().data)
          << "the disc kernel's periodic images are the generic pass's";
    }
    StepperChoice choice;
    choice.integrator = "arkode";
    choice.dt_s = dt;
    ArkodeStepper ark(scene, sb.state(), choice);
    expect_gas_invariants(scene, ark, 10000, shapes ? "ARKODE, shapes" : "ARKODE, discs", 1e-3);
  }
}

// Two discs (r = 10 mm) meeting obliquely (normal 30 degrees off y) while both drift at 1 m/s along x
// across the boundary of an x-periodic cell; kn = 1e4 N/m so the contact lasts about 20 ms, 2 r of drift,
// with several list rebuilds and wraps in it. Friction 0.3: the shear spring sticks, then slides. The
// same pair in an open box is the reference; tolerance 1e-9 of the velocities (the positions differ by
// one period, so the sums round differently). A lone disc crossing keeps its velocity exactly.
// drift_m_s and x_centre_m (the pair's centre at the start) default to that scene.
SceneBuilder crossing_pair(bool periodic, double drift_m_s = 1.0, double x_centre_m = 0.19) {
  SceneBuilder sb;
  sb.scene.gravity_m_s2 = {0.0, 0.0};
  sb.scene.domain = periodic ? Domain{0.0, 0.2, 0.0, 0.2} : Domain{-1.0, 1.0, 0.0, 0.2};
  sb.scene.domain.periodic_x = periodic;
  Material& m = sb.scene.material;
  m.normal_stiffness_n_m = 1e4;
  m.shear_stiffness_n_m = 5e3;
  m.friction_angle_deg = std::atan(0.3) * 180.0 / M_PI;
  m.normal_damping_ratio = 0.1;
  const double r = 0.01, d = 2.0 * r + 1e-4;
  sb.disc({x_centre_m - 0.5 * d * 0.5, 0.1 - 0.5 * d * std::sqrt(3.0) / 2.0}, r, {drift_m_s, 0.05});
  sb.disc({x_centre_m + 0.5 * d * 0.5, 0.1 + 0.5 * d * std::sqrt(3.0) / 2.0}, r, {drift_m_s, -0.05});
  sb.disc({0.05, 0.05}, 0.005, {-0.7, 0.0});  // alone: crosses at x = 0
  sb.finalize();
  return sb;
}

TEST(PeriodicCrossing, ABodyKeepsItsVelocityAndItsContactsAcrossTheBoundary) {
  SceneBuilder periodic = crossing_pair(true), open = crossing_pair(false);
  const double dt = 2e-5;
  auto cd = testing::central_difference(periodic.scene, periodic.state(), dt);
  auto ref = testing::central_difference(open.scene, open.state(), dt);
  bool touched_across = false;
  std::uint64_t in_contact = 0;
  for (std::uint64_t k = 50; k <= 2000; k += 50) {
    cd->advance_to(k);
    ref->advance_to(k);
    const BodyStateArray s = cd->synchronized_state(), q = ref->synchronized_state();
    const double xa = s.position()[0], xb = s.position()[3];
    if (cd->row().contacts > 0) {
      ++in_contact;
      touched_across = touched_across || std::abs(xb - xa) > 0.1;  // A and B on either side of x = 0
    }
    EXPECT_EQ(cd->row().contacts, ref->row().contacts) << "step " << k;
    for (int c : {0, 1, 2, 3, 4, 5})
      EXPECT_NEAR(s.velocity()[c], q.velocity()[c], 1e-9) << "step " << k << " component " << c;
    EXPECT_EQ(s.velocity()[6], -0.7) << "the lone disc's velocity";
    // x(t) = x0 + v t, wrapped by whole periods (between rebuilds it may stand outside the cell).
    const double off = s.position()[6] - (0.05 - 0.7 * static_cast<double>(k) * dt);
    EXPECT_NEAR(off - 0.2 * std::nearbyint(off / 0.2), 0.0, 1e-12) << "step " << k;
  }
  EXPECT_TRUE(touched_across) << "the pair must be in contact across the boundary";
  EXPECT_GT(in_contact, 10u);
  // The collision changed the velocities (it happened), and identically in both boxes.
  EXPECT_GT(std::abs(cd->synchronized_state().velocity()[1] - 0.05), 0.01);
}

// nx = 6 columns of ny = 5 discs (r = 10 mm) touching in a square lattice between fixed side walls and a
// fixed floor, top wall servo-controlled to sigma = 2e4 Pa, frictionless, normal damping ratio 0.7 (walls
// undamped). PFC's gain G = alpha L / (k_wall N_c dt) with alpha = 0.1. Tolerances: 1e-4 of the target
// stress and of the compression (the servo's residual after many of its time constants).
TEST(ServoWall, SettlesAtItsTargetStressOnAnElasticLattice) {
  const int nx = 6, ny = 5;
  const double r = 0.01, kn = 1e6, sigma = 2e4;
  SceneBuilder sb;
  sb.scene.gravity_m_s2 = {0.0, 0.0};
  sb.scene.domain = {0.0, nx * 2 * r, 0.0, ny * 2 * r};
  Material& m = sb.scene.material;
  m.normal_stiffness_n_m = kn;
  m.shear_stiffness_n_m = 0.0;
  m.friction_angle_deg = 0.0;
  m.normal_damping_ratio = 0.7;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) sb.disc({(2 * i + 1) * r, (2 * j + 1) * r}, r);
  sb.finalize();
  const double m_disc = sb.scene.bodies[0].mass_kg;
  const double dt = 0.1 * std::sqrt(m_disc / (2.0 * kn));
  BoundaryControl& b = sb.scene.boundary;
  b.wall[3].mode = SideMode::servo;
  b.wall[3].target_stress_pa = sigma;
  b.servo_gain_m_s_pa = 0.1 * sb.scene.domain.width_m() / (kn * nx * dt);
  b.servo_max_velocity_m_s = 0.05;
  auto cd = testing::central_difference(sb.scene, sb.state(), dt);
  cd->advance_to(200000);
  const BoundarySums sums = cd->boundary_sums();
  const BoundaryState now = cd->boundary_state();
  const double stress = sums.side_force_n[3] / now.side_length_m(3);
  EXPECT_NEAR(stress, sigma, 1e-4 * sigma);
  const double column_force = sigma * 2.0 * r;
  const double shortening = column_force * ((ny - 1) / kn + 2.0 / kn);
  EXPECT_NEAR(ny * 2 * r - now.box.ymax_m, shortening, 1e-4 * shortening);
  // The servo's work is in the ledger: the wall put in the stored energy and the dissipation.
  const LedgerRow row = cd->row();
  EXPECT_GT(row.external_work_j, 0.0);
  EXPECT_LT(std::abs(row.energy_error_j), 1e-3 * row.external_work_j);
}

// The hexagonal lattice of equal frictionless discs (r = 10 mm, a = 2 r, touching), nx = 8 by ny = 8 in a
// doubly periodic cell, normal damping ratio 0.5.
SceneBuilder hex_lattice(double kn) {
  const int nx = 8, ny = 8;
  const double r = 0.01, a = 2.0 * r, h = a * std::sqrt(3.0) / 2.0;
  SceneBuilder sb;
  sb.scene.gravity_m_s2 = {0.0, 0.0};
  sb.scene.domain = {0.0, nx * a, 0.0, ny * h};
  sb.scene.domain.periodic_x = sb.scene.domain.periodic_y = true;
  Material& m = sb.scene.material;
  m.normal_stiffness_n_m = kn;
  m.shear_stiffness_n_m = 0.0;
  m.friction_angle_deg = 0.0;
  m.normal_damping_ratio = 0.5;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) sb.disc({(i + 0.25 + 0.5 * (j % 2)) * a, (j + 0.5) * h}, r);
  sb.finalize();
  return sb;
}

// Servo cell to an isotropic stress p (both axes): at equilibrium the cell has shortened by e per axis
// with p = sqrt(3) kn e / (1 - e), i.e. K = p / eps_v -> sqrt(3) kn / 2 as e -> 0. Tolerances: 1e-4 of p
// and of e, the servo's residual after 15 of its time constants (e^-15 = 3e-7, with margin for its slower
// modes); the exact finite-strain form is used for e, so only the residual and round-off remain; K to
// 1e-3 (its O(e) = 3e-5 departure from the small-strain value, and the residual).
TEST(HexLattice, IsotropicCompressionFollowsTheBulkModulusOfTheLattice) {
  const double kn = 1e6, p = 50.0;  // e about 3e-5
  SceneBuilder sb = hex_lattice(kn);
  const double m_disc = sb.scene.bodies[0].mass_kg;
  const double dt = 0.1 * std::sqrt(m_disc / (2.0 * kn));
  BoundaryControl& b = sb.scene.boundary;
  for (CellControl& c : b.cell) {
    c.mode = SideMode::servo;
    c.target_stress_pa = p;
  }
  // Time constant of the servo 1 / (G M), M about 3 sqrt(3) kn / 4 (lambda + 2 mu): 50 contact periods.
  const double period = 2.0 * M_PI * std::sqrt(m_disc / (2.0 * kn));
  b.cell_servo_gain_1_s_pa = 1.0 / (50.0 * period * 0.75 * std::sqrt(3.0) * kn);
  b.cell_max_strain_rate_1_s = 1.0;
  auto cd = testing::central_difference(sb.scene, sb.state(), dt);
  const std::uint64_t steps = static_cast<std::uint64_t>(15.0 * 50.0 * period / dt);
  cd->advance_to(steps);
  const BoundaryState now = cd->boundary_state();
  const BoundarySums sums = cd->boundary_sums();
  const double area = now.box.area_m2();
  EXPECT_NEAR(sums.virial_n_m[0] / area, p, 1e-4 * p);
  EXPECT_NEAR(sums.virial_n_m[3] / area, p, 1e-4 * p);
  const double e_x = 1.0 - now.box.width_m() / sb.scene.domain.width_m();
  const double e_y = 1.0 - now.box.height_m() / sb.scene.domain.height_m();
  const double e_expected = p / (std::sqrt(3.0) * kn + p);  // p = sqrt(3) kn e / (1 - e)
  EXPECT_NEAR(e_x, e_expected, 1e-4 * e_expected);
  EXPECT_NEAR(e_y, e_expected, 1e-4 * e_expected);
  const double eps_v = 1.0 - area / sb.scene.domain.area_m2();
  EXPECT_NEAR(p / eps_v, std::sqrt(3.0) * kn / 2.0, 1e-3 * kn) << "K = sqrt(3) kn / 2 to O(e)";
  // The cell's stress power is booked: the ledger closes on the work it did.
  const LedgerRow row = cd->row();
  EXPECT_GT(row.external_work_j, 0.0);
  EXPECT_LT(std::abs(row.energy_error_j), 1e-3 * row.external_work_j);
}

// Poisson's ratio: after an isotropic pre-compression p0, the cell is shortened along x at a small strain
// rate by d eps_x while the y servo holds sigma_yy = p0; the lateral strain increment is
// d eps_y = -nu d eps_x with nu = 1/3. Tolerance 2e-3 of nu: the pre-stress changes the tangent moduli by
// O(e0) and the finite increment adds O(d eps_x), both about 3e-5 here, and the y servo's residual after
// 15 time constants of the hold.
TEST(HexLattice, UniaxialStrainGivesPoissonsRatioOneThird) {
  const double kn = 1e6, p0 = 50.0;
  SceneBuilder sb = hex_lattice(kn);
  const double m_disc = sb.scene.bodies[0].mass_kg;
  const double dt = 0.1 * std::sqrt(m_disc / (2.0 * kn));
  const double period = 2.0 * M_PI * std::sqrt(m_disc / (2.0 * kn));
  BoundaryControl& b = sb.scene.boundary;
  for (CellControl& c : b.cell) {
    c.mode = SideMode::servo;
    c.target_stress_pa = p0;
  }
  b.cell_servo_gain_1_s_pa = 1.0 / (50.0 * period * 0.75 * std::sqrt(3.0) * kn);
  b.cell_max_strain_rate_1_s = 1.0;
  auto pre = testing::central_difference(sb.scene, sb.state(), dt);
  const std::uint64_t settle = static_cast<std::uint64_t>(15.0 * 50.0 * period / dt);
  pre->advance_to(settle);
  const BoundaryState start = pre->boundary_state();
  // Continue from the settled state with x strain-controlled: d eps_x = 3e-5 over 5 servo time constants,
  // then held (fixed) while y settles: the end state is the static equilibrium, whatever the path.
  Scene loaded = sb.scene;
  loaded.domain = start.box;
  const double d_eps = 3e-5, ramp_s = 5.0 * 50.0 * period;
  loaded.boundary.cell[0].mode = SideMode::velocity;
  loaded.boundary.cell[0].strain_rate_1_s = d_eps / ramp_s;
  loaded.finalize();
  auto ramp = testing::central_difference(loaded, pre->synchronized_state(), dt);
  ramp->advance_to(static_cast<std::uint64_t>(ramp_s / dt));
  Scene held = loaded;
  held.domain = ramp->boundary_state().box;
  held.boundary.cell[0].mode = SideMode::fixed;
  held.finalize();
  auto hold = testing::central_difference(held, ramp->synchronized_state(), dt);
  hold->advance_to(settle);
  const BoundaryState end = hold->boundary_state();
  const double deps_x = 1.0 - end.box.width_m() / start.box.width_m();
  const double deps_y = 1.0 - end.box.height_m() / start.box.height_m();
  ASSERT_GT(deps_x, 0.5 * d_eps);
  EXPECT_NEAR(-deps_y / deps_x, 1.0 / 3.0, 2e-3 / 3.0);
  const BoundarySums sums = hold->boundary_sums();
  EXPECT_NEAR(sums.virial_n_m[3] / end.box.area_m2(), p0, 1e-3 * p0);
}

// A pressed packing of 121 discs (radii 22-26 mm on an 11 x 11 lattice of pitch 45.5 mm: most neighbours
// and wall neighbours in contact) in a cell periodic along x (pairs across x = 0.5 m), between walls at y = 0
// and 0.5 m; the cell and the walls move (rates of xmin, xmax, ymin, ymax: -0.03, 0.05, 0.02, -0.04 m/s), the
// bodies have random velocities, the slots random shear history. One evaluation per path (generic, plain-disc
// kernel, its lanes) in each form, and with rolling resistance (the general pass): every output, the boundary
// sums (side forces, virial, the rate form's external power) included, must be the same bits (no tolerance:
// the paths do the same IEEE operations in the same order).
TEST(BoundaryPaths, DiscKernelAndLanesGiveTheGenericBitsWithImagesMovingSidesAndSums) {
  for (const double mu_r : {0.0, 0.1}) {
    SceneBuilder sb = periodic_cell(false);
    sb.scene.material.rolling_friction = mu_r;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double kPitch = 0.5 / 11.0;  // the cell's period over 11 columns
    for (int i = 0; i < 121; ++i)
      sb.disc({(i % 11 + 0.5) * kPitch + 0.002 * (u(rng) - 0.5), (i / 11 + 0.5) * kPitch},
              0.022 + 0.004 * u(rng), {u(rng) - 0.5, u(rng) - 0.5}, 2.0 * (u(rng) - 0.5));
    const Scene& scene = sb.finalize();
    const BodyStateArray state = sb.state();
    BoundaryState bs;
    bs.box = scene.domain;
    bs.rate_m_s = {-0.03, 0.05, 0.02, -0.04};
    ContactList list;
    list.skin_m = default_skin(scene);
    std::vector<std::int64_t> previous;
    list.build(scene, state.view(), previous, &bs.box);
    std::vector<ContactHistory> history(list.slots.size());
    std::vector<RollingHistory> rolling(list.slots.size());
    std::vector<double> shear(list.slots.size()), angle(list.slots.size());
    std::uniform_real_distribution<double> w(-1.0, 1.0);
    for (std::size_t k = 0; k < history.size(); ++k) {
      history[k] = {{2e-4 * w(rng), 50.0 * w(rng)}, {20.0 * w(rng), 10.0 * w(rng)}};
      rolling[k] = {1e-3 * w(rng), 0.1 * w(rng)};
      shear[k] = 2e-4 * w(rng);
      angle[k] = 1e-3 * w(rng);
    }
    for (const ShearForm form : {ShearForm::increment, ShearForm::rate}) {
      ForceRequest req;
      req.form = form;
      req.dt_s = 1e-5;
      req.boundary = &bs;
      req.record_shear_force = true;
      if (form == ShearForm::increment) {
        req.history = history.data();
        req.rolling_history = rolling.data();
      } else {
        req.shear_displacement_m = shear.data();
        req.rolling_angle_rad = angle.data();
      }
      const auto evaluate = [&](bool kernel, bool lanes) {
        ForceRequest with_path = req;
        with_path.paths.plain_disc_path = kernel;
        with_path.paths.disc_kernel = kernel;
        with_path.paths.disc_lanes = lanes;
        ForceWorkspace ws;
        ForceResult r;
        evaluate_forces(scene, state.view(), list, with_path, ws, r);
        return r;
      };
      const ForceResult generic = evaluate(false, false);
      const char* what = form == ShearForm::increment ? "increment form" : "rate form";
      EXPECT_GT(generic.active_contacts, 150u) << what;
      EXPECT_NE(generic.boundary.side_force_n[1], 0.0) << what << ": pairs across the periodic boundary";
      EXPECT_NE(generic.boundary.side_force_n[2], 0.0) << what << ": the bottom wall in contact";
      for (const bool lanes : {false, true}) {
        const ForceResult path = evaluate(true, lanes);
        const std::string name =
            std::string(what) + (lanes ? ", lanes" : ", scalar kernel") + (mu_r > 0.0 ? ", rolling" : "");
        const auto same = [](const auto& x, const auto& y) {
          return x.size() == y.size() &&
                 (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0);
        };
        EXPECT_TRUE(same(generic.generalized_force, path.generalized_force)) << name;
        EXPECT_TRUE(same(generic.new_history, path.new_history)) << name;
        EXPECT_TRUE(same(generic.shear_rate_m_s, path.shear_rate_m_s)) << name;
        EXPECT_TRUE(same(generic.shear_force_n, path.shear_force_n)) << name;
        EXPECT_TRUE(same(generic.new_rolling_history, path.new_rolling_history)) << name;
        EXPECT_TRUE(same(generic.rolling_rate_rad_s, path.rolling_rate_rad_s)) << name;
        EXPECT_TRUE(same(generic.boundary.side_force_n, path.boundary.side_force_n)) << name;
        EXPECT_TRUE(same(generic.boundary.virial_n_m, path.boundary.virial_n_m)) << name;
        const double g[] = {generic.spring_energy_j, generic.damping_increment_j, generic.slip_increment_j,
                            generic.damping_power_w, generic.slip_power_w,        generic.external_power_w,
                            generic.rolling_power_w, generic.rolling_increment_j};
        const double p[] = {path.spring_energy_j, path.damping_increment_j, path.slip_increment_j,
                            path.damping_power_w, path.slip_power_w,        path.external_power_w,
                            path.rolling_power_w, path.rolling_increment_j};
        EXPECT_EQ(std::memcmp(g, p, sizeof g), 0) << name;
        EXPECT_EQ(generic.active_contacts, path.active_contacts) << name;
      }
    }
  }
}

}  // namespace
// ---------------------------------------------------------------------------------------------
// 6. ARKODE's events through the boundary.
// ---------------------------------------------------------------------------------------------

StepperChoice arkode_with(EventMode events, double dt) {
  StepperChoice choice;
  choice.integrator = "arkode";
  choice.dt_s = dt;
  choice.events = events;
  return choice;
}

// The crossing pair of PeriodicCrossing under ARKODE (classic RK4, dt = 2e-5 s, 1/1000 of the contact's
// duration), with contact events and with every event (the pair sticks, then slides): the periodic run
// matches the open box. Twice: as there (the pair drifts across the boundary during its contact, its onset
// and separation on one side of it), and straddling the boundary at 0.2 m/s from its onset to its
// separation, so that every event is located on the margins of B's image. Tolerance 1e-9 m/s, as there:
// the events are located on margins computed from positions one period apart, which round differently (a
// root moved by round-off, about 1e-16 s, changes the velocities far less).
TEST(PeriodicCrossing, ArkodeEventsThroughTheBoundaryMatchTheOpenBox) {
  for (const EventMode events : {EventMode::contacts, EventMode::all})
    for (const bool straddling : {false, true}) {
      const double drift = straddling ? 0.2 : 1.0, centre = straddling ? 0.198 : 0.19;
      SceneBuilder periodic = crossing_pair(true, drift, centre), open = crossing_pair(false, drift, centre);
      const StepperChoice choice = arkode_with(events, 2e-5);
      ArkodeStepper ark(periodic.scene, periodic.state(), choice);
      ArkodeStepper ref(open.scene, open.state(), choice);
      const std::string what = std::string(event_mode_name(events)) + (straddling ? ", straddling" : "");
      bool touched_across = false;
      for (std::uint64_t k = 50; k <= 2000; k += 50) {
        ark.advance_to(k);
        ref.advance_to(k);
        const BodyStateArray s = ark.synchronized_state(), q = ref.synchronized_state();
        if (ark.row().contacts > 0)
          touched_across = touched_across || std::abs(s.position()[3] - s.position()[0]) > 0.1;
        EXPECT_EQ(ark.row().contacts, ref.row().contacts) << what << " step " << k;
        for (int c : {0, 1, 2, 3, 4, 5})
          EXPECT_NEAR(s.velocity()[c], q.velocity()[c], 1e-9) << what << " step " << k << " component " << c;
      }
      EXPECT_TRUE(touched_across) << what << ": the pair must be in contact across the boundary";
      EXPECT_GT(std::abs(ark.synchronized_state().velocity()[1] - 0.05), 0.01) << what << ": it collided";
      EXPECT_GE(ark.counters().events, 2) << what << ": the onset and separation were located";
      EXPECT_EQ(ark.counters().events, ref.counters().events) << what;
      if (events == EventMode::all) {
        EXPECT_GE(ark.counters().events, 3) << "and a stick-slip switch";
      }
    }
}

// A disc (r = 10 mm) at v_in = -1 m/s onto the left wall moving at u = +0.2 m/s (walls.left.mode =
// velocity), no gravity, frictionless, undamped, ARKODE with contact events, classic RK4 at dt = 1/500 of
// the contact period: after the bounce v_out = 2 u - v_in = 1.4 m/s. Tolerance 1e-8 m/s: RK4's error over
// the ~250 steps in contact, (omega dt)^5 / 120 = 8e-13 per step of the contact velocity, with margin for
// the dense output at the two located events.
TEST(MovingWall, ArkodeEventsBounceOffAMovingWallAsInItsFrame) {
  const double u = 0.2, v_in = -1.0, r = 0.01, kn = 1e5;
  SceneBuilder sb;
  sb.scene.gravity_m_s2 = {0.0, 0.0};
  sb.scene.domain = {0.0, 1.0, 0.0, 1.0};
  sb.scene.material.normal_stiffness_n_m = kn;
  sb.scene.material.shear_stiffness_n_m = 0.0;
  sb.scene.material.friction_angle_deg = 0.0;
  sb.scene.boundary.wall[0].mode = SideMode::velocity;
  sb.scene.boundary.wall[0].inward_velocity_m_s = u;
  sb.disc({0.05, 0.5}, r, {v_in, 0.0});
  sb.finalize();
  const double m = sb.scene.bodies[0].mass_kg;
  const double period = 2.0 * M_PI * std::sqrt(m / kn);
  ArkodeStepper ark(sb.scene, sb.state(), arkode_with(EventMode::contacts, period / 500.0));
  // Contact at t = (0.05 - r) / (u - v_in) = 0.033 s, lasting half a period; run to twice that.
  const double t_end = 2.0 * (0.05 - r) / (u - v_in) + period;
  ark.advance_to(static_cast<std::uint64_t>(t_end / (period / 500.0)));
  EXPECT_EQ(ark.row().contacts, 0u) << "the disc must have left the wall";
  EXPECT_NEAR(ark.synchronized_state().velocity()[0], 2.0 * u - v_in, 1e-8);
  EXPECT_EQ(ark.counters().events, 2) << "the onset and the separation, located";
  std::printf("v_out %.15f, 2u - v_in %.15f\n", ark.synchronized_state().velocity()[0], 2.0 * u - v_in);
}

// The ledger of ARKODE with located contact events (classic RK4, fixed steps): the periodic gas of
// PeriodicGas (88 discs, 10,000 steps at 0.005 of the contact period), and the same gas in a cell
// servo-controlled to 2e4 Pa along both axes (gain 1e-4 1/(s Pa), at most 1 1/s: the gas's own stress is
// far below the target, so the cell shortens at the cap, by about 18 %), whose stress power is booked in
// external_work. With the onsets and separations located, the first-order error of PeriodicGas (the
// dashpot's jump inside a step) is gone: each contact phase is a smooth piece, integrated by RK4 with an
// energy error of order (omega dt)^4 of its stored energy, omega dt <= 2 pi 0.005 = 0.031 for the lightest
// pair (dt is 0.005 of its period), (omega dt)^4 = 1e-6; the stored energies of all the contacts sum to
// about the turnover (each collision stores at most its pair's kinetic energy), so the closure is bounded by
// about 1e-6 of the turnover, the tolerance (measured 2e-10 to 6e-10: the constant is small and the errors
// of the contacts have either sign). Without events the closure is first order (5e-5 of the turnover
// here, measured). The servo cell's work must stand far above that tolerance (more than 1e-2 of the
// turnover), so that the closure would fail without it.
TEST(PeriodicGas, ArkodeLedgerClosesWithContactEvents) {
  SceneBuilder sb = periodic_gas(88, false);
  double m_min = 1e300;
  for (const Body& body : sb.scene.bodies) m_min = std::min(m_min, body.mass_kg);
  const double dt = 0.005 * 2.0 * M_PI * std::sqrt(0.5 * m_min / sb.scene.material.normal_stiffness_n_m);
  for (const bool servo : {false, true}) {
    if (servo) {
      BoundaryControl& b = sb.scene.boundary;
      for (CellControl& c : b.cell) {
        c.mode = SideMode::servo;
        c.target_stress_pa = 2e4;
      }
      b.cell_servo_gain_1_s_pa = 1e-4;
      b.cell_max_strain_rate_1_s = 1.0;
      sb.finalize();
    }
    for (const EventMode events : {EventMode::contacts, EventMode::all}) {
      const std::string what = std::string(servo ? "servo cell, " : "fixed cell, ") + event_mode_name(events);
      ArkodeStepper ark(sb.scene, sb.state(), arkode_with(events, dt));
      const LedgerRow r0 = ark.row();
      ark.advance_to(10000);
      const LedgerRow r = ark.row();
      const double closure = std::abs(r.energy_error_j) / turnover(r0, r);
      std::printf("%s: closure %.2e of the turnover %.1f J, external work %.3f J, events %ld\n", what.c_str(),
                  closure, turnover(r0, r), r.external_work_j, ark.counters().events);
      EXPECT_LT(closure, 1e-6) << what;
      EXPECT_GT(ark.counters().events, 100) << what << ": the contacts' onsets and separations";
      EXPECT_GT(r.damping_j + r.slip_j, 0.1 * r0.kinetic_j) << what << ": the gas must dissipate";
      if (!servo) {
        EXPECT_EQ(r.external_work_j, 0.0) << what;
        continue;
      }
      EXPECT_LT(ark.boundary_state().box.width_m(), 0.9 * 0.5) << what << ": the cell shortened";
      EXPECT_GT(r.external_work_j, 1e-2 * turnover(r0, r)) << what << ": the cell's work is booked";
    }
  }
}

}  // namespace dem2d
