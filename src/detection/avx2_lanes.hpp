// What the detection layer's AVX2 lane kernels (separating_axes_lanes.cpp, placement_lanes.cpp) share:
// whether they are built (GCC on x86-64: DEM2D_AVX2_LANES), the attribute that compiles a helper for AVX2
// and inlines it (DEM2D_AVX2), the processor check, and the mask of the lanes below a count.
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define DEM2D_AVX2_LANES 1
#include <immintrin.h>
#define DEM2D_AVX2 __attribute__((target("avx2"), always_inline))
#else
#define DEM2D_AVX2_LANES 0
#endif

namespace dem2d {

#if DEM2D_AVX2_LANES

// Whether the processor has AVX2 (asked once).
inline bool avx2_supported() {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2;
}

// Lanes first .. first + 3 below count, as a mask (every bit set in those lanes).
DEM2D_AVX2 inline __m256i lane_mask_below(int count, int first) {
  const __m256i index = _mm256_setr_epi64x(first, first + 1, first + 2, first + 3);
  return _mm256_cmpgt_epi64(_mm256_set1_epi64x(count), index);
}

#else

inline bool avx2_supported() { return false; }

#endif

}  // namespace dem2d
