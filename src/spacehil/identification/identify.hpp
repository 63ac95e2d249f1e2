#pragma once
// Dynamic-parameter identification of the fixed-base arm from its joint torques (issue 16):
//   1. each run log's measured joints approximated by the smoothing spline of the torque analysis
//      (validation/trajectory_fit.hpp), which gives theta, dtheta, ddtheta; the model is evaluated
//      where the torque sensor's mean over the sample period is centred (t_k - period_k / 2);
//   2. the base-parameter regressor Y_b (dynamics/regressor.hpp) at every sample;
//   3. ordinary least squares; per-joint noise from its residuals; weighted least squares with
//      those weights (Gautier 1997), covariances (Y_b^T W Y_b)^-1 and standard deviations;
//   4. the physically consistent estimate (consistent.cpp): every link's pseudo-inertia positive
//      definite by construction through its log-Cholesky factor (Rucker & Wensing 2022), the
//      weighted torque residual plus a regulariser towards the prior solved with Ceres, so that
//      directions the data do not determine stay at the prior.
// The data enter only through per-joint normal equations (Y_b,j^T Y_b,j, Y_b,j^T tau_j,
// tau_j^T tau_j), so any number of samples costs one pass and r^2 n numbers of memory.
#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

#include "spacehil/dynamics/regressor.hpp"
#include "spacehil/io/run_log_reader.hpp"

namespace spacehil::identification {

// Input that cannot be identified from (no torques, too short, at rest, ...): the message says
// which file and why.
class IdentificationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One measured trajectory, ready for the regressor: the model's time instants and the torques.
struct MeasuredTrajectory {
  std::string source;
  std::vector<double> t;           // where the model is evaluated [s]
  Eigen::MatrixXd q, dq, ddq, tau;  // N x n
  std::vector<double> noise_sigma;  // encoder noise per joint the spline assumed [rad]
};

struct PrepareOptions {
  double min_duration = 2.0;      // s of data at least
  double min_motion = 0.05;       // rad: some joint must move at least this far (range)
  double trim = 0.05;             // s left out at each end (spline end effects)
  int stride = 1;                 // every stride-th sample enters the regression
  double window_fraction = 0.5;   // the torque sensor's mean is centred this far before t_k
};

// The prior model of a log: the arm of its embedded scenario, mounted as the test-bed mounts it
// (R_world_base, gravity_world). Throws IdentificationError when the log holds no scenario.
FixedBaseModel prior_from_log(const io::RunLog& log);

// Smoothing-spline approximation of the log's theta_measured, evaluated at the sample instants.
// Throws IdentificationError naming the file and the reason: no tau_measured or all zero (a
// robot without torque sensors, e.g. the ideal test-bed), NaN, fewer than min_duration seconds,
// no joint moving more than min_motion, a joint count that is not the model's.
MeasuredTrajectory prepare_log(const io::RunLog& log, int n_joints, const PrepareOptions& options = {});

// From arrays (tests, excitation design): t strictly increasing, theta and tau N x n.
MeasuredTrajectory prepare_arrays(const std::string& source, const std::vector<double>& t,
                                  const Eigen::MatrixXd& theta, const Eigen::MatrixXd& tau,
                                  const std::vector<double>& period, const PrepareOptions& options = {});

struct Estimate {
  bool valid = false;
  Eigen::VectorXd base;      // r base parameters
  Eigen::VectorXd base_std;  // their standard deviations (empty if not computed)
  Eigen::MatrixXd covariance;  // of `base` (r x r; empty if not computed)
  Eigen::VectorXd full;      // full parameters (10 n inertial + friction): see below
  Eigen::VectorXd rms;       // per-joint RMS torque residual on the identification data [N m]
  // Per link: smallest eigenvalue of the pseudo-inertia of `full` (> 0: physical).
  std::vector<double> min_pseudo_inertia_eigenvalue;
  bool physical() const;
};

struct IdentifyOptions {
  RegressorOptions regressor;
  int base_samples = 60;      // random states of the base-parameter reduction
  bool consistent = true;     // run the Ceres estimate
  // The prior in the consistent estimate: a Gaussian on each link's log-Cholesky coordinates
  // (consistent.cpp) of standard deviation 1 / sqrt(prior_weight) in the logarithms (relative
  // size) and prior_length / sqrt(prior_weight) in the lengths (CoM, shape), added to the
  // weighted (1/sigma^2) torque residual sum (about one per torque value): the data rule
  // wherever they say anything; directions they do not determine stay at the prior.
  double prior_weight = 10.0;
  double prior_length = 0.1;  // m
  int max_iterations = 500;
};

struct IdentificationResult {
  FixedBaseModel prior;
  BaseParameters base;
  std::vector<std::string> base_names;  // "m3 + ..." style labels of the base parameters
  std::vector<std::string> full_names;
  Eigen::VectorXd prior_full, prior_base;
  std::size_t samples = 0;            // time samples used (sum over trajectories)
  double condition_number = 0.0;      // of the column-scaled base regressor
  Eigen::VectorXd sigma;              // per-joint torque noise from the OLS residuals [N m]
  // OLS/WLS: `full` is the prior-nearest full vector with the estimated base parameters
  // (pi_prior + K^+ (base - K pi_prior)): whether some physical arm has these base parameters
  // is not known from it; `consistent.full` is physical by construction.
  Estimate ols, wls, consistent;
  int ceres_iterations = 0;
  bool ceres_converged = false;  // Ceres stopped on a tolerance, not at max_iterations
  std::string ceres_report;
  double seconds = 0.0;  // wall time of identify()
};

IdentificationResult identify(const FixedBaseModel& prior, const std::vector<MeasuredTrajectory>& data,
                              const IdentifyOptions& options = {});

// The arm with the inertias of `full` (10 n values first); friction separately.
Arm arm_with_parameters(const Arm& prior, const Eigen::VectorXd& full);

struct TorquePrediction {
  Eigen::MatrixXd tau_model;  // N x n
  Eigen::VectorXd rms, max_abs;  // per joint, of tau_model - tau
};
// Torques of the full parameter vector (regressor layout of `options`) along a trajectory.
TorquePrediction predict_torques(const FixedBaseModel& model, const Eigen::VectorXd& full,
                                 const MeasuredTrajectory& data, const RegressorOptions& options);

// Text table of the result (base parameters, estimates, standard deviations, consistency).
std::string summary_table(const IdentificationResult& r);

}  // namespace spacehil::identification
