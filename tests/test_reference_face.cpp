// The reference face reused while provably unchanged (src/detection/reference_face.hpp) against the
// separating axes' search it stands in for.
//
// Held to: the search picks, over both cores' edges, the largest separation s_i = min_j (b_j - a_i) . n_i.
// Between two poses (d = x_B - x_A, theta_A, theta_B) every s_i of A's edges moves by at most
// |d' - d| + |theta_A' - theta_A| |d| + |phi' - phi| r_B (phi = theta_B - theta_A; B's edges likewise), so
// while twice that bound stays below the margin M of the chosen edge over every other edge, the search
// must choose the same edge again. Where face_reusable() says so, the manifold computed from the
// remembered edge alone must be the search's, bit for bit (tolerance zero: the same expressions on the same
// numbers), and a new search must choose that same edge. Poses: random ballast stones (5 to 8 vertices,
// rounding 0.5 mm) touching, interpenetrating and just apart, each moved from a remembered pose by steps
// from 1e-7 m to 1e-2 m (and rad per 10 mm), so that both outcomes of the bound occur: the test also holds
// that faces were reused and that some were not. A pair the search found apart (an edge separating the
// cores by more than the reach, 1 mm here on every other trial) must be found apart again where the bound
// says it stays so.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "ballast/ballast_stones.hpp"
#include "detection/convex_manifold.hpp"
#include "detection/placement.hpp"
#include "detection/reference_face.hpp"
#include "detection/separating_axes_lanes.hpp"
#include "test_support.hpp"

namespace dem2d {
namespace {

bool same_bits(double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; }
bool same_bits(Vec2 x, Vec2 y) { return same_bits(x.x, y.x) && same_bits(x.y, y.y); }

bool same_points(const ContactPoint* p, const ContactPoint* q) {
  for (int k = 0; k < 2; ++k)
    if (!same_bits(p[k].point, q[k].point) || !same_bits(p[k].normal, q[k].normal) ||
        !same_bits(p[k].overlap_m, q[k].overlap_m) ||
        !same_bits(p[k].stiffness_weight, q[k].stiffness_weight) ||
        !same_bits(p[k].spring_force_scale, q[k].spring_force_scale))
      return false;
  return true;
}

bool same_share(const ManifoldShare& s, const ManifoldShare& t) {
  if (!same_bits(s.weight_slope_per_m, t.weight_slope_per_m) || !same_bits(s.tangent, t.tangent) ||
      s.incident_is_b != t.incident_is_b || s.ends != t.ends)
    return false;
  for (int k = 0; k < 2; ++k)
    if (!same_bits(s.end_point[k], t.end_point[k]) || !same_bits(s.end_along_t[k], t.end_along_t[k]) ||
        !same_bits(s.along_s[k], t.along_s[k]))
      return false;
  return true;
}

TEST(ReferenceFace, ReusedFaceGivesTheSearchedManifold) {
  if (!axis_lanes_supported()) GTEST_SKIP() << "no AVX2 lanes on this build or processor";
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const StoneShapeSettings shape;
  testing::SceneBuilder sb;
  const int stones = 6;
  for (int i = 0; i < stones; ++i) sb.polygon(random_stone(rng, 0.03 + 0.02 * u(rng), shape).ring);
  const Scene& scene = sb.finalize();
  BodyStateArray state = sb.state();
  std::vector<Vec2> vertices(scene.total_polygon_vertices), normals(scene.total_polygon_vertices);
  std::vector<double> runs(world_xy_size(scene)), normal_runs(world_xy_size(scene));
  std::vector<PlacedShape> placed(stones);
  const auto place = [&](std::uint32_t p) {
    place_primitive(scene, state.view(), p, vertices.data(), normals.data(), placed[p], runs.data(),
                    normal_runs.data());
    return placed_polygon_core(placed[p]);
  };
  int reused = 0, searched = 0, compared = 0, apart = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    const std::uint32_t ia = static_cast<std::uint32_t>(trial % stones);
    const std::uint32_t ib = (ia + 1 + static_cast<std::uint32_t>(u(rng) * (stones - 1))) % stones;
    double* x = state.position();
    // B's centroid 30 to 60 mm from A's: the stones (20 to 30 mm from centroid to corner) touch, overlap
    // or are just apart.
    const double angle = 2.0 * kPi * u(rng), distance = 0.03 + 0.03 * u(rng);
    x[3 * ib] = x[3 * ia] + distance * std::cos(angle);
    x[3 * ib + 1] = x[3 * ia + 1] + distance * std::sin(angle);
    x[3 * ia + 2] = 2.0 * kPi * u(rng);
    x[3 * ib + 2] = 2.0 * kPi * u(rng);
    const double r_a = scene.primitives[ia].bounding_radius_m, r_b = scene.primitives[ib].bounding_radius_m;
    const double reach_m = trial % 2 == 0 ? std::numeric_limits<double>::infinity() : 2 * 5e-4;
    const auto pose_now = [&] {
      return PairPose{state.view().x(ib) - state.view().x(ia), state.view().theta(ia),
                      state.view().theta(ib)};
    };
    ContactPoint out[2];
    ManifoldShare share;
    FaceChoice first;
    ConvexCore a = place(ia), b = place(ib);
    convex_manifold(a, b, out, &share, reach_m, &first);
    if (!first.searched) continue;
    FaceMemory memory;
    remember_face(memory, ia, ib, first, pose_now(), r_a, r_b, state.view().x(ia), state.view().x(ib));
    const Vec2 xb0 = state.view().x(ib);
    const double ta0 = x[3 * ia + 2], tb0 = x[3 * ib + 2];
    for (int step = 0; step < 6; ++step) {
      const double size_m = 1e-7 * std::pow(10.0, step);
      x[3 * ib] = xb0.x + size_m * (u(rng) - 0.5);
      x[3 * ib + 1] = xb0.y + size_m * (u(rng) - 0.5);
      x[3 * ia + 2] = ta0 + size_m / 0.01 * (u(rng) - 0.5);
      x[3 * ib + 2] = tb0 + size_m / 0.01 * (u(rng) - 0.5);
      a = place(ia);
      b = place(ib);
      FaceChoice fresh;
      ContactPoint searched_out[2], reused_out[2];
      ManifoldShare searched_share, reused_share;
      const bool searched_touch = convex_manifold(a, b, searched_out, &searched_share, reach_m, &fresh);
      FaceChoice again;
      again.reuse = face_reusable(memory, ia, ib, pose_now());
      again.b_face = memory.b_face != 0;
      again.edge = memory.edge;
      again.apart = memory.apart != 0;
      const bool reused_touch = convex_manifold(a, b, reused_out, &reused_share, reach_m, &again);
      ASSERT_EQ(searched_touch, reused_touch) << "trial " << trial << " step " << step;
      if (!again.reuse) continue;
      if (!again.searched) ++reused;
      if (memory.apart) ++apart;
      if (!searched_touch) continue;
      ++compared;
      // The search itself chooses the remembered face again.
      ASSERT_TRUE(fresh.searched);
      EXPECT_EQ(fresh.b_face, memory.b_face != 0) << "trial " << trial << " step " << step;
      EXPECT_EQ(fresh.edge, memory.edge) << "trial " << trial << " step " << step;
      EXPECT_TRUE(same_points(searched_out, reused_out)) << "trial " << trial << " step " << step;
      EXPECT_TRUE(same_share(searched_share, reused_share)) << "trial " << trial << " step " << step;
    }
    ++searched;
  }
  // Both outcomes of the bound were met, and most remembered faces were reused at the small steps.
  EXPECT_GT(searched, 500);
  EXPECT_GT(compared, 1000);
  EXPECT_GT(reused, 1000);
  EXPECT_GT(apart, 100);  // pairs remembered apart were found apart again without a search
}

// A remembered face names its pair: another pair of primitives, or a tie (no margin), is never reused.
TEST(ReferenceFace, OnlyItsOwnPairWithAMarginReuses) {
  FaceChoice choice;
  choice.searched = true;
  choice.edge = 2;
  choice.margin_m = 1e-3;
  const PairPose pose{{0.05, 0.0}, 0.1, 0.2};
  FaceMemory memory;
  EXPECT_FALSE(face_reusable(memory, 3, 4, pose));  // the default names no pair
  remember_face(memory, 3, 4, choice, pose, 0.03, 0.03, {0.0, 0.0}, {0.05, 0.0});
  EXPECT_TRUE(face_reusable(memory, 3, 4, pose));
  EXPECT_FALSE(face_reusable(memory, 3, 5, pose));
  EXPECT_FALSE(face_reusable(memory, 4, 3, pose));
  // Moved by half the margin along d: no longer provably the same.
  EXPECT_FALSE(face_reusable(memory, 3, 4, PairPose{{0.05 + 0.5e-3, 0.0}, 0.1, 0.2}));
  choice.margin_m = 0.0;
  remember_face(memory, 3, 4, choice, pose, 0.03, 0.03, {0.0, 0.0}, {0.05, 0.0});
  EXPECT_FALSE(face_reusable(memory, 3, 4, pose));
}

}  // namespace
}  // namespace dem2d
