// The separating axes of two small convex cores with their edges in vector lanes: max_separation()
// (convex_manifold.hpp) for cores of at most kAxisLaneVertices vertices that come with their coordinate
// and normal runs (PlacedShape::xy, PlacedShape::nxy), on x86-64 processors with AVX2.
//
// Four edges of A share a register: for each vertex b_j of B, the projections b_j . n_i of the four edges
// are one multiply-add (no fused multiply-add: the same x n_x + y n_y as the scalar scan rounds) and their
// running minima one vector min, so s_i = min_j b_j . n_i - a_i . n_i comes out for every edge at once,
// without the scan's per-edge reductions and branches. The choice among the s_i is then the scalar
// scan's, made with lane masks: among the edges facing B's centre, the first largest (all edges when that
// is below -(A's inradius) or the inradii are unknown), an edge above stop_above_m ending the search, and
// B's deepest vertex the first of its smallest projections on the chosen edge. So the edge, separation and
// deepest vertex are those of max_separation(), bit for bit, with two exceptions that need non-finite or
// signed-zero data: a NaN projection is ordered differently by the two minima, and a minimum of -0 and +0
// may keep the other zero (its separation then differs in the sign of a zero, which no comparison sees).
// On an early return (an edge above stop_above_m) the separation is the first such edge's, as there.
// tests/test_separating_axes_lanes.cpp holds the lanes to max_separation() on random stones.
#pragma once

#include <limits>

#include "detection/convex_manifold.hpp"

namespace dem2d {

inline constexpr int kAxisLaneVertices = 8;

// True where max_separation_lanes() runs (built for x86-64 with GCC, and the processor has AVX2).
bool axis_lanes_supported();

// Whether a core has what the lanes read: coordinate and normal runs, 3 to kAxisLaneVertices vertices.
inline bool fits_axis_lanes(const ConvexCore& c) {
  return c.xy != nullptr && c.nxy != nullptr && c.count >= 3 && c.count <= kAxisLaneVertices;
}

// max_separation(a, b, stop_above_m) for two cores that fit the lanes (axis_lanes_supported() true).
// others_max_m (optional): where no edge stops the search, the largest separation of A's other edges than
// the one returned, facing B or not (-infinity for none); untouched on a stop.
AxisSeparation max_separation_lanes(const ConvexCore& a, const ConvexCore& b,
                                    double stop_above_m = std::numeric_limits<double>::infinity(),
                                    double* others_max_m = nullptr);

// The separation of B from A's edge `edge` and B's deepest vertex for it, by the expressions of
// max_separation_lanes() (the same bits as its result where it returns that edge).
AxisSeparation edge_separation_lanes(const ConvexCore& a, const ConvexCore& b, int edge);

// The highest projection on u of A's vertices and the lowest of B's, from their coordinate runs (3 to
// kAxisLaneVertices vertices each; axis_lanes_supported() true): each projection x u_x + y u_y as the
// scalar dot product rounds it, so the extremes are the same numbers.
void run_extents_lanes(const double* a_xy, int a_count, const double* b_xy, int b_count, Vec2 u,
                       double& a_highest_m, double& b_lowest_m);

}  // namespace dem2d
