#pragma once
// Constant description of the satellite-manipulator system (Pinocchio's "Model"): built once,
// validated once, never changed inside the loop. Per-call work goes to spacehil::Data.
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "spacehil/model/types.hpp"

namespace spacehil {

// Mass properties of one rigid body, expressed in a frame F: com_F is the centre of mass in F,
// I_com_F the inertia tensor about the centre of mass with axes parallel to F.
struct RigidBodyInertia {
  double mass = 0.0;
  Vector3d com_F = Vector3d::Zero();
  Matrix3d I_com_F = Matrix3d::Zero();
};

struct JointLimits {
  double position_min = -std::numeric_limits<double>::infinity();  // rad
  double position_max = std::numeric_limits<double>::infinity();   // rad
  double velocity_max = std::numeric_limits<double>::infinity();   // rad/s, symmetric
  double torque_max = std::numeric_limits<double>::infinity();     // N m, symmetric
};

// One revolute joint and the link it moves. The link frame L_i is the joint frame after the
// rotation: its z axis is the joint axis and its origin lies on it. At theta_i = 0 it sits at
// (R_parent_link, p_parent_link) in the parent link's frame (the arm base frame for i = 0);
// in general T_parent_i = [R_parent_link, p_parent_link] * Rz(theta_i).
struct Link {
  std::string name;        // link (body) name
  std::string joint_name;  // joint name
  Matrix3d R_parent_link = Matrix3d::Identity();
  Vector3d p_parent_link = Vector3d::Zero();
  RigidBodyInertia inertia;  // expressed in the link frame L_i
  JointLimits limits;
};

// Serial revolute chain fixed to an arm base frame.
struct Arm {
  std::string name;
  int n = 0;  // number of joints, 1..kMaxJoints
  std::array<Link, kMaxJoints> links{};
  // End-effector (flange or tool) frame in the last link's frame.
  Matrix3d R_last_ee = Matrix3d::Identity();
  Vector3d p_last_ee = Vector3d::Zero();
  // Map from model joint angles to the robot controller's joint readings:
  // theta_controller = controller_joint_sign .* theta_model (KUKA iiwa vs the paper's DH: joints
  // 2, 4, 6 flip). Entries are +1 or -1.
  std::array<double, kMaxJoints> controller_joint_sign{1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
  // Where the parameters came from and what was changed on loading (shown by `spacehil model`).
  std::vector<std::string> notes;
};

// The satellite (base) body. Its body frame Pi_sat has its origin at the satellite CoM.
struct Satellite {
  double mass = 0.0;
  Matrix3d I_com_sat = Matrix3d::Zero();  // about the CoM, axes of Pi_sat
  // Arm mounting: arm base frame origin in Pi_sat (r_q of eq. 12) and its rotation.
  Vector3d r_q_sat = Vector3d::Zero();
  Matrix3d R_sat_base = Matrix3d::Identity();
};

// The free-floating system (satellite + arm) of section 2.
struct SystemModel {
  Satellite satellite;
  Arm arm;
  // Gravity in the inertial frame; zero in orbit (section 2.1).
  Vector3d gravity_ine = Vector3d::Zero();
  int nv() const { return 6 + arm.n; }
};

// The fixed-base arm on the ground (the test-bed robot): its base frame is fixed in the
// inertial (world) frame and gravity acts.
struct FixedBaseModel {
  Arm arm;
  Matrix3d R_ine_base = Matrix3d::Identity();
  Vector3d r_base_ine = Vector3d::Zero();
  Vector3d gravity_ine{0.0, 0.0, -9.80665};
};

// ---- Validation (throws ModelError naming what is wrong) ----
void validate(const RigidBodyInertia& body, const std::string& what);
void validate(const Arm& arm);
void validate(const Satellite& satellite);
void validate(const SystemModel& model);
void validate(const FixedBaseModel& model);

// Principal moments of I (ascending) and whether they satisfy the triangle inequality
// A + B >= C (with a relative tolerance) that every physical body satisfies.
Vector3d principal_moments(const Matrix3d& I);
bool satisfies_triangle_inequality(const Matrix3d& I, double rel_tol = 0.0);

// Smallest change that makes I physical: principal moments below the triangle bound are raised
// (the two smaller ones equally) until A + B = C * (1 + margin). Returns the change
// I_new - I (zero if none was needed).
Matrix3d make_inertia_physical(Matrix3d& I, double margin = 1e-6);

}  // namespace spacehil
