// A biaxial (plane-strain) element test on a doubly periodic cell of ballast: discs or angular stones
// of the ballast grading (src/ballast/ballast_stones.hpp), no gravity, no walls.
//
//   1. Sample. The grains are placed at random without overlap in the square cell of side cell_m at a
//      loose void ratio (generate_stone_bed, max_initial_overlap_ratio 0), and the cell is made periodic
//      in x and y (docs/boundaries.md).
//   2. Isotropic consolidation to sigma3: both cell axes servo-controlled to sigma_xx = sigma_yy = sigma3
//      (YADE's PeriTriaxController, PFC's periodic space):
//        eps_dot = clamp(G (sigma3 - sigma_axis), -eps_dot_max, eps_dot_max),  G = alpha / (kn dt),
//      so that one step corrects the fraction alpha of the stress error when the sample's modulus is about
//      kn (PFC's servo gain, docs/boundaries.md). The contacts take `consolidation_friction_deg` meanwhile
//      (0: frictionless consolidation, which packs the grains to their densest random state; then the
//      sample's friction is switched on, which changes no force). The sample's rolling resistance acts
//      from the start: without tangential forces nothing turns the grains, so it changes no force during
//      a frictionless consolidation either, and the contacts keep one set of parts throughout. Consolidated
//      when both stresses are within stress_tolerance of sigma3 and the kinetic energy is below kinetic_ratio
//      of the energy stored in the contact springs (a quasi-static state).
//   3. Shear: the y axis shortens at the constant strain rate eps1_dot (dL/dt = -eps1_dot L) while the x
//      axis stays servo-controlled to sigma3 (constant lateral stress), to the axial strain `axial_strain`.
//      The rate keeps the inertial number I = gamma_dot d50 sqrt(rho / p) below inertial_number:
//        eps1_dot = inertial_number (1 - sin psi_max) sqrt(sigma3 / rho) / (2 d50),  psi_max = 30 deg,
//      since p >= sigma3 and, with sin psi = -d eps_v / d gamma = -(eps1_dot + eps3_dot) / (eps1_dot -
//      eps3_dot), gamma_dot = 2 eps1_dot / (1 - sin psi) <= 2 eps1_dot / (1 - sin psi_max) while the sample
//      dilates at no more than psi_max (biaxial_analysis.hpp measures I on the rows).
// The stages are one run: each continues the last one's stepper state (contact springs, ledger) with the
// new controls (CentralDifference::restore), so the ledger closes over the whole test.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ballast/ballast_stones.hpp"
#include "biaxial_analysis.hpp"
#include "model/material.hpp"

namespace dem2d::studies {

// The largest dilatancy angle the shear rate allows for (header comment).
inline constexpr double kMaxDilatancyDeg = 30.0;

struct BiaxialSample {
  std::string name;
  bool discs = true;                 // discs of diameter = sieve size, or angular stones
  double friction_angle_deg = 40.0;  // of the contacts while shearing
  double rolling_friction = 0.0;     // mu_r of the rolling part (part_rolling.hpp), in every stage
};

struct BiaxialSettings {
  Grading grading;
  StoneShapeSettings shape;
  Material material;                // density, stiffness, damping (its friction angle is the sample's)
  double cell_m = 0.7;              // side of the square cell the loose sample is placed in
  double initial_void_ratio = 1.0;  // of the random placement
  std::uint64_t seed = 1;
  double dt_factor = 0.25;  // of the critical step (critical_time_step.hpp)
  double consolidation_friction_deg = 0.0;
  double servo_alpha = 0.05;        // consolidation: G = servo_alpha / (kn dt)
  double shear_servo_alpha = 0.05;  // the lateral servo while shearing, likewise
  double consolidation_max_strain_rate_1_s = 1.0;
  double stress_tolerance = 0.01;
  double kinetic_ratio = 1e-4;
  double consolidation_time_max_s = 2.0;
  double inertial_number = 1e-3;
  double axial_strain = 0.2;
  int rows = 400;  // rows over the shear
};

struct ConsolidationResult {
  double time_s = 0.0;
  double stress_xx_pa = 0.0, stress_yy_pa = 0.0;
  double kinetic_ratio = 0.0;  // E_k / E_s at the end
  double void_ratio = 0.0;     // (A_cell - A_solid) / A_solid
  double cell_x_m = 0.0, cell_y_m = 0.0;
  std::uint64_t steps = 0;
};

struct BiaxialResult {
  std::size_t bodies = 0;
  double dt_s = 0.0;
  std::string dt_mode;
  double d50_m = 0.0;
  double strain_rate_1_s = 0.0;  // eps1_dot
  ConsolidationResult consolidation;
  std::vector<ShearRow> rows;
  double max_lateral_stress_error = 0.0;  // max |sigma_xx / sigma3 - 1| over the shear rows
  // Stones: the largest penetration of two stones' cores (rings without their rounding, periodic images
  // included) over the smaller characteristic radius, over the shear rows (max_stone_overlap(),
  // ballast_stones.hpp), and the rows where some cores overlap: 0 while every pair's overlap stays below
  // the sum of its roundings, the contact's range (docs/model.md). 0 for discs.
  double max_core_penetration_ratio = 0.0;
  std::uint64_t rows_with_crossed_cores = 0;
  double closure_ratio = 0.0;  // |energy_error| / turnover over the whole test
  std::uint64_t steps = 0;
};

// The mass-median sieve size d50 of a grading (linear between its sieves).
double median_sieve_m(const Grading& grading);

// The shortest side the periodic cell may have for the sample's grains: twice the reach of a pair of the
// largest bodies, skin and boundary allowance included (check_periodic_cell, scene.hpp), from the loose
// sample the test places.
double shortest_cell_m(const BiaxialSample& sample, const BiaxialSettings& settings);

// Runs the test (header comment); progress lines go to `progress`. Throws std::runtime_error when the
// consolidation does not reach sigma3 within consolidation_time_max_s, and BlowUp when the run blows up.
BiaxialResult run_biaxial_test(const BiaxialSample& sample, double sigma3_pa, const BiaxialSettings& settings,
                               const std::function<void(const std::string&)>& progress);

}  // namespace dem2d::studies
