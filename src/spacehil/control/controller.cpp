#include "spacehil/control/controller.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>

#include "spacehil/model/error.hpp"
#include "spacehil/model/rotations.hpp"

namespace spacehil {
namespace {

double wrap_angle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

}  // namespace

Vector6d pose_error(const Vector3d& r_des, const Matrix3d& R_des, const Vector3d& Theta_des,
                    const Vector3d& r_act, const Matrix3d& R_act, OrientationError kind) {
  Vector6d e;
  e.head<3>() = r_des - r_act;
  if (kind == OrientationError::EulerZyx) {
    // Eq. 10: omega = T_Theta^-1 (Theta_des - Theta_act), T_Theta^-1 = E at the actual angles.
    const Vector3d Theta_act = euler_zyx_from_matrix(R_act);
    Vector3d dTheta = Theta_des - Theta_act;
    for (int i = 0; i < 3; ++i) dTheta[i] = wrap_angle(dTheta[i]);
    e.tail<3>() = euler_zyx_rate_matrix(Theta_act) * dTheta;
  } else {
    e.tail<3>() = rotation_vector(R_des * R_act.transpose());
  }
  return e;
}

DynamicJacobianController::DynamicJacobianController(const Arm& arm,
                                                     const ControllerOptions& options)
    : arm_(arm), options_(options) {
  if (options_.task_n_ee < 1 || options_.task_n_ee > arm.n_ee)
    throw ModelError("controller: the task drives " + std::to_string(options_.task_n_ee) +
                     " end effectors, the arm has " + std::to_string(arm.n_ee));
  for (int t = 0; t < options_.task_n_ee; ++t) {
    const int e = options_.task_ee[static_cast<std::size_t>(t)];
    if (e < 0 || e >= arm.n_ee)
      throw ModelError("controller: task end effector " + std::to_string(e) +
                       " is not one of the arm's " + std::to_string(arm.n_ee));
    for (int u = 0; u < t; ++u)
      if (options_.task_ee[static_cast<std::size_t>(u)] == e)
        throw ModelError("controller: task names end effector '" + arm.end_effectors[e].name +
                         "' twice");
  }
  J_task_.setZero(6 * options_.task_n_ee, arm.n);
  v_min_task_.setZero(6 * options_.task_n_ee);
  for (Matrix3d& R : R_des_cached_) R.setZero();
  reset();
}

void DynamicJacobianController::reset() {
  for (Vector6d& v : integral_) v.setZero();
  for (Vector6d& v : previous_error_) v.setZero();
  has_previous_ = false;
  v_min_.setZero();
  v_min_task_.setZero();
}

bool DynamicJacobianController::begin(const VectorJ& theta_m, double dt, ControllerOutput& out) {
  out.dtheta_desired.setZero(arm_.n);
  out.velocity_scale = 1.0;
  out.velocity_limited = false;
  out.joint_limit_active = false;
  out.damping = 0.0;
  out.valid = theta_m.allFinite() && std::isfinite(dt) && dt > 0.0;
  return out.valid;
}

// Eq. 10 with the PI/PID extensions the paper's discussion asks for, for task slot `slot`.
Vector6d DynamicJacobianController::task_twist(int slot, const Vector3d& r_ee_ine,
                                               const Matrix3d& R_ine_ee, const Vector3d& r_des,
                                               const Matrix3d& R_des,
                                               const Vector6d& twist_ff, double dt,
                                               ControllerOutput& out) {
  const auto k = static_cast<std::size_t>(slot);
  if (R_des != R_des_cached_[k]) {
    R_des_cached_[k] = R_des;
    Theta_des_cached_[k] = euler_zyx_from_matrix(R_des);
  }
  const Vector6d error = pose_error(r_des, R_des, Theta_des_cached_[k], r_ee_ine, R_ine_ee,
                                    options_.orientation_error);
  Vector6d& integral = integral_[k];
  integral += error * dt;
  integral = integral.cwiseMax(-options_.integral_limit).cwiseMin(options_.integral_limit);
  const Vector6d derivative = has_previous_ ? Vector6d((error - previous_error_[k]) / dt)
                                            : Vector6d::Zero();
  previous_error_[k] = error;
  Vector6d K_p, K_i, K_d;
  K_p << options_.K_v, options_.K_omega;
  K_i << options_.K_i_v, options_.K_i_omega;
  K_d << options_.K_d_v, options_.K_d_omega;
  const Vector6d twist = K_p.cwiseProduct(error) + K_i.cwiseProduct(integral) +
                         K_d.cwiseProduct(derivative) + twist_ff;
  out.task_error[k] = error;
  out.task_twist_desired[k] = twist;
  if (slot == 0) {
    out.error = error;
    out.twist_desired = twist;
  }
  return twist;
}

void DynamicJacobianController::update(const Matrix6J& J_d, const Vector3d& r_ee_ine,
                                       const Matrix3d& R_ine_ee, const VectorJ& theta_m,
                                       const Vector3d& r_ee_des_ine,
                                       const Matrix3d& R_ine_ee_des, double dt,
                                       ControllerOutput& out, const Vector6d& twist_ff_ine) {
  if (!begin(theta_m, dt, out)) return;
  out.valid = J_d.allFinite() && r_ee_ine.allFinite() && R_ine_ee.allFinite() &&
              twist_ff_ine.allFinite();
  if (!out.valid) return;
  const Vector6d twist =
      task_twist(0, r_ee_ine, R_ine_ee, r_ee_des_ine, R_ine_ee_des, twist_ff_ine, dt, out);
  has_previous_ = true;
  if (options_.active_joints == ~0u) {
    solve<Matrix6J, Vector6d, Matrix6d>(J_d, twist, v_min_, theta_m, out);
  } else {
    Matrix6J J = J_d;
    for (int j = 0; j < arm_.n; ++j)
      if (!(options_.active_joints >> j & 1u)) J.col(j).setZero();
    solve<Matrix6J, Vector6d, Matrix6d>(J, twist, v_min_, theta_m, out);
  }
}

void DynamicJacobianController::update(
    const std::array<EndEffectorState, kMaxEndEffectors>& ee, const VectorJ& theta_m,
    const std::array<EndEffectorTarget, kMaxEndEffectors>& targets, double dt,
    ControllerOutput& out, const EndEffectorPoseOverride& ov) {
  const int n_task = options_.task_n_ee;
  auto r_of = [&](std::size_t e) -> const Vector3d& {
    return static_cast<int>(e) == ov.ee ? ov.r_ee_ine : ee[e].r_ee_ine;
  };
  auto R_of = [&](std::size_t e) -> const Matrix3d& {
    return static_cast<int>(e) == ov.ee ? ov.R_ine_ee : ee[e].R_ine_ee;
  };
  if (n_task == 1) {
    const auto e = static_cast<std::size_t>(options_.task_ee[0]);
    update(ee[e].J_d, r_of(e), R_of(e), theta_m, targets[e].r_ee_des_ine,
           targets[e].R_ine_ee_des, dt, out, targets[e].twist_ff_ine);
    return;
  }
  if (!begin(theta_m, dt, out)) return;
  VectorT twist(6 * n_task);
  for (int t = 0; t < n_task; ++t) {
    const auto e = static_cast<std::size_t>(options_.task_ee[static_cast<std::size_t>(t)]);
    out.valid = out.valid && ee[e].J_d.allFinite() && r_of(e).allFinite() &&
                R_of(e).allFinite() && targets[e].twist_ff_ine.allFinite();
    if (!out.valid) return;
    twist.segment<6>(6 * t) =
        task_twist(t, r_of(e), R_of(e), targets[e].r_ee_des_ine,
                   targets[e].R_ine_ee_des, targets[e].twist_ff_ine, dt, out);
    J_task_.middleRows<6>(6 * t) = ee[e].J_d;
  }
  has_previous_ = true;
  for (int j = 0; j < arm_.n; ++j)
    if (!(options_.active_joints >> j & 1u)) J_task_.col(j).setZero();
  solve<MatrixTJ, VectorT, MatrixTT>(J_task_, twist, v_min_task_, theta_m, out);
}

// Eq. 9 through A = J J^T: the same solve gives the manipulability and, by inverse iteration
// warm-started from the last cycle, the smallest singular value (no SVD). Then the joint-limit
// margin and the velocity limits.
template <class MatJ, class Vec, class MatA>
void DynamicJacobianController::solve(const MatJ& J, const Vec& twist, Vec& v_min,
                                      const VectorJ& theta_m, ControllerOutput& out) {
  const int n = arm_.n;
  MatA A;
  A.noalias() = J * J.transpose();
  Eigen::LLT<MatA> llt(A);  // fails only at an exact singularity
  const bool regular = llt.info() == Eigen::Success;
  out.manipulability = regular ? llt.matrixLLT().diagonal().prod() : 0.0;  // prod(diag(L))
  if (v_min.isZero() || !v_min.allFinite()) {
    Eigen::SelfAdjointEigenSolver<MatA> es(A);  // first cycle only: a full solve
    v_min = es.eigenvectors().col(0);
  }
  double lambda_min = 0.0;
  if (regular) {
    for (int it = 0; it < 2; ++it) {
      Vec w = llt.solve(v_min);
      const double norm = w.norm();
      if (!(norm > 0.0) || !std::isfinite(norm)) break;
      v_min = w / norm;
    }
    lambda_min = v_min.dot(A * v_min);  // Rayleigh quotient
  }
  out.sigma_min = std::sqrt(std::max(0.0, lambda_min));

  Vec y;
  if ((options_.pseudo_inverse == PseudoInverse::Damped && out.sigma_min < options_.dls_epsilon) ||
      !regular) {
    const double r = std::min(1.0, out.sigma_min / options_.dls_epsilon);
    const double lambda2 = (1.0 - r * r) * options_.dls_lambda_max * options_.dls_lambda_max;
    out.damping = std::sqrt(lambda2);
    MatA Ad = A;
    Ad.diagonal().array() += lambda2;
    y = Eigen::LLT<MatA>(Ad).solve(twist);
  } else {
    y = llt.solve(twist);
  }
  VectorJ qd(n);
  qd.noalias() = J.transpose() * y;

  // Joint-limit margin: slow a joint moving towards its limit, linearly to zero at the limit.
  for (int i = 0; i < n; ++i) {
    const JointLimits& lim = arm_.links[i].limits;
    const double room = qd[i] > 0.0 ? lim.position_max - theta_m[i] : theta_m[i] - lim.position_min;
    if (options_.joint_limit_margin > 0.0 && room < options_.joint_limit_margin) {
      qd[i] *= std::max(0.0, room / options_.joint_limit_margin);
      out.joint_limit_active = true;
    }
  }
  // Velocity limits: scale the whole vector, keeping its direction.
  double scale = 1.0;
  for (int i = 0; i < n; ++i) {
    const double vmax = options_.velocity_limit_fraction * arm_.links[i].limits.velocity_max;
    if (std::fabs(qd[i]) * scale > vmax) scale = vmax / std::fabs(qd[i]);
  }
  out.velocity_scale = scale;
  out.velocity_limited = scale < 1.0;
  out.dtheta_desired = qd * scale;
  if (!out.dtheta_desired.allFinite()) {
    out.dtheta_desired.setZero(n);
    out.valid = false;
  }
}

}  // namespace spacehil
