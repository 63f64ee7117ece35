// SUNDIALS ARKODE (ERKStep) over the same DEM model. See arkode_stepper.cpp for the ODE layout.
#pragma once

#include <memory>

#include "make_stepper.hpp"
#include "stepper.hpp"

namespace dem2d {

std::unique_ptr<Stepper> make_arkode_stepper(const Scene& scene, const BodyStateArray& initial, const StepperChoice& choice);

}  // namespace dem2d
