#include "spacehil/identification/consistent.hpp"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <memory>
#include <vector>

namespace spacehil::identification {
namespace {

// Pseudo-inertia J = U U^T of log-Cholesky x (Rucker & Wensing 2022), any scalar type (double or
// Jet): the 10 distinct entries J00 J01 J02 J03 J11 J12 J13 J22 J23 J33.
template <class T>
void log_cholesky_pseudo_inertia(const T* x, T* J) {
  using std::exp;
  const T ea = exp(x[0]);
  const T u00 = ea * exp(x[1]), u11 = ea * exp(x[2]), u22 = ea * exp(x[3]);
  const T u01 = ea * x[4], u12 = ea * x[5], u02 = ea * x[6];
  const T u03 = ea * x[7], u13 = ea * x[8], u23 = ea * x[9], u33 = ea;
  // J_ij = sum_k U_ik U_jk over k >= max(i, j) (U upper triangular).
  J[0] = u00 * u00 + u01 * u01 + u02 * u02 + u03 * u03;
  J[1] = u01 * u11 + u02 * u12 + u03 * u13;
  J[2] = u02 * u22 + u03 * u23;
  J[3] = u03 * u33;
  J[4] = u11 * u11 + u12 * u12 + u13 * u13;
  J[5] = u12 * u22 + u13 * u23;
  J[6] = u13 * u33;
  J[7] = u22 * u22 + u23 * u23;
  J[8] = u23 * u33;
  J[9] = u33 * u33;
}

// pi (10) of log-Cholesky x: J = [S h; h^T m] with S the second moment, I = tr(S) 1 - S.
template <class T>
void log_cholesky_map(const T* x, T* pi) {
  T J[10];
  log_cholesky_pseudo_inertia(x, J);
  const T tr = J[0] + J[4] + J[7];
  pi[0] = J[9];
  pi[1] = J[3];
  pi[2] = J[6];
  pi[3] = J[8];
  pi[4] = tr - J[0];
  pi[5] = -J[1];
  pi[6] = -J[2];
  pi[7] = tr - J[4];
  pi[8] = -J[5];
  pi[9] = tr - J[7];
}

// d pi / d x of one link (10 x 10), by forward-mode differentiation of the map.
Eigen::Matrix<double, 10, 10> log_cholesky_jacobian(const Vector10d& x) {
  using Jet = ceres::Jet<double, 10>;
  Jet xj[10], pj[10];
  for (int k = 0; k < 10; ++k) xj[k] = Jet(x[k], k);
  log_cholesky_map(xj, pj);
  Eigen::Matrix<double, 10, 10> d;
  for (int k = 0; k < 10; ++k) d.row(k) = pj[k].v.transpose();
  return d;
}

// The prior as a regulariser: a Gaussian on the log-Cholesky coordinates about the prior's,
//   sum_k ((x_k - x0_k) / s_k)^2,  s = 1 for alpha, d1..d3 (logarithms: relative changes),
//   s = l for the shears and t (lengths: t is the CoM, s_ij / e^d the spread's shape),
// a smooth sum of squares (what Gauss-Newton wants; a divergence such as the log-det one is not
// one) that grows without bound as a body approaches a singular pseudo-inertia, so the estimate
// stays strictly physical.
struct PriorResidual {
  Vector10d x0;
  double w = 1.0, l = 0.1;
  template <class T>
  bool operator()(const T* x, T* r) const {
    for (int k = 0; k < 10; ++k) r[k] = T(w) * (x[k] - T(x0[k])) / T(k < 4 ? 1.0 : l);
    return true;
  }
};

// ||M full - e||^2 with full = [pi(x_1) .. pi(x_n), friction]: the weighted torque residual up
// to a constant (M = L^T D^-1 K, e = L^-1 D b, D A D = L L^T, D the column scaling).
class DataResidual final : public ceres::CostFunction {
 public:
  DataResidual(Eigen::MatrixXd M, Eigen::VectorXd e, int n, int n_friction)
      : M_(std::move(M)), e_(std::move(e)), n_(n), nf_(n_friction) {
    set_num_residuals(static_cast<int>(M_.rows()));
    for (int i = 0; i < n_; ++i) mutable_parameter_block_sizes()->push_back(10);
    if (nf_ > 0) mutable_parameter_block_sizes()->push_back(nf_);
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const Eigen::Index r = M_.rows();
    Eigen::VectorXd full(10 * n_ + nf_);
    std::vector<Eigen::Matrix<double, 10, 10>> dpi(static_cast<std::size_t>(n_));
    for (int i = 0; i < n_; ++i) {
      const Eigen::Map<const Vector10d> xi(x[i]);
      log_cholesky_map(xi.data(), full.data() + 10 * i);
      dpi[static_cast<std::size_t>(i)] = log_cholesky_jacobian(xi);
    }
    for (int k = 0; k < nf_; ++k) full[10 * n_ + k] = x[n_][k];
    Eigen::Map<Eigen::VectorXd>(residuals, r) = M_ * full - e_;
    if (jacobians) {
      for (int i = 0; i < n_; ++i) {
        if (!jacobians[i]) continue;
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 10, Eigen::RowMajor>> Ji(jacobians[i], r, 10);
        Ji = M_.middleCols<10>(10 * i) * dpi[static_cast<std::size_t>(i)];
      }
      if (nf_ > 0 && jacobians[n_]) {
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> Jf(jacobians[n_], r, nf_);
        Jf = M_.rightCols(nf_);
      }
    }
    return true;
  }

 private:
  Eigen::MatrixXd M_;
  Eigen::VectorXd e_;
  int n_, nf_;
};

}  // namespace

Vector10d parameters_from_log_cholesky(const Vector10d& x) {
  Vector10d pi;
  log_cholesky_map(x.data(), pi.data());
  return pi;
}

Vector10d log_cholesky_from_parameters(const Vector10d& pi) {
  Matrix4d J = pseudo_inertia(pi);
  // A prior that is not physical (or only just) starts from a positive-definite pseudo-inertia
  // near it: eigenvalues raised to a fraction of the largest. A physical one is kept as it is
  // (its spread's eigenvalues, in kg m^2, are often well below 1 % of its mass in kg).
  Eigen::SelfAdjointEigenSolver<Matrix4d> es(J);
  const double largest = std::max(1e-12, es.eigenvalues().maxCoeff());
  const double floor = 1e-2 * largest;
  if (es.eigenvalues().minCoeff() <= 1e-9 * largest) {
    const Eigen::Vector4d ev = es.eigenvalues().cwiseMax(floor);
    J = es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
  }
  // Upper Cholesky J = U U^T from the lower one of the reversed matrix.
  Matrix4d P = Matrix4d::Zero();
  for (int k = 0; k < 4; ++k) P(k, 3 - k) = 1.0;
  const Matrix4d L = Eigen::LLT<Matrix4d>(P * J * P).matrixL();
  const Matrix4d U = P * L * P;
  const double ea = U(3, 3);
  Vector10d x;
  x << std::log(ea), std::log(U(0, 0) / ea), std::log(U(1, 1) / ea), std::log(U(2, 2) / ea), U(0, 1) / ea,
      U(1, 2) / ea, U(0, 2) / ea, U(0, 3) / ea, U(1, 3) / ea, U(2, 3) / ea;
  return x;
}

namespace {

// The prior residual's weights w / s_k (PriorResidual) of one link.
Vector10d res_weights(const ConsistentProblem& pr) {
  const double w = std::sqrt(std::max(0.0, pr.prior_weight));
  Vector10d r;
  for (int k = 0; k < 10; ++k) r[k] = w / (k < 4 ? 1.0 : pr.prior_length);
  return r;
}

// Cov(full) = D H^-1 D^T, H = (M D)^T (M D) + P^T P: M D the data residual's Jacobian in x
// (M^T M = K^T A K, the weighted normal matrix), P the prior's (diagonal); D = d full / d x.
// The friction block has no prior: where the data does not fix it, H is singular there and the
// pseudo-inverse leaves those directions out.
Eigen::MatrixXd laplace_covariance(const Eigen::MatrixXd& M, const std::vector<Vector10d>& x, int nf,
                                   const Vector10d& prior_w) {
  const auto n = static_cast<int>(x.size());
  const int p = 10 * n + nf;
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(p, p);
  for (int i = 0; i < n; ++i) D.block<10, 10>(10 * i, 10 * i) = log_cholesky_jacobian(x[static_cast<std::size_t>(i)]);
  if (nf > 0) D.bottomRightCorner(nf, nf).setIdentity();
  const Eigen::MatrixXd J = M * D;
  Eigen::MatrixXd H = J.transpose() * J;
  for (int i = 0; i < n; ++i) H.diagonal().segment<10>(10 * i) += prior_w.cwiseAbs2();
  const Eigen::MatrixXd H_inv = H.completeOrthogonalDecomposition().pseudoInverse();
  return D * H_inv * D.transpose();
}

}  // namespace

ConsistentSolution solve_consistent(const ConsistentProblem& pr) {
  const int n = pr.n;
  const auto p = static_cast<int>(pr.K.cols());
  const int nf = p - 10 * n;
  // Column scaling keeps the Cholesky of the normal equations well conditioned.
  Eigen::VectorXd dsc = pr.A.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd As = dsc.asDiagonal() * pr.A * dsc.asDiagonal();
  Eigen::LLT<Eigen::MatrixXd> llt(As);
  Eigen::MatrixXd L = llt.matrixL();
  if (llt.info() != Eigen::Success) {  // singular data: regularise the factor slightly
    L = Eigen::LLT<Eigen::MatrixXd>(As + 1e-10 * Eigen::MatrixXd::Identity(As.rows(), As.cols())).matrixL();
  }
  const Eigen::MatrixXd M = L.transpose() * dsc.cwiseInverse().asDiagonal() * pr.K;
  const Eigen::VectorXd e = L.triangularView<Eigen::Lower>().solve(dsc.asDiagonal() * pr.b);

  std::vector<Vector10d> x(static_cast<std::size_t>(n));
  Eigen::VectorXd f = nf > 0 ? Eigen::VectorXd(pr.prior_full.tail(nf)) : Eigen::VectorXd();
  ceres::Problem problem;
  std::vector<double*> blocks;
  for (int i = 0; i < n; ++i) {
    x[static_cast<std::size_t>(i)] = log_cholesky_from_parameters(pr.prior_full.segment<10>(10 * i));
    blocks.push_back(x[static_cast<std::size_t>(i)].data());
  }
  if (nf > 0) blocks.push_back(f.data());
  problem.AddResidualBlock(new DataResidual(M, e, n, nf), nullptr, blocks);
  for (int i = 0; i < n; ++i) {
    auto* res = new PriorResidual;
    res->x0 = x[static_cast<std::size_t>(i)];  // the prior (raised off the boundary)
    res->w = std::sqrt(std::max(0.0, pr.prior_weight));
    res->l = pr.prior_length;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PriorResidual, 10, 10>(res), nullptr,
                             x[static_cast<std::size_t>(i)].data());
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = pr.max_iterations;
  so.function_tolerance = 1e-8;  // relative change of the cost
  so.gradient_tolerance = 1e-10;
  so.parameter_tolerance = 1e-10;
  so.logging_type = ceres::SILENT;
  so.num_threads = 1;
  // Dogleg, monotone: Levenberg-Marquardt crept along the log-Cholesky valleys (step quality
  // ~0.25 for hundreds of iterations) and stopped at its limit; dogleg's Gauss-Newton steps
  // reach the function tolerance in tens of iterations at a lower cost (docs/identification.md).
  so.trust_region_strategy_type = ceres::DOGLEG;
  so.use_nonmonotonic_steps = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  ConsistentSolution s;
  s.full_covariance = laplace_covariance(M, x, nf, res_weights(pr));
  s.full.resize(p);
  for (int i = 0; i < n; ++i) s.full.segment<10>(10 * i) = parameters_from_log_cholesky(x[static_cast<std::size_t>(i)]);
  if (nf > 0) s.full.tail(nf) = f;
  s.iterations = static_cast<int>(summary.iterations.size());
  s.converged = summary.termination_type == ceres::CONVERGENCE;
  s.report = summary.BriefReport();
  return s;
}

}  // namespace spacehil::identification
