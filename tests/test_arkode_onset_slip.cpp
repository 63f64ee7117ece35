// Contacts that slide from their first instant, under ARKODE with every event located
// (arkode.events = all): the switches that follow a located onset at once are located too, none is taken
// off the event search as chatter. Each test opens with its physics.
//
// Common: discs r = 0.05 m, density 2650 kg/m^3 (mass m), no gravity, linear spring kn = 1e6 N/m without
// dashpot (zeta_n = 0), shear spring ks = kn / 2 without dashpot, friction angle 20 deg (mu = 0.364),
// classic-rk4 at dt = t_c / 40 (t_c = pi / w, w = sqrt(kn / m)). At a located onset the new contact is at
// delta = 0 to round-off, where its trial shear force (0) is within the cap (0 too): it is decided
// sticking, and its stick-to-slip margin crosses 0 again about 1e-17 s later, when the trial force grows
// faster than the cap (ks |v_slip| > mu kn delta_dot): a second event at the same state to round-off.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "arkode_stepper.hpp"
#include "make_stepper.hpp"
#include "test_support.hpp"

namespace dem2d {
namespace {

// The common scene (above), without bodies: r, v_t, v_n, m and t_c, and the stepper's choice.
struct Common {
  testing::SceneBuilder sb;
  double r = 0.05, v_t = 1.0, v_n = 0.1, mass = 0.0, t_c = 0.0, mu = 0.0;
  StepperChoice choice;
  Common() {
    Material& m = sb.scene.material;
    m.normal_stiffness_n_m = 1e6;
    m.shear_stiffness_n_m = 0.5e6;
    m.normal_damping_ratio = 0.0;
    m.shear_damping_ratio = -1.0;
    m.shear_damping_n_s_m = 0.0;
    m.friction_angle_deg = 20.0;
    sb.scene.domain = {-50.0, 50.0, -50.0, 50.0};
    sb.scene.gravity_m_s2 = {0.0, 0.0};
    mass = m.density_kg_m3 * M_PI * r * r;
    t_c = M_PI / std::sqrt(m.normal_stiffness_n_m / mass);
    mu = std::tan(m.friction_angle_deg * M_PI / 180.0);
    choice.integrator = "arkode";
    choice.table = "classic-rk4";
    choice.events = EventMode::all;
    choice.dt_s = t_c / 40.0;
  }
  // Steps until 1.5 t_c after the first contact at t_on: in free flight after it.
  std::uint64_t steps(double t_on) const {
    return static_cast<std::uint64_t>(std::ceil((t_on + 1.5 * t_c) / choice.dt_s));
  }
};

// 1. A disc meets a fixed floor with velocity (v_t, -v_n) = (1, -0.1) m/s and no spin. The normal motion
//    does not depend on the tangential one (the floor's normal is fixed): delta = (v_n / w) sin(w t), and
//    the normal impulse is J_n = 2 m v_n (docs/verification.md sec. 1, e = 1). The trial shear force grows
//    at ks |v_slip| = 5e5 N/s at the onset, faster than the cap mu kn delta_dot = 3.6e4 N/s, so the contact
//    slides from its first instant, and throughout: the slip velocity falls by at most
//    mu J_n (1/m + r^2/I) = 6 mu v_n = 0.22 m/s (I = m r^2 / 2) of the 1 m/s it starts with. Sliding, the
//    friction force is mu F_n, so the disc leaves with
//      v_t' = v_t - mu J_n / m = v_t - 2 mu v_n,     v_n' = v_n,
//    exact for the model. Located events leave the integration's error, a few 1e-7 of the restitution at
//    this dt for classic-rk4 (the convergence study, (a)); measured 3e-8 and 7e-8 here. We require v_t' to
//    1e-5 of the change 2 mu v_n, v_n' to 1e-5 of v_n, and no unlocated switch.
TEST(ArkodeOnsetSlip, ObliqueImpactSlidesFromTheOnsetAndLeavesAtTheClosedFormVelocity) {
  Common k;
  const double thick = 0.02;
  k.sb.fixed_segment({-40.0, 0.0}, {40.0, 0.0}, thick);
  // First contact at t_on = 0.3 t_c, inside a step.
  const double t_on = 0.3 * k.t_c;
  const std::size_t disc = k.sb.disc({0.0, 0.5 * thick + k.r + k.v_n * t_on}, k.r, {k.v_t, -k.v_n});
  k.sb.finalize();
  ArkodeStepper st(k.sb.scene, k.sb.state(), k.choice);
  st.advance_to(k.steps(t_on));
  const Vec2 v = st.synchronized_state().view().v(disc);
  const double v_t = k.v_t, v_n = k.v_n, mu = k.mu;
  const double change = 2.0 * mu * v_n;
  std::printf("oblique impact: v_t' error %.2e of 2 mu v_n, v_n' error %.2e of v_n; %s\n",
              (v_t - v.x) / change - 1.0, v.y / v_n - 1.0, st.statistics().c_str());
  EXPECT_NEAR((v_t - v.x) / change, 1.0, 1e-5) << st.statistics();
  EXPECT_NEAR(v.y / v_n, 1.0, 1e-5) << st.statistics();
  EXPECT_EQ(st.counters().unlocated, 0) << st.statistics();
  EXPECT_GE(st.counters().events, 3) << st.statistics();  // onset, stick to slip, separation
}

// 2. A disc thrown at (v_t, -v_n) = (1, -0.1) m/s onto a resting free disc of the same size, centres one
//    above the other, first contact at t_on. The contact's normal turns as the discs pass (no closed form
//    for the velocities), but the ledger balance is exact: with no dashpot, E_k + E_s + D_s is constant
//    (docs/verification.md sec. 4). At some onset phases the overlap's round-off undoes the located onset
//    at the same instant (delta reads <= 0 there) and the next evaluation redoes it: onset, separation and
//    onset again within 1e-17 s. If the contact switch were taken off the search as chatter, the second
//    onset would be made at the end of its step, overlapped by up to v_n dt, and its spring energy
//    kn (v_n dt)^2 / 2 would go unbooked: 2.5e-6 to 1.9e-5 of the turnover at the three phases below,
//    measured with that switch taken off. Located, the closure is the integration's: 2e-10 to 1.7e-9. We
//    require no unlocated switch and a closure within 1e-7 of the turnover at each phase.
TEST(ArkodeOnsetSlip, DiscOnDiscLedgerClosesWhenTheOnsetIsRedoneAtOnce) {
  for (const double phase : {0.124, 0.3, 0.316}) {
    Common k;
    const double t_on = phase * k.t_c;
    k.sb.disc({0.0, 0.0}, k.r);
    k.sb.disc({0.0, 2.0 * k.r + k.v_n * t_on}, k.r, {k.v_t, -k.v_n});
    k.sb.finalize();
    ArkodeStepper st(k.sb.scene, k.sb.state(), k.choice);
    const LedgerRow row0 = st.row();
    st.advance_to(k.steps(t_on));
    const double closure = std::abs(st.row().energy_error_j) / energy_turnover(st.row(), row0);
    std::printf("disc on disc, onset at %.3f t_c: closure %.2e of turnover; %s\n", phase, closure,
                st.statistics().c_str());
    EXPECT_EQ(st.counters().unlocated, 0) << phase;
    EXPECT_LT(closure, 1e-7) << phase;
  }
}

}  // namespace
}  // namespace dem2d
