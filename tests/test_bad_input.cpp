// Bad input: every validation path of the dem2d program gives exit code 2, one message naming the key
// or the file line (and column), and writes nothing to the output directory. The table below is the
// one in docs/files.md ("Bad input and its messages").
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "program_run.hpp"

namespace {

namespace fs = std::filesystem;

const char* const kGoodBodies =
    "body,shape,x,y,x2,y2,radius,thickness,vx,vy,omega,fixed,fx,fy,torque\n"
    "1,circle,0.3,0.5,,,0.1,,1,0,0,0,,,\n"
    "2,circle,0.7,0.5,,,0.1,,-1,0,0,0,,,\n";

const char* const kGoodConfig =
    "[run]\nsteps = 10\noutput = OUT\n[bodies]\nfile = bodies.csv\n[gravity]\ny = 0\n";

struct BadCase {
  const char* name;
  std::string config_extra;  // appended to the config (later sections override nothing: keys are new)
  std::string bodies;        // empty: the good bodies file
  std::string args;          // extra command-line arguments
  const char* expected;      // text the message must contain
  std::string config = kGoodConfig;
};

struct Outcome {
  int exit_code = 0;
  std::string stderr_text;
  bool output_written = false;
};

Outcome run_case(const BadCase& c) {
  const fs::path dir = dem2d::testing::scratch_path("dem2d_bad_" + std::string(c.name));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "out";
  std::string config = c.config;
  const auto pos = config.find("OUT");
  if (pos != std::string::npos) config.replace(pos, 3, out.string());
  std::ofstream(dir / "run.ini") << config << c.config_extra;
  std::ofstream(dir / "bodies.csv") << (c.bodies.empty() ? kGoodBodies : c.bodies);
  const fs::path err = dir / "stderr.txt";
  const std::string cmd = std::string(DEM2D_BINARY_DIR) + "/bin/dem2d " + (dir / "run.ini").string() + " " +
                          c.args + " > /dev/null 2> " + err.string();
  const int status = std::system(cmd.c_str());
  Outcome o;
  o.exit_code = WEXITSTATUS(status);
  std::ifstream in(err);
  std::stringstream s;
  s << in.rdbuf();
  o.stderr_text = s.str();
  o.output_written = fs::exists(out);
  return o;
}

const std::string kHeader = "body,shape,x,y,x2,y2,radius,thickness,vx,vy,omega,fixed,fx,fy,torque\n";

std::vector<BadCase> cases() {
  return {
      {"unknown_key", "[material]\nfriction_angel = 30\n", "", "", "did you mean 'material.friction_angle'"},
      {"unknown_override", "", "", "--run.stpes=5", "did you mean 'run.steps'"},
      {"not_a_number", "[material]\ndensity = heavy\n", "", "", "material.density = 'heavy'"},
      {"friction_90", "[material]\nfriction_angle = 90\n", "", "", "material.friction_angle = 90"},
      {"negative_ratio", "[material]\nnormal_damping_ratio = -0.1\n", "", "",
       "material.normal_damping_ratio"},
      {"zero_density", "[material]\ndensity = 0\n", "", "", "material.density = 0"},
      {"negative_stiffness", "[material]\nnormal_stiffness = -5\n", "", "", "material.normal_stiffness = -5"},
      {"domain_x", "[domain]\nxmin = 2\nxmax = 1\n", "", "", "domain.xmin"},
      {"negative_dt", "", "", "--run.dt=-1", "run.dt = -1"},
      {"dt_unstable", "", "", "--run.dt=1", "above the critical time step"},
      {"bad_flag", "", "", "--run.allow_unstable=maybe", "run.allow_unstable = 'maybe'"},
      {"no_steps", "", "", "--run.steps=0", "run.steps = 0"},
      {"missing_bodies", "", "", "--bodies.file=/nonexistent/b.csv", "cannot be opened"},
      {"both_dampings", "[material]\nnormal_damping = 1\nnormal_damping_ratio = 0.1\n", "", "", "both given"},
      {"column_count", "", kHeader + "1,circle,0.3,0.5,,,0.1\n", "", ":2: has 7 columns"},
      {"non_number_cell", "", kHeader + "1,circle,0.3,abc,,,0.1,,,,,,,,\n", "",
       ":2, column 'y': 'abc' is not a number"},
      {"nan_cell", "", kHeader + "1,circle,0.3,0.5,,,nan,,,,,,,,\n", "",
       "column 'radius': 'nan' is not finite"},
      {"unknown_shape", "", kHeader + "1,blob,0.3,0.5,,,0.1,,,,,,,,\n", "", "unknown shape 'blob'"},
      {"polygon_two", "", kHeader + "1,polygon,0.3,0.5,,,,,,,,,,,\n1,polygon,0.4,0.5,,,,,,,,,,,\n", "",
       "at least 3"},
      {"polygon_self_intersecting", "",
       kHeader + "1,polygon,0.3,0.3,,,,,,,,,,,\n1,polygon,0.5,0.5,,,,,,,,,,,\n1,polygon,0.5,0.3,,,,,,,,,,,\n"
                 "1,polygon,0.3,0.5,,,,,,,,,,,\n",
       "", "self-intersecting"},
      {"outside_domain", "", kHeader + "1,circle,3,0.5,,,0.1,,,,,,,,\n", "", "outside the domain"},
      {"deep_overlap", "", kHeader + "1,circle,0.5,0.5,,,0.1,,,,,,,,\n2,circle,0.52,0.5,,,0.1,,,,,,,,\n", "",
       "start overlapped"},
      {"bad_fixed", "", kHeader + "1,circle,0.5,0.5,,,0.1,,,,,2,,,\n", "", "column 'fixed': must be 0 or 1"},
      {"bad_header", "", "body,shape,x,y,colour\n1,circle,0.5,0.5,red\n", "",
       "column 'colour': unknown column"},
      // Named materials and rolling resistance.
      {"negative_mu_r", "[material]\nrolling_friction = -0.1\n", "", "", "material.rolling_friction = -0.1"},
      {"negative_named_mu_r", "[material.steel]\nrolling_friction = -0.2\n", "", "",
       "material.steel.rolling_friction = -0.2"},
      {"local_damping_one", "[material]\nlocal_damping = 1\n", "", "",
       "material.local_damping = 1 is not allowed: a fraction in [0, 1)"},
      {"named_local_damping_negative", "[material.steel]\nlocal_damping = -0.1\n", "", "",
       "material.steel.local_damping = -0.1 is not allowed: a fraction in [0, 1)"},
      {"negative_pair_mu_r",
       "[material.steel]\ndensity = 7800\n[pair.default.steel]\nrolling_friction = -1\n", "", "",
       "pair.default.steel.rolling_friction = -1"},
      {"unknown_body_material", "",
       kHeader.substr(0, kHeader.size() - 1) + ",material\n1,circle,0.5,0.5,,,0.1,,,,,,,,,granite\n", "",
       ":2, column 'material': unknown material 'granite'"},
      {"unknown_pair", "[pair.default.rubber]\nfriction_angle = 20\n", "", "", "'rubber' is not a material"},
      {"both_pair_orders",
       "[material.steel]\ndensity = 7800\n[pair.default.steel]\nfriction_angle = 20\n[pair.steel.default]\n"
       "friction_angle = 25\n",
       "", "", "are both given: they are the same pair"},
      {"unknown_wall_material", "[domain]\nwall_material = ice\n", "", "", "domain.wall_material = ice"},
      {"wall_material_and_stiffness", "[domain]\nwall_material = default\n[material]\nwall_stiffness = 1e7\n",
       "", "", "material.wall_stiffness and domain.wall_material are both given"},
      {"misspelled_named_key", "[material.steel]\nfrction_angle = 20\n", "", "",
       "did you mean 'material.steel.friction_angle'"},
      {"unmixable_damping", "[material]\nnormal_damping_ratio = 0.3\n[material.steel]\nnormal_damping = 10\n",
       "", "", "have no mean"},
      {"default_section", "[material.default]\ndensity = 1000\n", "", "", "names [material] itself"},
      // Periodic cells, wall control and guided DOFs.
      {"periodic_wall_body", "[domain]\nperiodic_x = true\n",
       kHeader + "1,circle,0.3,0.5,,,0.1,,,,,,,,\n2,segment,0,0.2,1,0.2,,0.02,,,,1,,,\n", "",
       "the periodic cell is 1 m along x, but body 2 (fixed)"},
      {"servo_on_periodic_side", "[domain]\nperiodic_x = true\n[walls.left]\nmode = servo\nstress = 1000\n",
       "", "", "walls.left.mode = servo on a periodic side"},
      {"negative_stress", "[walls.top]\nmode = servo\nstress = -5\n", "", "", "walls.top.stress = -5"},
      {"bad_wall_mode", "", "", "--walls.top.mode=push", "walls.top.mode = 'push'"},
      {"cell_without_period", "", "", "--cell.x.mode=strain_rate", "cell.x.mode = strain_rate but"},
      {"gravity_along_period", "[domain]\nperiodic_y = true\n", "", "--gravity.y=-9.81", "gravity.y = -9.81"},
      {"gravity_along_period_x", "[domain]\nperiodic_x = true\n", "", "--gravity.x=2",
       "gravity.x = 2 is not allowed: 0 when domain.periodic_x = true"},
      {"unknown_dof_motion", "", "body,shape,x,y,radius,y_dof\n1,circle,0.5,0.5,0.1,sliding\n", "",
       ":2, column 'y_dof': 'sliding' is not a DOF motion; allowed: free, fixed, prescribed"},
      {"moving_fixed_dof", "", "body,shape,x,y,radius,vx,x_dof\n1,circle,0.5,0.5,0.1,0.2,fixed\n", "",
       ":2, column 'x_dof': is fixed, but vx = 0.2"},
  };
}

TEST(BadInput, EveryValidationPathExitsTwoWithAMessageAndNoOutput) {
  for (const BadCase& c : cases()) {
    const Outcome o = run_case(c);
    EXPECT_EQ(o.exit_code, 2) << c.name << ": " << o.stderr_text;
    EXPECT_NE(o.stderr_text.find(c.expected), std::string::npos)
        << c.name << ": expected '" << c.expected << "' in: " << o.stderr_text;
    EXPECT_FALSE(o.output_written) << c.name << " wrote output";
  }
}

TEST(BadInput, GoodInputRunsAndExistingOutputIsNotClobbered) {
  BadCase good{"good", "", "", "", ""};
  Outcome o = run_case(good);
  ASSERT_EQ(o.exit_code, 0) << o.stderr_text;
  // Run again into the same, now non-empty, directory: refused unless run.overwrite.
  const fs::path dir = dem2d::testing::scratch_path("dem2d_bad_good");
  const std::string cmd = std::string(DEM2D_BINARY_DIR) + "/bin/dem2d " + (dir / "run.ini").string() +
                          " --run.output=" + (dir / "first").string() + " > /dev/null 2>&1";
  ASSERT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 0);
  EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 2);
  const std::string again = std::string(DEM2D_BINARY_DIR) + "/bin/dem2d " + (dir / "run.ini").string() +
                            " --run.output=" + (dir / "first").string() +
                            " --run.overwrite=true > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(again.c_str())), 0);
}

}  // namespace
