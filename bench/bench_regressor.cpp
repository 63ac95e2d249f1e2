// The joint-torque regressor Y(q, dq, ddq) of the fixed-base iiwa 14 against the RNEA on the same
// states in the same run (issue 16's target: Y within 3x of the inverse dynamics), and the
// identification of a 60 s, 1 kHz log (BM_Identify60s in bench_identification.cpp).
#include <benchmark/benchmark.h>

#include "bench_states.hpp"
#include "spacehil/dynamics/regressor.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include <random>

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

#include "spacehil/identification/excitation.hpp"
#include "spacehil/identification/identify.hpp"

namespace {

// Identification of a 60 s, 1 kHz log (issue 16: "in seconds"): a 10 s excitation period played
// 6 times, torques by the RNEA plus 0.3 N m noise, then everything `spacehil identify` does
// (smoothing spline of 60000 samples x 7 joints, regressor at every sample, OLS, WLS, Ceres).
void BM_Identify60sLog(benchmark::State& st) {
  FixedBaseModel m;
  m.arm = builtin::iiwa14_paper();
  const auto lim = identification::limits_from_model(m.arm);
  const BaseParameters base = base_parameters(m);
  const auto tr = identification::random_fourier(m, lim, 10.0, 5, 3, base, RegressorOptions{});
  const int N = 60000;
  std::vector<double> t(N), period(N, 0.001);
  Eigen::MatrixXd theta(N, 7), tau(N, 7);
  Data d(m);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.3);
  VectorJ q, dq, ddq;
  for (int k = 0; k < N; ++k) {
    t[k] = 0.001 * (k + 1);
    tr.evaluate(t[k] - 0.0005, q, dq, ddq);
    rnea(m, d, q, dq, ddq);
    for (int j = 0; j < 7; ++j) tau(k, j) = d.tau[j] + noise(rng);
    tr.evaluate(t[k], q, dq, ddq);
    theta.row(k) = q.transpose();
  }
  for (auto _ : st) {
    const auto data = identification::prepare_arrays("bench", t, theta, tau, period);
    const auto r = identification::identify(m, {data});
    benchmark::DoNotOptimize(r.consistent.full.data());
  }
}
BENCHMARK(BM_Identify60sLog)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
