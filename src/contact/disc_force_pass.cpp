// The plain-disc contact pass (see disc_force_pass.hpp). The geometry and kinematics below are written as
// in evaluate_slots() and in the narrow-phase routines it calls (circle_circle(), point_vs_wall(),
// make_contact()), operand for operand, and the law is the one both call (contact_law.hpp), so that the
// floating-point results are the same bits.
#include "contact/disc_force_pass.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "contact/disc_force_lanes.hpp"
#include "contact/force_evaluation.hpp"

namespace dem2d {

namespace {

// kGeneral: general_disc_pass() (each slot's coefficients, the rolling part when the scene has it).
// kBoundary: ForceRequest::boundary is set (moving walls, periodic images, the boundary sums); without it
// the loop is the one of a fixed, walled domain.
template <bool kIncrement, bool kStore, bool kRecord, bool kGeneral, bool kBoundary>
void disc_slots(const Scene& scene, const StateView& state, const ContactList& list,
                const ForceRequest& request, const double* radius_m, const DiscPassOutput& out,
                ForceResult& result, ForceAccumulator& acc) {
  const std::vector<ContactSlot>& slots = list.slots;
  double* normal_force_out = out.normal_force;
  double* shear_force_out = out.shear_force;
  ContactPhase* phase_out = out.phase;
  const BoundaryScatter boundary = kStore ? *out.boundary : BoundaryScatter{};
  std::size_t boundary_pos = kStore ? first_boundary_at(boundary, out.begin) : 0;
  const double dt = request.dt_s;
  const ContactHistory* history = request.history;
  const double* dv = request.dashpot_velocity;
  const double* x = state.position;
  const double* v = state.velocity;
  double* __restrict f = out.force;
  ContactHistory* new_history = kIncrement ? out.new_history : nullptr;  // may be history itself
  double* __restrict shear_rate = kIncrement ? nullptr : shear_rate_target(request, result);
  const double* shear_state = request.shear_displacement_m;  // rate form: u_s per slot
  const std::uint8_t* branch_in = kIncrement ? nullptr : request.branch;
  const DecisionOut decision = decision_out(kIncrement ? nullptr : request.hooks.decision);
  double released = acc.projection_released_j;
  bool changed = acc.projection_changed, switched = acc.branch_switched;
  const BoundaryState* const bs = kBoundary ? request.boundary : nullptr;
  const std::array<Wall, 4> walls = kBoundary ? bs->box.walls() : scene.domain.walls();
  BoundarySums boundary_sums = acc.boundary;
  double external_w = acc.external_power_w;

  const DiscPassCoefficients co = disc_pass_coefficients(*out.model);
  const double kn_pair = co.kn_pair_n_m;
  const double kn_wall = co.kn_wall_n_m;
  const double ks = co.ks_n_m;
  const double mu = co.mu;
  const bool clip_pair = co.clip_pair;
  const bool tangential = co.tangential;
  const SceneModel& model = *out.model;
  const bool rolling = kGeneral && model.rolling;
  const RollingHistory* rolling_history = rolling ? request.rolling_history : nullptr;
  const double* rolling_state = request.rolling_angle_rad;  // rate form: theta_r per slot
  double* rolling_rate = rolling && !kIncrement ? rolling_rate_target(request, result) : nullptr;
  double rolling_j = acc.rolling_increment_j, rolling_w = acc.rolling_power_w;

  // Local sums (the accumulator is written once at the end, so the loop keeps them in registers).
  // Continuing acc's sums (a pass in several calls adds in slot order, as one call does).
  double spring_j = acc.spring_energy_j, damping_j = acc.damping_increment_j, slip_j = acc.slip_increment_j;
  double damping_w = acc.damping_power_w, slip_w = acc.slip_power_w;  // rate form
  std::size_t active = acc.active_contacts;
  double max_ratio = acc.max_overlap_ratio;
  std::uint32_t max_body = acc.max_overlap_body;

  // What a slot out of contact writes.
  const auto write_apart = [&](std::size_t k) {
    if (kRecord && normal_force_out) normal_force_out[k] = 0.0;
    if (kRecord && shear_force_out) {
      shear_force_out[k] = 0.0;
      phase_out[k] = ContactPhase::apart;
    }
    if constexpr (kIncrement)
      new_history[k] = ContactHistory{};
    else
      shear_rate[k] = 0.0;
    if (rolling) {
      if constexpr (kIncrement)
        out.new_rolling_history[k] = RollingHistory{};
      else
        rolling_rate[k] = 0.0;
      if (kRecord && out.rolling_spring) {
        out.rolling_spring[k] = 0.0;
        out.rolling_yielded[k] = 0;
      }
    }
  };

  // Rate form: a slot that ran apart and stays apart (the generic pass's decide_apart()).
  const auto decide_apart = [&](std::size_t k, std::uint8_t was, double u, double ks_slot) {
    decision.next[k] = 0;
    decision.projected_shear_m[k] = 0.0;
    if (u != 0.0) {
      released += projection_release(ks_slot, u, 0.0);
      changed = true;
    }
    if (was != 0) switched = true;
    if (decision.held) {
      decision.held[k] = kSwitchContact | kSwitchNormal | kSwitchTangential;
      decision.crossed[k] = 0;
    }
  };

  for (std::size_t k = out.begin; k < out.end; ++k) {
    const ContactSlot& slot = slots[k];
    const std::uint32_t a = slot.key.body_a;
    const std::uint32_t b = slot.key.body_b;
    const bool wall = b == kWallBody;
    const ContactHistory prev = history ? history[k] : ContactHistory{};
    const RollingHistory prev_rolling = rolling_history ? rolling_history[k] : RollingHistory{};
    const bool had = carried_force(prev) || (rolling && carries_moment(prev_rolling));
    const std::uint8_t was = branch_in ? branch_in[k] : 0;
    const bool held_contact = (was & kBranchContact) != 0;
    const double u_state = kIncrement ? 0.0 : shear_state ? shear_state[k] : prev.shear.displacement_m;
    const Vec2 xa{x[3 * a], x[3 * a + 1]};
    const double ra_m = radius_m[a];

    // Contact point, normal and overlap: point_vs_wall() / circle_circle() of the narrow phase.
    Vec2 normal, point;
    double overlap_m;
    double rb_m = 0.0;
    SlotImage image;  // kBoundary: B's periodic image
    if (wall) {
      const Wall& w = walls[slot.primitive_b];
      const double height_m = dot(xa - w.point, w.inward_normal);
      normal = -w.inward_normal;
      overlap_m = ra_m + 0.0 - height_m;
      point = xa + normal * (ra_m - 0.5 * overlap_m);
    } else {
      Vec2 xb{x[3 * b], x[3 * b + 1]};
      if constexpr (kBoundary) {
        image = pair_image(*bs, xa, xb);
        xb += image.shift_m;
      }
      rb_m = radius_m[b];
      const Vec2 gap = xb - xa;
      const double reach = ra_m + rb_m;
      const double gap2 = dot(gap, gap);
      if (gap2 > reach * reach * (1.0 + 1e-9) &&
          (kIncrement ? !had : !held_contact)) {  // apart, nothing to finish
        write_apart(k);
        if constexpr (kStore) owner_apart(boundary, boundary_pos, k);
        if (!kIncrement && decision.next)
          decide_apart(k, was, u_state, kGeneral ? model.pair_of(k).shear_stiffness_n_m : ks);
        continue;
      }
      const double distance = std::sqrt(gap2);
      normal = distance > 1e-150 ? gap * (1.0 / distance) : Vec2{1.0, 0.0};
      overlap_m = ra_m + rb_m - distance;
      point = xa + normal * (ra_m - 0.5 * overlap_m);
    }
    write_apart(k);  // every output of the slot is written (no zero fill of whole arrays)
    if (!(overlap_m > 0.0) && !(kIncrement ? had : held_contact)) {
      if constexpr (kStore) owner_apart(boundary, boundary_pos, k);
      if (!kIncrement && decision.next)
        decide_apart(k, was, u_state, kGeneral ? model.pair_of(k).shear_stiffness_n_m : wall ? 0.0 : ks);
      continue;
    }

    // Kinematics at the contact point.
    const Vec2 t_ab = perp(normal);
    const Vec2 arm_a = point - xa;
    const Vec2 va = Vec2{v[3 * a], v[3 * a + 1]} + cross(v[3 * a + 2], arm_a);
    Vec2 arm_b{0.0, 0.0};
    Vec2 vb{0.0, 0.0};
    if (!wall) {
      Vec2 xb_image{x[3 * b], x[3 * b + 1]};
      if constexpr (kBoundary) xb_image += image.shift_m;
      arm_b = point - xb_image;
      vb = Vec2{v[3 * b], v[3 * b + 1]} + cross(v[3 * b + 2], arm_b);
    }
    Vec2 boundary_rate{0.0, 0.0};
    if constexpr (kBoundary) {
      boundary_rate = wall ? wall_rate(*bs, slot.primitive_b) : image.rate_m_s;
      vb += boundary_rate;
    }
    const Vec2 v_rel = vb - va;
    const double v_n = dot(v_rel, normal);
    const double v_t = dot(v_rel, t_ab);
    double v_n_dashpot = v_n, v_t_dashpot = v_t;
    if (dv) {
      Vec2 v_rel_d = -(Vec2{dv[3 * a], dv[3 * a + 1]} + cross(dv[3 * a + 2], arm_a));
      if (!wall) v_rel_d += Vec2{dv[3 * b], dv[3 * b + 1]} + cross(dv[3 * b + 2], arm_b);
      if constexpr (kBoundary) v_rel_d += boundary_rate;
      v_n_dashpot = dot(v_rel_d, normal);
      v_t_dashpot = dot(v_rel_d, t_ab);
    }

    const LawKinematics<double> kin{overlap_m, v_n, v_t, v_n_dashpot, v_t_dashpot};
    const LawHistory<double> before = law_history(prev);
    // The rolling part's relative rotation rate (evaluate_slots() of force_evaluation.cpp).
    RollingKinematics<double> roll_kin{0.0, 0.0};
    RollingLaw<double> roll_law{0.0, 0.0, 0.0, false};
    if (rolling) {
      roll_kin.rotation_rate_rad_s = wall ? v[3 * a + 2] : v[3 * a + 2] - v[3 * b + 2];
      roll_kin.dashpot_rotation_rate_rad_s = !dv    ? roll_kin.rotation_rate_rad_s
                                             : wall ? dv[3 * a + 2]
                                                    : dv[3 * a + 2] - dv[3 * b + 2];
      roll_law = rolling_law(model.rolling_slot[k]);
    }
    if (kIncrement && !(overlap_m > 0.0)) {
      // Contact just ended: the trapezoid's first half (energy_ledger.hpp).
      if constexpr (kStore) owner_apart(boundary, boundary_pos, k);
      const EndedWork<double> ended = contact_law_ended(kin, before, dt);
      damping_j -= ended.damping_work_j;
      slip_j -= ended.slip_work_j;
      if (rolling) {
        const EndedWork<double> rolled = rolling_law_ended(roll_law, roll_kin, prev_rolling.angle_rad,
                                                           prev_rolling.dashpot_moment_n_m, dt);
        damping_j -= rolled.damping_work_j;
        rolling_j -= rolled.slip_work_j;
      }
      continue;
    }

    // The contact law (contact_law.hpp) with this slot's coefficients.
    const LawCoefficients<double> coeff =
        kGeneral ? law_coefficients(slot_coefficients(model.pair_of(k), slot))
                 : LawCoefficients<double>{wall ? kn_wall : kn_pair,
                                           wall ? 0.0 : slot.normal_damping_n_s_m,
                                           ks,
                                           slot.shear_damping_n_s_m,
                                           mu,
                                           wall || clip_pair,
                                           !wall && tangential,
                                           ks > 0.0,
                                           !wall && tangential && mu > 0.0};
    LawOutcome<double> law;
    if constexpr (kIncrement) {
      law = contact_law_increment(coeff, kin, before, dt);
    } else {
      // The branch the slot runs on, and the decision at an accepted state (the generic pass's steps).
      LawBranch<double> branch = branch_in ? branch_of(was) : natural_branch(coeff, kin, u_state, true);
      double u = u_state;
      if (decision.next)
        branch = decide_slot(coeff, decision_kinematics(kin, request, k), branch, was, k, decision, &u,
                             released, changed, switched);
      if (!branch.contact) {
        if constexpr (kStore) owner_apart(boundary, boundary_pos, k);
        continue;
      }
      law = contact_law_frozen(coeff, kin, u, branch);
    }
    const double fn_total = law.normal_n;
    const double ft_total = law.shear.total_n;
    const bool sliding = law.shear.sliding;
    RollingOutcome<double> roll{};
    if (rolling) {
      if constexpr (kIncrement)
        roll = rolling_law_increment(roll_law, roll_kin, prev_rolling.angle_rad,
                                     prev_rolling.dashpot_moment_n_m, fn_total, dt);
      else
        roll = rolling_law_rate<false>(roll_law, roll_kin,
                                       rolling_state ? rolling_state[k] : prev_rolling.angle_rad, fn_total,
                                       normal_spring_rate(coeff.kn, v_n), true, rolling_mode_of(request, k));
    }
    const Vec2 force_on_b = fn_total * normal + ft_total * t_ab;
    if constexpr (kBoundary) {
      if (wall)
        add_wall_sums(boundary_sums, slot.primitive_b, force_on_b, arm_a);
      else
        add_pair_sums(boundary_sums, image, force_on_b, point - arm_b - xa);
      if constexpr (!kIncrement) external_w -= dot(force_on_b, boundary_rate);
    }
    if constexpr (kStore) {  // owner mode (owner_partition.hpp)
      owner_scatter(f, boundary, boundary_pos, k, a, b, wall,
                    rolling ? slot_force_of(wall, arm_a, arm_b, force_on_b, roll.moment.total_n_m)
                            : slot_force_of(wall, arm_a, arm_b, force_on_b));
    } else if (rolling) {
      add_contact_force(f, a, b, wall, arm_a, arm_b, force_on_b, roll.moment.total_n_m);
    } else {
      add_contact_force(f, a, b, wall, arm_a, arm_b, force_on_b);
    }
    if (kRecord && normal_force_out) normal_force_out[k] = fn_total;
    if (kRecord && shear_force_out) {
      shear_force_out[k] = ft_total;
      phase_out[k] = sliding ? ContactPhase::sliding : ContactPhase::sticking;
    }

    ++active;
    const double r_char = wall ? ra_m : std::min(ra_m, rb_m);
    // The division only when the ratio may beat the maximum: below (1 - 1e-12) of it, the rounded quotient
    // cannot exceed it (a few ulps at most), so the prefilter changes no result.
    if (overlap_m > max_ratio * r_char * (1.0 - 1e-12)) {
      const double ratio = overlap_m / r_char;
      if (ratio > max_ratio) {
        max_ratio = ratio;
        max_body = a;
      }
    }
    spring_j += law.normal_energy_j;
    if (kGeneral ? coeff.has_spring && coeff.tangential : !wall && ks > 0.0) spring_j += law.shear_energy_j;

    if constexpr (kIncrement) {
      damping_j -= law.damping_work_j;
      slip_j -= law.slip_work_j;
      ContactHistory& h = new_history[k];
      h.shear.displacement_m = law.shear_m;
      h.shear.spring_force_n = law.shear.spring_n;
      h.dashpot.normal_force_n = law.normal_damping_n;
      h.dashpot.shear_force_n = law.shear.damping_n;
    } else {
      shear_rate[k] = law.shear_rate_m_s;
      damping_w -= law.damping_power_w;
      if (sliding) slip_w += law.slip_power_w;
    }
    if (rolling) {  // book_rolling() of force_evaluation.cpp
      if (roll_law.active) spring_j += roll.energy_j;
      if constexpr (kIncrement) {
        damping_j -= roll.damping_work_j;
        rolling_j -= roll.plastic_work_j;
        out.new_rolling_history[k] = {roll.angle_rad, roll.moment.damping_n_m};
      } else {
        rolling_rate[k] = roll.rate_rad_s;
        damping_w -= roll.damping_power_w;
        if (roll.moment.yielded) rolling_w += roll.plastic_power_w;
      }
      if (kRecord && out.rolling_spring) {
        out.rolling_spring[k] = roll.moment.spring_n_m;
        out.rolling_yielded[k] = roll.moment.yielded ? 1 : 0;
      }
    }
  }
  // The local sums (kept in registers by the loop) back into the accumulator, once.
  store_slot_sums(acc, spring_j, damping_j, slip_j, damping_w, slip_w, active, max_ratio, max_body);
  acc.projection_released_j = released;
  acc.projection_changed = changed;
  acc.branch_switched = switched;
  acc.rolling_increment_j = rolling_j;
  acc.rolling_power_w = rolling_w;
  if constexpr (kBoundary) {
    acc.boundary = boundary_sums;
    acc.external_power_w = external_w;
  }
}

template <bool kIncrement, bool kStore, bool kRecord, bool kGeneral>
void disc_slots_on(const Scene& scene, const StateView& state, const ContactList& list,
                   const ForceRequest& request, const double* radius_m, const DiscPassOutput& out,
                   ForceResult& result, ForceAccumulator& acc) {
  if (request.boundary)
    disc_slots<kIncrement, kStore, kRecord, kGeneral, true>(scene, state, list, request, radius_m, out,
                                                            result, acc);
  else
    disc_slots<kIncrement, kStore, kRecord, kGeneral, false>(scene, state, list, request, radius_m, out,
                                                             result, acc);
}

template <bool kGeneral>
void disc_slots_of(bool increment, bool store, bool record, const Scene& scene, const StateView& state,
                   const ContactList& list, const ForceRequest& request, const double* radius_m,
                   const DiscPassOutput& out, ForceResult& result, ForceAccumulator& acc) {
  if (record) {
    if (increment && !store)
      disc_slots_on<true, false, true, kGeneral>(scene, state, list, request, radius_m, out, result, acc);
    if (increment && store)
      disc_slots_on<true, true, true, kGeneral>(scene, state, list, request, radius_m, out, result, acc);
    if (!increment && !store)
      disc_slots_on<false, false, true, kGeneral>(scene, state, list, request, radius_m, out, result, acc);
    if (!increment && store)
      disc_slots_on<false, true, true, kGeneral>(scene, state, list, request, radius_m, out, result, acc);
  } else {
    if (increment && !store)
      disc_slots_on<true, false, false, kGeneral>(scene, state, list, request, radius_m, out, result, acc);
    if (increment && store)
      disc_slots_on<true, true, false, kGeneral>(scene, state, list, request, radius_m, out, result, acc);
    if (!increment && !store)
      disc_slots_on<false, false, false, kGeneral>(scene, state, list, request, radius_m, out, result, acc);
    if (!increment && store)
      disc_slots_on<false, true, false, kGeneral>(scene, state, list, request, radius_m, out, result, acc);
  }
}

}  // namespace

DiscPassCoefficients disc_pass_coefficients(const SceneModel& model) {
  if (!model.uniform()) return {};  // several materials: each slot's pair (general_disc_pass)
  const auto single = static_cast<std::uint32_t>(model.single_material);
  const ContactCoefficients pair = slot_coefficients(model.table.pair(single, single), ContactSlot{});
  DiscPassCoefficients c;
  c.kn_pair_n_m = pair.normal_stiffness_n_m;
  c.kn_wall_n_m = slot_coefficients(model.table.wall(single), ContactSlot{}).normal_stiffness_n_m;
  c.ks_n_m = pair.shear_stiffness_n_m;
  c.mu = pair.friction_coefficient;
  c.clip_pair = pair.clip_tension;
  c.tangential = c.mu > 0.0 || c.ks_n_m > 0.0;
  return c;
}

void evaluate_disc_slots(const Scene& scene, const StateView& state, const ContactList& list,
                         const ForceRequest& request, const double* radius_m, const DiscPassOutput& out,
                         ForceResult& result, ForceAccumulator& acc) {
  const bool increment = request.form == ShearForm::increment;
  const bool store = out.boundary != nullptr;
  const bool record = out.normal_force != nullptr || out.shear_force != nullptr;
  // Same pass in lanes, same bits; a decision that takes the slides' dv_n/dt (rare: the stepper's second
  // look at a state where it turns a slide margin) runs here, as the lanes do not read it.
  if (request.paths.disc_lanes && disc_lanes_supported() && !request.separation_acceleration_m_s2) {
    evaluate_disc_slots_in_lanes(scene, state, list, request, radius_m, out, result, acc);
    return;
  }
  // One instantiation per combination, so the loop carries no test of these per slot.
  if (general_disc_pass(*out.model))
    disc_slots_of<true>(increment, store, record, scene, state, list, request, radius_m, out, result, acc);
  else
    disc_slots_of<false>(increment, store, record, scene, state, list, request, radius_m, out, result, acc);
}

}  // namespace dem2d
