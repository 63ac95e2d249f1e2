// The FRI client (fri/fri_robot.hpp) against a fake controller in this file: a UDP socket on
// loopback that plays a scripted session with the codec, in its own thread, and records every
// answer. Expectations come from the facts sheet (shared/reference/kuka_fri_protocol.md): what
// the client sends in each state (§7), the counters and the receive multiplier (§8), the
// source filter (§1), and the reference file iiwa14_r820.md for the sign map and the limits.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "spacehil/io/robots.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/fri/fri_robot.hpp"
#include "spacehil/runtime/log_record.hpp"
#include "support/allocation_counter.hpp"
#include "support/fri_fake.hpp"
#include "support/test_support.hpp"

namespace spacehil {
namespace {

using namespace fri;
using Q = std::array<double, 7>;
using Bytes = std::vector<std::uint8_t>;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// ---- The fake controller.

using test::Mon;
using test::UdpSocket;
using test::joint_positions;
using test::monitoring;

struct Step {
  Bytes datagram;
  bool expect_answer = true;
  bool foreign = false;       // sent from the other socket (another port)
  double wait = 0.03;         // s to wait for an answer that must not come
  double pause_after = 0.0;   // s before the next step
};

struct Answer {
  std::size_t step = 0;
  FRICommandMessage message;
  bool decoded = false;
};

// Plays `script` in a thread: sends each step and collects what comes back.
class FakeController {
 public:
  explicit FakeController(std::vector<Step> script) : script_(std::move(script)) {}
  int port() const { return main_.port(); }
  int foreign_port() const { return other_.port(); }
  void start(int client_port) {
    thread_ = std::thread([this, client_port] { play(client_port); });
  }
  void join() {
    if (thread_.joinable()) thread_.join();
  }
  ~FakeController() { join(); }
  const std::vector<Answer>& answers() const { return answers_; }
  std::vector<std::size_t> missing;     // steps whose answer did not come
  std::vector<std::size_t> unexpected;  // steps answered though they must not be

 private:
  void play(int client_port) {
    std::array<std::uint8_t, 2048> buf{};
    for (std::size_t i = 0; i < script_.size(); ++i) {
      const Step& s = script_[i];
      (s.foreign ? other_ : main_).send_to(s.datagram, client_port);
      const long n = main_.receive(buf.data(), buf.size(), s.expect_answer ? 3.0 : s.wait);
      if (n >= 0) {
        Answer a;
        a.step = i;
        a.decoded = decode(std::span<const std::uint8_t>(buf.data(), static_cast<std::size_t>(n)),
                           a.message) == CodecError::None;
        answers_.push_back(a);
        if (!s.expect_answer) unexpected.push_back(i);
      } else if (s.expect_answer) {
        missing.push_back(i);
      }
      if (s.pause_after > 0) std::this_thread::sleep_for(std::chrono::duration<double>(s.pause_after));
    }
  }
  std::vector<Step> script_;
  UdpSocket main_, other_;
  std::vector<Answer> answers_;
  std::thread thread_;
};

// ---- The client side.

Arm paper_arm() { return builtin::iiwa14_paper(); }

FriOptions test_options() {
  FriOptions o;
  o.client_port = 0;           // any free port: tests may run in parallel
  o.receive_timeout = 1.0;     // generous: the machine is shared
  o.connect_timeout = 5.0;
  return o;
}

FriEndpoint at(const FakeController& c) { return FriEndpoint{"127.0.0.1", c.port()}; }

RobotCommand velocity(const Q& v_model) {
  RobotCommand c;
  c.dtheta_desired.resize(7);
  for (int i = 0; i < 7; ++i) c.dtheta_desired[i] = v_model[static_cast<std::size_t>(i)];
  return c;
}

struct RunResult {
  RobotStatus first = RobotStatus::Ok;
  RobotStatus last = RobotStatus::Ok;
  int cycles = 0;  // successful read()s
  std::vector<RobotState> states;
};

// The HIL loop in miniature: read, write the velocity, until read() fails or `max_cycles`.
RunResult run_client(FriRobot& robot, const std::function<Q(int)>& v, int max_cycles = 1000,
                     const std::function<void(int)>& after_write = {}) {
  RunResult r;
  RobotState s;
  r.first = r.last = robot.read(s);
  while (r.last == RobotStatus::Ok && r.cycles < max_cycles) {
    r.states.push_back(s);
    robot.write(velocity(v(r.cycles)));
    if (after_write) after_write(r.cycles);
    ++r.cycles;
    r.last = robot.read(s);
  }
  return r;
}

// A fake controller playing `script` to a client (given the controller's address, or none).
struct Session {
  FakeController ctl;
  FriRobot robot;
  explicit Session(std::vector<Step> script, const FriOptions& o = test_options(), const Arm& arm = paper_arm(),
                   bool with_host = true)
      : ctl(std::move(script)), robot(arm, o, with_host ? at(ctl) : FriEndpoint{}) {
    ctl.start(robot.local_port());
  }
  // The loop until read() fails, then the end of the script.
  RunResult run(const std::function<Q(int)>& v = [](int) { return Q{}; }, int max_cycles = 1000,
                const std::function<void(int)>& after_write = {}) {
    RunResult r = run_client(robot, v, max_cycles, after_write);
    ctl.join();
    return r;
  }
  // Every answer the script waited for came, and none it forbade.
  void expect_script_followed() const {
    EXPECT_TRUE(ctl.missing.empty());
    EXPECT_TRUE(ctl.unexpected.empty());
  }
};

const Q kCommanded{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7};
const Q kIpo{-0.4, 1.1, 0.05, -1.2, 0.3, 0.8, 2.0};
const Q kMeasured{-0.41, 1.09, 0.06, -1.19, 0.31, 0.79, 2.01};
const Q kSigns{1, -1, 1, -1, 1, -1, 1};  // iiwa14_r820.md: joints 2, 4, 6 flip

Mon mon(std::uint32_t seq, FRISessionState state) {
  Mon m;
  m.seq = seq;
  m.state = state;
  m.commanded = kCommanded;
  m.ipo = kIpo;
  m.measured = kMeasured;
  m.stamp = 1000.0 + 0.001 * seq;
  return m;
}

Step step(const Mon& m, bool answer = true) { return Step{monitoring(m), answer}; }

// ---- Tests.

TEST(FriRobot, SignMapOfTheIiwa14IsJoints246Negated) {
  // The paper's DH table vs KUKA's readings (reference file): the default of robot "iiwa14".
  const Arm arm = paper_arm();
  for (int i = 0; i < 7; ++i) EXPECT_EQ(arm.controller_joint_sign[static_cast<std::size_t>(i)], kSigns[static_cast<std::size_t>(i)]) << i;
  const Arm urdf = io::robot_by_name("iiwa14_urdf");
  for (int i = 0; i < 7; ++i) EXPECT_EQ(urdf.controller_joint_sign[static_cast<std::size_t>(i)], 1.0) << i;
}

TEST(FriRobot, StateProgressionAndWhatIsSentInEachState) {
  std::vector<Step> script;
  std::uint32_t seq = 0;
  script.push_back(step(mon(seq++, MONITORING_WAIT)));
  script.push_back(step(mon(seq++, MONITORING_READY)));
  script.push_back(step(mon(seq++, COMMANDING_WAIT)));
  const int active = 20;
  for (int k = 0; k < active; ++k) script.push_back(step(mon(seq++, COMMANDING_ACTIVE)));
  script.push_back(step(mon(seq++, IDLE), false));
  Session session(script);
  FakeController& ctl = session.ctl;
  FriRobot& robot = session.robot;
  const Q v{0.1, 0.2, -0.1, 0.05, -0.2, 0.3, -0.4};  // rad/s, model convention
  const RunResult r = session.run([&](int) { return v; });

  EXPECT_EQ(r.first, RobotStatus::Ok);
  EXPECT_EQ(r.cycles, active);
  EXPECT_EQ(r.last, RobotStatus::ConnectionLost);
  EXPECT_NE(robot.error().find("IDLE"), std::string::npos) << robot.error();
  session.expect_script_followed();  // IDLE is never answered
  ASSERT_EQ(ctl.answers().size(), static_cast<std::size_t>(3 + active));
  for (std::size_t i = 0; i < ctl.answers().size(); ++i) {
    const Answer& a = ctl.answers()[i];
    ASSERT_TRUE(a.decoded);
    // Command sequence counter from 0, +1 per message sent; reflected = the monitoring seq.
    EXPECT_EQ(a.message.header().sequencecounter(), i);
    EXPECT_EQ(a.message.header().reflectedsequencecounter(), a.step);
    EXPECT_FALSE(a.message.commanddata().has_jointtorque());  // POSITION mode
  }
  // MONITORING_*: the commanded position echoed; COMMANDING_WAIT: the IPO setpoint, exactly.
  EXPECT_EQ(joint_positions(ctl.answers()[0].message.commanddata().jointposition()), kCommanded);
  EXPECT_EQ(joint_positions(ctl.answers()[1].message.commanddata().jointposition()), kCommanded);
  EXPECT_EQ(joint_positions(ctl.answers()[2].message.commanddata().jointposition()), kIpo);
  // COMMANDING_ACTIVE: IPO at entry + sign .* v * dt per answer (dt = 1 ms), nothing clamped.
  for (int k = 0; k < active; ++k) {
    const Q q = joint_positions(ctl.answers()[static_cast<std::size_t>(3 + k)].message.commanddata().jointposition());
    for (std::size_t j = 0; j < 7; ++j)
      EXPECT_NEAR(q[j], kIpo[j] + kSigns[j] * v[j] * 0.001 * (k + 1), 1e-12) << "answer " << k << " joint " << j;
  }
  EXPECT_EQ(robot.stats().commands_sent, static_cast<std::uint64_t>(3 + active));
  EXPECT_EQ(robot.stats().velocity_clamped + robot.stats().position_clamped, 0u);
  // Every state visited, transitions in the order announced (the SDK's onStateChange, §7).
  EXPECT_EQ(robot.stats().states_visited, 0x1fu);
  ASSERT_EQ(robot.stats().transition_count, 5);
  const std::array<std::array<int, 2>, 5> expected{{{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 0}}};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(robot.stats().transitions[i][0], expected[i][0]);
    EXPECT_EQ(robot.stats().transitions[i][1], expected[i][1]);
  }
  // The state the loop saw: KUKA readings mapped to the model convention, robot time stamps.
  ASSERT_FALSE(r.states.empty());
  for (std::size_t j = 0; j < 7; ++j) {
    EXPECT_EQ(r.states[0].theta_measured[static_cast<int>(j)], kSigns[j] * kMeasured[j]);
    EXPECT_EQ(r.states[0].theta_commanded[static_cast<int>(j)], kSigns[j] * kCommanded[j]);
  }
  EXPECT_NEAR(r.states[1].t - r.states[0].t, 0.001, 1e-9);
}

TEST(FriRobot, SignMapAgreesWithTheUrdfOfKukasReadings) {
  // The same KUKA joint reading through two robot models: the paper's DH table with its sign
  // map, and the public URDF that follows KUKA's readings (all +1). The flange positions must
  // agree (reference file: to 1e-15 m at random configurations).
  test::rng().seed(5);
  for (int trial = 0; trial < 5; ++trial) {
    Q q{};
    for (std::size_t j = 0; j < 7; ++j) q[j] = test::uniform(-2.0, 2.0);
    std::array<Vector3d, 2> flange;
    int i = 0;
    for (const Arm& arm : {paper_arm(), io::robot_by_name("iiwa14_urdf")}) {
      Mon m = mon(0, COMMANDING_ACTIVE);
      m.measured = q;
      Session session({step(m), step(mon(1, IDLE), false)}, test_options(), arm);
      const RunResult r = session.run();
      ASSERT_EQ(r.states.size(), 1u);
      EXPECT_EQ(r.last, RobotStatus::ConnectionLost);
      flange[static_cast<std::size_t>(i++)] = r.states[0].r_flange_base;
    }
    EXPECT_LT((flange[0] - flange[1]).norm(), 1e-9) << "trial " << trial;
  }
}

// A controller that numbers and orients its axes its own way: axis k reads model joint
// kOrder[k], with the sign of that model joint (Arm::controller_joint_order, _sign).
const std::array<int, 7> kOrder{6, 0, 5, 1, 4, 2, 3};
const Q kOrderSigns{-1, -1, 1, 1, -1, 1, -1};  // per model joint
Arm permuted(Arm arm) {
  for (std::size_t k = 0; k < 7; ++k) {
    arm.controller_joint_order[k] = kOrder[k];
    arm.controller_joint_sign[k] = kOrderSigns[k];
  }
  return arm;
}

TEST(FriRobot, SignedPermutationReadsTheSamePoseAsTheUrdfsOwnReadings) {
  // One pose of the public URDF (its joint senses are KUKA's): read by a controller with the
  // URDF's numbering, and by one that permutes and flips the axes. Through the same URDF, with
  // the map of each, the flange must be the same point (URDF kinematics, not the map, decide).
  test::rng().seed(11);
  const Arm urdf = io::robot_by_name("iiwa14_urdf");
  for (int trial = 0; trial < 3; ++trial) {
    Q q{}, wire{};
    for (std::size_t j = 0; j < 7; ++j) q[j] = test::uniform(-2.0, 2.0);
    for (std::size_t k = 0; k < 7; ++k) wire[k] = kOrderSigns[static_cast<std::size_t>(kOrder[k])] * q[static_cast<std::size_t>(kOrder[k])];
    std::array<Vector3d, 2> flange;
    std::array<VectorJ, 2> theta;
    for (int i = 0; i < 2; ++i) {
      Mon m = mon(0, COMMANDING_ACTIVE);
      m.measured = i == 0 ? q : wire;
      Session session({step(m), step(mon(1, IDLE), false)}, test_options(), i == 0 ? urdf : permuted(urdf));
      const RunResult r = session.run();
      ASSERT_EQ(r.states.size(), 1u);
      flange[static_cast<std::size_t>(i)] = r.states[0].r_flange_base;
      theta[static_cast<std::size_t>(i)] = r.states[0].theta_measured;
    }
    EXPECT_LT((flange[0] - flange[1]).norm(), 1e-12) << "trial " << trial;
    EXPECT_EQ(theta[0], theta[1]) << "trial " << trial;
  }
}

TEST(FriRobot, SignedPermutationOfCommandsTorquesAndLimitsAtTheWire) {
  // Axis k of every answer carries model joint o[k] with its sign: the velocity's integral, the
  // TORQUE mode's torques, and the clamp at that joint's data-sheet speed (iiwa14_r820.md).
  const Arm arm = permuted(paper_arm());
  FriOptions o = test_options();
  o.command_mode = FriCommandMode::Torque;
  o.joint_torque = {1, 2, 3, 4, 5, 6, 7};  // model convention
  std::vector<Step> script;
  for (std::uint32_t seq = 0; seq < 8; ++seq) {
    Mon m = mon(seq, seq == 0 ? COMMANDING_WAIT : COMMANDING_ACTIVE);
    m.mode = TORQUE;
    script.push_back(step(m));
  }
  script.push_back(step(mon(8, IDLE), false));
  Session session(script, o, arm);
  const Q v{0.1, 0.2, -0.1, 0.05, -0.2, 0.3, -0.4};  // rad/s, model convention, below every limit
  const Q fast{9, -9, 9, -9, 9, -9, 9};              // beyond every limit
  const RunResult r = session.run([&](int c) { return c < 4 ? v : fast; });
  ASSERT_EQ(r.cycles, 7);
  const auto& answers = session.ctl.answers();
  ASSERT_EQ(answers.size(), 8u);
  Q expected = kIpo;
  for (std::size_t a = 1; a < answers.size(); ++a) {
    const MessageCommandData& c = answers[a].message.commanddata();
    const Q q = joint_positions(c.jointposition()), tau = joint_positions(c.jointtorque());
    for (std::size_t k = 0; k < 7; ++k) {
      const auto j = static_cast<std::size_t>(kOrder[k]);
      const double step = a <= 4 ? kOrderSigns[j] * v[j] * 0.001
                                 : kOrderSigns[j] * (fast[j] > 0 ? 1 : -1) * arm.links[j].limits.velocity_max * 0.001;
      expected[k] += step;
      EXPECT_NEAR(q[k], expected[k], 1e-12) << "answer " << a << " axis A" << k + 1;
      EXPECT_EQ(tau[k], kOrderSigns[j] * o.joint_torque[j]) << "axis A" << k + 1;
    }
  }
  // The state back in the model's order: joint j = its sign times the axis that reads it.
  for (std::size_t k = 0; k < 7; ++k) {
    const auto j = static_cast<std::size_t>(kOrder[k]);
    EXPECT_EQ(r.states[0].theta_measured[static_cast<int>(j)], kOrderSigns[j] * kMeasured[k]) << j;
    EXPECT_EQ(r.states[0].theta_commanded[static_cast<int>(j)], kOrderSigns[j] * kCommanded[k]) << j;
  }
}

TEST(FriRobot, ReceiveMultiplierThree) {
  FriOptions o = test_options();
  o.receive_multiplier = 3;
  std::vector<Step> script;
  // An IDLE first (never counted, never answered), then 12 non-IDLE messages: answers are due
  // on the 3rd, 6th, 9th, 12th (§8), whatever the state.
  Mon idle = mon(0, IDLE);
  idle.multiplier = 3;
  script.push_back(step(idle, false));
  for (std::uint32_t seq = 1; seq <= 12; ++seq) {
    Mon m = mon(seq, seq <= 3 ? MONITORING_WAIT : seq <= 6 ? COMMANDING_WAIT : COMMANDING_ACTIVE);
    m.multiplier = 3;
    script.push_back(step(m, seq % 3 == 0));
  }
  Mon end = mon(13, IDLE);
  script.push_back(step(end, false));
  Session session(script, o);
  const FakeController& ctl = session.ctl;
  const Q v{1.0, 0, 0, 0, 0, 0, 0};
  const RunResult r = session.run([&](int) { return v; });
  session.expect_script_followed();
  ASSERT_EQ(ctl.answers().size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(ctl.answers()[i].message.header().sequencecounter(), i);  // +1 per reply
    EXPECT_EQ(ctl.answers()[i].message.header().reflectedsequencecounter(), 3 * (i + 1));
  }
  EXPECT_EQ(joint_positions(ctl.answers()[0].message.commanddata().jointposition()), kCommanded);
  EXPECT_EQ(joint_positions(ctl.answers()[1].message.commanddata().jointposition()), kIpo);
  // Each commanding answer stands for 3 send periods: joint 1 moves 1 rad/s * 3 ms.
  EXPECT_NEAR(joint_positions(ctl.answers()[2].message.commanddata().jointposition())[0], kIpo[0] + 0.003, 1e-12);
  EXPECT_NEAR(joint_positions(ctl.answers()[3].message.commanddata().jointposition())[0], kIpo[0] + 0.006, 1e-12);
  EXPECT_EQ(r.cycles, 2);
  EXPECT_NEAR(r.states[1].t - r.states[0].t, 0.003, 1e-9);
}

TEST(FriRobot, DrainsStaleMessagesAndAnswersTheNewest) {
  std::vector<Step> script;
  script.push_back(step(mon(0, COMMANDING_ACTIVE)));
  // While the client is busy (it sleeps after its first write), three messages queue up.
  script.push_back(Step{monitoring(mon(1, COMMANDING_ACTIVE)), false, false, 0.0});
  script.push_back(Step{monitoring(mon(2, COMMANDING_ACTIVE)), false, false, 0.0});
  script.push_back(step(mon(3, COMMANDING_ACTIVE)));
  script.push_back(step(mon(4, IDLE), false));
  Session session(script);
  const FakeController& ctl = session.ctl;
  const FriRobot& robot = session.robot;
  const RunResult r = session.run([](int) { return Q{}; }, 10, [](int cycle) {
    if (cycle == 0) std::this_thread::sleep_for(std::chrono::milliseconds(300));
  });
  session.expect_script_followed();
  ASSERT_EQ(ctl.answers().size(), 2u);
  EXPECT_EQ(ctl.answers()[1].message.header().reflectedsequencecounter(), 3u);
  EXPECT_EQ(ctl.answers()[1].message.header().sequencecounter(), 1u);
  EXPECT_EQ(robot.stats().stale_skipped, 2u);
  EXPECT_EQ(robot.stats().monitoring_received, 5u);
  EXPECT_EQ(r.cycles, 2);
}

// Every commanded position of a run within the limits (KUKA convention, margin applied) and
// every step within min(v_max dt, max_step), whatever the controller asks for.
void expect_within_limits(const std::vector<Answer>& answers, std::size_t first, const Q& start,
                          const Arm& arm, const FriOptions& o, double dt) {
  Q prev = start;
  for (std::size_t i = first; i < answers.size(); ++i) {
    const Q q = joint_positions(answers[i].message.commanddata().jointposition());
    for (std::size_t j = 0; j < 7; ++j) {
      const JointLimits& lim = arm.links[j].limits;
      const double lo = std::min(start[j], lim.position_min + o.joint_limit_margin);
      const double hi = std::max(start[j], lim.position_max - o.joint_limit_margin);
      EXPECT_GE(q[j], lo - 1e-12) << "answer " << i << " joint " << j;
      EXPECT_LE(q[j], hi + 1e-12) << "answer " << i << " joint " << j;
      const double max_step = std::min(lim.velocity_max * dt, o.max_step);
      EXPECT_LE(std::abs(q[j] - prev[j]), max_step + 1e-12) << "answer " << i << " joint " << j;
    }
    prev = q;
  }
}

TEST(FriRobot, ClampsNeverExceeded) {
  // The data-sheet limits of the reference file, independently of the model's numbers.
  const Arm arm = paper_arm();
  const std::array<double, 7> range_deg{170, 120, 170, 120, 170, 120, 175};
  const std::array<double, 7> speed_deg{85, 85, 100, 75, 130, 135, 135};
  for (std::size_t j = 0; j < 7; ++j) {
    EXPECT_NEAR(arm.links[j].limits.position_max, range_deg[j] * kDeg, 1e-9);
    EXPECT_NEAR(arm.links[j].limits.velocity_max, speed_deg[j] * kDeg, 1e-9);
  }
  for (const double max_step_deg : {0.5, 0.05}) {
    FriOptions o = test_options();
    o.max_step = max_step_deg * kDeg;
    // Start near the limits (one joint beyond the margin band: it must not jump in or move out).
    Mon start = mon(0, COMMANDING_ACTIVE);
    start.ipo = Q{168.5 * kDeg, -119.5 * kDeg, 100 * kDeg, 118 * kDeg, -169 * kDeg, 0.0, 174.9 * kDeg};
    std::vector<Step> script;
    const int n = 400;
    for (std::uint32_t seq = 0; seq < static_cast<std::uint32_t>(n); ++seq) {
      Mon m = start;
      m.seq = seq;
      script.push_back(step(m));
    }
    script.push_back(step(mon(static_cast<std::uint32_t>(n), IDLE), false));
    Session session(script, o, arm);
    const FakeController& ctl = session.ctl;
    const FriRobot& robot = session.robot;
    // Huge velocities, outward first, then inward, then alternating (model convention).
    const auto v = [](int k) {
      const double s = k < 150 ? 1.0 : k < 300 ? -1.0 : (k % 2 ? 1.0 : -1.0);
      return Q{50 * s, 50 * s, 1e3 * s, -50 * s, -50 * s, 50 * s, 50 * s};
    };
    bool flagged = false;
    const RunResult r = session.run(v, n + 5, [&](int) { flagged |= robot.flags() != 0; });
    EXPECT_EQ(r.last, RobotStatus::ConnectionLost);
    ASSERT_EQ(ctl.answers().size(), static_cast<std::size_t>(n));
    expect_within_limits(ctl.answers(), 0, start.ipo, arm, o, 0.001);
    EXPECT_TRUE(flagged);
    EXPECT_GT(robot.stats().velocity_clamped, 0u);
    EXPECT_GT(robot.stats().position_clamped, 0u);
    // Joint 2 starts at -119.5 deg, outside the band [-119, 119]: held while pushed outward
    // (the model's +50 rad/s is KUKA's -50), not pulled in with a jump.
    EXPECT_EQ(joint_positions(ctl.answers()[10].message.commanddata().jointposition())[1], -119.5 * kDeg);
    // Joint 1 ends up at its band edge after the outward phase.
    EXPECT_NEAR(joint_positions(ctl.answers()[149].message.commanddata().jointposition())[0], 169 * kDeg, 1e-12);
  }
}

TEST(FriRobot, ForeignDatagramsAreDroppedAndCounted) {
  // With the controller's address configured, and without one: then the client keeps to the
  // first controller it heard.
  for (const bool with_host : {true, false}) {
    std::vector<Step> script;
    script.push_back(step(mon(0, COMMANDING_ACTIVE)));
    Step foreign = step(mon(1, COMMANDING_ACTIVE), false);
    foreign.foreign = true;  // a valid message, but from another port
    script.push_back(foreign);
    script.push_back(foreign);
    script.push_back(step(mon(2, COMMANDING_ACTIVE)));
    script.push_back(step(mon(3, IDLE), false));
    Session session(script, test_options(), paper_arm(), with_host);
    const RunResult r = session.run();
    session.expect_script_followed();
    EXPECT_EQ(session.robot.stats().foreign_dropped, 2u) << with_host;
    EXPECT_EQ(session.robot.stats().monitoring_received, 3u) << with_host;
    EXPECT_EQ(r.cycles, 2) << with_host;
  }
}

TEST(FriRobot, GarbageIsDroppedAndTheSessionGoesOn) {
  std::vector<Step> script;
  script.push_back(step(mon(0, COMMANDING_ACTIVE)));
  FRICommandMessage command;
  command.mutable_header()->set_messageidentifier(kCommandMessageId);
  command.mutable_header()->set_sequencecounter(1);
  command.mutable_header()->set_reflectedsequencecounter(1);
  Bytes command_bytes(100);
  CodecError e = CodecError::None;
  command_bytes.resize(encode(command, command_bytes, e));
  Mon six = mon(1, COMMANDING_ACTIVE);
  Bytes truncated = monitoring(six);
  truncated.resize(truncated.size() - 5);
  for (const Bytes& g : {Bytes{0xde, 0xad, 0xbe, 0xef}, command_bytes, Bytes(1600, 0x0a), Bytes{}, truncated})
    script.push_back(Step{g, false});
  script.push_back(step(mon(2, COMMANDING_ACTIVE)));
  script.push_back(step(mon(3, IDLE), false));
  Session session(script);
  const RunResult r = session.run();
  session.expect_script_followed();
  EXPECT_EQ(session.robot.stats().invalid_dropped, 5u);
  EXPECT_EQ(r.cycles, 2);
  EXPECT_EQ(session.ctl.answers().back().message.header().sequencecounter(), 1u);
}

TEST(FriRobot, ReceiveTimeoutEndsTheRun) {
  FriOptions o = test_options();
  o.receive_timeout = 0.05;
  FakeController ctl({step(mon(0, COMMANDING_ACTIVE)), step(mon(1, COMMANDING_ACTIVE))});
  FriRobot robot(paper_arm(), o, at(ctl));
  ctl.start(robot.local_port());
  RobotState s;
  ASSERT_EQ(robot.read(s), RobotStatus::Ok);
  robot.write(velocity(Q{0.1, 0, 0, 0, 0, 0, 0}));
  ASSERT_EQ(robot.read(s), RobotStatus::Ok);
  robot.write(velocity(Q{0.1, 0, 0, 0, 0, 0, 0}));
  ctl.join();  // the controller goes silent
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(robot.read(s), RobotStatus::ConnectionLost);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(robot.error().find("receive timeout"), std::string::npos) << robot.error();
  EXPECT_LT(waited, 0.05 + 0.5);
  // Sticky: the run is over, and the target is held.
  const Q held = robot.target();
  EXPECT_EQ(robot.write(velocity(Q{1, 1, 1, 1, 1, 1, 1})), RobotStatus::ConnectionLost);
  EXPECT_EQ(robot.target(), held);
  EXPECT_NEAR(held[0], kIpo[0] + 0.0002, 1e-12);
}

TEST(FriRobot, NoControllerAtAll) {
  FriOptions o = test_options();
  o.connect_timeout = 0.1;
  FriRobot robot(paper_arm(), o, FriEndpoint{"127.0.0.1", 9});
  RobotState s;
  EXPECT_EQ(robot.read(s), RobotStatus::ConnectionLost);
  EXPECT_NE(robot.error().find("no monitoring message"), std::string::npos) << robot.error();
  EXPECT_EQ(robot.stats().commands_sent, 0u);  // nothing goes out before a monitoring message
}

// A condition that ends commanding: the answer to that message holds the previous target (or,
// for a fallback to a monitoring state, echoes as that state demands), then read() fails.
void expect_session_end(const Mon& last, const char* text, bool answered, bool held) {
  std::vector<Step> script;
  for (std::uint32_t seq = 0; seq < 5; ++seq) script.push_back(step(mon(seq, COMMANDING_ACTIVE)));
  script.push_back(step(last, answered));
  Session session(script);
  const FakeController& ctl = session.ctl;
  const FriRobot& robot = session.robot;
  const RunResult r = session.run([](int) { return Q{0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5}; });
  EXPECT_EQ(r.cycles, 5) << text;
  EXPECT_EQ(r.last, RobotStatus::ConnectionLost) << text;
  EXPECT_NE(robot.error().find(text), std::string::npos) << robot.error();
  EXPECT_TRUE(ctl.missing.empty()) << text;
  EXPECT_TRUE(ctl.unexpected.empty()) << text;
  if (answered && held) {
    ASSERT_EQ(ctl.answers().size(), 6u);
    EXPECT_EQ(joint_positions(ctl.answers()[5].message.commanddata().jointposition()),
              joint_positions(ctl.answers()[4].message.commanddata().jointposition()))
        << text;
  }
}

TEST(FriRobot, SafetyStopEndsCommanding) {
  for (SafetyState s : {SAFETY_STOP_LEVEL_0, SAFETY_STOP_LEVEL_1, SAFETY_STOP_LEVEL_2}) {
    Mon m = mon(5, COMMANDING_ACTIVE);
    m.safety = s;
    expect_session_end(m, "safety stop", true, true);
  }
}

TEST(FriRobot, QualityBelowGoodEndsCommanding) {
  Mon m = mon(5, COMMANDING_ACTIVE);
  m.quality = FAIR;  // FAIR is explicitly not enough (§6)
  expect_session_end(m, "quality FAIR", true, true);
}

TEST(FriRobot, IdleOrFallbackEndCommanding) {
  expect_session_end(mon(5, IDLE), "IDLE", false, false);
  expect_session_end(mon(5, MONITORING_READY), "left COMMANDING_ACTIVE", true, false);
}

// A controller message the client cannot work with: Fault at once, no answer.
void expect_fault(const Mon& m, const char* text) {
  Session session({step(m, false)});
  RobotState s;
  EXPECT_EQ(session.robot.read(s), RobotStatus::Fault) << text;
  EXPECT_NE(session.robot.error().find(text), std::string::npos) << session.robot.error();
  session.ctl.join();
  session.expect_script_followed();
}

TEST(FriRobot, MismatchedSendPeriodIsAFault) {
  Mon m = mon(0, MONITORING_WAIT);
  m.send_period_ms = 2;
  expect_fault(m, "fri.send_period_ms");
  m = mon(0, MONITORING_WAIT);
  m.multiplier = 2;
  expect_fault(m, "fri.receive_multiplier");
}

TEST(FriRobot, CommandingWithoutIpoSetpointIsAFault) {
  Mon m = mon(0, COMMANDING_WAIT);
  m.with_ipo = false;
  expect_fault(m, "ipoData.jointPosition");
}

TEST(FriRobot, TorqueAndWrenchModesSendTheirValues) {
  // The configured values in CW and CA (the SDK's torque and wrench examples), none before;
  // torques in KUKA's convention at the wire (joints 2, 4, 6 flip).
  const Q tau_model{1, 2, 3, 4, 5, 6, 7};
  const std::array<double, 6> wrench{10, -20, 30, 1, -2, 3};
  for (ClientCommandMode mode : {TORQUE, WRENCH}) {
    FriOptions o = test_options();
    o.command_mode = mode == TORQUE ? FriCommandMode::Torque : FriCommandMode::Wrench;
    o.joint_torque = tau_model;
    o.wrench = wrench;
    Mon r = mon(0, MONITORING_READY);
    r.mode = mode;
    Mon w = mon(1, COMMANDING_WAIT);
    w.mode = mode;
    Mon a = mon(2, COMMANDING_ACTIVE);
    a.mode = mode;
    Session session({step(r), step(w), step(a), step(mon(3, IDLE), false)}, o);
    session.run();
    const FakeController& ctl = session.ctl;
    ASSERT_EQ(ctl.answers().size(), 3u);
    EXPECT_FALSE(ctl.answers()[0].message.commanddata().has_jointtorque());  // monitoring: echo only
    EXPECT_FALSE(ctl.answers()[0].message.commanddata().has_cartesianwrenchfeedforward());
    for (std::size_t i = 1; i < 3; ++i) {
      const MessageCommandData& c = ctl.answers()[i].message.commanddata();
      EXPECT_EQ(c.jointposition().value_size(), 7);
      if (mode == TORQUE) {
        ASSERT_EQ(c.jointtorque().value_size(), 7);
        const Q wire = joint_positions(c.jointtorque());
        for (std::size_t j = 0; j < 7; ++j) EXPECT_EQ(wire[j], kSigns[j] * tau_model[j]) << j;
        EXPECT_FALSE(c.has_cartesianwrenchfeedforward());
      } else {
        ASSERT_EQ(c.cartesianwrenchfeedforward().element_size(), 6);
        for (int j = 0; j < 6; ++j) EXPECT_EQ(c.cartesianwrenchfeedforward().element(j), wrench[static_cast<std::size_t>(j)]);
        EXPECT_FALSE(c.has_jointtorque());
      }
    }
  }
}

TEST(FriRobot, AnotherAnnouncedCommandModeIsAFault) {
  Mon m = mon(0, COMMANDING_WAIT);
  m.mode = TORQUE;  // the scenario's default is position
  expect_fault(m, "fri.command_mode is POSITION");
}

TEST(FriRobot, RequestedTransformationsAreProvidedWithTheMonitoringStamp) {
  FriOptions o = test_options();
  FriFrame f;
  f.name = "PBase";
  f.rotation = Eigen::AngleAxisd(0.3, Vector3d::UnitZ()).toRotationMatrix();
  f.translation = Vector3d(0.01, -0.02, 0.3);
  o.transformations.push_back(f);
  FriFrame other;
  other.name = "Unrequested";
  o.transformations.push_back(other);
  Mon m = mon(0, MONITORING_WAIT);
  m.requested = {"PBase"};
  m.stamp = 12.25;
  Session session({step(m), step(mon(1, IDLE), false)}, o);
  session.run();
  ASSERT_EQ(session.ctl.answers().size(), 1u);
  const MessageCommandData& c = session.ctl.answers()[0].message.commanddata();
  ASSERT_EQ(c.commandedtransformations_size(), 1);
  const Transformation& t = c.commandedtransformations(0);
  EXPECT_EQ(t.name(), "PBase");
  ASSERT_EQ(t.matrix_size(), 12);
  for (int r = 0; r < 3; ++r) {
    for (int col = 0; col < 3; ++col) EXPECT_DOUBLE_EQ(t.matrix(4 * r + col), f.rotation(r, col));
    EXPECT_DOUBLE_EQ(t.matrix(4 * r + 3), 1e3 * f.translation[r]);  // mm on the wire
  }
  ASSERT_TRUE(t.has_timestamp());
  EXPECT_EQ(t.timestamp().sec(), 12u);
  EXPECT_EQ(t.timestamp().nanosec(), 250000000u);
  EXPECT_EQ(session.robot.stats().transformations_sent, 1u);
}

TEST(FriRobot, ARequestedFrameThatIsNotConfiguredIsAFault) {
  Mon m = mon(0, MONITORING_WAIT);
  m.requested = {"Tool"};
  expect_fault(m, "requests transformation 'Tool'");
}

// The paper's sign map, and a signed permutation of the axes (the same work per call).
class FriRobotAllocation : public testing::TestWithParam<bool> {};
INSTANTIATE_TEST_SUITE_P(Maps, FriRobotAllocation, testing::Values(false, true),
                         [](const auto& info) { return info.param ? "SignedPermutation" : "SignsOnly"; });

TEST_P(FriRobotAllocation, ReadAndWriteDoNotAllocate) {
  ASSERT_TRUE(test::allocation_counter_works());
  // Every datagram encoded beforehand; the controller thread only sends and receives.
  const int n = 300;
  std::vector<Bytes> datagrams;
  // TORQUE mode with a requested frame: the longest answers the client sends.
  for (std::uint32_t seq = 0; seq < static_cast<std::uint32_t>(n); ++seq) {
    Mon m = mon(seq, COMMANDING_ACTIVE);
    m.mode = TORQUE;
    m.requested = {"PBase"};
    datagrams.push_back(monitoring(m));
  }
  Bytes garbage{0xff, 0x01, 0x02};
  UdpSocket controller;
  FriOptions o = test_options();
  o.receive_timeout = 0.05;
  o.command_mode = FriCommandMode::Torque;
  o.joint_torque = {1, 2, 3, 4, 5, 6, 7};
  FriFrame frame;
  frame.name = "PBase";
  o.transformations = {frame};
  FriRobot robot(GetParam() ? permuted(paper_arm()) : paper_arm(), o, FriEndpoint{"127.0.0.1", controller.port()});
  std::atomic<int> answered{0};
  std::thread t([&] {
    std::array<std::uint8_t, 2048> buf{};
    for (int k = 0; k < n; ++k) {
      if (k % 50 == 7) controller.send_to(garbage, robot.local_port());
      controller.send_to(datagrams[static_cast<std::size_t>(k)], robot.local_port());
      if (controller.receive(buf.data(), buf.size(), 2.0) > 0) answered.fetch_add(1);
    }
  });
  RobotState s;
  RobotCommand cmd = velocity(Q{0.1, -0.1, 0.2, -0.2, 0.3, -0.3, 0.4});
  RobotStatus status = RobotStatus::Ok;
  for (int k = 0; k < 20 && status == RobotStatus::Ok; ++k) {  // warm-up
    status = robot.read(s);
    robot.write(cmd);
  }
  long allocations = 0;
  int cycles = 0;
  allocations = test::heap_allocations_during([&] {
    while (cycles < n - 20 && status == RobotStatus::Ok) {
      status = robot.read(s);
      if (status == RobotStatus::Ok) robot.write(cmd);
      ++cycles;
    }
    // And the failing path: the controller has gone quiet, the receive timeout strikes.
    status = robot.read(s);
  });
  t.join();
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(status, RobotStatus::ConnectionLost);
  EXPECT_EQ(answered.load(), n);
  EXPECT_GE(robot.stats().invalid_dropped, 5u);
}

TEST(FriRobot, RobotSpecParsing) {
  EXPECT_EQ(parse_fri_robot_spec("fri").host, "");
  EXPECT_EQ(parse_fri_robot_spec("fri:172.31.1.147").host, "172.31.1.147");
  EXPECT_EQ(parse_fri_robot_spec("fri:172.31.1.147").port, 0);
  const FriEndpoint e = parse_fri_robot_spec("fri:localhost:30201");
  EXPECT_EQ(e.host, "localhost");
  EXPECT_EQ(e.port, 30201);
  for (const char* bad : {"fr", "fri:", "fri::30200", "fri:h:0", "fri:h:65536", "fri:h:12x", "fri:h:"})
    EXPECT_THROW(parse_fri_robot_spec(bad), std::invalid_argument) << bad;
  EXPECT_THROW(FriRobot(builtin::iiwa14_paper(), FriOptions{.send_period_ms = 0}, FriEndpoint{}),
               std::runtime_error);
}

}  // namespace
}  // namespace spacehil
