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

// tau_m of eq. 4 for the free-floating system that follows (theta, dtheta, ddtheta) with zero
// total momentum (the model plant's assumption, eq. 7). The satellite's velocity and
// acceleration follow from the joints: [v_s; omega_s] = -H2^-1 H3 dtheta, and the first six rows
// of M ddq + C q_v = [0; tau_m] (no force on the satellite). Joint torques do not depend on where
// the whole system is or how it is turned, so the satellite is placed at the identity pose.
class FreeFloatingInverseDynamics {
 public:
  explicit FreeFloatingInverseDynamics(const SystemModel& model);
  // Returns tau_m [N m]; also fills satellite_velocity() and satellite_acceleration() (in the
  // satellite's own axes).
  const VectorJ& torques(const VectorJ& theta, const VectorJ& dtheta, const VectorJ& ddtheta);
  const Vector6d& satellite_velocity() const { return v_sat_; }
  const Vector6d& satellite_acceleration() const { return a_sat_; }

 private:
  SystemModel model_;
  Data data_;
  VectorJ tau_;
  Vector6d v_sat_, a_sat_;
};

struct FreeFloatingSimOptions {
  double step = 0.005;  // s, fixed (the paper's)
  // Called every ~1 % of the run with the fraction done (terminal progress).
  std::function<void(double)> progress;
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
  void resize(Eigen::Index samples, int n);
};

struct FreeFloatingSimResult {
  FreeFloatingSeries sim;
  Eigen::MatrixXd tau_drive;  // K x n [N m], eq. 4 torques at the grid times
  Eigen::MatrixXd momentum;   // K x 6, [P; L about the satellite CoM] of the simulated state (stays 0)
};

// Open-loop simulation over [t0, t1] on the grid t0 + k h (the last point t1 if it is on it).
// Initial state: the approximation's theta(t0), dtheta(t0); the satellite at `initial` with the
// velocity of zero total momentum. The torques are evaluated at every stage time from the
// approximation (a continuous input, as Simulink reads a signal). Throws std::runtime_error if
// MuJoCo's state becomes non-finite.
FreeFloatingSimResult simulate_free_floating(const SystemModel& model,
                                             const TrajectoryApproximation& trajectory,
                                             const SatellitePose& initial, double t0, double t1,
                                             const FreeFloatingSimOptions& options = {});

}  // namespace spacehil::validation
