// The reference face of a manifold pair (convex_manifold.hpp, steps 1 and 2): chosen by the separating axes,
// or reused from an earlier evaluation of the pair while it provably is the one they would choose.
//
// The search picks, over the edges i of both cores, the largest separation s_i = min_j (b_j - a_i) . n_i
// (the first on a tie, edges facing the other core's centre first). Where it chose edge * at some pose
// with s_* above every other edge's separation, of either core, by a margin M > 0, the same edge stays the
// unique largest as long as no separation has moved by M / 2. In A's body frame, with d = x_B - x_A,
// phi = theta_B - theta_A and a_i, b_j, n_i the body-frame vertices and normals,
//   s_i = min_j (R(-theta_A) d + R(phi) b_j - a_i) . n_i,
// and |R(u) - R(v)| <= |u - v|, so between two poses every s_i of A's edges moves by at most
//   |d' - d| + |theta_A' - theta_A| |d| + |phi' - phi| r_B,
// r_B the largest distance of B's vertices from B's centroid (B's edges likewise, A and B exchanged). With D
// the larger of the two and e a bound of the rounding of the computed separations, 2 D + e < M proves that
// the search would choose edge * again: then only its separation and B's deepest vertex for it are
// computed, by the search's own expressions (separating_axes_lanes.hpp: the same bits), and the manifold is
// the one the search would give. The search prefers the edges that face the other core's centre, so a
// reused edge must still face it, or the search runs. Ties (M = 0) are never reused.
//
// A pair the search found apart, some edge separating the cores by more than the reach r_A + r_B (by s_i -
// reach), stays apart while D + e < s_i - reach (one side of the bound only): that edge still separates them
// by more, so the search, whose edges facing the other centre include it, would stop again, and nothing is
// computed. Only a finite reach stops the search (a pair that may owe a force is searched whole).
//
// Only the lanes' search (cores with coordinate runs, separating_axes_lanes.hpp) is remembered.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "detection/convex_manifold.hpp"
#include "model/vec2.hpp"

namespace dem2d {

// What convex_manifold() is given and gives back about the reference face.
struct FaceChoice {
  bool reuse = false;     // in: the edge below is still the search's choice (face_reusable)
  bool apart = false;     // in / out: the edge separates the cores by more than the reach (margin_m more)
  bool b_face = false;    // in / out: the face is B's
  int edge = 0;           // in / out
  bool searched = false;  // out: the search ran and chose b_face, edge with margin_m
  double margin_m = 0.0;  // out: s_* minus the largest other separation (<= 0 or NaN: not reusable)
};

// A remembered apart face (choice.reuse and choice.apart) that still faces the other core's centre: the
// search would stop on one of the edges facing it (header comment), so the cores are apart and nothing is
// computed. Only a finite reach stops the search.
inline bool remembered_apart(const FaceChoice& choice, const ConvexCore& a, const ConvexCore& b,
                             double reach_m) {
  const ConvexCore& ref = choice.b_face ? b : a;
  const ConvexCore& inc = choice.b_face ? a : b;
  return reach_m < std::numeric_limits<double>::infinity() &&
         dot(ref.normals[choice.edge], inc.centre - ref.centre) > 0.0;
}

// The reference face of a and b: flip (B's face) and its edge, separation and deepest vertex, as the
// separating axes of convex_manifold() give them, or from choice (optional) where choice->reuse. Returns
// false when some edge separates the cores by more than reach_m.
bool reference_face(const ConvexCore& a, const ConvexCore& b, double reach_m, FaceChoice* choice, bool& flip,
                    AxisSeparation& best);

// A pair's pose as the bound reads it: B's centroid (its periodic image's) minus A's, and both angles.
struct PairPose {
  Vec2 gap_m;
  double theta_a_rad = 0.0;
  double theta_b_rad = 0.0;
};

// One manifold pair's remembered face: for primitives (primitive_a, primitive_b), chosen at `pose`, and
// the largest pose bound D that keeps it, limit_m = (M - e) / 2 (apart: s_i - reach - e). The default matches
// no pair.
struct FaceMemory {
  std::uint32_t primitive_a = std::numeric_limits<std::uint32_t>::max();
  std::uint32_t primitive_b = std::numeric_limits<std::uint32_t>::max();
  std::uint8_t b_face = 0;
  std::uint8_t edge = 0;
  std::uint8_t apart = 0;  // FaceChoice::apart
  double limit_m = -1.0;
  double gap_l1_m = 0.0;        // |d|_1 at the pose (|v|_1 >= |v| stands in for the norms)
  double vertex_reach_m = 0.0;  // max(r_A, r_B)
  PairPose pose;
};

// Whether the pair's remembered face is still the search's choice at pose `now` (header comment).
inline bool face_reusable(const FaceMemory& m, std::uint32_t primitive_a, std::uint32_t primitive_b,
                          const PairPose& now) {
  if (m.primitive_a != primitive_a || m.primitive_b != primitive_b) return false;
  const PairPose& then = m.pose;
  const double moved_m = std::abs(now.gap_m.x - then.gap_m.x) + std::abs(now.gap_m.y - then.gap_m.y);
  const double turned_a = std::abs(now.theta_a_rad - then.theta_a_rad);
  const double turned_b = std::abs(now.theta_b_rad - then.theta_b_rad);
  const double turned_rel =
      std::abs((now.theta_b_rad - now.theta_a_rad) - (then.theta_b_rad - then.theta_a_rad));
  return moved_m + std::max(turned_a, turned_b) * m.gap_l1_m + turned_rel * m.vertex_reach_m < m.limit_m;
}

// Remembers a search's choice (choice.searched) at pose `now`: r_a_m, r_b_m bound the distance of each
// core's vertices from its centroid (PrimitiveRef::bounding_radius_m), xa, xb the centroids.
inline void remember_face(FaceMemory& m, std::uint32_t primitive_a, std::uint32_t primitive_b,
                          const FaceChoice& choice, const PairPose& now, double r_a_m, double r_b_m, Vec2 xa,
                          Vec2 xb) {
  m.primitive_a = primitive_a;
  m.primitive_b = primitive_b;
  m.b_face = choice.b_face ? 1 : 0;
  m.edge = static_cast<std::uint8_t>(choice.edge);
  m.apart = choice.apart ? 1 : 0;
  m.gap_l1_m = std::abs(now.gap_m.x) + std::abs(now.gap_m.y);
  m.vertex_reach_m = std::max(r_a_m, r_b_m);
  // e: the separations are computed from world coordinates of size |x| + r to a few ulps each, and the
  // angles' differences to a few ulps of the angles; 2e-12 of those is thousands of ulps, also at any pose
  // that passes face_reusable (it moves the centroids and turns the bodies by less than M, far less than
  // |x| + r).
  const double rounding_m =
      2e-12 * (std::abs(xa.x) + std::abs(xa.y) + std::abs(xb.x) + std::abs(xb.y) + r_a_m + r_b_m +
               (std::abs(now.theta_a_rad) + std::abs(now.theta_b_rad) + 1.0) * (r_a_m + r_b_m + m.gap_l1_m));
  m.limit_m = choice.apart ? choice.margin_m - rounding_m : 0.5 * (choice.margin_m - rounding_m);
  if (!(m.limit_m > 0.0)) m.limit_m = -1.0;  // a tie, or not finite: never reused
  m.pose = now;
}

}  // namespace dem2d
