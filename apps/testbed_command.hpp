#pragma once
// `spacehil testbed [SCENARIO] [--port P] [--client-host H] [--send-period-ms N] ...`: the MuJoCo
// virtual test-bed as a KUKA Sunrise controller speaking FRI 1.15 to one client (docs/fri_testbed.md).
// Runs until --duration is over, a `quit` command, SIGINT or SIGTERM; it then announces IDLE and
// exits 0. Exit code 2: bad flags or scenario, or the UDP port cannot be had.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace spacehil::app {

struct TestbedCommandOptions {
  std::string scenario_path;  // empty: the embedded paper scenario
  int port = 30200;           // the client's port
  std::string client_host = "127.0.0.1";
  std::optional<int> local_port;      // default: the client's port (loopback client: port + 1)
  std::optional<int> send_period_ms;  // default: the scenario's control period
  int receive_multiplier = 1;
  std::optional<double> duration;  // s; default: until quit or a signal
  std::optional<double> overlay_after, overlay_duration;  // s
  bool overlay_retry = false;
  std::optional<int> control_port;  // UDP on 127.0.0.1: start, stop, safety-stop, release, quit
  bool stdin_commands = false;
  std::optional<std::uint64_t> seed;
  // Link faults: both directions, then per direction (overrides).
  double delay_ms = 0.0, jitter_ms = 0.0, loss = 0.0;
  std::optional<double> to_client_delay_ms, to_client_jitter_ms, to_client_loss;
  std::optional<double> from_client_delay_ms, from_client_jitter_ms, from_client_loss;
  bool faults_from_scenario = false;
  std::optional<double> answer_deadline_ms;
  std::optional<double> quality_window_s;
  std::string operation_mode = "AUT";
  std::optional<double> max_step_deg;
  bool no_ios = false;  // default: the IOs of KUKA's IOAccess example
  int bare_loop_cycles = 1000;
  bool quiet = false;
  // Client command mode and the motion's control mode (docs/fri_testbed.md, Command modes).
  std::string command_mode = "position";
  std::string control_mode;  // default: the one the command mode needs
  std::vector<double> joint_stiffness;      // N m/rad: one value or 7
  std::optional<double> joint_damping;      // Lehr's damping ratio
  std::vector<double> cartesian_stiffness;  // N/m, N m/rad: 2 (translation, rotation) or 6
  std::optional<double> cartesian_damping, nullspace_stiffness, nullspace_damping;
  // Frames the client must provide, and where their values go (CSV).
  std::vector<std::string> transformations;
  std::string transformation_log;
  std::optional<double> diagnosis_interval_s;
};

CLI::App* add_testbed_command(CLI::App& app, TestbedCommandOptions& opts, std::ostream& out,
                              std::ostream& err);
void run_testbed_command(const TestbedCommandOptions& opts, std::ostream& out, std::ostream& err);

}  // namespace spacehil::app
