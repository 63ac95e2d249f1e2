#include "spacehil/dynamics/regressor.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/error.hpp"
#include "spacehil/model/rotations.hpp"

namespace spacehil {
namespace {

// I x = inertia_map(x) [Ixx Ixy Ixz Iyy Iyz Izz]^T for a symmetric I.
inline Eigen::Matrix<double, 3, 6> inertia_map(const Vector3d& x) {
  Eigen::Matrix<double, 3, 6> L;
  L << x[0], x[1], x[2], 0.0, 0.0, 0.0,  //
      0.0, x[0], 0.0, x[1], x[2], 0.0,   //
      0.0, 0.0, x[0], 0.0, x[1], x[2];
  return L;
}

inline Matrix3d inertia_matrix(const Vector10d& pi) {
  Matrix3d I;
  I << pi[4], pi[5], pi[6], pi[5], pi[7], pi[8], pi[6], pi[8], pi[9];
  return I;
}

}  // namespace

int regressor_columns(int n, const RegressorOptions& options) {
  return kLinkParameters * n + (options.friction ? kFrictionParameters * n : 0);
}

void joint_torque_regressor(const FixedBaseModel& model, Data& d, const VectorJ& theta,
                            const VectorJ& dtheta, const VectorJ& ddtheta,
                            Eigen::Ref<Eigen::MatrixXd> Y, const RegressorOptions& options) {
  const Arm& arm = model.arm;
  const int n = arm.n;
  forward_kinematics(model, d, theta);
  // Forward sweep of the RNEA: spatial velocity and acceleration of every link about r_ref
  // (the arm base origin), inertial axes; gravity enters as an upward base acceleration.
  d.V[0].setZero();
  d.A[0].setZero();
  d.A[0].tail<3>() = -model.gravity_ine;
  for (int i = 0; i < n; ++i) {
    const int p = arm.links[i].parent + 1;
    const Vector6d& s = d.S_joint[i];
    const Vector6d v_joint = s * dtheta[i];
    d.V[i + 1] = d.V[p] + v_joint;
    const Vector6d& V = d.V[i + 1];
    // Spatial cross product V x v_joint (motion): what the joint's motion adds as the frame turns.
    Vector6d c;
    c.head<3>() = V.head<3>().cross(v_joint.head<3>());
    c.tail<3>() = V.head<3>().cross(v_joint.tail<3>()) + V.tail<3>().cross(v_joint.head<3>());
    d.A[i + 1] = d.A[p] + s * ddtheta[i] + c;
  }
  Y.setZero();
  for (int i = 0; i < n; ++i) {
    const Matrix3d& R = d.R_ine_link[i];
    const Vector3d p = d.r_link_ine[i] - d.r_ref_ine;
    const Vector3d w = d.V[i + 1].head<3>();
    const Vector3d v_o = d.V[i + 1].tail<3>() + w.cross(p);  // velocity of the link origin
    const Vector3d dw = d.A[i + 1].head<3>();
    const Vector3d a_o = d.A[i + 1].tail<3>() + dw.cross(p) + w.cross(v_o);
    const Vector3d wL = R.transpose() * w, dwL = R.transpose() * dw, aL = R.transpose() * a_o;
    // Newton-Euler about the link origin, link axes, linear in pi_i:
    //   f = m a + (dw x + w x w x) h,   n = I dw + w x (I w) + h x a.
    Eigen::Matrix<double, 3, 10> Bn = Eigen::Matrix<double, 3, 10>::Zero();
    Eigen::Matrix<double, 3, 10> Bf = Eigen::Matrix<double, 3, 10>::Zero();
    const Matrix3d Sw = skew(wL);
    Bf.col(0) = aL;
    Bf.block<3, 3>(0, 1) = skew(dwL) + Sw * Sw;
    Bn.block<3, 3>(0, 1) = -skew(aL);
    Bn.block<3, 6>(0, 4) = inertia_map(dwL) + Sw * inertia_map(wL);
    // Every joint j that supports link i sees this wrench through its axis:
    //   tau_j = s_ang . (R n + p x R f) + s_lin . R f
    //         = (R^T s_ang) . n + (R^T (s_lin + s_ang x p)) . f.
    const std::uint32_t ancestors = d.serial ? ((i + 1 >= 32) ? ~0u : ((1u << (i + 1)) - 1u))
                                             : d.support[i];
    for (int j = i; j >= 0; --j) {
      if (!(ancestors >> j & 1u)) continue;
      const Vector3d s_ang = d.S_joint[j].head<3>();
      const Vector3d s_lin = d.S_joint[j].tail<3>();
      const Vector3d a = R.transpose() * s_ang;
      const Vector3d b = R.transpose() * (s_lin + s_ang.cross(p));
      Y.block<1, 10>(j, kLinkParameters * i).noalias() = a.transpose() * Bn + b.transpose() * Bf;
    }
  }
  if (options.friction) {
    const int f0 = kLinkParameters * n;
    for (int j = 0; j < n; ++j) {
      Y(j, f0 + kFrictionParameters * j) = dtheta[j];
      Y(j, f0 + kFrictionParameters * j + 1) = std::tanh(dtheta[j] / options.friction_smoothing);
      Y(j, f0 + kFrictionParameters * j + 2) = 1.0;
    }
  }
}

Vector10d link_parameters(const RigidBodyInertia& body) {
  const double m = body.mass;
  const Vector3d& c = body.com_F;
  const Matrix3d I_o = body.I_com_F + m * (c.dot(c) * Matrix3d::Identity() - c * c.transpose());
  Vector10d pi;
  pi << m, m * c[0], m * c[1], m * c[2], I_o(0, 0), I_o(0, 1), I_o(0, 2), I_o(1, 1), I_o(1, 2),
      I_o(2, 2);
  return pi;
}

RigidBodyInertia inertia_from_parameters(const Vector10d& pi) {
  if (!(pi[0] > 0.0) || !std::isfinite(pi[0]))
    throw ModelError("inertial parameters: mass " + std::to_string(pi[0]) + " kg is not positive");
  RigidBodyInertia body;
  body.mass = pi[0];
  body.com_F = pi.segment<3>(1) / pi[0];
  const Vector3d& c = body.com_F;
  body.I_com_F = inertia_matrix(pi) - pi[0] * (c.dot(c) * Matrix3d::Identity() - c * c.transpose());
  return body;
}

Eigen::VectorXd inertial_parameters(const Arm& arm) {
  Eigen::VectorXd pi(kLinkParameters * arm.n);
  for (int i = 0; i < arm.n; ++i)
    pi.segment<kLinkParameters>(kLinkParameters * i) = link_parameters(arm.links[i].inertia);
  return pi;
}

void set_inertial_parameters(Arm& arm, const Eigen::VectorXd& pi) {
  if (pi.size() < kLinkParameters * arm.n)
    throw ModelError("inertial parameters: " + std::to_string(pi.size()) + " values for " +
                     std::to_string(arm.n) + " links (need 10 each)");
  for (int i = 0; i < arm.n; ++i) {
    try {
      arm.links[i].inertia = inertia_from_parameters(pi.segment<kLinkParameters>(kLinkParameters * i));
    } catch (const ModelError& e) {
      throw ModelError("link '" + arm.links[i].name + "': " + e.what());
    }
  }
}

Matrix4d pseudo_inertia(const Vector10d& pi) {
  const Matrix3d I = inertia_matrix(pi);
  Matrix4d J;
  J.topLeftCorner<3, 3>() = 0.5 * I.trace() * Matrix3d::Identity() - I;
  J.topRightCorner<3, 1>() = pi.segment<3>(1);
  J.bottomLeftCorner<1, 3>() = pi.segment<3>(1).transpose();
  J(3, 3) = pi[0];
  return J;
}

Vector10d parameters_from_pseudo_inertia(const Matrix4d& J) {
  const Matrix3d S = J.topLeftCorner<3, 3>();  // second moment sum m r r^T
  const Matrix3d I = S.trace() * Matrix3d::Identity() - S;
  Vector10d pi;
  pi << J(3, 3), J(0, 3), J(1, 3), J(2, 3), I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2);
  return pi;
}

double pseudo_inertia_min_eigenvalue(const Vector10d& pi) {
  Eigen::SelfAdjointEigenSolver<Matrix4d> es(pseudo_inertia(pi), Eigen::EigenvaluesOnly);
  return es.eigenvalues()[0];
}

void BaseParameters::reduce(const Eigen::Ref<const Eigen::MatrixXd>& Y,
                            Eigen::Ref<Eigen::MatrixXd> Y_b) const {
  for (int k = 0; k < rank; ++k) Y_b.col(k) = Y.col(independent[static_cast<std::size_t>(k)]);
}

BaseParameters base_parameters(const FixedBaseModel& model, const RegressorOptions& options,
                               int samples, std::uint64_t seed, double tolerance) {
  const int n = model.arm.n;
  const int p = regressor_columns(n, options);
  if (samples * n < p) samples = (p + n - 1) / n * 2;
  Data d(model);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd W(static_cast<Eigen::Index>(samples) * n, p);
  Eigen::MatrixXd Y(n, p);
  VectorJ q(n), dq(n), ddq(n);
  for (int k = 0; k < samples; ++k) {
    for (int j = 0; j < n; ++j) {
      const JointLimits& lim = model.arm.links[j].limits;
      const double lo = std::isfinite(lim.position_min) ? lim.position_min : -M_PI;
      const double hi = std::isfinite(lim.position_max) ? lim.position_max : M_PI;
      q[j] = 0.5 * (lo + hi) + 0.5 * (hi - lo) * u(rng);
      dq[j] = std::min(3.0, lim.velocity_max) * u(rng);
      ddq[j] = 10.0 * u(rng);
    }
    joint_torque_regressor(model, d, q, dq, ddq, Y, options);
    W.middleRows(static_cast<Eigen::Index>(k) * n, n) = Y;
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(W);
  const Eigen::MatrixXd R = qr.matrixR().topRows(p).triangularView<Eigen::Upper>();
  const double r00 = std::abs(R(0, 0));
  int r = 0;
  while (r < p && std::abs(R(r, r)) > tolerance * r00) ++r;
  BaseParameters b;
  b.columns = p;
  b.rank = r;
  b.tolerance = tolerance;
  const auto& perm = qr.colsPermutation().indices();
  for (int k = 0; k < p; ++k) (k < r ? b.independent : b.dependent).push_back(perm[k]);
  // Y_d = Y_i beta with beta = R11^-1 R12 (exact for the sampled states; numerically zero
  // entries are cleaned so that the reported map shows the structure).
  b.beta = R.topLeftCorner(r, r).triangularView<Eigen::Upper>().solve(R.topRightCorner(r, p - r));
  for (Eigen::Index i = 0; i < b.beta.size(); ++i)
    if (std::abs(b.beta.data()[i]) < 1e-10) b.beta.data()[i] = 0.0;
  b.K = Eigen::MatrixXd::Zero(r, p);
  for (int k = 0; k < r; ++k) {
    b.K(k, b.independent[static_cast<std::size_t>(k)]) = 1.0;
    for (int l = 0; l < p - r; ++l) b.K(k, b.dependent[static_cast<std::size_t>(l)]) = b.beta(k, l);
  }
  return b;
}

}  // namespace spacehil
