// Railway ballast: angular stones, their grading, and a ballast bed in a box.
//
// Stone shape. A stone is a random convex polygon of 5 to 8 vertices, built at unit scale:
//   1. n vertices at sorted random angles phi_k on an ellipse of semi-axes (a, b) with a / b = the
//      target elongation, each pushed out radially by (1 + angularity u_k), u_k uniform in [-1, 1];
//   2. the convex hull of these points (Andrew's monotone chain), counter-clockwise;
//   3. the minimum caliper width w (rotating calipers: for a convex polygon it is attained with one
//      edge on a caliper, so w = min over edges of the largest vertex distance to that edge's line)
//      and the length L, the extent along that edge; elongation = L / w;
//   4. redrawn until the hull has 5..8 vertices and L / w lies in [elongation_min, elongation_max];
//   5. scaled so that w = the stone's sieve size and centred on its centroid.
// The sieve size of a stone is its smallest caliper width: a 2-D stone passes a square mesh of
// opening d when it fits through a slot of width d, whatever its length.
//
// Grading: generation/grading.hpp (sieve sizes drawn by number so that the mass passing follows the
// curve; the default 31.5/63 mm envelope).
//
// Bed. Stones (or discs of diameter = sieve size, for the comparison) are drawn until their solid area
// reaches width * depth / (1 + e) for a target settled 2-D void ratio e, then placed one by one at
// random positions and orientations, non-overlapping (separating-axis test on the convex outlines,
// with a gap), in a loose region above a fixed frictional floor (a fixed segment body); the loose
// region grows when a stone cannot be placed. Deposition under gravity (the study) then settles them.
// Crib ballast (add_crib_stones) is placed the same way beside the sleeper, clear of every body.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "generation/grading.hpp"
#include "model/scene.hpp"
#include "model/state_layout.hpp"
#include "model/vec2.hpp"

namespace dem2d {

struct StoneShapeSettings {
  int vertices_min = 5;
  int vertices_max = 8;
  double elongation_min = 1.2;  // L / w (length over smallest caliper width)
  double elongation_max = 1.8;
  double angularity_min = 0.05;  // radial jitter amplitude (fraction of the ellipse radius)
  double angularity_max = 0.25;
  double rounding_m = 0.5e-3;  // contact rounding radius of the polygon
  std::uint32_t max_attempts = 10000;

  void check() const;  // throws std::invalid_argument
};

struct Caliper {
  double width_m = 0.0;   // smallest caliper width
  double length_m = 0.0;  // extent perpendicular to it
  double elongation() const { return width_m > 0.0 ? length_m / width_m : 0.0; }
};

// Convex hull, counter-clockwise, collinear points dropped (Andrew's monotone chain).
std::vector<Vec2> convex_hull(std::vector<Vec2> points);
// Of a convex counter-clockwise ring.
Caliper minimum_caliper(const std::vector<Vec2>& ring);
bool is_convex_ccw(const std::vector<Vec2>& ring);

struct Stone {
  std::vector<Vec2> ring;  // m, counter-clockwise, centroid at the origin (empty: a disc)
  double radius_m = 0.0;   // disc radius (discs), 0 for polygons
  double sieve_m = 0.0;    // smallest caliper width (disc: diameter)
  double elongation = 1.0;
  double angularity = 0.0;
  double area_m2 = 0.0;
};

// A stone of sieve size d (header comment, steps 1-5). Throws std::runtime_error after max_attempts.
Stone random_stone(std::mt19937_64& rng, double sieve_m, const StoneShapeSettings& settings);
Stone disc_stone(double sieve_m);

// Percent passing BY MASS (area times one density) of a sample at sieve d.
double sample_percent_passing(const std::vector<Stone>& stones, double sieve_m);
// Kish's effective sample size (sum w)^2 / sum w^2 of the mass weights, for the sampling error of a
// mass fraction: SE = sqrt(p (1 - p) / n_eff).
double effective_sample_size(const std::vector<Stone>& stones);

struct BallastBedSettings {
  double width_m = 0.65;             // crib to crib
  double depth_m = 0.35;             // settled depth aimed at
  double settled_void_ratio = 0.25;  // 2-D e used to size the sample
  double floor_thickness_m = 0.02;   // capsule thickness of the fixed floor segment
  // Fixed segments the floor is cut into, end to end: a periodic direction refuses a body as long as the
  // period (scene.hpp, check_periodic_cell), so a bed periodic in x needs pieces no longer than its stones.
  int floor_pieces = 1;
  double placement_fraction = 0.40;  // solid fraction of the loose region stones are placed in
  double placement_gap_m = 1.0e-3;   // minimum gap between placed outlines
  double domain_height_m = 1.5;      // top wall above the floor
  bool discs = false;                // disc-only ballast on the same grading
  std::uint64_t seed = 1;
};

// The scene (the floor's pieces, bodies 0 .. floor_pieces - 1, then the stones) and its state at rest. The
// domain spans x in [0, width], y in [-floor_thickness, domain_height]; the floor's top surface is y = 0.
// material must be set in `scene` by the caller (density, stiffness, ...). Stones get user ids 1..N, the
// floor's pieces 0, -1, -2, ...
struct BallastBed {
  std::vector<Stone> stones;
  double loose_top_m = 0.0;  // top of the region the stones were placed in
};
BallastBed build_ballast_bed(const Grading& grading, const StoneShapeSettings& shape,
                             const BallastBedSettings& settings, Scene& scene, BodyStateArray& state);

// Crib ballast: stones drawn from the grading (or discs, per settings.discs) up to solid_area_m2, placed at
// random in [x0, x1] x [y0, ...] (a loose region of settings.placement_fraction, grown when full) clear of
// every body of the scene at `state` and of the outlines in `avoid` (e.g. the sleeper about to be added).
// Appends the bodies (user id = index) and their state at rest; returns how many.
std::size_t add_crib_stones(const Grading& grading, const StoneShapeSettings& shape,
                            const BallastBedSettings& settings, double x0_m, double x1_m, double y0_m,
                            double solid_area_m2, const std::vector<std::vector<Vec2>>& avoid,
                            std::uint64_t seed, Scene& scene, BodyStateArray& state);

// Generation to a target void ratio: the disc generator of generator.hpp (Kim et al. sec. 3) extended to
// stones. Stones are drawn from the grading (by number, as above) one by one; the solid area S(N) of the
// first N grows with N and the 2-D void ratio of the box of area A = width * height,
//   e(N) = (A - S(N)) / S(N)    (docs/verification.md sec. 5; S = the stones' core polygon areas),
// falls with N; the N whose e(N) is closest to the target is kept, so |e - target| <= A a_max / (2 S^2)
// for the largest stone area a_max. The stones (largest first) are then placed at random positions and
// orientations wholly inside the box (outline plus rounding within [0, width] x [0, height] above the
// floor's top y = 0), a draw being rejected while its penetration depth into any placed stone exceeds
// max_initial_overlap_ratio of half the smaller sieve size (separating-axis depth of the two convex
// outlines inflated by their rounding; for discs r_a + r_b - d). After max_attempts draws the least
// overlapped one is kept; when even that exceeds the bound, generation fails with a message naming the
// stone. The overlaps left are removed by relaxation without gravity in the closed box (the caller runs
// it; domain walls on all four sides, the top one at y = height), which leaves e unchanged: the box and
// the solid area are fixed, so the relaxed bed has the void ratio reached at placement once its cores no
// longer overlap.
struct StoneGenerationSettings {
  double width_m = 0.65;                   // box x in [0, width]
  double height_m = 0.35;                  // box y in [0, height] above the floor
  double void_ratio = 0.6;                 // target 2-D e
  double max_initial_overlap_ratio = 0.3;  // penetration / (half the smaller sieve size), at placement
  std::uint32_t max_attempts = 3000;       // position draws per stone
  double floor_thickness_m = 0.02;         // capsule thickness of the fixed floor segment
  bool floor = true;                       // false: no floor body, the domain's bottom wall at y = 0
  bool discs = false;                      // discs of diameter = sieve size
  std::uint64_t seed = 1;
};

struct GeneratedStoneBed {
  std::vector<Stone> stones;  // in body order (body k + 1 is stone k; body k without the floor)
  double target_void_ratio = 0.0;
  double achieved_void_ratio = 0.0;  // e(N) of the kept count
  double box_area_m2 = 0.0;
  double solid_area_m2 = 0.0;
  double count_bound = 0.0;                  // A a_max / (2 S^2): the bound on |achieved - target|
  double max_placement_overlap_ratio = 0.0;  // the largest penetration ratio accepted at placement
};

// The scene (floor body 0, then the stones, user ids 1..N; domain [0, width] x [-floor_thickness,
// height]; with floor = false the stones alone in the domain [0, width] x [0, height], the generation
// mode's closed box) and its state at rest. material must be set in `scene` by the caller. Throws
// std::invalid_argument for a target that cannot be reached (e <= 0, fewer than one stone, a box
// narrower than a stone, or too dense for random placement).
GeneratedStoneBed generate_stone_bed(const Grading& grading, const StoneShapeSettings& shape,
                                     const StoneGenerationSettings& settings, Scene& scene,
                                     BodyStateArray& state);

// Fraction of the box [x0, x1] x [y0, y1] covered by the free bodies' cores (polygon rings without the
// rounding; circles), sampled at the centres of an nx x ny grid; overlapping cores count once. The
// measured void ratio is (1 - phi) / phi.
double core_solid_fraction(const Scene& scene, const BodyStateArray& state, double x0_m, double x1_m,
                           double y0_m, double y1_m, int nx, int ny);

// Largest penetration of any two free single-polygon bodies (stones), over the smaller characteristic
// radius sqrt(A / pi): the separating-axis depth (the smallest separating translation) of their world
// outlines inflated by their rounding radii, as at placement. Exact for convex outlines, so it also sees
// cores that cross with no vertex inside the other. Computed apart from the contacts (all pairs, its own
// projections), it checks them: the contact manifold (convex_manifold.hpp) reports the same depth; 0 when
// no two stones overlap.
double max_stone_penetration_ratio(const Scene& scene, const BodyStateArray& state);
// The same for the cores alone (the rings without their rounding): > 0 when two stones' cores overlap,
// which the ballast's contacts (overlaps well below the roundings' sum) never reach; 0 otherwise.
// period_m: a periodic cell's lengths along x and y (0: not periodic that way); each pair is then also
// taken with the second stone's images one period away, as its contacts see them.
double max_stone_core_penetration_ratio(const Scene& scene, const BodyStateArray& state, Vec2 period_m = {});
// Both: with_rounding inflates the outlines by their rounding radii.
double max_stone_overlap(const Scene& scene, const BodyStateArray& state, bool with_rounding,
                         Vec2 period_m = {});

// Adds a free rectangular sleeper (polygon) of the given size and mass per metre, centred at x_mid,
// its base at y_base (of the core ring; the rounding radius adds below), its contact rounding radius
// rounding_m; returns its body index. Scene::finalize() must be called afterwards.
std::size_t add_sleeper(Scene& scene, BodyStateArray& state, double width_m, double height_m,
                        double mass_kg_m, double x_mid_m, double y_base_m, double rounding_m);

// Highest point of the free bodies whose outline overlaps [x0, x1] in x (world frame), or 0 if none.
double bed_surface_under(const Scene& scene, const BodyStateArray& state, double x0_m, double x1_m);

// World-frame outline of a body's first shape (polygon ring, or a 24-gon for a circle / capsule).
std::vector<Vec2> world_outline(const Body& body, Vec2 position_m, double theta_rad);

}  // namespace dem2d
