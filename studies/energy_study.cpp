// The energy study: long-run energy conservation and the convergence of the energy ledger.
//
// Physics. A gas of 20 discs (r = 10 mm, kn = 1e6 N/m) in a 0.5 m walled box under gravity, started on a
// grid with random velocities of up to 1 m/s. Part 1, elastic and frictionless (zeta = 0, ks = 0,
// mu = 0): E_k + E_p + E_s is a constant of the exact motion (VERIFICATION.md sec. 4), so
// energy_error / E0 is the scheme's own error. 1e5 steps at omega_c dt = 0.2 (--quick: 5e3), with
// omega_c = sqrt(2 kn / m). Drift rate: least-squares slope of energy_error / E0 against time.
// Part 2, with damping (zeta_n = 0.1) and friction (30 deg, ks = kn / 2): the ledger
// E_k + E_p + E_s + D_d + D_s - W_ext = E0 holds for the exact motion; the residual |energy_error| / E0
// at t = 0.1 s is measured against dt (omega_c dt = 0.31 / 2^k) and its observed order fitted.
//
// Expected (issue 5): central difference (symplectic for the conservative part) keeps the energy
// error bounded with no drift; RK schemes drift (dissipate or gain) at a rate falling with their
// order; forward Euler and 2-stage order-2 methods gain energy. The residual of part 2 falls with
// dt at about the order the collisions' kinks allow (1-2 without events).
#include <filesystem>
#include <random>

#include "convergence/study_kit.hpp"
#include "study.hpp"
#include "study_figures.hpp"

namespace dem2d::studies {

namespace {

namespace fs = std::filesystem;

struct Gas {
  kit::SceneBuilder sb;
  double omega_c = 0.0;
};

void build_gas(Gas& g, bool dissipative) {
  Scene& sc = g.sb.scene;
  Material& m = sc.material;
  m.normal_stiffness_n_m = 1e6;
  m.shear_stiffness_n_m = dissipative ? 5e5 : 0.0;
  m.friction_angle_deg = dissipative ? 30.0 : 0.0;
  m.normal_damping_ratio = dissipative ? 0.1 : 0.0;
  sc.gravity_m_s2 = {0.0, -9.81};
  sc.domain = {0.0, 0.5, 0.0, 0.5};
  std::mt19937_64 rng(77);
  auto uniform = [&] { return static_cast<double>(rng() >> 11) * 0x1p-53 * 2.0 - 1.0; };
  const double r = 0.01;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 5; ++i) g.sb.disc({0.05 + 0.1 * i, 0.05 + 0.1 * j}, r, {uniform(), uniform()});
  sc.finalize();
  g.omega_c = std::sqrt(2.0 * m.normal_stiffness_n_m / (m.density_kg_m3 * M_PI * r * r));
}

bool long_run_case(const kit::IntegratorCase& c) {
  for (const char* l : {"cd-extrapolated", "forward-euler", "explicit-midpoint", "ssprk3", "classic-rk4",
                        "BOGACKI_SHAMPINE_4_2_3", "ZONNEVELD_5_3_4", "DORMAND_PRINCE_7_4_5", "VERNER_8_5_6"})
    if (c.label == l) return true;
  return false;
}

int run_energy(const StudyOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path out = options.output_dir;
  fs::create_directories(out / "series");
  const std::vector<kit::IntegratorCase> all = kit::integrator_cases(false);
  std::vector<kit::IntegratorCase> longs;
  for (const auto& c : all)
    if (long_run_case(c)) longs.push_back(c);
  const std::uint64_t long_steps = options.quick ? 5000 : 100000;
  const int levels = options.quick ? 3 : 4;
  const double ledger_time = options.quick ? 0.05 : 0.1;

  // Part 1: long elastic runs.
  struct LongResult {
    std::vector<double> t, err;
    double drift = 0.0, max_abs = 0.0, e0 = 0.0;
    std::string failure;
  };
  std::vector<LongResult> lr(longs.size());
  std::cout << "dem2d-study energy: " << longs.size() << " long runs of " << long_steps << " steps, "
            << all.size() << " integrators x " << levels << " dt for the ledger\n"
            << std::flush;
  kit::run_cases("energy (long runs)", longs.size(), [&](std::size_t i) {
    Gas g;
    build_gas(g, false);
    StepperChoice c = longs[i].choice;
    c.dt_s = 0.2 / g.omega_c;
    LongResult& r = lr[i];
    try {
      auto st = make_stepper(g.sb.scene, g.sb.state(), c);
      r.e0 = st->row().total_j();
      const std::uint64_t chunk = long_steps / 400;
      for (std::uint64_t n = 0; n <= long_steps; n += chunk) {
        if (n) st->advance_to(n);
        const LedgerRow row = st->row();
        r.t.push_back(row.time_s);
        r.err.push_back(row.energy_error_j / r.e0);
        r.max_abs = std::max(r.max_abs, std::abs(r.err.back()));
        if (std::abs(r.err.back()) > 10.0) throw std::runtime_error("energy error > 10 E0");
      }
    } catch (const std::exception& e) {
      r.failure = e.what();
    }
    // Least-squares slope of err against t.
    double st = 0, se = 0, stt = 0, ste = 0;
    const double n = static_cast<double>(r.t.size());
    for (std::size_t k = 0; k < r.t.size(); ++k)
      st += r.t[k], se += r.err[k], stt += r.t[k] * r.t[k], ste += r.t[k] * r.err[k];
    r.drift = r.t.size() > 2 ? (n * ste - st * se) / (n * stt - st * st) : std::nan("");
  });

  // Part 2: ledger residual against dt.
  struct LedgerResult {
    std::vector<double> dt, residual;
    std::vector<long> rhs;
    double order = 0.0;
  };
  std::vector<LedgerResult> led(all.size());
  kit::run_cases("energy (ledger)", all.size(), [&](std::size_t i) {
    Gas g;
    build_gas(g, true);
    for (int l = 0; l < levels; ++l) {
      StepperChoice c = all[i].choice;
      const std::uint64_t steps = static_cast<std::uint64_t>(std::llround(ledger_time * g.omega_c / 0.31))
                                  << l;
      c.dt_s = ledger_time / static_cast<double>(steps);
      double res = std::nan("");
      long rhs = 0;
      try {
        auto st = make_stepper(g.sb.scene, g.sb.state(), c);
        const double e0 = st->row().total_j();
        st->advance_to(steps);
        res = std::abs(st->row().energy_error_j) / e0;
        rhs = kit::rhs_evaluations(*st);
      } catch (const std::exception&) {
      }
      led[i].dt.push_back(c.dt_s);
      led[i].residual.push_back(res);
      led[i].rhs.push_back(rhs);
    }
    led[i].order = kit::observed_order(led[i].dt, led[i].residual, 1e-14, 3);
  });

  // CSVs, figures, summary.
  plots::Panel drift_panel, ledger_panel;
  drift_panel.title = "elastic gas: energy error / E0 over time";
  drift_panel.xlabel = "t (s)";
  drift_panel.ylabel = "energy error / E0";
  ledger_panel.title = "damped, frictional gas: |ledger residual| / E0 at the end";
  ledger_panel.xlabel = "dt (s)";
  ledger_panel.ylabel = "|residual| / E0";
  ledger_panel.log_x = ledger_panel.log_y = true;
  std::ostringstream raw, table1, table2;
  raw.precision(10);
  raw << "integrator,time_s,energy_error_over_e0\n";
  table1 << "| integrator | drift rate (1/s) | max abs error / E0 | final error / E0 | note "
            "|\n|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < longs.size(); ++i) {
    const LongResult& r = lr[i];
    std::ostringstream s;
    s.precision(10);
    s << "time_s,energy_error_over_e0\n";
    for (std::size_t k = 0; k < r.t.size(); ++k) {
      s << r.t[k] << "," << r.err[k] << "\n";
      raw << longs[i].label << "," << r.t[k] << "," << r.err[k] << "\n";
    }
    const std::string csv = (out / "series" / ("drift_" + longs[i].label + ".csv")).string();
    kit::write_file(csv, s.str());
    if (r.max_abs < 1.0) drift_panel.series.push_back({csv, 1, 2, longs[i].label, "lines"});
    table1 << "| " << longs[i].label << " | " << kit::sci(r.drift) << " | " << kit::sci(r.max_abs) << " | "
           << kit::sci(r.err.empty() ? std::nan("") : r.err.back()) << " | "
           << (r.failure.empty() ? std::string()
                                 : "stopped at t = " + kit::sci(r.t.empty() ? 0.0 : r.t.back()) + ": " +
                                       r.failure.substr(0, 60))
           << " |\n";
  }
  kit::write_file(out / "energy_drift.csv", raw.str());
  std::ostringstream lraw;
  lraw.precision(10);
  lraw << "integrator,formal_order,dt_s,rhs_evaluations,residual_over_e0\n";
  table2 << "| integrator | formal q | observed order | residual / E0 at dt = " << kit::sci(led[0].dt[1])
         << " s | at the finest dt |\n|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < all.size(); ++i) {
    std::ostringstream s;
    s.precision(10);
    s << "dt_s,rhs_evaluations,residual_over_e0\n";
    for (std::size_t l = 0; l < led[i].dt.size(); ++l) {
      lraw << all[i].label << "," << all[i].formal_order << "," << led[i].dt[l] << "," << led[i].rhs[l] << ","
           << led[i].residual[l] << "\n";
      if (led[i].residual[l] > 0)
        s << led[i].dt[l] << "," << led[i].rhs[l] << "," << led[i].residual[l] << "\n";
    }
    const std::string csv = (out / "series" / ("ledger_" + all[i].label + ".csv")).string();
    kit::write_file(csv, s.str());
    if (long_run_case(all[i]) || all[i].label == "cd-lagged")
      ledger_panel.series.push_back({csv, 1, 3, all[i].label, "linespoints"});
    table2 << "| " << all[i].label << " | " << all[i].formal_order << " | " << kit::fixed(led[i].order, 2)
           << " | " << kit::sci(led[i].residual[1]) << " | " << kit::sci(led[i].residual.back()) << " |\n";
  }
  kit::write_file(out / "ledger_residual.csv", lraw.str());
  plots::plot_panels({drift_panel, ledger_panel}, 2, (out / "energy.png").string());

  auto lr_of = [&](const std::string& label) -> const LongResult& {
    for (std::size_t i = 0; i < longs.size(); ++i)
      if (longs[i].label == label) return lr[i];
    throw std::logic_error(label);
  };
  auto led_of = [&](const std::string& label) {
    for (std::size_t i = 0; i < all.size(); ++i)
      if (all[i].label == label) return led[i].order;
    return std::nan("");
  };
  const double elapsed = kit::seconds_since(t0);
  std::ostringstream md;
  md << "# Energy study\n\n"
     << (options.quick ? "**Quick form (--quick): 5e3 steps and 3 dt levels.**\n\n" : "")
     << "Configuration: 20 discs r = 10 mm, kn = 1e6 N/m, box 0.5 m x 0.5 m, gravity, random velocities <= 1 "
        "m/s. "
        "Part 1: elastic, frictionless, "
     << long_steps
     << " steps at omega_c dt = 0.2 (dt = " << kit::sci(0.2 / std::sqrt(2e6 / (2650.0 * M_PI * 1e-4)), 3)
     << " s). Part 2: zeta_n = 0.1, friction 30 deg, "
        "ks = kn/2, t = "
     << ledger_time << " s, omega_c dt = 0.31 / 2^k, k < " << levels
     << "; observed order over the 3 finest dt.\n\n"
     << "## Reading (measured)\n\n"
     << "Elastic gas: central difference max |error|/E0 = " << kit::sci(lr_of("cd-extrapolated").max_abs)
     << " with a fitted drift of " << kit::sci(lr_of("cd-extrapolated").drift) << " /s; classic-rk4 "
     << kit::sci(lr_of("classic-rk4").max_abs) << " (drift " << kit::sci(lr_of("classic-rk4").drift)
     << " /s); Dormand-Prince " << kit::sci(lr_of("DORMAND_PRINCE_7_4_5").max_abs) << " (drift "
     << kit::sci(lr_of("DORMAND_PRINCE_7_4_5").drift) << " /s); forward Euler: "
     << (lr_of("forward-euler").failure.empty() ? "max " + kit::sci(lr_of("forward-euler").max_abs)
                                                : "stopped, " + lr_of("forward-euler").failure.substr(0, 60))
     << ". Whether the central-difference error is bounded is read from the figure and the drift column: the "
        "collisions' kinks leave an O(kn (v dt)^2) error per contact event for every scheme. Ledger residual "
        "order "
        "(damped, frictional): cd-extrapolated "
     << kit::fixed(led_of("cd-extrapolated"), 2) << ", cd-lagged " << kit::fixed(led_of("cd-lagged"), 2)
     << ", classic-rk4 " << kit::fixed(led_of("classic-rk4"), 2) << ", Dormand-Prince "
     << kit::fixed(led_of("DORMAND_PRINCE_7_4_5"), 2) << ".\n\n"
     << "Figure: `energy.png` (left: energy error / E0 over time, runs that exceeded E0 left out; right: "
        "ledger "
        "residual against dt, log-log).\n\n## Part 1: drift\n\n"
     << table1.str() << "\n## Part 2: ledger residual\n\n"
     << table2.str() << "\nRuntime: " << kit::fixed(elapsed, 1) << " s.\n";
  kit::write_file(out / "summary.md", md.str());
  std::cout << "dem2d-study energy: done in " << kit::fixed(elapsed, 1) << " s; "
            << (out / "summary.md").string() << "\n";
  return 0;
}

}  // namespace

DEM2D_REGISTER_STUDY("energy",
                     "energy drift of an elastic gas per integrator; ledger residual order with dissipation",
                     run_energy);

}  // namespace dem2d::studies
