#pragma once
// `spacehil model`: model quantities of the satellite-manipulator system (paper section 2,
// eqs. 1-12) at one configuration, printed as one JSON object.
#include <CLI/CLI.hpp>
#include <ostream>
#include <stdexcept>
#include <string>

namespace spacehil::app {

// Bad user input (wrong count, not a number, not finite, outside the joint limits, unknown
// name). The message starts with the option it concerns; main prints it and exits with 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Raw option values as typed; empty string = not given. Lists are comma-separated.
struct ModelCommandOptions {
  std::string robot = "iiwa14";
  // A scenario file: its system and initial state replace the robot on the paper's satellite
  // (io::model_report_request()); the options below override them.
  std::string scenario;
  std::string theta_deg, theta_rad;          // theta_m
  std::string r_s;                           // r_s in Pi_ine [m]
  std::string Theta_s_deg, Theta_s_rad;      // ZYX Euler angles of Pi_sat in Pi_ine
  std::string dtheta_deg_s, dtheta_rad_s;    // dtheta_m
  std::string v_s;                           // [m/s], inertial
  std::string omega_s_deg_s, omega_s_rad_s;  // inertial axes
  std::string only;                          // KEY[,KEY]
  bool pretty = false;
};

// Adds the `model` subcommand to `app`; its callback prints the report to `out`.
// `opts` must outlive the parse.
CLI::App* add_model_command(CLI::App& app, ModelCommandOptions& opts, std::ostream& out);

// The report (io::model_report), reduced to --only, dumped (indented with --pretty) with a
// trailing newline. Throws UsageError for bad input, other exceptions for unexpected failures.
void run_model_command(const ModelCommandOptions& opts, std::ostream& out);

}  // namespace spacehil::app
