#include "spacehil/validation/compensation_quality.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "spacehil/runtime/external_torque.hpp"

namespace spacehil::validation {
namespace {

CompensationStats stats(const Eigen::MatrixXd& tau, const std::vector<int>& rows) {
  CompensationStats s;
  const auto n = tau.cols();
  s.samples = static_cast<int>(rows.size());
  s.mean = s.rms = s.max_abs = Eigen::VectorXd::Zero(n);
  for (const int r : rows) {
    s.mean += tau.row(r).transpose();
    s.rms += tau.row(r).transpose().cwiseAbs2();
    s.max_abs = s.max_abs.cwiseMax(tau.row(r).transpose().cwiseAbs());
  }
  if (s.samples > 0) {
    s.mean /= s.samples;
    s.rms = (s.rms / s.samples).cwiseSqrt();
  }
  return s;
}

nlohmann::json to_list(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

nlohmann::json stats_json(const CompensationStats& s) {
  return {{"samples", s.samples}, {"mean", to_list(s.mean)}, {"rms", to_list(s.rms)}, {"max_abs", to_list(s.max_abs)}};
}

}  // namespace

CompensationQuality compensation_quality(const io::RunLog& log, const Scenario& sc,
                                         const std::vector<std::pair<std::string, Arm>>& extra) {
  CompensationQuality q;
  q.compensation = sc.emulation.compensation;
  q.torque_noise_std = sc.testbed.torque_noise_std;
  if (sc.output.log_every != 1)
    throw std::invalid_argument(log.path + ": logged every " + std::to_string(sc.output.log_every) +
                                " cycles; the torque estimate needs every cycle (output.log_every: 1)");
  const int n = sc.system.arm.n;
  const std::vector<double>& t = log.scalar("t");
  const Eigen::MatrixXd& theta = log.array("theta_measured");
  const Eigen::MatrixXd& tau = log.array("tau_measured");
  const auto rows = static_cast<int>(log.records);
  if (rows < 3 || theta.cols() != n || tau.cols() != n)
    throw std::invalid_argument(log.path + ": fewer than 3 records, or not the scenario's " + std::to_string(n) + " joints");

  std::vector<std::pair<std::string, Arm>> arms;
  const bool apart = sc.emulation.compensation_model.arm.n > 0;
  arms.emplace_back(apart ? "in use: compensation_model" : "in use: the emulated arm",
                    apart ? sc.emulation.compensation_model.arm : sc.system.arm);
  if (apart) arms.emplace_back("the emulated arm (robot:)", sc.system.arm);
  for (const auto& [label, arm] : extra) {
    const std::string why = compensation_model_mismatch(sc.system.arm, arm);
    if (!why.empty()) throw std::invalid_argument(label + " " + why);
    arms.emplace_back(label, arm);
  }

  // The estimate's instants: t_k (gravity) or t_{k-1} (dynamics, from k = 2 on).
  const bool dyn = q.compensation == GravityCompensation::Dynamics;
  const int first = dyn ? 2 : 1;
  for (int k = first; k < rows; ++k) {
    const int c = dyn ? k - 1 : k;
    q.t.push_back(t[static_cast<std::size_t>(c)]);
    const int lo = c - 1, hi = std::min(c + 1, rows - 1);
    const double h = t[static_cast<std::size_t>(hi)] - t[static_cast<std::size_t>(lo)];
    q.speed.push_back(((theta.row(hi) - theta.row(lo)) / h).cwiseAbs().maxCoeff());
  }
  for (const auto& [label, arm] : arms) {
    FixedBaseModel m;
    m.arm = arm;
    m.R_ine_base = sc.testbed.R_world_base;
    m.gravity_ine = sc.testbed.gravity_world;
    Data d(m);
    ModelResidual r;
    r.label = label;
    r.tau.resize(static_cast<Eigen::Index>(q.t.size()), n);
    VectorJ out(n);
    for (int k = first; k < rows; ++k) {
      const VectorJ q2 = theta.row(k).transpose(), tau2 = tau.row(k).transpose();
      if (dyn) {
        const VectorJ q0 = theta.row(k - 2).transpose(), q1 = theta.row(k - 1).transpose();
        const VectorJ tau1 = tau.row(k - 1).transpose();
        const auto i = static_cast<std::size_t>(k);
        external_torque_dynamics(m, d, q0, q1, q2, tau1, tau2, t[i - 1] - t[i - 2], t[i] - t[i - 1], out);
      } else {
        external_torque_gravity(m, d, q2, tau2, out);
      }
      r.tau.row(k - first) = out.transpose();
    }
    q.models.push_back(std::move(r));
  }
  summarise(q);
  return q;
}

void summarise(CompensationQuality& q) {
  std::vector<int> at_rest, moving;
  for (int s = 0; s < static_cast<int>(q.t.size()); ++s)
    (q.speed[static_cast<std::size_t>(s)] < kRestSpeed ? at_rest : moving).push_back(s);
  for (ModelResidual& r : q.models) {
    r.rest = stats(r.tau, at_rest);
    r.motion = stats(r.tau, moving);
  }
}

void append(CompensationQuality& into, const CompensationQuality& more) {
  if (into.models.empty()) {
    into = more;
    return;
  }
  if (more.models.size() != into.models.size() || more.compensation != into.compensation ||
      (!more.models.empty() && more.models[0].tau.cols() != into.models[0].tau.cols()))
    throw std::invalid_argument("the runs differ in their models, compensation or joints: compare them one at a time");
  const double offset = into.t.empty() ? 0.0 : into.t.back() + (more.t.size() > 1 ? more.t[1] - more.t[0] : 0.0);
  for (std::size_t k = 0; k < more.t.size(); ++k) {
    into.t.push_back(offset + more.t[k] - (more.t.empty() ? 0.0 : more.t.front()));
    into.speed.push_back(more.speed[k]);
  }
  for (std::size_t m = 0; m < into.models.size(); ++m) {
    Eigen::MatrixXd& a = into.models[m].tau;
    const Eigen::MatrixXd& b = more.models[m].tau;
    Eigen::MatrixXd c(a.rows() + b.rows(), a.cols());
    c << a, b;
    a = std::move(c);
  }
  into.torque_noise_std = std::max(into.torque_noise_std, more.torque_noise_std);
  summarise(into);
}

void write_compensation_json(const CompensationQuality& q, const std::string& path) {
  const std::size_t m = q.t.size();
  const std::size_t stride = std::max<std::size_t>(1, (m + 1999) / 2000);
  nlohmann::json j;
  j["compensation"] = q.compensation == GravityCompensation::Dynamics ? "dynamics" : "gravity";
  j["torque_noise_std"] = q.torque_noise_std;
  j["rest_speed"] = kRestSpeed;
  std::vector<double> t, speed;
  for (std::size_t k = 0; k < m; k += stride) {
    t.push_back(q.t[k]);
    speed.push_back(q.speed[k]);
  }
  j["t"] = t;
  j["speed"] = speed;
  j["models"] = nlohmann::json::array();
  for (const ModelResidual& r : q.models) {
    nlohmann::json series = nlohmann::json::array();
    for (std::size_t k = 0; k < m; k += stride) series.push_back(to_list(r.tau.row(static_cast<Eigen::Index>(k)).transpose()));
    j["models"].push_back({{"label", r.label}, {"rest", stats_json(r.rest)}, {"motion", stats_json(r.motion)}, {"tau", series}});
  }
  std::ofstream out(path);
  out << j.dump() << '\n';
  if (!out) throw std::runtime_error(path + ": cannot write");
}

std::string compensation_table(const CompensationQuality& q) {
  std::string s;
  char line[160];
  std::snprintf(line, sizeof line, "gravity compensation residual (%s compensation; at rest: fastest joint < %g rad/s)\n",
                q.compensation == GravityCompensation::Dynamics ? "dynamics" : "gravity", kRestSpeed);
  s += line;
  for (const ModelResidual& r : q.models) {
    std::snprintf(line, sizeof line, "%s: %d samples at rest, %d in motion\n  joint   rest rms   rest max   motion rms   motion max  [N m]\n",
                  r.label.c_str(), r.rest.samples, r.motion.samples);
    s += line;
    for (Eigen::Index i = 0; i < r.tau.cols(); ++i) {
      auto at = [i](const Eigen::VectorXd& v) { return v.size() > i ? v[i] : 0.0; };
      std::snprintf(line, sizeof line, "  %5d %10.4f %10.4f %12.4f %12.4f\n", static_cast<int>(i + 1), at(r.rest.rms),
                    at(r.rest.max_abs), at(r.motion.rms), at(r.motion.max_abs));
      s += line;
    }
  }
  if (q.torque_noise_std > 0.0) {
    std::snprintf(line, sizeof line, "torque sensor noise (scenario): %.4g N m\n", q.torque_noise_std);
    s += line;
  }
  return s;
}

}  // namespace spacehil::validation
