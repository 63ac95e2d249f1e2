#include "spacehil/runtime/emulation_predictor.hpp"

#include <algorithm>
#include <cmath>

#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/runtime/emulation_mockup.hpp"

namespace spacehil {
namespace {

std::size_t ring_slot(std::uint64_t k) {
  return static_cast<std::size_t>(k % static_cast<std::uint64_t>(kMaxEmulationDelayCycles + 2));
}

// An estimate from fewer contact samples than this is not used.
constexpr std::uint64_t kMinSamples = 20;

}  // namespace

ContactPredictor::ContactPredictor(const FixedBaseModel& ground, int ee, const EmulationOptions& o, double period)
    : ground_(ground), data_(ground), ee_(ee), enabled_(o.predictor), k_given_(o.predictor_stiffness),
      min_force_(o.predictor_min_force), period_(period) {
  for (VectorJ& v : theta_ring_) v.setZero(ground.arm.n);
  reset();
}

void ContactPredictor::reset() {
  for (Vector6d& w : w_ring_) w.setZero();
  for (Vector3d& x : x_ring_) x.setZero();
  theta_.setZero();
  P_ = Eigen::Vector3d(1e4, 1e10, 1e6).asDiagonal();
  have_prev_ = false;
  samples_ = 0;
}

double ContactPredictor::stiffness() const {
  if (k_given_ > 0.0) return k_given_;
  return samples_ >= kMinSamples ? std::max(0.0, theta_[1]) : 0.0;
}

void ContactPredictor::wrench_and_position(const VectorJ& theta, const VectorJ& tau, Vector6d& w, Vector3d& x) {
  forward_kinematics(ground_, data_, theta);
  compute_jacobians(data_);
  w = end_effector_wrench(data_.ee[ee_].J_m, tau);
  x = data_.ee[ee_].r_ee_ine;  // the ground model's world: the robot base is fixed in it
}

void ContactPredictor::record(std::uint64_t k, const VectorJ& theta_robot, const VectorJ& tau_ext,
                              const MockupMotion* partner) {
  if (!enabled_) return;
  const std::size_t s = ring_slot(k);
  theta_ring_[s] = theta_robot;
  if (partner != nullptr) partner_ring_[s] = *partner;
  wrench_and_position(theta_robot, tau_ext, w_ring_[s], x_ring_[s]);
  if (k_given_ > 0.0) return;
  if (partner == nullptr) {
    estimate(w_ring_[s], x_ring_[s]);
    return;
  }
  // A moving partner: in its own frame the surface stands still, so the regression's offset does.
  const Matrix3d R_box_world = partner->R.transpose() * ground_.R_ine_base.transpose();
  Vector6d w_box;
  w_box << R_box_world * w_ring_[s].head<3>(), R_box_world * w_ring_[s].tail<3>();
  estimate(w_box, R_box_world * x_ring_[s] - partner->R.transpose() * partner->r);
}

void ContactPredictor::estimate(const Vector6d& w, const Vector3d& x) {
  const double f = w.head<3>().norm();
  const bool prev = have_prev_;
  const Vector3d x_prev = x_prev_;
  x_prev_ = x;
  have_prev_ = true;
  if (f < min_force_ || !prev) return;
  const Vector3d n = w.head<3>() / f;
  // About the first contact's position: the offset c stays of the order of the forces.
  if (samples_ == 0) x0_ = x;
  const Eigen::Vector3d phi(1.0, -n.dot(x - x0_), -n.dot(x - x_prev) / period_);
  const Eigen::Vector3d Pphi = P_ * phi;
  const double denom = forgetting_ + phi.dot(Pphi);
  const Eigen::Vector3d gain = Pphi / denom;
  theta_ += gain * (f - phi.dot(theta_));
  P_ = (P_ - gain * Pphi.transpose()) / forgetting_;
  ++samples_;
}

void ContactPredictor::predict(std::uint64_t j, const VectorJ& theta_now, VectorJ& tau, const MockupMotion* partner) {
  if (!enabled_) return;
  const double k = stiffness();
  const std::size_t s = ring_slot(j);
  const Vector6d& w_then = w_ring_[s];
  const double f = w_then.head<3>().norm();
  if (k <= 0.0 || f < min_force_) return;
  const Vector3d n = w_then.head<3>() / f;
  forward_kinematics(ground_, data_, theta_now);
  compute_jacobians(data_);
  const Vector3d& x_now = data_.ee[ee_].r_ee_ine;
  Vector3d x_then = x_ring_[s];
  if (partner != nullptr) {
    // The box-fixed point at x_then, carried from the box's pose then to now (base frame, in the
    // ground model's world axes: the base at its origin).
    const Matrix3d& R_wb = ground_.R_ine_base;
    const MockupMotion& p0 = partner_ring_[s];
    const Vector3d local = p0.R.transpose() * (R_wb.transpose() * x_then - p0.r);
    x_then = R_wb * (partner->R * local + partner->r);
  }
  const double df = k * n.dot(x_then - x_now);
  Vector6d dw = Vector6d::Zero();
  if (f + df > 0.0)
    dw.head<3>() = df * n;
  else
    dw = -w_then;  // the emulated tip has left the contact: no force, no friction
  tau.noalias() += data_.ee[ee_].J_m.transpose() * dw;
}

}  // namespace spacehil
