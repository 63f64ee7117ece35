// Locating the events of the ARKODE adapter (arkode_stepper.hpp). After an accepted step [t0, t1], some
// switches of the contact branches (contact_branch.hpp) that held at t0 (margin m_j(t0) > 0) may have
// crossed by t1 (m_j(t1) <= 0). The step is cut at the first crossing: the earliest zero of
//
//   g(t) = min_j m_j(t) / m_j(t0),     g(t0) = 1,  g(t1) <= 0,
//
// over the candidates j, each margin scaled by its value at t0 so that switches of different units
// compare. It is found by regula falsi with the Illinois modification (M. Dowell and P. Jarratt 1971,
// "A modified regula falsi method for computing the root of an equation", BIT 11:168-174; the method of
// ARKODE's own root finding) on the adapter's g(t), which evaluates the candidates' margins on ARKODE's
// dense output, safeguarded by bisection: unless the bracket has halved over the last four trials, the
// next one bisects it (as Brent's method does; R. P. Brent 1973, "Algorithms for Minimization without
// Derivatives", ch. 4), so the search reaches tol whatever the scale of g on either side of the root.
// Like ARKODE's, it finds a root where g changes sign between the step's ends: a switch that crosses and
// recrosses within one step is not seen.
//
// The search returns the bracket's upper end, where g <= 0: there the crossed switches' margins are <= 0,
// so the branch decision (decide_branch) flips exactly those, and it is within tol of the root.
#pragma once

#include <functional>

namespace dem2d {

struct EventSearch {
  double t_s = 0.0;     // the first crossing's bracket, upper end (g <= 0 there)
  int evaluations = 0;  // of g inside (t0, t1)
};

// g1 = g(t1) <= 0; g_at(t) evaluates g for t0 < t < t1; tol > 0 the bracket width to reach (s).
EventSearch first_crossing(double t0, double t1, double g1, const std::function<double(double)>& g_at,
                           double tol);

}  // namespace dem2d
