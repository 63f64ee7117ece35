// The polygon contact manifold (src/detection/convex_manifold.hpp) in motion: continuity while the cores are
// apart, stones driven into each other or pressed together, the ledger across its transitions, and the
// shear history of a corner that changes slots.
//
// Physics held to:
//  - Continuity. While the cores are apart every manifold point is a point-to-line or point-to-point
//    distance of the cores (overlap 1-Lipschitz in the motion of the vertices, times at most
//    1 / cos(angle) for a clipped point sliding along an inclined incident edge), its push (direction and
//    scale of its force) turns by at most h / d for a core distance d (a clipped point's push steps from
//    n to m where an end of its incident edge crosses a slab plane: one of the jumps counted below), and
//    its weight moves by at most (3/4) dL / L0 (convex_manifold.hpp). So the
//    manifold's force per unit stiffness, F = sum over points in contact of w push delta, moves by at most
//    K h per step, h the largest displacement of a vertex: with overlaps below 1 mm, d >= 0.1 mm,
//    L0 = 1 mm, incident edges within 70 degrees of the face, K < 25; K = 50 is held. A jump (a point
//    appearing or vanishing in contact, a normal flipping) is of the order of the overlap, 5e-4 m, against
//    K h = 2e-4 m here. The two-point manifold's known jumps (convex_manifold.hpp, three touchings) are
//    counted and held to at most 1 in 100,000 steps.
//  - Impacts. Two stones approach at relative speed v with no spin and no damping. The springs can store at
//    most the relative kinetic energy m* v^2 / 2 (friction only takes energy away; the sharing force is
//    conservative), and one point of weight w >= 1/2 stores w kn delta^2 / 2, so every overlap stays below
//    delta_max = v sqrt(2 m* / kn). With the ballast's stones (30 and 45 mm, 2650 kg/m^3, kn = 1e8 N/m,
//    rounding 0.5 mm each) and v = 2 m/s, delta_max is below rA + rB = 1 mm, so the cores never touch: the
//    cores' separation (separating axes over both rings, computed here by brute force) stays > 0 at every
//    step, whatever the angle, corner first or edge across edge. Afterwards the stones are apart (no
//    contact for the approach time, within 30 approach times), and the ledger closes to the
//    central-difference scheme's own error, about kn (v dt)^2 / 12 per contact onset or separation
//    (energy_ledger.hpp), four such events for two points.
//  - Pressing. A stone pressed onto a fixed one by P = 10 times the largest contact force of the ballast
//    study (kPressed_n) comes to rest held by its contact: the normal forces carry P plus its weight
//    (equilibrium to 1e-3, the damped rest's residual), it stays on its side, and the contact's deepest
//    overlap reaches the cores (P / (2 kn) = 2.5 mm > rA + rB = 1 mm on a face, twice that on a corner)
//    without the cores passing through: their penetration stays below that overlap.
//  - Ledger across transitions. Frictionless, a conservative contact's stored energy E_s changes along a
//    path by minus the work W of its forces (docs/verification.md sec. 4 without dissipation). A square
//    moved off a fixed block's corner passes its face contact into a corner contact (the shared stiffness
//    and its conservative force); a square held with its core 1 mm inside an equal one, moved across it,
//    sees the reference face switch between the two (the deepest overlap continuous, convex_manifold.hpp
//    step 5). Both paths hold |E_s(end) - E_s(start) + W| to 1e-4 of E_s (W by the trapezoid over 1 um
//    steps, whose own error is ~1e-8 of it).
//  - A potential's gradient. Frictionless, the manifold's forces are those of the stored energy
//    E_s(q) = sum over points of w kn delta^2 / 2 (weights and sharing included): the pass's generalized
//    force on B is -dE_s/dq_B for its x, y and rotation. Held at random placements of ballast stones whose
//    two points share the stiffness (a corner near a face's end, the clipped points' regime), against
//    central differences of E_s (step 1e-9 m; their error ~1e-10 of the force), to 1e-6 of the force.
//    Round a closed path near a face's end (a corner and a clipped point sharing) the forces do no work.
//  - Hand-over. A corner on a face whose incident edge turns from one of its sides to the other moves from
//    one slot to the other; its shear spring (ks u_s) must move with it: the shear force after the turn is
//    the one before plus ks times the increment of that step.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "ballast/ballast_stones.hpp"
#include "contact/critical_time_step.hpp"
#include "contact/force_evaluation.hpp"
#include "detection/convex_manifold.hpp"
#include "detection/narrow_phase.hpp"
#include "test_support.hpp"

namespace dem2d {
namespace {

// The ballast study's largest contact force per metre, 49.6 kN/m in its disc bed (30.1 kN/m among the
// stones; studies/ballast/README.md), rounded up, and ten times it.
constexpr double kBallastMaxContact_n = 5.0e4;
constexpr double kPressed_n = 10.0 * kBallastMaxContact_n;

std::vector<Vec2> placed_ring(const std::vector<Vec2>& ring, Vec2 at, double theta) {
  std::vector<Vec2> out;
  for (const Vec2& v : ring) out.push_back(at + rotate(v, theta));
  return out;
}

// The largest, over p's edge normals, of the gap between the projections of two convex counter-clockwise
// rings, by brute force; core_separation takes both rings' edges (separating axes: > 0 apart, <= 0
// overlapping).
double core_separation_of_edges(const std::vector<Vec2>& p, const std::vector<Vec2>& q) {
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2 e = p[(i + 1) % p.size()] - p[i];
    const Vec2 n = Vec2{e.y, -e.x} * (1.0 / norm(e));
    double gap = std::numeric_limits<double>::infinity();
    for (const Vec2& v : q) gap = std::min(gap, dot(v - p[i], n));
    best = std::max(best, gap);
  }
  return best;
}

double core_separation(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  return std::max(core_separation_of_edges(a, b), core_separation_of_edges(b, a));
}

PlacedShape placed_polygon(const std::vector<Vec2>& ring, double rounding_m) {
  PlacedShape s;
  s.kind = ShapeKind::polygon;
  s.vertices = ring.data();
  s.vertex_count = static_cast<int>(ring.size());
  s.radius_m = rounding_m;
  return s;
}

std::vector<Vec2> rectangle(double half_x, double half_y) {
  return {{-half_x, -half_y}, {half_x, -half_y}, {half_x, half_y}, {-half_x, half_y}};
}

// F = sum over points in contact of w delta n, times the clipped points' push (their spring force per kn).
Vec2 weighted_push(const ContactPoint* c) {
  Vec2 f;
  for (int s = 0; s < 2; ++s)
    if (c[s].overlap_m > 0.0)
      f += c[s].normal * (c[s].stiffness_weight * c[s].spring_force_scale * c[s].overlap_m);
  return f;
}

// Places B along direction u from A so that the cores are `gap` apart (bisection on the centre distance).
double distance_for_gap(const std::vector<Vec2>& a, const std::vector<Vec2>& b_body, double theta_b, Vec2 u,
                        Vec2 lateral, double gap) {
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi);
    (core_separation(a, placed_ring(b_body, u * mid + lateral, theta_b)) > gap ? hi : lo) = mid;
  }
  return hi;
}

TEST(ConvexManifold, OrbitWithCoresApartIsContinuous) {
  const double rounding = 5e-4;  // the ballast study's
  std::mt19937_64 rng(7);
  const StoneShapeSettings shape;
  const int steps = 200000;
  int checked = 0, jumps = 0;
  for (int pair = 0; pair < 6; ++pair) {
    const Stone sa = random_stone(rng, 0.03, shape), sb = random_stone(rng, 0.04, shape);
    ContactPoint prev[2];
    std::vector<Vec2> prev_b;
    bool prev_apart = false;
    // B orbits A turning three times, at a core separation swinging between about 0.2 and 1.8 roundings:
    // the centre distance that gives it is found (by bisection) every 100 steps and interpolated between,
    // so the path is smooth.
    const auto knot = [&](int k) {
      const double phi = 2.0 * kPi * k / steps, theta = 3.0 * phi + pair;
      return distance_for_gap(sa.ring, sb.ring, theta, {std::cos(phi), std::sin(phi)}, {},
                              rounding * (1.0 + 0.8 * std::sin(5.0 * phi)));
    };
    double d0 = knot(0), d1 = knot(100);
    for (int k = 0; k <= steps; ++k) {
      if (k % 100 == 0 && k > 0) {
        d0 = d1;
        d1 = knot(k + 100);
      }
      const double phi = 2.0 * kPi * k / steps, theta = 3.0 * phi + pair;
      const Vec2 u{std::cos(phi), std::sin(phi)};
      const double f = (k % 100) / 100.0;
      const std::vector<Vec2> ring_b = placed_ring(sb.ring, u * ((1.0 - f) * d0 + f * d1), theta);
      ContactPoint c[2];
      collide(placed_polygon(sa.ring, rounding), placed_polygon(ring_b, rounding), c);
      const bool apart = core_separation(sa.ring, ring_b) > 0.2 * rounding;
      if (k > 0 && apart && prev_apart) {
        double h = 0.0;
        for (std::size_t v = 0; v < ring_b.size(); ++v) h = std::max(h, norm(ring_b[v] - prev_b[v]));
        ++checked;
        if (norm(weighted_push(c) - weighted_push(prev)) > 50.0 * h) ++jumps;
      }
      prev[0] = c[0];
      prev[1] = c[1];
      prev_b = ring_b;
      prev_apart = apart;
    }
  }
  EXPECT_GT(checked, 6 * steps / 2);
  // The two-point manifold's known jumps (three touchings, convex_manifold.hpp), about 2.5 in a million
  // steps measured: held to at most 1 in 100,000.
  EXPECT_LE(jumps, checked / 100000);
}

// A contact list of the scene with a 20 mm skin: the pairs of a path of positions set by a test, built once.
ContactList wide_list(const Scene& scene, const BodyStateArray& state) {
  ContactList list;
  list.skin_m = 0.02;
  std::vector<ContactHistory> history;
  list.build(scene, state.view(), history);
  return list;
}

// The pass's forces and energy at a state, its contacts recorded.
ForceResult recorded_forces(const Scene& scene, const BodyStateArray& state, const ContactList& list,
                            ForceWorkspace& ws) {
  ForceRequest req;
  req.record_contacts = true;
  ForceResult res;
  evaluate_forces(scene, state.view(), list, req, ws, res);
  return res;
}

// Two free stones in the plane, no gravity, the ballast's material without damping.
struct Pair {
  testing::SceneBuilder sb;
  std::vector<Vec2> ring_a, ring_b;  // body frame
  double rounding_m = 5e-4;

  Pair() {
    sb.scene.domain = {-10.0, 10.0, -10.0, 10.0};
    sb.scene.gravity_m_s2 = {0.0, 0.0};
    Material& m = sb.scene.material;
    m.density_kg_m3 = 2650.0;
    m.normal_stiffness_n_m = 1e8;
    m.shear_stiffness_n_m = 5e7;
    m.normal_damping_ratio = -1.0;
    m.normal_damping_n_s_m = 0.0;
    m.shear_damping_ratio = -1.0;
    m.shear_damping_n_s_m = 0.0;
    m.friction_angle_deg = 40.0;
  }
  std::size_t add(const std::vector<Vec2>& ring, Vec2 at, double theta, Vec2 velocity, bool fixed = false) {
    Shape s;
    s.kind = ShapeKind::polygon;
    s.radius_m = rounding_m;
    s.vertices = placed_ring(ring, at, theta);
    return sb.add({s}, velocity, 0.0, fixed);
  }
  // Without friction or shear spring: the stored energy is the normal springs' alone.
  static Pair frictionless() {
    Pair p;
    p.sb.scene.material.friction_angle_deg = 0.0;
    p.sb.scene.material.shear_stiffness_n_m = 0.0;
    return p;
  }
  std::vector<Vec2> world_ring(const Scene& scene, const BodyStateArray& state, std::size_t body) const {
    return placed_ring(scene.bodies[body].shapes[0].vertices, state.view().x(body), state.view().theta(body));
  }
};

TEST(ConvexManifold, StonesDrivenIntoEachOtherBounceWithCoresApart) {
  std::mt19937_64 rng(11);
  const StoneShapeSettings shape;
  const Stone small = random_stone(rng, 0.03, shape), large = random_stone(rng, 0.045, shape);
  struct Shapes {
    std::vector<Vec2> a, b;
    const char* name;
  };
  const std::vector<Shapes> shape_sets = {
      {large.ring, small.ring, "stones"},
      {rectangle(0.03, 0.003), rectangle(0.03, 0.003), "thin plates, edge across edge"},
      {rectangle(0.02, 0.02), rectangle(0.015, 0.015), "squares, corner or face first"},
  };
  int runs = 0;
  for (const Shapes& set : shape_sets) {
    for (const double speed : {0.5, 2.0}) {
      for (int angle = 0; angle < 12; ++angle) {
        for (const double offset : {0.0, 0.4}) {
          Pair p;
          const double theta_a = 0.37 * angle, theta_b = 1.1 + 0.71 * angle;
          const Vec2 u{std::cos(0.5236 * angle), std::sin(0.5236 * angle)};
          const Vec2 lateral = perp(u) * (offset * 0.02);
          const std::vector<Vec2> a_world = placed_ring(set.a, {}, theta_a);
          const double d = distance_for_gap(a_world, set.b, theta_b, u, lateral, 2e-3);
          const std::size_t ia = p.add(set.a, {}, theta_a, u * (0.5 * speed));
          const std::size_t ib = p.add(set.b, u * d + lateral, theta_b, u * (-0.5 * speed));
          const Scene& scene = p.sb.finalize();
          const double ma = scene.bodies[ia].mass_kg, mb = scene.bodies[ib].mass_kg;
          const double m_eff = ma * mb / (ma + mb);
          const double kn = scene.material.normal_stiffness_n_m;
          const double delta_max = speed * std::sqrt(2.0 * m_eff / kn);
          ASSERT_LT(delta_max, 2.0 * p.rounding_m) << set.name;
          const double e0 = 0.5 * m_eff * speed * speed;
          const double dt = 0.1 * critical_time_step(scene).dt_s;
          auto cd = testing::central_difference(scene, p.sb.state(), dt);
          const double r_char = std::min(scene.primitives[ia].characteristic_radius_m,
                                         scene.primitives[ib].characteristic_radius_m);
          // Until the stones have been apart for the approach time (2 mm at v) after touching, or 30 times
          // that in all: a spin taken from the first impact can bring them together again.
          bool touched = false;
          double worst_overlap = 0.0;
          const auto approach_steps = static_cast<std::uint64_t>(2e-3 / (speed * dt)) + 1;
          std::uint64_t s = 0, last_contact = 0;
          while (s < 30 * approach_steps && !(touched && s > last_contact + approach_steps)) {
            cd->advance_to(++s);
            const LedgerRow row = cd->row();
            if (row.contacts > 0) {
              touched = true;
              last_contact = s;
            }
            worst_overlap = std::max(worst_overlap, row.max_overlap_ratio * r_char);
            const BodyStateArray st = cd->synchronized_state();
            ASSERT_GT(core_separation(p.world_ring(scene, st, ia), p.world_ring(scene, st, ib)), 0.0)
                << set.name << ", v " << speed << ", angle " << angle << ", offset " << offset << ", step "
                << s;
          }
          const LedgerRow end = cd->row();
          // The scheme's own ledger error: kn (v dt)^2 / 12 per contact onset or separation
          // (energy_ledger.hpp), two of each for each of two points, so kn (v dt)^2 / 3, or (2/3) (kn / m*)
          // dt^2 of e0.
          const double ledger_bound = (2.0 / 3.0) * (kn / m_eff) * dt * dt * e0;
          const std::string where = std::string(set.name) + ", v " + std::to_string(speed) + ", angle " +
                                    std::to_string(angle) + ", offset " + std::to_string(offset);
          EXPECT_TRUE(touched) << where;
          EXPECT_LE(worst_overlap, delta_max) << where;
          EXPECT_EQ(end.contacts, 0u) << where << ": not pushed apart";
          EXPECT_LE(std::abs(end.energy_error_j), ledger_bound) << where;
          ++runs;
        }
      }
    }
  }
  EXPECT_EQ(runs, 3 * 2 * 12 * 2);
}

TEST(ConvexManifold, StonePressedAtTenTimesTheBallastForceIsHeld) {
  std::mt19937_64 rng(5);
  const StoneShapeSettings shape;
  const std::vector<Vec2> base = rectangle(0.08, 0.02);  // a wide fixed block: the stone turns onto a face
  for (int orientation = 0; orientation < 6; ++orientation) {
    const Stone top = random_stone(rng, 0.03, shape);
    Pair p;
    p.sb.scene.gravity_m_s2 = {0.0, -9.81};
    p.sb.scene.material.normal_damping_ratio = 0.3;
    p.sb.scene.material.shear_damping_ratio = 0.3;
    const double theta_b = 0.9 * orientation;
    const double d = distance_for_gap(base, top.ring, theta_b, {0.0, 1.0}, {}, 1.5e-4);
    const std::size_t ia = p.add(base, {}, 0.0, {}, true);
    const std::size_t ib = p.add(top.ring, {0.0, d}, theta_b, {});
    Scene& scene = p.sb.finalize();
    scene.bodies[ib].external_force_n = {0.0, -kPressed_n};
    const double weight = scene.bodies[ib].mass_kg * 9.81;
    const double dt = 0.1 * critical_time_step(scene).dt_s;
    auto cd = testing::central_difference(scene, p.sb.state(), dt);
    cd->advance_to(static_cast<std::uint64_t>(0.05 / dt));
    const BodyStateArray st = cd->synchronized_state();
    double carried = 0.0, deepest = 0.0;
    for (const ContactRecord& c : cd->contacts()) {
      carried += c.normal_force_n * c.normal.y;  // on the top stone (B), upward
      deepest = std::max(deepest, c.overlap_m);
    }
    const double penetration = -core_separation(p.world_ring(scene, st, ia), p.world_ring(scene, st, ib));
    EXPECT_NEAR(carried / (kPressed_n + weight), 1.0, 1e-3) << "orientation " << orientation;
    // At rest on a face: two points of kn share P, so the deepest overlap is at least P / (2 kn), 2.5 mm
    // against the roundings' sum of 1 mm: the cores interpenetrate.
    EXPECT_GT(deepest, 0.9 * kPressed_n / (2.0 * scene.material.normal_stiffness_n_m))
        << "orientation " << orientation;
    EXPECT_LT(penetration, deepest) << "orientation " << orientation;
    EXPECT_GT(st.view().x(ib).y, st.view().x(ia).y) << "orientation " << orientation << ": passed through";
  }
}

// A square B sliding frictionless across a fixed block A and off its corner, 0.1 mm deep, moved in steps of
// 1 um (its position set, not integrated): its face contact (two points of kn) passes, as the cut edge
// shrinks below L0 = 1 mm, into the shared stiffness and then the corner contact (one point). Along the
// path the stored energy E_s changes by minus the work W of the pass's forces on B (the trapezoid over each
// step): E_s + W is held to 1e-4 of E_s. That needs the sharing's own force (convex_manifold.hpp): without
// it the path loses one point's kn delta^2 / 2 uncounted, half of E_s (checked: 0.5 of it).
TEST(ConvexManifold, FaceSlidingOffACornerClosesTheLedger) {
  Pair p = Pair::frictionless();
  const double a = 0.02, depth = 1e-4;
  p.add(rectangle(0.05, 0.02), {0.0, -0.02}, 0.0, {}, true);  // top face y = 0, corner at x = 0.05
  const std::size_t b = p.add(rectangle(a, a), {0.06, a + 2 * p.rounding_m - depth}, 0.0, {});
  const Scene& scene = p.sb.finalize();
  BodyStateArray s = p.sb.state();
  const double x0 = s.view().x(b).x;
  const ContactList list = wide_list(scene, s);
  ForceWorkspace ws;
  auto sample = [&](double x, double& energy, double& fx) {
    s.position()[3 * b] = x0 + x;
    ForceRequest req;
    ForceResult res;
    evaluate_forces(scene, s.view(), list, req, ws, res);
    energy = res.spring_energy_j;
    fx = res.generalized_force[3 * b];
  };
  const double step = 1e-6;
  double e_prev, f_prev;
  sample(0.0, e_prev, f_prev);
  const double e0 = e_prev;
  double work = 0.0;
  // B's left vertex starts 10 mm inside the face's end and ends 2 mm beyond it.
  for (int k = 1; k <= 12000; ++k) {
    double e, f;
    sample(step * k, e, f);
    work += 0.5 * (f_prev + f) * step;
    f_prev = f;
    e_prev = e;
  }
  EXPECT_LT(e_prev, 0.75 * e0);  // the face (2 points) has become a corner (1 point)
  EXPECT_LE(std::abs(e_prev - e0 + work), 1e-4 * e0);
}

// Two equal squares, frictionless: A fixed, B 2 mm deep in it (the cores interpenetrate by 1 mm), tilted
// by 0.02 rad, moved across it in steps of 1 um (its position set, not integrated: pressed squares with
// no friction squeeze out of each other). The separations along A's top face and B's bottom face cross
// as B's centre passes A's, so the reference face switches from one square to the other. Along the path
// the stored energy E_s (the pass's, weights and sharing included) changes by minus the work of the
// contact forces on B, W = sum of the trapezoid (F_k + F_k+1) / 2 . (q_k+1 - q_k): E_s + W is the ledger
// of the path, held to 1e-4 of E_s (the trapezoid's error at this step is ~1e-8 of it). At the switch the
// deepest overlap moves by the step's motion only, and E_s + W by at most 1e-4 of E_s: the two faces'
// manifolds differ by O(tilt^2) (2e-4) at the switch.
TEST(ConvexManifold, ReferenceFaceSwitchWithCoresOverlappingClosesTheLedger) {
  Pair p = Pair::frictionless();
  const double a = 0.02, tilt = 0.02, depth = 2e-3;
  p.add(rectangle(a, a), {0.0, 0.0}, 0.0, {}, true);
  const std::size_t b = p.add(rectangle(a, a), {0.0, 2 * a + 2 * p.rounding_m - depth}, 0.0, {});
  const Scene& scene = p.sb.finalize();
  BodyStateArray s = p.sb.state();
  const Vec2 start = s.view().x(b);
  const ContactList list = wide_list(scene, s);
  ForceWorkspace ws;
  struct Sample {
    double energy = 0.0, fx = 0.0, deepest = 0.0, side = 0.0;
  };
  auto sample = [&](double x) {
    s.position()[3 * b] = start.x + x;
    s.position()[3 * b + 2] = tilt;
    const ForceResult res = recorded_forces(scene, s, list, ws);
    Sample out;
    out.energy = res.spring_energy_j;
    out.fx = res.generalized_force[3 * b];
    for (const ContactRecord& c : res.contacts) out.deepest = std::max(out.deepest, c.overlap_m);
    const std::vector<Vec2> ring_a = p.world_ring(scene, s, 0), ring_b = p.world_ring(scene, s, b);
    out.side = core_separation_of_edges(ring_a, ring_b) - core_separation_of_edges(ring_b, ring_a);
    return out;
  };
  const double step = 1e-6;
  Sample prev = sample(-0.004);
  const double e0 = prev.energy;
  double work = 0.0;
  int switches = 0;
  bool cores_overlapped = true;
  for (int k = 1; k <= 8000; ++k) {
    const Sample next = sample(-0.004 + step * k);
    const double w = 0.5 * (prev.fx + next.fx) * step;
    cores_overlapped = cores_overlapped && next.deepest > 2.0 * p.rounding_m;
    if ((next.side > 0.0) != (prev.side > 0.0)) {
      ++switches;
      // B's vertices move by at most step (1 + a tilt) here; a clipped point's overlap 1 / cos(angle) faster.
      EXPECT_LE(std::abs(next.deepest - prev.deepest), 3.0 * step) << "step " << k;
      EXPECT_LE(std::abs(next.energy - prev.energy + w), 1e-4 * e0) << "step " << k;
    }
    work += w;
    prev = next;
  }
  EXPECT_TRUE(cores_overlapped);
  EXPECT_GE(switches, 1);
  EXPECT_LE(std::abs(prev.energy - e0 + work), 1e-4 * e0);
}

// Frictionless, E_s(q) is the potential of the manifold's forces (header comment): F_B = -grad_B E_s at
// placements where the two points share the stiffness, the regime of the clipped points (short cut edges
// near a face's end). A push blended from n to m along a clipped point's edge, no gradient, missed it by up
// to 60 % of the force at such placements.
TEST(ConvexManifold, ForcesAreTheGradientOfTheStoredEnergyWhereThePointsShare) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const StoneShapeSettings shape;
  int checked = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 4000 && checked < 100; ++trial) {
    const Stone sa = random_stone(rng, 0.03, shape), sb = random_stone(rng, 0.04, shape);
    const double phi = 2.0 * kPi * u(rng), theta = 2.0 * kPi * u(rng);
    const double gap = 5e-4 * (0.7 + 1.2 * u(rng));  // cores apart, overlaps up to 0.65 mm
    const Vec2 dir{std::cos(phi), std::sin(phi)};
    Pair p = Pair::frictionless();
    p.add(sa.ring, {}, 0.0, {}, true);
    const std::size_t b =
        p.add(sb.ring, dir * distance_for_gap(sa.ring, sb.ring, theta, dir, {}, gap), theta, {});
    const Scene& scene = p.sb.finalize();
    const BodyStateArray s0 = p.sb.state();
    const ContactList list = wide_list(scene, s0);
    ForceWorkspace ws;
    struct Sample {
      double energy = 0.0;
      double force[3] = {0.0, 0.0, 0.0};
      bool shared = false;
    };
    const auto sample = [&](int dof, double delta) {
      BodyStateArray s = s0;
      if (dof >= 0) s.position()[3 * b + static_cast<std::size_t>(dof)] += delta;
      const ForceResult res = recorded_forces(scene, s, list, ws);
      Sample out;
      out.energy = res.spring_energy_j;
      for (std::size_t d = 0; d < 3; ++d) out.force[d] = res.generalized_force[3 * b + d];
      for (const ContactRecord& c : res.contacts)
        out.shared = out.shared || (c.stiffness_weight > 0.5 && c.stiffness_weight < 1.0);
      return out;
    };
    const Sample at = sample(-1, 0.0);
    if (!at.shared) continue;
    ++checked;
    const double arm_m = 0.03;  // the rotation's derivative per radian, scaled to a force by 1 / arm
    const double step[3] = {1e-9, 1e-9, 1e-9 / arm_m};
    double mismatch = 0.0;
    for (int d = 0; d < 3; ++d) {
      const double gradient = (sample(d, step[d]).energy - sample(d, -step[d]).energy) / (2.0 * step[d]);
      mismatch += std::abs(at.force[d] + gradient) * (d == 2 ? 1.0 / arm_m : 1.0);
    }
    const double scale = std::hypot(at.force[0], at.force[1]) + std::abs(at.force[2]) / arm_m;
    worst = std::max(worst, mismatch / scale);
    EXPECT_LE(mismatch, 1e-6 * scale) << "trial " << trial;
  }
  EXPECT_GE(checked, 100);
  RecordProperty("worst_relative_mismatch", std::to_string(worst));
}

// Frictionless, a conservative contact does no work round a closed path. B, a square turned by 0.3 rad, has
// its lowest corner 0.2 mm deep on A's top face, 0.5 mm inside the face's end: its incident edge leaves the
// slab there, so the manifold is that corner and a clipped point on the end plane sharing the stiffness.
// B is moved round a closed loop in (x, y, theta) (0.3 mm, 0.03 mm, 1 mrad amplitudes, 20,000 steps) that
// keeps both: the work W of the pass's forces on B (the trapezoid, its error ~1e-8 of E_s measured) is held
// to 1e-6 of the largest E_s. A push blended from n to m along the clipped point's edge did W = -2.8e-2 of
// it.
TEST(ConvexManifold, ClosedPathNearAFaceEndDoesNoWork) {
  Pair p = Pair::frictionless();
  const double a = 0.02, tilt = 0.3;
  p.add(rectangle(0.05, 0.02), {0.0, -0.02}, 0.0, {}, true);  // top face y = 0, its end at x = 0.05
  const Vec2 corner = rotate(Vec2{-a, -a}, tilt);             // B's lowest vertex, from its centre
  const std::size_t b = p.add(rectangle(a, a), Vec2{0.05 - 5e-4, 2 * p.rounding_m - 2e-4} - corner, tilt, {});
  const Scene& scene = p.sb.finalize();
  BodyStateArray s = p.sb.state();
  const Vec2 x0 = s.view().x(b);
  const ContactList list = wide_list(scene, s);
  ForceWorkspace ws;
  const auto q_of = [&](double phi) {
    return std::array<double, 3>{x0.x + 3e-4 * std::sin(phi), x0.y + 3e-5 * std::sin(2.0 * phi),
                                 1e-3 * (std::sin(phi + 1.0) - std::sin(1.0))};
  };
  double lowest_weight = 1.0;
  const auto sample = [&](const std::array<double, 3>& q, double& energy, std::array<double, 3>& force) {
    for (std::size_t d = 0; d < 3; ++d) s.position()[3 * b + d] = q[d];
    const ForceResult res = recorded_forces(scene, s, list, ws);
    energy = res.spring_energy_j;
    for (std::size_t d = 0; d < 3; ++d) force[d] = res.generalized_force[3 * b + d];
    for (const ContactRecord& c : res.contacts) lowest_weight = std::min(lowest_weight, c.stiffness_weight);
  };
  const int steps = 20000;
  std::array<double, 3> q_prev = q_of(0.0), f_prev;
  double e_prev, e_max = 0.0, work = 0.0;
  sample(q_prev, e_prev, f_prev);
  const double e0 = e_prev;
  for (int k = 1; k <= steps; ++k) {
    const std::array<double, 3> q = q_of(2.0 * kPi * k / steps);
    std::array<double, 3> f;
    sample(q, e_prev, f);
    for (std::size_t d = 0; d < 3; ++d) work += 0.5 * (f_prev[d] + f[d]) * (q[d] - q_prev[d]);
    e_max = std::max(e_max, e_prev);
    f_prev = f;
    q_prev = q;
  }
  EXPECT_LT(lowest_weight, 0.75);  // the two points share the stiffness
  EXPECT_NEAR(e_prev, e0, 1e-9 * e0);
  EXPECT_LE(std::abs(work), 1e-6 * e_max);
}

// A corner of B on A's top face, B a square turned by 45 degrees about it: at exactly 45 degrees the two
// edges at the corner are equally anti-parallel to A's face, and either side of it the incident edge is a
// different one, so the corner is the lower end of the cut edge (slot 0) on one side and the upper end
// (slot 1) on the other.
TEST(ConvexManifold, CornerKeepsItsShearSpringAcrossSlots) {
  Pair p;
  const double a = 0.02, r = p.rounding_m;
  p.add(rectangle(0.05, 0.02), {0.0, -0.02}, 0.0, {}, true);
  const double half_diagonal = a * std::sqrt(2.0);
  const std::size_t b = p.add(rectangle(a, a), {0.0, half_diagonal + 2 * r - 1e-4}, kPi / 4 - 0.01, {});
  const Scene& scene = p.sb.finalize();
  BodyStateArray s = p.sb.state();
  const double dt = 1e-6, vx = 0.05;
  s.velocity()[3 * b] = vx;  // B slides to +x: the corner's shear spring stretches by vx dt a step
  ContactList list;
  list.skin_m = default_skin(scene);
  std::vector<ContactHistory> history;
  list.build(scene, s.view(), history);
  ForceWorkspace ws;
  auto step = [&](double theta) {
    s.position()[3 * b + 2] = theta;
    ForceRequest req;
    req.form = ShearForm::increment;
    req.dt_s = dt;
    req.history = history.data();
    req.record_shear_force = true;
    ForceResult res;
    evaluate_forces(scene, s.view(), list, req, ws, res);
    history = res.new_history;
    int slot = -1;
    for (std::size_t k = 0; k < list.slots.size(); ++k)
      if (!list.slots[k].key.is_wall() && res.phase[k] != ContactPhase::apart) slot = list.slots[k].key.slot;
    double shear = 0.0;
    for (std::size_t k = 0; k < list.slots.size(); ++k)
      if (!list.slots[k].key.is_wall()) shear += res.shear_force_n[k];
    return std::make_pair(slot, shear);
  };
  // B was built turned by pi/4 - 0.01 (its body frame); theta turns it further.
  const auto [slot_before, shear_1] = step(0.0);
  const auto [slot_same, shear_2] = step(0.005);
  const auto [slot_after, shear_3] = step(0.015);
  ASSERT_GE(slot_before, 0);
  EXPECT_EQ(slot_same, slot_before);
  EXPECT_NE(slot_after, slot_before);
  const double ks = scene.material.shear_stiffness_n_m;
  // Each step the spring takes about ks vx dt more (the point's own velocity also has a small rotational
  // part from the turn, about 1e-4 of it).
  EXPECT_NEAR(shear_3 - shear_2, shear_2 - shear_1, 0.05 * ks * vx * dt);
  EXPECT_GT(std::abs(shear_3), 2.5 * ks * vx * dt);
}

}  // namespace
}  // namespace dem2d
