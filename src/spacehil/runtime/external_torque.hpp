#pragma once
// External joint torques of the ground robot from what it measures (issue 15, docs/emulation.md):
// the free functions behind runtime/emulation.hpp's step 1, shared with the offline
// gravity-compensation quality (validation/compensation_quality.hpp), so that the figure shows
// the estimate the emulation used. The model is the ground arm's (the test-bed's gravity and
// base mounting): the emulated arm's own, or emulation.compensation_model (an identified URDF).
// No allocation.
#include <string>

#include "spacehil/model/data.hpp"
#include "spacehil/model/model.hpp"
#include "spacehil/scenario/emulation_options.hpp"

namespace spacehil {

// The paper's gravity compensation: tau_ext = G(theta) - tau_measured (the link side of a joint
// torque sensor obeys tau_sensor + tau_ext = M ddtheta + C dtheta + G; at rest only G is left).
void external_torque_gravity(const FixedBaseModel& model, Data& d, const VectorJ& theta,
                             const VectorJ& tau_measured, VectorJ& tau_ext);

// The full inverse dynamics along the measured motion, at t_{k-1}: central differences of the
// encoders at t_{k-2}, t_{k-1}, t_k against the mean of the torque samples of t_{k-1} and t_k
// (each the sensor's mean over its period: the same span as the second difference). h0, h1:
// the intervals t_{k-1} - t_{k-2} and t_k - t_{k-1} (the robot's time stamps).
void external_torque_dynamics(const FixedBaseModel& model, Data& d, const VectorJ& theta_km2,
                              const VectorJ& theta_km1, const VectorJ& theta_k,
                              const VectorJ& tau_km1, const VectorJ& tau_k, double h0, double h1,
                              VectorJ& tau_ext);

// A wrist force/torque sensor's wrench mapped to the joints: tau_ext = J_m^T w, with
// w_flange = [f (N); m (N m)] the wrench the tool exerts on the flange, at the flange origin
// in flange axes (RobotState::wrench_flange), rotated to the model's inertial axes, and J_m the
// geometric Jacobian of end effector `ee` (its origin, inertial axes) at theta.
void external_torque_wrench(const FixedBaseModel& model, Data& d, const VectorJ& theta,
                            const Vector6d& w_flange, int ee, VectorJ& tau_ext);

// "" when `model` can stand for `arm` in the torque estimate: as many joints of the same types,
// and end effector 0 within 0.1 mm of arm's at five joint vectors (the same joint frames, so
// that the same angles mean the same pose); else what differs (a sentence, allocates).
std::string compensation_model_mismatch(const Arm& arm, const Arm& model);

}  // namespace spacehil
