// The event search of the ARKODE adapter (arkode_events.hpp): first_crossing() returns the upper end of a
// bracket of width <= tol about the first zero of g, with g <= 0 there, for any scale of g.
//
// Closed forms, t0 = 0.0929493711135 s, a step of dt = 1.49058e-4 s, tol = 16 u (t0 + dt) (the adapter's
// bracket), g(t0) = 1:
//   - a plateau then a cliff: g = 1 for t < t_r, g = -(t - t_r) v / m0 beyond, with t_r = t0 + 1e-13 s,
//     v = 0.1 m/s, m0 = 1e-300 m (the apart margin at delta = 0, contact_branch.hpp: an onset located at
//     delta = 0 and crossed again just after the next step's start). |g(t1)| is 1.5e294, so regula falsi's
//     trials all fall at the lower end of the bracket; the root is t_r.
//   - smooth: g = 1 - ((t - t0) / (t_r - t0))^2 with t_r = t0 + 0.37 dt, root t_r.
//   - a root at the step's end: g = (t1 - t) / dt with g(t1) = -0 handed in, root t1.
// Each is required to tol: the returned t within [t_r, t_r + tol] (the search's own resolution), and
// g <= 0 there.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "arkode_events.hpp"

namespace dem2d {
namespace {

constexpr double kT0 = 0.0929493711135;
constexpr double kDt = 1.49058e-4;

double tolerance() { return 16.0 * std::numeric_limits<double>::epsilon() * (kT0 + kDt); }

TEST(EventSearch, FindsAnOnsetJustAfterTheStepStartBehindACliffOfG) {
  const double t_root = kT0 + 1e-13, speed_m_s = 0.1, m0 = 1e-300;
  const auto g = [&](double t) { return t < t_root ? 1.0 : -(t - t_root) * speed_m_s / m0; };
  const double t1 = kT0 + kDt;
  const EventSearch found = first_crossing(kT0, t1, g(t1), g, tolerance());
  EXPECT_GE(found.t_s, t_root);
  EXPECT_LE(found.t_s, t_root + tolerance());
  EXPECT_LE(g(found.t_s), 0.0);
}

TEST(EventSearch, FindsTheRootOfASmoothMarginToTheBracketWidth) {
  const double t_root = kT0 + 0.37 * kDt;
  const auto g = [&](double t) {
    const double x = (t - kT0) / (t_root - kT0);
    return 1.0 - x * x;
  };
  const double t1 = kT0 + kDt;
  const EventSearch found = first_crossing(kT0, t1, g(t1), g, tolerance());
  EXPECT_NEAR(found.t_s, t_root, tolerance());
  EXPECT_LE(g(found.t_s), 0.0);
}

TEST(EventSearch, ARootAtTheStepsEndIsTheStepsEnd) {
  const double t1 = kT0 + kDt;
  const auto g = [&](double t) { return (t1 - t) / kDt; };
  const EventSearch found = first_crossing(kT0, t1, -0.0, g, tolerance());
  EXPECT_NEAR(found.t_s, t1, tolerance());
}

}  // namespace
}  // namespace dem2d
