#pragma once
// Rotation helpers. Euler angles follow the paper: ZYX, Theta = [psi_z, theta_y, phi_x] with
// R = Rz(psi_z) * Ry(theta_y) * Rx(phi_x) (intrinsic z, then y', then x'').
#include <cmath>

#include "spacehil/model/types.hpp"

namespace spacehil {

inline Matrix3d skew(const Vector3d& v) {
  Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

inline Matrix3d rot_x(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Matrix3d R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}
inline Matrix3d rot_y(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Matrix3d R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}
inline Matrix3d rot_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

// R = Rz(Theta[0]) Ry(Theta[1]) Rx(Theta[2]).
inline Matrix3d matrix_from_euler_zyx(const Vector3d& Theta) {
  return rot_z(Theta[0]) * rot_y(Theta[1]) * rot_x(Theta[2]);
}

// Inverse of matrix_from_euler_zyx; theta_y in [-pi/2, pi/2]. At theta_y = +-pi/2 (gimbal lock)
// phi_x is set to zero and psi_z carries the whole rotation about the vertical.
inline Vector3d euler_zyx_from_matrix(const Matrix3d& R) {
  const double s_y = -R(2, 0);
  const double theta_y = std::asin(std::fmax(-1.0, std::fmin(1.0, s_y)));
  const double c_y = std::hypot(R(0, 0), R(1, 0));
  if (c_y > 1e-12) {
    return {std::atan2(R(1, 0), R(0, 0)), std::atan2(-R(2, 0), c_y), std::atan2(R(2, 1), R(2, 2))};
  }
  return {std::atan2(-R(0, 1), R(1, 1)), theta_y, 0.0};
}

// E(Theta): omega_ine = E(Theta) * dTheta/dt for ZYX angles, omega in the inertial frame.
// This is the paper's T_Theta^-1 (eqs. 2 and 10 use omega = T_Theta^-1 dTheta).
inline Matrix3d euler_zyx_rate_matrix(const Vector3d& Theta) {
  const double cz = std::cos(Theta[0]), sz = std::sin(Theta[0]);
  const double cy = std::cos(Theta[1]), sy = std::sin(Theta[1]);
  Matrix3d E;
  E << 0.0, -sz, cz * cy, 0.0, cz, sz * cy, 1.0, 0.0, -sy;
  return E;
}

// The paper's T_Theta^-1 = E(Theta) (eq. 10).
inline Matrix3d T_Theta_inverse(const Vector3d& Theta) { return euler_zyx_rate_matrix(Theta); }

// The paper's T_Theta = E(Theta)^-1: dTheta/dt = T_Theta * omega_ine. Singular at
// theta_y = +-pi/2; returns false there (cos(theta_y) below 1e-9) and leaves T unchanged.
inline bool T_Theta(const Vector3d& Theta, Matrix3d& T) {
  const double cz = std::cos(Theta[0]), sz = std::sin(Theta[0]);
  const double cy = std::cos(Theta[1]), sy = std::sin(Theta[1]);
  if (std::fabs(cy) < 1e-9) return false;
  const double ty = sy / cy;
  T << cz * ty, sz * ty, 1.0, -sz, cz, 0.0, cz / cy, sz / cy, 0.0;
  return true;
}

// Quaternion rate for a body-frame angular velocity: dq/dt = 1/2 q (x) [0, omega_b], as
// 4-vectors (w, x, y, z) (the satellite's and a free body's attitude integration).
inline Eigen::Vector4d quaternion_rate(const Eigen::Vector4d& q, const Vector3d& w) {
  const double qw = q[0], qx = q[1], qy = q[2], qz = q[3];
  return 0.5 * Eigen::Vector4d(-qx * w.x() - qy * w.y() - qz * w.z(),
                               qw * w.x() + qy * w.z() - qz * w.y(),
                               qw * w.y() - qx * w.z() + qz * w.x(),
                               qw * w.z() + qx * w.y() - qy * w.x());
}

// Rotation vector (axis * angle) of R, angle in [0, pi].
inline Vector3d rotation_vector(const Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

}  // namespace spacehil
