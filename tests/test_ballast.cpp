// Ballast stones, their grading and the reduced ballast study (issue 8; src/ballast_stones.hpp,
// studies/ballast_study.cpp).
//
// Closed forms the stones are held to:
//   polygon mass properties (shoelace; Bourke 1988), computed here independently of the library:
//     A = 1/2 sum c_i,  c_i = x_i y_i+1 - x_i+1 y_i,
//     C = 1/(6A) sum (v_i + v_i+1) c_i,
//     I_origin = rho/12 sum c_i (x_i^2 + x_i x_i+1 + x_i+1^2 + y_i^2 + y_i y_i+1 + y_i+1^2),
//     I_centroid = I_origin - rho A |C|^2;
//   and the body the library builds from a stone (make_body) must carry the same mass and inertia as
//   polygon_mass_properties of the stone's own ring, to 1e-12 relative.
//   Shape: convex, counter-clockwise, 5-8 vertices, elongation L / w in the set range, smallest caliper
//   width = the drawn sieve size; the calipers of a 2 x 1 rectangle are w = 1, L = 2.
// Grading: the percent passing BY MASS of a sample of n = 2000 stones at sieve d is a weighted binomial
//   proportion; its standard error is sqrt(p (1 - p) / n_eff) with Kish's effective size
//   n_eff = (sum m)^2 / sum m^2 (the binomial error of a weighted proportion). Every sieve of the curve and
//   the midpoints between them (where the sampler follows the curve's linear interpolation exactly) must
//   lie within 4 standard errors.
// Study: dem2d-study ballast --quick runs, its energy ledger closes within 1e-3 of the energy turnover
//   (whole loading runs, and each of its 3 cycles against the cycle's own turnover), and the settlement at
//   peak load exceeds that at half load (> 0), for angular stones and discs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "ballast_stones.hpp"
#include "mass_properties.hpp"
#include "scene.hpp"

namespace {

namespace fs = std::filesystem;
using namespace dem2d;

struct Shoelace {
  double area = 0.0;
  Vec2 centroid;
  double inertia_centroid = 0.0;  // per unit density
};

Shoelace shoelace(const std::vector<Vec2>& v) {
  Shoelace s;
  double io = 0.0;
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = v[i], b = v[(i + 1) % n];
    const double c = a.x * b.y - b.x * a.y;
    s.area += 0.5 * c;
    s.centroid += c * (a + b);
    io += c * (a.x * a.x + a.x * b.x + b.x * b.x + a.y * a.y + a.y * b.y + b.y * b.y) / 12.0;
  }
  s.centroid = (1.0 / (6.0 * s.area)) * s.centroid;
  s.inertia_centroid = io - s.area * norm2(s.centroid);
  return s;
}

TEST(BallastStones, CalipersOfARectangle) {
  const Caliper c = minimum_caliper({{0, 0}, {2, 0}, {2, 1}, {0, 1}});
  EXPECT_NEAR(c.width_m, 1.0, 1e-14);
  EXPECT_NEAR(c.length_m, 2.0, 1e-14);
  EXPECT_TRUE(is_convex_ccw({{0, 0}, {2, 0}, {2, 1}, {0, 1}}));
  EXPECT_FALSE(is_convex_ccw({{0, 0}, {0, 1}, {2, 1}, {2, 0}}));
}

TEST(BallastStones, ShapesAndMassPropertiesFollowTheClosedForms) {
  StoneShapeSettings settings;
  const Grading grading = default_ballast_grading();
  std::mt19937_64 rng(7);
  const double density = 2650.0;
  std::map<std::size_t, int> vertex_counts;
  for (int k = 0; k < 300; ++k) {
    SCOPED_TRACE(k);
    const double d = grading.sample_by_number(rng);
    const Stone stone = random_stone(rng, d, settings);
    ASSERT_GE(stone.ring.size(), 5u);
    ASSERT_LE(stone.ring.size(), 8u);
    ++vertex_counts[stone.ring.size()];
    EXPECT_TRUE(is_convex_ccw(stone.ring));
    const Caliper c = minimum_caliper(stone.ring);
    EXPECT_NEAR(c.width_m, d, 1e-12 * d);
    EXPECT_GE(c.elongation(), settings.elongation_min - 1e-12);
    EXPECT_LE(c.elongation(), settings.elongation_max + 1e-12);

    const Shoelace ref = shoelace(stone.ring);
    const MassProperties mp = polygon_mass_properties(stone.ring, density);
    EXPECT_NEAR(mp.area_m2, ref.area, 1e-12 * ref.area);
    EXPECT_NEAR(stone.area_m2, ref.area, 1e-12 * ref.area);
    EXPECT_NEAR(mp.mass_kg, density * ref.area, 1e-12 * density * ref.area);
    EXPECT_NEAR(mp.inertia_kg_m2, density * ref.inertia_centroid, 1e-10 * density * ref.inertia_centroid);
    EXPECT_NEAR(norm(ref.centroid), 0.0, 1e-12 * d);  // stones are centred on their centroid

    Shape shape;
    shape.kind = ShapeKind::polygon;
    shape.vertices = stone.ring;
    shape.radius_m = settings.rounding_m;
    Vec2 centroid;
    const Body body = make_body({shape}, density, centroid);
    EXPECT_NEAR(body.mass_kg, mp.mass_kg, 1e-12 * mp.mass_kg);
    EXPECT_NEAR(body.inertia_kg_m2, mp.inertia_kg_m2, 1e-12 * mp.inertia_kg_m2);
  }
  // Every vertex count of the range occurs.
  for (std::size_t n = 5; n <= 8; ++n) EXPECT_GT(vertex_counts[n], 0) << n << " vertices";
}

TEST(BallastStones, GradingOfASampleMatchesTheCurve) {
  const Grading grading = default_ballast_grading();
  StoneShapeSettings settings;
  for (bool discs : {false, true}) {
    SCOPED_TRACE(discs ? "discs" : "angular stones");
    std::mt19937_64 rng(discs ? 11 : 12);
    std::vector<Stone> sample;
    for (int k = 0; k < 2000; ++k) {
      const double d = grading.sample_by_number(rng);
      sample.push_back(discs ? disc_stone(d) : random_stone(rng, d, settings));
    }
    const double n_eff = effective_sample_size(sample);
    EXPECT_GT(n_eff, 1000.0);
    std::vector<double> sieves;
    for (std::size_t i = 0; i < grading.points.size(); ++i) {
      sieves.push_back(grading.points[i].sieve_m);
      if (i + 1 < grading.points.size())
        sieves.push_back(0.5 * (grading.points[i].sieve_m + grading.points[i + 1].sieve_m));
    }
    for (double d : sieves) {
      const double p = grading.percent_passing(d) / 100.0;
      const double se = 100.0 * std::sqrt(p * (1.0 - p) / n_eff);
      EXPECT_NEAR(sample_percent_passing(sample, d), 100.0 * p, 4.0 * se) << "sieve " << d * 1e3 << " mm";
    }
  }
}

TEST(BallastStones, BadGradingIsRefusedWithTheOffendingPair) {
  Grading g;
  g.points = {{0.0224, 0.0}, {0.020, 50.0}, {0.063, 100.0}};
  try {
    g.check();
    FAIL() << "accepted decreasing sieves";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("20 mm"), std::string::npos) << e.what();
  }
  g.points = {{0.0224, 5.0}, {0.063, 100.0}};
  EXPECT_THROW(g.check(), std::invalid_argument);
  EXPECT_NO_THROW(default_ballast_grading().check());
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(BallastStudy, QuickRunClosesTheLedgerAndSettlesWithLoad) {
  const fs::path out = fs::temp_directory_path() / ("dem2d_test_ballast_" + std::to_string(::getpid()));
  const fs::path log =
      fs::temp_directory_path() / ("dem2d_test_ballast_" + std::to_string(::getpid()) + ".log");
  fs::remove_all(out);
  const std::string cmd = std::string(DEM2D_BINARY_DIR) + "/bin/dem2d-study ballast --quick --output " +
                          out.string() + " > " + log.string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(log);
  std::map<std::string, double> r;
  std::string flag;
  {
    std::istringstream in(slurp(out / "results.txt"));
    for (std::string line; std::getline(in, line);) {
      const auto eq = line.find(" = ");
      if (eq == std::string::npos) continue;
      const std::string key = line.substr(0, eq), value = line.substr(eq + 3);
      if (key == "settlement_grows_with_load")
        flag = value;
      else
        r[key] = std::stod(value);
    }
  }
  EXPECT_LT(r.at("closure_ratio_max"), 1e-3);        // whole loading runs
  EXPECT_LT(r.at("cycle_closure_ratio_max"), 1e-3);  // every cycle of the reduced run
  EXPECT_EQ(flag, "true");
  for (const char* bed : {"angular", "discs"}) {
    SCOPED_TRACE(bed);
    const std::string b = bed;
    EXPECT_GT(r.at(b + ".settlement_at_half_m"), 0.0);
    EXPECT_GT(r.at(b + ".settlement_at_max_m"), r.at(b + ".settlement_at_half_m"));
    EXPECT_GT(r.at(b + ".cyclic.work_j"), 0.0);
    EXPECT_GT(r.at(b + ".cyclic.slip_j"), 0.0);
  }
  const std::string summary = slurp(out / "summary.md");
  EXPECT_NE(summary.find("| cyclic: slip dissipation (J/m) |"), std::string::npos);
  for (const char* png : {"bed.png", "force_chains.png", "settlement_load.png", "permanent_settlement.png",
                          "energy_cycles.png", "fabric_rose.png", "grading.png"}) {
    const std::string bytes = slurp(out / png);
    ASSERT_GT(bytes.size(), 5000u) << png;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
  }
  fs::remove_all(out);
  fs::remove(log);
}

}  // namespace
