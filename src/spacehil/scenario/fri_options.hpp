#pragma once
// Options of the KUKA FRI client (fri/fri_robot.hpp), as a scenario gives them (the `fri:`
// section of a scenario file; io/scenario_yaml.hpp). Plain data: no sockets here.
#include <array>
#include <numbers>
#include <string>
#include <vector>

#include "spacehil/model/types.hpp"

namespace spacehil {

// The client command mode the client expects the robot application to announce (facts sheet
// section 4.6, 7): it sends joint positions, plus joint torques (TORQUE) or a wrench (WRENCH).
enum class FriCommandMode { Position, Torque, Wrench };

// A frame the client provides when the controller requests it (a transformation provider,
// sections 4.1, 5.2): the frame's rotation and translation, sent as a 3x4 row-major matrix
// with the translation in mm (KUKA's frame unit, the SDK's TransformationProvider example).
struct FriFrame {
  std::string name;  // 1..63 characters
  Matrix3d rotation = Matrix3d::Identity();
  Vector3d translation = Vector3d::Zero();  // m
};

struct FriOptions {
  // The robot application's FRIConfiguration: sendPeriod (ms) and receiveMultiplier. The client
  // answers every receive_multiplier-th monitoring message, so the HIL loop runs with a period
  // of send_period_ms * receive_multiplier. The controller announces both in connectionInfo;
  // a mismatch stops the run at session start (the loop's control period would be wrong).
  int send_period_ms = 1;
  int receive_multiplier = 1;
  // Local UDP port, bound on all interfaces (facts sheet §1: 30200 in every KUKA example).
  int client_port = 30200;
  // No valid monitoring message for this long: connection lost (sheet §10; "a few send
  // periods"). The scenario loader defaults it to 5 send periods.
  double receive_timeout = 0.005;  // s
  // How long the first read() waits for the session to reach COMMANDING_ACTIVE (the robot
  // application must start its FRI overlay motion meanwhile).
  double connect_timeout = 30.0;  // s
  // Largest change of a commanded joint position from one answer to the next, on top of the
  // data-sheet velocity limit times the answer period.
  double max_step = 0.5 * std::numbers::pi / 180.0;  // rad
  // Commanded positions stay this far inside the data-sheet joint position limits.
  double joint_limit_margin = 1.0 * std::numbers::pi / 180.0;  // rad

  // TORQUE: the additional joint torques sent with the positions [N m, model convention];
  // WRENCH: [Fx, Fy, Fz (N), tau_A, tau_B, tau_C (N m)] at the flange, as on the wire.
  // A run fails at session start when the controller announces another mode.
  FriCommandMode command_mode = FriCommandMode::Position;
  std::array<double, 7> joint_torque{};
  std::array<double, 6> wrench{};
  // Frames provided on request; a request for another name fails the run (at most 5).
  std::vector<FriFrame> transformations;

  double answer_period() const { return 1e-3 * send_period_ms * receive_multiplier; }  // s
};

// Where the robot controller is (`spacehil run --robot fri[:HOST[:PORT]]`).
struct FriEndpoint {
  // IPv4 address or host name of the controller. Empty: lock onto the first controller that
  // sends a valid monitoring message (the SDK answers whoever sent last; we then keep to it).
  std::string host;
  // The controller's UDP port; 0: the client port (Sunrise sends from the same port number,
  // sheet §1).
  int port = 0;
};

}  // namespace spacehil
