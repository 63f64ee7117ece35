// The separating axes with A's edges in vector lanes (see separating_axes_lanes.hpp).
#include "detection/separating_axes_lanes.hpp"

#include <cassert>
#include <stdexcept>

#include "detection/avx2_lanes.hpp"

namespace dem2d {

#if DEM2D_AVX2_LANES

namespace {

// Lanes first .. first + 3 below count, as a mask.
DEM2D_AVX2 inline __m256d lanes_below(int count, int first) {
  return _mm256_castsi256_pd(lane_mask_below(count, first));
}

DEM2D_AVX2 inline __m256d load_lanes(const double* p, __m256d mask) {
  return _mm256_maskload_pd(p, _mm256_castpd_si256(mask));
}

DEM2D_AVX2 inline __m256d dot_lanes(__m256d x, __m256d y, __m256d nx, __m256d ny) {
  return _mm256_add_pd(_mm256_mul_pd(x, nx), _mm256_mul_pd(y, ny));
}

// The four lanes' largest (smallest), in every lane.
DEM2D_AVX2 inline __m256d max_all(__m256d v) {
  v = _mm256_max_pd(v, _mm256_permute2f128_pd(v, v, 1));
  return _mm256_max_pd(v, _mm256_permute_pd(v, 5));
}
DEM2D_AVX2 inline __m256d min_all(__m256d v) {
  v = _mm256_min_pd(v, _mm256_permute2f128_pd(v, v, 1));
  return _mm256_min_pd(v, _mm256_permute_pd(v, 5));
}

// Lane bits of v > w (ordered: false for NaN).
DEM2D_AVX2 inline unsigned bits_above(__m256d v, __m256d w) {
  return static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(v, w, _CMP_GT_OQ)));
}

// The lanes of edges 0-3 (in[0]) and 4-7 (in[1]) whose bits are set, as masks.
DEM2D_AVX2 inline void lanes_of_bits(unsigned bits, __m256d in[2]) {
  const __m256i set = _mm256_set1_epi64x(bits);
  in[0] = _mm256_castsi256_pd(
      _mm256_cmpgt_epi64(_mm256_and_si256(set, _mm256_setr_epi64x(1, 2, 4, 8)), _mm256_setzero_si256()));
  in[1] = _mm256_castsi256_pd(
      _mm256_cmpgt_epi64(_mm256_and_si256(set, _mm256_setr_epi64x(16, 32, 64, 128)), _mm256_setzero_si256()));
}

// The separations in the lanes of `bits`, -infinity in the others.
DEM2D_AVX2 inline void only_lanes(const __m256d sep[2], unsigned bits, __m256d out[2]) {
  const __m256d lowest = _mm256_set1_pd(-std::numeric_limits<double>::infinity());
  __m256d in[2];
  lanes_of_bits(bits, in);
  out[0] = _mm256_blendv_pd(lowest, sep[0], in[0]);
  out[1] = _mm256_blendv_pd(lowest, sep[1], in[1]);
}

// The choice of the scalar scan among the edges in `choosable` (bits): an edge above stop ends it (the
// first, with its separation); otherwise the first largest separation above -infinity. Returns false when
// no edge was chosen.
struct Choice {
  bool stopped = false, found = false;
  int edge = 0;
  double separation_m = 0.0;
};
DEM2D_AVX2 inline Choice choose(const __m256d sep[2], unsigned choosable, double stop_above_m) {
  Choice c;
  const __m256d stop = _mm256_set1_pd(stop_above_m);
  const unsigned above = (bits_above(sep[0], stop) | bits_above(sep[1], stop) << 4) & choosable;
  alignas(32) double s[8];
  if (above != 0) {
    _mm256_store_pd(s, sep[0]);
    _mm256_store_pd(s + 4, sep[1]);
    c.stopped = c.found = true;
    c.edge = __builtin_ctz(above);
    c.separation_m = s[c.edge];
    return c;
  }
  const __m256d lowest = _mm256_set1_pd(-std::numeric_limits<double>::infinity());
  const unsigned finite = (bits_above(sep[0], lowest) | bits_above(sep[1], lowest) << 4) & choosable;
  if (finite == 0) return c;
  __m256d only[2];
  only_lanes(sep, finite, only);
  const __m256d best = max_all(_mm256_max_pd(only[0], only[1]));
  const unsigned equal =
      (static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(only[0], best, _CMP_EQ_OQ))) |
       static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(only[1], best, _CMP_EQ_OQ))) << 4) &
      finite;
  c.found = true;
  c.edge = __builtin_ctz(equal);
  c.separation_m = _mm256_cvtsd_f64(best);
  return c;
}

// p[g]: the projections on (ux, uy) of a coordinate run's vertices 4 g .. 4 g + 3, `fill` past the last.
DEM2D_AVX2 inline void run_projections(const double* xy, int count, __m256d ux, __m256d uy, __m256d fill,
                                       __m256d* p) {
  const int padded = (count + 1) & ~1;
  for (int g = 0; g < 2; ++g) {
    const __m256d in = lanes_below(count, 4 * g);
    p[g] = _mm256_blendv_pd(
        fill, dot_lanes(load_lanes(xy + 4 * g, in), load_lanes(xy + padded + 4 * g, in), ux, uy), in);
  }
}

// B's deepest vertex along A's edge normal (nx, ny): the first of its smallest projections (0 if none is,
// for NaN), and that projection (lowest_m). The scan's run also holds vertex 0 again as padding, which
// comes after vertex 0 itself.
DEM2D_AVX2 inline int deepest(const ConvexCore& b, double nx, double ny, double* lowest_m = nullptr) {
  __m256d p[2];
  run_projections(b.xy, b.count, _mm256_set1_pd(nx), _mm256_set1_pd(ny),
                  _mm256_set1_pd(std::numeric_limits<double>::infinity()), p);
  const __m256d lowest = min_all(_mm256_min_pd(p[0], p[1]));
  if (lowest_m) *lowest_m = _mm256_cvtsd_f64(lowest);
  const unsigned equal = static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(p[0], lowest, _CMP_EQ_OQ))) |
                         static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(p[1], lowest, _CMP_EQ_OQ)))
                             << 4;
  return equal != 0 ? __builtin_ctz(equal) : 0;
}

// The largest of the separations in the lanes of `bits` (-infinity for none).
DEM2D_AVX2 inline double max_of(const __m256d sep[2], unsigned bits) {
  __m256d only[2];
  only_lanes(sep, bits, only);
  return _mm256_cvtsd_f64(max_all(_mm256_max_pd(only[0], only[1])));
}

// low[g] = min over B's NB vertices b_j of b_j . n_i for A's edges i in group g (both groups when two).
template <int NB>
DEM2D_AVX2 inline void project_min(const double* xy, int padded, bool two, const __m256d* nx,
                                   const __m256d* ny, __m256d* low) {
  const double* bx = xy;
  const double* by = xy + padded;
  if (two) {
    for (int j = 0; j < NB; ++j) {
      const __m256d x = _mm256_broadcast_sd(bx + j), y = _mm256_broadcast_sd(by + j);
      low[0] = _mm256_min_pd(low[0], dot_lanes(x, y, nx[0], ny[0]));
      low[1] = _mm256_min_pd(low[1], dot_lanes(x, y, nx[1], ny[1]));
    }
  } else {
    for (int j = 0; j < NB; ++j)
      low[0] = _mm256_min_pd(
          low[0], dot_lanes(_mm256_broadcast_sd(bx + j), _mm256_broadcast_sd(by + j), nx[0], ny[0]));
  }
}

// project_min<nb>() for 3 <= nb <= NB, unrolled per vertex count.
template <int NB>
DEM2D_AVX2 inline void project_min_of(int nb, const double* xy, int padded, bool two, const __m256d* nx,
                                      const __m256d* ny, __m256d* low) {
  if constexpr (NB > 3) {
    if (nb < NB) return project_min_of<NB - 1>(nb, xy, padded, two, nx, ny, low);
  }
  project_min<NB>(xy, padded, two, nx, ny, low);
}

__attribute__((target("avx2"))) AxisSeparation scan(const ConvexCore& a, const ConvexCore& b,
                                                    double stop_above_m, double* others_max_m) {
  const int na = a.count, nb = b.count;
  const int pa = (na + 1) & ~1, pb = (nb + 1) & ~1;
  const __m256d in[2] = {lanes_below(na, 0), lanes_below(na, 4)};
  __m256d nx[2], ny[2], sep[2];
  const __m256d inf = _mm256_set1_pd(std::numeric_limits<double>::infinity());
  __m256d low[2] = {inf, inf};
  for (int g = 0; g < 2; ++g) {
    nx[g] = load_lanes(a.nxy + 4 * g, in[g]);
    ny[g] = load_lanes(a.nxy + pa + 4 * g, in[g]);
  }
  project_min_of<kAxisLaneVertices>(nb, b.xy, pb, na > 4, nx, ny, low);
  // s_i = min_j b_j . n_i - a_i . n_i; lanes past the last edge are never chosen.
  for (int g = 0; g < 2; ++g) {
    const __m256d offset =
        dot_lanes(load_lanes(a.xy + 4 * g, in[g]), load_lanes(a.xy + pa + 4 * g, in[g]), nx[g], ny[g]);
    sep[g] = _mm256_sub_pd(low[g], offset);
  }
  const unsigned every = (1u << na) - 1;
  const bool facing_only = a.inradius_m > 0.0 && b.inradius_m > 0.0;
  Choice c;
  bool chosen = false;
  if (facing_only) {
    const Vec2 toward = b.centre - a.centre;
    const __m256d tx = _mm256_set1_pd(toward.x), ty = _mm256_set1_pd(toward.y);
    const __m256d zero = _mm256_setzero_pd();
    const unsigned facing = (bits_above(dot_lanes(nx[0], ny[0], tx, ty), zero) |
                             bits_above(dot_lanes(nx[1], ny[1], tx, ty), zero) << 4) &
                            every;
    c = choose(sep, facing, stop_above_m);
    chosen = c.stopped || (c.found && c.separation_m >= -a.inradius_m);
  }
  if (!chosen) c = choose(sep, every, stop_above_m);
  AxisSeparation best;
  best.edge = c.edge;
  best.separation_m = c.found ? c.separation_m : -std::numeric_limits<double>::infinity();
  if (c.stopped) return best;  // apart: the caller reads no deepest vertex
  if (others_max_m) *others_max_m = max_of(sep, every & ~(1u << best.edge));
  const double* n = a.nxy;
  best.support = deepest(b, n[best.edge], n[pa + best.edge]);
  return best;
}

}  // namespace

bool axis_lanes_supported() { return avx2_supported(); }

AxisSeparation max_separation_lanes(const ConvexCore& a, const ConvexCore& b, double stop_above_m,
                                    double* others_max_m) {
  assert(fits_axis_lanes(a) && fits_axis_lanes(b));
  return scan(a, b, stop_above_m, others_max_m);
}

__attribute__((target("avx2"))) AxisSeparation edge_separation_lanes(const ConvexCore& a, const ConvexCore& b,
                                                                     int edge) {
  assert(fits_axis_lanes(a) && fits_axis_lanes(b) && edge >= 0 && edge < a.count);
  const int pa = (a.count + 1) & ~1;
  const double nx = a.nxy[edge], ny = a.nxy[pa + edge];
  AxisSeparation s;
  double lowest = 0.0;
  s.edge = edge;
  s.support = deepest(b, nx, ny, &lowest);
  // The scan's s_i = min_j b_j . n_i - a_i . n_i, each product and sum rounded as there.
  s.separation_m = lowest - (a.xy[edge] * nx + a.xy[pa + edge] * ny);
  return s;
}

__attribute__((target("avx2"))) void run_extents_lanes(const double* a_xy, int a_count, const double* b_xy,
                                                       int b_count, Vec2 u, double& a_highest_m,
                                                       double& b_lowest_m) {
  const __m256d ux = _mm256_set1_pd(u.x), uy = _mm256_set1_pd(u.y);
  __m256d pa[2], pb[2];
  run_projections(a_xy, a_count, ux, uy, _mm256_set1_pd(-std::numeric_limits<double>::infinity()), pa);
  run_projections(b_xy, b_count, ux, uy, _mm256_set1_pd(std::numeric_limits<double>::infinity()), pb);
  a_highest_m = _mm256_cvtsd_f64(max_all(_mm256_max_pd(pa[0], pa[1])));
  b_lowest_m = _mm256_cvtsd_f64(min_all(_mm256_min_pd(pb[0], pb[1])));
}

#else  // no AVX2 lanes for this compiler: max_separation() serves

bool axis_lanes_supported() { return false; }

AxisSeparation max_separation_lanes(const ConvexCore&, const ConvexCore&, double, double*) {
  throw std::logic_error("max_separation_lanes: not built for this compiler (axis_lanes_supported)");
}

AxisSeparation edge_separation_lanes(const ConvexCore&, const ConvexCore&, int) {
  throw std::logic_error("edge_separation_lanes: not built for this compiler (axis_lanes_supported)");
}

void run_extents_lanes(const double*, int, const double*, int, Vec2, double&, double&) {
  throw std::logic_error("run_extents_lanes: not built for this compiler (axis_lanes_supported)");
}

#endif

}  // namespace dem2d
