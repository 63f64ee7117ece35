// The biaxial study: plane-strain element tests of the ballast study's grains, discs against angular
// stones, for the friction and dilatancy angles that explain the ballast study's settlement.
//
// Physics (studies/biaxial/biaxial_test.hpp, biaxial_analysis.hpp). A doubly periodic cell without gravity
// holds a random sample of the ballast grading; the cell servo consolidates it isotropically to sigma3
// (frictionless, the densest random state), then shortens the cell along y at a constant strain rate while
// the x servo keeps sigma_xx = sigma3, to 20 % axial strain. The rate holds the inertial number
// I = gamma_dot d50 sqrt(rho / p) below 1e-3 (quasi-static; GDR MiDi 2004). From the sample's stress tensor
// (the contact virial over the cell; Christoffersen, Mehrabadi & Nemat-Nasser 1981):
//   sin phi = (s1 - s3) / (s1 + s3) at the peak and at the end, the end being the critical state only
//   where stress and volume have levelled off; sin psi = -d eps_v / d gamma, gamma = eps1 - eps3, at the
//   peak (Bolton 1986); the Mohr-Coulomb envelope t = c cos phi + s sin phi through each sample's circles.
// Cases: each sample at each confining stress, independent cases of the case queue (MPI ranks and
// threads); every case builds its own sample from the same seed.
// Expected (the 2-D DEM literature cited in summary.md): angular stones are stronger than discs at the
// peak and in the critical state; frictionless discs are weakest; the envelope of a cohesionless sample
// passes near the origin.
//
// --quick: discs with and without friction in a small cell, a short fast shear (the test suite).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <sstream>

#include "biaxial_report.hpp"
#include "case_queue.hpp"
#include "checkpoint.hpp"
#include "mpi_ranks.hpp"
#include "study.hpp"
#include "study_ini.hpp"

namespace dem2d::studies {

namespace {

namespace fs = std::filesystem;

std::mutex g_print;
void say(const std::string& s) {
  std::lock_guard<std::mutex> lock(g_print);
  std::cerr << s << std::flush;
}

// A case's result between ranks (queue/case_queue.hpp), bit for bit.
std::string encode_case(const BiaxialCase& c) {
  CheckpointWriter w;
  w.text(c.sample);
  w.text(c.error);
  w.f64(c.confining_stress_pa);
  w.f64(c.seconds);
  const BiaxialResult& b = c.result;
  w.u64(b.bodies);
  w.text(b.dt_mode);
  w.u64(b.steps);
  w.u64(b.consolidation.steps);
  w.u64(b.rows_with_crossed_cores);
  const ConsolidationResult& k = b.consolidation;
  for (double v : {b.dt_s, b.d50_m, b.strain_rate_1_s, b.max_lateral_stress_error,
                   b.max_core_penetration_ratio, b.closure_ratio, k.time_s, k.stress_xx_pa, k.stress_yy_pa,
                   k.kinetic_ratio, k.void_ratio, k.cell_x_m, k.cell_y_m})
    w.f64(v);
  std::vector<double> rows;
  for (const ShearRow& r : b.rows)
    for (double v : {r.time_s, r.axial_strain, r.lateral_strain, r.volumetric_strain, r.stress_xx_pa,
                     r.stress_yy_pa, r.stress_xy_pa, r.kinetic_j, r.spring_j})
      rows.push_back(v);
  w.doubles(rows);
  return w.payload();
}

BiaxialCase decode_case(const std::string& bytes) {
  CheckpointReader r(bytes, "a biaxial case's result");
  BiaxialCase c;
  c.sample = r.text();
  c.error = r.text();
  c.confining_stress_pa = r.f64();
  c.seconds = r.f64();
  BiaxialResult& b = c.result;
  b.bodies = static_cast<std::size_t>(r.u64());
  b.dt_mode = r.text();
  b.steps = r.u64();
  b.consolidation.steps = r.u64();
  b.rows_with_crossed_cores = r.u64();
  ConsolidationResult& k = b.consolidation;
  for (double* v : {&b.dt_s, &b.d50_m, &b.strain_rate_1_s, &b.max_lateral_stress_error,
                    &b.max_core_penetration_ratio, &b.closure_ratio, &k.time_s, &k.stress_xx_pa,
                    &k.stress_yy_pa, &k.kinetic_ratio, &k.void_ratio, &k.cell_x_m, &k.cell_y_m})
    *v = r.f64();
  const std::vector<double> rows = r.doubles();
  for (std::size_t i = 0; i + 9 <= rows.size(); i += 9)
    b.rows.push_back({rows[i], rows[i + 1], rows[i + 2], rows[i + 3], rows[i + 4], rows[i + 5], rows[i + 6],
                      rows[i + 7], rows[i + 8]});
  r.finish();
  return c;
}

int run_biaxial(const StudyOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  BiaxialStudyConfig config;
  try {
    config = read_biaxial_config(
        study_ini_text(options.config_dir + "/biaxial/biaxial.ini", options.quick, options.overrides));
  } catch (const std::exception& e) {
    std::cerr << "dem2d-study biaxial: studies/biaxial/biaxial.ini: " << e.what() << "\n";
    return 2;
  }
  // The cell must stay longer than twice the reach of the largest grains (docs/boundaries.md) through the
  // consolidation (to e = 0.15 at the densest, below random close packing) and the axial strain.
  try {
    for (const SampleCases& s : config.samples) {
      const BiaxialSettings t = sample_settings(config, s);
      const double shortest_side =
          t.cell_m * std::sqrt((1.0 + 0.15) / (1.0 + t.initial_void_ratio)) * (1.0 - t.axial_strain);
      const double needed = shortest_cell_m(s.sample, t);
      if (shortest_side <= needed) {
        std::ostringstream m;
        m << (s.cell_m > 0.0 ? "sample." + s.sample.name + ".cell_size" : std::string("cell.size")) << " = "
          << t.cell_m << ": sample " << s.sample.name << " needs a periodic cell longer than " << needed
          << " m (twice the reach of a pair of its largest grains), but the cell would shorten to "
          << "about " << shortest_side << " m by consolidation and " << t.axial_strain
          << " axial strain (shear.axial_strain): give a size above " << t.cell_m * needed / shortest_side;
        throw std::invalid_argument(m.str());
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "dem2d-study biaxial: studies/biaxial/biaxial.ini: " << e.what() << "\n";
    return 2;
  }
  struct Job {
    const SampleCases* sample;
    double sigma3_pa;
  };
  std::vector<Job> jobs;
  std::vector<double> cost;
  for (const SampleCases& s : config.samples)
    for (double sigma3 : s.confining_stresses_pa) {
      jobs.push_back({&s, sigma3});
      // Shear steps scale as 1 / sqrt(sigma3), the bodies as the cell's area; a stone costs about fifty
      // discs (a smaller step, the polygon contact).
      const double cell_m = sample_settings(config, s).cell_m;
      cost.push_back((s.sample.discs ? 1.0 : 50.0) * cell_m * cell_m / std::sqrt(sigma3));
    }
  const fs::path out_dir = options.output_dir;
  if (queue::writes_outputs()) {
    fs::create_directories(out_dir);
    std::cout << "dem2d-study biaxial: " << (options.quick ? "quick, " : "") << jobs.size()
              << " cases, output in " << out_dir.string() << "\n"
              << std::flush;
  }
  queue::CaseQueueOptions queue_options;
  queue_options.label = "biaxial";
  queue_options.cost = cost;
  const std::vector<BiaxialCase> cases = queue::run_cases<BiaxialCase>(
      jobs.size(),
      [&](std::size_t j) {
        const auto start = std::chrono::steady_clock::now();
        BiaxialCase c;
        c.sample = jobs[j].sample->sample.name;
        c.confining_stress_pa = jobs[j].sigma3_pa;
        try {
          c.result = run_biaxial_test(jobs[j].sample->sample, jobs[j].sigma3_pa,
                                      sample_settings(config, *jobs[j].sample), say);
        } catch (const std::exception& e) {
          c.error = e.what();
        }
        c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        return c;
      },
      encode_case, decode_case, queue_options);
  if (!queue::writes_outputs()) return 0;
  std::vector<BiaxialCase> analysed = cases;
  bool failed = false;
  for (BiaxialCase& c : analysed) {
    if (c.error.empty()) {
      try {
        c.measures =
            analyse_shear(c.result.rows, config.analysis, c.result.d50_m, config.test.material.density_kg_m3);
      } catch (const std::exception& e) {
        c.error = e.what();
      }
    }
    if (!c.error.empty()) {
      failed = true;
      std::cerr << "dem2d-study biaxial: " << c.sample << " at " << c.confining_stress_pa * 1e-3
                << " kPa: " << c.error << "\n";
    }
  }
  const std::string plot_error = write_biaxial_outputs(config, analysed, out_dir.string(), options.quick);
  {
    std::ofstream t((out_dir / "timing.txt").string());
    t << std::fixed << std::setprecision(1)
      << "runtime_s = " << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
      << "\n";
    for (const BiaxialCase& c : analysed)
      t << c.sample << "." << std::llround(c.confining_stress_pa * 1e-3) << "kpa_s = " << c.seconds << "\n";
  }
  std::ifstream summary((out_dir / "summary.md").string());
  std::cout << summary.rdbuf();
  if (!plot_error.empty()) std::cerr << "dem2d-study biaxial: figures: " << plot_error << "\n";
  return failed || !plot_error.empty() ? 1 : 0;
}

}  // namespace

DEM2D_REGISTER_STUDY("biaxial", "biaxial tests of discs and angular stones: friction and dilatancy angles",
                     run_biaxial);

}  // namespace dem2d::studies
