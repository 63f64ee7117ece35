// What a stepper commits once per accepted step, per contact slot: the history the parts of the contact
// model declare (contact_law.hpp), one struct per part that keeps any.
//
//   part        struct           fields (per slot)
//   tangential  ShearHistory     u_s (m), the spring force of the last committed step (N per m)
//   damping     DashpotHistory   the applied normal and shear dashpot forces of the last committed step
//   normal      (none)
//   rolling     RollingHistory   theta_r (rad), the applied rolling dashpot moment (N m per m)
//
// The forces are those of the last committed step, for the trapezoidal ledger of the central-difference
// stepper (energy_ledger.hpp). ContactHistory holds the parts every scene has (32 bytes a slot, the array
// the force pass streams); the rolling part's history is an array of its own, kept only by scenes with
// rolling resistance, so a scene without it pays nothing for it. The checkpoint record is the table
// below (history_record(), rolling_history_record()): a part that adds a field adds it to its struct and
// here, and a checkpoint names its fields and is read by name (checkpoint.hpp).
#pragma once

#include <array>
#include <cstdint>
#include <cstring>

#include "contact/contact_law.hpp"

namespace dem2d {

struct ContactHistory {
  ShearHistory shear;
  DashpotHistory dashpot;
};

// Whether the last committed step applied a force through this slot: a contact that has just ended
// still owes the first half of its trapezoidal dissipation (energy_ledger.hpp).
inline bool carried_force(const ContactHistory& h) {
  return h.dashpot.normal_force_n != 0.0 || h.dashpot.shear_force_n != 0.0 || h.shear.spring_force_n != 0.0;
}

// The same tests read from the fields' bits, for the polygon pairs' pass, which makes them several times per
// pair: a double is != 0 exactly when its bits but the sign are not all 0 (-0 == 0, a NaN != 0), so OR-ing
// the fields' bits and dropping the sign answers for all of them with no compare and branch per field.
inline std::uint64_t history_bits(double value) {
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}
inline bool carried_force_bits(const ContactHistory& h) {
  return ((history_bits(h.dashpot.normal_force_n) | history_bits(h.dashpot.shear_force_n) |
           history_bits(h.shear.spring_force_n))
          << 1) != 0;
}

// Whether a slot holds any history at all (the hand-over of polygon pairs, force_evaluation.cpp).
inline bool has_history(const ContactHistory& h) {
  return ((history_bits(h.shear.displacement_m) | history_bits(h.dashpot.normal_force_n) |
           history_bits(h.dashpot.shear_force_n) | history_bits(h.shear.spring_force_n))
          << 1) != 0;
}

inline LawHistory<double> law_history(const ContactHistory& h) {
  return {h.dashpot.normal_force_n, h.dashpot.shear_force_n, h.shear.spring_force_n, h.shear.displacement_m};
}

// The record of one slot's history, field by field: (part, field) names and where the value lives.
struct HistoryField {
  const char* part;
  const char* field;
  double& (*value)(ContactHistory&);
};
struct RollingHistoryField {
  const char* part;
  const char* field;
  double& (*value)(RollingHistory&);
};
inline const std::array<RollingHistoryField, 2>& rolling_history_record() {
  static const std::array<RollingHistoryField, 2> fields = {{
      {"rolling", "angle_rad", [](RollingHistory& h) -> double& { return h.angle_rad; }},
      {"rolling", "dashpot_moment_n_m", [](RollingHistory& h) -> double& { return h.dashpot_moment_n_m; }},
  }};
  return fields;
}

inline const std::array<HistoryField, 4>& history_record() {
  static const std::array<HistoryField, 4> fields = {{
      {"tangential", "shear_displacement_m",
       [](ContactHistory& h) -> double& { return h.shear.displacement_m; }},
      {"damping", "normal_force_n", [](ContactHistory& h) -> double& { return h.dashpot.normal_force_n; }},
      {"damping", "shear_force_n", [](ContactHistory& h) -> double& { return h.dashpot.shear_force_n; }},
      {"tangential", "spring_force_n", [](ContactHistory& h) -> double& { return h.shear.spring_force_n; }},
  }};
  return fields;
}

}  // namespace dem2d
