#pragma once
// A fixed, reproducible set of random states so that every benchmark (ours and MuJoCo's)
// works through the same inputs and no branch predictor learns a single state.
#include <random>
#include <vector>

#include "spacehil/model/builtin.hpp"
#include "spacehil/model/data.hpp"

namespace spacehil {

struct BenchState {
  SatellitePose pose;
  VectorJ theta;
  VectorV q_v, dq_v, Q;
};

struct BenchStates {
  SystemModel model = builtin::paper_system();
  std::vector<BenchState> states;
  explicit BenchStates(int count = 64, unsigned seed = 7) {
    std::mt19937_64 gen(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k < count; ++k) {
      BenchState s;
      s.pose.r_s_ine = Vector3d(u(gen), u(gen), u(gen));
      Eigen::Quaterniond q(u(gen), u(gen), u(gen), u(gen));
      s.pose.R_ine_sat = q.normalized().toRotationMatrix();
      s.theta.resize(model.arm.n);
      s.q_v.resize(model.nv());
      s.dq_v.resize(model.nv());
      s.Q.resize(model.nv());
      for (int i = 0; i < model.arm.n; ++i) s.theta[i] = 2.0 * u(gen);
      for (int i = 0; i < model.nv(); ++i) {
        s.q_v[i] = u(gen);
        s.dq_v[i] = u(gen);
        s.Q[i] = i < 6 ? 0.0 : 10.0 * u(gen);
      }
      states.push_back(s);
    }
  }
  const BenchState& next(std::size_t& k) const { return states[k++ & (states.size() - 1)]; }
};

}  // namespace spacehil
