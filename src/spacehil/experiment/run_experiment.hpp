#pragma once
// One HIL experiment from a scenario, as `spacehil run` does it: the robot the run asks for
// (make_robot.hpp), the scenario's loop with its faults and pacing (runtime/hil_loop.hpp), and
// the HDF5 run log with the scenario, the versions and the summary (io/run_log.hpp). What a
// campaign, a script or the CLI calls; printing and exit codes stay with the caller.
#include <atomic>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

#include "spacehil/experiment/make_robot.hpp"
#include "spacehil/fri/fri_robot.hpp"
#include "spacehil/runtime/hil_loop.hpp"
#include "spacehil/scenario/scenario.hpp"

namespace spacehil {

// The run could not be set up (output folder, log file, FRI port or period): bad input, nothing
// moved. The message names what was wrong.
class ExperimentSetupError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ExperimentOptions {
  RobotSpec robot;        // default: the scenario's simulated test-bed
  bool realtime = false;  // pace a simulated robot by the wall clock; SCHED_FIFO when permitted
  std::atomic<double>* progress = nullptr;  // fraction done, for a display thread
  const volatile bool* interrupt = nullptr;  // set (e.g. by SIGINT): stop safely, close the log
};

struct ExperimentResult {
  RunSummary summary;
  std::string log_path;    // <output.directory>/<scenario name>.h5
  std::string robot_name;  // RobotInterface::name()
  std::optional<FriStats> fri;  // FRI runs: the session's statistics
  std::uint64_t log_records_written = 0, log_records_dropped = 0;
  bool log_ok = true;  // false: log_error says what went wrong while writing
  std::string log_error;
};

// The log's summary attributes (final errors, drift, timing, status; FRI counters).
std::map<std::string, double> summary_attributes(const RunSummary& s, const FriStats* fri);

// Runs `sc` (its output.directory, seed and duration as given) and closes the log however the
// run ends. Throws ExperimentSetupError before anything moves when it cannot start.
ExperimentResult run_experiment(const Scenario& sc, const ExperimentOptions& options);

}  // namespace spacehil
