#pragma once
// FRI's monitorData.externalTorque as the test-bed's controller estimates it (issue 15): what a
// KUKA controller reports, the torque the environment applies to the joints, i.e. the
// controller's own model of the arm in gravity (M ddtheta + C dtheta + G) minus the joint torque
// sensors. The model is MuJoCo's inverse dynamics of the test-bed's arm (mj_inverse on a model
// of its own, no contacts, no joint limits), along the motion the controller's motor encoders
// see (the true joint state, no encoder noise), over the span the sensor sample covers: each
// torque sample is the sensor's mean over the period [t_prev, t] that ended at it, so the model
// is evaluated at the period's midpoint state with its mean acceleration
// (dtheta(t) - dtheta(t_prev)) / (t - t_prev) (second order in the period, as the sensor's
// mean). With the model matching the test-bed's physics, the estimate is the sensor noise plus
// whatever touches the arm (the contact mock-up). Why not the torque sensors' value of the
// servo's next step (the estimate before this one): that differed from the sample by every
// change of the servo's feed-forward, tens of N m at a velocity step.
// Allocation-free after construction.
#include "spacehil/model/data.hpp"
#include "spacehil/mujoco/mujoco_model.hpp"

namespace spacehil::fri {

class ExternalTorqueEstimator {
 public:
  explicit ExternalTorqueEstimator(const FixedBaseModel& model);
  // A new sample at time t [s]: true joint state, the sensors' torque sample (model
  // convention). Returns the estimate (zero until a period has passed: no motion known yet).
  const VectorJ& update(double t, const VectorJ& theta, const VectorJ& dtheta, const VectorJ& tau_measured);
  const VectorJ& estimate() const { return tau_ext_; }
  // The model torque of the latest update (N m), for tests.
  const VectorJ& model_torque() const { return tau_model_; }

 private:
  mujoco::MujocoModel mj_;
  int n_ = 0;
  bool have_prev_ = false;
  double t_prev_ = 0.0;
  VectorJ theta_prev_, dtheta_prev_, q_mid_, v_mid_, tau_model_, tau_ext_;
};

}  // namespace spacehil::fri
