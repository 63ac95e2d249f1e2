#pragma once
// `spacehil run [SCENARIO] [--out DIR] [--realtime] [--seed N] [--robot fri[:HOST[:PORT]]]`:
// the HIL experiment, on the scenario's simulated test-bed or on a robot over KUKA FRI.
// Exit codes: 0 completed, 2 bad input (scenario, options, FRI port not available), 3 the run
// failed (robot or controller fault), 4 the robot link was lost (FRI: receive timeout, session
// closed (IDLE) or overlay aborted, quality below GOOD, safety stop), 130 interrupted (Ctrl-C);
// the log is closed cleanly in all cases.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>

namespace spacehil::app {

struct RunCommandOptions {
  std::string scenario_path;  // empty: the embedded paper scenario
  std::string out_dir;        // empty: the scenario's output.directory
  bool realtime = false;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration;  // s, overrides the scenario's
  bool quiet = false;
  // "" or "testbed": the scenario's simulated test-bed; "fri[:HOST[:PORT]]": a robot controller
  // over KUKA FRI (fri/fri_robot.hpp), with the scenario's `fri:` options.
  std::string robot;
};

inline constexpr int kExitRobotLost = 4;

// A run that started but did not complete; carries its exit code.
class RunFailure : public std::runtime_error {
 public:
  RunFailure(const std::string& what, int code) : std::runtime_error(what), code_(code) {}
  int code() const { return code_; }

 private:
  int code_;
};

CLI::App* add_run_command(CLI::App& app, RunCommandOptions& opts, std::ostream& out,
                          std::ostream& err);
// Returns the path of the log written.
std::string run_run_command(const RunCommandOptions& opts, std::ostream& out, std::ostream& err);

}  // namespace spacehil::app
