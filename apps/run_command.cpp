#include "run_command.hpp"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <chrono>
#include <csignal>
#include <thread>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <numbers>
#include <sstream>

#include "model_command.hpp"
#include "spacehil/io/run_log.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/fri/fri_robot.hpp"
#include "spacehil/experiment/make_robot.hpp"
#include "spacehil/runtime/hil_loop.hpp"

namespace spacehil::app {
namespace {

volatile bool g_interrupted = false;
extern "C" void on_sigint(int) { g_interrupted = true; }

constexpr double kDeg = 180.0 / std::numbers::pi;

std::string us(double seconds) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(1) << seconds * 1e6 << " us";
  return os.str();
}

// One line on an FRI session for the summary.
std::string fri_session_text(const FriStats& st) {
  const auto quality = [](int q) { return fri::FRIConnectionQuality_Name(q); };
  std::ostringstream os;
  os << "states";
  if (st.transition_count == 0) os << " none";
  for (int i = 0; i < st.transition_count; ++i)
    os << (i == 0 ? " " : " -> ") << fri::FRISessionState_Name(st.transitions[static_cast<std::size_t>(i)][1]);
  os << "; " << st.monitoring_received << " monitoring messages, " << st.commands_sent
     << " commands sent; dropped " << st.foreign_dropped << " foreign, " << st.invalid_dropped
     << " invalid, " << st.stale_skipped << " stale; " << st.answers_without_write
     << " answers without a command, " << st.send_errors << " send errors; quality while commanding";
  for (int q = 3; q >= 0; --q)
    if (st.commanding_quality[static_cast<std::size_t>(q)] > 0)
      os << " " << quality(q) << " " << st.commanding_quality[static_cast<std::size_t>(q)];
  os << ", last " << quality(st.quality) << "; clamped: velocity " << st.velocity_clamped
     << ", position " << st.position_clamped;
  return os.str();
}

}  // namespace

CLI::App* add_run_command(CLI::App& app, RunCommandOptions& opts, std::ostream& out,
                          std::ostream& err) {
  CLI::App* cmd = app.add_subcommand(
      "run", "run the HIL experiment (default: the paper's scenario on the virtual test-bed)");
  cmd->add_option("scenario", opts.scenario_path, "scenario YAML file (default: embedded paper scenario)");
  cmd->add_option("--out", opts.out_dir, "output directory (default: the scenario's output.directory)");
  cmd->add_flag("--realtime", opts.realtime, "pace the loop by the wall clock (SCHED_FIFO when permitted)");
  cmd->add_option("--seed", opts.seed, "seed of noise and fault injection (default: the scenario's)");
  cmd->add_option("--duration", opts.duration, "experiment duration [s] (default: the scenario's)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--quiet", opts.quiet, "no progress bar");
  cmd->add_option("--robot", opts.robot,
                  "the robot: 'testbed' (default: the scenario's simulated test-bed) or "
                  "fri[:HOST[:PORT]] (a KUKA controller over FRI; scenario keys fri.*)");
  cmd->callback([&opts, &out, &err] { run_run_command(opts, out, err); });
  return cmd;
}

std::string run_run_command(const RunCommandOptions& opts, std::ostream& out, std::ostream& err) {
  Scenario sc;
  try {
    sc = opts.scenario_path.empty() ? paper_scenario_default() : io::load_scenario_file(opts.scenario_path);
  } catch (const io::ScenarioError& e) {
    throw UsageError(e.what());
  }
  if (opts.seed) sc.seed = *opts.seed;
  if (opts.duration) sc.duration = *opts.duration;
  if (!opts.out_dir.empty()) sc.output.directory = opts.out_dir;

  std::error_code ec;
  std::filesystem::create_directories(sc.output.directory, ec);
  if (ec) throw UsageError("cannot create output directory '" + sc.output.directory + "': " + ec.message());
  const std::string log_path = (std::filesystem::path(sc.output.directory) / (sc.name + ".h5")).string();

  // The robot: the simulated test-bed, or a controller over FRI whose messages pace the loop.
  const bool over_fri = !opts.robot.empty() && opts.robot != "testbed";
  std::unique_ptr<RobotInterface> robot;
  FriRobot* fri = nullptr;
  if (over_fri) {
    FriEndpoint endpoint;
    try {
      endpoint = parse_fri_robot_spec(opts.robot);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--robot: ") + e.what());
    }
    if (std::abs(sc.control_period - sc.fri.answer_period()) > 1e-12) {
      std::ostringstream os;
      os << sc.source << ": control_period_s (" << sc.control_period
         << " s) must equal fri.send_period_ms x fri.receive_multiplier (" << sc.fri.send_period_ms
         << " ms x " << sc.fri.receive_multiplier << ") with --robot fri: the robot's messages pace the loop";
      throw UsageError(os.str());
    }
    try {
      auto r = std::make_unique<FriRobot>(sc.system.arm, sc.fri, endpoint);
      fri = r.get();
      fri->set_interrupt(&g_interrupted);
      robot = std::move(r);
    } catch (const std::runtime_error& e) {
      throw UsageError(e.what());
    }
  } else {
    robot = make_simulated_robot(sc.system.arm, sc.theta_initial, sc.testbed, sc.seed);
  }

  io::RunLogAttributes attrs;
  attrs.scenario_name = sc.name;
  attrs.scenario_yaml = io::scenario_to_yaml(sc);
  attrs.strings["robot"] = sc.robot;
  attrs.strings["testbed"] = robot->name();
  attrs.strings["scenario_source"] = sc.source;
  attrs.numbers["control_period"] = sc.control_period;
  attrs.numbers["duration"] = sc.duration;
  attrs.numbers["seed"] = static_cast<double>(sc.seed);
  attrs.numbers["realtime"] = opts.realtime ? 1.0 : 0.0;
  attrs.strings["robot_link"] = over_fri ? opts.robot : "simulated";
  if (over_fri) {
    attrs.numbers["fri_send_period_ms"] = sc.fri.send_period_ms;
    attrs.numbers["fri_receive_multiplier"] = sc.fri.receive_multiplier;
    attrs.numbers["fri_client_port"] = fri->local_port();
  }
  io::RunLogWriter log(log_path, sc.system.arm.n, attrs);
  if (!log.healthy()) throw UsageError("cannot write the log '" + log_path + "': " + log.error());

  LoopOptions lo;
  lo.realtime = opts.realtime;
  lo.interrupt = &g_interrupted;
  lo.log = [&log](const LogRecord& r) { return log.push(r); };
  // Progress bar on a terminal, drawn by its own thread: the loop only stores a fraction.
  const bool tty = !opts.quiet && isatty(STDERR_FILENO);
  std::atomic<double> progress{0.0};
  std::atomic<bool> done{false};
  std::thread bar;
  if (tty) {
    lo.progress = &progress;
    bar = std::thread([&] {
      auto draw = [&](double f) {
        const int width = 40, filled = static_cast<int>(f * width);
        err << "\r[" << std::string(static_cast<std::size_t>(filled), '#')
            << std::string(static_cast<std::size_t>(width - filled), ' ') << "] " << std::setw(3)
            << static_cast<int>(f * 100) << " %" << std::flush;
      };
      while (!done.load()) {
        draw(progress.load(std::memory_order_relaxed));
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      draw(progress.load());
      err << "\n";
    });
  }
  g_interrupted = false;
  auto* previous = std::signal(SIGINT, on_sigint);
  HilLoop loop(sc, *robot, lo);
  const RunSummary s = loop.run();
  std::signal(SIGINT, previous);
  done.store(true);
  if (bar.joinable()) bar.join();

  std::map<std::string, double> summary{
      {"final_position_error", s.final_position_error},
      {"final_orientation_error", s.final_orientation_error},
      {"satellite_drift", s.satellite_drift},
      {"satellite_rotation", s.satellite_rotation},
      {"compute_p50", s.compute_p50},
      {"compute_p99", s.compute_p99},
      {"compute_max", s.compute_max},
      {"lateness_p99", s.lateness_p99},
      {"bare_lateness_p99", s.bare_lateness_p99},
      {"deadline_misses", static_cast<double>(s.deadline_misses)},
      {"cycles", static_cast<double>(s.cycles)},
      {"status", static_cast<double>(static_cast<int>(s.status))},
  };
  if (fri != nullptr) {
    const FriStats& st = fri->stats();
    summary["fri_monitoring_received"] = static_cast<double>(st.monitoring_received);
    summary["fri_commands_sent"] = static_cast<double>(st.commands_sent);
    summary["fri_foreign_dropped"] = static_cast<double>(st.foreign_dropped);
    summary["fri_invalid_dropped"] = static_cast<double>(st.invalid_dropped);
    summary["fri_stale_skipped"] = static_cast<double>(st.stale_skipped);
    summary["fri_answers_without_write"] = static_cast<double>(st.answers_without_write);
    summary["fri_send_errors"] = static_cast<double>(st.send_errors);
    summary["fri_states_visited"] = static_cast<double>(st.states_visited);
    summary["fri_velocity_clamped"] = static_cast<double>(st.velocity_clamped);
    summary["fri_position_clamped"] = static_cast<double>(st.position_clamped);
    static const char* q_names[] = {"poor", "fair", "good", "excellent"};
    for (std::size_t q = 0; q < 4; ++q)
      summary[std::string("fri_commanding_quality_") + q_names[q]] = static_cast<double>(st.commanding_quality[q]);
  }
  const bool log_ok = log.close(summary);

  out << "scenario          " << sc.name << " (" << sc.source << ")" << (over_fri ? ", robot " : ", test-bed ")
      << robot->name()
      << ", seed " << sc.seed << "\n"
      << "status            " << to_string(s.status) << (s.message.empty() ? "" : ": " + s.message) << "\n"
      << std::fixed << std::setprecision(2)
      << (over_fri ? "experiment        " : "simulated         ") << s.simulated_time << " s in "
      << s.wall_time << " s wall, " << s.cycles << " cycles\n"
      << "final error       " << s.final_position_error * 1e3 << " mm, "
      << s.final_orientation_error * kDeg << " deg\n"
      << "satellite drift   " << s.satellite_drift * 1e3 << " mm, " << s.satellite_rotation * kDeg << " deg\n"
      << "loop compute      p50 " << us(s.compute_p50) << ", p99 " << us(s.compute_p99) << ", max "
      << us(s.compute_max) << "\n";
  if (fri != nullptr) out << "FRI session       " << fri_session_text(fri->stats()) << "\n";
  if (opts.realtime && fri != nullptr)
    out << "scheduling        " << (s.realtime_scheduling ? "SCHED_FIFO" : "normal priority")
        << "; the robot's messages pace the loop\n";
  if (opts.realtime && fri == nullptr)
    out << "wake-up lateness  p50 " << us(s.lateness_p50) << ", p99 " << us(s.lateness_p99)
        << ", max " << us(s.lateness_max) << "; deadline misses " << s.deadline_misses
        << (s.realtime_scheduling ? " (SCHED_FIFO)" : " (normal priority)") << "\n"
        << "bare sleep loop   p50 " << us(s.bare_lateness_p50) << ", p99 " << us(s.bare_lateness_p99)
        << ", max " << us(s.bare_lateness_max) << " (same period, just before the run)\n";
  if (s.long_iterations + s.dropped_commands + s.delayed_commands > 0)
    out << "injected faults   " << s.long_iterations << " long iterations, " << s.dropped_commands
        << " dropped and " << s.delayed_commands << " delayed commands\n";
  out << "velocity-limited  " << s.velocity_limited_cycles << " cycles\n"
      << "log               " << log_path << " (" << log.written() << " records"
      << (log.dropped() ? ", " + std::to_string(log.dropped()) + " dropped" : std::string()) << ")\n";
  if (!log_ok) err << "spacehil: warning: the log had an error: " << log.error() << "\n";

  if (s.status == RunStatus::Interrupted) throw RunFailure("interrupted; log closed: " + log_path, 130);
  if (s.status == RunStatus::RobotLost)
    throw RunFailure(std::string(to_string(s.status)) + ": " + s.message + "; log closed: " + log_path,
                     kExitRobotLost);
  if (s.status != RunStatus::Completed)
    throw RunFailure(std::string(to_string(s.status)) + ": " + s.message + "; log closed: " + log_path, 3);
  return log_path;
}

}  // namespace spacehil::app
