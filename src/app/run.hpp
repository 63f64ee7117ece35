// The run driver behind the dem2d program: builds the scene from a validated config, checks the
// time step, integrates with the chosen stepper, writes history rows, progress and the final files.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "config.hpp"
#include "critical_time_step.hpp"
#include "energy_ledger.hpp"
#include "make_stepper.hpp"
#include "scene.hpp"
#include "state_layout.hpp"

namespace dem2d {

struct PreparedRun {
  Scene scene;
  BodyStateArray initial;
  CriticalTimeStep critical;
  double dt_s = 0.0;
  std::uint64_t steps = 0;
};

// Scene and state from config + bodies; no files written. Throws InputError.
void build_scene(const RunConfig& config, Scene& scene);
PreparedRun prepare_compute_run(const RunConfig& config);
// dt from run.dt or run.dt_factor, checked against the critical step; fills critical, dt_s, steps.
void choose_time_step(const RunConfig& config, PreparedRun& run, std::uint64_t default_steps = 0);

StepperChoice stepper_choice(const RunConfig& config, double dt_s);

struct RunObserver {
  std::function<void(const LedgerRow&, Stepper&)> on_row;  // after each history row
};

// Integrates a prepared run writing history.csv, state.csv and bodies.csv into out_dir (which must
// exist). Returns the last row. Throws BlowUp after writing the last state.
LedgerRow integrate_run(const RunConfig& config, const PreparedRun& run, const std::string& out_dir,
                        const RunObserver& observer = {});

// Progress on stderr: in place on a terminal, periodic lines otherwise.
class Progress {
 public:
  Progress(const std::string& mode, std::uint64_t total_steps, double dt_s);
  void update(std::uint64_t step, double energy_error_j, double turnover_j, bool force = false);
  void finish();

 private:
  bool enabled_ = false;
  bool tty_ = false;
  std::uint64_t total_ = 0;
  double dt_ = 0.0;
  double start_ = 0.0;
  double last_ = -1e9;
};

// The dem2d program; returns the exit code (0, 2 bad input, 3 blow-up).
int run_program(int argc, const char* const* argv);

}  // namespace dem2d
