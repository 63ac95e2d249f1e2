// End to end over loopback (issue 5): `spacehil testbed` (the MuJoCo test-bed as an FRI
// controller) in one process, `spacehil run --robot fri` in another, and between them a relay
// in this test that forwards every datagram and records it: the session states on the wire, every
// command the client sent, and a place to inject the faults (stop answering, garbage, another
// port; the test-bed is killed or told to announce a safety stop through its control port).
// A short version of the paper's experiment; the same scenario in-process gives nearly the same
// result (the differences: over FRI a command reaches the servo one send period later, as a
// position setpoint, and the controller's cycle runs on the wall clock).
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "spacehil/io/robots.hpp"
#include "spacehil/io/run_log_reader.hpp"
#include "support/cli.hpp"
#include "support/fri_fake.hpp"

extern char** environ;
namespace fs = std::filesystem;

namespace spacehil {
namespace {

using namespace fri;
using test::FriBytes;
using test::FriQ;
using test::UdpSocket;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("spacehil_e2e_fri_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// `spacehil testbed ...` in the background, stdout and stderr to files.
class Testbed {
 public:
  Testbed(const std::vector<std::string>& args, const fs::path& dir) : out_(dir / "testbed.out"), err_(dir / "testbed.err") {
    std::vector<std::string> all{SPACEHIL_CLI, "testbed"};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Testbed() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  pid_t pid() const { return pid_; }
  // Exit code (128 + signal when killed), or -1 after `timeout` s (then killed).
  int wait(double timeout) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    int status = 0;
    while (std::chrono::steady_clock::now() < end) {
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return -1;
  }
  std::string output() const { return slurp(out_) + slurp(err_); }

 private:
  pid_t pid_ = -1;
  fs::path out_, err_;
};

void send_control(int port, const std::string& command) {
  UdpSocket s;
  s.send_to(FriBytes(command.begin(), command.end()), port);
}

// What a fault action may act on.
struct Context {
  pid_t testbed = -1;
  int control_port = 0;  // the test-bed's command socket
};

// What the relay does besides forwarding, from the k-th COMMANDING_ACTIVE message on.
struct Fault {
  int at = -1;                       // k of the commanding message where it starts
  bool stop_answers = false;         // stop forwarding the client's answers
  std::function<void(const Context&)> action;  // once, at k (kill the test-bed, a command)
  int garbage_every = 0;             // garbage to the client before every k-th message
  int foreign_every = 0;             // a copy from another port before every k-th message
};

struct Sent {
  FriQ q{};
  std::uint32_t seq = 0, reflected = 0;
  int state = -1;  // of the monitoring message it answers
  FriQ ipo{};      // that message's IPO setpoint
};

// Client <-> relay <-> test-bed. The test-bed sends to `testbed_side` (its --port) from
// `testbed_port` (its --local-port); the client, told its robot is at `client_side`, listens on
// `client_port` and accepts only datagrams from client_side.
class Relay {
 public:
  Relay(int testbed_port, int client_port, Fault fault)
      : testbed_port_(testbed_port), client_port_(client_port), fault_(std::move(fault)) {}
  int testbed_side() const { return testbed_side_.port(); }
  int client_side() const { return client_side_.port(); }
  void start(const Context& context) {
    context_ = context;
    thread_ = std::thread([this] { loop(); });
  }
  void stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  ~Relay() { stop(); }

  std::vector<int> states;   // the session states on the wire, each change once
  std::vector<Sent> sent;    // every answer of the client, in order
  int commanding_messages = 0;
  bool fault_reached() const { return fault_.at >= 0 && commanding_messages > fault_.at; }

 private:
  void loop() {
    // Both neighbours run SCHED_FIFO (the client with --realtime, the test-bed always, when
    // permitted); a relay at normal priority would be the one that other work delays.
    sched_param sp{};
    sp.sched_priority = 80;
    pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    std::array<std::uint8_t, 2048> buf{};
    std::array<int, 4096> state_of{};
    std::array<FriQ, 4096> ipo_of{};
    FRIMonitoringMessage m;
    FRICommandMessage c;
    const FriBytes garbage{0x12, 0x34, 0xff, 0xff, 0xff};
    while (!stop_.load()) {
      pollfd p[2] = {{testbed_side_.fd(), POLLIN, 0}, {client_side_.fd(), POLLIN, 0}};
      if (poll(p, 2, 20) <= 0) continue;
      if (p[0].revents & POLLIN) {
        const long n = testbed_side_.receive(buf.data(), buf.size(), 0.0);
        if (n < 0) continue;
        const FriBytes bytes(buf.begin(), buf.begin() + n);
        if (decode(std::span<const std::uint8_t>(bytes), m) == CodecError::None) {
          const int s = m.connectioninfo().sessionstate();
          if (states.empty() || states.back() != s) states.push_back(s);
          const std::size_t slot = m.header().sequencecounter() % state_of.size();
          state_of[slot] = s;
          ipo_of[slot] = test::joint_positions(m.ipodata().jointposition());
          if (s == COMMANDING_ACTIVE) {
            const int k = commanding_messages++;
            if (k == fault_.at && fault_.action) fault_.action(context_);
            if (fault_.garbage_every > 0 && k % fault_.garbage_every == 0) client_side_.send_to(garbage, client_port_);
            if (fault_.foreign_every > 0 && k % fault_.foreign_every == 0) other_.send_to(bytes, client_port_);
          }
        }
        client_side_.send_to(bytes, client_port_);
      }
      if (p[1].revents & POLLIN) {
        const long n = client_side_.receive(buf.data(), buf.size(), 0.0);
        if (n < 0) continue;
        const FriBytes bytes(buf.begin(), buf.begin() + n);
        if (decode(std::span<const std::uint8_t>(bytes), c) == CodecError::None) {
          Sent x;
          x.q = test::joint_positions(c.commanddata().jointposition());
          x.seq = c.header().sequencecounter();
          x.reflected = c.header().reflectedsequencecounter();
          x.state = state_of[x.reflected % state_of.size()];
          x.ipo = ipo_of[x.reflected % ipo_of.size()];
          sent.push_back(x);
        }
        const bool blocked = fault_.stop_answers && fault_.at >= 0 && commanding_messages > fault_.at;
        if (!blocked) testbed_side_.send_to(bytes, testbed_port_);
      }
    }
  }

  int testbed_port_, client_port_;
  Fault fault_;
  Context context_;
  UdpSocket testbed_side_, client_side_, other_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

struct E2e {
  test::CliRun client;
  bool fault_reached = false;
  int testbed_exit = -1;
  std::string testbed_output;
  std::vector<int> states;
  std::vector<Sent> sent;
  fs::path log;
  fs::path scenario;
};

// Writes the client's scenario in `dir` with the client's UDP port; its path.
using ScenarioMaker = std::function<fs::path(const fs::path& dir, int client_port)>;

// The paper's experiment (every key at its default) with the client's port. These tests are
// about the protocol, not timing: a receive timeout of 500 ms on the client and an answer
// deadline of 20 ms on the test-bed (default: one send period), so that a scheduling hiccup of
// a shared 2-core machine (three processes here, the relay among them) is not a loss of the
// connection. The timing at 1 kHz with the defaults is measured in docs/performance.md.
fs::path paper_scenario(const fs::path& dir, int client_port) {
  const fs::path p = dir / "e2e.yaml";
  std::ofstream(p) << "fri:\n  client_port: " << client_port << "\n  receive_timeout_ms: 500\n";
  return p;
}

// One experiment: test-bed, relay, client for `duration` s of experiment.
E2e run_e2e(const std::string& name, double duration, Fault fault = {}, bool quit_after = true,
            const ScenarioMaker& make_scenario = paper_scenario, bool testbed_plays_scenario = false) {
  E2e r;
  const fs::path dir = temp_dir(name);
  const int client_port = test::free_udp_port(), testbed_port = test::free_udp_port(),
            control_port = test::free_udp_port();
  r.scenario = make_scenario(dir, client_port);
  Relay relay(testbed_port, client_port, fault);
  std::vector<std::string> args{"--port", std::to_string(relay.testbed_side()), "--local-port",
                                std::to_string(testbed_port), "--overlay-after", "0.2", "--control-port",
                                std::to_string(control_port), "--bare-loop-cycles", "0", "--duration", "60",
                                "--answer-deadline-ms", "20", "--quiet"};
  if (testbed_plays_scenario) args.insert(args.begin(), r.scenario.string());  // its robot, initial joints
  Testbed testbed(args, dir);
  relay.start(Context{testbed.pid(), control_port});
  r.client = test::run_cli("run " + r.scenario.string() + " --realtime --robot fri:127.0.0.1:" +
                           std::to_string(relay.client_side()) + " --quiet --duration " +
                           std::to_string(duration) + " --out " + dir.string());
  if (quit_after) send_control(control_port, "quit");  // the test-bed announces IDLE and exits
  r.testbed_exit = testbed.wait(10.0);
  relay.stop();
  r.testbed_output = testbed.output();
  r.fault_reached = relay.fault_reached();
  r.states = relay.states;
  r.sent = relay.sent;
  r.log = dir / (r.scenario.stem().string() + ".h5");
  return r;
}

// This VM's scheduler can take a process off the CPU for 100 ms even under SCHED_FIFO (seen in
// these tests under load 8); the test-bed then rightly aborts the overlay, or the client times
// out, before the test's own fault. Such a run says nothing about the protocol: it is repeated
// (at most twice more), and said so.
E2e run_e2e_until_timing_allows(const std::string& name, double duration, const Fault& fault = {},
                                bool quit_after = true, const ScenarioMaker& make_scenario = paper_scenario,
                                bool testbed_plays_scenario = false) {
  for (int attempt = 1;; ++attempt) {
    E2e r = run_e2e(name, duration, fault, quit_after, make_scenario, testbed_plays_scenario);
    const bool lost_early = r.client.exit_code == 4 && !r.fault_reached;
    if (!lost_early || attempt == 3) return r;
    std::printf("[ note     ] attempt %d lost the session to timing before the test's fault, repeating: %s",
                attempt, r.client.err.c_str());
  }
}

// Every position the client sent in COMMANDING_ACTIVE: within the data-sheet joint ranges less
// the client's 1 deg margin, and no step beyond min(v_max * 1 ms, 0.5 deg) from the previous
// one (from the IPO setpoint for the first).
void expect_no_command_beyond_a_limit(const std::vector<Sent>& sent) {
  const Arm arm = io::robot_by_name("iiwa14");
  const double deg = 3.14159265358979323846 / 180.0;
  bool first = true;
  FriQ prev{};
  int checked = 0;
  for (const Sent& s : sent) {
    if (s.state != COMMANDING_ACTIVE) {
      first = true;
      continue;
    }
    if (first) prev = s.ipo;
    first = false;
    for (std::size_t j = 0; j < 7; ++j) {
      const JointLimits& lim = arm.links[j].limits;
      ASSERT_LE(std::abs(s.q[j] - prev[j]), std::min(lim.velocity_max * 0.001, 0.5 * deg) + 1e-12)
          << "command " << s.seq << " joint " << j + 1;
      ASSERT_LE(s.q[j], lim.position_max - deg + 1e-12) << s.seq;
      ASSERT_GE(s.q[j], lim.position_min + deg - 1e-12) << s.seq;
    }
    prev = s.q;
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

void expect_counters(const std::vector<Sent>& sent) {
  ASSERT_FALSE(sent.empty());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    ASSERT_EQ(sent[i].seq, i) << "client sequence counter";  // from 0, +1 per message sent
    if (i > 0) ASSERT_GT(sent[i].reflected, sent[i - 1].reflected) << i;  // the newest, once
  }
}

TEST(E2eFri, PaperExperimentOverLoopbackMatchesTheInProcessRun) {
  const E2e f = run_e2e_until_timing_allows("paper", 2.0);
  ASSERT_EQ(f.client.exit_code, 0) << f.client.out << f.client.err << f.testbed_output;
  EXPECT_EQ(f.testbed_exit, 0) << f.testbed_output;
  // The session on the wire went through every state, ending in IDLE.
  const std::vector<int> expected{MONITORING_WAIT, MONITORING_READY, COMMANDING_WAIT, COMMANDING_ACTIVE};
  std::size_t at = 0;
  for (int s : f.states)
    if (at < expected.size() && s == expected[at]) ++at;
  EXPECT_EQ(at, expected.size()) << f.testbed_output;
  ASSERT_FALSE(f.states.empty());
  EXPECT_EQ(f.states.back(), IDLE);
  expect_counters(f.sent);
  expect_no_command_beyond_a_limit(f.sent);

  const fs::path dir = temp_dir("paper_local");
  const test::CliRun local = test::run_cli("run " + f.scenario.string() + " --quiet --duration 2 --out " + dir.string());
  ASSERT_EQ(local.exit_code, 0) << local.err;
  const io::RunLog a = io::read_run_log(f.log.string());
  const io::RunLog b = io::read_run_log((dir / "e2e.h5").string());
  ASSERT_TRUE(a.complete);
  ASSERT_EQ(a.records, b.records);
  // Measured on this machine (2 s, four runs under load 7-8): end effector within 0.9-1.3 mm,
  // joints within 0.005-0.011 rad, satellite within 0.04-0.12 mm of the in-process run, final
  // errors within 0.05 mm; the bounds leave a factor of about 4.
  const auto max_diff = [&](const char* name) { return (a.array(name) - b.array(name)).cwiseAbs().maxCoeff(); };
  EXPECT_LT(max_diff("r_ee_ine"), 5e-3);
  EXPECT_LT(max_diff("theta_measured"), 0.05);
  EXPECT_LT(max_diff("r_s_ine"), 5e-4);
  EXPECT_NEAR(a.summary.at("final_position_error"), b.summary.at("final_position_error"), 3e-3);
  std::printf("over FRI vs in-process (2 s): max |r_ee| %.3f mm, |theta| %.4f rad, |r_s| %.4f mm; "
              "final error %.2f vs %.2f mm\n",
              1e3 * max_diff("r_ee_ine"), max_diff("theta_measured"), 1e3 * max_diff("r_s_ine"),
              1e3 * a.summary.at("final_position_error"), 1e3 * b.summary.at("final_position_error"));
}

// A random excitation of `spacehil excite` for the paper's robot, with the client's port.
fs::path excitation_scenario(const fs::path& dir, int client_port) {
  const fs::path base = dir / "base.yaml", p = dir / "playback_excitation.yaml";  // excite names it so
  std::ofstream(base) << "name: playback\nfri:\n  client_port: " << client_port << "\n  receive_timeout_ms: 500\n";
  const test::CliRun e = test::run_cli("excite " + base.string() + " --out " + p.string() +
                                       " --random --period 2 --harmonics 3 --periods 1 --seed 4 --quiet");
  EXPECT_EQ(e.exit_code, 0) << e.out << e.err;
  return p;
}

// Identification's joint-trajectory mode on a robot over FRI (issue 16: `spacehil excite` writes
// a scenario that the runtime plays on the virtual test-bed or a real iiwa): the test-bed starts
// at the trajectory's start, the client plays it; the commands stay within the limits, and the
// arm moves as in the in-process run of the same scenario.
TEST(E2eFri, ExcitationTrajectoryPlaysOverFriAsInProcess) {
  const E2e f = run_e2e_until_timing_allows("playback", 2.0, {}, true, excitation_scenario, true);
  ASSERT_EQ(f.client.exit_code, 0) << f.client.out << f.client.err << f.testbed_output;
  expect_counters(f.sent);
  expect_no_command_beyond_a_limit(f.sent);

  const fs::path dir = temp_dir("playback_local");
  const test::CliRun local = test::run_cli("run " + f.scenario.string() + " --quiet --duration 2 --out " + dir.string());
  ASSERT_EQ(local.exit_code, 0) << local.err;
  const io::RunLog a = io::read_run_log(f.log.string());
  const io::RunLog b = io::read_run_log((dir / "playback_excitation.h5").string());
  ASSERT_TRUE(a.complete);
  ASSERT_EQ(a.records, b.records);
  const Eigen::MatrixXd qa = a.array("theta_measured"), qb = b.array("theta_measured");
  // The trajectory moves: otherwise agreement would say nothing.
  const double travel = (qb.colwise().maxCoeff() - qb.colwise().minCoeff()).maxCoeff();
  EXPECT_GT(travel, 0.2);
  const double diff = (qa - qb).cwiseAbs().maxCoeff();
  std::printf("playback over FRI vs in-process (2 s): max |theta| difference %.4f rad, largest joint travel %.3f rad\n",
              diff, travel);
  EXPECT_LT(diff, 0.05);
}

// A robot that is not at the trajectory's start (here the test-bed at the paper's initial pose):
// the client refuses before commanding anything, naming both poses.
TEST(E2eFri, ExcitationTrajectoryIsRefusedWhenTheRobotIsNotAtItsStart) {
  const E2e f = run_e2e_until_timing_allows("playback_away", 2.0, {}, true, excitation_scenario, false);
  EXPECT_NE(f.client.exit_code, 0) << f.client.out << f.client.err;
  const std::string all = f.client.out + f.client.err;
  EXPECT_NE(all.find("the robot is at [-26.2"), std::string::npos) << all;  // the paper's initial joints
  EXPECT_NE(all.find(" deg, the trajectory starts at ["), std::string::npos) << all;
  EXPECT_NE(all.find("move the robot to the trajectory's start first"), std::string::npos) << all;
  for (const Sent& x : f.sent)
    if (x.state == COMMANDING_ACTIVE)
      for (std::size_t i = 0; i < x.q.size(); ++i) ASSERT_NEAR(x.q[i], x.ipo[i], 1e-9) << "a command moved joint " << i + 1;
}

void expect_lost(const E2e& f, const char* text) {
  EXPECT_EQ(f.client.exit_code, 4) << text << "\n" << f.client.out << f.client.err << f.testbed_output;
  EXPECT_NE(f.client.err.find(text), std::string::npos) << f.client.err;
  const io::RunLog log = io::read_run_log(f.log.string());
  EXPECT_TRUE(log.complete) << text;
  EXPECT_GT(log.records, 200u) << text;
  EXPECT_LT(log.records, 3000u) << text;
  expect_counters(f.sent);
  expect_no_command_beyond_a_limit(f.sent);
}

TEST(E2eFri, KillingTheTestbedIsAReceiveTimeout) {
  Fault fault;
  fault.at = 500;
  fault.action = [](const Context& c) { kill(c.testbed, SIGKILL); };
  const E2e f = run_e2e_until_timing_allows("kill", 3.0, fault, false);
  expect_lost(f, "receive timeout");
  EXPECT_EQ(f.testbed_exit, 128 + SIGKILL);
}

TEST(E2eFri, ClientAnswersLostEndCommanding) {
  Fault fault;
  fault.at = 500;
  fault.stop_answers = true;  // the test-bed no longer hears the client: quality drops, abort
  const E2e f = run_e2e_until_timing_allows("noanswer", 3.0, fault);
  expect_lost(f, "COMMANDING_ACTIVE");
}

TEST(E2eFri, SafetyStopEndsTheRun) {
  Fault fault;
  fault.at = 500;
  fault.action = [](const Context& c) { send_control(c.control_port, "safety-stop 1"); };
  const E2e f = run_e2e_until_timing_allows("safety", 3.0, fault);
  expect_lost(f, "safety stop");
  EXPECT_NE(f.client.err.find("SAFETY_STOP_LEVEL_1"), std::string::npos) << f.client.err;
}

TEST(E2eFri, GarbageAndAnotherPortAreDroppedAndTheRunCompletes) {
  Fault fault;
  fault.garbage_every = 100;
  fault.foreign_every = 150;
  const E2e f = run_e2e_until_timing_allows("garbage", 1.0, fault);
  ASSERT_EQ(f.client.exit_code, 0) << f.client.out << f.client.err;
  const io::RunLog log = io::read_run_log(f.log.string());
  EXPECT_GE(log.summary.at("fri_invalid_dropped"), 10.0);
  EXPECT_GE(log.summary.at("fri_foreign_dropped"), 6.0);
  expect_counters(f.sent);
  expect_no_command_beyond_a_limit(f.sent);
}

}  // namespace
}  // namespace spacehil
