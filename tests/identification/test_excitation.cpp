// Excitation design: at rest at both ends, inside every limit it was given, better conditioned
// than random Fourier trajectories of the same size; the scenario key that plays it round-trips
// and refuses a trajectory that does not start where the robot does.
#include <gtest/gtest.h>

#include "ground_truth.hpp"
#include "spacehil/io/scenario_yaml.hpp"

namespace spacehil {
namespace {

using namespace identification;

TEST(Excitation, OptimisedIsBetterConditionedThanRandomAndKeepsTheLimits) {
  const FixedBaseModel prior = test::prior_iiwa();
  const ExcitationLimits lim = limits_from_model(prior.arm);
  ExcitationOptions o;
  o.period = 4.0;
  o.harmonics = 3;
  o.restarts = 1;
  o.iterations = 3;
  o.samples = 60;
  o.seed = 4;
  const ExcitationDesign d = design_excitation(prior, lim, o);
  EXPECT_EQ(d.check.violation, 0.0) << d.check.worst;
  // At rest at the start and after a period (finite differences would hide nothing here: the
  // series is evaluated in closed form).
  VectorJ q, dq, ddq, q1, dq1, ddq1;
  d.trajectory.evaluate(0.0, q, dq, ddq);
  d.trajectory.evaluate(o.period, q1, dq1, ddq1);
  EXPECT_LT(dq.norm() + ddq.norm(), 1e-12);
  EXPECT_LT((q - q1).norm() + dq1.norm() + ddq1.norm(), 1e-9);
  const BaseParameters base = base_parameters(prior);
  for (std::uint64_t seed : {101u, 102u, 103u}) {
    const FourierTrajectory r = random_fourier(prior, lim, o.period, o.harmonics, seed, base, RegressorOptions{});
    const ExcitationCheck c = check_excitation(prior, base, RegressorOptions{}, r, lim, 400);
    EXPECT_EQ(c.violation, 0.0);
    EXPECT_LT(d.check.condition_number, c.condition_number) << "random seed " << seed;
  }
  // A trajectory that leaves the limits is seen: the same one, twice as fast.
  FourierTrajectory fast = d.trajectory;
  fast.a *= 2.0;
  fast.b *= 2.0;
  EXPECT_GT(check_excitation(prior, base, RegressorOptions{}, fast, lim, 400).violation, 0.0);
}

TEST(Excitation, ScenarioKeyRoundTripsAndMustStartAtTheInitialJoints) {
  Scenario sc = paper_scenario_default();
  sc.trajectory.enabled = true;
  sc.trajectory.period = 5.0;
  sc.trajectory.q0 = VectorJ::Constant(7, 0.2);
  sc.trajectory.a = JointTrajectory::Coefficients::Constant(7, 2, 0.1);
  sc.trajectory.b = JointTrajectory::Coefficients::Constant(7, 2, -0.05);
  VectorJ q;
  sc.trajectory.position(0.0, q);
  sc.theta_initial = q;
  const Scenario back = io::load_scenario_string(io::scenario_to_yaml(sc), "round trip");
  ASSERT_TRUE(back.trajectory.enabled);
  EXPECT_EQ(back.trajectory.period, 5.0);
  EXPECT_EQ(back.trajectory.a, sc.trajectory.a);
  EXPECT_EQ(back.trajectory.b, sc.trajectory.b);
  EXPECT_EQ(back.trajectory.q0, sc.trajectory.q0);
  sc.theta_initial[2] += 0.1;
  try {
    io::load_scenario_string(io::scenario_to_yaml(sc), "moved.yaml");
    FAIL() << "a trajectory that does not start at initial.theta was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("on joint 3, the robot at initial.theta"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace spacehil
