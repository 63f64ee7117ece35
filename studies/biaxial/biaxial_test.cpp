#include "biaxial_test.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "ballast/ballast_stones.hpp"
#include "central_difference.hpp"
#include "contact/critical_time_step.hpp"
#include "detection/contact_list.hpp"

namespace dem2d::studies {

namespace {

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

double turnover(const LedgerRow& r) {
  return std::abs(r.kinetic_j) + std::abs(r.spring_j) + std::abs(r.damping_j) + std::abs(r.slip_j) +
         std::abs(r.rolling_j) + std::abs(r.external_work_j);
}

std::array<double, 3> sample_stress(const BoundaryState& now, const BoundarySums& sums) {
  const double area = now.box.area_m2();
  return {sums.virial_n_m[0] / area, sums.virial_n_m[3] / area,
          0.5 * (sums.virial_n_m[1] + sums.virial_n_m[2]) / area};
}

// The next stage of the test: a stepper on `scene` (same bodies, new controls or friction) that continues
// `from` where it stands, contact springs and ledger included.
std::unique_ptr<CentralDifference> continue_on(Scene& scene, const CentralDifference& from,
                                               const CentralDifferenceSettings& cd) {
  scene.domain = from.boundary_state().box;
  scene.finalize();
  auto next = std::make_unique<CentralDifference>(scene, from.synchronized_state(), cd);
  next->restore(from.checkpoint());
  return next;
}

void loose_sample(const BiaxialSample& sample, const BiaxialSettings& s, Scene& scene,
                  BodyStateArray& state) {
  scene.material = s.material;
  scene.material.rolling_friction = sample.rolling_friction;
  scene.gravity_m_s2 = {0.0, 0.0};
  StoneGenerationSettings g;
  g.width_m = g.height_m = s.cell_m;
  g.void_ratio = s.initial_void_ratio;
  g.max_initial_overlap_ratio = 0.0;
  g.floor = false;
  g.discs = sample.discs;
  g.seed = s.seed;
  generate_stone_bed(s.grading, s.shape, g, scene, state);
  scene.domain.periodic_x = scene.domain.periodic_y = true;
  scene.finalize();
}

}  // namespace

double shortest_cell_m(const BiaxialSample& sample, const BiaxialSettings& s) {
  Scene scene;
  BodyStateArray state;
  loose_sample(sample, s, scene, state);
  double radius = 0.0;
  for (const Body& b : scene.bodies) radius = std::max(radius, b.bounding_radius_m);
  // The contact list's skin and the allowance of a moving boundary (central_difference.cpp).
  const double skin = default_skin(scene);
  return 2.0 * (2.0 * radius + 1.5 * skin);
}

double median_sieve_m(const Grading& grading) {
  const auto& p = grading.points;
  for (std::size_t i = 0; i + 1 < p.size(); ++i)
    if (p[i + 1].percent_passing >= 50.0) {
      const double f = (50.0 - p[i].percent_passing) / (p[i + 1].percent_passing - p[i].percent_passing);
      return p[i].sieve_m + f * (p[i + 1].sieve_m - p[i].sieve_m);
    }
  return p.back().sieve_m;
}

BiaxialResult run_biaxial_test(const BiaxialSample& sample, double sigma3_pa, const BiaxialSettings& s,
                               const std::function<void(const std::string&)>& progress) {
  BiaxialResult out;
  const std::string label = sample.name + " at " + fixed(sigma3_pa * 1e-3, 0) + " kPa";
  // 1. The loose sample.
  Scene base;
  BodyStateArray state;
  loose_sample(sample, s, base, state);
  out.bodies = base.bodies.size();
  double solid_m2 = 0.0;
  for (const Body& b : base.bodies) solid_m2 += b.area_m2;
  const CriticalTimeStep crit = critical_time_step(base);
  out.dt_s = s.dt_factor * crit.dt_s;
  out.dt_mode = crit.mode;
  out.d50_m = median_sieve_m(s.grading);
  const double kn = s.material.normal_stiffness_n_m;
  CentralDifferenceSettings cd;
  cd.dt_s = out.dt_s;

  // 2. Isotropic consolidation.
  Scene consolidation = base;
  consolidation.material.friction_angle_deg = s.consolidation_friction_deg;
  BoundaryControl& bc = consolidation.boundary;
  for (CellControl& c : bc.cell) {
    c.mode = SideMode::servo;
    c.target_stress_pa = sigma3_pa;
  }
  bc.cell_servo_gain_1_s_pa = s.servo_alpha / (kn * out.dt_s);
  bc.cell_max_strain_rate_1_s = s.consolidation_max_strain_rate_1_s;
  consolidation.finalize();
  auto stepper = std::make_unique<CentralDifference>(consolidation, state, cd);
  const std::uint64_t check_every = std::max<std::uint64_t>(1, std::llround(1e-3 / out.dt_s));
  const std::uint64_t max_steps =
      static_cast<std::uint64_t>(std::ceil(s.consolidation_time_max_s / out.dt_s));
  std::uint64_t next_report = max_steps / 10;
  bool consolidated = false;
  while (!consolidated) {
    stepper->advance_to(stepper->step() + check_every);
    const LedgerRow row = stepper->row();
    check_row(row, consolidation);
    const auto stress = sample_stress(stepper->boundary_state(), stepper->boundary_sums());
    // The product-form kinetic energy (energy_ledger.hpp) is negative while velocities reverse in a step.
    const double ratio = row.spring_j > 0.0 ? std::abs(row.kinetic_j) / row.spring_j : 1e300;
    consolidated = std::abs(stress[0] / sigma3_pa - 1.0) <= s.stress_tolerance &&
                   std::abs(stress[1] / sigma3_pa - 1.0) <= s.stress_tolerance && ratio <= s.kinetic_ratio;
    ConsolidationResult& c = out.consolidation;
    c.time_s = row.time_s;
    c.stress_xx_pa = stress[0];
    c.stress_yy_pa = stress[1];
    c.kinetic_ratio = ratio;
    c.steps = stepper->step();
    if (stepper->step() >= next_report && !consolidated) {
      progress("biaxial: " + label + ": consolidating, t = " + fixed(row.time_s, 3) + " s, sigma_xx " +
               fixed(stress[0] * 1e-3, 1) + " kPa, sigma_yy " + fixed(stress[1] * 1e-3, 1) + " kPa\n");
      next_report += max_steps / 10;
    }
    if (!consolidated && stepper->step() >= max_steps) {
      std::ostringstream m;
      m << "biaxial " << label << ": the isotropic consolidation did not reach sigma3 = " << sigma3_pa
        << " Pa within " << s.consolidation_time_max_s << " s (consolidation.time_max): sigma_xx "
        << stress[0] << " Pa, sigma_yy " << stress[1] << " Pa, kinetic / stored energy " << ratio
        << " (the tolerances are consolidation.stress_tolerance = " << s.stress_tolerance
        << " and consolidation.kinetic_ratio = " << s.kinetic_ratio << ")";
      throw std::runtime_error(m.str());
    }
  }
  {
    ConsolidationResult& c = out.consolidation;
    const Domain box = stepper->boundary_state().box;
    c.cell_x_m = box.width_m();
    c.cell_y_m = box.height_m();
    c.void_ratio = (box.area_m2() - solid_m2) / solid_m2;
    progress("biaxial: " + label + ": consolidated in " + fixed(c.time_s, 3) + " s, void ratio " +
             fixed(c.void_ratio, 3) + ", " + std::to_string(out.bodies) + " bodies\n");
  }

  // 3. Shear at constant lateral stress.
  out.strain_rate_1_s = s.inertial_number * (1.0 - std::sin(kMaxDilatancyDeg * M_PI / 180.0)) *
                        std::sqrt(sigma3_pa / s.material.density_kg_m3) / (2.0 * out.d50_m);
  Scene shear = base;
  shear.material.friction_angle_deg = sample.friction_angle_deg;
  shear.boundary = bc;
  shear.boundary.cell_servo_gain_1_s_pa = s.shear_servo_alpha / (kn * out.dt_s);
  shear.boundary.cell[1].mode = SideMode::velocity;
  shear.boundary.cell[1].strain_rate_1_s = out.strain_rate_1_s;
  stepper = continue_on(shear, *stepper, cd);
  const Domain box0 = stepper->boundary_state().box;
  const std::uint64_t step0 = stepper->step();
  const double time0 = stepper->row().time_s;
  const double shear_time = -std::log(1.0 - s.axial_strain) / out.strain_rate_1_s;
  const std::uint64_t shear_steps = static_cast<std::uint64_t>(std::ceil(shear_time / out.dt_s));
  const auto add_row = [&]() {
    const BoundaryState now = stepper->boundary_state();
    const auto stress = sample_stress(now, stepper->boundary_sums());
    const LedgerRow row = stepper->row();
    ShearRow r;
    r.time_s = row.time_s - time0;
    r.axial_strain = (box0.height_m() - now.box.height_m()) / box0.height_m();
    r.lateral_strain = (box0.width_m() - now.box.width_m()) / box0.width_m();
    r.volumetric_strain = (box0.area_m2() - now.box.area_m2()) / box0.area_m2();
    r.stress_xx_pa = stress[0];
    r.stress_yy_pa = stress[1];
    r.stress_xy_pa = stress[2];
    r.kinetic_j = row.kinetic_j;
    r.spring_j = row.spring_j;
    out.rows.push_back(r);
    out.max_lateral_stress_error =
        std::max(out.max_lateral_stress_error, std::abs(stress[0] / sigma3_pa - 1.0));
    const Vec2 period_m{now.box.periodic_x ? now.box.width_m() : 0.0,
                        now.box.periodic_y ? now.box.height_m() : 0.0};
    const double core = max_stone_core_penetration_ratio(shear, stepper->synchronized_state(), period_m);
    out.max_core_penetration_ratio = std::max(out.max_core_penetration_ratio, core);
    if (core > 0.0) ++out.rows_with_crossed_cores;
  };
  add_row();
  const int rows = std::max(10, s.rows);
  int reported = 0;
  for (int k = 1; k <= rows; ++k) {
    stepper->advance_to(step0 +
                        shear_steps * static_cast<std::uint64_t>(k) / static_cast<std::uint64_t>(rows));
    check_row(stepper->row(), shear);
    add_row();
    if (10 * k / rows > reported) {
      reported = 10 * k / rows;
      const ShearRow& r = out.rows.back();
      progress("biaxial: " + label + ": shear " + std::to_string(10 * reported) + "%, axial strain " +
               fixed(100.0 * r.axial_strain, 1) + "%, sin phi " + fixed(r.principal().sin_phi(), 3) +
               ", volumetric strain " + fixed(100.0 * r.volumetric_strain, 2) + "%\n");
    }
  }
  const LedgerRow last = stepper->row();
  out.closure_ratio = std::abs(last.energy_error_j) / turnover(last);
  out.steps = stepper->step();
  return out;
}

}  // namespace dem2d::studies
