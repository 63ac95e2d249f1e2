#include "run_command.hpp"

#include <unistd.h>

#include <atomic>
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
#include "spacehil/robot/make_robot.hpp"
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

  std::unique_ptr<SimulatedRobot> robot =
      make_simulated_robot(sc.system.arm, sc.theta_initial, sc.testbed, sc.seed);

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
  const bool log_ok = log.close(summary);

  out << "scenario          " << sc.name << " (" << sc.source << "), test-bed " << robot->name()
      << ", seed " << sc.seed << "\n"
      << "status            " << to_string(s.status) << (s.message.empty() ? "" : ": " + s.message) << "\n"
      << std::fixed << std::setprecision(2)
      << "simulated         " << s.simulated_time << " s in " << s.wall_time << " s wall, "
      << s.cycles << " cycles\n"
      << "final error       " << s.final_position_error * 1e3 << " mm, "
      << s.final_orientation_error * kDeg << " deg\n"
      << "satellite drift   " << s.satellite_drift * 1e3 << " mm, " << s.satellite_rotation * kDeg << " deg\n"
      << "loop compute      p50 " << us(s.compute_p50) << ", p99 " << us(s.compute_p99) << ", max "
      << us(s.compute_max) << "\n";
  if (opts.realtime)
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
  if (s.status != RunStatus::Completed)
    throw RunFailure(std::string(to_string(s.status)) + ": " + s.message + "; log closed: " + log_path, 3);
  return log_path;
}

}  // namespace spacehil::app
