#include "spacehil/validation/torque_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/mujoco/mujoco_model.hpp"
#include "spacehil/model/data.hpp"

namespace spacehil::validation {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

TorqueAnalysis analyse_torques(const FixedBaseModel& model, const TrajectoryApproximation& trajectory,
                               const std::vector<double>& t, const Eigen::MatrixXd& tau_measured,
                               const std::vector<double>& period, double control_period,
                               const std::optional<FrictionModel>& friction,
                               const PeakOptions& po, double window_fraction) {
  const int n = model.arm.n;
  const auto N = static_cast<Eigen::Index>(t.size());
  if (tau_measured.rows() != N || tau_measured.cols() != n)
    throw std::invalid_argument("torque analysis: tau_measured is " + std::to_string(tau_measured.rows()) +
                                " x " + std::to_string(tau_measured.cols()) + ", expected " +
                                std::to_string(N) + " x " + std::to_string(n));
  if (static_cast<Eigen::Index>(period.size()) != N)
    throw std::invalid_argument("torque analysis: one loop period per sample expected");
  if (trajectory.n() != n) throw std::invalid_argument("torque analysis: trajectory and model joint counts differ");

  mujoco::MjcfOptions mo;
  mo.motors = false;
  mo.joint_limits = false;
  mo.visual_geoms = false;
  mo.model_name = "spacehil_validation_fixed_base";
  mujoco::MujocoModel mj(model, mo);
  Data data(model);

  TorqueAnalysis a;
  a.t = t;
  a.tau_id.setZero(N, n);
  a.tau_mujoco.setZero(N, n);
  a.tau_measured = tau_measured;
  if (friction) a.tau_id_friction = Eigen::MatrixXd::Zero(N, n);
  VectorJ th, dth, ddth;
  for (Eigen::Index k = 0; k < N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double lag = k > 0 ? window_fraction * std::min(period[i], t[i] - t[i - 1]) : 0.0;
    trajectory.evaluate(t[i] - lag, th, dth, ddth);
    rnea(model, data, th, dth, ddth);
    a.tau_id.row(k) = data.tau.head(n).transpose();
    mj.set_state(th, dth);
    mj.set_acceleration(ddth);
    mj.inverse();
    a.tau_mujoco.row(k) = mj.inverse_force().head(n).transpose();
    if (friction) {
      for (int j = 0; j < n; ++j)
        (*a.tau_id_friction)(k, j) = a.tau_id(k, j) + friction->viscous[j] * dth[j] +
                                     friction->coulomb[j] * std::tanh(dth[j] / friction->smoothing);
    }
  }
  a.diff = a.tau_measured - a.tau_id;
  if (friction) a.diff_friction = a.tau_measured - *a.tau_id_friction;

  // Long loop iterations (figure 14): the time each one ended.
  for (Eigen::Index k = 0; k < N; ++k)
    if (period[static_cast<std::size_t>(k)] > po.long_iteration_factor * control_period) {
      a.long_iteration_t.push_back(t[static_cast<std::size_t>(k)]);
    }
  a.long_iterations = static_cast<int>(a.long_iteration_t.size());

  // Peaks of the difference per joint: local maxima of |diff - median| above the threshold,
  // one per merge window (the largest).
  for (int j = 0; j < n; ++j) {
    std::vector<double> c(static_cast<std::size_t>(N));
    for (Eigen::Index k = 0; k < N; ++k) c[static_cast<std::size_t>(k)] = a.diff(k, j);
    const double med = median(c);
    std::vector<double> dev(c.size());
    for (std::size_t k = 0; k < c.size(); ++k) dev[k] = std::abs(c[k] - med);
    const double sigma = 1.482602218505602 * median(dev);
    const double threshold = std::max(po.threshold_sigmas * sigma, po.threshold_min);
    std::size_t k = 0;
    while (k < dev.size()) {
      if (dev[k] <= threshold) {
        ++k;
        continue;
      }
      // The cluster of samples above threshold, extended by the merge window.
      std::size_t best = k, end = k;
      while (end < dev.size() && (dev[end] > threshold ||
                                  t[end] - t[best] < po.merge_window)) {
        if (dev[end] > dev[best]) best = end;
        ++end;
      }
      TorquePeak p;
      p.t = t[best];
      p.joint = j + 1;
      p.value = c[best];
      for (double tl : a.long_iteration_t)
        if (tl >= p.t - po.window_before && tl <= p.t + po.window_after) p.near_long_iteration = true;
      a.peaks.push_back(p);
      k = end;
    }
  }
  std::sort(a.peaks.begin(), a.peaks.end(),
            [](const TorquePeak& x, const TorquePeak& y) { return x.t < y.t || (x.t == y.t && x.joint < y.joint); });
  return a;
}

}  // namespace spacehil::validation
