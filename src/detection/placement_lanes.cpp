// A polygon's placement in AVX2 lanes (see placement_lanes.hpp).
#include "detection/placement_lanes.hpp"

#include <cassert>
#include <stdexcept>

#include "detection/avx2_lanes.hpp"

namespace dem2d {

#if DEM2D_AVX2_LANES

namespace {

// Four (x, y) pairs from p (those of the first `pairs`, 0 past them), rotated by (c, s) and, with Shift,
// shifted by (ox, oy) (without: no addition, which would turn a -0 into +0), into out as pairs and into
// run_x, run_y in order (the first `pairs` of each).
template <bool Shift>
DEM2D_AVX2 inline void place_four(const Vec2* p, int pairs, __m256d c, __m256d s, __m256d ox, __m256d oy,
                                  Vec2* out, double* run_x, double* run_y) {
  const double* in = &p->x;
  const __m256i lo = lane_mask_below(2 * pairs, 0), hi = lane_mask_below(2 * pairs, 4);
  const __m256d a = _mm256_maskload_pd(in, lo), b = _mm256_maskload_pd(in + 4, hi);
  const __m256d x = _mm256_unpacklo_pd(a, b), y = _mm256_unpackhi_pd(a, b);  // lanes 0, 2, 1, 3
  // ox + (c x - s y), oy + (s x + c y): rotate()'s operations, in its order.
  __m256d wx = _mm256_sub_pd(_mm256_mul_pd(c, x), _mm256_mul_pd(s, y));
  __m256d wy = _mm256_add_pd(_mm256_mul_pd(s, x), _mm256_mul_pd(c, y));
  if (Shift) {
    wx = _mm256_add_pd(ox, wx);
    wy = _mm256_add_pd(oy, wy);
  }
  double* o = &out->x;
  _mm256_maskstore_pd(o, lo, _mm256_unpacklo_pd(wx, wy));
  _mm256_maskstore_pd(o + 4, hi, _mm256_unpackhi_pd(wx, wy));
  const __m256i in_run = lane_mask_below(pairs, 0);
  _mm256_maskstore_pd(run_x, in_run, _mm256_permute4x64_pd(wx, 0xD8));
  _mm256_maskstore_pd(run_y, in_run, _mm256_permute4x64_pd(wy, 0xD8));
}

}  // namespace

bool placement_lanes_supported() { return avx2_supported(); }

__attribute__((target("avx2"))) void place_polygon_lanes(const Vec2* body_vertices, const Vec2* body_normals,
                                                         int count, Vec2 x, double cos_t, double sin_t,
                                                         Vec2* world_vertices, Vec2* world_normals,
                                                         double* xy, double* nxy) {
  assert(count >= 1 && count <= kPlacementLaneVertices);
  const int padded = (count + 1) & ~1;
  const __m256d c = _mm256_set1_pd(cos_t), s = _mm256_set1_pd(sin_t);
  const __m256d ox = _mm256_set1_pd(x.x), oy = _mm256_set1_pd(x.y);
  for (int k = 0; k < count; k += 4) {
    const int pairs = count - k < 4 ? count - k : 4;
    place_four<true>(body_vertices + k, pairs, c, s, ox, oy, world_vertices + k, xy + k, xy + padded + k);
    place_four<false>(body_normals + k, pairs, c, s, ox, oy, world_normals + k, nxy + k, nxy + padded + k);
  }
  if (padded > count) {
    xy[count] = world_vertices[0].x;
    xy[padded + count] = world_vertices[0].y;
    nxy[count] = world_normals[0].x;
    nxy[padded + count] = world_normals[0].y;
  }
}

#else  // no AVX2 lanes for this compiler: the scalar loop of placement.hpp serves

bool placement_lanes_supported() { return false; }

void place_polygon_lanes(const Vec2*, const Vec2*, int, Vec2, double, double, Vec2*, Vec2*, double*,
                         double*) {
  throw std::logic_error("place_polygon_lanes: not built for this compiler (placement_lanes_supported)");
}

#endif

}  // namespace dem2d
