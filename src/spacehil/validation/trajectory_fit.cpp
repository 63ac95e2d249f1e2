#include "spacehil/validation/trajectory_fit.hpp"

#include <Eigen/QR>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace spacehil::validation {
namespace {

void check_samples(const std::vector<double>& t, std::size_t values, const std::string& what) {
  if (t.size() < 3) throw std::invalid_argument(what + ": need at least 3 samples, got " +
                                                std::to_string(t.size()));
  if (values != t.size())
    throw std::invalid_argument(what + ": " + std::to_string(values) + " values for " +
                                std::to_string(t.size()) + " sample times");
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i])) throw std::invalid_argument(what + ": time " + std::to_string(i) + " is not finite");
    if (i > 0 && !(t[i] > t[i - 1]))
      throw std::invalid_argument(what + ": sample times not strictly increasing at index " +
                                  std::to_string(i) + " (t = " + std::to_string(t[i]) + " s)");
  }
}

std::vector<double> column(const Eigen::MatrixXd& m, int j) {
  std::vector<double> c(static_cast<std::size_t>(m.rows()));
  for (Eigen::Index i = 0; i < m.rows(); ++i) c[static_cast<std::size_t>(i)] = m(i, j);
  return c;
}

}  // namespace

double estimate_noise_sigma(const std::vector<double>& y) {
  if (y.size() < 8) return 0.0;
  std::vector<double> d(y.size() - 3);
  for (std::size_t i = 0; i + 3 < y.size(); ++i) d[i] = y[i + 3] - 3.0 * y[i + 2] + 3.0 * y[i + 1] - y[i];
  auto median = [](std::vector<double> v) {
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
  };
  const double m = median(d);
  for (double& x : d) x = std::abs(x - m);
  // 1.4826 MAD = standard deviation for Gaussian data; var(third difference) = 20 sigma^2.
  return 1.482602218505602 * median(d) / std::sqrt(20.0);
}

// ---- cubic smoothing spline (Green & Silverman 1994, sections 2.3-2.4) ------------------------
// g: values at the knots, gamma: second derivatives (gamma_1 = gamma_n = 0). Q (n x n-2) and
// R (n-2 x n-2) as in G&S; the minimiser solves (R + lambda Q^T Q) gamma = Q^T y and
// g = y - lambda Q gamma.

namespace {
struct SplineSystem {
  Eigen::SparseMatrix<double> R, QtQ;
  Eigen::VectorXd Qty;
  std::vector<double> h;
};

void check_spline_input(const std::vector<double>& t, const std::vector<double>& y, double parameter,
                        const char* name) {
  check_samples(t, y.size(), "smoothing spline");
  if (!(parameter >= 0.0) || !std::isfinite(parameter))
    throw std::invalid_argument(std::string("smoothing spline: ") + name + " must be finite and >= 0");
  for (std::size_t i = 0; i < y.size(); ++i)
    if (!std::isfinite(y[i])) throw std::invalid_argument("smoothing spline: value " + std::to_string(i) + " is not finite");
}

// Entry (j + k, j) of Q, k = 0, 1, 2 (column j belongs to knot j + 1).
double q_entry(const std::vector<double>& h, int j, int k) {
  const double h0 = h[static_cast<std::size_t>(j)], h1 = h[static_cast<std::size_t>(j + 1)];
  return k == 0 ? 1.0 / h0 : (k == 1 ? -1.0 / h0 - 1.0 / h1 : 1.0 / h1);
}

// Row i of Q gamma: columns i-2, i-1, i of Q touch row i.
double q_gamma(const std::vector<double>& h, const Eigen::VectorXd& gamma, int i) {
  const int n = static_cast<int>(h.size()) + 1;
  double qg = 0.0;
  for (int j = std::max(0, i - 2); j <= std::min(n - 3, i); ++j) qg += q_entry(h, j, i - j) * gamma[j];
  return qg;
}

SplineSystem build_system(const std::vector<double>& t, const std::vector<double>& y) {
  const int n = static_cast<int>(t.size());
  const int m = n - 2;
  SplineSystem s;
  s.h.resize(static_cast<std::size_t>(n - 1));
  for (int i = 0; i + 1 < n; ++i) s.h[static_cast<std::size_t>(i)] = t[static_cast<std::size_t>(i + 1)] - t[static_cast<std::size_t>(i)];
  // Column j of Q (j = 0..m-1, knot j+1): rows j, j+1, j+2.
  auto q = [&](int j, int k) { return q_entry(s.h, j, k); };
  std::vector<Eigen::Triplet<double>> r, qq;
  r.reserve(static_cast<std::size_t>(3 * m));
  qq.reserve(static_cast<std::size_t>(5 * m));
  s.Qty.resize(m);
  for (int j = 0; j < m; ++j) {
    const double h0 = s.h[static_cast<std::size_t>(j)], h1 = s.h[static_cast<std::size_t>(j + 1)];
    r.emplace_back(j, j, (h0 + h1) / 3.0);
    if (j + 1 < m) {
      r.emplace_back(j, j + 1, h1 / 6.0);
      r.emplace_back(j + 1, j, h1 / 6.0);
    }
    s.Qty[j] = q(j, 0) * y[static_cast<std::size_t>(j)] + q(j, 1) * y[static_cast<std::size_t>(j + 1)] +
               q(j, 2) * y[static_cast<std::size_t>(j + 2)];
    // (Q^T Q)_{j,l} = sum over rows shared by columns j and l (|j - l| <= 2).
    for (int l = std::max(0, j - 2); l <= std::min(m - 1, j + 2); ++l) {
      double v = 0.0;
      for (int k = 0; k < 3; ++k) {
        const int row = j + k, kl = row - l;
        if (kl >= 0 && kl <= 2) v += q(j, k) * q(l, kl);
      }
      qq.emplace_back(j, l, v);
    }
  }
  s.R.resize(m, m);
  s.R.setFromTriplets(r.begin(), r.end());
  s.QtQ.resize(m, m);
  s.QtQ.setFromTriplets(qq.begin(), qq.end());
  return s;
}
}  // namespace

CubicSmoothingSpline::Fit CubicSmoothingSpline::fit_lambda(const std::vector<double>& t,
                                                           const std::vector<double>& y,
                                                           double lambda) {
  check_spline_input(t, y, lambda, "lambda");
  const SplineSystem s = build_system(t, y);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  const Eigen::SparseMatrix<double> A = s.R + lambda * s.QtQ;
  ldlt.compute(A);
  if (ldlt.info() != Eigen::Success) throw std::runtime_error("smoothing spline: factorisation failed");
  const Eigen::VectorXd gamma = ldlt.solve(s.Qty);
  const int n = static_cast<int>(t.size());
  t_ = t;
  g_ = y;
  gamma_.assign(static_cast<std::size_t>(n), 0.0);
  double rss = 0.0;
  for (int j = 0; j < n - 2; ++j) gamma_[static_cast<std::size_t>(j + 1)] = gamma[j];
  for (int i = 0; i < n; ++i) {  // g = y - lambda Q gamma
    const double r = lambda * q_gamma(s.h, gamma, i);
    g_[static_cast<std::size_t>(i)] = y[static_cast<std::size_t>(i)] - r;
    rss += r * r;
  }
  Fit f;
  f.lambda = lambda;
  f.rss = rss;
  f.iterations = 1;
  return f;
}

CubicSmoothingSpline::Fit CubicSmoothingSpline::fit(const std::vector<double>& t,
                                                    const std::vector<double>& y, double sigma,
                                                    double lambda_min) {
  check_spline_input(t, y, sigma, "noise sigma");
  check_spline_input(t, y, lambda_min, "lambda_min");
  const SplineSystem s = build_system(t, y);
  // lambda in units where R and lambda Q^T Q have comparable diagonals: lambda_0 ~ h^4.
  const double scale = s.R.diagonal().mean() / s.QtQ.diagonal().mean();
  const double target = static_cast<double>(y.size()) * sigma * sigma;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  Eigen::SparseMatrix<double> A = s.R + s.QtQ;
  ldlt.analyzePattern(A);
  const int n = static_cast<int>(t.size());
  auto rss_at = [&](double lambda, Eigen::VectorXd& gamma) {
    A = s.R + lambda * s.QtQ;
    ldlt.factorize(A);
    if (ldlt.info() != Eigen::Success) throw std::runtime_error("smoothing spline: factorisation failed");
    gamma = ldlt.solve(s.Qty);
    double rss = 0.0;
    for (int i = 0; i < n; ++i) {
      const double r = lambda * q_gamma(s.h, gamma, i);
      rss += r * r;
    }
    return rss;
  };
  // The residual grows monotonically with lambda: bisection on log10(lambda / scale).
  double lo = -6.0, hi = 14.0;
  Eigen::VectorXd gamma;
  int iterations = 0;
  double p = lo;
  if (rss_at(scale * std::pow(10.0, lo), gamma) >= target) {
    p = lo;
  } else if (rss_at(scale * std::pow(10.0, hi), gamma) <= target) {
    p = hi;
  } else {
    for (; iterations < 60 && hi - lo > 1e-4; ++iterations) {
      const double mid = 0.5 * (lo + hi);
      (rss_at(scale * std::pow(10.0, mid), gamma) < target ? lo : hi) = mid;
    }
    p = 0.5 * (lo + hi);
  }
  Fit f = fit_lambda(t, y, std::max(lambda_min, scale * std::pow(10.0, p)));
  f.target_rss = target;
  f.iterations = iterations + 2;
  return f;
}

int CubicSmoothingSpline::segment(double t) const {
  const auto it = std::upper_bound(t_.begin(), t_.end(), t);
  const int i = static_cast<int>(it - t_.begin()) - 1;
  return std::clamp(i, 0, static_cast<int>(t_.size()) - 2);
}

void CubicSmoothingSpline::evaluate_in(int i, double t, double& g, double& dg, double& ddg) const {
  const auto k = static_cast<std::size_t>(i);
  const double h = t_[k + 1] - t_[k];
  const double g0 = g_[k], g1 = g_[k + 1], c0 = gamma_[k], c1 = gamma_[k + 1];
  const double b = (g1 - g0) / h - h * (2.0 * c0 + c1) / 6.0;
  if (t < t_.front() || t > t_.back()) {  // natural spline: linear beyond the ends
    const bool left = t < t_.front();
    const double te = left ? t_.front() : t_.back();
    const double ge = left ? g0 : g1;
    const double slope = left ? b : b + c0 * h + 0.5 * (c1 - c0) * h;
    g = ge + slope * (t - te);
    dg = slope;
    ddg = 0.0;
    return;
  }
  const double s = t - t_[k];
  const double c = 0.5 * c0, d = (c1 - c0) / (6.0 * h);
  g = g0 + s * (b + s * (c + s * d));
  dg = b + s * (2.0 * c + 3.0 * d * s);
  ddg = c0 + (c1 - c0) * s / h;
}

void CubicSmoothingSpline::evaluate(double t, double& g, double& dg, double& ddg) const {
  evaluate_in(segment(t), t, g, dg, ddg);
}

// ---- polynomial -------------------------------------------------------------------------------

PolynomialTrajectory::PolynomialTrajectory(const std::vector<double>& t, const Eigen::MatrixXd& theta,
                                           int degree) {
  check_samples(t, static_cast<std::size_t>(theta.rows()), "polynomial fit");
  if (degree < 0 || degree >= static_cast<int>(t.size()))
    throw std::invalid_argument("polynomial fit: degree " + std::to_string(degree) +
                                " needs more than that many samples");
  if (theta.cols() < 1 || theta.cols() > kMaxJoints)
    throw std::invalid_argument("polynomial fit: 1.." + std::to_string(kMaxJoints) + " joints");
  if (!theta.allFinite()) throw std::invalid_argument("polynomial fit: joint angles not finite");
  n_ = static_cast<int>(theta.cols());
  t_mid_ = 0.5 * (t.front() + t.back());
  t_half_ = 0.5 * (t.back() - t.front());
  Eigen::MatrixXd V(static_cast<Eigen::Index>(t.size()), degree + 1);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double u = (t[i] - t_mid_) / t_half_;
    double p = 1.0;
    for (int k = 0; k <= degree; ++k, p *= u) V(static_cast<Eigen::Index>(i), k) = p;
  }
  coefficients_ = V.colPivHouseholderQr().solve(theta);
}

void PolynomialTrajectory::evaluate(double t, VectorJ& theta, VectorJ& dtheta, VectorJ& ddtheta) const {
  theta.setZero(n_);
  dtheta.setZero(n_);
  ddtheta.setZero(n_);
  const double u = (t - t_mid_) / t_half_;
  const int deg = degree();
  for (int j = 0; j < n_; ++j) {
    double p = 0.0, dp = 0.0, ddp = 0.0;  // Horner with derivatives
    for (int k = deg; k >= 0; --k) {
      ddp = ddp * u + 2.0 * dp;
      dp = dp * u + p;
      p = p * u + coefficients_(k, j);
    }
    theta[j] = p;
    dtheta[j] = dp / t_half_;
    ddtheta[j] = ddp / (t_half_ * t_half_);
  }
}

// ---- smoothing spline per joint ---------------------------------------------------------------

namespace {
// Quadratic least-squares extrapolation of `fit` samples at one end to `pad` new times.
void extrapolate_end(const std::vector<double>& t, const std::vector<double>& y, int fit, int pad,
                     bool front, bool rest, std::vector<double>& t_new, std::vector<double>& y_new) {
  const int n = static_cast<int>(t.size());
  fit = std::min(fit, n);
  const int i0 = front ? 0 : n - fit;
  const double ta = front ? t.front() : t.back();
  Eigen::MatrixXd V(fit, 3);
  Eigen::VectorXd b(fit);
  for (int k = 0; k < fit; ++k) {
    const double u = t[static_cast<std::size_t>(i0 + k)] - ta;
    V.row(k) << 1.0, u, u * u;
    b[k] = y[static_cast<std::size_t>(i0 + k)];
  }
  Eigen::Vector3d c = V.colPivHouseholderQr().solve(b);
  if (rest) c << (front ? y.front() : y.back()), 0.0, 0.0;
  const double dt = front ? t[1] - t[0] : t[static_cast<std::size_t>(n - 1)] - t[static_cast<std::size_t>(n - 2)];
  for (int k = pad; k >= 1; --k) {  // in time order
    const double u = front ? -k * dt : (pad + 1 - k) * dt;
    t_new.push_back(ta + u);
    y_new.push_back(c[0] + u * (c[1] + u * c[2]));
  }
}
}  // namespace

SmoothingSplineTrajectory::SmoothingSplineTrajectory(const std::vector<double>& t,
                                                     const Eigen::MatrixXd& theta,
                                                     const SplineOptions& o) {
  check_samples(t, static_cast<std::size_t>(theta.rows()), "smoothing spline");
  if (theta.cols() < 1 || theta.cols() > kMaxJoints)
    throw std::invalid_argument("smoothing spline: 1.." + std::to_string(kMaxJoints) + " joints");
  if (!o.sigma.empty() && o.sigma.size() != static_cast<std::size_t>(theta.cols()))
    throw std::invalid_argument("smoothing spline: one noise sigma per joint expected");
  if (!(o.cutoff_hz >= 0.0) || o.pad < 0 || o.pad_fit < 3)
    throw std::invalid_argument("smoothing spline: cutoff_hz >= 0, pad >= 0 and pad_fit >= 3 required");
  n_ = static_cast<int>(theta.cols());
  splines_.resize(static_cast<std::size_t>(n_));
  std::vector<double> spacing(t.size() - 1);
  for (std::size_t i = 0; i + 1 < t.size(); ++i) spacing[i] = t[i + 1] - t[i];
  std::nth_element(spacing.begin(), spacing.begin() + static_cast<std::ptrdiff_t>(spacing.size() / 2), spacing.end());
  const double D = spacing[spacing.size() / 2];
  const double lambda_min = o.cutoff_hz > 0.0 ? 1.0 / (D * std::pow(2.0 * std::acos(-1.0) * o.cutoff_hz, 4)) : 0.0;
  pad_mode_ = o.pad_mode;
  if (pad_mode_ == SplineOptions::Pad::Auto) {
    pad_mode_ = SplineOptions::Pad::Extrapolate;
    if (theta.rows() > 11) {
      Eigen::Index j_max = 0;  // the joint that moves most over the first ten samples
      (theta.row(10) - theta.row(0)).cwiseAbs().maxCoeff(&j_max);
      const double first = std::abs(theta(1, j_max) - theta(0, j_max));
      const double tenth = std::abs(theta(10, j_max) - theta(9, j_max));
      if (first < 0.5 * tenth) pad_mode_ = SplineOptions::Pad::Rest;
    }
  }
  for (int j = 0; j < n_; ++j) {
    const std::vector<double> y = column(theta, j);
    sigma_.push_back(o.sigma.empty() ? estimate_noise_sigma(y) : o.sigma[static_cast<std::size_t>(j)]);
    std::vector<double> tp, yp;
    const bool rest = pad_mode_ == SplineOptions::Pad::Rest;
    if (o.pad > 0) extrapolate_end(t, y, o.pad_fit, o.pad, true, rest, tp, yp);
    tp.insert(tp.end(), t.begin(), t.end());
    yp.insert(yp.end(), y.begin(), y.end());
    if (o.pad > 0) extrapolate_end(t, y, o.pad_fit, o.pad, false, rest, tp, yp);
    fits_.push_back(splines_[static_cast<std::size_t>(j)].fit(tp, yp, sigma_.back(), lambda_min));
  }
}

void SmoothingSplineTrajectory::evaluate(double t, VectorJ& theta, VectorJ& dtheta,
                                         VectorJ& ddtheta) const {
  theta.resize(n_);
  dtheta.resize(n_);
  ddtheta.resize(n_);
  const int seg = splines_.front().segment(t);  // the joints share their knots
  for (int j = 0; j < n_; ++j)
    splines_[static_cast<std::size_t>(j)].evaluate_in(seg, t, theta[j], dtheta[j], ddtheta[j]);
}

}  // namespace spacehil::validation
