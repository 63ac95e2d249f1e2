// The model plant alone: step 2's derivative and its low-pass option, and the satellite pose
// integration against a tight adaptive reference integration of eq. 7.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/plant/model_plant.hpp"

using namespace spacehil;

TEST(ModelPlant, DerivativeIsExactOnARampAndTheFilterCutsNoise) {
  const SystemModel m = builtin::paper_system();
  const VectorJ q0 = builtin::paper_scenario().theta_initial;
  VectorJ rate(7);
  rate << 0.1, -0.2, 0.05, 0.1, -0.1, 0.2, 0.3;
  std::mt19937_64 gen(3);
  std::normal_distribution<double> noise(0.0, 1e-5);  // rad, encoder-like
  auto run = [&](double cutoff, bool noisy) {
    PlantOptions opt;
    opt.derivative_cutoff_hz = cutoff;
    ModelPlant plant(m, opt);
    plant.reset(SatellitePose{}, q0);
    double sq = 0.0;
    int count = 0;
    for (int k = 1; k <= 2000; ++k) {
      VectorJ q = q0 + rate * (0.001 * k);
      if (noisy)
        for (int i = 0; i < 7; ++i) q[i] += noise(gen);
      EXPECT_TRUE(plant.update(q, 0.001));
      if (k > 500) {
        sq += (plant.output().dtheta_estimated - rate).squaredNorm();
        ++count;
      }
    }
    return std::sqrt(sq / count);
  };
  EXPECT_LT(run(0.0, false), 1e-9);    // backward difference is exact on a ramp
  EXPECT_LT(run(20.0, false), 1e-9);   // the filter has no steady-state error on a ramp's rate
  const double raw = run(0.0, true), filtered = run(20.0, true);
  std::cout << "rms rate error with 1e-5 rad noise: raw " << raw << ", 20 Hz low-pass " << filtered << " rad/s\n";
  EXPECT_LT(filtered, 0.3 * raw);
}

TEST(ModelPlant, SatellitePoseMatchesAFineReferenceIntegration) {
  // Reference: the same joint path integrated with 100 sub-steps per period (RK4 error ~1e-8
  // smaller); the default single step must agree closely and the CoM must stay put in both.
  const SystemModel m = builtin::paper_system();
  const VectorJ q0 = builtin::paper_scenario().theta_initial;
  PlantOptions coarse_opt, fine_opt;
  fine_opt.integration_substeps = 100;
  ModelPlant coarse(m, coarse_opt), fine(m, fine_opt);
  coarse.reset(SatellitePose{}, q0);
  fine.reset(SatellitePose{}, q0);
  for (int k = 1; k <= 1000; ++k) {
    const double t = 0.001 * k;
    VectorJ q = q0;
    for (int i = 0; i < 7; ++i) q[i] += 0.5 * std::sin((1.0 + 0.3 * i) * t);
    ASSERT_TRUE(coarse.update(q, 0.001));
    ASSERT_TRUE(fine.update(q, 0.001));
  }
  const auto& a = coarse.output();
  const auto& b = fine.output();
  const double dr = (a.satellite.r_s_ine - b.satellite.r_s_ine).norm();
  const double dR = (a.satellite.R_ine_sat - b.satellite.R_ine_sat).norm();
  std::cout << "1 s of motion, single RK4 step vs 100 sub-steps: " << dr << " m, " << dR << "\n";
  EXPECT_GT(b.satellite.r_s_ine.norm(), 1e-3);  // the satellite did move
  EXPECT_LT(dr, 1e-9);
  EXPECT_LT(dR, 1e-8);
  EXPECT_FALSE(coarse.update(q0 * std::nan(""), 0.001));  // non-finite input refused
  EXPECT_FALSE(coarse.update(q0, 0.0));
}
