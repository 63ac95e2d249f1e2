#pragma once
// Shared helpers of the test executables: random states, test-data paths, comparisons.
#include <random>
#include <string>

#include "spacehil/model/data.hpp"

namespace spacehil::test {

// Path below tests/data (inputs written outside this project; see tests/data/README.md).
std::string test_data_path(const std::string& relative);

// Reproducible random generator per test.
std::mt19937_64& rng();
double uniform(double lo, double hi);
Vector3d random_vector3(double scale);
Matrix3d random_rotation();
SatellitePose random_pose(double position_scale = 1.0);
// Joint angles uniformly inside the joint limits (or +-pi when unlimited).
VectorJ random_joints(const Arm& arm);
VectorJ random_joint_velocities(int n, double scale = 1.0);
VectorV random_vector_v(int nv, double scale = 1.0);

// max |a - b| / max(1, max |b|): relative to the reference's magnitude.
double rel_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

}  // namespace spacehil::test
