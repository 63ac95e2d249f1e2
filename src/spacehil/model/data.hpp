#pragma once
// Per-call workspace (Pinocchio's "Data"): preallocated once for a model, reused every call.
// Every array has inline storage; no algorithm over it allocates.
#include <Eigen/Cholesky>
#include <array>
#include <cstdint>

#include "spacehil/model/model.hpp"

namespace spacehil {

// Position and attitude of the satellite body frame Pi_sat in the inertial frame Pi_ine.
// r_s_ine is the satellite CoM (eq. 1); R_ine_sat maps Pi_sat coordinates to Pi_ine.
struct SatellitePose {
  Vector3d r_s_ine = Vector3d::Zero();
  Matrix3d R_ine_sat = Matrix3d::Identity();
};

// Frame and Jacobians of one end effector, inertial axes.
struct EndEffectorState {
  Matrix3d R_ine_ee = Matrix3d::Identity();
  Vector3d r_ee_ine = Vector3d::Zero();
  Matrix6d J_s = Matrix6d::Identity();  // satellite Jacobian (eq. 5)
  Matrix6J J_m;                          // manipulator Jacobian (eq. 5)
  Matrix6J J_d;                          // Dynamic Jacobian (eq. 8)
};

// A rigid body carried by an end effector (a tool, a grasped target). Attached and released at
// run time by writing this slot: no allocation, the model stays constant.
struct Payload {
  bool attached = false;
  RigidBodyInertia inertia;  // in the end-effector frame
};

struct Data {
  explicit Data(const SystemModel& model) : Data(model.arm, true) {}
  explicit Data(const FixedBaseModel& model) : Data(model.arm, false) {}
  Data(const Arm& arm, bool floating);
  Data(int n_joints, bool floating);  // a serial arm's workspace, one end effector

  int n = 0;
  int n_ee = 1;
  bool floating = true;
  // Tree structure, copied from the arm so the sweeps need not walk parent chains: bit a of
  // support[b] is set when joint a moves body b (a is b or an ancestor of it); ee_link[k] is the
  // link carrying end effector k.
  std::array<std::uint32_t, kMaxJoints> support{};
  std::array<int, kMaxEndEffectors> ee_link{};
  std::uint32_t prismatic = 0;  // bit j: joint j is prismatic
  bool serial = true;           // every link's parent is the previous one

  // ---- Run-time inputs: payloads on the end effectors ----
  std::array<Payload, kMaxEndEffectors> payload{};

  // ---- Frames, inertial axes (forward_kinematics) ----
  SatellitePose sat;           // satellite pose (floating) / unused (fixed)
  Vector3d r_ref_ine;          // reference point of all spatial quantities: r_s (floating) or
                               // the arm base origin (fixed base)
  Matrix3d R_ine_base;         // arm base frame
  Vector3d r_base_ine;
  std::array<Matrix3d, kMaxJoints> R_ine_link;  // link frames L_i; column 2 = joint axis
  std::array<Vector3d, kMaxJoints> r_link_ine;  // origins, on the joint axes
  // Joint motion at unit rate as a spatial vector about r_ref: (z_i; (r_link_i - r_ref) x z_i)
  // for a revolute joint, (0; z_i) for a prismatic one.
  std::array<Vector6d, kMaxJoints> S_joint;
  std::array<EndEffectorState, kMaxEndEffectors> ee;

  // ---- Mass distribution, inertial axes (update_mass_distribution) ----
  // Bodies as the dynamics sees them: each link with the payloads its end effectors carry.
  std::array<double, kMaxJoints> m_link{};
  std::array<Vector3d, kMaxJoints> r_com_ine;  // link CoMs
  std::array<Matrix3d, kMaxJoints> I_com_ine;  // link inertias about their CoMs
  Matrix3d I_sat_ine;                          // satellite inertia about its CoM
  // Composite body of the subtree rooted at link i (i and all its descendants) about r_ref:
  // mass, first moment, rotational inertia; index n: all links together.
  std::array<double, kMaxJoints + 1> m_sub{};
  std::array<Vector3d, kMaxJoints + 1> h_sub;
  std::array<Matrix3d, kMaxJoints + 1> I_sub;

  // ---- Momentum (eqs. 6-8), about the satellite CoM, inertial axes ----
  Matrix6d H2;
  Matrix6J H3;
  // H2 solved in closed form through the system CoM: total mass, system CoM relative to r_s,
  // inverse of the inertia about the system CoM (see solve_H2 in momentum.hpp).
  double m_total = 0.0;
  Vector3d c_sys;
  Matrix3d I_sys_inv;
  Matrix6J H2inv_H3;  // H2^-1 H3: base velocity per unit joint velocity is minus this (eq. 7)

  // ---- Equation of motion (eq. 4) ----
  MatrixVV M;    // mass matrix (6+n or n)
  VectorV tau;   // rnea output: generalised forces Q (6+n or n)
  VectorV nle;   // C(q, q_v) q_v + G
  VectorV qdd;   // forward dynamics output
  Eigen::LLT<MatrixVV> M_llt;  // serial arms: dense Cholesky (Eigen's, vectorised)
  // Trees: M = L^T L over the expanded parent array (no fill-in, Featherstone's LTL); L in the
  // lower triangle of M_ltl, lambda[k] the parent of velocity coordinate k (-1: none).
  MatrixVV M_ltl;
  std::array<int, kMaxDof> lambda{};

  // ---- RNEA workspace: spatial motion (ang; lin at r_ref) and force (torque at r_ref; force)
  std::array<Vector6d, kMaxJoints + 1> V, A, f;  // index 0: satellite, i+1: link i
};

}  // namespace spacehil
