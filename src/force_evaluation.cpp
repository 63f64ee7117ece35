#include "force_evaluation.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace dem2d {

ContactCoefficients slot_coefficients(const Material& m, const ContactSlot& slot) {
  ContactCoefficients c;
  if (slot.key.is_wall()) {
    c.normal_stiffness_n_m = m.wall_stiffness();
    c.clip_tension = true;
    return c;
  }
  c.normal_stiffness_n_m = m.normal_stiffness_n_m;
  c.shear_stiffness_n_m = m.shear_stiffness_n_m;
  c.normal_damping_n_s_m = slot.normal_damping_n_s_m;
  c.shear_damping_n_s_m = slot.shear_damping_n_s_m;
  c.friction_coefficient = std::tan(m.friction_angle_deg * M_PI / 180.0);
  c.clip_tension = m.clip_tension;
  return c;
}

namespace {

void place_all(const Scene& scene, const StateView& state, ForceWorkspace& ws) {
  ws.placed.resize(scene.primitives.size());
  ws.world_vertices.resize(scene.total_polygon_vertices);
  for (std::size_t p = 0; p < scene.primitives.size(); ++p) {
    const PrimitiveRef& ref = scene.primitives[p];
    const Shape& s = scene.bodies[ref.body].shapes[ref.shape];
    const Vec2 x = state.x(ref.body);
    const double th = state.theta(ref.body);
    const double c = std::cos(th);
    const double sn = std::sin(th);
    PlacedShape& out = ws.placed[p];
    out.kind = s.kind;
    out.radius_m = s.radius_m;
    out.p0 = x + rotate(s.p0, c, sn);
    out.p1 = x + rotate(s.p1, c, sn);
    out.vertices = nullptr;
    out.vertex_count = 0;
    if (s.kind == ShapeKind::polygon) {
      Vec2* v = ws.world_vertices.data() + scene.shape_vertex_offset[p];
      for (std::size_t k = 0; k < s.vertices.size(); ++k) v[k] = x + rotate(s.vertices[k], c, sn);
      out.vertices = v;
      out.vertex_count = static_cast<int>(s.vertices.size());
    }
  }
}

}  // namespace

void evaluate_forces(const Scene& scene, const StateView& state, const ContactList& list,
                     const ForceRequest& request, ForceWorkspace& ws, ForceResult& r) {
  const std::size_t n = state.body_count;
  const std::size_t n_slots = list.slots.size();
  r.generalized_force.assign(3 * n, 0.0);
  r.normal_force_n.assign(n_slots, 0.0);
  if (request.form == ShearForm::increment) r.new_history.assign(n_slots, ContactHistory{});
  if (request.form == ShearForm::rate) r.shear_rate_m_s.assign(n_slots, 0.0);
  r.contacts.clear();
  r.spring_energy_j = r.damping_increment_j = r.slip_increment_j = 0.0;
  r.damping_power_w = r.slip_power_w = r.external_power_w = 0.0;
  r.active_contacts = 0;
  r.max_overlap_ratio = 0.0;
  r.max_overlap_body = 0;

  place_all(scene, state, ws);
  const auto walls = scene.domain.walls();
  const Material& mat = scene.material;
  const double dt = request.dt_s;
  double* f = r.generalized_force.data();

  std::size_t k = 0;
  while (k < n_slots) {
    const ContactSlot& head = list.slots[k];
    const std::size_t count = head.slot_count;
    assert(head.key.slot == 0);
    ws.scratch.resize(count);
    const PlacedShape& pa = ws.placed[head.primitive_a];
    if (head.key.is_wall())
      collide_wall(pa, walls[head.primitive_b], ws.scratch.data());
    else
      collide(pa, ws.placed[head.primitive_b], ws.scratch.data());

    const ContactCoefficients coeff = slot_coefficients(mat, head);
    const std::uint32_t a = head.key.body_a;
    const std::uint32_t b = head.key.body_b;
    const bool wall = head.key.is_wall();
    const double r_char_a = scene.primitives[head.primitive_a].characteristic_radius_m;
    const double r_char = wall ? r_char_a : std::min(r_char_a, scene.primitives[head.primitive_b].characteristic_radius_m);

    for (std::size_t s = 0; s < count; ++s) {
      const std::size_t slot = k + s;
      const ContactPoint& cp = ws.scratch[s];
      const ContactHistory prev = request.history ? request.history[slot] : ContactHistory{};
      const bool had_force =
          prev.normal_damping_force_n != 0.0 || prev.shear_damping_force_n != 0.0 || prev.shear_spring_force_n != 0.0;
      if (!(cp.overlap_m > 0.0) && !(request.form == ShearForm::increment && had_force && cp.overlap_m != kNoContact))
        continue;

      // Kinematics at the contact point.
      const Vec2 n_ab = cp.normal;
      const Vec2 t_ab = perp(n_ab);
      const Vec2 ra = cp.point - state.x(a);
      Vec2 va = state.v(a) + cross(state.omega(a), ra);
      Vec2 rb{0.0, 0.0};
      Vec2 vb{0.0, 0.0};
      if (!wall) {
        rb = cp.point - state.x(b);
        vb = state.v(b) + cross(state.omega(b), rb);
      }
      const Vec2 v_rel = vb - va;
      const double v_n = dot(v_rel, n_ab);  // separation rate; overlap rate is -v_n
      const double v_t = dot(v_rel, t_ab);
      double v_n_dashpot = v_n, v_t_dashpot = v_t;
      if (request.dashpot_velocity) {
        const double* dv = request.dashpot_velocity;
        Vec2 v_rel_d = -(Vec2{dv[3 * a], dv[3 * a + 1]} + cross(dv[3 * a + 2], ra));
        if (!wall) v_rel_d += Vec2{dv[3 * b], dv[3 * b + 1]} + cross(dv[3 * b + 2], rb);
        v_n_dashpot = dot(v_rel_d, n_ab);
        v_t_dashpot = dot(v_rel_d, t_ab);
      }

      if (!(cp.overlap_m > 0.0)) {
        // Increment form, contact just ended: the force of the last committed step still does work
        // over this step (the trapezoid's first half; energy_ledger.hpp). The spring lets go.
        r.damping_increment_j -= 0.5 * prev.normal_damping_force_n * v_n * dt + 0.5 * prev.shear_damping_force_n * v_t * dt;
        r.slip_increment_j -= 0.5 * prev.shear_spring_force_n * (v_t * dt + prev.shear_displacement_m);
        continue;
      }

      const NormalForce fn = normal_force(coeff, cp.overlap_m, -v_n_dashpot);
      TangentialForce ft;
      if (coeff.friction_coefficient > 0.0 || coeff.shear_stiffness_n_m > 0.0) {
        if (request.form == ShearForm::increment) {
          ft = tangential_force_increment(coeff, prev.shear_displacement_m, v_t * dt, v_t_dashpot, fn.total_n);
        } else {
          const double u = request.shear_displacement_m ? request.shear_displacement_m[slot] : prev.shear_displacement_m;
          ft = tangential_force_rate(coeff, u, v_t, fn.total_n);
        }
      }
      if (wall) ft = TangentialForce{};

      const Vec2 force_on_b = fn.total_n * n_ab + ft.total_n * t_ab;
      f[3 * a] -= force_on_b.x;
      f[3 * a + 1] -= force_on_b.y;
      f[3 * a + 2] -= cross(ra, force_on_b);
      if (!wall) {
        f[3 * b] += force_on_b.x;
        f[3 * b + 1] += force_on_b.y;
        f[3 * b + 2] += cross(rb, force_on_b);
      }

      r.normal_force_n[slot] = fn.total_n;
      ++r.active_contacts;
      const double ratio = cp.overlap_m / r_char;
      if (ratio > r.max_overlap_ratio) {
        r.max_overlap_ratio = ratio;
        r.max_overlap_body = a;
      }
      r.spring_energy_j += 0.5 * coeff.normal_stiffness_n_m * cp.overlap_m * cp.overlap_m;
      if (coeff.shear_stiffness_n_m > 0.0)
        r.spring_energy_j += 0.5 * coeff.shear_stiffness_n_m * ft.shear_displacement_m * ft.shear_displacement_m;

      if (request.form == ShearForm::increment) {
        // Trapezoidal work of the dashpots and of slip over the step ending here (energy_ledger.hpp).
        r.damping_increment_j -= 0.5 * (prev.normal_damping_force_n + fn.damping_n) * v_n * dt +
                                 0.5 * (prev.shear_damping_force_n + ft.damping_n) * v_t * dt;
        const double elastic_increment = ft.shear_displacement_m - prev.shear_displacement_m;
        r.slip_increment_j -= 0.5 * (prev.shear_spring_force_n + ft.spring_n) * (v_t * dt - elastic_increment);
        ContactHistory& h = r.new_history[slot];
        h.shear_displacement_m = ft.shear_displacement_m;
        h.normal_damping_force_n = fn.damping_n;
        h.shear_damping_force_n = ft.damping_n;
        h.shear_spring_force_n = ft.spring_n;
      } else {
        r.shear_rate_m_s[slot] = ft.shear_rate_m_s;
        r.damping_power_w -= fn.damping_n * v_n + ft.damping_n * v_t;
        if (ft.sliding) r.slip_power_w -= ft.total_n * v_t;
      }
      if (request.record_contacts) {
        ContactRecord rec;
        rec.slot = static_cast<std::uint32_t>(slot);
        rec.point = cp.point;
        rec.normal = n_ab;
        rec.overlap_m = cp.overlap_m;
        rec.normal_force_n = fn.total_n;
        rec.shear_force_n = ft.total_n;
        rec.sliding = ft.sliding;
        r.contacts.push_back(rec);
      }
    }
    k += count;
  }

  // Gravity and external loads on free bodies; external power of loads and of moving fixed bodies.
  for (std::size_t i = 0; i < n; ++i) {
    const Body& body = scene.bodies[i];
    if (body.fixed) {
      // The driver of a prescribed motion supplies minus the contact force on it.
      r.external_power_w -= f[3 * i] * body.prescribed_velocity_m_s.x + f[3 * i + 1] * body.prescribed_velocity_m_s.y +
                            f[3 * i + 2] * body.prescribed_omega_rad_s;
      continue;
    }
    const Vec2 load = request.load_scale * body.external_force_n;
    const double torque = request.load_scale * body.external_torque_n_m;
    f[3 * i] += body.mass_kg * scene.gravity_m_s2.x + load.x;
    f[3 * i + 1] += body.mass_kg * scene.gravity_m_s2.y + load.y;
    f[3 * i + 2] += torque;
    r.external_power_w += load.x * state.velocity[3 * i] + load.y * state.velocity[3 * i + 1] + torque * state.velocity[3 * i + 2];
  }
}

}  // namespace dem2d
