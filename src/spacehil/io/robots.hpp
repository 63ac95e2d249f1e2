#pragma once
// Built-in robots by name, for the CLI and scenario files.
#include <string>
#include <vector>

#include "spacehil/model/model.hpp"

namespace spacehil::io {

// "iiwa14": the paper's Table 1 with Stuerz 2017 dynamics (model/builtin.hpp).
// "iiwa14_urdf": the public lbr_fri_ros2_stack URDF (CAD inertias, KUKA's joint signs).
// Throws ModelError listing the known names for an unknown one.
Arm robot_by_name(const std::string& name);
std::vector<std::string> robot_names();

}  // namespace spacehil::io
