#include "model_command.hpp"

#include <charconv>
#include <cmath>
#include <numbers>
#include <system_error>
#include <vector>

#include "spacehil/io/model_report.hpp"
#include "spacehil/io/robots.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/model/error.hpp"

namespace spacehil::app {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;  // rad per deg

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

// The comma-separated items of `text`, trimmed; an empty text is one empty item.
std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> items;
  std::size_t start = 0;
  while (true) {
    const auto comma = text.find(',', start);
    items.push_back(trim(text.substr(start, comma == std::string::npos ? comma : comma - start)));
    if (comma == std::string::npos) return items;
    start = comma + 1;
  }
}

// Comma-separated finite numbers, times `scale`; exactly `expected` of them. `what` says what
// they are.
Eigen::VectorXd parse_list(const std::string& option, const std::string& text, std::size_t expected,
                           const std::string& what, double scale) {
  const std::vector<std::string> tokens = split_list(text);
  if (tokens.size() != expected) {
    throw UsageError(option + ": expected " + std::to_string(expected) +
                     " comma-separated values (" + what + "), got " +
                     std::to_string(tokens.size()) + " in '" + text + "'");
  }
  Eigen::VectorXd values(static_cast<Eigen::Index>(expected));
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
    values[static_cast<Eigen::Index>(i)] = v * scale;
  }
  return values;
}

Vector3d parse_vector3(const std::string& option, const std::string& text, const std::string& what,
                       double scale = 1.0) {
  return parse_list(option, text, 3, what, scale);
}

VectorJ parse_joints(const std::string& option, const std::string& text, const Arm& arm,
                     double scale) {
  return parse_list(option, text, static_cast<std::size_t>(arm.n),
                    "one per joint of the " + std::to_string(arm.n) + "-joint arm", scale);
}

// The default state with the options applied. They are read in the order they are listed, which
// decides which one of several bad options the message names.
io::ModelReportRequest model_request(const ModelCommandOptions& o) {
  io::ModelReportRequest q;
  Arm arm;
  if (!o.scenario.empty()) {
    try {
      q = io::model_report_request(io::load_scenario_file(o.scenario));
    } catch (const io::ScenarioError& e) {
      throw UsageError(std::string("--scenario: ") + e.what());
    }
    arm = q.system->arm;
  } else {
    try {
      q = io::default_model_report_request(o.robot);
      arm = io::robot_by_name(o.robot);
    } catch (const ModelError& e) {
      throw UsageError(std::string("--robot: ") + e.what());
    }
  }
  if (!o.theta_deg.empty()) {
    q.theta_m_deg = parse_joints("--theta-deg", o.theta_deg, arm, 1.0);
    q.theta_m = *q.theta_m_deg * kDeg;
    io::check_joint_limits("--theta-deg", arm, q.theta_m, io::AngleUnit::deg);
    q.theta_m_source = "--theta-deg";
  } else if (!o.theta_rad.empty()) {
    q.theta_m = parse_joints("--theta-rad", o.theta_rad, arm, 1.0);
    io::check_joint_limits("--theta-rad", arm, q.theta_m, io::AngleUnit::rad);
    q.theta_m_source = "--theta-rad";
  } else {
    io::check_joint_limits("default configuration", arm, q.theta_m, io::AngleUnit::deg);
  }

  if (!o.r_s.empty()) q.r_s_ine = parse_vector3("--r-s", o.r_s, "x,y,z in m");
  if (!o.Theta_s_deg.empty()) {
    q.Theta_s_ine_deg =
        parse_vector3("--Theta-s-deg", o.Theta_s_deg, "ZYX psi_z,theta_y,phi_x in deg");
    q.Theta_s_ine = *q.Theta_s_ine_deg * kDeg;
  } else if (!o.Theta_s_rad.empty()) {
    q.Theta_s_ine = parse_vector3("--Theta-s-rad", o.Theta_s_rad, "ZYX psi_z,theta_y,phi_x in rad");
  }

  if (!o.dtheta_deg_s.empty()) {
    q.dtheta_m = parse_joints("--dtheta-deg-s", o.dtheta_deg_s, arm, kDeg);
  } else if (!o.dtheta_rad_s.empty()) {
    q.dtheta_m = parse_joints("--dtheta-rad-s", o.dtheta_rad_s, arm, 1.0);
  }

  if (o.v_s.empty() && o.omega_s_deg_s.empty() && o.omega_s_rad_s.empty()) return q;
  Vector6d& v_s_omega_s = q.v_s_omega_s.emplace(Vector6d::Zero());
  if (!o.v_s.empty()) v_s_omega_s.head<3>() = parse_vector3("--v-s", o.v_s, "x,y,z in m/s");
  if (!o.omega_s_deg_s.empty()) {
    v_s_omega_s.tail<3>() =
        parse_vector3("--omega-s-deg-s", o.omega_s_deg_s, "x,y,z in deg/s", kDeg);
  } else if (!o.omega_s_rad_s.empty()) {
    v_s_omega_s.tail<3>() = parse_vector3("--omega-s-rad-s", o.omega_s_rad_s, "x,y,z in rad/s");
  }
  q.v_s_omega_s_source = "given (--v-s / --omega-s-*; missing part zero)";
  return q;
}

// The deg and the rad form of one quantity, lists of `type`; they exclude each other.
void add_deg_rad(CLI::App* cmd, const std::string& type, const std::string& deg,
                 std::string& deg_value, const std::string& deg_help, const std::string& rad,
                 std::string& rad_value, const std::string& rad_help) {
  auto* d = cmd->add_option(deg, deg_value, deg_help)->type_name(type);
  d->excludes(cmd->add_option(rad, rad_value, rad_help)->type_name(type));
}

}  // namespace

void run_model_command(const ModelCommandOptions& opts, std::ostream& out) {
  nlohmann::ordered_json report;
  try {
    report = io::model_report(model_request(opts));
  } catch (const io::ModelReportError& e) {
    throw UsageError(e.what());
  }
  if (!opts.only.empty()) {
    nlohmann::ordered_json subset;
    for (const std::string& key : split_list(opts.only)) {
      if (!report.contains(key)) {
        std::string known;
        for (const auto& item : report.items()) known += (known.empty() ? "" : ", ") + item.key();
        throw UsageError("--only: unknown key '" + key + "' (known: " + known + ")");
      }
      subset[key] = report[key];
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
  auto* robot = cmd->add_option("--robot", o.robot, "built-in robot (" + robots + ")")
                    ->capture_default_str()
                    ->type_name("NAME");
  cmd->add_option("--scenario", o.scenario,
                  "scenario file (YAML): its robot, satellite, mounting and initial state instead "
                  "of the robot on the paper's satellite; the options below override the state")
      ->type_name("FILE")
      ->excludes(robot);
  add_deg_rad(cmd, "A1,...,An", "--theta-deg", o.theta_deg,
              "joint angles theta_m, comma-separated [deg] (default: the paper's initial "
              "configuration)",
              "--theta-rad", o.theta_rad, "joint angles theta_m [rad]");
  cmd->add_option("--r-s", o.r_s, "satellite CoM position r_s in Pi_ine: x,y,z [m] (default 0)")
      ->type_name("X,Y,Z");
  add_deg_rad(cmd, "PSI,THETA,PHI", "--Theta-s-deg", o.Theta_s_deg,
              "satellite attitude, ZYX Euler psi_z,theta_y,phi_x [deg] (default 0)",
              "--Theta-s-rad", o.Theta_s_rad, "satellite attitude, ZYX [rad]");
  add_deg_rad(cmd, "A1,...,An", "--dtheta-deg-s", o.dtheta_deg_s,
              "joint velocities dtheta_m [deg/s] (default 0)", "--dtheta-rad-s", o.dtheta_rad_s,
              "joint velocities [rad/s]");
  cmd->add_option("--v-s", o.v_s,
                  "satellite CoM velocity, inertial: x,y,z [m/s] (default: eq. 7, zero momentum; "
                  "giving any satellite velocity sets the missing part to zero)")
      ->type_name("X,Y,Z");
  add_deg_rad(cmd, "X,Y,Z", "--omega-s-deg-s", o.omega_s_deg_s,
              "satellite angular velocity, inertial axes [deg/s]", "--omega-s-rad-s",
              o.omega_s_rad_s, "satellite angular velocity, inertial axes [rad/s]");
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
