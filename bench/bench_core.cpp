// Core algorithms on the paper's system (satellite + iiwa 14, nv = 13), median per call.
#include <benchmark/benchmark.h>

#include "bench_states.hpp"
#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/kinematics/kinematics.hpp"

using namespace spacehil;

namespace {

void BM_ForwardKinematics(benchmark::State& st) {
  BenchStates s;
  Data d(s.model);
  std::size_t k = 0;
  for (auto _ : st) {
    const auto& x = s.next(k);
    forward_kinematics(s.model, d, x.pose, x.theta);
    benchmark::DoNotOptimize(d.ee[0].r_ee_ine);
  }
}
BENCHMARK(BM_ForwardKinematics);

void BM_ModelPlantQuantities(benchmark::State& st) {
  // FK, J_s, J_m, H2, H3, J_d: everything the HIL loop needs each cycle (eqs. 5-8).
  BenchStates s;
  Data d(s.model);
  std::size_t k = 0;
  for (auto _ : st) {
    const auto& x = s.next(k);
    compute_model_plant(s.model, d, x.pose, x.theta);
    benchmark::DoNotOptimize(d.ee[0].J_d);
  }
}
BENCHMARK(BM_ModelPlantQuantities);

void BM_MassMatrix(benchmark::State& st) {
  BenchStates s;
  Data d(s.model);
  std::size_t k = 0;
  for (auto _ : st) {
    const auto& x = s.next(k);
    crba(s.model, d, x.pose, x.theta);
    benchmark::DoNotOptimize(d.M);
  }
}
BENCHMARK(BM_MassMatrix);

void BM_InverseDynamics(benchmark::State& st) {
  BenchStates s;
  Data d(s.model);
  std::size_t k = 0;
  for (auto _ : st) {
    const auto& x = s.next(k);
    rnea(s.model, d, x.pose, x.theta, x.q_v, x.dq_v);
    benchmark::DoNotOptimize(d.tau);
  }
}
BENCHMARK(BM_InverseDynamics);

void BM_ForwardDynamics(benchmark::State& st) {
  BenchStates s;
  Data d(s.model);
  std::size_t k = 0;
  for (auto _ : st) {
    const auto& x = s.next(k);
    forward_dynamics(s.model, d, x.pose, x.theta, x.q_v, x.Q);
    benchmark::DoNotOptimize(d.qdd);
  }
}
BENCHMARK(BM_ForwardDynamics);

void BM_FixedBaseInverseDynamics(benchmark::State& st) {
  BenchStates s;
  FixedBaseModel fb;
  fb.arm = s.model.arm;
  Data d(fb);
  std::size_t k = 0;
  for (auto _ : st) {
    const auto& x = s.next(k);
    rnea(fb, d, x.theta, x.q_v.tail(7), x.dq_v.tail(7));
    benchmark::DoNotOptimize(d.tau);
  }
}
BENCHMARK(BM_FixedBaseInverseDynamics);

void BM_FixedBaseForwardDynamics(benchmark::State& st) {
  BenchStates s;
  FixedBaseModel fb;
  fb.arm = s.model.arm;
  Data d(fb);
  std::size_t k = 0;
  for (auto _ : st) {
    const auto& x = s.next(k);
    forward_dynamics(fb, d, x.theta, x.q_v.tail(7), x.Q.tail(7));
    benchmark::DoNotOptimize(d.qdd);
  }
}
BENCHMARK(BM_FixedBaseForwardDynamics);

}  // namespace
