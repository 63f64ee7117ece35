// The separating axes with edges in vector lanes (src/detection/separating_axes_lanes.hpp) against the
// scalar scan max_separation() (convex_manifold.hpp) they stand in for.
//
// Held to: for two convex cores A, B the separation along A's edge i is s_i = min_j (b_j - a_i) . n_i, and
// the scan returns the first largest s_i over A's edges that face B's centre (over all of them when that
// is below -(A's inradius)), with B's deepest vertex along it (the first smallest b_j . n_i), or stops at
// the first facing edge with s_i above a bound. Both compute every b_j . n_i and a_i . n_i as
// x n_x + y n_y, rounded once per operation (no fused multiply-add), so on finite data the edge, the
// separation (bit for bit) and the deepest vertex must agree exactly: tolerance zero. On a stop, both must
// stop (a separation above the bound). Poses: random ballast stones (5 to 8 vertices) and regular 3- to
// 8-gons, apart, touching and deeply overlapping (down to a centroid inside the other core, where the
// scan falls back to all edges), with bounds infinity, 1 mm and 0. The extremes along the line of
// centroids read from the runs (run_extents_lanes) equal the scalar ones, tolerance zero as well.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "ballast/ballast_stones.hpp"
#include "detection/convex_manifold.hpp"
#include "detection/narrow_phase.hpp"
#include "detection/placement.hpp"
#include "detection/separating_axes_lanes.hpp"
#include "test_support.hpp"

namespace dem2d {
namespace {

std::vector<Vec2> regular_ring(int count, double circumradius_m) {
  std::vector<Vec2> ring;
  for (int k = 0; k < count; ++k) ring.push_back(rotate(Vec2{circumradius_m, 0.0}, 2.0 * kPi * k / count));
  return ring;
}

bool same_bits(double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; }

TEST(SeparatingAxesLanes, SameEdgeSeparationAndDeepestVertexAsTheScan) {
  if (!axis_lanes_supported()) GTEST_SKIP() << "no AVX2 lanes on this build or processor";
  std::mt19937_64 rng(27);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const StoneShapeSettings shape;
  testing::SceneBuilder sb;
  std::vector<std::vector<Vec2>> rings;
  for (int i = 0; i < 4; ++i) rings.push_back(random_stone(rng, 0.03 + 0.02 * u(rng), shape).ring);
  for (int count = 3; count <= kAxisLaneVertices; ++count) rings.push_back(regular_ring(count, 0.025));
  for (const std::vector<Vec2>& ring : rings) {
    Shape s;
    s.kind = ShapeKind::polygon;
    s.radius_m = 5e-4;
    s.vertices = ring;
    sb.add({s});
  }
  const Scene& scene = sb.finalize();
  BodyStateArray state = sb.state();
  const auto n = static_cast<std::uint32_t>(rings.size());
  std::vector<Vec2> vertices(scene.total_polygon_vertices), normals(scene.total_polygon_vertices);
  std::vector<double> runs(world_xy_size(scene)), normal_runs(world_xy_size(scene));
  std::vector<PlacedShape> placed(n);
  int compared = 0, stopped = 0, interpenetrating = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const std::uint32_t ia = static_cast<std::uint32_t>(u(rng) * n) % n;
    const std::uint32_t ib = (ia + 1 + static_cast<std::uint32_t>(u(rng) * (n - 1))) % n;
    double* x = state.position();
    const double spread = trial % 4 == 0 ? 0.02 : 0.1;  // a quarter deeply overlapping
    x[3 * ib] = x[3 * ia] + spread * (u(rng) - 0.5);
    x[3 * ib + 1] = x[3 * ia + 1] + spread * (u(rng) - 0.5);
    x[3 * ia + 2] = 2.0 * kPi * u(rng);
    x[3 * ib + 2] = 2.0 * kPi * u(rng);
    for (const std::uint32_t p : {ia, ib})
      place_primitive(scene, state.view(), p, vertices.data(), normals.data(), placed[p], runs.data(),
                      normal_runs.data());
    ConvexCore core[2];
    for (int k = 0; k < 2; ++k) {
      const PlacedShape& ps = placed[k == 0 ? ia : ib];
      core[k].vertices = ps.vertices;
      core[k].normals = ps.normals;
      core[k].count = ps.vertex_count;
      core[k].radius_m = ps.radius_m;
      core[k].centre = ps.centre;
      core[k].inradius_m = ps.inradius_m;
      core[k].xy = ps.xy;
      core[k].nxy = ps.nxy;
      ASSERT_TRUE(fits_axis_lanes(core[k]));
    }
    // The extremes along the line of centroids that the pair shortcut reads (run_extents_lanes): A's
    // highest and B's lowest projection, exactly the scalar ones.
    {
      const Vec2 d = core[1].centre - core[0].centre;
      double a_hi = -std::numeric_limits<double>::infinity(), b_lo = std::numeric_limits<double>::infinity();
      for (int k = 0; k < core[0].count; ++k) a_hi = std::max(a_hi, dot(core[0].vertices[k], d));
      for (int k = 0; k < core[1].count; ++k) b_lo = std::min(b_lo, dot(core[1].vertices[k], d));
      double lanes_hi = 0.0, lanes_lo = 0.0;
      run_extents_lanes(core[0].xy, core[0].count, core[1].xy, core[1].count, d, lanes_hi, lanes_lo);
      EXPECT_EQ(lanes_hi, a_hi) << "trial " << trial;
      EXPECT_EQ(lanes_lo, b_lo) << "trial " << trial;
    }
    for (int order = 0; order < 2; ++order) {
      const ConvexCore& a = core[order];
      const ConvexCore& b = core[1 - order];
      for (const double stop_m : {std::numeric_limits<double>::infinity(), 1e-3, 0.0}) {
        const AxisSeparation scan = max_separation(a, b, stop_m);
        const AxisSeparation lanes = max_separation_lanes(a, b, stop_m);
        if (scan.separation_m > stop_m) {
          EXPECT_GT(lanes.separation_m, stop_m) << "trial " << trial;
          ++stopped;
          continue;
        }
        EXPECT_EQ(lanes.edge, scan.edge) << "trial " << trial;
        EXPECT_TRUE(same_bits(lanes.separation_m, scan.separation_m))
            << "trial " << trial << ": " << lanes.separation_m << " vs " << scan.separation_m;
        EXPECT_EQ(lanes.support, scan.support) << "trial " << trial;
        if (scan.separation_m < -a.inradius_m) ++interpenetrating;
        ++compared;
      }
    }
  }
  // Every branch of the scan is met: stops, full answers, and the fall-back to all edges.
  EXPECT_GT(compared, 5000);
  EXPECT_GT(stopped, 1000);
  EXPECT_GT(interpenetrating, 50);
}

}  // namespace
}  // namespace dem2d
