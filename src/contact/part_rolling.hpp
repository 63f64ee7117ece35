// Rolling part of the contact model: rolling resistance as the elastic-plastic spring-dashpot of Ai,
// Chen, Rotter & Ooi (2011, "Assessment of rolling resistance models in discrete element simulations",
// Powder Technology 206:269-282; their model C, written for discs).
//
// For the pair (A, B) the relative rolling rotation theta_r accumulates omega_A - omega_B (omega_A against
// a wall or a fixed flat body); the rolling velocity is R* (omega_A - omega_B), with the rolling radius
// R* = r1 r2 / (r1 + r2) between two circles and R* = r of the circle against a wall, a segment or a
// polygon (a flat face). The moment M acts on A, -M on B:
//   spring    M_k = -k_r theta_r, k_r = 2.25 kn mu_r^2 R*^2 (Ai et al.'s default, after Iwashita & Oda)
//   limit     |M_k| <= M_max = mu_r R* F_n^+ (full mobilisation); beyond it the spring is put back on the
//             limit, theta_r = -M_k / k_r (the plastic part of the rotation is dissipated)
//   dashpot   M_d = -C_r (omega_A - omega_B) while the spring is below its limit, 0 at it (their f = 0),
//             C_r = eta_r 2 sqrt(I_r k_r), I_r = (1 / (I_A + m_A r_A^2) + 1 / (I_B + m_B r_B^2))^-1 the
//             pair's moment of inertia about the contact point (I_A + m_A r_A^2 against a wall or a fixed
//             body; for a circle of a clump, the clump's I and m with the circle's radius)
//   rate form (ARKODE): theta_r is a state, d theta_r / dt = omega_A - omega_B below the limit; at the
//             limit the spring rides it, d theta_r / dt = -sign(M_k) mu_r R* (dF_n/dt) / k_r, and the
//             stepper projects a yielded spring onto the limit after every accepted step (as the
//             tangential part's shear spring)
//
// Power it takes out, defined here once for every path (docs/verification.md sec. 4), with the relative
// rotation rate w_r = omega_A - omega_B, on which the moment does the power M w_r:
//   stored          k_r theta_r^2 / 2 (the ledger's `spring`)
//   dashpot         rate form M_d w_r; increment form the trapezoid (M_d,prev + M_d) / 2 w_r dt
//                   (the ledger's `damping` grows by minus it)
//   plastic         rate form P = -M_k w_r - k_r theta_r d theta_r / dt at the limit; increment form
//                   (M_k,prev + M_k) / 2 (w_r dt - (theta_r - theta_r,prev)), and for a contact that has
//                   just ended M_k,prev / 2 (w_r dt + theta_r,prev) (the ledger's `rolling` grows by
//                   minus it)
//
// History it keeps (increment form): theta_r and the applied dashpot moment of the last committed step
// (M_k,prev = -k_r theta_r,prev). ODE states it adds under ARKODE: one per slot, theta_r. Its branch:
// elastic or at the limit (rolling_elastic). It acts only where a circle touches (rolling_slot()).
#pragma once

#include <cmath>

#include "contact/lane_math.hpp"

namespace dem2d {

struct RollingHistory {
  double angle_rad = 0.0;           // theta_r
  double dashpot_moment_n_m = 0.0;  // the applied dashpot moment on A (0 at the limit)
};

struct RollingPart {
  static constexpr int history_fields = 2;  // RollingHistory
  static constexpr int slot_states = 1;     // theta_r
};

// One slot's rolling coefficients: k_r, C_r and mu_r R* (the limit per unit normal force); all 0 where no
// circle touches or mu_r = 0.
struct RollingSlot {
  double stiffness_n_m = 0.0;  // k_r, N m per rad (per m thickness)
  double damping_n_m_s = 0.0;  // C_r, N m s per rad
  double limit_m = 0.0;        // mu_r R*
};

// k_r = 2.25 kn mu_r^2 R*^2 and C_r = eta_r 2 sqrt(I_r k_r) for rolling radius R* and pair inertia I_r.
inline RollingSlot rolling_slot(double normal_stiffness_n_m, double rolling_friction,
                                double rolling_damping_ratio, double rolling_radius_m,
                                double pair_inertia_kg_m2) {
  RollingSlot s;
  if (!(rolling_friction > 0.0) || !(rolling_radius_m > 0.0)) return s;
  s.stiffness_n_m =
      2.25 * normal_stiffness_n_m * rolling_friction * rolling_friction * rolling_radius_m * rolling_radius_m;
  s.damping_n_m_s = rolling_damping_ratio * 2.0 * std::sqrt(pair_inertia_kg_m2 * s.stiffness_n_m);
  s.limit_m = rolling_friction * rolling_radius_m;
  return s;
}

// Whether the last committed step held a rolling moment through this slot (a contact that has just
// ended owes the first half of its trapezoids).
inline bool carries_moment(const RollingHistory& h) {
  return h.angle_rad != 0.0 || h.dashpot_moment_n_m != 0.0;
}

template <typename R>
struct RollingLaw {
  R stiffness, damping, limit_per_normal;  // k_r, C_r, mu_r R*
  MaskOf<R> active;                        // k_r > 0
};
inline RollingLaw<double> rolling_law(const RollingSlot& s) {
  return {s.stiffness_n_m, s.damping_n_m_s, s.limit_m, s.stiffness_n_m > 0.0};
}

// The branch: elastic while the trial spring moment is within the limit (Ai et al.: |M_k| < M_max), or on
// it to rounding and unloading (the rotation brings the spring back from the limit). On the limit and
// loading, or beyond it, the spring is at the limit. (The rate form's spring sits on the limit after each
// projection; there only the direction of the rotation decides, as the increment form's trial, which
// holds this step's rotation, decides for it.)
inline constexpr double kRollingLimitBand = 1e-9;  // relative: |M_k| within it of the limit is on it
template <typename R>
DEM2D_PART MaskOf<R> rolling_elastic(const R& trial_n_m, const R& limit_n_m, const R& rotation_rate_rad_s) {
  const R size = abs_of(trial_n_m);
  const MaskOf<R> on_limit =
      both(size >= limit_n_m * (1.0 - kRollingLimitBand), size <= limit_n_m * (1.0 + kRollingLimitBand));
  const MaskOf<R> unloading = trial_n_m * rotation_rate_rad_s > 0.0;
  return either(both(size < limit_n_m, negated(on_limit)), both(on_limit, unloading));
}

// The margin of a rolling branch frozen over a step (ForceRequest::rolling_mode), positive while it holds
// and <= 0 where rolling_elastic decides the other one, for locating its switch as an event: elastic, the
// band's lower edge minus |M_k| (it yields where the trial moment reaches the limit, loading); at the
// limit, -M_k w_r (it returns to elastic where the rotation turns to unload it: M_k w_r > 0).
inline double rolling_margin(bool yielded, double trial_n_m, double limit_n_m, double rotation_rate_rad_s) {
  return yielded ? -trial_n_m * rotation_rate_rad_s
                 : limit_n_m * (1.0 - kRollingLimitBand) - std::abs(trial_n_m);
}

template <typename R>
struct RollingMoment {
  R total_n_m;    // on A (B gets minus it)
  R spring_n_m;   // M_k
  R damping_n_m;  // M_d (0 at the limit)
  MaskOf<R> elastic;
  MaskOf<R> yielded;  // active and at the limit
};

// The moment at rolling angle theta on a given branch (elastic: the spring's own moment and the dashpot;
// else the limit), for the rate the dashpot sees.
template <typename R>
DEM2D_PART RollingMoment<R> rolling_moment_on(const RollingLaw<R>& c, const R& angle_rad,
                                              const R& dashpot_rate_rad_s, const R& normal_force_n,
                                              const MaskOf<R>& elastic) {
  RollingMoment<R> m;
  const R trial = -c.stiffness * angle_rad;
  const R limit = c.limit_per_normal * positive_part(normal_force_n);
  m.elastic = elastic;
  m.spring_n_m = select(c.active, select(m.elastic, trial, copysign_of(limit, trial)), R{});
  // (An elastic spring on the limit and unloading keeps its trial moment, the limit to rounding.)
  m.damping_n_m = select(both(c.active, m.elastic), -c.damping * dashpot_rate_rad_s, R{});
  m.total_n_m = m.spring_n_m + m.damping_n_m;
  m.yielded = both(c.active, negated(m.elastic));
  return m;
}

// The moment at rolling angle theta on the branch the state decides (rolling_elastic), for the relative
// rotation rate and the rate the dashpot sees.
template <typename R>
DEM2D_PART RollingMoment<R> rolling_moment(const RollingLaw<R>& c, const R& angle_rad,
                                           const R& rotation_rate_rad_s, const R& dashpot_rate_rad_s,
                                           const R& normal_force_n) {
  const R limit = c.limit_per_normal * positive_part(normal_force_n);
  return rolling_moment_on(c, angle_rad, dashpot_rate_rad_s, normal_force_n,
                           rolling_elastic(-c.stiffness * angle_rad, limit, rotation_rate_rad_s));
}

// Increment form: theta_r after the step, on the limit when yielded.
template <typename R>
DEM2D_PART R rolling_angle_after(const RollingLaw<R>& c, const RollingMoment<R>& m, const R& angle_rad) {
  return select(c.active, select(m.elastic, angle_rad, -m.spring_n_m / c.stiffness), R{});
}

template <typename R>
struct RollingRate {
  R rate_rad_s;       // d theta_r / dt
  R plastic_power_w;  // P at the limit
};

// Rate form: d theta_r / dt, and the plastic power at the limit.
template <typename R>
DEM2D_PART RollingRate<R> rolling_rate(const RollingLaw<R>& c, const RollingMoment<R>& m, const R& angle_rad,
                                       const R& rotation_rate_rad_s, const R& normal_spring_rate_n_s) {
  RollingRate<R> r;
  const R one = R{} + 1.0;
  const R ride = select(
      c.active, -copysign_of(one, m.spring_n_m) * c.limit_per_normal * normal_spring_rate_n_s / c.stiffness,
      R{});
  r.rate_rad_s = select(c.active, select(m.elastic, rotation_rate_rad_s, ride), R{});
  r.plastic_power_w = -m.spring_n_m * rotation_rate_rad_s - c.stiffness * angle_rad * ride;
  return r;
}

template <typename R>
DEM2D_PART R rolling_spring_energy(const R& stiffness, const R& angle_rad) {
  return 0.5 * stiffness * angle_rad * angle_rad;
}

// Increment form: the dashpot's and the plastic work over the step ending here (rotation w_r dt).
template <typename R>
DEM2D_PART R rolling_dashpot_work(const R& prev_damping_n_m, const R& damping_n_m, const R& rotation_rad) {
  return 0.5 * (prev_damping_n_m + damping_n_m) * rotation_rad;
}
template <typename R>
DEM2D_PART R rolling_plastic_work(const R& prev_spring_n_m, const R& spring_n_m, const R& rotation_rad,
                                  const R& angle_rad, const R& prev_angle_rad) {
  return 0.5 * (prev_spring_n_m + spring_n_m) * (rotation_rad - (angle_rad - prev_angle_rad));
}
template <typename R>
DEM2D_PART R rolling_plastic_work_ended(const R& prev_spring_n_m, const R& rotation_rad,
                                        const R& prev_angle_rad) {
  return 0.5 * prev_spring_n_m * (rotation_rad + prev_angle_rad);
}

// The rate form's projection after an accepted step (keep false: apart or no rolling law): the angle on the
// limit when yielded, kept when elastic.
template <typename R, typename Mask, typename ElasticMask>
DEM2D_PART R projected_rolling(const ElasticMask& elastic, const R& spring_n_m, const R& angle_rad,
                               const R& stiffness, const Mask& keep) {
  return select(keep, select(elastic, angle_rad, -spring_n_m / stiffness), R{});
}

}  // namespace dem2d
