// SUNDIALS ARKODE (ERKStep, explicit Runge-Kutta) over the same DEM model as central difference.
//
// The ODE state y, one contiguous array this class owns and wraps with N_VMake_Serial (ARKODE works
// on it and its own clones; nothing is copied per stage):
//
//   index            size  content
//   0                3N    x_i, y_i, theta_i            (state_layout.hpp; m, m, rad)
//   3N               3N    vx_i, vy_i, omega_i          (m/s, m/s, rad/s)
//   6N               K     u_s,k: tangential spring displacement of candidate slot k (m)
//   6N + K           1     D_d: cumulative dashpot dissipation (J per m)        quadrature
//   6N + K + 1       1     D_s: cumulative slip dissipation (J per m)           quadrature
//   6N + K + 2       1     W_ext: cumulative external work (J per m)            quadrature
//   6N + K + 3       1     D_l: cumulative local damping dissipation (J per m)  quadrature, only when
//                          some free body's material has local_damping > 0 at construction
// (with rolling resistance its states and D_r come in between: arkode_layout.hpp has the whole layout)
//
// with K the number of slots of the contact list (contact_list.hpp), which holds every pair inside
// the skin. Every slot also has a branch (contact_branch.hpp: in contact or apart, its normal total
// taken as is or clipped, sticking or sliding with a sign), frozen over each step, so that the
// right-hand side is smooth inside every step. The right-hand side, from one call of evaluate_forces with
// ShearForm::rate under those branches:
//   d(x)/dt   = v (fixed bodies: their prescribed velocity),  d(v)/dt = F / m, torque / I (0 if fixed)
//   d(u_s)/dt = v_t sticking; sliding, the spring rides the Coulomb cap, -s mu kn delta_dot / ks; 0 apart
//               (part_tangential.hpp)
//   d(D_d)/dt = dashpot power, d(D_s)/dt = slip power, d(W)/dt = external power,
//   and with local damping alpha (local_damping.hpp) d(v_c)/dt gets -alpha |F_c| s_c / m (or / I) per
//   degree of freedom c of each free body, d(D_l)/dt = -sum F_d,c v_c, with s_c the sign of v_c frozen over
//   the step (one more branch: decided after each step from v_c, or where v_c is exactly 0 from the sign of
//   F_c, the way it is about to move). Its switch at v_c = 0 is a kink of the force of height 2 alpha |F_c|;
//   arkode.events = all locates it (2. below), none and contacts decide it at the step's end.
// The RHS reads y and writes ydot only: stages and rejected steps leave no trace.
//
// After every accepted step, in this order:
//   1. The decision of the branches at the new state (decide_branch): each switch whose margin has
//      reached 0 flips, and the Coulomb projection puts a sliding spring on the cap, u_s = -F_s / ks (an
//      apart slot's spring to 0, a sticking one is kept); the change ks (u_s^2 - u_s'^2) / 2 is added to
//      D_s, so the ledger loses nothing. With fixed steps without events and a table whose last stage is
//      the end state, the end state's evaluation makes it in its pass (no extra evaluation, no reset);
//      otherwise it is an evaluation of its own, and if anything changed ARKODE is reset at the same
//      time (ERKStepReset: y jumped, or f changed with the branches; step size and counters are kept).
//   2. Events (choice.events, arkode_events.hpp): the switches that held at the start of the step and
//      have crossed at its end are candidates; the step is cut at the first crossing, found on ARKODE's
//      dense output (degree q - 1, linear for first-order tables, cubic for the tables of order >= 6 that
//      retake the step below), and the decision is made there (with
//      arkode.events = all the local damping's signs too: margin s_c v_c; and the rolling branches:
//      rolling_margin() of part_rolling.hpp, from force passes of their own). So
//      each step integrates a smooth piece, and the kinks of the located switches fall between steps. The
//      step that crossed integrated the old branch's smooth ODE, which is the true one up to the crossing,
//      so for tables of order q <= 5 its dense output there is as accurate as a step's; a table of order
//      q >= 6 (whose dense output has lower order) retakes the step from its start to the crossing
//      (retake_to()). With arkode.events = all the slide margins take the cap's whole rate, dv_n/dt from
//      the accelerations of a pass of their own (redecide_slides()).
//   3. Moving walls and a deforming periodic cell (boundary_motion.hpp) are handled per step, not
//      integrated with the state: their rates are held over a step (each stage sees the sides moved
//      linearly from the step's start), and after the step the servo sets the next step's rates from the
//      forces at the new state; when they change, ARKODE is reset at the same (t, y). Their power
//      -sum_s G_s rate_s is in the external-work quadrature. Periodic centres are wrapped into the cell at
//      every contact-list rebuild (4.). The event search sees the boundary as the pass does: the margins of
//      a pair across a periodic direction are those of B's nearest image, those of a moving wall or cell
//      side where it stands at the margin's time (its rates held over the step).
//   4. If the body motion exceeds half the skin, the contact list is rebuilt, u_s and the branches are
//      remapped by slot key (new slots start apart at 0), y is re-allocated at its new size, wrapped
//      afresh, and handed to ERKStepResize (hscale 1, same time).
//
// Adaptive steps are capped so that no body moves more than a quarter of the skin per step (the
// list is checked between steps only), and by arkode.max_step.
//
// Time: advance_to(step) integrates to step * dt (ERKStepSetStopTime), in ARK_ONE_STEP mode;
// fixed steps of dt (ERKStepSetFixedStep) or adaptive (rtol, atol, max_step). Rows are computed at
// those requested times only.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "detection/contact_list.hpp"
#include "energy/energy_ledger.hpp"
#include "make_stepper.hpp"
#include "stepper.hpp"

namespace dem2d {

struct ArkodeCounters {
  long steps = 0;            // accepted steps (ERKStepGetNumSteps)
  long attempts = 0;         // step attempts
  long rhs_evaluations = 0;  // as counted by ARKODE
  long error_test_failures = 0;
  long events = 0;             // steps cut at a located event (arkode_events.hpp)
  long event_evaluations = 0;  // evaluations of the event search's g on the dense output
  long retakes = 0;            // steps retaken from their start to an event (tables of order >= 6)
  long restarts = 0;           // ERKStepReset calls after a step (an event, a switch, a projection)
  long switches = 0;           // accepted steps after which some branch switched
  // With events: accepted steps that switched a kind of switch choice.events locates at their end, not at
  // an event, because its margin was already <= 0 where the step began (it did not hold there).
  long unlocated = 0;
  long resizes = 0;            // ERKStepResize calls (contact list rebuilds)
  long projections = 0;        // accepted steps whose Coulomb projection changed u_s
  long ride_decisions = 0;     // decisions made again with the sliding slots' dv_n/dt (redecide_slides)
  long force_evaluations = 0;  // calls of evaluate_forces (RHS, decisions, rows), cache hits excluded
  // sum of h^(q+1) and of h over the ERK steps whose results the run kept (h: the step's length, q: the
  // table's order). A step retaken to an event (tables of order >= 6) counts as its retake; a step whose
  // dense output gave the state at an event (order < 6) counts whole. The leading global error of a
  // table of order q is the sum of its local errors, C h^(q+1) per step, so (step_power_sum /
  // step_length_sum)^(1/q) is the step of a uniform grid with the run's error (the energy study's order
  // against the steps taken). Not saved in checkpoints: both restart from 0 after a restore.
  double step_power_sum = 0.0, step_length_sum = 0.0;
};

// The last event located (arkode_events.hpp): its time, and the switches (kSwitch* bits,
// contact_branch.hpp) of the first slot that crossed there.
struct ArkodeEvent {
  double t_s = -1.0;  // < 0: none yet
  std::uint32_t slot = 0;
  std::uint8_t switches = 0;
};

// Everything an ArkodeStepper carries between steps (checkpoint and restart; docs/integrators.md).
// ARKODE's own memory is not saved: restore() re-creates it at (t, y) with the same options and
// hands it the step ARKODE had planned next (ERKStepGetCurrentStep) as its initial step.
struct ArkodeCheckpoint {
  std::uint64_t step = 0;
  double t_s = 0.0;
  double dt_s = 0.0;
  std::uint64_t body_count = 0;
  std::uint64_t rolling = 0;  // 1: y holds the rolling part's states (arkode_layout.hpp)
  std::vector<double> y;      // arkode_layout.hpp
  std::vector<ContactSlot> slots;
  double skin_m = 0.0;
  std::uint64_t build_count = 0;
  std::vector<double> reference_position;
  double total0_j = 0.0;
  double h_last_s = 0.0;             // ERKStepGetLastStep
  double h_next_s = 0.0;             // ERKStepGetCurrentStep: the step to attempt next
  std::vector<std::uint8_t> branch;  // per slot (contact_branch.hpp)
  ArkodeCounters counters;
  LedgerRow row;
  // The options it was written with; restore() refuses a checkpoint of other options.
  std::string table;
  std::uint64_t adaptive = 0;
  std::uint64_t events = 0;  // EventMode
  double rtol = 0.0;
  double atol = 0.0;
  double max_step_s = 0.0;
  BoundaryState boundary;                     // the sides at t and their rates
  std::array<double, 4> boundary_at_build{};  // the sides at the last list build
  // The event search's chatter guard, per slot (arkode_stepper.cpp): the time of its last located switch,
  // until when its chattering switches stay off the search, which, and the kinds last located; empty (a
  // checkpoint written before it was kept): the guard starts afresh.
  std::vector<double> last_event_t;
  std::vector<double> chatter_until;
  std::vector<std::uint8_t> chatter_bits;
  std::vector<std::uint8_t> last_event_bits;
  std::uint64_t chattering = 0;  // slots taken off the search so far (statistics)
};

// Why a checkpoint does not fit a run of n bodies with these options ("" if it fits).
std::string arkode_checkpoint_mismatch(const ArkodeCheckpoint& c, const Scene& scene,
                                       const StepperChoice& choice);

class ArkodeStepper : public Stepper {
 public:
  ArkodeStepper(const Scene& scene, const BodyStateArray& initial, const StepperChoice& choice);
  ~ArkodeStepper() override;
  ArkodeStepper(const ArkodeStepper&) = delete;
  ArkodeStepper& operator=(const ArkodeStepper&) = delete;

  void advance_to(std::uint64_t step) override;
  std::uint64_t step() const override;
  LedgerRow row() const override;
  BodyStateArray synchronized_state() const override;
  std::vector<ContactRecord> contacts() override;
  BoundaryState boundary_state() const override;
  BoundarySums boundary_sums() override;
  std::string statistics() const override;
  // Drops the cached evaluation and resets ARKODE at (t, y), so that no stage reuses an f of the old
  // material (FSAL tables carry f_n into the next step).
  void material_changed() override;

  ArkodeCounters counters() const;
  ArkodeEvent last_event() const;
  const ContactList& contact_list() const;
  // Force evaluations after which the vector operations split the state as the threaded disc pass
  // split its bodies and slots (arkode_thread_split.hpp); 0 with one thread. Not checkpointed.
  long split_evaluations() const;

  ArkodeCheckpoint checkpoint() const;
  // Continues from a checkpoint of the same scene and options; throws std::invalid_argument if it
  // does not fit.
  void restore(const ArkodeCheckpoint& c);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

std::unique_ptr<Stepper> make_arkode_stepper(const Scene& scene, const BodyStateArray& initial,
                                             const StepperChoice& choice);

}  // namespace dem2d
