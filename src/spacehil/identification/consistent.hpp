#pragma once
// The physically consistent estimate (identify.hpp, step 4). Internal to identification/.
#include <Eigen/Core>
#include <string>

#include "spacehil/dynamics/regressor.hpp"

namespace spacehil::identification {

// The log-Cholesky parameters x (alpha, d1, d2, d3, s12, s23, s13, t1, t2, t3) of a pseudo-inertia
// J = U U^T, U = e^alpha [e^d1 s12 s13 t1; 0 e^d2 s23 t2; 0 0 e^d3 t3; 0 0 0 1]
// (Rucker & Wensing 2022): every x gives a positive-definite J, every positive-definite J one x.
Vector10d log_cholesky_from_parameters(const Vector10d& pi);  // J made positive definite first
Vector10d parameters_from_log_cholesky(const Vector10d& x);

struct ConsistentProblem {
  int n = 0;
  RegressorOptions regressor;
  Eigen::MatrixXd K;          // r x p: base = K full
  Eigen::MatrixXd A;          // r x r: Y_b^T W Y_b
  Eigen::VectorXd b;          // r:     Y_b^T W tau
  Eigen::VectorXd prior_full;  // p
  double prior_weight = 1.0;
  double prior_length = 0.1;
  int max_iterations = 200;
};

struct ConsistentSolution {
  Eigen::VectorXd full;
  // p x p: the covariance of `full` by the Laplace approximation at the estimate (the inverse
  // Gauss-Newton Hessian of data + prior in log-Cholesky coordinates, mapped to full parameters).
  Eigen::MatrixXd full_covariance;
  int iterations = 0;
  bool converged = false;
  std::string report;
};

ConsistentSolution solve_consistent(const ConsistentProblem& problem);

}  // namespace spacehil::identification
