#include "spacehil/plant/model_plant.hpp"

#include <cmath>
#include <numbers>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/kinematics/kinematics.hpp"

namespace spacehil {
namespace {

const SatellitePose kSatFrame{};  // the satellite frame itself: r_s = 0, R = I

// Quaternion rate for body-frame angular velocity: dq = 1/2 q (x) [0, omega_b].
Eigen::Vector4d quat_rate(const Eigen::Vector4d& q, const Vector3d& w) {
  const double qw = q[0], qx = q[1], qy = q[2], qz = q[3];
  return 0.5 * Eigen::Vector4d(-qx * w.x() - qy * w.y() - qz * w.z(),
                               qw * w.x() + qy * w.z() - qz * w.y(),
                               qw * w.y() - qx * w.z() + qz * w.x(),
                               qw * w.z() + qx * w.y() - qy * w.x());
}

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
  out_.dtheta_estimated.setZero(model_.arm.n);
  out_.v_s_ine.setZero();
  out_.omega_s_ine.setZero();
  compute_model_plant(model_, data_, kSatFrame, theta);
  evaluate_at_current();
}

Vector6d ModelPlant::body_velocity(const VectorJ& theta, const VectorJ& dtheta) {
  forward_kinematics(model_, scratch_, kSatFrame, theta);
  compute_momentum_matrices(model_, scratch_);
  return satellite_velocity(scratch_, dtheta);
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

  // Step 3: RK4 in time on eq. 7 along the linear joint path (momentum-consistent). The body
  // rates at the start come from the previous evaluation (data_ still holds H2, H3 at
  // theta_prev), those at the end from this cycle's full evaluation (needed for step 4 anyway):
  // one extra momentum evaluation per sub-step, at its midpoint.
  const Vector6d u_start = satellite_velocity(data_, rate);
  compute_model_plant(model_, data_, kSatFrame, theta);  // step 4's quantities, satellite frame
  const Vector6d u_end = satellite_velocity(data_, rate);
  Eigen::Vector4d q(q_ine_sat_.w(), q_ine_sat_.x(), q_ine_sat_.y(), q_ine_sat_.z());
  Vector3d r = r_s_ine_;
  const double h = dt / substeps_;
  Vector6d u0 = u_start;
  for (int s = 0; s < substeps_; ++s) {
    const double a = static_cast<double>(s) / substeps_;
    const double b = static_cast<double>(s + 1) / substeps_;
    const Vector6d um = body_velocity(theta_prev_ + (0.5 * (a + b)) * (theta - theta_prev_), rate);
    const Vector6d u1 =
        s + 1 == substeps_ ? u_end : body_velocity(theta_prev_ + b * (theta - theta_prev_), rate);
    // Stages: k1 at (t, q), k2, k3 at the midpoint, k4 at the end; body rates depend on t only.
    const Eigen::Vector4d k1 = quat_rate(q, u0.tail<3>());
    const Eigen::Vector4d q2 = q + 0.5 * h * k1;
    const Eigen::Vector4d k2 = quat_rate(q2, um.tail<3>());
    const Eigen::Vector4d q3 = q + 0.5 * h * k2;
    const Eigen::Vector4d k3 = quat_rate(q3, um.tail<3>());
    const Eigen::Vector4d q4 = q + h * k3;
    const Eigen::Vector4d k4 = quat_rate(q4, u1.tail<3>());
    // Position: dr/dt = R(q(t)) v_b(t), with the same stages.
    const Vector3d l1 = rotation_of(q) * u0.head<3>();
    const Vector3d l2 = rotation_of(q2) * um.head<3>();
    const Vector3d l3 = rotation_of(q3) * um.head<3>();
    const Vector3d l4 = rotation_of(q4) * u1.head<3>();
    q += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    q.normalize();
    r += (h / 6.0) * (l1 + 2.0 * l2 + 2.0 * l3 + l4);
    u0 = u1;
  }
  q_ine_sat_ = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  r_s_ine_ = r;
  theta_prev_ = theta;

  const Vector6d u = cutoff_hz_ > 0.0 ? satellite_velocity(data_, dtheta_filtered_) : u_end;
  const Matrix3d R = q_ine_sat_.toRotationMatrix();
  out_.v_s_ine = R * u.head<3>();
  out_.omega_s_ine = R * u.tail<3>();
  evaluate_at_current();
  return true;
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
  }
}

}  // namespace spacehil
