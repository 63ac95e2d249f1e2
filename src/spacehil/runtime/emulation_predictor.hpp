#pragma once
// A delay-compensating contact predictor for microgravity emulation (issue 15, docs/emulation.md):
// the second stabilising scheme beside the passivity controller. The measured external torque
// reaches the model late (the sensing delay) and was measured on a robot that followed the
// emulated joints of earlier still (the command delay, the loop's own periods, the servo's lag).
// A contact is, to first order, a spring of stiffness k along its normal n, so the force at the
// emulated arm's configuration NOW follows from the one measured at the robot's configuration
// THEN:
//   f_now = f_then + k n n^T (x_then - x_now),   f = [f; m] the end effector's contact wrench,
// x the end effector's position (base frame) of the robot's measured joints at the measurement
// and of the emulated joints now, n = f_then / |f_then|, and no pull (n . f_now >= 0). The model
// gets tau_then + J(theta_now)^T (f_now - f_then). The delayed spring whose force lags the
// penetration (and so gives more back on the way out than it took on the way in) becomes a
// spring without lag. A moving partner (a moving mock-up) carries the point under the tip
// along: x_then is moved with the box from its pose then to its pose now (both relative to the
// base) before the difference is taken. Smith (1957) for the delay, Mitra & Niemeyer's
// model-mediated teleoperation (2008) for a contact model with an identified stiffness in place
// of the delayed force.
//
// k is given (measured beforehand: `predictor_stiffness_N_m`) or estimated online from the
// robot's own contact, by recursive least squares with forgetting on
//   |f| = c + k (-n . x) + b (-n . v)   (stiffness, damping and the surface's offset),
// over the samples in contact (x and n in a moving partner's own frame, where its surface stands
// still). Everything is preallocated: no heap use per cycle.
#include <array>
#include <cstdint>

#include "spacehil/model/data.hpp"
#include "spacehil/runtime/emulation_mockup.hpp"
#include "spacehil/scenario/scenario.hpp"

namespace spacehil {

class ContactPredictor {
 public:
  // ground: the robot on the ground (its kinematics); ee: the end effector in contact;
  // period: the loop's.
  ContactPredictor(const FixedBaseModel& ground, int ee, const EmulationOptions& options, double period);
  bool enabled() const { return enabled_; }
  void reset();
  // At cycle k: the external torque estimate of this cycle and the robot's measured joints it
  // belongs to (the instant the estimate is of).
  // partner: a moving mock-up's motion relative to the base as the robot saw it then (nullptr:
  // a partner fixed to the base).
  void record(std::uint64_t k, const VectorJ& theta_robot, const VectorJ& tau_ext,
              const MockupMotion* partner = nullptr);
  // The torque the model is to get at cycle k with the emulated joints theta_now: the estimate
  // of cycle j (k minus the sensing delay) carried to theta_now. tau: in tau_ext of cycle j,
  // out the prediction.
  // partner: a moving mock-up's motion relative to the emulated base now: the point of the box
  // under the tip then has moved with it, and the penetration with that.
  void predict(std::uint64_t j, const VectorJ& theta_now, VectorJ& tau, const MockupMotion* partner = nullptr);
  double stiffness() const;         // N/m, in use (given or estimated; 0 before an estimate)
  double estimated_damping() const { return theta_[2]; }  // N s/m
  std::uint64_t contact_samples() const { return samples_; }

 private:
  void wrench_and_position(const VectorJ& theta, const VectorJ& tau, Vector6d& w, Vector3d& x);
  void estimate(const Vector6d& w, const Vector3d& x);

  static constexpr int kRing = kMaxEmulationDelayCycles + 2;
  const FixedBaseModel& ground_;
  Data data_;
  int ee_ = 0;
  bool enabled_ = false;
  double k_given_ = 0.0;  // N/m, 0: estimate
  double min_force_ = 0.5;  // N: below this, no contact to predict
  double period_ = 0.0;
  double forgetting_ = 0.999;
  std::array<VectorJ, kRing> theta_ring_{};
  // Wrench and position at each recorded cycle.
  std::array<Vector6d, kRing> w_ring_{};
  std::array<Vector3d, kRing> x_ring_{};
  std::array<MockupMotion, kRing> partner_ring_{};  // base frame
  // Recursive least squares of [c, k, b].
  Eigen::Vector3d theta_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d P_ = Eigen::Matrix3d::Identity();
  Vector3d x_prev_ = Vector3d::Zero(), x0_ = Vector3d::Zero();
  bool have_prev_ = false;
  std::uint64_t samples_ = 0;
};

}  // namespace spacehil
