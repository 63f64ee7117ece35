// Generation mode with generate.shape = stone (generate_mode.cpp, ballast_stones.hpp generate_stone_bed).
//
// Physics held to:
//  - 2-D void ratio e = (A - S) / S of the domain box A and the stones' core polygon areas S
//    (docs/verification.md sec. 5), S from the shoelace formula A_k = 1/2 sum (x_i y_i+1 - x_i+1 y_i) (sec.
//    6) of the rings written to relaxed.bodies.csv. The count N is the one whose e(N) is closest to the
//    target, and e(N) - e(N + 1) = A a / (S (S + a)) for the next stone's area a, so
//      |e - target| <= A a_max / (2 S^2)
//    (ballast_stones.hpp), with S the kept solid area: exact when the kept count is the lower of the two
//    bracketing counts, to first order in a / S (about 1 / N) otherwise, and a_max taken over the kept
//    stones (the first stone not kept may be larger). The test recomputes this bound from the file's
//    polygons. With the default grading (22.4-63 mm) in a 0.32 m square box at e = 0.8 (seed 1: 45
//    stones, S = 0.056 m^2) the bound is 0.057 and |e - target| = 0.019: count granularity, not an error
//    of the generator.
//  - The relaxation (no gravity, damping ratio 0.3) keeps the box and the solid areas, so e is unchanged;
//    relaxed means every contact overlap and every outline penetration (separating axes) / the smaller
//    characteristic radius <= generate.max_overlap_ratio (0.005); placement penetrations stay within
//    generate.stone_placement_overlap = 0.1 of half the smaller sieve size.
//  - relaxed.bodies.csv loads as compute-mode input: convex polygons inside the domain, same count.
//  - Two thin rectangles (half-length l, half-width h) crossed like a plus sign, no vertex of either inside
//    the other: the smallest separating translation moves one along the other's length by l + h, plus both
//    roundings (closed form l + h + 2 r); the contact manifold (convex_manifold.hpp) sees the same depth,
//    where contacts through vertices alone saw nothing. The relaxed verdict keeps
//    max_stone_penetration_ratio as an independent check of the contacts.
//  - Bad stone keys and a target too dense for random placement (e = 0.3; placement jams near 0.6) exit 2
//    naming the key, with no output directory.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "ballast/ballast_stones.hpp"
#include "bodies_csv.hpp"
#include "config.hpp"
#include "generation/contact_overlaps.hpp"
#include "input_error.hpp"
#include "program_run.hpp"
#include "run.hpp"
#include "test_support.hpp"

namespace dem2d {
namespace {

namespace fs = std::filesystem;
using testing::ProgramRun;
using testing::run_dem2d;
using testing::slurp;

constexpr double kBox_m = 0.32;

// A small stone bed: default grading and shapes, 0.32 m box, no gravity, damped contacts.
std::string stone_ini(const std::string& extra = "") {
  return "[run]\nmode = generate\nseed = 1\noutput_every = 100\nprogress = off\n"
         "[domain]\nxmin = 0\nxmax = 0.32\nymin = 0\nymax = 0.32\n"
         "[gravity]\nx = 0\ny = 0\n"
         "[material]\ndensity = 2650\nnormal_stiffness = 1e8\nshear_stiffness = 5e7\n"
         "normal_damping_ratio = 0.3\nshear_damping_ratio = 0.3\nfriction_angle = 30\n"
         "[generate]\nshape = stone\nrelax_steps = 10000\nsnapshots = 0,1000,10000\n" +
         extra;
}

fs::path temp_dir(const std::string& name) { return testing::temp_dir("dem2d_test_stone_generation", name); }

std::map<std::string, std::string> summary_of(const fs::path& file) {
  std::map<std::string, std::string> m;
  std::istringstream in(slurp(file));
  for (std::string line; std::getline(in, line);) {
    const auto eq = line.find(" = ");
    if (eq != std::string::npos) m[line.substr(0, eq)] = line.substr(eq + 3);
  }
  return m;
}

double shoelace_area_m2(const std::vector<Vec2>& ring) {
  double twice = 0.0;
  for (std::size_t i = 0; i < ring.size(); ++i) twice += cross(ring[i], ring[(i + 1) % ring.size()]);
  return 0.5 * std::abs(twice);
}

TEST(StoneGeneration, ReachesTheTargetRelaxesAndLoadsAsComputeInput) {
  const fs::path dir = temp_dir("bed");
  const fs::path out = dir / "out";
  const ProgramRun run = run_dem2d(stone_ini(), "--run.output=" + out.string(), dir);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("target void ratio 0.8"), std::string::npos) << run.output;  // the stone default
  for (const char* f : {"initial.bodies.csv", "snapshot_0.bodies.csv", "snapshot_1000.bodies.csv",
                        "snapshot_10000.bodies.csv", "history.csv", "state.csv", "bodies.csv",
                        "generation.csv", "relaxed.bodies.csv", "generation_summary.txt"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto summary = summary_of(out / "generation_summary.txt");
  EXPECT_EQ(summary.at("shape"), "stone");
  const double target = std::stod(summary.at("target_void_ratio"));
  const double achieved = std::stod(summary.at("achieved_void_ratio"));
  EXPECT_DOUBLE_EQ(target, kDefaultStoneVoidRatio);

  // The relaxed file loads as compute-mode input (inside the domain, no deep overlap) with every stone.
  const RunConfig c = parse_config_text(
      "[run]\nsteps = 10\ndt = 1e-6\n[bodies]\nfile = " + (out / "relaxed.bodies.csv").string() +
      "\n[domain]\nxmax = 0.32\nymax = 0.32\n[gravity]\ny = 0\n");
  const PreparedRun p = prepare_compute_run(c);
  ASSERT_EQ(std::to_string(p.scene.bodies.size()), summary.at("stones"));
  // e from the file's polygons, and the count-granularity bound A a_max / (2 S^2).
  double solid = 0.0, a_max = 0.0;
  for (const Body& b : p.scene.bodies) {
    ASSERT_EQ(b.shapes.size(), 1u);
    ASSERT_EQ(b.shapes[0].kind, ShapeKind::polygon);
    EXPECT_GE(b.shapes[0].vertices.size(), 5u);
    EXPECT_LE(b.shapes[0].vertices.size(), 8u);
    const double a = shoelace_area_m2(b.shapes[0].vertices);
    solid += a;
    a_max = std::max(a_max, a);
  }
  const double box = kBox_m * kBox_m;
  const double e_file = (box - solid) / solid;
  const double bound = box * a_max / (2.0 * solid * solid);
  EXPECT_NEAR(e_file, achieved, 1e-8 * achieved);  // the summary's e is the file's
  EXPECT_LE(std::abs(achieved - target), bound) << "bound " << bound;
  EXPECT_NEAR(std::stod(summary.at("count_bound")), bound, 1e-6 * bound);
  // Relaxed, and the message agrees with the summary.
  EXPECT_EQ(summary.at("relaxed"), "true") << run.output;
  EXPECT_LE(std::stod(summary.at("max_overlap_ratio")), 0.005);
  EXPECT_LE(std::stod(summary.at("max_penetration_ratio")), 0.005);  // no stone passed into another
  EXPECT_LE(std::stod(summary.at("placement_overlap_ratio")), 0.1);  // generate.stone_placement_overlap
  EXPECT_NE(run.output.find("relaxed: max overlap/radius"), std::string::npos) << run.output;
  fs::remove_all(dir);
}

TEST(StoneGeneration, CrossedStonesAreSeenByTheirOutlinesAndTheirContacts) {
  const double half_length_m = 0.05, half_width_m = 0.01, rounding_m = 0.5e-3;
  testing::SceneBuilder sb;
  sb.scene.domain = {};
  sb.scene.domain.xmin_m = -1.0;
  sb.scene.domain.ymin_m = -1.0;
  sb.scene.gravity_m_s2 = {0.0, 0.0};
  for (bool along_x : {true, false}) {
    const double hx = along_x ? half_length_m : half_width_m, hy = along_x ? half_width_m : half_length_m;
    Shape s;
    s.kind = ShapeKind::polygon;
    s.vertices = {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}};
    s.radius_m = rounding_m;
    sb.add({s});
  }
  const Scene& scene = sb.finalize();
  const BodyStateArray state = sb.state();
  const double r_char = std::sqrt(4.0 * half_length_m * half_width_m / 3.14159265358979323846);
  const double expected = (half_length_m + half_width_m + 2.0 * rounding_m) / r_char;
  EXPECT_NEAR(max_stone_penetration_ratio(scene, state), expected, 1e-12);
  EXPECT_NEAR(contact_overlaps(scene, state).max_ratio, expected, 1e-12);
}

// Two squares of side 2h = 40 mm (rounding 0.5 mm) near the two sides of a cell periodic in x with
// L = 1 m, at the same height: A spans x in [-0.01, 0.03] m, B in [0.965, 1.005] m, so B's image one period
// to the left spans [-0.035, 0.005] m and the cores overlap by 15 mm along x (40 mm along y): the
// separating-axis depth is 0.015 m, over the equal-area radius sqrt(4 h^2 / pi). Without the period the
// two are 0.935 m apart and nothing overlaps. Exact arithmetic but for the rounding of the sums: 1e-12.
TEST(StoneGeneration, CoresCrossingAPeriodicSideAreSeenThroughTheImage) {
  const double h = 0.02, length_m = 1.0;
  testing::SceneBuilder sb;
  sb.scene.gravity_m_s2 = {0.0, 0.0};
  const auto square = [&](double cx) {
    return std::vector<Vec2>{{cx - h, -h}, {cx + h, -h}, {cx + h, h}, {cx - h, h}};
  };
  sb.polygon(square(0.01));
  sb.polygon(square(0.985));
  const Scene& scene = sb.finalize();
  const BodyStateArray state = sb.state();
  const double r_char = std::sqrt(4.0 * h * h / 3.14159265358979323846);
  EXPECT_EQ(max_stone_core_penetration_ratio(scene, state), 0.0);
  EXPECT_NEAR(max_stone_core_penetration_ratio(scene, state, {length_m, 0.0}), 0.015 / r_char, 1e-12);
  EXPECT_EQ(max_stone_core_penetration_ratio(scene, state, {0.0, length_m}), 0.0);  // y is not the way
}

TEST(StoneGeneration, DefaultVoidRatioDependsOnTheShape) {
  EXPECT_DOUBLE_EQ(parse_config_text(stone_ini()).generate.void_ratio, kDefaultStoneVoidRatio);
  EXPECT_DOUBLE_EQ(parse_config_text(stone_ini("void_ratio = 0.9\n")).generate.void_ratio, 0.9);
  const RunConfig discs = parse_config_text("[run]\nmode = generate\n[generate]\nrmin = 0.01\nrmax = 0.02\n");
  EXPECT_EQ(discs.generate.shape, "disc");
  EXPECT_DOUBLE_EQ(discs.generate.void_ratio, 0.2);
  const RunConfig g = parse_config_text(stone_ini("grading = 10:0, 20:100\n"));
  ASSERT_EQ(g.generate.grading.size(), 2u);
  EXPECT_DOUBLE_EQ(g.generate.grading[1].sieve_mm, 20.0);
  EXPECT_DOUBLE_EQ(g.generate.grading[1].percent_passing, 100.0);
}

TEST(StoneGeneration, BadStoneKeysAndUnreachableTargetsExitTwo) {
  // Command-line overrides (they win over the INI file's keys), shell-quoted.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--generate.shape=cube", "generate.shape = cube"},
      {"'--generate.grading=22.4:0, 31.5, 63:100'", "generate.grading"},
      {"'--generate.grading=22.4:0, 63:90'", "generate.grading"},
      {"'--generate.grading=40:0, 31.5:50, 63:100'", "generate.grading"},
      {"--generate.vertices_min=2", "generate.vertices_min = 2"},
      {"--generate.vertices_max=4", "generate.vertices_max = 4"},
      {"--generate.elongation_min=2", "generate.elongation_max = 1.8"},
      {"--generate.angularity_max=0.7", "generate.angularity_max = 0.7"},
      {"--generate.stone_rounding=0.01", "generate.stone_rounding = 0.01"},
      {"--generate.void_ratio=-1", "generate.void_ratio = -1"},
      {"--generate.stone_placement_overlap=1", "generate.stone_placement_overlap = 1"},
      {"--generate.void_ratio=0.3", "too dense for random placement"},
  };
  int k = 0;
  for (const auto& [extra, words] : cases) {
    const fs::path dir = temp_dir("refuse" + std::to_string(k++));
    const fs::path out = dir / "out";
    const ProgramRun r = run_dem2d(stone_ini(), "--run.output=" + out.string() + " " + extra, dir);
    EXPECT_EQ(r.exit_code, 2) << extra << r.output;
    EXPECT_NE(r.output.find(words), std::string::npos) << extra << r.output;
    EXPECT_FALSE(fs::exists(out)) << "output created for " << extra;
    fs::remove_all(dir);
  }
}

}  // namespace
}  // namespace dem2d
