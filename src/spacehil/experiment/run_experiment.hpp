#pragma once
// One HIL experiment from a scenario, as `spacehil run` does it: the robot the run asks for
// (make_robot.hpp), the scenario's loop with its faults and pacing (runtime/hil_loop.hpp), and
// the HDF5 run log with the scenario, the versions and the summary (io/run_log.hpp). What a
// campaign, a script or the CLI calls; printing and exit codes stay with the caller.
#include <atomic>
#include <cstdint>
#include <functional>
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

// The log a run will write, against the free space where it goes.
struct LogSpace {
  std::uint64_t records = 0;          // logged cycles planned (duration, period, log_every)
  std::uint64_t estimated_bytes = 0;  // uncompressed: an upper bound (compressed: about half)
  std::uint64_t free_bytes = 0;       // available to this user on the output's file system
  std::string warning;                // non-empty: the log may not fit
};

// Estimates the planned run's log (output.directory must exist) and refuses the run, with
// ExperimentSetupError naming both sizes, when not even half of the upper bound fits (a
// compressed log of the paper's run takes 51 % of it); warns when the whole bound does not.
LogSpace check_log_space(const Scenario& sc);

struct ExperimentOptions {
  RobotSpec robot;        // default: the scenario's simulated test-bed
  bool realtime = false;  // pace a simulated robot by the wall clock; SCHED_FIFO when permitted
  std::atomic<double>* progress = nullptr;  // fraction done, for a display thread
  const volatile bool* interrupt = nullptr;  // set (e.g. by SIGINT): stop safely, close the log
  // Told before the robot moves when the log may not fit (LogSpace::warning).
  std::function<void(const std::string&)> warn;
  // false: no HDF5 log at all (no file, no free-space check): a campaign keeps only the
  // summaries of most runs, and a log costs more than an ideal-robot run itself.
  bool write_log = true;
  // Sees every logged record on the loop's thread, before the log does (output.log_every
  // applies): it must not block or allocate. A campaign computes its outcomes here.
  std::function<void(const LogRecord&)> observe;
};

struct ExperimentResult {
  RunSummary summary;
  LogSpace log_space;      // as checked before the run
  std::string log_path;    // <output.directory>/<scenario name>.h5 (empty: no log written)
  std::string robot_name;  // RobotInterface::name()
  std::optional<FriStats> fri;  // FRI runs: the session's statistics
  std::uint64_t log_records_written = 0, log_records_dropped = 0;
  double log_writer_cpu_seconds = 0.0;  // the log writer thread's CPU time
  bool log_ok = true;  // false: log_error says what went wrong while writing
  std::string log_error;
};

// The log's summary attributes (final errors, drift, timing, status; FRI counters).
std::map<std::string, double> summary_attributes(const RunSummary& s, const FriStats* fri);

// Runs `sc` (its output.directory, seed and duration as given) and closes the log however the
// run ends. Throws ExperimentSetupError before anything moves when it cannot start.
ExperimentResult run_experiment(const Scenario& sc, const ExperimentOptions& options);

}  // namespace spacehil
