#pragma once
// Built-in robots by name, for the CLI and scenario files.
#include <string>
#include <vector>

#include "spacehil/model/model.hpp"

namespace spacehil::io {

// "iiwa14": the paper's Table 1 with Stuerz 2017 dynamics (model/builtin.hpp).
// "iiwa14_urdf": the public lbr_fri_ros2_stack URDF (CAD inertias, KUKA's joint signs).
// Both carry the URDF's collision meshes as their shapes (Arm::visuals, optional: drawn when the
// mesh files are found under builtin_robots_dir(), capsules otherwise); for "iiwa14" they are
// expressed in the DH link frames.
// Throws ModelError listing the known names for an unknown one.
Arm robot_by_name(const std::string& name);
std::vector<std::string> robot_names();

// Where the built-in robots' mesh files are looked for: $SPACEHIL_ROBOTS_DIR if set, else the
// source tree's scenarios/robots (holding lbr_description/meshes/...).
std::string builtin_robots_dir();

// The built-in iiwa's shapes (the URDF's collision meshes, package:// names) moved from the
// URDF arm's link frames into those of `dh_arm` (the same robot in the paper's DH frames and
// joint signs). Frames matched at theta = 0, where both conventions give the same posture.
std::vector<Visual> iiwa14_shapes_in(const Arm& dh_arm);

}  // namespace spacehil::io
