// The loop's parts on their own: the fault-injecting robot decorator against a robot that
// records what reaches it, the pacers against the clock and the simulated time they pass, and
// the whole loop's heap use per cycle.
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <vector>

#include "spacehil/io/scenario_yaml.hpp"

#include "spacehil/robot/ideal_robot.hpp"
#include "spacehil/runtime/fault_injection.hpp"
#include "spacehil/runtime/hil_loop.hpp"
#include "spacehil/runtime/log_record.hpp"
#include "spacehil/runtime/pacing.hpp"
#include "spacehil/util/clock.hpp"
#include "support/allocation_counter.hpp"

using namespace spacehil;

namespace {

// Records every command that reaches it and all simulated time it is given.
class RecordingRobot final : public SimulatedRobot {
 public:
  int n() const override { return 7; }
  std::string name() const override { return "recording"; }
  RobotStatus read(RobotState&) override { return RobotStatus::Ok; }
  RobotStatus write(const RobotCommand& c) override {
    received.push_back(c.dtheta_desired[0]);
    return RobotStatus::Ok;
  }
  void stop() override {}
  void advance(double dt) override {
    advanced.push_back(dt);
    time += dt;
  }
  std::uint32_t flags() const override { return kFaultJointLimitMargin; }
  std::vector<double> received;
  std::vector<double> advanced;
  double time = 0.0;
};

RobotCommand command(double marker) {
  RobotCommand c;
  c.dtheta_desired = VectorJ::Zero(7);
  c.dtheta_desired[0] = marker;  // the cycle that sent it
  return c;
}

FaultSchedule none() { return fault_schedule(FaultOptions{}, 0.001); }

}  // namespace

TEST(FaultInjection, NoFaultsConfiguredMeansNoneScheduled) {
  EXPECT_FALSE(none().any());
  EXPECT_DOUBLE_EQ(none().loop_period, 0.001);
}

TEST(FaultInjection, PaperProfileRunsAtFortyHertzWithLongIterations) {
  FaultOptions f;
  f.profile = FaultProfile::Paper;
  FaultSchedule s = fault_schedule(f, 0.001);
  EXPECT_DOUBLE_EQ(s.loop_period, 0.025);
  EXPECT_GT(s.long_iteration_probability, 0.0);
  EXPECT_TRUE(s.any());
  f.long_iteration_probability = 0.2;  // the scenario's own probability wins
  EXPECT_DOUBLE_EQ(fault_schedule(f, 0.001).long_iteration_probability, 0.2);
}

TEST(FaultInjection, FixedDelayDeliversEachCommandThatManyCyclesLater) {
  RecordingRobot robot;
  SimulatedTimePacer pacer(robot);
  FaultSchedule s = none();
  s.command_delay_cycles = 3;
  FaultInjectingRobot faulty(robot, s, 1, pacer, 100);
  for (int k = 0; k < 10; ++k) {
    faulty.write(command(k));
    EXPECT_TRUE(faulty.flags() & kFaultCommandDelayed);
    EXPECT_TRUE(faulty.flags() & kFaultJointLimitMargin) << "the robot's own flags pass through";
  }
  // Cycles 0-2 send nothing (the robot keeps its previous command); cycle k sends k - 3.
  ASSERT_EQ(robot.received.size(), 7u);
  for (std::size_t i = 0; i < robot.received.size(); ++i)
    EXPECT_EQ(robot.received[i], static_cast<double>(i));
  EXPECT_EQ(faulty.counts().delayed_commands, 7u);
}

TEST(FaultInjection, DroppedCommandsNeverReachTheRobot) {
  RecordingRobot robot;
  SimulatedTimePacer pacer(robot);
  FaultSchedule s = none();
  s.drop_probability = 1.0;
  FaultInjectingRobot faulty(robot, s, 1, pacer, 100);
  for (int k = 0; k < 20; ++k) {
    faulty.write(command(k));
    EXPECT_TRUE(faulty.flags() & kFaultCommandDropped);
  }
  EXPECT_TRUE(robot.received.empty());
  EXPECT_EQ(faulty.counts().dropped_commands, 20u);
}

TEST(FaultInjection, LongIterationsStallThePacerButNotAfterTheLastCycle) {
  RecordingRobot robot;
  SimulatedTimePacer pacer(robot);
  FaultSchedule s = none();
  s.long_iteration_probability = 1.0;
  s.long_iteration_min = 0.05;
  s.long_iteration_max = 0.3;
  FaultInjectingRobot faulty(robot, s, 7, pacer, 4);  // cycles 0..4
  for (int k = 0; k <= 4; ++k) {
    faulty.write(command(k));
    EXPECT_EQ(static_cast<bool>(faulty.flags() & kFaultLongIteration), k < 4) << "cycle " << k;
  }
  // The overrun passes before the command is executed: the robot was advanced first.
  ASSERT_EQ(robot.advanced.size(), 4u);
  for (const double dt : robot.advanced) {
    EXPECT_GE(dt, 0.05);
    EXPECT_LE(dt, 0.3);
  }
  EXPECT_EQ(robot.received.size(), 5u);
  EXPECT_EQ(faulty.counts().long_iterations, 4u);
}

TEST(FaultInjection, SameSeedSameFaultsOtherSeedOtherFaults) {
  FaultSchedule s = none();
  s.drop_probability = 0.3;
  s.command_delay_jitter_cycles = 4;
  auto received = [&](std::uint64_t seed) {
    RecordingRobot robot;
    SimulatedTimePacer pacer(robot);
    FaultInjectingRobot faulty(robot, s, seed, pacer, 1000);
    for (int k = 0; k < 200; ++k) faulty.write(command(k));
    return robot.received;
  };
  EXPECT_EQ(received(3), received(3));
  EXPECT_NE(received(3), received(4));
}

TEST(Pacing, SimulatedTimeAdvancesTheRobotByThePeriodAndByStalls) {
  RecordingRobot robot;
  SimulatedTimePacer pacer(robot);
  pacer.set_period(0.002);
  pacer.start();
  for (int i = 0; i < 10; ++i) pacer.wait();
  pacer.stall(0.05);
  EXPECT_NEAR(robot.time, 10 * 0.002 + 0.05, 1e-15);
  EXPECT_EQ(pacer.deadline_misses(), 0u);
}

TEST(Pacing, WallClockSleepsToAbsoluteDeadlinesAndAStallMovesTheNextOne) {
  RecordingRobot robot;
  WallClockPacer pacer(robot, 0);
  const double period = 0.005;
  pacer.set_period(period);
  pacer.start();
  const double t0 = monotonic_seconds();
  for (int i = 0; i < 10; ++i) pacer.wait();
  const double t10 = monotonic_seconds();
  // Absolute deadlines: ten waits end no earlier than ten periods after the start.
  EXPECT_GE(t10 - t0, 10 * period - 1e-4);
  // The next deadline lies one period plus the stall after the previous one, which the tenth
  // wait overshot by its lateness (or which was re-anchored to its wake-up when later than
  // a period).
  const double late10 = pacer.last_lateness();
  pacer.stall(0.03);
  pacer.wait();
  EXPECT_GE(monotonic_seconds() - t10, period + 0.03 - (late10 > period ? 0.0 : late10) - 1e-4);
  // The simulated robot got the same time: ten periods, then one period plus the stall.
  ASSERT_EQ(robot.advanced.size(), 11u);
  EXPECT_DOUBLE_EQ(robot.advanced.back(), period + 0.03);
  EXPECT_NEAR(robot.time, 11 * period + 0.03, 1e-12);
  EXPECT_GE(pacer.last_lateness(), 0.0);
  const PacingStats st = pacer.stats();
  EXPECT_GE(st.lateness_max, st.lateness_p50);
}

TEST(Pacing, MakePacerPicksByTheRobotItIsGiven) {
  RecordingRobot robot;
  EXPECT_NE(dynamic_cast<SimulatedTimePacer*>(make_pacer(&robot, false).get()), nullptr);
  EXPECT_NE(dynamic_cast<WallClockPacer*>(make_pacer(&robot, true).get()), nullptr);
  EXPECT_NE(dynamic_cast<RobotPacedPacer*>(make_pacer(nullptr, true).get()), nullptr);
}

namespace {
Scenario short_ideal_run(double duration) {
  Scenario sc = paper_scenario_default();
  sc.testbed.kind = TestbedKind::Ideal;
  sc.duration = duration;
  sc.faults.drop_probability = 0.05;
  sc.faults.command_delay_jitter_cycles = 2;
  sc.faults.long_iteration_probability = 0.01;
  return sc;
}

long allocations_of_run(const Scenario& sc, std::vector<LogRecord>* records = nullptr) {
  IdealRobot robot(sc.system.arm, sc.theta_initial);
  SimulatedTimePacer pacer(robot);
  std::vector<LogRecord> log;
  log.reserve(4000);
  LoopOptions opt;
  opt.log = [&log](const LogRecord& r) {
    log.push_back(r);
    return true;
  };
  RunSummary s;
  const long n = test::heap_allocations_during([&] { s = run_hil_loop(sc, robot, pacer, opt); });
  EXPECT_EQ(s.status, RunStatus::Completed) << s.message;
  EXPECT_GT(s.dropped_commands, 0u);
  if (records != nullptr) *records = std::move(log);
  return n;
}
long allocations_of_run(double duration) { return allocations_of_run(short_ideal_run(duration)); }

Scenario two_arm_run(double duration) {
  std::filesystem::path root(__FILE__);
  if (root.is_relative()) root = std::filesystem::current_path() / root;
  Scenario sc = io::load_scenario_file(
      (root.parent_path().parent_path().parent_path() / "scenarios/two_arm_servicer.yaml").string());
  sc.duration = duration;
  sc.faults.drop_probability = 0.05;
  return sc;
}
}  // namespace

TEST(HilLoopAllocations, TheCyclesAllocateNothing) {
  ASSERT_TRUE(test::allocation_counter_works());
  // Set-up allocates (workspaces, statistics, the delay ring); the cycles must not: a run three
  // times as long allocates exactly as often.
  const long one = allocations_of_run(1.0), three = allocations_of_run(3.0);
  std::cout << "[ measure  ] heap allocations: 1 s run " << one << ", 3 s run " << three << "\n";
  EXPECT_EQ(one, three);
}

// Two arms, every end effector logged (fill_end_effector_record): still nothing per cycle, and
// the records hold both end effectors' poses and targets.
TEST(HilLoopAllocations, EveryEndEffectorLoggedAllocatesNothing) {
  ASSERT_TRUE(test::allocation_counter_works());
  std::vector<LogRecord> records;
  const long one = allocations_of_run(two_arm_run(0.5), &records);
  const long three = allocations_of_run(two_arm_run(1.5));
  EXPECT_EQ(one, three);
  ASSERT_FALSE(records.empty());
  const LogRecord& r = records.back();
  for (int c = 0; c < 3; ++c) {
    const auto i = static_cast<std::size_t>(c);
    EXPECT_EQ(r.r_ees_ine[i], r.r_ee_ine[i]) << "block 0: the task's first end effector";
    EXPECT_EQ(r.Theta_ees_ine[i], r.Theta_ee_ine[i]);
    EXPECT_EQ(r.r_ees_desired_ine[i], r.r_ee_desired_ine[i]);
  }
  // Block 1, the right arm: elsewhere, with the target of desired.right_tcp.
  EXPECT_GT(std::abs(r.r_ees_ine[4] - r.r_ees_ine[1]), 0.5);
  EXPECT_DOUBLE_EQ(r.r_ees_desired_ine[3], 1.22);
  EXPECT_DOUBLE_EQ(r.r_ees_desired_ine[4], -0.50);
  EXPECT_EQ(r.r_ees_ine[6], 0.0) << "no third end effector";
}
