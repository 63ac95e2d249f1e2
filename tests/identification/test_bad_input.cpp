// Input nothing can be identified from: each is refused with a message that says why.
#include <gtest/gtest.h>

#include "ground_truth.hpp"
#include "spacehil/identification/identify.hpp"

namespace spacehil {
namespace {

using identification::IdentificationError;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const IdentificationError& e) {
    return e.what();
  }
  return "";
}

struct Arrays {
  std::vector<double> t, period;
  Eigen::MatrixXd theta, tau;
};

Arrays moving(double duration, double amplitude) {
  Arrays a;
  const int N = static_cast<int>(duration * 1000.0);
  a.theta.resize(N, 7);
  a.tau.resize(N, 7);
  for (int k = 0; k < N; ++k) {
    a.t.push_back(0.001 * k);
    a.period.push_back(0.001);
    for (int j = 0; j < 7; ++j) {
      a.theta(k, j) = 0.3 + amplitude * std::sin(0.001 * k * (1.0 + j));
      a.tau(k, j) = 1.0 + 0.1 * j;
    }
  }
  return a;
}

TEST(IdentifyBadInput, TooShortAtRestNanAndUnexcitedAreRefusedWithTheReason) {
  const Arrays shortrun = moving(1.0, 0.5);
  EXPECT_NE(error_of([&] { identification::prepare_arrays("short.h5", shortrun.t, shortrun.theta, shortrun.tau, shortrun.period); })
                .find("too short: 0.999 s"),
            std::string::npos);
  const Arrays rest = moving(5.0, 0.001);
  EXPECT_NE(error_of([&] { identification::prepare_arrays("rest.h5", rest.t, rest.theta, rest.tau, rest.period); })
                .find("the arm did not move"),
            std::string::npos);
  Arrays nan = moving(5.0, 0.5);
  nan.tau(100, 3) = NAN;
  EXPECT_NE(error_of([&] { identification::prepare_arrays("nan.h5", nan.t, nan.theta, nan.tau, nan.period); })
                .find("nan.h5: tau_measured holds NaN"),
            std::string::npos);
  Arrays zero = moving(5.0, 0.5);
  zero.tau.setZero();
  EXPECT_NE(error_of([&] { identification::prepare_arrays("zero.h5", zero.t, zero.theta, zero.tau, zero.period); })
                .find("joint torques are zero"),
            std::string::npos);
  // Moving, but joint 7 stands still: its link's inertia about its axis and its friction are
  // not excited.
  Arrays weak = moving(5.0, 0.5);
  weak.theta.col(6).setConstant(0.2);
  const auto data = identification::prepare_arrays("weak.h5", weak.t, weak.theta, weak.tau, weak.period);
  const std::string e = error_of([&] { identification::identify(test::prior_iiwa(), {data}); });
  EXPECT_NE(e.find("do not excite every base parameter"), std::string::npos) << e;
}

}  // namespace
}  // namespace spacehil
