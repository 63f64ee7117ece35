// The hand-over of shear history within a manifold pair (src/contact/manifold_hand_over.hpp) across the
// switch between one lone point and two coincident ones (a vertex on a vertex whose cores come into
// contact or part: convex_manifold.hpp, steps 4 and 5).
//
// Physics held to: the shear springs are elastic, so across a change of the manifold that leaves the
// geometry where it was (the points coincide before and after) their stored energy
//   E_t = sum over points of w_i ks u_i^2 / 2   (w: the point's stiffness weight)
// must not jump: the switch does no work. Two coincident points have w = 1/2 each, a lone point w = 1.
// E_t after the hand-over is held to E_t before to 1e-12 of it (a square root's rounding). The forces the
// trapezoid still owes (energy_ledger.hpp) must keep their sum over the pair, to 1e-12.
#include <gtest/gtest.h>

#include <cmath>

#include "contact/manifold_hand_over.hpp"

namespace dem2d {
namespace {

constexpr double kShearStiffness = 5e7;  // N/m, the ballast's

ContactPoint point(double weight) {
  ContactPoint c;
  c.overlap_m = 1e-3;
  c.stiffness_weight = weight;
  return c;
}

ContactHistory sticking(double u_m, double weight) {
  ContactHistory h;
  h.shear.displacement_m = u_m;
  h.shear.spring_force_n = -weight * kShearStiffness * u_m;
  h.dashpot.normal_force_n = 3.0 * weight;
  h.dashpot.shear_force_n = -2.0 * weight;
  return h;
}

double shear_energy(const ContactHistory* h, const ContactPoint* cp) {
  double e = 0.0;
  for (int s = 0; s < 2; ++s)
    if (cp[s].overlap_m != kNoContact)
      e += 0.5 * cp[s].stiffness_weight * kShearStiffness * h[s].shear.displacement_m *
           h[s].shear.displacement_m;
  return e;
}

double owed_spring_force(const ContactHistory* h) {
  return h[0].shear.spring_force_n + h[1].shear.spring_force_n;
}

// Two coincident points with different springs (their tangential rates differed a little while apart)
// merge into the lone point of a vertex pressed into a vertex.
TEST(ManifoldHandOver, MergeOfCoincidentPointsKeepsTheShearEnergy) {
  for (const double u1 : {3e-5, -1e-5, 0.0}) {
    ContactHistory h[2] = {sticking(2e-5, 0.5), sticking(u1, 0.5)};
    const ContactPoint before[2] = {point(0.5), point(0.5)};
    const double e_before = shear_energy(h, before);
    const double force_before = owed_spring_force(h);
    ContactPoint after[2] = {point(1.0), ContactPoint{}};
    RollingHistory rolling[2];
    hand_over_manifold(after, h, rolling);
    EXPECT_NEAR(shear_energy(h, after), e_before, 1e-12 * e_before) << "u1 = " << u1;
    EXPECT_NEAR(owed_spring_force(h), force_before, 1e-12 * std::abs(force_before));
    EXPECT_FALSE(has_history(h[1]));
  }
}

// The lone point of a vertex pressed into a vertex becomes two coincident points as the cores part (weight
// 1/2, or 0.5 + 5e-7 at L / L0 = 6e-4): the new one (no history) and the old one share its spring.
TEST(ManifoldHandOver, SplitIntoCoincidentPointsKeepsTheShearEnergy) {
  for (const int lone : {0, 1})
    for (const double w : {0.5, 0.5 + 5e-7}) {
      ContactHistory h[2];
      h[lone] = sticking(2.5e-5, 1.0);
      ContactPoint before[2] = {point(1.0), point(1.0)};
      before[1 - lone] = ContactPoint{};
      const double e_before = shear_energy(h, before);
      const double force_before = owed_spring_force(h);
      const double normal_dashpot_before = h[0].dashpot.normal_force_n + h[1].dashpot.normal_force_n;
      const ContactPoint after[2] = {point(w), point(w)};
      RollingHistory rolling[2];
      hand_over_manifold(after, h, rolling);
      EXPECT_NEAR(shear_energy(h, after), e_before, 1e-12 * e_before) << "lone slot " << lone << ", w " << w;
      EXPECT_NEAR(owed_spring_force(h), force_before, 1e-12 * std::abs(force_before));
      EXPECT_NEAR(h[0].dashpot.normal_force_n + h[1].dashpot.normal_force_n, normal_dashpot_before, 1e-12);
    }
}

// A partner that was a point of the manifold out of contact and now touches, away from the point (weight
// 0.8) or close to it (0.505, less deep), starts its own spring from zero: the weights did not change, so
// the touching point's energy is the pair's, unchanged.
TEST(ManifoldHandOver, PartnerLandingStartsFromZero) {
  for (const double w : {0.8, 0.505}) {
    ContactHistory h[2] = {sticking(2e-5, w), ContactHistory{}};
    ContactPoint cp[2] = {point(w), point(w)};
    cp[1].overlap_m = 0.9 * cp[0].overlap_m;
    const double e_before = shear_energy(h, cp);
    RollingHistory rolling[2];
    hand_over_manifold(cp, h, rolling);
    EXPECT_EQ(h[1].shear.displacement_m, 0.0);
    EXPECT_DOUBLE_EQ(shear_energy(h, cp), e_before);
  }
}

}  // namespace
}  // namespace dem2d
