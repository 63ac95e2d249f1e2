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

enum class JointType {
  Revolute,   // theta_i is an angle about z of L_i (rad)
  Prismatic,  // theta_i is a displacement along z of L_i (m)
};

// One joint and the body it moves. The link frame L_i is the joint frame after the motion: its
// z axis is the joint axis and its origin lies on it. At theta_i = 0 it sits at
// (R_parent_link, p_parent_link) in the parent link's frame (the arm base frame when
// parent = -1); in general T_parent_i = [R_parent_link, p_parent_link] * Rz(theta_i)
// (revolute) or * Tz(theta_i) (prismatic).
struct Link {
  std::string name;        // link (body) name
  std::string joint_name;  // joint name
  JointType type = JointType::Revolute;
  // Index of the parent link, lower than this link's (links are stored parents first, so one
  // forward sweep visits every parent before its children); -1: the arm base frame.
  int parent = -1;
  Matrix3d R_parent_link = Matrix3d::Identity();
  Vector3d p_parent_link = Vector3d::Zero();
  RigidBodyInertia inertia;  // expressed in the link frame L_i
  JointLimits limits;
};

// An end effector (flange, tool or grasp frame), rigidly fixed to one link.
struct EndEffector {
  std::string name;
  int link = -1;  // index of the link that carries it
  Matrix3d R_link_ee = Matrix3d::Identity();
  Vector3d p_link_ee = Vector3d::Zero();
};

// A frame kept by name on a link (URDF fixed-joint children merged into their parent).
struct NamedFrame {
  std::string name;
  int link = -1;  // -1: the arm base frame
  Matrix3d R_link_frame = Matrix3d::Identity();
  Vector3d p_link_frame = Vector3d::Zero();
};

// A shape drawn for a body (URDF <visual> or <collision> geometry; render only: no mass, no
// contact, not used by the algorithms). Sizes are MJCF's: box half extents, cylinder and
// capsule (radius, half length), sphere (radius), ellipsoid (three radii).
enum class ShapeType { Box, Cylinder, Sphere, Mesh, Capsule, Ellipsoid };
struct Visual {
  std::string source_link;  // the file's link it belongs to (named in messages)
  int link = -1;            // index of the link that carries it; -1: the arm base frame
  ShapeType type = ShapeType::Box;
  Vector3d size = Vector3d::Zero();
  Matrix3d R_link_visual = Matrix3d::Identity();
  Vector3d p_link_visual = Vector3d::Zero();
  std::string mesh;  // Mesh: the file name as written (relative, absolute, file:// or package://)
  Vector3d mesh_scale = Vector3d::Ones();
  // Mesh given by its triangles instead of a file (an MJCF file's mesh as MuJoCo compiled it):
  // x, y, z per vertex and three vertex indices per face, in the shape's frame.
  std::vector<float> mesh_vertices;
  std::vector<int> mesh_faces;
  Eigen::Vector4d rgba{-1.0, 0.0, 0.0, 0.0};  // rgba[0] < 0: no colour given
};

// The jointed bodies on the arm base frame: one serial arm, or a kinematic tree (several arms,
// jointed appendages), one joint per body.
struct Arm {
  std::string name;
  int n = 0;  // number of joints (= bodies), 1..kMaxJoints
  std::array<Link, kMaxJoints> links{};
  int n_ee = 1;  // number of end effectors, 1..kMaxEndEffectors
  std::array<EndEffector, kMaxEndEffectors> end_effectors{};
  std::vector<NamedFrame> frames;  // not used by the algorithms
  // Shapes to draw (render); empty: capsules along the links. Mesh names resolve against
  // visual_dir (the file's folder). visuals_optional: draw capsules instead when a mesh is
  // missing (the built-in robots' shipped meshes); otherwise a missing mesh is an error.
  // base_visuals_are_satellite: the shapes on the arm base frame are the spacecraft's own (a
  // URDF whose root is the spacecraft), drawn instead of the satellite's inertia box.
  std::vector<Visual> visuals;
  std::string visual_dir;
  bool visuals_optional = false;
  bool base_visuals_are_satellite = false;
  // Map from model joint angles to the robot controller's joint readings, a signed permutation:
  // controller axis k (A1..An) reads model joint controller_joint_order[k], with the sign of that
  // model joint, theta_controller[k] = s[o[k]] * theta_model[o[k]] (model_to_controller below).
  // The sign is indexed by MODEL joint (KUKA iiwa vs the paper's DH: joints 2, 4, 6 flip);
  // entries +1 or -1. The order is a permutation of 0..n-1, identity unless a file arm's
  // scenario gives robot.controller_joint_order.
  std::array<double, kMaxJoints> controller_joint_sign = all_ones();
  std::array<int, kMaxJoints> controller_joint_order = identity_order();
  // Where the parameters came from and what was changed on loading (shown by `spacehil model`).
  std::vector<std::string> notes;

  bool is_serial() const {
    for (int i = 0; i < n; ++i)
      if (links[i].parent != i - 1) return false;
    return true;
  }
  // Whether link a is link b or one of its ancestors (joint a moves body b).
  bool supports(int a, int b) const {
    while (b > a) b = links[b].parent;
    return b == a;
  }
  static constexpr std::array<double, kMaxJoints> all_ones() {
    std::array<double, kMaxJoints> s{};
    for (double& x : s) x = 1.0;
    return s;
  }
  static constexpr std::array<int, kMaxJoints> identity_order() {
    std::array<int, kMaxJoints> o{};
    for (int i = 0; i < kMaxJoints; ++i) o[static_cast<std::size_t>(i)] = i;
    return o;
  }
  bool controller_order_is_identity() const {
    for (int k = 0; k < n; ++k)
      if (controller_joint_order[static_cast<std::size_t>(k)] != k) return false;
    return true;
  }
};

// The controller's wire <-> the model through Arm::controller_joint_sign and _order, for the
// arm's n joints (any indexable: VectorJ, std::array, a C array). Allocation-free; the map is
// its own inverse only when the order is the identity, hence the two directions.
template <class Model, class Controller>
void model_to_controller(const Arm& arm, const Model& model, Controller&& controller) {
  for (int k = 0; k < arm.n; ++k) {
    const int j = arm.controller_joint_order[static_cast<std::size_t>(k)];
    controller[k] = arm.controller_joint_sign[static_cast<std::size_t>(j)] * model[j];
  }
}
template <class Controller, class Model>
void controller_to_model(const Arm& arm, const Controller& controller, Model&& model) {
  for (int k = 0; k < arm.n; ++k) {
    const int j = arm.controller_joint_order[static_cast<std::size_t>(k)];
    model[j] = arm.controller_joint_sign[static_cast<std::size_t>(j)] * controller[k];
  }
}

// Makes links 0..n-1 a chain (parent = i - 1) with one end effector on the last link at
// (R_last_ee, p_last_ee): the shape every serial loader builds.
void make_serial(Arm& arm, const Matrix3d& R_last_ee, const Vector3d& p_last_ee,
                 const std::string& ee_name = "ee");

// What one physical robot plays of a tree: the chain of joints that move end effector `ee` (its
// link and every ancestor, root first) as a serial arm whose one end effector is that one, with
// the chain links' own bodies (side branches are not on that robot). joints[i] is the index in
// `arm` of the chain's joint i. The controller map is the tree's restricted to the chain: its
// robot's axes are the tree's controller axes that read chain joints, in their order, re-indexed.
// Throws ModelError for an end effector the arm does not have.
Arm arm_of_end_effector(const Arm& arm, int ee, std::vector<int>& joints);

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
