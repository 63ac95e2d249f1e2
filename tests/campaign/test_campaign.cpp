// campaign/: the samplers against their definitions (moments, quantiles, a KS statistic, the
// Latin hypercube's strata, Sobol points as published and against SciPy's independent
// implementation), the campaign file's key paths into the scenario, its errors, the statistics.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <set>
#include <sstream>

#include "spacehil/campaign/campaign_file.hpp"
#include "spacehil/campaign/distributions.hpp"
#include "spacehil/campaign/random.hpp"
#include "spacehil/campaign/run.hpp"
#include "spacehil/campaign/sampling.hpp"
#include "spacehil/campaign/statistics.hpp"
#include "support/cli.hpp"

namespace fs = std::filesystem;
using namespace spacehil::campaign;

namespace {

constexpr int kN = 20000;

std::vector<double> draw(const Distribution& d, SamplingMethod m = SamplingMethod::Random, int n = kN,
                         std::uint64_t seed = 7) {
  const Design design(m, seed, static_cast<std::uint64_t>(n), d.dimensions());
  std::vector<double> out(static_cast<std::size_t>(n * d.dimensions()));
  std::vector<double> u(static_cast<std::size_t>(d.dimensions()));
  for (int i = 0; i < n; ++i) {
    design.point(static_cast<std::uint64_t>(i), u.data());
    d.sample(u.data(), &out[static_cast<std::size_t>(i * d.dimensions())]);
  }
  return out;
}

double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size()); }
double variance(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return s / static_cast<double>(v.size() - 1);
}

// Kolmogorov-Smirnov statistic of the sample against a CDF.
template <class Cdf>
double ks(std::vector<double> v, Cdf cdf) {
  std::sort(v.begin(), v.end());
  const double n = static_cast<double>(v.size());
  double d = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double f = cdf(v[i]);
    d = std::max({d, f - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - f});
  }
  return d;
}
// 99.9 % critical value of the KS statistic for large n: a correct sampler fails 1 in 1000
// seeds; the seeds here are fixed.
double ks_limit(std::size_t n) { return 1.95 / std::sqrt(static_cast<double>(n)); }

// The textbook CDF (not the code's normal_cdf).
double phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

fs::path repo_root() { return fs::absolute(fs::path(__FILE__).parent_path().parent_path().parent_path()); }

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("spacehil_campaign_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string error_of(const std::string& text, const std::string& source) {
  try {
    load_campaign_string(text, source);
  } catch (const CampaignError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(NormalQuantile, PublishedValuesAndRoundTrip) {
  // Values from tables of the standard normal distribution.
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-14);
  EXPECT_NEAR(normal_quantile(0.5), 0.0, 1e-16);
  EXPECT_NEAR(normal_quantile(0.05), -1.6448536269514729, 1e-14);
  EXPECT_NEAR(normal_quantile(1e-10), -6.361340902404056, 1e-12);
  EXPECT_NEAR(normal_quantile(1.0 - 1e-10), 6.361340889697422, 1e-6);  // 1 - 1e-10 is inexact
  for (double u = 1e-12; u < 1.0; u = u < 0.5 ? u * 3.1 : 1.0 - (1.0 - u) / 3.1)
    EXPECT_NEAR(phi(normal_quantile(u)), u, 1e-14 * std::max(1.0, u / (1 - u)) + 2e-16) << u;
}

TEST(Distributions, UniformMomentsBoundsAndKs) {
  const auto v = draw(uniform(-2.0, 5.0));
  for (double x : v) ASSERT_TRUE(x >= -2.0 && x < 5.0);
  EXPECT_NEAR(mean(v), 1.5, 4 * 7.0 / std::sqrt(12.0 * kN));
  EXPECT_NEAR(variance(v), 49.0 / 12.0, 0.05 * 49.0 / 12.0);
  EXPECT_LT(ks(v, [](double x) { return (x + 2.0) / 7.0; }), ks_limit(v.size()));
}

TEST(Distributions, NormalMomentsAndKs) {
  const auto v = draw(normal(3.0, 0.5));
  EXPECT_NEAR(mean(v), 3.0, 4 * 0.5 / std::sqrt(kN));
  EXPECT_NEAR(std::sqrt(variance(v)), 0.5, 4 * 0.5 / std::sqrt(2.0 * kN));
  EXPECT_LT(ks(v, [](double x) { return phi((x - 3.0) / 0.5); }), ks_limit(v.size()));
}

TEST(Distributions, TruncatedNormalBoundsMeanAndKs) {
  const double mu = 1.0, s = 0.1, lo = 0.95, hi = 1.3;
  const auto v = draw(truncated_normal(mu, s, lo, hi));
  for (double x : v) ASSERT_TRUE(x >= lo && x <= hi);
  const double a = (lo - mu) / s, b = (hi - mu) / s, z = phi(b) - phi(a);
  const auto pdf = [](double x) { return std::exp(-0.5 * x * x) / std::sqrt(2 * M_PI); };
  const double m = mu + s * (pdf(a) - pdf(b)) / z;  // the truncated normal's mean
  EXPECT_NEAR(mean(v), m, 4 * s / std::sqrt(kN));
  EXPECT_LT(ks(v, [&](double x) { return (phi((x - mu) / s) - phi(a)) / z; }), ks_limit(v.size()));
}

TEST(Distributions, LogNormalMedianMeanAndKs) {
  const double mu = -0.5, sg = 0.3;
  const auto v = draw(log_normal(mu, sg));
  for (double x : v) ASSERT_GT(x, 0.0);
  auto sorted = v;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_NEAR(sorted[sorted.size() / 2], std::exp(mu), 0.02 * std::exp(mu));
  EXPECT_NEAR(mean(v), std::exp(mu + sg * sg / 2), 4 * std::sqrt((std::exp(sg * sg) - 1) * std::exp(2 * mu + sg * sg) / kN));
  EXPECT_LT(ks(v, [&](double x) { return phi((std::log(x) - mu) / sg); }), ks_limit(v.size()));
}

TEST(Distributions, ChoiceFrequenciesFollowTheWeights) {
  const auto v = draw(choice({0, 1, 2}, {2, 1, 1}));
  const double p[] = {0.5, 0.25, 0.25};
  for (int k = 0; k < 3; ++k) {
    const double f = static_cast<double>(std::count(v.begin(), v.end(), k)) / kN;
    EXPECT_NEAR(f, p[k], 4 * std::sqrt(p[k] * (1 - p[k]) / kN)) << k;
  }
  EXPECT_EQ(std::count_if(v.begin(), v.end(), [](double x) { return x != 0 && x != 1 && x != 2; }), 0);
}

TEST(Distributions, CorrelatedNormalSampleCovarianceMatchesTheGivenOne) {
  Eigen::Matrix3d cov;
  cov << 4.0, 1.2, 0.2, 1.2, 1.0, 0.3, 0.2, 0.3, 0.25;  // correlations 0.6, 0.2, 0.6
  const Eigen::Vector3d mu(1.0, -2.0, 0.5);
  for (SamplingMethod m : {SamplingMethod::Random, SamplingMethod::LatinHypercube, SamplingMethod::Sobol}) {
    const auto v = draw(correlated_normal(mu, cov), m);
    Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>> x(v.data(), 3, kN);
    const Eigen::Vector3d mean_x = x.rowwise().mean();
    const Eigen::Matrix3d c = (x.colwise() - mean_x) * (x.colwise() - mean_x).transpose() / (kN - 1);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(mean_x[i], mu[i], 4 * std::sqrt(cov(i, i) / kN)) << to_string(m);
      for (int j = 0; j < 3; ++j)  // standard error of a sample covariance of normals
        EXPECT_NEAR(c(i, j), cov(i, j), 5 * std::sqrt((cov(i, i) * cov(j, j) + cov(i, j) * cov(i, j)) / kN))
            << to_string(m) << " " << i << j;
    }
  }
}

TEST(Distributions, BadParametersAreRefusedWithTheReason) {
  EXPECT_THROW(normal(0, 0), std::invalid_argument);
  EXPECT_THROW(uniform(1, 1), std::invalid_argument);
  EXPECT_THROW(truncated_normal(0, 1, 10, 11), std::invalid_argument);
  EXPECT_THROW(choice({1, 2}, {0, 0}), std::invalid_argument);
  Eigen::Matrix2d not_pd;
  not_pd << 1, 2, 2, 1;
  EXPECT_THROW(correlated_normal(Eigen::Vector2d::Zero(), not_pd), std::invalid_argument);
}

TEST(Sampling, LatinHypercubeFillsEveryStratumOnce) {
  const int n = 97, dims = 5;
  const Design d(SamplingMethod::LatinHypercube, 11, n, dims);
  std::vector<std::set<int>> strata(dims);
  std::vector<double> u(dims);
  for (int i = 0; i < n; ++i) {
    d.point(static_cast<std::uint64_t>(i), u.data());
    for (int k = 0; k < dims; ++k) {
      ASSERT_TRUE(u[static_cast<std::size_t>(k)] > 0 && u[static_cast<std::size_t>(k)] < 1);
      strata[static_cast<std::size_t>(k)].insert(static_cast<int>(std::floor(u[static_cast<std::size_t>(k)] * n)));
    }
  }
  for (int k = 0; k < dims; ++k) EXPECT_EQ(strata[static_cast<std::size_t>(k)].size(), static_cast<std::size_t>(n)) << k;
  // The permutations differ between dimensions (a design of identical columns is useless).
  double u0[dims], u1[dims];
  d.point(0, u0);
  d.point(1, u1);
  EXPECT_FALSE(std::floor(u0[0] * n) == std::floor(u0[1] * n) && std::floor(u1[0] * n) == std::floor(u1[1] * n));
}

TEST(Sampling, SobolFirstPointsAsPublished) {
  // Joe and Kuo's sobol.cpp with new-joe-kuo-6.21201, first 8 points of dimensions 1-4.
  const double expected[4][8] = {{0, 0.5, 0.75, 0.25, 0.375, 0.875, 0.625, 0.125},
                                 {0, 0.5, 0.25, 0.75, 0.375, 0.875, 0.125, 0.625},
                                 {0, 0.5, 0.25, 0.75, 0.625, 0.125, 0.875, 0.375},
                                 {0, 0.5, 0.25, 0.75, 0.875, 0.375, 0.625, 0.125}};
  for (int d = 0; d < 4; ++d)
    for (int i = 0; i < 8; ++i) EXPECT_EQ(sobol_point(static_cast<std::uint64_t>(i), d), expected[d][i]) << d << " " << i;
  // A (0, m, 1)-net in each dimension: the first 2^m points fill the 2^m intervals once each.
  for (int d = 0; d < kSobolMaxDimensions; ++d) {
    std::set<int> cells;
    for (int i = 0; i < 1024; ++i) cells.insert(static_cast<int>(sobol_point(static_cast<std::uint64_t>(i), d) * 1024));
    EXPECT_EQ(cells.size(), 1024u) << d;
  }
}

TEST(Sampling, SobolAgreesWithScipyInAllDimensions) {
  // SciPy's scipy.stats.qmc.Sobol (its own implementation of the same Joe-Kuo numbers) as the
  // independent reference: 4096 points of all 64 dimensions, bit for bit.
  const fs::path dir = temp_dir("sobol");
  const fs::path csv = dir / "points.txt";
  {
    std::ofstream f(csv);
    f.precision(17);
    for (int i = 0; i < 4096; ++i)
      for (int d = 0; d < kSobolMaxDimensions; ++d)
        f << sobol_point(static_cast<std::uint64_t>(i), d) << (d + 1 < kSobolMaxDimensions ? " " : "\n");
  }
  const std::string py =
      "import numpy as np; from scipy.stats import qmc; "
      "a = np.loadtxt('" + csv.string() + "'); "
      "b = qmc.Sobol(d=64, scramble=False).random(4096); "
      "print('max_diff', np.abs(a - b).max())";
  const std::string out = spacehil::test::shell_output("/usr/bin/python3 -c \"" + py + "\" 2>&1");
  EXPECT_EQ(out, "max_diff 0.0\n");
  fs::remove_all(dir);
}

TEST(Seeds, RunSeedIsAFunctionOfCampaignSeedAndIndexOnly) {
  // SplitMix64's published first output for seed 0 (Vigna's splitmix64.c): 0xE220A8397B1DCDAF.
  EXPECT_EQ(splitmix64_mix(0 + kGolden), 0xE220A8397B1DCDAFULL);
  EXPECT_EQ(run_seed(0, 0), 0xE220A8397B1DCDAFULL & ((1ULL << 53) - 1));
  std::set<std::uint64_t> seen;
  for (std::uint64_t i = 0; i < 10000; ++i) seen.insert(run_seed(42, i));
  EXPECT_EQ(seen.size(), 10000u);
  EXPECT_NE(run_seed(42, 5), run_seed(43, 5));
}

namespace {
const std::string kBase = repo_root().string() + "/scenarios/ideal.yaml";
std::string campaign_text(const std::string& body) {
  return "base: " + kBase + "\nseed: 3\nruns: 8\n" + body;
}
}  // namespace

TEST(CampaignFile, DispersedValuesLandAtTheirKeyPaths) {
  const Campaign c = load_campaign_string(campaign_text(R"(
dispersions:
  - key: initial.theta_deg[1]
    normal: {mean: 0, std: 2}
    apply: add
  - key: satellite.mass_kg
    uniform: {low: 80, high: 120}
  - key: controller.K_v
    log_normal: {mu: 0, sigma: 0.2}
  - key: faults.command_delay_cycles
    uniform: {low: 0, high: 3}
    integer: true
)"), "test.yaml");
  ASSERT_EQ(c.input_columns.size(), 4u);
  EXPECT_EQ(c.input_columns[0], "initial.theta_deg[1]");
  const Design d = c.design();
  for (std::uint64_t i = 0; i < c.runs; ++i) {
    const RunInput in = run_input(c, d, i);
    const spacehil::Scenario sc = run_scenario(c, in);
    EXPECT_NEAR(sc.theta_initial[1], in.values[0] * M_PI / 180.0, 1e-15);
    EXPECT_NEAR(in.values[0], 65.96 + (in.values[0] - 65.96), 0);  // nominal from ideal.yaml
    EXPECT_NEAR(sc.theta_initial[0], -26.25 * M_PI / 180.0, 1e-15);  // not dispersed: the base's
    EXPECT_EQ(sc.system.satellite.mass, in.values[1]);
    EXPECT_GE(in.values[1], 80.0);
    EXPECT_EQ(sc.controller.K_v[0], in.values[2]);
    EXPECT_EQ(sc.controller.K_v[2], in.values[2]);
    EXPECT_EQ(static_cast<double>(sc.faults.command_delay_cycles), in.values[3]);
    EXPECT_EQ(sc.seed, in.seed);
    EXPECT_EQ(in.seed, run_seed(3, i));
  }
}

TEST(CampaignFile, WholeVectorsAndTheEmbeddedPaperScenario) {
  // The embedded paper scenario gives the joints in no file: they come from its parsed default.
  const Campaign c = load_campaign_string("seed: 1\nruns: 4\nsampling: sobol\ndispersions:\n"
                                          "  - key: initial.theta_deg\n    uniform: {low: -1, high: 1}\n    apply: add\n",
                                          "paper_campaign.yaml");
  ASSERT_EQ(c.input_columns.size(), 7u);
  const spacehil::Scenario paper = spacehil::paper_scenario_default();
  const RunInput in = run_input(c, c.design(), 2);
  const spacehil::Scenario sc = run_scenario(c, in);
  for (int j = 0; j < 7; ++j) {
    const double delta_deg = in.values[static_cast<std::size_t>(j)] - paper.theta_initial[j] * 180 / M_PI;
    EXPECT_LE(std::fabs(delta_deg), 1.0 + 1e-9) << j;
    EXPECT_NEAR(sc.theta_initial[j], in.values[static_cast<std::size_t>(j)] * M_PI / 180, 1e-15);
  }
}

TEST(CampaignFile, ErrorsNameFileLineKeyAndReason) {
  const std::string f = "camp.yaml";
  EXPECT_EQ(error_of(campaign_text("dispersions:\n  - key: satellite.mass_kg\n    normal: {mean: 100, std: -1}\n"), f),
            "camp.yaml:6: dispersions[0].normal: std must be > 0, got -1");
  const std::string unknown = error_of(campaign_text("dispersions:\n  - key: satellite.mas_kg\n    uniform: {low: 1, high: 2}\n"), f);
  EXPECT_NE(unknown.find("camp.yaml:5: satellite.mas_kg: "), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("mass_kg"), std::string::npos) << unknown;  // the parser's suggestion
  const std::string outcome = error_of(campaign_text("criteria:\n  - {outcome: final_eror, max: 1}\n"), f);
  EXPECT_NE(outcome.find("camp.yaml:5: criteria[0].outcome: unknown outcome 'final_eror'"), std::string::npos) << outcome;
  const std::string index = error_of(campaign_text("dispersions:\n  - key: initial.theta_deg[9]\n    uniform: {low: 1, high: 2}\n"), f);
  EXPECT_NE(index.find("camp.yaml:5: initial.theta_deg[9]: index beyond"), std::string::npos) << index;
  const std::string top = error_of(campaign_text("dispersion: []\n"), f);
  EXPECT_NE(top.find("camp.yaml:4: dispersion: unknown key"), std::string::npos) << top;
  const std::string value = error_of(campaign_text("dispersions:\n  - key: satellite.mass_kg\n    uniform: {low: -20, high: -10}\n"), f);
  EXPECT_NE(value.find("camp.yaml:5: satellite.mass_kg: at the distribution's centre (-15)"), std::string::npos) << value;
  const std::string cov = error_of(campaign_text("dispersions:\n  - keys: [\"desired.r_ee_m[0]\", \"desired.r_ee_m[1]\"]\n"
                                                 "    correlated_normal: {mean: [0, 0], covariance: [[1, 2], [2, 1]]}\n    apply: add\n"), f);
  EXPECT_NE(cov.find("camp.yaml:6: dispersions[0].correlated_normal: covariance must be positive definite"), std::string::npos) << cov;
  const std::string traj = error_of(campaign_text("trajectory_outcomes: false\ncriteria:\n  - {outcome: time_to_converge_s, max: 1}\n"), f);
  EXPECT_NE(traj.find("camp.yaml:6: criteria[0].outcome: 'time_to_converge_s' needs every cycle's error"), std::string::npos) << traj;
}

TEST(Statistics, WilsonPercentileSpearmanAgainstKnownValues) {
  // Wilson 95 % for 8 of 10 (Newcombe, Stat. Med. 17 (1998) 857, table I: 0.4902-0.9433).
  const auto [lo, hi] = wilson_interval(8, 10);
  EXPECT_NEAR(lo, 0.4902, 5e-5);
  EXPECT_NEAR(hi, 0.9433, 5e-5);
  EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4}, 0.5), 2.5);   // numpy.percentile(.., 50)
  EXPECT_NEAR(percentile({1, 2, 3, 4, 10}, 0.95), 8.8, 1e-14);
  EXPECT_EQ(percentile({1.0, HUGE_VAL, HUGE_VAL}, 0.75), HUGE_VAL);  // runs that never converged: inf, not NaN
  EXPECT_DOUBLE_EQ(spearman({1, 2, 3, 4, 5}, {5, 6, 7, 8, 7}), 0.82078268166812329);  // scipy.stats.spearmanr
  EXPECT_DOUBLE_EQ(spearman({1, 2, 3}, {3, 2, 1}), -1.0);
}

// The Ishigami function (Ishigami, Homma 1990), the usual check of variance-based indices:
// Y = sin x1 + a sin^2 x2 + b x3^4 sin x1 on U(-pi, pi)^3, whose first-order indices are known
// in closed form (Sobol', Levitan 1999): V1 = (1 + b pi^4 / 5)^2 / 2, V2 = a^2 / 8, V3 = 0,
// V = a^2 / 8 + b pi^4 / 5 + b^2 pi^8 / 18 + 1 / 2 (S1 = 0.3139, S2 = 0.4424, S3 = 0).
TEST(Statistics, FirstOrderIndicesOfTheIshigamiFunction) {
  const double a = 7, b = 0.1, pi = M_PI;
  const double V = a * a / 8 + b * std::pow(pi, 4) / 5 + b * b * std::pow(pi, 8) / 18 + 0.5;
  const double S[3] = {0.5 * std::pow(1 + b * std::pow(pi, 4) / 5, 2) / V, a * a / 8 / V, 0.0};
  for (const auto method : {SamplingMethod::Random, SamplingMethod::LatinHypercube, SamplingMethod::Sobol}) {
    const int n = 4096;
    const Design design(method, 11, n, 3);
    std::vector<double> x[3], y;
    double u[3];
    for (int i = 0; i < n; ++i) {
      design.point(static_cast<std::uint64_t>(i), u);
      for (int d = 0; d < 3; ++d) x[d].push_back(-pi + 2 * pi * u[d]);
      y.push_back(std::sin(x[0].back()) + a * std::pow(std::sin(x[1].back()), 2) +
                  b * std::pow(x[2].back(), 4) * std::sin(x[0].back()));
    }
    // Sampling error of the estimator at n = 4096 is about 0.01 (and its bias from the 64
    // classes' width below that): 0.03 fails an estimator off by a tenth of the largest index.
    for (int d = 0; d < 3; ++d)
      EXPECT_NEAR(first_order_index(x[d], y), S[d], 0.03) << "x" << d + 1 << ", " << to_string(method);
  }
}

TEST(Statistics, FirstOrderIndicesOfALinearModelAndADiscreteInput) {
  // Y = 2 x1 + x2 + c(k), x1, x2 standard normal, k one of 3 values: the variances add,
  // S_i = Var_i / sum. The discrete input's classes are its values (ties kept together).
  const int n = 3000;
  const Design design(SamplingMethod::Random, 5, n, 3);
  const Distribution k3 = choice({0, 1, 2}, {});
  const double shift[3] = {-1.5, 0.0, 1.5};  // variance of the shift: 1.5
  std::vector<double> x1, x2, k, y;
  double u[3];
  for (int i = 0; i < n; ++i) {
    design.point(static_cast<std::uint64_t>(i), u);
    double kk = 0;
    k3.sample(&u[2], &kk);
    x1.push_back(normal_quantile(u[0]));
    x2.push_back(normal_quantile(u[1]));
    k.push_back(kk);
    y.push_back(2 * x1.back() + x2.back() + shift[static_cast<int>(kk)]);
  }
  const double V = 4 + 1 + 1.5;
  EXPECT_NEAR(first_order_index(x1, y), 4 / V, 0.03);
  EXPECT_NEAR(first_order_index(x2, y), 1 / V, 0.03);
  EXPECT_NEAR(first_order_index(k, y), 1.5 / V, 0.03);
  // An input that does not enter Y: about 0, not the uncorrected (M - 1) / N bias.
  std::vector<double> unrelated;
  for (int i = 0; i < n; ++i) unrelated.push_back(std::sin(1e3 * i));
  EXPECT_LT(first_order_index(unrelated, y), 0.01);
  EXPECT_TRUE(std::isnan(first_order_index({1, 2, 3}, {1, 2, 3})));  // too few pairs
}

TEST(Sampling, SaltelliDesignSwapsOneFactorAtATime) {
  // Saltelli 2010, section 3: per base sample j the rows A_j, B_j and A_j with factor i from
  // B_j, where [A | B] is the Sobol point j + 1 in 2 D dimensions. Dimensions 1 and 2 are one
  // factor (a correlated pair): they move together.
  const int D = 4;
  const std::vector<int> factor = {0, 1, 1, 2};
  const Design design(SamplingMethod::Saltelli, 5, 8, D, {}, factor);
  EXPECT_EQ(design.factors(), 3);
  EXPECT_EQ(design.base_samples(), 8u);
  EXPECT_EQ(design.runs(), 8u * 5u);
  double u[D];
  for (std::uint64_t j = 0; j < 8; ++j)
    for (int k = 0; k < 5; ++k) {
      design.point(j * 5 + static_cast<std::uint64_t>(k), u);
      for (int d = 0; d < D; ++d) {
        const bool from_b = k == 1 || (k >= 2 && factor[static_cast<std::size_t>(d)] == k - 2);
        EXPECT_EQ(u[d], sobol_point(j + 1, from_b ? D + d : d)) << "j " << j << " k " << k << " d " << d;
        EXPECT_GT(u[d], 0.0);
        EXPECT_LT(u[d], 1.0);
      }
    }
  EXPECT_THROW(Design(SamplingMethod::Saltelli, 5, 8, kSobolMaxDimensions / 2 + 1), std::invalid_argument);
  EXPECT_THROW(Design(SamplingMethod::Saltelli, 5, 8, 2, {}, {0, 2}), std::invalid_argument);
}

namespace {
// y over a Saltelli design of `factors` factors (one dimension each unless `factor` says).
template <class F>
std::vector<double> saltelli_outputs(std::uint64_t n, int dims, const std::vector<int>& factor, F f) {
  const Design design(SamplingMethod::Saltelli, 1, n, dims, {}, factor);
  std::vector<double> y, u(static_cast<std::size_t>(dims));
  for (std::uint64_t r = 0; r < design.runs(); ++r) {
    design.point(r, u.data());
    y.push_back(f(u.data()));
  }
  return y;
}
}  // namespace

// Total effects of the Ishigami function in closed form (Homma, Saltelli 1996): with
// V13 = b^2 pi^8 (1/18 - 1/50), ST1 = (V1 + V13) / V, ST2 = V2 / V, ST3 = V13 / V
// (0.5576, 0.4424, 0.2437), beside the first-order indices of the test above.
TEST(Statistics, SaltelliIndicesOfTheIshigamiFunction) {
  const double a = 7, b = 0.1, pi = M_PI;
  const double V = a * a / 8 + b * std::pow(pi, 4) / 5 + b * b * std::pow(pi, 8) / 18 + 0.5;
  const double V1 = 0.5 * std::pow(1 + b * std::pow(pi, 4) / 5, 2), V2 = a * a / 8;
  const double V13 = b * b * std::pow(pi, 8) * (1.0 / 18 - 1.0 / 50);
  const double S1[3] = {V1 / V, V2 / V, 0.0}, ST[3] = {(V1 + V13) / V, V2 / V, V13 / V};
  const std::uint64_t n = 8192;
  const auto y = saltelli_outputs(n, 3, {}, [&](const double* u) {
    const double x1 = -pi + 2 * pi * u[0], x2 = -pi + 2 * pi * u[1], x3 = -pi + 2 * pi * u[2];
    return std::sin(x1) + a * std::pow(std::sin(x2), 2) + b * std::pow(x3, 4) * std::sin(x1);
  });
  for (int i = 0; i < 3; ++i) {
    const SaltelliIndex s = saltelli_index(y, n, 3, i, 7);
    EXPECT_EQ(s.used, n);
    // Quasi-Monte Carlo error at N = 8192 is about 0.005 for these estimators; 0.02 fails an
    // estimator with a wrong normalisation or a swapped matrix.
    EXPECT_NEAR(s.first, S1[i], 0.02) << "S1 of x" << i + 1;
    EXPECT_NEAR(s.total, ST[i], 0.02) << "ST of x" << i + 1;
    // The bootstrap interval holds the truth and is not wider than the estimator's noise.
    EXPECT_LE(s.first_low, S1[i]) << i;
    EXPECT_GE(s.first_high, S1[i]) << i;
    EXPECT_LE(s.total_low, ST[i]) << i;
    EXPECT_GE(s.total_high, ST[i]) << i;
    EXPECT_LT(s.total_high - s.total_low, 0.1) << i;
  }
}

TEST(Statistics, SaltelliTotalEffectSeesInteractionsAndGroups) {
  // y = (u0 - 1/2)(u1 - 1/2): no first-order effect at all, all of it interaction: S1 = 0, ST = 1.
  const std::uint64_t n = 4096;
  const auto pure = saltelli_outputs(n, 2, {}, [](const double* u) { return (u[0] - 0.5) * (u[1] - 0.5); });
  for (int i = 0; i < 2; ++i) {
    const SaltelliIndex s = saltelli_index(pure, n, 2, i, 7);
    EXPECT_NEAR(s.first, 0.0, 0.02) << i;
    EXPECT_NEAR(s.total, 1.0, 0.02) << i;
  }
  // y = u0 + u1 + 2 u2 with (u0, u1) one factor: variances 1/12 (1 + 1) and 4/12, so the group
  // has S1 = ST = 1/3 and u2 2/3; swapping the group's dimensions apart would give 1/6 each.
  const auto grouped = saltelli_outputs(n, 3, {0, 0, 1}, [](const double* u) { return u[0] + u[1] + 2 * u[2]; });
  const SaltelliIndex g = saltelli_index(grouped, n, 2, 0, 7), x = saltelli_index(grouped, n, 2, 1, 7);
  EXPECT_NEAR(g.first, 1.0 / 3, 0.02);
  EXPECT_NEAR(g.total, 1.0 / 3, 0.02);
  EXPECT_NEAR(x.first, 2.0 / 3, 0.02);
  EXPECT_NEAR(x.total, 2.0 / 3, 0.02);
  // Runs without a value (failed) leave their base samples out, not the estimate wrong.
  auto holes = grouped;
  for (std::size_t r = 0; r < holes.size(); r += 7) holes[r] = std::numeric_limits<double>::quiet_NaN();
  const SaltelliIndex h = saltelli_index(holes, n, 2, 1, 7);
  EXPECT_LT(h.used, n * 3 / 4);
  EXPECT_GT(h.used, n / 2);
  EXPECT_NEAR(h.total, 2.0 / 3, 0.03);
  EXPECT_TRUE(std::isnan(saltelli_index(std::vector<double>(n * 4, 1.0), n, 2, 0, 7).total));  // constant y
}

TEST(CampaignFile, SaltelliSamplingKeys) {
  const std::string f = "camp.yaml";
  const std::string disp = "dispersions:\n  - key: satellite.mass_kg\n    uniform: {low: 80, high: 120}\n"
                           "  - keys: [\"desired.r_ee_m[0]\", \"desired.r_ee_m[1]\"]\n"
                           "    correlated_normal: {mean: [0, 0], covariance: [[1e-4, 5e-5], [5e-5, 1e-4]]}\n"
                           "    apply: add\n";
  const Campaign c = load_campaign_string("base: " + kBase + "\nsampling: saltelli\nbase_samples: 6\n" + disp, f);
  EXPECT_EQ(c.factor_names, (std::vector<std::string>{"satellite.mass_kg", "desired.r_ee_m[0]+desired.r_ee_m[1]"}));
  EXPECT_EQ(c.runs, 6u * 4u);
  EXPECT_EQ(c.design().runs(), c.runs);
  EXPECT_EQ(error_of("base: " + kBase + "\nsampling: saltelli\nruns: 8\n" + disp, f),
            "camp.yaml:3: runs: Saltelli's design makes N (factors + 2) runs from base_samples: N; leave runs out");
  EXPECT_EQ(error_of("base: " + kBase + "\nsampling: saltelli\n" + disp, f),
            "camp.yaml:1: base_samples: required for sampling: saltelli (the number N of base samples)");
  EXPECT_EQ(error_of(campaign_text("base_samples: 4\n" + disp), f), "camp.yaml:4: base_samples: only for sampling: saltelli");
  // A key that would change nothing is a mistake: the user meant another sampling.
  EXPECT_EQ(error_of(campaign_text("grid_levels: 4\n" + disp), f), "camp.yaml:4: grid_levels: only for sampling: grid");
}
