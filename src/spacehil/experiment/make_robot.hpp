#pragma once
// The robot a run asks for: the scenario's simulated test-bed (ideal or MuJoCo), or a robot
// controller over KUKA FRI, with the pacer that goes with it.
#include <cstdint>
#include <memory>
#include <string>

#include "spacehil/fri/fri_robot.hpp"
#include "spacehil/model/model.hpp"
#include "spacehil/robot/robot_interface.hpp"
#include "spacehil/runtime/pacing.hpp"
#include "spacehil/scenario/scenario.hpp"
#include "spacehil/scenario/testbed_options.hpp"

namespace spacehil {

// TestbedKind::Ideal: IdealRobot(arm, theta_initial) (the other options and the seed are not
// used); TestbedKind::Mujoco: MujocoTestbed(arm, theta_initial, options, seed), the fixed-base arm
// in gravity with its joint servo (friction data: the iiwa 14's, see mujoco/testbed.hpp).
// target_half_extents > 0: the MuJoCo test-bed's scene gets a capture's target box as a mocap
// body (RobotInterface::show_target). Throws std::invalid_argument on an unknown kind and
// whatever the robot's constructor throws.
std::unique_ptr<SimulatedRobot> make_simulated_robot(const Arm& arm, const VectorJ& theta_initial,
                                                     const TestbedOptions& options,
                                                     std::uint64_t seed,
                                                     const Vector3d& target_half_extents = Vector3d::Zero());

// Which robot: `spacehil run --robot` ("" or "testbed", "fri[:HOST[:PORT]]").
struct RobotSpec {
  bool fri = false;
  FriEndpoint endpoint;  // fri only
  std::string text;      // as given
};
// Throws std::invalid_argument naming the problem.
RobotSpec parse_robot_spec(const std::string& text);

struct RobotUnderTest {
  // The chain the robot plays when the scenario names a hardware_arm (outlives the robot).
  std::unique_ptr<Arm> hardware_arm;
  std::unique_ptr<RobotInterface> robot;
  SimulatedRobot* simulated = nullptr;  // the same robot when its time is simulated
  FriRobot* fri = nullptr;              // the same robot when it is an FRI client
  std::unique_ptr<Pacer> pacer;         // simulated time, the wall clock, or the robot's messages
};

// The robot of `spec` for scenario `sc`, paced by the wall clock when `realtime` (a simulated
// robot; an FRI robot paces itself). `interrupt`: a flag that ends a blocking FRI read. Throws
// std::invalid_argument for an FRI run whose control period is not the FRI answer period, and
// std::runtime_error when the FRI port cannot be bound.
RobotUnderTest make_robot(const Scenario& sc, const RobotSpec& spec, bool realtime,
                          const volatile bool* interrupt);

}  // namespace spacehil
