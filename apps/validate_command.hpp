#pragma once
// `spacehil validate RUN.h5`: post-test validation of a HIL run (issue 4; the paper's sections
// 4.2-4.3); writes RUN.validation.h5 next to the log and prints a summary table.
#include <CLI/CLI.hpp>
#include <optional>
#include <ostream>
#include <string>

namespace spacehil::app {

struct ValidateCommandOptions {
  std::string log_path;
  std::string out_path;  // default: validation_path_for(log_path)
  double step = 0.005;
  bool no_friction = false;
  bool no_polynomial_simulation = false;
  std::optional<double> noise_sigma_deg;
  std::optional<double> cutoff_hz;
  int pad = 20;
  std::string pad_mode = "auto";
  bool quiet = false;
};

CLI::App* add_validate_command(CLI::App& app, ValidateCommandOptions& opts, std::ostream& out,
                               std::ostream& err);

// Returns the path of the validation file written. Bad input throws UsageError (exit 2).
std::string run_validate_command(const ValidateCommandOptions& opts, std::ostream& out,
                                 std::ostream& err);

}  // namespace spacehil::app
