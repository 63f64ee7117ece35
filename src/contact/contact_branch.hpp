// The branches of a contact, frozen over each step of the rate form (ARKODE), so that the right-hand side
// is smooth inside every step and changes only between steps or at located events.
//
// A slot's branch is one byte, a field per part of the contact model (contact_law.hpp):
//
//   bit  name                 part        meaning while set
//   0    kBranchContact       geometry    in contact: the force law applies, also where the overlap has
//                                         turned <= 0 within the step (its smooth continuation); clear:
//                                         apart, no force even where the overlap is > 0
//   1    kBranchPositive      damping     the normal total kn delta + cn delta_dot is taken as it is, and
//                                         the Coulomb cap is mu times it; clear: clipped (0 with
//                                         material.clip_tension, and a zero cap)
//   2    kBranchSlide         tangential  sliding on the cap; clear: sticking
//   3    kBranchNegative      tangential  the sliding force is -cap (else +cap)
//   4-7  (free)                           for parts to come (a rolling spring's yield and its sign)
//
// Each switch has a margin, positive while its branch holds and <= 0 exactly where the decision flips it
// (branch_margins):
//
//   switch                    margin (branch held)                  located by arkode.events
//   contact onset/separation  -delta apart, delta in contact        contacts, all
//   normal clip               the trial total, minus it clipped     all (when cn > 0 and it matters:
//                                                                   clip, or friction)
//   stick -> slide            mu F_n - |F_trial|                    all (with friction)
//   slide -> stick            -s v_slip                             all (with friction)
//
// An apart slot at delta = 0 stays apart, and a clipped one at a trial total of 0 stays clipped, so there
// the margin is a tiny positive number, not -0 (the overlap, a difference of two lengths near 2 r, is
// exactly 0 for a stretch of time of about ulp(2 r) / v, on which a located onset may land).
//
// After an accepted step the stepper decides the branches of the new state (decide_branch): every switch
// whose margin has reached 0 flips, a located event flips, and the tangential part's Coulomb projection
// puts a sliding spring on the cap (part_tangential.hpp). Within a step the ledger's powers are those of
// the frozen branch, so the ledger closes to the integrator's accuracy on every piece, and the projection
// books what it releases: whatever the branches do, nothing goes unbooked but the spring energy
// kn delta^2 / 2 of a contact switched on or off away from delta = 0 (a missed onset or separation).
//
// With no branch given (a null ForceRequest::branch), a pass takes the natural branch of the state:
// in contact where delta > 0, positive where the trial total is > 0, sticking where |F_trial| < cap.
#pragma once

#include <cstdint>

#include "contact/contact_law.hpp"

namespace dem2d {

inline constexpr std::uint8_t kBranchContact = 1;
inline constexpr std::uint8_t kBranchPositive = 2;
inline constexpr std::uint8_t kBranchSlide = 4;
inline constexpr std::uint8_t kBranchNegative = 8;
// The switches of a slot, one bit each (BranchDecision::held and crossed).
inline constexpr std::uint8_t kSwitchContact = 1;
inline constexpr std::uint8_t kSwitchNormal = 2;
inline constexpr std::uint8_t kSwitchTangential = 4;
// The rolling part's branch (part_rolling.hpp, frozen by the ARKODE adapter as ForceRequest::rolling_mode):
// its switch is located by the adapter (ArkodeEvent::switches), it has no margin of branch_margins.
inline constexpr std::uint8_t kSwitchRolling = 8;
// Margins per slot, in this order (a slot's margins are margins[3 k + i]).
inline constexpr int kMarginsPerSlot = 3;

template <typename R>
struct LawBranch {
  MaskOf<R> contact;
  MaskOf<R> positive;
  MaskOf<R> slide;
  R sign;  // of the sliding force
};

inline LawBranch<double> branch_of(std::uint8_t b) {
  return {(b & kBranchContact) != 0, (b & kBranchPositive) != 0, (b & kBranchSlide) != 0,
          (b & kBranchNegative) != 0 ? -1.0 : 1.0};
}
inline std::uint8_t branch_byte(const LawBranch<double>& b) {
  return static_cast<std::uint8_t>((b.contact ? kBranchContact : 0) | (b.positive ? kBranchPositive : 0) |
                                   (b.slide ? kBranchSlide : 0) | (b.sign < 0.0 ? kBranchNegative : 0));
}

inline constexpr double kZeroMargin = 1e-300;  // the margin of an apart slot at delta = 0 (above)

template <typename R>
struct LawMargins {
  R contact;
  R normal;
  R tangential;
};

// The quantities the frozen law, its margins and the decision share.
template <typename R>
struct BranchTerms {
  R spring_n;  // kn delta
  FrozenNormal<R> normal;
  R cap_n;         // mu times the trial total on a positive branch, 0 on a clipped one
  R cap_rate_n_s;  // its rate as the sliding spring rides it: mu (kn delta_dot + cn delta_ddot), or 0
  R dashpot_t_n;   // -cs v_t
  R trial_t_n;     // -ks u_s - cs v_t
};
template <typename R, typename M>
DEM2D_PART BranchTerms<R> branch_terms(const LawCoefficients<R>& c, const LawKinematics<R>& k,
                                       const R& shear_m, const M& positive) {
  BranchTerms<R> t;
  t.spring_n = normal_spring_force(c.kn, k.overlap_m);
  t.normal = frozen_normal_dashpot(t.spring_n, c.cn, -k.dashpot_separation_rate_m_s, positive, c.clip);
  t.cap_n = c.mu * select(positive, t.normal.trial_n, R{});
  // d/dt (kn delta + cn delta_dot) with delta_dot = -v_n, delta_ddot = -dv_n/dt (part_normal.hpp)
  t.cap_rate_n_s = select(
      positive,
      c.mu * (normal_spring_rate(c.kn, k.separation_rate_m_s) - c.cn * k.separation_acceleration_m_s2), R{});
  t.dashpot_t_n = shear_dashpot_force(c.cs, k.dashpot_tangential_velocity_m_s);
  t.trial_t_n = -c.ks * shear_m + t.dashpot_t_n;
  return t;
}

// The margins of branch b at this state (the table above; 1 where a switch does not exist).
template <typename R>
DEM2D_PART LawMargins<R> branch_margins(const LawCoefficients<R>& c, const LawKinematics<R>& k,
                                        const R& shear_m, const LawBranch<R>& b) {
  const R one = R{} + 1.0;
  const BranchTerms<R> t = branch_terms(c, k, shear_m, b.positive);
  const R ride = ride_rate(b.sign, t.cap_rate_n_s, c.ks, c.has_spring);
  LawMargins<R> m;
  const R tiny = R{} + kZeroMargin;
  m.contact = select(b.contact, k.overlap_m, select(k.overlap_m == 0.0, tiny, -k.overlap_m));
  const MaskOf<R> normal_switch = both(b.contact, both(c.cn > 0.0, either(c.clip, c.friction)));
  const R clipped = select(t.normal.trial_n == 0.0, tiny, -t.normal.trial_n);
  m.normal = select(normal_switch, select(b.positive, t.normal.trial_n, clipped), one);
  const R tangential =
      select(b.slide, select(b.positive, slide_margin(b.sign, k.tangential_velocity_m_s, ride), one),
             stick_margin(t.cap_n, t.trial_t_n));
  m.tangential = select(both(b.contact, c.friction), tangential, one);
  return m;
}

// The rate form under branch b at the state's shear displacement shear_m (contact_law_rate's outputs).
template <typename R>
DEM2D_PART LawOutcome<R> contact_law_frozen(const LawCoefficients<R>& c, const LawKinematics<R>& k,
                                            const R& shear_m, const LawBranch<R>& b) {
  LawOutcome<R> o;
  const BranchTerms<R> t = branch_terms(c, k, shear_m, b.positive);
  o.normal_n = select(b.contact, t.normal.total_n, R{});
  o.normal_damping_n = select(b.contact, t.normal.damping_n, R{});
  o.normal_energy_j = select(b.contact, normal_spring_energy(c.kn, k.overlap_m), R{});
  const MaskOf<R> active = both(c.tangential, b.contact);
  o.shear = frozen_shear_force(c.ks, shear_m, t.dashpot_t_n, t.cap_n, b.slide, b.sign, active);
  o.shear_m = shear_m;
  const R ride = ride_rate(b.sign, t.cap_rate_n_s, c.ks, c.has_spring);
  o.shear_rate_m_s = select(active, select(b.slide, ride, k.tangential_velocity_m_s), R{});
  o.slip_power_w = select(
      o.shear.sliding, -o.shear.total_n * k.tangential_velocity_m_s - c.ks * shear_m * o.shear_rate_m_s, R{});
  o.damping_power_w =
      dashpot_power(o.normal_damping_n, k.separation_rate_m_s, o.shear.damping_n, k.tangential_velocity_m_s);
  o.shear_energy_j = shear_spring_energy(c.ks, select(active, shear_m, R{}));
  return o;
}

// Whether a contact has just stuck (slide -> stick, in contact before and after). Its spring is put on the
// cap it slid on (the ride in the right-hand side omits the cn d(delta_dot)/dt part of the cap's rate, so
// the spring drifts off the cap by O(dt) within a step, part_tangential.hpp), so the stick -> slide margin
// cap - |F_trial| starts at 0 (cs = 0) with a zero rate and, where the slide margin crossed 0 decreasing,
// a positive curvature: it is > 0 right after. It is held (an event may locate it) whatever the round-off
// makes of its sign at the switch itself.
template <typename R>
DEM2D_PART MaskOf<R> just_stuck(const LawBranch<R>& was, const LawBranch<R>& now) {
  return both(both(was.contact, now.contact), both(was.slide, negated(now.slide)));
}

// The branch of an accepted state (the header's rules), from the branch the step ran on: every switch whose
// margin is <= 0 here flips (a located event is taken just past its root, where its margin is <= 0).
// exists: the narrow phase found the contact point (false for a polygon's vertex sub-contact that has none).
// The new shear displacement is the tangential part's projection under the new branch: 0 apart or without a
// spring, on the cap sliding, kept sticking.
template <typename R>
struct LawDecision {
  LawBranch<R> branch;
  R shear_m;     // u_s'
  R released_j;  // ks (u_s^2 - u_s'^2) / 2, booked as slip
};
template <typename R, typename M>
DEM2D_PART LawDecision<R> decide_branch(const LawCoefficients<R>& c, const LawKinematics<R>& k,
                                        const R& shear_m, const LawBranch<R>& was, const M& exists) {
  LawDecision<R> d;
  LawBranch<R>& b = d.branch;
  b.contact = both(exists, k.overlap_m > 0.0);
  const R spring = normal_spring_force(c.kn, k.overlap_m);
  const R trial_n = spring + c.cn * (-k.dashpot_separation_rate_m_s);
  const MaskOf<R> kept = both(was.contact, b.contact);
  b.positive = both(b.contact, either(negated(c.cn > 0.0), trial_n > 0.0));
  const BranchTerms<R> t = branch_terms(c, k, shear_m, b.positive);
  const R ride_was = ride_rate(was.sign, t.cap_rate_n_s, c.ks, c.has_spring);
  const MaskOf<R> active = both(c.tangential, b.contact);
  const TangentialBranch<R> tb =
      decide_tangential(kept, was.slide, was.sign, t.trial_t_n, t.cap_n, k.tangential_velocity_m_s, ride_was,
                        b.positive, c.friction);
  const R one = R{} + 1.0;
  b.slide = both(active, tb.slide);
  b.sign = select(active, tb.sign, one);
  // A contact that has just stuck keeps the spring on the cap it slid on (stuck_on_cap()): projected as
  // sliding, then sticking.
  const MaskOf<R> stuck = just_stuck(was, b);
  d.shear_m =
      projected_shear(both(negated(b.slide), negated(stuck)), select(stuck, was.sign, b.sign) * t.cap_n,
                      shear_m, c.ks, both(active, c.has_spring));
  d.released_j = projection_release(select(c.tangential, c.ks, R{}), shear_m, d.shear_m);
  return d;
}

// The natural branch of a state (no branch given): a decision from "apart" at u_s, without projecting.
template <typename R, typename M>
DEM2D_PART LawBranch<R> natural_branch(const LawCoefficients<R>& c, const LawKinematics<R>& k,
                                       const R& shear_m, const M& exists) {
  const M no = both(exists, negated(exists));
  const R one = R{} + 1.0;
  return decide_branch(c, k, shear_m, LawBranch<R>{no, no, no, one}, exists).branch;
}

}  // namespace dem2d
