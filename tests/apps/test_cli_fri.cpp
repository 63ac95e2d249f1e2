// `spacehil run --robot fri` through the built binary, against an FRI controller played by this
// test: an ideal robot (the measured position is the last commanded one) behind the session
// progression of the facts sheet (§7). The same scenario run in-process on the ideal test-bed
// must give the same experiment; the faults of issue 5 (controller silent, IDLE, safety stop,
// overlay aborted, garbage, foreign datagrams, Ctrl-C) must end as specified with a readable log.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "spacehil/io/robots.hpp"
#include "spacehil/io/run_log_reader.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "support/cli.hpp"
#include "support/fri_fake.hpp"

namespace fs = std::filesystem;

namespace spacehil {
namespace {

using namespace fri;
using test::FriQ;
using test::Mon;
using test::UdpSocket;

fs::path repo_root() { return fs::path(__FILE__).parent_path().parent_path().parent_path(); }

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("spacehil_cli_fri_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// scenarios/ideal.yaml with an fri: section for this test's client port.
fs::path write_scenario(const fs::path& dir, int client_port) {
  std::FILE* in = std::fopen((repo_root() / "scenarios/ideal.yaml").c_str(), "r");
  std::string text;
  for (int c; (c = std::fgetc(in)) != EOF;) text += static_cast<char>(c);
  std::fclose(in);
  // The receive timeout is long: a 1 ms scheduling hiccup on a shared machine is not the
  // connection loss these tests are about.
  text += "\nfri:\n  client_port: " + std::to_string(client_port) +
          "\n  receive_timeout_ms: 300\n  connect_timeout_s: 20\n";
  const fs::path p = dir / "fri_ideal.yaml";
  std::FILE* out = std::fopen(p.c_str(), "w");
  std::fputs(text.c_str(), out);
  std::fclose(out);
  return p;
}

enum class End { None, Silence, Idle, SafetyStop, Fallback };
constexpr std::uint32_t kUnpaired = 0xffffffffu;  // an answer to a message sent before lockstep

struct Plan {
  End end = End::None;
  int end_after = -1;      // commanding cycles before the end event
  int garbage_every = 0;   // a garbage datagram before every k-th commanding message
  int foreign_every = 0;   // a valid message from another port before every k-th
};

struct ControllerLog {
  bool connected = false;
  std::uint32_t states_answered = 0;  // bit per state whose message was answered
  std::vector<FriQ> commands;         // every position commanded in COMMANDING_ACTIVE
  std::vector<std::uint32_t> command_seq, reflected, sent_seq;
  FriQ answer_to_end{};               // the answer to the end event's message, if any
  bool end_answered = false;
};

// The controller side: MONITORING_WAIT every millisecond until the client answers, then in
// lockstep 2 more MW, 3 MR, 3 CW and COMMANDING_ACTIVE until the client stops answering (the
// run is over) or the plan's end event. Robot time advances 1 ms per message.
void play(const UdpSocket& sock, int client_port, const FriQ& q0, const Plan& plan, ControllerLog& log) {
  UdpSocket foreign;
  FriQ q = q0;
  std::uint32_t seq = 0;
  FRICommandMessage answer;
  const auto message = [&](FRISessionState state) {
    Mon m;
    m.seq = seq;
    m.state = state;
    m.measured = q;
    m.commanded = q;
    m.ipo = q0;  // the robot application holds position under the overlay
    m.stamp = 0.001 * seq;
    return m;
  };
  const auto exchange = [&](const Mon& m, double timeout) {
    sock.send_to(test::monitoring(m), client_port);
    ++seq;
    if (!sock.receive(answer, timeout)) return false;
    log.states_answered |= 1u << m.state;
    log.command_seq.push_back(answer.header().sequencecounter());
    log.reflected.push_back(answer.header().reflectedsequencecounter());
    log.sent_seq.push_back(m.seq);
    return true;
  };
  // Until the client answers, messages queue in its socket (it answers the newest of them,
  // §9) or are lost before it binds: their answers come late, so they are collected apart and
  // only checked for their counters; lockstep starts once no more of them arrive.
  const auto late_answer = [&] {
    log.command_seq.push_back(answer.header().sequencecounter());
    log.reflected.push_back(answer.header().reflectedsequencecounter());
    log.sent_seq.push_back(kUnpaired);
  };
  const auto t0 = std::chrono::steady_clock::now();
  while (!log.connected) {
    sock.send_to(test::monitoring(message(MONITORING_WAIT)), client_port);
    ++seq;
    if ((log.connected = sock.receive(answer, 0.001))) late_answer();
    if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(20)) return;
  }
  log.states_answered |= 1u << MONITORING_WAIT;
  while (sock.receive(answer, 0.2)) late_answer();
  for (FRISessionState s : {MONITORING_WAIT, MONITORING_WAIT, MONITORING_READY, MONITORING_READY,
                            MONITORING_READY, COMMANDING_WAIT, COMMANDING_WAIT, COMMANDING_WAIT})
    if (!exchange(message(s), 2.0)) return;
  const test::FriBytes garbage{0x0a, 0xff, 0x13, 0x37};
  for (int k = 0;; ++k) {
    if (k == plan.end_after) {
      Mon m = message(COMMANDING_ACTIVE);
      if (plan.end == End::Silence) return;
      if (plan.end == End::Idle) m.state = IDLE;
      if (plan.end == End::SafetyStop) m.safety = SAFETY_STOP_LEVEL_1;
      if (plan.end == End::Fallback) m.state = MONITORING_READY;
      if ((log.end_answered = exchange(m, 0.5))) log.answer_to_end = test::joint_positions(answer.commanddata().jointposition());
      return;
    }
    if (plan.garbage_every > 0 && k % plan.garbage_every == 0) sock.send_to(garbage, client_port);
    if (plan.foreign_every > 0 && k % plan.foreign_every == 0)
      foreign.send_to(test::monitoring(message(COMMANDING_ACTIVE)), client_port);
    if (!exchange(message(COMMANDING_ACTIVE), 1.0)) return;  // the run is over
    q = test::joint_positions(answer.commanddata().jointposition());  // an ideal robot
    log.commands.push_back(q);
  }
}

struct FriRun {
  test::CliRun cli;
  ControllerLog controller;
  fs::path log_path;
  FriQ q0{};
};

FriRun run_over_fri(const std::string& name, const Plan& plan, const std::string& extra = "--duration 1") {
  FriRun r;
  const fs::path dir = temp_dir(name);
  const int client_port = test::free_udp_port();
  const fs::path scenario = write_scenario(dir, client_port);
  const Scenario sc = io::load_scenario_file(scenario.string());
  for (std::size_t j = 0; j < 7; ++j)  // KUKA's reading of the initial configuration
    r.q0[j] = sc.system.arm.controller_joint_sign[j] * sc.theta_initial[static_cast<int>(j)];
  UdpSocket sock;
  std::thread controller([&] { play(sock, client_port, r.q0, plan, r.controller); });
  r.cli = test::run_cli("run " + scenario.string() + " --robot fri:127.0.0.1:" + std::to_string(sock.port()) +
                        " --quiet --out " + dir.string() + " " + extra);
  controller.join();
  r.log_path = dir / "ideal.h5";  // the scenario's name
  return r;
}

// No commanded step beyond min(v_max dt, max_step) and no position outside the limits minus the
// margin (scenario defaults: 0.5 deg, 1 deg), from the IPO setpoint on.
void expect_no_command_beyond_a_limit(const FriRun& r) {
  const Arm arm = io::robot_by_name("iiwa14");
  const double deg = 3.14159265358979323846 / 180.0;
  FriQ prev = r.q0;
  for (const FriQ& q : r.controller.commands) {
    for (std::size_t j = 0; j < 7; ++j) {
      const JointLimits& lim = arm.links[j].limits;
      ASSERT_LE(std::abs(q[j] - prev[j]), std::min(lim.velocity_max * 0.001, 0.5 * deg) + 1e-12) << j;
      ASSERT_LE(q[j], lim.position_max - deg + 1e-12) << j;
      ASSERT_GE(q[j], lim.position_min + deg - 1e-12) << j;
    }
    prev = q;
  }
}

void expect_counters_consistent(const ControllerLog& c) {
  ASSERT_FALSE(c.command_seq.empty());
  for (std::size_t i = 0; i < c.command_seq.size(); ++i) {
    ASSERT_EQ(c.command_seq[i], i);  // from 0, +1 per message sent
    if (c.sent_seq[i] != kUnpaired) ASSERT_EQ(c.reflected[i], c.sent_seq[i]) << i;
    if (i > 0) ASSERT_GT(c.reflected[i], c.reflected[i - 1]) << i;  // newest first, never twice
  }
}

TEST(CliFri, RunOverFriMatchesTheInProcessRun) {
  const FriRun f = run_over_fri("complete", Plan{});
  ASSERT_EQ(f.cli.exit_code, 0) << f.cli.out << f.cli.err;
  EXPECT_NE(f.cli.out.find("status            completed"), std::string::npos) << f.cli.out;
  EXPECT_NE(f.cli.out.find("MONITORING_WAIT -> MONITORING_READY -> COMMANDING_WAIT -> COMMANDING_ACTIVE"),
            std::string::npos)
      << f.cli.out;
  ASSERT_TRUE(f.controller.connected);
  // Every state before the end was answered; one commanding answer per loop cycle.
  EXPECT_EQ(f.controller.states_answered, 0x1eu);
  EXPECT_EQ(f.controller.commands.size(), 1001u);
  expect_counters_consistent(f.controller);
  expect_no_command_beyond_a_limit(f);

  // The same scenario in-process on the ideal test-bed. The fake controller is an ideal robot
  // with one answer period of transport, which is what the in-process loop models too (the
  // robot integrates the last command over one period), so the two must agree to rounding.
  const fs::path dir = temp_dir("inprocess");
  const fs::path scenario = write_scenario(dir, 30200);
  const test::CliRun local = test::run_cli("run " + scenario.string() + " --quiet --duration 1 --out " + dir.string());
  ASSERT_EQ(local.exit_code, 0) << local.out << local.err;
  const io::RunLog a = io::read_run_log(f.log_path.string());
  const io::RunLog b = io::read_run_log((dir / "ideal.h5").string());
  ASSERT_TRUE(a.complete);
  ASSERT_EQ(a.records, b.records);
  for (const char* name : {"theta_measured", "r_ee_ine", "r_s_ine", "dtheta_desired"}) {
    const double diff = (a.array(name) - b.array(name)).cwiseAbs().maxCoeff();
    EXPECT_LT(diff, 1e-9) << name;
  }
  EXPECT_NEAR(a.summary.at("final_position_error"), b.summary.at("final_position_error"), 1e-9);
  // Every answer the controller received was counted as sent, and none more.
  EXPECT_EQ(a.summary.at("fri_commands_sent"), static_cast<double>(f.controller.command_seq.size()));
  EXPECT_EQ(a.strings.at("robot_link").rfind("fri:127.0.0.1:", 0), 0u);
  // The log's robot time comes from the controller's time stamps: 1 ms per cycle.
  const std::vector<double>& t = a.scalar("t_robot");
  EXPECT_NEAR(t[1000] - t[0], 1.0, 1e-9);
}

struct FaultCase {
  End end;
  const char* text;
  bool answered;  // the end event's message gets an answer (holding, or the state's echo)
};

TEST(CliFri, ConnectionLossEndsWithItsExitCodeAndAReadableLog) {
  for (const FaultCase& c : {FaultCase{End::Silence, "receive timeout", false},
                             FaultCase{End::Idle, "IDLE", false},
                             FaultCase{End::SafetyStop, "safety stop", true},
                             FaultCase{End::Fallback, "left COMMANDING_ACTIVE", true}}) {
    Plan plan;
    plan.end = c.end;
    plan.end_after = 300;
    const FriRun f = run_over_fri("fault", plan, "--duration 5");
    EXPECT_EQ(f.cli.exit_code, 4) << c.text << "\n" << f.cli.out << f.cli.err;
    EXPECT_NE(f.cli.err.find(c.text), std::string::npos) << f.cli.err;
    EXPECT_NE(f.cli.out.find("robot connection lost"), std::string::npos) << f.cli.out;
    EXPECT_EQ(f.controller.commands.size(), 300u) << c.text;
    EXPECT_EQ(f.controller.end_answered, c.answered) << c.text;
    if (c.end == End::SafetyStop) EXPECT_EQ(f.controller.answer_to_end, f.controller.commands.back());  // held
    expect_no_command_beyond_a_limit(f);
    const io::RunLog log = io::read_run_log(f.log_path.string());
    EXPECT_TRUE(log.complete) << c.text;
    EXPECT_EQ(log.records, 300u) << c.text;
  }
}

TEST(CliFri, GarbageAndForeignDatagramsAreDroppedAndCounted) {
  Plan plan;
  plan.garbage_every = 100;
  plan.foreign_every = 150;
  const FriRun f = run_over_fri("garbage", plan, "--duration 0.5");
  ASSERT_EQ(f.cli.exit_code, 0) << f.cli.out << f.cli.err;
  expect_counters_consistent(f.controller);
  const io::RunLog log = io::read_run_log(f.log_path.string());
  EXPECT_EQ(log.summary.at("fri_invalid_dropped"), 6.0);   // k = 0, 100, ..., 500
  EXPECT_EQ(log.summary.at("fri_foreign_dropped"), 4.0);   // k = 0, 150, 300, 450
}

TEST(CliFri, CtrlCWhileWaitingForTheRobot) {
  const fs::path dir = temp_dir("sigint");
  const fs::path scenario = write_scenario(dir, test::free_udp_port());
  const test::CliRun r = test::run_cli("run " + scenario.string() + " --robot fri:127.0.0.1:9 --quiet --out " +
                                       dir.string() + " & pid=$!; sleep 1; kill -INT $pid; wait $pid");
  EXPECT_EQ(r.exit_code, 130) << r.out << r.err;
  EXPECT_NE(r.out.find("status            interrupted"), std::string::npos) << r.out;
  EXPECT_TRUE(io::read_run_log((dir / "ideal.h5").string()).complete);
}

TEST(CliFri, BadRobotSpecAndPeriodMismatchAreBadInput) {
  const fs::path dir = temp_dir("bad");
  const fs::path scenario = write_scenario(dir, test::free_udp_port());
  test::CliRun r = test::run_cli("run " + scenario.string() + " --robot fri:127.0.0.1:99999 --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--robot"), std::string::npos) << r.err;
  std::FILE* f = std::fopen((dir / "p.yaml").c_str(), "w");
  std::fputs("fri:\n  send_period_ms: 2\n", f);  // the loop's 1 ms period no longer matches
  std::fclose(f);
  r = test::run_cli("run " + (dir / "p.yaml").string() + " --robot fri --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("fri.send_period_ms"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace spacehil
