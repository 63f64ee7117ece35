// The force evaluation of a whole scene: a pure function of positions, velocities and contact
// history. It never advances history; it returns forces, the history a stepper may commit, the rates
// an ODE integrator needs, and the energy terms of the ledger. Both steppers call this one function.
//
// Two forms of the tangential spring (contact_law.hpp):
//   increment  (central difference) u_s,new = u_s,committed + v_t dt; the ledger terms are the
//              trapezoidal increments over the step that ends at this state (energy_ledger.hpp);
//   rate       (ARKODE) u_s is read from the integrator's state; du_s/dt and the dissipation powers
//              are returned for quadrature.
#pragma once

#include <cstdint>
#include <vector>

#include "contact_law.hpp"
#include "contact_list.hpp"
#include "narrow_phase.hpp"
#include "scene.hpp"
#include "state_layout.hpp"

namespace dem2d {

enum class ShearForm { increment, rate };

struct ForceRequest {
  ShearForm form = ShearForm::increment;
  double dt_s = 0.0;                                 // increment form: the step
  const ContactHistory* history = nullptr;          // committed history, one per slot
  const double* shear_displacement_m = nullptr;     // rate form: u_s per slot (overrides history)
  // Velocities the dashpots see (3N); null: the state's. Central difference passes its
  // extrapolated v_n here while displacement increments use the state's v_{n-1/2}.
  const double* dashpot_velocity = nullptr;
  double load_scale = 1.0;                          // multiplies every body's external load
  bool record_contacts = false;                     // fill ForceResult::contacts
};

// One active contact, for force-chain pictures, VTK output and fabric.
struct ContactRecord {
  std::uint32_t slot = 0;
  Vec2 point;
  Vec2 normal;
  double overlap_m = 0.0;
  double normal_force_n = 0.0;
  double shear_force_n = 0.0;
  bool sliding = false;
};

struct ForceResult {
  std::vector<double> generalized_force;    // 3N: fx, fy (N/m), torque (N m/m); gravity and loads on free bodies
  std::vector<ContactHistory> new_history;  // per slot (increment form: what to commit)
  std::vector<double> shear_rate_m_s;       // per slot (rate form)
  std::vector<double> normal_force_n;       // per slot, applied total (0 when apart)
  std::vector<ContactRecord> contacts;      // when requested

  double spring_energy_j = 0.0;      // sum of kn delta^2/2 + ks u_s^2/2, walls included
  // Increment form: trapezoidal dissipation over the step ending here.
  double damping_increment_j = 0.0;
  double slip_increment_j = 0.0;
  // Rate form: instantaneous powers.
  double damping_power_w = 0.0;
  double slip_power_w = 0.0;
  double external_power_w = 0.0;     // loads on free bodies, and contact work of moving fixed bodies

  std::size_t active_contacts = 0;
  double max_overlap_ratio = 0.0;    // overlap / smaller characteristic radius
  std::uint32_t max_overlap_body = 0;
};

// Scratch space reused between calls (world vertices of polygons); holds no physics.
struct ForceWorkspace {
  std::vector<Vec2> world_vertices;
  std::vector<PlacedShape> placed;
  std::vector<ContactPoint> scratch;
};

void evaluate_forces(const Scene& scene, const StateView& state, const ContactList& list,
                     const ForceRequest& request, ForceWorkspace& workspace, ForceResult& result);

// Effective contact coefficients of a slot (walls: frictionless, undamped, wall stiffness).
ContactCoefficients slot_coefficients(const Material& material, const ContactSlot& slot);

}  // namespace dem2d
