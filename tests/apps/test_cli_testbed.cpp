// `spacehil testbed` through the built binary, against the SDK-like fake client
// (tests/support/fake_fri_client.hpp): a whole session with the overlay flags, commands on the
// control socket and stdin, shutdown by signal (IDLE announced, exit 0), clear errors for a port
// in use and bad flags.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "spacehil/fri/fri_link.hpp"
#include "support/cli.hpp"
#include "support/fake_fri_client.hpp"

namespace fs = std::filesystem;
using spacehil::test::FakeFriClient;
using spacehil::test::MonitoringRecord;

namespace {

// Per process: tests of other checkouts on this machine may run at the same time.
fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("spacehil_cli_testbed_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// `spacehil testbed ...` as a child process: stdin from a pipe, stdout and stderr to files.
struct Child {
  pid_t pid = -1;
  int stdin_fd = -1;
  std::string out_path, err_path;

  explicit Child(const std::vector<std::string>& args) {
    const std::string base = testing::TempDir() + "spacehil_testbed_" + std::to_string(::getpid()) +
                             "_" + std::to_string(reinterpret_cast<std::uintptr_t>(this));
    out_path = base + ".out";
    err_path = base + ".err";
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe");
    std::vector<std::string> all{SPACEHIL_CLI, "testbed"};
    all.insert(all.end(), args.begin(), args.end());
    pid = ::fork();
    if (pid == 0) {
      ::dup2(fds[0], STDIN_FILENO);
      const int o = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int e = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(o, STDOUT_FILENO);
      ::dup2(e, STDERR_FILENO);
      std::vector<char*> argv;
      for (auto& a : all) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(fds[0]);
    stdin_fd = fds[1];
  }
  void write_stdin(const std::string& s) { (void)!::write(stdin_fd, s.data(), s.size()); }
  // Exit code, or -1 on a timeout (the child is then killed).
  int wait(double timeout) {
    const double end = spacehil::test::mono_seconds() + timeout;
    int status = 0;
    while (spacehil::test::mono_seconds() < end) {
      if (::waitpid(pid, &status, WNOHANG) == pid) {
        pid = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return -1;
  }
  ~Child() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
    if (stdin_fd >= 0) ::close(stdin_fd);
    std::remove(out_path.c_str());
    std::remove(err_path.c_str());
  }
};

std::vector<int> state_path(const std::vector<MonitoringRecord>& r) {
  std::vector<int> p;
  for (const auto& m : r)
    if (p.empty() || p.back() != m.state) p.push_back(m.state);
  return p;
}

void send_control(int port, const std::string& command) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  const sockaddr_in to = spacehil::fri::resolve_ipv4("127.0.0.1", port);
  ::sendto(fd, command.data(), command.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  ::close(fd);
}

}  // namespace

TEST(CliTestbed, SessionWithOverlayFlagsEndsInIdleAndExitsZero) {
  FakeFriClient client;  // a free port
  client.set_overlay([](double t, double* off) { off[3] = 0.03 * std::sin(6.0 * t); });
  client.start();
  const spacehil::test::CliRun r = spacehil::test::run_cli(
      "testbed --port " + std::to_string(client.port()) +
      " --duration 1.2 --overlay-after 0.2 --overlay-duration 0.5 --bare-loop-cycles 0");
  client.stop();
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  std::printf("%s%s", r.err.c_str(), r.out.c_str());
  EXPECT_EQ(client.fatal(), "");
  EXPECT_EQ(client.missing(), "");
  EXPECT_TRUE(client.exited());
  const std::vector<int> path = state_path(client.monitoring());
  // MW -> MR -> CW -> CA -> MR (or MW) -> IDLE (sheet section 7).
  ASSERT_GE(path.size(), 6u) << r.err;
  EXPECT_EQ(path.front(), 1);
  EXPECT_EQ(path.back(), 0);
  const auto ca = std::find(path.begin(), path.end(), 4);
  ASSERT_NE(ca, path.end());
  EXPECT_EQ(*(ca - 1), 3);
  EXPECT_TRUE(*(ca + 1) == 2 || *(ca + 1) == 1);
  EXPECT_NE(r.out.find("overlays 1 started, 1 ended, 0 aborted"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("states IDLE, MONITORING_WAIT, MONITORING_READY, COMMANDING_WAIT, COMMANDING_ACTIVE"),
            std::string::npos) << r.out;
  EXPECT_NE(r.err.find("UDP port " + std::to_string(client.port() + 1) + " -> client 127.0.0.1:" +
                       std::to_string(client.port())), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("overlay running"), std::string::npos) << r.err;
}

TEST(CliTestbed, ControlPortCommandsAndSigtermShutdown) {
  FakeFriClient client;  // a free port
  client.start();
  const int control = spacehil::test::free_udp_port();
  Child child({"--port", std::to_string(client.port()), "--control-port", std::to_string(control),
               "--bare-loop-cycles", "0", "--send-period-ms", "2"});
  ASSERT_TRUE(client.wait_for_state(2, 3.0)) << slurp(child.err_path);
  send_control(control, "start");
  ASSERT_TRUE(client.wait_for_state(4, 1.0)) << slurp(child.err_path);
  send_control(control, "safety-stop 2");
  ASSERT_TRUE(client.wait_for([](const MonitoringRecord& m) { return m.safety == 3 && m.state != 4; }, 1.0));
  EXPECT_EQ(client.monitoring().back().drive, 2) << "STOP 2 keeps the drives on";
  send_control(control, "bogus");
  ::kill(child.pid, SIGTERM);
  EXPECT_EQ(child.wait(3.0), 0) << slurp(child.err_path);
  client.stop();
  EXPECT_TRUE(client.exited()) << "IDLE was announced before the exit";
  EXPECT_EQ(client.monitoring().back().state, 0);
  EXPECT_EQ(client.monitoring().back().send_period, 2u);
  const std::string err = slurp(child.err_path), out = slurp(child.out_path);
  EXPECT_NE(err.find("overlay ABORTED: safety stop"), std::string::npos) << err;
  EXPECT_NE(out.find("1 aborted"), std::string::npos) << out;
}

TEST(CliTestbed, StdinCommands) {
  FakeFriClient client;  // a free port
  client.start();
  Child child({"--port", std::to_string(client.port()), "--stdin", "--bare-loop-cycles", "0"});
  ASSERT_TRUE(client.wait_for_state(2, 3.0)) << slurp(child.err_path);
  child.write_stdin("start\n");
  ASSERT_TRUE(client.wait_for_state(4, 1.0)) << slurp(child.err_path);
  child.write_stdin("stop\nquit\n");
  EXPECT_EQ(child.wait(3.0), 0) << slurp(child.err_path);
  client.stop();
  const std::vector<int> path = state_path(client.monitoring());
  ASSERT_GE(path.size(), 3u);
  EXPECT_EQ(path.back(), 0);
  EXPECT_TRUE(path[path.size() - 2] == 2 || path[path.size() - 2] == 1) << "overlay stopped before quit";
  EXPECT_NE(slurp(child.out_path).find("1 ended"), std::string::npos);
}

TEST(CliTestbed, PortInUseAndBadFlagsAreNamed) {
  {
    spacehil::fri::UdpSocket taken(0);
    const auto r = spacehil::test::run_cli("testbed --port 30200 --local-port " + std::to_string(taken.port()) +
                                           " --duration 1");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("UDP port " + std::to_string(taken.port()) + " is already in use"), std::string::npos)
        << r.err;
  }
  auto expect_usage = [](const std::string& args, const std::string& needle) {
    const auto r = spacehil::test::run_cli("testbed " + args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_NE(r.err.find(needle), std::string::npos) << args << ": " << r.err;
  };
  expect_usage("--send-period-ms 0", "--send-period-ms");
  expect_usage("--send-period-ms 101", "--send-period-ms");
  expect_usage("--loss 1.5", "--loss");
  expect_usage("--operation-mode X1", "--operation-mode must be T1, T2 or AUT");
  expect_usage("--client-host no-such-host.invalid", "no-such-host.invalid");
  const fs::path dir = temp_dir();
  std::ofstream(dir / "odd_period.yaml") << "name: odd\ncontrol_period_s: 0.0025\n";
  expect_usage((dir / "odd_period.yaml").string(), "not a whole number of milliseconds");
  std::ofstream(dir / "ideal.yaml") << "name: ideal\ntestbed:\n  kind: ideal\n";
  expect_usage((dir / "ideal.yaml").string(), "MuJoCo test-bed only");
  // What the test-bed cannot emulate, refused before anything runs (issue 12).
  expect_usage("--command-mode torque --control-mode position", "TORQUE needs joint impedance control");
  expect_usage("--command-mode wrench --control-mode joint-impedance", "WRENCH needs Cartesian impedance control");
  expect_usage("--command-mode torque --send-period-ms 10", "at least every 5 ms");
  expect_usage("--command-mode torque --joint-stiffness 1,2,3", "--joint-stiffness takes one value or 7");
  expect_usage("--command-mode torque --joint-damping 1.5", "--joint-damping");
  expect_usage("--joint-stiffness 500", "impedance parameters need --control-mode");
  expect_usage("--transformation-log x.csv", "needs at least one --transformation");
  expect_usage("--transformation a --transformation a", "requested twice");
}

TEST(CliTestbed, NoClientIsDiagnosedOnStderrOnceAndThenPeriodically) {
  const int port = spacehil::test::free_udp_port();
  const auto r = spacehil::test::run_cli("testbed --port " + std::to_string(port) +
                                         " --duration 1.6 --diagnosis-interval 0.4 --bare-loop-cycles 0");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::size_t lines = 0;
  for (std::size_t at = 0; (at = r.err.find("no datagram from the client since the session opened", at)) != std::string::npos; ++at)
    ++lines;
  EXPECT_GE(lines, 2u) << r.err;
  EXPECT_LE(lines, 4u) << r.err;
  EXPECT_NE(r.err.find("testbed: [") , std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nothing accepts our datagrams at 127.0.0.1:" + std::to_string(port)), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("diagnosis         "), std::string::npos) << r.out;
}

TEST(CliTestbed, ScenarioCommandFaultsOnTheLink) {
  // The HIL scenario's command delay (3 cycles of 1 ms) as link delay from the client: every
  // answer is 3 ms late for a 1 ms deadline, so the session never becomes ready.
  const fs::path dir = temp_dir();
  std::ofstream(dir / "delayed.yaml") << "name: delayed\nfaults:\n  command_delay_cycles: 3\n";
  FakeFriClient client;  // a free port
  client.start();
  const auto r = spacehil::test::run_cli("testbed " + (dir / "delayed.yaml").string() + " --port " +
                                         std::to_string(client.port()) +
                                         " --faults-from-scenario --duration 0.5 --bare-loop-cycles 0 --quiet");
  client.stop();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("states IDLE, MONITORING_WAIT;"), std::string::npos) << r.out;
  const auto p = r.out.find("answer latency    p50 ");
  ASSERT_NE(p, std::string::npos) << r.out;
  const double p50_ms = std::stod(r.out.substr(p + 22));
  EXPECT_GT(p50_ms, 3.0);
  EXPECT_LT(p50_ms, 3.5);
}
