#include "contact/force_evaluation.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "contact/disc_force_lanes.hpp"
#include "contact/disc_force_pass.hpp"
#include "contact/manifold_hand_over.hpp"
#include "contact/skip_runs.hpp"
#include "detection/convex_manifold.hpp"
#include "detection/placement.hpp"
#include "detection/reference_face.hpp"
#include "detection/separating_axes_lanes.hpp"
#include "model/guided_body.hpp"

namespace dem2d {

namespace {

// The polygon pairs' remembered reference faces, one per slot (reference_face.hpp; a pair's at its head
// slot). Each entry names its primitives, so a rebuilt list finds only its own pairs' faces; a new scene
// forgets them all.
FaceMemory* face_memory_of(const Scene& scene, std::size_t slots, ForceWorkspace& ws) {
  if (scene.total_polygon_vertices == 0) return nullptr;
  if (ws.face_scene != &scene || ws.face_primitives != scene.primitives.size() ||
      ws.face_vertices != scene.total_polygon_vertices) {
    ws.face_memory.clear();
    ws.face_scene = &scene;
    ws.face_primitives = scene.primitives.size();
    ws.face_vertices = scene.total_polygon_vertices;
  }
  if (ws.face_memory.size() < slots) ws.face_memory.resize(slots);
  return ws.face_memory.data();
}

// Places every primitive in the world frame (placement.hpp).
void place_range(const Scene& scene, const StateView& state, ForceWorkspace& ws, std::size_t begin,
                 std::size_t end) {
  for (std::size_t p = begin; p < end; ++p)
    place_primitive(scene, state, static_cast<std::uint32_t>(p), ws.world_vertices.data(),
                    ws.world_normals.data(), ws.placed[p], ws.world_xy.data(), ws.world_nxy.data());
}

// The kinematics of a contact point cp between bodies a and b (b unused for a wall): arms from the
// centroids, the relative velocity's normal (separation rate) and tangential parts, and those of the
// dashpot velocities (central difference's extrapolated ones; the state's without them). With a boundary
// (`boundary`), B is its periodic image shifted by b_shift_m, and B's image or a moving wall moves with
// boundary_rate_m_s.
struct PointKinematics {
  Vec2 tangent, arm_a, arm_b;
  LawKinematics<double> law;
};
// What the kinematics read of the two bodies: centroids (B's at its image), velocities and, with
// dashpot velocities, those. A manifold pair reads them once for both its points.
struct PairMotion {
  Vec2 xa, va, xb, vb;
  double omega_a = 0.0, omega_b = 0.0;
  const double* dva = nullptr;  // null: no dashpot velocities
  const double* dvb = nullptr;
};
inline PairMotion pair_motion(const StateView& state, const double* dashpot_velocity, std::uint32_t a,
                              std::uint32_t b, bool wall, bool boundary, Vec2 b_shift_m) {
  PairMotion m;
  m.xa = state.x(a);
  m.va = state.v(a);
  m.omega_a = state.omega(a);
  m.dva = dashpot_velocity ? dashpot_velocity + 3 * a : nullptr;
  if (!wall) {
    m.xb = boundary ? state.x(b) + b_shift_m : state.x(b);
    m.vb = state.v(b);
    m.omega_b = state.omega(b);
    m.dvb = dashpot_velocity ? dashpot_velocity + 3 * b : nullptr;
  }
  return m;
}
template <bool Wall, bool Boundary>
__attribute__((always_inline)) inline PointKinematics kinematics_at(const PairMotion& m,
                                                                    const ContactPoint& cp,
                                                                    Vec2 boundary_rate_m_s) {
  PointKinematics k;
  const Vec2 n_ab = cp.normal;
  k.tangent = perp(n_ab);
  k.arm_a = cp.point - m.xa;
  const Vec2 va = m.va + cross(m.omega_a, k.arm_a);
  k.arm_b = Vec2{0.0, 0.0};
  Vec2 vb{0.0, 0.0};
  if (!Wall) {
    k.arm_b = cp.point - m.xb;
    vb = m.vb + cross(m.omega_b, k.arm_b);
  }
  if (Boundary) vb += boundary_rate_m_s;
  const Vec2 v_rel = vb - va;
  const double v_n = dot(v_rel, n_ab);  // separation rate; overlap rate is -v_n
  const double v_t = dot(v_rel, k.tangent);
  double v_n_dashpot = v_n, v_t_dashpot = v_t;
  if (m.dva) {
    const double* dv = m.dva;
    Vec2 v_rel_d = -(Vec2{dv[0], dv[1]} + cross(dv[2], k.arm_a));
    if (!Wall) v_rel_d += Vec2{m.dvb[0], m.dvb[1]} + cross(m.dvb[2], k.arm_b);
    if (Boundary) v_rel_d += boundary_rate_m_s;
    v_n_dashpot = dot(v_rel_d, n_ab);
    v_t_dashpot = dot(v_rel_d, k.tangent);
  }
  k.law = {cp.overlap_m, v_n, v_t, v_n_dashpot, v_t_dashpot};
  return k;
}
inline PointKinematics point_kinematics(const StateView& state, const double* dashpot_velocity,
                                        const ContactPoint& cp, std::uint32_t a, std::uint32_t b, bool wall,
                                        bool boundary, Vec2 b_shift_m, Vec2 boundary_rate_m_s) {
  const PairMotion m = pair_motion(state, dashpot_velocity, a, b, wall, boundary, b_shift_m);
  if (wall)
    return boundary ? kinematics_at<true, true>(m, cp, boundary_rate_m_s)
                    : kinematics_at<true, false>(m, cp, boundary_rate_m_s);
  return boundary ? kinematics_at<false, true>(m, cp, boundary_rate_m_s)
                  : kinematics_at<false, false>(m, cp, boundary_rate_m_s);
}

// Circle A vs circle B: the arithmetic of capsule_capsule() for two point cores (narrow_phase.cpp),
// so the result is bit-identical to collide().
inline ContactPoint circle_circle(Vec2 xa, double ra, Vec2 xb, double rb) {
  const Vec2 gap = xb - xa;
  const double distance = norm(gap);
  ContactPoint out;
  out.normal = distance > 1e-150 ? gap * (1.0 / distance) : Vec2{1.0, 0.0};
  out.overlap_m = ra + rb - distance;
  out.point = xa + out.normal * (ra - 0.5 * out.overlap_m);
  return out;
}

// True when two circles are certainly apart: |gap|^2 exceeds (ra + rb)^2 by far more than the rounding
// of either side, so circle_circle() would give overlap <= 0 (sqrt is monotone and correctly rounded).
inline bool circles_certainly_apart(Vec2 xa, double ra, Vec2 xb, double rb) {
  const Vec2 gap = xb - xa;
  const double reach = ra + rb;
  return dot(gap, gap) > reach * reach * (1.0 + 1e-9);
}

inline PlacedShape centred_circle(Vec2 x, double r) {
  PlacedShape out;
  out.kind = ShapeKind::circle;
  out.p0 = x;
  out.p1 = x;
  out.radius_m = r;
  return out;
}

using Accumulator = ForceAccumulator;

// Room for a polygon's vertices shifted to a periodic image (the generic pass allocates nothing per call
// unless a polygon has more vertices than this).
struct ShiftedVertices {
  std::array<Vec2, 64> fixed;
  std::vector<Vec2> more;
};
inline PlacedShape shifted(const PlacedShape& s, Vec2 shift_m, ShiftedVertices& room) {
  PlacedShape out = s;
  out.p0 = s.p0 + shift_m;
  out.p1 = s.p1 + shift_m;
  out.centre = s.centre + shift_m;
  out.xy = nullptr;
  out.nxy = nullptr;
  if (s.vertices && s.vertex_count > 0) {
    const auto count = static_cast<std::size_t>(s.vertex_count);
    Vec2* v = room.fixed.data();
    if (count > room.fixed.size()) {
      room.more.resize(count);
      v = room.more.data();
    }
    for (std::size_t k = 0; k < count; ++k) v[k] = s.vertices[k] + shift_m;
    out.vertices = v;
  }
  return out;
}

struct PassContext {
  const Scene* scene;
  const StateView* state;
  const ContactList* list;
  const ForceRequest* request;
  ForceResult* result;
  const PlacedShape* placed;
  std::array<Wall, 4> walls;
  const BoundaryState* boundary;              // ForceRequest::boundary
  LawCoefficients<double> pair_coefficients;  // one material: damping filled per slot
  LawCoefficients<double> wall_coefficients;
  const SceneModel* model;  // several materials: each slot's pair (model->uniform() false)
  // Scenes with rolling resistance (model->rolling): the rolling part's coefficients per slot, and what it
  // writes.
  bool rolling;
  RollingHistory* new_rolling;  // increment form
  double* rolling_rate;         // rate form
  double* rolling_spring;       // with shear_force
  std::uint8_t* rolling_yielded;
  bool fast_path;
  const double* circle_radius;  // non-null: every primitive is a circle; only centres were placed
  const Vec2* circle_centre;
  double* normal_force;  // null: not recorded
  double* shear_force;   // null: not recorded (nor phase)
  ContactPhase* phase;
  double* shear_rate;     // rate form: du_s/dt per slot (shear_rate_target)
  double* scatter_force;  // serial: add straight into the generalized force
  SlotForce* slot_force;  // threaded: store per slot, gathered later
  std::uint8_t* slot_active;
  DecisionOut decision;     // rate form with StepperHooks::decision (next null: none)
  FaceMemory* face_memory;  // per head slot: polygon pairs' reference faces (reference_face.hpp); null: none
};

// Rate form: what a slot that ran apart and stays apart (its overlap <= 0) writes into the decision: u_s' =
// 0, every switch held (branch_margins of an apart slot), none crossed. was: the branch it ran on.
inline void decide_apart(const DecisionOut& d, std::size_t slot, std::uint8_t was, double shear_m, double ks,
                         Accumulator& acc) {
  d.next[slot] = 0;
  d.projected_shear_m[slot] = 0.0;
  if (shear_m != 0.0) {
    acc.projection_released_j += projection_release(ks, shear_m, 0.0);
    acc.projection_changed = true;
  }
  if (was != 0) acc.branch_switched = true;
  if (d.held) {
    d.held[slot] = kSwitchContact | kSwitchNormal | kSwitchTangential;
    d.crossed[slot] = 0;
  }
}

// What a slot out of contact writes for the rolling part.
void write_rolling_apart(const PassContext& ctx, std::size_t k) {
  if (ctx.new_rolling) ctx.new_rolling[k] = RollingHistory{};
  if (ctx.rolling_rate) ctx.rolling_rate[k] = 0.0;
  if (ctx.rolling_spring) {
    ctx.rolling_spring[k] = 0.0;
    ctx.rolling_yielded[k] = 0;
  }
}

// The rolling part's outputs and ledger terms of a slot in contact (after the other parts').
void book_rolling(const PassContext& ctx, std::size_t k, bool increment, const RollingOutcome<double>& roll,
                  Accumulator& acc) {
  if (ctx.model->rolling_slot[k].stiffness_n_m > 0.0) acc.spring_energy_j += roll.energy_j;
  if (increment) {
    acc.damping_increment_j -= roll.damping_work_j;
    acc.rolling_increment_j -= roll.plastic_work_j;
    ctx.new_rolling[k] = {roll.angle_rad, roll.moment.damping_n_m};
  } else {
    ctx.rolling_rate[k] = roll.rate_rad_s;
    acc.damping_power_w -= roll.damping_power_w;
    if (roll.moment.yielded) acc.rolling_power_w += roll.plastic_power_w;
  }
  if (ctx.rolling_spring) {
    ctx.rolling_spring[k] = roll.moment.spring_n_m;
    ctx.rolling_yielded[k] = roll.moment.yielded ? 1 : 0;
  }
}

// What a slot out of contact, with nothing to finish, writes: every per-slot output (no zero fill of
// whole arrays beforehand).
// Increment, Rolling: ctx.request->form and ctx.rolling as constants (the pass is instantiated per case).
template <bool Increment, bool Rolling>
inline void write_apart(const PassContext& ctx, std::size_t slot) {
  if (ctx.normal_force) ctx.normal_force[slot] = 0.0;
  if (ctx.shear_force) {
    ctx.shear_force[slot] = 0.0;
    ctx.phase[slot] = ContactPhase::apart;
  }
  if (Increment)
    ctx.result->new_history[slot] = ContactHistory{};
  else
    ctx.shear_rate[slot] = 0.0;
  if (ctx.slot_active) ctx.slot_active[slot] = 0;
  if (Rolling) write_rolling_apart(ctx, slot);
}

// A pair slot found apart before the law runs (certainly out of reach, or no manifold point): what
// write_apart() writes and, with the decision (rate form), that of a slot that stays apart (decide_apart)
// from the branch it ran on and its u_s.
template <bool Increment, bool Rolling>
inline void write_apart_decided(const PassContext& ctx, std::size_t slot, Accumulator& acc) {
  write_apart<Increment, Rolling>(ctx, slot);
  if (!ctx.decision.next) return;
  const ForceRequest& request = *ctx.request;
  const double u = request.shear_displacement_m ? request.shear_displacement_m[slot]
                   : request.history            ? request.history[slot].shear.displacement_m
                                                : 0.0;
  const double ks =
      ctx.model->uniform() ? ctx.pair_coefficients.ks : ctx.model->pair_of(slot).shear_stiffness_n_m;
  decide_apart(ctx.decision, slot, request.branch ? request.branch[slot] : 0, u, ks, acc);
}

// The springs and dashpots of a point of weight w (convex_manifold.hpp): w kn, w cn, w ks, w cs.
inline LawCoefficients<double> weighted(LawCoefficients<double> c, double w) {
  if (w == 1.0) return c;
  c.kn *= w;
  c.cn *= w;
  c.ks *= w;
  c.cs *= w;
  return c;
}

// What apply_slot() leaves for the manifold's sharing force: whether the slot is in contact, and its shear
// spring displacement after the Coulomb split.
struct SlotOutcome {
  bool touching = false;
  double shear_m = 0.0;
};

// The forces of a manifold pair's two slots, collected before they are added (or stored) in slot order,
// so that the serial pass sums each body's forces exactly as the threaded pass's gather does.
struct GroupForces {
  SlotForce force[2];
  bool active[2] = {false, false};
};

// What a slot in contact books on every path (apply_slot, lean_point): its recorded forces
// (ForceRequest::record_normal_force, record_shear_force); the count, largest overlap ratio (r_char_m: the
// smaller characteristic radius of the two primitives) and stored energy; in the increment form the
// trapezoid's terms over the step ending here (energy_ledger.hpp) and the history to commit, h.
inline void record_slot_forces(const PassContext& ctx, std::size_t slot, const LawOutcome<double>& law) {
  if (ctx.normal_force) ctx.normal_force[slot] = law.normal_n;
  if (ctx.shear_force) {
    ctx.shear_force[slot] = law.shear.total_n;
    ctx.phase[slot] = law.shear.sliding ? ContactPhase::sliding : ContactPhase::sticking;
  }
}
inline void book_contact(const LawOutcome<double>& law, const LawCoefficients<double>& coeff,
                         double overlap_m, double r_char_m, std::uint32_t a, Accumulator& acc) {
  ++acc.active_contacts;
  const double ratio = overlap_m / r_char_m;
  if (ratio > acc.max_overlap_ratio) {
    acc.max_overlap_ratio = ratio;
    acc.max_overlap_body = a;
  }
  acc.spring_energy_j += law.normal_energy_j;
  if (coeff.has_spring && coeff.tangential) acc.spring_energy_j += law.shear_energy_j;
}
inline void book_increment(const LawOutcome<double>& law, ContactHistory& h, Accumulator& acc) {
  acc.damping_increment_j -= law.damping_work_j;
  acc.slip_increment_j -= law.slip_work_j;
  h.shear.displacement_m = law.shear_m;
  h.shear.spring_force_n = law.shear.spring_n;
  h.dashpot.normal_force_n = law.normal_damping_n;
  h.dashpot.shear_force_n = law.shear.damping_n;
}
// Increment form, a contact that has just ended: the first half of its trapezoid.
inline void book_ended(const EndedWork<double>& ended, Accumulator& acc) {
  acc.damping_increment_j -= ended.damping_work_j;
  acc.slip_increment_j -= ended.slip_work_j;
}

// The contact law at one slot: the one place the pass applies it (contact_law.hpp: the parts' forces and
// the ledger's terms), for every primitive pair and wall. prev is the committed history the slot continues
// from (its own, or one handed over to it), prev_rolling the rolling part's (scenes with rolling
// resistance); image is B's periodic image (zero without one). group: the slot's force goes into group (at
// its index in the pair) instead of the pass's outputs. The rolling part is the slot's own at any weight: a
// manifold point's rolling spring is not shared (its stiffness follows the pair's kn and the slot's radii,
// scene_model.hpp), while its cap follows the point's normal force. Always inlined into the slot loop (the
// call and its arguments cost more than the body of a slot out of contact).
template <bool Increment, bool Rolling, bool Boundary>
__attribute__((always_inline)) inline SlotOutcome apply_slot(
    const PassContext& ctx, std::size_t slot, const ContactSlot& head, const ContactPoint& cp,
    const LawCoefficients<double>& coeff_unit, const ContactHistory& prev, const RollingHistory& prev_rolling,
    const SlotImage& image, Accumulator& acc, GroupForces* group = nullptr, int group_index = 0) {
  const StateView& state = *ctx.state;
  const ForceRequest& request = *ctx.request;
  ForceResult& r = *ctx.result;
  const BoundaryState* const bs = Boundary ? ctx.boundary : nullptr;
  constexpr bool increment = Increment;
  const double dt = request.dt_s;
  const bool wall = head.key.is_wall();
  const std::uint32_t a = head.key.body_a;
  const std::uint32_t b = head.key.body_b;
  const std::uint32_t b_wall = head.primitive_b;  // the wall index of a wall slot
  write_apart<Increment, Rolling>(ctx, slot);
  const bool had_force = carried_force(prev) || (Rolling && carries_moment(prev_rolling));
  const bool exists = cp.overlap_m != kNoContact;
  // Rate form: the branch the slot runs on (frozen, or natural), and u_s.
  const std::uint8_t was = !increment && request.branch ? request.branch[slot] : 0;
  const double shear_m = increment                      ? 0.0
                         : request.shear_displacement_m ? request.shear_displacement_m[slot]
                                                        : prev.shear.displacement_m;
  const bool law_applies = increment ? exists && (cp.overlap_m > 0.0 || had_force)
                                     : exists && (cp.overlap_m > 0.0 || (was & kBranchContact) != 0);
  if (!law_applies) {
    if (!increment && ctx.decision.next)
      decide_apart(ctx.decision, slot, was, shear_m, coeff_unit.ks, acc);  // classic walls: ks = 0
    return {};
  }

  // Kinematics at the contact point. B's image, or a moving wall, moves with the boundary.
  const Vec2 boundary_rate = !bs ? Vec2{} : wall ? wall_rate(*bs, b_wall) : image.rate_m_s;
  const PointKinematics pk = point_kinematics(state, request.dashpot_velocity, cp, a, b, wall, bs != nullptr,
                                              image.shift_m, boundary_rate);
  const Vec2 n_ab = cp.normal;
  const Vec2 t_ab = pk.tangent;
  const Vec2 ra = pk.arm_a;
  const Vec2 rb = pk.arm_b;
  const LawKinematics<double>& kin = pk.law;
  const LawHistory<double> before = law_history(prev);
  // The rolling part's relative rotation rate omega_A - omega_B (omega_A against a wall).
  RollingKinematics<double> roll_kin{0.0, 0.0};
  if (Rolling) {
    const double* dv = request.dashpot_velocity;
    roll_kin.rotation_rate_rad_s = wall ? state.omega(a) : state.omega(a) - state.omega(b);
    roll_kin.dashpot_rotation_rate_rad_s = !dv    ? roll_kin.rotation_rate_rad_s
                                           : wall ? dv[3 * a + 2]
                                                  : dv[3 * a + 2] - dv[3 * b + 2];
  }
  if (increment && !(cp.overlap_m > 0.0)) {
    // Increment form, contact just ended: the force of the last committed step still does work over this
    // step (the trapezoid's first half; energy_ledger.hpp). The springs let go.
    book_ended(contact_law_ended(kin, before, dt), acc);
    if (Rolling) {
      const EndedWork<double> rolled =
          rolling_law_ended(rolling_law(ctx.model->rolling_slot[slot]), roll_kin, prev_rolling.angle_rad,
                            prev_rolling.dashpot_moment_n_m, dt);
      acc.damping_increment_j -= rolled.damping_work_j;
      acc.rolling_increment_j -= rolled.slip_work_j;
    }
    return {};
  }

  const LawCoefficients<double> coeff = weighted(coeff_unit, cp.stiffness_weight);
  // The spring pushes with spring_force_scale kn delta (a clipped manifold point); its energy stays
  // kn delta^2 / 2.
  LawCoefficients<double> push = coeff;
  push.kn *= cp.spring_force_scale;
  // The rate form runs on the frozen branch (or the natural one), decided after an accepted step
  // (decide_slot) with the forces the slot pushes with.
  LawOutcome<double> law;
  if (increment) {
    law = contact_law_increment(push, kin, before, dt);
  } else {
    LawBranch<double> branch = request.branch ? branch_of(was) : natural_branch(push, kin, shear_m, true);
    double u = shear_m;
    if (ctx.decision.next)
      branch = decide_slot(push, decision_kinematics(kin, request, slot), branch, was, slot, ctx.decision, &u,
                           acc.projection_released_j, acc.projection_changed, acc.branch_switched);
    if (!branch.contact) return {};
    law = contact_law_frozen(push, kin, u, branch);
  }
  if (cp.spring_force_scale != 1.0) law.normal_energy_j = normal_spring_energy(coeff.kn, cp.overlap_m);

  RollingOutcome<double> roll{};
  if (Rolling) {
    const RollingLaw<double> rl = rolling_law(ctx.model->rolling_slot[slot]);
    roll = increment
               ? rolling_law_increment(rl, roll_kin, prev_rolling.angle_rad, prev_rolling.dashpot_moment_n_m,
                                       law.normal_n, dt)
               : rolling_law_rate<false>(
                     rl, roll_kin,
                     request.rolling_angle_rad ? request.rolling_angle_rad[slot] : prev_rolling.angle_rad,
                     law.normal_n, normal_spring_rate(push.kn, kin.separation_rate_m_s), true,
                     rolling_mode_of(request, slot));
  }
  const double moment_on_a = Rolling ? roll.moment.total_n_m : 0.0;

  const Vec2 force_on_b = law.normal_n * n_ab + law.shear.total_n * t_ab;
  if (bs) {
    if (wall)
      add_wall_sums(acc.boundary, b_wall, force_on_b, ra);
    else
      add_pair_sums(acc.boundary, image, force_on_b, state.x(b) + image.shift_m - state.x(a));
    if (!increment) acc.external_power_w -= dot(force_on_b, boundary_rate);
  }
  if (group) {
    group->force[group_index] = Rolling ? slot_force_of(wall, ra, rb, force_on_b, moment_on_a)
                                        : slot_force_of(wall, ra, rb, force_on_b);
    group->active[group_index] = true;
  } else if (ctx.scatter_force) {
    if (Rolling)
      add_contact_force(ctx.scatter_force, a, b, wall, ra, rb, force_on_b, moment_on_a);
    else
      add_contact_force(ctx.scatter_force, a, b, wall, ra, rb, force_on_b);
  } else {
    ctx.slot_force[slot] = Rolling ? slot_force_of(wall, ra, rb, force_on_b, moment_on_a)
                                   : slot_force_of(wall, ra, rb, force_on_b);
    ctx.slot_active[slot] = 1;
  }

  record_slot_forces(ctx, slot, law);
  const Scene& scene = *ctx.scene;
  const double r_char_a = scene.primitives[head.primitive_a].characteristic_radius_m;
  const double r_char =
      wall ? r_char_a : std::min(r_char_a, scene.primitives[head.primitive_b].characteristic_radius_m);
  book_contact(law, coeff, cp.overlap_m, r_char, a, acc);

  if (increment) {
    book_increment(law, r.new_history[slot], acc);
  } else {
    ctx.shear_rate[slot] = law.shear_rate_m_s;
    acc.damping_power_w -= law.damping_power_w;
    if (law.shear.sliding) acc.slip_power_w += law.slip_power_w;
  }
  if (Rolling) book_rolling(ctx, slot, increment, roll, acc);
  if (request.record_contacts) {
    ContactRecord rec;
    rec.slot = static_cast<std::uint32_t>(slot);
    rec.point = cp.point;
    rec.normal = n_ab;
    rec.overlap_m = cp.overlap_m;
    rec.normal_force_n = law.normal_n;
    rec.shear_force_n = law.shear.total_n;
    rec.sliding = law.shear.sliding;
    rec.stiffness_weight = cp.stiffness_weight;
    rec.spring_force_scale = cp.spring_force_scale;
    r.contacts.push_back(rec);
  }
  return {true, law.shear_m};
}

// The law at one point of a manifold pair in the central-difference step's common case (lean_points):
// what apply_slot() computes there, the same expressions in the same order, so the same bits, with what
// both points share read once by the caller (the bodies' motion, the characteristic radius, whether the
// slot's committed history still owes a force) and no output written twice.
template <bool Boundary>
__attribute__((always_inline)) inline SlotOutcome lean_point(
    const PassContext& ctx, std::size_t slot, const ContactPoint& cp,
    const LawCoefficients<double>& coeff_unit, const ContactHistory& prev, bool had_force,
    const PairMotion& motion, const SlotImage& image, double r_char_m, std::uint32_t a, GroupForces& group,
    int index, Accumulator& acc) {
  const double dt = ctx.request->dt_s;
  if (!(cp.overlap_m != kNoContact && (cp.overlap_m > 0.0 || had_force))) {
    write_apart<true, false>(ctx, slot);
    return {};
  }
  const Vec2 boundary_rate = Boundary ? image.rate_m_s : Vec2{};
  const PointKinematics pk = kinematics_at<false, Boundary>(motion, cp, boundary_rate);
  const LawHistory<double> before = law_history(prev);
  if (!(cp.overlap_m > 0.0)) {
    write_apart<true, false>(ctx, slot);
    book_ended(contact_law_ended(pk.law, before, dt), acc);
    return {};
  }
  const LawCoefficients<double> coeff = weighted(coeff_unit, cp.stiffness_weight);
  LawCoefficients<double> push = coeff;
  push.kn *= cp.spring_force_scale;
  LawOutcome<double> law = contact_law_increment(push, pk.law, before, dt);
  if (cp.spring_force_scale != 1.0) law.normal_energy_j = normal_spring_energy(coeff.kn, cp.overlap_m);
  const Vec2 force_on_b = law.normal_n * cp.normal + law.shear.total_n * pk.tangent;
  if (Boundary) add_pair_sums(acc.boundary, image, force_on_b, motion.xb - motion.xa);
  group.force[index] = slot_force_of(false, pk.arm_a, pk.arm_b, force_on_b);
  group.active[index] = true;
  record_slot_forces(ctx, slot, law);
  book_contact(law, coeff, cp.overlap_m, r_char_m, a, acc);
  book_increment(law, ctx.result->new_history[slot], acc);
  return {true, law.shear_m};
}

// Both points of a manifold pair in the central-difference step's common case (increment form, no rolling
// part, no contact records): apply_slot() at each, after the hand-over, with the bodies' motion and the
// characteristic radius read once.
template <bool Boundary>
__attribute__((always_inline)) inline void lean_points(const PassContext& ctx, std::size_t k,
                                                       const ContactSlot& head, const ContactPoint* cp,
                                                       const LawCoefficients<double>& coeff,
                                                       const ContactHistory* prev, const SlotImage& image,
                                                       GroupForces& group, SlotOutcome* outcome,
                                                       Accumulator& acc) {
  const std::uint32_t a = head.key.body_a, b = head.key.body_b;
  const PairMotion motion =
      pair_motion(*ctx.state, ctx.request->dashpot_velocity, a, b, false, Boundary, image.shift_m);
  const std::vector<PrimitiveRef>& primitives = ctx.scene->primitives;
  const double r_char_m = std::min(primitives[head.primitive_a].characteristic_radius_m,
                                   primitives[head.primitive_b].characteristic_radius_m);
  outcome[0] = lean_point<Boundary>(ctx, k, cp[0], coeff, prev[0], carried_force_bits(prev[0]), motion, image,
                                    r_char_m, a, group, 0, acc);
  outcome[1] = lean_point<Boundary>(ctx, k + 1, cp[1], coeff, prev[1], carried_force_bits(prev[1]), motion,
                                    image, r_char_m, a, group, 1, acc);
}

// A manifold pair: its bodies' centroids (B's image's), and the image.
struct PairFrame {
  std::uint32_t a, b;
  Vec2 xa, xb;
  SlotImage image;
};

// An extra force of a manifold pair on B at `point` (minus it on A), added into the force of its slot
// `index` in the pair, and into the boundary's sums as the law's forces are.
template <bool Increment, bool Boundary>
inline void add_group_force(const PassContext& ctx, const PairFrame& pair, GroupForces& group, int index,
                            Vec2 point, Vec2 force_on_b, Accumulator& acc) {
  const SlotForce extra = slot_force_of(false, point - pair.xa, point - pair.xb, force_on_b);
  SlotForce& sf = group.force[index];
  if (!group.active[index]) sf = SlotForce{};
  sf.force_on_b += extra.force_on_b;
  sf.torque_a += extra.torque_a;
  sf.torque_b += extra.torque_b;
  group.active[index] = true;
  if (Boundary && ctx.boundary) {
    add_pair_sums(acc.boundary, pair.image, force_on_b, pair.xb - pair.xa);
    if (!Increment) acc.external_power_w -= dot(force_on_b, pair.image.rate_m_s);
  }
}

// A manifold pair's forces into the generalized force (serial) or the slots' stored forces (threaded), in
// slot order: each slot's one sum, as the gather adds them.
inline void commit_group(const PassContext& ctx, std::size_t k, std::uint32_t a, std::uint32_t b,
                         const GroupForces& group) {
  for (int s = 0; s < 2; ++s) {
    if (!group.active[s]) continue;
    const SlotForce& sf = group.force[s];
    if (double* f = ctx.scatter_force) {
      f[3 * a] -= sf.force_on_b.x;
      f[3 * a + 1] -= sf.force_on_b.y;
      f[3 * a + 2] -= sf.torque_a;
      f[3 * b] += sf.force_on_b.x;
      f[3 * b + 1] += sf.force_on_b.y;
      f[3 * b + 2] += sf.torque_b;
    } else {
      ctx.slot_force[k + static_cast<std::size_t>(s)] = sf;
      ctx.slot_active[k + static_cast<std::size_t>(s)] = 1;
    }
  }
}

// The force that makes a manifold's shared stiffness conservative (convex_manifold.hpp, ManifoldShare):
// G = (dw/dL) sum over its points in contact of (kn delta^2 + ks u_s^2) / 2, at each moving end of the cut
// edge, -G end_sign along the face on the incident core.
template <bool Increment, bool Boundary>
inline void apply_share_force(const PassContext& ctx, const PairFrame& pair, const ContactPoint* cp,
                              const SlotOutcome* outcome, const ManifoldShare& share,
                              const LawCoefficients<double>& coeff, GroupForces& group, Accumulator& acc) {
  if (share.weight_slope_per_m == 0.0 || share.ends == 0) return;
  double energy_sum = 0.0;  // sum of (kn delta^2 + ks u_s^2) / 2 at unit weight
  for (int s = 0; s < 2; ++s) {
    if (!outcome[s].touching) continue;
    energy_sum += 0.5 * (coeff.kn * cp[s].overlap_m * cp[s].overlap_m +
                         coeff.ks * outcome[s].shear_m * outcome[s].shear_m);
  }
  if (energy_sum == 0.0) return;
  const double g = share.weight_slope_per_m * energy_sum;
  for (int e = 0; e < share.ends; ++e) {
    const Vec2 on_incident = share.tangent * (-g * share.end_along_t[e]);
    add_group_force<Increment, Boundary>(ctx, pair, group, e, share.end_point[e],
                                         share.incident_is_b ? on_incident : -on_incident, acc);
  }
  // Along each point's push: its normal (A -> B) times spring_force_scale is the push on B per unit
  // overlap, and the incident core gets -G dL/ds of it (B when it is the incident, else A: the same force
  // on B with the sign of the normal's orientation).
  for (int s = 0; s < 2; ++s) {
    if (share.along_s[s] == 0.0) continue;
    const Vec2 push_on_b = cp[s].normal * cp[s].spring_force_scale;
    add_group_force<Increment, Boundary>(ctx, pair, group, s, cp[s].point,
                                         push_on_b * (-g * share.along_s[s]), acc);
  }
}

// collide_convex() with two placed polygons' manifold called here, without the dispatch (the same call).
// face (optional): the pair's reference face to reuse (reference_face.hpp), polygons only.
inline bool manifold_of(const PlacedShape& a, const PlacedShape& b, ContactPoint* out, ManifoldShare* share,
                        double reach_m, FaceChoice* face = nullptr) {
  if (a.kind == ShapeKind::polygon && b.kind == ShapeKind::polygon && a.normals && b.normals)
    return convex_manifold(placed_polygon_core(a), placed_polygon_core(b), out, share, reach_m, face);
  return collide_convex(a, b, out, share, reach_m);
}

// manifold_of() with the pair's remembered reference face (ctx.face_memory): reused where the pose bound
// of reference_face.hpp proves the search would choose it again, and a new search's choice remembered.
__attribute__((always_inline)) inline bool remembered_manifold(const PassContext& ctx, std::size_t k,
                                                               const ContactSlot& head, const PlacedShape& a,
                                                               const PlacedShape& b, Vec2 xa, Vec2 xb,
                                                               ContactPoint* out, ManifoldShare* share,
                                                               double reach_m) {
  if (!ctx.face_memory) return manifold_of(a, b, out, share, reach_m);
  FaceMemory& memory = ctx.face_memory[k];
  const StateView& state = *ctx.state;
  const PairPose pose{xb - xa, state.theta(head.key.body_a), state.theta(head.key.body_b)};
  FaceChoice face;
  face.reuse = face_reusable(memory, head.primitive_a, head.primitive_b, pose);
  face.b_face = memory.b_face != 0;
  face.edge = memory.edge;
  face.apart = memory.apart != 0;
  // The cores are made per pair, not once per polygon and evaluation: in a dilute gas most polygons are
  // in no candidate pair, and making every polygon's core costs more than the dense bed saves.
  bool touching = false;
  if (a.kind == ShapeKind::polygon && b.kind == ShapeKind::polygon && a.normals && b.normals) {
    const ConvexCore core_a = placed_polygon_core(a), core_b = placed_polygon_core(b);
    // A face remembered apart that still holds: apart, as convex_manifold() would find (reference_face.hpp).
    if (face.reuse && face.apart && remembered_apart(face, core_a, core_b, reach_m)) return false;
    touching = convex_manifold(core_a, core_b, out, share, reach_m, &face);
  } else {
    touching = collide_convex(a, b, out, share, reach_m);
  }
  if (face.searched) {
    const std::vector<PrimitiveRef>& primitives = ctx.scene->primitives;
    remember_face(memory, head.primitive_a, head.primitive_b, face, pose,
                  primitives[head.primitive_a].bounding_radius_m,
                  primitives[head.primitive_b].bounding_radius_m, xa, xb);
  }
  return touching;
}

inline bool is_convex_kind(ShapeKind k) { return k == ShapeKind::polygon || k == ShapeKind::segment; }

// The extent of a convex core (a polygon's vertices, a segment's ends) along u: its lowest and highest
// projection.
inline void core_extent(const PlacedShape& s, Vec2 u, double& lo, double& hi) {
  if (s.kind == ShapeKind::segment) {
    const double p0 = dot(s.p0, u), p1 = dot(s.p1, u);
    lo = std::min(p0, p1);
    hi = std::max(p0, p1);
    return;
  }
  lo = hi = dot(s.vertices[0], u);
  for (int k = 1; k < s.vertex_count; ++k) {
    const double p = dot(s.vertices[k], u);
    lo = std::min(lo, p);
    hi = std::max(hi, p);
  }
}

// Whether the cores of a and b are separated along the line from A's centroid to B's (d) by more than
// their roundings' sum: a separating axis like any other, and the likeliest one for a pair within the skin.
// Two polygons with coordinate runs that fit the lanes read them there (separating_axes_lanes.hpp: the same
// extremes).
inline bool cores_apart_along(const PlacedShape& a, const PlacedShape& b, Vec2 d) {
  const auto fits = [](const PlacedShape& s) {
    return s.xy != nullptr && s.vertex_count >= 3 && s.vertex_count <= kAxisLaneVertices;
  };
  double a_lo, a_hi, b_lo, b_hi;
  if (fits(a) && fits(b) && axis_lanes_supported()) {
    run_extents_lanes(a.xy, a.vertex_count, b.xy, b.vertex_count, d, a_hi, b_lo);
  } else {
    core_extent(a, d, a_lo, a_hi);
    core_extent(b, d, b_lo, b_hi);
  }
  const double reach = (a.radius_m + b.radius_m) * norm(d);
  return b_lo - a_hi > reach * (1.0 + 1e-9) + 1e-300;
}

// Evaluates slots [begin, end) (whole groups); Increment, Rolling, Boundary: the request's shear form,
// ctx.rolling and ctx.boundary != nullptr as constants.
template <bool Increment, bool Rolling, bool Boundary>
void evaluate_slots_as(const PassContext& ctx, std::size_t begin, std::size_t end,
                       std::vector<ContactPoint>& scratch, Accumulator& acc) {
  const Scene& scene = *ctx.scene;
  const StateView& state = *ctx.state;
  const ForceRequest& request = *ctx.request;
  const std::vector<ContactSlot>& slots = ctx.list->slots;
  constexpr bool increment = Increment;
  const BoundaryState* const bs = Boundary ? ctx.boundary : nullptr;
  ShiftedVertices shifted_vertices;
  // Written before they are read for each group that uses them (not cleared per group: a polygon pair's
  // are large).
  ContactPoint single;
  ContactPoint pair_points[2];
  ManifoldShare share;
  PlacedShape local_a, local_b;
  // Manifold pairs take lean_points() in the central-difference step's common case.
  const bool lean = !request.record_contacts;

  std::size_t k = begin;
  while (k < end) {
    const ContactSlot& head = slots[k];
    const std::size_t count = head.slot_count;
    assert(head.key.slot == 0);
    const bool wall = head.key.is_wall();
    const std::uint32_t a = head.key.body_a;
    const std::uint32_t b = head.key.body_b;
    const ContactPoint* contact_points;
    SlotImage image;  // B's periodic image (pairs), zero without one
    bool manifold = false;
    Vec2 xb_image;  // a manifold pair's B centroid at its image
    if (ctx.circle_radius && count == 1) {
      // Circles only: centres and radii from compact arrays.
      const Vec2 xa = ctx.circle_centre[head.primitive_a];
      const double ra_m = ctx.circle_radius[head.primitive_a];
      if (wall) {
        collide_wall(centred_circle(xa, ra_m), ctx.walls[head.primitive_b], &single);
      } else {
        if (bs) image = pair_image(*bs, state.x(a), state.x(b));
        const Vec2 xb =
            bs ? ctx.circle_centre[head.primitive_b] + image.shift_m : ctx.circle_centre[head.primitive_b];
        const double rb_m = ctx.circle_radius[head.primitive_b];
        const bool frozen_contact = !increment && request.branch && (request.branch[k] & kBranchContact) != 0;
        if (circles_certainly_apart(xa, ra_m, xb, rb_m) && !frozen_contact) {
          const ContactHistory* h = request.history ? request.history + k : nullptr;
          const bool had = (h && carried_force(*h)) ||
                           (Rolling && request.rolling_history && carries_moment(request.rolling_history[k]));
          if (!had || !increment) {
            write_apart_decided<Increment, Rolling>(ctx, k, acc);  // apart, and nothing to finish
            k += 1;
            continue;
          }
        }
        single = circle_circle(xa, ra_m, xb, rb_m);
      }
      contact_points = &single;
    } else {
      const PlacedShape* pa = ctx.placed + head.primitive_a;
      const PlacedShape* pb = wall ? nullptr : ctx.placed + head.primitive_b;
      if (ctx.circle_radius) {  // nothing was placed
        local_a = centred_circle(ctx.circle_centre[head.primitive_a], ctx.circle_radius[head.primitive_a]);
        pa = &local_a;
        if (!wall) {
          local_b = centred_circle(ctx.circle_centre[head.primitive_b], ctx.circle_radius[head.primitive_b]);
          pb = &local_b;
        }
      }
      if (bs && !wall) {
        image = pair_image(*bs, state.x(a), state.x(b));
        if (image.index_x != 0.0 || image.index_y != 0.0) {
          local_b = shifted(*pb, image.shift_m, shifted_vertices);
          pb = &local_b;
        }
      }
      manifold = !wall && count == 2 && is_convex_kind(pa->kind) && is_convex_kind(pb->kind);
      if (manifold) xb_image = bs ? state.x(b) + image.shift_m : state.x(b);
      // A manifold pair certainly out of reach is apart without its manifold, unless a slot still owes the
      // second half of a trapezoid (or is frozen in contact): the bounding circles about the two centroids
      // apart, the cores separated along the line of centroids, or (collide_convex) along an edge normal,
      // by more than the roundings' sum.
      const bool skippable =
          manifold && ctx.fast_path &&
          !(!increment && request.branch &&
            ((request.branch[k] | request.branch[k + 1]) & kBranchContact) != 0) &&
          !(increment && request.history &&
            (carried_force_bits(request.history[k]) || carried_force_bits(request.history[k + 1]))) &&
          !(increment && Rolling && request.rolling_history &&
            (carries_moment(request.rolling_history[k]) || carries_moment(request.rolling_history[k + 1])));
      if (skippable) {
        const double reach = scene.primitives[head.primitive_a].bounding_radius_m +
                             scene.primitives[head.primitive_b].bounding_radius_m;
        const Vec2 gap = xb_image - state.x(a);
        if (dot(gap, gap) > reach * reach * (1.0 + 1e-9) || cores_apart_along(*pa, *pb, gap)) {
          write_apart_decided<Increment, Rolling>(ctx, k, acc);
          write_apart_decided<Increment, Rolling>(ctx, k + 1, acc);
          k += 2;
          continue;
        }
      }
      if (ctx.fast_path && count == 1 && pa->kind == ShapeKind::circle &&
          (wall || pb->kind == ShapeKind::circle)) {
        if (wall)
          collide_wall(*pa, ctx.walls[head.primitive_b], &single);
        else
          single = circle_circle(pa->p0, pa->radius_m, pb->p0, pb->radius_m);
        contact_points = &single;
      } else {
        if (manifold) {  // its two points into pair_points, not the scratch vector
          if (!remembered_manifold(
                  ctx, k, head, *pa, *pb, state.x(a), xb_image, pair_points, &share,
                  skippable ? pa->radius_m + pb->radius_m : std::numeric_limits<double>::infinity())) {
            write_apart_decided<Increment, Rolling>(ctx, k, acc);
            write_apart_decided<Increment, Rolling>(ctx, k + 1, acc);
            k += 2;
            continue;
          }
          contact_points = pair_points;
        } else {
          scratch.resize(count);
          if (wall)
            collide_wall(*pa, ctx.walls[head.primitive_b], scratch.data());
          else
            collide(*pa, *pb, scratch.data());
          contact_points = scratch.data();
        }
      }
    }

    LawCoefficients<double> coeff;
    if (!ctx.model->uniform()) {
      coeff = law_coefficients(slot_coefficients(ctx.model->pair_of(k), head));
    } else if (!wall) {
      coeff = ctx.pair_coefficients;
      coeff.cn = head.normal_damping_n_s_m;
      coeff.cs = head.shear_damping_n_s_m;
    } else {
      coeff = ctx.wall_coefficients;
    }
    const RollingHistory* const rolling_history = Rolling ? request.rolling_history : nullptr;
    if (manifold) {
      const ContactHistory* const history = request.history;
      ContactHistory prev[2] = {history ? history[k] : ContactHistory{},
                                history ? history[k + 1] : ContactHistory{}};
      RollingHistory prev_rolling[2];
      if (rolling_history) {
        prev_rolling[0] = rolling_history[k];
        prev_rolling[1] = rolling_history[k + 1];
      }
      if (history && increment) hand_over_manifold(contact_points, prev, prev_rolling);
      GroupForces group;
      SlotOutcome outcome[2];
      if (Increment && !Rolling && lean) {
        lean_points<Boundary>(ctx, k, head, contact_points, coeff, prev, image, group, outcome, acc);
      } else {
        outcome[0] = apply_slot<Increment, Rolling, Boundary>(ctx, k, head, contact_points[0], coeff, prev[0],
                                                              prev_rolling[0], image, acc, &group, 0);
        outcome[1] = apply_slot<Increment, Rolling, Boundary>(
            ctx, k + 1, head, contact_points[1], coeff, prev[1], prev_rolling[1], image, acc, &group, 1);
      }
      const PairFrame pair{a, b, state.x(a), xb_image, image};
      apply_share_force<Increment, Boundary>(ctx, pair, contact_points, outcome, share, coeff, group, acc);
      commit_group(ctx, k, a, b, group);
    } else {
      for (std::size_t s = 0; s < count; ++s)
        apply_slot<Increment, Rolling, Boundary>(ctx, k + s, head, contact_points[s], coeff,
                                                 request.history ? request.history[k + s] : ContactHistory{},
                                                 rolling_history ? rolling_history[k + s] : RollingHistory{},
                                                 image, acc);
    }
    k += count;
  }
}

// evaluate_slots_as() with the runtime flags (shear form, rolling, boundary) turned into its template
// arguments one at a time.
template <bool... Known>
void evaluate_slots_with(const std::array<bool, 3>& flags, const PassContext& ctx, std::size_t begin,
                         std::size_t end, std::vector<ContactPoint>& scratch, Accumulator& acc) {
  if constexpr (sizeof...(Known) == 3) {
    (void)flags;
    evaluate_slots_as<Known...>(ctx, begin, end, scratch, acc);
  } else if (flags[sizeof...(Known)]) {
    evaluate_slots_with<Known..., true>(flags, ctx, begin, end, scratch, acc);
  } else {
    evaluate_slots_with<Known..., false>(flags, ctx, begin, end, scratch, acc);
  }
}

void evaluate_slots(const PassContext& ctx, std::size_t begin, std::size_t end,
                    std::vector<ContactPoint>& scratch, Accumulator& acc) {
  evaluate_slots_with<>({ctx.request->form == ShearForm::increment, ctx.rolling, ctx.boundary != nullptr},
                        ctx, begin, end, scratch, acc);
}

// Gravity and external loads on body i (after its contact forces); external power of loads and of
// guides (moving fixed bodies and the guided DOFs of others, guided_body.hpp).
inline void add_body_loads(const Scene& scene, const StateView& state, const ForceRequest& request, double* f,
                           std::size_t i, Accumulator& acc) {
  const Body& body = scene.bodies[i];
  if (body.fixed) {
    // The driver of a prescribed motion supplies minus the contact force on it.
    acc.external_power_w -= f[3 * i] * body.prescribed_velocity_m_s.x +
                            f[3 * i + 1] * body.prescribed_velocity_m_s.y +
                            f[3 * i + 2] * body.prescribed_omega_rad_s;
    return;
  }
  if (body.partly_guided()) {
    acc.external_power_w += add_guided_body_loads(body, scene.gravity_m_s2, request.load_scale, f + 3 * i,
                                                  state.velocity + 3 * i);
    return;
  }
  const Vec2 load = request.load_scale * body.external_force_n;
  const double torque = request.load_scale * body.external_torque_n_m;
  f[3 * i] += body.mass_kg * scene.gravity_m_s2.x + load.x;
  f[3 * i + 1] += body.mass_kg * scene.gravity_m_s2.y + load.y;
  f[3 * i + 2] += torque;
  acc.external_power_w += load.x * state.velocity[3 * i] + load.y * state.velocity[3 * i + 1] +
                          torque * state.velocity[3 * i + 2];
}

// Bodies [begin, end) after their contact forces are final: the caller's hook, or gravity and loads.
constexpr std::size_t kBodyChunk = 1024;
// Slots per segment of the streamed serial disc pass (about 1000 bodies at 2 slots per disc); the blocks of
// ContactList::body_reach.
constexpr std::size_t kStreamSlots = kReachBlockSlots;
void finish_bodies(const Scene& scene, const StateView& state, const ForceRequest& request, double* f,
                   std::size_t begin, std::size_t end, std::size_t part, Accumulator& acc) {
  const BodyHook& hook = request.hooks.bodies;
  if (hook.run) {
    for (std::size_t b = begin; b < end; b += kBodyChunk) {
      const std::size_t chunk_end = std::min(end, b + kBodyChunk);
      hook.run(hook.context, f, b, chunk_end, part);
    }
    return;
  }
  for (std::size_t i = begin; i < end; ++i) add_body_loads(scene, state, request, f, i, acc);
}

// The body forces of [zeroed, end) zeroed on demand, ahead of the slots that add into them: operator()(b)
// zeroes them up to body b (at most end) unless done already.
struct ZeroAhead {
  double* f;
  std::size_t zeroed;  // the bodies from the first one given up to zeroed are zeroed
  std::size_t end;
  void operator()(std::size_t body) {
    body = std::min(body, end);
    if (body <= zeroed) return;
    std::fill(f + 3 * zeroed, f + 3 * body, 0.0);
    zeroed = body;
  }
};

// The disc pass over slots [slot_begin, slot_end), whose bodies A lie in [body_begin, body_end), and then
// over those bodies. The slots run in segments of kStreamSlots (the blocks of body_reach), and the forces
// are zeroed just ahead of each segment (body_reach is a prefix maximum, so that holds in any slot order).
// When the list's pairs ascend, the pass is streamed: after each segment the bodies whose forces are final
// are finished while their forces and velocities are still in cache, since slots are sorted by body A and
// every pair has B > A, so no later slot touches a body below the next slot's A. The bodies of
// [skip_begin, skip_end) (ascending) are left to the caller (the threaded pass's gathered bodies, which
// slots of another range touch too). The hook sees the other bodies in consecutive runs in body order, and
// every sum continues in slot or body order, so the bits are those of one pass over all slots followed by
// one over all bodies.
void stream_disc_slots(const Scene& scene, const StateView& state, const ContactList& list,
                       const ForceRequest& request, const double* radius_m, DiscPassOutput& out,
                       ForceResult& r, std::size_t slot_begin, std::size_t slot_end, std::size_t body_begin,
                       std::size_t body_end, const std::uint32_t* skip_begin, const std::uint32_t* skip_end,
                       std::size_t part, Accumulator& slot_acc, Accumulator& body_acc) {
  double* f = out.force;
  ZeroAhead zero_to{f, body_begin, body_end};
  const std::uint32_t* next_skip = skip_begin;
  const auto finish = [&](std::size_t from, std::size_t to) {  // [from, to) but the skipped bodies
    for_each_unskipped_run(from, to, next_skip, skip_end, [&](std::size_t b0, std::size_t b1) {
      finish_bodies(scene, state, request, f, b0, b1, part, body_acc);
    });
  };
  std::size_t finished = body_begin;  // the bodies of [body_begin, finished) are done
  for (std::size_t k0 = slot_begin; k0 < slot_end; k0 = out.end) {
    out.begin = k0;
    out.end = std::min(slot_end, (k0 / kStreamSlots + 1) * kStreamSlots);
    zero_to(list.body_reach[(out.end - 1) / kStreamSlots]);
    evaluate_disc_slots(scene, state, list, request, radius_m, out, r, slot_acc);
    const std::size_t ready = out.end < slot_end ? list.slots[out.end].key.body_a : body_end;
    if (list.pairs_ascending && ready >= finished + kBodyChunk) {
      zero_to(ready);  // bodies no slot touches yet
      finish(finished, ready);
      finished = ready;
    }
  }
  zero_to(body_end);
  finish(finished, body_end);
}

// Body -> slot table of a list build: each body's slots in ascending order, entry 2 slot + role.
void build_gather_table(const ContactList& list, std::size_t n, ForceWorkspace& ws) {
  const std::size_t n_slots = list.slots.size();
  ws.gather_start.assign(n + 1, 0);
  for (const ContactSlot& s : list.slots) {
    ++ws.gather_start[s.key.body_a + 1];
    if (!s.key.is_wall()) ++ws.gather_start[s.key.body_b + 1];
  }
  for (std::size_t i = 0; i < n; ++i) ws.gather_start[i + 1] += ws.gather_start[i];
  ws.gather_entry.resize(ws.gather_start[n]);
  std::vector<std::uint32_t> fill(ws.gather_start.begin(), ws.gather_start.end() - 1);
  for (std::size_t k = 0; k < n_slots; ++k) {  // ascending k: each body's entries come out sorted
    const ContactKey& key = list.slots[k].key;
    ws.gather_entry[fill[key.body_a]++] = static_cast<std::uint32_t>(2 * k);
    if (!key.is_wall()) ws.gather_entry[fill[key.body_b]++] = static_cast<std::uint32_t>(2 * k + 1);
  }
  ws.gather_list = &list;
  ws.gather_build = list.build_count;
  ws.gather_slots = n_slots;
}

}  // namespace

void merge_into(ForceAccumulator& into, const ForceAccumulator& part) {
  into.spring_energy_j += part.spring_energy_j;
  into.damping_increment_j += part.damping_increment_j;
  into.slip_increment_j += part.slip_increment_j;
  into.rolling_increment_j += part.rolling_increment_j;
  into.damping_power_w += part.damping_power_w;
  into.slip_power_w += part.slip_power_w;
  into.rolling_power_w += part.rolling_power_w;
  into.external_power_w += part.external_power_w;
  into.active_contacts += part.active_contacts;
  into.projection_released_j += part.projection_released_j;
  into.rolling_released_j += part.rolling_released_j;
  into.projection_changed = into.projection_changed || part.projection_changed;
  into.branch_switched = into.branch_switched || part.branch_switched;
  merge_boundary(into.boundary, part.boundary);
  if (part.max_overlap_ratio > into.max_overlap_ratio) {  // first maximum in slot order, as serially
    into.max_overlap_ratio = part.max_overlap_ratio;
    into.max_overlap_body = part.max_overlap_body;
  }
}

bool loop_threaded(bool threaded_pass, std::size_t count, std::size_t min_items) {
  return count >= min_items && threaded_pass && omp_get_max_threads() > 1;
}

// Whether every primitive is a circle centred on its body (cached per scene in the workspace).
static void update_circle_cache(const Scene& scene, ForceWorkspace& ws) {
  if (ws.circle_scene == &scene && ws.circle_primitives == scene.primitives.size()) return;
  ws.circle_scene = &scene;
  ws.circle_primitives = scene.primitives.size();
  ws.all_circles = true;
  ws.circle_radius_m.resize(scene.primitives.size());
  ws.circle_offset_m.resize(scene.primitives.size());
  for (std::size_t p = 0; p < scene.primitives.size(); ++p) {
    const PrimitiveRef& ref = scene.primitives[p];
    const Shape& s = scene.bodies[ref.body].shapes[ref.shape];
    if (s.kind != ShapeKind::circle) ws.all_circles = false;
    ws.circle_radius_m[p] = s.radius_m;
    ws.circle_offset_m[p] = s.p0;
  }
  ws.plain_discs = ws.all_circles && is_plain_disc_scene(scene);
  if (!ws.all_circles) {
    ws.circle_radius_m = {};
    ws.circle_offset_m = {};
  }
}

// World centres of circles: the arithmetic of place_range() for p0 (no rotation when centred).
static void place_centres(const Scene& scene, const StateView& state, ForceWorkspace& ws, std::size_t begin,
                          std::size_t end) {
  for (std::size_t p = begin; p < end; ++p) {
    const std::uint32_t body = scene.primitives[p].body;
    const Vec2 x = state.x(body);
    const Vec2 offset = ws.circle_offset_m[p];
    if (offset.x == 0.0 && offset.y == 0.0) {
      ws.circle_centre_m[p] = x;
      continue;
    }
    const double th = state.theta(body);
    ws.circle_centre_m[p] = x + rotate(offset, std::cos(th), std::sin(th));
  }
}

void evaluate_forces(const Scene& scene, const StateView& state, const ContactList& list,
                     const ForceRequest& given_request, ForceWorkspace& ws, ForceResult& r) {
  // A periodic scene evaluated without a boundary state: its domain as it is, at rest.
  BoundaryState resting;
  ForceRequest with_boundary;
  const bool add_boundary = given_request.boundary == nullptr && scene.domain.any_periodic();
  if (add_boundary) {
    resting.box = scene.domain;
    with_boundary = given_request;
    with_boundary.boundary = &resting;
  }
  const ForceRequest& request = add_boundary ? with_boundary : given_request;
  const std::size_t n = state.body_count;
  const std::size_t n_slots = list.slots.size();
  const ForcePaths& options = request.paths;
  // Per-slot arrays are resized only (no reallocation once sized); evaluate_slots writes every slot.
  if (request.record_normal_force)
    r.normal_force_n.resize(n_slots);
  else
    r.normal_force_n.clear();
  if (request.record_shear_force) {
    r.shear_force_n.resize(n_slots);
    r.phase.resize(n_slots);
  } else {
    r.shear_force_n.clear();
    r.phase.clear();
  }
  ContactHistory* const commit = request.hooks.commit_history;
  if (commit && (request.form != ShearForm::increment || request.history != commit))
    throw std::logic_error("evaluate_forces: commit_history needs the increment form and history set to it");
  if (request.form == ShearForm::rate && !request.shear_rate_out)
    r.shear_rate_m_s.resize(n_slots);
  else
    r.shear_rate_m_s.clear();
  BranchDecision* const decision = request.hooks.decision;
  if (decision) {
    if (request.form != ShearForm::rate || !request.branch)
      throw std::logic_error(
          "evaluate_forces: the branch decision needs the rate form and ForceRequest::branch");
    decision->next.resize(n_slots);
    decision->projected_shear_m.resize(n_slots);
    decision->held.resize(decision->switches ? n_slots : 0);
    decision->crossed.resize(decision->switches ? n_slots : 0);
  }
  r.contacts.clear();

  const int max_threads = omp_get_max_threads();
  const bool threaded = options.threaded && max_threads > 1 && !request.record_contacts &&
                        n_slots >= options.min_parallel_slots && n_slots > 0;
  const int threads = threaded ? max_threads : 1;

  update_circle_cache(scene, ws);
  update_scene_model(scene, list, ws.model);
  const SceneModel& model = ws.model;
  const bool rolling = model.rolling;
  // Circles only, on the fast path: centres into a compact array instead of PlacedShapes.
  const bool place = !(options.circle_fast_path && options.plain_disc_path && ws.all_circles);
  // Plain discs on the specialised pass: nothing is placed (a disc's centre is its body's position).
  const bool disc_kernel = !place && options.disc_kernel && ws.plain_discs && !request.record_contacts;
  if (place) {
    ws.placed.resize(scene.primitives.size());
    ws.world_vertices.resize(scene.total_polygon_vertices);
    ws.world_normals.resize(scene.total_polygon_vertices);
    ws.world_xy.resize(scene.total_polygon_vertices > 0 ? world_xy_size(scene) : 0);
    ws.world_nxy.resize(ws.world_xy.size());
  } else if (!disc_kernel) {
    ws.circle_centre_m.resize(scene.primitives.size());
  }
  // In place only on the disc kernels, which read each slot's history before they write it; the generic
  // pass writes into new_history, copied over the committed history at the end.
  const bool in_place = commit != nullptr && disc_kernel;
  if (request.form == ShearForm::increment) {
    if (in_place)
      r.new_history.clear();
    else
      r.new_history.resize(n_slots);
  }
  ContactHistory* const new_history = request.form != ShearForm::increment ? nullptr
                                      : in_place                           ? commit
                                                                           : r.new_history.data();
  // The rolling part's outputs, as the other parts' (its history in place where theirs is).
  RollingHistory* const rolling_commit = request.hooks.commit_rolling_history;
  const bool rolling_in_place = rolling_commit != nullptr && disc_kernel;
  if (rolling && request.form == ShearForm::increment && !rolling_in_place)
    r.new_rolling_history.resize(n_slots);
  else
    r.new_rolling_history.clear();
  if (rolling && request.form == ShearForm::rate && !request.rolling_rate_out)
    r.rolling_rate_rad_s.resize(n_slots);
  else
    r.rolling_rate_rad_s.clear();
  if (rolling && request.record_shear_force) {
    r.rolling_spring_n_m.resize(n_slots);
    r.rolling_yielded.resize(n_slots);
  } else {
    r.rolling_spring_n_m.clear();
    r.rolling_yielded.clear();
  }
  PassContext ctx;
  ctx.scene = &scene;
  ctx.state = &state;
  ctx.list = &list;
  ctx.request = &request;
  ctx.result = &r;
  ctx.placed = place ? ws.placed.data() : nullptr;
  ctx.boundary = request.boundary;
  ctx.walls = request.boundary ? request.boundary->box.walls() : scene.domain.walls();
  if (model.uniform()) {  // one material: its pair's and its walls' coefficients once
    const auto single = static_cast<std::uint32_t>(model.single_material);
    ctx.pair_coefficients =
        law_coefficients(slot_coefficients(model.table.pair(single, single), ContactSlot{}));
    ctx.wall_coefficients = law_coefficients(slot_coefficients(model.table.wall(single), ContactSlot{}));
  }
  ctx.model = &model;
  ctx.rolling = rolling;
  ctx.new_rolling = rolling && request.form == ShearForm::increment
                        ? (rolling_in_place ? rolling_commit : r.new_rolling_history.data())
                        : nullptr;
  ctx.rolling_rate = rolling && request.form == ShearForm::rate ? rolling_rate_target(request, r) : nullptr;
  ctx.rolling_spring = rolling && request.record_shear_force ? r.rolling_spring_n_m.data() : nullptr;
  ctx.rolling_yielded = rolling && request.record_shear_force ? r.rolling_yielded.data() : nullptr;
  ctx.fast_path = options.circle_fast_path;
  ctx.circle_radius = place ? nullptr : ws.circle_radius_m.data();
  ctx.circle_centre = place ? nullptr : ws.circle_centre_m.data();
  ctx.normal_force = request.record_normal_force ? r.normal_force_n.data() : nullptr;
  ctx.shear_force = request.record_shear_force ? r.shear_force_n.data() : nullptr;
  ctx.phase = request.record_shear_force ? r.phase.data() : nullptr;
  ctx.scatter_force = nullptr;
  ctx.shear_rate = request.form == ShearForm::rate ? shear_rate_target(request, r) : nullptr;
  ctx.slot_force = nullptr;
  ctx.slot_active = nullptr;
  ctx.decision = decision_out(decision);
  ctx.face_memory = place && options.face_reuse ? face_memory_of(scene, n_slots, ws) : nullptr;

  Accumulator total;
  if (disc_kernel && !threaded) {
    r.generalized_force.resize(3 * n);
    double* f = r.generalized_force.data();
    // The forces are zeroed just ahead of the slots that add into them (ContactList::body_reach), while
    // the adds and the body pass find them in cache: a separate zero fill reads and writes the whole
    // array once more from memory.
    DiscPassOutput out;
    out.model = &model;
    out.force = f;
    out.normal_force = ctx.normal_force;
    out.shear_force = ctx.shear_force;
    out.phase = ctx.phase;
    out.new_history = new_history;
    out.new_rolling_history = ctx.new_rolling;
    out.rolling_spring = ctx.rolling_spring;
    out.rolling_yielded = ctx.rolling_yielded;
    stream_disc_slots(scene, state, list, request, ws.circle_radius_m.data(), out, r, 0, n_slots, 0, n,
                      nullptr, nullptr, 0, total, total);
  } else if (!threaded) {
    if (place)
      place_range(scene, state, ws, 0, scene.primitives.size());
    else
      place_centres(scene, state, ws, 0, scene.primitives.size());
    r.generalized_force.assign(3 * n, 0.0);
    ctx.scatter_force = r.generalized_force.data();
    evaluate_slots(ctx, 0, n_slots, ws.scratch, total);
    finish_bodies(scene, state, request, r.generalized_force.data(), 0, n, 0, total);
  } else if (disc_kernel) {
    // Plain discs, threaded: each thread owns a body range and the slots of its bodies A, adds forces
    // straight into its own bodies and stores only the boundary slots (owner_partition.hpp).
    const auto tn = static_cast<std::size_t>(threads);
    OwnerPartition& part = ws.owner;
    if (!part.valid_for(list, n, tn)) build_owner_partition(list, n, tn, part);
    r.generalized_force.resize(3 * n);
    ws.thread_slot_parts.assign(tn, Accumulator{});
    ws.thread_body_parts.assign(tn, Accumulator{});
    Accumulator* slot_parts = ws.thread_slot_parts.data();
    Accumulator* body_parts = ws.thread_body_parts.data();
    double* f = r.generalized_force.data();
    const BoundaryScatter boundary = part.scatter();
#pragma omp parallel num_threads(threads)
    {
      const auto t = static_cast<std::size_t>(omp_get_thread_num());
      const std::size_t body_begin = part.body_bound[t], body_end = part.body_bound[t + 1];
      // A thread adds only into the bodies it owns, streamed as the serial pass (stream_disc_slots; the
      // owner partition keeps every body's slots in its owner's range unless it is gathered, so no other
      // thread's slot touches the bodies it finishes, in any slot order). The gathered bodies, one by
      // one, after the barrier: their forces are overwritten by the gather. They are few (66 to 76 in the
      // benchmark's beds) but spread over thousands of bodies, so finishing all bodies above the last of
      // them only after the barrier left one thread waiting for the other.
      DiscPassOutput out;
      out.model = &model;
      out.force = f;
      out.boundary = &boundary;
      out.normal_force = ctx.normal_force;
      out.shear_force = ctx.shear_force;
      out.phase = ctx.phase;
      out.new_history = new_history;
      out.new_rolling_history = ctx.new_rolling;
      out.rolling_spring = ctx.rolling_spring;
      out.rolling_yielded = ctx.rolling_yielded;
      const std::uint32_t* gathered = part.gathered_body.data();
      const std::uint32_t* const gathered_begin =
          std::lower_bound(gathered, gathered + part.gathered_body.size(), body_begin);
      const std::uint32_t* const gathered_end =
          std::lower_bound(gathered_begin, gathered + part.gathered_body.size(), body_end);
      stream_disc_slots(scene, state, list, request, ws.circle_radius_m.data(), out, r, part.slot_bound[t],
                        part.slot_bound[t + 1], body_begin, body_end, gathered_begin, gathered_end, t,
                        slot_parts[t], body_parts[t]);
#pragma omp barrier
      gather_boundary_bodies(part, t, f);
      for (const std::uint32_t* g = gathered_begin; g != gathered_end; ++g)
        finish_bodies(scene, state, request, f, *g, *g + 1, t, body_parts[t]);
    }
    for (std::size_t t = 0; t < tn; ++t) merge_into(total, slot_parts[t]);
    for (std::size_t t = 0; t < tn; ++t) total.external_power_w += body_parts[t].external_power_w;
  } else {
    if (ws.gather_list != &list || ws.gather_build != list.build_count || ws.gather_slots != n_slots ||
        ws.gather_start.size() != n + 1)
      build_gather_table(list, n, ws);
    const auto tn = static_cast<std::size_t>(threads);
    ws.slot_force.resize(n_slots);
    ws.slot_active.resize(n_slots);
    ws.thread_scratch.resize(tn);
    r.generalized_force.resize(3 * n);
    ctx.slot_force = ws.slot_force.data();
    ctx.slot_active = ws.slot_active.data();
    // Fixed (static) ranges per thread, moved forward to group heads; workspace arrays, no allocation.
    ws.thread_bound.resize(tn + 1);
    for (std::size_t t = 0; t <= tn; ++t) {
      std::size_t k = n_slots * t / tn;
      while (k < n_slots && list.slots[k].key.slot != 0) ++k;
      ws.thread_bound[t] = k;
    }
    ws.thread_slot_parts.assign(tn, Accumulator{});
    ws.thread_body_parts.assign(tn, Accumulator{});
    const std::size_t n_prim = scene.primitives.size();
    double* f = r.generalized_force.data();
    const SlotForce* sf = ws.slot_force.data();
    const std::uint8_t* active = ws.slot_active.data();
    const std::size_t* bound = ws.thread_bound.data();
    Accumulator* slot_parts = ws.thread_slot_parts.data();
    Accumulator* body_parts = ws.thread_body_parts.data();
    // One parallel region per call, two barriers: placement before the slots, slot forces before the
    // gather (static ranges; no barrier per body or per slot).
#pragma omp parallel num_threads(threads)
    {
      const auto t = static_cast<std::size_t>(omp_get_thread_num());
      if (place)
        place_range(scene, state, ws, n_prim * t / tn, n_prim * (t + 1) / tn);
      else
        place_centres(scene, state, ws, n_prim * t / tn, n_prim * (t + 1) / tn);
#pragma omp barrier
      evaluate_slots(ctx, bound[t], bound[t + 1], ws.thread_scratch[t], slot_parts[t]);
#pragma omp barrier
      // Gather: body i sums its slots in ascending slot order, as the serial pass does; then the loads
      // (or the caller's hook) on each chunk while its forces are in cache.
      const std::size_t body_end = n * (t + 1) / tn;
      for (std::size_t chunk = n * t / tn; chunk < body_end; chunk += kBodyChunk) {
        const std::size_t chunk_end = std::min(body_end, chunk + kBodyChunk);
        for (std::size_t i = chunk; i < chunk_end; ++i)
          sum_slot_forces(ws.gather_entry.data() + ws.gather_start[i],
                          ws.gather_entry.data() + ws.gather_start[i + 1], sf, active, f + 3 * i);
        finish_bodies(scene, state, request, f, chunk, chunk_end, t, body_parts[t]);
      }
    }
    for (std::size_t t = 0; t < tn; ++t) merge_into(total, slot_parts[t]);
    for (std::size_t t = 0; t < tn; ++t) total.external_power_w += body_parts[t].external_power_w;
  }

  if (commit && !in_place) std::copy(r.new_history.begin(), r.new_history.end(), commit);
  if (rolling_commit && rolling && !rolling_in_place)
    std::copy(r.new_rolling_history.begin(), r.new_rolling_history.end(), rolling_commit);
  r.spring_energy_j = total.spring_energy_j;
  r.damping_increment_j = total.damping_increment_j;
  r.slip_increment_j = total.slip_increment_j;
  r.rolling_increment_j = total.rolling_increment_j;
  r.damping_power_w = total.damping_power_w;
  r.slip_power_w = total.slip_power_w;
  r.rolling_power_w = total.rolling_power_w;
  r.external_power_w = total.external_power_w;
  r.active_contacts = total.active_contacts;
  r.max_overlap_ratio = total.max_overlap_ratio;
  r.max_overlap_body = total.max_overlap_body;
  r.boundary = total.boundary;
  if (request.boundary) finish_boundary_sums(r.boundary, request.boundary->box);
  if (decision) {
    decision->released_j = total.projection_released_j;
    decision->changed = total.projection_changed;
    decision->switched = total.branch_switched;
  }
}

DecisionOut decision_out(BranchDecision* d) {
  DecisionOut out;
  if (!d) return out;
  out.next = d->next.data();
  out.projected_shear_m = d->projected_shear_m.data();
  if (d->switches) {
    out.held = d->held.data();
    out.crossed = d->crossed.data();
  }
  return out;
}

namespace {

// The contact points of the groups heads (their head slots) at a state, as the pass finds them:
// visit(slot, push, cp, pk, geometry) for every slot of those groups with a contact point, and
// missing(slot) for one without. push: the coefficients the slot pushes with (a manifold point's weighted,
// with its spring_force_scale, as apply_slot() takes them); pk: the point's kinematics at the state.
struct PointGeometry {
  const PlacedShape* a;
  const PlacedShape* b;  // null for a wall
  Vec2 b_shift_m;        // B's periodic image
  Vec2 b_rate_m_s;       // the image's (or the wall's) velocity
};
template <typename Visit, typename Missing>
void visit_group_points(const Scene& scene, const StateView& state, const ContactList& list,
                        const std::vector<std::uint32_t>& heads, const BoundaryState* boundary,
                        ForceWorkspace& ws, Visit&& visit, Missing&& missing) {
  ws.placed.resize(scene.primitives.size());
  ws.world_vertices.resize(scene.total_polygon_vertices);
  ws.world_normals.resize(scene.total_polygon_vertices);
  const std::array<Wall, 4> walls = boundary ? boundary->box.walls() : scene.domain.walls();
  const auto place = [&](std::uint32_t p) {
    place_primitive(scene, state, p, ws.world_vertices.data(), ws.world_normals.data(), ws.placed[p]);
  };
  ShiftedVertices shifted_vertices;
  update_scene_model(scene, list, ws.model);
  for (const std::uint32_t k : heads) {
    const ContactSlot& head = list.slots[k];
    const std::size_t count = head.slot_count;
    const bool wall = head.key.is_wall();
    SlotImage image;  // B's periodic image (pairs), zero without one
    place(head.primitive_a);
    ws.scratch.resize(count);
    const PlacedShape* pb = nullptr;
    PlacedShape local_b;
    if (wall) {
      collide_wall(ws.placed[head.primitive_a], walls[head.primitive_b], ws.scratch.data());
    } else {
      place(head.primitive_b);
      pb = &ws.placed[head.primitive_b];
      if (boundary) {
        image = pair_image(*boundary, state.x(head.key.body_a), state.x(head.key.body_b));
        if (image.index_x != 0.0 || image.index_y != 0.0) {
          local_b = shifted(*pb, image.shift_m, shifted_vertices);
          pb = &local_b;
        }
      }
      collide(ws.placed[head.primitive_a], *pb, ws.scratch.data());
    }
    const Vec2 boundary_rate = !boundary ? Vec2{}
                               : wall    ? wall_rate(*boundary, head.primitive_b)
                                         : image.rate_m_s;
    const PointGeometry geometry{&ws.placed[head.primitive_a], pb, image.shift_m, boundary_rate};
    const LawCoefficients<double> coeff_unit =
        law_coefficients(slot_coefficients(pair_properties(ws.model, head.key), head));
    for (std::size_t s = 0; s < count; ++s) {
      const std::size_t slot = k + s;
      const ContactPoint& cp = ws.scratch[s];
      if (cp.overlap_m == kNoContact) {
        missing(slot);
        continue;
      }
      const PointKinematics pk = point_kinematics(state, nullptr, cp, head.key.body_a, head.key.body_b, wall,
                                                  boundary != nullptr, image.shift_m, boundary_rate);
      LawCoefficients<double> push = weighted(coeff_unit, cp.stiffness_weight);
      push.kn *= cp.spring_force_scale;
      visit(slot, push, cp, pk, geometry, head.key);
    }
  }
}

// The acceleration of the centre c of a circle of a rigid body at x moving at (v, omega) and accelerating
// at (a, alpha): a + alpha x r - omega^2 r, r = c - x; and its velocity v + omega x r.
struct PointMotion {
  Vec2 velocity_m_s;
  Vec2 acceleration_m_s2;
};
inline PointMotion centre_motion(const StateView& state, const double* acceleration, std::uint32_t body,
                                 Vec2 centre, Vec2 shift_m) {
  const Vec2 r = centre - (state.x(body) + shift_m);
  const double omega = state.omega(body);
  const Vec2 a{acceleration[3 * body], acceleration[3 * body + 1]};
  return {state.v(body) + cross(omega, r), a + cross(acceleration[3 * body + 2], r) - (omega * omega) * r};
}

// dv_n/dt of one contact point (separation_accelerations()).
double point_separation_acceleration(const StateView& state, const double* acceleration,
                                     const ContactPoint& cp, const PointGeometry& g, const ContactKey& key) {
  const Vec2 n = cp.normal;
  const bool circles = g.a->kind == ShapeKind::circle && (!g.b || g.b->kind == ShapeKind::circle);
  if (circles) {
    // v_n = n . (c_B' - c_A') with n = (c_B - c_A) / d for two circles (a wall: n fixed, c_B' its rate),
    // so dv_n/dt = n . (c_B'' - c_A'') + |w|^2 / d - (n . w)^2 / d with w = c_B' - c_A' (dn/dt = the part
    // of w across n, over d), 0 for a wall.
    const PointMotion ma = centre_motion(state, acceleration, key.body_a, g.a->p0, Vec2{});
    if (!g.b) return -dot(ma.acceleration_m_s2, n);
    const PointMotion mb = centre_motion(state, acceleration, key.body_b, g.b->p0, g.b_shift_m);
    const Vec2 w = mb.velocity_m_s + g.b_rate_m_s - ma.velocity_m_s;
    const Vec2 gap = g.b->p0 - g.a->p0;
    const double d = norm(gap);
    const double across = dot(w, perp(n));
    return dot(mb.acceleration_m_s2 - ma.acceleration_m_s2, n) + (d > 0.0 ? across * across / d : 0.0);
  }
  // Other shapes: the relative acceleration of the contact point along n (the velocity term of the point's
  // kinematics, with the accelerations for velocities); the turning of the normal and of the arms is left
  // out.
  const StateView accelerating{state.position, acceleration, state.body_count};
  return point_kinematics(accelerating, nullptr, cp, key.body_a, key.body_b, !g.b, true, g.b_shift_m, Vec2{})
      .law.separation_rate_m_s;
}

}  // namespace

void evaluate_margins(const Scene& scene, const StateView& state, const ContactList& list,
                      const std::uint8_t* branch, const double* shear_m,
                      const std::vector<std::uint32_t>& heads, const BoundaryState* boundary,
                      ForceWorkspace& ws, double* margins, const double* separation_acceleration_m_s2) {
  const auto write = [&](std::size_t slot, const LawMargins<double>& m) {
    margins[kMarginsPerSlot * slot] = m.contact;
    margins[kMarginsPerSlot * slot + 1] = m.normal;
    margins[kMarginsPerSlot * slot + 2] = m.tangential;
  };
  visit_group_points(
      scene, state, list, heads, boundary, ws,
      [&](std::size_t slot, const LawCoefficients<double>& push, const ContactPoint&, PointKinematics pk,
          const PointGeometry&, const ContactKey&) {
        if (separation_acceleration_m_s2)
          pk.law.separation_acceleration_m_s2 = separation_acceleration_m_s2[slot];
        write(slot, branch_margins(push, pk.law, shear_m[slot], branch_of(branch[slot])));
      },
      [&](std::size_t slot) {
        const LawBranch<double> b = branch_of(branch[slot]);
        write(slot, LawMargins<double>{b.contact ? kNoContact : -kNoContact, 1.0, 1.0});
      });
}

void separation_accelerations(const Scene& scene, const StateView& state, const double* acceleration,
                              const ContactList& list, const std::vector<std::uint32_t>& heads,
                              const BoundaryState* boundary, ForceWorkspace& ws, double* out) {
  visit_group_points(
      scene, state, list, heads, boundary, ws,
      [&](std::size_t slot, const LawCoefficients<double>&, const ContactPoint& cp, const PointKinematics&,
          const PointGeometry& g, const ContactKey& key) {
        out[slot] = point_separation_acceleration(state, acceleration, cp, g, key);
      },
      [&](std::size_t slot) { out[slot] = 0.0; });
}

bool acceleration_turns_slides(const Scene& scene, const StateView& state, const ContactList& list,
                               const std::uint8_t* was, const double* shear_m, const std::uint8_t* next,
                               const double* next_shear_m, const std::vector<std::uint32_t>& heads,
                               const BoundaryState* boundary, ForceWorkspace& ws,
                               const double* separation_acceleration_m_s2) {
  bool turns = false;
  visit_group_points(
      scene, state, list, heads, boundary, ws,
      [&](std::size_t slot, const LawCoefficients<double>& push, const ContactPoint&, PointKinematics pk,
          const PointGeometry&, const ContactKey&) {
        const auto turned = [&](std::uint8_t byte, double u) {
          const LawBranch<double> b = branch_of(byte);
          if (!(b.contact && b.slide)) return false;
          const bool without = branch_margins(push, pk.law, u, b).tangential > 0.0;
          LawKinematics<double> k = pk.law;
          k.separation_acceleration_m_s2 = separation_acceleration_m_s2[slot];
          return (branch_margins(push, k, u, b).tangential > 0.0) != without;
        };
        turns = turns || turned(was[slot], shear_m[slot]) || turned(next[slot], next_shear_m[slot]);
      },
      [](std::size_t) {});
  return turns;
}

void record_contacts_at(const Scene& scene, const StateView& state, ContactList& list, ForceResult& result) {
  list.skin_m = default_skin(scene);
  std::vector<ContactHistory> history;
  list.build(scene, state, history);
  ForceRequest req;
  req.record_contacts = true;
  ForceWorkspace ws;
  evaluate_forces(scene, state, list, req, ws, result);
}

}  // namespace dem2d
