// A polygon's placement (placement.hpp) four vertices at a time in AVX2 lanes, for polygons of at most
// kPlacementLaneVertices vertices with coordinate and normal runs, on x86-64 processors with AVX2.
//
// Each world vertex is w = x + (c v_x - s v_y, s v_x + c v_y) and each world normal (c n_x - s n_y,
// s n_x + c n_y), c = cos(theta), s = sin(theta), as rotate() (vec2.hpp) writes them: the same products
// and sums in the same order, each rounded once (no fused multiply-add: -ffp-contract=off), so the same
// numbers as the scalar loop. Four body-frame vertices are two loads of (x, y) pairs, split into an x and
// a y register by unpacking (lanes in the order 0, 2, 1, 3, which unpacking back undoes), and their world
// values are stored as (x, y) pairs and, put in order, as the runs.
// tests/test_placement_runs.cpp holds them to the scalar loop.
#pragma once

#include "model/vec2.hpp"

namespace dem2d {

inline constexpr int kPlacementLaneVertices = 8;

// True where place_polygon_lanes() runs (built for x86-64 with GCC, and the processor has AVX2).
bool placement_lanes_supported();

// world_vertices[k], world_normals[k] for k < count (1 to kPlacementLaneVertices) from the body-frame
// vertices and edge normals at position x and angle (cos_t, sin_t), and the runs: xy[k], xy[padded + k]
// the vertices' x and y, nxy likewise the normals', padded = count rounded up to even, the pad entry (for
// odd counts) vertex (normal) 0.
void place_polygon_lanes(const Vec2* body_vertices, const Vec2* body_normals, int count, Vec2 x, double cos_t,
                         double sin_t, Vec2* world_vertices, Vec2* world_normals, double* xy, double* nxy);

}  // namespace dem2d
