#pragma once
// Approximations of measured joint trajectories that give smooth derivatives for inverse
// dynamics (section 4.2: "calculating numerical derivatives of the measured joint positions is
// sensitive to encoder noise, the measurements are approximated").
//   - PolynomialTrajectory: the paper's 5th-order least-squares polynomial per joint.
//   - SmoothingSplineTrajectory (our default): the cubic smoothing spline per joint (Reinsch
//     1967; Green & Silverman 1994, ch. 2), minimising
//       sum_i (y_i - g(t_i))^2 + lambda * integral g''(t)^2 dt,
//     with lambda chosen by Reinsch's discrepancy principle from the measurement noise:
//     the residual sum of squares equals N sigma^2, sigma estimated from the data (or given).
//     A polynomial of degree 5 cannot follow a 20 s trajectory with a fast transient; the spline
//     follows the data down to the noise level and still has continuous accelerations.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "spacehil/model/types.hpp"

namespace spacehil::validation {

// Robust estimate of white measurement noise from third differences of uniformly or nearly
// uniformly sampled data: var(y[i+3] - 3y[i+2] + 3y[i+1] - y[i]) = 20 sigma^2, via the median
// absolute deviation (insensitive to the few large differences of a transient).
double estimate_noise_sigma(const std::vector<double>& y);

// One cubic smoothing spline y(t) (natural boundary conditions).
class CubicSmoothingSpline {
 public:
  struct Fit {
    double lambda = 0.0;  // smoothing parameter [unit(y)^0 s^3]
    double rss = 0.0;     // sum of squared residuals
    double target_rss = 0.0;
    int iterations = 0;
  };
  // t strictly increasing (>= 3 points), y finite. sigma >= 0: the measurement noise; the
  // spline's residual then matches N sigma^2 (sigma = 0 or below the reachable floor gives the
  // least smoothing that is numerically safe: practically the interpolating spline).
  // Throws std::invalid_argument naming what is wrong.
  // lambda_min: the least smoothing accepted (see SplineOptions::cutoff_hz).
  Fit fit(const std::vector<double>& t, const std::vector<double>& y, double sigma,
          double lambda_min = 0.0);
  // Fixed lambda (no search).
  Fit fit_lambda(const std::vector<double>& t, const std::vector<double>& y, double lambda);

  // Value and derivatives at t (natural spline: linear outside the data).
  void evaluate(double t, double& g, double& dg, double& ddg) const;
  // The same with the segment index known (segment(t)).
  void evaluate_in(int segment, double t, double& g, double& dg, double& ddg) const;
  int segment(double t) const;
  const std::vector<double>& knots() const { return t_; }
  const std::vector<double>& values() const { return g_; }

 private:
  std::vector<double> t_, g_, gamma_;  // knots, fitted values, second derivatives
};

// Joint trajectory approximations: theta, dtheta, ddtheta at any t.
class TrajectoryApproximation {
 public:
  virtual ~TrajectoryApproximation() = default;
  virtual void evaluate(double t, VectorJ& theta, VectorJ& dtheta, VectorJ& ddtheta) const = 0;
  virtual std::string name() const = 0;
  int n() const { return n_; }

 protected:
  int n_ = 0;
};

class PolynomialTrajectory final : public TrajectoryApproximation {
 public:
  // theta: [samples x joints]; least squares per joint in normalised time (well conditioned).
  PolynomialTrajectory(const std::vector<double>& t, const Eigen::MatrixXd& theta, int degree = 5);
  void evaluate(double t, VectorJ& theta, VectorJ& dtheta, VectorJ& ddtheta) const override;
  std::string name() const override { return "polynomial"; }
  int degree() const { return static_cast<int>(coefficients_.rows()) - 1; }

 private:
  Eigen::MatrixXd coefficients_;  // [degree+1 x joints], in u = (t - t_mid) / t_half
  double t_mid_ = 0.0, t_half_ = 1.0;
};

struct SplineOptions {
  std::vector<double> sigma;  // per joint [rad]; empty: estimated with estimate_noise_sigma
  // Least smoothing, as the cutoff of the spline's equivalent low-pass filter: on uniform
  // samples of spacing D the smoothing spline attenuates frequency w by 1 / (1 + lambda D w^4)
  // (Silverman 1984, equivalent kernel), so lambda >= 1 / (D (2 pi f_c)^4) keeps content above f_c
  // out. 0: no floor. A simulation that samples the torques every h seconds resolves content up
  // to about 1 / (4 h); above that the input aliases and the open-loop motion drifts.
  double cutoff_hz = 0.0;
  // Samples added beyond each end, so that the natural spline's zero second derivative falls
  // outside the data instead of forcing zero acceleration at the first and last sample:
  // Rest holds the end value (a HIL run starts and ends with the robot holding position, so the
  // start's acceleration transient is kept whole), Extrapolate continues a quadratic
  // least-squares fit of the pad_fit end samples.
  // Auto picks Rest when the data accelerate out of rest at the start (the first increment is
  // less than half of the tenth: a servo starting to move) and Extrapolate when they move at full
  // speed from the first sample (an ideal robot that jumps to the commanded velocity).
  enum class Pad { Auto, Rest, Extrapolate };
  Pad pad_mode = Pad::Auto;
  int pad = 0;
  int pad_fit = 12;
};

class SmoothingSplineTrajectory final : public TrajectoryApproximation {
 public:
  SmoothingSplineTrajectory(const std::vector<double>& t, const Eigen::MatrixXd& theta,
                            const SplineOptions& options = {});
  void evaluate(double t, VectorJ& theta, VectorJ& dtheta, VectorJ& ddtheta) const override;
  std::string name() const override { return "smoothing_spline"; }
  const std::vector<double>& sigma() const { return sigma_; }
  const std::vector<CubicSmoothingSpline::Fit>& fits() const { return fits_; }
  SplineOptions::Pad pad_mode() const { return pad_mode_; }  // the one used (never Auto)

 private:
  std::vector<CubicSmoothingSpline> splines_;
  std::vector<CubicSmoothingSpline::Fit> fits_;
  std::vector<double> sigma_;
  SplineOptions::Pad pad_mode_ = SplineOptions::Pad::Rest;
};

}  // namespace spacehil::validation
