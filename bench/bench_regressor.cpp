// The joint-torque regressor Y(q, dq, ddq) of the fixed-base iiwa 14 against the RNEA on the same
// states in the same run (issue 16's target: Y within 3x of the inverse dynamics), and the
// identification of a 60 s, 1 kHz log (BM_Identify60s in bench_identification.cpp).
#include <benchmark/benchmark.h>

#include "bench_states.hpp"
#include "spacehil/dynamics/regressor.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"

using namespace spacehil;

namespace {

FixedBaseModel fixed_iiwa(const BenchStates& s) {
  FixedBaseModel fb;
  fb.arm = s.model.arm;
  return fb;
}

void BM_Regressor_Rnea(benchmark::State& st) {
  BenchStates s;
  const FixedBaseModel fb = fixed_iiwa(s);
  Data d(fb);
  std::size_t k = 0;
  for (auto _ : st) {
    const auto& x = s.next(k);
    rnea(fb, d, x.theta, x.q_v.tail(7), x.dq_v.tail(7));
    benchmark::DoNotOptimize(d.tau);
  }
}
BENCHMARK(BM_Regressor_Rnea);

void BM_Regressor_Y(benchmark::State& st) {
  BenchStates s;
  const FixedBaseModel fb = fixed_iiwa(s);
  Data d(fb);
  Eigen::MatrixXd Y(7, regressor_columns(7));
  std::size_t k = 0;
  for (auto _ : st) {
    const auto& x = s.next(k);
    joint_torque_regressor(fb, d, x.theta, x.q_v.tail(7), x.dq_v.tail(7), Y);
    benchmark::DoNotOptimize(Y.data());
  }
}
BENCHMARK(BM_Regressor_Y);

}  // namespace
