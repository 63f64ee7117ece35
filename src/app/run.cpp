#include "run.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "atomic_file.hpp"
#include "bodies_csv.hpp"
#include "checkpoint.hpp"
#include "config_help.hpp"
#include "config_materials.hpp"
#include "contact/assembly_frequency.hpp"
#include "contact/force_evaluation.hpp"
#include "detection/contact_list.hpp"
#include "generate_mode.hpp"
#include "input_error.hpp"
#include "local_damping.hpp"
#include "run_output.hpp"
#include "threads.hpp"
#include "vtk_output.hpp"
#include "walls_csv.hpp"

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

// history.csv (and walls.csv) rows, appended and flushed one by one (the format of run_output.hpp).
class HistoryAppender {
 public:
  // Fresh: header only. Restart: header and the rows of `keep_from` with step <= last_step.
  HistoryAppender(const std::string& path, const std::string& keep_from, std::uint64_t last_step,
                  std::uint64_t output_every, bool restart, const std::string& header_line = kHistoryHeader) {
    const auto commas = std::count(header_line.begin(), header_line.end(), ',');
    std::string kept = header_line + "\n";
    if (restart) {
      std::ifstream in(keep_from);
      std::string line;
      bool header = true;
      while (std::getline(in, line)) {
        if (header) {
          header = false;
          continue;
        }
        std::uint64_t step = 0;
        try {
          step = std::stoull(line.substr(0, line.find(',')));
        } catch (...) {
          break;  // a row cut off by a kill
        }
        if (step > last_step || std::count(line.begin(), line.end(), ',') != commas) break;
        // The final row of a shorter run (step = its run.steps, off the output grid) is dropped, so
        // the continued history has the rows an uninterrupted run would have.
        if (step % output_every != 0) continue;
        kept += line + "\n";
      }
    }
    {
      AtomicFile f(path);
      f.stream() << kept;
      f.commit();
    }
    out_.open(path, std::ios::app);
    if (!out_) throw std::runtime_error("cannot append to '" + path + "'");
  }
  void write(const LedgerRow& row) { write_line(history_row_text(row)); }
  void write_line(const std::string& line) {
    out_ << line << "\n";
    out_.flush();
  }

 private:
  std::ofstream out_;
};

std::uint64_t next_multiple(std::uint64_t step, std::uint64_t every) {
  return every == 0 ? UINT64_MAX : (step / every + 1) * every;
}

// The watchdog names a body: the first with a non-finite state, else the one of the largest overlap.
std::string blow_up_body(const Scene& scene, const BodyStateArray& s, std::uint32_t overlap_body) {
  for (std::size_t i = 0; i < s.body_count; ++i)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(s.position()[3 * i + c]) || !std::isfinite(s.velocity()[3 * i + c]))
        return "body " + std::to_string(scene.bodies[i].user_id) + " is the first with a non-finite state";
  if (overlap_body < scene.bodies.size())
    return "body " + std::to_string(scene.bodies[overlap_body].user_id) + " has the largest overlap";
  return "";
}

}  // namespace

namespace {

// The boundary of a stepper: its box and periodic flags, the sides' rates, last step and coordinates at
// the last list build, and the sums measured at the checkpoint's state.
void encode_boundary(CheckpointWriter& w, const BoundaryMotion::Saved& b, const BoundarySums& sums) {
  const Domain& d = b.state.box;
  for (double v : {d.xmin_m, d.xmax_m, d.ymin_m, d.ymax_m}) w.f64(v);
  w.u64(d.periodic_x ? 1 : 0);
  w.u64(d.periodic_y ? 1 : 0);
  for (unsigned k = 0; k < 4; ++k) {
    w.f64(b.state.rate_m_s[k]);
    w.f64(b.last_step_m[k]);
    w.f64(b.at_build[k]);
    w.f64(sums.side_force_n[k]);
    w.f64(sums.virial_n_m[k]);
  }
}

void decode_boundary(CheckpointReader& r, BoundaryMotion::Saved& b, BoundarySums& sums) {
  Domain& d = b.state.box;
  for (double* v : {&d.xmin_m, &d.xmax_m, &d.ymin_m, &d.ymax_m}) *v = r.f64();
  d.periodic_x = r.u64() != 0;
  d.periodic_y = r.u64() != 0;
  for (unsigned k = 0; k < 4; ++k) {
    b.state.rate_m_s[k] = r.f64();
    b.last_step_m[k] = r.f64();
    b.at_build[k] = r.f64();
    sums.side_force_n[k] = r.f64();
    sums.virial_n_m[k] = r.f64();
  }
}

void encode_arkode(CheckpointWriter& w, const ArkodeCheckpoint& a) {
  w.u64(a.step);
  w.f64(a.t_s);
  w.f64(a.dt_s);
  w.u64(a.body_count);
  w.u64(a.rolling);
  w.doubles(a.y);
  w.slots(a.slots);
  w.f64(a.skin_m);
  w.u64(a.build_count);
  w.doubles(a.reference_position);
  w.f64(a.total0_j);
  w.f64(a.h_last_s);
  w.f64(a.h_next_s);
  w.doubles(std::vector<double>(a.branch.begin(), a.branch.end()));
  const ArkodeCounters& k = a.counters;
  for (long v :
       {k.steps, k.attempts, k.rhs_evaluations, k.error_test_failures, k.events, k.event_evaluations,
        k.retakes, k.unlocated, k.restarts, k.switches, k.resizes, k.projections, k.force_evaluations})
    w.u64(static_cast<std::uint64_t>(v));
  w.row(a.row);
  w.text(a.table);
  w.u64(a.adaptive);
  w.u64(a.events);
  w.f64(a.rtol);
  w.f64(a.atol);
  w.f64(a.max_step_s);
  encode_boundary(w, {a.boundary, {}, a.boundary_at_build}, BoundarySums{});
  w.doubles(a.last_event_t);
  w.doubles(a.chatter_until);
  w.doubles(std::vector<double>(a.chatter_bits.begin(), a.chatter_bits.end()));
  w.doubles(std::vector<double>(a.last_event_bits.begin(), a.last_event_bits.end()));
  w.u64(a.chattering);
}

ArkodeCheckpoint decode_arkode(CheckpointReader& r) {
  ArkodeCheckpoint a;
  a.step = r.u64();
  a.t_s = r.f64();
  a.dt_s = r.f64();
  a.body_count = r.u64();
  if (r.version() >= kNamedHistoryCheckpointVersion) a.rolling = r.u64();
  a.y = r.doubles();
  a.slots = r.slots();
  a.skin_m = r.f64();
  a.build_count = r.u64();
  a.reference_position = r.doubles();
  a.total0_j = r.f64();
  a.h_last_s = r.f64();
  a.h_next_s = r.f64();
  for (const double b : r.doubles()) {
    if (!(b >= 0.0 && b <= 255.0 && b == std::floor(b)))
      throw InputError("the ARKODE branches of the checkpoint are not bytes (a damaged checkpoint)");
    a.branch.push_back(static_cast<std::uint8_t>(b));
  }
  ArkodeCounters& k = a.counters;
  for (long* v :
       {&k.steps, &k.attempts, &k.rhs_evaluations, &k.error_test_failures, &k.events, &k.event_evaluations,
        &k.retakes, &k.unlocated, &k.restarts, &k.switches, &k.resizes, &k.projections, &k.force_evaluations})
    *v = static_cast<long>(r.u64());
  a.row = r.row();
  a.table = r.text();
  a.adaptive = r.u64();
  a.events = r.u64();
  a.rtol = r.f64();
  a.atol = r.f64();
  a.max_step_s = r.f64();
  BoundaryMotion::Saved boundary;
  BoundarySums unused;
  decode_boundary(r, boundary, unused);
  a.boundary = boundary.state;
  a.boundary_at_build = boundary.at_build;
  if (r.version() >= kChatterGuardCheckpointVersion) {
    a.last_event_t = r.doubles();
    a.chatter_until = r.doubles();
    for (std::vector<std::uint8_t>* bits : {&a.chatter_bits, &a.last_event_bits})
      for (const double b : r.doubles()) {
        if (!(b >= 0.0 && b <= 255.0 && b == std::floor(b)))
          throw InputError("the ARKODE chatter guard of the checkpoint is not bytes (a damaged checkpoint)");
        bits->push_back(static_cast<std::uint8_t>(b));
      }
    a.chattering = r.u64();
  }
  return a;
}

}  // namespace

std::string encode_checkpoint(const RunCheckpoint& c) {
  CheckpointWriter w;
  const CentralDifferenceCheckpoint& s = c.stepper;
  w.u64(c.scene_fingerprint);
  w.row(c.row0);
  if (c.kind == CheckpointKind::arkode) {
    encode_arkode(w, c.arkode);
    return w.payload();
  }
  w.u64(s.step);
  w.u64(s.evaluations);
  w.f64(s.dt_s);
  w.u64(s.state.body_count);
  w.doubles(s.state.data);
  w.doubles(s.velocity_next);
  w.doubles(s.acceleration_prev);
  w.doubles(s.external_prev);
  w.slots(s.slots);
  w.f64(s.skin_m);
  w.u64(s.build_count);
  w.doubles(s.reference_position);
  w.history(s.history, s.rolling_history, !s.rolling_history.empty());
  w.f64(s.damping_j);
  w.f64(s.slip_j);
  w.f64(s.rolling_j);
  w.f64(s.external_j);
  w.f64(s.total0_j);
  w.f64(s.local_damping_j);
  w.doubles(s.local_force_prev);
  w.row(s.row);
  encode_boundary(w, s.boundary, s.boundary_sums);
  return w.payload();
}

RunCheckpoint decode_checkpoint(const std::string& payload, const std::string& name, CheckpointKind kind,
                                std::uint32_t version) {
  CheckpointReader r(payload, name, version);
  RunCheckpoint c;
  c.kind = kind;
  CentralDifferenceCheckpoint& s = c.stepper;
  c.scene_fingerprint = r.u64();
  c.row0 = r.row();
  if (kind == CheckpointKind::arkode) {
    c.arkode = decode_arkode(r);
    r.finish();
    return c;
  }
  s.step = r.u64();
  s.evaluations = r.u64();
  s.dt_s = r.f64();
  s.state.body_count = static_cast<std::size_t>(r.u64());
  s.state.data = r.doubles();
  s.velocity_next = r.doubles();
  s.acceleration_prev = r.doubles();
  s.external_prev = r.doubles();
  s.slots = r.slots();
  s.skin_m = r.f64();
  s.build_count = r.u64();
  s.reference_position = r.doubles();
  r.history(s.history, s.rolling_history);
  s.damping_j = r.f64();
  s.slip_j = r.f64();
  if (r.version() >= kNamedHistoryCheckpointVersion) s.rolling_j = r.f64();
  s.external_j = r.f64();
  s.total0_j = r.f64();
  if (r.version() >= kLocalDampingCheckpointVersion) {
    s.local_damping_j = r.f64();
    s.local_force_prev = r.doubles();
  }
  s.row = r.row();
  decode_boundary(r, s.boundary, s.boundary_sums);
  r.finish();
  return c;
}

RunCheckpoint load_checkpoint(const std::string& path, const PreparedRun& run) {
  CheckpointKind kind = CheckpointKind::central_difference;
  std::uint32_t version = kCheckpointVersion;
  const std::string payload = read_checkpoint_file(path, &kind, &version);
  RunCheckpoint c = decode_checkpoint(payload, path, kind, version);
  const bool ark = kind == CheckpointKind::arkode;
  // The rolling part's history and states are there exactly when the scene has rolling resistance.
  const bool rolling = run.scene.pair_table().any_rolling();
  if (rolling && version < kNamedHistoryCheckpointVersion)
    throw InputError("checkpoint '" + path + "' has format version " + std::to_string(version) +
                     ", written before the contact model had rolling resistance, and this scene has some (a "
                     "pair's rolling_friction > 0): it cannot continue this run");
  if (version < kLocalDampingCheckpointVersion && !local_damping_of_bodies(run.scene).empty())
    throw InputError("checkpoint '" + path + "' has format version " + std::to_string(version) +
                     ", written before checkpoints kept local damping's state, and this scene has local "
                     "damping (a material's local_damping > 0): it cannot continue this run");
  const bool has_rolling = ark ? c.arkode.rolling != 0 : !c.stepper.rolling_history.empty();
  if (!ark && c.stepper.slots.empty() ? false : has_rolling != rolling)
    throw InputError("checkpoint '" + path + "' " +
                     (rolling
                          ? "holds no rolling-resistance history, and this scene has rolling resistance (a "
                            "pair's rolling_friction > 0)"
                          : "holds rolling-resistance history, and this scene has none (every "
                            "rolling_friction is 0)") +
                     ": give the materials it was written with");
  if (c.scene_fingerprint != scene_fingerprint(run.scene))
    throw InputError("checkpoint '" + path +
                     "' was written for another scene (bodies, masses or shapes differ from " +
                     "this config's bodies file)");
  const double dt = ark ? c.arkode.dt_s : c.stepper.dt_s;
  if (dt != run.dt_s) {
    std::ostringstream m;
    m.precision(17);
    m << "checkpoint '" << path << "' was written with dt = " << dt << " s, this run has dt = " << run.dt_s
      << " s: give the same run.dt (or run.dt_factor)";
    throw InputError(m.str());
  }
  const std::size_t n = run.scene.bodies.size();
  if (ark ? c.arkode.body_count != n || c.arkode.y.size() < 6 * n + 3
          : c.stepper.state.body_count != n || c.stepper.state.data.size() != 6 * n)
    throw InputError("checkpoint '" + path + "' is corrupted: its body state does not fit the scene");
  if (c.step() >= run.steps)
    throw InputError("checkpoint '" + path + "' is at step " + std::to_string(c.step()) +
                     ", not before run.steps = " + std::to_string(run.steps) + ": nothing to continue");
  return c;
}

void apply_materials(const RunConfig& config, Scene& scene) {
  scene.material = config.material;
  scene.named_materials = config.named_materials;
  scene.pair_overrides = config.pair_overrides;
  scene.wall_material = config.wall_material.empty() ? -1 : material_index(config, config.wall_material);
}

void check_periodic_bodies(const RunConfig& config, const Scene& scene) {
  const double skin_m = config.skin_m > 0.0 ? config.skin_m : default_skin(scene);
  try {
    check_periodic_cell(scene, scene.domain, skin_m * (scene.boundary.moves(scene.domain) ? 1.5 : 1.0));
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
}

void build_scene(const RunConfig& config, Scene& scene) {
  scene.domain = config.domain;
  scene.boundary = config.boundary;
  scene.gravity_m_s2 = config.gravity_m_s2;
  apply_materials(config, scene);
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
  c.events = event_mode_of(config.arkode.events);
  c.paths.threaded = run_threads(config.threads) > 1;
  return c;
}

void choose_time_step(const RunConfig& config, PreparedRun& run, std::uint64_t default_steps) {
  const DashpotVelocity dashpot =
      config.dashpot == "lagged" ? DashpotVelocity::lagged : DashpotVelocity::extrapolated;
  run.critical = critical_time_step(run.scene, dashpot);
  if (config.critical_dt == "assembly") {
    // The assembly's highest frequency from its contact stiffness and mass matrices (Lanczos), with the
    // damping ratio of the single-contact estimate's limiting mode.
    const AssemblyFrequency af = assembly_frequency(run.scene, run.initial.view());
    if (af.omega_max_rad_s > 0.0) {
      run.critical.omega_rad_s = af.omega_max_rad_s;
      run.critical.dt_s = central_difference_stability_limit(run.critical.zeta, dashpot) / af.omega_max_rad_s;
      run.critical.mode = "assembly (" + std::to_string(af.contacts) + " contacts)";
    } else {
      run.critical.mode += " (run.critical_dt = assembly: no contacts yet, single-contact estimate used)";
    }
  }
  const double dt_c = run.critical.dt_s;
  if (config.dt_s > 0.0) {
    run.dt_s = config.dt_s;
  } else {
    if (!std::isfinite(dt_c))
      throw InputError("run.dt = 0 but no free body gives a critical time step: set run.dt");
    run.dt_s = config.dt_factor * dt_c;
  }
  if (std::isfinite(dt_c) && run.dt_s > dt_c && !config.allow_unstable) {
    std::ostringstream s;
    s << "run.dt = " << run.dt_s << " s is above the critical time step " << dt_c << " s ("
      << run.critical.mode << " mode); use a smaller dt, or set run.allow_unstable = true";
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
  BodiesFile file =
      read_bodies_csv(resolve_path(config, config.bodies_file), config.material, config.named_materials);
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
  // Bodies must lie inside the domain (free ones; fixed ones may form the boundary). Along a periodic
  // direction a body may straddle the cell's edge (its centre is wrapped into the cell at the start, and
  // bodies.csv holds wrapped centres), so only a walled direction bounds it.
  const StateView view = run.initial.view();
  for (std::uint32_t p = 0; p < run.scene.primitives.size(); ++p) {
    const PrimitiveRef& ref = run.scene.primitives[p];
    if (run.scene.bodies[ref.body].fixed) continue;
    const Aabb box = primitive_box(run.scene, view, p, 0.0);
    const Domain& d = run.scene.domain;
    const double slack = run.scene.bodies[ref.body].shapes[ref.shape].radius_m;
    const bool outside_x = !d.periodic_x && (box.lo.x < d.xmin_m - slack || box.hi.x > d.xmax_m + slack);
    const bool outside_y = !d.periodic_y && (box.lo.y < d.ymin_m - slack || box.hi.y > d.ymax_m + slack);
    if (outside_x || outside_y) {
      std::ostringstream s;
      s << "body " << run.scene.bodies[ref.body].user_id << " (shape " << ref.shape
        << ") lies outside the domain [" << d.xmin_m << ", " << d.xmax_m << "] x [" << d.ymin_m << ", "
        << d.ymax_m << "]";
      throw InputError(s.str());
    }
  }
  check_periodic_bodies(config, run.scene);
  // No two bodies may start so deeply overlapped that the first step explodes.
  ContactList list;
  ForceResult res;
  record_contacts_at(run.scene, view, list, res);
  if (res.max_overlap_ratio > 0.5) {
    for (const ContactRecord& c : res.contacts) {
      const ContactSlot& slot = list.slots[c.slot];
      const double ra = run.scene.primitives[slot.primitive_a].characteristic_radius_m;
      const double rb =
          slot.key.is_wall() ? ra : run.scene.primitives[slot.primitive_b].characteristic_radius_m;
      if (c.overlap_m / std::min(ra, rb) > 0.5) {
        std::ostringstream s;
        s << "bodies " << run.scene.bodies[slot.key.body_a].user_id << " and "
          << (slot.key.is_wall() ? std::string("the wall")
                                 : std::to_string(run.scene.bodies[slot.key.body_b].user_id))
          << " start overlapped by " << c.overlap_m << " m, " << c.overlap_m / std::min(ra, rb)
          << " of the smaller radius (at most 0.5 is allowed): the first step would explode";
        throw InputError(s.str());
      }
    }
  }
  choose_time_step(config, run);
  return run;
}

Progress::Progress(const std::string& mode, std::uint64_t total_steps, double dt_s, std::uint64_t first_step)
    : enabled_(mode != "off"),
      tty_(::isatty(2) != 0),
      total_(total_steps),
      first_(first_step),
      dt_(dt_s),
      start_(now_s()) {
  if (mode == "on") enabled_ = true;
}

void Progress::update(std::uint64_t step, double energy_error_j, double turnover_j, bool force) {
  if (!enabled_) return;
  const double t = now_s();
  const double interval = tty_ ? 0.2 : 5.0;
  if (!force && t - last_ < interval) return;
  last_ = t;
  const double elapsed = t - start_;
  const double rate = elapsed > 0 ? static_cast<double>(step - std::min(step, first_)) / elapsed : 0.0;
  const double left = rate > 0 ? static_cast<double>(total_ - std::min(step, total_)) / rate : 0.0;
  std::ostringstream s;
  s << "step " << step << "/" << total_ << "  t = " << std::setprecision(4) << static_cast<double>(step) * dt_
    << " s  " << std::setprecision(3) << rate << " steps/s  " << std::fixed << std::setprecision(0) << left
    << " s left  " << std::defaultfloat << std::setprecision(3) << "energy_error " << energy_error_j << " J ("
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
                        const RunObserver& observer, const RunCheckpoint* restart,
                        const std::string& restart_path) {
  namespace fs = std::filesystem;
  const fs::path dir(out_dir);
  std::unique_ptr<Stepper> stepper = make_stepper(run.scene, run.initial, stepper_choice(config, run.dt_s));
  auto* central = dynamic_cast<CentralDifference*>(stepper.get());
  auto* arkode = dynamic_cast<ArkodeStepper*>(stepper.get());
  if (restart) {
    const bool ark = restart->kind == CheckpointKind::arkode;
    if (ark ? !arkode : !central)
      throw InputError("checkpoint '" + restart_path + "' was written under run.integrator = " +
                       checkpoint_kind_name(restart->kind) + ", this run uses " + config.integrator);
    try {
      if (ark)
        arkode->restore(restart->arkode);
      else
        central->restore(restart->stepper);
    } catch (const std::invalid_argument& e) {
      throw InputError("checkpoint '" + restart_path + "' does not fit this run: " + e.what());
    }
  }
  const std::uint64_t first = stepper->step();
  std::string keep_from = (dir / "history.csv").string();
  if (restart) {
    const fs::path beside = fs::path(restart_path).parent_path() / "history.csv";
    if (fs::exists(beside)) keep_from = beside.string();
  }
  HistoryAppender history((dir / "history.csv").string(), keep_from, first, config.output_every,
                          restart != nullptr);
  std::string walls_from = (dir / "walls.csv").string();
  if (restart) {
    const fs::path beside = fs::path(restart_path).parent_path() / "walls.csv";
    if (fs::exists(beside)) walls_from = beside.string();
  }
  HistoryAppender walls((dir / "walls.csv").string(), walls_from, first, config.output_every,
                        restart != nullptr, kWallsHeader);
  const auto write_walls = [&](const LedgerRow& r) {
    walls.write_line(walls_row_text(r.step, r.time_s, stepper->boundary_state(), stepper->boundary_sums(),
                                    run.scene.domain));
  };
  LedgerRow row = stepper->row();
  const LedgerRow row0 = restart ? restart->row0 : row;
  if (!restart) {
    history.write(row);
    write_walls(row);
  }
  if (observer.on_row) observer.on_row(row, *stepper);
  Progress progress(config.progress, run.steps, run.dt_s, first);

  const fs::path vtk_dir = dir / "vtk";
  std::vector<std::pair<std::string, double>> vtk_entries;
  auto write_vtk = [&](std::uint64_t step) {
    const std::string name = vtp_file_name(step);
    const std::vector<ContactRecord> contacts = stepper->contacts();
    const std::vector<ContactSlot> none;
    const std::vector<ContactSlot>& slots = central ? central->contact_list().slots : none;
    write_vtp((vtk_dir / name).string(), run.scene, stepper->synchronized_state(), contacts, slots,
              stepper->boundary_state().box);
    vtk_entries.emplace_back(name, static_cast<double>(step) * run.dt_s);
    write_pvd((vtk_dir / "run.pvd").string(), vtk_entries);
  };
  if (config.vtk_every > 0) {
    fs::create_directories(vtk_dir);
    if (restart) {
      for (std::uint64_t k = 0; k <= first; k += config.vtk_every)
        if (fs::exists(vtk_dir / vtp_file_name(k)))
          vtk_entries.emplace_back(vtp_file_name(k), static_cast<double>(k) * run.dt_s);
      write_pvd((vtk_dir / "run.pvd").string(), vtk_entries);
    } else {
      write_vtk(0);
    }
  }
  auto write_checkpoint = [&](const std::string& name) {
    if (!central && !arkode) return;
    RunCheckpoint c;
    c.scene_fingerprint = scene_fingerprint(run.scene);
    c.row0 = row0;
    if (central) {
      c.stepper = central->checkpoint();
    } else {
      c.kind = CheckpointKind::arkode;
      c.arkode = arkode->checkpoint();
    }
    write_checkpoint_file((dir / name).string(), encode_checkpoint(c), c.kind);
  };
  auto write_final = [&]() {
    // Wrapped into the cell where it is now (between list builds a centre may stand outside it).
    BodyStateArray s = stepper->synchronized_state();
    wrap_into_cell(stepper->boundary_state().box, s.position(), s.body_count);
    write_state_csv((dir / "state.csv").string(), run.scene, s);
    write_bodies_csv((dir / "bodies.csv").string(), run.scene, s);
  };
  try {
    std::uint64_t step = first;
    while (step < run.steps) {
      step = std::min({run.steps, next_multiple(step, config.output_every),
                       next_multiple(step, config.checkpoint_every), next_multiple(step, config.vtk_every)});
      stepper->advance_to(step);
      if (step % config.output_every == 0 || step == run.steps) {
        row = stepper->row();
        history.write(row);
        write_walls(row);
        const double turn = energy_turnover(row, row0);
        if (config.max_energy_error > 0.0 && std::abs(row.energy_error_j) > config.max_energy_error * turn &&
            turn > 0.0) {
          std::ostringstream s;
          s << "energy_error " << row.energy_error_j << " J is " << std::abs(row.energy_error_j) / turn
            << " of the energy turnover at step " << row.step
            << ", above run.max_energy_error = " << config.max_energy_error;
          throw BlowUp(s.str(), row.step, row.max_overlap_body);
        }
        if (observer.on_row) observer.on_row(row, *stepper);
        progress.update(step, row.energy_error_j, turn, step == run.steps);
      }
      if (config.vtk_every > 0 && step % config.vtk_every == 0) write_vtk(step);
      if (config.checkpoint_every > 0 && step % config.checkpoint_every == 0) write_checkpoint("checkpoint");
    }
  } catch (const BlowUp& e) {
    progress.finish();
    write_final();
    write_checkpoint("checkpoint_blowup");
    const std::string body = blow_up_body(run.scene, stepper->synchronized_state(), e.body);
    if (body.empty()) throw;
    throw BlowUp(std::string(e.what()) + " (" + body + ")", e.step, e.body);
  }
  progress.finish();
  write_final();
  std::cout << stepper->statistics() << "\n";
  return row;
}

int run_program(int argc, const char* const* argv) {
  RunConfig config;
  HelpFormat help = HelpFormat::none;
  std::string restart_path;
  try {
    if (!parse_command_line(argc, argv, config, help, &restart_path)) {
      std::cout << help_text(help, arkode_table_names());
      return 0;
    }
    const int threads = apply_thread_count(config.threads);
    std::cout << "dem2d: " << threads << " OpenMP thread" << (threads > 1 ? "s" : "") << " (run.threads)\n";
    if (config.mode == "generate") return run_generate_mode(config);
    if (!restart_path.empty() && config.mode != "compute")
      throw InputError("--restart needs run.mode = compute");
    PreparedRun run = prepare_compute_run(config);
    RunCheckpoint restart;
    if (!restart_path.empty()) {
      restart = load_checkpoint(restart_path, run);
      const bool ark = restart.kind == CheckpointKind::arkode;
      if (ark != (config.integrator == "arkode"))
        throw InputError("checkpoint '" + restart_path + "' was written under run.integrator = " +
                         checkpoint_kind_name(restart.kind) + ", this run uses " + config.integrator);
      if (ark) {
        const std::string why =
            arkode_checkpoint_mismatch(restart.arkode, run.scene, stepper_choice(config, run.dt_s));
        if (!why.empty()) throw InputError("checkpoint '" + restart_path + "' does not fit this run: " + why);
      }
    }
    // A restart continues in run.output, which normally holds the checkpoint: no overwrite needed.
    const bool overwrite = config.overwrite || !restart_path.empty();
    check_output_directory(config.output_dir, overwrite);
    const auto guided = static_cast<std::size_t>(std::count_if(
        run.scene.bodies.begin(), run.scene.bodies.end(), [](const Body& b) { return b.partly_guided(); }));
    std::cout << "dem2d: " << run.scene.bodies.size() << " bodies (" << run.scene.free_body_count() - guided
              << " free" << (guided ? ", " + std::to_string(guided) + " partly guided" : std::string())
              << "), " << run.scene.primitives.size() << " primitives\n"
              << "critical time step " << run.critical.dt_s << " s (" << run.critical.mode << " mode, omega "
              << run.critical.omega_rad_s << " rad/s, zeta " << run.critical.zeta << "); dt = " << run.dt_s
              << " s (" << run.dt_s / run.critical.dt_s << " of critical), " << run.steps
              << " steps, integrator " << config.integrator << "\n";
    if (!restart_path.empty())
      std::cout << "restarting from '" << restart_path << "' at step " << restart.step() << "\n";
    prepare_output_directory(config.output_dir, overwrite);
    try {
      const LedgerRow last = integrate_run(config, run, config.output_dir, {},
                                           restart_path.empty() ? nullptr : &restart, restart_path);
      std::cout << "done: step " << last.step << ", energy_error " << last.energy_error_j << " J; output in "
                << config.output_dir << "\n";
    } catch (const BlowUp& e) {
      std::cerr << "dem2d: the run blew up: " << e.what()
                << "\n(last state, bodies and checkpoint_blowup written to " << config.output_dir << ")\n";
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
