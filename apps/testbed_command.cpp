#include "testbed_command.hpp"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <memory>
#include <numbers>
#include <sstream>
#include <thread>

#include "model_command.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/util/clock.hpp"
#include "spacehil/fri/fri_controller.hpp"
#include "spacehil/fri/robot_application_console.hpp"
#include "spacehil/mujoco/testbed.hpp"

namespace spacehil::app {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop.store(true); }

constexpr double kDeg = std::numbers::pi / 180.0;

const char* state_name(int s) { return fri::FRISessionState_Name(static_cast<fri::FRISessionState>(s)).c_str(); }
const char* quality_name(int q) {
  return fri::FRIConnectionQuality_Name(static_cast<fri::FRIConnectionQuality>(q)).c_str();
}

std::string ms(double seconds, int precision = 3) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(precision) << seconds * 1e3 << " ms";
  return os.str();
}

// Scenario period [s] -> FRI sendPeriod [ms] (an integer, 1..100: section 4.3 / 9).
int send_period_from(double period, const std::string& source) {
  const double msec = period * 1e3;
  const long rounded = std::lround(msec);
  if (std::abs(msec - static_cast<double>(rounded)) > 1e-6 || rounded < 1 || rounded > 100) {
    std::ostringstream os;
    os << "the scenario's control_period_s (" << period << " s, " << source
       << ") is not a whole number of milliseconds in 1..100, which FRI's sendPeriod must be; "
          "pass --send-period-ms";
    throw UsageError(os.str());
  }
  return static_cast<int>(rounded);
}

fri::OperationMode operation_mode(const std::string& s) {
  if (s == "T1") return fri::TEST_MODE_1;
  if (s == "T2") return fri::TEST_MODE_2;
  if (s == "AUT") return fri::AUTOMATIC_MODE;
  throw UsageError("--operation-mode must be T1, T2 or AUT, not '" + s + "'");
}

}  // namespace

CLI::App* add_testbed_command(CLI::App& app, TestbedCommandOptions& o, std::ostream& out,
                              std::ostream& err) {
  CLI::App* cmd = app.add_subcommand(
      "testbed", "run the MuJoCo virtual test-bed as a KUKA FRI 1.15 robot controller (UDP)");
  cmd->add_option("scenario", o.scenario_path,
                  "scenario YAML (robot, initial joints, test-bed options, period, seed; default: "
                  "embedded paper scenario)");
  cmd->add_option("--port", o.port, "the FRI client's UDP port (default 30200)")->check(CLI::Range(1, 65535));
  cmd->add_option("--client-host", o.client_host, "the FRI client's IPv4 address or name (default 127.0.0.1)");
  cmd->add_option("--local-port", o.local_port,
                  "the controller's own UDP port (default: the client's port; port + 1 for a "
                  "loopback client; 0: any)")
      ->check(CLI::Range(0, 65535));
  cmd->add_option("--send-period-ms", o.send_period_ms,
                  "monitoring message period [ms], 1..100 (default: the scenario's period)")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--receive-multiplier", o.receive_multiplier,
                  "the client answers every N-th message (default 1)")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--duration", o.duration, "run time [s], then IDLE and exit (default: until quit or a signal)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--overlay-after", o.overlay_after,
                  "start a joint-position overlay this many s after the session opened")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--overlay-duration", o.overlay_duration,
                  "the overlay runs this many s in COMMANDING_ACTIVE (default: until stopped)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--overlay-retry", o.overlay_retry,
                "start the overlay again after an abort for connection quality (not after a safety stop)");
  cmd->add_option("--control-port", o.control_port,
                  "UDP port on 127.0.0.1 for commands: start, stop, safety-stop [0|1|2], release, "
                  "quit, status")
      ->check(CLI::Range(1, 65535));
  cmd->add_flag("--stdin", o.stdin_commands, "read the same commands from stdin, one a line");
  cmd->add_option("--seed", o.seed, "seed of the test-bed's noise and the link faults (default: the scenario's)");
  cmd->add_option("--delay-ms", o.delay_ms, "injected link delay, both directions [ms]")->check(CLI::NonNegativeNumber);
  cmd->add_option("--jitter-ms", o.jitter_ms, "plus uniform 0..jitter, both directions [ms]")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--loss", o.loss, "datagram loss probability, both directions")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--to-client-delay-ms", o.to_client_delay_ms, "delay of monitoring messages [ms]")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--to-client-jitter-ms", o.to_client_jitter_ms, "jitter of monitoring messages [ms]")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--to-client-loss", o.to_client_loss, "loss of monitoring messages")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--from-client-delay-ms", o.from_client_delay_ms, "delay of command messages [ms]")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--from-client-jitter-ms", o.from_client_jitter_ms, "jitter of command messages [ms]")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--from-client-loss", o.from_client_loss, "loss of command messages")->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--faults-from-scenario", o.faults_from_scenario,
                "inject the scenario's command delay, jitter and drops on the link (from the "
                "client); run the client without them");
  cmd->add_option("--answer-deadline-ms", o.answer_deadline_ms,
                  "an answer later than this counts against quality (default: one send period)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--quality-window-s", o.quality_window_s,
                  "length of the sliding window the connection quality is judged over [s] (default "
                  "0.2; longer rides out a short stall of a shared machine)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--operation-mode", o.operation_mode, "T1, T2 or AUT (default AUT)");
  cmd->add_option("--max-step-deg", o.max_step_deg,
                  "largest joint step per command [deg] besides the joint speed limits")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--no-ios", o.no_ios,
                "list no FRI IOs (default: those of KUKA's IOAccess example: "
                "FRI.In_Bool_Clock_Enabled, FRI.Out_Analog_Deci_Seconds, FRI.Out_Integer_Seconds)");
  cmd->add_option("--bare-loop-cycles", o.bare_loop_cycles,
                  "cycles of a bare sleep loop measured first, for reference (default 1000, at "
                  "most 1 s)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--quiet", o.quiet, "no status line and no event lines but an aborted overlay's");
  cmd->add_option("--command-mode", o.command_mode,
                  "client command mode the overlay announces: position, torque (joint positions + "
                  "additional joint torques) or wrench (joint positions + a wrench at the flange)")
      ->check(CLI::IsMember({"position", "torque", "wrench"}));
  cmd->add_option("--control-mode", o.control_mode,
                  "the motion's control mode: position, joint-impedance or cartesian-impedance "
                  "(default: what the command mode needs: torque -> joint-impedance, wrench -> "
                  "cartesian-impedance)")
      ->check(CLI::IsMember({"position", "joint-impedance", "cartesian-impedance"}));
  cmd->add_option("--joint-stiffness", o.joint_stiffness,
                  "joint impedance stiffness [N m/rad], one value or 7 (default 1000)")
      ->delimiter(',')
      ->allow_extra_args(false);
  cmd->add_option("--joint-damping", o.joint_damping, "joint impedance damping ratio 0..1 (default 0.7)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--cartesian-stiffness", o.cartesian_stiffness,
                  "Cartesian impedance stiffness in the flange frame: TRANSL,ROT [N/m, N m/rad] or "
                  "x,y,z,rx,ry,rz (default 2000,200)")
      ->delimiter(',')
      ->allow_extra_args(false);
  cmd->add_option("--cartesian-damping", o.cartesian_damping, "Cartesian damping ratio 0..1 (default 0.7)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--nullspace-stiffness", o.nullspace_stiffness,
                  "Cartesian impedance: joint stiffness of the redundant motion [N m/rad] (default 50)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--nullspace-damping", o.nullspace_damping, "its damping ratio 0..1 (default 0.7)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--transformation", o.transformations,
                  "a frame the client must provide (requestedTransformations; repeat, at most 5)")
      ->allow_extra_args(false);
  cmd->add_option("--transformation-log", o.transformation_log,
                  "CSV file of the transformations the client returns (values, time stamps)");
  cmd->add_option("--diagnosis-interval", o.diagnosis_interval_s,
                  "seconds between repeats of a diagnosis line while the quality stays below GOOD (default 5)")
      ->check(CLI::PositiveNumber);
  cmd->callback([&o, &out, &err] { run_testbed_command(o, out, err); });
  return cmd;
}

void run_testbed_command(const TestbedCommandOptions& o, std::ostream& out, std::ostream& err) {
  Scenario sc;
  try {
    sc = o.scenario_path.empty() ? paper_scenario_default() : io::load_scenario_file(o.scenario_path);
  } catch (const io::ScenarioError& e) {
    throw UsageError(e.what());
  }
  if (sc.testbed.kind != TestbedKind::Mujoco)
    throw UsageError("scenario '" + sc.name + "' asks for the " +
                     std::string(sc.testbed.kind == TestbedKind::Ideal ? "ideal" : "?") +
                     " test-bed; spacehil testbed runs the MuJoCo test-bed only (testbed.kind: mujoco)");
  if (o.seed) sc.seed = *o.seed;
  const int period_ms = o.send_period_ms ? *o.send_period_ms : send_period_from(sc.control_period, sc.source);
  if (sc.testbed.physics_step > 1e-3 * period_ms + 1e-12)
    throw UsageError("the MuJoCo step (" + std::to_string(sc.testbed.physics_step) +
                     " s) is longer than the send period (" + std::to_string(period_ms) + " ms)");

  fri::FriControllerOptions fo;
  fo.client_port = o.port;
  fo.client_host = o.client_host;
  fo.local_port = o.local_port ? *o.local_port : -1;
  fo.send_period_ms = period_ms;
  fo.receive_multiplier = o.receive_multiplier;
  fo.operation_mode = operation_mode(o.operation_mode);
  if (o.answer_deadline_ms) fo.quality.answer_deadline = 1e-3 * *o.answer_deadline_ms;
  if (o.quality_window_s) fo.quality.window = *o.quality_window_s;
  if (o.max_step_deg) fo.max_step = *o.max_step_deg * kDeg;
  fri::LinkFault both{1e-3 * o.delay_ms, 1e-3 * o.jitter_ms, o.loss};
  fo.faults.to_client = both;
  fo.faults.from_client = both;
  if (o.faults_from_scenario) {
    // The HIL loop's command faults (scenario faults:) as link faults on the command direction.
    fo.faults.from_client.delay = sc.faults.command_delay_cycles * sc.control_period;
    fo.faults.from_client.jitter = sc.faults.command_delay_jitter_cycles * sc.control_period;
    fo.faults.from_client.loss = sc.faults.drop_probability;
  }
  if (o.to_client_delay_ms) fo.faults.to_client.delay = 1e-3 * *o.to_client_delay_ms;
  if (o.to_client_jitter_ms) fo.faults.to_client.jitter = 1e-3 * *o.to_client_jitter_ms;
  if (o.to_client_loss) fo.faults.to_client.loss = *o.to_client_loss;
  if (o.from_client_delay_ms) fo.faults.from_client.delay = 1e-3 * *o.from_client_delay_ms;
  if (o.from_client_jitter_ms) fo.faults.from_client.jitter = 1e-3 * *o.from_client_jitter_ms;
  if (o.from_client_loss) fo.faults.from_client.loss = *o.from_client_loss;
  fo.faults.seed = sc.seed;
  if (!o.no_ios) fo.ios = fri::example_ios();
  fo.command_mode = o.command_mode == "torque" ? fri::TORQUE : o.command_mode == "wrench" ? fri::WRENCH : fri::POSITION;
  fo.control_mode = o.control_mode.empty()               ? fri::default_control_mode(fo.command_mode)
                    : o.control_mode == "joint-impedance"     ? fri::JOINT_IMPEDANCE_CONTROLMODE
                    : o.control_mode == "cartesian-impedance" ? fri::CARTESIAN_IMPEDANCE_CONTROLMODE
                                                              : fri::POSITION_CONTROLMODE;
  if (!o.joint_stiffness.empty()) {
    if (o.joint_stiffness.size() != 1 && o.joint_stiffness.size() != 7)
      throw UsageError("--joint-stiffness takes one value or 7, not " + std::to_string(o.joint_stiffness.size()));
    fo.impedance.joint_stiffness = VectorJ::Constant(7, o.joint_stiffness[0]);
    for (std::size_t i = 0; i < o.joint_stiffness.size(); ++i)
      fo.impedance.joint_stiffness[static_cast<int>(i)] = o.joint_stiffness[i];
  }
  if (!o.cartesian_stiffness.empty()) {
    if (o.cartesian_stiffness.size() == 2)
      fo.impedance.cartesian_stiffness << o.cartesian_stiffness[0], o.cartesian_stiffness[0], o.cartesian_stiffness[0],
          o.cartesian_stiffness[1], o.cartesian_stiffness[1], o.cartesian_stiffness[1];
    else if (o.cartesian_stiffness.size() == 6)
      for (int i = 0; i < 6; ++i) fo.impedance.cartesian_stiffness[i] = o.cartesian_stiffness[static_cast<std::size_t>(i)];
    else
      throw UsageError("--cartesian-stiffness takes TRANSL,ROT or 6 values, not " +
                       std::to_string(o.cartesian_stiffness.size()));
  }
  if (o.joint_damping) fo.impedance.joint_damping = *o.joint_damping;
  if (o.cartesian_damping) fo.impedance.cartesian_damping = *o.cartesian_damping;
  if (o.nullspace_stiffness) fo.impedance.nullspace_stiffness = *o.nullspace_stiffness;
  if (o.nullspace_damping) fo.impedance.nullspace_damping = *o.nullspace_damping;
  const bool impedance_flags = !o.joint_stiffness.empty() || o.joint_damping || !o.cartesian_stiffness.empty() ||
                               o.cartesian_damping || o.nullspace_stiffness || o.nullspace_damping;
  if (impedance_flags && fo.control_mode == fri::POSITION_CONTROLMODE)
    throw UsageError("impedance parameters need --control-mode joint-impedance or cartesian-impedance "
                     "(or --command-mode torque / wrench); the position controller has none");
  fo.transformations = o.transformations;
  if (!o.transformation_log.empty() && o.transformations.empty())
    throw UsageError("--transformation-log needs at least one --transformation NAME to request");
  if (o.diagnosis_interval_s) fo.diagnosis_interval = *o.diagnosis_interval_s;

  fri::RobotApplicationOptions ao;
  if (o.overlay_after) ao.overlay_after = *o.overlay_after;
  if (o.overlay_duration) ao.overlay_duration = *o.overlay_duration;
  ao.retry_after_abort = o.overlay_retry;

  std::unique_ptr<MujocoTestbed> robot;
  std::unique_ptr<fri::FriController> controller;
  try {
    robot = std::make_unique<MujocoTestbed>(sc.testbed.robot.arm.n > 0 ? sc.testbed.robot.arm : sc.system.arm, sc.theta_initial, sc.testbed, sc.seed);
    controller = std::make_unique<fri::FriController>(*robot, fo, ao);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());  // the port is in use or cannot be bound
  }
  std::ofstream transformation_csv;
  if (!o.transformation_log.empty()) {
    transformation_csv.open(o.transformation_log);
    if (!transformation_csv)
      throw UsageError("cannot write the transformation log '" + o.transformation_log + "'");
    // As on the wire: 3x4 row-major, translation (m03, m13, m23) in mm; t: arrival since the
    // session opened; the client's time stamp (normally the monitoring sample it answers).
    transformation_csv << "t_s,reflected_sequence,client_sequence,name,m00,m01,m02,m03_mm,m10,m11,m12,m13_mm,"
                          "m20,m21,m22,m23_mm,stamp_sec,stamp_nanosec\n";
  }
  auto drain_transformations = [&] {
    fri::FriTransformationRecord r;
    while (controller->next_transformation(r)) {
      if (!transformation_csv.is_open()) continue;
      char line[512];
      int len = std::snprintf(line, sizeof line, "%.6f,%u,%u,%s", r.t, r.reflected, r.client_sequence,
                              fo.transformations[static_cast<std::size_t>(r.index)].c_str());
      for (double v : r.matrix) len += std::snprintf(line + len, sizeof line - static_cast<std::size_t>(len), ",%.17g", v);
      if (r.has_timestamp)
        std::snprintf(line + len, sizeof line - static_cast<std::size_t>(len), ",%u,%u\n", r.sec, r.nanosec);
      else
        std::snprintf(line + len, sizeof line - static_cast<std::size_t>(len), ",,\n");
      transformation_csv << line;
    }
  };
  int control_fd = -1;
  try {
    if (o.control_port) control_fd = fri::open_control_socket(*o.control_port);
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }

  const bool tty = !o.quiet && isatty(STDERR_FILENO);
  err << "spacehil testbed: FRI 1.15 controller on UDP port " << controller->local_port()
      << " -> client " << fri::to_string(controller->client_address()) << ", send period "
      << period_ms << " ms, receive multiplier " << o.receive_multiplier << "; MuJoCo "
      << sc.system.arm.name << " (scenario " << sc.name << ", seed " << sc.seed << ")";
  if (o.control_port) err << "; commands on 127.0.0.1:" << *o.control_port;
  err << "; client command mode " << fri::ClientCommandMode_Name(fo.command_mode) << ", "
      << to_string(robot->servo_law()) << " control";
  if (!fo.transformations.empty()) {
    err << "; requests transformations";
    for (const auto& t : fo.transformations) err << " " << t;
  }
  err << std::endl;

  // Companion thread: events, status line, commands. The loop itself does no I/O but UDP.
  std::atomic<bool> quit{false}, done{false};
  auto drain_events = [&] {
    fri::FriEvent e;
    // An aborted overlay is printed even when quiet: it is why a client's run ended.
    while (controller->next_event(e))
      if (!o.quiet || e.type == fri::FriEventType::OverlayAborted)
        err << (tty ? "\r\033[K" : "") << "testbed: " << fri::describe(e) << "\n";
  };
  std::thread companion([&] {
    std::string stdin_line;
    bool stdin_open = o.stdin_commands;
    double last_status = 0.0;
    while (!done.load()) {
      pollfd fds[2];
      int nfds = 0;
      if (control_fd >= 0) fds[nfds++] = {control_fd, POLLIN, 0};
      if (stdin_open) fds[nfds++] = {STDIN_FILENO, POLLIN, 0};
      ::poll(fds, static_cast<nfds_t>(nfds), 50);
      for (int i = 0; i < nfds; ++i) {
        if (!(fds[i].revents & (POLLIN | POLLHUP))) continue;
        if (fds[i].fd == control_fd) {
          char buf[256];
          sockaddr_in from{};
          socklen_t len = sizeof from;
          const ssize_t n = ::recvfrom(control_fd, buf, sizeof buf - 1, 0, reinterpret_cast<sockaddr*>(&from), &len);
          if (n <= 0) continue;
          const std::string reply = fri::apply_application_command(std::string(buf, static_cast<std::size_t>(n)), *controller, quit) + "\n";
          ::sendto(control_fd, reply.data(), reply.size(), 0, reinterpret_cast<sockaddr*>(&from), len);
        } else {
          char buf[256];
          const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
          if (n <= 0) {
            stdin_open = false;  // EOF: no more commands (the session goes on)
            continue;
          }
          stdin_line.append(buf, static_cast<std::size_t>(n));
          for (std::size_t pos; (pos = stdin_line.find('\n')) != std::string::npos;) {
            const std::string reply = fri::apply_application_command(stdin_line.substr(0, pos), *controller, quit);
            stdin_line.erase(0, pos + 1);
            if (!reply.empty() && !o.quiet) err << (tty ? "\r\033[K" : "") << "testbed: " << reply << "\n";
          }
        }
      }
      if (quit.load()) g_stop.store(true);
      drain_events();
      drain_transformations();
      const double now = spacehil::monotonic_seconds();
      if (tty && now - last_status >= 0.25) {
        last_status = now;
        const fri::FriCounters& k = controller->counters();
        char line[240];
        std::snprintf(line, sizeof line,
                      "\r\033[K%-17s %-9s seq %-8u answers %5.1f %% on time, latency %.3f ms, "
                      "clamped %llu, foreign %llu, invalid %llu",
                      state_name(k.state.load()), quality_name(k.quality.load()), k.sequence.load(),
                      100.0 * k.on_time_fraction.load(), 1e3 * k.mean_latency.load(),
                      static_cast<unsigned long long>(k.commands_clamped.load()),
                      static_cast<unsigned long long>(k.foreign.load()),
                      static_cast<unsigned long long>(k.invalid.load()));
        err << line << std::flush;
      }
    }
    drain_events();
    drain_transformations();
    if (tty) err << "\r\033[K" << std::flush;
  });

  g_stop.store(false);
  struct sigaction sa{};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int{}, old_term{};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);

  fri::FriRunOptions ro;
  ro.duration = o.duration ? *o.duration : 0.0;
  ro.bare_loop_cycles = std::min(o.bare_loop_cycles, 1000 / period_ms);
  const fri::FriRunSummary s = fri::run_fri_controller(*controller, ro, g_stop);

  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  done.store(true);
  companion.join();
  if (control_fd >= 0) ::close(control_fd);

  const fri::FriCounters& k = controller->counters();
  std::string states;
  for (int st = 0; st <= 4; ++st)
    if (k.state_mask.load() & (1u << st)) states += std::string(states.empty() ? "" : ", ") + state_name(st);
  const LogHistogram& lat = controller->latency_histogram();
  const double answers = static_cast<double>(k.answers.load());
  out << std::fixed << std::setprecision(1)
      << "testbed           MuJoCo " << sc.system.arm.name << ", scenario " << sc.name << " ("
      << sc.source << "), seed " << sc.seed << "\n"
      << "session           states " << states << "; overlays " << k.overlays_started.load()
      << " started, " << k.overlays_ended.load() << " ended, " << k.overlays_aborted.load() << " aborted\n"
      << "monitoring        " << k.sent.load() << " messages sent (" << k.send_errors.load()
      << " send errors, " << k.lost_to_client.load() << " lost by injection)\n"
      << "answers           " << k.answers.load() << " ("
      << (answers > 0 ? 100.0 * static_cast<double>(k.on_time.load()) / answers : 0.0)
      << " % on time, " << k.answers.load() - std::min(k.answers.load(), k.on_time.load()) << " late, "
      << k.lost_from_client.load() << " lost by injection, " << k.stale.load()
      << " reflecting unknown messages)\n"
      << "answer latency    p50 " << ms(lat.percentile(0.5)) << ", p99 " << ms(lat.percentile(0.99))
      << ", max " << ms(lat.max()) << " (deadline " << ms(controller->quality_monitor().deadline(), 1)
      << ")\n"
      << "commands          " << k.commands_applied.load() << " applied, " << k.commands_clamped.load()
      << " clamped to limits, " << k.commands_ignored.load() << " ignored outside COMMANDING_ACTIVE, "
      << k.commands_without_position.load() << " without positions\n"
      << "dropped datagrams " << k.foreign.load() << " foreign, " << k.invalid.load() << " invalid\n"
      << "command mode      " << fri::ClientCommandMode_Name(fo.command_mode) << " under "
      << to_string(robot->servo_law()) << " control; " << k.torques_clamped.load()
      << " torque commands clamped to the data-sheet limits, " << k.mode_refused.load()
      << " commands refused for the mode\n"
      << "diagnosis         " << k.diagnoses.load() << " lines; " << k.unreachable.load()
      << " datagrams refused at the client's address (ICMP)\n"
      << "IO writes         " << k.io_writes.load() << " applied, " << k.io_writes_rejected.load()
      << " rejected (" << fo.ios.size() << " IOs listed)\n"
      << "loop              " << s.cycles << " cycles in " << std::setprecision(2) << s.wall_time
      << " s, mean period " << ms(s.period_mean, 4) << "; wake-up lateness p50 " << ms(s.lateness_p50)
      << ", p99 " << ms(s.lateness_p99) << ", max " << ms(s.lateness_max) << "; deadline misses "
      << s.deadline_misses << (s.realtime_scheduling ? " (SCHED_FIFO)" : " (normal priority: " + s.scheduling_note + ")")
      << "\n"
      << "cycle work        p50 " << ms(s.cycle_p50) << ", p99 " << ms(s.cycle_p99) << ", max "
      << ms(s.cycle_max) << " (receive, session, encode, send, MuJoCo to the next period)\n";
  for (std::size_t i = 0; i < fo.transformations.size(); ++i) {
    const fri::FriTransformationRecord& r = controller->latest_transformation(i);
    out << "transformation    " << fo.transformations[i] << ": " << controller->transformation_count(i)
        << " received";
    if (controller->transformation_count(i) > 0)
      out << std::setprecision(3) << ", latest translation " << r.matrix[3] << ", " << r.matrix[7] << ", "
          << r.matrix[11] << " mm at t = " << r.t << " s";
    out << "\n";
  }
  if (!fo.transformations.empty())
    out << "                  " << k.transformations_rejected.load() << " rejected, " << k.transformations_unlogged.load()
        << " not logged (queue full)" << (o.transformation_log.empty() ? "" : "; log " + o.transformation_log) << "\n";
  if (ro.bare_loop_cycles > 0)
    out << "bare sleep loop   p50 " << ms(s.bare_p50) << ", p99 " << ms(s.bare_p99) << ", max "
        << ms(s.bare_max) << " (" << ro.bare_loop_cycles << " cycles at the same period, before the session)\n";
}

}  // namespace spacehil::app
