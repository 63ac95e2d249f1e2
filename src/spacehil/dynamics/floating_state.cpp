#include "spacehil/dynamics/floating_state.hpp"

#include <cmath>

#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/model/rotations.hpp"

namespace spacehil {

namespace fi = floating_index;

void pack_floating_state(const SatellitePose& pose, const VectorJ& theta_m, const VectorV& q_v,
                         StateVector& x) {
  const int n = static_cast<int>(theta_m.size());
  x.resize(floating_state_size(n));
  x.segment<3>(fi::kPosition) = pose.r_s_ine;
  Eigen::Quaterniond q(pose.R_ine_sat);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  x[fi::kQuaternion + 0] = q.w();
  x[fi::kQuaternion + 1] = q.x();
  x[fi::kQuaternion + 2] = q.y();
  x[fi::kQuaternion + 3] = q.z();
  x.segment(fi::kJoints, n) = theta_m;
  x.segment(fi::velocity(n), 6 + n) = q_v.head(6 + n);
}

Eigen::Quaterniond satellite_quaternion(const StateVector& x) {
  return Eigen::Quaterniond(x[fi::kQuaternion + 0], x[fi::kQuaternion + 1],
                            x[fi::kQuaternion + 2], x[fi::kQuaternion + 3]);
}

void unpack_floating_state(const StateVector& x, int n, SatellitePose& pose, VectorJ& theta_m,
                           VectorV& q_v) {
  pose.r_s_ine = x.segment<3>(fi::kPosition);
  pose.R_ine_sat = satellite_quaternion(x).normalized().toRotationMatrix();
  theta_m = x.segment(fi::kJoints, n);
  q_v = x.segment(fi::velocity(n), 6 + n);
}

Vector3d satellite_euler_zyx(const StateVector& x) {
  return euler_zyx_from_matrix(satellite_quaternion(x).normalized().toRotationMatrix());
}

void to_paper_state(const StateVector& x, int n, StateVector& paper) {
  paper.resize(12 + 2 * n);
  paper.head<3>() = x.segment<3>(fi::kPosition);
  paper.segment<3>(3) = satellite_euler_zyx(x);
  paper.segment(6, n) = x.segment(fi::kJoints, n);
  paper.segment(6 + n, 6 + n) = x.segment(fi::velocity(n), 6 + n);
}

void normalize_attitude(StateVector& x) {
  auto q = x.segment<4>(fi::kQuaternion);
  const double norm = q.norm();
  if (norm > 0.0 && std::isfinite(norm)) q /= norm;
}

FloatingDynamics::FloatingDynamics(const SystemModel& model)
    : tau_m(VectorJ::Zero(model.arm.n)),
      model_(&model),
      data_(model),
      theta_(VectorJ::Zero(model.arm.n)),
      q_v_(VectorV::Zero(model.nv())),
      Q_(VectorV::Zero(model.nv())) {}

void FloatingDynamics::derivative(const StateVector& x, const VectorJ& tau, const Vector6d& wrench,
                                  StateVector& dxdt) {
  const int n = model_->arm.n;
  unpack_floating_state(x, n, pose_, theta_, q_v_);
  Q_.head<6>() = wrench;
  Q_.tail(n) = tau.head(n);
  forward_dynamics(*model_, data_, pose_, theta_, q_v_, Q_);

  if (dxdt.size() != x.size()) dxdt.resize(x.size());
  const Vector3d omega = q_v_.segment<3>(3);
  const double qw = x[fi::kQuaternion];
  const Vector3d qv = x.segment<3>(fi::kQuaternion + 1);
  dxdt.segment<3>(fi::kPosition) = q_v_.head<3>();
  // dq = 1/2 [0; omega] (x) q = 1/2 [-omega . q_v; q_w omega + omega x q_v].
  dxdt[fi::kQuaternion] = -0.5 * omega.dot(qv);
  dxdt.segment<3>(fi::kQuaternion + 1) = 0.5 * (qw * omega + omega.cross(qv));
  dxdt.segment(fi::kJoints, n) = q_v_.tail(n);
  dxdt.segment(fi::velocity(n), 6 + n) = data_.qdd;
}

void pack_fixed_base_state(const VectorJ& theta_m, const VectorJ& dtheta_m, StateVector& x) {
  const auto n = theta_m.size();
  x.resize(2 * n);
  x.head(n) = theta_m;
  x.tail(n) = dtheta_m.head(n);
}

void unpack_fixed_base_state(const StateVector& x, int n, VectorJ& theta_m, VectorJ& dtheta_m) {
  theta_m = x.head(n);
  dtheta_m = x.segment(n, n);
}

FixedBaseDynamics::FixedBaseDynamics(const FixedBaseModel& model)
    : tau_m(VectorJ::Zero(model.arm.n)),
      model_(&model),
      data_(model),
      theta_(VectorJ::Zero(model.arm.n)),
      dtheta_(VectorJ::Zero(model.arm.n)) {}

void FixedBaseDynamics::derivative(const StateVector& x, const VectorJ& tau, StateVector& dxdt) {
  const int n = model_->arm.n;
  unpack_fixed_base_state(x, n, theta_, dtheta_);
  forward_dynamics(*model_, data_, theta_, dtheta_, tau.head(n));
  if (dxdt.size() != x.size()) dxdt.resize(x.size());
  dxdt.head(n) = dtheta_;
  dxdt.segment(n, n) = data_.qdd.head(n);
}

}  // namespace spacehil
