#pragma once
// MJCF (MuJoCo XML) export of our models, for the MuJoCo cross-check and for MuJoCo-based
// simulation and rendering. The generated model carries exactly our mass properties (no
// balancing, bounding or geometry-derived inertia), so both engines compute with the same
// numbers; every number is written with 17 significant digits.
//
// Layout of the generated model (what spacehil::mujoco::MujocoModel relies on):
//   floating (SystemModel):
//     worldbody
//       body <satellite>  free joint; body frame = Pi_sat, origin at the satellite CoM;
//                         inertial pos 0, I_com_sat (as principal quat + diaginertia)
//         body <arm base> pos r_q_sat, quat(R_sat_base); no joint, no mass
//           body <link 1> pos/quat = (p_parent_link, R_parent_link); hinge (revolute) or
//                         slide (prismatic) joint, axis 0 0 1 at the body origin; inertial pos
//                         com_F, I_com_F (principal axes)
//             body <link 2> ... (nested as the tree is, children in link order, so MuJoCo's
//                         joint order is ours: our links are stored depth first)
//               site <ee> at (p_link_ee, R_link_ee) of end effector 0 in its link; the other
//                         end effectors' sites carry their (sanitised) names
//     qpos = [r_s_ine; quat(R_ine_sat) (w,x,y,z); theta_m], qvel = [v_s; R_ine_sat^T omega_s;
//     dtheta_m] (MuJoCo's free-joint convention, see mujoco_model.hpp).
//                 body <payload> (MjcfOptions::payload_ee only) at the site's frame, no joint
//     body <capture_target> (MjcfOptions::target_half_extents only) mocap, child of the world
//   fixed base (FixedBaseModel): the same without the satellite; the arm-base body sits in the
//     world at (r_base_ine, R_ine_base); qpos = theta_m, qvel = dtheta_m.
// Contacts are disabled, joints carry no damping, armature, friction or stiffness, and joint
// limits are off unless asked for (they would add constraint forces at the range ends).
#include <string>
#include <vector>

#include "spacehil/io/mesh_file.hpp"
#include "spacehil/model/model.hpp"
#include "spacehil/scenario/testbed_options.hpp"

namespace spacehil::mujoco {

inline constexpr const char* kWristToolBody = "wrist_tool";
inline constexpr const char* kWristSite = "wrist_ft";
inline constexpr const char* kWristForceSensor = "wrist_force";
inline constexpr const char* kWristTorqueSensor = "wrist_torque";

struct MjcfOptions {
  double timestep = 0.001;              // s, <option timestep>
  std::string integrator = "RK4";      // Euler | RK4 | implicit
  bool joint_limits = false;           // write finite position limits as joint ranges
  bool motors = true;                  // one motor actuator (gear 1) per joint
  bool motor_torque_limits = false;    // ctrlrange = +-torque_max where finite
  bool visual_geoms = true;            // massless, collision-free geoms for rendering
  // With visual_geoms: draw the arm's own shapes (Arm::visuals: boxes, cylinders, spheres,
  // STL/OBJ meshes read by MuJoCo) where it has them, capsules elsewhere. Off by default: the
  // test-bed and cross-check models need no mesh files.
  bool file_shapes = false;
  // With file_shapes: the reader of COLLADA (.dae) meshes, which MuJoCo cannot read; their
  // triangles go into the MJCF as inline <mesh vertex face> assets (the URDF's <mesh scale>
  // applied). Null: a .dae mesh is an error. Rendering sets io::read_collada_mesh, so that only
  // it links assimp.
  io::TriangleMesh (*read_collada)(const std::string& path) = nullptr;
  // Inertia tensors as `fullinertia` (MuJoCo diagonalises them, to only ~1e-8 relative in
  // 2.2.2) instead of the default: principal frame `quat` + `diaginertia` computed here to
  // machine precision, so MuJoCo's compiled tensors equal ours to ~1e-16.
  bool full_inertia = false;
  std::string model_name;              // empty: the arm's name
  // A capture's target (docs/capture.md): all > 0 adds a mocap body kTargetBody under the world
  // with a box of these half extents (no mass, no contact: a kinematic body placed through
  // mjData::mocap_pos / mocap_quat, which the physics does not see).
  Vector3d target_half_extents = Vector3d::Zero();
  // A payload welded to end effector `payload_ee` (>= 0): a jointless body at the end
  // effector's frame carrying `payload` (inertia in the end-effector frame, Data::payload's
  // convention). MuJoCo merges it into the link's composite body by its own rules, an
  // independent check of our parallel-axis merge (a grasped target, docs/capture.md).
  int payload_ee = -1;
  RigidBodyInertia payload;
  // A contact mock-up (scenario/testbed_options.hpp): geom "mockup" (a box) in the arm-base body
  // at its pose in the base frame (moving: in the mocap body kMockupBody, under the world), geom "tip" (a sphere) at end effector 0; the only colliding
  // pair. Their contacts are detected within kMockupMargin and never active in MuJoCo's solver
  // (gap > margin): mujoco/contact.hpp applies the force.
  ContactMockup mockup;
  // A moving mock-up as a free body (a free joint, ContactMockup::mass and inertia_principal
  // about the box centre along its axes) instead of a mocap body: the pure reference of a
  // reactive target, where the contact acts on it. Its qpos/qvel follow the arm's.
  bool mockup_free_body = false;
  // A wrist force/torque sensor (TestbedOptions::wrist_sensor): end effector 0 gets a jointless,
  // massless body kWristToolBody at its frame holding site kWristSite and the mock-up's tip, and
  // MuJoCo sensors force kWristForceSensor / torque kWristTorqueSensor on that site: what the
  // flange and the tool exert on each other, in the end-effector frame. Massless, so that the
  // arm's dynamics stay the same; a force on the tool reaches the sensor only through
  // mjData::xfrc_applied or MuJoCo's own contacts (not qfrc_applied, which acts on the joints).
  bool wrist_sensor = false;
};
inline constexpr double kMockupMargin = 0.02;  // m

// The mocap body of MjcfOptions::target_half_extents.
inline constexpr const char* kTargetBody = "capture_target";
// The mocap body of a moving mock-up (ContactMockup::moving): the geom "mockup" sits at its
// origin, and whoever moves it sets mjData::mocap_pos / mocap_quat (the mock-up's centre, axes).
inline constexpr const char* kMockupBody = "mockup_body";

// Names of the generated elements (sanitised model names; see sanitize_mjcf_name).
struct MjcfNames {
  std::string satellite_body;  // empty for the fixed-base model
  std::string free_joint;      // empty for the fixed-base model
  std::string base_body;
  std::string ee_site;                // end effector 0: always "ee"
  std::vector<std::string> ee_sites;  // every end effector
  std::vector<std::string> link_bodies;
  std::vector<std::string> joints;
  std::vector<std::string> motors;  // empty without motors
};

// Names generated for a model (the same function mjcf_from_model uses).
MjcfNames mjcf_names(const SystemModel& model);
MjcfNames mjcf_names(const FixedBaseModel& model);

// MJCF text of the free-floating system (gravity = model.gravity_ine).
std::string mjcf_from_model(const SystemModel& model, const MjcfOptions& options = {});
// MJCF text of the fixed-base arm (base at R_ine_base / r_base_ine, gravity = gravity_ine).
std::string mjcf_from_model(const FixedBaseModel& model, const MjcfOptions& options = {});

// The file a mesh name of Arm::visuals denotes, relative to `dir` (the URDF's folder):
// absolute and file:// names as they are, relative names under dir, package://PKG/REST as
// D/PKG/REST for D = dir or one of its ancestors, then each folder of $ROS_PACKAGE_PATH.
// Returns the first that exists; empty if none does (`tried` lists the candidates).
std::string resolve_mesh_file(const std::string& name, const std::string& dir,
                              std::vector<std::string>* tried = nullptr);

// Keeps [A-Za-z0-9_.-], replaces every other character by '_'; an empty result becomes
// `fallback`.
std::string sanitize_mjcf_name(const std::string& name, const std::string& fallback);

}  // namespace spacehil::mujoco
