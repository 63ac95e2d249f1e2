#include "support/test_support.hpp"

#include <cmath>
#include <numbers>

namespace spacehil::test {

std::string test_data_path(const std::string& relative) {
  return std::string(SPACEHIL_TEST_DATA_DIR) + "/" + relative;
}

std::mt19937_64& rng() {
  static std::mt19937_64 gen(20261213);
  return gen;
}

double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng()); }

Vector3d random_vector3(double scale) {
  return Vector3d(uniform(-scale, scale), uniform(-scale, scale), uniform(-scale, scale));
}

Matrix3d random_rotation() {
  Eigen::Quaterniond q(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
  q.normalize();
  return q.toRotationMatrix();
}

SatellitePose random_pose(double position_scale) {
  return {random_vector3(position_scale), random_rotation()};
}

VectorJ random_joints(const Arm& arm) {
  VectorJ q(arm.n);
  for (int i = 0; i < arm.n; ++i) {
    const JointLimits& l = arm.links[i].limits;
    const double lo = std::isfinite(l.position_min) ? l.position_min : -std::numbers::pi;
    const double hi = std::isfinite(l.position_max) ? l.position_max : std::numbers::pi;
    q[i] = uniform(lo, hi);
  }
  return q;
}

VectorJ random_joint_velocities(int n, double scale) {
  VectorJ v(n);
  for (int i = 0; i < n; ++i) v[i] = uniform(-scale, scale);
  return v;
}

VectorV random_vector_v(int nv, double scale) {
  VectorV v(nv);
  for (int i = 0; i < nv; ++i) v[i] = uniform(-scale, scale);
  return v;
}

double rel_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

}  // namespace spacehil::test
