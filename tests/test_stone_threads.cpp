// Threads on a stone bed: the polygon pairs' manifolds (convex_manifold.hpp) through the threaded force pass
// give the serial pass's bits, and the pair shortcuts (bounding circles, centroid-line and edge-normal
// separations) change nothing.
//
// Physics: 240 random stones (ballast_stones.hpp: 5 to 8 vertices, sieve 30 to 50 mm, rounding 0.5 mm;
// 2650 kg/m^3, kn = 1e8 N/m, ks = 5e7 N/m, friction 40 degrees, damping ratio 0.3) dropped from a square
// lattice in a box under gravity, with random velocities (components uniform in [-0.5, 0.5] m/s) and
// spins, integrated by central difference for 1,500 steps of 0.1 of the critical step: faces land on
// faces, corners slide off, manifolds form, hand over and end, and the sharing force acts.
//
// Held to: the threaded pass stores each slot's force (the sharing force of a manifold included, in its
// slots) and gathers every body's forces in ascending slot order, the order in which the serial pass sums
// them, so positions and velocities after the run are identical bit for bit to the serial pass's (memcmp)
// for 2 threads; the pass with its shortcuts off (ForcePaths::circle_fast_path = false, which also
// turns the polygon pairs' shortcuts off) gives the same bits too, since a skipped pair writes what an
// evaluated pair out of contact writes; the pass that searches every pair's reference face (no face reused,
// ForcePaths::face_reuse = false) the same bits and ledger as well. The energy sums are added per thread,
// then in thread order: equal to the serial ones within 1e-9 relative (round-off of the reordered sum).
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <random>

#include "ballast/ballast_stones.hpp"
#include "contact/critical_time_step.hpp"
#include "contact/force_evaluation.hpp"
#include "test_support.hpp"

namespace dem2d {
namespace {

struct Outcome {
  BodyStateArray state;
  LedgerRow row;
  std::size_t contacts_seen = 0;
};

testing::SceneBuilder stone_box() {
  testing::SceneBuilder sb;
  Material& m = sb.scene.material;
  m.density_kg_m3 = 2650.0;
  m.normal_stiffness_n_m = 1e8;
  m.shear_stiffness_n_m = 5e7;
  m.normal_damping_ratio = 0.3;
  m.shear_damping_ratio = 0.3;
  m.friction_angle_deg = 40.0;
  const int columns = 16, rows = 15;
  const double pitch = 0.06;
  sb.scene.domain = {0.0, columns * pitch, 0.0, (rows + 1) * pitch};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const StoneShapeSettings shape;
  for (int i = 0; i < columns * rows; ++i) {
    const Stone st = random_stone(rng, 0.03 + 0.02 * u(rng), shape);
    Shape s;
    s.kind = ShapeKind::polygon;
    s.radius_m = 5e-4;
    const Vec2 at{(i % columns + 0.5) * pitch, (i / columns + 0.5) * pitch};
    const double theta = 2.0 * kPi * u(rng);
    for (const Vec2& v : st.ring) s.vertices.push_back(at + rotate(v, theta));
    sb.add({s}, {u(rng) - 0.5, u(rng) - 0.5}, 20.0 * (u(rng) - 0.5));
  }
  return sb;
}

Outcome run(int threads, ForcePaths options = {}) {
  testing::SceneBuilder sb = stone_box();
  const Scene& scene = sb.finalize();
  const ForcePaths paths = testing::use_threads(threads, options);
  const double dt = 0.1 * critical_time_step(scene).dt_s;
  auto cd = testing::central_difference(scene, sb.state(), dt, paths);
  Outcome out;
  for (std::uint64_t s = 100; s <= 1500; s += 100) {
    cd->advance_to(s);
    out.contacts_seen = std::max(out.contacts_seen, cd->row().contacts);
  }
  out.state = cd->synchronized_state();
  out.row = cd->row();
  testing::use_threads(1);
  return out;
}

bool same_bits(const BodyStateArray& a, const BodyStateArray& b) {
  return a.data.size() == b.data.size() &&
         std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(double)) == 0;
}

TEST(StoneThreads, TwoThreadsGiveTheSerialBits) {
  if (omp_get_num_procs() < 2) GTEST_SKIP() << "one core";
  const Outcome serial = run(1), threaded = run(2);
  EXPECT_GT(serial.contacts_seen, 100u);  // the bed did land
  EXPECT_TRUE(same_bits(serial.state, threaded.state));
  EXPECT_NEAR(threaded.row.spring_j, serial.row.spring_j, 1e-9 * std::abs(serial.row.spring_j));
  EXPECT_NEAR(threaded.row.damping_j, serial.row.damping_j, 1e-9 * std::abs(serial.row.damping_j));
  EXPECT_NEAR(threaded.row.slip_j, serial.row.slip_j, 1e-9 * std::abs(serial.row.slip_j));
}

// The reference faces reused while provably unchanged (reference_face.hpp) give the bits of a search at
// every evaluation: the same state after the run, and the same ledger.
TEST(StoneThreads, ReusedReferenceFacesChangeNoBits) {
  ForcePaths searched;
  searched.face_reuse = false;
  const Outcome reused = run(1), every = run(1, searched);
  EXPECT_GT(reused.contacts_seen, 100u);
  EXPECT_TRUE(same_bits(reused.state, every.state));
  EXPECT_EQ(reused.row.spring_j, every.row.spring_j);
  EXPECT_EQ(reused.row.damping_j, every.row.damping_j);
  EXPECT_EQ(reused.row.slip_j, every.row.slip_j);
}

TEST(StoneThreads, PairShortcutsChangeNoBits) {
  ForcePaths off;
  off.circle_fast_path = false;
  EXPECT_TRUE(same_bits(run(1).state, run(1, off).state));
}

}  // namespace
}  // namespace dem2d
