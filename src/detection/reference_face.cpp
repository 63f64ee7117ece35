// The reference face of a manifold pair, searched or reused (see reference_face.hpp).
#include "detection/reference_face.hpp"

#include <algorithm>
#include <limits>

#include "detection/separating_axes_lanes.hpp"

namespace dem2d {

bool reference_face(const ConvexCore& a, const ConvexCore& b, double reach_m, FaceChoice* choice, bool& flip,
                    AxisSeparation& best) {
  // The same separations with the edges in vector lanes where the cores fit them (separating_axes_lanes.hpp).
  static const bool lanes_supported = axis_lanes_supported();
  const bool lanes = fits_axis_lanes(a) && fits_axis_lanes(b) && lanes_supported;
  const bool remember = choice != nullptr && lanes;
  if (choice) choice->searched = false;
  if (remember && choice->reuse && choice->apart) {
    // An edge that separated the cores by more than the reach still does, and faces the other core: the
    // search would stop on one of those edges (this one or an earlier one).
    if (remembered_apart(*choice, a, b, reach_m)) return false;
  } else if (remember && choice->reuse) {
    const ConvexCore& ref = choice->b_face ? b : a;
    const ConvexCore& inc = choice->b_face ? a : b;
    // Facing the other core's centre, as the search's own test reads it.
    if (dot(ref.normals[choice->edge], inc.centre - ref.centre) > 0.0) {
      flip = choice->b_face;
      best = edge_separation_lanes(ref, inc, choice->edge);
      return !(best.separation_m > reach_m);
    }
  }
  const double none = -std::numeric_limits<double>::infinity();
  double others_a = none, others_b = none;
  // A stop: the edge that separates the cores by more than reach_m, remembered with its excess.
  const auto stopped = [&](const AxisSeparation& s, bool b_face) {
    if (!remember) return false;
    choice->searched = true;
    choice->apart = true;
    choice->b_face = b_face;
    choice->edge = s.edge;
    choice->margin_m = s.separation_m - reach_m;
    return false;
  };
  const AxisSeparation sa = lanes ? max_separation_lanes(a, b, reach_m, remember ? &others_a : nullptr)
                                  : max_separation(a, b, reach_m);
  if (sa.separation_m > reach_m) return stopped(sa, false);
  const AxisSeparation sb = lanes ? max_separation_lanes(b, a, reach_m, remember ? &others_b : nullptr)
                                  : max_separation(b, a, reach_m);
  if (sb.separation_m > reach_m) return stopped(sb, true);
  flip = sb.separation_m > sa.separation_m;
  best = flip ? sb : sa;
  if (remember) {
    // Every other edge: the chosen core's others, and the other core's choice and its others.
    const double runner_up = flip ? std::max({others_b, sa.separation_m, others_a})
                                  : std::max({others_a, sb.separation_m, others_b});
    choice->searched = true;
    choice->apart = false;
    choice->b_face = flip;
    choice->edge = best.edge;
    choice->margin_m = best.separation_m - runner_up;
  }
  return true;
}

}  // namespace dem2d
