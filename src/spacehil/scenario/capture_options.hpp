#pragma once
// A capture of a tumbling target (issue 14, docs/capture.md): the target body and the
// manoeuvre's tolerances and limits, as plain data (scenario keys `target:` and `capture:`).
#include <numbers>

#include "spacehil/model/types.hpp"

namespace spacehil {

// A free rigid body moving torque-free in the inertial frame, with a grasp fixture.
struct TargetOptions {
  bool enabled = false;
  double mass = 50.0;                                  // kg
  Matrix3d I_com_body = Vector3d(2.0, 2.5, 3.0).asDiagonal();  // kg m^2, body axes
  Vector3d r_ine = Vector3d::Zero();                   // CoM at t = 0, inertial frame
  Matrix3d R_ine_body = Matrix3d::Identity();
  Vector3d v_ine = Vector3d::Zero();                   // m/s
  Vector3d omega_body = Vector3d::Zero();              // rad/s, body axes
  // The grasp fixture: the frame the end effector must coincide with at the grasp (approach
  // along its +z axis), given in the body frame.
  Vector3d r_body_fixture = Vector3d(0.0, 0.0, -0.3);
  Matrix3d R_body_fixture = Matrix3d::Identity();
  // Geometry for the render and the report: a box of these half extents about the CoM.
  Vector3d half_extents = Vector3d(0.25, 0.25, 0.3);
  double max_step = 1e-3;                              // s, integrator sub-step
};

struct CaptureOptions {
  double standoff = 0.15;             // m, stand-off distance before the fixture (along -z)
  double approach_speed = 0.03;       // m/s, final approach from the stand-off
  double sync_time = 1.5;             // s within the sync tolerances before the final approach
  double sync_position_tolerance = 0.01;  // m
  double sync_orientation_tolerance = 3.0 * std::numbers::pi / 180.0;  // rad
  double grasp_position_tolerance = 0.005;  // m
  double grasp_orientation_tolerance = 2.0 * std::numbers::pi / 180.0;  // rad
  double grasp_velocity_tolerance = 0.01;   // m/s, relative linear velocity
  double grasp_rate_tolerance = 0.02;       // rad/s, relative angular velocity
  double timeout = 40.0;              // s from the start to the grasp
  // Lost tracking once synchronised: errors beyond these abort.
  double lost_position = 0.05;        // m
  double lost_orientation = 15.0 * std::numbers::pi / 180.0;  // rad
  // Limits: the law slowed by the velocity or joint-limit margin this long in a row aborts.
  double limit_time = 2.0;            // s
  // Prediction of the fixture's pose over the loop's delay: the desired pose and the feed-
  // forward twist are the fixture's at t + prediction. Negative: automatic, one loop period
  // plus the scenario's fixed command delay.
  bool predict = true;
  double prediction = -1.0;           // s
  // Detumbling after the grasp and the stop of a retreat: joint rates brought to rest at no
  // more than this deceleration (the joint torque limit's proxy).
  double joint_deceleration = 0.5;    // rad/s^2
  // The detumble's joint torques (eq. 4 of servicer + target, at the plant's state) kept within
  // this fraction of each joint's torque limit: a deceleration that would demand more is scaled
  // down for the cycle (a limited rate). 0: not limited (the peak ratio is still reported).
  double detumble_torque_fraction = 1.0;
  double attitude_excursion_limit = 20.0 * std::numbers::pi / 180.0;  // rad, success criterion
};

}  // namespace spacehil
