// Ground truth on the MuJoCo test-bed (issue 16's key check): a test-bed arm that differs from
// the prior, identified from its own torque sensors; the estimate must find the TRUE base
// parameters (which only this test knows) within the reported uncertainty, and predict the
// torques of a different trajectory to the sensor noise, where the prior cannot.
#include <gtest/gtest.h>

#include <cstdio>

#include "ground_truth.hpp"
#include "spacehil/identification/identify.hpp"

namespace spacehil {
namespace {

using identification::FourierTrajectory;

struct Fixture {
  FixedBaseModel prior = test::prior_iiwa();
  Arm truth = test::true_arm(prior.arm);
  identification::ExcitationLimits limits = identification::limits_from_model(prior.arm);
  BaseParameters base = base_parameters(prior, RegressorOptions{});
};

TEST(GroundTruth, RecoversTrueBaseParametersAndPredictsTorques) {
  Fixture f;
  for (int i = 0; i < f.truth.n; ++i)
    ASSERT_GT(pseudo_inertia_min_eigenvalue(link_parameters(f.truth.links[i].inertia)), 0.0) << "true link " << i;
  const double noise = 0.3;  // N m
  const FourierTrajectory excite =
      identification::random_fourier(f.prior, f.limits, 5.0, 4, 21, f.base, RegressorOptions{});
  const FourierTrajectory other =
      identification::random_fourier(f.prior, f.limits, 4.0, 3, 77, f.base, RegressorOptions{});
  const test::Recording run = test::record(f.truth, excite, 2.0, noise, 1);
  const test::Recording val = test::record(f.truth, other, 1.0, noise, 2);
  const auto data = identification::prepare_arrays("excitation", run.t, run.theta, run.tau, run.period);
  identification::IdentifyOptions o;
  const identification::IdentificationResult r = identification::identify(f.prior, {data}, o);
  std::printf("%s", identification::summary_table(r).c_str());

  // True base parameters: friction is not in the true vector, because the test-bed's sensor
  // measures the torque transmitted to the links (after friction), as the iiwa's does.
  Eigen::VectorXd truth_full = Eigen::VectorXd::Zero(r.base.columns);
  truth_full.head(10 * f.truth.n) = inertial_parameters(f.truth);
  const Eigen::VectorXd truth_base = r.base.base(truth_full);
  // The estimate's error in its own covariance (Mahalanobis): chi-square with r degrees of
  // freedom when the reported uncertainty is right (mean r, std sqrt(2 r)); the prior's error in
  // the same metric must be far larger, or the test could not tell them apart.
  const auto mahalanobis = [&](const Eigen::VectorXd& e) {
    return e.dot(r.wls.covariance.ldlt().solve(e));
  };
  const double rank = r.base.rank;
  const double chi2_truth = mahalanobis(r.wls.base - truth_base);
  const double chi2_prior = mahalanobis(r.prior_base - truth_base);
  const double chi2_consistent = mahalanobis(r.consistent.base - truth_base);
  std::printf("chi-square (r = %d): WLS vs truth %.1f, consistent vs truth %.1f, prior vs truth %.3g\n", r.base.rank,
              chi2_truth, chi2_consistent, chi2_prior);
  EXPECT_LT(chi2_truth, rank + 4.0 * std::sqrt(2.0 * rank));
  EXPECT_GT(chi2_prior, 20.0 * rank);
  double worst = 0.0;
  for (int k = 0; k < r.base.rank; ++k) {
    const double z = (r.wls.base[k] - truth_base[k]) / r.wls.base_std[k];
    worst = std::max(worst, std::abs(z));
    EXPECT_LT(std::abs(z), 4.5) << r.base_names[k] << ": WLS " << r.wls.base[k] << " +- " << r.wls.base_std[k]
                                << ", true " << truth_base[k];
  }
  std::printf("worst |WLS - truth| / std: %.2f\n", worst);

  ASSERT_TRUE(r.consistent.valid);
  EXPECT_TRUE(r.ceres_converged) << r.ceres_report;
  EXPECT_TRUE(r.consistent.physical());
  // The consistent estimate's uncertainty includes the prior's information: never wider than WLS.
  for (int k = 0; k < r.base.rank; ++k)
    EXPECT_LE(r.consistent.base_std[k], r.wls.base_std[k] * (1.0 + 1e-6)) << r.base_names[k];
  EXPECT_LT(chi2_consistent, rank + 4.0 * std::sqrt(2.0 * rank));
  // Least squares alone fixes only the base parameters; the arm nearest the prior with those
  // base parameters (what one gets by writing the LS estimate into the prior's links) is not
  // physical here: links with negative pseudo-inertia eigenvalues, while the consistent
  // estimate fits the same data as well and is physical.
  EXPECT_FALSE(r.wls.physical());
  for (int j = 0; j < f.truth.n; ++j) EXPECT_LT(r.consistent.rms[j], 1.05 * r.wls.rms[j]) << "joint " << j + 1;
  // Torques of a trajectory the identification never saw.
  const auto vdata = identification::prepare_arrays("validation", val.t, val.theta, val.tau, val.period);
  const auto pred_id = identification::predict_torques(f.prior, r.consistent.full, vdata, RegressorOptions{});
  const auto pred_prior = identification::predict_torques(f.prior, r.prior_full, vdata, RegressorOptions{});
  const auto pred_wls = identification::predict_torques(f.prior, r.wls.full, vdata, RegressorOptions{});
  for (int j = 0; j < f.truth.n; ++j)
    std::printf("joint %d: peak |dq| %.2f (limit %.2f), WLS torque RMS %.3f\n", j + 1, run.peak_dq[j], f.limits.dq_max[j], pred_wls.rms[j]);
  for (int j = 0; j < f.truth.n; ++j) {
    std::printf("joint %d: torque RMS prior %.3f, identified %.3f N m (noise %.2f)\n", j + 1, pred_prior.rms[j],
                pred_id.rms[j], noise);
    EXPECT_LT(pred_id.rms[j], 1.3 * noise) << "joint " << j + 1;
  }
  EXPECT_GT(pred_prior.rms.maxCoeff(), 5.0 * noise);
}

}  // namespace
}  // namespace spacehil
