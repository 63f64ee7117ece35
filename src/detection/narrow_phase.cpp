// Narrow phase: contact geometry of placed primitives (see narrow_phase.hpp for the slot table).
//
// Design
// ------
// Every primitive is a rounded core: a circle is a point core (a capsule of zero length) of radius r,
// a segment a line core of radius t/2, a polygon a convex CCW ring of vertices rounded by radius_m.
// Two kernels compute the signed distance s between cores and the closest core points pA, pB:
//
//   capsule_capsule   point/segment vs point/segment (circle-circle, circle-segment, segment-segment)
//   polygon_point     convex polygon core vs a point core (signed: negative inside)
//
// and every slot is then filled the same way (n unit from A's core toward B's core):
//
//   overlap = rA + rB - s,     point = pA + n (rA - overlap / 2),
//
// the midpoint between the two surfaces along n; the formula is symmetric under A <-> B, n -> -n.
//
// Segment-segment details.
//  * Non-intersecting cores: in 2-D the closest pair is the best of the four endpoint-to-segment pairs.
//  * (Near) parallel cores whose projections overlap: the closest pair is not unique, so the point on A
//    is the midpoint of the overlap interval of B's projection onto A. To avoid a jump as the angle
//    crosses the tolerance, the parameter on A is blended linearly between the closest-pair parameter
//    (at sin(angle) = kParallelSin) and the interval midpoint (at sin(angle) = 0); B's point is the
//    closest point of B to A's point. The reported overlap therefore differs from the maximum one by at
//    most kParallelSin * (overlap length) / 2.
//  * Crossing cores (distance 0): minimum-penetration push-out. Candidate 1 pushes B along A's core
//    normal until B's shallower endpoint reaches A's line (depth = its distance to A's line); candidate 2
//    is the same with the roles swapped. The shallower candidate wins: s = -depth. At the instant the
//    cores start to cross the depth is 0 and the normal is that of the approaching configuration, so
//    overlap and normal stay continuous. (If the penetrating endpoint projects beyond the other core
//    the push-out is a valid but not minimal separating translation.)
//
// Polygon details. The signed distance of a point to a convex core is max_i dot(p - v_i, n_i) (edge
// outward normals n_i) when the point is inside (the least-penetration edge) and the distance to the
// nearest edge when outside; both agree (0) on the boundary, so the result is continuous across the
// vertex and edge regions (circle-polygon). Polygon-polygon and polygon-segment pairs take the two-point
// manifold of convex_manifold.hpp (separating axes, then clipping), which also sees edges that cross.
//
// Degenerate inputs: when the cores touch (distance ~ 0) the normal falls back to a deterministic unit
// vector (the left normal of a segment core, the outward normal of the least-penetration polygon edge,
// or +x for two coincident points). A zero-length segment has one end cap, not two: its slot 1 is
// kNoContact (vs polygons and walls) so that the contact is not counted twice.
#include "detection/narrow_phase.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <vector>

#include "detection/convex_manifold.hpp"

namespace dem2d {

namespace {

// sin(angle) below which two segment cores are treated as (near) parallel; see the header comment.
constexpr double kParallelSin = 1e-3;
// Core distances at or below this (m) are "touching": the normal uses a fallback direction.
constexpr double kTouchingDistance_m = 1e-150;

struct CoreContact {
  ContactPoint contact;
  double param_a = 0.0;  // parameter of A's closest core point along A's core, in [0, 1]
  double param_b = 0.0;  // same for B
};

struct PolygonContact {
  ContactPoint contact;  // A = polygon, B = the point; normal polygon -> point
};

ContactPoint make_contact(Vec2 core_a, double radius_a_m, double radius_b_m, Vec2 normal,
                          double signed_distance_m) {
  ContactPoint out;
  out.normal = normal;
  out.overlap_m = radius_a_m + radius_b_m - signed_distance_m;
  out.point = core_a + normal * (radius_a_m - 0.5 * out.overlap_m);
  return out;
}

ContactPoint flipped(ContactPoint c) {
  c.normal = -c.normal;
  return c;
}

// Parameter in [0, 1] of the point of segment a + t d closest to p (0 for a zero-length segment).
double closest_param(Vec2 p, Vec2 a, Vec2 d) {
  const double len2 = norm2(d);
  if (len2 <= 0.0) return 0.0;
  return std::clamp(dot(p - a, d) / len2, 0.0, 1.0);
}

Vec2 unit_or(Vec2 v, double length, Vec2 fallback) {
  return length > kTouchingDistance_m ? v * (1.0 / length) : fallback;
}

// Left unit normal of a core direction d, or +x for a zero-length core.
Vec2 left_normal(Vec2 d) {
  const double len = norm(d);
  return len > 0.0 ? perp(d) * (1.0 / len) : Vec2{1.0, 0.0};
}

// Capsule A (core a0 -> a1, radius ra) vs capsule B (core b0 -> b1, radius rb); a circle is a capsule
// with a0 == a1. Normal A -> B.
CoreContact capsule_capsule(Vec2 a0, Vec2 a1, double ra_m, Vec2 b0, Vec2 b1, double rb_m) {
  const Vec2 da = a1 - a0;
  const Vec2 db = b1 - b0;
  const double len_a = norm(da);
  const double len_b = norm(db);
  CoreContact out;

  if (len_a > 0.0 && len_b > 0.0) {
    const double denom = cross(da, db);
    // Orientation of B's endpoints about A's line and of A's endpoints about B's line.
    const double ob0 = cross(da, b0 - a0) / len_a;
    const double ob1 = cross(da, b1 - a0) / len_a;
    const double oa0 = cross(db, a0 - b0) / len_b;
    const double oa1 = cross(db, a1 - b0) / len_b;
    const bool b_straddles = (ob0 <= 0.0 && ob1 >= 0.0) || (ob0 >= 0.0 && ob1 <= 0.0);
    const bool a_straddles = (oa0 <= 0.0 && oa1 >= 0.0) || (oa0 >= 0.0 && oa1 <= 0.0);
    if (denom != 0.0 && b_straddles && a_straddles) {
      // Candidate 1: B's shallower endpoint pushed out along A's normal, toward B's deeper endpoint side.
      const bool b0_shallow = std::fabs(ob0) <= std::fabs(ob1);
      const double depth1 = b0_shallow ? std::fabs(ob0) : std::fabs(ob1);
      const double side1 = (b0_shallow ? ob1 : ob0) > 0.0 ? 1.0 : -1.0;
      // Candidate 2: A's shallower endpoint pushed out along B's normal; A goes to side2 of B's line.
      const bool a0_shallow = std::fabs(oa0) <= std::fabs(oa1);
      const double depth2 = a0_shallow ? std::fabs(oa0) : std::fabs(oa1);
      const double side2 = (a0_shallow ? oa1 : oa0) > 0.0 ? 1.0 : -1.0;
      if (depth1 <= depth2) {
        const Vec2 n = left_normal(da) * side1;
        const Vec2 pb = b0_shallow ? b0 : b1;
        const Vec2 pa = pb + n * depth1;  // projection of B's endpoint onto A's line
        out.contact = make_contact(pa, ra_m, rb_m, n, -depth1);
        out.param_a = closest_param(pa, a0, da);
        out.param_b = b0_shallow ? 0.0 : 1.0;
      } else {
        const Vec2 n = left_normal(db) * (-side2);
        const Vec2 pa = a0_shallow ? a0 : a1;
        out.contact = make_contact(pa, ra_m, rb_m, n, -depth2);
        out.param_a = a0_shallow ? 0.0 : 1.0;
        out.param_b = closest_param(pa - n * depth2, b0, db);
      }
      return out;
    }
  }

  // Non-intersecting cores: best of the four endpoint-to-segment pairs (first wins on ties).
  double ta = 0.0;
  double tb = closest_param(a0, b0, db);
  double best2 = norm2(b0 + db * tb - a0);
  {
    const double t = closest_param(a1, b0, db);
    const double d2 = norm2(b0 + db * t - a1);
    if (d2 < best2) {
      best2 = d2;
      ta = 1.0;
      tb = t;
    }
  }
  for (int k = 0; k < 2; ++k) {
    const Vec2 pb = k == 0 ? b0 : b1;
    const double t = closest_param(pb, a0, da);
    const double d2 = norm2(a0 + da * t - pb);
    if (d2 < best2) {
      best2 = d2;
      ta = t;
      tb = static_cast<double>(k);
    }
  }

  // (Near) parallel cores with overlapping projections: blend toward the overlap-interval midpoint.
  if (len_a > 0.0 && len_b > 0.0) {
    const double sin_angle = std::fabs(cross(da, db)) / (len_a * len_b);
    if (sin_angle < kParallelSin) {
      const double u0 = dot(b0 - a0, da) / (len_a * len_a);
      const double u1 = dot(b1 - a0, da) / (len_a * len_a);
      const double lo = std::max(0.0, std::min(u0, u1));
      const double hi = std::min(1.0, std::max(u0, u1));
      if (lo <= hi) {
        const double weight = 1.0 - sin_angle / kParallelSin;
        ta = weight * 0.5 * (lo + hi) + (1.0 - weight) * ta;
        tb = closest_param(a0 + da * ta, b0, db);
      }
    }
  }

  const Vec2 pa = a0 + da * ta;
  const Vec2 pb = b0 + db * tb;
  const Vec2 gap = pb - pa;
  const double distance = norm(gap);
  const Vec2 fallback = len_a > 0.0 ? left_normal(da) : (len_b > 0.0 ? -left_normal(db) : Vec2{1.0, 0.0});
  out.contact = make_contact(pa, ra_m, rb_m, unit_or(gap, distance, fallback), distance);
  out.param_a = ta;
  out.param_b = tb;
  return out;
}

// Convex CCW polygon core (rounding radius_poly) as A vs a point core p (radius radius_point) as B.
PolygonContact polygon_point(const Vec2* vertices, int count, double radius_poly_m, Vec2 p,
                             double radius_point_m) {
  assert(vertices != nullptr && count >= 3);
  double max_sep = -std::numeric_limits<double>::infinity();
  Vec2 max_sep_normal{1.0, 0.0};
  for (int i = 0; i < count; ++i) {
    const Vec2 v = vertices[i];
    const Vec2 e = vertices[(i + 1) % count] - v;
    const double len = norm(e);
    if (len <= 0.0) continue;
    const Vec2 outward{e.y / len, -e.x / len};
    const double sep = dot(p - v, outward);
    if (sep > max_sep) {
      max_sep = sep;
      max_sep_normal = outward;
    }
  }
  assert(max_sep > -std::numeric_limits<double>::infinity());

  PolygonContact out;
  if (max_sep <= 0.0) {  // inside (or on the boundary): least-penetration edge
    const Vec2 q = p - max_sep_normal * max_sep;
    out.contact = make_contact(q, radius_poly_m, radius_point_m, max_sep_normal, max_sep);
    return out;
  }
  double best2 = std::numeric_limits<double>::infinity();
  Vec2 q_best;
  for (int i = 0; i < count; ++i) {
    const Vec2 v = vertices[i];
    const Vec2 e = vertices[(i + 1) % count] - v;
    const double t = closest_param(p, v, e);
    const Vec2 q = v + e * t;
    const double d2 = norm2(p - q);
    if (d2 < best2) {
      best2 = d2;
      q_best = q;
    }
  }
  const Vec2 gap = p - q_best;
  const double distance = norm(gap);
  out.contact =
      make_contact(q_best, radius_poly_m, radius_point_m, unit_or(gap, distance, max_sep_normal), distance);
  return out;
}

ContactPoint no_contact() { return ContactPoint{}; }

// ---- pair routines, indexed by [kind A][kind B] -------------------------------------------------

void capsule_vs_capsule(const PlacedShape& a, const PlacedShape& b, ContactPoint* out) {
  const Vec2 a1 = a.kind == ShapeKind::segment ? a.p1 : a.p0;
  const Vec2 b1 = b.kind == ShapeKind::segment ? b.p1 : b.p0;
  out[0] = capsule_capsule(a.p0, a1, a.radius_m, b.p0, b1, b.radius_m).contact;
}

void circle_vs_polygon(const PlacedShape& a, const PlacedShape& b, ContactPoint* out) {
  out[0] = flipped(polygon_point(b.vertices, b.vertex_count, b.radius_m, a.p0, a.radius_m).contact);
}

void polygon_vs_circle(const PlacedShape& a, const PlacedShape& b, ContactPoint* out) {
  out[0] = polygon_point(a.vertices, a.vertex_count, a.radius_m, b.p0, b.radius_m).contact;
}

// Polygon and segment pairs: the manifold of convex_manifold.hpp. A polygon's normals come with it (the
// force pass places them) or are computed here (tests and tools); a segment's two sides are its normals;
// a zero-length segment is a point core.
struct CoreBuffer {
  Vec2 ends[2];
  Vec2 sides[2];
  std::vector<Vec2> normals;  // a polygon placed without its normals
};

ConvexCore convex_core(const PlacedShape& s, CoreBuffer& buffer) {
  if (s.kind == ShapeKind::polygon) {
    ConvexCore c = placed_polygon_core(s);
    if (!c.normals) {
      buffer.normals.resize(static_cast<std::size_t>(s.vertex_count));
      polygon_edge_normals(s.vertices, s.vertex_count, buffer.normals.data());
      c.normals = buffer.normals.data();
    }
    return c;
  }
  ConvexCore c;
  c.radius_m = s.radius_m;
  buffer.ends[0] = s.p0;  // a segment
  buffer.ends[1] = s.p1;
  segment_side_normals(s.p0, s.p1, buffer.sides);
  c.vertices = buffer.ends;
  c.normals = buffer.sides;
  c.count = 2;
  return c;
}

bool zero_length(const PlacedShape& s) { return s.p0.x == s.p1.x && s.p0.y == s.p1.y; }

void convex_vs_convex(const PlacedShape& a, const PlacedShape& b, ContactPoint* out) {
  collide_convex(a, b, out, nullptr);
}

using PairRoutine = void (*)(const PlacedShape&, const PlacedShape&, ContactPoint*);

// [kind of A][kind of B]; kinds are circle = 0, segment = 1, polygon = 2.
constexpr PairRoutine kPairRoutines[3][3] = {
    {capsule_vs_capsule, capsule_vs_capsule, circle_vs_polygon},
    {capsule_vs_capsule, capsule_vs_capsule, convex_vs_convex},
    {polygon_vs_circle, convex_vs_convex, convex_vs_convex},
};

int kind_index(ShapeKind kind) { return static_cast<int>(kind); }

// A rounded point core (centre c, radius r) vs a wall; normal from the primitive into the wall.
ContactPoint point_vs_wall(Vec2 c, double radius_m, const Wall& wall) {
  const double height_m = dot(c - wall.point, wall.inward_normal);
  return make_contact(c, radius_m, 0.0, -wall.inward_normal, height_m);
}

}  // namespace

int contact_slot_count(const PlacedShape& a, const PlacedShape& b) {
  const bool a_poly = a.kind == ShapeKind::polygon;
  const bool b_poly = b.kind == ShapeKind::polygon;
  if (a_poly && b_poly) return 2;
  if (a_poly) return b.kind == ShapeKind::segment ? 2 : 1;
  if (b_poly) return a.kind == ShapeKind::segment ? 2 : 1;
  return 1;
}

int wall_slot_count(const PlacedShape& a) {
  switch (a.kind) {
    case ShapeKind::circle:
      return 1;
    case ShapeKind::segment:
      return 2;
    case ShapeKind::polygon:
      return a.vertex_count;
  }
  return 0;
}

void collide(const PlacedShape& a, const PlacedShape& b, ContactPoint* out) {
  assert(out != nullptr);
  assert(a.kind != ShapeKind::polygon || (a.vertices != nullptr && a.vertex_count >= 3));
  assert(b.kind != ShapeKind::polygon || (b.vertices != nullptr && b.vertex_count >= 3));
  kPairRoutines[kind_index(a.kind)][kind_index(b.kind)](a, b, out);
}

bool collide_convex(const PlacedShape& a, const PlacedShape& b, ContactPoint* out, ManifoldShare* share,
                    double reach_m) {
  assert(contact_slot_count(a, b) == 2);
  if (a.kind == ShapeKind::polygon && b.kind == ShapeKind::polygon && a.normals && b.normals) {
    // Two placed polygons (the force pass's): their cores as placed, with no buffer.
    return convex_manifold(placed_polygon_core(a), placed_polygon_core(b), out, share, reach_m);
  }
  const bool point_a = a.kind == ShapeKind::segment && zero_length(a);
  const bool point_b = b.kind == ShapeKind::segment && zero_length(b);
  if (point_a || point_b) {  // a zero-length segment: its single end cap against the polygon
    out[0] = point_a
                 ? flipped(polygon_point(b.vertices, b.vertex_count, b.radius_m, a.p0, a.radius_m).contact)
                 : polygon_point(a.vertices, a.vertex_count, a.radius_m, b.p0, b.radius_m).contact;
    out[1] = ContactPoint{};
    if (share) *share = ManifoldShare{};
    return true;
  }
  CoreBuffer ba, bb;
  return convex_manifold(convex_core(a, ba), convex_core(b, bb), out, share, reach_m);
}

void collide_wall(const PlacedShape& a, const Wall& wall, ContactPoint* out) {
  assert(out != nullptr);
  switch (a.kind) {
    case ShapeKind::circle:
      out[0] = point_vs_wall(a.p0, a.radius_m, wall);
      return;
    case ShapeKind::segment:
      out[0] = point_vs_wall(a.p0, a.radius_m, wall);
      out[1] = (a.p0.x == a.p1.x && a.p0.y == a.p1.y) ? no_contact() : point_vs_wall(a.p1, a.radius_m, wall);
      return;
    case ShapeKind::polygon:
      assert(a.vertices != nullptr && a.vertex_count >= 3);
      for (int i = 0; i < a.vertex_count; ++i) out[i] = point_vs_wall(a.vertices[i], a.radius_m, wall);
      return;
  }
}

}  // namespace dem2d
