#include "arkode_events.hpp"

#include <algorithm>
#include <cmath>

namespace dem2d {

EventSearch first_crossing(double t0, double t1, double g1, const std::function<double(double)>& g_at,
                           double tol) {
  EventSearch out;
  double lo = t0, hi = t1, g_lo = 1.0, g_hi = g1;
  int side = 0;  // which end the last two updates kept (Illinois: halve its value when it repeats)
  // The safeguard: unless the bracket has halved over the last kSafeguardIterations trials, the next
  // trial bisects it, so the bracket halves at least every kSafeguardIterations + 1 trials whatever the
  // values of g. Regula falsi alone crawls when g is far steeper on one side of the root than the
  // bracket's ends say: a margin scaled by a tiny m(t0) (an onset located at delta = 0 and found again
  // at the start of the next step) gives |g(t1)| of 1e294, and each trial then moved the bracket's lower
  // end by 0.5 tol only, so 200 trials ended far from the root.
  constexpr int kSafeguardIterations = 4;
  double width_then = hi - lo;
  int since = 0;
  // Regula falsi reaches tol from a step in about 10 trials for smooth margins. The cap is a guard only:
  // with a halving every kSafeguardIterations + 1 trials at worst, 1000 trials halve the bracket 200
  // times, more than a double step can be halved (a step of 1e-3 s reaches a tol of 1e-18 s in 50).
  for (int iteration = 0; iteration < 1000 && hi - lo > tol; ++iteration) {
    bool bisect = false;
    if (since == kSafeguardIterations) {
      bisect = hi - lo > 0.5 * width_then;
      width_then = hi - lo;
      since = 0;
    }
    ++since;
    double t = !bisect && g_lo - g_hi > 0.0 ? hi - g_hi * (hi - lo) / (g_hi - g_lo) : 0.5 * (lo + hi);
    // Keep the trial inside the bracket and off its ends by a fraction of tol, so that it always shrinks.
    t = std::clamp(t, lo + 0.5 * tol, hi - 0.5 * tol);
    if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
    const double g = g_at(t);
    ++out.evaluations;
    if (g > 0.0) {
      lo = t;
      g_lo = g;
      if (side == -1) g_hi *= 0.5;
      side = -1;
    } else {
      hi = t;
      g_hi = g;
      if (side == 1) g_lo *= 0.5;
      side = 1;
    }
  }
  out.t_s = hi;
  return out;
}

}  // namespace dem2d
