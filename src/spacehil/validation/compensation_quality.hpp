#pragma once
// Gravity-compensation quality of a run (issue 15; docs/emulation.md): the external torque
// estimate of the emulation's step 1 (runtime/external_torque.hpp) recomputed from a run log's
// measured joints and torques with one or more models of the ground arm (the one the run used,
// the emulated arm's own, an identified URDF), split into the samples at rest and in slow
// motion. With nothing touching the arm this is the compensation's residual; the figure
// (`spacehil compensation`, `spacehil report` of an emulation run) shows it per joint.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "spacehil/io/run_log_reader.hpp"
#include "spacehil/model/model.hpp"
#include "spacehil/scenario/emulation_options.hpp"
#include "spacehil/scenario/scenario.hpp"

namespace spacehil::validation {

// Samples whose fastest measured joint is below this are "at rest" [rad/s]. Not zero: an
// emulated arm at rest still takes the torque sensors' noise as external torque, and its light
// wrist jitters with it (up to 0.024 rad/s with 0.05 N m of noise, the shipped example), while
// the slow motion of the examples stays above 0.04 rad/s.
inline constexpr double kRestSpeed = 0.03;

struct CompensationStats {
  int samples = 0;
  Eigen::VectorXd mean, rms, max_abs;  // N m, per joint
};

struct ModelResidual {
  std::string label;     // e.g. "in use: compensation_model", "emulated arm", a file name
  Eigen::MatrixXd tau;   // N m, samples x joints: tau_model - tau_measured
  CompensationStats rest, motion;
};

struct CompensationQuality {
  GravityCompensation compensation = GravityCompensation::Dynamics;
  double torque_noise_std = 0.0;  // N m, the test-bed's sensor noise from the scenario (0: none given)
  std::vector<double> t;          // s, the instant of each estimate
  std::vector<double> speed;      // rad/s, fastest joint of the measured motion there
  std::vector<ModelResidual> models;  // [0]: the model the run used
};

// The models compared by default: the run's compensation model (`in use`), and the emulated
// arm's own when the run had a compensation_model apart from it. `extra` (label, arm) pairs are
// appended (their joints and kinematics checked against the run's robot: std::invalid_argument
// naming the label otherwise). Needs a log with every cycle (output.log_every 1, checked) for
// the dynamics compensation's central differences.
CompensationQuality compensation_quality(const io::RunLog& log, const Scenario& sc,
                                         const std::vector<std::pair<std::string, Arm>>& extra = {});

// The rest / motion statistics of every model from its rows (compensation_quality does it).
void summarise(CompensationQuality& q);
// Several runs as one: `more`'s samples after `into`'s (its times shifted to follow), the
// statistics over both. std::invalid_argument when their models or joints differ.
void append(CompensationQuality& into, const CompensationQuality& more);

// DIR/compensation.json: the statistics per model and joint, and the series (every `stride`-th
// sample, so at most ~2000) for the figure (python/spacehil_report/emulation.py). Throws
// std::runtime_error naming the file on I/O errors.
void write_compensation_json(const CompensationQuality& q, const std::string& path);

// A table of the statistics (one line per model and joint), for the terminal.
std::string compensation_table(const CompensationQuality& q);

}  // namespace spacehil::validation
