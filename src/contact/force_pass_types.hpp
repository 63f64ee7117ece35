// The request and result of a force evaluation (force_evaluation.hpp), on their own so that the passes
// that fill them (the generic pass, the plain-disc kernel and its lanes) include this and not each other.
//
// A request holds what the force is a function of (positions and velocities come as a StateView): the
// form of the shear spring, the committed history or the integrator's shear states, the dashpot velocity,
// frozen contact branches, the load scale; which path computes it (ForcePaths, the caller's choice); and
// the stepper work fused into the pass (StepperHooks, named and owned by the stepper).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "contact/contact_branch.hpp"
#include "contact/contact_history.hpp"
#include "contact/owner_partition.hpp"
#include "model/boundary.hpp"
#include "model/vec2.hpp"

namespace dem2d {

// Which code path evaluates the forces, chosen by the caller (the steppers take it from their settings;
// tests and the benchmark compare paths with it). No choice changes the forces: the circle fast path
// computes the same arithmetic as collide(), the disc kernel and lanes call the same law, and the threaded
// pass gathers each body's contact forces in slot order, as the serial pass sums them, so generalized
// forces, history and counts are bit-identical for every path and thread count; only the energy sums are
// added per thread and then in thread order (deterministic for a fixed thread count).
struct ForcePaths {
  bool circle_fast_path = true;  // circle-circle and circle-wall without the generic dispatch
  // With the fast path, scenes of circles only: centres placed into a compact array (no PlacedShape),
  // and pairs certainly apart skipped before the square root.
  bool plain_disc_path = true;
  // With both of the above, scenes of plain discs, either form: the specialised pass of
  // disc_force_pass.hpp (same bits).
  bool disc_kernel = true;
  // With the disc kernel, blocks of vector lanes (disc_force_lanes.hpp; same bits).
  bool disc_lanes = true;
  // Polygon pairs reuse their reference face while it provably is the separating axes' choice
  // (reference_face.hpp; same bits).
  bool face_reuse = true;
  // OpenMP over slots when omp_get_max_threads() > 1 (off by default: docs/performance.md), and the
  // steppers' own loops over long arrays (loop_threaded()).
  bool threaded = false;
  std::size_t min_parallel_slots = 2048;  // below this the pass stays serial
};

// Whether a stepper's own loop over count items runs in OpenMP threads: with the threaded pass
// (ForcePaths::threaded), more than one thread, and at least min_items (below that a region costs more
// than it saves). Bodies for the per-body loops, state elements for ARKODE's vector operations and copies.
inline constexpr std::size_t kMinParallelBodies = 4096;
inline constexpr std::size_t kMinParallelElements = 32768;
bool loop_threaded(bool threaded_pass, std::size_t count, std::size_t min_items);

// A stepper's per-body work on the finished contact forces (central difference: the kick, the drift and
// the ledger's body terms, central_difference_bodies.hpp; ARKODE: the loads and the bodies' derivative).
// With one the pass adds no gravity and no loads (generalized_force holds contact forces only,
// external_power_w stays 0): the hook adds them. It is called on consecutive chunks of bodies, each body
// exactly once: serially with part 0, in the threaded pass by each thread on its own static range right
// after that range's gather, with part = the thread's index (< omp_get_max_threads()). Per-part sums are
// then deterministic for a fixed thread count.
struct BodyHook {
  // force: the pass's generalized force (contact forces of the chunk final); the hook may add the loads
  // into it.
  void (*run)(void* context, double* force, std::size_t begin, std::size_t end, std::size_t part) = nullptr;
  void* context = nullptr;
};

// ARKODE's decision of the branches at an accepted state (contact_branch.hpp, decide_branch), which the
// adapter that owns this has the pass make: from ForceRequest::branch (required), each slot's branch goes to
// next[slot] (the switches whose margin has reached 0 flip), and its u_s to u_s' (the
// tangential part's Coulomb projection: 0 apart or without a shear spring, -F_s / ks sliding, kept
// sticking); the outputs of the pass are those of the new branches at u_s' (the same bits as an evaluation
// there). Every pass takes it.
struct BranchDecision {
  std::vector<std::uint8_t> next;         // per slot, the new branch
  std::vector<double> projected_shear_m;  // per slot, u_s'
  // With switches: fill held (per slot, kSwitch* bits: the new branch's margin is > 0 at u_s', so a
  // crossing within the next step is an event) and crossed (per slot, kSwitch* bits: the margin of the
  // branch the step ran on is <= 0 here).
  bool switches = false;
  std::vector<std::uint8_t> held;
  std::vector<std::uint8_t> crossed;
  double released_j = 0.0;  // sum of ks (u_s^2 - u_s'^2) / 2 over the changed slots
  bool changed = false;     // some u_s' != u_s
  bool switched = false;    // some branch changed
};

// Where a pass writes the decision (StepperHooks::decision): raw pointers into its arrays, per slot.
struct DecisionOut {
  std::uint8_t* next = nullptr;
  double* projected_shear_m = nullptr;
  std::uint8_t* held = nullptr;  // with crossed; both null without switches
  std::uint8_t* crossed = nullptr;
};
DecisionOut decision_out(BranchDecision* d);

// The kSwitch* bits of the margins that are > 0 (held) or <= 0 (crossed).
inline std::uint8_t margins_held(const LawMargins<double>& m) {
  return static_cast<std::uint8_t>((m.contact > 0.0 ? kSwitchContact : 0) |
                                   (m.normal > 0.0 ? kSwitchNormal : 0) |
                                   (m.tangential > 0.0 ? kSwitchTangential : 0));
}
inline std::uint8_t margins_crossed(const LawMargins<double>& m) {
  return static_cast<std::uint8_t>(~margins_held(m) & (kSwitchContact | kSwitchNormal | kSwitchTangential));
}

// One slot's decision at an accepted state, as every pass makes it (StepperHooks::decision): the crossed
// switches of the branch the step ran on, the new branch and u_s' (decide_branch), the held switches of the
// new one, into d at slot; released (the spring energy the projection releases), changed (u_s' != u_s) and
// switched (a new branch) accumulate. Returns the new branch; u_s' in *shear_m.
inline LawBranch<double> decide_slot(const LawCoefficients<double>& coeff, const LawKinematics<double>& kin,
                                     LawBranch<double> branch, std::uint8_t was, std::size_t slot,
                                     const DecisionOut& d, double* shear_m, double& released, bool& changed,
                                     bool& switched) {
  const double u_state = *shear_m;
  if (d.crossed) d.crossed[slot] = margins_crossed(branch_margins(coeff, kin, u_state, branch));
  const LawDecision<double> decided = decide_branch(coeff, kin, u_state, branch, true);
  const bool stuck = just_stuck(branch, decided.branch);
  branch = decided.branch;
  const double u = decided.shear_m;
  d.projected_shear_m[slot] = u;
  if (u != u_state) {
    released += decided.released_j;
    changed = true;
  }
  d.next[slot] = branch_byte(branch);
  if (d.next[slot] != was) switched = true;
  if (d.held)
    d.held[slot] = margins_held(branch_margins(coeff, kin, u, branch)) | (stuck ? kSwitchTangential : 0);
  *shear_m = u;
  return branch;
}

// The step work of the calling stepper that the pass runs on its behalf, while the data is in cache
// (the benchmark's speed rests on it). Each is set, owned and named by the stepper; none changes the
// forces, rates or ledger terms of the state evaluated. The force evaluation itself stays a function of
// the state and the committed history.
struct StepperHooks {
  BodyHook bodies;  // run null: the pass adds gravity and loads itself
  // Increment form: the stepper's commit of the new history, written over its committed array (set
  // ForceRequest::history to the same array) slot by slot right after the slot was read, instead of into
  // ForceResult::new_history (left empty). Central difference commits every evaluation; in place it needs
  // one history array instead of two, and the pass writes into the cache lines it has just read.
  ContactHistory* commit_history = nullptr;
  // Rate form: the adapter's decision of the branches at an accepted state.
  BranchDecision* decision = nullptr;
  RollingHistory* commit_rolling_history = nullptr;  // the same for the rolling part's history
};

struct ForceRequest {
  ShearForm form = ShearForm::increment;
  double dt_s = 0.0;                             // increment form: the step
  const ContactHistory* history = nullptr;       // committed history, one per slot
  const double* shear_displacement_m = nullptr;  // rate form: u_s per slot (overrides history)
  // Velocities the dashpots see (3N); null: the state's. Central difference passes its
  // extrapolated v_n here while displacement increments use the state's v_{n-1/2}.
  const double* dashpot_velocity = nullptr;
  // Rate form (ARKODE): per slot, the branch frozen over the step (contact_branch.hpp), so that every
  // stage sees the force law of the branch the step started on: an in-contact slot gets the force of its
  // overlap even where the overlap is <= 0, an apart slot none even where it is > 0, a positive normal
  // branch its trial total even where it has turned negative, a sticking spring its force beyond the cap.
  // Null: each slot's natural branch at this state.
  const std::uint8_t* branch = nullptr;
  // The boundary now (walls where they are and how fast they move; periodic images), and a request for
  // ForceResult::boundary. Null: the scene's domain, fixed and without periodic directions (a periodic
  // or moving scene must set it). Set, the plain-disc kernel runs without its lanes (same bits).
  const BoundaryState* boundary = nullptr;
  double load_scale = 1.0;       // multiplies every body's external load
  bool record_contacts = false;  // fill ForceResult::contacts
  // Fill ForceResult::normal_force_n (neither stepper reads it: both set false and skip 8 bytes per slot
  // of memory and traffic).
  bool record_normal_force = true;
  // Fill ForceResult::shear_force_n and phase.
  bool record_shear_force = false;
  // Rate form: where du_s/dt goes, one per slot (the ARKODE adapter: its derivative vector, which saves
  // a copy per stage); null: ForceResult::shear_rate_m_s.
  double* shear_rate_out = nullptr;
  // Scenes with rolling resistance (some pair's mu_r > 0): the rolling part's committed history
  // (increment form; null: none yet), or its angles theta_r (rate form), one per slot, and where the
  // rate form writes d theta_r / dt (null: ForceResult::rolling_rate_rad_s).
  const RollingHistory* rolling_history = nullptr;
  const double* rolling_angle_rad = nullptr;
  double* rolling_rate_out = nullptr;
  // Rate form (ARKODE): per slot, the rolling part's branch frozen over a step, 1 = at the limit, 0 =
  // elastic (part_rolling.hpp), as contact_mode freezes contact and separation; null: each evaluation
  // decides it from the state. Without it a spring that rides its limit switches branch between the
  // stages of a step (the limit moves with the normal dashpot's force, which the ride leaves out), and
  // adaptive steps shrink to nothing.
  const std::uint8_t* rolling_mode = nullptr;
  // Rate form, with StepperHooks::decision: per slot, dv_n/dt at this state (separation_accelerations()),
  // which the decision's slide margins take (the cap's rate, contact_branch.hpp); null: 0.
  const double* separation_acceleration_m_s2 = nullptr;
  ForcePaths paths;
  StepperHooks hooks;
};

// The kinematics the decision of slot sees: kin with the request's dv_n/dt, if it has one.
inline LawKinematics<double> decision_kinematics(LawKinematics<double> kin, const ForceRequest& request,
                                                 std::size_t slot) {
  if (request.separation_acceleration_m_s2)
    kin.separation_acceleration_m_s2 = request.separation_acceleration_m_s2[slot];
  return kin;
}

// Where a slot stands in the Coulomb law: apart (overlap <= 0), sticking (|F_s| below the cap) or
// sliding (F_s on the cap, part_tangential.hpp).
enum class ContactPhase : std::uint8_t { apart, sticking, sliding };

// One active contact, for force-chain pictures, VTK output and fabric.
struct ContactRecord {
  std::uint32_t slot = 0;
  Vec2 point;
  Vec2 normal;
  double overlap_m = 0.0;
  double normal_force_n = 0.0;
  double shear_force_n = 0.0;
  bool sliding = false;
  double stiffness_weight = 1.0;    // the point's springs are this times kn and ks (convex_manifold.hpp)
  double spring_force_scale = 1.0;  // ContactPoint::spring_force_scale
};

struct ForceResult {
  std::vector<double>
      generalized_force;  // 3N: fx, fy (N/m), torque (N m/m); gravity and loads on free bodies
  std::vector<ContactHistory> new_history;  // per slot (increment form: what to commit)
  std::vector<double> shear_rate_m_s;       // per slot (rate form; empty with shear_rate_out)
  std::vector<double> normal_force_n;       // per slot, applied total (0 when apart); when requested
  std::vector<double> shear_force_n;        // per slot, on B along t (0 when apart); when requested
  std::vector<ContactPhase> phase;          // per slot; with shear_force_n
  std::vector<ContactRecord> contacts;      // when requested
  // Scenes with rolling resistance: the rolling part's history to commit (increment form), its rates
  // (rate form; empty with rolling_rate_out), and with shear_force_n its spring moment and whether it
  // sits at the limit (1) or not (0), for the ARKODE projection.
  std::vector<RollingHistory> new_rolling_history;
  std::vector<double> rolling_rate_rad_s;
  std::vector<double> rolling_spring_n_m;
  std::vector<std::uint8_t> rolling_yielded;

  double spring_energy_j = 0.0;  // sum of kn delta^2/2 + ks u_s^2/2, walls included
  // Increment form: trapezoidal dissipation over the step ending here.
  double damping_increment_j = 0.0;
  double slip_increment_j = 0.0;
  double rolling_increment_j = 0.0;  // plastic dissipation of the rolling part
  // Rate form: instantaneous powers.
  double damping_power_w = 0.0;
  double slip_power_w = 0.0;
  double rolling_power_w = 0.0;
  double external_power_w = 0.0;  // loads on free bodies, and contact work of moving fixed bodies

  std::size_t active_contacts = 0;
  double max_overlap_ratio = 0.0;  // overlap / smaller characteristic radius
  std::uint32_t max_overlap_body = 0;
  BoundarySums boundary;  // with ForceRequest::boundary (zero otherwise)
};

// Where the rate form writes du_s/dt: ForceRequest::shear_rate_out, or the result's array.
inline double* shear_rate_target(const ForceRequest& request, ForceResult& result) {
  return request.shear_rate_out ? request.shear_rate_out : result.shear_rate_m_s.data();
}
// The frozen rolling branch of slot k (ForceRequest::rolling_mode), as the law takes it: elastic, or null.
inline const bool* rolling_mode_of(const ForceRequest& request, std::size_t k) {
  static const bool kElastic = true, kAtLimit = false;
  if (!request.rolling_mode) return nullptr;
  return request.rolling_mode[k] ? &kAtLimit : &kElastic;
}
inline double* rolling_rate_target(const ForceRequest& request, ForceResult& result) {
  return request.rolling_rate_out ? request.rolling_rate_out : result.rolling_rate_rad_s.data();
}

// A contact's force on B, minus it on A, with the torques of the contact point's arms from each
// centroid: added into the generalized force (serial pass) or stored per slot (threaded pass).
inline void add_contact_force(double* f, std::uint32_t a, std::uint32_t b, bool wall, Vec2 arm_a, Vec2 arm_b,
                              Vec2 force_on_b) {
  f[3 * a] -= force_on_b.x;
  f[3 * a + 1] -= force_on_b.y;
  f[3 * a + 2] -= cross(arm_a, force_on_b);
  if (!wall) {
    f[3 * b] += force_on_b.x;
    f[3 * b + 1] += force_on_b.y;
    f[3 * b + 2] += cross(arm_b, force_on_b);
  }
}
inline SlotForce slot_force_of(bool wall, Vec2 arm_a, Vec2 arm_b, Vec2 force_on_b) {
  return {force_on_b, cross(arm_a, force_on_b), wall ? 0.0 : cross(arm_b, force_on_b)};
}
// With the rolling part's moment M on A (-M on B), in scenes with rolling resistance: the torques
// cross(arm, F) - M, so the serial and threaded passes add the same values (M is +0 where the part does
// not act, which leaves the torque's bits as they are).
inline void add_contact_force(double* f, std::uint32_t a, std::uint32_t b, bool wall, Vec2 arm_a, Vec2 arm_b,
                              Vec2 force_on_b, double moment_on_a) {
  f[3 * a] -= force_on_b.x;
  f[3 * a + 1] -= force_on_b.y;
  f[3 * a + 2] -= cross(arm_a, force_on_b) - moment_on_a;
  if (!wall) {
    f[3 * b] += force_on_b.x;
    f[3 * b + 1] += force_on_b.y;
    f[3 * b + 2] += cross(arm_b, force_on_b) - moment_on_a;
  }
}
inline SlotForce slot_force_of(bool wall, Vec2 arm_a, Vec2 arm_b, Vec2 force_on_b, double moment_on_a) {
  return {force_on_b, cross(arm_a, force_on_b) - moment_on_a,
          wall ? 0.0 : cross(arm_b, force_on_b) - moment_on_a};
}

// What one range of slots (or bodies) adds up; summed over ranges in range order.
struct ForceAccumulator {
  double spring_energy_j = 0.0;
  double damping_increment_j = 0.0;
  double slip_increment_j = 0.0;
  double rolling_increment_j = 0.0;
  double damping_power_w = 0.0;
  double slip_power_w = 0.0;
  double rolling_power_w = 0.0;
  double external_power_w = 0.0;
  std::size_t active_contacts = 0;
  double max_overlap_ratio = 0.0;
  std::uint32_t max_overlap_body = 0;
  double projection_released_j = 0.0;  // StepperHooks::decision
  double rolling_released_j = 0.0;
  bool projection_changed = false;
  bool branch_switched = false;
  // With ForceRequest::boundary: walls' forces, and +B_x, +B_y of the periodic directions in
  // side_force_n[1], [3] until the pass ends (finish_boundary_sums()).
  BoundarySums boundary;
};

// Body B of a pair as the slot sees it: its periodic image (shift i L, moving at i dL/dt, i the image
// index of each direction: the nearest image of B's centroid to A's, which is the one in contact as
// long as the cell is longer than twice any pair's reach: check_periodic_cell()).
struct SlotImage {
  Vec2 shift_m;
  Vec2 rate_m_s;
  double index_x = 0.0;
  double index_y = 0.0;
};
inline SlotImage pair_image(const BoundaryState& bs, Vec2 xa, Vec2 xb) {
  SlotImage im;
  if (bs.box.periodic_x) {
    const double period = bs.box.width_m();
    im.index_x = std::nearbyint((xa.x - xb.x) / period);
    im.shift_m.x = im.index_x * period;
    im.rate_m_s.x = im.index_x * bs.period_rate_m_s(0);
  }
  if (bs.box.periodic_y) {
    const double period = bs.box.height_m();
    im.index_y = std::nearbyint((xa.y - xb.y) / period);
    im.shift_m.y = im.index_y * period;
    im.rate_m_s.y = im.index_y * bs.period_rate_m_s(1);
  }
  return im;
}
// The velocity of wall w's plane.
inline Vec2 wall_rate(const BoundaryState& bs, std::uint32_t w) {
  return w < 2 ? Vec2{bs.rate_m_s[w], 0.0} : Vec2{0.0, bs.rate_m_s[w]};
}
inline void add_virial(BoundarySums& s, Vec2 force, Vec2 branch) {
  s.virial_n_m[0] += force.x * branch.x;
  s.virial_n_m[1] += force.x * branch.y;
  s.virial_n_m[2] += force.y * branch.x;
  s.virial_n_m[3] += force.y * branch.y;
}
// A wall slot's force on the wall (force_on_b) and its arm from A's centroid to the contact point.
inline void add_wall_sums(BoundarySums& s, std::uint32_t w, Vec2 force_on_wall, Vec2 arm_a) {
  s.side_force_n[w] += w < 2 ? force_on_wall.x : force_on_wall.y;
  add_virial(s, force_on_wall, arm_a);
}
// A pair slot's force on B's image, its image and the branch vector from A's centroid to the image's.
// Image index 0 adds nothing to B_x (B_y): 0 * f would not change the sum's bits (it starts at +0 and so is
// never -0) unless f is not finite, so every path (the lanes too) skips it alike.
inline void add_pair_sums(BoundarySums& s, const SlotImage& im, Vec2 force_on_b, Vec2 branch) {
  if (im.index_x != 0.0) s.side_force_n[1] += im.index_x * force_on_b.x;
  if (im.index_y != 0.0) s.side_force_n[3] += im.index_y * force_on_b.y;
  add_virial(s, force_on_b, branch);
}
// At the end of a pass: the periodic directions' xmin (ymin) take -B.
inline void finish_boundary_sums(BoundarySums& s, const Domain& d) {
  if (d.periodic_x) s.side_force_n[0] = -s.side_force_n[1];
  if (d.periodic_y) s.side_force_n[2] = -s.side_force_n[3];
}
inline void merge_boundary(BoundarySums& into, const BoundarySums& part) {
  for (unsigned k = 0; k < 4; ++k) {
    into.side_force_n[k] += part.side_force_n[k];
    into.virial_n_m[k] += part.virial_n_m[k];
  }
}

// A slot pass's running sums (kept in locals through its loop, started from acc's) back into acc.
inline void store_slot_sums(ForceAccumulator& acc, double spring_j, double damping_j, double slip_j,
                            double damping_w, double slip_w, std::size_t active, double max_ratio,
                            std::uint32_t max_body) {
  acc.spring_energy_j = spring_j;
  acc.damping_increment_j = damping_j;
  acc.slip_increment_j = slip_j;
  acc.damping_power_w = damping_w;
  acc.slip_power_w = slip_w;
  acc.active_contacts = active;
  acc.max_overlap_ratio = max_ratio;
  acc.max_overlap_body = max_body;
}

// Adds part's sums into into; the maximum overlap stays into's unless part's is larger (the first
// maximum in slot order when parts are merged in slot order).
void merge_into(ForceAccumulator& into, const ForceAccumulator& part);

}  // namespace dem2d
