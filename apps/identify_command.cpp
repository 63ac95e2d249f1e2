#include "identify_command.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "model_command.hpp"  // UsageError
#include "spacehil/identification/identify.hpp"
#include "spacehil/io/robots.hpp"
#include "spacehil/io/run_log_reader.hpp"
#include "spacehil/io/urdf.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/io/urdf_writer.hpp"
#include "spacehil/model/error.hpp"

namespace spacehil::app {
namespace {

std::vector<double> to_vec(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

io::RunLog read_log(const std::string& path, std::ostream& err) {
  try {
    io::RunLog log = io::read_run_log(path);
    for (const std::string& w : log.warnings) err << "spacehil: warning: " << w << '\n';
    return log;
  } catch (const io::RunLogError& e) {
    throw UsageError(e.what());
  }
}

// The prior named on the command line, with the log robot's mounting; its kinematics must be
// the log robot's (the flange at random joint angles within 0.1 mm), else the regressor would
// describe another arm.
FixedBaseModel named_prior(const std::string& name, const std::string& tip, const FixedBaseModel& log_model) {
  FixedBaseModel m = log_model;
  try {
    const bool file = name.find('/') != std::string::npos || name.find(".urdf") != std::string::npos;
    m.arm = file ? io::arm_from_urdf_file(name, "base_link", tip) : io::robot_by_name(name);
  } catch (const std::exception& e) {
    throw UsageError(std::string("--prior: ") + e.what());
  }
  if (m.arm.n != log_model.arm.n)
    throw UsageError("--prior " + name + " has " + std::to_string(m.arm.n) + " joints, the logged robot " +
                     std::to_string(log_model.arm.n));
  Data d1(m), d2(log_model);
  VectorJ q(m.arm.n);
  for (int k = 0; k < 5; ++k) {
    for (int j = 0; j < m.arm.n; ++j) q[j] = std::sin(1.7 * k + 0.9 * j);
    forward_kinematics(m, d1, q);
    forward_kinematics(log_model, d2, q);
    if ((d1.ee[0].r_ee_ine - d2.ee[0].r_ee_ine).norm() > 1e-4)
      throw UsageError("--prior " + name + ": its kinematics are not the logged robot's (flange " +
                       fmt("%.4f", (d1.ee[0].r_ee_ine - d2.ee[0].r_ee_ine).norm()) +
                       " m apart at the same joint angles); identification needs the same joint frames");
  }
  m.arm.notes.push_back("prior of spacehil identify: " + name);
  return m;
}

}  // namespace

void run_identify_command(const IdentifyCommandOptions& o, std::ostream& out, std::ostream& err) {
  if (o.logs.empty()) throw UsageError("identify: no run log given");
  if (o.out_path.empty()) throw UsageError("identify: --out MODEL.urdf is required");
  if (!(o.prior_weight >= 0.0) || !std::isfinite(o.prior_weight)) throw UsageError("--prior-weight must be >= 0");
  if (o.stride < 1) throw UsageError("--stride must be >= 1");
  identification::IdentifyOptions io_;
  io_.regressor.friction = !o.no_friction;
  io_.prior_weight = o.prior_weight;
  identification::PrepareOptions po;
  po.stride = o.stride;
  FixedBaseModel prior;
  std::vector<identification::MeasuredTrajectory> data, validation;
  try {
    for (std::size_t k = 0; k < o.logs.size(); ++k) {
      const io::RunLog log = read_log(o.logs[k], err);
      if (k == 0) {
        prior = identification::prior_from_log(log);
        if (!o.prior.empty()) prior = named_prior(o.prior, o.prior_tip, prior);
      }
      data.push_back(identification::prepare_log(log, prior.arm.n, po));
    }
    for (const std::string& v : o.validate) {
      const io::RunLog log = read_log(v, err);
      identification::PrepareOptions pv;
      validation.push_back(identification::prepare_log(log, prior.arm.n, pv));
    }
  } catch (const identification::IdentificationError& e) {
    throw UsageError(std::string("cannot identify: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("cannot identify: ") + e.what());
  }
  identification::IdentificationResult r;
  try {
    r = identification::identify(prior, data, io_);
  } catch (const identification::IdentificationError& e) {
    throw UsageError(std::string("cannot identify from ") + o.logs.front() + (o.logs.size() > 1 ? " ..." : "") + ": " +
                     e.what());
  }
  const identification::Estimate& chosen = o.least_squares_only ? r.wls : r.consistent;
  if (!o.quiet) out << identification::summary_table(r);

  // Torque prediction: on the validation logs if given, else on the identification data.
  const std::vector<identification::MeasuredTrajectory>& check = validation.empty() ? data : validation;
  nlohmann::json jval = nlohmann::json::array();
  if (!o.quiet)
    out << "torque prediction on " << (validation.empty() ? "the identification data" : "the validation logs")
        << " [N m]: RMS / max per joint\n";
  for (const auto& m : check) {
    const auto pp = identification::predict_torques(prior, r.prior_full, m, io_.regressor);
    const auto pi = identification::predict_torques(prior, chosen.full, m, io_.regressor);
    if (!o.quiet) {
      out << "  " << m.source << '\n';
      const auto row = [&](const char* name, const identification::TorquePrediction& p) {
        out << "    " << name;
        for (Eigen::Index j = 0; j < p.rms.size(); ++j) out << "  " << fmt("%.3f", p.rms[j]) << "/" << fmt("%.2f", p.max_abs[j]);
        out << '\n';
      };
      row("prior     ", pp);
      row("identified", pi);
    }
    // At most ~2000 samples of the series for the report's figure.
    const Eigen::Index N = m.tau.rows(), step = std::max<Eigen::Index>(1, N / 2000);
    nlohmann::json t = nlohmann::json::array(), meas = nlohmann::json::array(), tp = nlohmann::json::array(),
                   ti = nlohmann::json::array();
    for (Eigen::Index k = 0; k < N; k += step) {
      t.push_back(m.t[static_cast<std::size_t>(k)]);
      meas.push_back(to_vec(m.tau.row(k).transpose()));
      tp.push_back(to_vec(pp.tau_model.row(k).transpose()));
      ti.push_back(to_vec(pi.tau_model.row(k).transpose()));
    }
    jval.push_back({{"source", m.source},
                    {"is_validation", !validation.empty()},
                    {"rms_prior", to_vec(pp.rms)},
                    {"max_prior", to_vec(pp.max_abs)},
                    {"rms_identified", to_vec(pi.rms)},
                    {"max_identified", to_vec(pi.max_abs)},
                    {"t", t},
                    {"tau_measured", meas},
                    {"tau_prior", tp},
                    {"tau_identified", ti}});
  }

  // The model file.
  Arm arm;
  try {
    arm = identification::arm_with_parameters(prior.arm, chosen.full);
  } catch (const ModelError& e) {
    throw UsageError(std::string("the ") + (o.least_squares_only ? "least-squares" : "consistent") +
                     " estimate is not a valid arm: " + e.what());
  }
  io::UrdfWriteOptions wo;
  wo.robot_name = prior.arm.name + "_identified";
  const int n = prior.arm.n;
  if (io_.regressor.friction) {
    for (int j = 0; j < n; ++j) {
      wo.viscous.push_back(chosen.full[10 * n + 3 * j]);
      wo.coulomb.push_back(chosen.full[10 * n + 3 * j + 1]);
    }
  }
  wo.comments.push_back("Identified by spacehil identify from " + std::to_string(o.logs.size()) + " run log(s), " +
                        std::to_string(r.samples) + " samples; estimate: " +
                        (o.least_squares_only ? "weighted least squares (prior-nearest arm)" : "physically consistent") +
                        "; prior: " + prior.arm.name + ".");
  std::string signs, order;
  for (int j = 0; j < n; ++j) signs += (j ? ", " : "") + fmt("%.0f", prior.arm.controller_joint_sign[static_cast<std::size_t>(j)]);
  if (!prior.arm.controller_order_is_identity()) {
    for (int k = 0; k < n; ++k) order += (k ? ", " : "") + std::to_string(prior.arm.controller_joint_order[static_cast<std::size_t>(k)] + 1);
    order = ", controller_joint_order: [" + order + "]";
  }
  wo.comments.push_back("Use in a scenario: robot: {urdf: " + std::filesystem::path(o.out_path).filename().string() +
                        ", base_link: base_link, tip_link: " +
                        (arm.end_effectors[0].name.empty() ? std::string("ee0") : arm.end_effectors[0].name) +
                        ", controller_joint_sign: [" + signs + "]" + order + "}");
  if (io_.regressor.friction) {
    std::string off;
    for (int j = 0; j < n; ++j) off += (j ? " " : "") + fmt("%.4g", chosen.full[10 * n + 3 * j + 2]);
    wo.comments.push_back("Torque offsets per joint [N m] (not in the URDF): " + off);
  }
  {
    std::ofstream f(o.out_path);
    if (!f) throw UsageError("cannot write '" + o.out_path + "'");
    f << io::urdf_from_arm(arm, wo);
    if (!f) throw UsageError("cannot write '" + o.out_path + "'");
  }

  // The result file.
  const std::filesystem::path op(o.out_path);
  const std::string json_path =
      o.json_path.empty() ? (op.parent_path() / (op.stem().string() + ".identification.json")).string() : o.json_path;
  nlohmann::json j;
  j["logs"] = o.logs;
  j["validation_logs"] = o.validate;
  j["prior"] = prior.arm.name;
  j["samples"] = r.samples;
  j["condition_number"] = r.condition_number;
  j["seconds"] = r.seconds;
  j["full_names"] = r.full_names;
  j["base_names"] = r.base_names;
  j["base_independent"] = r.base.independent;
  j["base_dependent"] = r.base.dependent;
  nlohmann::json beta = nlohmann::json::array();
  for (Eigen::Index k = 0; k < r.base.beta.rows(); ++k) beta.push_back(to_vec(r.base.beta.row(k).transpose()));
  j["base_beta"] = beta;  // base = full[independent] + beta full[dependent]
  j["sigma_torque"] = to_vec(r.sigma);
  j["prior_full"] = to_vec(r.prior_full);
  j["prior_base"] = to_vec(r.prior_base);
  const auto est = [&](const identification::Estimate& e) {
    nlohmann::json x;
    x["base"] = to_vec(e.base);
    x["base_std"] = to_vec(e.base_std);
    x["full"] = to_vec(e.full);
    x["rms"] = to_vec(e.rms);
    x["physical"] = e.physical();
    x["min_pseudo_inertia_eigenvalue"] = e.min_pseudo_inertia_eigenvalue;
    return x;
  };
  j["ols"] = est(r.ols);
  j["wls"] = est(r.wls);
  j["consistent"] = est(r.consistent);
  j["ceres"] = r.ceres_report;
  j["ceres_converged"] = r.ceres_converged;
  j["written"] = o.least_squares_only ? "wls" : "consistent";
  j["predictions"] = jval;
  {
    std::ofstream f(json_path);
    if (!f) throw UsageError("cannot write '" + json_path + "'");
    f << j.dump(1) << '\n';
  }
  out << "model: " << o.out_path << "\nresults: " << json_path << '\n';
}

CLI::App* add_identify_command(CLI::App& app, IdentifyCommandOptions& o, std::ostream& out, std::ostream& err) {
  auto* cmd = app.add_subcommand(
      "identify",
      "dynamic-parameter identification of the arm from the joint torques of run logs: smoothing spline, "
      "base-parameter regressor, OLS/WLS with standard deviations, physically consistent estimate (Ceres); "
      "writes the identified arm as a URDF and MODEL.identification.json");
  cmd->add_option("logs", o.logs, "run logs with measured joint torques (the MuJoCo test-bed or a real iiwa)")
      ->required()
      ->type_name("RUN.h5 ...");
  cmd->add_option("--out", o.out_path, "identified model (URDF)")->required()->type_name("MODEL.urdf");
  cmd->add_option("--validate", o.validate, "run logs to predict the torques of (not used for identifying)");
  cmd->add_option("--prior", o.prior,
                  "a-priori model: a built-in robot or a URDF (default: the robot of the first log's scenario)");
  cmd->add_option("--prior-tip", o.prior_tip, "tip link of a --prior URDF (default flange)");
  cmd->add_option("--json", o.json_path, "results file (default: MODEL.identification.json next to --out)");
  cmd->add_flag("--no-friction", o.no_friction, "no friction columns (viscous, Coulomb, offset)");
  cmd->add_flag("--least-squares", o.least_squares_only, "write the weighted least-squares estimate instead");
  cmd->add_option("--prior-weight", o.prior_weight, "weight of the prior in the consistent estimate (default 10)");
  cmd->add_option("--stride", o.stride, "use every N-th sample (default 1)");
  cmd->add_flag("--quiet", o.quiet, "print only the output paths");
  cmd->footer("Exit codes: 0 ok, 2 bad input (the message names the file and why), 1 unexpected failure.");
  cmd->callback([&o, &out, &err] { run_identify_command(o, out, err); });
  return cmd;
}

}  // namespace spacehil::app
