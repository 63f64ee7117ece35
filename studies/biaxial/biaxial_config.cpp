#include "biaxial_config.hpp"

#include <algorithm>
#include <stdexcept>

#include "stone_ini.hpp"
#include "study_ini.hpp"

namespace dem2d::studies {

const std::vector<std::string>& biaxial_sample_names() {
  static const std::vector<std::string> names = {"discs", "frictionless_discs", "rolling_discs", "stones"};
  return names;
}

namespace {

std::vector<double> stresses_pa(StudyIni& ini, const std::string& key) {
  std::vector<double> out;
  for (double kpa : ini.list(key)) {
    if (!(kpa > 0.0))
      throw std::invalid_argument(key + " = " + ini.text(key) + ": every confining stress must be > 0 kPa");
    out.push_back(kpa * 1e3);
  }
  if (out.empty()) throw std::invalid_argument(key + " is empty: give at least one stress (kPa)");
  return out;
}

}  // namespace

BiaxialSettings sample_settings(const BiaxialStudyConfig& config, const SampleCases& sample) {
  BiaxialSettings t = config.test;
  if (sample.cell_m > 0.0) t.cell_m = sample.cell_m;
  return t;
}

BiaxialStudyConfig read_biaxial_config(const std::string& text) {
  StudyIni ini(text);
  BiaxialStudyConfig c;
  BiaxialSettings& t = c.test;
  t.grading = read_grading(ini);
  t.shape = read_stone_shape(ini);
  t.material.density_kg_m3 = ini.positive("material.density");
  t.material.normal_stiffness_n_m = ini.positive("material.normal_stiffness");
  t.material.shear_stiffness_n_m = ini.positive("material.shear_stiffness");
  t.material.normal_damping_ratio = ini.in_range("material.normal_damping_ratio", 0.0, 1.0);
  t.material.shear_damping_ratio = ini.in_range("material.shear_damping_ratio", 0.0, 1.0);
  t.cell_m = ini.positive("cell.size");
  t.initial_void_ratio = ini.positive("cell.initial_void_ratio");
  t.seed = static_cast<std::uint64_t>(ini.in_range("cell.seed", 0.0, 9.0e15));
  t.dt_factor = ini.in_range("run.dt_factor", 1e-3, 0.5);
  t.consolidation_friction_deg = ini.in_range("consolidation.friction_angle", 0.0, 89.0);
  t.servo_alpha = ini.in_range("consolidation.servo_alpha", 1e-4, 0.5);
  t.consolidation_max_strain_rate_1_s = ini.positive("consolidation.max_strain_rate");
  t.stress_tolerance = ini.in_range("consolidation.stress_tolerance", 1e-6, 0.5);
  t.kinetic_ratio = ini.positive("consolidation.kinetic_ratio");
  t.consolidation_time_max_s = ini.positive("consolidation.time_max");
  t.inertial_number = ini.in_range("shear.inertial_number", 1e-6, 0.1);
  t.shear_servo_alpha = ini.in_range("shear.servo_alpha", 1e-4, 0.5);
  t.axial_strain = ini.in_range("shear.axial_strain", 0.01, 0.5);
  t.rows = static_cast<int>(ini.in_range("shear.rows", 10.0, 1e6));
  ShearAnalysisSettings& a = c.analysis;
  a.smoothing_strain = ini.in_range("analysis.smoothing_strain", 0.0, 0.1);
  a.dilatancy_window = ini.in_range("analysis.dilatancy_window", 1e-4, 0.2);
  a.end_window = ini.in_range("analysis.end_window", 1e-3, 0.5);
  a.levelled_sin_phi = ini.positive("analysis.levelled_sin_phi");
  a.levelled_dilatancy = ini.positive("analysis.levelled_dilatancy");
  if (a.end_window > t.axial_strain)
    throw std::invalid_argument("analysis.end_window = " + ini.text("analysis.end_window") +
                                ": must not exceed shear.axial_strain = " + ini.text("shear.axial_strain"));
  const std::vector<double> common = stresses_pa(ini, "samples.confining_stresses_kpa");
  std::vector<SampleCases> known;
  for (const std::string& name : biaxial_sample_names()) {
    const std::string key = "sample." + name;
    SampleCases s;
    s.sample.name = name;
    const std::string shape = ini.text(key + ".shape");
    if (shape != "discs" && shape != "stones")
      throw std::invalid_argument(key + ".shape = " + shape + ": must be discs or stones");
    s.sample.discs = shape == "discs";
    s.sample.friction_angle_deg = ini.in_range(key + ".friction_angle", 0.0, 89.0);
    s.confining_stresses_pa =
        ini.has(key + ".confining_stresses_kpa") ? stresses_pa(ini, key + ".confining_stresses_kpa") : common;
    if (ini.has(key + ".cell_size")) s.cell_m = ini.positive(key + ".cell_size");
    if (ini.has(key + ".rolling_friction"))
      s.sample.rolling_friction = ini.in_range(key + ".rolling_friction", 0.0, 2.0);
    known.push_back(s);
  }
  for (const std::string& name : ini.words("samples.run")) {
    const auto it =
        std::find_if(known.begin(), known.end(), [&](const SampleCases& s) { return s.sample.name == name; });
    if (it == known.end()) {
      std::string allowed;
      for (const std::string& n : biaxial_sample_names()) allowed += (allowed.empty() ? "" : ", ") + n;
      throw std::invalid_argument("samples.run = " + ini.text("samples.run") + ": no sample named '" + name +
                                  "' (the samples are " + allowed + ")");
    }
    for (const SampleCases& done : c.samples)
      if (done.sample.name == name)
        throw std::invalid_argument("samples.run = " + ini.text("samples.run") + ": '" + name + "' twice");
    c.samples.push_back(*it);
  }
  if (c.samples.empty()) throw std::invalid_argument("samples.run is empty: name at least one sample");
  ini.section("quick");
  ini.check_all_used();
  return c;
}

}  // namespace dem2d::studies
