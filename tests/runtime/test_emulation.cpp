// Microgravity emulation in the loop (runtime/emulation.hpp, docs/emulation.md), on the ideal
// robot: with no external torque the emulated arm is the pure free-floating simulation (eq. 4
// integrated here on its own, with the same integrator and the space controller's law written
// out here), its momentum is conserved to the integrator's order, the robot follows the emulated
// joints, an emulated arm that would leave its limits stops the run cleanly, and the cycles
// allocate nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "spacehil/dynamics/floating_state.hpp"
#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/robot/ideal_robot.hpp"
#include "spacehil/runtime/hil_loop.hpp"
#include "support/allocation_counter.hpp"
#include "support/logged_run.hpp"

using namespace spacehil;

namespace {

// The paper's arm and satellite, emulated on the ideal robot.
Scenario emulation_scenario(const std::string& emulation_yaml, double duration = 2.0) {
  return test::emulation_test_scenario("kind: ideal", emulation_yaml, duration);
}

using EmuRun = test::LoggedRun;

EmuRun run(const Scenario& sc) {
  IdealRobot robot(sc.system.arm, sc.theta_initial);
  return test::run_logged(sc, robot);
}

// Eq. 4 by itself: the free-floating system from rest at the scenario's initial state (or with
// the initial joint rates and eq. 7's satellite velocity), the Jacobian-transpose law held
// over each period, integrated with the given fixed-step method in `substeps` steps.
std::vector<StateVector> pure_simulation(const Scenario& sc, int cycles) {
  const SystemModel& m = sc.system;
  const int n = m.arm.n;
  const EmulationOptions& e = sc.emulation;
  FloatingDynamics dyn(m);
  FixedStepIntegrator integ(e.integrator);
  Data d(m);
  VectorV q_v = VectorV::Zero(6 + n);
  if (e.dtheta_initial.size() == n) {
    compute_model_plant(m, d, sc.satellite_initial, sc.theta_initial);
    q_v.tail(n) = e.dtheta_initial;
    q_v.head<6>() = -solve_H2(d, d.H3 * e.dtheta_initial);
  }
  StateVector x;
  pack_floating_state(sc.satellite_initial, sc.theta_initial, q_v, x);
  std::vector<StateVector> out{x};
  const double T = sc.control_period;
  for (int k = 0; k < cycles; ++k) {
    SatellitePose pose;
    VectorJ theta;
    unpack_floating_state(x, n, pose, theta, q_v);
    VectorJ tau = VectorJ::Zero(n);
    if (e.controller == EmulationController::JacobianTranspose) {
      compute_model_plant(m, d, pose, theta);
      const EndEffectorState& ee = d.ee[0];
      Vector6d err;
      err.head<3>() = sc.r_ee_desired_ine - ee.r_ee_ine;
      const Eigen::AngleAxisd aa(sc.R_ine_ee_desired * ee.R_ine_ee.transpose());
      err.tail<3>() = aa.angle() * aa.axis();
      const VectorJ dtheta = q_v.tail(n);
      const Vector6d twist = ee.J_d * dtheta;
      Vector6d F;
      F << e.K_position * err.head<3>() - e.D_position * twist.head<3>(),
          e.K_orientation * err.tail<3>() - e.D_orientation * twist.tail<3>();
      tau = ee.J_d.transpose() * F - e.joint_damping * dtheta;
    }
    dyn.tau_m = tau;
    integ.integrate(dyn, 0.0, T, x, T / e.substeps, NormalizeAttitude{});
    out.push_back(x);
  }
  return out;
}

Vector6d momentum_of(const LogRecord& r) {
  Vector6d h;
  for (int i = 0; i < 6; ++i) h[i] = r.emulation_momentum[static_cast<std::size_t>(i)];
  return h;
}

double max_joint_difference(const LogRecord& r, const StateVector& x, int n) {
  double worst = 0.0;
  for (int i = 0; i < n; ++i)
    worst = std::max(worst, std::fabs(r.theta_emulated[static_cast<std::size_t>(i)] -
                                      x[floating_index::kJoints + i]));
  return worst;
}

}  // namespace

// The Jacobian-transpose space controller toward the paper's desired pose, no external torque:
// the emulated joints and satellite pose equal eq. 4 integrated on its own with the same law,
// integrator and step (the same arithmetic, so to round-off), and the robot follows the emulated
// joints exactly (the ideal robot integrates the velocity command over the period).
TEST(Emulation, WithoutExternalTorqueEqualsThePureFreeFloatingSimulation) {
  Scenario sc = emulation_scenario("  controller: jt\n  external_torque: none\n");
  const int n = sc.system.arm.n;
  const EmuRun r = run(sc);
  ASSERT_EQ(r.summary.status, RunStatus::Completed) << r.summary.message;
  const auto cycles = static_cast<int>(r.log.size()) - 1;
  const std::vector<StateVector> pure = pure_simulation(sc, cycles);
  double worst_joint = 0.0, worst_sat = 0.0, worst_follow = 0.0, moved = 0.0;
  for (int k = 0; k <= cycles; ++k) {
    const LogRecord& rec = r.log[static_cast<std::size_t>(k)];
    worst_joint = std::max(worst_joint, max_joint_difference(rec, pure[k], n));
    for (int i = 0; i < 3; ++i)
      worst_sat = std::max(worst_sat, std::fabs(rec.r_s_ine[i] - pure[k][i]));
    for (int i = 0; i < n; ++i) {
      const auto j = static_cast<std::size_t>(i);
      worst_follow = std::max(worst_follow, std::fabs(rec.theta_measured[j] - rec.theta_emulated[j]));
      moved = std::max(moved, std::fabs(rec.theta_emulated[j] - sc.theta_initial[i]));
    }
  }
  EXPECT_GT(moved, 0.02) << "the space controller should move the arm";
  EXPECT_LT(worst_joint, 1e-12);
  EXPECT_LT(worst_sat, 1e-12);
  EXPECT_LT(worst_follow, 1e-12);
  // The law converges toward the desired pose: the error shrinks.
  const auto err = [](const LogRecord& rec) {
    return std::sqrt(rec.error[0] * rec.error[0] + rec.error[1] * rec.error[1] + rec.error[2] * rec.error[2]);
  };
  EXPECT_LT(err(r.log.back()), 0.8 * err(r.log.front()));
}

// A limp arm set moving (initial joint rates, eq. 7's satellite velocity: zero momentum):
// eq. 4 conserves the momentum, RK4 to its order. At the loop's 1 ms step and these rates
// RK4's error is below round-off (drift ~1e-14 of the momentum scale |H3 dtheta| over 3 s);
// at a 20 ms step it shows, and halving the step shrinks it about 16-fold.
TEST(Emulation, PassiveArmConservesMomentumToTheIntegratorsOrder) {
  const std::string yaml = "  controller: passive\n  external_torque: none\n"
                           "  dtheta_initial_deg_s: [20, -15, 25, 30, -20, 40, -60]\n";
  auto drift = [&](double period, int substeps, double duration) {
    Scenario sc = emulation_scenario(yaml + "  substeps: " + std::to_string(substeps) + "\n", duration);
    sc.control_period = period;
    const EmuRun r = run(sc);
    EXPECT_EQ(r.summary.status, RunStatus::Completed) << r.summary.message;
    double worst = 0.0;
    const Vector6d h0 = momentum_of(r.log.front());
    for (const LogRecord& rec : r.log) worst = std::max(worst, (momentum_of(rec) - h0).norm());
    EXPECT_LT(h0.norm(), 1e-12);  // eq. 7's satellite velocity: zero momentum
    return worst;
  };
  // The momentum scale: the arm's own part H3 dtheta at the start.
  Scenario sc = emulation_scenario(yaml);
  Data d(sc.system);
  compute_model_plant(sc.system, d, sc.satellite_initial, sc.theta_initial);
  const double scale = (d.H3 * sc.emulation.dtheta_initial).norm();
  const double fine = drift(0.001, 1, 1.0);
  const double coarse1 = drift(0.02, 1, 1.0), coarse2 = drift(0.02, 2, 1.0);
  std::printf("momentum drift over 1 s: %.3e at 1 ms; %.3e at 20 ms, %.3e at 10 ms; scale %.3e\n",
              fine, coarse1, coarse2, scale);
  EXPECT_LT(fine, 1e-12 * scale);
  EXPECT_GT(coarse1, 100.0 * fine);  // the integrator's error, not round-off
  EXPECT_GT(coarse1 / coarse2, 10.0);  // 4th order: 16
}

TEST(Emulation, AnArmBeyondItsVelocityLimitStopsTheRobot) {
  // Joint 7 set spinning at 90 % of its limit, the limit taken at 50 %: stopped at once.
  Scenario sc = emulation_scenario("  controller: passive\n  external_torque: none\n"
                                   "  dtheta_initial_deg_s: [0, 0, 0, 0, 0, 0, 120]\n"
                                   "  velocity_limit_fraction: 0.5\n");
  const EmuRun r = run(sc);
  EXPECT_EQ(r.summary.status, RunStatus::SafetyStop);
  EXPECT_EQ(r.summary.emulation_limit, EmulationLimit::Velocity);
  EXPECT_NE(r.summary.message.find("joint 7"), std::string::npos) << r.summary.message;
  EXPECT_NE(r.summary.message.find("robot stopped"), std::string::npos) << r.summary.message;
  EXPECT_LT(r.log.size(), 5u);
}

TEST(Emulation, AnArmLeavingTheWorkspaceStopsTheRobot) {
  Scenario sc = emulation_scenario("  controller: jt\n  external_torque: none\n"
                                   "  workspace_radius_m: 0.5\n");
  const EmuRun r = run(sc);
  EXPECT_EQ(r.summary.status, RunStatus::SafetyStop);
  EXPECT_EQ(r.summary.emulation_limit, EmulationLimit::Workspace);
  EXPECT_NE(r.summary.message.find("workspace_radius_m"), std::string::npos) << r.summary.message;
}

// external_torque: fri on a robot that sends no external torque (the parser allows the key only
// with an FRI robot; an FRI message may still lack the field): a stop, not a silent zero that
// would emulate free space while something pushes the arm.
TEST(Emulation, ARobotReportingNoExternalTorqueStopsTheRobot) {
  Scenario sc = emulation_scenario("  controller: jt\n  external_torque: none\n");
  sc.emulation.external = ExternalTorqueSource::Robot;  // the ideal robot reports none
  const EmuRun r = run(sc);
  EXPECT_EQ(r.summary.status, RunStatus::SafetyStop);
  EXPECT_EQ(r.summary.emulation_limit, EmulationLimit::NoExternalTorque);
  EXPECT_NE(r.summary.message.find("external_torque is fri"), std::string::npos) << r.summary.message;
  EXPECT_NE(r.summary.message.find("robot stopped"), std::string::npos) << r.summary.message;
  EXPECT_LT(r.log.size(), 3u);
}

TEST(Emulation, ScenarioKeysRoundTripAndBadOnesAreNamed) {
  Scenario sc = emulation_scenario("  controller: jt\n  passivity: controller\n"
                                   "  sensing_delay_ms: 5\n  command_delay_ms: 25\n");
  EXPECT_EQ(sc.emulation.sensing_delay_cycles, 5);
  EXPECT_EQ(sc.emulation.command_delay_cycles, 25);
  const Scenario again = io::load_scenario_string(io::scenario_to_yaml(sc), "<again>");
  EXPECT_EQ(again.emulation.command_delay_cycles, 25);
  EXPECT_EQ(again.emulation.passivity, PassivityMode::ObserverController);
  EXPECT_EQ(again.emulation.controller, EmulationController::JacobianTranspose);
  try {
    emulation_scenario("  sensing_delay_ms: 2.5\n");
    FAIL() << "a delay of half a period was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("emulation.sensing_delay_ms"), std::string::npos) << e.what();
  }
  try {
    emulation_scenario("  controller: pid\n");
    FAIL() << "an unknown controller was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("emulation.controller"), std::string::npos) << e.what();
  }
}

TEST(Emulation, TheCyclesAllocateNothing) {
  ASSERT_TRUE(test::allocation_counter_works());
  auto allocations = [](double duration) {
    Scenario sc = emulation_scenario("  controller: jt\n  passivity: controller\n  external_cutoff_hz: 30\n"
                                     "  compensation: gravity\n"
                                     "  sensing_delay_ms: 3\n  command_delay_ms: 2\n",
                                     duration);
    // The ideal robot measures no torque: without gravity the gravity compensation's estimate
    // is zero, and every path of the cycle runs (the full inverse dynamics' on the MuJoCo
    // test-bed: tests/validation/test_emulation_contact.cpp).
    sc.testbed.gravity_world.setZero();
    IdealRobot robot(sc.system.arm, sc.theta_initial);
    long n = 0;
    const EmuRun r = test::run_logged(sc, robot, &n);
    EXPECT_EQ(r.summary.status, RunStatus::Completed) << r.summary.message;
    return n;
  };
  EXPECT_EQ(allocations(0.5), allocations(2.0));
}
