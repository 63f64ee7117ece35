#include "config.hpp"

#include <algorithm>
#include <boost/program_options.hpp>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "config_materials.hpp"
#include "config_values.hpp"
#include "edit_distance.hpp"
#include "input_error.hpp"

namespace po = boost::program_options;

namespace dem2d {

const std::vector<ConfigKey>& config_keys() {
  static const std::vector<ConfigKey> keys = [] {
    std::vector<ConfigKey> k = {
        {"run.mode", "compute", "",
         "compute (given bodies) or generate (random discs or stones to a void ratio, then relax)"},
        {"run.integrator", "central-difference", "", "central-difference or arkode"},
        {"run.dt", "0", "s", "time step; 0 takes run.dt_factor times the critical step"},
        {"run.dt_factor", "0.1", "",
         "dt as a fraction of the critical step, in (0, 1] unless allow_unstable"},
        {"run.critical_dt", "contact", "",
         "basis of dt_factor: contact (single-contact estimate) or assembly (Lanczos on the assembly)"},
        {"run.dashpot", "extrapolated", "",
         "velocity the central-difference dashpot sees: extrapolated (v_{n-1/2} + dt a_{n-1}/2, second "
         "order) "
         "or lagged (v_{n-1/2}, PFC)"},
        {"run.steps", "0", "", "number of steps (or give run.t_end)"},
        {"run.t_end", "0", "s", "end time; used when run.steps is 0"},
        {"run.output", "out/run", "", "output directory"},
        {"run.output_every", "100", "steps", "history.csv row interval"},
        {"run.seed", "1", "", "seed of the random generator (generation mode)"},
        {"run.allow_unstable", "false", "", "allow dt above the critical step"},
        {"run.overwrite", "false", "", "allow writing into an existing, non-empty output directory"},
        {"run.skin", "0", "m", "contact-list skin; 0: a tenth of the smallest free primitive radius"},
        {"run.progress", "auto", "",
         "progress line: auto (in place on a terminal, periodic otherwise), on, off"},
        {"run.max_energy_error", "0", "",
         "stop (exit 3) when |energy_error| exceeds this fraction of the energy turnover; 0: off"},
        {"run.checkpoint_every", "0", "steps",
         "write OUTPUT/checkpoint every this many steps (central difference or ARKODE); 0: off. Continue "
         "with "
         "--restart OUTPUT/checkpoint"},
        {"run.vtk_every", "0", "steps",
         "write ParaView files OUTPUT/vtk/step_NNNNNNNN.vtp and OUTPUT/vtk/run.pvd every this many steps; 0: "
         "off"},
        {"run.threads", "0", "",
         "OpenMP threads of the force pass (threaded from 2048 contact slots; same state bits for any "
         "count); "
         "0: all cores"},
        {"domain.xmin", "0", "m", "left wall"},
        {"domain.xmax", "1", "m", "right wall"},
        {"domain.ymin", "0", "m", "bottom wall"},
        {"domain.ymax", "1", "m", "top wall"},
        {"domain.wall_material", "", "",
         "material of the four walls (a [material.NAME] name, or default); unset: frictionless, undamped "
         "springs of material.wall_stiffness"},
        {"domain.periodic_x", "false", "",
         "periodic in x: no left and right walls, the cell repeats with period xmax - xmin "
         "(docs/boundaries.md)"},
        {"domain.periodic_y", "false", "", "periodic in y: no bottom and top walls, period ymax - ymin"},
        {"walls.left.mode", "fixed", "",
         "fixed, velocity (moves at walls.left.velocity) or servo (to walls.left.stress); not on a periodic "
         "direction"},
        {"walls.left.velocity", "0", "m/s",
         "mode velocity: inward speed of the left wall (negative: outward)"},
        {"walls.left.stress", "0", "Pa",
         "mode servo: target normal stress of the left wall, >= 0 (compression)"},
        {"walls.right.mode", "fixed", "",
         "fixed, velocity (moves at walls.right.velocity) or servo (to walls.right.stress); not on a "
         "periodic "
         "direction"},
        {"walls.right.velocity", "0", "m/s",
         "mode velocity: inward speed of the right wall (negative: outward)"},
        {"walls.right.stress", "0", "Pa",
         "mode servo: target normal stress of the right wall, >= 0 (compression)"},
        {"walls.bottom.mode", "fixed", "",
         "fixed, velocity (moves at walls.bottom.velocity) or servo (to walls.bottom.stress); not on a "
         "periodic direction"},
        {"walls.bottom.velocity", "0", "m/s",
         "mode velocity: inward speed of the bottom wall (negative: outward)"},
        {"walls.bottom.stress", "0", "Pa",
         "mode servo: target normal stress of the bottom wall, >= 0 (compression)"},
        {"walls.top.mode", "fixed", "",
         "fixed, velocity (moves at walls.top.velocity) or servo (to walls.top.stress); not on a periodic "
         "direction"},
        {"walls.top.velocity", "0", "m/s", "mode velocity: inward speed of the top wall (negative: outward)"},
        {"walls.top.stress", "0", "Pa",
         "mode servo: target normal stress of the top wall, >= 0 (compression)"},
        {"walls.servo_gain", "0", "m/(s Pa)",
         "G of the wall servo: inward speed = G (target - measured stress), > 0 for a servo wall (PFC's "
         "servo)"},
        {"walls.servo_max_velocity", "0", "m/s", "limit of the servo walls' speed, > 0 for a servo wall"},
        {"cell.x.mode", "fixed", "",
         "periodic direction x: fixed, strain_rate (cell.x.strain_rate) or servo (to cell.x.stress)"},
        {"cell.x.strain_rate", "0", "1/s",
         "mode strain_rate: rate of shortening of the cell along x, -dL/dt / L (negative: extension)"},
        {"cell.x.stress", "0", "Pa",
         "mode servo: target stress sigma_xx of the sample (contact virial / cell area), >= 0 (compression)"},
        {"cell.y.mode", "fixed", "",
         "periodic direction y: fixed, strain_rate (cell.y.strain_rate) or servo (to cell.y.stress)"},
        {"cell.y.strain_rate", "0", "1/s",
         "mode strain_rate: rate of shortening of the cell along y, -dL/dt / L (negative: extension)"},
        {"cell.y.stress", "0", "Pa",
         "mode servo: target stress sigma_yy of the sample (contact virial / cell area), >= 0 (compression)"},
        {"cell.servo_gain", "0", "1/(s Pa)",
         "G of the cell servo: strain rate = G (target - measured stress), > 0 for a servo cell"},
        {"cell.max_strain_rate", "0", "1/s", "limit of the servo cell's strain rate, > 0 for a servo cell"},
        {"gravity.x", "0", "m/s^2", "gravity, x"},
        {"gravity.y", "-9.81", "m/s^2", "gravity, y"},
        {"material.density", "2650", "kg/m^3", "density (mass = density * area * 1 m)"},
        {"material.normal_stiffness", "1e8", "N/m", "kn, per m thickness"},
        {"material.shear_stiffness", "5e7", "N/m", "ks, per m thickness"},
        {"material.normal_damping", "0", "N s/m", "cn, normal dashpot coefficient"},
        {"material.normal_damping_ratio", "", "",
         "zeta_n >= 0 of the contact's effective mass (instead of normal_damping)"},
        {"material.shear_damping", "0", "N s/m", "cs, shear dashpot coefficient"},
        {"material.shear_damping_ratio", "", "", "zeta_s >= 0 (instead of shear_damping)"},
        {"material.friction_angle", "30", "deg", "Coulomb friction angle in [0, 90)"},
        {"material.clip_tension", "true", "",
         "clip the total normal force at zero (the dashpot never pulls)"},
        {"material.wall_stiffness", "0", "N/m",
         "stiffness of the frictionless walls (no domain.wall_material); 0: each body's material's "
         "normal_stiffness"},
        {"material.polygon_rounding", "0", "m", "rounding radius of polygons; 0: 1% of each polygon's size"},
        {"material.rolling_friction", "0", "",
         "rolling resistance mu_r >= 0: limit torque mu_r R* F_n, R* = r1 r2/(r1 + r2) between circles, r "
         "against a "
         "wall or a flat body (Ai et al. 2011, model C); 0: none"},
        {"material.rolling_damping_ratio", "0.3", "",
         "damping ratio eta_r >= 0 of the rolling dashpot, C_r = 2 eta_r sqrt(I_r k_r), acting while the "
         "rolling "
         "spring is below its limit"},
        {"material.local_damping", "0", "",
         "local (non-viscous) damping alpha in [0, 1) as in PFC and YADE: each degree of freedom of a free "
         "body gets -alpha |F| sign(v) added to its unbalanced force F (docs/model.md; slows free fall to "
         "(1 - alpha) g, does not conserve momentum)"},
        {"bodies.file", "", "", "bodies CSV (compute mode); relative to the config file"},
        {"generate.shape", "disc", "",
         "disc (random discs, rmin to rmax) or stone (random convex polygon stones graded by "
         "generate.grading)"},
        {"generate.rmin", "0", "m",
         "smallest disc radius (shape = disc, uniform radii; or give generate.grading)"},
        {"generate.rmax", "0", "m", "largest disc radius (shape = disc, uniform radii)"},
        {"generate.void_ratio", "", "",
         "target 2-D void ratio e = void area / solid area; unset: 0.2 for discs, 0.8 for stones (random "
         "placement of the default stones jams near 0.6)"},
        {"generate.relax_steps", "10000", "",
         "relaxation steps at the material's friction angle, after placement and any densification"},
        {"generate.densify_steps", "0", "",
         "densification: steps relaxed at generate.densify_friction before the relax_steps (0: none, the "
         "paper's path)"},
        {"generate.densify_friction", "0", "deg",
         "friction angle during the densify_steps, in [0, material.friction_angle] (then the material's is "
         "restored)"},
        {"generate.placement_overlap", "0.7", "",
         "largest overlap of two discs at placement, a fraction of the smaller radius in [0, 1) (shape = "
         "disc)"},
        {"generate.snapshots", "0,500", "steps",
         "steps at which generation.csv rows and bodies files are written"},
        {"generate.max_overlap_ratio", "0.005", "", "largest overlap / radius that counts as relaxed"},
        {"generate.grading", "22.4:0, 31.5:13, 40:47.5, 50:84.5, 63:100", "mm:%",
         "grading curve: SIEVE:PERCENT pairs, sieve size in mm increasing, percent passing by mass from 0 to "
         "100 (default: a typical 31.5/63 mm ballast envelope, generation/grading.hpp); stones always, discs "
         "when given instead of rmin and rmax (sieve size = diameter)"},
        {"generate.vertices_min", "5", "", "fewest vertices of a stone (shape = stone), 3 to vertices_max"},
        {"generate.vertices_max", "8", "", "most vertices of a stone, vertices_min to 64"},
        {"generate.elongation_min", "1.2", "",
         "smallest elongation of a stone (length / smallest caliper width), 1 to elongation_max"},
        {"generate.elongation_max", "1.8", "", "largest elongation of a stone, elongation_min to 4"},
        {"generate.angularity_min", "0.05", "",
         "smallest radial jitter of a stone's vertices (fraction of the ellipse radius), 0 to "
         "angularity_max"},
        {"generate.angularity_max", "0.25", "", "largest radial jitter, angularity_min to below 0.6"},
        {"generate.stone_rounding", "0.0005", "m",
         "contact rounding radius of the stones, >= 0 and below a quarter of the smallest sieve size"},
        {"generate.stone_placement_overlap", "0.1", "",
         "largest penetration of two stones at placement, a fraction of half the smaller sieve size, in [0, "
         "1) "
         "(deeper placements let stones pass through each other during relaxation)"},
        {"arkode.table", "classic-rk4", "",
         "Butcher table: a SUNDIALS ERK name or forward-euler, explicit-midpoint, classic-rk4, ssprk3"},
        {"arkode.adaptive", "false", "", "error-controlled steps (true) or fixed steps of run.dt (false)"},
        {"arkode.rtol", "1e-6", "", "relative tolerance (adaptive)"},
        {"arkode.atol", "1e-9", "", "absolute tolerance (adaptive)"},
        {"arkode.max_step", "0", "s", "largest adaptive step; 0: no limit"},
        {"arkode.events", "none", "",
         "switches of the contact branches located as events (steps cut at them): none, contacts (onset and "
         "separation) or all (also the normal clip, stick to slip, slip to stick, local damping's sign and "
         "the rolling spring's yield and return); true = contacts, false = none (docs/integrators.md)"},
    };
    add_named_section_keys(k);
    return k;
  }();
  return keys;
}

namespace {

po::options_description make_options() {
  po::options_description desc("configuration keys (INI [section] key = value, or --section.key=value)");
  for (const ConfigKey& k : config_keys())
    desc.add_options()(k.name.c_str(), po::value<std::string>(), k.description.c_str());
  return desc;
}

[[noreturn]] void unknown_key(const std::string& key, const std::string& where) {
  std::string best = named_key_suggestion(key);
  std::size_t best_d = best.empty() ? 1000 : 0;
  for (const ConfigKey& k : config_keys()) {
    const std::size_t d = edit_distance(key, k.name);
    if (d < best_d) {
      best_d = d;
      best = k.name;
    }
  }
  std::ostringstream s;
  s << "unknown key '" << key << "'" << where;
  if (best_d <= 3) s << "; did you mean '" << best << "'?";
  s << " (dem2d --help lists every key)";
  throw InputError(s.str());
}

const char* const kSideNames[4] = {"left", "right", "bottom", "top"};
const char* const kAxisNames[2] = {"x", "y"};

SideMode side_mode(const Values& v, const std::string& key, const char* moving_name) {
  const std::string s = v.str(key);
  if (s == "fixed") return SideMode::fixed;
  if (s == moving_name) return SideMode::velocity;
  if (s == "servo") return SideMode::servo;
  refuse(key, "'" + s + "'", std::string("fixed, ") + moving_name + " or servo");
}

BoundaryControl boundary_from_values(const Values& v) {
  BoundaryControl b;
  for (unsigned w = 0; w < 4; ++w) {
    const std::string base = std::string("walls.") + kSideNames[w];
    b.wall[w].mode = side_mode(v, base + ".mode", "velocity");
    b.wall[w].inward_velocity_m_s = v.number(base + ".velocity");
    b.wall[w].target_stress_pa = v.number(base + ".stress");
  }
  for (unsigned a = 0; a < 2; ++a) {
    const std::string base = std::string("cell.") + kAxisNames[a];
    b.cell[a].mode = side_mode(v, base + ".mode", "strain_rate");
    b.cell[a].strain_rate_1_s = v.number(base + ".strain_rate");
    b.cell[a].target_stress_pa = v.number(base + ".stress");
  }
  b.servo_gain_m_s_pa = v.number("walls.servo_gain");
  b.servo_max_velocity_m_s = v.number("walls.servo_max_velocity");
  b.cell_servo_gain_1_s_pa = v.number("cell.servo_gain");
  b.cell_max_strain_rate_1_s = v.number("cell.max_strain_rate");
  return b;
}

RunConfig from_values(const Values& v) {
  RunConfig c;
  c.mode = v.str("run.mode");
  c.integrator = v.str("run.integrator");
  c.dt_s = v.number("run.dt");
  c.dt_factor = v.number("run.dt_factor");
  c.critical_dt = v.str("run.critical_dt");
  c.dashpot = v.str("run.dashpot");
  c.steps = v.count("run.steps");
  c.t_end_s = v.number("run.t_end");
  c.output_dir = v.str("run.output");
  c.output_every = v.count("run.output_every");
  c.seed = v.count("run.seed");
  c.allow_unstable = v.flag("run.allow_unstable");
  c.overwrite = v.flag("run.overwrite");
  c.skin_m = v.number("run.skin");
  c.progress = v.str("run.progress");
  c.max_energy_error = v.number("run.max_energy_error");
  c.checkpoint_every = v.count("run.checkpoint_every");
  c.vtk_every = v.count("run.vtk_every");
  const double threads = v.number("run.threads");
  if (threads < 0 || threads > 4096 || threads != std::floor(threads))
    refuse("run.threads", threads, "a whole number in [0, 4096]");
  c.threads = static_cast<int>(threads);
  c.domain.xmin_m = v.number("domain.xmin");
  c.domain.xmax_m = v.number("domain.xmax");
  c.domain.ymin_m = v.number("domain.ymin");
  c.domain.ymax_m = v.number("domain.ymax");
  c.domain.periodic_x = v.flag("domain.periodic_x");
  c.domain.periodic_y = v.flag("domain.periodic_y");
  c.boundary = boundary_from_values(v);
  c.gravity_m_s2 = {v.number("gravity.x"), v.number("gravity.y")};
  Material& m = c.material;
  m.density_kg_m3 = v.number("material.density");
  m.normal_stiffness_n_m = v.number("material.normal_stiffness");
  m.shear_stiffness_n_m = v.number("material.shear_stiffness");
  m.normal_damping_n_s_m = v.number("material.normal_damping");
  m.shear_damping_n_s_m = v.number("material.shear_damping");
  if (v.given("material.normal_damping_ratio")) {
    if (v.given("material.normal_damping"))
      throw InputError("material.normal_damping and material.normal_damping_ratio are both given: give one");
    m.normal_damping_ratio = v.number("material.normal_damping_ratio");
    if (m.normal_damping_ratio < 0.0)
      refuse("material.normal_damping_ratio", m.normal_damping_ratio, "a damping ratio >= 0");
  }
  if (v.given("material.shear_damping_ratio")) {
    if (v.given("material.shear_damping"))
      throw InputError("material.shear_damping and material.shear_damping_ratio are both given: give one");
    m.shear_damping_ratio = v.number("material.shear_damping_ratio");
    if (m.shear_damping_ratio < 0.0)
      refuse("material.shear_damping_ratio", m.shear_damping_ratio, "a damping ratio >= 0");
  }
  m.friction_angle_deg = v.number("material.friction_angle");
  m.clip_tension = v.flag("material.clip_tension");
  m.wall_stiffness_n_m = v.number("material.wall_stiffness");
  m.polygon_rounding_m = v.number("material.polygon_rounding");
  m.rolling_friction = v.number("material.rolling_friction");
  m.rolling_damping_ratio = v.number("material.rolling_damping_ratio");
  m.local_damping = v.number("material.local_damping");
  c.wall_material = v.str("domain.wall_material");
  read_named_sections(v, c);
  c.bodies_file = v.str("bodies.file");
  GenerateConfig& g = c.generate;
  g.shape = v.str("generate.shape");
  g.rmin_m = v.number("generate.rmin");
  g.rmax_m = v.number("generate.rmax");
  g.void_ratio = v.given("generate.void_ratio")
                     ? v.number("generate.void_ratio")
                     : (g.shape == "stone" ? kDefaultStoneVoidRatio : kDefaultDiscVoidRatio);
  g.relax_steps = v.count("generate.relax_steps");
  g.snapshots = v.list("generate.snapshots");
  g.max_overlap_ratio = v.number("generate.max_overlap_ratio");
  g.placement_overlap = v.number("generate.placement_overlap");
  g.densify_steps = v.count("generate.densify_steps");
  g.densify_friction_deg = v.number("generate.densify_friction");
  g.densify_friction_given = v.given("generate.densify_friction");
  g.grading = v.grading("generate.grading");
  g.grading_given = v.given("generate.grading");
  auto whole = [&](const std::string& key) {
    const std::uint64_t n = v.count(key);
    if (n > 1000) refuse(key, n, "a vertex count from 3 to 64");
    return static_cast<int>(n);
  };
  g.vertices_min = whole("generate.vertices_min");
  g.vertices_max = whole("generate.vertices_max");
  g.elongation_min = v.number("generate.elongation_min");
  g.elongation_max = v.number("generate.elongation_max");
  g.angularity_min = v.number("generate.angularity_min");
  g.angularity_max = v.number("generate.angularity_max");
  g.stone_rounding_m = v.number("generate.stone_rounding");
  g.stone_placement_overlap = v.number("generate.stone_placement_overlap");
  ArkodeConfig& a = c.arkode;
  a.table = v.str("arkode.table");
  a.adaptive = v.flag("arkode.adaptive");
  a.rtol = v.number("arkode.rtol");
  a.atol = v.number("arkode.atol");
  a.max_step_s = v.number("arkode.max_step");
  a.events = v.str("arkode.events");
  if (a.events == "true") a.events = "contacts";
  if (a.events == "false") a.events = "none";
  if (a.events != "none" && a.events != "contacts" && a.events != "all")
    refuse("arkode.events", "'" + v.str("arkode.events") + "'",
           "none, contacts or all (true = contacts, false = none)");
  if (c.steps == 0 && c.t_end_s <= 0.0 && !(c.mode == "generate"))
    throw InputError(
        "run.steps = 0 and run.t_end = 0: give the number of steps (run.steps) or the end time (run.t_end > "
        "0)");
  return c;
}

// The keys of named sections ([material.NAME], [pair.A.B]) are not in the options description (any name
// may stand there): they come back unregistered and go into named, unless the command line gave them
// already (it wins); any other unregistered key is unknown.
void keep_named(const po::parsed_options& parsed, std::map<std::string, std::string>& named,
                std::map<std::string, std::string>& from_here, const std::string& where) {
  for (const po::option& o : parsed.options) {
    if (!o.unregistered) continue;
    if (!is_named_section_key(o.string_key)) unknown_key(o.string_key, where);
    if (from_here.count(o.string_key)) throw InputError("a key is given twice" + where + ": " + o.string_key);
    const std::string value = o.value.empty() ? "" : o.value.front();
    from_here[o.string_key] = value;
    named.emplace(o.string_key, value);
  }
}

void parse_ini(std::istream& in, const po::options_description& desc, po::variables_map& vm,
               std::map<std::string, std::string>& named, const std::string& where) {
  try {
    const po::parsed_options parsed = po::parse_config_file(in, desc, true);
    std::map<std::string, std::string> from_file;
    keep_named(parsed, named, from_file, where);
    po::store(parsed, vm);
  } catch (const po::unknown_option& e) {
    unknown_key(e.get_option_name(), where);
  } catch (const po::multiple_occurrences& e) {
    throw InputError(std::string("a key is given twice") + where + ": " + e.what());
  } catch (const po::error& e) {
    throw InputError(std::string("cannot read the configuration") + where + ": " + e.what());
  }
}

}  // namespace

RunConfig parse_config_text(const std::string& ini_text, const std::vector<std::string>& overrides) {
  const po::options_description desc = make_options();
  po::variables_map vm;
  std::vector<std::string> args;
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos)
      throw InputError("override '" + o + "' is not of the form section.key=value");
    const std::string key = o.substr(0, eq);
    if (std::none_of(config_keys().begin(), config_keys().end(),
                     [&](const ConfigKey& k) { return k.name == key; }) &&
        !is_named_section_key(key))
      unknown_key(key, " on the command line");
    args.push_back("--" + o);
  }
  std::map<std::string, std::string> named;
  try {
    const po::parsed_options parsed = po::command_line_parser(args).options(desc).allow_unregistered().run();
    std::map<std::string, std::string> from_command_line;
    keep_named(parsed, named, from_command_line, " on the command line");
    po::store(parsed, vm);
  } catch (const po::multiple_occurrences& e) {
    throw InputError(std::string("a key is given twice on the command line: ") + e.what());
  } catch (const po::error& e) {
    throw InputError(std::string("cannot read the command line: ") + e.what());
  }
  std::istringstream in(ini_text);
  parse_ini(in, desc, vm, named, "");
  po::notify(vm);
  RunConfig c = from_values(Values(vm, named));
  validate(c);
  return c;
}

bool parse_command_line(int argc, const char* const* argv, RunConfig& config, HelpFormat& help,
                        std::string* restart_path) {
  std::vector<std::string> overrides;
  std::string config_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      help = HelpFormat::text;
      return false;
    }
    if (a == "--help=markdown") {
      help = HelpFormat::markdown;
      return false;
    }
    if (a == "--restart") {
      if (i + 1 >= argc) throw InputError("--restart needs a checkpoint path");
      if (!restart_path) throw InputError("--restart is not supported by this program");
      *restart_path = argv[++i];
      continue;
    }
    if (a.rfind("--restart=", 0) == 0) {
      if (!restart_path) throw InputError("--restart is not supported by this program");
      *restart_path = a.substr(10);
      continue;
    }
    if (a.rfind("--", 0) == 0) {
      overrides.push_back(a.substr(2));
      continue;
    }
    if (!config_path.empty())
      throw InputError("more than one config file on the command line: '" + config_path + "' and '" + a +
                       "'");
    config_path = a;
  }
  if (config_path.empty())
    throw InputError(
        "no config file given (usage: dem2d CONFIG.ini [--section.key=value ...]; --help lists every key)");
  std::ifstream in(config_path);
  if (!in) throw InputError("cannot open the config file '" + config_path + "'");
  std::stringstream text;
  text << in.rdbuf();
  for (const std::string& o : overrides)
    if (o.find('=') == std::string::npos)
      throw InputError("command-line option '--" + o + "' is not of the form --section.key=value");
  try {
    config = parse_config_text(text.str(), overrides);
  } catch (const InputError& e) {
    throw InputError(config_path + ": " + e.what());
  }
  config.config_path = config_path;
  return true;
}

namespace {

// The walls and the periodic cell (boundary.hpp): no wall control on a periodic direction, no cell control
// on a walled one, target stresses >= 0, a gain and a limit for every servo, no gravity along a periodic
// direction.
void validate_boundary(const RunConfig& c) {
  const Domain& d = c.domain;
  const BoundaryControl& b = c.boundary;
  const char* const sides[4] = {"left", "right", "bottom", "top"};
  const char* const axes[2] = {"x", "y"};
  bool servo_wall = false, servo_cell = false;
  for (unsigned w = 0; w < 4; ++w) {
    const std::string base = std::string("walls.") + sides[w];
    const WallControl& wc = b.wall[w];
    const char* axis = w < 2 ? "x" : "y";
    if (!d.has_wall(w) && wc.mode != SideMode::fixed)
      throw InputError(base + ".mode = " + (wc.mode == SideMode::servo ? "servo" : "velocity") +
                       " on a periodic side: domain.periodic_" + axis + " = true has no " + sides[w] +
                       " wall (a periodic direction has no walls); control the cell with cell." + axis +
                       ".mode, or set domain.periodic_" + axis + " = false");
    if (wc.target_stress_pa < 0.0)
      refuse(base + ".stress", wc.target_stress_pa, "a target stress >= 0 Pa (compression is positive)");
    servo_wall = servo_wall || (d.has_wall(w) && wc.mode == SideMode::servo);
  }
  for (unsigned a = 0; a < 2; ++a) {
    const std::string base = std::string("cell.") + axes[a];
    const CellControl& cc = b.cell[a];
    if (!d.periodic(static_cast<int>(a)) && cc.mode != SideMode::fixed)
      throw InputError(base + ".mode = " + (cc.mode == SideMode::servo ? "servo" : "strain_rate") +
                       " but domain.periodic_" + axes[a] + " = false: only a periodic direction has a cell " +
                       "length to control (move the walls with walls.SIDE.mode)");
    if (cc.target_stress_pa < 0.0)
      refuse(base + ".stress", cc.target_stress_pa, "a target stress >= 0 Pa (compression is positive)");
    servo_cell = servo_cell || (d.periodic(static_cast<int>(a)) && cc.mode == SideMode::servo);
  }
  if (servo_wall && !(b.servo_gain_m_s_pa > 0.0))
    refuse("walls.servo_gain", b.servo_gain_m_s_pa,
           "a gain > 0 m/(s Pa) for a servo wall (docs/boundaries.md: G = alpha L / (kn N_c dt), alpha < 1)");
  if (servo_wall && !(b.servo_max_velocity_m_s > 0.0))
    refuse("walls.servo_max_velocity", b.servo_max_velocity_m_s, "a speed > 0 m/s for a servo wall");
  if (servo_cell && !(b.cell_servo_gain_1_s_pa > 0.0))
    refuse("cell.servo_gain", b.cell_servo_gain_1_s_pa, "a gain > 0 1/(s Pa) for a servo cell");
  if (servo_cell && !(b.cell_max_strain_rate_1_s > 0.0))
    refuse("cell.max_strain_rate", b.cell_max_strain_rate_1_s, "a strain rate > 0 1/s for a servo cell");
  if (b.servo_gain_m_s_pa < 0.0) refuse("walls.servo_gain", b.servo_gain_m_s_pa, "a gain >= 0 m/(s Pa)");
  if (b.servo_max_velocity_m_s < 0.0)
    refuse("walls.servo_max_velocity", b.servo_max_velocity_m_s, "a speed >= 0 m/s");
  if (b.cell_servo_gain_1_s_pa < 0.0)
    refuse("cell.servo_gain", b.cell_servo_gain_1_s_pa, "a gain >= 0 1/(s Pa)");
  if (b.cell_max_strain_rate_1_s < 0.0)
    refuse("cell.max_strain_rate", b.cell_max_strain_rate_1_s, "a strain rate >= 0 1/s");
  if (d.periodic_x && c.gravity_m_s2.x != 0.0)
    refuse("gravity.x", c.gravity_m_s2.x,
           "0 when domain.periodic_x = true (a body's potential energy would jump by m g L as it wraps)");
  if (d.periodic_y && c.gravity_m_s2.y != 0.0)
    refuse("gravity.y", c.gravity_m_s2.y,
           "0 when domain.periodic_y = true (a body's potential energy would jump by m g L as it wraps)");
}

std::string text(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// generate.grading (stones, and discs that give it), one pair at a time.
void validate_grading(const GenerateConfig& g) {
  const std::vector<GradingPair>& p = g.grading;
  auto pair_text = [&](const GradingPair& q) { return text(q.sieve_mm) + ":" + text(q.percent_passing); };
  std::string all;
  for (const GradingPair& q : p) all += (all.empty() ? "" : ", ") + pair_text(q);
  auto bad_grading = [&](const std::string& allowed) {
    refuse("generate.grading", "'" + all + "'", allowed);
  };
  if (p.size() < 2) bad_grading("at least two SIEVE:PERCENT pairs");
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(p[i].sieve_mm > 0.0)) bad_grading("sieve sizes > 0 mm (" + pair_text(p[i]) + ")");
    if (p[i].percent_passing < 0.0 || p[i].percent_passing > 100.0)
      bad_grading("percent passing from 0 to 100 (" + pair_text(p[i]) + ")");
    if (i > 0 && !(p[i].sieve_mm > p[i - 1].sieve_mm))
      bad_grading("sieve sizes that increase from pair to pair (" + pair_text(p[i]) + " follows " +
                  pair_text(p[i - 1]) + ")");
    if (i > 0 && p[i].percent_passing < p[i - 1].percent_passing)
      bad_grading("percent passing that does not decrease (" + pair_text(p[i]) + " follows " +
                  pair_text(p[i - 1]) + ")");
  }
  if (p.front().percent_passing != 0.0)
    bad_grading("the first (smallest) sieve passing 0 % (" + pair_text(p.front()) + ")");
  if (p.back().percent_passing != 100.0)
    bad_grading("the last (largest) sieve passing 100 % (" + pair_text(p.back()) + ")");
}

// generate.shape = disc: uniform radii or a grading, not both.
void validate_disc_keys(const GenerateConfig& g) {
  if (g.grading_given) {
    if (g.rmin_m != 0.0 || g.rmax_m != 0.0)
      throw InputError(
          "generate.grading and generate.rmin / generate.rmax are both given for discs: give the "
          "grading (sieve size = diameter) or the uniform radius range, not both");
    validate_grading(g);
  } else {
    if (!(g.rmin_m > 0.0))
      refuse("generate.rmin", g.rmin_m, "a radius > 0 m (or give generate.grading instead of rmin and rmax)");
    if (!(g.rmax_m > 0.0)) refuse("generate.rmax", g.rmax_m, "a radius > 0 m");
    if (g.rmin_m > g.rmax_m)
      throw InputError("generate.rmin = " + text(g.rmin_m) + " is above generate.rmax = " + text(g.rmax_m) +
                       ": need rmin <= rmax");
  }
  if (!(g.placement_overlap >= 0.0 && g.placement_overlap < 1.0))
    refuse("generate.placement_overlap", g.placement_overlap,
           "a fraction of the smaller radius in [0, 1) (at 1 the steppers stop at once)");
}

// The densification protocol (generate_mode.hpp).
void validate_densification(const GenerateConfig& g, const Material& m) {
  if (g.densify_friction_given && g.densify_steps == 0)
    throw InputError("generate.densify_friction = " + text(g.densify_friction_deg) +
                     " is given but generate.densify_steps = 0: give the number of densification steps too, "
                     "or leave out generate.densify_friction");
  if (!(g.densify_friction_deg >= 0.0))
    refuse("generate.densify_friction", g.densify_friction_deg, "an angle >= 0 degrees");
  if (g.densify_friction_deg > m.friction_angle_deg)
    refuse("generate.densify_friction", g.densify_friction_deg,
           "at most material.friction_angle = " + text(m.friction_angle_deg) +
               " degrees: densification lowers the friction, and the material's is restored afterwards");
}

// generate.shape = stone: the grading and the stone shape (ballast_stones.hpp), one key at a time.
void validate_stone_keys(const GenerateConfig& g) {
  if (!(g.void_ratio > 0.0)) refuse("generate.void_ratio", g.void_ratio, "a void ratio > 0");
  if (g.rmin_m != 0.0 || g.rmax_m != 0.0)
    throw InputError(
        "generate.rmin / generate.rmax are given with generate.shape = stone: they apply to discs "
        "only (stones take their sizes from generate.grading)");
  validate_grading(g);
  if (g.vertices_min < 3) refuse("generate.vertices_min", g.vertices_min, "at least 3");
  if (g.vertices_max > 64) refuse("generate.vertices_max", g.vertices_max, "at most 64");
  if (g.vertices_max < g.vertices_min)
    refuse("generate.vertices_max", g.vertices_max,
           "at least generate.vertices_min = " + text(g.vertices_min));
  if (!(g.elongation_min >= 1.0))
    refuse("generate.elongation_min", g.elongation_min, "at least 1 (length / smallest caliper width)");
  if (!(g.elongation_max <= 4.0)) refuse("generate.elongation_max", g.elongation_max, "at most 4");
  if (g.elongation_max < g.elongation_min)
    refuse("generate.elongation_max", g.elongation_max,
           "at least generate.elongation_min = " + text(g.elongation_min));
  if (!(g.angularity_min >= 0.0)) refuse("generate.angularity_min", g.angularity_min, "at least 0");
  if (!(g.angularity_max < 0.6))
    refuse("generate.angularity_max", g.angularity_max, "below 0.6 (the jitter would fold the outline)");
  if (g.angularity_max < g.angularity_min)
    refuse("generate.angularity_max", g.angularity_max,
           "at least generate.angularity_min = " + text(g.angularity_min));
  if (!(g.stone_placement_overlap >= 0.0 && g.stone_placement_overlap < 1.0))
    refuse("generate.stone_placement_overlap", g.stone_placement_overlap, "a fraction in [0, 1)");
  const double smallest_m = 1e-3 * g.grading.front().sieve_mm;
  if (!(g.stone_rounding_m >= 0.0 && g.stone_rounding_m < 0.25 * smallest_m))
    refuse("generate.stone_rounding", g.stone_rounding_m,
           ">= 0 m and below a quarter of the smallest sieve size (" + text(0.25 * smallest_m) + " m)");
}

}  // namespace

void validate(const RunConfig& c) {
  if (c.mode != "compute" && c.mode != "generate") refuse("run.mode", c.mode, "compute or generate");
  if (c.integrator != "central-difference" && c.integrator != "arkode")
    refuse("run.integrator", c.integrator, "central-difference or arkode");
  if (c.dt_s < 0.0) refuse("run.dt", c.dt_s, "dt > 0 (or 0 to use run.dt_factor)");
  if (!(c.dt_factor > 0.0)) refuse("run.dt_factor", c.dt_factor, "a fraction > 0 of the critical step");
  if (c.dt_factor > 1.0 && !c.allow_unstable)
    refuse("run.dt_factor", c.dt_factor, "at most 1 (the critical step) unless run.allow_unstable = true");
  if (c.critical_dt != "contact" && c.critical_dt != "assembly")
    refuse("run.critical_dt", c.critical_dt, "contact or assembly");
  if (c.dashpot != "extrapolated" && c.dashpot != "lagged")
    refuse("run.dashpot", c.dashpot, "extrapolated or lagged");
  if (c.t_end_s < 0.0) refuse("run.t_end", c.t_end_s, "t_end >= 0");
  if (c.output_every == 0) refuse("run.output_every", 0, "at least 1");
  if (c.output_dir.empty()) refuse("run.output", "''", "a directory path");
  if (c.skin_m < 0.0) refuse("run.skin", c.skin_m, "skin >= 0 m");
  if (c.progress != "auto" && c.progress != "on" && c.progress != "off")
    refuse("run.progress", c.progress, "auto, on or off");
  if (c.max_energy_error < 0.0) refuse("run.max_energy_error", c.max_energy_error, ">= 0 (0: off)");
  if (!(c.domain.xmin_m < c.domain.xmax_m))
    throw InputError("domain.xmin = " + std::to_string(c.domain.xmin_m) +
                     " must be below domain.xmax = " + std::to_string(c.domain.xmax_m));
  if (!(c.domain.ymin_m < c.domain.ymax_m))
    throw InputError("domain.ymin = " + std::to_string(c.domain.ymin_m) +
                     " must be below domain.ymax = " + std::to_string(c.domain.ymax_m));
  validate_boundary(c);
  validate_material(c.material, "material");
  if (c.material.wall_stiffness_n_m < 0.0)
    refuse("material.wall_stiffness", c.material.wall_stiffness_n_m,
           "stiffness >= 0 N/m (0: each body's material's normal_stiffness)");
  validate_named_sections(c);
  if (c.mode == "compute" && c.bodies_file.empty())
    throw InputError("bodies.file is not given: compute mode needs a bodies CSV");
  if (c.mode == "generate") {
    const GenerateConfig& g = c.generate;
    if (g.shape != "disc" && g.shape != "stone") refuse("generate.shape", g.shape, "disc or stone");
    if (g.shape == "disc")
      validate_disc_keys(g);
    else
      validate_stone_keys(g);
    validate_densification(g, c.material);
    if (!(g.max_overlap_ratio > 0.0)) refuse("generate.max_overlap_ratio", g.max_overlap_ratio, "> 0");
  }
  const ArkodeConfig& a = c.arkode;
  if (!(a.rtol > 0.0 && a.rtol < 1.0)) refuse("arkode.rtol", a.rtol, "a relative tolerance in (0, 1)");
  if (!(a.atol > 0.0)) refuse("arkode.atol", a.atol, "an absolute tolerance > 0");
  if (a.max_step_s < 0.0) refuse("arkode.max_step", a.max_step_s, ">= 0 s (0: no limit)");
}

}  // namespace dem2d
