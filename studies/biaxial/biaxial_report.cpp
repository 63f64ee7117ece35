#include "biaxial_report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "biaxial_figures.hpp"
#include "study_figures.hpp"

namespace dem2d::studies {

namespace {

namespace fs = std::filesystem;

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

std::string sci(double v) {
  std::ostringstream s;
  s << std::scientific << std::setprecision(2) << v;
  return s.str();
}

std::string kpa_label(double pa) { return fixed(pa * 1e-3, 0); }

std::string curve_name(const BiaxialCase& c) {
  return "curves/" + c.sample + "_" + kpa_label(c.confining_stress_pa) + "kpa.csv";
}

std::ofstream open_out(const fs::path& p) {
  std::ofstream out(p);
  if (!out) throw std::runtime_error("cannot write " + p.string());
  out.precision(10);
  return out;
}

std::vector<const BiaxialCase*> of_sample(const std::vector<BiaxialCase>& cases, const std::string& sample) {
  std::vector<const BiaxialCase*> out;
  for (const BiaxialCase& c : cases)
    if (c.sample == sample && c.error.empty()) out.push_back(&c);
  return out;
}

void write_curve(const BiaxialCase& c, const fs::path& path) {
  std::ofstream out = open_out(path);
  out << "axial_strain_percent,lateral_strain_percent,volumetric_strain_percent,gamma_percent,sin_phi,"
         "sigma1_kpa,sigma3_kpa,sigma_xx_kpa,sigma_yy_kpa,sigma_xy_kpa,time_s,kinetic_j,spring_j\n";
  for (const ShearRow& r : c.result.rows) {
    const PrincipalStress p = r.principal();
    out << 100.0 * r.axial_strain << "," << 100.0 * r.lateral_strain << "," << 100.0 * r.volumetric_strain
        << "," << 100.0 * r.gamma() << "," << p.sin_phi() << "," << p.major_pa * 1e-3 << ","
        << p.minor_pa * 1e-3 << "," << r.stress_xx_pa * 1e-3 << "," << r.stress_yy_pa * 1e-3 << ","
        << r.stress_xy_pa * 1e-3 << "," << r.time_s << "," << r.kinetic_j << "," << r.spring_j << "\n";
  }
}

const char* yes_no(bool b) { return b ? "yes" : "no"; }

}  // namespace

MohrCoulombEnvelope sample_envelope(const std::vector<BiaxialCase>& cases, const std::string& sample,
                                    bool critical) {
  std::vector<PrincipalStress> circles;
  for (const BiaxialCase* c : of_sample(cases, sample))
    circles.push_back(critical ? c->measures.end_stress : c->measures.peak_stress);
  return fit_mohr_coulomb(circles);
}

std::string write_biaxial_outputs(const BiaxialStudyConfig& config, const std::vector<BiaxialCase>& cases,
                                  const std::string& out_dir_text, bool quick) {
  const fs::path out_dir = out_dir_text;
  fs::create_directories(out_dir / "curves");
  for (const BiaxialCase& c : cases)
    if (c.error.empty()) write_curve(c, out_dir / curve_name(c));
  {
    std::ofstream r = open_out(out_dir / "results.csv");
    r << "sample,confining_stress_kpa,peak_friction_angle_deg,critical_friction_angle_deg,dilatancy_angle_"
         "deg\n";
    for (const BiaxialCase& c : cases) {
      if (!c.error.empty()) continue;
      const ShearMeasures& m = c.measures;
      r << c.sample << "," << c.confining_stress_pa * 1e-3 << "," << degrees_of_sine(m.peak_sin_phi) << ","
        << degrees_of_sine(m.end_sin_phi) << "," << degrees_of_sine(m.peak_sin_psi) << "\n";
    }
  }
  {
    std::ofstream r = open_out(out_dir / "measures.csv");
    r << "sample,confining_stress_kpa,bodies,dt_s,consolidation_time_s,consolidated_sigma_xx_kpa,"
         "consolidated_sigma_yy_kpa,consolidated_void_ratio,axial_strain_rate_1_s,max_inertial_number,"
         "max_lateral_stress_error,peak_axial_strain_percent,peak_sin_phi,end_sin_phi,end_sin_phi_change,"
         "end_dilatancy_angle_deg,stress_levelled,volume_levelled,critical_state,ledger_closure,"
         "max_core_penetration_ratio,rows_with_crossed_cores,steps\n";
    for (const BiaxialCase& c : cases) {
      if (!c.error.empty()) continue;
      const BiaxialResult& b = c.result;
      const ShearMeasures& m = c.measures;
      r << c.sample << "," << c.confining_stress_pa * 1e-3 << "," << b.bodies << "," << b.dt_s << ","
        << b.consolidation.time_s << "," << b.consolidation.stress_xx_pa * 1e-3 << ","
        << b.consolidation.stress_yy_pa * 1e-3 << "," << b.consolidation.void_ratio << ","
        << b.strain_rate_1_s << "," << m.max_inertial_number << "," << b.max_lateral_stress_error << ","
        << 100.0 * m.peak_axial_strain << "," << m.peak_sin_phi << "," << m.end_sin_phi << ","
        << m.end_sin_phi_change << "," << degrees_of_sine(m.end_sin_psi) << "," << (m.stress_levelled ? 1 : 0)
        << "," << (m.volume_levelled ? 1 : 0) << "," << (m.critical_state() ? 1 : 0) << "," << b.closure_ratio
        << "," << b.max_core_penetration_ratio << "," << b.rows_with_crossed_cores << "," << b.steps << "\n";
    }
  }
  std::vector<std::string> sample_names;
  for (const SampleCases& s : config.samples) sample_names.push_back(s.sample.name);
  {
    std::ofstream mohr = open_out(out_dir / "mohr.csv");
    mohr << "sample,state,confining_stress_kpa,centre_kpa,radius_kpa\n";
    for (const BiaxialCase& c : cases) {
      if (!c.error.empty()) continue;
      for (bool critical : {false, true}) {
        const PrincipalStress& p = critical ? c.measures.end_stress : c.measures.peak_stress;
        mohr << c.sample << "," << (critical ? "end" : "peak") << "," << c.confining_stress_pa * 1e-3 << ","
             << p.mean_pa() * 1e-3 << "," << p.deviator_pa() * 1e-3 << "\n";
      }
    }
    std::ofstream env = open_out(out_dir / "envelope.csv");
    env << "sample,state,circles,valid,friction_angle_deg,cohesion_kpa\n";
    for (const std::string& name : sample_names)
      for (bool critical : {false, true}) {
        const MohrCoulombEnvelope e = sample_envelope(cases, name, critical);
        env << name << "," << (critical ? "end" : "peak") << "," << e.circles << "," << (e.valid ? 1 : 0)
            << "," << e.friction_angle_deg << "," << e.cohesion_pa * 1e-3 << "\n";
      }
  }

  std::string plot_error;
  try {
    std::vector<plots::Panel> stress, volume;
    for (const std::string& name : sample_names) {
      plots::Panel ps, pv;
      ps.title = name + ": mobilised friction";
      ps.ylabel = "sin phi = (s1 - s3) / (s1 + s3)";
      pv.title = name + ": volumetric strain (contraction > 0)";
      pv.ylabel = "volumetric strain (%)";
      ps.xlabel = pv.xlabel = "axial strain (%)";
      for (const BiaxialCase* c : of_sample(cases, name)) {
        const std::string label = "sigma3 = " + kpa_label(c->confining_stress_pa) + " kPa";
        ps.series.push_back({(out_dir / curve_name(*c)).string(), 1, 5, label, "lines"});
        pv.series.push_back({(out_dir / curve_name(*c)).string(), 1, 3, label, "lines"});
      }
      stress.push_back(ps);
      volume.push_back(pv);
    }
    const int columns = static_cast<int>(std::min<std::size_t>(3, sample_names.size()));
    plots::plot_panels(stress, columns, (out_dir / "stress_strain.png").string());
    plots::plot_panels(volume, columns, (out_dir / "volumetric_strain.png").string());
    plots::plot_mohr_coulomb((out_dir / "mohr.csv").string(), (out_dir / "envelope.csv").string(),
                             sample_names, (out_dir / "mohr_coulomb.png").string());
  } catch (const std::exception& e) {
    plot_error = e.what();
  }

  std::ostringstream md;
  const BiaxialSettings& t = config.test;
  md << "# Biaxial tests of ballast: discs against angular stones\n\n"
     << (quick ? "**Quick form (--quick): a small cell and a fast, short shear; the numbers are for the test "
                 "suite, not quasi-static.**\n\n"
               : "")
     << "Doubly periodic cell, no gravity; samples of the ballast grading (d50 = "
     << fixed(1e3 * median_sieve_m(t.grading), 1) << " mm) placed loose (e = " << t.initial_void_ratio
     << ") in a square cell (side: ";
  for (std::size_t i = 0; i < config.samples.size(); ++i)
    md << (i ? ", " : "") << config.samples[i].sample.name << " "
       << sample_settings(config, config.samples[i]).cell_m << " m";
  md << "; contact friction while shearing: ";
  for (std::size_t i = 0; i < config.samples.size(); ++i) {
    const BiaxialSample& b = config.samples[i].sample;
    md << (i ? ", " : "") << b.name << " " << b.friction_angle_deg << " deg";
    if (b.rolling_friction > 0.0) md << " and rolling resistance mu_r = " << b.rolling_friction;
  }
  md << "), consolidated isotropically to sigma3 by the cell servo with contact "
     << "friction " << t.consolidation_friction_deg << " deg, then sheared at constant lateral stress to "
     << fixed(100.0 * t.axial_strain, 0) << " % axial strain at eps1_dot = I (1 - sin " << kMaxDilatancyDeg
     << " deg) sqrt(sigma3 / rho) / (2 d50), I = " << t.inertial_number
     << ". kn = " << sci(t.material.normal_stiffness_n_m)
     << " N/m, ks = " << sci(t.material.shear_stiffness_n_m) << " N/m, damping ratio "
     << t.material.normal_damping_ratio << "; central difference at " << t.dt_factor
     << " of the critical step.\n\n"
     << "sin phi = (s1 - s3) / (s1 + s3); peak: the largest moving average over "
     << 100.0 * config.analysis.smoothing_strain << " % axial strain; end: the mean over the last "
     << 100.0 * config.analysis.end_window << " %; sin psi = -d eps_v / d gamma (gamma = eps1 - eps3) over "
     << 100.0 * config.analysis.dilatancy_window
     << " % about the peak. The end state is the critical state only if sin phi changes by at most "
     << config.analysis.levelled_sin_phi
     << " across the end window (stress levelled) and |d eps_v / d gamma| <= "
     << config.analysis.levelled_dilatancy
     << " there (volume levelled). Crossed cores (stones): the largest penetration of two cores (the "
        "rings without their rounding) over the smaller equal-area radius, and the rows of the shear where "
        "some cores overlap (0 within the contact's range).\n\n"
     << "| sample | sigma3 (kPa) | bodies | e after consolidation | peak phi (deg) | eps1 at peak (%) | psi "
        "at peak (deg) | end phi (deg) | stress / volume levelled | critical state | max I | max lateral "
        "stress error | ledger closure | crossed cores: max / rows |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  bool all_quasi_static = true, any_failed = false;
  for (const BiaxialCase& c : cases) {
    if (!c.error.empty()) {
      any_failed = true;
      md << "| " << c.sample << " | " << kpa_label(c.confining_stress_pa) << " | FAILED: " << c.error
         << " | | | | | | | | | | | |\n";
      continue;
    }
    const ShearMeasures& m = c.measures;
    all_quasi_static = all_quasi_static && m.max_inertial_number < 1e-3;
    md << "| " << c.sample << " | " << kpa_label(c.confining_stress_pa) << " | " << c.result.bodies << " | "
       << fixed(c.result.consolidation.void_ratio, 3) << " | " << fixed(degrees_of_sine(m.peak_sin_phi), 1)
       << " | " << fixed(100.0 * m.peak_axial_strain, 1) << " | " << fixed(degrees_of_sine(m.peak_sin_psi), 1)
       << " | " << fixed(degrees_of_sine(m.end_sin_phi), 1) << " | " << yes_no(m.stress_levelled) << " / "
       << yes_no(m.volume_levelled) << " | " << yes_no(m.critical_state()) << " | "
       << sci(m.max_inertial_number) << " | " << sci(c.result.max_lateral_stress_error) << " | "
       << sci(c.result.closure_ratio) << " | " << fixed(c.result.max_core_penetration_ratio, 3) << " / "
       << c.result.rows_with_crossed_cores << " of " << c.result.rows.size() << " |\n";
  }
  md << "\nMohr-Coulomb envelopes (least-squares line t = c cos phi + s sin phi through the circles):\n\n"
     << "| sample | circles | peak: phi (deg), c (kPa) | end: phi (deg), c (kPa) |\n|---|---|---|---|\n";
  for (const std::string& name : sample_names) {
    const MohrCoulombEnvelope p = sample_envelope(cases, name, false), e = sample_envelope(cases, name, true);
    const auto cell = [](const MohrCoulombEnvelope& v) {
      return v.valid ? fixed(v.friction_angle_deg, 1) + ", " + fixed(v.cohesion_pa * 1e-3, 2)
                     : std::string("(needs two stresses)");
    };
    md << "| " << name << " | " << p.circles << " | " << cell(p) << " | " << cell(e) << " |\n";
  }
  md << "\n## Reading\n\n";
  const auto mean_peak = [&](const std::string& name, bool end) {
    double sum = 0.0;
    int n = 0;
    for (const BiaxialCase* c : of_sample(cases, name)) {
      sum += degrees_of_sine(end ? c->measures.end_sin_phi : c->measures.peak_sin_phi);
      ++n;
    }
    return n ? sum / n : std::nan("");
  };
  const bool have_discs = !of_sample(cases, "discs").empty(),
             have_stones = !of_sample(cases, "stones").empty();
  if (have_discs && have_stones) {
    const double dp = mean_peak("discs", false), sp = mean_peak("stones", false);
    const double de = mean_peak("discs", true), se = mean_peak("stones", true);
    md << "- Stones against discs: mean peak friction angle " << fixed(sp, 1) << " deg against "
       << fixed(dp, 1) << " deg, end " << fixed(se, 1) << " against " << fixed(de, 1) << " deg: "
       << (sp > dp && se > de ? "the angular stones are stronger at the peak and at the end, as the 2-D "
                                "DEM literature below finds for angular against round grains."
                              : "this does NOT show angular stones stronger than discs.")
       << "\n";
  }
  if (!of_sample(cases, "rolling_discs").empty() && have_discs) {
    const double rp = mean_peak("rolling_discs", false), dp = mean_peak("discs", false);
    const double re = mean_peak("rolling_discs", true), de = mean_peak("discs", true);
    md << "- Rolling resistance: discs with mu_r give a mean peak of " << fixed(rp, 1) << " deg against "
       << fixed(dp, 1) << " deg without, end " << fixed(re, 1) << " against " << fixed(de, 1) << " deg"
       << (have_stones ? " (stones: " + fixed(mean_peak("stones", false), 1) + " / " +
                             fixed(mean_peak("stones", true), 1) + " deg)"
                       : std::string())
       << ": "
       << (rp > dp
               ? "hindering the rotations strengthens the discs, the effect Estrada et al. (2011) identify "
                 "with angularity."
               : "this does NOT show rolling resistance strengthening the discs.")
       << "\n";
  }
  if (!of_sample(cases, "frictionless_discs").empty() && have_discs)
    md << "- Frictionless discs: mean peak " << fixed(mean_peak("frictionless_discs", false), 1)
       << " deg against " << fixed(mean_peak("discs", false), 1) << " deg with friction 40 deg.\n";
  for (const BiaxialCase& c : cases)
    if (c.error.empty())
      md << "- " << c.sample << " at " << kpa_label(c.confining_stress_pa) << " kPa: the end state is "
         << (c.measures.critical_state()
                 ? "the critical state (stress and volume levelled off)"
                 : std::string("NOT a critical state: ") +
                       (c.measures.stress_levelled
                            ? ""
                            : "the stress ratio still changes (by " +
                                  fixed(c.measures.end_sin_phi_change, 3) + " across the end window)") +
                       (!c.measures.stress_levelled && !c.measures.volume_levelled ? "; " : "") +
                       (c.measures.volume_levelled ? ""
                                                   : "the volume still changes (d eps_v / d gamma = " +
                                                         fixed(-c.measures.end_sin_psi, 3) + ")"))
         << ".\n";
  md << "- Inertial number: "
     << (all_quasi_static ? "below 1e-3 in every case (quasi-static)."
                          : "NOT below 1e-3 in every case: those shears are not quasi-static.")
     << "\n";
  if (any_failed) md << "- **Some cases failed**: see the table.\n";
  if (!plot_error.empty()) md << "- **Figures failed**: " << plot_error << "\n";
  md << "\n## Published 2-D DEM results\n\n"
     << "- Azema, Estrada & Radjai (2012), \"Nonlinear effects of particle shape angularity in sheared "
        "granular "
        "media\", Phys. Rev. E: regular polygons of 3 to 60 sides "
        "under steady shear; the shear strength increases with angularity up to a maximum and saturates "
        "below six sides, while the packing fraction falls: more angular packings are looser but stronger.\n"
     << "- Ali, Kikumoto, Ciantia, Cui & Previtali (2023), \"Systematic effect of particle roundness/"
        "angularity on macro- and microscopic behavior of granular materials\", Granular Matter 25:51: DEM "
        "biaxial tests of eight convex polygon shapes (validated on aluminium rods of circular and hexagonal "
        "section): angular assemblies have higher shear strength and dilate more, the critical-state stress "
        "ratio follows roundness in one relation, and angularity restricts the grains' rotation.\n"
     << "- CEGEO (Saint-Cyr et al. 2012), \"Particle shape dependence in 2D granular media\", "
        "arXiv:1208.0499: "
        "the shear strength increases with "
        "a shape parameter eta measuring the departure from a disc, with nearly one trend for elongated, "
        "angular and non-convex shapes.\n"
     << "- Estrada, Azema, Radjai & Taboada (2011), \"Identification of rolling resistance as a shape "
        "parameter in sheared granular media\", arXiv:1105.4418: rolling "
        "resistance at the contacts of discs acts as the number of sides of regular polygons, the hindrance "
        "of rotations being the main effect of angularity.\n"
     << "\nThe samples here are small (hundreds of grains) and one realisation each: differences of a degree "
        "or two are within their scatter.\n\nFiles: results.csv, measures.csv, envelope.csv, mohr.csv, "
        "curves/*.csv; figures stress_strain.png, volumetric_strain.png, mohr_coulomb.png; wall-clock times "
        "in timing.txt.\n";
  {
    std::ofstream f = open_out(out_dir / "summary.md");
    f << md.str();
  }
  return plot_error;
}

}  // namespace dem2d::studies
