// Tangential part of the contact model: a linear shear spring on the accumulated tangential
// displacement u_s, capped by Coulomb friction (Cundall & Strack 1979; the PFC linear model with slip).
// u_s is a scalar along the current tangent t, so it turns with the contact frame (the 2-D form of
// "rotating the shear force with the contact plane", PFC).
//
//   trial        F_trial = -ks u_s + F_t,d   (F_t,d the shear dashpot of part_damping.hpp)
//   stick        |F_trial| <= mu F_n^+: F_s = F_trial
//   slide        otherwise F_s = mu F_n^+ sign(F_trial); the dashpot is inactive and the whole force sits
//                in the spring
//   increment form (central difference): u_s = u_s,prev + v_t dt, and while sliding the spring is put
//                back on the cap, u_s = -F_s / ks, so no energy is stored beyond it
//   rate form (ARKODE): u_s is a state and the branch is frozen over each step (contact_branch.hpp):
//                sticking, F_s = F_trial and du_s/dt = v_t, whatever |F_trial| becomes within the step;
//                or sliding with the sign s fixed at the step's start, F_s = s cap and the spring riding
//                the cap, du_s/dt = -s dcap/dt / ks. The right-hand side takes dcap/dt as mu kn delta_dot
//                (the normal spring's rate, part_normal.hpp; 0 on a clipped normal branch): it omits the
//                cn d(delta_dot)/dt part, which needs the bodies' accelerations, so after every accepted
//                step the stepper projects a sliding spring onto the cap, u_s = -F_s / ks
//                (projected_shear), exactly what the increment form stores, and books the change of spring
//                energy as slip. A sticking spring is left as it is. The slide -> stick margin below needs
//                the whole rate (with cn > 0 the part left out is O(1), not O(dt)): with every event
//                located the stepper gives it d(delta_dot)/dt from the accelerations of a pass of its own
//                (LawKinematics::separation_acceleration_m_s2, contact_branch.hpp).
//   switches     each with a margin that is positive while the branch holds (the stepper's event root
//                when it crosses 0):
//                  stick -> slide   cap - |F_trial|                  (|F_trial| reaches the cap)
//                  slide -> stick   -s v_slip, v_slip = v_t - du_s/dt (the slip power -F_s v_slip turns)
//                a zero cap (mu = 0, or a clipped normal force) is always sliding: with mu = 0, u_s stays 0
//                and no slip is booked.
//
// Power it takes out, defined here once for every path (docs/verification.md sec. 4):
//   stored          ks u_s^2 / 2 (the ledger's `spring`)
//   rate form       slip power P_slip = -F_s v_t - ks u_s du_s/dt while sliding, what is left of the
//                   contact's tangential power after the spring, so d/dt(ks u_s^2 / 2) + cs v_t^2 [stick] +
//                   P_slip [slide] = -F_s v_t exactly and the ledger closes to the integrator's accuracy
//   increment form  PFC's slip increment, the trapezoid of the spring force over the part of the
//                   tangential displacement not stored: W = (F_s,prev + F_s) / 2 (v_t dt - (u_s - u_s,prev)),
//                   and for a contact that has just ended (the spring lets go) F_s,prev / 2 (v_t dt +
//                   u_s,prev) (the ledger's `slip` grows by -W)
//
// History it keeps (increment form): u_s and the spring force of the last committed step. ODE states it
// adds under ARKODE: one per slot, u_s. Its branch: sticking or sliding (coulomb_sticks in the increment
// form); the rate form's frozen branch is two bits of the slot's branch byte (contact_branch.hpp):
// sliding, and the sign of the sliding force.
#pragma once

#include "contact/lane_math.hpp"

namespace dem2d {

struct ShearHistory {
  double displacement_m = 0.0;  // u_s
  double spring_force_n = 0.0;  // the spring's force (the whole shear force while sliding)
};

struct TangentialPart {
  static constexpr int history_fields = 2;  // ShearHistory
  static constexpr int slot_states = 1;     // u_s
};

// The branch: the trial force within the cap.
template <typename R>
DEM2D_PART MaskOf<R> coulomb_sticks(const R& trial_n, const R& cap_n) {
  return abs_of(trial_n) <= cap_n;
}

template <typename R>
DEM2D_PART R coulomb_cap(const R& mu, const R& normal_force_n) {
  return mu * positive_part(normal_force_n);
}

template <typename R>
struct ShearForce {
  R total_n;    // on B along t (0 without a tangential law)
  R spring_n;   // the spring's force: -ks u_s sticking, the whole force sliding
  R damping_n;  // the applied dashpot force: F_t,d sticking, 0 sliding
  R slide_n;    // mu F_n^+ sign(trial), the force were it sliding
  MaskOf<R> stick;
  MaskOf<R> sliding;  // active and not sticking
};

// The Coulomb split of the spring at u_s with the dashpot force dashpot_n. active: the slot has a
// tangential law (mu > 0 or ks > 0; not a frictionless wall).
template <typename R, typename Mask>
DEM2D_PART ShearForce<R> shear_force(const R& ks, const R& shear_m, const R& dashpot_n, const R& cap_n,
                                     const Mask& active) {
  ShearForce<R> f;
  const R spring = -ks * shear_m;
  const R trial = spring + dashpot_n;
  f.stick = coulomb_sticks(trial, cap_n);
  f.slide_n = copysign_of(cap_n, trial);
  f.total_n = select(active, select(f.stick, trial, f.slide_n), R{});
  f.spring_n = select(active, select(f.stick, spring, f.slide_n), R{});
  f.damping_n = select(active, select(f.stick, dashpot_n, R{}), R{});
  f.sliding = both(active, negated(f.stick));
  return f;
}

// Increment form: u_s after the step, on the cap while sliding (0 without a spring, ks = 0).
template <typename R, typename Mask>
DEM2D_PART R shear_displacement_after(const ShearForce<R>& f, const R& shear_m, const R& ks,
                                      const Mask& has_spring, const Mask& active) {
  const R on_cap = select(has_spring, -f.slide_n / ks, R{});
  return select(active, select(f.stick, shear_m, on_cap), R{});
}

template <typename R>
DEM2D_PART R shear_spring_energy(const R& ks, const R& shear_m) {
  return 0.5 * ks * shear_m * shear_m;
}

// Increment form: the slip work over the step ending here, and that of a contact that has just ended.
template <typename R>
DEM2D_PART R slip_work(const R& prev_spring_n, const R& spring_n, const R& tangential_velocity_m_s,
                       const R& dt_s, const R& shear_m, const R& prev_shear_m) {
  return 0.5 * (prev_spring_n + spring_n) * (tangential_velocity_m_s * dt_s - (shear_m - prev_shear_m));
}
template <typename R>
DEM2D_PART R slip_work_ended(const R& prev_spring_n, const R& tangential_velocity_m_s, const R& dt_s,
                             const R& prev_shear_m) {
  return 0.5 * prev_spring_n * (tangential_velocity_m_s * dt_s + prev_shear_m);
}

// Rate form, frozen branch (header comment): the force of a sticking (slide false) or sliding spring with
// the sign of the step's start. active: a tangential law and in contact.
template <typename R, typename Mask, typename SlideMask>
DEM2D_PART ShearForce<R> frozen_shear_force(const R& ks, const R& shear_m, const R& dashpot_n, const R& cap_n,
                                            const SlideMask& slide, const R& sign, const Mask& active) {
  ShearForce<R> f;
  const R spring = -ks * shear_m;
  const R trial = spring + dashpot_n;
  f.stick = negated(slide);
  f.slide_n = sign * cap_n;
  f.total_n = select(active, select(slide, f.slide_n, trial), R{});
  f.spring_n = select(active, select(slide, f.slide_n, spring), R{});
  f.damping_n = select(active, select(slide, R{}, dashpot_n), R{});
  f.sliding = both(active, slide);
  return f;
}

// Sliding: the rate at which the spring rides a cap that changes at cap_rate (0 without a spring).
template <typename R, typename Mask>
DEM2D_PART R ride_rate(const R& sign, const R& cap_rate_n_s, const R& ks, const Mask& has_spring) {
  return select(has_spring, -sign * cap_rate_n_s / ks, R{});
}

// The switches' margins (positive while the branch holds).
template <typename R>
DEM2D_PART R stick_margin(const R& cap_n, const R& trial_n) {
  return cap_n - abs_of(trial_n);
}
template <typename R>
DEM2D_PART R slide_margin(const R& sign, const R& tangential_velocity_m_s, const R& ride_m_s) {
  return -sign * (tangential_velocity_m_s - ride_m_s);
}

template <typename R>
struct TangentialBranch {
  MaskOf<R> slide;
  R sign;  // of the sliding force, +1 or -1
};

// The tangential branch at an accepted state, from the branch the step ran on (was_touching: it was in
// contact; was_slide, was_sign). With friction (mu > 0):
//   new contact        sticks if |F_trial| < cap, else slides
//   sticking           slides once |F_trial| >= cap
//   sliding            sticks once its margin -s v_slip is <= 0 on a positive normal branch;
//                      on a clipped one (cap 0) it keeps sliding
// without friction (a zero cap) it always slides. A new slide takes the sign of F_trial (against v_t when
// F_trial is 0). ride_was: du_s/dt of a slide with was_sign on this state's normal branch.
template <typename R, typename M>
DEM2D_PART TangentialBranch<R> decide_tangential(const M& was_touching, const M& was_slide, const R& was_sign,
                                                 const R& trial_n, const R& cap_n,
                                                 const R& tangential_velocity_m_s, const R& ride_was_m_s,
                                                 const M& positive, const M& friction) {
  const R one = R{} + 1.0;
  const R against = select(tangential_velocity_m_s > 0.0, -one, one);
  const R fresh_sign = select(trial_n != 0.0, copysign_of(one, trial_n), against);
  const M stick_ok = abs_of(trial_n) < cap_n;
  const M keeps_sliding =
      either(negated(positive), slide_margin(was_sign, tangential_velocity_m_s, ride_was_m_s) > 0.0);
  const M leaves_stick = negated(stick_ok);
  const M slide_if_touching = select(was_slide, keeps_sliding, leaves_stick);
  TangentialBranch<R> t;
  t.slide = either(negated(friction), select(was_touching, slide_if_touching, negated(stick_ok)));
  const M same_slide = both(was_touching, both(was_slide, t.slide));
  t.sign = select(friction, select(same_slide, was_sign, fresh_sign), one);
  return t;
}

// The rate form's projection after an accepted step: u_s' = 0 where the spring lets go (no tangential
// law, no spring, or apart: keep false), -F_s / ks on the cap while sliding, u_s while sticking.
template <typename R, typename Mask, typename StickMask>
DEM2D_PART R projected_shear(const StickMask& stick, const R& total_n, const R& shear_m, const R& ks,
                             const Mask& keep) {
  return select(keep, select(stick, shear_m, -total_n / ks), R{});
}
// The spring energy the projection releases, ks (u_s^2 - u_s'^2) / 2 (booked as slip).
template <typename R>
DEM2D_PART R projection_release(const R& ks, const R& shear_m, const R& projected_m) {
  return 0.5 * ks * (shear_m * shear_m - projected_m * projected_m);
}

}  // namespace dem2d
