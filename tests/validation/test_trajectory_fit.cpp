// Trajectory approximations against independent references: SciPy's make_smoothing_spline
// (same penalised least-squares problem, different algorithm), closed-form limits, finite
// differences, and signals with known truth and known noise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "spacehil/validation/trajectory_fit.hpp"

namespace spacehil::validation {
namespace {

std::vector<double> nonuniform_times(int n, double t_end, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0.5, 1.5);
  std::vector<double> t(static_cast<std::size_t>(n));
  double acc = 0.0;
  for (int i = 0; i < n; ++i) {
    t[static_cast<std::size_t>(i)] = acc;
    acc += u(g);
  }
  for (double& x : t) x *= t_end / t.back();
  return t;
}

TEST(SmoothingSpline, AgreesWithScipyMakeSmoothingSplineAtFixedLambda) {
  if (std::system("/usr/bin/python3 -c 'from scipy.interpolate import make_smoothing_spline' >/dev/null 2>&1") != 0)
    FAIL() << "/usr/bin/python3 with scipy >= 1.10 is required (scripts/install-deps installs python3-scipy)";
  const std::vector<double> t = nonuniform_times(300, 3.0, 7);
  std::mt19937_64 g(3);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<double> y;
  for (double x : t) y.push_back(std::sin(2.0 * x) + 0.3 * x * x + noise(g));
  const auto dir = std::filesystem::temp_directory_path() / ("spacehil_spline_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (double lambda : {1e-5, 1e-3, 1e-1}) {
    CubicSmoothingSpline s;
    s.fit_lambda(t, y, lambda);
    {
      std::ofstream f(dir / "data.csv");
      f.precision(17);
      for (std::size_t i = 0; i < t.size(); ++i) f << t[i] << ',' << y[i] << '\n';
    }
    const std::string cmd =
        "/usr/bin/python3 -c \"import numpy as np; from scipy.interpolate import make_smoothing_spline as m; "
        "d = np.loadtxt('" + (dir / "data.csv").string() + "', delimiter=','); s = m(d[:,0], d[:,1], lam=" +
        std::to_string(lambda) + "); q = np.linspace(0.01, 2.99, 57); "
        "np.savetxt('" + (dir / "out.csv").string() + "', np.c_[q, s(q), s(q, 1), s(q, 2)], delimiter=',', fmt='%.17g')\"";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::ifstream in(dir / "out.csv");
    std::string line;
    int rows = 0;
    while (std::getline(in, line)) {
      double q, v, dv, ddv;
      ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &q, &v, &dv, &ddv), 4);
      double g0, g1, g2;
      s.evaluate(q, g0, g1, g2);
      EXPECT_NEAR(g0, v, 1e-7 * (1 + std::abs(v))) << "lambda " << lambda << " t " << q;
      EXPECT_NEAR(g1, dv, 1e-6 * (1 + std::abs(dv))) << "lambda " << lambda << " t " << q;
      EXPECT_NEAR(g2, ddv, 1e-5 * (1 + std::abs(ddv))) << "lambda " << lambda << " t " << q;
      ++rows;
    }
    EXPECT_EQ(rows, 57);
  }
  std::filesystem::remove_all(dir);
}

TEST(SmoothingSpline, LimitsAreInterpolationAndTheLeastSquaresLine) {
  const std::vector<double> t = nonuniform_times(50, 2.0, 11);
  std::vector<double> y;
  for (double x : t) y.push_back(std::cos(3.0 * x) + x);
  CubicSmoothingSpline s;
  s.fit_lambda(t, y, 0.0);
  for (std::size_t i = 0; i < t.size(); ++i) {
    double g, dg, ddg;
    s.evaluate(t[i], g, dg, ddg);
    EXPECT_NEAR(g, y[i], 1e-12);
  }
  // lambda -> infinity: the straight least-squares line.
  s.fit_lambda(t, y, 1e12);
  double st = 0, sy = 0, stt = 0, sty = 0;
  const double n = static_cast<double>(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    st += t[i];
    sy += y[i];
    stt += t[i] * t[i];
    sty += t[i] * y[i];
  }
  const double slope = (n * sty - st * sy) / (n * stt - st * st), icpt = (sy - slope * st) / n;
  for (double q : {0.0, 0.7, 1.3, 2.0}) {
    double g, dg, ddg;
    s.evaluate(q, g, dg, ddg);
    EXPECT_NEAR(g, icpt + slope * q, 1e-6);
    EXPECT_NEAR(dg, slope, 1e-6);
  }
}

TEST(SmoothingSpline, DerivativesMatchFiniteDifferences) {
  const std::vector<double> t = nonuniform_times(80, 4.0, 5);
  std::vector<double> y;
  for (double x : t) y.push_back(std::sin(x) * std::exp(-0.2 * x));
  CubicSmoothingSpline s;
  s.fit_lambda(t, y, 1e-4);
  for (double q = 0.03; q < 3.97; q += 0.137) {
    const double e = 1e-6;
    double g0, d0, dd0, gp, dp, ddp, gm, dm, ddm;
    s.evaluate(q, g0, d0, dd0);
    s.evaluate(q + e, gp, dp, ddp);
    s.evaluate(q - e, gm, dm, ddm);
    EXPECT_NEAR(d0, (gp - gm) / (2 * e), 1e-7);
    EXPECT_NEAR(dd0, (dp - dm) / (2 * e), 1e-5);
  }
}

TEST(SmoothingSpline, NoiseEstimateAndDiscrepancyRecoverTheSignal) {
  // A 1 kHz, 5 s joint-like signal (fast transient, then slow) with sigma = 1e-3 rad noise.
  const double sigma = 1e-3;
  std::vector<double> t, y, truth, dd_truth;
  std::mt19937_64 g(42);
  std::normal_distribution<double> noise(0.0, sigma);
  for (int i = 0; i <= 5000; ++i) {
    const double x = 0.001 * i;
    const double f = 0.8 * (1.0 - std::exp(-x / 0.6)) + 0.1 * std::sin(1.3 * x);
    t.push_back(x);
    truth.push_back(f);
    dd_truth.push_back(-0.8 / 0.36 * std::exp(-x / 0.6) - 0.169 * std::sin(1.3 * x));
    y.push_back(f + noise(g));
  }
  const double est = estimate_noise_sigma(y);
  EXPECT_NEAR(est, sigma, 0.08 * sigma);
  CubicSmoothingSpline s;
  const auto fit = s.fit(t, y, est);
  EXPECT_NEAR(fit.rss, fit.target_rss, 1e-3 * fit.target_rss);
  double err2 = 0.0, dd_err = 0.0;
  int count = 0;
  for (std::size_t i = 200; i + 200 < t.size(); ++i) {  // away from the natural ends
    double v, dv, ddv;
    s.evaluate(t[i], v, dv, ddv);
    err2 += (v - truth[i]) * (v - truth[i]);
    dd_err = std::max(dd_err, std::abs(ddv - dd_truth[i]));
    ++count;
  }
  EXPECT_LT(std::sqrt(err2 / count), 0.25 * sigma);  // well below the noise
  EXPECT_LT(dd_err, 0.3);  // rad/s^2, against peak |dd| = 1.3; raw second differences: ~2 rad/s^2 x 1e3
}

TEST(SmoothingSpline, NoiseFreeDataGiveInterpolation) {
  std::vector<double> t, y;
  for (int i = 0; i <= 1000; ++i) {
    t.push_back(0.001 * i);
    y.push_back(std::sin(3.0 * t.back()));
  }
  CubicSmoothingSpline s;
  s.fit(t, y, 0.0);
  double v, dv, ddv;
  s.evaluate(0.5, v, dv, ddv);
  EXPECT_NEAR(v, std::sin(1.5), 1e-12);
  EXPECT_NEAR(dv, 3 * std::cos(1.5), 1e-6);
  EXPECT_NEAR(ddv, -9 * std::sin(1.5), 1e-3);
}

TEST(PolynomialTrajectory, RecoversAQuinticWithItsDerivatives) {
  std::vector<double> t;
  Eigen::MatrixXd theta(401, 2);
  auto p = [](double x) { return 0.1 - 0.2 * x + 0.05 * std::pow(x, 3) - 0.004 * std::pow(x, 5); };
  for (int i = 0; i <= 400; ++i) {
    const double x = 0.05 * i;
    t.push_back(x);
    theta(i, 0) = p(x);
    theta(i, 1) = 2.0 * p(x) + 1.0;
  }
  PolynomialTrajectory poly(t, theta, 5);
  VectorJ a, b, c;
  for (double x : {0.0, 3.3, 11.1, 20.0}) {
    poly.evaluate(x, a, b, c);
    EXPECT_NEAR(a[0], p(x), 1e-9);
    EXPECT_NEAR(b[0], -0.2 + 0.15 * x * x - 0.02 * std::pow(x, 4), 1e-9);
    EXPECT_NEAR(c[0], 0.3 * x - 0.08 * std::pow(x, 3), 1e-8);
    EXPECT_NEAR(a[1], 2.0 * p(x) + 1.0, 1e-9);
  }
}

TEST(TrajectoryFit, BadInputIsNamed) {
  CubicSmoothingSpline s;
  try {
    s.fit({0.0, 1.0, 1.0, 2.0}, {0, 0, 0, 0}, 0.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not strictly increasing at index 2"), std::string::npos) << e.what();
  }
  try {
    s.fit({0.0, 1.0, 2.0, 3.0}, {0, NAN, 0, 0}, 0.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("value 1 is not finite"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PolynomialTrajectory({0.0, 1.0, 2.0}, Eigen::MatrixXd::Zero(3, 1), 5), std::invalid_argument);
}

}  // namespace
}  // namespace spacehil::validation
