// Conservation laws along integrated trajectories of the paper system (zero gravity, no base
// wrench): momentum stays zero, the system CoM stays put, kinetic energy equals the work of the
// joint torques. And the fixed-base arm in gravity conserves total energy. Also the flat state
// layout (pack/unpack, quaternion rate, external wrench convention).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <string>

#include "spacehil/dynamics/floating_state.hpp"
#include "spacehil/dynamics/integrators.hpp"
#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/rotations.hpp"
#include "support/test_support.hpp"

namespace spacehil {
namespace {

namespace fi = floating_index;

// ---- The driven free-floating system --------------------------------------------------------
// Smooth joint torques, zero at t = 0, a different frequency per joint:
//   tau_i = A_i sin(w_i t),  A_i = M_ii(theta_0) * 0.5 rad/s^2,
// i.e. scaled by each joint's own inertia so that every joint swings by a few tenths of a
// radian (a few N m on joints 1-4, a few hundredths on the wrist, whose link inertias are
// ~100 times smaller; equal torques would spin the wrist up to ~100 rad/s).
constexpr double kDriveAcceleration = 0.5;  // rad/s^2
constexpr double kDriveFrequency[kMaxJoints] = {1.1, 0.7, 1.9, 1.3, 2.3, 1.7, 2.9, 1, 1, 1};

VectorJ drive_amplitudes(const SystemModel& m) {
  Data d(m);
  crba(m, d, SatellitePose{}, builtin::paper_scenario().theta_initial);
  const int n = m.arm.n;
  VectorJ amp(n);
  // Effective inertia of joint i alone (all else free): 1 / (M^-1)_ii.
  const MatrixVV Minv = d.M.inverse();
  for (int i = 0; i < n; ++i) amp[i] = kDriveAcceleration / Minv(6 + i, 6 + i);
  return amp;
}

// State augmented with the work W = int tau . dtheta dt (last entry).
struct DrivenSystem {
  explicit DrivenSystem(const SystemModel& m) : dyn(m), n(m.arm.n), amp(drive_amplitudes(m)) {}
  FloatingDynamics dyn;
  int n;
  VectorJ amp;
  VectorJ torque(double t) const {
    VectorJ tau(n);
    for (int i = 0; i < n; ++i) tau[i] = amp[i] * std::sin(kDriveFrequency[i] * t);
    return tau;
  }
  void operator()(double t, const StateVector& x, StateVector& dx) {
    const VectorJ tau = torque(t);
    dyn.derivative(x, tau, dx);
    dx[floating_state_size(n)] = tau.dot(x.segment(fi::joint_velocity(n), n));
  }
};

// Invariants at a state, two ways.
struct Invariants {
  Vector6d PL;          // [P; L] from momentum() (H2, H3 of eq. 6)
  Vector6d PL_bodies;   // summed body by body
  Vector3d com;         // system CoM
  double T = 0.0;       // kinetic_energy()
  double T_crba = 0.0;  // 1/2 q_v^T M q_v
};

Invariants invariants(const SystemModel& m, Data& d, const StateVector& x) {
  const int n = m.arm.n;
  SatellitePose pose;
  VectorJ theta;
  VectorV q_v;
  unpack_floating_state(x, n, pose, theta, q_v);
  Invariants inv;
  crba(m, d, pose, theta);  // FK, mass distribution, H2, H3, M
  inv.PL = momentum(d, q_v);
  inv.T = kinetic_energy(m, d, q_v);
  inv.T_crba = 0.5 * q_v.dot(d.M * q_v);

  // Body by body from link CoM positions and velocities (no composite inertias).
  const Vector3d v_s = q_v.head<3>(), w_s = q_v.segment<3>(3);
  const Vector3d r_s = pose.r_s_ine;
  double m_tot = m.satellite.mass;
  Vector3d P = m.satellite.mass * v_s;
  Vector3d L = d.I_sat_ine * w_s;  // about r_s
  Vector3d first_moment = m.satellite.mass * r_s;
  for (int i = 0; i < n; ++i) {
    const double mi = m.arm.links[i].inertia.mass;
    const Vector3d c = d.r_com_ine[i];
    Vector3d w = w_s;
    Vector3d v = v_s + w_s.cross(c - r_s);
    for (int j = 0; j <= i; ++j) {
      const Vector3d z = d.R_ine_link[j].col(2);
      w += z * q_v[6 + j];
      v += z.cross(c - d.r_link_ine[j]) * q_v[6 + j];
    }
    P += mi * v;
    L += d.I_com_ine[i] * w + mi * (c - r_s).cross(v);
    first_moment += mi * c;
    m_tot += mi;
  }
  inv.PL_bodies << P, L;
  inv.com = first_moment / m_tot;
  return inv;
}

StateVector paper_initial_state(const SystemModel& m) {
  const builtin::PaperScenario sc = builtin::paper_scenario();
  StateVector x;
  pack_floating_state(SatellitePose{}, sc.theta_initial, VectorV::Zero(m.nv()), x);
  x.conservativeResize(floating_state_size(m.arm.n) + 1);
  x[floating_state_size(m.arm.n)] = 0.0;  // work
  return x;
}

struct RunFigures {
  double P_max = 0.0, L_max = 0.0;  // max |P| (N s), |L| (N m s) along the run
  double PL_routes = 0.0;           // max |PL - PL_bodies|
  double com_drift = 0.0;           // max |r_G - r_G(0)| (m)
  double energy_abs = 0.0;          // max |T - W| (J)
  double energy_rel = 0.0;          // max |T - W| / max W
  double T_routes = 0.0;            // max |T - T_crba|
  double W_max = 0.0, dtheta_max = 0.0, omega_max = 0.0;
  VectorJ dtheta_per_joint;
  StateVector x_end;
  long evaluations = 0;
};

constexpr double kDuration = 4.0;

template <class Stepper>
RunFigures run(const SystemModel& m, Stepper&& advance, double sample_dt) {
  DrivenSystem sys(m);
  Data d(m);
  const int n = m.arm.n;
  StateVector x = paper_initial_state(m);
  const Vector3d com0 = invariants(m, d, x).com;
  RunFigures fig;
  const long n_samples = std::lround(kDuration / sample_dt);
  for (long k = 0; k < n_samples; ++k) {
    const double t0 = static_cast<double>(k) * sample_dt;
    const double t1 = static_cast<double>(k + 1) * sample_dt;
    const IntegrationResult r = advance(sys, t0, t1, x);
    EXPECT_TRUE(r.ok()) << to_string(r.status) << " at t = " << r.t;
    if (!r.ok()) break;
    fig.evaluations += r.evaluations;
    const Invariants inv = invariants(m, d, x);
    const double W = x[floating_state_size(n)];
    fig.P_max = std::max(fig.P_max, inv.PL.head<3>().norm());
    fig.L_max = std::max(fig.L_max, inv.PL.tail<3>().norm());
    fig.PL_routes = std::max(fig.PL_routes, (inv.PL - inv.PL_bodies).norm());
    fig.com_drift = std::max(fig.com_drift, (inv.com - com0).norm());
    fig.energy_abs = std::max(fig.energy_abs, std::fabs(inv.T - W));
    fig.T_routes = std::max(fig.T_routes, std::fabs(inv.T - inv.T_crba));
    fig.W_max = std::max(fig.W_max, std::fabs(W));
    fig.dtheta_max =
        std::max(fig.dtheta_max, x.segment(fi::joint_velocity(n), n).cwiseAbs().maxCoeff());
    if (fig.dtheta_per_joint.size() != n) fig.dtheta_per_joint = VectorJ::Zero(n);
    fig.dtheta_per_joint = fig.dtheta_per_joint.cwiseMax(x.segment(fi::joint_velocity(n), n).cwiseAbs());
    fig.omega_max = std::max(fig.omega_max, x.segment<3>(fi::angular_velocity(n)).norm());
  }
  fig.energy_rel = fig.energy_abs / fig.W_max;
  fig.x_end = x;
  return fig;
}

// Difference of two final states: positions/angles/velocities, and attitude as an angle.
double state_difference(const StateVector& a, const StateVector& b, int n) {
  const double attitude =
      satellite_quaternion(a).normalized().angularDistance(satellite_quaternion(b).normalized());
  const int nx = floating_state_size(n);
  StateVector da = a.head(nx) - b.head(nx);
  da.segment<4>(fi::kQuaternion).setZero();
  return std::max(attitude, da.cwiseAbs().maxCoeff());
}

void print(const std::string& label, const RunFigures& f, double ref_diff) {
  std::cout << std::scientific << std::setprecision(2) << "  " << std::left << std::setw(16)
            << label << std::right << " |P|max " << f.P_max << " N s  |L|max " << f.L_max
            << " N m s  CoM drift " << f.com_drift << " m  |T-W| " << f.energy_abs
            << " J (rel " << f.energy_rel << ")  |x-x_ref| " << ref_diff << "  evals "
            << f.evaluations << std::defaultfloat << std::setprecision(6) << "\n";
}

class FreeFloatingConservation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new SystemModel(builtin::paper_system());
    const SystemModel& m = *model_;
    // Reference: DOPRI5 at a tight tolerance, sampled every 5 ms.
    AdaptiveOptions o;
    o.rtol = 1e-12;
    o.atol = 1e-13;
    DormandPrince54 dp(o);
    reference_ = new RunFigures(run(
        m,
        [&](DrivenSystem& sys, double t0, double t1, StateVector& x) {
          return dp.integrate(sys, t0, t1, x, NormalizeAttitude{});
        },
        0.005));
    for (const char* method : {"BS3", "RK4"}) {
      for (const double h : {0.005, 0.001}) {
        FixedStepIntegrator integ(std::string(method) == "BS3" ? FixedStepMethod::Bs3
                                                                : FixedStepMethod::Rk4);
        figures_[{method, h}] = run(
            m,
            [&](DrivenSystem& sys, double t0, double t1, StateVector& x) {
              return integ.integrate(sys, t0, t1, x, h, NormalizeAttitude{});
            },
            h);
      }
    }
    std::cout << "  paper system, zero gravity, from rest at the scenario's initial joints, "
              << "sinusoidal joint torques, " << kDuration << " s:\n";
    std::cout << "  torque amplitudes [N m]: " << drive_amplitudes(m).transpose() << "\n";
    std::cout << "  max |dtheta_i| [rad/s]: " << reference_->dtheta_per_joint.transpose() << "\n";
    std::cout << "  max |dtheta| " << reference_->dtheta_max << " rad/s, max |omega_s| "
              << reference_->omega_max << " rad/s, max work " << reference_->W_max << " J\n";
    print("DOPRI5 1e-12", *reference_, 0.0);
    for (const auto& [key, f] : figures_) {
      print(key.first + " h=" + std::to_string(static_cast<int>(std::lround(key.second * 1000))) +
                "ms",
            f, state_difference(f.x_end, reference_->x_end, m.arm.n));
    }
  }
  static void TearDownTestSuite() {
    delete model_;
    delete reference_;
    figures_.clear();
  }
  static const RunFigures& fig(const char* method, double h) { return figures_.at({method, h}); }
  static double ref_diff(const char* method, double h) {
    return state_difference(fig(method, h).x_end, reference_->x_end, model_->arm.n);
  }

  static SystemModel* model_;
  static RunFigures* reference_;
  static std::map<std::pair<std::string, double>, RunFigures> figures_;
};
SystemModel* FreeFloatingConservation::model_ = nullptr;
RunFigures* FreeFloatingConservation::reference_ = nullptr;
std::map<std::pair<std::string, double>, RunFigures> FreeFloatingConservation::figures_;

TEST_F(FreeFloatingConservation, TrajectoryIsNonTrivial) {
  // The test means something only if the arm really moves and the satellite reacts.
  EXPECT_GT(reference_->dtheta_max, 0.3);
  EXPECT_GT(reference_->omega_max, 0.01);
  EXPECT_GT(reference_->W_max, 0.5);
}

// Bounds at h = 5 ms, about 5-10 times the measured figures (so a lost order of accuracy, a
// wrong sign or a missing term fails), and the reduction from 5 ms to 1 ms, which for an order-p
// method is 5^p (125 for BS3, 625 for RK4); a third of that is required, as the figures are
// maxima sampled along the run.
struct Bounds {
  int order;
  double P, L, com, energy_rel, ref_diff;
};
Bounds bounds(const std::string& method) {
  if (method == "BS3") return {3, 2e-5, 3e-6, 1e-7, 3e-6, 3e-5};
  return {4, 2e-7, 4e-8, 1e-9, 6e-8, 1e-6};
}
double min_reduction(const Bounds& b) { return std::pow(5.0, b.order) / 3.0; }

TEST_F(FreeFloatingConservation, MomentumStaysZero) {
  // Two independent momentum routes (H2/H3 vs body by body) agree to rounding.
  EXPECT_LT(reference_->PL_routes, 1e-12);
  for (const char* method : {"BS3", "RK4"}) {
    const Bounds b = bounds(method);
    const RunFigures& coarse = fig(method, 0.005);
    const RunFigures& fine = fig(method, 0.001);
    EXPECT_LT(coarse.PL_routes, 1e-12) << method;
    EXPECT_LT(fine.PL_routes, 1e-12) << method;
    EXPECT_LT(coarse.P_max, b.P) << method;
    EXPECT_LT(coarse.L_max, b.L) << method;
    EXPECT_GT(coarse.P_max / fine.P_max, min_reduction(b)) << method;
    EXPECT_GT(coarse.L_max / fine.L_max, min_reduction(b)) << method;
  }
  EXPECT_LT(reference_->P_max, 1e-11);
  EXPECT_LT(reference_->L_max, 1e-11);
}

TEST_F(FreeFloatingConservation, SystemCentreOfMassStaysFixed) {
  for (const char* method : {"BS3", "RK4"}) {
    const Bounds b = bounds(method);
    EXPECT_LT(fig(method, 0.005).com_drift, b.com) << method;
    EXPECT_GT(fig(method, 0.005).com_drift / fig(method, 0.001).com_drift, min_reduction(b))
        << method;
  }
  EXPECT_LT(reference_->com_drift, 1e-13);
}

TEST_F(FreeFloatingConservation, KineticEnergyEqualsJointWork) {
  // kinetic_energy() and 1/2 q_v^T M q_v agree to rounding.
  EXPECT_LT(reference_->T_routes, 1e-12 * reference_->W_max);
  for (const char* method : {"BS3", "RK4"}) {
    const Bounds b = bounds(method);
    EXPECT_LT(fig(method, 0.005).energy_rel, b.energy_rel) << method;
    EXPECT_GT(fig(method, 0.005).energy_rel / fig(method, 0.001).energy_rel, min_reduction(b))
        << method;
  }
  EXPECT_LT(reference_->energy_rel, 1e-11);
}

TEST_F(FreeFloatingConservation, FixedStepConvergesToReference) {
  for (const char* method : {"BS3", "RK4"}) {
    const Bounds b = bounds(method);
    const double coarse = ref_diff(method, 0.005), fine = ref_diff(method, 0.001);
    EXPECT_LT(coarse, b.ref_diff) << method;
    EXPECT_GT(coarse / fine, min_reduction(b)) << method;
  }
  EXPECT_LT(ref_diff("RK4", 0.005), ref_diff("BS3", 0.005));
}

// ---- Fixed-base arm in gravity, no torque: total energy ---------------------------------------
struct FixedBaseEnergy {
  double T = 0.0, U = 0.0;
};
FixedBaseEnergy fixed_base_energy(const FixedBaseModel& m, Data& d, const StateVector& x) {
  const int n = m.arm.n;
  VectorJ theta, dtheta;
  unpack_fixed_base_state(x, n, theta, dtheta);
  crba(m, d, theta);  // FK and link CoMs too
  FixedBaseEnergy e;
  e.T = 0.5 * dtheta.dot(d.M * dtheta);
  for (int i = 0; i < n; ++i) e.U -= m.arm.links[i].inertia.mass * m.gravity_ine.dot(d.r_com_ine[i]);
  return e;
}

TEST(FixedBaseConservation, TotalEnergyInGravityWithZeroTorque) {
  const SystemModel sys = builtin::paper_system();
  const FixedBaseModel m{sys.arm};  // base upright at the origin, g = -9.80665 z
  const int n = m.arm.n;
  const VectorJ theta0 = builtin::paper_scenario().theta_initial;
  constexpr double kT = 3.0;
  std::cout << "  fixed-base iiwa in gravity, zero torque, released at rest from the paper's "
               "initial joints, "
            << kT << " s:\n";
  std::map<std::pair<std::string, double>, double> drift;
  double T_max_seen = 0.0;
  for (const char* method : {"BS3", "RK4"}) {
    for (const double h : {0.005, 0.001}) {
      FixedBaseDynamics dyn(m);  // tau_m = 0
      Data d(m);
      FixedStepIntegrator integ(std::string(method) == "BS3" ? FixedStepMethod::Bs3
                                                              : FixedStepMethod::Rk4);
      StateVector x;
      pack_fixed_base_state(theta0, VectorJ::Zero(n), x);
      const FixedBaseEnergy e0 = fixed_base_energy(m, d, x);
      double max_dE = 0.0, T_max = 0.0;
      const long N = std::lround(kT / h);
      for (long k = 0; k < N; ++k) {
        ASSERT_EQ(integ.step(dyn, static_cast<double>(k) * h, x, h), IntegratorStatus::Ok);
        const FixedBaseEnergy e = fixed_base_energy(m, d, x);
        max_dE = std::max(max_dE, std::fabs(e.T + e.U - e0.T - e0.U));
        T_max = std::max(T_max, e.T);
      }
      drift[{method, h}] = max_dE / T_max;
      T_max_seen = std::max(T_max_seen, T_max);
      std::cout << "  " << method << " h=" << h * 1000 << "ms  max |E - E0| " << std::scientific
                << std::setprecision(2) << max_dE << " J  (relative to max T = " << T_max
                << " J: " << max_dE / T_max << ")" << std::defaultfloat << std::setprecision(6)
                << "\n";
    }
  }
  EXPECT_GT(T_max_seen, 10.0);  // the arm really falls
  // Measured at 1 ms: BS3 2.1e-4, RK4 7.1e-6 of the peak kinetic energy (the arm falls fast).
  for (const char* method : {"BS3", "RK4"}) {
    const Bounds b = bounds(method);
    const double coarse = drift[{method, 0.005}], fine = drift[{method, 0.001}];
    EXPECT_LT(fine, b.order == 3 ? 1e-3 : 4e-5) << method;
    EXPECT_GT(coarse / fine, min_reduction(b)) << method;
  }
}

// ---- The flat state itself --------------------------------------------------------------------
TEST(FloatingState, PackUnpackRoundTripAndLayout) {
  const SystemModel m = builtin::paper_system();
  const int n = m.arm.n;
  for (int trial = 0; trial < 20; ++trial) {
    const SatellitePose pose = test::random_pose(2.0);
    const VectorJ theta = test::random_joints(m.arm);
    const VectorV q_v = test::random_vector_v(6 + n);
    StateVector x;
    pack_floating_state(pose, theta, q_v, x);
    ASSERT_EQ(x.size(), 13 + 2 * n);
    EXPECT_GE(x[fi::kQuaternion], 0.0);
    EXPECT_NEAR(x.segment<4>(fi::kQuaternion).norm(), 1.0, 1e-15);
    EXPECT_EQ(x.segment<3>(fi::kPosition), pose.r_s_ine);
    EXPECT_EQ(x.segment(fi::kJoints, n), theta);
    EXPECT_EQ(x.segment<3>(fi::velocity(n)), q_v.head<3>());
    EXPECT_EQ(x.segment<3>(fi::angular_velocity(n)), q_v.segment<3>(3));
    EXPECT_EQ(x.segment(fi::joint_velocity(n), n), q_v.tail(n));
    SatellitePose pose2;
    VectorJ theta2;
    VectorV q_v2;
    // A non-unit quaternion (as in an RK stage) still gives a rotation.
    StateVector xs = x;
    xs.segment<4>(fi::kQuaternion) *= 1.3;
    unpack_floating_state(xs, n, pose2, theta2, q_v2);
    EXPECT_LT((pose2.R_ine_sat - pose.R_ine_sat).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_EQ(pose2.r_s_ine, pose.r_s_ine);
    EXPECT_EQ(theta2, theta);
    EXPECT_EQ(q_v2, q_v);
    normalize_attitude(xs);
    EXPECT_LT((xs - x).cwiseAbs().maxCoeff(), 1e-15);
    // The paper's 12 + 2n state with ZYX Euler angles.
    StateVector paper;
    to_paper_state(x, n, paper);
    ASSERT_EQ(paper.size(), 12 + 2 * n);
    EXPECT_LT((matrix_from_euler_zyx(paper.segment<3>(3)) - pose.R_ine_sat).cwiseAbs().maxCoeff(),
              1e-12);
    EXPECT_EQ(paper.tail(6 + n), q_v.head(6 + n));
  }
}

TEST(FloatingState, DerivativeMatchesForwardDynamicsAndQuaternionRate) {
  const SystemModel m = builtin::paper_system();
  const int n = m.arm.n;
  FloatingDynamics dyn(m);
  Data d(m);
  for (int trial = 0; trial < 10; ++trial) {
    const SatellitePose pose = test::random_pose(1.0);
    const VectorJ theta = test::random_joints(m.arm);
    const VectorV q_v = test::random_vector_v(6 + n);
    const VectorJ tau = test::random_joint_velocities(n, 20.0);
    Vector6d wrench;
    wrench << test::random_vector3(5.0), test::random_vector3(2.0);
    StateVector x, dx;
    pack_floating_state(pose, theta, q_v, x);
    dyn.derivative(x, tau, wrench, dx);
    ASSERT_EQ(dx.size(), x.size());
    VectorV Q(6 + n);
    Q << wrench, tau;
    forward_dynamics(m, d, pose, theta, q_v, Q);
    // (The unpacked R_ine_sat differs from pose's by rounding, which M's conditioning -- the
    // wrist links are light -- amplifies: compare relatively.)
    EXPECT_LT(test::rel_error(dx.segment(fi::velocity(n), 6 + n), d.qdd), 1e-11);
    EXPECT_EQ(dx.segment<3>(fi::kPosition), q_v.head<3>());
    EXPECT_EQ(dx.segment(fi::kJoints, n), q_v.tail(n));
    // dR/dt = [omega]x R  <=>  the quaternion rate above (central difference along dq).
    const double eps = 1e-6;
    StateVector xp = x, xm = x;
    xp.segment<4>(3) += eps * dx.segment<4>(3);
    xm.segment<4>(3) -= eps * dx.segment<4>(3);
    const Matrix3d dR = (satellite_quaternion(xp).toRotationMatrix() -
                         satellite_quaternion(xm).toRotationMatrix()) /
                        (2 * eps);
    EXPECT_LT((dR - skew(q_v.segment<3>(3)) * pose.R_ine_sat).cwiseAbs().maxCoeff(), 1e-8);
    // The quaternion rate is tangent to the unit sphere.
    EXPECT_NEAR(x.segment<4>(3).dot(dx.segment<4>(3)), 0.0, 1e-15);
    // The operator() form uses the held inputs.
    dyn.tau_m = tau;
    dyn.wrench_s = wrench;
    StateVector dx2;
    dyn(0.0, x, dx2);
    EXPECT_EQ(dx2, dx);
  }
  // Extra (caller) entries are left alone.
  StateVector x = paper_initial_state(m), dx = StateVector::Constant(x.size(), 42.0);
  dyn.derivative(x, VectorJ::Zero(n), dx);
  EXPECT_EQ(dx[floating_state_size(n)], 42.0);
}

TEST(FloatingState, ExternalWrenchChangesMomentumAsNewtonEuler) {
  // Constant F_s at the satellite CoM: P(T) = F T. Constant pure torque tau_s: L(T) = tau T
  // (with P = 0 the angular momentum is the same about every point).
  const SystemModel m = builtin::paper_system();
  const int n = m.arm.n;
  FloatingDynamics dyn(m);
  Data d(m);
  AdaptiveOptions o;
  o.rtol = 1e-11;
  o.atol = 1e-12;
  DormandPrince54 dp(o);
  const Vector3d F(2.0, -1.0, 0.5), tau(0.3, 0.2, -0.4);
  constexpr double kT = 2.0;
  for (const bool force : {true, false}) {
    StateVector x = paper_initial_state(m);
    x.conservativeResize(floating_state_size(n));
    dyn.tau_m = VectorJ::Constant(n, 0.5);  // internal torques do not matter
    dyn.wrench_s << (force ? F : Vector3d::Zero()), (force ? Vector3d::Zero() : tau);
    ASSERT_TRUE(dp.integrate(dyn, 0.0, kT, x, NormalizeAttitude{}).ok());
    SatellitePose pose;
    VectorJ theta;
    VectorV q_v;
    unpack_floating_state(x, n, pose, theta, q_v);
    forward_kinematics(m, d, pose, theta);
    compute_momentum_matrices(m, d);
    const Vector6d PL = momentum(d, q_v);
    if (force) {
      EXPECT_LT((PL.head<3>() - F * kT).norm(), 1e-9) << PL.transpose();
    } else {
      EXPECT_LT(PL.head<3>().norm(), 1e-9);
      EXPECT_LT((PL.tail<3>() - tau * kT).norm(), 1e-9) << PL.transpose();
    }
  }
}

TEST(FixedBaseState, PackUnpackAndDerivative) {
  const SystemModel sys = builtin::paper_system();
  const FixedBaseModel m{sys.arm};
  const int n = m.arm.n;
  FixedBaseDynamics dyn(m);
  Data d(m);
  const VectorJ theta = test::random_joints(m.arm);
  const VectorJ dtheta = test::random_joint_velocities(n, 1.0);
  const VectorJ tau = test::random_joint_velocities(n, 30.0);
  StateVector x, dx;
  pack_fixed_base_state(theta, dtheta, x);
  ASSERT_EQ(x.size(), 2 * n);
  VectorJ theta2, dtheta2;
  unpack_fixed_base_state(x, n, theta2, dtheta2);
  EXPECT_EQ(theta2, theta);
  EXPECT_EQ(dtheta2, dtheta);
  dyn.derivative(x, tau, dx);
  forward_dynamics(m, d, theta, dtheta, tau);
  EXPECT_EQ(dx.head(n), dtheta);
  EXPECT_LT((dx.tail(n) - d.qdd.head(n)).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace spacehil
