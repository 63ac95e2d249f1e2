// The consistent estimate's solver and its standard deviations (identification/consistent.hpp),
// on a one-link problem whose statistics are known: the Laplace covariance must be what a
// Monte Carlo of the estimator gives, and the weighted-LS covariance when the prior vanishes.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>

#include "spacehil/identification/consistent.hpp"

namespace spacehil {
namespace {

using identification::ConsistentProblem;
using identification::solve_consistent;

// A physical link: 2 kg, CoM 0.1 m off the joint, spread of a few centimetres.
Vector10d physical_link() {
  const double m = 2.0;
  const Eigen::Vector3d c(0.01, 0.02, 0.10);
  const Eigen::Matrix3d sigma = Eigen::Vector3d(0.010, 0.015, 0.005).asDiagonal();  // about the CoM
  Matrix4d J;
  J.topLeftCorner<3, 3>() = sigma + m * c * c.transpose();
  J.topRightCorner<3, 1>() = m * c;
  J.bottomLeftCorner<1, 3>() = m * c.transpose();
  J(3, 3) = m;
  return parameters_from_pseudo_inertia(J);
}

// Noise covariance of the measured parameters: a few per cent of each, correlated.
Eigen::Matrix<double, 10, 10> noise_covariance(const Vector10d& theta) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  Eigen::Matrix<double, 10, 10> R;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) R(i, j) = g(rng);
  const Eigen::Matrix<double, 10, 10> C0 = 0.5 * Eigen::Matrix<double, 10, 10>::Identity() + 0.05 * R * R.transpose();
  const Vector10d s = 0.01 * theta.cwiseAbs() + Vector10d::Constant(2e-4);
  return s.asDiagonal() * C0 * s.asDiagonal();
}

ConsistentProblem problem(const Eigen::Matrix<double, 10, 10>& A, const Vector10d& measured, const Vector10d& prior,
                          double weight) {
  ConsistentProblem pr;
  pr.n = 1;
  pr.K = Eigen::MatrixXd::Identity(10, 10);  // every parameter identifiable
  pr.A = A;
  pr.b = A * measured;  // the WLS estimate is `measured`
  pr.prior_full = prior;
  pr.prior_weight = weight;
  pr.prior_length = 0.1;
  pr.max_iterations = 200;
  return pr;
}

TEST(ConsistentEstimate, WithAVanishingPriorItsCovarianceIsTheWeightedLeastSquaresOne) {
  const Vector10d theta = physical_link();
  const Eigen::Matrix<double, 10, 10> C = noise_covariance(theta);
  const Eigen::Matrix<double, 10, 10> A = C.inverse();
  const auto s = solve_consistent(problem(A, theta, theta, 1e-9));
  ASSERT_TRUE(s.converged) << s.report;
  EXPECT_LT((s.full - theta).cwiseQuotient(C.diagonal().cwiseSqrt()).cwiseAbs().maxCoeff(), 1e-4);
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      EXPECT_NEAR(s.full_covariance(i, j), C(i, j), 1e-4 * std::sqrt(C(i, i) * C(j, j))) << i << "," << j;
}

// Truth drawn from the prior (Gaussian in the log-Cholesky coordinates), data from the truth:
// the estimate's error then has the posterior covariance, which the Laplace approximation is
// (the problem is close to linear at these spreads). A covariance without the prior (the WLS
// one, what was reported before) is larger than the errors by up to the prior's share.
TEST(ConsistentEstimate, LaplaceCovarianceMatchesTheErrorsOfAMonteCarlo) {
  const Vector10d theta = physical_link();
  const Eigen::Matrix<double, 10, 10> C = noise_covariance(theta);
  const Eigen::Matrix<double, 10, 10> A = C.inverse();
  const Eigen::Matrix<double, 10, 10> L = C.llt().matrixL();
  const double weight = 2000.0;  // prior std: 2.2 % in the logarithms, 2.2 mm in the lengths
  const Vector10d x0 = identification::log_cholesky_from_parameters(theta);
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  const int draws = 400;
  Eigen::Matrix<double, 10, 10> S = Eigen::Matrix<double, 10, 10>::Zero();
  int not_converged = 0;
  for (int d = 0; d < draws; ++d) {
    Vector10d x_true, e;
    for (int k = 0; k < 10; ++k) x_true[k] = x0[k] + g(rng) * (k < 4 ? 1.0 : 0.1) / std::sqrt(weight);
    for (int k = 0; k < 10; ++k) e[k] = g(rng);
    const Vector10d truth = identification::parameters_from_log_cholesky(x_true);
    const auto s = solve_consistent(problem(A, truth + L * e, theta, weight));
    not_converged += s.converged ? 0 : 1;
    const Vector10d err = s.full - truth;
    S += err * err.transpose();
  }
  S /= draws;
  EXPECT_EQ(not_converged, 0);
  const auto laplace = solve_consistent(problem(A, theta, theta, weight));
  int narrower = 0;
  for (int k = 0; k < 10; ++k) {
    const double sd_mc = std::sqrt(S(k, k)), sd_laplace = std::sqrt(laplace.full_covariance(k, k));
    const double sd_wls = std::sqrt(C(k, k));
    // 400 draws: a standard deviation's sampling error is about 3.5 %.
    EXPECT_NEAR(sd_laplace / sd_mc, 1.0, 0.15) << "parameter " << k << ": Laplace " << sd_laplace << ", Monte Carlo "
                                               << sd_mc << ", WLS " << sd_wls;
    EXPECT_LE(sd_laplace, sd_wls * (1.0 + 1e-9)) << "parameter " << k;
    if (sd_laplace < 0.85 * sd_wls) ++narrower;
  }
  EXPECT_GE(narrower, 4) << "the prior should narrow several parameters here, or this test cannot tell";
}

}  // namespace
}  // namespace spacehil
