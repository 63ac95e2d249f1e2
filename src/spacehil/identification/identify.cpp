#include "spacehil/identification/identify.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "spacehil/identification/consistent.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/validation/trajectory_fit.hpp"

namespace spacehil::identification {
namespace {

std::string fmt(double x, const char* f = "%.4g") {
  char buf[48];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

// Normal equations of the base regressor, per joint.
struct Normal {
  std::vector<Eigen::MatrixXd> A;  // Y_b,j^T Y_b,j (lower triangle accumulated)
  std::vector<Eigen::VectorXd> b;  // Y_b,j^T tau_j
  std::vector<double> c;           // tau_j^T tau_j
  std::size_t samples = 0;
};

// Residual sum of squares of joint j for base parameters th.
double rss(const Normal& ne, int j, const Eigen::VectorXd& th) {
  const auto J = static_cast<std::size_t>(j);
  return std::max(0.0, ne.c[J] - 2.0 * th.dot(ne.b[J]) + th.dot(ne.A[J] * th));
}

Eigen::VectorXd per_joint_rms(const Normal& ne, const Eigen::VectorXd& th) {
  const auto n = static_cast<int>(ne.A.size());
  Eigen::VectorXd r(n);
  for (int j = 0; j < n; ++j) r[j] = std::sqrt(rss(ne, j, th) / static_cast<double>(std::max<std::size_t>(1, ne.samples)));
  return r;
}

// x = A^-1 b with Jacobi scaling; also diag(A^-1) when wanted.
Eigen::VectorXd solve_scaled(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, Eigen::MatrixXd* inverse,
                             double* condition) {
  const Eigen::VectorXd d = A.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd As = d.asDiagonal() * A * d.asDiagonal();
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(As);
  const Eigen::VectorXd x = d.asDiagonal() * ldlt.solve(d.asDiagonal() * b);
  if (inverse) *inverse = d.asDiagonal() * ldlt.solve(Eigen::MatrixXd::Identity(As.rows(), As.cols())) * d.asDiagonal();
  if (condition) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(As, Eigen::EigenvaluesOnly);
    const double lo = es.eigenvalues().minCoeff(), hi = es.eigenvalues().maxCoeff();
    *condition = lo > 0.0 ? std::sqrt(hi / lo) : INFINITY;
  }
  return x;
}

}  // namespace

bool Estimate::physical() const {
  if (!valid) return false;
  for (double e : min_pseudo_inertia_eigenvalue)
    if (!(e > 0.0)) return false;
  return true;
}

FixedBaseModel prior_from_log(const io::RunLog& log) {
  if (log.scenario_yaml.empty())
    throw IdentificationError(log.path + ": the log holds no scenario (attribute scenario_yaml), so no prior model");
  const Scenario s = io::load_scenario_string(log.scenario_yaml, log.path + " (embedded scenario)");
  FixedBaseModel m;
  m.arm = s.system.arm;
  m.R_ine_base = s.testbed.R_world_base;
  m.gravity_ine = s.testbed.gravity_world;
  return m;
}

MeasuredTrajectory prepare_log(const io::RunLog& log, int n_joints, const PrepareOptions& o) {
  if (!log.has("tau_measured"))
    throw IdentificationError(log.path + ": no joint torques (dataset tau_measured missing): nothing to identify from");
  if (!log.has("theta_measured")) throw IdentificationError(log.path + ": dataset theta_measured missing");
  const Eigen::MatrixXd& theta = log.array("theta_measured");
  const Eigen::MatrixXd& tau = log.array("tau_measured");
  if (theta.cols() != n_joints)
    throw IdentificationError(log.path + ": theta_measured has " + std::to_string(theta.cols()) +
                              " joints, the prior model " + std::to_string(n_joints));
  if (tau.rows() == 0 || tau.cwiseAbs().maxCoeff() == 0.0)
    throw IdentificationError(log.path + ": tau_measured is zero throughout: the robot reported no joint torques "
                              "(the ideal test-bed has no torque sensors; record on the MuJoCo test-bed or a real iiwa)");
  std::vector<double> period = log.has("period") ? log.scalar("period") : std::vector<double>{};
  return prepare_arrays(log.path, log.scalar("t"), theta, tau, period, o);
}

MeasuredTrajectory prepare_arrays(const std::string& source, const std::vector<double>& t,
                                  const Eigen::MatrixXd& theta, const Eigen::MatrixXd& tau,
                                  const std::vector<double>& period, const PrepareOptions& o) {
  const auto N = static_cast<Eigen::Index>(t.size());
  const auto n = static_cast<int>(theta.cols());
  if (theta.rows() != N || tau.rows() != N || tau.cols() != n)
    throw IdentificationError(source + ": theta (" + std::to_string(theta.rows()) + " x " + std::to_string(n) +
                              ") and tau (" + std::to_string(tau.rows()) + " x " + std::to_string(tau.cols()) +
                              ") do not match " + std::to_string(N) + " time samples");
  if (!theta.allFinite()) throw IdentificationError(source + ": theta_measured holds NaN or Inf");
  if (!tau.allFinite()) throw IdentificationError(source + ": tau_measured holds NaN or Inf");
  const double duration = N > 1 ? t.back() - t.front() : 0.0;
  if (N < 10 || duration < o.min_duration)
    throw IdentificationError(source + ": too short: " + fmt(duration) + " s (" + std::to_string(N) +
                              " samples) of data, identification needs at least " + fmt(o.min_duration) + " s");
  double largest = 0.0;
  for (int j = 0; j < n; ++j) largest = std::max(largest, theta.col(j).maxCoeff() - theta.col(j).minCoeff());
  if (largest < o.min_motion)
    throw IdentificationError(source + ": the arm did not move (largest joint range " + fmt(largest) +
                              " rad, less than " + fmt(o.min_motion) +
                              " rad): at rest the torques show only some gravity parameters, no inertia");
  if (tau.cwiseAbs().maxCoeff() == 0.0)
    throw IdentificationError(source + ": the joint torques are zero throughout: the robot reported none");
  const validation::SmoothingSplineTrajectory spline(t, theta, validation::SplineOptions{});
  MeasuredTrajectory m;
  m.source = source;
  m.noise_sigma = spline.sigma();
  const int stride = std::max(1, o.stride);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index k = 0; k < N; k += stride) {
    const double tk = t[static_cast<std::size_t>(k)];
    if (tk - t.front() < o.trim || t.back() - tk < o.trim) continue;
    keep.push_back(k);
  }
  const auto M = static_cast<Eigen::Index>(keep.size());
  m.q.resize(M, n);
  m.dq.resize(M, n);
  m.ddq.resize(M, n);
  m.tau.resize(M, n);
  VectorJ a, b, c;
  for (Eigen::Index i = 0; i < M; ++i) {
    const Eigen::Index k = keep[static_cast<std::size_t>(i)];
    const double h = static_cast<std::size_t>(k) < period.size() ? period[static_cast<std::size_t>(k)] : 0.0;
    const double te = t[static_cast<std::size_t>(k)] - o.window_fraction * (std::isfinite(h) ? h : 0.0);
    spline.evaluate(te, a, b, c);
    m.t.push_back(te);
    m.q.row(i) = a.transpose();
    m.dq.row(i) = b.transpose();
    m.ddq.row(i) = c.transpose();
    m.tau.row(i) = tau.row(k);
  }
  return m;
}

Arm arm_with_parameters(const Arm& prior, const Eigen::VectorXd& full) {
  Arm a = prior;
  set_inertial_parameters(a, full.head(10 * prior.n));
  return a;
}

TorquePrediction predict_torques(const FixedBaseModel& model, const Eigen::VectorXd& full,
                                 const MeasuredTrajectory& data, const RegressorOptions& options) {
  const int n = model.arm.n;
  Data d(model);
  Eigen::MatrixXd Y(n, regressor_columns(n, options));
  TorquePrediction p;
  const Eigen::Index N = data.q.rows();
  p.tau_model.resize(N, n);
  for (Eigen::Index k = 0; k < N; ++k) {
    const VectorJ q = data.q.row(k).transpose(), dq = data.dq.row(k).transpose(), ddq = data.ddq.row(k).transpose();
    joint_torque_regressor(model, d, q, dq, ddq, Y, options);
    p.tau_model.row(k) = (Y * full).transpose();
  }
  const Eigen::MatrixXd e = p.tau_model - data.tau;
  p.rms.resize(n);
  p.max_abs.resize(n);
  for (int j = 0; j < n; ++j) {
    p.rms[j] = N ? std::sqrt(e.col(j).squaredNorm() / static_cast<double>(N)) : 0.0;
    p.max_abs[j] = N ? e.col(j).cwiseAbs().maxCoeff() : 0.0;
  }
  return p;
}

IdentificationResult identify(const FixedBaseModel& prior, const std::vector<MeasuredTrajectory>& data,
                              const IdentifyOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  IdentificationResult r;
  r.prior = prior;
  const int n = prior.arm.n;
  if (data.empty()) throw IdentificationError("no trajectories to identify from");
  r.base = base_parameters(prior, o.regressor, o.base_samples);
  const int p = r.base.columns, nb = r.base.rank;
  // Names.
  static const char* link_names[10] = {"m", "mx", "my", "mz", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz"};
  static const char* friction_names[3] = {"fv", "fc", "fo"};
  for (int i = 0; i < n; ++i)
    for (const char* s : link_names) r.full_names.push_back(std::string(s) + std::to_string(i + 1));
  if (o.regressor.friction)
    for (int j = 0; j < n; ++j)
      for (const char* s : friction_names) r.full_names.push_back(std::string(s) + std::to_string(j + 1));
  for (int k = 0; k < nb; ++k) {
    std::string name = r.full_names[static_cast<std::size_t>(r.base.independent[static_cast<std::size_t>(k)])];
    int terms = 0;
    for (int l = 0; l < p - nb; ++l) {
      const double bkl = r.base.beta(k, l);
      if (bkl == 0.0) continue;
      if (++terms <= 2)
        name += (bkl > 0 ? " +" : " -") + fmt(std::abs(bkl), "%.3g") + " " +
                r.full_names[static_cast<std::size_t>(r.base.dependent[static_cast<std::size_t>(l)])];
    }
    if (terms > 2) name += " ...";
    r.base_names.push_back(name);
  }
  r.prior_full = Eigen::VectorXd::Zero(p);
  r.prior_full.head(10 * n) = inertial_parameters(prior.arm);
  r.prior_base = r.base.base(r.prior_full);

  // One pass over the data: per-joint normal equations of the base regressor.
  Normal ne;
  ne.A.assign(static_cast<std::size_t>(n), Eigen::MatrixXd::Zero(nb, nb));
  ne.b.assign(static_cast<std::size_t>(n), Eigen::VectorXd::Zero(nb));
  ne.c.assign(static_cast<std::size_t>(n), 0.0);
  Data d(prior);
  Eigen::MatrixXd Y(n, p), Yb(n, nb);
  for (const MeasuredTrajectory& m : data) {
    if (m.q.cols() != n)
      throw IdentificationError(m.source + ": " + std::to_string(m.q.cols()) + " joints, the prior model " + std::to_string(n));
    for (Eigen::Index k = 0; k < m.q.rows(); ++k) {
      const VectorJ q = m.q.row(k).transpose(), dq = m.dq.row(k).transpose(), ddq = m.ddq.row(k).transpose();
      joint_torque_regressor(prior, d, q, dq, ddq, Y, o.regressor);
      r.base.reduce(Y, Yb);
      for (int j = 0; j < n; ++j) {
        const auto J = static_cast<std::size_t>(j);
        ne.A[J].selfadjointView<Eigen::Lower>().rankUpdate(Yb.row(j).transpose());
        ne.b[J] += Yb.row(j).transpose() * m.tau(k, j);
        ne.c[J] += m.tau(k, j) * m.tau(k, j);
      }
    }
    ne.samples += static_cast<std::size_t>(m.q.rows());
  }
  for (auto& A : ne.A) A = A.selfadjointView<Eigen::Lower>();
  r.samples = ne.samples;
  const double rows = static_cast<double>(ne.samples) * n;
  if (rows < 2.0 * nb)
    throw IdentificationError("too few samples: " + std::to_string(ne.samples) + " time samples (" +
                              std::to_string(static_cast<long>(rows)) + " torque values) for " + std::to_string(nb) +
                              " base parameters");
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nb, nb);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(nb);
  for (int j = 0; j < n; ++j) {
    A += ne.A[static_cast<std::size_t>(j)];
    b += ne.b[static_cast<std::size_t>(j)];
  }
  // A trajectory that leaves some base parameters unexcited: the scaled regressor is singular.
  Eigen::MatrixXd A_inv;
  const Eigen::VectorXd th_ols = solve_scaled(A, b, &A_inv, &r.condition_number);
  if (!(r.condition_number < 1e8))
    throw IdentificationError("the trajectories do not excite every base parameter (condition number of the "
                              "scaled base regressor " + fmt(r.condition_number) +
                              "): use an excitation trajectory (spacehil excite)");

  const Eigen::MatrixXd KKt = r.base.K * r.base.K.transpose();
  const Eigen::LDLT<Eigen::MatrixXd> kkt(KKt);
  const auto fill = [&](Estimate& e, const Eigen::VectorXd& th, const Eigen::MatrixXd& cov) {
    e.valid = true;
    e.base = th;
    e.covariance = cov;
    if (cov.size()) e.base_std = cov.diagonal().cwiseMax(0.0).cwiseSqrt();
    if (e.full.size() == 0) e.full = r.prior_full + r.base.K.transpose() * kkt.solve(th - r.prior_base);
    e.rms = per_joint_rms(ne, th);
    e.min_pseudo_inertia_eigenvalue.clear();
    for (int i = 0; i < n; ++i)
      e.min_pseudo_inertia_eigenvalue.push_back(pseudo_inertia_min_eigenvalue(e.full.segment<10>(10 * i)));
  };
  // OLS, pooled noise.
  double rss_total = 0.0;
  r.sigma.resize(n);
  for (int j = 0; j < n; ++j) {
    const double rj = rss(ne, j, th_ols);
    rss_total += rj;
    r.sigma[j] = std::sqrt(rj / std::max(1.0, static_cast<double>(ne.samples) - static_cast<double>(nb) / n));
  }
  const double s2 = rss_total / std::max(1.0, rows - nb);
  fill(r.ols, th_ols, s2 * A_inv);
  // WLS with the per-joint noise (a joint whose residual is zero gets the smallest nonzero one).
  double smallest = INFINITY;
  for (int j = 0; j < n; ++j)
    if (r.sigma[j] > 0.0) smallest = std::min(smallest, r.sigma[j]);
  if (!std::isfinite(smallest)) smallest = 1.0;
  Eigen::MatrixXd Aw = Eigen::MatrixXd::Zero(nb, nb);
  Eigen::VectorXd bw = Eigen::VectorXd::Zero(nb);
  for (int j = 0; j < n; ++j) {
    const double w = 1.0 / std::pow(std::max(r.sigma[j], smallest), 2);
    Aw += w * ne.A[static_cast<std::size_t>(j)];
    bw += w * ne.b[static_cast<std::size_t>(j)];
  }
  Eigen::MatrixXd Aw_inv;
  const Eigen::VectorXd th_wls = solve_scaled(Aw, bw, &Aw_inv, nullptr);
  fill(r.wls, th_wls, Aw_inv);

  if (o.consistent) {
    ConsistentProblem cp;
    cp.n = n;
    cp.regressor = o.regressor;
    cp.K = r.base.K;
    cp.A = Aw;
    cp.b = bw;
    cp.prior_full = r.prior_full;
    cp.prior_weight = o.prior_weight;
    cp.prior_length = o.prior_length;
    cp.max_iterations = o.max_iterations;
    const ConsistentSolution cs = solve_consistent(cp);
    r.consistent.full = cs.full;
    // Standard deviations: the Laplace approximation at the estimate (data + prior); where the
    // constraint is active it narrows them further, which a linearised covariance cannot show.
    fill(r.consistent, r.base.K * cs.full, r.base.K * cs.full_covariance * r.base.K.transpose());
    r.ceres_iterations = cs.iterations;
    r.ceres_converged = cs.converged;
    r.ceres_report = cs.report;
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string summary_table(const IdentificationResult& r) {
  std::ostringstream s;
  s << "identification: " << r.samples << " samples, " << r.base.rank << " base parameters of " << r.base.columns
    << ", condition number " << fmt(r.condition_number) << ", " << fmt(r.seconds, "%.2f") << " s\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-34s %11s %11s %9s %11s %9s %11s %9s\n", "base parameter", "prior", "OLS", "+-",
                "WLS", "+-", "consistent", "+-");
  s << line;
  for (int k = 0; k < r.base.rank; ++k) {
    std::string name = r.base_names[static_cast<std::size_t>(k)];
    if (name.size() > 34) name = name.substr(0, 31) + "...";
    const bool c = r.consistent.valid;
    std::snprintf(line, sizeof line, "%-34s %11.4g %11.4g %9.2g %11.4g %9.2g %11.4g %9.2g\n", name.c_str(),
                  r.prior_base[k], r.ols.base[k], r.ols.base_std[k], r.wls.base[k], r.wls.base_std[k],
                  c ? r.consistent.base[k] : NAN, c ? r.consistent.base_std[k] : NAN);
    s << line;
  }
  s << "torque residual RMS per joint [N m] (identification data):\n";
  const auto row = [&](const char* name, const Eigen::VectorXd& v) {
    s << "  " << name;
    for (Eigen::Index j = 0; j < v.size(); ++j) s << ' ' << fmt(v[j], "%8.3f");
    s << '\n';
  };
  row("OLS       ", r.ols.rms);
  row("WLS       ", r.wls.rms);
  if (r.consistent.valid) row("consistent", r.consistent.rms);
  const auto phys = [&](const char* name, const Estimate& e) {
    if (!e.valid) return;
    s << "  " << name << (e.physical() ? " physical" : " NOT physical") << " (smallest pseudo-inertia eigenvalue per link:";
    for (double v : e.min_pseudo_inertia_eigenvalue) s << ' ' << fmt(v, "%.2g");
    s << ")\n";
  };
  s << "physical consistency (LS: the prior-nearest arm with those base parameters):\n";
  phys("OLS       ", r.ols);
  phys("WLS       ", r.wls);
  phys("consistent", r.consistent);
  if (!r.ceres_report.empty()) {
    s << "  Ceres: " << r.ceres_report << '\n';
    if (!r.ceres_converged)
      s << "  warning: the consistent estimate stopped at its iteration limit, not at a "
           "tolerance: compare its torque residuals with WLS's above\n";
  }
  return s.str();
}

}  // namespace spacehil::identification
