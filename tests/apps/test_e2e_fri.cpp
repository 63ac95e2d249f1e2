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
#include <utility>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "spacehil/io/robots.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/io/run_log_reader.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/validation/emulation_reference.hpp"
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
            const ScenarioMaker& make_scenario = paper_scenario, bool testbed_plays_scenario = false,
            const std::vector<std::string>& testbed_options = {}) {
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
  args.insert(args.end(), testbed_options.begin(), testbed_options.end());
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
                                bool testbed_plays_scenario = false,
                                const std::vector<std::string>& testbed_options = {}) {
  for (int attempt = 1;; ++attempt) {
    E2e r = run_e2e(name, duration, fault, quit_after, make_scenario, testbed_plays_scenario, testbed_options);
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

// Microgravity emulation over FRI (issue 15, docs/emulation.md): a shipped emulation scenario
// with the client's port added; `extra` goes under the scenario's fri: section.
// `edits` replace text of the shipped file (each must occur in it).
using Edits = std::vector<std::pair<std::string, std::string>>;
ScenarioMaker emulation_scenario(const std::string& shipped, const std::string& extra = "", const Edits& edits = {}) {
  return [shipped, extra, edits](const fs::path& dir, int client_port) {
    const fs::path src = fs::path(SPACEHIL_TEST_DATA_DIR) / ".." / ".." / "scenarios" / "emulation" / (shipped + ".yaml");
    std::string text = slurp(src);
    for (const auto& [from, to] : edits) {
      const std::size_t at = text.find(from);
      EXPECT_NE(at, std::string::npos) << from;
      if (at != std::string::npos) text.replace(at, from.size(), to);
    }
    const fs::path p = dir / ("emulation_" + shipped + ".yaml");  // the log is named after the scenario's name
    std::ofstream(p) << text << "\nfri:\n  client_port: " << client_port << "\n  receive_timeout_ms: 500\n" << extra;
    return p;
  };
}

// The FRI run's log and that of the same duration in process of `scenario` (default: the FRI
// run's scenario), which must complete.
struct LogPair {
  io::RunLog fri, local;
};
LogPair with_in_process_run(const E2e& f, const std::string& name, double duration, const fs::path& scenario = {}) {
  const fs::path dir = temp_dir(name);
  const test::CliRun local = test::run_cli("run " + (scenario.empty() ? f.scenario : scenario).string() +
                                           " --quiet --duration " + std::to_string(duration) + " --out " + dir.string());
  EXPECT_EQ(local.exit_code, 0) << local.err;
  LogPair p{io::read_run_log(f.log.string()), io::read_run_log((dir / f.log.filename()).string())};
  EXPECT_TRUE(p.fri.complete);
  return p;
}

struct EmulationComparison {
  double theta = 0.0, r_ee = 0.0, r_s = 0.0, travel = 0.0;
  double peak_tau_ext = 0.0;  // of the in-process run
};

// The emulated arm over FRI (log a) against the same scenario in process (log b).
EmulationComparison compare_emulation(const io::RunLog& a, const io::RunLog& b) {
  EmulationComparison c;
  const Eigen::MatrixXd& qa = a.array("theta_emulated");
  const Eigen::MatrixXd& qb = b.array("theta_emulated");
  c.theta = (qa - qb).cwiseAbs().maxCoeff();
  c.r_ee = (a.array("r_ee_ine") - b.array("r_ee_ine")).rowwise().norm().maxCoeff();
  c.r_s = (a.array("r_s_ine") - b.array("r_s_ine")).rowwise().norm().maxCoeff();
  c.travel = (b.array("r_ee_ine").rowwise() - b.array("r_ee_ine").row(0)).rowwise().norm().maxCoeff();
  c.peak_tau_ext = b.array("tau_external").cwiseAbs().maxCoeff();
  return c;
}

// Position mode: `spacehil testbed` plays the contact scenario (its mock-up included: the
// contact exists only in the test-bed's process), the client runs the emulation and commands the
// emulated joints over FRI. The same scenario in process is the reference. Over FRI a command
// reaches the servo one send period later (1 ms: the answer arrives after the controller's
// cycle has started the period) and the controller's cycle runs on the wall clock, i.e. a
// command-path delay of about one period, which in contact shifts the rebound by about that
// time (docs/emulation.md: 2.3 mm at 5 ms on each path against the pure simulation). And on a
// loaded machine the client sometimes answers late and skips a message: the emulation holds its
// external-torque estimate across such a gap (runtime/emulation.cpp) and its time stands still
// for a period while the robot's holds its setpoint. Measured (2 s, this 2-core machine at load
// 6-7, 0-13 gaps per run): 0.16-0.63 mm; the bound is 1.5 mm.
TEST(E2eFri, EmulationInPositionModeMatchesTheInProcessRun) {
  const E2e f = run_e2e_until_timing_allows("emulation", 2.0, {}, true, emulation_scenario("contact_mockup"), true);
  ASSERT_EQ(f.client.exit_code, 0) << f.client.out << f.client.err << f.testbed_output;
  EXPECT_EQ(f.testbed_exit, 0) << f.testbed_output;
  expect_counters(f.sent);
  expect_no_command_beyond_a_limit(f.sent);
  const LogPair logs = with_in_process_run(f, "emulation_local", 2.0);
  const io::RunLog &a = logs.fri, &b = logs.local;
  ASSERT_EQ(a.records, b.records);
  const EmulationComparison c = compare_emulation(a, b);
  const std::vector<double>& ta = a.scalar("t");
  double longest = 0.0;
  int late = 0;
  for (std::size_t k = 1; k < ta.size(); ++k) {
    longest = std::max(longest, ta[k] - ta[k - 1]);
    late += ta[k] - ta[k - 1] > 1.5e-3 ? 1 : 0;
  }
  std::printf("FRI: samples %.1f ms apart at most, %d more than one period apart\n", 1e3 * longest, late);
  std::printf("emulation over FRI vs in-process (2 s, contact): max |theta_emulated| %.5f rad, |r_ee| %.3f mm, "
              "|r_s| %.4f mm; end effector travel %.1f mm, peak external torque %.2f N m\n",
              c.theta, 1e3 * c.r_ee, 1e3 * c.r_s, 1e3 * c.travel, c.peak_tau_ext);
  // The experiment moves and touches: otherwise agreement would say nothing.
  EXPECT_GT(c.travel, 0.01);
  EXPECT_GT(c.peak_tau_ext, 1.0);
  EXPECT_LT(c.r_ee, 1.5e-3);
}

// The emulated end effector of a log against the pure simulation of its scenario
// (validation/emulation_reference.hpp: one MuJoCo simulation of the free-floating arm with the
// mock-up, no robot, no loop): largest distance [m].
double max_distance_to_pure(const io::RunLog& log, const std::vector<EmulationReferenceSample>& ref) {
  const Eigen::MatrixXd& r = log.array("r_ee_ine");
  double worst = 0.0;
  for (Eigen::Index k = 0; k < std::min<Eigen::Index>(r.rows(), static_cast<Eigen::Index>(ref.size())); ++k)
    worst = std::max(worst, (r.row(k).transpose() - ref[static_cast<std::size_t>(k)].r_ee_ine).norm());
  return worst;
}

// spacehil's own compensation (emulation.compensation: dynamics, runtime/emulation.hpp) written
// out again from a log's measured joints and torques: the ground arm's inverse dynamics at
// t_{k-1} by central differences of the encoders (on the log's time stamps), minus the mean of
// the torque samples k-1, k.
// Row k (from 2) is the estimate the loop makes at cycle k.
Eigen::MatrixXd own_compensation(const io::RunLog& log, const Scenario& sc) {
  FixedBaseModel ground;
  ground.arm = sc.system.arm;
  ground.R_ine_base = sc.testbed.R_world_base;
  ground.gravity_ine = sc.testbed.gravity_world;
  Data d(ground);
  const Eigen::MatrixXd& q = log.array("theta_measured");
  const Eigen::MatrixXd& tau = log.array("tau_measured");
  const std::vector<double>& t = log.scalar("t");
  const auto k_at = [](Eigen::Index k) { return static_cast<std::size_t>(k); };
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(q.rows(), q.cols());
  for (Eigen::Index k = 2; k < q.rows(); ++k) {
    const double h0 = t[k_at(k - 1)] - t[k_at(k - 2)], h1 = t[k_at(k)] - t[k_at(k - 1)];  // one period, or two after a skipped message
    const VectorJ q0 = q.row(k - 2).transpose(), q1 = q.row(k - 1).transpose(), q2 = q.row(k).transpose();
    const VectorJ v = (q2 - q0) / (h0 + h1), a = 2.0 / (h0 + h1) * ((q2 - q1) / h1 - (q1 - q0) / h0);
    rnea(ground, d, q1, v, a);
    out.row(k) = (d.tau.head(ground.arm.n) - 0.5 * (tau.row(k) + tau.row(k - 1)).transpose()).transpose();
  }
  return out;
}

// FRI's external-torque field (fri/fri_external_torque.hpp: the test-bed controller's MuJoCo
// model of the arm minus its torque sensors) as the emulation's input, external_torque: fri.
// 1. The model matches and nothing touches the arm (the space controller holds the start pose,
//    the mock-up 2 cm away), sensor noise 0.05 N m: FRI's estimate and spacehil's own
//    compensation (written out again from the same log's encoders and torques) agree within the
//    noise: their difference is n_k - (n_k + n_{k-1}) / 2 = (n_k - n_{k-1}) / 2, sigma / sqrt(2)
//    per sample; bound 5 sigma / sqrt(2) over 1000 samples per joint, and no bias.
// 2. Contact (the shipped contact scenario, no noise): with either input the emulated end
//    effector stays within a stated distance of the pure simulation (below).
TEST(E2eFri, EmulationOnFriExternalTorqueAgreesWithOwnCompensationWithinTheNoise) {
  const double sigma = 0.05;
  const Edits at_rest{{"r_ee_m: [0.976715, 0.162972, 0.327988]", "r_ee_m: [1.056715, 0.162972, 0.327988]"},
                      {"  physics_step_s: 0.0005\n", "  physics_step_s: 0.0005\n  torque_noise_std_Nm: 0.05\n"},
                      {"external_torque: sensors", "external_torque: fri"}};
  const E2e f = run_e2e_until_timing_allows("emulation_fri_rest", 1.0, {}, true,
                                            emulation_scenario("contact_mockup", "", at_rest), true);
  ASSERT_EQ(f.client.exit_code, 0) << f.client.out << f.client.err << f.testbed_output;
  const io::RunLog a = io::read_run_log(f.log.string());
  ASSERT_TRUE(a.complete);
  const Scenario sc = io::load_scenario_file(f.scenario.string());
  const Eigen::MatrixXd own = own_compensation(a, sc);
  const Eigen::MatrixXd& fri_all = a.array("tau_external");
  // Rows whose differences span a message the client skipped (a late answer on a loaded
  // machine) are left out: there spacehil's own estimate is not made (runtime/emulation.cpp).
  const std::vector<double>& t = a.scalar("t");
  std::vector<Eigen::Index> kept;
  for (std::size_t k = 2; k < t.size(); ++k)
    if (t[k] - t[k - 1] < 1.5e-3 && t[k - 1] - t[k - 2] < 1.5e-3) kept.push_back(static_cast<Eigen::Index>(k));
  const auto rows = static_cast<Eigen::Index>(kept.size());
  EXPECT_GT(rows, 900);
  Eigen::MatrixXd fri(rows, fri_all.cols()), diff(rows, fri_all.cols());
  for (Eigen::Index i = 0; i < rows; ++i) {
    fri.row(i) = fri_all.row(kept[static_cast<std::size_t>(i)]);
    diff.row(i) = fri.row(i) - own.row(kept[static_cast<std::size_t>(i)]);
  }
  const double worst = diff.cwiseAbs().maxCoeff();
  const Eigen::RowVectorXd bias = diff.colwise().mean();
  std::printf("at rest, noise %.2f N m: FRI's external torque - own compensation: max %.3f N m, largest mean %.4f N m, "
              "std %.4f N m (sigma/sqrt(2) = %.4f); FRI's own max %.3f N m\n",
              sigma, worst, bias.cwiseAbs().maxCoeff(),
              std::sqrt((diff.rowwise() - bias).squaredNorm() / static_cast<double>(diff.size())), sigma / std::sqrt(2.0),
              fri.cwiseAbs().maxCoeff());
  EXPECT_GT(fri.cwiseAbs().maxCoeff(), 2.0 * sigma) << "the field carries the noise";
  EXPECT_LT(fri.cwiseAbs().maxCoeff(), 5.0 * sigma) << "nothing but the noise";
  EXPECT_LT(worst, 5.0 * sigma / std::sqrt(2.0));
  for (Eigen::Index j = 0; j < bias.size(); ++j)
    EXPECT_LT(std::abs(bias[j]), 4.0 * sigma / std::sqrt(static_cast<double>(rows))) << "joint " << j + 1;
}

TEST(E2eFri, EmulationOnFriExternalTorqueInContactFollowsThePureSimulation) {
  const E2e s = run_e2e_until_timing_allows("emulation_contact_sensors", 2.0, {}, true,
                                            emulation_scenario("contact_mockup"), true);
  ASSERT_EQ(s.client.exit_code, 0) << s.client.out << s.client.err << s.testbed_output;
  const E2e f = run_e2e_until_timing_allows("emulation_contact_fri", 2.0, {}, true,
                                            emulation_scenario("contact_mockup", "", {{"external_torque: sensors", "external_torque: fri"}}), true);
  ASSERT_EQ(f.client.exit_code, 0) << f.client.out << f.client.err << f.testbed_output;
  const std::vector<EmulationReferenceSample> ref = simulate_emulation_reference(io::load_scenario_file(s.scenario.string()));
  const io::RunLog ls = io::read_run_log(s.log.string()), lf = io::read_run_log(f.log.string());
  ASSERT_TRUE(ls.complete && lf.complete);
  double peak_force = 0.0;
  for (const EmulationReferenceSample& r : ref) peak_force = std::max(peak_force, r.contact_force_tip.norm());
  const double ds = max_distance_to_pure(ls, ref), df = max_distance_to_pure(lf, ref);
  const double between = (ls.array("r_ee_ine") - lf.array("r_ee_ine")).rowwise().norm().maxCoeff();
  std::printf("contact over FRI vs the pure simulation (peak force %.1f N): own compensation %.3f mm, FRI's external "
              "torque %.3f mm; between the two %.3f mm\n",
              peak_force, 1e3 * ds, 1e3 * df, 1e3 * between);
  EXPECT_GT(peak_force, 5.0) << "the arm should touch the mock-up";
  EXPECT_LT(ds, 1.5e-3);
  EXPECT_LT(df, 1.5e-3);
}

// Torque mode (FRI TORQUE under the test-bed's joint impedance, runtime/emulation_torque.hpp):
// the client sends the emulated joints as the impedance's setpoint and, on top, the torque that
// moves the ground arm along the emulated motion less the measured external torque. Against the
// in-process run (position servo) of the same scenario. The joint impedance (1000 N m/rad,
// damping ratio 0.7) is far softer than the position servo (1e5 N m/rad on joint 2): what the
// feed-forward does not supply shows as tracking error. The external torque is FRI's
// (external_torque: fri, which torque mode requires: spacehil's own estimate is a period behind
// and made the soft impedance unstable, runtime/emulation_torque.hpp). Measured: 0.08-0.11 mm
// from the in-process run, the robot within 0.22 mrad of the emulated joints; bound 0.5 mm.
TEST(E2eFri, EmulationInTorqueModeMatchesTheInProcessRun) {
  const Edits on_fri_torque{{"external_torque: sensors", "external_torque: fri"}};
  const E2e f = run_e2e_until_timing_allows("emulation_torque", 2.0, {}, true,
                                            emulation_scenario("contact_mockup", "  command_mode: torque\n", on_fri_torque), true,
                                            {"--command-mode", "torque", "--joint-stiffness", "1000", "--joint-damping", "0.7"});
  ASSERT_EQ(f.client.exit_code, 0) << f.client.out << f.client.err << f.testbed_output;
  EXPECT_EQ(f.testbed_exit, 0) << f.testbed_output;
  expect_counters(f.sent);
  // In process: the same experiment on the position servo with spacehil's own compensation.
  const fs::path local_scenario = emulation_scenario("contact_mockup")(temp_dir("emulation_torque_scenario"), 30999);  // port unused
  const LogPair logs = with_in_process_run(f, "emulation_torque_local", 2.0, local_scenario);
  const io::RunLog &a = logs.fri, &b = logs.local;
  ASSERT_EQ(a.records, b.records);
  const EmulationComparison c = compare_emulation(a, b);
  // How far the robot itself was from the emulated joints (the impedance's tracking).
  const double tracking = (a.array("theta_measured") - a.array("theta_emulated")).cwiseAbs().maxCoeff();
  std::printf("emulation in TORQUE mode over FRI vs in-process (2 s, contact): max |theta_emulated| %.5f rad, "
              "|r_ee| %.3f mm; robot vs emulated joints max %.5f rad; peak external torque %.2f N m\n",
              c.theta, 1e3 * c.r_ee, tracking, c.peak_tau_ext);
  EXPECT_GT(c.peak_tau_ext, 1.0);
  EXPECT_LT(c.r_ee, 0.5e-3);
  EXPECT_LT(tracking, 2e-3);
}

// Safety over FRI: an emulated arm that meets more external torque than its limit allows (the
// contact scenario with emulation.torque_limit_fraction 0.012: 3.8 N m on joint 2) stops the
// robot cleanly, in contact and moving: the client ends with the in-process run's status and
// limit (exit 3, "emulation safety stop ... (robot stopped)"), its log complete to the stop, every
// command within the robot's limits, the last ones holding one position; the test-bed holds it
// and ends normally.
TEST(E2eFri, EmulationSafetyStopOverFriStopsTheRobotAsInProcess) {
  // FRI's external torque: spacehil's own estimate over FRI also sees the robot's servo brake and
  // catch up when a command reaches the test-bed a period late (+-0.08 N m on joint 2, now and
  // then 2-4 N m), which alone crossed this tight limit before the contact.
  const Edits tight{{"  compensation: dynamics\n", "  compensation: dynamics\n  torque_limit_fraction: 0.012\n"}};
  Edits tight_fri = tight;
  tight_fri.emplace_back("external_torque: sensors", "external_torque: fri");
  const E2e f = run_e2e_until_timing_allows("emulation_stop", 2.0, {}, true,
                                            emulation_scenario("contact_mockup", "", tight_fri), true);
  EXPECT_EQ(f.client.exit_code, 3) << f.client.out << f.client.err << f.testbed_output;
  EXPECT_NE(f.client.err.find("emulation safety stop: emulation stopped at t = "), std::string::npos) << f.client.err;
  EXPECT_NE(f.client.err.find("(robot stopped)"), std::string::npos) << f.client.err;
  EXPECT_EQ(f.testbed_exit, 0) << f.testbed_output;
  expect_counters(f.sent);
  expect_no_command_beyond_a_limit(f.sent);
  const io::RunLog a = io::read_run_log(f.log.string());
  EXPECT_TRUE(a.complete);
  const fs::path dir = temp_dir("emulation_stop_local");
  const fs::path local_scenario = emulation_scenario("contact_mockup", "", tight)(dir, 30999);  // port unused
  const test::CliRun local = test::run_cli("run " + local_scenario.string() + " --quiet --out " + dir.string());
  EXPECT_EQ(local.exit_code, 3) << local.err;
  const io::RunLog b = io::read_run_log((dir / f.log.filename()).string());
  // The same limit ("external torque on joint 2"), at about the same time.
  const auto limit_of = [](const std::string& err) {
    const std::size_t from = err.find(" s: ") + 4;
    return err.substr(from, err.find("joint ", from) + 7 - from);
  };
  EXPECT_EQ(limit_of(f.client.err), limit_of(local.err)) << f.client.err << "\n" << local.err;
  EXPECT_GT(b.records, 300u) << "the stop should come in contact, not at the start";
  EXPECT_NEAR(static_cast<double>(a.records), static_cast<double>(b.records), 30.0);
  std::printf("safety stop over FRI after %zu records (%s), in process after %zu\n", static_cast<std::size_t>(a.records),
              limit_of(f.client.err).c_str(), static_cast<std::size_t>(b.records));
  // One answer per logged cycle, then the stop's answer: it holds the last position.
  std::vector<FriQ> commanding;
  for (const Sent& x : f.sent)
    if (x.state == COMMANDING_ACTIVE) commanding.push_back(x.q);
  ASSERT_GE(commanding.size(), 2u);
  std::size_t last_moving = 0;
  for (std::size_t i = 1; i < commanding.size(); ++i)
    if (commanding[i] != commanding[i - 1]) last_moving = i;
  EXPECT_LT(last_moving, static_cast<std::size_t>(a.records)) << "a command moved after the stop";
  EXPECT_EQ(commanding.back(), commanding[commanding.size() - 2]) << "the stop's answer holds";
}

// FRI's external torque exists only over FRI: in process the run is refused before anything
// moves (exit 2), naming the key and the way out.
TEST(E2eFri, EmulationOnFriExternalTorqueIsRefusedWithoutAnFriRobot) {
  const fs::path dir = temp_dir("emulation_fri_in_process");
  const fs::path sc = emulation_scenario("contact_mockup", "", {{"external_torque: sensors", "external_torque: fri"}})(dir, 30999);
  const test::CliRun r = test::run_cli("run " + sc.string() + " --quiet --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("emulation.external_torque: fri takes the robot controller's own external-torque estimate"),
            std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--robot fri"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "emulation_contact_mockup.h5"));
}

// A reactive target needs the wrench at the mock-up's mount, which FRI does not carry: refused
// before any connection is tried (exit 2, not the connect timeout's exit 4).
TEST(E2eFri, ReactiveTargetIsRefusedOverFri) {
  const fs::path dir = temp_dir("emulation_reactive_fri");
  const fs::path sc = emulation_scenario("contact_reactive")(dir, 30998);
  const test::CliRun r = test::run_cli("run " + sc.string() + " --robot fri:127.0.0.1:30997 --quiet --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("testbed.mockup.motion.reactive moves the target by the wrench at the mock-up's mount"),
            std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "emulation_contact_reactive.h5"));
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

// A controller that numbers and orients its axes otherwise than the model file
// (scenarios/fri_joint_map.yaml: axes counted from the flange, joints 2, 4, 6 flipped): the
// test-bed plays the scenario with that map at its wire, the client undoes it. The logged
// (model) trajectory is that of the same scenario without the map, to the loopback tolerance of
// the paper's run above, while the wire carries the axes permuted and flipped: the client's
// first answer echoes the controller's commanded position, the scenario's initial joints.
ScenarioMaker shipped_scenario(const std::string& shipped, bool with_map) {
  return [shipped, with_map](const fs::path& dir, int client_port) {
    const fs::path scenarios = fs::path(SPACEHIL_TEST_DATA_DIR) / ".." / ".." / "scenarios";
    std::string text = slurp(scenarios / (shipped + ".yaml"));
    Edits edits{{"urdf: robots/", "urdf: " + (scenarios / "robots").string() + "/"},
                {"client_port: 30472", "client_port: " + std::to_string(client_port)},
                {"receive_timeout_ms: 100", "receive_timeout_ms: 500"}};
    if (!with_map) {
      edits.push_back({"controller_joint_order: [A7, A6, A5, A4, A3, A2, A1]", ""});
      edits.push_back({"controller_joint_sign: [1, -1, 1, -1, 1, -1, 1]", ""});
    }
    for (const auto& [from, to] : edits) {
      const std::size_t at = text.find(from);
      EXPECT_NE(at, std::string::npos) << from;
      if (at != std::string::npos) text.replace(at, from.size(), to);
    }
    const fs::path p = dir / (shipped + ".yaml");
    std::ofstream(p) << text;
    return p;
  };
}

TEST(E2eFri, SignedPermutationOfTheAxesLeavesTheLoggedTrajectoryAlone) {
  const E2e b = run_e2e_until_timing_allows("joint_map", 1.0, {}, true, shipped_scenario("fri_joint_map", true), true);
  ASSERT_EQ(b.client.exit_code, 0) << b.client.out << b.client.err << b.testbed_output;
  const E2e a = run_e2e_until_timing_allows("joint_map_plain", 1.0, {}, true, shipped_scenario("fri_joint_map", false), true);
  ASSERT_EQ(a.client.exit_code, 0) << a.client.out << a.client.err << a.testbed_output;
  // The wire: the scenario's initial joints (deg, file order), as each controller reads them.
  const double deg = 3.14159265358979323846 / 180.0;
  const std::array<double, 7> theta0{-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79};
  const std::array<double, 7> sign{1, -1, 1, -1, 1, -1, 1};
  ASSERT_FALSE(a.sent.empty());
  ASSERT_FALSE(b.sent.empty());
  for (std::size_t k = 0; k < 7; ++k) {
    const std::size_t j = 6 - k;  // axis A1 reads the file's A7
    EXPECT_NEAR(b.sent[0].q[k], sign[j] * theta0[j] * deg, 1e-9) << "axis A" << k + 1;
    EXPECT_NEAR(a.sent[0].q[k], theta0[k] * deg, 1e-9) << "axis A" << k + 1;
  }
  const io::RunLog la = io::read_run_log(a.log.string()), lb = io::read_run_log(b.log.string());
  ASSERT_TRUE(la.complete);
  ASSERT_TRUE(lb.complete);
  EXPECT_EQ(lb.strings.at("controller_joint_order"), "7,6,5,4,3,2,1");
  EXPECT_EQ(lb.strings.at("controller_joint_sign"), "1,-1,1,-1,1,-1,1");
  EXPECT_EQ(la.strings.at("controller_joint_order"), "1,2,3,4,5,6,7");
  const Eigen::Index rows = std::min(la.array("theta_measured").rows(), lb.array("theta_measured").rows());
  ASSERT_GT(rows, 500);
  const auto max_diff = [&](const char* name) {
    return (la.array(name).topRows(rows) - lb.array(name).topRows(rows)).cwiseAbs().maxCoeff();
  };
  const double travel = (la.array("r_ee_ine").rowwise() - la.array("r_ee_ine").row(0)).rowwise().norm().maxCoeff();
  std::printf("through the controller's signed permutation vs without (1 s over FRI): max |theta| %.4f rad, "
              "|r_ee| %.3f mm, |r_s| %.4f mm; end effector travel %.1f mm\n",
              max_diff("theta_measured"), 1e3 * max_diff("r_ee_ine"), 1e3 * max_diff("r_s_ine"), 1e3 * travel);
  EXPECT_GT(travel, 0.02);  // the arm moves: otherwise agreement would say nothing
  EXPECT_LT(max_diff("theta_measured"), 0.05);
  EXPECT_LT(max_diff("r_ee_ine"), 5e-3);
  EXPECT_LT(max_diff("r_s_ine"), 5e-4);
}

}  // namespace
}  // namespace spacehil
