#pragma once
// `spacehil identify RUN.h5 [RUN2.h5 ...] --out model.urdf`: dynamic-parameter identification of
// the fixed-base arm from the joint torques of run logs (issue 16; identification/identify.hpp).
// Writes the identified arm as a URDF (any scenario's `robot: urdf:` loads it; so the test-bed
// and its gravity compensation use it) and MODEL.identification.json (base parameters, their
// map from the full parameters, estimates, standard deviations, the validation torques), and
// prints the tables.
#include <CLI/CLI.hpp>
#include <ostream>
#include <string>
#include <vector>

namespace spacehil::app {

struct IdentifyCommandOptions {
  std::vector<std::string> logs;
  std::vector<std::string> validate;  // logs only predicted, not identified from
  std::string out_path;
  std::string json_path;
  // The a-priori model: a built-in robot name or a URDF (base_link / tip link as spacehil writes
  // them); empty: the robot of the first log's scenario. Its kinematics must be the log robot's.
  std::string prior;
  std::string prior_tip = "flange";  // default: OUT without extension + .identification.json
  bool no_friction = false;
  bool least_squares_only = false;  // write the WLS estimate (prior-nearest arm) instead
  double prior_weight = 10.0;
  int stride = 1;
  bool quiet = false;
};

CLI::App* add_identify_command(CLI::App& app, IdentifyCommandOptions& opts, std::ostream& out, std::ostream& err);

// Bad input throws UsageError (exit 2) naming the file and the reason.
void run_identify_command(const IdentifyCommandOptions& opts, std::ostream& out, std::ostream& err);

}  // namespace spacehil::app
