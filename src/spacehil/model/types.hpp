#pragma once
// Fixed-capacity Eigen types of the core. Vectors over joints have a runtime size n <= kMaxJoints
// but inline storage, so the hot paths never touch the heap.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace spacehil {

// Two 7-joint arms and appendage joints on one spacecraft.
inline constexpr int kMaxJoints = 20;
inline constexpr int kMaxEndEffectors = 4;
inline constexpr int kMaxDof = 6 + kMaxJoints;  // satellite (6) + arm joints

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// Joint-space vector (size n).
using VectorJ = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxJoints, 1>;
// Generalised-velocity vector q_v = [v_s; omega_s; dtheta_m] (size 6 + n), eq. 2.
using VectorV = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxDof, 1>;
// 6 x n matrices: J_m, H3, J_d.
using Matrix6J = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::ColMajor, 6, kMaxJoints>;
// (6+n) x (6+n) mass matrix of eq. 4.
using MatrixVV =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxDof, kMaxDof>;
// n x n joint-space matrices.
// The controller's task: the end effectors it drives, stacked (6 rows each).
inline constexpr int kMaxTask = 6 * kMaxEndEffectors;
using VectorT = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxTask, 1>;
using MatrixTJ =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxTask, kMaxJoints>;
using MatrixTT =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxTask, kMaxTask>;
using MatrixJJ =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxJoints, kMaxJoints>;

}  // namespace spacehil
