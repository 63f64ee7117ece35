// The ballast study: angular ballast stones under a loaded sleeper, and the same grading as
// discs for comparison.
//
// Physics. Stones are random convex polygons (src/ballast/ballast_stones.hpp) whose smallest caliper widths
// follow a typical 31.5/63 mm main-line ballast grading by mass (envelope midpoints recalled as EN
// 13450:2013, not verified against the standard's text; studies/ballast/ballast.ini). Linear normal and shear
// contact springs with dashpots (damping ratio 0.3) and Coulomb friction, integrated by Cundall's central
// difference (integrators/central_difference.hpp).
//   1. Bed: the stones are placed at random, non-overlapping, in a loose region above a fixed
//      frictional floor and deposited under gravity for run.deposition_time. With bed.generation =
//      void_ratio they are instead generated at the target void ratio bed.settled_void_ratio in the box
//      bed.width x bed.depth (random placement, gross overlaps rejected; generate_stone_bed), relaxed
//      without gravity for run.relax_time, and then deposited the same way.
//   2. Sleeper: a rigid rectangular polygon of sleeper.mass per metre is placed 2 mm above the highest
//      stone under it; crib ballast (same grading) is placed loose beside it up to its top and deposited
//      with it for run.crib_time; each loading run then seats it for run.seat_time.
//   3. Load: a vertical force F(t) = load.max s(t) on the sleeper through its external_force_n and the
//      stepper's load_scale(t):
//        monotonic  s = 0 while seating, then a ramp to 1 over load.ramp_time, then load.hold_time;
//        cyclic     s ramps to r = load.min_fraction over the first half of the seating, holds, then
//                   s(t) = r + (1 - r) (1 - cos 2 pi f t) / 2 for load.cycles cycles at f = load.frequency.
//   Settlement = the fall of the sleeper's centroid from its seated position. Permanent settlement
//   after cycle k = settlement at the end of the cycle (load back at its minimum).
//   Ledger over each cycle (energy_ledger.hpp): W_ext = D_damping + D_slip + delta(E_k + E_p + E_s)
//   + closure, the closure (minus the change of energy_error) measured against the turnover
//   |W| + |D_d| + |D_s| + |dE_k| + |dE_p| + |dE_s| of the cycle.
//   Fabric: angles of the stone-stone contact normals (mod 180 deg, 10 deg bins); coordination number
//   Z = (sum over stones of the distinct bodies and walls each touches with a normal force > 0) / N.
// Cases: {angular stones, discs} x {monotonic, cyclic}, four independent cases of the case queue (MPI ranks
// and threads): each builds and settles its bed (deterministic, so the two loadings of a bed start from the
// same bits) and loads it; the monotonic case writes the bed's files, the cyclic one settles its copy in a
// scratch directory it removes.
// Expected: angular stones interlock, so the disc bed should settle more and dissipate less by
// damping per unit of work with more rolling; summary.md says what the run shows.
//
// --quick: a 0.6 m x 0.06 m bed, a 0.1 m high sleeper, short phases, 3 cycles at 20 Hz (the test suite).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "ballast/ballast_stones.hpp"
#include "ballast_figures.hpp"
#include "bearing_capacity.hpp"
#include "case_queue.hpp"
#include "central_difference.hpp"
#include "checkpoint.hpp"
#include "contact/critical_time_step.hpp"
#include "mpi_ranks.hpp"
#include "stone_ini.hpp"
#include "study.hpp"
#include "study_ini.hpp"

namespace dem2d::studies {

namespace {

namespace fs = std::filesystem;

using Ini = StudyIni;

struct Settings {
  Grading grading;
  StoneShapeSettings shape;
  BallastBedSettings bed;
  Material material;
  double sleeper_width_m = 0.25, sleeper_height_m = 0.2, sleeper_mass_kg_m = 120.0;
  double load_max_n_m = 40000.0, load_min_fraction = 0.1, ramp_time_s = 0.5, hold_time_s = 0.05;
  double frequency_hz = 10.0;
  int cycles = 30;
  std::string generation = "deposition";    // bed.generation: deposition | void_ratio
  bool periodic = true;                     // bed.periodic: the bay repeats along x (no side walls)
  std::string compaction = "frictionless";  // bed.compaction: frictionless | none
  bool sleeper_guided = true;               // sleeper.guided: vertical translation only
  std::string biaxial_results = "auto";     // explain.biaxial_results: the biaxial study's results.csv
  double dt_factor = 0.15, deposition_time_s = 0.8, crib_time_s = 0.3, seat_time_s = 0.1, relax_time_s = 0.1;
  std::uint64_t row_every = 100;
};

Settings read_settings(const std::string& text) {
  Ini ini(text);
  Settings s;
  s.grading = read_grading(ini);
  s.shape = read_stone_shape(ini);
  s.bed.width_m = ini.positive("bed.width");
  s.bed.depth_m = ini.positive("bed.depth");
  s.bed.settled_void_ratio = ini.positive("bed.settled_void_ratio");
  s.bed.floor_thickness_m = ini.positive("bed.floor_thickness");
  s.bed.placement_fraction = ini.positive("bed.placement_fraction");
  s.bed.seed = static_cast<std::uint64_t>(ini.number("bed.seed"));
  s.generation = ini.text("bed.generation");
  if (s.generation != "deposition" && s.generation != "void_ratio")
    throw std::invalid_argument("bed.generation = " + s.generation + ": must be deposition or void_ratio");
  s.periodic = ini.flag("bed.periodic");
  if (s.periodic && s.generation == "void_ratio")
    throw std::invalid_argument(
        "bed.generation = void_ratio needs bed.periodic = false (the generation mode's box has side walls)");
  // A periodic bed's floor: pieces no longer than twice the largest sieve (BallastBedSettings::floor_pieces).
  s.bed.floor_pieces =
      s.periodic ? static_cast<int>(std::ceil(s.bed.width_m / (2.0 * s.grading.points.back().sieve_m))) : 1;
  s.compaction = ini.text("bed.compaction");
  if (s.compaction != "frictionless" && s.compaction != "none")
    throw std::invalid_argument("bed.compaction = " + s.compaction + ": must be frictionless or none");
  s.material.density_kg_m3 = ini.positive("material.density");
  s.material.normal_stiffness_n_m = ini.positive("material.normal_stiffness");
  s.material.shear_stiffness_n_m = ini.positive("material.shear_stiffness");
  s.material.normal_damping_ratio = ini.number("material.normal_damping_ratio");
  s.material.shear_damping_ratio = ini.number("material.shear_damping_ratio");
  s.material.friction_angle_deg = ini.number("material.friction_angle");
  s.sleeper_width_m = ini.positive("sleeper.width");
  s.sleeper_height_m = ini.positive("sleeper.height");
  s.sleeper_mass_kg_m = ini.positive("sleeper.mass");
  s.sleeper_guided = ini.flag("sleeper.guided");
  s.biaxial_results = ini.text("explain.biaxial_results");
  s.load_max_n_m = ini.positive("load.max");
  s.load_min_fraction = ini.number("load.min_fraction");
  if (!(s.load_min_fraction >= 0.0 && s.load_min_fraction < 1.0))
    throw std::invalid_argument("load.min_fraction = " + ini.text("load.min_fraction") +
                                ": must be in [0, 1)");
  s.ramp_time_s = ini.positive("load.ramp_time");
  s.hold_time_s = ini.number("load.hold_time");
  s.frequency_hz = ini.positive("load.frequency");
  s.cycles = static_cast<int>(ini.positive("load.cycles"));
  s.dt_factor = ini.positive("run.dt_factor");
  if (s.dt_factor > 0.5)
    throw std::invalid_argument("run.dt_factor = " + ini.text("run.dt_factor") + ": must be <= 0.5");
  s.deposition_time_s = ini.positive("run.deposition_time");
  s.crib_time_s = ini.positive("run.crib_time");
  s.seat_time_s = ini.positive("run.seat_time");
  s.relax_time_s = ini.positive("run.relax_time");
  s.row_every = static_cast<std::uint64_t>(ini.positive("run.row_every"));
  ini.section("quick");
  ini.check_all_used();
  return s;
}

// Load schedule handed to the stepper (header comment).
struct LoadSchedule {
  bool cyclic = false;
  double seat_s = 0.1, ramp_s = 0.5, min_fraction = 0.1, frequency_hz = 10.0;
  static double scale(const void* context, double t) {
    const LoadSchedule& l = *static_cast<const LoadSchedule*>(context);
    if (!l.cyclic) return t < l.seat_s ? 0.0 : std::min(1.0, (t - l.seat_s) / l.ramp_s);
    if (t < l.seat_s) return l.min_fraction * std::min(1.0, 2.0 * t / l.seat_s);
    return l.min_fraction +
           (1.0 - l.min_fraction) * 0.5 * (1.0 - std::cos(2.0 * kPi * l.frequency_hz * (t - l.seat_s)));
  }
};

double turnover(const LedgerRow& r, const LedgerRow& r0) {
  return std::abs(r0.kinetic_j) + std::abs(r.kinetic_j) + std::abs(r.spring_j) + std::abs(r0.spring_j) +
         std::abs(r.damping_j) + std::abs(r.slip_j) + std::abs(r.external_work_j) +
         std::abs(r.potential_j - r0.potential_j);
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}
std::string sci(double v, int digits = 2) {
  std::ostringstream s;
  s << std::scientific << std::setprecision(digits) << v;
  return s.str();
}

struct Fabric {
  double coordination = 0.0;
  std::size_t stone_contacts = 0;  // distinct stone-stone pairs with force
  std::vector<double> rose;        // 18 bins of 10 deg over [0, 180)
};

// Contacts of a stepper: force-chain CSV (pairs, centroid to centroid; fixed bodies, the sleeper and
// walls: centroid to the force-weighted contact point) and the fabric.
Fabric contacts_and_chains(CentralDifference& stepper, std::size_t first_stone, std::size_t stone_end,
                           const std::string& chains_csv) {
  const std::vector<ContactRecord> records = stepper.contacts();
  const BodyStateArray st = stepper.synchronized_state();
  const BoundaryState box = stepper.boundary_state();
  struct Pair {
    double force = 0.0;
    Vec2 point_weighted;
    Vec2 normal_weighted;
  };
  std::map<std::pair<std::uint32_t, std::uint64_t>, Pair> pairs;  // (a, b or wall tag)
  const auto& slots = stepper.contact_list().slots;
  for (const ContactRecord& c : records) {
    if (!(c.normal_force_n > 0.0)) continue;
    const ContactKey& k = slots.at(c.slot).key;
    const std::uint64_t b = k.is_wall() ? (std::uint64_t{1} << 40) + k.shape_b : k.body_b;
    Pair& p = pairs[{k.body_a, b}];
    p.force += c.normal_force_n;
    p.point_weighted += c.normal_force_n * c.point;
    p.normal_weighted += c.normal_force_n * c.normal;
  }
  Fabric f;
  f.rose.assign(18, 0.0);
  std::map<std::uint32_t, int> touches;
  std::ofstream out(chains_csv);
  out.precision(8);
  out << "x1,y1,x2,y2,normal_force_n\n";
  auto is_stone = [&](std::uint64_t i) { return i >= first_stone && i < stone_end; };
  auto centre = [&](std::uint64_t i) { return Vec2{st.position()[3 * i], st.position()[3 * i + 1]}; };
  for (const auto& kv : pairs) {
    const std::uint32_t a = kv.first.first;
    const std::uint64_t b = kv.first.second;
    const Pair& p = kv.second;
    const Vec2 point = (1.0 / p.force) * p.point_weighted;
    const bool b_body = b < (std::uint64_t{1} << 40);
    if (is_stone(a)) ++touches[a];
    if (b_body && is_stone(b)) ++touches[static_cast<std::uint32_t>(b)];
    Vec2 from = is_stone(a) ? centre(a) : point;
    Vec2 to = (b_body && is_stone(b)) ? centre(b) : point;
    if (!is_stone(a)) from = point;
    // A pair across a periodic side: the line to B's nearest image and the one from A's, each leaving
    // the cell on its side, instead of one line across the whole cell.
    Vec2 wrap;
    for (int axis = 0; axis < 2; ++axis) {
      if (!box.box.periodic(axis)) continue;
      const double period = box.period_m(axis), d = axis == 0 ? to.x - from.x : to.y - from.y;
      const double shift = -period * std::round(d / period);
      (axis == 0 ? wrap.x : wrap.y) = shift;
    }
    if (wrap.x != 0.0 || wrap.y != 0.0) {
      out << from.x << "," << from.y << "," << to.x + wrap.x << "," << to.y + wrap.y << "," << p.force
          << "\n";
      from = from - wrap;
    }
    out << from.x << "," << from.y << "," << to.x << "," << to.y << "," << p.force << "\n";
    if (is_stone(a) && b_body && is_stone(b)) {
      ++f.stone_contacts;
      double ang = std::atan2(p.normal_weighted.y, p.normal_weighted.x) * 180.0 / kPi;
      while (ang < 0.0) ang += 180.0;
      while (ang >= 180.0) ang -= 180.0;
      f.rose[std::min<std::size_t>(17, static_cast<std::size_t>(ang / 10.0))] += 1.0;
    }
  }
  std::size_t sum = 0;
  for (const auto& kv : touches) sum += static_cast<std::size_t>(kv.second);
  f.coordination = static_cast<double>(sum) / static_cast<double>(stone_end - first_stone);
  return f;
}

// Outlines of every body; with `sleeper`, the last body is the sleeper.
void write_outlines(const Scene& scene, const BodyStateArray& st, const std::string& path,
                    bool sleeper = true) {
  std::ofstream out(path);
  out.precision(8);
  out << "body,kind,x,y\n";
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    const Vec2 x{st.position()[3 * i], st.position()[3 * i + 1]};
    const char* kind = scene.bodies[i].fixed
                           ? "floor"
                           : (scene.bodies[i].shapes[0].kind == ShapeKind::circle ? "disc" : "stone");
    if (sleeper && i + 1 == scene.bodies.size()) kind = "sleeper";
    for (const Vec2& v : world_outline(scene.bodies[i], x, st.position()[3 * i + 2]))
      out << i << "," << kind << "," << v.x << "," << v.y << "\n";
  }
}

struct CycleRow {
  int cycle = 0;
  double permanent_settlement_m = 0.0;
  double work_j = 0.0, damping_j = 0.0, slip_j = 0.0, stored_change_j = 0.0, closure_j = 0.0,
         turnover_j = 0.0;
};

struct CaseResult {
  std::string bed, mode;
  double settlement_at_max_m = 0.0, settlement_at_half_m = 0.0;
  double final_settlement_m = 0.0;
  double work_j = 0.0, damping_j = 0.0, slip_j = 0.0;
  double closure_ratio = 0.0;  // |energy_error| / turnover over the loading run
  double max_cycle_closure_ratio = 0.0;
  double max_cycle_closure_dissipation = 0.0;  // |closure| / (D_d + D_s) of the cycle, the core's measure
  Fabric before, after;
  // Rolling: mean over the stones of |theta_end - theta_seated| (deg), and of the displacement of their
  // centroids (mm), over the loading run.
  double mean_rotation_deg = 0.0, mean_displacement_mm = 0.0;
  double sleeper_tilt_deg = 0.0;  // the sleeper's rotation from its seated position at the end
  std::vector<CycleRow> cycles;
  std::uint64_t steps = 0;
  double seconds = 0.0;
  // Checked at every row: the largest contact normal force (N/m); the largest overlap the contacts report,
  // the stones' outline penetration (separating axes, rounding included) and their cores' (without it),
  // each over the smaller equal-area radius; whether the cores crossed (the outlines interpenetrate by more
  // than twice what the contacts report: a crossing the contacts miss, as in generate_mode.cpp).
  double max_contact_force_n = 0.0, max_contact_overlap_ratio = 0.0, max_outline_penetration_ratio = 0.0,
         max_core_penetration_ratio = 0.0;
  bool crossed_cores = false;
};

// The checks of CaseResult at the stepper's current state.
void check_cores(const Scene& scene, CentralDifference& stepper, CaseResult& r) {
  const BodyStateArray st = stepper.synchronized_state();
  const double contact = stepper.row().max_overlap_ratio;
  const double outline = max_stone_penetration_ratio(scene, st);
  for (const ContactRecord& c : stepper.contacts())
    r.max_contact_force_n = std::max(r.max_contact_force_n, c.normal_force_n);
  r.max_contact_overlap_ratio = std::max(r.max_contact_overlap_ratio, contact);
  r.max_outline_penetration_ratio = std::max(r.max_outline_penetration_ratio, outline);
  r.max_core_penetration_ratio =
      std::max(r.max_core_penetration_ratio, max_stone_core_penetration_ratio(scene, st));
  r.crossed_cores = r.crossed_cores || outline > 2.0 * contact + 1e-3;
}

struct BedResult {
  std::string name;
  std::size_t stones = 0;
  double dt_s = 0.0;
  std::string dt_mode;
  std::size_t crib_stones = 0;
  double crib_mean_speed = 0.0;
  // bed.generation = void_ratio: target, reached at placement (count), measured on the relaxed bed
  // (core area on a 1 mm grid), largest overlap ratio left after the relaxation.
  double generation_target = 0.0, generation_achieved = 0.0, generation_measured = 0.0,
         generation_bound = 0.0, generation_overlap = 0.0;
  double settled_void_ratio = 0.0, bed_top_m = 0.0, loose_top_m = 0.0, deposition_mean_speed = 0.0,
         deposition_seconds = 0.0;
  std::vector<Stone> sample;
  CaseResult monotonic, cyclic;
  Scene scene;  // after deposition
  BodyStateArray settled;
  std::string error;
};

std::mutex g_print;
void say(const std::string& s) {
  std::lock_guard<std::mutex> lock(g_print);
  std::cerr << s << std::flush;
}

// A case's result between ranks (queue/case_queue.hpp): everything but the scene and the settled state,
// which stay with the case.
void write_fabric(CheckpointWriter& w, const Fabric& f) {
  w.f64(f.coordination);
  w.u64(f.stone_contacts);
  w.doubles(f.rose);
}

Fabric read_fabric(CheckpointReader& r) {
  Fabric f;
  f.coordination = r.f64();
  f.stone_contacts = static_cast<std::size_t>(r.u64());
  f.rose = r.doubles();
  return f;
}

void write_case(CheckpointWriter& w, const CaseResult& c) {
  w.text(c.bed);
  w.text(c.mode);
  for (double v :
       {c.settlement_at_max_m, c.settlement_at_half_m, c.final_settlement_m, c.work_j, c.damping_j, c.slip_j,
        c.closure_ratio, c.max_cycle_closure_ratio, c.max_cycle_closure_dissipation, c.mean_rotation_deg,
        c.mean_displacement_mm, c.sleeper_tilt_deg, c.seconds, c.max_contact_force_n,
        c.max_contact_overlap_ratio, c.max_outline_penetration_ratio, c.max_core_penetration_ratio})
    w.f64(v);
  w.u64(c.crossed_cores ? 1 : 0);
  write_fabric(w, c.before);
  write_fabric(w, c.after);
  w.u64(c.cycles.size());
  for (const CycleRow& row : c.cycles) {
    w.u64(static_cast<std::uint64_t>(row.cycle));
    for (double v : {row.permanent_settlement_m, row.work_j, row.damping_j, row.slip_j, row.stored_change_j,
                     row.closure_j, row.turnover_j})
      w.f64(v);
  }
  w.u64(c.steps);
}

CaseResult read_case(CheckpointReader& r) {
  CaseResult c;
  c.bed = r.text();
  c.mode = r.text();
  for (double* v : {&c.settlement_at_max_m, &c.settlement_at_half_m, &c.final_settlement_m, &c.work_j,
                    &c.damping_j, &c.slip_j, &c.closure_ratio, &c.max_cycle_closure_ratio,
                    &c.max_cycle_closure_dissipation, &c.mean_rotation_deg, &c.mean_displacement_mm,
                    &c.sleeper_tilt_deg, &c.seconds, &c.max_contact_force_n, &c.max_contact_overlap_ratio,
                    &c.max_outline_penetration_ratio, &c.max_core_penetration_ratio})
    *v = r.f64();
  c.crossed_cores = r.u64() != 0;
  c.before = read_fabric(r);
  c.after = read_fabric(r);
  c.cycles.resize(static_cast<std::size_t>(r.u64()));
  for (CycleRow& row : c.cycles) {
    row.cycle = static_cast<int>(r.u64());
    for (double* v : {&row.permanent_settlement_m, &row.work_j, &row.damping_j, &row.slip_j,
                      &row.stored_change_j, &row.closure_j, &row.turnover_j})
      *v = r.f64();
  }
  c.steps = r.u64();
  return c;
}

std::string encode_bed_result(const BedResult& b) {
  CheckpointWriter w;
  w.text(b.name);
  w.text(b.dt_mode);
  w.text(b.error);
  w.u64(b.stones);
  w.u64(b.crib_stones);
  for (double v : {b.dt_s, b.crib_mean_speed, b.generation_target, b.generation_achieved,
                   b.generation_measured, b.generation_bound, b.generation_overlap, b.settled_void_ratio,
                   b.bed_top_m, b.loose_top_m, b.deposition_mean_speed, b.deposition_seconds})
    w.f64(v);
  w.u64(b.sample.size());
  for (const Stone& st : b.sample) {
    w.u64(st.ring.size());
    for (const Vec2& p : st.ring) w.f64(p.x), w.f64(p.y);
    for (double v : {st.radius_m, st.sieve_m, st.elongation, st.angularity, st.area_m2}) w.f64(v);
  }
  write_case(w, b.monotonic);
  write_case(w, b.cyclic);
  return w.payload();
}

BedResult decode_bed_result(const std::string& bytes) {
  CheckpointReader r(bytes, "a ballast case's result");
  BedResult b;
  b.name = r.text();
  b.dt_mode = r.text();
  b.error = r.text();
  b.stones = static_cast<std::size_t>(r.u64());
  b.crib_stones = static_cast<std::size_t>(r.u64());
  for (double* v : {&b.dt_s, &b.crib_mean_speed, &b.generation_target, &b.generation_achieved,
                    &b.generation_measured, &b.generation_bound, &b.generation_overlap, &b.settled_void_ratio,
                    &b.bed_top_m, &b.loose_top_m, &b.deposition_mean_speed, &b.deposition_seconds})
    *v = r.f64();
  b.sample.resize(static_cast<std::size_t>(r.u64()));
  for (Stone& st : b.sample) {
    st.ring.resize(static_cast<std::size_t>(r.u64()));
    for (Vec2& p : st.ring) p.x = r.f64(), p.y = r.f64();
    for (double* v : {&st.radius_m, &st.sieve_m, &st.elongation, &st.angularity, &st.area_m2}) *v = r.f64();
  }
  b.monotonic = read_case(r);
  b.cyclic = read_case(r);
  r.finish();
  return b;
}

CaseResult run_loading(const Settings& s, const Scene& bed_scene, const BodyStateArray& bed_state, double dt,
                       bool cyclic, const std::string& name, const fs::path& dir) {
  const auto t0 = std::chrono::steady_clock::now();
  CaseResult r;
  r.bed = name;
  r.mode = cyclic ? "cyclic" : "monotonic";
  Scene scene = bed_scene;
  BodyStateArray state = bed_state;
  const std::size_t sl = scene.bodies.size() - 1;  // the sleeper is the last body
  std::size_t first_stone = 0;                     // after the floor's pieces
  while (first_stone < sl && scene.bodies[first_stone].fixed) ++first_stone;
  scene.bodies[sl].external_force_n = {0.0, -s.load_max_n_m};
  scene.finalize();
  LoadSchedule load;
  load.cyclic = cyclic;
  load.seat_s = s.seat_time_s;
  load.ramp_s = s.ramp_time_s;
  load.min_fraction = s.load_min_fraction;
  load.frequency_hz = s.frequency_hz;
  CentralDifferenceSettings cd;
  cd.dt_s = dt;
  cd.load_scale = &LoadSchedule::scale;
  cd.load_context = &load;
  CentralDifference stepper(scene, state, cd);
  const LedgerRow row0 = stepper.row();
  const std::uint64_t seat_steps = static_cast<std::uint64_t>(std::ceil(s.seat_time_s / dt));
  const std::uint64_t steps_per_cycle = static_cast<std::uint64_t>(std::llround(1.0 / (s.frequency_hz * dt)));
  const std::uint64_t total =
      cyclic ? seat_steps + steps_per_cycle * static_cast<std::uint64_t>(s.cycles)
             : seat_steps + static_cast<std::uint64_t>(std::ceil((s.ramp_time_s + s.hold_time_s) / dt));
  std::ofstream csv((dir / (r.mode + ".csv")).string());
  csv.precision(10);
  csv << "time_s,load_n_m,settlement_m,rotation_rad,kinetic_j,potential_j,spring_j,damping_j,slip_j,external_"
         "work_j,"
         "energy_error_j,turnover_j,contacts\n";
  double y_seat = 0.0;
  LedgerRow at_seat;
  auto sleeper_y = [&]() { return stepper.synchronized_state().position()[3 * sl + 1]; };
  auto write_row = [&](double settlement) {
    const LedgerRow row = stepper.row();
    const BodyStateArray st = stepper.synchronized_state();
    csv << row.time_s << "," << s.load_max_n_m * LoadSchedule::scale(&load, row.time_s) << "," << settlement
        << "," << st.position()[3 * sl + 2] << "," << row.kinetic_j << "," << row.potential_j << ","
        << row.spring_j << "," << row.damping_j << "," << row.slip_j << "," << row.external_work_j << ","
        << row.energy_error_j << "," << turnover(row, row0) << "," << row.contacts << "\n";
  };
  stepper.advance_to(seat_steps);
  y_seat = sleeper_y();
  at_seat = stepper.row();
  r.before = contacts_and_chains(stepper, first_stone, sl, (dir / (r.mode + "_chains_before.csv")).string());
  const BodyStateArray seated = stepper.synchronized_state();
  write_outlines(scene, stepper.synchronized_state(), (dir / (r.mode + "_outlines_before.csv")).string());
  write_row(0.0);
  LedgerRow cycle_start = at_seat;
  std::uint64_t next_report = seat_steps;
  const std::uint64_t ramp_end = seat_steps + static_cast<std::uint64_t>(std::llround(s.ramp_time_s / dt));
  bool peak_written = false;
  for (std::uint64_t step = seat_steps; step < total;) {
    std::uint64_t next = std::min(total, step + s.row_every);
    if (cyclic) {
      const std::uint64_t cycle_end =
          seat_steps + ((step - seat_steps) / steps_per_cycle + 1) * steps_per_cycle;
      next = std::min(next, cycle_end);
    } else if (step < ramp_end) {
      next = std::min(next, ramp_end);
    }
    stepper.advance_to(next);
    step = next;
    const double settlement = y_seat - sleeper_y();
    write_row(settlement);
    const LedgerRow row = stepper.row();
    check_row(row, scene);
    check_cores(scene, stepper, r);
    if (!cyclic) {
      const double q = LoadSchedule::scale(&load, row.time_s);
      if (q <= 0.5) r.settlement_at_half_m = settlement;
      if (step == ramp_end && !peak_written) {
        r.settlement_at_max_m = settlement;
        // Force chains at the peak.
        contacts_and_chains(stepper, first_stone, sl, (dir / "monotonic_chains_peak.csv").string());
        write_outlines(scene, stepper.synchronized_state(), (dir / "monotonic_outlines_peak.csv").string());
        peak_written = true;
      }
    } else if ((step - seat_steps) % steps_per_cycle == 0) {
      CycleRow c;
      c.cycle = static_cast<int>((step - seat_steps) / steps_per_cycle);
      c.permanent_settlement_m = settlement;
      c.work_j = row.external_work_j - cycle_start.external_work_j;
      c.damping_j = row.damping_j - cycle_start.damping_j;
      c.slip_j = row.slip_j - cycle_start.slip_j;
      const double dk = row.kinetic_j - cycle_start.kinetic_j, dp = row.potential_j - cycle_start.potential_j,
                   ds = row.spring_j - cycle_start.spring_j;
      c.stored_change_j = dk + dp + ds;
      c.closure_j = c.work_j - c.damping_j - c.slip_j - c.stored_change_j;
      c.turnover_j = std::abs(c.work_j) + std::abs(c.damping_j) + std::abs(c.slip_j) + std::abs(dk) +
                     std::abs(dp) + std::abs(ds);
      r.max_cycle_closure_ratio = std::max(r.max_cycle_closure_ratio, std::abs(c.closure_j) / c.turnover_j);
      r.max_cycle_closure_dissipation =
          std::max(r.max_cycle_closure_dissipation, std::abs(c.closure_j) / (c.damping_j + c.slip_j));
      r.cycles.push_back(c);
      cycle_start = row;
    }
    if (step >= next_report) {
      say("ballast: " + name + " " + r.mode + " " +
          fixed(100.0 * static_cast<double>(step) / static_cast<double>(total), 0) +
          "% (t = " + fixed(row.time_s, 3) + " s, settlement " + fixed(settlement * 1e3, 3) + " mm)\n");
      next_report += total / 5 + 1;
    }
  }
  const LedgerRow last = stepper.row();
  r.final_settlement_m = y_seat - sleeper_y();
  r.work_j = last.external_work_j - at_seat.external_work_j;
  r.damping_j = last.damping_j - at_seat.damping_j;
  r.slip_j = last.slip_j - at_seat.slip_j;
  r.closure_ratio = std::abs(last.energy_error_j) / turnover(last, row0);
  r.after = contacts_and_chains(stepper, first_stone, sl, (dir / (r.mode + "_chains_after.csv")).string());
  {
    const BodyStateArray end = stepper.synchronized_state();
    for (std::size_t i = first_stone; i < sl; ++i) {
      r.mean_rotation_deg += std::abs(end.position()[3 * i + 2] - seated.position()[3 * i + 2]) * 180.0 / kPi;
      r.mean_displacement_mm += 1e3 * std::hypot(end.position()[3 * i] - seated.position()[3 * i],
                                                 end.position()[3 * i + 1] - seated.position()[3 * i + 1]);
    }
    r.mean_rotation_deg /= static_cast<double>(sl - first_stone);
    r.mean_displacement_mm /= static_cast<double>(sl - first_stone);
    r.sleeper_tilt_deg = (end.position()[3 * sl + 2] - seated.position()[3 * sl + 2]) * 180.0 / kPi;
  }
  write_outlines(scene, stepper.synchronized_state(), (dir / (r.mode + "_outlines_after.csv")).string());
  if (cyclic) {
    std::ofstream c((dir / "cycles.csv").string());
    c.precision(10);
    c << "cycle,permanent_settlement_m,work_j,damping_j,slip_j,stored_change_j,closure_j,turnover_j\n";
    for (const CycleRow& row : r.cycles)
      c << row.cycle << "," << row.permanent_settlement_m << "," << row.work_j << "," << row.damping_j << ","
        << row.slip_j << "," << row.stored_change_j << "," << row.closure_j << "," << row.turnover_j << "\n";
  }
  r.steps = total;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

void run_bed(const Settings& s, bool discs, const fs::path& dir, BedResult& out) {
  const auto t0 = std::chrono::steady_clock::now();
  out.name = discs ? "discs" : "angular";
  fs::create_directories(dir);
  Scene scene;
  scene.material = s.material;
  scene.gravity_m_s2 = {0.0, -9.81};
  BodyStateArray state;
  BallastBedSettings bs = s.bed;
  bs.discs = discs;
  BallastBed bed;
  if (s.generation == "void_ratio") {
    // Generation mode (ballast_stones.hpp): random placement to the target void ratio in the box
    // width x depth, relaxation without gravity in the closed box, then the deposition below.
    StoneGenerationSettings g;
    g.width_m = bs.width_m;
    g.height_m = bs.depth_m;
    g.void_ratio = bs.settled_void_ratio;
    g.floor_thickness_m = bs.floor_thickness_m;
    g.discs = discs;
    g.seed = bs.seed;
    const GeneratedStoneBed gen = generate_stone_bed(s.grading, s.shape, g, scene, state);
    bed.stones = gen.stones;
    bed.loose_top_m = bs.depth_m;
    out.generation_target = gen.target_void_ratio;
    out.generation_achieved = gen.achieved_void_ratio;
    out.generation_bound = gen.count_bound;
    scene.gravity_m_s2 = {0.0, 0.0};
    scene.finalize();
    write_outlines(scene, state, (dir / "bed_generated.csv").string(), false);
    CentralDifferenceSettings relax_cd;
    relax_cd.dt_s = s.dt_factor * critical_time_step(scene).dt_s;
    CentralDifference relax(scene, state, relax_cd);
    relax.advance_to(static_cast<std::uint64_t>(std::ceil(s.relax_time_s / relax_cd.dt_s)));
    check_row(relax.row(), scene);
    state = relax.synchronized_state();
    for (std::size_t k = 0; k < 3 * state.body_count; ++k) state.velocity()[k] = 0.0;  // deposit from rest
    out.generation_overlap = relax.row().max_overlap_ratio;
    const double phi = core_solid_fraction(scene, state, 0.0, bs.width_m, 0.0, bs.depth_m,
                                           static_cast<int>(std::ceil(bs.width_m / 1e-3)),
                                           static_cast<int>(std::ceil(bs.depth_m / 1e-3)));
    out.generation_measured = (1.0 - phi) / phi;
    say("ballast: " + std::string(discs ? "discs" : "angular") + ": generated " +
        std::to_string(gen.stones.size()) + " stones, void ratio target " + fixed(gen.target_void_ratio, 3) +
        ", reached " + fixed(gen.achieved_void_ratio, 3) + ", measured after relaxation " +
        fixed(out.generation_measured, 3) + "\n");
    scene.gravity_m_s2 = {0.0, -9.81};
    scene.domain.ymax_m = bs.domain_height_m;
  } else {
    bed = build_ballast_bed(s.grading, s.shape, bs, scene, state);
  }
  scene.domain.periodic_x = s.periodic;
  scene.finalize();
  out.sample = bed.stones;
  out.loose_top_m = bed.loose_top_m;
  out.stones = bed.stones.size();
  const CriticalTimeStep crit = critical_time_step(scene);
  out.dt_s = s.dt_factor * crit.dt_s;
  out.dt_mode = crit.mode;
  write_outlines(scene, state, (dir / "bed_loose.csv").string(), false);
  CentralDifferenceSettings cd;
  cd.dt_s = out.dt_s;
  // Frictionless compaction (ballast.ini, [bed]): the stones deposit without friction, into the densest
  // random packing their shapes allow; friction is switched on for the loading.
  const bool frictionless = s.compaction == "frictionless";
  Scene deposition = scene;
  if (frictionless) deposition.material.friction_angle_deg = 0.0;
  CentralDifference dep(deposition, state, cd);
  const std::uint64_t steps = static_cast<std::uint64_t>(std::ceil(s.deposition_time_s / out.dt_s));
  say("ballast: " + out.name + ": " + std::to_string(out.stones) + " stones, dt = " + sci(out.dt_s) + " s (" +
      crit.mode + "), deposition " + std::to_string(steps) + " steps\n");
  for (int k = 1; k <= 4; ++k) {
    dep.advance_to(steps * static_cast<std::uint64_t>(k) / 4);
    check_row(dep.row(), scene);
    say("ballast: " + out.name + " deposition " + std::to_string(25 * k) + "% (mean speed " +
        sci(dep.row().mean_speed_m_s) + " m/s)\n");
  }
  const BodyStateArray settled = dep.synchronized_state();
  out.deposition_mean_speed = dep.row().mean_speed_m_s;
  write_outlines(scene, settled, (dir / "bed_settled.csv").string(), false);
  // Void ratio of the settled bed: solid area below the bed top over the box (stones above the
  // mean top excluded by taking the top as the mean of the column maxima).
  double solid = 0.0;
  for (const Body& b : scene.bodies)
    if (!b.fixed) solid += b.area_m2;
  const int columns = 10;
  double top_sum = 0.0;
  for (int c = 0; c < columns; ++c)
    top_sum +=
        bed_surface_under(scene, settled, s.bed.width_m * c / columns, s.bed.width_m * (c + 1) / columns);
  out.bed_top_m = top_sum / columns;
  out.settled_void_ratio = (s.bed.width_m * out.bed_top_m - solid) / solid;
  // Sleeper on the bed, crib ballast beside it up to its top, both settled under gravity (the sleeper
  // under its weight only).
  BodyStateArray bed_state = settled;
  const double x_mid = 0.5 * s.bed.width_m, hw = 0.5 * s.sleeper_width_m;
  const double base = bed_surface_under(scene, bed_state, x_mid - hw, x_mid + hw) + 2e-3 + s.shape.rounding_m;
  const std::vector<Vec2> sleeper_outline = {{x_mid - hw, base - s.shape.rounding_m},
                                             {x_mid + hw, base - s.shape.rounding_m},
                                             {x_mid + hw, base + s.sleeper_height_m + s.shape.rounding_m},
                                             {x_mid - hw, base + s.sleeper_height_m + s.shape.rounding_m}};
  const double crib_width = x_mid - hw;
  const double crib_solid = crib_width * s.sleeper_height_m / (1.0 + s.bed.settled_void_ratio);
  std::size_t crib_stones = 0;
  for (int side = 0; side < 2; ++side) {
    const double x0 = side == 0 ? 0.0 : x_mid + hw, x1 = side == 0 ? x_mid - hw : s.bed.width_m;
    const double y0 = bed_surface_under(scene, bed_state, x0, x1);
    crib_stones += add_crib_stones(s.grading, s.shape, bs, x0, x1, y0, crib_solid, {sleeper_outline},
                                   s.bed.seed + 101 + static_cast<std::uint64_t>(side), scene, bed_state);
  }
  out.crib_stones = crib_stones;
  const std::size_t sleeper = add_sleeper(scene, bed_state, s.sleeper_width_m, s.sleeper_height_m,
                                          s.sleeper_mass_kg_m, x_mid, base, s.shape.rounding_m);
  if (s.sleeper_guided)  // vertical translation only (sleeper.guided)
    scene.bodies[sleeper].dof_motion = {DofMotion::fixed, DofMotion::free, DofMotion::fixed};
  scene.finalize();
  write_outlines(scene, bed_state, (dir / "crib_loose.csv").string());
  // With frictionless compaction the crib ballast compacts around the sleeper held at its level (as a
  // tamping machine holds the track while the ballast is packed): on a frictionless bed the sleeper would
  // sink under its own weight. It is released (guided, or free) with friction on for the loading.
  Scene crib_scene = scene;
  if (frictionless) {
    crib_scene.material.friction_angle_deg = 0.0;
    crib_scene.bodies[sleeper].dof_motion = {DofMotion::fixed, DofMotion::fixed, DofMotion::fixed};
    crib_scene.finalize();
  }
  CentralDifference crib(crib_scene, bed_state, cd);
  const std::uint64_t crib_steps = static_cast<std::uint64_t>(std::ceil(s.crib_time_s / out.dt_s));
  for (int k = 1; k <= 2; ++k) {
    crib.advance_to(crib_steps * static_cast<std::uint64_t>(k) / 2);
    check_row(crib.row(), scene);
    say("ballast: " + out.name + " crib deposition " + std::to_string(50 * k) + "% (mean speed " +
        sci(crib.row().mean_speed_m_s) + " m/s)\n");
  }
  out.crib_mean_speed = crib.row().mean_speed_m_s;
  out.scene = scene;
  out.settled = crib.synchronized_state();
  write_outlines(scene, out.settled, (dir / "bed_with_sleeper.csv").string());
  out.deposition_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The settlement read by the biaxial study's friction angles (bearing_capacity.hpp): for each bed, the
// ultimate bearing pressure of the sleeper as a strip footing of width B on its bed, with the peak and the
// end (critical) friction angles the biaxial test measured on the same grains at its lowest confining
// stress (the bed under a sleeper is confined by a few kPa of crib ballast), against the pressure the load
// and the sleeper's weight put on its base.
constexpr double kCarriedFractionOfWidth = 0.05;  // settlement / B below which the bed carried the load

std::string bearing_explanation(const Settings& s, const BedResult beds[2], const fs::path& out_dir) {
  const fs::path csv = s.biaxial_results == "auto" ? out_dir.parent_path() / "biaxial" / "results.csv"
                                                   : fs::path(s.biaxial_results);
  std::ostringstream md;
  md << "\n## The settlement and the friction angles of the biaxial study\n\n";
  std::ifstream in(csv);
  if (!in) {
    md << "The biaxial study's results (" << csv.string()
       << ") were not found: run `dem2d-study biaxial` first (explain.biaxial_results).\n";
    return md.str();
  }
  struct Angles {
    double sigma3_kpa = 1e300, peak_deg = 0.0, end_deg = 0.0;
  };
  std::map<std::string, Angles> lowest;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::vector<std::string> cell;
    for (std::string c; std::getline(row, c, ',');) cell.push_back(c);
    if (cell.size() < 5) continue;
    Angles a{std::stod(cell[1]), std::stod(cell[2]), std::stod(cell[3])};
    if (a.sigma3_kpa < lowest[cell[0]].sigma3_kpa) lowest[cell[0]] = a;
  }
  const double g = 9.81, pressure = (s.load_max_n_m + s.sleeper_mass_kg_m * g) / s.sleeper_width_m;
  md << "The sleeper as a strip footing of width B = " << s.sleeper_width_m << " m on its bed, q_u = q N_q + "
     << "0.5 gamma B N_gamma (Prandtl-Reissner N_q, Vesic's N_gamma; studies/biaxial/bearing_capacity.hpp), "
     << "with the friction angles the biaxial study measured (" << csv.string()
     << ", its lowest confining stress); gamma = rho g / (1 + e) of the bed, q = gamma times the crib depth "
     << s.sleeper_height_m << " m. Applied at the peak load: " << fixed(pressure * 1e-3, 1)
     << " kPa (load and sleeper weight over B).\n\n"
     << "| bed | biaxial sample (sigma3) | peak / end phi (deg) | q_u with peak / end phi (kPa) | factor of "
        "safety q_u / q, peak / end | settlement at peak load (mm), / B |\n|---|---|---|---|---|---|\n";
  std::ostringstream verdicts;
  for (int k = 0; k < 2; ++k) {
    const BedResult& b = beds[k];
    const std::string sample = b.name == "angular" ? "stones" : "discs";
    const auto it = lowest.find(sample);
    if (it == lowest.end()) {
      md << "| " << b.name << " | (no " << sample << " sample in the biaxial results) | | | | |\n";
      continue;
    }
    const Angles& a = it->second;
    const double gamma = s.material.density_kg_m3 * g / (1.0 + b.settled_void_ratio);
    const double q = gamma * s.sleeper_height_m;
    const BearingCapacity peak = strip_footing_capacity(a.peak_deg, gamma, s.sleeper_width_m, q);
    const BearingCapacity end = strip_footing_capacity(a.end_deg, gamma, s.sleeper_width_m, q);
    md << "| " << b.name << " | " << sample << " (" << fixed(a.sigma3_kpa, 0) << " kPa) | "
       << fixed(a.peak_deg, 1) << " / " << fixed(a.end_deg, 1) << " | " << fixed(peak.ultimate_pa * 1e-3, 0)
       << " / " << fixed(end.ultimate_pa * 1e-3, 0) << " | " << fixed(peak.ultimate_pa / pressure, 2) << " / "
       << fixed(end.ultimate_pa / pressure, 2) << " | " << fixed(b.monotonic.settlement_at_max_m * 1e3, 2)
       << ", " << sci(b.monotonic.settlement_at_max_m / s.sleeper_width_m) << " |\n";
    // A general shear failure shows as a settlement of the order of the footing's width; a bed that
    // stops within a few percent of B under the peak load has carried it.
    const bool predicted_failure = peak.ultimate_pa < pressure;
    const bool carried = b.monotonic.settlement_at_max_m < kCarriedFractionOfWidth * s.sleeper_width_m;
    verdicts << "- " << b.name << ": the peak angle predicts that the bed "
             << (predicted_failure ? "fails" : "carries the load") << " (factor "
             << fixed(peak.ultimate_pa / pressure, 2) << "); measured, it "
             << (carried ? "carried the peak load" : "did not stop") << " (settlement "
             << fixed(b.monotonic.settlement_at_max_m * 1e3, 2) << " mm, " << (carried ? "below " : "above ")
             << fixed(100.0 * kCarriedFractionOfWidth, 0)
             << " % of B): " << (predicted_failure == !carried ? "borne out" : "NOT borne out") << ".\n";
  }
  md << "\nA factor of safety below 1 means the bed cannot carry the sleeper's load by its strength: it "
        "fails "
        "in general shear beside the sleeper and the settlement grows without bound; above 1 the sleeper "
        "settles by the bed's compression and rearrangement only. N_gamma grows about tenfold from 30 to 45 "
        "deg, which is why a few degrees of friction angle separate a bed that carries the load from one "
        "that "
        "does not.\n\n"
     << verdicts.str()
     << "\nThe strip-footing formula assumes a deep, wide bed of a rigid-plastic solid at the overburden of "
        "the crib (gamma times its depth, a few kPa); the bay here is "
     << s.bed.width_m << " m wide ("
     << (s.periodic ? "periodic: the neighbouring sleepers' images" : "between frictionless walls")
     << "), on a fixed floor about " << s.bed.depth_m
     << " m below the sleeper, and the biaxial angles come from its lowest confining stress, well above "
        "that overburden. Where the reading and the measurement disagree it is the reading that is crude.\n";
  return md.str();
}

int run_ballast(const StudyOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  Settings s;
  try {
    s = read_settings(
        study_ini_text(options.config_dir + "/ballast/ballast.ini", options.quick, options.overrides));
  } catch (const std::exception& e) {
    std::cerr << "dem2d-study ballast: studies/ballast/ballast.ini: " << e.what() << "\n";
    return 2;
  }
  const fs::path out_dir = options.output_dir;
  fs::create_directories(out_dir);
  std::cout << "dem2d-study ballast: " << (options.quick ? "quick, " : "") << "output in " << out_dir.string()
            << "\n"
            << std::flush;
  // Case (bed, cyclic): angular cyclic, angular monotonic, discs cyclic, discs monotonic, the longest first.
  const int order[4][2] = {{0, 1}, {0, 0}, {1, 1}, {1, 0}};
  queue::CaseQueueOptions queue_options;
  queue_options.label = "ballast";
  const std::vector<BedResult> cases = queue::run_cases<BedResult>(
      4,
      [&](std::size_t j) {
        const bool discs = order[j][0] == 1, cyclic = order[j][1] == 1;
        const fs::path dir = out_dir / (discs ? "discs" : "angular");
        const fs::path bed_dir =
            cyclic ? out_dir / (std::string(discs ? "discs" : "angular") + ".cyclic_bed") : dir;
        BedResult b;
        try {
          run_bed(s, discs, bed_dir, b);
        } catch (const std::exception& e) {
          b.error = e.what();
        }
        if (cyclic) fs::remove_all(bed_dir);
        if (!b.error.empty()) return b;
        fs::create_directories(dir);
        try {
          (cyclic ? b.cyclic : b.monotonic) = run_loading(s, b.scene, b.settled, b.dt_s, cyclic, b.name, dir);
        } catch (const std::exception& e) {
          b.error = b.name + (cyclic ? " cyclic: " : " monotonic: ") + e.what();
        }
        return b;
      },
      encode_bed_result, decode_bed_result, queue_options);
  if (!queue::writes_outputs()) return 0;
  for (const BedResult& b : cases)
    if (!b.error.empty()) {
      std::cerr << "dem2d-study ballast: " << (b.name.empty() ? "bed" : b.name) << ": " << b.error << "\n";
      return 1;
    }
  BedResult beds[2] = {cases[1], cases[3]};  // the monotonic cases hold each bed's numbers
  beds[0].cyclic = cases[0].cyclic;
  beds[1].cyclic = cases[2].cyclic;

  // Grading of the two samples against the curve.
  {
    std::ofstream g((out_dir / "grading.csv").string());
    g << "sieve_mm,target_percent,angular_percent,discs_percent\n";
    for (double d = s.grading.points.front().sieve_m * 0.95; d <= s.grading.points.back().sieve_m * 1.02;
         d += 0.0005)
      g << d * 1e3 << "," << s.grading.percent_passing(d) << "," << sample_percent_passing(beds[0].sample, d)
        << "," << sample_percent_passing(beds[1].sample, d) << "\n";
  }
  // Fabric CSV.
  {
    std::ofstream f((out_dir / "fabric.csv").string());
    f << "bin_start_deg,angular_before,angular_after,discs_before,discs_after\n";
    for (int i = 0; i < 18; ++i)
      f << 10 * i << "," << beds[0].cyclic.before.rose[i] << "," << beds[0].cyclic.after.rose[i] << ","
        << beds[1].cyclic.before.rose[i] << "," << beds[1].cyclic.after.rose[i] << "\n";
  }
  const double load_kn = s.load_max_n_m * 1e-3;
  // Figures.
  std::string plot_error;
  try {
    const plots::BallastBox box{0.0, s.bed.width_m, -s.bed.floor_thickness_m,
                                beds[0].bed_top_m + s.sleeper_height_m + 0.05};
    plots::plot_ballast_beds(
        {(out_dir / "angular/bed_loose.csv").string(), (out_dir / "angular/bed_settled.csv").string(),
         (out_dir / "angular/bed_with_sleeper.csv").string(),
         (out_dir / "discs/bed_with_sleeper.csv").string()},
        {"(a) angular stones, random placement", "(b) after deposition",
         "(c) sleeper and crib ballast settled", "(d) discs, same grading and protocol"},
        {0.0, s.bed.width_m, -s.bed.floor_thickness_m, std::max(beds[0].loose_top_m, box.ymax)},
        (out_dir / "bed.png").string());
    plots::plot_force_chains({(out_dir / "angular/monotonic_outlines_peak.csv").string(),
                              (out_dir / "discs/monotonic_outlines_peak.csv").string()},
                             {(out_dir / "angular/monotonic_chains_peak.csv").string(),
                              (out_dir / "discs/monotonic_chains_peak.csv").string()},
                             {"(a) angular stones at " + fixed(load_kn, 0) + " kN/m",
                              "(b) discs at " + fixed(load_kn, 0) + " kN/m"},
                             box, (out_dir / "force_chains.png").string());
    plots::plot_settlement_load(
        {(out_dir / "angular/monotonic.csv").string(), (out_dir / "discs/monotonic.csv").string()},
        {"angular stones", "discs"}, (out_dir / "settlement_load.png").string());
    plots::plot_permanent_settlement(
        {(out_dir / "angular/cycles.csv").string(), (out_dir / "discs/cycles.csv").string()},
        {"angular stones", "discs"}, (out_dir / "permanent_settlement.png").string());
    plots::plot_energy_cycles(
        {(out_dir / "angular/cycles.csv").string(), (out_dir / "discs/cycles.csv").string()},
        {"angular stones", "discs"}, (out_dir / "energy_cycles.png").string());
    plots::plot_fabric_roses(
        (out_dir / "fabric.csv").string(),
        {"angular, before cycles", "angular, after cycles", "discs, before cycles", "discs, after cycles"},
        (out_dir / "fabric_rose.png").string());
    plots::plot_grading((out_dir / "grading.csv").string(), (out_dir / "grading.png").string());
  } catch (const std::exception& e) {
    plot_error = e.what();
  }

  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // results.txt: machine-readable (the test reads it).
  double closure_max = 0.0, cycle_closure_max = 0.0, cycle_dissipation_max = 0.0;
  bool grows = true, crossed = false;
  {
    std::ofstream r((out_dir / "results.txt").string());
    r.precision(10);
    for (const BedResult& b : beds) {
      for (const CaseResult* c : {&b.monotonic, &b.cyclic}) {
        closure_max = std::max(closure_max, c->closure_ratio);
        cycle_closure_max = std::max(cycle_closure_max, c->max_cycle_closure_ratio);
        cycle_dissipation_max = std::max(cycle_dissipation_max, c->max_cycle_closure_dissipation);
        r << b.name << "." << c->mode << ".closure_ratio = " << c->closure_ratio << "\n";
        r << b.name << "." << c->mode << ".max_cycle_closure_ratio = " << c->max_cycle_closure_ratio << "\n";
        r << b.name << "." << c->mode << ".max_contact_force_n = " << c->max_contact_force_n << "\n";
        r << b.name << "." << c->mode << ".max_contact_overlap_ratio = " << c->max_contact_overlap_ratio
          << "\n";
        r << b.name << "." << c->mode
          << ".max_outline_penetration_ratio = " << c->max_outline_penetration_ratio << "\n";
        r << b.name << "." << c->mode << ".max_core_penetration_ratio = " << c->max_core_penetration_ratio
          << "\n";
        crossed = crossed || c->crossed_cores;
        r << b.name << "." << c->mode << ".final_settlement_m = " << c->final_settlement_m << "\n";
        r << b.name << "." << c->mode << ".slip_j = " << c->slip_j << "\n";
        r << b.name << "." << c->mode << ".damping_j = " << c->damping_j << "\n";
        r << b.name << "." << c->mode << ".work_j = " << c->work_j << "\n";
        r << b.name << "." << c->mode << ".mean_rotation_deg = " << c->mean_rotation_deg << "\n";
        r << b.name << "." << c->mode << ".sleeper_tilt_deg = " << c->sleeper_tilt_deg << "\n";
      }
      r << b.name << ".settlement_at_half_m = " << b.monotonic.settlement_at_half_m << "\n";
      r << b.name << ".settlement_at_max_m = " << b.monotonic.settlement_at_max_m << "\n";
      r << b.name << ".stones = " << b.stones << "\n";
      if (s.generation == "void_ratio")
        r << b.name << ".generation_target = " << b.generation_target << "\n"
          << b.name << ".generation_achieved = " << b.generation_achieved << "\n"
          << b.name << ".generation_measured = " << b.generation_measured << "\n";
      grows = grows && b.monotonic.settlement_at_max_m > b.monotonic.settlement_at_half_m &&
              b.monotonic.settlement_at_half_m > 0.0;
    }
    r << "closure_ratio_max = " << closure_max << "\n";  // whole loading runs (the core's measure)
    r << "cycle_closure_ratio_max = " << cycle_closure_max << "\n";
    r << "cycle_closure_dissipation_max = " << cycle_dissipation_max << "\n";  // vs D_d + D_s per cycle
    r << "settlement_grows_with_load = " << (grows ? "true" : "false") << "\n";
    r << "crossed_cores = " << (crossed ? "true" : "false") << "\n";
  }

  std::ostringstream md;
  const BedResult& a = beds[0];
  const BedResult& d = beds[1];
  md << "# Ballast under a sleeper: angular stones vs discs\n\n"
     << (options.quick
             ? "**Quick form (--quick): a small bed and 3 cycles; the numbers are for the test suite.**\n\n"
             : "")
     << "Grading: a typical 31.5/63 mm main-line envelope (midpoints, 0 % at 22.4 mm), recalled as EN "
        "13450:2013 but NOT checked against the standard's text (studies/ballast/ballast.ini). Bed "
     << (s.generation == "void_ratio" ? "generated at a target void ratio (random placement, relaxation "
                                        "without gravity), then deposited "
                                        "under gravity; "
                                      : "deposited under gravity from a loose random placement; ")
     << (s.compaction == "frictionless"
             ? "compacted by frictionless deposition (bed and crib, the sleeper held at its level; the "
               "densest "
               "random packing of the stones, the consolidated in-track state), friction then switched on; "
             : "not compacted; ")
     << "bed " << s.bed.width_m << " m wide, aimed depth " << s.bed.depth_m << " m, floor "
     << (s.bed.floor_pieces > 1
             ? std::to_string(s.bed.floor_pieces) + " fixed frictional segments end to end, "
             : std::string("a fixed frictional segment, "))
     << (s.periodic ? "the bay periodic in x (one sleeper of a track of sleepers " + fixed(s.bed.width_m, 2) +
                          " m apart)"
                    : std::string("side walls frictionless"))
     << ". Sleeper " << s.sleeper_width_m << " x " << s.sleeper_height_m << " m, " << s.sleeper_mass_kg_m
     << " kg/m, " << (s.sleeper_guided ? "guided (vertical translation only)" : "free") << ". Peak load "
     << fixed(load_kn, 1) << " kN/m (20 t axle, ~35 kN on one rail seat over 0.87 m), cyclic "
     << "between " << fixed(s.load_min_fraction * load_kn, 1) << " and " << fixed(load_kn, 1) << " kN/m at "
     << s.frequency_hz << " Hz, " << s.cycles << " cycles. kn = " << sci(s.material.normal_stiffness_n_m)
     << " N/m, ks = " << sci(s.material.shear_stiffness_n_m) << " N/m, damping ratio "
     << s.material.normal_damping_ratio << ", friction " << s.material.friction_angle_deg << " deg.\n\n"
     << "| | angular stones | discs |\n|---|---|---|\n"
     << "| stones under the sleeper level / in the cribs | " << a.stones << " / " << a.crib_stones << " | "
     << d.stones << " / " << d.crib_stones << " |\n"
     << "| dt (s), limiting mode | " << sci(a.dt_s) << ", " << a.dt_mode << " | " << sci(d.dt_s) << ", "
     << d.dt_mode << " |\n"
     << (s.generation == "void_ratio"
             ? "| generation: void ratio target / reached at placement (bound) / measured after relaxation "
               "| " +
                   fixed(a.generation_target, 3) + " / " + fixed(a.generation_achieved, 3) + " (" +
                   fixed(a.generation_bound, 3) + ") / " + fixed(a.generation_measured, 3) + " | " +
                   fixed(d.generation_target, 3) + " / " + fixed(d.generation_achieved, 3) + " (" +
                   fixed(d.generation_bound, 3) + ") / " + fixed(d.generation_measured, 3) + " |\n" +
                   "| generation: largest overlap / radius after relaxation | " + sci(a.generation_overlap) +
                   " | " + sci(d.generation_overlap) + " |\n"
             : std::string())
     << "| bed top after deposition (m) | " << fixed(a.bed_top_m, 3) << " | " << fixed(d.bed_top_m, 3)
     << " |\n"
     << "| settled 2-D void ratio (below the mean top) | " << fixed(a.settled_void_ratio, 3) << " | "
     << fixed(d.settled_void_ratio, 3) << " |\n"
     << "| mean speed at end of deposition / crib deposition (m/s) | " << sci(a.deposition_mean_speed)
     << " / " << sci(a.crib_mean_speed) << " | " << sci(d.deposition_mean_speed) << " / "
     << sci(d.crib_mean_speed) << " |\n"
     << "| monotonic: settlement at half load (mm) | " << fixed(a.monotonic.settlement_at_half_m * 1e3, 3)
     << " | " << fixed(d.monotonic.settlement_at_half_m * 1e3, 3) << " |\n"
     << "| monotonic: settlement at peak load (mm) | " << fixed(a.monotonic.settlement_at_max_m * 1e3, 3)
     << " | " << fixed(d.monotonic.settlement_at_max_m * 1e3, 3) << " |\n"
     << "| monotonic: slip dissipation (J/m) | " << fixed(a.monotonic.slip_j, 3) << " | "
     << fixed(d.monotonic.slip_j, 3) << " |\n"
     << "| cyclic: permanent settlement after cycle 1 (mm) | "
     << fixed(a.cyclic.cycles.empty() ? 0.0 : a.cyclic.cycles.front().permanent_settlement_m * 1e3, 3)
     << " | "
     << fixed(d.cyclic.cycles.empty() ? 0.0 : d.cyclic.cycles.front().permanent_settlement_m * 1e3, 3)
     << " |\n"
     << "| cyclic: permanent settlement after " << s.cycles << " cycles (mm) | "
     << fixed(a.cyclic.final_settlement_m * 1e3, 3) << " | " << fixed(d.cyclic.final_settlement_m * 1e3, 3)
     << " |\n"
     << "| cyclic: work by the load (J/m) | " << fixed(a.cyclic.work_j, 3) << " | "
     << fixed(d.cyclic.work_j, 3) << " |\n"
     << "| cyclic: damping dissipation (J/m) | " << fixed(a.cyclic.damping_j, 3) << " | "
     << fixed(d.cyclic.damping_j, 3) << " |\n"
     << "| cyclic: slip dissipation (J/m) | " << fixed(a.cyclic.slip_j, 3) << " | "
     << fixed(d.cyclic.slip_j, 3) << " |\n"
     << "| cyclic: mean stone rotation / centroid displacement over the cycles (deg / mm) | "
     << fixed(a.cyclic.mean_rotation_deg, 2) << " / " << fixed(a.cyclic.mean_displacement_mm, 2) << " | "
     << fixed(d.cyclic.mean_rotation_deg, 2) << " / " << fixed(d.cyclic.mean_displacement_mm, 2) << " |\n"
     << "| sleeper tilt at the end, monotonic / cyclic (deg) | " << fixed(a.monotonic.sleeper_tilt_deg, 2)
     << " / " << fixed(a.cyclic.sleeper_tilt_deg, 2) << " | " << fixed(d.monotonic.sleeper_tilt_deg, 2)
     << " / " << fixed(d.cyclic.sleeper_tilt_deg, 2) << " |\n"
     << "| monotonic: mean stone rotation / centroid displacement (deg / mm) | "
     << fixed(a.monotonic.mean_rotation_deg, 2) << " / " << fixed(a.monotonic.mean_displacement_mm, 2)
     << " | " << fixed(d.monotonic.mean_rotation_deg, 2) << " / "
     << fixed(d.monotonic.mean_displacement_mm, 2) << " |\n"
     << "| cyclic: slip / work | " << fixed(a.cyclic.slip_j / a.cyclic.work_j, 3) << " | "
     << fixed(d.cyclic.slip_j / d.cyclic.work_j, 3) << " |\n"
     << "| coordination number before / after cycles | " << fixed(a.cyclic.before.coordination, 2) << " / "
     << fixed(a.cyclic.after.coordination, 2) << " | " << fixed(d.cyclic.before.coordination, 2) << " / "
     << fixed(d.cyclic.after.coordination, 2) << " |\n"
     << "| ledger closure, whole loading run (monotonic / cyclic) | " << sci(a.monotonic.closure_ratio)
     << " / " << sci(a.cyclic.closure_ratio) << " | " << sci(d.monotonic.closure_ratio) << " / "
     << sci(d.cyclic.closure_ratio) << " |\n"
     << "| ledger closure, worst cycle (of turnover / of dissipation D_d + D_s) | "
     << sci(a.cyclic.max_cycle_closure_ratio) << " / " << sci(a.cyclic.max_cycle_closure_dissipation) << " | "
     << sci(d.cyclic.max_cycle_closure_ratio) << " / " << sci(d.cyclic.max_cycle_closure_dissipation)
     << " |\n"
     << "| largest contact force, monotonic / cyclic (kN/m) | "
     << fixed(a.monotonic.max_contact_force_n * 1e-3, 2) << " / "
     << fixed(a.cyclic.max_contact_force_n * 1e-3, 2) << " | "
     << fixed(d.monotonic.max_contact_force_n * 1e-3, 2) << " / "
     << fixed(d.cyclic.max_contact_force_n * 1e-3, 2) << " |\n"
     << "| largest overlap / radius: contacts, stone outlines, stone cores (monotonic and cyclic) | "
     << sci(std::max(a.monotonic.max_contact_overlap_ratio, a.cyclic.max_contact_overlap_ratio)) << ", "
     << sci(std::max(a.monotonic.max_outline_penetration_ratio, a.cyclic.max_outline_penetration_ratio))
     << ", " << sci(std::max(a.monotonic.max_core_penetration_ratio, a.cyclic.max_core_penetration_ratio))
     << " | " << sci(std::max(d.monotonic.max_contact_overlap_ratio, d.cyclic.max_contact_overlap_ratio))
     << " | \n"
     << "\n";
  md << "Ledger closure = |energy_error| / turnover (|E_k| at both ends, |E_s| at both ends, |D_d|, |D_s|, "
        "|W|, "
        "|dE_p|), the measure the core holds runs to; per cycle the same over the cycle's increments.\n\n"
     << "## Reading\n\n";
  const bool discs_settle_more = d.cyclic.final_settlement_m > a.cyclic.final_settlement_m;
  const bool discs_settle_more_mono = d.monotonic.settlement_at_max_m > a.monotonic.settlement_at_max_m;
  md << "- Monotonic: settlement " << (grows ? "grows" : "does NOT grow")
     << " with load in both beds. At the peak the "
     << (discs_settle_more_mono ? "disc bed settles more" : "angular bed settles more") << " ("
     << fixed(d.monotonic.settlement_at_max_m * 1e3, 3) << " vs "
     << fixed(a.monotonic.settlement_at_max_m * 1e3, 3) << " mm).\n"
     << "- Cyclic: after " << s.cycles << " cycles the "
     << (discs_settle_more ? "disc bed has settled more" : "angular bed has settled more") << " ("
     << fixed(d.cyclic.final_settlement_m * 1e3, 3) << " vs " << fixed(a.cyclic.final_settlement_m * 1e3, 3)
     << " mm): "
     << (discs_settle_more ? "round particles settle more, as expected."
                           : "this does NOT show the expected larger settlement of round particles.")
     << "\n"
     << "- Rolling: over the cycles the discs turned by " << fixed(d.cyclic.mean_rotation_deg, 2)
     << " deg on average, the angular stones by " << fixed(a.cyclic.mean_rotation_deg, 2) << " deg ("
     << (d.cyclic.mean_rotation_deg > a.cyclic.mean_rotation_deg ? "discs roll more, as expected"
                                                                 : "this does NOT show discs rolling more")
     << "); per mm of centroid displacement "
     << fixed(d.cyclic.mean_rotation_deg / std::max(1e-12, d.cyclic.mean_displacement_mm), 2) << " vs "
     << fixed(a.cyclic.mean_rotation_deg / std::max(1e-12, a.cyclic.mean_displacement_mm), 2) << " deg/mm.\n"
     << "- Slip dissipation over the cycles: discs " << fixed(d.cyclic.slip_j, 3) << " J/m, angular "
     << fixed(a.cyclic.slip_j, 3) << " J/m.\n"
     << "- One bed of each kind, one seed: the differences are those of one realisation, not of an "
        "ensemble.\n";
  if (!plot_error.empty()) md << "- **Figures failed**: " << plot_error << "\n";
  md << bearing_explanation(s, beds, out_dir);
  md << "\nFigures: bed.png, force_chains.png, settlement_load.png, permanent_settlement.png, "
        "energy_cycles.png, "
        "fabric_rose.png, grading.png. CSV: angular/ and discs/ (monotonic.csv, cyclic.csv, cycles.csv, "
        "chains and "
        "outlines), grading.csv, fabric.csv, results.txt; wall-clock times: timing.txt.\n";
  {
    // Wall-clock times, apart from the results (which are the same bytes from run to run).
    std::ofstream t((out_dir / "timing.txt").string());
    t << "runtime_s = " << fixed(elapsed, 1) << "\n";
    for (const BedResult* b : {&a, &d})
      t << b->name << ".deposition_s = " << fixed(b->deposition_seconds, 1) << "\n"
        << b->name << ".monotonic_s = " << fixed(b->monotonic.seconds, 1) << "\n"
        << b->name << ".cyclic_s = " << fixed(b->cyclic.seconds, 1) << "\n";
  }
  {
    std::ofstream f((out_dir / "summary.md").string());
    f << md.str();
  }
  std::cout << md.str();
  if (!plot_error.empty()) {
    std::cerr << "dem2d-study ballast: figures: " << plot_error << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

DEM2D_REGISTER_STUDY("ballast", "angular ballast stones and discs under a monotonic and cyclic sleeper load",
                     run_ballast);

}  // namespace dem2d::studies
