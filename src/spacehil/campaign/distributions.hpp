#pragma once
// The dispersions' distributions, each as its quantile function of a point u in (0, 1)^k: the
// same code serves plain random draws, Latin hypercube strata and Sobol points.
#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

namespace spacehil::campaign {

// Standard normal CDF and its inverse (Acklam's rational approximation, then one Halley step on
// erfc, which brings it to about 1e-15 relative over (1e-300, 1 - 1e-16)).
double normal_cdf(double x);
double normal_quantile(double u);

enum class DistKind { Uniform, Normal, TruncatedNormal, LogNormal, Choice, CorrelatedNormal };
const char* to_string(DistKind k);

struct Distribution {
  DistKind kind = DistKind::Uniform;
  // Uniform: [low, high); Normal: mean, std; TruncatedNormal: mean, std on [low, high];
  // LogNormal: exp(N(mu, sigma^2)), mu = mean, sigma = std.
  double low = 0.0, high = 1.0, mean = 0.0, std = 1.0;
  std::vector<double> values;      // Choice
  std::vector<double> cumulative;  // Choice: normalised cumulative weights, last = 1
  Eigen::VectorXd mean_vector;     // CorrelatedNormal
  Eigen::MatrixXd covariance, cholesky_L;  // covariance = L L^T

  // How many coordinates of u one sample takes (and how many values it gives).
  int dimensions() const;
  // Maps u[0..dimensions()) to the sample out[0..dimensions()).
  void sample(const double* u, double* out) const;
};

// Checked constructors: throw std::invalid_argument with the reason (std <= 0, low >= high,
// weights negative or all zero, covariance not symmetric positive definite, ...).
Distribution uniform(double low, double high);
Distribution normal(double mean, double std);
Distribution truncated_normal(double mean, double std, double low, double high);
Distribution log_normal(double mu, double sigma);
Distribution choice(std::vector<double> values, std::vector<double> weights);
Distribution correlated_normal(Eigen::VectorXd mean, Eigen::MatrixXd covariance);

}  // namespace spacehil::campaign
