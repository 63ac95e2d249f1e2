#pragma once
// Post-test validation of one HIL run (issue 4; the paper's sections 4.2-4.3): trajectory
// approximations, the free-floating inverse-dynamics simulation in MuJoCo compared with the HIL
// log, and the fixed-base joint-torque analysis. Results go to `<run>.validation.h5`
// (docs/validation_h5.md).
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "spacehil/io/run_log_reader.hpp"
#include "spacehil/scenario/scenario.hpp"
#include "spacehil/validation/emulation_reference.hpp"
#include "spacehil/validation/free_floating.hpp"
#include "spacehil/validation/torque_analysis.hpp"

namespace spacehil::validation {

struct ValidationOptions {
  double step = 0.005;           // s, the simulation step (the paper's)
  bool friction = true;          // also compare with the friction model added (7-joint iiwa)
  bool polynomial_simulation = true;  // also run the simulation on the paper's polynomial
  std::optional<double> noise_sigma;  // rad; default: estimated from the data per joint
  // Spline smoothing floor (SplineOptions::cutoff_hz); default 1 / (20 step) = 10 Hz at 5 ms:
  // the open-loop simulation amplifies any input content its step cannot resolve (measured on
  // the paper's run: 50 Hz leaves metres of drift, 10 Hz a tenth of a millimetre on the ideal
  // test-bed; docs/validation.md).
  std::optional<double> spline_cutoff_hz;
  int spline_pad = 20;  // SplineOptions::pad
  SplineOptions::Pad spline_pad_mode = SplineOptions::Pad::Auto;
  PeakOptions peaks;
  // Progress of the long steps: (stage name, fraction 0..1).
  std::function<void(const std::string&, double)> progress;
};

// Component statistics of a difference matrix: per column max |x| and RMS.
struct ColumnStats {
  std::vector<double> max_abs, rms;
};
ColumnStats column_stats(const Eigen::MatrixXd& x);

struct ComparisonSet {
  FreeFloatingSeries hil;   // the log resampled on the simulation grid
  FreeFloatingSimResult sim;
  FreeFloatingSeries diff;  // sim - hil (Euler differences wrapped to (-pi, pi])
  std::vector<double> ee_rotation_angle, s_rotation_angle;  // angle of R_sim^T R_hil [rad]
  // Per end effector, when the log holds every one (hil.ees, diff.ees not empty).
  std::vector<std::vector<double>> ees_rotation_angle;
};

struct ValidationResult {
  std::string source_log;
  std::string scenario_name;
  Scenario scenario;
  std::vector<double> t_log;
  Eigen::MatrixXd theta_measured;
  // Approximations evaluated at the log times.
  Eigen::MatrixXd poly_theta, poly_dtheta, poly_ddtheta, poly_error;
  Eigen::MatrixXd spline_theta, spline_dtheta, spline_ddtheta, spline_error;
  std::vector<double> spline_lambda, noise_sigma;
  // The simulation's input: the spline with the step's smoothing floor.
  Eigen::MatrixXd sim_spline_theta, sim_spline_error;
  std::vector<double> sim_spline_lambda;
  double sim_cutoff_hz = 0.0;
  std::string pad_mode;  // "rest" or "extrapolate" (what Auto chose)
  ComparisonSet free_floating;                   // on the default (spline) approximation
  std::optional<ComparisonSet> free_floating_polynomial;  // on the paper's polynomial
  TorqueAnalysis torque;
  // An emulation run (emulation: section): the log against the pure MuJoCo simulation of the
  // same system in microgravity (docs/emulation.md "Validating an emulation run").
  std::optional<EmulationComparison> emulation;
  std::vector<double> period, compute_time;
  std::string summary_json;  // the summary object of docs/validation_h5.md
  std::vector<std::string> notes;  // human-readable findings (also in summary_json.verdict)
};

// Throws io::RunLogError for an unreadable log, std::invalid_argument for a log that lacks what
// validation needs (the message names it).
ValidationResult validate_run(const io::RunLog& log, const ValidationOptions& options = {});

// `<dir>/<stem>.validation.h5` for `<dir>/<stem>.h5`.
std::string validation_path_for(const std::string& log_path);

// Writes the result (docs/validation_h5.md) to `path` through a temporary file renamed at the
// end, so an existing file is replaced only by a complete one. Throws std::runtime_error
// naming the file on I/O errors.
void write_validation_file(const ValidationResult& result, const std::string& path);

// The summary as a fixed-width text table (what `spacehil validate` prints).
std::string summary_table(const ValidationResult& result);

}  // namespace spacehil::validation
