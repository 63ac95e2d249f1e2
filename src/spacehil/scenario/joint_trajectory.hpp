#pragma once
// Joint-trajectory mode of the loop (issue 16: excitation for identification): the robot follows
// a given joint trajectory instead of the control law. A finite Fourier series per joint
// (Swevers et al. 1997; identification/excitation.hpp designs it):
//   q_j(t) = q0_j + sum_l a_jl / (w_f l) sin(w_f l t) - b_jl / (w_f l) cos(w_f l t),
// w_f = 2 pi / period. The loop commands, each cycle k of period T, the mean velocity
// (q((k+1) T) - q(k T)) / T, so a robot that integrates its commanded velocities (the test-bed's
// servo setpoint, an FRI overlay) has its setpoint exactly on q at every cycle boundary.
// Fixed capacity: evaluation is allocation-free.
#include <cmath>

#include "spacehil/model/types.hpp"

namespace spacehil {

inline constexpr int kMaxHarmonics = 16;

struct JointTrajectory {
  bool enabled = false;
  double period = 10.0;  // s
  VectorJ q0;            // rad
  using Coefficients =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxJoints, kMaxHarmonics>;
  Coefficients a, b;  // n x L, rad/s
  int harmonics() const { return static_cast<int>(a.cols()); }

  void position(double t, VectorJ& q) const {
    const double wf = 2.0 * 3.14159265358979323846 / period;
    q = q0;
    for (int l = 1; l <= harmonics(); ++l) {
      const double w = wf * l, s = std::sin(w * t), c = std::cos(w * t);
      for (Eigen::Index j = 0; j < q.size(); ++j) q[j] += (a(j, l - 1) * s - b(j, l - 1) * c) / w;
    }
  }
};

}  // namespace spacehil
