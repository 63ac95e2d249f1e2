#pragma once
// URDF import (Debian's urdfdom): the serial chain between two links of a URDF as a spacehil Arm.
//
// Conversion rules:
// - The chain is the path of joints from `base_link` down to `tip_link`. The arm base frame is
//   `base_link`'s URDF frame, the end-effector frame is `tip_link`'s URDF frame.
// - Revolute and continuous joints become arm joints (continuous: unlimited position). Prismatic,
//   floating, planar and unknown joints on the chain are rejected.
// - Link frame of arm joint i: L_i = (URDF joint frame) * R_align_i, where R_align_i is the
//   smallest rotation taking z onto the unit joint axis (identity for axis +z, Rx(180 deg) for
//   -z). So L_i's z axis is the joint axis and the URDF child link frame is L_i * R_align_i^T.
//   Placements, mass properties and the end-effector frame are expressed in these frames.
// - Fixed joints are merged: every link attached by fixed joints to the child of an arm joint
//   (on the chain or in a side branch) adds its mass properties to that moving body (parallel-
//   axis theorem); fixed joints after the last arm joint go into the end-effector frame, fixed
//   joints before the first one into the first joint's placement. Links fixed to the base are
//   static and not part of the arm (arm.notes says how much mass that is). Side branches that
//   hang off the chain through a moving joint are ignored (noted).
// - Shapes for rendering (Arm::visuals): every link's <visual> geometry (or <collision>, or
//   none, as UrdfShapes says) in the spacehil frame of the body it is merged into: box,
//   cylinder, sphere, mesh (file name kept as written, resolved when rendering). Dynamics
//   (damping/friction) and transmissions are ignored.
// Errors (malformed XML, missing link, no chain, unsupported joint type, non-positive mass,
// non-finite or non-positive-definite inertia, ...) throw spacehil::ModelError naming the
// source, the link or joint, and what is wrong. The result passes validate(arm).
#include <string>
#include <string_view>
#include <vector>

#include "spacehil/model/model.hpp"

namespace spacehil::io {

// Which of a link's geometry elements are drawn (render).
enum class UrdfShapes { Visual, Collision, None };

struct UrdfOptions {
  UrdfShapes shapes = UrdfShapes::Visual;
  // Raise inertia tensors that break the triangle inequality A + B >= C minimally
  // (make_inertia_physical) instead of rejecting them; each change is recorded in arm.notes.
  bool make_inertia_physical = false;
};

Arm arm_from_urdf_string(const std::string& xml, const std::string& base_link,
                         const std::string& tip_link, const std::string& source_name = "<string>",
                         const UrdfOptions& options = {});
Arm arm_from_urdf_file(const std::string& path, const std::string& base_link,
                       const std::string& tip_link, const UrdfOptions& options = {});

// A whole free-floating system from a URDF whose root link is the spacecraft (SPART's
// convention):
// - The spacecraft is the root link with every link fixed to it; its inertial gives the
//   satellite's mass and inertia. Pi_sat has its origin at that body's CoM and the root link's
//   axes; the arm base frame is the root link frame (r_q = -CoM in the root frame).
// - Every revolute, continuous or prismatic joint below it is a joint of the tree (links stored
//   depth first, children in the order their
//   joints appear in the file); fixed joints merge their child links into the
//   moving body above them (parallel-axis theorem) and keep the links' frames as named frames
//   (Arm::frames). Axis conventions as for the serial chain above.
// - End effectors: the links named (any link below a moving joint, merged ones too), in that
//   order; none named: every leaf link below a moving joint, in link order.
// - Joint limits, velocity and effort limits from <limit> (required for revolute and prismatic).
// Errors name the source and the link or joint (missing inertial, unknown joint type, an end
// effector that names no link or sits on the spacecraft, more than kMaxJoints joints, limits
// inverted, a loop in the tree as urdfdom reports it).
struct UrdfTreeOptions {
  std::vector<std::string> end_effectors;
  UrdfShapes shapes = UrdfShapes::Visual;
  bool make_inertia_physical = false;
};
struct UrdfSystem {
  Satellite satellite;
  Arm arm;
};
UrdfSystem system_from_urdf_string(const std::string& xml,
                                   const std::string& source_name = "<string>",
                                   const UrdfTreeOptions& options = {});
UrdfSystem system_from_urdf_file(const std::string& path, const UrdfTreeOptions& options = {});

// Built-in second parameter set of the KUKA LBR iiwa 14 R820: the URDF of lbr-stack/
// lbr_fri_ros2_stack (lbr_description/urdf/iiwa14/iiwa14.urdf, Apache-2.0), embedded verbatim.
// CAD inertias; joint angles follow KUKA's controller readings (controller_joint_sign all +1),
// which differ from the paper's Table 1 in the sign of joints 2, 4 and 6; the flange frame
// `link_ee` is the DH flange frame rotated 180 deg about z.
inline constexpr const char* kIiwa14UrdfBaseLink = "link_0";
inline constexpr const char* kIiwa14UrdfTipLink = "link_ee";
std::string_view iiwa14_urdf_text();
Arm iiwa14_urdf();

}  // namespace spacehil::io
