// Contact manifold of two convex rounded cores: polygon-polygon and polygon-segment (a segment core is a
// two-vertex polygon whose two edges are its two sides, as Box2D's capsule polygon). It sees every overlap
// of the rounded shapes, also two edges that cross with no vertex inside the other, and returns at most
// two contact points (the two slots of the pair, narrow_phase.hpp).
//
// Method (after the separating-axis manifold of Box2D v3, b2CollidePolygons in src/manifold.c; written
// anew here for continuity under a penalty law):
//
//   1. Separating axes. For every edge i of A, with outward unit normal n_i, the deepest vertex of B along
//      it gives s_i = min_j (b_j - a_i) . n_i; s_A = max_i s_i, and s_B likewise from B's edges. For
//      convex cores s = max(s_A, s_B) is the signed core distance along the best edge normal: > 0 apart,
//      <= 0 when the cores interpenetrate (then -s is the least penetration depth). The deepest vertex
//      turns with the edge normal, so it is found by walking forward around B (O(nA + nB)).
//   2. Reference face: the edge of the larger separation (A's on a tie); incident edge: of the two edges
//      of the other core at its deepest vertex, the one whose normal is the more anti-parallel, or, while
//      the cores are apart and that vertex lies beyond an end of the face, the one heading back over it.
//   3. Clip: the incident edge is cut to the slab of the reference face (the two planes through its end
//      vertices, normal to it). Each end of the cut edge is one manifold point, with separation measured
//      along the reference normal n: overlap = rA + rB - (x - v_ref) . n.
//   4. Cores apart (s > 0): the closest points of the cores are exact. The core distance is the largest
//      separation over all edge normals, and the distance function on the circle of directions is
//      unimodal where it is positive (its support-function form g + g'' <= 0), so the closest feature is
//      the reference edge or one of its end vertices. When the deepest vertex p lies inside the slab the
//      closest pair is p and its foot on the face, distance s (one of the clip points). When it lies beyond
//      the end vertex c, the closest pair is vertex c - vertex p at distance |p - c| with normal
//      (p - c) / |p - c| (c and its foot on the incident edge when that edge is parallel to the face): that
//      contact replaces the clip point on c's side, and the other one stays. When the whole incident edge
//      is beyond c (the cut edge is empty), the other point is the incident vertex that left the slab last,
//      against c, which is where the cut edge ended as it shrank to nothing. So while the cores are apart
//      the overlap and normal of the closest pair are continuous, also as one stone slides past another's
//      corner, and so is the other point. Two corners that meet give two coincident points of half weight.
//   5. Cores interpenetrating (s <= 0): the clipped points with the reference normal. The reference face
//      may then switch between the two cores (s_A = s_B). Both candidate faces have separation s there, so
//      the deepest point's overlap is continuous across the switch; the normal turns and the second point
//      can change. The choice has no memory on purpose: the stored energy is then a function of the state,
//      so a contact that chatters across the switch surface gives its energy back on the way back instead
//      of accumulating an error per cycle, which a hysteresis band would do (its two switch points differ).
//
// Slot order: slot 0 is the point at the smaller coordinate along t = perp(n), n from A to B, slot 1 the
// other, so a face contact keeps its slots whichever core holds the reference face.
//
// Limits of two points. Two convex cores touch in one region, which two points bound, but a blunt vertex
// (interior angle near 180 degrees) resting on a face can have both its edges within reach, and a face near
// another's corner can touch both of that corner's faces: three touchings. The manifold holds two, and
// where its choice of incident edge or reference face turns between them the second point jumps. Orbiting
// random ballast stones about each other with the cores apart, 13 steps in 6 million did so at the
// ballast's rounding (0.5 mm; 30 pairs), 35 in 1.2 million at four times it (tests/test_convex_manifold.cpp
// holds 6 pairs to 1 in 100,000).
//
// Stiffness of the manifold: every point is a spring of stiffness w kn (and damping w cn, shear w ks,
// w cs; the Coulomb cap is per point) with weight
//   w = (1 + smoothstep(L / L0)) / 2,   L0 = rA + rB,   smoothstep(x) = 3x^2 - 2x^3 on [0, 1], 1 beyond,
// L the length of the cut incident edge (ManifoldShare below; 0 when it is empty), the two points' spacing
// along the face up to the closest pair's offset. Points at least L0 apart (a face on a face) are two springs
// of kn each, and a face contact is twice as stiff as a corner one; two points closer than that (a short
// facet, a face sliding off a corner, where the cut edge shrinks to zero length, or two corners that meet)
// share the stiffness of one point, kn / 2 each when they coincide, so a face passes into a corner contact
// (one point of weight 1 whose partner is far) without a jump of force. A lone point has w = 1. Two points
// at distance L add a rocking mode (rotational stiffness kn L^2 / 2); critical_time_step.hpp and
// assembly_frequency.hpp include it.
#pragma once

#include <limits>

#include "detection/narrow_phase.hpp"
#include "model/vec2.hpp"

namespace dem2d {

// A convex core in world coordinates.
struct ConvexCore {
  const Vec2* vertices = nullptr;  // counter-clockwise
  const Vec2* normals = nullptr;   // unit outward normal of edge k (vertex k -> k + 1)
  int count = 0;                   // >= 2 (2: a segment core)
  double radius_m = 0.0;           // rounding
  Vec2 centre;                     // a point inside (PlacedShape::centre)
  double inradius_m = 0.0;         // least distance from centre to the edges' lines; 0: unknown
  const double* xy = nullptr;      // optional: PlacedShape::xy
  const double* nxy = nullptr;     // optional: PlacedShape::nxy (with xy: separating_axes_lanes.hpp)
};

// A placed polygon's core (its normals, when it has none, are the caller's to fill).
inline ConvexCore placed_polygon_core(const PlacedShape& s) {
  ConvexCore c;
  c.vertices = s.vertices;
  c.count = s.vertex_count;
  c.normals = s.normals;
  c.radius_m = s.radius_m;
  c.centre = s.centre;
  c.inradius_m = s.normals ? s.inradius_m : 0.0;
  c.xy = s.xy;
  c.nxy = s.nxy;
  return c;
}

// Signed core distance along the best separating axis of A's edges: the largest over A's edges of the
// smallest separation of B's vertices from it (m), the edge, and B's deepest vertex for it.
struct AxisSeparation {
  double separation_m = 0.0;
  int edge = 0;
  int support = 0;
};
// stop_above_m: return as soon as some edge separates them by more (its separation is then the result;
// support is not looked for).
AxisSeparation max_separation(const ConvexCore& a, const ConvexCore& b,
                              double stop_above_m = std::numeric_limits<double>::infinity());

// How the shared stiffness moves with the cores. L is the two points' distance in the (t, s) plane of the
// reference face: t along the face at their incident core points, s their separations. While the incident
// edge crosses the slab it is about the cut edge's length; it falls to 0 as the edge leaves the slab whole
// (the points meet), and a partner far above the face does not share. Each t moves with the incident core
// where the point's incident core point is one of its vertices, and is fixed by the reference core
// otherwise (a slab plane, the foot of its end vertex); each s moves as the point's own law says (its
// overlap's rate). The stored energy of the pair, E = w(L) sum_i (kn delta_i^2 + ks u_i^2) / 2, thus changes
// with L as well as with the overlaps, so the force pass adds the force that makes the sharing conservative,
// -(dE/dL) dL/dq, with G = (dw/dL) sum_i (kn delta_i^2 + ks u_i^2) / 2:
//   - at each moving end, -G (dL/dt) along the face on the incident core (the opposite on the reference);
//   - at each point, -G (dL/ds) along its push (its normal force's direction) on the incident core.
// Without it every face that slides off a corner would lose half a point's spring energy uncounted (the
// ledger drifted so in loaded stone beds); with it the ledger closes. G is at most (3 / 4) E / L0, and 0
// wherever L >= L0, that is on every face contact but the last L0 = rA + rB of one sliding off.
struct ManifoldShare {
  double weight_slope_per_m = 0.0;     // dw/dL (1/m), 0 outside 0 < L < L0
  Vec2 tangent;                        // unit, the reference face's direction
  bool incident_is_b = true;           // which core the moving ends belong to
  int ends = 0;                        // moving ends (0 to 2)
  Vec2 end_point[2];                   // their world positions (incident vertices)
  double end_along_t[2] = {0.0, 0.0};  // dL/dt there
  double along_s[2] = {0.0, 0.0};      // dL/ds of the point in slot 0, 1
};

struct FaceChoice;  // reference_face.hpp

// Fills out[0], out[1] in slot order (header comment); a slot without a point gets overlap kNoContact.
// ContactPoint::stiffness_weight holds each point's w; share (optional) how w moves. Returns false, and
// fills nothing, when some edge separates the cores by more than reach_m (no point is within it). face
// (optional): a reference face to reuse, and the search's choice back (reference_face.hpp; the same
// manifold either way).
bool convex_manifold(const ConvexCore& a, const ConvexCore& b, ContactPoint* out,
                     ManifoldShare* share = nullptr, double reach_m = std::numeric_limits<double>::infinity(),
                     FaceChoice* face = nullptr);

// The two sides of a segment core p0 -> p1 as edge normals: the right normal of p1 - p0, then its
// negative (zero-length segments have no sides: callers treat them as points).
void segment_side_normals(Vec2 p0, Vec2 p1, Vec2* normals);

}  // namespace dem2d
