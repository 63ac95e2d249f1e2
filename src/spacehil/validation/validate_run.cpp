#include "spacehil/validation/validate_run.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/mujoco/testbed.hpp"
#include "spacehil/runtime/capture.hpp"

namespace spacehil::validation {
namespace {

using Eigen::MatrixXd;
using Eigen::Quaterniond;

double wrap_pi(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

Quaterniond quat_row(const MatrixXd& m, Eigen::Index k) {
  return Quaterniond(m(k, 0), m(k, 1), m(k, 2), m(k, 3)).normalized();
}

void put_quat(MatrixXd& m, Eigen::Index k, const Quaterniond& q) {
  m(k, 0) = q.w();
  m(k, 1) = q.x();
  m(k, 2) = q.y();
  m(k, 3) = q.z();
}

// The log at time t: positions linearly interpolated, rotations by slerp.
struct Resampler {
  const std::vector<double>& t;
  // index i and weight w with value = (1 - w) x_i + w x_{i+1}
  std::pair<Eigen::Index, double> locate(double tq) const {
    const auto it = std::upper_bound(t.begin(), t.end(), tq);
    auto i = static_cast<Eigen::Index>(it - t.begin()) - 1;
    i = std::clamp<Eigen::Index>(i, 0, static_cast<Eigen::Index>(t.size()) - 2);
    const double t0 = t[static_cast<std::size_t>(i)], t1 = t[static_cast<std::size_t>(i + 1)];
    return {i, std::clamp((tq - t0) / (t1 - t0), 0.0, 1.0)};
  }
};

// Whether the log holds every end effector's pose (a system with several, logged since
// 2026-12-22) for a model with n_ee of them.
bool logs_every_end_effector(const io::RunLog& log, int n_ee) {
  return n_ee > 1 && log.n_end_effectors == n_ee && log.has("r_ees_ine") && log.has("Theta_ees_ine");
}

FreeFloatingSeries resample_log(const io::RunLog& log, const std::vector<double>& t_log,
                                const std::vector<double>& grid, int n, int n_ee) {
  FreeFloatingSeries s;
  const bool every_ee = logs_every_end_effector(log, n_ee);
  s.resize(static_cast<Eigen::Index>(grid.size()), n, every_ee ? n_ee : 1);
  s.t = grid;
  const Resampler rs{t_log};
  const MatrixXd& theta = log.array("theta_measured");
  const MatrixXd& r_s = log.array("r_s_ine");
  const MatrixXd& q_s = log.array("q_ine_sat");
  const MatrixXd& r_ee = log.array("r_ee_ine");
  const MatrixXd& Th_ee = log.array("Theta_ee_ine");
  const MatrixXd* r_ees = every_ee ? &log.array("r_ees_ine") : nullptr;
  const MatrixXd* Th_ees = every_ee ? &log.array("Theta_ees_ine") : nullptr;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const auto [i, w] = rs.locate(grid[k]);
    const auto row = static_cast<Eigen::Index>(k);
    auto lerp = [&](const MatrixXd& m) { return ((1.0 - w) * m.row(i) + w * m.row(i + 1)).eval(); };
    // An end effector's pose from columns c..c+2 of a position and a ZYX-angle dataset.
    auto pose = [&](const MatrixXd& r, const MatrixXd& Th, Eigen::Index c, MatrixXd& r_out,
                    MatrixXd& q_out, MatrixXd& Th_out) {
      r_out.row(row) = (1.0 - w) * r.block<1, 3>(i, c) + w * r.block<1, 3>(i + 1, c);
      const Quaterniond qe0(matrix_from_euler_zyx(Th.block<1, 3>(i, c).transpose()));
      const Quaterniond qe1(matrix_from_euler_zyx(Th.block<1, 3>(i + 1, c).transpose()));
      const Quaterniond qe = qe0.slerp(w, qe1);
      put_quat(q_out, row, qe);
      Th_out.row(row) = euler_zyx_from_matrix(qe.toRotationMatrix()).transpose();
    };
    s.theta.row(row) = lerp(theta);
    s.r_s_ine.row(row) = lerp(r_s);
    const Quaterniond qs = quat_row(q_s, i).slerp(w, quat_row(q_s, i + 1));
    put_quat(s.q_ine_sat, row, qs);
    s.Theta_s_ine.row(row) = euler_zyx_from_matrix(qs.toRotationMatrix()).transpose();
    pose(r_ee, Th_ee, 0, s.r_ee_ine, s.q_ine_ee, s.Theta_ee_ine);
    for (std::size_t e = 0; e < s.ees.size(); ++e) {
      FreeFloatingSeries::EndEffectorPoses& p = s.ees[e];
      pose(*r_ees, *Th_ees, 3 * static_cast<Eigen::Index>(e), p.r_ee_ine, p.q_ine_ee, p.Theta_ee_ine);
    }
  }
  return s;
}

// A capture's grasp in the log: from its record on, the target is a payload of the end
// effector and the system carries the momentum logged there (servicer + target, eq. 6).
struct GraspSplit {
  double t = 0.0;
  FreeFloatingSystem after;
};

std::optional<GraspSplit> grasp_of(const io::RunLog& log, const std::vector<double>& t_log,
                                   const Scenario& sc) {
  if (!sc.target_body.enabled || !log.has("capture_phase") || !log.has("momentum") ||
      !log.has("r_target_ine") || !log.has("q_ine_target"))
    return std::nullopt;
  const std::vector<double>& phase = log.scalar("capture_phase");
  const auto it = std::find(phase.begin(), phase.end(), static_cast<double>(CapturePhase::Grasp));
  if (it == phase.end()) return std::nullopt;
  const auto k = static_cast<Eigen::Index>(it - phase.begin());
  GraspSplit g;
  g.t = t_log[static_cast<std::size_t>(k)];
  // The target's pose in the end-effector frame at the grasp (as ModelPlant::capture puts it).
  const Matrix3d R_ee = matrix_from_euler_zyx(log.array("Theta_ee_ine").row(k).transpose());
  const Vector3d r_ee = log.array("r_ee_ine").row(k).transpose();
  const Matrix3d R_t = quat_row(log.array("q_ine_target"), k).toRotationMatrix();
  const Vector3d r_t = log.array("r_target_ine").row(k).transpose();
  const Matrix3d R_ee_t = R_ee.transpose() * R_t;
  g.after.payload_ee = sc.controller.task_ee[0];
  g.after.payload.mass = sc.target_body.mass;
  g.after.payload.com_F = R_ee.transpose() * (r_t - r_ee);
  g.after.payload.I_com_F = R_ee_t * sc.target_body.I_com_body * R_ee_t.transpose();
  const Eigen::RowVectorXd h = log.array("momentum").row(k);
  g.after.P_ine = h.head<3>().transpose();
  g.after.L_O_ine = h.tail<3>().transpose();
  return g;
}

// b's rows after its first (the instant a ends at) appended to a.
void append(FreeFloatingSimResult& a, const FreeFloatingSimResult& b) {
  auto stack = [](Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    Eigen::MatrixXd z(x.rows() + y.rows() - 1, x.cols());
    z << x, y.bottomRows(y.rows() - 1);
    x = std::move(z);
  };
  a.sim.t.insert(a.sim.t.end(), b.sim.t.begin() + 1, b.sim.t.end());
  using Pair = std::pair<Eigen::MatrixXd*, const Eigen::MatrixXd*>;
  for (const Pair& p : {Pair{&a.sim.theta, &b.sim.theta}, Pair{&a.sim.r_s_ine, &b.sim.r_s_ine},
                        Pair{&a.sim.q_ine_sat, &b.sim.q_ine_sat}, Pair{&a.sim.Theta_s_ine, &b.sim.Theta_s_ine},
                        Pair{&a.sim.r_ee_ine, &b.sim.r_ee_ine}, Pair{&a.sim.q_ine_ee, &b.sim.q_ine_ee},
                        Pair{&a.sim.Theta_ee_ine, &b.sim.Theta_ee_ine}, Pair{&a.tau_drive, &b.tau_drive},
                        Pair{&a.momentum, &b.momentum}})
    stack(*p.first, *p.second);
  for (std::size_t e = 0; e < a.sim.ees.size() && e < b.sim.ees.size(); ++e)
    for (const Pair& p : {Pair{&a.sim.ees[e].r_ee_ine, &b.sim.ees[e].r_ee_ine},
                          Pair{&a.sim.ees[e].q_ine_ee, &b.sim.ees[e].q_ine_ee},
                          Pair{&a.sim.ees[e].Theta_ee_ine, &b.sim.ees[e].Theta_ee_ine}})
      stack(*p.first, *p.second);
}

ComparisonSet compare(const io::RunLog& log, const std::vector<double>& t_log, const SystemModel& model,
                      const TrajectoryApproximation& traj, const ValidationOptions& o,
                      const std::string& stage, const std::optional<GraspSplit>& grasp, int logged_ee) {
  ComparisonSet c;
  SatellitePose initial;
  initial.r_s_ine = log.array("r_s_ine").row(0).transpose();
  initial.R_ine_sat = quat_row(log.array("q_ine_sat"), 0).toRotationMatrix();
  FreeFloatingSimOptions so;
  so.step = o.step;
  so.ee = logged_ee;
  const double t0 = t_log.front(), t1 = t_log.back();
  if (!grasp || !(grasp->t > t0 + o.step && grasp->t < t1 - o.step)) {
    if (o.progress) so.progress = [&](double f) { o.progress(stage, f); };
    c.sim = simulate_free_floating(model, traj, initial, t0, t1, so);
  } else {
    // The servicer alone (zero momentum) up to the grasp; from the pose it has reached there,
    // the servicer with the target welded on and the momentum both had (eq. 7, general form).
    const double split = (grasp->t - t0) / (t1 - t0);
    if (o.progress) so.progress = [&](double f) { o.progress(stage, split * f); };
    so.end_at_t1 = true;
    c.sim = simulate_free_floating(model, traj, initial, t0, grasp->t, so);
    SatellitePose at_grasp;
    const Eigen::Index last = static_cast<Eigen::Index>(c.sim.sim.t.size()) - 1;
    at_grasp.r_s_ine = c.sim.sim.r_s_ine.row(last).transpose();
    at_grasp.R_ine_sat = quat_row(c.sim.sim.q_ine_sat, last).toRotationMatrix();
    if (o.progress) so.progress = [&](double f) { o.progress(stage, split + (1.0 - split) * f); };
    so.end_at_t1 = false;
    append(c.sim, simulate_free_floating(model, traj, at_grasp, grasp->t, t1, so, grasp->after));
  }
  const int n = model.arm.n;
  c.hil = resample_log(log, t_log, c.sim.sim.t, n, model.arm.n_ee);
  const auto K = static_cast<Eigen::Index>(c.sim.sim.t.size());
  const std::size_t n_ee = c.hil.ees.size();  // 0 unless the log holds every end effector
  c.diff.resize(K, n, static_cast<int>(n_ee));
  c.diff.t = c.sim.sim.t;
  c.diff.theta = c.sim.sim.theta - c.hil.theta;
  c.diff.r_s_ine = c.sim.sim.r_s_ine - c.hil.r_s_ine;
  c.diff.r_ee_ine = c.sim.sim.r_ee_ine - c.hil.r_ee_ine;
  c.ee_rotation_angle.resize(static_cast<std::size_t>(K));
  c.s_rotation_angle.resize(static_cast<std::size_t>(K));
  c.ees_rotation_angle.assign(n_ee, std::vector<double>(static_cast<std::size_t>(K)));
  for (std::size_t e = 0; e < n_ee; ++e) {
    const FreeFloatingSeries::EndEffectorPoses &sim = c.sim.sim.ees[e], &hil = c.hil.ees[e];
    FreeFloatingSeries::EndEffectorPoses& diff = c.diff.ees[e];
    diff.r_ee_ine = sim.r_ee_ine - hil.r_ee_ine;
    for (Eigen::Index k = 0; k < K; ++k) {
      for (int j = 0; j < 3; ++j) diff.Theta_ee_ine(k, j) = wrap_pi(sim.Theta_ee_ine(k, j) - hil.Theta_ee_ine(k, j));
      const Quaterniond de = quat_row(sim.q_ine_ee, k).conjugate() * quat_row(hil.q_ine_ee, k);
      c.ees_rotation_angle[e][static_cast<std::size_t>(k)] = Eigen::AngleAxisd(de).angle();
      put_quat(diff.q_ine_ee, k, de);
    }
  }
  for (Eigen::Index k = 0; k < K; ++k) {
    for (int j = 0; j < 3; ++j) {
      c.diff.Theta_s_ine(k, j) = wrap_pi(c.sim.sim.Theta_s_ine(k, j) - c.hil.Theta_s_ine(k, j));
      c.diff.Theta_ee_ine(k, j) = wrap_pi(c.sim.sim.Theta_ee_ine(k, j) - c.hil.Theta_ee_ine(k, j));
    }
    const Quaterniond ds = quat_row(c.sim.sim.q_ine_sat, k).conjugate() * quat_row(c.hil.q_ine_sat, k);
    const Quaterniond de = quat_row(c.sim.sim.q_ine_ee, k).conjugate() * quat_row(c.hil.q_ine_ee, k);
    c.s_rotation_angle[static_cast<std::size_t>(k)] = Eigen::AngleAxisd(ds).angle();
    c.ee_rotation_angle[static_cast<std::size_t>(k)] = Eigen::AngleAxisd(de).angle();
    put_quat(c.diff.q_ine_sat, k, ds);
    put_quat(c.diff.q_ine_ee, k, de);
  }
  return c;
}

nlohmann::json stats_json(const MatrixXd& x, const char* unit) {
  const ColumnStats s = column_stats(x);
  return {{"max_abs", s.max_abs}, {"rms", s.rms}, {"unit", unit}};
}

double vmax(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

double max_row_norm(const MatrixXd& x) {
  double m = 0.0;
  for (Eigen::Index k = 0; k < x.rows(); ++k) m = std::max(m, x.row(k).norm());
  return m;
}

nlohmann::json comparison_json(const ComparisonSet& c, const Arm& arm) {
  nlohmann::json j;
  for (std::size_t e = 0; e < c.diff.ees.size(); ++e) {
    const FreeFloatingSeries::EndEffectorPoses& d = c.diff.ees[e];
    j["end_effectors"][arm.end_effectors[e].name] = {
        {"r_ee_ine", stats_json(d.r_ee_ine, "m")},
        {"Theta_ee_ine", stats_json(d.Theta_ee_ine, "rad")},
        {"ee_position_max_m", max_row_norm(d.r_ee_ine)},
        {"ee_rotation_angle_max_rad", vmax(c.ees_rotation_angle[e])}};
  }
  j["r_ee_ine"] = stats_json(c.diff.r_ee_ine, "m");
  j["Theta_ee_ine"] = stats_json(c.diff.Theta_ee_ine, "rad");
  j["r_s_ine"] = stats_json(c.diff.r_s_ine, "m");
  j["Theta_s_ine"] = stats_json(c.diff.Theta_s_ine, "rad");
  j["theta"] = stats_json(c.diff.theta, "rad");
  j["ee_rotation_angle_max_rad"] = vmax(c.ee_rotation_angle);
  j["s_rotation_angle_max_rad"] = vmax(c.s_rotation_angle);
  j["ee_position_max_m"] = max_row_norm(c.diff.r_ee_ine);
  j["momentum_max"] = c.sim.momentum.cwiseAbs().maxCoeff();
  return j;
}

}  // namespace

ColumnStats column_stats(const MatrixXd& x) {
  ColumnStats s;
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    s.max_abs.push_back(x.rows() ? x.col(j).cwiseAbs().maxCoeff() : 0.0);
    s.rms.push_back(x.rows() ? std::sqrt(x.col(j).squaredNorm() / static_cast<double>(x.rows())) : 0.0);
  }
  return s;
}

namespace {

// The joints of one chain of a trajectory over the whole tree (joints[i]: index in the tree).
class GatheredTrajectory final : public TrajectoryApproximation {
 public:
  GatheredTrajectory(const TrajectoryApproximation& whole, const std::vector<int>& joints)
      : whole_(whole), joints_(joints) {
    n_ = static_cast<int>(joints.size());
  }
  void evaluate(double t, VectorJ& theta, VectorJ& dtheta, VectorJ& ddtheta) const override {
    VectorJ a, b, c;
    whole_.evaluate(t, a, b, c);
    theta.resize(n_);
    dtheta.resize(n_);
    ddtheta.resize(n_);
    for (int i = 0; i < n_; ++i) {
      const int j = joints_[static_cast<std::size_t>(i)];
      theta[i] = a[j];
      dtheta[i] = b[j];
      ddtheta[i] = c[j];
    }
  }
  std::string name() const override { return whole_.name(); }

 private:
  const TrajectoryApproximation& whole_;
  const std::vector<int>& joints_;
};

// A chain's torque analysis in the tree's columns (the others zero) and joint numbers.
TorqueAnalysis scatter(TorqueAnalysis chain, const std::vector<int>& joints, int n) {
  auto widen = [&](Eigen::MatrixXd& m) {
    Eigen::MatrixXd w = Eigen::MatrixXd::Zero(m.rows(), n);
    for (std::size_t i = 0; i < joints.size(); ++i) w.col(joints[i]) = m.col(static_cast<Eigen::Index>(i));
    m = std::move(w);
  };
  for (Eigen::MatrixXd* m : {&chain.tau_id, &chain.tau_mujoco, &chain.tau_measured, &chain.diff}) widen(*m);
  if (chain.tau_id_friction) widen(*chain.tau_id_friction);
  if (chain.diff_friction) widen(*chain.diff_friction);
  for (TorquePeak& p : chain.peaks) p.joint = joints[static_cast<std::size_t>(p.joint - 1)] + 1;
  return chain;
}

}  // namespace

std::string validation_path_for(const std::string& log_path) {
  std::filesystem::path p(log_path);
  return (p.parent_path() / (p.stem().string() + ".validation.h5")).string();
}

ValidationResult validate_run(const io::RunLog& log, const ValidationOptions& o) {
  ValidationResult r;
  r.source_log = log.path;
  if (log.scenario_yaml.empty())
    throw std::invalid_argument(log.path + ": the log holds no scenario (attribute scenario_yaml)");
  r.scenario = io::load_scenario_string(log.scenario_yaml, log.path + " (embedded scenario)");
  r.scenario_name = r.scenario.name;
  const int n = r.scenario.system.arm.n;
  // The robot's time stamps: logs written before 2026-12-13 have `t` = cycle x period, which
  // puts every measurement after an overrunning iteration at the wrong time.
  r.t_log = log.scalar("t");
  if (log.has("t_robot")) {
    const std::vector<double>& tr = log.scalar("t_robot");
    bool increasing = tr.size() == r.t_log.size();
    for (std::size_t k = 1; increasing && k < tr.size(); ++k) increasing = tr[k] > tr[k - 1];
    if (increasing) {  // relative to the start, like `t` (a real robot's clock is absolute)
      const double t0 = r.t_log.front();
      for (std::size_t k = 0; k < tr.size(); ++k) r.t_log[k] = t0 + (tr[k] - tr.front());
    }
  }
  r.theta_measured = log.array("theta_measured");
  if (r.theta_measured.cols() != n)
    throw std::invalid_argument(log.path + ": theta_measured has " + std::to_string(r.theta_measured.cols()) +
                                " columns, the scenario's arm " + std::to_string(n) + " joints");
  if (r.t_log.size() < 10)
    throw std::invalid_argument(log.path + ": only " + std::to_string(r.t_log.size()) +
                                " records, validation needs at least 10");
  for (const char* name : {"r_s_ine", "q_ine_sat", "r_ee_ine", "Theta_ee_ine", "tau_measured"}) {
    if (!log.has(name)) throw std::invalid_argument(log.path + ": dataset '" + name + "' missing");
  }
  if (!r.theta_measured.allFinite()) throw std::invalid_argument(log.path + ": theta_measured holds NaN or Inf");
  r.period = log.scalar("period");
  r.compute_time = log.scalar("compute_time");

  if (o.progress) o.progress("approximating joint trajectories", 0.0);
  const PolynomialTrajectory poly(r.t_log, r.theta_measured, 5);
  SplineOptions so;
  if (o.noise_sigma) so.sigma.assign(static_cast<std::size_t>(n), *o.noise_sigma);
  so.pad = o.spline_pad;
  so.pad_mode = o.spline_pad_mode;
  // The approximation (figure 9, torque analysis): smoothing from the noise alone.
  const SmoothingSplineTrajectory spline(r.t_log, r.theta_measured, so);
  // The simulation's input: at least as smooth as its fixed step resolves.
  so.cutoff_hz = o.spline_cutoff_hz ? *o.spline_cutoff_hz : 1.0 / (20.0 * o.step);
  r.sim_cutoff_hz = so.cutoff_hz;
  const SmoothingSplineTrajectory spline_sim(r.t_log, r.theta_measured, so);
  r.pad_mode = spline_sim.pad_mode() == SplineOptions::Pad::Rest ? "rest" : "extrapolate";
  r.noise_sigma = spline.sigma();
  for (const auto& f : spline.fits()) r.spline_lambda.push_back(f.lambda);
  for (const auto& f : spline_sim.fits()) r.sim_spline_lambda.push_back(f.lambda);
  const auto N = static_cast<Eigen::Index>(r.t_log.size());
  for (MatrixXd* m : {&r.poly_theta, &r.poly_dtheta, &r.poly_ddtheta, &r.spline_theta, &r.spline_dtheta,
                      &r.spline_ddtheta, &r.sim_spline_theta})
    m->setZero(N, n);
  VectorJ a, b, c;
  for (Eigen::Index k = 0; k < N; ++k) {
    poly.evaluate(r.t_log[static_cast<std::size_t>(k)], a, b, c);
    r.poly_theta.row(k) = a.transpose();
    r.poly_dtheta.row(k) = b.transpose();
    r.poly_ddtheta.row(k) = c.transpose();
    spline.evaluate(r.t_log[static_cast<std::size_t>(k)], a, b, c);
    r.spline_theta.row(k) = a.transpose();
    r.spline_dtheta.row(k) = b.transpose();
    r.spline_ddtheta.row(k) = c.transpose();
    spline_sim.evaluate(r.t_log[static_cast<std::size_t>(k)], a, b, c);
    r.sim_spline_theta.row(k) = a.transpose();
  }
  r.poly_error = r.poly_theta - r.theta_measured;
  r.spline_error = r.spline_theta - r.theta_measured;
  r.sim_spline_error = r.sim_spline_theta - r.theta_measured;
  if (o.progress) o.progress("approximating joint trajectories", 1.0);

  const std::optional<GraspSplit> grasp = grasp_of(log, r.t_log, r.scenario);
  const int logged_ee = r.scenario.controller.task_ee[0];  // whose pose r_ee_ine holds
  r.free_floating = compare(log, r.t_log, r.scenario.system, spline_sim, o,
                            "free-floating simulation (spline)", grasp, logged_ee);
  if (o.polynomial_simulation)
    r.free_floating_polynomial = compare(log, r.t_log, r.scenario.system, poly, o,
                                         "free-floating simulation (polynomial)", grasp, logged_ee);

  // Fixed-base arm as the test-bed mounts it: with a hardware_arm, the chain the robot plays
  // (the other joints have no hardware, hence no torques; their columns stay zero).
  FixedBaseModel fixed;
  std::vector<int> joints;
  if (r.scenario.hardware_ee >= 0) {
    fixed.arm = arm_of_end_effector(r.scenario.system.arm, r.scenario.hardware_ee, joints);
  } else {
    fixed.arm = r.scenario.system.arm;
    for (int i = 0; i < n; ++i) joints.push_back(i);
  }
  fixed.R_ine_base = r.scenario.testbed.R_world_base;
  fixed.gravity_ine = r.scenario.testbed.gravity_world;
  std::optional<FrictionModel> friction;
  if (o.friction && fixed.arm.n == 7) {
    const JointFriction jf = iiwa14_friction();
    friction = FrictionModel{jf.viscous, jf.coulomb, MujocoTestbed::kFrictionSmoothing};
  }
  if (o.progress) o.progress("joint-torque analysis", 0.0);
  const Eigen::MatrixXd& tau_log = log.array("tau_measured");
  if (fixed.arm.n == n) {
    r.torque = analyse_torques(fixed, spline, r.t_log, tau_log, r.period, r.scenario.control_period,
                               friction, o.peaks);
  } else {
    const GatheredTrajectory chain(spline, joints);
    Eigen::MatrixXd tau_chain(tau_log.rows(), fixed.arm.n);
    for (int i = 0; i < fixed.arm.n; ++i) tau_chain.col(i) = tau_log.col(joints[static_cast<std::size_t>(i)]);
    r.torque = scatter(analyse_torques(fixed, chain, r.t_log, tau_chain, r.period,
                                       r.scenario.control_period, friction, o.peaks),
                       joints, n);
  }
  if (o.progress) o.progress("joint-torque analysis", 1.0);

  if (r.scenario.emulation.enabled) {
    if (o.progress) o.progress("pure simulation of the emulated system", 0.0);
    r.emulation = compare_emulation_with_reference(log, r.scenario);
    if (o.progress) o.progress("pure simulation of the emulated system", 1.0);
  }

  // ---- summary ----
  nlohmann::json s;
  const ColumnStats ps = column_stats(r.poly_error), ss = column_stats(r.spline_error);
  s["approximation"]["polynomial"] = {{"max_abs_rad", ps.max_abs}, {"rms_rad", ps.rms}};
  s["approximation"]["spline"] = {{"max_abs_rad", ss.max_abs}, {"rms_rad", ss.rms},
                                  {"lambda", r.spline_lambda}};
  const ColumnStats sss = column_stats(r.sim_spline_error);
  s["approximation"]["spline_simulation"] = {{"max_abs_rad", sss.max_abs}, {"rms_rad", sss.rms},
                                             {"lambda", r.sim_spline_lambda}, {"cutoff_hz", r.sim_cutoff_hz},
                                             {"pad_mode", r.pad_mode}};
  s["approximation"]["noise_sigma_rad"] = r.noise_sigma;
  const Arm& arm = r.scenario.system.arm;
  s["free_floating"] = comparison_json(r.free_floating, arm);
  if (r.free_floating_polynomial) s["free_floating_polynomial"] = comparison_json(*r.free_floating_polynomial, arm);
  const ColumnStats td = column_stats(r.torque.diff);
  s["torque"]["diff"] = {{"max_abs_Nm", td.max_abs}, {"rms_Nm", td.rms}};
  if (r.torque.diff_friction) {
    const ColumnStats tf = column_stats(*r.torque.diff_friction);
    s["torque"]["diff_friction"] = {{"max_abs_Nm", tf.max_abs}, {"rms_Nm", tf.rms}};
  }
  s["torque"]["mujoco_vs_id_max_abs_Nm"] = column_stats(r.torque.tau_mujoco - r.torque.tau_id).max_abs;
  int near = 0;
  for (const auto& p : r.torque.peaks) near += p.near_long_iteration ? 1 : 0;
  s["torque"]["peaks"] = {{"count", r.torque.peaks.size()}, {"near_long_iteration", near},
                          {"long_iterations", r.torque.long_iterations}};

  const auto& ff = s["free_floating"];
  const double ee_pos = ff["ee_position_max_m"], ee_rot = ff["ee_rotation_angle_max_rad"],
               s_rot = ff["s_rotation_angle_max_rad"];
  const Scenario& sc = r.scenario;
  const bool noise = sc.testbed.kind == TestbedKind::Mujoco &&
                     (sc.testbed.encoder_noise_std > 0 || sc.testbed.encoder_resolution > 0 ||
                      sc.testbed.torque_noise_std > 0);
  const bool delay = sc.faults.profile != FaultProfile::None || sc.faults.command_delay_cycles > 0 ||
                     sc.faults.command_delay_jitter_cycles > 0 || sc.faults.drop_probability > 0 ||
                     sc.faults.long_iteration_probability > 0;
  constexpr double deg = 180.0 / std::numbers::pi;
  auto fmt = [](const char* f, double x) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, x);
    return std::string(buf);
  };
  r.notes.push_back("free-floating simulation vs HIL log: end effector within " + fmt("%.3g", ee_pos * 1e3) +
                    " mm and " + fmt("%.3g", ee_rot * deg) + " deg, satellite attitude within " +
                    fmt("%.3g", s_rot * deg) + " deg");
  for (std::size_t e = 0; e < r.free_floating.diff.ees.size(); ++e) {
    const std::string& name = arm.end_effectors[e].name;
    const auto& fe = ff["end_effectors"][name];
    r.notes.push_back("end effector " + name + ": within " +
                      fmt("%.3g", fe["ee_position_max_m"].get<double>() * 1e3) + " mm and " +
                      fmt("%.3g", fe["ee_rotation_angle_max_rad"].get<double>() * deg) + " deg");
  }
  if (grasp) {
    const Vector6d h = (Vector6d() << grasp->after.P_ine, grasp->after.L_O_ine).finished();
    s["free_floating"]["grasp"] = {{"t_s", grasp->t},
                                   {"payload_mass_kg", grasp->after.payload.mass},
                                   {"momentum", std::vector<double>(h.data(), h.data() + 6)}};
    r.notes.push_back("a capture: the simulation runs the servicer alone (zero momentum) up to the "
                      "grasp at " + fmt("%.3f", grasp->t) + " s, then the servicer with the target "
                      "welded to its end effector and the momentum of both (|P| = " +
                      fmt("%.3g", grasp->after.P_ine.norm()) + " N s, |L_O| = " +
                      fmt("%.3g", grasp->after.L_O_ine.norm()) + " N m s; eq. 7 in its general form)");
  }
  if (noise || delay) {
    r.notes.push_back(std::string("this run had ") + (noise ? "measurement noise" : "") +
                      (noise && delay ? " and " : "") + (delay ? "injected delay/loop faults" : "") +
                      ": the approximation has to smooth over them and the simulation's joint motion "
                      "departs from the measured one, so the differences are larger than on an ideal "
                      "test-bed");
  } else {
    r.notes.push_back("no noise or delay was injected: the differences measure the approximation, "
                      "the 5 ms integration and the two engines");
  }
  if (r.free_floating_polynomial) {
    const double pp = s["free_floating_polynomial"]["ee_position_max_m"];
    r.notes.push_back("with the paper's 5th-order polynomial (max approximation error " +
                      fmt("%.3g", *std::max_element(ps.max_abs.begin(), ps.max_abs.end()) * deg) +
                      " deg) the end effector departs by up to " + fmt("%.3g", pp * 1e3) +
                      " mm; the smoothing spline (max error " +
                      fmt("%.3g", *std::max_element(ss.max_abs.begin(), ss.max_abs.end()) * deg) +
                      " deg; " + fmt("%.3g", *std::max_element(sss.max_abs.begin(), sss.max_abs.end()) * deg) +
                      " deg with the simulation's " + fmt("%.3g", r.sim_cutoff_hz) +
                      " Hz smoothing floor) follows the data");
  }
  if (r.emulation) {
    const EmulationComparison& e = *r.emulation;
    s["emulation_reference"] = {{"ee_distance_max_m", e.ee_distance_max},
                                {"ee_distance_final_m", e.ee_distance_final},
                                {"joint_error_max_rad", e.joint_error_max},
                                {"mockup", e.mockup},
                                {"peak_normal_force_pure_N", e.peak_force_pure},
                                {"penetration_max_pure_m", e.penetration_max_pure},
                                {"kinetic_energy_final_emulated_J", e.kinetic_energy_emulated.back()},
                                {"kinetic_energy_final_pure_J", e.kinetic_energy_pure.back()}};
    if (e.reactive)
      s["emulation_reference"]["reactive_target"] = {{"travel_pure_m", e.target_travel_pure},
                                                     {"momentum_change_pure_Ns", e.target_momentum_change_pure},
                                                     {"total_linear_momentum_drift_pure_Ns", e.total_linear_momentum_drift_pure},
                                                     {"total_angular_momentum_drift_pure_Nms", e.total_angular_momentum_drift_pure}};
    r.notes.push_back("emulation vs the pure simulation of the same system in microgravity (one MuJoCo "
                      "model, no robot, no loop" + std::string(e.mockup ? ", the same contact" : "") +
                      "): emulated end effector within " + fmt("%.3g", e.ee_distance_max * 1e3) +
                      " mm (" + fmt("%.3g", e.ee_distance_final * 1e3) + " mm at the end), joints within " +
                      fmt("%.3g", e.joint_error_max * deg) + " deg" +
                      (e.mockup ? "; the pure contact peaks at " + fmt("%.3g", e.peak_force_pure) + " N" : std::string()));
  }
  const bool torques_measured = log.array("tau_measured").cwiseAbs().maxCoeff() > 0.0;
  s["torque"]["measured"] = torques_measured;
  if (!torques_measured) {
    r.torque.peaks.clear();
    s["torque"]["peaks"]["count"] = 0;
    s["torque"]["peaks"]["near_long_iteration"] = 0;
    r.notes.push_back("the robot reported no joint torques (an ideal test-bed has no dynamics): "
                      "the torque comparison does not apply to this run");
  } else {
    r.notes.push_back(std::to_string(r.torque.peaks.size()) + " torque-difference peaks, " +
                      std::to_string(near) + " of them within a long loop iteration (" +
                      std::to_string(r.torque.long_iterations) + " long iterations)");
  }
  s["verdict"] = {{"ee_position_max_m", ee_pos}, {"ee_rotation_max_rad", ee_rot},
                  {"sat_rotation_max_rad", s_rot}, {"noise_injected", noise},
                  {"delay_injected", delay}, {"notes", r.notes}};
  r.summary_json = s.dump(2);
  return r;
}

std::string summary_table(const ValidationResult& r) {
  constexpr double deg = 180.0 / std::numbers::pi;
  std::ostringstream o;
  char buf[256];
  auto row = [&](const char* label, const std::vector<double>& v, double scale, const char* unit) {
    std::snprintf(buf, sizeof buf, "  %-30s", label);
    o << buf;
    for (double x : v) {
      std::snprintf(buf, sizeof buf, " %9.4g", x * scale);
      o << buf;
    }
    o << "  " << unit << '\n';
  };
  o << "validation of '" << r.source_log << "' (scenario " << r.scenario_name << ")\n";
  o << "joint-angle approximation error (max |.| per joint):\n";
  row("polynomial (paper, 5th order)", column_stats(r.poly_error).max_abs, deg, "deg");
  row("smoothing spline (default)", column_stats(r.spline_error).max_abs, deg, "deg");
  row("spline, simulation input", column_stats(r.sim_spline_error).max_abs, deg, "deg");
  row("estimated encoder noise", r.noise_sigma, deg, "deg");
  auto ff = [&](const ComparisonSet& c, const char* what) {
    o << "free-floating simulation - HIL log, " << what << " (max |.| / RMS per component):\n";
    const ColumnStats a = column_stats(c.diff.r_ee_ine), b = column_stats(c.diff.Theta_ee_ine),
                      d = column_stats(c.diff.r_s_ine), e = column_stats(c.diff.Theta_s_ine);
    row("end-effector position x,y,z", a.max_abs, 1e3, "mm");
    row("  RMS", a.rms, 1e3, "mm");
    row("end-effector ZYX angles", b.max_abs, deg, "deg");
    row("  RMS", b.rms, deg, "deg");
    row("satellite position x,y,z", d.max_abs, 1e3, "mm");
    row("  RMS", d.rms, 1e3, "mm");
    row("satellite ZYX angles", e.max_abs, deg, "deg");
    row("  RMS", e.rms, deg, "deg");
  };
  ff(r.free_floating, "spline");
  for (std::size_t e = 0; e < r.free_floating.diff.ees.size(); ++e) {
    const FreeFloatingSeries::EndEffectorPoses& d = r.free_floating.diff.ees[e];
    const std::string name = r.scenario.system.arm.end_effectors[e].name;
    row(("end effector " + name + " x,y,z").c_str(), column_stats(d.r_ee_ine).max_abs, 1e3, "mm");
    row(("end effector " + name + " ZYX").c_str(), column_stats(d.Theta_ee_ine).max_abs, deg, "deg");
  }
  if (r.free_floating_polynomial) ff(*r.free_floating_polynomial, "polynomial");
  if (r.emulation) {
    const EmulationComparison& e = *r.emulation;
    o << "emulation - pure simulation in microgravity" << (e.mockup ? " (with the mock-up's contact)" : "") << ":\n";
    std::snprintf(buf, sizeof buf, "  %-30s %9.4g  mm (at the end %.4g mm)\n", "end-effector distance, max",
                  e.ee_distance_max * 1e3, e.ee_distance_final * 1e3);
    o << buf;
    std::snprintf(buf, sizeof buf, "  %-30s %9.4g  deg\n", "joint angles, max", e.joint_error_max * deg);
    o << buf;
    std::snprintf(buf, sizeof buf, "  %-30s %9.4g  J (pure %.4g J)\n", "kinetic energy at the end",
                  e.kinetic_energy_emulated.back(), e.kinetic_energy_pure.back());
    o << buf;
    if (e.mockup) {
      std::snprintf(buf, sizeof buf, "  %-30s %9.4g  N (penetration %.3g mm)\n", "pure contact force, peak",
                    e.peak_force_pure, e.penetration_max_pure * 1e3);
      o << buf;
    }
    if (e.reactive) {
      std::snprintf(buf, sizeof buf,
                    "  %-30s %9.4g  mm (momentum change %.4g N s; servicer + target drift %.2g N s, %.2g N m s)\n",
                    "pure reactive target moved", e.target_travel_pure * 1e3, e.target_momentum_change_pure,
                    e.total_linear_momentum_drift_pure, e.total_angular_momentum_drift_pure);
      o << buf;
    }
  }
  if (r.torque.tau_measured.size() == 0 || r.torque.tau_measured.cwiseAbs().maxCoeff() == 0.0) {
    o << "joint torques: the robot reported none (ideal test-bed), no comparison\n";
    for (const auto& n : r.notes) o << "- " << n << '\n';
    return o.str();
  }
  o << "joint torques, measured - inverse dynamics (fixed base, gravity):\n";
  const ColumnStats t = column_stats(r.torque.diff);
  row("max |.| per joint", t.max_abs, 1.0, "N m");
  row("RMS per joint", t.rms, 1.0, "N m");
  if (r.torque.diff_friction) {
    const ColumnStats f = column_stats(*r.torque.diff_friction);
    row("with friction model, max", f.max_abs, 1.0, "N m");
    row("with friction model, RMS", f.rms, 1.0, "N m");
  }
  row("MuJoCo - ours (cross-check)", column_stats(r.torque.tau_mujoco - r.torque.tau_id).max_abs, 1.0, "N m");
  for (const auto& n : r.notes) o << "- " << n << '\n';
  return o.str();
}

}  // namespace spacehil::validation
