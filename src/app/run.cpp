#include "run.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <unistd.h>

#include "bodies_csv.hpp"
#include "contact_list.hpp"
#include "force_evaluation.hpp"
#include "generate_mode.hpp"
#include "input_error.hpp"
#include "run_output.hpp"

namespace dem2d {

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string resolve_path(const RunConfig& config, const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty() || fs::path(path).is_absolute() || config.config_path.empty()) return path;
  const fs::path beside = fs::path(config.config_path).parent_path() / path;
  if (fs::exists(beside)) return beside.string();
  return path;
}

double turnover(const LedgerRow& r, const LedgerRow& r0) {
  return std::abs(r0.kinetic_j) + std::abs(r.kinetic_j) + std::abs(r.spring_j) + std::abs(r0.spring_j) +
         std::abs(r.damping_j) + std::abs(r.slip_j) + std::abs(r.external_work_j) + std::abs(r.potential_j - r0.potential_j);
}

}  // namespace

void build_scene(const RunConfig& config, Scene& scene) {
  scene.domain = config.domain;
  scene.gravity_m_s2 = config.gravity_m_s2;
  scene.material = config.material;
  scene.finalize();
}

StepperChoice stepper_choice(const RunConfig& config, double dt_s) {
  StepperChoice c;
  c.integrator = config.integrator;
  c.dt_s = dt_s;
  c.skin_m = config.skin_m;
  c.dashpot = config.dashpot == "lagged" ? DashpotVelocity::lagged : DashpotVelocity::extrapolated;
  c.table = config.arkode.table;
  c.adaptive = config.arkode.adaptive;
  c.rtol = config.arkode.rtol;
  c.atol = config.arkode.atol;
  c.max_step_s = config.arkode.max_step_s;
  c.events = config.arkode.events;
  return c;
}

void choose_time_step(const RunConfig& config, PreparedRun& run, std::uint64_t default_steps) {
  run.critical = critical_time_step(
      run.scene, config.dashpot == "lagged" ? DashpotVelocity::lagged : DashpotVelocity::extrapolated);
  const double dt_c = run.critical.dt_s;
  if (config.dt_s > 0.0) {
    run.dt_s = config.dt_s;
  } else {
    if (!std::isfinite(dt_c)) throw InputError("run.dt = 0 but no free body gives a critical time step: set run.dt");
    run.dt_s = config.dt_factor * dt_c;
  }
  if (std::isfinite(dt_c) && run.dt_s > dt_c && !config.allow_unstable) {
    std::ostringstream s;
    s << "run.dt = " << run.dt_s << " s is above the critical time step " << dt_c << " s (" << run.critical.mode
      << " mode); use a smaller dt, or set run.allow_unstable = true";
    throw InputError(s.str());
  }
  if (config.steps > 0)
    run.steps = config.steps;
  else if (config.t_end_s > 0.0)
    run.steps = static_cast<std::uint64_t>(std::llround(config.t_end_s / run.dt_s));
  else
    run.steps = default_steps;
  if (config.integrator == "arkode") {
    try {
      check_arkode_choice(stepper_choice(config, run.dt_s));
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
  }
}

PreparedRun prepare_compute_run(const RunConfig& config) {
  PreparedRun run;
  BodiesFile file = read_bodies_csv(resolve_path(config, config.bodies_file), config.material);
  run.scene.bodies = std::move(file.bodies);
  build_scene(config, run.scene);
  const std::size_t n = run.scene.bodies.size();
  run.initial.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    run.initial.position()[3 * i] = file.initial[i].position_m.x;
    run.initial.position()[3 * i + 1] = file.initial[i].position_m.y;
    run.initial.position()[3 * i + 2] = file.initial[i].theta_rad;
    run.initial.velocity()[3 * i] = file.initial[i].velocity_m_s.x;
    run.initial.velocity()[3 * i + 1] = file.initial[i].velocity_m_s.y;
    run.initial.velocity()[3 * i + 2] = file.initial[i].omega_rad_s;
  }
  // Bodies must lie inside the domain (free ones; fixed ones may form the boundary).
  const StateView view = run.initial.view();
  for (std::uint32_t p = 0; p < run.scene.primitives.size(); ++p) {
    const PrimitiveRef& ref = run.scene.primitives[p];
    if (run.scene.bodies[ref.body].fixed) continue;
    const Aabb box = primitive_box(run.scene, view, p, 0.0);
    const Domain& d = run.scene.domain;
    const double slack = run.scene.bodies[ref.body].shapes[ref.shape].radius_m;
    if (box.lo.x < d.xmin_m - slack || box.hi.x > d.xmax_m + slack || box.lo.y < d.ymin_m - slack ||
        box.hi.y > d.ymax_m + slack) {
      std::ostringstream s;
      s << "body " << run.scene.bodies[ref.body].user_id << " (shape " << ref.shape << ") lies outside the domain ["
        << d.xmin_m << ", " << d.xmax_m << "] x [" << d.ymin_m << ", " << d.ymax_m << "]";
      throw InputError(s.str());
    }
  }
  // No two bodies may start so deeply overlapped that the first step explodes.
  ContactList list;
  list.skin_m = default_skin(run.scene);
  std::vector<ContactHistory> history;
  list.build(run.scene, view, history);
  ForceRequest req;
  req.record_contacts = true;
  ForceWorkspace ws;
  ForceResult res;
  evaluate_forces(run.scene, view, list, req, ws, res);
  if (res.max_overlap_ratio > 0.5) {
    for (const ContactRecord& c : res.contacts) {
      const ContactSlot& slot = list.slots[c.slot];
      const double ra = run.scene.primitives[slot.primitive_a].characteristic_radius_m;
      const double rb = slot.key.is_wall() ? ra : run.scene.primitives[slot.primitive_b].characteristic_radius_m;
      if (c.overlap_m / std::min(ra, rb) > 0.5) {
        std::ostringstream s;
        s << "bodies " << run.scene.bodies[slot.key.body_a].user_id << " and "
          << (slot.key.is_wall() ? std::string("the wall") : std::to_string(run.scene.bodies[slot.key.body_b].user_id))
          << " start overlapped by " << c.overlap_m << " m, " << c.overlap_m / std::min(ra, rb)
          << " of the smaller radius (at most 0.5 is allowed): the first step would explode";
        throw InputError(s.str());
      }
    }
  }
  choose_time_step(config, run);
  return run;
}

Progress::Progress(const std::string& mode, std::uint64_t total_steps, double dt_s)
    : enabled_(mode != "off"), tty_(::isatty(2) != 0), total_(total_steps), dt_(dt_s), start_(now_s()) {
  if (mode == "on") enabled_ = true;
}

void Progress::update(std::uint64_t step, double energy_error_j, double turnover_j, bool force) {
  if (!enabled_) return;
  const double t = now_s();
  const double interval = tty_ ? 0.2 : 5.0;
  if (!force && t - last_ < interval) return;
  last_ = t;
  const double elapsed = t - start_;
  const double rate = elapsed > 0 ? static_cast<double>(step) / elapsed : 0.0;
  const double left = rate > 0 ? static_cast<double>(total_ - std::min(step, total_)) / rate : 0.0;
  std::ostringstream s;
  s << "step " << step << "/" << total_ << "  t = " << std::setprecision(4) << static_cast<double>(step) * dt_ << " s  "
    << std::setprecision(3) << rate << " steps/s  " << std::fixed << std::setprecision(0) << left << " s left  "
    << std::defaultfloat << std::setprecision(3) << "energy_error " << energy_error_j << " J ("
    << (turnover_j > 0 ? energy_error_j / turnover_j : 0.0) << " of turnover)";
  if (tty_)
    std::cerr << "\r" << s.str() << "\033[K" << std::flush;
  else
    std::cerr << s.str() << "\n";
}

void Progress::finish() {
  if (enabled_ && tty_) std::cerr << "\n";
}

LedgerRow integrate_run(const RunConfig& config, const PreparedRun& run, const std::string& out_dir,
                        const RunObserver& observer) {
  namespace fs = std::filesystem;
  const std::string dir = fs::path(out_dir).string();
  std::unique_ptr<Stepper> stepper = make_stepper(run.scene, run.initial, stepper_choice(config, run.dt_s));
  HistoryWriter history((fs::path(dir) / "history.csv").string());
  LedgerRow row = stepper->row();
  const LedgerRow row0 = row;
  history.write(row);
  if (observer.on_row) observer.on_row(row, *stepper);
  Progress progress(config.progress, run.steps, run.dt_s);
  auto write_final = [&]() {
    const BodyStateArray s = stepper->synchronized_state();
    write_state_csv((fs::path(dir) / "state.csv").string(), run.scene, s);
    write_bodies_csv((fs::path(dir) / "bodies.csv").string(), run.scene, s);
  };
  try {
    std::uint64_t step = 0;
    while (step < run.steps) {
      step = std::min(run.steps, step + config.output_every);
      stepper->advance_to(step);
      row = stepper->row();
      history.write(row);
      const double turn = turnover(row, row0);
      if (config.max_energy_error > 0.0 && std::abs(row.energy_error_j) > config.max_energy_error * turn && turn > 0.0) {
        std::ostringstream s;
        s << "energy_error " << row.energy_error_j << " J is " << std::abs(row.energy_error_j) / turn
          << " of the energy turnover at step " << row.step << ", above run.max_energy_error = " << config.max_energy_error;
        throw BlowUp(s.str(), row.step, row.max_overlap_body);
      }
      if (observer.on_row) observer.on_row(row, *stepper);
      progress.update(step, row.energy_error_j, turn, step == run.steps);
    }
  } catch (const BlowUp&) {
    progress.finish();
    write_final();
    throw;
  }
  progress.finish();
  write_final();
  std::cout << stepper->statistics() << "\n";
  return row;
}

int run_program(int argc, const char* const* argv) {
  RunConfig config;
  std::string help;
  try {
    if (!parse_command_line(argc, argv, config, help)) {
      std::cout << help;
      for (const std::string& name : arkode_table_names()) std::cout << "  " << name << "\n";
      return 0;
    }
    if (config.mode == "generate") return run_generate_mode(config);
    PreparedRun run = prepare_compute_run(config);
    check_output_directory(config.output_dir, config.overwrite);
    std::cout << "dem2d: " << run.scene.bodies.size() << " bodies (" << run.scene.free_body_count() << " free), "
              << run.scene.primitives.size() << " primitives\n"
              << "critical time step " << run.critical.dt_s << " s (" << run.critical.mode << " mode, omega "
              << run.critical.omega_rad_s << " rad/s, zeta " << run.critical.zeta << "); dt = " << run.dt_s << " s ("
              << run.dt_s / run.critical.dt_s << " of critical), " << run.steps << " steps, integrator " << config.integrator
              << "\n";
    prepare_output_directory(config.output_dir, config.overwrite);
    try {
      const LedgerRow last = integrate_run(config, run, config.output_dir);
      std::cout << "done: step " << last.step << ", energy_error " << last.energy_error_j << " J; output in "
                << config.output_dir << "\n";
    } catch (const BlowUp& e) {
      std::cerr << "dem2d: the run blew up: " << e.what() << "\n(last state written to " << config.output_dir << ")\n";
      return 3;
    }
  } catch (const InputError& e) {
    std::cerr << "dem2d: " << e.what() << "\n";
    return 2;
  } catch (const BlowUp& e) {
    std::cerr << "dem2d: the run blew up: " << e.what() << "\n";
    return 3;
  }
  return 0;
}

}  // namespace dem2d
