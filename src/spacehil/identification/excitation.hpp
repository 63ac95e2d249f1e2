#pragma once
// Excitation trajectories (Swevers, Ganseman, Tukel, De Schutter, Van Brussel 1997): per joint a
// finite Fourier series of base frequency w_f = 2 pi / period and L harmonics,
//   q_j(t)   = q0_j + sum_l a_jl / (w_f l) sin(w_f l t) - b_jl / (w_f l) cos(w_f l t),
//   dq_j(t)  = sum_l a_jl cos(w_f l t) + b_jl sin(w_f l t),
//   ddq_j(t) = sum_l w_f l (-a_jl sin(w_f l t) + b_jl cos(w_f l t)),
// periodic, so repeated periods can be averaged and the trajectory starts and ends in the same
// state. At rest at t = 0 (and so at every multiple of the period): sum_l a_jl = 0 and
// sum_l l b_jl = 0, which make_rest() enforces through the first harmonic.
//
// design_excitation() optimises the coefficients for the condition number of the
// column-scaled base regressor sampled along one period (as identify() scales it), inside
// the joint position limits (with a margin), the velocity and acceleration limits, the torque
// limits (inverse dynamics of the prior model), above a floor plane and free of self collision
// by a simple check: every link origin and the flange stay above floor_z in the base frame, and
// link origins at least 3 joints apart stay at least min_clearance apart (a sphere model at the
// joint axes, not the link meshes). Search: random restarts plus a coordinate-wise pattern
// search with a penalty for every violated limit; deterministic in the seed.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "spacehil/dynamics/regressor.hpp"

namespace spacehil::identification {

struct FourierTrajectory {
  double period = 10.0;  // s
  Eigen::VectorXd q0;     // n
  Eigen::MatrixXd a, b;   // n x L [rad/s]
  int n() const { return static_cast<int>(q0.size()); }
  int harmonics() const { return static_cast<int>(a.cols()); }
  void evaluate(double t, VectorJ& q, VectorJ& dq, VectorJ& ddq) const;
  // Adjusts the first harmonic so that the trajectory is at rest at t = 0.
  void make_rest();
};

struct ExcitationLimits {
  VectorJ q_min, q_max;      // rad (a margin already applied)
  VectorJ dq_max, ddq_max;   // rad/s, rad/s^2
  VectorJ tau_max;           // N m
  double floor_z = 0.05;         // m, in the base frame (the table the robot stands on)
  double min_clearance = 0.12;   // m between link origins >= 3 joints apart
};

// Limits from the model: position range shrunk by margin_deg at each end, `velocity_scale` x the
// velocity limits, `torque_scale` x the torque limits, acceleration limit the same for all.
ExcitationLimits limits_from_model(const Arm& arm, double margin_deg = 5.0, double velocity_scale = 0.6,
                                   double acceleration_max = 3.0, double torque_scale = 0.6);

struct ExcitationCheck {
  double condition_number = 0.0;  // of the column-scaled base regressor along the trajectory
  double violation = 0.0;         // 0: every limit kept; otherwise the sum of relative excesses
  std::string worst;              // what was violated most (empty when none)
  VectorJ peak_q_min, peak_q_max, peak_dq, peak_ddq, peak_tau;
};

// Samples `samples` instants of one period of the trajectory.
ExcitationCheck check_excitation(const FixedBaseModel& prior, const BaseParameters& base,
                                 const RegressorOptions& regressor, const FourierTrajectory& trajectory,
                                 const ExcitationLimits& limits, int samples = 200);

struct ExcitationOptions {
  double period = 10.0;
  int harmonics = 5;
  int restarts = 6;
  int iterations = 40;  // pattern-search sweeps per restart
  int samples = 120;    // per period in the optimisation (the final check uses 400)
  std::uint64_t seed = 1;
  RegressorOptions regressor;
};

struct ExcitationDesign {
  FourierTrajectory trajectory;
  ExcitationCheck check;
  double random_condition_number = 0.0;  // the first random start of the same size, scaled into limits
};

// A random Fourier trajectory of the given size inside the limits (coefficients drawn and scaled
// down until every limit holds), at rest at t = 0; centred on the middle of the position range.
FourierTrajectory random_fourier(const FixedBaseModel& prior, const ExcitationLimits& limits, double period,
                                 int harmonics, std::uint64_t seed, const BaseParameters& base,
                                 const RegressorOptions& regressor);

ExcitationDesign design_excitation(const FixedBaseModel& prior, const ExcitationLimits& limits,
                                   const ExcitationOptions& options = {});

}  // namespace spacehil::identification
