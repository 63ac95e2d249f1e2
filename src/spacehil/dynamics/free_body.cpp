#include "spacehil/dynamics/free_body.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "spacehil/model/rotations.hpp"

namespace spacehil {

FreeBody::FreeBody(const FreeBodyParameters& p, const FreeBodyState& s0) : p_(p), s_(s0) {
  const Matrix3d& I = p.I_com_body;
  valid_ = std::isfinite(p.mass) && p.mass > 0.0 && I.allFinite() &&
           (I - I.transpose()).norm() <= 1e-12 * I.norm() && std::isfinite(p.max_step) &&
           p.max_step > 0.0 && s0.r_ine.allFinite() && s0.v_ine.allFinite() &&
           s0.omega_body.allFinite() && s0.q_ine_body.coeffs().allFinite() &&
           s0.q_ine_body.norm() > 0.0;
  if (valid_) {
    Eigen::LLT<Matrix3d> llt(I);
    valid_ = llt.info() == Eigen::Success;
    I_inv_ = llt.solve(Matrix3d::Identity());
  }
  s_.q_ine_body.normalize();
}

Vector3d FreeBody::L_ine() const {
  return s_.q_ine_body * (p_.I_com_body * s_.omega_body) + s_.r_ine.cross(P_ine());
}

double FreeBody::kinetic_energy() const {
  return 0.5 * p_.mass * s_.v_ine.squaredNorm() +
         0.5 * s_.omega_body.dot(p_.I_com_body * s_.omega_body);
}

void FreeBody::advance(double dt) { advance(dt, Vector3d::Zero(), Vector3d::Zero()); }

void FreeBody::advance(double dt, const Vector3d& force_ine, const Vector3d& torque_ine) {
  if (!(dt > 0.0) || !valid_) return;
  const int n = std::max(1, static_cast<int>(std::ceil(dt / p_.max_step - 1e-9)));
  const double h = dt / n;
  for (int i = 0; i < n; ++i) step(h, torque_ine);
  // The CoM's parabola (a straight line without force) in one exact step.
  const Vector3d a = force_ine / p_.mass;
  s_.r_ine += s_.v_ine * dt + 0.5 * dt * dt * a;
  s_.v_ine += dt * a;
  s_.t += dt;
}

void FreeBody::step(double h, const Vector3d& torque_ine) {
  const Matrix3d& I = p_.I_com_body;
  const bool torque = !torque_ine.isZero(0.0);
  // Euler's equations in body axes; the torque, constant in the inertial frame, turns with q.
  auto wdot = [&](const Vector3d& w, const Eigen::Vector4d& q) -> Vector3d {
    Vector3d rhs = -w.cross(I * w);
    if (torque) rhs += Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().conjugate() * torque_ine;
    return I_inv_ * rhs;
  };
  const Eigen::Vector4d q(s_.q_ine_body.w(), s_.q_ine_body.x(), s_.q_ine_body.y(),
                          s_.q_ine_body.z());
  const Vector3d w = s_.omega_body;
  const Vector3d a1 = wdot(w, q);
  const Eigen::Vector4d k1 = quaternion_rate(q, w);
  const Eigen::Vector4d q2 = q + 0.5 * h * k1;
  const Vector3d w2 = w + 0.5 * h * a1;
  const Vector3d a2 = wdot(w2, q2);
  const Eigen::Vector4d k2 = quaternion_rate(q2, w2);
  const Eigen::Vector4d q3 = q + 0.5 * h * k2;
  const Vector3d w3 = w + 0.5 * h * a2;
  const Vector3d a3 = wdot(w3, q3);
  const Eigen::Vector4d k3 = quaternion_rate(q3, w3);
  const Eigen::Vector4d q4 = q + h * k3;
  const Vector3d w4 = w + h * a3;
  const Vector3d a4 = wdot(w4, q4);
  const Eigen::Vector4d k4 = quaternion_rate(q4, w4);
  Eigen::Vector4d qn = q + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  qn.normalize();
  s_.q_ine_body = Eigen::Quaterniond(qn[0], qn[1], qn[2], qn[3]);
  s_.omega_body = w + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
}

FreeBodyState free_body_axisymmetric(double I_t, double I_a, const FreeBodyState& s0, double t) {
  const Vector3d L_body(I_t * s0.omega_body.x(), I_t * s0.omega_body.y(),
                        I_a * s0.omega_body.z());
  const Vector3d L_ine = s0.q_ine_body * L_body;
  const double L = L_ine.norm();
  FreeBodyState s = s0;
  s.t = s0.t + t;
  s.r_ine = s0.r_ine + s0.v_ine * t;
  if (!(L > 0.0)) return s;
  const double spin = L_body.z() * (1.0 / I_a - 1.0 / I_t);
  const Eigen::Quaterniond A(Eigen::AngleAxisd(L * t / I_t, L_ine / L));
  const Eigen::Quaterniond B(Eigen::AngleAxisd(spin * t, Vector3d::UnitZ()));
  s.q_ine_body = (A * s0.q_ine_body * B).normalized();
  // Body-axis angular momentum rotates back by B: L_body(t) = B^-1 L_body(0).
  const Vector3d Lb = B.conjugate() * L_body;
  s.omega_body = Vector3d(Lb.x() / I_t, Lb.y() / I_t, Lb.z() / I_a);
  return s;
}

}  // namespace spacehil
