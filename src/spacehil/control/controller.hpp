#pragma once
// The outer loop of the paper's cascade (eqs. 9-11): end-effector pose error in the inertial
// frame -> desired end-effector twist -> desired joint velocities through the Dynamic Jacobian.
#include <array>
#include <cstdint>

#include "spacehil/model/data.hpp"

namespace spacehil {

enum class OrientationError {
  EulerZyx,        // the paper's eq. 10: E(Theta_act) (Theta_des - Theta_act)
  RotationMatrix,  // rotation vector of R_des R_act^T (no Euler singularity)
};

enum class PseudoInverse {
  Exact,   // Moore-Penrose J^T (J J^T)^-1 (eq. 9), undamped
  Damped,  // damped least squares, damping chosen from the smallest singular value
};

struct ControllerOptions {
  Vector3d K_v{1.0, 1.0, 1.0};      // 1/s, diagonal of K_v (eq. 10)
  Vector3d K_omega{1.0, 1.0, 1.0};  // 1/s, diagonal of K_omega
  Vector3d K_i_v = Vector3d::Zero();      // 1/s^2, integral gains (PI / PID outer loop)
  Vector3d K_i_omega = Vector3d::Zero();
  Vector3d K_d_v = Vector3d::Zero();      // dimensionless, derivative gains (PID)
  Vector3d K_d_omega = Vector3d::Zero();
  double integral_limit = 0.5;            // anti-windup: |integral| per component [m s, rad s]
  OrientationError orientation_error = OrientationError::EulerZyx;
  PseudoInverse pseudo_inverse = PseudoInverse::Damped;
  // Damped least squares (Nakamura/Maciejewski): lambda^2 = (1 - (s/eps)^2) lambda_max^2 when
  // the smallest singular value s < eps, else 0.
  double dls_epsilon = 0.05;
  double dls_lambda_max = 0.05;
  // Joint-velocity limits: the whole vector is scaled so that no joint exceeds
  // velocity_limit_fraction * its limit (direction kept).
  double velocity_limit_fraction = 1.0;
  // Joint-limit avoidance: within this margin of a position limit, a joint's motion further
  // towards the limit is scaled down linearly to zero at the limit (that joint only, so the
  // others keep moving; applied before the velocity scaling).
  double joint_limit_margin = 5.0 * 3.14159265358979323846 / 180.0;  // rad
  // The task: which end effectors the law drives (indices into the arm's end effectors; more
  // than one gives the stacked task, eq. 9 with the stacked J_d) and which joints it may move
  // (bit j set: joint j moves; the others hold still, e.g. the arm that is not active).
  int task_n_ee = 1;
  std::array<int, kMaxEndEffectors> task_ee{0, 1, 2, 3};
  std::uint32_t active_joints = ~0u;
};

// Desired pose of one end effector, inertial frame, and a feed-forward twist added to eq. 10's
// (the paper's target is constant: zero). For a moving target it is the target's twist; with
// non-zero system momentum the caller subtracts the plant's drift twist J_s H2^-1 [P; L]
// (ModelPlantOutput::ee_twist_drift_ine), which is the momentum term of the Dynamic Jacobian
// law: dtheta = J_d^+ (twist_des - J_s H2^-1 [P; L]).
struct EndEffectorTarget {
  Vector3d r_ee_des_ine = Vector3d::Zero();
  Matrix3d R_ine_ee_des = Matrix3d::Identity();
  Vector6d twist_ff_ine = Vector6d::Zero();  // [v; omega], inertial axes
};

// The pose the law compares with for one end effector instead of its own (a capture's pose
// carried forward over the prediction horizon); ee < 0: none.
struct EndEffectorPoseOverride {
  int ee = -1;
  Vector3d r_ee_ine = Vector3d::Zero();
  Matrix3d R_ine_ee = Matrix3d::Identity();
};

struct ControllerOutput {
  VectorJ dtheta_desired;         // rad/s, after limits
  // Of the task's first end effector (the others in task_error / task_twist_desired):
  Vector6d error;                 // [r_des - r_act; orientation error (rad, inertial axes)]
  Vector6d twist_desired;         // [v_ee_des; omega_ee_des] (eq. 10 with PI/PID terms)
  std::array<Vector6d, kMaxEndEffectors> task_error{};
  std::array<Vector6d, kMaxEndEffectors> task_twist_desired{};
  double manipulability = 0.0;    // sqrt(det(J_d J_d^T)) of the (stacked) task Jacobian
  double sigma_min = 0.0;         // smallest singular value of J_d
  double damping = 0.0;           // lambda used this cycle
  double velocity_scale = 1.0;    // <= 1: factor applied to respect the velocity limits
  bool velocity_limited = false;  // the whole vector was scaled to respect velocity limits
  bool joint_limit_active = false;  // a joint inside its limit margin was slowed
  bool valid = true;              // false: non-finite input, zero velocities commanded
};

// Controller state (integral of the error, previous error for the derivative, warm start of
// the smallest-singular-vector iteration). Preallocated; update() never allocates or throws.
class DynamicJacobianController {
 public:
  // Throws ModelError when the task names an end effector the arm does not have.
  DynamicJacobianController(const Arm& arm, const ControllerOptions& options);
  void reset();
  // One control step (eq. 11) for one end effector: its Dynamic Jacobian J_d (eq. 8) and pose
  // (eq. 12), both in the inertial frame, the measured joints (joint-limit avoidance), the
  // desired pose and the period dt. Non-finite input gives zero velocities and valid = false.
  void update(const Matrix6J& J_d, const Vector3d& r_ee_ine, const Matrix3d& R_ine_ee,
              const VectorJ& theta_m, const Vector3d& r_ee_des_ine, const Matrix3d& R_ine_ee_des,
              double dt, ControllerOutput& out, const Vector6d& twist_ff_ine = Vector6d::Zero());
  // The same for the task of the options: ee[e] and targets[e] are indexed by the arm's end
  // effectors (inertial frame); J_d of those the task drives are stacked.
  // pose_override: end effector pose_override.ee is taken at that pose (its J_d stays ee's).
  void update(const std::array<EndEffectorState, kMaxEndEffectors>& ee, const VectorJ& theta_m,
              const std::array<EndEffectorTarget, kMaxEndEffectors>& targets, double dt,
              ControllerOutput& out, const EndEffectorPoseOverride& pose_override = {});
  const ControllerOptions& options() const { return options_; }

 private:
  bool begin(const VectorJ& theta_m, double dt, ControllerOutput& out);
  Vector6d task_twist(int slot, const Vector3d& r_ee_ine, const Matrix3d& R_ine_ee,
                      const Vector3d& r_des, const Matrix3d& R_des, const Vector6d& twist_ff,
                      double dt, ControllerOutput& out);
  template <class MatJ, class Vec, class MatA>
  void solve(const MatJ& J, const Vec& twist, Vec& v_min, const VectorJ& theta_m,
             ControllerOutput& out);

  const Arm& arm_;
  ControllerOptions options_;
  std::array<Vector6d, kMaxEndEffectors> integral_{};
  std::array<Vector6d, kMaxEndEffectors> previous_error_{};
  bool has_previous_ = false;
  Vector6d v_min_;   // warm start: last smallest eigenvector of J J^T (one end effector)
  VectorT v_min_task_;  // the same for a stacked task
  MatrixTJ J_task_;     // stacked task Jacobian (preallocated)
  // The desired pose rarely changes: its Euler angles are computed once per change.
  std::array<Matrix3d, kMaxEndEffectors> R_des_cached_{};
  std::array<Vector3d, kMaxEndEffectors> Theta_des_cached_{};
};

// Pose error of eq. 10 / its rotation-matrix variant, [position; orientation] in inertial axes.
// Theta_des are the ZYX angles of R_des (used by the Euler variant only).
Vector6d pose_error(const Vector3d& r_des, const Matrix3d& R_des, const Vector3d& Theta_des,
                    const Vector3d& r_act, const Matrix3d& R_act, OrientationError kind);

}  // namespace spacehil
