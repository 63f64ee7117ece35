// The many-body part of the energy study.
//
// Physics. The ledger E_k + E_p + E_s + D_d + D_s - W_ext is constant for the exact motion
// (docs/verification.md sec. 4). Under ARKODE every term is a state or a function of it, and the
// dissipations are quadratures of the powers of branches frozen over each step (contact_branch.hpp), so
// within a step the ledger is the integral of a smooth ODE and closes to the integrator's accuracy, and
// the switches between steps book what they change (the Coulomb projection), all but one thing: the
// spring energy kn delta0^2 / 2 of a contact switched on or off at an overlap delta0 away from 0. Without
// contact events a contact is switched on at the end of the step in which it began, overlapped by
// delta0 = v_n tau (tau uniform in [0, dt)): about kn (v_n dt)^2 / 6 unbooked per onset, and about as much
// of the other sign per separation. So the closure is bounded by about N_onsets kn (v dt)^2 / 6, second
// order in dt (central difference's own kink error is kn (v dt)^2 / 12 per onset or separation,
// energy_ledger.hpp). With contact events onsets and separations are located, and the closure must fall
// at the table's order q.
//
// Scenes (gas_scene.hpp): the 400-disc frictional gas (zeta_n = 0.1) and the 400-disc settling bed, for
// 0.1 s each at dt = 0.2, 0.1, 0.05 and 0.025 of the critical step and the levels halfway between them
// (ratio sqrt 2), under central difference (extrapolated and lagged dashpot) and every ERK table with
// events off and with contact events. Closure: max over 40 rows of |energy_error|, over the turnover at
// the end (energy_turnover()).
// Observed ledger order: the least-squares slope of log closure against log dt over the levels of the
// asymptotic range whose closure stands at least 10 times above the scene's round-off floor (estimated
// from the run, round_off_floor()), and the same against the effective step of the steps taken
// (effective_step()); beside each, the slope over every level above the floor. The asymptotic range is
// set by the step, before any run: dt <= 0.1 of the critical step, omega dt <= 0.18 for the stiffest
// pair mode (dt_crit = 2 (sqrt(1 + zeta^2) - zeta) / omega, critical_time_step.hpp), where the local
// error's next term, a further factor of order omega h, is a fifth of the leading one or less (Hairer,
// Norsett & Wanner, Solving ODEs I, sec. II.3). At 0.2 of the critical step omega dt = 0.36 (measured:
// classic-rk4's closure on the bed falls at order 3.93 from 0.2 to 0.1, at 4.09 over the range).
// Tables of order >= 6 retake a step to each located event, and the gas has about 1150 events in its
// 0.1 s, 2.4 per dt at 0.2 of the critical step: most steps end at an event, so the error there is that
// of shorter steps and falls more slowly than dt^q. Against the effective step that shortfall goes. A
// level finer than 0.025 of the critical step is at the round-off floor already (measured at 0.0125:
// 3.1e-14 for Verner, 2.9e-14 for Fehlberg 13).
// The long run: 20,000 steps of the gas at 0.1 of the critical step (2.1 s of flight and collisions),
// classic-rk4 with and without contact events, central difference. Adaptive Dormand-Prince 5(4) at rtol
// 1e-6 over 0.1 s with each event mode, against central difference's wall time.
// --quick: 60 discs, 0.02 s, dt = 0.2 and 0.1 of the critical step, four integrators, a long run of 2,000
// steps.
#include "energy_many_body.hpp"

#include <atomic>
#include <map>

#include "contact/critical_time_step.hpp"
#include "convergence/study_kit.hpp"
#include "gas_scene.hpp"
#include "study_figures.hpp"

namespace dem2d::studies {

namespace {

namespace fs = std::filesystem;

struct Sample {
  double dt_s = 0.0, closure = std::nan(""), turnover_j = 0.0, seconds = 0.0;
  // sums of h^(q+1) and h over the steps the run kept (ArkodeCounters); NaN for central difference.
  double step_power = std::nan(""), step_length = 0.0;
  long rhs = 0, events = 0, unlocated = 0, steps = 0, rejected = 0, restarts = 0;
  std::string failure;
};

constexpr double kZetaN = 0.1;

// One run of t_end: the closure over 40 (rows) rows, the cost and the stepper's account.
Sample run_ledger(GasKind kind, int count, const StepperChoice& choice, double t_end_s, int rows = 40) {
  Sample out;
  out.dt_s = choice.dt_s;
  const auto start = std::chrono::steady_clock::now();
  const kit::SceneBuilder sb = gas_scene(kind, count, kZetaN);
  try {
    auto st = make_stepper(sb.scene, sb.state(), choice);
    const LedgerRow row0 = st->row();
    const auto steps = static_cast<std::uint64_t>(std::llround(t_end_s / choice.dt_s));
    double worst = 0.0;
    for (int k = 1; k <= rows; ++k) {
      st->advance_to(steps * static_cast<std::uint64_t>(k) / static_cast<std::uint64_t>(rows));
      worst = std::max(worst, std::abs(st->row().energy_error_j));
    }
    out.turnover_j = energy_turnover(st->row(), row0);
    out.closure = worst / out.turnover_j;
    out.rhs = kit::rhs_evaluations(*st);
    if (const auto* a = dynamic_cast<const ArkodeStepper*>(st.get())) {
      const ArkodeCounters c = a->counters();
      out.events = c.events;
      out.unlocated = c.unlocated;
      out.steps = c.steps;
      out.rejected = c.error_test_failures;
      out.restarts = c.restarts;
      out.step_power = c.step_power_sum;
      out.step_length = c.step_length_sum;
    } else {
      out.steps = static_cast<long>(steps);
    }
  } catch (const std::exception& e) {
    out.failure = e.what();
  }
  out.seconds = kit::seconds_since(start);
  return out;
}

double critical_dt(GasKind kind, int count) {
  const kit::SceneBuilder sb = gas_scene(kind, count, kZetaN);
  return critical_time_step(sb.scene).dt_s;
}

// The rms speed of the discs at the start, and the spring stiffness (for the bound without events).
double rms_speed(GasKind kind, int count) {
  const kit::SceneBuilder sb = gas_scene(kind, count, kZetaN);
  double s = 0.0;
  for (std::size_t i = 0; i < sb.v.size() / 3; ++i)
    s += sb.v[3 * i] * sb.v[3 * i] + sb.v[3 * i + 1] * sb.v[3 * i + 1];
  return std::sqrt(s / static_cast<double>(sb.v.size() / 3));
}

void encode_sample(CheckpointWriter& w, const Sample& x) {
  for (const double v : {x.dt_s, x.closure, x.turnover_j, x.seconds, x.step_power, x.step_length}) w.f64(v);
  for (const long v : {x.rhs, x.events, x.unlocated, x.steps, x.rejected, x.restarts})
    w.u64(static_cast<std::uint64_t>(v));
  w.text(x.failure);
}

Sample decode_sample(CheckpointReader& r) {
  Sample x;
  for (double* v : {&x.dt_s, &x.closure, &x.turnover_j, &x.seconds, &x.step_power, &x.step_length})
    *v = r.f64();
  for (long* v : {&x.rhs, &x.events, &x.unlocated, &x.steps, &x.rejected, &x.restarts})
    *v = static_cast<long>(r.u64());
  x.failure = r.text();
  return x;
}

const char* scene_name(GasKind k) { return k == GasKind::frictional_gas ? "gas" : "bed"; }

bool quick_case(const kit::IntegratorCase& c) {
  return c.label == "cd-extrapolated" || c.label == "classic-rk4" || c.label == "classic-rk4+events" ||
         c.label == "DORMAND_PRINCE_7_4_5+events";
}

bool figure_case(const std::string& label) {
  for (const char* l :
       {"cd-extrapolated", "classic-rk4", "classic-rk4+events", "DORMAND_PRINCE_7_4_5",
        "DORMAND_PRINCE_7_4_5+events", "VERNER_8_5_6", "VERNER_8_5_6+events", "ssprk3+events"})
    if (label == l) return true;
  return false;
}

// The step of a uniform grid with the run's leading error, the sum of C h^(q+1) over its steps
// (Hairer, Norsett & Wanner, Solving ODEs I, sec. II.3, the global error as the sum of the propagated
// local errors): h_eff = (sum h^(q+1) / sum h)^(1/q), which is dt when every step is dt. Events cut
// steps short (a step ends at each located event and the next starts there with dt), so at the coarse
// levels, with one or more events per step, h_eff is well below dt and the closure falls more slowly
// than dt^q; against h_eff it falls as h_eff^q where the error is the sum of the local errors. Tables of
// order < 6 take the state at an event from the dense output of the whole step, so their steps are all
// dt (but the last before each row). Central difference: dt.
double effective_step(const Sample& s, int q) {
  if (!std::isfinite(s.step_power)) return s.dt_s;
  return std::pow(s.step_power / s.step_length, 1.0 / static_cast<double>(q));
}

// The ledger order over the levels whose closure is above threshold: least-squares slopes of log
// closure against log dt and against the effective step (the order against the steps taken), over the
// levels of the asymptotic range (factor <= kAsymptoticFactor) and over every level.
constexpr double kAsymptoticFactor = 0.1;
struct LedgerOrder {
  double against_dt = std::nan(""), against_steps = std::nan(""), all_against_dt = std::nan(""),
         all_against_steps = std::nan("");
};
LedgerOrder ledger_order(const std::vector<Sample>& samples, const std::vector<double>& factors, int q,
                         double threshold) {
  std::vector<double> dt, h_eff, closure, dt_asym, h_eff_asym, closure_asym;
  for (std::size_t l = 0; l < samples.size(); ++l) {
    const Sample& s = samples[l];
    dt.push_back(s.dt_s);
    h_eff.push_back(effective_step(s, q));
    closure.push_back(s.closure);
    if (factors[l] <= kAsymptoticFactor) {
      dt_asym.push_back(dt.back());
      h_eff_asym.push_back(h_eff.back());
      closure_asym.push_back(closure.back());
    }
  }
  return {kit::loglog_slope(dt_asym, closure_asym, threshold),
          kit::loglog_slope(h_eff_asym, closure_asym, threshold), kit::loglog_slope(dt, closure, threshold),
          kit::loglog_slope(h_eff, closure, threshold)};
}

// The round-off floor of a scene's closure, estimated from the run: the largest closure of the order-8
// table FEHLBERG_13_7_8 with contact events over the levels of the asymptotic range, where its truncation
// error is far below round-off and the closure no longer falls with dt (measured on the 400-disc gas:
// 1.2e-14, 1.7e-14, 3.2e-14 at 0.1, 0.05, 0.025 of the critical step). NaN if that table did not run
// (--quick).
constexpr const char* kFloorTable = "FEHLBERG_13_7_8+events";
double round_off_floor(const std::vector<Sample>& order8, const std::vector<double>& factors) {
  double floor = std::nan("");
  for (std::size_t l = 0; l < order8.size(); ++l)
    if (factors[l] <= kAsymptoticFactor && std::isfinite(order8[l].closure))
      floor = std::isfinite(floor) ? std::max(floor, order8[l].closure) : order8[l].closure;
  return floor;
}
// Orders are fitted only where the closure stands at least this many times above the round-off floor.
constexpr double kAboveRoundOff = 10.0;
// Without an estimate (--quick): a fixed threshold, 1e-13 (round-off of sums of a few hundred terms of
// the order of the turnover).
constexpr double kFixedThreshold = 1e-13;

}  // namespace

std::string run_energy_many_body(bool quick, const fs::path& out) {
  const int count = quick ? 60 : 400;
  const double t_end = quick ? 0.02 : 0.1;
  const std::vector<double> factors =
      quick ? std::vector<double>{0.2, 0.1}
            : std::vector<double>{0.2,  0.1 * std::sqrt(2.0),   0.1,  0.05 * std::sqrt(2.0),
                                  0.05, 0.025 * std::sqrt(2.0), 0.025};
  std::vector<kit::IntegratorCase> cases;
  for (const kit::IntegratorCase& c : kit::integrator_cases({EventMode::none, EventMode::contacts}))
    if (!quick || quick_case(c)) cases.push_back(c);
  const GasKind scenes[] = {GasKind::frictional_gas, GasKind::settling_bed};

  // Every (scene, integrator) pair at every dt, the most expensive (most stages) first.
  struct Job {
    GasKind scene;
    std::size_t integrator;
    std::vector<Sample> samples;
  };
  std::vector<Job> jobs;
  for (GasKind s : scenes)
    for (std::size_t i = 0; i < cases.size(); ++i) jobs.push_back({s, i, {}});
  std::stable_sort(jobs.begin(), jobs.end(), [&](const Job& a, const Job& b) {
    return cases[a.integrator].stages > cases[b.integrator].stages;
  });
  std::map<GasKind, double> dt_crit;
  for (GasKind s : scenes) dt_crit[s] = critical_dt(s, count);
  std::cout << "dem2d-study energy (many bodies): " << jobs.size() << " scene-integrator pairs x "
            << factors.size() << " dt, " << count << " discs, " << t_end << " s\n"
            << std::flush;
  // One case per (pair, dt); cost: steps x stages.
  const std::size_t levels = factors.size();
  std::vector<double> cost(jobs.size() * levels);
  for (std::size_t i = 0; i < cost.size(); ++i)
    cost[i] =
        static_cast<double>(std::max(1, cases[jobs[i / levels].integrator].stages)) / factors[i % levels];
  const std::vector<Sample> samples = kit::run_cases<Sample>(
      "energy (many bodies)", cost.size(),
      [&](std::size_t i) {
        const Job& job = jobs[i / levels];
        StepperChoice c = cases[job.integrator].choice;
        c.dt_s = factors[i % levels] * dt_crit[job.scene];
        return run_ledger(job.scene, count, c, t_end);
      },
      encode_sample, decode_sample, cost);
  for (std::size_t i = 0; i < samples.size(); ++i) jobs[i / levels].samples.push_back(samples[i]);

  // The long run and adaptive Dormand-Prince, on two workers.
  const std::uint64_t long_steps = quick ? 2000 : 20000;
  struct Extra {
    std::string scene, label;
    GasKind kind;
    StepperChoice choice;
    double t_end_s;
    int rows;
    Sample sample;
  };
  std::vector<Extra> extras;
  const double gas_dt = 0.1 * dt_crit[GasKind::frictional_gas];
  for (const char* label : {"classic-rk4+events", "classic-rk4", "cd-extrapolated"})
    for (const kit::IntegratorCase& c : kit::integrator_cases({EventMode::none, EventMode::contacts}))
      if (c.label == label) {
        Extra e{"gas long run",
                label,
                GasKind::frictional_gas,
                c.choice,
                static_cast<double>(long_steps) * gas_dt,
                200,
                {}};
        e.choice.dt_s = gas_dt;
        extras.push_back(e);
      }
  for (GasKind s : scenes) {
    StepperChoice cd;
    cd.dt_s = 0.1 * dt_crit[s];
    extras.push_back({scene_name(s), "cd-extrapolated", s, cd, t_end, 40, {}});
    for (EventMode mode : {EventMode::none, EventMode::contacts, EventMode::all}) {
      const StepperChoice dp = adaptive_dormand_prince(cd, mode);
      extras.push_back({scene_name(s),
                        std::string("DORMAND_PRINCE_7_4_5 adaptive") + kit::event_suffix(mode),
                        s,
                        dp,
                        t_end,
                        40,
                        {}});
    }
  }
  const std::vector<Sample> extra_samples = kit::run_cases<Sample>(
      "energy (long run, adaptive)", extras.size(),
      [&](std::size_t i) {
        const Extra& e = extras[i];
        return run_ledger(e.kind, count, e.choice, e.t_end_s, e.rows);
      },
      encode_sample, decode_sample);
  for (std::size_t i = 0; i < extras.size(); ++i) extras[i].sample = extra_samples[i];
  if (!queue::writes_outputs()) return {};

  // CSVs, series, figure.
  std::ostringstream csv;
  csv.precision(10);
  csv << "scene,integrator,formal_order,dt_over_critical,dt_s,rhs_evaluations,closure,turnover_j,events_"
         "located,"
         "unlocated_switches,effective_step_s,failure\n";
  // Per scene: closure against dt, against the effective step, against cost.
  plots::Panel panel[6];
  for (int s = 0; s < 2; ++s) {
    const std::string name = scene_name(scenes[s]);
    panel[3 * s].title = name + ": ledger closure against dt";
    panel[3 * s].xlabel = "dt (s)";
    panel[3 * s + 1].title = name + ": against the steps taken";
    panel[3 * s + 1].xlabel = "h_eff = (sum h^(q+1) / sum h)^(1/q) (s)";
    panel[3 * s + 2].title = name + ": ledger closure against cost";
    panel[3 * s + 2].xlabel = "RHS evaluations";
    for (int p = 0; p < 3; ++p) {
      panel[3 * s + p].ylabel = "max |energy error| / turnover";
      panel[3 * s + p].log_x = panel[3 * s + p].log_y = true;
    }
  }
  std::map<std::string, double> closure_at;  // "scene/label"
  std::map<std::string, LedgerOrder> order_of;
  // The round-off floor of each scene and the threshold above which orders are fitted.
  std::map<GasKind, double> floor_of, threshold_of;
  for (GasKind s : scenes) {
    floor_of[s] = std::nan("");
    for (const Job& job : jobs)
      if (job.scene == s && cases[job.integrator].label == kFloorTable)
        floor_of[s] = round_off_floor(job.samples, factors);
    threshold_of[s] = std::isfinite(floor_of[s]) ? kAboveRoundOff * floor_of[s] : kFixedThreshold;
  }
  for (const Job& job : jobs) {
    const kit::IntegratorCase& ic = cases[job.integrator];
    const std::string key = std::string(scene_name(job.scene)) + "/" + ic.label;
    std::ostringstream series;
    series.precision(10);
    series << "dt_s,rhs_evaluations,closure,effective_step_s\n";
    for (std::size_t l = 0; l < job.samples.size(); ++l) {
      const Sample& x = job.samples[l];
      csv << scene_name(job.scene) << "," << ic.label << "," << ic.formal_order << "," << factors[l] << ","
          << x.dt_s << "," << x.rhs << "," << x.closure << "," << x.turnover_j << "," << x.events << ","
          << x.unlocated << "," << effective_step(x, ic.formal_order) << ",\"" << x.failure.substr(0, 80)
          << "\"\n";
      if (x.failure.empty() && x.closure > 0.0)
        series << x.dt_s << "," << x.rhs << "," << x.closure << "," << effective_step(x, ic.formal_order)
               << "\n";
      if (factors[l] == 0.1) closure_at[key] = x.closure;
    }
    order_of[key] = ledger_order(job.samples, factors, ic.formal_order, threshold_of[job.scene]);
    const std::string path =
        (out / "series" / ("many_" + std::string(scene_name(job.scene)) + "_" + ic.label + ".csv")).string();
    kit::write_file(path, series.str());
    if (figure_case(ic.label)) {
      const int s = job.scene == GasKind::frictional_gas ? 0 : 1;
      panel[3 * s].series.push_back({path, 1, 3, ic.label, "linespoints"});
      panel[3 * s + 1].series.push_back({path, 4, 3, ic.label, "linespoints"});
      panel[3 * s + 2].series.push_back({path, 2, 3, ic.label, "linespoints"});
    }
  }
  kit::write_file(out / "many_body.csv", csv.str());
  plots::plot_panels({panel[0], panel[1], panel[2], panel[3], panel[4], panel[5]}, 3,
                     (out / "many_body.png").string());
  std::ostringstream extra_csv;
  extra_csv.precision(10);
  extra_csv << "scene,integrator,dt_s,t_end_s,closure,turnover_j,steps,rejected,restarts,events_located,"
               "unlocated_switches,rhs_evaluations,failure\n";
  for (const Extra& e : extras)
    extra_csv << e.scene << "," << e.label << "," << e.choice.dt_s << "," << e.t_end_s << ","
              << e.sample.closure << "," << e.sample.turnover_j << "," << e.sample.steps << ","
              << e.sample.rejected << "," << e.sample.restarts << "," << e.sample.events << ","
              << e.sample.unlocated << "," << e.sample.rhs << ",\"" << e.sample.failure.substr(0, 80)
              << "\"\n";
  kit::write_file(out / "long_run.csv", extra_csv.str());
  // Wall-clock times apart from the results (they differ from run to run; kit::write_timing()).
  std::ostringstream timing;
  timing << "scene,integrator,seconds,over_central_difference\n";
  for (const Extra& e : extras) {
    const Extra* cd = nullptr;
    for (const Extra& c : extras)
      if (c.scene == e.scene && c.label == "cd-extrapolated") cd = &c;
    timing << e.scene << "," << e.label << "," << kit::fixed(e.sample.seconds, 3) << ","
           << (cd && cd->sample.seconds > 0.0 ? kit::fixed(e.sample.seconds / cd->sample.seconds, 2) : "-")
           << "\n";
  }
  kit::write_file(out / "many_body_timing.csv", timing.str());

  // The bound without contact events: N_onsets kn (v dt)^2 / 6 over the turnover, with the onsets of
  // classic-rk4 with contact events at 0.1 of the critical step (half its located events) and v the rms
  // speed of the discs at the start.
  std::map<std::string, double> bound;
  for (const Job& job : jobs) {
    if (cases[job.integrator].label != "classic-rk4+events") continue;
    for (std::size_t l = 0; l < job.samples.size(); ++l)
      if (factors[l] == 0.1) {
        const Sample& x = job.samples[l];
        const double v = rms_speed(job.scene, count);
        const double kn = gas_scene(job.scene, 1, kZetaN).scene.material.normal_stiffness_n_m;
        bound[scene_name(job.scene)] =
            0.5 * static_cast<double>(x.events) * kn * (v * x.dt_s) * (v * x.dt_s) / 6.0 / x.turnover_j;
      }
  }

  // The summary section.
  // "asymptotic (all levels)"
  const auto order = [&](const std::string& key, bool against_steps) {
    const auto it = order_of.find(key);
    if (it == order_of.end()) return std::string("-");
    const LedgerOrder& o = it->second;
    return kit::fixed(against_steps ? o.against_steps : o.against_dt, 2) + " (" +
           kit::fixed(against_steps ? o.all_against_steps : o.all_against_dt, 2) + ")";
  };
  const auto floor_text = [&](GasKind s) {
    return std::isfinite(floor_of[s])
               ? kit::sci(floor_of[s]) + " (fit above " + kit::sci(threshold_of[s]) + ")"
               : std::string("not estimated (fit above ") + kit::sci(kFixedThreshold) + ")";
  };
  const auto closure = [&](const std::string& key) {
    const auto it = closure_at.find(key);
    return it == closure_at.end() ? std::string("-") : kit::sci(it->second);
  };
  std::ostringstream md;
  md << "## Part 3: many bodies\n\n" << count << " discs (gas_scene.hpp), " << t_end << " s, dt = ";
  for (std::size_t l = 0; l < factors.size(); ++l) md << (l ? ", " : "") << factors[l];
  md << " of the critical step (gas " << kit::sci(dt_crit[GasKind::frictional_gas], 3) << " s, bed "
     << kit::sci(dt_crit[GasKind::settling_bed], 3)
     << " s); closure = max |energy_error| / turnover; '+events': contact events. Order: least-squares "
        "slope of log closure against log dt over the levels of the asymptotic range, dt <= "
     << kit::fixed(kAsymptoticFactor, 1) << " of the critical step, whose closure is at least "
     << kit::fixed(kAboveRoundOff, 0)
     << " times the round-off floor, and against the effective step h_eff = (sum h^(q+1) / sum h)^(1/q) "
        "over the steps kept (against steps; h_eff is dt without events); in brackets the slope over every "
        "level above the floor. Round-off floor, estimated from the run as the largest closure of "
     << kFloorTable << " over the asymptotic range (its truncation error is far below it there): gas "
     << floor_text(GasKind::frictional_gas) << ", bed " << floor_text(GasKind::settling_bed) << ".\n\n";
  md << "Without contact events the closure is bounded by about N_onsets kn (v dt)^2 / 6 / turnover at 0.1 "
        "of the "
        "critical step (N_onsets from classic-rk4+events, v the rms speed at the start): gas "
     << kit::sci(bound["gas"]) << ", bed " << kit::sci(bound["bed"]) << "; measured for classic-rk4: gas "
     << closure("gas/classic-rk4") << ", bed " << closure("bed/classic-rk4") << "; central difference: gas "
     << closure("gas/cd-extrapolated") << ", bed " << closure("bed/cd-extrapolated") << ".\n\n";
  md << "| integrator | q | gas order | gas order against steps | gas closure at 0.1 dt_crit | bed order | "
        "bed order against steps | bed closure at 0.1 dt_crit |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (const kit::IntegratorCase& ic : cases) {
    md << "| " << ic.label << " | " << ic.formal_order;
    for (const char* s : {"gas/", "bed/"})
      md << " | " << order(s + ic.label, false) << " | " << order(s + ic.label, true) << " | "
         << closure(s + ic.label);
    md << " |\n";
  }
  md << "\nLong run, " << long_steps
     << " steps of the gas at 0.1 of the critical step, and adaptive "
        "Dormand-Prince 5(4) at rtol 1e-6 over "
     << t_end
     << " s (wall-clock times against central difference: `many_body_timing.csv`):\n\n| scene | integrator | "
        "closure | steps | rejected | event restarts | events located | unlocated switches | RHS per "
        "accepted "
        "step |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  for (const Extra& e : extras) {
    md << "| " << e.scene << " | " << e.label << " | " << kit::sci(e.sample.closure) << " | "
       << e.sample.steps << " | " << e.sample.rejected << " | " << e.sample.restarts << " | "
       << e.sample.events << " | " << e.sample.unlocated << " | "
       << (e.sample.steps > 0 && e.label.rfind("cd-", 0) != 0
               ? kit::fixed(static_cast<double>(e.sample.rhs) / static_cast<double>(e.sample.steps), 2)
               : std::string("-"))
       << (e.sample.failure.empty() ? "" : " (failed: " + e.sample.failure.substr(0, 60) + ")") << " |\n";
  }
  md << "\nFigure: `many_body.png` (closure against dt, the effective step and RHS evaluations, gas and "
        "bed). "
        "Outputs: "
        "`many_body.csv`, `long_run.csv`, `series/many_*.csv`.\n";
  return md.str();
}

}  // namespace dem2d::studies
