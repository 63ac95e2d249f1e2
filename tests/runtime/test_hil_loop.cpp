// The HIL loop end to end with the ideal robot: the law's analytic behaviour, momentum
// conservation of the modelled system from the log, limits, faults, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/robot/ideal_robot.hpp"
#include "spacehil/runtime/hil_loop.hpp"

using namespace spacehil;

namespace {

Scenario ideal_paper(double K, OrientationError kind) {
  Scenario sc;
  sc.system = builtin::paper_system();
  const auto p = builtin::paper_scenario();
  sc.theta_initial = p.theta_initial;
  sc.r_ee_desired_ine = p.r_ee_desired_ine;
  sc.R_ine_ee_desired = matrix_from_euler_zyx(p.Theta_ee_desired_ine);
  sc.controller.K_v = Vector3d::Constant(K);
  sc.controller.K_omega = Vector3d::Constant(K);
  sc.controller.orientation_error = kind;
  sc.controller.pseudo_inverse = PseudoInverse::Exact;
  sc.controller.velocity_limit_fraction = 1e9;  // the analytic case has no limits
  sc.controller.joint_limit_margin = 0.0;
  sc.testbed.kind = TestbedKind::Ideal;
  sc.duration = 4.0;
  sc.control_period = 0.001;
  return sc;
}

struct LoopRun {
  RunSummary summary;
  std::vector<LogRecord> log;
};

LoopRun run(const Scenario& sc, SimulatedRobot& robot) {
  LoopRun r;
  r.log.reserve(static_cast<std::size_t>(sc.duration / sc.control_period) + 10);
  LoopOptions opt;
  opt.log = [&](const LogRecord& rec) {
    r.log.push_back(rec);
    return true;
  };
  SimulatedTimePacer pacer(robot);
  r.summary = run_hil_loop(sc, robot, pacer, opt);
  return r;
}

LoopRun run_ideal(const Scenario& sc) {
  IdealRobot robot(sc.system.arm, sc.theta_initial);
  return run(sc, robot);
}

double angle_error(const LogRecord& r) {
  const Matrix3d R_act = matrix_from_euler_zyx({r.Theta_ee_ine[0], r.Theta_ee_ine[1], r.Theta_ee_ine[2]});
  const Matrix3d R_des =
      matrix_from_euler_zyx({r.Theta_ee_desired_ine[0], r.Theta_ee_desired_ine[1], r.Theta_ee_desired_ine[2]});
  return rotation_vector(R_des * R_act.transpose()).norm();
}

double pos_error(const LogRecord& r) {
  return std::sqrt(std::pow(r.r_ee_desired_ine[0] - r.r_ee_ine[0], 2) +
                   std::pow(r.r_ee_desired_ine[1] - r.r_ee_ine[1], 2) +
                   std::pow(r.r_ee_desired_ine[2] - r.r_ee_ine[2], 2));
}

}  // namespace

TEST(HilLoop, IdealRobotErrorDecaysExponentiallyWithRateK) {
  for (const double K : {1.0, 2.0}) {
    const LoopRun r = run_ideal(ideal_paper(K, OrientationError::RotationMatrix));
    ASSERT_EQ(r.summary.status, RunStatus::Completed) << r.summary.message;
    const double e0 = pos_error(r.log.front()), a0 = angle_error(r.log.front());
    for (const double t : {0.5, 1.0, 2.0}) {
      const LogRecord& rec = r.log[static_cast<std::size_t>(t / 0.001)];
      // Discrete law at period h: e_{k+1} = (1 - K h) e_k, i.e. exp(k ln(1 - K h)).
      const double expected = std::pow(1.0 - K * 0.001, t / 0.001);
      EXPECT_NEAR(pos_error(rec) / e0, expected, 0.01 * expected) << "K " << K << " t " << t;
      EXPECT_NEAR(angle_error(rec) / a0, expected, 0.01 * expected) << "K " << K << " t " << t;
    }
  }
}

TEST(HilLoop, PaperEulerErrorDecaysToo) {
  // Eq. 10 as printed: with a scalar gain the Euler-angle error decays like exp(-K t) as well.
  const LoopRun r = run_ideal(ideal_paper(1.0, OrientationError::EulerZyx));
  ASSERT_EQ(r.summary.status, RunStatus::Completed);
  auto dTheta = [](const LogRecord& x) {
    return Vector3d(x.Theta_ee_desired_ine[0] - x.Theta_ee_ine[0],
                    x.Theta_ee_desired_ine[1] - x.Theta_ee_ine[1],
                    x.Theta_ee_desired_ine[2] - x.Theta_ee_ine[2]).norm();
  };
  const double d0 = dTheta(r.log.front());
  const double expected = std::pow(1.0 - 0.001, 2000);
  EXPECT_NEAR(dTheta(r.log[2000]) / d0, expected, 0.01 * expected);
  EXPECT_LT(r.summary.final_position_error, 0.02 * pos_error(r.log.front()) + 1e-3);
}

TEST(HilLoop, SatelliteDriftsAndTheSystemCentreOfMassStaysPut) {
  // With zero momentum the system CoM cannot move: recompute it from the logged satellite
  // pose and joint angles with the dynamics core (independent of the plant's integration).
  Scenario sc = ideal_paper(1.0, OrientationError::RotationMatrix);
  const LoopRun r = run_ideal(sc);
  ASSERT_EQ(r.summary.status, RunStatus::Completed);
  EXPECT_GT(r.summary.satellite_drift, 1e-3);
  EXPECT_GT(r.summary.satellite_rotation, 1e-3);
  Data d(sc.system);
  auto com = [&](const LogRecord& x) {
    SatellitePose p;
    p.r_s_ine = {x.r_s_ine[0], x.r_s_ine[1], x.r_s_ine[2]};
    p.R_ine_sat = Eigen::Quaterniond(x.q_ine_sat[0], x.q_ine_sat[1], x.q_ine_sat[2], x.q_ine_sat[3]).toRotationMatrix();
    VectorJ th(7);
    for (int i = 0; i < 7; ++i) th[i] = x.theta_measured[static_cast<std::size_t>(i)];
    compute_model_plant(sc.system, d, p, th);
    return Vector3d(p.r_s_ine + d.c_sys);
  };
  const Vector3d c0 = com(r.log.front());
  double worst = 0;
  for (std::size_t k = 0; k < r.log.size(); k += 50) worst = std::max(worst, (com(r.log[k]) - c0).norm());
  std::cout << "satellite drift " << r.summary.satellite_drift * 1e3 << " mm, rotation "
            << r.summary.satellite_rotation * 180 / M_PI << " deg; system CoM moved " << worst << " m\n";
  EXPECT_LT(worst, 1e-9);
  // The logged satellite velocity of eq. 7 with the logged joint rates gives P = L = 0.
  const LogRecord& x = r.log[1000];
  SatellitePose p;
  p.r_s_ine = {x.r_s_ine[0], x.r_s_ine[1], x.r_s_ine[2]};
  p.R_ine_sat = Eigen::Quaterniond(x.q_ine_sat[0], x.q_ine_sat[1], x.q_ine_sat[2], x.q_ine_sat[3]).toRotationMatrix();
  VectorJ th(7);
  VectorV qv(13);
  for (int i = 0; i < 3; ++i) {
    qv[i] = x.v_s_ine[static_cast<std::size_t>(i)];
    qv[3 + i] = x.omega_s_ine[static_cast<std::size_t>(i)];
  }
  for (int i = 0; i < 7; ++i) {
    th[i] = x.theta_measured[static_cast<std::size_t>(i)];
    qv[6 + i] = x.dtheta_estimated[static_cast<std::size_t>(i)];
  }
  compute_model_plant(sc.system, d, p, th);
  EXPECT_LT(momentum(d, qv).norm(), 1e-9);
}

TEST(HilLoop, VelocityLimitsAreNeverExceeded) {
  Scenario sc = ideal_paper(1.0, OrientationError::EulerZyx);
  sc.controller.velocity_limit_fraction = 1.0;
  const LoopRun r = run_ideal(sc);
  ASSERT_EQ(r.summary.status, RunStatus::Completed);
  EXPECT_GT(r.summary.velocity_limited_cycles, 0u);  // the paper's start asks for 3.3x the limits
  for (const LogRecord& x : r.log)
    for (int i = 0; i < 7; ++i)
      EXPECT_LE(std::fabs(x.dtheta_desired[static_cast<std::size_t>(i)]),
                sc.system.arm.links[i].limits.velocity_max * (1 + 1e-12));
}

TEST(HilLoop, DeterministicForTheSameSeed) {
  Scenario sc = ideal_paper(1.0, OrientationError::EulerZyx);
  sc.faults.drop_probability = 0.1;
  sc.faults.command_delay_jitter_cycles = 3;
  sc.faults.long_iteration_probability = 0.01;
  sc.duration = 1.0;
  const LoopRun a = run_ideal(sc), b = run_ideal(sc);
  ASSERT_EQ(a.log.size(), b.log.size());
  for (std::size_t k = 0; k < a.log.size(); ++k) {
    LogRecord x = a.log[k], y = b.log[k];
    x.compute_time = y.compute_time = 0;  // wall-clock measurement
    ASSERT_EQ(std::memcmp(&x, &y, sizeof(LogRecord)), 0) << "cycle " << k;
  }
  sc.seed = 2;
  const LoopRun c = run_ideal(sc);
  EXPECT_NE(c.summary.dropped_commands, a.summary.dropped_commands);
}

TEST(HilLoop, FaultsAreInjectedAsConfigured) {
  Scenario sc = ideal_paper(1.0, OrientationError::EulerZyx);
  sc.duration = 0.5;
  // Every command lost: the robot never moves.
  sc.faults.drop_probability = 1.0;
  LoopRun r = run_ideal(sc);
  EXPECT_EQ(r.summary.dropped_commands, r.log.size());
  EXPECT_EQ(r.log.back().theta_measured, r.log.front().theta_measured);
  // A fixed delay of 5 cycles: the robot starts moving at cycle 6.
  sc.faults.drop_probability = 0.0;
  sc.faults.command_delay_cycles = 5;
  r = run_ideal(sc);
  EXPECT_EQ(r.log[5].theta_measured, r.log[0].theta_measured);
  EXPECT_NE(r.log[6].theta_measured, r.log[5].theta_measured);
  EXPECT_TRUE(r.log[3].faults & kFaultCommandDelayed);
  // Long iterations: the robot's clock jumps by more than a period, and it is counted.
  sc.faults.command_delay_cycles = 0;
  sc.faults.long_iteration_probability = 0.05;
  r = run_ideal(sc);
  EXPECT_GT(r.summary.long_iterations, 0u);
  int jumps = 0;
  for (std::size_t k = 1; k < r.log.size(); ++k) jumps += r.log[k].period > 0.01;
  EXPECT_EQ(static_cast<std::uint64_t>(jumps), r.summary.long_iterations);
}

namespace {
// A robot whose encoders fail (NaN) after some cycles.
class FailingRobot final : public SimulatedRobot {
 public:
  FailingRobot(const Arm& arm, const VectorJ& q0, int fail_after) : inner_(arm, q0), fail_after_(fail_after) {}
  int n() const override { return inner_.n(); }
  std::string name() const override { return "failing"; }
  RobotStatus read(RobotState& s) override {
    const RobotStatus st = inner_.read(s);
    if (++reads_ > fail_after_) s.theta_measured[2] = std::nan("");
    return st;
  }
  RobotStatus write(const RobotCommand& c) override { return inner_.write(c); }
  void stop() override {
    stopped = true;
    inner_.stop();
  }
  void advance(double dt) override { inner_.advance(dt); }
  bool stopped = false;

 private:
  IdealRobot inner_;
  int fail_after_;
  int reads_ = 0;
};
}  // namespace

TEST(HilLoop, NonFiniteMeasurementStopsSafely) {
  Scenario sc = ideal_paper(1.0, OrientationError::EulerZyx);
  sc.duration = 0.5;
  FailingRobot robot(sc.system.arm, sc.theta_initial, 100);
  const LoopRun r = run(sc, robot);
  EXPECT_EQ(r.summary.status, RunStatus::ControllerFault);
  EXPECT_NE(r.summary.message.find("non-finite"), std::string::npos) << r.summary.message;
  EXPECT_TRUE(robot.stopped);
  EXPECT_EQ(r.log.size(), 100u);  // everything up to the fault was logged
}
