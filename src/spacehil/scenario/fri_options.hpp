#pragma once
// Options of the KUKA FRI client (fri/fri_robot.hpp), as a scenario gives them (the `fri:`
// section of a scenario file; io/scenario_yaml.hpp). Plain data: no sockets here.
#include <numbers>
#include <string>

namespace spacehil {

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
