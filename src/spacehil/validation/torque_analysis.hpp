#pragma once
// Joint-torque analysis (section 4.3, figures 14-17): the fixed-base arm in gravity driven by the
// approximated measured trajectories; joint torques by inverse dynamics (our RNEA, and MuJoCo's
// mj_inverse as a cross-check) against the robot's measured net torques; peaks of the
// difference and whether they coincide with long loop iterations (the paper's discussion).
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "spacehil/model/model.hpp"
#include "spacehil/validation/trajectory_fit.hpp"

namespace spacehil::validation {

// Joint friction added to the model torques (the reference file's viscous and static terms):
// tau_f = viscous .* dtheta + coulomb .* tanh(dtheta / smoothing).
struct FrictionModel {
  VectorJ viscous;  // N m s / rad
  VectorJ coulomb;  // N m
  double smoothing = 0.01;  // rad/s
};

struct PeakOptions {
  double threshold_sigmas = 6.0;  // a peak exceeds this many robust sigmas of the difference
  double threshold_min = 2.0;     // N m, and at least this much
  double merge_window = 0.05;     // s: peaks closer than this (any joint) count once per joint
  double long_iteration_factor = 1.5;  // an iteration longer than this x the control period
  double window_before = 0.1;     // s: a long iteration this long before the peak ...
  double window_after = 0.03;     // s: ... or this long after it explains it
};

struct TorquePeak {
  double t = 0.0;
  int joint = 0;  // 1-based
  double value = 0.0;
  bool near_long_iteration = false;
};

struct TorqueAnalysis {
  std::vector<double> t;
  Eigen::MatrixXd tau_id, tau_mujoco, tau_measured, diff;  // N x n [N m]
  std::optional<Eigen::MatrixXd> tau_id_friction, diff_friction;
  std::vector<TorquePeak> peaks;
  int long_iterations = 0;  // count of iterations longer than the factor x control period
  std::vector<double> long_iteration_t;
};

// t, tau_measured (N x n), period (N; the log's loop period) from the log. The measured torque
// of sample k is taken as the sensor's mean over the period that ends at t_k (the test-bed's
// sensor; a filtered real sensor read once per cycle behaves alike), so the model is evaluated at
// t_k - window_fraction * period_k: at the middle of that period by default (window_fraction 0:
// an instantaneous sensor). Throws std::invalid_argument naming a shape mismatch.
TorqueAnalysis analyse_torques(const FixedBaseModel& model, const TrajectoryApproximation& trajectory,
                               const std::vector<double>& t, const Eigen::MatrixXd& tau_measured,
                               const std::vector<double>& period, double control_period,
                               const std::optional<FrictionModel>& friction = std::nullopt,
                               const PeakOptions& peak_options = {}, double window_fraction = 0.5);

}  // namespace spacehil::validation
