// Contact manifold of two convex rounded cores (see convex_manifold.hpp for the method).
#include "detection/convex_manifold.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>

#include "detection/reference_face.hpp"

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace dem2d {

namespace {

inline int next_index(int k, int count) { return k + 1 < count ? k + 1 : 0; }

// Cores up to this many vertices are scanned whole by max_separation; larger ones walked.
constexpr int kScanVertices = 12;

// proj[j] = (x[j], y[j]) . n for j < count (even), and their smallest.
inline double project_all(const double* x, const double* y, int count, Vec2 n, double* proj) {
#ifdef __SSE2__
  const __m128d nx = _mm_set1_pd(n.x), ny = _mm_set1_pd(n.y);
  __m128d lowest = _mm_set1_pd(std::numeric_limits<double>::infinity());
  for (int j = 0; j < count; j += 2) {
    const __m128d p = _mm_add_pd(_mm_mul_pd(_mm_load_pd(x + j), nx), _mm_mul_pd(_mm_load_pd(y + j), ny));
    _mm_store_pd(proj + j, p);
    lowest = _mm_min_pd(lowest, p);
  }
  return std::min(_mm_cvtsd_f64(lowest), _mm_cvtsd_f64(_mm_unpackhi_pd(lowest, lowest)));
#else
  double lowest = std::numeric_limits<double>::infinity();
  for (int j = 0; j < count; ++j) {
    proj[j] = x[j] * n.x + y[j] * n.y;
    lowest = std::min(lowest, proj[j]);
  }
  return lowest;
#endif
}

// The first j < count (even) with proj[j] == value, 0 if none; as bits, for no branch per vertex (where the
// deepest vertex lies is as good as random to a branch predictor).
inline int first_equal(const double* proj, int count, double value) {
  unsigned bits = 0;
#ifdef __SSE2__
  const __m128d v = _mm_set1_pd(value);
  for (int j = 0; j < count; j += 2)
    bits |= static_cast<unsigned>(_mm_movemask_pd(_mm_cmpeq_pd(_mm_load_pd(proj + j), v))) << j;
#else
  for (int j = 0; j < count; ++j) bits |= static_cast<unsigned>(proj[j] == value) << j;
#endif
  return bits != 0 ? __builtin_ctz(bits) : 0;
}

// The vertex of `b` deepest along n (smallest b_j . n) and its projection, by scanning every vertex.
inline int deepest_vertex(const ConvexCore& b, Vec2 n, double& projection) {
  int best = 0;
  projection = dot(b.vertices[0], n);
  for (int j = 1; j < b.count; ++j) {
    const double d = dot(b.vertices[j], n);
    if (d < projection) {
      projection = d;
      best = j;
    }
  }
  return best;
}

// A contact between a point x_a of A's core and x_b of B's core at signed distance s along the unit
// normal n (A -> B); overlap = rA + rB - s, point midway between the surfaces (narrow_phase.hpp).
inline ContactPoint core_contact(Vec2 x_a, double ra_m, double rb_m, Vec2 n, double s_m) {
  ContactPoint c;
  c.normal = n;
  c.overlap_m = ra_m + rb_m - s_m;
  c.point = x_a + n * (ra_m - 0.5 * c.overlap_m);
  return c;
}

// A Vec2 that is not zeroed when made (Vec2 zeroes itself): the manifold's points are written before they
// are read, and zeroing them for each pair costs a string store.
struct UnsetVec2 {
  double x, y;
  UnsetVec2& operator=(Vec2 v) {
    x = v.x;
    y = v.y;
    return *this;
  }
  operator Vec2() const { return {x, y}; }
};

inline double smoothstep01(double x) {
  if (x >= 1.0) return 1.0;
  if (x <= 0.0) return 0.0;
  return x * x * (3.0 - 2.0 * x);
}

}  // namespace

void segment_side_normals(Vec2 p0, Vec2 p1, Vec2* normals) {
  const Vec2 d = p1 - p0;
  const double len = norm(d);
  const Vec2 right = len > 0.0 ? Vec2{d.y / len, -d.x / len} : Vec2{1.0, 0.0};
  normals[0] = right;
  normals[1] = -right;
}

AxisSeparation max_separation(const ConvexCore& a, const ConvexCore& b, double stop_above_m) {
  assert(a.count >= 2 && b.count >= 2);
  AxisSeparation best;
  best.separation_m = -std::numeric_limits<double>::infinity();
  if (b.count <= kScanVertices) {
    // Every vertex of b against every edge of a, two at a time, with no branch that depends on the data:
    // for stones (5 to 8 vertices) far cheaper than a walk, whose steps a processor cannot predict. b's
    // vertices are padded with copies of vertex 0 to an even count; the first smallest projection and the
    // first largest separation win, as the walk's do.
    alignas(16) double copy[2 * (kScanVertices + 2)];
    // The projections of the best edge so far and of the edge being scanned: the deepest vertex is read
    // from the best one's at the end, without projecting again.
    alignas(16) double proj[2][kScanVertices + 2];
    int best_buffer = -1;
    double best_lowest = 0.0;
    const int padded = (b.count + 1) & ~1;
    if (!b.xy) {
      for (int j = 0; j < padded; ++j) {
        const Vec2 v = b.vertices[j < b.count ? j : 0];
        copy[j] = v.x;
        copy[padded + j] = v.y;
      }
    }
    const double* x = b.xy ? b.xy : copy;
    const double* y = x + padded;
    // An edge of a facing away from b's centre (n . (c_b - c_a) <= 0) separates b by at most -d, d the
    // distance of c_a from its line (b's centre is a mean of b's vertices, so some vertex lies no further
    // out), so it cannot be the largest once that is above -(a's inradius): skipped, and all are scanned
    // only when the largest of the others is not (cores deeply interpenetrating).
    // The edges to scan as bits (edge i: bit i), the facing ones found without a branch per edge: which
    // edges face b is as good as random to a processor's branch predictor, and its wrong guesses cost more
    // than the few instructions the bits add.
    const bool facing_only = a.inradius_m > 0.0 && b.inradius_m > 0.0;
    const Vec2 toward = b.centre - a.centre;
    const bool by_mask = a.count <= 64;
    const std::uint64_t every =
        by_mask ? (a.count == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << a.count) - 1) : 0;
    std::uint64_t facing = every;
    if (facing_only && by_mask) {
      facing = 0;
      for (int i = 0; i < a.count; ++i)
        facing |= static_cast<std::uint64_t>(dot(a.normals[i], toward) > 0.0) << i;
    }
    for (int pass = facing_only ? 0 : 1; pass < 2; ++pass) {
      std::uint64_t left = pass == 0 ? facing : every;
      for (int i = 0; by_mask ? left != 0 : i < a.count; ++i) {
        if (by_mask) {
          i = __builtin_ctzll(left);
          left &= left - 1;
        }
        const Vec2 n = a.normals[i];
        if (!by_mask && pass == 0 && !(dot(n, toward) > 0.0)) continue;
        const int buffer = best_buffer == 0 ? 1 : 0;
        const double lowest = project_all(x, y, padded, n, proj[buffer]);
        const double sep = lowest - dot(a.vertices[i], n);
        if (sep > best.separation_m) {
          best.separation_m = sep;
          best.edge = i;
          best_buffer = buffer;
          best_lowest = lowest;
          if (sep > stop_above_m) return best;  // apart: the caller reads no deepest vertex
        }
      }
      if (pass == 1 || best.separation_m >= -a.inradius_m) break;
      best.separation_m = -std::numeric_limits<double>::infinity();  // scan them all
    }
    if (best_buffer < 0) {  // no separation above -infinity (not finite data)
      best_buffer = 0;
      best_lowest = project_all(x, y, padded, a.normals[best.edge], proj[0]);
    }
    best.support = first_equal(proj[best_buffer], padded, best_lowest);
    return best;
  }
  double projection = 0.0;
  int support = deepest_vertex(b, a.normals[0], projection);
  best.separation_m = projection - dot(a.vertices[0], a.normals[0]);
  best.support = support;
  if (best.separation_m > stop_above_m) return best;
  // Walking forward is exact when successive normals turn by less than pi (a polygon's do); a segment's
  // two sides are opposite, and small cores cost no more scanned.
  const bool walk = a.count > 2;
  for (int i = 1; i < a.count; ++i) {
    const Vec2 n = a.normals[i];
    if (walk) {
      // The deepest vertex moves forward (counter-clockwise) as the normal turns counter-clockwise, and
      // the projections decrease along the way to it (convexity), so step while they decrease.
      projection = dot(b.vertices[support], n);
      for (int steps = 1; steps < b.count; ++steps) {
        const int ahead = next_index(support, b.count);
        const double d = dot(b.vertices[ahead], n);
        if (!(d < projection)) break;
        projection = d;
        support = ahead;
      }
    } else {
      support = deepest_vertex(b, n, projection);
    }
    const double sep = projection - dot(a.vertices[i], n);
    if (sep > best.separation_m) {
      best.separation_m = sep;
      best.edge = i;
      best.support = support;
      if (sep > stop_above_m) return best;
    }
  }
  return best;
}

bool convex_manifold(const ConvexCore& a, const ConvexCore& b, ContactPoint* out, ManifoldShare* share,
                     double reach_m, FaceChoice* face) {
  bool flip = false;
  AxisSeparation best;
  if (!reference_face(a, b, reach_m, face, flip, best)) return false;
  const ConvexCore& ref = flip ? b : a;
  const ConvexCore& inc = flip ? a : b;
  const double r_ref = ref.radius_m, r_inc = inc.radius_m;

  // Reference face v11 -> v12 with outward normal n; along a counter-clockwise core its direction is
  // tangent = perp(n).
  const int i11 = best.edge, i12 = next_index(best.edge, ref.count);
  const Vec2 v11 = ref.vertices[i11], v12 = ref.vertices[i12];
  const Vec2 n = ref.normals[i11];
  const Vec2 tangent = perp(n);
  const double length = dot(v12 - v11, tangent);

  // Incident edge v21 -> v22 at the deepest vertex p: of its two edges, the one more anti-parallel to n
  // (Box2D's choice), or, while the cores are apart and p lies beyond an end plane of the face, the one
  // heading back into the slab: the other only leads away from the face, and a point on it is p again. The
  // incident edge runs against the tangent (its normal is within 90 degrees of -n, as p's normal cone holds
  // -n), so v21 is its upper end.
  const int deep = best.support;
  const int before = deep > 0 ? deep - 1 : inc.count - 1;
  const int after = next_index(deep, inc.count);
  const Vec2 p = inc.vertices[deep];
  const double t_deep = dot(p - v11, tangent);
  const bool beyond = best.separation_m > 0.0 && (t_deep < 0.0 || t_deep > length);
  int i21 = dot(inc.normals[before], n) <= dot(inc.normals[deep], n) ? before : deep;
  if (beyond) {
    // Heading back: its other end lies strictly nearer the slab than p (if neither does, as for a face that
    // has slid off whole, the anti-parallel choice stands).
    const double t_before = dot(inc.vertices[before] - v11, tangent);
    const double t_after = dot(inc.vertices[after] - v11, tangent);
    const double sign = t_deep < 0.0 ? 1.0 : -1.0;  // toward the slab
    const bool before_back = sign * (t_before - t_deep) > 0.0, after_back = sign * (t_after - t_deep) > 0.0;
    if (before_back != after_back) i21 = before_back ? before : deep;
  }
  const int i22 = next_index(i21, inc.count);
  const Vec2 v21 = inc.vertices[i21], v22 = inc.vertices[i22];
  const double upper2 = dot(v21 - v11, tangent);
  const double lower2 = dot(v22 - v11, tangent);

  // Points on the reference core's side: [0] lower (at v11's end), [1] upper (at v12's end). x is the
  // point of the incident core, s its separation along the normal nrm (reference -> incident), x_ref the
  // matching point of the reference core.
  // push: the direction and scale of the point's spring force per unit overlap (nrm but at a clipped end).
  // moves: x_inc is a vertex of the incident core (it moves with it along the face), not a point fixed by
  // the reference core (a clipped point on a slab plane, the foot of its end vertex).
  struct Side {
    bool present = false, moves = false;
    UnsetVec2 x_inc, x_ref, nrm, push;
    double s = 0.0;
  } side[2];
  const double l0 = a.radius_m + b.radius_m;
  // A point clipped `depth` beyond the slab's plane slides along the incident edge as the cores move, and
  // its separation s changes at the rate u . m, u the relative velocity there and m = n - tangent (e . n) /
  // (e . tangent) for the edge direction e: m is normal to the edge, |m| = 1 / cos(the edge's angle to
  // the face). So the force kn delta m is the exact gradient of kn delta^2 / 2 there and conserves energy,
  // where kn delta n would not (its error, F v_t tan(angle), reached 1 % of an impact's energy). The push is
  // m as soon as the point is clipped, and n while it is an incident vertex: where an end of the edge crosses
  // the plane the overlap is continuous but its gradient turns from n to m, so the force jumps there
  // (by F tan(angle) along the face) while the energy stays the potential's. A push blended from n to m over
  // a band (a continuous force that is no gradient) would do work F tan(angle) per unit of sliding in it,
  // lost or gained: in a sheared stone cell, where the short cut edges of faces near a corner spend their
  // time in such bands, that work dominates the ledger's error.
  const Vec2 edge = v21 - v22;
  const double edge_along = dot(edge, tangent);
  const double min_cos = 0.1 * norm(edge);  // at most 10 times the force along n: steeper edges are capped
  const Vec2 m_clip = n - tangent * (dot(edge, n) / (edge_along > min_cos ? edge_along : min_cos));
  // depth: how far the edge's end on side k lies beyond that side's plane (<= 0: inside, not clipped);
  // inside: how far its other end, or the other plane, lies inside it.
  auto clipped = [&](int k, Vec2 x, double depth, double inside) {
    side[k].present = true;
    side[k].moves = depth <= 0.0;
    side[k].x_inc = x;
    side[k].s = dot(x - v11, n);
    side[k].nrm = n;
    side[k].x_ref = x - n * side[k].s;
    side[k].push = depth > 0.0 && inside > 0.0 ? m_clip : n;
  };
  const bool disjoint = upper2 < 0.0 || length < lower2;
  if (!disjoint) {
    const double span = upper2 - lower2;
    const auto along = [&](double level) {  // the incident edge's point at tangent coordinate `level`
      const double f = span > 0.0 ? std::clamp((level - lower2) / span, 0.0, 1.0) : 0.0;
      return v22 + (v21 - v22) * f;
    };
    clipped(0, lower2 < 0.0 ? along(0.0) : v22, -lower2, std::min(upper2, length));
    clipped(1, upper2 > length ? along(length) : v21, upper2 - length, length - std::max(lower2, 0.0));
  }

  // Cores apart, deepest vertex beyond the face's end vertex c: the closest pair is c and its closest point
  // q on the incident edge (the vertex itself, or its foot when the edges are parallel), replacing the
  // clipped point on c's side. When the whole incident edge has passed c's plane (the cut edge is empty),
  // the other point is the incident vertex last to leave the slab, against c: the cut edge had shrunk to
  // that vertex as it crossed the plane, and q met it there, so both points stay continuous (and there
  // share one point's stiffness).
  if (beyond) {
    const int k = t_deep < 0.0 ? 0 : 1;
    const Vec2 c = k == 0 ? v11 : v12;
    const auto against_c = [&](int slot, Vec2 x, bool vertex) {
      const double d = norm(x - c);
      side[slot].present = true;
      side[slot].moves = vertex;
      side[slot].x_inc = x;
      side[slot].x_ref = c;
      side[slot].s = d;
      side[slot].nrm = d > 0.0 ? (x - c) * (1.0 / d) : n;
      side[slot].push = side[slot].nrm;
    };
    const Vec2 e = v22 - v21;
    const double e2 = norm2(e);
    const double f = e2 > 0.0 ? std::clamp(dot(c - v21, e) / e2, 0.0, 1.0) : 0.0;
    against_c(k, v21 + e * f, f == 0.0 || f == 1.0);
    if (disjoint) against_c(1 - k, k == 0 ? v21 : v22, true);  // v21 is the upper end, v22 the lower
  } else if (disjoint) {
    // Interpenetrating cores whose incident edge misses the slab (deep, odd configurations): the deepest
    // vertex against the face plane.
    const int k = t_deep < 0.0 ? 0 : 1;
    side[k].present = true;
    side[k].moves = true;
    side[k].x_inc = p;
    side[k].s = best.separation_m;
    side[k].nrm = n;
    side[k].push = n;
    side[k].x_ref = p - n * best.separation_m;
  }

  // To A -> B contacts in slot order: with A's face as reference, slot 0 is the lower side; with B's,
  // the tangent of A -> B runs the other way, so slot 0 is the upper side.
  for (int slot = 0; slot < 2; ++slot) {
    const Side& sd = side[flip ? 1 - slot : slot];
    if (!sd.present) {
      out[slot] = ContactPoint{};
      continue;
    }
    out[slot] = flip ? core_contact(sd.x_inc, inc.radius_m, ref.radius_m, -sd.nrm, sd.s)
                     : core_contact(sd.x_ref, r_ref, r_inc, sd.nrm, sd.s);
    out[slot].stiffness_weight = 1.0;
    if (sd.push.x != sd.nrm.x || sd.push.y != sd.nrm.y) {
      const double push = norm(sd.push);
      // The force acts along the push through the incident core's point: the contact point is put on that
      // line, midway between the surfaces as measured along it.
      const Vec2 dir = sd.push * (1.0 / push);  // reference -> incident
      out[slot].normal = flip ? -dir : dir;
      out[slot].point = sd.x_inc - dir * (r_inc - 0.5 * out[slot].overlap_m);
      out[slot].spring_force_scale = push;
    }
  }
  if (share) *share = ManifoldShare{};
  if (side[0].present && side[1].present) {
    // L: the two points' distance in the (t, s) plane of the face, t along it at their incident core points
    // and s their separations: the cut edge's length while the incident edge crosses the slab, 0 as it
    // leaves it whole (the two points meet), and large for a partner far above the face.
    const double t[2] = {dot(side[0].x_inc - v11, tangent), dot(side[1].x_inc - v11, tangent)};
    const double dt = t[1] - t[0], ds = side[1].s - side[0].s;
    const double spacing_m = std::sqrt(dt * dt + ds * ds);
    const double x = l0 > 0.0 ? spacing_m / l0 : (spacing_m > 0.0 ? 1.0 : 0.0);
    out[0].stiffness_weight = out[1].stiffness_weight = 0.5 * (1.0 + smoothstep01(x));
    if (share && l0 > 0.0 && x > 0.0 && x < 1.0) {
      share->weight_slope_per_m = 3.0 * x * (1.0 - x) / l0;  // d/dL of (1 + 3x^2 - 2x^3) / 2
      share->tangent = tangent;
      share->incident_is_b = !flip;
      for (int k = 0; k < 2; ++k) {
        // dL = sum over k of (t_k - t_other) / L dt_k + (s_k - s_other) / L ds_k.
        const int slot = flip ? 1 - k : k;
        share->along_s[slot] = (side[k].s - side[1 - k].s) / spacing_m;
        if (!side[k].moves) continue;
        share->end_point[share->ends] = side[k].x_inc;
        share->end_along_t[share->ends++] = (t[k] - t[1 - k]) / spacing_m;
      }
    }
  }
  return true;
}

}  // namespace dem2d
