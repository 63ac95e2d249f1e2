#pragma once
// One run of a campaign: its scenario from the campaign file and the run index, the experiment
// (experiment/run_experiment.hpp, one thread), its outcomes and criteria. Never throws for what
// a run does: a scenario that refuses a dispersed value, a run that throws or fails, a run past
// its time limit all come back as a record with a status and a reason.
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "spacehil/campaign/campaign_file.hpp"

namespace spacehil::campaign {

struct RunRecord {
  std::uint64_t index = 0, seed = 0;
  std::vector<double> inputs;  // Campaign::input_columns
  // completed | robot_lost | robot_fault | controller_fault | timeout | invalid_scenario | error
  std::string status;
  std::string reason;
  std::array<double, kOutcomeCount> outcomes;  // NaN where the run has none
  std::vector<int> ok;  // per Campaign::criteria: 1 passed, 0 failed
  bool pass = false;
  double wall_time = 0.0;    // s; not part of the results table (timing.csv)
  bool interrupted = false;  // stopped by the user: not a result, the run is still to do
  std::string log_path;      // when a log was written
  RunRecord() { outcomes.fill(std::numeric_limits<double>::quiet_NaN()); }
};

struct RunOptions {
  bool write_log = false;
  std::string log_dir;   // the log: <log_dir>/run_NNNNNN.h5
  const volatile bool* interrupt = nullptr;  // set: the run stops safely
  const volatile bool* timed_out = nullptr;  // set with interrupt by a watchdog: status timeout
};

std::string run_label(std::uint64_t index);  // run_000017
RunRecord execute_run(const Campaign& c, const Design& design, std::uint64_t index,
                      const RunOptions& options);
// Applies the criteria to rec's status and outcomes (rec.ok, rec.pass).
void judge(const Campaign& c, RunRecord& rec);

// The results table (results.csv): header and one row per run, every number in its shortest
// round-trip form, so the same campaign gives the same bytes wherever it ran.
std::string csv_header(const Campaign& c);
std::string csv_row(const Campaign& c, const RunRecord& rec);
std::string csv_quote(const std::string& s);
std::string format_number(double x);  // shortest round trip; nan, inf, -inf
std::vector<std::string> csv_split(const std::string& line);

}  // namespace spacehil::campaign
