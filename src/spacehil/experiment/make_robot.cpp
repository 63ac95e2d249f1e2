#include "spacehil/experiment/make_robot.hpp"

#include <stdexcept>

#include "spacehil/robot/ideal_robot.hpp"
#include "spacehil/mujoco/testbed.hpp"

namespace spacehil {

std::unique_ptr<SimulatedRobot> make_simulated_robot(const Arm& arm, const VectorJ& theta_initial,
                                                     const TestbedOptions& options,
                                                     std::uint64_t seed) {
  switch (options.kind) {
    case TestbedKind::Ideal:
      return std::make_unique<IdealRobot>(arm, theta_initial);
    case TestbedKind::Mujoco:
      return std::make_unique<MujocoTestbed>(arm, theta_initial, options, seed);
  }
  throw std::invalid_argument("make_simulated_robot: unknown TestbedKind");
}

}  // namespace spacehil
