#include "validate_command.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "model_command.hpp"  // UsageError
#include "spacehil/io/run_log_reader.hpp"
#include "spacehil/validation/validate_run.hpp"

namespace spacehil::app {

std::string run_validate_command(const ValidateCommandOptions& o, std::ostream& out, std::ostream& err) {
  io::RunLog log;
  try {
    log = io::read_run_log(o.log_path);
  } catch (const io::RunLogError& e) {
    throw UsageError(e.what());
  }
  for (const std::string& w : log.warnings) err << "spacehil: warning: " << w << '\n';
  validation::ValidationOptions vo;
  if (!(o.step > 0.0) || !std::isfinite(o.step)) throw UsageError("--step must be a positive number of seconds");
  vo.step = o.step;
  vo.friction = !o.no_friction;
  vo.polynomial_simulation = !o.no_polynomial_simulation;
  if (o.noise_sigma_deg) {
    if (!(*o.noise_sigma_deg >= 0.0) || !std::isfinite(*o.noise_sigma_deg))
      throw UsageError("--noise-sigma-deg must be >= 0");
    vo.noise_sigma = *o.noise_sigma_deg * std::numbers::pi / 180.0;
  }
  if (o.cutoff_hz) {
    if (!(*o.cutoff_hz >= 0.0) || !std::isfinite(*o.cutoff_hz)) throw UsageError("--cutoff-hz must be >= 0");
    vo.spline_cutoff_hz = *o.cutoff_hz;
  }
  if (o.pad < 0) throw UsageError("--pad must be >= 0");
  vo.spline_pad = o.pad;
  vo.spline_pad_mode = o.pad_mode == "extrapolate" ? validation::SplineOptions::Pad::Extrapolate
                       : o.pad_mode == "rest"      ? validation::SplineOptions::Pad::Rest
                                                   : validation::SplineOptions::Pad::Auto;
  const bool tty = !o.quiet && isatty(STDERR_FILENO);
  if (tty) {
    vo.progress = [&err](const std::string& stage, double f) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "\r%-42s %3d %%", stage.c_str(), static_cast<int>(100.0 * f + 0.5));
      err << buf << (f >= 1.0 ? "\n" : "") << std::flush;
    };
  }
  validation::ValidationResult r;
  try {
    r = validation::validate_run(log, vo);
  } catch (const io::RunLogError& e) {
    throw UsageError(e.what());
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("cannot validate '") + o.log_path + "': " + e.what());
  }
  const std::string path = o.out_path.empty() ? validation::validation_path_for(o.log_path) : o.out_path;
  validation::write_validation_file(r, path);
  if (!o.quiet) out << validation::summary_table(r);
  out << "validation: " << path << '\n';
  return path;
}

CLI::App* add_validate_command(CLI::App& app, ValidateCommandOptions& o, std::ostream& out, std::ostream& err) {
  auto* cmd = app.add_subcommand(
      "validate",
      "post-test validation of a run log: joint-trajectory approximation (the paper's polynomial and "
      "a smoothing spline), inverse-dynamics free-floating simulation in MuJoCo (Bogacki-Shampine 3, "
      "5 ms) compared with the log, fixed-base joint-torque analysis; writes RUN.validation.h5");
  cmd->add_option("log", o.log_path, "run log file (.h5)")->required()->type_name("RUN.h5");
  cmd->add_option("--out", o.out_path, "validation file (default: RUN.validation.h5 next to the log)");
  cmd->add_option("--step", o.step, "simulation step [s] (the paper's 0.005)");
  cmd->add_option("--noise-sigma-deg", o.noise_sigma_deg,
                  "encoder noise for the smoothing spline [deg] (default: estimated from the data)");
  cmd->add_option("--cutoff-hz", o.cutoff_hz,
                  "least smoothing of the spline as a low-pass cutoff [Hz] (default 1 / (20 step); 0: none)");
  cmd->add_option("--pad", o.pad, "samples extrapolated beyond each end before the spline fit");
  cmd->add_option("--pad-mode", o.pad_mode, "how the padding continues the data: auto, rest (hold) or extrapolate")
      ->check(CLI::IsMember({"auto", "rest", "extrapolate"}));
  cmd->add_flag("--no-friction", o.no_friction, "skip the friction-model torque comparison");
  cmd->add_flag("--no-polynomial-simulation", o.no_polynomial_simulation,
                "skip the second simulation on the paper's polynomial");
  cmd->add_flag("--quiet", o.quiet, "print only the output path");
  cmd->footer("Exit codes: 0 ok, 2 bad input (the message names the file), 1 unexpected failure.");
  cmd->callback([&o, &out, &err] {
    if (o.log_path.empty()) throw UsageError("validate: empty run log file name");
    run_validate_command(o, out, err);
  });
  return cmd;
}

}  // namespace spacehil::app
