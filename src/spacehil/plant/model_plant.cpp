#include "spacehil/plant/model_plant.hpp"

#include <cmath>
#include <numbers>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/rotations.hpp"

namespace spacehil {
namespace {

const SatellitePose kSatFrame{};  // the satellite frame itself: r_s = 0, R = I

Matrix3d rotation_of(const Eigen::Vector4d& q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

}  // namespace

ModelPlant::ModelPlant(const SystemModel& model, const PlantOptions& options)
    : model_(model), cutoff_hz_(options.derivative_cutoff_hz),
      substeps_(std::max(1, options.integration_substeps)), data_(model), scratch_(model) {
  reset(SatellitePose{}, VectorJ::Zero(model.arm.n));
}

void ModelPlant::reset(const SatellitePose& pose, const VectorJ& theta) {
  theta_prev_ = theta;
  dtheta_filtered_.setZero(model_.arm.n);
  r_s_ine_ = pose.r_s_ine;
  q_ine_sat_ = Eigen::Quaterniond(pose.R_ine_sat).normalized();
  first_ = true;
  P_ine_.setZero();
  L_ine_.setZero();
  out_.dtheta_estimated.setZero(model_.arm.n);
  compute_model_plant(model_, data_, kSatFrame, theta);
  evaluate_at_current();
}

ModelPlant::Eq7 ModelPlant::eq7_of(const Data& d, const VectorJ& dtheta) {
  Eq7 e;
  e.m = d.m_total;
  e.c = d.c_sys;
  e.I_inv = d.I_sys_inv;
  e.h3_rate.noalias() = d.H3 * dtheta;
  return e;
}

ModelPlant::Eq7 ModelPlant::eq7_at(const VectorJ& theta, const VectorJ& dtheta) {
  forward_kinematics(model_, scratch_, kSatFrame, theta);
  compute_momentum_matrices(model_, scratch_);
  return eq7_of(scratch_, dtheta);
}

// Eq. 7, general form, in satellite axes: y = R^T [P; L_O - r_s x P] - H3 dtheta, then H2^-1 y
// (solve_H2's 3x3 form). With P = L_O = 0 this is exactly -H2^-1 H3 dtheta.
Vector6d ModelPlant::body_velocity(const Eq7& e, const Eigen::Vector4d& q,
                                   const Vector3d& r) const {
  Vector6d y = -e.h3_rate;
  if (!P_ine_.isZero(0.0) || !L_ine_.isZero(0.0)) {
    const Matrix3d Rt = rotation_of(q).transpose();
    y.head<3>() += Rt * P_ine_;
    y.tail<3>() += Rt * (L_ine_ - r.cross(P_ine_));
  }
  Vector6d x;
  x.tail<3>() = e.I_inv * (y.tail<3>() - e.c.cross(y.head<3>()));
  x.head<3>() = y.head<3>() / e.m + e.c.cross(x.tail<3>());
  return x;
}

bool ModelPlant::update(const VectorJ& theta, double dt) {
  if (!theta.allFinite() || !std::isfinite(dt) || !(dt > 0.0)) return false;
  // Step 2: backward difference of the measurements (the paper's way), optional low-pass.
  const VectorJ rate = (theta - theta_prev_) / dt;
  if (cutoff_hz_ > 0.0 && !first_) {
    const double tau = 1.0 / (2.0 * std::numbers::pi * cutoff_hz_);
    dtheta_filtered_ += (dt / (tau + dt)) * (rate - dtheta_filtered_);
  } else {
    dtheta_filtered_ = rate;
  }
  first_ = false;
  out_.dtheta_estimated = dtheta_filtered_;

  // Step 3: RK4 in time on eq. 7 along the linear joint path (momentum-consistent). H2, H3 at
  // the start come from the previous evaluation (data_ still holds them at theta_prev), those
  // at the end from this cycle's full evaluation (needed for step 4 anyway): one extra momentum
  // evaluation per sub-step, at its midpoint. The stages evaluate the momentum term at their
  // own satellite pose.
  Eq7 e0 = eq7_of(data_, rate);
  compute_model_plant(model_, data_, kSatFrame, theta);  // step 4's quantities, satellite frame
  const Eq7 e_end = eq7_of(data_, rate);
  Eigen::Vector4d q(q_ine_sat_.w(), q_ine_sat_.x(), q_ine_sat_.y(), q_ine_sat_.z());
  Vector3d r = r_s_ine_;
  const double h = dt / substeps_;
  for (int s = 0; s < substeps_; ++s) {
    const double a = static_cast<double>(s) / substeps_;
    const double b = static_cast<double>(s + 1) / substeps_;
    const Eq7 em = eq7_at(theta_prev_ + (0.5 * (a + b)) * (theta - theta_prev_), rate);
    const Eq7 e1 = s + 1 == substeps_ ? e_end : eq7_at(theta_prev_ + b * (theta - theta_prev_), rate);
    // Stages: k1 at (t, q), k2, k3 at the midpoint, k4 at the end. Position: dr/dt = R(q) v_b.
    const Vector6d u1 = body_velocity(e0, q, r);
    const Eigen::Vector4d k1 = quaternion_rate(q, u1.tail<3>());
    const Vector3d l1 = rotation_of(q) * u1.head<3>();
    const Eigen::Vector4d q2 = q + 0.5 * h * k1;
    const Vector3d r2 = r + 0.5 * h * l1;
    const Vector6d u2 = body_velocity(em, q2, r2);
    const Eigen::Vector4d k2 = quaternion_rate(q2, u2.tail<3>());
    const Vector3d l2 = rotation_of(q2) * u2.head<3>();
    const Eigen::Vector4d q3 = q + 0.5 * h * k2;
    const Vector3d r3 = r + 0.5 * h * l2;
    const Vector6d u3 = body_velocity(em, q3, r3);
    const Eigen::Vector4d k3 = quaternion_rate(q3, u3.tail<3>());
    const Vector3d l3 = rotation_of(q3) * u3.head<3>();
    const Eigen::Vector4d q4 = q + h * k3;
    const Vector3d r4 = r + h * l3;
    const Vector6d u4 = body_velocity(e1, q4, r4);
    const Eigen::Vector4d k4 = quaternion_rate(q4, u4.tail<3>());
    const Vector3d l4 = rotation_of(q4) * u4.head<3>();
    q += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    q.normalize();
    r += (h / 6.0) * (l1 + 2.0 * l2 + 2.0 * l3 + l4);
    e0 = e1;
  }
  q_ine_sat_ = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  r_s_ine_ = r;
  theta_prev_ = theta;
  evaluate_at_current();
  return true;
}

void ModelPlant::set_state(const SatellitePose& pose, const VectorJ& theta, const VectorJ& dtheta,
                           const Vector3d& v_s_ine, const Vector3d& omega_s_ine) {
  r_s_ine_ = pose.r_s_ine;
  q_ine_sat_ = Eigen::Quaterniond(pose.R_ine_sat).normalized();
  theta_prev_ = theta;
  dtheta_filtered_ = dtheta;
  out_.dtheta_estimated = dtheta;
  first_ = false;
  compute_model_plant(model_, data_, kSatFrame, theta);
  evaluate_at_current();
  out_.v_s_ine = v_s_ine;
  out_.omega_s_ine = omega_s_ine;
}

bool ModelPlant::set_momentum(const Vector3d& P_ine, const Vector3d& L_O_ine) {
  if (!P_ine.allFinite() || !L_O_ine.allFinite()) return false;
  P_ine_ = P_ine;
  L_ine_ = L_O_ine;
  evaluate_at_current();
  return true;
}

bool ModelPlant::capture(int ee, double mass, const Vector3d& r_com_ine,
                         const Matrix3d& R_ine_body, const Matrix3d& I_com_body,
                         const Vector3d& P_body_ine, const Vector3d& L_body_O_ine) {
  if (ee < 0 || ee >= data_.n_ee || !r_com_ine.allFinite() || !R_ine_body.allFinite() ||
      !P_body_ine.allFinite() || !L_body_O_ine.allFinite())
    return false;
  const EndEffectorState& e = out_.ee[static_cast<std::size_t>(ee)];
  RigidBodyInertia b;
  b.mass = mass;
  b.com_F = e.R_ine_ee.transpose() * (r_com_ine - e.r_ee_ine);
  const Matrix3d R_ee_body = e.R_ine_ee.transpose() * R_ine_body;
  b.I_com_F = R_ee_body * I_com_body * R_ee_body.transpose();
  const Vector3d P = P_ine_ + P_body_ine, L = L_ine_ + L_body_O_ine;
  if (!attach_payload(ee, b)) return false;
  return set_momentum(P, L);
}

bool ModelPlant::attach_payload(int ee, const RigidBodyInertia& b) {
  if (ee < 0 || ee >= data_.n_ee || !std::isfinite(b.mass) || !(b.mass > 0.0) ||
      !b.com_F.allFinite() || !b.I_com_F.allFinite())
    return false;
  for (Data* d : {&data_, &scratch_}) d->payload[static_cast<std::size_t>(ee)] = {true, b};
  compute_model_plant(model_, data_, kSatFrame, theta_prev_);
  evaluate_at_current();
  return true;
}

bool ModelPlant::release_payload(int ee) {
  if (ee < 0 || ee >= data_.n_ee) return false;
  for (Data* d : {&data_, &scratch_}) d->payload[static_cast<std::size_t>(ee)].attached = false;
  compute_model_plant(model_, data_, kSatFrame, theta_prev_);
  evaluate_at_current();
  return true;
}

void ModelPlant::evaluate_at_current() {
  const Matrix3d R = q_ine_sat_.toRotationMatrix();
  const Eigen::Vector4d q(q_ine_sat_.w(), q_ine_sat_.x(), q_ine_sat_.y(), q_ine_sat_.z());
  // Satellite velocity (eq. 7) at the current measurement with step 2's joint rates, and the
  // part of it that the momentum alone gives (the drift the control law compensates).
  const Vector6d u = body_velocity(eq7_of(data_, dtheta_filtered_), q, r_s_ine_);
  Eq7 momentum_only = eq7_of(data_, dtheta_filtered_);
  momentum_only.h3_rate.setZero();
  const Vector6d u_drift = body_velocity(momentum_only, q, r_s_ine_);
  out_.v_s_ine = R * u.head<3>();
  out_.omega_s_ine = R * u.tail<3>();
  out_.P_ine = P_ine_;
  out_.L_ine = L_ine_;
  out_.q_ine_sat = q_ine_sat_;
  out_.satellite.r_s_ine = r_s_ine_;
  out_.satellite.R_ine_sat = R;
  // Eq. 12 with the rotations the paper leaves implicit: r_ee = r_s + R_s (r_q + R_mount r_1ee).
  for (int k = 0; k < data_.n_ee; ++k) {
    const EndEffectorState& e_sat = data_.ee[k];
    EndEffectorState& e = out_.ee[k];
    e.r_ee_ine = r_s_ine_ + R * e_sat.r_ee_ine;
    e.R_ine_ee = R * e_sat.R_ine_ee;
    e.J_d.resize(6, model_.arm.n);
    e.J_d.topRows<3>() = R * e_sat.J_d.topRows<3>();
    e.J_d.bottomRows<3>() = R * e_sat.J_d.bottomRows<3>();
    // J_s u_drift: the satellite's twist carried to the end effector (r_s = 0 in data_).
    Vector6d& drift = out_.ee_twist_drift_ine[static_cast<std::size_t>(k)];
    drift.head<3>() = R * (u_drift.head<3>() + u_drift.tail<3>().cross(e_sat.r_ee_ine));
    drift.tail<3>() = R * u_drift.tail<3>();
  }
}

}  // namespace spacehil
