#pragma once
// Scenario files (YAML). Every key is optional; a missing key takes the value of the paper's
// experiment (scenario/scenario.hpp, paper_scenario_default()). The whole file is validated before
// anything moves; the first problem found throws ScenarioError naming the file, the line, the key
// path (e.g. `controller.K_v[2]`) and what is wrong.
//
// Schema (SI units and radians, degrees only in keys ending in _deg / _deg_s):
//
//   name: string                       description: string
//   robot: iiwa14 | iiwa14_urdf        (a built-in robot, io::robot_names())
//   | robot:                           (an arm from a URDF file)
//       urdf: PATH                     (relative to the scenario file's folder, or absolute)
//       | urdf_text: string            (the URDF document itself; what scenario_to_yaml writes)
//       base_link: name    tip_link: name    (the chain; io/urdf.hpp's rules)
//       name: string                   (the robot's label; default: the URDF's robot name)
//       make_inertia_physical: bool    (false; URDF and MJCF robots: raise a tensor that breaks
//                                       A + B >= C minimally, noted, instead of refusing it)
//       controller_joint_sign: [n] of +1 | -1   (Arm::controller_joint_sign, per MODEL joint;
//                                       default all +1)
//       controller_joint_order: [n] of joint name | 1-based joint number   (the model joint
//                                       each controller axis A1..An reads, Arm::
//                                       controller_joint_order; a permutation; default identity)
//       render_shapes: visual | collision | capsules   (visual; what `spacehil render` draws:
//                                       the links' <visual> or <collision> geometry, or none)
//       mesh_dir: PATH                 (urdf_text only: the folder mesh names resolve against;
//                                       scenario_to_yaml writes the URDF file's folder)
//   | robot:                           (MJCF read by MuJoCo's parser, io/mjcf_import.hpp)
//       mjcf: PATH | mjcf_text: string (as for urdf; MuJoCo resolves the file's includes and
//                                       meshes relative to it)
//       root_is_spacecraft: bool (false: the tree hangs from the world frame, mounted on the
//                          scenario's satellite; true: the top-level body is the spacecraft)
//       end_effectors: [site or body names] (default: every leaf body below a joint)
//       render_shapes: visual | capsules   (visual: `spacehil render` draws the file's geoms)
//       name, controller_joint_sign, controller_joint_order: as above
//   | robot:                           (an arm from a DH table, model/dh.hpp)
//       dh:
//         convention: standard | modified           (required)
//         inertia_frame: dh_link | joint             (required; the frame com_m and
//                                                    inertia_kgm2 are in, InertiaFrame)
//         rows:                        (one mapping per joint, 1..kMaxJoints)
//           - a_m, d_m: number    alpha_deg | alpha_rad: number   (required)
//             theta_offset_deg | theta_offset_rad (0)
//             mass_kg: > 0    com_m: [3]    (required)
//             inertia_kgm2: [Ixx, Iyy, Izz] | [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] | 3x3   (required;
//                           about the CoM, tensor entries, physical)
//             position_limits_deg | position_limits_rad: [lower, upper], lower < upper
//             velocity_limit_deg_s | velocity_limit_rad_s: > 0    torque_limit_Nm: > 0
//                           (limits not given: unlimited)
//         flange_to_ee: {p_m: [3], rotation_deg | rotation_rad: [3] (ZYX) | rotation_matrix}
//       name: string (default dh_arm)    controller_joint_sign, _order: as above
//   hardware_arm: end-effector name    (the robot, test-bed or FRI, moves only the joints that
//                                       move this end effector, as one serial arm; every other
//                                       joint follows its command exactly; default: all joints)
//   satellite:
//     mass_kg: > 0
//     inertia_kgm2: [Ixx, Iyy, Izz] | 3x3   (about the CoM, satellite axes; physical)
//     r_q_m: [3]                            (arm base origin in the satellite frame, eq. 12)
//     mount_rotation_deg | mount_rotation_rad: [psi_z, theta_y, phi_x]  (ZYX, R_sat_base)
//     | mount_axis_angle: {axis: [3], angle_deg | angle_rad}  | mount_rotation_matrix: 3x3
//   initial:
//     theta_deg | theta_rad: [n]           (model joint convention; inside the joint limits)
//     r_s_m: [3]                           (satellite CoM in the inertial frame)
//     Theta_s_deg | Theta_s_rad: [3] (ZYX) | R_s_matrix: 3x3    (satellite attitude)
//   desired:
//     r_ee_m: [3]                          (inertial; must lie within the arm's reach)
//     Theta_ee_deg | Theta_ee_rad: [3] (ZYX) | R_ee_matrix: 3x3
//   controller:
//     K_v, K_omega, K_i_v, K_i_omega, K_d_v, K_d_omega: number | [3], >= 0
//     orientation_error: euler_zyx | rotation_matrix
//     pseudo_inverse: exact | damped
//     dls_epsilon: > 0     dls_lambda_max: >= 0     velocity_limit_fraction: (0, 1]
//     joint_limit_margin_deg | joint_limit_margin_rad: >= 0    integral_limit: > 0
//   plant: {derivative_cutoff_hz: >= 0 (0 = off, < Nyquist), integration_substeps: int >= 1}
//   testbed:
//     kind: ideal | mujoco    physics_step_s: > 0 (<= control_period_s for mujoco)
//     servo_stiffness: > 0    servo_damping_ratio: > 0
//     torque_limits, velocity_limits, friction: bool
//     encoder_noise_std_deg | _rad, encoder_resolution_deg | _rad: >= 0
//     torque_noise_std_Nm: >= 0    gravity_m_s2: [3]
//     base_rotation_deg | base_rotation_rad: [3] (ZYX, R_world_base) | base_rotation_matrix
//   fri:                               (the KUKA FRI client: `spacehil run --robot fri[:HOST[:PORT]]`)
//     send_period_ms: int 1..1000      receive_multiplier: int >= 1   (the robot application's;
//                                       the loop then runs at send_period_ms * receive_multiplier)
//     client_port: int 1..65535 (30200)
//     receive_timeout_ms | receive_timeout_s: > the send period (default: 5 send periods)
//     connect_timeout_s: > 0    max_step_deg | max_step_rad: > 0 (per answer)
//     joint_limit_margin_deg | joint_limit_margin_rad: >= 0
//   faults:
//     profile: none | paper
//     command_delay_cycles, command_delay_jitter_cycles: int >= 0
//     drop_probability, long_iteration_probability: [0, 1]
//     long_iteration_min_s: > 0   long_iteration_max_s: >= long_iteration_min_s
//   output: {directory: non-empty string, log_every: int >= 1}
//   duration_s: > 0    control_period_s: > 0, <= duration_s    seed: int >= 0
//
// Any key given in two forms (theta_deg and theta_rad, ...) is an error. The MuJoCo test-bed's
// friction exists for the built-in iiwa 14 robots only (its identification; not for file arms). Labels are not taken
// from the paper: a missing `name` is the file's stem (of source_name for strings), a missing
// `description` is empty. The paper's joint angles are in robot "iiwa14"'s convention, so for any
// other robot (a file arm too, whatever its name) initial.theta_* is required. The desired pose
// is checked against the arm's reach from its shoulder at t = 0 (see arm_reach in
// scenario_yaml.cpp).
#include <stdexcept>
#include <string>

#include "spacehil/scenario/scenario.hpp"

namespace spacehil::io {

// One problem in a scenario file. what() = "<source>:<line>:<column>: <key>: <reason>" (line
// and column when known, 1-based).
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(std::string source, int line, int column, std::string key, std::string reason);
  const std::string& source() const { return source_; }
  const std::string& key() const { return key_; }        // e.g. "controller.K_v[2]"
  const std::string& reason() const { return reason_; }
  int line() const { return line_; }                     // 0: unknown

 private:
  std::string source_, key_, reason_;
  int line_ = 0, column_ = 0;
};

// Reads and validates a scenario file; Scenario::source = path.
Scenario load_scenario_file(const std::string& path);
// Same from text; source_name is used in messages and as Scenario::source.
Scenario load_scenario_string(const std::string& yaml, const std::string& source_name);

// The complete scenario as YAML (every key, radians and rotation matrices, shortest round-trip
// numbers): load_scenario_string(scenario_to_yaml(s)) reproduces s exactly, except `source`
// (written as a comment). A built-in arm is written by name, a file arm whole (its URDF text
// under urdf_text, or its DH table in radians), so the text needs none of the scenario's files.
std::string scenario_to_yaml(const Scenario& scenario);

}  // namespace spacehil::io
