#pragma once
// The simulated robot a scenario asks for (TestbedOptions::kind).
#include <cstdint>
#include <memory>

#include "spacehil/model/model.hpp"
#include "spacehil/robot/robot_interface.hpp"
#include "spacehil/scenario/testbed_options.hpp"

namespace spacehil {

// TestbedKind::Ideal: IdealRobot(arm, theta_initial) (the other options and the seed are not
// used); TestbedKind::Mujoco: MujocoTestbed(arm, theta_initial, options, seed), the fixed-base arm
// in gravity with its joint servo (friction data: the iiwa 14's, see mujoco_testbed.hpp).
// Throws std::invalid_argument on an unknown kind and whatever the robot's constructor throws.
std::unique_ptr<SimulatedRobot> make_simulated_robot(const Arm& arm, const VectorJ& theta_initial,
                                                     const TestbedOptions& options,
                                                     std::uint64_t seed);

}  // namespace spacehil
