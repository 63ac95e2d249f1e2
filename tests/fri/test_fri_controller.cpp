// The virtual test-bed as an FRI 1.15 robot controller, against a fake client that acts as KUKA's
// SDK with its default LBRClient (tests/support/fake_fri_client.hpp, written from the facts
// sheet): the session progression, required fields, counters, the send period, quality and
// aborts, ignored and clamped commands, foreign datagrams, the overlay moving the MuJoCo robot,
// safety stops, link faults, and no allocation per cycle. Expectations come from the sheet
// (shared/reference/kuka_fri_protocol.md) and the data sheet limits (iiwa14_r820.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <thread>

#include "spacehil/model/builtin.hpp"
#include "spacehil/fri/fri_controller.hpp"
#include "support/allocation_counter.hpp"
#include "support/fake_fri_client.hpp"
#include "support/fri_fake.hpp"

#include <mujoco/mujoco.h>

namespace spacehil::fri {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
using test::FakeFriClient;
using test::MonitoringRecord;


struct Bed {
  Arm arm = builtin::iiwa14_paper();
  VectorJ theta0 = builtin::paper_scenario().theta_initial;
  MujocoTestbed robot{arm, theta0, TestbedOptions{}, 3};
};

// Ports the kernel chooses (tests of several checkouts may run at once on this machine): the
// fake client's, and any free one for the controller.
FriControllerOptions options_for(const FakeFriClient& client, int period_ms = 1) {
  FriControllerOptions o;
  o.client_port = client.port();
  o.local_port = 0;
  o.client_host = "127.0.0.1";
  o.send_period_ms = period_ms;
  return o;
}

// Runs the real-time loop in a thread until stop() (or its duration).
class Runner {
 public:
  Runner(FriController& c, double duration = 0.0) {
    FriRunOptions o;
    o.duration = duration;
    o.realtime_priority = true;
    thread_ = std::thread([this, &c, o] { summary_ = run_fri_controller(c, o, stop_); });
  }
  ~Runner() { stop(); }
  const FriRunSummary& stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
    return summary_;
  }
  void join() {
    if (thread_.joinable()) thread_.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
  FriRunSummary summary_;
};

std::vector<FriEvent> events(FriController& c) {
  std::vector<FriEvent> v;
  FriEvent e;
  while (c.next_event(e)) v.push_back(e);
  if (std::getenv("SPACEHIL_FRI_EVENTS"))
    for (const auto& x : v) std::printf("  %s\n", describe(x).c_str());
  return v;
}

bool has_abort(const std::vector<FriEvent>& ev, FriAbortReason r) {
  return std::any_of(ev.begin(), ev.end(), [r](const FriEvent& e) {
    return e.type == FriEventType::OverlayAborted && e.a == static_cast<int>(r);
  });
}

// Session ready, overlay requested, COMMANDING_ACTIVE reached: where most tests begin.
testing::AssertionResult reach_commanding(FakeFriClient& client, FriController& c) {
  if (!client.wait_for_state(MONITORING_READY, 1.0)) return testing::AssertionFailure() << "no MONITORING_READY";
  c.request_overlay_start();
  if (!client.wait_for_state(COMMANDING_ACTIVE, 1.0)) return testing::AssertionFailure() << "no COMMANDING_ACTIVE";
  return testing::AssertionSuccess();
}

// Wire joint j of the model vector (the sign map of iiwa14_r820.md: joints 2, 4, 6 flip).
double wire(const Arm& arm, const VectorJ& q, int j) { return arm.controller_joint_sign[j] * q[j]; }

// Distinct consecutive states of the records.
std::vector<int> state_path(const std::vector<MonitoringRecord>& r) {
  std::vector<int> p;
  for (const auto& m : r)
    if (p.empty() || p.back() != m.state) p.push_back(m.state);
  return p;
}

// A controller that numbers and orients its axes its own way (Arm::controller_joint_order,
// _sign): the monitoring message it sends, decoded, carries on axis k MuJoCo's joint o[k] (found
// by its name in MuJoCo's own model, read from its qpos) times that joint's sign.
TEST(FriController, WireAxesAreTheSignedPermutationOfMujocosJoints) {
  Arm arm = builtin::iiwa14_paper();
  const std::array<int, 7> order{6, 0, 5, 1, 4, 2, 3};
  const std::array<double, 7> sign{-1, -1, 1, 1, -1, 1, -1};  // per model joint
  for (std::size_t k = 0; k < 7; ++k) {
    arm.controller_joint_order[k] = order[k];
    arm.controller_joint_sign[k] = sign[k];
  }
  MujocoTestbed robot(arm, builtin::paper_scenario().theta_initial, TestbedOptions{}, 3);
  test::UdpSocket client;
  FriControllerOptions o;
  o.client_port = client.port();
  o.local_port = 0;
  FriController c(robot, o);
  c.open_session(test::mono_seconds());
  c.cycle(test::mono_seconds(), timespec{}, 0.0);  // no physics after the message: qpos is its sample
  std::array<std::uint8_t, 2048> buf{};
  const long n = client.receive(buf.data(), buf.size(), 1.0);
  ASSERT_GT(n, 0);
  FRIMonitoringMessage m;
  ASSERT_EQ(decode(std::span<const std::uint8_t>(buf.data(), static_cast<std::size_t>(n)), m), CodecError::None);
  const test::FriQ measured = test::joint_positions(m.monitordata().measuredjointposition());
  const test::FriQ commanded = test::joint_positions(m.monitordata().commandedjointposition());
  const test::FriQ ipo = test::joint_positions(m.ipodata().jointposition());
  const mjModel* mm = robot.mujoco().model();
  const mjData* md = robot.mujoco().data();
  for (std::size_t k = 0; k < 7; ++k) {
    const auto j = static_cast<std::size_t>(order[k]);
    const int id = mj_name2id(mm, mjOBJ_JOINT, arm.links[j].joint_name.c_str());
    ASSERT_GE(id, 0) << arm.links[j].joint_name;
    const double q = md->qpos[mm->jnt_qposadr[id]];
    EXPECT_NEAR(measured[k], sign[j] * q, 1e-12) << "axis A" << k + 1;
    EXPECT_NEAR(commanded[k], sign[j] * q, 1e-12) << "axis A" << k + 1;  // holding where it stands
    EXPECT_NEAR(ipo[k], sign[j] * q, 1e-12) << "axis A" << k + 1;
  }
  // The joints stand apart, so a wrong axis would show.
  EXPECT_GT(std::abs(measured[0] - measured[1]), 0.1);
}

TEST(FriController, FullSessionMovesTheRobotAndFollowsTheSheet) {
  Bed bed;
  FakeFriClient client;
  FriControllerOptions o = options_for(client);
  o.local_port = -1;  // the default (section 1; a loopback client holds its port itself)
  RobotApplicationOptions app;
  app.overlay_after = 0.2;
  app.overlay_duration = 0.6;
  FriController c(bed.robot, o, app);
  EXPECT_EQ(c.local_port(), client.port() + 1) << "loopback client: the controller takes port + 1";
  const double A = 0.05, f = 1.0;  // sine on joint A4 (wire), like LBRJointSineOverlay
  client.set_overlay([&](double t, double* off) { off[3] = A * std::sin(2 * M_PI * f * t); });
  client.start();
  Runner run(c, 1.2);
  run.join();
  ASSERT_TRUE(client.wait_for_state(IDLE, 1.0));
  client.stop();
  const auto rec = client.monitoring();
  const auto cmd = client.commands();
  ASSERT_GT(rec.size(), 1000u);
  EXPECT_EQ(client.fatal(), "") << "the SDK client would have failed";
  EXPECT_EQ(client.missing(), "");
  EXPECT_TRUE(client.exited()) << "the example apps exit on IDLE";

  // Progression (section 7): MW first (never IDLE), MR, CW, CA, back to monitoring, IDLE last.
  const std::vector<int> path = state_path(rec);
  ASSERT_GE(path.size(), 6u);
  EXPECT_EQ(path.front(), MONITORING_WAIT);
  EXPECT_EQ(path.back(), IDLE);
  const auto at = [&](int s) { return std::find(path.begin(), path.end(), s) - path.begin(); };
  EXPECT_LT(at(MONITORING_READY), at(COMMANDING_WAIT));
  EXPECT_LT(at(COMMANDING_WAIT), at(COMMANDING_ACTIVE));
  const auto ca = at(COMMANDING_ACTIVE);
  ASSERT_LT(ca + 1, static_cast<long>(path.size()));
  EXPECT_TRUE(path[ca + 1] == MONITORING_READY || path[ca + 1] == MONITORING_WAIT) << path[ca + 1];
  EXPECT_EQ(std::count(path.begin(), path.end(), COMMANDING_ACTIVE), 1);
  EXPECT_EQ(std::count(path.begin(), path.end(), IDLE), 1);

  // Counters (section 8): ours +1 per message; reflected = the client's newest command. On
  // loopback the answer to message k arrives before message k + 1 is built, nearly always.
  std::size_t reflected_newest = 0, non_idle = 0;
  for (std::size_t i = 1; i < rec.size(); ++i) {
    EXPECT_EQ(rec[i].sequence, rec[i - 1].sequence + 1) << i;
    EXPECT_GE(rec[i].reflected, rec[i - 1].reflected) << i;
    // The client's reply to record i-1 has sequence number (replies so far) - 1.
    const auto replied = std::count_if(cmd.begin(), cmd.end(), [&](const test::CommandRecord& k) {
      return k.reflected <= rec[i - 1].sequence;
    });
    EXPECT_LE(rec[i].reflected, static_cast<std::uint32_t>(std::max<long>(0, replied - 1))) << "ahead of the client";
    if (rec[i].reflected == static_cast<std::uint32_t>(replied - 1)) ++reflected_newest;
    ++non_idle;
  }
  EXPECT_GT(reflected_newest, 0.95 * non_idle);
  // The sendPeriod announced (1 ms) and kept: mean interval between messages at the client.
  std::vector<double> dt;
  for (std::size_t i = 1; i < rec.size(); ++i) dt.push_back(rec[i].t - rec[i - 1].t);
  const double mean = std::accumulate(dt.begin(), dt.end(), 0.0) / static_cast<double>(dt.size());
  std::nth_element(dt.begin(), dt.begin() + static_cast<long>(dt.size() / 2), dt.end());
  const double median = dt[dt.size() / 2];
  for (const auto& m : rec) {
    EXPECT_EQ(m.send_period, 1u);
    EXPECT_EQ(m.multiplier, 1u);
  }
  EXPECT_NEAR(mean, 1e-3, 0.03e-3);
  EXPECT_NEAR(median, 1e-3, 0.15e-3);
  std::printf("[fri] 1 ms session: %zu messages, mean period %.4f ms, median %.4f ms, "
              "reflected = newest command in %.1f %%\n", rec.size(), mean * 1e3, median * 1e3,
              100.0 * reflected_newest / non_idle);

  // The overlay moved the MuJoCo robot: in CA the commanded A4 is IPO + sine and the measured
  // A4 follows it; the other joints hold; trackingPerformance 0 outside CA (section 4.6).
  double swing = 0.0, follow = 0.0, others = 0.0;
  int ca_records = 0;
  for (const auto& m : rec) {
    if (m.state != COMMANDING_ACTIVE) {
      EXPECT_EQ(m.tracking, 0.0);
      continue;
    }
    ++ca_records;
    swing = std::max(swing, std::abs(m.commanded[3] - m.ipo[3]));
    follow = std::max(follow, std::abs(m.measured[3] - m.commanded[3]));
    for (int j = 0; j < 7; ++j)
      if (j != 3) others = std::max(others, std::abs(m.measured[j] - m.ipo[j]));
  }
  EXPECT_GT(ca_records, 550);
  EXPECT_GT(swing, 0.9 * A);
  EXPECT_LT(swing, 1.0001 * A);
  EXPECT_LT(follow, 5e-3);
  EXPECT_LT(others, 1e-3);
  // The measured position of the robot itself (not just the report) moved with the overlay and
  // holds where the overlay left it: the new IPO setpoint.
  const MonitoringRecord& last = rec.back();
  EXPECT_NEAR(last.ipo[3], wire(bed.arm, bed.theta0, 3) + A * std::sin(2 * M_PI * f * 0.6), 0.01);
  EXPECT_NEAR(last.measured[3], last.ipo[3], 1e-3);
  EXPECT_EQ(c.counters().overlays_started.load(), 1u);
  EXPECT_EQ(c.counters().overlays_ended.load(), 1u);
  EXPECT_EQ(c.counters().overlays_aborted.load(), 0u);
  EXPECT_EQ(c.counters().commands_clamped.load(), 0u);
  std::printf("[fri] overlay: swing %.4f rad, |measured - commanded| max %.2e rad, other joints "
              "%.2e rad\n", swing, follow, others);
}

TEST(FriController, SendPeriodAndReceiveMultiplierKept) {
  Bed bed;
  FakeFriClient client;
  FriControllerOptions o = options_for(client, 4);
  o.receive_multiplier = 3;
  FriController c(bed.robot, o);
  client.start();
  Runner run(c, 1.0);
  run.join();
  client.stop();
  const auto rec = client.monitoring();
  const auto cmd = client.commands();
  ASSERT_GT(rec.size(), 200u);
  std::vector<double> dt;
  for (std::size_t i = 1; i < rec.size(); ++i) dt.push_back(rec[i].t - rec[i - 1].t);
  const double mean = std::accumulate(dt.begin(), dt.end(), 0.0) / static_cast<double>(dt.size());
  EXPECT_NEAR(mean, 4e-3, 0.08e-3);
  for (const auto& m : rec) {
    EXPECT_EQ(m.send_period, 4u);
    EXPECT_EQ(m.multiplier, 3u);
  }
  // Section 8: the client answers the 3rd, 6th, ... message; the controller expects one answer
  // in three, so quality is good and the session ready.
  for (std::size_t i = 1; i < cmd.size(); ++i) EXPECT_EQ(cmd[i].reflected, cmd[i - 1].reflected + 3);
  EXPECT_TRUE(std::any_of(rec.begin(), rec.end(), [](const MonitoringRecord& m) {
    return m.state == MONITORING_READY && m.quality >= GOOD;
  }));
  EXPECT_EQ(c.counters().stale.load(), 0u);
  EXPECT_GE(c.counters().on_time.load(), c.counters().answers.load() - 2);
}

TEST(FriController, LateAnswersDegradeQualityAndAbortCommanding) {
  Bed bed;
  FakeFriClient client;
  FriController c(bed.robot, options_for(client));
  client.set_overlay([](double t, double* off) { off[0] = 0.02 * t; });
  client.start();
  Runner run(c);
  ASSERT_TRUE(reach_commanding(client, c));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  // Answers 3 send periods late (the client keeps receiving): every answer misses its deadline.
  client.set_answer_delay(3e-3);
  const double t_late = test::mono_seconds();
  ASSERT_TRUE(client.wait_for([](const MonitoringRecord& m) { return m.state != COMMANDING_ACTIVE; }, 1.0));
  const double t_abort = test::mono_seconds() - t_late;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto rec = client.monitoring();
  // Quality fell below GOOD, the session fell back to MONITORING_WAIT and stays there, the
  // robot holds (commanded position frozen).
  const MonitoringRecord& now = rec.back();
  EXPECT_LT(now.quality, GOOD);
  EXPECT_EQ(now.state, MONITORING_WAIT);
  const auto ev = events(c);
  EXPECT_TRUE(has_abort(ev, FriAbortReason::Quality));
  EXPECT_EQ(c.counters().overlays_aborted.load(), 1u);
  const MonitoringRecord& before = rec[rec.size() - 200];
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(now.commanded[j], before.commanded[j]) << j;
    EXPECT_EQ(now.ipo[j], now.commanded[j]) << j;
  }
  // The window is 0.2 s and GOOD needs 90 % on time: late answers abort within ~20-40 ms.
  EXPECT_LT(t_abort, 0.1);
  std::printf("[fri] answers 3 ms late: commanding aborted %.1f ms later, quality now %d\n",
              t_abort * 1e3, now.quality);
  run.stop();
  client.stop();
}

TEST(FriController, SilentClientAbortsCommandingAndQualityBecomesPoor) {
  Bed bed;
  FakeFriClient client;
  FriController c(bed.robot, options_for(client));
  client.start();
  Runner run(c);
  ASSERT_TRUE(reach_commanding(client, c));
  client.set_answering(false);
  const double t0 = test::mono_seconds();
  ASSERT_TRUE(client.wait_for([](const MonitoringRecord& m) { return m.state == MONITORING_WAIT; }, 1.0));
  const double t_abort = test::mono_seconds() - t0;
  ASSERT_TRUE(client.wait_for([](const MonitoringRecord& m) { return m.quality == POOR; }, 1.0));
  EXPECT_TRUE(has_abort(events(c), FriAbortReason::Quality));
  EXPECT_LT(t_abort, 0.1);
  // Answering again: quality recovers and the session is ready again (no overlay restarts by itself).
  client.set_answering(true);
  EXPECT_TRUE(client.wait_for_state(MONITORING_READY, 1.0));
  run.stop();
  client.stop();
  EXPECT_EQ(c.counters().overlays_started.load(), 1u);
}

TEST(FriController, RetryAfterAbortStartsTheOverlayAgain) {
  Bed bed;
  RobotApplicationOptions app;
  app.overlay_after = 0.0;
  app.retry_after_abort = true;
  FakeFriClient client;
  FriController c(bed.robot, options_for(client), app);
  client.start();
  Runner run(c);
  ASSERT_TRUE(client.wait_for_state(COMMANDING_ACTIVE, 1.0));
  client.set_answering(false);
  ASSERT_TRUE(client.wait_for_state(MONITORING_WAIT, 1.0));
  client.set_answering(true);
  EXPECT_TRUE(client.wait_for_state(COMMANDING_ACTIVE, 1.0));
  run.stop();
  client.stop();
  EXPECT_EQ(c.counters().overlays_started.load(), 2u);
  EXPECT_EQ(c.counters().overlays_aborted.load(), 1u);
}

TEST(FriController, CommandsOutsideCommandingActiveAreIgnored) {
  Bed bed;
  FakeFriClient client;
  FriControllerOptions o = options_for(client);
  o.commanding_wait_timeout = 0.3;
  FriController c(bed.robot, o);
  // Not an SDK client: it sends A1 + 0.2 rad in every state instead of the echo.
  client.set_tamper([](int, double* q) { q[0] += 0.2; });
  client.start();
  Runner run(c);
  ASSERT_TRUE(client.wait_for_state(MONITORING_READY, 1.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  c.request_overlay_start();
  // In COMMANDING_WAIT its answers do not echo the IPO setpoint: no COMMANDING_ACTIVE, and the
  // overlay is aborted after the timeout.
  ASSERT_TRUE(client.wait_for_state(COMMANDING_WAIT, 1.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  run.stop();
  client.stop();
  const auto rec = client.monitoring();
  for (const auto& m : rec) {
    EXPECT_NE(m.state, COMMANDING_ACTIVE);
    EXPECT_NEAR(m.commanded[0], wire(bed.arm, bed.theta0, 0), 1e-12);
    EXPECT_NEAR(m.measured[0], wire(bed.arm, bed.theta0, 0), 2e-4);
  }
  EXPECT_TRUE(has_abort(events(c), FriAbortReason::NoEcho));
  EXPECT_GT(c.counters().commands_ignored.load(), 300u);
  EXPECT_EQ(c.counters().commands_applied.load(), 0u);
}

TEST(FriController, CommandsBeyondTheLimitsAreClamped) {
  Bed bed;
  FakeFriClient client;
  FriController c(bed.robot, options_for(client));
  // A1 jumps by 0.5 rad at once; A7 is driven 1 rad towards its +175 deg end.
  client.set_overlay([](double, double* off) {
    off[0] = 0.5;
    off[6] = 1.0;
  });
  client.start();
  Runner run(c);
  ASSERT_TRUE(reach_commanding(client, c));
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  run.stop();
  client.stop();
  const auto rec = client.monitoring();
  // Data sheet: A1 85 deg/s, A7 135 deg/s; one command per 1 ms period; range A7 +-175 deg less
  // the 0.5 deg margin.
  const double step1 = 85 * kDeg * 1e-3, step7 = 135 * kDeg * 1e-3;
  const double a7_max = (175.0 - 0.5) * kDeg;
  double max_step1 = 0.0, max_step7 = 0.0, max_a7 = -10.0, max_a7_measured = -10.0;
  for (std::size_t i = 1; i < rec.size(); ++i) {
    max_step1 = std::max(max_step1, std::abs(rec[i].commanded[0] - rec[i - 1].commanded[0]));
    max_step7 = std::max(max_step7, std::abs(rec[i].commanded[6] - rec[i - 1].commanded[6]));
    max_a7 = std::max(max_a7, rec[i].commanded[6]);
    max_a7_measured = std::max(max_a7_measured, rec[i].measured[6]);
  }
  EXPECT_LE(max_step1, step1 * (1 + 1e-9));
  EXPECT_GT(max_step1, 0.99 * step1) << "the limit was reached";
  EXPECT_LE(max_step7, step7 * (1 + 1e-9));
  EXPECT_NEAR(max_a7, a7_max, 1e-9) << "A7 held at its range less the margin";
  EXPECT_LT(max_a7_measured, 175 * kDeg);
  // After 0.6 s at 85 deg/s the 0.5 rad jump of A1 (0.34 s) has been completed.
  EXPECT_NEAR(rec.back().commanded[0], wire(bed.arm, bed.theta0, 0) + 0.5, 1e-9);
  EXPECT_GT(c.counters().commands_clamped.load(), 200u);
  EXPECT_EQ(c.counters().clamped_mask.load(), (1u << 0) | (1u << 6));
  const auto ev = events(c);
  EXPECT_TRUE(std::any_of(ev.begin(), ev.end(), [](const FriEvent& e) { return e.type == FriEventType::CommandClamped; }));
  // trackingPerformance drops while the robot cannot execute the commands as sent.
  const auto last_ca = std::find_if(rec.rbegin(), rec.rend(), [](const MonitoringRecord& m) {
    return m.state == COMMANDING_ACTIVE;
  });
  ASSERT_NE(last_ca, rec.rend());
  EXPECT_LT(last_ca->tracking, 0.1);
}

TEST(FriController, ForeignAndInvalidDatagramsAreIgnored) {
  Bed bed;
  FakeFriClient client;
  FriController c(bed.robot, options_for(client));
  client.start();
  Runner run(c);
  ASSERT_TRUE(reach_commanding(client, c));
  // Another sender (same host, another port) with valid, newer commands A1 + 0.3 rad; and
  // garbage from the client's own address and port.
  const int other = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to = resolve_ipv4("127.0.0.1", c.local_port());
  FRICommandMessage m;
  std::uint8_t buf[1500];
  for (int k = 0; k < 200; ++k) {
    const auto r = client.monitoring().back();
    double q[7];
    std::copy(r.ipo, r.ipo + 7, q);
    q[0] += 0.3;
    m.mutable_header()->set_messageidentifier(kCommandMessageId);
    m.mutable_header()->set_sequencecounter(1000000 + k);
    m.mutable_header()->set_reflectedsequencecounter(r.sequence);
    set_joint_values(*m.mutable_commanddata()->mutable_jointposition(), q);
    CodecError e;
    const std::size_t n = encode(m, std::span<std::uint8_t>(buf, sizeof buf), e);
    ::sendto(other, buf, n, 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
    client.send_raw({0x0a, 0x03, 0xff, 0xff, 0xff}, to);        // truncated protobuf
    client.send_raw(std::vector<std::uint8_t>(1600, 0x00), to);  // oversize
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ::close(other);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  run.stop();
  client.stop();
  EXPECT_GE(c.counters().foreign.load(), 200u);
  EXPECT_GE(c.counters().invalid.load(), 400u);
  const auto rec = client.monitoring();
  for (const auto& r : rec) EXPECT_NEAR(r.commanded[0], wire(bed.arm, bed.theta0, 0), 1e-12);
  // The session went on undisturbed: still commanding (until stop), quality never below GOOD
  // after it first reached it.
  EXPECT_EQ(c.counters().overlays_aborted.load(), 0u);
  EXPECT_EQ(client.fatal(), "");
}

TEST(FriController, SafetyStopStopsMotionAndRefusesOverlays) {
  Bed bed;
  FakeFriClient client;
  FriController c(bed.robot, options_for(client));
  client.set_overlay([](double t, double* off) { off[1] = 0.2 * t; });  // A2 at 0.2 rad/s
  client.start();
  Runner run(c);
  ASSERT_TRUE(reach_commanding(client, c));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  c.request_safety_stop(SAFETY_STOP_LEVEL_1);
  ASSERT_TRUE(client.wait_for([](const MonitoringRecord& m) { return m.safety == SAFETY_STOP_LEVEL_1; }, 0.5));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  auto rec = client.monitoring();
  const MonitoringRecord& stopped = rec.back();
  EXPECT_TRUE(stopped.state == MONITORING_READY || stopped.state == MONITORING_WAIT);
  EXPECT_EQ(stopped.drive, OFF);
  const MonitoringRecord& earlier = rec[rec.size() - 150];
  EXPECT_EQ(stopped.commanded[1], earlier.commanded[1]) << "motion stopped";
  EXPECT_NEAR(stopped.measured[1], stopped.commanded[1], 1e-3);
  c.request_overlay_start();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_NE(client.monitoring().back().state, COMMANDING_WAIT);
  c.request_safety_release();
  ASSERT_TRUE(client.wait_for([](const MonitoringRecord& m) { return m.safety == NORMAL_OPERATION; }, 0.5));
  EXPECT_EQ(client.monitoring().back().drive, ACTIVE);
  c.request_overlay_start();
  EXPECT_TRUE(client.wait_for_state(COMMANDING_ACTIVE, 1.0));
  run.stop();
  client.stop();
  const auto ev = events(c);
  EXPECT_TRUE(has_abort(ev, FriAbortReason::SafetyStop));
  EXPECT_TRUE(std::any_of(ev.begin(), ev.end(), [](const FriEvent& e) { return e.type == FriEventType::OverlayRefused; }));
}

TEST(FriController, InjectedLinkFaults) {
  // Delay both ways (3 ms) within a 10 ms answer deadline: the answer latency measured by the
  // controller is the round trip, quality stays good. 30 % loss of answers: quality FAIR at
  // best, never ready.
  {
    Bed bed;
    FakeFriClient client;
    FriControllerOptions o = options_for(client);
    o.faults.to_client.delay = 1.5e-3;
    o.faults.from_client.delay = 1.5e-3;
    o.quality.answer_deadline = 10e-3;
    FriController c(bed.robot, o);
    client.start();
    Runner run(c, 0.6);
    run.join();
    client.stop();
    const double median = c.latency_histogram().percentile(0.5);
    EXPECT_GT(median, 3.0e-3);
    EXPECT_LT(median, 3.6e-3);
    const auto rec = client.monitoring();
    EXPECT_TRUE(std::any_of(rec.begin(), rec.end(), [](const MonitoringRecord& m) { return m.state == MONITORING_READY; }));
    std::printf("[fri] 1.5 ms + 1.5 ms injected delay: answer latency p50 %.3f ms\n", median * 1e3);
  }
  {
    Bed bed;
    FakeFriClient client;
    FriControllerOptions o = options_for(client);
    o.faults.from_client.loss = 0.3;
    o.faults.seed = 11;
    FriController c(bed.robot, o);
    client.start();
    Runner run(c, 1.0);
    run.join();
    client.stop();
    const auto& k = c.counters();
    const double lost = static_cast<double>(k.lost_from_client.load()) /
                        static_cast<double>(k.lost_from_client.load() + k.answers.load());
    EXPECT_NEAR(lost, 0.3, 0.05);
    EXPECT_EQ(k.state_mask.load() & (1u << MONITORING_READY), 0u) << "never ready with 30 % loss";
    EXPECT_LE(k.quality.load(), FAIR);
  }
}

TEST(FriController, IosAreListedAndOutputsWritable) {
  Bed bed;
  FakeFriClient client;
  FriControllerOptions o = options_for(client);
  o.ios = example_ios();
  FriController c(bed.robot, o);
  // What KUKA's IOAccess example does: write the analog and the digital output; plus writes a
  // controller must refuse (an input, a wrong value field, an unknown name).
  client.set_command_hook([](const FRIMonitoringMessage& m, FRICommandMessage& cmd) {
    ASSERT_EQ(m.monitordata().readiorequest_size(), 3);
    auto* d = cmd.mutable_commanddata();
    auto add = [&](const char* name, FriIOType type) {
      FriIOValue* w = d->add_writeiorequest();
      w->set_name(name);
      w->set_type(type);
      w->set_direction(OUTPUT);
      return w;
    };
    add("FRI.Out_Analog_Deci_Seconds", ANALOG)->set_analogvalue(0.7);
    add("FRI.Out_Integer_Seconds", DIGITAL)->set_digitalvalue(42);
    add("FRI.In_Bool_Clock_Enabled", BOOLEAN)->set_digitalvalue(0);  // an input: refused
    add("FRI.Out_Integer_Seconds", DIGITAL)->set_analogvalue(3.0);   // wrong field: refused
    add("FRI.Nothing", BOOLEAN)->set_digitalvalue(1);                // unknown: refused
  });
  client.start();
  Runner run(c, 0.3);
  run.join();
  client.stop();
  const auto rec = client.monitoring();
  ASSERT_GT(rec.size(), 100u);
  EXPECT_EQ(rec.front().ios, 3);
  EXPECT_EQ(rec.front().io[0], 1.0) << "FRI.In_Bool_Clock_Enabled is on";
  EXPECT_EQ(rec.front().io[1], 0.0);
  EXPECT_EQ(rec.back().io[0], 1.0) << "an input is not writable";
  EXPECT_EQ(rec.back().io[1], 0.7);
  EXPECT_EQ(rec.back().io[2], 42.0);
  EXPECT_GT(c.counters().io_writes.load(), 200u);
  EXPECT_EQ(c.counters().io_writes_rejected.load(), 3 * c.counters().io_writes.load() / 2);
}

// Figures for docs/fri_testbed.md (not in CI: 20 s). Run with
//   build/tests/test_robot --gtest_also_run_disabled_tests --gtest_filter='*LongLoopback*'
TEST(FriController, DISABLED_LongLoopbackRunFigures) {
  Bed bed;
  RobotApplicationOptions app;
  app.overlay_after = 0.5;
  FakeFriClient client;
  FriController c(bed.robot, options_for(client), app);
  client.set_overlay([](double t, double* off) { off[3] = 0.1 * std::sin(2 * M_PI * 0.25 * t); });
  client.start();
  FriRunOptions o;
  o.duration = 20.0;
  o.bare_loop_cycles = 1000;
  std::atomic<bool> stop{false};
  const FriRunSummary s = run_fri_controller(c, o, stop);
  client.stop();
  for (const FriEvent& e : events(c))
    if (e.type != FriEventType::QualityChanged) std::printf("  %s\n", describe(e).c_str());
  const auto rec = client.monitoring();
  for (std::size_t i = 1; i < rec.size(); ++i)
    if (rec[i].t - rec[i - 1].t > 20e-3)
      std::printf("  client saw a gap of %.1f ms before seq %u\n", 1e3 * (rec[i].t - rec[i - 1].t), rec[i].sequence);
  const auto& k = c.counters();
  const LogHistogram& lat = c.latency_histogram();
  std::printf("[fri 20 s] %llu cycles, mean period %.5f ms, deadline misses %llu, %s\n"
              "  wake-up lateness p50 %.3f p99 %.3f max %.3f ms; bare loop p50 %.3f p99 %.3f max %.3f ms\n"
              "  cycle work p50 %.3f p99 %.3f max %.3f ms\n"
              "  answers %llu, on time %llu (%.3f %%), latency p50 %.3f p99 %.3f max %.3f ms\n"
              "  overlays started %llu aborted %llu, commands applied %llu clamped %llu\n",
              static_cast<unsigned long long>(s.cycles), s.period_mean * 1e3,
              static_cast<unsigned long long>(s.deadline_misses), s.realtime_scheduling ? "SCHED_FIFO" : "normal",
              s.lateness_p50 * 1e3, s.lateness_p99 * 1e3, s.lateness_max * 1e3, s.bare_p50 * 1e3,
              s.bare_p99 * 1e3, s.bare_max * 1e3, s.cycle_p50 * 1e3, s.cycle_p99 * 1e3, s.cycle_max * 1e3,
              static_cast<unsigned long long>(k.answers.load()), static_cast<unsigned long long>(k.on_time.load()),
              100.0 * k.on_time.load() / std::max<double>(1, k.answers.load()), lat.percentile(0.5) * 1e3,
              lat.percentile(0.99) * 1e3, lat.max() * 1e3,
              static_cast<unsigned long long>(k.overlays_started.load()),
              static_cast<unsigned long long>(k.overlays_aborted.load()),
              static_cast<unsigned long long>(k.commands_applied.load()),
              static_cast<unsigned long long>(k.commands_clamped.load()));
}

TEST(FriLink, FaultDrawsAreSeededAndDelayLineIsOrdered) {
  const LinkFault f{1e-3, 2e-3, 0.25};
  FaultDraw a(f, 5), b(f, 5), c(f, 6);
  int lost = 0, differ = 0;
  for (int i = 0; i < 4000; ++i) {
    double da, db, dc;
    const bool la = a.lose(da), lb = b.lose(db), lc = c.lose(dc);
    EXPECT_EQ(la, lb);
    EXPECT_EQ(da, db);
    if (la != lc || da != dc) ++differ;
    if (la) {
      ++lost;
    } else {
      EXPECT_GE(da, 1e-3);
      EXPECT_LE(da, 3e-3);
    }
  }
  EXPECT_NEAR(lost / 4000.0, 0.25, 0.03);
  EXPECT_GT(differ, 1000);
  DelayLine line(3);
  const std::uint8_t x[3] = {1, 2, 3};
  EXPECT_TRUE(line.push(x, 1, 0.0, 0.3));
  EXPECT_TRUE(line.push(x + 1, 1, 0.0, 0.1));
  EXPECT_TRUE(line.push(x + 2, 1, 0.0, 0.2));
  EXPECT_FALSE(line.push(x, 1, 0.0, 0.4)) << "full";
  EXPECT_EQ(line.pop_due(0.05), nullptr);
  EXPECT_DOUBLE_EQ(line.next_due(), 0.1);
  const Datagram* d = line.pop_due(1.0);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->bytes[0], 2);
  EXPECT_EQ(line.pop_due(1.0)->bytes[0], 3);
  EXPECT_EQ(line.pop_due(1.0)->bytes[0], 1);
  EXPECT_EQ(line.size(), 0u);
}

// The thresholds as documented (fri_quality.hpp), on synthetic answer times.
FRIConnectionQuality quality_after(int messages, int multiplier, double latency, int lose_every) {
  QualityMonitor q(1e-3, multiplier, QualityThresholds{});
  FRIConnectionQuality last = POOR;
  int answers = 0;
  for (int k = 1; k <= messages; ++k) {
    const double t = k * 1e-3;
    q.sent(static_cast<std::uint32_t>(k), t);
    if (k % multiplier == 0) {
      ++answers;
      if (lose_every == 0 || answers % lose_every != 0) q.answered(static_cast<std::uint32_t>(k), t + latency);
    }
    last = q.evaluate(t + 1e-3 - 1e-9 + (k == messages ? 0.01 : 0.0));
  }
  return last;
}

TEST(FriQuality, ThresholdsOfLatencyAndLoss) {
  EXPECT_EQ(quality_after(3, 1, 0.1e-3, 0), POOR) << "too few answers judged";
  EXPECT_EQ(quality_after(300, 1, 0.1e-3, 0), EXCELLENT);
  EXPECT_EQ(quality_after(300, 1, 0.7e-3, 0), GOOD) << "on time, but mean latency > half the deadline";
  EXPECT_EQ(quality_after(300, 1, 1.5e-3, 0), POOR) << "every answer misses the 1 ms deadline";
  EXPECT_EQ(quality_after(600, 1, 0.1e-3, 20), GOOD) << "5 % lost";
  EXPECT_EQ(quality_after(600, 1, 0.1e-3, 4), FAIR) << "25 % lost";
  EXPECT_EQ(quality_after(600, 1, 0.1e-3, 1), POOR) << "all lost";
  EXPECT_EQ(quality_after(900, 3, 0.1e-3, 0), EXCELLENT) << "multiplier 3: one answer in three expected";
  QualityMonitor q(1e-3, 1, QualityThresholds{});
  q.sent(7, 0.0);
  EXPECT_LT(q.answered(8, 0.0), 0.0) << "unknown sequence";
  EXPECT_NEAR(q.answered(7, 0.4e-3), 0.4e-3, 1e-15);
  EXPECT_LT(q.answered(7, 0.5e-3), 0.0) << "answered twice";
  EXPECT_EQ(q.window_messages(), 200);
}

TEST(FriController, NoHeapAllocationPerCycle) {
  ASSERT_TRUE(test::allocation_counter_works());
  Bed bed;
  FakeFriClient client;  // its reply path does not allocate either
  FriControllerOptions o = options_for(client);
  o.ios = example_ios();
  FriController c(bed.robot, o);
  client.set_overlay([](double t, double* off) { off[3] = 0.05 * std::sin(6.0 * t); });
  client.set_command_hook([](const FRIMonitoringMessage& m, FRICommandMessage& cmd) {
    FriIOValue* w = cmd.mutable_commanddata()->add_writeiorequest();
    w->mutable_name()->assign("FRI.Out_Analog_Deci_Seconds");  // set_name(const char*) would allocate
    w->set_type(ANALOG);
    w->set_direction(OUTPUT);
    w->set_analogvalue(1e-3 * m.header().sequencecounter());
  });
  client.start();
  long allocations = 0;
  int ca_cycles = 0;
  double next = test::mono_seconds();
  c.open_session(next);
  for (int k = 0; k < 1500; ++k) {
    if (k == 300) c.request_overlay_start();
    const double now = test::mono_seconds();
    timespec stamp{};
    if (k < 100) {
      c.cycle(now, stamp, 1e-3);  // warm-up
    } else {
      allocations += test::heap_allocations_during([&] { c.cycle(now, stamp, 1e-3); });
      if (c.state() == COMMANDING_ACTIVE) ++ca_cycles;
    }
    next += 1e-3;
    const timespec ts{static_cast<time_t>(next), static_cast<long>((next - std::floor(next)) * 1e9)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  }
  client.stop();
  EXPECT_GT(c.counters().io_writes.load(), 1000u);
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(ca_cycles, 800) << "the count covered commanding too";
}

TEST(FriController, NoHeapAllocationPerCycleInTorqueAndWrenchModesWithTransformations) {
  ASSERT_TRUE(test::allocation_counter_works());
  for (ClientCommandMode mode : {TORQUE, WRENCH}) {
    Bed bed;
    FakeFriClient client;
    FriControllerOptions o = options_for(client);
    o.command_mode = mode;
    o.control_mode = default_control_mode(mode);
    o.transformations = {"PBase", "Tool"};
    FriController c(bed.robot, o);
    client.set_command_hook([mode](const FRIMonitoringMessage& m, FRICommandMessage& cmd) {
      MessageCommandData* d = cmd.mutable_commanddata();
      const int state = m.connectioninfo().sessionstate();
      // The counter is process-wide: the fake's own first use of these fields must fall into the
      // warm-up too (clear_*() keeps the sub-message's storage).
      d->mutable_jointtorque()->mutable_value()->Resize(7, 0.0);
      d->mutable_cartesianwrenchfeedforward()->mutable_element()->Resize(6, 0.0);
      d->clear_jointtorque();
      d->clear_cartesianwrenchfeedforward();
      if (state == COMMANDING_WAIT || state == COMMANDING_ACTIVE) {
        if (mode == TORQUE) {
          auto* v = d->mutable_jointtorque()->mutable_value();
          v->Resize(7, 0.0);
          v->Set(5, 50.0);  // over A6's limit: the clamp path too
        } else {
          auto* e = d->mutable_cartesianwrenchfeedforward()->mutable_element();
          e->Resize(6, 0.0);
          e->Set(2, 5.0);
        }
      }
      for (const Transformation& req : m.requestedtransformations()) {
        Transformation* t = d->add_commandedtransformations();
        t->mutable_name()->assign(req.name());
        t->mutable_matrix()->Resize(12, 0.0);
        t->mutable_matrix()->Set(3, 1e-3 * m.header().sequencecounter());
      }
    });
    client.start();
    long allocations = 0;
    int ca_cycles = 0;
    double next = test::mono_seconds();
    c.open_session(next);
    for (int k = 0; k < 900; ++k) {
      if (k == 200) c.request_overlay_start();
      const double now = test::mono_seconds();
      timespec stamp{};
      if (k < 100) {
        c.cycle(now, stamp, 1e-3);
      } else {
        allocations += test::heap_allocations_during([&] { c.cycle(now, stamp, 1e-3); });
        if (c.state() == COMMANDING_ACTIVE) ++ca_cycles;
      }
      FriTransformationRecord r;
      while (c.next_transformation(r)) {
      }
      next += 1e-3;
      const timespec ts{static_cast<time_t>(next), static_cast<long>((next - std::floor(next)) * 1e9)};
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    }
    client.stop();
    EXPECT_EQ(allocations, 0) << ClientCommandMode_Name(mode);
    EXPECT_GT(ca_cycles, 500) << ClientCommandMode_Name(mode);
    EXPECT_GT(c.counters().transformations.load(), 1000u);
    if (mode == TORQUE) EXPECT_GT(c.counters().torques_clamped.load(), 0u);
  }
}

TEST(FriController, NoHeapAllocationWhileDiagnosing) {
  ASSERT_TRUE(test::allocation_counter_works());
  Bed bed;
  FriControllerOptions o;
  o.client_port = test::free_udp_port();  // nobody there: ICMP, probes, diagnosis lines
  o.local_port = 0;
  o.diagnosis_after = 0.05;
  o.diagnosis_interval = 0.1;
  FriController c(bed.robot, o);
  long allocations = 0;
  double next = test::mono_seconds();
  c.open_session(next);
  for (int k = 0; k < 500; ++k) {
    const double now = test::mono_seconds();
    timespec stamp{};
    if (k < 20) c.cycle(now, stamp, 1e-3);
    else allocations += test::heap_allocations_during([&] { c.cycle(now, stamp, 1e-3); });
    next += 1e-3;
    const timespec ts{static_cast<time_t>(next), static_cast<long>((next - std::floor(next)) * 1e9)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GE(c.counters().diagnoses.load(), 4u);
}

TEST(FriController, SendsFromTheClientsPortNumberByDefault) {
  // Section 1: a client given a host accepts only datagrams from <host>:<its own port>, so a
  // controller for a remote client sends from the client's port number (192.0.2.1: TEST-NET,
  // nothing is listening there).
  Bed bed;
  FriControllerOptions o;
  o.client_port = test::free_udp_port();
  o.client_host = "192.0.2.1";
  {
    FriController remote(bed.robot, o);
    EXPECT_EQ(remote.local_port(), o.client_port);
  }
  o.local_port = test::free_udp_port();
  FriController chosen(bed.robot, o);
  EXPECT_EQ(chosen.local_port(), o.local_port);
}

TEST(FriController, BadOptionsAreNamed) {
  Bed bed;
  auto expect_throw = [&](FriControllerOptions o, const std::string& needle) {
    try {
      FriController c(bed.robot, o);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  const FakeFriClient client;  // only its port
  FriControllerOptions o = options_for(client);
  o.send_period_ms = 0;
  expect_throw(o, "send period 0 ms");
  o = options_for(client);
  o.send_period_ms = 101;
  expect_throw(o, "send period 101 ms");
  o = options_for(client);
  o.faults.to_client.loss = 1.5;
  expect_throw(o, "loss must be in [0, 1]");
  o = options_for(client);
  o.client_host = "no-such-host.invalid";
  expect_throw(o, "no-such-host.invalid");
  o = options_for(client);
  o.ios = example_ios();
  o.ios.push_back(o.ios[0]);
  expect_throw(o, "listed twice");
  // The port taken by someone else.
  UdpSocket taken(0);
  o = options_for(client);
  o.local_port = taken.port();
  expect_throw(o, "UDP port " + std::to_string(taken.port()) + " is already in use");
}

}  // namespace
}  // namespace spacehil::fri

namespace spacehil {
namespace {

// The test-bed's position input (what the FRI controller feeds it): straight-line
// interpolation to the target over the given time, stopping exactly there; speed and range
// limits.
TEST(MujocoTestbedPosition, InterpolatesToTheTargetAndStops) {
  const Arm arm = builtin::iiwa14_paper();
  const VectorJ q0 = builtin::paper_scenario().theta_initial;
  MujocoTestbed tb(arm, q0, TestbedOptions{}, 1);
  VectorJ target = q0;
  target[3] += 1e-3;  // 1 mrad in 1 ms: 1 rad/s, below A4's 75 deg/s
  ASSERT_EQ(tb.write_position(target, 1e-3), RobotStatus::Ok);
  EXPECT_NEAR(tb.dtheta_cmd()[3], 1.0, 1e-12);
  tb.advance(0.5e-3);
  EXPECT_NEAR(tb.theta_cmd()[3], q0[3] + 0.5e-3, 1e-12) << "half way after half the time";
  tb.advance(2e-3);
  EXPECT_EQ(tb.theta_cmd()[3], target[3]) << "stops exactly at the target";
  EXPECT_EQ(tb.dtheta_cmd()[3], 0.0);
  for (int k = 0; k < 200; ++k) tb.advance(1e-3);
  EXPECT_NEAR(tb.theta_true()[3], target[3], 2e-5) << "the servo settles on it";
  // 0.1 rad in 1 ms on A1 asks 100 rad/s: clipped to 85 deg/s, arrives late but arrives.
  target[0] += 0.1;
  ASSERT_EQ(tb.write_position(target, 1e-3), RobotStatus::Ok);
  EXPECT_NEAR(tb.dtheta_cmd()[0], 85 * 3.14159265358979323846 / 180, 1e-12);
  EXPECT_NE(tb.events().velocity_clipped_mask & 1u, 0u);
  for (int k = 0; k < 100; ++k) tb.advance(1e-3);
  EXPECT_EQ(tb.theta_cmd()[0], target[0]);
  // Beyond the range: held at the range less the soft margin.
  target[6] = 3.5;
  ASSERT_EQ(tb.write_position(target, 1e-3), RobotStatus::Ok);
  EXPECT_NEAR(tb.theta_target()[6], 175 * 3.14159265358979323846 / 180 - MujocoTestbed::kSoftLimitMargin, 1e-12);
  VectorJ bad = target;
  bad[2] = std::nan("");
  EXPECT_EQ(tb.write_position(bad, 1e-3), RobotStatus::Fault);
  EXPECT_EQ(tb.write_position(target, 0.0), RobotStatus::Fault);
  // A velocity command switches back to velocity input.
  RobotCommand v;
  v.dtheta_desired = VectorJ::Zero(7);
  ASSERT_EQ(tb.write(v), RobotStatus::Ok);
  EXPECT_FALSE(tb.position_input());
}

}  // namespace
}  // namespace spacehil
