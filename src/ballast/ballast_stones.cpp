#include "ballast/ballast_stones.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "model/mass_properties.hpp"

namespace dem2d {

namespace {

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
}

// Penetration depth of two convex outlines, each inflated by `inflate_m` / 2: the smallest translation
// along an edge normal of either that separates their projections, min(a_max - b_min, b_max - a_min)
// (separating-axis theorem; more than the projections' common length when one contains the other, as for
// two thin stones crossed like a plus sign); <= 0 when apart.
double penetration_depth(const std::vector<Vec2>& a, const std::vector<Vec2>& b, double inflate_m) {
  double depth = std::numeric_limits<double>::infinity();
  for (const std::vector<Vec2>* ring : {&a, &b}) {
    const std::size_t n = ring->size();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 e = (*ring)[(i + 1) % n] - (*ring)[i];
      const double len = norm(e);
      if (len <= 0.0) continue;
      const Vec2 axis{e.y / len, -e.x / len};
      double amin = std::numeric_limits<double>::infinity(), amax = -amin;
      double bmin = amin, bmax = -amin;
      for (const Vec2& v : a) {
        amin = std::min(amin, dot(v, axis));
        amax = std::max(amax, dot(v, axis));
      }
      for (const Vec2& v : b) {
        bmin = std::min(bmin, dot(v, axis));
        bmax = std::max(bmax, dot(v, axis));
      }
      depth = std::min(depth, std::min(amax - bmin, bmax - amin) + inflate_m);
      if (depth < 0.0) return depth;
    }
  }
  return depth;
}

// Separating-axis test of two convex CCW outlines, each inflated by gap / 2.
bool outlines_overlap(const std::vector<Vec2>& a, const std::vector<Vec2>& b, double gap_m) {
  return penetration_depth(a, b, gap_m) >= 0.0;
}

// The floor: `pieces` fixed segments end to end (body ids 0, -1, -2, ...) whose top surface is y = 0,
// from x = 0 to width. Pieces meeting end to end make one flat top (their rounded ends share one circle).
void add_floor(double width_m, double thickness_m, int pieces, Scene& scene, std::vector<Vec2>& pos,
               std::vector<double>& theta) {
  for (int k = 0; k < pieces; ++k) {
    Shape floor;
    floor.kind = ShapeKind::segment;
    floor.radius_m = 0.5 * thickness_m;
    floor.p0 = {width_m * k / pieces, -floor.radius_m};
    floor.p1 = {width_m * (k + 1) / pieces, -floor.radius_m};
    Vec2 c;
    Body body = make_body({floor}, scene.material.density_kg_m3, c);
    body.fixed = true;
    body.user_id = -k;
    scene.bodies.push_back(std::move(body));
    pos.push_back(c);
    theta.push_back(0.0);
  }
}

std::vector<Vec2> circle_outline(Vec2 c, double r, int n) {
  // Circumscribed n-gon: contains the disc.
  std::vector<Vec2> ring;
  const double rr = r / std::cos(kPi / n);
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * kPi * k / n;
    ring.push_back({c.x + rr * std::cos(a), c.y + rr * std::sin(a)});
  }
  return ring;
}

// Random sequential placement of stones in [x0, x1] x [y0, top], clear of the outlines in `placed`;
// top grows by 5 % after every 400 failed attempts. Appends bodies, positions and angles.
void place_stones(const std::vector<Stone>& stones, const StoneShapeSettings& shape, double gap_m, double x0,
                  double x1, double y0, double& top, std::mt19937_64& rng, Scene& scene,
                  std::vector<std::vector<Vec2>>& placed, std::vector<Vec2>& pos,
                  std::vector<double>& theta) {
  for (const Stone& st : stones) {
    Shape shape_k;
    if (st.ring.empty()) {
      shape_k.kind = ShapeKind::circle;
      shape_k.radius_m = st.radius_m;
    } else {
      shape_k.kind = ShapeKind::polygon;
      shape_k.vertices = st.ring;
      shape_k.radius_m = shape.rounding_m;
    }
    Vec2 c;
    Body body = make_body({shape_k}, scene.material.density_kg_m3, c);
    body.user_id = static_cast<std::int64_t>(scene.bodies.size());
    const double r = body.bounding_radius_m + shape.rounding_m + gap_m;
    if (x1 - x0 < 2.0 * r)
      throw std::invalid_argument("ballast bed: a stone of bounding radius " + std::to_string(r) +
                                  " m does not fit a region " + std::to_string(x1 - x0) + " m wide");
    for (int attempt = 0;; ++attempt) {
      if (attempt > 0 && attempt % 400 == 0) top *= 1.05;
      if (top < y0 + 2.0 * r) top = y0 + 2.0 * r;
      const Vec2 x{uniform(rng, x0 + r, x1 - r), uniform(rng, y0 + r, top - r)};
      const double th = uniform(rng, 0.0, 2.0 * kPi);
      std::vector<Vec2> outline = world_outline(body, x, th);
      bool clash = false;
      for (const std::vector<Vec2>& other : placed)
        if (outlines_overlap(outline, other, gap_m + 2.0 * shape.rounding_m)) {
          clash = true;
          break;
        }
      if (clash) continue;
      placed.push_back(std::move(outline));
      pos.push_back(x);
      theta.push_back(th);
      break;
    }
    scene.bodies.push_back(std::move(body));
  }
}

}  // namespace

void StoneShapeSettings::check() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("stone shape: " + what); };
  if (vertices_min < 3 || vertices_max < vertices_min || vertices_max > 64)
    fail("vertices_min, vertices_max = " + std::to_string(vertices_min) + ", " +
         std::to_string(vertices_max) + ": need 3 <= min <= max <= 64");
  if (!(elongation_min >= 1.0) || elongation_max < elongation_min)
    fail("elongation range [" + std::to_string(elongation_min) + ", " + std::to_string(elongation_max) +
         "]: need 1 <= min <= max");
  if (!(angularity_min >= 0.0) || angularity_max < angularity_min || angularity_max >= 0.6)
    fail("angularity range [" + std::to_string(angularity_min) + ", " + std::to_string(angularity_max) +
         "]: need 0 <= min <= max < 0.6");
  if (!(rounding_m >= 0.0)) fail("rounding_m = " + std::to_string(rounding_m) + ": need >= 0");
}

std::vector<Vec2> convex_hull(std::vector<Vec2> p) {
  std::sort(p.begin(), p.end(), [](Vec2 a, Vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  if (p.size() < 3) return p;
  std::vector<Vec2> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0.0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 1] - h[k - 2], p[i - 1] - h[k - 2]) <= 0.0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

bool is_convex_ccw(const std::vector<Vec2>& ring) {
  const std::size_t n = ring.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i)
    if (!(cross(ring[(i + 1) % n] - ring[i], ring[(i + 2) % n] - ring[(i + 1) % n]) > 0.0)) return false;
  return true;
}

Caliper minimum_caliper(const std::vector<Vec2>& ring) {
  Caliper best;
  best.width_m = std::numeric_limits<double>::infinity();
  const std::size_t n = ring.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 e = ring[(i + 1) % n] - ring[i];
    const double len = norm(e);
    if (len <= 0.0) continue;
    const Vec2 t = (1.0 / len) * e;
    const Vec2 nrm = perp(t);  // inward for CCW
    double w = 0.0, tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
    for (const Vec2& v : ring) {
      w = std::max(w, dot(v - ring[i], nrm));
      tmin = std::min(tmin, dot(v, t));
      tmax = std::max(tmax, dot(v, t));
    }
    if (w < best.width_m) {
      best.width_m = w;
      best.length_m = tmax - tmin;
    }
  }
  return best;
}

Stone random_stone(std::mt19937_64& rng, double sieve_m, const StoneShapeSettings& s) {
  for (std::uint32_t attempt = 0; attempt < s.max_attempts; ++attempt) {
    const int n = std::uniform_int_distribution<int>(s.vertices_min, s.vertices_max)(rng);
    const double target = uniform(rng, s.elongation_min, s.elongation_max);
    const double angularity = uniform(rng, s.angularity_min, s.angularity_max);
    std::vector<double> phi(static_cast<std::size_t>(n));
    for (double& a : phi) a = uniform(rng, 0.0, 2.0 * kPi);
    std::sort(phi.begin(), phi.end());
    std::vector<Vec2> pts;
    for (double a : phi) {
      const double jitter = 1.0 + angularity * uniform(rng, -1.0, 1.0);
      pts.push_back({target * std::cos(a) * jitter, std::sin(a) * jitter});
    }
    std::vector<Vec2> ring = convex_hull(pts);
    if (static_cast<int>(ring.size()) < s.vertices_min || static_cast<int>(ring.size()) > s.vertices_max)
      continue;
    const Caliper c = minimum_caliper(ring);
    if (!(c.width_m > 0.0)) continue;
    const double elongation = c.elongation();
    if (elongation < s.elongation_min || elongation > s.elongation_max) continue;
    const double scale = sieve_m / c.width_m;
    for (Vec2& v : ring) v = scale * v;
    const MassProperties mp = polygon_mass_properties(ring, 1.0);
    for (Vec2& v : ring) v -= mp.centroid_m;
    if (!is_convex_ccw(ring)) continue;
    Stone stone;
    stone.ring = std::move(ring);
    stone.sieve_m = sieve_m;
    stone.elongation = elongation;
    stone.angularity = angularity;
    stone.area_m2 = mp.area_m2;
    return stone;
  }
  throw std::runtime_error("random_stone: no stone within the shape ranges after " +
                           std::to_string(s.max_attempts) + " attempts");
}

Stone disc_stone(double sieve_m) {
  Stone s;
  s.radius_m = 0.5 * sieve_m;
  s.sieve_m = sieve_m;
  s.area_m2 = kPi * s.radius_m * s.radius_m;
  return s;
}

double sample_percent_passing(const std::vector<Stone>& stones, double d) {
  double passing = 0.0, total = 0.0;
  for (const Stone& s : stones) {
    total += s.area_m2;
    if (s.sieve_m < d) passing += s.area_m2;
  }
  return total > 0.0 ? 100.0 * passing / total : 0.0;
}

double effective_sample_size(const std::vector<Stone>& stones) {
  double sw = 0.0, sw2 = 0.0;
  for (const Stone& s : stones) {
    sw += s.area_m2;
    sw2 += s.area_m2 * s.area_m2;
  }
  return sw2 > 0.0 ? sw * sw / sw2 : 0.0;
}

std::vector<Vec2> world_outline(const Body& body, Vec2 x, double theta) {
  const Shape& s = body.shapes.at(0);
  const double c = std::cos(theta), sn = std::sin(theta);
  if (s.kind == ShapeKind::polygon) {
    std::vector<Vec2> ring;
    for (const Vec2& v : s.vertices) ring.push_back(x + rotate(v, c, sn));
    return ring;
  }
  if (s.kind == ShapeKind::circle) return circle_outline(x + rotate(s.p0, c, sn), s.radius_m, 24);
  // Capsule: hull of two 12-gons.
  std::vector<Vec2> pts = circle_outline(x + rotate(s.p0, c, sn), s.radius_m, 12);
  const std::vector<Vec2> end = circle_outline(x + rotate(s.p1, c, sn), s.radius_m, 12);
  pts.insert(pts.end(), end.begin(), end.end());
  return convex_hull(pts);
}

BallastBed build_ballast_bed(const Grading& grading, const StoneShapeSettings& shape,
                             const BallastBedSettings& b, Scene& scene, BodyStateArray& state) {
  grading.check();
  shape.check();
  if (!(b.width_m > 0.0) || !(b.depth_m > 0.0) || !(b.settled_void_ratio > 0.0) ||
      !(b.placement_fraction > 0.0) || b.placement_fraction >= 0.8 || !(b.floor_thickness_m > 0.0))
    throw std::invalid_argument(
        "ballast bed: width, depth, settled_void_ratio, floor_thickness must be > 0 and placement_fraction "
        "in (0, "
        "0.8)");
  if (b.floor_pieces < 1)
    throw std::invalid_argument("ballast bed: floor_pieces = " + std::to_string(b.floor_pieces) +
                                ": must be >= 1");
  if (b.width_m < 1.5 * grading.points.back().sieve_m * shape.elongation_max)
    throw std::invalid_argument("ballast bed: width " + std::to_string(b.width_m) +
                                " m is narrower than 1.5 of the longest stone");
  std::mt19937_64 rng(b.seed);
  BallastBed bed;
  const double solid_target = b.width_m * b.depth_m / (1.0 + b.settled_void_ratio);
  double solid = 0.0;
  while (solid < solid_target) {
    const double d = grading.sample_by_number(rng);
    bed.stones.push_back(b.discs ? disc_stone(d) : random_stone(rng, d, shape));
    solid += bed.stones.back().area_m2;
    if (bed.stones.size() > 100000) throw std::invalid_argument("ballast bed: more than 100000 stones");
  }
  // Larger stones first: random sequential placement jams later for the small ones.
  std::sort(bed.stones.begin(), bed.stones.end(),
            [](const Stone& x, const Stone& y) { return x.area_m2 > y.area_m2; });

  scene.bodies.clear();
  scene.domain.xmin_m = 0.0;
  scene.domain.xmax_m = b.width_m;
  scene.domain.ymin_m = -b.floor_thickness_m;
  std::vector<Vec2> pos;
  std::vector<double> theta;
  add_floor(b.width_m, b.floor_thickness_m, b.floor_pieces, scene, pos, theta);
  double top = solid_target / (b.placement_fraction * b.width_m);
  std::vector<std::vector<Vec2>> placed;
  place_stones(bed.stones, shape, b.placement_gap_m, 0.0, b.width_m, 0.0, top, rng, scene, placed, pos,
               theta);
  bed.loose_top_m = top;
  scene.domain.ymax_m = std::max(b.domain_height_m, 1.2 * top);
  state.resize(scene.bodies.size());
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    state.position()[3 * i] = pos[i].x;
    state.position()[3 * i + 1] = pos[i].y;
    state.position()[3 * i + 2] = theta[i];
  }
  return bed;
}

std::size_t add_sleeper(Scene& scene, BodyStateArray& state, double width_m, double height_m,
                        double mass_kg_m, double x_mid_m, double y_base_m, double rounding_m) {
  if (!(width_m > 0.0) || !(height_m > 0.0) || !(mass_kg_m > 0.0))
    throw std::invalid_argument("sleeper: width, height and mass per metre must be > 0");
  Shape s;
  s.kind = ShapeKind::polygon;
  const double hw = 0.5 * width_m;
  s.vertices = {{x_mid_m - hw, y_base_m},
                {x_mid_m + hw, y_base_m},
                {x_mid_m + hw, y_base_m + height_m},
                {x_mid_m - hw, y_base_m + height_m}};
  s.radius_m = rounding_m;
  Vec2 c;
  const double density = mass_kg_m / (width_m * height_m);
  Body body = make_body({s}, density, c);
  body.user_id = static_cast<std::int64_t>(scene.bodies.size());
  scene.bodies.push_back(std::move(body));
  BodyStateArray next;
  next.resize(scene.bodies.size());
  const std::size_t n_old = state.body_count;
  for (std::size_t i = 0; i < n_old; ++i)
    for (int j = 0; j < 3; ++j) {
      next.position()[3 * i + j] = state.position()[3 * i + j];
      next.velocity()[3 * i + j] = state.velocity()[3 * i + j];
    }
  next.position()[3 * n_old] = c.x;
  next.position()[3 * n_old + 1] = c.y;
  state = std::move(next);
  return n_old;
}

double bed_surface_under(const Scene& scene, const BodyStateArray& state, double x0, double x1) {
  double top = 0.0;
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    if (scene.bodies[i].fixed) continue;
    const Vec2 x{state.position()[3 * i], state.position()[3 * i + 1]};
    const std::vector<Vec2> ring = world_outline(scene.bodies[i], x, state.position()[3 * i + 2]);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo, ytop = -lo;
    for (const Vec2& v : ring) {
      lo = std::min(lo, v.x);
      hi = std::max(hi, v.x);
      ytop = std::max(ytop, v.y);
    }
    const Shape& shape = scene.bodies[i].shapes[0];
    if (shape.kind == ShapeKind::polygon) ytop += shape.radius_m;
    if (hi >= x0 && lo <= x1) top = std::max(top, ytop);
  }
  return top;
}

}  // namespace dem2d

namespace dem2d {

std::size_t add_crib_stones(const Grading& grading, const StoneShapeSettings& shape,
                            const BallastBedSettings& b, double x0_m, double x1_m, double y0_m,
                            double solid_area_m2, const std::vector<std::vector<Vec2>>& avoid,
                            std::uint64_t seed, Scene& scene, BodyStateArray& state) {
  std::mt19937_64 rng(seed);
  std::vector<Stone> stones;
  double solid = 0.0;
  while (solid < solid_area_m2) {
    const double d = grading.sample_by_number(rng);
    stones.push_back(b.discs ? disc_stone(d) : random_stone(rng, d, shape));
    solid += stones.back().area_m2;
  }
  std::sort(stones.begin(), stones.end(),
            [](const Stone& x, const Stone& y) { return x.area_m2 > y.area_m2; });
  std::vector<std::vector<Vec2>> placed = avoid;
  std::vector<Vec2> pos;
  std::vector<double> theta;
  for (std::size_t i = 0; i < scene.bodies.size(); ++i)
    placed.push_back(world_outline(scene.bodies[i], {state.position()[3 * i], state.position()[3 * i + 1]},
                                   state.position()[3 * i + 2]));
  const std::size_t n_old = state.body_count;
  double top = y0_m + solid_area_m2 / (b.placement_fraction * (x1_m - x0_m));
  place_stones(stones, shape, b.placement_gap_m, x0_m, x1_m, y0_m, top, rng, scene, placed, pos, theta);
  scene.domain.ymax_m = std::max(scene.domain.ymax_m, top + 0.05);
  BodyStateArray next;
  next.resize(scene.bodies.size());
  for (std::size_t i = 0; i < n_old; ++i)
    for (int j = 0; j < 3; ++j) {
      next.position()[3 * i + j] = state.position()[3 * i + j];
      next.velocity()[3 * i + j] = state.velocity()[3 * i + j];
    }
  for (std::size_t k = 0; k < pos.size(); ++k) {
    next.position()[3 * (n_old + k)] = pos[k].x;
    next.position()[3 * (n_old + k) + 1] = pos[k].y;
    next.position()[3 * (n_old + k) + 2] = theta[k];
  }
  state = std::move(next);
  return stones.size();
}

}  // namespace dem2d

namespace dem2d {

GeneratedStoneBed generate_stone_bed(const Grading& grading, const StoneShapeSettings& shape,
                                     const StoneGenerationSettings& g, Scene& scene, BodyStateArray& state) {
  grading.check();
  shape.check();
  if (!(g.width_m > 0.0) || !(g.height_m > 0.0) || (g.floor && !(g.floor_thickness_m > 0.0)))
    throw std::invalid_argument("stone generation: width, height and floor_thickness must be > 0");
  if (!(g.void_ratio > 0.0) || !std::isfinite(g.void_ratio))
    throw std::invalid_argument("stone generation: void ratio " + std::to_string(g.void_ratio) +
                                " is not reachable: need e > 0");
  if (!(g.max_initial_overlap_ratio >= 0.0) || g.max_attempts < 1)
    throw std::invalid_argument("stone generation: max_initial_overlap_ratio >= 0 and max_attempts >= 1");
  const double longest = grading.points.back().sieve_m * (g.discs ? 1.0 : shape.elongation_max);
  if (g.width_m < longest || g.height_m < longest)
    throw std::invalid_argument("stone generation: the box " + std::to_string(g.width_m) + " m x " +
                                std::to_string(g.height_m) + " m cannot hold the longest stone (" +
                                std::to_string(longest) + " m)");
  std::mt19937_64 rng(g.seed);
  GeneratedStoneBed out;
  out.target_void_ratio = g.void_ratio;
  out.box_area_m2 = g.width_m * g.height_m;
  // Count: the N whose e(N) is closest to the target (header comment).
  double solid = 0.0, a_max = 0.0;
  for (;;) {
    const double d = grading.sample_by_number(rng);
    Stone st = g.discs ? disc_stone(d) : random_stone(rng, d, shape);
    const double solid_next = solid + st.area_m2;
    const double e_next = (out.box_area_m2 - solid_next) / solid_next;
    if (!out.stones.empty() && e_next <= g.void_ratio) {
      const double e_now = (out.box_area_m2 - solid) / solid;
      if (std::abs(e_now - g.void_ratio) <= std::abs(e_next - g.void_ratio)) break;
    }
    if (out.stones.size() >= 100000) throw std::invalid_argument("stone generation: more than 100000 stones");
    a_max = std::max(a_max, st.area_m2);
    out.stones.push_back(std::move(st));
    solid = solid_next;
    if (e_next <= g.void_ratio) break;
  }
  out.solid_area_m2 = solid;
  out.achieved_void_ratio = (out.box_area_m2 - solid) / solid;
  out.count_bound = out.box_area_m2 * a_max / (2.0 * solid * solid);
  std::sort(out.stones.begin(), out.stones.end(),
            [](const Stone& x, const Stone& y) { return x.area_m2 > y.area_m2; });

  scene.bodies.clear();
  scene.domain.xmin_m = 0.0;
  scene.domain.xmax_m = g.width_m;
  scene.domain.ymin_m = g.floor ? -g.floor_thickness_m : 0.0;
  scene.domain.ymax_m = g.height_m;
  std::vector<Vec2> pos;
  std::vector<double> theta;
  if (g.floor) add_floor(g.width_m, g.floor_thickness_m, 1, scene, pos, theta);
  const double rounding = g.discs ? 0.0 : shape.rounding_m;
  std::vector<std::vector<Vec2>> placed;
  std::vector<Vec2> centres;
  std::vector<double> reach, half_sieve;
  for (std::size_t k = 0; k < out.stones.size(); ++k) {
    const Stone& st = out.stones[k];
    Shape sh;
    if (st.ring.empty()) {
      sh.kind = ShapeKind::circle;
      sh.radius_m = st.radius_m;
    } else {
      sh.kind = ShapeKind::polygon;
      sh.vertices = st.ring;
      sh.radius_m = rounding;
    }
    Vec2 c;
    Body body = make_body({sh}, scene.material.density_kg_m3, c);
    body.user_id = static_cast<std::int64_t>(k + 1);
    const double r_k = body.bounding_radius_m + rounding;
    double best = std::numeric_limits<double>::infinity();
    Vec2 best_x;
    double best_th = 0.0;
    for (std::uint32_t attempt = 0; attempt < g.max_attempts; ++attempt) {
      const double th = st.ring.empty() ? 0.0 : uniform(rng, 0.0, 2.0 * kPi);
      // Extent of the rotated stone about its centroid, rounding included: the draw keeps it inside.
      double lo_x = -st.radius_m, hi_x = st.radius_m, lo_y = -st.radius_m, hi_y = st.radius_m;
      if (!st.ring.empty()) {
        lo_x = lo_y = std::numeric_limits<double>::infinity();
        hi_x = hi_y = -lo_x;
        const double cs = std::cos(th), sn = std::sin(th);
        for (const Vec2& v : st.ring) {
          const Vec2 w = rotate(v, cs, sn);
          lo_x = std::min(lo_x, w.x);
          hi_x = std::max(hi_x, w.x);
          lo_y = std::min(lo_y, w.y);
          hi_y = std::max(hi_y, w.y);
        }
        lo_x -= rounding;
        lo_y -= rounding;
        hi_x += rounding;
        hi_y += rounding;
      }
      const Vec2 x{uniform(rng, -lo_x, g.width_m - hi_x), uniform(rng, -lo_y, g.height_m - hi_y)};
      const std::vector<Vec2> outline = world_outline(body, x, th);
      double worst = 0.0;
      for (std::size_t j = 0; j < placed.size(); ++j) {
        if (norm(x - centres[j]) >= r_k + reach[j]) continue;
        const double depth = st.ring.empty()
                                 ? st.radius_m + 0.5 * out.stones[j].sieve_m - norm(x - centres[j])
                                 : penetration_depth(outline, placed[j], 2.0 * rounding);
        worst = std::max(worst, depth / std::min(0.5 * st.sieve_m, half_sieve[j]));
      }
      if (worst < best) {
        best = worst;
        best_x = x;
        best_th = th;
      }
      if (worst <= g.max_initial_overlap_ratio) break;
    }
    if (best > g.max_initial_overlap_ratio) {
      std::ostringstream m;
      m << "stone generation: void ratio " << g.void_ratio << " is too dense for random placement: stone "
        << k + 1 << " of " << out.stones.size() << " cannot be placed with a penetration of at most "
        << g.max_initial_overlap_ratio << " of half the smaller sieve size after " << g.max_attempts
        << " attempts (least " << best << ")";
      throw std::invalid_argument(m.str());
    }
    out.max_placement_overlap_ratio = std::max(out.max_placement_overlap_ratio, best);
    placed.push_back(world_outline(body, best_x, best_th));
    centres.push_back(best_x);
    reach.push_back(r_k);
    half_sieve.push_back(0.5 * st.sieve_m);
    pos.push_back(best_x);
    theta.push_back(best_th);
    scene.bodies.push_back(std::move(body));
  }
  state.resize(scene.bodies.size());
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    state.position()[3 * i] = pos[i].x;
    state.position()[3 * i + 1] = pos[i].y;
    state.position()[3 * i + 2] = theta[i];
  }
  return out;
}

double max_stone_penetration_ratio(const Scene& scene, const BodyStateArray& state) {
  return max_stone_overlap(scene, state, true);
}

double max_stone_core_penetration_ratio(const Scene& scene, const BodyStateArray& state, Vec2 period_m) {
  return max_stone_overlap(scene, state, false, period_m);
}

double max_stone_overlap(const Scene& scene, const BodyStateArray& state, bool with_rounding, Vec2 period_m) {
  const StateView v = state.view();
  struct Outline {
    std::vector<Vec2> ring;
    Vec2 centre;
    double reach_m = 0.0, rounding_m = 0.0, radius_m = 0.0;
  };
  std::vector<Outline> stones;
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    const Body& b = scene.bodies[i];
    if (b.fixed || b.shapes.size() != 1 || b.shapes[0].kind != ShapeKind::polygon) continue;
    Outline o;
    o.centre = v.x(i);
    o.ring = world_outline(b, o.centre, v.theta(i));
    o.rounding_m = b.shapes[0].radius_m;
    o.reach_m = b.bounding_radius_m + o.rounding_m;
    o.radius_m = characteristic_radius(b.shapes[0]);
    stones.push_back(std::move(o));
  }
  // The images of the second stone: itself, and one period away along each periodic direction.
  std::vector<Vec2> shifts;
  for (int kx = -1; kx <= 1; ++kx)
    for (int ky = -1; ky <= 1; ++ky)
      if ((kx == 0 || period_m.x > 0.0) && (ky == 0 || period_m.y > 0.0))
        shifts.push_back({kx * period_m.x, ky * period_m.y});
  double worst = 0.0;
  std::vector<Vec2> image;
  for (std::size_t i = 0; i < stones.size(); ++i)
    for (std::size_t j = i + 1; j < stones.size(); ++j) {
      const Outline& a = stones[i];
      const Outline& b = stones[j];
      for (const Vec2& shift : shifts) {
        if (norm(a.centre - (b.centre + shift)) >= a.reach_m + b.reach_m) continue;
        image = b.ring;
        for (Vec2& corner : image) corner += shift;
        const double depth =
            penetration_depth(a.ring, image, with_rounding ? a.rounding_m + b.rounding_m : 0.0);
        if (depth > 0.0) worst = std::max(worst, depth / std::min(a.radius_m, b.radius_m));
      }
    }
  return worst;
}

double core_solid_fraction(const Scene& scene, const BodyStateArray& state, double x0, double x1, double y0,
                           double y1, int nx, int ny) {
  struct Core {
    std::vector<Vec2> ring;  // empty: a circle
    Vec2 centre;
    double radius = 0.0;
    double lo_x, hi_x, lo_y, hi_y;
  };
  std::vector<Core> cores;
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    const Body& b = scene.bodies[i];
    if (b.fixed) continue;
    const Vec2 x{state.position()[3 * i], state.position()[3 * i + 1]};
    const double th = state.position()[3 * i + 2];
    Core c;
    const Shape& s = b.shapes.at(0);
    if (s.kind == ShapeKind::circle) {
      c.centre = x + rotate(s.p0, th);
      c.radius = s.radius_m;
      c.lo_x = c.centre.x - c.radius;
      c.hi_x = c.centre.x + c.radius;
      c.lo_y = c.centre.y - c.radius;
      c.hi_y = c.centre.y + c.radius;
    } else {
      c.ring = world_outline(b, x, th);
      c.lo_x = c.lo_y = std::numeric_limits<double>::infinity();
      c.hi_x = c.hi_y = -c.lo_x;
      for (const Vec2& v : c.ring) {
        c.lo_x = std::min(c.lo_x, v.x);
        c.hi_x = std::max(c.hi_x, v.x);
        c.lo_y = std::min(c.lo_y, v.y);
        c.hi_y = std::max(c.hi_y, v.y);
      }
    }
    cores.push_back(std::move(c));
  }
  std::size_t inside = 0;
  for (int iy = 0; iy < ny; ++iy) {
    const double y = y0 + (iy + 0.5) * (y1 - y0) / ny;
    for (int ix = 0; ix < nx; ++ix) {
      const Vec2 p{x0 + (ix + 0.5) * (x1 - x0) / nx, y};
      for (const Core& c : cores) {
        if (p.x < c.lo_x || p.x > c.hi_x || p.y < c.lo_y || p.y > c.hi_y) continue;
        bool in = true;
        if (c.ring.empty()) {
          in = norm2(p - c.centre) <= c.radius * c.radius;
        } else {
          for (std::size_t k = 0; k < c.ring.size() && in; ++k)
            in = cross(c.ring[(k + 1) % c.ring.size()] - c.ring[k], p - c.ring[k]) >= 0.0;
        }
        if (in) {
          ++inside;
          break;
        }
      }
    }
  }
  return static_cast<double>(inside) / (static_cast<double>(nx) * static_cast<double>(ny));
}

}  // namespace dem2d
