// Generation mode (run.mode = generate), Kim et al. sec. 3: random polydisperse discs to a target
// void ratio (generator.hpp), then relaxation by the general computation (contact springs push the
// overlapping discs apart) for generate.relax_steps steps.
//
// Output directory:
//   initial.bodies.csv            the placed discs, at rest
//   snapshot_STEP.bodies.csv      at every generate.snapshots step, and at 0 and at the last step
//   generation.csv                step,max_overlap_ratio,mean_overlap_ratio,contacts per snapshot
//                                 (overlap / smaller radius, walls included; mean over contacts)
//   history.csv, state.csv, bodies.csv   as in compute mode
//   relaxed.bodies.csv            the last state; loads unchanged as compute-mode input
//   generation_summary.txt        key = value: target and achieved void ratio, N, final overlaps,
//                                 relaxed = true or false
//
// A packing whose largest overlap / radius after the last step is above generate.max_overlap_ratio
// is reported as "NOT relaxed" on stderr and with relaxed = false in generation_summary.txt. The exit
// code stays 0 (the files are valid and useful, e.g. to continue relaxing from relaxed.bodies.csv);
// scripts must read the summary. Unreachable targets exit 2 before anything is written.
#include "generate_mode.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numeric>
#include <set>
#include <sstream>

#include "atomic_file.hpp"
#include "bodies_csv.hpp"
#include "generator.hpp"
#include "input_error.hpp"
#include "run.hpp"
#include "run_output.hpp"

namespace dem2d {

namespace {

void say(std::ostream& out, const std::string& text) { out << text << std::flush; }  // one write per message

GeneratorSettings generator_settings(const RunConfig& config) {
  GeneratorSettings g;
  g.rmin_m = config.generate.rmin_m;
  g.rmax_m = config.generate.rmax_m;
  g.void_ratio = config.generate.void_ratio;
  g.seed = config.seed;
  return g;
}

}  // namespace

int run_generate_mode(const RunConfig& config_in) {
  namespace fs = std::filesystem;
  RunConfig config = config_in;
  const fs::path out_dir(config.output_dir);
  try {
    // Everything is checked before any output exists.
    GeneratedPacking packing;
    try {
      packing = generate_discs(config.domain, generator_settings(config));
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
    PreparedRun run;
    discs_to_bodies(packing.discs, config.material.density_kg_m3, run.scene.bodies, run.initial);
    build_scene(config, run.scene);
    choose_time_step(config, run, config.generate.relax_steps);
    std::set<std::uint64_t> snapshots{0, run.steps};
    for (std::uint64_t s : config.generate.snapshots) {
      if (s > run.steps) {
        std::ostringstream m;
        m << "generate.snapshots holds step " << s << ", beyond the " << run.steps << " relaxation steps";
        throw InputError(m.str());
      }
      snapshots.insert(s);
    }
    check_output_directory(config.output_dir, config.overwrite);

    // History rows must fall on every snapshot step: output_every divides them all.
    std::uint64_t every = config.output_every;
    for (std::uint64_t s : snapshots)
      if (s > 0) every = std::gcd(every, s);
    config.output_every = every;

    {
      std::ostringstream m;
      m.precision(6);
      m << "dem2d generate: target void ratio " << packing.target_void_ratio << ", achieved "
        << packing.achieved_void_ratio << " with N = " << packing.discs.size() << " discs (radius "
        << config.generate.rmin_m << " to " << config.generate.rmax_m << " m, seed " << config.seed
        << ", expected " << packing.expected_count << ")\n"
        << "critical time step " << run.critical.dt_s << " s (" << run.critical.mode
        << " mode); dt = " << run.dt_s << " s (" << run.dt_s / run.critical.dt_s << " of critical), "
        << run.steps << " relaxation steps, integrator " << config.integrator << "\n";
      say(std::cout, m.str());
    }
    prepare_output_directory(config.output_dir, config.overwrite);
    write_bodies_csv((out_dir / "initial.bodies.csv").string(), run.scene, run.initial);

    std::ofstream generation((out_dir / "generation.csv").string());
    generation << "step,max_overlap_ratio,mean_overlap_ratio,contacts\n";
    generation.precision(10);
    OverlapStatistics last;
    RunObserver observer;
    observer.on_row = [&](const LedgerRow& row, Stepper& stepper) {
      if (!snapshots.count(row.step)) return;
      const BodyStateArray state = stepper.synchronized_state();
      last = disc_overlaps(discs_of(run.scene, state), run.scene.domain);
      generation << row.step << "," << last.max_ratio << "," << last.mean_ratio << "," << last.contacts
                 << "\n"
                 << std::flush;
      write_bodies_csv((out_dir / ("snapshot_" + std::to_string(row.step) + ".bodies.csv")).string(),
                       run.scene, state);
    };
    LedgerRow final_row;
    try {
      final_row = integrate_run(config, run, config.output_dir, observer);
    } catch (const BlowUp& e) {
      say(std::cerr, "dem2d: the relaxation blew up: " + std::string(e.what()) + "\n(last state written to " +
                         config.output_dir + ")\n");
      return 3;
    }
    fs::copy_file(out_dir / "bodies.csv", out_dir / "relaxed.bodies.csv",
                  fs::copy_options::overwrite_existing);

    const bool relaxed = last.max_ratio <= config.generate.max_overlap_ratio;
    std::ostringstream summary;
    summary.precision(10);
    summary << "target_void_ratio = " << packing.target_void_ratio << "\n"
            << "achieved_void_ratio = " << packing.achieved_void_ratio << "\n"
            << "discs = " << packing.discs.size() << "\n"
            << "seed = " << config.seed << "\n"
            << "steps = " << final_row.step << "\n"
            << "dt = " << run.dt_s << "\n"
            << "max_overlap_ratio = " << last.max_ratio << "\n"
            << "mean_overlap_ratio = " << last.mean_ratio << "\n"
            << "contacts = " << last.contacts << "\n"
            << "relaxed_limit = " << config.generate.max_overlap_ratio << "\n"
            << "relaxed = " << (relaxed ? "true" : "false") << "\n";
    {
      AtomicFile f((out_dir / "generation_summary.txt").string());
      f.stream() << summary.str();
      f.commit();
    }
    std::ostringstream m;
    m.precision(4);
    if (relaxed) {
      m << "relaxed: max overlap/radius " << last.max_ratio << " <= " << config.generate.max_overlap_ratio
        << " after " << final_row.step << " steps; output in " << config.output_dir << "\n";
      say(std::cout, m.str());
    } else {
      m << "dem2d generate: NOT relaxed: max overlap/radius " << last.max_ratio
        << " is above generate.max_overlap_ratio = " << config.generate.max_overlap_ratio << " after "
        << final_row.step
        << " steps (relaxed = false in generation_summary.txt; continue from relaxed.bodies.csv or raise "
           "generate.relax_steps); output in "
        << config.output_dir << "\n";
      say(std::cerr, m.str());
    }
  } catch (const InputError& e) {
    say(std::cerr, "dem2d: " + std::string(e.what()) + "\n");
    return 2;
  }
  return 0;
}

}  // namespace dem2d
