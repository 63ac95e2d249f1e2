#include "spacehil/experiment/make_robot.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "spacehil/mujoco/testbed.hpp"
#include "spacehil/robot/composite_robot.hpp"
#include "spacehil/robot/ideal_robot.hpp"

namespace spacehil {

std::unique_ptr<SimulatedRobot> make_simulated_robot(const Arm& arm, const VectorJ& theta_initial,
                                                     const TestbedOptions& options,
                                                     std::uint64_t seed,
                                                     const Vector3d& target_half_extents) {
  switch (options.kind) {
    case TestbedKind::Ideal:
      return std::make_unique<IdealRobot>(arm, theta_initial);
    case TestbedKind::Mujoco: {
      MujocoTestbedSettings settings;
      settings.target_half_extents = target_half_extents;
      return std::make_unique<MujocoTestbed>(arm, theta_initial, options, seed, settings);
    }
  }
  throw std::invalid_argument("make_simulated_robot: unknown TestbedKind");
}

RobotSpec parse_robot_spec(const std::string& text) {
  RobotSpec spec;
  spec.text = text;
  spec.fri = !text.empty() && text != "testbed";
  if (spec.fri) spec.endpoint = parse_fri_robot_spec(text);
  return spec;
}

RobotUnderTest make_robot(const Scenario& sc, const RobotSpec& spec, bool realtime,
                          const volatile bool* interrupt) {
  RobotUnderTest r;
  if (sc.emulation.enabled && sc.emulation.external == ExternalTorqueSource::Robot &&
      (!spec.fri || sc.hardware_ee >= 0))
    throw std::invalid_argument(sc.source + ": emulation.external_torque: fri takes the robot "
                                "controller's own external-torque estimate (FRI's externalTorque), "
                                "which only a robot over FRI reports: run with --robot fri[:HOST[:PORT]] "
                                "(and no hardware_arm), or use external_torque: sensors");
  if (sc.emulation.enabled && sc.testbed.mockup.enabled && sc.testbed.mockup.moving &&
      sc.testbed.mockup.reactive && spec.fri)
    throw std::invalid_argument(sc.source + ": testbed.mockup.motion.reactive moves the target by the "
                                "wrench at the mock-up's mount, which FRI does not carry: run it on the "
                                "in-process MuJoCo test-bed (no --robot fri)");
  // A named hardware_arm: the robot is that end effector's chain, the other joints are ideal.
  // The test-bed's own arm (testbed.robot) when it is not the scenario's; FRI: the real one.
  const Arm* arm = sc.testbed.robot.arm.n > 0 && !spec.fri ? &sc.testbed.robot.arm : &sc.system.arm;
  VectorJ theta_initial = sc.theta_initial;
  std::vector<int> joints;
  if (sc.hardware_ee >= 0) {
    r.hardware_arm = std::make_unique<Arm>(arm_of_end_effector(sc.system.arm, sc.hardware_ee, joints));
    arm = r.hardware_arm.get();
    theta_initial.resize(arm->n);
    for (int i = 0; i < arm->n; ++i) theta_initial[i] = sc.theta_initial[joints[static_cast<std::size_t>(i)]];
  }
  // With a hardware_arm the robot plays that chain and an ideal robot the other joints.
  auto compose = [&](std::unique_ptr<RobotInterface> robot) {
    return std::make_unique<CompositeRobot>(sc.system.arm, sc.theta_initial, std::move(robot),
                                            joints);
  };
  if (!spec.fri) {
    std::unique_ptr<SimulatedRobot> sim = make_simulated_robot(
        *arm, theta_initial, sc.testbed, sc.seed,
        sc.target_body.enabled ? sc.target_body.half_extents : Vector3d::Zero());
    if (sc.hardware_ee >= 0) sim = compose(std::move(sim));
    r.simulated = sim.get();
    r.robot = std::move(sim);
  } else {
    // The robot's messages pace the loop, so its period is the FRI answer period.
    if (std::abs(sc.control_period - sc.fri.answer_period()) > 1e-12) {
      std::ostringstream os;
      os << sc.source << ": control_period_s (" << sc.control_period
         << " s) must equal fri.send_period_ms x fri.receive_multiplier (" << sc.fri.send_period_ms
         << " ms x " << sc.fri.receive_multiplier
         << ") with --robot fri: the robot's messages pace the loop";
      throw std::invalid_argument(os.str());
    }
    auto fri = std::make_unique<FriRobot>(*arm, sc.fri, spec.endpoint);
    fri->set_interrupt(interrupt);
    r.fri = fri.get();
    if (sc.hardware_ee >= 0)
      r.robot = compose(std::move(fri));
    else
      r.robot = std::move(fri);
  }
  r.pacer = make_pacer(r.simulated, realtime);
  return r;
}

}  // namespace spacehil
