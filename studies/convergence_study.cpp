// The convergence study: observed order of accuracy of every integrator on three problems.
//
// Physics and references.
//  (a) Head-on impact of two equal discs (r = 0.1 m, v0 = +-1 m/s, kn = 1e8 N/m, no friction, no
//      tension clipping), docs/verification.md sec. 1: m* = m/2, omega_n = sqrt(kn/m*),
//        e = exp(-pi zeta / sqrt(1 - zeta^2)),   t_c = pi / (omega_n sqrt(1 - zeta^2)),
//      dashpot off (zeta = 0: e = 1) and on (zeta = 0.21545: e = 0.5). Contact starts at
//      t_on = 0.2371 t_c (not on a step boundary); the run ends at 2.382 t_c in free flight (t_c / dt
//      is not whole, build()). Measured:
//      e from the separation velocity, the duration from t_on (exact: free flight) and the time at
//      which the overlap ended, extrapolated back from the free-flight gap (exact for every scheme).
//  (b) Disc (r = 0.05 m) released on a fixed incline, friction angle 20 deg (mu = 0.364), kn = 1e6,
//      ks = kn/3, zeta_n = 0.3, sec. 3: rolling at 25 deg (tan <= 3 mu) with a = (2/3) g sin,
//      sliding at 60 deg with a = g (sin - mu cos). a = (s2 - 2 s1 + s0)/h^2 from the positions at
//      0.1, 0.2, 0.3 s. The springs make the discrete model differ slightly from the rigid closed
//      form, so the order is measured against a reference run (below); the closed-form error of
//      the reference is reported too.
//  (c) 50 discs (r = 10-11.5 mm) on a 5 x 10 grid in a walled box with random velocities of up to
//      0.5 m/s, gravity, friction 30 deg, zeta_n = 0.1, kn = 1e6, ks = 5e5, run for 0.03 s (about
//      46 / omega_contact, dozens of contact onsets and separations). Error: the rms over the discs
//      of |x - x_ref| / r_mean at the end (final_position) and at t = 0.0125 s (early_position).
//      c_packing_undamped: the same packing with zeta_n = 0, with every event located only.
//      On the damped packing the slide -> stick margin -s (v_t - ride) needs the cap's whole rate,
//      mu (kn delta_dot + cn d(delta_dot)/dt): with every event located the stepper takes
//      d(delta_dot)/dt from the bodies' accelerations (part_tangential.hpp), so no switch goes unlocated
//      and every table shows its order; with kn delta_dot alone, 16 to 349 slide -> stick switches went
//      unlocated (doubling with each halving of dt) and held every table near order 1.5.
//  References for (b) and (c): ARKODE_DORMAND_PRINCE_7_4_5 with every event located at a quarter of the
//  smallest dt. Not Verner 8(5)6, the most accurate table on (a): measured on (c) at dt = 3.9e-6 s,
//  classic-rk4+events and Dormand-Prince+events agree to 1.5e-6 r with classic-rk4+events at half
//  that dt, while Verner+events differs by 1.8e-4 r from its own run at half that dt (Fehlberg 13:
//  9e-5 r): those tables converge, but slowly (about order 1). On the sliding incline too, Verner,
//  Fehlberg 13 and seven other tables are up to 28% off the acceleration at coarse dt and
//  approach it at order 0.3-2, while classic-rk4, Dormand-Prince and central difference agree on it
//  to 1e-12 at every dt. Why those tables converge so slowly with Coulomb sliding is not explained.
//
// Cases: central difference (extrapolated and lagged dashpot), every ERK table of SUNDIALS 6.4.1
// and the project's own, with events off and with contact events ('+events'), and on the packing also
// with every switch located ('+all': the normal clip, stick to slip, slip to stick; arkode.events = all);
// dt halving (7 values, --quick: 4).
// Observed order: least-squares slope of log error against log dt over the three finest dt whose
// error is above the round-off floor (1e-11 relative; on the packings 1e-10, ten times the round-off
// level measured there).
//
// Expected (docs/verification.md sec. 1): without events every scheme drops to about order 1-2 on (a)
// with the dashpot (the force jumps at onset) and about 2 without it (the force is continuous,
// its derivative jumps); located events restore the formal order (classic RK4: 4). Central
// difference: 2 with the extrapolated dashpot, 1 with the lagged one when damped. (b) has no
// onset (the disc starts in contact): the formal orders, except where stick-slip transitions and
// the Coulomb projection intervene (sliding). (c) mixes everything: low orders for every scheme without
// events or with contact events only; with every event located, the formal orders except as above.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>

#include "convergence/study_kit.hpp"
#include "study.hpp"
#include "study_figures.hpp"

namespace dem2d::studies {

namespace {

namespace fs = std::filesystem;
using kit::IntegratorCase;

constexpr double kG = 9.81;

enum class Problem {
  impact_undamped,
  impact_damped,
  incline_rolling,
  incline_sliding,
  packing,
  packing_undamped
};
const Problem kProblems[] = {Problem::impact_undamped, Problem::impact_damped, Problem::incline_rolling,
                             Problem::incline_sliding, Problem::packing,       Problem::packing_undamped};
bool is_packing(Problem p) { return p == Problem::packing || p == Problem::packing_undamped; }
// The packing's earlier measure: the positions at 5/12 of the run (t = 0.0125 s), before the first
// unlocated switch (below).
constexpr std::uint64_t kEarlyNumerator = 5, kEarlyDenominator = 12;

std::string problem_name(Problem p) {
  switch (p) {
    case Problem::impact_undamped:
      return "a_impact_undamped";
    case Problem::impact_damped:
      return "a_impact_damped";
    case Problem::incline_rolling:
      return "b_incline_rolling";
    case Problem::incline_sliding:
      return "b_incline_sliding";
    case Problem::packing:
      return "c_packing";
    case Problem::packing_undamped:
      return "c_packing_undamped";
  }
  return "";
}
// The error measures of each problem (the first is the headline one).
std::vector<std::string> metric_names(Problem p) {
  if (p == Problem::impact_undamped || p == Problem::impact_damped) return {"restitution", "duration"};
  if (is_packing(p)) return {"final_position", "early_position"};
  return {"acceleration"};
}

// A problem instance: the scene, its initial state, the time it runs and the base step count.
struct Setup {
  kit::SceneBuilder sb;
  double end_time_s = 0.0;
  std::uint64_t base_steps = 0;  // steps at the coarsest dt
  double restitution = 0.0, duration_s = 0.0, t_on_s = 0.0, radius_m = 0.0, v0 = 0.0, closed_accel = 0.0;
  double measure_h = 0.0, measure_t0 = 0.0;
  Vec2 down;
};

void build(Problem p, Setup& s) {
  Scene& sc = s.sb.scene;
  Material& m = sc.material;
  if (p == Problem::impact_undamped || p == Problem::impact_damped) {
    const double zeta = p == Problem::impact_damped ? 0.21545 : 0.0;
    sc.gravity_m_s2 = {0.0, 0.0};
    sc.domain = {-10.0, 10.0, -10.0, 10.0};
    m.normal_stiffness_n_m = 1e8;
    m.shear_stiffness_n_m = 0.0;
    m.friction_angle_deg = 0.0;
    m.normal_damping_ratio = zeta;
    m.clip_tension = false;
    s.radius_m = 0.1;
    s.v0 = 1.0;
    const double mass = m.density_kg_m3 * M_PI * s.radius_m * s.radius_m;
    const double omega_n = std::sqrt(m.normal_stiffness_n_m / (0.5 * mass));
    s.duration_s = M_PI / (omega_n * std::sqrt(1.0 - zeta * zeta));
    s.restitution = std::exp(-M_PI * zeta / std::sqrt(1.0 - zeta * zeta));
    s.t_on_s = 0.2371 * s.duration_s;
    const double gap = 2.0 * s.v0 * s.t_on_s;
    s.sb.disc({-s.radius_m - 0.5 * gap, 0.0}, s.radius_m, {s.v0, 0.0});
    s.sb.disc({s.radius_m + 0.5 * gap, 0.0}, s.radius_m, {-s.v0, 0.0});
    // Not a whole number of steps per contact: with events off, a contact switched on at the end of the
    // step in which it began and off at the end of the step in which it ended is felt late by the same
    // fraction of a step at both ends when t_c / dt is whole, and the two errors of the missed dashpot
    // impulse cancel (measured: order 4.0 instead of 1 for classic-rk4 at dt = t_c / (10 2^k)).
    s.end_time_s = (2.0 + 0.381966) * s.duration_s;  // t_c / dt = 8.396 2^k
    s.base_steps = 20;
  } else if (p == Problem::incline_rolling || p == Problem::incline_sliding) {
    const double theta = (p == Problem::incline_rolling ? 25.0 : 60.0) * M_PI / 180.0;
    const double mu_deg = 20.0, mu = std::tan(mu_deg * M_PI / 180.0);
    m.normal_stiffness_n_m = 1e6;
    m.shear_stiffness_n_m = 1e6 / 3.0;
    m.normal_damping_ratio = 0.3;
    m.shear_damping_ratio = -1.0;
    m.shear_damping_n_s_m = 0.0;
    m.friction_angle_deg = mu_deg;
    sc.domain = {-50.0, 50.0, -50.0, 50.0};
    sc.gravity_m_s2 = {0.0, -kG};
    const double half = 40.0, thick = 0.02, r = 0.05;
    const Vec2 dir{std::cos(theta), std::sin(theta)}, nrm{-std::sin(theta), std::cos(theta)};
    s.sb.fixed_segment(-half * dir, half * dir, thick);
    const double mass = m.density_kg_m3 * M_PI * r * r;
    const double overlap = mass * kG * std::cos(theta) / m.normal_stiffness_n_m;
    s.sb.disc((r + 0.5 * thick - overlap) * nrm, r);
    s.radius_m = r;
    s.down = {-dir.x, -dir.y};
    s.closed_accel = std::tan(theta) <= 3.0 * mu ? (2.0 / 3.0) * kG * std::sin(theta)
                                                 : kG * (std::sin(theta) - mu * std::cos(theta));
    s.measure_t0 = 0.1;
    s.measure_h = 0.1;
    s.end_time_s = 0.3;
    s.base_steps = 60;  // 20 per h: omega dt ~ 1.1
  } else {
    m.normal_stiffness_n_m = 1e6;
    m.shear_stiffness_n_m = 5e5;
    m.normal_damping_ratio = p == Problem::packing ? 0.1 : 0.0;
    m.friction_angle_deg = 30.0;
    sc.gravity_m_s2 = {0.0, -kG};
    sc.domain = {0.0, 0.125, 0.0, 0.3};
    std::mt19937_64 rng(20261213);
    auto uniform = [&] { return static_cast<double>(rng() >> 11) * 0x1p-53; };
    double rsum = 0.0;
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 5; ++i) {
        const double r = 0.01 * (1.0 + 0.15 * uniform());
        rsum += r;
        s.sb.disc({0.0125 + 0.025 * i, 0.0125 + 0.025 * j}, r,
                  {0.5 * (2 * uniform() - 1), 0.5 * (2 * uniform() - 1)});
      }
    s.radius_m = rsum / 50.0;
    s.end_time_s = 0.03;
    s.base_steps = 120;  // omega_c dt ~ 0.39
  }
  sc.finalize();
}

struct Sample {
  double dt_s = 0.0;
  long rhs = 0;
  long unlocated = 0;         // switches of a located kind taken at a step's end (ArkodeCounters)
  std::vector<double> value;  // raw measured quantities (restitution, duration; acceleration; positions)
  std::string failure;
};

Sample run_one(Problem p, Setup& s, const StepperChoice& base, std::uint64_t steps) {
  Sample out;
  StepperChoice c = base;
  c.dt_s = s.end_time_s / static_cast<double>(steps);
  out.dt_s = c.dt_s;
  const Scene& sc = s.sb.scene;
  try {
    auto st = make_stepper(sc, s.sb.state(), c);
    if (p == Problem::impact_undamped || p == Problem::impact_damped) {
      st->advance_to(steps);
      const BodyStateArray f = st->synchronized_state();
      const StateView v = f.view();
      const double vrel = v.v(1).x - v.v(0).x, gap = v.x(1).x - v.x(0).x - 2.0 * s.radius_m;
      const double t_off = s.end_time_s - gap / vrel;
      out.value = {vrel / (2.0 * s.v0), t_off - s.t_on_s};
    } else if (is_packing(p)) {
      // The final state, then the state at kEarlyNumerator / kEarlyDenominator of the run.
      st->advance_to(steps * kEarlyNumerator / kEarlyDenominator);
      const std::vector<double> early = st->synchronized_state().data;
      st->advance_to(steps);
      out.value = st->synchronized_state().data;
      out.value.insert(out.value.end(), early.begin(), early.end());
    } else {
      const double per_h = static_cast<double>(steps) / 3.0;
      double pos[3];
      for (int k = 0; k < 3; ++k) {
        st->advance_to(static_cast<std::uint64_t>(std::llround(per_h * (k + 1))));
        pos[k] = dot(st->synchronized_state().view().x(1), s.down);
      }
      out.value = {(pos[2] - 2.0 * pos[1] + pos[0]) / (s.measure_h * s.measure_h)};
    }
    out.rhs = kit::rhs_evaluations(*st);
    if (const auto* a = dynamic_cast<const ArkodeStepper*>(st.get())) out.unlocated = a->counters().unlocated;
  } catch (const std::exception& e) {
    out.failure = e.what();
  }
  return out;
}

// Errors of a sample: relative to the closed form (a) or to the reference (b, c).
std::vector<double> errors(Problem p, const Setup& s, const Sample& x, const Sample& ref) {
  const double nan = std::nan("");
  if (!x.failure.empty()) return std::vector<double>(metric_names(p).size(), nan);
  if (p == Problem::impact_undamped || p == Problem::impact_damped)
    return {std::abs(x.value[0] - s.restitution) / s.restitution,
            std::abs(x.value[1] - s.duration_s) / s.duration_s};
  if (is_packing(p)) {
    // Two states of 6 n values each: final, early.
    const std::size_t n = x.value.size() / 12;
    std::vector<double> out;
    for (const std::size_t at : {std::size_t{0}, 6 * n}) {
      double sum = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const double dx = x.value[at + 3 * i] - ref.value[at + 3 * i];
        const double dy = x.value[at + 3 * i + 1] - ref.value[at + 3 * i + 1];
        sum += dx * dx + dy * dy;
      }
      out.push_back(std::sqrt(sum / static_cast<double>(n)) / s.radius_m);
    }
    return out;
  }
  return {std::abs(x.value[0] - ref.value[0]) / s.closed_accel};
}

// Every event located (+all) only on the packing, where every switch occurs; the packing is the expensive
// problem, so --quick runs a subset of it.
bool runs_on(Problem p, const IntegratorCase& c, bool quick) {
  const bool all_events = c.choice.events == EventMode::all;
  if (p == Problem::packing_undamped)
    return all_events && (!quick || c.label == "classic-rk4+all" || c.label == "DORMAND_PRINCE_7_4_5+all");
  if (p != Problem::packing) return !all_events;
  return !quick || c.central_difference || c.label == "classic-rk4" || c.label == "classic-rk4+events" ||
         c.label == "DORMAND_PRINCE_7_4_5" || c.label == "classic-rk4+all" ||
         c.label == "DORMAND_PRINCE_7_4_5+all";
}

std::vector<std::string> figure_labels() {
  return {"cd-extrapolated",
          "cd-lagged",
          "forward-euler",
          "explicit-midpoint",
          "ssprk3",
          "classic-rk4",
          "classic-rk4+events",
          "BOGACKI_SHAMPINE_4_2_3",
          "DORMAND_PRINCE_7_4_5",
          "DORMAND_PRINCE_7_4_5+events",
          "VERNER_8_5_6",
          "VERNER_8_5_6+events",
          "FEHLBERG_13_7_8+events",
          "classic-rk4+all",
          "DORMAND_PRINCE_7_4_5+all"};
}

void encode_sample(CheckpointWriter& w, const Sample& x) {
  w.f64(x.dt_s);
  w.u64(static_cast<std::uint64_t>(x.rhs));
  w.u64(static_cast<std::uint64_t>(x.unlocated));
  w.doubles(x.value);
  w.text(x.failure);
}

Sample decode_sample(CheckpointReader& r) {
  Sample x;
  x.dt_s = r.f64();
  x.rhs = static_cast<long>(r.u64());
  x.unlocated = static_cast<long>(r.u64());
  x.value = r.doubles();
  x.failure = r.text();
  return x;
}

int run_convergence(const StudyOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (refuse_overrides(options)) return 2;
  const fs::path out = options.output_dir;
  const std::vector<IntegratorCase> cases =
      kit::integrator_cases({EventMode::none, EventMode::contacts, EventMode::all});
  const int levels = options.quick ? 4 : 7;
  const int common_level = options.quick ? 2 : 2;  // dt = coarsest / 4
  // The round-off floor below which no order is fitted: 1e-11 of the closed form or the reference; on the
  // packings 1e-10, ten times their measured round-off (the order-8 table FEHLBERG_13_7_8+all stays at
  // 1e-11 of the reference at every dt on the undamped packing).
  const auto floor_of = [](Problem p) { return is_packing(p) ? 1e-10 : 1e-11; };

  // References (b, c): Dormand-Prince 5(4)7 with every event located at a quarter of the smallest dt.
  std::map<Problem, Setup> setups;
  for (Problem p : kProblems) build(p, setups[p]);
  std::vector<Problem> ref_problems = {Problem::incline_rolling, Problem::incline_sliding, Problem::packing,
                                       Problem::packing_undamped};
  if (queue::writes_outputs())
    std::cout << "dem2d-study convergence: " << cases.size() << " integrators x " << std::size(kProblems)
              << " problems x " << levels << " dt, output in " << out.string() << "\n"
              << std::flush;
  StepperChoice ref_choice;
  ref_choice.integrator = "arkode";
  ref_choice.table = "ARKODE_DORMAND_PRINCE_7_4_5";
  ref_choice.events = EventMode::all;

  // Every (problem, integrator) pair at every dt level.
  struct Job {
    Problem p;
    std::size_t integrator;
    std::vector<Sample> samples;
  };
  std::vector<Job> jobs;
  for (Problem p : kProblems)
    for (std::size_t k = 0; k < cases.size(); ++k)
      if (runs_on(p, cases[k], options.quick)) jobs.push_back({p, k, {}});

  // One case per run: the references, then every job's levels (job j, level l at refs + j levels + l).
  // Each case builds its own scene (steppers keep a reference to it). Cost: steps x stages x bodies.
  const std::size_t n_refs = ref_problems.size();
  const std::size_t n_cases = n_refs + jobs.size() * static_cast<std::size_t>(levels);
  std::vector<double> cost(n_cases);
  for (std::size_t i = 0; i < n_cases; ++i) {
    const bool ref = i < n_refs;
    const Problem p = ref ? ref_problems[i] : jobs[(i - n_refs) / static_cast<std::size_t>(levels)].p;
    const IntegratorCase* ic =
        ref ? nullptr : &cases[jobs[(i - n_refs) / static_cast<std::size_t>(levels)].integrator];
    const int l = ref ? levels + 1 : static_cast<int>((i - n_refs) % static_cast<std::size_t>(levels));
    const double stages = ref ? 14.0 : ic->stages * (ic->choice.events != EventMode::none ? 2.0 : 1.0);
    cost[i] =
        static_cast<double>(setups[p].base_steps << l) * stages * static_cast<double>(setups[p].sb.q.size());
  }
  const std::vector<Sample> samples = kit::run_cases<Sample>(
      "convergence", n_cases,
      [&](std::size_t i) {
        if (i < n_refs) {
          const Problem p = ref_problems[i];
          const auto tr = std::chrono::steady_clock::now();
          Setup local;
          build(p, local);
          Sample r = run_one(p, local, ref_choice, local.base_steps << (levels + 1));
          std::cerr << "convergence: reference " + problem_name(p) + " in " +
                           kit::fixed(kit::seconds_since(tr), 1) + " s\n";
          return r;
        }
        const Job& job = jobs[(i - n_refs) / static_cast<std::size_t>(levels)];
        const int l = static_cast<int>((i - n_refs) % static_cast<std::size_t>(levels));
        Setup local;
        build(job.p, local);
        // DEM2D_STUDY_SKIP="problem/label ...": cases recorded as not run (for diagnosis).
        const std::string key = problem_name(job.p) + "/" + cases[job.integrator].label;
        const char* extra = std::getenv("DEM2D_STUDY_SKIP");
        if (extra && std::string(extra).find(key) != std::string::npos) {
          Sample skipped;
          skipped.dt_s = local.end_time_s / static_cast<double>(local.base_steps << l);
          skipped.failure = "not run (DEM2D_STUDY_SKIP)";
          return skipped;
        }
        if (std::getenv("DEM2D_STUDY_TRACE"))
          std::cerr << "start " + key + " level " + std::to_string(l) + "\n";
        Sample x = run_one(job.p, local, cases[job.integrator].choice, local.base_steps << l);
        if (std::getenv("DEM2D_STUDY_TRACE"))
          std::cerr << "end " + key + " level " + std::to_string(l) + " " + x.failure + "\n";
        return x;
      },
      encode_sample, decode_sample, cost);
  if (!queue::writes_outputs()) return 0;
  std::map<Problem, Sample> refs;
  for (std::size_t i = 0; i < n_refs; ++i) refs[ref_problems[i]] = samples[i];
  for (auto& [p, r] : refs)
    if (!r.failure.empty())
      throw std::runtime_error("reference of " + problem_name(p) + " failed: " + r.failure);
  for (std::size_t j = 0; j < jobs.size(); ++j)
    for (int l = 0; l < levels; ++l)
      jobs[j].samples.push_back(
          samples[n_refs + j * static_cast<std::size_t>(levels) + static_cast<std::size_t>(l)]);
  fs::create_directories(out / "series");

  // Raw CSV, per-series CSVs, table rows.
  std::ostringstream raw;
  raw.precision(12);
  raw << "problem,integrator,formal_order,dt_s,rhs_evaluations,unlocated_switches,metric,error,failure\n";
  std::ostringstream table;
  table << "| problem | metric | integrator | formal q | observed order | error at common dt | RHS evals at "
           "common dt |\n"
        << "|---|---|---|---|---|---|---|\n";
  std::ostringstream orders_csv;
  orders_csv << "problem,metric,integrator,formal_order,observed_order,error_at_common_dt,common_dt_s\n";
  std::map<std::string, double> order_of;                 // "problem/metric/integrator"
  std::map<std::string, std::vector<long>> unlocated_of;  // "problem/integrator": per dt level
  for (const Job& job : jobs) {
    const IntegratorCase& ic = cases[job.integrator];
    for (const Sample& x : job.samples)
      unlocated_of[problem_name(job.p) + "/" + ic.label].push_back(x.unlocated);
    const std::vector<std::string> metrics = metric_names(job.p);
    std::vector<std::vector<double>> err(metrics.size());
    std::vector<double> dts;
    for (const Sample& x : job.samples) {
      const std::vector<double> e = errors(job.p, setups[job.p], x, refs[job.p]);
      dts.push_back(x.dt_s);
      for (std::size_t m = 0; m < metrics.size(); ++m) {
        err[m].push_back(e[m]);
        raw << problem_name(job.p) << "," << ic.label << "," << ic.formal_order << "," << x.dt_s << ","
            << x.rhs << "," << x.unlocated << "," << metrics[m] << "," << e[m] << ",\""
            << x.failure.substr(0, 80) << "\"\n";
      }
    }
    for (std::size_t m = 0; m < metrics.size(); ++m) {
      std::ostringstream s;
      s.precision(12);
      s << "dt_s,rhs_evaluations,error\n";
      for (std::size_t l = 0; l < dts.size(); ++l)
        if (std::isfinite(err[m][l]) && err[m][l] > 0)
          s << dts[l] << "," << job.samples[l].rhs << "," << err[m][l] << "\n";
      kit::write_file(out / "series" / (problem_name(job.p) + "_" + metrics[m] + "_" + ic.label + ".csv"),
                      s.str());
      const double q = kit::observed_order(dts, err[m], floor_of(job.p), 3);
      order_of[problem_name(job.p) + "/" + metrics[m] + "/" + ic.label] = q;
      const double ec = err[m][static_cast<std::size_t>(common_level)];
      table << "| " << problem_name(job.p) << " | " << metrics[m] << " | " << ic.label << " | "
            << ic.formal_order << (ic.label == "cd-lagged" ? " (1 in the dashpot)" : "") << " | "
            << kit::fixed(q, 2) << " | " << kit::sci(ec) << " | "
            << job.samples[static_cast<std::size_t>(common_level)].rhs << " |\n";
      orders_csv << problem_name(job.p) << "," << metrics[m] << "," << ic.label << "," << ic.formal_order
                 << "," << q << "," << ec << "," << dts[static_cast<std::size_t>(common_level)] << "\n";
    }
  }
  kit::write_file(out / "convergence.csv", raw.str());
  kit::write_file(out / "orders.csv", orders_csv.str());

  // Figures: error against dt and against RHS evaluations, per problem and metric.
  for (Problem p : kProblems)
    for (const std::string& m : metric_names(p)) {
      plots::Panel by_dt, by_cost;
      by_dt.title = problem_name(p) + ": " + m + " error against dt";
      by_dt.xlabel = "dt (s)";
      by_cost.title = problem_name(p) + ": " + m + " error against cost";
      by_cost.xlabel = "RHS evaluations";
      by_dt.ylabel = by_cost.ylabel = "relative error";
      by_dt.log_x = by_dt.log_y = by_cost.log_x = by_cost.log_y = true;
      for (const std::string& label : figure_labels()) {
        const std::string csv =
            (out / "series" / (problem_name(p) + "_" + m + "_" + label + ".csv")).string();
        by_dt.series.push_back({csv, 1, 3, label, "linespoints"});
        by_cost.series.push_back({csv, 2, 3, label, "linespoints"});
      }
      plots::plot_panels({by_dt, by_cost}, 2, (out / (problem_name(p) + "_" + m + ".png")).string());
    }

  // Reading: the measured orders of the headline cases.
  auto q = [&](const std::string& key) {
    const auto it = order_of.find(key);
    return it == order_of.end() ? std::string("not run") : kit::fixed(it->second, 2);
  };
  auto mean_order = [&](const std::string& prefix, EventMode events) {
    double s = 0;
    int n = 0;
    for (const IntegratorCase& ic : cases) {
      if (ic.central_difference || ic.choice.events != events || ic.formal_order < 3) continue;
      const auto it = order_of.find(prefix + ic.label);
      if (it != order_of.end() && std::isfinite(it->second)) s += it->second, ++n;
    }
    return n ? s / n : std::nan("");
  };
  auto unlocated = [&](const std::string& key) {
    const auto it = unlocated_of.find(key);
    if (it == unlocated_of.end()) return std::string("not run");
    std::string list;
    for (const long u : it->second) list += (list.empty() ? "" : ", ") + std::to_string(u);
    return list;
  };
  std::size_t failed_runs = 0, failed_event_runs = 0, total_runs = 0;
  for (const Job& job : jobs)
    for (const Sample& x : job.samples) {
      ++total_runs;
      if (x.failure.empty()) continue;
      ++failed_runs;
      if (cases[job.integrator].choice.events != EventMode::none) ++failed_event_runs;
    }
  // Tables whose order with events on (a) damped, restitution, falls short of formal q - 0.5.
  std::string short_of_formal;
  for (const IntegratorCase& ic : cases) {
    if (ic.choice.events != EventMode::contacts) continue;
    const auto it = order_of.find("a_impact_damped/restitution/" + ic.label);
    if (it == order_of.end() || (std::isfinite(it->second) && it->second < ic.formal_order - 0.5))
      short_of_formal += (short_of_formal.empty() ? "" : ", ") + ic.label + " (" +
                         (it == order_of.end() ? std::string("not run") : kit::fixed(it->second, 2)) + ")";
  }
  const double elapsed = kit::seconds_since(t0);
  std::ostringstream md;
  md << "# Convergence study\n\n"
     << (options.quick ? "**Quick form (--quick): 4 dt levels instead of 7.**\n\n" : "")
     << "Configuration: (a) two discs r = 0.1 m, v0 = +-1 m/s, kn = 1e8 N/m, zeta = 0 and 0.21545, no "
        "clipping, "
        "dt = t_c/8.396 ... t_c/"
     << kit::fixed(8.396 * (1 << (levels - 1)), 0)
     << "; (b) disc r = 0.05 m on a 25 deg (rolling) and 60 deg (sliding) incline, mu = tan 20 deg, kn = "
        "1e6, "
        "ks = kn/3, zeta_n = 0.3, dt = 5e-3 s / 2^k; (c) 50 discs, friction 30 deg, zeta_n = 0.1, 0.03 s, "
        "dt = 0.03 s / (120 * 2^k). References for (b), (c): ARKODE_DORMAND_PRINCE_7_4_5 with every event "
        "located (arkode.events = all) at dt_min / 4. Events: '+events' contacts, '+all' every switch (the "
        "packing only). "
        "Observed order = least-squares slope over the 3 finest dt with error > 1e-11 (the packings: 1e-10, "
        "ten "
        "times their round-off). Common dt = coarsest "
        "/ 4. "
        "Closed-form error of the (b) references: rolling "
     << kit::sci(std::abs(refs[Problem::incline_rolling].value[0] -
                          setups[Problem::incline_rolling].closed_accel) /
                 setups[Problem::incline_rolling].closed_accel)
     << ", sliding "
     << kit::sci(std::abs(refs[Problem::incline_sliding].value[0] -
                          setups[Problem::incline_sliding].closed_accel) /
                 setups[Problem::incline_sliding].closed_accel)
     << " (relative).\n\n"
     << "## Reading (measured)\n\n"
     << "Impact with dashpot, restitution: classic-rk4 order " << q("a_impact_damped/restitution/classic-rk4")
     << " without events and " << q("a_impact_damped/restitution/classic-rk4+events")
     << " with events; the mean over "
     << "tables of formal order >= 3 is "
     << kit::fixed(mean_order("a_impact_damped/restitution/", EventMode::none), 2) << " without and "
     << kit::fixed(mean_order("a_impact_damped/restitution/", EventMode::contacts), 2) << " with events. "
     << "Without dashpot: classic-rk4 " << q("a_impact_undamped/restitution/classic-rk4") << " / "
     << q("a_impact_undamped/restitution/classic-rk4+events") << " (events off / on), mean "
     << kit::fixed(mean_order("a_impact_undamped/restitution/", EventMode::none), 2) << " / "
     << kit::fixed(mean_order("a_impact_undamped/restitution/", EventMode::contacts), 2)
     << ". Central difference (damped impact, "
     << "restitution): extrapolated dashpot " << q("a_impact_damped/restitution/cd-extrapolated")
     << ", lagged " << q("a_impact_damped/restitution/cd-lagged") << "; undamped "
     << q("a_impact_undamped/restitution/cd-extrapolated") << ". Incline, rolling / sliding: classic-rk4 "
     << q("b_incline_rolling/acceleration/classic-rk4") << " / "
     << q("b_incline_sliding/acceleration/classic-rk4") << ", cd-extrapolated "
     << q("b_incline_rolling/acceleration/cd-extrapolated") << " / "
     << q("b_incline_sliding/acceleration/cd-extrapolated") << ". Packing: classic-rk4 "
     << q("c_packing/final_position/classic-rk4") << " / " << q("c_packing/final_position/classic-rk4+events")
     << " (events off / on), cd-extrapolated " << q("c_packing/final_position/cd-extrapolated")
     << ", cd-lagged " << q("c_packing/final_position/cd-lagged")
     << "; mean over tables of formal order >= 3: "
     << kit::fixed(mean_order("c_packing/final_position/", EventMode::none), 2) << " / "
     << kit::fixed(mean_order("c_packing/final_position/", EventMode::contacts), 2)
     << " (events off / on). Packing with every event located (+all): classic-rk4 "
     << q("c_packing/final_position/classic-rk4+all") << ", Dormand-Prince "
     << q("c_packing/final_position/DORMAND_PRINCE_7_4_5+all") << ", Verner "
     << q("c_packing/final_position/VERNER_8_5_6+all") << "; mean over the tables of formal order >= 3 "
     << kit::fixed(mean_order("c_packing/final_position/", EventMode::all), 2)
     << ". Unlocated switches (of a kind that is located, taken at a step's end because its margin was "
        "already <= 0 where the step began) of classic-rk4+all, coarsest to finest dt: "
     << unlocated("c_packing/classic-rk4+all") << "; Dormand-Prince+all "
     << unlocated("c_packing/DORMAND_PRINCE_7_4_5+all")
     << ". At t = 0.0125 s (early_position, before the first of them): classic-rk4+all "
     << q("c_packing/early_position/classic-rk4+all") << ", Dormand-Prince+all "
     << q("c_packing/early_position/DORMAND_PRINCE_7_4_5+all") << ", Verner+all "
     << q("c_packing/early_position/VERNER_8_5_6+all") << " (classic-rk4+events "
     << q("c_packing/early_position/classic-rk4+events") << ", classic-rk4 "
     << q("c_packing/early_position/classic-rk4")
     << "). The same packing without the normal dashpot "
        "(c_packing_undamped, zeta_n = 0, +all only): unlocated switches of classic-rk4+all "
     << unlocated("c_packing_undamped/classic-rk4+all") << "; orders at the end: classic-rk4 "
     << q("c_packing_undamped/final_position/classic-rk4+all") << ", Dormand-Prince "
     << q("c_packing_undamped/final_position/DORMAND_PRINCE_7_4_5+all") << "; at 0.0125 s: classic-rk4 "
     << q("c_packing_undamped/early_position/classic-rk4+all") << ", Dormand-Prince "
     << q("c_packing_undamped/early_position/DORMAND_PRINCE_7_4_5+all") << ". Failed runs: " << failed_runs
     << " of " << total_runs << " (" << failed_event_runs
     << " of them with events). With events, tables short of their formal order by more "
        "than 0.5 on the damped impact (restitution; '-' orders, at the round-off floor, not counted): "
     << (short_of_formal.empty() ? std::string("none") : short_of_formal)
     << ". A '-' means fewer than two points above the round-off floor or a failed (blown-up) run; see "
        "convergence.csv "
        "for the failures.\n\n"
     << "Figures: `<problem>_<metric>.png` (error against dt and against RHS evaluations, a subset of the "
        "integrators; "
        "every integrator is in `series/` and `convergence.csv`). Orders: `orders.csv`.\n\n"
     << "## Table\n\n"
     << table.str();
  kit::write_file(out / "summary.md", md.str());
  kit::write_timing(out, elapsed);
  std::cout << "dem2d-study convergence: done in " << kit::fixed(elapsed, 1) << " s; "
            << (out / "summary.md").string() << "\n";
  return 0;
}

}  // namespace

DEM2D_REGISTER_STUDY(
    "convergence",
    "observed order of every integrator: impact, incline, 50-disc packing (error vs dt, vs cost)",
    run_convergence);

}  // namespace dem2d::studies
