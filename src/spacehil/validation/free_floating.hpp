#pragma once
// The paper's post-test simulation (section 4.2, "inverse dynamics approach"): driving joint
// torques of the free-floating system from the approximated measured joint trajectories
// (eq. 4, our core), then an open-loop forward simulation of the free-floating
// satellite-manipulator driven by those torques in MuJoCo (the independent engine, as the paper
// used SimMechanics), fixed step 0.005 s, Bogacki-Shampine 3rd order (Simulink's ode3).
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "spacehil/model/data.hpp"
#include "spacehil/validation/trajectory_fit.hpp"

namespace spacehil::validation {

// What a stretch of a run simulates beyond the model: a payload on an end effector (a grasped
// target, docs/capture.md) and the system's momentum, constant without external force. The
// default is the paper's case: no payload, zero momentum.
struct FreeFloatingSystem {
  int payload_ee = -1;           // end effector carrying `payload`, -1: none
  RigidBodyInertia payload;      // in the end-effector frame (Data::payload's convention)
  Vector3d P_ine = Vector3d::Zero();    // linear momentum [N s]
  Vector3d L_O_ine = Vector3d::Zero();  // angular momentum about the inertial origin [N m s]
  bool zero_momentum() const { return P_ine.isZero(0.0) && L_O_ine.isZero(0.0); }
};

// tau_m of eq. 4 for the free-floating system that follows (theta, dtheta, ddtheta) with the
// system's momentum. The satellite's velocity follows from the joints by eq. 7 in its general
// form, [v_s; omega_s] = H2^-1 ([P; L_O - r_s x P] - H3 dtheta), and its acceleration from the
// first six rows of M ddq + C q_v = [0; tau_m] (no force on the satellite). With zero momentum
// the joint torques do not depend on where the whole system is or how it is turned, so the
// three-argument form places the satellite at the identity pose; with momentum they do, and the
// pose is an input.
class FreeFloatingInverseDynamics {
 public:
  explicit FreeFloatingInverseDynamics(const SystemModel& model, const FreeFloatingSystem& system = {});
  // Zero momentum only (the paper's case). Returns tau_m [N m]; also fills satellite_velocity()
  // and satellite_acceleration() (in the satellite's own axes).
  const VectorJ& torques(const VectorJ& theta, const VectorJ& dtheta, const VectorJ& ddtheta);
  // Any momentum, the satellite at `pose`: velocity and acceleration in inertial axes.
  const VectorJ& torques(const SatellitePose& pose, const VectorJ& theta, const VectorJ& dtheta,
                         const VectorJ& ddtheta);
  const Vector6d& satellite_velocity() const { return v_sat_; }
  const Vector6d& satellite_acceleration() const { return a_sat_; }
  const FreeFloatingSystem& system() const { return system_; }

 private:
  SystemModel model_;
  FreeFloatingSystem system_;
  Data data_;
  VectorJ tau_;
  Vector6d v_sat_, a_sat_;
};

struct FreeFloatingSimOptions {
  double step = 0.005;  // s, fixed (the paper's)
  // End exactly at t1 with one shorter last step when t1 is not on the grid (a stretch that
  // ends at a grasp).
  bool end_at_t1 = false;
  // Called every ~1 % of the run with the fraction done (terminal progress).
  std::function<void(double)> progress;
  // The end effector whose pose fills r_ee_ine and its kin (a run log's: the controller task's
  // first). A system with several also gets every end effector's pose in FreeFloatingSeries::ees.
  int ee = 0;
};

// One time series of the free-floating system, rows = time samples.
struct FreeFloatingSeries {
  std::vector<double> t;
  Eigen::MatrixXd theta;         // K x n [rad]
  Eigen::MatrixXd r_s_ine;       // K x 3 [m], satellite CoM
  Eigen::MatrixXd q_ine_sat;     // K x 4 (w, x, y, z)
  Eigen::MatrixXd Theta_s_ine;   // K x 3 [rad], ZYX
  Eigen::MatrixXd r_ee_ine;      // K x 3 [m]
  Eigen::MatrixXd q_ine_ee;      // K x 4 (w, x, y, z)
  Eigen::MatrixXd Theta_ee_ine;  // K x 3 [rad], ZYX
  // Every end effector of a system with several (ees[k]: end effector k), else empty.
  struct EndEffectorPoses {
    Eigen::MatrixXd r_ee_ine;      // K x 3 [m]
    Eigen::MatrixXd q_ine_ee;      // K x 4 (w, x, y, z)
    Eigen::MatrixXd Theta_ee_ine;  // K x 3 [rad], ZYX
  };
  std::vector<EndEffectorPoses> ees;
  // n_ee > 1: also ees, n_ee of them.
  void resize(Eigen::Index samples, int n, int n_ee = 1);
};

struct FreeFloatingSimResult {
  FreeFloatingSeries sim;
  Eigen::MatrixXd tau_drive;  // K x n [N m], eq. 4 torques at the grid times
  // K x 6, [P; L about the inertial origin] of the simulated state by our eq. 6, less the
  // system's momentum (FreeFloatingSystem): stays 0.
  Eigen::MatrixXd momentum;
};

// Open-loop simulation over [t0, t1] on the grid t0 + k h (the last point t1 if it is on it, or
// with end_at_t1). Initial state: the approximation's theta(t0), dtheta(t0); the satellite at
// `initial` with the velocity of the system's momentum (eq. 7); `system`'s payload welded to its
// end effector in MuJoCo's model. The torques are evaluated at every stage time from the
// approximation (a continuous input, as Simulink reads a signal). Throws std::runtime_error if
// MuJoCo's state becomes non-finite.
FreeFloatingSimResult simulate_free_floating(const SystemModel& model,
                                             const TrajectoryApproximation& trajectory,
                                             const SatellitePose& initial, double t0, double t1,
                                             const FreeFloatingSimOptions& options = {},
                                             const FreeFloatingSystem& system = {});

}  // namespace spacehil::validation
