#pragma once
// A torque-free rigid body in the inertial frame: the capture target (issue 14). Its CoM moves
// in a straight line; its attitude follows Euler's equations I dw/dt = -w x (I w) in body axes.
// Under a wrench held over a step (a reactive contact mock-up, docs/emulation.md: force f on
// the CoM and torque tau about it, both inertial axes, constant in the inertial frame over the
// step): m dv/dt = f, integrated exactly, and I dw/dt = R^T tau - w x (I w), R at each RK4 stage.
//
// Integration: classical RK4 on (q_ine_body, omega_body) in fixed sub-steps no longer than
// `max_step` (the quaternion re-normalised after each). With |omega| h <= 1e-3 the local error of
// RK4 (O((|omega| h)^5)) is below double round-off, so energy and angular momentum drift stay
// at round-off over a run (tests/dynamics/test_free_body.cpp checks it, and the axisymmetric
// closed form of free_body_axisymmetric()).
#include "spacehil/model/types.hpp"

namespace spacehil {

struct FreeBodyState {
  Vector3d r_ine = Vector3d::Zero();        // CoM, inertial frame [m]
  Vector3d v_ine = Vector3d::Zero();        // CoM velocity [m/s]
  Eigen::Quaterniond q_ine_body = Eigen::Quaterniond::Identity();
  Vector3d omega_body = Vector3d::Zero();   // angular velocity, body axes [rad/s]
  double t = 0.0;                           // s
};

struct FreeBodyParameters {
  double mass = 1.0;                               // kg
  Matrix3d I_com_body = Matrix3d::Identity();      // inertia about the CoM, body axes [kg m^2]
  double max_step = 1e-3;                          // s, longest RK4 sub-step
};

class FreeBody {
 public:
  FreeBody() = default;
  // Throws nothing: check valid() (mass > 0, inertia symmetric positive definite and finite).
  FreeBody(const FreeBodyParameters& p, const FreeBodyState& s0);
  bool valid() const { return valid_; }
  // Advances by dt >= 0 (in sub-steps <= max_step). No allocation.
  void advance(double dt);
  // The same under force_ine on the CoM and torque_ine about it (inertial axes), held over dt.
  void advance(double dt, const Vector3d& force_ine, const Vector3d& torque_ine);
  const FreeBodyState& state() const { return s_; }
  const FreeBodyParameters& parameters() const { return p_; }

  Matrix3d R_ine_body() const { return s_.q_ine_body.toRotationMatrix(); }
  Vector3d omega_ine() const { return s_.q_ine_body * s_.omega_body; }
  // Linear momentum and angular momentum about the inertial origin (inertial axes).
  Vector3d P_ine() const { return p_.mass * s_.v_ine; }
  Vector3d L_ine() const;  // R I w + r x m v
  double kinetic_energy() const;

 private:
  void step(double h, const Vector3d& torque_ine);
  FreeBodyParameters p_;
  Matrix3d I_inv_ = Matrix3d::Identity();
  FreeBodyState s_;
  bool valid_ = false;
};

// The closed form of an axisymmetric body (I = diag(I_t, I_t, I_a) in body axes, symmetry axis
// body z): R(t) = Rot(L_hat, |L| t / I_t) R0 Rot(e_z, L_z,body (1/I_a - 1/I_t) t), since
// omega_body = L_body / I_t + L_z,body (1/I_a - 1/I_t) e_z. Returns the state at s0.t + t.
FreeBodyState free_body_axisymmetric(double I_t, double I_a, const FreeBodyState& s0, double t);

}  // namespace spacehil
