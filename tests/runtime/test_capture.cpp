// The capture of a tumbling target in the loop (runtime/capture.hpp) on the ideal robot: the
// shipped example targets are captured and detumbled, the momentum of servicer + target (from
// an evaluation of eq. 6 of the capture's own, not the plant's stored value) is the same before
// and after the grasp, a target spinning too fast ends in a clean abort with the arm at rest,
// the loop allocates nothing per cycle, and prediction over the loop's delay reduces the
// tracking error under the paper's 25 ms loop with long iterations.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/robot/ideal_robot.hpp"
#include "spacehil/runtime/hil_loop.hpp"
#include "support/allocation_counter.hpp"

using namespace spacehil;
namespace fs = std::filesystem;

namespace {

fs::path repo_root() { return fs::path(__FILE__).parent_path().parent_path().parent_path(); }

Scenario shipped(const std::string& name) {
  return io::load_scenario_file((repo_root() / "scenarios/capture" / (name + ".yaml")).string());
}

struct CaptureRun {
  RunSummary summary;
  std::vector<LogRecord> log;
};

CaptureRun run(const Scenario& sc) {
  CaptureRun r;
  r.log.reserve(static_cast<std::size_t>(sc.duration / sc.control_period) + 10);
  IdealRobot robot(sc.system.arm, sc.theta_initial);
  SimulatedTimePacer pacer(robot);
  LoopOptions opt;
  opt.log = [&](const LogRecord& rec) {
    r.log.push_back(rec);
    return true;
  };
  r.summary = run_hil_loop(sc, robot, pacer, opt);
  return r;
}

Vector6d momentum_of(const LogRecord& r) {
  Vector6d h;
  for (int i = 0; i < 6; ++i) h[i] = r.momentum[static_cast<std::size_t>(i)];
  return h;
}

class ShippedTarget : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedTarget, IsCapturedAndDetumbledOnTheIdealRobot) {
  const Scenario sc = shipped(GetParam());
  ASSERT_EQ(sc.testbed.kind, TestbedKind::Ideal);
  const CaptureRun r = run(sc);
  const CaptureOutcome& c = r.summary.capture;
  ASSERT_EQ(r.summary.status, RunStatus::Completed) << r.summary.message;
  EXPECT_TRUE(c.enabled);
  EXPECT_TRUE(c.grasped) << to_string(c.final_phase) << " " << to_string(c.abort_reason);
  EXPECT_TRUE(c.success) << "excursion " << c.attitude_excursion;
  EXPECT_EQ(c.final_phase, CapturePhase::Done);
  // Momentum across the grasp: each side evaluated from the state (eq. 6 plus the free body).
  const double h = c.momentum_before.norm();
  ASSERT_GT(h, 1e-3);  // the target brings real momentum
  EXPECT_LT((c.momentum_after - c.momentum_before).norm(), 1e-9 * h);
  // (Kinetic energy is not conserved: the joints keep their commanded rates through the grasp,
  // so the motors do work; the report shows it.)
  // The grasp happened within the tolerances: the logged cycle of the grasp says so.
  bool seen = false;
  for (const LogRecord& rec : r.log) {
    if (rec.capture_phase != static_cast<std::uint32_t>(CapturePhase::Grasp)) continue;
    seen = true;
    const Vector3d dp(rec.capture_pose_error[0], rec.capture_pose_error[1],
                      rec.capture_pose_error[2]);
    EXPECT_LE(dp.norm(), sc.capture.grasp_position_tolerance);
  }
  EXPECT_TRUE(seen);
  // Momentum stays conserved from the grasp to the end while the arm decelerates.
  const Vector6d h_end = momentum_of(r.log.back());
  EXPECT_LT((h_end - c.momentum_before).norm(), 1e-9 * h);
  // Detumbled: at rest relative to the servicer, the arm stopped.
  EXPECT_LT(c.residual_relative_rate, 1e-6);
  for (int i = 0; i < sc.system.arm.n; ++i)
    EXPECT_EQ(r.log.back().dtheta_desired[static_cast<std::size_t>(i)], 0.0);
  // What is left is the stack's rotation: the target's angular momentum shared by all.
  EXPECT_GT(c.residual_stack_rate, 0.0);
  EXPECT_LT(c.time_to_grasp, sc.capture.timeout);
}

INSTANTIATE_TEST_SUITE_P(Examples, ShippedTarget,
                         ::testing::Values("major_axis_spin", "flat_spin",
                                           "intermediate_axis_nutation"));

TEST(Capture, TooFastATargetEndsInACleanAbortWithTheArmAtRest) {
  const Scenario sc = shipped("too_fast");
  const CaptureRun r = run(sc);
  const CaptureOutcome& c = r.summary.capture;
  EXPECT_EQ(r.summary.status, RunStatus::Completed) << r.summary.message;
  EXPECT_NE(r.summary.message.find("aborted"), std::string::npos) << r.summary.message;
  EXPECT_FALSE(c.grasped);
  EXPECT_FALSE(c.success);
  EXPECT_EQ(c.final_phase, CapturePhase::Aborted);
  EXPECT_NE(c.abort_reason, CaptureAbort::None);
  // The retreat brought every joint to rest at no more than the configured deceleration.
  const LogRecord& last = r.log.back();
  for (int i = 0; i < sc.system.arm.n; ++i) {
    EXPECT_EQ(last.dtheta_desired[static_cast<std::size_t>(i)], 0.0);
    EXPECT_LT(std::fabs(last.dtheta_estimated[static_cast<std::size_t>(i)]), 1e-3);
  }
  double worst = 0.0;
  bool retreating = false;
  for (std::size_t k = 1; k < r.log.size(); ++k) {
    retreating = retreating || r.log[k].capture_phase == static_cast<std::uint32_t>(CapturePhase::Retreat);
    if (!retreating) continue;
    for (int i = 0; i < sc.system.arm.n; ++i)
      worst = std::max(worst, std::fabs(r.log[k].dtheta_desired[static_cast<std::size_t>(i)] -
                                        r.log[k - 1].dtheta_desired[static_cast<std::size_t>(i)]) /
                                  sc.control_period);
  }
  EXPECT_TRUE(retreating);
  EXPECT_LE(worst, sc.capture.joint_deceleration * (1 + 1e-9));
}

// Detumbling within the joint torque limits: the torques a detumble demands of the servicer +
// target (eq. 4) are checked against the arm's limits. An aggressive deceleration (a stop in
// 1 ms cycle) demands more than the arm can give; unlimited, the outcome says so, limited to
// half the limits, the ramp slows down, stays within them and still ends in done.
TEST(Capture, AnAggressiveDetumbleIsLimitedToTheJointTorques) {
  Scenario sc = shipped("major_axis_spin");
  sc.control_period = 0.001;               // a 1 kHz loop
  sc.capture.joint_deceleration = 1000.0;  // rad/s^2: every rate to zero in a cycle
  sc.capture.detumble_torque_fraction = 0.0;  // not limited
  const CaptureRun wild = run(sc);
  ASSERT_TRUE(wild.summary.capture.grasped);
  std::printf("[capture] detumble in one cycle: peak torque ratio %.2f\n",
              wild.summary.capture.detumble_torque_ratio);
  EXPECT_GT(wild.summary.capture.detumble_torque_ratio, 1.0);
  EXPECT_EQ(wild.summary.capture.detumble_limited_cycles, 0u);

  sc.capture.detumble_torque_fraction = 0.5;
  const CaptureRun tame = run(sc);
  const CaptureOutcome& c = tame.summary.capture;
  std::printf("[capture] limited to 0.5: peak torque ratio %.3f, %llu limited cycles, done at %.2f s\n",
              c.detumble_torque_ratio, static_cast<unsigned long long>(c.detumble_limited_cycles),
              c.time_to_done);
  EXPECT_EQ(c.final_phase, CapturePhase::Done);
  EXPECT_TRUE(c.success);
  EXPECT_GT(c.detumble_limited_cycles, 0u);
  EXPECT_LE(c.detumble_torque_ratio, 0.5 + 1e-9);
  EXPECT_GT(c.detumble_torque_ratio, 0.1);  // it did use what it was allowed
  EXPECT_GT(c.time_to_done, wild.summary.capture.time_to_done);

  // The shipped deceleration stays far inside the limits (the examples are not limited).
  const CaptureRun plain = run(shipped("major_axis_spin"));
  EXPECT_GT(plain.summary.capture.detumble_torque_ratio, 0.0);
  EXPECT_LT(plain.summary.capture.detumble_torque_ratio, 1.0);
  EXPECT_EQ(plain.summary.capture.detumble_limited_cycles, 0u);
}

TEST(Capture, TheCyclesAllocateNothing) {
  ASSERT_TRUE(test::allocation_counter_works());
  auto allocations = [](double duration) {
    Scenario sc = shipped("flat_spin");
    sc.duration = duration;  // both end before the capture is done: the same set-up and end
    IdealRobot robot(sc.system.arm, sc.theta_initial);
    SimulatedTimePacer pacer(robot);
    std::vector<LogRecord> log;
    log.reserve(4000);
    LoopOptions opt;
    opt.log = [&log](const LogRecord& rec) {
      log.push_back(rec);
      return true;
    };
    RunSummary s;
    const long n = test::heap_allocations_during([&] { s = run_hil_loop(sc, robot, pacer, opt); });
    EXPECT_NE(log.back().capture_phase, 0u);
    return n;
  };
  // 1 s (approach) against 7.3 s (through synchronise, final approach and the grasp).
  const long a = allocations(1.0), b = allocations(7.35);
  EXPECT_EQ(a, b);
}

// The paper's 25 ms loop with long iterations (scenarios/paper_latency.yaml's fault profile)
// and a command delay of two cycles, on a 6 deg/s flat spin: the error to the moving stand-off
// pose in the steady synchronised phase, with the prediction over the delay and without.
// (With the fixture's twist as feed-forward the lag is already small; what prediction buys is
// the rest, measured here and in docs/capture.md.)
TEST(Capture, PredictionReducesTheTrackingErrorUnderThePapersLoop) {
  auto tracking = [](bool predict) {
    Scenario sc = shipped("flat_spin");
    sc.target_body.omega_body = Vector3d(0.0, 6.0 * 3.14159265358979 / 180.0, 0.0);
    sc.control_period = 0.025;
    sc.faults.profile = FaultProfile::Paper;
    sc.faults.command_delay_cycles = 2;
    sc.faults.long_iteration_probability = 0.01;
    sc.faults.long_iteration_min = 0.05;
    sc.faults.long_iteration_max = 0.3;
    sc.capture.predict = predict;
    sc.capture.prediction = -1.0;  // automatic: half a period plus the command delay
    sc.capture.sync_time = 8.0;    // a long synchronised phase to measure the lag on
    sc.capture.lost_position = 0.2;
    sc.duration = 6.0;
    const CaptureRun r = run(sc);
    EXPECT_EQ(r.summary.status, RunStatus::Completed) << r.summary.message;
    double sum = 0.0;
    int n = 0;
    for (const LogRecord& rec : r.log) {
      if (rec.t < 3.0 || rec.capture_phase != static_cast<std::uint32_t>(CapturePhase::Synchronise))
        continue;
      const Matrix3d R_f = matrix_from_euler_zyx(
          Vector3d(rec.Theta_fixture_ine[0], rec.Theta_fixture_ine[1], rec.Theta_fixture_ine[2]));
      const Vector3d e = Vector3d(rec.capture_pose_error[0], rec.capture_pose_error[1],
                                  rec.capture_pose_error[2]) - rec.standoff * R_f.col(2);
      sum += e.squaredNorm();
      ++n;
    }
    EXPECT_GT(n, 100);
    return std::sqrt(sum / std::max(1, n));
  };
  const double with = tracking(true), without = tracking(false);
  std::printf("steady tracking error (rms): %.4f mm with prediction, %.4f mm without\n",
              with * 1e3, without * 1e3);
  EXPECT_GT(without, 1e-4);  // there is a lag to remove
  EXPECT_LT(with, 0.95 * without);
}

// Bad capture keys get file:line: key: reason, and a scenario written out reads back the same.
TEST(CaptureScenario, KeysAreCheckedAndRoundTrip) {
  auto error_of = [](const std::string& yaml) {
    try {
      io::load_scenario_string(yaml, "capture.yaml");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string e = error_of("target:\n  mass_kg: 10\n  spin_deg_s: [0, 0, 1]\n");
  EXPECT_NE(e.find("capture.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("target.spin_deg_s"), std::string::npos) << e;
  e = error_of("target:\n  mass_kg: -1\n");
  EXPECT_NE(e.find("capture.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("target.mass_kg"), std::string::npos) << e;
  e = error_of("capture:\n  standoff_m: 0.1\n");
  EXPECT_NE(e.find("needs a target"), std::string::npos) << e;
  e = error_of("target: {mass_kg: 5}\ncapture:\n  lost_position_m: 0.001\n");
  EXPECT_NE(e.find("capture.lost_position_m"), std::string::npos) << e;
  e = error_of("target: {mass_kg: 5}\ncapture:\n  detumble_torque_fraction: -0.5\n");
  EXPECT_NE(e.find("capture.detumble_torque_fraction"), std::string::npos) << e;

  Scenario a = shipped("intermediate_axis_nutation");
  a.capture.detumble_torque_fraction = 0.7;
  const Scenario b = io::load_scenario_string(io::scenario_to_yaml(a), "again.yaml");
  EXPECT_TRUE(b.target_body.enabled);
  EXPECT_EQ(b.target_body.mass, a.target_body.mass);
  EXPECT_LT((b.target_body.omega_body - a.target_body.omega_body).norm(), 1e-15);
  EXPECT_LT((b.target_body.R_ine_body - a.target_body.R_ine_body).norm(), 1e-15);
  EXPECT_LT((b.target_body.r_body_fixture - a.target_body.r_body_fixture).norm(), 1e-15);
  EXPECT_EQ(b.capture.attitude_excursion_limit, a.capture.attitude_excursion_limit);
  EXPECT_EQ(b.capture.standoff, a.capture.standoff);
  EXPECT_EQ(b.capture.detumble_torque_fraction, 0.7);
}

}  // namespace
