// ArkodeCounters::step_power_sum and step_length_sum, the sums of h^(q+1) and h over the steps a run kept
// (the energy study's order against the steps taken), held to the step lengths of a closed-form event.
//
// Two discs r = 0.05 m (density 2650 kg/m^3), kn = 1e6 N/m, no gravity, no damping, no friction, fly
// head-on at v0 = 0.1 m/s each across a gap g = 2 v0 t_on: straight lines until they touch at exactly
// t_on = 2.5 dt (an ERK table integrates a constant velocity exactly, up to round-off), dt = t_c / 40
// (t_c = pi / w, w = sqrt(2 kn / m): the contact lasts 40 steps). The run stops at 6 dt, in contact.
//   - Events off: six steps of dt, sum h^(q+1) = 6 dt^(q+1), sum h = 6 dt.
//   - Verner 8(5)6 with contact events (order 6, retakes the step to the crossing): the steps kept are
//     [0, dt], [dt, 2 dt], the retake [2 dt, 2.5 dt], then steps of dt from the event, [2.5 dt, 3.5 dt] to
//     [4.5 dt, 5.5 dt], and [5.5 dt, 6 dt] to the stop: sum h^7 = dt^7 (5 + 2 / 2^7), sum h = 6 dt.
//   - Dormand-Prince 5(4) with contact events (order 5, takes the state at the event from the dense output
//     of its whole step): [0, dt], [dt, 2 dt], [2 dt, 3 dt] (whole), then [2.5 dt, 3.5 dt] to [4.5 dt,
//     5.5 dt] and [5.5 dt, 6 dt]: sum h^6 = dt^6 (6 + 1 / 2^6), sum h = 6.5 dt.
// The event is located to about 16 u of t, and a retake that lands short of the crossing by round-off
// adds a step of that length; the sums are required to 1e-9 relative (far above both, far below the
// 2^-7 = 8e-3 that a wrongly counted step would change).
#include <gtest/gtest.h>

#include <cmath>

#include "arkode_stepper.hpp"
#include "make_stepper.hpp"
#include "test_support.hpp"

namespace dem2d {
namespace {

struct HeadOn {
  testing::SceneBuilder sb;
  double dt = 0.0;
  HeadOn() {
    Material& m = sb.scene.material;
    m.normal_stiffness_n_m = 1e6;
    m.shear_stiffness_n_m = 0.5e6;
    m.normal_damping_ratio = 0.0;
    m.shear_damping_ratio = -1.0;
    m.shear_damping_n_s_m = 0.0;
    m.friction_angle_deg = 0.0;
    sb.scene.domain = {-50.0, 50.0, -50.0, 50.0};
    sb.scene.gravity_m_s2 = {0.0, 0.0};
    const double r = 0.05, v0 = 0.1;
    const double mass = m.density_kg_m3 * M_PI * r * r;
    dt = M_PI / std::sqrt(2.0 * m.normal_stiffness_n_m / mass) / 40.0;
    const double gap = 2.0 * v0 * 2.5 * dt;
    sb.disc({-r - 0.5 * gap, 0.0}, r, {v0, 0.0});
    sb.disc({r + 0.5 * gap, 0.0}, r, {-v0, 0.0});
    sb.finalize();
  }
  ArkodeCounters run(const char* table, EventMode events) const {
    StepperChoice c;
    c.integrator = "arkode";
    c.table = table;
    c.events = events;
    c.dt_s = dt;
    ArkodeStepper st(sb.scene, sb.state(), c);
    st.advance_to(6);
    return st.counters();
  }
};

TEST(ArkodeStepPower, SumsOverTheStepsKeptMatchTheClosedFormStepLengths) {
  const HeadOn k;
  const double dt = k.dt;
  struct Case {
    const char* table;
    EventMode events;
    int q;
    double power_in_dt, length_in_dt;  // sum h^(q+1) / dt^(q+1), sum h / dt
  };
  const Case cases[] = {
      {"classic-rk4", EventMode::none, 4, 6.0, 6.0},
      {"ARKODE_VERNER_8_5_6", EventMode::none, 6, 6.0, 6.0},
      {"ARKODE_VERNER_8_5_6", EventMode::contacts, 6, 5.0 + 2.0 / 128.0, 6.0},
      {"ARKODE_DORMAND_PRINCE_7_4_5", EventMode::contacts, 5, 6.0 + 1.0 / 64.0, 6.5},
  };
  for (const Case& c : cases) {
    const ArkodeCounters n = k.run(c.table, c.events);
    EXPECT_EQ(n.events, c.events == EventMode::none ? 0 : 1) << c.table;
    EXPECT_NEAR(n.step_power_sum / std::pow(dt, c.q + 1) / c.power_in_dt, 1.0, 1e-9) << c.table;
    EXPECT_NEAR(n.step_length_sum / dt / c.length_in_dt, 1.0, 1e-9) << c.table;
  }
}

}  // namespace
}  // namespace dem2d
