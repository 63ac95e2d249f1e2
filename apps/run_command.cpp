#include "run_command.hpp"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <chrono>
#include <csignal>
#include <thread>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "model_command.hpp"
#include "spacehil/experiment/run_experiment.hpp"
#include "spacehil/io/scenario_yaml.hpp"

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

// A progress bar on stderr, redrawn by its own thread every 100 ms; none for a null fraction.
class ProgressBar {
 public:
  ProgressBar(const std::atomic<double>* fraction, std::ostream& err) : fraction_(fraction), err_(err) {
    if (fraction_ == nullptr) return;
    // Drawn from the first cycle on: a run that fails to start leaves no empty bar behind.
    thread_ = std::thread([this] {
      bool drawn = false;
      while (!done_.load()) {
        const double f = fraction_->load(std::memory_order_relaxed);
        if (f > 0.0 || drawn) draw(f);
        drawn = drawn || f > 0.0;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      if (!drawn && fraction_->load() == 0.0) return;
      draw(fraction_->load());
      err_ << "\n";
    });
  }
  ~ProgressBar() { finish(); }
  void finish() {
    done_.store(true);
    if (thread_.joinable()) thread_.join();
  }

 private:
  void draw(double f) {
    const int width = 40, filled = static_cast<int>(f * width);
    err_ << "\r[" << std::string(static_cast<std::size_t>(filled), '#')
         << std::string(static_cast<std::size_t>(width - filled), ' ') << "] " << std::setw(3)
         << static_cast<int>(f * 100) << " %" << std::flush;
  }
  const std::atomic<double>* fraction_;
  std::ostream& err_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

void print_summary(const Scenario& sc, const RunCommandOptions& opts, const ExperimentResult& r,
                   std::ostream& out) {
  const RunSummary& s = r.summary;
  const bool over_fri = r.fri.has_value();
  out << "scenario          " << sc.name << " (" << sc.source << ")" << (over_fri ? ", robot " : ", test-bed ")
      << r.robot_name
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
  if (s.capture.enabled) {
    const CaptureOutcome& c = s.capture;
    out << "capture           " << (c.success ? "success" : "no success") << ", ended in "
        << to_string(c.final_phase)
        << (c.abort_reason == CaptureAbort::None ? "" : std::string(" (") + to_string(c.abort_reason) + ")")
        << "\n";
    if (c.grasped) {
      const double dh = (c.momentum_after - c.momentum_before).norm() /
                        std::max(1e-300, c.momentum_before.norm());
      out << "  grasp           at " << c.time_to_grasp << " s; momentum change " << std::scientific
          << std::setprecision(1) << dh << " (relative), kinetic energy " << std::fixed
          << std::setprecision(3) << c.energy_before * 1e3 << " -> " << c.energy_after * 1e3
          << " mJ\n"
          << "  residual rates  " << std::setprecision(4) << c.residual_relative_rate * kDeg
          << " deg/s relative, " << c.residual_stack_rate * kDeg << " deg/s stack\n"
          << std::setprecision(2);
    }
    out << "  tracking        max " << c.max_tracking_error * 1e3 << " mm, rms "
        << c.rms_tracking_error * 1e3 << " mm (synchronised phases)\n"
        << "  attitude        excursion " << c.attitude_excursion * kDeg << " deg\n";
  }
  if (s.emulation)
    out << "emulation         kinetic energy " << std::setprecision(4) << s.emulation_kinetic_energy
        << " J at the end; passivity observer min " << s.emulation_observer_min
        << " J; dissipated " << s.emulation_dissipated << " J; momentum change "
        << std::scientific << std::setprecision(1) << s.emulation_momentum_change.norm()
        << std::fixed << std::setprecision(2) << "\n";
  if (over_fri) out << "FRI session       " << fri_session_text(*r.fri) << "\n";
  if (opts.realtime && over_fri)
    out << "scheduling        " << (s.realtime_scheduling ? "SCHED_FIFO" : "normal priority")
        << "; the robot's messages pace the loop\n";
  if (opts.realtime && !over_fri)
    out << "wake-up lateness  p50 " << us(s.lateness_p50) << ", p99 " << us(s.lateness_p99)
        << ", max " << us(s.lateness_max) << "; deadline misses " << s.deadline_misses
        << (s.realtime_scheduling ? " (SCHED_FIFO)" : " (normal priority)") << "\n"
        << "bare sleep loop   p50 " << us(s.bare_lateness_p50) << ", p99 " << us(s.bare_lateness_p99)
        << ", max " << us(s.bare_lateness_max) << " (same period, just before the run)\n";
  if (s.long_iterations + s.dropped_commands + s.delayed_commands > 0)
    out << "injected faults   " << s.long_iterations << " long iterations, " << s.dropped_commands
        << " dropped and " << s.delayed_commands << " delayed commands\n";
  out << "velocity-limited  " << s.velocity_limited_cycles << " cycles\n"
      << "joint-limit slow  " << s.joint_limit_cycles << " cycles (inside a joint's limit margin)\n"
      << "log               " << r.log_path << " (" << r.log_records_written << " records"
      << (r.log_records_dropped ? ", " + std::to_string(r.log_records_dropped) +
                                      " dropped: the writer fell behind"
                                : std::string())
      << ")\n";
  if (r.log_records_written > 0)
    out << "log writer        " << us(r.log_writer_cpu_seconds / static_cast<double>(r.log_records_written))
        << " CPU per record (its own thread)\n";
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

  ExperimentOptions eo;
  try {
    eo.robot = parse_robot_spec(opts.robot);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--robot: ") + e.what());
  }
  eo.realtime = opts.realtime;
  eo.interrupt = &g_interrupted;
  eo.warn = [&err](const std::string& w) { err << "spacehil: warning: " << w << "\n"; };
  // Progress bar on a terminal, drawn by its own thread: the loop only stores a fraction.
  const bool tty = !opts.quiet && isatty(STDERR_FILENO);
  std::atomic<double> progress{0.0};
  if (tty) eo.progress = &progress;
  ProgressBar bar(tty ? &progress : nullptr, err);

  g_interrupted = false;
  // Ctrl-C stops the loop safely for as long as the experiment runs, however it ends.
  struct SigintScope {
    void (*previous)(int) = std::signal(SIGINT, on_sigint);
    ~SigintScope() { std::signal(SIGINT, previous); }
  };
  ExperimentResult r;
  {
    const SigintScope sigint;
    try {
      r = run_experiment(sc, eo);
    } catch (const ExperimentSetupError& e) {
      throw UsageError(e.what());
    }
  }
  bar.finish();
  print_summary(sc, opts, r, out);
  if (!r.log_ok) err << "spacehil: warning: the log had an error: " << r.log_error << "\n";

  const RunSummary& s = r.summary;
  if (s.status == RunStatus::Interrupted) throw RunFailure("interrupted; log closed: " + r.log_path, 130);
  if (s.status == RunStatus::RobotLost)
    throw RunFailure(std::string(to_string(s.status)) + ": " + s.message + "; log closed: " + r.log_path,
                     kExitRobotLost);
  if (s.status != RunStatus::Completed)
    throw RunFailure(std::string(to_string(s.status)) + ": " + s.message + "; log closed: " + r.log_path, 3);
  return r.log_path;
}

}  // namespace spacehil::app
