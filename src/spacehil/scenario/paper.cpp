#include "spacehil/model/builtin.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/scenario/scenario.hpp"

namespace spacehil {

// The paper's experiment, section 4.2. scenarios/paper.yaml spells out the same numbers; a test
// (tests/io/test_scenario_yaml.cpp) checks that the two agree field by field, and that an empty
// scenario file (every key at its default) gives this scenario too.
Scenario paper_scenario_default() {
  Scenario s;
  s.name = "paper";
  s.description =
      "The paper's experiment (section 4.2): 100 kg satellite, iiwa 14 from the paper's initial "
      "configuration to the stated desired end-effector pose, K_v = K_omega = 1, 20 s, on the "
      "MuJoCo test-bed at 1 kHz";
  s.source = "<builtin>";

  // Satellite of section 4.2: 100 kg, principal moments 2.83, 6.08, 7.42 kg m^2, products of
  // inertia zero; arm base at the CoM (r_q = 0), rotated +90 deg about the satellite's y axis
  // (the mounting is not stated by the paper; see docs/conventions.md).
  s.robot = builtin::kIiwa14Paper;
  s.system.satellite = builtin::paper_satellite();
  s.system.arm = builtin::iiwa14_paper();  // the robot named by s.robot
  s.system.gravity_ine.setZero();  // orbit (section 2.1)

  const builtin::PaperScenario paper = builtin::paper_scenario();
  s.theta_initial = paper.theta_initial;  // rad, paper's Table 1 convention
  // Satellite CoM at the inertial origin, attitude = inertial frame, everything at rest.
  s.satellite_initial.r_s_ine.setZero();
  s.satellite_initial.R_ine_sat.setIdentity();
  // Constant desired end-effector pose in the inertial frame (ZYX Euler angles in the paper).
  s.r_ee_desired_ine = paper.r_ee_desired_ine;
  s.R_ine_ee_desired = matrix_from_euler_zyx(paper.Theta_ee_desired_ine);

  // Outer loop: K_v = K_omega = identity (eq. 10); the other options keep their defaults (no
  // integral or derivative terms, damped least squares only near a singularity).
  s.controller = ControllerOptions{};
  s.controller.K_v = Vector3d::Constant(paper.K_v);
  s.controller.K_omega = Vector3d::Constant(paper.K_omega);

  s.plant = PlantOptions{};
  s.testbed = TestbedOptions{};
  s.testbed.kind = TestbedKind::Mujoco;
  s.faults = FaultOptions{};  // an ideal loop; scenarios/paper_latency.yaml adds the paper's
  s.output = OutputOptions{};
  s.output.directory = "out";

  s.duration = paper.duration;  // 20 s
  s.control_period = 0.001;     // 1 kHz (FRI's fastest rate; the paper's loop ran at ~40 Hz)
  s.seed = 1;
  return s;
}

}  // namespace spacehil
