#include "spacehil/io/robots.hpp"

#include "spacehil/io/urdf.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/error.hpp"

namespace spacehil::io {

std::vector<std::string> robot_names() { return {"iiwa14", "iiwa14_urdf"}; }

Arm robot_by_name(const std::string& name) {
  if (name == "iiwa14") return builtin::iiwa14_paper();
  if (name == "iiwa14_urdf") return iiwa14_urdf();
  std::string known;
  for (const auto& n : robot_names()) known += (known.empty() ? "" : ", ") + n;
  throw ModelError("unknown robot '" + name + "' (known: " + known + ")");
}

}  // namespace spacehil::io
