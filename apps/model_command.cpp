#include "model_command.hpp"

#include <charconv>
#include <cmath>
#include <system_error>
#include <numbers>
#include <sstream>
#include <vector>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/io/json.hpp"
#include "spacehil/io/robots.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/error.hpp"
#include "spacehil/model/rotations.hpp"

namespace spacehil::app {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;  // rad per deg

using ojson = nlohmann::ordered_json;

// Matrix/vector to JSON; -0.0 printed as 0.0.
template <class Derived>
ojson J(const Eigen::MatrixBase<Derived>& m) {
  const Eigen::MatrixXd clean = (m.array() + 0.0).matrix();
  return ojson(io::to_json(clean));
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::string fmt(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

// Comma-separated finite numbers; exactly `expected` of them. `what` says what they are.
std::vector<double> parse_list(const std::string& option, const std::string& text,
                               std::size_t expected, const std::string& what) {
  std::vector<std::string> tokens;
  std::size_t start = 0;
  while (true) {
    const auto comma = text.find(',', start);
    tokens.push_back(trim(text.substr(start, comma == std::string::npos ? comma : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (tokens.size() != expected) {
    throw UsageError(option + ": expected " + std::to_string(expected) + " comma-separated values (" +
                     what + "), got " + std::to_string(tokens.size()) + " in '" + text + "'");
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    const std::string& t = tokens[i];
    const std::string where = option + ": value " + std::to_string(i + 1) + " ";
    if (t.empty()) throw UsageError(where + "is empty in '" + text + "'");
    // Decimal only (no hex); a leading '+' is allowed.
    const char* first = t.data() + (t[0] == '+' ? 1 : 0);
    if (t[0] == '+' && (t.size() == 1 || t[1] == '-' || t[1] == '+')) {
      throw UsageError(where + "'" + t + "' is not a number");
    }
    const char* last = t.data() + t.size();
    double v = 0.0;
    const auto [end, ec] = std::from_chars(first, last, v, std::chars_format::general);
    if (ec == std::errc::invalid_argument || end != last) {
      throw UsageError(where + "'" + t + "' is not a number");
    }
    if (ec == std::errc::result_out_of_range) {
      throw UsageError(where + "'" + t + "' is out of the range of a double");
    }
    if (!std::isfinite(v)) throw UsageError(where + "'" + t + "' is not a finite number");
    values.push_back(v);
  }
  return values;
}

Vector3d parse_vector3(const std::string& option, const std::string& text, const std::string& what,
                       double scale = 1.0) {
  const auto v = parse_list(option, text, 3, what);
  return Vector3d(v[0], v[1], v[2]) * scale;
}

VectorJ parse_joints(const std::string& option, const std::string& text, const Arm& arm,
                     double scale) {
  const auto v = parse_list(option, text, static_cast<std::size_t>(arm.n),
                            "one per joint of the " + std::to_string(arm.n) + "-joint arm");
  VectorJ q(arm.n);
  for (int i = 0; i < arm.n; ++i) q[i] = v[static_cast<std::size_t>(i)] * scale;
  return q;
}

// The model and the default state before the options apply. This is where `--scenario FILE`
// (YAML, a later issue) plugs in: it fills the same struct from the file.
struct Setup {
  std::string robot_name;
  SystemModel system;
  VectorJ theta_m;  // default joint configuration
  std::string theta_m_source;
};

Setup base_setup(const ModelCommandOptions& opts) {
  Setup s;
  s.robot_name = opts.robot;
  try {
    s.system.arm = io::robot_by_name(opts.robot);
  } catch (const ModelError& e) {
    throw UsageError(std::string("--robot: ") + e.what());
  }
  s.system.satellite = builtin::paper_satellite();
  s.system.gravity_ine.setZero();
  validate(s.system);
  const builtin::PaperScenario paper = builtin::paper_scenario();
  if (s.system.arm.n == paper.theta_initial.size()) {
    // The paper's angles follow its Table 1 (the built-in iiwa14 model). Same physical pose in
    // another model's convention: via the controller's readings, reading = sign .* model.
    const Arm paper_arm = builtin::iiwa14_paper();
    s.theta_m = paper.theta_initial;
    bool mapped = false;
    for (int i = 0; i < s.system.arm.n; ++i) {
      const double sign = paper_arm.controller_joint_sign[static_cast<std::size_t>(i)] *
                          s.system.arm.controller_joint_sign[static_cast<std::size_t>(i)];
      s.theta_m[i] *= sign;
      mapped = mapped || sign < 0.0;
    }
    s.theta_m_source = mapped ? "paper section 4.2 initial configuration, mapped from the paper's "
                                "joint signs to this model's (via controller_joint_sign)"
                              : "paper section 4.2 initial configuration";
  } else {
    s.theta_m = VectorJ::Zero(s.system.arm.n);
    s.theta_m_source = "zero (the paper's configuration has 7 joints)";
  }
  return s;
}

void check_joint_limits(const std::string& option, const Arm& arm, const VectorJ& theta,
                        double unit_per_rad, const std::string& unit) {
  constexpr double tol = 1e-12;  // rad: the limits are themselves converted from deg
  for (int i = 0; i < arm.n; ++i) {
    const JointLimits& L = arm.links[i].limits;
    if (theta[i] < L.position_min - tol || theta[i] > L.position_max + tol) {
      const std::string joint =
          arm.links[i].joint_name.empty() ? "" : " (" + arm.links[i].joint_name + ")";
      throw UsageError(option + ": joint " + std::to_string(i + 1) + joint + " = " +
                       fmt(theta[i] * unit_per_rad) + " " + unit + " is outside its limits [" +
                       fmt(L.position_min * unit_per_rad) + ", " +
                       fmt(L.position_max * unit_per_rad) + "] " + unit);
    }
  }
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

ojson model_report(const ModelCommandOptions& opts) {
  Setup setup = base_setup(opts);
  const SystemModel& model = setup.system;
  const Arm& arm = model.arm;
  const int n = arm.n;

  // ---- Inputs ----
  VectorJ theta = setup.theta_m;
  VectorJ theta_deg = theta / kDeg;  // as typed when given in deg
  std::string theta_source = setup.theta_m_source;
  if (!opts.theta_deg.empty()) {
    theta_deg = parse_joints("--theta-deg", opts.theta_deg, arm, 1.0);
    theta = theta_deg * kDeg;
    check_joint_limits("--theta-deg", arm, theta, 1.0 / kDeg, "deg");
    theta_source = "--theta-deg";
  } else if (!opts.theta_rad.empty()) {
    theta = parse_joints("--theta-rad", opts.theta_rad, arm, 1.0);
    theta_deg = theta / kDeg;
    check_joint_limits("--theta-rad", arm, theta, 1.0, "rad");
    theta_source = "--theta-rad";
  } else {
    check_joint_limits("default configuration", arm, theta, 1.0 / kDeg, "deg");
  }

  SatellitePose pose;
  Vector3d Theta_s = Vector3d::Zero(), Theta_s_deg = Vector3d::Zero();
  if (!opts.r_s.empty()) pose.r_s_ine = parse_vector3("--r-s", opts.r_s, "x,y,z in m");
  if (!opts.Theta_s_deg.empty()) {
    Theta_s_deg = parse_vector3("--Theta-s-deg", opts.Theta_s_deg, "ZYX psi_z,theta_y,phi_x in deg");
    Theta_s = Theta_s_deg * kDeg;
  } else if (!opts.Theta_s_rad.empty()) {
    Theta_s = parse_vector3("--Theta-s-rad", opts.Theta_s_rad, "ZYX psi_z,theta_y,phi_x in rad");
    Theta_s_deg = Theta_s / kDeg;
  }
  pose.R_ine_sat = matrix_from_euler_zyx(Theta_s);

  VectorJ dtheta = VectorJ::Zero(n);
  if (!opts.dtheta_deg_s.empty()) {
    dtheta = parse_joints("--dtheta-deg-s", opts.dtheta_deg_s, arm, kDeg);
  } else if (!opts.dtheta_rad_s.empty()) {
    dtheta = parse_joints("--dtheta-rad-s", opts.dtheta_rad_s, arm, 1.0);
  }

  const bool velocity_given =
      !opts.v_s.empty() || !opts.omega_s_deg_s.empty() || !opts.omega_s_rad_s.empty();
  Vector3d v_s = Vector3d::Zero(), omega_s = Vector3d::Zero();
  if (!opts.v_s.empty()) v_s = parse_vector3("--v-s", opts.v_s, "x,y,z in m/s");
  if (!opts.omega_s_deg_s.empty()) {
    omega_s = parse_vector3("--omega-s-deg-s", opts.omega_s_deg_s, "x,y,z in deg/s", kDeg);
  } else if (!opts.omega_s_rad_s.empty()) {
    omega_s = parse_vector3("--omega-s-rad-s", opts.omega_s_rad_s, "x,y,z in rad/s");
  }

  // ---- Model plant: FK, J_s, J_m, H2, H3, J_d (eqs. 5-8) ----
  Data d(model);
  compute_model_plant(model, d, pose, theta);
  Matrix3d R_base_ee;
  Vector3d r_ee_base;
  ee_in_base(d, R_base_ee, r_ee_base);
  const Vector3d Theta_ee = euler_zyx_from_matrix(d.R_ine_ee);

  Vector6d v_s_omega_s;
  if (velocity_given) {
    v_s_omega_s << v_s, omega_s;
  } else {
    v_s_omega_s = satellite_velocity(d, dtheta);  // eq. 7
  }
  VectorV q_v(6 + n);
  q_v << v_s_omega_s, dtheta;
  const Vector6d P_L = momentum(d, q_v);  // eq. 6

  const Matrix6d JJt = d.J_d * d.J_d.transpose();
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
  r["robot"] = setup.robot_name;
  r["robot_model"] = arm.name;
  r["units"] = units_json();
  r["theta_m_source"] = theta_source;
  r["theta_m_rad"] = J(theta);
  r["theta_m_deg"] = J(theta_deg);
  r["dtheta_m_rad_s"] = J(dtheta);
  r["r_s_ine"] = J(pose.r_s_ine);
  r["Theta_s_ine_deg"] = J(Theta_s_deg);
  r["r_ee_ine"] = J(d.r_ee_ine);
  r["R_ine_ee"] = J(d.R_ine_ee);
  r["Theta_ee_ine_deg"] = J(Theta_ee / kDeg);
  r["r_ee_base"] = J(r_ee_base);
  r["R_base_ee"] = J(R_base_ee);
  r["T_Theta_inverse"] = J(T_Theta_inverse(Theta_ee));
  r["J_s"] = J(d.J_s);
  r["J_m"] = J(d.J_m);
  r["H2"] = J(d.H2);
  r["H3"] = J(d.H3);
  r["J_d"] = J(d.J_d);
  r["v_s_omega_s_source"] = velocity_given ? "given (--v-s / --omega-s-*; missing part zero)"
                                           : "eq. 7 (zero momentum)";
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

void run_model_command(const ModelCommandOptions& opts, std::ostream& out) {
  ojson report = model_report(opts);
  if (!opts.only.empty()) {
    ojson subset;
    std::size_t start = 0;
    while (true) {
      const auto comma = opts.only.find(',', start);
      const std::string key =
          trim(opts.only.substr(start, comma == std::string::npos ? comma : comma - start));
      if (!report.contains(key)) {
        std::string known;
        for (const auto& item : report.items()) known += (known.empty() ? "" : ", ") + item.key();
        throw UsageError("--only: unknown key '" + key + "' (known: " + known + ")");
      }
      subset[key] = report[key];
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    report = std::move(subset);
  }
  out << report.dump(opts.pretty ? 2 : -1) << '\n';
}

CLI::App* add_model_command(CLI::App& app, ModelCommandOptions& o, std::ostream& out) {
  auto* cmd = app.add_subcommand(
      "model",
      "print model quantities (paper eqs. 1-12) of a robot on the paper's satellite as one JSON "
      "object; without options: the paper's scenario at its initial configuration");
  std::string robots;
  for (const auto& name : io::robot_names()) robots += (robots.empty() ? "" : ", ") + name;
  cmd->add_option("--robot", o.robot, "built-in robot (" + robots + ")")
      ->capture_default_str()
      ->type_name("NAME");
  // (--scenario FILE: YAML scenario files, a later issue; see base_setup().)
  auto* th_d = cmd->add_option("--theta-deg", o.theta_deg,
                               "joint angles theta_m, comma-separated [deg] (default: the paper's "
                               "initial configuration)")
      ->type_name("A1,...,An");
  auto* th_r = cmd->add_option("--theta-rad", o.theta_rad, "joint angles theta_m [rad]")
      ->type_name("A1,...,An");
  th_d->excludes(th_r);
  cmd->add_option("--r-s", o.r_s, "satellite CoM position r_s in Pi_ine: x,y,z [m] (default 0)")
      ->type_name("X,Y,Z");
  auto* Ts_d = cmd->add_option("--Theta-s-deg", o.Theta_s_deg,
                               "satellite attitude, ZYX Euler psi_z,theta_y,phi_x [deg] (default 0)")
      ->type_name("PSI,THETA,PHI");
  auto* Ts_r = cmd->add_option("--Theta-s-rad", o.Theta_s_rad, "satellite attitude, ZYX [rad]")
      ->type_name("PSI,THETA,PHI");
  Ts_d->excludes(Ts_r);
  auto* dth_d = cmd->add_option("--dtheta-deg-s", o.dtheta_deg_s,
                                "joint velocities dtheta_m [deg/s] (default 0)")
      ->type_name("A1,...,An");
  auto* dth_r = cmd->add_option("--dtheta-rad-s", o.dtheta_rad_s, "joint velocities [rad/s]")
      ->type_name("A1,...,An");
  dth_d->excludes(dth_r);
  cmd->add_option("--v-s", o.v_s,
                  "satellite CoM velocity, inertial: x,y,z [m/s] (default: eq. 7, zero momentum; "
                  "giving any satellite velocity sets the missing part to zero)")
      ->type_name("X,Y,Z");
  auto* w_d = cmd->add_option("--omega-s-deg-s", o.omega_s_deg_s,
                              "satellite angular velocity, inertial axes [deg/s]")
      ->type_name("X,Y,Z");
  auto* w_r = cmd->add_option("--omega-s-rad-s", o.omega_s_rad_s,
                              "satellite angular velocity, inertial axes [rad/s]")
      ->type_name("X,Y,Z");
  w_d->excludes(w_r);
  cmd->add_flag("--pretty", o.pretty, "indent the JSON");
  cmd->add_option("--only", o.only, "print only these keys: KEY[,KEY...]")
      ->type_name("KEY,...");
  cmd->footer(
      "Lists are comma-separated decimal numbers in one shell word, e.g. "
      "--theta-deg=-10,20,0,45,0,30,0. Angles in deg or rad as the option names say. Exit codes: "
      "0 ok, 2 bad input (the message names the option), 1 unexpected failure.");
  cmd->callback([cmd, &o, &out] {
    // An option given with an empty value ("--theta-deg ''") is an error, not "not given".
    for (const CLI::Option* opt : cmd->get_options()) {
      if (opt->get_expected_min() < 1 || opt->count() == 0) continue;
      for (const std::string& value : opt->results()) {
        if (trim(value).empty()) throw UsageError(opt->get_name() + ": empty value");
      }
    }
    run_model_command(o, out);
  });
  return cmd;
}

}  // namespace spacehil::app
