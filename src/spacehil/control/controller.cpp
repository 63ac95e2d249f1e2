#include "spacehil/control/controller.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>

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
  reset();
}

void DynamicJacobianController::reset() {
  integral_.setZero();
  previous_error_.setZero();
  has_previous_ = false;
  v_min_.setZero();
}

void DynamicJacobianController::update(const Matrix6J& J_d, const Vector3d& r_ee_ine,
                                       const Matrix3d& R_ine_ee, const VectorJ& theta_m,
                                       const Vector3d& r_ee_des_ine,
                                       const Matrix3d& R_ine_ee_des, double dt,
                                       ControllerOutput& out) {
  const int n = arm_.n;
  out.dtheta_desired.setZero(n);
  out.velocity_scale = 1.0;
  out.velocity_limited = false;
  out.joint_limit_active = false;
  out.damping = 0.0;
  out.valid = J_d.allFinite() && r_ee_ine.allFinite() && R_ine_ee.allFinite() &&
              theta_m.allFinite() && std::isfinite(dt) && dt > 0.0;
  if (!out.valid) return;

  // Eq. 10 with the PI/PID extensions the paper's discussion asks for.
  if (R_ine_ee_des != R_des_cached_) {
    R_des_cached_ = R_ine_ee_des;
    Theta_des_cached_ = euler_zyx_from_matrix(R_ine_ee_des);
  }
  out.error = pose_error(r_ee_des_ine, R_ine_ee_des, Theta_des_cached_, r_ee_ine, R_ine_ee,
                         options_.orientation_error);
  integral_ += out.error * dt;
  integral_ = integral_.cwiseMax(-options_.integral_limit).cwiseMin(options_.integral_limit);
  const Vector6d derivative = has_previous_ ? Vector6d((out.error - previous_error_) / dt)
                                            : Vector6d::Zero();
  previous_error_ = out.error;
  has_previous_ = true;
  Vector6d K_p, K_i, K_d;
  K_p << options_.K_v, options_.K_omega;
  K_i << options_.K_i_v, options_.K_i_omega;
  K_d << options_.K_d_v, options_.K_d_omega;
  out.twist_desired = K_p.cwiseProduct(out.error) + K_i.cwiseProduct(integral_) +
                      K_d.cwiseProduct(derivative);

  // Eq. 9 through A = J J^T (6x6): the same solve gives the manipulability and, by inverse
  // iteration warm-started from the last cycle, the smallest singular value (no SVD).
  Matrix6d A;
  A.noalias() = J_d * J_d.transpose();
  Eigen::LLT<Matrix6d> llt(A);  // fails only at an exact singularity
  const bool regular = llt.info() == Eigen::Success;
  const double sqrt_det = regular ? Eigen::Matrix<double, 6, 1>(llt.matrixLLT().diagonal()).prod() : 0.0;
  out.manipulability = sqrt_det;  // sqrt(det(J J^T)) = prod(diag(L))
  if (v_min_.isZero() || !v_min_.allFinite()) {
    Eigen::SelfAdjointEigenSolver<Matrix6d> es(A);  // first cycle only: a full solve
    v_min_ = es.eigenvectors().col(0);
  }
  double lambda_min = 0.0;
  if (regular) {
    for (int it = 0; it < 2; ++it) {
      Vector6d w = llt.solve(v_min_);
      const double norm = w.norm();
      if (!(norm > 0.0) || !std::isfinite(norm)) break;
      v_min_ = w / norm;
    }
    lambda_min = v_min_.dot(A * v_min_);  // Rayleigh quotient
  }
  out.sigma_min = std::sqrt(std::max(0.0, lambda_min));

  Vector6d y;
  if ((options_.pseudo_inverse == PseudoInverse::Damped && out.sigma_min < options_.dls_epsilon) ||
      !regular) {
    const double r = std::min(1.0, out.sigma_min / options_.dls_epsilon);
    const double lambda2 = (1.0 - r * r) * options_.dls_lambda_max * options_.dls_lambda_max;
    out.damping = std::sqrt(lambda2);
    Matrix6d Ad = A;
    Ad.diagonal().array() += lambda2;
    y = Eigen::LLT<Matrix6d>(Ad).solve(out.twist_desired);
  } else {
    y = llt.solve(out.twist_desired);
  }
  VectorJ qd(n);
  qd.noalias() = J_d.transpose() * y;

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
