// MuJoCo 2.2.2 on the same model and the same states, each quantity computed from scratch
// (position stage, velocity stage, Jacobians, solves), as the peer of bench_core.cpp.
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <cstring>
#include <vector>

#include "bench_states.hpp"
#include "spacehil/mujoco/mujoco_model.hpp"

using namespace spacehil;

namespace {

struct MjStates {
  BenchStates s;
  mujoco::MujocoModel floating{s.model};
  mujoco::MujocoModel fixed{[&] {
    FixedBaseModel fb;
    fb.arm = s.model.arm;
    return fb;
  }()};
  std::vector<std::vector<double>> qpos, qvel, qacc, qfrc, fqpos, fqvel, fqacc, fqfrc;
  MjStates() {
    for (const auto& x : s.states) {
      floating.set_state(x.pose, x.theta, x.q_v);
      floating.set_acceleration(x.dq_v);
      floating.set_generalized_force(x.Q);
      const mjModel* m = floating.model();
      const mjData* d = floating.data();
      qpos.emplace_back(d->qpos, d->qpos + m->nq);
      qvel.emplace_back(d->qvel, d->qvel + m->nv);
      qacc.emplace_back(d->qacc, d->qacc + m->nv);
      qfrc.emplace_back(d->qfrc_applied, d->qfrc_applied + m->nv);
      fqpos.emplace_back(x.theta.data(), x.theta.data() + 7);
      fqvel.emplace_back(x.q_v.data() + 6, x.q_v.data() + 13);
      fqacc.emplace_back(x.dq_v.data() + 6, x.dq_v.data() + 13);
      fqfrc.emplace_back(x.Q.data() + 6, x.Q.data() + 13);
    }
  }
};

MjStates& states() {
  static MjStates st;
  return st;
}

void load(const mjModel* m, mjData* d, const std::vector<double>& qp, const std::vector<double>& qv) {
  std::memcpy(d->qpos, qp.data(), sizeof(double) * m->nq);
  std::memcpy(d->qvel, qv.data(), sizeof(double) * m->nv);
}

void BM_MJ_ForwardKinematics(benchmark::State& st) {
  MjStates& S = states();
  const mjModel* m = S.floating.model();
  mjData* d = S.floating.data();
  std::size_t k = 0;
  for (auto _ : st) {
    const std::size_t i = k++ & 63;
    load(m, d, S.qpos[i], S.qvel[i]);
    mj_kinematics(m, d);
    benchmark::DoNotOptimize(d->site_xpos[0]);
  }
}
BENCHMARK(BM_MJ_ForwardKinematics);

void BM_MJ_ModelPlantQuantities(benchmark::State& st) {
  // Position stage, mass matrix, EE site Jacobian, then J_d = J_m - J_s M_s^-1 M_sm.
  MjStates& S = states();
  const mjModel* m = S.floating.model();
  mjData* d = S.floating.data();
  const int site = S.floating.ee_site();
  Eigen::Matrix<double, 3, 13, Eigen::RowMajor> jacp, jacr;
  Eigen::Matrix<double, 13, 13, Eigen::RowMajor> M;
  Eigen::Matrix<double, 6, 7> J_d;
  std::size_t k = 0;
  for (auto _ : st) {
    const std::size_t i = k++ & 63;
    load(m, d, S.qpos[i], S.qvel[i]);
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_crb(m, d);
    mj_jacSite(m, d, jacp.data(), jacr.data(), site);
    mj_fullM(m, M.data(), d->qM);
    Eigen::Matrix<double, 6, 13> J;
    J << jacp, jacr;
    const Eigen::Matrix<double, 6, 7> X =
        Eigen::LLT<Eigen::Matrix<double, 6, 6>>(M.topLeftCorner<6, 6>()).solve(M.topRightCorner<6, 7>());
    J_d = J.rightCols<7>() - J.leftCols<6>() * X;
    benchmark::DoNotOptimize(J_d);
  }
}
BENCHMARK(BM_MJ_ModelPlantQuantities);

void BM_MJ_MassMatrix(benchmark::State& st) {
  MjStates& S = states();
  const mjModel* m = S.floating.model();
  mjData* d = S.floating.data();
  std::vector<double> M(m->nv * m->nv);
  std::size_t k = 0;
  for (auto _ : st) {
    const std::size_t i = k++ & 63;
    load(m, d, S.qpos[i], S.qvel[i]);
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_crb(m, d);
    mj_fullM(m, M.data(), d->qM);
    benchmark::DoNotOptimize(M.data());
  }
}
BENCHMARK(BM_MJ_MassMatrix);

void BM_MJ_InverseDynamics(benchmark::State& st) {
  MjStates& S = states();
  const mjModel* m = S.floating.model();
  mjData* d = S.floating.data();
  std::vector<double> tau(m->nv);
  std::size_t k = 0;
  for (auto _ : st) {
    const std::size_t i = k++ & 63;
    load(m, d, S.qpos[i], S.qvel[i]);
    std::memcpy(d->qacc, S.qacc[i].data(), sizeof(double) * m->nv);
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_comVel(m, d);
    mj_rne(m, d, 1, tau.data());
    benchmark::DoNotOptimize(tau.data());
  }
}
BENCHMARK(BM_MJ_InverseDynamics);

void BM_MJ_ForwardDynamics(benchmark::State& st) {
  // The unconstrained pipeline: M, its factorisation, bias forces, solve.
  MjStates& S = states();
  const mjModel* m = S.floating.model();
  mjData* d = S.floating.data();
  std::vector<double> rhs(m->nv), qacc(m->nv);
  std::size_t k = 0;
  for (auto _ : st) {
    const std::size_t i = k++ & 63;
    load(m, d, S.qpos[i], S.qvel[i]);
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_crb(m, d);
    mj_factorM(m, d);
    mj_comVel(m, d);
    mj_rne(m, d, 0, d->qfrc_bias);
    for (int j = 0; j < m->nv; ++j) rhs[j] = S.qfrc[i][j] - d->qfrc_bias[j];
    mj_solveM(m, d, qacc.data(), rhs.data(), 1);
    benchmark::DoNotOptimize(qacc.data());
  }
}
BENCHMARK(BM_MJ_ForwardDynamics);

void BM_MJ_Forward(benchmark::State& st) {
  // mj_forward as a user would call it (all stages; contacts disabled in the model).
  MjStates& S = states();
  const mjModel* m = S.floating.model();
  mjData* d = S.floating.data();
  std::size_t k = 0;
  for (auto _ : st) {
    const std::size_t i = k++ & 63;
    load(m, d, S.qpos[i], S.qvel[i]);
    std::memcpy(d->qfrc_applied, S.qfrc[i].data(), sizeof(double) * m->nv);
    mj_forward(m, d);
    benchmark::DoNotOptimize(d->qacc[0]);
  }
}
BENCHMARK(BM_MJ_Forward);

void BM_MJ_FixedBaseInverseDynamics(benchmark::State& st) {
  MjStates& S = states();
  const mjModel* m = S.fixed.model();
  mjData* d = S.fixed.data();
  std::vector<double> tau(m->nv);
  std::size_t k = 0;
  for (auto _ : st) {
    const std::size_t i = k++ & 63;
    load(m, d, S.fqpos[i], S.fqvel[i]);
    std::memcpy(d->qacc, S.fqacc[i].data(), sizeof(double) * m->nv);
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_comVel(m, d);
    mj_rne(m, d, 1, tau.data());
    benchmark::DoNotOptimize(tau.data());
  }
}
BENCHMARK(BM_MJ_FixedBaseInverseDynamics);

void BM_MJ_FixedBaseForwardDynamics(benchmark::State& st) {
  MjStates& S = states();
  const mjModel* m = S.fixed.model();
  mjData* d = S.fixed.data();
  std::vector<double> rhs(m->nv), qacc(m->nv);
  std::size_t k = 0;
  for (auto _ : st) {
    const std::size_t i = k++ & 63;
    load(m, d, S.fqpos[i], S.fqvel[i]);
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_crb(m, d);
    mj_factorM(m, d);
    mj_comVel(m, d);
    mj_rne(m, d, 0, d->qfrc_bias);
    for (int j = 0; j < m->nv; ++j) rhs[j] = S.fqfrc[i][j] - d->qfrc_bias[j];
    mj_solveM(m, d, qacc.data(), rhs.data(), 1);
    benchmark::DoNotOptimize(qacc.data());
  }
}
BENCHMARK(BM_MJ_FixedBaseForwardDynamics);

}  // namespace
