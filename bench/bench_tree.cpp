// The two-arm servicer of scenarios/robots/two_arm_servicer.urdf (17 joints, nv = 23; both tool
// points as end effectors), ours against MuJoCo 2.2.2 on our MJCF export of the same tree, the
// same 64 states: model-plant quantities (FK, J_s, J_m of both end effectors, H2, H3, J_d of
// both) and forward dynamics (M, its factorisation, bias, solve).
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <cstring>
#include <random>
#include <vector>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/io/urdf.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/mujoco/mjcf.hpp"
#include "spacehil/mujoco/mujoco_model.hpp"

using namespace spacehil;

namespace {

struct TreeStates {
  SystemModel model;
  std::vector<SatellitePose> pose;
  std::vector<VectorJ> theta;
  std::vector<VectorV> q_v, Q;
  std::vector<std::vector<double>> qpos, qvel, qfrc;
  TreeStates() {
    io::UrdfTreeOptions o;
    o.end_effectors = {"left_tcp", "right_tcp"};
    const io::UrdfSystem s = io::system_from_urdf_file(
        std::string(SPACEHIL_SOURCE_DIR) + "/scenarios/robots/two_arm_servicer.urdf", o);
    model.satellite = s.satellite;
    model.arm = s.arm;
    mujoco::MujocoModel mj(model);
    std::mt19937_64 gen(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const int n = model.arm.n, nv = model.nv();
    for (int k = 0; k < 64; ++k) {
      SatellitePose p;
      p.r_s_ine = Vector3d(u(gen), u(gen), u(gen));
      p.R_ine_sat = Eigen::Quaterniond(u(gen), u(gen), u(gen), u(gen)).normalized().toRotationMatrix();
      VectorJ th(n);
      for (int i = 0; i < n; ++i) th[i] = 1.5 * u(gen);
      VectorV v(nv), f(nv);
      for (int i = 0; i < nv; ++i) {
        v[i] = u(gen);
        f[i] = i < 6 ? 0.0 : 10.0 * u(gen);
      }
      pose.push_back(p);
      theta.push_back(th);
      q_v.push_back(v);
      Q.push_back(f);
      mj.set_state(p, th, v);
      mj.set_generalized_force(f);
      qpos.emplace_back(mj.data()->qpos, mj.data()->qpos + mj.model()->nq);
      qvel.emplace_back(mj.data()->qvel, mj.data()->qvel + nv);
      qfrc.emplace_back(mj.data()->qfrc_applied, mj.data()->qfrc_applied + nv);
    }
  }
};

TreeStates& states() {
  static TreeStates s;
  return s;
}

// Runs `call(S, d, i)` over the 64 states in turn.
template <class F>
void over_states(benchmark::State& st, F call) {
  TreeStates& S = states();
  Data d(S.model);
  std::size_t k = 0;
  for (auto _ : st) call(S, d, k++ & 63);
}

void BM_Tree_ModelPlantQuantities(benchmark::State& st) {
  over_states(st, [](TreeStates& S, Data& d, std::size_t i) {
    compute_model_plant(S.model, d, S.pose[i], S.theta[i]);
    benchmark::DoNotOptimize(d.ee[1].J_d);
  });
}
BENCHMARK(BM_Tree_ModelPlantQuantities);

void BM_Tree_ForwardDynamics(benchmark::State& st) {
  over_states(st, [](TreeStates& S, Data& d, std::size_t i) {
    forward_dynamics(S.model, d, S.pose[i], S.theta[i], S.q_v[i], S.Q[i]);
    benchmark::DoNotOptimize(d.qdd);
  });
}
BENCHMARK(BM_Tree_ForwardDynamics);

// What every dynamics call starts with: link frames and the mass distribution.
void BM_Tree_KinematicsAndMassDistribution(benchmark::State& st) {
  over_states(st, [](TreeStates& S, Data& d, std::size_t i) {
    forward_kinematics(S.model, d, S.pose[i], S.theta[i]);
    update_mass_distribution(S.model.arm, &S.model.satellite, d);
    benchmark::DoNotOptimize(d.I_sub);
  });
}
BENCHMARK(BM_Tree_KinematicsAndMassDistribution);

void BM_Tree_MassMatrix(benchmark::State& st) {
  over_states(st, [](TreeStates& S, Data& d, std::size_t i) {
    crba(S.model, d, S.pose[i], S.theta[i]);
    benchmark::DoNotOptimize(d.M);
  });
}
BENCHMARK(BM_Tree_MassMatrix);

void BM_Tree_NonlinearEffects(benchmark::State& st) {
  over_states(st, [](TreeStates& S, Data& d, std::size_t i) {
    nonlinear_effects(S.model, d, S.pose[i], S.theta[i], S.q_v[i]);
    benchmark::DoNotOptimize(d.nle);
  });
}
BENCHMARK(BM_Tree_NonlinearEffects);

struct Mj {
  mujoco::MujocoModel model{states().model};
  int site[2];
  Mj() {
    const mujoco::MjcfNames names = mujoco::mjcf_names(states().model);
    for (int e = 0; e < 2; ++e) site[e] = model.id(mjOBJ_SITE, names.ee_sites[static_cast<std::size_t>(e)]);
  }
};

void load(const mjModel* m, mjData* d, const std::vector<double>& qp, const std::vector<double>& qv) {
  std::memcpy(d->qpos, qp.data(), sizeof(double) * m->nq);
  std::memcpy(d->qvel, qv.data(), sizeof(double) * m->nv);
}

void BM_MJ_Tree_ModelPlantQuantities(benchmark::State& st) {
  // Position stage, mass matrix, both site Jacobians, J_d = J_m - J_s M_s^-1 M_sm for both.
  TreeStates& S = states();
  Mj mj;
  const mjModel* m = mj.model.model();
  mjData* d = mj.model.data();
  constexpr int nv = 23, n = 17;
  Eigen::Matrix<double, 3, nv, Eigen::RowMajor> jacp, jacr;
  Eigen::Matrix<double, nv, nv, Eigen::RowMajor> M;
  Eigen::Matrix<double, 6, n> J_d[2];
  std::size_t k = 0;
  for (auto _ : st) {
    const std::size_t i = k++ & 63;
    load(m, d, S.qpos[i], S.qvel[i]);
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_crb(m, d);
    mj_fullM(m, M.data(), d->qM);
    const Eigen::Matrix<double, 6, n> X =
        Eigen::LLT<Eigen::Matrix<double, 6, 6>>(M.topLeftCorner<6, 6>()).solve(M.topRightCorner<6, n>());
    for (int e = 0; e < 2; ++e) {
      mj_jacSite(m, d, jacp.data(), jacr.data(), mj.site[e]);
      Eigen::Matrix<double, 6, nv> J;
      J << jacp, jacr;
      J_d[e] = J.rightCols<n>() - J.leftCols<6>() * X;
    }
    benchmark::DoNotOptimize(J_d[1]);
  }
}
BENCHMARK(BM_MJ_Tree_ModelPlantQuantities);

void BM_MJ_Tree_ForwardDynamics(benchmark::State& st) {
  TreeStates& S = states();
  Mj mj;
  const mjModel* m = mj.model.model();
  mjData* d = mj.model.data();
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
BENCHMARK(BM_MJ_Tree_ForwardDynamics);

}  // namespace
