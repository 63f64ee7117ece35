// The ARKODE adapter; the ODE layout, projection, resize and events are described in
// arkode_stepper.hpp.
#include "arkode_stepper.hpp"

#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <omp.h>
#include <sundials/sundials_context.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "arkode_events.hpp"
#include "arkode_layout.hpp"
#include "arkode_tables.hpp"
#include "arkode_vector_book.hpp"
#include "arkode_vector_ops.hpp"
#include "body_dynamics.hpp"
#include "butcher_tables.hpp"
#include "contact/parallel_for.hpp"
#include "detection/narrow_phase.hpp"
#include "detection/placement.hpp"
#include "local_damping.hpp"
#include "model/boundary_motion.hpp"
#include "model/guided_body.hpp"

namespace dem2d {

std::vector<std::string> arkode_table_names() {
  std::vector<std::string> names;
  for (const ArkodeTableInfo& t : arkode_tables()) names.push_back(t.name);
  return names;
}

namespace {

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

std::string embedded_names() {
  std::vector<std::string> names;
  for (const ArkodeTableInfo& t : arkode_tables())
    if (t.embedding_order > 0) names.push_back(t.name);
  return join(names);
}

}  // namespace

void check_arkode_choice(const StepperChoice& c) {
  const ArkodeTableInfo* table = find_arkode_table(c.table);
  if (!table)
    throw std::invalid_argument("arkode.table = '" + c.table +
                                "' is not a known Butcher table; valid names: " + join(arkode_table_names()));
  if (c.adaptive && table->embedding_order == 0)
    throw std::invalid_argument(
        "arkode.table = '" + c.table +
        "' has no embedded error estimate, so arkode.adaptive = true is impossible; use "
        "arkode.adaptive = false or one of the embedded tables: " +
        embedded_names() + " (all tables: " + join(arkode_table_names()) + ")");
  std::ostringstream s;
  if (!(c.dt_s > 0.0) || !std::isfinite(c.dt_s))
    s << "run.dt = " << c.dt_s << " s must be > 0";
  else if (c.adaptive && !(c.rtol > 0.0 && c.rtol < 1.0))
    s << "arkode.rtol = " << c.rtol << " is out of range: a relative tolerance in (0, 1)";
  else if (c.adaptive && c.rtol < 10.0 * std::numeric_limits<double>::epsilon())
    s << "arkode.rtol = " << c.rtol
      << " is below what double precision resolves (>= " << 10.0 * std::numeric_limits<double>::epsilon()
      << ")";
  else if (c.adaptive && !(c.atol > 0.0 && std::isfinite(c.atol)))
    s << "arkode.atol = " << c.atol << " is out of range: an absolute tolerance > 0";
  else if (!(c.max_step_s >= 0.0) || !std::isfinite(c.max_step_s))
    s << "arkode.max_step = " << c.max_step_s << " s is out of range: >= 0 (0: no limit)";
  if (!s.str().empty())
    throw std::invalid_argument(s.str() + " (arkode.table valid names: " + join(arkode_table_names()) + ")");
}

// ---------------------------------------------------------------------------------------------

// Whole-state copies of the adapter (a few per step), in the threads of the threaded force pass on long
// states (element-wise, so the same result for every thread count); comparisons stop at the first
// difference, which is usually the first element (a stage state against the cached one).
namespace {
// (ForcePaths::threaded of the current adapter, which it keeps in its book's split.)
bool threaded_length(std::size_t m) {
  return loop_threaded(arkode_book::thread_split().threaded, m, kMinParallelElements);
}
void copy_state(const double* from, std::size_t m, std::vector<double>& to) {
  to.resize(m);
  double* out = to.data();
  if (!threaded_length(m)) {
    std::copy(from, from + m, out);
    return;
  }
  split_for(m, true, &arkode_book::thread_split(),
            [=](std::size_t b, std::size_t e) { std::copy(from + b, from + e, out + b); });
}
bool same_state(const double* a, const double* b, std::size_t m) {
  if (!threaded_length(m)) return std::equal(a, a + m, b);
  constexpr std::size_t kBlock = 4096;
  const auto blocks = static_cast<std::ptrdiff_t>((m + kBlock - 1) / kBlock);
  int same = 1;  // && of the blocks: the same answer in any order
#pragma omp parallel for schedule(static) reduction(&& : same)
  for (std::ptrdiff_t c = 0; c < blocks; ++c) {
    const std::size_t begin = static_cast<std::size_t>(c) * kBlock, end = std::min(m, begin + kBlock);
    same = same && std::equal(a + begin, a + end, b + begin);
  }
  return same != 0;
}
// Whether every value is finite (threaded as above).
bool all_finite(const double* a, std::size_t m) {
  int finite = 1;
  const auto len = static_cast<std::ptrdiff_t>(m);
  if (!threaded_length(m)) {
    for (std::ptrdiff_t i = 0; i < len; ++i) finite &= std::isfinite(a[i]) ? 1 : 0;
    return finite != 0;
  }
  std::atomic<int> all{1};  // & of the ranges: the same answer in any order
  split_for(m, true, &arkode_book::thread_split(), [&](std::size_t b, std::size_t e) {
    int range_finite = 1;
    for (std::size_t i = b; i < e; ++i) range_finite &= std::isfinite(a[i]) ? 1 : 0;
    all.fetch_and(range_finite, std::memory_order_relaxed);
  });
  return all.load() != 0;
}
}  // namespace

struct ArkodeStepper::Impl {
  Impl(const Scene& scene_, const StepperChoice& choice_) : scene(scene_), choice(choice_), bodies(scene_) {}
  ~Impl() {
    arkode_book::Scope scope(book);
    if (mem) ERKStepFree(&mem);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  // What this adapter's vectors hold (arkode_vector_book.hpp): current on the calling thread while a
  // public method runs (arkode_book::Scope), and the last member to go.
  arkode_book::Owner book;
  const Scene& scene;
  StepperChoice choice;
  BodyDynamicsTable bodies;    // mass properties, compact (body_dynamics.hpp)
  std::size_t n = 0;           // bodies
  std::size_t k = 0;           // contact slots
  bool rolling = false;        // some pair has rolling resistance: theta_r states and D_r (arkode_layout.hpp)
  bool local_damping = false;  // some free body has local damping: D_l (arkode_layout.hpp, local_damping.hpp)
  std::vector<double> local_alpha;  // each body's alpha (local_damping_of_bodies; empty: none has any)

  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr;        // wraps y_data
  std::vector<double> y_data;  // layout: arkode_stepper.hpp
  std::vector<double> y_prev;  // the start of the step being taken (events)
  double t_prev = 0.0;

  ContactList list;
  ForceWorkspace ws;
  ForceResult res;
  // The branch of every slot (contact_branch.hpp), frozen over each step, and the decision of the next
  // ones at the end of a step (of the end-state evaluation with fused_projection, else of
  // decide_after_step()).
  std::vector<std::uint8_t> branch;
  BranchDecision decision;
  // Events: per slot, the switches (kSwitch* bits) that held at the start of the step being taken and that
  // choice.events locates (event_switches()).
  std::vector<std::uint8_t> held;
  // Chatter (a Zeno sequence): a slot whose tangential or normal-clip switch is located again within
  // kChatterWindow dt of its last located switch of the same kind, at the same state to round-off (a
  // stick-to-slip switch whose slip power is 0 there to round-off, decided back to sticking by the next
  // step's end, then located again, every 1e-16 s: measured on the 400-disc gas with every event), no
  // longer has that switch located for the next dt (chatter_until): it switches at the end of its step, as
  // without events (counted as unlocated). Neither a switch of another kind at the same instant (an onset
  // whose new contact sticks and then slips at once, or one undone and redone by the overlap's round-off)
  // nor the contact switch itself is taken off: a contact switched at a step's end instead of its root
  // leaves an error of second order in dt (one such onset per run holds every table at order 2 on the
  // convergence study's undamped packing).
  static constexpr double kChatterWindow = 1e-9;
  std::vector<double> last_event_t, chatter_until;
  std::vector<std::uint8_t> chatter_bits, last_event_bits;  // last_event_bits: the kinds last located
  long chattering = 0;  // slots whose switches were taken off the event search (statistics)
  void reset_chatter() {
    last_event_t.assign(k, -std::numeric_limits<double>::infinity());
    chatter_until.assign(k, -std::numeric_limits<double>::infinity());
    chatter_bits.assign(k, 0);
    last_event_bits.assign(k, 0);
  }
  ForceWorkspace margin_ws;  // evaluate_margins() of the event search
  // The slide margins with the cap's whole rate (redecide_slides(), margins_at(); arkode.events = all): their
  // own pass and workspace, the groups with a sliding slot, the bodies' derivative at a state and dv_n/dt
  // per slot.
  ForceWorkspace ride_ws;
  ForceResult ride_res;
  std::vector<std::uint32_t> ride_heads;
  std::vector<double> ride_derivative;
  std::vector<double> separation_acceleration;
  ArkodeEvent last_event;
  std::vector<std::uint32_t> event_heads;
  std::vector<double> margins_start, margins_now, margins_end, margins_scratch;
  // res is the evaluation at (cache_t, cache_y) when cache_valid: the committed state after a
  // step, which ARKODE asks for again as the first stage or for its dense output.
  std::vector<double> cache_y;
  double cache_t = 0.0;
  bool cache_valid = false;
  // Scenes with rolling resistance: whether the cached evaluation decided the rolling branches itself
  // (free), and whether it holds for the branches frozen now (rolling_mode).
  bool cache_free = true;
  bool cache_under_modes = true;
  // Fused steps (below), cache_y_version != 0: the cached state is y itself as long as y keeps that
  // version (arkode_vector_book.hpp), so neither a copy into cache_y nor a comparison with it is needed.
  std::uint64_t cache_y_version = 0;
  bool cached_state_is(const double* Y) const {
    if (cache_y_version != 0) return Y == y_data.data() && arkode_book::version(y) == cache_y_version;
    return same_state(Y, cache_y.data(), size());
  }

  // Fixed steps without events, with a table whose last stage is the end state (FSAL: butcher_tables.hpp
  // appends such a stage to tables that end at c = 1): the evaluation of that stage also makes the
  // decision of the branches with its Coulomb projection (StepperHooks::decision) and returns f under the
  // new branches at the projected state, which is what ARKODE must carry into the next step. It is the
  // end_calls_expected-th evaluation at t + dt within a step (the stages with c = 1, the last of them),
  // and it leaves the state it saw in cache_y (fused_valid). ARKODE's step postprocessing
  // (process_step(), called on y_n+1 before ARKODE stores it) then writes the projection into y_n+1 and
  // cache_y, so the decision costs neither an evaluation nor an ERKStepReset, and ARKODE's next
  // f(t, y') is the cached evaluation. Other tables evaluate y_n+1 only after the postprocessing
  // (ARKODE's full RHS at the step's end), and events need the end state's evaluation under the branches
  // the step ran on (ARKODE's dense output is built on it), so they keep the separate decision and the
  // reset (decide_after_step()).
  bool fused_projection = false;
  int end_calls_expected = 0;
  int end_calls = 0;
  bool fused_valid = false;
  std::uint64_t fused_y_version = 0;  // != 0: the state it saw is y at this version (else a copy in cache_y)
  long reused_end_derivatives = 0;    // f_n calls served by end_ydot (statistics)
  long fused_misses = 0;              // steps whose end state was not the fused evaluation's (statistics)
  // The derivative that evaluation wrote (ARKODE's vector for the last stage, and its version): it is f
  // at the projected y_n+1, which ARKODE asks for once more as its f_n (the next step's first stage).
  // That call gets a booked copy of it instead of a pass over the state (end_derivative_applies()).
  N_Vector end_ydot = nullptr;
  std::uint64_t end_ydot_version = 0;
  bool end_ydot_reusable = false;  // process_step() found y_n+1 to be the state that evaluation saw
  // Fixed steps: the error-weight vector unit_weights() last filled with ones (create_memory()).
  N_Vector unit_weights_of = nullptr;
  sunindextype unit_weights_length = 0;

  // Local damping: sign(v_c) of every degree of freedom (3N; 0 where no local damping acts), a branch
  // frozen over each step and decided after it (update_velocity_signs()); with arkode.events = all its
  // switch is located (locate_event(), margin s_c v_c).
  std::vector<std::int8_t> velocity_sign;
  std::vector<std::uint32_t> sign_candidates;  // locate_event(): the DOFs whose sign may have switched
  std::vector<double> sign_scales;
  bool locates_velocity_signs() const { return local_damping && choice.events == EventMode::all; }
  // Scenes with rolling resistance: each slot's rolling branch (1 at the limit), frozen over a step and
  // set from the committed state after it (ForceRequest::rolling_mode, freeze_rolling_modes()).
  std::vector<std::uint8_t> rolling_mode;

  // The boundary (boundary_motion.hpp): the sides at boundary_t0 and their rates, held over each step (the
  // sides move linearly within it; the servo sets the rates after each accepted step). live: the pass
  // gets the boundary at every stage (has_live_boundary()).
  BoundaryMotion boundary;
  double boundary_t0 = 0.0;
  bool live = false;
  BoundaryState stage_boundary;
  const BoundaryState* boundary_at(double time) {
    if (!live) return nullptr;
    stage_boundary = boundary.at(time - boundary_t0);
    return &stage_boundary;
  }

  double t = 0.0;
  double step_end = 0.0;  // fixed steps: where the step being taken ends
  std::uint64_t step = 0;
  LedgerRow row;
  double total0 = 0.0;
  ArkodeCounters own;          // events, restarts, resizes, projections, switches, force evaluations
  long split_evaluations = 0;  // follow_owner_partition()
  ArkodeCounters base;         // ARKODE's own counts before a restart (its memory restarts from 0)

  std::string callback_error;
  std::string arkode_message;

  double* position() { return y_data.data(); }
  double* velocity() { return y_data.data() + 3 * n; }
  ArkodeLayout layout() const { return {n, k, rolling, local_damping}; }
  double* shear() { return y_data.data() + layout().shear(); }
  double* rolling_angle() { return y_data.data() + layout().rolling_angle(); }
  double* ledger() { return y_data.data() + layout().ledger(); }
  std::size_t size() const { return layout().size(); }

  // Fixed steps without events: every ERKStepEvolve call is one whole step of dt (take_step()).
  bool whole_steps() const { return !choice.adaptive && choice.events == EventMode::none; }
  // The switches choice.events locates (kSwitch* bits).
  std::uint8_t event_switches() const {
    return choice.events == EventMode::all        ? kSwitchContact | kSwitchNormal | kSwitchTangential
           : choice.events == EventMode::contacts ? kSwitchContact
                                                  : 0;
  }

  double load_scale(double time) const {
    return choice.load_scale ? choice.load_scale(choice.load_context, time) : 1.0;
  }

  // Wraps y_data. The fused vector kernels (one pass over memory for a linear combination of the
  // stages instead of one N_VLinearSum per term) are off by default in NVECTOR_SERIAL, and Debian's
  // build of its loops is unoptimised: the element-wise operations are replaced by those of
  // arkode_vector_ops.hpp (which also skip linear-combination terms of zero coefficient). ARKODE's
  // clones of y inherit both. At N = 1e4 the state is ~0.7 MB, so passes over memory matter.
  void wrap_state(const char* what) {
    y = N_VMake_Serial(static_cast<sunindextype>(size()), y_data.data(), ctx);
    if (!y) throw std::runtime_error(std::string("ARKODE: N_VMake_Serial failed") + what);
    if (N_VEnableFusedOps_Serial(y, SUNTRUE) != 0)
      throw std::runtime_error(std::string("ARKODE: N_VEnableFusedOps_Serial failed") + what);
    install_arkode_vector_ops(y);
  }

  [[noreturn]] void fail(const char* call, int flag) {
    char* name = ERKStepGetReturnFlagName(flag);
    std::ostringstream s;
    s << "ARKODE: " << call << " failed with " << (name ? name : "?") << " (" << flag << ") at t = " << t
      << " s";
    std::free(name);
    if (!arkode_message.empty()) s << ": " << arkode_message;
    if (!callback_error.empty()) s << "; " << callback_error;
    throw std::runtime_error(s.str());
  }
  void check(int flag, const char* call) {
    if (flag < 0) fail(call, flag);
  }

  // The bodies' part of the derivative D from the total forces f: dx/dt = v, dv/dt = F / m,
  // domega/dt = T / I, and on a guided DOF its rate and 0 (guided_body.hpp). A body hook of the force pass
  // (each chunk as soon as its forces are final, in the pass's threads), or a loop of its own after a cached
  // evaluation.
  struct Derivative {
    const Impl* self;
    const double* Y;
    double* D;
    double load_scale = 1.0;
    double* power_parts = nullptr;  // per part: the external power of its bodies
  };
  // In the pass: the loads first, the same operations as add_body_loads() of force_evaluation.cpp (a body
  // without load gets m g + s 0), from the compact table.
  static void loads_and_derivative(void* context, double* f, std::size_t begin, std::size_t end,
                                   std::size_t part) {
    const Derivative& d = *static_cast<const Derivative*>(context);
    const Impl& s = *d.self;
    const std::size_t n = s.n;
    const double* v = d.Y + 3 * n;
    const Vec2 g = s.scene.gravity_m_s2;
    const double zero_load = d.load_scale * 0.0;
    const BodyDynamics* __restrict dyn = s.bodies.dynamics.data();
    const BodyKind* __restrict kinds = s.bodies.kind.data();
    double power = d.power_parts[part];
    for (std::size_t i = begin; i < end; ++i) {
      const BodyKind kind = kinds[i];
      if (kind == BodyKind::free) {  // the loads, then its derivative
        const double m = dyn[i].mass_kg;
        const double fx = f[3 * i] + (m * g.x + zero_load);
        const double fy = f[3 * i + 1] + (m * g.y + zero_load);
        const double tz = f[3 * i + 2] + zero_load;
        f[3 * i] = fx;
        f[3 * i + 1] = fy;
        f[3 * i + 2] = tz;
        // Its power term s 0 . v is +-0, which leaves the sum as it is, unless s is not finite.
        if (zero_load != 0.0)
          power += zero_load * v[3 * i] + zero_load * v[3 * i + 1] + zero_load * v[3 * i + 2];
        moving_derivative(d, i, fx, fy, tz);
        continue;
      }
      power = special_loads_and_derivative(d, f, i, kind, power);
    }
    d.power_parts[part] = power;
  }
  // The same for a loaded, fixed or guided body; returns power plus its external power. Out of line, so
  // that the loop over free bodies keeps nothing of it.
  __attribute__((noinline)) static double special_loads_and_derivative(const Derivative& d, double* f,
                                                                       std::size_t i, BodyKind kind,
                                                                       double power) {
    const Impl& s = *d.self;
    const double* v = d.Y + 3 * s.n;
    const Vec2 g = s.scene.gravity_m_s2;
    const Body& body = s.scene.bodies[i];
    if (kind == BodyKind::fixed) {
      power -= f[3 * i] * body.prescribed_velocity_m_s.x + f[3 * i + 1] * body.prescribed_velocity_m_s.y +
               f[3 * i + 2] * body.prescribed_omega_rad_s;
    } else if (kind == BodyKind::guided) {
      power += add_guided_body_loads(body, g, d.load_scale, f + 3 * i, v + 3 * i);
    } else {
      const Vec2 load = d.load_scale * body.external_force_n;
      const double torque = d.load_scale * body.external_torque_n_m;
      f[3 * i] += body.mass_kg * g.x + load.x;
      f[3 * i + 1] += body.mass_kg * g.y + load.y;
      f[3 * i + 2] += torque;
      power += load.x * v[3 * i] + load.y * v[3 * i + 1] + torque * v[3 * i + 2];
    }
    derivative_of(d, f, i, i + 1);
    return power;
  }
  // A moving body's derivative from its total force (fx, fy, tz).
  static void moving_derivative(const Derivative& d, std::size_t i, double fx, double fy, double tz) {
    const std::size_t n = d.self->n;
    const double* v = d.Y + 3 * n + 3 * i;
    double* dx = d.D + 3 * i;
    double* dv = d.D + 3 * n + 3 * i;
    dx[0] = v[0];
    dx[1] = v[1];
    dx[2] = v[2];
    const BodyDynamics& dyn = d.self->bodies.dynamics[i];
    const double inv_m = dyn.inv_mass;  // 1 / m
    const double inertia = dyn.inertia_kg_m2;
    dv[0] = fx * inv_m;
    dv[1] = fy * inv_m;
    dv[2] = inertia > 0.0 ? tz / inertia : 0.0;
  }
  static void derivative_of(const Derivative& d, const double* f, std::size_t begin, std::size_t end) {
    const Impl& s = *d.self;
    const std::size_t n = s.n;
    for (std::size_t i = begin; i < end; ++i) {
      const BodyKind kind = s.bodies.kind[i];
      if (kind != BodyKind::fixed) moving_derivative(d, i, f[3 * i], f[3 * i + 1], f[3 * i + 2]);
      if (kind != BodyKind::fixed && kind != BodyKind::guided) continue;
      const Body& b = s.scene.bodies[i];
      double* dx = d.D + 3 * i;
      double* dv = d.D + 3 * n + 3 * i;
      for (int dof = kDofX; dof <= kDofRotation; ++dof) {  // the guided DOFs at their rates
        if (!b.guided(dof)) continue;
        dx[dof] = b.prescribed_rate(dof);
        dv[dof] = 0.0;
      }
    }
  }
  // Derivative to fill in the evaluation, or null (then the pass adds the loads itself).
  std::vector<double> power_parts;
  void hook_derivative(ForceRequest& req, Derivative* d) {
    if (!d) return;
    d->load_scale = req.load_scale;
    req.hooks.bodies.context = d;
    power_parts.assign(static_cast<std::size_t>(std::max(1, omp_get_max_threads())), 0.0);
    d->power_parts = power_parts.data();
    req.hooks.bodies.run = &Impl::loads_and_derivative;
  }
  // After the pass: the external power the hook summed (in part order), into the result.
  void finish_derivative(const ForceRequest& req) {
    if (req.hooks.bodies.run != &Impl::loads_and_derivative) return;
    double power = 0.0;
    for (const double p : power_parts) power += p;
    res.external_power_w += power;  // the pass's own: the boundary's power (0 without one)
  }

  // After a force evaluation: the vector operations split the state as the threaded disc pass split its
  // bodies and slots (arkode_thread_split.hpp), or in equal ranges when it did not run.
  void follow_owner_partition() {
    ArkodeThreadSplit& split = arkode_book::thread_split();
    const OwnerPartition& p = ws.owner;
    if (p.threads < 2 || !p.valid_for(list, n, p.threads) || p.slots != k) {
      split.length = 0;
      return;
    }
    ++split_evaluations;
    if (split.length == size() && split.body_bound == p.body_bound && split.slot_bound == p.slot_bound)
      return;
    split.length = size();
    split.body_bound = p.body_bound;
    split.slot_bound = p.slot_bound;
  }

  // A rate-form request at (time, Y) under the branches the step runs on (none without slots), its rolling
  // branches frozen (rolling_mode) where frozen_rolling, else decided by the state; records nothing.
  ForceRequest branch_request(double time, const double* Y, bool frozen_rolling) {
    ForceRequest req;
    req.paths = choice.paths;
    req.form = ShearForm::rate;
    req.shear_displacement_m = k ? Y + layout().shear() : nullptr;
    if (rolling) req.rolling_angle_rad = k ? Y + layout().rolling_angle() : nullptr;
    req.branch = k ? branch.data() : nullptr;
    if (frozen_rolling) req.rolling_mode = rolling_mode.data();
    req.load_scale = load_scale(time);
    req.boundary = boundary_at(time);
    req.record_normal_force = false;
    return req;
  }

  // One force evaluation at Y (layout()); remember: keep it as the cached evaluation. With d, the bodies'
  // derivative is written in the pass (*filled = true; not on a cache hit).
  // free: the rolling branches decided by the state, not the frozen ones (rolling_mode).
  const ForceResult& evaluate(double time, const double* Y, bool remember, Derivative* d = nullptr,
                              bool* filled = nullptr, bool free = false) {
    const std::size_t m = size();
    const bool frozen = rolling && !free && rolling_mode.size() == k && k > 0;
    if (cache_valid && time == cache_t && (frozen ? cache_under_modes : cache_free) && cached_state_is(Y))
      return res;
    ForceRequest req = branch_request(time, Y, frozen);  // the normal forces are not used by the adapter
    hook_derivative(req, d);
    if (filled) *filled = d != nullptr;
    req.record_shear_force = remember && rolling;  // project_rolling() reads the phases and the moments
    // A stage that is not kept writes du_s/dt straight into ARKODE's derivative (a kept one may be
    // served again from the cache, so its rates stay in res).
    if (d && !remember) {
      req.shear_rate_out = d->D + layout().shear();
      if (rolling) req.rolling_rate_out = d->D + layout().rolling_angle();
    }
    evaluate_forces(scene, StateView{Y, Y + 3 * n, n}, list, req, ws, res);
    finish_derivative(req);
    follow_owner_partition();
    ++own.force_evaluations;
    cache_valid = remember;
    cache_free = !frozen;
    cache_under_modes = frozen;
    if (remember) {
      copy_state(Y, m, cache_y);
      cache_y_version = 0;
      cache_t = time;
    }
    return res;
  }

  // An evaluation that makes the decision of the branches at Y (decision; StepperHooks::decision): res
  // becomes f under the new branches at the projected state y' (Y with u_s' and the released energy in
  // D_s), which the caller then forms (process_step(), apply_decision()). With fused (the end state's
  // evaluation of a fused step), the state it saw is left for process_step() to check: y itself by its
  // version when Y is y, else a copy in cache_y.
  const ForceResult& evaluate_decided(double time, const double* Y, bool fused, Derivative* d = nullptr,
                                      bool* filled = nullptr) {
    const std::size_t m = size();
    ForceRequest req = branch_request(time, Y, rolling && rolling_mode.size() == k && k);
    decision.switches = choice.events != EventMode::none;
    if (k) {
      req.hooks.decision = &decision;
    } else {
      decision.next.clear();
      decision.projected_shear_m.clear();
      decision.held.clear();
      decision.crossed.clear();
      decision.released_j = 0.0;
      decision.changed = decision.switched = false;
    }
    hook_derivative(req, d);
    if (filled) *filled = d != nullptr;
    evaluate_forces(scene, StateView{Y, Y + 3 * n, n}, list, req, ws, res);
    finish_derivative(req);
    ++own.force_evaluations;
    // With every event located: again, with the slides' dv_n/dt, where it turns a slide margin.
    if (k && choice.events == EventMode::all && redecide_slides(time, Y, req)) {
      hook_derivative(req, d);
      evaluate_forces(scene, StateView{Y, Y + 3 * n, n}, list, req, ws, res);
      finish_derivative(req);
      ++own.force_evaluations;
    }
    follow_owner_partition();
    cache_valid = false;
    cache_t = time;
    if (fused) {
      fused_y_version = Y == y_data.data() ? arkode_book::version(y) : 0;
      if (fused_y_version == 0) copy_state(Y, m, cache_y);
      fused_valid = true;
    }
    return res;
  }

  // Whether slot j, under branch byte `byte`, rides the cap with a dv_n/dt part: in contact, sliding, on a
  // positive normal branch, with a normal dashpot.
  bool rides_damped_cap(std::size_t j, std::uint8_t byte) const {
    constexpr std::uint8_t kRides = kBranchContact | kBranchPositive | kBranchSlide;
    return (byte & kRides) == kRides && list.slots[j].normal_damping_n_s_m > 0.0;
  }
  // The groups (their heads, into ride_heads) with a slot in contact, sliding and on a positive normal
  // branch under the branch bytes a or b (b may be null), with a normal dashpot (without one the cap's
  // rate has no dv_n/dt part); returns whether there is one. A whole scan of the slots: a byte each.
  bool collect_slide_heads(const std::uint8_t* a, const std::uint8_t* b) {
    ride_heads.clear();
    for (std::size_t j = 0; j < k; ++j) {
      if (!rides_damped_cap(j, a[j]) && !(b && rides_damped_cap(j, b[j]))) continue;
      const std::uint32_t head = static_cast<std::uint32_t>(j - list.slots[j].key.slot);
      if (ride_heads.empty() || ride_heads.back() != head) ride_heads.push_back(head);
    }
    return !ride_heads.empty();
  }
  // The bodies' derivative (into ride_derivative, 6N) at Y from its total forces f, as rhs() forms it.
  void derivative_from_forces(const double* Y, const double* f) {
    ride_derivative.resize(6 * n);
    Derivative d{this, Y, ride_derivative.data()};
    derivative_of(d, f, 0, n);
    if (local_damping) add_local_damping(Y, f, ride_derivative.data());
  }
  // dv_n/dt of the slots of the groups heads at Y from the bodies' accelerations A (3N), into
  // separation_acceleration.
  void separation_accelerations_at(double time, const double* Y, const double* A,
                                   const std::vector<std::uint32_t>& heads) {
    separation_acceleration.assign(k, 0.0);
    separation_accelerations(scene, StateView{Y, Y + 3 * n, n}, A, list, heads, boundary_at(time), ride_ws,
                             separation_acceleration.data());
  }
  // After a decision at Y (req): whether dv_n/dt of the sliding slots (of the branch the step ran on or the
  // one decided), from the accelerations under the branch the step ran on (those the event search's
  // margins see), turns a slide margin's sign, so that the decision must be made again with it (then set
  // in req).
  bool redecide_slides(double time, const double* Y, ForceRequest& req) {
    if (!collect_slide_heads(branch.data(), decision.next.data())) return false;
    separation_accelerations_at(time, Y, accelerations_under_branch(time, Y), ride_heads);
    const StateView state{Y, Y + 3 * n, n};
    if (!acceleration_turns_slides(scene, state, list, branch.data(), Y + layout().shear(),
                                   decision.next.data(), decision.projected_shear_m.data(), ride_heads,
                                   req.boundary, ride_ws, separation_acceleration.data()))
      return false;
    ++own.ride_decisions;
    req.separation_acceleration_m_s2 = separation_acceleration.data();
    return true;
  }
  // The event search's dv_n/dt at (time, Y) for the sliding slots of event_heads (their slide margins),
  // from a pass of its own under the step's branches; null when none with a normal dashpot slides.
  const double* event_separation_accelerations(double time, const double* Y) {
    if (choice.events != EventMode::all) return nullptr;
    bool any = false;
    for (const std::uint32_t head : event_heads)
      for (std::size_t j = head; j < head + list.slots[head].slot_count; ++j)
        any = any || rides_damped_cap(j, branch[j]);
    if (!any) return nullptr;
    separation_accelerations_at(time, Y, accelerations_under_branch(time, Y), event_heads);
    return separation_acceleration.data();
  }
  // The bodies' accelerations (3N) at (time, Y) under the branches the step ran on, from a pass of its own.
  const double* accelerations_under_branch(double time, const double* Y) {
    const ForceRequest req = branch_request(time, Y, rolling && rolling_mode.size() == k);
    evaluate_forces(scene, StateView{Y, Y + 3 * n, n}, list, req, ride_ws, ride_res);
    ++own.force_evaluations;
    derivative_from_forces(Y, ride_res.generalized_force.data());
    return ride_derivative.data() + 3 * n;
  }

  // The decision's branches become the ones the next step runs on (and, with events, the switches it may
  // locate); counts what changed.
  void adopt_branches() {
    branch.swap(decision.next);
    if (decision.changed) ++own.projections;
    if (decision.switched) ++own.switches;
    if (choice.events == EventMode::none) return;
    held.resize(k);
    const std::uint8_t located = event_switches();
    if (chatter_until.size() != k) reset_chatter();
    for (std::size_t j = 0; j < k; ++j) {
      held[j] = decision.held[j] & located;
      if (t < chatter_until[j]) held[j] &= static_cast<std::uint8_t>(~chatter_bits[j]);
    }
  }

  // ARKODE's step postprocessing (fused_projection): yv = y_n+1 before ARKODE stores it. The projection
  // of the end-state evaluation is written into it (and into cache_y, unless the cached state is y
  // itself), which becomes f's state y'. If y_n+1 is not the state that evaluation saw, it is evaluated
  // with the projection here.
  void process_step(double time, N_Vector yv) {
    const std::size_t m = size();
    const double* seen_y = arkode_book::read(yv);
    const bool seen = fused_valid && (fused_y_version != 0 ? seen_y == y_data.data() &&
                                                                 arkode_book::version(yv) == fused_y_version
                                                           : same_state(seen_y, cache_y.data(), m));
    if (!seen) {
      ++fused_misses;
      evaluate_decided(time, seen_y, true);
    }
    fused_valid = false;
    double* y_end = arkode_book::modify(yv);  // a new version of y
    if (decision.changed) {
      const ArkodeLayout at = layout();
      const std::size_t slip = at.ledger() + ArkodeLayout::kSlip;
      std::copy(decision.projected_shear_m.begin(), decision.projected_shear_m.end(), y_end + at.shear());
      y_end[slip] += decision.released_j;
      if (fused_y_version == 0) {
        std::copy(decision.projected_shear_m.begin(), decision.projected_shear_m.end(),
                  cache_y.begin() + static_cast<std::ptrdiff_t>(at.shear()));
        cache_y[slip] = y_end[slip];
      }
    }
    adopt_branches();
    cache_valid = true;
    cache_y_version = fused_y_version != 0 ? arkode_book::version(yv) : 0;
    end_ydot_reusable = seen && end_ydot != nullptr;
  }

  // Whether ARKODE's call f(time, yv) is the one for f_n right after process_step(): yv is y, unchanged
  // since (by its version), at the end state's time, and the end stage's derivative is unchanged too.
  // Its values are then those of the cached evaluation at y' (the derivative of the same forces, rates
  // and powers, by the same operations), so a booked copy of them is f.
  bool end_derivative_applies(double time, N_Vector yv) const {
    return end_ydot_reusable && cache_valid && cache_y_version != 0 && yv == y && time == cache_t &&
           arkode_book::version(y) == cache_y_version && end_ydot_version != 0 &&
           arkode_book::version(end_ydot) == end_ydot_version;
  }

  // Returns whether it was the end state's evaluation (evaluate_projected()).
  bool rhs(double time, const double* Y, double* D) {
    // The last stage of an FSAL table is the new state at the end of the step (butcher_tables.hpp):
    // kept, it serves the projection and the row without another force evaluation. Fixed steps keep
    // the stages at the step's end only (c = 1: also stage 4 of classic-rk4, one copy of y more);
    // adaptive steps do not know their end in advance and keep every stage.
    const bool at_step_end =
        choice.adaptive || std::abs(time - step_end) <= 1e3 * std::numeric_limits<double>::epsilon() *
                                                            (std::abs(step_end) + choice.dt_s);
    const bool end_state = fused_projection && at_step_end && ++end_calls == end_calls_expected;
    Derivative d{this, Y, D};
    bool filled = false;
    const ForceResult& r = end_state ? evaluate_decided(time, Y, true, &d, &filled)
                                     : evaluate(time, Y, at_step_end && !fused_projection, &d, &filled);
    if (!filled) {  // a cached evaluation: the bodies' derivative in a loop of its own
      constexpr std::size_t kChunk = 1024;
      const double* f = r.generalized_force.data();
      parallel_for(static_cast<std::ptrdiff_t>((n + kChunk - 1) / kChunk),
                   loop_threaded(choice.paths.threaded, n, kMinParallelBodies), [&](std::ptrdiff_t c) {
                     const std::size_t begin = static_cast<std::size_t>(c) * kChunk;
                     derivative_of(d, f, begin, std::min(n, begin + kChunk));
                   });
    }
    const ArkodeLayout at = layout();
    if (r.shear_rate_m_s.size() == k) {  // empty: the pass wrote them into D (ForceRequest::shear_rate_out)
      const double* rate = r.shear_rate_m_s.data();
      double* Du = D + at.shear();
      parallel_for(static_cast<std::ptrdiff_t>(k), threaded_length(k),
                   [=](std::ptrdiff_t j) { Du[j] = rate[j]; });
    }
    if (rolling && r.rolling_rate_rad_s.size() == k)
      std::copy(r.rolling_rate_rad_s.begin(), r.rolling_rate_rad_s.end(), D + at.rolling_angle());
    double* Dq = D + at.ledger();
    Dq[ArkodeLayout::kDamping] = r.damping_power_w;
    Dq[ArkodeLayout::kSlip] = r.slip_power_w;
    Dq[ArkodeLayout::kExternal] = r.external_power_w;
    if (rolling) Dq[ArkodeLayout::kRolling] = r.rolling_power_w;
    if (local_damping)
      Dq[at.local_damping_quadrature()] = add_local_damping(Y, r.generalized_force.data(), D);
    return end_state;
  }

  // Local damping (local_damping.hpp) of the free bodies, added to the accelerations of D from their
  // unbalanced forces f (contacts, gravity, loads), with the signs of the velocities frozen over the step
  // (velocity_sign); returns the dissipation rate -sum F_d,c v_c at Y's velocities. A loop of its own:
  // nothing of it runs without local damping.
  double add_local_damping(const double* Y, const double* f, double* D) const {
    const double* v = Y + 3 * n;
    double* dv = D + 3 * n;
    double dissipation = 0.0;
    const bool frozen = velocity_sign.size() == 3 * n;
    for (std::size_t i = 0; i < n; ++i) {
      const double alpha = local_alpha[i];
      if (bodies.kind[i] == BodyKind::fixed || alpha == 0.0) continue;
      const BodyDynamics& dyn = bodies.dynamics[i];
      for (std::size_t c = 0; c < 3; ++c) {
        if (!moves_freely(i, c)) continue;  // a guided DOF keeps its rate
        // The step's frozen sign (a direction of motion; the stage's own before the first decision).
        const double direction = frozen ? static_cast<double>(velocity_sign[3 * i + c]) : v[3 * i + c];
        const double fd = local_damping_force(alpha, f[3 * i + c], direction);
        const double inv = c < 2 ? dyn.inv_mass : (dyn.inertia_kg_m2 > 0.0 ? 1.0 / dyn.inertia_kg_m2 : 0.0);
        dv[3 * i + c] += fd * inv;
        dissipation -= fd * v[3 * i + c];
      }
    }
    return dissipation;
  }

  // Whether DOF c (0 x, 1 y, 2 rotation) of body i is moved by its forces (not fixed, not guided).
  bool moves_freely(std::size_t i, std::size_t c) const {
    const BodyKind kind = bodies.kind[i];
    if (kind == BodyKind::fixed) return false;
    return kind != BodyKind::guided || !scene.bodies[i].guided(static_cast<int>(c));
  }

  // Whether local damping acts on DOF c (3 i + component) of body i.
  bool locally_damped(std::size_t c) const { return local_alpha[c / 3] > 0.0 && moves_freely(c / 3, c % 3); }
  // The decision of the local damping's branches at the committed state: s_c = sign(v_c), and where v_c
  // is exactly 0 the sign of its unbalanced force, the way it is about to move (|F_d| < |F| for alpha < 1,
  // so a crossing v_c always leaves along F_c: the new sign holds, no chatter). Returns whether any changed
  // (ARKODE's stored f is then of the old signs). The cached evaluation holds forces only, which the signs
  // do not change.
  bool update_velocity_signs() {
    if (!local_damping) return false;
    const double* v = velocity();
    const double* f = nullptr;  // the unbalanced forces at the committed state, if a v is exactly 0
    bool changed = velocity_sign.size() != 3 * n;
    velocity_sign.resize(3 * n);
    for (std::size_t c = 0; c < 3 * n; ++c) {
      std::int8_t s = 0;
      if (locally_damped(c)) {
        if (v[c] == 0.0 && !f) f = evaluate(t, y_data.data(), true).generalized_force.data();
        const double x = v[c] != 0.0 ? v[c] : f[c];
        s = x > 0.0 ? 1 : (x < 0.0 ? -1 : 0);
      }
      changed = changed || velocity_sign[c] != s;
      velocity_sign[c] = s;
    }
    return changed;
  }

  // ERKStepReset to (time, y). In 6.4.1 a reset makes ARKODE estimate a fresh initial step, which
  // is tiny; in adaptive mode the step ARKODE had planned next is handed back as the initial one
  // (fixed mode keeps dt).
  void reset(double time, const char* what) {
    double h_last = 0.0;
    if (choice.adaptive) check(ERKStepGetCurrentStep(mem, &h_last), "ERKStepGetCurrentStep");
    check(ERKStepReset(mem, time, y), what);
    settle_arkode_vectors();
    if (choice.adaptive && h_last > 0.0) check(ERKStepSetInitStep(mem, h_last), "ERKStepSetInitStep");
  }

  // After an accepted step that did not decide in its end state's evaluation (arkode_stepper.hpp, 1): the
  // decision at the end state, and with events the search for the first switch that crossed within the
  // step, where the step is then cut. Then the decision's projection is written into y, its branches
  // adopted, and if anything changed ARKODE is reset at (t, y'): its stored f(t_n, y_n), which an FSAL
  // table reuses, is of the old branches or the unprojected state.
  // (At construction, with no step behind it: the natural branches of the initial state.)
  void decide_after_step(bool after_a_step = true) {
    if (k == 0 && !local_damping) return;
    evaluate_decided(t, y_data.data(), false);
    const bool event = after_a_step && choice.events != EventMode::none && locate_event();
    if (after_a_step && choice.events != EventMode::none) {
      const std::uint8_t located = event_switches();
      for (std::size_t j = 0; j < k; ++j)
        if ((decision.crossed[j] & ~held[j] & located) != 0) {
          ++own.unlocated;
          break;
        }
    }
    double* u = shear();
    if (decision.changed) {
      std::copy(decision.projected_shear_m.begin(), decision.projected_shear_m.end(), u);
      ledger()[ArkodeLayout::kSlip] += decision.released_j;
    }
    adopt_branches();
    copy_state(y_data.data(), size(), cache_y);  // res is f at (t, y')
    cache_y_version = 0;
    cache_t = t;
    cache_valid = true;
    cache_free = false;
    cache_under_modes = true;
    const bool rolled = rolling && project_rolling();
    const bool signs = update_velocity_signs();
    if (after_a_step && (event || decision.changed || decision.switched || rolled || signs)) {
      ++own.restarts;
      reset(t, event ? "ERKStepReset (at an event)" : "ERKStepReset (after a switch of the branches)");
    }
  }

  // The rolling branches frozen over the next step (ForceRequest::rolling_mode): those the committed state
  // decides, from r, a free evaluation there (the projection puts a yielded spring on its limit, where it
  // stays yielded, and leaves an elastic one as it is, so they hold for the projected state too). Returns
  // whether any changed.
  bool freeze_rolling_modes(const ForceResult& r) {
    if (!rolling) return false;
    const bool changed = r.rolling_yielded != rolling_mode;
    rolling_mode = r.rolling_yielded;
    cache_under_modes = cache_free;  // a free evaluation holds for the branches it decided
    return changed;
  }

  // Scenes with rolling resistance, after the decision: the rolling part's projection (part_rolling.hpp: a
  // yielded spring onto its limit, apart: 0) from a free evaluation at the committed state, whose rolling
  // branches are then frozen over the next step (the rolling part's own branch; the decision's hooks do not
  // carry it). Returns whether theta_r or a rolling branch changed (the caller resets ARKODE).
  bool project_rolling() {
    const ForceResult& r = evaluate(t, y_data.data(), true, nullptr, nullptr, true);
    double* theta = rolling_angle();
    double rolled = 0.0;
    bool changed = false;
    for (std::size_t j = 0; j < k; ++j) {
      const double kr = ws.model.rolling_slot[j].stiffness_n_m;
      const double theta_new = projected_rolling(r.rolling_yielded[j] == 0, r.rolling_spring_n_m[j], theta[j],
                                                 kr, kr > 0.0 && r.phase[j] != ContactPhase::apart);
      if (theta_new == theta[j]) continue;
      rolled += 0.5 * kr * (theta[j] * theta[j] - theta_new * theta_new);
      theta[j] = theta_new;
      changed = true;
    }
    const bool switched = freeze_rolling_modes(r);
    if (changed) {
      ledger()[ArkodeLayout::kRolling] += rolled;
      cache_valid = false;
    }
    return changed || switched;
  }

  // The margins (kMarginsPerSlot per slot) of the groups event_heads at (time, Y) under the branches the
  // step ran on, into out. With a live boundary they are those the pass's decision sees at that time: a
  // pair across a periodic direction with B's nearest image (pair_image()), a moving wall or side where
  // it stands at that time, moved linearly from the step's start at the rates held over the step.
  void margins_at(double time, const double* Y, std::vector<double>& out) {
    out.resize(kMarginsPerSlot * k);
    const double* separation = event_separation_accelerations(time, Y);
    evaluate_margins(scene, StateView{Y, Y + 3 * n, n}, list, branch.data(), Y + layout().shear(),
                     event_heads, boundary_at(time), margin_ws, out.data(), separation);
  }

  // The rolling part's switches (arkode.events = all, scenes with rolling resistance): the yield of an
  // elastic rolling spring and its return to elastic (part_rolling.hpp, rolling_margin()), located with the
  // contacts' switches. Candidates are the slots in contact whose frozen rolling branch (rolling_mode) held
  // at the start of the step (margin > 0) and which the end state decides otherwise; each margin is scaled
  // by its value at the start. Their margins come from a pass of their own (rolling_pass()), so the
  // adapter's cached evaluation is left as it is.
  ForceWorkspace rolling_ws;
  ForceResult rolling_res;
  std::vector<std::uint32_t> rolling_candidates;
  std::vector<double> rolling_scales;
  std::uint32_t rolling_first = 0;  // the candidate of the smallest scaled margin at the last rolling_g()
  bool locates_rolling() const {
    return rolling && choice.events == EventMode::all && rolling_mode.size() == k;
  }
  // A pass at (time, Y) under the step's branches, its rolling branches frozen (rolling_mode) or, free, as
  // the state decides them; with the normal forces and the rolling spring moments.
  const ForceResult& rolling_pass(double time, const double* Y, bool free) {
    ForceRequest req = branch_request(time, Y, !free);
    req.record_normal_force = true;
    req.record_shear_force = true;
    evaluate_forces(scene, StateView{Y, Y + 3 * n, n}, list, req, rolling_ws, rolling_res);
    ++own.force_evaluations;
    return rolling_res;
  }
  // The margin of slot j's frozen rolling branch at Y, from a pass r at Y.
  double rolling_margin_of(const ForceResult& r, const double* Y, std::size_t j) const {
    const RollingSlot& rs = rolling_ws.model.rolling_slot[j];
    const ContactKey& key = list.slots[j].key;
    const double* omega = Y + 3 * n + 2;
    const double w_r = key.is_wall() ? omega[3 * key.body_a] : omega[3 * key.body_a] - omega[3 * key.body_b];
    return rolling_margin(rolling_mode[j] != 0, -rs.stiffness_n_m * Y[layout().rolling_angle() + j],
                          rs.limit_m * std::max(r.normal_force_n[j], 0.0), w_r);
  }
  // After a step: the candidates (above). A rolling branch that the end state decides otherwise but that
  // did not hold at the start switches at the end of the step, unlocated.
  void collect_rolling_candidates() {
    rolling_candidates.clear();
    rolling_scales.clear();
    if (!locates_rolling() || k == 0) return;
    const ForceResult& end = rolling_pass(t, y_data.data(), true);
    for (std::size_t j = 0; j < k; ++j)
      if (end.rolling_yielded[j] != rolling_mode[j] && (branch[j] & kBranchContact) != 0 &&
          (decision.next[j] & kBranchContact) != 0)
        rolling_candidates.push_back(static_cast<std::uint32_t>(j));
    if (rolling_candidates.empty()) return;
    const ForceResult& start = rolling_pass(t_prev, y_prev.data(), false);
    std::size_t kept = 0;
    for (const std::uint32_t j : rolling_candidates) {
      const double m0 = rolling_margin_of(start, y_prev.data(), j);
      if (!(m0 > 0.0)) continue;
      rolling_candidates[kept++] = j;
      rolling_scales.push_back(m0);
    }
    if (kept < rolling_candidates.size()) ++own.unlocated;
    rolling_candidates.resize(kept);
  }
  // min over the candidates of m_j(time) / m_j(t0) at (time, Y); 1 without candidates.
  double rolling_g(double time, const double* Y) {
    if (rolling_candidates.empty()) return 1.0;
    const ForceResult& r = rolling_pass(time, Y, false);
    double g = 1.0;
    for (std::size_t i = 0; i < rolling_candidates.size(); ++i) {
      const double gi = rolling_margin_of(r, Y, rolling_candidates[i]) / rolling_scales[i];
      if (gi < g || i == 0) rolling_first = rolling_candidates[i];
      g = std::min(g, gi);
    }
    return g;
  }

  // Events (arkode_events.hpp): the switches that held at the start of the step (held) and have crossed at
  // its end (the decision's crossed). If there are any, the step is cut at the first crossing: y and t go
  // there on ARKODE's dense output and the decision is made again there. Returns whether it was cut.
  bool locate_event() {
    event_heads.clear();
    bool any = false;
    for (std::size_t j = 0; j < k; ++j) {
      if ((held[j] & decision.crossed[j]) == 0) continue;
      any = true;
      const std::uint32_t head = static_cast<std::uint32_t>(j - list.slots[j].key.slot);
      if (event_heads.empty() || event_heads.back() != head) event_heads.push_back(head);
    }
    // Local damping's switches (arkode.events = all): the DOFs whose frozen sign s_c has its margin
    // s_c v_c <= 0 at the step's end, scaled by s_c v_c at its start (or, where v_c was exactly 0 there,
    // by -s_c v_c at its end, as a contact that has just stuck).
    sign_candidates.clear();
    sign_scales.clear();
    if (locates_velocity_signs() && velocity_sign.size() == 3 * n) {
      const double* v0 = y_prev.data() + 3 * n;
      const double* v1 = velocity();
      for (std::size_t c = 0; c < 3 * n; ++c) {
        const double s_c = velocity_sign[c];
        if (s_c == 0.0 || !(s_c * v1[c] <= 0.0)) continue;
        const double scale = s_c * v0[c] > 0.0 ? s_c * v0[c] : -s_c * v1[c];
        if (!(scale > 0.0)) continue;
        sign_candidates.push_back(static_cast<std::uint32_t>(c));
        sign_scales.push_back(scale);
      }
    }
    collect_rolling_candidates();
    if (!any && sign_candidates.empty() && rolling_candidates.empty()) return false;
    if (any) {
      margins_at(t_prev, y_prev.data(), margins_start);
      margins_at(t, y_data.data(), margins_now);
    }
    // g = min over the candidate switches of m / m(t0) (arkode_events.hpp). A switch held although its
    // margin at t0 is not > 0 (a contact that has just stuck, just_stuck() of contact_branch.hpp: 0 there,
    // > 0 right after) is scaled by its margin at t1 instead, as if it started at +0.
    margins_end = margins_now;
    const auto scale_of = [&](std::size_t at) {
      const double m0 = margins_start[at];
      return m0 > 0.0 ? m0 : -margins_end[at];
    };
    std::vector<double>& interpolated = margins_scratch;
    const auto g_of = [&](const std::vector<double>& m, const double* Y) {
      double g = 1.0;
      for (std::size_t i = 0; i < sign_candidates.size(); ++i) {
        const std::uint32_t c = sign_candidates[i];
        g = std::min(g, velocity_sign[c] * Y[3 * n + c] / sign_scales[i]);
      }
      for (const std::uint32_t head : event_heads)
        for (std::size_t j = head; j < head + list.slots[head].slot_count; ++j) {
          const std::uint8_t candidates = held[j] & decision.crossed[j];
          for (int i = 0; i < kMarginsPerSlot; ++i) {
            const std::size_t at = kMarginsPerSlot * j + static_cast<std::size_t>(i);
            const double scale = scale_of(at);
            if ((candidates & (1 << i)) != 0 && scale > 0.0) g = std::min(g, m[at] / scale);
          }
        }
      return g;
    };
    const double g1 = std::min(g_of(margins_now, y_data.data()), rolling_g(t, y_data.data()));
    if (!(g1 <= 0.0)) return false;  // crossed by the pass's arithmetic only within round-off: no event
    // The bracket to the resolution of t: a contact switched off a time e after its root, where the
    // dashpot still pushes (cn delta_dot), misses an impulse cn delta_dot e, so a bracket of 1e-10 of a
    // step limited the damped impact's restitution to 1e-11 (measured).
    const double tol = 16.0 * std::numeric_limits<double>::epsilon() * (std::abs(t) + (t - t_prev));
    double g_end = g1;
    // With retake_to_events: a retake that lands past the crossing (in its more accurate state) searches
    // again on its own dense output, whose error near the step's end is far smaller, and retakes to that.
    for (int pass = 0;; ++pass) {
      const EventSearch found = first_crossing(
          t_prev, t, g_end,
          [&](double time) {
            interpolate(time);
            if (any) margins_at(time, y_data.data(), interpolated);
            return std::min(g_of(interpolated, y_data.data()), rolling_g(time, y_data.data()));
          },
          tol);
      own.event_evaluations += found.evaluations;
      if (!retake_to_events || !(found.t_s - t_prev > 1e-9 * (t - t_prev))) {
        interpolate(found.t_s);
        if (retake_to_events) {  // kept: the dense output's first 1e-9 of the step, not the step
          kept_step = {};
          kept_step.add(found.t_s - t_prev, table_order);
        }
        t = found.t_s;
        break;
      }
      const double before = t;
      retake_to(found.t_s);
      if (any) margins_at(t, y_data.data(), interpolated);
      g_end = std::min(g_of(interpolated, y_data.data()), rolling_g(t, y_data.data()));
      if (g_end > 0.0 || pass == 2 || before - t <= 1e3 * tol) break;
    }
    evaluate_decided(t, y_data.data(), false);
    // An event that switches: a retake that landed short of the crossing switches nothing (the next step
    // finds the crossing just after, where it counts).
    if (chatter_until.size() != k) reset_chatter();
    const bool sign_switch = !sign_candidates.empty();  // local damping's (last_event names slots only)
    if (sign_switch) ++own.events;
    bool counted = false;
    const double window = std::max(kChatterWindow * choice.dt_s, 1e3 * tol);
    for (std::size_t j = 0; j < k; ++j) {
      const auto bits = static_cast<std::uint8_t>(held[j] & decision.crossed[j]);
      if (bits == 0) continue;
      if (!counted) {
        last_event = ArkodeEvent{t, static_cast<std::uint32_t>(j), bits};
        if (!sign_switch) ++own.events;
        counted = true;
      }
      const auto recurring = static_cast<std::uint8_t>(bits & last_event_bits[j] & ~kSwitchContact);
      if (t - last_event_t[j] <= window && recurring != 0) {
        if (t >= chatter_until[j]) {  // a new sequence: the kinds of an expired one no longer count
          ++chattering;
          chatter_bits[j] = 0;
        }
        chatter_bits[j] |= recurring;
        chatter_until[j] = t + choice.dt_s;
      }
      last_event_t[j] = t;
      last_event_bits[j] = bits;
    }
    // A rolling switch alone (one that a retake landed short of switches nothing, as above).
    if (!counted && !sign_switch && !rolling_candidates.empty() && rolling_g(t, y_data.data()) <= 0.0) {
      last_event = ArkodeEvent{t, rolling_first, kSwitchRolling};
      ++own.events;
    }
    return true;
  }

  // Contact list rebuild and ERKStepResize (arkode_stepper.hpp, 2).
  void rebuild_if_needed(bool force) {
    const StateView view{position(), velocity(), n};
    const bool threaded = loop_threaded(choice.paths.threaded, n, kMinParallelBodies);
    if (!force && !list.needs_rebuild(scene, view, threaded)) return;
    const Domain& box = boundary.state().box;
    bool wrapped = false;
    if (box.any_periodic()) {
      if (boundary.moves()) {
        try {
          check_periodic_cell(scene, box, list.skin_m + list.boundary_allowance_m);
        } catch (const std::invalid_argument& e) {
          throw BlowUp(
              std::string(e.what()) + " (the cell has deformed to this by t = " + std::to_string(t) + " s)",
              step, 0);
        }
      }
      wrapped = wrap_into_cell(box, position(), n);
    }
    list.build_threads = threaded ? omp_get_max_threads() : 1;
    const std::vector<ContactSlot> old_slots = list.slots;
    std::vector<std::int64_t> previous;
    list.build(scene, view, previous, live ? &box : nullptr);
    boundary.mark_build();
    const std::size_t k_new = list.slots.size();
    const ArkodeLayout from = layout(), to = from.with_slots(k_new);
    std::vector<double> fresh(to.size(), 0.0);
    std::copy(y_data.begin(), y_data.begin() + static_cast<std::ptrdiff_t>(6 * n), fresh.begin());
    std::vector<char> kept(k, 0);
    std::vector<std::uint8_t> fresh_branch(k_new, 0);  // a new slot starts apart
    if (rolling && rolling_mode.size() == k) remap_slots(rolling_mode, previous, std::uint8_t{0});
    // The chatter guard follows its slots (a new slot has none).
    if (choice.events != EventMode::none && chatter_until.size() == k) {
      const double never = -std::numeric_limits<double>::infinity();
      remap_slots(last_event_t, previous, never);
      remap_slots(chatter_until, previous, never);
      remap_slots(chatter_bits, previous, std::uint8_t{0});
      remap_slots(last_event_bits, previous, std::uint8_t{0});
    }
    for (std::size_t j = 0; j < k_new; ++j)
      if (previous[j] >= 0) {
        const auto i = static_cast<std::size_t>(previous[j]);
        fresh[to.shear() + j] = y_data[from.shear() + i];
        if (rolling) fresh[to.rolling_angle() + j] = y_data[from.rolling_angle() + i];
        fresh_branch[j] = branch[i];
        kept[i] = 1;
      }
    // A dropped slot is apart, so projected to 0 already; book anything left all the same.
    double released = 0.0, rolled = 0.0;
    for (std::size_t i = 0; i < k; ++i) {
      if (kept[i]) continue;
      const PairProperties& pair = pair_properties(ws.model, old_slots[i].key);
      released +=
          shear_spring_energy(pair.shear_stiffness_n_m, y_data[from.shear() + i]);  // classic walls: 0
      if (rolling)
        rolled += rolling_spring_energy(rolling_slot_of(scene, pair, old_slots[i]).stiffness_n_m,
                                        y_data[from.rolling_angle() + i]);
    }
    for (std::size_t c = 0; c < from.quadratures(); ++c) fresh[to.ledger() + c] = y_data[from.ledger() + c];
    fresh[to.ledger() + ArkodeLayout::kSlip] += released;
    if (rolling) fresh[to.ledger() + ArkodeLayout::kRolling] += rolled;
    y_data.swap(fresh);
    branch.swap(fresh_branch);
    k = k_new;
    N_VDestroy(y);
    wrap_state(" for the resized state");
    cache_valid = false;
    unit_weights_of = nullptr;  // ERKStepResize clones a new error-weight vector
    check(ERKStepResize(mem, y, 1.0, t, nullptr, nullptr), "ERKStepResize (after a contact list rebuild)");
    settle_arkode_vectors();
    // A wrapped state jumped by whole periods: ERKStepResize alone left the ledger closing 10 times worse
    // (measured on the periodic gas of tests/test_boundaries.cpp; some of ARKODE's stored step data seems to
    // outlive the resize), a reset at the same (t, y) restores it.
    if (wrapped) reset(t, "ERKStepReset (after wrapping centres into the periodic cell)");
    ++own.resizes;
    hold_switches();
  }

  // Events: the switches that hold at the current state under the current branches (their margins are
  // > 0), which the next step may locate; after a rebuild or a restore (a decision sets them otherwise).
  void hold_switches() {
    if (choice.events == EventMode::none) return;
    event_heads.clear();
    for (std::size_t j = 0; j < k; j += list.slots[j].slot_count)
      event_heads.push_back(static_cast<std::uint32_t>(j));
    margins_at(t, y_data.data(), margins_now);
    held.assign(k, 0);
    const std::uint8_t located = event_switches();
    const bool guarded = chatter_until.size() == k;
    for (std::size_t j = 0; j < k; ++j) {
      const double* m = margins_now.data() + kMarginsPerSlot * j;
      held[j] = margins_held(LawMargins<double>{m[0], m[1], m[2]}) & located;
      if (guarded && t < chatter_until[j]) held[j] &= static_cast<std::uint8_t>(~chatter_bits[j]);
    }
  }

  void after_accepted_step() {
    if (!all_finite(y_data.data(), y_data.size())) {
      std::ostringstream s;
      s << "the state is not finite (NaN or inf) at t = " << t << " s";
      throw BlowUp(s.str(), step, 0);
    }
    if (!fused_projection) decide_after_step();  // fused: done in process_step()
    // The boundary: the sides to where they are at t, and the rates of the next step from the forces
    // there (arkode_stepper.hpp: the boundary is handled per step). ARKODE's stored f(t_n, y_n) is of the
    // old rates if they changed, so it is reset at the same (t, y).
    if (boundary.moves()) {
      boundary.advance(t - boundary_t0);
      boundary_t0 = t;
      const std::array<double, 4> before = boundary.state().rate_m_s;
      boundary.set_rates(evaluate(t, y_data.data(), true).boundary);
      if (boundary.state().rate_m_s != before) {
        cache_valid = false;
        ++own.restarts;
        reset(t, "ERKStepReset (the boundary's rates changed)");
      }
    }
    rebuild_if_needed(boundary.moves() &&
                      boundary.travel_since_build_m() > list.boundary_allowance_m * (1.0 - 1e-12));
    if (choice.adaptive) limit_step_to_skin();
  }

  // The contact list is only checked between steps, so no body may move more than a quarter of the
  // skin within one step, or a contact could be stepped over; adaptive steps are capped accordingly.
  void limit_step_to_skin() {
    double speed = 0.0;
    const double* v = velocity();
    for (std::size_t i = 0; i < n; ++i)
      speed = std::max(speed, std::hypot(v[3 * i], v[3 * i + 1]) +
                                  std::abs(v[3 * i + 2]) * scene.bodies[i].bounding_radius_m);
    double h_max = speed > 0.0 ? 0.25 * list.skin_m / speed : 0.0;
    if (choice.max_step_s > 0.0) h_max = h_max > 0.0 ? std::min(h_max, choice.max_step_s) : choice.max_step_s;
    check(ERKStepSetMaxStep(mem, h_max), "ERKStepSetMaxStep");
  }

  // A table of order q >= 6 has a dense output of lower order (ERKStep's Hermite interpolant has at most
  // degree 5, and its degrees 4 and 5 take f at states of the lower degrees, so it is O(dt^5) accurate;
  // measured: Verner 8(5)6 placed the damped impact's separation to 3e-14 s at 160 steps, converging at
  // order 4 to 5 only), so the state at an event is not taken from it: the step is retaken from its start
  // to the crossing, which it reaches with the table's own accuracy (ARKODE lands on a stop time). If the
  // crossed switch has not crossed yet in that more accurate state, the next step finds it again just
  // after and retakes again, closer.
  bool retake_to_events = false;
  // ArkodeCounters::step_power_sum and step_length_sum: the step being taken, or its retake (h and
  // h^(q+1) summed over its ERK steps), added to them once the step is kept.
  struct KeptStep {
    double length_s = 0.0, power = 0.0;
    void add(double h, int q) {
      length_s += h;
      power += std::pow(h, q + 1);
    }
  };
  int table_order = 0;
  KeptStep kept_step;
  double last_step_length() const {
    sunrealtype h = 0.0;
    return ERKStepGetLastStep(mem, &h) == ARK_SUCCESS ? std::abs(h) : 0.0;
  }
  void retake_to(double t_event) {
    std::copy(y_prev.begin(), y_prev.end(), y_data.begin());
    t = t_prev;
    reset(t_prev, "ERKStepReset (retaking a step to an event)");
    check(ERKStepSetStopTime(mem, t_event), "ERKStepSetStopTime (retaking a step to an event)");
    const double tol = 16.0 * std::numeric_limits<double>::epsilon() * (std::abs(t_event) + choice.dt_s);
    kept_step = {};  // the step cut here is discarded; its retake is kept
    while (t < t_event - tol) {
      double tret = t;
      const int flag = ERKStepEvolve(mem, t_event, y, &tret, ARK_ONE_STEP);
      settle_arkode_vectors();
      check(flag, "ERKStepEvolve (retaking a step to an event)");
      kept_step.add(last_step_length(), table_order);
      t = tret;
    }
    t = t_event;
    ++own.retakes;
  }

  // ERKStep caps its dense output at degree q - 1, so a first-order table (forward-euler) has a constant
  // one, (y_n + y_n+1) / 2 on the whole step, on which no crossing can be placed: for such tables the event
  // search interpolates y linearly between the step's ends instead (first order, as the table).
  bool constant_dense_output = false;
  std::vector<double> y_step_end;  // the step's end state (constant_dense_output)
  void interpolate(double time) {
    if (!constant_dense_output) {
      check(ERKStepGetDky(mem, time, 0, y), "ERKStepGetDky (an event's search)");
      settle_arkode_vectors();
      return;
    }
    const double w = (time - t_prev) / (step_end_time - t_prev);
    for (std::size_t i = 0; i < y_data.size(); ++i) y_data[i] = y_prev[i] + w * (y_step_end[i] - y_prev[i]);
  }
  double step_end_time = 0.0;  // the end of the step the search is in

  // One accepted step toward t_end; true once t_end is reached.
  bool take_step(double t_end) {
    // Fixed steps without events are whole steps of dt, each one ERKStepEvolve call (ARK_ONE_STEP), so
    // no stop time is set: ARKODE shortens a step that would pass a stop time by round-off, by a factor
    // (1 - 4 u), and hands back its dense output there, which made the bits depend on where runs stop
    // (the output interval). t is then ARKODE's own time, a sum of steps of dt.
    if (!whole_steps()) check(ERKStepSetStopTime(mem, t_end), "ERKStepSetStopTime");
    step_end = std::min(t_end, t + choice.dt_s);
    end_calls = 0;
    end_ydot_reusable = false;
    if (choice.events != EventMode::none) {
      copy_state(y_data.data(), size(), y_prev);
      t_prev = t;
    }
    double tret = t;
    const int flag = ERKStepEvolve(mem, t_end, y, &tret, ARK_ONE_STEP);
    settle_arkode_vectors();  // the adapter may read and write y's data from here on (arkode_vector_ops.hpp)
    check(flag, "ERKStepEvolve");
    kept_step = {};
    kept_step.add(last_step_length(), table_order);
    t = tret;
    const double end_tol = 1e3 * std::numeric_limits<double>::epsilon() * (std::abs(t_end) + choice.dt_s);
    if (t >= t_end - end_tol && !whole_steps()) t = t_end;
    step_end_time = t;
    if (constant_dense_output && choice.events != EventMode::none)
      copy_state(y_data.data(), size(), y_step_end);
    after_accepted_step();  // an event may cut the step short
    own.step_power_sum += kept_step.power;
    own.step_length_sum += kept_step.length_s;
    return t >= t_end - end_tol;
  }

  // A fresh ERKStep memory at (t0, y) with the run's options (constructor and restore).
  void create_memory(double t0) {
    if (mem) ERKStepFree(&mem);
    mem = ERKStepCreate(&Impl::rhs_callback, t0, y, ctx);
    unit_weights_of = nullptr;
    settle_arkode_vectors();
    if (!mem) throw std::runtime_error("ARKODE: ERKStepCreate failed (out of memory?)");
    check(ERKStepSetErrHandlerFn(mem, &Impl::error_callback, this), "ERKStepSetErrHandlerFn");
    check(ERKStepSetUserData(mem, this), "ERKStepSetUserData");
    if (!choice.adaptive) check(ERKStepSetFixedStep(mem, choice.dt_s), "ERKStepSetFixedStep");
    ButcherTablePtr table = fsal_safe(make_butcher_table(choice.table));
    if (!table) throw std::invalid_argument("arkode.table = '" + choice.table + "' could not be built");
    check(ERKStepSetTable(mem, table.get()), "ERKStepSetTable");
    constant_dense_output = table->q <= 1;
    retake_to_events = table->q >= 6;
    // A table that retakes its steps to the events reads its dense output only to bracket the crossing
    // (the retake gives the state there), so the cubic Hermite interpolant does: it is built from y and f
    // at the step's ends, where ARKODE's default of degree 5 (q - 1 capped at 5) evaluates f at two more
    // states of lower degree on every call, about half of such a run's RHS evaluations.
    if (retake_to_events && choice.events != EventMode::none)
      check(ERKStepSetInterpolantDegree(mem, 3), "ERKStepSetInterpolantDegree");
    table_order = table->q;
    int at_end = 0;
    for (int i = 1; i < table->stages; ++i) at_end += table->c[i] == 1.0 ? 1 : 0;
    end_calls_expected = at_end;
    // Not with rolling resistance: its projection needs an evaluation of its own after the decision
    // (project_rolling()); not with local damping: its signs are decided after the step and f_n must
    // carry the new ones (decide_after_step()).
    fused_projection = whole_steps() && choice.decision_in_pass && !rolling && !local_damping &&
                       table->c[table->stages - 1] == 1.0;
    if (fused_projection) {
      check(ERKStepSetPostprocessStepFn(mem, &Impl::process_step_callback), "ERKStepSetPostprocessStepFn");
      check(ERKStepSetUserData(mem, this), "ERKStepSetUserData");  // also the postprocessing's data
      // Whole steps use no dense output (no stop times, no roots: take_step()), and ARKODE has no
      // "none": a first-degree Lagrange interpolant keeps two copies of y where Hermite keeps four of y, f.
      check(ERKStepSetInterpolantType(mem, ARK_INTERP_LAGRANGE), "ERKStepSetInterpolantType");
      check(ERKStepSetInterpolantDegree(mem, 1), "ERKStepSetInterpolantDegree");
    }
    // Fixed steps have no error test, but arkEvolve still forms N_VWrmsNorm(y_n, ewt) after every step
    // (its "too much accuracy" check, ignored for fixed steps). Without tolerances ARKODE 6.4 sets every
    // weight to the smallest normal double, so each product y_i w_i is subnormal: on the Intel Xeon of
    // this project's machines each such multiply takes a microcode assist, and the ignored norm cost
    // 2.1 s of a 2000-step bench run at N = 1e4 (4.1e7 elements, 2.9e7 subnormal; measured with a
    // temporary counter). Unit weights make the same ignored norm an ordinary pass; nothing else reads
    // them in fixed steps, so the steps are the same bits.
    if (!choice.adaptive) check(ERKStepWFtolerances(mem, &Impl::unit_weights), "ERKStepWFtolerances");
    if (choice.adaptive) {
      check(ERKStepSStolerances(mem, choice.rtol, choice.atol), "ERKStepSStolerances");
      if (choice.max_step_s > 0.0) check(ERKStepSetMaxStep(mem, choice.max_step_s), "ERKStepSetMaxStep");
    }
    check(ERKStepSetMaxNumSteps(mem, 1000000000L), "ERKStepSetMaxNumSteps");
    // Without events the RHS jumps at contact onset (the normal dashpot, cn delta_dot), and the error
    // test keeps failing until h * jump falls below the tolerance: a reduction of h by several decades
    // within one step. ARKODE's default of 7 failures per step is too few: the 50-disc packing of
    // tests/test_arkode.cpp (rtol 1e-8) stopped with ARK_ERR_FAILURE at t = 0.175 s; 20 sufficed there
    // over 0.3 s, and 30 leaves a margin (a failure costs one attempt, it changes no accepted step).
    check(ERKStepSetMaxErrTestFails(mem, 30), "ERKStepSetMaxErrTestFails");
    if (choice.adaptive) limit_step_to_skin();
  }

  void compute_row() {
    const ForceResult& r = evaluate(t, y_data.data(), true);
    const double* v = velocity();
    double kinetic = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Body& b = scene.bodies[i];
      if (b.fixed) continue;
      if (b.partly_guided()) {  // the free DOFs only (guided_body.hpp)
        const double mass[3] = {b.mass_kg, b.mass_kg, b.inertia_kg_m2};
        for (int dof = kDofX; dof <= kDofRotation; ++dof)
          if (!b.guided(dof)) kinetic += 0.5 * mass[dof] * v[3 * i + dof] * v[3 * i + dof];
        continue;
      }
      kinetic += 0.5 * b.mass_kg * (v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1]) +
                 0.5 * b.inertia_kg_m2 * v[3 * i + 2] * v[3 * i + 2];
    }
    row.step = step;
    row.time_s = whole_steps() ? static_cast<double>(step) * choice.dt_s : t;  // t: a sum of steps of dt
    row.kinetic_j = kinetic;
    row.potential_j = potential_energy(scene, StateView{position(), velocity(), n});
    row.spring_j = r.spring_energy_j;
    row.damping_j = ledger()[ArkodeLayout::kDamping];
    row.slip_j = ledger()[ArkodeLayout::kSlip];
    row.external_work_j = ledger()[ArkodeLayout::kExternal];
    row.rolling_j = rolling ? ledger()[ArkodeLayout::kRolling] : 0.0;
    row.local_damping_j = local_damping ? ledger()[layout().local_damping_quadrature()] : 0.0;
    row.energy_error_j = row.total_j() - total0;
    row.contacts = r.active_contacts;
    row.max_overlap_ratio = r.max_overlap_ratio;
    row.max_overlap_body = r.max_overlap_body;
    fill_monitors(scene, r.generalized_force, v, row);
    check_row(row, scene);
  }

  // Runs f for ARKODE: an exception becomes callback_error ("the <what> threw: ...") and the return -1.
  template <typename F>
  static int guarded(void* user, const char* what, F&& f) {
    auto* self = static_cast<Impl*>(user);
    try {
      f(*self);
      return 0;
    } catch (const std::exception& e) {
      self->callback_error = std::string("the ") + what + " threw: " + e.what();
    } catch (...) {
      self->callback_error = std::string("the ") + what + " threw an unknown exception";
    }
    return -1;
  }
  static int rhs_callback(sunrealtype time, N_Vector yv, N_Vector ydot, void* user) {
    return guarded(user, "right-hand side", [&](Impl& self) {
      if (self.end_derivative_applies(time, yv)) {
        arkode_book::copy(self.end_ydot, ydot);
        self.end_ydot_reusable = false;
        ++self.reused_end_derivatives;
        return;
      }
      double* D = arkode_book::overwrite(ydot);  // written below, not by a vector operation
      if (self.rhs(time, arkode_book::read(yv), D)) {
        self.end_ydot = ydot;
        self.end_ydot_version = arkode_book::version(ydot);
      }
    });
  }
  static int process_step_callback(sunrealtype time, N_Vector yv, void* user) {
    return guarded(user, "step postprocessing", [&](Impl& self) {
      settle_arkode_vectors();  // y_n+1 is written below
      self.process_step(time, yv);
    });
  }
  // ARKODE calls it after every step; the weights are written once per error-weight vector (ARKODE writes
  // that vector only here; a new memory or an ERKStepResize clones a new one and resets unit_weights_of).
  static int unit_weights(N_Vector, N_Vector ewt, void* user) {
    auto* self = static_cast<Impl*>(user);
    if (self->unit_weights_of == ewt && self->unit_weights_length == N_VGetLength(ewt)) return 0;
    N_VConst(1.0, ewt);
    self->unit_weights_of = ewt;
    self->unit_weights_length = N_VGetLength(ewt);
    return 0;
  }
  static void error_callback(int code, const char* module, const char* function, char* msg, void* user) {
    auto* self = static_cast<Impl*>(user);
    if (code == ARK_WARNING) return;
    self->arkode_message =
        std::string(module ? module : "") + "::" + (function ? function : "") + ": " + (msg ? msg : "");
  }
};

ArkodeStepper::ArkodeStepper(const Scene& scene, const BodyStateArray& initial, const StepperChoice& choice)
    : impl_(std::make_unique<Impl>(scene, choice)) {
  check_arkode_choice(choice);
  Impl& s = *impl_;
  arkode_book::Scope scope(s.book);
  arkode_book::thread_split().threaded = choice.paths.threaded;
  s.n = initial.body_count;
  s.rolling = scene.pair_table().any_rolling();
  s.local_alpha = local_damping_of_bodies(scene);
  s.local_damping = !s.local_alpha.empty();
  if (scene.bodies.size() != s.n)
    throw std::invalid_argument("ARKODE: the state and the scene disagree on the body count");
  s.list.skin_m = choice.skin_m > 0.0 ? choice.skin_m : default_skin(scene);
  s.list.disc_rotation_counts = true;  // see ContactList::disc_rotation_counts
  s.boundary = BoundaryMotion(scene);
  s.live = has_live_boundary(scene);
  if (s.boundary.moves()) s.list.boundary_allowance_m = 0.5 * s.list.skin_m;
  check_periodic_cell(scene, scene.domain, s.list.skin_m + s.list.boundary_allowance_m);
  BodyStateArray start = initial;
  wrap_into_cell(scene.domain, start.position(), s.n);
  std::vector<std::int64_t> previous;
  s.list.build(scene, start.view(), previous, s.live ? &scene.domain : nullptr);
  s.boundary.mark_build();
  s.k = s.list.slots.size();
  s.y_data.assign(s.size(), 0.0);
  std::copy(start.data.begin(), start.data.begin() + static_cast<std::ptrdiff_t>(6 * s.n), s.y_data.begin());
  impose_prescribed_rates(scene, s.velocity());

  if (SUNContext_Create(nullptr, &s.ctx) != 0) throw std::runtime_error("ARKODE: SUNContext_Create failed");
  s.wrap_state("");
  s.branch.assign(s.k, 0);  // every slot apart, then the natural branches of the initial state
  s.decide_after_step(false);
  s.hold_switches();
  s.create_memory(0.0);
  if (s.boundary.moves()) s.boundary.set_rates(s.evaluate(0.0, s.y_data.data(), true).boundary);
  s.cache_valid = false;

  s.compute_row();
  s.freeze_rolling_modes(s.res);  // compute_row's evaluation decided them (no modes yet)
  s.total0 = s.row.total_j();
  s.row.energy_error_j = 0.0;
}

ArkodeStepper::~ArkodeStepper() = default;

void ArkodeStepper::advance_to(std::uint64_t target) {
  Impl& s = *impl_;
  arkode_book::Scope scope(s.book);
  if (target <= s.step) return;
  const double t_end = static_cast<double>(target) * s.choice.dt_s;
  // Guard against a stepper that stalls (e.g. an unstable table chattering across contact roots):
  // more than a million attempts per requested dt is reported as a blow-up, not waited for.
  const std::uint64_t budget = 1000000ull * (target - s.step) + 1000000ull;
  std::uint64_t attempts = 0;
  while (!s.take_step(t_end)) {
    if (++attempts > budget) {
      std::ostringstream msg;
      msg << "ARKODE made no progress: " << attempts << " step attempts without reaching t = " << t_end
          << " s (now t = " << s.t << " s); the table is unstable at this dt or events chatter";
      throw BlowUp(msg.str(), s.step, 0);
    }
  }
  s.step = target;
  s.compute_row();
}

void ArkodeStepper::material_changed() {
  Impl& s = *impl_;
  arkode_book::Scope scope(s.book);
  std::vector<double> alpha = local_damping_of_bodies(s.scene);
  if (alpha.empty() != s.local_alpha.empty())
    throw std::invalid_argument(
        "ARKODE: a change of the materials between steps turned local damping on or off, which changes the "
        "state's layout (its D_l quadrature); the materials may change its value only");
  s.local_alpha = std::move(alpha);
  s.cache_valid = false;
  s.fused_valid = false;
  s.end_ydot_reusable = false;
  // The branches of the old materials do not hold for the new ones (a contact that slid on a zero cap has
  // u_s = 0, under a new cap > 0 it sticks): the natural branches of the state, decided as at construction
  // from "apart" (a spring beyond a smaller cap is projected onto it, and the release booked as slip).
  s.branch.assign(s.k, 0);
  s.decide_after_step(false);
  s.update_velocity_signs();
  s.hold_switches();
  s.reset(s.t, "ERKStepReset (after a change of the materials)");
}

std::uint64_t ArkodeStepper::step() const { return impl_->step; }
LedgerRow ArkodeStepper::row() const { return impl_->row; }

BodyStateArray ArkodeStepper::synchronized_state() const {
  BodyStateArray out;
  out.resize(impl_->n);
  std::copy(impl_->y_data.begin(), impl_->y_data.begin() + static_cast<std::ptrdiff_t>(6 * impl_->n),
            out.data.begin());
  return out;
}

std::vector<ContactRecord> ArkodeStepper::contacts() {
  const Impl& s = *impl_;
  ForceRequest req;
  req.paths = s.choice.paths;
  req.form = ShearForm::rate;
  req.shear_displacement_m = s.k ? s.y_data.data() + s.layout().shear() : nullptr;
  if (s.rolling) req.rolling_angle_rad = s.k ? s.y_data.data() + s.layout().rolling_angle() : nullptr;
  req.branch = s.k ? s.branch.data() : nullptr;
  req.load_scale = s.load_scale(s.t);
  req.record_contacts = true;
  req.boundary = &s.boundary.state();
  ForceWorkspace ws;
  ForceResult r;
  evaluate_forces(s.scene, StateView{s.y_data.data(), s.y_data.data() + 3 * s.n, s.n}, s.list, req, ws, r);
  return r.contacts;
}

BoundaryState ArkodeStepper::boundary_state() const {
  return impl_->boundary.at(impl_->t - impl_->boundary_t0);
}

BoundarySums ArkodeStepper::boundary_sums() {
  const Impl& s = *impl_;
  const BoundaryState now = boundary_state();
  ForceRequest req;
  req.paths = s.choice.paths;
  req.form = ShearForm::rate;
  req.shear_displacement_m = s.k ? s.y_data.data() + 6 * s.n : nullptr;
  req.load_scale = s.load_scale(s.t);
  req.record_normal_force = false;
  req.boundary = &now;
  ForceWorkspace ws;
  ForceResult r;
  evaluate_forces(s.scene, StateView{s.y_data.data(), s.y_data.data() + 3 * s.n, s.n}, s.list, req, ws, r);
  return r.boundary;
}

ArkodeCounters ArkodeStepper::counters() const {
  const Impl& s = *impl_;
  ArkodeCounters c = s.own;
  long value = 0;
  if (ERKStepGetNumSteps(s.mem, &value) == ARK_SUCCESS) c.steps = s.base.steps + value;
  if (ERKStepGetNumStepAttempts(s.mem, &value) == ARK_SUCCESS) c.attempts = s.base.attempts + value;
  if (ERKStepGetNumRhsEvals(s.mem, &value) == ARK_SUCCESS) c.rhs_evaluations = s.base.rhs_evaluations + value;
  if (ERKStepGetNumErrTestFails(s.mem, &value) == ARK_SUCCESS)
    c.error_test_failures = s.base.error_test_failures + value;
  return c;
}

ArkodeCheckpoint ArkodeStepper::checkpoint() const {
  const Impl& s = *impl_;
  ArkodeCheckpoint c;
  c.step = s.step;
  c.t_s = s.t;
  c.dt_s = s.choice.dt_s;
  c.body_count = s.n;
  c.rolling = s.rolling ? 1 : 0;
  c.y = s.y_data;
  c.slots = s.list.slots;
  c.skin_m = s.list.skin_m;
  c.build_count = s.list.build_count;
  c.reference_position = s.list.reference_position();
  c.total0_j = s.total0;
  sunrealtype h = 0.0;
  if (ERKStepGetLastStep(s.mem, &h) == ARK_SUCCESS) c.h_last_s = h;
  if (ERKStepGetCurrentStep(s.mem, &h) == ARK_SUCCESS) c.h_next_s = h;
  c.branch = s.branch;
  c.counters = counters();
  c.row = s.row;
  c.table = s.choice.table;
  c.adaptive = s.choice.adaptive ? 1 : 0;
  c.events = static_cast<std::uint64_t>(s.choice.events);
  c.rtol = s.choice.rtol;
  c.atol = s.choice.atol;
  c.max_step_s = s.choice.max_step_s;
  c.boundary = s.boundary.at(s.t - s.boundary_t0);
  c.boundary_at_build = s.boundary.save().at_build;
  c.last_event_t = s.last_event_t;
  c.chatter_until = s.chatter_until;
  c.chatter_bits = s.chatter_bits;
  c.last_event_bits = s.last_event_bits;
  c.chattering = static_cast<std::uint64_t>(s.chattering);
  return c;
}

std::string arkode_checkpoint_mismatch(const ArkodeCheckpoint& c, const Scene& scene,
                                       const StepperChoice& choice) {
  const std::size_t n = scene.bodies.size();
  const bool rolling = scene.pair_table().any_rolling();
  const bool local = !local_damping_of_bodies(scene).empty();
  std::ostringstream why;
  why.precision(17);
  if (c.body_count != n)
    why << "it holds " << c.body_count << " bodies, the scene " << n;
  else if (c.dt_s != choice.dt_s)
    why << "it was written with dt = " << c.dt_s << " s, this run has dt = " << choice.dt_s << " s";
  else if (c.table != choice.table || (c.adaptive != 0) != choice.adaptive ||
           c.events != static_cast<std::uint64_t>(choice.events) ||
           (choice.adaptive && (c.rtol != choice.rtol || c.atol != choice.atol)) ||
           c.max_step_s != choice.max_step_s)
    why << "it was written with other arkode options (table " << c.table << ", adaptive " << c.adaptive
        << ", events " << (c.events <= 2 ? event_mode_name(static_cast<EventMode>(c.events)) : "?")
        << ", rtol " << c.rtol << ", atol " << c.atol << ", max_step " << c.max_step_s
        << "): give the same [arkode] settings";
  else if ((c.rolling != 0) != rolling)
    why << (rolling ? "it was written without rolling resistance, and this scene has some (a pair's mu_r > 0)"
                    : "it holds rolling-resistance states, and this scene has none (every mu_r is 0)");
  else if (c.y.size() == ArkodeLayout{n, c.slots.size(), rolling, !local}.size())
    why << (local ? "it was written without local damping, and this scene has some (a material's "
                    "local_damping > 0)"
                  : "it holds the local damping's dissipation, and this scene has none (every "
                    "local_damping is 0)");
  else if (c.y.size() != ArkodeLayout{n, c.slots.size(), rolling, local}.size() ||
           c.branch.size() != c.slots.size() || c.reference_position.size() != 3 * n || !(c.skin_m > 0.0) ||
           !std::isfinite(c.t_s) || c.chatter_until.size() != c.last_event_t.size() ||
           c.chatter_bits.size() != c.last_event_t.size() ||
           c.last_event_bits.size() != c.last_event_t.size() ||
           (!c.last_event_t.empty() && c.last_event_t.size() != c.slots.size()))
    why << "its ARKODE state does not fit the scene";
  return why.str();
}

void ArkodeStepper::restore(const ArkodeCheckpoint& c) {
  Impl& s = *impl_;
  arkode_book::Scope scope(s.book);
  const std::string why = arkode_checkpoint_mismatch(c, s.scene, s.choice);
  if (!why.empty()) throw std::invalid_argument(why);
  s.list.restore(c.slots, c.skin_m, c.build_count, c.reference_position);
  s.k = c.slots.size();
  s.y_data = c.y;
  N_VDestroy(s.y);
  s.wrap_state(" for the restored state");
  s.t = c.t_s;
  s.step = c.step;
  s.total0 = c.total0_j;
  s.row = c.row;
  s.branch = c.branch;
  s.reset_chatter();
  if (c.last_event_t.size() == s.k) {  // kept (else, an older checkpoint: the guard starts afresh)
    s.last_event_t = c.last_event_t;
    s.chatter_until = c.chatter_until;
    s.chatter_bits = c.chatter_bits;
    s.last_event_bits = c.last_event_bits;
  }
  s.chattering = static_cast<long>(c.chattering);
  s.cache_valid = false;
  s.own = c.counters;
  s.base = c.counters;
  s.boundary.restore({c.boundary, {}, c.boundary_at_build});
  s.boundary_t0 = c.t_s;
  s.rolling_mode.clear();
  if (s.rolling) s.freeze_rolling_modes(s.evaluate(s.t, s.y_data.data(), true, nullptr, nullptr, true));
  s.velocity_sign.clear();
  s.update_velocity_signs();  // the decision after the step that led here (a function of the state)
  s.hold_switches();
  s.create_memory(c.t_s);
  if (s.choice.adaptive && c.h_next_s > 0.0)
    s.check(ERKStepSetInitStep(s.mem, c.h_next_s), "ERKStepSetInitStep");
}

const ContactList& ArkodeStepper::contact_list() const { return impl_->list; }
ArkodeEvent ArkodeStepper::last_event() const { return impl_->last_event; }

std::string ArkodeStepper::statistics() const {
  const ArkodeCounters c = counters();
  const Impl& s = *impl_;
  std::ostringstream o;
  o << "arkode " << s.choice.table << " (";
  if (s.choice.adaptive)
    o << "adaptive, rtol " << s.choice.rtol << ", atol " << s.choice.atol;
  else
    o << "fixed dt " << s.choice.dt_s << " s";
  o << ", events " << event_mode_name(s.choice.events) << "): steps " << c.steps << ", attempts "
    << c.attempts << ", RHS evaluations " << c.rhs_evaluations << ", error-test failures "
    << c.error_test_failures << ", events located " << c.events << " (margin evaluations "
    << c.event_evaluations << ", retaken steps " << c.retakes << "), unlocated switches " << c.unlocated
    << " (chattering slots " << s.chattering << ")"
    << ", restarts " << c.restarts << ", steps with a switch " << c.switches << ", resizes " << c.resizes
    << ", Coulomb projections " << c.projections << ", decisions again with the slides' acceleration "
    << c.ride_decisions << ", force evaluations " << c.force_evaluations << ", candidate slots " << s.k;
  if (s.fused_projection)
    o << ", decision in the end-state pass (missed " << s.fused_misses << " times), f_n from the end stage "
      << s.reused_end_derivatives << " times";
  if (s.split_evaluations)
    o << ", state split as the force pass after " << s.split_evaluations << " evaluations";
  return o.str();
}

long ArkodeStepper::split_evaluations() const { return impl_->split_evaluations; }

std::unique_ptr<Stepper> make_arkode_stepper(const Scene& scene, const BodyStateArray& initial,
                                             const StepperChoice& choice) {
  return std::make_unique<ArkodeStepper>(scene, initial, choice);
}

}  // namespace dem2d
