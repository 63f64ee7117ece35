// The switches of the contact branches under ARKODE (contact_branch.hpp, arkode_events.hpp), held to
// closed forms. Each test opens with its physics.
//
// The sliding and the ramped disc rest on a long fixed segment (the floor), friction angle 20 deg
// (mu = 0.364), kn = 1e6 N/m, ks = kn / 3, no shear dashpot (cs = 0), a normal dashpot (zeta_n = 0.3,
// idle: the disc starts in normal equilibrium, overlap delta0 = m g / kn, so F_n = m g throughout). The
// contact point sits r_c = r - delta0 / 2 below the centre (the middle of the overlap, narrow_phase.hpp),
// so with w the displacement of the disc's contact point along the floor,
//   d2w/dt2 = F(t) / m - kappa f,     kappa = 1 / m + r_c^2 / I,   I = m r^2 / 2   (docs/verification.md sec.
//   3)
// with f the friction force on the disc: f = ks w while sticking (the shear spring, cs = 0), f = mu m g
// against the slip while sliding. On a rigid floor (ks -> inf, r_c = r) kappa = 3 / m.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "arkode_stepper.hpp"
#include "arkode_tables.hpp"
#include "contact/critical_time_step.hpp"
#include "make_stepper.hpp"
#include "test_support.hpp"

namespace dem2d {
namespace {

constexpr double kG = 9.81;

struct Floor {
  testing::SceneBuilder sb;
  std::size_t disc = 0;
  double r = 0.05, mass = 0.0, mu = 0.0, cap = 0.0, kappa = 0.0, ks = 0.0, omega = 0.0;
};

constexpr double kFloorThicknessM = 0.02;

// The floor's material, the box and gravity, and the fixed floor segment (top face at y = thick / 2).
void add_floor(Floor& f) {
  Material& m = f.sb.scene.material;
  m.normal_stiffness_n_m = 1e6;
  m.shear_stiffness_n_m = 1e6 / 3.0;
  m.normal_damping_ratio = 0.3;
  m.shear_damping_ratio = -1.0;
  m.shear_damping_n_s_m = 0.0;
  m.friction_angle_deg = 20.0;
  f.sb.scene.domain = {-50.0, 50.0, -50.0, 50.0};
  f.sb.scene.gravity_m_s2 = {0.0, -kG};
  f.sb.fixed_segment({-40.0, 0.0}, {40.0, 0.0}, kFloorThicknessM);
}

// A disc resting on the floor (the scene above), launched at v0 along it.
void build_floor(Floor& f, double v0) {
  add_floor(f);
  const Material& m = f.sb.scene.material;
  const double thick = kFloorThicknessM;
  f.mass = m.density_kg_m3 * M_PI * f.r * f.r;
  const double overlap = f.mass * kG / m.normal_stiffness_n_m;
  f.disc = f.sb.disc({0.0, f.r + 0.5 * thick - overlap}, f.r, {v0, 0.0});
  f.sb.finalize();
  const Body& b = f.sb.scene.bodies[f.disc];
  const double r_c = f.r - 0.5 * overlap;
  f.mu = std::tan(m.friction_angle_deg * M_PI / 180.0);
  f.cap = f.mu * f.mass * kG;
  f.kappa = 1.0 / b.mass_kg + r_c * r_c / b.inertia_kg_m2;
  f.ks = m.shear_stiffness_n_m;
  f.omega = std::sqrt(f.kappa * f.ks);
}

StepperChoice all_events(const std::string& table, double dt) {
  StepperChoice c;
  c.integrator = "arkode";
  c.table = table;
  c.dt_s = dt;
  c.events = EventMode::all;
  return c;
}

// The launched disc of tests 1 and 3, launched at v0 with no spin. The shear spring starts unstretched, so
// the contact sticks first: w = (v0 / Omega) sin(Omega t), Omega = sqrt(kappa ks), until ks w reaches the cap
// mu m g at t1, sin(Omega t1) = mu m g Omega / (ks v0). Then it slides against the constant cap: dw/dt
// falls from v0 cos(Omega t1) at kappa mu m g, and it sticks again (rolls) at
//   t_e = t1 + v0 cos(Omega t1) / (kappa mu m g),
// the closed form of the model, which on a rigid floor (t1 -> 0, kappa = 3 / m) is v0 / (3 mu g). Both
// switches are located events (arkode.events = all). Steps of dt = t1 / (N + 1/2): the first event falls
// in the middle of step N + 1 at every dt, so the error of its place on the dense output has the same
// constant at every level.
struct Launch {
  double v0 = 0.0, t1 = 0.0, vc = 0.0, t_e = 0.0, slip = 0.0;
  Launch(const Floor& f, double v0_) : v0(v0_) {
    t1 = std::asin(f.cap * f.omega / (f.ks * v0)) / f.omega;
    vc = v0 * std::cos(f.omega * t1);
    t_e = t1 + vc / (f.kappa * f.cap);
    slip = vc * vc / (2.0 * f.kappa);  // test 3
  }
  double dt(int n) const { return t1 / (n + 0.5); }
};

// ---------------------------------------------------------------------------------------------
// 1. The launched disc (v0 = 0.5 m/s) starts rolling at t_e. The slide integrates a constant force (exact
//    for every table of order >= 2), so the located t_e differs from the closed form by the event search's
//    bracket (1e-10 of a step) and by the integration error of the stick phase (four and a half steps at
//    Omega dt = 0.022): measured 5.6e-10 t_e for classic-rk4, 4e-13 for Dormand-Prince, 1e-14 for Verner;
//    we require 1e-8 t_e. And t_e is within 1e-2 of v0 / (3 mu g): the compliance of the spring and r_c
//    move it by 7.5e-3 (from the closed forms).
// ---------------------------------------------------------------------------------------------

TEST(ArkodeSwitches, LaunchedDiscStartsRollingAtTheClosedFormTime) {
  Floor f;
  build_floor(f, 0.5);
  const Launch l(f, 0.5);
  const double rigid = l.v0 / (3.0 * f.mu * kG);
  EXPECT_NEAR(l.t_e / rigid, 1.0, 1e-2);
  const double dt = l.dt(4);
  for (const char* table : {"classic-rk4", "ARKODE_DORMAND_PRINCE_7_4_5", "ARKODE_VERNER_8_5_6"}) {
    ArkodeStepper st(f.sb.scene, f.sb.state(), all_events(table, dt));
    st.advance_to(static_cast<std::uint64_t>(std::ceil(l.t_e / dt)) + 2);
    const ArkodeEvent e = st.last_event();
    std::printf("%s: rolls from %.12f s, closed form %.12f s (rigid %.6f s), relative %.2e\n", table, e.t_s,
                l.t_e, rigid, (e.t_s - l.t_e) / l.t_e);
    EXPECT_EQ(e.switches, kSwitchTangential) << table;
    EXPECT_NEAR(e.t_s, l.t_e, 1e-8 * l.t_e) << table;
    EXPECT_EQ(st.counters().events, 2) << table;  // stick -> slip at t1, slip -> stick at t_e
  }
}

// ---------------------------------------------------------------------------------------------
// 2. A disc at rest under a horizontal load at its centre that ramps, F(t) = a t (a = 2220 N/s, through
//    StepperChoice::load_scale). While it sticks (rolls), d2w/dt2 + Omega^2 w = a t / m from rest, so
//      w = a / (m Omega^2) (t - sin(Omega t) / Omega),
//    and the friction ks w reaches mu m g (it slips) at the root t_s of
//      ks a / (m Omega^2) (t - sin(Omega t) / Omega) = mu m g,
//    increasing in t (bisection). On a rigid floor the friction of a rolling disc pushed at its centre
//    is F / 3, so t_s = 3 mu m g / a. The stick phase is smooth and the load is smooth in time, so the
//    located t_s differs from the root by the integration error over the stick phase (0.1 s at Omega dt =
//    0.02) and the search's bracket: measured below 1e-9 t_s (classic-rk4 7e-10, the others 1e-13); we
//    require 1e-8 t_s.
// ---------------------------------------------------------------------------------------------

double ramp_scale(const void*, double time_s) { return time_s; }

// The root t in (0, hi) of gain (t - sin(Omega t) / Omega) = target (increasing in t), by bisection: where
// the spring of a ramped load's response from rest reaches its limit (tests 2 and 6).
double ramp_root(double gain, double omega, double target, double hi) {
  double lo = 0.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (gain * (mid - std::sin(omega * mid) / omega) < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// A run of table with every event located under the loads ramped as load_scale(t) = t, to `past` steps
// after t_end.
std::unique_ptr<ArkodeStepper> ramped_run(const testing::SceneBuilder& sb, const char* table, double dt,
                                          double t_end, std::uint64_t past) {
  StepperChoice c = all_events(table, dt);
  c.load_scale = &ramp_scale;
  auto st = std::make_unique<ArkodeStepper>(sb.scene, sb.state(), c);
  st->advance_to(static_cast<std::uint64_t>(std::ceil(t_end / dt)) + past);
  return st;
}

TEST(ArkodeSwitches, RampedDiscSlipsAtTheClosedFormTime) {
  Floor f;
  build_floor(f, 0.0);
  const double a = 2220.0;                                // N/s
  f.sb.scene.bodies[f.disc].external_force_n = {a, 0.0};  // times load_scale(t) = t
  const double t_s = ramp_root(f.ks * a / (f.mass * f.omega * f.omega), f.omega, f.cap, 1.0);
  EXPECT_NEAR(t_s / (3.0 * f.cap / a), 1.0, 1e-2);
  const double dt = 0.025 * critical_time_step(f.sb.scene).dt_s;
  for (const char* table : {"classic-rk4", "ARKODE_DORMAND_PRINCE_7_4_5", "ARKODE_VERNER_8_5_6"}) {
    const std::unique_ptr<ArkodeStepper> run = ramped_run(f.sb, table, dt, t_s, 2);
    const ArkodeStepper& st = *run;
    const ArkodeEvent e = st.last_event();
    std::printf("%s: slips at %.12f s, closed form %.12f s (rigid %.6f s), relative %.2e\n", table, e.t_s,
                t_s, 3.0 * f.cap / a, (e.t_s - t_s) / t_s);
    EXPECT_EQ(e.switches, kSwitchTangential) << table;
    EXPECT_NEAR(e.t_s, t_s, 1e-8 * t_s) << table;
    EXPECT_EQ(st.counters().events, 1) << table;
  }
}

// ---------------------------------------------------------------------------------------------
// 3. The slip of the launched disc: the spring reaches the cap at t1 with no energy to release, then the
//    cap mu m g does work against the slip until dw/dt = 0:
//      D_s = (v0 cos(Omega t1))^2 / (2 kappa),
//    which on a rigid floor is m v0^2 / 6 (kappa = 3 / m, t1 = 0). v0 = 0.25 m/s, so that the stick phase
//    lasts Omega t1 = 0.2 (errors above round-off for the tables of order 6). Every table, with every event
//    located, at dt = t1 / (N + 1/2), N = 1, 2, 4, 8: the slide is exact, so the error in D_s is that of
//    the stick phase and of the dense output where it ends, O(dt^q) for a table of order q. Observed order:
//    the least-squares slope of log |error| against log dt over the levels where the error is above 1e-13 of
//    D_s (round-off of the quadrature), within 0.3 of q (the project's requirement), except that ARKODE's
//    Hermite dense output has at most degree 5 (ARK_INTERP_MAX_DEGREE), so an event is placed to O(dt^6) and
//    no table can show more than 6 here (FEHLBERG_13_7_8, q = 8). At the finest dt every table reproduces D_s
//    to 1e-2, and D_s is within 5e-2 of m v0^2 / 6 (the spring's compliance and r_c: 3.5e-2, from the closed
//    form). Measured orders: 1.99, 3.08-3.12, 3.93-4.03, 5.11-5.15, and 6.00 for Verner and Fehlberg 13;
//    forward Euler 0.95.
// ---------------------------------------------------------------------------------------------

TEST(ArkodeSwitches, SlidingDiscSlipConvergesAtEveryTablesOrder) {
  Floor f;
  build_floor(f, 0.25);
  const Launch l(f, 0.25);
  EXPECT_NEAR(l.slip / (f.mass * l.v0 * l.v0 / 6.0), 1.0, 5e-2);
  const int steps_in_stick[] = {1, 2, 4, 8};
  for (const ArkodeTableInfo& table : arkode_tables()) {
    std::vector<double> dts, errors;
    for (const int n : steps_in_stick) {
      const double dt = l.dt(n);
      ArkodeStepper st(f.sb.scene, f.sb.state(), all_events(table.name, dt));
      st.advance_to(static_cast<std::uint64_t>(std::ceil(l.t_e / dt)) + 2);
      dts.push_back(dt);
      errors.push_back(std::abs(st.row().slip_j - l.slip));
    }
    const double floor = 1e-13 * l.slip;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int points = 0;
    for (std::size_t i = 0; i < dts.size(); ++i) {
      if (!(errors[i] > floor)) continue;
      const double x = std::log(dts[i]), y = std::log(errors[i]);
      sx += x, sy += y, sxx += x * x, sxy += x * y, ++points;
    }
    const double order = points >= 2 ? (points * sxy - sx * sy) / (points * sxx - sx * sx) : std::nan("");
    std::printf("%-30s q %d  slip errors %.3e %.3e %.3e %.3e (of %.6f J)  observed %.2f\n",
                table.name.c_str(), table.order, errors[0], errors[1], errors[2], errors[3], l.slip, order);
    EXPECT_LT(errors.back(), 1e-2 * l.slip) << table.name;
    if (std::isfinite(order)) {
      EXPECT_GE(order, std::min(table.order, 6) - 0.3) << table.name;
    } else {
      EXPECT_LE(errors[1], floor) << table.name;  // at the round-off floor from the second level on
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 4. A frictionless gas books no slip. With friction angle 0 the Coulomb cap is 0, so every contact
//    slides from its onset with a force of +-0 (contact_branch.hpp: a zero cap always slides): the slip
//    power -F_s v_t - ks u_s du_s/dt is +-0 in every stage (u_s stays 0: it starts at 0, rides a cap of
//    rate 0 and is projected onto a cap of 0), so D_s is exactly 0, not merely small, under every table,
//    event mode and step control, though shear springs exist (ks > 0). Scene: 40 discs falling into a box
//    and colliding for 0.05 s (damped, so the dashpots book their part).
// ---------------------------------------------------------------------------------------------

TEST(ArkodeSwitches, FrictionlessGasBooksNoSlip) {
  testing::SceneBuilder sb;
  sb.scene.domain = {0.0, 0.3, 0.0, 0.6};
  Material& m = sb.scene.material;
  m.normal_stiffness_n_m = 1e6;
  m.shear_stiffness_n_m = 5e5;
  m.normal_damping_ratio = 0.1;
  m.shear_damping_ratio = 0.1;
  m.friction_angle_deg = 0.0;
  testing::add_gas(sb, 40, 5);
  const Scene& scene = sb.finalize();
  const double dt = 0.1 * critical_time_step(scene).dt_s;
  const auto steps = static_cast<std::uint64_t>(0.05 / dt);
  std::vector<StepperChoice> choices;
  for (const ArkodeTableInfo& t : arkode_tables())
    if (t.order >= 2) {  // forward Euler gains energy in a gas (docs/verification.md sec. 2)
      StepperChoice c = all_events(t.name, dt);
      c.events = EventMode::none;
      choices.push_back(c);
    }
  for (EventMode mode : {EventMode::contacts, EventMode::all}) {
    StepperChoice c = all_events("classic-rk4", dt);
    c.events = mode;
    choices.push_back(c);
  }
  StepperChoice adaptive = all_events("ARKODE_DORMAND_PRINCE_7_4_5", dt);
  adaptive.adaptive = true;
  choices.push_back(adaptive);
  for (const StepperChoice& c : choices) {
    ArkodeStepper st(scene, sb.state(), c);
    st.advance_to(steps);
    const LedgerRow r = st.row();
    EXPECT_EQ(r.slip_j, 0.0) << c.table << " events " << event_mode_name(c.events) << " adaptive "
                             << c.adaptive;
    EXPECT_GT(r.damping_j, 0.0) << c.table;  // the discs collided
  }
}

// ---------------------------------------------------------------------------------------------
// A square block (side a = 0.1 m, rounding 1 mm) resting face-down on the floor, launched at v0 = 0.5 m/s:
// its contact is a manifold of two points (convex_manifold.hpp), each a slot with its own shear spring and
// branch. Once both points slide, the friction on the block is mu N1 + mu N2 = mu m g whatever the split of
// the load between them (the friction's torque shifts load to the front point; mu < 1, so it does not
// tip), so it decelerates at mu g and stops after
//   D = v0^2 / (2 mu g)   (= 35.0 mm).
// The shear springs add the stretch at the cap, mu m g / ks, before the slide and take back about as much
// after it (0.8 % of D at ks = kn / 3, from the closed forms), and the normal dashpot's settling of the
// rest overlap moves nothing along the floor: measured -0.22 %, we require D within 2 %. Each point's
// stick -> slip and slip -> stick switches are located events (4 in all), and the ledger closes to the
// integrator's accuracy with located events: measured 3e-9 of the turnover, we require 1e-5.
// ---------------------------------------------------------------------------------------------

TEST(ArkodeSwitches, SlidingBlockOnTwoManifoldPointsStopsAtTheClosedFormDistance) {
  Floor f;
  add_floor(f);
  const Material& m = f.sb.scene.material;
  const double thick = kFloorThicknessM, side = 0.1, rounding = 0.001, v0 = 0.5;
  const double mass = m.density_kg_m3 * side * side;  // the core's; the rounding adds 4 %
  const double bottom = 0.5 * thick + rounding - mass * kG / m.normal_stiffness_n_m;
  Shape sq;
  sq.kind = ShapeKind::polygon;
  sq.vertices = {
      {-0.5 * side, bottom}, {0.5 * side, bottom}, {0.5 * side, bottom + side}, {-0.5 * side, bottom + side}};
  sq.radius_m = rounding;
  const std::size_t block = f.sb.add({sq}, {v0, 0.0});
  f.sb.finalize();
  const double mu = std::tan(m.friction_angle_deg * M_PI / 180.0);
  const double distance = v0 * v0 / (2.0 * mu * kG);
  const double t_stop = v0 / (mu * kG);
  const double dt = 0.1 * critical_time_step(f.sb.scene).dt_s;
  const double x0 = f.sb.x[block];
  ArkodeStepper st(f.sb.scene, f.sb.state(), all_events("classic-rk4", dt));
  const LedgerRow row0 = st.row();
  st.advance_to(static_cast<std::uint64_t>(std::ceil(1.5 * t_stop / dt)));
  const double moved = st.synchronized_state().view().x(block).x - x0;
  const double closure = std::abs(st.row().energy_error_j) / energy_turnover(st.row(), row0);
  std::printf(
      "block: slid %.6f m, closed form %.6f m (relative %.2e); events %ld; closure %.2e of turnover\n", moved,
      distance, moved / distance - 1.0, st.counters().events, closure);
  EXPECT_NEAR(moved / distance, 1.0, 2e-2);
  EXPECT_GE(st.counters().events, 4);
  EXPECT_LT(closure, 1e-5);
}

// ---------------------------------------------------------------------------------------------
// 6. The rolling spring's yield (part_rolling.hpp: Ai et al. 2011, model C) as a located event. The disc
//    of 2 rests on the floor, frictionless (zero cap: no tangential force, so translation and rotation
//    are apart), with rolling resistance mu_r = 0.1 (R* = r against the floor's flat face, k_r = 2.25 kn
//    mu_r^2 r^2, no rolling dashpot), under a torque that ramps, M(t) = a t (through
//    StepperChoice::load_scale). While the rolling spring is elastic, I theta'' = a t - k_r theta from rest
//    (I = m r^2 / 2), so
//      k_r theta = a (t - sin(Omega t) / Omega),   Omega = sqrt(k_r / I),
//    and the spring yields where k_r theta reaches the limit mu_r r F_n, F_n = m g (the disc starts in
//    normal equilibrium and the rotation does not change its overlap): at the root t_y of
//    a (t - sin(Omega t) / Omega) = mu_r r m g (bisection), which the quasi-static t* = mu_r r m g / a
//    approaches within 1 / Omega (|sin| <= 1): a is chosen so that Omega t* = 100, tolerance 1 / (Omega t*)
//    of t*. The located yield differs from t_y by the integration error of the elastic phase (smooth, a
//    smooth load, Omega dt = 0.01) and by the switch's band (the spring yields at (1 - 1e-9) of the limit,
//    rolling_elastic(), so 1e-9 t_y earlier), and the search's bracket (16 ulp of t): we require 1e-8 t_y.
//    It is the only event, and the spring stays yielded after it (the torque keeps growing).
// ---------------------------------------------------------------------------------------------

// The disc of 6 and 7: resting on the frictionless floor, rolling resistance mu_r = 0.1, no rolling
// dashpot, spinning at omega0; its k_r, I and limit mu_r r m g.
struct RollingFloor {
  Floor f;
  double k_r = 0.0, inertia = 0.0, omega = 0.0, limit = 0.0;
  explicit RollingFloor(double omega0) {
    build_floor(f, 0.0);
    Material& m = f.sb.scene.material;
    m.friction_angle_deg = 0.0;
    m.rolling_friction = 0.1;
    m.rolling_damping_ratio = 0.0;
    f.sb.om[f.disc] = omega0;  // the initial spin
    f.sb.finalize();
    k_r = 2.25 * m.normal_stiffness_n_m * 0.01 * f.r * f.r;
    inertia = f.sb.scene.bodies[f.disc].inertia_kg_m2;
    omega = std::sqrt(k_r / inertia);
    limit = 0.1 * f.r * f.mass * kG;
  }
};

TEST(ArkodeSwitches, TorqueRampYieldsTheRollingSpringAtTheClosedFormTime) {
  RollingFloor d(0.0);
  Floor& f = d.f;
  const double omega = d.omega, limit = d.limit;
  const double t_star = 100.0 / omega;
  const double a = limit / t_star;                    // N m/s
  f.sb.scene.bodies[f.disc].external_torque_n_m = a;  // times load_scale(t) = t
  const double t_y = ramp_root(a, omega, limit, 2.0 * t_star);
  EXPECT_NEAR(t_y / t_star, 1.0, 1.0 / (omega * t_star)) << "quasi-static";
  const double dt = 0.01 / omega;
  for (const char* table : {"classic-rk4", "ARKODE_DORMAND_PRINCE_7_4_5", "ARKODE_VERNER_8_5_6"}) {
    const std::unique_ptr<ArkodeStepper> run = ramped_run(f.sb, table, dt, t_y, 20);
    const ArkodeStepper& st = *run;
    const ArkodeEvent e = st.last_event();
    std::printf(
        "%s: the rolling spring yields at %.12f s, closed form %.12f s (quasi-static %.6f s), "
        "relative %.2e\n",
        table, e.t_s, t_y, t_star, (e.t_s - t_y) / t_y);
    EXPECT_EQ(e.switches, kSwitchRolling) << table;
    EXPECT_NEAR(e.t_s, t_y, 1e-8 * t_y) << table;
    EXPECT_EQ(st.counters().events, 1) << table;
    EXPECT_EQ(st.counters().unlocated, 0) << table;
    EXPECT_GT(st.row().rolling_j, 0.0) << table << ": yielded, the plastic rotation dissipates";
  }
}

// ---------------------------------------------------------------------------------------------
// 7. The rolling spring's return to elastic, located. The disc of 6 without a torque, launched spinning at
//    omega0 on the spot. Elastic: theta = (omega0 / Omega) sin(Omega t), so the spring yields at t_y with
//    sin(Omega t_y) = mu_r r m g Omega / (k_r omega0) (= 1/2 here), spinning at omega_y = omega0
//    cos(Omega t_y). Yielded, the constant limit moment decelerates it, I omega' = -mu_r r m g, until the
//    rotation turns, where the rolling spring unloads and is elastic again (rolling_elastic()):
//      t_r = t_y + I omega_y / (mu_r r m g).
//    The yielded phase integrates a constant moment (exact for every table of order >= 2), so t_r is
//    located to the elastic phase's integration error (Omega t_y = pi / 6 at Omega dt = 0.01) and the
//    switch's band (1e-9 t_y, as in 6): we require 1e-8 t_r. Two events (the yield and the return), the
//    last one the return. (Elastic again, the spring swings back to the limit at the far side a quarter
//    period later, where it would touch the limit again: the run stops before.)
// ---------------------------------------------------------------------------------------------

TEST(ArkodeSwitches, SpinningDiscsRollingSpringReturnsToElasticAtTheClosedFormTime) {
  RollingFloor probe(0.0);
  const double omega0 = 2.0 * probe.limit * probe.omega / probe.k_r;  // sin(Omega t_y) = 1/2
  RollingFloor d(omega0);
  const double t_y = std::asin(0.5) / d.omega;
  const double omega_y = omega0 * std::cos(d.omega * t_y);
  const double t_r = t_y + d.inertia * omega_y / d.limit;
  const double dt = 0.01 / d.omega;
  for (const char* table : {"classic-rk4", "ARKODE_DORMAND_PRINCE_7_4_5", "ARKODE_VERNER_8_5_6"}) {
    ArkodeStepper st(d.f.sb.scene, d.f.sb.state(), all_events(table, dt));
    st.advance_to(static_cast<std::uint64_t>(std::ceil(t_r / dt)) + 2);
    const ArkodeEvent e = st.last_event();
    std::printf("%s: the rolling spring is elastic again at %.12f s, closed form %.12f s, relative %.2e\n",
                table, e.t_s, t_r, (e.t_s - t_r) / t_r);
    EXPECT_EQ(e.switches, kSwitchRolling) << table;
    EXPECT_NEAR(e.t_s, t_r, 1e-8 * t_r) << table;
    EXPECT_EQ(st.counters().events, 2) << table << ": the yield and the return";
    EXPECT_EQ(st.counters().unlocated, 0) << table;
  }
}

}  // namespace
}  // namespace dem2d
