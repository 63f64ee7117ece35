// Placeholder until the ARKODE adapter lands: refuses clearly.
#include "arkode_stepper.hpp"

#include <stdexcept>

namespace dem2d {

std::vector<std::string> arkode_table_names() { return {}; }

void check_arkode_choice(const StepperChoice&) { throw std::invalid_argument("the ARKODE integrator is not built yet"); }

std::unique_ptr<Stepper> make_arkode_stepper(const Scene&, const BodyStateArray&, const StepperChoice&) {
  throw std::invalid_argument("the ARKODE integrator is not built yet");
}

}  // namespace dem2d
