// The emulation's torques for a robot in FRI's TORQUE mode (runtime/emulation_torque.hpp): the
// ground arm's inverse dynamics along the emulated motion. Checked against MuJoCo: a fixed-base
// arm in MuJoCo (no gravity, as the robot's controller compensates it) under those torques alone,
// held over each period, follows the emulated free-floating arm's joints; and the loop that
// computes them allocates nothing.
#include <gtest/gtest.h>

#include <cstdio>

#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/mujoco/mujoco_model.hpp"
#include "spacehil/robot/ideal_robot.hpp"
#include "spacehil/runtime/emulation.hpp"
#include "spacehil/runtime/emulation_torque.hpp"
#include "support/allocation_counter.hpp"
#include "support/logged_run.hpp"

using namespace spacehil;

namespace {

// The paper's arm emulated on the ideal robot under the Jacobian-transpose law, no external torque.
Scenario torque_mode_scenario(double duration) {
  Scenario sc = test::emulation_test_scenario("kind: ideal", "  controller: jt\n  external_torque: none\n", duration);
  sc.fri.command_mode = FriCommandMode::Torque;
  return sc;
}

}  // namespace

TEST(EmulationTorque, TheFeedforwardMovesAMujocoGroundArmAlongTheEmulatedJoints) {
  const Scenario sc = torque_mode_scenario(1.0);
  const double T = sc.control_period;
  const int n = sc.system.arm.n;
  Emulation e(sc, T);
  e.reset(sc.satellite_initial, sc.theta_initial);
  EmulationTorqueFeedforward ff(sc);
  FixedBaseModel ground = emulation_ground_model(sc);
  ground.gravity_ine.setZero();
  mujoco::MjcfOptions mo;
  const int substeps = 10;
  mo.timestep = T / substeps;
  mo.integrator = "RK4";
  mujoco::MujocoModel mj(ground, mo);
  mj.set_state(sc.theta_initial, VectorJ::Zero(n));
  RobotState rs;
  rs.theta_measured = sc.theta_initial;
  rs.theta_commanded = sc.theta_initial;
  rs.tau_measured = VectorJ::Zero(n);
  ControllerOutput ctrl;
  ctrl.dtheta_desired.setZero(n);
  double worst = 0.0, travel = 0.0;
  const int cycles = static_cast<int>(sc.duration / T);
  for (int k = 0; k < cycles; ++k) {
    rs.t = k * T;
    ASSERT_TRUE(e.step(rs, sc.target(0), ctrl)) << e.limit_message(rs.t);
    const VectorJ& tau = ff.update(e, T);
    for (int i = 0; i < n; ++i) mj.data()->qfrc_applied[i] = tau[i];
    for (int s = 0; s < substeps; ++s) mj.step();
    for (int i = 0; i < n; ++i) {
      worst = std::max(worst, std::abs(mj.data()->qpos[i] - e.theta()[i]));
      travel = std::max(travel, std::abs(e.theta()[i] - sc.theta_initial[i]));
    }
    rs.theta_measured = e.theta();
  }
  std::printf("MuJoCo ground arm under the feed-forward vs the emulated joints over %.1f s: max %.2e rad "
              "(largest joint travel %.3f rad)\n", sc.duration, worst, travel);
  EXPECT_GT(travel, 0.02) << "the emulated arm should move";
  // Open loop over 1000 periods: the midpoint rule's error per period, O(T^3), accumulates.
  EXPECT_LT(worst, 1e-4 * travel);
}

TEST(EmulationTorque, TheLoopInTorqueModeAllocatesNothing) {
  ASSERT_TRUE(test::allocation_counter_works());
  auto allocations = [](double duration) {
    const Scenario sc = torque_mode_scenario(duration);
    IdealRobot robot(sc.system.arm, sc.theta_initial);
    long n = 0;
    const test::LoggedRun r = test::run_logged(sc, robot, &n);
    EXPECT_EQ(r.summary.status, RunStatus::Completed) << r.summary.message;
    return n;
  };
  EXPECT_EQ(allocations(0.5), allocations(2.0));
}

// What torque mode cannot do is refused when the scenario is read, naming the key.
TEST(EmulationTorque, ScenariosTheTorqueModeCannotRunAreRefused) {
  const std::string base = "name: t\ntestbed: {kind: mujoco}\ncontrol_period_s: 0.001\n";
  auto refusal = [&](const std::string& yaml) {
    try {
      io::load_scenario_string(base + yaml, "<test>");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refusal("fri: {command_mode: torque}\nemulation: {controller: jt}\n").find("emulation.external_torque: must be fri"),
            std::string::npos);
  EXPECT_NE(refusal("fri: {command_mode: torque}\nemulation: {external_torque: fri, command_delay_ms: 2}\n")
                .find("emulation.command_delay_ms: must be 0"),
            std::string::npos);
  EXPECT_NE(refusal("fri: {command_mode: torque, joint_torque_Nm: [0, 0, 0, 5, 0, 0, 0]}\nemulation: {external_torque: fri}\n")
                .find("joint_torque_Nm cannot be combined with an emulation"),
            std::string::npos);
  EXPECT_NE(refusal("fri: {command_mode: wrench}\nemulation: {external_torque: fri}\n").find("not wrench"), std::string::npos);
  EXPECT_EQ(refusal("fri: {command_mode: torque}\nemulation: {external_torque: fri}\n"), "accepted");
}
