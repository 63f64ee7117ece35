// dem2d-sweep (studies/sweep/) and the case queue under mpirun (studies/queue/).
//
// Physics of the sweep deck: two equal discs (r = 10 mm, rho = 2650 kg/m^3, m = rho pi r^2) meet head on at
// +-0.1 m/s with no gravity, no friction and no tension clipping; linear spring kn = 1e6 N/m and dashpot of
// damping ratio zeta (of the effective mass m* = m/2). After the contact they fly apart with the relative
// speed scaled by the restitution e = exp(-pi zeta / sqrt(1 - zeta^2)) (docs/verification.md sec. 1), so
// the kinetic energy of the case's last history row is e^2 E_k0, E_k0 = m v0^2. Held to 1% of e^2: with
// dt = 0.01 dt_crit (about 300 steps per contact) central difference misses e by a few 1e-3, the onset and
// separation falling inside a step (docs/verification.md sec. 1, order of accuracy).
//
// What else is held: the sweep runs every case of the product (the first --vary slowest) into its own
// case_NNNN and one sweep.csv row per case; a case stopped by run.max_energy_error (exit 3) is reported with
// its message while the others run; a rerun skips the cases done and refuses a changed definition; bad
// input (an unknown key with "did you mean", a refused value, an empty list, a dt above the critical step)
// exits 2 naming it and writes nothing; and mpirun -np 2 gives the serial bytes, for a sweep and for the
// convergence study, except the wall-clock files (timing.csv, timing.txt) and the cases' dem2d.out; with
// run.threads = 0 each of two ranks gives its cases half the cores.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "program_run.hpp"
#include "sweep_definition.hpp"
#include "sweep_table.hpp"

namespace {

namespace fs = std::filesystem;
using dem2d::testing::csv_rows;
using dem2d::testing::ProgramRun;
using dem2d::testing::run_command;
using dem2d::testing::slurp;
using dem2d::testing::temp_dir;

const std::string kBin = std::string(DEM2D_BINARY_DIR) + "/bin/";

// The two-disc impact deck in dir (impact.ini, bodies.csv); returns the config's path.
fs::path impact_deck(const fs::path& dir) {
  fs::create_directories(dir);
  std::ofstream(dir / "bodies.csv") << "body,shape,x,y,radius,vx,vy\n"
                                    << "1,circle,-0.0105,0,0.01,0.1,0\n"
                                    << "2,circle,0.0105,0,0.01,-0.1,0\n";
  std::ofstream(dir / "impact.ini") << "[run]\nt_end = 0.012\ndt_factor = 0.01\noutput_every = 100\n"
                                    << "[domain]\nxmin = -1\nxmax = 1\nymin = -1\nymax = 1\n"
                                    << "[gravity]\ny = 0\n"
                                    << "[material]\nnormal_stiffness = 1e6\nshear_stiffness = 0\n"
                                    << "friction_angle = 0\nclip_tension = false\n"
                                    << "[bodies]\nfile = bodies.csv\n";
  return dir / "impact.ini";
}

const std::string kVary =
    " --vary material.normal_damping_ratio=0,0.1,0.3 --vary run.max_energy_error=0,1e-30";

ProgramRun sweep(const fs::path& config, const std::string& args, const fs::path& log,
                 const std::string& launcher = "") {
  return run_command(launcher + kBin + "dem2d-sweep " + config.string() + " " + args, log);
}

// mpirun for two ranks on any machine, as root too (OpenMPI refuses root without the flag). Under
// AddressSanitizer OpenMPI's memory patcher would overwrite the sanitizer's entry points (a known
// incompatibility: it is turned off) and its initialisation leaves memory LeakSanitizer reports (off for the
// ranks; the serial runs of the same programs, which never start MPI, keep it).
std::string mpirun2() {
  // Shared-memory messages without the single-copy path, which containers without ptrace rights refuse.
  const std::string launch =
      "mpirun --allow-run-as-root --oversubscribe --bind-to none --mca btl_vader_single_copy_mechanism none "
      "-np 2 ";
#ifdef __SANITIZE_ADDRESS__
  return "OMPI_MCA_memory=^patcher ASAN_OPTIONS=detect_leaks=0 " + launch;
#else
  return launch;
#endif
}

// Every file under a and b, relative path -> bytes, leaving out the given file names.
std::map<std::string, std::string> tree(const fs::path& root, const std::set<std::string>& leave_out) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file() && !leave_out.count(e.path().filename().string()))
      out[fs::relative(e.path(), root).string()] = slurp(e.path());
  return out;
}

void expect_same_tree(const fs::path& a, const fs::path& b, const std::set<std::string>& leave_out) {
  const auto ta = tree(a, leave_out), tb = tree(b, leave_out);
  ASSERT_FALSE(ta.empty()) << a;
  std::set<std::string> names;
  for (const auto& [k, v] : ta) names.insert(k);
  for (const auto& [k, v] : tb) names.insert(k);
  for (const std::string& n : names) {
    ASSERT_TRUE(ta.count(n) && tb.count(n)) << n << " is in one tree only";
    EXPECT_TRUE(ta.at(n) == tb.at(n)) << n << " differs";
  }
}

TEST(SweepDefinition, ProductZipAndBracketedValues) {
  using dem2d::sweep::parse_vary;
  dem2d::sweep::SweepDefinition d;
  d.varied = {parse_vary("a.x=1,2"), parse_vary("b.y=[0,500], [0,1000,2000] ,3")};
  ASSERT_EQ(d.varied[1].values, (std::vector<std::string>{"0,500", "0,1000,2000", "3"}));
  ASSERT_EQ(d.case_count(), 6u);
  // The first --vary slowest.
  EXPECT_EQ(d.case_values(0), (std::vector<std::string>{"1", "0,500"}));
  EXPECT_EQ(d.case_values(2), (std::vector<std::string>{"1", "3"}));
  EXPECT_EQ(d.case_values(3), (std::vector<std::string>{"2", "0,500"}));
  EXPECT_EQ(d.case_assignments(4).back(), "b.y=0,1000,2000");
  EXPECT_EQ(dem2d::sweep::case_name(4), "case_0005");
  // The definition text writes bracketed values back so that parse_vary reads them unchanged.
  EXPECT_NE(d.definition_text().find("vary = b.y=[0,500],[0,1000,2000],3\n"), std::string::npos);
  d.varied = {parse_vary("a.x=1,2,3"), parse_vary("b.y=4,5,6")};
  d.zip = true;
  ASSERT_EQ(d.case_count(), 3u);
  EXPECT_EQ(d.case_values(1), (std::vector<std::string>{"2", "5"}));
  for (const std::string bad : {"a.x=", "a.x=1,,2", "a.x=1,", "a.x=[1,2", "a.x=1]", "a.x=[1]2", "ax=1"})
    EXPECT_THROW(parse_vary(bad), std::runtime_error) << bad;
  d.varied = {parse_vary("a.x=1,2"), parse_vary("b.y=1")};
  EXPECT_THROW(d.check(), std::runtime_error);  // --zip with lists of unequal length
}

TEST(Sweep, EveryCaseMatchesTheRestitutionClosedFormAndAFailingCaseIsReported) {
  const fs::path dir = temp_dir("dem2d_sweep", "restitution");
  const fs::path out = dir / "out";
  const ProgramRun r =
      sweep(impact_deck(dir),
            kVary + " --output " + out.string() + " --plot y=kinetic,x=material.normal_damping_ratio",
            dir / "log.txt");
  EXPECT_EQ(r.exit_code, 1) << r.output;  // some case failed
  const auto rows = csv_rows(out / "sweep.csv");
  ASSERT_EQ(rows.size(), 6u) << r.output;
  const double mass = 2650.0 * M_PI * 0.01 * 0.01, ke0 = mass * 0.1 * 0.1;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& row = rows[i];
    EXPECT_EQ(row.at("case"), dem2d::sweep::case_name(i));
    EXPECT_TRUE(fs::exists(out / row.at("case") / "history.csv"));
    const double zeta = std::stod(row.at("material.normal_damping_ratio"));
    EXPECT_EQ(zeta, (std::vector<double>{0, 0, 0.1, 0.1, 0.3, 0.3})[i]);
    if (row.at("run.max_energy_error") == "0") {
      ASSERT_EQ(row.at("exit_status"), "0") << row.at("line");
      const double e = std::exp(-M_PI * zeta / std::sqrt(1.0 - zeta * zeta));
      EXPECT_NEAR(std::stod(row.at("kinetic")) / (e * e * ke0), 1.0, 0.01) << "zeta " << zeta;
    } else {
      EXPECT_EQ(row.at("exit_status"), "3") << row.at("line");
      EXPECT_NE(row.at("line").find("above run.max_energy_error = 1e-30"), std::string::npos)
          << row.at("line");
    }
  }
  EXPECT_NE(
      r.output.find("case_0002 (material.normal_damping_ratio = 0, run.max_energy_error = 1e-30) failed"),
      std::string::npos)
      << r.output;
  const std::string png = slurp(out / "sweep_kinetic_vs_material.normal_damping_ratio.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  fs::remove_all(dir);
}

// The keys of a named section vary like any other: both discs are of material rock ([material.rock],
// docs/model.md), whose damping ratio is swept, so each case's kinetic energy follows e(zeta)^2 E_k0 as
// above (the default material, which no body uses, keeps zeta = 0); a misspelled named key is refused
// with "did you mean" before anything runs.
TEST(Sweep, KeysOfANamedMaterialVaryAndFollowTheRestitutionClosedForm) {
  const fs::path dir = temp_dir("dem2d_sweep", "named");
  const fs::path config = impact_deck(dir);
  std::ofstream(dir / "bodies.csv") << "body,shape,x,y,radius,vx,vy,material\n"
                                    << "1,circle,-0.0105,0,0.01,0.1,0,rock\n"
                                    << "2,circle,0.0105,0,0.01,-0.1,0,rock\n";
  std::ofstream(config, std::ios::app) << "[material.rock]\nnormal_stiffness = 1e6\nshear_stiffness = 0\n"
                                       << "friction_angle = 0\nclip_tension = false\n";
  std::ofstream(config, std::ios::app) << "[material]\nnormal_damping_ratio = 0\n";
  const fs::path out = dir / "out";
  const ProgramRun r = sweep(
      config, "--vary material.rock.normal_damping_ratio=0,0.3 --output " + out.string(), dir / "log.txt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rows = csv_rows(out / "sweep.csv");
  ASSERT_EQ(rows.size(), 2u) << r.output;
  const double mass = 2650.0 * M_PI * 0.01 * 0.01, ke0 = mass * 0.1 * 0.1;
  for (const auto& row : rows) {
    const double zeta = std::stod(row.at("material.rock.normal_damping_ratio"));
    const double e = std::exp(-M_PI * zeta / std::sqrt(1.0 - zeta * zeta));
    EXPECT_NEAR(std::stod(row.at("kinetic")) / (e * e * ke0), 1.0, 0.01) << "zeta " << zeta;
  }
  const ProgramRun bad =
      sweep(config, "--vary material.rock.normal_damping_rato=0,0.3 --output " + (dir / "bad").string(),
            dir / "log_bad.txt");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("did you mean 'material.rock.normal_damping_ratio'"), std::string::npos)
      << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad"));
  fs::remove_all(dir);
}

TEST(Sweep, RerunSkipsDoneCasesAndRefusesAnotherDefinition) {
  const fs::path dir = temp_dir("dem2d_sweep", "resume");
  const fs::path out = dir / "out", config = impact_deck(dir);
  ASSERT_EQ(sweep(config, kVary + " --output " + out.string(), dir / "log1.txt").exit_code, 1);
  const std::string csv = slurp(out / "sweep.csv");
  fs::remove(out / "case_0003" / "status.txt");  // as if the sweep had been cut off during case 3
  const ProgramRun again = sweep(config, kVary + " --output " + out.string(), dir / "log2.txt");
  EXPECT_EQ(again.exit_code, 1) << again.output;
  EXPECT_NE(again.output.find("6 cases (5 done before)"), std::string::npos) << again.output;
  EXPECT_EQ(slurp(out / "timing.csv").find("case_0001"), std::string::npos);  // only case 3 ran
  EXPECT_NE(slurp(out / "timing.csv").find("case_0003,0,"), std::string::npos);
  EXPECT_EQ(slurp(out / "sweep.csv"), csv);
  const ProgramRun other = sweep(config,
                                 " --vary material.normal_damping_ratio=0,0.1,0.4 --vary "
                                 "run.max_energy_error=0,1e-30 --output " +
                                     out.string(),
                                 dir / "log3.txt");
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.output.find("holds another sweep"), std::string::npos) << other.output;
  EXPECT_NE(other.output.find("material.normal_damping_ratio=0,0.1,0.4"), std::string::npos) << other.output;
  EXPECT_EQ(slurp(out / "sweep.csv"), csv);
  fs::remove_all(dir);
}

TEST(Sweep, BadInputExitsTwoNamingTheCulpritAndWritesNothing) {
  const fs::path dir = temp_dir("dem2d_sweep", "bad");
  const fs::path config = impact_deck(dir);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--vary material.frction_angle=10,20", "did you mean 'material.friction_angle'"},
      {"--vary material.friction_angle=10,95", "material.friction_angle = 95 is not allowed"},
      {"--vary material.friction_angle=", "the list of values is empty"},
      {"--vary run.dt=1e-6,1e-2", "run.dt, value '1e-2'"},
      {"--vary generate.snapshots=[0,500],[0,1000", "a '[' without its ']'"},
      {"--vary material.friction_angle=1,2 --vary run.seed=1,2,3 --zip", "--zip needs lists of one length"},
      {"--vary run.output=a,b", "dem2d-sweep sets run.output itself"},
      {"--vary run.seed=1,2 --plot y=kinetc,x=run.seed", "y = kinetc is not a column"},
  };
  for (const auto& [args, expected] : cases) {
    const fs::path out = dir / "out";
    const ProgramRun r = sweep(config, args + " --output " + out.string(), dir / "log.txt");
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
  fs::remove_all(dir);
}

TEST(Sweep, MpiRunGivesTheSerialBytes) {
  const fs::path dir = temp_dir("dem2d_sweep", "mpi");
  const fs::path config = impact_deck(dir);
  const std::string args = kVary + " --plot y=kinetic,x=material.normal_damping_ratio --output ";
  const ProgramRun serial = sweep(config, args + (dir / "serial").string(), dir / "serial.txt");
  ASSERT_EQ(serial.exit_code, 1) << serial.output;
  const ProgramRun mpi = sweep(config, args + (dir / "mpi").string(), dir / "mpi.txt", mpirun2());
  ASSERT_NE(mpi.output.find("6 cases (0 done before), 2 ranks"), std::string::npos) << mpi.output;
  EXPECT_NE(mpi.output.find("rank 1"), std::string::npos) << mpi.output;  // the closing busy-time line
  expect_same_tree(dir / "serial", dir / "mpi", {"timing.csv", "dem2d.out"});
  // run.threads = 0 (the deck's default): a case gets its rank's share of the cores, so two unbound ranks
  // (--bind-to none) get half of what the single rank got.
  auto threads_of = [](const fs::path& case_dir) {
    const std::string text = slurp(case_dir / "dem2d.out");
    const auto at = text.find("--run.threads=");
    return at == std::string::npos ? -1 : std::stoi(text.substr(at + 14));
  };
  const int serial_threads = threads_of(dir / "serial" / "case_0001");
  ASSERT_GE(serial_threads, 1);
  EXPECT_EQ(threads_of(dir / "mpi" / "case_0001"), std::max(1, serial_threads / 2));
  fs::remove_all(dir);
}

// The convergence study split into its 680 --quick cases: the same bytes on two ranks as on one.
TEST(Studies, ConvergenceQuickOnTwoRanksGivesTheSerialBytes) {
  const fs::path dir = temp_dir("dem2d_study", "mpi");
  fs::create_directories(dir);
  for (const std::string& launcher : {std::string(), mpirun2()}) {
    const fs::path out = dir / (launcher.empty() ? "serial" : "mpi");
    const ProgramRun r = run_command(
        launcher + kBin + "dem2d-study convergence --quick --output " + out.string(), out.string() + ".txt");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  expect_same_tree(dir / "serial", dir / "mpi", {"timing.txt"});
  fs::remove_all(dir);
}

}  // namespace
