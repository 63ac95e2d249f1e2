#include "spacehil/io/robots.hpp"

#include "spacehil/model/builtin.hpp"
#include "spacehil/model/error.hpp"

namespace spacehil::io {

std::vector<std::string> robot_names() { return {"iiwa14"}; }

Arm robot_by_name(const std::string& name) {
  if (name == "iiwa14") return builtin::iiwa14_paper();
  std::string known;
  for (const auto& n : robot_names()) known += (known.empty() ? "" : ", ") + n;
  throw ModelError("unknown robot '" + name + "' (known: " + known + ")");
}

}  // namespace spacehil::io
