#include "spacehil/io/model_report.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/io/json.hpp"
#include "spacehil/io/robots.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/rotations.hpp"

namespace spacehil::io {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;  // rad per deg

using ojson = nlohmann::ordered_json;

// Matrix/vector to JSON; -0.0 printed as 0.0.
template <class Derived>
ojson J(const Eigen::MatrixBase<Derived>& m) {
  const Eigen::MatrixXd clean = (m.array() + 0.0).matrix();
  return ojson(io::to_json(clean));
}

std::string fmt(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

// Eigen does not check sizes in a release build: a wrong one would be undefined behaviour.
template <class Vector>
void check_vector(const std::string& name, const Vector& v, Eigen::Index size) {
  if (v.size() != size) {
    throw ModelReportError(name + ": expected " + std::to_string(size) + " values, got " +
                           std::to_string(v.size()));
  }
  if (!v.allFinite()) throw ModelReportError(name + ": not all values are finite");
}

void check_request(const ModelReportRequest& q, const Arm& arm) {
  check_vector("theta_m", q.theta_m, arm.n);
  check_joint_limits("theta_m", arm, q.theta_m, AngleUnit::rad);
  if (q.theta_m_deg) check_vector("theta_m_deg", *q.theta_m_deg, arm.n);
  check_vector("r_s_ine", q.r_s_ine, 3);
  check_vector("Theta_s_ine", q.Theta_s_ine, 3);
  if (q.Theta_s_ine_deg) check_vector("Theta_s_ine_deg", *q.Theta_s_ine_deg, 3);
  check_vector("dtheta_m", q.dtheta_m, arm.n);
  if (q.v_s_omega_s) check_vector("v_s_omega_s", *q.v_s_omega_s, 6);
}

ojson units_json() {
  ojson u;
  u["length"] = "m";
  u["angle"] = "rad; deg in keys ending in _deg";
  u["velocity"] = "m/s, rad/s";
  u["mass"] = "kg; inertia kg m^2";
  u["force"] = "N; torque N m";
  u["frames"] =
      "_ine: inertial frame Pi_ine; _base: arm base frame (robot's own); _ee: end effector "
      "(flange); R_a_b maps b coordinates to a; r_x_f: point x in frame f";
  u["euler"] = "ZYX, Theta = [psi_z, theta_y, phi_x], R = Rz(psi_z) Ry(theta_y) Rx(phi_x)";
  u["T_Theta_inverse"] = "E(Theta_ee): omega_ee (inertial axes) = E dTheta_ee/dt";
  u["q_v"] = "[v_s (satellite CoM, inertial); omega_s (inertial axes); dtheta_m]";
  u["Q"] = "[F_s; tau_s about the satellite CoM; tau_m]";
  u["momentum"] = "P_L = [P; L], L about the satellite CoM, inertial axes";
  u["twist"] = "J_s, J_m, J_d map to [v_ee; omega_ee], inertial, at the end-effector origin";
  u["matrices"] = "arrays of rows";
  return u;
}

}  // namespace

ModelReportRequest default_model_report_request(const std::string& robot) {
  const Arm arm = robot_by_name(robot);
  ModelReportRequest q;
  q.robot = robot;
  q.dtheta_m = VectorJ::Zero(arm.n);
  const builtin::PaperScenario paper = builtin::paper_scenario();
  if (arm.n != paper.theta_initial.size()) {
    q.theta_m = VectorJ::Zero(arm.n);
    q.theta_m_source = "zero (the paper's configuration has 7 joints)";
    return q;
  }
  // Same physical pose in another model's convention: via the controller's readings.
  const Arm paper_arm = builtin::iiwa14_paper();
  VectorJ reading = VectorJ::Zero(arm.n);
  model_to_controller(paper_arm, paper.theta_initial, reading);
  q.theta_m = VectorJ::Zero(arm.n);
  controller_to_model(arm, reading, q.theta_m);
  const bool mapped = q.theta_m != paper.theta_initial;
  q.theta_m_source = mapped ? "paper section 4.2 initial configuration, mapped from the paper's "
                              "joint signs to this model's (via controller_joint_sign and _order)"
                            : "paper section 4.2 initial configuration";
  return q;
}

ModelReportRequest model_report_request(const Scenario& scenario) {
  ModelReportRequest q;
  q.robot = scenario.robot;
  q.system = scenario.system;
  q.theta_m = scenario.theta_initial;
  q.theta_m_source = "scenario " + scenario.source + " (initial)";
  q.dtheta_m = VectorJ::Zero(scenario.system.arm.n);
  q.r_s_ine = scenario.satellite_initial.r_s_ine;
  q.Theta_s_ine = euler_zyx_from_matrix(scenario.satellite_initial.R_ine_sat);
  return q;
}

void check_joint_limits(const std::string& name, const Arm& arm, const VectorJ& theta_m,
                        AngleUnit unit) {
  constexpr double tol = 1e-12;  // rad: the limits are themselves converted from deg
  const double unit_per_rad = unit == AngleUnit::deg ? 1.0 / kDeg : 1.0;
  const std::string unit_name = unit == AngleUnit::deg ? "deg" : "rad";
  for (int i = 0; i < arm.n; ++i) {
    const JointLimits& L = arm.links[i].limits;
    if (theta_m[i] < L.position_min - tol || theta_m[i] > L.position_max + tol) {
      const std::string joint =
          arm.links[i].joint_name.empty() ? "" : " (" + arm.links[i].joint_name + ")";
      throw ModelReportError(name + ": joint " + std::to_string(i + 1) + joint + " = " +
                             fmt(theta_m[i] * unit_per_rad) + " " + unit_name +
                             " is outside its limits [" + fmt(L.position_min * unit_per_rad) +
                             ", " + fmt(L.position_max * unit_per_rad) + "] " + unit_name);
    }
  }
}

ojson model_report(const ModelReportRequest& request) {
  SystemModel model;
  if (request.system) {
    model = *request.system;
  } else {
    model.arm = robot_by_name(request.robot);
    model.satellite = builtin::paper_satellite();
  }
  model.gravity_ine.setZero();
  validate(model);
  const Arm& arm = model.arm;
  const int n = arm.n;
  check_request(request, arm);

  const VectorJ& theta = request.theta_m;
  const VectorJ& dtheta = request.dtheta_m;
  SatellitePose pose;
  pose.r_s_ine = request.r_s_ine;
  pose.R_ine_sat = matrix_from_euler_zyx(request.Theta_s_ine);

  // ---- Model plant: FK, J_s, J_m, H2, H3, J_d (eqs. 5-8) ----
  Data d(model);
  compute_model_plant(model, d, pose, theta);
  Matrix3d R_base_ee;
  Vector3d r_ee_base;
  ee_in_base(d, R_base_ee, r_ee_base);
  const Vector3d Theta_ee = euler_zyx_from_matrix(d.ee[0].R_ine_ee);

  const bool velocity_given = request.v_s_omega_s.has_value();
  const Vector6d v_s_omega_s =
      velocity_given ? *request.v_s_omega_s : Vector6d(satellite_velocity(d, dtheta));  // eq. 7
  VectorV q_v(6 + n);
  q_v << v_s_omega_s, dtheta;
  const Vector6d P_L = momentum(d, q_v);  // eq. 6

  const Matrix6d JJt = d.ee[0].J_d * d.ee[0].J_d.transpose();
  const double manipulability = std::sqrt(std::fmax(0.0, JJt.determinant()));

  // ---- Equation of motion (eq. 4), free floating, zero gravity ----
  Data dm(model);
  crba(model, dm, pose, theta);
  const MatrixVV M = dm.M;
  Data dc(model);
  nonlinear_effects(model, dc, pose, theta, q_v);
  const VectorV C_qv = dc.nle;

  // ---- Fixed-base arm on the ground, base upright, standard gravity ----
  FixedBaseModel ground;
  ground.arm = arm;
  ground.gravity_ine = Vector3d(0.0, 0.0, -9.80665);
  validate(ground);
  Data dg(ground);
  gravity_torques(ground, dg, theta);
  const VectorJ G_fixed_base = dg.tau.head(n);

  // ---- Report ----
  ojson r;
  r["robot"] = request.robot;
  r["robot_model"] = arm.name;
  r["units"] = units_json();
  r["theta_m_source"] = request.theta_m_source;
  r["theta_m_rad"] = J(theta);
  r["theta_m_deg"] = J(request.theta_m_deg.value_or(VectorJ(theta / kDeg)));
  r["dtheta_m_rad_s"] = J(dtheta);
  r["r_s_ine"] = J(pose.r_s_ine);
  r["Theta_s_ine_deg"] = J(request.Theta_s_ine_deg.value_or(request.Theta_s_ine / kDeg));
  r["r_ee_ine"] = J(d.ee[0].r_ee_ine);
  r["R_ine_ee"] = J(d.ee[0].R_ine_ee);
  r["Theta_ee_ine_deg"] = J(Theta_ee / kDeg);
  r["r_ee_base"] = J(r_ee_base);
  r["R_base_ee"] = J(R_base_ee);
  r["T_Theta_inverse"] = J(T_Theta_inverse(Theta_ee));
  r["J_s"] = J(d.ee[0].J_s);
  r["J_m"] = J(d.ee[0].J_m);
  r["H2"] = J(d.H2);
  r["H3"] = J(d.H3);
  r["J_d"] = J(d.ee[0].J_d);
  // The tree and every end effector (the keys above are those of end effector 0).
  {
    ojson parents = ojson::array(), types = ojson::array(), joints = ojson::array();
    for (int i = 0; i < n; ++i) {
      parents.push_back(arm.links[i].parent);
      types.push_back(arm.links[i].type == JointType::Prismatic ? "prismatic" : "revolute");
      joints.push_back(arm.links[i].joint_name);
    }
    r["joint_names"] = joints;
    // Toward the robot controller: axis k reads model joint order[k] (1-based), sign per model joint.
    ojson order = ojson::array(), signs = ojson::array();
    for (int k = 0; k < n; ++k) {
      order.push_back(arm.controller_joint_order[static_cast<std::size_t>(k)] + 1);
      signs.push_back(arm.controller_joint_sign[static_cast<std::size_t>(k)]);
    }
    r["controller_joint_order"] = order;
    r["controller_joint_sign"] = signs;
    r["joint_types"] = types;
    r["link_parents"] = parents;
    ojson ees = ojson::array();
    for (int k = 0; k < arm.n_ee; ++k) {
      const EndEffectorState& e = d.ee[k];
      Matrix3d R_be;
      Vector3d r_be;
      ee_in_base(d, R_be, r_be, k);
      ojson o;
      o["name"] = arm.end_effectors[k].name;
      o["link"] = arm.links[arm.end_effectors[k].link].name;
      o["r_ee_ine"] = J(e.r_ee_ine);
      o["R_ine_ee"] = J(e.R_ine_ee);
      o["Theta_ee_ine_deg"] = J(Vector3d(euler_zyx_from_matrix(e.R_ine_ee) / kDeg));
      o["r_ee_base"] = J(r_be);
      o["R_base_ee"] = J(R_be);
      o["J_s"] = J(e.J_s);
      o["J_m"] = J(e.J_m);
      o["J_d"] = J(e.J_d);
      const Matrix6d A = e.J_d * e.J_d.transpose();
      o["manipulability"] = std::sqrt(std::fmax(0.0, A.determinant()));
      ees.push_back(o);
    }
    r["end_effectors"] = ees;
  }
  r["v_s_omega_s_source"] = velocity_given ? request.v_s_omega_s_source : "eq. 7 (zero momentum)";
  r["v_s_omega_s"] = J(v_s_omega_s);
  r["P_L"] = J(P_L);
  r["M"] = J(M);
  r["M_s"] = J(M.topLeftCorner(6, 6));
  r["M_sm"] = J(M.topRightCorner(6, n));
  r["M_m"] = J(M.bottomRightCorner(n, n));
  r["C_qv"] = J(C_qv);
  r["G_fixed_base"] = J(G_fixed_base);
  r["manipulability"] = manipulability;
  r["notes"] = arm.notes;
  return r;
}

}  // namespace spacehil::io
