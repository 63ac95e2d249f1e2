#include "spacehil/campaign/distributions.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace spacehil::campaign {
namespace {

std::string num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

void need_finite(double x, const char* what) {
  if (!std::isfinite(x)) throw std::invalid_argument(std::string(what) + " must be finite");
}

void need_interval(double low, double high) {
  need_finite(low, "low");
  need_finite(high, "high");
  if (!(low < high)) throw std::invalid_argument("low must be < high, got low " + num(low) + ", high " + num(high));
}

}  // namespace

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

double normal_quantile(double u) {
  if (!(u > 0.0 && u < 1.0)) {
    if (u == 0.0) return -HUGE_VAL;
    if (u == 1.0) return HUGE_VAL;
    return std::nan("");
  }
  // P. J. Acklam, "An algorithm for computing the inverse normal cumulative distribution
  // function" (2003): relative error < 1.15e-9 before the refinement below.
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00, 2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
  constexpr double p_low = 0.02425, p_high = 1.0 - p_low;
  double x;
  if (u < p_low) {
    const double q = std::sqrt(-2.0 * std::log(u));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  } else if (u <= p_high) {
    const double q = u - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  } else {
    const double q = std::sqrt(-2.0 * std::log1p(-u));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  // One step of Halley's method on Phi(x) - u (Acklam's own refinement). In the upper half the
  // residual is taken on the complements, (1 - u) - Q(x), where erfc keeps its digits.
  const double e = u > 0.5 ? (1.0 - u) - 0.5 * std::erfc(x / std::numbers::sqrt2)
                           : 0.5 * std::erfc(-x / std::numbers::sqrt2) - u;
  const double s = e * std::sqrt(2.0 * std::numbers::pi) * std::exp(0.5 * x * x);
  return x - s / (1.0 + 0.5 * x * s);
}

const char* to_string(DistKind k) {
  switch (k) {
    case DistKind::Uniform: return "uniform";
    case DistKind::Normal: return "normal";
    case DistKind::TruncatedNormal: return "truncated_normal";
    case DistKind::LogNormal: return "log_normal";
    case DistKind::Choice: return "choice";
    case DistKind::CorrelatedNormal: return "correlated_normal";
  }
  return "?";
}

int Distribution::dimensions() const {
  return kind == DistKind::CorrelatedNormal ? static_cast<int>(mean_vector.size()) : 1;
}

void Distribution::sample(const double* u, double* out) const {
  switch (kind) {
    case DistKind::Uniform:
      out[0] = low + (high - low) * u[0];
      return;
    case DistKind::Normal:
      out[0] = mean + std * normal_quantile(u[0]);
      return;
    case DistKind::TruncatedNormal: {
      const double pa = normal_cdf((low - mean) / std), pb = normal_cdf((high - mean) / std);
      const double x = mean + std * normal_quantile(pa + u[0] * (pb - pa));
      out[0] = std::clamp(x, low, high);  // rounding at a bound stays inside it
      return;
    }
    case DistKind::LogNormal:
      out[0] = std::exp(mean + std * normal_quantile(u[0]));
      return;
    case DistKind::Choice: {
      const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), u[0]);
      const auto k = std::min<std::size_t>(static_cast<std::size_t>(it - cumulative.begin()),
                                           values.size() - 1);
      out[0] = values[k];
      return;
    }
    case DistKind::CorrelatedNormal: {
      const Eigen::Index n = mean_vector.size();
      Eigen::VectorXd z(n);
      for (Eigen::Index i = 0; i < n; ++i) z[i] = normal_quantile(u[i]);
      const Eigen::VectorXd x = mean_vector + cholesky_L.triangularView<Eigen::Lower>() * z;
      for (Eigen::Index i = 0; i < n; ++i) out[i] = x[i];
      return;
    }
  }
}

Distribution uniform(double low, double high) {
  need_interval(low, high);
  Distribution d;
  d.kind = DistKind::Uniform;
  d.low = low;
  d.high = high;
  return d;
}

Distribution normal(double mean, double std) {
  need_finite(mean, "mean");
  need_finite(std, "std");
  if (!(std > 0.0)) throw std::invalid_argument("std must be > 0, got " + num(std));
  Distribution d;
  d.kind = DistKind::Normal;
  d.mean = mean;
  d.std = std;
  return d;
}

Distribution truncated_normal(double mean, double std, double low, double high) {
  Distribution d = normal(mean, std);
  need_interval(low, high);
  if (!(normal_cdf((high - mean) / std) - normal_cdf((low - mean) / std) > 1e-12))
    throw std::invalid_argument("[low, high] holds no probability mass of N(mean, std^2) (more than 7 std from the mean)");
  d.kind = DistKind::TruncatedNormal;
  d.low = low;
  d.high = high;
  return d;
}

Distribution log_normal(double mu, double sigma) {
  need_finite(mu, "mu");
  need_finite(sigma, "sigma");
  if (!(sigma > 0.0)) throw std::invalid_argument("sigma must be > 0, got " + num(sigma));
  Distribution d;
  d.kind = DistKind::LogNormal;
  d.mean = mu;
  d.std = sigma;
  return d;
}

Distribution choice(std::vector<double> values, std::vector<double> weights) {
  if (values.empty()) throw std::invalid_argument("values must not be empty");
  for (double v : values) need_finite(v, "every value");
  if (weights.empty()) weights.assign(values.size(), 1.0);
  if (weights.size() != values.size())
    throw std::invalid_argument("weights must have one entry per value (" + std::to_string(values.size()) +
                                "), got " + std::to_string(weights.size()));
  double total = 0.0;
  for (double w : weights) {
    if (!std::isfinite(w) || w < 0.0) throw std::invalid_argument("weights must be finite and >= 0");
    total += w;
  }
  if (!(total > 0.0)) throw std::invalid_argument("weights must not all be zero");
  Distribution d;
  d.kind = DistKind::Choice;
  d.values = std::move(values);
  double acc = 0.0;
  for (double w : weights) d.cumulative.push_back((acc += w) / total);
  d.cumulative.back() = 1.0;
  return d;
}

Distribution correlated_normal(Eigen::VectorXd mean, Eigen::MatrixXd covariance) {
  const Eigen::Index n = mean.size();
  if (n < 1) throw std::invalid_argument("mean must have at least one entry");
  if (covariance.rows() != n || covariance.cols() != n)
    throw std::invalid_argument("covariance must be " + std::to_string(n) + "x" + std::to_string(n) +
                                " (one row and column per entry of mean)");
  if (!mean.allFinite() || !covariance.allFinite())
    throw std::invalid_argument("mean and covariance must be finite");
  const double scale = covariance.cwiseAbs().maxCoeff();
  if (!((covariance - covariance.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * scale))
    throw std::invalid_argument("covariance must be symmetric");
  Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  if (llt.info() != Eigen::Success || !(llt.matrixL().toDenseMatrix().diagonal().minCoeff() > 0.0))
    throw std::invalid_argument("covariance must be positive definite (its Cholesky factorisation failed)");
  Distribution d;
  d.kind = DistKind::CorrelatedNormal;
  d.mean_vector = std::move(mean);
  d.covariance = std::move(covariance);
  d.cholesky_L = llt.matrixL();
  return d;
}

}  // namespace spacehil::campaign
