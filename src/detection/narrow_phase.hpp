// Narrow phase: the contact geometry of two placed primitives, or of a primitive and a wall.
//
// Every primitive pair has a fixed number of contact SLOTS, each with a fixed meaning, so that
// contact history can be keyed by (body, shape, body, shape, slot) and survive from step to step:
//
//   pair (A, B)            slots  meaning
//   circle   - circle      1      centre to centre
//   circle   - segment     1      centre to core line
//   segment  - circle      1      core line to centre
//   segment  - segment     1      closest points of the two core lines; for (near) parallel
//                                 overlapping cores the midpoint of the overlap interval, so the
//                                 point moves continuously as the segments slide past each other
//   circle   - polygon     1      centre to the convex polygon (inside handled: signed distance)
//   polygon  - circle      1
//   polygon  - polygon     2      the contact manifold of convex_manifold.hpp: separating axes pick a
//   polygon  - segment     2      reference face, the incident edge is clipped to it; at most two
//   segment  - polygon     2      points, in the order of t = perp(n). A segment is a two-sided core
//                                 there; a zero-length segment is a point (slot 0; slot 1 kNoContact).
//
// A wall is a half plane; its slots: circle 1, segment 2 (the two end caps), polygon n (vertices).
//
// Conventions: normal is a unit vector pointing from A toward B (for walls: from the primitive
// into the wall); overlap > 0 means interpenetration (m), overlap < 0 is the gap; point is the
// midpoint between the two surfaces along the normal. Slots with no feature in range get
// overlap = -infinity (kNoContact). stiffness_weight scales the contact's springs and dashpots (1 but
// for the manifold points, convex_manifold.hpp). All routines are pure and allocation free when polygons
// come with their edge normals.
#pragma once

#include <limits>

#include "model/domain.hpp"
#include "model/shape.hpp"
#include "model/vec2.hpp"

namespace dem2d {

inline constexpr double kNoContact = -std::numeric_limits<double>::infinity();

// A primitive in world coordinates. For polygons, vertices (and normals) point at world-frame arrays
// (counter-clockwise, convex) owned by the caller.
struct PlacedShape {
  ShapeKind kind = ShapeKind::circle;
  Vec2 p0;                         // m
  Vec2 p1;                         // m (segment)
  double radius_m = 0.0;           // m
  const Vec2* vertices = nullptr;  // polygon
  // Polygon: unit outward normal of edge k (vertex k -> k + 1), world frame; null: computed on the fly.
  const Vec2* normals = nullptr;
  int vertex_count = 0;
  // Polygon: a point inside it (its body's centroid) and the least distance from there to its edges'
  // lines (0: unknown); they let the separating axes skip the edges that face away (convex_manifold.cpp).
  Vec2 centre;
  double inradius_m = 0.0;
  // Polygon: optional, the vertices' coordinates as runs, x's then y's, each padded with vertex 0 to an
  // even count, 16-byte aligned (placement.hpp); null: the separating axes copy them.
  const double* xy = nullptr;
  // Polygon: optional, its edge normals as runs in the same layout (n_x's then n_y's, padded with normal 0).
  const double* nxy = nullptr;
};

struct ContactPoint {
  Vec2 point;   // m, world
  Vec2 normal;  // unit, A -> B
  double overlap_m = kNoContact;
  double stiffness_weight = 1.0;  // w of convex_manifold.hpp: the springs are w kn, w ks
  // The normal spring's force is spring_force_scale w kn overlap along normal, its energy w kn overlap^2 / 2
  // (1 but for a manifold point clipped at a face's end, whose separation is not measured along normal:
  // convex_manifold.cpp).
  double spring_force_scale = 1.0;
};

int contact_slot_count(const PlacedShape& a, const PlacedShape& b);
int wall_slot_count(const PlacedShape& a);

// Fills out[0 .. contact_slot_count(a, b)).
void collide(const PlacedShape& a, const PlacedShape& b, ContactPoint* out);
// Fills out[0 .. wall_slot_count(a)).
void collide_wall(const PlacedShape& a, const Wall& wall, ContactPoint* out);

// The two-slot pairs (polygon-polygon, polygon-segment, segment-polygon): collide() and, when share is not
// null, how the manifold's shared stiffness moves with the cores (convex_manifold.hpp).
// Returns false, filling nothing, when the cores are more than reach_m apart along some axis (a shortcut for
// pairs certainly out of contact; infinity: always fill).
struct ManifoldShare;
bool collide_convex(const PlacedShape& a, const PlacedShape& b, ContactPoint* out, ManifoldShare* share,
                    double reach_m = std::numeric_limits<double>::infinity());

}  // namespace dem2d
