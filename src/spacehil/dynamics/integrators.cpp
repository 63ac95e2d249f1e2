#include "spacehil/dynamics/integrators.hpp"

#include <cctype>
#include <string>

namespace spacehil {

const char* to_string(IntegratorStatus status) {
  switch (status) {
    case IntegratorStatus::Ok: return "ok";
    case IntegratorStatus::InvalidArgument: return "invalid argument";
    case IntegratorStatus::NonFinite: return "non-finite derivative or state";
    case IntegratorStatus::StepUnderflow: return "step size underflow";
    case IntegratorStatus::MaxStepsExceeded: return "maximum number of steps exceeded";
  }
  return "unknown";
}

const char* to_string(FixedStepMethod method) {
  switch (method) {
    case FixedStepMethod::Bs3: return "ode3";
    case FixedStepMethod::Rk4: return "rk4";
  }
  return "unknown";
}

std::optional<FixedStepMethod> parse_fixed_step_method(std::string_view name) {
  std::string s;
  s.reserve(name.size());
  for (const char ch : name) s.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(ch))));
  if (s == "ode3" || s == "bs3" || s == "bogacki-shampine" || s == "bogacki_shampine") {
    return FixedStepMethod::Bs3;
  }
  if (s == "ode4" || s == "rk4") return FixedStepMethod::Rk4;
  return std::nullopt;
}

}  // namespace spacehil
