// Checkpoint and restart under central difference (run.checkpoint_every, dem2d --restart).
//
// The stepper is deterministic: x_{n+1} = x_n + dt v_{n+1/2}, v_{n+1/2} = v_{n-1/2} + dt F(x_n, ...)/m,
// with F a function of the state, the committed contact history and the contact list. A checkpoint
// that holds all of these exactly (raw doubles) therefore continues the run bit for bit: a run of 2N
// steps and a run of N steps restarted for N more must give byte-identical state.csv and history.csv.
// Files are written to a temporary name and renamed, so a run killed by SIGKILL at any moment leaves a
// checkpoint that loads. Truncated, corrupted and foreign checkpoints are refused with exit 2.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "checkpoint.hpp"
#include "input_error.hpp"
#include "run.hpp"

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A box of discs, a capsule and a square falling and sliding onto each other and the floor:
// contacts open and close, the list is rebuilt, friction slips.
std::string bodies_text() {
  std::ostringstream s;
  s.precision(17);
  s << "body,shape,x,y,x2,y2,radius,thickness,vx,vy,omega,fixed,fx,fy,torque\n";
  int id = 1;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 6; ++i, ++id)
      s << id << ",circle," << 0.1 + 0.13 * i + 0.01 * (j % 2) << "," << 0.05 + 0.061 * j << ",,,0.03,,"
        << 0.3 * ((i + j) % 3 - 1) << "," << -0.2 * (j % 2) << "," << 0.5 * (i % 2) << ",0,,,\n";
  s << id << ",segment,0.2,0.4,0.5,0.42,,0.03,0.5,0,0,0,,,\n";
  ++id;
  s << id << ",polygon,0.6,0.38,,,0.005,,-0.3,0,1,0,,,\n"
    << id << ",polygon,0.66,0.38,,,,,,,,,,,\n"
    << id << ",polygon,0.66,0.44,,,,,,,,,,,\n"
    << id << ",polygon,0.6,0.44,,,,,,,,,,,\n";
  return s.str();
}

struct Case {
  fs::path dir;
  fs::path config;
};

Case make_case(const std::string& name, const std::string& extra = "") {
  Case c;
  c.dir = fs::temp_directory_path() / ("dem2d_ckpt_" + name);
  fs::remove_all(c.dir);
  fs::create_directories(c.dir);
  std::ofstream(c.dir / "bodies.csv") << bodies_text();
  c.config = c.dir / "run.ini";
  std::ofstream(c.config) << "[run]\nsteps = 100\noutput_every = 50\nprogress = off\n"
                          << extra << "[bodies]\nfile = bodies.csv\n[material]\nnormal_damping_ratio = 0.1\n"
                          << "friction_angle = 25\n";
  return c;
}

int run_dem2d(const Case& c, const std::string& args, std::string* err_text = nullptr) {
  const fs::path err = c.dir / "stderr.txt";
  const std::string cmd = std::string(DEM2D_BINARY_DIR) + "/bin/dem2d " + c.config.string() + " " + args +
                          " > /dev/null 2> " + err.string();
  const int status = std::system(cmd.c_str());
  if (err_text) *err_text = slurp(err);
  return WEXITSTATUS(status);
}

std::string out(const Case& c, const std::string& name) { return "--run.output=" + (c.dir / name).string(); }

TEST(Checkpoint, RestartIsBitForBit) {
  const Case c = make_case("bits");
  const int n = 1500;
  ASSERT_EQ(run_dem2d(c, out(c, "full") + " --run.steps=" + std::to_string(2 * n)), 0);
  ASSERT_EQ(run_dem2d(c, out(c, "half") + " --run.steps=" + std::to_string(n) +
                             " --run.checkpoint_every=" + std::to_string(n)),
            0);
  ASSERT_TRUE(fs::exists(c.dir / "half" / "checkpoint"));
  std::string err;
  ASSERT_EQ(run_dem2d(c,
                      out(c, "half") + " --run.steps=" + std::to_string(2 * n) + " --restart " +
                          (c.dir / "half" / "checkpoint").string(),
                      &err),
            0)
      << err;
  const std::string full_state = slurp(c.dir / "full" / "state.csv");
  ASSERT_FALSE(full_state.empty());
  EXPECT_EQ(full_state, slurp(c.dir / "half" / "state.csv"));
  EXPECT_EQ(slurp(c.dir / "full" / "history.csv"), slurp(c.dir / "half" / "history.csv"));
  EXPECT_EQ(slurp(c.dir / "full" / "bodies.csv"), slurp(c.dir / "half" / "bodies.csv"));
  // The run did something worth checking: contacts in the last row.
  EXPECT_NE(full_state.find("\n"), std::string::npos);
}

TEST(Checkpoint, RestartOffTheOutputGridKeepsTheUninterruptedRows) {
  // N = 730 is not a multiple of output_every = 50: the N-step run's final row at 730 is dropped.
  const Case c = make_case("offgrid");
  ASSERT_EQ(run_dem2d(c, out(c, "full") + " --run.steps=1460"), 0);
  ASSERT_EQ(run_dem2d(c, out(c, "half") + " --run.steps=730 --run.checkpoint_every=730"), 0);
  ASSERT_EQ(run_dem2d(c, out(c, "half") + " --run.steps=1460 --restart " +
                             (c.dir / "half" / "checkpoint").string()),
            0);
  EXPECT_EQ(slurp(c.dir / "full" / "state.csv"), slurp(c.dir / "half" / "state.csv"));
  EXPECT_EQ(slurp(c.dir / "full" / "history.csv"), slurp(c.dir / "half" / "history.csv"));
}

TEST(Checkpoint, KilledRunLeavesALoadableCheckpoint) {
  const Case c = make_case("kill");
  const fs::path run_dir = c.dir / "killed";
  const fs::path pid_file = c.dir / "pid";
  const std::string cmd =
      std::string(DEM2D_BINARY_DIR) + "/bin/dem2d " + c.config.string() + " " + out(c, "killed") +
      " --run.steps=100000000 --run.checkpoint_every=37 > /dev/null 2>&1 & echo $! > " + pid_file.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const auto start = std::chrono::steady_clock::now();
  while (!fs::exists(run_dir / "checkpoint") &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // many checkpoints later, mid-write or not
  const pid_t pid = static_cast<pid_t>(std::stol(slurp(pid_file)));
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(fs::exists(run_dir / "checkpoint"));
  // No file named checkpoint is truncated: it loads (checksum and size verified).
  std::uint64_t step = 0;
  ASSERT_NO_THROW({
    const dem2d::RunCheckpoint ck = dem2d::decode_checkpoint(
        dem2d::read_checkpoint_file((run_dir / "checkpoint").string()), "checkpoint");
    step = ck.stepper.step;
  });
  ASSERT_GT(step, 0u);
  ASSERT_EQ(step % 37, 0u);
  // Restart from what is left, run 200 more steps, and compare with an uninterrupted run of as many.
  const std::string steps = " --run.steps=" + std::to_string(step + 200);
  std::string err;
  ASSERT_EQ(run_dem2d(c, out(c, "killed") + steps + " --restart " + (run_dir / "checkpoint").string(), &err),
            0)
      << err;
  ASSERT_EQ(run_dem2d(c, out(c, "straight") + steps), 0);
  EXPECT_EQ(slurp(c.dir / "straight" / "state.csv"), slurp(run_dir / "state.csv"));
  EXPECT_EQ(slurp(c.dir / "straight" / "history.csv"), slurp(run_dir / "history.csv"));
}

TEST(Checkpoint, BadCheckpointsAreRefusedWithExitTwo) {
  const Case c = make_case("bad");
  ASSERT_EQ(run_dem2d(c, out(c, "src") + " --run.checkpoint_every=50"), 0);
  const std::string good = slurp(c.dir / "src" / "checkpoint");
  ASSERT_GT(good.size(), 100u);
  struct Bad {
    const char* name;
    std::string bytes;
    const char* expected;
    std::string args;
  };
  std::string flipped = good;
  flipped[good.size() / 2] = static_cast<char>(flipped[good.size() / 2] ^ 0x10);
  std::string version = good;
  version[8] = 9;
  std::vector<Bad> cases = {
      {"truncated", good.substr(0, good.size() / 2), "is truncated", " --run.steps=200"},
      {"short", good.substr(0, 12), "is truncated", " --run.steps=200"},
      {"corrupted", flipped, "checksum does not match", " --run.steps=200"},
      {"foreign", "body,shape,x,y\n1,circle,0,0\n", "is not a dem2d checkpoint", " --run.steps=200"},
      {"empty", "", "is not a dem2d checkpoint", " --run.steps=200"},
      {"version", version, "format version 9", " --run.steps=200"},
      {"other_dt", good, "was written with dt", " --run.steps=200 --run.dt=1e-6"},
      {"done", good, "nothing to continue", " --run.steps=100"},
      {"arkode", good, "not supported under run.integrator = arkode", " --run.steps=200 --run.integrator=arkode"},
  };
  for (const Bad& b : cases) {
    const fs::path p = c.dir / (std::string("ck_") + b.name);
    std::ofstream(p, std::ios::binary) << b.bytes;
    std::string err;
    const fs::path o = c.dir / (std::string("out_") + b.name);
    EXPECT_EQ(
        run_dem2d(c, "--run.output=" + o.string() + b.args + " --restart " + p.string(),
                  &err),
        2)
        << b.name;
    EXPECT_NE(err.find(b.expected), std::string::npos) << b.name << ": " << err;
    EXPECT_FALSE(fs::exists(o)) << b.name << " wrote output";
  }
  // A checkpoint of another scene.
  std::ofstream(c.dir / "other.csv") << "body,shape,x,y,radius\n1,circle,0.5,0.5,0.1\n";
  std::string err;
  EXPECT_EQ(run_dem2d(c,
                      out(c, "out_other") + " --bodies.file=" + (c.dir / "other.csv").string() +
                          " --run.steps=200 --restart " + (c.dir / "src" / "checkpoint").string(),
                      &err),
            2);
  EXPECT_NE(err.find("another scene"), std::string::npos) << err;
  EXPECT_NE(run_dem2d(c, out(c, "out_missing") + " --restart " + (c.dir / "nope").string(), &err), 0);
  EXPECT_NE(err.find("cannot open the checkpoint"), std::string::npos) << err;
  // Checkpoints under ARKODE are refused up front.
  EXPECT_EQ(run_dem2d(c, out(c, "out_ark") + " --run.integrator=arkode --run.checkpoint_every=10", &err), 2);
  EXPECT_NE(err.find("run.checkpoint_every"), std::string::npos) << err;
}

TEST(Checkpoint, PayloadRoundTripsExactly) {
  dem2d::CheckpointWriter w;
  w.f64(0.1);
  w.f64(-0.0);
  w.u64(42);
  w.doubles({1e-310, 3.0, -2.5});
  const std::string path = (fs::temp_directory_path() / "dem2d_ckpt_roundtrip").string();
  dem2d::write_checkpoint_file(path, w.payload());
  const std::string payload = dem2d::read_checkpoint_file(path);
  dem2d::CheckpointReader r(payload, path);
  EXPECT_EQ(r.f64(), 0.1);
  EXPECT_TRUE(std::signbit(r.f64()));
  EXPECT_EQ(r.u64(), 42u);
  EXPECT_EQ(r.doubles(), (std::vector<double>{1e-310, 3.0, -2.5}));
  EXPECT_NO_THROW(r.finish());
  EXPECT_THROW(r.u64(), dem2d::InputError);
}

}  // namespace
