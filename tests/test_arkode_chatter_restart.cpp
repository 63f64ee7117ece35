// A restart of ARKODE under events is the same run: the checkpoint keeps the event search's chatter guard.
//
// The event search takes a slot whose switch is located again within a tiny window of its last located
// switch (a Zeno sequence: a stick-slip switch at zero slip power, decided back by the next step) off the
// search for one dt (chatter_until), and that slot then switches at the end of its steps. Which slots are
// off the search is state of the stepper, like the branches: a run restarted from a checkpoint written while
// a slot is off the search takes the same steps only if the checkpoint holds it. No tolerance: the
// uninterrupted run and the restarted one do the same IEEE operations, so their states are the same bits
// (as tests/test_checkpoint.cpp's restarts). A checkpoint of format 4 (before the guard was kept) is still
// read, with the guard starting afresh: that restart continues, but here not with the same bits (which is
// why the guard is kept).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "arkode_stepper.hpp"
#include "checkpoint.hpp"
#include "contact/critical_time_step.hpp"
#include "program_run.hpp"
#include "run.hpp"
#include "test_support.hpp"

namespace dem2d {
namespace {

// 120 frictional discs settling in a box under gravity (test_support.hpp's gas), classic RK4 at 0.1 of the
// critical step with every event located: its stick-slip switches chatter now and then.
struct SettlingGas {
  testing::SceneBuilder sb;
  StepperChoice choice;
  SettlingGas() {
    sb.scene.domain = {0.0, 0.6, 0.0, 0.6};
    testing::gas_material(sb.scene.material);
    testing::add_gas(sb, 120, 5);
    sb.finalize();
    choice.integrator = "arkode";
    choice.dt_s = 0.1 * critical_time_step(sb.scene).dt_s;
    choice.events = EventMode::all;
  }
};

bool guard_active(const ArkodeCheckpoint& c) {
  for (const double until : c.chatter_until)
    if (until > c.t_s) return true;
  return false;
}

bool same_bits(const BodyStateArray& a, const BodyStateArray& b) {
  return a.data.size() == b.data.size() &&
         std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(double)) == 0;
}

ArkodeCheckpoint without_guard(ArkodeCheckpoint c) {
  c.last_event_t.clear();
  c.chatter_until.clear();
  c.chatter_bits.clear();
  c.last_event_bits.clear();
  c.chattering = 0;
  return c;
}

TEST(ArkodeChatterRestart, RestartWithEventsIsBitForBitWhileASlotIsOffTheSearch) {
  SettlingGas gas;
  ArkodeStepper full(gas.sb.scene, gas.sb.state(), gas.choice);
  // The first step after which some slot is off the search and the guard matters: restarted without it,
  // the next 20 steps go another way than restarted with it.
  constexpr std::uint64_t kProbe = 20;
  std::uint64_t at = 0;
  int guarded_checkpoints = 0;
  RunCheckpoint saved;
  saved.kind = CheckpointKind::arkode;
  for (std::uint64_t k = 1; k <= 5000 && at == 0; ++k) {
    full.advance_to(k);
    const ArkodeCheckpoint c = full.checkpoint();
    if (!guard_active(c)) continue;
    ++guarded_checkpoints;
    ArkodeStepper with(gas.sb.scene, gas.sb.state(), gas.choice),
        afresh(gas.sb.scene, gas.sb.state(), gas.choice);
    with.restore(c);
    afresh.restore(without_guard(c));
    with.advance_to(k + kProbe);
    afresh.advance_to(k + kProbe);
    if (same_bits(with.synchronized_state(), afresh.synchronized_state())) continue;
    at = k;
    saved.arkode = c;
  }
  ASSERT_GT(at, 0u) << "the gas must chatter where it matters (" << guarded_checkpoints
                    << " checkpoints with a slot off the search)";
  std::printf("restart at step %llu (checkpoint %d with a slot off the search)\n",
              static_cast<unsigned long long>(at), guarded_checkpoints);
  const std::uint64_t end = at + 300;
  full.advance_to(end);
  // Through the file format: written, read, decoded, restored into a fresh stepper.
  const std::string path = testing::scratch_path("dem2d_ckpt_ark_chatter").string();
  write_checkpoint_file(path, encode_checkpoint(saved), saved.kind);
  std::uint32_t version = 0;
  CheckpointKind kind = CheckpointKind::central_difference;
  const std::string payload = read_checkpoint_file(path, &kind, &version);
  std::filesystem::remove(path);
  EXPECT_EQ(version, kCheckpointVersion);
  const RunCheckpoint read = decode_checkpoint(payload, path, kind, version);
  EXPECT_EQ(read.arkode.chatter_until, saved.arkode.chatter_until);
  EXPECT_EQ(read.arkode.chatter_bits, saved.arkode.chatter_bits);
  EXPECT_EQ(read.arkode.last_event_t, saved.arkode.last_event_t);
  EXPECT_EQ(read.arkode.last_event_bits, saved.arkode.last_event_bits);
  ArkodeStepper restarted(gas.sb.scene, gas.sb.state(), gas.choice);
  restarted.restore(read.arkode);
  restarted.advance_to(end);
  EXPECT_TRUE(same_bits(full.synchronized_state(), restarted.synchronized_state()))
      << "restarted at step " << at;
  const LedgerRow a = full.row(), b = restarted.row();
  EXPECT_EQ(std::memcmp(&a.energy_error_j, &b.energy_error_j, sizeof(double)), 0);
  EXPECT_EQ(full.counters().unlocated, restarted.counters().unlocated);
  EXPECT_EQ(full.counters().events, restarted.counters().events);

  // Format 4: the same payload without the guard (its last fields: four empty arrays and a count) is read,
  // and continues, as another run.
  std::string v4 = encode_checkpoint([&] {
    RunCheckpoint c = saved;
    c.arkode = without_guard(c.arkode);
    return c;
  }());
  v4.resize(v4.size() - 5 * sizeof(std::uint64_t));
  const RunCheckpoint old = decode_checkpoint(v4, "format 4", CheckpointKind::arkode, 4);
  EXPECT_TRUE(old.arkode.chatter_until.empty());
  ArkodeStepper afresh(gas.sb.scene, gas.sb.state(), gas.choice);
  afresh.restore(old.arkode);
  afresh.advance_to(end);
  EXPECT_FALSE(same_bits(full.synchronized_state(), afresh.synchronized_state()));
}

}  // namespace
}  // namespace dem2d
