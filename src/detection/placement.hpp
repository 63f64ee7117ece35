// A body's primitive in the world frame at a state: the PlacedShape the narrow phase reads, with a
// polygon's vertices and edge normals rotated into caller-owned arrays (Scene::shape_vertex_offset).
#pragma once

#include <cstdint>

#include "detection/narrow_phase.hpp"
#include "detection/placement_lanes.hpp"
#include "model/scene.hpp"
#include "model/state_layout.hpp"

namespace dem2d {

// The coordinate runs of a polygon in world_xy (place_primitive): its first double. Polygon p of k vertices
// and vertex offset o (Scene::shape_vertex_offset) has its run at 2 (o + p): k rounded up to even x's, then
// as many y's, padded with vertex 0; the runs of successive primitives do not overlap (at most 2 (k + 1)
// doubles each) and each starts at an even index (16-byte aligned in an allocated array).
inline std::size_t world_xy_start(const Scene& scene, std::uint32_t primitive) {
  return 2 * (static_cast<std::size_t>(scene.shape_vertex_offset[primitive]) + primitive);
}
inline std::size_t world_xy_size(const Scene& scene) {
  return 2 * (scene.total_polygon_vertices + scene.primitives.size());
}

// world_vertices and world_normals hold scene.total_polygon_vertices entries; world_xy (optional: null, or
// world_xy_size(scene) doubles) gets the polygon's coordinate runs, which the separating axes read
// (convex_manifold.hpp), and world_nxy (optional, with world_xy; as large) its edge normals' runs at the same
// place (separating_axes_lanes.hpp). A circle centred on its body's origin (every plain disc) is placed at
// the body's position with no trigonometry: x + rotate(0) is x, so the result is the same.
inline void place_primitive(const Scene& scene, const StateView& state, std::uint32_t primitive,
                            Vec2* world_vertices, Vec2* world_normals, PlacedShape& out,
                            double* world_xy = nullptr, double* world_nxy = nullptr) {
  const PrimitiveRef& ref = scene.primitives[primitive];
  const Shape& s = scene.bodies[ref.body].shapes[ref.shape];
  const Vec2 x = state.x(ref.body);
  out.kind = s.kind;
  out.radius_m = s.radius_m;
  out.vertices = nullptr;
  out.normals = nullptr;
  out.vertex_count = 0;
  out.inradius_m = 0.0;
  out.xy = nullptr;
  out.nxy = nullptr;
  if (s.kind == ShapeKind::circle && s.p0.x == 0.0 && s.p0.y == 0.0) {
    out.p0 = x;
    out.p1 = x;  // unused for circles
    return;
  }
  const double th = state.theta(ref.body);
  const double c = std::cos(th);
  const double sn = std::sin(th);
  out.p0 = x + rotate(s.p0, c, sn);
  out.p1 = x + rotate(s.p1, c, sn);
  if (s.kind == ShapeKind::polygon) {
    const std::uint32_t offset = scene.shape_vertex_offset[primitive];
    Vec2* v = world_vertices + offset;
    Vec2* n = world_normals + offset;
    const Vec2* body_normal = scene.polygon_edge_normal.data() + offset;
    const std::size_t count = s.vertices.size(), padded = (count + 1) & ~std::size_t{1};
    // The runs are written in the same loop as the vertices and normals (the same values), and padded
    // with vertex (normal) 0.
    double* xy = world_xy ? world_xy + world_xy_start(scene, primitive) : nullptr;
    double* nxy = xy && world_nxy ? world_nxy + world_xy_start(scene, primitive) : nullptr;
    if (nxy && count <= kPlacementLaneVertices && placement_lanes_supported()) {
      // The same numbers four vertices at a time (placement_lanes.hpp).
      place_polygon_lanes(s.vertices.data(), body_normal, static_cast<int>(count), x, c, sn, v, n, xy, nxy);
    } else {
      for (std::size_t k = 0; k < count; ++k) {
        const Vec2 w = x + rotate(s.vertices[k], c, sn);
        const Vec2 m = rotate(body_normal[k], c, sn);
        v[k] = w;
        n[k] = m;
        if (xy) {
          xy[k] = w.x;
          xy[padded + k] = w.y;
        }
        if (nxy) {
          nxy[k] = m.x;
          nxy[padded + k] = m.y;
        }
      }
      if (xy && padded > count) {
        xy[count] = v[0].x;
        xy[padded + count] = v[0].y;
      }
      if (nxy && padded > count) {
        nxy[count] = n[0].x;
        nxy[padded + count] = n[0].y;
      }
    }
    out.vertices = v;
    out.normals = n;
    out.xy = xy;
    out.nxy = nxy;
    out.vertex_count = static_cast<int>(s.vertices.size());
    out.centre = x;
    out.inradius_m = scene.polygon_inradius_m[primitive];
  }
}

}  // namespace dem2d
