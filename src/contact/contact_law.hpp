// The contact model: a linear spring-dashpot in the normal direction and a linear spring-dashpot on the
// accumulated tangential displacement, capped by Coulomb friction (Cundall & Strack 1979, "A discrete
// numerical model for granular assemblies", Geotechnique 29(1); the PFC linear model), composed of parts
// that are each written once (docs/model.md):
//
//   normal      part_normal.hpp       linear spring, its stored energy and rate
//   damping     part_damping.hpp      normal and shear dashpots, tension clip, their dissipation
//   tangential  part_tangential.hpp   Coulomb-capped shear spring, increment and rate forms, slip
//   rolling     part_rolling.hpp      elastic-plastic rolling spring and dashpot (Ai et al. 2011, model C)
//
// and, for the rate form, the branches each part freezes over a step (contact_branch.hpp).
//
// Every path of the force pass (generic, circle, plain-disc kernel, AVX2 lanes; increment and rate form)
// calls contact_law_increment() below / contact_law_frozen() of contact_branch.hpp on its number type
// (lane_math.hpp), so the law and its ledger terms exist once and every path gives the same bits.
//
// Sign conventions, for the pair (A, B) with unit normal n from A to B and tangent t = perp(n):
//   v_rel  = velocity of B's material point at the contact minus A's
//   separation rate v_n = dot(v_rel, n); overlap rate delta_dot = -v_n
//   tangential velocity v_t = dot(v_rel, t)
//   forces are those ON B, along n and t; A receives the opposite.
#pragma once

#include "contact/lane_math.hpp"
#include "contact/part_damping.hpp"
#include "contact/part_normal.hpp"
#include "contact/part_rolling.hpp"
#include "contact/part_tangential.hpp"

namespace dem2d {

// The two forms of the shear spring: increment (central difference: u_s,new = u_s,committed + v_t dt)
// and rate (ARKODE: u_s is a state, du_s/dt is returned).
enum class ShearForm { increment, rate };

// One slot's coefficients (walls: frictionless, undamped, the wall stiffness; force_evaluation.hpp).
struct ContactCoefficients {
  double normal_stiffness_n_m = 0.0;  // kn
  double normal_damping_n_s_m = 0.0;  // cn
  double shear_stiffness_n_m = 0.0;   // ks
  double shear_damping_n_s_m = 0.0;   // cs
  double friction_coefficient = 0.0;  // mu = tan(friction angle)
  bool clip_tension = true;
};

// The coefficients as the law reads them, for one slot or one lane of each.
template <typename R>
struct LawCoefficients {
  R kn, cn, ks, cs, mu;
  MaskOf<R> clip;        // clip the normal total at 0
  MaskOf<R> tangential;  // a tangential law: mu > 0 or ks > 0 (not on a frictionless wall)
  MaskOf<R> has_spring;  // ks > 0
  MaskOf<R> friction;    // a tangential law with mu > 0: the Coulomb switches exist (contact_branch.hpp)
};

inline LawCoefficients<double> law_coefficients(const ContactCoefficients& c) {
  const bool tangential = c.friction_coefficient > 0.0 || c.shear_stiffness_n_m > 0.0;
  return {c.normal_stiffness_n_m,
          c.normal_damping_n_s_m,
          c.shear_stiffness_n_m,
          c.shear_damping_n_s_m,
          c.friction_coefficient,
          c.clip_tension,
          tangential,
          c.shear_stiffness_n_m > 0.0,
          tangential && c.friction_coefficient > 0.0};
}

// Geometry and kinematics at the contact point.
template <typename R>
struct LawKinematics {
  R overlap_m;
  R separation_rate_m_s;      // v_n
  R tangential_velocity_m_s;  // v_t
  // What the dashpots see: central difference's extrapolated velocities (ForceRequest::dashpot_velocity),
  // or v_n and v_t themselves.
  R dashpot_separation_rate_m_s;
  R dashpot_tangential_velocity_m_s;
  // Rate form: dv_n/dt, the separation's acceleration along the trajectory (separation_accelerations() of
  // force_evaluation.hpp), from the bodies' accelerations; 0 where it is not known. The Coulomb cap's
  // rate, which a sliding spring rides, holds its cn part (contact_branch.hpp, branch_terms()).
  R separation_acceleration_m_s2 = R{};
};

// The history of the last committed step, as the law reads it (increment form).
template <typename R>
struct LawHistory {
  R normal_damping_n;  // DashpotHistory
  R shear_damping_n;
  R shear_spring_n;  // ShearHistory
  R shear_m;
};

template <typename R>
struct LawOutcome {
  R normal_n;          // applied total on B along n
  R normal_damping_n;  // its dashpot part
  ShearForce<R> shear;
  R shear_m;  // u_s after the evaluation: increment form the value to commit, rate form the state's
  // Stored energies (the ledger's `spring`): the normal spring, the shear spring.
  R normal_energy_j;
  R shear_energy_j;
  // Increment form: the work of the dashpots and of slip over the step (the ledger books minus it).
  R damping_work_j;
  R slip_work_j;
  // Rate form: du_s/dt, the dashpots' power on the relative motion, the slip power (while sliding).
  R shear_rate_m_s;
  R damping_power_w;
  R slip_power_w;
};

// The normal part and its dashpot, and the Coulomb cap they give the tangential part.
template <typename R>
DEM2D_PART void normal_law(const LawCoefficients<R>& c, const LawKinematics<R>& k, LawOutcome<R>& o) {
  const R spring = normal_spring_force(c.kn, k.overlap_m);
  const NormalDashpot<R> d = normal_dashpot(spring, c.cn, -k.dashpot_separation_rate_m_s, c.clip);
  o.normal_n = d.total_n;
  o.normal_damping_n = d.damping_n;
  o.normal_energy_j = normal_spring_energy(c.kn, k.overlap_m);
}

// Increment form (central difference): the step from the committed history prev over dt.
template <typename R>
DEM2D_PART LawOutcome<R> contact_law_increment(const LawCoefficients<R>& c, const LawKinematics<R>& k,
                                               const LawHistory<R>& prev, const R& dt_s) {
  LawOutcome<R> o;
  normal_law(c, k, o);
  const R trial_m = prev.shear_m + k.tangential_velocity_m_s * dt_s;
  const R dashpot = shear_dashpot_force(c.cs, k.dashpot_tangential_velocity_m_s);
  o.shear = shear_force(c.ks, trial_m, dashpot, coulomb_cap(c.mu, o.normal_n), c.tangential);
  o.shear_m = shear_displacement_after(o.shear, trial_m, c.ks, c.has_spring, c.tangential);
  o.shear_energy_j = shear_spring_energy(c.ks, o.shear_m);
  o.damping_work_j = dashpot_work(prev.normal_damping_n, o.normal_damping_n, prev.shear_damping_n,
                                  o.shear.damping_n, k.separation_rate_m_s, k.tangential_velocity_m_s, dt_s);
  o.slip_work_j = slip_work(prev.shear_spring_n, o.shear.spring_n, k.tangential_velocity_m_s, dt_s, o.shear_m,
                            prev.shear_m);
  return o;
}

// Increment form, a contact that has just ended: the force of the last committed step still does work
// over this step (the trapezoid's first half); the springs let go.
template <typename R>
struct EndedWork {
  R damping_work_j;
  R slip_work_j;
};
template <typename R>
DEM2D_PART EndedWork<R> contact_law_ended(const LawKinematics<R>& k, const LawHistory<R>& prev,
                                          const R& dt_s) {
  return {dashpot_work_ended(prev.normal_damping_n, prev.shear_damping_n, k.separation_rate_m_s,
                             k.tangential_velocity_m_s, dt_s),
          slip_work_ended(prev.shear_spring_n, k.tangential_velocity_m_s, dt_s, prev.shear_m)};
}

// Rate form (ARKODE): contact_law_frozen() of contact_branch.hpp, under the branch a stepper froze.

// The rolling part, where it acts (kRolling paths, or a slot whose RollingSlot has a stiffness): its
// kinematics are the relative rotation rate w_r = omega_A - omega_B (omega_A against a wall), and what the
// dashpot sees (central difference's extrapolated velocities).
template <typename R>
struct RollingKinematics {
  R rotation_rate_rad_s;
  R dashpot_rotation_rate_rad_s;
};

template <typename R>
struct RollingOutcome {
  RollingMoment<R> moment;  // on A; B gets minus it
  R angle_rad;              // theta_r after the evaluation (increment: to commit; rate: the state's)
  R energy_j;               // stored
  R damping_work_j;         // increment form: the dashpot's and the plastic work over the step
  R plastic_work_j;
  R rate_rad_s;  // rate form: d theta_r / dt, the dashpot's power, the plastic power (at the limit)
  R damping_power_w;
  R plastic_power_w;
  R projected_rad;  // rate form with the projection: theta_r' and the spring energy it releases
  R released_j;
};

template <typename R>
DEM2D_PART RollingOutcome<R> rolling_law_increment(const RollingLaw<R>& c, const RollingKinematics<R>& k,
                                                   const R& prev_angle_rad, const R& prev_damping_n_m,
                                                   const R& normal_force_n, const R& dt_s) {
  RollingOutcome<R> o;
  const R rotation = k.rotation_rate_rad_s * dt_s;
  const R trial = prev_angle_rad + rotation;
  o.moment = rolling_moment(c, trial, k.rotation_rate_rad_s, k.dashpot_rotation_rate_rad_s, normal_force_n);
  o.angle_rad = rolling_angle_after(c, o.moment, trial);
  o.energy_j = rolling_spring_energy(c.stiffness, o.angle_rad);
  o.damping_work_j = rolling_dashpot_work(prev_damping_n_m, o.moment.damping_n_m, rotation);
  o.plastic_work_j = rolling_plastic_work(-c.stiffness * prev_angle_rad, o.moment.spring_n_m, rotation,
                                          o.angle_rad, prev_angle_rad);
  return o;
}

// A contact that has just ended: the trapezoid's first half; the rolling spring lets go.
template <typename R>
DEM2D_PART EndedWork<R> rolling_law_ended(const RollingLaw<R>& c, const RollingKinematics<R>& k,
                                          const R& prev_angle_rad, const R& prev_damping_n_m, const R& dt_s) {
  const R rotation = k.rotation_rate_rad_s * dt_s;
  return {rolling_dashpot_work(prev_damping_n_m, R{}, rotation),
          rolling_plastic_work_ended(-c.stiffness * prev_angle_rad, rotation, prev_angle_rad)};
}

// Rate form. frozen_elastic: the branch frozen over an ARKODE step (ForceRequest::rolling_mode; null: the
// state decides it), so that every stage of the step sees the law of the branch it started on.
template <bool kProject, typename R, typename Mask>
DEM2D_PART RollingOutcome<R> rolling_law_rate(const RollingLaw<R>& c, const RollingKinematics<R>& k,
                                              const R& angle_rad, const R& normal_force_n,
                                              const R& normal_spring_rate_n_s, const Mask& touching,
                                              const MaskOf<R>* frozen_elastic = nullptr) {
  RollingOutcome<R> o;
  o.moment = frozen_elastic
                 ? rolling_moment_on(c, angle_rad, k.rotation_rate_rad_s, normal_force_n, *frozen_elastic)
                 : rolling_moment(c, angle_rad, k.rotation_rate_rad_s, k.rotation_rate_rad_s, normal_force_n);
  o.angle_rad = angle_rad;
  if constexpr (kProject) {
    o.projected_rad = projected_rolling(o.moment.elastic, o.moment.spring_n_m, angle_rad, c.stiffness,
                                        both(c.active, touching));
    o.released_j = 0.5 * c.stiffness * (angle_rad * angle_rad - o.projected_rad * o.projected_rad);
    o.moment =
        rolling_moment(c, o.projected_rad, k.rotation_rate_rad_s, k.rotation_rate_rad_s, normal_force_n);
    o.angle_rad = o.projected_rad;
  }
  const RollingRate<R> rate =
      rolling_rate(c, o.moment, o.angle_rad, k.rotation_rate_rad_s, normal_spring_rate_n_s);
  o.rate_rad_s = rate.rate_rad_s;
  o.plastic_power_w = rate.plastic_power_w;
  o.damping_power_w = o.moment.damping_n_m * k.rotation_rate_rad_s;
  o.energy_j = rolling_spring_energy(c.stiffness, select(c.active, o.angle_rad, R{}));
  return o;
}

}  // namespace dem2d
