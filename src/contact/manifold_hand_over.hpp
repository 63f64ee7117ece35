// Hand-over of shear history within a manifold pair (polygon-polygon, polygon-segment;
// convex_manifold.hpp), increment form. The pair's two slots are its points in the order of t, and one
// touching can pass from one slot to the other, or be one point and then two that coincide, so its shear
// spring and the forces the trapezoid still owes (energy_ledger.hpp) move with it. The stored shear energy
// of the pair, sum_i w_i ks u_i^2 / 2, is kept across each hand-over:
//  - merge: two coincident points (weight 1/2 each, convex_manifold.hpp) become one point of weight 1
//    (the other slot has no point). Their energy ks (u0^2 + u1^2) / 4 is kept by the lone point's
//    u = sign(u0 + u1) sqrt((u0^2 + u1^2) / 2) (the mean would lose ks (u0 - u1)^2 / 8), which is their
//    shear force's mean when u0 = u1; the forces owed are summed;
//  - split: a lone point (weight 1) becomes two coincident ones of weight w = 1/2, the new one in the slot
//    without history (born_beside): the old one keeps its u and the new one starts from u sqrt(1 / w - 1),
//    u at w = 1/2, so ks u^2 / 2 is kept (a new spring from zero would lose half of it); the forces owed
//    are shared in the ratio of the two springs;
//  - move: a point left its slot while the other slot, without history, came into contact (a corner that
//    stays on a face while the incident edge turns from one side of it to the other changes slots so).
//    (A point that lifts off as the other lands within the same step is taken for one touching too; both
//    carry little force then.)
// The rate form keeps u_s in the integrator's state and does no hand-over. The rolling part's history moves
// as the shear spring's on a move, and stays with its slot on a merge or a split: a point's rolling spring
// is not shared (force_evaluation.cpp, apply_slot), so a copy would double its energy.
#pragma once

#include <cmath>
#include <initializer_list>

#include "contact/contact_history.hpp"
#include "contact/part_rolling.hpp"
#include "detection/narrow_phase.hpp"

namespace dem2d {

// Whether the new point of a split is born where the lone one is: both weights 1/2 (the shared
// stiffness's smoothstep at L / L0 below 1e-3) and the same overlap (to 1e-9 of it). A partner that was
// already a point of the manifold, out of contact, and now touches starts from zero instead (its weight
// and the touching one's do not change, so the energy is continuous): two points that close share their
// overlap, and touch together.
inline bool born_beside(const ContactPoint& kept, const ContactPoint& born) {
  constexpr double kCoincidentWeight = 0.5 + 1e-6;
  return kept.stiffness_weight <= kCoincidentWeight && born.stiffness_weight <= kCoincidentWeight &&
         std::abs(born.overlap_m - kept.overlap_m) <= 1e-9 * kept.overlap_m;
}

inline void hand_over_manifold(const ContactPoint* cp, ContactHistory* prev, RollingHistory* rolling) {
  const bool had[2] = {has_history(prev[0]), has_history(prev[1])};
  for (int keep = 0; keep < 2; ++keep) {
    const int other = 1 - keep;
    if (cp[other].overlap_m == kNoContact && had[other] && cp[keep].overlap_m != kNoContact) {
      if (had[keep]) {
        const double u0 = prev[keep].shear.displacement_m, u1 = prev[other].shear.displacement_m;
        const double magnitude = std::sqrt(0.5 * (u0 * u0 + u1 * u1));
        const double sum = u0 + u1;
        prev[keep].shear.displacement_m = sum > 0.0 || (sum == 0.0 && u0 >= 0.0) ? magnitude : -magnitude;
        prev[keep].dashpot.normal_force_n += prev[other].dashpot.normal_force_n;
        prev[keep].dashpot.shear_force_n += prev[other].dashpot.shear_force_n;
        prev[keep].shear.spring_force_n += prev[other].shear.spring_force_n;
      } else {
        prev[keep] = prev[other];
        rolling[keep] = rolling[other];
      }
      prev[other] = ContactHistory{};
      rolling[other] = RollingHistory{};
      return;
    }
  }
  for (int from = 0; from < 2; ++from) {
    const int to = 1 - from;
    if (!had[from] || had[to] || !(cp[to].overlap_m > 0.0)) continue;
    if (!(cp[from].overlap_m > 0.0)) {
      prev[to] = prev[from];
      prev[from] = ContactHistory{};
      rolling[to] = rolling[from];
      rolling[from] = RollingHistory{};
      return;
    }
    if (born_beside(cp[from], cp[to])) {
      // w (u^2 + u_new^2) = u^2: u_new = r u, r = sqrt(1 / w - 1) (1 where w = 1/2); the forces owed are
      // shared as the springs' are.
      const double w = cp[from].stiffness_weight;
      const double r = std::sqrt(1.0 / w - 1.0);
      ContactHistory& h = prev[from];
      prev[to] = h;
      prev[to].shear.displacement_m *= r;
      const double kept = 1.0 / (1.0 + r), born = r / (1.0 + r);
      for (double* f : {&h.dashpot.normal_force_n, &h.dashpot.shear_force_n, &h.shear.spring_force_n})
        *f *= kept;
      for (double* f : {&prev[to].dashpot.normal_force_n, &prev[to].dashpot.shear_force_n,
                        &prev[to].shear.spring_force_n})
        *f *= born;
      return;
    }
  }
}

}  // namespace dem2d
