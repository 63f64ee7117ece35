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

#include "contact/force_pass_types.hpp"
#include "contact/owner_partition.hpp"
#include "contact/scene_model.hpp"
#include "detection/contact_list.hpp"
#include "detection/narrow_phase.hpp"
#include "detection/reference_face.hpp"
#include "model/scene.hpp"
#include "model/state_layout.hpp"

namespace dem2d {

// Scratch space reused between calls (world vertices and edge normals of polygons); holds no physics.
// Between contact-list rebuilds evaluate_forces allocates nothing. The circle cache below is keyed on the
// scene's address and primitive count: a workspace must not outlive an in-place edit of its scene's shapes.
struct ForceWorkspace {
  std::vector<Vec2> world_vertices;
  std::vector<Vec2> world_normals;  // polygon edge normals, at the same offsets
  std::vector<double> world_xy;     // polygon vertices as coordinate runs (placement.hpp)
  std::vector<double> world_nxy;    // their edge normals as runs, at the same offsets
  std::vector<PlacedShape> placed;
  std::vector<ContactPoint> scratch;
  // Threaded pass: per-thread scratch, per-slot forces and the body -> slot gather table (CSR, each
  // body's slots in ascending slot order, tagged with the body's role), valid for one list build.
  std::vector<std::vector<ContactPoint>> thread_scratch;
  std::vector<SlotForce> slot_force;
  std::vector<std::uint8_t> slot_active;
  std::vector<std::uint32_t> gather_start;  // N + 1
  std::vector<std::uint32_t> gather_entry;  // 2 slot + (1 if the body is B)
  const ContactList* gather_list = nullptr;
  std::uint64_t gather_build = 0;
  std::size_t gather_slots = 0;
  OwnerPartition owner;                             // the threaded plain-disc pass (owner_partition.hpp)
  std::vector<std::size_t> thread_bound;            // threads + 1 slot ranges (group heads)
  std::vector<ForceAccumulator> thread_slot_parts;  // per thread
  std::vector<ForceAccumulator> thread_body_parts;  // per thread
  // Scenes made only of circles (plain discs): the pass places centres only (16 bytes per primitive
  // instead of a PlacedShape) and reads radii from here. Valid for circle_scene and circle_primitives.
  const Scene* circle_scene = nullptr;
  std::size_t circle_primitives = 0;
  bool all_circles = false;
  bool plain_discs = false;             // is_plain_disc_scene()
  std::vector<double> circle_radius_m;  // per primitive
  std::vector<Vec2> circle_offset_m;    // per primitive: centre in the body frame
  std::vector<Vec2> circle_centre_m;    // per primitive: world centre at this state
  SceneModel model;                     // the scene's materials as the passes read them (scene_model.hpp)
  // Polygon pairs: each one's reference face, per slot, to reuse while provably unchanged
  // (reference_face.hpp); valid for face_scene with its primitive and vertex counts.
  std::vector<FaceMemory> face_memory;
  const Scene* face_scene = nullptr;
  std::size_t face_primitives = 0;
  std::size_t face_vertices = 0;
};

void evaluate_forces(const Scene& scene, const StateView& state, const ContactList& list,
                     const ForceRequest& request, ForceWorkspace& workspace, ForceResult& result);

// The margins of the switches (contact_branch.hpp) of the slots of the given groups (their head slots) at
// a state, under the branch each slot runs on and its shear displacement: kMarginsPerSlot per slot into
// margins, indexed like the slots (3 k + i). For locating events: the narrow phase and the law's margins of
// those groups only, with the arithmetic of evaluate_forces (the same values as the pass's decision sees);
// boundary as ForceRequest::boundary.
void evaluate_margins(const Scene& scene, const StateView& state, const ContactList& list,
                      const std::uint8_t* branch, const double* shear_m,
                      const std::vector<std::uint32_t>& heads, const BoundaryState* boundary,
                      ForceWorkspace& ws, double* margins,
                      const double* separation_acceleration_m_s2 = nullptr);

// Rate form: dv_n/dt of every slot of the groups heads (LawKinematics::separation_acceleration_m_s2, 0 for
// a slot without a contact point) at a state whose bodies accelerate at acceleration (3N: the second
// derivatives of x, y and theta), into out (indexed like the slots). Exact for circles on circles and walls
// (the turning of the normal included); for other shapes the contact point's relative acceleration along n
// only.
void separation_accelerations(const Scene& scene, const StateView& state, const double* acceleration,
                              const ContactList& list, const std::vector<std::uint32_t>& heads,
                              const BoundaryState* boundary, ForceWorkspace& ws, double* out);

// Rate form: whether dv_n/dt (separation_acceleration_m_s2, per slot) turns the sign of a slide margin of
// a slot of the groups heads, under the branch it ran on (was, at shear_m) or the one decided (next, at
// next_shear_m): the decision it would make differs from one that took dv_n/dt as 0.
bool acceleration_turns_slides(const Scene& scene, const StateView& state, const ContactList& list,
                               const std::uint8_t* was, const double* shear_m, const std::uint8_t* next,
                               const double* next_shear_m, const std::vector<std::uint32_t>& heads,
                               const BoundaryState* boundary, ForceWorkspace& ws,
                               const double* separation_acceleration_m_s2);

// The contacts of a state, for checks, pictures and statistics: builds list afresh (default skin, no
// history, so shear springs read as unstretched) and evaluates once with record_contacts.
void record_contacts_at(const Scene& scene, const StateView& state, ContactList& list, ForceResult& result);

}  // namespace dem2d
