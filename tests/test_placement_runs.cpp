// The polygons' coordinate runs (placement.hpp, PlacedShape::xy) that the separating axes read in place of
// a copy of the vertices per pair, and the edge normals' runs (PlacedShape::nxy) that put the edges in
// vector lanes (separating_axes_lanes.hpp): the manifold of two placed stones is the same read either way.
//
// Held to: the runs hold the placed world vertices, x's then y's, each padded with vertex 0 to an even
// count, at world_xy_start(scene, p), 16-byte aligned, without overlapping the next polygon's, and the
// normal runs the placed normals likewise; the contact manifold (convex_manifold.hpp: points, normals,
// overlaps, weights, sharing data) of random stone pairs at random poses, apart, touching and
// overlapping, is bit for bit the same with the runs (and the lanes, where the processor has them) as
// without them (memcmp), since all scan the same products and sums, rounded alike. Placement in lanes
// writes what the scalar formula gives (LanesPlaceAsTheFormula below).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>

#include "ballast/ballast_stones.hpp"
#include "detection/convex_manifold.hpp"
#include "detection/narrow_phase.hpp"
#include "detection/placement.hpp"
#include "test_support.hpp"

namespace dem2d {
namespace {

TEST(PlacementRuns, ManifoldReadsTheRunsAsTheVertices) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const StoneShapeSettings shape;
  testing::SceneBuilder sb;
  for (int i = 0; i < 2; ++i) {
    const Stone st = random_stone(rng, 0.03 + 0.02 * u(rng), shape);
    Shape s;
    s.kind = ShapeKind::polygon;
    s.radius_m = 5e-4;
    s.vertices = st.ring;
    sb.add({s});
  }
  const Scene& scene = sb.finalize();
  BodyStateArray state = sb.state();
  std::vector<Vec2> vertices(scene.total_polygon_vertices), normals(scene.total_polygon_vertices);
  std::vector<double> runs(world_xy_size(scene)), normal_runs(world_xy_size(scene));
  int touching = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    double* x = state.position();
    x[3] = 0.08 * (u(rng) - 0.5);  // body 1 about body 0, which stays at its centroid
    x[4] = 0.08 * (u(rng) - 0.5);
    x[2] = 2.0 * kPi * u(rng);
    x[5] = 2.0 * kPi * u(rng);
    PlacedShape placed[2], plain[2];
    for (std::uint32_t p = 0; p < 2; ++p) {
      place_primitive(scene, state.view(), p, vertices.data(), normals.data(), placed[p], runs.data(),
                      normal_runs.data());
      plain[p] = placed[p];
      plain[p].xy = nullptr;
      plain[p].nxy = nullptr;
      const int count = placed[p].vertex_count, padded = (count + 1) & ~1;
      ASSERT_EQ(placed[p].xy, runs.data() + world_xy_start(scene, p));
      ASSERT_EQ(reinterpret_cast<std::uintptr_t>(placed[p].xy) % 16, 0u);
      ASSERT_EQ(placed[p].nxy, normal_runs.data() + world_xy_start(scene, p));
      if (p == 0) {
        ASSERT_LE(world_xy_start(scene, 0) + 2 * padded, world_xy_start(scene, 1));
      }
      for (int k = 0; k < padded; ++k) {
        ASSERT_EQ(placed[p].xy[k], placed[p].vertices[k < count ? k : 0].x);
        ASSERT_EQ(placed[p].xy[padded + k], placed[p].vertices[k < count ? k : 0].y);
        ASSERT_EQ(placed[p].nxy[k], placed[p].normals[k < count ? k : 0].x);
        ASSERT_EQ(placed[p].nxy[padded + k], placed[p].normals[k < count ? k : 0].y);
      }
    }
    for (const double reach_m : {1e-3, std::numeric_limits<double>::infinity()}) {
      ContactPoint with[2], without[2];
      ManifoldShare share_with, share_without;
      std::memset(static_cast<void*>(with), 0, sizeof with);
      std::memset(static_cast<void*>(without), 0, sizeof without);
      std::memset(static_cast<void*>(&share_with), 0, sizeof share_with);
      std::memset(static_cast<void*>(&share_without), 0, sizeof share_without);
      const bool found_with = collide_convex(placed[0], placed[1], with, &share_with, reach_m);
      const bool found_without = collide_convex(plain[0], plain[1], without, &share_without, reach_m);
      ASSERT_EQ(found_with, found_without) << "trial " << trial;
      if (!found_with) continue;
      EXPECT_EQ(std::memcmp(with, without, sizeof with), 0) << "trial " << trial;
      EXPECT_EQ(std::memcmp(&share_with, &share_without, sizeof share_with), 0) << "trial " << trial;
      if (with[0].overlap_m > 0.0 || with[1].overlap_m > 0.0) ++touching;
    }
  }
  EXPECT_GT(touching, 100);  // the poses reach contact often enough to mean something
}

// Placement in lanes (placement_lanes.hpp) against the defining formula, w = x + rotate(v, cos theta,
// sin theta) and m = rotate(n, cos theta, sin theta) (vec2.hpp) for every vertex v and body-frame edge
// normal n, written as (x, y) pairs and as runs: regular 3- to 8-gons and random stones at random
// positions and angles (also theta = 0 exactly), bit for bit
// (tolerance zero: the same products and sums, rounded alike).
TEST(PlacementRuns, LanesPlaceAsTheFormula) {
  if (!placement_lanes_supported()) GTEST_SKIP() << "no AVX2 lanes on this build or processor";
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  testing::SceneBuilder sb;
  for (int count = 3; count <= kPlacementLaneVertices; ++count) {
    std::vector<Vec2> ring;
    for (int k = 0; k < count; ++k) ring.push_back(rotate(Vec2{0.03, 0.0}, 2.0 * kPi * k / count));
    sb.polygon(ring);
  }
  const StoneShapeSettings shape;
  for (int i = 0; i < 4; ++i) sb.polygon(random_stone(rng, 0.03 + 0.02 * u(rng), shape).ring);
  const Scene& scene = sb.finalize();
  BodyStateArray state = sb.state();
  std::vector<Vec2> vertices(scene.total_polygon_vertices), normals(scene.total_polygon_vertices);
  std::vector<double> runs(world_xy_size(scene)), normal_runs(world_xy_size(scene));
  const auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  int placed_vertices = 0;
  for (int trial = 0; trial < 200; ++trial) {
    for (std::uint32_t p = 0; p < scene.primitives.size(); ++p) {
      double* x = state.position() + 3 * scene.primitives[p].body;
      x[0] = 10.0 * (u(rng) - 0.5);
      x[1] = 10.0 * (u(rng) - 0.5);
      x[2] = trial == 0 ? 0.0 : 100.0 * (u(rng) - 0.5);
      PlacedShape placed;
      place_primitive(scene, state.view(), p, vertices.data(), normals.data(), placed, runs.data(),
                      normal_runs.data());
      const Shape& shape_p = scene.bodies[scene.primitives[p].body].shapes[scene.primitives[p].shape];
      const Vec2* body_normal = scene.polygon_edge_normal.data() + scene.shape_vertex_offset[p];
      const double c = std::cos(x[2]), sn = std::sin(x[2]);
      const int count = placed.vertex_count, padded = (count + 1) & ~1;
      for (int k = 0; k < count; ++k, ++placed_vertices) {
        const Vec2 w = Vec2{x[0], x[1]} + rotate(shape_p.vertices[k], c, sn);
        const Vec2 m = rotate(body_normal[k], c, sn);
        ASSERT_TRUE(same(placed.vertices[k].x, w.x) && same(placed.vertices[k].y, w.y)) << p << " " << k;
        ASSERT_TRUE(same(placed.normals[k].x, m.x) && same(placed.normals[k].y, m.y)) << p << " " << k;
        ASSERT_TRUE(same(placed.xy[k], w.x) && same(placed.xy[padded + k], w.y)) << p << " " << k;
        ASSERT_TRUE(same(placed.nxy[k], m.x) && same(placed.nxy[padded + k], m.y)) << p << " " << k;
      }
      if (padded > count) {  // the pad entry is vertex (normal) 0
        EXPECT_TRUE(same(placed.xy[count], placed.vertices[0].x) &&
                    same(placed.xy[padded + count], placed.vertices[0].y));
        EXPECT_TRUE(same(placed.nxy[count], placed.normals[0].x) &&
                    same(placed.nxy[padded + count], placed.normals[0].y));
      }
    }
  }
  EXPECT_GT(placed_vertices, 1000);
}

}  // namespace
}  // namespace dem2d
