// The convergence, timestep and energy studies (studies/*_study.cpp) in their --quick form, run
// through the dem2d-study binary into a temporary directory; their CSV tables are checked for the
// properties the theory claims (docs/verification.md sec. 1 and 2):
//   * convergence: classic RK4 with located events restores order 4 on the head-on impact, damped
//     and undamped (observed >= 3.5); without events the contact is felt from the end of the step in
//     which it began and until the end of the one in which it ended, and on the damped impact the
//     missed dashpot impulse reduces the order (< 3); the extrapolated dashpot of central difference is
//     more accurate than the lagged one at the common dt. With events every table runs (no failed run
//     anywhere in the study) and shows its formal order q on (a), within 0.5, unless its error is
//     already at the round-off floor (no order measurable: then the error at the common dt is below
//     1e-9); the packing (c) is run with contact events and with every event located too. With every
//     event located (+all) every switch of the damped packing is located (no unlocated switch at any dt:
//     the slide-to-stick margin takes the cap's whole rate, docs/integrators.md), and classic RK4 and
//     Dormand-Prince show their formal order at the end within 0.3 (measured 4.01 and 5.03; with the
//     cap's rate without its dashpot part 1.54 and 1.62).
//   * timestep: on the undamped lattice omega_max dt_max = 2 sqrt 2 for classic RK4 and 2 for
//     central difference, each within 10%.
//   * energy: every output is written; the long elastic runs cover every integrator of the ledger
//     part; the elastic central-difference run stays within 1% of E0. Many bodies (part 3): with contact
//     events the ledger of classic-rk4 closes within its local error, (dt omega)^4-small, so below central
//     difference's second-order kink error at the same dt (0.1 of the critical step) by at least 10x, on
//     the gas and the bed, in every run and in the long run; without contact events classic-rk4 is held
//     by the unbooked onset energy kn (v dt)^2 / 6 and stays within 10x of central difference's error
//     (the same kink, docs/integrators.md).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "program_run.hpp"

namespace {

namespace fs = std::filesystem;

using dem2d::testing::csv_rows;
using dem2d::testing::slurp;

fs::path run_study(const std::string& name) {
  const fs::path out = fs::temp_directory_path() / ("dem2d_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const fs::path log = out.string() + ".log";
  const std::string cmd = std::string(DEM2D_BINARY_DIR) + "/bin/dem2d-study " + name + " --quick --output " +
                          out.string() + " > " + log.string() + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << slurp(log);
  return out;
}

void expect_png(const fs::path& p) {
  const std::string bytes = slurp(p);
  ASSERT_GT(bytes.size(), 5000u) << p;
  EXPECT_EQ(bytes.substr(1, 3), "PNG") << p;
}

TEST(Studies, ConvergenceQuickShowsEventsRestoreOrder) {
  const fs::path out = run_study("convergence");
  expect_png(out / "a_impact_damped_restitution.png");
  EXPECT_NE(slurp(out / "summary.md").find("## Reading"), std::string::npos);
  std::map<std::string, double> order;
  for (const auto& r : csv_rows(out / "orders.csv"))
    if (r.at("problem") == "a_impact_damped" && r.at("metric") == "restitution")
      order[r.at("integrator")] = std::stod(r.at("observed_order"));
  ASSERT_TRUE(order.count("classic-rk4+events") && order.count("classic-rk4") && order.count("cd-lagged"));
  EXPECT_GE(order["classic-rk4+events"], 3.5);
  int event_cases = 0;
  bool packing_with_events = false, packing_with_all = false;
  double error_extrapolated = 0.0, error_lagged = 0.0;
  for (const auto& r : csv_rows(out / "orders.csv")) {
    const std::string& label = r.at("integrator");
    if (r.at("problem") == "c_packing" && label == "classic-rk4+events") packing_with_events = true;
    if (r.at("problem") == "c_packing" && label == "classic-rk4+all") packing_with_all = true;
    if (r.at("problem") == "a_impact_damped" && r.at("metric") == "restitution") {
      if (label == "cd-extrapolated") error_extrapolated = std::stod(r.at("error_at_common_dt"));
      if (label == "cd-lagged") error_lagged = std::stod(r.at("error_at_common_dt"));
    }
    const bool impact = r.at("problem") == "a_impact_damped" || r.at("problem") == "a_impact_undamped";
    if (!impact || r.at("metric") != "restitution" || label.size() < 7 ||
        label.compare(label.size() - 7, 7, "+events") != 0)
      continue;
    ++event_cases;
    const double q = std::stod(r.at("formal_order")), observed = std::stod(r.at("observed_order"));
    // An event is placed on ARKODE's dense output, a Hermite interpolant of degree min(q - 1, 5)
    // (ARK_INTERP_MAX_DEGREE), so no table shows more than order 6 on (a) (FEHLBERG_13_7_8, q = 8).
    if (std::isfinite(observed)) {
      EXPECT_GE(observed, std::min(q, 6.0) - 0.5) << r.at("problem") << " " << label;
    } else {
      EXPECT_LT(std::stod(r.at("error_at_common_dt")), 1e-9) << r.at("problem") << " " << label;
    }
    if (label == "classic-rk4+events") {
      EXPECT_GE(observed, 3.5) << r.at("problem");
    }
  }
  EXPECT_EQ(event_cases, 2 * 19);  // 15 SUNDIALS tables and the project's 4, dashpot off and on
  EXPECT_TRUE(packing_with_events);
  EXPECT_TRUE(packing_with_all);
  std::map<std::string, double> packing_all;
  for (const auto& r : csv_rows(out / "orders.csv"))
    if (r.at("problem") == "c_packing" && r.at("metric") == "final_position")
      packing_all[r.at("integrator")] = std::stod(r.at("observed_order"));
  EXPECT_NEAR(packing_all["classic-rk4+all"], 4.0, 0.3);
  EXPECT_NEAR(packing_all["DORMAND_PRINCE_7_4_5+all"], 5.0, 0.3);
  int packing_all_runs = 0;
  for (const auto& r : csv_rows(out / "convergence.csv")) {
    EXPECT_EQ(r.at("failure"), "\"\"")
        << r.at("problem") << " " << r.at("integrator") << " dt " << r.at("dt_s");
    const std::string& label = r.at("integrator");
    if (r.at("problem") != "c_packing" || label.size() < 4 || label.compare(label.size() - 4, 4, "+all") != 0)
      continue;
    ++packing_all_runs;
    EXPECT_EQ(r.at("unlocated_switches"), "0") << label << " dt " << r.at("dt_s");
  }
  EXPECT_GT(packing_all_runs, 0);
  EXPECT_LT(order["classic-rk4"], 3.0);
  EXPECT_GT(error_extrapolated, 0.0);
  EXPECT_LT(error_extrapolated, error_lagged);
}

TEST(Studies, TimestepQuickMatchesImaginaryAxisIntervals) {
  const fs::path out = run_study("timestep");
  expect_png(out / "stability.png");
  std::map<std::string, double> measured;
  for (const auto& r : csv_rows(out / "timestep.csv"))
    if (r.at("lattice") == "undamped") measured[r.at("integrator")] = std::stod(r.at("measured_omega_dt"));
  EXPECT_NEAR(measured.at("classic-rk4") / (2.0 * std::sqrt(2.0)), 1.0, 0.10);
  EXPECT_NEAR(measured.at("cd-extrapolated") / 2.0, 1.0, 0.10);
  EXPECT_NEAR(measured.at("cd-lagged") / 2.0, 1.0, 0.10);
}

TEST(Studies, EnergyQuickWritesOutputsAndCentralDifferenceStaysClose) {
  const fs::path out = run_study("energy");
  expect_png(out / "energy.png");
  double worst = 0.0;
  int rows = 0;
  for (const auto& r : csv_rows(out / "energy_drift.csv"))
    if (r.at("integrator") == "cd-extrapolated") {
      worst = std::max(worst, std::abs(std::stod(r.at("energy_error_over_e0"))));
      ++rows;
    }
  EXPECT_GT(rows, 100);
  EXPECT_LT(worst, 0.01);
  std::set<std::string> long_runs, ledger_runs;
  for (const auto& r : csv_rows(out / "energy_drift.csv")) long_runs.insert(r.at("integrator"));
  for (const auto& r : csv_rows(out / "ledger_residual.csv")) ledger_runs.insert(r.at("integrator"));
  EXPECT_EQ(ledger_runs.size(), 21u);  // central difference x 2, 15 SUNDIALS tables, the project's 4
  EXPECT_EQ(long_runs, ledger_runs);

  expect_png(out / "many_body.png");
  std::map<std::string, double> closure;  // "scene/integrator" at 0.1 of the critical step
  for (const auto& r : csv_rows(out / "many_body.csv")) {
    EXPECT_EQ(r.at("failure"), "\"\"") << r.at("scene") << "/" << r.at("integrator");  // quoted, empty
    if (std::stod(r.at("dt_over_critical")) == 0.1)
      closure[r.at("scene") + "/" + r.at("integrator")] = std::stod(r.at("closure"));
  }
  for (const std::string scene : {"gas", "bed"}) {
    const double cd = closure.at(scene + "/cd-extrapolated");
    EXPECT_LT(closure.at(scene + "/classic-rk4+events"), 0.1 * cd) << scene;
    EXPECT_LT(closure.at(scene + "/classic-rk4"), 10.0 * cd) << scene;
    EXPECT_GT(closure.at(scene + "/classic-rk4"), 0.1 * cd) << scene;
  }
  std::map<std::string, double> long_run;
  for (const auto& r : csv_rows(out / "long_run.csv"))
    if (r.at("scene") == "gas long run") long_run[r.at("integrator")] = std::stod(r.at("closure"));
  EXPECT_LT(long_run.at("classic-rk4+events"), 0.1 * long_run.at("cd-extrapolated"));
}

// Bad input: the closed-form studies take no config keys, so an override is refused (exit 2, the
// argument named) and nothing is written.
TEST(Studies, FixedStudiesRefuseOverridesAndWriteNothing) {
  for (const std::string name : {"convergence", "timestep", "energy"}) {
    const fs::path out =
        fs::temp_directory_path() / ("dem2d_test_refuse_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(out);
    const fs::path log = out.string() + ".log";
    const std::string cmd = std::string(DEM2D_BINARY_DIR) + "/bin/dem2d-study " + name +
                            " --quick --output " + out.string() + " --run.dt=1e-4 > " + log.string() +
                            " 2>&1";
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << name;
    EXPECT_EQ(WEXITSTATUS(status), 2) << name;
    EXPECT_NE(slurp(log).find("--run.dt=1e-4"), std::string::npos) << slurp(log);
    EXPECT_FALSE(fs::exists(out)) << name;
  }
}

}  // namespace
